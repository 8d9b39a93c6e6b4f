/* obj.h -- Wavefront OBJ/MTL importer, and the line lexer the scene reader shares.
 *
 * What it does: obj_load() appends the triangles of a Wavefront .obj file
 * (and the materials of the .mtl files its `mtllib` lines name) to a
 * struct scene.  Polygons are fanned into triangles (I,J,K), (I,K,L), ...;
 * zero-area triangles are dropped; texture coordinates and normals are
 * range-checked but not stored (mcpm shades with geometric normals).
 * MTL statements map onto the three material kinds as documented in
 * docs/scene-format.md ("OBJ/MTL import"); a material name that already
 * exists in the scene is an error unless both definitions are identical
 * (so two .obj files may share one .mtl).
 *
 * The second half of this header is the lexical layer of the OBJ-like
 * scene format: lines of whitespace-separated tokens, `#` comments, CRLF
 * tolerated, lines longer than OBJ_LINE_MAX rejected, numbers parsed with
 * strtod but only if the whole token is a finite decimal number.  parse.c
 * uses it so both readers reject the same malformed input with the same
 * words.  References: the Wavefront OBJ and MTL specifications (Wavefront
 * Technologies, "Advanced Visualizer" manual, appendices B1 and B2).
 *
 * Owns: nothing beyond the call; appends to the caller's scene.  Errors
 * are values: -1 with `e` holding file, 1-based line and message; the scene
 * is then partially filled but always safe to scene_free().
 * Thread-safety: re-entrant (no globals); one scene per thread.
 */
#ifndef MCPM_OBJ_H
#define MCPM_OBJ_H

#include <stddef.h>

#include "scene.h"

/* Import the .obj at `path` (+ its mtllib files, relative to its folder). */
int obj_load(const char *path, struct scene *s, struct err *e);

/* The same, from text in memory; `name` is used in messages and its folder
 * is the base of relative mtllib paths. */
int obj_load_text(const char *text, const char *name, struct scene *s, struct err *e);

/* ---- lexical helpers shared with parse.c ---- */

#define OBJ_LINE_MAX 4096                /* characters per line, CR/LF excluded */
#define OBJ_TOK_MAX (OBJ_LINE_MAX / 2 + 1) /* tokens per line can never exceed this */
#define OBJ_NUM_MAX 1e15                 /* largest magnitude a number may have */
#define OBJ_NUM_MAX_TEXT "1e15"

/* A line cursor over NUL-terminated text.  After obj_lex_next() returns 1,
 * tok[0..ntok) are the current line's tokens (ntok >= 1), lineno its
 * 1-based number.  Big (about 21 KB): allocate it, don't put it on a small
 * stack. */
struct obj_lexer {
    const char *p;    /* next unread byte */
    const char *file; /* name used in messages (not copied) */
    int lineno;
    int ntok;
    char *tok[OBJ_TOK_MAX];
    char buf[OBJ_LINE_MAX + 1];
};

void obj_lex_init(struct obj_lexer *lx, const char *text, const char *file);
/* Next line with at least one token: 1; end of text: 0; -1 if the line is
 * longer than OBJ_LINE_MAX (e filled). */
int obj_lex_next(struct obj_lexer *lx, struct err *e);
/* Token i as a finite number with |x| <= OBJ_NUM_MAX / as an int. */
int obj_lex_real(const struct obj_lexer *lx, int i, real *out, struct err *e);
int obj_lex_int(const struct obj_lexer *lx, int i, long *out, struct err *e);
/* Tokens first..first+n-1 as numbers into out[0..n). */
int obj_lex_reals(const struct obj_lexer *lx, int first, int n, real *out, struct err *e);

/* The current line is `f I J K ...`: fan the polygon into triangles of
 * material `mat`.  Each index is i, i/t, i//n or i/t/n, 1-based, negative
 * counting back from the last of nv vertices (nvt texture coordinates, nvn
 * normals; pass -1 to skip those range checks).  Local vertex k becomes
 * scene vertex map[k], or base + k when map is NULL. */
int obj_lex_face(const struct obj_lexer *lx, int nv, int nvt, int nvn, const int *map, int base,
                 int mat, struct scene *s, struct err *e);

/* Read a whole file into a malloc'd NUL-terminated string (*text, caller
 * frees).  Failing to open/read is reported at (efile, eline); a NUL byte
 * inside the file is an error at its own line. */
int obj_read_text(const char *path, char **text, const char *efile, int eline, struct err *e);

/* Keep e->msg but move the error to (file, line); returns -1.  For errors
 * of the location-free scene appenders (out of memory). */
int obj_err_at(struct err *e, const char *file, int line);

/* out = folder of `base` + rel (rel as is if absolute).  -1 if it does not fit. */
int obj_path_join(char *out, size_t n, const char *base, const char *rel);

#endif
