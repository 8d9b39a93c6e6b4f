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
    TEST_ASSERT(rc == 0, "two PT renders of one scene: exit %d:\n%s", rc, out);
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
    test_renders(mcpm);
    return TEST_REPORT("compare");
}
