/* test_refcombine.c -- tools/results/refcombine, which makes the references of
 * scenes/ref/ from two halves each of PT and the hybrid, on synthetic
 * halves whose truth, noise and bias are known:
 *   - the bias the reference shares with the hybrid (ref.shared_bias_*)
 *     and PT's excess over the hybrid are found, within their standard
 *     errors, and the upper bound covers the true bias;
 *   - choosing a tile does not bias the reference: where PT's noise is
 *     skewed (rare bright samples, as PT's caustic paths are) and near the
 *     choice's threshold, the tiles kept from PT are not the dark ones.
 * Runs the tool next to $MCPM_BIN, scratch files in $MCPM_TMP/refcombine. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "img.h"
#include "test.h"

#define W 128
#define TILE 16

static char tool[520], dir[400];

/* A counter-free LCG (the test's own, deterministic) -> uniform in (0, 1). */
static double uni(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return ((double)((*s >> 12) & 0xFFFFFFFFFFFFFULL) + 0.5) / 4503599627370496.0;
}

/* A standard normal variate (Box-Muller, one of the pair). */
static double gauss(unsigned long long *s)
{
    double u = uni(s), v = uni(s);
    return sqrt(-2 * log(u)) * cos(6.283185307179586 * v);
}

/* A sample of mean 1 whose noise is a rare bright value: 1/2, plus
 * 1/(2q) with probability q (variance (1 - q) / (4 q)). */
static double firefly(unsigned long long *s, double q)
{
    return 0.5 + (uni(s) < q ? 0.5 / q : 0);
}

/* The pixel model of one half: kind 0 Gaussian with sigma `a` plus bias
 * `b`, kind 1 firefly with probability `a`.  Left (x < W/2) and right
 * halves of the image have their own model. */
struct model {
    int kind[2];
    double a[2], b[2];
};

static int write_half(const char *name, const struct model *m, unsigned long long seed)
{
    struct img im;
    struct err e;
    char path[512];
    int x, y, c, rc;
    unsigned long long s = seed;
    if (img_alloc(&im, W, W, &e))
        return -1;
    for (y = 0; y < W; y++)
        for (x = 0; x < W; x++)
            for (c = 0; c < 3; c++) {
                int side = x >= W / 2;
                double v = m->kind[side] ? firefly(&s, m->a[side])
                                         : 1 + m->b[side] + m->a[side] * gauss(&s);
                im.rgb[3 * (y * W + x) + c] = (float)v;
            }
    snprintf(path, sizeof path, "%s/%s.pfm", dir, name);
    rc = img_write_file(&im, path, &e);
    img_free(&im);
    return rc;
}

/* Runs refcombine on the four halves; reads the value of `key` of its
 * report into *v for each of the n keys.  Returns the exit status. */
static int combine(const char **keys, double *v, int n)
{
    char cmd[8192], path[512], line[256];
    FILE *f;
    int rc, i;
    snprintf(cmd, sizeof cmd, "'%s' --out '%s/ref.pfm' --report '%s/rep.txt' --pt '%s/p1.pfm' "
             "'%s/p2.pfm' --hybrid '%s/h1.pfm' '%s/h2.pfm'", tool, dir, dir, dir, dir, dir, dir);
    rc = system(cmd);
    snprintf(path, sizeof path, "%s/rep.txt", dir);
    for (i = 0; i < n; i++)
        v[i] = (double)NAN;
    if (!(f = fopen(path, "r")))
        return rc ? rc : -1;
    while (fgets(line, sizeof line, f))
        for (i = 0; i < n; i++) {
            size_t k = strlen(keys[i]);
            if (strncmp(line, keys[i], k) == 0 && line[k] == '=')
                v[i] = atof(line + k + 1);
        }
    fclose(f);
    return rc;
}

static void make_halves(const struct model *pt, const struct model *hy, unsigned long long seed)
{
    TEST_ASSERT(write_half("p1", pt, seed + 1) == 0 && write_half("p2", pt, seed + 2) == 0 &&
                    write_half("h1", hy, seed + 3) == 0 && write_half("h2", hy, seed + 4) == 0,
                "halves written");
}

/* Left: PT noisy (sigma 0.1), the hybrid quiet (0.02) but biased by +0.05,
 * so the reference takes the hybrid there and shares its bias; right: both
 * equally noisy (0.05), the hybrid biased by +0.04, so the reference takes
 * PT (also in the right half's first column of tiles: 3 of their 8
 * neighbours are in the left half, not enough to tip the choice).  As
 * relative RMSEs over the whole image (mean m): the bias the reference
 * shares, sqrt(0.05^2 / 2) / m, and PT's excess over the hybrid,
 * sqrt((0.05^2 + 0.04^2) / 2) / m. */
static void test_shared_bias(void)
{
    static const struct model pt = {{0, 0}, {0.1, 0.05}, {0, 0}};
    static const struct model hy = {{0, 0}, {0.02, 0.05}, {0.05, 0.04}};
    static const char *keys[6] = {"ref.shared_bias_rel_rmse", "ref.shared_bias_upper",
                                  "pt_hybrid.excess_rel_rmse", "pt_hybrid.excess_upper",
                                  "tiles.hybrid", "ref.mean"};
    double v[6], shared, excess, se2;
    make_halves(&pt, &hy, 100);
    TEST_ASSERT(combine(keys, v, 6) == 0, "refcombine ran");
    TEST_NEAR(v[4], 32, 0, "the left half's tiles from the hybrid");
    shared = sqrt(0.05 * 0.05 / 2) / v[5];
    excess = sqrt((0.05 * 0.05 + 0.04 * 0.04) / 2) / v[5];
    /* the upper bound is estimate^2 + 2 se: recover se to test the estimate */
    se2 = (v[1] * v[1] - v[0] * v[0]) / 2;
    TEST_ASSERT(se2 > 0 && se2 < 0.2 * shared * shared, "a standard error, small beside the bias");
    TEST_ASSERT(fabs(v[0] * v[0] - shared * shared) <= 3 * se2,
                "shared bias %g, truth %g (se of the square %g)", v[0], shared, se2);
    TEST_ASSERT(v[1] >= shared, "the upper bound %g covers the shared bias %g", v[1], shared);
    se2 = (v[3] * v[3] - v[2] * v[2]) / 2;
    TEST_ASSERT(fabs(v[2] * v[2] - excess * excess) <= 3 * se2,
                "excess %g, truth %g (se of the square %g)", v[2], excess, se2);
    TEST_ASSERT(v[3] >= excess, "the excess's upper bound covers it");
}

/* Which tiles the report says came from the hybrid (tile.hybrid=x,y,..). */
static void hybrid_tiles(unsigned char *h)
{
    char path[512], line[256];
    FILE *f;
    int x, y;
    memset(h, 0, (W / TILE) * (W / TILE));
    snprintf(path, sizeof path, "%s/rep.txt", dir);
    if (!(f = fopen(path, "r")))
        return;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "tile.hybrid=%d,%d", &x, &y) == 2 && x >= 0 && x < W && y >= 0 && y < W)
            h[(y / TILE) * (W / TILE) + x / TILE] = 1;
    fclose(f);
}

/* PT's samples are fireflies (q = 0.01: mean 1, variance 24.75), the
 * hybrid's Gaussian and unbiased with sigma 2.49, so that four times the
 * variance of its mean of halves equals PT's (12.4): the choice of each
 * tile is a coin toss decided by the halves' own luck, the worst case.  A
 * tile whose PT halves hold few fireflies has a low variance and a low
 * mean, so a choice on the tile's own variance keeps the dark tiles: they
 * read low by 0.7 of a tile's own noise (16 standard errors of the mean
 * below, over 16 seeds), and by 0.3 if the tile itself is one of 9 tiles
 * the choice pools.  The choice on the tile's neighbours alone is
 * independent of the tile's noise: the kept tiles' mean error must be
 * within 3 standard errors of zero. */
static void test_selection(void)
{
    static const struct model pt = {{1, 1}, {0.01, 0.01}, {0, 0}};
    static const struct model hy = {{0, 0}, {2.49, 2.49}, {0, 0}};
    static const char *keys[1] = {"tiles.hybrid"};
    unsigned char h[(W / TILE) * (W / TILE)];
    /* PT's mean of two halves: variance (1 - q) / (8 q) per sample */
    double v, s = 0, se, var1 = 0.99 / 0.08, tile_noise = sqrt(var1 / (TILE * TILE * 3));
    long npix = 0;
    int k, t, x, y, c, kept = 0;
    for (k = 0; k < 16; k++) {
        struct img ref;
        struct err e;
        char path[512];
        make_halves(&pt, &hy, 1000 + 10 * k);
        TEST_ASSERT(combine(keys, &v, 1) == 0, "refcombine ran");
        hybrid_tiles(h);
        snprintf(path, sizeof path, "%s/ref.pfm", dir);
        if (img_read_pfm(path, &ref, &e))
            continue;
        for (t = 0; t < (W / TILE) * (W / TILE); t++) {
            if (h[t])
                continue;
            kept++;
            for (y = (t / (W / TILE)) * TILE; y < (t / (W / TILE) + 1) * TILE; y++)
                for (x = (t % (W / TILE)) * TILE; x < (t % (W / TILE) + 1) * TILE; x++)
                    for (c = 0; c < 3; c++, npix++)
                        s += (double)ref.rgb[3 * (y * W + x) + c] - 1;
        }
        img_free(&ref);
    }
    TEST_ASSERT(kept > 128 && kept < 896, "a mix of tiles kept from PT: %d of 1024", kept);
    se = npix ? sqrt(var1 / (double)npix) : 1;
    printf("# %d tiles kept from PT: mean error %+.4f (standard error %.4f), a tile's noise %.4f\n",
           kept, npix ? s / (double)npix : 0.0, se, tile_noise);
    TEST_ASSERT(npix && fabs(s / (double)npix) <= 3 * se,
                "tiles kept from PT: mean error %.4f, standard error %.4f", s / (double)npix, se);
}

/* ------------------------------------------------- hostile input */

/* Run the tool with `args` (paths relative to dir), stderr into *msg. */
static int run_err(const char *args, char *msg, size_t cap)
{
    char cmd[4096], path[512];
    FILE *f;
    size_t n = 0;
    int st;
    snprintf(path, sizeof path, "%s/err.txt", dir);
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s 2>err.txt >/dev/null", dir, tool, args);
    st = system(cmd);
    msg[0] = '\0';
    if ((f = fopen(path, "r")) != NULL) {
        n = fread(msg, 1, cap - 1, f);
        fclose(f);
    }
    msg[n] = '\0';
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* A W x W half of value v, pixel (3, 5) channel ch set to odd (ch >= 0). */
static void flat_half(const char *name, double v, int ch, double odd, int w)
{
    struct img im;
    struct err e;
    char path[512];
    size_t i;
    img_alloc(&im, w, w, &e);
    for (i = 0; i < (size_t)w * (size_t)w * 3; i++)
        im.rgb[i] = (float)(v * (1 + 0.01 * (double)(i % 7)));
    if (ch >= 0)
        im.rgb[3 * (5 * (size_t)w + 3) + (size_t)ch] = (float)odd;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    img_write_file(&im, path, &e);
    img_free(&im);
}

static int exists(const char *name)
{
    char path[512];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (!(f = fopen(path, "rb")))
        return 0;
    fclose(f);
    return 1;
}

#define ALL4 "--pt q1.pfm q2.pfm --hybrid g1.pfm g2.pfm"

static void clean_halves(void)
{
    char path[512];
    flat_half("q1.pfm", 1, -1, 0, 32);
    flat_half("q2.pfm", 1.1, -1, 0, 32);
    flat_half("g1.pfm", 1.05, -1, 0, 32);
    flat_half("g2.pfm", 0.95, -1, 0, 32);
    snprintf(path, sizeof path, "%s/out.pfm", dir);
    remove(path);
    snprintf(path, sizeof path, "%s/out.txt", dir);
    remove(path);
}

/* Refused with exit 2 -- so also no leak reported by LeakSanitizer, whose
 * exit status would replace it --, the words in the message, no output. */
static void want_refused(const char *args, const char *w1, const char *w2)
{
    char msg[4096];
    int rc = run_err(args, msg, sizeof msg);
    TEST_ASSERT(rc == 2 && (!w1 || strstr(msg, w1)) && (!w2 || strstr(msg, w2)) &&
                    !exists("out.pfm") && !exists("out.txt"),
                "refcombine %s: exit %d, want 2 naming '%s' '%s', no output:\n%s", args, rc,
                w1 ? w1 : "", w2 ? w2 : "", msg);
}

/* NaN and +-Inf in each half; unreadable halves named with their reason;
 * sizes; black halves; a variance beyond a float.  Every error path here
 * and in test_outputs must be free of leaks (CI runs them under ASan with
 * detect_leaks=1). */
static void test_hostile(void)
{
    static const char *const half[4] = {"q1.pfm", "q2.pfm", "g1.pfm", "g2.pfm"};
    const double bad[3] = {(double)NAN, (double)INFINITY, -(double)INFINITY};
    char msg[4096];
    int h, b, rc;
    clean_halves();
    rc = run_err("--out out.pfm --report out.txt " ALL4, msg, sizeof msg);
    TEST_ASSERT(rc == 0 && exists("out.pfm") && exists("out.txt"), "clean halves: exit %d: %s",
                rc, msg);
    for (h = 0; h < 4; h++)
        for (b = 0; b < 3; b++) {
            clean_halves();
            flat_half(half[h], 1, (h + b) % 3, bad[b], 32);
            want_refused("--out out.pfm --report out.txt " ALL4, half[h], "pixel (3, 5)");
        }
    clean_halves();
    want_refused("--out out.pfm --pt q1.pfm missing.pfm --hybrid g1.pfm g2.pfm", "missing.pfm",
                 "No such file");
    want_refused("--out out.pfm --pt missing.pfm q2.pfm --hybrid g1.pfm g2.pfm", "missing.pfm",
                 "No such file");
    want_refused("--out out.pfm --pt q1.pfm q2.pfm --hybrid g1.pfm missing.pfm", "missing.pfm",
                 "No such file");
    flat_half("g2.pfm", 1, -1, 0, 16);
    want_refused("--out out.pfm " ALL4, "g2.pfm", "16x16");
    flat_half("g1.pfm", 1, -1, 0, 16);
    want_refused("--out out.pfm " ALL4, "16x16", "32x32");
    clean_halves();
    want_refused("--out out.pfm " ALL4 " --bogus", "--bogus", NULL);
    /* all black: no relative noise to report */
    flat_half("q1.pfm", 0, -1, 0, 32);
    flat_half("q2.pfm", 0, -1, 0, 32);
    flat_half("g1.pfm", 0, -1, 0, 32);
    flat_half("g2.pfm", 0, -1, 0, 32);
    want_refused("--out out.pfm --report out.txt " ALL4, "mean is 0", NULL);
    /* halves 3e38 apart: their variance is beyond a float */
    clean_halves();
    flat_half("g1.pfm", 3e38, -1, 0, 32);
    want_refused("--out out.pfm " ALL4, "g1.pfm", "beyond a float variance");
}

/* Outputs that cannot be written, that name an input (also as ./NAME or
 * through a symlink) or each other: refused, the input unchanged. */
static void test_outputs(void)
{
    clean_halves();
    want_refused("--out out.pfm --report no_such_dir/r.txt " ALL4, "no_such_dir/r.txt", NULL);
    want_refused("--out no_such_dir/o.pfm " ALL4, "no_such_dir/o.pfm", NULL);
    want_refused("--out out.pfm --report out.pfm " ALL4, "out.pfm", "same file");
    want_refused("--out g1.pfm " ALL4, "g1.pfm", "input");
    want_refused("--out out.pfm --report ./q2.pfm " ALL4, "q2.pfm", "input");
    {
        char cmd[1200], before[64], after[64];
        FILE *f;
        clean_halves();
        snprintf(cmd, sizeof cmd, "cd '%s' && rm -f link.pfm && ln -s g2.pfm link.pfm", dir);
        TEST_ASSERT(system(cmd) == 0, "symlink made");
        snprintf(cmd, sizeof cmd, "%s/g2.pfm", dir);
        f = fopen(cmd, "rb");
        TEST_ASSERT(f && fread(before, 1, sizeof before, f) == sizeof before, "g2 read");
        if (f)
            fclose(f);
        want_refused("--out out.pfm --report link.pfm " ALL4, "link.pfm", "input");
        f = fopen(cmd, "rb");
        TEST_ASSERT(f && fread(after, 1, sizeof after, f) == sizeof after &&
                        memcmp(before, after, sizeof before) == 0,
                    "the half behind --report's symlink unchanged");
        if (f)
            fclose(f);
    }
}

int main(void)
{
    const char *mcpm = getenv("MCPM_BIN"), *t = getenv("MCPM_TMP");
    const char *slash;
    char cmd[512];
    if (!mcpm)
        mcpm = "build/mcpm";
    slash = strrchr(mcpm, '/');
    snprintf(tool, sizeof tool, "%.*srefcombine", slash ? (int)(slash - mcpm + 1) : 0, mcpm);
    if (tool[0] != '/') { /* test_hostile cds into dir: make the tool's path absolute */
        char cwd[256], rel[256];
        snprintf(rel, sizeof rel, "%.255s", tool);
        if (getcwd(cwd, sizeof cwd))
            snprintf(tool, sizeof tool, "%.255s/%.255s", cwd, rel);
    }
    snprintf(dir, sizeof dir, "%s/refcombine", t ? t : "build/tmp");
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    if (system(cmd) != 0)
        printf("cannot make %s\n", dir);
    test_hostile();
    test_outputs();
    test_shared_bias();
    test_selection();
    return TEST_REPORT("test_refcombine");
}
