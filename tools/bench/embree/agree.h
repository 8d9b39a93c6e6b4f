/* agree.h -- ray-by-ray comparison of two tracers' answers (tools/bench/embree/).
 *
 * What it does: given the answers of mcpm and Embree to the same rays,
 * counts where they agree and sorts every disagreement by what explains
 * it, printing the first few of each kind (embree_pair.c's header gives
 * the tolerance and the kinds).
 */
#ifndef MCPM_TOOLS_EMBREE_AGREE_H
#define MCPM_TOOLS_EMBREE_AGREE_H

#include <stddef.h>

#include "bvh.h"
#include "rays.h"
#include "scene.h"

/* One answer: t of the closest hit (-1 for a miss) and its primitive (-1
 * for a miss); for shadow rays prim is 1 if occluded, else 0. */
struct agree_ans {
    real t;
    int prim;
};

/* Compare m (mcpm) with e (Embree) over rays[0..n) of s and print the
 * counts; occl: the answers are occluded flags.  b (mcpm's tree over s)
 * locates the blocker of a shadow ray the two disagree on.  Returns the
 * number of hit/miss disagreements. */
size_t agree_report(const struct scene *s, const struct bvh *b, const struct erays_ray *rays,
                    const struct agree_ans *m, const struct agree_ans *e, size_t n, int occl);

/* FNV-1a over the t bits and prim of every answer. */
unsigned long long agree_hash(const struct agree_ans *a, size_t n);

#endif
