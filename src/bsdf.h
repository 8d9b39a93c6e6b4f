/* bsdf.h -- the three BSDFs (Lambertian, ideal mirror, smooth dielectric).
 *
 * What it does: samples and evaluates scattering at a surface vertex, and
 * says which letter the vertex is in Heckbert's path notation: `D` for the
 * non-delta Lambertian BSDF, `S` for the delta mirror and glass BSDFs
 * [Heckbert 1990; paper §3.1].  Directions follow pbrt's convention: `wo`
 * points away from the surface toward where the path came from (the eye
 * for camera paths, the light for photons), `wi` toward where it goes next.
 *
 * Transport modes.  For camera paths (BSDF_RADIANCE) a refraction from
 * the index eta_wo on wo's side into eta_wi on wi's side scales throughput
 * by (eta_wo/eta_wi)^2, because radiance is compressed into a smaller solid
 * angle inside the denser medium [Veach 1997, §5.2].  Photons carry flux
 * (BSDF_IMPORTANCE) and get no such factor.
 * A path that enters and leaves glass gets both factors; they cancel.
 *
 * Shading normals [Veach 1997, §5.3; docs/algorithm.md, "Shading
 * normals"].  A vertex has two normals (struct bsdf_normals): the
 * geometric ng decides every side -- which side wo and wi are on, inside
 * or outside the glass -- and the shading normal ns (a mesh's interpolated
 * vn) shapes the lobes and their cosines.  A direction whose side differs
 * between the two normals scatters nothing (f = 0: no light leaks through
 * the surface).  The BSDF so defined is not symmetric: photons
 * (BSDF_IMPORTANCE) scatter with its adjoint, the sample's weight times
 * |wo.ns| |wi.ng| / (|wo.ng| |wi.ns|), so that they and the eye paths
 * solve the same equation.  On a flat vertex (smooth = 0, ns = ng) every
 * function computes what it always did, bit for bit.
 *
 * Conventions: every BSDF here is two-sided (the side is taken from wo).
 * Delta BSDFs have eval = pdf = 0.  Thread-safety: pure functions.
 */
#ifndef MCPM_BSDF_H
#define MCPM_BSDF_H

#include "scene.h"

enum bsdf_mode { BSDF_RADIANCE = 0, BSDF_IMPORTANCE = 1 };

struct bsdf_sample {
    vec3 wi;      /* sampled direction, unit */
    vec3 weight;  /* f |cos(wi)| / pdf, including any Fresnel choice */
    real pdf;     /* solid-angle pdf; 0 for delta lobes */
    int delta;    /* 1 for mirror/glass lobes */
    real eta2;    /* the radiance factor (eta_o/eta_t)^2 included in weight: 1 unless a
                     refraction in BSDF_RADIANCE mode */
};

/* The normals of a surface vertex: ng, the unit geometric front normal;
 * ns, the unit shading normal, on ng's side (ns.ng > 0); smooth = 0 when
 * ns is ng. */
struct bsdf_normals {
    vec3 ng, ns;
    int smooth;
};

/* A flat vertex of geometric normal n. */
MCPM_INLINE struct bsdf_normals bsdf_flat(vec3 n)
{
    struct bsdf_normals b;
    b.ng = n;
    b.ns = n;
    b.smooth = 0;
    return b;
}

/* 1 if a vertex on this material is `S` (delta BSDF), 0 if `D`. */
MCPM_INLINE int bsdf_is_specular(const struct scene_material *m)
{
    return m->kind == MAT_MIRROR || m->kind == MAT_GLASS;
}

/* Sample wi given wo using the three uniforms u0, u1, u2.  Returns 0 when
 * the sample carries no energy (black albedo, grazing numerical edge). */
int bsdf_sample(const struct scene_material *m, struct bsdf_normals n, vec3 wo, real u0, real u1,
                real u2, enum bsdf_mode mode, struct bsdf_sample *s);

/* Russian roulette [Arvo & Kirk 1990] at the k-th vertex since roulette
 * began (k = 0, 1, ...): the path survives with probability
 * min(q, 1 - 1/(k + 8)) and *w is divided by it (unbiased); returns 0 when
 * the path ends.  q is the throughput the path still carries -- without
 * the eta^2 radiance factors, which cancel when it leaves the glass (else
 * an eye path inside IOR-10 glass, throughput 100, never played).  The cap
 * below 1 ends paths whose weight never decays (closed perfect mirrors,
 * photons trapped by total internal reflection), which otherwise only
 * --max-depth ended.  It rises toward 1 so that such a path survives to
 * the n-th vertex with probability 7/(n + 7): its weight grows only
 * linearly (a fixed cap c gives c^-n, a heavy tail that a mirror box needing
 * hundreds of bounces cannot average), and the expected length grows only
 * with the logarithm of --max-depth (about 7 ln(N/8) vertices). */
MCPM_INLINE int bsdf_roulette(real q, int k, real u, vec3 *w)
{
    real cap = 1 - 1 / (real)(k + 8);
    if (q > cap)
        q = cap;
    if (!(u < q))
        return 0;
    *w = v3_scale(*w, 1 / q);
    return 1;
}

/* f(wo, wi) |wi.ns| for the non-delta part (0 for mirror and glass). */
vec3 bsdf_eval(const struct scene_material *m, struct bsdf_normals n, vec3 wo, vec3 wi);

/* f(wo, wi) alone, no cosine: the Lambertian albedo/pi if wi and wo are on
 * the same side (of both normals), else 0.  The photon gather uses it
 * [paper Eq. 4], with photons whose flux bsdf_shading_ratio has turned
 * into the shading normal's measure. */
vec3 bsdf_f(const struct scene_material *m, struct bsdf_normals n, vec3 wo, vec3 wi);

/* |w.ns| / |w.ng|: what turns flux arriving from w per unit of the
 * geometric surface into flux per unit area projected on the shading
 * normal, the measure f |wi.ns| integrates in; 0 if w lies on different
 * sides of the two normals, 1 on a flat vertex.  A photon stored on a
 * smooth surface carries it, computed there, on its own triangle: the
 * gather mixes photons of neighbouring triangles, and a photon grazing
 * the hitpoint's triangle but not its own would otherwise weigh
 * 1 / |w.ng| of the wrong triangle. */
real bsdf_shading_ratio(struct bsdf_normals n, vec3 w);

/* Fresnel splitting: both lobes of the dielectric m at wo, lobe[1] the
 * reflection and lobe[0] the refraction, each with its weight times its
 * Fresnel factor (F and 1 - F): together they are the vertex's whole
 * scattering, which bsdf_sample estimates by choosing lobe[1] when u0 <
 * F.  live[i] is 0 where a lobe carries nothing (F = 0 for the
 * reflection, total internal reflection for the refraction, a direction
 * the shading normal rejects).  Returns F, or -1 when wo lies below the
 * shading normal (where bsdf_sample returns 0; both lobes dead). */
real bsdf_glass_split(const struct scene_material *m, struct bsdf_normals n, vec3 wo,
                      enum bsdf_mode mode, struct bsdf_sample lobe[2], int live[2]);

/* Solid-angle pdf with which bsdf_sample would pick wi (0 for delta). */
real bsdf_pdf(const struct scene_material *m, struct bsdf_normals n, vec3 wo, vec3 wi);

/* Unpolarised Fresnel reflectance of a smooth dielectric for an incident
 * cosine cos_i (> 0 from the side of index eta_i) [Born & Wolf 1999, §1.5;
 * Pharr et al. 2016, §8.2, FrDielectric]. Returns 1 under total internal reflection. */
real bsdf_fresnel(real cos_i, real eta_i, real eta_t);

#endif
