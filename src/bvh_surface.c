/* bvh_surface.c -- bvh_surface of bvh.h: the hit point, its normal and
 * the bound on its error that v3_offset_origin moves secondary rays by.
 *
 * The point is computed where its error is small, in double, and rounded
 * once to `real`: a triangle's from the ray and the plane of its vertices
 * (bvh_plane_hit, shared with bvh.c's triangle test; not from the
 * barycentrics, which carry an ulp of 1 times the edges), a sphere's from
 * the ray, reprojected from the centre.  Its bound is that rounding plus a
 * few ulps of double of the geometry: 1e-7 units near the origin on a
 * floor of half-size 1e7 or a ground sphere of radius 1e6, where a float
 * evaluation's gamma(5) (|c| + r) is a unit (tests/oracle/test_stability.c).
 */
#include "bvh_impl.h"

/* The triangle hit of ray r at the plane of its vertices: p = o + t d
 * with t = N / D from bvh_plane_hit, so that the point is where the ray
 * really crosses (from the barycentrics of a floor of half-size 1e7 it
 * lands units off, since (u, v) carry an ulp of 1 times the edges) and
 * on the plane to double precision.  Its error off the plane is that of
 * N and D and of o + t d (bvh_plane_hit's derivation), at most
 * V3_D_ERR k (|p0 - o|_1 + 2 t + |o|), plus the rounding of p to `real`;
 * the ray's own t is not used. */
static void bvh_surface_tri(const struct scene *s, const struct ray *r, const struct bvh_hit *h, vec3 *p,
                            real *perr)
{
    const int *vi = s->tris[h->prim].v;
    real q[9], o[3], d[3];
    double pd[3], t = 0;
    struct bvh_plane pl;
    int i;
    for (i = 0; i < 3; i++) {
        q[i] = v3_get(s->verts[vi[0]], i);
        q[3 + i] = v3_get(s->verts[vi[1]], i);
        q[6 + i] = v3_get(s->verts[vi[2]], i);
        o[i] = v3_get(r->o, i);
        d[i] = v3_get(r->d, i);
    }
    bvh_plane_hit(q, o, d, &pl);
    if (pl.D != 0)
        t = pl.N / pl.D;
    for (i = 0; i < 3; i++) /* a ray in the plane (D = 0): the barycentric point */
        pd[i] = pl.D != 0 ? (double)o[i] + t * (double)d[i]
                          : (double)q[i] + (double)h->u * ((double)q[3 + i] - (double)q[i]) +
                                (double)h->v * ((double)q[6 + i] - (double)q[i]);
    *p = v3((real)pd[0], (real)pd[1], (real)pd[2]);
    *perr = (REAL_EPSILON / 2) * v3_max_abs(*p) +
            (real)(V3_D_ERR * pl.k *
                   (pl.a1 + 2 * fabs(t) + (double)v3_max_abs(r->o) + (double)v3_max_abs(*p)));
}

/* The sphere hit: o + t d in double, reprojected onto the sphere there,
 * c + r (w / |w|) with w = o + t d - c [Pharr et al. 2016, §3.9.4]: on it
 * to a few ulps of double of |c| + r, plus the rounding of p to `real`. */
static void bvh_surface_sph(const struct scene *s, const struct ray *r, const struct bvh_hit *h, vec3 *p,
                            vec3 *n, real *perr)
{
    const struct scene_sphere *sp = &s->spheres[h->prim - s->ntris];
    double w[3], len = 0;
    int i;
    for (i = 0; i < 3; i++) {
        w[i] = (double)v3_get(r->o, i) + (double)h->t * (double)v3_get(r->d, i) - (double)v3_get(sp->center, i);
        len += w[i] * w[i];
    }
    len = sqrt(len);
    if (!(len > 0)) {
        w[0] = w[1] = 0;
        w[2] = len = 1;
    }
    for (i = 0; i < 3; i++)
        w[i] = w[i] / len;
    *n = v3((real)w[0], (real)w[1], (real)w[2]);
    *p = v3((real)((double)sp->center.x + (double)sp->radius * w[0]),
            (real)((double)sp->center.y + (double)sp->radius * w[1]),
            (real)((double)sp->center.z + (double)sp->radius * w[2]));
    *perr = (REAL_EPSILON / 2) * v3_max_abs(*p) +
            (real)(V3_D_ERR * ((double)v3_max_abs(sp->center) + (double)sp->radius));
}

void bvh_surface(const struct scene *s, const struct ray *r, const struct bvh_hit *h, vec3 *p, vec3 *n,
                 real *perr)
{
    if (h->prim < s->ntris) {
        const int *vi = s->tris[h->prim].v;
        vec3 p0 = s->verts[vi[0]], p1 = s->verts[vi[1]], p2 = s->verts[vi[2]];
        *n = v3_norm_big(v3_cross(v3_sub(p1, p0), v3_sub(p2, p0)));
        bvh_surface_tri(s, r, h, p, perr);
    } else {
        bvh_surface_sph(s, r, h, p, n, perr);
    }
}
