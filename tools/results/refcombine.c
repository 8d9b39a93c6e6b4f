/* refcombine.c -- the references of scenes/ref/ from two independent
 * halves each of PT and the hybrid (tools/results/refs.sh):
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
 * numbers.
 *
 * Bad input is refused (exit 2) before anything is written: a half that
 * cannot be read (the file and the reason named), a NaN or infinite value
 * (the file and the pixel named), halves of different sizes or whose
 * variance overflows a float, an estimator whose halves' mean is not
 * positive (no relative noise), an output that names an input or the
 * other output (also as another path or a link: io_same_file) or cannot
 * be written.  The two outputs are written as mcpm writes its own
 * (exclusive temporaries, io.h) and committed together once both are
 * complete.  Every exit frees what was allocated (CI runs the error paths
 * under LeakSanitizer). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"
#include "results_lib.h"
#include "tool.h"

#define TOOL "refcombine" /* the name its messages start with */

#define TILE 16

/* Two halves of one estimator: their mean, and per pixel and channel the
 * variance of that mean, (a - b)^2 / 4 (a and b independent, each with
 * variance s^2: E[(a - b)^2] = 2 s^2, the mean's variance s^2 / 2). */
struct est {
    struct img mean, var;
    double halves_rmse, halves_rel;
};

/* Pixel value i of an image named by pixel (rows from the top) and
 * channel, after "refcombine: PATH: ". */
static int die_pixel(const char *path, const struct img *im, size_t i, const char *fmt, double v)
{
    fprintf(stderr, "refcombine: %s: pixel (%d, %d) %c ", path, (int)(i / 3 % (size_t)im->w),
            (int)(i / 3 / (size_t)im->w), "RGB"[i % 3]);
    fprintf(stderr, fmt, v);
    fprintf(stderr, "\n");
    return 2;
}

/* Read one half: every value finite. */
static int load_half(const char *path, struct img *im)
{
    struct err e;
    size_t i, n;
    if (img_read_pfm(path, im, &e)) {
        fprintf(stderr, "refcombine: %s: %s\n", path, e.msg);
        return 2;
    }
    n = (size_t)im->w * (size_t)im->h * 3;
    for (i = 0; i < n; i++) {
        double v = (double)im->rgb[i];
        if (!isfinite(v))
            return die_pixel(path, im, i, "is %g: every value of a half must be finite", v);
    }
    return 0;
}

/* The mean of two halves and its per-pixel variance; 0 or 2. */
static int mean_var(const char *pa, const struct img *a, const struct img *b, struct est *x)
{
    struct err e;
    size_t i, n = (size_t)a->w * (size_t)a->h * 3;
    if (img_alloc(&x->mean, a->w, a->h, &e) || img_alloc(&x->var, a->w, a->h, &e))
        return tool_die(TOOL, e.msg, NULL);
    for (i = 0; i < n; i++) {
        double u = (double)a->rgb[i], v = (double)b->rgb[i], var = (u - v) * (u - v) / 4;
        if (var > (double)FLT_MAX)
            return die_pixel(pa, a, i, "and its other half differ by %g: beyond a float variance",
                             fabs(u - v));
        x->mean.rgb[i] = (float)(0.5 * (u + v));
        x->var.rgb[i] = (float)var;
    }
    return 0;
}

/* Both halves of one estimator into *x; 0, or 2 with the reason printed
 * (x then holds whatever was allocated, for free_est). */
static int load_est(const char *pa, const char *pb, struct est *x)
{
    struct img a = {0, 0, NULL}, b = {0, 0, NULL};
    struct img_diff d;
    struct err e;
    int rc = load_half(pa, &a);
    if (!rc)
        rc = load_half(pb, &b);
    if (!rc && (a.w != b.w || a.h != b.h)) {
        fprintf(stderr, "refcombine: %s: %dx%d, expected %dx%d (as %s)\n", pb, b.w, b.h, a.w, a.h,
                pa);
        rc = 2;
    }
    if (!rc && img_difference(&a, &b, &d, &e))
        rc = tool_die(TOOL, e.msg, pb);
    if (!rc && !(d.mean_a + d.mean_b > 0)) {
        fprintf(stderr, "refcombine: %s, %s: the halves' mean is %g, not > 0: no relative noise "
                        "to report\n", pa, pb, 0.5 * (d.mean_a + d.mean_b));
        rc = 2;
    }
    if (!rc)
        rc = mean_var(pa, &a, &b, x);
    if (!rc) {
        x->halves_rmse = d.rmse;
        x->halves_rel = d.rmse / (0.5 * (d.mean_a + d.mean_b));
    }
    img_free(&a);
    img_free(&b);
    return rc;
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
 * exactly the tiles that came out dark (tests/tools/test_refcombine.c measures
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

/* The command line: output names and the halves' names (hy[0] == NULL:
 * no --hybrid, pt[0] == NULL: no --pt); 0, or 2 on bad usage. */
struct rc_args {
    const char *out, *rep, *pt[2], *hy[2];
};

static int parse_args(int argc, char **argv, struct rc_args *a)
{
    int i;
    memset(a, 0, sizeof *a);
    for (i = 1; i < argc; i++) {
        const char **two = strcmp(argv[i], "--pt") == 0 ? a->pt
                         : strcmp(argv[i], "--hybrid") == 0 ? a->hy : NULL;
        if (strcmp(argv[i], "--out") == 0 && i + 1 < argc && !a->out)
            a->out = argv[++i];
        else if (strcmp(argv[i], "--report") == 0 && i + 1 < argc && !a->rep)
            a->rep = argv[++i];
        else if (two && i + 2 < argc && !two[0]) {
            two[0] = argv[++i];
            two[1] = argv[++i];
        } else
            return tool_die(TOOL, "usage: refcombine --out F [--report F] [--pt A B] --hybrid A B", argv[i]);
    }
    if (!a->out || !a->hy[0])
        return tool_die(TOOL, "refcombine needs --out and --hybrid halves", NULL);
    return 0;
}

/* Before any input is read: the outputs name neither an input nor each
 * other (an unwritable one is found when it is opened, before anything
 * is committed). */
static int check_outputs(const struct rc_args *a)
{
    const char *in[4] = {a->pt[0], a->pt[1], a->hy[0], a->hy[1]};
    const char *outs[2] = {a->out, a->rep}, *opt[2] = {"--out", "--report"};
    int i, k;
    if (a->rep && io_same_file(a->out, a->rep)) {
        fprintf(stderr, "refcombine: --out '%s' and --report '%s' name the same file\n", a->out,
                a->rep);
        return 2;
    }
    for (k = 0; k < 2 && outs[k]; k++)
        for (i = 0; i < 4; i++)
            if (in[i] && io_same_file(outs[k], in[i])) {
                fprintf(stderr, "refcombine: %s '%s' names the input '%s'\n", opt[k], outs[k],
                        in[i]);
                return 2;
            }
    return 0;
}

/* Everything main allocates, freed in one place on every exit. */
struct rc_state {
    struct est pt, hy;
    struct img ref, var;
    unsigned char *use_h;
    double *c;
};

static void free_state(struct rc_state *st)
{
    free_est(&st->pt);
    free_est(&st->hy);
    img_free(&st->ref);
    img_free(&st->var);
    free(st->use_h);
    free(st->c);
}

/* Combine; the reference and the report each into its temporary,
 * committed together once both are complete. */
static int combine_write(const struct rc_args *a, struct rc_state *st, int have_pt)
{
    struct io_out o, r;
    struct err e;
    const struct est *pt = have_pt ? &st->pt : NULL;
    memset(&r, 0, sizeof r);
    if (io_out_open(&o, a->out, &e))
        return tool_die(TOOL, e.msg, a->out);
    if (a->rep && io_out_open(&r, a->rep, &e)) {
        io_out_abort(&o);
        return tool_die(TOOL, e.msg, a->rep);
    }
    combine(pt, &st->hy, &st->ref, &st->var, st->use_h, r.f);
    if (a->rep) {
        report(r.f, pt, &st->hy, &st->ref, &st->var, st->use_h, st->c);
        if (io_out_close(&r, &e)) {
            io_out_abort(&o);
            return tool_die(TOOL, e.msg, a->rep);
        }
    }
    if (img_write_to(&st->ref, &o, &e) || io_out_commit(&o, &e)) {
        io_out_abort(&r);
        return tool_die(TOOL, e.msg, a->out);
    }
    if (a->rep && io_out_commit(&r, &e))
        return tool_die(TOOL, e.msg, a->rep);
    return 0;
}

/* Check, load, combine, write; 0 or 2. */
static int run(const struct rc_args *a, struct rc_state *st)
{
    struct err e;
    int w, h, ntiles, have_pt = a->pt[0] != NULL, rc;
    if ((rc = check_outputs(a)) || (have_pt && (rc = load_est(a->pt[0], a->pt[1], &st->pt))) ||
        (rc = load_est(a->hy[0], a->hy[1], &st->hy)))
        return rc;
    w = st->hy.mean.w;
    h = st->hy.mean.h;
    if (have_pt && (st->pt.mean.w != w || st->pt.mean.h != h)) {
        fprintf(stderr, "refcombine: the --pt halves are %dx%d, the --hybrid halves %dx%d\n",
                st->pt.mean.w, st->pt.mean.h, w, h);
        return 2;
    }
    if (img_alloc(&st->ref, w, h, &e) || img_alloc(&st->var, w, h, &e))
        return tool_die(TOOL, e.msg, NULL);
    ntiles = ((w + TILE - 1) / TILE) * ((h + TILE - 1) / TILE);
    if (!(st->use_h = malloc((size_t)ntiles)) || !(st->c = malloc((size_t)ntiles * sizeof *st->c)))
        return tool_die(TOOL, "out of memory", NULL);
    return combine_write(a, st, have_pt);
}

int main(int argc, char **argv)
{
    struct rc_args a;
    struct rc_state st;
    int rc;
    memset(&st, 0, sizeof st);
    if ((rc = parse_args(argc, argv, &a)) == 0)
        rc = run(&a, &st);
    free_state(&st);
    return rc;
}
