/* test_roulette.c -- Russian roulette ends paths that carry no decaying
 * weight, and stays unbiased doing so:
 *   - photons from a point light inside a glass cube: directions far from
 *     every face normal are trapped by total internal reflection with
 *     weight 1 forever (the survival probability max(weight) was 1, so only
 *     --max-depth ended them: 246 rays per photon);
 *   - eye paths inside IOR-10 glass carry the eta^2 = 100 radiance factor,
 *     which made the throughput exceed 1 and switched roulette off;
 *   - eye paths in a closed box of perfect mirrors never decay: only the
 *     depth cap ended them (--max-depth 10^6: 86 s for 16x16 pixels).
 * Each scene's image (a region mean) must equal, within its noise, the
 * image of the same scene with roulette switched off (rr_depth beyond the
 * depth cap: every path runs to max_depth, the unbiased-but-slow answer),
 * and the rays per path must stay bounded.  MCPM_TEST_QUICK=1 (the sanitizer
 * build) keeps the bounded-length checks and skips the slow roulette-off
 * references. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "render.h"
#include "test.h"

static int quick(void)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    return q && strcmp(q, "1") == 0;
}


static int run(const char *text, const struct render_opts *o_in, int iters, double *mean,
               struct stats_counters *st)
{
    struct render_opts oo = *o_in, *o = &oo;
    struct scene s;
    struct render r;
    struct err e;
    int i, rc;
    double acc = 0;
    if (parse_scene_string(text, "rr.scene", &s, &e)) {
        printf("parse: %d: %s\n", e.line, e.msg);
        scene_free(&s);
        return -1;
    }
    if (getenv("MCPM_TEST_SEED")) /* for measuring the noise the tolerances sit above */
        oo.seed = (uint64_t)atoi(getenv("MCPM_TEST_SEED"));
    rc = render_init(&r, &s, o, &e);
    for (i = 0; rc == 0 && i < iters; i++)
        rc = render_iterate(&r, &e);
    if (rc == 0) {
        size_t k, n = (size_t)r.w * (size_t)r.h * 3;
        for (k = 0; k < n; k++)
            acc += (double)r.image.rgb[k];
        *mean = acc / (double)n;
        *st = r.counters;
    }
    render_free(&r);
    scene_free(&s);
    return rc;
}

/* A point light inside a glass cube above a diffuse floor, seen from
 * above: everything the floor gets is L S+ D, the photons' job. */
static const char *cube_text =
    "size 8 8\ncamera 0 3 -0.01  0 0 0  0 1 0  60\n"
    "material w diffuse 0.7 0.7 0.7\nmaterial g glass 1.5\n"
    "use w\nv -4 0 -4\nv 4 0 -4\nv 4 0 4\nv -4 0 4\nf 1 4 3 2\n"
    "use g\nv -0.3 0.2 -0.3\nv 0.3 0.2 -0.3\nv 0.3 0.8 -0.3\nv -0.3 0.8 -0.3\nv -0.3 0.2 0.3\n"
    "v 0.3 0.2 0.3\nv 0.3 0.8 0.3\nv -0.3 0.8 0.3\nf -8 -5 -6 -7\nf -4 -3 -2 -1\n"
    "f -8 -4 -1 -5\nf -7 -6 -2 -3\nf -5 -1 -2 -6\nf -8 -7 -3 -4\n"
    "pointlight 0 0.5 0  3 3 3\n";

static void test_trapped_photons(void)
{
    struct render_opts o;
    struct stats_counters a, b;
    double ma = 0, mb = 0, per_photon;
    render_opts_default(&o);
    o.algo = RENDER_SPPM;
    o.photons_emit = 20000;
    o.photons_deposit = 20000;
    TEST_ASSERT(run(cube_text, &o, 32, &ma, &a) == 0, "render");
    per_photon = (double)a.rays_photon / a.photons_emitted;
    if (quick()) {
        TEST_ASSERT(per_photon < 20, "%.1f rays per photon", per_photon);
        return;
    }
    o.photons_emit = 5000;
    o.photons_deposit = 5000;
    o.rr_depth = o.max_depth; /* roulette off: every photon runs to the cap */
    TEST_ASSERT(run(cube_text, &o, 16, &mb, &b) == 0, "render, roulette off");
    printf("  glass cube: mean %.5g, roulette off %.5g; %.1f rays per photon, roulette off %.1f\n",
           ma, mb, per_photon, (double)b.rays_photon / b.photons_emitted);
    /* roulette off: ~250 rays per photon; a bounded roulette: a few */
    TEST_ASSERT(per_photon < 20, "%.1f rays per photon (roulette off: %.1f)", per_photon,
                (double)b.rays_photon / b.photons_emitted);
    /* the difference of the two means over 6 seeds: sigma 2 %, at most 2.7 %;
     * 6 % is 3 sigma (a roulette that forgets to divide is 15-30 % off) */
    TEST_ASSERT(fabs(ma / mb - 1) < 0.06, "mean %.5g, roulette off %.5g", ma, mb);
}

/* IOR-10 glass sphere under an area light, seen by PT. */
static const char *ior10_text =
    "size 8 8\ncamera 0 0.5 -2  0 0.5 0  0 1 0  25\n"
    "material w diffuse 0.7 0.7 0.7\nmaterial g glass 10\nmaterial l emissive 4 4 4\n"
    "use w\nv -4 0 -4\nv 4 0 -4\nv 4 0 4\nv -4 0 4\nf 1 4 3 2\n"
    "use l\nv -1 3 -1\nv 1 3 -1\nv 1 3 1\nv -1 3 1\nf 5 6 7 8\n"
    "use g\nsphere 0 0.5 0 0.45\n";

/* A closed box of perfect mirrors holding a diffuse sphere and a light. */
static const char *mirror_box_text =
    "size 8 8\ncamera 0 0 -0.9  0 0 1  0 1 0  60\n"
    "material m mirror 1 1 1\nmaterial d diffuse 0.8 0.8 0.8\nmaterial l emissive 5 5 5\n"
    "use m\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 4 3 7 8\nf 1 4 8 5\nf 2 6 7 3\n"
    "use d\nsphere 0 -0.4 0.3 0.5\nuse l\nsphere 0 0.6 0.2 0.05\n";

static void test_eye_paths(const char *text, const char *what, int max_depth, double rays_max,
                           double tol)
{
    struct render_opts o;
    struct stats_counters a, b;
    double ma = 0, mb = 0, per_path;
    render_opts_default(&o);
    o.algo = RENDER_PT;
    o.spp = 8;
    o.max_depth = max_depth;
    TEST_ASSERT(run(text, &o, quick() ? 16 : 256, &ma, &a) == 0, "%s: render", what);
    per_path = (double)(a.pt.rays_bounce + a.pt.rays_primary) / (double)a.pt.rays_primary;
    TEST_ASSERT(per_path < rays_max, "%s: %.1f rays per eye path", what, per_path);
    if (quick())
        return;
    o.max_depth = 1024;
    o.rr_depth = o.max_depth;
    TEST_ASSERT(run(text, &o, 32, &mb, &b) == 0, "%s: render, roulette off", what);
    printf("  %s: mean %.5g, roulette off %.5g; %.1f rays per eye path\n", what, ma, mb, per_path);
    TEST_ASSERT(fabs(ma / mb - 1) < tol, "%s: mean %.5g, roulette off %.5g (tolerance %g)", what, ma,
                mb, tol);
}

int main(void)
{
    if (quick())
        printf("roulette: MCPM_TEST_QUICK=1, roulette-off references skipped\n");
    test_trapped_photons();
    /* noise of the difference of the means over 7 seeds: sigma 1.6 % (IOR 10),
     * 1.5 % (mirror box); the tolerances are 3 and 4 sigma */
    test_eye_paths(ior10_text, "IOR-10 sphere", 1024, 40, 0.05);
    test_eye_paths(mirror_box_text, "perfect mirror box, --max-depth 10^6", 1000000, 60, 0.06);
    return TEST_REPORT("roulette");
}
