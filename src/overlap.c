/* overlap.c -- see overlap.h.
 *
 * Three passes over the triangles, each a sort:
 *   1. exact repeats: key = the three positions sorted (any order, either
 *      winding); a run of equal keys repeats its first (lowest) triangle;
 *   2. planes: key = cell of (the unit normal, its largest component made
 *      positive; the offset from the scene's centre), cells wide enough
 *      for the tolerances; neighbouring cells join one group (ov_group);
 *   3. per group: the corners at one position, sorted by angle, decide
 *      the pairs that share a corner (ov_corners); then the hierarchical
 *      grid: level L has cells h0 * 2^L wide, h0 the smallest bounding box
 *      in the group; a triangle is entered (hashed: level, cell; with its
 *      hub corner) in the <= 4 cells of its level and queries the cells of
 *      its box at every level >= its own present, but not the entries of
 *      its own hub.  A hash collision only adds a candidate; ov_pair
 *      (coplanar within the tolerances, then separating axes) decides.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "overlap.h"

#define OVERLAP_LEVELS 62
/* Coplanar within float precision.  A float vertex is its intended point
 * rounded by at most 2^-24 of the scene's largest coordinate M per axis,
 * so within sqrt(3) 2^-24 M of the intended plane: the offset tolerance
 * 2^-18 M is 37 times that.  A normal turns by about that over the
 * triangle's width w, 2^-23 M / w: 2^-14 holds w > 2^-9 M. */
#define OV_TOL_D 0x1p-18
#define OV_TOL_N 0x1p-14

struct ov_key {       /* passes 1 and 2 */
    double k[9];
    int tri;
};

struct ov_tri {       /* a triangle of one plane: in the plane's projection, in 3D */
    double p[3][2], lo[2], hi[2], q[3][3], n[3], d;
    int tri, level, ax, hub, deg; /* hub: the corner most faces share, deg: how many */
};

struct ov_wedge {     /* a triangle's corner: position, angles start..start+span */
    double x, y, start, span;
    int at, k;
};

struct ov_cell {
    uint64_t h;
    int hub, at;      /* the triangle's hub; its index into ov_tri */
};

struct ov_work {
    const struct scene *s;
    struct overlap_result *r;
    int *mark;        /* mark[t]: an earlier triangle t overlaps, or -1 */
    struct ov_tri *t;
    struct ov_cell *cell;
    struct ov_wedge *wedge;
    double tol;       /* the offset tolerance: OV_TOL_D of the largest coordinate */
};

static int ov_key_cmp(const void *a, const void *b)
{
    const struct ov_key *x = (const struct ov_key *)a, *y = (const struct ov_key *)b;
    int i;
    for (i = 0; i < 9; i++)
        if (x->k[i] != y->k[i])
            return x->k[i] < y->k[i] ? -1 : 1;
    return (x->tri > y->tri) - (x->tri < y->tri);
}

static int ov_wedge_cmp(const void *a, const void *b)
{
    const struct ov_wedge *x = (const struct ov_wedge *)a, *y = (const struct ov_wedge *)b;
    if (x->x != y->x || x->y != y->y)
        return x->x != y->x ? (x->x < y->x ? -1 : 1) : (x->y < y->y ? -1 : 1);
    if (x->start != y->start)
        return x->start < y->start ? -1 : 1;
    return x->at != y->at ? (x->at < y->at ? -1 : 1) : (x->k > y->k) - (x->k < y->k);
}

static int ov_cell_cmp(const void *a, const void *b)
{
    const struct ov_cell *x = (const struct ov_cell *)a, *y = (const struct ov_cell *)b;
    if (x->h != y->h)
        return x->h < y->h ? -1 : 1;
    if (x->hub != y->hub)
        return x->hub < y->hub ? -1 : 1;
    return (x->at > y->at) - (x->at < y->at);
}

static void ov_note(struct ov_work *w, int later, int earlier)
{
    if (w->mark[later] < 0) {
        w->mark[later] = earlier;
        w->r->count++;
    }
}

static int ov_less3(const double *a, const double *b)
{
    return a[0] != b[0] ? a[0] < b[0] : a[1] != b[1] ? a[1] < b[1] : a[2] < b[2];
}

/* Pass 1: the three positions in lexicographic order (-0 == +0). */
static void ov_exact_key(const struct scene *s, int t, struct ov_key *k)
{
    double p[3][3], tmp[3];
    int i, j;
    for (i = 0; i < 3; i++) {
        vec3 v = s->verts[s->tris[t].v[i]];
        p[i][0] = (double)v.x + 0.0;
        p[i][1] = (double)v.y + 0.0;
        p[i][2] = (double)v.z + 0.0;
    }
    for (i = 0; i < 2; i++)
        for (j = 2; j > i; j--)
            if (ov_less3(p[j], p[j - 1])) {
                memcpy(tmp, p[j], sizeof tmp);
                memcpy(p[j], p[j - 1], sizeof tmp);
                memcpy(p[j - 1], tmp, sizeof tmp);
            }
    memcpy(k->k, p, sizeof k->k);
    k->tri = t;
}

/* The unit normal of triangle t, sign made canonical (its largest
 * component positive); returns that component's axis. */
static int ov_normal(const struct scene *s, int t, double n[3])
{
    const int *v = s->tris[t].v;
    double e1[3], e2[3], len;
    int i, ax = 0;
    for (i = 0; i < 3; i++) {
        double a = (double)v3_get(s->verts[v[0]], i);
        e1[i] = (double)v3_get(s->verts[v[1]], i) - a;
        e2[i] = (double)v3_get(s->verts[v[2]], i) - a;
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    for (i = 1; i < 3; i++)
        if (fabs(n[i]) > fabs(n[ax]))
            ax = i;
    len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) * (n[ax] < 0 ? -1 : 1);
    for (i = 0; i < 3; i++)
        n[i] /= len;
    return ax;
}

/* Pass 2: plane key of triangle t: its cell of normal (width OV_TOL_N)
 * and offset from the scene's centre c (width 64 tol, 2^-12 M: faces that
 * ov_pair finds one plane have normals within 2^-14 and corners within
 * tol, so their offsets at c, up to 2 sqrt(3) M away, differ by less). */
static void ov_plane_key(const struct scene *s, int t, const double c[3], double tol,
                         struct ov_key *k)
{
    double n[3], d = 0;
    int i;
    ov_normal(s, t, n);
    memset(k, 0, sizeof *k);
    for (i = 0; i < 3; i++) {
        d += n[i] * ((double)v3_get(s->verts[s->tris[t].v[0]], i) - c[i]);
        k->k[i] = floor(n[i] / OV_TOL_N + 0.5);
    }
    k->k[3] = floor(d / (64 * tol) + 0.5);
    k->tri = t;
}

/* Do coplanar triangles t[0], t[1] (projected) share area?  Separating
 * axes: the six edge normals; touching (within 1e-9 of the coordinates)
 * is not sharing. */
static int ov_sat(double t[2][3][2])
{
    double big = 0;
    int i, j, k;
    for (i = 0; i < 2; i++)
        for (j = 0; j < 3; j++)
            for (k = 0; k < 2; k++)
                big = fabs(t[i][j][k]) > big ? fabs(t[i][j][k]) : big;
    for (i = 0; i < 2; i++)
        for (j = 0; j < 3; j++) {
            const double *p = t[i][j], *q = t[i][(j + 1) % 3];
            double ax = q[1] - p[1], ay = p[0] - q[0], lo[2], hi[2], tol;
            int m;
            tol = 1e-9 * (fabs(ax) + fabs(ay)) * big;
            for (m = 0; m < 2; m++) {
                lo[m] = hi[m] = ax * t[m][0][0] + ay * t[m][0][1];
                for (k = 1; k < 3; k++) {
                    double x = ax * t[m][k][0] + ay * t[m][k][1];
                    lo[m] = x < lo[m] ? x : lo[m];
                    hi[m] = x > hi[m] ? x : hi[m];
                }
            }
            if (hi[0] <= lo[1] + tol || hi[1] <= lo[0] + tol)
                return 0;
        }
    return 1;
}

/* Are a and b one plane, within float precision (the tolerances above),
 * and do they share area there (separating axes, projected along a's
 * largest normal component)? */
static int ov_pair(const struct ov_tri *a, const struct ov_tri *b, double tol)
{
    const struct ov_tri *t[2];
    double c[3], pr[2][3][2];
    int i, j, u = a->ax == 0 ? 1 : 0, v = a->ax == 2 ? 1 : 2;
    c[0] = a->n[1] * b->n[2] - a->n[2] * b->n[1];
    c[1] = a->n[2] * b->n[0] - a->n[0] * b->n[2];
    c[2] = a->n[0] * b->n[1] - a->n[1] * b->n[0];
    if (c[0] * c[0] + c[1] * c[1] + c[2] * c[2] > OV_TOL_N * OV_TOL_N)
        return 0;
    t[0] = a;
    t[1] = b;
    for (i = 0; i < 2; i++)
        for (j = 0; j < 3; j++) {
            const double *q = t[i]->q[j], *n = t[1 - i]->n;
            if (fabs(n[0] * q[0] + n[1] * q[1] + n[2] * q[2] - t[1 - i]->d) > tol)
                return 0;
            pr[i][j][0] = q[u];
            pr[i][j][1] = q[v];
        }
    return ov_sat(pr);
}

static uint64_t ov_hash(int level, int64_t cx, int64_t cy)
{
    uint64_t h = (uint64_t)level * 0x9E3779B97F4A7C15u ^ (uint64_t)cx * 0xBF58476D1CE4E5B9u ^
                 (uint64_t)cy * 0x94D049BB133111EBu;
    h ^= h >> 31;
    h *= 0xD6E8FEB86659FD93u;
    return h ^ (h >> 32);
}

/* Cell of coordinate x at cell width c from origin g (capped: a capped
 * index only merges cells, which adds candidates). */
static int64_t ov_cell_of(double x, double g, double c)
{
    double i = floor((x - g) / c);
    return i < 0 ? 0 : i > 1e18 ? (int64_t)1e18 : (int64_t)i;
}

/* Plane coordinates, boxes and levels of the m triangles keys[0..m). */
static void ov_plane_setup(struct ov_work *w, const struct ov_key *keys, int m, double g[2],
                           double *h0, uint64_t *levels)
{
    double n0[3];
    int i, j, k, ax = ov_normal(w->s, keys[0].tri, n0), u = ax == 0 ? 1 : 0, v = ax == 2 ? 1 : 2;
    *h0 = -1;
    g[0] = g[1] = 0;
    for (i = 0; i < m; i++) {
        struct ov_tri *t = &w->t[i];
        double ext;
        t->tri = keys[i].tri;
        t->ax = ov_normal(w->s, t->tri, t->n);
        for (j = 0; j < 3; j++) {
            vec3 p = w->s->verts[w->s->tris[t->tri].v[j]];
            for (k = 0; k < 3; k++)
                t->q[j][k] = (double)v3_get(p, k);
            t->p[j][0] = t->q[j][u];
            t->p[j][1] = t->q[j][v];
        }
        t->d = t->n[0] * t->q[0][0] + t->n[1] * t->q[0][1] + t->n[2] * t->q[0][2];
        for (k = 0; k < 2; k++) {
            t->lo[k] = t->hi[k] = t->p[0][k];
            for (j = 1; j < 3; j++) {
                t->lo[k] = t->p[j][k] < t->lo[k] ? t->p[j][k] : t->lo[k];
                t->hi[k] = t->p[j][k] > t->hi[k] ? t->p[j][k] : t->hi[k];
            }
            g[k] = i == 0 || t->lo[k] < g[k] ? t->lo[k] : g[k];
        }
        ext = t->hi[0] - t->lo[0] > t->hi[1] - t->lo[1] ? t->hi[0] - t->lo[0] : t->hi[1] - t->lo[1];
        *h0 = *h0 < 0 || ext < *h0 ? ext : *h0;
    }
    *levels = 0;
    for (i = 0; i < m; i++) {
        struct ov_tri *t = &w->t[i];
        double ext = t->hi[0] - t->lo[0] > t->hi[1] - t->lo[1] ? t->hi[0] - t->lo[0]
                                                              : t->hi[1] - t->lo[1];
        for (t->level = 0; t->level < OVERLAP_LEVELS && ldexp(*h0, t->level) < ext; t->level++)
            ;
        *levels |= (uint64_t)1 << t->level;
    }
}

/* The cells of t's box at level L: calls back for each (<= 4). */
static int ov_cells(const struct ov_tri *t, int L, const double g[2], double h0, uint64_t *out)
{
    double c = ldexp(h0, L);
    int64_t x0 = ov_cell_of(t->lo[0], g[0], c), x1 = ov_cell_of(t->hi[0], g[0], c);
    int64_t y0 = ov_cell_of(t->lo[1], g[1], c), y1 = ov_cell_of(t->hi[1], g[1], c), x, y;
    int n = 0;
    for (x = x0; x <= x1 && x <= x0 + 1; x++)
        for (y = y0; y <= y1 && y <= y0 + 1; y++)
            out[n++] = ov_hash(L, x, y);
    return n;
}

/* Triangles i and j: one candidate pair decided. */
static void ov_test(struct ov_work *w, int i, int j)
{
    int a = w->t[i].tri, b = w->t[j].tri;
    w->r->tests++;
    if (ov_pair(&w->t[i], &w->t[j], w->tol))
        ov_note(w, a > b ? a : b, a > b ? b : a);
}

/* Pass 3, shared corners.  Faces that share a corner c overlap exactly
 * when their angles at c do (each lies in its angle at c), so the corners
 * at one position, sorted by angle, give these pairs in one sweep: a fan
 * of n faces about c costs n, not n^2 / 2.  The grid skips them. */
static void ov_corners(struct ov_work *w, int m)
{
    struct ov_wedge *v = w->wedge;
    const double two_pi = 6.283185307179586;
    int i, j, k, q;
    for (i = 0; i < 3 * m; i++) {
        const double *c = w->t[i / 3].p[i % 3], *a = w->t[i / 3].p[(i + 1) % 3];
        const double *b = w->t[i / 3].p[(i + 2) % 3];
        double s = atan2(a[1] - c[1], a[0] - c[0]), d = atan2(b[1] - c[1], b[0] - c[0]) - s;
        d += d < 0 ? two_pi : 0;
        v[i].x = c[0], v[i].y = c[1], v[i].at = i / 3, v[i].k = i % 3;
        w->t[i / 3].deg = 0;
        v[i].start = d > 0.5 * two_pi ? s + d - two_pi : s;
        v[i].span = d > 0.5 * two_pi ? two_pi - d : d;
        v[i].start += v[i].start < -0.5 * two_pi ? two_pi : 0;
    }
    qsort(v, (size_t)(3 * m), sizeof *v, ov_wedge_cmp);
    for (i = 0; i < 3 * m; i = j) {
        for (j = i + 1; j < 3 * m && v[j].x == v[i].x && v[j].y == v[i].y; j++)
            ;
        for (k = i; k < j; k++) {
            struct ov_tri *t = &w->t[v[k].at];
            if (t->deg < j - i || (t->deg == j - i && t->hub > i))
                t->hub = i, t->deg = j - i;
        }
        for (k = i; k < j; k++) /* the corners that start within k's angle */
            for (q = 1; q < j - i; q++) {
                const struct ov_wedge *l = &v[i + (k - i + q) % (j - i)];
                double d = l->start - v[k].start;
                if (d + (d < 0 ? two_pi : 0) > v[k].span + 1e-9)
                    break;
                if (l->at != v[k].at)
                    ov_test(w, v[k].at, l->at);
            }
    }
}

/* The first of the sorted cells[0..nc) at or after (h, hub). */
static int ov_lower(const struct ov_work *w, int nc, uint64_t h, int hub)
{
    int lo = 0, hi = nc;
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2;
        if (w->cell[mid].h < h || (w->cell[mid].h == h && w->cell[mid].hub < hub))
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* Triangle i against the entries of cell h, but those of i's hub: they
 * share that corner, and ov_corners decided them. */
static void ov_meet(struct ov_work *w, int i, uint64_t h, int own, int nc)
{
    int lo = ov_lower(w, nc, h, -1), j, hub = w->t[i].hub;
    for (; lo < nc && w->cell[lo].h == h; lo++) {
        j = w->cell[lo].at;
        if (w->cell[lo].hub == hub)
            lo = ov_lower(w, nc, h, hub + 1) - 1;
        else if (j != i && !(own && (j > i || w->t[j].level != w->t[i].level)))
            ov_test(w, i, j);
    }
}

/* Pass 3 on one plane: keys[0..m) (m >= 2). */
static void ov_plane(struct ov_work *w, const struct ov_key *keys, int m)
{
    double g[2], h0;
    uint64_t levels, hs[4];
    int i, k, L, nc = 0, n;
    ov_plane_setup(w, keys, m, g, &h0, &levels);
    ov_corners(w, m);
    for (i = 0; i < m; i++) {
        n = ov_cells(&w->t[i], w->t[i].level, g, h0, hs);
        for (k = 0; k < n; k++) {
            w->cell[nc].h = hs[k];
            w->cell[nc].hub = w->t[i].hub;
            w->cell[nc++].at = i;
        }
    }
    qsort(w->cell, (size_t)nc, sizeof *w->cell, ov_cell_cmp);
    for (i = 0; i < m; i++)
        for (L = w->t[i].level; L < OVERLAP_LEVELS + 1; L++) {
            if (!(levels >> L & 1))
                continue;
            n = ov_cells(&w->t[i], L, g, h0, hs);
            for (k = 0; k < n; k++)
                ov_meet(w, i, hs[k], L == w->t[i].level, nc);
        }
}

static int ov_key_cmp4(const struct ov_key *a, const struct ov_key *b)
{
    int i;
    for (i = 0; i < 4; i++)
        if (a->k[i] != b->k[i])
            return a->k[i] < b->k[i] ? -1 : 1;
    return 0;
}

/* Pass 1: every triangle keyed by its sorted positions; a run of equal
 * keys repeats its first (lowest) triangle. */
static void ov_exact(struct ov_work *w, struct ov_key *keys, int n)
{
    int i, j, run = 0;
    for (i = 0; i < n; i++)
        ov_exact_key(w->s, i, &keys[i]);
    qsort(keys, (size_t)n, sizeof *keys, ov_key_cmp);
    for (i = 1; i < n; i++) {
        for (j = 0; j < 9 && keys[i].k[j] == keys[run].k[j]; j++)
            ;
        if (j < 9) {
            run = i;
        } else {
            ov_note(w, keys[i].tri, keys[run].tri);
            w->r->exact++;
        }
    }
}

/* Which of the cells at keys[start[0..nc)] is the cell k[0..3], or -1. */
static int ov_find_cell(const struct ov_key *keys, const int *start, int nc, const double *k)
{
    int lo = 0, hi = nc;
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2, i;
        const double *x = keys[start[mid]].k;
        for (i = 0; i < 4 && x[i] == k[i]; i++)
            ;
        if (i == 4)
            return mid;
        if (x[i] < k[i])
            lo = mid + 1;
        else
            hi = mid;
    }
    return -1;
}

static int ov_root(int *up, int i)
{
    while (up[i] != i)
        i = up[i] = up[up[i]];
    return i;
}

/* Pass 2, grouping: a plane straddles a cell boundary by rounding, so
 * cells that are neighbours (+-1 in each of the four) join one group;
 * ov_pair decides whether two of its triangles are really one plane.
 * keys (sorted) get k[0] = the group, k[1..] = 0, sorted again. */
static void ov_group(struct ov_key *keys, int m, int *start, int *up)
{
    int i, c, o, nc = 0;
    for (i = 0; i < m; i++)
        if (i == 0 || ov_key_cmp4(&keys[i], &keys[start[nc - 1]]))
            start[nc++] = i;
    for (c = 0; c < nc; c++)
        up[c] = c;
    for (c = 0; c < nc; c++)
        for (o = 41; o < 81; o++) { /* the 40 neighbours after this cell */
            double k[4];
            int j, q = o, f;
            for (j = 3; j >= 0; j--, q /= 3)
                k[j] = keys[start[c]].k[j] + (q % 3 - 1);
            f = ov_find_cell(keys, start, nc, k);
            if (f >= 0)
                up[ov_root(up, f)] = ov_root(up, c);
        }
    for (c = 0; c < nc; c++) {
        double root = ov_root(up, c);
        for (i = start[c]; i < (c + 1 < nc ? start[c + 1] : m); i++) {
            memset(keys[i].k, 0, sizeof keys[i].k);
            keys[i].k[0] = root;
        }
    }
    qsort(keys, (size_t)m, sizeof *keys, ov_key_cmp);
}

/* Pass 2: the plane groups of the triangles pass 1 left; returns their
 * count, or -1 on out of memory. */
static int ov_planes(struct ov_work *w, struct ov_key *keys, int n)
{
    const struct scene *s = w->s;
    vec3 lo, hi;
    double c[3], size = 0;
    int i, m = 0, *start;
    scene_bounds(s, &lo, &hi);
    for (i = 0; i < 3; i++) {
        double a = fabs((double)v3_get(lo, i)), b = fabs((double)v3_get(hi, i));
        c[i] = 0.5 * ((double)v3_get(lo, i) + (double)v3_get(hi, i));
        size = a > size ? a : size;
        size = b > size ? b : size;
    }
    w->tol = size > 0 ? OV_TOL_D * size : OV_TOL_D;
    for (i = 0; i < n; i++)
        if (w->mark[i] < 0)
            ov_plane_key(s, i, c, w->tol, &keys[m++]);
    qsort(keys, (size_t)m, sizeof *keys, ov_key_cmp);
    start = (int *)malloc((size_t)(2 * m + 1) * sizeof *start);
    if (!start)
        return -1;
    ov_group(keys, m, start, start + m);
    free(start);
    return m;
}

int overlap_find(const struct scene *s, struct overlap_result *r, struct err *e)
{
    struct ov_work w;
    struct ov_key *keys;
    int n = s->ntris, m, i, j, big = 0, failed = 1;
    memset(r, 0, sizeof *r);
    r->first = r->partner = -1;
    if (n < 2)
        return 0;
    memset(&w, 0, sizeof w);
    w.s = s;
    w.r = r;
    keys = (struct ov_key *)malloc((size_t)n * sizeof *keys);
    w.mark = (int *)malloc((size_t)n * sizeof *w.mark);
    if (!keys || !w.mark)
        goto oom;
    for (i = 0; i < n; i++)
        w.mark[i] = -1;
    ov_exact(&w, keys, n);
    m = ov_planes(&w, keys, n);
    if (m < 0)
        goto oom;
    for (i = 0; i < m; i = j) {
        for (j = i + 1; j < m && !ov_key_cmp4(&keys[i], &keys[j]); j++)
            ;
        big = j - i > big ? j - i : big;
    }
    if (big > 1) {
        w.t = (struct ov_tri *)malloc((size_t)big * sizeof *w.t);
        w.cell = (struct ov_cell *)malloc((size_t)big * 4 * sizeof *w.cell);
        w.wedge = (struct ov_wedge *)malloc((size_t)big * 3 * sizeof *w.wedge);
        if (!w.t || !w.cell || !w.wedge)
            goto oom;
    }
    for (i = 0; i < m; i = j) {
        for (j = i + 1; j < m && !ov_key_cmp4(&keys[i], &keys[j]); j++)
            ;
        if (j - i > 1)
            ov_plane(&w, keys + i, j - i);
    }
    for (i = 0; i < n && r->first < 0; i++)
        if (w.mark[i] >= 0) {
            r->first = i;
            r->partner = w.mark[i];
        }
    failed = 0;
oom:
    free(w.t);
    free(w.wedge);
    free(w.cell);
    free(w.mark);
    free(keys);
    return failed ? err_oom(e, NULL, 0, "the overlapping-face check",
                             (size_t)n * (sizeof *keys + 4 * sizeof *w.cell + 3 * sizeof *w.wedge))
                  : 0;
}

int overlap_warn(struct scene *s, const char *file, struct err *e)
{
    struct overlap_result r;
    struct scene_origin at, with;
    char where[ERR_FILE_MAX + 32] = "";
    if (overlap_find(s, &r, e))
        return err_at(e, file, 0);
    if (r.count == 0)
        return 0;
    at = scene_tri_origin(s, r.first);
    with = scene_tri_origin(s, r.partner);
    if (with.file >= 0)
        snprintf(where, sizeof where, " (this one overlaps the face at %s:%d)",
                 scene_file_name(s, with.file), with.line);
    err_warn(&s->warnings, "repeated face", at.file >= 0 ? scene_file_name(s, at.file) : file,
             at.file >= 0 ? at.line : 0,
             "%d face%s or overlap%s an earlier face in the same plane%s; all are kept, as the "
             "file says: a ray meets both at one distance and which it sees is rounding's "
             "choice (other renderers shade such faces differently)",
             r.count, r.count == 1 ? " repeats" : "s repeat", r.count == 1 ? "s" : "", where);
    return 0;
}
