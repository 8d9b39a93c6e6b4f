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
 * Thread-safety: pure functions over caller-owned buffers.
 */
#ifndef MCPM_COMPOSE_H
#define MCPM_COMPOSE_H

#include "img.h"
#include "ppm.h"

/* out = pt_sum / pt_samples (if pt_sum) + L_c (if ppm).  Non-finite
 * results are written as 0 (and never occur unless an input is broken). */
void compose_image(struct img *out, const double *pt_sum, double pt_samples,
                   const struct ppm_state *ppm);

/* Per-pixel variance of compose_image's estimate into out.  PT part: the
 * iterations are independent, so with n iterations of spp samples and d_i
 * a pixel's sum in iteration i (sum = sum_i d_i, sum2 = sum_i d_i^2),
 * Var(mean) = (sum2 - sum^2 / n) / (spp^2 n (n - 1)), the sample variance
 * of the iterations' means over n.  Caustic part: ppm_variance.  The two
 * are added as if independent (the hitpoint is one of the PT samples: the
 * covariance is left out).  Needs n >= 2 (else +Inf); the progressive
 * estimate's remaining bias is not in it. */
void compose_variance(struct img *out, const double *pt_sum, const double *pt_sum2, int n,
                      int spp, const struct ppm_state *ppm);


#endif
