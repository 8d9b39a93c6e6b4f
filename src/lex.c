/* lex.c -- see lex.h.
 *
 * The lexer copies one line at a time into the caller's struct lex and
 * splits it in place into tokens: no allocation, and the only limit is
 * LEX_LINE_MAX, checked before copying, so an overlong line is an error and
 * never an overflow.  Face indices are validated for the whole line before
 * any triangle is added, so a bad `f` line adds nothing.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lex.h"

static int lex_space(int c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/* UTF-16 without a byte-order mark: ASCII text has a NUL in every other
 * byte.  Looks at the first 64 byte pairs; 1 if one parity is all NUL and
 * the other has none. */
static int lex_nul_pattern(const unsigned char *u, size_t len)
{
    size_t k, pairs = len / 2 < 64 ? len / 2 : 64, z[2] = {0, 0};
    for (k = 0; k < 2 * pairs; k++)
        z[k & 1] += u[k] == 0;
    return pairs >= 2 && ((z[0] == pairs && z[1] == 0) || (z[1] == pairs && z[0] == 0));
}

int lex_check_text(const char *text, size_t len, const char *file, struct err *e)
{
    const unsigned char *u = (const unsigned char *)text;
    const char *nul = (const char *)memchr(text, '\0', len);
    size_t k;
    int line = 1;
    if (len >= 2 && ((u[0] == 0xFF && u[1] == 0xFE) || (u[0] == 0xFE && u[1] == 0xFF)))
        return err_set(e, file, 1, "file is UTF-16 (byte-order mark %02X %02X); save it as UTF-8",
                       u[0], u[1]);
    if (nul && lex_nul_pattern(u, len))
        return err_set(e, file, 1,
                       "file looks like UTF-16 (NUL bytes between ASCII characters); save it as "
                       "UTF-8");
    for (k = 0; k < len; k++) {
        if (u[k] == '\n')
            line++;
        else if (u[k] == 0)
            return err_set(e, file, line, "nul byte in file");
        /* A CR that is followed by more text on the same "line" ends a line
         * on classic Mac OS; reading it as a space would glue lines.  CR LF,
         * CR CR LF and a final CR stay harmless. */
        else if (u[k] == '\r' && k + 1 < len && u[k + 1] != '\n' && u[k + 1] != '\r')
            return err_set(e, file, line,
                           "line ends in a lone CR (classic Mac OS line endings); use LF or CRLF");
    }
    return 0;
}

void lex_init(struct lex *lx, const char *text, const char *file)
{
    const unsigned char *u = (const unsigned char *)text;
    /* Tolerate the UTF-8 byte-order mark some Windows editors write. */
    lx->p = (u[0] == 0xEF && u[1] == 0xBB && u[2] == 0xBF) ? text + 3 : text;
    lx->file = file;
    lx->lineno = 0;
    lx->ntok = 0;
}

/* Split lx->buf in place; `#` starts a comment anywhere on the line. */
static void lex_split(struct lex *lx)
{
    char *s = lx->buf;
    lx->ntok = 0;
    for (;;) {
        while (lex_space((unsigned char)*s))
            s++;
        if (*s == '\0' || *s == '#' || lx->ntok == LEX_TOK_MAX)
            return;
        lx->tok[lx->ntok++] = s;
        while (*s && *s != '#' && !lex_space((unsigned char)*s))
            s++;
        if (*s == '#') {
            *s = '\0';
            return;
        }
        if (*s)
            *s++ = '\0';
    }
}

int lex_next(struct lex *lx, struct err *e)
{
    while (*lx->p) {
        const char *q = lx->p;
        size_t n = 0;
        while (q[n] && q[n] != '\n')
            n++;
        lx->lineno++;
        lx->p = q[n] ? q + n + 1 : q + n;
        if (n > 0 && q[n - 1] == '\r')
            n--; /* CRLF line ending */
        if (n > LEX_LINE_MAX)
            return err_set(e, lx->file, lx->lineno, "line too long (more than %d characters)",
                           LEX_LINE_MAX);
        memcpy(lx->buf, q, n);
        lx->buf[n] = '\0';
        lex_split(lx);
        if (lx->ntok > 0)
            return 1;
    }
    return 0;
}

/* The end of a run of decimal digits (not isdigit: locale-free). */
static const char *lex_digits(const char *s)
{
    while (*s >= '0' && *s <= '9')
        s++;
    return s;
}

int lex_number(const char *t, double *out)
{
    const char *p = t + (*t == '+' || *t == '-'), *q = lex_digits(p);
    char *end;
    double d;
    int mantissa = q > p;
    p = q;
    if (*p == '.') {
        q = lex_digits(++p);
        mantissa |= q > p;
        p = q;
    }
    if (!mantissa)
        return LEX_ESYNTAX;
    if (*p == 'e' || *p == 'E') {
        p += 1 + (p[1] == '+' || p[1] == '-');
        if ((q = lex_digits(p)) == p)
            return LEX_ESYNTAX;
        p = q;
    }
    if (*p)
        return LEX_ESYNTAX;
    /* The grammar above is a subset of what strtod reads, so strtod now
     * only converts; it never sees hex, inf or nan. */
    d = strtod(t, &end);
    if (*end)
        return LEX_ESYNTAX;
    if (!isfinite(d))
        return LEX_ERANGE;
    *out = d;
    return 0;
}

int lex_integer(const char *t, int *negative, uint64_t *magnitude)
{
    const char *p = t + (*t == '+' || *t == '-');
    uint64_t m = 0;
    int over = 0;
    if (p == lex_digits(p) || *lex_digits(p))
        return LEX_ESYNTAX;
    for (; *p; p++) {
        unsigned d = (unsigned)(*p - '0');
        over |= m > (UINT64_MAX - d) / 10;
        m = m * 10 + d; /* wraps only once `over` is set */
    }
    if (over)
        return LEX_ERANGE;
    *negative = t[0] == '-';
    *magnitude = m;
    return 0;
}

const char *lex_quote(const char *t, struct lex_quoted *q)
{
    size_t n = strlen(t);
    if (n <= LEX_QUOTE_MAX) {
        memcpy(q->s, t, n + 1);
        return q->s;
    }
    n = LEX_QUOTE_MAX;
    /* t[n] continues a UTF-8 character: cut before its lead byte (at most
     * 3 bytes back; further back it is no UTF-8, and any cut will do) */
    while (n > LEX_QUOTE_MAX - 3 && ((unsigned char)t[n] & 0xC0) == 0x80)
        n--;
    memcpy(q->s, t, n);
    memcpy(q->s + n, "...", 4);
    return q->s;
}

/* Token i as a finite double with |x| <= LEX_NUM_MAX. */
static int lex_double(const struct lex *lx, int i, double *out, struct err *e)
{
    struct lex_quoted q;
    const char *t = lx->tok[i];
    double d = 0;
    int r = lex_number(t, &d);
    if (r == LEX_ESYNTAX)
        return err_set(e, lx->file, lx->lineno, "number expected, got '%s'", lex_quote(t, &q));
    if (r == LEX_ERANGE || fabs(d) > LEX_NUM_MAX)
        return err_set(e, lx->file, lx->lineno,
                       "number out of range '%s' (magnitude must be <= " LEX_NUM_MAX_TEXT ")",
                       lex_quote(t, &q));
    *out = d;
    return 0;
}

int lex_real(const struct lex *lx, int i, real *out, struct err *e)
{
    double d;
    if (lex_double(lx, i, &d, e))
        return -1;
    *out = (real)d; /* a coordinate may round to 0: harmless, ranged values use lex_ranged */
    return 0;
}

static int lex_in(double x, const struct lex_range *r)
{
    return (r->lo_open ? x > r->lo : x >= r->lo) && (r->hi_open ? x < r->hi : x <= r->hi);
}

int lex_ranged(const struct lex *lx, int i, const struct lex_range *r, real *out,
               struct err *e)
{
    struct lex_quoted q;
    double d;
    if (lex_double(lx, i, &d, e))
        return -1;
    if (!lex_in(d, r))
        return err_set(e, lx->file, lx->lineno, "%s must be %s (got %s)", r->what, r->text,
                       lex_quote(lx->tok[i], &q));
    *out = (real)d;
    if (!lex_in((double)*out, r))
        return err_set(e, lx->file, lx->lineno, "%s %s rounds to %g in " REAL_NAME
                       ", which is not %s", r->what, lex_quote(lx->tok[i], &q), (double)*out,
                       r->text);
    return 0;
}

int lex_reals(const struct lex *lx, int first, int n, real *out, struct err *e)
{
    int k;
    for (k = 0; k < n; k++)
        if (lex_real(lx, first + k, &out[k], e))
            return -1;
    return 0;
}

int lex_int(const struct lex *lx, int i, long *out, struct err *e)
{
    const char *t = lx->tok[i];
    struct lex_quoted q;
    uint64_t m = 0;
    int neg = 0, r = lex_integer(t, &neg, &m);
    if (r == LEX_ESYNTAX)
        return err_set(e, lx->file, lx->lineno, "integer expected, got '%s'", lex_quote(t, &q));
    if (r == LEX_ERANGE || m > 2147483647u)
        return err_set(e, lx->file, lx->lineno, "integer out of range '%s'", lex_quote(t, &q));
    *out = neg ? -(long)m : (long)m;
    return 0;
}

/* --------------------------------------------------------------- faces */

/* One face token split: each part's sign neg[k] and magnitude mag[k]
 * (saturated at UINT64_MAX: surely out of range), present has[k], and its
 * text as written (at[k], len[k]) for messages -- so `f 1 2 -99999999999`
 * is quoted as the user wrote it, not as a clamped or resolved value.  No
 * signed type holds an index before it is range-checked: the most negative
 * long (-2^63, or -2^31 where long is 32 bits) has no negation. */
struct face_parts {
    uint64_t mag[3];
    int neg[3], has[3], len[3];
    const char *at[3];
};

/* Digits at p as a saturated magnitude; returns the end of the digits. */
static const char *face_digits(const char *p, uint64_t *mag)
{
    uint64_t m = 0;
    for (; *p >= '0' && *p <= '9'; p++) {
        unsigned d = (unsigned)(*p - '0');
        m = m > (UINT64_MAX - d) / 10 ? UINT64_MAX : m * 10 + d;
    }
    *mag = m;
    return p;
}

/* Split "i", "i/t", "i//n", "i/t/n" into fp (integer parts, optional sign). */
static int face_split(const char *t, struct face_parts *fp)
{
    const char *p = t;
    int part, nslash = 0;
    memset(fp, 0, sizeof *fp);
    for (part = 0; part < 3; part++) {
        int sign = p[0] == '-' || p[0] == '+';
        if (p[sign] >= '0' && p[sign] <= '9') {
            fp->neg[part] = p[0] == '-';
            fp->has[part] = 1;
            fp->at[part] = p;
            p = face_digits(p + sign, &fp->mag[part]);
            fp->len[part] = (int)(p - fp->at[part]);
        }
        if (*p != '/')
            break;
        nslash++;
        p++;
    }
    if (*p != '\0' || !fp->has[0] || nslash > 2 || (nslash == 1 && !fp->has[1]) ||
        (nslash == 2 && !fp->has[2]))
        return -1;
    return 0;
}

/* Part k of fp, 1-based or negative (relative) among n >= 0 items ->
 * 0-based, or -1. */
static int face_resolve(const struct face_parts *fp, int k, int n)
{
    uint64_t m = fp->mag[k];
    if (m == 0 || m > (uint64_t)n)
        return -1;
    return fp->neg[k] ? n - (int)m : (int)m - 1;
}

/* Part k of a face token as written, quoted as lex_quote does. */
static const char *face_quote(const struct face_parts *fp, int k, struct lex_quoted *q)
{
    int n = fp->len[k] < LEX_QUOTE_MAX ? fp->len[k] : LEX_QUOTE_MAX;
    memcpy(q->s, fp->at[k], (size_t)n);
    memcpy(q->s + n, n < fp->len[k] ? "..." : "", n < fp->len[k] ? 4 : 1);
    return q->s;
}

/* Token k of the face line -> local vertex index (range-checks t and n)
 * and local normal index (-1: none, or nvn < 0). */
static int face_index(const struct lex *lx, int k, int nv, int nvt, int nvn, int *out,
                      int *nout, struct err *e)
{
    const char *t = lx->tok[k];
    struct lex_quoted q;
    struct face_parts f;
    int r;
    if (face_split(t, &f))
        return err_set(e, lx->file, lx->lineno, "face index expected, got '%s'", lex_quote(t, &q));
    if (f.mag[0] == 0 || (f.has[1] && f.mag[1] == 0) || (f.has[2] && f.mag[2] == 0))
        return err_set(e, lx->file, lx->lineno,
                       "face index 0 is invalid (indices start at 1) in '%s'", lex_quote(t, &q));
    if (f.has[1] && nvt >= 0 && face_resolve(&f, 1, nvt) < 0)
        return err_set(e, lx->file, lx->lineno,
                       "texture index %s out of range (have %d texture coordinates)",
                       face_quote(&f, 1, &q), nvt);
    if (f.has[2] && nvn >= 0 && face_resolve(&f, 2, nvn) < 0)
        return err_set(e, lx->file, lx->lineno, "normal index %s out of range (have %d normals)",
                       face_quote(&f, 2, &q), nvn);
    r = face_resolve(&f, 0, nv);
    if (r < 0)
        return err_set(e, lx->file, lx->lineno, "face index %s out of range (have %d vertices)",
                       face_quote(&f, 0, &q), nv);
    *out = r;
    *nout = f.has[2] && nvn >= 0 ? face_resolve(&f, 2, nvn) : -1;
    return 0;
}

/* Append triangle (a,b,c) unless its normal cannot be formed: an exactly
 * zero cross product means zero area [scene.h invariant].  (Not |n|^2 == 0:
 * that underflows for a triangle 1e-11 wide, which is a real triangle.)
 * vn: its scene vertex normals, or vn[0] < 0 (flat). */
static int face_add(struct scene *s, int a, int b, int c, const int *vn, int mat, struct err *e)
{
    vec3 n = v3_cross(v3_sub(s->verts[b], s->verts[a]), v3_sub(s->verts[c], s->verts[a]));
    int t;
    if (v3_is_zero(n))
        return 0;
    if ((t = scene_add_tri(s, a, b, c, mat, e)) < 0)
        return -1;
    if (vn[0] < 0 || vn[1] < 0 || vn[2] < 0)
        return 0; /* a corner without a normal: the triangle shades flat */
    return scene_set_tri_normals(s, t, vn[0], vn[1], vn[2], e);
}

int lex_face(const struct lex *lx, int nv, int nvt, int nvn, const int *map, int base,
             int nbase, int mat, struct scene *s, struct err *e)
{
    int k, first, prev, cur, vn[3];
    if (lx->ntok < 4)
        return err_set(e, lx->file, lx->lineno, "'%s' needs at least 3 vertices, got %d",
                       lx->tok[0], lx->ntok - 1);
    /* Validate every index before adding anything, so a bad line adds no
     * triangle. */
    for (k = 1; k < lx->ntok; k++)
        if (face_index(lx, k, nv, nvt, nvn, &cur, &vn[2], e))
            return -1;
    face_index(lx, 1, nv, nvt, nvn, &first, &vn[0], e);
    face_index(lx, 2, nv, nvt, nvn, &prev, &vn[1], e);
    first = map ? map[first] : base + first;
    prev = map ? map[prev] : base + prev;
    for (k = 0; k < 2; k++) /* local normal -> scene normal; -1 stays -1 */
        vn[k] = nbase >= 0 && vn[k] >= 0 ? nbase + vn[k] : -1;
    for (k = 3; k < lx->ntok; k++) {
        face_index(lx, k, nv, nvt, nvn, &cur, &vn[2], e);
        cur = map ? map[cur] : base + cur;
        vn[2] = nbase >= 0 && vn[2] >= 0 ? nbase + vn[2] : -1;
        if (face_add(s, first, prev, cur, vn, mat, e))
            return err_at(e, lx->file, lx->lineno);
        prev = cur;
        vn[1] = vn[2];
    }
    return 0;
}
