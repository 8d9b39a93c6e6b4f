/* test_bvh.c -- BVH against brute force, watertightness, scale invariance,
 * self-intersection and degenerate builds.
 *
 * Oracles: bvh_intersect_brute (same routines, every primitive) must agree
 * bit for bit; a closed mesh must stop every ray shot from inside; a scene
 * scaled by 2^k must give the same hits with t scaled exactly; a ray
 * leaving a plane or sphere from v3_offset_origin must not re-hit it.
 */
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "rng.h"
#include "test.h"

#define SEED 20240611u

static real urange(struct rng *g, real lo, real hi) { return lo + (hi - lo) * rng_uniform(g); }

static vec3 urand3(struct rng *g, real lo, real hi)
{
    return v3(urange(g, lo, hi), urange(g, lo, hi), urange(g, lo, hi));
}

/* Uniform direction on the unit sphere. */
static vec3 udir(struct rng *g)
{
    real z = 1 - 2 * rng_uniform(g), phi = 2 * R_PI * rng_uniform(g);
    real s = r_sqrt(r_fmax(0, 1 - z * z));
    return v3(s * r_cos(phi), s * r_sin(phi), z);
}

/* Uniform direction in the hemisphere around unit n, cos >= cmin. */
static vec3 hemi(struct rng *g, vec3 n, real cmin)
{
    for (;;) {
        vec3 d = udir(g);
        real c = v3_dot(d, n);
        if (c < 0) {
            d = v3_neg(d);
            c = -c;
        }
        if (c >= cmin)
            return d;
    }
}

static int add_v(struct scene *s, vec3 p) { return scene_add_vert(s, p, NULL); }

static void add_tri3(struct scene *s, vec3 a, vec3 b, vec3 c)
{
    int i = add_v(s, a);
    add_v(s, b);
    add_v(s, c);
    scene_add_tri(s, i, i + 1, i + 2, 0, NULL);
}

static void add_material(struct scene *s)
{
    struct scene_material m;
    memset(&m, 0, sizeof m);
    strcpy(m.name, "white");
    m.kind = MAT_DIFFUSE;
    m.color = v3(R(0.5), R(0.5), R(0.5));
    scene_add_material(s, &m, NULL);
}

/* A soup: random triangles of mixed sizes, fans with shared edges and
 * vertices, spheres from tiny to large and (if `slivers`) needle
 * triangles.  Slivers and triangles under 0.1 are left out of the
 * non-power-of-two scale test: a hit within rounding distance of an edge
 * may legitimately go to the neighbour or miss once the coordinates are
 * rounded, and for slivers (all edge) that happens on far more than 1e-4
 * of the rays. */
static void make_soup(struct scene *s, uint64_t seed, int slivers)
{
    struct rng g = rng_make(seed, RNG_STREAM_TEST, 1, 0);
    int i, k;
    scene_init(s);
    add_material(s);
    for (i = 0; i < 1500; i++) {
        vec3 c = urand3(&g, -10, 10);
        real sz = r_pow(10, urange(&g, slivers ? -2 : -1, R(0.5)));
        add_tri3(s, v3_madd(c, udir(&g), sz), v3_madd(c, udir(&g), sz), v3_madd(c, udir(&g), sz));
    }
    for (i = 0; i < (slivers ? 200 : 0); i++) { /* slivers: apex 1e-4 of the length off the base */
        vec3 a = urand3(&g, -10, 10), b = v3_madd(a, udir(&g), urange(&g, R(0.5), 4));
        vec3 m = v3_scale(v3_add(a, b), R(0.5));
        add_tri3(s, a, b, v3_madd(m, udir(&g), R(1e-4) * v3_len(v3_sub(b, a))));
    }
    for (i = 0; i < 40; i++) { /* fans around a shared centre vertex */
        vec3 c = urand3(&g, -10, 10), ax = udir(&g), t, bt;
        int ic = add_v(s, c), first = s->nverts;
        v3_frame(ax, &t, &bt);
        for (k = 0; k < 10; k++) {
            real ph = 2 * R_PI * (real)k / 10, rr = urange(&g, R(0.3), 2);
            vec3 q = v3_madd(v3_madd(c, t, rr * r_cos(ph)), bt, rr * r_sin(ph));
            add_v(s, v3_madd(q, ax, urange(&g, R(-0.3), R(0.3))));
        }
        for (k = 0; k < 10; k++)
            scene_add_tri(s, ic, first + k, first + (k + 1) % 10, 0, NULL);
    }
    for (i = 0; i < 150; i++)
        scene_add_sphere(s, urand3(&g, -10, 10), r_pow(10, urange(&g, slivers ? -3 : -2, 0)), 0, NULL);
}

/* A random point on primitive `prim` (triangle: uniform barycentrics). */
static vec3 point_on(const struct scene *s, int prim, struct rng *g)
{
    if (prim < s->ntris) {
        const int *v = s->tris[prim].v;
        real a = rng_uniform(g), b = rng_uniform(g);
        if (a + b > 1) {
            a = 1 - a;
            b = 1 - b;
        }
        return v3_add(s->verts[v[0]], v3_add(v3_scale(v3_sub(s->verts[v[1]], s->verts[v[0]]), a),
                                             v3_scale(v3_sub(s->verts[v[2]], s->verts[v[0]]), b)));
    }
    return v3_madd(s->spheres[prim - s->ntris].center, udir(g), s->spheres[prim - s->ntris].radius);
}

/* Ray i of a test set: half random, half aimed at a random primitive. */
static struct ray test_ray(const struct scene *s, uint64_t i, real box)
{
    struct rng g = rng_make(SEED, RNG_STREAM_TEST, 2, i);
    struct ray r;
    r.o = urand3(&g, -box, box);
    if (i % 2 && scene_nprims(s) > 0) {
        int prim = (int)(rng_uniform_d(&g) * scene_nprims(s));
        r.d = v3_norm(v3_sub(point_on(s, prim, &g), r.o));
        if (v3_is_zero(r.d))
            r.d = v3(0, 0, 1);
    } else {
        r.d = udir(&g);
    }
    return r;
}

/* Squared longest edge of triangle t. */
static real tri_len2(const struct scene *s, int t)
{
    const int *v = s->tris[t].v;
    real m = 0;
    int k;
    for (k = 0; k < 3; k++) {
        vec3 e = v3_sub(s->verts[v[(k + 1) % 3]], s->verts[v[k]]);
        m = r_fmax(m, v3_dot(e, e));
    }
    return m;
}

static int same_hit(int ha, const struct bvh_hit *a, int hb, const struct bvh_hit *b)
{
    if (ha != hb)
        return 0;
    return !ha || (a->prim == b->prim && a->t == b->t && a->u == b->u && a->v == b->v);
}

/* bvh_intersect == brute force on every ray; occluded agrees with both. */
static void check_against_brute(const struct scene *s, const char *what, int nrays, real box, int min_hits)
{
    struct bvh *b;
    struct err e;
    int i, bad = 0, badocc = 0, hits = 0, badsurf = 0;
    TEST_ASSERT(bvh_build(s, &b, &e) == 0, "%s: build: %s", what, e.msg);
    if (!b)
        return;
    for (i = 0; i < nrays; i++) {
        struct ray r = test_ray(s, (uint64_t)i, box);
        struct bvh_hit h1, h2;
        struct rng g = rng_make(SEED, RNG_STREAM_TEST, 3, (uint64_t)i);
        int a = bvh_intersect(b, &r, REAL_MAX, &h1), c = bvh_intersect_brute(b, &r, REAL_MAX, &h2);
        real tmax = a ? h1.t * 2 * rng_uniform(&g) : urange(&g, 0, 4 * box);
        int occ = bvh_occluded(b, &r, tmax), want = a && h1.t < tmax;
        if (!same_hit(a, &h1, c, &h2) && bad++ < 5)
            printf("  %s ray %d: bvh %d prim %d t %.9g / brute %d prim %d t %.9g\n", what, i, a,
                   a ? h1.prim : -1, a ? (double)h1.t : -1.0, c, c ? h2.prim : -1, c ? (double)h2.t : -1.0);
        if ((occ != want || (i % 8 == 0 && occ != bvh_occluded_brute(b, &r, tmax))) && badocc++ < 5)
            printf("  %s ray %d: occluded %d, expected %d\n", what, i, occ, want);
        if (a) {
            vec3 p, n, q = v3_madd(r.o, r.d, h1.t);
            real perr;
            hits++;
            bvh_surface(s, &r, &h1, &p, &n, &perr);
            /* Float edge functions on a 1e-4 sliver carry ~1e-3 relative
             * error in t and (u, v) (cancellation, not a bug): loose there. */
            real tol = (h1.prim < s->ntris && scene_tri_area(s, h1.prim) < R(1e-3) * tri_len2(s, h1.prim))
                           ? R(2e-2)
                           : R(1e-4);
            if (!(v3_len(v3_sub(p, q)) <= tol * (box + h1.t)) || !(r_fabs(v3_len(n) - 1) < R(1e-5)))
                badsurf++;
        }
    }
    TEST_ASSERT(bad == 0, "%s: %d of %d rays differ from brute force", what, bad, nrays);
    TEST_ASSERT(badocc == 0, "%s: %d of %d occlusion answers wrong", what, badocc, nrays);
    TEST_ASSERT(badsurf == 0, "%s: %d bad surface points/normals", what, badsurf);
    TEST_ASSERT(hits >= min_hits, "%s: only %d of %d rays hit", what, hits, nrays);
    printf("  %s: %d prims, %d nodes, depth %d, %d/%d hits, %.1f KiB\n", what, scene_nprims(s),
           bvh_node_count(b), bvh_depth(b), hits, nrays, (double)bvh_memory_bytes(b) / 1024.0);
    bvh_free(b);
}

/* Closed "cube sphere": the lattice points of a cube's surface (indexed,
 * so faces share vertices exactly) projected onto a sphere. */
static int cube_sphere(struct scene *s, int n, vec3 c, real rad)
{
    int *idx = malloc(sizeof(int) * (size_t)((n + 1) * (n + 1) * (n + 1)));
    int f, i, j, q;
    if (!idx)
        return -1;
    scene_init(s);
    add_material(s);
    for (i = 0; i < (n + 1) * (n + 1) * (n + 1); i++)
        idx[i] = -1;
    for (f = 0; f < 6; f++) {
        int ax = f / 2, side = f % 2 ? n : 0;
        for (j = 0; j < n; j++) {
            for (i = 0; i < n; i++) {
                int id[4];
                for (q = 0; q < 4; q++) {
                    int l[3], key;
                    l[ax] = side;
                    l[(ax + 1) % 3] = i + (q == 1 || q == 2);
                    l[(ax + 2) % 3] = j + (q >= 2);
                    key = (l[0] * (n + 1) + l[1]) * (n + 1) + l[2];
                    if (idx[key] < 0) {
                        vec3 p = v3((real)(2 * l[0] - n), (real)(2 * l[1] - n), (real)(2 * l[2] - n));
                        idx[key] = add_v(s, v3_madd(c, v3_norm(p), rad));
                    }
                    id[q] = idx[key];
                }
                scene_add_tri(s, id[0], id[1], id[2], 0, NULL);
                scene_add_tri(s, id[0], id[2], id[3], 0, NULL);
            }
        }
    }
    free(idx);
    return 0;
}

/* Rays from inside a closed mesh, aimed at vertices and edge points. */
static void check_watertight(vec3 c, real rad, const char *what)
{
    struct scene s;
    struct bvh *b = NULL;
    struct err e;
    int i, leaks = 0, n = 100000;
    TEST_ASSERT(cube_sphere(&s, 40, c, rad) == 0, "%s: mesh", what);
    TEST_ASSERT(bvh_build(&s, &b, &e) == 0, "%s: build: %s", what, e.msg);
    if (!b) {
        scene_free(&s);
        return;
    }
    for (i = 0; i < n; i++) {
        struct rng g = rng_make(SEED, RNG_STREAM_TEST, 4, (uint64_t)i);
        const struct scene_tri *t = &s.tris[(int)(rng_uniform_d(&g) * s.ntris)];
        vec3 a = s.verts[t->v[i % 3]], bb = s.verts[t->v[(i + 1) % 3]], target;
        struct ray r;
        struct bvh_hit h;
        int kind = (i / 3) % 3;
        target = kind == 0   ? a
                 : kind == 1 ? v3_scale(v3_add(a, bb), R(0.5))
                             : v3_add(a, v3_scale(v3_sub(bb, a), rng_uniform(&g)));
        r.o = i % 4 == 0 ? c : v3_madd(c, udir(&g), rad * R(0.6) * rng_uniform(&g));
        r.d = v3_norm(v3_sub(target, r.o));
        if (!bvh_intersect(b, &r, REAL_MAX, &h) || !bvh_occluded(b, &r, REAL_MAX))
            leaks++;
    }
    TEST_ASSERT(leaks == 0, "%s: %d of %d rays leaked through the closed mesh", what, leaks, n);
    bvh_free(b);
    scene_free(&s);
}

/* Axis-parallel rays (direction components exactly 0) from lattice points,
 * some on the cube's faces, edges and corners, i.e. on slab planes: inside
 * the cube every ray must hit, and everywhere the tree must agree with
 * brute force. */
static void check_axis_rays(void)
{
    static const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    struct scene s;
    struct bvh *b = NULL;
    struct err e;
    int i, k, n = 0, leaks = 0, bad = 0;
    scene_init(&s);
    for (i = 0; i < 8; i++)
        add_v(&s, v3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
    for (i = 0; i < 6; i++) {
        scene_add_tri(&s, f[i][0], f[i][1], f[i][2], 0, NULL);
        scene_add_tri(&s, f[i][0], f[i][2], f[i][3], 0, NULL);
    }
    TEST_ASSERT(bvh_build(&s, &b, &e) == 0, "axis: build");
    for (i = 0; b && i < 125; i++) {
        for (k = 0; k < 27; k++) {
            struct ray r;
            struct bvh_hit h1, h2;
            int a1, a2,
                inside = i % 5 > 0 && i % 5 < 4 && i / 5 % 5 > 0 && i / 5 % 5 < 4 && i / 25 > 0 && i / 25 < 4;
            if (k == 13)
                continue; /* (0, 0, 0) */
            r.o = v3(R(0.5) * (real)(i % 5 - 2), R(0.5) * (real)(i / 5 % 5 - 2), R(0.5) * (real)(i / 25 - 2));
            r.d = v3_norm(v3((real)(k % 3 - 1), (real)(k / 3 % 3 - 1), (real)(k / 9 - 1)));
            a1 = bvh_intersect(b, &r, REAL_MAX, &h1);
            a2 = bvh_intersect_brute(b, &r, REAL_MAX, &h2);
            bad += !same_hit(a1, &h1, a2, &h2);
            leaks += inside && !a1;
            n++;
        }
    }
    TEST_ASSERT(bad == 0 && leaks == 0, "axis-parallel rays: %d differ from brute force, %d leaks (of %d)",
                bad, leaks, n);
    bvh_free(b);
    scene_free(&s);
}

/* Same scene scaled by k: same prims; with exact (power-of-two) k also
 * t' == k t and identical barycentrics.  Returns the share of equal prims. */
static double check_scaled(real k, int exact, int nrays)
{
    struct scene s0, s1;
    struct bvh *b0 = NULL, *b1 = NULL;
    struct err e;
    int i, same = 0, bad = 0;
    make_soup(&s0, SEED, exact);
    make_soup(&s1, SEED, exact);
    scene_scale(&s1, k);
    if (bvh_build(&s0, &b0, &e) || bvh_build(&s1, &b1, &e)) {
        TEST_ASSERT(0, "scaled build: %s", e.msg);
        return 0;
    }
    if (exact)
        TEST_ASSERT(bvh_node_count(b0) == bvh_node_count(b1), "scale %g: %d vs %d nodes", (double)k,
                    bvh_node_count(b0), bvh_node_count(b1));
    for (i = 0; i < nrays; i++) {
        struct ray r0 = test_ray(&s0, (uint64_t)i, 12), r1 = r0;
        struct bvh_hit h0, h1;
        int a, c;
        r1.o = v3_scale(r0.o, k);
        a = bvh_intersect(b0, &r0, REAL_MAX, &h0);
        c = bvh_intersect(b1, &r1, REAL_MAX, &h1);
        same += a == c && (!a || h0.prim == h1.prim);
        if (exact &&
            (a != c || (a && (h0.prim != h1.prim || h0.t * k != h1.t || h0.u != h1.u || h0.v != h1.v))))
            bad++;
    }
    if (exact)
        TEST_ASSERT(bad == 0, "scale 2^%g: %d of %d rays not bit-identical", (double)(r_log(k) / r_log(2)),
                    bad, nrays);
    bvh_free(b0);
    bvh_free(b1);
    scene_free(&s0);
    scene_free(&s1);
    return (double)same / (double)nrays;
}

/* Leave a surface from v3_offset_origin: to the hit's side (reflection)
 * the same primitive must not be hit again; a sphere entered (refraction)
 * must be hit at its far side, not at the entry point. */
static void check_offsets(struct scene *s, vec3 eye_c, real eye_r, const char *what)
{
    struct bvh *b = NULL;
    struct err e;
    int i, n = 20000, rehit = 0, hits = 0, badin = 0;
    TEST_ASSERT(bvh_build(s, &b, &e) == 0, "%s: build: %s", what, e.msg);
    if (!b)
        return;
    for (i = 0; i < n; i++) {
        struct rng g = rng_make(SEED, RNG_STREAM_TEST, 5, (uint64_t)i);
        int prim = (int)(rng_uniform_d(&g) * scene_nprims(s));
        struct ray r, r2;
        struct bvh_hit h, h2;
        vec3 p, nn, side;
        real perr;
        r.o = v3_madd(eye_c, udir(&g), eye_r);
        r.d = v3_norm(v3_sub(point_on(s, prim, &g), r.o));
        if (!bvh_intersect(b, &r, REAL_MAX, &h))
            continue;
        hits++;
        bvh_surface(s, &r, &h, &p, &nn, &perr);
        side = v3_dot(nn, r.d) < 0 ? nn : v3_neg(nn);
        r2.d = hemi(&g, side, 0);
        r2.o = v3_offset_origin(p, perr, side);
        if (bvh_intersect(b, &r2, REAL_MAX, &h2) && h2.prim == h.prim)
            rehit++;
        side = v3_neg(side); /* through the surface */
        r2.d = hemi(&g, side, R(0.02));
        r2.o = v3_offset_origin(p, perr, side);
        if (h.prim >= s->ntris) {
            real rad = s->spheres[h.prim - s->ntris].radius;
            real chord = 2 * rad * v3_dot(r2.d, side);
            if (!bvh_intersect(b, &r2, REAL_MAX, &h2) || h2.prim != h.prim || !(h2.t > R(0.5) * chord))
                badin++;
        } else if (bvh_intersect(b, &r2, REAL_MAX, &h2) && h2.prim == h.prim) {
            rehit++;
        }
    }
    TEST_ASSERT(hits > n / 2, "%s: only %d of %d setup rays hit", what, hits, n);
    TEST_ASSERT(rehit == 0, "%s: %d of %d offset rays re-hit their surface", what, rehit, 2 * hits);
    TEST_ASSERT(badin == 0, "%s: %d of %d rays into a sphere missed its far side", what, badin, hits);
    bvh_free(b);
}

static void plane_scene(struct scene *s, vec3 c, real half)
{
    vec3 e1 = v3_scale(v3_norm(v3(1, R(0.3), R(-0.2))), half);
    vec3 e2 = v3_scale(v3_norm(v3_cross(e1, v3(R(0.1), R(0.2), 1))), half);
    int i;
    scene_init(s);
    add_material(s);
    i = add_v(s, v3_sub(v3_sub(c, e1), e2));
    add_v(s, v3_sub(v3_add(c, e1), e2));
    add_v(s, v3_add(v3_add(c, e1), e2));
    add_v(s, v3_add(v3_sub(c, e1), e2));
    scene_add_tri(s, i, i + 1, i + 2, 0, NULL);
    scene_add_tri(s, i, i + 2, i + 3, 0, NULL);
}

static void test_self_intersection(void)
{
    struct scene s;
    plane_scene(&s, v3(10000, -7000, 12000), 300);
    check_offsets(&s, v3(10000, -7000, 12000), 400, "plane near 1e4");
    scene_free(&s);
    plane_scene(&s, v3(R(1e-3), R(-2e-3), R(1.5e-3)), R(1e-3));
    check_offsets(&s, v3(R(1e-3), R(-2e-3), R(1.5e-3)), R(2e-3), "plane near 1e-3");
    scene_free(&s);
    scene_init(&s);
    add_material(&s);
    scene_add_sphere(&s, v3(10000, 10000, -10000), 100, 0, NULL);
    check_offsets(&s, v3(10000, 10000, -10000), 300, "sphere r=100 at 1e4");
    scene_free(&s);
    scene_init(&s);
    scene_add_sphere(&s, v3(0, 0, 0), 10000, 0, NULL);
    check_offsets(&s, v3(0, 0, 0), 30000, "sphere r=1e4");
    scene_free(&s);
    scene_init(&s);
    scene_add_sphere(&s, v3(R(1e-3), R(2e-3), 0), R(1e-3), 0, NULL);
    check_offsets(&s, v3(R(1e-3), R(2e-3), 0), R(5e-3), "sphere r=1e-3");
    scene_free(&s);
}

static void test_small_scenes(void)
{
    struct scene s;
    struct bvh *b = NULL;
    struct err e;
    struct bvh_hit h;
    struct ray r;
    int i;
    r.o = v3(R(0.25), R(0.25), -2);
    r.d = v3(0, 0, 1);
    scene_init(&s); /* empty */
    TEST_ASSERT(bvh_build(&s, &b, &e) == 0 && b, "empty scene builds");
    TEST_ASSERT(!bvh_intersect(b, &r, REAL_MAX, &h) && !bvh_occluded(b, &r, REAL_MAX), "empty: no hit");
    TEST_ASSERT(bvh_node_count(b) == 0 && bvh_memory_bytes(b) > 0, "empty: no nodes");
    bvh_free(b);
    add_tri3(&s, v3(0, 0, 1), v3(1, 0, 1), v3(0, 1, 1)); /* one triangle */
    TEST_ASSERT(bvh_build(&s, &b, &e) == 0, "one triangle builds");
    TEST_ASSERT(bvh_intersect(b, &r, REAL_MAX, &h) && h.prim == 0, "one triangle: hit");
    TEST_NEAR(h.t, 3, 1e-6, "one triangle: t");
    TEST_NEAR(h.u, 0.25, 1e-6, "one triangle: u");
    TEST_NEAR(h.v, 0.25, 1e-6, "one triangle: v");
    TEST_ASSERT(!bvh_intersect(b, &r, R(2.9), &h) && !bvh_occluded(b, &r, R(2.9)) &&
                    bvh_occluded(b, &r, R(3.1)),
                "one triangle: tmax respected");
    bvh_free(b);
    for (i = 0; i < 1000; i++) /* identical triangles: no split separates them */
        add_tri3(&s, v3(0, 0, 1), v3(1, 0, 1), v3(0, 1, 1));
    add_tri3(&s, v3(0, 0, 0), v3(1, 1, 0), v3(2, 2, 0)); /* zero area */
    scene_add_sphere(&s, v3(R(0.25), R(0.25), 5), R(0.5), 0, NULL);
    TEST_ASSERT(bvh_build(&s, &b, &e) == 0, "identical triangles build");
    TEST_ASSERT(bvh_intersect(b, &r, REAL_MAX, &h) && h.prim == 0, "identical: smallest prim wins the tie");
    r.d = v3(0, 0, -1);
    r.o = v3(R(0.25), R(0.25), 10);
    TEST_ASSERT(bvh_intersect(b, &r, REAL_MAX, &h) && h.prim == s.ntris, "sphere in front");
    TEST_NEAR(h.t, 4.5, 1e-5, "sphere t");
    bvh_free(b);
    scene_free(&s);
    add_tri3(&s, v3(0, 0, 0), v3(1, 0, 0), v3(0, 1, 0));
    s.verts[1].x = (real)NAN;
    TEST_ASSERT(bvh_build(&s, &b, &e) == -1 && b == NULL && e.msg[0], "non-finite vertex is an error");
    scene_free(&s);
}

/* Triangles at 33^-i along each axis, 2^-12 of that thin across it: with
 * 32 bins every binned-SAH split peels off one triangle, so the tree wants
 * ~85 levels and the depth cap (64) must stop it. */
static void test_deep(void)
{
    struct scene s;
    struct bvh *b = NULL;
    struct err e;
    int i, a;
    scene_init(&s);
    for (a = 0; a < 3; a++) {
        for (i = 0; i < 29; i++) {
            real q[3] = {0, 0, 0}, u[3] = {0, 0, 0}, w[3] = {0, 0, 0};
            vec3 p;
            q[a] = r_pow(33, (real)-i);
            u[a] = q[a] / 4;
            w[(a + 1) % 3] = q[a] * R(0.000244140625);
            p = v3(q[0], q[1], q[2]);
            add_tri3(&s, p, v3_add(p, v3(u[0], u[1], u[2])), v3_add(p, v3(w[0], w[1], w[2])));
        }
    }
    /* SAH stops at depth 64; a leftover leaf of > 15 is halved (<= 24 more). */
    TEST_ASSERT(bvh_build(&s, &b, &e) == 0 && bvh_depth(b) >= 64 && bvh_depth(b) <= 64 + 24,
                "deep: depth %d, want the cap 64 (+ halvings)", b ? bvh_depth(b) : -1);
    bvh_free(b);
    check_against_brute(&s, "deep (33^-i)", 20000, R(1.5), 100);
    scene_free(&s);
}

/* Over 2^18 primitives the build switches to bigger leaves (bvh.c
 * BVH_BIG): check that tree against brute force too, on a few rays. */
static void test_big(void)
{
    struct scene s;
    struct rng g = rng_make(SEED, RNG_STREAM_TEST, 6, 0);
    int i;
    scene_init(&s);
    for (i = 0; i < 270000; i++) {
        vec3 c = urand3(&g, -10, 10);
        add_tri3(&s, v3_madd(c, udir(&g), R(0.05)), v3_madd(c, udir(&g), R(0.05)),
                 v3_madd(c, udir(&g), R(0.05)));
    }
    check_against_brute(&s, "big (270k)", 300, 12, 100);
    scene_free(&s);
}

int main(void)
{
    struct scene s;
    double share;
    make_soup(&s, SEED, 1);
    check_against_brute(&s, "soup", 100000, 12, 40000);
    scene_free(&s);
    check_watertight(v3(0, 0, 0), 1, "cube sphere r=1");
    check_watertight(v3(1000, -300, R(77.7)), R(3.5), "cube sphere at 1e3");
    check_axis_rays();
    TEST_ASSERT(check_scaled(R(0.00000095367431640625), 1, 20000) == 1, "scale 2^-20");
    TEST_ASSERT(check_scaled(R(0.0078125), 1, 20000) == 1, "scale 2^-7");
    TEST_ASSERT(check_scaled(512, 1, 20000) == 1, "scale 2^9");
    TEST_ASSERT(check_scaled(1048576, 1, 20000) == 1, "scale 2^20");
    share = check_scaled(R(1e-3), 0, 100000);
    TEST_ASSERT(share >= 0.9999, "scale 1e-3: same prim on %.5f of the rays", share);
    share = check_scaled(R(1e4), 0, 100000);
    TEST_ASSERT(share >= 0.9999, "scale 1e4: same prim on %.5f of the rays", share);
    test_self_intersection();
    test_small_scenes();
    test_deep();
    test_big();
    return TEST_REPORT("bvh");
}
