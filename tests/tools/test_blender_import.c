/* test_blender_import.c -- the scene reader of tools/ports/blender_import.py
 * (tools/ports/mcpm_scene.py, plain python3) refuses what mcpm refuses, with
 * mcpm's own message, and reads what mcpm reads:
 *   - every tests/bad/ scene that needs no command-line option, and the
 *     hostile inputs below, each in one run of the reader: its line for
 *     the file is the error mcpm prints for it (mcpm runs each one here
 *     for the comparison), and for tests/bad/ also the file's expected
 *     message; no traceback;
 *   - the hostile inputs: 1e400, NaN in an OBJ vertex, Inf in an MTL
 *     colour, a two-index face in an OBJ, /dev/zero as the scene, an
 *     include of a symlink to /dev/zero, an mtllib of /dev/zero, a FIFO as
 *     the scene and as an include (refused unopened: the run is bounded by
 *     timeout(1), which would count as a failure), a directory, a sparse
 *     file of 1 GiB + 1 byte, a missing file, OBJ normal indices out of
 *     range (past the `vn` read so far, and a relative one), a `vn` of 2
 *     numbers;
 *   - every scene of scenes/ and tests/crosscheck/ is read (exit 0);
 *   - OBJ `vn`: the reader's scene normals and per-corner indices, and the
 *     importer's mesh data (smooth faces, corner normals; all flat under
 *     --shading-normals off);
 *   - blender_import.py itself, under plain python3: a bad scene exits 2
 *     with mcpm's message, a good one exits 2 saying it needs Blender's
 *     bpy, neither with a traceback, and no output file appears.
 * Without python3 (or MCPM_PYTHON, the interpreter to use) it prints
 * "# blender_import: skipped: ..." with an empty tally, which tests/run.sh
 * counts as a skip.  Run from the repository root; scratch files in
 * $MCPM_TMP/blender_import. */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "test.h"

#define MAX_CASES 128

static const char *py, *bin;
static char dir[600], limit[32];

struct bcase {
    char path[700];
    char expect[512]; /* tests/bad/'s expected substring, or "" */
};

static int run(const char *cmd)
{
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* A small file into dir/name. */
static void put(const char *name, const char *text)
{
    char path[800];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if ((f = fopen(path, "w")) != NULL) {
        fputs(text, f);
        fclose(f);
    }
}

/* Read a whole small file (NUL-terminated); "" if absent. */
static void slurp(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    size_t n = 0;
    if (f) {
        n = fread(buf, 1, cap - 1, f);
        fclose(f);
    }
    buf[n] = '\0';
}

static int by_path(const void *a, const void *b)
{
    return strcmp(((const struct bcase *)a)->path, ((const struct bcase *)b)->path);
}

/* The tests/bad/ scenes without an `# args:` line (those test options of
 * mcpm, not the reader), sorted; returns how many were added. */
static int bad_cases(struct bcase *c, int n)
{
    DIR *d = opendir("tests/bad");
    struct dirent *de;
    int n0 = n;
    if (!d)
        return 0;
    while ((de = readdir(d)) != NULL && n < MAX_CASES) {
        char head[1024], *nl, *sp;
        size_t len = strlen(de->d_name);
        if (len < 7 || strcmp(de->d_name + len - 6, ".scene") != 0)
            continue;
        snprintf(c[n].path, sizeof c[n].path, "tests/bad/%s", de->d_name);
        slurp(c[n].path, head, sizeof head);
        if (strncmp(head, "# expect: 2 ", 12) != 0 || !(nl = strchr(head, '\n')) ||
            strncmp(nl + 1, "# args:", 7) == 0)
            continue;
        *nl = '\0';
        sp = head + 12;
        snprintf(c[n].expect, sizeof c[n].expect, "%.500s", sp);
        n++;
    }
    closedir(d);
    qsort(c + n0, (size_t)(n - n0), sizeof *c, by_path);
    return n;
}

/* The hostile inputs, made in dir. */
static int hostile_cases(struct bcase *c, int n)
{
    static const char *const names[] = {"big.scene",  "objnan.scene", "mtlinf.scene",
                                        "face2.scene", "/dev/zero",   "incz.scene",
                                        "incm.scene", "fifo.scene",   "incf.scene",
                                        "dir.scene",  "huge.scene",   "missing.scene",
                                        "vnrange.scene", "vnneg.scene", "vnshort.scene"};
    char path[800];
    size_t k;
    FILE *f;
    put("big.scene", "v 1e400 0 0\n");
    put("objnan.scene", "include nan.obj\n");
    put("nan.obj", "v 0 0 0\nv nan 0 0\n");
    put("mtlinf.scene", "include inf.obj\n");
    put("inf.obj", "mtllib inf.mtl\n");
    put("inf.mtl", "newmtl a\nKd 1 inf 1\n");
    put("face2.scene", "include f2.obj\n");
    put("f2.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n");
    put("incz.scene", "include zero.obj\n");
    put("vnrange.scene", "include vnr.obj\n"); /* normal index past the vn read so far */
    put("vnr.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 1\nf 1//1 2//2 3//3\nvn 0 0 1\n");
    put("vnneg.scene", "include vnn.obj\n");
    put("vnn.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//-1 2//-2 3//-1\n");
    put("vnshort.scene", "include vns.obj\n");
    put("vns.obj", "v 0 0 0\nvn 0 1\n");
    put("incm.scene", "include m.obj\n");
    put("m.obj", "mtllib /dev/zero\n");
    put("incf.scene", "include fifo.scene\n");
    snprintf(path, sizeof path, "%s/zero.obj", dir);
    remove(path);
    TEST_ASSERT(symlink("/dev/zero", path) == 0, "symlink %s", path);
    snprintf(path, sizeof path, "%s/fifo.scene", dir);
    remove(path);
    TEST_ASSERT(mkfifo(path, 0600) == 0, "mkfifo %s", path);
    snprintf(path, sizeof path, "%s/dir.scene", dir);
    mkdir(path, 0700);
    snprintf(path, sizeof path, "%s/huge.scene", dir); /* sparse: 1 GiB + 1 byte */
    if ((f = fopen(path, "wb")) != NULL) {
        TEST_ASSERT(fseek(f, 1L << 30, SEEK_SET) == 0 && fputc('\n', f) == '\n', "sparse file");
        fclose(f);
    }
    for (k = 0; k < sizeof names / sizeof names[0] && n < MAX_CASES; k++, n++) {
        if (names[k][0] == '/')
            snprintf(c[n].path, sizeof c[n].path, "%s", names[k]);
        else
            snprintf(c[n].path, sizeof c[n].path, "%s/%s", dir, names[k]);
        c[n].expect[0] = '\0';
    }
    return n;
}

/* mcpm's message for a refused scene: the first line of its stderr that
 * is not a warning, without the "mcpm: " of unlocated errors. */
static int mcpm_message(const char *scene, char *msg, size_t cap)
{
    char cmd[4096], path[800], *buf = (char *)malloc(1 << 16), *line, *nl;
    int rc;
    snprintf(path, sizeof path, "%.700s/mcpm_err.txt", dir);
    snprintf(cmd, sizeof cmd, "%.200s%.700s --quiet --iterations 1 --size 8x8 -o %.700s/bi_out.pfm "
             "'%.700s' >/dev/null 2>%.800s", limit, bin, dir, scene, path);
    rc = run(cmd);
    msg[0] = '\0';
    if (!buf)
        return rc;
    slurp(path, buf, 1 << 16);
    for (line = buf; line && *line; line = nl ? nl + 1 : NULL) {
        nl = strchr(line, '\n');
        if (nl)
            *nl = '\0';
        if (!strstr(line, ": warning: ")) {
            snprintf(msg, cap, "%s", strncmp(line, "mcpm: ", 6) == 0 ? line + 6 : line);
            break;
        }
    }
    free(buf);
    return rc;
}

/* Run the reader over every case at once; out gets its stdout. */
static int read_all(const struct bcase *c, int n, char *out, size_t cap)
{
    size_t len = 0, size = 256 + (size_t)n * 710;
    char *cmd = (char *)malloc(size), path[800];
    int i, rc;
    if (!cmd)
        return -1;
    len += (size_t)snprintf(cmd, size, "%s%s tools/ports/mcpm_scene.py", limit, py);
    for (i = 0; i < n; i++)
        len += (size_t)snprintf(cmd + len, size - len, " '%s'", c[i].path);
    snprintf(path, sizeof path, "%s/reader.txt", dir);
    snprintf(cmd + len, size - len, " >%s 2>%s/reader_err.txt", path, dir);
    rc = run(cmd);
    free(cmd);
    slurp(path, out, cap);
    return rc;
}

/* The reader's line for case path: "PATH: error: MESSAGE" -> MESSAGE. */
static const char *reader_line(char *out, const char *path, char *line, size_t cap)
{
    char head[720];
    char *p = out;
    snprintf(head, sizeof head, "%s: ", path);
    while ((p = strstr(p, head)) != NULL && p != out && p[-1] != '\n')
        p++;
    line[0] = '\0';
    if (p) {
        size_t k = strcspn(p, "\n");
        snprintf(line, cap, "%.*s", (int)k, p);
    }
    return line;
}

static void test_refused(void)
{
    static struct bcase c[MAX_CASES];
    char *out = (char *)malloc(1 << 18), line[2048], msg[1024], want[2048];
    int n = hostile_cases(c, bad_cases(c, 0)), i, rc;
    if (!out)
        return;
    TEST_ASSERT(n > 40, "%d cases", n);
    rc = read_all(c, n, out, 1 << 18);
    TEST_ASSERT(rc == 2, "the reader over every refused case: exit %d, want 2", rc);
    TEST_ASSERT(!strstr(out, "Traceback"), "no traceback:\n%s", out);
    for (i = 0; i < n; i++) {
        int mrc = mcpm_message(c[i].path, msg, sizeof msg);
        snprintf(want, sizeof want, "%.1000s: error: %.1000s", c[i].path, msg);
        reader_line(out, c[i].path, line, sizeof line);
        TEST_ASSERT(mrc == 2 && msg[0], "%s: mcpm refuses it: exit %d, '%s'", c[i].path, mrc, msg);
        TEST_ASSERT(strcmp(line, want) == 0, "%s: the reader says\n    %s\n  mcpm says\n    %s",
                    c[i].path, line, want);
        TEST_ASSERT(!c[i].expect[0] || strstr(line, c[i].expect), "%s: lacks '%s': %s", c[i].path,
                    c[i].expect, line);
    }
    free(out);
}

/* Every shipped scene is read. */
static void test_accepted(void)
{
    static const char *const dirs[2] = {"scenes", "tests/crosscheck"};
    static struct bcase c[MAX_CASES];
    char *out = (char *)malloc(1 << 16), line[2048];
    int n = 0, i, k, rc;
    if (!out)
        return;
    for (k = 0; k < 2; k++) {
        DIR *d = opendir(dirs[k]);
        struct dirent *de;
        int n0 = n;
        while (d && (de = readdir(d)) != NULL && n < MAX_CASES) {
            size_t len = strlen(de->d_name);
            if (len > 6 && strcmp(de->d_name + len - 6, ".scene") == 0)
                snprintf(c[n++].path, sizeof c[0].path, "%s/%s", dirs[k], de->d_name);
        }
        if (d)
            closedir(d);
        qsort(c + n0, (size_t)(n - n0), sizeof *c, by_path);
    }
    rc = read_all(c, n, out, 1 << 16);
    TEST_ASSERT(n >= 8 && rc == 0, "the reader over %d shipped scenes: exit %d:\n%s", n, rc, out);
    for (i = 0; i < n; i++) {
        char want[800];
        snprintf(want, sizeof want, "%.700s: ok (", c[i].path);
        reader_line(out, c[i].path, line, sizeof line);
        TEST_ASSERT(strncmp(line, want, strlen(want)) == 0, "%s read: %s", c[i].path, line);
    }
    free(out);
}

/* The material lines of `mcpm --materials scene`, each as
 * "SCENE: material NAME KIND ..." (without the location and the use
 * comment), into out; how many. */
static int mcpm_materials(const char *scene, char *out, size_t cap)
{
    char cmd[2048], path[800], *buf = (char *)malloc(1 << 16), *line, *nl, *m, *c;
    size_t len = 0;
    int n = 0;
    out[0] = '\0';
    if (!buf)
        return 0;
    snprintf(path, sizeof path, "%.700s/materials.txt", dir);
    snprintf(cmd, sizeof cmd, "%.700s --materials '%.600s' >%.700s 2>/dev/null", bin, scene, path);
    run(cmd);
    slurp(path, buf, 1 << 16);
    for (line = buf; line && *line; line = nl ? nl + 1 : NULL) {
        if ((nl = strchr(line, '\n')) != NULL)
            *nl = '\0';
        if (line[0] == '#' || !(m = strstr(line, ": material ")) || m[-1] == ' ')
            continue;
        if ((c = strstr(m, "  # ")) != NULL)
            *c = '\0';
        len += (size_t)snprintf(out + len, cap - len, "%s: %s\n", scene, m + 2);
        n++;
    }
    free(buf);
    return n;
}

/* The reader maps MTL as src/mtl.c does: on the tests/mtl corpus and a
 * bare OBJ, its materials are mcpm's, kind and numbers (%g) alike. */
static void test_mtl_agrees(void)
{
    static const char *const scenes[] = {"tests/mtl/cases.scene", "tests/mtl/override.scene",
                                         "tests/mtl/many.scene", "tests/objscene/box.obj"};
    char *want = (char *)malloc(1 << 16), *got = (char *)malloc(1 << 16), cmd[2048], path[800];
    size_t k;
    if (!want || !got) {
        free(want);
        free(got);
        return;
    }
    snprintf(path, sizeof path, "%.700s/reader_materials.txt", dir);
    for (k = 0; k < sizeof scenes / sizeof scenes[0]; k++) {
        int n = mcpm_materials(scenes[k], want, 1 << 16), rc;
        snprintf(cmd, sizeof cmd, "%s%s tools/ports/mcpm_scene.py --materials '%s' >%s 2>/dev/null", limit,
                 py, scenes[k], path);
        rc = run(cmd);
        slurp(path, got, 1 << 16);
        TEST_ASSERT(n > 0 && rc == 0 && strcmp(got, want) == 0,
                    "%s: the reader's materials (exit %d)\n%s  mcpm's\n%s", scenes[k], rc, got,
                    want);
    }
    free(want);
    free(got);
}

/* --split-lights R is relative to the scene's size: a box of side 5.55
 * with a 1.3 x 1.05 lamp, and the same at 100 times the size.  Each of the
 * lamp's two triangles (|N| = 1.3 x 1.05 s^2, longest edge the quad's
 * diagonal d s) is cut into n^2 with n = ceil(cbrt(|N| d s / (R D))), D =
 * 5.55 sqrt(3) s the box's diagonal: n grows as s^(2/3), where an
 * absolute threshold R made it grow as s (16 M pieces at s = 100 for
 * R = 0.01, the millimetre-scale case that ran Blender out of memory);
 * every piece meets the criterion and their area is the lamp's. */
static void test_split(void)
{
    static const double scale[2] = {1, 100};
    char cmd[4096], path[800], out[512], text[1024], name[32];
    int k;
    for (k = 0; k < 2; k++) {
        double s = scale[k], w = 1.3 * s, h = 1.05 * s, d = sqrt(w * w + h * h);
        double big = 5.55 * s, D = big * sqrt(3.0), ratio = -1, area = -1;
        int n = (int)ceil(cbrt(w * h * d / (0.01 * D)) - 1e-9), count = -1;
        snprintf(text, sizeof text,
                 "camera %g %g %g  %g %g 0  0 1 0  40\nmaterial w diffuse 0.5 0.5 0.5\n"
                 "material lamp emissive 10 10 10\nuse w\nv 0 0 0\nv %g 0 0\nv %g %g 0\n"
                 "v 0 %g 0\nv 0 0 %g\nf 1 2 3 4\nf 1 5 2\nuse lamp\nv %g %g %g\nv %g %g %g\n"
                 "v %g %g %g\nv %g %g %g\nf 6 7 8 9\n",
                 big / 2, big / 2, -2 * big, big / 2, big / 2, big, big, big, big, big, 2.1 * s,
                 big - 0.01 * s, 2.1 * s, 2.1 * s + w, big - 0.01 * s, 2.1 * s, 2.1 * s + w,
                 big - 0.01 * s, 2.1 * s + h, 2.1 * s, big - 0.01 * s, 2.1 * s + h);
        snprintf(name, sizeof name, "split%d.scene", k);
        put(name, text);
        snprintf(path, sizeof path, "%.700s/split.txt", dir);
        snprintf(cmd, sizeof cmd,
                 "%s%s -c 'import sys; sys.path.insert(0, \"tools/ports\"); import blender_import as b; "
                 "import mcpm_scene as m; sc = m.read_scene(sys.argv[1]); t = b.split_lights(sc, "
                 "0.01)[\"lamp\"]; R = 0.01 * b.scene_size(sc); "
                 "c = lambda t: [t[2][(i + 1) %% 3] * t[1][(i + 2) %% 3] - t[2][(i + 2) %% 3] * "
                 "t[1][(i + 1) %% 3] for i in range(3)]; "
                 "e = lambda t: [[t[j][i] - t[0][i] for i in range(3)] for j in range(3)]; "
                 "N = lambda t: sum(x * x for x in c(e(t))) ** 0.5; "
                 "L = lambda t: max(sum((t[a][i] - t[b][i]) ** 2 for i in range(3)) ** 0.5 "
                 "for a, b in ((0, 1), (0, 2), (1, 2))); "
                 "print(len(t), max(N(u) * L(u) for u in t) / R, sum(N(u) for u in t) / 2)' "
                 "%s/split%d.scene >%s 2>&1",
                 limit, py, dir, k, path);
        run(cmd);
        slurp(path, out, sizeof out);
        sscanf(out, "%d %lf %lf", &count, &ratio, &area);
        TEST_ASSERT(count == 2 * n * n, "scale %g: lamp cut into %d, want 2 x %d^2 (%s)", s, count,
                    n, out);
        TEST_ASSERT(ratio > 0 && ratio <= 1 + 1e-9, "scale %g: every piece sampled by area "
                    "beyond R D: |N| L / (R D) up to %g", s, ratio);
        TEST_ASSERT(fabs(area - w * h) <= 1e-5 * w * h, "scale %g: area %g, the lamp's %g", s,
                    area, w * h);
    }
}

/* The reader reads OBJ `vn` as src/obj.c and src/lex.c do: a quad with
 * normals on three corners of four (f 1//1 2//2 3//3 4), a triangle with
 * negative (relative) normal indices, and a flat triangle; scene normals
 * are unit (vn 0 0 3 -> 0 0 1), per-corner indices follow the fan (1,2,3),
 * (1,3,4), a triangle with a corner without a normal shades flat
 * (None), and a second OBJ's normals follow the first's (its local vn 1
 * is scene normal 3).  The importer's mesh data asks for smooth faces with exactly
 * those corner normals, and flat ones (their geometric normal) under
 * --shading-normals off. */
static void test_normals(void)
{
    char cmd[4096], path[800], out[4096];
    put("vn.scene", "material lamp emissive 1 1 1\ninclude vn.obj\ninclude vn2.obj\n");
    put("vn2.obj", "v 0 0 1\nv 1 0 1\nv 0 1 1\nvn 0 0 1\nvn 0 1 0\nf 1//1 2//2 3//1\n");
    put("vn.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 3\nvn 1 0 1\nvn 0 1 1\n"
                  "f 1//1 2//2 3//3 4\nf 1//-3 2//-2 4//-1\nf 1 3 4\n");
    snprintf(path, sizeof path, "%.700s/normals.txt", dir);
    snprintf(cmd, sizeof cmd,
             "%s%s -c 'import sys; sys.path.insert(0, \"tools/ports\"); import blender_import as b; "
             "import mcpm_scene as m; sc = m.read_scene(sys.argv[1], need_light=False); "
             "r = lambda v: tuple(round(x, 6) for x in v); "
             "print(len(sc.normals), [r(n) for n in sc.normals]); "
             "print(sc.tri_vn[\"default\"]); "
             "d = b.mesh_data(sc.tris[\"default\"], sc.tri_vn[\"default\"], sc.normals); "
             "print(d[2], [r(n) for n in d[3]]); "
             "d = b.meshes(sc, b.parse_args([sys.argv[1], \"o.pfm\", \"4\", "
             "\"--shading-normals\", \"off\"]))[\"default\"]; "
             "print(d[2], [r(n) for n in d[3]])' %s/vn.scene >%s 2>&1",
             limit, py, dir, path);
    run(cmd);
    slurp(path, out, sizeof out);
    TEST_ASSERT(strstr(out, "5 [(0.0, 0.0, 1.0), (0.707107, 0.0, 0.707107), "
                            "(0.0, 0.707107, 0.707107), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0)]\n") != NULL,
                "scene normals: unit, in file order:\n%s", out);
    TEST_ASSERT(strstr(out, "\n[(0, 1, 2), None, (0, 1, 2), None, (3, 4, 3)]\n") != NULL,
                "per-corner normal indices of the five triangles:\n%s", out);
    TEST_ASSERT(strstr(out, "\n[True, False, True, False, True] [(0.0, 0.0, 1.0), (0.707107, 0.0, "
                            "0.707107), (0.0, 0.707107, 0.707107), (0.0, 0.0, 1.0), (0.0, 0.0, "
                            "1.0), (0.0, 0.0, 1.0), (0.0, 0.0, 1.0), (0.707107, 0.0, 0.707107), "
                            "(0.0, 0.707107, 0.707107), (0.0, 0.0, 1.0), (0.0, 0.0, 1.0), (0.0, "
                            "0.0, 1.0), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]\n") != NULL,
                "mesh data: smooth faces with the corner normals, flat ones their own:\n%s", out);
    TEST_ASSERT(strstr(out, "\n[False, False, False, False, False] [(0.0, 0.0, 1.0), (0.0, 0.0, 1.0)") !=
                    NULL, "mesh data under --shading-normals off: all flat:\n%s", out);
}

/* blender_import.py under plain python3: refused before bpy is needed. */
static void test_importer(void)
{
    char cmd[2400], errf[800], err[8192], outp[800];
    struct stat st;
    int rc;
    snprintf(errf, sizeof errf, "%s/importer_err.txt", dir);
    snprintf(outp, sizeof outp, "%s/bi_out.pfm", dir);
    remove(outp);
    snprintf(cmd, sizeof cmd, "%s%s tools/ports/blender_import.py tests/bad/number_nan.scene %s 4 "
             ">/dev/null 2>%s", limit, py, outp, errf);
    rc = run(cmd);
    slurp(errf, err, sizeof err);
    TEST_ASSERT(rc == 2 && strstr(err, "blender_import: tests/bad/number_nan.scene:2: number "
                                       "expected, got 'nan'") && !strstr(err, "Traceback"),
                "blender_import.py on a NaN: exit %d, stderr:\n%s", rc, err);
    snprintf(cmd, sizeof cmd, "%s -c 'import bpy' 2>/dev/null", py);
    if (run(cmd) == 0) {
        printf("# bpy is importable here: the without-Blender check is not run\n");
    } else {
        snprintf(cmd, sizeof cmd, "%s%s tools/ports/blender_import.py scenes/cornell.scene %s 4 "
                 ">/dev/null 2>%s", limit, py, outp, errf);
        rc = run(cmd);
        slurp(errf, err, sizeof err);
        TEST_ASSERT(rc == 2 && strstr(err, "bpy") && !strstr(err, "Traceback"),
                    "blender_import.py without Blender: exit %d, stderr:\n%s", rc, err);
    }
    TEST_ASSERT(stat(outp, &st) != 0, "no output file from the refused runs");
}

int main(void)
{
    const char *t = getenv("MCPM_TMP");
    char cmd[800];
    py = getenv("MCPM_PYTHON") ? getenv("MCPM_PYTHON") : "python3";
    bin = getenv("MCPM_BIN") ? getenv("MCPM_BIN") : "build/mcpm";
    snprintf(cmd, sizeof cmd, "command -v '%s' >/dev/null 2>&1", py);
    if (run(cmd) != 0) {
        printf("# blender_import: skipped: %s not found, so tools/ports/mcpm_scene.py is not tested\n",
               py);
        return TEST_REPORT("blender_import");
    }
    /* bounded, so a reader that blocks on a FIFO fails instead of hanging */
    snprintf(limit, sizeof limit, "%s",
             run("command -v timeout >/dev/null") == 0 ? "timeout 120 " : "");
    snprintf(dir, sizeof dir, "%s/blender_import", t ? t : "build/tmp");
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    if (run(cmd) != 0)
        printf("cannot make %s\n", dir);
    test_refused();
    test_accepted();
    test_mtl_agrees();
    test_split();
    test_normals();
    test_importer();
    snprintf(cmd, sizeof cmd, "%s/huge.scene", dir);
    remove(cmd);
    return TEST_REPORT("blender_import");
}
