/* gen_ring.c -- write scenes/ring.obj, the metal ring of scenes/ring.scene.
 *
 * The ring is a thin-walled open cylinder standing on y = 0: an inner wall
 * (front faces toward the axis), an outer wall (front faces outward) and a
 * flat top rim (front face up), SEGMENTS quads each, fanned into triangles
 * by the importer.  Its bottom is left open: it stands on the floor.  The
 * mirror inner wall focuses light into the cardioid (coffee-cup) caustic
 * on the floor inside the ring.
 *
 * Usage: gen_ring [OUT.obj]   (default scenes/ring.obj; written to a
 * temporary beside it and renamed (io.h), so a failed run never leaves
 * half a file).
 */
#include <stdio.h>

#include "io.h"
#include "port.h"

#define SEGMENTS 96
#define R_IN 0.97
#define R_OUT 1.0
#define HEIGHT 0.6

/* Vertex numbers (1-based) of the four rings of points. */
static int vid(int ring, int k) { return 1 + ring * SEGMENTS + k % SEGMENTS; }

static int write_ring(FILE *f)
{
    int k, ring;
    static const double radius[4] = {R_IN, R_IN, R_OUT, R_OUT};
    static const double height[4] = {0, HEIGHT, HEIGHT, 0};
    if (fprintf(f, "# ring.obj -- written by tools/gen/gen_ring.c: %d segments, inner radius %g,\n"
                   "# outer radius %g, height %g, open at the bottom.\n"
                   "mtllib ring.mtl\no ring\nusemtl ring_metal\n",
                SEGMENTS, R_IN, R_OUT, HEIGHT) < 0)
        return -1;
    /* rings: 0 inner bottom, 1 inner top, 2 outer top, 3 outer bottom */
    for (ring = 0; ring < 4; ring++)
        for (k = 0; k < SEGMENTS; k++) {
            double a = 2 * MCPM_PI * k / SEGMENTS;
            if (fprintf(f, "v %.6f %.6f %.6f\n", radius[ring] * cos(a), height[ring],
                        radius[ring] * sin(a)) < 0)
                return -1;
        }
    for (k = 0; k < SEGMENTS; k++) {
        /* With angle a growing from +x toward +z, (a0, a1, a1 up) winds
         * counter-clockwise seen from the axis: the inner wall faces in. */
        if (fprintf(f, "f %d %d %d %d\n", vid(0, k), vid(0, k + 1), vid(1, k + 1), vid(1, k)) < 0 ||
            fprintf(f, "f %d %d %d %d\n", vid(1, k), vid(1, k + 1), vid(2, k + 1), vid(2, k)) < 0 ||
            fprintf(f, "f %d %d %d %d\n", vid(3, k), vid(2, k), vid(2, k + 1), vid(3, k + 1)) < 0)
            return -1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    const char *out = argc > 1 ? argv[1] : "scenes/ring.obj";
    struct io_out o;
    struct err e;
    char msg[ERR_MSG_MAX + ERR_FILE_MAX + 8];
    err_clear(&e);
    if (io_out_open(&o, out, &e) == 0) {
        if (write_ring(o.f) == 0 && io_out_commit(&o, &e) == 0)
            return 0;
        if (!e.msg[0])
            err_set(&e, out, 0, "cannot write: write error");
        io_out_abort(&o);
    }
    err_format(&e, msg, sizeof msg);
    fprintf(stderr, "gen_ring: %s\n", msg);
    return 1;
}
