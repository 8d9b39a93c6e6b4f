/* embree_pair.c -- mcpm's BVH against Embree, both in one process
 * (build/embree_pair, `make embree-bench`; needs Debian's libembree-dev).
 *
 *   build/embree_pair [--rays N] [--pairs K] [--block B] [--quality Q]
 *                     [--robust] [--camera ex,ey,ez,tx,ty,tz,fov] MESH...
 *
 * MESH is "cornell" or "spheres" (made by mesh.c) or a .scene / .obj file
 * of triangles (an .obj needs --camera; up is +y).  For each, Embree's
 * scene (one triangle geometry, static, build quality Q = high, medium or
 * low; --robust sets RTC_SCENE_FLAG_ROBUST; a device with threads=1) and
 * mcpm's BVH (bvh_build) are built over the same triangles, the three ray sets of rays.h are made once, and
 * each set is traced with rtcIntersect1 / rtcOccluded1 and bvh_intersect
 * / bvh_occluded on one thread:
 *
 *  - one untimed pass of each (warm-up), then K pairs; a pair is one pass
 *    of each tracer over all N rays, taken in blocks of B rays, the two
 *    tracers alternating block by block and the one to go first flipping
 *    from block to block (E M, M E, E M, ...), so that neither always
 *    finds the caches warm from the other;
 *  - the builds are timed by the process's CPU time, and a block of rays
 *    by the thread's CPU time, so time slices given to
 *    other processes do not count; what runs on the other core still
 *    can (shared cache and memory), which the cpu column and the load
 *    average printed with each set help to judge;
 *  - per set it prints the median over the K pairs of the pair's speed
 *    ratio mcpm / Embree [min..max], the Mrays/s of each (N / median
 *    pass time), cpu = CPU time / wall time of the set's passes (about
 *    100% when the core was not shared), and /proc/loadavg before and
 *    after.
 *
 * Then the answers of the two are compared ray by ray (agree.c).
 * Hit/miss (for shadow rays occluded/visible) must agree; where both hit,
 * the distances agree when |t_mcpm - t_embree| <= 1e-4 t + 1e-6 D (D the
 * bounds diagonal: the absolute part is a few float ulps of the
 * coordinates, which is what two correct ray/triangle tests can differ by
 * on a short hit), and the primitives when they are equal.  Every
 * disagreement is counted, split by what explains it -- a hit closer
 * than 100 eps to the origin, which lies eps above a surface; two
 * primitives sharing a vertex, hit within rounding of their common edge;
 * and, checked again in double precision, a ray through an edge that one
 * tracer let through or a hit just outside a triangle -- and the first
 * few of each are printed with that check and mcpm's brute-force answer.
 * A hash of mcpm's answers (t bits and prim) shows whether a change to
 * the BVH changed any answer.
 *
 * Embree runs with flush-to-zero and denormals-are-zero on, as it
 * recommends; mcpm with the default floating-point mode, as in the
 * renderer (the mode is switched around each block, on x86).
 */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <embree3/rtcore.h>
#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#define EP_HAVE_CSR 1
#else
#define EP_HAVE_CSR 0
#endif

#include "agree.h"
#include "bvh.h"
#include "mesh.h"
#include "obj.h"
#include "parse.h"
#include "rays.h"

#define EP_MAX_PAIRS 101
#define EP_EXAMPLES 3

struct ep_opts {
    size_t nrays, block;
    int pairs;
    enum RTCBuildQuality quality;
    const char *quality_name;
    int have_cam, robust;
    struct scene_camera cam;
};

struct ep_embree {
    RTCDevice dev;
    RTCScene scene;
    long long bytes; /* held, as the memory monitor counts it */
};

static double ep_clock(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static bool ep_monitor(void *user, ssize_t bytes, bool post)
{
    (void)post;
    *(long long *)user += (long long)bytes;
    return true;
}

/* Embree's tree over s's triangles; *ms is the process CPU time of
 * rtcCommitScene (Embree may build on a thread of its own). */
static int ep_embree_build(const struct scene *s, const struct ep_opts *o, struct ep_embree *em, double *ms)
{
    RTCGeometry g;
    float *v;
    unsigned *ix;
    long long before;
    double t0;
    int i;
    em->bytes = 0;
    em->dev = rtcNewDevice("threads=1");
    if (!em->dev)
        return -1;
    rtcSetDeviceMemoryMonitorFunction(em->dev, ep_monitor, &em->bytes);
    em->scene = rtcNewScene(em->dev);
    rtcSetSceneBuildQuality(em->scene, o->quality);
    rtcSetSceneFlags(em->scene, o->robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
    g = rtcNewGeometry(em->dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(g, o->quality);
    v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                (size_t)s->nverts);
    ix = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                 (size_t)s->ntris);
    if (!v || !ix)
        return -1;
    for (i = 0; i < s->nverts; i++) {
        v[3 * i] = (float)s->verts[i].x;
        v[3 * i + 1] = (float)s->verts[i].y;
        v[3 * i + 2] = (float)s->verts[i].z;
    }
    for (i = 0; i < 3 * s->ntris; i++)
        ix[i] = (unsigned)s->tris[i / 3].v[i % 3];
    rtcCommitGeometry(g);
    rtcAttachGeometry(em->scene, g);
    rtcReleaseGeometry(g);
    before = em->bytes;
    t0 = ep_clock(CLOCK_PROCESS_CPUTIME_ID);
    rtcCommitScene(em->scene);
    *ms = 1e3 * (ep_clock(CLOCK_PROCESS_CPUTIME_ID) - t0);
    em->bytes -= before;
    return rtcGetDeviceError(em->dev) == RTC_ERROR_NONE ? 0 : -1;
}

static void ep_trace_embree(RTCScene sc, const struct erays_ray *rays, struct agree_ans *ans, size_t i0, size_t i1,
                            int occl)
{
    struct RTCIntersectContext ctx;
    size_t i;
    rtcInitIntersectContext(&ctx);
    for (i = i0; i < i1; i++) {
        struct RTCRayHit rh;
        const struct erays_ray *r = &rays[i];
        rh.ray.org_x = (float)r->r.o.x;
        rh.ray.org_y = (float)r->r.o.y;
        rh.ray.org_z = (float)r->r.o.z;
        rh.ray.dir_x = (float)r->r.d.x;
        rh.ray.dir_y = (float)r->r.d.y;
        rh.ray.dir_z = (float)r->r.d.z;
        rh.ray.tnear = 0;
        rh.ray.tfar = (float)r->tmax;
        rh.ray.time = 0;
        rh.ray.mask = UINT_MAX;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        if (occl) {
            rtcOccluded1(sc, &ctx, &rh.ray);
            ans[i].prim = rh.ray.tfar < 0; /* -inf when occluded */
            ans[i].t = 0;
            continue;
        }
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(sc, &ctx, &rh);
        ans[i].prim = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1 : (int)rh.hit.primID;
        ans[i].t = ans[i].prim < 0 ? -1 : (real)rh.ray.tfar;
    }
}

static void ep_trace_mcpm(const struct bvh *b, const struct erays_ray *rays, struct agree_ans *ans, size_t i0,
                          size_t i1, int occl)
{
    size_t i;
    for (i = i0; i < i1; i++) {
        struct bvh_hit h;
        if (occl) {
            ans[i].prim = bvh_occluded(b, &rays[i].r, rays[i].tmax);
            ans[i].t = 0;
        } else if (bvh_intersect(b, &rays[i].r, rays[i].tmax, &h)) {
            ans[i].t = h.t;
            ans[i].prim = h.prim;
        } else {
            ans[i].t = -1;
            ans[i].prim = -1;
        }
    }
}

/* What a pair of tracers needs: the two trees, the rays, the answers. */
struct ep_job {
    const struct bvh *b;
    RTCScene sc;
    const struct erays_ray *rays;
    struct agree_ans *ans[2]; /* [0] Embree, [1] mcpm */
    size_t at, n, block; /* the set is rays [at, at + n) */
    int occl;
};

/* Rays [i0, i1) with tracer w (0 Embree, 1 mcpm); returns CPU seconds. */
static double ep_block(const struct ep_job *j, int w, size_t i0, size_t i1)
{
    double c0 = ep_clock(CLOCK_THREAD_CPUTIME_ID);
#if EP_HAVE_CSR
    unsigned csr = _mm_getcsr();
    if (!w)
        _mm_setcsr(csr | 0x8040); /* flush-to-zero, denormals-are-zero */
#endif
    if (w)
        ep_trace_mcpm(j->b, j->rays, j->ans[1], i0, i1, j->occl);
    else
        ep_trace_embree(j->sc, j->rays, j->ans[0], i0, i1, j->occl);
#if EP_HAVE_CSR
    _mm_setcsr(csr);
#endif
    return ep_clock(CLOCK_THREAD_CPUTIME_ID) - c0;
}

/* One pair: each tracer once over all rays, block by block, the first of
 * the two flipping every block (and between pairs: `first`). */
static void ep_pair(const struct ep_job *j, int first, double cpu[2])
{
    size_t i0;
    int k = first;
    cpu[0] = cpu[1] = 0;
    for (i0 = j->at; i0 < j->at + j->n; i0 += j->block, k ^= 1) {
        size_t i1 = i0 + j->block < j->at + j->n ? i0 + j->block : j->at + j->n;
        cpu[k] += ep_block(j, k, i0, i1);
        cpu[!k] += ep_block(j, !k, i0, i1);
    }
}

static int ep_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double ep_median(double *x, int n)
{
    qsort(x, (size_t)n, sizeof *x, ep_cmp);
    return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

static void ep_loadavg(char *buf, size_t n)
{
    FILE *f = fopen("/proc/loadavg", "r");
    float a = 0;
    snprintf(buf, n, "n/a");
    if (f && fscanf(f, "%f", &a) == 1)
        snprintf(buf, n, "%.1f", (double)a);
    if (f)
        fclose(f);
}

/* Warm-up, the K pairs, and the line of figures for one ray set. */
static void ep_time_set(const struct ep_job *j, const struct ep_opts *o, const char *name)
{
    double ratio[EP_MAX_PAIRS], te[EP_MAX_PAIRS], tm[EP_MAX_PAIRS], cpu[2], w0, c0, lo, hi, share;
    char la0[16], la1[16];
    size_t i, hits = 0;
    int k;
    ep_loadavg(la0, sizeof la0);
    ep_pair(j, 0, cpu); /* warm-up */
    for (i = j->at; i < j->at + j->n; i++)
        hits += j->occl ? j->ans[1][i].prim == 1 : j->ans[1][i].prim >= 0; /* mcpm's */
    w0 = ep_clock(CLOCK_MONOTONIC);
    c0 = ep_clock(CLOCK_THREAD_CPUTIME_ID);
    for (k = 0; k < o->pairs; k++) {
        ep_pair(j, k & 1, cpu);
        te[k] = cpu[0];
        tm[k] = cpu[1];
        ratio[k] = cpu[0] / cpu[1];
    }
    share = (ep_clock(CLOCK_THREAD_CPUTIME_ID) - c0) / (ep_clock(CLOCK_MONOTONIC) - w0);
    ep_loadavg(la1, sizeof la1);
    qsort(ratio, (size_t)o->pairs, sizeof ratio[0], ep_cmp);
    lo = ratio[0];
    hi = ratio[o->pairs - 1];
    printf("  %-11s %6.2f%%  %5.3f [%5.3f..%5.3f]  %8.2f  %8.2f  %4.0f%%  %s -> %s\n", name,
           100.0 * (double)hits / (double)j->n, ep_median(ratio, o->pairs), lo, hi,
           1e-6 * (double)j->n / ep_median(te, o->pairs), 1e-6 * (double)j->n / ep_median(tm, o->pairs), 100 * share,
           la0, la1);
}


/* MESH: a built-in mesh, an .obj (with --camera) or a .scene. */
static int ep_load(const char *arg, const struct ep_opts *o, struct scene *s, struct err *e)
{
    size_t len = strlen(arg);
    int rc;
    if (!strcmp(arg, "cornell") || !strcmp(arg, "spheres"))
        rc = emesh_make(arg, s, e);
    else if (len > 4 && !strcmp(arg + len - 4, ".obj"))
        rc = obj_load(arg, s, e);
    else
        rc = parse_scene_file(arg, s, e);
    if (rc < 0)
        return -1;
    if (o->have_cam) {
        s->camera = o->cam;
        s->has_camera = 1;
    }
    if (!s->has_camera)
        return err_set(e, arg, 0, "no camera: give one with --camera ex,ey,ez,tx,ty,tz,fov");
    if (s->nspheres)
        return err_set(e, arg, 0, "%d analytic spheres: this comparison takes triangles only", s->nspheres);
    if (s->ntris < 1)
        return err_set(e, arg, 0, "no triangles");
    return 0;
}

/* Embree's and mcpm's trees over s, and the line saying what they cost. */
static int ep_build(const struct scene *s, const struct ep_opts *o, struct ep_embree *em, struct bvh **b,
                    struct err *e)
{
    double ms_e, ms_m, t0;
    if (ep_embree_build(s, o, em, &ms_e) < 0)
        return err_set(e, NULL, 0, "Embree failed to build its scene (error %d)", (int)rtcGetDeviceError(em->dev));
    t0 = ep_clock(CLOCK_PROCESS_CPUTIME_ID);
    if (bvh_build(s, b, e) < 0)
        return -1;
    ms_m = 1e3 * (ep_clock(CLOCK_PROCESS_CPUTIME_ID) - t0);
    printf("  Embree %d.%d.%d, build quality %s, static scene%s, device threads=1\n",
           (int)rtcGetDeviceProperty(em->dev, RTC_DEVICE_PROPERTY_VERSION_MAJOR),
           (int)rtcGetDeviceProperty(em->dev, RTC_DEVICE_PROPERTY_VERSION_MINOR),
           (int)rtcGetDeviceProperty(em->dev, RTC_DEVICE_PROPERTY_VERSION_PATCH), o->quality_name,
           o->robust ? ", robust" : "");
    printf("  build, 1 thread, CPU time: Embree %.1f ms (rtcCommitScene; %.1f MiB), mcpm %.1f ms (bvh_build; %.1f MiB, "
           "%d nodes, depth %d)\n",
           ms_e, (double)em->bytes / 1048576.0, ms_m, (double)bvh_memory_bytes(*b) / 1048576.0, bvh_node_count(*b),
           bvh_depth(*b));
    return 0;
}

/* Make, time and then compare the three ray sets over the built trees;
 * rays and answers hold 3 N entries (a set's comparison is printed after
 * the table of all three timings). */
static int ep_sets(const struct scene *s, const struct ep_opts *o, const struct ep_job *tmpl,
                   struct erays_ray *rays)
{
    double kept[ERAYS_NSETS];
    int set;
    printf("  %-11s %7s  %-19s  %8s  %8s  %5s  %s\n", "ray set", "hit", "mcpm/Embree", "Embree", "mcpm", "cpu",
           "load");
    printf("  %-11s %7s  %-19s  %8s  %8s\n", "", "", "median [min..max]", "Mrays/s", "Mrays/s");
    for (set = 0; set < ERAYS_NSETS; set++) {
        struct ep_job j = *tmpl;
        size_t at = (size_t)set * o->nrays;
        kept[set] = erays_make(set, s, rays + at, o->nrays);
        if (kept[set] < 0) {
            printf("embree_pair: no surface to draw ray origins from, or no two points of it face each other\n");
            return -1;
        }
        j.occl = set == ERAYS_SHADOW;
        j.at = at;
        ep_time_set(&j, o, erays_name[set]);
        fflush(stdout);
    }
    printf("  shadow pairs kept by the facing test: %.1f%%\n", 100 * kept[ERAYS_SHADOW]);
    printf("  answers, mcpm vs Embree (distance tolerance 1e-4 t + 1e-6 x bounds diagonal; eps = %.3g):\n",
           (double)erays_eps(s));
    for (set = 0; set < ERAYS_NSETS; set++) {
        size_t at = (size_t)set * o->nrays;
        printf("  %s (mcpm answer hash %016llx):\n", erays_name[set], agree_hash(tmpl->ans[1] + at, o->nrays));
        agree_report(s, tmpl->b, tmpl->rays + at, tmpl->ans[1] + at, tmpl->ans[0] + at, o->nrays,
                     set == ERAYS_SHADOW);
    }
    return 0;
}

/* One MESH: load, build both trees, time and compare. */
static int ep_mesh(const char *arg, const struct ep_opts *o)
{
    struct scene s;
    struct err e;
    struct ep_embree em = {NULL, NULL, 0};
    struct bvh *b = NULL;
    struct ep_job j;
    struct erays_ray *rays = NULL;
    int rc = -1;
    scene_init(&s);
    err_clear(&e);
    memset(&j, 0, sizeof j);
    if (ep_load(arg, o, &s, &e) < 0)
        goto out;
    printf("embree_pair: %s, %d triangles, %d vertices\n", arg, s.ntris, s.nverts);
    if (ep_build(&s, o, &em, &b, &e) < 0)
        goto out;
    rays = malloc(sizeof *rays * ERAYS_NSETS * o->nrays);
    j.ans[0] = malloc(sizeof(struct agree_ans) * ERAYS_NSETS * o->nrays);
    j.ans[1] = malloc(sizeof(struct agree_ans) * ERAYS_NSETS * o->nrays);
    if (!rays || !j.ans[0] || !j.ans[1]) {
        err_oom(&e, NULL, 0, "rays and answers", sizeof *rays * ERAYS_NSETS * o->nrays);
        goto out;
    }
    printf("  %lu rays per set; after a warm-up, %d pairs of passes in blocks of %lu rays, alternating\n"
           "  tracer every block; times are the thread's CPU time\n",
           (unsigned long)o->nrays, o->pairs, (unsigned long)o->block);
    j.b = b;
    j.sc = em.scene;
    j.rays = rays;
    j.n = o->nrays;
    j.block = o->block;
    rc = ep_sets(&s, o, &j, rays);
out:
    if (e.msg[0]) {
        char msg[ERR_FILE_MAX + ERR_MSG_MAX + 32];
        err_format(&e, msg, sizeof msg);
        fprintf(stderr, "embree_pair: %s\n", msg);
    }
    free(rays);
    free(j.ans[0]);
    free(j.ans[1]);
    bvh_free(b);
    if (em.scene)
        rtcReleaseScene(em.scene);
    if (em.dev)
        rtcReleaseDevice(em.dev);
    scene_free(&s);
    return rc;
}

static int ep_camera(const char *spec, struct scene_camera *c)
{
    double v[7];
    if (sscanf(spec, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6]) != 7 ||
        !(v[6] > 0 && v[6] < 180))
        return -1;
    c->eye = v3((real)v[0], (real)v[1], (real)v[2]);
    c->look = v3((real)v[3], (real)v[4], (real)v[5]);
    c->up = v3(0, 1, 0);
    c->fov_deg = (real)v[6];
    return 0;
}

static int ep_usage(void)
{
    fprintf(stderr, "usage: embree_pair [--rays N] [--pairs K] [--block B] [--quality high|medium|low] [--robust]\n"
                    "                   [--camera ex,ey,ez,tx,ty,tz,fov] cornell|spheres|FILE.scene|FILE.obj...\n");
    return 2;
}

/* The options; returns the index of the first MESH, or -1. */
static int ep_opts_parse(int argc, char **argv, struct ep_opts *o)
{
    int i;
    o->nrays = 1048576;
    o->block = 262144;
    o->pairs = 7;
    o->quality = RTC_BUILD_QUALITY_HIGH;
    o->quality_name = "high";
    o->have_cam = o->robust = 0;
    for (i = 1; i < argc && argv[i][0] == '-'; i += 2) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        long x = v ? strtol(v, NULL, 10) : 0;
        if (!strcmp(a, "--robust")) {
            o->robust = 1;
            i--; /* takes no value */
            continue;
        }
        if (!v)
            return -1;
        if (!strcmp(a, "--rays") && x >= 1 && x <= 100000000)
            o->nrays = (size_t)x;
        else if (!strcmp(a, "--block") && x >= 1)
            o->block = (size_t)x;
        else if (!strcmp(a, "--pairs") && x >= 1 && x <= EP_MAX_PAIRS)
            o->pairs = (int)x;
        else if (!strcmp(a, "--camera") && ep_camera(v, &o->cam) == 0)
            o->have_cam = 1;
        else if (!strcmp(a, "--quality") && (!strcmp(v, "high") || !strcmp(v, "medium") || !strcmp(v, "low"))) {
            o->quality_name = v;
            o->quality = v[0] == 'h' ? RTC_BUILD_QUALITY_HIGH
                         : v[0] == 'm' ? RTC_BUILD_QUALITY_MEDIUM : RTC_BUILD_QUALITY_LOW;
        } else
            return -1;
    }
    return i < argc ? i : -1;
}

int main(int argc, char **argv)
{
    struct ep_opts o;
    int i = ep_opts_parse(argc, argv, &o), rc = 0;
    if (i < 0)
        return ep_usage();
    for (; i < argc; i++)
        if (ep_mesh(argv[i], &o) < 0)
            rc = 1;
    return rc;
}
