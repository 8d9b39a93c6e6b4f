/* diff.c -- see diff.h.
 *
 * Each function does the same algebra twice, for x and for y; the state
 * is four vectors and the primary ray's cross-section a0, all in units of
 * one pixel's footprint at unit distance (camera_ray_diff), so a0 is
 * about 1 whatever the resolution.
 */
#include "diff.h"

void diff_camera(struct diff *df, const struct camera *c, real px, real py)
{
    struct ray r = camera_ray(c, px, py);
    camera_ray_diff(c, px, py, &df->ddx, &df->ddy);
    df->dpx = df->dpy = v3(0, 0, 0);
    df->a0 = r_fabs(v3_dot(r.d, v3_cross(df->ddx, df->ddy)));
}

/* dP' = dP + t dD + dt D, dt = -(dP + t dD).N / (D.N) [Igehy 1999, Eq. 10, 12]. */
static vec3 transfer(vec3 dp, vec3 dd, vec3 d, real t, vec3 n)
{
    vec3 q = v3_madd(dp, dd, t);
    return v3_madd(q, d, -v3_dot(q, n) / v3_dot(d, n));
}

void diff_transfer(struct diff *df, vec3 d, const struct path_vertex *v)
{
    df->dpx = transfer(df->dpx, df->ddx, d, v->t, v->n);
    df->dpy = transfer(df->dpy, df->ddy, d, v->t, v->n);
}

/* The derivative of the interpolated shading normal ns = N / |N|, N =
 * n0 + u (n1 - n0) + v (n2 - n0), along dp in the triangle's plane:
 * dp = a e1 + b e2 gives dN = a (n1 - n0) + b (n2 - n0), and dns =
 * (dN - ns (ns.dN)) / |N| [Igehy 1999, §3.3], with ns's sign. */
static vec3 smooth_normal_diff(const struct scene *s, const struct path_vertex *v, vec3 dp)
{
    const int *vi = s->tris[v->prim].v, *k = s->tri_vn[v->prim].n;
    const vec3 *q = s->verts, *n = s->normals;
    vec3 e1 = v3_sub(q[vi[1]], q[vi[0]]), e2 = v3_sub(q[vi[2]], q[vi[0]]), dN, N;
    real d11 = v3_dot(e1, e1), d12 = v3_dot(e1, e2), d22 = v3_dot(e2, e2);
    real det = d11 * d22 - d12 * d12, p1 = v3_dot(dp, e1), p2 = v3_dot(dp, e2), len;
    N = v3_add(v3_add(v3_scale(n[k[0]], 1 - v->bu - v->bv), v3_scale(n[k[1]], v->bu)),
               v3_scale(n[k[2]], v->bv));
    len = v3_len(N);
    if (!(det > 0) || !(len > 0))
        return v3(0, 0, 0);
    dN = v3_add(v3_scale(v3_sub(n[k[1]], n[k[0]]), (d22 * p1 - d12 * p2) / det),
                v3_scale(v3_sub(n[k[2]], n[k[0]]), (d11 * p2 - d12 * p1) / det));
    if (v3_dot(N, v->sh.ns) < 0) /* ns was turned to the geometric front */
        dN = v3_neg(dN);
    return v3_scale(v3_madd(dN, v->sh.ns, -v3_dot(v->sh.ns, dN)), 1 / len);
}

/* The derivative of the unit normal along dp: dp / r on a sphere of radius
 * r, whose outward normal (P - centre) / r is v->n (bvh_surface); on a
 * triangle that of its shading normal (0 if flat). */
static vec3 normal_diff(const struct scene *s, const struct path_vertex *v, vec3 dp)
{
    if (v->prim < s->ntris)
        return v->sh.smooth ? smooth_normal_diff(s, v, dp) : v3(0, 0, 0);
    return v3_scale(dp, 1 / s->spheres[v->prim - s->ntris].radius);
}

/* The new direction's derivative, from the incoming direction's derivative
 * dd and the normal's dn (both for the same image axis).  n is the normal
 * on wo's side, c = wo.n; eta = 0 for a reflection, else eta_o / eta_t. */
static vec3 scatter(vec3 dd, vec3 dn, vec3 wo, vec3 n, vec3 wi, real eta)
{
    vec3 dwo = v3_neg(dd);
    real c = v3_dot(wo, n), dc = v3_dot(dwo, n) + v3_dot(wo, dn);
    if (eta == 0) /* R = -wo + 2 c n */
        return v3_add(v3_neg(dwo), v3_add(v3_scale(dn, 2 * c), v3_scale(n, 2 * dc)));
    {
        /* T = -eta wo + mu n, mu = eta c - c_t; c_t^2 = 1 - eta^2 (1 - c^2)
         * gives dc_t = eta^2 c dc / c_t */
        real ct = -v3_dot(wi, n), mu = eta * c - ct;
        real dmu = (eta - eta * eta * c / ct) * dc;
        return v3_add(v3_scale(dwo, -eta), v3_add(v3_scale(dn, mu), v3_scale(n, dmu)));
    }
}

void diff_scatter(struct diff *df, const struct scene *s, const struct path_vertex *v, vec3 wi)
{
    vec3 dnx = normal_diff(s, v, df->dpx), dny = normal_diff(s, v, df->dpy), nf = v->nf;
    real eta = 0;
    if (v->sh.smooth) /* the shading normal scattered wi */
        nf = v3_dot(v->nf, v->n) < 0 ? v3_neg(v->sh.ns) : v->sh.ns;
    if (v3_dot(v->nf, v->n) < 0) { /* the normal turned to wo's side turns its derivative */
        dnx = v3_neg(dnx);
        dny = v3_neg(dny);
    }
    if (v3_dot(wi, v->nf) < 0) /* refraction; wo is outside when nf is the front normal */
        eta = v3_dot(v->nf, v->n) > 0 ? 1 / v->m->ior : v->m->ior;
    df->ddx = scatter(df->ddx, dnx, v->wo, nf, wi, eta);
    df->ddy = scatter(df->ddy, dny, v->wo, nf, wi, eta);
}

real diff_distance(const struct diff *df, vec3 d)
{
    /* the cross-section perpendicular to d: the part of dpx x dpy along d */
    real a = r_fabs(v3_dot(d, v3_cross(df->dpx, df->dpy)));
    return r_sqrt(a / df->a0);
}
