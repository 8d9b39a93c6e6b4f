/* analyse.c -- see analyse.h. */
#include <float.h>
#include <stdio.h>
#include <string.h>

#include "analyse.h"
#include "bsdf.h"

/* Is any primitive of the scene made of a material satisfying want? */
static int uses_kind(const struct scene *s, int specular)
{
    int i, np = scene_nprims(s);
    for (i = 0; i < np; i++)
        if (bsdf_is_specular(&s->mats[scene_prim_mat(s, i)]) == specular)
            return 1;
    return 0;
}

void analyse_scene(const struct scene *s, enum analyse_photons want, struct analyse_result *an)
{
    int i, np = scene_nprims(s);
    memset(an, 0, sizeof *an);
    an->has_specular = uses_kind(s, 1);
    an->has_diffuse = uses_kind(s, 0);
    an->has_point_lights = s->npoints > 0;
    for (i = 0; i < np; i++)
        if (!v3_is_zero(s->mats[scene_prim_mat(s, i)].emission))
            an->has_area_lights = 1;
    if (want == ANALYSE_PHOTONS_NONE) {
        strcpy(an->passes, "pt");
        strcpy(an->why, "pure path tracing: every path by PT");
    } else if (!an->has_area_lights && !an->has_point_lights) {
        strcpy(an->passes, "pt");
        strcpy(an->why, "no light in the scene: photon pass skipped");
    } else if (!an->has_diffuse) {
        strcpy(an->passes, "pt");
        strcpy(an->why, "no diffuse surface: no photon can be stored or gathered, photon pass "
                        "skipped");
    } else if (want == ANALYSE_PHOTONS_CAUSTIC && !an->has_specular) {
        strcpy(an->passes, "pt");
        strcpy(an->why, "no specular surface: the caustic subspace E(S|D)*D+S+D?L is empty, "
                        "photon pass skipped (costs what PT costs)");
    } else {
        an->run_photons = 1;
        strcpy(an->passes, "pt+photons+gather");
        strcpy(an->why, want == ANALYSE_PHOTONS_CAUSTIC
                            ? "specular and diffuse surfaces: caustics by photons, the rest by PT"
                            : "SPPM: every diffuse vertex by photons, E S* L by PT");
    }
}

/* Does emissive triangle `tri` coincide with other geometry?  At 10
 * points of the triangle (a barycentric grid, in double, so the point is
 * the plane's to half an ulp), a probe crosses its plane from tol above
 * to tol below, tol = 4 max|p| eps: a few ulps, the float resolution of
 * the scene there.  Another primitive that close ties with the emitter,
 * and rounding decides for each ray which one a camera or BSDF ray sees,
 * while next-event estimation and photon emission always use the light:
 * the algorithms disagree (docs/verification.md, the coincident-emitter row
 * of "Biases found by review").  Wider gaps every ray resolves. */
static int emitter_coincident(const struct scene *s, const struct bvh *b, int tri)
{
    const int *v = s->tris[tri].v;
    vec3 p0 = s->verts[v[0]], p1 = s->verts[v[1]], p2 = s->verts[v[2]];
    vec3 n = scene_tri_normal(s, tri);
    int i, j;
    for (i = 0; i < 4; i++)
        for (j = 0; i + j < 4; j++) {
            double b1 = (0.5 + i) / 4.5, b2 = (0.5 + j) / 4.5, b0 = 1 - b1 - b2;
            vec3 p = v3((real)(b0 * (double)p0.x + b1 * (double)p1.x + b2 * (double)p2.x),
                        (real)(b0 * (double)p0.y + b1 * (double)p1.y + b2 * (double)p2.y),
                        (real)(b0 * (double)p0.z + b1 * (double)p1.z + b2 * (double)p2.z));
            real tol = 4 * v3_max_abs(p) * REAL_EPSILON + (real)FLT_MIN;
            struct ray ray = {v3_madd(p, n, tol), v3_neg(n)};
            if (bvh_occluded_skip(b, &ray, 2 * tol, tri))
                return 1;
        }
    return 0;
}

/* Count the emitters that coincide with other geometry; warn about them. */
static void check_emitters(const struct scene *s, const struct bvh *b, const struct light_set *ls,
                           struct analyse_result *an)
{
    int i, n = 0;
    for (i = 0; i < ls->n; i++)
        if (ls->lights[i].kind == LIGHT_TRI && emitter_coincident(s, b, ls->lights[i].index))
            n++;
    an->coincident_emitters = n;
    if (n && !an->warning[0])
        snprintf(an->warning, sizeof an->warning,
                 "%d emitting triangle(s) coincide with other geometry (e.g. a light in the "
                 "plane of a ceiling): camera and BSDF rays may see the other surface while "
                 "next-event estimation and photons use the light, so the algorithms will "
                 "disagree; move the light off the surface",
                 n);
}

/* Is point light `pos` enclosed by specular surfaces (a glass sphere, a
 * closed glass or mirror mesh)?  Rays in 64 fixed directions (a spherical
 * Fibonacci set) must all hit, and hit a specular surface first.  Its
 * light then reaches diffuse surfaces only through S vertices: NEE's
 * shadow rays are blocked and BSDF sampling never hits a delta light, so
 * no path tracer converges there.  (A heuristic for a warning: a gap
 * narrower than the rays' spacing goes unseen.) */
static int point_enclosed(const struct scene *s, const struct bvh *b, vec3 pos)
{
    int k;
    for (k = 0; k < 64; k++) {
        struct ray ray;
        struct bvh_hit h;
        real z = 1 - (2 * (real)k + 1) / 64, q = r_sqrt(r_fmax(0, 1 - z * z));
        real phi = R(2.39996322972865332) * (real)k; /* the golden angle */
        ray.o = pos;
        ray.d = v3(q * r_cos(phi), q * r_sin(phi), z);
        if (!bvh_intersect(b, &ray, REAL_MAX, &h) ||
            !bsdf_is_specular(&s->mats[scene_prim_mat(s, h.prim)]))
            return 0;
    }
    return 1;
}

void analyse_probes(const struct scene *s, const struct bvh *b, const struct light_set *ls,
                    int pure_pt, struct analyse_result *an)
{
    int i, n = 0;
    for (i = 0; i < s->npoints; i++)
        n += point_enclosed(s, b, s->points[i].pos);
    an->points_behind_specular = n;
    if (n && pure_pt && !an->warning[0])
        snprintf(an->warning, sizeof an->warning,
                 "%d point light(s) enclosed by specular surfaces (glass or mirror): their light "
                 "reaches diffuse surfaces only through specular vertices, which pure PT cannot "
                 "sample (it will not converge there; use --algo hybrid or sppm)",
                 n);
    check_emitters(s, b, ls, an);
}
/* Can the photon pass contribute at all?  Often only light transport can
 * tell (a mirror no light reaches): a pilot pass (its own random numbers)
 * traces up to `photons` photons, stopping at the first stored
 * (in its first rounds, from one batch a thread, where photons do).  None
 * stored proves nothing empty, so the pass may go only where PT samples
 * every photon path: area lights, whose caustics PT's BSDF samples reach
 * (E ... D S+ L hits the emitter; the image is then pure PT's, bit for
 * bit).  A point light's L S+ D no PT path samples (NEE is blocked at S,
 * no BSDF sample hits a point): photons keep their budget, with a warning. */
static void pilot_found_none(struct analyse_result *an, long emitted)
{
    if (an->has_point_lights) {
        an->photons_rare = 1;
        if (!an->warning[0])
            snprintf(an->warning, sizeof an->warning,
                     "a pilot photon pass stored none of %ld photons: the photons' paths are "
                     "rare, but a point light's caustics (L S+ D) only photons can render, so "
                     "the photon pass runs; expect them noisy",
                     emitted);
        return;
    }
    an->run_photons = 0;
    strcpy(an->passes, "pt");
    snprintf(an->why, sizeof an->why,
             "a pilot photon pass stored none of %ld photons and every light is an area light, "
             "whose photon paths PT samples too: photon pass skipped, every path by PT",
             emitted);
}

int analyse_pilot(struct photon_pass pass, const char *store_expr, long photons,
                  struct sched *pool, struct analyse_result *an, struct err *e)
{
    struct photon_map pm;
    struct pathexpr store;
    double t0 = sched_seconds();
    int rc;
    if (pathexpr_compile(store_expr, &store, e))
        return -1;
    photon_map_init(&pm);
    pm.emitted = 1; /* as if a pass had needed one photon: rounds from 1 batch a thread */
    pass.store = &store;
    pass.deposit_max = 1;
    pass.emit_max = photons;
    pass.pm = &pm;
    rc = photon_run(&pass, -1, pool, e); /* iteration -1: numbers no real pass uses */
    pathexpr_free(&store);
    an->pilot_emitted = pm.emitted;
    an->pilot_rays = pm.rays;
    an->pilot_seconds = sched_seconds() - t0;
    if (rc == 0 && pm.n == 0)
        pilot_found_none(an, pm.emitted);
    photon_map_free(&pm);
    return rc;
}
