/* ckpt.h -- the checkpoint file: a render's whole progressive state, or a
 * slice's partial sums, to and from a versioned, checksummed, endian- and
 * word-size-safe file (docs/checkpoint.md is the byte-by-byte format).
 *
 * What it does: writes and reads a list of named fields -- 64-bit
 * integers, doubles, bytes -- that its caller points into its own state
 * (render_ckpt.c lists the render's), with a header that identifies what
 * the state belongs to: the scene (ckpt_scene_hash), the options that
 * shape the image (a `key=value` text, compared line by line so a refusal
 * names the option that differs) and the iteration range [first, end) the
 * sums cover.  Every number is written little-endian, 8 bytes, whatever
 * the host: an integer as its value, a double as its IEEE-754 bit
 * pattern, so a file written on s390x reads back the same bits on x86-64.
 * The last 8 bytes are a 64-bit FNV-1a hash of everything before them.
 *
 * Adding a field to the state is one more row in the caller's table and a
 * CKPT_VERSION bump: a reader refuses a file of another version, and a
 * file whose fields are not exactly the ones asked for, by name.
 *
 * Owns: a struct ckpt_file owns the file's bytes (ckpt_file_free).
 * Thread-safety: re-entrant, no globals.
 */
#ifndef MCPM_CKPT_H
#define MCPM_CKPT_H

#include <stddef.h>

#include "port.h"
#include "scene.h"

#define CKPT_VERSION 5
#define CKPT_MAGIC "MCPMCKPT"
#define CKPT_OPTS_MAX 4096 /* bytes of the options text */

/* What a field points at: n elements of uint64_t, int, long, double, or
 * n bytes (BYTES, e.g. a NUL-padded string). */
enum ckpt_kind { CKPT_U64 = 1, CKPT_INT = 2, CKPT_LONG = 3, CKPT_F64 = 4, CKPT_BYTES = 5 };

struct ckpt_field {
    const char *name;
    enum ckpt_kind kind;
    void *p;
    size_t n;
    size_t stride; /* bytes from one element to the next (a member of an
                      array of structs); 0: the elements are contiguous */
};

struct ckpt_head {
    uint64_t scene_hash;
    uint64_t first, end;     /* the iterations the sums cover: [first, end) */
    char opts[CKPT_OPTS_MAX]; /* `key=value\n` lines, NUL-terminated */
};

/* A file read and verified by ckpt_read: its header and its fields. */
struct ckpt_file {
    char *path;            /* malloc'd copy, for messages */
    struct ckpt_head head;
    unsigned char *data;   /* the whole file */
    size_t len;
    int nfields;
    size_t *at;            /* per field: offset of its name's length word */
};

/* A hash of the scene as read: the image size, camera, every vertex,
 * triangle, sphere, material and point light, each number's value (reals
 * as doubles' bits) in little-endian order, so the OBJ and MTL files a
 * scene includes count as much as its own bytes. */
uint64_t ckpt_scene_hash(const struct scene *s);

/* 64-bit FNV-1a of n bytes, continuing from h (start: CKPT_HASH_INIT). */
#define CKPT_HASH_INIT UINT64_C(0xcbf29ce484222325)
uint64_t ckpt_hash(uint64_t h, const void *p, size_t n);

/* Write head and the nf fields to path atomically (io.h). */
int ckpt_write(const char *path, const struct ckpt_head *h, const struct ckpt_field *f, int nf,
               struct err *e);

/* Read path and verify it: magic, version, length, checksum, the layout
 * of every field.  A file that fails names what failed ("truncated",
 * "corrupted", "version 7, this mcpm reads 1", "not an mcpm checkpoint"). */
int ckpt_read(const char *path, struct ckpt_file *cf, struct err *e);
void ckpt_file_free(struct ckpt_file *cf);

/* Refuse a file of another scene or other options: "'F' is of another
 * scene" or "'F' was written with spp=4, this render has spp=2". */
int ckpt_check(const struct ckpt_file *cf, uint64_t scene_hash, const char *opts, struct err *e);

/* Copy the nf fields out of the file, each found by name with its kind
 * and count; with `exact`, the file must hold no other field.  A missing,
 * mistyped or mis-sized field is named. */
int ckpt_get(const struct ckpt_file *cf, const struct ckpt_field *f, int nf, int exact,
             struct err *e);

/* The count of field `name` (0 when absent). */
size_t ckpt_count(const struct ckpt_file *cf, const char *name);

/* The value of `key=` in an options text as a long (def when absent). */
long ckpt_opt_long(const char *opts, const char *key, long def);

#endif
