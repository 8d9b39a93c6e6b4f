/* refcombine.c -- the references of scenes/ref/ from two independent
 * halves each of PT and the hybrid (tools/refs.sh):
 *
 *   refcombine --out REF.pfm [--report FILE] [--pt A B] --hybrid A B
 *
 * The reference is PT's mean of halves, except in the 16x16 tiles where
 * PT's own noise is more than twice the hybrid's (in standard deviation,
 * judged on the 8 tiles around), which take the hybrid's mean: PT is
 * unbiased but cannot converge what only specular chains reach from a
 * small light, the hybrid's photons can.  Without --pt (glass_point: its
 * light is inside glass, out of PT's reach) it is the hybrid's mean.
 * --report writes key=value lines: each estimator's halves, the
 * reference's expected noise (the floor of docs/results.md's plots), PT
 * against the hybrid, the bias the reference may share with the hybrid
 * (with an upper bound at two standard errors over the tiles) and the
 * tiles taken from the hybrid.  scenes/ref/README.md explains the
 * numbers. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"
#include "results_lib.h"

static int die(const char *msg, const char *what)
{
    fprintf(stderr, "refcombine: %s%s%s\n", msg, what ? ": " : "", what ? what : "");
    return 2;
}

#define TILE 16

/* Two halves of one estimator: their mean, and per pixel and channel the
 * variance of that mean, (a - b)^2 / 4 (a and b independent, each with
 * variance s^2: E[(a - b)^2] = 2 s^2, the mean's variance s^2 / 2). */
struct est {
    struct img mean, var;
    double halves_rmse, halves_rel;
};

static int load_est(const char *pa, const char *pb, struct est *x)
{
    struct img a, b;
    struct img_diff d;
    struct err e;
    size_t i, n;
    if (img_read_pfm(pa, &a, &e) || img_read_pfm(pb, &b, &e))
        return die("cannot read a half", e.file[0] ? e.file : pa);
    if (img_difference(&a, &b, &d, &e) || img_alloc(&x->mean, a.w, a.h, &e) ||
        img_alloc(&x->var, a.w, a.h, &e))
        return die("halves differ in size, or out of memory", pb);
    n = (size_t)a.w * a.h * 3;
    for (i = 0; i < n; i++) {
        double u = (double)a.rgb[i], v = (double)b.rgb[i];
        x->mean.rgb[i] = (float)(0.5 * (u + v));
        x->var.rgb[i] = (float)((u - v) * (u - v) / 4);
    }
    x->halves_rmse = d.rmse;
    x->halves_rel = d.rmse / (0.5 * (d.mean_a + d.mean_b));
    img_free(&a);
    img_free(&b);
    return 0;
}

/* Sum of `v` over the pixels [x0, x1) x [y0, y1), clipped to the image,
 * all channels; *n gets the number of values summed. */
static double rect_sum(const struct img *v, int x0, int y0, int x1, int y1, long *n)
{
    double s = 0;
    int x, y, c;
    *n = 0;
    for (y = y0 < 0 ? 0 : y0; y < y1 && y < v->h; y++)
        for (x = x0 < 0 ? 0 : x0; x < x1 && x < v->w; x++)
            for (c = 0; c < 3; c++, (*n)++)
                s += (double)v->rgb[3 * ((size_t)y * v->w + x) + c];
    return s;
}

/* Mean of `v` over the 8 tiles around the tile at (tx, ty), the tile
 * itself left out.  The choice of a tile is made on its neighbours, not
 * on its own halves: PT's noise is skewed (rare bright caustic samples),
 * so a tile whose halves happen to hold few of them shows both a low
 * variance and a low mean, and a choice on its own variance would keep
 * exactly the tiles that came out dark (tests/test_refcombine.c measures
 * 0.7 of a tile's noise).  The neighbours' noise is independent of the
 * tile's, and their noise level is the tile's expected one wherever it
 * changes slowly across the image; a caustic smaller than a tile's
 * neighbourhood may then keep PT's noisier estimate, which the
 * reference's stated noise includes. */
static double neighbours(const struct img *v, int tx, int ty)
{
    long n_all, n_self;
    double all = rect_sum(v, tx - TILE, ty - TILE, tx + 2 * TILE, ty + 2 * TILE, &n_all);
    double self = rect_sum(v, tx, ty, tx + TILE, ty + TILE, &n_self);
    return n_all > n_self ? (all - self) / (double)(n_all - n_self) : self / (double)n_self;
}

static void copy_tile(struct img *dst, const struct img *src, int tx, int ty)
{
    int x, y;
    for (y = ty; y < ty + TILE && y < dst->h; y++)
        for (x = tx; x < tx + TILE && x < dst->w; x++)
            memcpy(dst->rgb + 3 * ((size_t)y * dst->w + x), src->rgb + 3 * ((size_t)y * src->w + x),
                   3 * sizeof(float));
}

/* The reference from PT's mean, except in the tiles where PT's own noise
 * (standard deviation, judged on the tile's neighbours) is more than twice
 * the hybrid's, which take the hybrid's mean; `var` gets the chosen
 * estimate's variance and use_h[] the choice, tile by tile in rows. */
static int combine(const struct est *pt, const struct est *hy, struct img *ref, struct img *var,
                   unsigned char *use_h, FILE *rep)
{
    int tx, ty, nt = 0, nh = 0;
    for (ty = 0; ty < ref->h; ty += TILE)
        for (tx = 0; tx < ref->w; tx += TILE, nt++) {
            int h = !pt || neighbours(&pt->var, tx, ty) > 4 * neighbours(&hy->var, tx, ty);
            copy_tile(ref, h ? &hy->mean : &pt->mean, tx, ty);
            copy_tile(var, h ? &hy->var : &pt->var, tx, ty);
            if (h && pt && rep)
                fprintf(rep, "tile.hybrid=%d,%d,%d,%d\n", tx, ty, TILE, TILE);
            use_h[nt] = (unsigned char)h;
            nh += h;
        }
    if (rep)
        fprintf(rep, "tiles.total=%d\ntiles.hybrid=%d\n", nt, nh);
    return nh;
}

static void free_est(struct est *x)
{
    img_free(&x->mean);
    img_free(&x->var);
}

static double img_mean_all(const struct img *im)
{
    double s = 0;
    size_t i, n = (size_t)im->w * im->h * 3;
    for (i = 0; i < n; i++)
        s += (double)im->rgb[i];
    return s / (double)n;
}

/* PT's mean against the hybrid's, tile by tile: each tile's share of
 * (d^2 - vp - vh) / (N m^2), d their difference, vp and vh the variances
 * of their means.  E[d^2] = bias^2 + vp + vh for independent renders, so
 * the sum over all tiles estimates the squared relative bias between them
 * (the "excess"); over the tiles the reference took from the hybrid
 * (only = 1) it estimates the squared bias the reference shares with the
 * hybrid (PT is unbiased).  Returns the number of tiles written. */
static int tile_excess(const struct est *pt, const struct est *hy, const unsigned char *use_h,
                       int only, double m, double *c)
{
    int tx, ty, x, y, k, t = 0, n = 0;
    double norm = 3.0 * hy->mean.w * hy->mean.h * m * m;
    for (ty = 0; ty < hy->mean.h; ty += TILE)
        for (tx = 0; tx < hy->mean.w; tx += TILE, t++) {
            double s = 0;
            if (only && !use_h[t])
                continue;
            for (y = ty; y < ty + TILE && y < hy->mean.h; y++)
                for (x = tx; x < tx + TILE && x < hy->mean.w; x++)
                    for (k = 0; k < 3; k++) {
                        size_t i = 3 * ((size_t)y * hy->mean.w + x) + k;
                        double d = (double)pt->mean.rgb[i] - (double)hy->mean.rgb[i];
                        s += d * d - (double)pt->var.rgb[i] - (double)hy->var.rgb[i];
                    }
            c[n++] = s / norm;
        }
    return n;
}

/* key=value: the square root of a squared estimate (0 if it came out
 * negative, i.e. no excess over the noise) and of its upper bound at two
 * standard errors: infinite from a single tile (no spread to judge by),
 * 0 from none (nothing taken from the hybrid, nothing shared). */
static void excess_keys(FILE *f, const char *key, const double *c, int n)
{
    double se, s2 = rl_sum_se(c, n, &se), up = n == 0 ? 0 : n == 1 ? RL_INF : s2 + 2 * se;
    fprintf(f, "%s_rel_rmse=%.5g\n%s_upper=%.5g\n", key, s2 > 0 ? sqrt(s2) : 0.0, key,
            up > 0 ? sqrt(up) : 0.0);
}

/* The report's numbers: each estimator's halves, the reference's own
 * noise (relative RMSE of the chosen means against the truth, expected),
 * PT against the hybrid: measured, expected from their noise alone, the
 * excess in quadrature (an estimate of their bias) and the part of it the
 * reference shares with the hybrid, each with an upper bound. */
static void report(FILE *f, const struct est *pt, const struct est *hy, const struct img *ref,
                   const struct img *var, const unsigned char *use_h, double *c)
{
    double m = img_mean_all(ref), noise = sqrt(img_mean_all(var)) / m;
    fprintf(f, "ref.mean=%.6g\nref.noise_rel_rmse=%.5g\n", m, noise);
    fprintf(f, "hybrid.halves_rel_rmse=%.5g\nhybrid.mean_noise_rel_rmse=%.5g\n", hy->halves_rel,
            sqrt(img_mean_all(&hy->var)) / m);
    if (pt) {
        struct img_diff d;
        struct err e;
        double vp = img_mean_all(&pt->var), vh = img_mean_all(&hy->var);
        img_difference(&pt->mean, &hy->mean, &d, &e);
        fprintf(f, "pt.halves_rel_rmse=%.5g\npt.mean_noise_rel_rmse=%.5g\n", pt->halves_rel,
                sqrt(vp) / m);
        fprintf(f, "pt_hybrid.rel_rmse=%.5g\npt_hybrid.expected_from_noise=%.5g\n", d.rmse / m,
                sqrt(vp + vh) / m);
        excess_keys(f, "pt_hybrid.excess", c, tile_excess(pt, hy, use_h, 0, m, c));
        excess_keys(f, "ref.shared_bias", c, tile_excess(pt, hy, use_h, 1, m, c));
    }
}

int main(int argc, char **argv)
{
    static struct est pt, hy;
    struct img ref, var;
    struct err e;
    const char *out = NULL, *rep = NULL;
    int i, have_pt = 0, have_hy = 0, ntiles;
    unsigned char *use_h;
    double *c;
    FILE *f = NULL;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--out") == 0 && i + 1 < argc) out = argv[++i];
        else if (strcmp(argv[i], "--report") == 0 && i + 1 < argc) rep = argv[++i];
        else if (strcmp(argv[i], "--pt") == 0 && i + 2 < argc && !have_pt++) {
            if (load_est(argv[i + 1], argv[i + 2], &pt))
                return 2;
            i += 2;
        } else if (strcmp(argv[i], "--hybrid") == 0 && i + 2 < argc && !have_hy++) {
            if (load_est(argv[i + 1], argv[i + 2], &hy))
                return 2;
            i += 2;
        } else
            return die("usage: refcombine --out F [--report F] [--pt A B] --hybrid A B", argv[i]);
    }
    if (!out || !have_hy || (have_pt && (pt.mean.w != hy.mean.w || pt.mean.h != hy.mean.h)))
        return die("refcombine needs --out and --hybrid halves (and --pt of the same size)", NULL);
    if (img_alloc(&ref, hy.mean.w, hy.mean.h, &e) || img_alloc(&var, hy.mean.w, hy.mean.h, &e))
        return die("out of memory", NULL);
    ntiles = ((hy.mean.w + TILE - 1) / TILE) * ((hy.mean.h + TILE - 1) / TILE);
    if (!(use_h = malloc((size_t)ntiles)) || !(c = malloc((size_t)ntiles * sizeof *c)))
        return die("out of memory", NULL);
    if (rep && !(f = fopen(rep, "w")))
        return die("cannot write", rep);
    combine(have_pt ? &pt : NULL, &hy, &ref, &var, use_h, f);
    if (f) {
        report(f, have_pt ? &pt : NULL, &hy, &ref, &var, use_h, c);
        if (fclose(f))
            return die("cannot write", rep);
    }
    i = img_write_file(&ref, out, &e) ? die(e.msg, out) : 0;
    free(use_h);
    free(c);
    img_free(&ref);
    img_free(&var);
    free_est(&hy);
    if (have_pt)
        free_est(&pt);
    return i;
}
