/* mtl.h -- the Wavefront MTL reader behind obj.h's `mtllib`.
 *
 * What it does: mtl_load() reads one .mtl file and appends its materials
 * to a struct scene, each `newmtl` block mapped onto the three mcpm kinds
 * by the table of docs/scene-format.md ("OBJ/MTL import"); statements mcpm
 * does not model are skipped with one warning per kind, and what a mapping
 * drops of what the author asked for is named once per material.
 * References: the Wavefront MTL specification (Wavefront Technologies,
 * "Advanced Visualizer" manual, appendix B2); the choices where importers
 * differ follow Blender's and tinyobjloader's, as docs/scene-format.md says.
 *
 * Owns nothing beyond the call.  Errors are values: -1 with `e` holding
 * file, line and message (open errors at the obj's line efile:eline).
 * Thread-safety: re-entrant; one scene per thread.
 */
#ifndef MCPM_MTL_H
#define MCPM_MTL_H

#include "scene.h"

int mtl_load(const char *path, const char *efile, int eline, struct scene *s, struct err *e);

#endif
