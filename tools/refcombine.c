/* refcombine.c -- the references of scenes/ref/ from two independent
 * halves each of PT and the hybrid (tools/refs.sh):
 *
 *   refcombine --out REF.pfm [--report FILE] [--pt A B] --hybrid A B
 *
 * The reference is PT's mean of halves, except in the 16x16 tiles where
 * PT's own noise is more than twice the hybrid's (in standard deviation),
 * which take the hybrid's mean: PT is unbiased but cannot converge what
 * only specular chains reach from a small light, the hybrid's photons
 * can.  Without --pt (glass_point: its light is inside glass, out of PT's
 * reach) it is the hybrid's mean.  --report writes key=value lines: each
 * estimator's halves, the reference's expected noise (the floor of
 * docs/results.md's plots), PT against the hybrid and the tiles taken
 * from the hybrid.  scenes/ref/README.md explains the numbers. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"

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

/* Mean of `v` over the tile at (tx, ty), all channels. */
static double tile_mean(const struct img *v, int tx, int ty)
{
    double s = 0;
    int x, y, c, n = 0;
    for (y = ty; y < ty + TILE && y < v->h; y++)
        for (x = tx; x < tx + TILE && x < v->w; x++)
            for (c = 0; c < 3; c++, n++)
                s += (double)v->rgb[3 * ((size_t)y * v->w + x) + c];
    return s / n;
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
 * (standard deviation) is more than twice the hybrid's, which take the
 * hybrid's mean; `var` gets the chosen estimate's variance. */
static int combine(const struct est *pt, const struct est *hy, struct img *ref, struct img *var,
                   FILE *rep)
{
    int tx, ty, nt = 0, nh = 0;
    for (ty = 0; ty < ref->h; ty += TILE)
        for (tx = 0; tx < ref->w; tx += TILE) {
            int use_h = !pt || tile_mean(&pt->var, tx, ty) > 4 * tile_mean(&hy->var, tx, ty);
            copy_tile(ref, use_h ? &hy->mean : &pt->mean, tx, ty);
            copy_tile(var, use_h ? &hy->var : &pt->var, tx, ty);
            nt++;
            if (use_h && pt && rep)
                fprintf(rep, "tile.hybrid=%d,%d,%d,%d\n", tx, ty, TILE, TILE);
            nh += use_h;
        }
    if (rep)
        fprintf(rep, "tiles.total=%d\ntiles.hybrid=%d\n", nt, nh);
    return nh;
}

static double img_mean_all(const struct img *im)
{
    double s = 0;
    size_t i, n = (size_t)im->w * im->h * 3;
    for (i = 0; i < n; i++)
        s += (double)im->rgb[i];
    return s / (double)n;
}

/* The report's numbers: each estimator's halves, the reference's own
 * noise (relative RMSE of the chosen means against the truth, expected),
 * and PT against the hybrid: measured, expected from their noise alone,
 * and the excess in quadrature (an estimate of their bias). */
static void report(FILE *f, const struct est *pt, const struct est *hy, const struct img *ref,
                   const struct img *var)
{
    double m = img_mean_all(ref), noise = sqrt(img_mean_all(var)) / m;
    fprintf(f, "ref.mean=%.6g\nref.noise_rel_rmse=%.5g\n", m, noise);
    fprintf(f, "hybrid.halves_rel_rmse=%.5g\nhybrid.mean_noise_rel_rmse=%.5g\n", hy->halves_rel,
            sqrt(img_mean_all(&hy->var)) / m);
    if (pt) {
        struct img_diff d;
        struct err e;
        double vp = img_mean_all(&pt->var), vh = img_mean_all(&hy->var), dis;
        img_difference(&pt->mean, &hy->mean, &d, &e);
        dis = d.rmse / m;
        fprintf(f, "pt.halves_rel_rmse=%.5g\npt.mean_noise_rel_rmse=%.5g\n", pt->halves_rel,
                sqrt(vp) / m);
        fprintf(f, "pt_hybrid.rel_rmse=%.5g\npt_hybrid.expected_from_noise=%.5g\n", dis,
                sqrt(vp + vh) / m);
        fprintf(f, "pt_hybrid.excess_rel_rmse=%.5g\n",
                dis * dis > (vp + vh) / (m * m) ? sqrt(dis * dis - (vp + vh) / (m * m)) : 0.0);
    }
}

int main(int argc, char **argv)
{
    static struct est pt, hy;
    struct img ref, var;
    struct err e;
    const char *out = NULL, *rep = NULL;
    int i, have_pt = 0, have_hy = 0;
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
    if (rep && !(f = fopen(rep, "w")))
        return die("cannot write", rep);
    combine(have_pt ? &pt : NULL, &hy, &ref, &var, f);
    if (f) {
        report(f, have_pt ? &pt : NULL, &hy, &ref, &var);
        if (fclose(f))
            return die("cannot write", rep);
    }
    return img_write_file(&ref, out, &e) ? die(e.msg, out) : 0;
}
