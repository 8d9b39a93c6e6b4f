/* mesh.h -- the two test meshes of the Embree comparison (tools/bench/embree/).
 *
 * What it does: fills a scene with one of two triangle meshes, made here
 * from closed formulas so that every run, on every machine, traces the
 * same triangles (docs/performance.md, "Ray traversal: the BVH against
 * Embree", lists them):
 *
 *  - "cornell": the room [0, 5.55]^3 open towards -z (floor, ceiling, back,
 *    left and right wall, 2 triangles each), a 1.30 x 1.05 light quad just
 *    under the ceiling, and two UV spheres of 160 x 64 (40,332 triangles).
 *  - "spheres": an 8 x 8 grid of unit UV spheres of 128 x 64 standing on a
 *    30 x 30 ground quad (1,032,194 triangles).
 *
 * A UV sphere of nu segments and nv rings has nu (nv - 1) + 2 vertices
 * and 2 nu (nv - 1) triangles (the two poles are fans).  Every triangle's
 * front face, (v1 - v0) x (v2 - v0), points out of its sphere, up from a
 * floor, and into the room for the Cornell walls.  The planar faces come
 * first, then the spheres in the order of emesh_balls.
 *
 * The scene gets one diffuse material, the mesh's camera and a 512 x 512
 * image, so the renderer and the ray generators can use it as is.
 */
#ifndef MCPM_TOOLS_EMBREE_MESH_H
#define MCPM_TOOLS_EMBREE_MESH_H

#include "scene.h"

struct emesh_ball {
    vec3 centre;
    real radius;
    int nu, nv; /* segments around, rings from pole to pole */
};

#define EMESH_MAX_BALLS 64

/* The spheres of mesh `name` ("cornell" or "spheres") into out (room for
 * EMESH_MAX_BALLS); returns how many, or -1 for an unknown name. */
int emesh_balls(const char *name, struct emesh_ball *out);

/* Triangles of one UV sphere of nu segments and nv rings. */
long emesh_ball_ntris(int nu, int nv);

/* Fill the (freshly scene_init'ed) scene s with mesh `name`.  Returns 0,
 * or -1 with e filled (unknown name, out of memory). */
int emesh_make(const char *name, struct scene *s, struct err *e);

#endif
