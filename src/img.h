/* img.h -- float RGB framebuffers and their files: PFM/PPM/PNG writers, PFM reader.
 *
 * What it does: `struct img` is a plain w x h array of linear RGB floats
 * (3 per pixel, rows top to bottom).  The encoders never touch files: they
 * hand their bytes to a caller-supplied sink, so a test can compare bytes in
 * memory and img_write_file() can add io.c's "write a temporary, rename on
 * success" rule in one place [docs/design.md, "Checked IO"; the sink idea
 * follows stb_image_write, stbi_write_*_to_func].
 *
 *   PFM  linear floats, scale -1 (little-endian) whatever the host, rows
 *        bottom to top [pbrt-v4, util/image.cpp, WritePFM].  The reader takes
 *        colour "PF" and grey "Pf", either byte order (the sign of the scale:
 *        negative = little-endian, positive = big-endian) and multiplies the
 *        values by |scale| when it is not 1, as pbrt-v4's ReadPFM does.
 *   PPM  binary P6, 8-bit sRGB-encoded (img_srgb8), clamped.
 *   PNG  8-bit sRGB RGB with an sRGB chunk; per-row filter chosen by the
 *        minimum-sum-of-absolute-differences heuristic [PNG spec, 12.8], one
 *        fixed-Huffman deflate block with greedy LZ77 matching [RFC 1951,
 *        3.2.6] inside a zlib stream [RFC 1950]; CRC-32 and Adler-32 are
 *        computed here (the encoder is src/png.c).  No zlib, no libpng.
 *
 * Owns: struct img owns `rgb` (img_free).  struct img_buf owns `data`.
 * Thread-safety: no shared state; distinct images/sinks may be used from
 * distinct threads at once.
 */
#ifndef MCPM_IMG_H
#define MCPM_IMG_H

#include <stddef.h>

#include "err.h"
#include "io.h"

/* Largest width or height img_alloc and the PFM reader accept. */
#define IMG_MAX_DIM 65536

struct img {
    int w, h;
    float *rgb; /* 3 floats per pixel, rows top to bottom, row-major */
};

/* Allocate a zero-filled w x h image (1 <= w, h <= IMG_MAX_DIM).  On failure
 * returns -1, fills e and leaves *im empty (w = h = 0, rgb = NULL). */
int img_alloc(struct img *im, int w, int h, struct err *e);
/* Release the pixels and reset *im to empty; safe on an empty image. */
void img_free(struct img *im);

/* A sink receives the encoded bytes in order; returns 0 ok, -1 on failure.
 * A writer stops at the first failing call and returns -1. */
typedef int (*img_sink_fn)(void *ctx, const void *data, size_t n);

/* Encoders.  Return 0, or -1 if the image is empty/invalid, memory runs out
 * or the sink fails.  None of them prints or keeps state. */
int img_write_pfm(const struct img *im, img_sink_fn sink, void *ctx);
int img_write_ppm(const struct img *im, img_sink_fn sink, void *ctx);
int img_write_png(const struct img *im, img_sink_fn sink, void *ctx);

/* Encode by the (case-insensitive) extension of path: .pfm, .ppm or .png,
 * or by a FORMAT: prefix, which names the format whatever the rest
 * ("pfm:-" is a PFM on standard output, io.h; "png:x.dat" a PNG in
 * x.dat); anything else fails with "unknown image extension".  The bytes go to an
 * exclusively created temporary in the same directory (io_out_open: a
 * directory, device, FIFO or over-long path is refused), which is flushed
 * and closed (each step checked) and then renamed onto path.  On any
 * failure the temporary is removed and -1 returned with e filled: `path`
 * is never left half-written and no other file is touched. */
int img_write_file(const struct img *im, const char *path, struct err *e);
/* The same into an output already opened with io_out_open (by the
 * extension of o->path), closed but not committed, so the caller can
 * commit several outputs together; on failure o is aborted. */
int img_write_to(const struct img *im, struct io_out *o, struct err *e);
/* img_write_to with the format read from `name` (prefix or extension),
 * for an output opened as io_out_open(o, img_file_part(name)). */
int img_write_named(const struct img *im, const char *name, struct io_out *o, struct err *e);
/* The file an image output name writes: name without its FORMAT: prefix. */
const char *img_file_part(const char *name);
/* Does an image output name (prefix or extension) write a PFM, the one
 * format that keeps every float, its sign included? */
int img_name_is_pfm(const char *name);

/* Read a PFM file (see above) into a freshly allocated *im (rows stored top
 * to bottom; grey expanded to three equal channels); a device, FIFO or a
 * file larger than the largest PFM (IMG_MAX_DIM squared) is refused unread.  Malformed headers,
 * bad sizes, zero/non-finite scales and truncated data fail with a message.
 * Bytes after the pixel data are ignored.  On failure *im is left empty. */
int img_read_pfm(const char *path, struct img *im, struct err *e);

/* Mean of all pixels and channels, in double (0 for an empty image). */
double img_mean(const struct img *im);

/* How far image a is from image b (over every channel of every pixel, in
 * double): the RMSE, the RMSE relative to b's mean (b is the reference:
 * +Inf if b is black and a is not, NaN if either holds a NaN), both means
 * and the largest absolute difference.  The one place mcpm's tools
 * measure an image error (tools/user/rmse, tools/results/convergence); img_mean the
 * one mean.  max_ulps: the largest difference of one channel in units in
 * the last place of a float of the larger magnitude (0 when equal; a
 * merge of slices must stay within 1: docs/farm.md). */
struct img_diff {
    double rmse, rel_rmse, mean_a, mean_b, max_abs, max_ulps;
};
int img_difference(const struct img *a, const struct img *b, struct img_diff *d, struct err *e);
int img_read_pfm_mem(const void *data, size_t n, struct img *im, struct err *e);

/* The sRGB transfer curve [IEC 61966-2-1]: linear value -> 8-bit code,
 * clamped to [0, 1] first, rounded to nearest; NaN -> 0. */
unsigned char img_srgb8(float linear);

/* 1 if img_write_file knows the format of path (prefix or extension), else 0. */
int img_ext_known(const char *path);

/* A growable in-memory sink: zero-initialise, pass img_buf_sink and &buf to
 * a writer, read buf.data[0 .. buf.len), then img_buf_free. */
struct img_buf {
    unsigned char *data;
    size_t len, cap;
};
int img_buf_sink(void *ctx, const void *data, size_t n);
void img_buf_free(struct img_buf *b);

#endif
