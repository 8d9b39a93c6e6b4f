/* test_warp.c -- each sampling warp of src/warp.c against its own pdf: a
 * Pearson chi-square goodness-of-fit test.
 *
 * The sampled domain is cut into bins (a (cos theta, phi) grid for the
 * sphere, the hemisphere and the cone, a barycentric grid for the
 * triangle, the indices for the CDF); each bin's expected count is N times
 * the integral of the warp's pdf over the bin, in closed form or by the
 * midpoint rule on a fine sub-grid (exact for the constant and linear pdfs
 * here).  The expected counts are not renormalised: a pdf that misses a
 * constant factor (1/pi, the cone's solid angle) fails as surely as a warp
 * that draws the wrong shape.  Bins are pooled, in order, until each pool
 * expects at least 5 samples; a sample in a bin the pdf gives no mass is
 * a failure by itself.  The statistic is compared with the chi-square
 * quantile at significance 1e-4 (Wilson-Hilferty), and the seeds are
 * fixed, so a correct warp never fails.  MCPM_TEST_QUICK=1 draws a quarter
 * of the samples.
 */
#include <stdlib.h>

#include "rng.h"
#include "test.h"
#include "warp.h"

#define NZ 10
#define NPHI 16
#define NSUB 16
#define NTRI 12
#define MAXBINS (NTRI * NTRI)
#define TWO_PI (2 * MCPM_PI)

static int nsamples(void)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    return q && q[0] == '1' ? 50000 : 200000;
}

/* The upper 1e-4 quantile of chi-square with k degrees of freedom
 * [Wilson & Hilferty 1931]: k (1 - 2/(9k) + z sqrt(2/(9k)))^3, z the
 * normal's upper 1e-4 quantile. */
static double chi2_critical(int k)
{
    double z = 3.719016, a = 2.0 / (9.0 * k), c = 1 - a + z * sqrt(a);
    return k * c * c * c;
}

/* Pool bins in order until each pool expects >= 5, the remainder joining
 * the last pool; checks the statistic against the critical value. */
static void chi2_check(const char *what, const double *obs, const double *ex, int n)
{
    double chi2 = 0, o = 0, e = 0, last_o = 0, last_e = 0;
    int i, pools = 0, stray = 0;
    for (i = 0; i < n; i++) {
        if (ex[i] <= 0 && obs[i] > 0)
            stray += (int)obs[i];
        o += obs[i];
        e += ex[i];
        if (e >= 5) {
            chi2 += (o - e) * (o - e) / e;
            last_o = o, last_e = e;
            pools++;
            o = e = 0;
        }
    }
    if (pools && (o > 0 || e > 0)) { /* the remainder joins the last pool */
        chi2 -= (last_o - last_e) * (last_o - last_e) / last_e;
        last_o += o, last_e += e;
        chi2 += (last_o - last_e) * (last_o - last_e) / last_e;
    }
    printf("# %s: chi2 = %.1f, %d dof, critical %.1f\n", what, chi2, pools - 1,
           pools > 1 ? chi2_critical(pools - 1) : 0.0);
    TEST_ASSERT(stray == 0, "%s: %d samples where the pdf is 0", what, stray);
    TEST_ASSERT(pools >= 2 && chi2 < chi2_critical(pools - 1), "%s: chi2 = %.1f, %d dof, critical %.1f",
                what, chi2, pools - 1, pools > 1 ? chi2_critical(pools - 1) : 0.0);
}

/* The pdf of a direction with cosine z to the axis, by warp. */
enum dir_warp { DIR_SPHERE, DIR_COSINE, DIR_CONE };

static double dir_pdf(enum dir_warp k, double z, double omc)
{
    switch (k) {
    case DIR_SPHERE:
        return (double)warp_sphere_pdf();
    case DIR_COSINE:
        return z > 0 ? (double)warp_cosine_hemisphere_pdf((real)z) : 0;
    case DIR_CONE:
        return 1 - z <= omc ? warp_cone_pdf(omc) : 0;
    }
    return 0;
}

/* Expected counts of the (z, phi) grid over z in [zlo, 1]: N times the
 * pdf integrated by the midpoint rule in z (the solid angle is dz dphi). */
static void dir_expected(enum dir_warp k, double zlo, double omc, int n, double *ex)
{
    int i, j, s;
    double dz = (1 - zlo) / NZ, dphi = TWO_PI / NPHI;
    for (i = 0; i < NZ; i++) {
        double sum = 0;
        for (s = 0; s < NSUB; s++)
            sum += dir_pdf(k, zlo + (i + (s + 0.5) / NSUB) * dz, omc) * dz / NSUB;
        for (j = 0; j < NPHI; j++)
            ex[i * NPHI + j] = n * sum * dphi;
    }
}

/* Bin direction (z, phi) into the grid over z in [zlo, 1]; a z a rounding
 * past either end stays in the end bin. */
static void dir_bin(double z, double phi, double zlo, double *obs)
{
    int i = (int)floor((z - zlo) / (1 - zlo) * NZ), j = (int)floor(phi / TWO_PI * NPHI);
    i = i < 0 ? 0 : i >= NZ ? NZ - 1 : i;
    j = j < 0 ? 0 : j >= NPHI ? NPHI - 1 : j;
    obs[i * NPHI + j]++;
}

static double phi_of(double x, double y)
{
    double p = atan2(y, x);
    return p < 0 ? p + TWO_PI : p;
}

/* A warp's direction must be unit to a few ulps. */
static int not_unit(vec3 w)
{
    double x = (double)w.x, y = (double)w.y, z = (double)w.z, l = sqrt(x * x + y * y + z * z);
    return fabs(l - 1) > 8 * (double)REAL_EPSILON;
}

static void test_sphere(void)
{
    static double obs[NZ * NPHI], ex[NZ * NPHI];
    struct rng r = rng_make(11, RNG_STREAM_TEST, 1, 0);
    int i, n = nsamples(), bad = 0;
    for (i = 0; i < n; i++) {
        real u0 = rng_uniform(&r), u1 = rng_uniform(&r);
        vec3 w = warp_sphere(u0, u1);
        bad += not_unit(w);
        dir_bin((double)w.z, phi_of((double)w.x, (double)w.y), -1, obs);
    }
    dir_expected(DIR_SPHERE, -1, 0, n, ex);
    chi2_check("warp_sphere", obs, ex, NZ * NPHI);
    TEST_ASSERT(bad == 0, "warp_sphere: %d directions not unit", bad);
}

static void test_cosine(void)
{
    static double obs[NZ * NPHI], ex[NZ * NPHI];
    struct rng r = rng_make(12, RNG_STREAM_TEST, 2, 0);
    int i, n = nsamples(), bad = 0, below = 0;
    for (i = 0; i < n; i++) {
        real u0 = rng_uniform(&r), u1 = rng_uniform(&r);
        vec3 w = warp_cosine_hemisphere(u0, u1);
        bad += not_unit(w);
        below += w.z < 0;
        dir_bin((double)w.z, phi_of((double)w.x, (double)w.y), 0, obs);
    }
    dir_expected(DIR_COSINE, 0, 0, n, ex);
    chi2_check("warp_cosine_hemisphere", obs, ex, NZ * NPHI);
    TEST_ASSERT(bad == 0, "warp_cosine_hemisphere: %d directions not unit", bad);
    TEST_ASSERT(below == 0, "warp_cosine_hemisphere: %d directions below the horizon", below);
}

/* A cone about an oblique axis; z and phi are measured in a frame of the
 * test's own (phi is uniform in any frame about the axis). */
static void cone_case(double omc, uint64_t seed)
{
    static double obs[NZ * NPHI], ex[NZ * NPHI];
    double ax[3] = {0.3, -0.5, 0.8}, t[3], b[3], l = sqrt(0.98), zlo = 1 - omc;
    struct rng r = rng_make(seed, RNG_STREAM_TEST, 3, 0);
    int i, n = nsamples(), bad = 0, outside = 0;
    for (i = 0; i < 3; i++)
        ax[i] /= l;
    l = sqrt(ax[0] * ax[0] + ax[1] * ax[1]); /* t = z x axis, normalised; b = axis x t */
    t[0] = -ax[1] / l, t[1] = ax[0] / l, t[2] = 0;
    b[0] = ax[1] * t[2] - ax[2] * t[1], b[1] = ax[2] * t[0] - ax[0] * t[2];
    b[2] = ax[0] * t[1] - ax[1] * t[0];
    for (i = 0; i < NZ * NPHI; i++)
        obs[i] = 0;
    for (i = 0; i < n; i++) {
        double u0 = rng_uniform_d(&r), x, y, z;
        real u1 = rng_uniform(&r);
        vec3 w = warp_cone(ax, omc, u0, u1);
        bad += not_unit(w);
        x = (double)w.x * t[0] + (double)w.y * t[1] + (double)w.z * t[2];
        y = (double)w.x * b[0] + (double)w.y * b[1] + (double)w.z * b[2];
        z = (double)w.x * ax[0] + (double)w.y * ax[1] + (double)w.z * ax[2];
        outside += 1 - z > omc * (1 + 1e-6) + 8 * (double)REAL_EPSILON;
        dir_bin(z, phi_of(x, y), zlo, obs);
    }
    dir_expected(DIR_CONE, zlo, omc, n, ex);
    chi2_check(omc < 1 ? "warp_cone (1 - cos = 0.3)" : "warp_cone (1 - cos = 1.7)", obs, ex,
               NZ * NPHI);
    TEST_ASSERT(bad == 0, "warp_cone: %d directions not unit", bad);
    TEST_ASSERT(outside == 0, "warp_cone: %d directions outside the cone", outside);
}

/* Barycentrics (b0, b1) on an NTRI x NTRI grid of the unit square: a cell
 * wholly under the hypotenuse b0 + b1 = 1 holds area 1/NTRI^2 of the
 * simplex's 1/2, a cell the hypotenuse cuts along its diagonal half that,
 * the others none.  The density in (b0, b1) is the area pdf times 2 A. */
static void test_triangle(void)
{
    static double obs[MAXBINS], ex[MAXBINS];
    struct rng r = rng_make(14, RNG_STREAM_TEST, 4, 0);
    real area = R(0.37);
    double dens = (double)warp_triangle_pdf(area) * 2 * (double)area, cell = 1.0 / (NTRI * NTRI);
    int i, j, n = nsamples(), bad = 0;
    for (i = 0; i < n; i++) {
        real u0 = rng_uniform(&r), u1 = rng_uniform(&r), b[3];
        int i0, i1;
        warp_triangle(u0, u1, b);
        bad += b[0] < 0 || b[1] < 0 || b[2] < -4 * REAL_EPSILON;
        i0 = (int)floor((double)b[0] * NTRI), i1 = (int)floor((double)b[1] * NTRI);
        i0 = i0 < 0 ? 0 : i0 >= NTRI ? NTRI - 1 : i0;
        i1 = i1 < 0 ? 0 : i1 >= NTRI ? NTRI - 1 : i1;
        if (i0 + i1 > NTRI - 1) /* on the hypotenuse, up to rounding */
            i1 = NTRI - 1 - i0;
        obs[i0 * NTRI + i1]++;
    }
    for (i = 0; i < NTRI; i++)
        for (j = 0; j < NTRI; j++)
            ex[i * NTRI + j] = n * dens * cell * (i + j < NTRI - 1 ? 1 : i + j == NTRI - 1 ? 0.5 : 0);
    chi2_check("warp_triangle", obs, ex, NTRI * NTRI);
    TEST_ASSERT(bad == 0, "warp_triangle: %d barycentrics outside the triangle", bad);
}

/* A CDF of uneven weights, with a zero weight (never picked) and a thin
 * one, built as light_build builds the lights' CDF. */
static void test_cdf(void)
{
    static const double w[12] = {3, 0.5, 0, 7, 1, 1, 0.02, 4, 2.5, 0, 6, 0.3};
    double cdf[13], total = 0, acc = 0, obs[12] = {0}, ex[12];
    struct rng r = rng_make(15, RNG_STREAM_TEST, 5, 0);
    int i, n = nsamples(), bad = 0;
    for (i = 0; i < 12; i++)
        total += w[i];
    cdf[0] = 0;
    for (i = 0; i < 12; i++)
        cdf[i + 1] = (acc += w[i]) / total;
    cdf[12] = 1;
    for (i = 0; i < n; i++) {
        int k = warp_cdf_pick(cdf, 12, rng_uniform_d(&r));
        if (k < 0 || k >= 12)
            bad++;
        else
            obs[k]++;
    }
    for (i = 0; i < 12; i++)
        ex[i] = n * warp_cdf_pdf(cdf, i);
    chi2_check("warp_cdf_pick", obs, ex, 12);
    TEST_ASSERT(bad == 0, "warp_cdf_pick: %d indices out of range", bad);
    TEST_ASSERT(warp_cdf_pick(cdf, 0, 0.5) == -1, "warp_cdf_pick: an empty table picks nothing");
    TEST_ASSERT(warp_cdf_pick(cdf, 12, 0) == 0 && warp_cdf_pick(cdf, 12, 1 - 1e-16) == 11,
                "warp_cdf_pick: the ends of [0, 1) pick the first and the last index");
}

int main(void)
{
    test_sphere();
    test_cosine();
    cone_case(0.3, 13);
    cone_case(1.7, 16);
    test_triangle();
    test_cdf();
    return TEST_REPORT("test_warp");
}
