/* png.c -- see png.h.
 *
 * Layout: the rows are filtered into one byte array first (the LZ77
 * matcher looks back up to 32 KiB across rows), two raw rows and five
 * candidate rows being the only other buffers.  The deflate bits go LSB
 * first into a 32-bit accumulator, whole bytes into a pending IDAT payload
 * that is flushed as a chunk whenever it reaches PNG_IDAT_MAX bytes, so the
 * compressed stream is never held whole.  The CRC table lives in the
 * writer state, not in a global.
 *
 * Byte order is decided by arithmetic on uint32_t, never by #ifdef, so the
 * same code is right on any host.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "png.h"

#define PNG_IDAT_MAX 32768u   /* bytes of zlib stream per IDAT chunk */
#define PNG_WINDOW 32768u     /* deflate's largest match distance [RFC 1951] */
#define PNG_HASH_BITS 15
#define PNG_CHAIN 32          /* candidates tried per position: speed vs size */
#define PNG_MIN_MATCH 3
#define PNG_MAX_MATCH 258

static void png_put_u32be(unsigned char *p, uint32_t u)
{
    p[0] = (unsigned char)(u >> 24);
    p[1] = (unsigned char)(u >> 16 & 0xffu);
    p[2] = (unsigned char)(u >> 8 & 0xffu);
    p[3] = (unsigned char)(u & 0xffu);
}

/* ---- filtering [PNG spec, 9 and 12.8] ---------------------------------- */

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
 * bytes read as signed values, in absolute value [PNG spec, 12.8]. */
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
static unsigned char *png_filter_image(int w, int h, png_row_fn row, const void *row_ctx,
                                       size_t *out_n)
{
    size_t stride = (size_t)w * 3, pos = 0;
    unsigned char *out, *raw, *cand;
    int y, f;
    if ((size_t)h > SIZE_MAX / (stride + 1))
        return NULL;
    *out_n = (stride + 1) * (size_t)h;
    out = malloc(*out_n);
    raw = calloc(2, stride);
    cand = malloc(5 * stride);
    if (!out || !raw || !cand) {
        free(out);
        free(raw);
        free(cand);
        return NULL;
    }
    for (y = 0; y < h; y++) {
        unsigned char *cur = raw + (size_t)(y & 1) * stride;
        unsigned char *prev = raw + (size_t)((y + 1) & 1) * stride;
        unsigned long best_cost = 0;
        int best = 0;
        row(row_ctx, y, cur);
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

/* ---- chunks, CRC-32, Adler-32 ------------------------------------------ */

struct png_out {
    png_sink_fn sink;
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

/* Adler-32 [RFC 1950, 8.2]; 5552 is the largest run before s2 can overflow. */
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
    png_put_u32be(hdr, (uint32_t)n);
    memcpy(hdr + 4, type, 4);
    crc = png_crc(o->crc_table, 0xffffffffu, hdr + 4, 4);
    crc = png_crc(o->crc_table, crc, data, n) ^ 0xffffffffu;
    png_put_u32be(tail, crc);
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

/* ---- fixed-Huffman deflate [RFC 1951, 3.2.5-3.2.6] --------------------- */

/* Append n <= 24 bits, least significant first [RFC 1951, 3.1.1]. */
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

int png_encode(int w, int h, png_row_fn row, const void *row_ctx, png_sink_fn sink,
               void *sink_ctx)
{
    static const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    static const unsigned char srgb_intent[1] = {0}; /* perceptual */
    unsigned char ihdr[13];
    struct png_out *o;
    struct png_lz *lz;
    unsigned char *filt;
    size_t n = 0;
    int rc = -1;
    /* w <= SIZE_MAX / 15: the five candidate rows of 3w bytes fit a size_t */
    if (w < 1 || h < 1 || (size_t)w > SIZE_MAX / 15 || !row || !sink)
        return -1;
    filt = png_filter_image(w, h, row, row_ctx, &n);
    o = malloc(sizeof *o);
    lz = calloc(1, sizeof *lz);
    if (filt && o && lz) {
        o->sink = sink;
        o->ctx = sink_ctx;
        o->len = 0;
        o->bitbuf = 0;
        o->nbits = 0;
        o->failed = 0;
        png_crc_init(o->crc_table);
        png_put_u32be(ihdr, (uint32_t)w);
        png_put_u32be(ihdr + 4, (uint32_t)h);
        ihdr[8] = 8;  /* bit depth */
        ihdr[9] = 2;  /* colour type: RGB */
        ihdr[10] = 0; /* deflate */
        ihdr[11] = 0; /* adaptive filtering */
        ihdr[12] = 0; /* no interlace */
        if (sink(sink_ctx, sig, sizeof sig) == 0 && png_chunk(o, "IHDR", ihdr, 13) == 0 &&
            png_chunk(o, "sRGB", srgb_intent, 1) == 0 && png_zlib(o, lz, filt, n) == 0 &&
            png_chunk(o, "IEND", NULL, 0) == 0)
            rc = 0;
    }
    free(filt);
    free(o);
    free(lz);
    return rc;
}
