/* parse.c -- see parse.h; the grammar is docs/scene-format.md.
 *
 * Layout: one struct parse_ctx per call (the include stack, scene-wide
 * flags) and one struct parse_file per file being read (its lexer, its
 * local->scene vertex map, its current material).  Each line is one
 * directive: the first token picks a handler from `directives`, which
 * checks the argument count, parses and range-checks every number, then
 * appends to the scene.  Every check happens before the scene is touched,
 * so a failing line adds nothing; the scene is freeable at any point.
 *
 * Vertex numbering is per file because an included .obj appends its own
 * vertices in between: `f 1 2 3` in a scene file must mean that file's
 * first three `v` lines, hence the map instead of a base offset.
 *
 * Include cycles are found by file identity (io_file_id) where the file
 * exists, by path text otherwise; PARSE_MAX_DEPTH bounds the rest.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io.h"
#include "lex.h"
#include "obj.h"
#include "overlap.h"
#include "parse.h"

#define PARSE_MAX_DEPTH 16

struct parse_id {
    int valid;             /* the OS told the file's identity */
    struct io_file_id id;
};

struct parse_ctx {
    struct scene *s;
    struct err *e;
    int depth;                                   /* files on the include stack */
    const char *names[PARSE_MAX_DEPTH]; /* their paths, outermost first (borrowed:
                                           each outlives its parse_text call) */
    struct parse_id ids[PARSE_MAX_DEPTH];
    int have_size;
};

struct parse_file {
    struct parse_ctx *c;
    struct lex *lx;
    int *map; /* local vertex k -> scene vertex map[k] */
    int nmap, cap_map;
    int mat;  /* current `use` material, -1 = none yet */
    int file; /* its index in scene.files */
};

/* Every message carries the current file and line. */
#define FAIL(f, ...) err_set((f)->c->e, (f)->lx->file, (f)->lx->lineno, __VA_ARGS__)
#define TOK(f, i) ((f)->lx->tok[i])
/* Token i as a message quotes it (bounded: lex_quote). */
#define QTOK(f, i) lex_quote(TOK(f, i), &(struct lex_quoted){""})
#define NARGS(f) ((f)->lx->ntok - 1)

static int parse_text(struct parse_ctx *c, const char *text, const char *name);
static int has_suffix(const char *p, const char *suf);

/* Argument count in [lo, hi]; `unit` names what is counted. */
static int want(struct parse_file *f, int lo, int hi, const char *unit)
{
    int n = NARGS(f);
    if (n >= lo && n <= hi)
        return 0;
    if (lo == hi)
        return FAIL(f, "'%s' takes %d %s, got %d", TOK(f, 0), lo, unit, n);
    return FAIL(f, "'%s' takes %d or %d %s, got %d", TOK(f, 0), lo, hi, unit, n);
}

static int nums(struct parse_file *f, int first, int n, real *out)
{
    return lex_reals(f->lx, first, n, out, f->c->e);
}

/* Token i in [lo, hi] (either end open), checked as written (lex_ranged). */
static int ranged(struct parse_file *f, int i, const char *what, const char *text, double lo,
                  double hi, int lo_open, int hi_open, real *out)
{
    struct lex_range r;
    r.lo = lo;
    r.hi = hi;
    r.lo_open = lo_open;
    r.hi_open = hi_open;
    r.what = what;
    r.text = text;
    return lex_ranged(f->lx, i, &r, out, f->c->e);
}

/* Three numbers from token `first`, each in [0,1] (unit01) or >= 0. */
static int color_arg(struct parse_file *f, int first, int unit01, const char *what, vec3 *out)
{
    real v[3];
    int k;
    if (nums(f, first, 3, v))
        return -1;
    for (k = 0; k < 3; k++)
        if (ranged(f, first + k, what, unit01 ? "in [0,1]" : ">= 0", 0, unit01 ? 1 : LEX_NUM_MAX,
                   0, 0, &v[k]))
            return -1;
    *out = v3(v[0], v[1], v[2]);
    return 0;
}

static int d_size(struct parse_file *f)
{
    long w, h;
    if (want(f, 2, 2, "numbers") || lex_int(f->lx, 1, &w, f->c->e) ||
        lex_int(f->lx, 2, &h, f->c->e))
        return -1;
    if (f->c->have_size)
        return FAIL(f, "size already defined");
    if (w <= 0 || h <= 0)
        return FAIL(f, "image size must be positive (got %ldx%ld)", w, h);
    if (w > SCENE_MAX_RES || h > SCENE_MAX_RES)
        return FAIL(f, "image size %ldx%ld exceeds %d", w, h, SCENE_MAX_RES);
    f->c->s->width = (int)w;
    f->c->s->height = (int)h;
    f->c->have_size = 1;
    return 0;
}

static int d_camera(struct parse_file *f)
{
    struct scene_camera cam;
    real v[10];
    if (want(f, 10, 10, "numbers") || nums(f, 1, 10, v))
        return -1;
    if (f->c->s->has_camera)
        return FAIL(f, "camera already defined");
    if (ranged(f, 10, "fov", "in (0, 180)", 0, 180, 1, 1, &v[9]))
        return -1;
    cam.eye = v3(v[0], v[1], v[2]);
    cam.look = v3(v[3], v[4], v[5]);
    cam.up = v3(v[6], v[7], v[8]);
    cam.fov_deg = v[9];
    if (scene_camera_check(&cam, f->c->e))
        return err_at(f->c->e, f->lx->file, f->lx->lineno);
    f->c->s->camera = cam;
    f->c->s->has_camera = 1;
    return 0;
}

static int is_mat_option(const char *t) { return strcmp(t, "emit") == 0 || strcmp(t, "twosided") == 0; }

/* Tokens from `first` up to the next material option keyword. */
static int count_plain(struct parse_file *f, int first)
{
    int k = first;
    while (k < f->lx->ntok && !is_mat_option(TOK(f, k)))
        k++;
    return k - first;
}

/* The kind and its numbers (tokens 2 .. 2+n); fills m. */
/* The first of the n tokens from `first` on that is not a number, or -1. */
static int first_word(struct parse_file *f, int first, int n)
{
    int k;
    for (k = first; k < first + n; k++) {
        char *end;
        const char *t = TOK(f, k);
        (void)strtod(t, &end);
        if (end == t || *end)
            return k;
    }
    return -1;
}

static int mat_kind(struct parse_file *f, int n, struct scene_material *m)
{
    const char *kind = TOK(f, 2);
    /* a word after the kind's own numbers is an option mcpm does not know,
     * not a miscount ('diffuse 1 1 1 shiny') */
    int w = first_word(f, 3, n), needed = strcmp(kind, "glass") == 0 ? 1 : 3;
    if (w >= 3 + needed)
        return FAIL(f, "unknown material option '%s'", QTOK(f, w));
    if (strcmp(kind, "diffuse") == 0 || strcmp(kind, "mirror") == 0) {
        int mirror = kind[0] == 'm';
        m->kind = mirror ? MAT_MIRROR : MAT_DIFFUSE;
        if (n != 3)
            return FAIL(f, "'%s' takes 3 numbers, got %d", kind, n);
        return color_arg(f, 3, 1, mirror ? "reflectance" : "albedo", &m->color);
    }
    if (strcmp(kind, "emissive") == 0) {
        m->kind = MAT_DIFFUSE; /* a black Lambertian surface that emits */
        if (n != 3)
            return FAIL(f, "'%s' takes 3 numbers, got %d", kind, n);
        return color_arg(f, 3, 0, "emission", &m->emission);
    }
    if (strcmp(kind, "glass") == 0) {
        m->kind = MAT_GLASS;
        m->color = v3(1, 1, 1);
        if (n != 1 && n != 4)
            return FAIL(f, "'%s' takes 1 or 4 numbers, got %d", kind, n);
        if (ranged(f, 3, "ior", ">= 1", 1, LEX_NUM_MAX, 0, 0, &m->ior))
            return -1;
        return n == 4 ? color_arg(f, 4, 1, "tint", &m->color) : 0;
    }
    return FAIL(f, "unknown material kind '%s' (expected diffuse, mirror, glass or emissive)",
                QTOK(f, 2));
}

/* Options after the kind: `emit R G B`, `twosided`, each at most once. */
static int mat_options(struct parse_file *f, int k, int have_emit, struct scene_material *m)
{
    while (k < f->lx->ntok) {
        const char *o = TOK(f, k);
        int n = count_plain(f, k + 1);
        if (strcmp(o, "twosided") == 0) {
            if (m->two_sided)
                return FAIL(f, "'twosided' given twice");
            if (n > 0)
                return FAIL(f, "unknown material option '%s'", QTOK(f, k + 1));
            m->two_sided = 1;
        } else if (strcmp(o, "emit") == 0) {
            if (have_emit)
                return FAIL(f, "'emit' given twice");
            if (n != 3)
                return FAIL(f, "'emit' takes 3 numbers, got %d", n);
            if (color_arg(f, k + 1, 0, "emission", &m->emission))
                return -1;
            have_emit = 1;
        } else {
            return FAIL(f, "unknown material option '%s'", QTOK(f, k));
        }
        k += 1 + n;
    }
    return 0;
}

/* The scene has the last word: a material an MTL file defined (or the OBJ
 * default) is replaced in place, so the faces already imported with it
 * take the scene's; two scene definitions of one name are an error. */
static int mat_replace(struct parse_file *f, int old, const struct scene_material *m)
{
    struct scene *s = f->c->s;
    struct scene_origin was = s->mats[old].at;
    char kind[ERR_KIND_MAX], text[SCENE_NOTE_MAX];
    if (!s->mats[old].replaceable)
        return FAIL(f, "material '%s' already defined", m->name);
    s->mats[old] = *m;
    scene_drop_notes(s, old); /* they spoke of the definition replaced */
    /* an MTL's newmtl, or the default grey an .obj gave faces */
    snprintf(text, sizeof text, "replaced: %s%s (the scene's definition wins)",
             has_suffix(scene_file_name(s, was.file), ".obj") ? "the OBJ default " : "newmtl ",
             m->name);
    if (was.file >= 0 && scene_add_note(s, old, was.file, was.line, text, f->c->e) < 0)
        return err_at(f->c->e, f->lx->file, f->lx->lineno);
    snprintf(kind, sizeof kind, "map #%d", old); /* obj.c's own notes of it */
    err_warning_forget(&s->warnings, kind);
    snprintf(kind, sizeof kind, "Ka #%d", old);
    err_warning_forget(&s->warnings, kind);
    err_warn(&s->warnings, "replaced", f->lx->file, f->lx->lineno,
             "material '%s' replaces the definition read from an MTL file", m->name);
    return 0;
}

static int d_material(struct parse_file *f)
{
    struct scene_material m;
    int n, old;
    if (f->lx->ntok < 3)
        return FAIL(f, "'material' needs a name and a kind");
    if (strlen(TOK(f, 1)) >= SCENE_NAME_MAX)
        return FAIL(f, "material name '%s' too long (max %d characters)", QTOK(f, 1),
                    SCENE_NAME_MAX - 1);
    memset(&m, 0, sizeof m);
    strcpy(m.name, TOK(f, 1));
    m.ior = 1;
    m.at.file = f->file;
    m.at.line = f->lx->lineno;
    n = count_plain(f, 3);
    if (mat_kind(f, n, &m) || mat_options(f, 3 + n, strcmp(TOK(f, 2), "emissive") == 0, &m))
        return -1;
    if ((old = scene_find_material(f->c->s, m.name)) >= 0)
        return mat_replace(f, old, &m);
    if (scene_add_material(f->c->s, &m, f->c->e) < 0)
        return err_at(f->c->e, f->lx->file, f->lx->lineno);
    return 0;
}

static int d_use(struct parse_file *f)
{
    if (want(f, 1, 1, "name"))
        return -1;
    f->mat = scene_find_material(f->c->s, TOK(f, 1));
    if (f->mat < 0)
        return FAIL(f, "unknown material '%s'", QTOK(f, 1));
    return 0;
}

static int need_mat(struct parse_file *f)
{
    return f->mat < 0 ? FAIL(f, "no material selected (use 'use NAME')") : 0;
}

static int d_vertex(struct parse_file *f)
{
    real v[4];
    int id;
    if (want(f, 3, 4, "numbers") || nums(f, 1, NARGS(f), v)) /* w is checked, then ignored */
        return -1;
    if (f->nmap == f->cap_map) {
        int nc = f->cap_map ? 2 * f->cap_map : 64;
        int *nm = f->cap_map < (1 << 28) ? (int *)realloc(f->map, (size_t)nc * sizeof *nm) : NULL;
        if (!nm)
            return err_oom(f->c->e, f->lx->file, f->lx->lineno, "the vertex map", (size_t)nc * sizeof *nm);
        f->map = nm;
        f->cap_map = nc;
    }
    id = scene_add_vert(f->c->s, v3(v[0], v[1], v[2]), f->c->e);
    if (id < 0)
        return err_at(f->c->e, f->lx->file, f->lx->lineno);
    f->map[f->nmap++] = id;
    return 0;
}

static int d_face(struct parse_file *f)
{
    int first = f->c->s->ntris;
    if (need_mat(f) || lex_face(f->lx, f->nmap, -1, -1, f->map, 0, -1, f->mat, f->c->s, f->c->e))
        return -1;
    return scene_note_tris(f->c->s, first, f->file, f->lx->lineno, f->c->e)
               ? err_at(f->c->e, f->lx->file, f->lx->lineno)
               : 0;
}

static int d_sphere(struct parse_file *f)
{
    real v[4];
    if (want(f, 4, 4, "numbers") || nums(f, 1, 4, v))
        return -1;
    if (ranged(f, 4, "sphere radius", "> 0", 0, LEX_NUM_MAX, 1, 0, &v[3]))
        return -1;
    if (need_mat(f))
        return -1;
    if (scene_add_sphere(f->c->s, v3(v[0], v[1], v[2]), v[3], f->mat, f->c->e) < 0)
        return err_at(f->c->e, f->lx->file, f->lx->lineno);
    return 0;
}

static int d_pointlight(struct parse_file *f)
{
    real v[3];
    vec3 intensity;
    if (want(f, 6, 6, "numbers") || nums(f, 1, 3, v) ||
        color_arg(f, 4, 0, "intensity", &intensity))
        return -1;
    if (scene_add_point(f->c->s, v3(v[0], v[1], v[2]), intensity, f->c->e) < 0)
        return err_at(f->c->e, f->lx->file, f->lx->lineno);
    return 0;
}

static int has_suffix(const char *p, const char *suf)
{
    size_t n = strlen(p), k = strlen(suf), i;
    if (n < k)
        return 0;
    for (i = 0; i < k; i++) {
        char a = p[n - k + i];
        if (a >= 'A' && a <= 'Z')
            a = (char)(a - 'A' + 'a');
        if (a != suf[i])
            return 0;
    }
    return 1;
}

/* Is `path` already on the include stack?  Then say which chain loops. */
static int check_cycle(struct parse_file *f, const char *path)
{
    struct parse_ctx *c = f->c;
    struct io_file_id id;
    int have = io_file_id(path, &id), k, j;
    for (k = 0; k < c->depth; k++) {
        int same = (have && c->ids[k].valid) ? io_file_id_equal(&c->ids[k].id, &id)
                                             : strcmp(c->names[k], path) == 0;
        if (same) {
            char chain[ERR_MSG_MAX] = "";
            size_t len = 0;
            for (j = k; j <= c->depth; j++) {
                int w = snprintf(chain + len, sizeof chain - len, "%s%s", j > k ? " -> " : "",
                                 j < c->depth ? c->names[j] : path);
                if (w < 0 || (size_t)w >= sizeof chain - len)
                    break; /* truncated, still terminated */
                len += (size_t)w;
            }
            return FAIL(f, "include cycle: %s", chain);
        }
    }
    if (c->depth >= PARSE_MAX_DEPTH)
        return FAIL(f, "includes nested deeper than %d", PARSE_MAX_DEPTH);
    return 0;
}

static int d_include(struct parse_file *f)
{
    char *path, *text;
    int is_obj, r = -1;
    if (want(f, 1, 1, "file name"))
        return -1;
    is_obj = has_suffix(TOK(f, 1), ".obj");
    if (!is_obj && !has_suffix(TOK(f, 1), ".scene"))
        return FAIL(f, "cannot include '%s' (expected a .obj or .scene file)", TOK(f, 1));
    /* malloc'd: no fixed-size buffer limits the path or shortens it */
    if (!(path = obj_path_join(f->lx->file, TOK(f, 1))))
        return err_oom(f->c->e, f->lx->file, f->lx->lineno, "an include path",
                       strlen(f->lx->file) + strlen(TOK(f, 1)) + 1);
    if ((is_obj || !check_cycle(f, path)) &&
        !obj_read_text(path, &text, f->lx->file, f->lx->lineno, f->c->e)) {
        r = is_obj ? obj_load_text(text, path, f->c->s, f->c->e) : parse_text(f->c, text, path);
        free(text);
    }
    free(path);
    return r;
}

static const struct {
    const char *name;
    int (*run)(struct parse_file *f);
} directives[] = {
    {"size", d_size},     {"camera", d_camera},     {"material", d_material},
    {"use", d_use},       {"v", d_vertex},          {"f", d_face},
    {"sphere", d_sphere}, {"pointlight", d_pointlight}, {"include", d_include},
};

static int run_line(struct parse_file *f)
{
    size_t i;
    for (i = 0; i < sizeof directives / sizeof directives[0]; i++)
        if (strcmp(TOK(f, 0), directives[i].name) == 0)
            return directives[i].run(f);
    return FAIL(f, "unknown directive '%s'", QTOK(f, 0));
}

/* Read one scene file's text; pushes it on the include stack meanwhile. */
static int parse_text(struct parse_ctx *c, const char *text, const char *name)
{
    struct parse_file f;
    int r;
    /* the name itself, not a fixed-size copy: a copy cut short would make
     * relative includes resolve from the wrong folder */
    c->names[c->depth] = name;
    c->ids[c->depth].valid = io_file_id(name, &c->ids[c->depth].id);
    memset(&f, 0, sizeof f);
    f.c = c;
    f.mat = -1;
    if ((f.file = scene_add_file(c->s, name, c->e)) < 0)
        return err_at(c->e, name, 0);
    f.lx = (struct lex *)malloc(sizeof *f.lx);
    if (!f.lx)
        return err_oom(c->e, name, 0, "the scene reader", sizeof *f.lx);
    c->depth++;
    lex_init(f.lx, text, name);
    r = lex_check_text(text, strlen(text), name, c->e) ? -1 : 1;
    while (r == 1 && (r = lex_next(f.lx, c->e)) == 1)
        if (run_line(&f))
            break;
    c->depth--;
    free(f.map);
    free(f.lx);
    return r == 0 ? 0 : -1;
}

/* No camera line: the one that frames the geometry (scene.h), and a
 * warning that gives it as a line to copy or change. */
static void default_camera(struct scene *s, const char *name)
{
    const struct scene_camera *c = &s->camera;
    scene_frame_camera(s);
    err_warn(&s->warnings, "camera", name, 0,
             "no camera: using camera %g %g %g %g %g %g %g %g %g %g (it frames the bounding box; "
             "a camera line or --camera EYE,LOOK,UP,FOV chooses another)",
             (double)c->eye.x, (double)c->eye.y, (double)c->eye.z, (double)c->look.x,
             (double)c->look.y, (double)c->look.z, (double)c->up.x, (double)c->up.y,
             (double)c->up.z, (double)c->fov_deg);
}

int parse_check_light(const struct scene *s, const char *name, struct err *e)
{
    const char *base = strrchr(name, '/') ? strrchr(name, '/') + 1 : name;
    int i;
    for (i = 0; i < s->npoints; i++) /* a point light of intensity 0 lights nothing */
        if (!v3_is_zero(s->points[i].intensity))
            return 0;
    for (i = 0; i < scene_nprims(s); i++) /* nor does emission on a face of no area */
        if (!v3_is_zero(s->mats[scene_prim_mat(s, i)].emission) &&
            (i >= s->ntris || scene_tri_area(s, i) > 0))
            return 0;
    return err_set(e, name, 0,
                   "no light in the scene (nothing emits: the image would be black); add one in "
                   "a scene file that includes this one ('include %s', then 'pointlight X Y Z "
                   "I I I', or 'material lamp emissive R G B' and faces that 'use lamp'), or give "
                   "the lamp's MTL material a Ke line (Ke R G B)",
                   base);
}

int parse_scene_string(const char *text, const char *name, struct scene *s, struct err *e)
{
    struct parse_ctx *c;
    int r;
    scene_init(s);
    err_clear(e);
    c = (struct parse_ctx *)calloc(1, sizeof *c);
    if (!c)
        return err_oom(e, name, 0, "the scene reader", sizeof *c);
    c->s = s;
    c->e = e;
    /* a bare .obj is a scene: what an exporter wrote, camera and lights
     * to be added (the default camera, or a scene file that includes it) */
    r = has_suffix(name, ".obj") ? obj_load_text(text, name, s, e) : parse_text(c, text, name);
    free(c);
    if (r)
        return -1;
    if (scene_nprims(s) == 0)
        return err_set(e, name, 0, "scene has no geometry");
    if (overlap_warn(s, name, e))
        return -1;
    free(s->tri_at); /* the face lines served the check */
    s->tri_at = NULL;
    s->ntri_at = s->cap_tri_at = 0;
    if (scene_check_extent(s, e))
        return err_at(e, name, 0);
    if (!s->has_camera)
        default_camera(s, name);
    return 0;
}

int parse_scene_file(const char *path, struct scene *s, struct err *e)
{
    char *text;
    int r;
    scene_init(s);
    if (obj_read_text(path, &text, NULL, 0, e))
        return -1;
    r = parse_scene_string(text, path, s, e);
    free(text);
    return r;
}
