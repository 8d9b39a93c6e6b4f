/* compose.c -- see compose.h. */
#include <stdlib.h>

#include "compose.h"

void compose_image(struct img *out, const double *pt_sum, double pt_samples,
                   const struct ppm_state *ppm)
{
    size_t i, n = (size_t)out->w * (size_t)out->h;
    for (i = 0; i < n; i++) {
        double v[3] = {0, 0, 0};
        int c;
        if (pt_sum && pt_samples > 0)
            for (c = 0; c < 3; c++)
                v[c] = pt_sum[3 * i + c] / pt_samples;
        if (ppm) {
            double lc[3];
            ppm_radiance(&ppm->px[i], ppm->emitted, lc);
            for (c = 0; c < 3; c++)
                v[c] += lc[c];
        }
        for (c = 0; c < 3; c++)
            out->rgb[3 * i + c] = isfinite(v[c]) ? (float)v[c] : 0.0f;
    }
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

void compose_variance(struct img *out, const double *pt_sum, const struct compose_bars *b, int n,
                      int spp, const struct ppm_state *ppm)
{
    size_t i, np = (size_t)out->w * (size_t)out->h;
    int x, y, c;
    for (i = 0; i < 3 * np && n < 2; i++) /* unknown */
        out->rgb[i] = (float)INFINITY;
    for (i = 0; i < np && n >= 2; i++) {
        double v[3], vrep;
        pixel_bars(pt_sum, b, n, spp, ppm, i, v, &vrep);
        for (c = 0; c < 3; c++)
            out->rgb[3 * i + c] = (float)v[c];
        if (!isfinite(v[0] + v[1] + v[2] + vrep)) /* unknown here: not in the windows */
            v[0] = v[1] = v[2] = vrep = 0;
        b->work[2 * i] = v[0] + v[1] + v[2];
        b->work[2 * i + 1] = vrep;
    }
    for (y = 0; y < out->h && n >= 2; y++)
        for (x = 0; x < out->w; x++) {
            double k = window_kappa(b->work, out->w, out->h, x, y);
            i = (size_t)y * (size_t)out->w + (size_t)x;
            for (c = 0; c < 3; c++) {
                double v = (double)out->rgb[3 * i + c] * k;
                out->rgb[3 * i + c] = isfinite(v) ? (float)v : (float)INFINITY;
            }
        }
}
