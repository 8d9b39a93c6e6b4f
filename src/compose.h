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
 * It runs on the pool in bands of rows; each pixel is computed alone, so
 * the result is the same for any thread count (compose.c).
 *
 * Thread-safety: over caller-owned buffers; one call at a time per output.
 */
#ifndef MCPM_COMPOSE_H
#define MCPM_COMPOSE_H

#include "img.h"
#include "sppm.h"
#include "sched.h"

/* out = pt_sum / pt_samples (if pt_sum) + L_c (if ppm).  Non-finite
 * results are written as 0 (and never occur unless an input is broken). */
void compose_image(struct img *out, const double *pt_sum, double pt_samples,
                   const struct sppm_state *ppm, struct sched *pool);

#endif
