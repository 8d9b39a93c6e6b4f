/* photon.h -- the photon pass: trace photons from the lights, filter them
 * on the fly with a light-first path automaton, store the kept ones.
 *
 * What it does: emits photons (light.h: power-proportional light choice,
 * cosine emission from area lights, uniform from point lights), scatters
 * them by BSDF sampling with Russian roulette (flux mode: no eta^2 factor,
 * bsdf.h), and at every diffuse vertex appends `D` to the photon's
 * light-first string: the photon is *stored* there when the automaton
 * accepts the string (hybrid: L D? S+ D+ (S|D)*, the caustic photons;
 * SPPM: L (S|D)* D, every diffuse vertex) and the photon is *terminated*
 * as soon as the automaton says no continuation can match [paper §3.3;
 * docs/algorithm.md, "Photon pass"].
 *
 * Budget [docs/algorithm.md, "Determinism under a budget"]: photons are
 * numbered 0, 1, 2, ... within a pass; photon q uses rng_make(seed,
 * RNG_STREAM_PHOTON, iteration, q) only.  They are traced in fixed-size
 * batches, some batches per round, in parallel; after each
 * round the deposits are scanned in photon order and the pass stops at the
 * photon whose deposit reaches `deposit_max`, or at photon `emit_max`.
 * Everything after that photon is discarded, so the stored set and the
 * emitted count are the same for every thread count; the rays and the
 * photons traced (pm->rays, pm->traced) count all the work, discarded or
 * not, and so depend on the round sizes; pm->rays_kept counts the rays of
 * the batches before the cut (and the cut batch's in proportion to the
 * photons it kept), which do not.
 *
 * The tracer is a loop over path_next() and path_scatter() (path.h), the
 * same two calls the path tracer makes; photons scatter in BSDF_IMPORTANCE
 * mode.
 *
 * Owns: the photon array and per-batch scratch (reused every pass, so
 * memory does not grow with iterations).  Not thread-safe itself; it runs
 * its batches on a sched pool.
 */
#ifndef MCPM_PHOTON_H
#define MCPM_PHOTON_H

#include "aim.h"
#include "bvh.h"
#include "light.h"
#include "pathexpr.h"
#include "sched.h"

struct photon {
    vec3 pos;
    vec3 wi;   /* unit direction back toward where the photon came from */
    vec3 n;    /* unit geometric normal, flipped to the side it arrived on */
    vec3 flux; /* Phi_j, not yet divided by the number of photons emitted; on a
                  smooth surface times bsdf_shading_ratio (bsdf.h) */
};

struct photon_batch; /* per-batch scratch, private to photon.c */

struct photon_map {
    struct photon *ph;
    long n, cap;
    long emitted;       /* photons emitted in the last pass (counts rejected ones) */
    uint64_t rays;      /* rays traced in the last pass, including discarded work */
    uint64_t rays_kept; /* ... of the batches before the cut, and the cut batch's in
                           proportion to its photons kept: the same for any thread
                           count (the cost --balance auto counts) */
    long traced;        /* photons traced in the last pass, past the cut included */
    uint64_t nonfinite; /* photons dropped for a non-finite flux */
    struct photon_batch *batch;
    int nbatch;
};

void photon_map_init(struct photon_map *pm);
void photon_map_free(struct photon_map *pm);

/* The photon pass, set up once per render and only read by photon_run. */
struct photon_pass {
    /* inputs (not owned) */
    const struct scene *scene;
    const struct bvh *bvh;
    const struct light_set *lights;
    const struct pathexpr *store; /* light-first store/terminate filter */
    const struct aim *aim;        /* photons aimed at specular targets (aim.h); NULL:
                                     each light's own emission (light_emit) */
    uint64_t seed;
    long deposit_max; /* stop after this many stored photons (--photons-deposit) */
    long emit_max;    /* ... or this many emitted (--photons-emit) */
    int max_depth;    /* safety cap on bounces */
    int rr_depth;     /* Russian roulette from this bounce on */
    /* output (owned by the caller) */
    struct photon_map *pm;
};

/* Fill the inputs every photon pass shares (the render's and the pilot's)
 * and zero the rest: the caller sets store, deposit_max, emit_max, pm. */
void photon_pass_init(struct photon_pass *pp, const struct scene *s, const struct bvh *b,
                      const struct light_set *ls, const struct aim *aim, uint64_t seed,
                      int max_depth, int rr_depth);

/* The photon pass of iteration `iteration` (-1 and below: numbers no
 * render pass uses): replaces pm's photons. */
int photon_run(const struct photon_pass *pp, int iteration, struct sched *pool, struct err *e);

/* Trace photon q of iteration `iteration` alone [paper §3.3]: calls
 * fn(ctx, &photon) for each stored photon; returns the number stored and
 * adds the rays traced to *rays.  (pp->pm is not used.) */
int photon_trace_one(const struct photon_pass *pp, int iteration, long q,
                     void (*fn)(void *ctx, const struct photon *p), void *ctx, uint64_t *rays);

size_t photon_memory_bytes(const struct photon_map *pm);

#endif
