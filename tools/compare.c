/* compare.c -- are two renders of one scene consistent within their noise?
 *
 *   compare [options] A.pfm B.pfm
 *     --halves A2.pfm B2.pfm  second, independent halves (other seeds) of A
 *                             and B: each image compared is the mean of its
 *                             two halves, its per-pixel variance is
 *                             (half1 - half2)^2 / 4
 *     --var A_VAR.pfm B_VAR.pfm  per-pixel variance images of A and B instead
 *                             (mcpm --variance; a negative value marks a
 *                             pixel whose error bar mcpm does not trust)
 *     --rect X0,Y0,X1,Y1      a region, pixels [X0,X1) x [Y0,Y1), rows from
 *                             the top (repeatable; default: the whole image)
 *     --mask M.pfm            regions from a mask: pixels whose first channel
 *                             rounds to the same integer k >= 1 form region k
 *     --sig P                 significance of the whole test (default 1e-3),
 *                             split over regions x channels (Bonferroni)
 *     --zmap OUT.png          false-colour map of the per-pixel z-score; the
 *                             output says what its colours can mean: path
 *                             tracing's per-pixel noise is skewed (most
 *                             pixels below their mean, a few far above), so
 *                             against it a smooth estimate (photon mapping, a
 *                             converged or denoised render) colours the map
 *                             even where the region means agree
 *
 * For every region and channel it prints the two means, their relative
 * difference and the z-score (difference / standard error of the
 * difference), and a verdict: "inconsistent" when |z| exceeds the critical
 * value of the two-sided test.  Exit 0 when every region is consistent, 1
 * when one is not, 2 on bad input.  Without --halves or --var there is no
 * noise estimate: only the differences are printed, with no verdict.
 *
 * Untrusted error bars are said so.  mcpm --variance writes the variance
 * of a pixel whose error bar rests on one rare path negated
 * (docs/error-bars.md, "Pixels the error bar cannot vouch for"): its
 * magnitude is used, and each region prints how many of its pixels are
 * marked in A and in B.  Where the marked pixels hold more than half of a
 * channel's summed variance, that channel's verdict is tagged "error bar
 * untrusted": its standard error is then dominated by rare paths, the
 * region mean is far from normal, and the verdict (either way) is not to
 * be relied on.  The closing line counts such channels; the exit status is
 * the verdict's.
 *
 * Bad input is never judged: a NaN or infinite value in any channel of
 * any input is refused (exit 2) with the file and the pixel named, as are images of different sizes, unreadable or
 * truncated files, two of the compared renders (A, B and their halves)
 * that are one file, and a --zmap that names an input (also as another
 * path, a hard or a symbolic link: io_same_file) or cannot be written.
 * The z-map is written as mcpm writes its outputs (img_write_file: an
 * exclusive temporary, renamed on success).  The noise is kept as a
 * per-pixel standard deviation, |h1 - h2| / 2, which a float holds for
 * any two finite halves, and squared in double where it is used: the
 * variance itself would overflow a float beyond 1.8e19.
 *
 * Limits (docs/verification.md): the standard error of a region's mean is
 * summed from per-pixel variances, which assumes independent pixels -- true
 * for path tracing, not for photon mapping, whose pixels share photons (its
 * z-scores are then too large, i.e. the test errs toward "inconsistent");
 * and it measures noise only: the remaining bias of a progressive estimate
 * is not in it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"

#define CMP_MAX_REGIONS 64

struct cmp_region {
    int x0, y0, x1, y1; /* rectangle, or the mask label when mask != NULL */
    int label;
};

struct cmp {
    struct img a, b, sa, sb, mask; /* sa/sb: per-pixel standard deviations (rgb == NULL: none) */
    int have_var, have_mask, nreg;
    struct cmp_region reg[CMP_MAX_REGIONS];
    double sig;
    const char *zmap;
};

static int in_region(const struct cmp *c, const struct cmp_region *r, int x, int y)
{
    if (c->have_mask)
        return (int)floor((double)c->mask.rgb[3 * ((size_t)y * (size_t)c->a.w + (size_t)x)] + 0.5) ==
               r->label;
    return x >= r->x0 && x < r->x1 && y >= r->y0 && y < r->y1;
}

/* The two-sided critical value z with P(|N(0,1)| > z) = p (bisection on
 * erfc, C99). */
static double z_critical(double p)
{
    double lo = 0, hi = 40;
    int i;
    for (i = 0; i < 200; i++) {
        double mid = 0.5 * (lo + hi);
        if (erfc(mid / sqrt(2.0)) > p)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

/* The variance of pixel value i from its standard deviation (whose sign
 * is the untrusted mark, from_variance). */
static double var_at(const struct img *sd, size_t i)
{
    double s = (double)sd->rgb[i];
    return s * s;
}

/* Is value i's error bar marked untrusted (a negative variance)? */
static int marked_at(const struct img *sd, size_t i)
{
    return signbit(sd->rgb[i]) != 0;
}

/* Every value finite; else the first one that is not, named by pixel
 * (rows from the top, as --rect) and channel. */
static int check_values(const char *path, const struct img *im)
{
    size_t i, n = (size_t)im->w * (size_t)im->h * 3;
    for (i = 0; i < n; i++) {
        double v = (double)im->rgb[i];
        if (!isfinite(v)) {
            fprintf(stderr, "compare: %s: pixel (%d, %d) %c is %g: every input must be finite\n",
                    path, (int)(i / 3 % (size_t)im->w), (int)(i / 3 / (size_t)im->w),
                    "RGB"[i % 3], v);
            return -1;
        }
    }
    return 0;
}

/* Read a PFM of size w x h (any size when w == 0) with checked values. */
static int load_pfm(const char *path, struct img *im, int w, int h)
{
    struct err e;
    if (img_read_pfm(path, im, &e)) {
        fprintf(stderr, "compare: %s: %s\n", path, e.msg);
        return -1;
    }
    if (w && (im->w != w || im->h != h)) {
        fprintf(stderr, "compare: %s: %dx%d, expected %dx%d\n", path, im->w, im->h, w, h);
        return -1;
    }
    return check_values(path, im);
}

/* From two halves: the mean into *x, the standard deviation of that mean,
 * |p - q| / 2, into *sd (both within float range for finite halves). */
static void from_halves(struct img *x, const struct img *x2, struct img *sd)
{
    size_t i, n = (size_t)x->w * (size_t)x->h * 3;
    for (i = 0; i < n; i++) {
        double p = (double)x->rgb[i], q = (double)x2->rgb[i];
        x->rgb[i] = (float)(0.5 * (p + q));
        sd->rgb[i] = (float)(0.5 * fabs(p - q));
    }
}

/* Variances to standard deviations, in place; a negative variance (an
 * untrusted error bar) keeps its sign on the standard deviation. */
static void from_variance(struct img *v)
{
    size_t i, n = (size_t)v->w * (size_t)v->h * 3;
    for (i = 0; i < n; i++)
        v->rgb[i] = (float)copysign(sqrt(fabs((double)v->rgb[i])), (double)v->rgb[i]);
}

static int parse_rect(struct cmp *c, const char *s)
{
    struct cmp_region *r = &c->reg[c->nreg];
    char tail;
    if (c->nreg >= CMP_MAX_REGIONS ||
        sscanf(s, "%d,%d,%d,%d%c", &r->x0, &r->y0, &r->x1, &r->y1, &tail) != 4 || r->x0 < 0 ||
        r->y0 < 0 || r->x1 <= r->x0 || r->y1 <= r->y0) {
        fprintf(stderr, "compare: --rect wants X0,Y0,X1,Y1 with X0 < X1, Y0 < Y1, got '%s'\n", s);
        return -1;
    }
    c->nreg++;
    return 0;
}

/* Regions from the mask: every label k >= 1 that occurs, in increasing order. */
static int mask_regions(struct cmp *c)
{
    size_t i, n = (size_t)c->a.w * (size_t)c->a.h;
    int k, seen[CMP_MAX_REGIONS + 1] = {0};
    for (i = 0; i < n; i++) {
        double v = floor((double)c->mask.rgb[3 * i] + 0.5);
        if (v >= 1 && v <= CMP_MAX_REGIONS)
            seen[(int)v] = 1;
        else if (v != 0) {
            fprintf(stderr, "compare: mask value %g: labels are 0 (none) or 1..%d\n", v,
                    CMP_MAX_REGIONS);
            return -1;
        }
    }
    for (k = 1; k <= CMP_MAX_REGIONS; k++)
        if (seen[k])
            c->reg[c->nreg++].label = k;
    return c->nreg ? 0 : -1;
}

/* sRGB 8-bit-style value in [0,1] -> the linear value img_srgb8 encodes to it. */
static float lin(double s)
{
    return (float)(s <= 0.04045 ? s / 12.92 : pow((s + 0.055) / 1.055, 2.4));
}

/* Diverging colour of z: blue (-5) .. white (0) .. red (+5). */
static void zcolour(double z, float *px)
{
    double t = z / 5;
    t = t < -1 ? -1 : t > 1 ? 1 : t;
    px[0] = lin(t < 0 ? 1 + t : 1);
    px[1] = lin(1 - fabs(t));
    px[2] = lin(t > 0 ? 1 - t : 1);
}

/* The per-pixel z-score (channel mean) as a false-colour PNG, with a colour
 * bar below: z from -5 (left) to +5 (right), a black tick at every integer. */
static int write_zmap(const struct cmp *c)
{
    struct img z;
    struct err e;
    int x, y, w = c->a.w, h = c->a.h, bar = 12;
    if (img_alloc(&z, w, h + bar, &e))
        return -1;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            size_t i = 3 * ((size_t)y * (size_t)w + (size_t)x);
            double s = 0;
            int k;
            for (k = 0; k < 3; k++) {
                double v = var_at(&c->sa, i + k) + var_at(&c->sb, i + k);
                s += v > 0 ? ((double)c->a.rgb[i + k] - (double)c->b.rgb[i + k]) / sqrt(v) : 0;
            }
            zcolour(s / 3, &z.rgb[i]);
        }
    for (y = h; y < h + bar; y++)
        for (x = 0; x < w; x++) {
            double zv = -5 + 10 * ((double)x + 0.5) / (double)w;
            int tick = y < h + 4 && fabs(zv - floor(zv + 0.5)) < 5.0 / (double)w;
            float *px = &z.rgb[3 * ((size_t)y * (size_t)w + (size_t)x)];
            zcolour(zv, px);
            if (tick || y == h)
                px[0] = px[1] = px[2] = y == h ? 1.0f : 0.0f;
        }
    if (img_write_file(&z, c->zmap, &e)) {
        fprintf(stderr, "compare: %s: %s\n", c->zmap, e.msg);
        img_free(&z);
        return -1;
    }
    img_free(&z);
    return 0;
}

/* A region's sums: pixels, per channel the two images' sums, the summed
 * variance and the part of it on marked (untrusted) pixels; the pixels
 * marked in A and in B (any channel). */
struct cmp_sums {
    long n, marked_a, marked_b;
    double ma[3], mb[3], sv[3], sv_marked[3];
};

static void region_sums(const struct cmp *c, const struct cmp_region *r, struct cmp_sums *t)
{
    int x, y, k;
    memset(t, 0, sizeof *t);
    for (y = 0; y < c->a.h; y++)
        for (x = 0; x < c->a.w; x++) {
            size_t i = 3 * ((size_t)y * (size_t)c->a.w + (size_t)x);
            int ma = 0, mb = 0;
            if (!in_region(c, r, x, y))
                continue;
            t->n++;
            for (k = 0; k < 3; k++) {
                double va, vb;
                t->ma[k] += (double)c->a.rgb[i + k];
                t->mb[k] += (double)c->b.rgb[i + k];
                if (!c->have_var)
                    continue;
                va = var_at(&c->sa, i + k);
                vb = var_at(&c->sb, i + k);
                t->sv[k] += va + vb;
                t->sv_marked[k] += (marked_at(&c->sa, i + k) ? va : 0) +
                                   (marked_at(&c->sb, i + k) ? vb : 0);
                ma |= marked_at(&c->sa, i + k);
                mb |= marked_at(&c->sb, i + k);
            }
            t->marked_a += ma;
            t->marked_b += mb;
        }
}

/* One region: means, relative difference, z per channel; returns the
 * number of inconsistent channels, adds the untrusted ones to *untrusted. */
static int report_region(const struct cmp *c, int ri, double zc, int *untrusted)
{
    const struct cmp_region *r = &c->reg[ri];
    struct cmp_sums t;
    int k, bad = 0;
    region_sums(c, r, &t);
    if (c->have_mask)
        printf("region %d (mask label %d): %ld pixels", ri + 1, r->label, t.n);
    else
        printf("region %d [%d,%d,%d,%d]: %ld pixels", ri + 1, r->x0, r->y0, r->x1, r->y1, t.n);
    if (t.marked_a || t.marked_b)
        printf(", error bar untrusted on %ld in A, %ld in B", t.marked_a, t.marked_b);
    printf("\n");
    for (k = 0; t.n > 0 && k < 3; k++) {
        double ma = t.ma[k] / (double)t.n, mb = t.mb[k] / (double)t.n;
        double se = sqrt(t.sv[k]) / (double)t.n, u = t.sv[k] > 0 ? t.sv_marked[k] / t.sv[k] : 0;
        double rel = mb != 0 ? (ma - mb) / fabs(mb) : 0, z = se > 0 ? (ma - mb) / se : 0;
        int incons = c->have_var && (se > 0 ? fabs(z) > zc : ma != mb);
        printf("  %c: A %.6g  B %.6g  rel %+.3f%%", "RGB"[k], ma, mb, 100 * rel);
        if (c->have_var)
            printf("  z %+.2f  %s", z, incons ? "INCONSISTENT" : "consistent");
        if (u > 0.5) {
            printf("  (error bar untrusted: %.0f%% of the variance on marked pixels)", 100 * u);
            ++*untrusted;
        }
        printf("\n");
        bad += incons;
    }
    return bad;
}

static int usage(void)
{
    fprintf(stderr, "usage: compare [--halves A2.pfm B2.pfm | --var A_VAR.pfm B_VAR.pfm]\n"
                    "               [--rect X0,Y0,X1,Y1]... [--mask M.pfm] [--sig P] [--zmap OUT.png]\n"
                    "               A.pfm B.pfm\n");
    return 2;
}

/* Parse argv into c and the two noise files; returns 0, or 2 for bad usage. */
static int parse_args(int argc, char **argv, struct cmp *c, const char **in, const char **noise,
                      int *halves)
{
    int i, nin = 0;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        int more = i + 1 < argc;
        if ((strcmp(a, "--halves") == 0 || strcmp(a, "--var") == 0) && i + 2 < argc && !noise[0]) {
            *halves = a[2] == 'h';
            noise[0] = argv[++i];
            noise[1] = argv[++i];
        } else if (strcmp(a, "--rect") == 0 && more && !c->have_mask) {
            if (parse_rect(c, argv[++i]))
                return 2;
        } else if (strcmp(a, "--mask") == 0 && more && c->nreg == 0 && !c->have_mask) {
            c->have_mask = 1;
            in[2] = argv[++i];
        } else if (strcmp(a, "--sig") == 0 && more) {
            char *end;
            c->sig = strtod(argv[++i], &end);
            if (*end || !(c->sig > 0 && c->sig < 1))
                return usage();
        } else if (strcmp(a, "--zmap") == 0 && more) {
            c->zmap = argv[++i];
        } else if (a[0] != '-' && nin < 2) {
            in[nin++] = a;
        } else {
            return usage();
        }
    }
    return nin == 2 ? 0 : usage();
}

/* Before anything is read: the renders compared (A, B, and the halves)
 * are distinct files, the z-map names no input and can be written. */
static int check_files(const struct cmp *c, const char **in, const char **noise, int halves)
{
    const char *img[4] = {in[0], in[1], noise[0], noise[1]};
    const char *all[5] = {in[0], in[1], noise[0], noise[1], in[2]};
    struct err e;
    int i, j, nimg = halves ? 4 : 2;
    for (i = 0; i < nimg; i++)
        for (j = 0; j < i; j++)
            if (io_same_file(img[i], img[j])) {
                fprintf(stderr, "compare: '%s' and '%s' name the same file: the images compared "
                                "(and their --halves) must be distinct renders\n",
                        img[j], img[i]);
                return -1;
            }
    if (!c->zmap)
        return 0;
    if (!noise[0]) {
        fprintf(stderr, "compare: --zmap needs --halves or --var\n");
        return -1;
    }
    for (i = 0; i < 5; i++)
        if (all[i] && io_same_file(c->zmap, all[i])) {
            fprintf(stderr, "compare: --zmap '%s' names the input '%s'\n", c->zmap, all[i]);
            return -1;
        }
    if (io_check_writable(c->zmap, &e)) {
        fprintf(stderr, "compare: --zmap '%s': %s\n", c->zmap, e.msg);
        return -1;
    }
    return 0;
}

/* Read the inputs; derive the compared images and their noise. */
static int load(struct cmp *c, const char **in, const char **noise, int halves)
{
    int w, h;
    if (load_pfm(in[0], &c->a, 0, 0))
        return -1;
    w = c->a.w;
    h = c->a.h;
    if (load_pfm(in[1], &c->b, w, h) || (c->have_mask && load_pfm(in[2], &c->mask, w, h)))
        return -1;
    if (noise[0]) {
        if (load_pfm(noise[0], &c->sa, w, h) || load_pfm(noise[1], &c->sb, w, h))
            return -1;
        if (halves) { /* sa/sb held the second halves */
            from_halves(&c->a, &c->sa, &c->sa);
            from_halves(&c->b, &c->sb, &c->sb);
        } else {
            from_variance(&c->sa);
            from_variance(&c->sb);
        }
        c->have_var = 1;
    }
    if (c->have_mask)
        return mask_regions(c);
    if (c->nreg == 0) {
        c->reg[0].x0 = c->reg[0].y0 = 0;
        c->reg[0].x1 = c->a.w;
        c->reg[0].y1 = c->a.h;
        c->nreg = 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    struct cmp c;
    const char *in[3] = {NULL, NULL, NULL}, *noise[2] = {NULL, NULL};
    int i, halves = 0, bad = 0, untrusted = 0, rc;
    double zc;
    memset(&c, 0, sizeof c);
    c.sig = 1e-3;
    if ((rc = parse_args(argc, argv, &c, in, noise, &halves)) != 0)
        return rc;
    rc = check_files(&c, in, noise, halves) ? -1 : load(&c, in, noise, halves);
    for (i = 0; rc == 0 && i < c.nreg; i++)
        if (!c.have_mask && (c.reg[i].x1 > c.a.w || c.reg[i].y1 > c.a.h)) {
            fprintf(stderr, "compare: --rect %d beyond the %dx%d image\n", i + 1, c.a.w, c.a.h);
            rc = -1;
        }
    if (rc == 0) {
        zc = z_critical(c.sig / (3.0 * (double)c.nreg));
        for (i = 0; i < c.nreg; i++)
            bad += report_region(&c, i, zc, &untrusted);
        if (c.have_var)
            printf("%s: %d of %d region-channels inconsistent (|z| > %.2f: two-sided test at "
                   "significance %g over %d tests)\n",
                   bad ? "INCONSISTENT" : "consistent", bad, 3 * c.nreg, zc, c.sig, 3 * c.nreg);
        if (untrusted)
            printf("error bar untrusted: %d region-channel(s) rest on pixels whose error bar the "
                   "renderer marked (rare paths): their verdict is not to be relied on\n",
                   untrusted);
        if (!c.have_var)
            printf("no noise estimate (--halves or --var): differences only, no verdict\n");
        if (c.zmap && write_zmap(&c))
            rc = -1;
        else if (c.zmap)
            printf("zmap %s: per-pixel z of A - B (channel mean), blue -5 .. white 0 .. red +5 "
                   "(the bar below it); path-traced noise is skewed (most pixels below their "
                   "mean, a few far above), so a smooth estimate (photons, a denoised or a far "
                   "longer render) against it colours the map even where the region means "
                   "agree: the region verdicts decide, not the map's colour\n",
                   c.zmap);
    }
    img_free(&c.a);
    img_free(&c.b);
    img_free(&c.sa);
    img_free(&c.sb);
    img_free(&c.mask);
    return rc ? 2 : bad ? 1 : 0;
}
