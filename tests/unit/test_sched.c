/* test_sched.c -- the worker pool and the tile mapping.
 *
 * Oracles: a per-job counter (every job exactly once, worker indices in
 * range) for many pool sizes, job counts and back-to-back batches; a
 * per-job-slot reduction that must be bit-identical for every thread count;
 * a coverage map proving tiles partition the image exactly.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rng.h"
#include "sched.h"
#include "test.h"

struct count_ctx {
    int *hits;    /* [njobs] */
    int *worker;  /* [njobs] worker that ran the job */
    int nthreads; /* for the range check */
    int bad_worker;
};

static void count_job(void *ctx, int job, int worker)
{
    struct count_ctx *c = ctx;
    c->hits[job]++;
    c->worker[job] = worker;
}

static void test_exactly_once(void)
{
    static const int threads[4] = {1, 2, 3, 8};
    static const int jobs[6] = {0, 1, 7, 1000, 2, 33};
    struct count_ctx c;
    struct sched *s;
    struct err e;
    int ti, ji, rep, j;
    c.hits = malloc(1000 * sizeof *c.hits);
    c.worker = malloc(1000 * sizeof *c.worker);
    for (ti = 0; ti < 4; ti++) {
        int rc = sched_create(&s, threads[ti], &e);
        TEST_ASSERT(rc == 0, "create %d: %s", threads[ti], rc ? e.msg : "");
        if (rc)
            continue;
        c.nthreads = sched_nthreads(s);
        TEST_ASSERT(c.nthreads == (MCPM_HAVE_THREADS ? threads[ti] : 1), "nthreads %d",
                    c.nthreads);
        /* Back-to-back batches on one pool: a lost wake-up or a stale
         * batch would show up as a missing or doubled job (or a hang). */
        for (rep = 0; rep < 20; rep++) {
            for (ji = 0; ji < 6; ji++) {
                int n = jobs[ji], bad = 0, badw = 0;
                memset(c.hits, 0, 1000 * sizeof *c.hits);
                sched_for(s, n, count_job, &c);
                for (j = 0; j < 1000; j++) {
                    bad += c.hits[j] != (j < n ? 1 : 0);
                    if (j < n)
                        badw += c.worker[j] < 0 || c.worker[j] >= c.nthreads;
                }
                if (rep == 0 || bad || badw) {
                    TEST_ASSERT(bad == 0, "%d threads, %d jobs: %d wrong counts", threads[ti],
                                n, bad);
                    TEST_ASSERT(badw == 0, "%d threads, %d jobs: worker out of range",
                                threads[ti], n);
                }
            }
        }
        sched_for(s, -5, count_job, NULL); /* no call: would crash on NULL */
        sched_destroy(s);
    }
    free(c.hits);
    free(c.worker);
}

/* Each job fills its own slot with a sum of random numbers of its own key;
 * the reduction in job order must not depend on the thread count. */
struct sum_ctx {
    double *slot;
};

static void sum_job(void *ctx, int job, int worker)
{
    struct sum_ctx *c = ctx;
    struct rng r = rng_make(77, RNG_STREAM_TEST, (uint64_t)job, 0);
    double acc = 0.0;
    int k, n = 50 + job % 200; /* uneven cost */
    (void)worker;
    for (k = 0; k < n; k++)
        acc += rng_uniform_d(&r) * 1e-3 + (double)k;
    c->slot[job] = acc;
}

static double reduce(int nthreads, int njobs)
{
    struct sum_ctx c;
    struct sched *s;
    struct err e;
    double total = 0.0;
    int j;
    c.slot = calloc((size_t)njobs, sizeof *c.slot);
    if (sched_create(&s, nthreads, &e) != 0) {
        free(c.slot);
        return -1.0;
    }
    sched_for(s, njobs, sum_job, &c);
    sched_destroy(s);
    for (j = 0; j < njobs; j++)
        total += c.slot[j];
    free(c.slot);
    return total;
}

static void test_deterministic_sum(void)
{
    double ref = reduce(1, 2000);
    static const int threads[4] = {2, 3, 5, 8};
    int i;
    TEST_ASSERT(ref > 0.0, "reference sum %g", ref);
    for (i = 0; i < 4; i++) {
        double got = reduce(threads[i], 2000);
        TEST_ASSERT(memcmp(&got, &ref, sizeof got) == 0, "%d threads: %.17g vs %.17g",
                    threads[i], got, ref);
    }
}

static void test_tiles(void)
{
    static const int cases[][3] = {{1, 1, 16}, {17, 5, 4}, {100, 37, 16}, {16, 16, 16},
                                   {15, 33, 7}, {3, 2, 64}, {64, 1, 1},  {1, 40, 3}};
    int ci;
    for (ci = 0; ci < (int)(sizeof cases / sizeof cases[0]); ci++) {
        int w = cases[ci][0], h = cases[ci][1], t = cases[ci][2];
        int n = sched_tile_count(w, h, t), i, bad = 0, order = 1, px;
        int want = ((w + t - 1) / t) * ((h + t - 1) / t);
        unsigned char *cov = calloc((size_t)w * (size_t)h, 1);
        struct sched_tile prev = {0, 0, 0, 0};
        TEST_ASSERT(n == want, "%dx%d/%d: %d tiles, want %d", w, h, t, n, want);
        for (i = 0; i < n; i++) {
            struct sched_tile r = sched_tile_rect(w, h, t, i);
            int x, y;
            if (r.x0 < 0 || r.y0 < 0 || r.x1 > w || r.y1 > h || r.x0 >= r.x1 ||
                r.y0 >= r.y1 || r.x1 - r.x0 > t || r.y1 - r.y0 > t) {
                bad++;
                continue;
            }
            if (i > 0 && !(r.y0 > prev.y0 || (r.y0 == prev.y0 && r.x0 > prev.x0)))
                order = 0;
            prev = r;
            for (y = r.y0; y < r.y1; y++)
                for (x = r.x0; x < r.x1; x++)
                    cov[y * w + x]++;
        }
        TEST_ASSERT(bad == 0, "%dx%d/%d: %d bad rects", w, h, t, bad);
        TEST_ASSERT(order, "%dx%d/%d: not in scanline order", w, h, t);
        for (px = 0, i = 0; px < w * h; px++)
            i += cov[px] != 1;
        TEST_ASSERT(i == 0, "%dx%d/%d: %d pixels not covered exactly once", w, h, t, i);
        free(cov);
    }
    {
        struct sched_tile r = sched_tile_rect(10, 10, 4, 9);
        TEST_ASSERT(r.x0 == 0 && r.x1 == 0 && r.y0 == 0 && r.y1 == 0, "index past end empty");
        r = sched_tile_rect(10, 10, 4, -1);
        TEST_ASSERT(r.x1 == 0 && r.y1 == 0, "negative index empty");
        TEST_ASSERT(sched_tile_count(10, 10, 0) == 0 && sched_tile_count(0, 10, 4) == 0,
                    "degenerate tile counts");
        r = sched_tile_rect(10, 10, 4, 8);
        TEST_ASSERT(r.x0 == 8 && r.x1 == 10 && r.y0 == 8 && r.y1 == 10, "last tile clipped");
    }
}

static void test_misc(void)
{
    struct sched *s = NULL;
    struct err e;
    double t0, t1;
    struct timespec nap = {0, 20 * 1000 * 1000};
    err_clear(&e);
    TEST_ASSERT(sched_create(&s, 0, &e) == -1 && s == NULL && e.msg[0], "0 threads rejected");
    TEST_ASSERT(sched_create(&s, SCHED_MAX_THREADS + 1, &e) == -1, "too many threads");
    TEST_ASSERT(sched_cpu_count() >= 1, "cpu count %d", sched_cpu_count());
    if (!MCPM_HAVE_THREADS)
        TEST_ASSERT(sched_cpu_count() == 1, "single-threaded build has 1 cpu");
    t0 = sched_seconds();
    nanosleep(&nap, NULL);
    t1 = sched_seconds();
#ifdef MCPM_ISO
    /* ISO's clock() is processor time: a nap does not advance it */
    TEST_ASSERT(t1 - t0 >= 0 && t1 - t0 < 5.0, "20 ms nap measured %g s", t1 - t0);
#else
    TEST_ASSERT(t1 - t0 >= 0.015 && t1 - t0 < 5.0, "20 ms nap measured %g s", t1 - t0);
#endif
    sched_destroy(NULL);
}

int main(void)
{
    test_exactly_once();
    test_deterministic_sum();
    test_tiles();
    test_misc();
    return TEST_REPORT("sched");
}
