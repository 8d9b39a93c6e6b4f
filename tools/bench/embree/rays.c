/* rays.c -- the ray sets of the Embree comparison (see rays.h). */
#include <math.h>
#include <stdlib.h>

#include "rays.h"
#include "rng.h"

#define ERAYS_RES 512
#define ERAYS_TILE 8

const char *const erays_name[ERAYS_NSETS] = {"primary", "incoherent", "shadow"};

real erays_eps(const struct scene *s)
{
    vec3 lo, hi;
    scene_bounds(s, &lo, &hi);
    return R(1e-5) * v3_len(v3_sub(hi, lo));
}

/* Pixel of primary ray i: 8 x 8 tiles, tiles and pixels in scanline order. */
static void erays_pixel(size_t i, int *px, int *py)
{
    size_t k = i % ((size_t)ERAYS_RES * ERAYS_RES), per = ERAYS_TILE * ERAYS_TILE;
    size_t tile = k / per, in = k % per, across = ERAYS_RES / ERAYS_TILE;
    *px = (int)(tile % across * ERAYS_TILE + in % ERAYS_TILE);
    *py = (int)(tile / across * ERAYS_TILE + in / ERAYS_TILE);
}

static void erays_primary(const struct scene_camera *cam, struct erays_ray *rays, size_t n)
{
    vec3 fwd = v3_norm(v3_sub(cam->look, cam->eye));
    vec3 right = v3_norm(v3_cross(fwd, cam->up)), up = v3_cross(right, fwd);
    real h = (real)rm_tan(0.5 * (double)cam->fov_deg * MCPM_PI / 180);
    size_t i;
    for (i = 0; i < n; i++) {
        struct rng g = rng_make(11, RNG_STREAM_BENCH, ERAYS_PRIMARY, i);
        int px, py;
        real sx, sy;
        erays_pixel(i, &px, &py);
        sx = (2 * ((real)px + rng_uniform(&g)) / ERAYS_RES - 1) * h;
        sy = (1 - 2 * ((real)py + rng_uniform(&g)) / ERAYS_RES) * h;
        rays[i].r.o = cam->eye;
        rays[i].r.d = v3_norm(v3_madd(v3_madd(fwd, right, sx), up, sy));
        rays[i].tmax = (real)INFINITY;
    }
}

/* Running sums of triangle area, for drawing a triangle by its area. */
struct erays_area {
    const struct scene *s;
    double *sum;
};

static int erays_area_init(struct erays_area *a, const struct scene *s)
{
    double acc = 0;
    int t;
    a->s = s;
    a->sum = malloc(sizeof(double) * (size_t)(s->ntris > 0 ? s->ntris : 1));
    if (!a->sum)
        return -1;
    for (t = 0; t < s->ntris; t++)
        a->sum[t] = acc += (double)scene_tri_area(s, t);
    return acc > 0 ? 0 : -1;
}

/* A uniform point p of the surface and its front-face normal n. */
static void erays_point(const struct erays_area *a, struct rng *g, vec3 *p, vec3 *n)
{
    const struct scene *s = a->s;
    double x = rng_uniform_d(g) * a->sum[s->ntris - 1];
    int lo = 0, hi = s->ntris - 1;
    real r1, r2;
    vec3 v0, v1, v2;
    while (lo < hi) { /* the first triangle whose running sum exceeds x */
        int mid = lo + (hi - lo) / 2;
        if (a->sum[mid] > x)
            hi = mid;
        else
            lo = mid + 1;
    }
    v0 = s->verts[s->tris[lo].v[0]];
    v1 = s->verts[s->tris[lo].v[1]];
    v2 = s->verts[s->tris[lo].v[2]];
    r1 = r_sqrt(rng_uniform(g));
    r2 = rng_uniform(g);
    *p = v3_add(v3_scale(v0, 1 - r1), v3_add(v3_scale(v1, r1 * (1 - r2)), v3_scale(v2, r1 * r2)));
    *n = scene_tri_normal(s, lo);
}

static void erays_incoherent(const struct erays_area *a, real eps, struct erays_ray *rays, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        struct rng g = rng_make(12, RNG_STREAM_BENCH, ERAYS_INCOHERENT, i);
        vec3 p, nn;
        real u, phi, s;
        erays_point(a, &g, &p, &nn);
        u = rng_uniform(&g);
        phi = 2 * R_PI * rng_uniform(&g);
        s = r_sqrt(u);
        rays[i].r.o = v3_madd(p, nn, eps);
        rays[i].r.d = v3_norm(v3_from_local(nn, v3(s * r_cos(phi), s * r_sin(phi), r_sqrt(r_fmax(0, 1 - u)))));
        rays[i].tmax = (real)INFINITY;
    }
}

static double erays_shadow(const struct erays_area *a, real eps, struct erays_ray *rays, size_t n)
{
    size_t i, drawn = 0;
    for (i = 0; i < n; i++) {
        struct rng g = rng_make(13, RNG_STREAM_BENCH, ERAYS_SHADOW, i);
        vec3 p1, n1, p2, n2, d;
        real len;
        do {
            if (++drawn > 1000 * (i + 1))
                return -1; /* nothing faces anything */
            erays_point(a, &g, &p1, &n1);
            erays_point(a, &g, &p2, &n2);
            d = v3_sub(p2, p1);
        } while (!(v3_dot(n1, d) > 0 && v3_dot(n2, d) < 0));
        p1 = v3_madd(p1, n1, eps);
        d = v3_sub(v3_madd(p2, n2, eps), p1);
        len = v3_len(d);
        rays[i].r.o = p1;
        rays[i].r.d = v3_scale(d, 1 / len);
        rays[i].tmax = len - eps;
    }
    return (double)n / (double)drawn;
}

double erays_make(int set, const struct scene *s, struct erays_ray *rays, size_t n)
{
    struct erays_area a;
    double kept = 1;
    if (set == ERAYS_PRIMARY) {
        erays_primary(&s->camera, rays, n);
        return 1;
    }
    if (erays_area_init(&a, s) < 0) {
        free(a.sum);
        return -1;
    }
    if (set == ERAYS_INCOHERENT)
        erays_incoherent(&a, erays_eps(s), rays, n);
    else
        kept = erays_shadow(&a, erays_eps(s), rays, n);
    free(a.sum);
    return kept;
}
