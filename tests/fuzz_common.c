/* fuzz_common.c -- the harness both fuzz targets share (fuzz_common.h). */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bvh.h"
#include "fuzz_common.h"
#include "light.h"
#include "obj.h"
#include "parse.h"

static char fuzz_root[512]; /* the private folder; "" until made */

static void fuzz_remove_root(void)
{
    if (fuzz_root[0])
        rmdir(fuzz_root);
}

static const char *fuzz_root_dir(void)
{
    const char *t = getenv("TMPDIR");
    if (fuzz_root[0])
        return fuzz_root;
    snprintf(fuzz_root, sizeof fuzz_root, "%s/mcpm-fuzz-XXXXXX", t && *t ? t : "/tmp");
    if (!mkdtemp(fuzz_root)) {
        perror(fuzz_root);
        abort(); /* no sandbox, no fuzzing */
    }
    atexit(fuzz_remove_root);
    return fuzz_root;
}

void fuzz_fail(const char *what, const char *detail)
{
    fprintf(stderr, "fuzz: %s: %s\n", what, detail);
    abort();
}

static int fuzz_name_char(int c) { return isalnum(c) || c == '_' || c == '.' || c == '-'; }

/* Length of a valid NAME at t[0..n) ending the line, or 0. */
static size_t fuzz_name_len(const char *t, size_t n)
{
    size_t k = 0;
    while (k < n && k <= FUZZ_NAME_MAX && fuzz_name_char((unsigned char)t[k]))
        k++;
    if (k == 0 || k > FUZZ_NAME_MAX || t[0] == '.' || (k < n && t[k] != '\n'))
        return 0;
    return k;
}

/* Could any path in the text leave the private folder?  Comments are not
 * looked at (the shipped scenes write "a/b" and "..." in them); a comment
 * ends at CR as well as LF, so a reader that one day splits lines at a
 * bare CR still cannot hide a path from this check. */
static int fuzz_escapes(const char *t, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (t[i] == '#') {
            while (i + 1 < n && t[i + 1] != '\n' && t[i + 1] != '\r')
                i++;
            continue;
        }
        if (t[i] == '.' && i + 1 < n && t[i + 1] == '.')
            return 1;
        if (t[i] == '/' && (i == 0 || !(fuzz_name_char((unsigned char)t[i - 1]) || t[i - 1] == '/')))
            return 1;
    }
    return 0;
}

/* Does t[0..k) name one of the files f[0..nf)? */
static int fuzz_name_taken(const char *t, size_t k, const struct fuzz_file *f, int nf)
{
    int j;
    for (j = 0; j < nf; j++)
        if (strlen(f[j].name) == k && memcmp(f[j].name, t, k) == 0)
            return 1;
    return 0;
}

/* Cut the input at its marker lines; returns the number of files (>= 1).
 * A marker that repeats an earlier name is plain text: otherwise the later
 * file would overwrite the earlier on disk, and the entry parsed from
 * memory would differ from the file its includes see. */
static int fuzz_split(const char *t, size_t n, const char *dflt, struct fuzz_file *f)
{
    int nf = 0;
    size_t i = 0;
    for (;;) {
        size_t k = (i + 2 <= n && t[i] == '#' && t[i + 1] == '@') ? fuzz_name_len(t + i + 2, n - i - 2) : 0;
        if (k && nf < FUZZ_MAX_FILES && !fuzz_name_taken(t + i + 2, k, f, nf)) {
            memcpy(f[nf].name, t + i + 2, k);
            f[nf].name[k] = '\0';
            i += 2 + k + (i + 2 + k < n);
            f[nf].text = t + i;
            f[nf].len = 0;
            nf++;
            if (i >= n)
                return nf;
            continue; /* the next line may be a marker too */
        }
        if (nf == 0) {
            snprintf(f[0].name, sizeof f[0].name, "%s", dflt);
            f[0].text = t;
            f[0].len = 0;
            nf = 1;
        }
        while (i < n && t[i] != '\n')
            i++;
        i += i < n;
        f[nf - 1].len = (size_t)(t + i - f[nf - 1].text);
        if (i >= n)
            return nf;
    }
}

static void fuzz_path(char *out, size_t cap, const char *name)
{
    snprintf(out, cap, "%s/%s", fuzz_root_dir(), name);
}

static void fuzz_write_files(const struct fuzz_file *f, int nf)
{
    char path[600];
    int i;
    for (i = 0; i < nf; i++) {
        FILE *fp;
        fuzz_path(path, sizeof path, f[i].name);
        fp = fopen(path, "wb");
        if (!fp || fwrite(f[i].text, 1, f[i].len, fp) != f[i].len || fclose(fp) != 0) {
            perror(path);
            abort();
        }
    }
}

static void fuzz_remove_files(const struct fuzz_file *f, int nf)
{
    char path[600];
    int i;
    for (i = 0; i < nf; i++) {
        fuzz_path(path, sizeof path, f[i].name);
        remove(path);
    }
}

static int fuzz_has_ext(const char *name, const char *ext)
{
    size_t n = strlen(name), k = strlen(ext);
    return n > k && strcmp(name + n - k, ext) == 0;
}

/* An OBJ scene has no camera: look at the origin from +z. */
static void fuzz_default_camera(struct scene *s)
{
    s->camera.eye = v3(0, 0, 10);
    s->camera.look = v3(0, 0, 0);
    s->camera.up = v3(0, 1, 0);
    s->camera.fov_deg = 45;
    s->has_camera = 1;
}

/* An entry holding a NUL byte: the in-memory readers would stop at it, the
 * file readers must refuse it (obj.h), so read it as the CLI would, from
 * its file.  (An .mtl entry always is read from its file.) */
static int fuzz_parse_with_nul(const struct fuzz_file *entry, const char *path, struct scene *s,
                               struct err *e)
{
    int r;
    if (fuzz_has_ext(entry->name, ".obj")) {
        scene_init(s);
        err_clear(e);
        r = obj_load(path, s, e);
    } else {
        r = parse_scene_file(path, s, e);
    }
    if (r == 0)
        fuzz_fail("NUL byte accepted", entry->name);
    return r;
}

/* An .obj entry from memory, or an .mtl entry through a host OBJ that
 * names it; either way the scene gets the default camera. */
static int fuzz_parse_obj(const struct fuzz_file *entry, const char *text, struct scene *s,
                          struct err *e)
{
    char path[600], host[FUZZ_NAME_MAX + 128];
    int mtl = fuzz_has_ext(entry->name, ".mtl"), r, dflt;
    scene_init(s);
    err_clear(e);
    snprintf(host, sizeof host, "mtllib %s\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n",
             entry->name);
    /* the host's mtllib resolves beside it, in the private folder */
    fuzz_path(path, sizeof path, mtl ? "fuzz-host.obj" : entry->name);
    r = obj_load_text(mtl ? host : text, path, s, e);
    if (r == 0 && mtl && s->ntris == 2) {
        /* show the renderer the first and the last material the MTL
         * defined (the host's faces got `default`, appended after them) */
        dflt = scene_find_material(s, "default");
        s->tris[0].mat = 0;
        s->tris[1].mat = dflt > 0 ? dflt - 1 : s->nmats - 1;
    }
    if (r != 0)
        return r;
    fuzz_default_camera(s);
    return scene_nprims(s) ? 0 : err_set(e, path, 0, "scene has no geometry");
}

/* Parse the entry file into s; 0, or -1 with e filled. */
static int fuzz_parse(const struct fuzz_file *entry, struct scene *s, struct err *e)
{
    char path[600], *text = (char *)malloc(entry->len + 1);
    int r;
    if (!text) {
        scene_init(s);
        return err_set(e, NULL, 0, "harness: out of memory");
    }
    memcpy(text, entry->text, entry->len);
    text[entry->len] = '\0';
    fuzz_path(path, sizeof path, entry->name);
    if (strlen(text) < entry->len && !fuzz_has_ext(entry->name, ".mtl"))
        r = fuzz_parse_with_nul(entry, path, s, e);
    else if (fuzz_has_ext(entry->name, ".obj") || fuzz_has_ext(entry->name, ".mtl"))
        r = fuzz_parse_obj(entry, text, s, e);
    else if ((r = parse_scene_string(text, path, s, e)) == 0)
        r = parse_check_light(s, path, e); /* refused as the CLI refuses it */
    free(text);
    return r;
}

static int fuzz_unit(real x) { return x >= 0 && x <= 1; }

/* The promises of scene.h about a parsed scene; NULL or the broken one. */
static const char *fuzz_broken_invariant(const struct scene *s)
{
    int i, k;
    if (!s->has_camera || !(s->camera.fov_deg > 0 && s->camera.fov_deg < 180))
        return "camera";
    for (i = 0; i < s->nverts; i++)
        if (!v3_isfinite(s->verts[i]))
            return "vertex not finite";
    for (i = 0; i < s->ntris; i++) {
        for (k = 0; k < 3; k++)
            if (s->tris[i].v[k] < 0 || s->tris[i].v[k] >= s->nverts)
                return "triangle vertex index";
        if (s->tris[i].mat < 0 || s->tris[i].mat >= s->nmats)
            return "triangle material index";
        if (!(scene_tri_area(s, i) > 0))
            return "zero-area triangle";
    }
    for (i = 0; i < s->nspheres; i++)
        if (!(s->spheres[i].radius > 0) || !v3_isfinite(s->spheres[i].center) ||
            s->spheres[i].mat < 0 || s->spheres[i].mat >= s->nmats)
            return "sphere";
    for (i = 0; i < s->nmats; i++) {
        const struct scene_material *m = &s->mats[i];
        if (!(m->ior >= 1) || !v3_isfinite(m->emission) || !(m->emission.x >= 0) ||
            !(m->emission.y >= 0) || !(m->emission.z >= 0) || !fuzz_unit(m->color.x) ||
            !fuzz_unit(m->color.y) || !fuzz_unit(m->color.z))
            return "material";
    }
    for (i = 0; i < s->npoints; i++)
        if (!v3_isfinite(s->points[i].pos) || !(s->points[i].intensity.x >= 0) ||
            !(s->points[i].intensity.y >= 0) || !(s->points[i].intensity.z >= 0))
            return "point light";
    return NULL;
}

/* Does t[0..n) hold the word w anywhere? */
static int fuzz_mentions(const char *t, size_t n, const char *w)
{
    size_t k = strlen(w), i;
    for (i = 0; i + k <= n; i++)
        if (t[i] == w[0] && memcmp(t + i, w, k) == 0)
            return 1;
    return 0;
}

/* Must the files be on disk?  Only if a reader will open one: another
 * file of the input, or an entry read from its file (NUL, .mtl) or that
 * could name itself.  Skipping the writes otherwise halves the cost of a
 * run of the reader target (they are system calls; the parse is not). */
static int fuzz_needs_files(const struct fuzz_input *in)
{
    const struct fuzz_file *f = &in->f[0];
    return in->nf > 1 || memchr(f->text, '\0', f->len) || fuzz_has_ext(f->name, ".mtl") ||
           fuzz_mentions(f->text, f->len, "include") || fuzz_mentions(f->text, f->len, "mtllib");
}

int fuzz_input_open(struct fuzz_input *in, const uint8_t *data, size_t size, const char *dflt)
{
    in->nf = 0;
    in->written = 0;
    if (fuzz_escapes((const char *)data, size))
        return 1;
    in->nf = fuzz_split((const char *)data, size, dflt, in->f);
    if ((in->written = fuzz_needs_files(in)) != 0)
        fuzz_write_files(in->f, in->nf);
    return 0;
}

void fuzz_input_close(const struct fuzz_input *in)
{
    if (in->written)
        fuzz_remove_files(in->f, in->nf);
}

int fuzz_parse_checked(const struct fuzz_input *in, struct scene *s, struct err *e)
{
    const char *broken;
    err_clear(e);
    if (fuzz_parse(&in->f[0], s, e))
        return -1;
    if ((broken = fuzz_broken_invariant(s)) != NULL)
        fuzz_fail("scene invariant broken", broken);
    return 0;
}

int fuzz_build(const struct scene *s, struct err *e)
{
    struct bvh *b = NULL;
    struct light_set ls;
    int rc;
    memset(&ls, 0, sizeof ls);
    rc = bvh_build(s, &b, e) || light_build(s, &ls, e) ? -1 : 0;
    bvh_free(b);
    light_free(&ls);
    return rc;
}

/* Append the file at path to *buf (growing it); -1 if unreadable. */
static int fuzz_slurp(const char *path, char **buf, size_t *len, size_t *cap)
{
    FILE *fp = fopen(path, "rb");
    size_t got;
    if (!fp)
        return -1;
    do {
        if (*cap - *len < 4096) {
            char *nb = (char *)realloc(*buf, *cap * 2 + 4096);
            if (!nb) {
                fclose(fp);
                return -1;
            }
            *buf = nb;
            *cap = *cap * 2 + 4096;
        }
        got = fread(*buf + *len, 1, *cap - *len, fp);
        *len += got;
    } while (got > 0);
    got = (size_t)ferror(fp);
    fclose(fp);
    return got ? -1 : 0;
}

static const char *fuzz_basename(const char *path)
{
    const char *b = strrchr(path, '/');
    return b ? b + 1 : path;
}

/* The basename of path if it is a valid NAME, else "main.scene". */
static const char *fuzz_default_name(const char *path)
{
    const char *b = fuzz_basename(path);
    size_t n = strlen(b);
    return fuzz_name_len(b, n) == n ? b : "main.scene";
}

static int fuzz_report(fuzz_run_fn run, const char *accepted, const char *what, const char *buf,
                       size_t len, const char *dflt)
{
    static const char *said[] = {"", "refused", "late error", "skipped"};
    struct err e;
    char msg[ERR_MSG_MAX + ERR_FILE_MAX + 64] = "";
    enum fuzz_result r;
    err_clear(&e);
    r = run((const uint8_t *)buf, len, dflt, msg, sizeof msg, &e);
    if (r == FUZZ_REFUSED || r == FUZZ_LATE_ERROR)
        err_format(&e, msg, sizeof msg);
    printf("%s: %s%s%s\n", what, r == FUZZ_ACCEPTED ? accepted : said[r], msg[0] ? ": " : "", msg);
    return 0;
}

/* `-b`: the files as one input, each under a marker with its basename. */
static int fuzz_bundle(fuzz_run_fn run, const char *accepted, int n, char **paths)
{
    char *buf = NULL;
    size_t len = 0, cap = 0;
    int i, rc = 0;
    for (i = 0; i < n && rc == 0; i++) {
        char head[FUZZ_NAME_MAX + 8];
        size_t k = (size_t)snprintf(head, sizeof head, "%s#@%s\n",
                                    len && buf[len - 1] != '\n' ? "\n" : "", fuzz_default_name(paths[i]));
        char *nb = (char *)realloc(buf, len + k + 1);
        if (!nb)
            return 1;
        buf = nb;
        memcpy(buf + len, head, k);
        len += k;
        cap = len + 1;
        if (fuzz_slurp(paths[i], &buf, &len, &cap)) {
            perror(paths[i]);
            rc = 1;
        }
    }
    if (rc == 0)
        fuzz_report(run, accepted, paths[0], buf, len, "main.scene");
    free(buf);
    return rc;
}

int fuzz_main(int argc, char **argv, const char *name, const char *accepted, fuzz_run_fn run)
{
    int i, rc = 0;
    if (argc < 2 || (strcmp(argv[1], "-b") == 0 && argc < 3)) {
        fprintf(stderr, "usage: %s FILE...  |  %s -b FILE...\n", name, name);
        return 64;
    }
    if (strcmp(argv[1], "-b") == 0)
        return fuzz_bundle(run, accepted, argc - 2, argv + 2);
    for (i = 1; i < argc; i++) {
        char *buf = NULL;
        size_t len = 0, cap = 0;
        if (fuzz_slurp(argv[i], &buf, &len, &cap)) {
            perror(argv[i]);
            rc = 1;
        } else {
            fuzz_report(run, accepted, argv[i], buf, len, fuzz_default_name(argv[i]));
        }
        free(buf);
    }
    return rc;
}
