/* sched.c -- see sched.h.
 *
 * State: one mutex `mu` guards the batch (fn, ctx, njobs, next, done) and
 * `quit`.  Invariant between batches: next == njobs == 0, so the workers'
 * wait predicate "next >= njobs" holds and they sleep on `wake`.  sched_for
 * publishes a batch and broadcasts `wake`; every participant (the caller as
 * worker 0 included) repeatedly takes a chunk [lo, hi) under the lock, runs
 * it unlocked, and adds hi - lo to `done` under the lock; whoever brings
 * `done` to njobs signals `idle`, on which the caller waits.  fn and ctx are
 * read under the same lock as the chunk they belong to, so a late worker
 * can never run a job of a finished batch with the wrong context.
 *
 * The threads, locks and conditions are sys.c's (the OS seam); with
 * MCPM_NO_THREADS everything below the #if vanishes and no thread symbol
 * is referenced.
 */
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "port.h"
#include "sched.h"
#include "sys.h"

#if MCPM_HAVE_THREADS
struct sched_worker {
    struct sched *pool;
    int index; /* 1..nthreads-1; the caller is worker 0 */
    struct sys_thread *thread;
};
#endif

struct sched {
    int nthreads;
#if MCPM_HAVE_THREADS
    int pooled; /* threads and sync objects exist (nthreads > 1) */
    struct sched_worker *workers; /* [nthreads]; [0] unused */
    struct sys_mutex *mu;
    struct sys_cond *wake; /* workers: a batch was published, or quit */
    struct sys_cond *idle; /* caller: the batch is complete */
    int quit;
    sched_job_fn fn;
    void *ctx;
    int njobs, next, done;
#endif
};

#if MCPM_HAVE_THREADS

/* Take the next chunk [*lo, *hi) (mu held).  Guided scheduling: a chunk is
 * half a fair share of the jobs left, at least one, so early chunks amortise
 * the lock and the last ones balance the load. */
static int sched_grab(struct sched *s, int *lo, int *hi)
{
    int left = s->njobs - s->next, k;
    if (left <= 0)
        return 0;
    k = left / (2 * s->nthreads);
    if (k < 1)
        k = 1;
    *lo = s->next;
    *hi = s->next + k;
    s->next = *hi;
    return 1;
}

/* Work on the current batch until no chunk is left (enters and leaves with
 * mu held). */
static void sched_work(struct sched *s, int worker)
{
    int lo, hi, j;
    while (sched_grab(s, &lo, &hi)) {
        sched_job_fn fn = s->fn;
        void *ctx = s->ctx;
        sys_mutex_unlock(s->mu);
        for (j = lo; j < hi; j++)
            fn(ctx, j, worker);
        sys_mutex_lock(s->mu);
        s->done += hi - lo;
        if (s->done == s->njobs)
            sys_cond_signal(s->idle);
    }
}

static void *sched_worker_main(void *arg)
{
    struct sched_worker *w = arg;
    struct sched *s = w->pool;
    sys_mutex_lock(s->mu);
    for (;;) {
        while (!s->quit && s->next >= s->njobs)
            sys_cond_wait(s->wake, s->mu);
        if (s->quit)
            break;
        sched_work(s, w->index);
    }
    sys_mutex_unlock(s->mu);
    return NULL;
}

/* Ask workers 1..nstarted-1 to quit and join them. */
static void sched_join(struct sched *s, int nstarted)
{
    int i;
    sys_mutex_lock(s->mu);
    s->quit = 1;
    sys_cond_broadcast(s->wake);
    sys_mutex_unlock(s->mu);
    for (i = 1; i < nstarted; i++)
        sys_thread_join(s->workers[i].thread);
}

/* Free the sync objects (NULL ones too) and the worker table. */
static void sched_free_sync(struct sched *s)
{
    sys_cond_free(s->idle);
    sys_cond_free(s->wake);
    sys_mutex_free(s->mu);
    free(s->workers);
}

/* Create the sync objects and threads 1..nthreads-1; on failure undo all. */
static int sched_start(struct sched *s, struct err *e)
{
    int i, rc;
    s->workers = calloc((size_t)s->nthreads, sizeof *s->workers);
    if (!s->workers)
        return err_oom(e, NULL, 0, "the worker pool", (size_t)s->nthreads * sizeof *s->workers);
    if ((rc = sys_mutex_new(&s->mu)) != 0 || (rc = sys_cond_new(&s->wake)) != 0 ||
        (rc = sys_cond_new(&s->idle)) != 0) {
        sched_free_sync(s);
        return err_set(e, NULL, 0, "cannot create the thread pool: %s", strerror(rc));
    }
    for (i = 1; i < s->nthreads; i++) {
        s->workers[i].pool = s;
        s->workers[i].index = i;
        rc = sys_thread_start(&s->workers[i].thread, sched_worker_main, &s->workers[i]);
        if (rc != 0) {
            sched_join(s, i);
            err_set(e, NULL, 0, "cannot start worker thread %d of %d: %s", i + 1, s->nthreads,
                    strerror(rc));
            sched_free_sync(s);
            return -1;
        }
    }
    s->pooled = 1;
    return 0;
}

#endif /* MCPM_HAVE_THREADS */

int sched_create(struct sched **out, int nthreads, struct err *e)
{
    struct sched *s;
    *out = NULL;
    if (nthreads < 1 || nthreads > SCHED_MAX_THREADS)
        return err_set(e, NULL, 0, "thread count %d out of range (1..%d)", nthreads,
                       SCHED_MAX_THREADS);
    s = calloc(1, sizeof *s);
    if (!s)
        return err_oom(e, NULL, 0, "the worker pool", sizeof *s);
#if MCPM_HAVE_THREADS
    s->nthreads = nthreads;
    if (nthreads > 1 && sched_start(s, e) != 0) {
        free(s);
        return -1;
    }
#else
    s->nthreads = 1; /* the single-threaded build runs all on the caller */
#endif
    *out = s;
    return 0;
}

void sched_destroy(struct sched *s)
{
    if (!s)
        return;
#if MCPM_HAVE_THREADS
    if (s->pooled) {
        sched_join(s, s->nthreads);
        sched_free_sync(s);
    }
#endif
    free(s);
}

int sched_nthreads(const struct sched *s)
{
    return s->nthreads;
}

void sched_for(struct sched *s, int njobs, sched_job_fn fn, void *ctx)
{
    int j;
    if (njobs <= 0)
        return;
#if MCPM_HAVE_THREADS
    if (s->pooled) {
        sys_mutex_lock(s->mu);
        s->fn = fn;
        s->ctx = ctx;
        s->njobs = njobs;
        s->next = 0;
        s->done = 0;
        sys_cond_broadcast(s->wake);
        sched_work(s, 0);
        while (s->done < s->njobs)
            sys_cond_wait(s->idle, s->mu);
        /* Back to the idle invariant next == njobs == 0. */
        s->njobs = s->next = s->done = 0;
        s->fn = NULL;
        s->ctx = NULL;
        sys_mutex_unlock(s->mu);
        return;
    }
#endif
    (void)s;
    for (j = 0; j < njobs; j++)
        fn(ctx, j, 0);
}

int sched_cpu_count(void)
{
    return sys_cpu_count(SCHED_MAX_THREADS);
}

double sched_seconds(void)
{
    return sys_seconds();
}

/* ---- tiles -------------------------------------------------------------- */

static int sched_tiles_across(int n, int tile)
{
    return n / tile + (n % tile != 0);
}

int sched_tile_count(int w, int h, int tile)
{
    int nx, ny;
    if (w < 1 || h < 1 || tile < 1)
        return 0;
    nx = sched_tiles_across(w, tile);
    ny = sched_tiles_across(h, tile);
    return nx > INT_MAX / ny ? 0 : nx * ny;
}

struct sched_tile sched_tile_rect(int w, int h, int tile, int index)
{
    struct sched_tile t = {0, 0, 0, 0};
    int n = sched_tile_count(w, h, tile), nx;
    if (index < 0 || index >= n)
        return t;
    nx = sched_tiles_across(w, tile);
    t.x0 = (index % nx) * tile;
    t.y0 = (index / nx) * tile;
    /* Clip the last column/row; written to avoid x0 + tile overflowing. */
    t.x1 = w - t.x0 < tile ? w : t.x0 + tile;
    t.y1 = h - t.y0 < tile ? h : t.y0 + tile;
    return t;
}
