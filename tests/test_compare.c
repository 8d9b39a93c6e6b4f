/* test_compare.c -- tools/compare, the consistency check of two renders:
 *   - synthetic images (a smooth truth plus Gaussian noise of known sigma,
 *     in two independent halves each): two unbiased "renders" are
 *     consistent for every one of 8 seeds; a 2 % bias planted in one
 *     region of B is flagged in that region, and only there, exit 1;
 *   - the same with per-pixel variance images (--var), and with regions
 *     from a mask;
 *   - real renders: two PT renders of the Cornell box with different seeds
 *     are consistent, and the z-map PNG is written.
 * Runs the tool next to $MCPM_BIN, scratch files in $MCPM_TMP. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "img.h"
#include "rng.h"
#include "test.h"

static char tool[2048], dir[1024], cmd_mkdir[1100];

static double gauss(struct rng *r)
{
    double u = rng_uniform_d(r), v = rng_uniform_d(r);
    return sqrt(-2 * log(1 - u)) * cos(2 * MCPM_PI * v);
}

/* A 64x64 "render" of a smooth image with noise sigma (relative 10 %); the
 * pixels of [32,64) x [0,32) scaled by `bias`; var != NULL: also write its
 * per-pixel variance. */
static int make(const char *name, uint64_t seed, double bias, const char *var)
{
    struct img im, v;
    struct err e;
    struct rng r = rng_make(seed, RNG_STREAM_TEST, 77, 0);
    char path[1200];
    int x, y, k, rc;
    img_alloc(&im, 64, 64, &e);
    img_alloc(&v, 64, 64, &e);
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++)
            for (k = 0; k < 3; k++) {
                size_t i = 3 * ((size_t)y * 64 + (size_t)x) + (size_t)k;
                double truth = 1 + 0.5 * sin(x * 0.1) * cos(y * 0.07) + 0.1 * k, s = 0.1 * truth;
                double f = (x >= 32 && y < 32) ? bias : 1;
                im.rgb[i] = (float)(f * (truth + s * gauss(&r)));
                v.rgb[i] = (float)(s * s);
            }
    snprintf(path, sizeof path, "%s/%s", dir, name);
    rc = img_write_file(&im, path, &e);
    if (var) {
        snprintf(path, sizeof path, "%s/%s", dir, var);
        rc |= img_write_file(&v, path, &e);
    }
    img_free(&im);
    img_free(&v);
    return rc;
}

/* Run the tool with arguments (file names relative to dir); returns its
 * exit status and the output in out. */
static int run(const char *args, char *out, size_t n)
{
    char cmd[8192];
    FILE *p;
    size_t got;
    int st;
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s 2>&1", dir, tool, args);
    p = popen(cmd, "r");
    if (!p)
        return -1;
    got = fread(out, 1, n - 1, p);
    out[got] = '\0';
    st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* Is a channel of region k (1-based) flagged in the tool's output?  The
 * region's lines run from "region k " to the next "region " or to the
 * closing verdict line. */
static int flagged(const char *out, int k)
{
    char key[32];
    const char *a, *b, *c;
    snprintf(key, sizeof key, "region %d ", k);
    a = strstr(out, key);
    if (!a)
        return -1;
    b = strstr(a + 1, "\nregion ");
    c = strstr(a + 1, "\nINCONSISTENT:");
    if (!c)
        c = strstr(a + 1, "\nconsistent:");
    if (!b || (c && c < b))
        b = c;
    c = strstr(a, "INCONSISTENT");
    return c && (!b || c < b);
}

/* tools/crosscheck.sh's table of a compare output `out` (CROSSCHECK_TABLE):
 * its header names the columns, a legend says what they hold, each row's
 * `detect` is the critical |z| times the relative standard error |rel / z|
 * of its channel of largest |z|, and the summary gives their median. */
static void test_table(const char *out)
{
    char path[1200], cmd[4096], got[8192], want[64], build[1024];
    const char *p = strstr(out, "|z| > ");
    const char *slash = strrchr(tool, '/');
    double zc = p ? atof(p + 6) : 0, rel = 0, z = 0, best = -1;
    FILE *f;
    int k;
    snprintf(path, sizeof path, "%s/cmp_out.txt", dir);
    if ((f = fopen(path, "w")) != NULL) {
        fputs(out, f);
        fclose(f);
    }
    snprintf(build, sizeof build, "%.*s", slash ? (int)(slash - tool) : 1, slash ? tool : ".");
    snprintf(cmd, sizeof cmd, "CROSSCHECK_TABLE='%s' sh tools/crosscheck.sh '%s' 2>&1", path, build);
    got[0] = '\0';
    if ((f = popen(cmd, "r")) != NULL) {
        got[fread(got, 1, sizeof got - 1, f)] = '\0';
        pclose(f);
    }
    TEST_ASSERT(strstr(got, " cycles_mean ") && strstr(got, " rel_diff ") && strstr(got, " detect ") &&
                    strstr(got, "columns: algo = the mcpm algorithm compared"),
                "the table's header and legend:\n%s", got);
    /* region 2 (the biased one): its channel of largest |z| */
    p = strstr(out, "region 2 ");
    for (k = 0; p && k < 3 && (p = strstr(p, " rel ")) != NULL; k++, p++) {
        double r = atof(p + 5), zz = atof(strstr(p, " z ") + 3);
        if (fabs(zz) > best) {
            best = fabs(zz);
            rel = r;
            z = zz;
        }
    }
    snprintf(want, sizeof want, " %.3f%%  ", zc * fabs(rel) / fabs(z));
    p = strstr(got, "\ntable ");
    p = p ? strstr(p + 1, "\ntable ") : NULL; /* the second row */
    TEST_ASSERT(zc > 0 && p && strstr(p, want) && strstr(p, want) < strchr(p + 1, '\n'),
                "region 2's detect is %.2f x |%g%% / %g| = %s:\n%s", zc, rel, z, want, got);
    TEST_ASSERT(strstr(got, "its noise detects a relative error of ") &&
                    strstr(got, "median of 3 counted rows"),
                "the summary: what size of error the noise can see:\n%s", got);
}

static void test_synthetic(void)
{
    char out[8192];
    int seed, rc, false_alarms = 0;
    for (seed = 0; seed < 8; seed++) {
        make("a1.pfm", 100 + 4 * seed, 1, NULL);
        make("a2.pfm", 101 + 4 * seed, 1, NULL);
        make("b1.pfm", 102 + 4 * seed, 1, NULL);
        make("b2.pfm", 103 + 4 * seed, 1, NULL);
        rc = run("--halves a2.pfm b2.pfm --rect 0,0,32,32 --rect 32,0,64,32 --rect 0,32,64,64 "
                 "a1.pfm b1.pfm",
                 out, sizeof out);
        false_alarms += rc != 0;
    }
    /* 9 tests per run at significance 1e-3 overall: a false alarm in 8 runs
     * has probability < 1 % */
    TEST_ASSERT(false_alarms == 0, "%d of 8 unbiased pairs called inconsistent:\n%s", false_alarms,
                out);
    /* a 2 % bias in region 2 (the noise of a region mean is 0.16 %) */
    make("b1.pfm", 202, 1.02, NULL);
    make("b2.pfm", 203, 1.02, NULL);
    rc = run("--halves a2.pfm b2.pfm --rect 0,0,32,32 --rect 32,0,64,32 --rect 0,32,64,64 "
             "--zmap z.png a1.pfm b1.pfm",
             out, sizeof out);
    TEST_ASSERT(rc == 1, "a planted 2 %% bias: exit %d, want 1:\n%s", rc, out);
    TEST_ASSERT(flagged(out, 1) == 0 && flagged(out, 2) == 1 && flagged(out, 3) == 0,
                "only region 2 flagged:\n%s", out);
    {
        char path[1200];
        FILE *f;
        snprintf(path, sizeof path, "%s/z.png", dir);
        f = fopen(path, "rb");
        TEST_ASSERT(f != NULL, "z-map written");
        if (f)
            fclose(f);
    }
    /* the map's legend says what its colours can mean: a smooth estimate
     * against skewed path-traced noise tints it where the means agree */
    TEST_ASSERT(strstr(out, "\nzmap z.png: per-pixel z") && strstr(out, "skewed") &&
                    strstr(out, "even where the region means agree"),
                "the z-map's legend:\n%s", out);
    test_table(out);
    /* the same from variance images, and regions from a mask */
    make("a1.pfm", 300, 1, "va.pfm");
    make("b1.pfm", 301, 1.05, "vb.pfm"); /* one image, no halves: sigma of a region mean 0.45 % */
    {
        struct img m;
        struct err e;
        char path[1200];
        int x, y;
        img_alloc(&m, 64, 64, &e);
        for (y = 0; y < 64; y++)
            for (x = 0; x < 64; x++) {
                float *px = &m.rgb[3 * ((size_t)y * 64 + (size_t)x)];
                px[0] = px[1] = px[2] = (x >= 32 && y < 32) ? 2.0f : (y >= 40 ? 1.0f : 0.0f);
            }
        snprintf(path, sizeof path, "%s/mask.pfm", dir);
        img_write_file(&m, path, &e);
        img_free(&m);
    }
    rc = run("--var va.pfm vb.pfm --mask mask.pfm a1.pfm b1.pfm", out, sizeof out);
    TEST_ASSERT(rc == 1 && flagged(out, 1) == 0 && flagged(out, 2) == 1,
                "--var and --mask: exit %d, region 2 (label 2) alone flagged:\n%s", rc, out);
    rc = run("--rect 0,0,65,10 a1.pfm b1.pfm", out, sizeof out);
    TEST_ASSERT(rc == 2, "a rectangle beyond the image: exit %d", rc);
    rc = run("a1.pfm b1.pfm", out, sizeof out);
    TEST_ASSERT(rc == 0 && strstr(out, "no verdict"), "no noise estimate: no verdict, exit %d", rc);
}

/* ------------------------------------------------- hostile input */

/* A w x 4 image of value v everywhere, pixel (1, 2) (rows from the top)
 * channel ch set to `odd` when ch >= 0. */
static void tiny(const char *name, double v, int ch, double odd, int w)
{
    struct img im;
    struct err e;
    char path[1200];
    size_t i;
    img_alloc(&im, w, 4, &e);
    for (i = 0; i < (size_t)w * 4 * 3; i++)
        im.rgb[i] = (float)v;
    if (ch >= 0)
        im.rgb[3 * (2 * (size_t)w + 1) + (size_t)ch] = (float)odd;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    img_write_file(&im, path, &e);
    img_free(&im);
}

/* Raw bytes into dir/name. */
static void raw(const char *name, const char *bytes, size_t n)
{
    char path[1200];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if ((f = fopen(path, "wb")) != NULL) {
        fwrite(bytes, 1, n, f);
        fclose(f);
    }
}

/* The four clean inputs of a --halves run and a clean variance image. */
static void clean_inputs(void)
{
    tiny("h_a.pfm", 1.0, -1, 0, 4);
    tiny("h_b.pfm", 1.01, -1, 0, 4);
    tiny("h_a2.pfm", 1.02, -1, 0, 4);
    tiny("h_b2.pfm", 0.99, -1, 0, 4);
    tiny("h_va.pfm", 1e-4, -1, 0, 4);
    tiny("h_vb.pfm", 1e-4, -1, 0, 4);
    tiny("h_m.pfm", 1.0, -1, 0, 4);
}

/* Run, want exit 2, the words w1 and w2 (when not NULL) in the output,
 * and no verdict printed. */
static void want_refused(const char *args, const char *w1, const char *w2)
{
    char out[8192];
    int rc = run(args, out, sizeof out);
    TEST_ASSERT(rc == 2 && (!w1 || strstr(out, w1)) && (!w2 || strstr(out, w2)) &&
                    !strstr(out, "consistent"),
                "compare %s: exit %d, want 2 naming '%s' '%s', no verdict:\n%s", args, rc,
                w1 ? w1 : "", w2 ? w2 : "", out);
}

#define HALVES "--halves h_a2.pfm h_b2.pfm "
#define VARS "--var h_va.pfm h_vb.pfm "

/* A negative variance is mcpm's mark of an untrusted error bar: its
 * magnitude is used, the region counts the marked pixels, and a channel
 * whose variance sits mostly on marked pixels has its verdict tagged. */
static void test_marked(void)
{
    char out[8192];
    int rc;
    clean_inputs();
    tiny("h_vb.pfm", 1e-4, 1, -1e-4, 4); /* one marked pixel, 1/32 of G's variance */
    rc = run(VARS "h_a.pfm h_b.pfm", out, sizeof out);
    TEST_ASSERT(rc == 0 && strstr(out, "error bar untrusted on 0 in A, 1 in B") &&
                    !strstr(out, "% of the variance on marked") && !strstr(out, "no verdict"),
                "one marked pixel with a small share: counted, verdict not tagged (exit %d):\n%s",
                rc, out);
    /* a marked pixel holding nearly all of G's variance (0.3 of 0.3031):
     * its magnitude gives the difference 0.01 a standard error of
     * sqrt(0.3031) / 16, z -0.29, and the verdict says it is not to be
     * relied on */
    tiny("h_vb.pfm", 1e-4, 1, -0.3, 4);
    rc = run(VARS "--rect 0,0,4,4 h_a.pfm h_b.pfm", out, sizeof out);
    TEST_ASSERT(strstr(out, "G: A 1  B 1.01  rel -0.990%  z -0.29  consistent  (error bar "
                            "untrusted: 99% of the variance on marked pixels)") &&
                    strstr(out, "error bar untrusted: 1 region-channel(s)") && rc == 0,
                "a marked pixel dominating G: magnitude used, verdict tagged (exit %d):\n%s", rc,
                out);
    /* -0 marks too (the sign bit): an error bar of 0 nobody vouches for */
    tiny("h_va.pfm", 1e-4, 0, -0.0, 4);
    tiny("h_vb.pfm", 1e-4, -1, 0, 4);
    rc = run(VARS "h_a.pfm h_b.pfm", out, sizeof out);
    TEST_ASSERT(strstr(out, "error bar untrusted on 1 in A, 0 in B") != NULL,
                "a variance of -0 is a mark (exit %d):\n%s", rc, out);
}

/* NaN, +Inf and -Inf in every channel of every input, in both noise
 * modes and the mask: exit 2, the file and the pixel named. */
static void test_nonfinite(void)
{
    static const char *const role[7] = {"h_a.pfm", "h_b.pfm", "h_a2.pfm", "h_b2.pfm",
                                        "h_va.pfm", "h_vb.pfm", "h_m.pfm"};
    static const char *const chname[3] = {"R", "G", "B"};
    const double bad[3] = {(double)NAN, (double)INFINITY, -(double)INFINITY};
    char out[8192], args[512];
    int r, b, ch, rc;
    clean_inputs();
    rc = run(HALVES "h_a.pfm h_b.pfm", out, sizeof out);
    TEST_ASSERT(rc == 0 || rc == 1, "the clean hostile-input set runs: exit %d:\n%s", rc, out);
    for (r = 0; r < 7; r++)
        for (b = 0; b < 3; b++)
            for (ch = 0; ch < 3; ch++) {
                char pix[64];
                clean_inputs();
                tiny(role[r], r >= 4 ? 1e-4 : 1.0, ch, bad[b], 4);
                snprintf(args, sizeof args, "%sh_a.pfm h_b.pfm",
                         r == 6 ? "--mask h_m.pfm " HALVES : r >= 4 ? VARS : HALVES);
                snprintf(pix, sizeof pix, "pixel (1, 2) %s", chname[ch]);
                want_refused(args, role[r], pix);
            }
    test_marked();
    /* halves that differ by more than the square root of FLT_MAX: their
     * variance is finite in double, and the verdict must see it */
    clean_inputs();
    tiny("h_a.pfm", 3e38, -1, 0, 4);
    tiny("h_a2.pfm", -3e38, -1, 0, 4);
    tiny("h_b.pfm", 3e38, -1, 0, 4);
    tiny("h_b2.pfm", -3e38, -1, 0, 4);
    rc = run(HALVES "h_a.pfm h_b.pfm", out, sizeof out);
    TEST_ASSERT(rc == 0 && strstr(out, "z +0.00") && !strstr(out, "nan"),
                "huge equal halves: consistent with z 0 (exit %d):\n%s", rc, out);
    tiny("h_b.pfm", -3e38, -1, 0, 4);
    tiny("h_b2.pfm", -3e38, -1, 0, 4);
    rc = run(HALVES "h_a.pfm h_b.pfm", out, sizeof out);
    /* A's mean 0 with a standard error of 3e38 / 4 over 16 pixels, B's
     * -3e38 without noise: z = 4, beyond the critical 3.59 */
    TEST_ASSERT(rc == 1 && strstr(out, "z +4.00") && !strstr(out, "nan"),
                "huge halves: z 4, inconsistent (exit %d):\n%s", rc, out);
}

/* A size that differs, an empty file and a truncated one, in each input. */
static void test_malformed(void)
{
    static const char *const role[6] = {"h_b.pfm", "h_a2.pfm", "h_b2.pfm",
                                        "h_va.pfm", "h_vb.pfm", "h_m.pfm"};
    static const char trunc[] = "PF\n4 4\n-1\n0123456789";
    char args[512];
    int r, k;
    for (r = 0; r < 6; r++) {
        snprintf(args, sizeof args, "%sh_a.pfm h_b.pfm",
                 r == 5 ? "--mask h_m.pfm " HALVES : r >= 3 ? VARS : HALVES);
        clean_inputs();
        tiny(role[r], 1.0, -1, 0, 5);
        want_refused(args, role[r], "5x4");
    }
    for (r = -1; r < 6; r++)
        for (k = 0; k < 2; k++) {
            const char *name = r < 0 ? "h_a.pfm" : role[r];
            snprintf(args, sizeof args, "%sh_a.pfm h_b.pfm",
                     r == 5 ? "--mask h_m.pfm " HALVES : r >= 3 ? VARS : HALVES);
            clean_inputs();
            raw(name, trunc, k ? sizeof trunc - 1 : 0);
            want_refused(args, name, NULL);
        }
    /* the four images of a --halves run are four renders */
    clean_inputs();
    want_refused("--halves h_a.pfm h_b2.pfm h_a.pfm h_b.pfm", "h_a.pfm", "same file");
    want_refused("--halves ./h_a.pfm h_b2.pfm h_a.pfm h_b.pfm", "h_a.pfm", "same file");
    want_refused("--halves h_a2.pfm h_a2.pfm h_a.pfm h_b.pfm", "h_a2.pfm", "same file");
    want_refused(HALVES "h_a.pfm h_a.pfm", "h_a.pfm", "same file");
}

/* Bytes of dir/name into buf; the length, or -1. */
static long slurp(const char *name, char *buf, size_t cap)
{
    char path[1200];
    FILE *f;
    size_t n;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (!(f = fopen(path, "rb")))
        return -1;
    n = fread(buf, 1, cap, f);
    fclose(f);
    return (long)n;
}

/* Names in dir, to see that nothing was left behind. */
static int entries(void)
{
    char cmd[1200], out[64];
    FILE *p;
    snprintf(cmd, sizeof cmd, "ls -a '%s' | wc -l", dir);
    if (!(p = popen(cmd, "r")))
        return -1;
    out[0] = '\0';
    if (!fgets(out, sizeof out, p))
        out[0] = '\0';
    pclose(p);
    return atoi(out);
}

/* --zmap naming an input, directly, as ./NAME, through a hard link and a
 * symlink: refused, the input unchanged, no file left behind; a z-map
 * that cannot be written is refused before the verdict. */
static void test_zmap_input(void)
{
    static const char *const zmap[] = {"h_a.pfm", "h_b.pfm", "h_a2.pfm", "h_b2.pfm", "h_m.pfm",
                                       "./h_a.pfm", "h_hard.pfm", "h_sym.pfm", "h_va.pfm"};
    char before[1024], after[1024], args[512], cmd[2400];
    size_t k;
    for (k = 0; k < sizeof zmap / sizeof zmap[0]; k++) {
        const char *victim = k == 8 ? "h_va.pfm" : k >= 5 ? "h_a.pfm" : zmap[k];
        long nb, na;
        int n0;
        clean_inputs();
        snprintf(cmd, sizeof cmd, "cd '%s' && rm -f h_hard.pfm h_sym.pfm && ln h_a.pfm h_hard.pfm "
                 "&& ln -s h_a.pfm h_sym.pfm", dir);
        TEST_ASSERT(system(cmd) == 0, "links made");
        nb = slurp(victim, before, sizeof before);
        n0 = entries();
        snprintf(args, sizeof args, "%s--mask h_m.pfm --zmap %s h_a.pfm h_b.pfm",
                 k == 8 ? VARS : HALVES, zmap[k]);
        want_refused(args, zmap[k], NULL);
        na = slurp(victim, after, sizeof after);
        TEST_ASSERT(nb > 0 && na == nb && memcmp(before, after, (size_t)nb) == 0,
                    "--zmap %s: %s unchanged (%ld bytes, then %ld)", zmap[k], victim, nb, na);
        TEST_ASSERT(entries() == n0, "--zmap %s: no file left behind (%d names, then %d)", zmap[k],
                    n0, entries());
    }
    /* an unwritable z-map is found before a verdict is printed */
    want_refused(HALVES "--zmap no_such_dir/z.png h_a.pfm h_b.pfm", "no_such_dir/z.png", NULL);
}

/* Two PT renders of the Cornell box (two halves each, other seeds): the
 * same estimator, so consistent. */
static void test_renders(const char *mcpm)
{
    char cmd[4096], out[8192];
    int rc, i;
    for (i = 0; i < 4; i++) {
        snprintf(cmd, sizeof cmd,
                 "'%s' --quiet --algo pt --size 24x24 --iterations 8 --seed %d -o '%s/r%d.pfm' "
                 "scenes/cornell.scene",
                 mcpm, 11 + i, dir, i);
        TEST_ASSERT(system(cmd) == 0, "render %d", i);
    }
    rc = run("--halves r1.pfm r3.pfm --rect 0,0,12,24 --rect 12,0,24,24 r0.pfm r2.pfm", out,
             sizeof out);
    TEST_ASSERT(rc == 0 && strstr(out, "consistent: 0 of 6") && !strstr(out, "no verdict"),
                "two PT renders of one scene: consistent, one verdict line (exit %d):\n%s", rc,
                out);
}

int main(void)
{
    const char *mcpm = getenv("MCPM_BIN"), *t = getenv("MCPM_TMP");
    const char *slash;
    if (!mcpm)
        mcpm = "build/mcpm";
    slash = strrchr(mcpm, '/');
    snprintf(tool, sizeof tool, "%.*scompare", slash ? (int)(slash - mcpm + 1) : 0, mcpm);
    if (tool[0] != '/') { /* the test cds into dir: make the tool's path absolute */
        char cwd[512], rel[1024];
        snprintf(rel, sizeof rel, "%.1000s", tool);
        if (getcwd(cwd, sizeof cwd))
            snprintf(tool, sizeof tool, "%.512s/%.1000s", cwd, rel);
    }
    snprintf(dir, sizeof dir, "%s/compare", t ? t : "build/tmp");
    snprintf(cmd_mkdir, sizeof cmd_mkdir, "mkdir -p '%s'", dir);
    if (system(cmd_mkdir) != 0)
        printf("cannot make %s\n", dir);
    test_synthetic();
    test_nonfinite();
    test_malformed();
    test_zmap_input();
    test_renders(mcpm);
    return TEST_REPORT("compare");
}
