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
 * rest grouped by plane (unit normal, sign made canonical, and offset,
 * both rounded: normals to 2^-20, offsets to 2^-30 of the scene's size),
 * then, in each plane, a hierarchical grid: a triangle sits in the cells
 * of the level whose cell is as wide as its bounding box (at most 2x2),
 * and meets the triangles of its own level and of the coarser ones in the
 * cells it covers.  Candidate pairs are decided by separating axes in the
 * plane, with a tolerance of 1e-9 of the coordinates, so a shared edge is
 * not an overlap.  O(n log n) for meshes whose triangles each meet a
 * bounded number of others' bounding boxes.  Planes that straddle a
 * rounding step by less than it (chance about 1e-10 per pair) are missed.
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
