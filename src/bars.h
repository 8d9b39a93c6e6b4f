/* bars.h -- the error bars of --variance: their sums, the replicates'
 * difference, the photons' sandwich estimator and the kappa window.
 *
 * What it does: estimates, per pixel, the variance of the image that
 * compose_image writes (docs/error-bars.md), from the image's own
 * samples.  None of it is the paper: a render without --variance never
 * allocates or calls any of it, and the passes (pt, ppm) know it only as
 * a hook they call once per pixel per iteration with that pixel's own
 * sum of the iteration (pt_pass.bars, sppm_pass.bars): render wires the
 * hooks to bars_add_pt and bars_add_photons, so neither pass includes
 * this header, and a reader of Eq. 5 in sppm.c meets no variance code.
 *
 * What PT_REPLICATES (pt.h) changes without --variance: the sub-pixel
 * positions, and nothing else.  Iteration i draws from copy
 * i % PT_REPLICATES of the scrambled (0,2)-sequence whether or not an
 * error bar is wanted.  One copy would stratify a little better across
 * the iterations (what two cost: docs/error-bars.md, "2. Two independent
 * replicates, v_rep"), but its iterations would
 * be negatively correlated and no error bar could be computed from them.
 * It is on by default, not only with --variance, so that the image does
 * not depend on asking for its error bar: the same command with and
 * without --variance writes the same image bits, and the error bar
 * describes the image it comes with.  The photon passes need nothing of
 * it (pass i gathers at iteration i's hitpoints); only the replicate sums
 * here read which replicate a pass belongs to.
 *
 * Owns: every error-bar array (bars_free).  Thread-safety: the hooks are
 * called from the passes' workers, each pixel by one worker only, and
 * write that pixel's entries alone; bars_photon_pass runs between the
 * passes; bars_variance runs on the pool, each pixel computed alone, so
 * the error bars are the same for any thread count.
 */
#ifndef MCPM_BARS_H
#define MCPM_BARS_H

#include "img.h"
#include "sppm.h"
#include "sched.h"

/* The sums, per pixel.  PT: iteration i's own sum d_i of s_i samples
 * weighs w_i = s_i / spp_ref (1 at --spp; --balance auto changes s_i
 * between iterations, balance.h).  sum2 (3 per pixel), over iterations,
 * d_i^2 / w_i; rep (3), the sum of d_i over replicate 0's iterations
 * (PT_REPLICATES: iterations 0, 2, 4, ...); ext (BARS_EXT), the largest
 * and the smallest of its iteration means d_i / w_i, then their weights
 * w_i.  The samples per replicate are the caller's (bars_variance).  Photons
 * (when bars_init was asked for them): per pixel z = Phi_i / (pi R_i^2)
 * of each pass i, the sums of z^2 and n_i z (3 each), and over the
 * passes the sum of n_i^2 and their count; zrep (3), the sum of z over
 * replicate 0's passes, and the photons those passes emitted; zs (3),
 * over the passes, each one's photon noise of z (bars_add_photons).  work:
 * BARS_WORK per pixel for bars_variance, which also sets `untrusted`. */
#define BARS_WORK 5
#define BARS_EXT 12
struct bars {
    double *sum2, *rep, *ext;
    double *z2, *nz, *zrep, *zs;
    double n2, emitted_rep;
    int passes;
    int pass_rep0;       /* the pass counted last is replicate 0's */
    int first_iteration; /* the render's first iteration (a slice's A): ext starts there */
    int spp_ref;         /* the unit of the weights: --spp (bars_init sets 1; render --spp) */
    double *work;
    size_t np;
    long untrusted; /* pixels marked untrusted by the last bars_variance */
};

/* Zeroed sums for np pixels, with the photons' if `photons`; -1 and e
 * when out of memory (then bars_free what is there). */
int bars_init(struct bars *b, size_t np, int photons, struct err *e);
void bars_free(struct bars *b);
size_t bars_memory_bytes(const struct bars *b);

/* The PT pass's hook (pt.h, struct pt_bars_hook; ctx is a struct bars):
 * pixel pix's own sum d[3] of the spp samples of iteration `iteration`. */
void bars_add_pt(void *ctx, int iteration, int spp, size_t pix, const double d[3]);

/* The photon pass of iteration `iteration`, `emitted` photons, is about
 * to be gathered: count it (call once per pass, before sppm_run). */
void bars_photon_pass(struct bars *b, int iteration, double emitted);

/* The gather's hook (sppm.h, struct sppm_bars_hook; ctx is a struct bars):
 * pixel pix's flux phi[3] (Eq. 4) of the pass counted last, which
 * emitted `emitted` photons, gathered within R^2 = R2 (before Eq. 2), and
 * phi2[3], the sum of the squares of the photons' terms of phi. */
void bars_add_photons(void *ctx, size_t pix, const double phi[3], const double phi2[3],
                      double emitted, double R2);

/* Estimated variance of pixel i's L_c (sppm: the photon statistics).
 * Eq. 5 makes tau_N / R_N^2 = sum_i Phi_i / R_i^2, so L_c is the mean of
 * the passes' own estimates y_i = Phi_i / (n_i pi R_i^2) weighted by
 * w_i = n_i / N_e (n_i photons emitted in pass i).  The passes are
 * independent, so Var(L_c) = sum_i w_i^2 Var(y_i), estimated by
 * N/(N-1) sum_i w_i^2 (y_i - L_c)^2 [the heteroscedastic ("sandwich")
 * estimator of a weighted mean].  It counts the noise only: the kernel
 * bias that remains after N passes is not in it, and the spread of the
 * y_i includes the small drift of their mean as R shrinks.  +Inf with
 * fewer than 2 passes. */
void bars_photon_variance(const struct bars *b, const struct sppm_state *sppm, size_t i,
                          double out[3]);

/* The part of bars_photon_variance that is photon noise: the variance
 * pixel i's L_c would have if every pass gathered at the same hitpoint,
 * sum_i Var(Phi_i | hitpoint i) / (pi R_i^2)^2 / N_e^2, each pass's from
 * its own photons (bars_add_photons).  The rest of the photon part's
 * variance comes from the hitpoints themselves (where in the pixel, which
 * lobe of a glass surface, the eye path's weight), which more photons per
 * pass do not reduce and more passes do; --balance auto weighs the two
 * apart (balance.h).  0 before any photon. */
void bars_photon_shot(const struct bars *b, const struct sppm_state *sppm, size_t i, double out[3]);

/* Pixel i's L_c as two independent estimates, c0 from the passes of
 * replicate 0 (the even passes, whose hitpoints come from PT replicate 0:
 * pt.h, PT_REPLICATES) and c1 from the odd ones, each sum z / its own
 * photons emitted (0 where a replicate has none); returns replicate 0's
 * share of the photons emitted, N_0 / N_e (0 before any). */
double bars_photon_replicates(const struct bars *b, const struct sppm_state *sppm, size_t i,
                              double c0[3], double c1[3]);

/* Per-pixel variance of compose_image's estimate into out (n iterations
 * of samples[r] samples per pixel in replicate r's, S = samples[0] +
 * samples[1] in all; +Inf with fewer than 2 iterations).  Two estimates
 * are combined (docs/error-bars.md):
 * - v_iid, smooth but too large where the samples are stratified: PT
 *   part (sum_i d_i^2 / s_i - sum^2 / S) / ((n - 1) S), unbiased for
 *   the variance sigma^2 / S of the mean of S samples whatever spp each
 *   iteration took (at one spp: (sum2 - sum^2 / n) / (spp^2 n (n - 1))),
 *   plus the caustic part bars_photon_variance;
 * - v_rep, right on average but with one degree of freedom: the two
 *   replicates (each a whole estimate: its PT mean plus its photon
 *   passes, bars_photon_replicates) are independent, so with w_r = S_r / S
 *   the samples' shares and u_r = N_r / N_e the photons',
 *   E[(sqrt(w_0 w_1) (PT_0 - PT_1) + sqrt(u_0 u_1) (c_0 - c_1))^2] is the
 *   image's variance (exactly for equal shares; pixel_bars).
 * v_iid's PT part is split into its steady part, the spread without the
 * iteration farthest from the mean, and that iteration's spike.  A rare
 * bright path lands in one iteration of one pixel, so a pixel's own spike
 * says little about the pixel: the spikes are averaged over the window.
 * The result is (steady part + the window's mean spike) times kappa =
 * sum v_rep / sum v_iid, both over the pixels of the BARS_WINDOW^2
 * around whose steady part is within BARS_SIMILAR times the pixel's
 * own (all channels): v_iid's shape, v_rep's level.
 * Where the pixel's own spike exceeds BARS_UNTRUSTED times that sum
 * (before kappa), its value rests on one rare path that its error bar,
 * an average over its window, does not cover: the error bar is not to
 * be trusted pixel by pixel, and every channel of the pixel is written
 * negated (sign bit set; the magnitude is still the estimate).
 * Returns their number (also in b->untrusted).  The progressive
 * estimate's remaining bias is not in it.  ppm: the photon statistics,
 * NULL when no photons ran. */
#define BARS_WINDOW 5
#define BARS_SIMILAR 2.0
#define BARS_UNTRUSTED 0.5
long bars_variance(struct img *out, const double *pt_sum, struct bars *b, int n,
                   const double samples[PT_REPLICATES], const struct sppm_state *ppm,
                   struct sched *pool);

/* The image's variance split into its two parts, for --balance auto
 * (balance.h), each summed over every pixel and channel (0 with fewer
 * than 2 iterations or a replicate without samples; a pixel whose photon
 * part is not yet known adds nothing).  The balance compares the two
 * parts' levels, so each must be right on its own.  *v_pt is the PT
 * part's own term of v_rep (the replicates' difference weighted by their
 * shares, as pixel_bars forms it): v_iid is not right there wherever the
 * sequence stratifies the pixel (a light's edge, its reflection in
 * glass), where it reads several times the variance the image has, and
 * v_rep, one degree of freedom per pixel, averages out over the image.
 * *v_ph is the photon part's v_iid (bars_photon_variance): its passes are
 * independent, so v_iid's level is right there, and it stays smooth
 * where a caustic covers few pixels and their v_rep would be noise.
 * *v_shot is the photon noise of *v_ph (bars_photon_shot), over the same
 * pixels.  Sequential, in pixel order: the same sums for any thread
 * count. */
void bars_parts(const struct bars *b, const double *pt_sum, int n,
                const double samples[PT_REPLICATES], const struct sppm_state *ppm, double *v_pt,
                double *v_ph, double *v_shot);

#endif
