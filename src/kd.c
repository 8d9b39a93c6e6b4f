/* kd.c -- see kd.h for the contract and the slot-range layout.
 *
 * Design.  Three parallel arrays in tree order: pos (the point), index (its
 * input number), axis (split axis or KD_AXIS_LEAF).  A node is a range
 * [lo, hi); its point is the median slot m = lo + (hi - lo) / 2, so the
 * children [lo, m) and [m + 1, hi) both hold at most half of the range and
 * the depth is at most floor(log2 n) + 1 <= 31 for any int n.  That bound
 * sizes the fixed query stack (KD_STACK) -- no recursion, no allocation in a
 * query.
 *
 * Build, per node [Jensen 2001, §6.3]: take the bounding box of the node's
 * points, split on the axis of largest extent (lowest axis on ties; a node
 * of identical points splits on x), and move the median along that axis to
 * slot m with a selection.  The selection is a quickselect with Dijkstra's
 * three-way partition ("<", "==", ">" the pivot), so runs of equal
 * coordinates -- duplicates, coplanar or collinear clouds -- cost one pass
 * instead of degrading to O(n^2).  A pass budget of ~2 log2(n) guards against
 * unlucky pivots: past it the range is heapsorted, O(k log k).  Each level
 * is expected O(n), the build O(n log n), in place, with no scratch memory.
 *
 * Query: descend towards p, test each interior node's own point, and push
 * the far child only when it can hold a point in range.  Each stacked cell
 * carries per-axis lower bounds on its distance to p -- the squared gaps to
 * the planes that bound it, starting from the whole tree's bounding box --
 * and is kept only if their sum is <= r2 [Arya & Mount 1993, incremental
 * distance].  That bound is at least the plane test of [Jensen 2001, §6.3] and
 * never larger than a contained point's computed kd_dist2 (kd.h explains
 * why), so pruning is exact.
 */
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "kd.h"

#define KD_STACK 64 /* > max depth (31): one pushed far child per level */

#if KD_LEAF_SIZE < 1
#error "KD_LEAF_SIZE must be >= 1"
#endif

void kd_init(struct kd *t)
{
    memset(t, 0, sizeof *t); /* n = cap = 0, empty box */
    t->index = NULL; /* all-bits-zero need not be NULL in C99 */
    t->pos = NULL;
    t->axis = NULL;
}

void kd_free(struct kd *t)
{
    free(t->index);
    free(t->pos);
    free(t->axis);
    kd_init(t);
}

size_t kd_memory_bytes(const struct kd *t)
{
    return (size_t)t->cap * (sizeof *t->index + sizeof *t->pos + sizeof *t->axis);
}

/* ---- build ------------------------------------------------------------ */

/* Make room for n slots.  Grows to n + n/8 so that the next, slightly larger
 * pass does not reallocate; never shrinks (kd_free does). */
static int kd_reserve(struct kd *t, int n, struct err *e)
{
    size_t cap, per = sizeof *t->index + sizeof *t->pos + sizeof *t->axis;
    if (n <= t->cap)
        return 0;
    cap = (size_t)n + (size_t)n / 8;
    if (cap > (size_t)INT_MAX)
        cap = (size_t)INT_MAX;
    if (cap > (size_t)-1 / per)
        return err_set(e, NULL, 0, "kd: %d points do not fit in memory", n);
    /* Nothing is kept across a rebuild, so free + malloc (no copying). */
    free(t->index);
    free(t->pos);
    free(t->axis);
    t->index = malloc(cap * sizeof *t->index);
    t->pos = malloc(cap * sizeof *t->pos);
    t->axis = malloc(cap * sizeof *t->axis);
    if (!t->index || !t->pos || !t->axis) {
        kd_free(t);
        return err_oom(e, NULL, 0, "the kd-tree", cap * (sizeof *t->index + sizeof *t->pos + sizeof *t->axis));
    }
    t->cap = (int)cap;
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

/* Axis of largest extent of the points in [lo, hi); lowest axis on ties. */
static int kd_split_axis(const struct kd *t, int lo, int hi)
{
    vec3 a = t->pos[lo], b = t->pos[lo];
    real ex, ey, ez;
    int i;
    for (i = lo + 1; i < hi; i++) {
        a = v3_min(a, t->pos[i]);
        b = v3_max(b, t->pos[i]);
    }
    ex = b.x - a.x;
    ey = b.y - a.y;
    ez = b.z - a.z;
    if (ex >= ey && ex >= ez)
        return 0;
    return ey >= ez ? 1 : 2;
}

/* Build the subtree [lo, hi).  Recursion on the left child, a loop on the
 * right one; the depth is bounded by log2(n) (see the design comment). */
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

int kd_build(struct kd *t, const vec3 *pts, int n, struct err *e)
{
    t->n = 0;
    t->lo = t->hi = v3(0, 0, 0);
    if (n < 0)
        return err_set(e, NULL, 0, "kd: negative point count %d", n);
    if (n > 0 && !pts)
        return err_set(e, NULL, 0, "kd: NULL points with n = %d", n);
    if (kd_reserve(t, n, e) != 0 || kd_load(t, pts, n, e) != 0) {
        t->lo = t->hi = v3(0, 0, 0);
        return -1;
    }
    kd_build_node(t, 0, n);
    t->n = n;
    return 0;
}

/* ---- query ------------------------------------------------------------ */

/* A subtree on the query stack, with lower bounds on how far its points are
 * from p along each axis: g[a] = (rounded gap)^2, 0 when p is inside the
 * cell's slab on axis a.  Summed x, y, z like kd_dist2, the bound can never
 * exceed a contained point's kd_dist2 (each term is <= that point's term and
 * rounding is monotone) [Arya & Mount 1993, incremental distance]. */
struct kd_cell {
    int lo, hi;
    real g[3];
};

MCPM_INLINE real kd_cell_d2(const struct kd_cell *c) { return c->g[0] + c->g[1] + c->g[2]; }

MCPM_INLINE real kd_gap2(real x, real lo, real hi)
{
    real d = x < lo ? lo - x : x > hi ? x - hi : 0;
    return d * d;
}

/* The one traversal behind kd_query, kd_count and kd_query_stats; fn may be
 * NULL (count only).  Inlined into each caller, so the NULL test folds. */
MCPM_INLINE int kd_walk(const struct kd *t, vec3 p, real r2, kd_visit_fn fn, void *ctx,
                        struct kd_stats *st)
{
    struct kd_cell stk[KD_STACK], c;
    int sp = 0, i, found = 0, nodes = 0, leaves = 0, tested = 0;
    const vec3 *pos = t->pos;
    const real pa[3] = {p.x, p.y, p.z};
    c.lo = 0;
    c.hi = t->n;
    c.g[0] = kd_gap2(p.x, t->lo.x, t->hi.x);
    c.g[1] = kd_gap2(p.y, t->lo.y, t->hi.y);
    c.g[2] = kd_gap2(p.z, t->lo.z, t->hi.z);
    if (t->n == 0 || !(kd_cell_d2(&c) <= r2))
        c.hi = 0; /* the whole tree is out of range: scan one empty leaf */
    for (;;) {
        while (c.hi - c.lo > KD_LEAF_SIZE) {
            int m = c.lo + (c.hi - c.lo) / 2, ax = t->axis[m];
            real d2 = kd_dist2(pos[m], p);
            real d = v3_get(pos[m], ax) - pa[ax]; /* split - p: > 0 means p is left */
            nodes++;
            if (d2 <= r2) {
                found++;
                if (fn)
                    fn(ctx, t->index[m], d2);
            }
            /* The far child lies beyond the plane: its gap on ax is >= |d|. */
            stk[sp] = c;
            stk[sp].g[ax] = d * d;
            if (d > 0) {
                stk[sp].lo = m + 1;
                c.hi = m;
            } else {
                stk[sp].hi = m;
                c.lo = m + 1;
            }
            sp += kd_cell_d2(&stk[sp]) <= r2;
        }
        leaves += c.hi > c.lo;
        tested += c.hi - c.lo;
        for (i = c.lo; i < c.hi; i++) {
            real d2 = kd_dist2(pos[i], p);
            if (d2 <= r2) {
                found++;
                if (fn)
                    fn(ctx, t->index[i], d2);
            }
        }
        if (sp == 0)
            break;
        c = stk[--sp];
    }
    if (st) {
        st->nodes = nodes;
        st->leaves = leaves;
        st->tested = tested + nodes;
        st->found = found;
    }
    return found;
}

void kd_query(const struct kd *t, vec3 p, real r2, kd_visit_fn fn, void *ctx)
{
    (void)kd_walk(t, p, r2, fn, ctx, NULL);
}

int kd_count(const struct kd *t, vec3 p, real r2) { return kd_walk(t, p, r2, NULL, NULL, NULL); }

int kd_query_stats(const struct kd *t, vec3 p, real r2, struct kd_stats *st)
{
    return kd_walk(t, p, r2, NULL, NULL, st);
}

/* ---- validation --------------------------------------------------------- */

/* Check the split order and axis tags of the subtree [lo, hi). */
static int kd_validate_node(const struct kd *t, int lo, int hi, struct err *e)
{
    while (hi - lo > KD_LEAF_SIZE) {
        int m = lo + (hi - lo) / 2, ax = t->axis[m], i;
        real s;
        if (ax > 2)
            return err_set(e, NULL, 0, "kd: slot %d: node [%d,%d) has axis %d", m, lo, hi, ax);
        s = kd_key(t, m, ax);
        for (i = lo; i < hi; i++) {
            real x = kd_key(t, i, ax);
            if ((i < m && x > s) || (i > m && x < s))
                return err_set(e, NULL, 0, "kd: slot %d is on the wrong side of node %d", i, m);
        }
        if (kd_validate_node(t, lo, m, e) != 0)
            return -1;
        lo = m + 1;
    }
    for (; lo < hi; lo++)
        if (t->axis[lo] != KD_AXIS_LEAF)
            return err_set(e, NULL, 0, "kd: leaf slot %d has axis %d", lo, t->axis[lo]);
    return 0;
}

/* Every slot finite and inside the box, the box tight. */
static int kd_validate_box(const struct kd *t, struct err *e)
{
    vec3 a = t->pos[0], b = t->pos[0];
    int i;
    for (i = 0; i < t->n; i++) {
        vec3 p = t->pos[i];
        if (!v3_isfinite(p) || p.x < t->lo.x || p.y < t->lo.y || p.z < t->lo.z || p.x > t->hi.x ||
            p.y > t->hi.y || p.z > t->hi.z)
            return err_set(e, NULL, 0, "kd: slot %d is outside the bounding box", i);
        a = v3_min(a, p);
        b = v3_max(b, p);
    }
    if (a.x != t->lo.x || a.y != t->lo.y || a.z != t->lo.z || b.x != t->hi.x || b.y != t->hi.y ||
        b.z != t->hi.z)
        return err_set(e, NULL, 0, "kd: bounding box is not tight");
    return 0;
}

int kd_validate(const struct kd *t, struct err *e)
{
    unsigned char *seen;
    int i, rc = 0;
    if (t->n < 0 || t->n > t->cap)
        return err_set(e, NULL, 0, "kd: n = %d outside [0, cap = %d]", t->n, t->cap);
    if (t->n == 0)
        return 0;
    if (!t->index || !t->pos || !t->axis)
        return err_set(e, NULL, 0, "kd: n = %d but an array is missing", t->n);
    seen = calloc((size_t)t->n, 1);
    if (!seen)
        return err_oom(e, NULL, 0, "the kd-tree check", (size_t)t->n);
    for (i = 0; i < t->n && rc == 0; i++) {
        int k = t->index[i];
        if (k < 0 || k >= t->n || seen[k])
            rc = err_set(e, NULL, 0, "kd: index[%d] = %d is not a permutation entry", i, k);
        else
            seen[k] = 1;
    }
    free(seen);
    if (rc == 0)
        rc = kd_validate_box(t, e);
    if (rc == 0)
        rc = kd_validate_node(t, 0, t->n, e);
    return rc;
}
