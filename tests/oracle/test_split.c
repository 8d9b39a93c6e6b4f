/* test_split.c -- Fresnel splitting (path_split, pt.c: an eye path takes
 * both lobes of its first glass vertex, each weighted by its Fresnel
 * factor) against closed forms:
 *   - a glass plane between two lights: in front, behind the camera, a
 *     light of radiance 1 the plane reflects; behind it, a light of
 *     radiance n^2 = 2.25 seen through it.  Every pixel is F * 1 + (1 - F)
 *     * 2.25 / n^2 = 1, whatever the angle: split, each sample is exactly
 *     1; unsplit, the image's mean is 1 within its noise;
 *   - the same plane with the back light off: each pixel is F(theta),
 *     integrated over the pixel with bsdf_fresnel (test_bsdf checks it);
 *   - the noise the split removes: two seeds' difference, split against
 *     unsplit (the unsplit pixel is F or 1 - F at random, the split one
 *     is not random at all);
 *   - splitting at two glass vertices (--fresnel-split 2): a glass slab
 *     (two parallel faces) in front of a light of radiance 1, nothing in
 *     front of it.  The slab passes (1 - F)^2 sum_k F^2k = (1 - F) / (1 + F)
 *     of the light (F the same at both faces, the internal angle being
 *     the refracted one), integrated over each pixel as above; each
 *     split count renders that mean, and the noise falls with the splits:
 *     with 1 the back face still chooses, which leaves about half of the
 *     unsplit noise (bound 0.7; 0.44 here), with 2 only the light that
 *     reflects inside the slab is left to chance (bound 0.1 of one
 *     split's noise; 0.04 here, Russian roulette's share included);
 *   - hitpoints behind glass: a diffuse floor under the plane, seen
 *     through it, SPPM's image with and without the split agree (the
 *     hitpoint follows one lobe with the unsplit weight);
 * MCPM_TEST_QUICK=1 (the sanitizer build) runs smaller renders. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bsdf.h"
#include "camera.h"
#include "parse.h"
#include "render.h"
#include "test.h"

static int quick;

/* A camera at the origin looking down -z at the glass plane z = -2 (front
 * normal +z), a light facing it at z = +1, and one behind it at z = -3
 * with radiance BACK; floor_: instead of both, a diffuse floor at z = -3
 * and a point light between it and the plane. */
static int plane_scene(struct scene *s, double back, int floor_)
{
    char text[2048];
    struct err e;
    snprintf(text, sizeof text,
             "size 32 32\ncamera 0 0 0  0 0 -1  0 1 0  60\n"
             "material front emissive 1 1 1\nmaterial back emissive %.17g %.17g %.17g\n"
             "material glass glass 1.5\nmaterial floor diffuse 0.5 0.5 0.5\n"
             "use glass\nv -10 -10 -2\nv 10 -10 -2\nv 10 10 -2\nv -10 10 -2\nf 1 2 3 4\n%s%s",
             back, back, back,
             floor_ ? "" : "use front\nv -50 -50 1\nv -50 50 1\nv 50 50 1\nv 50 -50 1\nf 5 6 7 8\n",
             floor_ ? "use floor\nv -50 -50 -3\nv 50 -50 -3\nv 50 50 -3\nv -50 50 -3\nf 5 6 7 8\n"
                      "pointlight 0 0 -2.5  1 1 1\n"
                    : back > 0 ? "use back\nv -50 -50 -3\nv 50 -50 -3\nv 50 50 -3\nv -50 50 -3\nf 9 10 11 12\n"
                               : "");
    scene_init(s);
    if (parse_scene_string(text, "split.scene", s, &e)) {
        printf("parse: %s:%d: %s\n", e.file, e.line, e.msg);
        return -1;
    }
    return 0;
}

/* The plane_scene camera in front of a slab: faces z = -2 (normal +z)
 * and z = -2.5 (normal -z), a light of radiance 1 at z = -3 facing it. */
static int slab_scene(struct scene *s)
{
    struct err e;
    static const char *const text =
        "size 32 32\ncamera 0 0 0  0 0 -1  0 1 0  60\n"
        "material back emissive 1 1 1\nmaterial glass glass 1.5\n"
        "use glass\nv -10 -10 -2\nv 10 -10 -2\nv 10 10 -2\nv -10 10 -2\nf 1 2 3 4\n"
        "v -10 -10 -2.5\nv -10 10 -2.5\nv 10 10 -2.5\nv 10 -10 -2.5\nf 5 6 7 8\n"
        "use back\nv -50 -50 -3\nv 50 -50 -3\nv 50 50 -3\nv -50 50 -3\nf 9 10 11 12\n";
    scene_init(s);
    if (parse_scene_string(text, "slab.scene", s, &e)) {
        printf("parse: %s:%d: %s\n", e.file, e.line, e.msg);
        return -1;
    }
    return 0;
}

static int render_image(const struct scene *s, enum render_algo a, int split, uint64_t seed,
                        int iters, struct img *im)
{
    struct render_opts o;
    struct render r;
    struct err e;
    int i, rc = 0;
    render_opts_default(&o);
    o.algo = a;
    o.threads = 2;
    o.spp = 1;
    o.seed = seed;
    o.fresnel_split = split;
    o.photons_deposit = 20000;
    o.photons_emit = 40000;
    err_clear(&e);
    if (render_init(&r, s, &o, &e)) {
        printf("render_init: %s\n", e.msg);
        render_free(&r);
        return -1;
    }
    for (i = 0; i < iters && rc == 0; i++)
        rc = render_iterate(&r, &e);
    if (rc == 0 && img_alloc(im, r.w, r.h, &e) == 0)
        memcpy(im->rgb, r.image.rgb, (size_t)r.w * (size_t)r.h * 3 * sizeof(float));
    render_free(&r);
    return rc;
}

static double img_avg(const struct img *im)
{
    double acc = 0;
    size_t i, n = 3 * (size_t)im->w * (size_t)im->h;
    for (i = 0; i < n; i++)
        acc += (double)im->rgb[i];
    return acc / (double)n;
}

/* The largest |pixel - want| over the image, and the mean squared one. */
static double max_dev(const struct img *im, double want, double *msd)
{
    double m = 0;
    size_t i, n = 3 * (size_t)im->w * (size_t)im->h;
    *msd = 0;
    for (i = 0; i < n; i++) {
        double d = fabs((double)im->rgb[i] - want);
        m = d > m ? d : m;
        *msd += d * d / (double)n;
    }
    return m;
}

static void test_flat(void)
{
    struct scene s;
    struct img on, off;
    double msd, sd;
    if (plane_scene(&s, 2.25, 0))
        return;
    if (render_image(&s, RENDER_PT, 1, 1, 4, &on) == 0) {
        TEST_NEAR(max_dev(&on, 1, &msd), 0, 1e-4, "split: every pixel is F + (1 - F) n^2 / n^2 = 1");
        img_free(&on);
    }
    if (render_image(&s, RENDER_PT, 0, 1, 16, &off) == 0) {
        /* unsplit, each sample is 1 as well: the reflection (chosen with
         * probability F) carries weight 1 of radiance 1, the refraction
         * weight 1 / n^2 of n^2 -- so here only the split's own weights
         * F and 1 - F are on trial, and the unsplit mean checks the scene */
        max_dev(&off, 1, &msd);
        sd = sqrt(msd / (3.0 * 32 * 32));
        TEST_NEAR(img_avg(&off), 1, 4 * sd + 1e-4, "unsplit: the mean is 1");
        img_free(&off);
    }
    scene_free(&s);
}

/* The exact mean of F over the image, each pixel integrated with an 8x8
 * grid of camera rays (cos theta = -d.z: the plane's normal is +z), or
 * with slab, of (1 - F) / (1 + F). */
static double fresnel_oracle(const struct scene *s, int slab)
{
    struct camera cam;
    double acc = 0;
    int x, y, i, j;
    camera_init(&cam, &s->camera, s->width, s->height);
    for (y = 0; y < s->height; y++)
        for (x = 0; x < s->width; x++)
            for (j = 0; j < 8; j++)
                for (i = 0; i < 8; i++) {
                    struct ray ray = camera_ray(&cam, (real)(x + (i + 0.5) / 8), (real)(y + (j + 0.5) / 8));
                    double F = (double)bsdf_fresnel(-ray.d.z, 1, R(1.5));
                    acc += slab ? (1 - F) / (1 + F) : F;
                }
    return acc / (64.0 * s->width * s->height);
}

static void test_fresnel_and_noise(void)
{
    struct scene s;
    struct img a, b, c, d;
    double want, msd_on = 0, msd_off = 0, dummy;
    size_t i, n;
    int iters = quick ? 4 : 16;
    if (plane_scene(&s, 0, 0))
        return;
    want = fresnel_oracle(&s, 0);
    if (render_image(&s, RENDER_PT, 1, 1, iters, &a) || render_image(&s, RENDER_PT, 1, 2, iters, &b) ||
        render_image(&s, RENDER_PT, 0, 1, iters, &c) || render_image(&s, RENDER_PT, 0, 2, iters, &d)) {
        TEST_ASSERT(0, "renders");
        return;
    }
    TEST_NEAR(img_avg(&a) / want, 1, 2e-3, "split: the image is F integrated over the pixels");
    n = 3 * (size_t)a.w * (size_t)a.h;
    for (i = 0; i < n; i++) {
        double e1 = (double)a.rgb[i] - (double)b.rgb[i], e2 = (double)c.rgb[i] - (double)d.rgb[i];
        msd_on += e1 * e1 / (double)n;
        msd_off += e2 * e2 / (double)n;
    }
    /* unsplit: per sample Var = F (1 - F) ~ 0.04 here; the two seeds'
     * mean squared difference is 2 Var / samples; split: none at all but
     * the pixel's own F varying over the positions */
    TEST_NEAR(img_avg(&c) / want, 1, 4 * sqrt(msd_off / 2 / (double)n) / want + 1e-3,
              "unsplit: the same mean within its noise");
    TEST_ASSERT(msd_on < 0.01 * msd_off, "split removes the lobe choice's noise: %.3g vs %.3g",
                msd_on, msd_off);
    TEST_ASSERT(msd_off > 0.5 * 2 * want * (1 - want) / iters * 0.5,
                "unsplit noise is the lobe choice's: %.3g", msd_off);
    max_dev(&a, want, &dummy);
    img_free(&a);
    img_free(&b);
    img_free(&c);
    img_free(&d);
    scene_free(&s);
}

/* Two seeds' mean squared difference per pixel and channel. */
static double seeds_msd(const struct img *a, const struct img *b)
{
    double m = 0;
    size_t i, n = 3 * (size_t)a->w * (size_t)a->h;
    for (i = 0; i < n; i++) {
        double d = (double)a->rgb[i] - (double)b->rgb[i];
        m += d * d / (double)n;
    }
    return m;
}

static void test_slab(void)
{
    struct scene s;
    struct img a[3], b[3];
    double want, msd[3];
    int k, iters = quick ? 4 : 16;
    if (slab_scene(&s))
        return;
    want = fresnel_oracle(&s, 1);
    for (k = 0; k < 3; k++) {
        if (render_image(&s, RENDER_PT, k, 1, iters, &a[k]) || render_image(&s, RENDER_PT, k, 2, iters, &b[k])) {
            TEST_ASSERT(0, "slab renders");
            return;
        }
        msd[k] = seeds_msd(&a[k], &b[k]);
        printf("# slab, --fresnel-split %d: mean %.6f (closed form %.6f), seeds' msd %.3g\n", k,
               img_avg(&a[k]), want, msd[k]);
        /* the image's mean over 3072 values of variance msd / 2 each */
        TEST_NEAR(img_avg(&a[k]) / want, 1, (4 * sqrt(msd[k] / 2 / (3.0 * 32 * 32)) + 2e-3) / want,
                  "slab: (1 - F) / (1 + F) integrated over the pixels");
    }
    TEST_ASSERT(msd[1] < 0.7 * msd[0], "slab: one split leaves the back face to chance: %.3g vs %.3g",
                msd[1], msd[0]);
    TEST_ASSERT(msd[2] < 0.1 * msd[1], "slab: the second split leaves only the internal "
                "reflections to chance: %.3g vs %.3g", msd[2], msd[1]);
    for (k = 0; k < 3; k++) {
        img_free(&a[k]);
        img_free(&b[k]);
    }
    scene_free(&s);
}

/* The hitpoints behind glass.  The floor under the plane is lit by a
 * point light between them; nothing lies in front of the plane.  SPPM
 * gathers all of the floor's light at hitpoints seen through the plane,
 * and with one seed the split and the unsplit render choose the same
 * lobes, hitpoints and photons: the hitpoint's weight, the split lobe's
 * over its probability, must be the unsplit one, so the images agree to
 * rounding (a hitpoint weighted as the split lobe is off by F, ~4 %). */
static void test_hitpoints(void)
{
    struct scene s;
    struct img on, off;
    double msd, dev;
    int iters = quick ? 4 : 16;
    if (plane_scene(&s, 0, 1))
        return;
    if (render_image(&s, RENDER_SPPM, 1, 1, iters, &on) || render_image(&s, RENDER_SPPM, 0, 1, iters, &off)) {
        TEST_ASSERT(0, "sppm renders");
        return;
    }
    dev = 0;
    {
        size_t i, n = 3 * (size_t)on.w * (size_t)on.h;
        for (i = 0; i < n; i++) {
            double d = fabs((double)on.rgb[i] - (double)off.rgb[i]) / ((double)off.rgb[i] + 1e-3);
            dev = d > dev ? d : dev;
        }
    }
    printf("hitpoints behind glass: split %.6g, unsplit %.6g, largest relative difference %.3g\n",
           img_avg(&on), img_avg(&off), dev);
    TEST_ASSERT(img_avg(&off) > 0.01, "the floor is seen through the plane: %.3g", img_avg(&off));
    TEST_NEAR(dev, 0, 1e-4, "sppm behind glass, one seed: split and unsplit hitpoints weigh the same");
    (void)msd;
    img_free(&on);
    img_free(&off);
    scene_free(&s);
}

int main(void)
{
    quick = getenv("MCPM_TEST_QUICK") != NULL;
    test_flat();
    test_fresnel_and_noise();
    test_slab();
    test_hitpoints();
    return TEST_REPORT("test_split");
}
