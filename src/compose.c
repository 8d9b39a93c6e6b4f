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

double compose_mean(const struct img *im)
{
    size_t i, n = (size_t)im->w * (size_t)im->h * 3;
    double s = 0;
    for (i = 0; i < n; i++)
        s += (double)im->rgb[i];
    return n ? s / (double)n : 0;
}
