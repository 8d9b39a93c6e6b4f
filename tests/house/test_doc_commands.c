/* test_doc_commands.c -- the commands the docs show work as written, from
 * a fresh tree.
 *
 * A code block of README.md, the docs/ pages or tools/README.md that follows a
 * line `<!-- doc-test -->` is a promise: typed into a shell at the root of
 * a fresh clone after `make`, it runs and exits 0.  This test makes that
 * fresh clone (the tracked files, with their uncommitted changes, copied
 * to $MCPM_TMP/doc_commands; no build/), builds it as the README says
 * (`make mcpm tools`, default flags, whatever switches this build has;
 * OPT=-O0 in the cheap mode below, which compiles three times faster),
 * and runs every marked block there with `sh -e`, in the order of the
 * files.  A block marked `<!-- doc-test: full -->` (a full build, a long
 * render) runs only when MCPM_DOC_TEST=full.
 *
 * Cheap by default: build/mcpm of the fresh tree is then a two-line
 * wrapper that appends `--size 64x64 --iterations 2 --photons-deposit 2000`
 * to every call (the last value of an option wins), so a block renders in
 * well under a second and still writes every file it names.  MCPM_DOC_TEST=full runs
 * the blocks exactly as written, at their own sizes (minutes).
 * MCPM_TEST_QUICK=1 (the second and later configurations of .ci/run) skips
 * the whole test: the blocks do not depend on the build's switches.
 * Without git (no tracked-file list) it says skipped.  Run from the
 * repository root with scratch files in $MCPM_TMP (default build/tmp). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "test.h"

#define MAX_BLOCK 8192

static int shell(const char *cmd)
{
    int rc = system(cmd);
    return rc != -1 && WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* The last lines of file path, for a failure message. */
static void tail_of(const char *path, char *out, size_t cap)
{
    char buf[MAX_BLOCK];
    size_t n;
    FILE *f = fopen(path, "rb");
    out[0] = '\0';
    if (!f)
        return;
    n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    {
        const char *from = n > cap - 1 ? buf + n - (cap - 1) : buf;
        memcpy(out, from, strlen(from) + 1);
    }
}

/* Copy the tracked files to tree/ and build mcpm and the tools there; in
 * cheap mode put the wrapper in place of build/mcpm.  0, or -1. */
static int fresh_tree(const char *tree, int full)
{
    char cmd[4096], log[1100], why[1200];
    snprintf(cmd, sizeof cmd,
             "rm -rf '%s' && mkdir -p '%s' && git ls-files | while IFS= read -r f; do "
             "[ -f \"$f\" ] && printf '%%s\\n' \"$f\"; done | tar -cf - -T - | (cd '%s' && tar -xf -)",
             tree, tree, tree);
    if (shell(cmd) != 0)
        return -1;
    /* A make above this one passes its switches in MAKEFLAGS and, for the
     * ones given on its command line, in the environment too: the fresh
     * tree is the plain build of a fresh clone. */
    snprintf(cmd, sizeof cmd,
             "cd '%s' && unset MAKEFLAGS MFLAGS MAKELEVEL BUILD REAL SAN THREADS PLATFORM OPT && "
             "make -j2 BUILD=build %s mcpm tools >prep.log 2>&1",
             tree, full ? "" : "OPT=-O0");
    snprintf(log, sizeof log, "%s/prep.log", tree);
    if (shell(cmd) != 0) {
        tail_of(log, why, sizeof why);
        TEST_ASSERT(0, "make mcpm tools in the fresh tree failed:\n%s", why);
        return -1;
    }
    if (full)
        return 0;
    snprintf(cmd, sizeof cmd,
             "cd '%s' && mv build/mcpm build/mcpm.bin && printf '#!/bin/sh\\nexec \"$0.bin\" "
             "\"$@\" --size 64x64 --iterations 2 --photons-deposit 2000\\n' >build/mcpm && chmod +x build/mcpm",
             tree);
    return shell(cmd) == 0 ? 0 : -1;
}

/* Run one block (its text in code) in tree as tree/block.sh; the check
 * names doc:line. */
static void run_block(const char *tree, const char *doc, int line, const char *code)
{
    char path[1100], cmd[2400], why[1200];
    FILE *f;
    snprintf(path, sizeof path, "%s/block.sh", tree);
    f = fopen(path, "w");
    TEST_ASSERT(f != NULL, "write %s", path);
    if (!f)
        return;
    fputs(code, f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "cd '%s' && sh -e block.sh >block.log 2>&1", tree);
    if (shell(cmd) != 0) {
        snprintf(path, sizeof path, "%s/block.log", tree);
        tail_of(path, why, sizeof why);
        TEST_ASSERT(0, "%s:%d: the block fails as written:\n%s\n--- its output ends:\n%s", doc,
                    line, code, why);
    } else {
        TEST_ASSERT(1, "ran");
    }
}

/* The marked blocks of one document; returns how many ran. */
static int run_doc(const char *tree, const char *doc, int full)
{
    char line[1024], code[MAX_BLOCK];
    int lineno = 0, want = 0, at = 0, n = 0;
    size_t len = 0;
    FILE *f = fopen(doc, "r");
    if (!f)
        return 0;
    while (fgets(line, sizeof line, f)) {
        int indented = strncmp(line, "    ", 4) == 0, blank = line[strspn(line, " \n")] == '\0';
        lineno++;
        if (want && len > 0 && !indented && !blank) { /* the block ended */
            run_block(tree, doc, at, code);
            n++;
            want = 0;
        }
        if (strncmp(line, "<!-- doc-test -->", 17) == 0 ||
            strncmp(line, "<!-- doc-test: full -->", 23) == 0) {
            want = full || line[13] != ':';
            len = 0;
            code[0] = '\0';
            if (!want)
                printf("# doc_commands: %s:%d needs MCPM_DOC_TEST=full\n", doc, lineno);
        } else if (want && indented && len + strlen(line) + 1 < sizeof code) {
            if (len == 0)
                at = lineno;
            len += (size_t)sprintf(code + len, "%s", line + 4);
        }
    }
    if (want && len > 0) {
        run_block(tree, doc, at, code);
        n++;
    }
    fclose(f);
    return n;
}

int main(void)
{
    const char *tmp = getenv("MCPM_TMP"), *mode = getenv("MCPM_DOC_TEST");
    const char *quick = getenv("MCPM_TEST_QUICK");
    int full = mode && strcmp(mode, "full") == 0, n = 0;
    char tree[1024];
    FILE *p;
    char doc[256];
    if (quick && strcmp(quick, "1") == 0 && !full) {
        printf("# doc_commands: skipped: MCPM_TEST_QUICK=1 (the blocks do not depend on the "
               "build's switches)\n");
        return TEST_REPORT("doc_commands");
    }
    if (shell("git ls-files README.md >/dev/null 2>&1") != 0) {
        printf("# doc_commands: skipped: no git work tree to take the tracked files from\n");
        return TEST_REPORT("doc_commands");
    }
    snprintf(tree, sizeof tree, "%s/doc_commands", tmp ? tmp : "build/tmp");
    if (tree[0] != '/') { /* the blocks run in the tree: make the path absolute */
        char cwd[512];
        FILE *c = popen("pwd", "r");
        if (c && fgets(cwd, sizeof cwd, c)) {
            cwd[strcspn(cwd, "\n")] = '\0';
            snprintf(tree, sizeof tree, "%s/%s/doc_commands", cwd, tmp ? tmp : "build/tmp");
        }
        if (c)
            pclose(c);
    }
    if (fresh_tree(tree, full) != 0) {
        TEST_ASSERT(0, "could not make the fresh tree %s", tree);
        return TEST_REPORT("doc_commands");
    }
    p = popen("ls README.md docs/*.md tools/README.md", "r");
    while (p && fscanf(p, "%255s", doc) == 1)
        n += run_doc(tree, doc, full);
    if (p)
        pclose(p);
    TEST_ASSERT(n >= 3, "%d marked blocks ran (README.md and docs/ mark at least 3)", n);
    return TEST_REPORT("doc_commands");
}
