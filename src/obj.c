/* obj.c -- see obj.h.
 *
 * Two layers.  The lexer (obj_lex_*) copies one line at a time into the
 * caller's struct obj_lexer and splits it in place into tokens: no
 * allocation, and the only limit is OBJ_LINE_MAX, checked before copying,
 * so an overlong line is an error and never an overflow.  The importer
 * (obj_load_text) keeps the counts of the obj's own `v`, `vt`, `vn` lines.
 * An .obj cannot include anything, so its vertices are contiguous in
 * scene.verts from `base` (= nverts when the import started): local vertex
 * k is scene vertex base + k.
 *
 * MTL materials are collected as raw statement values (struct mtl_def) and
 * converted to one of the three mcpm kinds when the next `newmtl` or the
 * end of the file closes the definition; mtl_convert() is the mapping table
 * of docs/scene-format.md in code.
 */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "obj.h"

#define OBJ_FILE_MAX (1L << 30) /* refuse to slurp more than 1 GiB */

/* ---------------------------------------------------------------- lexer */

int obj_err_at(struct err *e, const char *file, int line)
{
    size_t n;
    if (!e)
        return -1;
    n = file ? strlen(file) : 0;
    if (n >= sizeof e->file)
        n = sizeof e->file - 1;
    memmove(e->file, file ? file : "", n);
    e->file[n] = '\0';
    e->line = line;
    return -1;
}

static int lex_space(int c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

void obj_lex_init(struct obj_lexer *lx, const char *text, const char *file)
{
    const unsigned char *u = (const unsigned char *)text;
    /* Tolerate the UTF-8 byte-order mark some Windows editors write. */
    lx->p = (u[0] == 0xEF && u[1] == 0xBB && u[2] == 0xBF) ? text + 3 : text;
    lx->file = file;
    lx->lineno = 0;
    lx->ntok = 0;
}

/* Split lx->buf in place; `#` starts a comment anywhere on the line. */
static void lex_split(struct obj_lexer *lx)
{
    char *s = lx->buf;
    lx->ntok = 0;
    for (;;) {
        while (lex_space((unsigned char)*s))
            s++;
        if (*s == '\0' || *s == '#' || lx->ntok == OBJ_TOK_MAX)
            return;
        lx->tok[lx->ntok++] = s;
        while (*s && *s != '#' && !lex_space((unsigned char)*s))
            s++;
        if (*s == '#') {
            *s = '\0';
            return;
        }
        if (*s)
            *s++ = '\0';
    }
}

int obj_lex_next(struct obj_lexer *lx, struct err *e)
{
    while (*lx->p) {
        const char *q = lx->p;
        size_t n = 0;
        while (q[n] && q[n] != '\n')
            n++;
        lx->lineno++;
        lx->p = q[n] ? q + n + 1 : q + n;
        if (n > 0 && q[n - 1] == '\r')
            n--; /* CRLF line ending */
        if (n > OBJ_LINE_MAX)
            return err_set(e, lx->file, lx->lineno, "line too long (more than %d characters)",
                           OBJ_LINE_MAX);
        memcpy(lx->buf, q, n);
        lx->buf[n] = '\0';
        lex_split(lx);
        if (lx->ntok > 0)
            return 1;
    }
    return 0;
}

/* Is every character of t in `set` (and t non-empty)? */
static int lex_all_in(const char *t, const char *set) { return t[0] && t[strspn(t, set)] == '\0'; }

int obj_lex_real(const struct obj_lexer *lx, int i, real *out, struct err *e)
{
    const char *t = lx->tok[i];
    char *end;
    double d;
    /* strtod also takes "nan", "inf" and hex floats; a scene number is
     * decimal, so look at the characters first. */
    if (!lex_all_in(t, "0123456789+-.eE"))
        return err_set(e, lx->file, lx->lineno, "number expected, got '%s'", t);
    errno = 0;
    d = strtod(t, &end);
    if (end == t || *end != '\0')
        return err_set(e, lx->file, lx->lineno, "number expected, got '%s'", t);
    if (!isfinite(d) || fabs(d) > OBJ_NUM_MAX)
        return err_set(e, lx->file, lx->lineno,
                       "number out of range '%s' (magnitude must be <= " OBJ_NUM_MAX_TEXT ")", t);
    *out = (real)d; /* tiny values may round to 0: harmless */
    return 0;
}

int obj_lex_reals(const struct obj_lexer *lx, int first, int n, real *out, struct err *e)
{
    int k;
    for (k = 0; k < n; k++)
        if (obj_lex_real(lx, first + k, &out[k], e))
            return -1;
    return 0;
}

int obj_lex_int(const struct obj_lexer *lx, int i, long *out, struct err *e)
{
    const char *t = lx->tok[i];
    char *end;
    long v;
    if (!lex_all_in(t, "0123456789+-"))
        return err_set(e, lx->file, lx->lineno, "integer expected, got '%s'", t);
    errno = 0;
    v = strtol(t, &end, 10);
    if (end == t || *end != '\0')
        return err_set(e, lx->file, lx->lineno, "integer expected, got '%s'", t);
    if (errno == ERANGE || v > 2147483647L || v < -2147483647L)
        return err_set(e, lx->file, lx->lineno, "integer out of range '%s'", t);
    *out = v;
    return 0;
}

/* --------------------------------------------------------------- faces */

/* Split "i", "i/t", "i//n", "i/t/n" into idx[0..2] (has[k] set when present). */
static int face_split(const char *t, long idx[3], int has[3])
{
    const char *p = t;
    int part, nslash = 0;
    for (part = 0; part < 3; part++) {
        has[part] = 0;
        idx[part] = 0;
    }
    for (part = 0; part < 3; part++) {
        if (isdigit((unsigned char)p[0]) ||
            ((p[0] == '-' || p[0] == '+') && isdigit((unsigned char)p[1]))) {
            char *end;
            errno = 0;
            idx[part] = strtol(p, &end, 10);
            if (errno == ERANGE) /* keep the sign; surely out of range */
                idx[part] = idx[part] < 0 ? -0x7fffffffL : 0x7fffffffL;
            has[part] = 1;
            p = end;
        }
        if (*p != '/')
            break;
        nslash++;
        p++;
    }
    if (*p != '\0' || !has[0] || nslash > 2 || (nslash == 1 && !has[1]) || (nslash == 2 && !has[2]))
        return -1;
    return 0;
}

/* 1-based or negative (relative) index i among n items -> 0-based, or -1. */
static long face_resolve(long i, int n)
{
    if (i > 0 && i <= n)
        return i - 1;
    if (i < 0 && -i <= n)
        return n + i;
    return -1;
}

/* Token k of the face line -> local vertex index (range-checks t and n). */
static int face_index(const struct obj_lexer *lx, int k, int nv, int nvt, int nvn, int *out,
                      struct err *e)
{
    const char *t = lx->tok[k];
    long idx[3], r;
    int has[3];
    if (face_split(t, idx, has))
        return err_set(e, lx->file, lx->lineno, "face index expected, got '%s'", t);
    if (idx[0] == 0 || (has[1] && idx[1] == 0) || (has[2] && idx[2] == 0))
        return err_set(e, lx->file, lx->lineno, "face index 0 is invalid (indices start at 1) in '%s'", t);
    if (has[1] && nvt >= 0 && face_resolve(idx[1], nvt) < 0)
        return err_set(e, lx->file, lx->lineno,
                       "texture index %ld out of range (have %d texture coordinates)", idx[1], nvt);
    if (has[2] && nvn >= 0 && face_resolve(idx[2], nvn) < 0)
        return err_set(e, lx->file, lx->lineno, "normal index %ld out of range (have %d normals)",
                       idx[2], nvn);
    r = face_resolve(idx[0], nv);
    if (r < 0)
        return err_set(e, lx->file, lx->lineno, "face index %ld out of range (have %d vertices)",
                       idx[0], nv);
    *out = (int)r;
    return 0;
}

/* Append triangle (a,b,c) unless its normal cannot be formed: a zero (or
 * underflowing) cross product means zero area [scene.h invariant]. */
static int face_add(struct scene *s, int a, int b, int c, int mat, struct err *e)
{
    vec3 n = v3_cross(v3_sub(s->verts[b], s->verts[a]), v3_sub(s->verts[c], s->verts[a]));
    if (v3_dot(n, n) == 0)
        return 0;
    return scene_add_tri(s, a, b, c, mat, e) < 0 ? -1 : 0;
}

int obj_lex_face(const struct obj_lexer *lx, int nv, int nvt, int nvn, const int *map, int base,
                 int mat, struct scene *s, struct err *e)
{
    int k, first, prev, cur;
    if (lx->ntok < 4)
        return err_set(e, lx->file, lx->lineno, "'%s' needs at least 3 vertices, got %d",
                       lx->tok[0], lx->ntok - 1);
    /* Validate every index before adding anything, so a bad line adds no
     * triangle. */
    for (k = 1; k < lx->ntok; k++)
        if (face_index(lx, k, nv, nvt, nvn, &cur, e))
            return -1;
    face_index(lx, 1, nv, nvt, nvn, &first, e);
    face_index(lx, 2, nv, nvt, nvn, &prev, e);
    first = map ? map[first] : base + first;
    prev = map ? map[prev] : base + prev;
    for (k = 3; k < lx->ntok; k++) {
        face_index(lx, k, nv, nvt, nvn, &cur, e);
        cur = map ? map[cur] : base + cur;
        if (face_add(s, first, prev, cur, mat, e))
            return obj_err_at(e, lx->file, lx->lineno);
        prev = cur;
    }
    return 0;
}

/* ------------------------------------------------------------ files */

int obj_read_text(const char *path, char **text, const char *efile, int eline, struct err *e)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL, *nul;
    size_t len = 0, cap = 0;
    *text = NULL;
    if (!f)
        return err_set(e, efile, eline, "cannot open '%s': %s", path, strerror(errno));
    for (;;) {
        size_t got;
        if (cap - len < 65536) {
            char *nb;
            if (cap > (size_t)OBJ_FILE_MAX) {
                free(buf);
                fclose(f);
                return err_set(e, efile, eline, "'%s' is too large", path);
            }
            cap = cap ? cap * 2 : 65536 * 2;
            nb = (char *)realloc(buf, cap + 1);
            if (!nb) {
                free(buf);
                fclose(f);
                return err_set(e, efile, eline, "out of memory reading '%s'", path);
            }
            buf = nb;
        }
        errno = 0;
        got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0)
            break;
    }
    if (ferror(f)) {
        int er = errno;
        free(buf);
        fclose(f);
        return err_set(e, efile, eline, "cannot read '%s': %s", path,
                       er ? strerror(er) : "read error");
    }
    fclose(f);
    buf[len] = '\0';
    nul = (char *)memchr(buf, '\0', len);
    if (nul) {
        int line = 1;
        const char *q;
        for (q = buf; q < nul; q++)
            line += *q == '\n';
        free(buf);
        return err_set(e, path, line, "nul byte in file");
    }
    *text = buf;
    return 0;
}

int obj_path_join(char *out, size_t n, const char *base, const char *rel)
{
    const char *slash = strrchr(base, '/');
    size_t dl = (rel[0] != '/' && slash) ? (size_t)(slash - base) + 1 : 0;
    size_t rl = strlen(rel);
    if (dl + rl + 1 > n)
        return -1;
    memcpy(out, base, dl);
    memcpy(out + dl, rel, rl + 1);
    return 0;
}

/* ------------------------------------------------------------- MTL */

/* Raw values of one newmtl block; defaults follow the MTL specification
 * where it gives them, and "not present" elsewhere. */
struct mtl_def {
    char name[SCENE_NAME_MAX];
    int line; /* of the newmtl statement: where a clash is reported */
    vec3 kd, ks, ke, tf;
    real ni, d, tr;
    long illum; /* -1: not given */
};

static real clamp01(real x) { return x < 0 ? 0 : x > 1 ? 1 : x; }
static vec3 clamp3(vec3 c) { return v3(clamp01(c.x), clamp01(c.y), clamp01(c.z)); }

/* The documented MTL -> mcpm mapping (docs/scene-format.md): precedence
 * glass-by-illum, mirror-by-illum, glass-by-dissolve, mirror-by-Ks, diffuse. */
static void mtl_convert(const struct mtl_def *d, struct scene_material *m)
{
    int glass_illum = d->illum == 4 || d->illum == 6 || d->illum == 7;
    int see_through = d->d < 1 || d->tr > 0;
    int ks_only = !v3_is_zero(clamp3(d->ks)) && v3_is_zero(clamp3(d->kd));
    memset(m, 0, sizeof *m);
    memcpy(m->name, d->name, sizeof m->name);
    m->emission = d->ke;
    m->ior = 1;
    if (glass_illum || (d->illum != 3 && see_through)) {
        m->kind = MAT_GLASS;
        m->color = clamp3(d->tf);
        m->ior = d->ni >= 1 ? d->ni : R(1.5); /* Ni absent/0/<1: a typical glass */
    } else if (d->illum == 3 || ks_only) {
        m->kind = MAT_MIRROR;
        m->color = clamp3(d->ks);
    } else {
        m->kind = MAT_DIFFUSE;
        m->color = clamp3(d->kd);
    }
}

static int mat_same(const struct scene_material *a, const struct scene_material *b)
{
    return a->kind == b->kind && a->ior == b->ior && a->two_sided == b->two_sided &&
           a->color.x == b->color.x && a->color.y == b->color.y && a->color.z == b->color.z &&
           a->emission.x == b->emission.x && a->emission.y == b->emission.y &&
           a->emission.z == b->emission.z;
}

/* Close the current definition: add it, or accept an identical twin. */
static int mtl_finish(const struct mtl_def *d, const char *file, struct scene *s, struct err *e)
{
    struct scene_material m;
    int old;
    if (!d->name[0])
        return 0;
    mtl_convert(d, &m);
    old = scene_find_material(s, m.name);
    if (old >= 0) {
        if (mat_same(&s->mats[old], &m))
            return 0;
        return err_set(e, file, d->line, "material '%s' already defined", m.name);
    }
    if (scene_add_material(s, &m, e) < 0)
        return obj_err_at(e, file, d->line);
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
static int mtl_color(const struct obj_lexer *lx, vec3 *c, struct err *e)
{
    real v[3];
    if (lx->ntok != 2 && lx->ntok != 4)
        return err_set(e, lx->file, lx->lineno, "'%s' takes 1 or 3 numbers, got %d", lx->tok[0],
                       lx->ntok - 1);
    if (obj_lex_reals(lx, 1, lx->ntok - 1, v, e))
        return -1;
    *c = lx->ntok == 2 ? v3(v[0], v[0], v[0]) : v3(v[0], v[1], v[2]);
    return 0;
}

static int mtl_one(const struct obj_lexer *lx, real *x, struct err *e)
{
    if (lx->ntok != 2)
        return err_set(e, lx->file, lx->lineno, "'%s' takes 1 number, got %d", lx->tok[0],
                       lx->ntok - 1);
    return obj_lex_real(lx, 1, x, e);
}

/* Statements read for their meaning elsewhere or deliberately ignored. */
static int mtl_ignored(const char *k)
{
    static const char *const names[] = {"Ka", "Ns", "sharpness", "bump", "disp", "decal", "refl",
                                        "Pr", "Pm", "Ps", "Pc", "Pcr", "aniso", "anisor", "norm"};
    size_t i;
    if (strncmp(k, "map_", 4) == 0)
        return 1;
    for (i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strcmp(k, names[i]) == 0)
            return 1;
    return 0;
}

/* One statement inside a newmtl block. */
static int mtl_statement(const struct obj_lexer *lx, struct mtl_def *d, struct err *e)
{
    const char *k = lx->tok[0];
    if (strcmp(k, "Kd") == 0)
        return mtl_color(lx, &d->kd, e);
    if (strcmp(k, "Ks") == 0)
        return mtl_color(lx, &d->ks, e);
    if (strcmp(k, "Tf") == 0)
        return mtl_color(lx, &d->tf, e);
    if (strcmp(k, "Ke") == 0) {
        int i;
        if (mtl_color(lx, &d->ke, e))
            return -1;
        for (i = 1; i < lx->ntok; i++) { /* name the offending token */
            real x;
            obj_lex_real(lx, i, &x, e);
            if (x < 0)
                return err_set(e, lx->file, lx->lineno, "'Ke' must be >= 0 (got %s)", lx->tok[i]);
        }
        return 0;
    }
    if (strcmp(k, "Ni") == 0)
        return mtl_one(lx, &d->ni, e);
    if (strcmp(k, "d") == 0)
        return mtl_one(lx, &d->d, e);
    if (strcmp(k, "Tr") == 0)
        return mtl_one(lx, &d->tr, e);
    if (strcmp(k, "illum") == 0) {
        if (lx->ntok != 2)
            return err_set(e, lx->file, lx->lineno, "'illum' takes 1 number, got %d", lx->ntok - 1);
        if (obj_lex_int(lx, 1, &d->illum, e))
            return -1;
        if (d->illum < 0 || d->illum > 10)
            return err_set(e, lx->file, lx->lineno, "illum must be in 0..10 (got %s)", lx->tok[1]);
        return 0;
    }
    if (mtl_ignored(k))
        return 0;
    return err_set(e, lx->file, lx->lineno, "unknown mtl statement '%s'", k);
}

static int mtl_parse(struct obj_lexer *lx, struct scene *s, struct err *e)
{
    struct mtl_def d;
    int r;
    d.name[0] = '\0';
    while ((r = obj_lex_next(lx, e)) == 1) {
        if (strcmp(lx->tok[0], "newmtl") == 0) {
            if (lx->ntok != 2)
                return err_set(e, lx->file, lx->lineno, "'newmtl' takes 1 name, got %d",
                               lx->ntok - 1);
            if (strlen(lx->tok[1]) >= SCENE_NAME_MAX)
                return err_set(e, lx->file, lx->lineno,
                               "material name '%s' too long (max %d characters)", lx->tok[1],
                               SCENE_NAME_MAX - 1);
            if (mtl_finish(&d, lx->file, s, e))
                return -1;
            mtl_reset(&d, lx->tok[1], lx->lineno);
        } else if (!d.name[0]) {
            return err_set(e, lx->file, lx->lineno, "'%s' before 'newmtl'", lx->tok[0]);
        } else if (mtl_statement(lx, &d, e)) {
            return -1;
        }
    }
    return r < 0 ? -1 : mtl_finish(&d, lx->file, s, e);
}

/* Load one mtllib file; open errors are reported at the obj's line. */
static int mtl_load(const char *path, const char *efile, int eline, struct scene *s, struct err *e)
{
    char *text;
    struct obj_lexer *lx;
    int r;
    if (obj_read_text(path, &text, efile, eline, e))
        return -1;
    lx = (struct obj_lexer *)malloc(sizeof *lx);
    if (!lx) {
        free(text);
        return err_set(e, efile, eline, "out of memory");
    }
    obj_lex_init(lx, text, path);
    r = mtl_parse(lx, s, e);
    free(lx);
    free(text);
    return r;
}

/* ------------------------------------------------------------- OBJ */

struct obj_state {
    struct scene *s;
    struct obj_lexer *lx;
    int base;          /* scene index of this file's first vertex */
    int nv, nvt, nvn;  /* this file's v / vt / vn counts so far */
    int mat;           /* current usemtl, -1 before the first */
};

/* Faces before any usemtl: the shared grey material `default`. */
static int obj_default_mat(struct obj_state *st, struct err *e)
{
    struct scene_material m;
    int i = scene_find_material(st->s, "default");
    if (i >= 0)
        return i;
    memset(&m, 0, sizeof m);
    strcpy(m.name, "default");
    m.kind = MAT_DIFFUSE;
    m.color = v3(R(0.8), R(0.8), R(0.8));
    m.ior = 1;
    return scene_add_material(st->s, &m, e);
}

static int obj_counted(struct obj_state *st, int lo, int hi, const char *range, struct err *e)
{
    const struct obj_lexer *lx = st->lx;
    int n = lx->ntok - 1;
    real v[7];
    if (n < lo || n > hi || (hi == 6 && n == 5))
        return err_set(e, lx->file, lx->lineno, "'%s' takes %s numbers, got %d", lx->tok[0],
                       range, n);
    return obj_lex_reals(lx, 1, n, v, e);
}

static int obj_vertex(struct obj_state *st, struct err *e)
{
    const struct obj_lexer *lx = st->lx;
    real v[3];
    /* x y z, x y z w, or x y z r g b (vertex colours, as some tools write) */
    if (obj_counted(st, 3, 6, "3, 4 or 6", e) || obj_lex_reals(lx, 1, 3, v, e))
        return -1;
    if (scene_add_vert(st->s, v3(v[0], v[1], v[2]), e) < 0)
        return obj_err_at(e, lx->file, lx->lineno);
    st->nv++;
    return 0;
}

static int obj_usemtl(struct obj_state *st, struct err *e)
{
    const struct obj_lexer *lx = st->lx;
    if (lx->ntok != 2)
        return err_set(e, lx->file, lx->lineno, "'usemtl' takes 1 name, got %d", lx->ntok - 1);
    st->mat = scene_find_material(st->s, lx->tok[1]);
    if (st->mat < 0)
        return err_set(e, lx->file, lx->lineno, "unknown material '%s'", lx->tok[1]);
    return 0;
}

static int obj_mtllib(struct obj_state *st, struct err *e)
{
    const struct obj_lexer *lx = st->lx;
    char path[ERR_FILE_MAX];
    int k;
    if (lx->ntok < 2)
        return err_set(e, lx->file, lx->lineno, "'mtllib' needs at least 1 file name");
    for (k = 1; k < lx->ntok; k++) {
        if (obj_path_join(path, sizeof path, lx->file, lx->tok[k]))
            return err_set(e, lx->file, lx->lineno, "path too long '%s'", lx->tok[k]);
        if (mtl_load(path, lx->file, lx->lineno, st->s, e))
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

static int obj_statement(struct obj_state *st, struct err *e)
{
    const struct obj_lexer *lx = st->lx;
    const char *k = lx->tok[0];
    if (strcmp(k, "v") == 0)
        return obj_vertex(st, e);
    if (strcmp(k, "vt") == 0) {
        if (obj_counted(st, 1, 3, "1 to 3", e))
            return -1;
        st->nvt++;
        return 0;
    }
    if (strcmp(k, "vn") == 0) {
        if (obj_counted(st, 3, 3, "3", e))
            return -1;
        st->nvn++;
        return 0;
    }
    if (strcmp(k, "f") == 0) {
        if (st->mat < 0 && (st->mat = obj_default_mat(st, e)) < 0)
            return obj_err_at(e, lx->file, lx->lineno);
        return obj_lex_face(lx, st->nv, st->nvt, st->nvn, NULL, st->base, st->mat, st->s, e);
    }
    if (strcmp(k, "usemtl") == 0)
        return obj_usemtl(st, e);
    if (strcmp(k, "mtllib") == 0)
        return obj_mtllib(st, e);
    if (obj_ignored(k))
        return 0;
    return err_set(e, lx->file, lx->lineno, "unsupported obj statement '%s'", k);
}

int obj_load_text(const char *text, const char *name, struct scene *s, struct err *e)
{
    struct obj_state st;
    int r;
    memset(&st, 0, sizeof st);
    st.s = s;
    st.base = s->nverts;
    st.mat = -1;
    st.lx = (struct obj_lexer *)malloc(sizeof *st.lx);
    if (!st.lx)
        return err_set(e, name, 0, "out of memory");
    obj_lex_init(st.lx, text, name);
    while ((r = obj_lex_next(st.lx, e)) == 1)
        if (obj_statement(&st, e))
            break;
    free(st.lx);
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
