/* test_bad.c -- tests/bad/: one minimized input per class of broken or
 * hostile scene, each refused with its exit status and message and
 * without writing anything; and both fuzz targets (tests/fuzz_reader.c,
 * tests/fuzz_scene.c) run over scenes/, tests/bad/, their seeds
 * (tests/fuzz/seeds/) and their corpus (tests/fuzz/corpus/) so the harness
 * cannot rot between fuzzing sessions (docs/verification.md, "Hostile input").
 *
 * Each tests/bad/NAME.scene starts with
 *
 *     # expect: EXIT SUBSTRING
 *     # args: OPTIONS                  (optional second line)
 *
 * and is run as `$MCPM_BIN --quiet --iterations 1 --size 8x8 -o OUT OPTIONS
 * tests/bad/NAME.scene` through sh (so OPTIONS may use $MCPM_TMP).  The
 * exit status must be EXIT, stderr must contain SUBSTRING, and no file
 * whose name starts with "bad_out" (the image, its temporary) may appear
 * in $MCPM_TMP -- so name any further outputs in OPTIONS that way too
 * (`--stats $MCPM_TMP/bad_out.txt`).  Other files in tests/bad/ (.obj,
 * .mtl) are helpers the scenes include.  Run from the repository root
 * (`make test` does).
 */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "test.h"

#define BAD_DIR "tests/bad"
#define BAD_MAX 256
#define BAD_OUT "bad_out"

static const char *bin, *tmp;

struct bad_case {
    char file[256];
    int exit;
    char expect[512];
    char args[1024];
};

static int run(const char *cmd)
{
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* Read a whole small file into buf (NUL-terminated); its length or -1. */
static long slurp(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    size_t n;
    if (!f)
        return -1;
    n = fread(buf, 1, cap - 1, f);
    fclose(f);
    buf[n] = '\0';
    return (long)n;
}

static int by_name(const void *a, const void *b)
{
    return strcmp((const char *)a, (const char *)b);
}

/* The names in dir ending in ext, sorted, into names[BAD_MAX][256]. */
static int list_dir(const char *dir, const char *ext, char (*names)[256])
{
    DIR *d = opendir(dir);
    struct dirent *de;
    int n = 0;
    if (!d)
        return -1;
    while ((de = readdir(d)) != NULL && n < BAD_MAX) {
        size_t len = strlen(de->d_name), k = strlen(ext);
        if (de->d_name[0] != '.' && len > k && len < 256 && strcmp(de->d_name + len - k, ext) == 0)
            strcpy(names[n++], de->d_name);
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], by_name);
    return n;
}

/* Parse the header lines of tests/bad/<file>; 0 or -1 (malformed). */
static int read_case(const char *file, struct bad_case *c)
{
    char path[512], text[4096], *nl, *sp;
    memset(c, 0, sizeof *c);
    snprintf(c->file, sizeof c->file, "%s", file);
    snprintf(path, sizeof path, "%s/%.255s", BAD_DIR, file);
    if (slurp(path, text, sizeof text) < 0 || strncmp(text, "# expect: ", 10) != 0)
        return -1;
    nl = strchr(text, '\n');
    if (!nl)
        return -1;
    *nl = '\0';
    c->exit = (int)strtol(text + 10, &sp, 10);
    if (sp == text + 10 || *sp != ' ' || !sp[1])
        return -1;
    snprintf(c->expect, sizeof c->expect, "%s", sp + 1);
    if (strncmp(nl + 1, "# args: ", 8) == 0) {
        char *end = strchr(nl + 1, '\n');
        if (end)
            *end = '\0';
        snprintf(c->args, sizeof c->args, "%s", nl + 9);
    }
    return 0;
}

/* Any file in $MCPM_TMP whose name starts with BAD_OUT? */
static int wrote_output(char *which, size_t n)
{
    DIR *d = opendir(tmp);
    struct dirent *de;
    int found = 0;
    which[0] = '\0';
    if (!d)
        return 0;
    while ((de = readdir(d)) != NULL)
        if (strncmp(de->d_name, BAD_OUT, strlen(BAD_OUT)) == 0) {
            snprintf(which, n, "%s", de->d_name);
            found = 1;
        }
    closedir(d);
    return found;
}

static void remove_outputs(void)
{
    char name[256], path[768];
    while (wrote_output(name, sizeof name)) {
        snprintf(path, sizeof path, "%s/%s", tmp, name);
        if (remove(path) != 0)
            break;
    }
}

static void check_case(const struct bad_case *c)
{
    char cmd[4096], errf[512], msg[8192], which[256];
    int rc;
    snprintf(errf, sizeof errf, "%s/bad_stderr.txt", tmp);
    remove_outputs();
    snprintf(cmd, sizeof cmd,
             "%s --quiet --iterations 1 --size 8x8 -o %s/%s.pfm %s %s/%s >/dev/null 2>%s", bin,
             tmp, BAD_OUT, c->args, BAD_DIR, c->file, errf);
    rc = run(cmd);
    if (slurp(errf, msg, sizeof msg) < 0)
        msg[0] = '\0';
    TEST_ASSERT(rc == c->exit, "%s: exit %d, expected %d (stderr: %s)", c->file, rc, c->exit, msg);
    TEST_ASSERT(strstr(msg, c->expect) != NULL, "%s: stderr lacks '%s': %s", c->file, c->expect,
                msg);
    TEST_ASSERT(!wrote_output(which, sizeof which), "%s: wrote %s/%s", c->file, tmp, which);
    remove_outputs();
}

/* Does the harness output hold the line "FILE: WHAT..." ? */
static int said(const char *out, const char *file, const char *what)
{
    char head[512];
    const char *p = out;
    size_t n;
    snprintf(head, sizeof head, "%s: %s", file, what);
    n = strlen(head);
    while ((p = strstr(p, head)) != NULL) {
        if (p == out || p[-1] == '\n')
            return 1;
        p += n;
    }
    return 0;
}

/* Run the fuzz target's plain form; its stdout in out, exit status back. */
static int run_harness(const char *fuzz, const char *files, char *out, size_t cap)
{
    char cmd[2048], outf[512];
    int rc;
    snprintf(outf, sizeof outf, "%s/bad_harness.txt", tmp);
    snprintf(cmd, sizeof cmd, "%s %s >%s 2>&1", fuzz, files, outf);
    rc = run(cmd);
    if (slurp(outf, out, cap) < 0)
        out[0] = '\0';
    return rc;
}

/* Every shipped scene goes through fuzz target `target` to the end
 * (`accepted`: "built", "rendered"), with its .obj and .mtl when it has
 * them; no input crashes it; and it refuses every bad scene the CLI refuses
 * for its content (exit 2, no extra options). */
static void check_harness(const char *target, const char *accepted, const struct bad_case *cases,
                          int ncases)
{
    static char scenes[BAD_MAX][256];
    char fuzz[512], files[1024], path[512];
    char *out = (char *)malloc(1 << 19);
    const char *slash = strrchr(bin, '/');
    int i, n, rc;
    if (!out)
        return;
    snprintf(fuzz, sizeof fuzz, "%.*s/%s", slash ? (int)(slash - bin) : 1, slash ? bin : ".",
             target);
    /* tests/fuzz/seeds/ holds the harness's own regressions, tests/fuzz/
     * corpus/ what the fuzzer found worth keeping; every file of scenes/
     * (names with a dot), not the folder scenes/ref */
    rc = run_harness(fuzz, "scenes/*.* tests/bad/* tests/fuzz/seeds/* tests/fuzz/corpus/*", out,
                     1 << 19);
    TEST_ASSERT(rc == 0, "%s over scenes/, tests/bad/ and tests/fuzz/ exited %d:\n%s", target, rc,
                out);
    n = list_dir("scenes", ".scene", scenes);
    TEST_ASSERT(n >= 3, "only %d scenes in scenes/", n);
    for (i = 0; i < n; i++) {
        FILE *f;
        char stem[256];
        snprintf(stem, sizeof stem, "scenes/%.*s", (int)strlen(scenes[i]) - 6, scenes[i]);
        snprintf(path, sizeof path, "%s.obj", stem);
        if ((f = fopen(path, "rb")) != NULL) {
            char one[1 << 12];
            fclose(f);
            snprintf(files, sizeof files, "-b %s.scene %s.obj %s.mtl", stem, stem, stem);
            rc = run_harness(fuzz, files, one, sizeof one);
            snprintf(path, sizeof path, "%s.scene", stem);
            TEST_ASSERT(rc == 0 && said(one, path, accepted), "%s %s: %d: %s", target, files, rc,
                        one);
        } else {
            snprintf(path, sizeof path, "scenes/%s", scenes[i]);
            TEST_ASSERT(said(out, path, accepted), "%s: %s not %s", target, path, accepted);
        }
    }
    for (i = 0; i < ncases; i++) {
        snprintf(path, sizeof path, "%s/%.255s", BAD_DIR, cases[i].file);
        TEST_ASSERT(said(out, path, ""), "%s said nothing about %s", target, path);
        if (cases[i].exit == 2 && !cases[i].args[0])
            TEST_ASSERT(!said(out, path, accepted), "%s: %s %s, which mcpm refuses", target, path,
                        accepted);
    }
    free(out);
}

int main(void)
{
    static char names[BAD_MAX][256];
    static struct bad_case cases[BAD_MAX];
    int i, n, ncases = 0;
    bin = getenv("MCPM_BIN") ? getenv("MCPM_BIN") : "build/mcpm";
    tmp = getenv("MCPM_TMP") ? getenv("MCPM_TMP") : "build/tmp";
    n = list_dir(BAD_DIR, ".scene", names);
    /* a floor, so that a moved or emptied folder cannot pass */
    TEST_ASSERT(n >= 8, "only %d files in %s/ (run from the repository root)", n, BAD_DIR);
    for (i = 0; i < n; i++) {
        int ok = read_case(names[i], &cases[ncases]) == 0;
        TEST_ASSERT(ok, "%s/%s: first line must be '# expect: EXIT SUBSTRING'", BAD_DIR, names[i]);
        if (ok)
            check_case(&cases[ncases++]);
    }
    check_harness("fuzz_reader", "built", cases, ncases);
    check_harness("fuzz_scene", "rendered", cases, ncases);
    return TEST_REPORT("bad");
}
