/* obj.h -- Wavefront OBJ/MTL importer.
 *
 * What it does: obj_load() appends the triangles of a Wavefront .obj file
 * (and the materials of the .mtl files its `mtllib` lines name) to a
 * struct scene.  Polygons are fanned into triangles (I,J,K), (I,K,L), ...;
 * zero-area triangles are dropped; texture coordinates are range-checked
 * but not stored; vertex normals (`vn`) are stored, and a face whose
 * corners name them shades smooth (scene_shading_normal).
 * MTL statements map onto the three material kinds as documented in
 * docs/scene-format.md ("OBJ/MTL import"); a material name that already
 * exists in the scene is an error unless both definitions are identical
 * (so two .obj files may share one .mtl).
 *
 * Lines and numbers are read by lex.h, shared with the scene reader.
 * References: the Wavefront OBJ and MTL specifications (Wavefront
 * Technologies, "Advanced Visualizer" manual, appendices B1 and B2).
 *
 * Owns: nothing beyond the call; appends to the caller's scene.  Errors
 * are values: -1 with `e` holding file, 1-based line and message; the scene
 * is then partially filled but always safe to scene_free().
 * Thread-safety: re-entrant (no globals); one scene per thread.
 */
#ifndef MCPM_OBJ_H
#define MCPM_OBJ_H

#include <stddef.h>

#include "scene.h"

/* Import the .obj at `path` (+ its mtllib files, relative to its folder). */
int obj_load(const char *path, struct scene *s, struct err *e);

/* The same, from text in memory; `name` is used in messages and its folder
 * is the base of relative mtllib paths. */
int obj_load_text(const char *text, const char *name, struct scene *s, struct err *e);

/* Read a whole file into a malloc'd NUL-terminated string (*text, caller
 * frees).  Failing to open/read is reported at (efile, eline); a NUL byte
 * inside the file is an error at its own line.  Devices, FIFOs, directories
 * and files over IO_READ_MAX (1 GiB) are refused unread (io.h). */
int obj_read_text(const char *path, char **text, const char *efile, int eline, struct err *e);

/* The folder of `base` + rel (rel as is if absolute), malloc'd (caller
 * frees; no length limit but the OS's); NULL when out of memory. */
char *obj_path_join(const char *base, const char *rel);

#endif
