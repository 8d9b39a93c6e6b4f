/* photon.c -- see photon.h.
 *
 * Layout: pm->batch[b] holds the photons stored by the photons of batch b
 * of the current round, in photon order, each tagged with its photon's
 * index.  A batch is PHOTON_BATCH photons, a round up to PHOTON_BATCHES
 * batches (round_batches).  The batch size is fixed; the round size may
 * follow the thread count and the previous pass, because it only decides
 * how much work is traced past the cut, never where the cut is.
 */
#include <stdlib.h>
#include <string.h>

#include "path.h"
#include "photon.h"
#include "rng.h"

#define PHOTON_BATCH 1024
#define PHOTON_BATCHES 32

struct photon_batch {
    struct photon *ph;
    long *owner; /* photon index of each stored photon */
    long n, cap;
    uint64_t rays, nonfinite;
    size_t failed; /* > 0: an allocation of this many bytes failed */
    /* the round's inputs, set before the parallel loop */
    long first;  /* index of the batch's first photon */
};

struct pass_ctx {
    const struct photon_pass *pp;
    int iteration;
};

void photon_map_init(struct photon_map *pm)
{
    memset(pm, 0, sizeof *pm);
}

void photon_map_free(struct photon_map *pm)
{
    int i;
    for (i = 0; i < pm->nbatch; i++) {
        free(pm->batch[i].ph);
        free(pm->batch[i].owner);
    }
    free(pm->batch);
    free(pm->ph);
    photon_map_init(pm);
}

void photon_pass_init(struct photon_pass *pp, const struct scene *s, const struct bvh *b,
                      const struct light_set *ls, const struct aim *aim, uint64_t seed,
                      int max_depth, int rr_depth)
{
    memset(pp, 0, sizeof *pp);
    pp->scene = s;
    pp->bvh = b;
    pp->lights = ls;
    pp->aim = aim;
    pp->seed = seed;
    pp->max_depth = max_depth;
    pp->rr_depth = rr_depth;
}

/* Follow photon q; call fn for every stored vertex. */
int photon_trace_one(const struct photon_pass *pp, int iteration, long q,
                     void (*fn)(void *ctx, const struct photon *p), void *ctx, uint64_t *rays)
{
    struct rng r = rng_make(pp->seed, RNG_STREAM_PHOTON, (uint64_t)iteration, (uint64_t)q);
    struct ray ray;
    struct path pa;
    struct path_vertex v;
    vec3 flux0;
    real u[5];
    double u_light = rng_uniform_d(&r), u_target, u_axis = 0;
    int i, state, stored = 0;
    for (i = 0; i < (pp->aim ? 5 : 4); i++)
        u[i] = i == 2 ? rng_uniform_full(&r, &u_axis) : rng_uniform(&r);
    u_target = pp->aim ? rng_uniform_d(&r) : 0;
    if (!(pp->aim ? aim_emit(pp->aim, pp->scene, pp->lights, u_light, u_target, u, u_axis, &ray,
                             &flux0)
                  : light_emit(pp->scene, pp->lights, u_light, u, &ray, &flux0)))
        return 0;
    path_start(&pa, ray, BSDF_IMPORTANCE, pp->rr_depth);
    state = pathexpr_step(pp->store, pp->store->start, PATH_L);
    while (pa.depth < pp->max_depth) {
        (*rays)++;
        if (!path_next(pp->scene, pp->bvh, &pa, &v))
            break;
        state = pathexpr_step(pp->store, state, v.letter);
        /* A black diffuse surface reflects nothing: a photon stored there
         * would be gathered with f = 0, so it is not stored at all. */
        if (pathexpr_accepts(pp->store, state) && v.letter == PATH_D && !v3_is_zero(v.m->color)) {
            struct photon ph;
            ph.pos = v.p;
            ph.wi = v.wo;
            ph.n = v.nf;
            ph.flux = v3_mul(flux0, pa.beta);
            if (v.sh.smooth) /* to the shading normal's measure (bsdf.h); 0: below it */
                ph.flux = v3_scale(ph.flux, bsdf_shading_ratio(v.sh, v.wo));
            if (!v3_is_zero(ph.flux)) {
                fn(ctx, &ph);
                stored++;
            }
        }
        if (!pathexpr_live(pp->store, state))
            break; /* no continuation can be stored: terminate at once */
        if (!path_scatter(&pa, &v, &r))
            break;
    }
    return stored;
}

struct batch_sink {
    struct photon_batch *bt;
    long q;
};

static void batch_store(void *ctx, const struct photon *p)
{
    struct batch_sink *k = ctx;
    struct photon_batch *bt = k->bt;
    if (!v3_isfinite(p->flux) || !v3_isfinite(p->pos)) {
        bt->nonfinite++;
        return;
    }
    if (bt->n == bt->cap) {
        long nc = bt->cap ? bt->cap * 2 : 1024;
        struct photon *np = realloc(bt->ph, (size_t)nc * sizeof *np);
        long *no;
        if (!np) {
            bt->failed = (size_t)nc * sizeof *np;
            return;
        }
        bt->ph = np;
        no = realloc(bt->owner, (size_t)nc * sizeof *no);
        if (!no) {
            bt->failed = (size_t)nc * sizeof *no;
            return;
        }
        bt->owner = no;
        bt->cap = nc;
    }
    bt->ph[bt->n] = *p;
    bt->owner[bt->n] = k->q;
    bt->n++;
}

static void batch_job(void *vctx, int job, int worker)
{
    struct pass_ctx *c = vctx;
    struct photon_batch *bt = &c->pp->pm->batch[job];
    struct batch_sink k;
    long q, end = bt->first + PHOTON_BATCH;
    uint64_t rays = 0;
    (void)worker;
    bt->n = 0;
    bt->rays = 0;
    bt->nonfinite = 0;
    bt->failed = 0;
    if (end > c->pp->emit_max)
        end = c->pp->emit_max;
    k.bt = bt;
    for (q = bt->first; q < end; q++) { /* rays counted on the stack: pt.c, tile_job */
        k.q = q;
        photon_trace_one(c->pp, c->iteration, q, batch_store, &k, &rays);
    }
    bt->rays = rays;
}

static int append(struct photon_map *pm, const struct photon *p, struct err *e)
{
    if (pm->n == pm->cap) {
        long nc = pm->cap ? pm->cap * 2 : 4096;
        struct photon *np = realloc(pm->ph, (size_t)nc * sizeof *np);
        if (!np)
            return err_oom(e, NULL, 0, "the photon map", (size_t)nc * sizeof *np);
        pm->ph = np;
        pm->cap = nc;
    }
    pm->ph[pm->n++] = *p;
    return 0;
}

/* Scan one round's batches in photon order; returns 1 when the budget is
 * reached (pm->emitted then says where the pass ended). */
static int collect_round(struct photon_map *pm, int nb, const struct photon_pass *o,
                         struct err *e, int *status)
{
    int bi;
    for (bi = 0; bi < nb; bi++) {
        struct photon_batch *bt = &pm->batch[bi];
        long i, end = bt->first + PHOTON_BATCH;
        if (end > o->emit_max)
            end = o->emit_max;
        pm->nonfinite += bt->nonfinite;
        if (bt->failed) {
            *status = err_oom(e, NULL, 0, "a photon batch", bt->failed);
            return 1;
        }
        for (i = 0; i < bt->n; i++) {
            if (append(pm, &bt->ph[i], e)) {
                *status = -1;
                return 1;
            }
            if (pm->n >= o->deposit_max) {
                /* keep the rest of this photon's deposits, drop later photons */
                long last = bt->owner[i];
                for (i++; i < bt->n && bt->owner[i] == last; i++)
                    if (append(pm, &bt->ph[i], e)) {
                        *status = -1;
                        return 1;
                    }
                pm->emitted = last + 1;
                /* the cut batch's rays in the share of its photons kept: a
                 * batch traces the same photons for any thread count */
                pm->rays_kept += (uint64_t)((double)bt->rays * (double)(last + 1 - bt->first) /
                                            (double)(end - bt->first) + 0.5);
                return 1;
            }
        }
        pm->emitted = end;
        pm->rays_kept += bt->rays;
        if (end >= o->emit_max)
            return 1;
    }
    return 0;
}

/* Batches in the pass's next round.  Where a pass ends never depends on
 * the rounds (collect_round scans in photon order and cuts at the same
 * photon), so the round size may follow the work: the first round of a
 * pass is as many batches as the previous pass needed, plus an eighth and
 * one, never fewer than the pool's threads, and each later round doubles,
 * up to PHOTON_BATCHES.  A round of 32 batches when the budget needs 4
 * traced 8 times the photons that were kept (small images: the budget
 * scales with the pixels). */
static int round_batches(long prev_emitted, int round, int nthreads)
{
    long nb = prev_emitted > 0 ? (prev_emitted + prev_emitted / 8) / PHOTON_BATCH + 1 : PHOTON_BATCHES;
    if (nb < nthreads)
        nb = nthreads;
    for (; round > 0 && nb < PHOTON_BATCHES; round--)
        nb *= 2;
    return nb < PHOTON_BATCHES ? (int)nb : PHOTON_BATCHES;
}

int photon_run(const struct photon_pass *pp, int iteration, struct sched *pool, struct err *e)
{
    struct photon_map *pm = pp->pm;
    struct pass_ctx c;
    long next = 0, prev = pm->emitted;
    int status = 0, round = 0, bi;
    if (!pm->batch) {
        pm->batch = calloc(PHOTON_BATCHES, sizeof *pm->batch);
        if (!pm->batch)
            return err_oom(e, NULL, 0, "the photon batches", PHOTON_BATCHES * sizeof *pm->batch);
        pm->nbatch = PHOTON_BATCHES;
    }
    pm->n = 0;
    pm->emitted = 0;
    pm->rays = 0;
    pm->rays_kept = 0;
    pm->traced = 0;
    pm->nonfinite = 0;
    if (pp->lights->n == 0 || pp->emit_max <= 0 || pp->deposit_max <= 0)
        return 0;
    c.pp = pp;
    c.iteration = iteration;
    for (;; round++) {
        int nb = 0, want = round_batches(prev, round, sched_nthreads(pool));
        while (nb < want && next < pp->emit_max) {
            pm->batch[nb].first = next;
            next += PHOTON_BATCH;
            pm->traced += (next < pp->emit_max ? next : pp->emit_max) - pm->batch[nb].first;
            nb++;
        }
        sched_for(pool, nb, batch_job, &c);
        for (bi = 0; bi < nb; bi++) /* every batch traced, also those past the cut */
            pm->rays += pm->batch[bi].rays;
        if (collect_round(pm, nb, pp, e, &status))
            break;
    }
    return status;
}

size_t photon_memory_bytes(const struct photon_map *pm)
{
    size_t bytes = (size_t)pm->cap * sizeof *pm->ph;
    int i;
    for (i = 0; i < pm->nbatch; i++)
        bytes += (size_t)pm->batch[i].cap * (sizeof(struct photon) + sizeof(long));
    return bytes + (size_t)pm->nbatch * sizeof *pm->batch;
}
