/* test_embree_mesh.c -- the meshes of the Embree comparison
 * (tools/bench/embree/mesh.c, docs/performance.md): the triangle and vertex
 * counts the docs quote, every sphere vertex on its sphere, every sphere a
 * closed surface with consistent winding (each directed edge meets its
 * reverse exactly once), and every front face pointing where mesh.h says.
 * The generator is compiled in here: the tool that uses it needs Embree,
 * this test does not. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "bench/embree/mesh.c"
#include "test.h"

static int cmp_u64(const void *a, const void *b)
{
    unsigned long long x = *(const unsigned long long *)a, y = *(const unsigned long long *)b;
    return x < y ? -1 : x > y;
}

/* Directed edges of triangles [t0, t1) whose reverse is missing or
 * repeated: 0 for a closed, consistently wound surface. */
static long open_edges(const struct scene *s, int t0, int t1)
{
    size_t n = (size_t)(t1 - t0) * 3, i, k = 0;
    unsigned long long *ed = malloc(n * sizeof *ed);
    long bad = 0;
    int t, j;
    if (!ed)
        return -1;
    for (t = t0; t < t1; t++)
        for (j = 0; j < 3; j++)
            ed[k++] = (unsigned long long)s->tris[t].v[j] << 32 | (unsigned)s->tris[t].v[(j + 1) % 3];
    qsort(ed, n, sizeof *ed, cmp_u64);
    for (i = 0; i < n; i++) {
        unsigned long long rev = (ed[i] & 0xffffffffULL) << 32 | ed[i] >> 32, *p;
        p = bsearch(&rev, ed, n, sizeof *ed, cmp_u64);
        bad += !p || (p > ed && p[-1] == rev) || (p + 1 < ed + n && p[1] == rev) || (i && ed[i - 1] == ed[i]);
    }
    free(ed);
    return bad;
}

/* Sphere b's triangles [t0, t1): vertices off the sphere by more than a
 * few float ulps of its size, and front faces not pointing outwards. */
static void check_ball(const struct scene *s, const struct emesh_ball *b, int t0, int t1, const char *what)
{
    long off = 0, inward = 0;
    int t, j;
    for (t = t0; t < t1; t++) {
        vec3 c = v3(0, 0, 0);
        for (j = 0; j < 3; j++) {
            vec3 p = s->verts[s->tris[t].v[j]];
            off += fabs((double)v3_len(v3_sub(p, b->centre)) - (double)b->radius) > 1e-5 * (double)b->radius;
            c = v3_add(c, p);
        }
        inward += v3_dot(scene_tri_normal(s, t), v3_sub(v3_scale(c, R(1.0) / 3), b->centre)) <= 0;
    }
    TEST_ASSERT(off == 0, "%s: %ld vertex uses off the sphere", what, off);
    TEST_ASSERT(inward == 0, "%s: %ld triangles face inwards", what, inward);
    TEST_ASSERT(open_edges(s, t0, t1) == 0, "%s: %ld edges not closed", what, open_edges(s, t0, t1));
}

/* Planar faces [0, nplanar): front towards `into` (a point of the room or
 * above the ground), except the light's, which faces straight down. */
static void check_planar(const struct scene *s, int nplanar, vec3 into, int light, const char *name)
{
    int t, bad = 0;
    for (t = 0; t < nplanar; t++) {
        const int *v = s->tris[t].v;
        vec3 c = v3_scale(v3_add(s->verts[v[0]], v3_add(s->verts[v[1]], s->verts[v[2]])), R(1.0) / 3);
        vec3 n = scene_tri_normal(s, t);
        if (t >= light)
            bad += !(n.y < R(-0.999999));
        else
            bad += v3_dot(n, v3_sub(into, c)) <= 0;
    }
    TEST_ASSERT(bad == 0, "%s: %d planar faces turned the wrong way", name, bad);
}

static void check_mesh(const char *name, int ntris, int nverts, int nplanar, vec3 into, int light)
{
    struct emesh_ball balls[EMESH_MAX_BALLS];
    struct scene s;
    struct err e;
    int n = emesh_balls(name, balls), i, t0 = nplanar;
    char what[64];
    scene_init(&s);
    err_clear(&e);
    TEST_ASSERT(emesh_make(name, &s, &e) == 0, "%s: %s", name, e.msg);
    TEST_ASSERT(s.ntris == ntris, "%s: %d triangles, docs say %d", name, s.ntris, ntris);
    TEST_ASSERT(s.nverts == nverts, "%s: %d vertices, docs say %d", name, s.nverts, nverts);
    TEST_ASSERT(s.has_camera && s.nspheres == 0, "%s: camera %d, %d analytic spheres", name, s.has_camera,
                s.nspheres);
    if (s.ntris != ntris) {
        scene_free(&s);
        return;
    }
    check_planar(&s, nplanar, into, light, name);
    for (i = 0; i < n; i++) {
        int t1 = t0 + (int)emesh_ball_ntris(balls[i].nu, balls[i].nv);
        /* every sphere of cornell; the first and last of the 64 alike ones */
        if (!strcmp(name, "cornell") || i == 0 || i == n - 1) {
            snprintf(what, sizeof what, "%s sphere %d", name, i);
            check_ball(&s, &balls[i], t0, t1, what);
        }
        t0 = t1;
    }
    TEST_ASSERT(t0 == ntris, "%s: spheres end at %d of %d triangles", name, t0, ntris);
    scene_free(&s);
}

int main(void)
{
    struct scene s;
    struct err e;
    TEST_ASSERT(emesh_ball_ntris(160, 64) == 20160, "%ld", emesh_ball_ntris(160, 64));
    TEST_ASSERT(emesh_ball_ntris(128, 64) == 16128, "%ld", emesh_ball_ntris(128, 64));
    /* docs/performance.md: cornell 40,332 triangles (20,188 vertices),
     * spheres 1,032,194 (516,228) */
    check_mesh("cornell", 40332, 20188, 12, v3(R(2.775), R(2.775), R(2.775)), 10);
    check_mesh("spheres", 1032194, 516228, 2, v3(0, 1, 0), 2);
    scene_init(&s);
    err_clear(&e);
    TEST_ASSERT(emesh_make("teapot", &s, &e) < 0 && e.msg[0], "an unknown mesh is refused");
    scene_free(&s);
    return TEST_REPORT("embree_mesh");
}
