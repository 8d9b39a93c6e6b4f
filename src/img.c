/* img.c -- see img.h.
 *
 * Layout: the float image is the only pixel store; every encoder converts
 * one row at a time into a small byte buffer and hands it to the sink, so
 * no encoder holds a second full copy -- except PNG, whose LZ77 matcher
 * looks back up to 32 KiB across rows and therefore filters the whole image
 * into one byte array first (3 bytes per pixel next to the image's 12).
 * The deflate output is cut into IDAT chunks of PNG_IDAT_MAX bytes as it is
 * produced.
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
    if (!im->rgb)
        return err_set(e, NULL, 0, "out of memory for a %dx%d image", w, h);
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

static void img_put_u32be(unsigned char *p, uint32_t u)
{
    p[0] = (unsigned char)(u >> 24);
    p[1] = (unsigned char)(u >> 16 & 0xffu);
    p[2] = (unsigned char)(u >> 8 & 0xffu);
    p[3] = (unsigned char)(u & 0xffu);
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
    /* PFM scale -1: little-endian, unit scale [pbrt-v4 WritePFM]. */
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

/* ---- PNG: filtering [PNG spec, 9 and 12.8] ------------------------------ */

#define PNG_IDAT_MAX 32768u   /* bytes of zlib stream per IDAT chunk */
#define PNG_WINDOW 32768u     /* deflate's largest match distance [RFC 1951] */
#define PNG_HASH_BITS 15
#define PNG_CHAIN 32          /* candidates tried per position: speed vs size */
#define PNG_MIN_MATCH 3
#define PNG_MAX_MATCH 258

static int png_paeth(int a, int b, int c)
{
    int p = a + b - c;
    int pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
    if (pa <= pb && pa <= pc)
        return a;
    return pb <= pc ? b : c;
}

/* Filter one row `cur` (prev = row above, zeros for the first) with filter
 * type f into out; returns the heuristic cost: the sum of the filtered
 * bytes read as signed values, in absolute value [PNG spec 12.8]. */
static unsigned long png_filter_row(int f, const unsigned char *cur,
                                    const unsigned char *prev, size_t stride,
                                    unsigned char *out)
{
    unsigned long cost = 0;
    size_t x;
    for (x = 0; x < stride; x++) {
        int a = x >= 3 ? cur[x - 3] : 0, b = prev[x], c = x >= 3 ? prev[x - 3] : 0;
        int pred = 0, v;
        switch (f) {
        case 1: pred = a; break;
        case 2: pred = b; break;
        case 3: pred = (a + b) / 2; break;
        case 4: pred = png_paeth(a, b, c); break;
        default: pred = 0; break;
        }
        v = (cur[x] - pred) & 0xff;
        out[x] = (unsigned char)v;
        cost += (unsigned long)(v < 128 ? v : 256 - v);
    }
    return cost;
}

/* The whole image as PNG scanlines: per row one filter-type byte and the
 * filtered RGB8 bytes.  Returns NULL on overflow or out of memory. */
static unsigned char *png_filter_image(const struct img *im, size_t *out_n)
{
    size_t stride = (size_t)im->w * 3, pos = 0;
    unsigned char *out, *raw, *cand;
    int x, y, f;
    if ((size_t)im->h > SIZE_MAX / (stride + 1))
        return NULL;
    *out_n = (stride + 1) * (size_t)im->h;
    out = malloc(*out_n);
    raw = calloc(2, stride);
    cand = malloc(5 * stride);
    if (!out || !raw || !cand) {
        free(out);
        free(raw);
        free(cand);
        return NULL;
    }
    for (y = 0; y < im->h; y++) {
        unsigned char *cur = raw + (size_t)(y & 1) * stride;
        unsigned char *prev = raw + (size_t)((y + 1) & 1) * stride;
        const float *src = im->rgb + (size_t)y * stride;
        unsigned long best_cost = 0;
        int best = 0;
        for (x = 0; x < im->w * 3; x++)
            cur[x] = img_srgb8(src[x]);
        for (f = 0; f < 5; f++) {
            unsigned long c = png_filter_row(f, cur, prev, stride, cand + (size_t)f * stride);
            if (f == 0 || c < best_cost) {
                best_cost = c;
                best = f;
            }
        }
        out[pos++] = (unsigned char)best;
        memcpy(out + pos, cand + (size_t)best * stride, stride);
        pos += stride;
    }
    free(raw);
    free(cand);
    return out;
}

/* ---- PNG: chunks, CRC-32, Adler-32 -------------------------------------- */

struct png_out {
    img_sink_fn sink;
    void *ctx;
    uint32_t crc_table[256];
    unsigned char buf[PNG_IDAT_MAX]; /* pending IDAT payload */
    size_t len;
    uint32_t bitbuf; /* deflate bits not yet whole bytes, LSB first */
    int nbits;
    int failed;
};

/* CRC-32 of ISO 3309 / ITU-T V.42, reflected polynomial 0xEDB88320, as the
 * PNG spec's Annex D describes; the table lives in the writer, not a global. */
static void png_crc_init(uint32_t *t)
{
    uint32_t n, c;
    int k;
    for (n = 0; n < 256; n++) {
        c = n;
        for (k = 0; k < 8; k++)
            c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        t[n] = c;
    }
}

static uint32_t png_crc(const uint32_t *t, uint32_t crc, const unsigned char *p, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        crc = t[(crc ^ p[i]) & 0xffu] ^ (crc >> 8);
    return crc;
}

/* Adler-32 [RFC 1950 8.2]; 5552 is the largest run before s2 can overflow. */
static uint32_t png_adler32(const unsigned char *p, size_t n)
{
    uint32_t s1 = 1, s2 = 0;
    while (n > 0) {
        size_t k = n < 5552 ? n : 5552;
        n -= k;
        while (k--) {
            s1 += *p++;
            s2 += s1;
        }
        s1 %= 65521u;
        s2 %= 65521u;
    }
    return s2 << 16 | s1;
}

static int png_chunk(struct png_out *o, const char *type, const unsigned char *data, size_t n)
{
    unsigned char hdr[8], tail[4];
    uint32_t crc;
    img_put_u32be(hdr, (uint32_t)n);
    memcpy(hdr + 4, type, 4);
    crc = png_crc(o->crc_table, 0xffffffffu, hdr + 4, 4);
    crc = png_crc(o->crc_table, crc, data, n) ^ 0xffffffffu;
    img_put_u32be(tail, crc);
    if (o->sink(o->ctx, hdr, 8) || (n && o->sink(o->ctx, data, n)) ||
        o->sink(o->ctx, tail, 4))
        return o->failed = -1;
    return 0;
}

static void png_byte(struct png_out *o, unsigned char b)
{
    o->buf[o->len++] = b;
    if (o->len == PNG_IDAT_MAX) {
        if (!o->failed)
            png_chunk(o, "IDAT", o->buf, o->len);
        o->len = 0;
    }
}

/* ---- PNG: fixed-Huffman deflate [RFC 1951 3.2.5, 3.2.6] ----------------- */

/* Append n <= 24 bits, least significant first [RFC 1951 3.1.1]. */
static void png_bits(struct png_out *o, uint32_t value, int n)
{
    o->bitbuf |= value << o->nbits;
    o->nbits += n;
    while (o->nbits >= 8) {
        png_byte(o, (unsigned char)(o->bitbuf & 0xffu));
        o->bitbuf >>= 8;
        o->nbits -= 8;
    }
}

/* Huffman codes are defined most significant bit first, so reverse them. */
static void png_code(struct png_out *o, uint32_t code, int len)
{
    uint32_t r = 0;
    int i;
    for (i = 0; i < len; i++)
        r |= ((code >> i) & 1u) << (len - 1 - i);
    png_bits(o, r, len);
}

/* The fixed literal/length code of RFC 1951 3.2.6. */
static void png_symbol(struct png_out *o, int sym)
{
    if (sym < 144)
        png_code(o, 0x30u + (uint32_t)sym, 8);
    else if (sym < 256)
        png_code(o, 0x190u + (uint32_t)(sym - 144), 9);
    else if (sym < 280)
        png_code(o, (uint32_t)(sym - 256), 7);
    else
        png_code(o, 0xC0u + (uint32_t)(sym - 280), 8);
}

static void png_match(struct png_out *o, int len, int dist)
{
    static const short lbase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,
                                    15, 17, 19, 23, 27, 31, 35, 43, 51,  59,
                                    67, 83, 99, 115, 131, 163, 195, 227, 258};
    static const unsigned char lextra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1,
                                             1, 1, 2, 2, 2, 2, 3, 3, 3, 3,
                                             4, 4, 4, 4, 5, 5, 5, 5, 0};
    static const unsigned short dbase[30] = {
        1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
        193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
    static const unsigned char dextra[30] = {0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
                                             6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
    int i = 28, j = 29;
    while (lbase[i] > len)
        i--;
    while (dbase[j] > dist)
        j--;
    png_symbol(o, 257 + i);
    png_bits(o, (uint32_t)(len - lbase[i]), lextra[i]);
    png_code(o, (uint32_t)j, 5); /* fixed distance codes are 5 bits */
    png_bits(o, (uint32_t)(dist - dbase[j]), dextra[j]);
}

/* Hash chains over 3-byte prefixes; positions stored +1 so 0 means none. */
struct png_lz {
    size_t head[1u << PNG_HASH_BITS];
    size_t prev[PNG_WINDOW];
};

static size_t png_hash(const unsigned char *p)
{
    uint32_t v = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16;
    return (size_t)((v * 2654435761u) & 0xffffffffu) >> (32 - PNG_HASH_BITS);
}

static void png_insert(struct png_lz *lz, const unsigned char *d, size_t n, size_t i)
{
    size_t h;
    if (i + PNG_MIN_MATCH > n)
        return;
    h = png_hash(d + i);
    lz->prev[i & (PNG_WINDOW - 1)] = lz->head[h];
    lz->head[h] = i + 1;
}

/* Longest earlier match for position i within the window, or 0. */
static size_t png_longest(const struct png_lz *lz, const unsigned char *d, size_t n,
                          size_t i, size_t *dist)
{
    size_t best = 0, cand, limit = n - i < PNG_MAX_MATCH ? n - i : PNG_MAX_MATCH;
    int depth = PNG_CHAIN;
    if (limit < PNG_MIN_MATCH)
        return 0;
    cand = lz->head[png_hash(d + i)];
    while (cand && depth-- > 0) {
        size_t c = cand - 1, k = 0;
        if (i - c > PNG_WINDOW)
            break;
        while (k < limit && d[c + k] == d[i + k])
            k++;
        if (k > best) {
            best = k;
            *dist = i - c;
            if (k == limit)
                break;
        }
        cand = lz->prev[c & (PNG_WINDOW - 1)];
    }
    return best >= PNG_MIN_MATCH ? best : 0;
}

/* zlib stream [RFC 1950]: header, one final fixed-Huffman block with greedy
 * LZ77, end-of-block, byte alignment, Adler-32 of the uncompressed data. */
static int png_zlib(struct png_out *o, struct png_lz *lz, const unsigned char *d, size_t n)
{
    size_t i = 0, k;
    uint32_t adler = png_adler32(d, n);
    png_byte(o, 0x78); /* CM = 8 (deflate), CINFO = 7 (32 KiB window) */
    png_byte(o, 0x01); /* FCHECK: 0x7801 is a multiple of 31 */
    png_bits(o, 1, 1); /* BFINAL */
    png_bits(o, 1, 2); /* BTYPE = 01, fixed Huffman */
    while (i < n && !o->failed) {
        size_t dist = 0, len = png_longest(lz, d, n, i, &dist);
        if (len) {
            png_match(o, (int)len, (int)dist);
            for (k = 0; k < len; k++)
                png_insert(lz, d, n, i + k);
            i += len;
        } else {
            png_symbol(o, d[i]);
            png_insert(lz, d, n, i);
            i++;
        }
    }
    png_symbol(o, 256); /* end of block */
    if (o->nbits > 0)
        png_bits(o, 0, 8 - o->nbits);
    for (k = 0; k < 4; k++)
        png_byte(o, (unsigned char)(adler >> (24 - 8 * k) & 0xffu));
    if (o->len > 0 && !o->failed)
        png_chunk(o, "IDAT", o->buf, o->len);
    return o->failed ? -1 : 0;
}

int img_write_png(const struct img *im, img_sink_fn sink, void *ctx)
{
    static const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    static const unsigned char srgb_intent[1] = {0}; /* perceptual */
    unsigned char ihdr[13];
    struct png_out *o;
    struct png_lz *lz;
    unsigned char *filt;
    size_t n = 0;
    int rc = -1;
    if (!img_valid(im) || !sink)
        return -1;
    filt = png_filter_image(im, &n);
    o = malloc(sizeof *o);
    lz = calloc(1, sizeof *lz);
    if (filt && o && lz) {
        o->sink = sink;
        o->ctx = ctx;
        o->len = 0;
        o->bitbuf = 0;
        o->nbits = 0;
        o->failed = 0;
        png_crc_init(o->crc_table);
        img_put_u32be(ihdr, (uint32_t)im->w);
        img_put_u32be(ihdr + 4, (uint32_t)im->h);
        ihdr[8] = 8;  /* bit depth */
        ihdr[9] = 2;  /* colour type: RGB */
        ihdr[10] = 0; /* deflate */
        ihdr[11] = 0; /* adaptive filtering */
        ihdr[12] = 0; /* no interlace */
        if (sink(ctx, sig, sizeof sig) == 0 && png_chunk(o, "IHDR", ihdr, 13) == 0 &&
            png_chunk(o, "sRGB", srgb_intent, 1) == 0 && png_zlib(o, lz, filt, n) == 0 &&
            png_chunk(o, "IEND", NULL, 0) == 0)
            rc = 0;
    }
    free(filt);
    free(o);
    free(lz);
    return rc;
}

/* ---- files: extension dispatch, path.tmp + rename ---------------------- */

enum img_kind { IMG_UNKNOWN = 0, IMG_PFM, IMG_PPM, IMG_PNG };

static enum img_kind img_kind_of(const char *path)
{
    static const char *const ext[3] = {"pfm", "ppm", "png"};
    const char *dot = path ? strrchr(path, '.') : NULL;
    int k, i;
    if (!dot || strchr(dot, '/') || strlen(dot + 1) != 3)
        return IMG_UNKNOWN;
    for (k = 0; k < 3; k++) {
        for (i = 0; i < 3; i++) {
            int c = (unsigned char)dot[1 + i];
            if (c >= 'A' && c <= 'Z') /* ASCII fold, independent of locale */
                c += 'a' - 'A';
            if (c != ext[k][i])
                break;
        }
        if (i == 3)
            return (enum img_kind)(IMG_PFM + k);
    }
    return IMG_UNKNOWN;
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

/* Encode into an open file; returns 0 or an errno-style code (ENOMEM when
 * the encoder failed without a write error). */
static int img_encode_file(const struct img *im, enum img_kind kind, FILE *f)
{
    struct img_file_sink s;
    int rc;
    s.f = f;
    s.err = 0;
    if (kind == IMG_PFM)
        rc = img_write_pfm(im, img_file_write, &s);
    else if (kind == IMG_PPM)
        rc = img_write_ppm(im, img_file_write, &s);
    else
        rc = img_write_png(im, img_file_write, &s);
    if (rc == 0)
        return 0;
    return s.err ? s.err : ENOMEM;
}

int img_write_file(const struct img *im, const char *path, struct err *e)
{
    enum img_kind kind = img_kind_of(path);
    const char *step = "write";
    char *tmp;
    FILE *f;
    int code;
    if (kind == IMG_UNKNOWN)
        return err_set(e, path, 0, "unknown image extension (want .pfm, .ppm or .png)");
    if (!img_valid(im))
        return err_set(e, path, 0, "cannot write an empty image");
    tmp = malloc(strlen(path) + 5);
    if (!tmp)
        return err_set(e, path, 0, "out of memory");
    strcpy(tmp, path);
    strcat(tmp, ".tmp");
    errno = 0;
    f = fopen(tmp, "wb");
    if (!f) {
        code = errno ? errno : EIO;
        err_set(e, path, 0, "cannot create '%s': %s", tmp, strerror(code));
        free(tmp);
        return -1;
    }
    code = img_encode_file(im, kind, f);
    errno = 0;
    if (code == 0 && fflush(f) != 0) {
        step = "flush";
        code = errno ? errno : EIO;
    }
    errno = 0;
    if (fclose(f) != 0 && code == 0) {
        step = "close";
        code = errno ? errno : EIO;
    }
    errno = 0;
    if (code == 0 && rename(tmp, path) != 0) {
        step = "rename";
        code = errno ? errno : EIO;
    }
    if (code != 0) {
        remove(tmp);
        err_set(e, path, 0, "cannot %s '%s': %s", step, tmp, strerror(code));
        free(tmp);
        return -1;
    }
    free(tmp);
    return 0;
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

/* Copy path into e->file so messages read "path: ...". */
static void img_err_file(struct err *e, const char *path)
{
    if (e)
        snprintf(e->file, sizeof e->file, "%s", path);
}

int img_read_pfm(const char *path, struct img *im, struct err *e)
{
    FILE *f;
    unsigned char *buf = NULL, *p;
    size_t len = 0, cap = 0, got;
    int rc, code;
    im->w = im->h = 0;
    im->rgb = NULL;
    errno = 0;
    f = fopen(path, "rb");
    if (!f)
        return err_set(e, path, 0, "cannot open: %s", strerror(errno ? errno : EIO));
    for (;;) {
        if (len == cap) {
            cap = cap ? cap * 2 : 65536;
            p = cap > len ? realloc(buf, cap) : NULL;
            if (!p) {
                free(buf);
                fclose(f);
                return err_set(e, path, 0, "out of memory reading the file");
            }
            buf = p;
        }
        got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0)
            break;
    }
    code = ferror(f);
    fclose(f);
    if (code) {
        free(buf);
        return err_set(e, path, 0, "read error");
    }
    rc = img_read_pfm_mem(buf, len, im, e);
    if (rc)
        img_err_file(e, path);
    free(buf);
    return rc;
}
