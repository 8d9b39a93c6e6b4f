/* ppm.c -- see ppm.h. */
#include <stdlib.h>

#include "bsdf.h"
#include "ppm.h"

int ppm_init(struct ppm_state *st, int w, int h, double alpha, double radius_scale,
             double radius_max, struct err *e)
{
    st->w = w;
    st->h = h;
    st->alpha = alpha;
    st->radius_scale = radius_scale;
    st->radius_max = radius_max;
    st->emitted = 0;
    st->px = calloc((size_t)w * (size_t)h, sizeof *st->px);
    if (!st->px)
        return err_set(e, NULL, 0, "out of memory (photon statistics)");
    return 0;
}

void ppm_free(struct ppm_state *st)
{
    free(st->px);
    st->px = NULL;
}

void ppm_update(struct ppm_pixel *px, double M, const double phi[3], double alpha)
{
    double ratio;
    int c;
    if (M <= 0) {
        /* No photon found: N and R stay, Eq. 5 with R_{i+1} = R_i. */
        for (c = 0; c < 3; c++)
            px->tau[c] += phi[c];
        return;
    }
    ratio = (px->N + alpha * M) / (px->N + M); /* (R_{i+1}/R_i)^2, Eq. 2 */
    px->N += alpha * M;                        /* Eq. 1 */
    px->R2 *= ratio;                           /* Eq. 2, squared */
    for (c = 0; c < 3; c++)
        px->tau[c] = (px->tau[c] + phi[c]) * ratio; /* Eq. 5 */
}

void ppm_radiance(const struct ppm_pixel *px, double emitted, double out[3])
{
    int c;
    double den = emitted * MCPM_PI * px->R2;
    for (c = 0; c < 3; c++)
        out[c] = den > 0 ? px->tau[c] / den : 0;
}

struct gather_ctx {
    struct ppm_state *st;
    const struct scene *s;
    const struct camera *cam;
    const struct pt_hitpoint *hit;
    const double *hit_dist;
    const struct photon_map *pm;
    const struct kd *kd;
    int tile;
    struct ppm_counters *cnt;
};

/* Accumulator of one query (Eq. 4). */
struct gather_acc {
    const struct photon *ph;
    const struct scene_material *m;
    const struct pt_hitpoint *hp;
    double phi[3];
    double M;
};

static void visit(void *ctx, int i, real d2)
{
    struct gather_acc *a = ctx;
    const struct photon *p = &a->ph[i];
    vec3 f;
    (void)d2;
    if (v3_dot(p->n, a->hp->n) <= 0)
        return; /* arrived on the other side of the surface */
    f = bsdf_f(a->m, a->hp->n, a->hp->wo, p->wi);
    a->M += 1;
    a->phi[0] += (double)f.x * (double)p->flux.x;
    a->phi[1] += (double)f.y * (double)p->flux.y;
    a->phi[2] += (double)f.z * (double)p->flux.z;
}

static void gather_pixel(struct gather_ctx *g, size_t pix, struct ppm_counters *cnt)
{
    const struct pt_hitpoint *hp = &g->hit[pix];
    struct ppm_pixel *px = &g->st->px[pix];
    struct gather_acc a;
    if (!hp->valid)
        return;
    if (px->R2 <= 0) { /* initial radius from the pixel footprint */
        double d = g->hit_dist[2 * pix + 1] > 0 ? g->hit_dist[2 * pix] / g->hit_dist[2 * pix + 1] : 0;
        double r = g->st->radius_scale * (double)camera_footprint(g->cam, (real)d);
        if (r > g->st->radius_max)
            r = g->st->radius_max;
        if (!(r > 0))
            return;
        px->R2 = r * r;
    }
    a.ph = g->pm->ph;
    a.m = &g->s->mats[hp->mat];
    a.hp = hp;
    a.phi[0] = a.phi[1] = a.phi[2] = 0;
    a.M = 0;
    kd_query(g->kd, hp->p, (real)px->R2, visit, &a);
    a.phi[0] *= (double)hp->weight.x;
    a.phi[1] *= (double)hp->weight.y;
    a.phi[2] *= (double)hp->weight.z;
    ppm_update(px, a.M, a.phi, g->st->alpha);
    cnt->hitpoints++;
    cnt->photons_found += (uint64_t)a.M;
}

static void gather_job(void *ctx, int job, int worker)
{
    struct gather_ctx *g = ctx;
    struct sched_tile t = sched_tile_rect(g->st->w, g->st->h, g->tile, job);
    int x, y;
    for (y = t.y0; y < t.y1; y++)
        for (x = t.x0; x < t.x1; x++)
            gather_pixel(g, (size_t)y * (size_t)g->st->w + (size_t)x, &g->cnt[worker]);
}

void ppm_gather(struct ppm_state *st, const struct scene *s, const struct camera *cam,
                const struct pt_hitpoint *hit, const double *hit_dist, const struct photon_map *pm,
                const struct kd *kd, int tile, struct ppm_counters *cnt, struct sched *pool)
{
    struct gather_ctx g;
    g.st = st;
    g.s = s;
    g.cam = cam;
    g.hit = hit;
    g.hit_dist = hit_dist;
    g.pm = pm;
    g.kd = kd;
    g.tile = tile;
    g.cnt = cnt;
    st->emitted += (double)pm->emitted;
    sched_for(pool, sched_tile_count(st->w, st->h, tile), gather_job, &g);
}
