/* convergence.c -- what accuracy costs in time: RMSE against a reference
 * for pt, hybrid and sppm at equal wall time [paper Fig. 3 and Table 2].
 *
 *   convergence [--size WxH] [--seconds S] [--runs R] [--threads N]
 *               [--ref FILE.pfm | --ref-iterations N] [--algos a,b,c]
 *               [--photon-scale K] [--photon-aim on|off] [--balance auto] [--clock cpu]
 *               [--spp K] [--checkpoints N]
 *               [--seed-base B] [--csv FILE] [--save PREFIX] SCENE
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
 * --csv FILE appends one line per run and checkpoint (scene, algo, seed, spp,
 * photon scale, seconds actually elapsed, iterations, RMSE, relative RMSE,
 * the process's CPU seconds in the run), and the runs are interleaved
 * across the algorithms (seed 1 of each, then seed 2, ...),
 * the raw material of tools/plot.c's curves, slopes and time-to-target
 * tables; --save PREFIX writes the first run's final image of each
 * algorithm to PREFIX-ALGO.pfm, the equal-time images of docs/results.md.
 * --spp sets the eye samples per iteration (the balance sweep of
 * tools/results.sh), --balance auto lets the render choose the photon
 * budget (balance.h), --seed-base the first seed (default 1000), --clock
 * cpu places the checkpoints in the process's CPU seconds instead of wall
 * seconds (a machine shared with other jobs gives each run a different
 * share of its cores; the CSV's seconds column is then CPU seconds too).
 * A --ref of k times the size in each direction is box-filtered down (the
 * pixel filter is a box, camera.h: the expected pixel is the mean of the
 * k x k it covers), so smaller runs measure against the 256x256 references.
 *
 * Note that the reference has noise of its own: RMSE values far below the
 * reference's own noise level are not meaningful. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "parse.h"
#include "render.h"

#define MAX_CK 16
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
    double err[MAX_CK], t[MAX_CK]; /* t: seconds actually elapsed at the checkpoint */
    double cpu[MAX_CK];            /* the process's CPU seconds since the run began */
    int iters[MAX_CK], spp;
    struct stats_counters st;
};

/* CPU seconds of this process (all threads): on a shared machine the wall
 * time a run had says little without the CPU it got. */
static double cpu_seconds(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts))
        return (double)NAN;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One timed run; RMSE recorded at the first iteration past each checkpoint. */
/* Photon budget multiplier; <= 0 means "by pixel count" (see main). */
static double photon_scale = 0;
static int spp_opt = 0; /* 0: render_opts_default's */
static int photon_aim = 1; /* --photon-aim on|off: the hybrid's aimed photons (aim.h) */
static int balance_opt = 0; /* --balance auto */
static int cpu_clock = 0;   /* --clock cpu: checkpoints in this process's CPU seconds */

/* ref box-filtered to w x h when it is an integer multiple of it; 0, or
 * -1 when it is not. */
static int fit_reference(struct img *ref, int w, int h)
{
    struct img out;
    struct err e;
    int f = ref->w / w, x, y, c, i, j;
    if (ref->w == w && ref->h == h)
        return 0;
    if (f < 1 || ref->w != f * w || ref->h != f * h || img_alloc(&out, w, h, &e))
        return -1;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++)
            for (c = 0; c < 3; c++) {
                double sum = 0;
                for (j = 0; j < f; j++)
                    for (i = 0; i < f; i++)
                        sum += (double)ref->rgb[3 * ((size_t)(y * f + j) * (size_t)ref->w +
                                                     (size_t)(x * f + i)) + (size_t)c];
                out.rgb[3 * ((size_t)y * (size_t)w + (size_t)x) + (size_t)c] = (float)(sum / (f * f));
            }
    img_free(ref);
    *ref = out;
    return 0;
}

static int timed_run(const struct scene *s, enum render_algo a, int threads, uint64_t seed,
                     const double *ck, int nck, const struct img *ref, const char *save,
                     struct run_result *out)
{
    struct render_opts o;
    struct render r;
    struct err e;
    double t0, c0;
    int k = 0;
    render_opts_default(&o);
    o.algo = a;
    o.threads = threads;
    o.seed = seed;
    if (spp_opt > 0)
        o.spp = spp_opt;
    o.photon_aim = photon_aim;
    o.balance = balance_opt;
    o.photons_deposit = (long)(o.photons_deposit * photon_scale + 0.5);
    o.photons_emit = (long)(o.photons_emit * photon_scale + 0.5);
    if (o.photons_deposit < 1)
        o.photons_deposit = 1;
    if (o.photons_emit < 1)
        o.photons_emit = 1;
    out->spp = o.spp;
    if (render_init(&r, s, &o, &e)) {
        fprintf(stderr, "convergence: %s\n", e.msg);
        return -1;
    }
    t0 = sched_seconds();
    c0 = cpu_seconds();
    while (k < nck) {
        double t;
        if (render_iterate(&r, &e))
            break;
        t = cpu_clock ? cpu_seconds() - c0 : sched_seconds() - t0;
        while (k < nck && t >= ck[k]) {
            out->err[k] = rmse(&r.image, ref);
            out->t[k] = t;
            out->cpu[k] = cpu_seconds() - c0;
            out->iters[k] = r.st.iterations;
            k++;
        }
    }
    out->st = r.st;
    if (save && img_write_file(&r.image, save, &e))
        fprintf(stderr, "convergence: %s: %s\n", save, e.msg);
    render_free(&r);
    return 0;
}

/* One CSV line per run and checkpoint: tools/plot.c reads them by header
 * name, so a column may be added at the end without breaking it. */
static void write_csv(FILE *f, const char *scene, const char *algo, const struct run_result *rr,
                      int runs, int nck, uint64_t seed_base, double ref_mean)
{
    int r, k;
    for (r = 0; r < runs; r++)
        for (k = 0; k < nck; k++)
            if (rr[r].iters[k] > 0)
                fprintf(f, "%s,%s,%lu,%d,%g,%.6g,%d,%.8g,%.8g,%.6g\n", scene, algo,
                        (unsigned long)(seed_base + (uint64_t)r), rr[r].spp, photon_scale,
                        rr[r].t[k], rr[r].iters[k], rr[r].err[k],
                        ref_mean > 0 ? rr[r].err[k] / ref_mean : 0, rr[r].cpu[k]);
}

static struct run_result all_rr[3][MAX_RUNS]; /* [enum render_algo][run] */

/* Every run, the algorithms interleaved (seed 1 of each, then seed 2 of
 * each, ...), so that a load that drifts during the minutes this takes on
 * a shared machine falls on all of them alike, not on whichever ran first. */
static void run_all(const struct scene *s, const char *algos, int threads, uint64_t seed_base,
                    int runs, const double *ck, int nck, const struct img *ref, const char *scene,
                    const char *save)
{
    char savebuf[512];
    int r, a;
    for (r = 0; r < runs; r++)
        for (a = 0; a < 3; a++) {
            const char *name = render_algo_name((enum render_algo)a);
            struct run_result *rr = &all_rr[a][r];
            if (!strstr(algos, name))
                continue;
            memset(rr, 0, sizeof *rr);
            if (save && r == 0)
                snprintf(savebuf, sizeof savebuf, "%s-%s.pfm", save, name);
            timed_run(s, (enum render_algo)a, threads, seed_base + (uint64_t)r, ck, nck, ref,
                      save && r == 0 ? savebuf : NULL, rr);
            /* A progress line per run: tools/results.sh runs for tens of minutes. */
            fprintf(stderr, "convergence: %s %s seed %lu: %d iterations, rel. RMSE %.4g, "
                            "%.1f CPU s\n", scene, name, (unsigned long)(seed_base + (uint64_t)r),
                    rr->iters[nck - 1], rr->err[nck - 1] / img_mean(ref), rr->cpu[nck - 1]);
        }
}

int main(int argc, char **argv)
{
    struct scene s;
    struct img ref;
    struct err e;
    const char *scene = NULL, *refpath = NULL, *algos = "pt,hybrid,sppm", *csv = NULL;
    const char *save = NULL;
    FILE *csvf = NULL;
    uint64_t seed_base = 1000;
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
        else if (strcmp(argv[i], "--spp") == 0 && i + 1 < argc)
            spp_opt = atoi(argv[++i]);
        else if (strcmp(argv[i], "--checkpoints") == 0 && i + 1 < argc)
            nck = atoi(argv[++i]);
        else if (strcmp(argv[i], "--seed-base") == 0 && i + 1 < argc)
            seed_base = (uint64_t)strtoul(argv[++i], NULL, 10);
        else if (strcmp(argv[i], "--csv") == 0 && i + 1 < argc)
            csv = argv[++i];
        else if (strcmp(argv[i], "--save") == 0 && i + 1 < argc)
            save = argv[++i];
        else if (strcmp(argv[i], "--photon-aim") == 0 && i + 1 < argc)
            photon_aim = strcmp(argv[++i], "off") != 0;
        else if (strcmp(argv[i], "--balance") == 0 && i + 1 < argc)
            balance_opt = strcmp(argv[++i], "auto") == 0;
        else if (strcmp(argv[i], "--clock") == 0 && i + 1 < argc)
            cpu_clock = strcmp(argv[++i], "cpu") == 0;
        else if (argv[i][0] != '-')
            scene = argv[i];
        else {
            fprintf(stderr, "usage: convergence [--size WxH] [--seconds S] [--runs R] "
                            "[--threads N] [--ref F.pfm | --ref-iterations N] [--algos LIST]\n"
                            "       [--photon-scale K] [--photon-aim on|off] [--balance auto] [--clock cpu] [--spp K] "
                            "[--checkpoints N] [--seed-base B] [--csv F] [--save PREFIX] SCENE\n");
            return 2;
        }
    }
    if (!scene || runs < 1 || runs > MAX_RUNS || w < 1 || h < 1 || seconds <= 0 || nck < 2 ||
        nck > MAX_CK) {
        fprintf(stderr, "convergence: need a scene, 1..%d runs, 2..%d checkpoints, a size and "
                        "seconds > 0\n", MAX_RUNS, MAX_CK);
        return 2;
    }
    if (csv && !(csvf = fopen(csv, "a"))) {
        fprintf(stderr, "convergence: cannot append to %s\n", csv);
        return 1;
    }
    if (csvf && fseek(csvf, 0, SEEK_END) == 0 && ftell(csvf) == 0)
        fprintf(csvf, "scene,algo,seed,spp,photon_scale,seconds,iterations,rmse,rel_rmse,"
                      "cpu_seconds\n");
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
    if (fit_reference(&ref, w, h)) {
        fprintf(stderr, "convergence: %s is %dx%d, not a multiple of %dx%d\n", refpath, ref.w,
                ref.h, w, h);
        return 2;
    }
    for (i = 0; i < nck; i++) /* geometric checkpoints ending at `seconds` */
        ck[i] = seconds * pow(2.0, (double)(i - nck + 1));
    printf("# scene %s, %dx%d, %d thread(s), %d run(s) per algorithm, photon scale %g, "
           "reference %s\n", scene, w, h, threads, runs, photon_scale, refpath);
    printf("# %-7s %9s %11s %12s %10s\n", "algo", "seconds", "iterations", "rmse(median)",
           "rel_rmse");
    run_all(&s, algos, threads, seed_base, runs, ck, nck, &ref, scene, save);
    for (a = 0; a < 3; a++) {
        struct run_result *rr = all_rr[a];
        double pt = 0, ph = 0, ga = 0;
        int r, k;
        if (!strstr(algos, render_algo_name((enum render_algo)a)))
            continue;
        if (csvf) {
            const char *base = strrchr(scene, '/');
            write_csv(csvf, base ? base + 1 : scene, render_algo_name((enum render_algo)a), rr,
                      runs, nck, seed_base, img_mean(&ref));
        }
        for (k = 0; k < nck; k++) {
            double ev[MAX_RUNS], iv[MAX_RUNS];
            for (r = 0; r < runs; r++) {
                ev[r] = rr[r].err[k];
                iv[r] = rr[r].iters[k];
            }
            {
                double m = median(ev, runs), mean = img_mean(&ref);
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
    if (csvf && fclose(csvf)) {
        fprintf(stderr, "convergence: cannot write %s\n", csv);
        return 1;
    }
    return 0;
}
