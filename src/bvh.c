/* bvh.c -- the queries of bvh.h: bvh_intersect, bvh_occluded, their
 * brute-force references and bvh_surface.  The tree layout is in
 * bvh_impl.h, its construction in bvh_build.c.
 *
 * Per ray, bvh_ray_prepare computes the constants every box and triangle
 * test shares; one ordered traversal (bvh_traverse) serves all four
 * queries.  Invariant: the build's depth cap and at most 3 pushes per step
 * keep the fixed BVH_STACK from overflowing (bvh_impl.h).  bvh_surface,
 * the hit point and its error bound, is in bvh_surface.c.
 */
#include <string.h>

#include "bvh_impl.h"

/* Exit-distance widening of the slab test: 1 + 2 gamma(3), gamma(n) =
 * n u / (1 - n u), u = REAL_EPSILON / 2 [Ize 2013; Pharr et al. 2016,
 * §3.9.2]: 2 gamma(3) is a hair over 3 REAL_EPSILON, 4 REAL_EPSILON covers
 * it and the extra rounding of folding it into the reciprocal (ginv). */
#define BVH_FAR_SCALE (1 + 4 * REAL_EPSILON)
#define BVH_MISS ((real)INFINITY)

/* Per-ray constants: origin, direction and its reciprocal, the slab plane
 * offsets into node.b chosen by the direction's signs (so the near plane
 * needs no swap), and Woop's axis permutation and shear. */
struct bvh_ray {
    real o[3], d[3], inv[3], ginv[3]; /* ginv = inv x BVH_FAR_SCALE, for exits */
    /* o, inv, ginv repeated once per child box: the 4-wide box test loads
     * them as vectors, not nine broadcast scalars per node visit
     * (docs/performance-log.md, "Ray traversal: prefetch (2026-12-20)") */
    real o4[3][4], inv4[3][4], ginv4[3][4];
    int near[3], far[3]; /* plane rows of the entry / exit slab per axis */
    int kx, ky, kz;
    real sx, sy, sz;
    int skip; /* a primitive id an any-hit query ignores (-1: none) */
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
    r->skip = -1;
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
        for (k = 0; k < 4; k++) {
            r->o4[a][k] = r->o[a];
            r->inv4[a][k] = r->inv[a];
            r->ginv4[a][k] = r->ginv[a];
        }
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
        real tnx = (nx[k] - r->o4[0][k]) * r->inv4[0][k], tfx = (fx[k] - r->o4[0][k]) * r->ginv4[0][k];
        real tny = (ny[k] - r->o4[1][k]) * r->inv4[1][k], tfy = (fy[k] - r->o4[1][k]) * r->ginv4[1][k];
        real tnz = (nz[k] - r->o4[2][k]) * r->inv4[2][k], tfz = (fz[k] - r->o4[2][k]) * r->ginv4[2][k];
        real t0 = tnx > tny ? tnx : tny, t1 = tfx < tfy ? tfx : tfy;
        real t2 = tnz > 0 ? tnz : 0, t3 = tfz < tlim ? tfz : tlim;
        t0 = t0 > t2 ? t0 : t2;
        t1 = t1 < t3 ? t1 : t3;
        t[k] = t0 <= t1 ? t0 : BVH_MISS;
    }
}

MCPM_INLINE real bvh_max3(real a, real b, real c)
{
    real m = a > b ? a : b;
    return m > c ? m : c;
}

/* Can the hit at t, from the sheared vertices c (z unscaled, sz its
 * scale), the edge functions' largest magnitude max_e and the determinant
 * det, not be trusted?  Its rounding error is bounded by dt [Pharr et al.
 * 2016, §3.9.6], which grows with the vertices' distances from the origin
 * of the ray: on a long sliver like eps L^2 / W, on a floor of half-size
 * 1e7 seen from 1 unit above to whole units (docs/verification.md, the
 * sliver row of "Biases found by review").  Such a hit is decided again in
 * double (bvh_tri_refine).  Only hits nearer than 2^-10 of the farthest
 * vertex's distance are looked at: t is wrong by more than itself only
 * there.  Every hit is asked, whatever the sign of its float t: on a big
 * triangle a genuine hit's float t can come out <= 0
 * (tests/oracle/test_stability.c, test_floor_hits). */
static int bvh_tri_untrusted(const real *c, real sz, real max_e, real det, real t)
{
    real mz = r_fabs(sz) * bvh_max3(r_fabs(c[2]), r_fabs(c[5]), r_fabs(c[8]));
    real mx = bvh_max3(r_fabs(c[0]), r_fabs(c[3]), r_fabs(c[6]));
    real my = bvh_max3(r_fabs(c[1]), r_fabs(c[4]), r_fabs(c[7]));
    real dz, dx, dy, de;
    if (!(r_fabs(t) * r_fabs(sz) * 1024 < bvh_max3(mx, my, mz)))
        return 0;
    dz = V3_GAMMA(3) * mz;
    dx = V3_GAMMA(5) * (mx + mz);
    dy = V3_GAMMA(5) * (my + mz);
    de = 2 * (V3_GAMMA(2) * mx * my + dy * mx + dx * my);
    return r_fabs(t) <= 3 * (V3_GAMMA(3) * max_e * mz + de * mz + dz * max_e) / r_fabs(det);
}

/* A hit bvh_tri_untrusted cannot vouch for, decided by the plane in
 * double: a hit if N is clear of its rounding error (else the origin lies
 * on the plane: the surface the ray has just left, whose offset exceeds
 * that error, bvh_surface) and 0 < t <= tlim. */
static int bvh_tri_refine(const real *p, const struct bvh_ray *r, real tlim, real *tt)
{
    struct bvh_plane pl;
    double t;
    bvh_plane_hit(p, r->o, r->d, &pl);
    if (!(fabs(pl.N) > pl.errn) || pl.D == 0)
        return 0;
    t = pl.N / pl.D;
    if (!(t > 0) || !((real)t > 0 && (real)t <= tlim))
        return 0;
    *tt = (real)t;
    return 1;
}

#ifndef MCPM_REAL_DOUBLE
/* The tie case of the watertight test: an edge function came out exactly
 * 0 in float, so redo the edge functions in double, where the products of
 * the float coordinates are exact and the sign is right [Woop et al.
 * 2013, §3.3]. */
static int bvh_tri_isect_d(const real *p, const struct bvh_ray *r, const real *c, real tlim, real *tt,
                           real *uu, real *vv)
{
    double u = (double)c[6] * (double)c[4] - (double)c[7] * (double)c[3];
    double v = (double)c[0] * (double)c[7] - (double)c[1] * (double)c[6];
    double w = (double)c[3] * (double)c[1] - (double)c[4] * (double)c[0];
    double det, tz;
    real t, sz = r->sz;
    if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0))
        return 0;
    det = u + v + w;
    if (det == 0)
        return 0;
    tz = (u * (double)c[2] + v * (double)c[5] + w * (double)c[8]) * (double)sz;
    t = (real)(tz / det);
    /* rare (an edge function exactly 0, as on big triangles far from the
     * origin of the ray): a t of any sign or size may be untrusted */
    if (bvh_tri_untrusted(c, sz, bvh_max3((real)fabs(u), (real)fabs(v), (real)fabs(w)), (real)det, t)) {
        if (!bvh_tri_refine(p, r, tlim, &t))
            return 0;
    } else if (!(t > 0 && t <= tlim)) {
        return 0;
    }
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
        return bvh_tri_isect_d(p, r, c, tlim, tt, uu, vv);
#endif
    det = u + v + w;
    if (det == 0)
        return 0;
    tz = (u * c[2] + v * c[5] + w * c[8]) * r->sz;
    t = tz / det;
    if (bvh_tri_untrusted(c, r->sz, bvh_max3(r_fabs(u), r_fabs(v), r_fabs(w)), det, t)) {
        if (!bvh_tri_refine(p, r, tlim, &t))
            return 0;
    } else if (!(t > 0 && t <= tlim)) {
        return 0;
    }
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
 * 0 < t <= tlim, nearest root first.  In double whatever `real` is: a float
 * f = o - c is rounded to an ulp of the centre, so for a ground sphere of
 * radius 1e6 a ray leaving its top by less than 0.06 could not tell inside
 * from outside; in double the root's error is ~1e-16 (|c| + r), which the
 * hit's error bound (bvh_surface) covers, and spheres are few and tested
 * one at a time. */
static int bvh_sph_isect(const real *p, const struct bvh_ray *r, real tlim, real *tt)
{
    const real *d = r->d;
    double fx = (double)r->o[0] - (double)p[0], fy = (double)r->o[1] - (double)p[1];
    double fz = (double)r->o[2] - (double)p[2], rad = (double)p[3];
    double dx = (double)d[0], dy = (double)d[1], dz = (double)d[2];
    double a = dx * dx + dy * dy + dz * dz;
    double b = -(fx * dx + fy * dy + fz * dz);
    double k = b / a;
    double lx = fx + k * dx, ly = fy + k * dy, lz = fz + k * dz;
    double disc = rad * rad - (lx * lx + ly * ly + lz * lz);
    double q, c, t0, t1;
    if (!(disc >= 0))
        return 0;
    q = sqrt(a * disc);
    q = b >= 0 ? b + q : b - q;
    if (q == 0)
        return 0; /* tangent at the origin */
    c = (fx * fx + fy * fy + fz * fz) - rad * rad;
    t0 = c / q;
    t1 = q / a;
    if (t0 > t1) {
        double s = t0;
        t0 = t1;
        t1 = s;
    }
    if (t0 > 0 && (real)t0 > 0 && (real)t0 <= tlim)
        *tt = (real)t0;
    else if (t1 > 0 && (real)t1 > 0 && (real)t1 <= tlim)
        *tt = (real)t1;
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
            /* the skipped primitive (bvh_occluded_skip only) is checked on
             * a hit, so no other query pays for it */
            if (t < tmax && p->id != r->skip)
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
#define BVH_PUSH(stack, sp, nd, key)                                            \
    do {                                                                     \
        stack[sp].ref = (nd)->ref[(key) & 3];                                   \
        stack[sp].t = bvh_real_of((key) & ~(bvh_key)3);                         \
        sp += (key) < miss;                                                  \
    } while (0)

/* One 4-wide step of the ordered traversal: test the four child boxes,
 * sort them (the optimal 5-comparator network), push the far ones (far
 * to near, so the nearest is popped first) and make the nearest the
 * current node; returns 0 when no child is hit.  Keys live in scalars,
 * not an array, so they stay in registers; pushes are unconditional, so
 * the only unpredictable branch is the caller's "any child hit?". */
/* Ask for the eight cache lines from nd's first interior child on: its
 * interior children, which are consecutive (bvh_impl.h), and, when it has
 * fewer than four, the start of the next block, the children of its first
 * child.  Issued before the boxes are tested, so the misses of the
 * siblings overlap with each other and with this step's work instead of
 * each stalling the traversal when it is popped; eight fixed addresses
 * from one load, no per-child select (the figures: docs/performance-log.md,
 * "Ray traversal: prefetch (2026-12-20)").  A macro, not a function:
 * gcc 12 finds a void function that only prefetches "pure" and may delete
 * its calls. */
#define BVH_PREFETCH_KIDS(b, nd)                                             \
    do {                                                                     \
        const char *p_ = (const char *)((b)->nodes + (nd)->kids);            \
        MCPM_PREFETCH(p_);                                                   \
        MCPM_PREFETCH(p_ + 64);                                              \
        MCPM_PREFETCH(p_ + 128);                                             \
        MCPM_PREFETCH(p_ + 192);                                             \
        MCPM_PREFETCH(p_ + 256);                                             \
        MCPM_PREFETCH(p_ + 320);                                             \
        MCPM_PREFETCH(p_ + 384);                                             \
        MCPM_PREFETCH(p_ + 448);                                             \
    } while (0)

MCPM_INLINE int bvh_step4(const struct bvh *b, const struct bvh_node4 *nd, const struct bvh_ray *r, real tlim,
                          struct bvh_stack *stack, int *spp, int *ref)
{
    const bvh_key miss = bvh_key_of(BVH_MISS), low = 3;
    real t[4];
    bvh_key k0, k1, k2, k3;
    int sp = *spp;
    BVH_PREFETCH_KIDS(b, nd);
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
    BVH_PUSH(stack, sp, nd, k3);
    BVH_PUSH(stack, sp, nd, k2);
    BVH_PUSH(stack, sp, nd, k1);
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
    struct bvh_stack stack[BVH_STACK];
    int sp = 0, ref = brute ? -1 : 0, first = 0, count = b->nprims;
    for (;;) {
        if (ref < 0) {
            if (!brute) {
                first = bvh_leaf_first(ref);
                count = bvh_leaf_count(ref);
            }
            if (bvh_leaf(b, first, count, r, tmax, any, h))
                return 1;
        } else if (bvh_step4(b, &b->nodes[ref], r, (any ? tmax : h->t) * BVH_FAR_SCALE, stack, &sp, &ref)) {
            continue;
        }
        do {
            if (!sp)
                return 0;
            sp--;
        } while (!any && stack[sp].t > h->t * BVH_FAR_SCALE);
        ref = stack[sp].ref;
    }
}

/* Run a query; returns the hit flag (closest hit in *h when !any). */
static int bvh_query(const struct bvh *b, const struct ray *ray, real tmax, int any, int brute,
                     int skip, struct bvh_best *h)
{
    struct bvh_ray r;
    h->t = tmax;
    h->u = h->v = 0;
    h->prim = 0;
    if (!b->nprims || !(tmax > 0) || !bvh_ray_prepare(ray, &r))
        return 0;
    r.skip = skip;
    return bvh_traverse(b, &r, tmax, any, brute, h) || (!any && h->t < tmax);
}

int bvh_intersect(const struct bvh *b, const struct ray *ray, real tmax, struct bvh_hit *out)
{
    struct bvh_best h;
    return bvh_query(b, ray, tmax, 0, 0, -1, &h) && bvh_hit_out(&h, tmax, out);
}

int bvh_occluded(const struct bvh *b, const struct ray *ray, real tmax)
{
    struct bvh_best h;
    return bvh_query(b, ray, tmax, 1, 0, -1, &h);
}

int bvh_occluded_skip(const struct bvh *b, const struct ray *ray, real tmax, int skip)
{
    struct bvh_best h;
    return bvh_query(b, ray, tmax, 1, 0, skip, &h);
}

int bvh_intersect_brute(const struct bvh *b, const struct ray *ray, real tmax, struct bvh_hit *out)
{
    struct bvh_best h;
    return bvh_query(b, ray, tmax, 0, 1, -1, &h) && bvh_hit_out(&h, tmax, out);
}

int bvh_occluded_brute(const struct bvh *b, const struct ray *ray, real tmax)
{
    struct bvh_best h;
    return bvh_query(b, ray, tmax, 1, 1, -1, &h);
}

/* Does the segment o + t d, 0 <= t <= tmax, touch the box (planes lo x y
 * z, hi x y z)?  In double, widened by 2^-20 of the distances: it takes
 * every box the traversal's slab test enters (bvh_box4_enter widens by 4
 * epsilons), which makes bvh_prims_crossed a bound.  An origin on a plane
 * of a slab the ray runs along counts as inside, as there. */
static int bvh_seg_box(const double *o, const double *d, double tmax, const real *lo, const real *hi)
{
    double t0 = 0, t1 = tmax, w = 1 + 9.5367431640625e-07;
    int a;
    for (a = 0; a < 3; a++) {
        double ta, tb;
        if (d[a] == 0) {
            if (o[a] < (double)lo[a] || o[a] > (double)hi[a])
                return 0;
            continue;
        }
        ta = ((double)(d[a] > 0 ? lo[a] : hi[a]) - o[a]) / d[a]; /* entry */
        tb = ((double)(d[a] > 0 ? hi[a] : lo[a]) - o[a]) / d[a]; /* exit */
        t0 = ta > t0 ? ta : t0;
        t1 = tb < t1 ? tb : t1;
    }
    return t0 <= (t1 < 0 ? t1 / w : t1 * w);
}

/* A walk over every node whose box the ray segment touches (no ordering,
 * no closest-hit pruning) that shares no code with the traversal: calling
 * bvh_step4 or bvh_ray_prepare from a second place would change what the
 * compiler inlines into the hot path. */
int bvh_prims_crossed(const struct bvh *b, const struct ray *r, real tmax)
{
    int stack[BVH_STACK], sp = 0, n = 0, k;
    double o[3], d[3], tm = (double)tmax * (1 + 9.5367431640625e-07);
    if (!b->nprims || !(tmax > 0) || !v3_isfinite(r->o) || !v3_isfinite(r->d) || v3_is_zero(r->d))
        return 0;
    for (k = 0; k < 3; k++) {
        o[k] = (double)v3_get(r->o, k);
        d[k] = (double)v3_get(r->d, k);
    }
    stack[sp++] = 0;
    while (sp) {
        const struct bvh_node4 *nd = &b->nodes[stack[--sp]];
        for (k = 0; k < 4; k++) {
            real lo[3], hi[3];
            int a;
            for (a = 0; a < 3; a++) {
                lo[a] = nd->b[a][k];
                hi[a] = nd->b[a + 3][k];
            }
            if (!bvh_seg_box(o, d, tm, lo, hi))
                continue;
            if (nd->ref[k] < 0)
                n += bvh_leaf_count(nd->ref[k]);
            else
                stack[sp++] = nd->ref[k];
        }
    }
    return n;
}

int bvh_leaf_max(const struct bvh *b)
{
    int i, k, m = 0;
    for (i = 0; i < b->nnodes; i++)
        for (k = 0; k < 4; k++)
            if (b->nodes[i].ref[k] < 0 && bvh_leaf_count(b->nodes[i].ref[k]) > m)
                m = bvh_leaf_count(b->nodes[i].ref[k]);
    return m;
}
