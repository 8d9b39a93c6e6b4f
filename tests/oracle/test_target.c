/* test_target.c -- --target-error (target.h) and --balance auto
 * (balance.h), against the committed references of scenes/ref/.
 *
 * 1. Tracking: on the three paper scenes and glass_point (hybrid), the
 *    estimated relative RMSE of each iteration from the 8th on is within a
 *    factor TRACK of the true one, the image's RMSE against the reference
 *    over the reference's mean, with the reference's own noise taken out
 *    in quadrature (E[measured^2] = error^2 + noise^2 for an independent
 *    reference).  The renders are SIZE x SIZE, the references 256x256
 *    box-filtered down (the pixel filter is a box, camera.h, so a pixel's
 *    expected value is the mean of the 256x256 pixels it covers, and the
 *    reference's noise falls by the factor 256 / SIZE in standard
 *    deviation).  Photons per pass: the paper's per pixel (docs/results.md).
 * 2. The stop: told E, a render stops at the first iteration whose
 *    estimate is at most E (not before, not after), and its true error
 *    then is at most TRACK x E.
 * 2b. A region no light reaches (mean 0) is a refusal from the 8th
 *    iteration on: the CLI exits 2 without a cap (no image), warns once
 *    with one; the ETA while the stop is withheld is `?`, not 0.
 * 3. Determinism: --balance auto decides from counted rays and the error
 *    bars' sums, so 1 and 2 threads give the same decisions and the same
 *    image bits; and the decisions do move the budget on these scenes.
 *
 * MCPM_TEST_QUICK=1: tracking on cornell and glass_point only, and up to
 * 16 iterations.  MCPM_TARGET_FULL=1: 256x256 and up to 64 iterations
 * (make target-full; docs/verification.md quotes it).
 * Run from the repository root. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "parse.h"
#include "render.h"
#include "test.h"

#define TRACK 1.5
#define MAX_IT 64

static int env_on(const char *name)
{
    const char *q = getenv(name);
    return q && strcmp(q, "1") == 0;
}

static double ref_value(const char *scene, const char *key)
{
    char path[256], line[512];
    double v = -1;
    size_t n = strlen(key);
    FILE *f;
    snprintf(path, sizeof path, "scenes/ref/%s.txt", scene);
    if (!(f = fopen(path, "r")))
        return -1;
    while (fgets(line, sizeof line, f))
        if (strncmp(line, key, n) == 0 && line[n] == '=')
            v = atof(line + n + 1);
    fclose(f);
    return v;
}

/* The 256x256 reference box-filtered to size x size (size divides 256). */
static int load_ref(const char *scene, int size, struct img *out)
{
    char path[256];
    struct img full;
    struct err e;
    int f, x, y, c, i, j;
    snprintf(path, sizeof path, "scenes/ref/%s.pfm", scene);
    if (img_read_pfm(path, &full, &e) || full.w != 256 || full.h != 256 || img_alloc(out, size, size, &e))
        return -1;
    f = 256 / size;
    for (y = 0; y < size; y++)
        for (x = 0; x < size; x++)
            for (c = 0; c < 3; c++) {
                double s = 0;
                for (j = 0; j < f; j++)
                    for (i = 0; i < f; i++)
                        s += (double)full.rgb[3 * ((size_t)(y * f + j) * 256 + (size_t)(x * f + i)) + c];
                out->rgb[3 * ((size_t)y * (size_t)size + (size_t)x) + c] = (float)(s / (f * f));
            }
    img_free(&full);
    return 0;
}

/* The true relative RMSE of im against ref, noise^2 taken out. */
static double true_error(const struct img *im, const struct img *ref, double noise)
{
    struct img_diff d;
    struct err e;
    double t;
    if (img_difference(im, ref, &d, &e))
        return (double)NAN;
    t = d.rel_rmse * d.rel_rmse - noise * noise;
    return t > 0 ? sqrt(t) : 0;
}

static void opts(struct render_opts *o, int size, int threads)
{
    double k = (double)size * size / (512.0 * 512.0); /* the paper's photons per pixel */
    render_opts_default(o);
    o->threads = threads;
    o->photons_deposit = (long)(50000 * k + 0.5);
    o->photons_emit = (long)(400000 * k + 0.5);
}

static int start(const char *scene, const struct render_opts *o, int size, struct scene *s,
                 struct render *r)
{
    char path[256];
    struct err e;
    snprintf(path, sizeof path, "scenes/%s.scene", scene);
    scene_init(s);
    if (parse_scene_file(path, s, &e)) {
        printf("%s: %s\n", path, e.msg);
        return -1;
    }
    s->width = s->height = size;
    if (render_init(r, s, o, &e)) {
        printf("%s: %s\n", path, e.msg);
        render_free(r);
        scene_free(s);
        return -1;
    }
    return 0;
}

/* Part 1 for one scene: estimate / truth at every iteration from the 8th
 * to iters; returns the worst factor (max of ratio and 1 / ratio). */
static double tracking(const char *scene, int size, int iters, int verbose)
{
    struct render_opts o;
    struct scene s;
    struct render r;
    struct img ref;
    struct err e;
    double noise = ref_value(scene, "ref.noise_rel_rmse") * 256.0 / size, worst = 0;
    int i;
    opts(&o, size, 2);
    o.target_error = 1e-9; /* never reached: only the estimates are wanted */
    if (noise < 0 || load_ref(scene, size, &ref) || start(scene, &o, size, &s, &r)) {
        TEST_ASSERT(0, "%s: cannot set up", scene);
        return -1;
    }
    for (i = 1; i <= iters && render_iterate(&r, &e) == 0; i++) {
        double t = true_error(&r.image, &ref, noise), q = r.target.estimate / t;
        if (i < TARGET_MIN_ITERATIONS)
            continue;
        if (verbose)
            printf("  %s it %d: estimate %.4f true %.4f ratio %.3f untrusted %.2f\n", scene, i,
                   r.target.estimate, t, q, r.target.untrusted_share);
        q = q > 1 ? q : 1 / q;
        worst = q > worst ? q : worst;
    }
    TEST_ASSERT(i > iters, "%s: the render failed", scene);
    render_free(&r);
    scene_free(&s);
    img_free(&ref);
    return worst;
}

/* Part 2: told E, the render stops at the first trusted iteration whose
 * estimate is at most E, with a true error of at most TRACK x E. */
static void stop_rule(const char *scene, int size, double E)
{
    struct render_opts o;
    struct scene s;
    struct render r;
    struct img ref;
    struct err e;
    double noise = ref_value(scene, "ref.noise_rel_rmse") * 256.0 / size, t;
    int i, early = 0;
    opts(&o, size, 2);
    o.target_error = E;
    if (noise < 0 || load_ref(scene, size, &ref) || start(scene, &o, size, &s, &r)) {
        TEST_ASSERT(0, "%s: cannot set up", scene);
        return;
    }
    for (i = 0; i < 400 && r.target.stopped_by != TARGET_BY_TARGET; i++) {
        if (render_iterate(&r, &e))
            break;
        if (r.target.stopped_by != TARGET_BY_TARGET && r.target.why == TARGET_TRUSTED &&
            r.target.estimate <= E)
            early++; /* went on past an iteration that should have stopped it */
    }
    t = true_error(&r.image, &ref, noise);
    printf("# stop %s %dx%d, E %g: stopped by %s at iteration %d, estimate %.4f, true %.4f\n",
           scene, size, size, E, target_stop_name(r.target.stopped_by), r.counters.iterations,
           r.target.estimate, t);
    TEST_ASSERT(r.target.stopped_by == TARGET_BY_TARGET, "%s: never reached E %g", scene, E);
    TEST_ASSERT(r.target.estimate <= E, "%s: stopped at estimate %g > E %g", scene,
                r.target.estimate, E);
    TEST_ASSERT(early == 0, "%s: %d trusted iterations at or below E went by", scene, early);
    TEST_ASSERT(r.counters.iterations >= TARGET_MIN_ITERATIONS, "%s: stopped at iteration %d", scene,
                r.counters.iterations);
    TEST_ASSERT(t <= TRACK * E, "%s: true error %g > %g E", scene, t, TRACK);
    render_free(&r);
    scene_free(&s);
    img_free(&ref);
}

/* The refusals (target.h), on images made up to sit just on either side
 * of each rule: a flat 64x64 image of value 1 whose variance gives an
 * estimate of 0.05 against E 0.1. */
static int made_up(struct target *t, int size, float value, int iterations, int photons_ran,
                   double found, double marked)
{
    struct img im, v;
    struct err e;
    struct target_evidence ev;
    size_t i, n = 3 * (size_t)size * (size_t)size;
    int stop;
    ev.iterations = iterations;
    ev.photons_ran = photons_ran;
    ev.photons_found = found;
    if (img_alloc(&im, size, size, &e) || img_alloc(&v, size, size, &e) ||
        target_init(t, 0.1, 0, 0, 0, 0, size, size, &e))
        return -1;
    for (i = 0; i < n; i++) {
        im.rgb[i] = value;
        /* the first `marked` share of the values negated: bars_variance's mark */
        v.rgb[i] = (float)((double)i < marked * (double)n ? -0.0025 : 0.0025) * value * value;
    }
    stop = target_update(t, &im, &v, &ev, 1.0);
    img_free(&im);
    img_free(&v);
    return stop;
}

static int refused(int size, int iterations, int photons_ran, double found, double marked)
{
    struct target t;
    int stop = made_up(&t, size, 1, iterations, photons_ran, found, marked);
    TEST_NEAR(t.estimate, 0.05, 1e-6, "the made-up estimate");
    return stop < 0 ? -1 : !stop;
}

/* A region no light reaches (mean 0): from the 8th iteration on, a reason
 * the CLI ends or warns on (its estimate never falls), not before. */
static void dark(void)
{
    struct target t;
    char text[128];
    int stop = made_up(&t, 64, 0, 7, 0, 0, 0);
    TEST_ASSERT(stop == 0 && t.why == TARGET_FEW_ITERATIONS && !t.withheld,
                "dark, 7 iterations: why %d, withheld %d", (int)t.why, t.withheld);
    stop = made_up(&t, 64, 0, 8, 0, 0, 0);
    TEST_ASSERT(stop == 0 && t.why == TARGET_DARK && t.withheld == 1 &&
                    t.withheld_why == TARGET_DARK,
                "dark, 8 iterations: stop %d, why %d, withheld %d", stop, (int)t.why, t.withheld);
    target_eta_text(&t, text, sizeof text);
    TEST_ASSERT(strcmp(text, "ETA ? (withheld: no light)") == 0, "dark: \"%s\"", text);
}

/* The ETA while the stop is withheld is not known (not 0: the estimate is
 * below E but may not stop); when the stop is trusted it is 0. */
static void eta_withheld(void)
{
    struct target t;
    char text[128];
    made_up(&t, 64, 1, 8, 1, 0, 0); /* 0.05 <= 0.1, no photon found */
    target_eta_text(&t, text, sizeof text);
    TEST_ASSERT(target_eta(&t) == -1 && strcmp(text, "ETA ? (withheld: no photons yet)") == 0,
                "withheld: ETA %g, \"%s\"", target_eta(&t), text);
    made_up(&t, 31, 1, 8, 1, 1, 0);
    target_eta_text(&t, text, sizeof text);
    TEST_ASSERT(target_eta(&t) == -1 && strcmp(text, "ETA ? (withheld: region too small)") == 0,
                "tiny: ETA %g, \"%s\"", target_eta(&t), text);
    TEST_ASSERT(made_up(&t, 64, 1, 8, 1, 1, 0) == 1, "trusted: stops");
    target_eta_text(&t, text, sizeof text);
    TEST_ASSERT(target_eta(&t) == 0 && strcmp(text, "ETA 0.0s") == 0, "trusted: ETA %g, \"%s\"",
                target_eta(&t), text);
}

static void refusals(void)
{
    TEST_ASSERT(refused(64, 8, 1, 1, 0) == 0, "a trusted estimate below E stops");
    TEST_ASSERT(refused(31, 8, 1, 1, 0) == 1, "a region under 32 pixels on a side does not");
    TEST_ASSERT(refused(32, 8, 1, 1, 0) == 0, "32 pixels on a side do");
    TEST_ASSERT(refused(64, 7, 1, 1, 0) == 1, "nor before the 8th iteration");
    TEST_ASSERT(refused(64, 8, 1, 0, 0) == 1, "nor before any photon was found");
    TEST_ASSERT(refused(64, 8, 0, 0, 0) == 0, "(unless no photon pass runs)");
    TEST_ASSERT(refused(64, 8, 1, 1, 0.55) == 1, "nor with most variance in marked pixels");
    TEST_ASSERT(refused(64, 8, 1, 1, 0.45) == 0, "less than half is fine");
}

/* The command line: --target-error stops the render there and says so in
 * --stats (error.stopped_by, error.checkpoints).  Only where $MCPM_BIN
 * names the program (make test; tools/ports/mutants.sh builds the tests alone). */
static void cli_stop(void)
{
    const char *bin = getenv("MCPM_BIN"), *tmp = getenv("MCPM_TMP");
    char cmd[1024], line[512];
    int target = 0, its = 0, ck = 0;
    FILE *p;
    if (!bin) {
        printf("# test_target: no $MCPM_BIN, the command-line check left out\n");
        return;
    }
    snprintf(cmd, sizeof cmd,
             "%s --quiet --size 64x64 --threads 2 --photons-deposit 781 --photons-emit 6250 "
             "--target-error 0.15 --iterations 300 --stats - -o %s/target.pfm scenes/cornell.scene",
             bin, tmp ? tmp : "/tmp");
    if (!(p = popen(cmd, "r"))) {
        TEST_ASSERT(0, "cannot run %s", cmd);
        return;
    }
    while (fgets(line, sizeof line, p)) {
        target += strcmp(line, "error.stopped_by=target\n") == 0;
        if (strncmp(line, "iterations=", 11) == 0)
            its = atoi(line + 11);
        ck += strncmp(line, "error.checkpoints=1:inf 2:", 26) == 0;
    }
    TEST_ASSERT(pclose(p) == 0, "%s failed", cmd);
    TEST_ASSERT(target == 1 && ck == 1 && its >= TARGET_MIN_ITERATIONS && its < 300,
                "--stats: stopped_by target %d, checkpoints %d, iterations %d", target, ck, its);
}

/* Bad uses of the options are bad input (exit 2), and a region too
 * small to stop on is one when nothing else would end the render. */
static void cli_refusals(void)
{
    static const char *const bad[] = {
        "--target-region 0,0,32,32",                     /* without --target-error */
        "--target-error 0.1 --target-region 0,0,32",     /* three numbers */
        "--target-error 0.1 --target-region 0,0,65,32",  /* past the 64x64 image */
        "--target-error 0.1 --target-region 8,8,8,40",   /* empty */
        "--target-error 0.1 --target-region 0,0,16,64",  /* 16 wide, no cap */
        "--target-error 0 --iterations 2",               /* E must be > 0 */
        "--balance sometimes --iterations 2",
    };
    const char *bin = getenv("MCPM_BIN"), *tmp = getenv("MCPM_TMP");
    char cmd[1024];
    size_t i;
    if (!bin)
        return;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int st;
        snprintf(cmd, sizeof cmd, "%s --quiet --size 64x64 %s -o %s/refused.pfm scenes/cornell.scene "
                 "2>/dev/null", bin, bad[i], tmp ? tmp : "/tmp");
        st = system(cmd);
        TEST_ASSERT(st != -1 && WIFEXITED(st) && WEXITSTATUS(st) == 2, "'%s': status %d, not 2",
                    bad[i], st);
    }
    snprintf(cmd, sizeof cmd, "%s --quiet --size 64x64 --target-error 0.1 --target-region "
             "0,0,16,64 --iterations 2 -o %s/refused.pfm scenes/cornell.scene 2>/dev/null", bin,
             tmp ? tmp : "/tmp");
    TEST_ASSERT(system(cmd) == 0, "a tiny region with a cap: a warning, and the render");
}

/* Run `cmd` with stderr to MCPM_TMP/target.err: the exit status (-1 if
 * it did not exit), stderr in err. */
static int run_err(const char *cmd, char *err, size_t n)
{
    const char *tmp = getenv("MCPM_TMP") ? getenv("MCPM_TMP") : "/tmp";
    char full[4096], path[512];
    size_t k = 0;
    FILE *f;
    int st;
    snprintf(path, sizeof path, "%s/target.err", tmp);
    snprintf(full, sizeof full, "%s 2>%s", cmd, path);
    st = system(full);
    err[0] = '\0';
    if ((f = fopen(path, "rb")) != NULL) {
        k = fread(err, 1, n - 1, f);
        fclose(f);
    }
    err[k] = '\0';
    return st != -1 && WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int count(const char *text, const char *word)
{
    int n = 0;
    for (; (text = strstr(text, word)) != NULL; text++)
        n++;
    return n;
}

/* A region no light reaches (the sky of floor_lamp.scene) can never meet
 * E: with no cap, bad input (exit 2, no image left); with one, a warning
 * once and the render to its cap.  The lit half is no such region.
 * `timeout` bounds the run where the refusal is missing. */
static void cli_dark(void)
{
    const char *bin = getenv("MCPM_BIN"), *tmp = getenv("MCPM_TMP") ? getenv("MCPM_TMP") : "/tmp";
    const char *limit = system("timeout 1 true 2>/dev/null") == 0 ? "timeout 20 " : "";
    char cmd[2048], out[256], err[4096];
    FILE *f;
    int rc;
    if (!bin)
        return;
    snprintf(out, sizeof out, "%s/dark_region.pfm", tmp);
    remove(out);
    snprintf(cmd, sizeof cmd, "%s%s --quiet --threads 2 --target-error 0.1 --target-region "
             "0,0,64,32 -o %s tests/objscene/floor_lamp.scene", limit, bin, out);
    rc = run_err(cmd, err, sizeof err);
    f = fopen(out, "rb");
    TEST_ASSERT(rc == 2 && strstr(err, "receives no light") && !f,
                "dark region, no cap: exit %d, image %s, \"%.300s\"", rc, f ? "left" : "none", err);
    if (f)
        fclose(f);
    snprintf(cmd, sizeof cmd, "%s%s --quiet --threads 2 --target-error 0.1 --target-region "
             "0,0,64,32 --iterations 12 --stats %s.txt -o %s tests/objscene/floor_lamp.scene",
             limit, bin, out, out);
    rc = run_err(cmd, err, sizeof err);
    TEST_ASSERT(rc == 0 && count(err, "receives no light") == 1,
                "dark region, --iterations 12: exit %d, warned %d times: \"%.300s\"", rc,
                count(err, "receives no light"), err);
    snprintf(cmd, sizeof cmd, "grep -q '^error.withheld_why=.*no light' %s.txt", out);
    TEST_ASSERT(system(cmd) == 0, "--stats: error.withheld_why names the missing light");
    snprintf(cmd, sizeof cmd, "%s%s --quiet --threads 2 --target-error 0.1 --target-region "
             "0,32,64,64 --iterations 12 -o %s tests/objscene/floor_lamp.scene", limit, bin, out);
    rc = run_err(cmd, err, sizeof err);
    TEST_ASSERT(rc == 0 && !strstr(err, "no light"), "the lit half: exit %d, \"%.300s\"", rc,
                err);
}

/* balance_decide's rule on numbers worked by hand: photon rays per PT ray
 * sqrt(V_ph R_ph / (V_pt R_pt)) where all of V_ph is photon noise (what
 * is not: test_shot.c), reached from what the last iterations spent, in
 * steps of sqrt(2) within the floors. */
static void balance_rule(void)
{
    struct balance b;
    struct balance_evidence ev = {8, 1, 4, 100, 100, 4};
    balance_init(&b, 1, 1000, 8000, 2);
    balance_decide(&b, &ev); /* want 2 photon rays per PT ray, spent 1: scale 2 */
    TEST_ASSERT(b.step == 2 && balance_emit(&b) == 16000 && balance_deposit(&b) == 2000,
                "scale 2: step %d emit %ld", b.step, balance_emit(&b));
    ev.iterations = 16; /* since then 100 PT rays, 200 photon rays; want sqrt(4 300/200) */
    ev.rays_pt = 200;
    ev.rays_ph = 300;
    balance_decide(&b, &ev); /* 2 x 2.449 / 2 = 2.449: step round(2 log2) = 3 */
    TEST_ASSERT(b.step == 3, "step %d, not 3", b.step);
    ev.iterations = 32;
    ev.rays_pt = 300;
    ev.rays_ph = 400;
    ev.v_ph = ev.v_shot = 1e12;
    balance_decide(&b, &ev);
    TEST_ASSERT(b.step == BALANCE_STEP_MAX, "the cap: step %d", b.step);
    ev.iterations = 64;
    ev.rays_pt = 400;
    ev.rays_ph = 500;
    ev.v_ph = ev.v_shot = 0; /* no photon evidence: keep the scale */
    balance_decide(&b, &ev);
    TEST_ASSERT(b.step == BALANCE_STEP_MAX && b.ndec == 4, "kept: step %d, %d decisions", b.step,
                b.ndec);
    TEST_ASSERT(!balance_due(&b, 7) && balance_due(&b, 8) && !balance_due(&b, 12) &&
                balance_due(&b, 16), "due at 8, 16, ...");
}

/* Part 3: --balance auto gives the same decisions, evidence and image for
 * 1 and 2 threads, and its decisions move the budget. */
static void balance_determinism(const char *scene, int size, int iters)
{
    struct render_opts o;
    struct scene s[2];
    struct render r[2];
    struct err e;
    int t, i, moved = 0, off = 0;
    for (t = 0; t < 2; t++) {
        opts(&o, size, t + 1);
        o.balance = 1;
        if (start(scene, &o, size, &s[t], &r[t])) {
            TEST_ASSERT(0, "%s: cannot set up", scene);
            return;
        }
        for (i = 0; i < iters; i++)
            render_iterate(&r[t], &e);
    }
    for (i = 0; i < r[0].bal.ndec; i++) {
        const struct balance_decision *d = &r[0].bal.dec[i];
        int before = i ? d[-1].spp : 2; /* --spp */
        moved += d->step != 0;
        /* spp moves only where the scale would leave its floors: a factor
         * of 2 is two steps, so it ends within one step of the floor */
        off += (d->spp > before && d->step > BALANCE_STEP_MIN + 1) ||
               (d->spp < before && d->step < BALANCE_STEP_MAX - 1);
    }
    TEST_ASSERT(off == 0, "%s: %d decisions moved spp with the scale inside its floors", scene,
                off);
    printf("# balance %s %dx%d, %d iterations: %d decisions, last scale %g\n", scene, size, size,
           iters, r[0].bal.ndec, balance_scale(&r[0].bal));
    TEST_ASSERT(r[0].bal.ndec >= 2 && moved > 0, "%s: %d decisions, %d moved", scene,
                r[0].bal.ndec, moved);
    TEST_ASSERT(memcmp(&r[0].bal, &r[1].bal, sizeof r[0].bal) == 0,
                "%s: the decisions differ between 1 and 2 threads", scene);
    TEST_ASSERT(memcmp(r[0].image.rgb, r[1].image.rgb, sizeof(float) * 3 * (size_t)size * size) == 0,
                "%s: the images differ between 1 and 2 threads", scene);
    for (t = 0; t < 2; t++) {
        render_free(&r[t]);
        scene_free(&s[t]);
    }
}

int main(void)
{
    static const char *const scenes[] = {"cornell", "glass_point", "ring", "shapes"};
    int quick = env_on("MCPM_TEST_QUICK"), full = env_on("MCPM_TARGET_FULL");
    int verbose = env_on("MCPM_TEST_VERBOSE") || full, size = full ? 256 : 64;
    int iters = full ? 64 : quick ? 16 : 32, k;
    for (k = 0; k < 4; k++) {
        double w;
        if (quick && k >= 2)
            break;
        w = tracking(scenes[k], size, iters, verbose);
        printf("# tracking %s %dx%d, iterations 8-%d: worst factor %.3f\n", scenes[k], size,
               size, iters, w);
        TEST_ASSERT(w >= 1 && w <= TRACK, "%s: the estimate is %.3f times off the true error",
                    scenes[k], w);
    }
    stop_rule("cornell", size, full ? 0.06 : 0.15);
    stop_rule("shapes", size, full ? 0.08 : 0.25);
    refusals();
    dark();
    eta_withheld();
    cli_stop();
    cli_dark();
    cli_refusals();
    balance_rule();
    balance_determinism("cornell", quick ? 32 : 64, 32);
    return TEST_REPORT("test_target");
}
