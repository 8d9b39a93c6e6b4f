/* pt.c -- see pt.h.
 *
 * One eye path (struct path, path.h) carries its throughput `beta`; the
 * pass adds one automaton state per filter (keep, each AOV, the two
 * Table 1 counters).  At a surface vertex (struct path_vertex) the order
 * is:
 *   1. emission found by the ray that arrived here (BSDF half of MIS):
 *      completes prefix + L;
 *   2. the vertex's own letter (D or S) is appended to every state;
 *   3. at a D vertex, next-event estimation (light half of MIS): completes
 *      prefix + D + L -- the same string the BSDF half of this vertex will
 *      complete if its sampled ray hits that light;
 *   4. BSDF sampling, Russian roulette, next ray (path_scatter, shared
 *      with the photon tracer).
 * The filters only decide where a finished contribution goes (step 1 and
 * 3); nothing they say feeds back into beta, the random numbers or the
 * termination -- except that a path which no filter can ever accept again
 * (and whose hitpoint is recorded) is stopped early, which changes no kept
 * value.
 */
#include <stdio.h>
#include <string.h>

#include "bsdf.h"
#include "diff.h"
#include "path.h"
#include "pt.h"
#include "rng.h"

/* All automaton states of one path. */
struct pt_states {
    int keep, aov[PT_MAX_AOV], dir, ind;
};

static void states_step(const struct pt_pass *pp, struct pt_states *s, int sym)
{
    int i;
    s->keep = pathexpr_step(pp->keep, s->keep, sym);
    for (i = 0; i < pp->naov; i++)
        s->aov[i] = pathexpr_step(pp->aov[i], s->aov[i], sym);
    if (pp->ends_direct)
        s->dir = pathexpr_step(pp->ends_direct, s->dir, sym);
    if (pp->ends_indirect)
        s->ind = pathexpr_step(pp->ends_indirect, s->ind, sym);
}

static int states_any_live(const struct pt_pass *pp, const struct pt_states *s)
{
    int i;
    if (pathexpr_live(pp->keep, s->keep))
        return 1;
    for (i = 0; i < pp->naov; i++)
        if (pathexpr_live(pp->aov[i], s->aov[i]))
            return 1;
    return 0;
}

/* A finished contribution c whose string is the path so far + L. */
static void contribute(const struct pt_pass *pp, const struct pt_states *before, vec3 c,
                       size_t pix, struct pt_counters *cnt)
{
    struct pt_states s = *before;
    int i;
    if (v3_is_zero(c))
        return;
    if (!v3_isfinite(c)) { /* never let NaN/Inf into an accumulator: count it */
        cnt->nonfinite++;
        return;
    }
    states_step(pp, &s, PATH_L);
    cnt->contributions++;
    if (pathexpr_accepts(pp->keep, s.keep)) {
        if (pp->sum) {
            pp->sum[3 * pix + 0] += (double)c.x;
            pp->sum[3 * pix + 1] += (double)c.y;
            pp->sum[3 * pix + 2] += (double)c.z;
        }
    } else {
        if (pp->ends_direct && pathexpr_accepts(pp->ends_direct, s.dir))
            cnt->excluded_direct_caustic++;
        if (pp->ends_indirect && pathexpr_accepts(pp->ends_indirect, s.ind))
            cnt->excluded_indirect_caustic++;
    }
    for (i = 0; i < pp->naov; i++) {
        if (pathexpr_accepts(pp->aov[i], s.aov[i]) && pp->aov_sum[i]) {
            pp->aov_sum[i][3 * pix + 0] += (double)c.x;
            pp->aov_sum[i][3 * pix + 1] += (double)c.y;
            pp->aov_sum[i][3 * pix + 2] += (double)c.z;
        }
    }
}

/* Power heuristic with exponent 2 [Veach & Guibas 1995], pa^2/(pa^2+pb^2),
 * written with the ratio of the smaller pdf to the larger (<= 1), so that
 * no square can overflow: a tiny light seen at a grazing angle has a
 * solid-angle pdf above 1.8e19, whose float square is Inf and Inf/Inf a
 * NaN, which dropped the sample. */
real pt_mis_power(real pa, real pb)
{
    real q;
    if (!(pa > 0))
        return 0;
    if (!(pb > 0) || pa == pb)
        return pb > 0 ? R(0.5) : 1;
    if (pa > pb) {
        q = pb / pa;
        return 1 / (1 + q * q);
    }
    q = pa / pb;
    return q * q / (1 + q * q);
}

/* Solid-angle pdf with which NEE would have chosen the point `y` (normal
 * ny) on emissive primitive `prim`, seen from a receiver at distance t along
 * the unit direction d. */
static real light_pdf_sa(const struct pt_pass *pp, int prim, vec3 ny, vec3 d, real t)
{
    int l = pp->lights->light_of_prim[prim];
    real cos_y;
    if (l < 0)
        return 0;
    cos_y = r_fabs(v3_dot(ny, d));
    if (cos_y <= 0)
        return 0;
    return pp->lights->lights[l].prob / pp->lights->lights[l].area * t * t / cos_y;
}

/* Next-event estimation at diffuse vertex v: one light point, one shadow
 * ray, weighted against BSDF sampling by MIS (area lights) [paper §3.2]. */
static vec3 nee(const struct pt_pass *pp, const struct path_vertex *v, struct rng *r,
                struct pt_counters *cnt)
{
    struct light_sample ls;
    struct ray sr;
    vec3 d, f, target, Le;
    double u0 = rng_uniform_d(r); /* full precision: see light_pick */
    real dist2, dist, prob, u1 = rng_uniform(r), u2 = rng_uniform(r);
    int l = light_pick(pp->lights, u0);
    if (l < 0)
        return v3(0, 0, 0);
    prob = pp->lights->lights[l].prob;
    light_sample_point(pp->scene, pp->lights, l, u1, u2, &ls);
    d = v3_sub(ls.p, v->p);
    dist2 = v3_dot(d, d);
    if (!(dist2 > 0))
        return v3(0, 0, 0);
    dist = r_sqrt(dist2);
    d = v3_scale(d, 1 / dist);
    f = bsdf_eval(v->m, v->sh, v->wo, d); /* f |cos_x| (about the shading normal) */
    if (v3_is_zero(f))
        return v3(0, 0, 0);
    if (ls.delta) {
        Le = v3_scale(light_point_intensity(pp->scene, pp->lights, l), 1 / (dist2 * prob));
        target = ls.p;
    } else {
        const struct light *L = &pp->lights->lights[l];
        int prim = L->kind == LIGHT_TRI ? L->index : pp->scene->ntris + L->index;
        const struct scene_material *lm = &pp->scene->mats[scene_prim_mat(pp->scene, prim)];
        real cos_y = r_fabs(v3_dot(ls.n, d)), pdf_light, pdf_bsdf;
        Le = light_emitted(lm, ls.n, v3_neg(d));
        if (v3_is_zero(Le) || cos_y <= 0)
            return v3(0, 0, 0);
        pdf_light = prob * ls.pdf_area * dist2 / cos_y;
        pdf_bsdf = bsdf_pdf(v->m, v->sh, v->wo, d);
        Le = v3_scale(Le, pt_mis_power(pdf_light, pdf_bsdf) / pdf_light);
        /* leave the light's surface toward p by its own error bound, so
         * the shadow ray ends just off the light: an occluder near the
         * light still counts, the light itself does not (bvh.c rejects a
         * hit within rounding of the ray's end plane, see
         * bvh_tri_untrusted) */
        target = v3_offset_origin(ls.p, ls.perr, v3_dot(ls.n, d) < 0 ? ls.n : v3_neg(ls.n));
    }
    sr.o = v3_offset_origin(v->p, v->perr, v3_dot(v->n, d) > 0 ? v->n : v3_neg(v->n));
    sr.d = v3_sub(target, sr.o);
    dist = v3_len(sr.d);
    if (!(dist > 0))
        return v3(0, 0, 0);
    sr.d = v3_scale(sr.d, 1 / dist);
    cnt->rays_shadow++;
    cnt->imprecise += (uint64_t)path_imprecise(v3_max_abs(v3_sub(sr.o, v->p)) + v3_max_abs(v3_sub(target, ls.p)), dist);
    /* 1 - 4 eps: the rounding of |target - o| and of the unit direction */
    if (bvh_occluded(pp->bvh, &sr, dist * (1 - 4 * REAL_EPSILON)))
        return v3(0, 0, 0);
    return v3_mul(f, Le);
}

/* The automaton states of a path that has just left the eye. */
static void states_start(const struct pt_pass *pp, struct pt_states *s)
{
    int i;
    s->keep = pathexpr_step(pp->keep, pp->keep->start, PATH_E);
    for (i = 0; i < pp->naov; i++)
        s->aov[i] = pathexpr_step(pp->aov[i], pp->aov[i]->start, PATH_E);
    s->dir = pp->ends_direct ? pathexpr_step(pp->ends_direct, pp->ends_direct->start, PATH_E) : 0;
    s->ind = pp->ends_indirect ? pathexpr_step(pp->ends_indirect, pp->ends_indirect->start, PATH_E) : 0;
}

/* The pixel's hitpoint for the gather [paper §3.3]: the first diffuse
 * vertex, with the throughput of the specular chain E S* before it. */
static void record_hitpoint(const struct pt_pass *pp, size_t pix, const struct path_vertex *v,
                            vec3 beta)
{
    struct pt_hitpoint *hp = &pp->hit[pix];
    hp->p = v->p;
    hp->n = v->nf;
    hp->ns = v3_dot(v->nf, v->n) < 0 ? v3_neg(v->sh.ns) : v->sh.ns;
    hp->wo = v->wo;
    hp->weight = beta;
    hp->mat = v->mat;
    hp->valid = v3_isfinite(beta);
}

/* Step 1 at vertex v: the emission the last ray found, weighted by MIS
 * against the light sample the previous vertex's NEE could have drawn
 * (the BSDF half; a specular or eye vertex has no NEE to share with). */
static vec3 emission_found(const struct pt_pass *pp, const struct path *pa,
                           const struct path_vertex *v)
{
    vec3 Le = light_emitted(v->m, v->n, v->wo);
    real w;
    if (v3_is_zero(Le))
        return Le;
    w = pa->delta ? 1 : pt_mis_power(pa->pdf, light_pdf_sa(pp, v->prim, v->n, pa->ray.d, v->t));
    return v3_scale(v3_mul(pa->beta, Le), w);
}

/* An eye sample's equivalent distance, for a pixel that has none yet
 * (radius.h: R_0's own samples found none). */
static void add_distance(const struct pt_pass *pp, size_t pix, real d)
{
    if (pp->r0_dist[2 * pix + 1] > 0)
        return;
    pp->r0_dist[2 * pix] = (double)radius_sample(pp->radius, d);
    pp->r0_dist[2 * pix + 1] = 1;
    if (pp->r0_fallback)
        pp->r0_fallback[pix] = 1;
}

/* One eye path in flight: the path, its automaton states, and what it
 * still owes the pixel (the hitpoint, R_0's fallback distance). */
struct pt_eye {
    struct path pa;
    struct pt_states states;
    struct diff df;
    struct rng r;
    real hit_scale; /* 1 / the probability of the Fresnel lobes kept (splitting) */
    int seen_diffuse, need_hit, track;
    int splits;     /* glass vertices of E S* still to split (fresnel_split) */
};

/* The other lobes of a sample's splits, waiting to be followed: one per
 * split of the chain being followed, so at most PT_SPLIT_MAX. */
struct pt_pending {
    struct pt_eye eye[PT_SPLIT_MAX];
    int n;
};

/* Step 4 at a glass vertex of E S* with a split left: Fresnel splitting
 * (path_split), the other lobe onto *q with its own numbers and the
 * splits left after this one; it records no hitpoint and no distance.
 * 0 when e ends. */
static int split_here(struct pt_eye *e, const struct path_vertex *v, struct pt_pending *q,
                      struct pt_counters *cnt)
{
    struct pt_eye *other = &q->eye[q->n];
    real prob;
    int live;
    e->splits--;
    *other = *e;
    other->need_hit = other->track = 0;
    other->r = rng_make(e->r.key, RNG_STREAM_SPLIT, e->r.dim, 0);
    live = path_split(&e->pa, &other->pa, v, &e->r, &other->r, &prob);
    if (live & 2) {
        q->n++;
        cnt->rays_bounce++;
    }
    if (live & 1)
        e->hit_scale /= prob;
    return live & 1;
}

/* Follow e to its end [paper §3.2]; the first e->splits glass vertices
 * of its E S* chain split it (pp->fresnel_split), leaving the other lobes
 * on *q.  Along E S* the ray's differentials (diff.h) follow it, for the
 * initial radius. */
static void follow(const struct pt_pass *pp, struct pt_eye *e, size_t pix, struct pt_counters *cnt,
                   struct pt_pending *q)
{
    struct path_vertex v;
    while (e->pa.depth < pp->max_depth && path_next(pp->scene, pp->bvh, &e->pa, &v)) {
        if (e->track && !e->seen_diffuse)
            diff_transfer(&e->df, e->pa.ray.d, &v);
        cnt->imprecise += (uint64_t)path_imprecise(e->pa.reach, v.t);
        /* 1. emission reached by the last ray: completes prefix + L */
        contribute(pp, &e->states, emission_found(pp, &e->pa, &v), pix, cnt);
        /* 2. the vertex's own letter */
        states_step(pp, &e->states, v.letter);
        if (v.letter == PATH_D && !e->seen_diffuse) {
            e->seen_diffuse = 1;
            if (e->need_hit)
                record_hitpoint(pp, pix, &v, v3_scale(e->pa.beta, e->hit_scale));
            if (e->track)
                add_distance(pp, pix, diff_distance(&e->df, e->pa.ray.d));
            e->need_hit = 0;
        }
        if (!e->need_hit && !states_any_live(pp, &e->states))
            break; /* nothing can be kept any more: stopping changes no kept value */
        /* 3. next-event estimation at a diffuse vertex: prefix + D + L */
        if (v.letter == PATH_D && pp->lights->n > 0)
            contribute(pp, &e->states, v3_mul(e->pa.beta, nee(pp, &v, &e->r, cnt)), pix, cnt);
        /* 4. BSDF sampling (or splitting), Russian roulette, the next ray */
        /* (q has room whenever e->splits > 0: the paths waiting hold
         * fewer splits than PT_SPLIT_MAX; the test is a bound, not a rule) */
        if (e->splits > 0 && q->n < PT_SPLIT_MAX && !e->seen_diffuse && v.m->kind == MAT_GLASS) {
            if (!split_here(e, &v, q, cnt))
                break;
        } else if (!path_scatter(&e->pa, &v, &e->r))
            break;
        if (e->track && !e->seen_diffuse)
            diff_scatter(&e->df, pp->scene, &v, e->pa.ray.d);
        cnt->rays_bounce++;
    }
}

/* Trace one eye sample through image position (px, py): one path, and
 * the other lobes of the glass vertices it split at, last split first
 * (pt.h); record_hit: this sample gives the pixel's hitpoint. */
static void trace_path(const struct pt_pass *pp, real px, real py, size_t pix, int record_hit,
                       const struct rng *r, struct pt_counters *cnt)
{
    struct pt_eye e;
    struct pt_pending q;
    path_start(&e.pa, camera_ray(pp->cam, px, py), BSDF_RADIANCE, pp->rr_depth);
    e.r = *r;
    e.hit_scale = 1;
    e.seen_diffuse = 0;
    e.need_hit = pp->hit && record_hit;
    e.track = pp->r0_dist != NULL;
    e.splits = pp->fresnel_split;
    q.n = 0;
    if (e.track)
        diff_camera(&e.df, pp->cam, px, py);
    states_start(pp, &e.states);
    cnt->rays_primary++;
    follow(pp, &e, pix, cnt, &q);
    while (q.n > 0) { /* each pushes at most the splits it has left */
        struct pt_eye o = q.eye[--q.n];
        follow(pp, &o, pix, cnt, &q);
    }
}

/* R_0's own samples (radius.h): before the first iteration every pixel
 * follows RADIUS_SAMPLES eye rays, one in each cell of a grid over the
 * pixel, along E S* to their first diffuse vertex, for their equivalent
 * distances alone; radius_typical() makes the pixel's one distance of
 * them.  The rays choose their Fresnel branches as the eye paths do. */
static int radius_chain(const struct pt_pass *pp, real px, real py, struct rng *r,
                        struct pt_counters *cnt, real *d)
{
    struct path pa;
    struct path_vertex v;
    struct diff df;
    path_start(&pa, camera_ray(pp->cam, px, py), BSDF_RADIANCE, pp->rr_depth);
    diff_camera(&df, pp->cam, px, py);
    cnt->rays_primary++;
    while (pa.depth < pp->max_depth && path_next(pp->scene, pp->bvh, &pa, &v)) {
        diff_transfer(&df, pa.ray.d, &v);
        if (v.letter == PATH_D) {
            *d = radius_sample(pp->radius, diff_distance(&df, pa.ray.d));
            return 1;
        }
        if (!path_scatter(&pa, &v, r))
            return 0;
        diff_scatter(&df, pp->scene, &v, pa.ray.d);
        cnt->rays_bounce++;
    }
    return 0;
}

static void radius_samples(const struct pt_pass *pp, int x, int y, size_t pix,
                           struct pt_counters *cnt)
{
    real d[RADIUS_SAMPLES];
    int k, n = 0, g = RADIUS_GRID;
    for (k = 0; k < g * g; k++) {
        struct rng r = rng_make(pp->seed, RNG_STREAM_RADIUS, (uint64_t)pix, (uint64_t)k);
        real u = ((real)(k % g) + rng_uniform(&r)) / (real)g;
        real v = ((real)(k / g) + rng_uniform(&r)) / (real)g;
        n += radius_chain(pp, (real)x + u, (real)y + v, &r, cnt, &d[n]);
    }
    pp->r0_dist[2 * pix] = n > 0 ? (double)radius_typical(d, n) : 0;
    pp->r0_dist[2 * pix + 1] = n > 0 ? 1 : 0;
}

/* Which of the pixel's spp samples records this iteration's hitpoint: a
 * uniform random one.  A fixed sample would be biased: sample k's sub-pixel
 * positions n = seq + k of the (0,2)-sequence stay in a fixed part of
 * the pixel when spp > 1 (n is always even for spp = 2), so the
 * photon estimate would converge to the average over that part only.
 * Drawn uniformly, the hitpoint's position is distributed like the whole
 * sequence, i.e. uniformly over the pixel, as PT's samples are. */
static int hitpoint_sample(const struct pt_pass *pp, int iteration, size_t pix)
{
    struct rng r = rng_make(pp->seed, RNG_STREAM_HITPOINT, (uint64_t)iteration, (uint64_t)pix);
    return (int)(rng_bits(&r) % (uint64_t)pp->spp);
}

uint64_t pt_sample_index(const struct pt_pass *pp, int iteration, int k)
{
    return pp->seq[iteration % PT_REPLICATES] + (uint64_t)k;
}

void pt_pixel(const struct pt_pass *pp, int iteration, int x, int y, struct pt_counters *c)
{
    int k, w = pp->cam->w, khit = 0;
    size_t pix = (size_t)y * (size_t)w + (size_t)x;
    int rep = iteration % PT_REPLICATES; /* pt.h: this iteration's copy of the sequence */
    uint64_t scramble = rng_mix64(rng_mix64(pp->seed ^ UINT64_C(0x5ca1ab1e)) ^ (uint64_t)pix);
    double before[3] = {0, 0, 0};
    if (rep > 0) /* an independent scramble of the same sequence */
        scramble = rng_mix64(scramble ^ (uint64_t)rep);
    if (pp->hit) {
        pp->hit[pix].valid = 0;
        khit = hitpoint_sample(pp, iteration, pix);
    }
    if (pp->r0_dist && iteration == pp->r0_iteration)
        radius_samples(pp, x, y, pix, c);
    if (pp->bars.add)
        for (k = 0; k < 3; k++)
            before[k] = pp->sum[3 * pix + k];
    for (k = 0; k < pp->spp; k++) {
        uint64_t n = pt_sample_index(pp, iteration, k);
        struct rng r = rng_make(pp->seed, RNG_STREAM_EYE, (uint64_t)iteration,
                                (uint64_t)pix * (uint64_t)pp->spp + (uint64_t)k);
        real u, v;
        camera_sample_2d((uint32_t)n, scramble, &u, &v);
        trace_path(pp, (real)x + u, (real)y + v, pix, k == khit, &r, c);
    }
    if (pp->bars.add) { /* this iteration's own sum, to the error bars */
        double d[3];
        for (k = 0; k < 3; k++)
            d[k] = pp->sum[3 * pix + k] - before[k];
        pp->bars.add(pp->bars.ctx, iteration, pp->spp, pix, d);
    }
}

struct pt_job {
    const struct pt_pass *pp;
    int iteration;
};

static void tile_job(void *ctx, int job, int worker)
{
    const struct pt_job *j = ctx;
    const struct pt_pass *pp = j->pp;
    struct sched_tile t = sched_tile_rect(pp->cam->w, pp->cam->h, pp->tile, job);
    struct pt_counters c;
    int x, y;
    /* Count on the stack and add once per tile: the workers' counters are
     * neighbours in one array and share a cache line (docs/performance-log.md,
     * "make bench: measured 2026-12-20 evening, on a quiet machine"). */
    memset(&c, 0, sizeof c);
    for (y = t.y0; y < t.y1; y++)
        for (x = t.x0; x < t.x1; x++)
            pt_pixel(pp, j->iteration, x, y, &c);
    pt_counters_collect(&pp->counters[worker], &c, 1);
}

void pt_run(const struct pt_pass *pp, int iteration, struct sched *pool)
{
    struct pt_job j;
    j.pp = pp;
    j.iteration = iteration;
    sched_for(pool, sched_tile_count(pp->cam->w, pp->cam->h, pp->tile), tile_job, &j);
}

int pt_imprecise_warning(const struct pt_counters *c, char *msg, size_t n)
{
    uint64_t segments = c->rays_bounce + c->rays_shadow;
    if (!(c->imprecise > segments / 1024))
        return 0;
    if (msg)
        snprintf(msg, n,
                 "%llu of %llu ray segments are shorter than 128 times the rounding of their "
                 "ends: the scene lies too far from the origin for %s, and its image may be off "
                 "by more than 1 %% (build with make REAL=double, or move the scene to the origin)",
                 (unsigned long long)c->imprecise, (unsigned long long)segments, REAL_NAME);
    return 1;
}

void pt_counters_collect(struct pt_counters *total, struct pt_counters *worker, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        struct pt_counters *c = &worker[i];
        total->rays_primary += c->rays_primary;
        total->rays_bounce += c->rays_bounce;
        total->rays_shadow += c->rays_shadow;
        total->contributions += c->contributions;
        total->nonfinite += c->nonfinite;
        total->excluded_direct_caustic += c->excluded_direct_caustic;
        total->excluded_indirect_caustic += c->excluded_indirect_caustic;
        total->imprecise += c->imprecise;
        memset(c, 0, sizeof *c);
    }
}
