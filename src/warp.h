/* warp.h -- sampling warps: each maps uniforms in [0, 1) to a distribution
 * on a domain, and sits beside the pdf of that distribution, as pbrt-v4's
 * util/sampling.h keeps them [pbrt-v4, util/sampling.h; Pharr et al. 2023,
 * App. A.5]:
 *
 *   warp_sphere           uniform direction on the unit sphere       pdf 1 / (4 pi)
 *   warp_cosine_hemisphere cosine-distributed direction about +z      pdf cos / pi
 *   warp_cone             uniform direction in a cone (double)       pdf 1 / (2 pi (1 - cos))
 *   warp_triangle         uniform barycentrics on a triangle         pdf 1 / area
 *   warp_cdf_pick         index from a tabulated CDF                 pdf cdf[i+1] - cdf[i]
 *
 * Each warp computes, operation for operation, what its callers (light.c,
 * bsdf.c, aim.c) computed inline before it existed: the images depend on
 * every rounding (docs/porting.md), so none is reordered.  The sphere and
 * the cone invert the CDF of z = cos(theta), which is linear in z
 * [Pharr et al. 2023, App. A.5]; the cosine lobe is Malley's method, a
 * uniform point on the disk projected up, with the disk sampled in polar
 * form r = sqrt(u0) (not the concentric map that pbrt-v4 uses: the polar
 * form is what the images were made with); the triangle takes b0 = 1 -
 * sqrt(u0), b1 = u1 sqrt(u0) [Turk 1990; Shirley 1992]; the CDF is
 * searched by bisection for the smallest i with cdf[i+1] > u.
 *
 * tests/oracle/test_warp.c checks each warp against its pdf with a Pearson
 * chi-square test.  Owns nothing; every function is pure and thread-safe.
 */
#ifndef MCPM_WARP_H
#define MCPM_WARP_H

#include "vec.h"

/* A uniform direction on the unit sphere: z = 1 - 2 u0, phi = 2 pi u1. */
vec3 warp_sphere(real u0, real u1);
/* Its solid-angle pdf, 1 / (4 pi). */
real warp_sphere_pdf(void);

/* A cosine-distributed direction about +z (a local frame: v3_from_local
 * turns it about a normal): r = sqrt(u0), phi = 2 pi u1, z = sqrt(1 - u0). */
vec3 warp_cosine_hemisphere(real u0, real u1);
/* Its solid-angle pdf at a direction of cosine cos_theta > 0 from +z,
 * computed as cos_theta * (1/pi).  (light_emit_pdf divides by pi instead:
 * a different last bit, kept there because the photon images use it.) */
real warp_cosine_hemisphere_pdf(real cos_theta);

/* A direction uniform in the cone about the unit axis `axis` whose half
 * angle has 1 - cos = omc (0 < omc <= 2): 1 - cos = u0 omc, phi = 2 pi u1,
 * the frame about the axis built in double, so that a test of the drawn
 * direction against the cone in double sees it inside (aim.c).  u0 is a
 * double: a tiny cap (omc ~ 2^-24) needs more than 24 bits of it. */
vec3 warp_cone(const double axis[3], double omc, double u0, real u1);
/* Its solid-angle pdf inside the cone, 1 / (2 pi omc). */
double warp_cone_pdf(double omc);

/* Uniform barycentrics b[0..2] (summing to 1 up to rounding) on a
 * triangle: p = b0 p0 + b1 p1 + b2 p2 is uniform in area. */
void warp_triangle(real u0, real u1, real b[3]);
/* Its area pdf on a triangle of the given area, 1 / area. */
real warp_triangle_pdf(real area);

/* The smallest i in [0, n) with cdf[i + 1] > u, for cdf[0..n] rising from
 * cdf[0] = 0 to cdf[n] = 1 and u in [0, 1); -1 if n <= 0.  Index i then
 * has probability cdf[i + 1] - cdf[i] (warp_cdf_pdf).  u carries full
 * double precision where a 24-bit uniform would miss thin intervals
 * (light_pick). */
int warp_cdf_pick(const double *cdf, int n, double u);
/* The probability of index i under warp_cdf_pick. */
double warp_cdf_pdf(const double *cdf, int i);

#endif
