/* compose.c -- see compose.h. */
#include <stdlib.h>
#include <string.h>

#include "compose.h"

/* The parallel compose: bands of COMPOSE_ROWS rows, one job each; every
 * pixel is computed alone, so the image is the same for any thread count.
 * `phase` 0 is compose_image, 1 and 2 compose_variance's two passes (the
 * window of pass 2 reads what pass 1 wrote around the pixel). */
#define COMPOSE_ROWS 16

struct compose_job {
    int phase;
    struct img *out;
    const double *pt_sum;
    double pt_samples;
    const struct ppm_state *ppm;
    const struct compose_bars *b;
    int n, spp;
};

static void image_pixel(const struct compose_job *j, size_t i)
{
    double v[3] = {0, 0, 0};
    int c;
    if (j->pt_sum && j->pt_samples > 0)
        for (c = 0; c < 3; c++)
            v[c] = j->pt_sum[3 * i + c] / j->pt_samples;
    if (j->ppm) {
        double lc[3];
        ppm_radiance(&j->ppm->px[i], j->ppm->emitted, lc);
        for (c = 0; c < 3; c++)
            v[c] += lc[c];
    }
    for (c = 0; c < 3; c++)
        j->out->rgb[3 * i + c] = isfinite(v[c]) ? (float)v[c] : 0.0f;
}

static void variance_pixel(const struct compose_job *j, size_t i);
static void kappa_pixel(const struct compose_job *j, int x, int y);

static void band_job(void *ctx, int job, int worker)
{
    const struct compose_job *j = ctx;
    int x, y, w = j->out->w, y1 = (job + 1) * COMPOSE_ROWS;
    (void)worker;
    if (y1 > j->out->h)
        y1 = j->out->h;
    for (y = job * COMPOSE_ROWS; y < y1; y++)
        for (x = 0; x < w; x++) {
            size_t i = (size_t)y * (size_t)w + (size_t)x;
            if (j->phase == 0)
                image_pixel(j, i);
            else if (j->phase == 1)
                variance_pixel(j, i);
            else
                kappa_pixel(j, x, y);
        }
}

static void run_bands(struct compose_job *j, int phase, struct sched *pool)
{
    j->phase = phase;
    sched_for(pool, (j->out->h + COMPOSE_ROWS - 1) / COMPOSE_ROWS, band_job, j);
}

void compose_image(struct img *out, const double *pt_sum, double pt_samples,
                   const struct ppm_state *ppm, struct sched *pool)
{
    struct compose_job j;
    memset(&j, 0, sizeof j);
    j.out = out;
    j.pt_sum = pt_sum;
    j.pt_samples = pt_samples;
    j.ppm = ppm;
    run_bands(&j, 0, pool);
}

int compose_bars_alloc(struct compose_bars *b, size_t np, size_t *bytes)
{
    b->sum2 = calloc(3 * np + 1, sizeof(double));
    b->rep = calloc(3 * np + 1, sizeof(double));
    b->work = calloc(2 * np + 1, sizeof(double));
    *bytes += (8 * np + 3) * sizeof(double);
    return b->sum2 && b->rep && b->work ? 0 : -1;
}

void compose_bars_free(struct compose_bars *b)
{
    free(b->sum2);
    free(b->rep);
    free(b->work);
    b->sum2 = b->rep = b->work = NULL;
}

/* Pixel i's two variance estimates (compose.h): v_iid per channel, and
 * v_rep summed over the channels.  Each part's replicate difference is
 * weighted by its own shares, sqrt(w_0 w_1) for PT (iterations) and
 * sqrt(u_0 u_1) for the photons (photons emitted, which is how the image
 * weights them): with unequal shares, E[w_0 w_1 (PT_0 - PT_1)^2] =
 * Var(w_0 PT_0 + w_1 PT_1) when Var(PT_r) ~ 1 / n_r, and the same for
 * the photon part.  For odd n it is slightly too large where the
 * positions are stratified (Var(PT_r) falls faster than 1 / n_r). */
static void pixel_bars(const double *sum, const struct compose_bars *b, int n, int spp,
                       const struct ppm_state *ppm, size_t i, double viid[3], double *vrep)
{
    double dn = (double)n, n0 = (double)((n + 1) / 2), n1 = (double)(n / 2);
    double d[3], wpt = sqrt(n0 * n1) / dn;
    int c;
    for (c = 0; c < 3; c++) {
        double s = b->sum2[3 * i + c] - sum[3 * i + c] * sum[3 * i + c] / dn;
        viid[c] = (s > 0 ? s : 0) / ((double)spp * (double)spp * dn * (dn - 1));
        d[c] = wpt * (b->rep[3 * i + c] / (spp * n0) - (sum[3 * i + c] - b->rep[3 * i + c]) / (spp * n1));
    }
    if (ppm) {
        double vc[3], c0[3], c1[3], u0 = ppm_replicates(ppm, i, c0, c1);
        ppm_variance(ppm, i, vc);
        for (c = 0; c < 3; c++) {
            viid[c] += vc[c];
            d[c] += sqrt(u0 * (1 - u0)) * (c0[c] - c1[c]);
        }
    }
    *vrep = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
}

/* kappa at pixel (x, y): sum of v_rep over sum of v_iid in the window,
 * over the pixels whose v_iid (all channels) is within COMPOSE_SIMILAR
 * times this one's.  A plain window let the light's rim (v_iid large,
 * kappa ~ 0.3: its variance is where in the pixel the rim falls, which
 * the sequence stratifies) set kappa for the dim ceiling beside it, whose
 * error bars came out up to 19x too small in variance (review, measured
 * per region: docs/error-bars.md). */
static double window_kappa(const double *work, int w, int h, int x, int y)
{
    int i, j, r = COMPOSE_WINDOW / 2;
    double si = 0, sr = 0, me = work[2 * ((size_t)y * (size_t)w + (size_t)x)];
    for (j = y - r; j <= y + r; j++)
        for (i = x - r; i <= x + r; i++)
            if (i >= 0 && i < w && j >= 0 && j < h) {
                double vi = work[2 * ((size_t)j * (size_t)w + (size_t)i)];
                if (vi > me * COMPOSE_SIMILAR || vi * COMPOSE_SIMILAR < me)
                    continue;
                si += vi;
                sr += work[2 * ((size_t)j * (size_t)w + (size_t)i) + 1];
            }
    return si > 0 ? sr / si : 0;
}

/* Pass 1: v_iid into out, v_iid and v_rep into the work buffer. */
static void variance_pixel(const struct compose_job *j, size_t i)
{
    double v[3], vrep;
    int c;
    pixel_bars(j->pt_sum, j->b, j->n, j->spp, j->ppm, i, v, &vrep);
    for (c = 0; c < 3; c++)
        j->out->rgb[3 * i + c] = (float)v[c];
    if (!isfinite(v[0] + v[1] + v[2] + vrep)) /* unknown here: not in the windows */
        v[0] = v[1] = v[2] = vrep = 0;
    j->b->work[2 * i] = v[0] + v[1] + v[2];
    j->b->work[2 * i + 1] = vrep;
}

/* Pass 2: v_iid times kappa. */
static void kappa_pixel(const struct compose_job *j, int x, int y)
{
    struct img *out = j->out;
    size_t i = (size_t)y * (size_t)out->w + (size_t)x;
    double k = window_kappa(j->b->work, out->w, out->h, x, y);
    int c;
    for (c = 0; c < 3; c++) {
        double v = (double)out->rgb[3 * i + c] * k;
        out->rgb[3 * i + c] = isfinite(v) ? (float)v : (float)INFINITY;
    }
}

void compose_variance(struct img *out, const double *pt_sum, const struct compose_bars *b, int n,
                      int spp, const struct ppm_state *ppm, struct sched *pool)
{
    struct compose_job j;
    size_t i, np = (size_t)out->w * (size_t)out->h;
    if (n < 2) { /* unknown */
        for (i = 0; i < 3 * np; i++)
            out->rgb[i] = (float)INFINITY;
        return;
    }
    memset(&j, 0, sizeof j);
    j.out = out;
    j.pt_sum = pt_sum;
    j.ppm = ppm;
    j.b = b;
    j.n = n;
    j.spp = spp;
    run_bands(&j, 1, pool);
    run_bands(&j, 2, pool);
}
