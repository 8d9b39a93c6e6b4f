/* materials.h -- the material table mcpm built, for `--materials` and the
 * materials section of `--stats`.
 *
 * What it does: materials_write() prints, for each material of a loaded
 * scene, where it was defined (file:line of the newmtl or material line,
 * or of the first face that took the OBJ default), what it became -- as the
 * scene line that makes it, so a user can copy it into a scene file and
 * change it -- how many primitives use it, and, from the readers' notes
 * (scene.h, struct scene_note), every statement whose value it does not
 * use, what the MTL mapping changed, and which definitions a scene
 * `material` replaced.  materials_count() counts the same table for the
 * stats file.  Every line but the first reads `file:line: ...`.
 *
 * Owns nothing.  Thread-safety: reads the scene, writes one stream.
 */
#ifndef MCPM_MATERIALS_H
#define MCPM_MATERIALS_H

#include <stdio.h>

#include "scene.h"

struct materials_counts {
    int n;          /* materials */
    int from_mtl;   /* defined by an MTL file (and in use as such) */
    int from_scene; /* defined by a scene `material` line (or built in code) */
    int dflt;       /* the OBJ default grey: 1 if some face took it */
    int replaced;   /* MTL definitions a scene `material` replaced or overrode */
    int changed;    /* MTL materials whose mapping changed what the author asked for */
    int ignored;    /* statements whose value the material does not use */
    int unused;     /* materials no triangle or sphere uses */
    int emissive;   /* materials that emit */
};

void materials_count(const struct scene *s, struct materials_counts *c);

/* The table of scene s (read from `name`) to f.  0, or -1 on out of memory
 * or a stream error (ferror). */
int materials_write(const struct scene *s, const char *name, FILE *f);

#endif
