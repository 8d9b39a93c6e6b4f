/* test_variance.c -- the error bars of --variance (bars_variance,
 * bars_photon_variance, bars_photon_replicates) against the truth: the
 * empirical per-pixel variance of the image across 32 renders that
 * differ only in --seed.  q = (the empirical variance, summed) / (the
 * mean estimated variance, summed), 1 when the error bars are right,
 * above 1 when they are too small; each case checks it
 * - on the whole image: within 20 % for pt (error bars good to a fifth
 *   in variance; eight independent 32-seed batches gave 1.015-1.100),
 *   [0.8, 1.3] for the hybrid (well inside the factor of 2 that would
 *   mislead a comparison; 0.999-1.185 measured, sd 0.06), [0.85, 1.25] on
 *   the caustic close-up;
 * - on each 8x8 block of the whole box (its noisiest pixels dominate a
 *   block, so the bounds are wider);
 * - next to the noisiest 3 % of the pixels (the light's rim), where a
 *   window that lets the rim set its neighbours' level made them 1.40
 *   (pt) and 1.44 (hybrid); at most 1.25;
 * - the median of z^2 = (value - mean)^2 / (estimated variance): error
 *   bars right on average but noisy pixel by pixel (one pixel's v_rep
 *   alone) raise it, 1.02 -> 1.64 (pt), 0.56 -> 0.86 (hybrid); PT's
 *   caustics are rare bright samples, so its median sits above a
 *   normal's 0.45 even when right;
 * - at an odd number of iterations, where the replicates' shares differ
 *   (swapping them gave q 0.14);
 * - per pixel where rare bright paths dominate (two lights 1000x apart in
 *   power; PT through the glass ball): the coverage of the pixels not
 *   marked untrusted, the share of pixel-renders inside their nominal
 *   95 % interval (COV_LO), with few marked (FLAG_HI).  Each pixel's own
 *   spike instead of its window's mean gave 0.57 and 0.65; on each 8x8
 *   block, q as on the whole box (a window counting every pixel lends
 *   the bright room's variance to the dim one: a block at 0.14).
 * Measured figures and the mutants the test kills: docs/error-bars.md.
 *
 * MCPM_TEST_QUICK=1 (the sanitizer build) renders 8 seeds of the first
 * case and of the two-light scene only. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "render.h"
#include "test.h"

#define SEEDS 32
/* Under MCPM_TEST_QUICK: 16 renders.  The PT case with rare caustic paths
 * is heavy-tailed, and 8 renders gave its q between 0.75 and 0.85
 * depending on the image, against 0.98-1.00 with 32: too few to hold
 * [0.8, 1.2]. */
#define QUICK_SEEDS 16

/* Per-pixel coverage where rare bright paths dominate (coverage_figure):
 * at least COV_LO of the trusted pixel-renders inside their nominal 95 %
 * interval (the seeds' own spread as the error bar gives 0.93-0.94 with
 * 16 seeds; what is left below it are pixels near which no rare path has
 * been seen yet: docs/error-bars.md), with at most FLAG_HI of them marked
 * untrusted, so that marking everything cannot pass. */
#define COV_LO 0.85
#define FLAG_HI 0.25

/* One case: what is rendered, and the bounds its figures must meet (a
 * bound of 0 is not checked). */
struct vcase {
    const char *path;
    enum render_algo algo;
    int size, iters;
    double lo, hi;    /* q of the whole image */
    double blo, bhi;  /* q of each BLOCK x BLOCK block */
    double near_hi;   /* q next to the noisiest pixels */
    double zmed_hi;   /* the median z^2 */
    int rel;          /* --stats' relative RMSE against the measured one */
    int seeds;        /* renders (0: SEEDS) */
    double cov_lo;    /* per-pixel coverage of the trusted pixels */
    double flag_hi;   /* share of the pixel-renders marked untrusted */
    int quick;        /* also under MCPM_TEST_QUICK */
};

struct figures {
    double q, qmin, qmax, qnear, zmed, rel_est, rel_emp, cov, flagged, oracle;
};

static int quick(void)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    return q && strcmp(q, "1") == 0;
}

/* Render `seeds` seeds of the case into img[], var[] (the magnitude) and
 * flag[] (1 where bars_variance marked the value untrusted, by its
 * sign), seeds * n values each; 0 or -1. */
static int render_seeds(const struct vcase *vc, int seeds, double *img, double *var,
                        unsigned char *flag, double *rel)
{
    size_t k, n = (size_t)vc->size * (size_t)vc->size * 3;
    int seed, i, rc = 0;
    for (seed = 0; rc == 0 && seed < seeds; seed++) {
        struct scene s;
        struct render r;
        struct render_opts o;
        struct err e;
        render_opts_default(&o);
        o.algo = vc->algo;
        o.seed = (uint64_t)seed + 1;
        o.threads = 2;
        o.variance = 1;
        o.photons_deposit = 1000;
        o.photons_emit = 20000;
        if ((rc = parse_scene_file(vc->path, &s, &e)) != 0) {
            printf("%s: %s\n", vc->path, e.msg);
            break;
        }
        s.width = s.height = vc->size;
        rc = render_init(&r, &s, &o, &e);
        for (i = 0; rc == 0 && i < vc->iters; i++)
            rc = render_iterate(&r, &e);
        for (k = 0; rc == 0 && k < n; k++) {
            img[(size_t)seed * n + k] = (double)r.image.rgb[k];
            var[(size_t)seed * n + k] = fabs((double)r.variance.rgb[k]);
            flag[(size_t)seed * n + k] = signbit(r.variance.rgb[k]) != 0;
        }
        if (rc == 0)
            *rel += render_rel_rmse_estimate(&r) / seeds;
        render_free(&r);
        scene_free(&s);
    }
    return rc;
}

/* Value k's empirical variance across the seeds and mean estimated
 * variance (emp[k], est[k]) and mean over the seeds (mu[k]). */
static void value_figures(const double *img, const double *var, size_t n, int seeds,
                          double *emp, double *est, double *mu)
{
    size_t k;
    int s;
    for (k = 0; k < n; k++) {
        double m = 0, e = 0, v = 0;
        for (s = 0; s < seeds; s++)
            m += img[(size_t)s * n + k] / seeds;
        for (s = 0; s < seeds; s++) {
            double d = img[(size_t)s * n + k] - m;
            e += d * d / (seeds - 1);
            v += var[(size_t)s * n + k] / seeds;
        }
        emp[k] = e;
        est[k] = v;
        mu[k] = m;
    }
}

/* q of the BLOCK x BLOCK blocks: their least and largest. */
#define BLOCK 8
static void block_figures(const double *emp, const double *est, int size, struct figures *f)
{
    int bx, by, x, y, c, nb = size % BLOCK ? 0 : size / BLOCK;
    f->qmin = 1e300;
    f->qmax = 0;
    for (by = 0; by < nb; by++)
        for (bx = 0; bx < nb; bx++) {
            double be = 0, bv = 0;
            for (y = by * BLOCK; y < (by + 1) * BLOCK; y++)
                for (x = bx * BLOCK; x < (bx + 1) * BLOCK; x++)
                    for (c = 0; c < 3; c++) {
                        size_t k = ((size_t)y * (size_t)size + (size_t)x) * 3 + (size_t)c;
                        be += emp[k];
                        bv += est[k];
                    }
            f->qmin = be / bv < f->qmin ? be / bv : f->qmin;
            f->qmax = be / bv > f->qmax ? be / bv : f->qmax;
        }
}

/* q next to the noisiest pixels: "hot" are the NEAR_HOT share of the
 * pixels with the largest empirical variance (the light's rim on the
 * Cornell box), "near" those within NEAR_PX pixels of one, not hot
 * themselves.  That is where a window shared with the hot pixels would
 * set a wrong level (compose.c, window_kappa). */
#define NEAR_HOT 0.03
#define NEAR_PX 2
static int cmp_desc(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? 1 : x > y ? -1 : 0;
}

static double near_figure(const double *emp, const double *est, int size)
{
    size_t np = (size_t)size * (size_t)size, p;
    double *pe = malloc(np * sizeof *pe), *sorted = malloc(np * sizeof *sorted), cut, e = 0, v = 0;
    int x, y, i, j;
    for (p = 0; pe && sorted && p < np; p++)
        sorted[p] = pe[p] = emp[3 * p] + emp[3 * p + 1] + emp[3 * p + 2];
    if (!pe || !sorted) {
        free(pe);
        free(sorted);
        return -1;
    }
    qsort(sorted, np, sizeof *sorted, cmp_desc);
    cut = sorted[(size_t)(NEAR_HOT * (double)np)];
    for (y = 0; y < size; y++)
        for (x = 0; x < size; x++) {
            int near = 0;
            if (pe[(size_t)y * (size_t)size + (size_t)x] > cut)
                continue;
            for (j = y - NEAR_PX; j <= y + NEAR_PX; j++)
                for (i = x - NEAR_PX; i <= x + NEAR_PX; i++)
                    near |= i >= 0 && i < size && j >= 0 && j < size &&
                            pe[(size_t)j * (size_t)size + (size_t)i] > cut;
            p = (size_t)y * (size_t)size + (size_t)x;
            e += near ? emp[3 * p] + emp[3 * p + 1] + emp[3 * p + 2] : 0;
            v += near ? est[3 * p] + est[3 * p + 1] + est[3 * p + 2] : 0;
        }
    free(pe);
    free(sorted);
    return v > 0 ? e / v : -1;
}

/* The median over seeds and values of z^2 = (value - mean)^2 / (its
 * estimated variance) * s / (s - 1): near 0.45 (a chi-square's median)
 * when each pixel's error bar is right and its noise near normal; larger
 * when the error bars are right on average but noisy pixel by pixel. */
static double zmed_figure(const double *img, const double *var, const double *mu, size_t n,
                          int seeds)
{
    size_t k, m = 0, ns = (size_t)seeds;
    double *z = malloc(ns * n * sizeof *z), r;
    int s;
    for (k = 0; z && k < n; k++)
        for (s = 0; s < seeds; s++) {
            double d = img[(size_t)s * n + k] - mu[k], v = var[(size_t)s * n + k];
            if (v > 0 && isfinite(v))
                z[m++] = d * d / v * seeds / (seeds - 1);
        }
    if (!z || m == 0) {
        free(z);
        return -1;
    }
    qsort(z, m, sizeof *z, cmp_desc);
    r = z[m / 2];
    free(z);
    return r;
}

/* Per-pixel coverage: the share of the trusted (value, seed) pairs with
 * z^2 <= 1.96^2, z^2 as in zmed_figure (the factor s / (s - 1): the mean
 * over the seeds, which stands in for the truth, holds the value itself,
 * so value - mean has variance (s - 1) / s of the value's), into f->cov;
 * the share marked untrusted into f->flagged.  0.95 when each error bar
 * is right and the noise near normal.  f->oracle: the same over all
 * pairs with the seeds' own spread emp[k] as the error bar, the best a
 * per-pixel estimate could do with these seeds. */
static void coverage_figure(const double *img, const double *var, const unsigned char *flag,
                            const double *mu, const double *emp, size_t n, int seeds,
                            struct figures *f)
{
    size_t k, in = 0, trusted = 0, oracle = 0, ns = (size_t)seeds;
    int s;
    for (k = 0; k < n; k++)
        for (s = 0; s < seeds; s++) {
            double d = img[(size_t)s * n + k] - mu[k], v = var[(size_t)s * n + k];
            oracle += d * d * seeds <= 1.96 * 1.96 * emp[k] * (seeds - 1);
            if (flag[(size_t)s * n + k])
                continue;
            trusted++;
            in += d * d * seeds <= 1.96 * 1.96 * v * (seeds - 1);
        }
    f->cov = trusted ? (double)in / (double)trusted : 0;
    f->flagged = 1 - (double)trusted / (double)(ns * n);
    f->oracle = (double)oracle / (double)(ns * n);
}

static int measure(const struct vcase *vc, int seeds, struct figures *f)
{
    size_t k, n = (size_t)vc->size * (size_t)vc->size * 3, ns = (size_t)seeds;
    double *img = calloc(ns * n, sizeof *img), *var = calloc(ns * n, sizeof *var);
    unsigned char *flag = calloc(ns * n, 1);
    double *emp = calloc(n, sizeof *emp), *est = calloc(n, sizeof *est), *mu = calloc(n, sizeof *mu);
    double se = 0, sv = 0, sm = 0;
    int rc = -1;
    if (img && var && flag && emp && est && mu)
        rc = render_seeds(vc, seeds, img, var, flag, &f->rel_est);
    if (rc == 0) {
        value_figures(img, var, n, seeds, emp, est, mu);
        for (k = 0; k < n; k++) {
            se += emp[k];
            sv += est[k];
            sm += mu[k] / (double)n;
        }
        f->q = se / sv;
        f->rel_emp = sqrt(se / (double)n) / sm;
        block_figures(emp, est, vc->size, f);
        f->qnear = near_figure(emp, est, vc->size);
        f->zmed = zmed_figure(img, var, mu, n, seeds);
        coverage_figure(img, var, flag, mu, emp, n, seeds, f);
    }
    free(flag);
    free(img);
    free(var);
    free(emp);
    free(est);
    free(mu);
    return rc;
}

static void check(const struct vcase *vc)
{
    int seeds = quick() ? QUICK_SEEDS : vc->seeds ? vc->seeds : SEEDS;
    const char *a = render_algo_name(vc->algo);
    struct figures f = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    int rc = measure(vc, seeds, &f);
    printf("variance %s %s %dx%d, %d iterations, %d seeds: q = empirical / estimated = %.3f "
           "(blocks %.2f .. %.2f, near the noisiest %.3f), median z2 %.3f; relative RMSE "
           "estimated %.4f, measured %.4f; coverage of the trusted %.3f, untrusted %.3f "
           "(oracle %.3f)\n",
           a, vc->path, vc->size, vc->size, vc->iters, seeds, f.q, f.qmin, f.qmax, f.qnear, f.zmed,
           f.rel_est, f.rel_emp, f.cov, f.flagged, f.oracle);
    TEST_ASSERT(rc == 0 && f.q >= vc->lo && f.q <= vc->hi, "%s %s: q %.3f, want [%.2f, %.2f]", a,
                vc->path, f.q, vc->lo, vc->hi);
    TEST_ASSERT(vc->bhi == 0 || (f.qmin >= vc->blo && f.qmax <= vc->bhi),
                "%s %s: blocks' q %.2f .. %.2f, want [%.2f, %.2f]", a, vc->path, f.qmin, f.qmax,
                vc->blo, vc->bhi);
    TEST_ASSERT(vc->near_hi == 0 || (f.qnear > 0 && f.qnear <= vc->near_hi),
                "%s %s: q next to the noisiest pixels %.3f, want <= %.2f", a, vc->path, f.qnear,
                vc->near_hi);
    TEST_ASSERT(vc->zmed_hi == 0 || (f.zmed > 0 && f.zmed <= vc->zmed_hi),
                "%s %s: median z2 %.3f, want <= %.2f", a, vc->path, f.zmed, vc->zmed_hi);
    TEST_ASSERT(!vc->rel || (f.rel_est > 0 && fabs(f.rel_est / f.rel_emp - 1) < 0.2),
                "%s %s: --stats' relative RMSE %.4f vs measured %.4f", a, vc->path, f.rel_est,
                f.rel_emp);
    TEST_ASSERT(vc->cov_lo == 0 || f.cov >= vc->cov_lo,
                "%s %s: per-pixel coverage of the trusted %.3f, want >= %.2f", a, vc->path, f.cov,
                vc->cov_lo);
    TEST_ASSERT(vc->flag_hi == 0 || f.flagged <= vc->flag_hi,
                "%s %s: %.3f of the pixel-renders untrusted, want <= %.2f", a, vc->path, f.flagged,
                vc->flag_hi);
}

int main(void)
{
    /* path, algorithm, size, iterations; q whole, blocks, near the rim, median
     * z2; --stats' RMSE; seeds, coverage, marked; quick */
    static const struct vcase cases[] = {
        {"tests/ref/cornell_caustic.scene", RENDER_PT, 16, 16, 0.8, 1.2, 0, 0, 0, 0, 1, 0, 0, 0, 1},
        {"tests/ref/cornell_caustic.scene", RENDER_HYBRID, 16, 16, 0.85, 1.25, 0, 0, 0, 0, 1, 0, 0, 0,
         0},
        {"scenes/cornell.scene", RENDER_PT, 32, 16, 0.8, 1.2, 0.7, 1.5, 1.25, 1.3, 1, 0, 0, 0, 0},
        {"scenes/cornell.scene", RENDER_HYBRID, 32, 16, 0.8, 1.3, 0.6, 1.7, 1.25, 0.7, 0, 0, 0, 0, 0},
        {"scenes/cornell.scene", RENDER_HYBRID, 32, 15, 0.8, 1.3, 0, 0, 0, 0, 0, 0, 0, 0, 0},
        /* rare bright paths: per-pixel coverage, few pixels marked; the blocks'
         * bounds are the whole box's (hybrid): a window that lends the bright
         * room's variance to the dim one beside it made a block 0.14 */
        {"tests/ref/two_lights.scene", RENDER_PT, 32, 64, 0.8, 1.2, 0.6, 1.7, 0, 0, 0, 16,
         COV_LO, FLAG_HI, 1},
        {"tests/ref/cornell_ball.scene", RENDER_PT, 32, 64, 0.8, 1.2, 0.6, 1.7, 0, 0, 0, 16,
         COV_LO, FLAG_HI, 0},
    };
    int i, n = (int)(sizeof cases / sizeof cases[0]);
    for (i = 0; i < n; i++)
        if (!quick() || cases[i].quick)
            check(&cases[i]);
    return TEST_REPORT("variance");
}
