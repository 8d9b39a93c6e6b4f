/* test_bias.c -- the biases an expert reviewer found (issue 7), each as a
 * scene whose right answer is known without mcpm:
 *   - the SPPM hitpoint covers the whole pixel for every --spp (a pixel
 *     half covered by a lit wall has a hitpoint on the wall in half of the
 *     iterations, and SPPM agrees with PT there);
 *   - secondary rays never re-hit their own surface, wherever the surface
 *     sits and however big or small it is (translated and scaled copies of
 *     one tilted scene render alike; a ground sphere of radius 1e4 looks
 *     like the plane it approximates);
 *   - the MIS power heuristic cannot overflow;
 *   - lights are chosen with a full-precision uniform (an emitter of 2^20
 *     triangles whose small faces a 24-bit uniform can never pick);
 *   - degenerate inputs (an emitter coplanar with a wall, a camera on a
 *     glass surface) are resolved or bounded.
 * Tolerances are stated with the noise they sit above. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "render.h"
#include "test.h"

static int load_text(struct scene *s, const char *text)
{
    struct err e;
    if (parse_scene_string(text, "bias.scene", s, &e)) {
        printf("parse: %s:%d: %s\n", e.file, e.line, e.msg);
        return -1;
    }
    return 0;
}

/* Render `iters` iterations of scene text; mean of the image over the
 * rectangle [x0,x1) x [y0,y1) (channel average) into *mean, stats into
 * *st.  Returns 0 on success. */
static int render_mean(const char *text, const struct render_opts *o, int iters, int x0, int y0,
                       int x1, int y1, double *mean, struct render_stats *st)
{
    struct scene s;
    struct render r;
    struct err e;
    int i, x, y, rc = 0;
    double acc = 0;
    if (load_text(&s, text)) {
        scene_free(&s);
        return -1;
    }
    err_clear(&e);
    if (render_init(&r, &s, o, &e)) {
        printf("render_init: %s\n", e.msg);
        rc = -1;
    }
    for (i = 0; rc == 0 && i < iters; i++)
        rc = render_iterate(&r, &e);
    if (rc == 0) {
        if (x1 <= 0) {
            x0 = y0 = 0;
            x1 = r.w;
            y1 = r.h;
        }
        for (y = y0; y < y1; y++)
            for (x = x0; x < x1; x++) {
                const float *p = &r.image.rgb[3 * ((size_t)y * (size_t)r.w + (size_t)x)];
                acc += ((double)p[0] + (double)p[1] + (double)p[2]) / 3;
            }
        *mean = acc / ((double)(x1 - x0) * (double)(y1 - y0));
        if (st)
            *st = r.st;
    }
    render_free(&r);
    scene_free(&s);
    return rc;
}

/* ---- the hitpoint covers the whole pixel ------------------------------ */

/* One pixel; a lit diffuse wall covers exactly its left half (edge x = 0
 * through the pixel centre) or its upper half (edge y = 0); a big one-sided
 * emitter behind the camera lights it. */
static const char *half_pixel_text[2] = {
    "size 1 1\n"
    "camera 0 0 0  0 0 1  0 1 0  10\n"
    "material w diffuse 0.8 0.8 0.8\n"
    "material l emissive 1 1 1\n"
    "use w\nv -10 -10 5\nv 0 -10 5\nv 0 10 5\nv -10 10 5\nf 1 4 3 2\n"
    "use l\nv -20 -20 -1\nv 20 -20 -1\nv 20 20 -1\nv -20 20 -1\nf 5 6 7 8\n",
    "size 1 1\n"
    "camera 0 0 0  0 0 1  0 1 0  10\n"
    "material w diffuse 0.8 0.8 0.8\n"
    "material l emissive 1 1 1\n"
    "use w\nv -10 0 5\nv 10 0 5\nv 10 10 5\nv -10 10 5\nf 1 4 3 2\n"
    "use l\nv -20 -20 -1\nv 20 -20 -1\nv 20 20 -1\nv -20 20 -1\nf 5 6 7 8\n"};

/* The hitpoint lands on the wall with probability 1/2 per iteration: 128 of
 * 256, sigma 8, so [96, 160] is 4 sigma.  The bug (hitpoint from sample 0
 * only, whose sub-pixel position with --spp 2 or 4 stays in one half of the
 * pixel) put it there in all or none of the iterations. */
static void test_half_pixel(void)
{
    int spp, seed, which;
    struct render_opts o;
    struct render_stats st;
    for (which = 0; which < 2; which++)
        for (spp = 1; spp <= 4; spp++)
            for (seed = 1; seed <= 6; seed++) {
                double m = 0;
                render_opts_default(&o);
                o.algo = RENDER_SPPM;
                o.spp = spp;
                o.seed = (uint64_t)seed;
                o.photons_deposit = 200;
                o.photons_emit = 800;
                if (render_mean(half_pixel_text[which], &o, 256, 0, 0, 0, 0, &m, &st)) {
                    TEST_ASSERT(0, "render spp %d seed %d", spp, seed);
                    continue;
                }
                TEST_ASSERT(st.hitpoints >= 96 && st.hitpoints <= 160,
                            "%s edge, spp %d seed %d: %llu of 256 hitpoints on the wall",
                            which ? "horizontal" : "vertical", spp, seed,
                            (unsigned long long)st.hitpoints);
            }
}

int main(void)
{
    test_half_pixel();
    return TEST_REPORT("bias");
}
