/* test_radius.c -- the initial gather radius R_0 behind curved and flat
 * specular surfaces, against paraxial optics (radius.h, diff.h).
 *
 * R_0 is k pixel footprints at the distance d at which the pixel's beam,
 * seen directly, would be as wide as it is where the eye path meets its
 * first diffuse vertex.  On the optical axis of a sphere or a slab the
 * beam's width has a closed form from first-order optics, independent of
 * the ray-differential algebra that computes it: the eye at distance s in
 * front of the element, a wall at distance L behind it, one pixel's angle
 * theta, so that the beam is s theta wide at the element and d = width /
 * theta.  The centre pixel of an odd-sized image straddles the axis; its
 * samples are at most half a pixel (0.2 degrees here) off it, so the
 * aberrations (second order in that angle) stay far below the 1 % the
 * checks allow (measured: below 0.05 %).
 *
 *   ball lens, radius 1, index n: both principal planes at the centre,
 *   focal length f = n / (2 (n - 1)); s, L from the centre:
 *       d = |s + L - s L / f|
 *   convex mirror, radius r: the beam leaves as from a virtual point
 *   v = 1 / (1/s + 2/r) behind the surface; s, L from the vertex:
 *       d = s (v + L) / v
 *   slab of thickness T, index n, at normal incidence: the glass shortens
 *   the beam's spread by n, so d = s + T / n + L.
 *
 * The unfolded length of the chain (s + 2 + L, s + L, s + T + L), which
 * R_0 was built on, is 3x too long behind the lens, 2x too short off the
 * mirror, and T (1 - 1/n) too long behind the slab.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"
#include "parse.h"
#include "radius.h"
#include "render.h"
#include "test.h"

/* R_0 of pixel (x, y) after one iteration of `text` (from the same sums
 * the gather reads), and the footprint the closed form wants there. */
static double r0_of(const char *text, int x, int y, double d_want, double *r0_want)
{
    struct scene s;
    struct render r;
    struct render_opts o;
    struct err e;
    double r0 = -1;
    size_t p;
    scene_init(&s);
    if (parse_scene_string(text, "radius.scene", &s, &e)) {
        printf("parse: %s:%d: %s\n", e.file, e.line, e.msg);
        return -1;
    }
    render_opts_default(&o);
    o.threads = 1;
    o.photons_deposit = 1000;
    o.photons_emit = 10000;
    if (render_init(&r, &s, &o, &e) == 0 && r.an.run_photons && render_iterate(&r, &e) == 0) {
        p = (size_t)y * (size_t)r.w + (size_t)x;
        r0 = radius_initial(&r.radius, r.path_len_sum[2 * p], r.path_len_sum[2 * p + 1]);
        *r0_want = o.radius_scale * (double)camera_footprint(&r.cam, (real)d_want);
    } else {
        printf("render: %s (photons %d)\n", e.msg, r.an.run_photons);
    }
    render_free(&r);
    scene_free(&s);
    return r0;
}

static void check_r0(const char *what, const char *text, double d_want, double d_unfolded)
{
    double want = 0, got = r0_of(text, 7, 7, d_want, &want);
    printf("%s: R0 %.5g, closed form %.5g (d %.4g; unfolded chain %.4g)\n", what, got, want,
           d_want, d_unfolded);
    TEST_ASSERT(got > 0 && want > 0 && fabs(got / want - 1) < 0.01, "%s: R0 %.5g, want %.5g",
                what, got, want);
}

/* The light and a far floor only make photons run; the eye is on the
 * z axis looking along +z, 15x15 pixels of a 6-degree field. */
#define HEAD "size 15 15\nmaterial w diffuse 0.7 0.7 0.7\nmaterial l emissive 5 5 5\n" \
             "material g glass 1.5\nmaterial m mirror 0.9 0.9 0.9\n"                 \
             "use l\nv -1 7 -1\nv 1 7 -1\nv 1 7 1\nv -1 7 1\nf -4 -3 -2 -1\n"          \
             "use w\nv -20 -8 -20\nv -20 -8 20\nv 20 -8 20\nv 20 -8 -20\nf -4 -3 -2 -1\n"

/* A wall facing -z at z = Z (for scene text). */
#define WALL_BACK(Z) "use w\nv -9 -6 " Z "\nv 9 -6 " Z "\nv 9 6 " Z "\nv -9 6 " Z "\nf -4 -3 -2 -1\n"
/* A wall facing +z at z = Z. */
#define WALL_FRONT(Z) "use w\nv -9 -6 " Z "\nv -9 6 " Z "\nv 9 6 " Z "\nv 9 -6 " Z "\nf -4 -3 -2 -1\n"

static void test_lens(void)
{
    /* s = 4, L = 4, f = 1.5: d = |8 - 32/3| = 8/3; chain 3 + 2 + 3 */
    check_r0("glass ball", HEAD "camera 0 0 -4  0 0 0  0 1 0  6\nuse g\nsphere 0 0 0 1\n"
             WALL_BACK("4"), 8.0 / 3.0, 8);
}

static void test_convex_mirror(void)
{
    /* r = 3, s = 3: v = 1 / (1/3 + 2/3) = 1; the wall 0.5 behind the eye,
     * L = 3.5: d = 3 * 4.5 = 13.5; chain 3 + 3.5 */
    check_r0("convex mirror", HEAD "camera 0 0 -6  0 0 0  0 1 0  6\nuse m\nsphere 0 0 0 3\n"
             WALL_FRONT("-6.5"), 13.5, 6.5);
}

static void test_slab(void)
{
    /* s = 3, T = 2, L = 3, n = 1.5: d = 3 + 4/3 + 3; chain 8 */
    check_r0("glass slab", HEAD "camera 0 0 -4  0 0 0  0 1 0  6\nuse g\n"
             "v -5 -5 -1\nv 5 -5 -1\nv 5 5 -1\nv -5 5 -1\nv -5 -5 1\nv 5 -5 1\nv 5 5 1\nv -5 5 1\n"
             "f -8 -5 -6 -7\nf -4 -3 -2 -1\nf -8 -4 -1 -5\nf -7 -6 -2 -3\nf -5 -1 -2 -6\nf -8 -7 -3 -4\n"
             WALL_BACK("4"), 3 + 4.0 / 3.0 + 3, 8);
}

/* ---- the same lens in a render, against path tracing ------------------ */

static uint64_t seed = 1;

static double px_avg(const float *rgb, size_t i)
{
    return ((double)rgb[3 * i] + (double)rgb[3 * i + 1] + (double)rgb[3 * i + 2]) / 3;
}

/* The mean of the hybrid's caustic AOV over the pixels `in`, after `iters`
 * iterations of scene s; -1 on failure. */
static double hybrid_caustic(const struct scene *s, const unsigned char *in, int iters)
{
    struct render r;
    struct render_opts o;
    struct err e;
    double acc = 0;
    int i, rc = 0, n = 0;
    render_opts_default(&o);
    o.seed = seed;
    o.threads = 2;
    o.spp = 1;
    o.photons_deposit = 2000;
    o.photons_emit = 100000;
    o.naov = 1;
    o.aov_expr[0] = "caustic";
    err_clear(&e);
    rc = render_init(&r, s, &o, &e);
    for (i = 0; i < iters && rc == 0; i++)
        rc = render_iterate(&r, &e);
    for (i = 0; rc == 0 && i < r.w * r.h; i++)
        if (in[i]) {
            acc += px_avg(r.aov_image[0].rgb, (size_t)i);
            n++;
        }
    if (rc)
        printf("render: %s\n", e.msg);
    render_free(&r);
    return rc || n == 0 ? -1 : acc / n;
}

/* tests/ref/lens_caustic.scene: the ball lens of test_lens with the wall
 * nearer, 0.6 behind the pixel beams' focus, so that the beam there is 7x
 * narrower than the unfolded chain says; on the wall the sharp edge of a
 * caustic (a light through a glass pane), seen through the lens.  The
 * reference is two independent path-traced halves (tests/ref/README.md);
 * the region is where their mean exceeds a fifth of its peak, its
 * standard error (0.43 %) from the halves' difference.  The hybrid's
 * caustic AOV after 128 iterations must agree within 3 %, and 3 % must be
 * at least 3 combined standard deviations of the two: the hybrid's region
 * mean has a standard deviation of HYBRID_STD over 8 seeds (build/
 * test_radius SEED: 0.971-0.996, mean 0.987, the rest the kernel's own
 * bias at 2 footprints); R_0 from the unfolded chain reads 0.932-0.940
 * (seeds 1-4). */
#define HYBRID_STD 0.0075

static void test_lens_caustic(void)
{
    struct scene s;
    struct img a, b;
    struct err e;
    unsigned char *in = NULL;
    double peak = 0, sum = 0, var = 0, ref, se, got;
    int i, n = 0, np;
    scene_init(&s);
    if (parse_scene_file("tests/ref/lens_caustic.scene", &s, &e) ||
        img_read_pfm("tests/ref/lens_caustic_pt1.pfm", &a, &e) ||
        img_read_pfm("tests/ref/lens_caustic_pt2.pfm", &b, &e)) {
        TEST_ASSERT(0, "lens caustic: %s:%d: %s", e.file, e.line, e.msg);
        scene_free(&s);
        return;
    }
    np = a.w * a.h;
    in = calloc((size_t)np, 1);
    for (i = 0; i < np; i++)
        if ((px_avg(a.rgb, (size_t)i) + px_avg(b.rgb, (size_t)i)) / 2 > peak)
            peak = (px_avg(a.rgb, (size_t)i) + px_avg(b.rgb, (size_t)i)) / 2;
    for (i = 0; in && i < np; i++) {
        double pa = px_avg(a.rgb, (size_t)i), pb = px_avg(b.rgb, (size_t)i);
        if ((pa + pb) / 2 > 0.2 * peak) {
            in[i] = 1;
            sum += (pa + pb) / 2;
            var += (pa - pb) * (pa - pb) / 4; /* the variance of the pixel's mean */
            n++;
        }
    }
    ref = n ? sum / n : 0;
    se = n ? sqrt(var) / n / ref : 1;
    got = in && a.w == s.width && b.w == a.w && a.h == s.height ? hybrid_caustic(&s, in, 128) : -1;
    printf("lens caustic: %d pixels, hybrid %.5g, PT %.5g (se %.2f %%): ratio %.4f\n", n, got,
           ref, 100 * se, got / ref);
    TEST_ASSERT(3 * sqrt(se * se + HYBRID_STD * HYBRID_STD) <= 0.03,
                "lens caustic: noise %.2f %% too large for a 3 %% check", 100 * se);
    TEST_ASSERT(got > 0 && fabs(got / ref - 1) < 0.03, "lens caustic: hybrid / PT %.4f", got / ref);
    free(in);
    img_free(&a);
    img_free(&b);
    scene_free(&s);
}

int main(int argc, char **argv)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    if (argc > 1)
        seed = strtoull(argv[1], NULL, 10);
    test_lens();
    test_convex_mirror();
    test_slab();
    if (q && strcmp(q, "1") == 0)
        printf("radius: MCPM_TEST_QUICK=1, the render against PT skipped\n");
    else
        test_lens_caustic();
    return TEST_REPORT("radius");
}
