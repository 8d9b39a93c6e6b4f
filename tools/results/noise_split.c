/* noise_split.c -- where in the image an estimator's noise lives
 * (tools/results/noise_split.sh, docs/results.md "Where the hybrid's
 * error lives"):
 *
 *   noise_split A.pfm B.pfm [--ref REF.pfm]
 *               [--class NAME=NUM.pfm,DEN.pfm,LO,HI]...
 *
 * A and B are two renders of one scene with the same options and two
 * seeds.  Their images are independent with the same distribution, so per
 * pixel and channel (A - B)^2 / 2 is an unbiased estimate of the variance
 * of one render, needing no reference and no model of the estimator (the
 * error bars' iid estimate overstates quasi-Monte Carlo's stratified
 * pixel positions; this sees what the sequence really leaves).  Summed over
 * the image it is the expected squared error a render would have against
 * the truth if it had no bias.
 *
 * Every pixel goes to the first --class whose ratio NUM / DEN (channel
 * sums of the two images at the pixel, e.g. an AOV over the image it
 * came with; DEN `max` divides by NUM's largest channel sum instead, so
 * the ratio of a light seen directly is the share of the pixel it covers,
 * and a black NUM leaves the class empty)
 * lies in [LO, HI), or to "other".  Printed, as key=value:
 * the noise's relative RMSE (square root of the mean over pixels and
 * channels, over the mean of REF, or of (A + B) / 2 without --ref), and
 * per class its share of the pixels, its share of the noise, and
 * `without`: the relative RMSE if that class's noise were gone, the
 * most that any lever acting on that class alone can give. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"
#include "tool.h"

#define TOOL "noise_split"
#define MAX_CLASSES 8

struct nclass {
    char name[32];
    struct img num, den;
    int den_is_max;       /* DEN `max` */
    double den_max;       /* then NUM's largest channel sum (0: NUM is black) */
    double lo, hi;
    double pixels, noise; /* counted, summed */
};

/* Read one image; it must have the size of `like` (when given). */
static int read_same(const char *path, struct img *im, const struct img *like)
{
    struct err e;
    if (img_read_pfm(path, im, &e))
        return tool_die(TOOL, e.msg, path);
    if (like && (im->w != like->w || im->h != like->h))
        return tool_die(TOOL, "not the size of the first image", path);
    return 0;
}

static double channel_sum(const struct img *im, size_t i)
{
    return (double)im->rgb[3 * i] + (double)im->rgb[3 * i + 1] + (double)im->rgb[3 * i + 2];
}

/* NAME=NUM.pfm,DEN.pfm,LO,HI into *c (DEN `max`: see the header). */
static int parse_class(char *arg, struct nclass *c, const struct img *like)
{
    char *eq = strchr(arg, '='), *f[4], *end;
    int i;
    if (!eq || eq == arg || (size_t)(eq - arg) >= sizeof c->name)
        return tool_die(TOOL, "--class needs NAME=NUM.pfm,DEN.pfm,LO,HI", arg);
    memcpy(c->name, arg, (size_t)(eq - arg));
    c->name[eq - arg] = '\0';
    f[0] = eq + 1;
    for (i = 1; i < 4; i++) {
        if (!(f[i] = strchr(f[i - 1], ',')))
            return tool_die(TOOL, "--class needs NAME=NUM.pfm,DEN.pfm,LO,HI", arg);
        *f[i]++ = '\0';
    }
    c->lo = strtod(f[2], &end);
    if (end == f[2] || *end)
        return tool_die(TOOL, "--class: LO is not a number", f[2]);
    c->hi = strcmp(f[3], "inf") == 0 ? (double)INFINITY : strtod(f[3], &end);
    if (strcmp(f[3], "inf") != 0 && (end == f[3] || *end))
        return tool_die(TOOL, "--class: HI is not a number (or inf)", f[3]);
    if (read_same(f[0], &c->num, like))
        return 2;
    if (strcmp(f[1], "max") == 0) {
        size_t p, np = (size_t)c->num.w * (size_t)c->num.h;
        c->den_is_max = 1;
        for (p = 0; p < np; p++)
            if (channel_sum(&c->num, p) > c->den_max)
                c->den_max = channel_sum(&c->num, p);
        return 0;
    }
    return read_same(f[1], &c->den, like);
}

/* The class of pixel i: the first whose ratio is in range, or n (other). */
static int class_of(const struct nclass *c, int n, size_t i)
{
    int k;
    for (k = 0; k < n; k++) {
        double den = c[k].den_is_max ? c[k].den_max : channel_sum(&c[k].den, i), q;
        if (c[k].den_is_max && !(den > 0))
            continue; /* a black NUM: the class is empty */
        q = den > 0 ? channel_sum(&c[k].num, i) / den : 0;
        if (q >= c[k].lo && q < c[k].hi)
            return k;
    }
    return n;
}

static void report(const struct nclass *c, int n, double total, double pixels, double mean)
{
    int k;
    printf("noise_rel_rmse=%.6g\n", mean > 0 ? sqrt(total / (3 * pixels)) / mean : 0.0);
    for (k = 0; k <= n; k++) {
        double left = total - c[k].noise;
        printf("%s.pixels=%.6g\n%s.noise=%.6g\n%s.without=%.6g\n", c[k].name, c[k].pixels / pixels,
               c[k].name, total > 0 ? c[k].noise / total : 0.0, c[k].name,
               mean > 0 ? sqrt((left > 0 ? left : 0) / (3 * pixels)) / mean : 0.0);
    }
}

/* The split of a against b over the classes, printed; 0, or 2 for a
 * pixel that is not finite. */
static int split(struct nclass *c, int n, const struct img *a, const struct img *b,
                 const struct img *ref, const char *name)
{
    double total = 0, mean = 0;
    size_t i, np = (size_t)a->w * (size_t)a->h;
    for (i = 0; i < np; i++) {
        int ch, kc = class_of(c, n, i);
        double s = 0;
        for (ch = 0; ch < 3; ch++) {
            double d = (double)a->rgb[3 * i + ch] - (double)b->rgb[3 * i + ch];
            s += d * d / 2;
            mean += ref ? (double)ref->rgb[3 * i + ch]
                        : 0.5 * ((double)a->rgb[3 * i + ch] + (double)b->rgb[3 * i + ch]);
        }
        if (!isfinite(s))
            return tool_die(TOOL, "a pixel is not finite in", name);
        c[kc].pixels += 1;
        c[kc].noise += s;
        total += s;
    }
    report(c, n, total, (double)np, mean / (3 * (double)np));
    return 0;
}

/* Read the options into c / ref; 0, or 2 (said why). */
static int options(int argc, char **argv, const struct img *a, struct nclass *c, int *n,
                   struct img *ref, int *have_ref)
{
    int k;
    for (k = 3; k + 1 < argc; k += 2) {
        if (strcmp(argv[k], "--ref") == 0 && !*have_ref) {
            if (read_same(argv[k + 1], ref, a))
                return 2;
            *have_ref = 1;
        } else if (strcmp(argv[k], "--class") == 0 && *n < MAX_CLASSES) {
            if (parse_class(argv[k + 1], &c[(*n)++], a))
                return 2;
        } else
            return tool_die(TOOL, "unknown or repeated option (or more than 8 classes)", argv[k]);
    }
    return k != argc ? tool_die(TOOL, "an option lacks its value", argv[k]) : 0;
}

int main(int argc, char **argv)
{
    static struct nclass c[MAX_CLASSES + 1];
    struct img a, b, ref;
    int k, n = 0, have_ref = 0, rc;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    memset(&ref, 0, sizeof ref);
    if (argc < 3)
        return fprintf(stderr, "usage: noise_split A.pfm B.pfm [--ref REF.pfm] "
                               "[--class NAME=NUM.pfm,DEN.pfm,LO,HI]...\n"), 2;
    rc = read_same(argv[1], &a, NULL) || read_same(argv[2], &b, &a) ? 2
         : options(argc, argv, &a, c, &n, &ref, &have_ref);
    if (rc == 0) {
        snprintf(c[n].name, sizeof c[n].name, "other");
        rc = split(c, n, &a, &b, have_ref ? &ref : NULL, argv[1]);
    }
    for (k = 0; k < MAX_CLASSES; k++) { /* every image, on every way out (zeroed ones too) */
        img_free(&c[k].num);
        img_free(&c[k].den);
    }
    img_free(&ref);
    img_free(&a);
    img_free(&b);
    return rc;
}
