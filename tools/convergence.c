/* convergence.c -- what accuracy costs in time: RMSE against a reference
 * for pt, hybrid and sppm at equal wall time [paper Fig. 3 and Table 2].
 *
 *   convergence [--size WxH] [--seconds S] [--runs R] [--threads N]
 *               [--ref FILE.pfm | --ref-iterations N] [--algos a,b,c]
 *               [--photon-scale K] SCENE
 *
 * The photon budget per pass is the paper's (50,000 stored / 400,000
 * emitted at 512x512) times K; by default K = pixels / 512^2, so photons
 * per pixel per iteration -- and hence the PT/photon time balance -- match
 * the paper's at any test size.
 *
 * Without --ref the reference is a long pure-PT render (--ref-iterations,
 * default 2048, i.e. 4096 samples per pixel), written to
 * build/ref-<size>.pfm and reused when it exists.  Each algorithm then runs
 * R times (different seeds) for S seconds; the RMSE is taken at
 * checkpoints spaced geometrically in time, and each row reports the
 * MEDIAN over the runs (the machine is shared and noisy: never trust one
 * run).  The summary gives the equal-time RMSE ratios hybrid/pt and
 * hybrid/sppm, and the per-stage seconds of Table 2.
 *
 * Note that the reference has noise of its own: RMSE values far below the
 * reference's own noise level are not meaningful. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "parse.h"
#include "render.h"

#define MAX_CK 12
#define MAX_RUNS 15

static double rmse(const struct img *a, const struct img *b)
{
    struct img_diff d;
    struct err e;
    return img_difference(a, b, &d, &e) ? (double)NAN : d.rmse;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static int make_reference(const struct scene *s, int threads, int iters, struct img *ref)
{
    struct render_opts o;
    struct render r;
    struct err e;
    int i;
    render_opts_default(&o);
    o.algo = RENDER_PT;
    o.threads = threads;
    o.seed = 987654321;
    if (render_init(&r, s, &o, &e)) {
        fprintf(stderr, "convergence: %s\n", e.msg);
        return -1;
    }
    for (i = 0; i < iters; i++) {
        render_iterate(&r, &e);
        if (i % 64 == 63)
            fprintf(stderr, "\rreference: %d/%d iterations", i + 1, iters);
    }
    fprintf(stderr, "\n");
    img_alloc(ref, r.w, r.h, &e);
    memcpy(ref->rgb, r.image.rgb, (size_t)r.w * (size_t)r.h * 3 * sizeof(float));
    render_free(&r);
    return 0;
}

struct run_result {
    double err[MAX_CK];
    int iters[MAX_CK];
    struct render_stats st;
};

/* One timed run; RMSE recorded at the first iteration past each checkpoint. */
/* Photon budget multiplier; <= 0 means "by pixel count" (see main). */
static double photon_scale = 0;

static int timed_run(const struct scene *s, enum render_algo a, int threads, uint64_t seed,
                     const double *ck, int nck, const struct img *ref, struct run_result *out)
{
    struct render_opts o;
    struct render r;
    struct err e;
    double t0;
    int k = 0;
    render_opts_default(&o);
    o.algo = a;
    o.threads = threads;
    o.seed = seed;
    o.photons_deposit = (long)(o.photons_deposit * photon_scale + 0.5);
    o.photons_emit = (long)(o.photons_emit * photon_scale + 0.5);
    if (o.photons_deposit < 1)
        o.photons_deposit = 1;
    if (o.photons_emit < 1)
        o.photons_emit = 1;
    if (render_init(&r, s, &o, &e)) {
        fprintf(stderr, "convergence: %s\n", e.msg);
        return -1;
    }
    t0 = sched_seconds();
    while (k < nck) {
        double t;
        if (render_iterate(&r, &e))
            break;
        t = sched_seconds() - t0;
        while (k < nck && t >= ck[k]) {
            out->err[k] = rmse(&r.image, ref);
            out->iters[k] = r.st.iterations;
            k++;
        }
    }
    out->st = r.st;
    render_free(&r);
    return 0;
}

int main(int argc, char **argv)
{
    struct scene s;
    struct img ref;
    struct err e;
    const char *scene = NULL, *refpath = NULL, *algos = "pt,hybrid,sppm";
    double seconds = 20, ck[MAX_CK], final_err[3] = {0, 0, 0};
    int i, a, w = 128, h = 128, runs = 3, threads = sched_cpu_count(), ref_iters = 2048, nck = 8;
    char refbuf[256];
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--size") == 0 && i + 1 < argc)
            sscanf(argv[++i], "%dx%d", &w, &h);
        else if (strcmp(argv[i], "--seconds") == 0 && i + 1 < argc)
            seconds = atof(argv[++i]);
        else if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc)
            runs = atoi(argv[++i]);
        else if (strcmp(argv[i], "--threads") == 0 && i + 1 < argc)
            threads = atoi(argv[++i]);
        else if (strcmp(argv[i], "--ref") == 0 && i + 1 < argc)
            refpath = argv[++i];
        else if (strcmp(argv[i], "--ref-iterations") == 0 && i + 1 < argc)
            ref_iters = atoi(argv[++i]);
        else if (strcmp(argv[i], "--photon-scale") == 0 && i + 1 < argc)
            photon_scale = atof(argv[++i]);
        else if (strcmp(argv[i], "--algos") == 0 && i + 1 < argc)
            algos = argv[++i];
        else if (argv[i][0] != '-')
            scene = argv[i];
        else {
            fprintf(stderr, "usage: convergence [--size WxH] [--seconds S] [--runs R] "
                            "[--threads N] [--ref F.pfm | --ref-iterations N] [--algos LIST] SCENE\n");
            return 2;
        }
    }
    if (!scene || runs < 1 || runs > MAX_RUNS || w < 1 || h < 1 || seconds <= 0) {
        fprintf(stderr, "convergence: need a scene, 1..%d runs, a size and seconds > 0\n",
                MAX_RUNS);
        return 2;
    }
    scene_init(&s);
    if (parse_scene_file(scene, &s, &e)) {
        fprintf(stderr, "%s:%d: %s\n", e.file, e.line, e.msg);
        return 2;
    }
    s.width = w;
    s.height = h;
    /* The paper's budget (50k deposited / 400k emitted per pass) is for
     * 512x512: by default keep photons per pixel constant at other sizes. */
    if (photon_scale <= 0)
        photon_scale = (double)w * (double)h / (512.0 * 512.0);
    if (!refpath) {
        const char *base = strrchr(scene, '/');
        snprintf(refbuf, sizeof refbuf, "build/ref-%s-%dx%d-%d.pfm", base ? base + 1 : scene, w,
                 h, ref_iters);
        refpath = refbuf;
    }
    if (img_read_pfm(refpath, &ref, &e)) {
        if (make_reference(&s, threads, ref_iters, &ref) || img_write_file(&ref, refpath, &e)) {
            fprintf(stderr, "convergence: cannot make the reference %s\n", refpath);
            return 1;
        }
    }
    for (i = 0; i < nck; i++) /* geometric checkpoints ending at `seconds` */
        ck[i] = seconds * pow(2.0, (double)(i - nck + 1));
    printf("# scene %s, %dx%d, %d thread(s), %d run(s) per algorithm, photon scale %g, "
           "reference %s\n", scene, w, h, threads, runs, photon_scale, refpath);
    printf("# %-7s %9s %11s %12s %10s\n", "algo", "seconds", "iterations", "rmse(median)",
           "rel_rmse");
    for (a = 0; a < 3; a++) {
        struct run_result rr[MAX_RUNS];
        double pt = 0, ph = 0, ga = 0;
        int r, k;
        if (!strstr(algos, render_algo_name((enum render_algo)a)))
            continue;
        for (r = 0; r < runs; r++) {
            memset(&rr[r], 0, sizeof rr[r]);
            timed_run(&s, (enum render_algo)a, threads, (uint64_t)(1000 + r), ck, nck, &ref,
                      &rr[r]);
        }
        for (k = 0; k < nck; k++) {
            double ev[MAX_RUNS], iv[MAX_RUNS];
            for (r = 0; r < runs; r++) {
                ev[r] = rr[r].err[k];
                iv[r] = rr[r].iters[k];
            }
            {
                double m = median(ev, runs), mean = compose_mean(&ref);
                printf("  %-7s %9.3f %11.0f %12.6g %10.4f\n", render_algo_name((enum render_algo)a),
                       ck[k], median(iv, runs), m, mean > 0 ? m / mean : 0);
                if (k == nck - 1)
                    final_err[a] = m;
            }
        }
        for (r = 0; r < runs; r++) {
            pt += rr[r].st.seconds_pt;
            ph += rr[r].st.seconds_photon_trace;
            ga += rr[r].st.seconds_gather;
        }
        printf("# %s stages (mean of runs): pt %.2fs, photon trace %.2fs, gather %.2fs\n",
               render_algo_name((enum render_algo)a), pt / runs, ph / runs, ga / runs);
    }
    /* final_err is indexed by enum render_algo: [0] hybrid, [1] pt, [2] sppm */
    if (final_err[0] > 0 && final_err[1] > 0)
        printf("equal-time rmse ratio hybrid/pt   = %.3f\n", final_err[0] / final_err[1]);
    if (final_err[0] > 0 && final_err[2] > 0)
        printf("equal-time rmse ratio hybrid/sppm = %.3f\n", final_err[0] / final_err[2]);
    img_free(&ref);
    scene_free(&s);
    return 0;
}
