/* test_sppm.c -- the progressive statistics of paper Eq. 1, 2, 4, 5 and the
 * gather, on synthetic photons of known density.
 *
 * Oracle: photons spread uniformly over a unit square with total flux P
 * give irradiance E = P / area everywhere inside; at a diffuse hitpoint of
 * albedo rho the reflected radiance is rho E / pi.  The progressive
 * estimate tau / (N_e pi R^2) must converge to it while R shrinks as Eq. 2
 * says. */
#include <stdlib.h>
#include <string.h>

#include "sppm.h"
#include "rng.h"
#include "test.h"

/* Eq. 1, 2, 5 by hand for two iterations. */
static void test_equations(void)
{
    struct sppm_pixel px;
    double phi[3] = {3, 6, 9}, alpha = 0.7, r2;
    memset(&px, 0, sizeof px);
    px.R2 = 4;
    sppm_update(&px, 10, phi, alpha);
    /* N1 = 0 + 0.7*10 = 7; R1^2 = 4 * 7/10 = 2.8; tau1 = (0+3)*0.7 */
    TEST_NEAR(px.N, 7, 1e-12, "Eq. 1");
    TEST_NEAR(px.R2, 2.8, 1e-12, "Eq. 2");
    TEST_NEAR(px.tau[0], 2.1, 1e-12, "Eq. 5");
    sppm_update(&px, 5, phi, alpha);
    /* N2 = 7 + 3.5 = 10.5; ratio = 10.5/12; R2^2 = 2.8*0.875; tau2 = (2.1+3)*0.875 */
    r2 = 2.8 * 10.5 / 12;
    TEST_NEAR(px.N, 10.5, 1e-12, "Eq. 1 again");
    TEST_NEAR(px.R2, r2, 1e-12, "Eq. 2 again");
    TEST_NEAR(px.tau[2], (6.3 + 9) * 10.5 / 12, 1e-12, "Eq. 5 again (blue)");
    /* no photon: R and N stay */
    sppm_update(&px, 0, phi, alpha);
    TEST_NEAR(px.R2, r2, 0, "M = 0 keeps R");
    {
        double out[3];
        sppm_radiance(&px, 100, out);
        TEST_NEAR(out[1], px.tau[1] / (100 * MCPM_PI * px.R2), 1e-15, "radiance formula");
    }
}

/* The gather of one pixel over pm, with initial radius k footprints at
 * the mean distance in dist (radius.h). */
static struct sppm_pass gather_pass(const struct scene *s, const struct pt_hitpoint *hp,
                                   const double *dist, const struct radius_rule *rr,
                                   const struct photon_map *pm, struct sppm_state *st,
                                   struct sppm_counters *cnt)
{
    struct sppm_pass gp;
    memset(&gp, 0, sizeof gp);
    gp.scene = s;
    gp.hit = hp;
    gp.r0_dist = dist;
    gp.radius = rr;
    gp.pm = pm;
    gp.alpha = 0.7;
    gp.tile = 16;
    gp.sppm = st;
    gp.counters = cnt;
    return gp;
}

/* Gather over many iterations of fresh uniform photons. */
static void test_convergence(void)
{
    struct scene s;
    struct scene_material m;
    struct err e;
    struct camera cam;
    struct scene_camera sc;
    struct pt_hitpoint hp;
    struct photon_map pm;
    struct radius_rule rr;
    struct sppm_pass gp;
    struct sppm_state st;
    struct sppm_counters cnt[2];
    struct sched *pool;
    double dist[2] = {1, 1}, rho = 0.5, P = 1000, expect, got[3], r2_first = 0;
    int it, i, n = 4000, iters = 400;
    scene_init(&s);
    memset(&m, 0, sizeof m);
    m.kind = MAT_DIFFUSE;
    m.color = v3((real)rho, (real)rho, (real)rho);
    scene_add_material(&s, &m, &e);
    sc.eye = v3(0, 0, 1);
    sc.look = v3(0, 0, 0);
    sc.up = v3(0, 1, 0);
    sc.fov_deg = 40;
    camera_init(&cam, &sc, 1, 1);
    hp.p = v3(R(0.5), R(0.5), 0);
    hp.n = v3(0, 0, 1);
    hp.ns = hp.n; /* flat */
    hp.wo = v3(0, 0, 1);
    hp.weight = v3(1, 1, 1);
    hp.mat = 0;
    hp.valid = 1;
    photon_map_init(&pm);
    pm.ph = malloc((size_t)n * sizeof *pm.ph);
    pm.cap = pm.n = n;
    memset(cnt, 0, sizeof cnt);
    TEST_ASSERT(sched_create(&pool, 2, &e) == 0, "pool");
    /* a big initial radius (0.3 of the square): the bias of a large kernel is
     * zero here because the density is uniform */
    radius_init(&rr, &s, &cam, 0.3 / (double)camera_footprint(&cam, 1));
    rr.r_max = 10;
    sppm_init(&st, 1, 1, &e);
    gp = gather_pass(&s, &hp, dist, &rr, &pm, &st, cnt);
    for (it = 0; it < iters; it++) {
        struct rng r = rng_make(11, RNG_STREAM_TEST, (uint64_t)it, 0);
        for (i = 0; i < n; i++) {
            struct photon *p = &pm.ph[i];
            p->pos = v3(rng_uniform(&r), rng_uniform(&r), 0);
            p->wi = v3_norm(v3(rng_uniform(&r) - R(0.5), rng_uniform(&r) - R(0.5), 1));
            p->n = v3(0, 0, 1);
            p->flux = v3((real)P, (real)P, (real)P); /* unnormalised: / N_e later */
            /* every 4th photon arrived from below: it must not count */
            if (i % 4 == 3)
                p->n = v3(0, 0, -1);
        }
        pm.emitted = n;
        TEST_ASSERT(sppm_run(&gp, pool, &e) == 0, "gather: %s", e.msg);
        if (it == 0)
            r2_first = st.px[0].R2;
    }
    sppm_radiance(&st.px[0], st.emitted, got);
    /* 3/4 of the photons arrive on the front: E = 0.75 P (unit square) */
    expect = rho / MCPM_PI * 0.75 * P;
    TEST_NEAR(got[0], expect, 0.03 * expect, "progressive estimate -> rho E / pi");
    TEST_ASSERT(st.px[0].R2 < 0.2 * r2_first, "radius shrinks (R2 %g from %g)", st.px[0].R2,
                r2_first);
    /* N_e is set by this test (pm.emitted), so it is not checked here: the
     * photon pass's count meets the solid angle of a floor in
     * tests/oracle/test_estimators.c (test_emitted_count). */
    sched_destroy(pool);
    free(pm.ph);
    sppm_free(&st);
    scene_free(&s);
}

/* The counting rule of M (Eq. 1, 2) [docs/paper-to-code.md]: a photon
 * within R on the hitpoint's side of the surface counts in M whether or not
 * f_r is zero for its direction (one arriving from below the hitpoint's
 * tangent plane on a curved surface adds 0 to Phi but is part of the photon
 * density the radius reduction is derived from); a photon that arrived on
 * the other side (flipped normals disagree) does not count at all. */
static void test_counting_rule(void)
{
    struct scene s;
    struct scene_material m;
    struct err e;
    struct camera cam;
    struct scene_camera sc;
    struct pt_hitpoint hp;
    struct photon_map pm;
    struct radius_rule rr;
    struct sppm_pass gp;
    struct sppm_state st;
    struct sppm_counters cnt[1];
    struct sched *pool;
    double dist[2] = {1, 1}, want;
    int i;
    scene_init(&s);
    memset(&m, 0, sizeof m);
    m.kind = MAT_DIFFUSE;
    m.color = v3(R(0.5), R(0.5), R(0.5));
    scene_add_material(&s, &m, &e);
    sc.eye = v3(0, 0, 1);
    sc.look = v3(0, 0, 0);
    sc.up = v3(0, 1, 0);
    sc.fov_deg = 40;
    camera_init(&cam, &sc, 1, 1);
    hp.p = v3(0, 0, 0);
    hp.n = v3(0, 0, 1);
    hp.ns = hp.n; /* flat */
    hp.wo = v3(0, 0, 1);
    hp.weight = v3(1, 1, 1);
    hp.mat = 0;
    hp.valid = 1;
    photon_map_init(&pm);
    pm.ph = calloc(6, sizeof *pm.ph);
    pm.cap = pm.n = 6;
    pm.emitted = 100;
    for (i = 0; i < 6; i++) {
        struct photon *p = &pm.ph[i];
        p->pos = v3(R(0.01) * (real)i, 0, 0);
        p->n = v3(0, 0, 1);
        p->flux = v3(1, 1, 1);
        /* 0-2 from above; 3-4 on the front, but from below the tangent
         * plane (f_r = 0); 5 arrived on the back */
        p->wi = i < 3 ? v3_norm(v3(R(0.3), 0, 1)) : v3_norm(v3(1, 0, R(-0.2)));
        if (i == 5)
            p->n = v3(0, 0, -1);
    }
    memset(cnt, 0, sizeof cnt);
    TEST_ASSERT(sched_create(&pool, 1, &e) == 0, "pool");
    radius_init(&rr, &s, &cam, 1);
    sppm_init(&st, 1, 1, &e);
    st.px[0].R2 = 1;
    gp = gather_pass(&s, &hp, dist, &rr, &pm, &st, cnt);
    TEST_ASSERT(sppm_run(&gp, pool, &e) == 0, "gather: %s", e.msg);
    TEST_ASSERT(cnt[0].photons_found == 5, "M = %llu, want 5 (f_r = 0 counts, the back does not)",
                (unsigned long long)cnt[0].photons_found);
    /* Eq. 1: N = alpha M = 3.5; Eq. 5: tau = 3 (0.5/pi) (3.5/5) */
    want = 3 * 0.5 / MCPM_PI * 3.5 / 5;
    TEST_NEAR(st.px[0].N, 3.5, 1e-9, "N after one gather");
    TEST_NEAR(st.px[0].tau[0], want, 1e-6 * want, "tau from the three photons with f_r > 0");
    sched_destroy(pool);
    free(pm.ph);
    sppm_free(&st);
    scene_free(&s);
}

/* The global schedule [Knaus & Zwicker 2011]: R_i^2 / R_0^2 =
 * prod_{k=1}^{i-1} (k + alpha) / (k + 1), written out for the first passes
 * and against its product form (Gamma(i + alpha) / (Gamma(1 + alpha) i!)),
 * which falls like i^(alpha - 1); and the pixel update keeps
 * sum Phi_i / R_i^2 with R^2 = 1. */
static void test_global(void)
{
    double a = 0.7, phi[3] = {2, 4, 6};
    struct sppm_pixel px = {0, 0, {0, 0, 0}};
    double L[3];
    int i;
    TEST_NEAR(sppm_global_shrink(0, a), 1.0, 0, "pass 1: R_0");
    TEST_NEAR(sppm_global_shrink(1, a), (1 + a) / 2, 1e-15, "pass 2");
    TEST_NEAR(sppm_global_shrink(2, a), (1 + a) * (2 + a) / 6, 1e-15, "pass 3");
    for (i = 10; i <= 1000; i *= 10) { /* lgamma form: Gamma(i+a) / (Gamma(1+a) Gamma(i+1)) */
        double want = exp(lgamma(i + a) - lgamma(1 + a) - lgamma(i + 1.0));
        /* lgamma near 6e3 carries ~1e-12 of absolute error: 1e-10 */
        TEST_NEAR(sppm_global_shrink(i - 1, a) / want, 1.0, 1e-10, "product = Gamma form");
    }
    sppm_update_global(&px, 3, phi, 0.5);
    sppm_update_global(&px, 1, phi, 0.25);
    TEST_NEAR(px.R2, 1.0, 0, "R^2 stays 1");
    TEST_NEAR(px.tau[1], 4 / 0.5 + 4 / 0.25, 1e-12, "tau = sum Phi_i / R_i^2");
    TEST_NEAR(px.N, 4, 0, "N counts the photons");
    sppm_radiance(&px, 100, L);
    TEST_NEAR(L[2], (6 / 0.5 + 6 / 0.25) / (100 * MCPM_PI), 1e-12, "L_c = tau / (N_e pi)");
}

int main(void)
{
    test_global();
    test_equations();
    test_convergence();
    test_counting_rule();
    return TEST_REPORT("sppm");
}
