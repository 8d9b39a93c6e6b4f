/* render.c -- see render.h.
 *
 * Buffers (w*h pixels): sum and aov_sum (3 doubles: the PT sums), hit (the
 * iteration's hitpoints), r0_dist (2 doubles: the equivalent distance
 * of radius.h for R_0, and its count), ppm.px (N, R^2, tau).  Per-worker
 * counter arrays are summed in worker order after each pass: exact integer
 * totals.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render.h"
#include "sys.h"

#define RENDER_TILE 16

const char *render_algo_name(enum render_algo a)
{
    return a == RENDER_PT ? "pt" : a == RENDER_SPPM ? "sppm" : "hybrid";
}

void render_opts_default(struct render_opts *o)
{
    memset(o, 0, sizeof *o);
    o->algo = RENDER_HYBRID;
    o->spp = 2;
    o->seed = 1;
    o->threads = 1;
    o->tile = RENDER_TILE;
    o->photons_deposit = 50000;
    o->photons_emit = 400000;
    o->alpha = 0.7;
    o->radius_scale = 2.0;
    o->max_depth = 1024;
    o->rr_depth = 3;
    o->photon_aim = 1;
    o->fresnel_split = 1;
    o->pilot_photons = 500000;
}

void render_analyse(const struct scene *s, enum render_algo algo, struct analyse_result *an)
{
    analyse_scene(s,
                  algo == RENDER_PT     ? ANALYSE_PHOTONS_NONE
                  : algo == RENDER_SPPM ? ANALYSE_PHOTONS_ALL
                                        : ANALYSE_PHOTONS_CAUSTIC,
                  an);
}

/* The AOV `x` of a photon algorithm: its PT part is x AND keep; the photon
 * estimate is added when x contains the whole photon subspace. */
static int setup_aov(struct render *r, int i, const char *src, struct err *e)
{
    struct pathexpr x, photon_sub, diff, both;
    int rc = -1;
    if (pathexpr_compile(src, &x, e))
        return -1;
    if (r->opt.algo == RENDER_PT || !r->an.run_photons) { /* PT renders every path */
        r->aov[i] = x;
        r->aov_photons[i] = 0;
        return 0;
    }
    if (pathexpr_compile(r->opt.algo == RENDER_HYBRID ? "caustic" : "!S1", &photon_sub, e)) {
        pathexpr_free(&x);
        return -1;
    }
    if (pathexpr_combine(&photon_sub, &x, PATHEXPR_MINUS, &diff, e) == 0) {
        if (pathexpr_combine(&photon_sub, &x, PATHEXPR_AND, &both, e) == 0) {
            int all_in = pathexpr_is_empty(&diff), none_in = pathexpr_is_empty(&both);
            if (!all_in && !none_in)
                err_set(e, NULL, 0,
                        "--aov '%s': with --algo %s an AOV must contain all of the photon "
                        "subspace (%s) or none of it",
                        src, render_algo_name(r->opt.algo),
                        r->opt.algo == RENDER_HYBRID ? "caustic" : "!S1");
            else if (pathexpr_combine(&x, &r->keep, PATHEXPR_AND, &r->aov[i], e) == 0) {
                r->aov_photons[i] = all_in && r->an.run_photons;
                rc = 0;
            }
            pathexpr_free(&both);
        }
        pathexpr_free(&diff);
    }
    pathexpr_free(&photon_sub);
    pathexpr_free(&x);
    return rc;
}

/* Where the photon pass stores photons: at the first diffuse vertex after
 * a specular one for the hybrid's caustics, at every diffuse vertex for
 * SPPM (pathexpr.h). */
static const char *store_expr(const struct render *r)
{
    return r->opt.algo == RENDER_SPPM ? "photon_all" : "photon_caustic";
}

static int setup_filters(struct render *r, struct err *e)
{
    const char *keep = r->opt.algo == RENDER_HYBRID ? "noncaustic"
                       : r->opt.algo == RENDER_SPPM ? "S1"
                                                    : (r->opt.pt_paths ? r->opt.pt_paths : "all");
    int i;
    if (r->opt.algo != RENDER_PT && r->opt.pt_paths)
        return err_set(e, NULL, 0, "--pt-paths applies to --algo pt only (hybrid keeps "
                                   "noncaustic, sppm keeps S1)");
    /* Without a photon pass the hybrid's PT must do everything. */
    if (r->opt.algo != RENDER_PT && !r->an.run_photons)
        keep = "all";
    if (pathexpr_compile(keep, &r->keep, e) ||
        pathexpr_compile("E(S|D)*DS+L", &r->ends_direct, e) ||
        pathexpr_compile("E(S|D)*DS+DL", &r->ends_indirect, e) ||
        pathexpr_compile(store_expr(r), &r->store, e))
        return -1;
    for (i = 0; i < r->opt.naov; i++)
        if (setup_aov(r, i, r->opt.aov_expr[i], e))
            return -1;
    return 0;
}

static void *zalloc(size_t n, size_t sz, size_t *total)
{
    *total += n * sz;
    return calloc(n ? n : 1, sz);
}

static int alloc_buffers(struct render *r, struct err *e)
{
    size_t np = (size_t)r->w * (size_t)r->h, total = 0;
    int i, nt = r->opt.threads, photons = r->an.run_photons;
    r->sum = zalloc(np * 3, sizeof(double), &total);
    r->pt_cnt = zalloc((size_t)nt, sizeof *r->pt_cnt, &total);
    r->sppm_cnt = zalloc((size_t)nt, sizeof *r->sppm_cnt, &total);
    if (!r->sum || !r->pt_cnt || !r->sppm_cnt)
        return err_oom(e, NULL, 0, "the render buffers", total);
    for (i = 0; i < r->opt.naov; i++) {
        if (!(r->aov_sum[i] = zalloc(np * 3, sizeof(double), &total)))
            return err_oom(e, NULL, 0, "the render buffers", total);
        if (img_alloc(&r->aov_image[i], r->w, r->h, e))
            return -1;
    }
    if (photons) {
        r->hit = zalloc(np, sizeof *r->hit, &total);
        r->r0_dist = zalloc(np * 2, sizeof(double), &total);
        if (r->opt.radius_global)
            r->r0_fallback = zalloc(np, 1, &total);
        if (!r->hit || !r->r0_dist || (r->opt.radius_global && !r->r0_fallback))
            return err_oom(e, NULL, 0, "the render buffers", total);
    }
    if (r->bars_on && bars_init(&r->bars, np, photons, e))
        return -1;
    r->bars.first_iteration = r->opt.first_iteration;
    r->bars.spp_ref = r->opt.spp;
    total += bars_memory_bytes(&r->bars);
    if ((r->opt.variance || r->opt.target_error > 0) && img_alloc(&r->variance, r->w, r->h, e))
        return -1;
    if (img_alloc(&r->image, r->w, r->h, e))
        return -1;
    r->counters.memory_bytes = total + np * 12 * (size_t)(1 + r->opt.naov + r->opt.variance);
    return 0;
}

/* The pilot photon pass (analyse.h), with the render's own photon options
 * but a seed of its own: what it decides is a property of the scene, so
 * renders with other --seed (the halves that build/compare pairs) run the
 * same passes and estimate the same expected image. */
#define RENDER_PILOT_SEED UINT64_C(0x70696c6f74) /* "pilot" */

static int pilot(struct render *r, struct err *e)
{
    struct photon_pass p;
    photon_pass_init(&p, r->scene, r->bvh, &r->lights, r->aim.on ? &r->aim : NULL,
                     RENDER_PILOT_SEED, r->opt.max_depth, r->opt.rr_depth);
    return analyse_pilot(p, store_expr(r), r->opt.pilot_photons, r->pool, &r->an, e);
}

/* The PT pass, built once: what every iteration's pt_run reads. */
static void setup_pt(struct render *r)
{
    struct pt_pass *pp = &r->pt;
    int i;
    memset(pp, 0, sizeof *pp);
    pp->scene = r->scene;
    pp->bvh = r->bvh;
    pp->lights = &r->lights;
    pp->cam = &r->cam;
    pp->keep = &r->keep;
    pp->naov = r->opt.naov;
    for (i = 0; i < pp->naov; i++) {
        pp->aov[i] = &r->aov[i];
        pp->aov_sum[i] = r->aov_sum[i];
    }
    pp->ends_direct = &r->ends_direct;
    pp->ends_indirect = &r->ends_indirect;
    pp->seed = r->opt.seed;
    pp->spp = r->opt.spp;
    pp->fresnel_split = r->opt.fresnel_split;
    pp->max_depth = r->opt.max_depth;
    pp->rr_depth = r->opt.rr_depth;
    pp->tile = r->opt.tile;
    pp->radius = &r->radius;
    pp->sum = r->sum;
    if (r->bars_on) { /* the error bars (bars.h) */
        pp->bars.add = bars_add_pt;
        pp->bars.ctx = &r->bars;
    }
    pp->hit = r->an.run_photons ? r->hit : NULL;
    pp->r0_dist = r->an.run_photons ? r->r0_dist : NULL;
    pp->r0_fallback = r->r0_fallback;
    pp->r0_iteration = r->opt.first_iteration; /* a resumed render has them */
    pp->counters = r->pt_cnt;
}

/* The photon pass and the gather, built once (when photons run). */
static void setup_photons(struct render *r)
{
    struct photon_pass *ph = &r->photons;
    struct sppm_pass *g = &r->gather;
    photon_pass_init(ph, r->scene, r->bvh, &r->lights, r->aim.on ? &r->aim : NULL, r->opt.seed,
                     r->opt.max_depth, r->opt.rr_depth);
    ph->store = &r->store;
    ph->deposit_max = r->opt.photons_deposit;
    ph->emit_max = r->opt.photons_emit;
    ph->pm = &r->pm;
    g->scene = r->scene;
    g->hit = r->hit;
    g->r0_dist = r->r0_dist;
    g->radius = &r->radius;
    g->pm = &r->pm;
    g->alpha = r->opt.alpha;
    g->tile = r->opt.tile;
    g->sppm = &r->ppm;
    g->counters = r->sppm_cnt;
    g->global = r->opt.radius_global;
    if (r->bars_on) { /* the error bars (bars.h) */
        g->bars.add = bars_add_photons;
        g->bars.ctx = &r->bars;
    }
}

int render_init(struct render *r, const struct scene *s, const struct render_opts *o,
                struct err *e)
{
    memset(r, 0, sizeof *r);
    r->scene = s;
    r->opt = *o;
    r->w = s->width;
    r->h = s->height;
    r->bars_on = o->variance || o->target_error > 0 || o->balance;
    photon_map_init(&r->pm);
    balance_init(&r->bal, o->balance, o->photons_deposit, o->photons_emit, o->spp);
    if (target_init(&r->target, o->target_error, o->target_region[0], o->target_region[1],
                    o->target_region[2], o->target_region[3], r->w, r->h, e))
        return -1;
    if (o->naov > PT_MAX_AOV)
        return err_set(e, NULL, 0, "at most %d --aov", PT_MAX_AOV);
    if (o->fresnel_split < 0 || o->fresnel_split > PT_SPLIT_MAX)
        return err_set(e, NULL, 0, "--fresnel-split: 0 to %d glass vertices", PT_SPLIT_MAX);
    render_analyse(s, o->algo, &r->an);
    camera_init(&r->cam, &s->camera, r->w, r->h);
    radius_init(&r->radius, s, &r->cam, o->radius_scale);
    if (bvh_build(s, &r->bvh, e) || light_build(s, &r->lights, e) ||
        (o->algo == RENDER_HYBRID && o->photon_aim && r->an.run_photons &&
         aim_build(&r->aim, s, &r->lights, e)) ||
        sched_create(&r->pool, o->threads, e))
        return -1;
    analyse_probes(s, r->bvh, &r->lights, o->algo == RENDER_PT, &r->an);
    if ((r->an.run_photons && pilot(r, e)) || setup_filters(r, e) || alloc_buffers(r, e))
        return -1;
    if (r->an.run_photons && sppm_init(&r->ppm, r->w, r->h, e))
        return -1;
    setup_pt(r);
    if (r->an.run_photons)
        setup_photons(r);
    r->counters.memory_bytes += bvh_memory_bytes(r->bvh);
    return 0;
}

/* The PT pass at this iteration's spp (balance.h), each replicate's
 * sequence walked on from the samples it has taken (pt.h): those of this
 * render's sums, after those of the iterations before its first (a
 * slice's A; --spp each: a slice has the fixed balance, cli.c). */
static void phase_pt(struct render *r, int iteration)
{
    struct pt_pass *pp = &r->pt;
    int k, a = r->opt.first_iteration, rep = iteration % PT_REPLICATES;
    pp->spp = balance_spp(&r->bal);
    for (k = 0; k < PT_REPLICATES; k++) {
        uint64_t before = (uint64_t)((a + PT_REPLICATES - 1 - k) / PT_REPLICATES);
        pp->seq[k] = before * (uint64_t)r->opt.spp + (uint64_t)r->counters.samples[k];
    }
    pt_run(pp, iteration, r->pool);
    pt_counters_collect(&r->counters.pt, r->pt_cnt, r->opt.threads);
    r->counters.samples[rep] += (double)pp->spp;
}

static int phase_photons(struct render *r, int iteration, struct err *e)
{
    if (photon_run(&r->photons, iteration, r->pool, e))
        return -1;
    r->counters.rays_photon += r->pm.rays;
    r->counters.rays_photon_kept += r->pm.rays_kept;
    r->counters.photons_nonfinite += r->pm.nonfinite;
    r->counters.photons_deposited += (double)r->pm.n;
    return 0;
}

static int phase_gather(struct render *r, int iteration, struct err *e)
{
    if (r->bars_on)
        bars_photon_pass(&r->bars, iteration, (double)r->pm.emitted);
    r->gather.shrink = sppm_global_shrink(iteration, r->opt.alpha);
    if (sppm_run(&r->gather, r->pool, e))
        return -1;
    sppm_counters_collect(&r->counters.gather, r->sppm_cnt, r->opt.threads);
    r->counters.photons_emitted = r->ppm.emitted;
    return 0;
}

void render_compose(struct render *r)
{
    const double *spr = r->counters.samples;
    double n = spr[0] + spr[1]; /* eye samples per pixel in the sums */
    const struct sppm_state *ppm = r->an.run_photons ? &r->ppm : NULL;
    int i;
    compose_image(&r->image, r->sum, n, ppm, r->pool);
    if (r->variance.rgb)
        bars_variance(&r->variance, r->sum, &r->bars, r->counters.iterations, spr, ppm, r->pool);
    for (i = 0; i < r->opt.naov; i++)
        compose_image(&r->aov_image[i], r->aov_sum[i], n, r->aov_photons[i] ? ppm : NULL,
                      r->pool);
}

static void track_memory(struct render *r)
{
    size_t m = r->counters.memory_bytes + photon_memory_bytes(&r->pm) + sppm_memory_bytes(&r->ppm);
    if (m > r->counters.memory_peak_bytes)
        r->counters.memory_peak_bytes = m;
}

/* --balance auto (balance.h): the spp and photon budget of the passes to
 * come, from the parts' variance and the rays each part has counted
 * (phase_pt reads the spp). */
static void phase_balance(struct render *r)
{
    const struct pt_counters *c = &r->counters.pt;
    struct balance_evidence ev;
    memset(&ev, 0, sizeof ev);
    ev.iterations = r->counters.iterations;
    ev.rays_pt = (double)(c->rays_primary + c->rays_bounce + c->rays_shadow);
    ev.rays_ph = (double)r->counters.rays_photon_kept;
    if (!r->an.run_photons || !balance_due(&r->bal, ev.iterations))
        return;
    bars_parts(&r->bars, r->sum, ev.iterations, r->counters.samples, &r->ppm, &ev.v_pt, &ev.v_ph,
               &ev.v_shot);
    balance_decide(&r->bal, &ev);
    r->photons.deposit_max = balance_deposit(&r->bal);
    r->photons.emit_max = balance_emit(&r->bal);
}

/* The estimate against --target-error (target.h), after the compose. */
static void phase_target(struct render *r)
{
    const struct stats_counters *s = &r->counters;
    struct target_evidence ev = {s->iterations, r->an.run_photons, (double)s->gather.photons_found};
    if (r->opt.target_error > 0)
        target_update(&r->target, &r->image, &r->variance, &ev, s->seconds_pt +
                      s->seconds_photon_trace + s->seconds_gather + s->seconds_reconstruct);
}

/* The global schedule keeps R_0's own samples (radius.h), which depend on
 * the pixel alone, but not a distance taken from one pass's eye sample where
 * they found none: the next pass takes its own, so every pass stays
 * independent of the others (sppm.h). */
static void forget_fallback(struct render *r)
{
    size_t i, np = (size_t)r->w * (size_t)r->h;
    if (!r->r0_fallback)
        return;
    for (i = 0; i < np; i++)
        if (r->r0_fallback[i]) {
            r->r0_dist[2 * i] = r->r0_dist[2 * i + 1] = 0;
            r->r0_fallback[i] = 0;
        }
}

int render_iterate(struct render *r, struct err *e)
{
    int it = r->opt.first_iteration + r->counters.iterations;
    double t0 = sched_seconds(), t1, t2, t3;
    phase_balance(r);
    phase_pt(r, it);
    t1 = sched_seconds();
    r->counters.seconds_pt += t1 - t0;
    if (r->an.run_photons && phase_photons(r, it, e))
        return -1;
    t2 = sched_seconds();
    r->counters.seconds_photon_trace += t2 - t1;
    if (r->an.run_photons && phase_gather(r, it, e))
        return -1;
    t3 = sched_seconds();
    r->counters.seconds_gather += t3 - t2;
    forget_fallback(r);
    r->counters.iterations++;
    render_compose(r);
    r->counters.seconds_reconstruct += sched_seconds() - t3;
    phase_target(r);
    track_memory(r);
    return 0;
}

void render_free(struct render *r)
{
    int i;
    bvh_free(r->bvh);
    light_free(&r->lights);
    aim_free(&r->aim);
    if (r->pool)
        sched_destroy(r->pool);
    pathexpr_free(&r->keep);
    pathexpr_free(&r->ends_direct);
    pathexpr_free(&r->ends_indirect);
    pathexpr_free(&r->store);
    for (i = 0; i < r->opt.naov; i++) {
        pathexpr_free(&r->aov[i]);
        free(r->aov_sum[i]);
        img_free(&r->aov_image[i]);
    }
    free(r->sum);
    bars_free(&r->bars);
    img_free(&r->variance);
    free(r->hit);
    free(r->r0_dist);
    free(r->r0_fallback);
    free(r->pt_cnt);
    free(r->sppm_cnt);
    photon_map_free(&r->pm);
    sppm_free(&r->ppm);
    img_free(&r->image);
    memset(r, 0, sizeof *r);
}
