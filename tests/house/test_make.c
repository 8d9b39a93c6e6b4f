/* test_make.c -- the Makefile's switches take effect in an existing build.
 *
 * Every object depends on a stamp file named after the compiler flags
 * (build/flags.HASH), so changing CC, THREADS, REAL, SAN or OPT must make
 * an existing build folder out of date.  The check asks make itself
 * (`make -q`, which builds nothing): with REAL flipped against this
 * build's, the library must need rebuilding (exit 1: not up to date; 0
 * would mean the switch is silently ignored and the old objects reused,
 * 2 is an error of make).  The folder is the one MCPM_BIN is in, as `make
 * test` sets it; without MCPM_BIN, or where make is not installed, the
 * check is skipped and says so.
 *
 * The Makefile's opening comment is its manual: every `make TARGET` it
 * names must be a target, and the parts `all` is made of (mcpm, tests,
 * tools) can be made alone.
 * Run from the repository root. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "test.h"

#ifdef MCPM_REAL_DOUBLE
#define OTHER_REAL "float"
#else
#define OTHER_REAL "double"
#endif

/* The exit status of `make -q` for target in build folder b with extra
 * variable assignments; -1 if it could not run. */
static int make_q(const char *b, const char *vars, const char *target)
{
    char cmd[1024];
    int rc;
    snprintf(cmd, sizeof cmd, "make -q BUILD='%s' %s '%s/%s' >/dev/null 2>&1", b, vars, b, target);
    rc = system(cmd);
    return rc != -1 && WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* The targets make knows (its database, `make -qp`, which runs no recipe:
 * make -q and make -n still run a recipe line that calls $(MAKE)), one
 * name per line between newlines in buf; returns how many. */
static int make_targets(const char *b, char *buf, size_t cap)
{
    char cmd[1024], line[4096];
    size_t len = 1;
    int n = 0;
    FILE *p;
    snprintf(cmd, sizeof cmd, "make -qp BUILD='%s' 2>/dev/null", b);
    buf[0] = '\n';
    buf[1] = '\0';
    if (!(p = popen(cmd, "r")))
        return 0;
    while (fgets(line, sizeof line, p)) {
        size_t k = strspn(line, "abcdefghijklmnopqrstuvwxyz-_");
        if (k == 0 || line[k] != ':' || line[k + 1] == '=' || len + k + 2 >= cap)
            continue;
        memcpy(buf + len, line, k);
        buf[len + k] = '\n';
        buf[len + k + 1] = '\0';
        len += k + 1;
        n++;
    }
    pclose(p);
    return n;
}

/* Is word one of the names in list (as make_targets fills it)? */
static int listed(const char *list, const char *word)
{
    char key[80];
    snprintf(key, sizeof key, "\n%s\n", word);
    return strstr(list, key) != NULL;
}

/* Every `#   make WORD` line of the Makefile's opening comment names a
 * target, and all, tests and tools exist. */
static void test_comment_targets(const char *b)
{
    static char targets[65536];
    char line[512];
    int n = 0;
    FILE *f = fopen("Makefile", "r");
    TEST_ASSERT(make_targets(b, targets, sizeof targets) > 0, "make -qp listed no target");
    TEST_ASSERT(f != NULL, "cannot open Makefile (run from the repository root)");
    while (f && fgets(line, sizeof line, f) && line[0] == '#') {
        char word[64];
        /* "#   make WORD", not the bare "#   make   ..." nor "make VAR=..." */
        if (strncmp(line, "#   make ", 9) != 0 || sscanf(line + 9, "%63[a-z-]", word) != 1)
            continue;
        n++;
        TEST_ASSERT(listed(targets, word), "the Makefile's comment names `make %s`: no such target",
                    word);
    }
    if (f)
        fclose(f);
    TEST_ASSERT(n >= 10, "only %d `make TARGET` lines in the Makefile's comment", n);
    TEST_ASSERT(listed(targets, "all") && listed(targets, "tests") && listed(targets, "tools") &&
                    listed(targets, "mcpm"),
                "targets all, mcpm, tests and tools: %d %d %d %d", listed(targets, "all"),
                listed(targets, "tests"), listed(targets, "tools"), listed(targets, "mcpm"));
}

int main(void)
{
    const char *bin = getenv("MCPM_BIN");
    char b[512];
    const char *slash;
    if (!bin || !(slash = strrchr(bin, '/')) || (size_t)(slash - bin) >= sizeof b ||
        system("make --version >/dev/null 2>&1") != 0) {
        printf("# make: skipped (needs MCPM_BIN and make; run through make test)\n");
        TEST_ASSERT(1, "skipped");
        return TEST_REPORT("make");
    }
    memcpy(b, bin, (size_t)(slash - bin));
    b[slash - bin] = '\0';
    TEST_ASSERT(make_q(b, "REAL=" OTHER_REAL, "libmcpm.a") == 1,
                "make -q REAL=%s in %s: exit %d, want 1 (out of date: a switch must rebuild)",
                OTHER_REAL, b, make_q(b, "REAL=" OTHER_REAL, "libmcpm.a"));
    TEST_ASSERT(make_q(b, "REAL=" OTHER_REAL " OPT=-O1", "obj/tests/test_make.o") == 1,
                "make -q OPT=-O1 in %s: a test's object must be rebuilt too", b);
    test_comment_targets(b);
    return TEST_REPORT("make");
}
