/* raybench.c -- ray throughput of mcpm's BVH (build/raybench).
 *
 *   build/raybench [--threads N] [--reps K] [--rays N] [--min-cpu P]
 *                  [--camera SPEC] [--replay DIR] SCENE_OR_OBJ...
 *
 * For each .scene (parse_scene_file) or .obj (obj_load) file: build the
 * BVH (median build time of up to 3 builds, memory), generate the three ray
 * sets of rays_bench, the Embree 3.13.5 harness outside the repository
 * (docs/performance.md) -- primary (pinhole 512x512,
 * 8x8 tiles in scanline order, one jittered sample per pixel per frame),
 * incoherent (area-proportional surface point, cosine direction, origin
 * offset by eps along the normal), shadow (facing pairs of surface points)
 * with eps = 1e-5 x the bounds diagonal -- and time bvh_intersect /
 * bvh_occluded on them with 1 and with N threads: one untimed warm-up,
 * then the median of K passes, wall time around the whole pass (thread
 * creation included).  Threads take interleaved chunks of 64 rays (one 8x8
 * tile), exactly as rays_bench does, and the two answers are checked equal.
 *
 * The camera is the scene's, or for an .obj one framing the bounds; --camera
 * ex,ey,ez,tx,ty,tz,fov (up +y) overrides it, so the rays_bench meshes can
 * be traced with rays_bench's cameras:
 *   cornell: --camera 2.775,2.775,-7.5,2.775,2.775,0,39.3
 *   spheres: --camera 0,11,17,0,0,0.5,55
 * --replay DIR traces the exact rays of `rays_bench --dump-rays DIR`
 * (DIR/NAME_SET.rays, NAME = file name without extension) instead, and
 * compares every answer with Embree's (DIR/NAME_SET.hits).
 *
 * Output: one table per file; "cpu" is process CPU time / (wall x threads),
 * about 100% when the cores were not shared with other jobs.  --min-cpu P
 * counts a pass only if its cpu share is at least P% (at most 10 K passes
 * are tried; "kept" = counted / run), for machines shared with other jobs.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bvh.h"
#include "obj.h"
#include "parse.h"
#include "rng.h"
#include "raybench/rays.h"
#if MCPM_HAVE_THREADS
#include <pthread.h>
#endif

#define RB_CHUNK 64
#define RB_MAX_THREADS 64
#define RB_MAX_REPS 101

struct rb_opts {
    int threads, reps, have_cam;
    double min_cpu; /* fraction, 0 = every pass counts */
    size_t nrays;
    struct scene_camera cam; /* --camera */
    const char *replay;
};

struct rb_job {
    const struct bvh *b;
    const struct rb_ray *rays;
    struct rb_res *res;
    size_t n;
    int occl, tid, nth;
};

static double rb_clock(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void *rb_trace(void *arg)
{
    const struct rb_job *j = arg;
    size_t c, i;
    for (c = (size_t)j->tid * RB_CHUNK; c < j->n; c += (size_t)j->nth * RB_CHUNK) {
        size_t end = c + RB_CHUNK < j->n ? c + RB_CHUNK : j->n;
        for (i = c; i < end; i++) {
            const struct rb_ray *r = &j->rays[i];
            struct bvh_hit h;
            if (j->occl) {
                j->res[i].prim = bvh_occluded(j->b, &r->r, r->tmax);
                j->res[i].t = (real)j->res[i].prim;
            } else if (bvh_intersect(j->b, &r->r, r->tmax, &h)) {
                j->res[i].t = h.t;
                j->res[i].prim = h.prim;
            } else {
                j->res[i].t = -1;
                j->res[i].prim = -1;
            }
        }
    }
    return NULL;
}

/* One pass over all rays with nth threads; returns wall seconds and the
 * CPU share in *cpu. */
static double rb_pass(struct rb_job *tmpl, int nth, double *cpu)
{
    struct rb_job jobs[RB_MAX_THREADS];
    double w0 = rb_clock(CLOCK_MONOTONIC), c0 = rb_clock(CLOCK_PROCESS_CPUTIME_ID), w;
    int k;
#if MCPM_HAVE_THREADS
    pthread_t th[RB_MAX_THREADS];
    int started[RB_MAX_THREADS];
#endif
    for (k = 0; k < nth; k++) {
        jobs[k] = *tmpl;
        jobs[k].tid = k;
        jobs[k].nth = nth;
    }
#if MCPM_HAVE_THREADS
    for (k = 1; k < nth; k++)
        started[k] = pthread_create(&th[k], NULL, rb_trace, &jobs[k]) == 0;
    rb_trace(&jobs[0]);
    for (k = 1; k < nth; k++) {
        if (started[k])
            pthread_join(th[k], NULL);
        else
            rb_trace(&jobs[k]); /* could not start: do its share here */
    }
#else
    for (k = 0; k < nth; k++)
        rb_trace(&jobs[k]);
#endif
    w = rb_clock(CLOCK_MONOTONIC) - w0;
    *cpu = (rb_clock(CLOCK_PROCESS_CPUTIME_ID) - c0) / (w * (double)nth);
    return w;
}

static int rb_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

struct rb_stat {
    double med, lo, hi, cpu; /* Mrays/s median [lo..hi]; median CPU share */
    int kept, run;           /* passes that counted / passes run */
};

/* Median of `reps` passes that got at least min_cpu of their cores (on a
 * shared machine a disturbed pass is dropped), trying at most 10 x reps. */
static struct rb_stat rb_measure(struct rb_job *tmpl, int nth, int reps, double min_cpu)
{
    double mr[RB_MAX_REPS], cpu[RB_MAX_REPS], c, w;
    struct rb_stat st;
    int k = 0;
    rb_pass(tmpl, nth, &c); /* warm-up */
    for (st.run = 0; k < reps && st.run < 10 * reps; st.run++) {
        w = rb_pass(tmpl, nth, &c);
        if (c >= min_cpu) {
            mr[k] = (double)tmpl->n / w * 1e-6;
            cpu[k++] = c;
        }
    }
    st.kept = k;
    st.med = st.lo = st.hi = st.cpu = 0;
    if (!k)
        return st;
    qsort(mr, (size_t)k, sizeof mr[0], rb_cmp_double);
    qsort(cpu, (size_t)k, sizeof cpu[0], rb_cmp_double);
    st.med = mr[k / 2];
    st.lo = mr[0];
    st.hi = mr[k - 1];
    st.cpu = cpu[k / 2];
    return st;
}

/* ---- driver ---- */

static int rb_load(const char *path, struct scene *s, struct err *e)
{
    size_t n = strlen(path);
    scene_init(s);
    if (n > 4 && strcmp(path + n - 4, ".obj") == 0)
        return obj_load(path, s, e);
    return parse_scene_file(path, s, e);
}

/* The camera: --camera, the scene's, or one framing the bounds from -z. */
static void rb_camera(const struct scene *s, const struct rb_opts *o, struct scene_camera *cam)
{
    vec3 lo, hi;
    if (o->have_cam || s->has_camera) {
        *cam = o->have_cam ? o->cam : s->camera;
        return;
    }
    scene_bounds(s, &lo, &hi);
    cam->look = v3_scale(v3_add(lo, hi), R(0.5));
    cam->eye = v3_madd(cam->look, v3(0, 0, -1), R(1.1) * v3_len(v3_sub(hi, lo)));
    cam->up = v3(0, 1, 0);
    cam->fov_deg = 40;
}

static const char *rb_basename(const char *path, char *buf, size_t n)
{
    const char *b = strrchr(path, '/');
    char *dot;
    snprintf(buf, n, "%s", b ? b + 1 : path);
    dot = strrchr(buf, '.');
    if (dot)
        *dot = '\0';
    return buf;
}

/* Fill one ray set (generated or replayed); 0 on success. */
static int rb_make_set(int set, struct rb_ray *rays, const struct rb_opts *o, const struct scene *s,
                       const struct rb_sampler *sm, const char *name, double *accept)
{
    struct scene_camera cam;
    vec3 lo, hi;
    real eps;
    if (o->replay)
        return rb_replay_rays(rays, o->nrays, o->replay, name, set);
    scene_bounds(s, &lo, &hi);
    eps = R(1e-5) * v3_len(v3_sub(hi, lo));
    if (set == RB_PRIMARY) {
        rb_camera(s, o, &cam);
        rb_gen_primary(rays, o->nrays, &cam);
    } else if (set == RB_INCOHERENT) {
        rb_gen_incoherent(rays, o->nrays, sm, eps);
    } else if ((*accept = rb_gen_shadow(rays, o->nrays, sm, eps)) <= 0) {
        return -1;
    }
    return 0;
}

static double rb_build_ms(const struct scene *s, struct bvh **b, struct err *e, int reps)
{
    double ms[3];
    int k;
    reps = reps < 3 ? reps : 3;
    for (k = 0; k < reps; k++) {
        double t0 = rb_clock(CLOCK_MONOTONIC);
        if (*b)
            bvh_free(*b);
        if (bvh_build(s, b, e))
            return -1;
        ms[k] = (rb_clock(CLOCK_MONOTONIC) - t0) * 1e3;
    }
    qsort(ms, (size_t)reps, sizeof ms[0], rb_cmp_double);
    return ms[reps / 2];
}

static void rb_print_set(int set, const struct rb_res *res, size_t n, struct rb_stat s1, struct rb_stat sn,
                         int nth, int same)
{
    size_t i, hits = 0;
    double tsum = 0;
    for (i = 0; i < n; i++) {
        if (set == RB_SHADOW ? res[i].prim == 1 : res[i].prim >= 0) {
            hits++;
            tsum += set == RB_SHADOW ? 0 : (double)res[i].t;
        }
    }
    printf("  %-10s %7.2f%% %8.4f  %6.2f [%5.2f..%5.2f] %4.0f%% %2d/%-2d", rb_set_name[set],
           100.0 * (double)hits / (double)n, hits && set != RB_SHADOW ? tsum / (double)hits : 0.0, s1.med,
           s1.lo, s1.hi, 100 * s1.cpu, s1.kept, s1.run);
    if (nth > 1)
        printf("  %6.2f [%5.2f..%5.2f] %4.0f%% %2d/%-2d %5.2fx%s", sn.med, sn.lo, sn.hi, 100 * sn.cpu,
               sn.kept, sn.run, s1.med > 0 ? sn.med / s1.med : 0.0, same ? "" : "  MISMATCH 1T vs NT");
    printf("\n");
}

/* The 1-thread and N-thread answers are identical (no memcmp: padding). */
static int rb_same(const struct rb_res *a, const struct rb_res *b, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (a[i].prim != b[i].prim || a[i].t != b[i].t)
            return 0;
    return 1;
}

/* Trace all three sets of one loaded scene and print its table. */
static int rb_run_sets(const struct bvh *b, const struct scene *s, const struct rb_opts *o, const char *name)
{
    struct rb_ray *rays = malloc(o->nrays * sizeof *rays);
    struct rb_res *r1 = malloc(o->nrays * sizeof *r1), *rn = malloc(o->nrays * sizeof *rn);
    struct rb_sampler sm;
    double accept = 0;
    int set, rc = 0;
    sm.cdf = NULL;
    if (!rays || !r1 || !rn || (!o->replay && rb_sampler_init(&sm, s))) {
        fprintf(stderr, "raybench: %s: out of memory or no surface to sample\n", name);
        rc = -1;
    }
    if (!rc)
        printf("  %-10s %8s %8s  %-34s%s\n", "ray set", "hit", "mean t", "1 thread Mrays/s      cpu  kept",
               o->threads > 1 ? "N threads Mrays/s     cpu  kept   NT/1T" : "");
    for (set = 0; set < RB_NSETS && !rc; set++) {
        struct rb_job j;
        struct rb_stat s1, sn;
        if (rb_make_set(set, rays, o, s, &sm, name, &accept)) {
            fprintf(stderr, "raybench: %s: cannot make the %s rays%s\n", name, rb_set_name[set],
                    o->replay ? " (missing/short dump file?)" : "");
            rc = -1;
            break;
        }
        j.b = b;
        j.rays = rays;
        j.n = o->nrays;
        j.occl = set == RB_SHADOW;
        j.res = r1;
        s1 = rb_measure(&j, 1, o->reps, o->min_cpu);
        sn = s1;
        if (o->threads > 1) {
            j.res = rn;
            sn = rb_measure(&j, o->threads, o->reps, o->min_cpu);
        }
        rb_print_set(set, r1, o->nrays, s1, sn, o->threads, o->threads < 2 || rb_same(r1, rn, o->nrays));
        if (o->replay)
            rb_replay_check(r1, o->nrays, o->replay, name, set);
    }
    if (!rc && !o->replay)
        printf("  shadow pairs accepted by the facing test: %.1f%%\n", 100 * accept);
    free(sm.cdf);
    free(rays);
    free(r1);
    free(rn);
    return rc;
}

static int rb_file(const char *path, const struct rb_opts *o)
{
    struct scene s;
    struct bvh *b = NULL;
    struct err e;
    char name[256], msg[1200];
    double ms;
    int rc;
    err_clear(&e);
    if (rb_load(path, &s, &e)) {
        err_format(&e, msg, sizeof msg);
        fprintf(stderr, "raybench: %s\n", msg);
        scene_free(&s);
        return -1;
    }
    rb_basename(path, name, sizeof name);
    ms = rb_build_ms(&s, &b, &e, o->reps);
    if (ms < 0) {
        fprintf(stderr, "raybench: %s: %s\n", path, e.msg);
        scene_free(&s);
        return -1;
    }
    printf("raybench: %s: %d triangles, %d spheres; real = %s; %lu rays per set, %d timed passes\n", path,
           s.ntris, s.nspheres, REAL_NAME, (unsigned long)o->nrays, o->reps);
    printf("  BVH build %.1f ms (1 thread, median of %d), %d nodes, depth %d, %.2f MiB\n", ms,
           o->reps < 3 ? o->reps : 3, bvh_node_count(b), bvh_depth(b),
           (double)bvh_memory_bytes(b) / (1024.0 * 1024.0));
    rc = rb_run_sets(b, &s, o, name);
    bvh_free(b);
    scene_free(&s);
    return rc;
}

/* --camera ex,ey,ez,tx,ty,tz,fov (up +y). */
static int rb_parse_camera(const char *spec, struct scene_camera *cam)
{
    real x[7];
    char *end;
    int k;
    for (k = 0; k < 7; k++) {
        x[k] = (real)strtod(spec, &end);
        if (end == spec || (k < 6 ? *end != ',' : *end != '\0'))
            return -1;
        spec = end + 1;
    }
    cam->eye = v3(x[0], x[1], x[2]);
    cam->look = v3(x[3], x[4], x[5]);
    cam->up = v3(0, 1, 0);
    cam->fov_deg = x[6];
    return x[6] > 0 && x[6] < 180 ? 0 : -1;
}

static void rb_usage(void)
{
    fprintf(stderr, "usage: raybench [--threads N] [--reps K] [--rays N] [--min-cpu P]\n"
                    "                [--camera ex,ey,ez,tx,ty,tz,fov] [--replay DIR] SCENE_OR_OBJ...\n");
}

int main(int argc, char **argv)
{
    struct rb_opts o;
    int a, rc = 0, nfiles = 0;
    memset(&o, 0, sizeof o);
    o.threads = 2;
    o.reps = 5;
    o.nrays = 1048576;
    for (a = 1; a < argc; a++) {
        if (!strcmp(argv[a], "--threads") && a + 1 < argc)
            o.threads = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--reps") && a + 1 < argc)
            o.reps = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--rays") && a + 1 < argc)
            o.nrays = (size_t)strtoul(argv[++a], NULL, 10);
        else if (!strcmp(argv[a], "--camera") && a + 1 < argc && !rb_parse_camera(argv[a + 1], &o.cam))
            o.have_cam = ++a > 0;
        else if (!strcmp(argv[a], "--min-cpu") && a + 1 < argc)
            o.min_cpu = atof(argv[++a]) / 100;
        else if (!strcmp(argv[a], "--replay") && a + 1 < argc)
            o.replay = argv[++a];
        else if (argv[a][0] == '-') {
            rb_usage();
            return 2;
        }
    }
    if (!MCPM_HAVE_THREADS && o.threads > 1)
        o.threads = 1;
    if (o.threads < 1 || o.threads > RB_MAX_THREADS || o.reps < 1 || o.reps > RB_MAX_REPS || o.nrays < 1) {
        rb_usage();
        return 2;
    }
    for (a = 1; a < argc; a++) {
        if (argv[a][0] == '-') {
            a++; /* every option takes one argument */
            continue;
        }
        nfiles++;
        rc |= rb_file(argv[a], &o) != 0;
    }
    if (!nfiles)
        rb_usage();
    return nfiles ? rc : 2;
}
