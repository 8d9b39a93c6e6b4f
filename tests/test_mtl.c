/* test_mtl.c -- MTL files as exporters write them, and the scene's word
 * over an MTL's.
 *
 * Oracles: the mapping table of docs/scene-format.md ("OBJ/MTL import")
 * applied by hand to the corpus tests/mtl/ (files written for these tests):
 * the kind and colour of each material, the warnings by kind, file, line,
 * count and message; a scene `material` replacing an MTL's definition
 * whether it comes before or after the include; and the closed form of a
 * glass crossing: at normal incidence a ray that refracts into a sphere and
 * out again carries Tf (times the two Fresnel transmissions, which the
 * BSDF's choice divides out), not Tf squared.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bsdf.h"
#include "parse.h"
#include "test.h"

#define MTL "tests/mtl/exporters.mtl"

static const struct scene_material *mat(const struct scene *s, const char *name)
{
    static struct scene_material none;
    int i = scene_find_material(s, name);
    return i >= 0 ? &s->mats[i] : &none;
}

static int near3(vec3 a, double x, double y, double z)
{
    return fabs((double)a.x - x) < 1e-6 && fabs((double)a.y - y) < 1e-6 &&
           fabs((double)a.z - z) < 1e-6;
}

/* The warning of `kind` in s, or NULL (its count in *n). */
static const struct err *warning(const struct scene *s, const char *kind, int *n)
{
    return err_warning_find(&s->warnings, kind, n);
}

/* The kind of a material's own warning: "map #I" / "Ka #I", I its index. */
static const char *own(const struct scene *s, const char *what, const char *name, char *kind)
{
    snprintf(kind, ERR_KIND_MAX, "%s #%d", what, scene_find_material(s, name));
    return kind;
}

/* The mapping note of material `name`, or NULL. */
static const struct err *note(const struct scene *s, const char *name)
{
    char kind[ERR_KIND_MAX];
    int n;
    return warning(s, own(s, "map", name, kind), &n);
}

static void want_warning(const struct scene *s, const char *kind, int line, int count,
                         const char *msg)
{
    int n;
    const struct err *w = warning(s, kind, &n);
    TEST_ASSERT(w != NULL, "no warning of kind '%s'", kind);
    if (!w)
        return;
    TEST_ASSERT(strcmp(w->file, MTL) == 0 && w->line == line && n == count,
                "'%s' at %s:%d x%d, want line %d x%d", kind, w->file, w->line, n, line, count);
    TEST_ASSERT(strcmp(w->msg, msg) == 0, "'%s': \"%s\"\n  want \"%s\"", kind, w->msg, msg);
}

static void want_note(const struct scene *s, const char *name, int line, const char *msg)
{
    char kind[ERR_KIND_MAX];
    want_warning(s, own(s, "map", name, kind), line, 1, msg);
}

static void test_exporters(void)
{
    struct scene s;
    struct err e;
    const struct scene_material *m;
    double t = sqrt(0.1), u = sqrt(0.4), v = sqrt(0.9);
    char kind[ERR_KIND_MAX];
    int r = parse_scene_file("tests/mtl/cases.scene", &s, &e);
    TEST_ASSERT(r == 0, "exporters.mtl loads: %s:%d: %s", e.file, e.line, e.msg);
    if (r)
        return;
    m = mat(&s, "mirror");
    TEST_ASSERT(m->kind == MAT_MIRROR && near3(m->color, 0.95, 0.95, 0.95),
                "illum 5 with a dominant Ks: mirror of Ks (kind %d)", m->kind);
    m = mat(&s, "glass");
    TEST_ASSERT(m->kind == MAT_GLASS && m->ior == R(1.5) && near3(m->color, t, u, v),
                "illum 7: glass, sqrt(Tf) per refraction (%g %g %g)", (double)m->color.x,
                (double)m->color.y, (double)m->color.z);
    m = mat(&s, "glossy");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && near3(m->color, 0.6, 0.2, 0.2), "illum 2: diffuse Kd");
    m = mat(&s, "light");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && v3_is_zero(m->emission), "Ka is no emission");
    m = mat(&s, "unused");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && near3(m->color, 0.5, 0.5, 0.5), "illum 11 loads");
    m = mat(&s, "pane");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && near3(m->color, 0.5, 0.5, 0.5), "d 1 wins over Tr 1");
    want_note(&s, "mirror", 6,
              "material 'mirror' (illum 5) mapped to a mirror of reflectance Ks: "
              "Kd dropped; no Fresnel term");
    want_note(&s, "glossy", 21,
              "material 'glossy' (illum 2) mapped to a diffuse surface of albedo Kd: "
              "the glossy Ks/Ns highlight dropped");
    m = mat(&s, "halfmirror");
    TEST_ASSERT(m->kind == MAT_MIRROR && near3(m->color, 0.9, 0.9, 0.9), "illum 3 beats d");
    want_note(&s, "halfmirror", 46,
              "material 'halfmirror' (illum 3) mapped to a mirror of reflectance Ks: "
              "the transparency (d, Tr) dropped");
    TEST_ASSERT(note(&s, "glass") == NULL && note(&s, "light") == NULL &&
                    note(&s, "unused") == NULL,
                "no note where the mapping is what the author asked for");
    want_warning(&s, "Pe", 26, 2, "unknown mtl statement 'Pe' in material 'glossy': skipped");
    want_warning(&s, "illum 11", 35, 1,
                 "illum 11 in material 'unused' is not an MTL illumination model (0..10): "
                 "mapped as if illum were absent");
    want_warning(&s, own(&s, "Ka", "light", kind), 29, 1,
                 "material 'light' has Ka 20 20 20 and no Ke: Ka is ambient reflectance, not "
                 "emission, so it emits nothing; for a lamp add Ke, or redefine it in the scene "
                 "(material light emissive R G B)");
    TEST_ASSERT(s.warnings.n == 6 && s.warnings.dropped == 0, "%d warnings, %d dropped",
                s.warnings.n, s.warnings.dropped);
    scene_free(&s);
}

static void test_override(void)
{
    struct scene s;
    struct err e;
    const struct scene_material *m;
    char kind[ERR_KIND_MAX];
    int r = parse_scene_file("tests/mtl/override.scene", &s, &e), n;
    const struct err *w;
    TEST_ASSERT(r == 0, "override.scene loads: %s:%d: %s", e.file, e.line, e.msg);
    if (r)
        return;
    m = mat(&s, "light");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && near3(m->emission, 5, 5, 5) && v3_is_zero(m->color),
                "scene before the include wins");
    m = mat(&s, "glossy");
    TEST_ASSERT(m->kind == MAT_DIFFUSE && near3(m->color, 0.1, 0.2, 0.3),
                "scene after the include wins");
    TEST_ASSERT(s.ntris == 4 && s.tris[2].mat == scene_find_material(&s, "glossy") &&
                    s.tris[3].mat == scene_find_material(&s, "light"),
                "the faces carry the scene's materials");
    TEST_ASSERT(warning(&s, own(&s, "Ka", "light", kind), &n) == NULL &&
                    note(&s, "glossy") == NULL,
                "no warning about a definition the scene replaced");
    w = warning(&s, "override", &n);
    TEST_ASSERT(w && n == 1 && strcmp(w->file, MTL) == 0 && w->line == 28 &&
                    strcmp(w->msg, "material 'light' is defined by the scene: this definition "
                                   "is not used") == 0,
                "override warning: %s:%d x%d \"%s\"", w ? w->file : "-", w ? w->line : 0, n,
                w ? w->msg : "-");
    w = warning(&s, "replaced", &n);
    TEST_ASSERT(w && n == 1 && strcmp(w->file, "tests/mtl/override.scene") == 0 && w->line == 6 &&
                    strcmp(w->msg, "material 'glossy' replaces the definition read from an MTL "
                                   "file") == 0,
                "replaced warning: %s:%d x%d \"%s\"", w ? w->file : "-", w ? w->line : 0, n,
                w ? w->msg : "-");
    scene_free(&s);
}

/* Per-material notes take at most half the warning records: the seven
 * first materials have their own, the rest share one, and the kinds after
 * them still have room. */
static void test_many(void)
{
    struct scene s;
    struct err e;
    const struct err *w;
    int r = parse_scene_file("tests/mtl/many.scene", &s, &e), n;
    TEST_ASSERT(r == 0, "many.scene loads: %s:%d: %s", e.file, e.line, e.msg);
    if (r)
        return;
    TEST_ASSERT(note(&s, "g7") != NULL && note(&s, "g8") == NULL, "seven notes of their own");
    w = warning(&s, "map #more", &n);
    TEST_ASSERT(w && n == 5 && w->line == 31 && strncmp(w->msg, "material 'g8' ", 14) == 0,
                "the rest share one: %s:%d x%d \"%s\"", w ? w->file : "-", w ? w->line : 0, n,
                w ? w->msg : "-");
    TEST_ASSERT(warning(&s, "Pe", &n) != NULL && s.warnings.n == 9 && s.warnings.dropped == 0,
                "room after them: %d records, %d dropped", s.warnings.n, s.warnings.dropped);
    scene_free(&s);
}

/* Into a sphere and out again, head-on, past the Fresnel reflection. */
static void test_crossing(void)
{
    struct scene_material m;
    struct bsdf_sample in, out;
    vec3 n = v3(0, 0, 1);
    const double tf = 0.1;
    memset(&m, 0, sizeof m);
    m.kind = MAT_GLASS;
    m.ior = R(1.5);
    m.color = v3((real)sqrt(tf), (real)sqrt(tf), (real)sqrt(tf)); /* as the MTL reader maps Tf 0.1 */
    TEST_ASSERT(bsdf_sample(&m, bsdf_flat(n), n, R(0.99), 0, 0, BSDF_IMPORTANCE, &in), "refracts in");
    TEST_ASSERT(bsdf_sample(&m, bsdf_flat(v3_neg(n)), v3_neg(in.wi), R(0.99), 0, 0, BSDF_IMPORTANCE, &out),
                "refracts out");
    TEST_NEAR(in.weight.x * out.weight.x, tf, 1e-6, "one crossing carries Tf");
}

int main(void)
{
    test_exporters();
    test_override();
    test_many();
    test_crossing();
    return TEST_REPORT("test_mtl");
}
