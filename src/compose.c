/* compose.c -- see compose.h. */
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

void compose_variance(struct img *out, const double *pt_sum, const double *pt_sum2, int n,
                      int spp, const struct ppm_state *ppm)
{
    size_t i, np = (size_t)out->w * (size_t)out->h;
    double dn = (double)n, den = (double)spp * (double)spp * dn * (dn - 1);
    for (i = 0; i < np; i++) {
        double v[3] = {0, 0, 0};
        int c;
        if (pt_sum && pt_sum2)
            for (c = 0; c < 3; c++) {
                double s = pt_sum2[3 * i + c] - pt_sum[3 * i + c] * pt_sum[3 * i + c] / dn;
                v[c] = n < 2 ? (double)INFINITY : (s > 0 ? s : 0) / den;
            }
        if (ppm) {
            double vc[3];
            ppm_variance(ppm, i, vc);
            for (c = 0; c < 3; c++)
                v[c] += vc[c];
        }
        for (c = 0; c < 3; c++)
            out->rgb[3 * i + c] = (float)v[c];
    }
}
