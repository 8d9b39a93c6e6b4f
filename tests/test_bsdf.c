/* test_bsdf.c -- BSDFs and lights: sampling matches evaluation, energy
 * balance, Fresnel, the eta^2 radiance factor, emission sampling, and
 * the photons' adjoint of a BSDF shaded with a tilted shading normal.
 * Statistical checks use fixed seeds and bounds of several standard errors
 * (chi-square thresholds at p ~ 1e-4), so a correct sampler never fails
 * and a wrong pdf or a missing factor always does. */
#include <stdlib.h>
#include <string.h>

#include "bsdf.h"
#include "light.h"
#include "rng.h"
#include "test.h"
#include "warp.h"

static struct scene_material mat(enum scene_mat_kind k, real r, real g, real b, real ior)
{
    struct scene_material m;
    memset(&m, 0, sizeof m);
    m.kind = k;
    m.color = v3(r, g, b);
    m.ior = ior;
    return m;
}

/* Cosine sampling: chi-square of cos(theta) in 10 bins (P(bin) = c1^2 - c0^2),
 * weight == albedo, pdf == bsdf_pdf. */
static void test_diffuse_sampling(void)
{
    struct scene_material m = mat(MAT_DIFFUSE, R(0.25), R(0.5), R(0.75), 1);
    struct rng r = rng_make(7, RNG_STREAM_TEST, 1, 0);
    vec3 n = v3_norm(v3(R(0.3), R(-0.5), R(0.8))), wo = v3_norm(v3(R(0.1), R(0.2), R(0.9)));
    int bins[10] = {0}, i, N = 200000, bad_pdf = 0, bad_w = 0;
    double chi2 = 0;
    for (i = 0; i < N; i++) {
        struct bsdf_sample s;
        real c;
        real u0 = rng_uniform(&r), u1 = rng_uniform(&r), u2 = rng_uniform(&r);
        if (!bsdf_sample(&m, bsdf_flat(n), wo, u0, u1, u2, BSDF_RADIANCE, &s))
            continue;
        c = v3_dot(s.wi, n);
        if (c < 0 || c > 1) {
            bad_pdf++;
            continue;
        }
        bins[c >= 1 ? 9 : (int)(c * 10)]++;
        if (r_fabs(s.pdf - bsdf_pdf(&m, bsdf_flat(n), wo, s.wi)) > R(1e-4))
            bad_pdf++;
        {
            vec3 f = bsdf_eval(&m, bsdf_flat(n), wo, s.wi);
            if (r_fabs(f.y / s.pdf - s.weight.y) > R(1e-3))
                bad_w++;
        }
    }
    for (i = 0; i < 10; i++) {
        double c0 = i / 10.0, c1 = (i + 1) / 10.0, ex = (c1 * c1 - c0 * c0) * N;
        chi2 += (bins[i] - ex) * (bins[i] - ex) / ex;
    }
    TEST_ASSERT(chi2 < 33.7, "cosine sampling chi2 = %g (9 dof)", chi2);
    TEST_ASSERT(bad_pdf == 0, "%d samples with a pdf different from bsdf_pdf", bad_pdf);
    TEST_ASSERT(bad_w == 0, "%d samples with weight != eval/pdf", bad_w);
    /* sampled from the back side: wi must be on wo's side */
    {
        struct bsdf_sample s;
        bsdf_sample(&m, bsdf_flat(n), v3_neg(wo), R(0.3), R(0.6), 0, BSDF_RADIANCE, &s);
        TEST_ASSERT(v3_dot(s.wi, n) < 0, "two-sided diffuse: wi on wo's side");
    }
}

/* Albedo by uniform-sphere integration of bsdf_eval: int f cos dw = rho. */
static void test_diffuse_albedo(void)
{
    struct scene_material m = mat(MAT_DIFFUSE, R(0.6), R(0.6), R(0.6), 1);
    struct rng r = rng_make(8, RNG_STREAM_TEST, 2, 0);
    vec3 n = v3(0, 0, 1), wo = v3_norm(v3(1, 0, 1));
    double sum = 0, sum2 = 0;
    int i, N = 400000;
    for (i = 0; i < N; i++) {
        real z = 1 - 2 * rng_uniform(&r), phi = 2 * R_PI * rng_uniform(&r);
        real s = r_sqrt(r_fmax(0, 1 - z * z));
        vec3 wi = v3(s * r_cos(phi), s * r_sin(phi), z);
        double v = (double)bsdf_eval(&m, bsdf_flat(n), wo, wi).x * 4 * MCPM_PI;
        sum += v;
        sum2 += v * v;
    }
    {
        double mean = sum / N, se = sqrt((sum2 / N - mean * mean) / N);
        TEST_NEAR(mean, 0.6, 5 * se, "diffuse albedo integral");
    }
}

static void test_fresnel(void)
{
    TEST_NEAR(bsdf_fresnel(1, 1, R(1.5)), 0.04, 1e-5, "F(normal, 1.5)");
    TEST_NEAR(bsdf_fresnel(R(0.2), R(1.5), 1), 1.0, 0, "total internal reflection");
    TEST_NEAR(bsdf_fresnel(R(0.999), R(1.5), 1), 0.04, 1e-3, "F from inside, normal");
    /* Brewster angle: Rp = 0, so F = Rs/2 */
    {
        real tb = r_atan2(R(1.5), 1), ci = r_cos(tb), st = r_sin(tb) / R(1.5);
        real ct = r_sqrt(1 - st * st);
        real rs = (ci - R(1.5) * ct) / (ci + R(1.5) * ct);
        TEST_NEAR(bsdf_fresnel(ci, 1, R(1.5)), rs * rs / 2, 1e-5, "F at Brewster");
    }
}

/* Glass: the share of reflections is F; refraction obeys Snell; weights
 * are 1 in flux mode and (eta_o/eta_t)^2 in radiance mode. */
static void test_glass(void)
{
    struct scene_material m = mat(MAT_GLASS, 1, 1, 1, R(1.5));
    struct rng r = rng_make(9, RNG_STREAM_TEST, 3, 0);
    vec3 n = v3(0, 0, 1);
    real ci = R(0.6), si = r_sqrt(1 - ci * ci);
    vec3 wo = v3(si, 0, ci);
    real F = bsdf_fresnel(ci, 1, R(1.5));
    int i, N = 100000, refl = 0, bad = 0;
    for (i = 0; i < N; i++) {
        struct bsdf_sample s, s2;
        real u = rng_uniform(&r);
        bsdf_sample(&m, bsdf_flat(n), wo, u, 0, 0, BSDF_RADIANCE, &s);
        bsdf_sample(&m, bsdf_flat(n), wo, u, 0, 0, BSDF_IMPORTANCE, &s2);
        if (v3_dot(s.wi, n) > 0) {
            refl++;
            if (r_fabs(s.weight.x - 1) > R(1e-6) || r_fabs(s2.weight.x - 1) > R(1e-6))
                bad++;
        } else {
            real st = r_sqrt(s.wi.x * s.wi.x + s.wi.y * s.wi.y);
            if (r_fabs(st * R(1.5) - si) > R(1e-5) || (s.wi.x > 0) == (wo.x > 0))
                bad++; /* Snell, and the tangent flips sign */
            if (r_fabs(s.weight.x - 1 / R(2.25)) > R(1e-5) || r_fabs(s2.weight.x - 1) > R(1e-6))
                bad++;
        }
    }
    {
        double p = (double)F, se = sqrt(p * (1 - p) / N);
        TEST_NEAR((double)refl / N, p, 5 * se, "glass reflection share = F");
    }
    TEST_ASSERT(bad == 0, "%d glass samples broke Snell or the eta^2 weights", bad);
    /* from inside, beyond the critical angle: always reflects */
    {
        struct bsdf_sample s;
        vec3 wi_in = v3_norm(v3(R(0.9), 0, R(-0.3)));
        bsdf_sample(&m, bsdf_flat(n), wi_in, R(0.999), 0, 0, BSDF_RADIANCE, &s);
        TEST_ASSERT(v3_dot(s.wi, n) < 0, "TIR keeps the path inside");
        /* and a refraction out of the glass gets (1.5/1)^2 in radiance mode */
        wi_in = v3_norm(v3(R(0.1), 0, R(-0.99)));
        bsdf_sample(&m, bsdf_flat(n), wi_in, R(0.999), 0, 0, BSDF_RADIANCE, &s);
        TEST_NEAR(s.weight.x, 2.25, 1e-4, "leaving glass: eta^2 factor");
    }
}

static void test_mirror(void)
{
    struct scene_material m = mat(MAT_MIRROR, R(0.9), R(0.8), R(0.7), 1);
    struct bsdf_sample s;
    vec3 n = v3(0, 1, 0), wo = v3_norm(v3(1, 1, 0));
    bsdf_sample(&m, bsdf_flat(n), wo, R(0.5), R(0.5), R(0.5), BSDF_RADIANCE, &s);
    TEST_NEAR(s.wi.x, -wo.x, 1e-6, "mirror x");
    TEST_NEAR(s.wi.y, wo.y, 1e-6, "mirror y");
    TEST_ASSERT(s.delta && s.weight.x == R(0.9), "mirror is delta with weight = reflectance");
    TEST_ASSERT(bsdf_is_specular(&m) && v3_is_zero(bsdf_eval(&m, bsdf_flat(n), wo, s.wi)),
                "mirror: S vertex, eval 0");
}

/* Lights: power-proportional picking, uniform area points, photon flux
 * normalisation sum = total power. */
static void test_lights(void)
{
    struct scene s;
    struct scene_material m = mat(MAT_DIFFUSE, 0, 0, 0, 1);
    struct light_set ls;
    struct err e;
    struct rng r = rng_make(10, RNG_STREAM_TEST, 4, 0);
    double flux = 0, area_x = 0;
    int i, N = 200000, picks[3] = {0, 0, 0};
    scene_init(&s);
    m.emission = v3(2, 2, 2);
    scene_add_material(&s, &m, &e);
    scene_add_vert(&s, v3(0, 0, 0), &e);
    scene_add_vert(&s, v3(1, 0, 0), &e);
    scene_add_vert(&s, v3(0, 1, 0), &e);
    scene_add_tri(&s, 0, 1, 2, 0, &e); /* area 0.5, power 2*0.5*pi = pi */
    scene_add_sphere(&s, v3(5, 0, 0), R(0.5), 0, &e); /* area pi, power 2 pi^2 */
    scene_add_point(&s, v3(0, 0, 5), v3(1, 1, 1), &e); /* power 4 pi */
    TEST_ASSERT(light_build(&s, &ls, &e) == 0 && ls.n == 3, "three lights");
    for (i = 0; i < N; i++) {
        real u[4];
        double ul = rng_uniform_d(&r);
        struct ray ray;
        vec3 f;
        int k;
        for (k = 0; k < 4; k++)
            u[k] = rng_uniform(&r);
        picks[light_pick(&ls, ul)]++;
        if (light_emit(&s, &ls, ul, u, &ray, &f))
            flux += (double)f.x;
        {
            struct light_sample p;
            light_sample_point(&s, &ls, 0, u[0], u[1], &p);
            area_x += (double)p.p.x;
        }
    }
    {
        double tot = MCPM_PI + 2 * MCPM_PI * MCPM_PI + 4 * MCPM_PI;
        TEST_NEAR(ls.total_power, tot, 1e-3, "total power");
        TEST_NEAR(picks[1] / (double)N, 2 * MCPM_PI * MCPM_PI / tot, 0.005, "power-proportional pick");
        /* every photon carries Phi/P(l): the average is the total power */
        TEST_NEAR(flux / N, tot, 0.02 * tot, "mean photon flux = total power");
        TEST_NEAR(area_x / N, 1.0 / 3, 0.005, "uniform triangle point: mean x = 1/3");
    }
    light_free(&ls);
    scene_free(&s);
}

/* Shading normals: photons (BSDF_IMPORTANCE) must scatter with the
 * adjoint of what eye paths (BSDF_RADIANCE) scatter with, in the measure
 * of the geometric surface [Veach 1997, §5.3]: for any two functions W, L
 * of direction,
 *   int W(we) E[weight_R(we -> wl) L(wl)] |we.ng| dwe
 *     = int L(wl) E[weight_I(wl -> we) W(we)] |wl.ng| dwl,
 * the first side what an eye path carries from L to W, the second what a
 * photon carries from L to W.  Both sides by Monte Carlo over uniform
 * directions and one BSDF sample each, 400,000 each; they must agree
 * within 4.5 standard errors of their difference.  Tilted 0 degrees the
 * flat code checks itself; tilted 15 or 30, photons that scatter without
 * the adjoint factor miss by 11 to 87 standard errors
 * (tests/mutants/shading_no_adjoint.patch). */
static double adj_w(vec3 w) { return 1 + 0.9 * (double)v3_dot(w, v3_norm(v3(R(0.6), R(-0.3), R(0.74)))); }
static double adj_l(vec3 w) { return exp(2 * (double)v3_dot(w, v3_norm(v3(R(-0.5), R(0.2), R(0.84))))); }

/* One side: mean and variance of the mean, into out[0], out[1]. */
static void adjoint_side(const struct scene_material *m, struct bsdf_normals n, enum bsdf_mode mode,
                         long N, uint64_t seed, double *out)
{
    struct rng r = rng_make(seed, RNG_STREAM_TEST, 30, (uint64_t)mode);
    double s1 = 0, s2 = 0, x;
    long i;
    for (i = 0; i < N; i++) {
        vec3 w = warp_sphere(rng_uniform(&r), rng_uniform(&r));
        struct bsdf_sample bs;
        real u0 = rng_uniform(&r), u1 = rng_uniform(&r);
        x = 0;
        if (bsdf_sample(m, n, w, u0, u1, 0, mode, &bs)) {
            double wgt = ((double)bs.weight.x + (double)bs.weight.y + (double)bs.weight.z) / 3;
            x = wgt * (double)r_fabs(v3_dot(w, n.ng)) / (double)warp_sphere_pdf() *
                (mode == BSDF_RADIANCE ? adj_w(w) * adj_l(bs.wi) : adj_l(w) * adj_w(bs.wi));
        }
        s1 += x;
        s2 += x * x;
    }
    out[0] = s1 / (double)N;
    out[1] = (s2 / (double)N - out[0] * out[0]) / (double)(N - 1);
}

static void test_shading_adjoint(void)
{
    static const char *const what[] = {"diffuse", "mirror", "glass"};
    struct scene_material ms[3];
    int k, t;
    ms[0] = mat(MAT_DIFFUSE, R(0.8), R(0.8), R(0.8), 1);
    ms[1] = mat(MAT_MIRROR, R(0.9), R(0.9), R(0.9), 1);
    ms[2] = mat(MAT_GLASS, 1, 1, 1, R(1.5));
    for (k = 0; k < 3; k++)
        for (t = 0; t <= 30; t += 15) {
            double th = t * MCPM_PI / 180, eye[2], ph[2], z;
            struct bsdf_normals n = bsdf_flat(v3(0, 0, 1));
            n.ns = v3((real)sin(th), 0, (real)cos(th));
            n.smooth = t > 0;
            adjoint_side(&ms[k], n, BSDF_RADIANCE, 400000, 1, eye);
            adjoint_side(&ms[k], n, BSDF_IMPORTANCE, 400000, 2, ph);
            z = (eye[0] - ph[0]) / sqrt(eye[1] + ph[1]);
            printf("  adjoint, %s, shading normal tilted %d deg: eye %.5f, photons %.5f (z %.2f)\n",
                   what[k], t, eye[0], ph[0], z);
            TEST_ASSERT(fabs(z) < 4.5, "%s tilted %d: eye %.5f, photons %.5f, z %.2f", what[k], t,
                        eye[0], ph[0], z);
        }
}

int main(void)
{
    test_diffuse_sampling();
    test_diffuse_albedo();
    test_fresnel();
    test_glass();
    test_mirror();
    test_lights();
    test_shading_adjoint();
    return TEST_REPORT("bsdf");
}
