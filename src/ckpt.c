/* ckpt.c -- see ckpt.h; the layout is docs/checkpoint.md.
 *
 *   magic "MCPMCKPT" | u32 version | u32 0 | u64 file length | u64 scene
 *   hash | u64 first | u64 end | u32 L, L bytes of options text | u32 F |
 *   F x (u32 name length, name, u32 kind, u64 count, payload) | u64 FNV-1a
 *
 * Payloads are count x 8 bytes (integers and doubles) or count bytes
 * (BYTES).  ckpt_read verifies the whole layout once, recording where each
 * field starts, so ckpt_get only looks fields up.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ckpt.h"
#include "io.h"

/* A 16384^2 render with every sum fits in 2^40 bytes; where size_t is
 * narrower (32-bit ports) the most it can hold is the limit. */
#if SIZE_MAX / 2 >= 0xFFFFFFFFFFu
#define CKPT_READ_MAX ((size_t)1 << 40)
#else
#define CKPT_READ_MAX (SIZE_MAX / 2)
#endif
#define CKPT_FIXED 48                   /* bytes before the options text */

uint64_t ckpt_hash(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    size_t i;
    for (i = 0; i < n; i++) {
        h ^= b[i];
        h *= UINT64_C(0x100000001b3);
    }
    return h;
}

static void le64(unsigned char *b, uint64_t v)
{
    int i;
    for (i = 0; i < 8; i++)
        b[i] = (unsigned char)(v >> (8 * i));
}

static uint64_t rd64(const unsigned char *b)
{
    uint64_t v = 0;
    int i;
    for (i = 7; i >= 0; i--)
        v = v << 8 | b[i];
    return v;
}

static uint64_t dbits(double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    return u;
}

static uint64_t hash_u64(uint64_t h, uint64_t v)
{
    unsigned char b[8];
    le64(b, v);
    return ckpt_hash(h, b, 8);
}

static uint64_t hash_v3(uint64_t h, vec3 v)
{
    h = hash_u64(h, dbits((double)v.x));
    h = hash_u64(h, dbits((double)v.y));
    return hash_u64(h, dbits((double)v.z));
}

uint64_t ckpt_scene_hash(const struct scene *s)
{
    uint64_t h = CKPT_HASH_INIT;
    int i, k;
    h = hash_u64(hash_u64(h, (uint64_t)s->width), (uint64_t)s->height);
    h = hash_v3(hash_v3(hash_v3(h, s->camera.eye), s->camera.look), s->camera.up);
    h = hash_u64(h, dbits((double)s->camera.fov_deg));
    for (i = 0; i < s->nverts; i++)
        h = hash_v3(h, s->verts[i]);
    for (i = 0; i < s->ntris; i++) {
        for (k = 0; k < 3; k++)
            h = hash_u64(h, (uint64_t)s->tris[i].v[k]);
        h = hash_u64(h, (uint64_t)s->tris[i].mat);
    }
    for (i = 0; i < s->ntri_vn; i++) /* smooth shading (none: --shading-normals off) */
        for (k = 0; k < 3; k++) {
            int v = s->tri_vn[i].n[k];
            h = v >= 0 ? hash_v3(h, s->normals[v]) : hash_u64(h, (uint64_t)-1);
        }
    for (i = 0; i < s->nspheres; i++)
        h = hash_u64(hash_u64(hash_v3(h, s->spheres[i].center),
                              dbits((double)s->spheres[i].radius)), (uint64_t)s->spheres[i].mat);
    for (i = 0; i < s->nmats; i++) {
        const struct scene_material *m = &s->mats[i];
        h = ckpt_hash(h, m->name, strlen(m->name) + 1);
        h = hash_u64(hash_v3(h, m->color), (uint64_t)m->kind);
        h = hash_u64(hash_v3(hash_u64(h, dbits((double)m->ior)), m->emission),
                     (uint64_t)m->two_sided);
    }
    for (i = 0; i < s->npoints; i++)
        h = hash_v3(hash_v3(h, s->points[i].pos), s->points[i].intensity);
    return h;
}

/* ---- writing ---------------------------------------------------------- */

struct ckpt_sink {
    FILE *f;
    uint64_t h;
};

static void put(struct ckpt_sink *s, const void *p, size_t n)
{
    s->h = ckpt_hash(s->h, p, n);
    fwrite(p, 1, n, s->f);
}

static void put64(struct ckpt_sink *s, uint64_t v)
{
    unsigned char b[8];
    le64(b, v);
    put(s, b, 8);
}

static void put32(struct ckpt_sink *s, uint32_t v)
{
    unsigned char b[4];
    int i;
    for (i = 0; i < 4; i++)
        b[i] = (unsigned char)(v >> (8 * i));
    put(s, b, 4);
}

/* Element k of field f as the 8 bytes' value it is written as. */
/* Element k of f: its address, for elements of `size` bytes. */
static void *elem_at(const struct ckpt_field *f, size_t k, size_t size)
{
    return (char *)f->p + k * (f->stride ? f->stride : size);
}

static uint64_t elem(const struct ckpt_field *f, size_t k)
{
    switch (f->kind) {
    case CKPT_U64: return *(const uint64_t *)elem_at(f, k, sizeof(uint64_t));
    case CKPT_INT: return (uint64_t)(int64_t) * (const int *)elem_at(f, k, sizeof(int));
    case CKPT_LONG: return (uint64_t)(int64_t) * (const long *)elem_at(f, k, sizeof(long));
    case CKPT_F64: return dbits(*(const double *)elem_at(f, k, sizeof(double)));
    case CKPT_BYTES: break;
    }
    return 0;
}

static size_t payload_bytes(const struct ckpt_field *f)
{
    return f->kind == CKPT_BYTES ? f->n : 8 * f->n;
}

/* Buffered: a field of millions of doubles is written 8 KiB at a time. */
static void put_field(struct ckpt_sink *s, const struct ckpt_field *f)
{
    unsigned char buf[8192];
    size_t k, used = 0;
    put32(s, (uint32_t)strlen(f->name));
    put(s, f->name, strlen(f->name));
    put32(s, (uint32_t)f->kind);
    put64(s, (uint64_t)f->n);
    if (f->kind == CKPT_BYTES) {
        put(s, f->p, f->n);
        return;
    }
    for (k = 0; k < f->n; k++) {
        le64(buf + used, elem(f, k));
        if ((used += 8) == sizeof buf) {
            put(s, buf, used);
            used = 0;
        }
    }
    put(s, buf, used);
}

int ckpt_write(const char *path, const struct ckpt_head *h, const struct ckpt_field *f, int nf,
               struct err *e)
{
    struct io_out o;
    struct ckpt_sink s;
    size_t ol = strlen(h->opts), len = CKPT_FIXED + 4 + ol + 4 + 8;
    int i;
    for (i = 0; i < nf; i++)
        len += 4 + strlen(f[i].name) + 4 + 8 + payload_bytes(&f[i]);
    if (io_out_open(&o, path, e))
        return -1;
    s.f = o.f;
    s.h = CKPT_HASH_INIT;
    put(&s, CKPT_MAGIC, 8);
    put32(&s, CKPT_VERSION);
    put32(&s, 0);
    put64(&s, (uint64_t)len);
    put64(&s, h->scene_hash);
    put64(&s, h->first);
    put64(&s, h->end);
    put32(&s, (uint32_t)ol);
    put(&s, h->opts, ol);
    put32(&s, (uint32_t)nf);
    for (i = 0; i < nf; i++)
        put_field(&s, &f[i]);
    put64(&s, s.h);
    return io_out_commit(&o, e); /* checks ferror: any failed fwrite above */
}

/* ---- reading ---------------------------------------------------------- */

static uint32_t rd32(const unsigned char *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

static int bad(const struct ckpt_file *cf, struct err *e, const char *what)
{
    return err_set(e, NULL, 0, "checkpoint '%s': %s", cf->path, what);
}

/* The fixed header: magic, version, length, checksum. */
static int read_head(struct ckpt_file *cf, struct err *e)
{
    const unsigned char *d = cf->data;
    uint64_t want;
    char msg[128];
    if (cf->len < 8 || memcmp(d, CKPT_MAGIC, 8) != 0)
        return bad(cf, e, "not an mcpm checkpoint (no MCPMCKPT at its start)");
    if (cf->len < CKPT_FIXED + 4)
        return bad(cf, e, "truncated (shorter than its header)");
    if (rd32(d + 8) != CKPT_VERSION) {
        snprintf(msg, sizeof msg, "format version %lu, this mcpm reads version %d",
                 (unsigned long)rd32(d + 8), CKPT_VERSION);
        return bad(cf, e, msg);
    }
    want = rd64(d + 16);
    if (want != cf->len) {
        snprintf(msg, sizeof msg, "%s (%llu bytes, its header says %llu)",
                 want > cf->len ? "truncated" : "corrupted: longer than written",
                 (unsigned long long)cf->len, (unsigned long long)want);
        return bad(cf, e, msg);
    }
    if (ckpt_hash(CKPT_HASH_INIT, d, cf->len - 8) != rd64(d + cf->len - 8))
        return bad(cf, e, "corrupted (its checksum does not match its bytes)");
    cf->head.scene_hash = rd64(d + 24);
    cf->head.first = rd64(d + 32);
    cf->head.end = rd64(d + 40);
    return 0;
}

/* The options text and the field table (after the checksum held: any
 * inconsistency now is a file written wrong, called corrupted too). */
static int read_fields(struct ckpt_file *cf, struct err *e)
{
    const unsigned char *d = cf->data;
    size_t at = CKPT_FIXED, end = cf->len - 8, ol = rd32(d + at);
    int i;
    if (ol >= CKPT_OPTS_MAX || at + 4 + ol + 4 > end)
        return bad(cf, e, "corrupted (options text)");
    memcpy(cf->head.opts, d + at + 4, ol);
    cf->head.opts[ol] = '\0';
    at += 4 + ol;
    cf->nfields = (int)rd32(d + at);
    at += 4;
    if (cf->nfields > 100000 || !(cf->at = calloc((size_t)cf->nfields + 1, sizeof *cf->at)))
        return bad(cf, e, "corrupted (field count)");
    for (i = 0; i < cf->nfields; i++) {
        size_t nl, bytes;
        uint64_t n, kind;
        cf->at[i] = at;
        if (end - at < 4 || (nl = rd32(d + at)) > 256 || end - at < 4 + nl + 12)
            return bad(cf, e, "corrupted (a field's header)");
        kind = rd32(d + at + 4 + nl);
        n = rd64(d + at + 8 + nl);
        if (kind < CKPT_U64 || kind > CKPT_BYTES ||
            n > (uint64_t)(end - at) / (kind == CKPT_BYTES ? 1 : 8))
            return bad(cf, e, "corrupted (a field's kind or count)");
        bytes = kind == CKPT_BYTES ? (size_t)n : 8 * (size_t)n;
        if (bytes > end - at - (16 + nl))
            return bad(cf, e, "corrupted (a field runs past the end)");
        at += 16 + nl + bytes;
    }
    return at == end ? 0 : bad(cf, e, "corrupted (bytes after the last field)");
}

int ckpt_read(const char *path, struct ckpt_file *cf, struct err *e)
{
    char *buf = NULL;
    memset(cf, 0, sizeof *cf);
    if (!(cf->path = malloc(strlen(path) + 1)))
        return err_oom(e, NULL, 0, "a file name", strlen(path) + 1);
    strcpy(cf->path, path);
    if (io_read_file(path, CKPT_READ_MAX, &buf, &cf->len, e))
        return -1;
    cf->data = (unsigned char *)buf;
    return read_head(cf, e) || read_fields(cf, e) ? -1 : 0;
}

void ckpt_file_free(struct ckpt_file *cf)
{
    free(cf->path);
    free(cf->data);
    free(cf->at);
    memset(cf, 0, sizeof *cf);
}

/* The line of `key` in an options text (up to its newline), or NULL. */
static const char *opt_line(const char *opts, const char *key, size_t kl)
{
    const char *p = opts;
    while (p && *p) {
        if (strncmp(p, key, kl) == 0 && p[kl] == '=')
            return p;
        p = strchr(p, '\n');
        p = p ? p + 1 : NULL;
    }
    return NULL;
}

static size_t line_len(const char *p)
{
    const char *q = strchr(p, '\n');
    return q ? (size_t)(q - p) : strlen(p);
}

/* The first line of a that b does not have verbatim: 1 and its key. */
static int first_missing(const char *a, const char *b, const char **line)
{
    const char *p = a;
    while (*p) {
        size_t n = line_len(p), kl = (size_t)(strchr(p, '=') ? strchr(p, '=') - p : 0);
        const char *q = kl && kl < n ? opt_line(b, p, kl) : NULL;
        if (!q || line_len(q) != n || strncmp(p, q, n) != 0) {
            *line = p;
            return 1;
        }
        p += n + (p[n] == '\n');
    }
    return 0;
}

int ckpt_check(const struct ckpt_file *cf, uint64_t scene_hash, const char *opts, struct err *e)
{
    const char *l;
    if (cf->head.scene_hash != scene_hash)
        return err_set(e, NULL, 0, "checkpoint '%s' is of another scene (scene hash %016llx, "
                                   "this scene's %016llx)",
                       cf->path, (unsigned long long)cf->head.scene_hash,
                       (unsigned long long)scene_hash);
    if (first_missing(cf->head.opts, opts, &l) || first_missing(opts, cf->head.opts, &l)) {
        size_t kl = strchr(l, '=') ? (size_t)(strchr(l, '=') - l) : 0;
        if (!kl) /* a line that is no key=value: not a file mcpm wrote */
            return bad(cf, e, "corrupted (options text)");
        const char *mine = opt_line(opts, l, kl), *theirs = opt_line(cf->head.opts, l, kl);
        return err_set(e, NULL, 0, "checkpoint '%s' was written with %.*s, this render has %.*s",
                       cf->path, theirs ? (int)line_len(theirs) : 4, theirs ? theirs : "none",
                       mine ? (int)line_len(mine) : 4, mine ? mine : "none");
    }
    return 0;
}

/* Index of field `name`, or -1. */
static int find(const struct ckpt_file *cf, const char *name)
{
    size_t nl = strlen(name);
    int i;
    for (i = 0; i < cf->nfields; i++)
        if (rd32(cf->data + cf->at[i]) == nl && memcmp(cf->data + cf->at[i] + 4, name, nl) == 0)
            return i;
    return -1;
}

size_t ckpt_count(const struct ckpt_file *cf, const char *name)
{
    int i = find(cf, name);
    return i < 0 ? 0 : (size_t)rd64(cf->data + cf->at[i] + 8 + strlen(name));
}

static void store(const struct ckpt_field *f, size_t k, uint64_t v)
{
    switch (f->kind) {
    case CKPT_U64: *(uint64_t *)elem_at(f, k, sizeof(uint64_t)) = v; break;
    case CKPT_INT: *(int *)elem_at(f, k, sizeof(int)) = (int)(int64_t)v; break;
    case CKPT_LONG: *(long *)elem_at(f, k, sizeof(long)) = (long)(int64_t)v; break;
    case CKPT_F64: memcpy(elem_at(f, k, sizeof(double)), &v, sizeof v); break;
    case CKPT_BYTES: break;
    }
}

static int get_one(const struct ckpt_file *cf, const struct ckpt_field *f, struct err *e)
{
    int i = find(cf, f->name);
    size_t nl = strlen(f->name), k;
    const unsigned char *d;
    char msg[160];
    if (i < 0) {
        snprintf(msg, sizeof msg, "has no field '%s'", f->name);
        return bad(cf, e, msg);
    }
    d = cf->data + cf->at[i] + 4 + nl;
    if (rd32(d) != (uint32_t)f->kind || rd64(d + 4) != (uint64_t)f->n) {
        snprintf(msg, sizeof msg, "field '%s' holds %llu values of kind %lu, %llu of kind %d expected",
                 f->name, (unsigned long long)rd64(d + 4), (unsigned long)rd32(d),
                 (unsigned long long)f->n, (int)f->kind);
        return bad(cf, e, msg);
    }
    d += 12;
    if (f->kind == CKPT_BYTES)
        memcpy(f->p, d, f->n);
    else
        for (k = 0; k < f->n; k++)
            store(f, k, rd64(d + 8 * k));
    return 0;
}

int ckpt_get(const struct ckpt_file *cf, const struct ckpt_field *f, int nf, int exact,
             struct err *e)
{
    int i;
    char msg[96];
    for (i = 0; i < nf; i++)
        if (get_one(cf, &f[i], e))
            return -1;
    if (exact && cf->nfields != nf) {
        snprintf(msg, sizeof msg, "holds %d fields, %d expected", cf->nfields, nf);
        return bad(cf, e, msg);
    }
    return 0;
}

long ckpt_opt_long(const char *opts, const char *key, long def)
{
    const char *l = opt_line(opts, key, strlen(key));
    return l ? strtol(l + strlen(key) + 1, NULL, 10) : def;
}
