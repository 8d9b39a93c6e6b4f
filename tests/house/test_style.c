/* test_style.c -- the house rules that a reader relies on, checked on the
 * source itself (docs/design.md): every file of src/ and tools/ under 600
 * lines, every function under 60, every test in a folder of its kind,
 * and src/'s include graph layered as the module
 * table of docs/design.md says -- a module includes only modules of its
 * own layer or below, and there is no include cycle.  A module missing
 * from the table below fails too, so a new module is placed on purpose.
 *
 * Run from the repository root (like every test that reads scenes/). */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"

#define MAX_FILES 128
#define MAX_INC 32

/* docs/design.md, "Modules", bottom to top; a module's private files
 * (NAME_impl.h, NAME_parse.c, bvh_build.c, bvh_surface.c) belong to it. */
static const struct {
    const char *name;
    int layer;
} modules[] = {
    {"port", 0}, {"err", 0}, {"vec", 0}, {"rng", 0}, {"rmath", 0}, {"sys", 0},
    {"io", 1},
    {"img", 2}, {"png", 2}, {"sched", 2},
    {"scene", 3}, {"lex", 3}, {"obj", 3}, {"mtl", 3}, {"overlap", 3}, {"parse", 3}, {"materials", 3},
    {"bvh", 4}, {"kd", 4},
    {"dfa", 5}, {"pathexpr", 5}, {"warp", 5}, {"bsdf", 5}, {"light", 5}, {"aim", 5},
    {"camera", 5},
    {"path", 6}, {"radius", 6}, {"diff", 6},
    {"pt", 7}, {"photon", 7}, {"sppm", 7}, {"compose", 7},
    {"bars", 8}, {"target", 8}, {"balance", 8},
    {"analyse", 9}, {"stats", 9}, {"ckpt", 9},
    {"render", 10},
    {"cli", 11}, {"main", 11},
};
#define NMODULES ((int)(sizeof modules / sizeof modules[0]))

struct file {
    char name[64];     /* e.g. "bvh_build.c" */
    int module;        /* index in modules[], -1 unknown */
    int ninc;
    char inc[MAX_INC][64]; /* local includes, e.g. "bvh_impl.h" */
};

/* The module a file name belongs to: NAME.c, NAME.h, NAME_impl.h,
 * NAME_parse.c, NAME_build.c, NAME_surface.c, NAME_ckpt.c. */
static int module_of(const char *file)
{
    char base[64];
    size_t n = strcspn(file, ".");
    int i;
    if (n >= sizeof base)
        return -1;
    memcpy(base, file, n);
    base[n] = '\0';
    for (i = 0; i < NMODULES; i++) {
        size_t k = strlen(modules[i].name);
        if (strcmp(base, modules[i].name) == 0)
            return i;
        if (strncmp(base, modules[i].name, k) == 0 &&
            (strcmp(base + k, "_impl") == 0 || strcmp(base + k, "_parse") == 0 ||
             strcmp(base + k, "_build") == 0 || strcmp(base + k, "_surface") == 0 ||
             strcmp(base + k, "_ckpt") == 0 || strcmp(base + k, "_stats") == 0))
            return i;
    }
    return -1;
}

/* Read the file at path: count lines, check function lengths (a body opens
 * with "{" and closes with "}" in column 0, the house layout; a function
 * is its signature, from the line in column 0 that begins it, to its
 * closing "}"), collect includes into f (if non-NULL). */
static void scan_path(const char *path, struct file *f)
{
    char line[4096];
    FILE *in;
    int lineno = 0, open_at = 0, sig_at = 0;
    in = fopen(path, "r");
    TEST_ASSERT(in != NULL, "open %s", path);
    if (!in)
        return;
    while (fgets(line, sizeof line, in)) {
        char inc[64];
        lineno++;
        if (!open_at && (isalpha((unsigned char)line[0]) || line[0] == '_'))
            sig_at = lineno;
        if (line[0] == '{')
            open_at = sig_at ? sig_at : lineno;
        else if (line[0] == '}' && open_at) {
            TEST_ASSERT(lineno - open_at + 1 <= 60, "%s:%d: a function of %d lines (at most 60)",
                        path, open_at, lineno - open_at + 1);
            open_at = sig_at = 0;
        }
        if (f && sscanf(line, " # include \"%63[^\"]\"", inc) == 1 && f->ninc < MAX_INC)
            strcpy(f->inc[f->ninc++], inc);
    }
    fclose(in);
    TEST_ASSERT(lineno <= 600, "%s: %d lines (at most 600)", path, lineno);
}

static void scan(struct file *f)
{
    char path[128];
    snprintf(path, sizeof path, "src/%.63s", f->name);
    scan_path(path, f);
}

/* The tools keep the rules of src/ (files under 600 lines, functions
 * under 60; docs/design.md): every .c and .h in tools/ and its folders. */
static void scan_tools(void)
{
    FILE *p = popen("ls tools/*.[ch] tools/*/*.[ch] tools/*/*/*.[ch] 2>/dev/null", "r");
    char path[256];
    int n = 0;
    TEST_ASSERT(p != NULL, "ls tools");
    while (p && fscanf(p, "%255s", path) == 1) {
        scan_path(path, NULL);
        n++;
    }
    if (p)
        pclose(p);
    TEST_ASSERT(n >= 15, "%d C files in tools/ (run from the repository root)", n);
}

static int find_file(const struct file *fs, int n, const char *name)
{
    int i;
    for (i = 0; i < n; i++)
        if (strcmp(fs[i].name, name) == 0)
            return i;
    return -1;
}

/* Depth-first search for a cycle through file i (0 new, 1 on the path,
 * 2 done). */
static int cycle_from(const struct file *fs, int n, int i, int *mark)
{
    int k;
    if (mark[i] == 1)
        return 1;
    if (mark[i] == 2)
        return 0;
    mark[i] = 1;
    for (k = 0; k < fs[i].ninc; k++) {
        int j = find_file(fs, n, fs[i].inc[k]);
        if (j >= 0 && cycle_from(fs, n, j, mark)) {
            printf("cycle: %s includes %s\n", fs[i].name, fs[j].name);
            return 1;
        }
    }
    mark[i] = 2;
    return 0;
}

/* The source list: the .c and .h files of src/, from the shell (ISO C has no
 * directory listing; the test runs on the build host). */
static int list_sources(struct file *fs)
{
    FILE *p = popen("ls src", "r");
    char name[256];
    int n = 0;
    TEST_ASSERT(p != NULL, "ls src");
    if (!p)
        return 0;
    while (fscanf(p, "%255s", name) == 1 && n < MAX_FILES) {
        size_t k = strlen(name);
        if (k < 3 || k >= 64 || (strcmp(name + k - 2, ".c") && strcmp(name + k - 2, ".h")))
            continue;
        memset(&fs[n], 0, sizeof fs[n]);
        strcpy(fs[n].name, name);
        fs[n].module = module_of(name);
        n++;
    }
    pclose(p);
    return n;
}

/* tests/ is sorted by kind (docs/design.md, "Tests"); the Makefile builds
 * tests/KIND/test_*.c, so a test_*.c left at the top, as a merge from
 * before the sorting would leave it, would silently never run. */
static void check_tests_sorted(void)
{
    FILE *p = popen("ls tests/test_*.c tests/*/test_*.c 2>/dev/null", "r");
    static const char *const kinds[] = {"unit", "oracle", "cli", "tools", "house"};
    char path[256];
    int n = 0;
    TEST_ASSERT(p != NULL, "ls tests");
    while (p && fscanf(p, "%255s", path) == 1) {
        char kind[64];
        size_t i;
        int known = 0;
        n++;
        if (sscanf(path, "tests/%63[^/]/", kind) == 1 && strchr(path + 6, '/'))
            for (i = 0; i < sizeof kinds / sizeof kinds[0]; i++)
                known |= strcmp(kind, kinds[i]) == 0;
        TEST_ASSERT(known, "%s: a test belongs in one of tests/unit, oracle, cli, tools, house "
                           "(docs/design.md, \"Tests\")", path);
    }
    if (p)
        pclose(p);
    TEST_ASSERT(n >= 40, "%d tests found in tests/*/ (run from the repository root)", n);
}

int main(void)
{
    static struct file fs[MAX_FILES];
    int mark[MAX_FILES] = {0};
    int i, k, n = list_sources(fs), cyc = 0;
    TEST_ASSERT(n > 40, "%d source files found (run from the repository root)", n);
    for (i = 0; i < n; i++) {
        TEST_ASSERT(fs[i].module >= 0, "src/%s: a module missing from docs/design.md's table "
                                       "(and from tests/house/test_style.c)",
                    fs[i].name);
        scan(&fs[i]);
    }
    for (i = 0; i < n; i++)
        for (k = 0; k < fs[i].ninc; k++) {
            int m = module_of(fs[i].inc[k]), from = fs[i].module;
            TEST_ASSERT(m >= 0 && from >= 0 && modules[m].layer <= modules[from].layer,
                        "src/%s (layer %d) includes %s (layer %d): an arrow back up", fs[i].name,
                        from >= 0 ? modules[from].layer : -1, fs[i].inc[k],
                        m >= 0 ? modules[m].layer : -1);
        }
    for (i = 0; i < n; i++)
        cyc += cycle_from(fs, n, i, mark);
    TEST_ASSERT(cyc == 0, "no include cycle");
    scan_tools();
    check_tests_sorted();
    return TEST_REPORT("style");
}
