/* img.c -- see img.h.
 *
 * Layout: the float image is the only pixel store; every encoder converts
 * one row at a time into a small byte buffer and hands it to the sink, so
 * no encoder holds a second full copy -- except PNG (the encoder itself is
 * png.c, fed sRGB rows by img_png_row), whose LZ77 matcher looks back up to
 * 32 KiB across rows and therefore filters the whole image into one byte
 * array first (3 bytes per pixel next to the image's 12).
 *
 * Byte order is decided by arithmetic on uint32_t (memcpy a float in, shift
 * bytes out), never by #ifdef, so the same code is right on any host.
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"
#include "png.h"
#include "port.h"

/* ---- images and small helpers ------------------------------------------ */

int img_alloc(struct img *im, int w, int h, struct err *e)
{
    size_t n;
    im->w = im->h = 0;
    im->rgb = NULL;
    if (w < 1 || h < 1 || w > IMG_MAX_DIM || h > IMG_MAX_DIM)
        return err_set(e, NULL, 0, "image size %dx%d out of range (1..%d)", w, h,
                       IMG_MAX_DIM);
    n = (size_t)w;
    if ((size_t)h > SIZE_MAX / (3 * sizeof(float)) / n)
        return err_set(e, NULL, 0, "image %dx%d too large for this machine", w, h);
    n *= (size_t)h;
    im->rgb = calloc(n * 3, sizeof(float));
    if (!im->rgb) {
        char what[64];
        snprintf(what, sizeof what, "a %dx%d image", w, h);
        return err_oom(e, NULL, 0, what, n * 3 * sizeof(float));
    }
    im->w = w;
    im->h = h;
    return 0;
}

void img_free(struct img *im)
{
    free(im->rgb);
    im->rgb = NULL;
    im->w = im->h = 0;
}

static int img_valid(const struct img *im)
{
    return im && im->rgb && im->w > 0 && im->h > 0;
}

unsigned char img_srgb8(float linear)
{
    double v = (double)linear, s;
    if (!(v > 0.0)) /* also catches NaN */
        return 0;
    if (v >= 1.0)
        return 255;
    /* IEC 61966-2-1 piecewise curve; s < 1 here, so the rounding below stays
     * within 0..255. */
    s = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
    return (unsigned char)(s * 255.0 + 0.5);
}

static void img_put_f32le(unsigned char *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    p[0] = (unsigned char)(u & 0xffu);
    p[1] = (unsigned char)(u >> 8 & 0xffu);
    p[2] = (unsigned char)(u >> 16 & 0xffu);
    p[3] = (unsigned char)(u >> 24);
}

static float img_get_f32(const unsigned char *p, int big_endian)
{
    uint32_t u;
    float f;
    if (big_endian)
        u = (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
    else
        u = (uint32_t)p[3] << 24 | (uint32_t)p[2] << 16 | (uint32_t)p[1] << 8 | p[0];
    memcpy(&f, &u, sizeof f);
    return f;
}

int img_buf_sink(void *ctx, const void *data, size_t n)
{
    struct img_buf *b = ctx;
    if (n > SIZE_MAX - b->len)
        return -1;
    if (b->len + n > b->cap) {
        size_t nc = b->cap ? b->cap : 256;
        unsigned char *p;
        while (nc < b->len + n)
            nc = nc > SIZE_MAX / 2 ? b->len + n : nc * 2;
        p = realloc(b->data, nc);
        if (!p)
            return -1;
        b->data = p;
        b->cap = nc;
    }
    if (n)
        memcpy(b->data + b->len, data, n);
    b->len += n;
    return 0;
}

void img_buf_free(struct img_buf *b)
{
    free(b->data);
    b->data = NULL;
    b->len = b->cap = 0;
}

/* ---- PFM and PPM writers ------------------------------------------------ */

/* Header, then one encoded row at a time: PFM (float) bottom row first as
 * little-endian floats, PPM (!float) top row first as sRGB bytes. */
static int img_write_netpbm(const struct img *im, int pfm, img_sink_fn sink, void *ctx)
{
    char head[64];
    unsigned char *row;
    size_t bytes = (size_t)im->w * (pfm ? 12 : 3);
    int x, y, n, rc = 0;
    if (!img_valid(im) || !sink)
        return -1;
    /* PFM scale -1: little-endian, unit scale [pbrt-v4, util/image.cpp, WritePFM]. */
    n = snprintf(head, sizeof head, pfm ? "PF\n%d %d\n-1\n" : "P6\n%d %d\n255\n", im->w,
                 im->h);
    if (sink(ctx, head, (size_t)n) || !(row = malloc(bytes)))
        return -1;
    for (y = 0; y < im->h && rc == 0; y++) {
        const float *src = im->rgb + (size_t)(pfm ? im->h - 1 - y : y) * (size_t)im->w * 3;
        for (x = 0; x < im->w * 3; x++) {
            if (pfm)
                img_put_f32le(row + 4 * x, src[x]);
            else
                row[x] = img_srgb8(src[x]);
        }
        rc = sink(ctx, row, bytes);
    }
    free(row);
    return rc ? -1 : 0;
}

int img_write_pfm(const struct img *im, img_sink_fn sink, void *ctx)
{
    return img_write_netpbm(im, 1, sink, ctx);
}

int img_write_ppm(const struct img *im, img_sink_fn sink, void *ctx)
{
    return img_write_netpbm(im, 0, sink, ctx);
}

/* ---- PNG: png.c fed with sRGB rows --------------------------------------- */

/* One row of the float image as sRGB bytes: png.c pulls the rows one at a
 * time, so only its filtered copy (3 bytes a pixel) exists next to ours. */
static void img_png_row(const void *ctx, int y, unsigned char *rgb)
{
    const struct img *im = ctx;
    const float *src = im->rgb + (size_t)y * (size_t)im->w * 3;
    int x;
    for (x = 0; x < im->w * 3; x++)
        rgb[x] = img_srgb8(src[x]);
}

int img_write_png(const struct img *im, img_sink_fn sink, void *ctx)
{
    if (!img_valid(im) || !sink)
        return -1;
    return png_encode(im->w, im->h, img_png_row, im, sink, ctx);
}

/* ---- files: extension dispatch, through io.c's atomic outputs ---------- */

enum img_kind { IMG_UNKNOWN = 0, IMG_PFM, IMG_PPM, IMG_PNG };

/* The kind a three-letter name spells (ASCII case folded, independent of
 * locale), IMG_UNKNOWN if none. */
static enum img_kind img_kind3(const char *s)
{
    static const char *const ext[3] = {"pfm", "ppm", "png"};
    int k, i;
    for (k = 0; k < 3; k++) {
        for (i = 0; i < 3; i++) {
            int c = (unsigned char)s[i];
            if (c >= 'A' && c <= 'Z')
                c += 'a' - 'A';
            if (c != ext[k][i])
                break;
        }
        if (i == 3)
            return (enum img_kind)(IMG_PFM + k);
    }
    return IMG_UNKNOWN;
}

/* 1 if name begins with a FORMAT: prefix ("pfm:-", "png:out"). */
static int img_has_prefix(const char *name)
{
    return name && strlen(name) > 4 && name[3] == ':' && img_kind3(name) != IMG_UNKNOWN;
}

static enum img_kind img_kind_of(const char *path)
{
    const char *dot = path ? strrchr(path, '.') : NULL;
    if (img_has_prefix(path))
        return img_kind3(path);
    if (!dot || strchr(dot, '/') || strlen(dot + 1) != 3)
        return IMG_UNKNOWN;
    return img_kind3(dot + 1);
}

const char *img_file_part(const char *name)
{
    return img_has_prefix(name) ? name + 4 : name;
}

int img_ext_known(const char *path)
{
    return img_kind_of(path) != IMG_UNKNOWN;
}

struct img_file_sink {
    FILE *f;
    int err; /* errno of the first failed fwrite */
};

static int img_file_write(void *ctx, const void *data, size_t n)
{
    struct img_file_sink *s = ctx;
    errno = 0;
    if (fwrite(data, 1, n, s->f) != n) {
        s->err = errno ? errno : EIO;
        return -1;
    }
    return 0;
}

int img_write_to(const struct img *im, struct io_out *o, struct err *e)
{
    return img_write_named(im, o->path, o, e);
}

int img_name_is_pfm(const char *name)
{
    return img_kind_of(name) == IMG_PFM;
}

int img_write_named(const struct img *im, const char *name, struct io_out *o, struct err *e)
{
    enum img_kind kind = img_kind_of(name);
    struct img_file_sink s;
    int rc;
    if (kind == IMG_UNKNOWN || !img_valid(im)) {
        io_out_abort(o);
        return err_set(e, o->path, 0, kind == IMG_UNKNOWN
                                          ? "unknown image extension (want .pfm, .ppm or .png)"
                                          : "cannot write an empty image");
    }
    s.f = o->f;
    s.err = 0;
    if (kind == IMG_PFM)
        rc = img_write_pfm(im, img_file_write, &s);
    else if (kind == IMG_PPM)
        rc = img_write_ppm(im, img_file_write, &s);
    else
        rc = img_write_png(im, img_file_write, &s);
    if (rc != 0) {
        io_out_abort(o);
        return err_set(e, o->path, 0, "cannot write: %s",
                       s.err ? strerror(s.err) : "out of memory encoding the image");
    }
    return io_out_close(o, e);
}

int img_write_file(const struct img *im, const char *path, struct err *e)
{
    struct io_out o;
    if (img_kind_of(path) == IMG_UNKNOWN)
        return err_set(e, path, 0, "unknown image extension (want .pfm, .ppm or .png)");
    if (!img_valid(im))
        return err_set(e, path, 0, "cannot write an empty image");
    if (io_out_open(&o, img_file_part(path), e) || img_write_named(im, path, &o, e))
        return -1;
    return io_out_commit(&o, e);
}

/* ---- PFM reader ---------------------------------------------------------- */

struct pfm_lex {
    const unsigned char *p;
    size_t n, i;
};

static int pfm_is_space(int c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* Skip whitespace; -1 unless at least one byte was skipped (the header
 * fields must be separated). */
static int pfm_space(struct pfm_lex *l)
{
    size_t start = l->i;
    while (l->i < l->n && pfm_is_space(l->p[l->i]))
        l->i++;
    return l->i > start ? 0 : -1;
}

/* A decimal size in 1..IMG_MAX_DIM. */
static int pfm_size(struct pfm_lex *l, const char *what, int *out, struct err *e)
{
    long v = 0;
    size_t start = l->i;
    while (l->i < l->n && l->p[l->i] >= '0' && l->p[l->i] <= '9') {
        v = v * 10 + (l->p[l->i++] - '0');
        if (v > IMG_MAX_DIM)
            return err_set(e, NULL, 0, "PFM header: %s larger than %d", what, IMG_MAX_DIM);
    }
    if (l->i == start)
        return err_set(e, NULL, 0, "PFM header: expected the %s (a decimal number)", what);
    if (v < 1)
        return err_set(e, NULL, 0, "PFM header: %s must be at least 1", what);
    *out = (int)v;
    return 0;
}

/* The scale: a decimal real token, finite and non-zero. */
static int pfm_scale(struct pfm_lex *l, double *out, struct err *e)
{
    char tok[64], *end;
    size_t k = 0;
    while (l->i < l->n && !pfm_is_space(l->p[l->i])) {
        int c = l->p[l->i];
        if (k + 1 >= sizeof tok || !((c >= '0' && c <= '9') || c == '.' || c == '-' ||
                                     c == '+' || c == 'e' || c == 'E'))
            return err_set(e, NULL, 0, "PFM header: malformed scale");
        tok[k++] = (char)c;
        l->i++;
    }
    tok[k] = '\0';
    if (k == 0)
        return err_set(e, NULL, 0, "PFM header: expected the scale");
    *out = strtod(tok, &end);
    if (*end != '\0')
        return err_set(e, NULL, 0, "PFM header: malformed scale '%s'", tok);
    if (!isfinite(*out) || *out == 0.0)
        return err_set(e, NULL, 0, "PFM header: scale '%s' must be finite and non-zero", tok);
    return 0;
}

/* Parse "PF"|"Pf" w h scale and the single whitespace byte ending the header. */
static int pfm_header(struct pfm_lex *l, int *w, int *h, int *chans, double *scale,
                      struct err *e)
{
    if (l->n < 2 || l->p[0] != 'P' || (l->p[1] != 'F' && l->p[1] != 'f'))
        return err_set(e, NULL, 0, "not a PFM file (magic is not 'PF' or 'Pf')");
    *chans = l->p[1] == 'F' ? 3 : 1;
    l->i = 2;
    if (pfm_space(l))
        return err_set(e, NULL, 0, "PFM header: expected whitespace after the magic");
    if (pfm_size(l, "width", w, e))
        return -1;
    if (pfm_space(l))
        return err_set(e, NULL, 0, "PFM header: expected whitespace after the width");
    if (pfm_size(l, "height", h, e))
        return -1;
    if (pfm_space(l))
        return err_set(e, NULL, 0, "PFM header: expected whitespace after the height");
    if (pfm_scale(l, scale, e))
        return -1;
    /* Exactly one byte ends the header: the data may begin with bytes that
     * look like whitespace. */
    if (l->i >= l->n)
        return err_set(e, NULL, 0, "PFM header: ends without pixel data");
    l->i++;
    return 0;
}

int img_read_pfm_mem(const void *data, size_t n, struct img *im, struct err *e)
{
    struct pfm_lex l;
    int w = 0, h = 0, chans = 3, big, x, y, c;
    double scale = 1.0;
    float k;
    size_t need;
    const unsigned char *px;
    im->w = im->h = 0;
    im->rgb = NULL;
    l.p = data;
    l.n = data ? n : 0;
    l.i = 0;
    if (pfm_header(&l, &w, &h, &chans, &scale, e))
        return -1;
    /* w, h <= IMG_MAX_DIM; check the byte count against size_t anyway. */
    if ((size_t)h > SIZE_MAX / (size_t)w / (4 * (size_t)chans))
        return err_set(e, NULL, 0, "PFM image %dx%d too large for this machine", w, h);
    need = (size_t)w * (size_t)h * 4 * (size_t)chans;
    if (l.n - l.i < need)
        return err_set(e, NULL, 0, "PFM data truncated: %dx%d needs %lu bytes, found %lu",
                       w, h, (unsigned long)need, (unsigned long)(l.n - l.i));
    if (img_alloc(im, w, h, e))
        return -1;
    big = scale > 0.0; /* the sign of the scale is the byte order */
    k = (float)fabs(scale);
    px = l.p + l.i;
    for (y = h - 1; y >= 0; y--) { /* file rows run bottom to top */
        float *dst = im->rgb + (size_t)y * (size_t)w * 3;
        for (x = 0; x < w; x++, px += 4 * chans) {
            for (c = 0; c < 3; c++) {
                float v = img_get_f32(px + 4 * (chans == 3 ? c : 0), big);
                dst[3 * x + c] = k == 1.0f ? v : v * k;
            }
        }
    }
    return 0;
}

/* The largest PFM file worth reading: the biggest image plus a header
 * (capped to what size_t can count on a 32-bit host). */
static size_t img_pfm_file_max(void)
{
    size_t px = (size_t)IMG_MAX_DIM * IMG_MAX_DIM;
    if ((size_t)-1 / 2 / 12 / IMG_MAX_DIM < IMG_MAX_DIM)
        return (size_t)-1 / 2;
    return 12 * px + 4096;
}

int img_read_pfm(const char *path, struct img *im, struct err *e)
{
    char *buf;
    size_t len;
    int rc;
    im->w = im->h = 0;
    im->rgb = NULL;
    /* bounded: devices, FIFOs and impossible sizes are refused unread */
    if (io_read_file(path, img_pfm_file_max(), &buf, &len, e))
        return -1;
    rc = img_read_pfm_mem(buf, len, im, e);
    if (rc && e)
        err_at(e, path, 0); /* messages read "path: ..." */
    free(buf);
    return rc;
}

double img_mean(const struct img *im)
{
    size_t i, n = (size_t)im->w * (size_t)im->h * 3;
    double sum = 0;
    for (i = 0; i < n; i++)
        sum += (double)im->rgb[i];
    return n ? sum / (double)n : 0;
}

int img_difference(const struct img *a, const struct img *b, struct img_diff *d, struct err *e)
{
    size_t i, n = (size_t)a->w * (size_t)a->h * 3;
    double se = 0, ma = 0, mb = 0, mx = 0, mu = 0;
    if (a->w != b->w || a->h != b->h)
        return err_set(e, NULL, 0, "image sizes differ: %dx%d vs %dx%d", a->w, a->h, b->w, b->h);
    for (i = 0; i < n; i++) {
        double x = (double)a->rgb[i] - (double)b->rgb[i];
        double big = fabs((double)a->rgb[i]) > fabs((double)b->rgb[i]) ? fabs((double)a->rgb[i])
                                                                        : fabs((double)b->rgb[i]);
        double u = x == 0 ? 0 : big > 0 ? fabs(x) / ldexp(1.0, ilogb(big) - 23) : (double)INFINITY;
        mu = u > mu || u != u ? u : mu;
        se += x * x;
        ma += (double)a->rgb[i];
        mb += (double)b->rgb[i];
        if (fabs(x) > mx || x != x) /* a NaN stays */
            mx = fabs(x);
    }
    d->rmse = n ? sqrt(se / (double)n) : 0;
    d->mean_a = n ? ma / (double)n : 0;
    d->mean_b = n ? mb / (double)n : 0;
    d->max_abs = mx;
    d->max_ulps = mu;
    /* relative to the reference's mean: a black reference makes any
     * non-black image infinitely far; NaN anywhere stays NaN */
    d->rel_rmse = d->mean_b > 0 ? d->rmse / d->mean_b
                  : se > 0      ? (double)INFINITY
                                : (se == 0 ? 0.0 : se);
    return 0;
}
