/* test_estimators.c -- the caustic estimate itself against answers that
 * owe nothing to mcpm's photon code:
 *   - closed forms: a small spherical light mirrored by a planar mirror onto
 *     a diffuse floor, and a point light at the centre of a lossless glass
 *     sphere above a floor (every ray leaves at normal incidence, so the
 *     floor gets I cos / d^2, as with no sphere at all) -- for the hybrid's
 *     caustic AOV and image and for SPPM, within 2 %;
 *   - N_e: the photon pass counts every emitted photon, checked against the
 *     solid angle a floor subtends (not against a number the test set);
 *   - an independent estimate: the hybrid's caustic AOV on Cornell's glass
 *     sphere against a long --pt-paths caustic render (tests/ref/);
 *   - the bias of the density estimate shrinks as the radius schedule of
 *     Eq. 1/2 says it must [Knaus & Zwicker 2011];
 *   - the two halves of MIS sum to one: PT under a large sphere light close
 *     to a floor, against the same closed form as the mirror;
 *   - photons that bounce many times (Russian roulette): an SPPM white
 *     furnace of albedo 0.8 against Le / (1 - a).
 * tools/ports/mutants.sh (make mutants) checks that these tests fail for
 * deliberate estimator errors (docs/verification.md).
 * Each tolerance states the noise measured over 8 seeds that it sits above.
 * MCPM_TEST_QUICK=1 (the sanitizer build) skips the statistical renders. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "render.h"
#include "test.h"

static int quick;
/* argv[1] overrides the seed: how the noise quoted at each tolerance was
 * measured (8 seeds). */
static uint64_t seed = 1;

static int load_text(struct scene *s, const char *text)
{
    struct err e;
    scene_init(s);
    if (parse_scene_string(text, "estimators.scene", s, &e)) {
        printf("parse: %s:%d: %s\n", e.file, e.line, e.msg);
        return -1;
    }
    return 0;
}

static double px_avg(const struct img *im, size_t i)
{
    const float *p = &im->rgb[3 * i];
    return ((double)p[0] + (double)p[1] + (double)p[2]) / 3;
}

/* Channel-averaged mean of image `im` over the pixel rectangle r[4] =
 * {x0, y0, x1, y1}. */
static double rect_mean(const struct img *im, const int r[4])
{
    double acc = 0;
    int x, y;
    for (y = r[1]; y < r[3]; y++)
        for (x = r[0]; x < r[2]; x++)
            acc += px_avg(im, (size_t)y * (size_t)im->w + (size_t)x);
    return acc / ((double)(r[2] - r[0]) * (double)(r[3] - r[1]));
}

/* The exact mean over the rectangle r of a floor (plane y = 0) radiance
 * L(x, z), integrated over each pixel with an 8x8 grid of camera rays. */
static double rect_oracle(const struct scene *s, const int r[4], double (*L)(double, double))
{
    struct camera cam;
    double acc = 0;
    int x, y, i, j;
    camera_init(&cam, &s->camera, s->width, s->height);
    for (y = r[1]; y < r[3]; y++)
        for (x = r[0]; x < r[2]; x++)
            for (j = 0; j < 8; j++)
                for (i = 0; i < 8; i++) {
                    struct ray ray = camera_ray(&cam, (real)((x + (i + 0.5) / 8)),
                                                (real)((y + (j + 0.5) / 8)));
                    double t = -(double)ray.o.y / (double)ray.d.y;
                    acc += L((double)ray.o.x + t * (double)ray.d.x,
                             (double)ray.o.z + t * (double)ray.d.z);
                }
    return acc / (64.0 * (double)(r[2] - r[0]) * (double)(r[3] - r[1]));
}

/* Render `iters` iterations; copies of the image and of AOV 0 (if asked
 * for) into im / aov (caller frees).  Returns 0 on success. */
static int render_run(const struct scene *s, const struct render_opts *o, int iters,
                      struct img *im, struct img *aov)
{
    struct render r;
    struct err e;
    int i, rc = 0;
    size_t bytes = (size_t)s->width * (size_t)s->height * 3 * sizeof(float);
    err_clear(&e);
    if (render_init(&r, s, o, &e)) {
        printf("render_init: %s\n", e.msg);
        render_free(&r);
        return -1;
    }
    for (i = 0; i < iters && rc == 0; i++)
        rc = render_iterate(&r, &e);
    if (rc == 0 && img_alloc(im, r.w, r.h, &e) == 0) {
        memcpy(im->rgb, r.image.rgb, bytes);
        if (aov && img_alloc(aov, r.w, r.h, &e) == 0)
            memcpy(aov->rgb, r.aov_image[0].rgb, bytes);
    }
    render_free(&r);
    return rc;
}

/* got/want within tol; the line printed is what the noise figures quoted
 * at each tolerance were measured from (8 seeds, argv[1]). */
static void check_ratio(const char *what, double got, double want, double tol)
{
    printf("%s: %.6g / %.6g\n", what, got, want);
    TEST_NEAR(got / want, 1, tol, what);
}

static struct render_opts opts(enum render_algo a, long deposit, long emit)
{
    struct render_opts o;
    render_opts_default(&o);
    o.algo = a;
    o.threads = 2;
    o.spp = 1;
    o.seed = seed;
    o.photons_deposit = deposit;
    o.photons_emit = emit;
    return o;
}

/* ---- closed form 1: a planar mirror ----------------------------------- */

/* A sphere light (radius MR_R, radiance MR_LE, centre (0, MR_H, 0)) under a
 * horizontal mirror at y = MR_M (reflectance MR_RHO_M) above a diffuse
 * floor y = 0 of albedo MR_RHO.  The camera looks straight down at the
 * floor around x = 2.5, where the mirror's image of the light (a sphere of
 * the same radiance at height 2 MR_M - MR_H) is seen through the middle of
 * the mirror, nowhere near the real light, and the floor seen via the
 * mirror lies beyond the floor's edge, so no path E D S D ... reaches the
 * pixels.  A sphere of radiance Le, radius r, centre at distance d from a
 * receiver whose normal makes angle theta with it (wholly above the
 * horizon) gives E = Le pi (r/d)^2 cos theta exactly. */
#define MR_R 0.1
#define MR_LE 40.0
#define MR_H 3.0
#define MR_M 4.0
#define MR_RHO 0.5
#define MR_RHO_M 0.9
static const char *mirror_text =
    "size 24 16\ncamera 2.5 2 0  2.5 0 0  1 0 0  53.130102\n"
    "material floor diffuse 0.5 0.5 0.5\nmaterial mirror mirror 0.9 0.9 0.9\n"
    "material lamp emissive 40 40 40\n"
    "use floor\nv 1 0 -2.5\nv 1 0 2.5\nv 4 0 2.5\nv 4 0 -2.5\nf 1 2 3 4\n"
    "use mirror\nv 0.1 4 -0.5\nv 0.9 4 -0.5\nv 0.9 4 0.5\nv 0.1 4 0.5\nf 5 6 7 8\n"
    "use lamp\nsphere 0 3 0 0.1\n";

static double sphere_irradiance(double x, double z, double cy, double Le, double r)
{
    double d2 = x * x + z * z + cy * cy;
    return Le * MCPM_PI * r * r / d2 * (cy / sqrt(d2));
}

static double mirror_caustic_L(double x, double z)
{
    return MR_RHO / MCPM_PI * MR_RHO_M * sphere_irradiance(x, z, 2 * MR_M - MR_H, MR_LE, MR_R);
}

static double mirror_all_L(double x, double z)
{
    return mirror_caustic_L(x, z) + MR_RHO / MCPM_PI * sphere_irradiance(x, z, MR_H, MR_LE, MR_R);
}

/* Measured over 8 seeds: std of the region means 0.5 % (caustic AOV),
 * 0.4 % (hybrid image), 0.3 % (SPPM), their means within 0.3 % of the
 * closed form; the kernel bias of R0 = 2 footprints = 0.25 on this smooth
 * irradiance is below 0.1 %.  So 2 % is 4 sigma, and a 5 % error fails. */
static void test_mirror(void)
{
    static const int reg[4] = {2, 2, 22, 14};
    struct scene s;
    struct img im, aov;
    struct render_opts o = opts(RENDER_HYBRID, 1 << 30, 200000);
    double want_c, want_all;
    if (quick || load_text(&s, mirror_text))
        return;
    want_c = rect_oracle(&s, reg, mirror_caustic_L);
    want_all = rect_oracle(&s, reg, mirror_all_L);
    o.naov = 1;
    o.aov_expr[0] = "caustic";
    o.spp = 4;
    if (render_run(&s, &o, 24, &im, &aov) == 0) {
        check_ratio("mirror: hybrid caustic AOV", rect_mean(&aov, reg), want_c, 0.02);
        check_ratio("mirror: hybrid image", rect_mean(&im, reg), want_all, 0.02);
        img_free(&im);
        img_free(&aov);
    }
    o = opts(RENDER_SPPM, 1 << 30, 200000);
    if (render_run(&s, &o, 24, &im, NULL) == 0) {
        check_ratio("mirror: sppm image", rect_mean(&im, reg), want_all, 0.02);
        img_free(&im);
    }
    scene_free(&s);
}

/* ---- closed form 2: a point light at the centre of a glass sphere ----- */

/* Every ray from the centre meets the sphere at normal incidence: the part
 * F = ((n-1)/(n+1))^2 reflected goes back through the centre and leaves on
 * the opposite side, and so on; with no absorption (tint 1) the sums
 * (1-F)(1 + F + F^2 + ...) = 1 and the light is isotropic, so the sphere
 * changes nothing: the floor (albedo GL_RHO) gets E = I cos / d^2 from a
 * point light of intensity I (W/sr; mcpm emits 4 pi I).  Light the floor
 * sends back up and the sphere returns (E D S+ D ... paths) is below
 * 0.2 % here: the sphere covers (0.3/1.5)^2 = 4 % of the floor's projected
 * hemisphere and returns only its Fresnel reflections (< 10 %) of that. */
#define GL_H 1.5
#define GL_I 2.0
#define GL_RHO 0.5
static const char *glass_text =
    "size 32 32\ncamera 0 1 0  0 0 0  1 0 0  90\n"
    "material floor diffuse 0.5 0.5 0.5\nmaterial glass glass 1.5\n"
    "use floor\nv -3 0 -3\nv -3 0 3\nv 3 0 3\nv 3 0 -3\nf 1 2 3 4\n"
    "use glass\nsphere 0 1.5 0 0.3\npointlight 0 1.5 0  2 2 2\n";

static double glass_L(double x, double z)
{
    double d2 = x * x + z * z + GL_H * GL_H;
    return GL_RHO / MCPM_PI * GL_I * (GL_H / sqrt(d2)) / d2;
}

/* Measured over 8 seeds: std 0.13 % of the region mean, mean within 0.1 %
 * of the closed form (hybrid and SPPM store the same photons here, all
 * paths being L S+ ...: both are checked, as either may be broken alone). */
static void test_glass_centre(void)
{
    static const int reg[4] = {2, 2, 30, 30};
    struct scene s;
    struct img im;
    int a;
    if (quick || load_text(&s, glass_text))
        return;
    for (a = 0; a < 2; a++) {
        struct render_opts o = opts(a ? RENDER_SPPM : RENDER_HYBRID, 1 << 30, 60000);
        if (render_run(&s, &o, 24, &im, NULL) == 0) {
            check_ratio(a ? "glass centre: sppm image" : "glass centre: hybrid image",
                        rect_mean(&im, reg), rect_oracle(&s, reg, glass_L), 0.02);
            img_free(&im);
        }
    }
    scene_free(&s);
}

/* N_e is every photon emitted, stored or not: with the same point light in
 * the sphere, a photon's first diffuse hit (store filter L S* D) is on the
 * floor, a square of half-side a at distance h, with the probability of
 * its solid angle, 4 asin(a^2 / (a^2 + h^2)) / (4 pi) = 0.295 here.  Both
 * ways a pass can end are checked: the emit cap and the deposit cap. */
static void test_emitted_count(void)
{
    struct scene s;
    struct bvh *b = NULL;
    struct light_set ls;
    struct pathexpr store;
    struct sched *pool;
    struct photon_map pm;
    struct photon_pass po;
    struct err e;
    double p = 4 * asin(0.8) / (4 * MCPM_PI), frac, sigma;
    if (load_text(&s, glass_text) || bvh_build(&s, &b, &e) || light_build(&s, &ls, &e) ||
        pathexpr_compile("LS*D", &store, &e) || sched_create(&pool, 2, &e)) {
        TEST_ASSERT(0, "N_e setup");
        return;
    }
    photon_map_init(&pm);
    memset(&po, 0, sizeof po);
    po.scene = &s;
    po.bvh = b;
    po.lights = &ls;
    po.store = &store;
    po.seed = 3;
    po.pm = &pm;
    po.max_depth = 1024;
    po.rr_depth = 3;
    po.deposit_max = 1 << 30;
    po.emit_max = 60000;
    photon_run(&po, 0, pool, &e);
    TEST_ASSERT(pm.emitted == 60000, "N_e at the emit cap: %ld of 60000", pm.emitted);
    frac = (double)pm.n / (double)pm.emitted;
    sigma = sqrt(p * (1 - p) / (double)pm.emitted); /* binomial: 0.6 % of p */
    TEST_NEAR(frac, p, 4 * sigma, "stored / N_e = the floor's solid angle (emit cap)");
    po.deposit_max = 5000;
    photon_run(&po, 1, pool, &e);
    frac = (double)pm.n / (double)pm.emitted;
    sigma = sqrt(p * (1 - p) / (double)pm.emitted);
    TEST_NEAR(frac, p, 4 * sigma, "stored / N_e = the floor's solid angle (deposit cap)");
    photon_map_free(&pm);
    sched_destroy(pool);
    pathexpr_free(&store);
    light_free(&ls);
    bvh_free(b);
    scene_free(&s);
}

/* ---- the bias shrinks as the radius schedule says --------------------- */

/* Mean over the rectangle r of R^2 of the radius each pixel gathered with
 * in the pass just run: R^2 before the pass, or for a pixel's first pass
 * the initial radius (the first update with photons multiplies it by
 * exactly alpha, as N was 0). */
static double used_r2(const struct render *r, const int reg[4], const double *before)
{
    double acc = 0;
    int x, y;
    for (y = reg[1]; y < reg[3]; y++)
        for (x = reg[0]; x < reg[2]; x++) {
            size_t i = (size_t)y * (size_t)r->w + (size_t)x;
            const struct sppm_pixel *px = &r->ppm.px[i];
            acc += before[i] > 0 ? before[i] : px->N > 0 ? px->R2 / r->opt.alpha : px->R2;
        }
    return acc / ((double)(reg[2] - reg[0]) * (double)(reg[3] - reg[1]));
}

/* Relative kernel bias of pass k at the peak of E = I cos / d^2 (a point
 * at height h): the mean of E over a disc of radius R on the floor is
 * E(0) 2 (h/R)^2 (1 - h / sqrt(h^2 + R^2)). */
static double peak_bias(double R2)
{
    return 2 * GL_H * GL_H / R2 * (1 - GL_H / sqrt(GL_H * GL_H + R2)) - 1;
}

/* The progressive estimate after n passes is the mean of the passes'
 * estimates, pass k gathering with radius R_k (Eq. 5 rescales tau so that
 * L_n = (1/n) sum_k Phi_k / (pi R_k^2 N_pass)) [Knaus & Zwicker 2011]:
 * its bias is (1/n) sum_k b(R_k), and R_n^2 ~ n^(alpha-1) [Hachisuka et
 * al. 2008], so a fourfold n shrinks R^2 by 4^(alpha-1).  A large initial
 * radius (24 pixel footprints, R0 ~ h: b = -41 % at the first pass) on the
 * 4x4 pixels at the peak makes the bias large against the noise of two
 * seconds of photons.  Measured over 8 seeds, bias / predicted is 0.96,
 * 0.99, 0.99 at 16, 64, 256 passes with a std of 1 %, 4 %, 2 % (15 % is
 * the tolerance), and the exponent of R^2 from 64 to 256 is -0.31 (alpha
 * = 0.7; alpha^2 in Eq. 1/2 would give -0.51, alpha = 1 in Eq. 1 -0.23). */
static void test_bias_schedule(void)
{
    static const int reg[4] = {14, 14, 18, 18};
    static const int at[3] = {16, 64, 256};
    struct scene s;
    struct render r;
    struct err e;
    struct render_opts o = opts(RENDER_HYBRID, 1 << 30, 7500);
    double *before, want, sum_b = 0, bias[3], pred[3], r2[3];
    int it, k = 0;
    size_t i, n;
    if (quick || load_text(&s, glass_text))
        return;
    o.radius_scale = 24;
    want = rect_oracle(&s, reg, glass_L);
    n = (size_t)s.width * (size_t)s.height;
    before = calloc(n, sizeof *before);
    if (!before || render_init(&r, &s, &o, &e)) {
        TEST_ASSERT(0, "bias schedule: init");
        free(before);
        scene_free(&s);
        return;
    }
    /* without it there are no per-pixel statistics to read */
    TEST_ASSERT(r.an.run_photons, "bias schedule: the photon pass runs (%s)", r.an.why);
    for (it = 1; r.an.run_photons && it <= at[2]; it++) {
        for (i = 0; i < n; i++)
            before[i] = r.ppm.px[i].R2;
        if (render_iterate(&r, &e))
            break;
        sum_b += peak_bias(used_r2(&r, reg, before));
        if (it == at[k]) {
            bias[k] = rect_mean(&r.image, reg) / want - 1;
            pred[k] = sum_b / it;
            r2[k] = used_r2(&r, reg, before);
            printf("bias schedule: %d iterations: bias %+.5f predicted %+.5f, R^2 %.5f\n", it,
                   bias[k], pred[k], r2[k]);
            k++;
        }
    }
    TEST_ASSERT(k == 3, "bias schedule: rendered");
    if (k == 3) {
        TEST_ASSERT(bias[0] < -0.05, "a bias to measure at 16 iterations (%g)", bias[0]);
        TEST_ASSERT(bias[0] < bias[1] && bias[1] < bias[2] && bias[2] < 0,
                    "bias shrinks: %g, %g, %g", bias[0], bias[1], bias[2]);
        for (k = 0; k < 3; k++)
            TEST_NEAR(bias[k], pred[k], 0.15 * fabs(pred[k]), "bias == mean kernel bias of R_k");
        TEST_NEAR(log(r2[2] / r2[1]) / log(4.0), o.alpha - 1, 0.05,
                  "R^2 ~ n^(alpha-1) from 64 to 256 iterations");
    }
    render_free(&r);
    free(before);
    scene_free(&s);
}

/* ---- the two halves of MIS: a large sphere light close to a floor ----- */

/* Path tracing alone (no photons): the floor under a sphere light of
 * radius 1 whose centre is 1.5 above it gets E = Le pi (r/d)^2 cos
 * exactly.  Seen from so close, NEE (uniform points on the sphere, half of
 * them on its far side) and cosine-sampled BSDF rays have pdfs of the same
 * order, so the weights of the two halves must sum to 1 where both apply:
 * balance weights in one half and power weights in the other do not.
 * Measured over 8 seeds: std 0.2 % of the region mean, mean within 0.1 %
 * of the closed form; balance weights in the NEE half read +9 %. */
static double big_sphere_L(double x, double z)
{
    return 0.5 / MCPM_PI * sphere_irradiance(x, z, 1.5, 2.0, 1.0);
}

static void test_mis_halves(void)
{
    static const int reg[4] = {0, 0, 16, 16};
    static const char *text =
        "size 16 16\ncamera 0 0.4 0  0 0 0  1 0 0  90\n"
        "material floor diffuse 0.5 0.5 0.5\nmaterial lamp emissive 2 2 2\n"
        "use floor\nv -3 0 -3\nv -3 0 3\nv 3 0 3\nv 3 0 -3\nf 1 2 3 4\n"
        "use lamp\nsphere 0 1.5 0 1\n";
    struct scene s;
    struct img im;
    struct render_opts o = opts(RENDER_PT, 0, 0);
    if (quick || load_text(&s, text))
        return;
    o.spp = 64;
    if (render_run(&s, &o, 16, &im, NULL) == 0) {
        check_ratio("mis: pt floor under a big sphere light", rect_mean(&im, reg),
                    rect_oracle(&s, reg, big_sphere_L), 0.02);
        img_free(&im);
    }
    scene_free(&s);
}

/* ---- photons that bounce many times: an SPPM white furnace ------------ */

/* Inside a closed diffuse sphere of albedo a emitting Le everywhere the
 * radiance is Le / (1 - a) [Pharr et al. 2016]; for SPPM every diffuse
 * vertex is a photon vertex, so with a = 0.8 a tenth of the answer comes
 * from photons past bounce 10, all of them through Russian roulette.  The
 * photon halves of test_render's furnaces have a = 0.5, where a roulette
 * without the division costs only 3 %; here it costs 18 %.  The gather
 * radius is a quarter of a footprint (R0 = 0.6 on a sphere of radius 10):
 * at the default 2 footprints (R0 = 5) photons near the rim of the gather
 * ball arrive below the hitpoint's tangent plane, where f_r = 0, and the
 * estimate reads 1.2 % low -- a kernel bias of curved surfaces that
 * shrinks with R, not what this test is for.  Measured over 8 seeds: std
 * 0.16 % of the image mean, mean within 0.03 % of Le / (1 - a). */
static void test_sppm_furnace(void)
{
    static const char *text = "size 8 8\ncamera 0 0 0  0 0 1  0 1 0  90\n"
                              "material wall diffuse 0.8 0.8 0.8 emit 1 1 1 twosided\n"
                              "use wall\nsphere 0 0 0 10\n";
    static const int reg[4] = {0, 0, 8, 8};
    struct scene s;
    struct img im;
    struct render_opts o = opts(RENDER_SPPM, 1 << 30, 20000);
    if (quick || load_text(&s, text))
        return;
    o.radius_scale = 0.25;
    if (render_run(&s, &o, 16, &im, NULL) == 0) {
        check_ratio("furnace: sppm, albedo 0.8", rect_mean(&im, reg), 1 / (1 - 0.8), 0.02);
        img_free(&im);
    }
    scene_free(&s);
}

/* ---- an independent estimate: Cornell's glass-sphere caustic ---------- */

/* The hybrid's caustic AOV (photons) against PT's --pt-paths caustic (eye
 * paths that must hit the lamp through the glass by BSDF sampling): two
 * estimators sharing nothing but the scene and the BSDFs.  The reference
 * is precomputed (tests/ref/README.md) with a relative error of its region
 * mean below 0.1 %; the region is the pixels where the reference exceeds
 * a fifth of its peak.  Measured over 8 seeds: the hybrid's region mean is
 * 0.9 % below PT (the kernel bias of the blur of a peaked caustic at 128
 * iterations of 5,000 stored photons) with a std of 0.5 %: 3 % is 4 sigma
 * beyond that. */
static void test_cornell_caustic(void)
{
    struct scene s;
    struct img ref, im, aov;
    struct err e;
    struct render_opts o = opts(RENDER_HYBRID, 5000, 400000);
    double peak = 0, sr = 0, sh = 0;
    size_t i, n, npix = 0;
    if (quick)
        return;
    scene_init(&s);
    if (parse_scene_file("tests/ref/cornell_caustic.scene", &s, &e) ||
        img_read_pfm("tests/ref/cornell_caustic_pt.pfm", &ref, &e)) {
        TEST_ASSERT(0, "cornell caustic: %s:%d: %s", e.file, e.line, e.msg);
        scene_free(&s);
        return;
    }
    o.naov = 1;
    o.aov_expr[0] = "caustic";
    n = (size_t)ref.w * (size_t)ref.h;
    for (i = 0; i < n; i++)
        if (px_avg(&ref, i) > peak)
            peak = px_avg(&ref, i);
    if (ref.w == s.width && ref.h == s.height && render_run(&s, &o, 128, &im, &aov) == 0) {
        for (i = 0; i < n; i++)
            if (px_avg(&ref, i) > 0.2 * peak) {
                sr += px_avg(&ref, i);
                sh += px_avg(&aov, i);
                npix++;
            }
        printf("cornell caustic: %lu pixels in the region\n", (unsigned long)npix);
        check_ratio("cornell: hybrid caustic AOV vs PT", sh / (double)npix, sr / (double)npix,
                    0.03);
        img_free(&im);
        img_free(&aov);
    } else {
        TEST_ASSERT(0, "cornell caustic: reference %dx%d, scene %dx%d", ref.w, ref.h, s.width,
                    s.height);
    }
    img_free(&ref);
    scene_free(&s);
}

int main(int argc, char **argv)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    quick = q && strcmp(q, "1") == 0;
    if (argc > 1)
        seed = strtoull(argv[1], NULL, 10);
    if (quick)
        printf("estimators: MCPM_TEST_QUICK=1, statistical renders skipped\n");
    test_mirror();
    test_glass_centre();
    test_emitted_count();
    test_mis_halves();
    test_sppm_furnace();
    test_bias_schedule();
    test_cornell_caustic();
    return TEST_REPORT("estimators");
}
