/* mesh.c -- the test meshes of the Embree comparison (see mesh.h). */
#include <string.h>

#include "mesh.h"

#define EMESH_PI 3.14159265358979323846

/* The room's size, its light, and the grid of the spheres mesh. */
#define EMESH_ROOM 5.55
#define EMESH_GRID 8
#define EMESH_PITCH 2.5
#define EMESH_GROUND 15.0

long emesh_ball_ntris(int nu, int nv) { return 2L * nu * (nv - 1); }

int emesh_balls(const char *name, struct emesh_ball *out)
{
    int i, j, n = 0;
    if (!strcmp(name, "cornell")) {
        out[0].centre = v3(R(1.70), R(1.10), R(3.60));
        out[0].radius = R(1.10);
        out[1].centre = v3(R(3.75), R(0.90), R(1.80));
        out[1].radius = R(0.90);
        out[0].nu = out[1].nu = 160;
        out[0].nv = out[1].nv = 64;
        return 2;
    }
    if (strcmp(name, "spheres"))
        return -1;
    for (j = 0; j < EMESH_GRID; j++)
        for (i = 0; i < EMESH_GRID; i++, n++) {
            real x = (real)((i - (EMESH_GRID - 1) * 0.5) * EMESH_PITCH);
            real z = (real)((j - (EMESH_GRID - 1) * 0.5) * EMESH_PITCH);
            out[n].centre = v3(x, 1, z);
            out[n].radius = 1;
            out[n].nu = 128;
            out[n].nv = 64;
        }
    return n;
}

/* A parallelogram p, p + a, p + a + b, p + b as two triangles whose front
 * faces a x b. */
static int emesh_quad(struct scene *s, vec3 p, vec3 a, vec3 b, struct err *e)
{
    int v = s->nverts;
    if (scene_add_vert(s, p, e) < 0 || scene_add_vert(s, v3_add(p, a), e) < 0 ||
        scene_add_vert(s, v3_add(v3_add(p, a), b), e) < 0 || scene_add_vert(s, v3_add(p, b), e) < 0)
        return -1;
    if (scene_add_tri(s, v, v + 1, v + 2, 0, e) < 0 || scene_add_tri(s, v, v + 2, v + 3, 0, e) < 0)
        return -1;
    return 0;
}

/* Vertices of a UV sphere (rmath's sin and cos, so that every libm gives
 * the same bits): north pole, rings 1..nv-1 of nu points each
 * (ring j at polar angle pi j / nv), south pole. */
static int emesh_ball_verts(struct scene *s, const struct emesh_ball *b, struct err *e)
{
    int i, j;
    if (scene_add_vert(s, v3_add(b->centre, v3(0, b->radius, 0)), e) < 0)
        return -1;
    for (j = 1; j < b->nv; j++) {
        double th = EMESH_PI * j / b->nv, y = rm_cos(th), rho = rm_sin(th);
        for (i = 0; i < b->nu; i++) {
            double ph = 2 * EMESH_PI * i / b->nu;
            vec3 d = v3((real)(rho * rm_cos(ph)), (real)y, (real)(rho * rm_sin(ph)));
            if (scene_add_vert(s, v3_madd(b->centre, d, b->radius), e) < 0)
                return -1;
        }
    }
    return scene_add_vert(s, v3_add(b->centre, v3(0, -b->radius, 0)), e) < 0 ? -1 : 0;
}

/* The triangles, wound so that the front faces outwards: a ring visited
 * with growing azimuth turns clockwise seen from the north pole. */
static int emesh_ball(struct scene *s, const struct emesh_ball *b, struct err *e)
{
    int n0 = s->nverts, nu = b->nu, south, i, j;
    if (emesh_ball_verts(s, b, e) < 0)
        return -1;
    south = s->nverts - 1;
    for (i = 0; i < nu; i++) {
        int i1 = (i + 1) % nu, top = n0 + 1, bot = n0 + 1 + (b->nv - 2) * nu;
        if (scene_add_tri(s, n0, top + i1, top + i, 0, e) < 0 || scene_add_tri(s, south, bot + i, bot + i1, 0, e) < 0)
            return -1;
        for (j = 0; j + 2 < b->nv; j++) {
            int up = n0 + 1 + j * nu, lo = up + nu;
            if (scene_add_tri(s, up + i, lo + i1, lo + i, 0, e) < 0 ||
                scene_add_tri(s, up + i, up + i1, lo + i1, 0, e) < 0)
                return -1;
        }
    }
    return 0;
}

static int emesh_cornell_room(struct scene *s, struct err *e)
{
    real L = (real)EMESH_ROOM;
    vec3 x = v3(L, 0, 0), y = v3(0, L, 0), z = v3(0, 0, L);
    if (emesh_quad(s, v3(0, 0, 0), z, x, e) < 0 ||        /* floor, up */
        emesh_quad(s, v3(0, L, 0), x, z, e) < 0 ||        /* ceiling, down */
        emesh_quad(s, v3(0, 0, L), y, x, e) < 0 ||        /* back wall, towards -z */
        emesh_quad(s, v3(0, 0, 0), y, z, e) < 0 ||        /* left wall x = 0, towards +x */
        emesh_quad(s, v3(L, 0, 0), z, y, e) < 0)          /* right wall, towards -x */
        return -1;
    /* light, facing down, 1 cm under the ceiling */
    return emesh_quad(s, v3(R(2.13), R(5.54), R(2.27)), v3(R(1.30), 0, 0), v3(0, 0, R(1.05)), e);
}

static void emesh_camera(struct scene *s, vec3 eye, vec3 look, real fov)
{
    s->camera.eye = eye;
    s->camera.look = look;
    s->camera.up = v3(0, 1, 0);
    s->camera.fov_deg = fov;
    s->has_camera = 1;
    s->width = s->height = 512;
}

int emesh_make(const char *name, struct scene *s, struct err *e)
{
    struct emesh_ball balls[EMESH_MAX_BALLS];
    struct scene_material m;
    int n = emesh_balls(name, balls), i;
    real g = (real)EMESH_GROUND;
    if (n < 0)
        return err_set(e, "", 0, "unknown mesh '%s' (cornell or spheres)", name);
    memset(&m, 0, sizeof m);
    strcpy(m.name, "grey");
    m.kind = MAT_DIFFUSE;
    m.color = v3(R(0.7), R(0.7), R(0.7));
    if (scene_add_material(s, &m, e) < 0)
        return -1;
    if (!strcmp(name, "cornell")) {
        real c = (real)(EMESH_ROOM / 2);
        if (emesh_cornell_room(s, e) < 0)
            return -1;
        emesh_camera(s, v3(c, c, R(-7.5)), v3(c, c, 0), R(39.3));
    } else {
        if (emesh_quad(s, v3(-g, 0, -g), v3(0, 0, 2 * g), v3(2 * g, 0, 0), e) < 0)
            return -1;
        emesh_camera(s, v3(0, 11, 17), v3(0, 0, R(0.5)), 55);
    }
    for (i = 0; i < n; i++)
        if (emesh_ball(s, &balls[i], e) < 0)
            return -1;
    return 0;
}
