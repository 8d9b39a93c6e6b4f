/* pt.h -- the path-tracing pass: eye paths with next-event estimation and
 * MIS, every contribution filtered by path-expression automata.
 *
 * What it does: for every pixel of the image, traces `spp` eye paths
 * (stratified sub-pixel positions, camera.h), and at each vertex asks the
 * classifier (pathexpr.h) which letter it is.  Each contribution -- the
 * emission found when a path hits a light, and the NEE sample at a diffuse
 * vertex -- completes one eye-first string `E ... L`; it is added to the
 * main image only if the `keep` automaton accepts that string, and to each
 * AOV whose automaton accepts it [paper §3.1-3.2; docs/algorithm.md,
 * "Who evaluates what"].  With MIS [Veach & Guibas 1995, power heuristic] the
 * NEE and BSDF halves at one vertex complete the same string, so they are
 * kept or dropped together and the kept subspace stays unbiased.  Filtering
 * never changes a sampling decision: two runs with complementary filters
 * and the same seed sum to the unfiltered run.
 *
 * Fresnel splitting (fresnel_split; not the paper): at the first
 * fresnel_split glass vertices of its E S* chain a path takes both the
 * reflection and the refraction, each weighted by its Fresnel factor
 * (path_split), instead of choosing one; the other lobe is traced after
 * the path, with its own numbers and the splits its chain has left, and
 * records neither the hitpoint nor a distance.  A glass object's
 * reflection of a light is then no longer a pixel that is bright a few
 * per cent of the time; with 2, neither is a light seen through a glass
 * object, whose second surface chooses no more [docs/algorithm.md, "Who
 * evaluates what"].  A sample is at most 2^fresnel_split paths
 * (PT_SPLIT_MAX).
 *
 * It also records, per pixel, the first diffuse vertex of one of the pixel's
 * samples, drawn uniformly per iteration (the SPPM hitpoint, with the
 * throughput of the specular chain before it; the draw keeps the hitpoints
 * uniform over the pixel for every spp) and,
 * for all samples, the equivalent distance to the first diffuse vertex,
 * from the ray differentials of the specular chain before it (diff.h; for
 * the initial photon radius, radius.h) [paper §3.3].
 *
 * Determinism: sample k of pixel p in iteration i uses
 * rng_make(seed, RNG_STREAM_EYE, i, p * spp + k) only (spp: iteration i's,
 * and k < spp, so the key is unique per (i, p, k); a split's other lobe
 * a key made from that one's, RNG_STREAM_SPLIT); the hitpoint's
 * sample is drawn from rng_make(seed, RNG_STREAM_HITPOINT, i, p).  Each tile is written
 * by one worker; counters are per worker and summed in worker order.
 */
#ifndef MCPM_PT_H
#define MCPM_PT_H

#include "bvh.h"
#include "camera.h"
#include "light.h"
#include "pathexpr.h"
#include "radius.h"
#include "sched.h"

#define PT_MAX_AOV 16
#define PT_SPLIT_MAX 4 /* fresnel_split at most: 16 paths a sample */

/* The sub-pixel positions of the iterations come from PT_REPLICATES
 * independently scrambled copies of the (0,2)-sequence, used in turn:
 * sample k of iteration i takes point seq[r] + k of copy r = i %
 * PT_REPLICATES, where seq[r] counts the samples that copy has given the
 * iterations before (pt_pass.seq, kept by the caller).  Each copy is
 * thus walked without gaps or repeats whatever spp each iteration takes
 * (--balance auto changes it between iterations: balance.h); with one
 * spp throughout, seq[r] = (i / PT_REPLICATES) * spp.  One copy would stratify better across iterations,
 * but its iterations would be negatively correlated and no error bar
 * could be computed from the image's own samples; independent copies
 * (the replicates of randomised quasi-Monte Carlo [L'Ecuyer & Lemieux
 * 2002]) give bars_variance (bars.h) an unbiased estimate.  Two copies
 * cost a few per cent of variance, four much more (docs/error-bars.md,
 * "2. Two independent replicates, v_rep"). */
#define PT_REPLICATES 2

/* The eye vertex the photon gather needs (one per pixel per iteration). */
struct pt_hitpoint {
    vec3 p;      /* position */
    vec3 n;      /* unit geometric normal, flipped to the side of wo */
    vec3 ns;     /* unit shading normal on n's side (= n on a flat surface) */
    vec3 wo;     /* unit direction back along the eye path */
    vec3 weight; /* throughput of E S* up to (excluding) this vertex */
    int mat;     /* material index (diffuse) */
    int valid;   /* 0: this iteration's hitpoint sample found no diffuse vertex */
};

/* Per-worker counters, summed after the pass. */
struct pt_counters {
    uint64_t rays_primary, rays_bounce, rays_shadow;
    uint64_t contributions, nonfinite;
    uint64_t excluded_direct_caustic;   /* dropped strings ending D S+ L   */
    uint64_t excluded_indirect_caustic; /* dropped strings ending D S+ D L */
    uint64_t imprecise; /* bounce and shadow segments too short for their ends'
                           precision (path_imprecise) */
};

/* Should the render warn that `real` could not locate its hits well
 * enough for the distances between them?  When more than 1/1024 of the
 * bounce and shadow segments are imprecise: a few near the corners of
 * ordinary scenes change nothing one can see.  Returns 1 and, if msg is
 * not NULL, the warning (which names REAL=double) in msg[0..n). */
int pt_imprecise_warning(const struct pt_counters *c, char *msg, size_t n);

/* The error bars' hook (--variance; render sets it to bars_add_pt): called
 * once per pixel per iteration, by the worker that traced the pixel, with
 * the pixel's own sum d[3] of the iteration's kept contributions and the
 * spp samples it sums (the error bars weight each iteration by them). */
struct pt_bars_hook {
    void (*add)(void *ctx, int iteration, int spp, size_t pix, const double d[3]);
    void *ctx;
};

struct pt_pass {
    /* inputs (not owned) */
    const struct scene *scene;
    const struct bvh *bvh;
    const struct light_set *lights;
    const struct camera *cam;
    const struct pathexpr *keep;               /* main-image filter (eye-first) */
    const struct pathexpr *aov[PT_MAX_AOV];    /* AOV filters */
    int naov;
    const struct pathexpr *ends_direct;        /* E(S|D)*DS+L  (Table 1 counter) */
    const struct pathexpr *ends_indirect;      /* E(S|D)*DS+DL (Table 1 counter) */
    uint64_t seed;
    int spp;                     /* this iteration's eye samples per pixel */
    uint64_t seq[PT_REPLICATES]; /* samples each replicate took before it (above) */
    int fresnel_split; /* split each eye path at its first this many glass vertices of E S* (path_split) */
    int max_depth; /* safety cap on vertices (Russian roulette ends paths first) */
    int rr_depth;  /* Russian roulette from this depth on */
    int tile;      /* tile edge in pixels */
    const struct radius_rule *radius; /* R_0's distance per pixel (radius.h) */
    /* outputs (owned by the caller, w*h entries; NULL = not wanted) */
    double *sum;                /* 3 per pixel: sum of kept contributions */
    double *aov_sum[PT_MAX_AOV];
    struct pt_hitpoint *hit;    /* the hitpoint sample's first diffuse vertex */
    double *r0_dist;           /* 2 per pixel: distance to E S* D and count (radius.h) */
    unsigned char *r0_fallback; /* global schedule: the pixels whose r0_dist is this
                                   pass's eye sample's (render resets them), or NULL */
    int r0_iteration;           /* the iteration that takes R_0's own samples */
    struct pt_counters *counters; /* one per worker */
    struct pt_bars_hook bars;     /* the error bars' hook, or add = NULL */
};

/* Run the PT pass of iteration `iteration` (0-based) over the whole image
 * on the pool, spp samples a pixel from points seq[] on (the caller sets
 * both before each pass).  Adds into sum and aov_sum, overwrites hit[], fills in
 * r0_dist[] (R_0's samples at iteration r0_iteration) and adds into the counters.  The pass is set up once per render and
 * only read here. */
void pt_run(const struct pt_pass *pp, int iteration, struct sched *pool);

/* Add the `n` per-worker counters to *total and zero them (in worker
 * order: the totals are exact integers for any thread count). */
void pt_counters_collect(struct pt_counters *total, struct pt_counters *worker, int n);

/* MIS weight of a sample drawn with pdf pa against a technique with pdf pb:
 * the power heuristic pa^2 / (pa^2 + pb^2) [Veach & Guibas 1995], finite
 * for every pdf (0 when pa is 0 or NaN, 1 when pb is 0). */
real pt_mis_power(real pa, real pb);

/* The point of the (0,2)-sequence's copy iteration % PT_REPLICATES that
 * sample k of the iteration takes: seq[copy] + k (above). */
uint64_t pt_sample_index(const struct pt_pass *pp, int iteration, int k);

/* Trace the `spp` samples of one pixel (exposed for tests and tools). */
void pt_pixel(const struct pt_pass *pp, int iteration, int x, int y, struct pt_counters *c);

#endif
