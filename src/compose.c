/* compose.c -- see compose.h. */
#include <string.h>

#include "compose.h"

/* The parallel compose: bands of COMPOSE_ROWS rows, one job each; every
 * pixel is computed alone, so the image is the same for any thread count. */
#define COMPOSE_ROWS 16

struct compose_job {
    struct img *out;
    const double *pt_sum;
    double pt_samples;
    const struct sppm_state *ppm;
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
        sppm_radiance(&j->ppm->px[i], j->ppm->emitted, lc);
        for (c = 0; c < 3; c++)
            v[c] += lc[c];
    }
    for (c = 0; c < 3; c++)
        j->out->rgb[3 * i + c] = isfinite(v[c]) ? (float)v[c] : 0.0f;
}

static void band_job(void *ctx, int job, int worker)
{
    const struct compose_job *j = ctx;
    int x, y, w = j->out->w, y1 = (job + 1) * COMPOSE_ROWS;
    (void)worker;
    if (y1 > j->out->h)
        y1 = j->out->h;
    for (y = job * COMPOSE_ROWS; y < y1; y++)
        for (x = 0; x < w; x++)
            image_pixel(j, (size_t)y * (size_t)w + (size_t)x);
}

void compose_image(struct img *out, const double *pt_sum, double pt_samples,
                   const struct sppm_state *ppm, struct sched *pool)
{
    struct compose_job j;
    memset(&j, 0, sizeof j);
    j.out = out;
    j.pt_sum = pt_sum;
    j.pt_samples = pt_samples;
    j.ppm = ppm;
    sched_for(pool, (out->h + COMPOSE_ROWS - 1) / COMPOSE_ROWS, band_job, &j);
}
