/* test_img.c -- images: sRGB curve, PFM round trips and malformed input,
 * PPM bytes, PNG decoded back by an independent test-side decoder (chunk
 * walk, bitwise CRC-32, Adler-32, a small inflater for stored and fixed
 * Huffman blocks, the five unfilters), and img_write_file's tmp+rename rule.
 */
#include <float.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "img.h"
#include "rng.h"
#include "test.h"

/* ---- helpers ----------------------------------------------------------- */

static void fill_random(struct img *im, uint64_t seed, float lo, float hi)
{
    size_t i, n = (size_t)im->w * (size_t)im->h * 3;
    struct rng r = rng_make(seed, RNG_STREAM_TEST, 0, 0);
    for (i = 0; i < n; i++)
        im->rgb[i] = lo + (hi - lo) * (float)rng_uniform(&r);
}

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static const char *tmpdir(void)
{
    const char *d = getenv("MCPM_TMP");
    return d && d[0] ? d : "build/tmp";
}

/* A sink that fails once `budget` bytes would be exceeded. */
struct limited {
    size_t budget, used;
};
static int limited_sink(void *ctx, const void *data, size_t n)
{
    struct limited *l = ctx;
    (void)data;
    if (l->used + n > l->budget)
        return -1;
    l->used += n;
    return 0;
}

/* ---- sRGB -------------------------------------------------------------- */

static double srgb_decode(int c)
{
    double s = c / 255.0;
    return s <= 0.04045 ? s / 12.92 : pow((s + 0.055) / 1.055, 2.4);
}

static void test_srgb(void)
{
    int c, bad = 0, prev = 0;
    float v;
    TEST_ASSERT(img_srgb8(0.0f) == 0, "0 -> 0");
    TEST_ASSERT(img_srgb8(1.0f) == 255, "1 -> 255");
    TEST_ASSERT(img_srgb8(-3.0f) == 0, "negative clamps to 0");
    TEST_ASSERT(img_srgb8(7.0f) == 255, "large clamps to 255");
    TEST_ASSERT(img_srgb8((float)NAN) == 0, "NaN -> 0");
    TEST_ASSERT(img_srgb8((float)INFINITY) == 255, "inf -> 255");
    TEST_ASSERT(img_srgb8(0.5f) == 188, "0.5 -> %d, want 188", img_srgb8(0.5f));
    TEST_ASSERT(img_srgb8(0.18f) == 118, "0.18 -> %d, want 118", img_srgb8(0.18f));
    TEST_ASSERT(img_srgb8(0.001f) == 3, "0.001 -> %d, want 3", img_srgb8(0.001f));
    /* Oracle: the inverse curve; decoding each code and encoding again must
     * give the code back. */
    for (c = 0; c < 256; c++)
        if (img_srgb8((float)srgb_decode(c)) != c)
            bad++;
    TEST_ASSERT(bad == 0, "%d codes do not survive decode+encode", bad);
    bad = 0;
    for (v = 0.0f; v <= 1.0f; v += 1.0f / 4096.0f) {
        if (img_srgb8(v) < prev)
            bad++;
        prev = img_srgb8(v);
    }
    TEST_ASSERT(bad == 0, "curve not monotonic (%d drops)", bad);
}

/* ---- PFM --------------------------------------------------------------- */

static void test_pfm_roundtrip(int w, int h)
{
    struct img a, b;
    struct img_buf buf = {NULL, 0, 0};
    struct err e;
    char head[64];
    size_t hl;
    int rc;
    TEST_ASSERT(img_alloc(&a, w, h, &e) == 0, "alloc: %s", e.msg);
    fill_random(&a, 11u + (uint64_t)w, -1000.0f, 1000.0f);
    /* Awkward values: bit-exactness must hold for all of them. */
    a.rgb[0] = -0.0f;
    if (w * h * 3 > 6) {
        a.rgb[1] = FLT_MIN / 8.0f; /* denormal */
        a.rgb[2] = -FLT_MAX;
        a.rgb[3] = 1e30f;
        a.rgb[4] = (float)INFINITY;
        a.rgb[5] = -1e-40f;
    }
    /* The bottom-left pixel is written first: mark it. */
    a.rgb[(size_t)(h - 1) * (size_t)w * 3] = 1.0f;
    rc = img_write_pfm(&a, img_buf_sink, &buf);
    TEST_ASSERT(rc == 0, "write_pfm %dx%d", w, h);
    hl = (size_t)sprintf(head, "PF\n%d %d\n-1\n", w, h);
    TEST_ASSERT(buf.len == hl + (size_t)w * (size_t)h * 12, "pfm size %lu", (unsigned long)buf.len);
    TEST_ASSERT(buf.len >= hl && memcmp(buf.data, head, hl) == 0, "pfm header");
    TEST_ASSERT(buf.len >= hl + 4 && buf.data[hl] == 0x00 && buf.data[hl + 1] == 0x00 &&
                    buf.data[hl + 2] == 0x80 && buf.data[hl + 3] == 0x3f,
                "first float is bottom-left 1.0f, little-endian");
    rc = img_read_pfm_mem(buf.data, buf.len, &b, &e);
    TEST_ASSERT(rc == 0, "read_pfm: %s", rc ? e.msg : "");
    if (rc == 0) {
        TEST_ASSERT(b.w == w && b.h == h, "size %dx%d", b.w, b.h);
        TEST_ASSERT(memcmp(a.rgb, b.rgb, (size_t)w * (size_t)h * 3 * sizeof(float)) == 0,
                    "PFM %dx%d round trip not bit-exact", w, h);
        img_free(&b);
    }
    img_buf_free(&buf);
    img_free(&a);
}

static size_t put_be(unsigned char *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    p[0] = (unsigned char)(u >> 24);
    p[1] = (unsigned char)(u >> 16);
    p[2] = (unsigned char)(u >> 8);
    p[3] = (unsigned char)u;
    return 4;
}

static size_t put_le(unsigned char *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    p[0] = (unsigned char)u;
    p[1] = (unsigned char)(u >> 8);
    p[2] = (unsigned char)(u >> 16);
    p[3] = (unsigned char)(u >> 24);
    return 4;
}

static void test_pfm_handbuilt(void)
{
    unsigned char d[256];
    struct img im;
    struct err e;
    size_t n;
    int i, rc;
    /* Big-endian (positive scale) 2x2 colour: file row 0 is the bottom. */
    n = (size_t)sprintf((char *)d, "PF\n2 2\n1.0\n");
    for (i = 0; i < 12; i++)
        n += put_be(d + n, (float)i + 0.25f);
    rc = img_read_pfm_mem(d, n, &im, &e);
    TEST_ASSERT(rc == 0, "big-endian PFM: %s", rc ? e.msg : "");
    if (rc == 0) {
        TEST_ASSERT(im.rgb[6] == 0.25f && im.rgb[11] == 5.25f, "bottom row lands at y=1");
        TEST_ASSERT(im.rgb[0] == 6.25f && im.rgb[5] == 11.25f, "top row lands at y=0");
        img_free(&im);
    }
    /* Scale magnitude multiplies (pbrt-v4 ReadPFM); here BE with scale 2. */
    n = (size_t)sprintf((char *)d, "PF 1 1 2\n");
    n += put_be(d + n, 1.5f);
    n += put_be(d + n, -3.0f);
    n += put_be(d + n, 0.0f);
    rc = img_read_pfm_mem(d, n, &im, &e);
    TEST_ASSERT(rc == 0 && im.rgb[0] == 3.0f && im.rgb[1] == -6.0f, "scale 2 big-endian");
    if (rc == 0)
        img_free(&im);
    /* Grey "Pf", little-endian, 3x2, scale -0.5: expands to three channels. */
    n = (size_t)sprintf((char *)d, "Pf\n3 2\n-0.5\n");
    for (i = 0; i < 6; i++)
        n += put_le(d + n, (float)(2 * i));
    rc = img_read_pfm_mem(d, n, &im, &e);
    TEST_ASSERT(rc == 0, "grey Pf: %s", rc ? e.msg : "");
    if (rc == 0) {
        int ok = im.w == 3 && im.h == 2;
        for (i = 0; ok && i < 6; i++) {
            int x = i % 3, fy = i / 3, y = 1 - fy;
            float *p = im.rgb + (y * 3 + x) * 3;
            ok = p[0] == (float)i && p[1] == (float)i && p[2] == (float)i;
        }
        TEST_ASSERT(ok, "grey Pf expanded, flipped and scaled by 0.5");
        img_free(&im);
    }
}

static void expect_reject(const char *data, size_t n, const char *want, const char *what)
{
    struct img im;
    struct err e;
    int rc;
    err_clear(&e);
    rc = img_read_pfm_mem(data, n, &im, &e);
    TEST_ASSERT(rc == -1, "%s accepted", what);
    TEST_ASSERT(im.rgb == NULL && im.w == 0, "%s: image not left empty", what);
    TEST_ASSERT(strstr(e.msg, want) != NULL, "%s: message '%s' lacks '%s'", what, e.msg, want);
    if (rc == 0)
        img_free(&im);
}

static void test_pfm_reject(void)
{
    char d[128];
    size_t n;
    expect_reject("", 0, "not a PFM", "empty");
    expect_reject("P6\n1 1\n255\nabc", 15, "not a PFM", "PPM magic");
    expect_reject("PF", 2, "whitespace", "magic only");
    expect_reject("PFx1 1 -1\n", 10, "whitespace", "no space after magic");
    expect_reject("PF\n", 3, "width", "no width");
    expect_reject("PF\n0 1\n-1\n", 10, "at least 1", "zero width");
    expect_reject("PF\n-2 1\n-1\n", 11, "width", "negative width");
    expect_reject("PF\n2 x\n-1\n", 10, "height", "garbage height");
    expect_reject("PF\n99999999 1\n-1\n", 17, "larger", "huge width");
    expect_reject("PF\n2 2\n0\n", 9, "non-zero", "zero scale");
    expect_reject("PF\n2 2\nabc\n", 11, "malformed scale", "garbage scale");
    expect_reject("PF\n2 2\n1-e\n", 11, "malformed scale", "bad number");
    expect_reject("PF\n2 2\n1e999\n", 13, "finite", "infinite scale");
    expect_reject("PF\n2 2\n-1", 9, "without pixel data", "no header end");
    n = (size_t)sprintf(d, "PF\n2 2\n-1\n");
    memset(d + n, 0, 47);
    expect_reject(d, n + 47, "truncated", "one byte short");
    expect_reject(d, n, "truncated", "no data");
}

/* ---- PPM --------------------------------------------------------------- */

static void test_ppm(void)
{
    struct img im;
    struct img_buf buf = {NULL, 0, 0};
    struct err e;
    const char *head = "P6\n3 2\n255\n";
    size_t hl = strlen(head), i;
    int ok = 1;
    img_alloc(&im, 3, 2, &e);
    fill_random(&im, 5, -0.2f, 1.3f);
    im.rgb[4] = (float)NAN;
    TEST_ASSERT(img_write_ppm(&im, img_buf_sink, &buf) == 0, "write_ppm");
    TEST_ASSERT(buf.len == hl + 18, "ppm length %lu", (unsigned long)buf.len);
    TEST_ASSERT(buf.len >= hl && memcmp(buf.data, head, hl) == 0, "ppm header");
    for (i = 0; i < 18 && buf.len == hl + 18; i++)
        ok = ok && buf.data[hl + i] == img_srgb8(im.rgb[i]);
    TEST_ASSERT(ok, "ppm bytes are img_srgb8 of the pixels, top row first");
    TEST_ASSERT(buf.len == hl + 18 && buf.data[hl + 4] == 0, "NaN -> 0");
    img_buf_free(&buf);
    img_free(&im);
}

/* ---- PNG: an independent decoder for the writer's output ---------------- */

/* Bitwise CRC-32 (no table), so a wrong table in img.c cannot hide. */
static uint32_t t_crc(const unsigned char *p, size_t n)
{
    uint32_t c = 0xffffffffu;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (k = 0; k < 8; k++)
            c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
}

static uint32_t t_be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

struct t_bits {
    const unsigned char *p;
    size_t n, pos; /* pos in bits */
    int bad;
};

static unsigned t_bit(struct t_bits *b)
{
    unsigned v;
    if (b->pos / 8 >= b->n) {
        b->bad = 1;
        return 0;
    }
    v = (b->p[b->pos / 8] >> (b->pos % 8)) & 1u;
    b->pos++;
    return v;
}

static unsigned t_get(struct t_bits *b, int n) /* n bits, LSB first */
{
    unsigned v = 0;
    int i;
    for (i = 0; i < n; i++)
        v |= t_bit(b) << i;
    return v;
}

/* One symbol of the fixed literal/length code, read MSB first. */
static int t_fixed_sym(struct t_bits *b)
{
    unsigned c = 0;
    int i;
    for (i = 0; i < 7; i++)
        c = c << 1 | t_bit(b);
    if (c <= 23)
        return 256 + (int)c;
    c = c << 1 | t_bit(b);
    if (c >= 0x30 && c <= 0xBF)
        return (int)c - 0x30;
    if (c >= 0xC0 && c <= 0xC7)
        return 280 + (int)c - 0xC0;
    c = c << 1 | t_bit(b);
    return 144 + (int)c - 0x190;
}

/* Inflate stored and fixed-Huffman blocks [RFC 1951]; returns the output
 * length or -1 on any malformed input or output overflow. */
static long t_inflate(const unsigned char *in, size_t n, unsigned char *out, size_t cap)
{
    static const int lb[29] = {3,  4,  5,  6,  7,  8,  9,  10,  11,  13,  15,  17,  19,  23, 27,
                               31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
    static const int le[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                               2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
    static const int db[30] = {1,    2,    3,    4,    5,    7,     9,     13,    17,  25,
                               33,   49,   65,   97,   129,  193,   257,   385,   513, 769,
                               1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
    struct t_bits b;
    size_t o = 0;
    unsigned final = 0;
    b.p = in;
    b.n = n;
    b.pos = 0;
    b.bad = 0;
    while (!final && !b.bad) {
        unsigned type;
        final = t_bit(&b);
        type = t_get(&b, 2);
        if (type == 0) {
            unsigned len, nlen;
            b.pos = (b.pos + 7) / 8 * 8;
            len = t_get(&b, 16);
            nlen = t_get(&b, 16);
            if ((len ^ 0xffffu) != nlen || b.pos / 8 + len > n || o + len > cap)
                return -1;
            memcpy(out + o, in + b.pos / 8, len);
            o += len;
            b.pos += 8 * (size_t)len;
        } else if (type == 1) {
            for (;;) {
                int s = t_fixed_sym(&b), d, len, dist;
                if (b.bad || s > 285)
                    return -1;
                if (s < 256) {
                    if (o >= cap)
                        return -1;
                    out[o++] = (unsigned char)s;
                    continue;
                }
                if (s == 256)
                    break;
                len = lb[s - 257] + (int)t_get(&b, le[s - 257]);
                d = 0;
                for (dist = 0; dist < 5; dist++)
                    d = d << 1 | (int)t_bit(&b);
                if (d > 29)
                    return -1;
                dist = db[d] + (int)t_get(&b, d < 4 ? 0 : d / 2 - 1);
                if ((size_t)dist > o || o + (size_t)len > cap)
                    return -1;
                for (; len > 0; len--, o++)
                    out[o] = out[o - (size_t)dist];
            }
        } else {
            return -1; /* the writer never emits dynamic blocks */
        }
    }
    return b.bad ? -1 : (long)o;
}

static int t_paeth(int a, int b, int c)
{
    int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
    return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/* Decode the writer's PNG into 8-bit RGB (w*h*3 bytes, malloc'd), checking
 * everything on the way; NULL (and a failed check) on any defect. */
static unsigned char *t_png_decode(const unsigned char *d, size_t n, int *w, int *h,
                                   int *nidat)
{
    static const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    unsigned char *z = NULL, *raw = NULL, *rgb = NULL;
    size_t zl = 0, pos = 8, stride, x;
    long rl;
    int y, seen_end = 0, crc_ok = 1, filters_ok = 1;
    uint32_t ad1 = 1, ad2 = 0;
    *w = *h = *nidat = 0;
    TEST_ASSERT(n >= 8 && memcmp(d, sig, 8) == 0, "PNG signature");
    z = malloc(n);
    while (pos + 12 <= n && !seen_end) {
        uint32_t len = t_be32(d + pos);
        const unsigned char *type = d + pos + 4;
        if (pos + 12 + len > n)
            break;
        if (t_crc(type, len + 4) != t_be32(d + pos + 8 + len))
            crc_ok = 0;
        if (memcmp(type, "IHDR", 4) == 0 && len == 13) {
            *w = (int)t_be32(type + 4);
            *h = (int)t_be32(type + 8);
            TEST_ASSERT(type[12] == 8 && type[13] == 2 && type[14] == 0 && type[15] == 0 &&
                            type[16] == 0, "IHDR: 8-bit RGB, deflate, no interlace");
        } else if (memcmp(type, "IDAT", 4) == 0) {
            memcpy(z + zl, type + 4, len);
            zl += len;
            (*nidat)++;
        } else if (memcmp(type, "IEND", 4) == 0) {
            seen_end = 1;
        }
        pos += 12 + len;
    }
    TEST_ASSERT(crc_ok, "every chunk CRC matches");
    TEST_ASSERT(seen_end && pos == n, "IEND is the last chunk");
    TEST_ASSERT(zl >= 6 && (z[0] * 256 + z[1]) % 31 == 0 && (z[0] & 15) == 8 && !(z[1] & 32),
                "zlib header");
    if (*w <= 0 || *h <= 0 || zl < 6 || !seen_end) {
        free(z);
        return NULL;
    }
    stride = (size_t)*w * 3;
    raw = malloc((stride + 1) * (size_t)*h + 1);
    rl = t_inflate(z + 2, zl - 6, raw, (stride + 1) * (size_t)*h + 1);
    TEST_ASSERT(rl == (long)((stride + 1) * (size_t)*h), "inflated %ld bytes", rl);
    for (x = 0; rl > 0 && x < (size_t)rl; x++) {
        ad1 = (ad1 + raw[x]) % 65521u;
        ad2 = (ad2 + ad1) % 65521u;
    }
    TEST_ASSERT(rl > 0 && t_be32(z + zl - 4) == (ad2 << 16 | ad1), "Adler-32");
    if (rl != (long)((stride + 1) * (size_t)*h)) {
        free(z);
        free(raw);
        return NULL;
    }
    rgb = malloc(stride * (size_t)*h);
    for (y = 0; y < *h; y++) {
        const unsigned char *f = raw + (size_t)y * (stride + 1);
        unsigned char *cur = rgb + (size_t)y * stride, *up = y ? cur - stride : NULL;
        if (f[0] > 4)
            filters_ok = 0;
        for (x = 0; x < stride; x++) {
            int a = x >= 3 ? cur[x - 3] : 0, b = up ? up[x] : 0;
            int c = up && x >= 3 ? up[x - 3] : 0;
            int p = f[0] == 1 ? a : f[0] == 2 ? b : f[0] == 3 ? (a + b) / 2 :
                    f[0] == 4 ? t_paeth(a, b, c) : 0;
            cur[x] = (unsigned char)((f[1 + x] + p) & 0xff);
        }
    }
    TEST_ASSERT(filters_ok, "filter types in 0..4");
    free(z);
    free(raw);
    return rgb;
}

/* Encode `im`, decode it back, compare with img_srgb8 of every sample. */
static size_t t_png_check(const struct img *im, const char *what, int *nidat)
{
    struct img_buf buf = {NULL, 0, 0};
    unsigned char *rgb;
    int w, h, bad = 0;
    size_t i, n = (size_t)im->w * (size_t)im->h * 3, len;
    TEST_ASSERT(img_write_png(im, img_buf_sink, &buf) == 0, "%s: write_png", what);
    rgb = t_png_decode(buf.data, buf.len, &w, &h, nidat);
    TEST_ASSERT(rgb && w == im->w && h == im->h, "%s: decoded size %dx%d", what, w, h);
    for (i = 0; rgb && i < n; i++)
        bad += rgb[i] != img_srgb8(im->rgb[i]);
    TEST_ASSERT(rgb && bad == 0, "%s: %d bytes differ after decode", what, bad);
    free(rgb);
    len = buf.len;
    img_buf_free(&buf);
    return len;
}

static void t_png_check_steps(int *nidat)
{
    enum { W = 45, H = 38 };
    int hx[W][3], vy[H][3], x, y, c;
    struct rng r = rng_make(24, RNG_STREAM_TEST, 0, 0);
    struct img im;
    struct err e;
    for (c = 0; c < 3; c++) {
        for (x = 0; x < W; x++)
            hx[x][c] = x % 3 ? hx[x - 1][c] : 40 * (int)(4 * rng_uniform(&r));
        for (y = 0; y < H; y++)
            vy[y][c] = y % 2 ? vy[y - 1][c] : 40 * (int)(4 * rng_uniform(&r));
    }
    img_alloc(&im, W, H, &e);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++)
            for (c = 0; c < 3; c++)
                im.rgb[(y * W + x) * 3 + c] = (float)srgb_decode(hx[x][c] + vy[y][c]);
    t_png_check(&im, "steps 45x38", nidat);
    img_free(&im);
}

static void test_png_all(void)
{
    struct img im;
    struct err e;
    int x, y, nidat;
    size_t len;
    img_alloc(&im, 1, 1, &e);
    im.rgb[0] = 0.5f;
    t_png_check(&im, "1x1", &nidat);
    img_free(&im);
    img_alloc(&im, 13, 7, &e);
    fill_random(&im, 21, -0.1f, 1.2f);
    t_png_check(&im, "noise 13x7", &nidat);
    img_free(&im);
    /* Smooth gradient: Sub/Up/Average/Paeth all useful, many matches. */
    img_alloc(&im, 97, 61, &e);
    for (y = 0; y < 61; y++)
        for (x = 0; x < 97; x++) {
            float *p = im.rgb + (y * 97 + x) * 3;
            p[0] = (float)x / 96.0f;
            p[1] = (float)y / 60.0f;
            p[2] = (float)((x / 8 + y / 8) % 2);
        }
    t_png_check(&im, "gradient 97x61", &nidat);
    img_free(&im);
    /* code(x, y) = H(x) + V(y), H and V steps of 40: Paeth predicts all but
     * the corners exactly, so it wins, and at the corners |p-a| = |p-b| or
     * |p-b| = |p-c| tie often -- an encoder whose Paeth breaks ties unlike
     * the spec's decoder shows up here. */
    t_png_check_steps(&nidat);
    /* Constant image: LZ77 must compress it far below the raw size. */
    img_alloc(&im, 300, 40, &e);
    for (x = 0; x < 300 * 40 * 3; x++)
        im.rgb[x] = 0.25f;
    len = t_png_check(&im, "constant 300x40", &nidat);
    TEST_ASSERT(len < 300 * 40 * 3 / 20, "constant image PNG is %lu bytes", (unsigned long)len);
    img_free(&im);
    /* Incompressible noise larger than one IDAT chunk. */
    img_alloc(&im, 160, 120, &e);
    fill_random(&im, 22, 0.0f, 1.0f);
    t_png_check(&im, "noise 160x120", &nidat);
    TEST_ASSERT(nidat >= 2, "several IDAT chunks (%d)", nidat);
    img_free(&im);
}

/* ---- files ------------------------------------------------------------- */

static void test_files(void)
{
    struct img im, back;
    struct err e;
    char path[1024], tmp[1100];
    const char *names[3] = {"t_img.pfm", "t_img.PPM", "t_img.png"};
    int i, rc;
    img_alloc(&im, 5, 4, &e);
    fill_random(&im, 9, 0.0f, 2.0f);
    for (i = 0; i < 3; i++) {
        sprintf(path, "%s/%s", tmpdir(), names[i]);
        sprintf(tmp, "%s.tmp", path);
        remove(path);
        rc = img_write_file(&im, path, &e);
        TEST_ASSERT(rc == 0, "write %s: %s", path, rc ? e.msg : "");
        TEST_ASSERT(file_exists(path), "%s exists", path);
        TEST_ASSERT(!file_exists(tmp), "%s left behind", tmp);
    }
    sprintf(path, "%s/t_img.pfm", tmpdir());
    rc = img_read_pfm(path, &back, &e);
    TEST_ASSERT(rc == 0 && memcmp(back.rgb, im.rgb, 5 * 4 * 3 * sizeof(float)) == 0,
                "file round trip: %s", rc ? e.msg : "differs");
    if (rc == 0)
        img_free(&back);
    /* Overwrite an existing file: the new content replaces it. */
    im.rgb[0] = 42.0f;
    rc = img_write_file(&im, path, &e);
    TEST_ASSERT(rc == 0 && img_read_pfm(path, &back, &e) == 0 && back.rgb[0] == 42.0f,
                "overwrite");
    if (back.rgb)
        img_free(&back);
    /* Missing directory: fails, creates nothing. */
    sprintf(path, "%s/no_such_dir_img/x.pfm", tmpdir());
    sprintf(tmp, "%s.tmp", path);
    err_clear(&e);
    rc = img_write_file(&im, path, &e);
    TEST_ASSERT(rc == -1 && e.msg[0] != '\0', "missing dir must fail with a message");
    TEST_ASSERT(!file_exists(path) && !file_exists(tmp), "missing dir: nothing created");
    /* Target is a directory: refused before any temporary exists. */
    sprintf(path, "%s/t_img_dir.ppm", tmpdir());
    sprintf(tmp, "%s.tmp", path);
    mkdir(path, 0755);
    sprintf(tmp, "%s/inner", path); /* make it non-empty so rename must fail */
    {
        FILE *f = fopen(tmp, "w");
        if (f)
            fclose(f);
    }
    sprintf(tmp, "%s.tmp", path);
    err_clear(&e);
    rc = img_write_file(&im, path, &e);
    TEST_ASSERT(rc == -1 && strstr(e.msg, "directory") != NULL, "write onto a dir: '%s'", e.msg);
    TEST_ASSERT(!file_exists(tmp), "rename failure left %s", tmp);
    sprintf(tmp, "%s/inner", path);
    remove(tmp);
    rmdir(path);
    /* Unknown extensions. */
    {
        const char *badp[5] = {"x.jpg", "x", "x.pngg", "dir.png/x", "x.pf"};
        for (i = 0; i < 5; i++) {
            err_clear(&e);
            rc = img_write_file(&im, badp[i], &e);
            TEST_ASSERT(rc == -1 && strstr(e.msg, "unknown image extension"), "%s: '%s'",
                        badp[i], e.msg);
            TEST_ASSERT(!img_ext_known(badp[i]), "%s known?", badp[i]);
            TEST_ASSERT(!file_exists(badp[i]), "%s created", badp[i]);
        }
    }
    TEST_ASSERT(img_ext_known("a/b.PnG") && img_ext_known("c.pfm") && img_ext_known(".ppm"),
                "known extensions");
    /* Reading a missing file names it. */
    sprintf(path, "%s/no_such_file.pfm", tmpdir());
    TEST_ASSERT(img_read_pfm(path, &back, &e) == -1 && strstr(e.msg, path) != NULL,
                "missing file error names the path");
    for (i = 0; i < 3; i++) {
        sprintf(path, "%s/%s", tmpdir(), names[i]);
        remove(path);
    }
    img_free(&im);
}

/* ---- misc -------------------------------------------------------------- */

static void test_alloc_and_sinks(void)
{
    struct img im;
    struct err e;
    struct limited l;
    size_t full[3], cut;
    int k, i, zero = 1;
    TEST_ASSERT(img_alloc(&im, 0, 5, &e) == -1 && im.rgb == NULL, "0 width rejected");
    TEST_ASSERT(img_alloc(&im, 5, IMG_MAX_DIM + 1, &e) == -1, "huge height rejected");
    TEST_ASSERT(img_alloc(&im, 9, 7, &e) == 0, "alloc 9x7");
    for (i = 0; i < 9 * 7 * 3; i++)
        zero = zero && im.rgb[i] == 0.0f;
    TEST_ASSERT(zero, "alloc is zero-filled");
    fill_random(&im, 3, 0.0f, 1.0f);
    /* A failing sink makes every writer fail, wherever it fails. */
    for (k = 0; k < 3; k++) {
        l.budget = (size_t)-1;
        l.used = 0;
        TEST_ASSERT((k == 0   ? img_write_pfm(&im, limited_sink, &l)
                     : k == 1 ? img_write_ppm(&im, limited_sink, &l)
                              : img_write_png(&im, limited_sink, &l)) == 0,
                    "writer %d unlimited", k);
        full[k] = l.used;
        for (cut = 0; cut < full[k]; cut += 1 + full[k] / 16) {
            l.budget = cut;
            l.used = 0;
            TEST_ASSERT((k == 0   ? img_write_pfm(&im, limited_sink, &l)
                         : k == 1 ? img_write_ppm(&im, limited_sink, &l)
                                  : img_write_png(&im, limited_sink, &l)) == -1,
                        "writer %d ignored a sink failure at %lu", k, (unsigned long)cut);
        }
    }
    img_free(&im);
    im.w = 3;
    im.h = 3;
    im.rgb = NULL;
    l.budget = (size_t)-1;
    TEST_ASSERT(img_write_png(&im, limited_sink, &l) == -1, "empty image rejected");
}

/* img_difference against numbers worked by hand. */
static void test_difference(void)
{
    struct img a, b;
    struct img_diff d;
    struct err e;
    int i;
    TEST_ASSERT(img_alloc(&a, 2, 1, &e) == 0 && img_alloc(&b, 2, 1, &e) == 0, "alloc");
    for (i = 0; i < 6; i++)
        a.rgb[i] = b.rgb[i] = 2;
    TEST_ASSERT(img_difference(&a, &b, &d, &e) == 0 && d.rmse == 0 && d.rel_rmse == 0 &&
                    d.mean_a == 2 && d.max_abs == 0,
                "equal images: rmse %g", d.rmse);
    a.rgb[4] = 5; /* one channel off by 3: se = 9 over 6 values */
    img_difference(&a, &b, &d, &e);
    TEST_NEAR(d.rmse, sqrt(1.5), 1e-15, "rmse = sqrt(9/6)");
    TEST_NEAR(d.rel_rmse, sqrt(1.5) / 2, 1e-15, "relative to the second image's mean");
    TEST_NEAR(d.mean_a, 2.5, 1e-15, "mean of a");
    TEST_ASSERT(d.max_abs == 3, "max |a - b| = %g", d.max_abs);
    for (i = 0; i < 6; i++)
        b.rgb[i] = 0;
    img_difference(&a, &b, &d, &e);
    TEST_ASSERT(isinf(d.rel_rmse), "black reference: relative RMSE %g (want inf)", d.rel_rmse);
    a.rgb[0] = (float)NAN;
    b.rgb[0] = 1;
    img_difference(&a, &b, &d, &e);
    TEST_ASSERT(isnan(d.rmse) && isnan(d.rel_rmse) && isnan(d.max_abs),
                "a NaN is never hidden: rmse %g, rel %g, max %g", d.rmse, d.rel_rmse, d.max_abs);
    img_free(&b);
    TEST_ASSERT(img_alloc(&b, 1, 2, &e) == 0 && img_difference(&a, &b, &d, &e) != 0 &&
                    strstr(e.msg, "sizes differ") != NULL,
                "different sizes refused: %s", e.msg);
    img_free(&a);
    img_free(&b);
}

int main(void)
{
    test_srgb();
    test_difference();
    test_pfm_roundtrip(1, 1);
    test_pfm_roundtrip(7, 3);
    test_pfm_roundtrip(2, 5);
    test_pfm_handbuilt();
    test_pfm_reject();
    test_ppm();
    test_png_all();
    test_files();
    test_alloc_and_sinks();
    return TEST_REPORT("img");
}
