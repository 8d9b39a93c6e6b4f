/* test_edge.c -- the edge bias of density estimation exists, is the
 * geometric one, and shrinks as the gather radius shrinks (docs/edge-bias.md).
 *
 * The scene is a white furnace made of corners: a closed cube [-1,1]^3
 * whose six inward faces all have albedo a = 0.5 and emission Le = 1.  In
 * equilibrium the radiance is Le / (1 - a) = 2 everywhere, so SPPM's photon
 * part (image - Le; the PT part E S* L is Le exactly) must be 1 on every
 * pixel, right up to the edges [Pharr et al. 2016, white furnace].  The
 * camera looks straight at the back wall, which exactly fills the 16 x 16
 * image: a pixel is p = 2/16 wide on the wall, and the outermost ring of
 * pixels touches the four concave edges.
 *
 * Why the edge pixels are dark: the gather counts photons within R of the
 * hitpoint whose surface normal agrees with the hitpoint's (src/sppm.c
 * visit()), so photons on the perpendicular walls are rejected and the disk
 * of radius R is cut by the edge, while the estimate still divides by
 * pi R^2.  For uniform irradiance a hitpoint at distance d < R from the edge
 * reads (1 - f(d/R)) of the truth, with f(u) = (acos u - u sqrt(1-u^2))/pi
 * the fraction of a disk beyond a chord at distance u R from its centre.
 * The photon estimate after i iterations is sum_k Phi_k / (N_e pi R_k^2),
 * the average of the per-iteration estimates made with the radii R_k
 * (Eq. 5 telescopes), so the expected deficit of a pixel whose hitpoints
 * fall uniformly in [j p, (j+1) p] from the edge is
 *     mean_k  (R_k/p) [F((j+1) p/R_k) - F(j p/R_k)],   F(u) = int_0^u f,
 * computed here from each pixel's own R_k.  Eq. 1/2 shrink R roughly like
 * i^((alpha-1)/2) [Knaus & Zwicker 2011], so the deficit must fall.
 *
 * Measured noise (this exact setup, seeds 1-10): the ring-0 deficit
 * relative to the interior is 0.333 (sd 0.008) after 4 iterations and 0.255
 * (sd 0.006) after 64, their difference 0.079 (sd 0.009), against the
 * predicted 0.333 and 0.254; the interior photon part is 1.002 (sd 0.009)
 * and 1.000 (sd 0.002); R(64)/R(4) is 0.668 (sd 0.0004) against the
 * asymptotic 0.660.  With alpha = 1 (no radius reduction) the deficit stays
 * at 0.362 and the "shrinks" check fails.  Each tolerance is about 4 sd. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "render.h"
#include "test.h"

#define EDGE_N 16      /* image edge in pixels; the back wall fills it */
#define EDGE_MARGIN 3  /* pixels kept clear of a second edge (R_0 < 2.4 p) */
#define EDGE_EARLY 4   /* iteration counts compared */
#define EDGE_LATE 64

/* tan(fov/2) = 1 / 1.9: the back wall (z = 1, 2 wide) seen from z = -0.9. */
static const char *edge_text =
    "size 16 16\n"
    "camera 0 0 -0.9  0 0 1  0 1 0  55.5170812\n"
    "material wall diffuse 0.5 0.5 0.5 emit 1 1 1\n"
    "v -1 -1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 -1 -1\n"
    "v -1 1 -1\nv -1 1 1\nv 1 1 1\nv 1 1 -1\n"
    "use wall\n"
    "f 1 2 3 4\nf 5 8 7 6\nf 2 6 7 3\nf 4 3 7 8\nf 1 5 6 2\nf 1 4 8 5\n";

/* int_0^u f(t) dt for the disk-segment fraction f; 2/(3 pi) for u >= 1. */
static double segment_integral(double u)
{
    double s;
    if (u >= 1)
        u = 1;
    s = sqrt(1 - u * u);
    return (u * acos(u) - s + 1 + (s * s * s - 1) / 3) / MCPM_PI;
}

/* Expected deficit of a pixel in ring j (its hitpoints uniform in
 * [j, j+1) pixels from the edge) gathered with radius r pixels. */
static double ring_deficit(int j, double r)
{
    return r * (segment_integral((j + 1) / r) - segment_integral(j / r));
}

/* Distance in pixels to the nearest image (= wall) border along x and y. */
static int border_dist(int c)
{
    return c < EDGE_N - 1 - c ? c : EDGE_N - 1 - c;
}

/* What one checkpoint measures. */
struct edge_obs {
    double interior;  /* mean photon part over pixels >= MARGIN from every edge */
    double deficit;   /* 1 - ring-0 mean / interior mean */
    double predicted; /* the geometric deficit of ring 0 from the radii used */
    double radius;    /* mean R over the interior, in pixels */
};

static void observe(const struct render *r, const double *pred_sum, int iters,
                    struct edge_obs *ob)
{
    double p = 2.0 / EDGE_N, ring = 0, in = 0, pr = 0, rad = 0;
    int x, y, nring = 0, nin = 0;
    for (y = 0; y < EDGE_N; y++)
        for (x = 0; x < EDGE_N; x++) {
            int i = y * EDGE_N + x, dx = border_dist(x), dy = border_dist(y);
            double v = (double)r->image.rgb[3 * i] - 1.0; /* minus the PT part Le */
            if (dx >= EDGE_MARGIN && dy >= EDGE_MARGIN) {
                in += v;
                rad += sqrt(r->ppm.px[i].R2) / p;
                nin++;
            } else if ((dx == 0 || dy == 0) && (dx >= EDGE_MARGIN || dy >= EDGE_MARGIN)) {
                ring += v;
                pr += pred_sum[i] / iters;
                nring++;
            }
        }
    ob->interior = in / nin;
    ob->deficit = 1 - (ring / nring) / ob->interior;
    ob->predicted = pr / nring;
    ob->radius = rad / nin;
}

/* Add each ring-0 pixel's expected deficit for the radius R_k it was
 * gathered with this iteration.  Before iteration k >= 2 the state holds
 * R_k; iteration 1 sets R_1 and then applies Eq. 2 with N = 0, i.e.
 * R^2 *= alpha, so R_1^2 = R2 / alpha afterwards. */
static void add_prediction(const struct render *r, const double *r2_before, int first,
                           double *pred_sum)
{
    double p = 2.0 / EDGE_N;
    int i;
    for (i = 0; i < EDGE_N * EDGE_N; i++) {
        int dx = border_dist(i % EDGE_N), dy = border_dist(i / EDGE_N);
        double r2 = first ? r->ppm.px[i].R2 / r->opt.alpha : r2_before[i];
        pred_sum[i] += ring_deficit(dx < dy ? dx : dy, sqrt(r2) / p);
    }
}

static int edge_render(const struct render_opts *o, struct edge_obs *early,
                       struct edge_obs *late)
{
    struct scene s;
    struct render r;
    struct err e;
    double pred_sum[EDGE_N * EDGE_N], r2[EDGE_N * EDGE_N];
    int it, i, rc = 0;
    scene_init(&s);
    err_clear(&e);
    if (parse_scene_string(edge_text, "edge.scene", &s, &e) || render_init(&r, &s, o, &e)) {
        printf("edge scene: %s\n", e.msg);
        scene_free(&s);
        return -1;
    }
    memset(pred_sum, 0, sizeof pred_sum);
    for (it = 1; it <= EDGE_LATE && rc == 0; it++) {
        for (i = 0; i < EDGE_N * EDGE_N; i++)
            r2[i] = r.ppm.px[i].R2;
        rc = render_iterate(&r, &e);
        add_prediction(&r, r2, it == 1, pred_sum);
        if (it == EDGE_EARLY)
            observe(&r, pred_sum, it, early);
    }
    if (rc == 0)
        observe(&r, pred_sum, EDGE_LATE, late);
    else
        printf("render_iterate: %s\n", e.msg);
    render_free(&r);
    scene_free(&s);
    return rc;
}

static void test_edge_bias_shrinks(void)
{
    struct render_opts o;
    struct edge_obs a, b;
    double kz;
    render_opts_default(&o);
    o.algo = RENDER_SPPM;
    o.threads = 2;
    /* one photon round (32 x 1024 photons, ~2 deposits each) costs the same
     * for any budget up to ~65,000 deposits */
    o.photons_deposit = 60000;
    o.photons_emit = 480000;
    if (edge_render(&o, &a, &b)) {
        TEST_ASSERT(0, "edge furnace renders");
        return;
    }
    /* the interior is unbiased: the deficit is an edge effect */
    TEST_NEAR(a.interior, 1.0, 0.035, "furnace interior photon part after 4 iterations");
    TEST_NEAR(b.interior, 1.0, 0.008, "furnace interior photon part after 64 iterations");
    /* the bias exists and is the cut-disk geometry, at both counts */
    TEST_ASSERT(a.deficit > 0.25 && b.deficit > 0.15,
                "edge pixels are dark: deficits %.4f (4 it), %.4f (64 it)", a.deficit, b.deficit);
    TEST_NEAR(a.deficit, a.predicted, 0.03, "edge deficit after 4 iterations == cut-disk fraction");
    TEST_NEAR(b.deficit, b.predicted, 0.02, "edge deficit after 64 iterations == cut-disk fraction");
    /* ... and it shrinks: expected drop 0.08, noise of the drop sd 0.009 */
    TEST_ASSERT(a.deficit - b.deficit > 0.04,
                "edge deficit shrinks with iterations: %.4f (4 it) -> %.4f (64 it)", a.deficit,
                b.deficit);
    /* the radius follows Eq. 1/2's asymptotic law R ~ i^((alpha-1)/2)
     * [Knaus & Zwicker 2011]: measured 0.668 against 0.660 (the law is
     * reached from above; alpha^2 in Eq. 1/2 gives 0.50) */
    kz = pow((double)EDGE_LATE / EDGE_EARLY, (o.alpha - 1) / 2);
    TEST_NEAR(b.radius / a.radius, kz, 0.05 * kz, "R(64)/R(4) == (64/4)^((alpha-1)/2)");
}

int main(void)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    if (q && strcmp(q, "1") == 0) { /* the sanitizer build: a statistical render */
        printf("test_edge: MCPM_TEST_QUICK=1, skipped\n");
        return TEST_REPORT("test_edge");
    }
    test_edge_bias_shrinks();
    return TEST_REPORT("test_edge");
}
