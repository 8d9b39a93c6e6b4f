/* test_shot.c -- the photon part's variance split into the photons' own
 * noise and the hitpoints' (bars_photon_shot, bars.h), against closed
 * forms, and --balance auto's use of the split (balance.h).
 *
 * 1. Synthetic passes through the error bars' public calls.  In each of
 *    N passes every pixel's hitpoint has weight w and finds k photons of
 *    flux phi each, k Poisson with mean lambda (n photons emitted, each
 *    within R with a small probability): z = w phi k / A, A = pi R^2.
 *    The hitpoint takes the refracted lobe of a glass surface with
 *    probability 1 - F (weight 1 / (1 - F), what a chosen lobe weighs)
 *    and otherwise sees black (w = 0), so E[w] = 1, E[w^2] = 1 / (1 - F)
 *    and Var(w) = F / (1 - F).  Per pass, Var(z) = (phi / A)^2
 *    (E[w^2] lambda + Var(w) lambda^2): the first term is the photons'
 *    noise (Var(k) = lambda at a fixed hitpoint), the second the
 *    hitpoints'.  The image's L = sum z / N_e has N Var(z) / N_e^2.  Over
 *    64x64 independent pixels, the mean of bars_photon_variance must
 *    match the whole and bars_photon_shot the photons' term, each within
 *    4 standard errors of the pixel mean; with F = 0 (no lobe to choose)
 *    the shot term is the whole, with F = 0.2 and lambda = 20 one fifth
 *    of it (25 against 125).  Without the - Phi^2 / n term of
 *    bars_add_photons the estimate is (Var(k) + E[k]^2 / n) -- checked to
 *    matter only where lambda is a large share of n, as it is here in the
 *    last case (lambda = n / 2, the shot term 1 - 1/2 of Poisson's).
 * 2. The gather's own sums (sppm.c), in a render: a point light under a
 *    half-silvered ceiling (a mirror of reflectance 0.5) lights a blue
 *    floor through it, L S D, the caustic the photons carry; the camera
 *    looks up at the ceiling and sees the floor in it, E S D, hitpoints
 *    of weight 0.5.  The floor's irradiance varies by a few per cent over
 *    the whole view and by far less within a pixel, so the hitpoints add
 *    no noise of their own to speak of: the photon noise is the photon
 *    part's whole variance, sum v_shot / sum v_ph within [0.8, 1.25].  A
 *    gather that left the weight out of the squares (or squared it
 *    once) reads 4 (or 2).
 * 3. The rule: a photon part that is mostly its hitpoints' noise buys no
 *    photons for it.  One decision on equal rays, PT variance 1, photon
 *    variance v and shot term s: photon rays per PT ray wanted
 *    sqrt(s / (1 + v - s)) (balance.h), the scale itself at equal rays;
 *    v = 3, s = 0.2 gives sqrt(0.2 / 3.8) = 0.23, step -4 (2 log2 0.23 =
 *    -4.2), where reading the whole of v as photon noise would give
 *    sqrt(3), step 2, and leaving the hitpoints' noise out of the PT side
 *    sqrt(0.2), step -2. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "balance.h"
#include "bars.h"
#include "parse.h"
#include "render.h"
#include "rng.h"
#include "test.h"

#define SIDE 64
#define NP (SIDE * SIDE)
#define PASSES 24

/* Poisson(lambda) by inversion of its distribution (lambda small). */
static int poisson(struct rng *r, double lambda)
{
    double u = rng_uniform_d(r), p = exp(-lambda), c = p;
    int k = 0;
    while (u > c && k < 1000) {
        k++;
        p *= lambda / k;
        c += p;
    }
    return k;
}

/* Binomial(n, q) as n Bernoulli trials (n small). */
static int binomial(struct rng *r, int n, double q)
{
    int i, k = 0;
    for (i = 0; i < n; i++)
        k += rng_uniform_d(r) < q;
    return k;
}

/* Mean over the pixels of channel 0 of f, with its standard error. */
struct moments {
    double s, s2;
};

static void add(struct moments *m, double x)
{
    m->s += x;
    m->s2 += x * x;
}

static double mean_se(const struct moments *m, double *se)
{
    double mu = m->s / NP, var = (m->s2 - m->s * mu) / (NP - 1);
    *se = sqrt(var / NP);
    return mu;
}

/* One synthetic render: N passes of n photons emitted; k photons found,
 * Poisson(lambda) or, with n <= 64, Binomial(n, lambda / n). */
static void synthetic(const char *name, double F, double lambda, int n)
{
    static struct sppm_pixel px[NP];
    struct bars b;
    struct sppm_state st;
    struct err e;
    struct moments tot = {0, 0}, shot = {0, 0};
    const double phi = 3, R2 = 0.5, A = MCPM_PI * R2, Ne = (double)PASSES * n;
    double q = n <= 64 ? lambda / n : 0;
    double varz_shot = (phi / A) * (phi / A) * lambda * (n <= 64 ? 1 - q : 1) / (1 - F);
    double varz_eye = (phi / A) * (phi / A) * lambda * lambda * F / (1 - F);
    double want_tot = PASSES * (varz_shot + varz_eye) / (Ne * Ne);
    double want_shot = PASSES * varz_shot / (Ne * Ne), mt, ms, set, ses;
    size_t p;
    int i, c;
    memset(px, 0, sizeof px);
    memset(&st, 0, sizeof st);
    st.w = st.h = SIDE;
    st.px = px;
    if (bars_init(&b, NP, 1, &e)) {
        TEST_ASSERT(0, "%s: set up: %s", name, e.msg);
        return;
    }
    for (i = 0; i < PASSES; i++) {
        bars_photon_pass(&b, i, n);
        for (p = 0; p < NP; p++) {
            struct rng r = rng_make(17, RNG_STREAM_EYE, (uint64_t)i, (uint64_t)p);
            double w = rng_uniform_d(&r) < F ? 0 : 1 / (1 - F), ph[3], ph2[3];
            int k = n <= 64 ? binomial(&r, n, q) : poisson(&r, lambda);
            for (c = 0; c < 3; c++) {
                ph[c] = w * phi * k;
                ph2[c] = w * w * phi * phi * k;
            }
            bars_add_photons(&b, p, ph, ph2, n, R2);
            sppm_update_global(&px[p], k, ph, R2);
        }
        st.emitted += n;
    }
    for (p = 0; p < NP; p++) {
        double v[3], s[3];
        bars_photon_variance(&b, &st, p, v);
        bars_photon_shot(&b, &st, p, s);
        add(&tot, v[0]);
        add(&shot, s[0]);
    }
    mt = mean_se(&tot, &set);
    ms = mean_se(&shot, &ses);
    printf("# %s: photon variance %.5g (closed form %.5g, se %.2g), shot %.5g (%.5g, se %.2g)\n",
           name, mt, want_tot, set, ms, want_shot, ses);
    TEST_ASSERT(fabs(mt - want_tot) < 4 * set, "%s: bars_photon_variance %g, closed form %g, se %g",
                name, mt, want_tot, set);
    TEST_ASSERT(fabs(ms - want_shot) < 4 * ses, "%s: bars_photon_shot %g, closed form %g, se %g",
                name, ms, want_shot, ses);
    bars_free(&b);
}

/* Part 2's scene: floor y = 0, the ceiling mirror y = 2 facing down, the
 * light at y = 1 (its image in the ceiling at y = 3), the camera below
 * the ceiling looking up. */
static const char *const ceiling =
    "size 32 32\ncamera 0.3 0.4 0.2 0.3 2 0.2 0 0 1 40\n"
    "material blue diffuse 0.2 0.4 0.8\nmaterial half mirror 0.5 0.5 0.5\n"
    "v -6 0 -6\nv -6 0 6\nv 6 0 6\nv 6 0 -6\nv -6 2 -6\nv 6 2 -6\nv 6 2 6\nv -6 2 6\n"
    "use blue\nf 1 2 3 4\nuse half\nf 5 6 7 8\npointlight 0 1 0 40 40 40\n";

static void gathered(void)
{
    struct scene sc;
    struct render r;
    struct render_opts o;
    struct err e;
    double vpt, vph, vsh, q;
    int i;
    render_opts_default(&o);
    o.variance = 1;
    o.threads = 2;
    o.photons_deposit = 20000;
    o.photons_emit = 40000;
    scene_init(&sc);
    if (parse_scene_string(ceiling, "ceiling", &sc, &e) || render_init(&r, &sc, &o, &e)) {
        TEST_ASSERT(0, "ceiling: %s", e.msg);
        scene_free(&sc);
        return;
    }
    for (i = 0; i < 24; i++)
        if (render_iterate(&r, &e))
            break;
    TEST_ASSERT(i == 24 && r.an.run_photons, "ceiling: 24 iterations with photons (%s)",
                i == 24 ? "no photons" : e.msg);
    bars_parts(&r.bars, r.sum, r.counters.iterations, r.counters.samples, &r.ppm, &vpt, &vph, &vsh);
    q = vph > 0 ? vsh / vph : 0;
    printf("# ceiling: photon part %.4g, its photon noise %.4g (%.3f), PT part %.4g, %.0f photons found\n",
           vph, vsh, q, vpt, (double)r.counters.gather.photons_found);
    TEST_ASSERT(q > 0.8 && q < 1.25, "ceiling: photon noise %.3f of the photon part's variance, "
                "want 0.8 .. 1.25 (the hitpoints add none)", q);
    render_free(&r);
    scene_free(&sc);
}

/* One decision at 8 iterations on equal rays, PT variance 1. */
static int decide(double vph, double vshot)
{
    struct balance b;
    struct balance_evidence ev;
    memset(&ev, 0, sizeof ev);
    ev.iterations = 8;
    ev.v_pt = 1;
    ev.v_ph = vph;
    ev.v_shot = vshot;
    ev.rays_pt = ev.rays_ph = 100;
    balance_init(&b, 1, 1000, 8000, 2);
    balance_decide(&b, &ev);
    TEST_ASSERT(b.spp == 2, "v_ph %g, shot %g: spp %d moved inside the floors", vph, vshot, b.spp);
    return b.step;
}

static void rule(void)
{
    int s = decide(3, 0.2);
    TEST_ASSERT(s == -4, "v_ph 3 of which 0.2 photon noise: step %d, want -4 (2 if all of it "
                "counted as photon noise, -2 without the hitpoints' noise on the PT side)", s);
    s = decide(3, 3);
    TEST_ASSERT(s == 2, "all photon noise: step %d, want 2 (scale sqrt(3))", s);
    s = decide(3, 5);
    TEST_ASSERT(s == 2, "a shot term above v_ph counts as v_ph: step %d, want 2", s);
}

int main(void)
{
    synthetic("no lobe to choose (F 0)", 0, 20, 100000);
    synthetic("glass lobe (F 0.2)", 0.2, 20, 100000);
    synthetic("few photons (lambda 16 of n 32, F 0.2)", 0.2, 16, 32);
    gathered();
    rule();
    return TEST_REPORT("test_shot");
}
