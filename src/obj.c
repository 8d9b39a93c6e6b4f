/* obj.c -- see obj.h.
 *
 * Lines are cut and numbers read by lex.c.  The importer
 * (obj_load_text) keeps the counts of the obj's own `v`, `vt`, `vn` lines.
 * An .obj cannot include anything, so its vertices are contiguous in
 * scene.verts from `base` (= nverts when the import started): local vertex
 * k is scene vertex base + k.
 *
 * MTL materials are collected as raw statement values (struct mtl_def) and
 * converted to one of the three mcpm kinds when the next `newmtl` or the
 * end of the file closes the definition; mtl_convert() is the mapping table
 * of docs/scene-format.md in code.  Materials read here are `replaceable`:
 * a scene file's definition of the name wins, before or after the include.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io.h"
#include "lex.h"
#include "obj.h"

/* Token i as a message quotes it (bounded: lex_quote). */
#define QTOK(lx, i) lex_quote((lx)->tok[i], &(struct lex_quoted){""})

/* ------------------------------------------------------------ files */

int obj_read_text(const char *path, char **text, const char *efile, int eline, struct err *e)
{
    char *buf;
    size_t len;
    *text = NULL;
    /* bounded: devices, FIFOs and files over the limit are refused unread */
    if (io_read_file(path, IO_READ_MAX, &buf, &len, e))
        return efile ? err_at(e, efile, eline) : -1;
    if (lex_check_text(buf, len, path, e)) { /* NULs: UTF-16, or binary */
        free(buf);
        return -1;
    }
    *text = buf;
    return 0;
}

char *obj_path_join(const char *base, const char *rel)
{
    const char *slash = strrchr(base, '/');
    size_t dl = (rel[0] != '/' && slash) ? (size_t)(slash - base) + 1 : 0;
    size_t rl = strlen(rel);
    char *out = (char *)malloc(dl + rl + 1);
    if (out) {
        memcpy(out, base, dl);
        memcpy(out + dl, rel, rl + 1);
    }
    return out;
}

/* ------------------------------------------------------------- MTL */

/* Raw values of one newmtl block; defaults follow the MTL specification
 * where it gives them, and "not present" elsewhere. */
struct mtl_def {
    char name[SCENE_NAME_MAX];
    int line;    /* of the newmtl statement: where a clash is reported */
    int ka_line; /* of the last Ka, 0 if none */
    vec3 ka, kd, ks, ke, tf;
    real ni, d, tr;
    int have_d;  /* d given: it wins over Tr, as tinyobjloader decides */
    long illum;  /* -1: not given, or a value mapped as if not given */
};

static real clamp01(real x) { return x < 0 ? 0 : x > 1 ? 1 : x; }
static vec3 clamp3(vec3 c) { return v3(clamp01(c.x), clamp01(c.y), clamp01(c.z)); }
static real sum3(vec3 c) { return c.x + c.y + c.z; }

/* The illumination models by what they ask for [MTL spec]: refraction
 * (4, 6, 7, 9) or ray-traced reflection (3, 5, 8); the others (0, 1, 2)
 * are local shading. */
static int illum_glass(long i) { return i == 4 || i == 6 || i == 7 || i == 9; }
static int illum_mirror(long i) { return i == 3 || i == 5 || i == 8; }

/* Glass: Tf filters "light passing through the object" [MTL spec], once a
 * crossing; a crossing refracts twice, so each refraction carries sqrt(Tf). */
static void mtl_glass(const struct mtl_def *d, struct scene_material *m)
{
    vec3 tf = clamp3(d->tf);
    m->kind = MAT_GLASS;
    m->color = v3(r_sqrt(tf.x), r_sqrt(tf.y), r_sqrt(tf.z));
    m->ior = d->ni >= 1 ? d->ni : R(1.5); /* Ni absent/0/<1: a typical glass */
}

/* What a mapping drops of what the author asked for (bits of `lost`). */
static const char *const mtl_lost[] = {
    "Kd dropped", "no Fresnel term", "the Ks highlight taken as a perfect mirror",
    "the Ks reflection, weaker than Kd, dropped", "the glossy Ks/Ns highlight dropped",
    "the transparency (d, Tr) dropped"};

/* The documented MTL -> mcpm mapping (docs/scene-format.md), first match:
 * glass-by-illum, mirror-by-illum (Ks dominant), glass-by-dissolve,
 * mirror-by-Ks-only, diffuse.  *lost: bit k for each mtl_lost[k]. */
static void mtl_convert(const struct mtl_def *d, struct scene_material *m, int *lost)
{
    vec3 kd = clamp3(d->kd), ks = clamp3(d->ks);
    int see_through = d->have_d ? d->d < 1 : d->tr > 0, kd0 = v3_is_zero(kd);
    int ks0 = v3_is_zero(ks), refl = illum_mirror(d->illum);
    memset(m, 0, sizeof *m);
    memcpy(m->name, d->name, sizeof m->name);
    m->emission = d->ke;
    m->ior = 1;
    m->replaceable = 1;
    *lost = refl && see_through ? 32 : 0;
    if (illum_glass(d->illum) || (!refl && see_through)) {
        mtl_glass(d, m);
        *lost |= kd0 ? 0 : 1;
    } else if (refl && sum3(ks) > sum3(kd)) {
        m->kind = MAT_MIRROR;
        m->color = ks;
        *lost |= (kd0 ? 0 : 1) | (d->illum == 5 ? 2 : 0);
    } else if (!refl && !ks0 && kd0) {
        m->kind = MAT_MIRROR;
        m->color = ks;
        *lost |= 4;
    } else {
        m->kind = MAT_DIFFUSE;
        m->color = kd;
        *lost |= ks0 ? 0 : refl ? 8 : d->illum != 0 && d->illum != 1 ? 16 : 0;
    }
}

/* The kind of material i's own warning `what`: "map #I" / "Ka #I" while
 * such kinds hold less than half the records, then one shared "map #more"
 * / "Ka #more", so the warnings after them keep their room. */
static void mtl_own_kind(const struct err_warnings *w, const char *what, int i, char *kind)
{
    int k, own = 0;
    for (k = 0; k < w->n; k++)
        own += strchr(w->kind[k], '#') != NULL;
    if (own < ERR_WARN_MAX / 2 - 1)
        snprintf(kind, ERR_KIND_MAX, "%s #%d", what, i);
    else
        snprintf(kind, ERR_KIND_MAX, "%s #more", what);
}

/* A material's own warnings (each named once; a scene `material` that
 * replaces it withdraws them): what the mapping changed, and a Ka that
 * looks like a lamp. */
static void mtl_notes(const struct mtl_def *d, int i, int lost, const char *file,
                      struct scene *s)
{
    static const char *const what[] = {"a diffuse surface of albedo Kd",
                                       "a mirror of reflectance Ks", "glass"};
    const struct scene_material *m = &s->mats[i];
    char kind[ERR_KIND_MAX], il[32] = "no illum", text[256] = "";
    size_t k;
    for (k = 0; k < sizeof mtl_lost / sizeof mtl_lost[0]; k++)
        if (lost >> k & 1)
            snprintf(text + strlen(text), sizeof text - strlen(text), "%s%s",
                     text[0] ? "; " : "", mtl_lost[k]);
    if (d->illum >= 0)
        snprintf(il, sizeof il, "illum %ld", d->illum);
    mtl_own_kind(&s->warnings, "map", i, kind);
    if (lost)
        err_warn(&s->warnings, kind, file, d->line, "material '%s' (%s) mapped to %s: %s",
                 m->name, il, what[m->kind], text);
    mtl_own_kind(&s->warnings, "Ka", i, kind);
    if (d->ka_line && v3_is_zero(d->ke) && (d->ka.x > 1 || d->ka.y > 1 || d->ka.z > 1))
        err_warn(&s->warnings, kind, file, d->ka_line,
                 "material '%s' has Ka %g %g %g and no Ke: Ka is ambient reflectance, not "
                 "emission, so it emits nothing; for a lamp add Ke, or redefine it in the "
                 "scene (material %s emissive R G B)",
                 m->name, (double)d->ka.x, (double)d->ka.y, (double)d->ka.z, m->name);
}

static int mat_same(const struct scene_material *a, const struct scene_material *b)
{
    return a->kind == b->kind && a->ior == b->ior && a->two_sided == b->two_sided &&
           a->color.x == b->color.x && a->color.y == b->color.y && a->color.z == b->color.z &&
           a->emission.x == b->emission.x && a->emission.y == b->emission.y &&
           a->emission.z == b->emission.z;
}

/* Close the current definition: add it, or accept an identical twin; a
 * material the scene file defined wins over the MTL's. */
static int mtl_finish(const struct mtl_def *d, const char *file, struct scene *s, struct err *e)
{
    struct scene_material m;
    int old, i, lost;
    if (!d->name[0])
        return 0;
    mtl_convert(d, &m, &lost);
    old = scene_find_material(s, m.name);
    if (old >= 0 && !s->mats[old].replaceable) {
        err_warn(&s->warnings, "override", file, d->line,
                 "material '%s' is defined by the scene: this definition is not used", m.name);
        return 0;
    }
    if (old >= 0) {
        if (mat_same(&s->mats[old], &m))
            return 0;
        return err_set(e, file, d->line, "material '%s' already defined", m.name);
    }
    if ((i = scene_add_material(s, &m, e)) < 0)
        return err_at(e, file, d->line);
    mtl_notes(d, i, lost, file, s);
    return 0;
}

static void mtl_reset(struct mtl_def *d, const char *name, int line)
{
    memset(d, 0, sizeof *d);
    strcpy(d->name, name);
    d->line = line;
    d->tf = v3(1, 1, 1);
    d->d = 1;
    d->illum = -1;
}

/* Kd/Ks/Ke/Tf: one number (grey) or three. */
static int mtl_color(const struct lex *lx, vec3 *c, struct err *e)
{
    real v[3];
    if (lx->ntok != 2 && lx->ntok != 4)
        return err_set(e, lx->file, lx->lineno, "'%s' takes 1 or 3 numbers, got %d", lx->tok[0],
                       lx->ntok - 1);
    if (lex_reals(lx, 1, lx->ntok - 1, v, e))
        return -1;
    *c = lx->ntok == 2 ? v3(v[0], v[0], v[0]) : v3(v[0], v[1], v[2]);
    return 0;
}

static int mtl_one(const struct lex *lx, real *x, struct err *e)
{
    if (lx->ntok != 2)
        return err_set(e, lx->file, lx->lineno, "'%s' takes 1 number, got %d", lx->tok[0],
                       lx->ntok - 1);
    return lex_real(lx, 1, x, e);
}

/* Statements read for their meaning elsewhere or deliberately ignored
 * (no visible effect mcpm could give them). */
static int mtl_ignored(const char *k)
{
    static const char *const names[] = {"Ns", "sharpness", "Pr", "Pm", "Ps",
                                        "Pc", "Pcr", "aniso", "anisor", "norm"};
    size_t i;
    for (i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strcmp(k, names[i]) == 0)
            return 1;
    return 0;
}

/* Texture statements of the MTL specification (and the map_* extensions):
 * mcpm renders plain colours, so they change what the user sees. */
static int mtl_texture(const char *k)
{
    return strncmp(k, "map_", 4) == 0 || strcmp(k, "bump") == 0 || strcmp(k, "disp") == 0 ||
           strcmp(k, "decal") == 0 || strcmp(k, "refl") == 0;
}

#define MTL_WARN(w, lx, kind, ...) (err_warn(w, kind, (lx)->file, (lx)->lineno, __VA_ARGS__), 1)

/* `K xyz X [Y Z]` / `K spectral FILE [FACTOR]` (K = Ka Kd Ks Ke Tf): checked,
 * then skipped with a warning.  1 skipped, 0 not this form, -1 malformed. */
static int mtl_colour_form(const struct lex *lx, struct err_warnings *w, struct err *e)
{
    const char *k = lx->tok[0], *form = lx->ntok > 1 ? lx->tok[1] : "";
    char kind[ERR_KIND_MAX];
    real x[3];
    int n = lx->ntok - 2, xyz = strcmp(form, "xyz") == 0;
    if (strcmp(k, "Ka") && strcmp(k, "Kd") && strcmp(k, "Ks") && strcmp(k, "Ke") &&
        strcmp(k, "Tf"))
        return 0;
    if (!xyz && strcmp(form, "spectral") != 0)
        return 0;
    snprintf(kind, sizeof kind, "%s %s", k, form);
    if (xyz) {
        if (n != 1 && n != 3)
            return err_set(e, lx->file, lx->lineno, "'%s' takes 1 or 3 numbers, got %d", kind, n);
        if (lex_reals(lx, 2, n, x, e))
            return -1;
        return MTL_WARN(w, lx, kind, "'%s' (a CIE XYZ colour) is not supported: statement skipped",
                        kind);
    }
    if (n != 1 && n != 2)
        return err_set(e, lx->file, lx->lineno, "'%s' takes a file name and an optional factor",
                       kind);
    if (n == 2 && lex_real(lx, 3, x, e))
        return -1;
    return MTL_WARN(w, lx, kind, "'%s' (a spectral curve) is not supported: statement skipped",
                    kind);
}

/* Valid MTL that mcpm does not model: checked where it has numbers, then
 * skipped with one warning per kind (a Blender or 3ds Max export must
 * load).  1 skipped, 0 not such a statement, -1 malformed. */
static int mtl_unmodelled(const struct lex *lx, struct err_warnings *w, struct err *e)
{
    const char *k = lx->tok[0];
    real x;
    int r = mtl_colour_form(lx, w, e);
    if (r)
        return r;
    if (strcmp(k, "d") == 0 && lx->ntok > 1 && strcmp(lx->tok[1], "-halo") == 0) {
        if (lx->ntok != 3)
            return err_set(e, lx->file, lx->lineno, "'d -halo' takes 1 number, got %d",
                           lx->ntok - 2);
        if (lex_real(lx, 2, &x, e))
            return -1;
        return MTL_WARN(w, lx, "d -halo",
                        "'d -halo' (view-dependent dissolve) is not supported: statement skipped");
    }
    if (strcmp(k, "Km") == 0)
        return MTL_WARN(w, lx, "Km", "'Km' is not supported: statement skipped");
    if (mtl_texture(k))
        return MTL_WARN(w, lx, k,
                        "texture maps are not supported: '%s' skipped (plain colours used)",
                        QTOK(lx, 0));
    return 0;
}

/* illum: 0..10 [MTL spec].  10 (shadow matte) and values outside the
 * specification (exporters write 11, 12) are mapped as if absent. */
static int mtl_illum(const struct lex *lx, struct mtl_def *d, struct err_warnings *w,
                     struct err *e)
{
    char kind[ERR_KIND_MAX];
    long v;
    if (lx->ntok != 2)
        return err_set(e, lx->file, lx->lineno, "'illum' takes 1 number, got %d", lx->ntok - 1);
    if (lex_int(lx, 1, &v, e))
        return -1;
    d->illum = v >= 0 && v < 10 ? v : -1;
    if (d->illum < 0) {
        snprintf(kind, sizeof kind, "illum %ld", v);
        err_warn(w, kind, lx->file, lx->lineno,
                 "illum %ld in material '%s' is %s: mapped as if illum were absent", v, d->name,
                 v == 10 ? "not modelled (a shadow matte)"
                         : "not an MTL illumination model (0..10)");
    }
    return 0;
}

/* One statement inside a newmtl block. */
static int mtl_statement(const struct lex *lx, struct mtl_def *d, struct err_warnings *w,
                         struct err *e)
{
    const char *k = lx->tok[0];
    int r = mtl_unmodelled(lx, w, e);
    if (r)
        return r < 0 ? -1 : 0;
    if (strcmp(k, "Kd") == 0)
        return mtl_color(lx, &d->kd, e);
    if (strcmp(k, "Ks") == 0)
        return mtl_color(lx, &d->ks, e);
    if (strcmp(k, "Tf") == 0)
        return mtl_color(lx, &d->tf, e);
    if (strcmp(k, "Ka") == 0) {
        d->ka_line = lx->lineno;
        return mtl_color(lx, &d->ka, e);
    }
    if (strcmp(k, "Ke") == 0) {
        static const struct lex_range ke = {0, LEX_NUM_MAX, 0, 0, "'Ke'", ">= 0"};
        int i;
        real x;
        if (mtl_color(lx, &d->ke, e))
            return -1;
        for (i = 1; i < lx->ntok; i++) /* each as written, naming the offending token */
            if (lex_ranged(lx, i, &ke, &x, e))
                return -1;
        return 0;
    }
    if (strcmp(k, "Ni") == 0)
        return mtl_one(lx, &d->ni, e);
    if (strcmp(k, "d") == 0) {
        d->have_d = 1;
        return mtl_one(lx, &d->d, e);
    }
    if (strcmp(k, "Tr") == 0)
        return mtl_one(lx, &d->tr, e);
    if (strcmp(k, "illum") == 0)
        return mtl_illum(lx, d, w, e);
    if (mtl_ignored(k))
        return 0;
    /* as tinyobjloader and Blender do: a statement of no standard (an
     * exporter's own) is skipped, once per kind with a warning */
    return MTL_WARN(w, lx, k, "unknown mtl statement '%s' in material '%s': skipped",
                    QTOK(lx, 0), d->name) - 1;
}

static int mtl_parse(struct lex *lx, struct scene *s, struct err *e)
{
    struct mtl_def d;
    int r;
    d.name[0] = '\0';
    while ((r = lex_next(lx, e)) == 1) {
        if (strcmp(lx->tok[0], "newmtl") == 0) {
            if (lx->ntok != 2)
                return err_set(e, lx->file, lx->lineno, "'newmtl' takes 1 name, got %d",
                               lx->ntok - 1);
            if (strlen(lx->tok[1]) >= SCENE_NAME_MAX)
                return err_set(e, lx->file, lx->lineno,
                               "material name '%s' too long (max %d characters)", QTOK(lx, 1),
                               SCENE_NAME_MAX - 1);
            if (mtl_finish(&d, lx->file, s, e))
                return -1;
            mtl_reset(&d, lx->tok[1], lx->lineno);
        } else if (!d.name[0]) {
            return err_set(e, lx->file, lx->lineno, "'%s' before 'newmtl'", QTOK(lx, 0));
        } else if (mtl_statement(lx, &d, &s->warnings, e)) {
            return -1;
        }
    }
    return r < 0 ? -1 : mtl_finish(&d, lx->file, s, e);
}

/* Load one mtllib file; open errors are reported at the obj's line. */
static int mtl_load(const char *path, const char *efile, int eline, struct scene *s, struct err *e)
{
    char *text;
    struct lex *lx;
    int r;
    if (obj_read_text(path, &text, efile, eline, e))
        return -1;
    lx = (struct lex *)malloc(sizeof *lx);
    if (!lx) {
        free(text);
        return err_oom(e, efile, eline, "the OBJ reader", sizeof *lx);
    }
    lex_init(lx, text, path);
    r = lex_check_text(text, strlen(text), path, e) ? -1 : mtl_parse(lx, s, e);
    free(lx);
    free(text);
    return r;
}

/* ------------------------------------------------------------- OBJ */

struct obj_state {
    struct scene *s;
    struct lex *lx;
    int base;          /* scene index of this file's first vertex */
    int nv, nvt, nvn;  /* this file's v / vt / vn counts so far */
    int mat;           /* current usemtl, -1 before the first */
};

/* Faces before any usemtl: the shared grey material `default`. */
static int obj_default_mat(struct obj_state *rd, struct err *e)
{
    struct scene_material m;
    int i = scene_find_material(rd->s, "default");
    if (i >= 0)
        return i;
    memset(&m, 0, sizeof m);
    strcpy(m.name, "default");
    m.kind = MAT_DIFFUSE;
    m.color = v3(R(0.8), R(0.8), R(0.8));
    m.ior = 1;
    m.replaceable = 1;
    return scene_add_material(rd->s, &m, e);
}

static int obj_counted(struct obj_state *rd, int lo, int hi, const char *range, struct err *e)
{
    const struct lex *lx = rd->lx;
    int n = lx->ntok - 1;
    real v[7];
    if (n < lo || n > hi || (hi == 6 && n == 5))
        return err_set(e, lx->file, lx->lineno, "'%s' takes %s numbers, got %d", lx->tok[0],
                       range, n);
    return lex_reals(lx, 1, n, v, e);
}

static int obj_vertex(struct obj_state *rd, struct err *e)
{
    const struct lex *lx = rd->lx;
    real v[3];
    /* x y z, x y z w, or x y z r g b (vertex colours, as some tools write) */
    if (obj_counted(rd, 3, 6, "3, 4 or 6", e) || lex_reals(lx, 1, 3, v, e))
        return -1;
    if (scene_add_vert(rd->s, v3(v[0], v[1], v[2]), e) < 0)
        return err_at(e, lx->file, lx->lineno);
    rd->nv++;
    return 0;
}

static int obj_usemtl(struct obj_state *rd, struct err *e)
{
    const struct lex *lx = rd->lx;
    if (lx->ntok != 2)
        return err_set(e, lx->file, lx->lineno, "'usemtl' takes 1 name, got %d", lx->ntok - 1);
    rd->mat = scene_find_material(rd->s, lx->tok[1]);
    if (rd->mat >= 0)
        return 0;
    /* As other OBJ readers do: a name no mtllib defined (or no mtllib at
     * all, the commonest case in the wild) renders in the default grey. */
    err_warn(&rd->s->warnings, "usemtl", lx->file, lx->lineno,
             "material '%s' is not defined (no mtllib defines it): using the default material "
             "(diffuse grey 0.8)",
             QTOK(lx, 1));
    if ((rd->mat = obj_default_mat(rd, e)) < 0)
        return err_at(e, lx->file, lx->lineno);
    return 0;
}

static int obj_mtllib(struct obj_state *rd, struct err *e)
{
    const struct lex *lx = rd->lx;
    char *path;
    int k, r;
    if (lx->ntok < 2)
        return err_set(e, lx->file, lx->lineno, "'mtllib' needs at least 1 file name");
    for (k = 1; k < lx->ntok; k++) {
        if (!(path = obj_path_join(lx->file, lx->tok[k])))
            return err_oom(e, lx->file, lx->lineno, "an mtllib path",
                           strlen(lx->file) + strlen(lx->tok[k]) + 1);
        r = mtl_load(path, lx->file, lx->lineno, rd->s, e);
        free(path);
        if (r)
            return -1;
    }
    return 0;
}

/* Statements that carry nothing mcpm renders (groups, smoothing, lines,
 * points, display attributes). */
static int obj_ignored(const char *k)
{
    static const char *const names[] = {"vp", "l", "p", "o", "g", "s", "mg", "bevel", "c_interp",
                                        "d_interp", "lod", "usemap", "maplib", "shadow_obj",
                                        "trace_obj"};
    size_t i;
    for (i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strcmp(k, names[i]) == 0)
            return 1;
    return 0;
}

static int obj_statement(struct obj_state *rd, struct err *e)
{
    const struct lex *lx = rd->lx;
    const char *k = lx->tok[0];
    if (strcmp(k, "v") == 0)
        return obj_vertex(rd, e);
    if (strcmp(k, "vt") == 0) {
        if (obj_counted(rd, 1, 3, "1 to 3", e))
            return -1;
        rd->nvt++;
        return 0;
    }
    if (strcmp(k, "vn") == 0) {
        if (obj_counted(rd, 3, 3, "3", e))
            return -1;
        rd->nvn++;
        return 0;
    }
    if (strcmp(k, "f") == 0) {
        if (rd->mat < 0 && (rd->mat = obj_default_mat(rd, e)) < 0)
            return err_at(e, lx->file, lx->lineno);
        return lex_face(lx, rd->nv, rd->nvt, rd->nvn, NULL, rd->base, rd->mat, rd->s, e);
    }
    if (strcmp(k, "usemtl") == 0)
        return obj_usemtl(rd, e);
    if (strcmp(k, "mtllib") == 0)
        return obj_mtllib(rd, e);
    if (obj_ignored(k))
        return 0;
    return err_set(e, lx->file, lx->lineno, "unsupported obj statement '%s'", QTOK(lx, 0));
}

int obj_load_text(const char *text, const char *name, struct scene *s, struct err *e)
{
    struct obj_state rd;
    int r;
    memset(&rd, 0, sizeof rd);
    rd.s = s;
    rd.base = s->nverts;
    rd.mat = -1;
    if (lex_check_text(text, strlen(text), name, e))
        return -1;
    rd.lx = (struct lex *)malloc(sizeof *rd.lx);
    if (!rd.lx)
        return err_oom(e, name, 0, "the OBJ reader", sizeof *rd.lx);
    lex_init(rd.lx, text, name);
    while ((r = lex_next(rd.lx, e)) == 1)
        if (obj_statement(&rd, e))
            break;
    free(rd.lx);
    return r == 0 ? 0 : -1;
}

int obj_load(const char *path, struct scene *s, struct err *e)
{
    char *text;
    int r;
    if (obj_read_text(path, &text, NULL, 0, e))
        return -1;
    r = obj_load_text(text, path, s, e);
    free(text);
    return r;
}
