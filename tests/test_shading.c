/* test_shading.c -- smooth shading from OBJ vn, for eye paths and photons
 * alike (docs/algorithm.md, "Shading normals"):
 *   - PT and the hybrid agree within noise in every region, image and
 *     caustic AOV, on a smooth-shaded coarse glass sphere (an octahedron
 *     with its radial vertex normals: they tilt up to 55 degrees from the
 *     faces) over a diffuse floor, and on a smooth lumpy diffuse mesh (a
 *     bunny-like blob, an icosahedron with area-weighted vertex normals
 *     as exporters write them) over a mirror, which lights it from below
 *     by caustic photons gathered on the smooth surface.  Without the
 *     photons' adjoint factor [Veach 1997, §5.3] the caustic through the
 *     glass is off by 5-10 %, |z| > 6 (tests/mutants/shading_no_adjoint.patch);
 *     with the gather dividing by the hitpoint's own |wi.ng| instead of
 *     the photon's (bsdf_shading_ratio) the blob was +65 %, |z| 6;
 *   - the faceted render (scene_drop_normals, --shading-normals off)
 *     differs from the smooth one far beyond the noise;
 *   - dropping the normals renders bit for bit what the same mesh without
 *     vn renders (the image mcpm made before it read vn), for pt, hybrid
 *     and sppm, and so does `mcpm --shading-normals off`.
 * Regions: a 4 x 4 grid; a region's mean over SEEDS renders of each
 * algorithm and its standard error from their spread; |z| of a difference
 * at most Z_MAX (Student's t with 2 SEEDS - 2 = 14 degrees of freedom
 * exceeds 5 with probability 2e-4, so the 64 region-comparisons of a run
 * raise a false alarm about once in 80 seed sets; this one is fixed).
 * The hybrid's kernel is a quarter of the default area: the smooth
 * sphere's caustic is 20 times brighter than the floor beside it, and the
 * default kernel's blur lifted that floor's region by 40 % (bias, not
 * noise: it shrinks with the radius).  argv[1] sets the first seed (how
 * the noise was measured).  MCPM_TEST_QUICK=1 (the sanitizer build) keeps
 * the bit-identity checks and skips the statistical renders. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io.h"
#include "obj.h"
#include "parse.h"
#include "render.h"
#include "test.h"

#define SEEDS 8
#define GRID 4
#define Z_MAX 5.0

static uint64_t seed0 = 1;
static int quick;

/* ---- the meshes ---------------------------------------------------------- */

/* The 12 vertices and 20 faces of the icosahedron, the 6 and 8 of the
 * octahedron (outward winding). */
static const double ico_v[12][3] = {{-1, 1.618034, 0}, {1, 1.618034, 0}, {-1, -1.618034, 0},
                                    {1, -1.618034, 0}, {0, -1, 1.618034}, {0, 1, 1.618034},
                                    {0, -1, -1.618034}, {0, 1, -1.618034}, {1.618034, 0, -1},
                                    {1.618034, 0, 1}, {-1.618034, 0, -1}, {-1.618034, 0, 1}};
static const int ico_f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
static const double oct_v[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
static const int oct_f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};

struct mesh {
    const double (*v)[3];
    const int (*f)[3];
    int nv, nf;
    int lumpy; /* 0: a sphere, radial vn; 1: the blob, area-weighted vn */
};

/* The radius of the lumpy mesh in direction d (unit): a blob. */
static double lump(const double *d)
{
    return 1 + 0.25 * sin(3 * d[0] + 1) * cos(2 * d[1]) + 0.15 * sin(4 * d[2]);
}

/* The mesh's positions p and vertex normals nv, radius r at c. */
static void mesh_points(const struct mesh *m, const double *c, double r, double (*p)[3],
                        double (*nv)[3])
{
    int i, j;
    for (i = 0; i < m->nv; i++) {
        double d[3], l = sqrt(m->v[i][0] * m->v[i][0] + m->v[i][1] * m->v[i][1] +
                              m->v[i][2] * m->v[i][2]);
        for (j = 0; j < 3; j++)
            d[j] = m->v[i][j] / l;
        for (j = 0; j < 3; j++) {
            p[i][j] = c[j] + r * (m->lumpy ? lump(d) : 1) * d[j];
            nv[i][j] = m->lumpy ? 0 : d[j];
        }
    }
    for (i = 0; m->lumpy && i < m->nf; i++) {
        const double *a = p[m->f[i][0]], *b = p[m->f[i][1]], *q = p[m->f[i][2]];
        double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double e2[3] = {q[0] - a[0], q[1] - a[1], q[2] - a[2]};
        double x[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                       e1[0] * e2[1] - e1[1] * e2[0]};
        for (j = 0; j < 9; j++)
            nv[m->f[i][j / 3]][j % 3] += x[j % 3];
    }
}

/* OBJ text of the mesh, radius r at c, material `mat`; vn = 0: no vn, no
 * //n (the same mesh, flat). */
static void mesh_obj(char *buf, size_t n, const struct mesh *m, const double *c, double r, int vn,
                     const char *mat)
{
    double p[12][3], nv[12][3];
    size_t k = 0;
    int i;
    memset(nv, 0, sizeof nv);
    mesh_points(m, c, r, p, nv);
    k += (size_t)snprintf(buf + k, n - k, "usemtl %s\n", mat);
    for (i = 0; i < m->nv; i++)
        k += (size_t)snprintf(buf + k, n - k, "v %.9g %.9g %.9g\n", p[i][0], p[i][1], p[i][2]);
    for (i = 0; vn && i < m->nv; i++)
        k += (size_t)snprintf(buf + k, n - k, "vn %.9g %.9g %.9g\n", nv[i][0], nv[i][1], nv[i][2]);
    for (i = 0; i < m->nf; i++) {
        const int *f = m->f[i];
        if (vn)
            k += (size_t)snprintf(buf + k, n - k, "f %d//%d %d//%d %d//%d\n", f[0] + 1, f[0] + 1,
                                  f[1] + 1, f[1] + 1, f[2] + 1, f[2] + 1);
        else
            k += (size_t)snprintf(buf + k, n - k, "f %d %d %d\n", f[0] + 1, f[1] + 1, f[2] + 1);
    }
}

/* A floor under a square lamp, seen from above and in front: a diffuse
 * floor under the glass sphere, a mirror under the blob (which so gets
 * the caustic L S D from below: the hybrid's photons, gathered on the
 * smooth blob). */
static const char *room_text =
    "size 24 24\ncamera 0 2.2 -2.4  0 0.35 0.1  0 1 0  42\n"
    "material w %s 0.7 0.7 0.7\nmaterial g glass 1.5\nmaterial b diffuse 0.8 0.8 0.8\n"
    "material l emissive 4 4 4\n"
    "use w\nv -3 0 -3\nv 3 0 -3\nv 3 0 3\nv -3 0 3\nf 1 4 3 2\n"
    "use l\nv -0.8 2.6 -0.3\nv 0.8 2.6 -0.3\nv 0.8 2.6 1.3\nv -0.8 2.6 1.3\nf 5 6 7 8\n";

/* The room with the glass sphere (what = 0) or the blob (1). */
static int load(struct scene *s, int what, int vn)
{
    static const double cg[3] = {0, 0.55, 0}, cb[3] = {0, 0.6, 0};
    static const struct mesh oct = {oct_v, oct_f, 6, 8, 0}, blob = {ico_v, ico_f, 12, 20, 1};
    char obj[4096], text[1024];
    struct err e;
    mesh_obj(obj, sizeof obj, what ? &blob : &oct, what ? cb : cg, what ? 0.42 : 0.5, vn,
             what ? "b" : "g");
    snprintf(text, sizeof text, room_text, what ? "mirror" : "diffuse");
    scene_init(s);
    if (parse_scene_string(text, "room.scene", s, &e) || obj_load_text(obj, "mesh.obj", s, &e)) {
        printf("load: %s:%d: %s\n", e.file, e.line, e.msg);
        return -1;
    }
    return 0;
}

/* ---- rendering ------------------------------------------------------------ */

struct shot {
    float *im, *aov; /* w*h*3 each; aov: the caustic AOV */
    int w, h;
};

static void shot_free(struct shot *sh)
{
    free(sh->im);
    free(sh->aov);
    sh->im = sh->aov = NULL;
}

static int render(const struct scene *s, enum render_algo a, int iters, uint64_t seed,
                  struct shot *out)
{
    struct render_opts o;
    struct render r;
    struct err e;
    int i, rc;
    size_t bytes = (size_t)s->width * (size_t)s->height * 3 * sizeof(float);
    render_opts_default(&o);
    o.algo = a;
    o.threads = 2;
    o.seed = seed;
    o.spp = a == RENDER_PT ? 8 : 1;
    o.photons_deposit = 4000;
    o.photons_emit = 20000;
    o.radius_scale = 1; /* a quarter of the default kernel: see the top */
    o.naov = a != RENDER_SPPM; /* SPPM's photons cannot be split by path */
    o.aov_expr[0] = "caustic";
    err_clear(&e);
    rc = render_init(&r, s, &o, &e);
    for (i = 0; rc == 0 && i < iters; i++)
        rc = render_iterate(&r, &e);
    out->w = r.w;
    out->h = r.h;
    out->im = rc == 0 ? malloc(bytes) : NULL;
    out->aov = rc == 0 ? malloc(bytes) : NULL;
    if (out->im && out->aov) {
        memcpy(out->im, r.image.rgb, bytes);
        memcpy(out->aov, o.naov ? r.aov_image[0].rgb : r.image.rgb, bytes);
    } else {
        printf("render: %s\n", e.msg);
        rc = -1;
    }
    render_free(&r);
    return rc;
}

/* Region means (GRID x GRID, channel-averaged) of SEEDS renders:
 * m[k] the mean over the seeds, v[k] the variance of that mean. */
struct regions {
    double m[GRID * GRID], v[GRID * GRID];
};

static void region_add(double *acc, const float *px, int w, int h)
{
    int x, y;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            const float *p = &px[3 * ((size_t)y * (size_t)w + (size_t)x)];
            acc[(y * GRID / h) * GRID + x * GRID / w] +=
                ((double)p[0] + (double)p[1] + (double)p[2]) / 3 / ((double)w * h / (GRID * GRID));
        }
}

/* Render SEEDS seeds; image regions into *im, caustic AOV regions into *ca. */
static int measure(const struct scene *s, enum render_algo a, int iters, struct regions *im,
                   struct regions *ca)
{
    double one[2][SEEDS][GRID * GRID];
    int k, j, rc = 0;
    memset(one, 0, sizeof one);
    for (k = 0; k < SEEDS && rc == 0; k++) {
        struct shot sh;
        rc = render(s, a, iters, seed0 + (uint64_t)k, &sh);
        if (rc == 0) {
            region_add(one[0][k], sh.im, sh.w, sh.h);
            region_add(one[1][k], sh.aov, sh.w, sh.h);
        }
        shot_free(&sh);
    }
    for (j = 0; j < GRID * GRID; j++) {
        struct regions *r[2] = {im, ca};
        int t;
        for (t = 0; t < 2; t++) {
            double m = 0, v = 0;
            for (k = 0; k < SEEDS; k++)
                m += one[t][k][j] / SEEDS;
            for (k = 0; k < SEEDS; k++)
                v += (one[t][k][j] - m) * (one[t][k][j] - m) / ((SEEDS - 1) * SEEDS);
            r[t]->m[j] = m;
            r[t]->v[j] = v;
        }
    }
    return rc;
}

/* The largest |z| over the regions of a and b (regions dark in both are
 * skipped: below 1e-3 of the brightest); prints the map. */
static double max_z(const char *what, const struct regions *a, const struct regions *b)
{
    double top = 0, zmax = 0;
    int j;
    for (j = 0; j < GRID * GRID; j++)
        top = a->m[j] > top ? a->m[j] : top;
    printf("  %s: z (relative difference) per region\n", what);
    for (j = 0; j < GRID * GRID; j++) {
        double se = sqrt(a->v[j] + b->v[j]), z = 0;
        if (a->m[j] > 1e-3 * top && se > 0)
            z = (b->m[j] - a->m[j]) / se;
        zmax = fabs(z) > zmax ? fabs(z) : zmax;
        printf("  %6.2f (%+6.3f)%s", z, a->m[j] > 0 ? b->m[j] / a->m[j] - 1 : 0,
               j % GRID == GRID - 1 ? "\n" : "");
    }
    return zmax;
}

/* ---- the tests -------------------------------------------------------------- */

static void test_glass_agrees(void)
{
    struct scene s;
    struct regions pt, pc, hy, hc, fl, fc;
    double z;
    if (quick || load(&s, 0, 1))
        return;
    TEST_ASSERT(measure(&s, RENDER_PT, 16, &pt, &pc) == 0, "glass: pt renders");
    TEST_ASSERT(measure(&s, RENDER_HYBRID, 16, &hy, &hc) == 0, "glass: hybrid renders");
    z = max_z("glass sphere, pt -> hybrid, image", &pt, &hy);
    TEST_ASSERT(z < Z_MAX, "glass sphere: pt and hybrid images differ: |z| %.2f", z);
    z = max_z("glass sphere, pt -> hybrid, caustic AOV", &pc, &hc);
    TEST_ASSERT(z < Z_MAX, "glass sphere: pt and hybrid caustics differ: |z| %.2f", z);
    scene_drop_normals(&s);
    TEST_ASSERT(measure(&s, RENDER_PT, 16, &fl, &fc) == 0, "glass: flat pt renders");
    z = max_z("glass sphere, smooth pt -> faceted pt, image", &pt, &fl);
    TEST_ASSERT(z > 2 * Z_MAX, "glass sphere: faceted and smooth renders alike: |z| %.2f", z);
    scene_free(&s);
}

static void test_blob_agrees(void)
{
    struct scene s;
    struct regions pt, pc, hy, hc;
    double z;
    if (quick || load(&s, 1, 1))
        return;
    TEST_ASSERT(measure(&s, RENDER_PT, 16, &pt, &pc) == 0, "blob: pt renders");
    TEST_ASSERT(measure(&s, RENDER_HYBRID, 16, &hy, &hc) == 0, "blob: hybrid renders");
    z = max_z("blob, pt -> hybrid, image", &pt, &hy);
    TEST_ASSERT(z < Z_MAX, "blob: pt and hybrid images differ: |z| %.2f", z);
    z = max_z("blob, pt -> hybrid, caustic AOV", &pc, &hc);
    TEST_ASSERT(z < Z_MAX, "blob: pt and hybrid caustics differ: |z| %.2f", z);
    scene_free(&s);
}

/* Dropping the normals renders exactly the mesh without vn. */
static void test_flat_identical(void)
{
    static const enum render_algo algos[3] = {RENDER_PT, RENDER_HYBRID, RENDER_SPPM};
    int what, a;
    for (what = 0; what < 2; what++)
        for (a = 0; a < 3; a++) {
            struct scene s, f;
            struct shot x = {NULL, NULL, 0, 0}, y = {NULL, NULL, 0, 0};
            size_t bytes;
            if (load(&s, what, 1) || load(&f, what, 0)) {
                TEST_ASSERT(0, "load");
                return;
            }
            TEST_ASSERT(scene_smooth_tris(&s) == (what ? 20 : 8) && scene_smooth_tris(&f) == 0,
                        "%d and %d smooth triangles", scene_smooth_tris(&s), scene_smooth_tris(&f));
            scene_drop_normals(&s);
            TEST_ASSERT(render(&s, algos[a], 2, 3, &x) == 0 && render(&f, algos[a], 2, 3, &y) == 0,
                        "renders");
            bytes = (size_t)x.w * (size_t)x.h * 3 * sizeof(float);
            TEST_ASSERT(x.im && y.im && memcmp(x.im, y.im, bytes) == 0,
                        "mesh %d, algo %d: normals dropped != no normals", what, a);
            shot_free(&x);
            shot_free(&y);
            scene_free(&s);
            scene_free(&f);
        }
}

/* Write text to dir/name; 0 on success. */
static int put(const char *dir, const char *name, const char *text)
{
    char path[1200];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "w");
    if (!f)
        return -1;
    fputs(text, f);
    return fclose(f);
}

/* Are dir/a and dir/b (not) the same bytes, as `same` says they must be? */
static void same_files(const char *dir, const char *a, const char *b, int same, const char *what)
{
    char pa[1200], pb[1200], *x = NULL, *y = NULL;
    size_t nx = 0, ny = 0;
    struct err e;
    snprintf(pa, sizeof pa, "%s/%s", dir, a);
    snprintf(pb, sizeof pb, "%s/%s", dir, b);
    io_read_file(pa, IO_READ_MAX, &x, &nx, &e);
    io_read_file(pb, IO_READ_MAX, &y, &ny, &e);
    TEST_ASSERT(x && y && (nx == ny && memcmp(x, y, nx) == 0) == same, "%s", what);
    free(x);
    free(y);
}

/* The CLI: --shading-normals off renders the file with vn as the file
 * without vn renders, byte for byte; on (the default) does not. */
static void test_cli_off(void)
{
    static const struct mesh oct = {oct_v, oct_f, 6, 8, 0};
    static const double c[3] = {0, 0.55, 0};
    const char *bin = getenv("MCPM_BIN"), *t = getenv("MCPM_TMP");
    char dir[1024], cmd[4096], obj[4096], room[1024];
    int k, st[3];
    if (!bin) { /* make test sets it; tools/mutants.sh builds no mcpm */
        printf("  MCPM_BIN not set: the CLI check skipped\n");
        return;
    }
    snprintf(dir, sizeof dir, "%s/shading", t ? t : "build/tmp");
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    snprintf(room, sizeof room, room_text, "diffuse");
    if (system(cmd) != 0 || put(dir, "room.txt", room)) {
        TEST_ASSERT(0, "cannot write to %s", dir);
        return;
    }
    for (k = 0; k < 2; k++) {
        char name[32], scene[1200];
        mesh_obj(obj, sizeof obj, &oct, c, 0.5, k == 0, "g");
        snprintf(name, sizeof name, "m%d.obj", k);
        snprintf(scene, sizeof scene, "%sinclude m%d.obj\n", room, k);
        put(dir, name, obj);
        snprintf(name, sizeof name, "s%d.scene", k);
        put(dir, name, scene);
    }
    for (k = 0; k < 3; k++) { /* r0: vn, off; r1: no vn; r2: vn, on */
        snprintf(cmd, sizeof cmd,
                 "d=$(pwd) && cd '%s' && \"%s%s\" --quiet --iterations 2 --size 16x16 %s -o r%d.pfm "
                 "s%d.scene",
                 dir, bin[0] == '/' ? "" : "$d/", bin,
                 k == 0 ? "--shading-normals off" : "", k, k == 1);
        st[k] = system(cmd);
    }
    TEST_ASSERT(st[0] == 0 && st[1] == 0 && st[2] == 0, "mcpm runs: %d %d %d", st[0], st[1], st[2]);
    same_files(dir, "r0.pfm", "r1.pfm", 1, "--shading-normals off: the file with vn renders as the one without");
    same_files(dir, "r0.pfm", "r2.pfm", 0, "--shading-normals on (the default): it does not");
}

int main(int argc, char **argv)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    quick = q && strcmp(q, "1") == 0;
    if (argc > 1)
        seed0 = strtoull(argv[1], NULL, 10);
    test_flat_identical();
    test_cli_off();
    test_glass_agrees();
    test_blob_agrees();
    return TEST_REPORT("shading");
}
