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
 * distance d from the eye (camera_footprint), and d the mean, over all of
 * the pixel's eye samples so far that reached a diffuse vertex, of the
 * path length E S* D to that first diffuse vertex -- each sample's length
 * at most the distance from the camera to the far end of the scene's box.
 *
 * Why the length of the specular chain: a flat mirror's image of a surface
 * lies that far away, so the footprint grows with it.  Why the cap: a
 * chain trapped by total internal reflection can be far longer than the
 * scene (tests/test_bias.c).  Why the clamp: a grazing or far hitpoint
 * must not start with a disk wider than the room.
 *
 * The PT pass feeds radius_sample() per sample into two sums per pixel
 * (pt.h, hit_dist); the gather calls radius_initial() once per pixel.
 * Thread-safety: a rule is read-only after radius_init.
 */
#ifndef MCPM_RADIUS_H
#define MCPM_RADIUS_H

#include "camera.h"

struct radius_rule {
    const struct camera *cam;
    real dist_max; /* camera to the far end of the scene's box */
    double k;      /* --radius: pixel footprints */
    double r_max;  /* a quarter of the scene's bounding diagonal */
};

void radius_init(struct radius_rule *rr, const struct scene *s, const struct camera *cam,
                 double k);

/* What one eye sample adds to its pixel's length sum: its chain length
 * E S* D, capped. */
real radius_sample(const struct radius_rule *rr, real chain_length);

/* R_0 of a pixel from the sum and count of its samples' lengths; 0 when
 * there is none yet (or the rule gives no positive radius). */
double radius_initial(const struct radius_rule *rr, double length_sum, double count);

#endif
