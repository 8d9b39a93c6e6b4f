/* test_overlap.c -- faces that repeat or overlap an earlier face in its
 * plane: one warning, with the count and the first such face's file:line.
 *
 * Oracles: small meshes whose overlaps are counted by hand -- a quad
 * doubled with the other diagonal (both triangles of the copy overlap),
 * the same in a tilted plane (plane z = x/4 + y/2, exact in binary), a
 * quad laid over a 2 x 2 tessellation of itself, a reversed repeat, a copy
 * 1e-3 above (parallel, not coplanar: none); a closed cube beside a floor
 * of quads that meets it along an edge (none: shared edges and corners are
 * not overlaps).  The cost: on a 120 x 120 grid of quads in one plane the
 * check decides a bounded number of candidate pairs per triangle, where a
 * pairwise check would decide n^2 / 2.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "overlap.h"
#include "parse.h"
#include "test.h"

#define HEAD "camera 0 0 5  0 0 0  0 1 0  40\nmaterial w diffuse 0.5 0.5 0.5\nuse w\n"
#define QUAD "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
#define TILTED_N 400
#define TILTED "v 0 0 0\nv 1 0 0.25\nv 1 1 0.75\nv 0 1 0.5\n"

/* Load `text` as tests/faces/t.scene; the "repeated face" warning or NULL. */
static const struct err *load(struct scene *s, const char *text, int *n)
{
    struct err e;
    int r = parse_scene_string(text, "tests/faces/t.scene", s, &e);
    TEST_ASSERT(r == 0, "loads: %s:%d: %s", e.file, e.line, e.msg);
    return err_warning_find(&s->warnings, "repeated face", n);
}

/* One warning of `count` faces at file:line, overlapping the face at
 * `with` (file:line). */
static void want(const char *what, const char *text, int count, const char *file, int line,
                 const char *with)
{
    struct scene s;
    char msg[256];
    int n;
    const struct err *w = load(&s, text, &n);
    snprintf(msg, sizeof msg,
             "%d face%s or overlap%s an earlier face in the same plane (this one overlaps the "
             "face at %s)",
             count, count == 1 ? " repeats" : "s repeat", count == 1 ? "s" : "", with);
    TEST_ASSERT(w != NULL && n == 1, "%s: one warning", what);
    if (w) {
        TEST_ASSERT(strcmp(w->file, file) == 0 && w->line == line, "%s: at %s:%d, want %s:%d",
                    what, w->file, w->line, file, line);
        TEST_ASSERT(strncmp(w->msg, msg, strlen(msg)) == 0, "%s: \"%s\"\n  want \"%s...\"", what,
                    w->msg, msg);
    }
    scene_free(&s);
}

static void want_none(const char *what, const char *text)
{
    struct scene s;
    int n;
    const struct err *w = load(&s, text, &n);
    TEST_ASSERT(w == NULL, "%s: no warning, got \"%s\"", what, w ? w->msg : "");
    scene_free(&s);
}

static void test_meshes(void)
{
    want("other diagonal, from an obj", HEAD "include retriangulated.obj\n", 2,
         "tests/faces/retriangulated.obj", 9, "tests/faces/retriangulated.obj:8");
    want("other diagonal, tilted plane", HEAD TILTED "f 1 2 3 4\nf 2 3 4 1\n", 2,
         "tests/faces/t.scene", 9, "tests/faces/t.scene:8");
    want("a quad over its tessellation",
         HEAD QUAD "v 0.5 0 0\nv 1 0.5 0\nv 0.5 1 0\nv 0 0.5 0\nv 0.5 0.5 0\n"
              "f 1 2 3 4\nf 1 5 9 8\nf 5 2 6 9\nf 9 6 3 7\nf 8 9 7 4\n",
         8, "tests/faces/t.scene", 14, "tests/faces/t.scene:13");
    want("its tessellation, then the quad",
         HEAD QUAD "v 0.5 0 0\nv 1 0.5 0\nv 0.5 1 0\nv 0 0.5 0\nv 0.5 0.5 0\n"
              "f 1 5 9 8\nf 5 2 6 9\nf 9 6 3 7\nf 8 9 7 4\nf 1 2 3 4\n",
         2, "tests/faces/t.scene", 17, "tests/faces/t.scene:13");
    want("other diagonal, reversed", HEAD QUAD "f 1 2 3 4\nf 2 1 4 3\n", 2, "tests/faces/t.scene",
         9, "tests/faces/t.scene:8");
    want("reversed", HEAD QUAD "f 1 2 3\nf 1 3 2\n", 1, "tests/faces/t.scene", 9,
         "tests/faces/t.scene:8");
    want("other vertices, same places", HEAD QUAD QUAD "f 1 2 3\nf 1 3 4\nf 6 7 5\n", 1,
         "tests/faces/t.scene", 14, "tests/faces/t.scene:12");
    want_none("a quad", HEAD QUAD "f 1 2 3 4\n");
    want_none("parallel, 1e-3 apart",
              HEAD QUAD "v 0 0 0.001\nv 1 0 0.001\nv 1 1 0.001\nv 0 1 0.001\n"
                   "f 1 2 3 4\nf 6 7 8 5\n");
    want_none("cube beside a floor", HEAD "include clean.obj\n");
}

/* A uniform number in [-1, 1) from the generator state *h. */
static double rnd(unsigned *h)
{
    *h = *h * 1103515245u + 12345u;
    return (double)(*h >> 8 & 0xffff) / 32768 - 1;
}

/* A quad in a random tilted plane through a random point, both within
 * `scale` of the origin, its corners rounded to `real`; `shift` moves the
 * second quad (in-plane by `along` of its size, off-plane by `off` of the
 * scale).  Tris 0, 1 are the first quad along diagonal 0-2, tris 2, 3 the
 * second along 1-3.  `f` < 1: the quad f times as wide, near the corner
 * (1, 1, 1) scale, and a triangle at the far corner (tri 4). */
static void tilted(struct scene *s, unsigned *h, double scale, double along, double off, double f)
{
    double n[3], u[3], w[3], c[3], len, r = 0.5 * scale * f;
    int i, k, q;
    do {
        for (i = 0; i < 3; i++)
            n[i] = rnd(h);
        len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    } while (len < 0.5 || fabs(n[0]) < 0.2 * len || fabs(n[1]) < 0.2 * len ||
             fabs(n[2]) < 0.2 * len);
    for (i = 0; i < 3; i++) {
        n[i] /= len;
        c[i] = f < 1 ? scale * (0.8 + 0.1 * rnd(h)) : 0.5 * scale * rnd(h);
    }
    u[0] = n[1], u[1] = -n[0], u[2] = 0; /* in the plane: n x z, then n x u */
    len = sqrt(u[0] * u[0] + u[1] * u[1]);
    u[0] /= len, u[1] /= len;
    w[0] = n[1] * u[2] - n[2] * u[1], w[1] = n[2] * u[0] - n[0] * u[2];
    w[2] = n[0] * u[1] - n[1] * u[0];
    scene_init(s);
    for (q = 0; q < 2; q++)
        for (k = 0; k < 4; k++) {
            double a = (k == 1 || k == 2 ? 1 : -1) * r * (0.6 + 0.3 * rnd(h));
            double b = (k >= 2 ? 1 : -1) * r * (0.6 + 0.3 * rnd(h)), p[3];
            for (i = 0; i < 3; i++)
                p[i] = c[i] + a * u[i] + b * w[i] + q * (along * 2 * r * u[i] + off * scale * n[i]);
            scene_add_vert(s, v3((real)p[0], (real)p[1], (real)p[2]), NULL);
        }
    scene_add_tri(s, 0, 1, 2, 0, NULL);
    scene_add_tri(s, 0, 2, 3, 0, NULL);
    scene_add_tri(s, 5, 6, 7, 0, NULL);
    scene_add_tri(s, 5, 7, 4, 0, NULL);
    if (f < 1) {
        scene_add_vert(s, v3((real)-scale, (real)-scale, (real)-scale), NULL);
        scene_add_vert(s, v3((real)(-0.9 * scale), (real)-scale, (real)-scale), NULL);
        scene_add_vert(s, v3((real)-scale, (real)(-0.9 * scale), (real)-scale), NULL);
        scene_add_tri(s, 8, 9, 10, 0, NULL);
    }
}

/* Random tilted planes: the corners rounded to float leave the four not
 * quite coplanar, so the check must hold the plane within float
 * precision.  The same quad along both diagonals: 2 overlaps, every time
 * (TILTED_N planes per scale: enough that some straddle a boundary of the
 * plane grouping's cells), also for quads 1/64 of the scene wide far from
 * its centre (their float normals turn by about 2^-17, their planes'
 * offsets at the centre by about 2^-17 of the scene); the second quad
 * moved in the plane by 1.5 times its size (disjoint) or 1e-3 of the
 * scale off it (parallel): none. */
static void test_tilted(void)
{
    static const double scales[2] = {1, 1000};
    struct scene s;
    struct overlap_result r;
    struct err e;
    unsigned h = 2027;
    int k, i, found[4];
    for (k = 0; k < 2; k++) {
        found[0] = found[1] = found[2] = found[3] = 0;
        for (i = 0; i < TILTED_N; i++) {
            tilted(&s, &h, scales[k], 0, 0, 1.0 / 64);
            found[3] += overlap_find(&s, &r, &e) == 0 && r.count == 2 && r.first == 2;
            scene_free(&s);
            tilted(&s, &h, scales[k], 0, 0, 1);
            found[0] += overlap_find(&s, &r, &e) == 0 && r.count == 2 && r.first == 2 &&
                        r.exact == 0;
            scene_free(&s);
            tilted(&s, &h, scales[k], 1.5, 0, 1);
            found[1] += overlap_find(&s, &r, &e) == 0 && r.count > 0;
            scene_free(&s);
            tilted(&s, &h, scales[k], 0, 1e-3, 1);
            found[2] += overlap_find(&s, &r, &e) == 0 && r.count > 0;
            scene_free(&s);
        }
        TEST_ASSERT(found[0] == TILTED_N, "scale %g: %d of %d tilted quads found", scales[k],
                    found[0], TILTED_N);
        TEST_ASSERT(found[3] == TILTED_N, "scale %g: %d of %d small tilted quads found",
                    scales[k], found[3], TILTED_N);
        TEST_ASSERT(found[1] == 0, "scale %g: %d of %d disjoint ones", scales[k], found[1],
                    TILTED_N);
        TEST_ASSERT(found[2] == 0, "scale %g: %d of %d parallel ones", scales[k], found[2],
                    TILTED_N);
    }
}

/* The offset tolerance, 2^-18 of the largest coordinate (here 1): a face
 * over the triangle (0,0)-(1,0)-(0,1) in z = 0 at `dz` tolerances above
 * it, and, if `hb` > 0, a face elsewhere in the plane at hb, which moves
 * the scene's centre to hb / 2 (the plane keys are offsets from it). */
static int stacked(double dz, real hb)
{
    struct scene s;
    struct overlap_result r;
    struct err e;
    real t = (real)ldexp(1, -18);
    int i;
    scene_init(&s);
    for (i = 0; i < 2 + (hb > 0); i++) {
        real z = i == 0 ? 0 : i == 1 ? (real)dz * t : hb, x = i < 2 ? 0 : -1;
        scene_add_vert(&s, v3(x, x, z), NULL);
        scene_add_vert(&s, v3(x + (i < 2 ? 1 : R(0.5)), x, z), NULL);
        scene_add_vert(&s, v3(x, x + (i < 2 ? 1 : R(0.5)), z), NULL);
        scene_add_tri(&s, 3 * i, 3 * i + 1, 3 * i + 2, 0, NULL);
    }
    i = overlap_find(&s, &r, &e) == 0 ? r.count : -1;
    scene_free(&s);
    return i;
}

/* Half a tolerance apart: one plane, also when the two straddle a key
 * cell's boundary (cells 2^-12 wide: the bridge at 2^-12 + 2^-21 puts
 * the face in z = 0 at -0.5 - 2^-10 cells, the other at -0.5 + 2^-7 -
 * 2^-10); 3 tolerances (one key cell) and 1e-3 apart: not. */
static void test_tolerance(void)
{
    real hb = (real)(ldexp(1, -12) + ldexp(1, -21));
    TEST_ASSERT(stacked(0.5, 0) == 1, "half a tolerance apart: %d overlaps, want 1",
                stacked(0.5, 0));
    TEST_ASSERT(stacked(0.5, hb) == 1, "half a tolerance apart, in two key cells: %d, want 1",
                stacked(0.5, hb));
    TEST_ASSERT(stacked(3, 0) == 0, "3 tolerances apart: %d overlaps, want 0", stacked(3, 0));
    TEST_ASSERT(stacked(1e-3 / ldexp(1, -18), 0) == 0, "1e-3 apart: %d overlaps, want 0",
                stacked(1e-3 / ldexp(1, -18), 0));
}

/* n x n quads in the plane z = 0, their corners moved off the integers by
 * up to 0.3 (so the shared edges' projections round), and optionally one
 * quad again. */
static void grid(struct scene *s, int n, int again)
{
    unsigned h = 12345;
    int i, j;
    scene_init(s);
    for (j = 0; j <= n; j++)
        for (i = 0; i <= n; i++) {
            real dx = (real)((h = h * 1103515245u + 12345u) >> 8 & 0xffff) / 65536 * R(0.6);
            real dy = (real)((h = h * 1103515245u + 12345u) >> 8 & 0xffff) / 65536 * R(0.6);
            scene_add_vert(s, v3((real)i + dx + R(999.7), (real)j * R(1.1) + dy + R(99.7), 0), NULL);
        }
    for (j = 0; j < n; j++)
        for (i = 0; i < n; i++) {
            int a = j * (n + 1) + i;
            scene_add_tri(s, a, a + 1, a + n + 2, 0, NULL);
            scene_add_tri(s, a, a + n + 2, a + n + 1, 0, NULL);
        }
    if (again) /* quad (3, 5) with the other diagonal */
        for (i = 0; i < 2; i++) {
            int a = 5 * (n + 1) + 3;
            scene_add_tri(s, i ? a + 1 : a, i ? a + n + 2 : a + 1, i ? a + n + 1 : a + n + 1, 0,
                          NULL);
        }
}

/* A fan of n triangles about (0.5, 0.25) in the plane z = 0, radius 1;
 * `again`: a second fan over it, turned half a step (each of its n
 * triangles overlaps two of the first); `small`: a small triangle inside
 * the first one, near the centre, sharing no vertex (overlaps 1); `wide`:
 * before the fan, one triangle as wide as its first three (all 3 of them
 * overlap it). */
static void fan(struct scene *s, int n, int again, int small, int wide)
{
    int i, k;
    scene_init(s);
    if (wide)
        scene_add_tri(s, 0, 1, 4, 0, NULL);
    scene_add_vert(s, v3(R(0.5), R(0.25), 0), NULL);
    for (k = 0; k <= again; k++)
        for (i = 0; i < n; i++) {
            double a = 6.283185307179586 * (i + 0.5 * k) / n;
            scene_add_vert(s, v3((real)(0.5 + cos(a)), (real)(0.25 + sin(a)), 0), NULL);
        }
    for (k = 0; k <= again; k++)
        for (i = 0; i < n; i++)
            scene_add_tri(s, 0, 1 + k * n + i, 1 + k * n + (i + 1) % n, 0, NULL);
    if (small) {
        double a = 6.283185307179586 * 0.5 / n, r[3] = {0.01, 0.02, 0.02};
        double b[3] = {0.5 * a, 0.25 * a, 0.75 * a};
        for (i = 0; i < 3; i++)
            scene_add_vert(
                s, v3((real)(0.5 + r[i] * cos(b[i])), (real)(0.25 + r[i] * sin(b[i])), 0), NULL);
        scene_add_tri(s, s->nverts - 3, s->nverts - 2, s->nverts - 1, 0, NULL);
    }
}

/* The cost per triangle does not grow with the mesh: a grid of 4 times the
 * triangles decides at most 1.5 times as many pairs per triangle (a
 * pairwise check: 4 times). */
static void test_cost(void)
{
    struct scene s;
    struct overlap_result r;
    struct err e;
    double per[2];
    int k;
    for (k = 0; k < 2; k++) {
        grid(&s, 60 * (k + 1), 0);
        TEST_ASSERT(overlap_find(&s, &r, &e) == 0 && r.count == 0 && r.first == -1,
                    "grid of %d: %d overlaps, none wanted", s.ntris, r.count);
        per[k] = (double)r.tests / s.ntris;
        scene_free(&s);
    }
    TEST_ASSERT(per[1] <= 1.5 * per[0], "pairs decided per triangle: %g, then %g", per[0], per[1]);
    for (k = 0; k < 2; k++) {
        fan(&s, 500 << 2 * k, 0, 0, 0);
        TEST_ASSERT(overlap_find(&s, &r, &e) == 0 && r.count == 0 && r.first == -1,
                    "fan of %d: %d overlaps, none wanted", s.ntris, r.count);
        per[k] = (double)r.tests / s.ntris;
        scene_free(&s);
    }
    TEST_ASSERT(per[1] <= 1.5 * per[0], "fans: pairs decided per triangle: %g, then %g", per[0],
                per[1]);
    fan(&s, 500, 1, 1, 0);
    TEST_ASSERT(overlap_find(&s, &r, &e) == 0 && r.count == 501 && r.first == 500,
                "a fan over a fan, a small face: %d from %d, want 501 from 500", r.count, r.first);
    scene_free(&s);
    fan(&s, 500, 0, 0, 1);
    TEST_ASSERT(overlap_find(&s, &r, &e) == 0 && r.count == 3 && r.first == 1,
                "a wide face, then a fan: %d from %d, want 3 from 1", r.count, r.first);
    scene_free(&s);
    grid(&s, 120, 1);
    TEST_ASSERT(overlap_find(&s, &r, &e) == 0 && r.count == 2 && r.first == 2 * 120 * 120,
                "grid and a quad again: %d from %d", r.count, r.first);
    scene_free(&s);
}

int main(void)
{
    test_meshes();
    test_tilted();
    test_tolerance();
#ifndef OVERLAP_MESHES_ONLY
    test_cost();
#endif
    return TEST_REPORT("test_overlap");
}
