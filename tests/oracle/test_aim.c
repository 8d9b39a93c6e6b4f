/* test_aim.c -- photons aimed at specular targets (aim.h) estimate the
 * same light as the lights' own emission.
 *
 *  1. Emission, exactly: over many photons, the mean flux is the scene's
 *     total power, and the mean flux of the photons whose first hit is a
 *     specular surface is the power that reaches specular surfaces
 *     directly -- the same for aimed and for uniform emission, within
 *     4 standard errors (each photon is an independent sample).  A wrong
 *     mixture pdf (a missing share, a cone pdf off by a factor) moves one
 *     of the two.
 *  2. The caustic image (the hybrid's photon estimate alone, --aov
 *     caustic) agrees, aimed against uniform, within noise on the three
 *     paper scenes and glass_point.
 *  3. What it is for: on `shapes` the share of emitted photons that are
 *     stored rises several-fold; a light whose emitting side faces no
 *     specular object gets no aimed photons; a light inside its target's
 *     bounding sphere wastes none (no photon toward the face that does not
 *     emit).
 * MCPM_TEST_QUICK=1 (the sanitizer build) skips part 2. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aim.h"
#include "bsdf.h"
#include "bvh.h"
#include "parse.h"
#include "render.h"
#include "rng.h"
#include "test.h"

static int quick(void)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    return q && strcmp(q, "1") == 0;
}

struct flux_stats {
    double n, all, all2, spec, spec2; /* sums of the scalar flux and its square */
};

/* Emit `n` photons, aimed (a != NULL) or not; sum their flux and the flux
 * of those whose first hit is specular. */
static void emit_many(const struct scene *s, const struct bvh *b, const struct light_set *ls,
                      const struct aim *a, long n, struct flux_stats *fs)
{
    long q;
    memset(fs, 0, sizeof *fs);
    for (q = 0; q < n; q++) {
        struct rng r = rng_make(7, RNG_STREAM_TEST, a ? 1 : 0, (uint64_t)q);
        struct ray ray;
        struct bvh_hit h;
        vec3 flux;
        real u[5];
        double u_light = rng_uniform_d(&r), u_target = rng_uniform_d(&r), u_axis = 0, f;
        int i, ok;
        for (i = 0; i < 5; i++)
            u[i] = i == 2 ? rng_uniform_full(&r, &u_axis) : rng_uniform(&r);
        ok = a ? aim_emit(a, s, ls, u_light, u_target, u, u_axis, &ray, &flux)
               : light_emit(s, ls, u_light, u, &ray, &flux);
        fs->n += 1;
        if (!ok)
            continue;
        f = (double)v3_avg(flux);
        fs->all += f;
        fs->all2 += f * f;
        if (bvh_intersect(b, &ray, REAL_MAX, &h) &&
            bsdf_is_specular(&s->mats[scene_prim_mat(s, h.prim)])) {
            fs->spec += f;
            fs->spec2 += f * f;
        }
    }
}

/* A standard error no smaller than the rounding of a float flux (1e-6 of
 * the mean): a light whose every photon carries the same flux has none. */
static double se_floor(double var, double mean)
{
    double f = 1e-6 * fabs(mean);
    return var > f * f ? sqrt(var) : f > 0 ? f : 1e-300;
}

/* |mean_a - mean_b| within k standard errors of the difference. */
static int agree(double sa, double sa2, double sb, double sb2, double n, double k, double *z)
{
    double ma = sa / n, mb = sb / n;
    double va = (sa2 / n - ma * ma) / n, vb = (sb2 / n - mb * mb) / n;
    *z = (ma - mb) / se_floor(va + vb, ma);
    return fabs(*z) <= k;
}

/* Scene `path`, or the text `text` named `path`. */
static void test_emission(const char *path, const char *text)
{
    struct scene s;
    struct bvh *b = NULL;
    struct light_set ls;
    struct aim a;
    struct err e;
    struct flux_stats fu, fa;
    long n = quick() ? 50000 : 1000000;
    double z1, z2, z0, m, sd;
    if ((text ? parse_scene_string(text, path, &s, &e) : parse_scene_file(path, &s, &e)) ||
        bvh_build(&s, &b, &e) || light_build(&s, &ls, &e) || aim_build(&a, &s, &ls, &e)) {
        TEST_ASSERT(0, "%s: setup: %s", path, e.msg);
        return;
    }
    TEST_ASSERT(a.on && a.ntargets > 0, "%s: aiming on, %d targets", path, a.ntargets);
    emit_many(&s, b, &ls, NULL, n, &fu);
    emit_many(&s, b, &ls, &a, n, &fa);
    /* the exact answer: the mean flux is the total power (light.h) */
    m = fa.all / (double)n;
    sd = se_floor((fa.all2 / (double)n - m * m) / (double)n, m);
    z0 = (m - ls.total_power) / sd;
    TEST_ASSERT(fabs(z0) <= 4, "%s: aimed mean flux %.6g vs the total power %.6g (z = %.2f)", path, m,
                ls.total_power, z0);
    TEST_ASSERT(agree(fa.all, fa.all2, fu.all, fu.all2, (double)n, 4, &z1),
                "%s: total flux aimed %.5g vs uniform %.5g (z = %.2f)", path, fa.all / n,
                fu.all / n, z1);
    TEST_ASSERT(agree(fa.spec, fa.spec2, fu.spec, fu.spec2, (double)n, 4, &z2),
                "%s: flux reaching specular surfaces aimed %.5g vs uniform %.5g (z = %.2f)", path,
                fa.spec / n, fu.spec / n, z2);
    printf("aim %s: total %.5g/%.5g (z %.2f), onto specular %.5g/%.5g (z %.2f), "
           "share of the power onto specular %.0f%%\n",
           path, fa.all / n, fu.all / n, z1, fa.spec / n, fu.spec / n, z2,
           100 * fa.spec / (fa.all > 0 ? fa.all : 1));
    aim_free(&a);
    light_free(&ls);
    bvh_free(b);
    scene_free(&s);
}

/* Render the caustic AOV; its mean over the image into *mean. */
static int caustic_mean(const char *path, int aim, int size, int iters, double *mean,
                        struct stats_counters *st)
{
    struct scene s;
    struct render r;
    struct render_opts o;
    struct err e;
    int i, rc;
    render_opts_default(&o);
    o.threads = 2;
    o.photon_aim = aim;
    o.photons_deposit = 20000;
    o.naov = 1;
    o.aov_expr[0] = "caustic";
    if (parse_scene_file(path, &s, &e))
        return -1;
    s.width = s.height = size;
    rc = render_init(&r, &s, &o, &e);
    for (i = 0; rc == 0 && i < iters; i++)
        rc = render_iterate(&r, &e);
    if (rc == 0) {
        *mean = img_mean(&r.aov_image[0]);
        *st = r.counters;
    }
    render_free(&r);
    scene_free(&s);
    return rc;
}

static void test_caustic_image(const char *path, double tol)
{
    struct stats_counters su, sa;
    double mu = 0, ma = 0;
    int rc = caustic_mean(path, 0, 32, 24, &mu, &su) || caustic_mean(path, 1, 32, 24, &ma, &sa);
    TEST_ASSERT(rc == 0 && mu > 0, "%s: renders", path);
    TEST_NEAR(ma / mu, 1, tol, "caustic image mean, aimed / uniform");
    printf("aim %s: caustic mean aimed %.6g uniform %.6g (%+.2f %%); stored/emitted %.3f -> %.3f\n",
           path, ma, mu, 100 * (ma / mu - 1), su.photons_deposited / su.photons_emitted,
           sa.photons_deposited / sa.photons_emitted);
}

/* Two lamps under a glass sphere: one faces it, one faces away. */
static const char *two_lamps =
    "size 8 8\ncamera 0 1 -4  0 1 0  0 1 0  50\n"
    "material w diffuse 0.7 0.7 0.7\nmaterial g glass 1.5\nmaterial l emissive 5 5 5\n"
    "use w\nv -3 0 -3\nv 3 0 -3\nv 3 0 3\nv -3 0 3\nf 1 4 3 2\n"
    "use g\nsphere 0 1 0 0.5\n"
    "use l\nv -0.2 2 -0.2\nv 0.2 2 -0.2\nv 0.2 2 0.2\nv -0.2 2 0.2\nf 5 6 7 8\n"
    "v 2.8 2 2.8\nv 3.2 2 2.8\nv 3.2 2 3.2\nv 2.8 2 3.2\nf 9 12 11 10\n";

/* A small lamp and two small mirror spheres 3 m away: cones of 1 - cos =
 * 2.8e-6 (widened to AIM_OMC_MIN) and 1.1e-4, where rounding a direction
 * to float once biased the flux (by +0.2 % at 1e-5, +2.5 % at 1e-6). */
static const char *far_targets =
    "size 8 8\ncamera 0 1 -4  0 1 0  0 1 0  50\n"
    "material w diffuse 0.7 0.7 0.7\nmaterial m mirror 0.9 0.9 0.9\nmaterial c mirror 0.5 0.9 0.5\n"
    "material l emissive 5 5 5\n"
    "use w\nv -3 -2 -3\nv 3 -2 -3\nv 3 -2 3\nv -3 -2 3\nf 1 4 3 2\n"
    "use m\nsphere 0 -1 0 0.005\nuse c\nsphere 0.5 -1 0.2 0.03\n"
    "use l\nv -0.05 2 -0.05\nv 0.05 2 -0.05\nv 0.05 2 0.05\nv -0.05 2 0.05\nf 5 6 7 8\n";

static void test_who_aims(void)
{
    struct scene s;
    struct light_set ls;
    struct aim a;
    struct err e;
    struct stats_counters su, sa;
    double mu, ma, ru, ra;
    int i, away = 0, toward = 0;
    if (parse_scene_string(two_lamps, "two_lamps.scene", &s, &e) || light_build(&s, &ls, &e) ||
        aim_build(&a, &s, &ls, &e)) {
        TEST_ASSERT(0, "two lamps: setup: %s", e.msg);
        return;
    }
    for (i = 0; i < ls.n; i++) { /* faces 3, 4: down toward the sphere; 5, 6: up */
        int down = scene_tri_normal(&s, ls.lights[i].index).y < 0;
        toward += down && a.prob[i] > 0;
        away += !down && a.prob[i] == 0;
    }
    TEST_ASSERT(ls.n == 4 && toward == 2 && away == 2 && a.lights_aiming == 2,
                "the lamp facing the sphere aims (%d of 2 faces), the one facing away does not "
                "(%d of 2)",
                toward, away);
    aim_free(&a);
    light_free(&ls);
    scene_free(&s);
    if (caustic_mean("scenes/shapes.scene", 0, 16, 2, &mu, &su) ||
        caustic_mean("scenes/shapes.scene", 1, 16, 2, &ma, &sa)) {
        TEST_ASSERT(0, "shapes renders");
        return;
    }
    ru = su.photons_deposited / su.photons_emitted;
    ra = sa.photons_deposited / sa.photons_emitted;
    TEST_ASSERT(ra > 3 * ru, "shapes: stored / emitted %.3f aimed vs %.3f uniform (want 3x)", ra, ru);
}

/* A one-sided lamp facing down between two mirror spheres of one
 * material: their target's bounding sphere holds the lamp. */
static const char *lamp_inside =
    "size 8 8\ncamera 0 1 -4  0 1 0  0 1 0  50\n"
    "material w diffuse 0.7 0.7 0.7\nmaterial m mirror 0.9 0.9 0.9\nmaterial l emissive 5 5 5\n"
    "use w\nv -3 0 -3\nv 3 0 -3\nv 3 0 3\nv -3 0 3\nf 1 4 3 2\n"
    "use m\nsphere -1.5 2 0 0.3\nsphere 1.5 2 0 0.3\n"
    "use l\nv -0.1 2 -0.1\nv 0.1 2 -0.1\nv 0.1 2 0.1\nv -0.1 2 0.1\nf 5 6 7 8\n";

/* Photons aim_emit returns without flux (a direction the face does not
 * emit into): light_emit never draws one, so every one is waste. */
static void test_inside_target(void)
{
    struct scene s;
    struct light_set ls;
    struct aim a;
    struct err e;
    long q, n = 100000, wasted = 0;
    if (parse_scene_string(lamp_inside, "lamp_inside.scene", &s, &e) || light_build(&s, &ls, &e) ||
        aim_build(&a, &s, &ls, &e)) {
        TEST_ASSERT(0, "lamp inside: setup: %s", e.msg);
        return;
    }
    for (q = 0; q < n; q++) {
        struct rng r = rng_make(11, RNG_STREAM_TEST, 2, (uint64_t)q);
        struct ray ray;
        vec3 flux;
        real u[5];
        double u_light = rng_uniform_d(&r), u_target = rng_uniform_d(&r), u_axis = 0;
        int i;
        for (i = 0; i < 5; i++)
            u[i] = i == 2 ? rng_uniform_full(&r, &u_axis) : rng_uniform(&r);
        wasted += !aim_emit(&a, &s, &ls, u_light, u_target, u, u_axis, &ray, &flux);
    }
    TEST_ASSERT(a.on && wasted == 0, "lamp inside its target's sphere: %ld of %ld photons wasted",
                wasted, n);
    printf("aim lamp_inside: %ld of %ld photons wasted\n", wasted, n);
    aim_free(&a);
    light_free(&ls);
    scene_free(&s);
}

/* A glass bead of radius 0.02 under a point light 1e4 above it (a sun):
 * its cone, 1 - cos = 2e-12, is widened to AIM_OMC_MIN, of which the bead
 * is g = 2e-7 around the axis.  The aimed technique is uniform over the
 * cone's solid angle, and 1 - cos grows linearly with u[2], so given
 * u[2] < 4g an aimed photon hits the bead with probability 1/4 exactly.
 * A 24-bit u[2] has only 4 values below g (19 % too many hits at 2e-7;
 * at g < 2^-24 every photon with u[2] = 0 hits). */
static void test_tiny_in_cone(void)
{
    const char *sun = "size 8 8\ncamera 0 1 -4  0 0 0  0 1 0  50\nmaterial w diffuse 0.7 0.7 0.7\n"
                      "material g glass 1.5\nuse w\nv -3 0 -3\nv 3 0 -3\nv 3 0 3\nv -3 0 3\n"
                      "f 1 4 3 2\nuse g\nsphere 0 0.02 0 0.02\npointlight 0 10000.02 0  1 1 1\n";
    struct scene s;
    struct light_set ls;
    struct aim a;
    struct err e;
    double s2 = (0.02 * 0.02) / (1e4 * 1e4), omc_bead = s2 / (1 + sqrt(1 - s2));
    double g = omc_bead / AIM_OMC_MIN, hits = 0, n = quick() ? 4000 : 20000, q;
    if (parse_scene_string(sun, "sun.scene", &s, &e) || light_build(&s, &ls, &e) ||
        aim_build(&a, &s, &ls, &e)) {
        TEST_ASSERT(0, "sun: setup: %s", e.msg);
        return;
    }
    for (q = 0; q < n; q++) {
        struct rng r = rng_make(13, RNG_STREAM_TEST, 3, (uint64_t)q);
        struct ray ray;
        vec3 flux;
        real u[5];
        double u_axis = 4 * g * rng_uniform_d(&r), dot, len;
        u[0] = u[1] = R(0.5);
        u[2] = (real)(floor(u_axis * 16777216.0) / 16777216.0); /* its first 24 bits */
        u[3] = rng_uniform(&r);
        u[4] = R(0.9); /* the aimed technique */
        if (!aim_emit(&a, &s, &ls, 0.5, 0.5, u, u_axis, &ray, &flux))
            continue;
        len = sqrt((double)ray.d.x * (double)ray.d.x + (double)ray.d.y * (double)ray.d.y +
                   (double)ray.d.z * (double)ray.d.z); /* in double: 1 - cos is 1e-12 */
        dot = -(double)ray.d.y / len; /* the bead's centre is straight down */
        hits += 1 - dot <= omc_bead;
    }
    /* binomial, p = 1/4: 4 standard deviations */
    TEST_ASSERT(fabs(hits - n / 4) <= 4 * sqrt(n * 0.25 * 0.75),
                "a bead 2e-7 of its widened cone: %.0f of %.0f aimed photons with u[2] < 4g hit it "
                "(want %.0f +- %.0f)",
                hits, n, n / 4, 4 * sqrt(n * 0.25 * 0.75));
    printf("aim sun: %.0f of %.0f aimed photons with u[2] < 4g hit the bead (want %.0f)\n", hits, n,
           n / 4);
    aim_free(&a);
    light_free(&ls);
    scene_free(&s);
}

int main(void)
{
    test_emission("scenes/cornell.scene", NULL);
    test_emission("scenes/ring.scene", NULL);
    test_emission("scenes/shapes.scene", NULL);
    test_emission("scenes/glass_point.scene", NULL);
    test_emission("two_lamps.scene", two_lamps); /* caustic and power shares differ */
    test_emission("far_targets.scene", far_targets); /* cones at and below AIM_OMC_MIN */
    test_emission("lamp_inside.scene", lamp_inside); /* the light inside its target */
    test_who_aims();
    test_inside_target();
    test_tiny_in_cone();
    if (!quick()) {
        test_caustic_image("scenes/cornell.scene", 0.03);
        test_caustic_image("scenes/ring.scene", 0.03);
        test_caustic_image("scenes/shapes.scene", 0.03);
        test_caustic_image("scenes/glass_point.scene", 0.03);
    }
    return TEST_REPORT("aim");
}
