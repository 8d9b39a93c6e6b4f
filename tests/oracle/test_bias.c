/* test_bias.c -- the biases an expert reviewer found, each as a
 * scene whose right answer is known without mcpm:
 *   - the SPPM hitpoint covers the whole pixel for every --spp (a pixel
 *     half covered by a lit wall has a hitpoint on the wall in half of the
 *     iterations, and SPPM agrees with PT there);
 *   - secondary rays never re-hit their own surface, wherever the surface
 *     sits and however big or small it is (translated and scaled copies of
 *     one tilted scene render alike; a ground sphere of radius 1e4 looks
 *     like the plane it approximates);
 *   - the MIS power heuristic cannot overflow;
 *   - lights are chosen with a full-precision uniform (an emitter of 2^20
 *     triangles whose small faces a 24-bit uniform can never pick);
 *   - degenerate inputs (an emitter coplanar with a wall, a camera on a
 *     glass surface) are resolved or bounded.
 * Tolerances are stated with the noise they sit above. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "camera.h"
#include "parse.h"
#include "photon.h"
#include "render.h"
#include "rng.h"
#include "test.h"

/* MCPM_TEST_QUICK=1 (the sanitizer build): a tenth of the rays. */
static long quick_div(void)
{
    const char *q = getenv("MCPM_TEST_QUICK");
    return q && strcmp(q, "1") == 0 ? 10 : 1;
}

static int load_text(struct scene *s, const char *text)
{
    struct err e;
    if (parse_scene_string(text, "bias.scene", s, &e)) {
        printf("parse: %s:%d: %s\n", e.file, e.line, e.msg);
        return -1;
    }
    return 0;
}

/* Render `iters` iterations of scene text; mean of the image over the
 * rectangle [x0,x1) x [y0,y1) (channel average) into *mean, stats into
 * *st.  Returns 0 on success. */
static int render_mean(const char *text, const struct render_opts *o, int iters, int x0, int y0,
                       int x1, int y1, double *mean, struct stats_counters *st)
{
    struct scene s;
    struct render r;
    struct err e;
    int i, x, y, rc = 0;
    double acc = 0;
    if (load_text(&s, text)) {
        scene_free(&s);
        return -1;
    }
    err_clear(&e);
    if (render_init(&r, &s, o, &e)) {
        printf("render_init: %s\n", e.msg);
        rc = -1;
    }
    for (i = 0; rc == 0 && i < iters; i++)
        rc = render_iterate(&r, &e);
    if (rc == 0) {
        if (x1 <= 0) {
            x0 = y0 = 0;
            x1 = r.w;
            y1 = r.h;
        }
        for (y = y0; y < y1; y++)
            for (x = x0; x < x1; x++) {
                const float *p = &r.image.rgb[3 * ((size_t)y * (size_t)r.w + (size_t)x)];
                acc += ((double)p[0] + (double)p[1] + (double)p[2]) / 3;
            }
        *mean = acc / ((double)(x1 - x0) * (double)(y1 - y0));
        if (st)
            *st = r.counters;
    }
    render_free(&r);
    scene_free(&s);
    return rc;
}

/* ---- the hitpoint covers the whole pixel ------------------------------ */

/* One pixel; a lit diffuse wall covers exactly its left half (edge x = 0
 * through the pixel centre) or its upper half (edge y = 0); a big one-sided
 * emitter behind the camera lights it. */
static const char *half_pixel_text[3] = {
    "size 1 1\n"
    "camera 0 0 0  0 0 1  0 1 0  10\n"
    "material w diffuse 0.8 0.8 0.8\n"
    "material l emissive 1 1 1\n"
    "use w\nv -10 -10 5\nv 0 -10 5\nv 0 10 5\nv -10 10 5\nf 1 4 3 2\n"
    "use l\nv -20 -20 -1\nv 20 -20 -1\nv 20 20 -1\nv -20 20 -1\nf 5 6 7 8\n",
    "size 1 1\n"
    "camera 0 0 0  0 0 1  0 1 0  10\n"
    "material w diffuse 0.8 0.8 0.8\n"
    "material l emissive 1 1 1\n"
    "use w\nv -10 0 5\nv 10 0 5\nv 10 10 5\nv -10 10 5\nf 1 4 3 2\n"
    "use l\nv -20 -20 -1\nv 20 -20 -1\nv 20 20 -1\nv -20 20 -1\nf 5 6 7 8\n",
    /* the outer quarter: x < -5 tan(5 deg) / 2, the pixel's left quarter */
    "size 1 1\n"
    "camera 0 0 0  0 0 1  0 1 0  10\n"
    "material w diffuse 0.8 0.8 0.8\n"
    "material l emissive 1 1 1\n"
    "use w\nv -10 -10 5\nv -0.2187217 -10 5\nv -0.2187217 10 5\nv -10 10 5\nf 1 4 3 2\n"
    "use l\nv -20 -20 -1\nv 20 -20 -1\nv 20 20 -1\nv -20 20 -1\nf 5 6 7 8\n"};

/* The hitpoint lands on the wall with probability 1/2 per iteration: 128 of
 * 256, sigma 8, so [96, 160] is 4 sigma (a quarter wall: 64, sigma 6.9,
 * [36, 92]).  The bug (hitpoint from sample 0 only, whose sub-pixel
 * position with --spp 2 or 4 stays in one half of the pixel) put it there
 * in all or none of the iterations; choosing sample iteration % spp instead
 * passes the half walls but gives 0 or 128 on the quarter. */
static void test_half_pixel(void)
{
    int spp, seed, which;
    struct render_opts o;
    struct stats_counters st;
    for (which = 0; which < 3; which++)
        for (spp = 1; spp <= 4; spp++)
            for (seed = 1; seed <= 6; seed++) {
                double m = 0;
                render_opts_default(&o);
                o.algo = RENDER_SPPM;
                o.spp = spp;
                o.seed = (uint64_t)seed;
                o.photons_deposit = 200;
                o.photons_emit = 800;
                if (render_mean(half_pixel_text[which], &o, 256, 0, 0, 0, 0, &m, &st)) {
                    TEST_ASSERT(0, "render spp %d seed %d", spp, seed);
                    continue;
                }
                TEST_ASSERT(which == 2 ? st.gather.hitpoints >= 36 && st.gather.hitpoints <= 92
                                       : st.gather.hitpoints >= 96 && st.gather.hitpoints <= 160,
                            "%s wall, spp %d seed %d: %llu of 256 hitpoints on the wall",
                            which == 0 ? "left-half" : which == 1 ? "upper-half" : "quarter", spp,
                            seed, (unsigned long long)st.gather.hitpoints);
            }
}

/* ---- secondary rays never re-hit their own surface ------------------- */

static vec3 unit_dir(struct rng *g)
{
    real z = 1 - 2 * rng_uniform(g), phi = 2 * R_PI * rng_uniform(g);
    real q = r_sqrt(r_fmax(0, 1 - z * z));
    return v3(q * r_cos(phi), q * r_sin(phi), z);
}

/* Cosine-distributed direction around unit n (a diffuse bounce). */
static vec3 cos_dir(struct rng *g, vec3 n)
{
    real u = rng_uniform(g), phi = 2 * R_PI * rng_uniform(g), q = r_sqrt(u);
    return v3_from_local(n, v3(q * r_cos(phi), q * r_sin(phi), r_sqrt(r_fmax(0, 1 - u))));
}

/* Aim n rays from around `eye` (radius eye_r) at points around `aim`
 * (radius aim_r); from every hit leave by a diffuse bounce to the side the
 * ray came from, and (triangles only: a thin sheet) through the surface,
 * the way pt.c and photon.c leave a vertex.  Returns the number of leaving
 * rays that hit the primitive they left; *nleft counts the leaving rays. */
static long self_hits(const struct scene *s, long n, vec3 eye, real eye_r, vec3 aim, real aim_r,
                      long *nleft)
{
    struct bvh *b = NULL;
    struct err e;
    long i, bad = 0;
    *nleft = 0;
    if (bvh_build(s, &b, &e))
        return -1;
    for (i = 0; i < n; i++) {
        struct rng g = rng_make(7, RNG_STREAM_TEST, 11, (uint64_t)i);
        struct ray r, r2;
        struct bvh_hit h, h2;
        vec3 p, nn, side;
        real perr;
        int k;
        r.o = v3_madd(eye, unit_dir(&g), eye_r);
        r.d = v3_norm(v3_sub(v3_madd(aim, unit_dir(&g), aim_r * rng_uniform(&g)), r.o));
        if (!bvh_intersect(b, &r, REAL_MAX, &h))
            continue;
        bvh_surface(s, &r, &h, &p, &nn, &perr);
        side = v3_dot(nn, r.d) < 0 ? nn : v3_neg(nn);
        for (k = 0; k < (h.prim < s->ntris ? 2 : 1); k++) {
            vec3 sd = k ? v3_neg(side) : side;
            r2.d = cos_dir(&g, sd);
            r2.o = v3_offset_origin(p, perr, sd);
            ++*nleft;
            if (bvh_intersect(b, &r2, REAL_MAX, &h2) && h2.prim == h.prim)
                bad++;
        }
    }
    bvh_free(b);
    return bad;
}

static void white_material(struct scene *s)
{
    struct scene_material m;
    memset(&m, 0, sizeof m);
    strcpy(m.name, "white");
    m.kind = MAT_DIFFUSE;
    m.color = v3(R(0.5), R(0.5), R(0.5));
    scene_add_material(s, &m, NULL);
}

/* A 20-unit tilted triangle whose plane passes through the origin (its
 * centroid), hit within 0.1 of the origin: the hit point's error scales
 * with the vertices (~10), not with |p| (~0.1).  The bug re-hit the
 * triangle with 40 % of the diffuse rays.  Zero of 10^6 allowed, also for
 * the same triangle moved to 1e4 and scaled by 1e-3 and 1e3. */
static void test_no_self_hits_triangle(void)
{
    static const struct {
        real scale, shift;
    } cases[] = {{1, 0}, {R(1e-3), 0}, {R(1e3), 0}, {1, R(1e4)}, {R(1e-3), R(1.0)}};
    int c;
    for (c = 0; c < (int)(sizeof cases / sizeof cases[0]); c++) {
        struct scene s;
        real k = cases[c].scale, t = cases[c].shift;
        vec3 sh = v3(t, t, t), a = v3(R(12.3), R(-2.1), R(4.7)), b = v3(R(-3.3), R(9.2), R(-6.1));
        vec3 q = v3_neg(v3_add(a, b)), n = v3_norm(v3_cross(v3_sub(b, a), v3_sub(q, a)));
        long nleft, bad;
        scene_init(&s);
        white_material(&s);
        scene_add_vert(&s, v3_add(sh, v3_scale(a, k)), NULL);
        scene_add_vert(&s, v3_add(sh, v3_scale(b, k)), NULL);
        scene_add_vert(&s, v3_add(sh, v3_scale(q, k)), NULL);
        scene_add_tri(&s, 0, 1, 2, 0, NULL);
        bad = self_hits(&s, (c == 0 ? 500000 : 50000) / quick_div(), v3_madd(sh, n, 5 * k), 4 * k,
                        sh, R(0.1) * k, &nleft);
        TEST_ASSERT(bad == 0 && nleft > 0, "triangle x%g at %g: %ld of %ld leaving rays re-hit it",
                    (double)k, (double)t, bad, nleft);
        scene_free(&s);
    }
}

/* Rays at uniformly chosen points of triangle 0 of s, from distance L in
 * random directions of its front half-space; from each hit leave it both
 * ways as self_hits does.  Returns the number of leaving rays that hit
 * anything (s holds only the triangle). */
static long self_hits_on_tri(const struct scene *s, long n, real L, long *nleft)
{
    struct bvh *b = NULL;
    struct err e;
    vec3 a = s->verts[0], bb = s->verts[1], c = s->verts[2];
    vec3 nrm = v3_norm_big(v3_cross(v3_sub(bb, a), v3_sub(c, a)));
    long i, bad = 0;
    *nleft = 0;
    if (bvh_build(s, &b, &e))
        return -1;
    for (i = 0; i < n; i++) {
        struct rng g = rng_make(3, RNG_STREAM_TEST, 5, (uint64_t)i);
        real u = rng_uniform(&g), v = rng_uniform(&g);
        struct ray r, r2;
        struct bvh_hit h, h2;
        vec3 p, nn, side, d, tgt;
        real perr;
        int k;
        if (u + v > 1) {
            u = 1 - u;
            v = 1 - v;
        }
        tgt = v3_add(v3_add(v3_scale(a, 1 - u - v), v3_scale(bb, u)), v3_scale(c, v));
        d = unit_dir(&g);
        d = v3_dot(d, nrm) < 0 ? v3_neg(d) : d;
        r.o = v3_madd(tgt, d, L);
        r.d = v3_neg(d);
        if (!bvh_intersect(b, &r, REAL_MAX, &h))
            continue;
        bvh_surface(s, &r, &h, &p, &nn, &perr);
        side = v3_dot(nn, r.d) < 0 ? nn : v3_neg(nn);
        for (k = 0; k < 2; k++) {
            vec3 sd = k ? v3_neg(side) : side;
            r2.d = cos_dir(&g, sd);
            r2.o = v3_offset_origin(p, perr, sd);
            ++*nleft;
            bad += bvh_intersect(b, &r2, REAL_MAX, &h2);
        }
    }
    bvh_free(b);
    return bad;
}

/* Long slivers 100 long and 1, 0.1 or 0.01 wide, tilted, their plane
 * through the origin or moved to (1e3, -2e3, 3e3): the next intersection
 * test's t carries an error that grows like eps L^2 / W, beyond the hit
 * point's own error bound, so without bvh_tri_isect's "too close" test
 * 8.8 % (100 x 0.1) and 33.6 % (100 x 0.01) of the rays leaving the sliver
 * re-hit it.  Measured with it: 0, 0 and 3 in 10^5 (0.003 %); allowed: 0,
 * 0 and 1 in 10^4.  And the rays aimed at the sliver must still hit it
 * (at least 90 %: the "too close" test must not make thin triangles vanish;
 * the far copy loses 5 % to float rounding of the targets either way). */
static void test_no_self_hits_sliver(void)
{
    static const real width[] = {1, R(0.1), R(0.01)};
    int i, at;
    for (i = 0; i < 3; i++)
        for (at = 0; at < 2; at++) {
            struct scene s;
            vec3 o = at ? v3(1000, -2000, 3000) : v3(0, 0, 0);
            vec3 dir = v3_norm(v3(1, R(0.37), R(-0.61)));
            vec3 perp = v3_norm(v3_cross(dir, v3(R(0.2), 1, R(0.3))));
            long n = 100000 / quick_div(), nleft, bad;
            scene_init(&s);
            white_material(&s);
            scene_add_vert(&s, v3_madd(o, dir, -50), NULL);
            scene_add_vert(&s, v3_madd(o, dir, 50), NULL);
            scene_add_vert(&s, v3_madd(v3_madd(o, dir, 13), perp, width[i]), NULL);
            scene_add_tri(&s, 0, 1, 2, 0, NULL);
            bad = self_hits_on_tri(&s, n, 100, &nleft);
            TEST_ASSERT(bad <= (i == 2 ? nleft / 10000 : 0) && nleft >= 18 * n / 10,
                        "sliver 100 x %g at %g: %ld of %ld leaving rays re-hit it (%ld of %ld "
                        "rays hit it)",
                        (double)width[i], (double)o.x, bad, nleft, nleft / 2, n);
            scene_free(&s);
        }
}

/* Spheres of radius 1e-3 .. 1e6, at the origin and off it, and a ground
 * sphere of radius 1e4 whose top is y = 0 hit near its top (where the
 * float build showed a dark band and the double build speckles). */
static void test_no_self_hits_sphere(void)
{
    static const real rad[] = {R(1e-3), R(1.0), R(1e3), R(1e6)};
    int i;
    long nleft, bad;
    for (i = 0; i < 4; i++) {
        struct scene s;
        vec3 c = v3_scale(v3(R(0.3), R(-0.2), R(0.5)), rad[i]);
        scene_init(&s);
        white_material(&s);
        scene_add_sphere(&s, c, rad[i], 0, NULL);
        bad = self_hits(&s, 50000 / quick_div(), c, 3 * rad[i], c, rad[i], &nleft);
        TEST_ASSERT(bad == 0 && nleft > 0, "sphere r=%g: %ld of %ld leaving rays re-hit it",
                    (double)rad[i], bad, nleft);
        scene_free(&s);
    }
    {
        struct scene s;
        scene_init(&s);
        white_material(&s);
        scene_add_sphere(&s, v3(0, -10000, 0), 10000, 0, NULL);
        bad = self_hits(&s, 200000 / quick_div(), v3(0, 2, 0), 1, v3(0, 0, 0), 8, &nleft);
        TEST_ASSERT(bad == 0 && nleft > 0, "ground sphere r=1e4: %ld of %ld leaving rays re-hit it",
                    bad, nleft);
        scene_free(&s);
    }
}

/* ---- translated and scaled scenes render alike ------------------------ */

/* The tilted scene of test_no_self_hits_triangle (plus a sphere and a
 * tilted area light), scaled by k and moved by t, seen through a 1-degree
 * camera aimed at the origin of the triangle, where hit points are within
 * 0.1 k of it. */
static void tilted_text(char *buf, size_t n, double k, double t)
{
    snprintf(buf, n,
             "size 16 16\ncamera %.9g %.9g %.9g  %.9g %.9g %.9g  0 1 0  1\n"
             "material w diffuse 0.8 0.8 0.8\nmaterial l emissive 4 4 4\n"
             "material g diffuse 0.5 0.6 0.7\n"
             "use w\nv %.9g %.9g %.9g\nv %.9g %.9g %.9g\nv %.9g %.9g %.9g\nf 1 2 3\n"
             "use g\nsphere %.9g %.9g %.9g %.9g\n"
             "use l\nv %.9g %.9g %.9g\nv %.9g %.9g %.9g\nv %.9g %.9g %.9g\nv %.9g %.9g %.9g\n"
             "f 4 5 6 7\n",
             t + 2 * k, t + 6 * k, t + 8 * k, t, t, t, t + 12.3 * k, t - 2.1 * k, t + 4.7 * k,
             t - 3.3 * k, t + 9.2 * k, t - 6.1 * k, t - 9 * k, t - 7.1 * k, t + 1.4 * k, t + k,
             t + 1.2 * k, t - 0.5 * k, 0.8 * k, t - 2 * k, t + 6 * k, t - 3 * k, t + 2 * k,
             t + 6.5 * k, t - 3 * k, t + 2 * k, t + 6 * k, t + k, t - 2 * k, t + 5.5 * k, t + k);
}

/* Radiance does not depend on where a scene sits or on its unit: the same
 * seed gives the same mean within 1 % (measured: equal to 4 digits from
 * 1e-6 to 1e9).  The bug rendered the scene at the origin 19 % dark, at
 * 1e-3 scale 36 % dark and at 1e9 black (a float |e1 x e2|^2 overflowed). */
static void test_translate_scale(void)
{
    static const double ks[][2] = {{1e-6, 0}, {1e-3, 0}, {1, 0},      {1e3, 0},
                                   {1e9, 0},  {10, 1e4}, {1e-3, 0.05}};
    char buf[2048];
    double ref = 0, m;
    struct render_opts o;
    int i;
    render_opts_default(&o);
    o.algo = RENDER_PT;
    o.spp = 4;
    tilted_text(buf, sizeof buf, 1, 30); /* moved off the origin: the old offsets were fine */
    TEST_ASSERT(render_mean(buf, &o, 4, 0, 0, 0, 0, &ref, NULL) == 0 && ref > 0, "reference");
    for (i = 0; i < (int)(sizeof ks / sizeof ks[0]); i++) {
        tilted_text(buf, sizeof buf, ks[i][0], ks[i][1]);
        m = 0;
        TEST_ASSERT(render_mean(buf, &o, 4, 0, 0, 0, 0, &m, NULL) == 0 && fabs(m / ref - 1) < 0.01,
                    "scale %g at %g: mean %.5g, reference %.5g", ks[i][0], ks[i][1], m, ref);
    }
}

/* A ground sphere of radius 1e4 (top at y = 0) under a small spherical
 * light looks like the plane it approximates: row means within 5 % where
 * the ground is lit (the sphere drops 5e-3 below the plane 10 units out).
 * The bug darkened the rows near the horizon by 28 % (float) and speckled
 * the whole ground 20-30 % dark (double). */
static void test_ground_sphere(void)
{
    static const char *head = "size 32 32\ncamera 0 1 -4  0 0 0  0 1 0  60\n"
                              "material w diffuse 0.8 0.8 0.8\nmaterial l emissive 50 50 50\n"
                              "use l\nsphere 0 2 0 0.2\nuse w\n";
    char a[1024], b[1024];
    double ra, rb;
    struct render_opts o;
    int y, bad = 0, rows = 0;
    render_opts_default(&o);
    o.algo = RENDER_PT;
    o.spp = 4;
    snprintf(a, sizeof a, "%sv -100 0 -100\nv 100 0 -100\nv 100 0 100\nv -100 0 100\nf 1 4 3 2\n", head);
    snprintf(b, sizeof b, "%ssphere 0 -10000 0 10000\n", head);
    for (y = 0; y < 32; y++) {
        if (render_mean(a, &o, 16, 0, y, 32, y + 1, &ra, NULL) ||
            render_mean(b, &o, 16, 0, y, 32, y + 1, &rb, NULL)) {
            bad++;
            break;
        }
        if (ra < 0.01)
            continue;
        rows++;
        if (fabs(rb / ra - 1) > 0.05 && bad++ < 3)
            printf("  row %d: sphere %.4g, plane %.4g\n", y, rb, ra);
    }
    TEST_ASSERT(bad == 0 && rows >= 15, "ground sphere vs plane: %d of %d lit rows differ", bad, rows);
}

/* Numbers the format accepts but float cannot render are refused with a
 * message, never rendered wrong: a sphere a few ulps of its position wide
 * (radius 1e-6 at (1,1,1) rendered a white furnace at 2.47 instead of 2),
 * coordinates beyond 1e12, a scene narrower than 1e-9. */
static void test_refused(void)
{
    static const struct {
        const char *text, *msg;
    } cases[] = {
        {"camera 1 1 1  1 1 2  0 1 0  60\nmaterial w diffuse 0.5 0.5 0.5 emit 1 1 1 twosided\nuse w\n"
         "sphere 1 1 1 0.000001\n",
         "too small for"},
        {"camera 0 0 -5  0 0 0  0 1 0  60\nmaterial w diffuse 0.5 0.5 0.5\nuse w\n"
         "v 0 0 0\nv 2e12 0 0\nv 0 1 0\nf 1 2 3\n",
         "geometry limit"},
        {"camera 0 0 -5  0 0 0  0 1 0  60\nmaterial w diffuse 0.5 0.5 0.5\nuse w\n"
         "v 0 0 0\nv 1e-10 0 0\nv 0 1e-10 0\nf 1 2 3\n",
         "units wide"}};
    int i;
    for (i = 0; i < 3; i++) {
        struct scene s;
        struct err e;
        int rc = parse_scene_string(cases[i].text, "r.scene", &s, &e);
        scene_free(&s);
        if (i == 0 && sizeof(real) > sizeof(float)) {
            /* double resolves it: the white furnace must give Le/(1-a) = 2 */
            struct render_opts o;
            double m = 0;
            char buf[512];
            render_opts_default(&o);
            snprintf(buf, sizeof buf, "size 8 8\n%s", cases[i].text);
            TEST_ASSERT(rc == 0 && render_mean(buf, &o, 8, 0, 0, 0, 0, &m, NULL) == 0 &&
                            fabs(m - 2) < 0.02,
                        "double: furnace of radius 1e-6 at (1,1,1): %.4g, want 2", m);
            continue;
        }
        TEST_ASSERT(rc != 0 && strstr(e.msg, cases[i].msg), "case %d: rc %d, '%s'", i, rc, e.msg);
    }
}

/* ---- degenerate inputs --------------------------------------------------- */

/* A camera exactly on the top face of a glass slab, looking into it at a
 * grazing angle: the eye rays start on the surface, enter the glass and are
 * trapped by total internal reflection, so the specular chain before the
 * first diffuse vertex is many times longer than the distance from the
 * camera to that vertex.  The initial radius (k pixel footprints at the
 * eye-path length) then came out tens of times too big (capped only at a
 * quarter of the scene diagonal) and the caustic there was 16x too dark.
 * Whatever the specular chain does, R0 may not exceed k footprints at the
 * largest distance anything in the scene can be from the camera. */
static const char *camera_on_glass_text =
    "size 16 16\ncamera 0 0.2 0  0 0.15 1  0 1 0  40\n"
    "material g glass 1.5\nmaterial w diffuse 0.7 0.7 0.7\nmaterial l emissive 3 3 3\n"
    "use g\n"
    "v -5 0 -5\nv 5 0 -5\nv 5 0.2 -5\nv -5 0.2 -5\nv -5 0 5\nv 5 0 5\nv 5 0.2 5\nv -5 0.2 5\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 5 8 4\nf 2 3 7 6\nf 4 8 7 3\nf 1 2 6 5\n"
    "use w\nv -8 -1 -8\nv 8 -1 -8\nv 8 -1 8\nv -8 -1 8\nf 9 10 11 12\n"
    "use l\nv -2 4 -2\nv 2 4 -2\nv 2 4 2\nv -2 4 2\nf 13 14 15 16\n";

static void test_radius_bounded(void)
{
    struct scene s;
    struct render r;
    struct render_opts o;
    struct err e;
    vec3 lo, hi;
    double far, rmax, worst = 0;
    int i;
    if (load_text(&s, camera_on_glass_text))
        return;
    render_opts_default(&o);
    o.photons_deposit = 2000;
    o.photons_emit = 20000;
    if (render_init(&r, &s, &o, &e) || render_iterate(&r, &e) || !r.an.run_photons) {
        TEST_ASSERT(0, "render with photons: %s", e.msg);
    } else {
        scene_bounds(&s, &lo, &hi);
        /* the farthest corner of the scene's box from the camera */
        far = (double)v3_len(v3_max(v3_sub(hi, s.camera.eye), v3_sub(s.camera.eye, lo)));
        rmax = o.radius_scale * (double)camera_footprint(&r.cam, (real)far);
        for (i = 0; i < r.w * r.h; i++)
            if (r.ppm.px[i].R2 > worst)
                worst = r.ppm.px[i].R2;
        TEST_ASSERT(worst > 0 && sqrt(worst) <= rmax * (1 + 1e-6),
                    "camera on glass: largest R0 %.4g, bound %.4g", sqrt(worst), rmax);
    }
    render_free(&r);
    scene_free(&s);
}

/* Mean initial radius of an SPPM render of `text` after one iteration. */
static double mean_r0(const char *text)
{
    struct scene s;
    struct render r;
    struct render_opts o;
    struct err e;
    double acc = 0;
    int i, n = 0;
    if (load_text(&s, text))
        return -1;
    render_opts_default(&o);
    o.algo = RENDER_SPPM;
    o.photons_deposit = 1000;
    o.photons_emit = 10000;
    if (render_init(&r, &s, &o, &e) == 0 && r.an.run_photons && render_iterate(&r, &e) == 0)
        for (i = 0; i < r.w * r.h; i++)
            if (r.ppm.px[i].R2 > 0) {
                acc += sqrt(r.ppm.px[i].R2);
                n++;
            }
    render_free(&r);
    scene_free(&s);
    return n ? acc / n : -1;
}

/* A flat mirror shows the camera a wall 0.05 behind the camera: the wall's
 * image lies 8.05 away, as in the unfolded scene (the wall seen directly at
 * 8.05), so the footprint and R0 must be the same in both.  Capping each
 * path at its straight distance (0.05) made R0 12 x too small there. */
static void test_radius_mirror(void)
{
    static const char *head = "size 16 16\ncamera 0 0 -1  0 0 3  0 1 0  10\n"
                              "material w diffuse 0.7 0.7 0.7\nmaterial m mirror 1 1 1\n"
                              "material l emissive 5 5 5\n";
    char a[1024], b[1024];
    double ra, rb;
    snprintf(a, sizeof a,
             "%suse m\nv -5 -5 3\nv 5 -5 3\nv 5 5 3\nv -5 5 3\nf 1 2 3 4\n"
             "use w\nv -5 -5 -1.05\nv -5 5 -1.05\nv 5 5 -1.05\nv 5 -5 -1.05\nf 5 6 7 8\n"
             "use l\nv -1 4 0\nv 1 4 0\nv 1 4 1\nv -1 4 1\nf 9 10 11 12\n",
             head);
    snprintf(b, sizeof b,
             "%suse w\nv -5 -5 7.05\nv 5 -5 7.05\nv 5 5 7.05\nv -5 5 7.05\nf 1 2 3 4\n"
             "use l\nv -1 4 5\nv 1 4 5\nv 1 4 6\nv -1 4 6\nf 5 6 7 8\n",
             head);
    ra = mean_r0(a);
    rb = mean_r0(b);
    TEST_ASSERT(ra > 0 && rb > 0 && fabs(ra / rb - 1) < 0.01,
                "R0 through a flat mirror %.4g, of the unfolded scene %.4g", ra, rb);
}

/* An emitter in the plane of a ceiling: camera rays see the ceiling or the
 * light as rounding decides, while NEE and photons always use the light
 * (PT's caustic part came out 47 % below the photons').  mcpm cannot tell
 * which surface the user meant, so it says so: a warning and
 * warning.coincident_emitters in the stats, whichever is declared first.
 * The same light 1e-3 below the ceiling is not reported. */
static int coincident_emitters(const char *light_first, const char *light_after)
{
    char buf[1024];
    struct scene s;
    struct render r;
    struct render_opts o;
    struct err e;
    int n = -1;
    snprintf(buf, sizeof buf,
             "size 4 4\ncamera 0 1 -3  0 1 0  0 1 0  60\n"
             "material w diffuse 0.7 0.7 0.7\nmaterial l emissive 5 5 5\n%s"
             "use w\nv -2 2 -2\nv 2 2 -2\nv 2 2 2\nv -2 2 2\nf -4 -3 -2 -1\n"
             "v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\nf -4 -1 -2 -3\n%s",
             light_first, light_after);
    if (load_text(&s, buf))
        return -1;
    render_opts_default(&o);
    o.algo = RENDER_PT;
    if (render_init(&r, &s, &o, &e) == 0)
        n = r.an.coincident_emitters;
    render_free(&r);
    scene_free(&s);
    return n;
}

static void test_coplanar_emitter(void)
{
    static const char *quad = "use l\nv -0.5 %s -0.5\nv -0.5 %s 0.5\nv 0.5 %s 0.5\nv 0.5 %s -0.5\n"
                              "f -4 -3 -2 -1\n";
    char at[256], below[256];
    int n;
    snprintf(at, sizeof at, quad, "2", "2", "2", "2");
    snprintf(below, sizeof below, quad, "1.999", "1.999", "1.999", "1.999");
    n = coincident_emitters("", at);
    TEST_ASSERT(n == 2, "light in the ceiling's plane, declared after it: %d reported (want 2)", n);
    n = coincident_emitters(at, "");
    TEST_ASSERT(n == 2, "light in the ceiling's plane, declared first: %d reported (want 2)", n);
    n = coincident_emitters("", below);
    TEST_ASSERT(n == 0, "light 1e-3 below the ceiling: %d reported", n);
}

/* ---- the MIS weight cannot overflow ------------------------------------ */

static void test_mis_no_overflow(void)
{
    real big = REAL_MAX / 4;
    /* pdfs whose squares overflow: the bug returned Inf/Inf = NaN */
    TEST_NEAR(pt_mis_power(big, big / 2), 0.8, 1e-6, "mis(4x, 2x) near REAL_MAX");
    TEST_NEAR(pt_mis_power(big / 2, big), 0.2, 1e-6, "mis(2x, 4x) near REAL_MAX");
    TEST_NEAR(pt_mis_power(big, 1), 1, 0, "mis(huge, 1)");
    TEST_NEAR(pt_mis_power(1, big), 0, 1e-30, "mis(1, huge)");
    TEST_NEAR(pt_mis_power(big, big), 0.5, 0, "mis(huge, huge)");
    TEST_NEAR(pt_mis_power(R(3.0), R(4.0)), 9.0 / 25.0, 1e-6, "mis(3, 4)");
    TEST_NEAR(pt_mis_power(0, 1), 0, 0, "mis(0, 1)");
    TEST_NEAR(pt_mis_power(1, 0), 1, 0, "mis(1, 0)");
    TEST_ASSERT(r_isfinite(pt_mis_power((real)INFINITY, 1)) && r_isfinite(pt_mis_power(1, (real)NAN)),
                "finite for inf/NaN pdfs");
}

/* ---- lights are picked with a full-precision uniform ------------------- */

struct stored_flux {
    double tiny, all;
};

static void sum_stored(void *ctx, const struct photon *p)
{
    struct stored_flux *f = ctx;
    double phi = (double)v3_avg(p->flux);
    f->all += phi;
    if (p->pos.x > 900)
        f->tiny += phi;
}

/* Add a downward-facing right triangle at height 1 with legs a (x) and b (z). */
static void add_down_tri(struct scene *s, real x, real z, real a, real b)
{
    int i = s->nverts;
    scene_add_vert(s, v3(x, 1, z), NULL);
    scene_add_vert(s, v3(x + a, 1, z), NULL);
    scene_add_vert(s, v3(x, 1, z + b), NULL);
    scene_add_tri(s, i, i + 1, i + 2, 1, NULL);
}

/* An emitter of 2^17 faces in 2^16 pairs: a big face (area 511/512) then a
 * tiny one (area 1/512) moved 1000 units away.  Each pair's probability is
 * 2^-16 (up to the rounding of the power cdf), so a tiny face's interval,
 * 2^-25 wide, holds one multiple of 2^-24 or none: a 24-bit uniform picks
 * it with probability 2^-24 or 0, never 2^-25, while the tiny faces carry
 * exactly 1/512 of the power.  Photons from the tiny faces land on the
 * floor at x > 900; their share of the stored flux must be 1/512 (2^18
 * photons: ~512 of them, so sigma ~ 4.4 %; 25 % is 5.6 sigma).  With the
 * 24-bit pick the share came out 1.97 x 1/512. */
static void test_light_pick_precision(void)
{
    struct scene s;
    struct scene_material m;
    struct bvh *b = NULL;
    struct light_set ls;
    struct pathexpr store;
    struct photon_pass po;
    struct stored_flux f = {0, 0};
    struct err e;
    uint64_t rays = 0;
    long q;
    int i;
    scene_init(&s);
    white_material(&s);
    memset(&m, 0, sizeof m);
    strcpy(m.name, "light");
    m.kind = MAT_DIFFUSE;
    m.emission = v3(1, 1, 1);
    scene_add_material(&s, &m, NULL);
    for (i = 0; i < 65536; i++) {
        real x = (real)(2 * (i % 256)), z = (real)(2 * (i / 256));
        add_down_tri(&s, x, z, 1, R(511.0) / 256);
        add_down_tri(&s, 1000 + x, z, 1, R(1.0) / 256);
    }
    i = s.nverts;
    scene_add_vert(&s, v3(-100, 0, -100), NULL);
    scene_add_vert(&s, v3(2000, 0, -100), NULL);
    scene_add_vert(&s, v3(2000, 0, 1000), NULL);
    scene_add_vert(&s, v3(-100, 0, 1000), NULL);
    scene_add_tri(&s, i, i + 2, i + 1, 0, NULL);
    scene_add_tri(&s, i, i + 3, i + 2, 0, NULL);
    memset(&po, 0, sizeof po);
    po.scene = &s;
    po.lights = &ls;
    po.store = &store;
    po.seed = 3;
    po.deposit_max = po.emit_max = 1L << 30;
    po.max_depth = 4;
    po.rr_depth = 3;
    if (bvh_build(&s, &b, &e) || light_build(&s, &ls, &e) || pathexpr_compile("LD", &store, &e)) {
        TEST_ASSERT(0, "setup: %s", e.msg);
        scene_free(&s);
        return;
    }
    TEST_ASSERT(ls.n == 131072, "%d lights", ls.n);
    po.bvh = b;
    for (q = 0; q < (1L << 18); q++)
        photon_trace_one(&po, 0, q, sum_stored, &f, &rays);
    TEST_ASSERT(f.all > 0 && fabs(f.tiny / f.all * 512 - 1) < 0.25,
                "flux share of the tiny faces %.3g x 1/512 (want 1)", f.all > 0 ? f.tiny / f.all * 512 : 0);
    pathexpr_free(&store);
    light_free(&ls);
    bvh_free(b);
    scene_free(&s);
}

int main(void)
{
    test_half_pixel();
    test_no_self_hits_triangle();
    test_no_self_hits_sphere();
    test_no_self_hits_sliver();
    test_translate_scale();
    test_ground_sphere();
    test_refused();
    test_radius_bounded();
    test_coplanar_emitter();
    test_radius_mirror();
    test_mis_no_overflow();
    test_light_pick_precision();
    return TEST_REPORT("bias");
}
