/* test_variance.c -- the error bars of --variance (compose_variance,
 * ppm_variance) against the truth: the empirical per-pixel variance of
 * the image across independent seeds.
 *
 * For each algorithm and scene, SEEDS renders that differ only in --seed;
 * q = (sum over pixels and channels of the empirical variance across the
 * seeds) / (sum of the mean estimated variance).  On the caustic close-up
 * (tests/ref/cornell_caustic.scene) q must be 1 within 20 % for pt and
 * in [0.85, 1.25] for the hybrid (the progressive caustic estimate's
 * passes are nearly, not exactly, independent; ppm.h); measured 1.00 and
 * 1.06.  The issue asked for a factor of 2 for the hybrid; that would let
 * a caustic variance off by 1.8x pass (review), so the bound is the
 * measured value's noise.  On the whole Cornell box at 16x16 the sub-pixel positions, which
 * are stratified across iterations (camera.h), carry most of each pixel's
 * variance: the iterations are then negatively correlated and the
 * estimate is conservative -- q measured 0.32 (pt) and 0.18 (hybrid), so
 * there q must lie in [0.1, 1.2]: never an error bar too small by more
 * than noise (docs/error-bars.md).  With 32 seeds and ~800 pixel
 * channels, noise alone moves q by a few per cent.
 *
 * MCPM_TEST_QUICK=1 (the sanitizer build) renders 8 seeds of pt only. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "render.h"
#include "test.h"

#define SEEDS 32
#define SIZE 16

static int quick(void)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    return q && strcmp(q, "1") == 0;
}

/* Empirical over estimated variance, summed over the pixels; -1 on error. */
static double variance_ratio(const char *path, enum render_algo algo, int seeds, int iters,
                             double *rel_est, double *rel_emp)
{
    size_t k, n = SIZE * SIZE * 3;
    double *m1 = calloc(n, sizeof *m1), *m2 = calloc(n, sizeof *m2), *ve = calloc(n, sizeof *ve);
    double emp = 0, est = 0, mean = 0, rel = 0;
    int seed, i, rc = 0;
    for (seed = 1; rc == 0 && m1 && m2 && ve && seed <= seeds; seed++) {
        struct scene s;
        struct render r;
        struct render_opts o;
        struct err e;
        render_opts_default(&o);
        o.algo = algo;
        o.seed = (uint64_t)seed;
        o.threads = 2;
        o.variance = 1;
        o.photons_deposit = 1000;
        o.photons_emit = 20000;
        if ((rc = parse_scene_file(path, &s, &e)) != 0) {
            printf("%s: %s\n", path, e.msg);
            break;
        }
        s.width = s.height = SIZE;
        rc = render_init(&r, &s, &o, &e);
        for (i = 0; rc == 0 && i < iters; i++)
            rc = render_iterate(&r, &e);
        for (k = 0; rc == 0 && k < n; k++) {
            m1[k] += (double)r.image.rgb[k];
            m2[k] += (double)r.image.rgb[k] * (double)r.image.rgb[k];
            ve[k] += (double)r.variance.rgb[k];
        }
        if (rc == 0)
            rel += render_rel_rmse_estimate(&r);
        render_free(&r);
        scene_free(&s);
    }
    for (k = 0; rc == 0 && m1 && m2 && ve && k < n; k++) {
        double mu = m1[k] / seeds;
        emp += (m2[k] - seeds * mu * mu) / (seeds - 1);
        est += ve[k] / seeds;
        mean += mu / (double)n;
    }
    free(m1);
    free(m2);
    free(ve);
    if (rc || !(est > 0))
        return -1;
    *rel_est = rel / seeds;
    *rel_emp = sqrt(emp / (double)n) / mean;
    return emp / est;
}

/* rel: also check --stats' relative RMSE against the measured one (where
 * the estimate is expected to be unbiased). */
static void check(const char *path, enum render_algo algo, double lo, double hi, int rel)
{
    int seeds = quick() ? 8 : rel ? SEEDS : SEEDS / 2; /* the loose bounds need fewer */
    double re = 0, rm = 0, q = variance_ratio(path, algo, seeds, 16, &re, &rm);
    printf("variance %s %s: empirical / estimated = %.3f over %d seeds; relative RMSE "
           "estimated %.4f, measured %.4f\n",
           render_algo_name(algo), path, q, seeds, re, rm);
    TEST_ASSERT(q >= lo && q <= hi, "%s %s: empirical / estimated variance %.3f, want [%.2f, %.2f]",
                render_algo_name(algo), path, q, lo, hi);
    TEST_ASSERT(!rel || (re > 0 && fabs(re / rm - 1) < (hi - lo) / 2),
                "%s %s: --stats' relative RMSE %.4f vs measured %.4f", render_algo_name(algo), path,
                re, rm);
}

int main(void)
{
    check("tests/ref/cornell_caustic.scene", RENDER_PT, 0.8, 1.2, 1);
    if (!quick()) {
        check("tests/ref/cornell_caustic.scene", RENDER_HYBRID, 0.85, 1.25, 1);
        check("scenes/cornell.scene", RENDER_PT, 0.1, 1.2, 0);
        check("scenes/cornell.scene", RENDER_HYBRID, 0.1, 1.2, 0);
    }
    return TEST_REPORT("variance");
}
