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

#include "diff.h"
#include "img.h"
#include "parse.h"
#include "path.h"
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
        r0 = radius_initial(&r.radius, r.r0_dist[2 * p], r.r0_dist[2 * p + 1]);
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

/* ---- R_0 from more than one sample ------------------------------------ */

/* The equivalent distance of one eye ray through (px, py) at its first
 * diffuse vertex, traced here with the library's path and differential
 * steps; 0 if it reaches none. */
static double chain_distance(const struct render *r, real px, real py, struct rng *g)
{
    struct path pa;
    struct path_vertex v;
    struct diff df;
    path_start(&pa, camera_ray(&r->cam, px, py), BSDF_RADIANCE, 1024);
    diff_camera(&df, &r->cam, px, py);
    while (pa.depth < 1024 && path_next(r->scene, r->bvh, &pa, &v)) {
        diff_transfer(&df, pa.ray.d, &v);
        if (v.letter == PATH_D)
            return (double)radius_sample(&r->radius, diff_distance(&df, pa.ray.d));
        if (!path_scatter(&pa, &v, g))
            return 0;
        diff_scatter(&df, r->scene, &v, pa.ray.d);
    }
    return 0;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The typical beams of pixel (x, y): the R_0 of the lower and upper
 * quartile distances of TYPICAL_N rays spread uniformly over the pixel,
 * into q[0], q[1]. */
#define TYPICAL_N 256
static void typical_r0(const struct render *r, int x, int y, double q[2])
{
    double d[TYPICAL_N];
    int k, n = 0;
    for (k = 0; k < TYPICAL_N; k++) {
        struct rng g = rng_make(99, RNG_STREAM_TEST, (uint64_t)(y * r->w + x), (uint64_t)k);
        real u = rng_uniform(&g), v = rng_uniform(&g);
        double dk = chain_distance(r, (real)x + u, (real)y + v, &g);
        if (dk > 0)
            d[n++] = dk;
    }
    qsort(d, (size_t)n, sizeof d[0], cmp_double);
    q[0] = n ? radius_initial(&r->radius, d[n / 4], 1) : 0;
    q[1] = n ? radius_initial(&r->radius, d[3 * n / 4], 1) : 0;
}

/* The view down through the Cornell box's glass sphere: a few per cent of
 * a pixel's eye rays take the sphere's Fresnel reflection or pass near its
 * rim, with beams several times the pixel's typical one (up to the cap).
 * R_0 is fixed at a pixel's first hitpoint for every later iteration, so
 * it must be a typical beam's: between the R_0 of the pixel's lower and
 * upper quartile beams, give or take 1.5x, at every pixel of the caustic
 * region (--rect 5,6,14,14), seeds 1-4, after the first iteration at 1
 * spp.  (The median of 16 samples leaves the quartiles with probability
 * 2 P(Bin(16, 1/4) >= 8) = 5 %, one sample with 50 %; the 1.5x covers the
 * quartiles' own spread of distances there.) */
static void test_r0_samples(void)
{
    struct scene s;
    struct render r;
    struct render_opts o;
    struct err e;
    double worst = 1;
    int x, y, off = 0, n = 0, rc = 0;
    uint64_t sd;
    scene_init(&s);
    if (parse_scene_file("tests/ref/cornell_through_sphere.scene", &s, &e)) {
        TEST_ASSERT(0, "R0 samples: %s:%d: %s", e.file, e.line, e.msg);
        return;
    }
    s.width = s.height = 16; /* as --size 16x16 */
    render_opts_default(&o);
    o.threads = 2;
    o.spp = 1;
    o.photons_deposit = 1000;
    o.photons_emit = 20000;
    for (sd = 1; sd <= 4 && rc == 0; sd++) {
        o.seed = sd;
        rc = render_init(&r, &s, &o, &e) || render_iterate(&r, &e);
        for (y = 6; rc == 0 && y < 14; y++)
            for (x = 5; x < 14; x++) {
                size_t p = (size_t)y * (size_t)r.w + (size_t)x;
                double r0 = radius_initial(&r.radius, r.r0_dist[2 * p], r.r0_dist[2 * p + 1]);
                double t[2], q;
                if (!(r0 > 0))
                    continue; /* not decided yet: no sample reached a diffuse vertex */
                typical_r0(&r, x, y, t);
                q = r0 > t[1] ? r0 / t[1] : (r0 < t[0] ? t[0] / r0 : 1); /* off the quartiles */
                off += !(q < 1.5);
                worst = q > worst ? q : worst;
                n++;
            }
        render_free(&r);
    }
    printf("R0 samples: %d of %d pixel-seeds' R0 off the typical beams' by more than 1.5x, "
           "worst %.3g\n", off, n, worst);
    TEST_ASSERT(rc == 0 && n > 4 * 72 / 2 && off == 0, "R0 samples: %d of %d off by > 1.5x (worst %.3g)",
                off, n, worst);
    scene_free(&s);
}

/* The global schedule keeps R_0's own samples for every pass: they depend
 * on the pixel alone, so a slice that starts at iteration 5 takes the same
 * ones as a render that starts at 0, and a distance one pass took from its
 * own eye sample (where the samples found none) is gone before the next. */
static void test_global_keeps_samples(const char *path)
{
    struct scene s;
    struct render a, b;
    struct render_opts o;
    struct err e;
    size_t p, np, same = 0, kept = 0;
    int rc;
    scene_init(&s);
    if (parse_scene_file(path, &s, &e)) {
        TEST_ASSERT(0, "global R0: %s:%d: %s", e.file, e.line, e.msg);
        return;
    }
    s.width = s.height = 16;
    render_opts_default(&o);
    o.threads = 2;
    o.photons_deposit = 1000;
    o.photons_emit = 20000;
    o.radius_global = 1;
    rc = render_init(&a, &s, &o, &e) || render_iterate(&a, &e) || render_iterate(&a, &e) ||
         render_iterate(&a, &e);
    o.first_iteration = 5;
    rc = rc || render_init(&b, &s, &o, &e) || render_iterate(&b, &e);
    np = rc ? 0 : (size_t)a.w * (size_t)a.h;
    for (p = 0; p < np; p++) {
        same += a.r0_dist[2 * p] == b.r0_dist[2 * p] && a.r0_dist[2 * p + 1] == b.r0_dist[2 * p + 1];
        kept += a.r0_dist[2 * p + 1] == 1;
    }
    printf("global R0 (%s): %zu of %zu pixels' R0 the same after 3 passes from 0 and 1 from 5; "
           "%zu kept\n", path, same, np, kept);
    TEST_ASSERT(rc == 0 && np > 0 && same == np && kept > 0,
                "global R0: %zu of %zu the same, %zu kept", same, np, kept);
    if (rc == 0) {
        render_free(&a);
        render_free(&b);
    }
    scene_free(&s);
}

/* ---- the same lens in a render, against path tracing ------------------ */

static uint64_t seed = 1;
static const char *only; /* build/test_radius SEED NAME: that render only */

static double px_avg(const float *rgb, size_t i)
{
    return ((double)rgb[3 * i] + (double)rgb[3 * i + 1] + (double)rgb[3 * i + 2]) / 3;
}

/* The mean of the hybrid's caustic AOV over the pixels `in`, after `iters`
 * iterations of scene s, a photon pass ending at `deposit` stored or
 * 100 x `deposit` emitted photons; -1 on failure. */
static double hybrid_caustic(const struct scene *s, const unsigned char *in, int iters, int deposit)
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
    o.photons_deposit = deposit;
    o.photons_emit = 100 * deposit;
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

/* The hybrid's caustic AOV after 128 iterations of tests/ref/NAME.scene
 * against two independent path-traced halves of its caustic paths,
 * tests/ref/NAME_pt1.pfm and _pt2.pfm (tests/ref/README.md), over the
 * pixels where the halves' mean exceeds a fifth of its peak.  The
 * reference's standard error comes from the halves' difference; `std` is
 * the hybrid's own standard deviation of that region mean over seeds.
 * The two must agree within 3 %, and 3 % must be at least 3 combined
 * standard deviations. */
static void check_against_pt(const char *name, int deposit, double std)
{
    char path[3][128];
    struct scene s;
    struct img a, b;
    struct err e;
    unsigned char *in = NULL;
    double peak = 0, sum = 0, var = 0, ref, se, got;
    int i, n = 0, np;
    if (only && strcmp(only, name) != 0)
        return;
    snprintf(path[0], sizeof path[0], "tests/ref/%s.scene", name);
    snprintf(path[1], sizeof path[1], "tests/ref/%s_pt1.pfm", name);
    snprintf(path[2], sizeof path[2], "tests/ref/%s_pt2.pfm", name);
    scene_init(&s);
    if (parse_scene_file(path[0], &s, &e) || img_read_pfm(path[1], &a, &e) ||
        img_read_pfm(path[2], &b, &e)) {
        TEST_ASSERT(0, "%s: %s:%d: %s", name, e.file, e.line, e.msg);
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
    got = in && a.w == s.width && b.w == a.w && a.h == s.height ? hybrid_caustic(&s, in, 128, deposit) : -1;
    printf("%s: %d pixels, hybrid %.5g, PT %.5g (se %.2f %%): ratio %.4f\n", name, n, got, ref,
           100 * se, got / ref);
    TEST_ASSERT(3 * sqrt(se * se + std * std) <= 0.03, "%s: noise %.2f %%, %.2f %% too large for "
                "a 3 %% check", name, 100 * se, 100 * std);
    TEST_ASSERT(got > 0 && fabs(got / ref - 1) < 0.03, "%s: hybrid / PT %.4f", name, got / ref);
    free(in);
    img_free(&a);
    img_free(&b);
    scene_free(&s);
}

/* tests/ref/lens_caustic.scene: the ball lens of test_lens with the wall
 * nearer, 0.6 behind the pixel beams' focus, so that the beam there is 7x
 * narrower than the unfolded chain says; on the wall the sharp edge of a
 * caustic (a light through a glass pane), seen through the lens.  The
 * reference's standard error over the region is 0.43 %.  The hybrid's
 * region mean has a standard deviation of LENS_STD over seeds 1-8
 * (build/test_radius SEED lens_caustic: 0.972-0.999, mean 0.988, the rest
 * the kernel's own bias at 2 footprints); R_0 from the unfolded chain
 * reads 0.932-0.940 (seeds 1-4). */
#define LENS_STD 0.0079

/* The two views of scenes/cornell.scene behind its glass sphere, 32x32:
 * from above through it, and from the eye on its top down through it.
 * Over seeds 1-8 (build/test_radius SEED NAME) the first reads 0.980-1.006,
 * mean 0.990, the second 0.978-0.991, mean 0.985: the kernel's bias at 2
 * footprints on a caustic a few pixels across, which shrinks with
 * --radius (docs/verification.md, "The initial radius behind curved
 * glass"). */
#define THROUGH_STD 0.0081
#define ON_STD 0.0038

static void test_against_pt(void)
{
    check_against_pt("lens_caustic", 2000, LENS_STD);
    check_against_pt("cornell_through_sphere", 4000, THROUGH_STD);
    check_against_pt("cornell_camera_on_sphere", 4000, ON_STD);
}

int main(int argc, char **argv)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    if (argc > 1)
        seed = strtoull(argv[1], NULL, 10);
    if (argc > 2)
        only = argv[2];
    test_lens();
    test_convex_mirror();
    test_slab();
    test_r0_samples();
    test_global_keeps_samples("tests/ref/cornell_through_sphere.scene");
    test_global_keeps_samples("tests/ref/cornell_camera_trapped.scene");
    if (q && strcmp(q, "1") == 0)
        printf("radius: MCPM_TEST_QUICK=1, the render against PT skipped\n");
    else
        test_against_pt();
    return TEST_REPORT("radius");
}
