/* test_passes.c -- only the passes a scene calls for run (render_analyse,
 * render_init's checks, render_iterate's stop rule):
 *   - a photon pass that would store nothing (a mirror no light can reach)
 *     is skipped after a pilot pass of 500,000 photons found none, and the
 *     image is bit for bit the pure-PT image;
 *   - a point light enclosed by specular surfaces is recognised whatever
 *     the enclosure is made of (a glass sphere, a closed glass mesh, a
 *     mirror sphere), and one that is not enclosed is not. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "render.h"
#include "test.h"

/* A lit floor; far away a closed diffuse box holds a mirror sphere that no
 * light can reach: the caustic subspace is empty in fact, not in form. */
static const char *unreachable_mirror_text =
    "size 16 16\ncamera 0 1 -4  0 1 0  0 1 0  50\n"
    "material w diffuse 0.7 0.7 0.7\nmaterial m mirror 0.9 0.9 0.9\nmaterial l emissive 5 5 5\n"
    "use w\nv -3 0 -3\nv 3 0 -3\nv 3 0 3\nv -3 0 3\nf 1 4 3 2\n"
    "use l\nv -0.5 2 -0.5\nv 0.5 2 -0.5\nv 0.5 2 0.5\nv -0.5 2 0.5\nf 5 6 7 8\n"
    "use w\nv 10 0 10\nv 12 0 10\nv 12 2 10\nv 10 2 10\nv 10 0 12\nv 12 0 12\nv 12 2 12\n"
    "v 10 2 12\nf 9 10 11 12\nf 13 16 15 14\nf 9 13 14 10\nf 12 11 15 16\nf 9 12 16 13\n"
    "f 10 14 15 11\nuse m\nsphere 11 1 11 0.5\n";

/* Render; copy the image (w*h*3 floats) into *img, stats into *st. */
static int run(const char *text, enum render_algo algo, int iters, float **img,
               struct render_stats *st, struct render_analysis *an)
{
    struct scene s;
    struct render r;
    struct err e;
    int i, rc = 0;
    if (parse_scene_string(text, "passes.scene", &s, &e)) {
        printf("parse: %d: %s\n", e.line, e.msg);
        scene_free(&s);
        return -1;
    }
    {
        struct render_opts o;
        render_opts_default(&o);
        o.algo = algo;
        o.photons_emit = 100000;
        rc = render_init(&r, &s, &o, &e);
    }
    for (i = 0; rc == 0 && i < iters; i++)
        rc = render_iterate(&r, &e);
    if (rc == 0 && img) {
        size_t n = (size_t)r.w * (size_t)r.h * 3;
        *img = malloc(n * sizeof **img);
        if (*img)
            memcpy(*img, r.image.rgb, n * sizeof **img);
    }
    if (rc == 0 && st)
        *st = r.st;
    if (rc == 0 && an)
        *an = r.an;
    render_free(&r);
    scene_free(&s);
    return rc;
}

static void test_stop_rule(void)
{
    float *pt = NULL, *hy = NULL;
    struct render_stats st;
    struct render_analysis an;
    int rc1 = run(unreachable_mirror_text, RENDER_PT, 8, &pt, NULL, NULL);
    int rc2 = run(unreachable_mirror_text, RENDER_HYBRID, 8, &hy, &st, &an);
    TEST_ASSERT(rc1 == 0 && rc2 == 0 && pt && hy, "renders");
    if (pt && hy) {
        TEST_ASSERT(memcmp(pt, hy, 16 * 16 * 3 * sizeof *pt) == 0,
                    "hybrid with a photon pass that cannot contribute == pure PT, bit for bit");
        /* the pilot traced all 500,000; no photon pass ran */
        TEST_ASSERT(an.pilot_emitted == 500000 && st.photons_emitted == 0 && !an.run_photons &&
                        strcmp(an.passes, "pt") == 0 && strstr(an.why, "pilot"),
                    "pilot %ld, %.0f emitted by passes, passes '%s'", an.pilot_emitted,
                    st.photons_emitted, an.passes);
    }
    free(pt);
    free(hy);
    /* a scene whose photons do contribute keeps its photon pass */
    rc1 = run("size 8 8\ncamera 0 1 -4  0 0.5 0  0 1 0  50\nmaterial w diffuse 0.7 0.7 0.7\n"
              "material g glass 1.5\nmaterial l emissive 5 5 5\n"
              "use w\nv -3 0 -3\nv 3 0 -3\nv 3 0 3\nv -3 0 3\nf 1 4 3 2\n"
              "use l\nv -0.5 2 -0.5\nv 0.5 2 -0.5\nv 0.5 2 0.5\nv -0.5 2 0.5\nf 5 6 7 8\n"
              "use g\nsphere 0 0.5 0 0.4\n",
              RENDER_HYBRID, 8, NULL, &st, &an);
    /* the pilot stops after its first round of 32 x 1024 photons */
    TEST_ASSERT(rc1 == 0 && an.run_photons && an.pilot_emitted <= 32768 &&
                    st.photons_deposited > 0,
                "a glass sphere under a light keeps its photon pass (%.0f stored; pilot %ld)",
                st.photons_deposited, an.pilot_emitted);
}

/* A point light at (0, 0.5, 0) in an enclosure, a lit floor below. */
static int enclosed(const char *enclosure)
{
    char buf[2048];
    struct render_analysis an;
    snprintf(buf, sizeof buf,
             "size 4 4\ncamera 0 1 -4  0 0.5 0  0 1 0  50\nmaterial w diffuse 0.7 0.7 0.7\n"
             "material g glass 1.5\nmaterial m mirror 0.9 0.9 0.9\n"
             "use w\nv -3 0 -3\nv 3 0 -3\nv 3 0 3\nv -3 0 3\nf 1 4 3 2\n%s"
             "pointlight 0 0.5 0  1 1 1\n",
             enclosure);
    if (run(buf, RENDER_PT, 0, NULL, NULL, &an))
        return -1;
    if (an.points_behind_specular && !strstr(an.warning, "specular"))
        return -2;
    return an.points_behind_specular;
}

static void test_enclosed_points(void)
{
    static const char *cube =
        "v -0.3 0.2 -0.3\nv 0.3 0.2 -0.3\nv 0.3 0.8 -0.3\nv -0.3 0.8 -0.3\nv -0.3 0.2 0.3\n"
        "v 0.3 0.2 0.3\nv 0.3 0.8 0.3\nv -0.3 0.8 0.3\nf -8 -5 -6 -7\nf -4 -3 -2 -1\n"
        "f -8 -4 -1 -5\nf -7 -6 -2 -3\nf -5 -1 -2 -6\nf -8 -7 -3 -4\n";
    char buf[1024];
    TEST_ASSERT(enclosed("use g\nsphere 0 0.5 0 0.3\n") == 1, "inside a glass sphere");
    TEST_ASSERT(enclosed("use m\nsphere 0 0.5 0 0.3\n") == 1, "inside a mirror sphere");
    snprintf(buf, sizeof buf, "use g\n%s", cube);
    TEST_ASSERT(enclosed(buf) == 1, "inside a closed glass cube (a mesh, not a sphere)");
    TEST_ASSERT(enclosed("use g\nsphere 1 0.5 0 0.3\n") == 0, "beside a glass sphere: not enclosed");
    /* the cube without its bottom face is open */
    snprintf(buf, sizeof buf, "use g\n%.*s", (int)(strrchr(cube, 'f') - cube), cube);
    TEST_ASSERT(enclosed(buf) == 0, "in an open glass box: not enclosed");
}

int main(void)
{
    test_stop_rule();
    test_enclosed_points();
    return TEST_REPORT("passes");
}
