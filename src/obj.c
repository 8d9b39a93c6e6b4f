/* obj.c -- see obj.h.
 *
 * Lines are cut and numbers read by lex.c.  The importer
 * (obj_load_text) keeps the counts of the obj's own `v`, `vt`, `vn` lines.
 * An .obj cannot include anything, so its vertices and normals are
 * contiguous in scene.verts and scene.normals from `base` and `nbase`:
 * local vertex k is scene vertex base + k, local normal k normal nbase + k.
 *
 * The mtllib files are read by mtl.c.  Materials read there (and the
 * default here) are `replaceable`: a scene file's definition of the name
 * wins, before or after the include.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io.h"
#include "lex.h"
#include "mtl.h"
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

/* ------------------------------------------------------------- OBJ */

struct obj_state {
    struct scene *s;
    struct lex *lx;
    int base, nbase;   /* scene index of this file's first vertex, first normal */
    int nv, nvt, nvn;  /* this file's v / vt / vn counts so far */
    int mat;           /* current usemtl, -1 before the first */
    int file;          /* its index in scene.files */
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
    m.replaceable = 1;
    m.at.file = st->file; /* the first face (or usemtl) that took it */
    m.at.line = st->lx->lineno;
    return scene_add_material(st->s, &m, e);
}

/* A statement of lo..hi numbers, read into v. */
static int obj_counted(struct obj_state *st, int lo, int hi, const char *range, real *v, struct err *e)
{
    const struct lex *lx = st->lx;
    int n = lx->ntok - 1;
    if (n < lo || n > hi || (hi == 6 && n == 5))
        return err_set(e, lx->file, lx->lineno, "'%s' takes %s numbers, got %d", lx->tok[0],
                       range, n);
    return lex_reals(lx, 1, n, v, e);
}

static int obj_vertex(struct obj_state *st, struct err *e)
{
    const struct lex *lx = st->lx;
    real v[6];
    /* x y z, x y z w, or x y z r g b (vertex colours, as some tools write) */
    if (obj_counted(st, 3, 6, "3, 4 or 6", v, e))
        return -1;
    if (scene_add_vert(st->s, v3(v[0], v[1], v[2]), e) < 0)
        return err_at(e, lx->file, lx->lineno);
    st->nv++;
    return 0;
}

static int obj_usemtl(struct obj_state *st, struct err *e)
{
    const struct lex *lx = st->lx;
    if (lx->ntok != 2)
        return err_set(e, lx->file, lx->lineno, "'usemtl' takes 1 name, got %d", lx->ntok - 1);
    st->mat = scene_find_material(st->s, lx->tok[1]);
    if (st->mat >= 0)
        return 0;
    /* As other OBJ readers do: a name no mtllib defined (or no mtllib at
     * all, the commonest case in the wild) renders in the default grey. */
    err_warn(&st->s->warnings, "usemtl", lx->file, lx->lineno,
             "material '%s' is not defined (no mtllib defines it): using the default material "
             "(diffuse grey 0.8)",
             QTOK(lx, 1));
    if ((st->mat = obj_default_mat(st, e)) < 0)
        return err_at(e, lx->file, lx->lineno);
    return 0;
}

static int obj_mtllib(struct obj_state *st, struct err *e)
{
    const struct lex *lx = st->lx;
    char *path;
    int k, r;
    if (lx->ntok < 2)
        return err_set(e, lx->file, lx->lineno, "'mtllib' needs at least 1 file name");
    for (k = 1; k < lx->ntok; k++) {
        if (!(path = obj_path_join(lx->file, lx->tok[k])))
            return err_oom(e, lx->file, lx->lineno, "an mtllib path",
                           strlen(lx->file) + strlen(lx->tok[k]) + 1);
        r = mtl_load(path, lx->file, lx->lineno, st->s, e);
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

/* A face: its triangles, and the line they were read at. */
static int obj_face(struct obj_state *st, struct err *e)
{
    const struct lex *lx = st->lx;
    int first = st->s->ntris;
    if (st->mat < 0 && (st->mat = obj_default_mat(st, e)) < 0)
        return err_at(e, lx->file, lx->lineno);
    if (lex_face(lx, st->nv, st->nvt, st->nvn, NULL, st->base, st->nbase, st->mat, st->s, e))
        return -1;
    return scene_note_tris(st->s, first, st->file, lx->lineno, e) ? err_at(e, lx->file, lx->lineno)
                                                                   : 0;
}

static int obj_statement(struct obj_state *st, struct err *e)
{
    const struct lex *lx = st->lx;
    const char *k = lx->tok[0];
    real v[3];
    if (strcmp(k, "v") == 0)
        return obj_vertex(st, e);
    if (strcmp(k, "vt") == 0 || strcmp(k, "vn") == 0) { /* vn: smooth shading */
        int vn = k[1] == 'n';
        if (obj_counted(st, vn ? 3 : 1, 3, vn ? "3" : "1 to 3", v, e))
            return -1;
        if (vn && scene_add_normal(st->s, v3(v[0], v[1], v[2]), e) < 0)
            return err_at(e, lx->file, lx->lineno);
        *(vn ? &st->nvn : &st->nvt) += 1;
        return 0;
    }
    if (strcmp(k, "f") == 0)
        return obj_face(st, e);
    if (strcmp(k, "usemtl") == 0)
        return obj_usemtl(st, e);
    if (strcmp(k, "mtllib") == 0)
        return obj_mtllib(st, e);
    if (obj_ignored(k))
        return 0;
    return err_set(e, lx->file, lx->lineno, "unsupported obj statement '%s'", QTOK(lx, 0));
}

int obj_load_text(const char *text, const char *name, struct scene *s, struct err *e)
{
    struct obj_state st;
    int r;
    memset(&st, 0, sizeof st);
    st.s = s;
    st.base = s->nverts;
    st.nbase = s->nnormals;
    st.mat = -1;
    if (lex_check_text(text, strlen(text), name, e))
        return -1;
    if ((st.file = scene_add_file(s, name, e)) < 0)
        return err_at(e, name, 0);
    st.lx = (struct lex *)malloc(sizeof *st.lx);
    if (!st.lx)
        return err_oom(e, name, 0, "the OBJ reader", sizeof *st.lx);
    lex_init(st.lx, text, name);
    while ((r = lex_next(st.lx, e)) == 1)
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
