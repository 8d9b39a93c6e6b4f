/* convergence.c -- what accuracy costs in time: RMSE against a reference
 * for pt, hybrid and sppm at equal wall time [paper Fig. 3 and Table 2].
 *
 *   convergence [--size WxH] [--seconds S] [--runs R] [--threads N]
 *               [--ref FILE.pfm | --ref-iterations N] [--algos pt,sppm,hybrid,auto]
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
 * the raw material of tools/results/plot.c's curves, slopes and time-to-target
 * tables; --save PREFIX writes the first run's final image of each
 * algorithm to PREFIX-ALGO.pfm, the equal-time images of docs/results.md.
 * --spp sets the eye samples per iteration (the balance sweep of
 * tools/results/results.sh), --balance auto lets every hybrid run choose its
 * balance (balance.h), and the algorithm `auto` in --algos is the hybrid
 * under --balance auto run beside the others (the fourth line of Fig. 3), --seed-base the first seed (default 1000), --clock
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
    struct stats_counters counters;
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

/* The runs: the three algorithms, indexed by enum render_algo, and `auto`,
 * the hybrid under --balance auto (balance.h), as a fourth. */
#define NRUN_ALGO 4
#define RUN_AUTO 3
static const char *run_name(int a)
{
    return a == RUN_AUTO ? "auto" : render_algo_name((enum render_algo)a);
}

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

static int timed_run(const struct scene *s, int a, int threads, uint64_t seed,
                     const double *ck, int nck, const struct img *ref, const char *save,
                     struct run_result *out)
{
    struct render_opts o;
    struct render r;
    struct err e;
    double t0, c0;
    int k = 0;
    render_opts_default(&o);
    o.algo = a == RUN_AUTO ? RENDER_HYBRID : (enum render_algo)a;
    o.threads = threads;
    o.seed = seed;
    if (spp_opt > 0)
        o.spp = spp_opt;
    o.photon_aim = photon_aim;
    o.balance = balance_opt || a == RUN_AUTO;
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
            out->iters[k] = r.counters.iterations;
            k++;
        }
    }
    out->counters = r.counters;
    if (save && img_write_file(&r.image, save, &e))
        fprintf(stderr, "convergence: %s: %s\n", save, e.msg);
    render_free(&r);
    return 0;
}

/* One CSV line per run and checkpoint: tools/results/plot.c reads them by header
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

static struct run_result all_rr[NRUN_ALGO][MAX_RUNS]; /* [enum render_algo or RUN_AUTO][run] */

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
        for (a = 0; a < NRUN_ALGO; a++) {
            const char *name = run_name(a);
            struct run_result *rr = &all_rr[a][r];
            if (!strstr(algos, name))
                continue;
            memset(rr, 0, sizeof *rr);
            if (save && r == 0)
                snprintf(savebuf, sizeof savebuf, "%s-%s.pfm", save, name);
            timed_run(s, a, threads, seed_base + (uint64_t)r, ck, nck, ref,
                      save && r == 0 ? savebuf : NULL, rr);
            /* A progress line per run: tools/results/results.sh runs for tens of minutes. */
            fprintf(stderr, "convergence: %s %s seed %lu: %d iterations, rel. RMSE %.4g, "
                            "%.1f CPU s\n", scene, name, (unsigned long)(seed_base + (uint64_t)r),
                    rr->iters[nck - 1], rr->err[nck - 1] / img_mean(ref), rr->cpu[nck - 1]);
        }
}

/* The command line. */
struct conv_args {
    const char *scene, *refpath, *algos, *csv, *save;
    uint64_t seed_base;
    double seconds;
    int w, h, runs, threads, ref_iters, nck;
};

static int usage(void)
{
    fprintf(stderr, "usage: convergence [--size WxH] [--seconds S] [--runs R] "
                    "[--threads N] [--ref F.pfm | --ref-iterations N] [--algos LIST]\n"
                    "       [--photon-scale K] [--photon-aim on|off] [--balance auto] [--clock cpu] "
                    "[--spp K]\n       [--checkpoints N] [--seed-base B] [--csv F] [--save PREFIX] "
                    "SCENE\n");
    return 2;
}

/* Fill *a from argv; 0, or the exit status 2 of a usage error. */
static int parse_args(int argc, char **argv, struct conv_args *a)
{
    int i;
    for (i = 1; i < argc; i++) {
        const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        int used = v != NULL;
        if (strcmp(o, "--size") == 0 && v)
            sscanf(v, "%dx%d", &a->w, &a->h);
        else if (strcmp(o, "--seconds") == 0 && v)
            a->seconds = atof(v);
        else if (strcmp(o, "--runs") == 0 && v)
            a->runs = atoi(v);
        else if (strcmp(o, "--threads") == 0 && v)
            a->threads = atoi(v);
        else if (strcmp(o, "--ref") == 0 && v)
            a->refpath = v;
        else if (strcmp(o, "--ref-iterations") == 0 && v)
            a->ref_iters = atoi(v);
        else if (strcmp(o, "--photon-scale") == 0 && v)
            photon_scale = atof(v);
        else if (strcmp(o, "--algos") == 0 && v)
            a->algos = v;
        else if (strcmp(o, "--spp") == 0 && v)
            spp_opt = atoi(v);
        else if (strcmp(o, "--checkpoints") == 0 && v)
            a->nck = atoi(v);
        else if (strcmp(o, "--seed-base") == 0 && v)
            a->seed_base = (uint64_t)strtoul(v, NULL, 10);
        else if (strcmp(o, "--csv") == 0 && v)
            a->csv = v;
        else if (strcmp(o, "--save") == 0 && v)
            a->save = v;
        else if (strcmp(o, "--photon-aim") == 0 && v)
            photon_aim = strcmp(v, "off") != 0;
        else if (strcmp(o, "--balance") == 0 && v)
            balance_opt = strcmp(v, "auto") == 0;
        else if (strcmp(o, "--clock") == 0 && v)
            cpu_clock = strcmp(v, "cpu") == 0;
        else if (o[0] != '-')
            a->scene = o, used = 0;
        else
            return usage();
        i += used;
    }
    return 0;
}

/* Read the reference at a->refpath (default build/ref-SCENE-WxH-N.pfm into
 * buf), or render and write it when it is missing, and fit it to the size;
 * 0, 1 (cannot make it) or 2 (a size it cannot be fitted to). */
static int load_reference(struct conv_args *a, const struct scene *s, struct img *ref,
                          char *buf, size_t cap)
{
    struct err e;
    if (!a->refpath) {
        const char *base = strrchr(a->scene, '/');
        snprintf(buf, cap, "build/ref-%s-%dx%d-%d.pfm", base ? base + 1 : a->scene, a->w, a->h,
                 a->ref_iters);
        a->refpath = buf;
    }
    if (img_read_pfm(a->refpath, ref, &e) &&
        (make_reference(s, a->threads, a->ref_iters, ref) || img_write_file(ref, a->refpath, &e))) {
        fprintf(stderr, "convergence: cannot make the reference %s\n", a->refpath);
        return 1;
    }
    if (fit_reference(ref, a->w, a->h)) {
        fprintf(stderr, "convergence: %s is %dx%d, not a multiple of %dx%d\n", a->refpath, ref->w,
                ref->h, a->w, a->h);
        return 2;
    }
    return 0;
}

/* One algorithm's rows (median over the runs at each checkpoint) and its
 * stage seconds; returns the median error at the last checkpoint. */
static double report_algo(const struct conv_args *a, int algo, const double *ck,
                          const struct img *ref)
{
    struct run_result *rr = all_rr[algo];
    double pt = 0, ph = 0, ga = 0, last = 0, mean = img_mean(ref);
    int r, k;
    for (k = 0; k < a->nck; k++) {
        double ev[MAX_RUNS], iv[MAX_RUNS], m;
        for (r = 0; r < a->runs; r++) {
            ev[r] = rr[r].err[k];
            iv[r] = rr[r].iters[k];
        }
        m = median(ev, a->runs);
        printf("  %-7s %9.3f %11.0f %12.6g %10.4f\n", run_name(algo), ck[k],
               median(iv, a->runs), m, mean > 0 ? m / mean : 0);
        last = m;
    }
    for (r = 0; r < a->runs; r++) {
        pt += rr[r].counters.seconds_pt;
        ph += rr[r].counters.seconds_photon_trace;
        ga += rr[r].counters.seconds_gather;
    }
    printf("# %s stages (mean of runs): pt %.2fs, photon trace %.2fs, gather %.2fs\n",
           run_name(algo), pt / a->runs, ph / a->runs, ga / a->runs);
    return last;
}

/* The CSV file to append to (with its header when it is new), or NULL. */
static FILE *open_csv(const char *csv)
{
    FILE *f = fopen(csv, "a");
    if (!f) {
        fprintf(stderr, "convergence: cannot append to %s\n", csv);
        return NULL;
    }
    if (fseek(f, 0, SEEK_END) == 0 && ftell(f) == 0)
        fprintf(f, "scene,algo,seed,spp,photon_scale,seconds,iterations,rmse,rel_rmse,"
                   "cpu_seconds\n");
    return f;
}

/* Every algorithm's report and CSV lines, then the equal-time ratios. */
static void report(const struct conv_args *a, const double *ck, const struct img *ref,
                   FILE *csvf)
{
    const char *base = strrchr(a->scene, '/');
    double final_err[NRUN_ALGO] = {0, 0, 0, 0};
    int k, h;
    for (k = 0; k < NRUN_ALGO; k++) {
        if (!strstr(a->algos, run_name(k)))
            continue;
        if (csvf)
            write_csv(csvf, base ? base + 1 : a->scene, run_name(k), all_rr[k], a->runs, a->nck,
                      a->seed_base, img_mean(ref));
        final_err[k] = report_algo(a, k, ck, ref);
    }
    /* final_err: [0] hybrid, [1] pt, [2] sppm (enum render_algo), [3] auto */
    for (h = 0; h < NRUN_ALGO; h += RUN_AUTO)
        for (k = 1; k <= 2; k++)
            if (final_err[h] > 0 && final_err[k] > 0)
                printf("equal-time rmse ratio %s/%s = %.3f\n", run_name(h), run_name(k),
                       final_err[h] / final_err[k]);
}

int main(int argc, char **argv)
{
    struct conv_args a = {NULL, NULL, "pt,hybrid,sppm", NULL, NULL, 1000, 20, 128, 128, 3, 0,
                          2048, 8};
    struct scene s;
    struct img ref;
    struct err e;
    FILE *csvf = NULL;
    double ck[MAX_CK];
    char refbuf[256];
    int i;
    a.threads = sched_cpu_count();
    if (parse_args(argc, argv, &a))
        return 2;
    if (!a.scene || a.runs < 1 || a.runs > MAX_RUNS || a.w < 1 || a.h < 1 || a.seconds <= 0 ||
        a.nck < 2 || a.nck > MAX_CK) {
        fprintf(stderr, "convergence: need a scene, 1..%d runs, 2..%d checkpoints, a size and "
                        "seconds > 0\n", MAX_RUNS, MAX_CK);
        return 2;
    }
    if (a.csv && !(csvf = open_csv(a.csv)))
        return 1;
    scene_init(&s);
    if (parse_scene_file(a.scene, &s, &e)) {
        fprintf(stderr, "%s:%d: %s\n", e.file, e.line, e.msg);
        return 2;
    }
    s.width = a.w;
    s.height = a.h;
    /* The paper's budget (50k deposited / 400k emitted per pass) is for
     * 512x512: by default keep photons per pixel constant at other sizes. */
    if (photon_scale <= 0)
        photon_scale = (double)a.w * (double)a.h / (512.0 * 512.0);
    if ((i = load_reference(&a, &s, &ref, refbuf, sizeof refbuf)) != 0)
        return i;
    for (i = 0; i < a.nck; i++) /* geometric checkpoints ending at `seconds` */
        ck[i] = a.seconds * pow(2.0, (double)(i - a.nck + 1));
    printf("# scene %s, %dx%d, %d thread(s), %d run(s) per algorithm, photon scale %g, "
           "reference %s\n", a.scene, a.w, a.h, a.threads, a.runs, photon_scale, a.refpath);
    printf("# %-7s %9s %11s %12s %10s\n", "algo", "seconds", "iterations", "rmse(median)",
           "rel_rmse");
    run_all(&s, a.algos, a.threads, a.seed_base, a.runs, ck, a.nck, &ref, a.scene, a.save);
    report(&a, ck, &ref, csvf);
    img_free(&ref);
    scene_free(&s);
    if (csvf && fclose(csvf)) {
        fprintf(stderr, "convergence: cannot write %s\n", a.csv);
        return 1;
    }
    return 0;
}
