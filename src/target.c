/* target.c -- see target.h.
 *
 * The checkpoints are the iterations 1, 2, 4, ... (a power of two each),
 * then the last one (target_finish): at most TARGET_MAX_CHECKPOINTS, which
 * 2^38 iterations do not reach.  The ETA fits log estimate = a + b log
 * seconds by least squares over the checkpoints from TARGET_MIN_ITERATIONS
 * on and the current point, and solves for E.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "target.h"

int target_init(struct target *t, double error, int x0, int y0, int x1, int y1, int w, int h,
                struct err *e)
{
    memset(t, 0, sizeof *t);
    t->error = error;
    t->estimate = (double)INFINITY;
    if (x1 == 0 && y1 == 0) {
        x0 = y0 = 0;
        x1 = w;
        y1 = h;
    }
    if (x0 < 0 || y0 < 0 || x1 > w || y1 > h || x0 >= x1 || y0 >= y1)
        return err_set(e, NULL, 0,
                       "--target-region %d,%d,%d,%d: not a region of the %dx%d image "
                       "(x0,y0,x1,y1 with 0 <= x0 < x1 <= %d, 0 <= y0 < y1 <= %d)",
                       x0, y0, x1, y1, w, h, w, h);
    t->x0 = x0;
    t->y0 = y0;
    t->x1 = x1;
    t->y1 = y1;
    return 0;
}

/* The estimate, and the region's mean in *mean (0: no light reached it). */
static double estimate(const struct img *image, const struct img *variance, int x0, int y0,
                       int x1, int y1, double *untrusted_share, double *mean)
{
    double sv = 0, sm = 0, su = 0, n = 3.0 * (double)(x1 - x0) * (double)(y1 - y0);
    int x, y, c;
    for (y = y0; y < y1; y++)
        for (x = x0; x < x1; x++) {
            size_t k = 3 * ((size_t)y * (size_t)image->w + (size_t)x);
            for (c = 0; c < 3; c++) {
                double v = (double)variance->rgb[k + (size_t)c];
                sm += (double)image->rgb[k + (size_t)c];
                sv += fabs(v);
                if (signbit(v)) /* bars_variance's mark: this pixel's bar is not to be trusted */
                    su += fabs(v);
            }
        }
    if (untrusted_share)
        *untrusted_share = sv > 0 && isfinite(sv) ? su / sv : 0;
    *mean = sm / n;
    if (!isfinite(sv) || !(sm > 0))
        return (double)INFINITY;
    return sqrt(sv / n) / (sm / n);
}

double target_estimate(const struct img *image, const struct img *variance, int x0, int y0,
                       int x1, int y1, double *untrusted_share)
{
    double mean;
    return estimate(image, variance, x0, y0, x1, y1, untrusted_share, &mean);
}

static int power_of_two(int n)
{
    return n > 0 && (n & (n - 1)) == 0;
}

static void checkpoint(struct target *t)
{
    if (t->nck > 0 && t->ck_iteration[t->nck - 1] == t->iterations)
        return;
    if (t->nck < TARGET_MAX_CHECKPOINTS) {
        t->ck_iteration[t->nck] = t->iterations;
        t->ck_estimate[t->nck] = t->estimate;
        t->ck_seconds[t->nck] = t->seconds;
        t->nck++;
    }
}

/* Why the estimate of this iteration may not stop the render.  A photon
 * pass that found nothing yet comes before a dark region: the light the
 * region may receive by photons has not been looked for yet. */
static enum target_why judge(const struct target *t, const struct target_evidence *ev,
                             double mean)
{
    if (t->x1 - t->x0 < TARGET_MIN_EDGE || t->y1 - t->y0 < TARGET_MIN_EDGE)
        return TARGET_TINY;
    if (ev->iterations < TARGET_MIN_ITERATIONS)
        return TARGET_FEW_ITERATIONS;
    if (ev->photons_ran && !(ev->photons_found > 0))
        return TARGET_NO_PHOTONS;
    if (!(mean > 0))
        return TARGET_DARK;
    if (t->untrusted_share > TARGET_UNTRUSTED_SHARE)
        return TARGET_RARE_PATHS;
    return TARGET_TRUSTED;
}

int target_update(struct target *t, const struct img *image, const struct img *variance,
                  const struct target_evidence *ev, double seconds)
{
    double mean;
    t->estimate = estimate(image, variance, t->x0, t->y0, t->x1, t->y1, &t->untrusted_share,
                           &mean);
    t->iterations = ev->iterations;
    t->seconds = seconds;
    t->why = judge(t, ev, mean);
    if (power_of_two(ev->iterations))
        checkpoint(t);
    /* a dark region's estimate (+Inf) never reaches E: withheld all the same */
    if (!(t->error > 0) || (!(t->estimate <= t->error) && t->why != TARGET_DARK))
        return 0;
    if (t->why != TARGET_TRUSTED) {
        if (t->why != TARGET_FEW_ITERATIONS) { /* a floor, not a doubt about this estimate */
            t->withheld++;
            t->withheld_why = t->why;
        }
        return 0;
    }
    t->stopped_by = TARGET_BY_TARGET;
    checkpoint(t);
    return 1;
}

void target_finish(struct target *t, enum target_stop why)
{
    if (t->stopped_by == TARGET_RUNNING)
        t->stopped_by = why;
    if (t->iterations > 0)
        checkpoint(t);
}

void target_resume(struct target *t)
{
    if (t->stopped_by != TARGET_BY_TIME && t->stopped_by != TARGET_BY_ITERATIONS)
        return;
    t->stopped_by = TARGET_RUNNING;
    if (t->nck > 0 && t->ck_iteration[t->nck - 1] == t->iterations &&
        !power_of_two(t->iterations))
        t->nck--; /* target_finish's: a power of two was update's own */
}

double target_eta(const struct target *t)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0, b, a;
    int i;
    if (!(t->error > 0) || !isfinite(t->estimate) || !(t->seconds > 0) || t->why == TARGET_TINY)
        return -1; /* a tiny region never stops the render */
    if (t->estimate <= t->error) /* withheld: not known when a trusted one comes */
        return t->why == TARGET_TRUSTED ? 0 : -1;
    for (i = 0; i <= t->nck; i++) {
        int last = i == t->nck;
        double x, y;
        if (!last && (t->ck_iteration[i] < TARGET_MIN_ITERATIONS ||
                      t->ck_iteration[i] == t->iterations || !(t->ck_seconds[i] > 0) ||
                      !isfinite(t->ck_estimate[i]) || !(t->ck_estimate[i] > 0)))
            continue;
        if (last && t->iterations < TARGET_MIN_ITERATIONS)
            continue;
        x = log(last ? t->seconds : t->ck_seconds[i]);
        y = log(last ? t->estimate : t->ck_estimate[i]);
        sx += x, sy += y, sxx += x * x, sxy += x * y, n += 1;
    }
    if (n < 2 || !(sxx - sx * sx / n > 0))
        return -1;
    b = (sxy - sx * sy / n) / (sxx - sx * sx / n);
    a = (sy - b * sx) / n;
    if (!(b < 0))
        return -1;
    return fmax(exp((log(t->error) - a) / b) - t->seconds, 0);
}

void target_eta_text(const struct target *t, char *buf, size_t n)
{
    static const char *const why[] = {"", "region too small", "", "no photons yet", "rare paths",
                                      "no light"};
    double eta = target_eta(t);
    int withheld = t->why != TARGET_TRUSTED && t->why != TARGET_FEW_ITERATIONS &&
                   (t->estimate <= t->error || t->why == TARGET_TINY || t->why == TARGET_DARK);
    if (eta >= 0)
        snprintf(buf, n, "ETA %.1fs", eta);
    else if (withheld)
        snprintf(buf, n, "ETA ? (withheld: %s)",
                 (unsigned)t->why < sizeof why / sizeof why[0] ? why[t->why] : "?");
    else
        snprintf(buf, n, "ETA ?");
}

const char *target_why_text(enum target_why w)
{
    switch (w) {
    case TARGET_TRUSTED: return "trusted";
    case TARGET_TINY: return "region under 32 pixels on a side, where the error bars are too small";
    case TARGET_FEW_ITERATIONS: return "fewer than 8 iterations";
    case TARGET_NO_PHOTONS: return "no photon found yet";
    case TARGET_RARE_PATHS: return "most of the variance is in pixels whose error bar rests on rare bright paths";
    case TARGET_DARK: return "the region receives no light (its mean is 0)";
    }
    return "?";
}

const char *target_stop_name(enum target_stop s)
{
    return s == TARGET_BY_TARGET ? "target" : s == TARGET_BY_TIME ? "time"
           : s == TARGET_BY_ITERATIONS ? "iterations" : "running";
}

void target_write_checkpoints(const struct target *t, FILE *f)
{
    int i;
    for (i = 0; i < t->nck; i++)
        fprintf(f, "%s%d:%.6g", i ? " " : "", t->ck_iteration[i], t->ck_estimate[i]);
}
