/* vec.h -- 3-vectors, rays, orthonormal frames, robust ray-origin offsets.
 *
 * What it does: the small vector algebra every other module speaks.  All
 * functions are pure and inline; names carry the `v3_` prefix (module vec).
 * `v3_offset_origin` is the one place that decides how a secondary ray
 * leaves a surface without re-hitting it: it moves the point along the
 * geometric normal by a floating-point error bound of the computed hit
 * point (which the caller gets from bvh_surface or light_sample_point),
 * never by a scene-scale epsilon, so a scene translated or scaled (1e-6 ..
 * 1e9, tests/oracle/test_bias.c; floors of half-size 1e12, tests/oracle/test_stability.c)
 * renders the same image [Pharr et al. 2016, §3.9; Wächter &
 * Binder, "A Fast and Robust Method for Avoiding Self-Intersection", Ray
 * Tracing Gems 2019, ch. 6].
 *
 * Thread-safety: pure functions.
 */
#ifndef MCPM_VEC_H
#define MCPM_VEC_H

#include "port.h"

typedef struct {
    real x, y, z;
} vec3;

struct ray {
    vec3 o; /* origin */
    vec3 d; /* direction; unit length unless a function says otherwise */
};

MCPM_INLINE vec3 v3(real x, real y, real z)
{
    vec3 r;
    r.x = x;
    r.y = y;
    r.z = z;
    return r;
}
MCPM_INLINE vec3 v3_add(vec3 a, vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
MCPM_INLINE vec3 v3_sub(vec3 a, vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
MCPM_INLINE vec3 v3_mul(vec3 a, vec3 b) { return v3(a.x * b.x, a.y * b.y, a.z * b.z); }
MCPM_INLINE vec3 v3_scale(vec3 a, real s) { return v3(a.x * s, a.y * s, a.z * s); }
MCPM_INLINE vec3 v3_neg(vec3 a) { return v3(-a.x, -a.y, -a.z); }
MCPM_INLINE real v3_dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
MCPM_INLINE vec3 v3_cross(vec3 a, vec3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
MCPM_INLINE real v3_len(vec3 a) { return r_sqrt(v3_dot(a, a)); }
MCPM_INLINE vec3 v3_norm(vec3 a)
{
    real l = v3_len(a);
    return l > 0 ? v3_scale(a, 1 / l) : a;
}
MCPM_INLINE vec3 v3_min(vec3 a, vec3 b)
{
    return v3(a.x < b.x ? a.x : b.x, a.y < b.y ? a.y : b.y, a.z < b.z ? a.z : b.z);
}
MCPM_INLINE vec3 v3_max(vec3 a, vec3 b)
{
    return v3(a.x > b.x ? a.x : b.x, a.y > b.y ? a.y : b.y, a.z > b.z ? a.z : b.z);
}
MCPM_INLINE real v3_get(vec3 a, int axis) { return axis == 0 ? a.x : axis == 1 ? a.y : a.z; }
MCPM_INLINE real v3_max_comp(vec3 a)
{
    real m = a.x > a.y ? a.x : a.y;
    return m > a.z ? m : a.z;
}
MCPM_INLINE real v3_max_abs(vec3 a) { return v3_max_comp(v3(r_fabs(a.x), r_fabs(a.y), r_fabs(a.z))); }
/* v3_norm for vectors whose squared length may overflow or underflow
 * (cross products of long or short edges): when |a|^2 leaves [1e-30,
 * 1e30] (in float: ~1e-15 .. 1e15 edges), scaled by 1/max|a_i| first. */
MCPM_INLINE vec3 v3_norm_big(vec3 a)
{
    real d = v3_dot(a, a), m;
    if (d > R(1e-30) && d < R(1e30))
        return v3_scale(a, 1 / r_sqrt(d));
    m = v3_max_abs(a);
    return m > 0 ? v3_norm(v3_scale(a, 1 / m)) : a;
}
MCPM_INLINE vec3 v3_madd(vec3 a, vec3 b, real s) { return v3(a.x + b.x * s, a.y + b.y * s, a.z + b.z * s); }
MCPM_INLINE int v3_is_zero(vec3 a) { return a.x == 0 && a.y == 0 && a.z == 0; }
MCPM_INLINE int v3_isfinite(vec3 a) { return r_isfinite(a.x) && r_isfinite(a.y) && r_isfinite(a.z); }
/* Luminance-like average used for Russian roulette and power estimates. */
MCPM_INLINE real v3_avg(vec3 a) { return (a.x + a.y + a.z) * (R(1.0) / 3); }

/* Build an orthonormal basis (t, b) around unit n [Duff et al. 2017,
 * "Building an Orthonormal Basis, Revisited"]. */
MCPM_INLINE void v3_frame(vec3 n, vec3 *t, vec3 *b)
{
    real sign = n.z >= 0 ? R(1.0) : R(-1.0);
    real a = -1 / (sign + n.z);
    real c = n.x * n.y * a;
    *t = v3(1 + sign * n.x * n.x * a, sign * c, -sign * n.x);
    *b = v3(c, sign + n.y * n.y * a, -n.y);
}
/* Local (x,y,z) in the frame of unit n -> world. */
MCPM_INLINE vec3 v3_from_local(vec3 n, vec3 l)
{
    vec3 t, b;
    v3_frame(n, &t, &b);
    return v3(t.x * l.x + b.x * l.y + n.x * l.z, t.y * l.x + b.y * l.y + n.y * l.z,
              t.z * l.x + b.z * l.y + n.z * l.z);
}

/* gamma(n) = n u / (1 - n u), u = REAL_EPSILON / 2: a bound on the relative
 * error of n successive roundings [Higham 2002, §3.1; Pharr et al. 2016,
 * §3.9.1].  Used to bound the error of a computed hit point. */
#define V3_GAMMA(n) ((real)(n) * (REAL_EPSILON / 2) / (1 - (real)(n) * (REAL_EPSILON / 2)))

/* 8 units of roundoff of double, 2^-50: twice the bound on the relative
 * error of the few roundings of a hit point or plane distance evaluated in
 * double (bvh.c's bvh_plane_hit and bvh_surface, light_sample_point),
 * which is then rounded once to `real`. */
#define V3_D_ERR (4 * DBL_EPSILON)

/* Move p off its surface to the side the unit direction `side` points to
 * (the geometric normal flipped toward the outgoing ray).  perr bounds the
 * error of p that leaving must clear: its rounding to `real` in each
 * coordinate plus its distance from the true surface (bvh_surface and
 * light_sample_point compute p in double, where that distance is a few
 * ulps of double of the geometry, and round once, so perr is about an ulp
 * of |p|: 1e-7 near the origin on a floor of half-size 1e12 or a ground
 * sphere of radius 1e7, not the unit a float gamma(5) (|c| + r) makes
 * there).  The offset along `side` is twice the largest projection of
 * that error box onto the normal, sum_i |n_i| perr [Pharr et al. 2016,
 * §3.9.5, "OffsetRayOrigin"], plus the rounding of the addition itself
 * (an ulp of max|p_i|, which pbrt does with nextafter) and the smallest
 * normal number so p = 0 moves.  The factor 2 is margin; the next
 * intersection test's own error in t, which on long slivers or far
 * vertices exceeds any offset of this size, is handled there
 * (bvh_tri_untrusted decides such a hit again in double), so no self-hit
 * in 10^6 diffuse rays remains (tests/oracle/test_bias.c).  Where an ulp of |p|
 * is not small against the distance to the next vertex (a scene far from
 * the origin), the PT pass counts the segment (path_imprecise). */
/* The error bound of a point b0 p0 + b1 p1 + b2 p2 (b_i in [0,1]) computed
 * in `real` from the triangle's vertices: a few roundings of the vertex
 * magnitudes (render.c's probes of emitters). */
MCPM_INLINE real v3_bary_err(vec3 p0, vec3 p1, vec3 p2)
{
    return V3_GAMMA(6) * (v3_max_abs(p0) + v3_max_abs(p1) + v3_max_abs(p2));
}

MCPM_INLINE vec3 v3_offset_origin(vec3 p, real perr, vec3 side)
{
    real nl1 = r_fabs(side.x) + r_fabs(side.y) + r_fabs(side.z);
    real d = 2 * (perr + v3_max_abs(p) * REAL_EPSILON) * nl1 + (real)FLT_MIN;
    return v3_madd(p, side, d);
}

#endif
