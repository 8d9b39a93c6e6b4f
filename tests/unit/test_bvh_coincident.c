/* test_bvh_coincident.c -- the BVH over primitives whose box centroids
 * coincide: exact copies of one triangle, a fan of different triangles
 * around one centre, centroids an ulp apart.
 *
 * Oracles, all timing-free: bvh_prims_crossed counts the primitives in the
 * leaves a ray enters (a bound on its primitive tests); N exact copies are
 * one surface, so a ray must need at most two tests whatever N (one copy
 * answers the closest hit -- copies tie and the smallest id wins -- and a
 * second one the any-hit query that skips the first); every answer must
 * equal brute force over all N; and no leaf may exceed 15 primitives
 * (bvh_impl.h's leaf cap) whatever the centroids.
 */
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "rng.h"
#include "test.h"

#define SEED 20251222u

static void add_tri3(struct scene *s, vec3 a, vec3 b, vec3 c)
{
    int i = scene_add_vert(s, a, NULL);
    scene_add_vert(s, b, NULL);
    scene_add_vert(s, c, NULL);
    scene_add_tri(s, i, i + 1, i + 2, 0, NULL);
}

static int same_hit(int ha, const struct bvh_hit *a, int hb, const struct bvh_hit *b)
{
    if (ha != hb)
        return 0;
    return !ha || (a->prim == b->prim && a->t == b->t && a->u == b->u && a->v == b->v);
}

/* An 8 x 8 grid of slightly tilted rays from below through the square
 * [0,1]^2 at z = 1: half of them hit the triangle (0,0,1) (1,0,1) (0,1,1),
 * the others cross its box only. */
static struct ray grid_ray(int i)
{
    struct ray r;
    real x = ((real)(i % 8) + R(0.5)) / 8, y = ((real)(i / 8) + R(0.5)) / 8;
    r.o = v3(x - R(0.02), y - R(0.04), -1);
    r.d = v3(R(0.01), R(0.02), R(0.5));
    return r;
}

/* n exact copies (each with its own three vertices, bit-identical) of
 * the triangle T = (0,0,1) (1,0,1) (0,1,1); with `other` = 1, every other
 * one is T wound the other way, with 2 the other half of the unit square:
 * a second surface with the same box, interleaved with T's copies, so the
 * tree keeps four. */
static void check_copies(int n, int other)
{
    static const char *name[3] = {"", " and reversed", " and the other half"};
    struct scene s;
    struct bvh *b = NULL;
    struct err e;
    int i, hits = 0, bad = 0, badocc = 0, most = 0, two = other ? 2 : 1;
    double sum = 0;
    scene_init(&s);
    for (i = 0; i < n; i++)
        if (other == 1 && i % 2)
            add_tri3(&s, v3(0, 0, 1), v3(0, 1, 1), v3(1, 0, 1));
        else if (other == 2 && i % 2)
            add_tri3(&s, v3(1, 0, 1), v3(1, 1, 1), v3(0, 1, 1));
        else
            add_tri3(&s, v3(0, 0, 1), v3(1, 0, 1), v3(0, 1, 1));
    TEST_ASSERT(bvh_build(&s, &b, &e) == 0, "%d copies: build: %s", n, e.msg);
    if (!b)
        return;
    for (i = 0; i < 64; i++) {
        struct ray r = grid_ray(i);
        struct bvh_hit h1, h2;
        int a = bvh_intersect(b, &r, REAL_MAX, &h1), c = bvh_intersect_brute(b, &r, REAL_MAX, &h2);
        int k = bvh_prims_crossed(b, &r, REAL_MAX);
        sum += k;
        most = k > most ? k : most;
        hits += a;
        bad += !same_hit(a, &h1, c, &h2) || (a && h1.prim >= two);
        /* the other copies still lie there: skipping one, the ray is
         * blocked exactly when it hits (the emitter check relies on it) */
        badocc += bvh_occluded(b, &r, REAL_MAX) != a ||
                  bvh_occluded_skip(b, &r, REAL_MAX, 0) != (a && n > two) ||
                  bvh_occluded_skip(b, &r, REAL_MAX, n - 1) != (a && n > two);
    }
    printf("  %d copies%s: %d nodes, depth %d, largest leaf %d, primitives crossed per ray %.1f (most %d), "
           "%d/64 hit\n",
           n, name[other], bvh_node_count(b), bvh_depth(b), bvh_leaf_max(b), sum / 64, most, hits);
    TEST_ASSERT(most <= 2 * two, "%d copies%s: a ray crosses leaves of %d primitives, want <= %d", n,
                name[other], most, 2 * two);
    TEST_ASSERT(other == 2 ? hits == 64 : hits >= 16 && hits <= 48, "%d copies: %d of 64 rays hit", n, hits);
    TEST_ASSERT(bad == 0, "%d copies%s: %d rays differ from brute force (or hit a later copy)", n,
                name[other], bad);
    TEST_ASSERT(badocc == 0, "%d copies%s: %d wrong any-hit answers", n, name[other], badocc);
    TEST_ASSERT(bvh_leaf_max(b) <= 15, "%d copies: a leaf of %d", n, bvh_leaf_max(b));
    bvh_free(b);
    scene_free(&s);
}

/* Rays from random points around the scene towards the centre region:
 * the tree answers as brute force does, and no leaf exceeds the cap. */
static void check_shape(const struct scene *s, const char *what, int nrays)
{
    struct bvh *b = NULL;
    struct err e;
    struct rng g = rng_make(SEED, RNG_STREAM_TEST, 1, 0);
    int i, bad = 0, hits = 0;
    double crossed = 0;
    TEST_ASSERT(bvh_build(s, &b, &e) == 0, "%s: build: %s", what, e.msg);
    if (!b)
        return;
    for (i = 0; i < nrays; i++) {
        struct ray r;
        struct bvh_hit h1, h2;
        int a, c, k;
        r.o = v3(4 * rng_uniform(&g) - 2, 4 * rng_uniform(&g) - 2, -3);
        r.d = v3_sub(v3(rng_uniform(&g) - R(0.5), rng_uniform(&g) - R(0.5), R(0.5)), r.o);
        a = bvh_intersect(b, &r, REAL_MAX, &h1);
        c = bvh_intersect_brute(b, &r, REAL_MAX, &h2);
        hits += a;
        k = bvh_prims_crossed(b, &r, REAL_MAX);
        crossed += k;
        bad += !same_hit(a, &h1, c, &h2) || bvh_occluded(b, &r, REAL_MAX) != a || (a && k < 1);
    }
    printf("  %s: %d prims, %d nodes, depth %d, largest leaf %d, %d/%d hit, %.0f primitives crossed per "
           "ray\n",
           what, scene_nprims(s), bvh_node_count(b), bvh_depth(b), bvh_leaf_max(b), hits, nrays,
           crossed / nrays);
    TEST_ASSERT(bad == 0, "%s: %d of %d rays differ from brute force", what, bad, nrays);
    TEST_ASSERT(hits > nrays / 4, "%s: only %d of %d rays hit", what, hits, nrays);
    TEST_ASSERT(bvh_leaf_max(b) <= 15, "%s: a leaf of %d primitives (cap 15)", what, bvh_leaf_max(b));
    TEST_ASSERT(bvh_depth(b) <= 64 + 24, "%s: depth %d", what, bvh_depth(b));
    bvh_free(b);
}

/* Same centroid, different shapes: spokes (a, -a, top) with a at angle
 * 2 pi i / n in the z = 0 plane: every box is symmetric in x and y and
 * spans z in [0, 1], so all doubled centroids are (0, 0, 1) exactly.
 * Then centroids an ulp or two apart (copies nudged by one ulp along x),
 * where the binned SAH sees a range too narrow to split on, and copies
 * mixed with a few distinct triangles. */
static void check_leaf_cap(int n)
{
    struct scene s;
    int i;
    scene_init(&s);
    for (i = 0; i < n; i++) {
        real phi = 2 * R_PI * (real)i / (real)n;
        vec3 a = v3(r_cos(phi), r_sin(phi), 0);
        add_tri3(&s, a, v3_neg(a), v3(0, 0, 1));
    }
    check_shape(&s, "fan around one centre", 200);
    scene_free(&s);
    scene_init(&s);
    for (i = 0; i < n; i++) {
        /* -0.5, then one ulp above and below it (ulp 2^-25 in float) */
        real x = R(-0.5) + (real)(i % 3 - 1) * R(0.5) * REAL_EPSILON / 2;
        add_tri3(&s, v3(x, R(-0.5), 0), v3(R(0.5), R(-0.5), 0), v3(R(-0.5), R(0.5), 0));
    }
    check_shape(&s, "centroids an ulp apart", 200);
    for (i = 0; i < 40; i++)
        add_tri3(&s, v3(R(0.05) * (real)i - 1, 0, R(0.5)), v3(R(0.05) * (real)i - 1, 1, R(0.5)),
                 v3(R(0.05) * (real)i - 1, 0, R(1.5)));
    check_shape(&s, "copies among others", 200);
    scene_free(&s);
}

int main(void)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    int quick = q && q[0] == '1';
    check_copies(1, 0);
    check_copies(2, 0);
    check_copies(16, 0);
    check_copies(10000, 0);
    check_copies(10000, 1);
    check_copies(10000, 2);
    if (!quick)
        check_copies(100000, 0);
    check_leaf_cap(10000);
    return TEST_REPORT("bvh_coincident");
}
