/* rays.h -- the ray sets of build/raybench (raybench.c): rays_bench's
 * primary, incoherent and shadow rays made from a scene, and the replay of
 * the rays and answers `rays_bench --dump-rays` wrote (docs/performance.md,
 * "Ray traversal").  Plain functions of their arguments; a sampler is
 * read-only once made, so threads may share it.
 */
#ifndef MCPM_RAYBENCH_RAYS_H
#define MCPM_RAYBENCH_RAYS_H

#include <stddef.h>

#include "bvh.h"
#include "rng.h"
#include "scene.h"

#define RB_W 512
#define RB_H 512
#define RB_TILE 8

enum { RB_PRIMARY, RB_INCOHERENT, RB_SHADOW, RB_NSETS };
extern const char *const rb_set_name[RB_NSETS]; /* "primary", "incoherent", "shadow" */

struct rb_ray {
    struct ray r;
    real tmax;
};

struct rb_res {
    real t;   /* hit distance; -1 for a miss (shadow: 1 occluded, 0 not) */
    int prim; /* -1 for a miss */
};

/* Area-proportional surface points over triangles and spheres. */
struct rb_sampler {
    const struct scene *s;
    double *cdf, total;
    int n;
};

/* Primary ray i of n: frame i / (W H), 8x8 tiles in scanline order, from
 * the pinhole camera cam. */
void rb_gen_primary(struct rb_ray *rays, size_t n, const struct scene_camera *cam);

/* The sampler of s's surfaces (sm->cdf malloc'd: the caller frees it); 0,
 * or -1 when out of memory or s has no area. */
int rb_sampler_init(struct rb_sampler *sm, const struct scene *s);

/* n incoherent rays: a surface point, a cosine direction, the origin eps
 * along the normal. */
void rb_gen_incoherent(struct rb_ray *rays, size_t n, const struct rb_sampler *sm, real eps);

/* n shadow rays between facing pairs of surface points; returns the share
 * of the pairs tried that were kept. */
double rb_gen_shadow(struct rb_ray *rays, size_t n, const struct rb_sampler *sm, real eps);

/* The rays of set `set` from DIR/NAME_SET.rays; 0, or -1 if unreadable. */
int rb_replay_rays(struct rb_ray *rays, size_t n, const char *dir, const char *name, int set);

/* Compare res with Embree's answers in DIR/NAME_SET.hits and print how many
 * differ. */
void rb_replay_check(const struct rb_res *res, size_t n, const char *dir, const char *name, int set);

#endif
