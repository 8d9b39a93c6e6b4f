/* png.h -- a small PNG encoder: 8-bit RGB scanlines in, PNG bytes out.
 *
 * What it does: writes the signature, IHDR (8-bit RGB, no interlace), an
 * sRGB chunk (perceptual intent: the rows are taken to be sRGB-encoded),
 * IDAT chunks of at most 32 KiB of zlib stream, and IEND [PNG spec, 5 and
 * 11].  Each row gets the filter with the minimum sum of absolute
 * differences [PNG spec, 12.8]; the zlib stream [RFC 1950] holds one
 * fixed-Huffman deflate block with greedy hash-chain LZ77 matching [RFC
 * 1951, 3.2.5 and 3.2.6].  CRC-32 and Adler-32 are computed here: no zlib,
 * no libpng.  img_write_png (img.h) is this encoder fed from a float image.
 *
 * The encoder pulls the rows from a callback and pushes the bytes into a
 * sink (stb_image_write's stbi_write_*_to_func idea), so it knows nothing
 * of files or pixel formats.
 *
 * Owns: nothing beyond one call (its scratch is freed before returning).
 * Thread-safety: no shared state; distinct calls may run at once.
 */
#ifndef MCPM_PNG_H
#define MCPM_PNG_H

#include <stddef.h>

/* Receives the encoded bytes in order; 0 ok, -1 failure (the same type as
 * img.h's img_sink_fn). */
typedef int (*png_sink_fn)(void *ctx, const void *data, size_t n);

/* Fills rgb[0 .. 3*w) with row y (0 = top) as R, G, B bytes.  Called once
 * per row, top to bottom. */
typedef void (*png_row_fn)(const void *ctx, int y, unsigned char *rgb);

/* Encode a w x h image (w, h >= 1).  The whole filtered image (h * (3w + 1)
 * bytes) is held in memory, since LZ77 matches reach 32 KiB back across
 * rows.  Returns 0, or -1 for bad arguments, out of memory or a failing
 * sink (the first failing sink call stops the output). */
int png_encode(int w, int h, png_row_fn row, const void *row_ctx, png_sink_fn sink,
               void *sink_ctx);

#endif
