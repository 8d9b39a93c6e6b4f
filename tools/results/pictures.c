/* pictures.c -- the pictures of docs/results.md (tools/results/results.sh):
 *
 *   pictures images --ref REF.pfm --dir D --name S [--scale K]
 *            --rect NAME=x,y,w,h ... ALGO=IMAGE.pfm ...
 *   pictures colorbar OUT.svg
 *
 * images writes, for each ALGO=IMAGE, PNG crops of the named rectangles
 * (and of the reference), a per-pixel error map of the whole image with
 * the rectangles outlined, and prints a markdown row of each region's
 * relative RMSE; colorbar draws the error maps' colour scale.  The colour
 * map is results_lib.h's rl_colour. */
#include "results_lib.h"

#include "img.h"
#include "tool.h"

#define TOOL "pictures" /* the name its messages start with */

struct rect {
    char name[32];
    int x, y, w, h;
};

/* 8-bit sRGB -> the linear value img_write_png encodes back to it. */
static float linear_of(unsigned char c)
{
    double v = c / 255.0;
    return (float)(v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4));
}

/* Pixel (x, y)'s channel mean, the quantity the error maps compare. */
static double lum(const struct img *im, int x, int y)
{
    const float *p = im->rgb + 3 * ((size_t)y * (size_t)im->w + (size_t)x);
    return ((double)p[0] + (double)p[1] + (double)p[2]) / 3;
}

static double mean_lum(const struct img *im)
{
    double s = 0;
    int x, y;
    for (y = 0; y < im->h; y++)
        for (x = 0; x < im->w; x++)
            s += lum(im, x, y);
    return s / ((double)im->w * im->h);
}

/* Writes the rectangle r of src, each pixel scaled to k x k (nearest, so
 * the noise stays visible), as a PNG. */
static int write_crop(const struct img *src, const struct rect *r, int k, const char *path)
{
    struct img o;
    struct err e;
    int x, y, c, rc;
    if (img_alloc(&o, r->w * k, r->h * k, &e))
        return tool_die(TOOL, "out of memory", path);
    for (y = 0; y < o.h; y++)
        for (x = 0; x < o.w; x++)
            for (c = 0; c < 3; c++)
                o.rgb[3 * ((size_t)y * o.w + x) + c] =
                    src->rgb[3 * ((size_t)(r->y + y / k) * src->w + (size_t)(r->x + x / k)) + c];
    rc = img_write_file(&o, path, &e);
    img_free(&o);
    return rc ? tool_die(TOOL, e.msg, path) : 0;
}

/* White outlines of the crop rectangles, so a reader finds them. */
static void outline(struct img *o, const struct rect *r, int nr)
{
    int i, x, y, c;
    for (i = 0; i < nr; i++)
        for (y = r[i].y; y < r[i].y + r[i].h; y++)
            for (x = r[i].x; x < r[i].x + r[i].w; x++)
                if (y == r[i].y || y == r[i].y + r[i].h - 1 || x == r[i].x ||
                    x == r[i].x + r[i].w - 1)
                    for (c = 0; c < 3; c++)
                        o->rgb[3 * ((size_t)y * o->w + x) + c] = 1.0f;
}

/* The error map: |image - reference| / reference per pixel on the
 * channel mean, the reference floored at 1 % of its image mean (black
 * background would divide by zero), coloured on a log scale from 1 % to
 * 100 % (pictures colorbar draws the scale). */
static int write_errmap(const struct img *im, const struct img *ref, const struct rect *r, int nr,
                        const char *path)
{
    struct img o;
    struct err e;
    double floor_ = 0.01 * mean_lum(ref);
    int x, y, c, rc;
    if (img_alloc(&o, im->w, im->h, &e))
        return tool_die(TOOL, "out of memory", path);
    for (y = 0; y < im->h; y++)
        for (x = 0; x < im->w; x++) {
            double rv = lum(ref, x, y), d = fabs(lum(im, x, y) - rv);
            unsigned char rgb[3];
            rl_colour(rl_errpos(d / (rv > floor_ ? rv : floor_), 0.01, 1.0), rgb);
            for (c = 0; c < 3; c++)
                o.rgb[3 * ((size_t)y * o.w + x) + c] = linear_of(rgb[c]);
        }
    outline(&o, r, nr);
    rc = img_write_file(&o, path, &e);
    img_free(&o);
    return rc ? tool_die(TOOL, e.msg, path) : 0;
}

/* Relative RMSE inside r: RMSE over its pixels and channels / the
 * reference's mean there. */
static double region_rel_rmse(const struct img *im, const struct img *ref, const struct rect *r)
{
    double s2 = 0, sr = 0;
    int x, y, c;
    for (y = r->y; y < r->y + r->h; y++)
        for (x = r->x; x < r->x + r->w; x++)
            for (c = 0; c < 3; c++) {
                size_t i = 3 * ((size_t)y * ref->w + x) + c;
                double d = (double)im->rgb[i] - (double)ref->rgb[i];
                s2 += d * d;
                sr += (double)ref->rgb[i];
            }
    return sr > 0 ? sqrt(s2 / (3.0 * r->w * r->h)) / (sr / (3.0 * r->w * r->h)) : (double)NAN;
}

static int parse_rect(const char *s, struct rect *r, int w, int h)
{
    const char *eq = strchr(s, '=');
    if (!eq || eq - s >= (long)sizeof r->name ||
        sscanf(eq + 1, "%d,%d,%d,%d", &r->x, &r->y, &r->w, &r->h) != 4)
        return -1;
    memcpy(r->name, s, (size_t)(eq - s));
    r->name[eq - s] = '\0';
    return r->x >= 0 && r->y >= 0 && r->w > 0 && r->h > 0 && r->x + r->w <= w && r->y + r->h <= h
               ? 0
               : -1;
}

/* One image's files and its markdown row: a crop per rectangle, the
 * error map (not for the reference itself), relative RMSE per region. */
static int one_image(const char *label, const struct img *im, const struct img *ref,
                     const struct rect *r, int nr, int k, const char *dir, const char *name)
{
    char path[1024];
    int i, isref = strcmp(label, "ref") == 0;
    printf("| %s |", label);
    for (i = 0; i < nr; i++) {
        snprintf(path, sizeof path, "%s/%s-%s-%s.png", dir, name, label, r[i].name);
        if (write_crop(im, &r[i], k, path))
            return 1;
        if (!isref)
            printf(" %.4f |", region_rel_rmse(im, ref, &r[i]));
    }
    if (!isref) {
        struct rect all = {"all", 0, 0, ref->w, ref->h};
        snprintf(path, sizeof path, "%s/%s-%s-err.png", dir, name, label);
        if (write_errmap(im, ref, r, nr, path))
            return 1;
        printf(" %.4f |", region_rel_rmse(im, ref, &all));
    }
    printf("\n");
    return 0;
}

static int cmd_images(int argc, char **argv)
{
    struct img ref, im;
    struct err e;
    struct rect r[4];
    const char *refp = NULL, *dir = ".", *name = "scene";
    int i, nr = 0, k = 3, rc = 0;
    for (i = 2; i + 1 < argc && argv[i][0] == '-'; i += 2) {
        if (strcmp(argv[i], "--ref") == 0) refp = argv[i + 1];
        else if (strcmp(argv[i], "--dir") == 0) dir = argv[i + 1];
        else if (strcmp(argv[i], "--name") == 0) name = argv[i + 1];
        else if (strcmp(argv[i], "--scale") == 0) k = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--rect") != 0 || nr == 4 || !refp)
            return tool_die(TOOL, "bad option (give --ref before --rect)", argv[i]);
        else if (img_read_pfm(refp, &ref, &e) || parse_rect(argv[i + 1], &r[nr++], ref.w, ref.h))
            return tool_die(TOOL, "bad --ref or --rect", argv[i + 1]);
        else
            img_free(&ref);
    }
    if (!refp || k < 1 || k > 16 || img_read_pfm(refp, &ref, &e))
        return tool_die(TOOL, "images needs a readable --ref", refp);
    if (one_image("ref", &ref, &ref, r, nr, k, dir, name))
        return 1;
    for (; i < argc && rc == 0; i++) {
        const char *eq = strchr(argv[i], '=');
        char label[32];
        if (!eq || eq - argv[i] >= (long)sizeof label || img_read_pfm(eq + 1, &im, &e))
            return tool_die(TOOL, "expected ALGO=IMAGE.pfm", argv[i]);
        memcpy(label, argv[i], (size_t)(eq - argv[i]));
        label[eq - argv[i]] = '\0';
        rc = im.w != ref.w || im.h != ref.h ? tool_die(TOOL, "size differs from the reference", eq + 1)
                                             : one_image(label, &im, &ref, r, nr, k, dir, name);
        img_free(&im);
    }
    img_free(&ref);
    return rc;
}

/* The colour bar of the error maps as an SVG: the map sampled in 64
 * steps, ticks at 1, 3, 10, 30 and 100 %. */
static int cmd_colorbar(int argc, char **argv)
{
    static const double ticks[5] = {0.01, 0.03, 0.1, 0.3, 1.0};
    FILE *f;
    int i;
    if (argc != 3 || !(f = fopen(argv[2], "w")))
        return tool_die(TOOL, "colorbar needs an output file", argc >= 3 ? argv[2] : NULL);
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
               "width=\"440\" height=\"70\" font-family=\"sans-serif\" font-size=\"12\">\n"
               "<rect width=\"440\" height=\"70\" fill=\"white\"/>\n");
    for (i = 0; i < 64; i++) {
        unsigned char c[3];
        rl_colour((i + 0.5) / 64, c);
        fprintf(f, "<rect x=\"%.2f\" y=\"22\" width=\"6.3\" height=\"20\" fill=\"#%02x%02x%02x\"/>\n",
                20 + i * 6.25, c[0], c[1], c[2]);
    }
    for (i = 0; i < 5; i++) {
        double x = 20 + 400 * rl_errpos(ticks[i], 0.01, 1.0);
        fprintf(f, "<line x1=\"%.1f\" y1=\"42\" x2=\"%.1f\" y2=\"48\" stroke=\"black\"/>\n"
                   "<text x=\"%.1f\" y=\"62\" text-anchor=\"middle\">%g %%</text>\n",
                x, x, x, ticks[i] * 100);
    }
    fprintf(f, "<text x=\"220\" y=\"15\" text-anchor=\"middle\">|image - reference| / reference "
               "(channel mean), log scale</text>\n</svg>\n");
    return fclose(f) ? tool_die(TOOL, "cannot write", argv[2]) : 0;
}

int main(int argc, char **argv)
{
    const char *c = argc > 1 ? argv[1] : "";
    if (strcmp(c, "images") == 0)
        return cmd_images(argc, argv);
    if (strcmp(c, "colorbar") == 0)
        return cmd_colorbar(argc, argv);
    fprintf(stderr, "usage: pictures images|colorbar ... (tools/results/pictures.c says what each does)\n");
    return 2;
}
