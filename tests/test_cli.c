/* test_cli.c -- the mcpm command line as a user meets it: bad input gets
 * `file:line: message`, exit status 2 and no output file; --threads does not
 * change a single bit of the image; --stats carries the paper's tables;
 * SIGINT finishes the iteration, writes a good image and exits 130.
 * Runs $MCPM_BIN (default build/mcpm) with scratch files in $MCPM_TMP. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "img.h"
#include "test.h"

static const char *bin, *tmp;

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Run a shell command line; returns the exit status (or -1). */
static int sh(const char *fmt, const char *a, const char *b)
{
    char cmd[4096];
    int rc;
    snprintf(cmd, sizeof cmd, fmt, a, b);
    rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* Read a whole (small) file into buf; returns its length or -1. */
static long slurp(const char *path, char *buf, long cap)
{
    FILE *f = fopen(path, "rb");
    long n;
    if (!f)
        return -1;
    n = (long)fread(buf, 1, (size_t)cap - 1, f);
    fclose(f);
    buf[n] = '\0';
    return n;
}

static void test_bad_input(void)
{
    static const struct {
        const char *args, *expect;
    } cases[] = {
        {"--algo foo S", "--algo 'foo': unknown algorithm"},
        {"--spp 0 S", "--spp '0': out of range"},
        {"--iterations 1.5 S", "--iterations '1.5': not a decimal integer"},
        {"--size 20000x10 S", "integers in [1, 16384]"},
        {"--size 10 S", "--size '10': not WxH"},
        {"-o OUT.jpg S", "unknown image extension"},
        {"--bogus S", "unknown option '--bogus'"},
        {"--threads", "--threads: missing value"},
        {"", "no scene file given"},
        {"--algo pt --pt-paths 'E(D' S", "missing ')'"},
        {"--aov novalue S", "--aov 'novalue': not FILE=EXPR"},
        {"--alpha 1 S", "--alpha '1': out of range"},
        {"--algo hybrid --pt-paths caustic S", "--pt-paths applies to --algo pt only"},
        {"B", "bad.scene:3: unknown directive 'spere'"},
        {"M", "cannot open"},
    };
    char scene[1024], bad[1024], out[1024], errf[1024], args[4096], msg[8192];
    size_t i;
    snprintf(scene, sizeof scene, "scenes/cornell.scene");
    snprintf(bad, sizeof bad, "%s/bad.scene", tmp);
    snprintf(out, sizeof out, "%s/cli_out.png", tmp);
    snprintf(errf, sizeof errf, "%s/cli_err.txt", tmp);
    write_file(bad, "camera 0 0 0 0 0 1 0 1 0 45\nmaterial m diffuse 0.5 0.5 0.5\nspere 0 0 0 1\n");
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *a = cases[i].args;
        char *p, expanded[1024];
        int rc;
        remove(out);
        /* S = the good scene, B = the bad one, M = a missing file, OUT = scratch */
        expanded[0] = '\0';
        for (p = (char *)a; *p; p++) {
            size_t n = strlen(expanded);
            if (p[0] == 'S' && (p[1] == '\0' || p[1] == ' ') && (p == a || p[-1] == ' '))
                snprintf(expanded + n, sizeof expanded - n, "%s", scene);
            else if (p[0] == 'B' && p[1] == '\0' && (p == a || p[-1] == ' '))
                snprintf(expanded + n, sizeof expanded - n, "%s", bad);
            else if (p[0] == 'M' && p[1] == '\0' && (p == a || p[-1] == ' '))
                snprintf(expanded + n, sizeof expanded - n, "%s/missing.scene", tmp);
            else if (strncmp(p, "OUT", 3) == 0) {
                snprintf(expanded + n, sizeof expanded - n, "%s/cli_out", tmp);
                p += 2;
            } else {
                expanded[n] = *p;
                expanded[n + 1] = '\0';
            }
        }
        snprintf(args, sizeof args, "%s -o %s --quiet --iterations 1 --size 8x8", expanded, out);
        if (strstr(a, "-o ") || strstr(a, "--threads"))
            snprintf(args, sizeof args, "--quiet %s", expanded);
        {
            char cmd[8192];
            int st;
            snprintf(cmd, sizeof cmd, "%s %s >/dev/null 2>%s", bin, args, errf);
            st = system(cmd);
            rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
        }
        slurp(errf, msg, sizeof msg);
        TEST_ASSERT(rc == 2, "'%s' exits 2 (got %d)", a, rc);
        TEST_ASSERT(strstr(msg, cases[i].expect) != NULL, "'%s' says '%s' (said: %.200s)", a,
                    cases[i].expect, msg);
        TEST_ASSERT(!exists(out), "'%s' writes no image", a);
    }
}

static void test_help(void)
{
    TEST_ASSERT(sh("%s --help >/dev/null%s", bin, "") == 0, "--help exits 0");
    TEST_ASSERT(sh("%s --version >/dev/null%s", bin, "") == 0, "--version exits 0");
}

static void test_threads_and_formats(void)
{
    char a[1024], b[1024], args[2048], ba[1 << 16], bb[1 << 16];
    const char *algos[3] = {"hybrid", "pt", "sppm"};
    int i;
    for (i = 0; i < 3; i++) {
        long na, nb;
        snprintf(a, sizeof a, "%s/t1.pfm", tmp);
        snprintf(b, sizeof b, "%s/t2.pfm", tmp);
        snprintf(args, sizeof args,
                 "--quiet --algo %s --size 24x20 --iterations 2 --photons-deposit 5000 "
                 "scenes/cornell.scene",
                 algos[i]);
        {
            char cmd[4096];
            snprintf(cmd, sizeof cmd, "%s --threads 1 -o %s %s", bin, a, args);
            TEST_ASSERT(system(cmd) == 0, "render with 1 thread");
            snprintf(cmd, sizeof cmd, "%s --threads 2 -o %s %s", bin, b, args);
            TEST_ASSERT(system(cmd) == 0, "render with 2 threads");
        }
        na = slurp(a, ba, sizeof ba);
        nb = slurp(b, bb, sizeof bb);
        TEST_ASSERT(na > 0 && na == nb && memcmp(ba, bb, (size_t)na) == 0,
                    "%s: --threads 1 and 2 files bit-identical", algos[i]);
    }
    /* PNG and PPM signatures */
    snprintf(a, sizeof a, "%s/f.png", tmp);
    snprintf(b, sizeof b, "%s/f.ppm", tmp);
    sh("%s --quiet --size 8x8 --iterations 1 -o %s scenes/cornell.scene", bin, a);
    sh("%s --quiet --size 8x8 --iterations 1 -o %s scenes/cornell.scene", bin, b);
    TEST_ASSERT(slurp(a, ba, sizeof ba) > 8 && memcmp(ba, "\x89PNG\r\n\x1a\n", 8) == 0, "PNG file");
    TEST_ASSERT(slurp(b, bb, sizeof bb) > 2 && memcmp(bb, "P6", 2) == 0, "PPM file");
    /* unwritable output: exit 1, nothing left behind */
    snprintf(a, sizeof a, "%s/no/such/dir/x.png", tmp);
    TEST_ASSERT(sh("%s --quiet --size 8x8 --iterations 1 -o %s scenes/cornell.scene 2>/dev/null",
                   bin, a) == 1,
                "unwritable output exits 1");
}

static void test_stats_and_aov(void)
{
    static const char *keys[] = {"iterations=3\n", "seconds.total=", "seconds.pt=",
                                 "seconds.photon_trace=", "seconds.gather=",
                                 "seconds.reconstruct=", "rays.traced=", "memory.peak_bytes=",
                                 "photons.emitted=", "photons.deposited=",
                                 "excluded.direct_caustic=", "excluded.indirect_caustic=",
                                 "passes=pt+photons+gather\n", "bias.clamp=none"};
    char st[1024], aov[1024], out[1024], cmd[4096], buf[8192];
    struct img im;
    struct err e;
    size_t i;
    snprintf(st, sizeof st, "%s/stats.txt", tmp);
    snprintf(aov, sizeof aov, "%s/caustic.pfm", tmp);
    snprintf(out, sizeof out, "%s/main.pfm", tmp);
    snprintf(cmd, sizeof cmd,
             "%s --quiet --size 16x16 --iterations 3 --photons-deposit 5000 --stats %s "
             "--aov %s=caustic -o %s scenes/cornell.scene",
             bin, st, aov, out);
    TEST_ASSERT(system(cmd) == 0, "hybrid render with stats and AOV");
    slurp(st, buf, sizeof buf);
    for (i = 0; i < sizeof keys / sizeof keys[0]; i++)
        TEST_ASSERT(strstr(buf, keys[i]) != NULL, "stats has '%s'", keys[i]);
    TEST_ASSERT(img_read_pfm(aov, &im, &e) == 0 && im.w == 16, "caustic AOV written");
    img_free(&im);
}

static void test_sigint(void)
{
    char out[1024], st[1024], iters[64];
    struct img im;
    struct err e;
    pid_t pid;
    int status = 0, code;
    struct timespec ts = {0, 600000000L};
    snprintf(out, sizeof out, "%s/sig.pfm", tmp);
    snprintf(st, sizeof st, "%s/sig.txt", tmp);
    snprintf(iters, sizeof iters, "%d", 100000);
    remove(out);
    pid = fork();
    if (pid == 0) {
        execl(bin, bin, "--quiet", "--size", "32x32", "--iterations", iters, "--stats", st, "-o",
              out, "scenes/cornell.scene", (char *)NULL);
        _exit(99);
    }
    nanosleep(&ts, NULL);
    kill(pid, SIGINT);
    waitpid(pid, &status, 0);
    code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    TEST_ASSERT(code == 130, "SIGINT exits 130 (got %d)", code);
    TEST_ASSERT(img_read_pfm(out, &im, &e) == 0 && im.w == 32, "SIGINT leaves a readable image");
    if (im.rgb) {
        double s = 0;
        int i;
        for (i = 0; i < 32 * 32 * 3; i++)
            s += (double)im.rgb[i];
        TEST_ASSERT(s > 0, "... with a rendered picture in it");
        img_free(&im);
    }
    TEST_ASSERT(exists(st), "SIGINT still writes the stats");
}

/* --preview rewrites the image while rendering: the file appears before
 * the render ends (polled for up to 60 s, so slow emulated targets pass too),
 * and after SIGKILL -- no final write -- it is readable. */
static void test_preview(void)
{
    char out[1024];
    struct img im;
    struct err e;
    pid_t pid;
    int status, waited = 0;
    struct timespec ts = {0, 100000000L};
    snprintf(out, sizeof out, "%s/preview.pfm", tmp);
    remove(out);
    pid = fork();
    if (pid == 0) {
        execl(bin, bin, "--quiet", "--size", "24x24", "--iterations", "1000000", "--preview",
              "0.2", "-o", out, "scenes/cornell.scene", (char *)NULL);
        _exit(99);
    }
    while (!exists(out) && waited < 600) {
        nanosleep(&ts, NULL);
        waited++;
    }
    nanosleep(&ts, NULL);
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    TEST_ASSERT(img_read_pfm(out, &im, &e) == 0 && im.w == 24, "--preview wrote a readable image");
    img_free(&im);
}

/* ---- option messages tell the truth ---- */

/* Run mcpm on the good scene with `args` last; the first stderr line goes
 * to `line` and the exit status is returned. */
static int msg_run(const char *args, char *line, size_t cap)
{
    char cmd[4096], errf[1024], buf[8192], *nl;
    int st;
    snprintf(errf, sizeof errf, "%s/msg_err.txt", tmp);
    snprintf(cmd, sizeof cmd,
             "%s --quiet -o %s/msg_out.png --iterations 1 --size 8x8 scenes/cornell.scene %s "
             ">/dev/null 2>%s",
             bin, tmp, args, errf);
    st = system(cmd);
    buf[0] = '\0';
    slurp(errf, buf, sizeof buf);
    if ((nl = strchr(buf, '\n')) != NULL)
        *nl = '\0';
    snprintf(line, cap, "%s", buf);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* One range per option, stated once in one format naming the option; one
 * number grammar (decimal, as in scene files); --seed is a uint64 read
 * exactly, never through a double. */
static void test_option_messages(void)
{
    static const struct {
        const char *args, *want;
    } cases[] = {
        {"--threads 1000", "mcpm: --threads '1000': out of range (an integer in [1, 256])"},
        {"--threads 1025", "mcpm: --threads '1025': out of range (an integer in [1, 256])"},
        {"--threads 0x2", "mcpm: --threads '0x2': not a decimal integer (an integer in [1, 256])"},
        {"--threads", "mcpm: --threads: missing value (an integer in [1, 256])"},
        {"--spp 0", "mcpm: --spp '0': out of range (an integer in [1, 65536])"},
        {"--iterations 1e3",
         "mcpm: --iterations '1e3': not a decimal integer (an integer in [1, 1000000000])"},
        {"--iterations 1.5",
         "mcpm: --iterations '1.5': not a decimal integer (an integer in [1, 1000000000])"},
        {"--alpha 0x0.8p0", "mcpm: --alpha '0x0.8p0': not a decimal number (a number in (0, 1))"},
        {"--alpha 1", "mcpm: --alpha '1': out of range (a number in (0, 1))"},
        {"--alpha 0", "mcpm: --alpha '0': out of range (a number in (0, 1))"},
        {"--time ' 5'", "mcpm: --time ' 5': not a decimal number (a number in [0, 1000000000])"},
        {"--time inf", "mcpm: --time 'inf': not a decimal number (a number in [0, 1000000000])"},
        {"--time 1e999", "mcpm: --time '1e999': out of range (a number in [0, 1000000000])"},
        {"--seed 18446744073709551616",
         "mcpm: --seed '18446744073709551616': out of range (an integer in [0, "
         "18446744073709551615])"},
        {"--seed 99999999999999999999999",
         "mcpm: --seed '99999999999999999999999': out of range (an integer in [0, "
         "18446744073709551615])"},
        {"--seed -1", "mcpm: --seed '-1': out of range (an integer in [0, 18446744073709551615])"},
        {"--size 20000x10",
         "mcpm: --size '20000x10': out of range (WxH, integers in [1, 16384])"},
        {"--size 0x10", "mcpm: --size '0x10': out of range (WxH, integers in [1, 16384])"},
        {"--size 10", "mcpm: --size '10': not WxH (WxH, integers in [1, 16384])"},
        {"--size ' 8x8'", "mcpm: --size ' 8x8': not WxH (WxH, integers in [1, 16384])"},
        {"--size", "mcpm: --size: missing value (WxH, integers in [1, 16384])"},
        {"--algo foo", "mcpm: --algo 'foo': unknown algorithm (hybrid, pt or sppm)"},
        {"-o x.jpg", "mcpm: -o 'x.jpg': unknown image extension (a file ending in .png, .ppm or "
                     ".pfm, or FORMAT:FILE as pfm:- (stdout))"},
        {"-o", "mcpm: -o: missing value (a file ending in .png, .ppm or .pfm, or FORMAT:FILE as "
               "pfm:- (stdout))"},
        {"--aov x.jpg=caustic", "mcpm: --aov 'x.jpg=caustic': unknown image extension (FILE=EXPR, "
                                "FILE ending in .png, .ppm or .pfm, or FORMAT:FILE as pfm:-)"},
        {"--aov", "mcpm: --aov: missing value (FILE=EXPR, FILE ending in .png, .ppm or .pfm, or "
                  "FORMAT:FILE as pfm:-)"},
    };
    char line[8192], st[1024], args[8192], buf[8192];
    size_t i;
    int rc;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        rc = msg_run(cases[i].args, line, sizeof line);
        TEST_ASSERT(rc == 2, "'%s' exits 2 (got %d)", cases[i].args, rc);
        TEST_ASSERT(strcmp(line, cases[i].want) == 0, "'%s' says\n  \"%s\", want\n  \"%s\"",
                    cases[i].args, line, cases[i].want);
    }
    /* the grammar of scene files: a leading '+' and exponents are fine */
    rc = msg_run("--spp +2 --time 1e1 --alpha 0.5e0", line, sizeof line);
    TEST_ASSERT(rc == 0, "'+2', '1e1', '0.5e0' accepted (got %d: %s)", rc, line);
    /* the ends of the seed range, exactly (2^53 + 1 used to become 2^53) */
    snprintf(st, sizeof st, "%s/msg_stats.txt", tmp);
    snprintf(args, sizeof args, "--seed 9007199254740993 --stats %s", st);
    TEST_ASSERT(msg_run(args, line, sizeof line) == 0, "seed 2^53+1 runs: %s", line);
    slurp(st, buf, sizeof buf);
    TEST_ASSERT(strstr(buf, "seed=9007199254740993\n") != NULL, "seed kept exactly");
    snprintf(args, sizeof args, "--seed 18446744073709551615 --stats %s", st);
    TEST_ASSERT(msg_run(args, line, sizeof line) == 0, "seed 2^64-1 runs: %s", line);
    slurp(st, buf, sizeof buf);
    TEST_ASSERT(strstr(buf, "seed=18446744073709551615\n") != NULL, "largest seed kept");
    /* a path expression's nesting counts only what the user wrote (the
     * expansion of `caustic` does not count), and its error points into
     * the user's text: the 101st '(' */
    {
        char e[512];
        int k, n = 0;
        for (k = 0; k < 101; k++)
            e[n++] = '(';
        n += sprintf(e + n, "caustic");
        for (k = 0; k < 101; k++)
            e[n++] = ')';
        e[n] = '\0';
        snprintf(args, sizeof args, "--algo pt --pt-paths '%s'", e);
        rc = msg_run(args, line, sizeof line);
        TEST_ASSERT(rc == 2 && strcmp(line, "mcpm: --pt-paths: path expression "
                                            "'((((((((((((((((((((((((((((((((((((((((...': "
                                            "nesting deeper than 100 levels at column 101") == 0,
                    "nesting error: %d \"%s\"", rc, line);
    }
    rc = msg_run("--algo pt --aov x.pfm='E(D'", line, sizeof line);
    TEST_ASSERT(rc == 2 && strcmp(line, "mcpm: --aov: path expression 'E(D': missing ')' at "
                                        "column 4") == 0,
                "aov expression error names the option: %d \"%s\"", rc, line);
    rc = msg_run("--pt-paths caustic", line, sizeof line);
    TEST_ASSERT(rc == 2 && strncmp(line, "mcpm: --pt-paths applies to --algo pt only", 42) == 0,
                "library messages carry 'mcpm:': %d \"%s\"", rc, line);
    /* reader warnings reach the user, once per kind, even with --quiet */
    {
        char obj[1024], sc[1024];
        snprintf(obj, sizeof obj, "%s/msg_w.obj", tmp);
        snprintf(sc, sizeof sc, "%s/msg_w.scene", tmp);
        write_file(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl nosuch\nf 1 2 3\nusemtl gone\nv 1 1 0\nf 2 4 3\n");
        write_file(sc, "camera 0.2 0.2 3  0.2 0.2 0  0 1 0  40\ninclude msg_w.obj\n"
                       "pointlight 0 0 2 1 1 1\n");
        snprintf(args, sizeof args, "%s --quiet -o %s/msg_w.png --iterations 1 --size 8x8 %s 2>%s",
                 bin, tmp, sc, st);
        rc = system(args);
        slurp(st, buf, sizeof buf);
        snprintf(args, sizeof args,
                 "%s:4: warning: material 'nosuch' is not defined (no mtllib defines it): using "
                 "the default material (diffuse grey 0.8) (2 times)\n",
                 obj);
        TEST_ASSERT(rc == 0 && strcmp(buf, args) == 0, "warning printed once: %d \"%s\"", rc, buf);
    }
    /* --help states the grammar */
    snprintf(args, sizeof args, "%s --help > %s", bin, st);
    TEST_ASSERT(system(args) == 0, "--help");
    slurp(st, buf, sizeof buf);
    TEST_ASSERT(strstr(buf, "Numbers are decimal") != NULL, "--help states the number grammar");
}
/* ---- end of: option messages tell the truth ---- */

/* Out of memory is a runtime failure, not bad input: exit 1 with the
 * message naming the allocation, and no output file.  The address space
 * is limited to 300 MB with ulimit -v, so the 4096x4096 render buffers
 * (about 2 GB) cannot be had.  Not under AddressSanitizer, which reserves
 * terabytes of shadow memory and cannot start under such a limit. */
static void test_out_of_memory(void)
{
#if defined(__SANITIZE_ADDRESS__)
    printf("out of memory: skipped under AddressSanitizer\n");
#else
    char cmd[4096], errf[1024], out[1024], buf[4096];
    int st, algo;
    static const char *algos[] = {"pt", "hybrid"};
    snprintf(errf, sizeof errf, "%s/oom_err.txt", tmp);
    snprintf(out, sizeof out, "%s/oom.pfm", tmp);
    for (algo = 0; algo < 2; algo++) {
        remove(out);
        snprintf(cmd, sizeof cmd,
                 "ulimit -v 300000 && exec %s --quiet --algo %s --size 4096x4096 --iterations 1 "
                 "--threads 1 -o %s scenes/cornell.scene 2>%s",
                 bin, algos[algo], out, errf);
        st = system(cmd);
        buf[0] = '\0';
        slurp(errf, buf, sizeof buf);
        TEST_ASSERT(WIFEXITED(st) && WEXITSTATUS(st) == 1 && strstr(buf, "out of memory") != NULL,
                    "--algo %s out of memory: exit %d (want 1), said: %.200s", algos[algo],
                    WIFEXITED(st) ? WEXITSTATUS(st) : -1, buf);
        TEST_ASSERT(!exists(out), "--algo %s out of memory: no output file", algos[algo]);
    }
#endif
}

/* An 8-bit --variance file holds the magnitudes: the sign that marks an
 * untrusted error bar only a .pfm keeps, and clamped it would read 0 (an
 * exact pixel).  Three iterations of PT mark many pixels. */
static void test_variance_8bit(void)
{
    char pfm[1024], ppm[1024], cmd[4096], *bytes = malloc(1 << 16);
    struct img v;
    struct err e;
    long n, i, marked = 0, wrong = 0, off;
    snprintf(pfm, sizeof pfm, "%s/var8.pfm", tmp);
    snprintf(ppm, sizeof ppm, "%s/var8.ppm", tmp);
    snprintf(cmd, sizeof cmd,
             "'%s' --quiet --algo pt --size 16x16 --iterations 3 --variance '%s' -o '%s/v8a.pfm' "
             "scenes/cornell.scene && '%s' --quiet --algo pt --size 16x16 --iterations 3 "
             "--variance '%s' -o '%s/v8b.pfm' scenes/cornell.scene",
             bin, pfm, tmp, bin, ppm, tmp);
    TEST_ASSERT(bytes && system(cmd) == 0, "render the variance as .pfm and .ppm");
    if (!bytes || img_read_pfm(pfm, &v, &e)) {
        free(bytes);
        return;
    }
    n = slurp(ppm, bytes, 1 << 16);
    off = n - (long)v.w * v.h * 3; /* the pixels end the file: the header is before */
    for (i = 0; off > 0 && i < (long)v.w * v.h * 3; i++) {
        marked += v.rgb[i] < 0;
        wrong += (unsigned char)bytes[off + i] != img_srgb8((float)fabs((double)v.rgb[i]));
    }
    TEST_ASSERT(off > 0 && marked > 0 && wrong == 0,
                "8-bit variance = sRGB of |v|: %ld of %ld values differ (%ld marked negative)",
                wrong, (long)v.w * v.h * 3, marked);
    img_free(&v);
    free(bytes);
}

int main(void)
{
    bin = getenv("MCPM_BIN") ? getenv("MCPM_BIN") : "build/mcpm";
    tmp = getenv("MCPM_TMP") ? getenv("MCPM_TMP") : "build/tmp";
    mkdir(tmp, 0777);
    if (!exists(bin)) {
        printf("FAIL: no binary at %s\n", bin);
        return 1;
    }
    test_help();
    test_bad_input();
    test_threads_and_formats();
    test_stats_and_aov();
    test_sigint();
    test_preview();
    test_option_messages();
    test_out_of_memory();
    test_variance_8bit();
    return TEST_REPORT("cli");
}
