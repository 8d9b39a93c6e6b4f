/* rays.h -- the three ray sets of the Embree comparison (tools/bench/embree/).
 *
 * What it does: makes, once and before any timing, the rays both tracers
 * trace, from mcpm's counter-based RNG (ray i of a set is a pure function
 * of (set, i)), so every run traces the same rays:
 *
 *  - primary: a pinhole camera (the scene's) at 512 x 512, pixels in 8 x 8
 *    tiles in scanline order, one jittered sample per pixel per frame
 *    (ray i belongs to frame i / 512^2); tmax infinite.
 *  - incoherent: a surface point drawn in proportion to triangle area, the
 *    origin lifted by eps along the front-face normal, a cosine-distributed
 *    direction about it (a diffuse bounce); tmax infinite.
 *  - shadow: two such points that face each other (n1 . (p2 - p1) > 0 and
 *    n2 . (p2 - p1) < 0: the only pairs a renderer tests), both lifted by
 *    eps; the segment between them, tmax = length - eps (an any-hit query).
 *
 * eps is 1e-5 x the diagonal of the scene bounds.  Triangles only (the
 * tool refuses analytic spheres, which Embree would mesh differently).
 */
#ifndef MCPM_TOOLS_EMBREE_RAYS_H
#define MCPM_TOOLS_EMBREE_RAYS_H

#include <stddef.h>

#include "scene.h"

enum { ERAYS_PRIMARY, ERAYS_INCOHERENT, ERAYS_SHADOW, ERAYS_NSETS };

struct erays_ray {
    struct ray r; /* unit direction */
    real tmax;
};

/* Fill rays[0..n) with set `set` over scene s (which must have a camera
 * for the primary set and triangles for the others).  Returns the share
 * of shadow pairs the facing test kept (1 for the other sets), or -1 on
 * out of memory or a scene without area. */
double erays_make(int set, const struct scene *s, struct erays_ray *rays, size_t n);

/* 1e-5 x the diagonal of the scene bounds. */
real erays_eps(const struct scene *s);

extern const char *const erays_name[ERAYS_NSETS];

#endif
