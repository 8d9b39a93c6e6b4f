/* scene.h -- the parsed, validated scene: plain public arrays.
 *
 * What it does: holds what a scene file describes -- vertices, triangles,
 * analytic spheres, materials, point lights, the camera and image size --
 * as flat arrays with index links (no per-object malloc).  parse/obj fill
 * it, bvh/light/pt/photon read it.  A primitive id `prim` numbers triangles
 * first, then spheres: prim < ntris is triangle prim, otherwise sphere
 * prim - ntris.
 *
 * Invariants after a successful parse: every index is in range, every
 * number finite, radii > 0, ior >= 1, width/height in [1, SCENE_MAX_RES],
 * degenerate (zero-area) triangles removed or never created.
 *
 * Owns: all arrays (freed by scene_free).  Thread-safety: read-only after
 * loading; any number of threads may read it.
 */
#ifndef MCPM_SCENE_H
#define MCPM_SCENE_H

#include "err.h"
#include "vec.h"

#define SCENE_MAX_RES 16384
#define SCENE_NAME_MAX 64
/* Geometry limit: every vertex, sphere centre and radius, camera position
 * and point light within |x| <= 1e12.  The watertight triangle test forms
 * products of three coordinate differences (up to (2e12)^3 = 8e36 < FLT_MAX);
 * beyond it they overflow and triangles silently vanish. */
#define SCENE_COORD_MAX 1e12
/* ... and the whole scene's bounding box at least 1e-9 wide: below about
 * 1e-12 those products underflow (measured: a scene scaled to 1e-14
 * renders 30 % dark). */
#define SCENE_EXTENT_MIN 1e-9
/* Smallest sphere radius relative to max|centre_i|: 2^10 ulps of the
 * centre (float: r >= 2^-13 |c|, e.g. radius 0.12 at distance 1000;
 * double: r >= 2^-42 |c|).  Measured on a white furnace (albedo 0.5, exact
 * answer 2) centred at (1,1,1), float, same seed: error +0.36 % at 2^10
 * ulps (r = 1e-4), +1.2 % at 2^8, +3.9 % at 2^6, +19 % at 2^3 (r = 1e-6):
 * the hit points and ray origins are quantised to an ulp of the centre. */
#define SCENE_SPHERE_MIN_REL ((real)1024 * REAL_EPSILON)

/* Material kinds.  In Heckbert's path notation a vertex on MAT_DIFFUSE is
 * `D` (any non-delta BSDF), on MAT_MIRROR or MAT_GLASS it is `S` (delta
 * BSDF); see bsdf_vertex_kind(). */
enum scene_mat_kind {
    MAT_DIFFUSE = 0, /* Lambertian, albedo = color */
    MAT_MIRROR = 1,  /* ideal mirror, reflectance = color */
    MAT_GLASS = 2    /* smooth dielectric, index ior, transmission tint = color */
};

/* Where a reader found something: file `file` of scene.files (-1: built
 * in code, not read) and its 1-based line. */
struct scene_origin {
    int file, line;
};

struct scene_material {
    char name[SCENE_NAME_MAX];
    enum scene_mat_kind kind;
    vec3 color;     /* albedo / reflectance / tint, each channel in [0,1] */
    real ior;       /* MAT_GLASS only; >= 1 */
    vec3 emission;  /* emitted radiance Le (W sr^-1 m^-2); zero = not a light */
    int two_sided;  /* emission on both faces (else only the front face) */
    int replaceable; /* read from an MTL file (or the OBJ default): a scene
                        `material` of the same name replaces it */
    struct scene_origin at; /* its definition: the newmtl or material line, or
                               the first face that took the OBJ default */
};

/* What a material's definition asked for that the material does not do,
 * for --materials (materials.h): "ignored: STATEMENT" for each statement
 * whose value it does not use, "changed: ..." where the MTL mapping
 * changed the kind, "replaced: ..." / "not used: ..." for an MTL definition
 * a scene `material` overrides.  A note of mat -1 was withdrawn. */
#define SCENE_NOTE_MAX 192
struct scene_note {
    int mat;
    struct scene_origin at;
    char text[SCENE_NOTE_MAX];
};

/* Front face of a triangle: the side (v1-v0)x(v2-v0) points to (counter-
 * clockwise winding seen from the front).  A sphere's front is outside. */
struct scene_tri {
    int v[3]; /* indices into scene.verts */
    int mat;  /* index into scene.mats */
};

/* Vertex normals of a smooth triangle (OBJ `f v//vn`): indices into
 * scene.normals, the shading normal interpolated from them at a hit
 * (scene_shading_normal). */
struct scene_tri_vn {
    int n[3];
};

struct scene_sphere {
    vec3 center;
    real radius;
    int mat;
};

struct scene_point_light {
    vec3 pos;
    vec3 intensity; /* radiant intensity I (W sr^-1) */
};

struct scene_camera {
    vec3 eye, look, up;
    real fov_deg; /* vertical field of view, degrees, in (0, 180) */
};

struct scene {
    vec3 *verts;
    int nverts, cap_verts;
    struct scene_tri *tris;
    int ntris, cap_tris;
    struct scene_sphere *spheres;
    int nspheres, cap_spheres;
    vec3 *normals;              /* unit vertex normals (OBJ vn; zero if the file's was) */
    int nnormals, cap_normals;
    struct scene_tri_vn *tri_vn; /* triangles 0..ntri_vn-1 (n[0] < 0: flat), NULL: all */
    int ntri_vn, cap_tri_vn;     /* flat; triangles from ntri_vn on are flat */
    struct scene_material *mats;
    int nmats, cap_mats;
    struct scene_point_light *points;
    int npoints, cap_points;
    struct scene_camera camera;
    int has_camera;
    int width, height; /* image size in pixels */
    struct err_warnings warnings; /* what the readers accepted with a caveat */
    /* Where things were read, for messages: the files, in the order the
     * readers opened them (each name once), and the face line of each
     * triangle (tri_at[i] for i < ntri_at; the readers fill it, the scene
     * reader frees it after its load-time checks). */
    char **files;
    int nfiles, cap_files;
    struct scene_origin *tri_at;
    int ntri_at, cap_tri_at;
    struct scene_note *notes; /* the materials' notes, in the order made */
    int nnotes, cap_notes;
};

/* An empty scene (all arrays NULL, default 256x256 image, no camera). */
void scene_init(struct scene *s);
void scene_free(struct scene *s);

/* Appenders: grow the arrays; return the new index, or -1 on out-of-memory
 * (with `e` filled). */
/* 0 if p is within SCENE_COORD_MAX, else -1 with a message in e. */
int scene_check_coord(vec3 p, struct err *e);
/* 0 if the scene's bounding box is at least SCENE_EXTENT_MIN wide. */
int scene_check_extent(const struct scene *s, struct err *e);
/* The add functions refuse coordinates beyond SCENE_COORD_MAX and spheres
 * smaller than SCENE_SPHERE_MIN_REL of their position (-1, e filled). */
int scene_add_vert(struct scene *s, vec3 p, struct err *e);
int scene_add_tri(struct scene *s, int a, int b, int c, int mat, struct err *e);
int scene_add_sphere(struct scene *s, vec3 c, real r, int mat, struct err *e);
int scene_add_material(struct scene *s, const struct scene_material *m, struct err *e);
int scene_add_point(struct scene *s, vec3 pos, vec3 intensity, struct err *e);

/* Index of file `name` in s->files, added if new; -1 on out of memory. */
int scene_add_file(struct scene *s, const char *name, struct err *e);
/* The name of file i, "" for -1 (built in code). */
const char *scene_file_name(const struct scene *s, int i);
/* A note on material `mat` (-2: the material being read, whose index is
 * not known yet) at (file, line); text is cut to SCENE_NOTE_MAX - 1 bytes
 * and escaped (err_escape).  The index of the note, or -1 on out of memory. */
int scene_add_note(struct scene *s, int mat, int file, int line, const char *text,
                   struct err *e);
/* Withdraw the notes of material `mat` (it was replaced). */
void scene_drop_notes(struct scene *s, int mat);

/* Triangles [first, ntris) were read at (file, line).  0, or -1 on out of
 * memory. */
int scene_note_tris(struct scene *s, int first, int file, int line, struct err *e);
/* Where triangle t was read ({-1, 0} when not known). */
struct scene_origin scene_tri_origin(const struct scene *s, int t);

/* Faces that repeat an earlier face exactly: the same three vertex
 * positions in the same cyclic order (so also the same front), whatever
 * the vertex indices.  Returns how many triangles repeat an earlier one,
 * or -1 on out of memory (e filled). */
int scene_count_repeated_faces(const struct scene *s, struct err *e);

/* 0 if camera c is usable: eye and look within SCENE_COORD_MAX, apart,
 * up not along the view, fov in (0, 180); else -1 with a message. */
int scene_camera_check(const struct scene_camera *c, struct err *e);

/* The default camera, for a scene without one (a bare OBJ): it looks at the
 * centre of the geometry's bounding box from the +z side (OBJ's front
 * view), y up, a 40 degree vertical field of view, at the distance r /
 * sin(20 degrees) that puts the box's bounding sphere (radius r, half the
 * diagonal) just inside the view's vertical extent (docs/scene-format.md). */
void scene_frame_camera(struct scene *s);

/* Index of the material named `name`, or -1. */
int scene_find_material(const struct scene *s, const char *name);

/* Number of primitives (triangles + spheres). */
MCPM_INLINE int scene_nprims(const struct scene *s) { return s->ntris + s->nspheres; }
/* Material of primitive `prim`. */
MCPM_INLINE int scene_prim_mat(const struct scene *s, int prim)
{
    return prim < s->ntris ? s->tris[prim].mat : s->spheres[prim - s->ntris].mat;
}

/* Axis-aligned bounds of all geometry and point lights (lo > hi if empty). */
void scene_bounds(const struct scene *s, vec3 *lo, vec3 *hi);

/* Geometric facts of a triangle: area and unit front normal. */
real scene_tri_area(const struct scene *s, int tri);
vec3 scene_tri_normal(const struct scene *s, int tri);

/* Smooth shading [docs/algorithm.md, "Shading normals"].  A vertex
 * normal n (OBJ `vn`), stored unit (a zero n stays zero); returns its
 * index, or -1 on out of memory (e filled). */
int scene_add_normal(struct scene *s, vec3 n, struct err *e);
/* Triangle tri shades smooth with vertex normals a, b, c (indices from
 * scene_add_normal); a triangle one of whose normals is zero stays flat.
 * 0, or -1 on out of memory. */
int scene_set_tri_normals(struct scene *s, int tri, int a, int b, int c, struct err *e);
/* Forget every vertex normal: all triangles shade flat (--shading-normals off). */
void scene_drop_normals(struct scene *s);
/* Number of triangles that shade smooth. */
int scene_smooth_tris(const struct scene *s);
/* The shading normal of triangle tri at barycentrics (u, v) (bvh_hit):
 * its vertex normals interpolated, normalised and turned to the side of
 * the unit geometric normal ng.  Returns 0 (and *ns = ng) when the
 * triangle is flat or the interpolation leaves no direction on ng's side. */
int scene_shading_normal(const struct scene *s, int tri, real u, real v, vec3 ng, vec3 *ns);

/* Multiply every position (vertices, sphere centres and radii, point light
 * positions, camera eye/look) by k.  Used by the scale-invariance test. */
void scene_scale(struct scene *s, real k);

#endif
