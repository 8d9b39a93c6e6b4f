/* ppm.h -- progressive photon statistics and the gather at hitpoints.
 *
 * What it does: keeps, per pixel region S, the accumulated photon count N,
 * the squared radius R^2 and the unnormalised flux tau (all double), and
 * updates them once per iteration from the photons found around that
 * iteration's hitpoint [paper §2.1 and §3.4; Hachisuka et al.
 * 2008; Hachisuka & Jensen 2009]:
 *
 *   N_{i+1}   = N_i + alpha M                                  (Eq. 1)
 *   R_{i+1}   = R_i sqrt((N_i + alpha M) / (N_i + M))          (Eq. 2)
 *   tau_{i+1} = (tau_i + Phi) (R_{i+1} / R_i)^2                (Eq. 5)
 *   Phi       = sum_j f_r(x, w, w_j) Phi_j  (times the hitpoint weight)  (Eq. 4)
 *   L_c(S)    = tau_i / (N_e(i) pi R_i^2)                      (radiance)
 *
 * where M is the number of photons within R of the hitpoint and N_e(i) the
 * number of photons emitted in all passes so far.  A photon counts only if
 * it arrived on the hitpoint's side of the surface (its flipped normal
 * agrees with the hitpoint's), so light on the back of a thin wall never
 * leaks through [docs/algorithm.md, "Pitfalls"].
 *
 * Initial radius (choice, docs/paper-to-code.md): at the first iteration in
 * which a pixel has a hitpoint, R_0 = k * w(d), with w(d) the pixel
 * footprint (camera_footprint) at the mean distance d to the first diffuse
 * vertex over all of the pixel's samples so far -- each sample's specular
 * chain length, but at most the camera's distance to the far end of the
 * scene's box (pt.c record_dist) -- k = --radius (default 2), clamped to a
 * quarter of the scene's bounding diagonal.
 *
 * Owns: the per-pixel array.  Thread-safety: ppm_gather runs tiles on a
 * pool; each pixel is written by one worker only.
 */
#ifndef MCPM_PPM_H
#define MCPM_PPM_H

#include "camera.h"
#include "kd.h"
#include "photon.h"
#include "pt.h"

struct ppm_pixel {
    double N;      /* accumulated (alpha-weighted) photon count, Eq. 1 */
    double R2;     /* squared radius; 0 until the first hitpoint, Eq. 2 */
    double tau[3]; /* unnormalised flux, Eq. 5 */
};

struct ppm_state {
    int w, h;
    struct ppm_pixel *px;
    double alpha;        /* --alpha, in (0, 1) */
    double radius_scale; /* k of the initial radius */
    double radius_max;   /* clamp of the initial radius */
    double emitted;      /* N_e: photons emitted in all passes */
};

int ppm_init(struct ppm_state *st, int w, int h, double alpha, double radius_scale,
             double radius_max, struct err *e);
void ppm_free(struct ppm_state *st);

/* Eq. 1, 2 and 5 for one pixel: M photons found, total weighted flux phi. */
void ppm_update(struct ppm_pixel *px, double M, const double phi[3], double alpha);

/* L_c = tau / (N_e pi R^2) into out[3] (zero while R or N_e is zero). */
void ppm_radiance(const struct ppm_pixel *px, double emitted, double out[3]);

/* Per-worker gather counters. */
struct ppm_counters {
    uint64_t hitpoints, photons_found;
};

/* Gather the photons of `pm` (indexed by `kd`) at each pixel's hitpoint and
 * apply the updates; adds pm->emitted to st->emitted. */
void ppm_gather(struct ppm_state *st, const struct scene *s, const struct camera *cam,
                const struct pt_hitpoint *hit, const double *hit_dist, const struct photon_map *pm,
                const struct kd *kd, int tile, struct ppm_counters *cnt, struct sched *pool);

#endif
