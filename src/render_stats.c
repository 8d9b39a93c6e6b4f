/* render_stats.c -- the render's --stats file (stats.h): the writer's
 * plain input filled from the render's state, so the key table in
 * src/stats.c never sees struct render.  A merge of slices (no scene)
 * writes its stats through the same fill.
 */
#include <string.h>

#include "render.h"
#include "sys.h"

double render_rel_rmse_estimate(const struct render *r)
{
    return r->variance.rgb ? target_estimate(&r->image, &r->variance, 0, 0, r->w, r->h, NULL) : -1;
}

int render_write_stats(const struct render *r, const char *path, double seconds_total,
                       struct err *e)
{
    struct io_out o;
    if (io_out_open(&o, path, e) || render_write_stats_to(r, &o, seconds_total, e))
        return -1;
    return io_out_commit(&o, e);
}

/* The stats writer's input, borrowed from r (stats.h reads no render). */
static void fill_stats_input(const struct render *r, double seconds_total,
                             struct stats_input *in)
{
    memset(in, 0, sizeof *in);
    in->algo = render_algo_name(r->opt.algo);
    in->an = &r->an;
    in->counters = &r->counters;
    in->aim_on = r->aim.on;
    in->aim_targets = r->aim.ntargets;
    in->aim_lights = r->aim.lights_aiming;
    in->width = r->w;
    in->height = r->h;
    in->spp = r->opt.spp;
    in->threads = r->pool ? sched_nthreads(r->pool) : r->opt.threads;
    in->seed = (unsigned long long)r->opt.seed;
    in->seconds_total = seconds_total;
    in->seconds_kd_build = r->ppm.seconds_kd_build;
    in->photons_deposit = r->opt.photons_deposit;
    in->photons_emit = r->opt.photons_emit;
    in->alpha = r->opt.alpha;
    in->radius_scale = r->opt.radius_scale;
    in->max_depth = r->opt.max_depth;
    in->rr_depth = r->opt.rr_depth;
    in->variance = r->opt.variance;
    if (r->opt.variance) {
        in->rel_rmse_estimate = render_rel_rmse_estimate(r);
        in->untrusted_pixels = r->bars.untrusted;
    }
    in->rss_peak_bytes = sys_peak_rss_bytes();
    in->target = r->opt.target_error > 0 ? &r->target : NULL;
    in->balance = r->bal.on ? &r->bal : NULL;
    if (r->scene) /* a merge has none */
        materials_count(r->scene, &in->materials);
}

int render_write_stats_to(const struct render *r, struct io_out *o, double seconds_total,
                          struct err *e)
{
    struct stats_input in;
    fill_stats_input(r, seconds_total, &in);
    stats_write(&in, o->f);
    return io_out_close(o, e); /* checks ferror: any failed write in stats_write */
}
