/* test_stability.c -- hard cases stay numerically stable.
 *
 * Each scene below is built to break a renderer that is careless with
 * floats: a closed mirror box (paths that never die), a tiny light of huge
 * radiance (pdf near infinity), slivers and grazing views (normals from
 * near-zero cross products), spheres of radius 1e-5 and 1e5 together, glass
 * of index 1 (no refraction at all) and 10 (total internal reflection
 * almost everywhere), a point light lying on a surface (distance 0).  For
 * every one, every algorithm must finish, produce only finite pixels, and
 * count no non-finite sample.  Then the statistics of Eq. 1, 2, 5 are run
 * for 10^5 iterations in double: R shrinks monotonically, stays positive,
 * and the estimate stays on the true value.
 *
 * Last, scenes far from the origin or much larger than the part in view
 * (a ground sphere of radius 1e6, a plane moved to 1e6, a floor quad of
 * half-size 1e12) under a lamp 2 units up: each renders within 2 % of its
 * closed form (or of the same scene at the origin), or the render says it
 * cannot (the `--stats` key warning.imprecise_vertices, docs/scene-format.md
 * "Geometry limits"); those float can locate well must not say so. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "camera.h"
#include "render.h"
#include "rng.h"
#include "test.h"

static const struct {
    const char *name, *text;
} cases[] = {
    {"mirror box",
     "size 12 12\ncamera 0 0 -0.9  0 0 1  0 1 0  60\n"
     "material m mirror 1 1 1\nmaterial d diffuse 0.8 0.8 0.8\nmaterial l emissive 5 5 5\n"
     "use m\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
     "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 4 3 7 8\nf 1 4 8 5\nf 2 6 7 3\n"
     "use d\nsphere 0 -0.7 0.3 0.2\nuse l\nsphere 0 0.6 0.2 0.05\n"},
    {"tiny bright light",
     "size 12 12\ncamera 0 1 -3  0 0.5 0  0 1 0  50\n"
     "material d diffuse 0.7 0.7 0.7\nmaterial g glass 1.5\nmaterial l emissive 1e8 1e8 1e8\n"
     "use d\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nf 1 4 3 2\n"
     "use g\nsphere 0 0.3 0 0.25\nuse l\nsphere 0 0.75 0 0.0001\n"},
    {"slivers and grazing view",
     "size 12 12\ncamera -3 0.0001 0  3 0 0  0 1 0  30\n"
     "material d diffuse 0.5 0.5 0.5\nmaterial m mirror 0.9 0.9 0.9\nmaterial l emissive 2 2 2\n"
     "use d\nv -4 0 -4\nv 4 0 -4\nv 4 0 4\nv -4 0 4\nf 1 4 3 2\n"
     "v 0 0 0\nv 1 0.000001 0\nv 2 0 0.0000001\nf 5 6 7\n"
     "use m\nv 0 0 1\nv 3 0 1.000001\nv 3 1e-6 1\nf 8 9 10\n"
     "use l\nv -4 3 -4\nv 4 3 -4\nv 4 3 4\nv -4 3 4\nf 11 12 13 14\n"},
    {"radius 1e-5 and 1e5",
     "size 12 12\ncamera 0 0 -3  0 0 0  0 1 0  40\n"
     "material d diffuse 0.5 0.5 0.5\nmaterial g glass 1.5\nmaterial l emissive 1 1 1 twosided\n"
     "use l\nsphere 0 0 0 100000\nuse g\nsphere 0 0 0 0.00001\nsphere 0.3 0 0 0.5\n"
     "use d\nsphere -0.5 0 0 0.001\n"},
    {"ior 1 and ior 10",
     "size 12 12\ncamera 0 1 -4  0 0.5 0  0 1 0  45\n"
     "material d diffuse 0.7 0.7 0.7\nmaterial a glass 1\nmaterial b glass 10\n"
     "material l emissive 4 4 4\n"
     "use d\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nf 1 4 3 2\n"
     "use a\nsphere -0.6 0.5 0 0.45\nuse b\nsphere 0.6 0.5 0 0.45\n"
     "use l\nv -1 3 -1\nv 1 3 -1\nv 1 3 1\nv -1 3 1\nf 5 6 7 8\n"},
    {"point light on a surface",
     "size 12 12\ncamera 0 1 -3  0 0 0  0 1 0  50\n"
     "material d diffuse 0.7 0.7 0.7\nmaterial m mirror 0.9 0.9 0.9\n"
     "use d\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nf 1 4 3 2\n"
     "use m\nsphere 0.5 0.3 0.5 0.3\n"
     "pointlight 0 0 0  3 3 3\npointlight 0.5 0.6 0.5  1 1 1\n"},
};

static void test_scenes(void)
{
    size_t c;
    int a;
    for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        struct scene s;
        struct err e;
        scene_init(&s);
        if (parse_scene_string(cases[c].text, cases[c].name, &s, &e)) {
            TEST_ASSERT(0, "%s: parse: line %d: %s", cases[c].name, e.line, e.msg);
            scene_free(&s);
            continue;
        }
        for (a = 0; a < 3; a++) {
            struct render_opts o;
            struct render r;
            size_t i, bad = 0;
            int it, ok = 1;
            render_opts_default(&o);
            o.algo = (enum render_algo)a;
            o.threads = 2;
            o.photons_deposit = 2000;
            o.photons_emit = 20000;
            o.max_depth = 256;
            if (render_init(&r, &s, &o, &e)) {
                TEST_ASSERT(0, "%s: init: %s", cases[c].name, e.msg);
                render_free(&r);
                continue;
            }
            for (it = 0; it < 4 && ok; it++)
                ok = render_iterate(&r, &e) == 0;
            for (i = 0; i < (size_t)r.w * (size_t)r.h * 3; i++)
                bad += !isfinite(r.image.rgb[i]) || r.image.rgb[i] < 0;
            TEST_ASSERT(ok, "%s (%s): iterations run", cases[c].name, render_algo_name(o.algo));
            TEST_ASSERT(bad == 0, "%s (%s): %lu non-finite or negative pixels", cases[c].name,
                        render_algo_name(o.algo), (unsigned long)bad);
            TEST_ASSERT(r.counters.pt.nonfinite == 0 && r.counters.photons_nonfinite == 0,
                        "%s (%s): %llu non-finite samples, %llu photons", cases[c].name,
                        render_algo_name(o.algo), (unsigned long long)r.counters.pt.nonfinite,
                        (unsigned long long)r.counters.photons_nonfinite);
            render_free(&r);
        }
        scene_free(&s);
    }
}

/* 10^5 iterations of Eq. 1, 2, 5 on a photon density of 1 per unit area
 * (Poisson counts drawn by inversion), each photon carrying flux 1: the
 * estimate tau / (N_e pi R^2) must stay at the density. */
static void test_long_statistics(void)
{
    struct sppm_pixel px;
    struct rng r = rng_make(21, RNG_STREAM_TEST, 0, 0);
    double emitted_per_pass = 1000, area = 1000, alpha = 0.7, emitted = 0, prev = 0;
    int it, monotone = 1, finite = 1;
    memset(&px, 0, sizeof px);
    px.R2 = 4;
    prev = px.R2;
    for (it = 0; it < 100000; it++) {
        double lambda = emitted_per_pass * MCPM_PI * px.R2 / area, p = exp(-lambda), cdf = p;
        double u = rng_uniform_d(&r), phi[3];
        int M = 0;
        while (u > cdf && M < 10000) { /* Poisson by inversion */
            M++;
            p *= lambda / M;
            cdf += p;
        }
        phi[0] = phi[1] = phi[2] = M;
        sppm_update(&px, M, phi, alpha);
        emitted += emitted_per_pass;
        if (px.R2 > prev)
            monotone = 0;
        prev = px.R2;
        if (!isfinite(px.tau[0]) || !(px.R2 > 0))
            finite = 0;
    }
    {
        double out[3];
        sppm_radiance(&px, emitted, out);
        /* density = emitted_per_pass / area photons per pass per unit area,
         * flux 1 each, normalised by the photons per pass: 1 / area per
         * photon emitted -> estimate = 1/area * area = 1 after scaling */
        TEST_NEAR(out[0] * area, 1.0, 0.02, "10^5 iterations: estimate stays on the density");
    }
    TEST_ASSERT(monotone, "R never grows over 10^5 iterations");
    TEST_ASSERT(finite, "tau finite and R2 > 0 over 10^5 iterations (R2 = %g)", px.R2);
    /* R^2 ~ i^(alpha-1) [Hachisuka et al. 2008]: 10^5 iterations shrink it 30x or so */
    TEST_ASSERT(px.R2 < 0.1 * 4, "R has shrunk (R2 = %g from 4)", px.R2);
}

/* ---- scenes far from the origin or far larger than the view ------------ */

#define FAR_N 16 /* image edge: four 8 x 8 blocks */

/* The count the render gives under the --stats key `key` (0 if absent). */
static long stats_key(const struct render *r, const char *key)
{
    const char *dir = getenv("MCPM_TMP") ? getenv("MCPM_TMP") : "build";
    char path[512], line[256];
    size_t n = strlen(key);
    struct err e;
    long v = 0;
    FILE *f;
    snprintf(path, sizeof path, "%s/stability_stats.txt", dir);
    if (render_write_stats(r, path, 0, &e))
        return -1;
    f = fopen(path, "r");
    while (f && fgets(line, sizeof line, f))
        if (strncmp(line, key, n) == 0 && line[n] == '=')
            v = atol(line + n + 1);
    if (f)
        fclose(f);
    remove(path);
    return v;
}

/* PT, 2 iterations of 2 samples (1 with MCPM_TEST_QUICK=1, the sanitizer
 * build): the mean of each 8 x 8 block of `text`
 * into blk[4] and whether it warns (warning.imprecise) into *warn.  0 on
 * success. */
static int far_render(const char *text, double blk[4], long *warn)
{
    struct scene s;
    struct render_opts o;
    struct render r;
    struct err e;
    const char *quick = getenv("MCPM_TEST_QUICK");
    int it, x, y, c, rc = 0;
    scene_init(&s);
    if (parse_scene_string(text, "far.scene", &s, &e)) {
        printf("  parse: line %d: %s\n", e.line, e.msg);
        scene_free(&s);
        return -1;
    }
    render_opts_default(&o);
    o.algo = RENDER_PT;
    o.spp = 2;
    o.threads = 2;
    if (render_init(&r, &s, &o, &e))
        rc = -1;
    for (it = 0; it < (quick && strcmp(quick, "1") == 0 ? 1 : 2) && !rc; it++)
        rc = render_iterate(&r, &e);
    for (c = 0; c < 4; c++)
        blk[c] = 0;
    for (y = 0; y < FAR_N && !rc; y++)
        for (x = 0; x < FAR_N; x++) {
            const float *px = r.image.rgb + 3 * ((size_t)y * FAR_N + (size_t)x);
            blk[(y / 8) * 2 + x / 8] += ((double)px[0] + (double)px[1] + (double)px[2]) / (3.0 * 64);
        }
    *warn = rc ? 0 : stats_key(&r, "warning.imprecise");
    render_free(&r);
    scene_free(&s);
    return rc;
}

/* The camera of far_scene, before the move: 1.3 units from the floor
 * point below the lamp, looking at it obliquely (so that no ray runs
 * along an axis, where float is exact), 20 degrees wide. */
static const double far_eye[3] = {0.3, 1, -0.8};

static int far_head(char *buf, size_t n, double t)
{
    return snprintf(buf, n,
                    "size %d %d\ncamera %.17g %.17g %.17g  %.17g %.17g %.17g  0 1 0  20\n"
                    "material w diffuse 0.5 0.5 0.5\nmaterial l emissive 10 10 10\n",
                    FAR_N, FAR_N, t + far_eye[0], t + far_eye[1], t + far_eye[2], t, t, t);
}

/* A point light of intensity 4 at (0, 2, 0) (or a down-facing emitter
 * 0.5 wide there), and a floor: a quad of half-size `half`, or a ground
 * sphere of radius `half` whose top is the origin (half < 0), all moved
 * by t. */
static void far_scene(char *buf, size_t n, double t, double half, int quad_lamp)
{
    int k = far_head(buf, n, t);
    double a = 0.25, h = t + 2;
    if (quad_lamp)
        k += snprintf(buf + k, n - (size_t)k,
                      "use l\nv %.17g %.17g %.17g\nv %.17g %.17g %.17g\nv %.17g %.17g %.17g\n"
                      "v %.17g %.17g %.17g\nf 1 2 3 4\n",
                      t - a, h, t - a, t + a, h, t - a, t + a, h, t + a, t - a, h, t + a);
    else
        k += snprintf(buf + k, n - (size_t)k, "pointlight %.17g %.17g %.17g  4 4 4\n", t, h, t);
    if (half < 0) {
        snprintf(buf + k, n - (size_t)k, "use w\nsphere %.17g %.17g %.17g %.17g\n", t, t + half, t,
                 -half);
        return;
    }
    snprintf(buf + k, n - (size_t)k,
             "use w\nv %.17g %.17g %.17g\nv %.17g %.17g %.17g\nv %.17g %.17g %.17g\n"
             "v %.17g %.17g %.17g\nf -4 -1 -2 -3\n",
             t - half, t, t - half, t + half, t, t - half, t + half, t, t + half, t - half, t, t + half);
}

/* The closed form of far_scene with the point light, per 8 x 8 block:
 * the radiance rho/pi E of a Lambertian floor (rho = 0.5) under intensity
 * I = 4 at height h = 2, E = I h / (h^2 + r^2)^(3/2), at 4 x 4 points of
 * each pixel where the camera's rays meet the plane y = 0. */
static void far_closed_form(double blk[4])
{
    struct scene_camera sc;
    struct camera cam;
    int x, y, i, j, b;
    sc.eye = v3((real)far_eye[0], (real)far_eye[1], (real)far_eye[2]);
    sc.look = v3(0, 0, 0);
    sc.up = v3(0, 1, 0);
    sc.fov_deg = 20;
    camera_init(&cam, &sc, FAR_N, FAR_N);
    for (b = 0; b < 4; b++)
        blk[b] = 0;
    for (y = 0; y < FAR_N; y++)
        for (x = 0; x < FAR_N; x++)
            for (i = 0; i < 4; i++)
                for (j = 0; j < 4; j++) {
                    struct ray r = camera_ray(&cam, (real)(x + (i + 0.5) / 4), (real)(y + (j + 0.5) / 4));
                    double t = -(double)r.o.y / (double)r.d.y, h = 2;
                    double px = (double)r.o.x + t * (double)r.d.x, pz = (double)r.o.z + t * (double)r.d.z;
                    double L = 0.5 / MCPM_PI * 4 * h / pow(h * h + px * px + pz * pz, 1.5);
                    blk[(y / 8) * 2 + x / 8] += L / (16 * 64);
                }
}

/* Each scene either renders within 2 % of its reference in every block or
 * is warned about; the scenes float locates well (every hit near the
 * origin, its error ~1e-7 of 2 units) must render right and unwarned.
 * Before the error bounds were tightened, the ground sphere of radius 1e6
 * under the emitter was 5 % dark, of 1e7 87 %; the floor quads of half-size
 * 1e7 and more were off by up to 100 %; nothing was warned.  The references
 * themselves: the point-light floor at half-size 10 within 2 % of the closed
 * form, the emitter over a plane at the origin by render. */
static void test_far_scenes(void)
{
    static const struct {
        const char *name;
        double t, half;
        int lamp, expect; /* 1: float locates these hits: right and unwarned;
                             2: it cannot (1 unit between floats): warned;
                             the double build must get all of them right */
    } far[] = {
        {"floor 10, point light (reference)", 0, 10, 0, 1},
        {"ground sphere R=1e6, point light", 0, -1e6, 0, 1},
        {"ground sphere R=1e7, point light", 0, -1e7, 0, 1},
        {"ground sphere R=1e6, emitter", 0, -1e6, 1, 1},
        {"ground sphere R=1e7, emitter", 0, -1e7, 1, 1},
        {"plane and emitter moved to 1e6", 1e6, 10, 1, 0},
        {"plane and point light moved to 1e7", 1e7, 10, 0, 2},
        {"floor quad 1e6, point light", 0, 1e6, 0, 1},
        {"floor quad 1e7, point light", 0, 1e7, 0, 1},
        {"floor quad 1e9, point light", 0, 1e9, 0, 1},
        {"floor quad 1e12, point light", 0, 1e12, 0, 1},
    };
    static char buf[2048];
    double closed[4], ref[4], blk[4];
    long warn;
    int c, b;
    far_closed_form(closed);
    far_scene(buf, sizeof buf, 0, 10, 1);
    TEST_ASSERT(far_render(buf, ref, &warn) == 0 && warn == 0 && ref[0] > 0,
                "emitter over a plane at the origin renders unwarned (%ld)", warn);
    for (c = 0; c < (int)(sizeof far / sizeof far[0]); c++) {
        double worst = 0;
        int expect = sizeof(real) > sizeof(float) ? 1 : far[c].expect;
        far_scene(buf, sizeof buf, far[c].t, far[c].half, far[c].lamp);
        if (far_render(buf, blk, &warn)) {
            TEST_ASSERT(0, "%s: renders", far[c].name);
            continue;
        }
        for (b = 0; b < 4; b++) {
            double d = blk[b] / (far[c].lamp ? ref[b] : closed[b]) - 1;
            worst = fabs(d) > fabs(worst) ? d : worst;
        }
        TEST_ASSERT(fabs(worst) <= 0.02 || warn > 0,
                    "%s: a block %+.1f %% off its reference, and no warning", far[c].name,
                    100 * worst);
        TEST_ASSERT(expect != 1 || (warn == 0 && fabs(worst) <= 0.02),
                    "%s: float locates these hits; %+.1f %% off, warned %ld", far[c].name,
                    100 * worst, warn);
        TEST_ASSERT(expect != 2 || warn > 0, "%s: %+.1f %% off, not warned", far[c].name,
                    100 * worst);
        printf("  %s: worst block %+.2f %%, warned %ld\n", far[c].name, 100 * worst, warn);
    }
}

/* Rays that start just above a huge floor quad and point down must all hit
 * it, at the floor (within the hit's own error bound), and a ray leaving
 * the hit upward from the offset origin must not hit it again.  The float
 * t of a big triangle is wrong by whole units there, of either sign: a
 * genuine hit whose float t came out <= 0 has to be decided again in
 * double, not dropped (rays from 1e-3 above a floor of half-size 1e7 missed
 * it 14 % of the time when only hits with a positive float t were). */
static void test_floor_hits(double H, double h, int n)
{
    char txt[1024];
    struct scene s;
    struct err e;
    struct bvh *b = NULL;
    struct rng r = rng_make(23, RNG_STREAM_TEST, (uint64_t)(H + h * 1e6), 0);
    int i, miss = 0, off = 0, rehit = 0;
    snprintf(txt, sizeof txt,
             "size 8 8\ncamera 0 1 0 0 0 1 0 1 0 50\nmaterial m diffuse 0.5 0.5 0.5\nuse m\n"
             "v %.17g 0 %.17g\nv %.17g 0 %.17g\nv %.17g 0 %.17g\nv %.17g 0 %.17g\nf 1 2 3 4\n"
             "pointlight 0 2 0 1 1 1\n",
             -H, -H, H, -H, H, H, -H, H);
    scene_init(&s);
    if (parse_scene_string(txt, "floor", &s, &e) || bvh_build(&s, &b, &e)) {
        TEST_ASSERT(0, "floor H=%g: %s", H, e.msg);
        scene_free(&s);
        return;
    }
    for (i = 0; i < n; i++) {
        struct ray ray, up;
        struct bvh_hit hit;
        vec3 p, nn;
        real perr;
        double x = 2 * rng_uniform_d(&r) - 1, z = 2 * rng_uniform_d(&r) - 1;
        vec3 d = v3_norm(v3((real)(rng_uniform_d(&r) - 0.5),
                                 (real)(-rng_uniform_d(&r) - 1e-3),
                                 (real)(rng_uniform_d(&r) - 0.5)));
        ray.o = v3((real)x, (real)h, (real)z);
        ray.d = d;
        if (!bvh_intersect(b, &ray, REAL_MAX, &hit)) {
            miss++;
            continue;
        }
        bvh_surface(&s, &ray, &hit, &p, &nn, &perr);
        off += !(r_fabs(p.y) <= perr);
        up.o = v3_offset_origin(p, perr, v3(0, 1, 0));
        up.d = v3_norm(v3((real)(rng_uniform_d(&r) - 0.5), (real)(1e-2 * rng_uniform_d(&r) + 1e-6),
                               (real)(rng_uniform_d(&r) - 0.5)));
        rehit += bvh_intersect(b, &up, REAL_MAX, &hit);
    }
    TEST_ASSERT(miss == 0 && off == 0 && rehit == 0,
                "floor of half-size %g, rays from %g above: %d of %d miss it, %d hit it off the "
                "floor, %d re-hit it leaving upward",
                H, h, miss, n, off, rehit);
    bvh_free(b);
    scene_free(&s);
}

int main(void)
{
    int n = getenv("MCPM_TEST_QUICK") ? 5000 : 40000;
    test_scenes();
    test_long_statistics();
    test_far_scenes();
    test_floor_hits(1e7, 1, n);
    test_floor_hits(1e7, 1e-3, n);
    test_floor_hits(1e9, 1, n);
    test_floor_hits(1e5, 1e-3, n);
    test_floor_hits(1e12, 1e-2, n); /* the documented limit: 1e-3 is taken to be on it */
    return TEST_REPORT("stability");
}
