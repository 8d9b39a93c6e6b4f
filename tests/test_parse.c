/* test_parse.c -- the scene reader and the OBJ/MTL importer.
 *
 * Oracles: exact error strings for a table of malformed inputs (every
 * error class of docs/scene-format.md), hand-counted triangles and vertex
 * indices for faces, the documented MTL mapping, the shipped scenes
 * (parse, have camera/geometry/light, walls face into their rooms), and
 * seeded random mutations that must never crash and never yield a scene
 * that breaks the invariants of scene.h.
 */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "lex.h"
#include "obj.h"
#include "parse.h"
#include "rng.h"
#include "test.h"

static char tmpdir[400];

static void write_file(const char *name, const char *text, char *path, size_t n)
{
    FILE *f;
    snprintf(path, n, "%s/%s", tmpdir, name);
    f = fopen(path, "wb");
    TEST_ASSERT(f != NULL, "cannot write %s", path);
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* Parse `text` as "t.scene"; return the formatted error ("" on success). */
static const char *parse_msg(const char *text, struct scene *s, char *buf, size_t n)
{
    struct err e;
    buf[0] = '\0';
    if (parse_scene_string(text, "t.scene", s, &e) != 0)
        err_format(&e, buf, n);
    return buf;
}

/* Every promise of scene.h about a successfully parsed scene. */
static int scene_ok(const struct scene *s)
{
    int i, k;
    if (s->width < 1 || s->height < 1 || s->width > SCENE_MAX_RES || s->height > SCENE_MAX_RES)
        return 0;
    if (!s->has_camera || !(s->camera.fov_deg > 0 && s->camera.fov_deg < 180))
        return 0;
    for (i = 0; i < s->nverts; i++)
        if (!v3_isfinite(s->verts[i]))
            return 0;
    for (i = 0; i < s->ntris; i++) {
        for (k = 0; k < 3; k++)
            if (s->tris[i].v[k] < 0 || s->tris[i].v[k] >= s->nverts)
                return 0;
        if (s->tris[i].mat < 0 || s->tris[i].mat >= s->nmats || !(scene_tri_area(s, i) > 0))
            return 0;
    }
    for (i = 0; i < s->nspheres; i++)
        if (!(s->spheres[i].radius > 0) || !v3_isfinite(s->spheres[i].center) ||
            s->spheres[i].mat < 0 || s->spheres[i].mat >= s->nmats)
            return 0;
    for (i = 0; i < s->nmats; i++) {
        const struct scene_material *m = &s->mats[i];
        if (!(m->ior >= 1) || !v3_isfinite(m->emission) || m->emission.x < 0 ||
            m->emission.y < 0 || m->emission.z < 0 || !(m->color.x >= 0 && m->color.x <= 1) ||
            !(m->color.y >= 0 && m->color.y <= 1) || !(m->color.z >= 0 && m->color.z <= 1))
            return 0;
    }
    for (i = 0; i < s->npoints; i++)
        if (!(s->points[i].intensity.x >= 0 && s->points[i].intensity.y >= 0 &&
              s->points[i].intensity.z >= 0))
            return 0;
    return 1;
}

#define CAM "camera 0 0 5  0 0 0  0 1 0  40\n"
#define MAT "material m diffuse 0.5 0.5 0.5\nuse m\n"
#define TRI3 "v 0 0 0\nv 1 0 0\nv 0 1 0\n"

static const struct {
    const char *text, *want;
} bad[] = {
    {"spere 0 0 0 1\n", "t.scene:1: unknown directive 'spere'"},
    {MAT "sphere 0 0 0 -1\n", "t.scene:3: sphere radius must be > 0 (got -1)"},
    {MAT "sphere 0 0 0 0\n", "t.scene:3: sphere radius must be > 0 (got 0)"},
    {"sphere 0 0 0\n", "t.scene:1: 'sphere' takes 4 numbers, got 3"},
    {"sphere 0 0 0 1 2\n", "t.scene:1: 'sphere' takes 4 numbers, got 5"},
    {"sphere 0 0 0 1x\n", "t.scene:1: number expected, got '1x'"},
    {TRI3 MAT "f 1 2 7\n", "t.scene:6: face index 7 out of range (have 3 vertices)"},
    {TRI3 MAT "f 1 2 -4\n", "t.scene:6: face index -4 out of range (have 3 vertices)"},
    {TRI3 MAT "f 0 1 2\n", "t.scene:6: face index 0 is invalid (indices start at 1) in '0'"},
    {TRI3 MAT "f 1 2 3/1/2/3\n", "t.scene:6: face index expected, got '3/1/2/3'"},
    {TRI3 MAT "f 1 2 3/\n", "t.scene:6: face index expected, got '3/'"},
    {MAT "f 1 2 3\n", "t.scene:3: face index 1 out of range (have 0 vertices)"},
    {TRI3 MAT "f 1 2\n", "t.scene:6: 'f' needs at least 3 vertices, got 2"},
    {TRI3 "f 1 2 3\n", "t.scene:4: no material selected (use 'use NAME')"},
    {"sphere 0 0 0 1\n", "t.scene:1: no material selected (use 'use NAME')"},
    {"material glass glass 1.5\nuse glas\n", "t.scene:2: unknown material 'glas'"},
    {"material g glass 0.5\n", "t.scene:1: ior must be >= 1 (got 0.5)"},
    {"v nan 0 0\n", "t.scene:1: number expected, got 'nan'"},
    {"v 0 inf 0\n", "t.scene:1: number expected, got 'inf'"},
    {"v 0 0 0x10\n", "t.scene:1: number expected, got '0x10'"},
    {"v - 0 0\n", "t.scene:1: number expected, got '-'"},
    {"v 1e 0 0\n", "t.scene:1: number expected, got '1e'"},
    {"v 1e400 0 0\n", "t.scene:1: number out of range '1e400' (magnitude must be <= 1e15)"},
    {"v 2e15 0 0\n", "t.scene:1: number out of range '2e15' (magnitude must be <= 1e15)"},
    {"v 1 2\n", "t.scene:1: 'v' takes 3 or 4 numbers, got 2"},
    {"size 20000 20\n", "t.scene:1: image size 20000x20 exceeds 16384"},
    {"size 0 20\n", "t.scene:1: image size must be positive (got 0x20)"},
    {"size -5 20\n", "t.scene:1: image size must be positive (got -5x20)"},
    {"size 12.5 20\n", "t.scene:1: integer expected, got '12.5'"},
    {"size 512 512 512\n", "t.scene:1: 'size' takes 2 numbers, got 3"},
    {"size 99999999999 5\n", "t.scene:1: integer out of range '99999999999'"},
    {"size 10 10\nsize 10 10\n", "t.scene:2: size already defined"},
    {"material m diffuse 1.5 0 0\n", "t.scene:1: albedo must be in [0,1] (got 1.5)"},
    {"material m mirror 0 -0.1 0\n", "t.scene:1: reflectance must be in [0,1] (got -0.1)"},
    {"material m glass 1.5 1 2 1\n", "t.scene:1: tint must be in [0,1] (got 2)"},
    {"material m diffuse 1 1 1 emit 1 -1 1\n", "t.scene:1: emission must be >= 0 (got -1)"},
    {"material m emissive 1 1 -3\n", "t.scene:1: emission must be >= 0 (got -3)"},
    {"pointlight 0 0 0 1 -2 1\n", "t.scene:1: intensity must be >= 0 (got -2)"},
    {"pointlight 0 0 0 1 1\n", "t.scene:1: 'pointlight' takes 6 numbers, got 5"},
    {"camera 0 0 0  0 0 1  0 1 0  180\n", "t.scene:1: fov must be in (0, 180) (got 180)"},
    {"camera 0 0 0  0 0 1  0 1 0  0\n", "t.scene:1: fov must be in (0, 180) (got 0)"},
    {"camera 1 2 3  1 2 3  0 1 0  40\n", "t.scene:1: camera eye and look-at coincide"},
    {"camera 0 0 0  0 0 1  0 0 2  40\n", "t.scene:1: camera up is parallel to the view direction"},
    {"camera 0 0 0  0 0 1  0 0 0  40\n", "t.scene:1: camera up is parallel to the view direction"},
    {"camera 0 0 0  0 0 1  0 1 0\n", "t.scene:1: 'camera' takes 10 numbers, got 9"},
    {CAM CAM, "t.scene:2: camera already defined"},
    {"material m diffuse 1 1 1\nmaterial m mirror 1 1 1\n", "t.scene:2: material 'm' already defined"},
    {"material m plastic 1 1 1\n",
     "t.scene:1: unknown material kind 'plastic' (expected diffuse, mirror, glass or emissive)"},
    {"material m diffuse 1 1\n", "t.scene:1: 'diffuse' takes 3 numbers, got 2"},
    {"material m glass 1.5 1 1\n", "t.scene:1: 'glass' takes 1 or 4 numbers, got 3"},
    {"material m diffuse 1 1 1 twosided shiny\n", "t.scene:1: unknown material option 'shiny'"},
    {"material m diffuse 1 1 1 twosided twosided\n", "t.scene:1: 'twosided' given twice"},
    {"material m diffuse 1 1 1 emit 1 1\n", "t.scene:1: 'emit' takes 3 numbers, got 2"},
    {"material m emissive 1 1 1 emit 1 1 1\n", "t.scene:1: 'emit' given twice"},
    {"material m\n", "t.scene:1: 'material' needs a name and a kind"},
    {"material m234567890123456789012345678901234567890123456789012345678901234 diffuse 1 1 1\n",
     "t.scene:1: material name "
     "'m234567890123456789012345678901234567890123456789012345678901234' too long (max 63 "
     "characters)"},
    {"use\n", "t.scene:1: 'use' takes 1 name, got 0"},
    {"use a b\n", "t.scene:1: 'use' takes 1 name, got 2"},
    {"include a.obj b.obj\n", "t.scene:1: 'include' takes 1 file name, got 2"},
    {"include notes.txt\n", "t.scene:1: cannot include 'notes.txt' (expected a .obj or .scene file)"},
    {"v 1 2 3 # fine\n\n \t \n# comment\nbogus\n", "t.scene:5: unknown directive 'bogus'"},
    {"v 1 2 3\r\nbogus\r\n", "t.scene:2: unknown directive 'bogus'"},
    /* ranges hold for the number as written, not as rounded to real */
    {"material m diffuse 1.00000001 1 1\n", "t.scene:1: albedo must be in [0,1] (got 1.00000001)"},
    {"material m mirror 1 1 -1e-50\n", "t.scene:1: reflectance must be in [0,1] (got -1e-50)"},
    {"material m diffuse 1 1 1 emit 1 -1e-50 1\n", "t.scene:1: emission must be >= 0 (got -1e-50)"},
    {"pointlight 0 0 0 1 -1e-40 1\n", "t.scene:1: intensity must be >= 0 (got -1e-40)"},
    {"material g glass 0.99999999999\n", "t.scene:1: ior must be >= 1 (got 0.99999999999)"},
    {MAT "sphere 0 0 0 -1e-300\n", "t.scene:3: sphere radius must be > 0 (got -1e-300)"},
#ifdef MCPM_REAL_DOUBLE
    /* representable in double: the range holds, the scene goes on */
    {MAT "sphere 0 0 0 1e-300\n", "t.scene: scene is only 2e-300 units wide (at least 1e-09: products of three coordinates would underflow): scale the scene up"},
    {"camera 0 0 0  0 0 1  0 1 0  179.999999999\n", "t.scene: scene has no geometry"},
#else
    /* in range as written, out of it once rounded to float: said so */
    {MAT "sphere 0 0 0 1e-300\n", "t.scene:3: sphere radius 1e-300 rounds to 0 in float, which is not > 0"},
    {"camera 0 0 0  0 0 1  0 1 0  179.999999999\n",
     "t.scene:1: fov 179.999999999 rounds to 180 in float, which is not in (0, 180)"},
#endif
    /* the most negative 64- and 32-bit integers: out of range, no overflow */
    {TRI3 MAT "f 1 2 -9223372036854775808\n",
     "t.scene:6: face index -9223372036854775808 out of range (have 3 vertices)"},
    {TRI3 MAT "f 1 2 -2147483648\n", "t.scene:6: face index -2147483648 out of range (have 3 vertices)"},
    {TRI3 MAT "f 1 2 -9223372036854775809\n",
     "t.scene:6: face index -9223372036854775809 out of range (have 3 vertices)"},
    {TRI3 MAT "f 1 2 18446744073709551616\n",
     "t.scene:6: face index 18446744073709551616 out of range (have 3 vertices)"},
    {"size -2147483647 5\n", "t.scene:1: image size must be positive (got -2147483647x5)"},
    {"size -2147483648 5\n", "t.scene:1: integer out of range '-2147483648'"},
    {"size -2147483649 5\n", "t.scene:1: integer out of range '-2147483649'"},
    {"size 5 -9223372036854775808\n", "t.scene:1: integer out of range '-9223372036854775808'"},
    /* quoted tokens are bounded (64 bytes, cut before a UTF-8 character) */
    {"xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxy\n", "t.scene:1: unknown directive 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...'"},
    {"xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx\xc3\xa9\n", "t.scene:1: unknown directive 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...'"},
    {TRI3 MAT "f 1 2 -9999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999\n", "t.scene:6: face index -999999999999999999999999999999999999999999999999999999999999999... out of range (have 3 vertices)"},
    {"v 1 2 9999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999\n", "t.scene:1: number out of range '9999999999999999999999999999999999999999999999999999999999999999...' (magnitude must be <= 1e15)"},
    {"", "t.scene: scene has no geometry"},
    {CAM, "t.scene: scene has no geometry"},
    {CAM MAT "v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n", "t.scene: scene has no geometry"},
    {CAM "pointlight 0 1 0 1 1 1\n", "t.scene: scene has no geometry"},
};

static void test_error_table(void)
{
    char buf[1024];
    size_t i;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        struct scene s;
        parse_msg(bad[i].text, &s, buf, sizeof buf);
        TEST_ASSERT(strcmp(buf, bad[i].want) == 0, "row %d: got \"%s\", want \"%s\"", (int)i, buf,
                    bad[i].want);
        scene_free(&s);
    }
}

static void test_long_lines(void)
{
    char *t = (char *)malloc(LEX_LINE_MAX + 64), buf[1024];
    struct scene s;
    memset(t, 'x', LEX_LINE_MAX + 1);
    t[LEX_LINE_MAX + 1] = '\0';
    parse_msg(t, &s, buf, sizeof buf);
    TEST_ASSERT(strcmp(buf, "t.scene:1: line too long (more than 4096 characters)") == 0, "%s", buf);
    scene_free(&s);
    /* exactly LEX_LINE_MAX characters (a comment), CRLF: accepted */
    t[0] = '#';
    strcpy(t + LEX_LINE_MAX, "\r\nbogus\n");
    parse_msg(t, &s, buf, sizeof buf);
    TEST_ASSERT(strcmp(buf, "t.scene:2: unknown directive 'bogus'") == 0, "%s", buf);
    scene_free(&s);
    free(t);
}

/* Errors that need files: include cycles, missing files, errors inside
 * included and imported files (reported at their own file and line). */
static void test_file_errors(void)
{
    char pa[600], pb[600], pc[600], want[4096], buf[4096], text[700];
    struct scene s;
    struct err e;
    write_file("cyc_a.scene", "include cyc_b.scene\n", pa, sizeof pa);
    write_file("cyc_b.scene", "# b\ninclude cyc_a.scene\n", pb, sizeof pb);
    TEST_ASSERT(parse_scene_file(pa, &s, &e) != 0, "cycle accepted");
    err_format(&e, buf, sizeof buf);
    snprintf(want, sizeof want, "%s:2: include cycle: %s -> %s -> %s", pb, pa, pb, pa);
    TEST_ASSERT(strcmp(buf, want) == 0, "got \"%s\", want \"%s\"", buf, want);
    scene_free(&s);
    /* the same file under another spelling is still the same file */
    write_file("cyc_c.scene", "include ./cyc_c.scene\n", pc, sizeof pc);
    TEST_ASSERT(parse_scene_file(pc, &s, &e) != 0, "self include accepted");
    err_format(&e, buf, sizeof buf);
    snprintf(want, sizeof want, "%s:1: include cycle: %s -> %s/./cyc_c.scene", pc, pc, tmpdir);
#ifdef MCPM_ISO
    /* ISO C cannot tell two names of one file apart (io_file_id): the
     * include depth limit stops the loop instead */
    TEST_ASSERT(strstr(buf, "includes nested deeper than") != NULL, "got \"%s\"", buf);
#else
    TEST_ASSERT(strcmp(buf, want) == 0, "got \"%s\", want \"%s\"", buf, want);
#endif
    scene_free(&s);

    snprintf(pa, sizeof pa, "%s/no_such.scene", tmpdir);
    TEST_ASSERT(parse_scene_file(pa, &s, &e) != 0, "missing file accepted");
    err_format(&e, buf, sizeof buf);
    snprintf(want, sizeof want, "cannot open '%s': No such file or directory", pa);
    TEST_ASSERT(strcmp(buf, want) == 0, "got \"%s\"", buf);
    scene_free(&s);

    write_file("inc_missing.scene", CAM "\ninclude missing.obj\n", pa, sizeof pa);
    TEST_ASSERT(parse_scene_file(pa, &s, &e) != 0, "missing include accepted");
    err_format(&e, buf, sizeof buf);
    snprintf(want, sizeof want, "%s:3: cannot open '%s/missing.obj': No such file or directory", pa,
             tmpdir);
    TEST_ASSERT(strcmp(buf, want) == 0, "got \"%s\"", buf);
    scene_free(&s);

    write_file("inner_bad.scene", "\n\nspere 1\n", pa, sizeof pa);
    snprintf(text, sizeof text, "include %s\n", pa);
    parse_msg(text, &s, buf, sizeof buf);
    snprintf(want, sizeof want, "%s:3: unknown directive 'spere'", pa);
    TEST_ASSERT(strcmp(buf, want) == 0, "got \"%s\"", buf);
    scene_free(&s);

    {
        static const char nul[] = "v 0 0 0\nv\0 1 1 1\n";
        FILE *f;
        snprintf(pa, sizeof pa, "%s/nul.scene", tmpdir);
        f = fopen(pa, "wb");
        if (f) {
            fwrite(nul, 1, sizeof nul - 1, f);
            fclose(f);
        }
        TEST_ASSERT(parse_scene_file(pa, &s, &e) != 0, "nul byte accepted");
        err_format(&e, buf, sizeof buf);
        snprintf(want, sizeof want, "%s:2: nul byte in file", pa);
        TEST_ASSERT(strcmp(buf, want) == 0, "got \"%s\"", buf);
        scene_free(&s);
    }
}

/* obj text, mtl text (or NULL), "obj"/"mtl" for the file at fault, the
 * expected "LINE: message" tail.  The mtl is written as x.mtl. */
static const struct {
    const char *obj, *mtl, *where, *want;
} bad_obj[] = {
    {"v 0 0 0\nf 1 2 3\n", NULL, "obj", "2: face index 2 out of range (have 1 vertices)"},
    {"v 0 0 0\nvt 0 0\nf 1/2 1/1 1/1\n", NULL, "obj",
     "3: texture index 2 out of range (have 1 texture coordinates)"},
    {"v 0 0 0\nvn 0 0 1\nf 1//1 1//-2 1//1\n", NULL, "obj",
     "3: normal index -2 out of range (have 1 normals)"},
    {"curv 0 1 1 2\n", NULL, "obj", "1: unsupported obj statement 'curv'"},
    {"v 1 2\n", NULL, "obj", "1: 'v' takes 3, 4 or 6 numbers, got 2"},
    {"v 1 2 3 4 5\n", NULL, "obj", "1: 'v' takes 3, 4 or 6 numbers, got 5"},
    {"vn 1 2\n", NULL, "obj", "1: 'vn' takes 3 numbers, got 2"},
    {"v 0 0 0\nf 1 1\n", NULL, "obj", "2: 'f' needs at least 3 vertices, got 2"},
    {"mtllib\n", NULL, "obj", "1: 'mtllib' needs at least 1 file name"},
    {"mtllib x.mtl\n", "Kd 1 1 1\n", "mtl", "1: 'Kd' before 'newmtl'"},
    {"mtllib x.mtl\n", "newmtl a\nKe 1 -1 0\n", "mtl", "2: 'Ke' must be >= 0 (got -1)"},
    {"mtllib x.mtl\n", "newmtl a\nKe 1 -1e-50 0\n", "mtl", "2: 'Ke' must be >= 0 (got -1e-50)"},
    /* a file that is no MTL: the start of its first word, not its first line */
    {"mtllib x.mtl\n", "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx_and_more_of_a_long_first_line\nmore\n", "mtl", "1: 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...' before 'newmtl'"},
    {"v 0 0 0\nvn 0 0 1\nf 1//1 1//1 1//-9223372036854775808\n", NULL, "obj",
     "3: normal index -9223372036854775808 out of range (have 1 normals)"},
    {"v 0 0 0\nvt 0 0\nf 1/1 1/-9223372036854775808 1/1\n", NULL, "obj",
     "3: texture index -9223372036854775808 out of range (have 1 texture coordinates)"},
    {"mtllib x.mtl\n", "newmtl a\nKd 1 1\n", "mtl", "2: 'Kd' takes 1 or 3 numbers, got 2"},
    {"mtllib x.mtl\n", "newmtl a\nNi\n", "mtl", "2: 'Ni' takes 1 number, got 0"},
    {"mtllib x.mtl\n", "newmtl a\nd nan\n", "mtl", "2: number expected, got 'nan'"},
    {"mtllib x.mtl\n", "newmtl\n", "mtl", "1: 'newmtl' takes 1 name, got 0"},
    {"mtllib x.mtl\n", "newmtl a\nKd 1 1 1\nnewmtl a\nKd 0 0 0\n", "mtl",
     "3: material 'a' already defined"},
};

static void test_obj_errors(void)
{
    size_t i;
    char po[600], pm[600], want[4096], buf[4096], text[800];
    for (i = 0; i < sizeof bad_obj / sizeof bad_obj[0]; i++) {
        struct scene s;
        write_file("x.obj", bad_obj[i].obj, po, sizeof po);
        if (bad_obj[i].mtl)
            write_file("x.mtl", bad_obj[i].mtl, pm, sizeof pm);
        else
            snprintf(pm, sizeof pm, "%s/x.mtl", tmpdir);
        snprintf(text, sizeof text, "material m diffuse 1 1 1\ninclude %s\n", po);
        parse_msg(text, &s, buf, sizeof buf);
        snprintf(want, sizeof want, "%s:%s", bad_obj[i].where[0] == 'o' ? po : pm, bad_obj[i].want);
        TEST_ASSERT(strcmp(buf, want) == 0, "obj row %d: got \"%s\", want \"%s\"", (int)i, buf, want);
        scene_free(&s);
    }
    {
        struct scene s;
        write_file("x.obj", "mtllib gone.mtl\n", po, sizeof po);
        snprintf(text, sizeof text, "include %s\n", po);
        parse_msg(text, &s, buf, sizeof buf);
        snprintf(want, sizeof want, "%s:1: cannot open '%s/gone.mtl': No such file or directory", po,
                 tmpdir);
        TEST_ASSERT(strcmp(buf, want) == 0, "got \"%s\"", buf);
        scene_free(&s);
    }
}

static int tri_is(const struct scene *s, int t, int a, int b, int c)
{
    return t < s->ntris && s->tris[t].v[0] == a && s->tris[t].v[1] == b && s->tris[t].v[2] == c;
}

static void test_faces(void)
{
    char buf[512];
    struct scene s;
    parse_msg(CAM MAT "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -0.5 0.5 0\n"
                      "f -5 -4 -3 -2 -1\n"     /* pentagon: 3 fan triangles */
                      "f 1/1 2/2 3/3\n"        /* i/t */
                      "f 1//1 2//2 -1//-1\n"   /* i//n */
                      "f 1/1/1 2/2/2 3/3/3\n"  /* i/t/n */
                      "f 1 1 2\n"              /* zero area: dropped */
                      "f 1 2 +4\n",
              &s, buf, sizeof buf);
    TEST_ASSERT(buf[0] == '\0', "%s", buf);
    TEST_ASSERT(s.ntris == 7, "ntris %d, want 7", s.ntris);
    TEST_ASSERT(tri_is(&s, 0, 0, 1, 2) && tri_is(&s, 1, 0, 2, 3) && tri_is(&s, 2, 0, 3, 4),
                "pentagon fan / negative indices");
    TEST_ASSERT(tri_is(&s, 3, 0, 1, 2) && tri_is(&s, 4, 0, 1, 4) && tri_is(&s, 5, 0, 1, 2),
                "slash forms");
    TEST_ASSERT(tri_is(&s, 6, 0, 1, 3), "after the dropped triangle");
    TEST_ASSERT(scene_ok(&s), "invariants");
    scene_free(&s);
}

static const struct scene_material *mat(const struct scene *s, const char *name)
{
    int i = scene_find_material(s, name);
    TEST_ASSERT(i >= 0, "material '%s' missing", name);
    return i >= 0 ? &s->mats[i] : &s->mats[0];
}

static int vec_is(vec3 a, double x, double y, double z)
{
    return fabs((double)a.x - x) < 1e-6 && fabs((double)a.y - y) < 1e-6 && fabs((double)a.z - z) < 1e-6;
}

static void test_materials(void)
{
    char buf[512];
    struct scene s;
    const struct scene_material *m;
    parse_msg(CAM "material d diffuse 0.1 0.2 0.3 emit 4 5 6 twosided\n"
                  "material mi mirror 0.9 0.8 0.7\n"
                  "material g glass 1.33\n"
                  "material gt glass 1.7 0.5 0.6 0.7 twosided emit 0 0 1\n"
                  "material e emissive 17 12 4\n"
                  "use e\tsphere 0 0 0 1\n"
                  "\t use g # tabs, comments\r\n"
                  "sphere 0 3 0 0.5#c\r\n",
              &s, buf, sizeof buf);
    TEST_ASSERT(strcmp(buf, "t.scene:7: 'use' takes 1 name, got 6") == 0, "%s", buf);
    scene_free(&s);
    parse_msg(CAM "material d diffuse 0.1 0.2 0.3 emit 4 5 6 twosided\n"
                  "material mi mirror 0.9 0.8 0.7\n"
                  "material g glass 1.33\n"
                  "material gt glass 1.7 0.5 0.6 0.7 twosided emit 0 0 1\n"
                  "material e emissive 17 12 4\n"
                  "use e\nsphere 0 0 0 1\n"
                  "\t use g # tabs, comments\r\n"
                  "sphere 0 3 0 0.5#c\r\n",
              &s, buf, sizeof buf);
    TEST_ASSERT(buf[0] == '\0', "%s", buf);
    TEST_ASSERT(s.nmats == 5 && s.nspheres == 2, "counts %d %d", s.nmats, s.nspheres);
    m = mat(&s, "d");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && vec_is(m->color, 0.1, 0.2, 0.3) &&
                    vec_is(m->emission, 4, 5, 6) && m->two_sided,
                "diffuse");
    m = mat(&s, "mi");
    TEST_ASSERT(m->kind == MAT_MIRROR && vec_is(m->color, 0.9, 0.8, 0.7) && v3_is_zero(m->emission) &&
                    !m->two_sided,
                "mirror");
    m = mat(&s, "g");
    TEST_ASSERT(m->kind == MAT_GLASS && vec_is(m->color, 1, 1, 1), "glass, default tint");
    TEST_NEAR(m->ior, 1.33, 1e-6, "glass ior");
    m = mat(&s, "gt");
    TEST_ASSERT(m->kind == MAT_GLASS && vec_is(m->color, 0.5, 0.6, 0.7) && vec_is(m->emission, 0, 0, 1) &&
                    m->two_sided,
                "tinted glass");
    m = mat(&s, "e");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && vec_is(m->color, 0, 0, 0) && vec_is(m->emission, 17, 12, 4),
                "emissive");
    TEST_ASSERT(s.nspheres == 2 && s.spheres[1].mat == scene_find_material(&s, "g") &&
                    s.spheres[1].radius == R(0.5),
                "sphere after CRLF + comment");
    TEST_ASSERT(s.width == 256 && s.height == 256, "default size");
    TEST_ASSERT(scene_ok(&s), "invariants");
    scene_free(&s);
}

/* The MTL mapping table, one row per material. */
static void test_mtl_mapping(void)
{
    char po[600], pm[600], text[1400], buf[1024];
    struct scene s;
    const struct scene_material *m;
    write_file("map.mtl",
               "newmtl over\nKd 1.5 0.5 -1\n"              /* clamped */
               "newmtl glow\nKd 0.5 0.5 0.5\nKe 3 2 1\n"   /* emitting diffuse */
               "newmtl tr\nKd 1 1 1\nTr 0.5\n"             /* glass by Tr */
               "newmtl ill3\nKd 1 1 1\nKs 0.4 0.4 0.4\nd 0.5\nillum 3\n" /* Kd dominant: diffuse */
               "newmtl ill7\nKd 0 0 0\nKs 0.5 0.5 0.5\nNi 2.0\nillum 7\n"
               "newmtl ill6\nillum 6\nTf 0.25\n"           /* Ni absent -> 1.5, sqrt(Tf) */
               "newmtl ks\nKs 0.3 0.4 0.5\n"               /* Ks only -> mirror */
               "newmtl ks4\nKs 0.3 0.4 0.5\nNi 1\nillum 4\n" /* glass, Ni 1 kept */
               "newmtl empty\n",
               pm, sizeof pm);
    write_file("map.obj",
               "# faces before usemtl use `default`\nmtllib map.mtl map.mtl\n"
               "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nusemtl glow\nf 3 2 1\n",
               po, sizeof po);
    snprintf(text, sizeof text,
             CAM "v 9 9 9\ninclude %s\ninclude %s\nv 8 8 8\nv 7 7 8\nv 8 7 7\n" MAT "f 1 2 3\n", po, po);
    parse_msg(text, &s, buf, sizeof buf);
    TEST_ASSERT(buf[0] == '\0', "%s", buf);
    TEST_ASSERT(s.nmats == 11, "nmats %d, want 9 + default + m", s.nmats);
    m = mat(&s, "over");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && vec_is(m->color, 1, 0.5, 0), "Kd clamped");
    m = mat(&s, "glow");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && vec_is(m->color, 0.5, 0.5, 0.5) && vec_is(m->emission, 3, 2, 1),
                "Ke");
    m = mat(&s, "tr");
    TEST_ASSERT(m->kind == MAT_GLASS && m->ior == R(1.5) && vec_is(m->color, 1, 1, 1), "Tr > 0");
    m = mat(&s, "ill3");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && vec_is(m->color, 1, 1, 1), "illum 3, Kd > Ks, d ignored");
    m = mat(&s, "ill7");
    TEST_ASSERT(m->kind == MAT_GLASS && m->ior == R(2.0), "illum 7, Ni");
    m = mat(&s, "ill6");
    TEST_ASSERT(m->kind == MAT_GLASS && m->ior == R(1.5) && vec_is(m->color, 0.5, 0.5, 0.5), "illum 6, Tf");
    m = mat(&s, "ks");
    TEST_ASSERT(m->kind == MAT_MIRROR && vec_is(m->color, 0.3, 0.4, 0.5), "Ks only");
    m = mat(&s, "ks4");
    TEST_ASSERT(m->kind == MAT_GLASS && m->ior == R(1.0), "illum 4 beats Ks-only, Ni 1 kept");
    m = mat(&s, "empty");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && vec_is(m->color, 0, 0, 0) && v3_is_zero(m->emission), "empty");
    m = mat(&s, "default");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && vec_is(m->color, 0.8, 0.8, 0.8), "default material");
    /* two imports x 2 faces, then the scene's own face over ITS vertices
     * 1..3 = scene verts 0, 7, 8 (the obj imports took 1..6). */
    TEST_ASSERT(s.ntris == 5, "ntris %d", s.ntris);
    TEST_ASSERT(tri_is(&s, 0, 1, 2, 3) && tri_is(&s, 1, 3, 2, 1) && tri_is(&s, 2, 4, 5, 6),
                "obj indices are the obj's own");
    TEST_ASSERT(tri_is(&s, 4, 0, 7, 8), "scene indices skip the imported vertices");
    TEST_ASSERT(s.tris[0].mat == s.tris[2].mat && s.tris[0].mat == scene_find_material(&s, "default"),
                "default created once");
    TEST_ASSERT(scene_ok(&s), "invariants");
    scene_free(&s);
}

static void test_objdemo(void)
{
    struct scene s;
    struct err e;
    char buf[1024];
    const struct scene_material *m;
    int r = parse_scene_file("scenes/objdemo.scene", &s, &e), i, up = 0;
    err_format(&e, buf, sizeof buf);
    TEST_ASSERT(r == 0, "objdemo: %s", buf);
    TEST_ASSERT(s.nmats == 8, "nmats %d", s.nmats);
    /* floor 2 + lamp 2 + prism 5x2 + 3 + 3 + mirror 2 + cube 12 + tetra 4 + wall 2 */
    TEST_ASSERT(s.ntris == 40, "ntris %d", s.ntris);
    m = mat(&s, "matte_white");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && vec_is(m->color, 0.75, 0.75, 0.75), "matte_white");
    m = mat(&s, "red_prism");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && vec_is(m->color, 0.7, 0.15, 0.1), "red_prism");
    m = mat(&s, "lamp");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && v3_is_zero(m->color) && vec_is(m->emission, 20, 20, 20), "lamp");
    m = mat(&s, "mirror_panel");
    TEST_ASSERT(m->kind == MAT_MIRROR && vec_is(m->color, 0.9, 0.9, 0.9), "mirror_panel");
    m = mat(&s, "chrome_bare");
    TEST_ASSERT(m->kind == MAT_MIRROR && vec_is(m->color, 0.8, 0.8, 0.8), "chrome_bare");
    m = mat(&s, "glass_block");
    TEST_ASSERT(m->kind == MAT_GLASS && m->ior == R(1.45) && vec_is(m->color, sqrt(0.9), 1, sqrt(0.9)),
                "glass_block");
    m = mat(&s, "dissolved");
    TEST_ASSERT(m->kind == MAT_GLASS && m->ior == R(1.5) && vec_is(m->color, 1, 1, 1), "dissolved");
    /* the back wall spans the include: its vertices are the scene file's */
    if (s.ntris == 40) {
        const int *v = s.tris[38].v;
        TEST_ASSERT(vec_is(s.verts[v[0]], -5, 0, -4) && vec_is(s.verts[v[1]], 5, 0, -4) &&
                        vec_is(s.verts[v[2]], 5, 6, -4),
                    "back wall vertices");
    }
    for (i = 0; i < s.ntris; i++) /* prism top pentagon + floor + cube top */
        up += scene_tri_normal(&s, i).y > R(0.999);
    TEST_ASSERT(up == 2 + 3 + 2, "upward faces %d", up);
    scene_free(&s);
}

static int scene_has_light(const struct scene *s)
{
    int p;
    if (s->npoints > 0)
        return 1;
    for (p = 0; p < scene_nprims(s); p++)
        if (!v3_is_zero(s->mats[scene_prim_mat(s, p)].emission))
            return 1;
    return 0;
}

/* Triangles lying in a face of the box [lo,hi] must face into it. */
static int walls_face_in(const struct scene *s, vec3 lo, vec3 hi)
{
    vec3 c = v3_scale(v3_add(lo, hi), R(0.5));
    int i, k, walls = 0;
    for (i = 0; i < s->ntris; i++) {
        vec3 g = v3(0, 0, 0);
        int axis, on = 0;
        for (axis = 0; axis < 3; axis++) {
            int lo_n = 0, hi_n = 0;
            for (k = 0; k < 3; k++) {
                real x = v3_get(s->verts[s->tris[i].v[k]], axis);
                lo_n += x == v3_get(lo, axis);
                hi_n += x == v3_get(hi, axis);
            }
            on |= lo_n == 3 || hi_n == 3;
        }
        if (!on)
            continue;
        for (k = 0; k < 3; k++)
            g = v3_add(g, v3_scale(s->verts[s->tris[i].v[k]], R(1.0) / 3));
        if (v3_dot(scene_tri_normal(s, i), v3_sub(c, g)) <= 0)
            return -1;
        walls++;
    }
    return walls;
}

static void test_shipped_scenes(void)
{
    DIR *d = opendir("scenes");
    struct dirent *de;
    int n = 0;
    TEST_ASSERT(d != NULL, "cannot list scenes/ (run from the repository root)");
    while (d && (de = readdir(d)) != NULL) {
        char path[600], buf[1024];
        struct scene s;
        struct err e;
        size_t len = strlen(de->d_name);
        if (len < 7 || strcmp(de->d_name + len - 6, ".scene") != 0)
            continue;
        snprintf(path, sizeof path, "scenes/%s", de->d_name);
        n++;
        if (parse_scene_file(path, &s, &e) != 0) {
            err_format(&e, buf, sizeof buf);
            TEST_ASSERT(0, "%s", buf);
        } else {
            TEST_ASSERT(s.has_camera && scene_nprims(&s) > 0 && scene_has_light(&s),
                        "%s: camera/geometry/light", path);
            TEST_ASSERT(scene_ok(&s), "%s: invariants", path);
        }
        if (strcmp(de->d_name, "cornell.scene") == 0 || strcmp(de->d_name, "diffuse.scene") == 0) {
            int w = walls_face_in(&s, v3(0, 0, 0), v3(R(5.55), R(5.55), R(5.55)));
            TEST_ASSERT(w == 10, "%s: %d walls face into the room (want 10)", path, w);
        }
        if (strcmp(de->d_name, "ring.scene") == 0) {
            int w = walls_face_in(&s, v3(-4, 0, -4), v3(4, 5, 4));
            TEST_ASSERT(w == 12, "ring: %d walls face in (want 12)", w);
            TEST_ASSERT(s.ntris == 12 + 2 + 96 * 6, "ring ntris %d", s.ntris);
        }
        scene_free(&s);
    }
    if (d)
        closedir(d);
    TEST_ASSERT(n >= 6, "only %d shipped scenes", n);
}

/* Random edits of valid text: parse must succeed with a valid scene or
 * fail with a message -- never crash (run under ASan too). */
static void mutate(char *t, size_t cap, struct rng *r)
{
    int k, edits = 1 + (int)(rng_uniform(r) * 4);
    for (k = 0; k < edits; k++) {
        size_t n = strlen(t), at = (size_t)(rng_uniform(r) * (real)(n + 1));
        int op = (int)(rng_uniform(r) * 4);
        char c = (char)(1 + (int)(rng_uniform(r) * 255)); /* never NUL */
        static const char useful[] = " \n#/-.e0123456789";
        if (rng_uniform(r) < R(0.5))
            c = useful[(int)(rng_uniform(r) * (real)(sizeof useful - 1))];
        if (at > n)
            at = n;
        if (op == 0 && at < n)
            memmove(t + at, t + at + 1, n - at); /* delete */
        else if (op == 1 && at < n)
            t[at] = c; /* replace */
        else if (op == 2 && n + 1 < cap) {
            memmove(t + at + 1, t + at, n - at + 1); /* insert */
            t[at] = c;
        } else if (op == 3 && rng_uniform(r) < R(0.1))
            t[at] = '\0'; /* truncate, rarely */
    }
}

static const char base_scene[] =
    "size 64 48\ncamera 2.775 2.775 -7.8 2.775 2.775 0 0 1 0 39.5\n"
    "material white diffuse 0.73 0.73 0.73\nmaterial lamp emissive 15 15 15 twosided\n"
    "material g glass 1.5 0.9 0.9 1 emit 0 0 0\nmaterial c mirror 0.9 0.9 0.9\n"
    "v 0 0 0\nv 0 0 5.55\nv 5.55 0 5.55\nv 5.55 0 0\nv 0 5.55 0\n"
    "use white\nf 1 2 3 4\nf -1 -2 -3\nf 1/1 2//2 3/3/3\nuse lamp\nf 5 2 3\n"
    "use g\nsphere 1 1 1 1\nuse c\nsphere 3 1 3 0.5\npointlight 1 5 1 10 10 10\n";

static const char base_obj[] =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1\nvt 0 0\nvn 0 0 1\no a\ng b c\ns 1\n"
    "f 1/1/1 2/1/1 3/1/1 4/1/1\nf -1 -2 -3\nusemtl m\nf 1//1 3//1 4//1\nl 1 2\n";

#ifndef MUTATIONS
#define MUTATIONS 4000 /* -DMUTATIONS=200000 for a long soak under ASan */
#endif

static void test_mutations(void)
{
    char t[1024], buf[1024];
    int i, bad_msg = 0, bad_scene = 0, ok = 0;
    for (i = 0; i < MUTATIONS; i++) {
        struct rng r = rng_make(7, RNG_STREAM_TEST, 1, (uint64_t)i);
        struct scene s;
        struct err e;
        int obj = i & 1;
        strcpy(t, obj ? base_obj : base_scene);
        mutate(t, sizeof t, &r);
        if (obj) {
            struct scene_material m;
            scene_init(&s);
            memset(&m, 0, sizeof m);
            strcpy(m.name, "m");
            m.ior = 1;
            scene_add_material(&s, &m, NULL);
            if (obj_load_text(t, "mut.obj", &s, &e) != 0) {
                err_format(&e, buf, sizeof buf);
                bad_msg += strncmp(buf, "mut.obj:", 8) != 0 || e.msg[0] == '\0';
            } else {
                s.has_camera = 1;
                s.camera.fov_deg = 40;
                bad_scene += !scene_ok(&s);
                ok++;
            }
        } else if (parse_scene_string(t, "mut.scene", &s, &e) != 0) {
            err_format(&e, buf, sizeof buf);
            bad_msg += strncmp(buf, "mut.scene", 9) != 0 || e.msg[0] == '\0';
        } else {
            bad_scene += !scene_ok(&s);
            ok++;
        }
        scene_free(&s);
    }
    TEST_ASSERT(bad_msg == 0, "%d failures without a located message", bad_msg);
    TEST_ASSERT(bad_scene == 0, "%d accepted scenes break the invariants", bad_scene);
    TEST_ASSERT(ok > MUTATIONS / 40 && ok < MUTATIONS - MUTATIONS / 40,
                "%d of %d mutants accepted: mutations too weak or too strong?", ok, MUTATIONS);
    printf("# mutations: %d of %d accepted\n", ok, MUTATIONS);
}

/* ---- scene messages tell the truth ---- */

/* Write `n` raw bytes (NULs included) to tmpdir/name. */
static void write_bytes(const char *name, const char *b, size_t n, char *path, size_t cap)
{
    FILE *f;
    snprintf(path, cap, "%s/%s", tmpdir, name);
    f = fopen(path, "wb");
    TEST_ASSERT(f != NULL, "cannot write %s", path);
    if (f) {
        fwrite(b, 1, n, f);
        fclose(f);
    }
}

static const struct {
    const char *text, *want;
} bad_text[] = {
    {"\xff\xfe" "c", "t.scene:1: file is UTF-16 (byte-order mark FF FE); save it as UTF-8"},
    {"\xfe\xff", "t.scene:1: file is UTF-16 (byte-order mark FE FF); save it as UTF-8"},
    {"camera 0 0 5  0 0 0  0 1 0  40\rspere 1\r",
     "t.scene:1: line ends in a lone CR (classic Mac OS line endings); use LF or CRLF"},
    {CAM "v 0 0 0\r\nspere 1\rv 1 1 1\n",
     "t.scene:3: line ends in a lone CR (classic Mac OS line endings); use LF or CRLF"},
    {CAM "\xef\xbb\xbfspere 0 0 0 1\n", "t.scene:2: unknown directive '\\ufeffspere'"},
    {"sph\x01" "ere 0 0 0 1\n", "t.scene:1: unknown directive 'sph\\x01ere'"},
    {"v 0 0 1\x7f\n", "t.scene:1: number expected, got '1\\x7f'"},
    {"v 0 0 1\x1b[2J\n", "t.scene:1: number expected, got '1\\x1b[2J'"},
    {TRI3 MAT "f 1 2 -99999999999999999999\n",
     "t.scene:6: face index -99999999999999999999 out of range (have 3 vertices)"},
    {TRI3 MAT "f 1 2 +7\n", "t.scene:6: face index +7 out of range (have 3 vertices)"},
    {TRI3 MAT "f 1 2 -9\n", "t.scene:6: face index -9 out of range (have 3 vertices)"},
    {TRI3 MAT "f 1 2 0009/1\n", "t.scene:6: face index 0009 out of range (have 3 vertices)"},
};

/* Encodings, line endings and raw bytes are named; indices are quoted as
 * written. */
static void test_messages(void)
{
    static const char le[] = "v\0 \0" "0\0\n\0", be[] = "\0v\0 \0" "0\0\n";
    static const char bom[] = "\xff\xfe" "v\0 \0" "0\0\n\0";
    char buf[1024], path[600], want[1400];
    struct scene s;
    struct err e;
    size_t i;
    for (i = 0; i < sizeof bad_text / sizeof bad_text[0]; i++) {
        parse_msg(bad_text[i].text, &s, buf, sizeof buf);
        TEST_ASSERT(strcmp(buf, bad_text[i].want) == 0, "text row %d: got \"%s\", want \"%s\"",
                    (int)i, buf, bad_text[i].want);
        scene_free(&s);
    }
    /* a lone CR at the very end, and CR CR LF, still read as before */
    parse_msg(CAM MAT TRI3 "f 1 2 3\r\r\nv 0 0 0\r", &s, buf, sizeof buf);
    TEST_ASSERT(buf[0] == '\0', "CR CR LF / final CR: %s", buf);
    scene_free(&s);
    /* files: the NUL pattern of UTF-16 without a byte-order mark, both byte
     * orders, and with one */
    write_bytes("u16le.scene", le, sizeof le - 1, path, sizeof path);
    TEST_ASSERT(parse_scene_file(path, &s, &e) != 0, "UTF-16LE accepted");
    err_format(&e, buf, sizeof buf);
    snprintf(want, sizeof want,
             "%s:1: file looks like UTF-16 (NUL bytes between ASCII characters); save it as UTF-8",
             path);
    TEST_ASSERT(strcmp(buf, want) == 0, "got \"%s\", want \"%s\"", buf, want);
    scene_free(&s);
    write_bytes("u16be.scene", be, sizeof be - 1, path, sizeof path);
    parse_scene_file(path, &s, &e);
    err_format(&e, buf, sizeof buf);
    snprintf(want, sizeof want,
             "%s:1: file looks like UTF-16 (NUL bytes between ASCII characters); save it as UTF-8",
             path);
    TEST_ASSERT(strcmp(buf, want) == 0, "got \"%s\", want \"%s\"", buf, want);
    scene_free(&s);
    write_bytes("u16bom.obj", bom, sizeof bom - 1, path, sizeof path);
    snprintf(want, sizeof want, "include %s\n", path);
    parse_msg(want, &s, buf, sizeof buf);
    snprintf(want, sizeof want, "%s:1: file is UTF-16 (byte-order mark FF FE); save it as UTF-8",
             path);
    TEST_ASSERT(strcmp(buf, want) == 0, "got \"%s\", want \"%s\"", buf, want);
    scene_free(&s);
    /* an obj with CR-only line endings */
    write_file("cr.obj", "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r", path, sizeof path);
    snprintf(want, sizeof want, "include %s\n", path);
    parse_msg(want, &s, buf, sizeof buf);
    snprintf(want, sizeof want,
             "%s:1: line ends in a lone CR (classic Mac OS line endings); use LF or CRLF", path);
    TEST_ASSERT(strcmp(buf, want) == 0, "got \"%s\", want \"%s\"", buf, want);
    scene_free(&s);
}

/* The warning of `kind` in s, or NULL (its count in *count). */
static const struct err *warning(const struct scene *s, const char *kind, int *count)
{
    return err_warning_find(&s->warnings, kind, count);
}

/* Valid MTL statements mcpm does not model are skipped with one warning
 * per kind (not an error); an undefined usemtl name gets the default grey
 * material with one warning. */
static void test_mtl_warnings(void)
{
    static const struct {
        const char *kind;
        int line, count;
        const char *msg;
    } want[] = {
        {"Kd xyz", 3, 2, "'Kd xyz' (a CIE XYZ colour) is not supported: statement skipped"},
        {"Kd spectral", 4, 1,
         "'Kd spectral' (a spectral curve) is not supported: statement skipped"},
        {"Ks xyz", 5, 1, "'Ks xyz' (a CIE XYZ colour) is not supported: statement skipped"},
        {"Tf spectral", 6, 1,
         "'Tf spectral' (a spectral curve) is not supported: statement skipped"},
        {"d -halo", 7, 1,
         "'d -halo' (view-dependent dissolve) is not supported: statement skipped"},
        {"Km", 8, 1, "'Km' is not supported: statement skipped"},
        {"map_Kd", 9, 2, "texture maps are not supported: 'map_Kd' skipped (plain colours used)"},
        {"bump", 11, 1, "texture maps are not supported: 'bump' skipped (plain colours used)"},
    };
    char po[600], pm[600], text[1400], buf[1024];
    struct scene s;
    const struct err *w;
    size_t i;
    int n;
    write_file("warn.mtl",
               "newmtl a\nKd 0.5 0.5 0.5\nKd xyz 0.2 0.3 0.4\nKd spectral grey.rfl 1\n"
               "Ks xyz 0.1\nTf spectral t.rfl\nd -halo 0.5\nKm 0.3\nmap_Kd -s 1 1 1 -bm 2 t.png\n"
               "map_Kd t.png\nbump -bm 0.2 b.png\nillum 5\n"
               "newmtl b\nKd xyz 1 1 1\n",
               pm, sizeof pm);
    write_file("warn.obj",
               "mtllib warn.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n"
               "usemtl nosuch\nf 1 3 2\nusemtl other\nf 2 1 3\n",
               po, sizeof po);
    snprintf(text, sizeof text, CAM "include %s\n", po);
    parse_msg(text, &s, buf, sizeof buf);
    TEST_ASSERT(buf[0] == '\0', "Blender-style MTL loads: %s", buf);
    for (i = 0; i < sizeof want / sizeof want[0]; i++) {
        w = warning(&s, want[i].kind, &n);
        TEST_ASSERT(w != NULL, "no warning of kind '%s'", want[i].kind);
        if (!w)
            continue;
        TEST_ASSERT(strcmp(w->file, pm) == 0 && w->line == want[i].line && n == want[i].count,
                    "'%s' at %s:%d x%d, want line %d x%d", want[i].kind, w->file, w->line, n,
                    want[i].line, want[i].count);
        TEST_ASSERT(strcmp(w->msg, want[i].msg) == 0, "'%s': \"%s\"", want[i].kind, w->msg);
    }
    w = warning(&s, "usemtl", &n);
    TEST_ASSERT(w && strcmp(w->file, po) == 0 && w->line == 7 && n == 2 &&
                    strcmp(w->msg, "material 'nosuch' is not defined (no mtllib defines it): "
                                   "using the default material (diffuse grey 0.8)") == 0,
                "undefined material warning: %s:%d x%d \"%s\"", w ? w->file : "-", w ? w->line : 0,
                n, w ? w->msg : "-");
    /* ... and `f 1 3 2` covers `f 1 2 3` (reversed), `f 2 1 3` both (a
     * rotation of the one): a tenth kind, at the first of them */
    w = warning(&s, "repeated face", &n);
    TEST_ASSERT(w && n == 1 && w->line == 8 && strncmp(w->msg, "2 faces repeat", 14) == 0,
                "repeated face: %d: %s", w ? w->line : 0, w ? w->msg : "-");
    TEST_ASSERT(s.warnings.n == 10 && s.warnings.dropped == 0, "%d warnings, %d dropped",
                s.warnings.n, s.warnings.dropped);
    /* the skipped colour keeps the value before it; the missing materials
     * are the default grey */
    if (s.nmats > 0 && s.ntris == 3) {
        TEST_ASSERT(vec_is(mat(&s, "a")->color, 0.5, 0.5, 0.5) && mat(&s, "a")->kind == MAT_DIFFUSE,
                    "Kd before the skipped 'Kd xyz' kept");
        TEST_ASSERT(s.tris[1].mat == scene_find_material(&s, "default") &&
                        s.tris[2].mat == s.tris[1].mat &&
                        vec_is(mat(&s, "default")->color, 0.8, 0.8, 0.8),
                    "undefined materials -> default grey");
    }
    TEST_ASSERT(scene_ok(&s), "invariants");
    scene_free(&s);
    /* still errors: a statement that is not MTL at all, bad numbers */
    write_file("warn2.mtl", "newmtl a\nKd xyz\n", pm, sizeof pm);
    write_file("warn2.obj", "mtllib warn2.mtl\n", po, sizeof po);
    snprintf(text, sizeof text, "include %s\n", po);
    parse_msg(text, &s, buf, sizeof buf);
    snprintf(text, sizeof text, "%s:2: 'Kd xyz' takes 1 or 3 numbers, got 0", pm);
    TEST_ASSERT(strcmp(buf, text) == 0, "got \"%s\", want \"%s\"", buf, text);
    scene_free(&s);
}
/* ---- end of: scene messages tell the truth ---- */

int main(void)
{
    const char *t = getenv("MCPM_TMP");
    snprintf(tmpdir, sizeof tmpdir, "%s", t && *t ? t : "build/tmp");
    if (!(t && *t))
        mkdir("build", 0777); /* the default scratch dir lives in it */
    mkdir(tmpdir, 0777);    /* fails harmlessly if it exists */
    test_error_table();
    test_long_lines();
    test_file_errors();
    test_obj_errors();
    test_faces();
    test_materials();
    test_mtl_mapping();
    test_objdemo();
    test_shipped_scenes();
    test_mutations();
    test_messages();
    test_mtl_warnings();
    return TEST_REPORT("parse");
}
