/* test_render.c -- the whole renderer against analytic and cross-algorithm
 * oracles, at small sizes with fixed seeds:
 *   - white furnace: a closed diffuse sphere (albedo a, emission Le) seen
 *     from inside has radiance Le / (1 - a) everywhere [Pharr et al. 2016];
 *   - glass furnace: the same holding a lossless glass sphere -- exposes any
 *     mistake in the eta^2 radiance factor, for PT, hybrid and SPPM alike;
 *   - caustic + noncaustic == all, pixel by pixel (same seed), and the
 *     caustic AOV equals the --pt-paths caustic render;
 *   - hybrid and SPPM agree with a long PT reference, closer with more
 *     iterations (energy conserved across the split);
 *   - bit-identical images for 1 and 2 threads, for every algorithm;
 *   - a point light inside glass: photons render its caustic, PT cannot;
 *   - memory does not grow with iterations; scale invariance. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "render.h"
#include "test.h"

static const char *furnace_text =
    "size 16 16\n"
    "camera 0 0 0  0 0 1  0 1 0  90\n"
    "material wall diffuse 0.5 0.5 0.5 emit 1 1 1 twosided\n"
    "material glass glass 1.5\n"
    "use wall\n"
    "sphere 0 0 0 10\n";

/* Render `iters` iterations; returns 0 and fills out (caller frees). */
static int run(const struct scene *s, const struct render_opts *o, int iters, struct img *out,
               struct img *aov, struct stats_counters *st)
{
    struct render r;
    struct err e;
    int i, rc = 0;
    err_clear(&e);
    if (render_init(&r, s, o, &e)) {
        printf("render_init: %s\n", e.msg);
        render_free(&r);
        return -1;
    }
    for (i = 0; i < iters && rc == 0; i++)
        rc = render_iterate(&r, &e);
    if (rc == 0) {
        img_alloc(out, r.w, r.h, &e);
        memcpy(out->rgb, r.image.rgb, (size_t)r.w * (size_t)r.h * 3 * sizeof(float));
        if (aov) {
            img_alloc(aov, r.w, r.h, &e);
            memcpy(aov->rgb, r.aov_image[0].rgb, (size_t)r.w * (size_t)r.h * 3 * sizeof(float));
        }
        if (st)
            *st = r.counters;
    }
    render_free(&r);
    return rc;
}

static int load_text(struct scene *s, const char *text)
{
    struct err e;
    if (parse_scene_string(text, "test.scene", s, &e)) {
        printf("parse: %s:%d: %s\n", e.file, e.line, e.msg);
        return -1;
    }
    return 0;
}

static int load_file(struct scene *s, const char *path, int w, int h)
{
    struct err e;
    if (parse_scene_file(path, s, &e)) {
        printf("parse: %s:%d: %s\n", e.file, e.line, e.msg);
        return -1;
    }
    s->width = w;
    s->height = h;
    return 0;
}

static struct render_opts opts(enum render_algo a, int threads)
{
    struct render_opts o;
    render_opts_default(&o);
    o.algo = a;
    o.threads = threads;
    o.photons_deposit = 20000;
    o.photons_emit = 100000;
    return o;
}

static int identical(const struct img *a, const struct img *b)
{
    return memcmp(a->rgb, b->rgb, (size_t)a->w * (size_t)a->h * 3 * sizeof(float)) == 0;
}

static void test_furnace(void)
{
    struct scene s;
    struct img im;
    struct render_opts o = opts(RENDER_PT, 2);
    static const char *algo_name[] = {"hybrid", "pt", "sppm"};
    int a;
    scene_init(&s);
    if (load_text(&s, furnace_text))
        return;
    o.rr_depth = 0;
    TEST_ASSERT(run(&s, &o, 32, &im, NULL, NULL) == 0, "furnace render");
    TEST_NEAR(img_mean(&im), 2.0, 0.02, "white furnace: Le/(1-a) within 1%");
    img_free(&im);
    scene_free(&s);

    /* glass furnace: add a lossless glass ball in front of the camera */
    {
        char text[1024];
        snprintf(text, sizeof text, "%suse glass\nsphere 0 0 4 2\n", furnace_text);
        scene_init(&s);
        if (load_text(&s, text))
            return;
        for (a = 0; a < 3; a++) {
            struct render_opts og = opts((enum render_algo)a, 2);
            char what[64];
            int iters = a == RENDER_PT ? 32 : 24;
            TEST_ASSERT(run(&s, &og, iters, &im, NULL, NULL) == 0, "glass furnace render");
            snprintf(what, sizeof what, "glass furnace (%s): Le/(1-a) within 1%%", algo_name[a]);
            TEST_NEAR(img_mean(&im), 2.0, 0.02, what);
            img_free(&im);
        }
        scene_free(&s);
    }

    /* camera inside the glass ball: radiance in a dielectric in equilibrium
     * is eta^2 times higher, so every eye path that leaves the glass gains
     * 1.5^2 without a matching loss: the image must read 2.25 Le/(1-a) */
    {
        char text[1024];
        snprintf(text, sizeof text, "%suse glass\nsphere 0 0 0 3\n", furnace_text);
        scene_init(&s);
        if (load_text(&s, text))
            return;
        for (a = 0; a < 3; a++) {
            struct render_opts og = opts((enum render_algo)a, 2);
            char what[80];
            TEST_ASSERT(run(&s, &og, 24, &im, NULL, NULL) == 0, "camera-in-glass render");
            snprintf(what, sizeof what, "camera inside glass (%s): eta^2 Le/(1-a) within 1%%",
                     algo_name[a]);
            TEST_NEAR(img_mean(&im), 4.5, 0.045, what);
            img_free(&im);
        }
        scene_free(&s);
    }
}

static void test_split_identity(void)
{
    struct scene s;
    struct img all, ca, nc, aov;
    struct render_opts o = opts(RENDER_PT, 2);
    scene_init(&s);
    if (load_file(&s, "scenes/cornell.scene", 24, 24))
        return;
    run(&s, &o, 4, &all, NULL, NULL);
    o.pt_paths = "caustic";
    run(&s, &o, 4, &ca, NULL, NULL);
    o.pt_paths = "noncaustic";
    o.naov = 1;
    o.aov_expr[0] = "caustic";
    run(&s, &o, 4, &nc, &aov, NULL);
    {
        size_t i, n = (size_t)all.w * (size_t)all.h * 3;
        double worst = 0, csum = 0;
        for (i = 0; i < n; i++) {
            double d = fabs((double)all.rgb[i] - (double)ca.rgb[i] - (double)nc.rgb[i]);
            double rel = d / (1e-6 + fabs((double)all.rgb[i]));
            if (rel > worst)
                worst = rel;
            csum += (double)ca.rgb[i];
        }
        TEST_ASSERT(worst < 1e-5, "caustic + noncaustic == all, worst relative diff %g", worst);
        TEST_ASSERT(csum > 0, "cornell has caustic contributions");
    }
    TEST_ASSERT(identical(&aov, &ca), "caustic AOV == --pt-paths caustic render");
    img_free(&all);
    img_free(&ca);
    img_free(&nc);
    img_free(&aov);
    /* AOVs do not change the main image */
    o.pt_paths = NULL;
    o.naov = 2;
    o.aov_expr[0] = "S1";
    o.aov_expr[1] = "ES*DL";
    run(&s, &o, 2, &all, NULL, NULL);
    o.naov = 0;
    run(&s, &o, 2, &ca, NULL, NULL);
    TEST_ASSERT(identical(&all, &ca), "asking for AOVs leaves the main image unchanged");
    img_free(&all);
    img_free(&ca);
    scene_free(&s);

    /* no mirror or glass: the caustic AOV is exactly zero */
    scene_init(&s);
    if (load_file(&s, "scenes/diffuse.scene", 24, 24))
        return;
    o.naov = 1;
    o.aov_expr[0] = "caustic";
    run(&s, &o, 2, &all, &aov, NULL);
    TEST_ASSERT(img_mean(&aov) == 0.0, "caustic AOV of a diffuse scene is exactly 0");
    TEST_ASSERT(img_mean(&all) > 0, "diffuse scene is lit");
    img_free(&all);
    img_free(&aov);
    scene_free(&s);
}

static void test_threads(void)
{
    struct scene s;
    int a;
    scene_init(&s);
    if (load_file(&s, "scenes/cornell.scene", 20, 20))
        return;
    for (a = 0; a < 3; a++) {
        struct render_opts o1 = opts((enum render_algo)a, 1), o2 = opts((enum render_algo)a, 2);
        struct render_opts o3 = opts((enum render_algo)a, 3);
        struct img i1, i2, i3;
        struct stats_counters s1, s2;
        run(&s, &o1, 2, &i1, NULL, &s1);
        run(&s, &o2, 2, &i2, NULL, &s2);
        run(&s, &o3, 2, &i3, NULL, NULL);
        TEST_ASSERT(identical(&i1, &i2) && identical(&i1, &i3),
                    "algo %d: images bit-identical for 1, 2, 3 threads", a);
        TEST_ASSERT(s1.photons_emitted == s2.photons_emitted &&
                        s1.photons_deposited == s2.photons_deposited &&
                        s1.pt.excluded_indirect_caustic == s2.pt.excluded_indirect_caustic,
                    "algo %d: same photon set and counters for any thread count", a);
        img_free(&i1);
        img_free(&i2);
        img_free(&i3);
    }
    scene_free(&s);
}

/* Mean over 4x4-pixel blocks, RMSE of the block means against ref. */
static double block_rmse(const struct img *a, const struct img *ref)
{
    int bx, by, x, y, c, nb = 0;
    double sum = 0;
    for (by = 0; by + 4 <= a->h; by += 4)
        for (bx = 0; bx + 4 <= a->w; bx += 4) {
            double d = 0;
            for (y = by; y < by + 4; y++)
                for (x = bx; x < bx + 4; x++)
                    for (c = 0; c < 3; c++) {
                        size_t i = 3 * ((size_t)y * (size_t)a->w + (size_t)x) + (size_t)c;
                        d += (double)a->rgb[i] - (double)ref->rgb[i];
                    }
            d /= 48;
            sum += d * d;
            nb++;
        }
    return sqrt(sum / nb);
}

static void test_agreement(void)
{
    struct scene s;
    struct img ref, im4, im32;
    struct render_opts o = opts(RENDER_PT, 2);
    int a;
    double mref;
    scene_init(&s);
    if (load_file(&s, "scenes/cornell.scene", 32, 32))
        return;
    run(&s, &o, 512, &ref, NULL, NULL); /* 1024 spp reference */
    mref = img_mean(&ref);
    for (a = 0; a < 3; a += 2) {
        struct render_opts oa = opts((enum render_algo)a, 2);
        double m, e4, e32;
        oa.seed = 7;
        run(&s, &oa, 4, &im4, NULL, NULL);
        run(&s, &oa, 48, &im32, NULL, NULL);
        m = img_mean(&im32);
        e4 = block_rmse(&im4, &ref);
        e32 = block_rmse(&im32, &ref);
        TEST_NEAR(m / mref, 1.0, 0.02, a == 0 ? "hybrid mean == PT mean (2%)"
                                              : "sppm mean == PT mean (2%)");
        TEST_ASSERT(e32 < 0.8 * e4, "algo %d: error shrinks with iterations (%g -> %g)", a, e4,
                    e32);
        img_free(&im4);
        img_free(&im32);
    }
    img_free(&ref);
    scene_free(&s);
}

/* The floor under a point light in glass: photons find the caustic. */
static void test_glass_point(void)
{
    struct scene s;
    struct img pt, hy, sp;
    struct render_opts o = opts(RENDER_PT, 2);
    struct render r;
    struct err e;
    scene_init(&s);
    if (load_file(&s, "scenes/glass_point.scene", 32, 24))
        return;
    run(&s, &o, 4, &pt, NULL, NULL);
    o = opts(RENDER_HYBRID, 2);
    o.photon_aim = 0; /* SPPM's photons are not aimed: the same emission */
    run(&s, &o, 8, &hy, NULL, NULL);
    o = opts(RENDER_SPPM, 2);
    run(&s, &o, 8, &sp, NULL, NULL);
    TEST_ASSERT(img_mean(&pt) == 0.0, "PT sees nothing of a point light inside glass (%g)",
                img_mean(&pt));
    TEST_ASSERT(img_mean(&hy) > 0.01, "hybrid renders the caustic (%g)", img_mean(&hy));
    /* Every photon path here starts L S+, so hybrid (unaimed) and SPPM
     * store the same photons: identical images by construction.  That checks that the two
     * filters agree, not that either is right; the photon estimate itself
     * meets a closed form (a point light at the centre of a glass sphere)
     * in tests/oracle/test_estimators.c. */
    TEST_ASSERT(identical(&sp, &hy), "sppm and hybrid store the same photons: identical images");
    o = opts(RENDER_PT, 1);
    render_init(&r, &s, &o, &e);
    TEST_ASSERT(r.an.warning[0] != '\0', "PT warns about the point light in glass");
    render_free(&r);
    img_free(&pt);
    img_free(&hy);
    img_free(&sp);
    scene_free(&s);
}

static void test_memory_and_passes(void)
{
    struct scene s;
    struct render r;
    struct err e;
    struct render_opts o = opts(RENDER_HYBRID, 2);
    size_t m3;
    int i;
    scene_init(&s);
    if (load_file(&s, "scenes/cornell.scene", 16, 16))
        return;
    render_init(&r, &s, &o, &e);
    for (i = 0; i < 3; i++)
        render_iterate(&r, &e);
    m3 = r.counters.memory_peak_bytes;
    for (i = 0; i < 12; i++)
        render_iterate(&r, &e);
    TEST_ASSERT(r.counters.memory_peak_bytes == m3, "memory does not grow with iterations (%lu -> %lu)",
                (unsigned long)m3, (unsigned long)r.counters.memory_peak_bytes);
    TEST_ASSERT(r.an.run_photons && strcmp(r.an.passes, "pt+photons+gather") == 0,
                "cornell: hybrid runs the photon pass");
    TEST_ASSERT(r.counters.photons_emitted <= 15.0 * 100000 && r.counters.photons_deposited >= 15.0 * 20000,
                "budget: stop at the deposit cap before the emit cap");
    render_free(&r);
    scene_free(&s);
    scene_init(&s);
    if (load_file(&s, "scenes/diffuse.scene", 16, 16))
        return;
    render_init(&r, &s, &o, &e);
    TEST_ASSERT(!r.an.run_photons && strcmp(r.an.passes, "pt") == 0,
                "diffuse scene: hybrid skips the photon pass");
    render_free(&r);
    scene_free(&s);
}

static void test_scale(void)
{
    struct scene s;
    struct img base, im;
    struct render_opts o = opts(RENDER_HYBRID, 2);
    real k[2] = {R(1e-3), R(1e4)};
    int i;
    scene_init(&s);
    if (load_file(&s, "scenes/cornell.scene", 24, 24))
        return;
    run(&s, &o, 8, &base, NULL, NULL);
    for (i = 0; i < 2; i++) {
        struct scene t;
        scene_init(&t);
        load_file(&t, "scenes/cornell.scene", 24, 24);
        scene_scale(&t, k[i]);
        run(&t, &o, 8, &im, NULL, NULL);
        TEST_NEAR(img_mean(&im) / img_mean(&base), 1.0, 0.01,
                  i ? "scene x 1e4: same image mean" : "scene x 1e-3: same image mean");
        TEST_ASSERT(block_rmse(&im, &base) < 0.02 * img_mean(&base),
                    "scaled scene: same image (block rmse %g)", block_rmse(&im, &base));
        img_free(&im);
        scene_free(&t);
    }
    img_free(&base);
    scene_free(&s);
}

int main(void)
{
    test_furnace();
    test_split_identity();
    test_threads();
    test_agreement();
    test_glass_point();
    test_memory_and_passes();
    test_scale();
    return TEST_REPORT("render");
}
