/* test_balance.c -- --balance auto when it changes the eye samples per
 * pixel (balance.h): the error bars' weighted estimator, the decision
 * rule, the PT pass's sequence positions and the render's determinism.
 *
 * 1. The estimator on synthetic iteration sums (bars_parts,
 *    bars_variance): iteration i sums s_i samples of variance sigma^2 = 1
 *    and mean mu (d_i normal, mean s_i mu, variance s_i), over a spp
 *    schedule that changes; every pixel and channel is an independent
 *    replicate.  The PT part the balance reads (bars_parts: the
 *    replicates' difference, one degree of freedom per pixel and
 *    channel) must average sigma^2 / S (S = sum s_i) within 4 of its own
 *    standard errors, sqrt(2) sigma^2 / S over the sqrt of the pixels and
 *    channels; the unweighted formula of a render with one spp,
 *    (sum d^2 - (sum d)^2 / n) / (spp^2 n (n - 1)), must not (the check
 *    that this test can fail).  bars_variance, whose level is v_rep's
 *    (the replicates' difference weighted by their sample shares), must
 *    average sigma^2 / S within 4 standard errors of 8x8 blocks plus the
 *    ratio bias of kappa (a window of 25 pixels' one-degree v_rep, 3
 *    channels: 2 / 75 < 0.03), over the image and in each channel (the
 *    channels' means differ, their variance does not: v_iid's shape).  The second schedule gives the replicates
 *    unequal sample shares (40 : 16) at equal iteration counts, where
 *    weighting by iterations reads 22 % high.
 * 2. The rule (balance_decide): spp stays --spp while the scale is
 *    within its floors, doubles as far as needed (and to its cap) when
 *    the wanted scale is below BALANCE_SCALE_MIN, halves (to 1) when it is
 *    above BALANCE_SCALE_MAX.
 * 3. The sequence: under a spp schedule forced by hand, each replicate's
 *    samples take the points 0 .. N_r - 1 of its copy exactly once
 *    (pt_sample_index), and the image divides by the samples taken.
 * 4. A box whose only caustic is a mirror bead's (the photon part's
 *    variance negligible): the scale meets its floor at the first
 *    decision and spp doubles; 1 and 2 threads give the same decisions
 *    and image bits; the error bars of 16 seeds (8 with MCPM_TEST_QUICK)
 *    match the seeds' own spread at that budget, q in [0.8, 1.3] as the
 *    hybrid's in test_variance.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "render.h"
#include "rng.h"
#include "test.h"

#define SIDE 64
#define NP (SIDE * SIDE)

static double gauss(struct rng *r)
{
    double u = rng_uniform_d(r), v = rng_uniform_d(r);
    return sqrt(-2 * log(1 - u)) * cos(2 * MCPM_PI * v);
}

/* The two schedules of part 1 (--spp 2). */
static int sched_auto(int i)
{
    return i < 8 ? 2 : 32;
}

static int sched_uneven(int i)
{
    return i < 8 || i % 2 ? 2 : 8;
}

/* Feed n iterations of schedule f into b and sum (3 NP each); the
 * unweighted formula's mean into *unw, S per replicate into samples. */
static void feed(struct bars *b, double *sum, int n, int (*f)(int), double samples[2], double *unw)
{
    static const double mu[3] = {0.5, 1, 2};
    static double s2[3 * NP];
    size_t p, k;
    int i, c;
    memset(s2, 0, sizeof s2);
    samples[0] = samples[1] = 0;
    for (i = 0; i < n; i++) {
        double s = (double)f(i);
        for (p = 0; p < NP; p++) {
            struct rng r = rng_make(7, RNG_STREAM_EYE, (uint64_t)i, (uint64_t)p);
            double d[3];
            for (c = 0; c < 3; c++) {
                d[c] = s * mu[c] + sqrt(s) * gauss(&r);
                sum[3 * p + (size_t)c] += d[c];
                s2[3 * p + (size_t)c] += d[c] * d[c];
            }
            bars_add_pt(b, i, f(i), p, d);
        }
        samples[i % 2] += s;
    }
    *unw = 0;
    for (k = 0; k < 3 * NP; k++)
        *unw += (s2[k] - sum[k] * sum[k] / n) / (4.0 * n * (n - 1)) / (3 * NP);
}

/* bars_variance's mean over the image (magnitudes) and its standard error
 * from the means of the 8x8 blocks. */
static double image_mean(const struct img *v, double *se)
{
    double bm[64], m = 0, ss = 0;
    int bx, by, x, y, c, i;
    for (i = 0; i < 64; i++) {
        bx = i % 8;
        by = i / 8;
        bm[i] = 0;
        for (y = by * 8; y < by * 8 + 8; y++)
            for (x = bx * 8; x < bx * 8 + 8; x++)
                for (c = 0; c < 3; c++)
                    bm[i] += fabs((double)v->rgb[3 * (y * SIDE + x) + c]) / 192;
        m += bm[i] / 64;
    }
    for (i = 0; i < 64; i++)
        ss += (bm[i] - m) * (bm[i] - m);
    *se = sqrt(ss / 63 / 64);
    return m;
}

/* bars_variance's mean over the image in channel c (magnitudes). */
static double channel_mean(const struct img *v, int c)
{
    double m = 0;
    int i;
    for (i = 0; i < NP; i++)
        m += fabs((double)v->rgb[3 * i + c]) / NP;
    return m;
}

static void estimator(const char *name, int (*f)(int), int n)
{
    static double sum[3 * NP];
    struct bars b;
    struct img v;
    struct sched *pool = NULL;
    struct err e;
    double samples[2], unw, vpt, vph, vsh, truth, se, mean, bse;
    int c;
    memset(sum, 0, sizeof sum);
    if (bars_init(&b, NP, 0, &e) || img_alloc(&v, SIDE, SIDE, &e) || sched_create(&pool, 1, &e)) {
        TEST_ASSERT(0, "%s: set up: %s", name, e.msg);
        return;
    }
    b.spp_ref = 2;
    feed(&b, sum, n, f, samples, &unw);
    truth = 1.0 / (samples[0] + samples[1]);
    se = truth * sqrt(2.0 / (3 * NP));
    bars_parts(&b, sum, n, samples, NULL, &vpt, &vph, &vsh);
    vpt /= 3 * NP;
    printf("# %s: v_rep %.5g, truth %.5g (se %.2g), unweighted %.5g\n", name, vpt, truth, se, unw);
    TEST_ASSERT(fabs(vpt - truth) < 4 * se, "%s: v_rep %g, sigma^2 / S %g, se %g", name, vpt,
                truth, se);
    TEST_ASSERT(fabs(unw - truth) > 4 * se, "%s: the unweighted formula %g passes too", name, unw);
    bars_variance(&v, sum, &b, n, samples, NULL, pool);
    mean = image_mean(&v, &bse);
    printf("# %s: bars_variance %.5g (block se %.2g)\n", name, mean, bse);
    TEST_ASSERT(fabs(mean / truth - 1) < 4 * bse / truth + 0.03,
                "%s: bars_variance %g, sigma^2 / S %g, se %g", name, mean, truth, bse);
    /* per channel too: the channels' means differ (0.5, 1, 2) and their
     * variance does not, so v_iid's shape across them must be the
     * variance's, whatever level kappa gives it (a sum of squares that
     * does not weight the iterations by their samples grows with the
     * mean: its channels would split apart) */
    for (c = 0; c < 3; c++) {
        double mc = channel_mean(&v, c);
        printf("# %s: bars_variance channel %d %.5g\n", name, c, mc);
        TEST_ASSERT(fabs(mc / truth - 1) < 4 * sqrt(3.0) * bse / truth + 0.03,
                    "%s: bars_variance channel %d %g, sigma^2 / S %g", name, c, mc, truth);
    }
    bars_free(&b);
    img_free(&v);
    sched_destroy(pool);
}

/* Stratified samples, as the sequence makes them where a pixel holds a
 * light's edge: within each replicate the iterations come in antithetic
 * pairs (i and i + 2 take mu + a and mu - a, a new a per pixel and pair),
 * so each replicate's mean is exact and the image has no variance at all,
 * while the iterations' spread, v_iid, is large.  bars_parts, which the
 * balance compares across the two parts, must read the variance the
 * image has (v_iid read here would make the PT part look as large as the
 * iterations' spread: several times what Cornell's PT part has). */
static void stratified(void)
{
    static double sum[3 * NP], s2[3 * NP];
    struct bars b;
    struct err e;
    double samples[2] = {0, 0}, vpt, vph, vsh, iid = 0;
    size_t p, k;
    int i, c, n = 16;
    memset(sum, 0, sizeof sum);
    memset(s2, 0, sizeof s2);
    if (bars_init(&b, NP, 0, &e)) {
        TEST_ASSERT(0, "stratified: set up: %s", e.msg);
        return;
    }
    b.spp_ref = 2;
    for (i = 0; i < n; i++) {
        int pair = (i / 4) * 2 + i % 2, sign = i % 4 < 2 ? 1 : -1;
        for (p = 0; p < NP; p++) {
            struct rng r = rng_make(9, RNG_STREAM_EYE, (uint64_t)pair, (uint64_t)p);
            double d[3];
            for (c = 0; c < 3; c++) {
                d[c] = 2 * (1 + sign * gauss(&r));
                sum[3 * p + (size_t)c] += d[c];
                s2[3 * p + (size_t)c] += d[c] * d[c];
            }
            bars_add_pt(&b, i, 2, p, d);
        }
        samples[i % 2] += 2;
    }
    for (k = 0; k < 3 * NP; k++)
        iid += (s2[k] - sum[k] * sum[k] / n) / (4.0 * n * (n - 1));
    bars_parts(&b, sum, n, samples, NULL, &vpt, &vph, &vsh);
    printf("# stratified: bars_parts %.3g, v_iid %.3g (the image's variance: 0)\n", vpt, iid);
    TEST_ASSERT(iid > 1 && vpt < 1e-6 * iid,
                "stratified: bars_parts %g reads the image's variance (0), not v_iid %g", vpt, iid);
    bars_free(&b);
}

/* One decision at 8 iterations on equal rays, PT variance 1 and photon
 * variance vph: photon rays per PT ray wanted sqrt(vph). */
static void decide(double vph, int *spp, int *step)
{
    struct balance b;
    struct balance_evidence ev = {8, 1, 0, 100, 100, 0};
    ev.v_ph = ev.v_shot = vph; /* all of it photon noise (test_shot.c: the rest) */
    balance_init(&b, 1, 1000, 8000, 2);
    balance_decide(&b, &ev);
    *spp = balance_spp(&b);
    *step = b.step;
    TEST_ASSERT(b.dec[0].spp == *spp, "the decision records its spp");
}

static void rule(void)
{
    int spp, step;
    decide(4, &spp, &step); /* want 2: scale 2 within the floors */
    TEST_ASSERT(spp == 2 && step == 2, "want 2: spp %d step %d, not 2 and 2", spp, step);
    decide(1.0 / 64, &spp, &step); /* want 1/8: scale 1/8 per 2 spp, 1/4 per 4 */
    TEST_ASSERT(spp == 4 && step == BALANCE_STEP_MIN, "want 1/8: spp %d step %d", spp, step);
    decide(1e-8, &spp, &step); /* want 1e-4: spp to its cap, the scale at its floor */
    TEST_ASSERT(spp == 2 * BALANCE_SPP_FACTOR && step == BALANCE_STEP_MIN,
                "want 1e-4: spp %d step %d", spp, step);
    decide(32 * 32, &spp, &step); /* want 32: 16 at spp 1, still above 8: the floor 1 */
    TEST_ASSERT(spp == BALANCE_SPP_MIN && step == BALANCE_STEP_MAX, "want 32: spp %d step %d",
                spp, step);
}

/* A white box lit by a small lamp, with a mirror bead in a corner: its
 * caustic is all the photons have, and little -- for every seed little
 * enough against the PT part at the first decision that the scale meets
 * its floor and spp its cap.  The PT part is what the replicates see
 * (bars_parts), and the lamp's edges in view are stratified, so it is
 * smaller than its iterations' spread: a bead of radius 0.02 left some
 * seeds' photon part within a factor 2^6 of it and their spp below the
 * cap. */
static const char *const box =
    "size 16 16\ncamera 0.5 0.5 -1.2 0.5 0.5 0 0 1 0 50\n"
    "material white diffuse 0.7 0.7 0.7\nmaterial lamp emissive 20 20 20\n"
    "material chrome mirror 0.9 0.9 0.9\n"
    "v 0 0 0\nv 0 0 1\nv 1 0 1\nv 1 0 0\nv 0 1 0\nv 0 1 1\nv 1 1 1\nv 1 1 0\n"
    "use white\nf 1 2 3 4\nf 5 8 7 6\nf 2 6 7 3\nf 4 3 7 8\nf 1 5 6 2\n"
    "v 0.45 0.99 0.45\nv 0.55 0.99 0.45\nv 0.55 0.99 0.55\nv 0.45 0.99 0.55\n"
    "use lamp\nf 9 10 11 12\nuse chrome\nsphere 0.9 0.05 0.9 0.006\n";

static int start(struct render_opts *o, struct scene *s, struct render *r)
{
    struct err e;
    scene_init(s);
    if (parse_scene_string(box, "box", s, &e) || render_init(r, s, o, &e)) {
        printf("box: %s\n", e.msg);
        return -1;
    }
    return 0;
}

static void box_opts(struct render_opts *o, int threads, uint64_t seed)
{
    render_opts_default(o);
    o->threads = threads;
    o->seed = seed;
    o->photons_deposit = 200;
    o->photons_emit = 2000;
    o->balance = 1;
}

/* Part 3: a schedule forced through bal.spp (the balance off). */
static void sequence(void)
{
    static const int sp[] = {2, 2, 1, 3, 4, 4, 1, 2, 5, 2, 3};
    unsigned char used[2][64];
    struct render_opts o;
    struct scene s;
    struct render r;
    struct err e;
    double total = 0;
    int i, k, bad = 0, n[2] = {0, 0};
    memset(used, 0, sizeof used);
    box_opts(&o, 2, 1);
    o.balance = 0;
    o.algo = RENDER_PT;
    if (start(&o, &s, &r)) {
        TEST_ASSERT(0, "the box");
        return;
    }
    for (i = 0; i < 11; i++) {
        r.bal.spp = sp[i];
        render_iterate(&r, &e);
        for (k = 0; k < r.pt.spp; k++) {
            uint64_t j = pt_sample_index(&r.pt, i, k);
            bad += j >= 64 || used[i % 2][j]++;
        }
        n[i % 2] += sp[i];
        total += sp[i];
    }
    for (i = 0; i < 2; i++)
        for (k = 0; k < 64; k++)
            bad += used[i][k] != (k < n[i]);
    TEST_ASSERT(bad == 0, "%d points of the replicates' sequences skipped or taken twice", bad);
    TEST_ASSERT(r.counters.samples[0] + r.counters.samples[1] == total,
                "the image's samples %g, taken %g", r.counters.samples[0] + r.counters.samples[1],
                total);
    render_free(&r);
    scene_free(&s);
}

/* Part 4: 1 against 2 threads, and spp moved. */
static void threads(void)
{
    struct render_opts o;
    struct scene s[2];
    struct render r[2];
    struct err e;
    int t, i;
    for (t = 0; t < 2; t++) {
        box_opts(&o, t + 1, 1);
        if (start(&o, &s[t], &r[t])) {
            TEST_ASSERT(0, "the box");
            return;
        }
        for (i = 0; i < 12; i++)
            render_iterate(&r[t], &e);
    }
    printf("# box: spp %d after the decision at 8 (scale %g)\n", r[0].bal.spp,
           balance_scale(&r[0].bal));
    TEST_ASSERT(r[0].bal.ndec == 1 && r[0].bal.dec[0].spp > 2 && r[0].pt.spp == r[0].bal.spp,
                "spp did not move: %d decisions, spp %d", r[0].bal.ndec, r[0].bal.spp);
    TEST_ASSERT(memcmp(&r[0].bal, &r[1].bal, sizeof r[0].bal) == 0,
                "the decisions differ between 1 and 2 threads");
    TEST_ASSERT(memcmp(r[0].image.rgb, r[1].image.rgb, sizeof(float) * 3 * 256) == 0,
                "the images differ between 1 and 2 threads");
    for (t = 0; t < 2; t++) {
        render_free(&r[t]);
        scene_free(&s[t]);
    }
}

/* Part 4: the seeds' spread against their error bars, q = sum of the
 * empirical variances over the sum of the mean estimates. */
static void calibrated(int seeds)
{
    static double img[16][768], var[16][768];
    int sch[16], sd, i;
    double emp = 0, est = 0;
    size_t k;
    for (sd = 0; sd < seeds; sd++) {
        struct render_opts o;
        struct scene s;
        struct render r;
        struct err e;
        box_opts(&o, 2, (uint64_t)sd + 1);
        o.variance = 1;
        if (start(&o, &s, &r)) {
            TEST_ASSERT(0, "the box");
            return;
        }
        for (i = 0; i < 16; i++)
            render_iterate(&r, &e);
        for (k = 0; k < 768; k++) {
            img[sd][k] = (double)r.image.rgb[k];
            var[sd][k] = fabs((double)r.variance.rgb[k]);
        }
        sch[sd] = r.bal.ndec == 1 ? r.bal.dec[0].spp : -1; /* the decision at 8 */
        render_free(&r);
        scene_free(&s);
    }
    for (sd = 1; sd < seeds; sd++)
        TEST_ASSERT(sch[sd] == sch[0], "seed %d took spp %d, seed 1 %d", sd + 1, sch[sd], sch[0]);
    for (k = 0; k < 768; k++) {
        double m = 0, v = 0, me = 0;
        for (sd = 0; sd < seeds; sd++) {
            m += img[sd][k] / seeds;
            me += var[sd][k] / seeds;
        }
        for (sd = 0; sd < seeds; sd++)
            v += (img[sd][k] - m) * (img[sd][k] - m) / (seeds - 1);
        emp += v;
        est += me;
    }
    printf("# box, %d seeds, spp 2 then %d: q %.3f\n", seeds, sch[0], emp / est);
    TEST_ASSERT(sch[0] > 2 && emp / est >= 0.8 && emp / est <= 1.3, "q = %.3f (spp %d)",
                emp / est, sch[0]);
}

int main(void)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    estimator("spp 2 then 32", sched_auto, 16);
    estimator("uneven replicates", sched_uneven, 16);
    stratified();
    rule();
    sequence();
    threads();
    calibrated(q && strcmp(q, "1") == 0 ? 8 : 16);
    return TEST_REPORT("test_balance");
}
