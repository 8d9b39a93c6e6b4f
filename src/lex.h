/* lex.h -- the lexical layer shared by the scene reader and the OBJ/MTL importer.
 *
 * What it does: cuts NUL-terminated text into lines of whitespace-separated
 * tokens (`#` comments, CRLF tolerated, lines longer than LEX_LINE_MAX
 * rejected), reads tokens as numbers of the one number grammar of
 * docs/scene-format.md, and reads the face-index syntax (`i`, `i/t`,
 * `i//n`, `i/t/n`) of `f` lines.  parse.c and obj.c both use it, so both
 * readers reject the same malformed input with the same words.
 * References: the Wavefront OBJ and MTL specifications (Wavefront
 * Technologies, "Advanced Visualizer" manual, appendices B1 and B2).
 *
 * Owns: nothing; a struct lex points into the caller's text.  Errors are
 * values: -1 with `e` holding file, 1-based line and message.
 * Thread-safety: re-entrant (no globals).
 */
#ifndef MCPM_LEX_H
#define MCPM_LEX_H

#include <stdint.h>

#include "scene.h"

#define LEX_LINE_MAX 4096                  /* characters per line, CR/LF excluded */
#define LEX_TOK_MAX (LEX_LINE_MAX / 2 + 1) /* tokens per line can never exceed this */
#define LEX_NUM_MAX 1e15                   /* largest magnitude a number may have */
#define LEX_NUM_MAX_TEXT "1e15"

/* A line cursor over NUL-terminated text.  After lex_next() returns 1,
 * tok[0..ntok) are the current line's tokens (ntok >= 1), lineno its
 * 1-based number.  Big (about 21 KB): allocate it, don't put it on a small
 * stack. */
struct lex {
    const char *p;    /* next unread byte */
    const char *file; /* name used in messages (not copied) */
    int lineno;
    int ntok;
    char *tok[LEX_TOK_MAX];
    char buf[LEX_LINE_MAX + 1];
};

/* The one number grammar of scene, OBJ and MTL files and of the command
 * line (docs/scene-format.md, "Numbers"):
 *   number  = [sign] (digits ["." [digits]] | "." digits) [("e"|"E") [sign] digits]
 *   integer = [sign] digits          sign = "+" | "-"
 * Decimal only: no hexadecimal, inf, nan, spaces or other characters.
 * lex_number: a finite double (0, LEX_ESYNTAX, or LEX_ERANGE if it
 * overflows).  lex_integer: sign and exact magnitude, no double involved
 * (LEX_ERANGE beyond 2^64 - 1); the caller checks its own range. */
#define LEX_ESYNTAX (-1)
#define LEX_ERANGE (-2)
int lex_number(const char *t, double *out);
int lex_integer(const char *t, int *negative, uint64_t *magnitude);

/* Check the bytes of a whole file (len bytes, NULs included) before
 * lexing: UTF-16 (a byte-order mark FF FE / FE FF, or NULs in every other
 * byte) is named as such, any other NUL byte is an error at its line, and
 * so is a lone CR used as a line break.  0 or -1 (e filled, at `file`). */
int lex_check_text(const char *text, size_t len, const char *file, struct err *e);

void lex_init(struct lex *lx, const char *text, const char *file);
/* Next line with at least one token: 1; end of text: 0; -1 if the line is
 * longer than LEX_LINE_MAX (e filled). */
int lex_next(struct lex *lx, struct err *e);
/* Token i as a finite number with |x| <= LEX_NUM_MAX / as an int. */
int lex_real(const struct lex *lx, int i, real *out, struct err *e);
int lex_int(const struct lex *lx, int i, long *out, struct err *e);
/* Tokens first..first+n-1 as numbers into out[0..n). */
int lex_reals(const struct lex *lx, int first, int n, real *out, struct err *e);

/* The range of a number with a meaning: [lo, hi], either end open.  `what`
 * and `text` make the messages "WHAT must be TEXT (got TOKEN)" and "WHAT
 * TOKEN rounds to X in float, which is not TEXT". */
struct lex_range {
    double lo, hi;
    int lo_open, hi_open;
    const char *what, *text;
};

/* Token i as a number in range r: the value as written -- in double, before
 * it is rounded to `real` -- must lie in r (so 1.00000001 is no albedo),
 * and so must the value it rounds to (so radius 1e-300, > 0 as written,
 * is refused for what it becomes in float, not called "not > 0"). */
int lex_ranged(const struct lex *lx, int i, const struct lex_range *r, real *out,
               struct err *e);

/* Token t as messages quote it: at most LEX_QUOTE_MAX bytes, cut before a
 * UTF-8 character rather than through it, "..." marking the cut; into q,
 * which it returns.  (err_set then escapes control bytes.)  A quoted token
 * is evidence, not an echo of the user's file: a non-MTL file named by
 * mtllib shows the start of its first word, not its first line. */
#define LEX_QUOTE_MAX 64
struct lex_quoted {
    char s[LEX_QUOTE_MAX + 4];
};
const char *lex_quote(const char *t, struct lex_quoted *q);

/* The current line is `f I J K ...`: fan the polygon into triangles of
 * material `mat`.  Each index is i, i/t, i//n or i/t/n, 1-based, negative
 * counting back from the last of nv vertices (nvt texture coordinates, nvn
 * normals; pass -1 to skip those range checks).  Local vertex k becomes
 * scene vertex map[k], or base + k when map is NULL; local normal k scene
 * normal nbase + k (nbase < 0: normals ignored), and a triangle whose three
 * corners all name one shades smooth (scene_set_tri_normals). */
int lex_face(const struct lex *lx, int nv, int nvt, int nvn, const int *map, int base,
             int nbase, int mat, struct scene *s, struct err *e);

#endif
