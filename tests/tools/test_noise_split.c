/* test_noise_split.c -- tools/results/noise_split, the split of a render's
 * noise over classes of pixels (make noise-split):
 *   - exact arithmetic: two "renders" t +- sigma / sqrt(2) per pixel, whose
 *     difference estimates the variance sigma^2 exactly, with sigma set per
 *     class: every share of the pixels and of the noise, the noise's
 *     relative RMSE and each class's `without` against their closed forms,
 *     with --ref and with the mean of the two renders;
 *   - the first class that matches wins, and DEN `max` divides by NUM's
 *     largest channel sum (a light covering half a pixel is its edge);
 *   - unbiased: with independent Gaussian noise the estimate of the total
 *     variance lies within four of its standard errors of the truth;
 *   - bad input exits 2: a size mismatch, a malformed --class, a pixel
 *     that is not finite.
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

#define W 32
#define H 32

static char tool[2048], dir[1024];

/* The class of pixel (x, y) in the synthetic images: 1 for x < 8, 2 for
 * 8 <= x < 16, 0 (other) elsewhere; sigma[class] is its noise. */
static const double sigma[3] = {0.05, 0.3, 0.1};
static int cls(int x) { return x < 8 ? 1 : x < 16 ? 2 : 0; }
static double truth(int x, int y, int k) { return 1 + 0.3 * sin(0.2 * x + 0.1 * y) + 0.1 * k; }

/* Write NAME.pfm: kind 'a' t + s/sqrt2, 'b' t - s/sqrt2 (s = sigma of the
 * pixel's class, sign from the seed), 'g' t + sigma * gauss(seed), 't' t,
 * 'm' the class number in every channel, '1' ones, 'e' 0 / 5 / 10 by class. */
static int make(const char *name, int kind, uint64_t seed)
{
    struct img im;
    struct err e;
    struct rng r = rng_make(seed, RNG_STREAM_TEST, 91, 0);
    char path[1200];
    int x, y, k, rc;
    if (img_alloc(&im, W, H, &e))
        return -1;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++)
            for (k = 0; k < 3; k++) {
                double t = truth(x, y, k), s = sigma[cls(x)], v = t;
                double u = rng_uniform_d(&r), g = sqrt(-2 * log(1 - u)) * cos(2 * MCPM_PI * rng_uniform_d(&r));
                double sign = (x + y + k) % 2 ? 1 : -1;
                if (kind == 'a' || kind == 'b')
                    v = t + (kind == 'a' ? sign : -sign) * s / sqrt(2.0);
                else if (kind == 'g')
                    v = t + s * g;
                else if (kind == 'm')
                    v = cls(x);
                else if (kind == '1')
                    v = 1;
                else if (kind == 'e')
                    v = cls(x) == 1 ? 10 : cls(x) == 2 ? 5 : 0;
                im.rgb[3 * ((size_t)y * W + (size_t)x) + (size_t)k] = (float)v;
            }
    snprintf(path, sizeof path, "%s/%s.pfm", dir, name);
    rc = img_write_file(&im, path, &e);
    img_free(&im);
    return rc;
}

/* Run the tool in dir; its exit status, its output in out. */
static int run(const char *args, char *out, size_t n)
{
    char cmd[8192];
    FILE *p;
    size_t got;
    int st;
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s 2>&1", dir, tool, args);
    if (!(p = popen(cmd, "r")))
        return -1;
    got = fread(out, 1, n - 1, p);
    out[got] = '\0';
    st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* The value of key= in out, or NaN. */
static double value(const char *out, const char *key)
{
    char k[64];
    const char *p;
    snprintf(k, sizeof k, "\n%s=", key);
    if (strncmp(out, k + 1, strlen(k + 1)) == 0)
        return atof(out + strlen(k + 1));
    p = strstr(out, k);
    return p ? atof(p + strlen(k)) : (double)NAN;
}

/* TEST_NEAR with a message naming `what`. */
static void near(double a, double b, double tol, const char *msg, const char *what)
{
    char m[256];
    snprintf(m, sizeof m, "%s (%s)", msg, what);
    TEST_NEAR(a, b, tol, m);
}

/* The closed forms of the synthetic images: per class its pixels and
 * variance sum (3 channels each), the truth's mean. */
static void closed_forms(double pix[3], double var[3], double *mean)
{
    int x, y, k;
    *mean = 0;
    memset(pix, 0, 3 * sizeof *pix);
    memset(var, 0, 3 * sizeof *var);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            pix[cls(x)] += 1;
            var[cls(x)] += 3 * sigma[cls(x)] * sigma[cls(x)];
            for (k = 0; k < 3; k++)
                *mean += truth(x, y, k) / (3.0 * W * H);
        }
}

static void test_exact(const char *refopt)
{
    char out[4096], args[1024];
    const char *names[3] = {"other", "wide", "narrow"};
    double pix[3], var[3], mean, total, tol = 1e-5;
    int c;
    closed_forms(pix, var, &mean);
    total = var[0] + var[1] + var[2];
    snprintf(args, sizeof args, "a.pfm b.pfm %s --class wide=m.pfm,one.pfm,1,2 "
             "--class narrow=m.pfm,one.pfm,2,inf --class never=m.pfm,one.pfm,1.5,2.5", refopt);
    TEST_ASSERT(run(args, out, sizeof out) == 0, "noise_split runs (%s): %s", refopt, out);
    near(value(out, "noise_rel_rmse"), sqrt(total / (3.0 * W * H)) / mean, tol * 0.1,
         "noise relative RMSE = sqrt(mean sigma^2) / mean", refopt);
    for (c = 0; c < 3; c++) {
        char key[64];
        snprintf(key, sizeof key, "%s.pixels", names[c]);
        near(value(out, key), pix[c] / (W * H), tol, "share of the pixels", key);
        snprintf(key, sizeof key, "%s.noise", names[c]);
        near(value(out, key), var[c] / total, tol, "share of the noise", key);
        snprintf(key, sizeof key, "%s.without", names[c]);
        near(value(out, key), sqrt((total - var[c]) / (3.0 * W * H)) / mean, tol * 0.1,
             "relative RMSE without it", key);
    }
    TEST_NEAR(value(out, "never.pixels"), 0, 0, "a later class never gets an earlier one's pixels");
}

static void test_max_and_gauss(void)
{
    char out[4096];
    double pix[3], var[3], mean, total, est, se;
    int i, ok = 0;
    closed_forms(pix, var, &mean);
    TEST_ASSERT(run("a.pfm b.pfm --class edge=e.pfm,max,0.001,0.98 --class light=e.pfm,max,0.98,inf",
                    out, sizeof out) == 0, "runs with DEN max: %s", out);
    TEST_NEAR(value(out, "edge.pixels"), pix[2] / (W * H), 1e-6, "DEN max: half covered is the edge");
    TEST_NEAR(value(out, "light.pixels"), pix[1] / (W * H), 1e-6, "DEN max: fully covered is the light");
    total = var[0] + var[1] + var[2];
    /* (A - B)^2 / 2 per value: mean sigma^2, variance 2 sigma^4 */
    se = 0;
    for (i = 0; i < 3; i++)
        se += 2 * pix[i] * 3 * pow(sigma[i], 4);
    se = sqrt(se);
    for (i = 0; i < 8; i++) {
        char args[256];
        if (make("g1", 'g', 100 + 2 * (uint64_t)i) || make("g2", 'g', 101 + 2 * (uint64_t)i))
            return;
        snprintf(args, sizeof args, "g1.pfm g2.pfm --ref t.pfm");
        if (run(args, out, sizeof out) != 0)
            break;
        est = pow(value(out, "noise_rel_rmse") * mean, 2) * 3.0 * W * H;
        ok += fabs(est - total) <= 4 * se;
    }
    TEST_ASSERT(ok == 8, "independent noise: the total variance within 4 standard errors in %d of 8 seeds", ok);
}

static void test_bad(void)
{
    char out[4096];
    struct img im;
    struct err e;
    char path[1200];
    TEST_ASSERT(run("a.pfm small.pfm", out, sizeof out) == 2, "a size mismatch exits 2: %s", out);
    TEST_ASSERT(run("a.pfm b.pfm --class wide=m.pfm,0.5,1.5", out, sizeof out) == 2,
                "a --class without DEN exits 2: %s", out);
    TEST_ASSERT(run("a.pfm b.pfm --class w=m.pfm,one.pfm,x,1", out, sizeof out) == 2,
                "a --class with LO not a number exits 2: %s", out);
    TEST_ASSERT(run("a.pfm b.pfm --ref", out, sizeof out) == 2, "an option without its value exits 2");
    TEST_ASSERT(run("a.pfm b.pfm --class w=small.pfm,max,0,1", out, sizeof out) == 2,
                "a class image of another size exits 2: %s", out);
    TEST_ASSERT(run("a.pfm b.pfm --class dark=black.pfm,max,0,inf", out, sizeof out) == 0 &&
                    value(out, "dark.pixels") == 0,
                "DEN max of a black image: the class is empty (a scene whose light is not in view): %s", out);
    if (img_alloc(&im, W, H, &e))
        return;
    memset(im.rgb, 0, 3 * W * H * sizeof *im.rgb);
    im.rgb[7] = (float)INFINITY;
    snprintf(path, sizeof path, "%s/inf.pfm", dir);
    img_write_file(&im, path, &e);
    img_free(&im);
    TEST_ASSERT(run("inf.pfm b.pfm", out, sizeof out) == 2, "a pixel not finite exits 2: %s", out);
}

int main(void)
{
    const char *mcpm = getenv("MCPM_BIN"), *t = getenv("MCPM_TMP");
    const char *slash;
    char cwd[512], rel[1024], mk[1200];
    struct img small;
    struct err e;
    if (!mcpm)
        mcpm = "build/mcpm";
    slash = strrchr(mcpm, '/');
    snprintf(rel, sizeof rel, "%.*snoise_split", slash ? (int)(slash - mcpm + 1) : 0, mcpm);
    if (rel[0] != '/' && getcwd(cwd, sizeof cwd)) /* the test cds into dir */
        snprintf(tool, sizeof tool, "%.512s/%.1000s", cwd, rel);
    else
        snprintf(tool, sizeof tool, "%s", rel);
    snprintf(dir, sizeof dir, "%s/noise_split", t ? t : "build/tmp");
    snprintf(mk, sizeof mk, "mkdir -p '%s'", dir);
    if (system(mk) != 0 || make("a", 'a', 1) || make("b", 'b', 1) || make("t", 't', 1) ||
        make("m", 'm', 1) || make("one", '1', 1) || make("e", 'e', 1) || img_alloc(&small, 8, 8, &e)) {
        printf("cannot write the test images in %s\n", dir);
        return 1;
    }
    memset(small.rgb, 0, 3 * 64 * sizeof *small.rgb);
    snprintf(mk, sizeof mk, "%s/small.pfm", dir);
    img_write_file(&small, mk, &e);
    img_free(&small);
    if (img_alloc(&small, W, H, &e) == 0) {
        memset(small.rgb, 0, 3 * W * H * sizeof *small.rgb);
        snprintf(mk, sizeof mk, "%s/black.pfm", dir);
        img_write_file(&small, mk, &e);
        img_free(&small);
    }
    test_exact("--ref t.pfm");
    test_exact("");
    test_max_and_gauss();
    test_bad();
    return TEST_REPORT("noise_split");
}
