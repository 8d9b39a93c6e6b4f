/* bvh.c -- see bvh.h.
 *
 * Data layout (flat arrays, one malloc each, no per-node allocation):
 *   nodes[]  4-wide nodes, 128 bytes (two cache lines) in the float build,
 *            64-byte aligned: the four child boxes stored by plane and
 *            child, b[plane][child] (planes lo x y z, hi x y z), so one
 *            visit tests four boxes in a loop the compiler vectorises, and
 *            four child refs: >= 0 a node index, < 0 a leaf ~(first << 4 |
 *            count) of count <= 15 primitives from prims[first]; an empty
 *            slot is a 0-primitive leaf behind an inverted box.  Node 0 is
 *            the root; the interior children of a node are consecutive.
 *   prims[]  the geometry in leaf order, copied from the scene: triangle
 *            p0 p1 p2 (9 reals) or sphere centre + radius, and the scene
 *            primitive id (id < ntris: triangle).
 *
 * Build: a binary tree first, top-down binned SAH [Wald 2007] over box
 * centroids with BVH_BINS bins per axis.  A node becomes a leaf when the
 * SAH says splitting does not pay and it is small enough (max_leaf); when all centroids coincide or depth BVH_MAX_DEPTH is
 * reached, it is a leaf if it fits BVH_LEAF_CAP, else it is halved.  Then
 * each 4-wide node takes a binary node and opens the largest-area interior
 * children until it has four [Dammertz et al. 2008, "Shallow Bounding
 * Volume Hierarchies for Fast SIMD Ray Tracing of Incoherent Rays"].  Why
 * 4-wide in scalar code: a traversal step is a chain of dependent loads
 * and float operations; four boxes per step halve the number of steps.
 *
 * Invariants: every box contains everything below it (exact min/max of the
 * vertices; sphere boxes padded by a relative amount, bvh_ref_sphere);
 * depth <= BVH_MAX_DEPTH + 24 and a step pushes at most 3 entries, so
 * BVH_STACK entries never overflow.  Only comparisons, min/max and
 * products of differences enter the build's decisions, so a scene scaled
 * by a power of two gets the same tree.
 */
#include <stdlib.h>
#include <string.h>

#include "bvh.h"

#define BVH_BINS 32
#define BVH_MAX_DEPTH 64 /* of SAH splits; halving oversize leaves adds <= 24 */
#define BVH_LEAF_CAP 15  /* any leaf: the count is 4 bits of a ref */
#define BVH_MAX_PRIMS (1 << 27)
#define BVH_STACK (3 * (BVH_MAX_DEPTH + 24) + 4)
/* SAH cost of a node visit, in primitive tests, and the largest SAH leaf.
 * A visit is a dependent load: cheap while the tree fits the caches, a
 * memory round trip once it does not, whereas a leaf's primitives are
 * contiguous.  So trees over more than BVH_BIG primitives get a dearer
 * visit and bigger leaves: +12..30% on a 1M-triangle scene, -5..10% if
 * used on a 40k one (docs/performance.md). */
#define BVH_BIG (1 << 18)
#define BVH_COST_TRAV_SMALL R(1.0)
#define BVH_COST_TRAV_BIG R(4.0)
#define BVH_MAX_LEAF_SMALL 8
#define BVH_MAX_LEAF_BIG BVH_LEAF_CAP

/* Exit-distance widening of the slab test: 1 + 2 gamma(3), gamma(n) =
 * n u / (1 - n u), u = REAL_EPSILON / 2 [Ize 2013; Pharr et al. 2016,
 * §3.9.2]: 2 gamma(3) is a hair over 3 REAL_EPSILON, 4 REAL_EPSILON covers
 * it and the extra rounding of folding it into the reciprocal (ginv). */
#define BVH_FAR_SCALE (1 + 4 * REAL_EPSILON)
#define BVH_MISS ((real)INFINITY)

struct bvh_node4 {
    real b[6][4]; /* child boxes b[plane][child]: lo x y z, hi x y z */
    int ref[4];   /* >= 0: child node; < 0: leaf ~(first << 4 | count) */
    int pad[4];   /* to 128 bytes (float build): two whole cache lines */
};

struct bvh_prim {
    real p[9]; /* triangle p0 p1 p2; sphere: centre x y z, radius */
    int id;    /* scene primitive id */
};

struct bvh {
    struct bvh_node4 *nodes; /* aligned into node_block */
    void *node_block;
    struct bvh_prim *prims;
    int nnodes, nprims, ntris, depth;
};

/* A node of the binary build tree (temporary). */
struct bvh_bnode {
    real b[6]; /* lo x y z, hi x y z */
    int first; /* interior: left child (right = first + 1); leaf: first prim */
    int count; /* leaf: number of prims (>= 1); interior: 0 */
};

/* ------------------------------------------------------------------ */
/* Build                                                                */
/* ------------------------------------------------------------------ */

struct bvh_ref {
    real lo[3], hi[3];
    int id;
};

struct bvh_ctx {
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

static void bvh_build_rec(struct bvh_ctx *c, int ni, int b, int e, int depth)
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
    if (can)
        mid = bvh_partition(c->refs, b, e, cb, scale, &sp);
    else if (n <= BVH_LEAF_CAP)
        return;
    if (mid == b || mid == e) /* cannot happen: the split has refs on both sides */
        mid = b + n / 2;
    /* else: no useful split, but too many for one leaf: halve by index */
    left = c->next;
    c->next += 2;
    nd->first = left;
    nd->count = 0;
    c->ninterior++;
    bvh_build_rec(c, left, b, mid, depth + 1);
    bvh_build_rec(c, left + 1, mid, e, depth + 1);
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
    nd->ref[k] = !c ? ~0 : c->count ? ~(c->first << 4 | c->count) : 0;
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
    for (k = 0; k < 4; k++) {
        bvh_node4_slot(nd, k, k < n ? &bn[kids[k]] : NULL);
        if (k < n && !bn[kids[k]].count)
            nd->ref[k] = (*next)++;
    }
    for (k = 0; k < n; k++)
        if (!bn[kids[k]].count)
            bvh_collapse(bn, kids[k], out, nd->ref[k], next);
}

/* A 64-byte aligned array of n 4-wide nodes; *block receives what to free. */
static struct bvh_node4 *bvh_nodes_alloc(int n, void **block)
{
    size_t a = 64;
    char *p = malloc((size_t)n * sizeof(struct bvh_node4) + a);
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
        return err_set(e, NULL, 0, "bvh: out of memory");
    c.next = 1;
    c.depth = 0;
    c.ninterior = 0;
    c.cost_trav = t->nprims > BVH_BIG ? BVH_COST_TRAV_BIG : BVH_COST_TRAV_SMALL;
    c.max_leaf = t->nprims > BVH_BIG ? BVH_MAX_LEAF_BIG : BVH_MAX_LEAF_SMALL;
    bvh_build_rec(&c, 0, 0, t->nprims, 0);
    t->depth = c.depth;
    t->nodes = bvh_nodes_alloc(c.ninterior ? c.ninterior : 1, &t->node_block);
    if (!t->nodes) {
        free(c.nodes);
        return err_set(e, NULL, 0, "bvh: out of memory");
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
        return err_set(e, NULL, 0, "bvh: out of memory");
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
        err_set(e, NULL, 0, "bvh: out of memory");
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
    return sizeof *b + (size_t)b->nnodes * sizeof(struct bvh_node4) + (b->node_block ? 64 : 0) +
           (size_t)b->nprims * sizeof(struct bvh_prim);
}

int bvh_node_count(const struct bvh *b) { return b->nnodes; }

int bvh_depth(const struct bvh *b) { return b->depth; }

/* ------------------------------------------------------------------ */
/* Queries                                                              */
/* ------------------------------------------------------------------ */

/* Per-ray constants: origin, direction and its reciprocal, the slab plane
 * offsets into node.b chosen by the direction's signs (so the near plane
 * needs no swap), and Woop's axis permutation and shear. */
struct bvh_ray {
    real o[3], d[3], inv[3], ginv[3]; /* ginv = inv x BVH_FAR_SCALE, for exits */
    int near[3], far[3]; /* plane rows of the entry / exit slab per axis */
    int kx, ky, kz;
    real sx, sy, sz;
};

/* The closest hit so far; prim == 0 with t == tmax means "none yet", and
 * the tie rule (equal t: smaller prim wins) can then never accept t == tmax. */
struct bvh_best {
    real t, u, v;
    int prim;
};

static int bvh_ray_prepare(const struct ray *ray, struct bvh_ray *r)
{
    static const int perm[3][2] = {{1, 2}, {2, 0}, {0, 1}}; /* kz -> (kx, ky) */
    int a, k, neg;
    real nan_check = 0;
    r->o[0] = ray->o.x;
    r->o[1] = ray->o.y;
    r->o[2] = ray->o.z;
    r->d[0] = ray->d.x;
    r->d[1] = ray->d.y;
    r->d[2] = ray->d.z;
    for (a = 0; a < 3; a++) /* x - x is 0 for finite x, NaN for inf/NaN */
        nan_check += (r->o[a] - r->o[a]) + (r->d[a] - r->d[a]);
    if (nan_check != 0 || v3_is_zero(ray->d))
        return 0;
    for (a = 0; a < 3; a++) {
        /* d = 0: inv = inf, so (b - o) * inv is -inf/+inf outside the
         * slab and NaN (0 * inf) for an origin on its plane; box4_enter's
         * min/max drop a NaN, which keeps that plane from culling -- right
         * for a ray running inside a closed slab [Pharr et al. 2016,
         * §3.1.2].  Integer arithmetic on comparisons instead of ?: for
         * near/far: compilers turn those into branches, which incoherent
         * rays mispredict. */
        r->inv[a] = r->d[a] != 0 ? 1 / r->d[a] : (real)INFINITY;
        r->ginv[a] = r->inv[a] * BVH_FAR_SCALE;
        neg = r->inv[a] < 0;
        r->near[a] = a + 3 * neg;
        r->far[a] = a + 3 - 3 * neg;
    }
    /* [Woop et al. 2013, Fig. 1]: z = the dominant axis; swapping x and y
     * when d_z < 0 keeps the triangle winding. */
    k = r_fabs(r->d[1]) >= r_fabs(r->d[0]);
    r->kz = k + (2 - k) * (r_fabs(r->d[2]) > r_fabs(r->d[k]));
    neg = r->d[r->kz] < 0;
    r->kx = perm[r->kz][neg];
    r->ky = perm[r->kz][1 - neg];
    r->sz = 1 / r->d[r->kz]; /* != 0: the largest |d_i| */
    r->sx = r->d[r->kx] * r->sz;
    r->sy = r->d[r->ky] * r->sz;
    return 1;
}

/* Entry distances of the ray into the four child boxes of nd within
 * [0, tlim] (BVH_MISS when missed).  Exit distances are widened by
 * BVH_FAR_SCALE so rounding never culls a box the ray touches [Ize 2013]:
 * the factor is folded into the reciprocal (ginv), which costs one more
 * rounding -- covered, since 4 REAL_EPSILON > (1 - u)^-4 - 1 -- and takes
 * a multiply off the step's critical path; the caller widens tlim.
 * A NaN (see bvh_ray_prepare) is dropped by "a > b ? a : b" as first
 * operand, and as second it becomes the first operand of the next max/min
 * and is dropped there: at worst a pair of planes is ignored, which only
 * widens the interval.  A plain loop over the four children
 * (same plane rows for all four): it compiles to 4-wide SIMD. */
MCPM_INLINE void bvh_box4_enter(const struct bvh_node4 *nd, const struct bvh_ray *r, real tlim, real *t)
{
    const real *nx = nd->b[r->near[0]], *ny = nd->b[r->near[1]], *nz = nd->b[r->near[2]];
    const real *fx = nd->b[r->far[0]], *fy = nd->b[r->far[1]], *fz = nd->b[r->far[2]];
    int k;
    for (k = 0; k < 4; k++) {
        real tnx = (nx[k] - r->o[0]) * r->inv[0], tfx = (fx[k] - r->o[0]) * r->ginv[0];
        real tny = (ny[k] - r->o[1]) * r->inv[1], tfy = (fy[k] - r->o[1]) * r->ginv[1];
        real tnz = (nz[k] - r->o[2]) * r->inv[2], tfz = (fz[k] - r->o[2]) * r->ginv[2];
        real t0 = tnx > tny ? tnx : tny, t1 = tfx < tfy ? tfx : tfy;
        real t2 = tnz > 0 ? tnz : 0, t3 = tfz < tlim ? tfz : tlim;
        t0 = t0 > t2 ? t0 : t2;
        t1 = t1 < t3 ? t1 : t3;
        t[k] = t0 <= t1 ? t0 : BVH_MISS;
    }
}

#ifndef MCPM_REAL_DOUBLE
/* The tie case of the watertight test: an edge function came out exactly
 * 0 in float, so redo the edge functions in double, where the products of
 * the float coordinates are exact and the sign is right [Woop et al.
 * 2013, §3.3]. */
static int bvh_tri_isect_d(const real *c, real sz, real tlim, real *tt, real *uu, real *vv)
{
    double u = (double)c[6] * (double)c[4] - (double)c[7] * (double)c[3];
    double v = (double)c[0] * (double)c[7] - (double)c[1] * (double)c[6];
    double w = (double)c[3] * (double)c[1] - (double)c[4] * (double)c[0];
    double det, tz;
    real t;
    if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0))
        return 0;
    det = u + v + w;
    if (det == 0)
        return 0;
    tz = (u * (double)c[2] + v * (double)c[5] + w * (double)c[8]) * (double)sz;
    t = (real)(tz / det);
    if (!(t > 0 && t <= tlim))
        return 0;
    *tt = t;
    *uu = (real)(v / det);
    *vv = (real)(w / det);
    return 1;
}
#endif

/* Watertight ray/triangle test [Woop et al. 2013]: translate the
 * vertices to the ray origin, shear so the ray is the +z axis, and take the
 * signs of the 2D edge functions.  Shared edges see the same float
 * operations on the same inputs, so no ray slips between two triangles.
 * Hits with 0 < t <= tlim; (u, v) are the weights of p1 and p2. */
MCPM_INLINE int bvh_tri_isect(const real *p, const struct bvh_ray *r, real tlim, real *tt, real *uu, real *vv)
{
    const int kx = r->kx, ky = r->ky, kz = r->kz;
    const real ox = r->o[kx], oy = r->o[ky], oz = r->o[kz];
    real c[9], u, v, w, det, tz, t, rdet;
    c[2] = p[kz] - oz; /* c = A.x A.y A.z B.x ... sheared, z unscaled */
    c[5] = p[3 + kz] - oz;
    c[8] = p[6 + kz] - oz;
    c[0] = p[kx] - ox - r->sx * c[2];
    c[1] = p[ky] - oy - r->sy * c[2];
    c[3] = p[3 + kx] - ox - r->sx * c[5];
    c[4] = p[3 + ky] - oy - r->sy * c[5];
    c[6] = p[6 + kx] - ox - r->sx * c[8];
    c[7] = p[6 + ky] - oy - r->sy * c[8];
    u = c[6] * c[4] - c[7] * c[3];
    v = c[0] * c[7] - c[1] * c[6];
    w = c[3] * c[1] - c[4] * c[0];
    /* One branch for "the signs differ" (bitwise | and & on purpose: the
     * short-circuit forms mispredict). */
    if (((u < 0) | (v < 0) | (w < 0)) & ((u > 0) | (v > 0) | (w > 0)))
        return 0;
#ifndef MCPM_REAL_DOUBLE
    if ((u == 0) | (v == 0) | (w == 0))
        return bvh_tri_isect_d(c, r->sz, tlim, tt, uu, vv);
#endif
    det = u + v + w;
    if (det == 0)
        return 0;
    tz = (u * c[2] + v * c[5] + w * c[8]) * r->sz;
    t = tz / det;
    if (!(t > 0 && t <= tlim))
        return 0;
    rdet = 1 / det;
    *tt = t;
    *uu = v * rdet;
    *vv = w * rdet;
    return 1;
}

/* Ray/sphere [Haines et al. 2019, RTG ch. 7]: with f = o - c and
 * b = -f.d, the discriminant is r^2 - |f + (b/a) d|^2 (no cancellation of
 * two large squares), and the roots are q/a and c/q with
 * q = b + sign(b) sqrt(a disc) (no cancellation in b -+ sqrt).  Hits with
 * 0 < t <= tlim, nearest root first. */
static int bvh_sph_isect(const real *p, const struct bvh_ray *r, real tlim, real *tt)
{
    const real *d = r->d;
    real fx = r->o[0] - p[0], fy = r->o[1] - p[1], fz = r->o[2] - p[2], rad = p[3];
    real a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    real b = -(fx * d[0] + fy * d[1] + fz * d[2]);
    real k = b / a;
    real lx = fx + k * d[0], ly = fy + k * d[1], lz = fz + k * d[2];
    real disc = rad * rad - (lx * lx + ly * ly + lz * lz);
    real q, c, t0, t1;
    if (!(disc >= 0))
        return 0;
    q = r_sqrt(a * disc);
    q = b >= 0 ? b + q : b - q;
    if (q == 0)
        return 0; /* tangent at the origin */
    c = (fx * fx + fy * fy + fz * fz) - rad * rad;
    t0 = c / q;
    t1 = q / a;
    if (t0 > t1) {
        real s = t0;
        t0 = t1;
        t1 = s;
    }
    if (t0 > 0 && t0 <= tlim)
        *tt = t0;
    else if (t1 > 0 && t1 <= tlim)
        *tt = t1;
    else
        return 0;
    return 1;
}

/* Test prims[first .. first+count).  any = 0: closest-hit update of *h
 * (the routines accept t <= h->t; equal t goes to the smaller prim id);
 * any = 1: return 1 at the first hit with t < tmax.  One function for
 * both, so the triangle test has a single call site and gets inlined. */
static int bvh_leaf(const struct bvh *b, int first, int count, const struct bvh_ray *r, real tmax, int any,
                    struct bvh_best *h)
{
    const struct bvh_prim *p = b->prims + first, *end = p + count;
    for (; p < end; p++) {
        real t, u = 0, v = 0, tlim = any ? tmax : h->t;
        if (!(p->id < b->ntris ? bvh_tri_isect(p->p, r, tlim, &t, &u, &v) : bvh_sph_isect(p->p, r, tlim, &t)))
            continue;
        if (any) {
            if (t < tmax)
                return 1;
        } else if (t < h->t || p->id < h->prim) {
            h->t = t;
            h->u = u;
            h->v = v;
            h->prim = p->id;
        }
    }
    return 0;
}

static int bvh_hit_out(const struct bvh_best *h, real tmax, struct bvh_hit *out)
{
    if (!(h->t < tmax))
        return 0;
    out->t = h->t;
    out->prim = h->prim;
    out->u = h->u;
    out->v = h->v;
    return 1;
}

struct bvh_stack {
    int ref; /* as in bvh_node4 */
    real t;  /* entry distance: skip if a closer hit came since */
};

/* Sorting the children by entry distance uses integer keys: for t >= 0
 * (always the case here, BVH_MISS = +inf included) the IEEE bit pattern
 * orders like the number, and the two low mantissa bits can carry the
 * child slot.  Clearing them rounds t toward 0, which only makes the
 * "skip if beyond the closest hit" test more conservative.  Integer
 * min/max compile to conditional moves; float swaps became branches,
 * which incoherent rays mispredict. */
#ifdef MCPM_REAL_DOUBLE
typedef uint64_t bvh_key;
#else
typedef uint32_t bvh_key;
#endif

MCPM_INLINE bvh_key bvh_key_of(real t)
{
    bvh_key k;
    memcpy(&k, &t, sizeof k);
    return k;
}

MCPM_INLINE real bvh_real_of(bvh_key k)
{
    real t;
    memcpy(&t, &k, sizeof t);
    return t;
}

#define BVH_KSWAP(a, b)                                                      \
    do {                                                                     \
        bvh_key a_ = a, b_ = b;                                              \
        a = a_ < b_ ? a_ : b_;                                               \
        b = a_ < b_ ? b_ : a_;                                               \
    } while (0)

/* Push the child whose slot and entry distance the key carries: the write
 * is unconditional, the stack grows only if the child was hit (key below
 * `miss`, a local of bvh_step4). */
#define BVH_PUSH(st, sp, nd, key)                                            \
    do {                                                                     \
        st[sp].ref = (nd)->ref[(key) & 3];                                   \
        st[sp].t = bvh_real_of((key) & ~(bvh_key)3);                         \
        sp += (key) < miss;                                                  \
    } while (0)

/* One 4-wide step of the ordered traversal: test the four child boxes,
 * sort them (the optimal 5-comparator network), push the far ones (far
 * to near, so the nearest is popped first) and make the nearest the
 * current node; returns 0 when no child is hit.  Keys live in scalars,
 * not an array, so they stay in registers; pushes are unconditional, so
 * the only unpredictable branch is the caller's "any child hit?". */
MCPM_INLINE int bvh_step4(const struct bvh_node4 *nd, const struct bvh_ray *r, real tlim,
                          struct bvh_stack *st, int *spp, int *ref)
{
    const bvh_key miss = bvh_key_of(BVH_MISS), low = 3;
    real t[4];
    bvh_key k0, k1, k2, k3;
    int sp = *spp;
    bvh_box4_enter(nd, r, tlim, t);
    k0 = (bvh_key_of(t[0]) & ~low) | 0;
    k1 = (bvh_key_of(t[1]) & ~low) | 1;
    k2 = (bvh_key_of(t[2]) & ~low) | 2;
    k3 = (bvh_key_of(t[3]) & ~low) | 3;
    BVH_KSWAP(k0, k1);
    BVH_KSWAP(k2, k3);
    BVH_KSWAP(k0, k2);
    BVH_KSWAP(k1, k3);
    BVH_KSWAP(k1, k2);
    BVH_PUSH(st, sp, nd, k3);
    BVH_PUSH(st, sp, nd, k2);
    BVH_PUSH(st, sp, nd, k1);
    *spp = sp;
    *ref = nd->ref[k0 & 3];
    return k0 < miss;
}

/* The ordered traversal behind all four queries (any: stop at the first
 * hit, else keep the closest in *h).  A leaf is tested when it becomes
 * current; popped nodes beyond the closest hit so far are skipped.  The
 * brute-force reference is the same loop over a "tree" whose root is one
 * leaf holding every primitive -- so the leaf test has a single call site
 * and the compiler inlines it (and the triangle test) into the traversal. */
static int bvh_traverse(const struct bvh *b, const struct bvh_ray *r, real tmax, int any, int brute,
                        struct bvh_best *h)
{
    struct bvh_stack st[BVH_STACK];
    int sp = 0, ref = brute ? -1 : 0, first = 0, count = b->nprims;
    for (;;) {
        if (ref < 0) {
            if (!brute) {
                first = ~ref >> 4;
                count = ~ref & 15;
            }
            if (bvh_leaf(b, first, count, r, tmax, any, h))
                return 1;
        } else if (bvh_step4(&b->nodes[ref], r, (any ? tmax : h->t) * BVH_FAR_SCALE, st, &sp, &ref)) {
            continue;
        }
        do {
            if (!sp)
                return 0;
            sp--;
        } while (!any && st[sp].t > h->t * BVH_FAR_SCALE);
        ref = st[sp].ref;
    }
}

/* Run a query; returns the hit flag (closest hit in *h when !any). */
static int bvh_query(const struct bvh *b, const struct ray *ray, real tmax, int any, int brute,
                     struct bvh_best *h)
{
    struct bvh_ray r;
    h->t = tmax;
    h->u = h->v = 0;
    h->prim = 0;
    if (!b->nprims || !(tmax > 0) || !bvh_ray_prepare(ray, &r))
        return 0;
    return bvh_traverse(b, &r, tmax, any, brute, h) || (!any && h->t < tmax);
}

int bvh_intersect(const struct bvh *b, const struct ray *ray, real tmax, struct bvh_hit *out)
{
    struct bvh_best h;
    return bvh_query(b, ray, tmax, 0, 0, &h) && bvh_hit_out(&h, tmax, out);
}

int bvh_occluded(const struct bvh *b, const struct ray *ray, real tmax)
{
    struct bvh_best h;
    return bvh_query(b, ray, tmax, 1, 0, &h);
}

int bvh_intersect_brute(const struct bvh *b, const struct ray *ray, real tmax, struct bvh_hit *out)
{
    struct bvh_best h;
    return bvh_query(b, ray, tmax, 0, 1, &h) && bvh_hit_out(&h, tmax, out);
}

int bvh_occluded_brute(const struct bvh *b, const struct ray *ray, real tmax)
{
    struct bvh_best h;
    return bvh_query(b, ray, tmax, 1, 1, &h);
}

void bvh_surface(const struct scene *s, const struct ray *r, const struct bvh_hit *h, vec3 *p, vec3 *n)
{
    if (h->prim < s->ntris) {
        const int *vi = s->tris[h->prim].v;
        vec3 p0 = s->verts[vi[0]];
        vec3 e1 = v3_sub(s->verts[vi[1]], p0), e2 = v3_sub(s->verts[vi[2]], p0);
        /* p0 + (u e1 + v e2): the small terms first, one rounding of the
         * large coordinate last [Pharr et al. 2016, §3.9.3]. */
        *p = v3_add(p0, v3_add(v3_scale(e1, h->u), v3_scale(e2, h->v)));
        *n = v3_norm(v3_cross(e1, e2));
    } else {
        const struct scene_sphere *sp = &s->spheres[h->prim - s->ntris];
        vec3 w = v3_sub(v3_madd(r->o, r->d, h->t), sp->center);
        *n = v3_is_zero(w) ? v3(0, 0, 1) : v3_norm(w);
        /* Reproject onto the surface [Pharr et al. 2016, §3.9.4]. */
        *p = v3_madd(sp->center, *n, sp->radius);
    }
}
