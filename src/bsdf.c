/* bsdf.c -- see bsdf.h.
 *
 * The Lambertian lobe is cosine-sampled around the normal flipped to wo's
 * side (pdf cos/pi, so weight = albedo).  The dielectric picks reflection
 * with probability F (the Fresnel reflectance) and refraction with 1 - F, so
 * the weight of either choice is just the tint (and the eta^2 radiance
 * factor for refraction): the choice's probability divides out exactly
 * [docs/algorithm.md, "Pitfalls"].
 *
 * On a smooth vertex the lobes follow the shading normal ns turned to wo's
 * side of ng; shading_ok() rejects a direction on one side of ng and the
 * other of ns, and adjoint() is the photons' factor (bsdf.h).  Every
 * smooth-only step sits under `n.smooth`, so a flat vertex runs the flat
 * code unchanged.
 */
#include "bsdf.h"
#include "warp.h"

real bsdf_fresnel(real cos_i, real eta_i, real eta_t)
{
    real sin_t, cos_t, rs, rp, ratio = eta_i / eta_t;
    if (cos_i > 1)
        cos_i = 1;
    sin_t = ratio * r_sqrt(r_fmax(0, 1 - cos_i * cos_i));
    if (sin_t >= 1)
        return 1;
    cos_t = r_sqrt(r_fmax(0, 1 - sin_t * sin_t));
    rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
    rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
    return (rs * rs + rp * rp) / 2;
}

static vec3 reflect(vec3 wo, vec3 n)
{
    return v3_sub(v3_scale(n, 2 * v3_dot(wo, n)), wo);
}

/* Is direction w on the same side of the geometric and the shading
 * normal?  (Always, on a flat vertex.) */
static int shading_ok(struct bsdf_normals n, vec3 w)
{
    return !n.smooth || v3_dot(w, n.ng) * v3_dot(w, n.ns) > 0;
}

/* The photons' factor for a sample wo -> wi of a BSDF shaded with ns: the
 * adjoint of f(wo, wi) |wi.ns| with respect to the geometric measure
 * [Veach 1997, §5.3]; 1 for eye paths and on flat vertices. */
static real adjoint(struct bsdf_normals n, vec3 wo, vec3 wi, enum bsdf_mode mode)
{
    real num, den;
    if (mode != BSDF_IMPORTANCE || !n.smooth)
        return 1;
    num = r_fabs(v3_dot(wo, n.ns)) * r_fabs(v3_dot(wi, n.ng));
    den = r_fabs(v3_dot(wo, n.ng)) * r_fabs(v3_dot(wi, n.ns));
    return den > 0 ? num / den : 0;
}

/* The dielectric at wo: the normal on wo's side (*nn), cos(wo, *nn) and
 * the indices of wo's and the other side; returns F, or -1 when wo lies
 * below the shading normal (shading_ok). */
static real glass_frame(const struct scene_material *m, struct bsdf_normals n, vec3 wo, vec3 *nn,
                        real *cos_o, real *eta_o, real *eta_t)
{
    *cos_o = v3_dot(wo, n.ns);
    *eta_o = 1;
    *eta_t = m->ior;
    *nn = n.ns;
    if (v3_dot(wo, n.ng) < 0) { /* wo is inside the glass: ng decides */
        *eta_o = m->ior;
        *eta_t = 1;
        *cos_o = -*cos_o;
        *nn = v3_neg(n.ns);
    }
    if (n.smooth && !(*cos_o > 0))
        return -1;
    return bsdf_fresnel(*cos_o, *eta_o, *eta_t);
}

/* One lobe of the dielectric (reflect or refract), its weight without
 * the Fresnel factor: the weight of a choice made with probability F or
 * 1 - F, which divides out [docs/algorithm.md, "Pitfalls"]. */
static int glass_lobe(const struct scene_material *m, struct bsdf_normals n, vec3 wo, int refl,
                      vec3 nn, real cos_o, real eta_o, real eta_t, enum bsdf_mode mode,
                      struct bsdf_sample *s)
{
    s->delta = 1;
    s->pdf = 0;
    s->eta2 = 1;
    if (refl) {
        s->wi = reflect(wo, nn);
        s->weight = v3(1, 1, 1); /* reflection is untinted */
    } else {
        real ratio = eta_o / eta_t;
        real sin2_t = ratio * ratio * (1 - cos_o * cos_o);
        real cos_t = r_sqrt(r_fmax(0, 1 - sin2_t));
        /* Snell: wi = -ratio wo + (ratio cos_o - cos_t) nn */
        s->wi = v3_norm(v3_add(v3_scale(wo, -ratio), v3_scale(nn, ratio * cos_o - cos_t)));
        s->weight = m->color;
        if (mode == BSDF_RADIANCE) {
            s->eta2 = ratio * ratio;
            s->weight = v3_scale(s->weight, s->eta2);
        }
    }
    if (n.smooth) { /* reflected on wo's side of ng, refracted across it */
        int crossed = (v3_dot(s->wi, n.ng) > 0) != (v3_dot(wo, n.ng) > 0);
        if (!shading_ok(n, s->wi) || crossed != !refl)
            return 0;
        s->weight = v3_scale(s->weight, adjoint(n, wo, s->wi, mode));
    }
    return !v3_is_zero(s->weight);
}

static int sample_glass(const struct scene_material *m, struct bsdf_normals n, vec3 wo, real u0,
                        enum bsdf_mode mode, struct bsdf_sample *s)
{
    real cos_o, eta_o, eta_t, F;
    vec3 nn;
    F = glass_frame(m, n, wo, &nn, &cos_o, &eta_o, &eta_t);
    return F >= 0 && glass_lobe(m, n, wo, u0 < F, nn, cos_o, eta_o, eta_t, mode, s);
}

real bsdf_glass_split(const struct scene_material *m, struct bsdf_normals n, vec3 wo,
                      enum bsdf_mode mode, struct bsdf_sample lobe[2], int live[2])
{
    real cos_o, eta_o, eta_t, F, prob;
    vec3 nn;
    int refl;
    F = glass_frame(m, n, wo, &nn, &cos_o, &eta_o, &eta_t);
    for (refl = 0; refl < 2; refl++) { /* lobe[1] the reflection, lobe[0] the refraction */
        prob = F < 0 ? 0 : refl ? F : 1 - F;
        live[refl] = prob > 0 && glass_lobe(m, n, wo, refl, nn, cos_o, eta_o, eta_t, mode, &lobe[refl]);
        if (live[refl])
            lobe[refl].weight = v3_scale(lobe[refl].weight, prob);
    }
    return F;
}

int bsdf_sample(const struct scene_material *m, struct bsdf_normals n, vec3 wo, real u0, real u1,
                real u2, enum bsdf_mode mode, struct bsdf_sample *s)
{
    vec3 ns = v3_dot(wo, n.ng) < 0 ? v3_neg(n.ns) : n.ns;
    s->eta2 = 1;
    if (m->kind != MAT_GLASS && n.smooth && !(v3_dot(wo, ns) > 0))
        return 0; /* wo below the shading normal: shading_ok */
    switch (m->kind) {
    case MAT_DIFFUSE:
        s->wi = v3_from_local(ns, warp_cosine_hemisphere(u0, u1));
        s->pdf = warp_cosine_hemisphere_pdf(v3_dot(s->wi, ns));
        s->delta = 0;
        s->weight = m->color;
        (void)u2;
        break;
    case MAT_MIRROR:
        s->wi = reflect(wo, ns);
        s->pdf = 0;
        s->delta = 1;
        s->weight = m->color;
        break;
    case MAT_GLASS:
        return sample_glass(m, n, wo, u0, mode, s);
    }
    if (n.smooth) { /* reflected: on wo's side of ng too */
        if (!shading_ok(n, s->wi) || v3_dot(s->wi, n.ng) * v3_dot(wo, n.ng) <= 0)
            return 0;
        s->weight = v3_scale(s->weight, adjoint(n, wo, s->wi, mode));
    }
    return (s->delta || s->pdf > 0) && !v3_is_zero(s->weight);
}

/* The Lambertian lobe's support: wo and wi on one side of ng, each on the
 * same side of ns as of ng. */
static int diffuse_pair(const struct scene_material *m, struct bsdf_normals n, vec3 wo, vec3 wi)
{
    return m->kind == MAT_DIFFUSE && v3_dot(wo, n.ng) * v3_dot(wi, n.ng) > 0 &&
           shading_ok(n, wo) && shading_ok(n, wi);
}

vec3 bsdf_f(const struct scene_material *m, struct bsdf_normals n, vec3 wo, vec3 wi)
{
    if (!diffuse_pair(m, n, wo, wi))
        return v3(0, 0, 0);
    return v3_scale(m->color, R_INV_PI);
}

vec3 bsdf_eval(const struct scene_material *m, struct bsdf_normals n, vec3 wo, vec3 wi)
{
    return v3_scale(bsdf_f(m, n, wo, wi), r_fabs(v3_dot(wi, n.ns)));
}

real bsdf_shading_ratio(struct bsdf_normals n, vec3 w)
{
    if (!n.smooth)
        return 1;
    if (!shading_ok(n, w))
        return 0;
    return r_fabs(v3_dot(w, n.ns)) / r_fabs(v3_dot(w, n.ng));
}

real bsdf_pdf(const struct scene_material *m, struct bsdf_normals n, vec3 wo, vec3 wi)
{
    if (!diffuse_pair(m, n, wo, wi))
        return 0;
    return warp_cosine_hemisphere_pdf(r_fabs(v3_dot(wi, n.ns)));
}
