/* rays.c -- see rays.h. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rays.h"
#include "rmath.h"
#include "vec.h"

const char *const rb_set_name[RB_NSETS] = {"primary", "incoherent", "shadow"};

/* ---- ray generation (the ray sets of rays_bench, docs/performance.md) ---- */

/* Primary ray i: frame i / (W H); 8x8 tiles in scanline order.  The basis
 * is rays_bench's (right = fwd x up, so +x is on the image's left for the
 * Cornell camera, as in the original data set). */
void rb_gen_primary(struct rb_ray *rays, size_t n, const struct scene_camera *cam)
{
    vec3 eye = cam->eye, fwd = v3_norm(v3_sub(cam->look, cam->eye));
    vec3 right = v3_norm(v3_cross(fwd, cam->up));
    vec3 up = v3_cross(right, fwd);
    real h = r_tan(R(0.5) * cam->fov_deg * R_PI / 180), w = h * (real)RB_W / (real)RB_H;
    size_t i;
    for (i = 0; i < n; i++) {
        struct rng g = rng_make(1, RNG_STREAM_BENCH, RB_PRIMARY, i);
        size_t k = i % ((size_t)RB_W * RB_H), tile = k / (RB_TILE * RB_TILE), in = k % (RB_TILE * RB_TILE);
        int px = (int)((tile % (RB_W / RB_TILE)) * RB_TILE + in % RB_TILE);
        int py = (int)((tile / (RB_W / RB_TILE)) * RB_TILE + in / RB_TILE);
        real sx = ((real)px + rng_uniform(&g)) / (real)RB_W * 2 - 1;
        real sy = 1 - ((real)py + rng_uniform(&g)) / (real)RB_H * 2;
        rays[i].r.o = eye;
        rays[i].r.d = v3_norm(v3_add(fwd, v3_add(v3_scale(right, sx * w), v3_scale(up, sy * h))));
        rays[i].tmax = (real)INFINITY;
    }
}

int rb_sampler_init(struct rb_sampler *sm, const struct scene *s)
{
    int i;
    sm->s = s;
    sm->n = scene_nprims(s);
    sm->total = 0;
    sm->cdf = malloc(sizeof(double) * (size_t)(sm->n ? sm->n : 1));
    if (!sm->cdf)
        return -1;
    for (i = 0; i < sm->n; i++) {
        double r = i < s->ntris ? 0 : (double)s->spheres[i - s->ntris].radius;
        sm->total += i < s->ntris ? (double)scene_tri_area(s, i) : 4 * MCPM_PI * r * r;
        sm->cdf[i] = sm->total;
    }
    return sm->total > 0 ? 0 : -1;
}

static void rb_sample(const struct rb_sampler *sm, struct rng *g, vec3 *p, vec3 *n)
{
    double u = rng_uniform_d(g) * sm->total;
    int lo = 0, hi = sm->n - 1;
    while (lo < hi) { /* first i with cdf[i] > u */
        int mid = lo + (hi - lo) / 2;
        if (sm->cdf[mid] > u)
            hi = mid;
        else
            lo = mid + 1;
    }
    if (lo < sm->s->ntris) {
        const int *v = sm->s->tris[lo].v;
        vec3 a = sm->s->verts[v[0]], b = sm->s->verts[v[1]], c = sm->s->verts[v[2]];
        real su = r_sqrt(rng_uniform(g)), r2 = rng_uniform(g);
        *p = v3_add(v3_scale(a, 1 - su), v3_add(v3_scale(b, su * (1 - r2)), v3_scale(c, su * r2)));
        *n = scene_tri_normal(sm->s, lo);
    } else {
        const struct scene_sphere *sp = &sm->s->spheres[lo - sm->s->ntris];
        real z = 1 - 2 * rng_uniform(g), ph = 2 * R_PI * rng_uniform(g), rr = r_sqrt(r_fmax(0, 1 - z * z));
        *n = v3(rr * r_cos(ph), rr * r_sin(ph), z);
        *p = v3_madd(sp->center, *n, sp->radius);
    }
}

void rb_gen_incoherent(struct rb_ray *rays, size_t n, const struct rb_sampler *sm, real eps)
{
    size_t i;
    for (i = 0; i < n; i++) {
        struct rng g = rng_make(2, RNG_STREAM_BENCH, RB_INCOHERENT, i);
        vec3 p, nn;
        real u1, ph;
        rb_sample(sm, &g, &p, &nn);
        u1 = rng_uniform(&g);
        ph = 2 * R_PI * rng_uniform(&g);
        rays[i].r.o = v3_madd(p, nn, eps);
        rays[i].r.d = v3_norm(
            v3_from_local(nn, v3(r_sqrt(u1) * r_cos(ph), r_sqrt(u1) * r_sin(ph), r_sqrt(r_fmax(0, 1 - u1)))));
        rays[i].tmax = (real)INFINITY;
    }
}

/* Returns the acceptance rate of the facing test (0 if it never passes). */
double rb_gen_shadow(struct rb_ray *rays, size_t n, const struct rb_sampler *sm, real eps)
{
    size_t i, tries = 0;
    for (i = 0; i < n; i++) {
        struct rng g = rng_make(3, RNG_STREAM_BENCH, RB_SHADOW, i);
        vec3 p1, n1, p2, n2, o, d;
        real len;
        for (;;) {
            if (++tries > 1000 * (i + 1))
                return 0;
            rb_sample(sm, &g, &p1, &n1);
            rb_sample(sm, &g, &p2, &n2);
            d = v3_sub(p2, p1);
            if (v3_dot(n1, d) > 0 && v3_dot(n2, d) < 0)
                break;
        }
        o = v3_madd(p1, n1, eps);
        d = v3_sub(v3_madd(p2, n2, eps), o);
        len = v3_len(d);
        rays[i].r.o = o;
        rays[i].r.d = v3_scale(d, 1 / len);
        rays[i].tmax = len - eps;
    }
    return (double)n / (double)tries;
}

/* ---- replay of rays_bench --dump-rays files ---- */

static uint32_t rb_le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static float rb_lef(const unsigned char *p)
{
    uint32_t u = rb_le32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

/* Read n records of rec bytes from DIR/NAME_SET.EXT into a malloc'd buffer. */
static unsigned char *rb_read_dump(const char *dir, const char *name, int set, const char *ext, size_t n,
                                   size_t rec)
{
    size_t len = strlen(dir) + strlen(name) + strlen(rb_set_name[set]) + strlen(ext) + 4;
    char *path = malloc(len); /* no fixed buffer: a cut-short name is another file */
    unsigned char *buf;
    FILE *fp;
    size_t got;
    if (!path)
        return NULL;
    snprintf(path, len, "%s/%s_%s.%s", dir, name, rb_set_name[set], ext);
    fp = fopen(path, "rb");
    free(path);
    if (!fp)
        return NULL;
    buf = malloc(n * rec);
    got = buf ? fread(buf, rec, n, fp) : 0;
    fclose(fp);
    if (got != n) {
        free(buf);
        return NULL;
    }
    return buf;
}

int rb_replay_rays(struct rb_ray *rays, size_t n, const char *dir, const char *name, int set)
{
    unsigned char *b = rb_read_dump(dir, name, set, "rays", n, 32);
    size_t i;
    if (!b)
        return -1;
    for (i = 0; i < n; i++) {
        const unsigned char *p = b + 32 * i;
        rays[i].r.o = v3((real)rb_lef(p), (real)rb_lef(p + 4), (real)rb_lef(p + 8));
        rays[i].r.d = v3((real)rb_lef(p + 16), (real)rb_lef(p + 20), (real)rb_lef(p + 24));
        rays[i].tmax = (real)rb_lef(p + 28);
    }
    free(b);
    return 0;
}

/* Compare with Embree's answers: print how many differ. */
void rb_replay_check(const struct rb_res *res, size_t n, const char *dir, const char *name, int set)
{
    unsigned char *b = rb_read_dump(dir, name, set, "hits", n, 8);
    size_t i, hitmiss = 0, prim = 0, far = 0;
    double maxrel = 0;
    if (!b) {
        printf("    %-10s replay: no %s/%s_%s.hits\n", rb_set_name[set], dir, name, rb_set_name[set]);
        return;
    }
    for (i = 0; i < n; i++) {
        float et = rb_lef(b + 8 * i);
        uint32_t ep = rb_le32(b + 8 * i + 4);
        int ehit = set == RB_SHADOW ? ep == 1 : ep != 0xFFFFFFFFu;
        int ohit = set == RB_SHADOW ? res[i].prim == 1 : res[i].prim >= 0;
        if (ehit != ohit) {
            hitmiss++;
        } else if (ohit && set != RB_SHADOW) {
            if ((uint32_t)res[i].prim != ep) {
                prim++;
            } else {
                double rel = (double)res[i].t / (double)et - 1;
                rel = rel < 0 ? -rel : rel;
                maxrel = rel > maxrel ? rel : maxrel;
                far += rel > 1e-5;
            }
        }
    }
    printf(
        "    %-10s vs Embree: %lu hit/miss differ, %lu other prim; |t/t_embree - 1| max %.2g, > 1e-5 on %lu"
        " (of %lu rays)\n",
        rb_set_name[set], (unsigned long)hitmiss, (unsigned long)prim, maxrel, (unsigned long)far,
        (unsigned long)n);
    free(b);
}

