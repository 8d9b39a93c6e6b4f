/* test_bench_compare.c -- tools/bench/bench_compare on two small hand-written
 * bench files (the format of tools/bench/bench.sh, docs/performance.md "make
 * bench: build/bench.txt"):
 *   - B/A for keys in both files, in A's order, comments and blank lines
 *     skipped, a lone value read as median = min = max;
 *   - `*` exactly where the min..max ranges do not overlap;
 *   - keys in one file only are listed as such;
 *   - a malformed line, a key given twice or a missing file exit 2 with
 *     file:line.
 * Runs the tool next to $MCPM_BIN, scratch files in $MCPM_TMP. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "test.h"

static char tool[2048], dir[1024];

static const char *const file_a =
    "# mcpm make bench: commit aaaa\n"
    "\n"
    "cornell.incoherent.1t.mrays=4.00 3.90 4.10\n"
    "cornell.hybrid.gather.share=0.20 0.18 0.22\n"
    "cornell.pt.scaling.2t=1.80 1.70 1.90\n"
    "gone.in.b=1 1 1\n"
    "zero.in.a=0 0 0\n";

static const char *const file_b =
    "# mcpm make bench: commit bbbb\n"
    "cornell.pt.scaling.2t=1.85 1.75 1.95\n"
    "cornell.incoherent.1t.mrays=5.00 4.90 5.10\n"
    "cornell.hybrid.gather.share=0.10\n"
    "new.in.b=2 1 3\n"
    "zero.in.a=0 0 0\n";

static int write_file(const char *name, const char *text)
{
    char path[1200];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "w");
    if (!f)
        return -1;
    fputs(text, f);
    return fclose(f);
}

/* Run the tool on two files of dir; returns its exit status, output in out. */
static int run(const char *a, const char *b, char *out, size_t n)
{
    char cmd[8192];
    FILE *p;
    size_t got;
    int st;
    snprintf(cmd, sizeof cmd, "'%s' '%s/%s' '%s/%s' 2>&1", tool, dir, a, dir, b);
    p = popen(cmd, "r");
    if (!p)
        return -1;
    got = fread(out, 1, n - 1, p);
    out[got] = '\0';
    st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* The output line of `key` (up to its newline) copied into line, or "". */
static void line_of(const char *out, const char *key, char *line, size_t n)
{
    const char *p = out, *end;
    size_t k = strlen(key);
    line[0] = '\0';
    for (; (p = strstr(p, key)) != NULL; p += k)
        if ((p == out || p[-1] == '\n') && p[k] == ' ') {
            end = strchr(p, '\n');
            k = end ? (size_t)(end - p) : strlen(p);
            snprintf(line, n, "%.*s", (int)k, p);
            return;
        }
}

static void test_ratios(void)
{
    char out[8192], l[256];
    double a, b, r;
    int rc = run("a.txt", "b.txt", out, sizeof out);
    TEST_ASSERT(rc == 0, "two readable files: exit 0 (%d): %s", rc, out);
    line_of(out, "cornell.incoherent.1t.mrays", l, sizeof l);
    TEST_ASSERT(sscanf(l, "%*s %lf %lf %lf", &a, &b, &r) == 3 && a == 4 && b == 5 &&
                    r > 1.2499 && r < 1.2501,
                "A, B and B/A = 1.25 (%s)", l);
    TEST_ASSERT(strchr(l, '*') != NULL, "4.9..5.1 does not overlap 3.9..4.1: flagged (%s)", l);
    line_of(out, "cornell.pt.scaling.2t", l, sizeof l);
    TEST_ASSERT(sscanf(l, "%*s %lf %lf %lf", &a, &b, &r) == 3 && r > 1.0277 && r < 1.0279,
                "B/A = 1.85 / 1.8 (%s)", l);
    TEST_ASSERT(l[0] && !strchr(l, '*'), "overlapping ranges: not flagged (%s)", l);
    line_of(out, "cornell.hybrid.gather.share", l, sizeof l);
    TEST_ASSERT(sscanf(l, "%*s %lf %lf %lf", &a, &b, &r) == 3 && r > 0.4999 && r < 0.5001 &&
                    strchr(l, '*'),
                "a lone value is median = min = max: 0.1 outside 0.18..0.22 (%s)", l);
    line_of(out, "zero.in.a", l, sizeof l);
    TEST_ASSERT(l[0] && !strchr(l, '*'), "0 against 0: compared, not flagged (%s)", l);
    TEST_ASSERT(strstr(out, "only in A: gone.in.b") != NULL, "a key in A only is listed");
    TEST_ASSERT(strstr(out, "only in B: new.in.b") != NULL, "a key in B only is listed");
    TEST_ASSERT(strstr(out, "4 keys in both, 2 in one file only") != NULL, "the counts: %s", out);
    TEST_ASSERT(strstr(out, "commit") == NULL, "comment lines are not figures");
    TEST_ASSERT(strstr(out, "cornell.incoherent") < strstr(out, "cornell.pt.scaling"),
                "keys come in A's order");
}

static void test_errors(void)
{
    char out[4096];
    int rc;
    write_file("bad.txt", "ok.key=1 1 1\nbroken.key=1 2\n");
    rc = run("a.txt", "bad.txt", out, sizeof out);
    TEST_ASSERT(rc == 2 && strstr(out, "bad.txt:2:") != NULL,
                "two numbers: exit 2 at file:line (%d: %s)", rc, out);
    write_file("bad.txt", "no equals sign here\n");
    rc = run("bad.txt", "b.txt", out, sizeof out);
    TEST_ASSERT(rc == 2 && strstr(out, "bad.txt:1:") != NULL, "no '=': exit 2 (%d: %s)", rc, out);
    write_file("bad.txt", "k=1 1 1\nk=2 2 2\n");
    rc = run("a.txt", "bad.txt", out, sizeof out);
    TEST_ASSERT(rc == 2 && strstr(out, "twice") != NULL, "a key given twice: exit 2 (%d: %s)", rc,
                out);
    write_file("bad.txt", "k=1 1 1 junk\n");
    rc = run("a.txt", "bad.txt", out, sizeof out);
    TEST_ASSERT(rc == 2, "trailing junk: exit 2 (%d: %s)", rc, out);
    rc = run("a.txt", "missing.txt", out, sizeof out);
    TEST_ASSERT(rc == 2 && strstr(out, "missing.txt") != NULL, "a missing file: exit 2 (%d: %s)",
                rc, out);
}

int main(void)
{
    const char *mcpm = getenv("MCPM_BIN"), *t = getenv("MCPM_TMP"), *slash;
    char mk[1200];
    if (!mcpm)
        mcpm = "build/mcpm";
    slash = strrchr(mcpm, '/');
    snprintf(tool, sizeof tool, "%.*sbench_compare", slash ? (int)(slash - mcpm + 1) : 0, mcpm);
    snprintf(dir, sizeof dir, "%s/bench_compare", t ? t : "build/tmp");
    snprintf(mk, sizeof mk, "mkdir -p '%s'", dir);
    if (system(mk) != 0 || write_file("a.txt", file_a) || write_file("b.txt", file_b)) {
        TEST_ASSERT(0, "cannot write the bench files in %s", dir);
        return TEST_REPORT("bench_compare");
    }
    test_ratios();
    test_errors();
    return TEST_REPORT("bench_compare");
}
