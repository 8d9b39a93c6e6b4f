/* test_kd.c -- the photon kd-tree against brute force.
 *
 * Oracle: for each cloud and query, the brute-force set {i : kd_dist2(pts[i],
 * p) <= r2} must equal the visited set exactly -- every index once, with the
 * same d2 bits -- and kd_count must equal its size.  Clouds stress the
 * median split: uniform, clustered Gaussian, heavy exact duplicates (with
 * +0/-0), integer grids (many points exactly on the sphere), coplanar,
 * collinear, all identical, coordinates so large that d2 overflows to inf
 * or so small that it underflows, and n = 0..8, 13, 1000, 100000.  Queries include
 * r2 = 0 at a data point, r2 set to a data point's own d2 (boundary),
 * negative / NaN / infinite r2 and far-away points.  Also: kd_validate's
 * structural checks (and that it catches corruption), memory reuse across
 * rebuilds, a node-visit bound for small radii, input errors, and concurrent
 * queries on one tree.  The parallel build (kd_build_pool) must give the
 * very arrays of kd_build on pools of 1, 2 and 3 threads, on clouds at and
 * above its size threshold, including one whose pivot sample misleads (the
 * in-place fallback); kd_query_slots must report the slots of kd_query's
 * points in kd_query's order; kd_query_box must report exactly the points
 * within r2 of its box (brute force), a superset of every query ball inside
 * it, and stop at its limit.
 */
#include <stdlib.h>
#include <string.h>

#include "kd.h"
#include "rng.h"
#include "sched.h"
#include "test.h"

#if MCPM_HAVE_THREADS
#include <pthread.h>
#endif

enum cloud {
    CLOUD_UNIFORM,
    CLOUD_GAUSS,
    CLOUD_DUPS,
    CLOUD_GRID,
    CLOUD_PLANE_Z,
    CLOUD_PLANE_XY,
    CLOUD_LINE_DIAG,
    CLOUD_LINE_X,
    CLOUD_SAME,
    CLOUD_HUGE,
    CLOUD_TINY,
    CLOUD_COUNT
};

static const char *const cloud_name[CLOUD_COUNT] = {
    "uniform", "gauss", "dups", "grid", "plane z", "plane x=y", "line diag", "line x", "same", "huge", "tiny"};

/* Smallest normal `real`: the tiny cloud's squared distances are subnormal. */
#ifdef MCPM_REAL_DOUBLE
#define TEST_REAL_MIN DBL_MIN
#else
#define TEST_REAL_MIN FLT_MIN
#endif

static real gauss(struct rng *g)
{
    real u = 1 - rng_uniform(g), v = rng_uniform(g);
    return r_sqrt(-2 * r_log(u)) * r_cos(2 * R_PI * v);
}

/* Three draws in x, y, z order (argument evaluation order is unspecified,
 * so v3(rng(), rng(), rng()) would differ between compilers). */
static vec3 urand3(struct rng *g, real lo, real hi)
{
    real x = lo + (hi - lo) * rng_uniform(g);
    real y = lo + (hi - lo) * rng_uniform(g);
    real z = lo + (hi - lo) * rng_uniform(g);
    return v3(x, y, z);
}

static vec3 cloud_point(enum cloud c, struct rng *g, const vec3 *centers)
{
    real a = 2 * rng_uniform(g) - 1, b = 2 * rng_uniform(g) - 1, z = 2 * rng_uniform(g) - 1;
    static const real dup[4] = {R(0.0), R(-0.0), R(0.5), R(-0.25)};
    switch (c) {
    case CLOUD_UNIFORM:
        return v3(a, b, z);
    case CLOUD_GAUSS: {
        vec3 m = centers[(int)(rng_uniform(g) * 5) % 5];
        real s = R(0.002) + R(0.05) * m.x * m.x; /* tight and loose clusters */
        real gx = gauss(g), gy = gauss(g), gz = gauss(g);
        return v3(m.x + s * gx, m.y + s * gy, m.z + s * gz);
    }
    case CLOUD_DUPS: { /* 4^3 = 64 distinct positions, +0 and -0 both present */
        vec3 u = urand3(g, 0, 4);
        return v3(dup[(int)u.x & 3], dup[(int)u.y & 3], dup[(int)u.z & 3]);
    }
    case CLOUD_GRID: { /* integers 0..8: squared distances are exact integers */
        vec3 u = urand3(g, 0, 9);
        return v3(r_floor(u.x), r_floor(u.y), r_floor(u.z));
    }
    case CLOUD_PLANE_Z:
        return v3(a, b, R(0.25));
    case CLOUD_PLANE_XY:
        return v3(a, a, z);
    case CLOUD_LINE_DIAG:
        return v3(a, a, a);
    case CLOUD_LINE_X:
        return v3(a, R(0.5), R(-0.5));
    case CLOUD_HUGE: /* differences and squares overflow to +inf */
        return v3_scale(v3(a, b, z), REAL_MAX / 4);
    case CLOUD_TINY: /* squares are subnormal or flush to 0 */
        return v3_scale(v3(a, b, z), R(0.01) * r_sqrt(TEST_REAL_MIN));
    case CLOUD_SAME:
    default:
        return v3(R(0.3), R(-0.2), R(0.7));
    }
}

static void make_cloud(enum cloud c, vec3 *pts, int n, uint64_t seed)
{
    struct rng g = rng_make(seed, RNG_STREAM_TEST, (uint64_t)c, (uint64_t)n);
    vec3 centers[5];
    int i;
    for (i = 0; i < 5; i++)
        centers[i] = urand3(&g, 0, 1);
    for (i = 0; i < n; i++)
        pts[i] = cloud_point(c, &g, centers);
}

/* ---- brute-force comparison ---------------------------------------------- */

struct visit {
    int n;
    int *cnt;         /* times each input index was visited */
    const vec3 *pts;
    vec3 p;
    int bad;          /* out-of-range index or d2 not bit-equal to kd_dist2 */
};

static void visit_fn(void *ctx, int i, real d2)
{
    struct visit *v = ctx;
    if (i < 0 || i >= v->n) {
        v->bad++;
        return;
    }
    v->cnt[i]++;
    if (d2 != kd_dist2(v->pts[i], v->p))
        v->bad++;
}

/* 0 if the query (p, r2) matches brute force exactly; resets v->cnt. */
static int check_query(const struct kd *t, struct visit *v, vec3 p, real r2, int *nfound)
{
    int i, expect = 0, wrong = 0, count;
    v->p = p;
    v->bad = 0;
    kd_query(t, p, r2, visit_fn, v);
    for (i = 0; i < v->n; i++) {
        int in = kd_dist2(v->pts[i], p) <= r2;
        expect += in;
        wrong += v->cnt[i] != in;
        v->cnt[i] = 0;
    }
    count = kd_count(t, p, r2);
    *nfound = expect;
    return wrong || v->bad || count != expect;
}

/* A random query for cloud pts: kind k picks how p and r2 are chosen. */
static void pick_query(const vec3 *pts, int n, int k, struct rng *g, vec3 *p, real *r2)
{
    vec3 q = n > 0 ? pts[(int)(rng_uniform(g) * (real)n) % n] : v3(0, 0, 0);
    vec3 rnd = urand3(g, R(-1.5), R(1.5));
    real r = rng_uniform(g);
    switch (k % 8) {
    case 0: /* r = 0 exactly at a data point: must find all its duplicates */
        *p = q;
        *r2 = 0;
        break;
    case 1: /* a data point exactly on the sphere */
        *p = rnd;
        *r2 = kd_dist2(q, rnd);
        break;
    case 2: /* near a data point, small radius */
        *p = v3_madd(q, rnd, R(0.01));
        *r2 = R(0.0004) * r * r;
        break;
    case 3: /* integer query and radius: ties on grids */
        *p = v3(r_floor(rnd.x * 4 + 4), r_floor(rnd.y * 4 + 4), r_floor(rnd.z * 4 + 4));
        *r2 = r_floor(r * 10);
        break;
    case 4: /* medium radius anywhere */
        *p = rnd;
        *r2 = R(0.25) * r * r;
        break;
    case 5: /* nothing or everything */
        *p = rnd;
        *r2 = r < R(0.2)   ? R(-1.0)
              : r < R(0.4) ? (real)REAL_MAX
              : r < R(0.6) ? (real)INFINITY
              : r < R(0.8) ? (real)NAN
                           : R(1e-30);
        break;
    case 6: /* on the sphere of a data point around another data point */
        *p = n > 0 ? pts[(int)(r * (real)n) % n] : rnd;
        *r2 = n > 0 ? kd_dist2(q, *p) : 0;
        break;
    default: /* far away */
        *p = v3_scale(rnd, 100);
        *r2 = r;
        break;
    }
}

/* kd_validate passes and slot s holds input point index[s]. */
static int check_layout(const struct kd *t, const vec3 *pts, int n)
{
    struct err e;
    int s;
    err_clear(&e);
    if (t->n != n || kd_validate(t, &e) != 0) {
        printf("  validate: %s\n", e.msg);
        return 1;
    }
    for (s = 0; s < n; s++)
        if (memcmp(&t->pos[s], &pts[t->index[s]], sizeof(vec3)) != 0)
            return 1;
    return 0;
}

static void test_cloud(struct kd *t, enum cloud c, int n, int nq, struct visit *v, vec3 *pts)
{
    struct err e;
    struct rng g = rng_make(7, RNG_STREAM_TEST, 1000 + (uint64_t)c, (uint64_t)n);
    int q, failed = 0, first = -1, found = 0, nf;
    make_cloud(c, pts, n, 42);
    TEST_ASSERT(kd_build(t, pts, n, &e) == 0, "%s n=%d: %s", cloud_name[c], n, e.msg);
    TEST_ASSERT(check_layout(t, pts, n) == 0, "%s n=%d: layout", cloud_name[c], n);
    v->n = n;
    v->pts = pts;
    for (q = 0; q < nq; q++) {
        vec3 p;
        real r2;
        pick_query(pts, n, q, &g, &p, &r2);
        if (check_query(t, v, p, r2, &nf) != 0) {
            failed++;
            if (first < 0)
                first = q;
        }
        found += nf;
    }
    TEST_ASSERT(failed == 0, "%s n=%d: %d of %d queries differ from brute force (first %d)",
                cloud_name[c], n, failed, nq, first);
    /* the queries must actually find things, or the test proves little */
    TEST_ASSERT(n == 0 || found > 0, "%s n=%d: no query found a point", cloud_name[c], n);
}

static void test_brute_force(struct kd *t)
{
    static const int small[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 13, 1000};
    int nmax = 100000, c, k;
    vec3 *pts = malloc((size_t)nmax * sizeof *pts);
    struct visit v;
    v.cnt = calloc((size_t)nmax, sizeof *v.cnt);
    TEST_ASSERT(pts && v.cnt, "out of memory");
    if (!pts || !v.cnt)
        return;
    for (c = 0; c < CLOUD_COUNT; c++) {
        for (k = 0; k < (int)(sizeof small / sizeof small[0]); k++)
            test_cloud(t, (enum cloud)c, small[k], small[k] > 100 ? 200 : 48, &v, pts);
        test_cloud(t, (enum cloud)c, nmax, 24, &v, pts);
    }
    free(pts);
    free(v.cnt);
}

/* ---- validation catches corruption ------------------------------------- */

static void test_validate(struct kd *t)
{
    enum { N = 500 };
    vec3 pts[N], tmp;
    struct err e;
    int k;
    make_cloud(CLOUD_UNIFORM, pts, N, 3);
    TEST_ASSERT(kd_build(t, pts, N, &e) == 0 && kd_validate(t, &e) == 0, "validate clean tree");
    /* slots 0 and N-1 lie on opposite sides of the root split */
    tmp = t->pos[0];
    t->pos[0] = t->pos[N - 1];
    t->pos[N - 1] = tmp;
    k = t->index[0];
    t->index[0] = t->index[N - 1];
    t->index[N - 1] = k;
    TEST_ASSERT(kd_validate(t, &e) != 0, "swapped slots across the root not caught");
    kd_build(t, pts, N, &e);
    t->index[5] = t->index[6];
    TEST_ASSERT(kd_validate(t, &e) != 0, "duplicate index not caught");
    kd_build(t, pts, N, &e);
    t->axis[0] = 1; /* slot 0 is inside a leaf bucket */
    TEST_ASSERT(kd_validate(t, &e) != 0, "leaf slot with a split axis not caught");
    kd_build(t, pts, N, &e);
    t->pos[N / 2].x = t->hi.x + 1;
    TEST_ASSERT(kd_validate(t, &e) != 0, "point outside the box not caught");
    kd_build(t, pts, N, &e);
}

/* ---- memory reuse ------------------------------------------------------ */

static void test_memory(struct kd *t)
{
    int n = 100000, j, grew = 0;
    size_t m1;
    vec3 *pts = malloc((size_t)(n + n / 20) * sizeof *pts);
    struct err e;
    if (!pts)
        return;
    make_cloud(CLOUD_UNIFORM, pts, n + n / 20, 5);
    kd_build(t, pts, n, &e);
    m1 = kd_memory_bytes(t);
    TEST_ASSERT(m1 >= (size_t)n * (sizeof(int) + sizeof(vec3) + 1), "memory %lu too small",
                (unsigned long)m1);
    kd_build(t, pts, n / 2, &e);
    TEST_ASSERT(kd_memory_bytes(t) == m1, "smaller rebuild changed memory");
    TEST_ASSERT(check_layout(t, pts, n / 2) == 0, "smaller rebuild layout");
    /* passes of similar size (up to +5%) never reallocate */
    for (j = 0; j < 10; j++) {
        int nj = n - 5000 + j * 1000;
        if (kd_build(t, pts, nj, &e) != 0 || kd_memory_bytes(t) != m1)
            grew++;
    }
    TEST_ASSERT(grew == 0, "%d of 10 similar-size rebuilds changed memory", grew);
    kd_build(t, pts, 0, &e);
    TEST_ASSERT(t->n == 0 && kd_memory_bytes(t) == m1, "n = 0 rebuild keeps memory");
    TEST_ASSERT(kd_count(t, v3(0, 0, 0), R(10.0)) == 0, "empty tree finds nothing");
    free(pts);
}

/* ---- complexity: work per query far below n ----------------------------- */

static int ilog2(int n)
{
    int l = 0;
    while (n > 1) {
        n >>= 1;
        l++;
    }
    return l;
}

static void test_complexity(struct kd *t)
{
    int n = 100000, q, nq = 400, max_path = 0;
    double tested = 0, found = 0;
    vec3 *pts = malloc((size_t)n * sizeof *pts);
    struct rng g = rng_make(11, RNG_STREAM_TEST, 77, 0);
    struct kd_stats st;
    struct err e;
    if (!pts)
        return;
    /* uniform in [-1,1]^3: r = 0.0576 holds ~10 points on average */
    make_cloud(CLOUD_UNIFORM, pts, n, 9);
    kd_build(t, pts, n, &e);
    for (q = 0; q < nq; q++) {
        vec3 p = urand3(&g, -1, 1);
        kd_query_stats(t, p, R(0.0576) * R(0.0576), &st);
        tested += st.tested;
        found += st.found;
        /* r = 0 off the data: one root-to-leaf path */
        kd_query_stats(t, p, 0, &st);
        if (st.nodes > max_path)
            max_path = st.nodes;
    }
    printf("  uniform n=%d: %.1f found, %.1f points tested per query\n", n, found / nq, tested / nq);
    TEST_ASSERT(found / nq > 5 && found / nq < 20, "mean found %.1f, expected ~10", found / nq);
    TEST_ASSERT(tested / nq < 300, "mean tested %.1f: not logarithmic", tested / nq);
    TEST_ASSERT(max_path <= ilog2(n), "r = 0 path visits %d nodes > log2 n", max_path);
    /* a line along x: only splits on x (the axis of largest extent) help */
    make_cloud(CLOUD_LINE_X, pts, n, 9);
    kd_build(t, pts, n, &e);
    for (q = 0, tested = found = 0; q < nq; q++) {
        vec3 p = v3(2 * rng_uniform(&g) - 1, R(0.5), R(-0.5));
        kd_query_stats(t, p, R(1e-4) * R(1e-4), &st);
        tested += st.tested;
        found += st.found;
    }
    TEST_ASSERT(found / nq > 5 && tested / nq < 300, "line x: %.1f found, %.1f tested", found / nq,
                tested / nq);
    /* a query far from every point touches nothing */
    kd_query_stats(t, v3(5, 5, 5), 1, &st);
    TEST_ASSERT(st.tested == 0 && st.nodes == 0, "far query tested %d points", st.tested);
    /* all identical: r = 0 at the point must report all of them */
    make_cloud(CLOUD_SAME, pts, n, 9);
    kd_build(t, pts, n, &e);
    TEST_ASSERT(kd_query_stats(t, pts[0], 0, &st) == n, "identical points: found %d", st.found);
    TEST_ASSERT(kd_count(t, v3_add(pts[0], v3(R(0.001), 0, 0)), R(1e-7)) == 0, "identical: miss");
    free(pts);
}

/* ---- errors ------------------------------------------------------------ */

static void test_errors(struct kd *t)
{
    vec3 pts[3];
    struct err e;
    pts[0] = v3(0, 0, 0);
    pts[1] = v3(1, 0, 0);
    pts[2] = v3(0, 0, 0);
    pts[2].y = (real)NAN;
    err_clear(&e);
    TEST_ASSERT(kd_build(t, pts, -1, &e) == -1 && e.msg[0], "n < 0 accepted");
    TEST_ASSERT(kd_build(t, NULL, 2, &e) == -1, "NULL points accepted");
    TEST_ASSERT(kd_build(t, NULL, 0, &e) == 0 && t->n == 0, "NULL with n = 0 is valid");
    err_clear(&e);
    TEST_ASSERT(kd_build(t, pts, 3, &e) == -1 && strstr(e.msg, "point 2"), "NaN accepted: '%s'",
                e.msg);
    TEST_ASSERT(t->n == 0 && kd_count(t, pts[0], 10) == 0, "failed build leaves a tree");
    pts[2].y = (real)INFINITY;
    TEST_ASSERT(kd_build(t, pts, 3, &e) == -1, "inf accepted");
    TEST_ASSERT(kd_build(t, pts, 2, &e) == 0 && kd_count(t, pts[0], 1) == 2, "rebuild after error");
}

/* ---- concurrent queries ------------------------------------------------ */

struct worker {
    const struct kd *t;
    uint64_t seed;
    long sum;
};

static void *worker_run(void *arg)
{
    struct worker *w = arg;
    struct rng g = rng_make(w->seed, RNG_STREAM_TEST, 99, 0);
    int q;
    w->sum = 0;
    for (q = 0; q < 20000; q++) {
        vec3 p = urand3(&g, -1, 1);
        w->sum += kd_count(w->t, p, R(0.01));
    }
    return NULL;
}

static void test_threads(struct kd *t)
{
    int n = 50000, k;
    vec3 *pts = malloc((size_t)n * sizeof *pts);
    struct worker w[2], ref[2];
    struct err e;
    if (!pts)
        return;
    make_cloud(CLOUD_GAUSS, pts, n, 13);
    kd_build(t, pts, n, &e);
    for (k = 0; k < 2; k++) {
        ref[k].t = w[k].t = t;
        ref[k].seed = w[k].seed = (uint64_t)k + 1;
        worker_run(&ref[k]);
    }
#if MCPM_HAVE_THREADS
    {
        pthread_t th[2];
        int ok = 1;
        for (k = 0; k < 2; k++)
            ok &= pthread_create(&th[k], NULL, worker_run, &w[k]) == 0;
        for (k = 0; ok && k < 2; k++)
            pthread_join(th[k], NULL);
        TEST_ASSERT(ok, "pthread_create failed");
    }
#else
    for (k = 0; k < 2; k++)
        worker_run(&w[k]);
#endif
    for (k = 0; k < 2; k++)
        TEST_ASSERT(w[k].sum == ref[k].sum && ref[k].sum > 0, "thread %d: %ld vs %ld", k,
                    w[k].sum, ref[k].sum);
    free(pts);
}

/* ---- the parallel build and slot queries -------------------------------- */

static int same_tree(const struct kd *a, const struct kd *b)
{
    size_t n = (size_t)a->n;
    return a->n == b->n && memcmp(a->pos, b->pos, n * sizeof *a->pos) == 0 &&
           memcmp(a->index, b->index, n * sizeof *a->index) == 0 &&
           memcmp(a->axis, b->axis, n) == 0 && memcmp(&a->lo, &b->lo, sizeof a->lo) == 0 &&
           memcmp(&a->hi, &b->hi, sizeof a->hi) == 0;
}

struct order {
    int n, cap, *v;
};

static void order_fn(void *ctx, int i, real d2)
{
    struct order *o = ctx;
    (void)d2;
    if (o->n < o->cap)
        o->v[o->n] = i;
    o->n++;
}

/* kd_query_slots reports the slots of kd_query's points, in its order;
 * a and b have room for t->n entries. */
static int check_slots(const struct kd *t, vec3 p, real r2, int *a, int *b)
{
    int i;
    struct order oa, ob;
    oa.n = ob.n = 0;
    oa.cap = ob.cap = t->n;
    oa.v = a;
    ob.v = b;
    kd_query(t, p, r2, order_fn, &oa);
    kd_query_slots(t, p, r2, order_fn, &ob);
    if (oa.n != ob.n || oa.n > t->n)
        return 1;
    for (i = 0; i < oa.n; i++)
        if (b[i] < 0 || b[i] >= t->n || t->index[b[i]] != a[i])
            return 1;
    return 0;
}

/* Pools of 1-3 threads build kd_build's tree from pts[0..n). */
static void check_pools(struct kd *ref, const vec3 *pts, int n, const char *what)
{
    struct kd t;
    struct err e;
    int th, q, bad = 0;
    int *a = malloc((size_t)n * sizeof *a), *b = malloc((size_t)n * sizeof *b);
    struct rng g = rng_make(5, RNG_STREAM_TEST, 123, (uint64_t)n);
    TEST_ASSERT(a && b, "out of memory");
    if (!a || !b) {
        free(a);
        free(b);
        return;
    }
    TEST_ASSERT(kd_build(ref, pts, n, &e) == 0 && kd_validate(ref, &e) == 0, "%s n=%d: %s", what,
                n, e.msg);
    for (th = 1; th <= 3; th++) {
        struct sched *pool;
        kd_init(&t);
        TEST_ASSERT(sched_create(&pool, th, &e) == 0, "pool of %d", th);
        TEST_ASSERT(kd_build_pool(&t, pts, n, pool, &e) == 0 && same_tree(&t, ref),
                    "%s n=%d: the %d-thread tree differs from kd_build's", what, n, th);
        TEST_ASSERT(kd_build_pool(&t, pts, n, pool, &e) == 0 && same_tree(&t, ref),
                    "%s n=%d: a %d-thread rebuild differs", what, n, th);
        sched_destroy(pool);
        kd_free(&t);
    }
    for (q = 0; q < 200; q++) {
        vec3 p;
        real r2;
        pick_query(pts, n, q, &g, &p, &r2);
        bad += check_slots(ref, p, r2, a, b);
    }
    free(a);
    free(b);
    TEST_ASSERT(bad == 0, "%s n=%d: %d slot queries disagree with kd_query", what, n, bad);
}

/* Squared distance from q to the box [a, b] as kd.h defines it. */
static real box_dist2(vec3 q, vec3 a, vec3 b)
{
    real g[3];
    int k;
    for (k = 0; k < 3; k++) {
        real x = v3_get(q, k), lo = v3_get(a, k), hi = v3_get(b, k);
        real d = x < lo ? lo - x : x > hi ? x - hi : 0;
        g[k] = d * d;
    }
    return g[0] + g[1] + g[2];
}

/* kd_query_box against brute force: each slot of the box's set once, and
 * the set of kd_query for every point of the box with a radius <= r2
 * (here: its corners and centre) inside it; -1 past max. */
static int check_box(const struct kd *t, vec3 a, vec3 b, real r2, int *slots, int *mark)
{
    int n = kd_query_box(t, a, b, r2, t->n, slots), i, expect = 0, bad = 0, c;
    for (i = 0; i < t->n; i++)
        mark[i] = 0;
    for (i = 0; i < n; i++)
        bad += slots[i] < 0 || slots[i] >= t->n || mark[slots[i]]++ != 0;
    for (i = 0; i < t->n; i++) {
        int in = box_dist2(t->pos[i], a, b) <= r2;
        expect += in;
        bad += in != (mark[i] != 0);
    }
    for (c = 0; c < 3; c++) {
        vec3 p = c == 0 ? a : c == 1 ? b : v3_scale(v3_add(a, b), R(0.5));
        for (i = 0; i < t->n; i++)
            bad += kd_dist2(t->pos[i], p) <= r2 && !mark[i];
    }
    if (expect > 0)
        bad += kd_query_box(t, a, b, r2, expect - 1, slots) != -1 ||
               kd_query_box(t, a, b, r2, expect, slots) != expect;
    return bad || n != expect;
}

static void test_box_query(struct kd *t)
{
    static const enum cloud clouds[] = {CLOUD_UNIFORM, CLOUD_GAUSS, CLOUD_DUPS, CLOUD_GRID,
                                        CLOUD_PLANE_Z, CLOUD_SAME, CLOUD_TINY};
    int n = 3000, c, q, bad = 0, found = 0;
    vec3 *pts = malloc((size_t)n * sizeof *pts);
    int *slots = malloc((size_t)n * sizeof *slots), *mark = malloc((size_t)n * sizeof *mark);
    struct err e;
    TEST_ASSERT(pts && slots && mark, "out of memory");
    for (c = 0; pts && slots && mark && c < (int)(sizeof clouds / sizeof clouds[0]); c++) {
        struct rng g = rng_make(9, RNG_STREAM_TEST, 500 + (uint64_t)c, 0);
        make_cloud(clouds[c], pts, n, 21);
        kd_build(t, pts, n, &e);
        for (q = 0; q < 64; q++) {
            vec3 p, a, b, s;
            real r2;
            pick_query(pts, n, q, &g, &p, &r2);
            s = v3_scale(urand3(&g, 0, 1), q % 3 == 0 ? 0 : R(0.05)); /* a point, or a box */
            a = v3_sub(p, s);
            b = v3_add(p, v3_scale(s, R(0.5)));
            bad += check_box(t, a, b, r2, slots, mark);
            found += kd_query_box(t, a, b, r2, n, slots) > 0;
        }
    }
    TEST_ASSERT(bad == 0, "%d box queries differ from brute force", bad);
    TEST_ASSERT(found > 50, "only %d box queries found points", found);
    free(pts);
    free(slots);
    free(mark);
}

static void test_pool_build(struct kd *t)
{
    static const enum cloud clouds[] = {CLOUD_UNIFORM, CLOUD_GAUSS, CLOUD_DUPS, CLOUD_PLANE_Z,
                                        CLOUD_LINE_X, CLOUD_SAME};
    static const int sizes[] = {16383, 16384, 20001, 70000};
    int nmax = 70000, c, k, i;
    vec3 *pts = malloc((size_t)nmax * sizeof *pts);
    struct err e;
    TEST_ASSERT(pts != NULL, "out of memory");
    if (!pts)
        return;
    for (c = 0; c < (int)(sizeof clouds / sizeof clouds[0]); c++)
        for (k = 0; k < (int)(sizeof sizes / sizeof sizes[0]); k++) {
            make_cloud(clouds[c], pts, sizes[k], 77);
            check_pools(t, pts, sizes[k], cloud_name[clouds[c]]);
        }
    /* every 64th point (the root's sample stride) far out: the sample's
     * pivots miss the median, and the root is selected in place */
    make_cloud(CLOUD_UNIFORM, pts, 16384, 78);
    for (i = 0; i < 16384; i += 64)
        pts[i].x = 100;
    check_pools(t, pts, 16384, "misleading sample");
    pts[17000 % 16384].z = (real)NAN;
    TEST_ASSERT(kd_build(t, pts, 16384, &e) == -1 && strstr(e.msg, "point 616") && t->n == 0,
                "NaN in a parallel build: '%s'", e.msg);
    free(pts);
}

int main(void)
{
    struct kd t;
    kd_init(&t);
    TEST_ASSERT(kd_count(&t, v3(0, 0, 0), 1) == 0 && kd_memory_bytes(&t) == 0, "empty tree");
    test_brute_force(&t);
    test_validate(&t);
    test_memory(&t);
    test_complexity(&t);
    test_errors(&t);
    test_threads(&t);
    test_pool_build(&t);
    test_box_query(&t);
    kd_free(&t);
    kd_free(&t); /* idempotent */
    TEST_ASSERT(t.n == 0 && t.pos == NULL && kd_memory_bytes(&t) == 0, "kd_free resets");
    return TEST_REPORT("kd");
}
