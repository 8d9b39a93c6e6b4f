/* stats.h -- the --stats file: `key=value` lines, one table row per key.
 *
 * The keys carry the paper's Table 1 (caustic contributions excluded from
 * PT, photons deposited and emitted) and Table 2 (seconds per stage) [paper
 * §4], the rays traced, the scene analysis (analyse.h) and the options that
 * shape the estimate.  src/stats.c holds the key table (`stats_rows`): its
 * order is the file's order, and docs name the keys from it.
 *
 * The writer reads only a plain `struct stats_input` of pointers and
 * values, filled by its caller (render.c `fill_stats_input()`), never the
 * render itself, so it sits below the driver.
 *
 * Owns nothing.  Thread-safe: it reads its input and writes one stream.
 */
#ifndef MCPM_STATS_H
#define MCPM_STATS_H

#include <stdio.h>

#include "analyse.h"
#include "balance.h"
#include "materials.h"
#include "sppm.h"
#include "pt.h"
#include "target.h"

/* The render's running totals (the driver adds into them each iteration). */
struct stats_counters {
    int iterations;
    double samples[PT_REPLICATES]; /* eye samples per pixel in the sums, per replicate
                                      (pt.h; the image divides by their total) */
    double seconds_pt, seconds_photon_trace, seconds_gather, seconds_reconstruct;
    struct pt_counters pt;        /* the PT passes' totals */
    struct sppm_counters gather;   /* the gathers' totals */
    uint64_t rays_photon, photons_nonfinite;
    uint64_t rays_photon_kept;    /* the photons' before each pass's cut (photon.h) */
    double photons_emitted;       /* N_e (the gather's count, sppm.h) */
    double photons_deposited;     /* stored, over all passes */
    size_t memory_bytes, memory_peak_bytes;
};

/* What the stats file reports, borrowed from the caller. */
struct stats_input {
    const char *algo;                     /* "hybrid", "pt", "sppm" */
    const struct analyse_result *an;      /* passes, probes, pilot */
    const struct stats_counters *counters; /* the totals */
    int aim_on, aim_targets, aim_lights;  /* photon aiming (aim.h) */
    int width, height, spp, threads;
    unsigned long long seed;
    double seconds_total;                 /* the caller's wall time */
    double seconds_kd_build;              /* part of seconds.gather (sppm.h) */
    long photons_deposit, photons_emit;   /* the photon budgets */
    double alpha, radius_scale;
    int max_depth, rr_depth;
    int variance;                         /* 1: write the variance.* keys */
    double rel_rmse_estimate;             /* variance only */
    long untrusted_pixels;                /* variance only */
    double rss_peak_bytes;                /* 0: the OS cannot say */
    const struct target *target;          /* --target-error: the error.* keys, else NULL */
    const struct balance *balance;        /* --balance auto: the balance.* keys, else NULL */
    struct materials_counts materials;    /* the material table (materials.h) */
};

/* Write every key of the table as a `key=value` line to f, in the table's
 * order.  Returns 0, or -1 if the stream has an error (ferror). */
int stats_write(const struct stats_input *in, FILE *f);

/* The table's keys: the i-th key for 0 <= i < stats_nrows(), else NULL
 * (for tests and the docs). */
int stats_nrows(void);
const char *stats_row_key(int i);

#endif
