/* sppm.h -- progressive photon statistics and the gather at hitpoints.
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
 * Initial radius: at the first iteration in which a pixel has a hitpoint,
 * R_0 = radius_initial() (radius.h, the whole rule).
 *
 * The global schedule (--radius-schedule global; probabilistic PPM
 * [Knaus & Zwicker 2011]) carries nothing from one pass to the next: pass i
 * (1-based) gathers within
 *
 *   R_i^2 = R_0^2 prod_{k=1}^{i-1} (k + alpha) / (k + 1)
 *
 * with R_0 from that pass's own hitpoint distances, and adds Phi_i / R_i^2
 * to tau, keeping R^2 = 1, so L_c = tau / (N_e pi) is the mean of the
 * passes' own estimates Phi_i / (n_i pi R_i^2) weighted by n_i / N_e --
 * the same weighting Eq. 5 gives the progressive estimate (tau_i / R_i^2
 * = sum_j Phi_j / R_j^2).  Passes are then independent, so any set of
 * them can run on another machine and be summed (docs/farm.md).
 *
 * Owns: the per-pixel array, the kd-tree over the photons of the current
 * pass, the copy of their positions it indexes and a copy of the photons in
 * the tree's slot order, which the gather reads (sppm_free).  Only the
 * counters and the per-pixel statistics are read by others.
 * Thread-safety: sppm_run builds the tree on the pool (kd_build_pool: the
 * same tree for any thread count), then runs tiles on it; each pixel is
 * written by one worker only.
 */
#ifndef MCPM_SPPM_H
#define MCPM_SPPM_H

#include "camera.h"
#include "kd.h"
#include "photon.h"
#include "pt.h"
#include "radius.h"

struct sppm_pixel {
    double N;      /* accumulated (alpha-weighted) photon count, Eq. 1 */
    double R2;     /* squared radius; 0 until the first hitpoint, Eq. 2 */
    double tau[3]; /* unnormalised flux, Eq. 5 */
};

struct sppm_state {
    int w, h;
    struct sppm_pixel *px;
    double emitted; /* N_e: photons emitted in all passes gathered so far */
    struct kd kd;   /* over pos[0 .. n) of the last pass's photons */
    vec3 *pos;
    struct photon *tph; /* tph[s] = the photon in kd slot s */
    long pos_cap;
    double seconds_kd_build; /* wall time of sppm_run's copies and kd build */
};

int sppm_init(struct sppm_state *sppm, int w, int h, struct err *e);
void sppm_free(struct sppm_state *sppm);

/* Eq. 1, 2 and 5 for one pixel: M photons found, total weighted flux phi. */
void sppm_update(struct sppm_pixel *px, double M, const double phi[3], double alpha);

/* The global schedule's update of a pixel that gathered M photons of flux
 * phi within R2 this pass: N += M, tau += phi / R2, R^2 = 1. */
void sppm_update_global(struct sppm_pixel *px, double M, const double phi[3], double R2);

/* prod_{k=1}^{i-1} (k + alpha) / (k + 1) for 0-based iteration
 * `iteration` = i - 1: R_i^2 / R_0^2 of the global schedule. */
double sppm_global_shrink(int iteration, double alpha);

/* L_c = tau / (N_e pi R^2) into out[3] (zero while R or N_e is zero). */
void sppm_radiance(const struct sppm_pixel *px, double emitted, double out[3]);

/* Per-worker gather counters. */
struct sppm_counters {
    uint64_t hitpoints, photons_found;
};

/* The error bars' hook (--variance; render sets it to bars_add_photons):
 * called once per pixel per pass, by the worker that gathers the pixel,
 * with its flux phi[3] (Eq. 4), phi2[3] the sum of the squares of the
 * photons' own terms of that sum (the photon noise of phi, bars.h), the
 * pass's photons emitted and R^2 before Eq. 2 updates it. */
struct sppm_bars_hook {
    void (*add)(void *ctx, size_t pix, const double phi[3], const double phi2[3], double emitted,
                double R2);
    void *ctx;
};

/* The gather, set up once per render and only read by sppm_run. */
struct sppm_pass {
    /* inputs (not owned) */
    const struct scene *scene;
    const struct pt_hitpoint *hit;    /* w*h: this iteration's hitpoints (pt.h) */
    const double *r0_dist;           /* w*h*2: R_0's distance and count (radius.h) */
    const struct radius_rule *radius; /* R_0 */
    const struct photon_map *pm;      /* this iteration's photons */
    double alpha;                     /* --alpha, in (0, 1): Eq. 1, 2 */
    int tile;                         /* tile edge in pixels */
    int global;                       /* the global radius schedule (above) */
    double shrink;                    /* global: this pass's sppm_global_shrink */
    /* outputs (owned by the caller) */
    struct sppm_state *sppm;
    struct sppm_counters *counters;    /* one per worker */
    struct sppm_bars_hook bars;        /* the error bars' hook, or add = NULL */
};

/* Index pm's photons in the kd-tree, gather them at each pixel's hitpoint
 * and apply Eq. 1, 2, 5; adds pm->emitted to N_e. */
int sppm_run(const struct sppm_pass *gp, struct sched *pool, struct err *e);

/* Bytes held: the per-pixel array, the kd-tree and the positions. */
size_t sppm_memory_bytes(const struct sppm_state *sppm);

/* Add the `n` per-worker counters to *total and zero them. */
void sppm_counters_collect(struct sppm_counters *total, struct sppm_counters *worker, int n);

#endif
