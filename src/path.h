/* path.h -- one vertex of a path and the step to the next, for eye paths
 * and photons alike.
 *
 * What it does: path_next() traces the path's current ray and turns the
 * hit into a `struct path_vertex` (the point with its error bound, the
 * normal and the side the path arrived on, wo, the material and the
 * vertex's letter D or S of the Heckbert notation the classifier reads
 * [paper §3.1; docs/algorithm.md, "Who evaluates what"]).  path_scatter()
 * samples the BSDF there, plays Russian roulette and sets up the next ray.
 * The path tracer (pt.c, trace_path) and the photon tracer (photon.c,
 * photon_trace_one) are both a loop over these two calls; they differ only
 * in what they do at a vertex, and in the transport mode:
 *
 *   BSDF_RADIANCE    eye paths: a refraction scales the throughput by
 *                    (eta_o/eta_t)^2 [Veach 1997, §5.2]
 *   BSDF_IMPORTANCE  photons carry flux: no such factor
 *
 * Russian roulette [Arvo & Kirk 1990] (bsdf_roulette) plays on the
 * throughput after this vertex's BSDF sample, divided by the eta^2
 * factors it holds: those cancel when the path leaves the glass, so they
 * say nothing about what the path will still carry.
 *
 * Shading: a vertex on a mesh with vertex normals (OBJ `vn`) carries the
 * interpolated shading normal beside the geometric one (sh, bsdf.h): the
 * BSDF follows the shading normal, every side test the geometric one
 * (nf, the offsets of the next rays, the photons' and hitpoints' sides).
 * --shading-normals off drops the normals (scene_drop_normals): sh.ns = n.
 *
 * Thread-safety: values owned by one thread; the scene and bvh are read.
 */
#ifndef MCPM_PATH_H
#define MCPM_PATH_H

#include "bsdf.h"
#include "bvh.h"
#include "pathexpr.h"
#include "rng.h"

/* A surface vertex of a path. */
struct path_vertex {
    vec3 p;     /* position */
    real perr;  /* bound on p's rounding and distance from the surface (bvh_surface) */
    vec3 n;     /* unit geometric front normal */
    vec3 nf;    /* n turned to the side of wo: the side the path arrived on */
    struct bsdf_normals sh; /* n and the shading normal (= n unless sh.smooth) */
    real bu, bv; /* a triangle's barycentrics of p (bvh_hit u, v) */
    vec3 wo;    /* unit direction back along the incoming ray */
    real t;     /* length of the incoming ray */
    int prim;   /* primitive index (scene_prim_mat) */
    int mat;    /* material index */
    const struct scene_material *m;
    int letter; /* PATH_D or PATH_S */
};

/* What a path carries from vertex to vertex. */
struct path {
    struct ray ray;     /* the next ray */
    vec3 beta;          /* throughput since the path's first vertex (E or L) */
    real eta2;          /* the product of the eta^2 factors in beta (1 for photons) */
    real pdf;           /* solid-angle pdf of the last BSDF sample (MIS); 0 if delta */
    int delta;          /* the last scattering was specular (or there was none yet) */
    int depth;          /* surface vertices scattered from so far */
    int rr_depth;       /* Russian roulette from this vertex on */
    enum bsdf_mode mode;
    real reach;         /* how far ray.o was moved off its surface (0: the eye, a light) */
};

/* Is a segment of length len, whose ends were moved off their surfaces
 * (or are uncertain) by reach in all, too short for them?  Its radiometry
 * (1/len^2, the solid angle an emitter subtends from the moved origin) is
 * then off by up to ~2 reach / len, more than 1.6 %: in float, a lamp 2
 * units over a floor moved to 1e7, whose points are an ulp (1 unit) apart.
 * The PT pass counts such segments (pt_counters.imprecise). */
MCPM_INLINE int path_imprecise(real reach, real len) { return reach * 128 > len; }

/* A path leaving its first vertex (the eye or a light) along `ray`. */
void path_start(struct path *pa, struct ray ray, enum bsdf_mode mode, int rr_depth);

/* Trace pa->ray to the closest surface and describe the hit in *v;
 * returns 0 when the ray leaves the scene (no environment light). */
int path_next(const struct scene *s, const struct bvh *b, const struct path *pa,
              struct path_vertex *v);

/* At vertex v: sample the BSDF (3 numbers of r), play Russian roulette
 * from rr_depth on (1 more), multiply beta by the sample's weight and the
 * roulette's 1/q, and aim pa->ray at the next vertex from just off the
 * surface on the side of the new direction.  Returns 0 when the path
 * ends (an absorbing or black BSDF, or the roulette). */
int path_scatter(struct path *pa, const struct path_vertex *v, struct rng *r);

/* Fresnel splitting at a dielectric vertex v (bsdf_glass_split): both
 * lobes instead of one.  pa takes the lobe path_scatter would have chosen
 * with the same numbers of r, *other (a copy of pa before v) the other,
 * each weighted by its Fresnel factor, so that the two together carry
 * what path_scatter carries on average; *other's roulette draws from
 * r_other.  *prob: the probability with which path_scatter would have
 * chosen pa's lobe (a hitpoint that follows pa divides by it).  Returns
 * 1 | 2 for the live ones of pa (1) and *other (2); 0 when neither is. */
int path_split(struct path *pa, struct path *other, const struct path_vertex *v, struct rng *r,
               struct rng *r_other, real *prob);

#endif
