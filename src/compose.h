/* compose.h -- the image as the plain sum of the two estimators.
 *
 * What it does: final pixel = PT running mean (the non-caustic subspace,
 * sum of kept contributions / samples taken) + the progressive photon
 * estimate L_c = tau / (N_e pi R^2) of the caustic subspace [paper §3,
 * §3.4: the subspaces are disjoint, so the sum counts every path once].
 * Either part may be absent (pure PT: no photons; SPPM: PT keeps only
 * E S* L).  AOVs are composed the same way from their own PT sums, with the
 * photon estimate added when the AOV's expression contains the photon
 * subspace.
 *
 * Both run on the pool in bands of rows; each pixel is computed alone, so
 * the result is the same for any thread count (compose.c).
 *
 * Thread-safety: over caller-owned buffers; one call at a time per output.
 */
#ifndef MCPM_COMPOSE_H
#define MCPM_COMPOSE_H

#include "img.h"
#include "ppm.h"
#include "sched.h"

/* out = pt_sum / pt_samples (if pt_sum) + L_c (if ppm).  Non-finite
 * results are written as 0 (and never occur unless an input is broken). */
void compose_image(struct img *out, const double *pt_sum, double pt_samples,
                   const struct ppm_state *ppm, struct sched *pool);

/* The PT part's error-bar sums, 3 doubles per pixel each, and scratch.
 * sum2: over iterations, the square of the pixel's own sum in that
 * iteration; rep: the pixel's sum over replicate 0's iterations (pt.h,
 * PT_REPLICATES: iterations 0, 2, 4, ...); work: 2 per pixel for
 * compose_variance. */
struct compose_bars {
    double *sum2, *rep, *work;
};

/* Allocate zeroed sums for np pixels (adds their bytes to *bytes); -1 when
 * out of memory (then compose_bars_free what is there). */
int compose_bars_alloc(struct compose_bars *b, size_t np, size_t *bytes);
void compose_bars_free(struct compose_bars *b);

/* Per-pixel variance of compose_image's estimate into out (n iterations
 * of spp samples; +Inf with fewer than 2).  Two estimates are combined
 * (docs/error-bars.md):
 * - v_iid, smooth but too large where the samples are stratified: PT
 *   part (sum2 - sum^2 / n) / (spp^2 n (n - 1)), the sample variance of
 *   the iterations' means over n, plus the caustic part ppm_variance;
 * - v_rep, right on average but with one degree of freedom: the two
 *   replicates (each a whole estimate: its PT mean plus its photon
 *   passes, ppm_replicates) are independent, so with w_r = n_r / n the
 *   iterations' shares and u_r = N_r / N_e the photons',
 *   E[(sqrt(w_0 w_1) (PT_0 - PT_1) + sqrt(u_0 u_1) (c_0 - c_1))^2] is the
 *   image's variance (exactly for equal shares; pixel_bars).
 * The result is v_iid scaled by kappa = sum v_rep / sum v_iid over the
 * pixels of the COMPOSE_WINDOW^2 around whose v_iid is within
 * COMPOSE_SIMILAR times the pixel's own (all channels): v_iid's shape,
 * v_rep's level.  The progressive estimate's remaining bias is not in it. */
#define COMPOSE_WINDOW 5
#define COMPOSE_SIMILAR 2.0
void compose_variance(struct img *out, const double *pt_sum, const struct compose_bars *b, int n,
                      int spp, const struct ppm_state *ppm, struct sched *pool);

#endif
