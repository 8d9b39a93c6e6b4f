/* test_stability.c -- hard cases stay numerically stable.
 *
 * Each scene below is built to break a renderer that is careless with
 * floats: a closed mirror box (paths that never die), a tiny light of huge
 * radiance (pdf near infinity), slivers and grazing views (normals from
 * near-zero cross products), spheres of radius 1e-5 and 1e5 together, glass
 * of index 1 (no refraction at all) and 10 (total internal reflection
 * almost everywhere), a point light lying on a surface (distance 0).  For
 * every one, every algorithm must finish, produce only finite pixels, and
 * count no non-finite sample.  Then the statistics of Eq. 1, 2, 5 are run
 * for 10^5 iterations in double: R shrinks monotonically, stays positive,
 * and the estimate stays on the true value. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "render.h"
#include "rng.h"
#include "test.h"

static const struct {
    const char *name, *text;
} cases[] = {
    {"mirror box",
     "size 12 12\ncamera 0 0 -0.9  0 0 1  0 1 0  60\n"
     "material m mirror 1 1 1\nmaterial d diffuse 0.8 0.8 0.8\nmaterial l emissive 5 5 5\n"
     "use m\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
     "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 4 3 7 8\nf 1 4 8 5\nf 2 6 7 3\n"
     "use d\nsphere 0 -0.7 0.3 0.2\nuse l\nsphere 0 0.6 0.2 0.05\n"},
    {"tiny bright light",
     "size 12 12\ncamera 0 1 -3  0 0.5 0  0 1 0  50\n"
     "material d diffuse 0.7 0.7 0.7\nmaterial g glass 1.5\nmaterial l emissive 1e8 1e8 1e8\n"
     "use d\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nf 1 4 3 2\n"
     "use g\nsphere 0 0.3 0 0.25\nuse l\nsphere 0 0.75 0 0.0001\n"},
    {"slivers and grazing view",
     "size 12 12\ncamera -3 0.0001 0  3 0 0  0 1 0  30\n"
     "material d diffuse 0.5 0.5 0.5\nmaterial m mirror 0.9 0.9 0.9\nmaterial l emissive 2 2 2\n"
     "use d\nv -4 0 -4\nv 4 0 -4\nv 4 0 4\nv -4 0 4\nf 1 4 3 2\n"
     "v 0 0 0\nv 1 0.000001 0\nv 2 0 0.0000001\nf 5 6 7\n"
     "use m\nv 0 0 1\nv 3 0 1.000001\nv 3 1e-6 1\nf 8 9 10\n"
     "use l\nv -4 3 -4\nv 4 3 -4\nv 4 3 4\nv -4 3 4\nf 11 12 13 14\n"},
    {"radius 1e-5 and 1e5",
     "size 12 12\ncamera 0 0 -3  0 0 0  0 1 0  40\n"
     "material d diffuse 0.5 0.5 0.5\nmaterial g glass 1.5\nmaterial l emissive 1 1 1 twosided\n"
     "use l\nsphere 0 0 0 100000\nuse g\nsphere 0 0 0 0.00001\nsphere 0.3 0 0 0.5\n"
     "use d\nsphere -0.5 0 0 0.001\n"},
    {"ior 1 and ior 10",
     "size 12 12\ncamera 0 1 -4  0 0.5 0  0 1 0  45\n"
     "material d diffuse 0.7 0.7 0.7\nmaterial a glass 1\nmaterial b glass 10\n"
     "material l emissive 4 4 4\n"
     "use d\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nf 1 4 3 2\n"
     "use a\nsphere -0.6 0.5 0 0.45\nuse b\nsphere 0.6 0.5 0 0.45\n"
     "use l\nv -1 3 -1\nv 1 3 -1\nv 1 3 1\nv -1 3 1\nf 5 6 7 8\n"},
    {"point light on a surface",
     "size 12 12\ncamera 0 1 -3  0 0 0  0 1 0  50\n"
     "material d diffuse 0.7 0.7 0.7\nmaterial m mirror 0.9 0.9 0.9\n"
     "use d\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nf 1 4 3 2\n"
     "use m\nsphere 0.5 0.3 0.5 0.3\n"
     "pointlight 0 0 0  3 3 3\npointlight 0.5 0.6 0.5  1 1 1\n"},
};

static void test_scenes(void)
{
    size_t c;
    int a;
    for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        struct scene s;
        struct err e;
        scene_init(&s);
        if (parse_scene_string(cases[c].text, cases[c].name, &s, &e)) {
            TEST_ASSERT(0, "%s: parse: line %d: %s", cases[c].name, e.line, e.msg);
            scene_free(&s);
            continue;
        }
        for (a = 0; a < 3; a++) {
            struct render_opts o;
            struct render r;
            size_t i, bad = 0;
            int it, ok = 1;
            render_opts_default(&o);
            o.algo = (enum render_algo)a;
            o.threads = 2;
            o.photons_deposit = 2000;
            o.photons_emit = 20000;
            o.max_depth = 256;
            if (render_init(&r, &s, &o, &e)) {
                TEST_ASSERT(0, "%s: init: %s", cases[c].name, e.msg);
                render_free(&r);
                continue;
            }
            for (it = 0; it < 4 && ok; it++)
                ok = render_iterate(&r, &e) == 0;
            for (i = 0; i < (size_t)r.w * (size_t)r.h * 3; i++)
                bad += !isfinite(r.image.rgb[i]) || r.image.rgb[i] < 0;
            TEST_ASSERT(ok, "%s (%s): iterations run", cases[c].name, render_algo_name(o.algo));
            TEST_ASSERT(bad == 0, "%s (%s): %lu non-finite or negative pixels", cases[c].name,
                        render_algo_name(o.algo), (unsigned long)bad);
            TEST_ASSERT(r.st.pt.nonfinite == 0 && r.st.photons_nonfinite == 0,
                        "%s (%s): %llu non-finite samples, %llu photons", cases[c].name,
                        render_algo_name(o.algo), (unsigned long long)r.st.pt.nonfinite,
                        (unsigned long long)r.st.photons_nonfinite);
            render_free(&r);
        }
        scene_free(&s);
    }
}

/* 10^5 iterations of Eq. 1, 2, 5 on a photon density of 1 per unit area
 * (Poisson counts drawn by inversion), each photon carrying flux 1: the
 * estimate tau / (N_e pi R^2) must stay at the density. */
static void test_long_statistics(void)
{
    struct ppm_pixel px;
    struct rng r = rng_make(21, RNG_STREAM_TEST, 0, 0);
    double emitted_per_pass = 1000, area = 1000, alpha = 0.7, emitted = 0, prev = 0;
    int it, monotone = 1, finite = 1;
    memset(&px, 0, sizeof px);
    px.R2 = 4;
    prev = px.R2;
    for (it = 0; it < 100000; it++) {
        double lambda = emitted_per_pass * MCPM_PI * px.R2 / area, p = exp(-lambda), cdf = p;
        double u = rng_uniform_d(&r), phi[3];
        int M = 0;
        while (u > cdf && M < 10000) { /* Poisson by inversion */
            M++;
            p *= lambda / M;
            cdf += p;
        }
        phi[0] = phi[1] = phi[2] = M;
        ppm_update(&px, M, phi, alpha);
        emitted += emitted_per_pass;
        if (px.R2 > prev)
            monotone = 0;
        prev = px.R2;
        if (!isfinite(px.tau[0]) || !(px.R2 > 0))
            finite = 0;
    }
    {
        double out[3];
        ppm_radiance(&px, emitted, out);
        /* density = emitted_per_pass / area photons per pass per unit area,
         * flux 1 each, normalised by the photons per pass: 1 / area per
         * photon emitted -> estimate = 1/area * area = 1 after scaling */
        TEST_NEAR(out[0] * area, 1.0, 0.02, "10^5 iterations: estimate stays on the density");
    }
    TEST_ASSERT(monotone, "R never grows over 10^5 iterations");
    TEST_ASSERT(finite, "tau finite and R2 > 0 over 10^5 iterations (R2 = %g)", px.R2);
    /* R^2 ~ i^(alpha-1) [Hachisuka et al. 2008]: 10^5 iterations shrink it 30x or so */
    TEST_ASSERT(px.R2 < 0.1 * 4, "R has shrunk (R2 = %g from 4)", px.R2);
}

int main(void)
{
    test_scenes();
    test_long_statistics();
    return TEST_REPORT("stability");
}
