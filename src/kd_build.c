/* kd_build.c -- building the kd-tree of kd.h, serially or on a worker pool.
 *
 * Per node [Jensen 2001, §6.3]: take the bounding box of the node's points,
 * split on the axis of largest extent (lowest axis on ties; a node of
 * identical points splits on x), and move the median along that axis to
 * slot m with a selection.  The selection is a quickselect with Dijkstra's
 * three-way partition ("<", "==", ">" the pivot), so runs of equal
 * coordinates -- duplicates, coplanar or collinear clouds -- cost one pass
 * instead of degrading to O(n^2).  A pass budget of ~2 log2(n) guards
 * against unlucky pivots: past it the range is heapsorted, O(k log k).  Each
 * level is expected O(n), the build O(n log n).
 *
 * In parallel, with the same tree for every thread count [docs/design.md,
 * "Determinism"]: the work is cut by the data alone, never by the pool.  A
 * tree of n >= KD_PAR_MIN points builds its top KD_TOP levels one level at a
 * time, each level's node ranges cut into chunks of KD_CHUNK slots, and then
 * its 2^KD_TOP subtrees as independent jobs.  A top node's median is found
 * without a serial pass over the node: two pivots a <= b are read from a
 * fixed sample of the node so that the median's rank lies between them; the
 * chunks count their keys < a and > b, a prefix sum in chunk order gives
 * each chunk its output slots, a stable scatter into the scratch arrays
 * leaves [< a][a, b][> b], and the median is selected inside the middle
 * group alone (about 2 KD_BAND / KD_SAMPLE of the node).  Should the
 * median's rank fall outside the middle (a poor sample), that node is
 * selected in place instead -- slower, the same rules.  Without a pool the
 * same jobs run in order, so kd_build and kd_build_pool give one tree.
 * Every step is either exact (bounding boxes, counts) or a function of the
 * slots' contents in slot order, so no step depends on which worker ran it.
 */
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "kd.h"
#include "sched.h"

#define KD_PAR_MIN 16384 /* fewer points: the serial build */
#define KD_TOP 3         /* levels built chunk by chunk, then 2^KD_TOP subtree jobs */
#define KD_TOP_NODES (1 << KD_TOP)
#define KD_CHUNK 4096 /* slots per chunk job */
#define KD_SAMPLE 256 /* pivot sample of a top node */
#define KD_BAND 16    /* pivots: KD_BAND sample ranks either side of the median's */

/* Slots [lo, hi) of top node `node`, and what the level's passes found. */
struct kd_chunk {
    int node, lo, hi;
    vec3 a, b;          /* bounding box of its points */
    int nlt, ngt;       /* keys < pivot a, > pivot b */
    int olt, omid, ogt; /* first output slot of each of the three groups */
    int bad;            /* (loading) first non-finite input point, or -1 */
};

/* A node of the level being built. */
struct kd_top {
    int lo, hi, m, ax;
    real pa, pb;    /* the pivots */
    int nlt, nmid;  /* group sizes; nmid < 0: select in place */
};

struct kd_par {
    struct kd *t;
    const vec3 *pts;
    struct kd_top node[KD_TOP_NODES];
    int nnode, nchunk;
};

/* Make room for n slots.  Grows to n + n/8 so that the next, slightly larger
 * pass does not reallocate; never shrinks (kd_free does).  The parallel
 * build's scratch comes with the first tree that needs it. */
static int kd_reserve(struct kd *t, int n, struct err *e)
{
    size_t cap, per = sizeof *t->index + sizeof *t->pos + sizeof *t->axis;
    if (n > t->cap) {
        cap = (size_t)n + (size_t)n / 8;
        if (cap > (size_t)INT_MAX)
            cap = (size_t)INT_MAX;
        if (cap > (size_t)-1 / (per + sizeof *t->spos + sizeof *t->sidx))
            return err_set(e, NULL, 0, "kd: %d points do not fit in memory", n);
        kd_free(t); /* nothing is kept across a rebuild: free + malloc, no copying */
        t->index = malloc(cap * sizeof *t->index);
        t->pos = malloc(cap * sizeof *t->pos);
        t->axis = malloc(cap * sizeof *t->axis);
        if (!t->index || !t->pos || !t->axis) {
            kd_free(t);
            return err_oom(e, NULL, 0, "the kd-tree", cap * per);
        }
        t->cap = (int)cap;
    }
    if (n >= KD_PAR_MIN && !t->spos) {
        size_t nc = (size_t)t->cap / KD_CHUNK + KD_TOP_NODES + 1;
        t->scratch_bytes = (size_t)t->cap * (sizeof *t->spos + sizeof *t->sidx) + nc * sizeof *t->chunk;
        t->spos = malloc((size_t)t->cap * sizeof *t->spos);
        t->sidx = malloc((size_t)t->cap * sizeof *t->sidx);
        t->chunk = malloc(nc * sizeof *t->chunk);
        if (!t->spos || !t->sidx || !t->chunk) {
            size_t b = t->scratch_bytes;
            kd_free(t);
            return err_oom(e, NULL, 0, "the kd-tree's build scratch", b);
        }
    }
    return 0;
}

MCPM_INLINE void kd_swap(struct kd *t, int i, int j)
{
    vec3 p = t->pos[i];
    int k = t->index[i];
    t->pos[i] = t->pos[j];
    t->index[i] = t->index[j];
    t->pos[j] = p;
    t->index[j] = k;
}

MCPM_INLINE real kd_key(const struct kd *t, int i, int ax) { return v3_get(t->pos[i], ax); }

/* Heap sift-down over slots base + [0, n), max-heap on the axis key. */
static void kd_sift(struct kd *t, int base, int root, int n, int ax)
{
    for (;;) {
        int c = 2 * root + 1;
        if (c >= n)
            return;
        if (c + 1 < n && kd_key(t, base + c + 1, ax) > kd_key(t, base + c, ax))
            c++;
        if (!(kd_key(t, base + c, ax) > kd_key(t, base + root, ax)))
            return;
        kd_swap(t, base + root, base + c);
        root = c;
    }
}

/* Sort slots [lo, hi) on axis ax: the guaranteed O(k log k) fallback. */
static void kd_heapsort(struct kd *t, int lo, int hi, int ax)
{
    int n = hi - lo, i;
    for (i = n / 2 - 1; i >= 0; i--)
        kd_sift(t, lo, i, n, ax);
    for (i = n - 1; i > 0; i--) {
        kd_swap(t, lo, lo + i);
        kd_sift(t, lo, 0, i, ax);
    }
}

MCPM_INLINE real kd_median3(real a, real b, real c)
{
    if (a > b) {
        real s = a;
        a = b;
        b = s;
    }
    /* now a <= b: the median of the three is c clamped to [a, b] */
    return c < a ? a : c > b ? b : c;
}

static int kd_ilog2(int n)
{
    int l = 0;
    while (n > 1) {
        n >>= 1;
        l++;
    }
    return l;
}

/* Reorder [lo, hi) so that slot k holds the k-th smallest key on axis ax,
 * slots before it keys <= it, slots after it keys >= it. */
static void kd_select(struct kd *t, int lo, int hi, int k, int ax)
{
    int budget = 2 * kd_ilog2(hi - lo) + 4;
    while (hi - lo > 1) {
        int lt = lo, i = lo, gt = hi;
        real v;
        if (budget-- == 0) {
            kd_heapsort(t, lo, hi, ax);
            return;
        }
        v = kd_median3(kd_key(t, lo, ax), kd_key(t, lo + (hi - lo) / 2, ax), kd_key(t, hi - 1, ax));
        /* Dijkstra: [lo,lt) < v, [lt,i) == v, [i,gt) unseen, [gt,hi) > v */
        while (i < gt) {
            real x = kd_key(t, i, ax);
            if (x < v)
                kd_swap(t, lt++, i++);
            else if (x > v)
                kd_swap(t, i, --gt);
            else
                i++;
        }
        if (k < lt)
            hi = lt;
        else if (k >= gt)
            lo = gt;
        else
            return; /* k lands in the run equal to v: done */
    }
}

/* Axis of largest extent of the box [a, b]; lowest axis on ties. */
static int kd_box_axis(vec3 a, vec3 b)
{
    real ex = b.x - a.x, ey = b.y - a.y, ez = b.z - a.z;
    if (ex >= ey && ex >= ez)
        return 0;
    return ey >= ez ? 1 : 2;
}

/* Axis of largest extent of the points in [lo, hi). */
static int kd_split_axis(const struct kd *t, int lo, int hi)
{
    vec3 a = t->pos[lo], b = t->pos[lo];
    int i;
    for (i = lo + 1; i < hi; i++) {
        a = v3_min(a, t->pos[i]);
        b = v3_max(b, t->pos[i]);
    }
    return kd_box_axis(a, b);
}

/* Build the subtree [lo, hi).  Recursion on the left child, a loop on the
 * right one; the depth is bounded by log2(n) (kd.c's design comment). */
static void kd_build_node(struct kd *t, int lo, int hi)
{
    while (hi - lo > KD_LEAF_SIZE) {
        int m = lo + (hi - lo) / 2;
        int ax = kd_split_axis(t, lo, hi);
        kd_select(t, lo, hi, m, ax);
        t->axis[m] = (unsigned char)ax;
        kd_build_node(t, lo, m);
        lo = m + 1;
    }
    if (hi > lo)
        memset(t->axis + lo, KD_AXIS_LEAF, (size_t)(hi - lo));
}

/* ---- the parallel passes ------------------------------------------------ */

/* sched_for, or the jobs in order on the caller without a pool. */
static void kd_for(struct sched *pool, int njobs, sched_job_fn fn, void *ctx)
{
    int i;
    if (pool) {
        sched_for(pool, njobs, fn, ctx);
        return;
    }
    for (i = 0; i < njobs; i++)
        fn(ctx, i, 0);
}

/* Cut the nodes' ranges (or, with nnode = 1 and node 0 = [0, n), the
 * input) into chunks of at most KD_CHUNK slots. */
static void kd_cut(struct kd_par *p)
{
    int k, c = 0;
    for (k = 0; k < p->nnode; k++) {
        int lo;
        for (lo = p->node[k].lo; lo < p->node[k].hi; lo += KD_CHUNK, c++) {
            struct kd_chunk *ch = &p->t->chunk[c];
            ch->node = k;
            ch->lo = lo;
            ch->hi = p->node[k].hi - lo > KD_CHUNK ? lo + KD_CHUNK : p->node[k].hi;
        }
    }
    p->nchunk = c;
}

/* Copy a chunk of the input, check it is finite, take its box. */
static void kd_load_job(void *ctx, int job, int worker)
{
    struct kd_par *p = ctx;
    struct kd *t = p->t;
    struct kd_chunk *c = &t->chunk[job];
    int i;
    (void)worker;
    c->bad = -1;
    c->a = c->b = p->pts[c->lo];
    for (i = c->lo; i < c->hi; i++) {
        vec3 q = p->pts[i];
        if (!v3_isfinite(q) && c->bad < 0)
            c->bad = i;
        t->pos[i] = q;
        t->index[i] = i;
        c->a = v3_min(c->a, q);
        c->b = v3_max(c->b, q);
    }
}

static void kd_box_job(void *ctx, int job, int worker)
{
    struct kd *t = ((struct kd_par *)ctx)->t;
    struct kd_chunk *c = &t->chunk[job];
    int i;
    (void)worker;
    c->a = c->b = t->pos[c->lo];
    for (i = c->lo + 1; i < c->hi; i++) {
        c->a = v3_min(c->a, t->pos[i]);
        c->b = v3_max(c->b, t->pos[i]);
    }
}

static void kd_count_job(void *ctx, int job, int worker)
{
    struct kd_par *p = ctx;
    struct kd_chunk *c = &p->t->chunk[job];
    const struct kd_top *nd = &p->node[c->node];
    int i;
    (void)worker;
    c->nlt = c->ngt = 0;
    for (i = c->lo; i < c->hi; i++) {
        real x = kd_key(p->t, i, nd->ax);
        c->nlt += x < nd->pa;
        c->ngt += x > nd->pb;
    }
}

/* Stable scatter of a chunk into the scratch arrays: [< a][a, b][> b]. */
static void kd_scatter_job(void *ctx, int job, int worker)
{
    struct kd_par *p = ctx;
    struct kd *t = p->t;
    const struct kd_chunk *c = &t->chunk[job];
    const struct kd_top *nd = &p->node[c->node];
    int i, lt = c->olt, mid = c->omid, gt = c->ogt;
    (void)worker;
    if (nd->nmid < 0)
        return;
    for (i = c->lo; i < c->hi; i++) {
        real x = kd_key(t, i, nd->ax);
        int o = x < nd->pa ? lt++ : x > nd->pb ? gt++ : mid++;
        t->spos[o] = t->pos[i];
        t->sidx[o] = t->index[i];
    }
}

/* The node's median into slot m: inside the middle group, or in place. */
static void kd_finish_job(void *ctx, int job, int worker)
{
    struct kd_par *p = ctx;
    struct kd *t = p->t;
    const struct kd_top *nd = &p->node[job];
    size_t len = (size_t)(nd->hi - nd->lo);
    (void)worker;
    if (nd->nmid < 0) {
        kd_select(t, nd->lo, nd->hi, nd->m, nd->ax);
    } else {
        memcpy(t->pos + nd->lo, t->spos + nd->lo, len * sizeof *t->pos);
        memcpy(t->index + nd->lo, t->sidx + nd->lo, len * sizeof *t->index);
        kd_select(t, nd->lo + nd->nlt, nd->lo + nd->nlt + nd->nmid, nd->m, nd->ax);
    }
    t->axis[nd->m] = (unsigned char)nd->ax;
}

static void kd_subtree_job(void *ctx, int job, int worker)
{
    struct kd_par *p = ctx;
    (void)worker;
    kd_build_node(p->t, p->node[job].lo, p->node[job].hi);
}

static int kd_cmp_real(const void *a, const void *b)
{
    real x = *(const real *)a, y = *(const real *)b;
    return (x > y) - (x < y);
}

/* Axis and pivots of top node nd from its chunks' boxes and a sample. */
static void kd_pivots(struct kd_par *p, struct kd_top *nd, int k)
{
    real s[KD_SAMPLE];
    vec3 a = v3(0, 0, 0), b = a;
    int c, i, first = 1, len = nd->hi - nd->lo, ks;
    for (c = 0; c < p->nchunk; c++) {
        const struct kd_chunk *ch = &p->t->chunk[c];
        if (ch->node != k)
            continue;
        a = first ? ch->a : v3_min(a, ch->a);
        b = first ? ch->b : v3_max(b, ch->b);
        first = 0;
    }
    nd->m = nd->lo + len / 2;
    nd->ax = kd_box_axis(a, b);
    for (i = 0; i < KD_SAMPLE; i++)
        s[i] = kd_key(p->t, nd->lo + (int)((long long)i * len / KD_SAMPLE), nd->ax);
    qsort(s, KD_SAMPLE, sizeof s[0], kd_cmp_real);
    ks = (int)((long long)(nd->m - nd->lo) * KD_SAMPLE / len);
    nd->pa = s[ks - KD_BAND < 0 ? 0 : ks - KD_BAND];
    nd->pb = s[ks + KD_BAND >= KD_SAMPLE ? KD_SAMPLE - 1 : ks + KD_BAND];
}

/* Group sizes per node, and each chunk's output slots in chunk order. */
static void kd_offsets(struct kd_par *p)
{
    int k, c;
    for (k = 0; k < p->nnode; k++) {
        struct kd_top *nd = &p->node[k];
        int lt = 0, gt = 0, len = nd->hi - nd->lo, olt = nd->lo, omid, ogt;
        for (c = 0; c < p->nchunk; c++)
            if (p->t->chunk[c].node == k) {
                lt += p->t->chunk[c].nlt;
                gt += p->t->chunk[c].ngt;
            }
        nd->nlt = lt;
        nd->nmid = len - lt - gt;
        if (nd->m - nd->lo < lt || nd->m - nd->lo >= lt + nd->nmid)
            nd->nmid = -1; /* the median is not in [a, b]: select in place */
        omid = nd->lo + lt;
        ogt = omid + (len - lt - gt);
        for (c = 0; c < p->nchunk; c++) {
            struct kd_chunk *ch = &p->t->chunk[c];
            if (ch->node != k)
                continue;
            ch->olt = olt;
            ch->omid = omid;
            ch->ogt = ogt;
            olt += ch->nlt;
            ogt += ch->ngt;
            omid += (ch->hi - ch->lo) - ch->nlt - ch->ngt;
        }
    }
}

/* One top level: every node's median at its slot, then the next level's
 * nodes (left child, right child, in node order).  The root's chunks are
 * the load's, whose boxes are already taken. */
static void kd_level(struct kd_par *p, struct sched *pool, int boxed)
{
    struct kd_top next[KD_TOP_NODES];
    int k, nn = 0;
    kd_cut(p);
    if (!boxed)
        kd_for(pool, p->nchunk, kd_box_job, p);
    for (k = 0; k < p->nnode; k++)
        kd_pivots(p, &p->node[k], k);
    kd_for(pool, p->nchunk, kd_count_job, p);
    kd_offsets(p);
    kd_for(pool, p->nchunk, kd_scatter_job, p);
    kd_for(pool, p->nnode, kd_finish_job, p);
    for (k = 0; k < p->nnode; k++) {
        next[nn].lo = p->node[k].lo;
        next[nn++].hi = p->node[k].m;
        next[nn].lo = p->node[k].m + 1;
        next[nn++].hi = p->node[k].hi;
    }
    memcpy(p->node, next, (size_t)nn * sizeof next[0]);
    p->nnode = nn;
}

/* Load and build a tree of n >= KD_PAR_MIN points on the pool. */
static int kd_build_par(struct kd *t, const vec3 *pts, int n, struct sched *pool, struct err *e)
{
    struct kd_par p;
    int c, level;
    p.t = t;
    p.pts = pts;
    p.nnode = 1;
    p.node[0].lo = 0;
    p.node[0].hi = n;
    kd_cut(&p);
    kd_for(pool, p.nchunk, kd_load_job, &p);
    t->lo = t->chunk[0].a;
    t->hi = t->chunk[0].b;
    for (c = 0; c < p.nchunk; c++) {
        if (t->chunk[c].bad >= 0)
            return err_set(e, NULL, 0, "kd: point %d has a non-finite coordinate", t->chunk[c].bad);
        t->lo = v3_min(t->lo, t->chunk[c].a);
        t->hi = v3_max(t->hi, t->chunk[c].b);
    }
    for (level = 0; level < KD_TOP; level++)
        kd_level(&p, pool, level == 0);
    kd_for(pool, p.nnode, kd_subtree_job, &p);
    return 0;
}

/* Copy the input, reject non-finite coordinates, set the bounding box. */
static int kd_load(struct kd *t, const vec3 *pts, int n, struct err *e)
{
    int i;
    for (i = 0; i < n; i++) {
        if (!v3_isfinite(pts[i]))
            return err_set(e, NULL, 0, "kd: point %d has a non-finite coordinate", i);
        t->pos[i] = pts[i];
        t->index[i] = i;
    }
    if (n > 0) {
        t->lo = t->hi = pts[0];
        for (i = 1; i < n; i++) {
            t->lo = v3_min(t->lo, pts[i]);
            t->hi = v3_max(t->hi, pts[i]);
        }
    }
    return 0;
}

int kd_build_pool(struct kd *t, const vec3 *pts, int n, struct sched *pool, struct err *e)
{
    int rc;
    t->n = 0;
    t->lo = t->hi = v3(0, 0, 0);
    if (n < 0)
        return err_set(e, NULL, 0, "kd: negative point count %d", n);
    if (n > 0 && !pts)
        return err_set(e, NULL, 0, "kd: NULL points with n = %d", n);
    if (kd_reserve(t, n, e) != 0)
        return -1;
    if (n >= KD_PAR_MIN) {
        rc = kd_build_par(t, pts, n, pool, e);
    } else {
        rc = kd_load(t, pts, n, e);
        if (rc == 0)
            kd_build_node(t, 0, n);
    }
    if (rc != 0) {
        t->lo = t->hi = v3(0, 0, 0);
        return -1;
    }
    t->n = n;
    return 0;
}

int kd_build(struct kd *t, const vec3 *pts, int n, struct err *e)
{
    return kd_build_pool(t, pts, n, NULL, e);
}
