/* bvh_build.c -- bvh_build and friends (see bvh.h); the layout it fills
 * is described in bvh_impl.h, the queries live in bvh.c.
 *
 * Build: a binary tree first, top-down binned SAH [Wald 2007] over box
 * centroids with BVH_BINS bins per axis.  A node becomes a leaf when the
 * SAH says splitting does not pay and it is small enough (max_leaf); when
 * all centroids coincide or depth BVH_MAX_DEPTH is reached, it is a leaf
 * if it fits BVH_LEAF_CAP, else it is halved by index -- after dropping
 * all but two of each group of exact copies (bvh_drop_copies), since
 * halving a pile of copies leaves N overlapping leaves that every ray
 * through the pile must test.  Then each 4-wide node takes
 * a binary node and opens the largest-area interior children until it has
 * four [Dammertz et al. 2008, "Shallow Bounding Volume Hierarchies for
 * Fast SIMD Ray Tracing of Incoherent Rays"].  Why 4-wide in scalar code:
 * a traversal step is a chain of dependent loads and float operations;
 * four boxes per step halve the number of steps.
 *
 * Invariants: every box contains everything below it (exact min/max of the
 * vertices; sphere boxes padded by a relative amount, bvh_ref_sphere);
 * a dropped copy lies in no leaf, but its first two copies do, so every
 * query answers as brute force over all primitives;
 * depth <= BVH_MAX_DEPTH + 24, which bvh.c's fixed traversal stack relies
 * on (bvh_impl.h).  Only comparisons, min/max and products of differences
 * enter the build's decisions, so a scene scaled by a power of two gets
 * the same tree.
 */
#include <stdlib.h>
#include <string.h>

#include "bvh_impl.h"

#define BVH_BINS 32
#define BVH_MAX_PRIMS (1 << 27)

/* SAH cost of a node visit, in primitive tests, and the largest SAH leaf.
 * A visit is a dependent load: cheap while the tree fits the caches, a
 * memory round trip once it does not, whereas a leaf's primitives are
 * contiguous.  So trees over more than BVH_BIG primitives get a dearer
 * visit and bigger leaves (docs/performance-log.md, "Ray traversal: the
 * BVH, step by step (2026-12-20)"). */
#define BVH_BIG (1 << 18)
#define BVH_COST_TRAV_SMALL R(1.0)
#define BVH_COST_TRAV_BIG R(4.0)
#define BVH_MAX_LEAF_SMALL 8
#define BVH_MAX_LEAF_BIG BVH_LEAF_CAP

/* A node of the binary build tree (temporary). */
struct bvh_bnode {
    real b[6]; /* lo x y z, hi x y z */
    int first; /* interior: left child (right = first + 1); leaf: first prim */
    int count; /* leaf: number of prims (>= 1); interior: 0 */
};

struct bvh_ref {
    real lo[3], hi[3];
    int id;
};

struct bvh_ctx {
    const struct scene *scene; /* read for the geometry of exact copies */
    struct bvh_ref *refs;
    struct bvh_bnode *nodes;
    real cost_trav; /* SAH cost of a node visit (a primitive test costs 1) */
    int max_leaf;   /* largest leaf the SAH may choose */
    int next;       /* next free binary node slot */
    int depth;      /* deepest leaf so far */
    int ninterior;  /* binary interior nodes */
};

struct bvh_split {
    int axis, bin; /* left side: bins 0..bin of axis */
    real cost;     /* sum over the sides of area x count */
};

static int bvh_ref_triangle(const struct scene *s, int i, struct bvh_ref *r, struct err *e)
{
    int k, a;
    for (k = 0; k < 3; k++) {
        int vi = s->tris[i].v[k];
        vec3 p;
        if (vi < 0 || vi >= s->nverts)
            return err_set(e, NULL, 0, "bvh: triangle %d: vertex index %d out of range", i, vi);
        p = s->verts[vi];
        if (!v3_isfinite(p))
            return err_set(e, NULL, 0, "bvh: triangle %d: non-finite vertex", i);
        for (a = 0; a < 3; a++) {
            real x = v3_get(p, a);
            r->lo[a] = k == 0 || x < r->lo[a] ? x : r->lo[a];
            r->hi[a] = k == 0 || x > r->hi[a] ? x : r->hi[a];
        }
    }
    r->id = i;
    return 0;
}

/* A sphere's box is centre -/+ radius, widened by 2^-20 of (max|c_i| + r)
 * so rounding in c +- r can never cut the surface (relative, hence
 * scale-covariant: no absolute epsilon). */
static int bvh_ref_sphere(const struct scene *s, int i, struct bvh_ref *r, struct err *e)
{
    const struct scene_sphere *sp = &s->spheres[i];
    real pad;
    int a;
    if (!v3_isfinite(sp->center) || !r_isfinite(sp->radius) || !(sp->radius > 0))
        return err_set(e, NULL, 0, "bvh: sphere %d: non-finite centre or radius <= 0", i);
    pad = (v3_max_abs(sp->center) + sp->radius) * R(9.5367431640625e-07);
    for (a = 0; a < 3; a++) {
        r->lo[a] = v3_get(sp->center, a) - sp->radius - pad;
        r->hi[a] = v3_get(sp->center, a) + sp->radius + pad;
    }
    r->id = s->ntris + i;
    return 0;
}

/* Node box and the box of the doubled centroids (lo + hi) of refs[b..e). */
static void bvh_node_bounds(const struct bvh_ref *refs, int b, int e, real *box, real *cb)
{
    int i, a;
    for (a = 0; a < 3; a++) {
        box[a] = cb[a] = REAL_MAX;
        box[a + 3] = cb[a + 3] = -REAL_MAX;
    }
    for (i = b; i < e; i++) {
        for (a = 0; a < 3; a++) {
            real c = refs[i].lo[a] + refs[i].hi[a];
            box[a] = refs[i].lo[a] < box[a] ? refs[i].lo[a] : box[a];
            box[a + 3] = refs[i].hi[a] > box[a + 3] ? refs[i].hi[a] : box[a + 3];
            cb[a] = c < cb[a] ? c : cb[a];
            cb[a + 3] = c > cb[a + 3] ? c : cb[a + 3];
        }
    }
}

/* Half the surface area (the SAH only needs ratios). */
static real bvh_box_area(const real *lo, const real *hi)
{
    real dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    return dx * dy + dy * dz + dz * dx;
}

/* Bin of a doubled centroid c along an axis whose centroid range starts at
 * lo and has scale = BVH_BINS / extent.  Binning and partitioning both call
 * this, so they always agree. */
MCPM_INLINE int bvh_bin_of(real c, real lo, real scale)
{
    int k = (int)((c - lo) * scale);
    return k < BVH_BINS - 1 ? k : BVH_BINS - 1;
}

struct bvh_bin {
    real lo[3], hi[3];
    int n;
};

/* Grow a bin by a box [lo, hi] holding n primitives. */
static void bvh_bin_add(struct bvh_bin *bn, const real *lo, const real *hi, int n)
{
    int a;
    for (a = 0; a < 3; a++) {
        bn->lo[a] = lo[a] < bn->lo[a] ? lo[a] : bn->lo[a];
        bn->hi[a] = hi[a] > bn->hi[a] ? hi[a] : bn->hi[a];
    }
    bn->n += n;
}

static void bvh_bin_empty(struct bvh_bin *bn)
{
    bn->lo[0] = bn->lo[1] = bn->lo[2] = REAL_MAX;
    bn->hi[0] = bn->hi[1] = bn->hi[2] = -REAL_MAX;
    bn->n = 0;
}

/* Sweep the bins of one axis: the cheapest boundary, if better than *best.
 * Boundary k puts bins 0..k left and k+1.. right. */
static void bvh_sweep_axis(const struct bvh_bin *bins, int axis, struct bvh_split *best)
{
    real rarea[BVH_BINS];
    int rcount[BVH_BINS], k;
    struct bvh_bin acc;
    bvh_bin_empty(&acc);
    for (k = BVH_BINS - 1; k > 0; k--) {
        bvh_bin_add(&acc, bins[k].lo, bins[k].hi, bins[k].n);
        rarea[k] = acc.n ? bvh_box_area(acc.lo, acc.hi) : 0;
        rcount[k] = acc.n;
    }
    bvh_bin_empty(&acc);
    for (k = 0; k < BVH_BINS - 1; k++) {
        real cost;
        bvh_bin_add(&acc, bins[k].lo, bins[k].hi, bins[k].n);
        if (!acc.n || !rcount[k + 1])
            continue;
        cost = bvh_box_area(acc.lo, acc.hi) * (real)acc.n + rarea[k + 1] * (real)rcount[k + 1];
        if (cost < best->cost) {
            best->cost = cost;
            best->axis = axis;
            best->bin = k;
        }
    }
}

/* Best binned-SAH split of refs[b..e) (centroid box cb); 0 if every
 * centroid coincides (no split separates anything). */
static int bvh_sah_split(const struct bvh_ref *refs, int b, int e, const real *cb, real *scale,
                         struct bvh_split *best)
{
    struct bvh_bin bins[3][BVH_BINS];
    int a, k, i, any = 0;
    for (a = 0; a < 3; a++) {
        real ext = cb[a + 3] - cb[a];
        scale[a] = ext > 0 ? (real)BVH_BINS / ext : 0;
        if (!r_isfinite(scale[a]))
            scale[a] = 0; /* extent so tiny the division overflows */
        any |= scale[a] > 0;
        for (k = 0; k < BVH_BINS; k++)
            bvh_bin_empty(&bins[a][k]);
    }
    if (!any)
        return 0;
    for (i = b; i < e; i++)
        for (a = 0; a < 3; a++)
            if (scale[a] > 0)
                bvh_bin_add(&bins[a][bvh_bin_of(refs[i].lo[a] + refs[i].hi[a], cb[a], scale[a])], refs[i].lo,
                            refs[i].hi, 1);
    best->cost = REAL_MAX;
    best->axis = -1;
    best->bin = 0;
    for (a = 0; a < 3; a++)
        if (scale[a] > 0)
            bvh_sweep_axis(bins[a], a, best);
    return best->axis >= 0;
}

/* Move refs of bins 0..sp->bin to the front; returns the first right index. */
static int bvh_partition(struct bvh_ref *refs, int b, int e, const real *cb, const real *scale,
                         const struct bvh_split *sp)
{
    int i = b, j = e - 1, a = sp->axis;
    while (i <= j) {
        if (bvh_bin_of(refs[i].lo[a] + refs[i].hi[a], cb[a], scale[a]) <= sp->bin) {
            i++;
        } else {
            struct bvh_ref t = refs[i];
            refs[i] = refs[j];
            refs[j--] = t;
        }
    }
    return i;
}

/* The geometry of primitive id as the prims store it (bvh_copy_prims):
 * triangle p0 p1 p2, sphere centre and radius, as unsigned integers with
 * the bits of each coordinate (an order that is the same on every host). */
#ifdef MCPM_REAL_DOUBLE
typedef uint64_t bvh_bits;
#else
typedef uint32_t bvh_bits;
#endif

static void bvh_geom_bits(const struct scene *s, int id, bvh_bits *g)
{
    real x[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    int k;
    if (id < s->ntris) {
        for (k = 0; k < 3; k++) {
            vec3 p = s->verts[s->tris[id].v[k]];
            x[3 * k] = p.x;
            x[3 * k + 1] = p.y;
            x[3 * k + 2] = p.z;
        }
    } else {
        x[0] = s->spheres[id - s->ntris].center.x;
        x[1] = s->spheres[id - s->ntris].center.y;
        x[2] = s->spheres[id - s->ntris].center.z;
        x[3] = s->spheres[id - s->ntris].radius;
    }
    for (k = 0; k < 9; k++)
        memcpy(&g[k], &x[k], sizeof g[k]);
}

/* Order of refs that makes exact copies adjacent: box, then kind
 * (triangle before sphere), then geometry bits, then id -- so a group of
 * copies (same kind, bit-identical geometry) starts with its smallest id.
 * *same receives whether x and y are copies. */
static int bvh_ref_cmp(const struct scene *s, const struct bvh_ref *x, const struct bvh_ref *y, int *same)
{
    bvh_bits gx[9], gy[9];
    int a, tx = x->id >= s->ntris, ty = y->id >= s->ntris;
    *same = 0;
    for (a = 0; a < 3; a++) {
        if (x->lo[a] != y->lo[a])
            return x->lo[a] < y->lo[a] ? -1 : 1;
        if (x->hi[a] != y->hi[a])
            return x->hi[a] < y->hi[a] ? -1 : 1;
    }
    if (tx != ty)
        return tx < ty ? -1 : 1;
    bvh_geom_bits(s, x->id, gx);
    bvh_geom_bits(s, y->id, gy);
    for (a = 0; a < 9; a++)
        if (gx[a] != gy[a])
            return gx[a] < gy[a] ? -1 : 1;
    *same = 1;
    return x->id < y->id ? -1 : x->id > y->id;
}

/* Heapsort of a[0..n) by bvh_ref_cmp: in place, O(n log n) for any input. */
static void bvh_sift(const struct scene *s, struct bvh_ref *a, int i, int n)
{
    int same;
    for (;;) {
        int k = 2 * i + 1;
        struct bvh_ref t;
        if (k >= n)
            return;
        if (k + 1 < n && bvh_ref_cmp(s, &a[k], &a[k + 1], &same) < 0)
            k++;
        if (bvh_ref_cmp(s, &a[i], &a[k], &same) >= 0)
            return;
        t = a[i];
        a[i] = a[k];
        a[k] = t;
        i = k;
    }
}

/* Move the refs of the two smallest ids to a[0], a[1] (in that order). */
static int bvh_two_smallest(struct bvh_ref *a, int n)
{
    struct bvh_ref t;
    int k, i, m;
    for (k = 0; k < 2; k++) {
        for (m = k, i = k + 1; i < n; i++)
            m = a[i].id < a[m].id ? i : m;
        t = a[k];
        a[k] = a[m];
        a[m] = t;
    }
    return 2;
}

/* Exact copies are one surface: keep the two smallest ids of each group
 * and move the other refs of refs[b..e) behind them; returns the end of
 * the kept ones.  Copies hit bit-identically and the smaller id wins the
 * tie, so the first copy answers the closest hit; the second, an any-hit
 * query that skips the first (bvh_occluded_skip: the others are still
 * there).  The dropped refs stay in prims, in no leaf, for brute force. */
static int bvh_drop_copies(const struct scene *s, struct bvh_ref *refs, int b, int e)
{
    struct bvh_ref *a = refs + b, t;
    int n = e - b, i, w = 0, kept = 0, same = 1;
    for (i = 1; i < n && same; i++) /* one pile of copies: no sort needed */
        bvh_ref_cmp(s, &a[0], &a[i], &same);
    if (same)
        return b + bvh_two_smallest(a, n);
    for (i = n / 2 - 1; i >= 0; i--)
        bvh_sift(s, a, i, n);
    for (i = n - 1; i > 0; i--) {
        t = a[0];
        a[0] = a[i];
        a[i] = t;
        bvh_sift(s, a, 0, i);
    }
    for (i = 0; i < n; i++) {
        if (w > 0)
            bvh_ref_cmp(s, &a[w - 1], &a[i], &same);
        kept = w > 0 && same ? kept + 1 : 1;
        if (kept > 2)
            continue;
        t = a[w];
        a[w++] = a[i];
        a[i] = t;
    }
    return b + w;
}

static void bvh_build_rec(struct bvh_ctx *c, int ni, int b, int e, int depth, int sorted)
{
    struct bvh_bnode *nd = &c->nodes[ni];
    real cb[6], scale[3];
    struct bvh_split sp;
    int n = e - b, mid = b + n / 2, left, can;
    bvh_node_bounds(c->refs, b, e, nd->b, cb);
    nd->first = b;
    nd->count = n;
    if (depth > c->depth)
        c->depth = depth;
    if (n == 1)
        return;
    can = depth < BVH_MAX_DEPTH && bvh_sah_split(c->refs, b, e, cb, scale, &sp);
    if (can && n <= c->max_leaf) {
        real ap = bvh_box_area(nd->b, nd->b + 3);
        if (c->cost_trav * ap + sp.cost >= (real)n * ap)
            return;
    }
    if (can) {
        mid = bvh_partition(c->refs, b, e, cb, scale, &sp);
    } else if (n > BVH_LEAF_CAP && !sorted) {
        /* no useful split, too many for one leaf: drop exact copies (the
         * box stays: copies share it), then halve by index, below; the
         * halves hold no copies to drop, so they skip this step */
        e = bvh_drop_copies(c->scene, c->refs, b, e);
        nd->count = n = e - b;
        mid = b + n / 2;
        sorted = 1;
    }
    if (!can && n <= BVH_LEAF_CAP)
        return;
    if (mid == b || mid == e) /* cannot happen: the split has refs on both sides */
        mid = b + n / 2;
    left = c->next;
    c->next += 2;
    nd->first = left;
    nd->count = 0;
    c->ninterior++;
    bvh_build_rec(c, left, b, mid, depth + 1, sorted);
    bvh_build_rec(c, left + 1, mid, e, depth + 1, sorted);
}

/* Slot k of 4-wide node nd from binary node c; NULL: an empty slot (a
 * leaf of 0 prims behind an inverted box that no ray enters). */
static void bvh_node4_slot(struct bvh_node4 *nd, int k, const struct bvh_bnode *c)
{
    int a;
    for (a = 0; a < 3; a++) {
        nd->b[a][k] = c ? c->b[a] : REAL_MAX;
        nd->b[a + 3][k] = c ? c->b[a + 3] : -REAL_MAX;
    }
    nd->ref[k] = !c ? bvh_leaf_ref(0, 0) : c->count ? bvh_leaf_ref(c->first, c->count) : 0;
}

/* Fill 4-wide node ni from the binary subtree at bi: start with bi's two
 * children and open the interior child of largest area until there are
 * four.  Interior children get consecutive node slots, then recursion. */
static void bvh_collapse(const struct bvh_bnode *bn, int bi, struct bvh_node4 *out, int ni, int *next)
{
    struct bvh_node4 *nd = &out[ni];
    int kids[4], n = 1, k;
    kids[0] = bi;
    while (n < 4) {
        int open = -1;
        real best = -1;
        for (k = 0; k < n; k++) {
            const struct bvh_bnode *c = &bn[kids[k]];
            real ar = bvh_box_area(c->b, c->b + 3);
            if (c->count == 0 && ar > best) {
                best = ar;
                open = k;
            }
        }
        if (open < 0)
            break;
        kids[n++] = bn[kids[open]].first + 1;
        kids[open] = bn[kids[open]].first;
    }
    memset(nd->pad, 0, sizeof nd->pad);
    nd->kids = *next;
    for (k = 0; k < 4; k++) {
        bvh_node4_slot(nd, k, k < n ? &bn[kids[k]] : NULL);
        if (k < n && !bn[kids[k]].count)
            nd->ref[k] = (*next)++;
    }
    if (nd->kids == *next) /* leaves only: point at the root, always cached */
        nd->kids = 0;
    for (k = 0; k < n; k++)
        if (!bn[kids[k]].count)
            bvh_collapse(bn, kids[k], out, nd->ref[k], next);
}

/* A 128-byte aligned array of n 4-wide nodes (see bvh_impl.h); *block
 * receives what to free. */
static struct bvh_node4 *bvh_nodes_alloc(int n, void **block)
{
    size_t a = 128;
    char *p = malloc(((size_t)n + BVH_NODE_SLACK) * sizeof(struct bvh_node4) + a);
    *block = p;
    if (!p)
        return NULL;
    return (struct bvh_node4 *)(void *)(p + (a - (size_t)((uintptr_t)p % a)) % a);
}

/* Leaf-ordered copy of the geometry. */
static void bvh_copy_prims(const struct scene *s, struct bvh *t, const struct bvh_ref *refs)
{
    int i, k;
    for (i = 0; i < t->nprims; i++) {
        struct bvh_prim *p = &t->prims[i];
        vec3 v[3];
        memset(p, 0, sizeof *p);
        p->id = refs[i].id;
        if (p->id < s->ntris) {
            for (k = 0; k < 3; k++)
                v[k] = s->verts[s->tris[p->id].v[k]];
        } else {
            v[0] = s->spheres[p->id - s->ntris].center;
            v[1] = v[2] = v3(s->spheres[p->id - s->ntris].radius, 0, 0);
        }
        for (k = 0; k < 3; k++) {
            p->p[3 * k] = v[k].x;
            p->p[3 * k + 1] = v[k].y;
            p->p[3 * k + 2] = v[k].z;
        }
    }
}

static int bvh_build_tree(const struct scene *s, struct bvh *t, struct bvh_ref *refs, struct err *e)
{
    struct bvh_ctx c;
    int k;
    c.refs = refs;
    c.nodes = malloc(2 * (size_t)t->nprims * sizeof *c.nodes);
    if (!c.nodes)
        return err_oom(e, NULL, 0, "the BVH build", 2 * (size_t)t->nprims * sizeof *c.nodes);
    c.next = 1;
    c.depth = 0;
    c.ninterior = 0;
    c.cost_trav = t->nprims > BVH_BIG ? BVH_COST_TRAV_BIG : BVH_COST_TRAV_SMALL;
    c.max_leaf = t->nprims > BVH_BIG ? BVH_MAX_LEAF_BIG : BVH_MAX_LEAF_SMALL;
    c.scene = s;
    bvh_build_rec(&c, 0, 0, t->nprims, 0, 0);
    t->depth = c.depth;
    t->nodes = bvh_nodes_alloc(c.ninterior ? c.ninterior : 1, &t->node_block);
    if (!t->nodes) {
        free(c.nodes);
        return err_oom(e, NULL, 0, "the BVH nodes",
                       (size_t)(c.ninterior ? c.ninterior : 1) * sizeof(struct bvh_node4));
    }
    t->nnodes = 1;
    if (c.nodes[0].count) { /* the root is a leaf: a 4-wide root holding it */
        memset(&t->nodes[0], 0, sizeof t->nodes[0]);
        bvh_node4_slot(&t->nodes[0], 0, &c.nodes[0]);
        for (k = 1; k < 4; k++)
            bvh_node4_slot(&t->nodes[0], k, NULL);
    } else {
        bvh_collapse(c.nodes, 0, t->nodes, 0, &t->nnodes);
    }
    free(c.nodes);
    bvh_copy_prims(s, t, refs);
    return 0;
}

int bvh_build(const struct scene *s, struct bvh **out, struct err *e)
{
    struct bvh *t;
    struct bvh_ref *refs = NULL;
    int i, n = scene_nprims(s);
    *out = NULL;
    if (n < 0 || n > BVH_MAX_PRIMS)
        return err_set(e, NULL, 0, "bvh: too many primitives (%d)", n);
    t = calloc(1, sizeof *t);
    if (!t)
        return err_oom(e, NULL, 0, "the BVH", sizeof *t);
    t->nprims = n;
    t->ntris = s->ntris;
    t->depth = -1;
    if (n == 0) {
        *out = t;
        return 0;
    }
    refs = malloc((size_t)n * sizeof *refs);
    t->prims = malloc((size_t)n * sizeof *t->prims);
    if (!refs || !t->prims) {
        err_oom(e, NULL, 0, "the BVH primitives", (size_t)n * (sizeof *refs + sizeof *t->prims));
        goto fail;
    }
    for (i = 0; i < s->ntris; i++)
        if (bvh_ref_triangle(s, i, &refs[i], e))
            goto fail;
    for (i = 0; i < s->nspheres; i++)
        if (bvh_ref_sphere(s, i, &refs[s->ntris + i], e))
            goto fail;
    if (bvh_build_tree(s, t, refs, e))
        goto fail;
    free(refs);
    *out = t;
    return 0;
fail:
    free(refs);
    bvh_free(t);
    return -1;
}

void bvh_free(struct bvh *b)
{
    if (!b)
        return;
    free(b->node_block);
    free(b->prims);
    free(b);
}

size_t bvh_memory_bytes(const struct bvh *b)
{
    return sizeof *b + (size_t)b->nnodes * sizeof(struct bvh_node4) +
           (b->node_block ? BVH_NODE_SLACK * sizeof(struct bvh_node4) + 128 : 0) +
           (size_t)b->nprims * sizeof(struct bvh_prim);
}

int bvh_node_count(const struct bvh *b) { return b->nnodes; }

int bvh_depth(const struct bvh *b) { return b->depth; }
