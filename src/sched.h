/* sched.h -- a persistent worker pool, dynamic job distribution, image tiles.
 *
 * What it does: sched_create() starts nthreads - 1 worker threads once; each
 * sched_for() then hands the jobs 0..njobs-1 out in chunks taken under one
 * mutex (guided scheduling: a chunk is a shrinking share of what is left, at
 * least one job), with the calling thread working as worker 0, and returns
 * when every job has finished.  Idle workers sleep on a condition variable;
 * nothing spins.  Which worker runs which job varies from run to run, so a
 * job must write only what it owns (its tile, its slot) -- then results are
 * identical for any thread count [docs/design.md, "Determinism"; the tile
 * queue idea follows c-ray, tile.c].
 *
 * The threads come from sys.h (the OS seam).  Single-threaded build: with
 * -DMCPM_NO_THREADS no thread function is referenced and sched_for()
 * simply runs the jobs in order on the caller; the pool then has exactly
 * one worker whatever nthreads was asked for.
 *
 * Owns: its threads and their synchronisation objects (sched_destroy joins
 * them).  Thread-safety: one thread drives a pool; sched_for() must not be
 * called concurrently on the same pool nor from inside a job.  The job
 * function is called concurrently from different workers.
 */
#ifndef MCPM_SCHED_H
#define MCPM_SCHED_H

#include "err.h"

/* Largest pool sched_create accepts. */
#define SCHED_MAX_THREADS 256

struct sched; /* opaque */

/* Start a pool of nthreads workers (1 <= nthreads <= SCHED_MAX_THREADS), the
 * caller being one of them.  Returns 0, or -1 with e filled (bad count,
 * out of memory, thread creation failed -- nothing is left running). */
int sched_create(struct sched **out, int nthreads, struct err *e);
/* Stop and join the workers and free the pool; NULL is a no-op. */
void sched_destroy(struct sched *s);
/* The number of workers: worker indices passed to jobs are 0..n-1.  Always
 * 1 in the single-threaded build. */
int sched_nthreads(const struct sched *s);

/* Run fn(ctx, job, worker) once for each job in 0..njobs-1 (njobs <= 0: no
 * call), spread dynamically over the workers; returns when all are done.
 * Jobs must be independent of each other. */
typedef void (*sched_job_fn)(void *ctx, int job, int worker);
void sched_for(struct sched *s, int njobs, sched_job_fn fn, void *ctx);

/* Number of online CPUs (sys_cpu_count), at least 1, at most
 * SCHED_MAX_THREADS; 1 in the single-threaded build. */
int sched_cpu_count(void);

/* Seconds for timings (sys_seconds: monotonic wall time on POSIX,
 * clock() under PLATFORM=iso). */
double sched_seconds(void);

/* Image tiles: a w x h image cut into tile x tile squares (the last column
 * and row clipped), numbered in scanline order.  A rectangle covers pixels
 * x0 <= x < x1, y0 <= y < y1.  sched_tile_count returns 0 and
 * sched_tile_rect an empty rectangle {0,0,0,0} for non-positive sizes or
 * an index out of range. */
struct sched_tile {
    int x0, y0, x1, y1;
};
int sched_tile_count(int w, int h, int tile);
struct sched_tile sched_tile_rect(int w, int h, int tile, int index);

#endif
