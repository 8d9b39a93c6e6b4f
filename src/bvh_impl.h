/* bvh_impl.h -- PRIVATE to the bvh module: the tree layout shared by
 * src/bvh_build.c (construction), src/bvh.c (queries) and
 * src/bvh_surface.c (hit points).  Nothing outside those files may include
 * it; the public API is bvh.h, where struct bvh stays opaque.  Any function declared here becomes an external symbol
 * and carries the bvh_ prefix; the helpers below are MCPM_INLINE (static)
 * so the traversal's hot path stays inlined across the split.
 *
 * Data layout (flat arrays, one malloc each, no per-node allocation):
 *   nodes[]  4-wide nodes, 128 bytes (two cache lines) in the float build,
 *            128-byte aligned (one aligned pair of lines, not two halves
 *            of two: docs/performance-log.md, "Ray traversal: prefetch"), plus
 *            BVH_NODE_SLACK unused nodes at the end: the four child boxes
 *            stored by plane and child, b[plane][child] (planes lo x y z,
 *            hi x y z), so one visit tests four boxes in a loop the
 *            compiler vectorises, and
 *            four child refs: >= 0 a node index, < 0 a leaf ~(first << 4 |
 *            count) of count <= 15 primitives from prims[first]; an empty
 *            slot is a 0-primitive leaf behind an inverted box.  Node 0 is
 *            the root; the interior children of a node are consecutive,
 *            from kids on (what the traversal prefetches).
 *   prims[]  the geometry in leaf order, copied from the scene: triangle
 *            p0 p1 p2 (9 reals) or sphere centre + radius, and the scene
 *            primitive id (id < ntris: triangle).  All nprims of them: the
 *            exact copies the build drops from the tree sit between the
 *            leaves' ranges, in no leaf, for the brute-force queries.
 *
 * bvh_plane_hit (a triangle's plane in double) is shared by bvh.c's
 * triangle test and bvh_surface.c.
 *
 * Contract between the two files: the build keeps every box around
 * everything below it and the binary depth <= BVH_MAX_DEPTH + 24; a
 * traversal step pushes at most 3 entries, so BVH_STACK entries never
 * overflow.
 */
#ifndef MCPM_BVH_IMPL_H
#define MCPM_BVH_IMPL_H

#include "bvh.h"

#define BVH_MAX_DEPTH 64 /* of SAH splits; halving oversize leaves adds <= 24 */
#define BVH_LEAF_CAP 15  /* any leaf: the count is 4 bits of a ref */
#define BVH_STACK (3 * (BVH_MAX_DEPTH + 24) + 4)
/* Nodes allocated past the last one, so that the traversal's prefetch of
 * 512 bytes from any node's kids stays inside the block (bvh.c). */
#define BVH_NODE_SLACK 4

struct bvh_node4 {
    real b[6][4]; /* child boxes b[plane][child]: lo x y z, hi x y z */
    int ref[4];   /* >= 0: child node; < 0: leaf ~(first << 4 | count) */
    int kids;     /* the first interior child (the others follow it); 0: none */
    int pad[3];   /* to 128 bytes (float build): two whole cache lines */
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

/* The leaf ref encoding, in one place: count <= BVH_LEAF_CAP prims from
 * prims[first]; bvh_leaf_ref(0, 0) = ~0 is the empty slot. */
MCPM_INLINE int bvh_leaf_ref(int first, int count) { return ~(first << 4 | count); }

MCPM_INLINE int bvh_leaf_first(int ref) { return ~ref >> 4; }

MCPM_INLINE int bvh_leaf_count(int ref) { return ~ref & BVH_LEAF_CAP; }

/* Where the ray (o, d) meets the plane of triangle p, in double: with the
 * edges e1 = p1 - p0, e2 = p2 - p0 (differences of floats: nearly exact),
 * their largest components m1, m2 and the normal n = e1 x e2 (a few ulps
 * of double, at most 8 u m1 m2, u = 2^-53), N = n.(p0 - o) and D = n.d,
 * so t = N / D.  errn bounds the error of N, (4 u |n| + 8 u m1 m2)
 * |p0 - o|_1, with a factor 2 to spare (V3_D_ERR = 8 u); k = 1 + 2 m1 m2
 * / |n| turns it into a distance from the plane; a1 = |p0 - o|_1. */
struct bvh_plane {
    double N, D, errn, k, a1;
};

MCPM_INLINE void bvh_plane_hit(const real *p, const real *o, const real *d, struct bvh_plane *pl)
{
    double e1[3], e2[3], n[3], m1 = 0, m2 = 0, nm = 0;
    int i;
    for (i = 0; i < 3; i++) {
        e1[i] = (double)p[3 + i] - (double)p[i];
        e2[i] = (double)p[6 + i] - (double)p[i];
        m1 = fabs(e1[i]) > m1 ? fabs(e1[i]) : m1;
        m2 = fabs(e2[i]) > m2 ? fabs(e2[i]) : m2;
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    pl->N = pl->D = pl->a1 = 0;
    for (i = 0; i < 3; i++) {
        double a = (double)p[i] - (double)o[i];
        pl->N += n[i] * a;
        pl->D += n[i] * (double)d[i];
        pl->a1 += fabs(a);
        nm = fabs(n[i]) > nm ? fabs(n[i]) : nm;
    }
    pl->errn = V3_D_ERR * (nm + 2 * m1 * m2) * pl->a1;
    pl->k = nm > 0 ? 1 + 2 * m1 * m2 / nm : 0;
}

#endif
