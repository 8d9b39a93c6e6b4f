/* sppm.c -- see sppm.h. */
#include <stdlib.h>
#include <string.h>

#include "bsdf.h"
#include "sppm.h"

int sppm_init(struct sppm_state *sppm, int w, int h, struct err *e)
{
    size_t n = (size_t)w * (size_t)h;
    memset(sppm, 0, sizeof *sppm);
    sppm->w = w;
    sppm->h = h;
    kd_init(&sppm->kd);
    sppm->px = calloc(n ? n : 1, sizeof *sppm->px);
    if (!sppm->px)
        return err_oom(e, NULL, 0, "the photon statistics", n * sizeof *sppm->px);
    return 0;
}

void sppm_free(struct sppm_state *sppm)
{
    free(sppm->px);
    free(sppm->pos);
    free(sppm->tph);
    kd_free(&sppm->kd);
    memset(sppm, 0, sizeof *sppm);
}

void sppm_update(struct sppm_pixel *px, double M, const double phi[3], double alpha)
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

void sppm_update_global(struct sppm_pixel *px, double M, const double phi[3], double R2)
{
    int c;
    px->N += M;
    px->R2 = 1;
    for (c = 0; c < 3; c++)
        px->tau[c] += phi[c] / R2;
}

double sppm_global_shrink(int iteration, double alpha)
{
    double f = 1;
    int k;
    for (k = 1; k < iteration + 1; k++) /* iteration i + 1 of the paper's 1-based count */
        f *= (k + alpha) / (k + 1);
    return f;
}

void sppm_radiance(const struct sppm_pixel *px, double emitted, double out[3])
{
    int c;
    double den = emitted * MCPM_PI * px->R2;
    for (c = 0; c < 3; c++)
        out[c] = den > 0 ? px->tau[c] / den : 0;
}

/* Accumulator of one query (Eq. 4). */
struct gather_acc {
    const struct photon *ph;
    const struct scene_material *m;
    const struct pt_hitpoint *hp;
    struct bsdf_normals nrm; /* the hitpoint's, both on its side */
    double phi[3];
    double phi2[3]; /* the terms' squares, for the error bars (sppm_bars_hook) */
    double M;
};

/* i is a kd slot (kd_query_slots): a->ph is in slot order. */
static void visit(void *ctx, int i, real d2)
{
    struct gather_acc *a = ctx;
    const struct photon *p = &a->ph[i];
    vec3 f;
    double t[3];
    int c;
    (void)d2;
    if (v3_dot(p->n, a->hp->n) <= 0)
        return; /* arrived on the other side of the surface */
    f = bsdf_f(a->m, a->nrm, a->hp->wo, p->wi);
    a->M += 1;
    t[0] = (double)f.x * (double)p->flux.x;
    t[1] = (double)f.y * (double)p->flux.y;
    t[2] = (double)f.z * (double)p->flux.z;
    for (c = 0; c < 3; c++) {
        a->phi[c] += t[c];
        a->phi2[c] += t[c] * t[c];
    }
}

/* The gather works on blocks of SPPM_BLOCK x SPPM_BLOCK pixels of a tile:
 * one kd_query_box over the block's hitpoints (their box, the largest R^2)
 * lists the candidates, at most SPPM_CANDIDATES, and each pixel tests only
 * those, so the block's queries share one descent of the tree instead of
 * making one each (docs/performance.md, "The gather and stage scaling").
 * Every photon within a pixel's R is a
 * candidate (kd.h), so each pixel finds the same photons as its own
 * query; they are summed in the candidates' order, which depends on the
 * block's hitpoints only, never on the thread.  A block with more
 * candidates (an edge in depth, a large R) queries per pixel. */
#define SPPM_BLOCK 8
#define SPPM_CANDIDATES 64

struct gather_block {
    int n; /* candidates, or -1: query per pixel */
    int slot[SPPM_CANDIDATES];
};

/* The squared gather radius of pixel pix in this pass, 0 if it gathers
 * nothing.  Progressive: R_0 at the pixel's first hitpoint (radius.h),
 * then Eq. 2's.  Global: R_0 from this pass's own hitpoint distances,
 * times the pass's shrink factor (sppm.h). */
static double pixel_r2(const struct sppm_pass *g, size_t pix)
{
    struct sppm_pixel *px = &g->sppm->px[pix];
    double r;
    if (!g->hit[pix].valid)
        return 0;
    if (px->R2 > 0 && !g->global)
        return px->R2;
    r = radius_initial(g->radius, g->r0_dist[2 * pix], g->r0_dist[2 * pix + 1]);
    if (!(r > 0))
        return 0;
    if (g->global)
        return r * r * g->shrink;
    px->R2 = r * r;
    return px->R2;
}

static void gather_pixel(const struct sppm_pass *g, const struct gather_block *b, size_t pix,
                         double R2, struct sppm_counters *cnt)
{
    const struct pt_hitpoint *hp = &g->hit[pix];
    struct sppm_pixel *px = &g->sppm->px[pix];
    struct gather_acc a;
    real r2 = (real)R2;
    int k;
    a.ph = g->sppm->tph;
    a.m = &g->scene->mats[hp->mat];
    a.hp = hp;
    a.nrm = bsdf_flat(hp->n);
    a.nrm.ns = hp->ns;
    a.nrm.smooth = !(hp->ns.x == hp->n.x && hp->ns.y == hp->n.y && hp->ns.z == hp->n.z);
    for (k = 0; k < 3; k++)
        a.phi[k] = a.phi2[k] = 0;
    a.M = 0;
    if (b->n < 0)
        kd_query_slots(&g->sppm->kd, hp->p, r2, visit, &a);
    for (k = 0; k < b->n; k++) {
        real d2 = kd_dist2(g->sppm->kd.pos[b->slot[k]], hp->p);
        if (d2 <= r2)
            visit(&a, b->slot[k], d2);
    }
    for (k = 0; k < 3; k++) {
        double w = (double)v3_get(hp->weight, k);
        a.phi[k] *= w;
        a.phi2[k] *= w * w;
    }
    if (g->bars.add)
        g->bars.add(g->bars.ctx, pix, a.phi, a.phi2, (double)g->pm->emitted, R2);
    if (g->global)
        sppm_update_global(px, a.M, a.phi, R2);
    else
        sppm_update(px, a.M, a.phi, g->alpha);
    cnt->hitpoints++;
    cnt->photons_found += (uint64_t)a.M;
}

/* Gather the block [x0, x1) x [y0, y1). */
static void gather_block(const struct sppm_pass *g, int x0, int y0, int x1, int y1,
                         struct sppm_counters *cnt)
{
    struct gather_block b;
    vec3 lo = v3(0, 0, 0), hi = lo;
    real r2max = 0;
    int x, y, any = 0;
    size_t w = (size_t)g->sppm->w;
    for (y = y0; y < y1; y++)
        for (x = x0; x < x1; x++) {
            size_t pix = (size_t)y * w + (size_t)x;
            vec3 p = g->hit[pix].p;
            double r2 = pixel_r2(g, pix);
            if (!(r2 > 0))
                continue;
            lo = any ? v3_min(lo, p) : p;
            hi = any ? v3_max(hi, p) : p;
            r2max = (real)r2 > r2max ? (real)r2 : r2max;
            any = 1;
        }
    if (!any)
        return;
    b.n = kd_query_box(&g->sppm->kd, lo, hi, r2max, SPPM_CANDIDATES, b.slot);
    for (y = y0; y < y1; y++)
        for (x = x0; x < x1; x++) {
            size_t pix = (size_t)y * w + (size_t)x;
            double r2 = pixel_r2(g, pix);
            if (r2 > 0)
                gather_pixel(g, &b, pix, r2, cnt);
        }
}

static void gather_job(void *ctx, int job, int worker)
{
    const struct sppm_pass *g = ctx;
    struct sched_tile t = sched_tile_rect(g->sppm->w, g->sppm->h, g->tile, job);
    struct sppm_counters c = {0, 0}; /* on the stack: no shared cache line (pt.c) */
    int x, y;
    for (y = t.y0; y < t.y1; y += SPPM_BLOCK)
        for (x = t.x0; x < t.x1; x += SPPM_BLOCK)
            gather_block(g, x, y, x + SPPM_BLOCK < t.x1 ? x + SPPM_BLOCK : t.x1,
                         y + SPPM_BLOCK < t.y1 ? y + SPPM_BLOCK : t.y1, &c);
    sppm_counters_collect(&g->counters[worker], &c, 1);
}

/* The copies around the kd build, in fixed chunks on the pool. */
#define SPPM_COPY_CHUNK 8192

struct sppm_copy {
    struct sppm_state *sppm;
    const struct photon_map *pm;
};

static void copy_pos_job(void *ctx, int job, int worker)
{
    const struct sppm_copy *c = ctx;
    long i = (long)job * SPPM_COPY_CHUNK, end = i + SPPM_COPY_CHUNK;
    (void)worker;
    for (end = end < c->pm->n ? end : c->pm->n; i < end; i++)
        c->sppm->pos[i] = c->pm->ph[i].pos;
}

/* The photons in slot order: the gather then reads each one next to the
 * ones the same query reads, not at a random place in the photon map. */
static void copy_tree_job(void *ctx, int job, int worker)
{
    const struct sppm_copy *c = ctx;
    long i = (long)job * SPPM_COPY_CHUNK, end = i + SPPM_COPY_CHUNK;
    (void)worker;
    for (end = end < c->pm->n ? end : c->pm->n; i < end; i++)
        c->sppm->tph[i] = c->pm->ph[c->sppm->kd.index[i]];
}

/* Room for n positions and n photons. */
static int reserve_copies(struct sppm_state *sppm, long n, struct err *e)
{
    /* 1/8 headroom: passes stop at slightly different counts (the last
     * photon keeps all its deposits), memory must not creep upward */
    long cap = n + n / 8;
    if (n <= sppm->pos_cap)
        return 0;
    free(sppm->pos);
    free(sppm->tph);
    sppm->pos = malloc((size_t)cap * sizeof *sppm->pos);
    sppm->tph = malloc((size_t)cap * sizeof *sppm->tph);
    sppm->pos_cap = sppm->pos && sppm->tph ? cap : 0;
    if (!sppm->pos_cap)
        return err_oom(e, NULL, 0, "the photon copies", (size_t)cap * (sizeof *sppm->pos + sizeof *sppm->tph));
    return 0;
}

/* Index pm's photons: positions, kd-tree, photons in slot order. */
static int build_tree(struct sppm_state *sppm, const struct photon_map *pm, struct sched *pool,
                      struct err *e)
{
    struct sppm_copy c;
    int chunks = (int)((pm->n + SPPM_COPY_CHUNK - 1) / SPPM_COPY_CHUNK);
    double t0 = sched_seconds();
    c.sppm = sppm;
    c.pm = pm;
    if (reserve_copies(sppm, pm->n, e))
        return -1;
    sched_for(pool, chunks, copy_pos_job, &c);
    if (kd_build_pool(&sppm->kd, sppm->pos, (int)pm->n, pool, e))
        return -1;
    sched_for(pool, chunks, copy_tree_job, &c);
    sppm->seconds_kd_build += sched_seconds() - t0;
    return 0;
}

int sppm_run(const struct sppm_pass *gp, struct sched *pool, struct err *e)
{
    struct sppm_state *sppm = gp->sppm;
    if (build_tree(sppm, gp->pm, pool, e))
        return -1;
    sppm->emitted += (double)gp->pm->emitted;
    sched_for(pool, sched_tile_count(sppm->w, sppm->h, gp->tile), gather_job, (void *)gp);
    return 0;
}

void sppm_counters_collect(struct sppm_counters *total, struct sppm_counters *worker, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        total->hitpoints += worker[i].hitpoints;
        total->photons_found += worker[i].photons_found;
        memset(&worker[i], 0, sizeof worker[i]);
    }
}

size_t sppm_memory_bytes(const struct sppm_state *sppm)
{
    size_t np = (size_t)sppm->w * (size_t)sppm->h;
    return np * sizeof *sppm->px + kd_memory_bytes(&sppm->kd) +
           (size_t)sppm->pos_cap * (sizeof *sppm->pos + sizeof *sppm->tph);
}
