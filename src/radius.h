/* radius.h -- the initial photon radius R_0 of a pixel, the whole rule in
 * one place [paper §3.3; docs/paper-to-code.md, "Choices where the paper
 * is vague"].
 *
 * The paper starts each pixel's radius from the pixel's footprint,
 * averaged over the pixel's camera hitpoints.  mcpm's rule:
 *
 *   R_0 = k * footprint(d),  at most a quarter of the scene's diagonal,
 *
 * with k = --radius (default 2), footprint(d) the width of one pixel at
 * distance d from the eye (camera_footprint), and d the pixel's typical
 * equivalent distance to its first diffuse vertex: the distance at which
 * the pixel's beam, seen directly, would be as wide as it is there after
 * the specular chain E S* (diff.h, from ray differentials [Igehy 1999]),
 * each sample's at most the distance from the camera to the far end of
 * the scene's box.  "Typical" is the median over R_0's own samples, taken
 * in the render's first iteration (a slice's first, too: they depend on the
 * pixel and the seed alone; a resumed render has them in its checkpoint):
 * RADIUS_SAMPLES rays on a RADIUS_GRID^2 grid over the pixel that follow
 * E S* with the eye paths' Fresnel choices (pt.c); a pixel none of whose
 * samples reached a diffuse vertex takes the first eye sample's that does
 * (under --radius-schedule global, that pass's own, forgotten after it).
 *
 * Why the median of several samples: the gather fixes R_0 at the pixel's
 * first hitpoint, and one sample's distance is a draw from a wide
 * distribution -- behind a glass sphere a few per cent of the rays take
 * its Fresnel reflection or pass near its rim, with beams up to the cap
 * wide -- so a pixel whose first sample was such a ray kept a radius
 * several times too big for the hitpoints of every later iteration.  One
 * radius serves all of a pixel's hitpoints, and the median follows the
 * branch that holds most of them; a mean would follow the rare wide one.
 *
 * Why the beam's width: a flat mirror's image of a surface lies as far
 * away as the unfolded chain, but a lens or a curved mirror focuses or
 * spreads the beam, and the footprint with it; the length of the chain
 * made R_0 3x too big behind a ball lens (tests/oracle/test_radius.c).  Why the
 * cap: a chain trapped by total internal reflection spreads its beam far
 * beyond anything the scene shows (tests/oracle/test_bias.c), and a beam grazing
 * a surface has no finite width.  Why the clamp: a grazing or far
 * hitpoint must not start with a disk wider than the room.
 *
 * The PT pass writes the pixel's distance and a count of 1 (pt.h,
 * r0_dist); the gather calls radius_initial() once per pixel.
 * Thread-safety: a rule is read-only after radius_init.
 */
#ifndef MCPM_RADIUS_H
#define MCPM_RADIUS_H

#include "camera.h"

#define RADIUS_GRID 4 /* R_0's own samples: a 4 x 4 grid over the pixel */
#define RADIUS_SAMPLES (RADIUS_GRID * RADIUS_GRID)

struct radius_rule {
    const struct camera *cam;
    real dist_max; /* camera to the far end of the scene's box */
    double k;      /* --radius: pixel footprints */
    double r_max;  /* a quarter of the scene's bounding diagonal */
};

void radius_init(struct radius_rule *rr, const struct scene *s, const struct camera *cam,
                 double k);

/* What one eye sample adds to its pixel's distance sum: its equivalent
 * distance (diff_distance) capped; a non-finite one counts as the cap. */
real radius_sample(const struct radius_rule *rr, real dist);

/* The pixel's typical distance of n > 0 sample distances d[] (their
 * median; d is reordered). */
real radius_typical(real *d, int n);

/* R_0 of a pixel from the sum and count of its samples' lengths; 0 when
 * there is none yet (or the rule gives no positive radius). */
double radius_initial(const struct radius_rule *rr, double length_sum, double count);

#endif
