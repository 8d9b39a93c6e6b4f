/* overlap.h -- faces that repeat or overlap another face in one plane.
 *
 * What it does: overlap_find() finds every triangle that covers part of an
 * earlier triangle's area in the same plane: an exact repeat (the same
 * three positions in any order, either winding), the same polygon
 * triangulated another way, a face laid over a tessellated copy of itself,
 * the overlapping fan of a concave polygon.  A ray meets both faces of
 * such a pair at one distance, so which one it sees is rounding's choice:
 * other renderers (Cycles) then shade the doubled face differently from
 * mcpm, and a user cross-checking needs to know.  Faces that only share an
 * edge or a vertex, and parallel faces any distance apart, do not overlap.
 *
 * How: exact repeats by sorting a key of the three sorted positions; the
 * rest grouped by plane within float precision: a float vertex is off its
 * intended plane by up to about 2^-23 of the scene's largest coordinate
 * M, so faces are one plane when each's corners lie within 2^-18 M of the
 * other's plane and their unit normals agree to 2^-14 (sign made
 * canonical); the keys are cells of the normal (2^-14) and of the offset
 * from the scene's centre (2^-12 M), neighbouring cells joined, so every
 * such pair shares a group.
 * In each group, faces that share a corner are decided by their angles at
 * it (sorted: a fan of n faces costs n); the rest by a hierarchical grid:
 * a triangle sits in the cells of the level whose cell is as wide as its
 * bounding box (at most 2x2), and meets the triangles of its own level and
 * of the coarser ones in the cells it covers, but not those whose hub (the
 * corner the most faces share) is its own.  Pairs are decided by
 * separating axes in the plane, with a tolerance of 1e-9 of the
 * coordinates, so a shared edge is not an overlap.  O(n log n) for meshes
 * whose triangles each meet a bounded number of others' bounding boxes
 * away from their hubs.  Missed: faces narrower than about 2^-9 M, whose
 * float normals may disagree by more than the normal tolerance, and
 * planes whose two largest normal components have opposite signs and
 * equal sizes to about 2^-22 (the canonical sign may then differ).
 *
 * Owns nothing after return.  Thread-safety: re-entrant; reads the scene.
 */
#ifndef MCPM_OVERLAP_H
#define MCPM_OVERLAP_H

#include "scene.h"

struct overlap_result {
    int count;    /* triangles that repeat or overlap an earlier one */
    int first;    /* the lowest such triangle index, -1 if none */
    int partner;  /* an earlier triangle `first` overlaps, -1 if none */
    int exact;    /* of `count`, the exact repeats */
    long tests;   /* candidate pairs decided (the cost: about n per mesh) */
};

/* Fill r for the scene's triangles.  0, or -1 on out of memory (e filled). */
int overlap_find(const struct scene *s, struct overlap_result *r, struct err *e);

/* Load-time check: if faces repeat or overlap an earlier face in its
 * plane, one warning (kind "repeated face") at the first such face, saying
 * how many and which face it overlaps; at (file, line 0) when the scene
 * holds no face lines.  The faces stay: they are what the file says.  0, or
 * -1 on out of memory. */
int overlap_warn(struct scene *s, const char *file, struct err *e);

#endif
