/* path.c -- see path.h. */
#include "path.h"

void path_start(struct path *pa, struct ray ray, enum bsdf_mode mode, int rr_depth)
{
    pa->ray = ray;
    pa->beta = v3(1, 1, 1);
    pa->eta2 = 1;
    pa->pdf = 0;
    pa->delta = 1;
    pa->depth = 0;
    pa->rr_depth = rr_depth;
    pa->mode = mode;
    pa->reach = 0;
}

int path_next(const struct scene *s, const struct bvh *b, const struct path *pa,
              struct path_vertex *v)
{
    struct bvh_hit h;
    if (!bvh_intersect(b, &pa->ray, REAL_MAX, &h))
        return 0;
    bvh_surface(s, &pa->ray, &h, &v->p, &v->n, &v->perr);
    v->wo = v3_neg(pa->ray.d);
    v->nf = v3_dot(v->n, v->wo) < 0 ? v3_neg(v->n) : v->n;
    v->sh = bsdf_flat(v->n);
    v->bu = h.u;
    v->bv = h.v;
    if (h.prim < s->ntri_vn) /* a triangle of a mesh with vertex normals */
        v->sh.smooth = scene_shading_normal(s, h.prim, h.u, h.v, v->n, &v->sh.ns);
    v->t = h.t;
    v->prim = h.prim;
    v->mat = scene_prim_mat(s, h.prim);
    v->m = &s->mats[v->mat];
    v->letter = bsdf_is_specular(v->m) ? PATH_S : PATH_D;
    return 1;
}

/* Take the sample bs at v: its weight, roulette (with u3) on what the
 * path will still carry, and the next ray; 0 when the path ends. */
static int path_take(struct path *pa, const struct path_vertex *v, const struct bsdf_sample *bs,
                     real u3)
{
    int k = pa->depth - pa->rr_depth;
    pa->beta = v3_mul(pa->beta, bs->weight);
    pa->eta2 *= bs->eta2;
    pa->depth++;
    /* roulette on what the path will still carry: without the eta^2
     * factors, which cancel on the way out of the glass (bsdf.h) */
    if (k >= 0 && !bsdf_roulette(v3_max_comp(pa->beta) / pa->eta2, k, u3, &pa->beta))
        return 0;
    pa->delta = bs->delta;
    pa->pdf = bs->pdf;
    /* leave the surface on the side of the new direction, by the hit's
     * own error bound [Pharr et al. 2016, §3.9.5] */
    pa->ray.o = v3_offset_origin(v->p, v->perr, v3_dot(v->n, bs->wi) > 0 ? v->n : v3_neg(v->n));
    pa->ray.d = bs->wi;
    pa->reach = v3_max_abs(v3_sub(pa->ray.o, v->p));
    return 1;
}

int path_scatter(struct path *pa, const struct path_vertex *v, struct rng *r)
{
    struct bsdf_sample bs;
    real u0 = rng_uniform(r), u1 = rng_uniform(r), u2 = rng_uniform(r), u3 = rng_uniform(r);
    if (!bsdf_sample(v->m, v->sh, v->wo, u0, u1, u2, pa->mode, &bs))
        return 0;
    return path_take(pa, v, &bs, u3);
}

int path_split(struct path *pa, struct path *other, const struct path_vertex *v, struct rng *r,
               struct rng *r_other, real *prob)
{
    struct bsdf_sample lobe[2];
    real u0 = rng_uniform(r), u1 = rng_uniform(r), u2 = rng_uniform(r), u3 = rng_uniform(r);
    int ok[2], live = 0;
    real F = bsdf_glass_split(v->m, v->sh, v->wo, pa->mode, lobe, ok);
    int refl = u0 < F; /* the lobe path_scatter would have chosen */
    (void)u1;
    (void)u2;
    *prob = F < 0 ? 0 : refl ? F : 1 - F;
    *other = *pa;
    if (ok[!refl])
        live |= path_take(other, v, &lobe[!refl], rng_uniform(r_other)) ? 2 : 0;
    if (ok[refl])
        live |= path_take(pa, v, &lobe[refl], u3) ? 1 : 0;
    return live;
}
