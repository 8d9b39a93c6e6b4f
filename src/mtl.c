/* mtl.c -- see mtl.h.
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

#include "lex.h"
#include "mtl.h"
#include "obj.h"

/* Token i as a message quotes it (bounded: lex_quote). */
#define QTOK(lx, i) lex_quote((lx)->tok[i], &(struct lex_quoted){""})

/* Raw values of one newmtl block; defaults follow the MTL specification
 * where it gives them, and "not present" elsewhere. */
enum mtl_said_key { SAID_KD, SAID_KS, SAID_TF, SAID_NI, SAID_D, SAID_TR, SAID_N };

/* A statement as written, for the material's notes. */
struct mtl_said {
    int line;    /* 0: not given */
    char text[64];
};

struct mtl_def {
    char name[SCENE_NAME_MAX];
    int file;    /* the MTL file's index in scene.files */
    int first_note; /* the block's pending notes (mat -2) start here */
    struct mtl_said said[SAID_N]; /* Kd Ks Tf Ni d Tr: ignored or not by the kind */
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
    m->at.file = d->file;
    m->at.line = d->line;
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
static int mtl_notes(const struct mtl_def *d, int i, int lost, const char *file,
                     struct scene *s, struct err *e)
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
    if (lost) {
        char note[SCENE_NOTE_MAX];
        snprintf(note, sizeof note, "changed: %.16s mapped to %.32s: %.100s", il, what[m->kind],
                 text); /* cut to fit, as every note is */
        if (scene_add_note(s, -2, d->file, d->line, note, e) < 0)
            return -1;
    }
    mtl_own_kind(&s->warnings, "Ka", i, kind);
    if (d->ka_line && v3_is_zero(d->ke) && (d->ka.x > 1 || d->ka.y > 1 || d->ka.z > 1))
        err_warn(&s->warnings, kind, file, d->ka_line,
                 "material '%s' has Ka %g %g %g and no Ke: Ka is ambient reflectance, not "
                 "emission, so it emits nothing; for a lamp add Ke, or redefine it in the "
                 "scene (material %s emissive R G B)",
                 m->name, (double)d->ka.x, (double)d->ka.y, (double)d->ka.z, m->name);
    return 0;
}

static int mat_same(const struct scene_material *a, const struct scene_material *b)
{
    return a->kind == b->kind && a->ior == b->ior && a->two_sided == b->two_sided &&
           a->color.x == b->color.x && a->color.y == b->color.y && a->color.z == b->color.z &&
           a->emission.x == b->emission.x && a->emission.y == b->emission.y &&
           a->emission.z == b->emission.z;
}

/* The statements whose use depends on the kind the mapping chose, noted
 * (pending) where the kind leaves them unused: a colour or a transparency
 * that asks for nothing (zero, Tf 1, d 1) is not noted. */
static int mtl_kind_notes(const struct mtl_def *d, const struct scene_material *m,
                          struct scene *s, struct err *e)
{
    int unused[SAID_N], k;
    char text[SCENE_NOTE_MAX];
    unused[SAID_KD] = m->kind != MAT_DIFFUSE && !v3_is_zero(clamp3(d->kd));
    unused[SAID_KS] = m->kind != MAT_MIRROR && !v3_is_zero(clamp3(d->ks));
    unused[SAID_TF] = m->kind != MAT_GLASS && !(d->tf.x == 1 && d->tf.y == 1 && d->tf.z == 1);
    unused[SAID_NI] = m->kind != MAT_GLASS;
    unused[SAID_D] = m->kind != MAT_GLASS && d->d < 1;
    unused[SAID_TR] = d->have_d || (m->kind != MAT_GLASS && d->tr > 0);
    for (k = 0; k < SAID_N; k++)
        if (d->said[k].line && unused[k]) {
            snprintf(text, sizeof text, "ignored: %s", d->said[k].text);
            if (scene_add_note(s, -2, d->file, d->said[k].line, text, e) < 0)
                return -1;
        }
    return 0;
}

/* The block's pending notes go to material i, or (i < 0) are dropped. */
static void mtl_settle_notes(const struct mtl_def *d, int i, struct scene *s)
{
    int k;
    if (i < 0) {
        s->nnotes = d->first_note;
        return;
    }
    for (k = d->first_note; k < s->nnotes; k++)
        if (s->notes[k].mat == -2)
            s->notes[k].mat = i;
}

/* Close the current definition: add it, or accept an identical twin; a
 * material the scene file defined wins over the MTL's. */
static int mtl_finish(const struct mtl_def *d, const char *file, struct scene *s, struct err *e)
{
    struct scene_material m;
    char text[SCENE_NOTE_MAX];
    int old, i, lost;
    if (!d->name[0])
        return 0;
    mtl_convert(d, &m, &lost);
    old = scene_find_material(s, m.name);
    if (old >= 0) {
        mtl_settle_notes(d, -1, s);
        if (s->mats[old].replaceable)
            return mat_same(&s->mats[old], &m) ? 0
                   : err_set(e, file, d->line, "material '%s' already defined", m.name);
        err_warn(&s->warnings, "override", file, d->line,
                 "material '%s' is defined by the scene: this definition is not used", m.name);
        snprintf(text, sizeof text, "not used: newmtl %s (the scene's definition wins)", m.name);
        return scene_add_note(s, old, d->file, d->line, text, e) < 0 ? err_at(e, file, d->line)
                                                                    : 0;
    }
    if ((i = scene_add_material(s, &m, e)) < 0 || mtl_kind_notes(d, &m, s, e) ||
        mtl_notes(d, i, lost, file, s, e))
        return err_at(e, file, d->line);
    mtl_settle_notes(d, i, s);
    return 0;
}

static void mtl_reset(struct mtl_def *d, const char *name, int line, int file, int first_note)
{
    memset(d, 0, sizeof *d);
    strcpy(d->name, name);
    d->line = line;
    d->file = file;
    d->first_note = first_note;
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
    return d->illum < 0;
}

/* One statement inside a newmtl block: 0 read, 1 read and ignored (its
 * value is not used whatever the kind), -1 malformed. */
static int mtl_statement(const struct lex *lx, struct mtl_def *d, struct err_warnings *w,
                         struct err *e)
{
    const char *k = lx->tok[0];
    int r = mtl_unmodelled(lx, w, e);
    if (r)
        return r;
    if (strcmp(k, "Kd") == 0)
        return mtl_color(lx, &d->kd, e);
    if (strcmp(k, "Ks") == 0)
        return mtl_color(lx, &d->ks, e);
    if (strcmp(k, "Tf") == 0)
        return mtl_color(lx, &d->tf, e);
    if (strcmp(k, "Ka") == 0) { /* ambient: nothing in mcpm uses it */
        d->ka_line = lx->lineno;
        return mtl_color(lx, &d->ka, e) ? -1 : 1;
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
        return 1;
    /* as tinyobjloader and Blender do: a statement of no standard (an
     * exporter's own) is skipped, once per kind with a warning */
    return MTL_WARN(w, lx, k, "unknown mtl statement '%s' in material '%s': skipped",
                    QTOK(lx, 0), d->name);
}

/* The statement as written (tokens joined by one space, bounded). */
static void mtl_text(const struct lex *lx, char *out, size_t n)
{
    int i;
    out[0] = '\0';
    for (i = 0; i < lx->ntok && strlen(out) + 1 < n; i++)
        snprintf(out + strlen(out), n - strlen(out), "%s%s", i ? " " : "", lx->tok[i]);
}

/* After a statement: a pending note if it was ignored; else, if its use
 * depends on the kind, what it said (mtl_kind_notes decides at the end). */
static int mtl_said(const struct lex *lx, struct mtl_def *d, int ignored, struct scene *s,
                    struct err *e)
{
    static const char *const keys[SAID_N] = {"Kd", "Ks", "Tf", "Ni", "d", "Tr"};
    char text[SCENE_NOTE_MAX];
    int k;
    if (ignored) {
        memcpy(text, "ignored: ", 10);
        mtl_text(lx, text + 9, sizeof text - 9);
        return scene_add_note(s, -2, d->file, lx->lineno, text, e) < 0 ? -1 : 0;
    }
    for (k = 0; k < SAID_N; k++)
        if (strcmp(lx->tok[0], keys[k]) == 0) {
            d->said[k].line = lx->lineno;
            mtl_text(lx, d->said[k].text, sizeof d->said[k].text);
        }
    return 0;
}

static int mtl_parse(struct lex *lx, int file, struct scene *s, struct err *e)
{
    struct mtl_def d;
    int r, k;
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
            mtl_reset(&d, lx->tok[1], lx->lineno, file, s->nnotes);
        } else if (!d.name[0]) {
            return err_set(e, lx->file, lx->lineno, "'%s' before 'newmtl'", QTOK(lx, 0));
        } else if ((k = mtl_statement(lx, &d, &s->warnings, e)) < 0 ||
                   mtl_said(lx, &d, k, s, e)) {
            return -1;
        }
    }
    return r < 0 ? -1 : mtl_finish(&d, lx->file, s, e);
}

/* Load one mtllib file; open errors are reported at the obj's line. */
int mtl_load(const char *path, const char *efile, int eline, struct scene *s, struct err *e)
{
    char *text;
    struct lex *lx;
    int r, file;
    if (obj_read_text(path, &text, efile, eline, e))
        return -1;
    lx = (struct lex *)malloc(sizeof *lx);
    if (!lx) {
        free(text);
        return err_oom(e, efile, eline, "the OBJ reader", sizeof *lx);
    }
    lex_init(lx, text, path);
    if ((file = scene_add_file(s, path, e)) < 0)
        r = err_at(e, efile, eline);
    else
        r = lex_check_text(text, strlen(text), path, e) ? -1 : mtl_parse(lx, file, s, e);
    free(lx);
    free(text);
    return r;
}
