/* test_results.c -- the pure functions of tools/results/results_lib.h, which
 * tools/results/plot.c uses for docs/results.md: the log-log slope fit and its
 * standard error, the time-to-target interpolation, medians, the
 * standard error of a sum over tiles, the equal-time verdict, the error
 * maps' colour scale and the SVG writer (well-formed XML, escaped text, skipped points). */
#include "results/results_lib.h"
#include "test.h"

static void test_fit(void)
{
    double x[6], y[6], s;
    int i;
    for (i = 0; i < 6; i++) {
        x[i] = pow(2, i);
        y[i] = 3 * pow(x[i], -0.5);
    }
    TEST_ASSERT(rl_fit_loglog(x, y, 6, &s, NULL) == 6, "all points used");
    TEST_NEAR(s, -0.5, 1e-12, "slope of 3 x^-0.5");
    y[2] = 0; /* a point that cannot be on a log axis is left out */
    TEST_ASSERT(rl_fit_loglog(x, y, 6, &s, NULL) == 5, "y <= 0 skipped");
    TEST_NEAR(s, -0.5, 1e-12, "slope without the skipped point");
    for (i = 0; i < 6; i++)
        y[i] = 2 * pow(x[i], -0.3) * (i % 2 ? 1.1 : 1 / 1.1);
    rl_fit_loglog(x, y, 6, &s, NULL);
    TEST_ASSERT(s > -0.36 && s < -0.24, "noisy -0.3 fits near -0.3: %g", s);
    TEST_ASSERT(rl_fit_loglog(x, y, 1, &s, NULL) == 1 && s != s, "one point: NaN slope");
    x[1] = x[0];
    TEST_ASSERT(rl_fit_loglog(x, y, 2, &s, NULL) == 2 && s != s, "one distinct x: NaN slope");
}

/* The slope's standard error against its closed form: on log2-spaced x
 * with residuals (+d, -d, -d, +d) -- orthogonal to 1 and to log x, so
 * the fitted slope is exact -- RSS = 4 d^2 on 2 degrees of freedom and
 * Sxx = 5 ln(2)^2, so se = sqrt(2 d^2 / (5 ln(2)^2)) = d sqrt(0.4) / ln 2. */
static void test_fit_se(void)
{
    double x[4], y[4], s, se, d = 0.05;
    static const double r[4] = {1, -1, -1, 1};
    int i;
    for (i = 0; i < 4; i++) {
        x[i] = pow(2, i);
        y[i] = 3 * pow(x[i], -0.35) * exp(r[i] * d);
    }
    TEST_ASSERT(rl_fit_loglog(x, y, 4, &s, &se) == 4, "4 points");
    TEST_NEAR(s, -0.35, 1e-12, "orthogonal residuals leave the slope");
    TEST_NEAR(se, d * sqrt(0.4) / log(2.0), 1e-12, "standard error, closed form");
    for (i = 0; i < 4; i++)
        y[i] = 3 * pow(x[i], -0.35);
    rl_fit_loglog(x, y, 4, &s, &se);
    TEST_ASSERT(se >= 0 && se < 1e-7, "exact power law: se ~ 0 (%g)", se);
    rl_fit_loglog(x, y, 2, &s, &se);
    TEST_ASSERT(s == s && se != se, "two points: a slope, no standard error");
}

/* The standard error of a sum of independent contributions: closed form
 * on 1, 2, 3, 4, and its coverage -- |sum - n mu| <= 2 se in about 95 %
 * of 4000 sums of 64 skewed (exponential) variates. */
static void test_sum_se(void)
{
    static const double c4[4] = {1, 2, 3, 4};
    double c[64], se;
    unsigned long long st = 12345;
    int k, i, in = 0;
    TEST_NEAR(rl_sum_se(c4, 4, &se), 10, 0, "sum");
    TEST_NEAR(se, sqrt(4 * 5.0 / 3), 1e-12, "se = sqrt(n * sample variance)");
    rl_sum_se(c4, 1, &se);
    TEST_ASSERT(se != se, "one contribution: no standard error");
    for (k = 0; k < 4000; k++) {
        double sum;
        for (i = 0; i < 64; i++) {
            st = st * 6364136223846793005ULL + 1442695040888963407ULL;
            c[i] = -log(((double)((st >> 12) & 0xFFFFFFFFFFFFFULL) + 0.5) / 4503599627370496.0);
        }
        sum = rl_sum_se(c, 64, &se);
        in += fabs(sum - 64) <= 2 * se;
    }
    TEST_ASSERT(in > 0.93 * 4000 && in < 0.97 * 4000, "2-se coverage %.3f, about 0.95",
                in / 4000.0);
}

/* The equal-time verdict against hand-computed cases. */
static void test_equal_time(void)
{
    static const double e1[3] = {0.1, 0.08, 0.05}, e2[3] = {0.1, 0.2, 0.03};
    static const double e3[3] = {0.039, 0.039, 0.02}, e4[3] = {0.1, 0.2, 0.015};
    struct rl_equal r = rl_equal_time(e1, 0.02, 0.01);
    double xb = sqrt(0.08 * 0.08 - 0.02 * 0.02), xh = sqrt(0.05 * 0.05 - 0.02 * 0.02);
    TEST_ASSERT(r.better == 1, "sppm is the better baseline");
    TEST_NEAR(r.ratio, 0.625, 1e-12, "measured ratio");
    TEST_NEAR(r.clean, xh / xb, 1e-12, "noise removed: sqrt(e^2 - f^2) for both");
    TEST_NEAR(r.worst, (xh + 0.01) / (xb - 0.01), 1e-12, "worst case: (x_h + b) / (x_b - b)");
    TEST_NEAR(r.best, (xh - 0.01) / (xb + 0.01), 1e-12, "best case: (x_h - b) / (x_b + b)");
    TEST_ASSERT(r.verdict == RL_MISSED_REF, "0.625 measured, best case 0.41: within reach");
    r = rl_equal_time(e1, 0.02, 0.001);
    TEST_ASSERT(r.verdict == RL_MISSED, "best case 0.59: missed");
    r = rl_equal_time(e2, 0.01, 0.005);
    TEST_ASSERT(r.better == 0, "pt is the better baseline");
    TEST_ASSERT(r.verdict == RL_MET, "0.30 measured, 0.35 worst case: met");
    r = rl_equal_time(e2, 0.01, 0.02);
    TEST_ASSERT(r.verdict == RL_MET_MEASURED, "0.30 measured, worst case 0.61: not beyond doubt");
    /* the worst case can lie below the measured ratio (the noise removed
     * lowers the hybrid's error more): never a pass without the measured */
    r = rl_equal_time(e3, 0.01, 0.0001);
    TEST_ASSERT(r.worst < 0.5 && r.ratio > 0.5 && r.verdict == RL_MISSED_REF,
                "measured 0.51, worst %.2f: not met, within reach", r.worst);
    r = rl_equal_time(e4, 0.01, 0);
    TEST_ASSERT(r.clean != r.clean && r.worst != r.worst && r.verdict == RL_MET_MEASURED,
                "hybrid below twice the floor: no noise-removed figures, met only as measured");
    r = rl_equal_time(e1, 0.02, 0.08);
    TEST_ASSERT(r.worst == RL_INF && r.verdict == RL_MISSED_REF, "a bias bound above the baseline");
    r = rl_equal_time(e1, 0, 0);
    TEST_NEAR(r.clean, r.ratio, 1e-15, "no noise, no bias: all agree");
    TEST_NEAR(r.worst, r.ratio, 1e-15, "no noise, no bias: worst = measured");
    TEST_NEAR(r.best, r.ratio, 1e-15, "no noise, no bias: best = measured");
}

static void test_time_to_target(void)
{
    double t[4] = {1, 2, 4, 8}, e[4];
    int i, w;
    for (i = 0; i < 4; i++)
        e[i] = 0.4 / sqrt(t[i]);
    /* On a power law the log-log interpolation is exact: e = 0.4/sqrt(3) at t = 3
     * (a linear interpolation would give 3.07). */
    TEST_NEAR(rl_time_to_target(t, e, 4, 0.4 / sqrt(3.0), &w), 3.0, 1e-9, "power law, t = 3");
    TEST_ASSERT(w == 0, "interpolated crossing");
    TEST_NEAR(rl_time_to_target(t, e, 4, 0.2, &w), 4.0, 1e-9, "exactly at a checkpoint");
    TEST_NEAR(rl_time_to_target(t, e, 4, 0.5, &w), 1.0, 0, "already below at the first point");
    TEST_ASSERT(w == -1, "first point flagged as an upper bound");
    TEST_ASSERT(rl_time_to_target(t, e, 4, 0.1, &w) == RL_INF && w == 1, "never reached");
    e[2] = 0.3; /* a curve that rises again: the first crossing counts */
    e[1] = 0.25;
    TEST_NEAR(rl_time_to_target(t, e, 4, 0.26, &w), exp(log(2) * log(0.4 / 0.26) /
                                                             log(0.4 / 0.25)),
              1e-9, "first crossing");
}

static void test_median(void)
{
    double v[4] = {3, 1, 2, 0}, lo, hi, inf3[3] = {RL_INF, 2, 5};
    TEST_NEAR(rl_median(v, 3, &lo, &hi), 2, 0, "odd median");
    TEST_ASSERT(lo == 1 && hi == 3, "min and max");
    v[3] = 10;
    TEST_NEAR(rl_median(v, 4, &lo, &hi), 2.5, 0, "even median: mean of the middle two");
    TEST_NEAR(rl_median(inf3, 3, &lo, &hi), 5, 0, "an unreached seed sorts last");
    TEST_ASSERT(hi == RL_INF, "max is infinite");
    v[0] = (double)NAN;
    v[1] = 3;
    v[2] = 1;
    TEST_NEAR(rl_median(v, 3, &lo, &hi), 3, 0, "a NaN sorts last: median of 1, 3, NaN");
    TEST_ASSERT(lo == 1 && hi != hi, "min 1, max NaN");
}

static void test_colour(void)
{
    unsigned char c[3], n[3];
    int i, prev = -1, mono = 1;
    rl_colour(0, c);
    TEST_ASSERT(c[0] == 0 && c[1] == 0 && c[2] == 0, "0 is black");
    rl_colour(1, c);
    TEST_ASSERT(c[0] == 255 && c[1] == 250 && c[2] == 200, "1 is light yellow");
    rl_colour((double)NAN, n);
    TEST_ASSERT(n[0] == c[0] && n[1] == c[1] && n[2] == c[2], "NaN shows as the largest error");
    rl_colour(-3, n);
    TEST_ASSERT(n[0] == 0 && n[1] == 0 && n[2] == 0, "negative clamps to 0");
    for (i = 0; i <= 200; i++) {
        int b;
        rl_colour(i / 200.0, c);
        b = 2 * c[0] + 5 * c[1] + c[2]; /* a rough luma */
        mono &= b >= prev;
        prev = b;
    }
    TEST_ASSERT(mono, "brightness never falls along the scale");
    TEST_NEAR(rl_errpos(0.01, 0.01, 1), 0, 0, "lo at 0");
    TEST_NEAR(rl_errpos(0.1, 0.01, 1), 0.5, 1e-12, "log scale: 0.1 in the middle");
    TEST_NEAR(rl_errpos(5, 0.01, 1), 1, 0, "above hi clamps");
    TEST_NEAR(rl_errpos((double)NAN, 0.01, 1), 1, 0, "NaN at the top");
}

/* A tiny XML checker: every element closed in order, nothing but
 * declarations outside the root. Returns the number of elements, or -1. */
static int xml_elements(const char *s)
{
    char stack[32][32];
    int depth = 0, count = 0;
    for (; (s = strchr(s, '<')) != NULL; s++) {
        const char *end = strchr(s, '>');
        size_t len;
        if (!end)
            return -1;
        if (s[1] == '?')
            continue;
        len = strcspn(s + 1 + (s[1] == '/'), " />");
        if (len == 0 || len >= 32)
            return -1;
        if (s[1] == '/') {
            if (depth == 0 || strncmp(stack[depth - 1], s + 2, len) || stack[depth - 1][len])
                return -1;
            depth--;
        } else {
            count++;
            if (end[-1] != '/') {
                if (depth == 32)
                    return -1;
                memcpy(stack[depth], s + 1, len);
                stack[depth++][len] = '\0';
            }
        }
    }
    return depth == 0 ? count : -1;
}

static void test_svg(void)
{
    static struct rl_plot p;
    static char buf[65536];
    FILE *f = tmpfile();
    size_t n;
    int k;
    memset(&p, 0, sizeof p);
    p.title = "a <title> & \"quotes\"";
    p.xlabel = "time (s)";
    p.ylabel = "relative RMSE";
    p.nseries = 2;
    p.s[0] = (struct rl_series){"pt", "#000", 0, 5, {0}, {0}};
    for (k = 0; k < 5; k++) {
        p.s[0].x[k] = pow(2, k);
        p.s[0].y[k] = k == 3 ? 0 : 0.5 / (k + 1); /* point 3 cannot be drawn */
    }
    p.s[1] = (struct rl_series){"floor", "#555", 1, 2, {1, 16}, {0.02, 0.02}};
    TEST_ASSERT(f != NULL, "tmpfile");
    if (!f)
        return;
    TEST_ASSERT(rl_svg_plot(f, &p) == 0, "written");
    rewind(f);
    n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    TEST_ASSERT(strncmp(buf, "<?xml", 5) == 0 && strstr(buf, "<svg xmlns="), "an SVG document");
    TEST_ASSERT(n > 8 && strcmp(buf + n - 7, "</svg>\n") == 0, "ends with </svg>");
    TEST_ASSERT(xml_elements(buf) > 10, "well-formed, elements balanced");
    TEST_ASSERT(strstr(buf, "a &lt;title&gt; &amp; &quot;quotes&quot;") != NULL, "text escaped");
    TEST_ASSERT(!strstr(buf, "nan") && !strstr(buf, "inf"), "no NaN or infinity in the numbers");
    TEST_ASSERT(strstr(buf, "stroke-dasharray") != NULL, "the floor is dashed");
    {
        const char *pl = strstr(buf, "points=\""), *q;
        int pts = 0;
        for (q = pl ? pl + 8 : ""; *q && *q != '"'; q++)
            pts += *q == ',';
        TEST_ASSERT(pts == 4, "4 of 5 points drawn (y = 0 skipped): %d", pts);
    }
}

int main(void)
{
    test_fit();
    test_fit_se();
    test_sum_se();
    test_equal_time();
    test_time_to_target();
    test_median();
    test_colour();
    test_svg();
    return TEST_REPORT("test_results");
}
