/* fuzz_scene.c -- one fuzz target for everything mcpm reads: scene files,
 * Wavefront OBJ and MTL (docs/verification.md, "Hostile input").
 *
 * LLVMFuzzerTestOneInput() takes one input, which may hold several files:
 *
 *     #@main.scene          a marker line "#@NAME" starts a file NAME
 *     camera ...            (NAME: 1-32 of [A-Za-z0-9_.-], not starting
 *     include a.obj          with '.'; at most FUZZ_MAX_FILES files)
 *     #@a.obj
 *     mtllib a.mtl ...
 *
 * Without a leading marker the whole input is one file, "main.scene".  The
 * first file is the entry and its extension picks the reader: `.obj` goes
 * to obj_load_text() (then a default camera is added), `.mtl` is loaded
 * through a two-triangle OBJ whose `mtllib` names it (the MTL reader has no
 * in-memory entry and needs none), anything else to parse_scene_string().
 * An entry holding a NUL byte goes to the file readers instead (the
 * in-memory ones take C strings and would stop at the NUL; the CLI reads
 * files), so both paths are fuzzed and NUL means what it means on disk.
 * If it parses, the scene's invariants (scene.h) are checked and it is
 * rendered at 4x4 pixels for one iteration with each algorithm on small
 * photon budgets; a broken invariant or a pixel that is not finite and
 * >= 0 aborts, so the fuzzer reports it like a crash.
 *
 * The file system.  The entry is parsed from memory, but `include` and
 * `mtllib` open files.  Every file of the input is written into a private
 * empty folder made once per process (mkdtemp under $TMPDIR or /tmp) and
 * the entry is named as if it lived there, so relative paths resolve to the
 * input's own files and to nothing else; the files are removed after each
 * run.  An input that could name a path outside that folder -- any "..",
 * or a '/' that starts a token, outside comments -- is skipped unparsed: the harness must
 * never read a device, a FIFO or the user's files, whatever the fuzzer
 * writes.  That folder is the one piece of process-wide state (the entry
 * point's signature leaves no other place for it).
 *
 * Unless MCPM_LIBFUZZER is defined, main() runs every file named on the
 * command line through the same code and prints one line per input, so a
 * plain build replays crashes, AFL++ drives it with `@@`, and `make test`
 * (tests/test_bad.c) runs it over scenes/ and tests/bad/:
 *
 *     fuzz_scene FILE...       each FILE is one input; a FILE without a
 *                              marker is named by its basename when that
 *                              is a valid NAME, else "main.scene"
 *     fuzz_scene -b FILE...    all FILEs together form one input, each
 *                              under its basename (a scene with its .obj)
 */
#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "obj.h"
#include "parse.h"
#include "render.h"

#define FUZZ_MAX_FILES 8
#define FUZZ_NAME_MAX 32

/* What happened to one input (main() prints it; the fuzzer ignores it). */
enum fuzz_result { FUZZ_RENDERED, FUZZ_REFUSED, FUZZ_RENDER_ERROR, FUZZ_SKIPPED };

struct fuzz_file {
    char name[FUZZ_NAME_MAX + 1];
    const char *text;
    size_t len;
};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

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

/* A finding: say what, then abort so that the fuzzer keeps the input. */
static void fuzz_fail(const char *what, const char *detail)
{
    fprintf(stderr, "fuzz_scene: %s: %s\n", what, detail);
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
    else
        r = parse_scene_string(text, path, s, e);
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

/* One iteration of `algo` at the scene's (4x4) size; 0, or -1 with e.
 * Adds the samples and photons the renderer dropped as non-finite to
 * *nonfinite (not a crash, but what a number that renders wrongly looks
 * like; main() prints it). */
static int fuzz_render_one(const struct scene *s, enum render_algo algo, uint64_t *nonfinite,
                           struct err *e)
{
    struct render r;
    struct render_opts o;
    int i, rc;
    render_opts_default(&o);
    o.algo = algo;
    o.spp = 1;
    o.threads = 1;
    o.photons_deposit = 64;
    o.photons_emit = 256;
    rc = render_init(&r, s, &o, e);
    if (rc == 0)
        rc = render_iterate(&r, e);
    for (i = 0; rc == 0 && i < 3 * r.image.w * r.image.h; i++) {
        double v = (double)r.image.rgb[i];
        if (!(isfinite(v) && v >= 0))
            fuzz_fail(render_algo_name(algo), "pixel not finite and >= 0");
    }
    if (rc == 0)
        *nonfinite += r.st.pt.nonfinite + r.st.photons_nonfinite;
    render_free(&r);
    return rc;
}

/* The whole run of one input; fills e for FUZZ_REFUSED / FUZZ_RENDER_ERROR
 * and *nonfinite for FUZZ_RENDERED. */
static enum fuzz_result fuzz_run(const uint8_t *data, size_t size, const char *dflt,
                                 uint64_t *nonfinite, struct err *e)
{
    static const enum render_algo algos[] = {RENDER_HYBRID, RENDER_PT, RENDER_SPPM};
    struct fuzz_file f[FUZZ_MAX_FILES];
    struct scene s;
    const char *broken;
    enum fuzz_result res = FUZZ_RENDERED;
    int nf;
    size_t a;
    err_clear(e);
    *nonfinite = 0;
    if (fuzz_escapes((const char *)data, size))
        return FUZZ_SKIPPED;
    nf = fuzz_split((const char *)data, size, dflt, f);
    fuzz_write_files(f, nf);
    if (fuzz_parse(&f[0], &s, e)) {
        res = FUZZ_REFUSED;
    } else if ((broken = fuzz_broken_invariant(&s)) != NULL) {
        fuzz_fail("scene invariant broken", broken);
    } else {
        s.width = s.height = 4;
        for (a = 0; a < sizeof algos / sizeof algos[0] && res == FUZZ_RENDERED; a++)
            if (fuzz_render_one(&s, algos[a], nonfinite, e))
                res = FUZZ_RENDER_ERROR;
    }
    scene_free(&s);
    fuzz_remove_files(f, nf);
    return res;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct err e;
    uint64_t nonfinite;
    fuzz_run(data, size, "main.scene", &nonfinite, &e);
    return 0;
}

#ifndef MCPM_LIBFUZZER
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

static int fuzz_report(const char *what, const char *buf, size_t len, const char *dflt)
{
    static const char *said[] = {"rendered", "refused", "render error", "skipped"};
    struct err e;
    char msg[ERR_MSG_MAX + ERR_FILE_MAX + 32] = "";
    uint64_t nonfinite;
    enum fuzz_result r = fuzz_run((const uint8_t *)buf, len, dflt, &nonfinite, &e);
    if (r == FUZZ_REFUSED || r == FUZZ_RENDER_ERROR)
        err_format(&e, msg, sizeof msg);
    else if (r == FUZZ_RENDERED && nonfinite)
        snprintf(msg, sizeof msg, "%llu non-finite samples or photons dropped",
                 (unsigned long long)nonfinite);
    printf("%s: %s%s%s\n", what, said[r], msg[0] ? ": " : "", msg);
    return 0;
}

/* `-b`: the files as one input, each under a marker with its basename. */
static int fuzz_bundle(int n, char **paths)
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
        fuzz_report(paths[0], buf, len, "main.scene");
    free(buf);
    return rc;
}

int main(int argc, char **argv)
{
    int i, rc = 0;
    if (argc < 2 || (strcmp(argv[1], "-b") == 0 && argc < 3)) {
        fprintf(stderr, "usage: fuzz_scene FILE...  |  fuzz_scene -b FILE...\n");
        return 64;
    }
    if (strcmp(argv[1], "-b") == 0)
        return fuzz_bundle(argc - 2, argv + 2);
    for (i = 1; i < argc; i++) {
        char *buf = NULL;
        size_t len = 0, cap = 0;
        if (fuzz_slurp(argv[i], &buf, &len, &cap)) {
            perror(argv[i]);
            rc = 1;
        } else {
            fuzz_report(argv[i], buf, len, fuzz_default_name(argv[i]));
        }
        free(buf);
    }
    return rc;
}
#endif
