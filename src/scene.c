/* scene.c -- see scene.h.  Growable arrays with doubling capacity. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "scene.h"

void scene_init(struct scene *s)
{
    memset(s, 0, sizeof *s);
    s->width = 256;
    s->height = 256;
}

void scene_free(struct scene *s)
{
    free(s->verts);
    free(s->tris);
    free(s->spheres);
    free(s->mats);
    free(s->points);
    while (s->nfiles > 0)
        free(s->files[--s->nfiles]);
    free(s->files);
    free(s->tri_at);
    free(s->notes);
    free(s->normals);
    free(s->tri_vn);
    scene_init(s);
}

/* Make room for one more element of size `sz` in *arr (count n, capacity *cap). */
static int grow(void **arr, int n, int *cap, size_t sz, struct err *e)
{
    void *p;
    int nc;
    if (n < *cap)
        return 0;
    if (*cap > (1 << 29))
        return err_set(e, NULL, 0, "scene too large");
    nc = *cap ? *cap * 2 : 16;
    if ((size_t)nc > SIZE_MAX / sz) /* a 32-bit size_t: nc * sz would wrap */
        return err_oom(e, NULL, 0, "the scene", SIZE_MAX);
    p = realloc(*arr, (size_t)nc * sz);
    if (!p)
        return err_oom(e, NULL, 0, "the scene", (size_t)nc * sz);
    *arr = p;
    *cap = nc;
    return 0;
}

#define GROW(s, arr, n, cap, e) grow((void **)&(s)->arr, (s)->n, &(s)->cap, sizeof *(s)->arr, e)

int scene_check_coord(vec3 p, struct err *e)
{
    if (!((double)v3_max_abs(p) <= SCENE_COORD_MAX))
        return err_set(e, NULL, 0,
                       "coordinate %g beyond the geometry limit %g (the intersection tests "
                       "would overflow): scale the scene down",
                       (double)v3_max_abs(p), SCENE_COORD_MAX);
    return 0;
}

int scene_check_extent(const struct scene *s, struct err *e)
{
    vec3 lo, hi;
    double ext;
    scene_bounds(s, &lo, &hi);
    ext = (double)v3_max_comp(v3_sub(hi, lo));
    if (!(ext >= SCENE_EXTENT_MIN))
        return err_set(e, NULL, 0,
                       "scene is only %g units wide (at least %g: products of three "
                       "coordinates would underflow): scale the scene up",
                       ext, SCENE_EXTENT_MIN);
    return 0;
}

int scene_camera_check(const struct scene_camera *c, struct err *e)
{
    vec3 dir = v3_sub(c->look, c->eye);
    if (scene_check_coord(c->eye, e) || scene_check_coord(c->look, e))
        return -1;
    if (!(c->fov_deg > 0 && c->fov_deg < 180))
        return err_set(e, NULL, 0, "camera fov %g is not in (0, 180)", (double)c->fov_deg);
    if (v3_dot(dir, dir) == 0)
        return err_set(e, NULL, 0, "camera eye and look-at coincide");
    /* The camera builds right = dir x up; a near-zero cross product would
     * make that frame meaningless. */
    if (v3_len(v3_cross(v3_norm(dir), v3_norm(c->up))) < R(1e-4))
        return err_set(e, NULL, 0, "camera up is parallel to the view direction");
    return 0;
}

void scene_frame_camera(struct scene *s)
{
    /* sin(20 degrees): half the default field of view */
    const double sin_half = 0.34202014332566873;
    vec3 lo = v3(REAL_MAX, REAL_MAX, REAL_MAX), hi = v3(-REAL_MAX, -REAL_MAX, -REAL_MAX), c;
    double r;
    int i, k;
    for (i = 0; i < s->ntris; i++)
        for (k = 0; k < 3; k++) {
            lo = v3_min(lo, s->verts[s->tris[i].v[k]]);
            hi = v3_max(hi, s->verts[s->tris[i].v[k]]);
        }
    for (i = 0; i < s->nspheres; i++) {
        real rad = s->spheres[i].radius;
        lo = v3_min(lo, v3_sub(s->spheres[i].center, v3(rad, rad, rad)));
        hi = v3_max(hi, v3_add(s->spheres[i].center, v3(rad, rad, rad)));
    }
    c = v3_scale(v3_add(lo, hi), R(0.5));
    r = 0.5 * (double)v3_len(v3_sub(hi, lo));
    s->camera.look = c;
    s->camera.eye = v3(c.x, c.y, (real)((double)c.z + r / sin_half));
    s->camera.up = v3(0, 1, 0);
    s->camera.fov_deg = 40;
    s->has_camera = 1;
}

int scene_add_vert(struct scene *s, vec3 p, struct err *e)
{
    if (scene_check_coord(p, e) || GROW(s, verts, nverts, cap_verts, e))
        return -1;
    s->verts[s->nverts] = p;
    return s->nverts++;
}

int scene_add_tri(struct scene *s, int a, int b, int c, int mat, struct err *e)
{
    if (GROW(s, tris, ntris, cap_tris, e))
        return -1;
    s->tris[s->ntris].v[0] = a;
    s->tris[s->ntris].v[1] = b;
    s->tris[s->ntris].v[2] = c;
    s->tris[s->ntris].mat = mat;
    return s->ntris++;
}

int scene_add_sphere(struct scene *s, vec3 c, real r, int mat, struct err *e)
{
    if (scene_check_coord(c, e) || scene_check_coord(v3(r, 0, 0), e))
        return -1;
    /* A sphere only a few ulps of its own position wide cannot be hit,
     * shaded or left accurately in this precision [scene.h]. */
    if (!(r >= SCENE_SPHERE_MIN_REL * v3_max_abs(c)))
        return err_set(e, NULL, 0,
                       "sphere of radius %g at distance %g from the origin is too small for %s "
                       "precision (radius must be >= %g here): move the scene nearer the origin "
                       "or build with make REAL=double",
                       (double)r, (double)v3_max_abs(c), REAL_NAME,
                       (double)(SCENE_SPHERE_MIN_REL * v3_max_abs(c)));
    if (GROW(s, spheres, nspheres, cap_spheres, e))
        return -1;
    s->spheres[s->nspheres].center = c;
    s->spheres[s->nspheres].radius = r;
    s->spheres[s->nspheres].mat = mat;
    return s->nspheres++;
}

int scene_add_material(struct scene *s, const struct scene_material *m, struct err *e)
{
    if (GROW(s, mats, nmats, cap_mats, e))
        return -1;
    s->mats[s->nmats] = *m;
    return s->nmats++;
}

int scene_add_point(struct scene *s, vec3 pos, vec3 intensity, struct err *e)
{
    if (scene_check_coord(pos, e) || GROW(s, points, npoints, cap_points, e))
        return -1;
    s->points[s->npoints].pos = pos;
    s->points[s->npoints].intensity = intensity;
    return s->npoints++;
}

int scene_add_file(struct scene *s, const char *name, struct err *e)
{
    size_t n = strlen(name) + 1;
    int i;
    for (i = 0; i < s->nfiles; i++)
        if (strcmp(s->files[i], name) == 0)
            return i;
    if (GROW(s, files, nfiles, cap_files, e))
        return -1;
    if (!(s->files[s->nfiles] = (char *)malloc(n)))
        return err_oom(e, NULL, 0, "a file name", n);
    memcpy(s->files[s->nfiles], name, n);
    return s->nfiles++;
}

const char *scene_file_name(const struct scene *s, int i)
{
    return i >= 0 && i < s->nfiles ? s->files[i] : "";
}

int scene_add_note(struct scene *s, int mat, int file, int line, const char *text,
                   struct err *e)
{
    struct scene_note *n;
    if (GROW(s, notes, nnotes, cap_notes, e))
        return -1;
    n = &s->notes[s->nnotes];
    n->mat = mat;
    n->at.file = file;
    n->at.line = line;
    err_escape(n->text, sizeof n->text, text);
    return s->nnotes++;
}

void scene_drop_notes(struct scene *s, int mat)
{
    int i;
    for (i = 0; i < s->nnotes; i++)
        if (s->notes[i].mat == mat)
            s->notes[i].mat = -1;
}

int scene_note_tris(struct scene *s, int first, int file, int line, struct err *e)
{
    while (s->ntri_at < s->ntris) {
        int k = s->ntri_at;
        if (GROW(s, tri_at, ntri_at, cap_tri_at, e))
            return -1;
        s->tri_at[k].file = k >= first ? file : -1;
        s->tri_at[k].line = k >= first ? line : 0;
        s->ntri_at++;
    }
    return 0;
}

struct scene_origin scene_tri_origin(const struct scene *s, int t)
{
    struct scene_origin o = {-1, 0};
    return t >= 0 && t < s->ntri_at ? s->tri_at[t] : o;
}

int scene_find_material(const struct scene *s, const char *name)
{
    int i;
    for (i = 0; i < s->nmats; i++)
        if (strcmp(s->mats[i].name, name) == 0)
            return i;
    return -1;
}

/* A face as its three vertex positions, starting from the smallest
 * (x, then y, then z): every rotation of a face gives the same key. */
struct scene_face_key {
    real k[9];
};

static int scene_vert_less(vec3 a, vec3 b)
{
    return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
}

static void scene_face_key(const struct scene *s, int t, struct scene_face_key *key)
{
    const int *v = s->tris[t].v;
    int r = 0, j;
    if (scene_vert_less(s->verts[v[1]], s->verts[v[r]]))
        r = 1;
    if (scene_vert_less(s->verts[v[2]], s->verts[v[r]]))
        r = 2;
    for (j = 0; j < 3; j++) {
        vec3 p = s->verts[v[(r + j) % 3]];
        key->k[3 * j] = p.x;
        key->k[3 * j + 1] = p.y;
        key->k[3 * j + 2] = p.z;
    }
}

static int scene_face_cmp(const void *a, const void *b)
{
    const real *x = ((const struct scene_face_key *)a)->k, *y = ((const struct scene_face_key *)b)->k;
    int i;
    for (i = 0; i < 9; i++)
        if (x[i] != y[i])
            return x[i] < y[i] ? -1 : 1;
    return 0;
}

int scene_count_repeated_faces(const struct scene *s, struct err *e)
{
    struct scene_face_key *keys;
    int i, n = 0;
    if (s->ntris < 2)
        return 0;
    keys = malloc((size_t)s->ntris * sizeof *keys);
    if (!keys)
        return err_oom(e, NULL, 0, "the repeated-face check", (size_t)s->ntris * sizeof *keys);
    for (i = 0; i < s->ntris; i++)
        scene_face_key(s, i, &keys[i]);
    qsort(keys, (size_t)s->ntris, sizeof *keys, scene_face_cmp);
    for (i = 1; i < s->ntris; i++)
        n += scene_face_cmp(&keys[i - 1], &keys[i]) == 0;
    free(keys);
    return n;
}

void scene_bounds(const struct scene *s, vec3 *lo, vec3 *hi)
{
    int i;
    *lo = v3(REAL_MAX, REAL_MAX, REAL_MAX);
    *hi = v3(-REAL_MAX, -REAL_MAX, -REAL_MAX);
    for (i = 0; i < s->ntris; i++) {
        int k;
        for (k = 0; k < 3; k++) {
            *lo = v3_min(*lo, s->verts[s->tris[i].v[k]]);
            *hi = v3_max(*hi, s->verts[s->tris[i].v[k]]);
        }
    }
    for (i = 0; i < s->nspheres; i++) {
        real r = s->spheres[i].radius;
        vec3 c = s->spheres[i].center;
        *lo = v3_min(*lo, v3_sub(c, v3(r, r, r)));
        *hi = v3_max(*hi, v3_add(c, v3(r, r, r)));
    }
    for (i = 0; i < s->npoints; i++) {
        *lo = v3_min(*lo, s->points[i].pos);
        *hi = v3_max(*hi, s->points[i].pos);
    }
}

real scene_tri_area(const struct scene *s, int tri)
{
    const int *v = s->tris[tri].v;
    vec3 e1 = v3_sub(s->verts[v[1]], s->verts[v[0]]);
    vec3 e2 = v3_sub(s->verts[v[2]], s->verts[v[0]]);
    /* in double: |e1 x e2|^2 of a triangle 1e10 wide overflows a float */
    double cx = (double)e1.y * (double)e2.z - (double)e1.z * (double)e2.y;
    double cy = (double)e1.z * (double)e2.x - (double)e1.x * (double)e2.z;
    double cz = (double)e1.x * (double)e2.y - (double)e1.y * (double)e2.x;
    return (real)(0.5 * sqrt(cx * cx + cy * cy + cz * cz));
}

vec3 scene_tri_normal(const struct scene *s, int tri)
{
    const int *v = s->tris[tri].v;
    vec3 e1 = v3_sub(s->verts[v[1]], s->verts[v[0]]);
    vec3 e2 = v3_sub(s->verts[v[2]], s->verts[v[0]]);
    return v3_norm_big(v3_cross(e1, e2));
}

void scene_scale(struct scene *s, real k)
{
    int i;
    for (i = 0; i < s->nverts; i++)
        s->verts[i] = v3_scale(s->verts[i], k);
    for (i = 0; i < s->nspheres; i++) {
        s->spheres[i].center = v3_scale(s->spheres[i].center, k);
        s->spheres[i].radius *= k;
    }
    /* A point light's irradiance falls as I/d^2: scale I by k^2 so the
     * image is unchanged. */
    for (i = 0; i < s->npoints; i++) {
        s->points[i].pos = v3_scale(s->points[i].pos, k);
        s->points[i].intensity = v3_scale(s->points[i].intensity, k * k);
    }
    s->camera.eye = v3_scale(s->camera.eye, k);
    s->camera.look = v3_scale(s->camera.look, k);
}

int scene_add_normal(struct scene *s, vec3 n, struct err *e)
{
    if (GROW(s, normals, nnormals, cap_normals, e))
        return -1;
    s->normals[s->nnormals] = v3_norm_big(n);
    return s->nnormals++;
}

int scene_set_tri_normals(struct scene *s, int tri, int a, int b, int c, struct err *e)
{
    struct scene_tri_vn *t;
    if (v3_is_zero(s->normals[a]) || v3_is_zero(s->normals[b]) || v3_is_zero(s->normals[c]))
        return 0;
    while (s->ntri_vn <= tri) { /* the triangles before tri without normals are flat */
        if (GROW(s, tri_vn, ntri_vn, cap_tri_vn, e))
            return -1;
        s->tri_vn[s->ntri_vn++].n[0] = -1;
    }
    t = &s->tri_vn[tri];
    t->n[0] = a;
    t->n[1] = b;
    t->n[2] = c;
    return 0;
}

void scene_drop_normals(struct scene *s)
{
    s->ntri_vn = 0;
}

int scene_smooth_tris(const struct scene *s)
{
    int i, n = 0;
    for (i = 0; i < s->ntri_vn; i++)
        n += s->tri_vn[i].n[0] >= 0;
    return n;
}

int scene_shading_normal(const struct scene *s, int tri, real u, real v, vec3 ng, vec3 *ns)
{
    const int *k;
    vec3 n;
    real d;
    *ns = ng;
    if (tri >= s->ntri_vn || s->tri_vn[tri].n[0] < 0)
        return 0;
    k = s->tri_vn[tri].n;
    n = v3_add(v3_add(v3_scale(s->normals[k[0]], 1 - u - v), v3_scale(s->normals[k[1]], u)),
               v3_scale(s->normals[k[2]], v));
    n = v3_norm_big(n);
    d = v3_dot(n, ng);
    if (!(d != 0) || !v3_isfinite(n))
        return 0;
    /* the file's normals may disagree with its winding: the geometric
     * front decides which side is which, the vn only the tilt */
    *ns = d < 0 ? v3_neg(n) : n;
    return 1;
}
