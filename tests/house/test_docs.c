/* test_docs.c -- the documentation names only what exists.
 *
 * A reader follows the docs into the code, so every name they give must be
 * found where they say:
 *  - each `file:function` anchor of docs/reading.md names a function (or a
 *    table, or a macro) defined in that file;
 *  - each path of the tree that README.md or a doc in docs/ mentions (src/...,
 *    tools/..., tests/..., scenes/..., docs/...) exists as written;
 *  - each `name()` is defined in the source file named last before it on
 *    the same line (or table cell), or in that file's header; a name with
 *    another module's prefix (`path_next()` after `src/photon.c`) need only
 *    be defined somewhere in src/, tools/ or tests/, as must every
 *    prefixed name with no file before it;
 *  - each upper-case `SYMBOL_NAME` in backquotes occurs in the code, the
 *    Makefile or the CI script.
 * "Defined" means the house layout: the name starts a declaration in
 * column 0 (`static void trace_path(`, `MCPM_INLINE int pathexpr_step(`,
 * `static const char *const pe_names[][2] =`) or follows `#define`.
 *
 * Run from the repository root (like every test that reads scenes/). */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "test.h"

#define MAX_NAMES 512

/* The whole file, NUL-terminated; NULL if it cannot be read. */
static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    long n;
    if (!f)
        return NULL;
    if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0 &&
        (buf = malloc((size_t)n + 1)) != NULL) {
        size_t got = fread(buf, 1, (size_t)n, f);
        buf[got] = '\0';
    }
    fclose(f);
    return buf;
}

static int ident_char(int c)
{
    return isalnum((unsigned char)c) || c == '_';
}

/* Is `name` an identifier at p (not part of a longer one)? */
static int word_at(const char *text, const char *p, const char *name)
{
    size_t k = strlen(name);
    return strncmp(p, name, k) == 0 && !ident_char(p[k]) && (p == text || !ident_char(p[-1]));
}

/* q is at the "(" of a parameter list: is the list followed by a body? */
static int opens_body(const char *q)
{
    int depth = 0;
    for (; *q; q++) {
        depth += (*q == '(') - (*q == ')');
        if (depth == 0)
            break;
    }
    if (!*q)
        return 0;
    q++;
    while (isspace((unsigned char)*q))
        q++;
    return *q == '{';
}

/* Does a column-0 line of `text` define `name`: the name followed by a
 * parameter list and a body, by "[" or " =", or after #define? */
static int defines(const char *text, const char *name)
{
    const char *line = text;
    while (*line) {
        const char *end = strchr(line, '\n'), *p;
        size_t len = end ? (size_t)(end - line) : strlen(line);
        if (len > 0 && !isspace((unsigned char)line[0]) && line[0] != '/' && line[0] != '*')
            for (p = line; p < line + len; p++) {
                const char *q;
                if (!word_at(text, p, name))
                    continue;
                q = p + strlen(name);
                while (*q == ' ')
                    q++;
                if (strncmp(line, "#define", 7) == 0 || *q == '[' || *q == '=' ||
                    (*q == '(' && opens_body(q)))
                    return 1;
            }
        line = end ? end + 1 : line + len;
    }
    return 0;
}

static int file_defines(const char *path, const char *name)
{
    char *t = slurp(path);
    int ok = t && defines(t, name);
    free(t);
    return ok;
}

/* src/X.c or src/X.h defines name. */
static int module_defines(const char *path, const char *name)
{
    char other[256];
    size_t n = strlen(path);
    if (file_defines(path, name))
        return 1;
    if (n < 2 || n >= sizeof other || path[n - 2] != '.')
        return 0;
    memcpy(other, path, n + 1);
    other[n - 1] = path[n - 1] == 'c' ? 'h' : 'c';
    return file_defines(other, name);
}

/* The files `ls PATTERN` lists, one per slot of out[]; their count. */
static int list(const char *pattern, char out[][256], int max)
{
    char cmd[600];
    FILE *p;
    int n = 0;
    snprintf(cmd, sizeof cmd, "ls %s 2>/dev/null", pattern);
    p = popen(cmd, "r");
    if (!p)
        return 0;
    while (n < max && fscanf(p, "%255s", out[n]) == 1)
        n++;
    pclose(p);
    return n;
}

static char code_files[MAX_NAMES][256], script_files[MAX_NAMES][256];
static int ncode, nscript;

/* Any file of src/, tools/, tests/ defines name. */
static int defined_anywhere(const char *name)
{
    int i;
    for (i = 0; i < ncode; i++)
        if (file_defines(code_files[i], name))
            return 1;
    return 0;
}

/* name occurs as a word in the code, its scripts, the Makefile or .ci/run. */
static int occurs_anywhere(const char *name)
{
    int i, found = 0;
    for (i = 0; i < nscript && !found; i++) {
        char *t = slurp(script_files[i]), *p;
        for (p = t; p && *p && !found; p++)
            found = word_at(t, p, name);
        free(t);
    }
    return found;
}

/* Copy the identifier at p into out (at most n-1 chars); its length. */
static size_t take_ident(const char *p, char *out, size_t n)
{
    size_t k = 0;
    while (ident_char(p[k]) && k + 1 < n) {
        out[k] = p[k];
        k++;
    }
    out[k] = '\0';
    return k;
}

/* The anchors "DIR/FILE.[ch]:function" of docs/reading.md. */
static void check_anchors(void)
{
    char *t = slurp("docs/reading.md"), *p;
    int n = 0;
    TEST_ASSERT(t != NULL, "docs/reading.md exists");
    for (p = t; p && *p; p++) {
        char path[256], fn[128];
        size_t k = 0;
        if (!(strncmp(p, "src/", 4) == 0 || strncmp(p, "tools/", 6) == 0) ||
            (p > t && (ident_char(p[-1]) || p[-1] == '/')))
            continue;
        while ((ident_char(p[k]) || p[k] == '/' || p[k] == '.') && k + 1 < sizeof path) {
            path[k] = p[k];
            k++;
        }
        path[k] = '\0';
        if (p[k] != ':' || !take_ident(p + k + 1, fn, sizeof fn))
            continue;
        n++;
        TEST_ASSERT(file_defines(path, fn), "docs/reading.md: %s:%s is not defined there", path,
                    fn);
    }
    TEST_ASSERT(n >= 30, "docs/reading.md has %d file:function anchors (the call chain needs 30)", n);
    free(t);
}

/* A path token of the tree at p ("src/pt.c", "tests/bad/"), or 0. */
static size_t path_token(const char *text, const char *p, char *out, size_t n)
{
    static const char *const roots[] = {"src/", "tools/", "tests/", "scenes/", "docs/"};
    size_t k = 0, r;
    int root = 0;
    for (r = 0; r < sizeof roots / sizeof roots[0]; r++)
        root |= strncmp(p, roots[r], strlen(roots[r])) == 0;
    if (!root || (p > text && (ident_char(p[-1]) || strchr("/.-~$", p[-1]))))
        return 0;
    while ((ident_char(p[k]) || strchr("/.-", p[k])) && p[k] && k + 1 < n) {
        out[k] = p[k];
        k++;
    }
    while (k > 0 && (out[k - 1] == '.' || out[k - 1] == '-'))
        k--; /* the sentence's full stop */
    out[k] = '\0';
    return k;
}

/* Placeholders a reader is meant to fill in: tests/KIND/test_NAME.c, src/F, a
 * glob. */
static int placeholder(const char *path, const char *after)
{
    const char *q;
    for (q = path; *q; q++) /* a capitalised word: NAME, F */
        if (isupper((unsigned char)*q) && (q == path || !isalnum((unsigned char)q[-1])) &&
            (isupper((unsigned char)q[1]) || !isalnum((unsigned char)q[1])))
            return 1;
    return *after == '*' || *after == '{' || strstr(path, "..") != NULL;
}

static void check_paths(const char *doc, const char *t)
{
    const char *p;
    for (p = t; *p; p++) {
        char path[256];
        struct stat sb;
        size_t k = path_token(t, p, path, sizeof path);
        if (!k || placeholder(path, p + k))
            continue;
        TEST_ASSERT(stat(path, &sb) == 0, "%s names %s, which does not exist", doc, path);
        p += k - 1;
    }
}

/* Does the module prefix of name ("sppm" of sppm_update) name a module? */
static int has_module_prefix(const char *name)
{
    char path[128];
    struct stat sb;
    size_t k = strcspn(name, "_");
    if (k == 0 || k >= 64 || name[k] != '_')
        return 0;
    snprintf(path, sizeof path, "src/%.*s.h", (int)k, name);
    return stat(path, &sb) == 0;
}

/* Is file ("src/kd.c") of the module name's prefix names ("kd_build")? */
static int same_module(const char *file, const char *name)
{
    const char *base = strrchr(file, '/');
    size_t k = strcspn(name, "_");
    base = base ? base + 1 : file;
    return strncmp(base, name, k) == 0 && (base[k] == '.' || base[k] == '_');
}

/* One backquoted span of a line: `name()` or `SYMBOL_NAME`; file is the
 * source file the line named last before it ("" if none). */
static void check_span(const char *doc, int lineno, const char *s, size_t n, const char *file)
{
    char name[128];
    size_t k = take_ident(s, name, sizeof name);
    int upper = k > 0, i;
    for (i = 0; i < (int)k; i++)
        upper &= isupper((unsigned char)name[i]) || isdigit((unsigned char)name[i]) ||
                 name[i] == '_';
    if (k > 0 && k + 2 == n && s[k] == '(' && s[k + 1] == ')') {
        if (*file && (!has_module_prefix(name) || same_module(file, name)))
            TEST_ASSERT(module_defines(file, name), "%s:%d: %s() is not defined in %s", doc,
                        lineno, name, file);
        else if (has_module_prefix(name))
            TEST_ASSERT(defined_anywhere(name), "%s:%d: %s() is defined nowhere", doc, lineno,
                        name);
    } else if (upper && k == n && strchr(name, '_') && isalpha((unsigned char)name[0])) {
        TEST_ASSERT(occurs_anywhere(name), "%s:%d: %s occurs nowhere in the code", doc, lineno,
                    name);
    }
}

/* Is path a source file (src/x.c, tools/y.h)? */
static int source_file(const char *path)
{
    size_t m = strlen(path);
    return m > 2 && path[m - 2] == '.' && strchr("ch", path[m - 1]) &&
           strncmp(path, "docs/", 5) != 0;
}

/* Walk one doc line: track the last source file named, check the spans. */
static void check_line(const char *doc, int lineno, const char *line, size_t len)
{
    char file[256] = "", path[256];
    const char *p = line, *end = line + len;
    while (p < end) {
        size_t k = path_token(line, p, path, sizeof path);
        if (*p == '|')
            file[0] = '\0'; /* a new table cell */
        if (k && source_file(path))
            memcpy(file, path, strlen(path) + 1);
        if (*p == '`') {
            const char *q = memchr(p + 1, '`', (size_t)(end - p - 1));
            if (!q)
                break;
            if (path_token(line, p + 1, path, sizeof path) && source_file(path))
                memcpy(file, path, strlen(path) + 1);
            else
                check_span(doc, lineno, p + 1, (size_t)(q - p - 1), file);
            p = q + 1;
            continue;
        }
        p += k ? k : 1;
    }
}

static void check_names(const char *doc, const char *t)
{
    const char *line = t;
    int lineno = 1;
    while (*line) {
        const char *end = strchr(line, '\n');
        size_t len = end ? (size_t)(end - line) : strlen(line);
        check_line(doc, lineno, line, len);
        line += len + (end != NULL);
        lineno++;
    }
}

int main(void)
{
    static char docs[64][256];
    int i, ndocs;
    ncode = list("src/*.[ch] tools/*.[ch] tools/*/*.[ch] tools/*/*/*.[ch] tests/*.[ch] tests/*/*.[ch]",
                 code_files, MAX_NAMES);
    TEST_ASSERT(ncode > 50, "%d source files found (run from the repository root)", ncode);
    nscript = list("src/*.[ch] tools/*.[ch] tools/*/*.[ch] tools/*/*/*.[ch] tools/*/*.sh tools/*/*.py "
                   "tests/*.[ch] tests/*/*.[ch] tests/*.sh tests/fuzz/*.sh Makefile .ci/run",
                   script_files, MAX_NAMES);
    check_anchors();
    ndocs = list("README.md docs/*.md tools/README.md", docs, 64);
    TEST_ASSERT(ndocs >= 10, "%d documents found", ndocs);
    for (i = 0; i < ndocs; i++) {
        char *t = slurp(docs[i]);
        TEST_ASSERT(t != NULL, "read %s", docs[i]);
        if (!t)
            continue;
        check_paths(docs[i], t);
        check_names(docs[i], t);
        free(t);
    }
    return TEST_REPORT("docs");
}
