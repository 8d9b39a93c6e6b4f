/* render_ckpt.c -- the render's state as checkpoint fields (ckpt.h):
 * --checkpoint, --resume and the merge of slices.
 *
 * One table (state_rows) lists every array and counter that carries from
 * one iteration to the next, with how two slices' values combine (`op`):
 * the PT and AOV sums, the equivalent-distance sums behind R_0, the
 * photon statistics N, R^2, tau and N_e, the error bars' sums, the stats
 * counters; and, to be written out and taken as they are, what render_init
 * decided about the scene (analyse.h, aim.h), so the merge can write the
 * stats without the scene.  Adding state is one row here and a
 * CKPT_VERSION bump in ckpt.h.  The hitpoints, the photon map and the
 * kd-tree are rebuilt every iteration and are not state.
 */
#include <stdlib.h>
#include <string.h>

#include "ckpt.h"
#include "render.h"

/* How a field of two consecutive slices combines into their union's. */
enum row_op {
    OP_ADD,  /* sums and counts */
    OP_EXT,  /* bars.ext: 3 largest, 3 smallest, then their weights, per pixel */
    OP_PX,   /* sppm.px: N and tau add, R^2 is 1 (global) in either */
    OP_SAME, /* what render_init decided: the first slice's */
    OP_LAST  /* the last pass's: the later slice's */
};

struct state_row {
    struct ckpt_field f;
    enum row_op op;
};

#define ROWS_MAX (96 + PT_MAX_AOV)

static const char *const aov_names[PT_MAX_AOV] = {
    "aov_sum.0", "aov_sum.1", "aov_sum.2",  "aov_sum.3",  "aov_sum.4",  "aov_sum.5",
    "aov_sum.6", "aov_sum.7", "aov_sum.8",  "aov_sum.9",  "aov_sum.10", "aov_sum.11",
    "aov_sum.12", "aov_sum.13", "aov_sum.14", "aov_sum.15"};

static void add_row(struct state_row *t, int *n, const char *name, enum ckpt_kind k, void *p,
                    size_t cnt, enum row_op op)
{
    t[*n].f.name = name;
    t[*n].f.kind = k;
    t[*n].f.p = p;
    t[*n].f.n = cnt;
    t[*n].f.stride = 0;
    t[*n].op = op;
    (*n)++;
}

/* A member of each of cnt structs `stride` bytes apart, taken as it is. */
static void add_member(struct state_row *t, int *n, const char *name, enum ckpt_kind k, void *p,
                       size_t cnt, size_t stride)
{
    add_row(t, n, name, k, p, cnt, OP_SAME);
    t[*n - 1].f.stride = stride;
}

/* What render_init decided about the scene (taken, never summed). */
static void decided_rows(struct render *r, struct state_row *t, int *n)
{
    struct analyse_result *a = &r->an;
    add_row(t, n, "an.has_specular", CKPT_INT, &a->has_specular, 1, OP_SAME);
    add_row(t, n, "an.has_diffuse", CKPT_INT, &a->has_diffuse, 1, OP_SAME);
    add_row(t, n, "an.has_area_lights", CKPT_INT, &a->has_area_lights, 1, OP_SAME);
    add_row(t, n, "an.has_point_lights", CKPT_INT, &a->has_point_lights, 1, OP_SAME);
    add_row(t, n, "an.points_behind_specular", CKPT_INT, &a->points_behind_specular, 1, OP_SAME);
    add_row(t, n, "an.coincident_emitters", CKPT_INT, &a->coincident_emitters, 1, OP_SAME);
    add_row(t, n, "an.run_photons", CKPT_INT, &a->run_photons, 1, OP_SAME);
    add_row(t, n, "an.pilot_emitted", CKPT_LONG, &a->pilot_emitted, 1, OP_SAME);
    add_row(t, n, "an.pilot_rays", CKPT_U64, &a->pilot_rays, 1, OP_SAME);
    add_row(t, n, "an.pilot_seconds", CKPT_F64, &a->pilot_seconds, 1, OP_SAME);
    add_row(t, n, "an.photons_rare", CKPT_INT, &a->photons_rare, 1, OP_SAME);
    add_row(t, n, "an.passes", CKPT_BYTES, a->passes, sizeof a->passes, OP_SAME);
    add_row(t, n, "an.why", CKPT_BYTES, a->why, sizeof a->why, OP_SAME);
    add_row(t, n, "an.warning", CKPT_BYTES, a->warning, sizeof a->warning, OP_SAME);
    add_row(t, n, "aim.on", CKPT_INT, &r->aim.on, 1, OP_SAME);
    add_row(t, n, "aim.ntargets", CKPT_INT, &r->aim.ntargets, 1, OP_SAME);
    add_row(t, n, "aim.lights_aiming", CKPT_INT, &r->aim.lights_aiming, 1, OP_SAME);
    if (r->opt.naov)
        add_row(t, n, "aov_photons", CKPT_INT, r->aov_photons, (size_t)r->opt.naov, OP_SAME);
}

static void counter_rows(struct render *r, struct state_row *t, int *n)
{
    struct stats_counters *s = &r->counters;
    add_row(t, n, "st.iterations", CKPT_INT, &s->iterations, 1, OP_ADD);
    add_row(t, n, "st.samples", CKPT_F64, s->samples, PT_REPLICATES, OP_ADD);
    add_row(t, n, "st.seconds_pt", CKPT_F64, &s->seconds_pt, 1, OP_ADD);
    add_row(t, n, "st.seconds_photon_trace", CKPT_F64, &s->seconds_photon_trace, 1, OP_ADD);
    add_row(t, n, "st.seconds_gather", CKPT_F64, &s->seconds_gather, 1, OP_ADD);
    add_row(t, n, "st.seconds_reconstruct", CKPT_F64, &s->seconds_reconstruct, 1, OP_ADD);
    add_row(t, n, "st.pt", CKPT_U64, &s->pt, sizeof s->pt / sizeof(uint64_t), OP_ADD);
    add_row(t, n, "st.gather", CKPT_U64, &s->gather, sizeof s->gather / sizeof(uint64_t), OP_ADD);
    add_row(t, n, "st.rays_photon", CKPT_U64, &s->rays_photon, 1, OP_ADD);
    add_row(t, n, "st.rays_photon_kept", CKPT_U64, &s->rays_photon_kept, 1, OP_ADD);
    add_row(t, n, "st.photons_nonfinite", CKPT_U64, &s->photons_nonfinite, 1, OP_ADD);
    add_row(t, n, "st.photons_emitted", CKPT_F64, &s->photons_emitted, 1, OP_ADD);
    add_row(t, n, "st.photons_deposited", CKPT_F64, &s->photons_deposited, 1, OP_ADD);
}

static void bars_rows(struct render *r, struct state_row *t, int *n, size_t np)
{
    struct bars *b = &r->bars;
    add_row(t, n, "bars.sum2", CKPT_F64, b->sum2, 3 * np, OP_ADD);
    add_row(t, n, "bars.rep", CKPT_F64, b->rep, 3 * np, OP_ADD);
    add_row(t, n, "bars.ext", CKPT_F64, b->ext, BARS_EXT * np, OP_EXT);
    add_row(t, n, "bars.passes", CKPT_INT, &b->passes, 1, OP_ADD);
    if (!b->z2)
        return;
    add_row(t, n, "bars.z2", CKPT_F64, b->z2, 3 * np, OP_ADD);
    add_row(t, n, "bars.nz", CKPT_F64, b->nz, 3 * np, OP_ADD);
    add_row(t, n, "bars.zrep", CKPT_F64, b->zrep, 3 * np, OP_ADD);
    add_row(t, n, "bars.zs", CKPT_F64, b->zs, 3 * np, OP_ADD);
    add_row(t, n, "bars.n2", CKPT_F64, &b->n2, 1, OP_ADD);
    add_row(t, n, "bars.emitted_rep", CKPT_F64, &b->emitted_rep, 1, OP_ADD);
}

/* --balance auto's state (balance.h): the scale of the passes to come and
 * every decision so far, which the stats report.  Taken as it is: a slice
 * has none (cli.c refuses --balance auto with --iterations-range). */
static void balance_rows(struct render *r, struct state_row *t, int *n)
{
    struct balance *b = &r->bal;
    size_t sd = sizeof b->dec[0], nd = BALANCE_MAX_DECISIONS;
    add_row(t, n, "bal.on", CKPT_INT, &b->on, 1, OP_SAME);
    add_row(t, n, "bal.deposit", CKPT_LONG, &b->deposit, 1, OP_SAME);
    add_row(t, n, "bal.emit", CKPT_LONG, &b->emit, 1, OP_SAME);
    add_row(t, n, "bal.spp_base", CKPT_INT, &b->spp_base, 1, OP_SAME);
    add_row(t, n, "bal.step", CKPT_INT, &b->step, 1, OP_SAME);
    add_row(t, n, "bal.spp", CKPT_INT, &b->spp, 1, OP_SAME);
    add_row(t, n, "bal.last_pt", CKPT_F64, &b->last_pt, 1, OP_SAME);
    add_row(t, n, "bal.last_ph", CKPT_F64, &b->last_ph, 1, OP_SAME);
    add_row(t, n, "bal.ndec", CKPT_INT, &b->ndec, 1, OP_SAME);
    add_member(t, n, "bal.dec.iteration", CKPT_INT, &b->dec[0].iteration, nd, sd);
    add_member(t, n, "bal.dec.step", CKPT_INT, &b->dec[0].step, nd, sd);
    add_member(t, n, "bal.dec.spp", CKPT_INT, &b->dec[0].spp, nd, sd);
    add_member(t, n, "bal.dec.v_pt", CKPT_F64, &b->dec[0].v_pt, nd, sd);
    add_member(t, n, "bal.dec.v_ph", CKPT_F64, &b->dec[0].v_ph, nd, sd);
    add_member(t, n, "bal.dec.v_shot", CKPT_F64, &b->dec[0].v_shot, nd, sd);
    add_member(t, n, "bal.dec.rays_pt", CKPT_F64, &b->dec[0].rays_pt, nd, sd);
    add_member(t, n, "bal.dec.rays_ph", CKPT_F64, &b->dec[0].rays_ph, nd, sd);
}

/* --target-error's state (target.h): the last estimate, why it could not
 * stop the render, the estimates behind the ETA and the error.* keys.
 * Taken as it is: a slice has none (cli.c). */
static void target_rows(struct render *r, struct state_row *t, int *n)
{
    struct target *g = &r->target;
    size_t nc = TARGET_MAX_CHECKPOINTS, side = (size_t)((char *)&g->y0 - (char *)&g->x0);
    add_row(t, n, "target.error", CKPT_F64, &g->error, 1, OP_SAME);
    add_member(t, n, "target.region", CKPT_INT, &g->x0, 4, side); /* x0, y0, x1, y1 */
    add_row(t, n, "target.estimate", CKPT_F64, &g->estimate, 1, OP_SAME);
    add_row(t, n, "target.iterations", CKPT_INT, &g->iterations, 1, OP_SAME);
    add_row(t, n, "target.seconds", CKPT_F64, &g->seconds, 1, OP_SAME);
    add_row(t, n, "target.untrusted_share", CKPT_F64, &g->untrusted_share, 1, OP_SAME);
    add_row(t, n, "target.why", CKPT_INT, &g->why, 1, OP_SAME);
    add_row(t, n, "target.stopped_by", CKPT_INT, &g->stopped_by, 1, OP_SAME);
    add_row(t, n, "target.withheld", CKPT_INT, &g->withheld, 1, OP_SAME);
    add_row(t, n, "target.withheld_why", CKPT_INT, &g->withheld_why, 1, OP_SAME);
    add_row(t, n, "target.nck", CKPT_INT, &g->nck, 1, OP_SAME);
    add_row(t, n, "target.ck_iteration", CKPT_INT, g->ck_iteration, nc, OP_SAME);
    add_row(t, n, "target.ck_estimate", CKPT_F64, g->ck_estimate, nc, OP_SAME);
    add_row(t, n, "target.ck_seconds", CKPT_F64, g->ck_seconds, nc, OP_SAME);
}

/* The state of r as rows; returns their number. */
static int state_rows(struct render *r, struct state_row *t)
{
    size_t np = (size_t)r->w * (size_t)r->h;
    int n = 0, i;
    /* sppm.px is read as 5 doubles a pixel, pt_counters as uint64_t's */
    typedef char px_is_5_doubles[sizeof(struct sppm_pixel) == 5 * sizeof(double) ? 1 : -1];
    typedef char pt_is_u64s[sizeof(struct pt_counters) % sizeof(uint64_t) == 0 ? 1 : -1];
    (void)sizeof(px_is_5_doubles);
    (void)sizeof(pt_is_u64s);
    decided_rows(r, t, &n);
    counter_rows(r, t, &n);
    balance_rows(r, t, &n);
    target_rows(r, t, &n);
    add_row(t, &n, "sum", CKPT_F64, r->sum, 3 * np, OP_ADD);
    for (i = 0; i < r->opt.naov; i++)
        add_row(t, &n, aov_names[i], CKPT_F64, r->aov_sum[i], 3 * np, OP_ADD);
    if (r->an.run_photons) {
        /* R_0's own samples; slices take the same ones (they depend on the
         * pixel alone) */
        add_row(t, &n, "r0_dist", CKPT_F64, r->r0_dist, 2 * np, OP_SAME);
        add_row(t, &n, "sppm.px", CKPT_F64, r->ppm.px, 5 * np, OP_PX);
        add_row(t, &n, "sppm.emitted", CKPT_F64, &r->ppm.emitted, 1, OP_ADD);
        add_row(t, &n, "sppm.seconds_kd_build", CKPT_F64, &r->ppm.seconds_kd_build, 1, OP_ADD);
        /* sizes the next pass's first round (photon.c): rays.photon counts them */
        add_row(t, &n, "pm.emitted", CKPT_LONG, &r->pm.emitted, 1, OP_LAST);
    }
    if (r->bars_on)
        bars_rows(r, t, &n, np);
    return n;
}

/* A double as its exact bits, so the text compares equal only for equal
 * values (and reads the same on every host). */
static int put_double(char *out, size_t n, const char *key, double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    return snprintf(out, n, "%s=%.15g (bits %016llx)\n", key, v, (unsigned long long)u);
}

void render_ckpt_opts(const struct render *r, char *out, size_t n)
{
    const struct render_opts *o = &r->opt;
    size_t k;
    int i;
    k = (size_t)snprintf(out, n,
                         "program=mcpm %s\nreal=%s\nalgo=%s\nwidth=%d\nheight=%d\nspp=%d\n"
                         "seed=%llu\npt_paths=%s\nnaov=%d\nphotons_deposit=%ld\n"
                         "photons_emit=%ld\nphoton_aim=%d\nfresnel_split=%d\nmax_depth=%d\nrr_depth=%d\n"
                         "pilot_photons=%ld\nvariance=%d\nradius_schedule=%s\nbalance=%s\n"
                         "target_region=%d,%d,%d,%d\n",
                         MCPM_VERSION, REAL_NAME, render_algo_name(o->algo), r->w, r->h, o->spp,
                         (unsigned long long)o->seed, o->pt_paths ? o->pt_paths : "", o->naov,
                         o->photons_deposit, o->photons_emit, o->photon_aim, o->fresnel_split, o->max_depth,
                         o->rr_depth, o->pilot_photons, o->variance,
                         o->radius_global ? "global" : "progressive",
                         o->balance ? "auto" : "fixed", o->target_region[0], o->target_region[1],
                         o->target_region[2], o->target_region[3]);
    if (k < n)
        k += (size_t)put_double(out + k, n - k, "alpha", o->alpha);
    if (k < n)
        k += (size_t)put_double(out + k, n - k, "radius", o->radius_scale);
    if (k < n)
        k += (size_t)put_double(out + k, n - k, "target_error", o->target_error);
    for (i = 0; i < o->naov && k < n; i++)
        k += (size_t)snprintf(out + k, n - k, "aov.%d=%s\n", i, o->aov_expr[i]);
}

static void fill_head(const struct render *r, struct ckpt_head *h)
{
    memset(h, 0, sizeof *h);
    h->scene_hash = r->scene ? ckpt_scene_hash(r->scene) : r->scene_hash;
    h->first = (uint64_t)r->opt.first_iteration;
    h->end = h->first + (uint64_t)r->counters.iterations;
    render_ckpt_opts(r, h->opts, sizeof h->opts);
}

int render_checkpoint(const struct render *r, const char *path, struct err *e)
{
    struct state_row t[ROWS_MAX];
    struct ckpt_field f[ROWS_MAX];
    struct ckpt_head h;
    int i, n = state_rows((struct render *)r, t); /* the rows are only read here */
    for (i = 0; i < n; i++)
        f[i] = t[i].f;
    fill_head(r, &h);
    return ckpt_write(path, &h, f, n, e);
}

/* Copy the rows of the file into r; exact: no field but these. */
static int load(struct render *r, const struct ckpt_file *cf, struct err *e)
{
    struct state_row t[ROWS_MAX];
    struct ckpt_field f[ROWS_MAX];
    int i, n = state_rows(r, t);
    for (i = 0; i < n; i++)
        f[i] = t[i].f;
    return ckpt_get(cf, f, n, 1, e);
}

int render_resume(struct render *r, const char *path, struct err *e)
{
    struct ckpt_file cf;
    struct ckpt_head h;
    int rc = -1;
    fill_head(r, &h);
    if (ckpt_read(path, &cf, e) == 0 && ckpt_check(&cf, h.scene_hash, h.opts, e) == 0) {
        if (cf.head.first != h.first)
            err_set(e, NULL, 0, "checkpoint '%s' starts at iteration %llu, this render at %llu",
                    path, (unsigned long long)cf.head.first, (unsigned long long)h.first);
        else if (load(r, &cf, e) == 0)
            rc = 0;
    }
    ckpt_file_free(&cf);
    if (rc == 0)
        target_resume(&r->target);
    if (rc == 0 && r->bal.on) { /* the budget of the last decision (render.c) */
        r->photons.deposit_max = balance_deposit(&r->bal);
        r->photons.emit_max = balance_emit(&r->bal);
    }
    if (rc == 0)
        render_compose(r);
    return rc;
}

/* ---- merging slices ---------------------------------------------------- */

/* The value of line `key=`; the '=' keeps "radius" off "radius_schedule". */
static double opt_double(const char *opts, const char *key)
{
    char k[40];
    const char *p;
    snprintf(k, sizeof k, "\n%s=", key);
    p = strstr(opts, k);
    return p ? strtod(p + strlen(k), NULL) : 0;
}

/* The options a slice was rendered with, as far as the merge needs them. */
static void opts_from_text(const char *t, struct render_opts *o, int *w, int *h)
{
    const char *a = strstr(t, "\nalgo=");
    render_opts_default(o);
    o->algo = !a ? RENDER_HYBRID : strncmp(a + 6, "pt\n", 3) == 0 ? RENDER_PT
              : strncmp(a + 6, "sppm\n", 5) == 0 ? RENDER_SPPM : RENDER_HYBRID;
    *w = (int)ckpt_opt_long(t, "width", 0);
    *h = (int)ckpt_opt_long(t, "height", 0);
    o->spp = (int)ckpt_opt_long(t, "spp", 1);
    o->seed = (uint64_t)strtoull(strstr(t, "\nseed=") ? strstr(t, "\nseed=") + 6 : "1", NULL, 10);
    o->naov = (int)ckpt_opt_long(t, "naov", 0);
    o->photons_deposit = ckpt_opt_long(t, "photons_deposit", 0);
    o->photons_emit = ckpt_opt_long(t, "photons_emit", 0);
    o->photon_aim = (int)ckpt_opt_long(t, "photon_aim", 0);
    o->fresnel_split = (int)ckpt_opt_long(t, "fresnel_split", 0);
    o->max_depth = (int)ckpt_opt_long(t, "max_depth", 0);
    o->rr_depth = (int)ckpt_opt_long(t, "rr_depth", 0);
    o->pilot_photons = ckpt_opt_long(t, "pilot_photons", 0);
    o->variance = (int)ckpt_opt_long(t, "variance", 0);
    o->radius_global = strstr(t, "radius_schedule=global\n") != NULL;
    o->balance = strstr(t, "\nbalance=auto\n") != NULL;
    o->alpha = opt_double(t, "alpha");
    o->radius_scale = opt_double(t, "radius");
    o->target_error = opt_double(t, "target_error");
}

/* A render without a scene holding the buffers of cf's state. */
static int skeleton(struct render *r, const struct ckpt_file *cf, int threads, struct err *e)
{
    size_t np;
    int i;
    struct ckpt_field rp = {"an.run_photons", CKPT_INT, NULL, 1, 0};
    memset(r, 0, sizeof *r);
    opts_from_text(cf->head.opts, &r->opt, &r->w, &r->h);
    r->opt.threads = threads;
    r->scene_hash = cf->head.scene_hash;
    r->bars_on = r->opt.variance || r->opt.target_error > 0 || r->opt.balance;
    rp.p = &r->an.run_photons;
    if (r->w < 1 || r->h < 1 || r->w > SCENE_MAX_RES || r->h > SCENE_MAX_RES ||
        r->opt.naov < 0 || r->opt.naov > PT_MAX_AOV)
        return err_set(e, NULL, 0, "checkpoint '%s': its options text names no image size",
                       cf->path);
    if (ckpt_get(cf, &rp, 1, 0, e) || sched_create(&r->pool, threads, e))
        return -1;
    np = (size_t)r->w * (size_t)r->h;
    if (!(r->sum = calloc(3 * np, sizeof(double))))
        return err_oom(e, NULL, 0, "the merge", 3 * np * sizeof(double));
    for (i = 0; i < r->opt.naov; i++)
        if (!(r->aov_sum[i] = calloc(3 * np, sizeof(double))) ||
            img_alloc(&r->aov_image[i], r->w, r->h, e))
            return err_oom(e, NULL, 0, "the merge", 3 * np * sizeof(double));
    if (r->an.run_photons && !(r->r0_dist = calloc(2 * np, sizeof(double))))
        return err_oom(e, NULL, 0, "the merge", 2 * np * sizeof(double));
    if ((r->an.run_photons && sppm_init(&r->ppm, r->w, r->h, e)) ||
        (r->bars_on && (bars_init(&r->bars, np, r->an.run_photons, e) ||
                        img_alloc(&r->variance, r->w, r->h, e))))
        return -1;
    r->bars.first_iteration = (int)cf->head.first;
    r->bars.spp_ref = r->opt.spp;
    return img_alloc(&r->image, r->w, r->h, e);
}

/* bars.ext: the extremes of the union, each with its own weight. */
static void combine_ext(double *dd, const double *sd, size_t n)
{
    size_t k;
    for (k = 0; k < n; k++) {
        size_t c = k % BARS_EXT;
        if ((c < 3 && sd[k] > dd[k]) || (c >= 3 && c < 6 && sd[k] < dd[k])) {
            dd[k] = sd[k];
            dd[k + 6] = sd[k + 6];
        }
    }
}

static void combine(const struct state_row *d, const struct state_row *s)
{
    size_t k;
    if (d->op == OP_EXT) {
        combine_ext((double *)d->f.p, (const double *)s->f.p, d->f.n);
        return;
    }
    for (k = 0; k < d->f.n; k++) {
        double *dd = (double *)d->f.p, *sd = (double *)s->f.p;
        if (d->op == OP_LAST) {
            ((long *)d->f.p)[k] = ((const long *)s->f.p)[k]; /* OP_LAST rows are LONG */
            continue;
        }
        switch (d->op == OP_SAME ? CKPT_BYTES : d->f.kind) {
        case CKPT_U64: ((uint64_t *)d->f.p)[k] += ((uint64_t *)s->f.p)[k]; break;
        case CKPT_INT: ((int *)d->f.p)[k] += ((int *)s->f.p)[k]; break;
        case CKPT_LONG: ((long *)d->f.p)[k] += ((long *)s->f.p)[k]; break;
        case CKPT_BYTES: break;
        case CKPT_F64:
            if (d->op == OP_PX && k % 5 == 1)
                dd[k] = sd[k] > dd[k] ? sd[k] : dd[k];
            else
                dd[k] += sd[k];
            break;
        }
    }
}

/* Slice k in order of first iteration: headers read in a first pass. */
struct slice {
    const char *path;
    struct ckpt_head head;
};

static int slice_cmp(const void *a, const void *b)
{
    const struct slice *x = a, *y = b;
    return x->head.first < y->head.first ? -1 : x->head.first > y->head.first;
}

/* Read every slice's header and put them in order; refuse other scenes
 * or options, gaps and overlaps. */
static int order_slices(struct slice *sl, const char *const *paths, int n, struct err *e)
{
    struct ckpt_file cf;
    int i;
    for (i = 0; i < n; i++) {
        sl[i].path = paths[i];
        if (ckpt_read(paths[i], &cf, e) ||
            (i > 0 && ckpt_check(&cf, sl[0].head.scene_hash, sl[0].head.opts, e))) {
            ckpt_file_free(&cf);
            return -1;
        }
        sl[i].head = cf.head;
        ckpt_file_free(&cf);
    }
    qsort(sl, (size_t)n, sizeof *sl, slice_cmp);
    for (i = 1; i < n; i++)
        if (sl[i].head.first != sl[i - 1].head.end)
            return err_set(e, NULL, 0, "slices '%s' (iterations %llu..%llu) and '%s' (%llu..%llu) %s",
                           sl[i - 1].path, (unsigned long long)sl[i - 1].head.first,
                           (unsigned long long)sl[i - 1].head.end - 1, sl[i].path,
                           (unsigned long long)sl[i].head.first,
                           (unsigned long long)sl[i].head.end - 1,
                           sl[i].head.first < sl[i - 1].head.end ? "overlap" : "leave a gap");
    return 0;
}

/* Add slice `path` to r (the union so far) through the scratch t. */
static int merge_one(struct render *r, const char *path, int first, int threads, struct err *e)
{
    struct ckpt_file cf;
    struct render t;
    struct state_row tr[ROWS_MAX], ts[ROWS_MAX];
    int i, n, rc = -1;
    memset(&t, 0, sizeof t);
    if (ckpt_read(path, &cf, e) == 0) {
        if (first)
            rc = skeleton(r, &cf, threads, e) || load(r, &cf, e) ? -1 : 0;
        else if (skeleton(&t, &cf, 1, e) == 0 && load(&t, &cf, e) == 0) {
            n = state_rows(r, tr);
            state_rows(&t, ts);
            for (i = 0; i < n; i++)
                combine(&tr[i], &ts[i]);
            rc = 0;
        }
    }
    if (rc == 0 && !r->opt.radius_global && r->an.run_photons)
        rc = err_set(e, NULL, 0, "checkpoint '%s' has the progressive radius schedule: its "
                                 "iterations depend on the ones before (--radius-schedule global)",
                     path);
    ckpt_file_free(&cf);
    render_free(&t);
    return rc;
}

int render_merge(struct render *r, const char *const *paths, int n, int threads,
                 struct err *e)
{
    struct slice *sl = calloc((size_t)(n > 0 ? n : 1), sizeof *sl);
    int i, rc = sl ? 0 : err_oom(e, NULL, 0, "the slice list", (size_t)n * sizeof *sl);
    memset(r, 0, sizeof *r);
    if (rc == 0 && n < 1)
        rc = err_set(e, NULL, 0, "no slice given");
    if (rc == 0)
        rc = order_slices(sl, paths, n, e);
    for (i = 0; i < n && rc == 0; i++)
        rc = merge_one(r, sl[i].path, i == 0, threads, e);
    if (rc == 0) {
        r->opt.first_iteration = (int)sl[0].head.first;
        render_compose(r);
    }
    free(sl);
    return rc;
}
