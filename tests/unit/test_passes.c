/* test_passes.c -- only the passes a scene calls for run (render_analyse,
 * render_init's checks, render_iterate's stop rule):
 *   - a photon pass that would store nothing (a mirror no light can reach)
 *     is skipped after a pilot pass of 500,000 photons found none, and the
 *     image is bit for bit the pure-PT image;
 *   - but not when a light is a point light: PT cannot sample its L S+ D
 *     paths, so a pilot that found none must not drop them (a glass bead
 *     far under a point light, a small card beside a point light inside
 *     glass, seeds 1-8), and the kept pass renders the card's closed form;
 *   - a point light enclosed by specular surfaces is recognised whatever
 *     the enclosure is made of (a glass sphere, a closed glass mesh, a
 *     mirror sphere), and one that is not enclosed is not;
 *   - an emitter is coincident with other geometry within a few ulps of
 *     the scene's float resolution: the Cornell box moved by 1e4 is not,
 *     its lamp in the ceiling's plane is, at the origin and at 1e4.
 * MCPM_TEST_QUICK=1 (the sanitizer build): fewer seeds. */
#include <math.h>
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

static int quick(void)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    return q && strcmp(q, "1") == 0;
}

/* Render; copy the image (w*h*3 floats) into *img, stats into *st. */
static int run(const char *text, enum render_algo algo, int iters, float **img,
               struct stats_counters *st, struct analyse_result *an)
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
        *st = r.counters;
    if (rc == 0 && an)
        *an = r.an;
    render_free(&r);
    scene_free(&s);
    return rc;
}

static void test_stop_rule(void)
{
    float *pt = NULL, *hy = NULL;
    struct stats_counters st;
    struct analyse_result an;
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
    /* the pilot stops within its first round of 32 x 1024 photons at most */
    TEST_ASSERT(rc1 == 0 && an.run_photons && an.pilot_emitted <= 32768 &&
                    st.photons_deposited > 0,
                "a glass sphere under a light keeps its photon pass (%.0f stored; pilot %ld)",
                st.photons_deposited, an.pilot_emitted);
}

/* A point light of intensity I = 10 at the centre of a lossless glass
 * sphere (radius 0.5), a Lambertian card (rho = 0.8, half-side %g; 0.01 is
 * tests/pilot/card.scene, where 500,000 pilot photons store 1.8) facing
 * it at d = 3.  Every ray from the centre crosses the sphere at normal
 * incidence, undeflected, and Fresnel only splits it between paths that
 * all leave radially, so the card's irradiance is I cos / r^2 as without
 * the glass, and its radiance rho/pi I d / (d^2 + x^2 + y^2)^(3/2) (0.28294
 * at its centre).  The camera sees the middle 0.2 x 0.2 of it (8 x 8
 * pixels), at least a gather radius (2 footprints) inside its edges.  No
 * PT path can reach the light (NEE is blocked by the glass, no BSDF
 * sample hits a point): the whole image is the photons'. */
static const char *card_fmt =
    "size 8 8\ncamera 0 0 1  0 0 3  0 1 0  5.7248\nmaterial c diffuse 0.8 0.8 0.8\n"
    "material g glass 1.5\nuse c\nv -%g -%g 3\nv %g -%g 3\nv %g %g 3\nv -%g %g 3\nf 1 4 3 2\n"
    "use g\nsphere 0 0 0 0.5\npointlight 0 0 0  10 10 10\n";

static void card_text(char *buf, size_t n, double a)
{
    snprintf(buf, n, card_fmt, a, a, a, a, a, a, a, a, a);
}

/* The render_init decision for one seed (pilot of `pilot` photons) on
 * the scene `text`, or the file `path` when text is NULL. */
static int analysis(const char *text, const char *path, enum render_algo algo, int aim,
                    uint64_t seed, long pilot, struct analyse_result *an)
{
    struct scene s;
    struct render r;
    struct render_opts o;
    struct err e;
    int rc;
    if (text ? parse_scene_string(text, "pilot.scene", &s, &e) : parse_scene_file(path, &s, &e))
        return -1;
    render_opts_default(&o);
    o.algo = algo;
    o.seed = seed;
    o.photon_aim = aim;
    o.threads = 2;
    o.pilot_photons = pilot;
    rc = render_init(&r, &s, &o, &e);
    if (rc == 0)
        *an = r.an;
    render_free(&r);
    scene_free(&s);
    return rc;
}

/* Seeds 1-8, the pilot at its default 500,000 photons: the photon pass
 * runs, and says when the pilot found its photons rare.  (SPPM's card is
 * seen in test_point_caustic_closed_form, with a pilot that stores none.) */
static void test_point_caustics_kept(void)
{
    char card[1024];
    int seed, kept[2] = {0, 0}, none[2] = {0, 0}, warned[2] = {0, 0}, rays[2] = {0, 0}, k;
    int nseeds = quick() ? 1 : 8;
    card_text(card, sizeof card, 0.01); /* a pilot stores 1.8 photons on average */
    for (seed = 1; seed <= nseeds; seed++)
        for (k = 0; k < 2; k++) {
            struct analyse_result an;
            int rc = analysis(k == 0 ? NULL : card, "tests/pilot/bead.scene", RENDER_HYBRID, k != 0,
                              (uint64_t)seed, 500000, &an);
            kept[k] += rc == 0 && an.run_photons && strstr(an.passes, "photons") != NULL;
            none[k] += rc == 0 && an.pilot_emitted == 500000;
            rays[k] += rc == 0 && an.pilot_emitted == 500000 && an.pilot_rays >= 500000;
            warned[k] += rc == 0 && an.pilot_emitted == 500000 && an.photons_rare &&
                         strstr(an.warning, "rare") != NULL;
        }
    for (k = 0; k < 2; k++)
        TEST_ASSERT(kept[k] == nseeds && warned[k] == none[k] && rays[k] == none[k],
                    "%s: photon pass kept in %d of %d seeds (the pilot stored none in %d, warned "
                    "in %d, counted its rays in %d)",
                    k == 0 ? "bead under a point light, aim off" : "card beside a point light in glass",
                    kept[k], nseeds, none[k], warned[k], rays[k]);
    printf("pilot: of seeds 1-%d the pilot stored none in %d (bead) and %d (card)\n", nseeds,
           none[0], none[1]);
}

/* Mean of the card image; photons stored within the viewed square
 * counted after every iteration (equal flux each: a Poisson count, whose
 * relative standard error is about 1/sqrt(n) -- photons within a gather
 * radius of the view's edge count partly). */
static int card_render(const char *text, enum render_algo algo, uint64_t seed, int iters,
                       double *mean, double *nview)
{
    struct scene s;
    struct render r;
    struct render_opts o;
    struct err e;
    int i, rc;
    long j;
    if (parse_scene_string(text, "card.scene", &s, &e))
        return -1;
    render_opts_default(&o);
    o.algo = algo;
    o.seed = seed;
    o.threads = 2;
    o.spp = 1;
    o.pilot_photons = 100; /* a pilot that stores nothing, cheaply */
    o.photons_emit = quick() ? 100000 : 400000; /* the tolerance follows the count */
    rc = render_init(&r, &s, &o, &e);
    *nview = 0;
    for (i = 0; rc == 0 && i < iters; i++) {
        rc = render_iterate(&r, &e);
        for (j = 0; rc == 0 && r.an.run_photons && j < r.pm.n; j++)
            *nview += fabs((double)r.pm.ph[j].pos.x) < 0.1 && fabs((double)r.pm.ph[j].pos.y) < 0.1;
    }
    if (rc == 0)
        *mean = img_mean(&r.image);
    render_free(&r);
    scene_free(&s);
    return rc;
}

/* The closed form averaged over the viewed square |x|, |y| < 0.1. */
static double card_closed_form(void)
{
    double sum = 0, d = 3;
    int i, j, n = 64;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            double x = 0.2 * ((i + 0.5) / n - 0.5), y = 0.2 * ((j + 0.5) / n - 0.5);
            sum += 0.8 / MCPM_PI * 10 * d / pow(d * d + x * x + y * y, 1.5);
        }
    return sum / (n * n);
}

static void test_point_caustic_closed_form(void)
{
    char card[1024];
    double c = card_closed_form(), m, nv, msum = 0, nsum = 0;
    int seed, ok = 1, k, nseeds = quick() ? 1 : 4;
    card_text(card, sizeof card, 0.15);
    for (k = 0; k < 2; k++) {
        enum render_algo algo = k ? RENDER_SPPM : RENDER_HYBRID;
        msum = nsum = 0;
        for (seed = 1; seed <= (k ? (nseeds + 1) / 2 : nseeds); seed++) {
            if (card_render(card, algo, (uint64_t)seed, 2, &m, &nv)) {
                ok = 0;
                break;
            }
            /* each seed alone within 4 standard errors of its own count */
            TEST_ASSERT(nv > 0 && fabs(m / c - 1) <= 4 / sqrt(nv),
                        "%s seed %d: card %.5f, closed form %.5f (%+.1f %%, 4 se = %.1f %%, "
                        "%.0f photons)",
                        render_algo_name(algo), seed, m, c, 100 * (m / c - 1),
                        nv > 0 ? 400 / sqrt(nv) : 0, nv);
            printf("pilot: %s seed %d card %.5f closed form %.5f (%+.1f %%, %.0f photons)\n",
                   render_algo_name(algo), seed, m, c, 100 * (m / c - 1), nv);
            msum += m * nv;
            nsum += nv;
        }
        printf("pilot: %s pooled card %.5f closed form %.5f (%+.2f %%, %.0f photons)\n",
               render_algo_name(algo), nsum > 0 ? msum / nsum : 0, c,
               nsum > 0 ? 100 * (msum / nsum / c - 1) : 0, nsum);
        /* pooled, weighted by the counts: 4 standard errors of all of them */
        TEST_ASSERT(ok && nsum > 0 && fabs(msum / nsum / c - 1) <= 4 / sqrt(nsum),
                    "%s: card mean %.5f vs closed form %.5f (%+.2f %%, 4 se = %.2f %%)",
                    render_algo_name(algo), nsum > 0 ? msum / nsum : 0, c,
                    nsum > 0 ? 100 * (msum / nsum / c - 1) : 0,
                    nsum > 0 ? 400 / sqrt(nsum) : 0);
    }
}

/* Emitters reported coincident in the Cornell box `path`, its lamp (the
 * vertices at height `from`) moved to height `to`. */
static int cornell_coincident(const char *path, double from, double to)
{
    struct scene s;
    struct render r;
    struct render_opts o;
    struct err e;
    int i, n = -1;
    if (parse_scene_file(path, &s, &e))
        return -1;
    for (i = 0; i < s.nverts; i++)
        if (s.verts[i].y == (real)from)
            s.verts[i].y = (real)to;
    s.width = s.height = 4;
    render_opts_default(&o);
    o.algo = RENDER_PT; /* the probe runs for every algorithm; PT runs no pilot */
    if (render_init(&r, &s, &o, &e) == 0)
        n = r.an.coincident_emitters;
    render_free(&r);
    scene_free(&s);
    return n;
}

/* The probe's tolerance follows the float resolution where the emitter
 * is: the lamp's 0.01 below the ceiling is 10 ulps of 1e4, a gap every
 * ray resolves; in the ceiling's plane it is a tie, at any offset. */
static void test_coincident_moved(void)
{
    const char *c0 = "scenes/cornell.scene", *c1 = "tests/pilot/cornell_1e4.scene";
    int n0 = cornell_coincident(c0, 5.54, 5.54), n1 = cornell_coincident(c1, 10005.54, 10005.54);
    int t0 = cornell_coincident(c0, 5.54, 5.55), t1 = cornell_coincident(c1, 10005.54, 10005.55);
    TEST_ASSERT(n0 == 0 && n1 == 0, "Cornell box, lamp 0.01 below the ceiling: %d reported at the "
                                    "origin, %d moved by 1e4 (want 0, 0)",
                n0, n1);
    TEST_ASSERT(t0 == 2 && t1 == 2, "Cornell box, lamp in the ceiling's plane: %d reported at the "
                                    "origin, %d moved by 1e4 (want 2, 2)",
                t0, t1);
}

/* A point light at (0, 0.5, 0) in an enclosure, a lit floor below. */
static int enclosed(const char *enclosure)
{
    char buf[2048];
    struct analyse_result an;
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

/* The pilot decides for the scene, not for the seed: renders with other
 * seeds (the halves that build/compare pairs) must run the same passes,
 * or one half could be pure PT and the other the hybrid, whose
 * finite-iteration bias differs.  The card's pilot (1.8 photons stored in
 * 500,000 on average) stops after a seed-dependent number of emissions:
 * that number, and so the decision, must be the same for seeds 1-4. */
static void test_pilot_seed_free(void)
{
    char card[1024];
    long first = -2;
    int seed, same = 1, nseeds = quick() ? 2 : 4;
    card_text(card, sizeof card, 0.01);
    for (seed = 1; seed <= nseeds; seed++) {
        struct analyse_result an;
        if (analysis(card, "card.scene", RENDER_HYBRID, 1, (uint64_t)seed, 500000, &an)) {
            same = 0;
            break;
        }
        if (first == -2)
            first = an.pilot_emitted;
        same &= an.pilot_emitted == first;
    }
    TEST_ASSERT(same, "the pilot pass is the same for seeds 1-%d (photons emitted before the "
                      "first stored: %ld for seed 1)", nseeds, first);
}

int main(void)
{
    test_stop_rule();
    test_point_caustics_kept();
    test_point_caustic_closed_form();
    test_enclosed_points();
    test_coincident_moved();
    test_pilot_seed_free();
    return TEST_REPORT("passes");
}
