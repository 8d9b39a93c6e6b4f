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
 * Build: kd_build.c (per node a median split on the axis of largest
 * extent [Jensen 2001, §6.3]; the top levels and the subtrees in parallel).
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
    t->spos = NULL;
    t->sidx = NULL;
    t->chunk = NULL;
}

void kd_free(struct kd *t)
{
    free(t->index);
    free(t->pos);
    free(t->axis);
    free(t->spos);
    free(t->sidx);
    free(t->chunk);
    kd_init(t);
}

size_t kd_memory_bytes(const struct kd *t)
{
    return (size_t)t->cap * (sizeof *t->index + sizeof *t->pos + sizeof *t->axis) +
           t->scratch_bytes;
}

/* ---- query ------------------------------------------------------------ */

/* A subtree on the query stack, with lower bounds on how far its points are
 * from p along each axis: g[a] = (rounded gap)^2, 0 when p is inside the
 * cell's slab on axis a.  Summed x, y, z like kd_dist2, the bound can never
 * exceed a contained point's kd_dist2 (each term is <= that point's term and
 * rounding is monotone) [Arya & Mount 1993, incremental distance]. */
struct kd_cell {
    int lo, hi;
    real g0, g1, g2;
};

MCPM_INLINE real kd_gap2(real x, real lo, real hi)
{
    real d = x < lo ? lo - x : x > hi ? x - hi : 0;
    return d * d;
}

/* Report the points of slots [lo, hi) within r2; returns how many. */
MCPM_INLINE int kd_scan(const struct kd *t, int lo, int hi, vec3 p, real r2, kd_visit_fn fn,
                        void *ctx, int slots)
{
    int i, found = 0;
    for (i = lo; i < hi; i++) {
        real d2 = kd_dist2(t->pos[i], p);
        if (d2 <= r2) {
            found++;
            if (fn)
                fn(ctx, slots ? i : t->index[i], d2);
        }
    }
    return found;
}

/* The one traversal behind kd_query, kd_query_slots, kd_count and
 * kd_query_stats; fn may be NULL (count only).  Inlined into each caller,
 * so the NULL and `slots` tests fold.  The current cell lives in locals and
 * the far child's bound is summed from them before it is stored, so no
 * load waits on a just-stored stack entry (store-to-load forwarding;
 * docs/performance-log.md, "The gather and stage scaling (2026-12-20)"). */
MCPM_INLINE int kd_walk(const struct kd *t, vec3 p, real r2, kd_visit_fn fn, void *ctx,
                        struct kd_stats *work, int slots)
{
    struct kd_cell stk[KD_STACK];
    int sp = 0, found = 0, nodes = 0, leaves = 0, tested = 0, lo = 0, hi = t->n;
    const real pa[3] = {p.x, p.y, p.z};
    real g0 = kd_gap2(p.x, t->lo.x, t->hi.x), g1 = kd_gap2(p.y, t->lo.y, t->hi.y);
    real g2 = kd_gap2(p.z, t->lo.z, t->hi.z);
    if (t->n == 0 || !(g0 + g1 + g2 <= r2))
        hi = 0; /* the whole tree is out of range: scan one empty leaf */
    for (;;) {
        while (hi - lo > KD_LEAF_SIZE) {
            int m = lo + (hi - lo) / 2, ax = t->axis[m];
            real d = v3_get(t->pos[m], ax) - pa[ax]; /* split - p: > 0 means p is left */
            real dd = d * d;
            struct kd_cell *f = &stk[sp];
            nodes++;
            found += kd_scan(t, m, m + 1, p, r2, fn, ctx, slots);
            /* The far child lies beyond the plane: its gap on ax is >= |d|. */
            f->g0 = ax == 0 ? dd : g0;
            f->g1 = ax == 1 ? dd : g1;
            f->g2 = ax == 2 ? dd : g2;
            f->lo = d > 0 ? m + 1 : lo;
            f->hi = d > 0 ? hi : m;
            lo = d > 0 ? lo : m + 1;
            hi = d > 0 ? m : hi;
            sp += (ax == 0 ? dd : g0) + (ax == 1 ? dd : g1) + (ax == 2 ? dd : g2) <= r2;
        }
        leaves += hi > lo;
        tested += hi - lo;
        found += kd_scan(t, lo, hi, p, r2, fn, ctx, slots);
        if (sp == 0)
            break;
        sp--;
        lo = stk[sp].lo;
        hi = stk[sp].hi;
        g0 = stk[sp].g0;
        g1 = stk[sp].g1;
        g2 = stk[sp].g2;
    }
    if (work) {
        work->nodes = nodes;
        work->leaves = leaves;
        work->tested = tested + nodes;
        work->found = found;
    }
    return found;
}

/* Squared distance from q to the box [a, b], summed x, y, z like kd_dist2
 * (for a = b = p it is kd_dist2(q, p) bit for bit: (p - x)^2 = (x - p)^2). */
MCPM_INLINE real kd_box_dist2(vec3 q, vec3 a, vec3 b)
{
    return kd_gap2(q.x, a.x, b.x) + kd_gap2(q.y, a.y, b.y) + kd_gap2(q.z, a.z, b.z);
}

/* Squared gap between the intervals [a, b] and [lo, hi] (0 if they meet). */
MCPM_INLINE real kd_gap2_box(real a, real b, real lo, real hi)
{
    real d = b < lo ? lo - b : a > hi ? a - hi : 0;
    return d * d;
}

/* kd_walk with a box for the point: a child beyond a plane the box does
 * not reach gets that gap as its bound on the axis, as a point's far child
 * does; a plane through the box bounds neither child. */
int kd_query_box(const struct kd *t, vec3 a, vec3 b, real r2, int max, int *slots)
{
    struct kd_cell stk[KD_STACK];
    int sp = 0, i, lo = 0, hi = t->n, n = 0;
    const real pa[3] = {a.x, a.y, a.z}, pb[3] = {b.x, b.y, b.z};
    real g0 = kd_gap2_box(a.x, b.x, t->lo.x, t->hi.x), g1 = kd_gap2_box(a.y, b.y, t->lo.y, t->hi.y);
    real g2 = kd_gap2_box(a.z, b.z, t->lo.z, t->hi.z);
    if (t->n == 0 || !(g0 + g1 + g2 <= r2))
        hi = 0;
    for (;;) {
        while (hi - lo > KD_LEAF_SIZE) {
            int m = lo + (hi - lo) / 2, ax = t->axis[m];
            real s = v3_get(t->pos[m], ax), dl = s - pb[ax], dr = pa[ax] - s;
            real dd = dl > 0 ? dl * dl : dr > 0 ? dr * dr : 0;
            struct kd_cell *f = &stk[sp];
            if (kd_box_dist2(t->pos[m], a, b) <= r2) {
                if (n == max)
                    return -1;
                slots[n++] = m;
            }
            f->g0 = ax == 0 ? dd : g0;
            f->g1 = ax == 1 ? dd : g1;
            f->g2 = ax == 2 ? dd : g2;
            /* the far child: right when the box is left of or through the plane */
            f->lo = dr > 0 ? lo : m + 1;
            f->hi = dr > 0 ? m : hi;
            lo = dr > 0 ? m + 1 : lo;
            hi = dr > 0 ? hi : m;
            sp += f->g0 + f->g1 + f->g2 <= r2;
        }
        for (i = lo; i < hi; i++)
            if (kd_box_dist2(t->pos[i], a, b) <= r2) {
                if (n == max)
                    return -1;
                slots[n++] = i;
            }
        if (sp == 0)
            return n;
        sp--;
        lo = stk[sp].lo;
        hi = stk[sp].hi;
        g0 = stk[sp].g0;
        g1 = stk[sp].g1;
        g2 = stk[sp].g2;
    }
}

void kd_query(const struct kd *t, vec3 p, real r2, kd_visit_fn fn, void *ctx)
{
    (void)kd_walk(t, p, r2, fn, ctx, NULL, 0);
}

void kd_query_slots(const struct kd *t, vec3 p, real r2, kd_visit_fn fn, void *ctx)
{
    (void)kd_walk(t, p, r2, fn, ctx, NULL, 1);
}

int kd_count(const struct kd *t, vec3 p, real r2) { return kd_walk(t, p, r2, NULL, NULL, NULL, 0); }

int kd_query_stats(const struct kd *t, vec3 p, real r2, struct kd_stats *work)
{
    return kd_walk(t, p, r2, NULL, NULL, work, 0);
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
        s = v3_get(t->pos[m], ax);
        for (i = lo; i < hi; i++) {
            real x = v3_get(t->pos[i], ax);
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
