/* test_lambert.c -- mcpm's direct light from a polygonal emitter against
 * Lambert's closed form:
 *
 *   the irradiance at a point p with unit normal n from a Lambertian
 *   polygon of radiance Le, wholly above p's horizon and facing p, is
 *       E = Le / 2 * | sum_i beta_i n . G_i |,
 *   G_i the unit normal of the plane through p, v_i and v_i+1, and beta_i
 *   the angle the edge (v_i, v_i+1) subtends at p (J. H. Lambert,
 *   Photometria, 1760; in graphics J. Arvo, "Applications of irradiance
 *   tensors to the simulation of non-Lambertian phenomena", SIGGRAPH 1995).
 *   A Lambertian receiver of albedo rho then has radiance L = rho / pi * E.
 *
 * Each receiver is a small diffuse square through p under one convex
 * pentagonal emitter (mcpm fans it into three triangles of different
 * areas, so the power-proportional light pick is in the test too).  A
 * camera with a 0.01-degree field of view looks at p along n, so every
 * pixel sees p (the footprint is 1e-4 wide, and E changes over it by less
 * than 1e-7 relative).  The checked number is the EDL AOV (--algo pt: the
 * NEE and BSDF halves of MIS together) against rho / pi * E, within 0.1 %,
 * for receivers from face-on to grazing at the receiver, at the emitter and
 * at both.  The render's own standard error (from the spread of its 256
 * pixels, which are independent in PT) must be under 0.025 %, so 0.1 % is
 * at least 4 sigma; seeds 1-4 measured 0.010-0.021 % and errors within
 * 1.9 sigma.  The render is a function of the seed alone, so the verdict
 * is deterministic, not flaky.
 * It fails when it should (measured on a copy of src/, not committed):
 * NEE's area pdf x1.005 in light_sample_point gives -0.48 .. -0.53 % at
 * every receiver; the light cosine in NEE's pdf x1.005 gives +0.47 ..
 * +0.52 %; 1e-3 added to that cosine (an error only at grazing emission)
 * gives +7.7 % and +1.5 % on the walls just under the lamp, +0.09 % face-on.
 * argv[1] sets the seed.  About 5 s of CPU.  MCPM_TEST_QUICK=1 (the
 * sanitizer build) renders 1/16 of the samples and checks within 0.5 %. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "render.h"
#include "test.h"

#define LE 2.0
#define RHO 0.8
#define NV 5
/* The emitter: a convex pentagon in the plane y = 1 whose front face (the
 * counter-clockwise side, docs/scene-format.md) points down, -y. */
static const double lamp[NV][3] = {
    {-0.3, 1, -0.25}, {0.35, 1, -0.2}, {0.3, 1, 0.25}, {-0.05, 1, 0.35}, {-0.35, 1, 0.15}};

struct receiver {
    const char *what;
    double p[3], n[3];
    int iters; /* enough for a standard error under 0.02 % (seeds 1-4) */
};

/* From face-on to grazing.  The wall receivers are like the walls of
 * scenes/diffuse.scene under its ceiling lamp, where Cycles and mcpm were
 * seen to differ (docs/verification.md). */
static const struct receiver recv[] = {
    {"floor under the lamp (face-on)", {0.1, 0, 0.05}, {0, 1, 0}, 48},
    {"floor at 45 degrees", {1.5, 0, 0.4}, {0, 1, 0}, 192},
    {"floor far off (grazing at both)", {5, 0, -1}, {0, 1, 0}, 64},
    {"tilted receiver", {2, 0.2, 0.3}, {-0.6, 0.8, 0}, 128},
    {"wall 0.1 under the lamp (grazing at the emitter)", {1.6, 0.9, 0.2}, {-1, 0, 0}, 192},
    {"wall 0.02 under the lamp (grazing at the emitter)", {1.6, 0.98, 0.2}, {-1, 0, 0}, 192},
    {"wall far below (grazing at the receiver)", {0.8, -5, 0}, {-1, 0, 0}, 96},
};
#define NRECV ((int)(sizeof recv / sizeof recv[0]))

/* argv[1] overrides the seed: how the noise figures above were checked. */
static uint64_t seed = 1;

static void sub(const double *a, const double *b, double *o)
{
    o[0] = a[0] - b[0];
    o[1] = a[1] - b[1];
    o[2] = a[2] - b[2];
}

static void cross(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void unit(double *a)
{
    double l = sqrt(dot(a, a));
    a[0] /= l;
    a[1] /= l;
    a[2] /= l;
}

/* Lambert's formula: E / Le at p, normal n, from the polygon lamp[]. */
static double lambert(const double *p, const double *n)
{
    double s = 0;
    int i;
    for (i = 0; i < NV; i++) {
        double a[3], b[3], g[3];
        sub(lamp[i], p, a);
        sub(lamp[(i + 1) % NV], p, b);
        unit(a);
        unit(b);
        cross(a, b, g);
        s += atan2(sqrt(dot(g, g)), dot(a, b)) * dot(n, g) / sqrt(dot(g, g));
    }
    return 0.5 * fabs(s);
}

/* The scene for one receiver: the lamp, a 0.1-wide diffuse square through
 * p in the plane of n, and the camera 0.5 away on n looking at p. */
static void scene_text(const struct receiver *r, char *buf, size_t n)
{
    double a[3] = {0, 0, 1}, t[3], b[3], q[4][3], h = 0.05;
    int i, k, len;
    if (fabs(r->n[2]) > 0.9)
        a[0] = 1, a[2] = 0;
    cross(r->n, a, t);
    unit(t);
    cross(r->n, t, b);
    for (i = 0; i < 4; i++)
        for (k = 0; k < 3; k++)
            q[i][k] = r->p[k] + h * ((i == 1 || i == 2) ? t[k] : -t[k]) + h * (i >= 2 ? b[k] : -b[k]);
    len = snprintf(buf, n,
                   "size 16 16\ncamera %.9g %.9g %.9g  %.9g %.9g %.9g  %.9g %.9g %.9g  0.01\n"
                   "material lamp emissive %g %g %g\nmaterial recv diffuse %g %g %g\nuse lamp\n",
                   r->p[0] + 0.5 * r->n[0], r->p[1] + 0.5 * r->n[1], r->p[2] + 0.5 * r->n[2], r->p[0],
                   r->p[1], r->p[2], t[0], t[1], t[2], LE, LE, LE, RHO, RHO, RHO);
    for (i = 0; i < NV; i++)
        len += snprintf(buf + len, n - (size_t)len, "v %g %g %g\n", lamp[i][0], lamp[i][1], lamp[i][2]);
    len += snprintf(buf + len, n - (size_t)len, "f 1 2 3 4 5\nuse recv\n");
    for (i = 0; i < 4; i++)
        len += snprintf(buf + len, n - (size_t)len, "v %.9g %.9g %.9g\n", q[i][0], q[i][1], q[i][2]);
    snprintf(buf + len, n - (size_t)len, "f 6 7 8 9\n");
}

/* Render the EDL AOV of the receiver's scene; its pixel mean into *mean and
 * the standard error of that mean into *se.  Returns 0 on success. */
static int render_edl(const char *text, int iters, double *mean, double *se)
{
    struct scene s;
    struct render r;
    struct render_opts o;
    struct err e;
    double s1 = 0, s2 = 0;
    int i, rc = 0;
    size_t np, k;
    scene_init(&s);
    if (parse_scene_string(text, "lambert.scene", &s, &e)) {
        printf("parse: %s:%d: %s\n", e.file, e.line, e.msg);
        scene_free(&s);
        return -1;
    }
    render_opts_default(&o);
    o.algo = RENDER_PT;
    o.threads = 2;
    o.spp = 64;
    o.tile = 8;
    o.seed = seed;
    o.naov = 1;
    o.aov_expr[0] = "EDL";
    err_clear(&e);
    rc = render_init(&r, &s, &o, &e);
    for (i = 0; i < iters && rc == 0; i++)
        rc = render_iterate(&r, &e);
    if (rc == 0) {
        np = (size_t)r.w * (size_t)r.h;
        for (k = 0; k < np; k++) {
            double v = (double)r.aov_image[0].rgb[3 * k];
            s1 += v;
            s2 += v * v;
        }
        *mean = s1 / (double)np;
        *se = sqrt((s2 / (double)np - *mean * *mean) / (double)(np - 1));
    } else {
        printf("render: %s\n", e.msg);
    }
    render_free(&r);
    scene_free(&s);
    return rc;
}

int main(int argc, char **argv)
{
    static char text[4096];
    int quick = getenv("MCPM_TEST_QUICK") != NULL, i;
    double tol = quick ? 5e-3 : 1e-3;
    if (argc > 1)
        seed = strtoull(argv[1], NULL, 10);
    for (i = 0; i < NRECV; i++) {
        const struct receiver *r = &recv[i];
        double want = RHO / MCPM_PI * LE * lambert(r->p, r->n), got, se;
        scene_text(r, text, sizeof text);
        if (render_edl(text, quick ? (r->iters + 15) / 16 : r->iters, &got, &se)) {
            TEST_ASSERT(0, "%s: render failed", r->what);
            continue;
        }
        printf("%-52s EDL %.6f  Lambert %.6f  rel %+.4f%% +- %.4f%%\n", r->what, got, want,
               100 * (got / want - 1), 100 * se / want);
        TEST_NEAR(got / want, 1, tol, r->what);
        if (!quick)
            TEST_ASSERT(se / want < 2.5e-4, "%s: standard error %.3g%%, too noisy for 0.1 %%",
                        r->what, 100 * se / want);
    }
    return TEST_REPORT("test_lambert");
}
