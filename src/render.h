/* render.h -- the progressive driver: one short function per phase of an
 * iteration [paper §3 and §4; docs/algorithm.md, "One iteration of the
 * hybrid"].
 *
 *   render_iterate():
 *     phase_balance()  (--balance auto) the photon budget of the passes to come
 *     phase_pt()       PT pass, filtered by the path classifier, records hitpoints
 *     phase_photons()  photon pass, filtered on the fly (skipped when the scene
 *                      has no path the photons are for)
 *     phase_gather()   kd-tree build, gather at hitpoints, Eq. 1, 2, 5
 *     render_compose() image = PT mean + caustic estimate (and the AOVs)
 *     phase_target()   (--target-error) the estimated error, and whether E is reached
 *
 * Three algorithms share the machinery:
 *   RENDER_HYBRID  PT keeps `noncaustic`, photons store `photon_caustic`
 *   RENDER_PT      PT keeps --pt-paths (default `all`), no photons
 *   RENDER_SPPM    PT keeps `S1` = E S* L, photons store `photon_all` (every
 *                  diffuse vertex) [Hachisuka & Jensen 2009]
 *
 * Before the first iteration render_init asks analyse.h what the scene
 * calls for (the passes, the probes' warnings, the pilot photon pass), so
 * that only those passes run; `an.passes` says which and `an.why` why.
 *
 * Owns: every buffer of the render (render_free).  Not thread-safe; it runs
 * its passes on its own sched pool.
 */
#ifndef MCPM_RENDER_H
#define MCPM_RENDER_H

#include "analyse.h"
#include "balance.h"
#include "bars.h"
#include "compose.h"
#include "io.h"
#include "kd.h"
#include "photon.h"
#include "sppm.h"
#include "pt.h"
#include "stats.h"
#include "target.h"

enum render_algo { RENDER_HYBRID = 0, RENDER_PT = 1, RENDER_SPPM = 2 };

struct render_opts {
    enum render_algo algo;
    int spp;                  /* eye samples per pixel per iteration */
    uint64_t seed;
    int threads;              /* >= 1 */
    int tile;                 /* tile edge in pixels */
    const char *pt_paths;     /* --pt-paths; NULL = the algorithm's default */
    int naov;
    const char *aov_expr[PT_MAX_AOV];
    long photons_deposit, photons_emit;
    double alpha;             /* Eq. 1/2 */
    double radius_scale;      /* initial radius in pixel footprints */
    int max_depth, rr_depth;
    int variance;             /* keep the error-bar sums: r->variance (--variance) */
    int photon_aim;           /* hybrid: aim photons at specular targets (aim.h; default 1) */
    int fresnel_split;        /* eye paths take both lobes of their first this many glass
                                 vertices (path_split; 0 .. PT_SPLIT_MAX, default 1) */
    long pilot_photons;       /* photons the pilot pass may trace (default 500,000) */
    int radius_global;        /* --radius-schedule global: passes independent (sppm.h) */
    int first_iteration;      /* the first iteration rendered: a slice's A (default 0) */
    double target_error;      /* --target-error E: target.h (0: none) */
    int target_region[4];     /* x0, y0, x1, y1; all 0: the whole image */
    int balance;              /* --balance auto: balance.h (0: the fixed budget) */
};

/* Fill `o` with the defaults (documented in --help and README). */
void render_opts_default(struct render_opts *o);

/* The render: the scene's acceleration structures, the three passes set
 * up once in render_init (each a struct of inputs and output pointers,
 * run by pt_run, photon_run and sppm_run), their buffers and the image. */
struct render {
    const struct scene *scene;
    struct render_opts opt;
    struct analyse_result an;
    struct bvh *bvh;
    struct light_set lights;
    struct aim aim;           /* the hybrid's photon aiming (aim.on = 0: off) */
    struct camera cam;
    struct radius_rule radius;
    struct sched *pool;
    int w, h;
    /* classifier automata */
    struct pathexpr keep, aov[PT_MAX_AOV], ends_direct, ends_indirect, store;
    int aov_photons[PT_MAX_AOV]; /* the AOV contains the photon subspace */
    /* the passes */
    struct pt_pass pt;
    struct photon_pass photons;
    struct sppm_pass gather;
    /* their buffers */
    double *sum, *aov_sum[PT_MAX_AOV];
    struct pt_hitpoint *hit;
    double *r0_dist;      /* 2 per pixel: R_0's equivalent distance and count (radius.h) */
    unsigned char *r0_fallback; /* global schedule: r0_dist from this pass's eye sample */
    struct pt_counters *pt_cnt;
    struct photon_map pm;
    struct sppm_state ppm;
    struct sppm_counters *sppm_cnt;
    /* output */
    struct img image, aov_image[PT_MAX_AOV];
    struct bars bars;         /* the error bars' sums (bars_on) */
    struct img variance;      /* per-pixel variance of image (opt.variance; negated
                                 where not to be trusted: bars_variance) */
    struct stats_counters counters;
    uint64_t scene_hash;      /* a merge's (no scene): its slices' ckpt_scene_hash */
    int bars_on;              /* the error bars' sums are kept (variance, target, balance) */
    struct target target;     /* the estimate and the stop at E (target.h) */
    struct balance bal;       /* --balance auto's state between iterations (balance.h) */
};

/* Analyse the scene for algorithm `algo` (analyse_scene; no allocation). */
void render_analyse(const struct scene *s, enum render_algo algo, struct analyse_result *an);

int render_init(struct render *r, const struct scene *s, const struct render_opts *o,
                struct err *e);
/* One iteration, number opt.first_iteration + st.iterations; afterwards
 * r->image (and r->aov_image[]) hold the current estimate, and with a
 * target, r->target its estimated error (r->target.stopped_by ==
 * TARGET_BY_TARGET: E is reached). */
int render_iterate(struct render *r, struct err *e);
/* Compose r->image, the AOVs and the variance from the sums (as the end
 * of render_iterate does). */
void render_compose(struct render *r);

/* The checkpoint (render_ckpt.c, ckpt.h): the options text a checkpoint
 * of this render carries, the whole progressive state to `path`, and back
 * (after render_init with the same scene and options; refused with a
 * message naming the difference otherwise). */
void render_ckpt_opts(const struct render *r, char *out, size_t n);
int render_checkpoint(const struct render *r, const char *path, struct err *e);
int render_resume(struct render *r, const char *path, struct err *e);

/* The merge of slices (tools/user/merge.c): a render with no scene whose sums
 * are those of the slices at paths[0..n), in order of their first
 * iteration, refused on gaps, overlaps, other scenes or other options.
 * r->image etc. hold the composed union (render_checkpoint writes it as
 * one slice); render_free frees it. */
int render_merge(struct render *r, const char *const *paths, int n, int threads,
                 struct err *e);
void render_free(struct render *r);

/* Write the stats (stats.h: the key table is src/stats.c) as `key=value`
 * lines to path (atomically, io.h). */
int render_write_stats(const struct render *r, const char *path, double seconds_total,
                       struct err *e);
/* The same into an output opened with io_out_open, closed but not
 * committed (so main can commit all outputs together); on failure o is
 * aborted. */
int render_write_stats_to(const struct render *r, struct io_out *o, double seconds_total,
                          struct err *e);

/* The image's estimated relative RMSE: sqrt(mean variance) / mean(image)
 * over all pixels and channels (opt.variance; else -1). */
double render_rel_rmse_estimate(const struct render *r);

/* Name of an algorithm ("hybrid", "pt", "sppm"). */
const char *render_algo_name(enum render_algo a);

#endif
