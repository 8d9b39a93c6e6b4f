/* agree.c -- ray-by-ray comparison of two tracers (see agree.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "agree.h"

#define AGREE_EXAMPLES 3
#define AGREE_REL 1e-4   /* relative part of the distance tolerance */
#define AGREE_ABS 1e-6   /* absolute part, times the bounds diagonal */
#define AGREE_NEAR 100   /* "near the origin": t below this many eps */
/* "At an edge": a smallest barycentric within this of 0.  Float vertex
 * coordinates place an edge to about ulp(|v|) / (edge length): 1e-5 for
 * the spheres mesh's 5 cm edges 9 units from the origin. */
#define AGREE_EDGE 1e-4

/* One kind of answer pair: how many, and the first few rays. */
struct agree_kind {
    const char *what;
    size_t n, ex[AGREE_EXAMPLES];
};

enum {
    K_BOTH_MISS, K_BOTH_HIT, K_SAME_PRIM, K_T_AGREE,
    K_M_ONLY_NEAR, K_M_ONLY, K_E_ONLY_NEAR, K_E_ONLY,
    K_PRIM_NEIGHBOUR, K_PRIM_OTHER, K_T_NEAR, K_T_OTHER, K_NKINDS
};

static void agree_add(struct agree_kind *k, size_t i)
{
    if (k->n < AGREE_EXAMPLES)
        k->ex[k->n] = i;
    k->n++;
}

enum { V_EMBREE_LEAK, V_MCPM_LEAK, V_EMBREE_OUTSIDE, V_MCPM_OUTSIDE, V_OTHER, V_N };

static void agree_cross(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double agree_dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Triangles a and b share a vertex (by index or by position). */
static int agree_neighbours(const struct scene *s, int a, int b)
{
    int i, j;
    if (a < 0 || b < 0 || a >= s->ntris || b >= s->ntris)
        return 0;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            vec3 p = s->verts[s->tris[a].v[i]], q = s->verts[s->tris[b].v[j]];
            if (p.x == q.x && p.y == q.y && p.z == q.z)
                return 1;
        }
    return 0;
}

/* The ray against triangle `prim` in double precision (Moeller-Trumbore):
 * returns t (or -1 if prim is not a triangle), and in *bary the smallest
 * of the three barycentrics: negative outside, near 0 along an edge. */
static double agree_exact(const struct scene *s, const struct ray *r, int prim, double *bary)
{
    const int *v;
    double p0[3], e1[3] = {0, 0, 0}, e2[3] = {0, 0, 0}, d[3] = {0, 0, 0}, pv[3], tv[3] = {0, 0, 0}, qv[3];
    double det, u, w;
    int k;
    *bary = -1;
    if (prim < 0 || prim >= s->ntris)
        return -1;
    v = s->tris[prim].v;
    for (k = 0; k < 3; k++) {
        p0[k] = (double)v3_get(s->verts[v[0]], k);
        e1[k] = (double)v3_get(s->verts[v[1]], k) - p0[k];
        e2[k] = (double)v3_get(s->verts[v[2]], k) - p0[k];
        d[k] = (double)v3_get(r->d, k);
        tv[k] = (double)v3_get(r->o, k) - p0[k];
    }
    agree_cross(d, e2, pv);
    det = agree_dot(e1, pv);
    if (det == 0)
        return -1;
    agree_cross(tv, e1, qv);
    u = agree_dot(tv, pv) / det;
    w = agree_dot(d, qv) / det;
    *bary = fmin(fmin(u, w), 1 - u - w);
    return agree_dot(e2, qv) / det;
}

/* Which tracer's answer holds where they differ.  If double precision
 * confirms the nearer of the two hits, the other tracer went past that
 * triangle: through an edge if the hit lies within AGREE_EDGE
 * (barycentric) of one.  If it does not, the nearer hit lies outside its
 * triangle, "just outside" if by less than AGREE_EDGE. */
static int agree_verdict(const struct scene *s, const struct ray *r, const struct agree_ans *m,
                         const struct agree_ans *e)
{
    double bm, be, tm = agree_exact(s, r, m->prim, &bm), te = agree_exact(s, r, e->prim, &be);
    int mcpm_nearer = m->prim >= 0 && (e->prim < 0 || m->t < e->t);
    double b = mcpm_nearer ? bm : be, t = mcpm_nearer ? tm : te;
    if (b >= -1e-9 && t > 0)
        return b < AGREE_EDGE ? (mcpm_nearer ? V_EMBREE_LEAK : V_MCPM_LEAK) : V_OTHER;
    if (b > -AGREE_EDGE)
        return mcpm_nearer ? V_MCPM_OUTSIDE : V_EMBREE_OUTSIDE;
    return V_OTHER;
}

/* The nearest triangle the segment r, t in (0, tmax], meets in double
 * precision, counting those it misses by under AGREE_EDGE too;
 * returns its id (-1 if none) with its t and smallest barycentric. */
static int agree_blocker(const struct scene *s, const struct ray *r, real tmax, double *t, double *bary)
{
    int prim, best = -1;
    *t = (double)tmax;
    for (prim = 0; prim < s->ntris; prim++) {
        double b, x = agree_exact(s, r, prim, &b);
        if (x > 0 && x <= *t && b > -AGREE_EDGE) {
            best = prim;
            *t = x;
            *bary = b;
        }
    }
    return best;
}

/* What the comparison of one closest-hit set reads. */
struct agree_ctx {
    const struct scene *s;
    const struct bvh *b;
    const struct erays_ray *rays;
    const struct agree_ans *m, *e;
    size_t n;
    double eps, diag;
    size_t verdict[V_N]; /* over the rays whose answers differ beyond rounding */
};

/* Sort the answer pair of ray i into kinds (a pair that both hit falls in
 * two: distance and primitive). */
static void agree_hit(struct agree_kind *k, struct agree_ctx *c, size_t i)
{
    const struct agree_ans *m = &c->m[i], *e = &c->e[i];
    int hm = m->prim >= 0, he = e->prim >= 0, kind;
    double near = AGREE_NEAR * c->eps, tm = (double)m->t, te = (double)e->t;
    if (!hm && !he) {
        agree_add(&k[K_BOTH_MISS], i);
        return;
    }
    if (hm != he) {
        kind = hm ? (tm < near ? K_M_ONLY_NEAR : K_M_ONLY) : (te < near ? K_E_ONLY_NEAR : K_E_ONLY);
        agree_add(&k[kind], i);
        if (kind == K_M_ONLY || kind == K_E_ONLY)
            c->verdict[agree_verdict(c->s, &c->rays[i].r, m, e)]++;
        return;
    }
    agree_add(&k[K_BOTH_HIT], i);
    if (fabs(tm - te) <= AGREE_REL * fmax(tm, te) + AGREE_ABS * c->diag) {
        agree_add(&k[K_T_AGREE], i);
    } else {
        agree_add(&k[fmin(tm, te) < near ? K_T_NEAR : K_T_OTHER], i);
        if (fmin(tm, te) >= near)
            c->verdict[agree_verdict(c->s, &c->rays[i].r, m, e)]++;
    }
    if (m->prim == e->prim)
        agree_add(&k[K_SAME_PRIM], i);
    else
        agree_add(&k[agree_neighbours(c->s, m->prim, e->prim) ? K_PRIM_NEIGHBOUR : K_PRIM_OTHER], i);
}

/* The count of kind k; for a disagreement, its first rays, each with both
 * triangles checked in double precision and mcpm's brute-force answer. */
static void agree_print(const struct agree_kind *k, int examples, const struct agree_ctx *c)
{
    size_t j;
    printf("    %-58s %9lu  %7.4f%%\n", k->what, (unsigned long)k->n, 100.0 * (double)k->n / (double)c->n);
    for (j = 0; examples && j < k->n && j < AGREE_EXAMPLES; j++) {
        size_t i = k->ex[j];
        const struct ray *r = &c->rays[i].r;
        struct bvh_hit h;
        double bm, be, xm = agree_exact(c->s, r, c->m[i].prim, &bm), xe = agree_exact(c->s, r, c->e[i].prim, &be);
        int hb = bvh_intersect_brute(c->b, r, c->rays[i].tmax, &h);
        printf("      e.g. ray %lu: mcpm t %.9g prim %d, Embree t %.9g prim %d\n", (unsigned long)i,
               (double)c->m[i].t, c->m[i].prim, (double)c->e[i].t, c->e[i].prim);
        printf("        double: mcpm's triangle t %.9g min barycentric %.2g, Embree's t %.9g min barycentric "
               "%.2g; mcpm brute force prim %d\n",
               xm, bm, xe, be, hb ? h.prim : -1);
    }
}

static size_t agree_closest(const struct scene *s, const struct bvh *b, const struct erays_ray *rays,
                            const struct agree_ans *m, const struct agree_ans *e, size_t n)
{
    static const char *const what[K_NKINDS] = {
        "both miss", "both hit", "  same primitive", "  distance within tolerance",
        "mcpm hits, Embree misses: t < 100 eps (leaving a surface)", "mcpm hits, Embree misses: other",
        "Embree hits, mcpm misses: t < 100 eps (leaving a surface)", "Embree hits, mcpm misses: other",
        "  other primitive, sharing a vertex (a common edge)", "  other primitive, not a neighbour",
        "  distance differs, t < 100 eps (leaving a surface)", "  distance differs, other"};
    struct agree_kind k[K_NKINDS];
    struct agree_ctx c;
    vec3 lo, hi;
    size_t i;
    int j;
    memset(&c, 0, sizeof c);
    c.s = s, c.b = b, c.rays = rays, c.m = m, c.e = e, c.n = n;
    c.eps = (double)erays_eps(s);
    scene_bounds(s, &lo, &hi);
    c.diag = (double)v3_len(v3_sub(hi, lo));
    memset(k, 0, sizeof k);
    for (j = 0; j < K_NKINDS; j++)
        k[j].what = what[j];
    for (i = 0; i < n; i++)
        agree_hit(k, &c, i);
    printf("    hit/miss agree on %lu of %lu rays\n", (unsigned long)(k[K_BOTH_MISS].n + k[K_BOTH_HIT].n),
           (unsigned long)n);
    for (j = 0; j < K_NKINDS; j++)
        if (k[j].n || j <= K_T_AGREE)
            agree_print(&k[j], j > K_T_AGREE, &c);
    printf("    differing beyond rounding, not at the origin: %lu; checked in double, the nearer hit lies\n"
           "      inside its triangle, within 1e-4 (barycentric) of an edge that Embree let through: %lu,\n"
           "      that mcpm let through: %lu; just outside its triangle (by < 1e-4), hit by Embree: %lu,\n"
           "      by mcpm: %lu; other: %lu\n",
           (unsigned long)(c.verdict[0] + c.verdict[1] + c.verdict[2] + c.verdict[3] + c.verdict[4]),
           (unsigned long)c.verdict[V_EMBREE_LEAK], (unsigned long)c.verdict[V_MCPM_LEAK],
           (unsigned long)c.verdict[V_EMBREE_OUTSIDE], (unsigned long)c.verdict[V_MCPM_OUTSIDE],
           (unsigned long)c.verdict[V_OTHER]);
    return k[K_M_ONLY_NEAR].n + k[K_M_ONLY].n + k[K_E_ONLY_NEAR].n + k[K_E_ONLY].n;
}

/* Shadow rays: occluded/visible; a disagreement is "near an end" when
 * mcpm's closest hit along the whole line lies within 100 eps of the
 * segment's start or end. */
static size_t agree_shadow(const struct scene *s, const struct bvh *b, const struct erays_ray *rays,
                           const struct agree_ans *m, const struct agree_ans *e, size_t n)
{
    size_t i, same = 0, bad[2] = {0, 0}, near[2] = {0, 0}, shown = 0;
    double eps = (double)erays_eps(s);
    for (i = 0; i < n; i++) {
        struct bvh_hit h;
        double t = -1, tb = 0, bb = -1;
        int w = m[i].prim != 0, blk;
        if (m[i].prim == e[i].prim) {
            same++;
            continue;
        }
        if (bvh_intersect(b, &rays[i].r, (real)INFINITY, &h))
            t = (double)h.t;
        blk = agree_blocker(s, &rays[i].r, rays[i].tmax, &tb, &bb);
        bad[w]++;
        near[w] += blk >= 0 && (tb < AGREE_NEAR * eps || (double)rays[i].tmax - tb < AGREE_NEAR * eps);
        if (shown++ < AGREE_EXAMPLES)
            printf("      e.g. ray %lu: length %.9g, occluded for %s only; mcpm's first hit on the line at t %.9g;\n"
                   "        double: nearest triangle on the segment %d at t %.9g, min barycentric %.2g\n",
                   (unsigned long)i, (double)rays[i].tmax, w ? "mcpm" : "Embree", t, blk, tb, bb);
    }
    printf("    occluded/visible agree on %lu of %lu rays\n", (unsigned long)same, (unsigned long)n);
    printf("    occluded for mcpm only: %lu, for Embree only: %lu; of these, the nearest triangle on the segment\n"
           "      (double precision) lies within 100 eps of an end: %lu and %lu\n",
           (unsigned long)bad[1], (unsigned long)bad[0], (unsigned long)near[1], (unsigned long)near[0]);
    return bad[0] + bad[1];
}

size_t agree_report(const struct scene *s, const struct bvh *b, const struct erays_ray *rays,
                    const struct agree_ans *m, const struct agree_ans *e, size_t n, int occl)
{
    return occl ? agree_shadow(s, b, rays, m, e, n) : agree_closest(s, b, rays, m, e, n);
}

unsigned long long agree_hash(const struct agree_ans *a, size_t n)
{
    unsigned long long h = 14695981039346656037ULL;
    size_t i, j;
    for (i = 0; i < n; i++) {
        unsigned char buf[sizeof(real) + sizeof(int)];
        memcpy(buf, &a[i].t, sizeof(real));
        memcpy(buf + sizeof(real), &a[i].prim, sizeof(int));
        for (j = 0; j < sizeof buf; j++)
            h = (h ^ buf[j]) * 1099511628211ULL;
    }
    return h;
}
