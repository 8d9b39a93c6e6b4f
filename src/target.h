/* target.h -- render to an error, not to a time (--target-error E,
 * --target-region): the image's estimated relative RMSE after each
 * iteration, the decision to stop at E, and an ETA to E.
 *
 * What it does: reads the image and its variance image (bars.h, the
 * --variance estimators; docs/error-bars.md) over a region (the whole
 * image by default), and computes sqrt(mean |v|) / mean(image) over its
 * pixels and channels, the definition of docs/error-bars.md.  The stop is
 * withheld, and the reason kept, where the estimate is known to be wrong
 * (docs/error-bars.md, "Where the error bar is still wrong"):
 *   - a region under TARGET_MIN_EDGE pixels on a side (tiny images: the
 *     error bars come out too small there), refused for the whole render;
 *   - fewer than TARGET_MIN_ITERATIONS iterations (most pixels' error bars
 *     rest on too few iterations to split a rare path from steady noise);
 *   - a photon pass ran but no photon has been found at any hitpoint yet
 *     (v = 0 where nothing arrived: an error bar kappa cannot lift);
 *   - the pixels marked untrusted hold more than TARGET_UNTRUSTED_SHARE of
 *     the region's variance (PT's rare bright paths: the estimate rests
 *     on single paths);
 *   - from TARGET_MIN_ITERATIONS on, a region whose mean is 0: no light
 *     reached it, its estimate (+Inf) never falls to E, so the CLI ends
 *     or warns (main.c) rather than run forever.
 * While withheld, the ETA is not known (-1), not 0.
 * The estimate is recorded at checkpoints, iterations 1, 2, 4, 8, ...
 * (and the last), which the ETA's fit reads.
 *
 * All of it is one small plain struct (no pointers), so a resumed render
 * can save and restore it whole.  The decision reads only the images and
 * counts, never a clock, so where a render stops is the same for any
 * thread count; the seconds kept beside the checkpoints serve the ETA
 * alone.
 *
 * Owns nothing.  Not thread-safe (the driver calls it between passes).
 */
#ifndef MCPM_TARGET_H
#define MCPM_TARGET_H

#include <stdio.h>

#include "img.h"

#define TARGET_MIN_EDGE 32
#define TARGET_MIN_ITERATIONS 8
#define TARGET_UNTRUSTED_SHARE 0.5
#define TARGET_MAX_CHECKPOINTS 40

enum target_why {
    TARGET_TRUSTED = 0,   /* the estimate may stop the render */
    TARGET_TINY,          /* region under TARGET_MIN_EDGE pixels on a side */
    TARGET_FEW_ITERATIONS,
    TARGET_NO_PHOTONS,    /* photons ran, none found yet */
    TARGET_RARE_PATHS,    /* untrusted pixels hold most of the variance */
    TARGET_DARK           /* the region's mean is 0: no light reached it */
};

enum target_stop { TARGET_RUNNING = 0, TARGET_BY_TARGET, TARGET_BY_TIME, TARGET_BY_ITERATIONS };

/* What the estimate needs besides the images, from the render's counts. */
struct target_evidence {
    int iterations;
    int photons_ran;            /* a photon pass runs in this render */
    double photons_found;       /* over all gathers so far */
};

struct target {
    double error;               /* E; 0: no target (estimates still kept) */
    int x0, y0, x1, y1;         /* the region: x0 <= x < x1, y0 <= y < y1 */
    double estimate;            /* after the last update; +Inf before 2 iterations */
    int iterations;             /* at the last update */
    double seconds;             /* at the last update (the ETA's) */
    double untrusted_share;     /* of the region's variance, in marked pixels */
    int why;                    /* enum target_why: why the last estimate could not stop it */
    int stopped_by;             /* enum target_stop */
    int withheld;               /* iterations whose estimate <= E was not trusted, or dark */
    int withheld_why;           /* enum target_why: the last such reason */
    int nck;
    int ck_iteration[TARGET_MAX_CHECKPOINTS];
    double ck_estimate[TARGET_MAX_CHECKPOINTS], ck_seconds[TARGET_MAX_CHECKPOINTS];
};

/* Set up for a w x h image: E (0 for none) and the region (x1 = 0: the
 * whole image).  Returns -1 and e when the region is empty or leaves the
 * image. */
int target_init(struct target *t, double error, int x0, int y0, int x1, int y1, int w, int h,
                struct err *e);

/* After an iteration: the estimate over the region of image and its
 * variance image (bars_variance's, marks negated), trusted or not, and a
 * checkpoint when the iteration count is a power of two.  Returns 1 when
 * the render should stop here for its target, else 0.  `seconds` is the
 * render's elapsed time, kept for the ETA only. */
int target_update(struct target *t, const struct img *image, const struct img *variance,
                  const struct target_evidence *ev, double seconds);

/* The estimate over a region of image and variance (no state): +Inf where
 * the variance is, or where the region's mean is 0. */
double target_estimate(const struct img *image, const struct img *variance, int x0, int y0,
                       int x1, int y1, double *untrusted_share);

/* Seconds still needed to reach E, from the slope of log estimate on log
 * seconds fitted over the checkpoints from TARGET_MIN_ITERATIONS on and
 * the last estimate: 0 once a trusted estimate is at most E, -1 when it
 * cannot be said (too few points, a slope that does not fall, the stop
 * withheld, a region too small to stop on). */
double target_eta(const struct target *t);

/* The ETA for the progress line, into buf: `ETA 1.5s`, `ETA ?`, or
 * `ETA ? (withheld: REASON)` where the stop is withheld. */
void target_eta_text(const struct target *t, char *buf, size_t n);

/* Record the reason the render ended (the time or iteration cap), unless
 * it stopped by its target; the last estimate becomes a checkpoint. */
void target_finish(struct target *t, enum target_stop why);
/* Undo target_finish by --time or --iterations, for a render resumed from
 * a checkpoint written after it (render_ckpt.c): running again, without
 * the estimate it recorded at the stop, as if never stopped. */
void target_resume(struct target *t);

/* Words for the stats and messages. */
const char *target_why_text(enum target_why w);
const char *target_stop_name(enum target_stop s);

/* The checkpoints as `ITERATION:ESTIMATE` pairs, space separated, %.6g. */
void target_write_checkpoints(const struct target *t, FILE *f);

#endif
