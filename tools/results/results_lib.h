/* results_lib.h -- the pure functions behind tools/results/plot.c: least-squares
 * slopes on log-log curves, the time at which a curve reaches a target
 * error, medians, the standard error of a sum over tiles, the
 * equal-time verdict, the false-colour map of the error images, and a
 * small SVG writer for log-log line plots.
 *
 * Why a header of static functions: the Makefile builds each tools/DIR/NAME.c
 * as a program and each tests/KIND/test_NAME.c as a test linked with libmcpm.a
 * only, and these functions are not the renderer's business (src/ is the
 * library).  tools/results/plot.c and tests/tools/test_results.c both include this file,
 * so the test checks exactly the code the tool runs.
 *
 * Nothing here allocates or touches files except svg_plot, which writes
 * to a FILE the caller opened.  The functions are `static inline` so that
 * a tool using a few of them (tools/results/refcombine.c, tools/results/pictures.c)
 * compiles without unused-function warnings. */
#ifndef MCPM_RESULTS_LIB_H
#define MCPM_RESULTS_LIB_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RL_MAX_SERIES 8
#define RL_MAX_POINTS 64
#define RL_INF ((double)INFINITY)

/* Least squares of log(y) on log(x) over the n points with x, y > 0:
 * y ~ c x^slope.  Returns the number of points used; the slope is set
 * only when at least 2 distinct x were used, else it is NaN.  If `se` is
 * not NULL it gets the slope's standard error, from the residuals'
 * scatter about the line (NaN with fewer than 3 points). */
static inline int rl_fit_loglog(const double *x, const double *y, int n, double *slope, double *se)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, d;
    int i, m = 0;
    for (i = 0; i < n; i++) {
        double lx, ly;
        if (!(x[i] > 0 && y[i] > 0))
            continue;
        lx = log(x[i]);
        ly = log(y[i]);
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
        syy += ly * ly;
        m++;
    }
    d = m * sxx - sx * sx;
    *slope = m >= 2 && d > 1e-12 * (m * sxx + 1) ? (m * sxy - sx * sy) / d : (double)NAN;
    if (se) {
        /* residual sum of squares = Syy - slope^2 Sxx, with the centred sums */
        double cxx = d / m, cyy = syy - sy * sy / m, rss = cyy - *slope * *slope * cxx;
        *se = m >= 3 && *slope == *slope ? sqrt((rss > 0 ? rss : 0) / (m - 2) / cxx) : (double)NAN;
    }
    return m;
}

/* The time at which the curve (t[i], e[i]), i = 0..n-1, t increasing,
 * first falls to `target`, interpolating log e linearly in log t between
 * the two points around the crossing (a power law between checkpoints).
 * *where is 0 for an interpolated crossing, -1 if the first point is
 * already at or below the target (the time returned, t[0], is then only
 * an upper bound) and +1 if the curve never gets there (RL_INF). */
static inline double rl_time_to_target(const double *t, const double *e, int n, double target,
                                int *where)
{
    int i;
    *where = 1;
    if (n < 1 || !(target > 0))
        return RL_INF;
    if (e[0] <= target) {
        *where = -1;
        return t[0];
    }
    for (i = 1; i < n; i++) {
        if (e[i] <= target) {
            double a = log(e[i - 1]), b = log(e[i]), f;
            if (!(t[i - 1] > 0 && t[i] > 0 && e[i] > 0))
                break;
            f = a > b ? (a - log(target)) / (a - b) : 1.0;
            *where = 0;
            return exp(log(t[i - 1]) + f * (log(t[i]) - log(t[i - 1])));
        }
    }
    return RL_INF;
}

/* Ascending, NaN last (a NaN would otherwise break qsort's ordering and
 * make the medians arbitrary). */
static inline int rl_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    if (x != x || y != y)
        return (x != x) - (y != y);
    return x < y ? -1 : x > y;
}

/* Median, min and max of v[0..n-1] (sorted in place; RL_INF sorts
 * last, so a median of 3 with one curve that never got there is finite).
 * The median of an even count is the mean of the middle two. */
static inline double rl_median(double *v, int n, double *lo, double *hi)
{
    qsort(v, (size_t)n, sizeof *v, rl_cmp_double);
    *lo = v[0];
    *hi = v[n - 1];
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* The sum of n independent contributions c[0..n-1] (one per image tile)
 * and its standard error, sqrt(n) times their sample standard deviation;
 * *se is NaN when n < 2.  The tiles stand in for independent samples:
 * the noise of neighbouring pixels is correlated, that of 16x16 tiles far
 * less so. */
static inline double rl_sum_se(const double *c, int n, double *se)
{
    double s = 0, ss = 0, mean;
    int i;
    for (i = 0; i < n; i++)
        s += c[i];
    mean = n > 0 ? s / n : 0;
    for (i = 0; i < n; i++)
        ss += (c[i] - mean) * (c[i] - mean);
    *se = n >= 2 ? sqrt(n * ss / (n - 1)) : (double)NAN;
    return s;
}

/* The equal-time comparison of docs/results.md from the three measured
 * relative RMSEs e[] = {pt, sppm, hybrid} against a reference with noise
 * `floor_` (independent of the runs) and a bias of at most `bias` (the
 * hybrid's kernel bias it may share, both relative to its mean).  With
 * x = sqrt(e^2 - floor^2), the error each run would show against the
 * truth if the reference were unbiased:
 *   ratio  = e_hybrid / e_better (the better of pt and sppm, measured);
 *   clean  = x_hybrid / x_better;
 *   worst  = (x_hybrid + bias) / (x_better - bias) and
 *   best   = max(0, x_hybrid - bias) / (x_better + bias): the triangle
 *            inequality on the bias, |b_run - b_ref| - |b_ref| <= |b_run|
 *            <= |b_run - b_ref| + |b_ref|, bounds every run's true error
 *            by x - bias and x + bias (in expectation), the hybrid's and
 *            the baselines' alike.
 * Below twice the floor the reference does not resolve the hybrid's error
 * (and the floor is itself an estimate): clean, best and worst are then
 * NaN.  The verdict on the target (ratio <= 0.5: docs/results.md, "Equal
 * time: the target this project holds itself to"):
 *   RL_MET            met, and met in the worst case too;
 *   RL_MET_MEASURED   met as measured, not beyond the reference's reach;
 *   RL_MISSED_REF     missed as measured, but the best case meets it (or
 *                     the reference cannot resolve the hybrid): what the
 *                     reference's noise and bias allow includes a pass;
 *   RL_MISSED         missed even in the best case. */
enum { RL_MET, RL_MET_MEASURED, RL_MISSED_REF, RL_MISSED };

struct rl_equal {
    int better, verdict;
    double ratio, clean, best, worst;
};

static inline struct rl_equal rl_equal_time(const double e[3], double floor_, double bias)
{
    struct rl_equal r;
    double x[3];
    int a, resolved = e[2] >= 2 * floor_ && e[0] == e[0] && e[1] == e[1];
    for (a = 0; a < 3; a++)
        x[a] = e[a] * e[a] > floor_ * floor_ ? sqrt(e[a] * e[a] - floor_ * floor_) : 0;
    r.better = e[1] < e[0];
    r.ratio = e[2] / e[r.better];
    r.clean = r.best = r.worst = (double)NAN;
    if (resolved) {
        r.clean = x[2] / x[r.better];
        r.best = (x[2] > bias ? x[2] - bias : 0) / (x[r.better] + bias);
        r.worst = x[r.better] > bias ? (x[2] + bias) / (x[r.better] - bias) : RL_INF;
    }
    if (r.ratio <= 0.5)
        r.verdict = r.worst <= 0.5 ? RL_MET : RL_MET_MEASURED;
    else
        r.verdict = !resolved || r.best <= 0.5 ? RL_MISSED_REF : RL_MISSED;
    return r;
}

/* The false-colour map of the error images: v in [0, 1] -> 8-bit sRGB,
 * piecewise linear through black, blue, magenta, orange and light yellow
 * (dark = small error; brightness rises monotonically, so it reads in
 * grey too).  NaN and values outside [0, 1] are clamped, NaN to 1. */
static inline void rl_colour(double v, unsigned char rgb[3])
{
    static const double stop[5][3] = {
        {0, 0, 0}, {40, 40, 200}, {200, 40, 160}, {250, 140, 30}, {255, 250, 200}};
    double f;
    int i, c;
    if (!(v >= 0))
        v = v < 0 ? 0 : 1;
    if (v > 1)
        v = 1;
    f = v * 4;
    i = f >= 4 ? 3 : (int)f;
    f -= i;
    for (c = 0; c < 3; c++)
        rgb[c] = (unsigned char)(stop[i][c] + f * (stop[i + 1][c] - stop[i][c]) + 0.5);
}

/* A relative error -> position on the colour bar: logarithmic from lo
 * (0) to hi (1), clamped. */
static inline double rl_errpos(double err, double lo, double hi)
{
    if (!(err > lo))
        return err != err ? 1.0 : 0.0;
    if (err >= hi)
        return 1.0;
    return (log(err) - log(lo)) / (log(hi) - log(lo));
}

/* One line of a plot. */
struct rl_series {
    const char *name, *colour;
    int dashed, n;
    double x[RL_MAX_POINTS], y[RL_MAX_POINTS];
};

struct rl_plot {
    const char *title, *xlabel, *ylabel;
    int nseries;
    struct rl_series s[RL_MAX_SERIES];
};

/* Plot-area geometry of the SVG, in user units. */
#define RL_W 640
#define RL_H 440
#define RL_L 80
#define RL_R 150
#define RL_T 40
#define RL_B 60

/* The range [*lo, *hi] of one axis: every positive value, with a
 * margin of a tenth of a decade each side. */
static inline void rl_range(const struct rl_plot *p, int ydim, double *lo, double *hi)
{
    double mn = RL_INF, mx = 0;
    int i, k;
    for (i = 0; i < p->nseries; i++)
        for (k = 0; k < p->s[i].n; k++) {
            double v = ydim ? p->s[i].y[k] : p->s[i].x[k];
            if (v > 0 && v < mn)
                mn = v;
            if (v > 0 && v > mx)
                mx = v;
        }
    if (!(mx > 0)) {
        mn = 1;
        mx = 10;
    }
    *lo = mn / 1.26;
    *hi = mx * 1.26;
}

static inline double rl_map(double v, double lo, double hi, double a, double b)
{
    return a + (log10(v) - log10(lo)) / (log10(hi) - log10(lo)) * (b - a);
}

/* Tick marks and grid lines at 1, 2 and 5 times each power of ten inside
 * one axis' range, labelled at the powers of ten, and at the 2s and 5s
 * too when the axis spans at most three decades. */
static inline void rl_ticks(FILE *f, int ydim, double lo, double hi)
{
    double dec;
    int m, few = hi / lo <= 1000.5;
    static const int mult[3] = {1, 2, 5};
    for (dec = pow(10, floor(log10(lo))); dec < hi; dec *= 10)
        for (m = 0; m < 3; m++) {
            double v = dec * mult[m], px;
            if (v < lo || v > hi)
                continue;
            px = ydim ? rl_map(v, lo, hi, RL_H - RL_B, RL_T) : rl_map(v, lo, hi, RL_L, RL_W - RL_R);
            if (ydim)
                fprintf(f, "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#ddd\"/>\n",
                        RL_L, px, RL_W - RL_R, px);
            else
                fprintf(f, "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"#ddd\"/>\n",
                        px, RL_T, px, RL_H - RL_B);
            if (m != 0 && !few)
                continue;
            if (ydim)
                fprintf(f, "<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">%g</text>\n", RL_L - 6,
                        px + 4, v);
            else
                fprintf(f, "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%g</text>\n", px,
                        RL_H - RL_B + 18, v);
        }
}

/* Writes a text node's content with XML's five special characters
 * escaped (scene names and labels come from the command line). */
static inline void rl_text(FILE *f, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        case '\'': fputs("&apos;", f); break;
        default: fputc(*s, f);
        }
    }
}

static inline void rl_series_svg(FILE *f, const struct rl_series *s, int idx, const double *r)
{
    int k, first = 1;
    double ly = RL_T + 20 + 22.0 * idx;
    fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"2\"%s points=\"", s->colour,
            s->dashed ? " stroke-dasharray=\"6,4\"" : "");
    for (k = 0; k < s->n; k++) {
        if (!(s->x[k] > 0 && s->y[k] > 0))
            continue;
        fprintf(f, "%s%.1f,%.1f", first ? "" : " ", rl_map(s->x[k], r[0], r[1], RL_L, RL_W - RL_R),
                rl_map(s->y[k], r[2], r[3], RL_H - RL_B, RL_T));
        first = 0;
    }
    fprintf(f, "\"/>\n<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"%s\" "
               "stroke-width=\"2\"%s/>\n<text x=\"%d\" y=\"%.1f\">",
            RL_W - RL_R + 12, ly, RL_W - RL_R + 36, ly, s->colour,
            s->dashed ? " stroke-dasharray=\"6,4\"" : "", RL_W - RL_R + 42, ly + 4);
    rl_text(f, s->name);
    fputs("</text>\n", f);
}

/* A log-log line plot as a self-contained SVG document: axes with decade
 * ticks, labels, a title, one polyline per series (dashed if asked) and
 * a legend.  Points with x or y <= 0 are skipped.  Returns 0, or -1 if
 * the FILE reported an error. */
static inline int rl_svg_plot(FILE *f, const struct rl_plot *p)
{
    double r[4];
    int i;
    rl_range(p, 0, &r[0], &r[1]);
    rl_range(p, 1, &r[2], &r[3]);
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
               "width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" font-family=\"sans-serif\" "
               "font-size=\"12\">\n<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n",
            RL_W, RL_H, RL_W, RL_H, RL_W, RL_H);
    rl_ticks(f, 0, r[0], r[1]);
    rl_ticks(f, 1, r[2], r[3]);
    fprintf(f, "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"black\"/>\n",
            RL_L, RL_T, RL_W - RL_R - RL_L, RL_H - RL_B - RL_T);
    for (i = 0; i < p->nseries; i++)
        rl_series_svg(f, &p->s[i], i, r);
    fprintf(f, "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\" font-size=\"14\">",
            (RL_L + RL_W - RL_R) / 2, RL_T - 14);
    rl_text(f, p->title);
    fprintf(f, "</text>\n<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">", (RL_L + RL_W - RL_R) / 2,
            RL_H - 16);
    rl_text(f, p->xlabel);
    fprintf(f, "</text>\n<text x=\"18\" y=\"%d\" text-anchor=\"middle\" "
               "transform=\"rotate(-90 18 %d)\">", (RL_T + RL_H - RL_B) / 2, (RL_T + RL_H - RL_B) / 2);
    rl_text(f, p->ylabel);
    fputs("</text>\n</svg>\n", f);
    return ferror(f) ? -1 : 0;
}

#endif
