/* parse.h -- the scene-file reader.
 *
 * What it does: reads mcpm's line-based, OBJ-like scene format (grammar,
 * units and valid ranges in docs/scene-format.md) into a struct scene and
 * validates it, so that every later module may trust the invariants listed
 * in scene.h.  `include FILE.obj` hands the file to the OBJ/MTL importer
 * (obj.h); `include FILE.scene` reads another scene file, paths relative to
 * the including file's folder, cycles rejected.  Per file state: vertex
 * numbering (`f` indices count that file's own `v` lines) and the current
 * `use` material both start fresh in each file.
 *
 * A bare .obj (by its name) is a scene too: the OBJ/MTL importer reads it
 * as if a scene file included it.  A scene without a camera line gets the
 * camera that frames its geometry (scene_frame_camera) and a warning
 * (kind "camera") that gives that camera as a line.
 *
 * Errors are values [docs/design.md, "Errors are values"]: -1 and `e`
 * filled with the offending file, its 1-based line and a short lower-case
 * message naming the token
 * (e.g. "unknown directive 'spere'"); whole-scene problems ("scene has no geometry") are reported at line 0 of the top file.  The
 * reader never prints.
 *
 * Owns: nothing after return; `s` receives all data.  Both functions start
 * with scene_init(s) (so `s` must not hold data) and, success or not, leave
 * `s` for the caller to scene_free().
 * Thread-safety: re-entrant; distinct scenes may be parsed concurrently.
 */
#ifndef MCPM_PARSE_H
#define MCPM_PARSE_H

#include "scene.h"

/* Read the scene file at `path` (and what it includes). */
int parse_scene_file(const char *path, struct scene *s, struct err *e);

/* Parse scene text held in memory; `name` is used in messages and as the
 * base for relative include paths (its directory). */
int parse_scene_string(const char *text, const char *name, struct scene *s, struct err *e);

/* A scene a render can show: something emits (a material with non-zero
 * emission on a sphere or a face of non-zero area, or a point light of
 * non-zero intensity).  0, or -1 with a message at (name, 0) that says how
 * to add a light. */
int parse_check_light(const struct scene *s, const char *name, struct err *e);

#endif
