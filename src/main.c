/* main.c -- the mcpm command line: parse argv, call the library, print
 * errors, choose exit codes.  Nothing else lives here.
 *
 * Exit status: 0 done; 1 a runtime failure (an output could not be
 * written, out of memory); 2 bad input (options, scene file, expressions:
 * printed as `file:line: message`, nothing written); 130 interrupted by
 * SIGINT/SIGTERM after finishing the current iteration and writing the
 * image and stats (at once, nothing written, if it came while the outputs
 * were checked).  The signal flag and the terminal check are sys.c's.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "materials.h"
#include "parse.h"
#include "sys.h"

static void print_err(const struct err *e)
{
    char buf[ERR_MSG_MAX + ERR_FILE_MAX + 32];
    err_format(e, buf, sizeof buf);
    /* A message tied to no file is mcpm's own: say who speaks. */
    fprintf(stderr, "%s%s\n", e->file[0] ? "" : "mcpm: ", buf);
}

/* The readers' warnings, one line per kind: `file:line: warning: message`,
 * with how often that kind occurred.  Printed even with --quiet: they say
 * the image is not exactly what the files describe. */
static void print_warnings(const struct err_warnings *w)
{
    int i;
    for (i = 0; i < w->n; i++) {
        const struct err *a = &w->at[i];
        if (a->file[0] && a->line > 0)
            fprintf(stderr, "%s:%d: ", a->file, a->line);
        else
            fprintf(stderr, "%s: ", a->file[0] ? a->file : "mcpm");
        fprintf(stderr, "warning: %s", a->msg);
        if (w->count[i] > 1)
            fprintf(stderr, " (%d times)", w->count[i]);
        fputc('\n', stderr);
    }
    if (w->dropped)
        fprintf(stderr, "mcpm: warning: %d more warnings of other kinds\n", w->dropped);
}

/* The variance image into an opened output.  A .pfm keeps the sign that
 * marks an untrusted error bar (docs/error-bars.md); an 8-bit file cannot,
 * and its clamp would write those pixels as 0, an exact pixel, so it gets
 * the magnitudes. */
static int write_variance(const struct render *r, const char *name, struct io_out *o,
                          struct err *e)
{
    struct img mag;
    size_t i, n = (size_t)r->variance.w * (size_t)r->variance.h * 3;
    int rc;
    if (img_name_is_pfm(name))
        return img_write_named(&r->variance, name, o, e);
    if (img_alloc(&mag, r->variance.w, r->variance.h, e)) {
        io_out_abort(o);
        return -1;
    }
    for (i = 0; i < n; i++)
        mag.rgb[i] = (float)fabs((double)r->variance.rgb[i]);
    rc = img_write_named(&mag, name, o, e);
    img_free(&mag);
    return rc;
}

/* -o, each --aov, --variance, --stats (and, to be checked only,
 * --checkpoint); `file` drops an image's FORMAT:, `aov` is an AOV's index. */
struct outputs {
    const char *opt[PT_MAX_AOV + 4], *path[PT_MAX_AOV + 4], *file[PT_MAX_AOV + 4];
    int aov[PT_MAX_AOV + 4];
    int n;
};

static void add_output(struct outputs *l, const char *opt, const char *path, int aov)
{
    l->opt[l->n] = opt;
    l->file[l->n] = strcmp(opt, "--stats") && strcmp(opt, "--checkpoint") ? img_file_part(path)
                                                                          : path;
    l->aov[l->n] = aov;
    l->path[l->n++] = path;
}

static void list_outputs(const struct cli *c, int with_stats, struct outputs *l)
{
    int i;
    l->n = 0;
    if (c->out) /* a slice writes its image only when asked */
        add_output(l, "-o", c->out, -1);
    for (i = 0; i < c->ro.naov; i++)
        add_output(l, "--aov", c->aov_path[i], i);
    if (c->variance)
        add_output(l, "--variance", c->variance, -1);
    if (with_stats && c->stats)
        add_output(l, "--stats", c->stats, -1);
}

/* Before the scene is read: two outputs naming one file or stream, or an
 * output naming the scene, are bad input (exit 2), and each output must be
 * creatable (exit 1), so an unwritable path is reported now rather than
 * after hours of rendering.  Returns -1 to continue, or an exit status. */
static int check_outputs(const struct cli *c)
{
    struct outputs l;
    struct err e;
    int i, j;
    list_outputs(c, 1, &l);
    if (c->checkpoint)
        add_output(&l, "--checkpoint", c->checkpoint, -1);
    for (i = 0; i < l.n; i++) {
        if (io_same_file(l.file[i], c->scene)) {
            fprintf(stderr, "mcpm: %s '%s' is the scene file\n", l.opt[i], l.path[i]);
            return 2;
        }
        for (j = 0; j < i; j++)
            if (io_same_file(l.file[j], l.file[i])) {
                fprintf(stderr, "mcpm: %s '%s' and %s '%s' name the same file\n", l.opt[j],
                        l.path[j], l.opt[i], l.path[i]);
                return 2;
            }
    }
    for (i = 0; i < l.n; i++) {
        err_clear(&e);
        if (io_check_writable(l.file[i], &e)) {
            fprintf(stderr, "mcpm: %s '%s': %s\n", l.opt[i], l.path[i], e.msg);
            return 1;
        }
    }
    return -1;
}

/* Write the image, the AOVs and (stats_seconds >= 0) the stats: the files
 * each to its temporary, renamed only when all were written, so a failed
 * write leaves the previous files and no half set; then (not in a preview,
 * stats_seconds < 0) the streams, which cannot be taken back, so a reader
 * of one finds the files in place.  (The renames are one by one: one
 * failing after others succeeded is reported but not undone.)  0, or
 * prints and -1. */
static int write_outputs(const struct cli *c, const struct render *r, double stats_seconds)
{
    struct outputs l;
    struct io_out o[PT_MAX_AOV + 3];
    struct err e;
    int i, k, bad = -1, streams;
    list_outputs(c, stats_seconds >= 0, &l);
    err_clear(&e);
    memset(o, 0, sizeof o);
    for (streams = 0; streams < 1 + (stats_seconds >= 0) && bad < 0; streams++) {
        for (i = 0; i < l.n && bad < 0; i++)
            if (io_is_stream(l.file[i]) == streams &&
                (io_out_open(&o[i], l.file[i], &e) ||
                 (strcmp(l.opt[i], "--stats") == 0 ? render_write_stats_to(r, &o[i], stats_seconds, &e)
                  : strcmp(l.opt[i], "--variance") == 0 ? write_variance(r, l.path[i], &o[i], &e)
                  : img_write_named(l.aov[i] < 0 ? &r->image : &r->aov_image[l.aov[i]], l.path[i], &o[i], &e))))
                bad = i;
        for (k = 0; k < l.n && bad < 0; k++) /* a stream's commit only closes it */
            if (io_is_stream(l.file[k]) == streams && io_out_commit(&o[k], &e))
                bad = k;
    }
    if (bad < 0)
        return 0;
    for (k = 0; k < l.n; k++)
        io_out_abort(&o[k]);
    fprintf(stderr, "mcpm: %s '%s': %s\n", l.opt[bad], l.path[bad], e.msg);
    return -1;
}

/* The bar's share done: of the iterations, the time, or (with a target
 * and an ETA) the time to E, whichever is furthest. */
static double progress_share(const struct cli *c, const struct render *r, double elapsed)
{
    double frac = c->iterations ? (double)r->counters.iterations / c->iterations : 0;
    double eta = target_eta(&r->target);
    if (c->time_limit > 0 && elapsed / c->time_limit > frac)
        frac = elapsed / c->time_limit;
    if (c->ro.target_error > 0 && eta >= 0 && elapsed / (elapsed + eta) > frac)
        frac = eta > 0 ? elapsed / (elapsed + eta) : 1;
    return frac > 1 ? 1 : frac;
}

static void progress(const struct cli *c, const struct render *r, double elapsed)
{
    double frac = progress_share(c, r, elapsed);
    int i, bar = 30, fill = (int)(frac * bar);
    char eta[96];
    fprintf(stderr, "\r[");
    for (i = 0; i < bar; i++)
        fputc(i < fill ? '#' : ' ', stderr);
    fprintf(stderr, "] %3d%%  iteration %d  %.1fs", (int)(frac * 100), r->counters.iterations, elapsed);
    target_eta_text(&r->target, eta, sizeof eta);
    if (c->ro.target_error > 0)
        fprintf(stderr, "  error %.3g -> %g  %s ", r->target.estimate, c->ro.target_error, eta);
    else
        fprintf(stderr, "  ETA %.1fs ", frac > 0 ? elapsed * (1 - frac) / frac : 0);
    fflush(stderr);
}

/* The checkpoint, if asked for; 0, or prints and -1. */
static int save_checkpoint(const struct cli *c, const struct render *r)
{
    struct err e;
    err_clear(&e);
    if (!c->checkpoint || render_checkpoint(r, c->checkpoint, &e) == 0)
        return 0;
    fprintf(stderr, "mcpm: --checkpoint '%s': %s\n", c->checkpoint, e.msg);
    return -1;
}

/* Said once: the estimate reached E but is known to be wrong there
 * (target.h), so the render goes on. */
static void note_withheld(const struct render *r, int *said)
{
    if (*said || !r->target.withheld || r->target.withheld_why == TARGET_DARK) /* check_dark's */
        return;
    fprintf(stderr, "%smcpm: note: estimated error %.3g <= %g at iteration %d, not stopping: %s\n",
            sys_stderr_is_terminal() ? "\n" : "", r->target.estimate, r->target.error,
            r->target.iterations, target_why_text(r->target.withheld_why));
    *said = 1;
}

/* A region no light reached (target.h) never meets the target: with no
 * cap that is bad input (2, nothing written); with one, a warning once
 * and the render goes on to its cap.  0 to go on. */
static int check_dark(const struct cli *c, const struct render *r, int *warned)
{
    int capped = c->iterations || c->time_limit > 0;
    if (r->target.why != TARGET_DARK || *warned)
        return 0;
    fprintf(stderr, "%smcpm: %s--target-error: the region %d,%d,%d,%d receives no light (its mean "
                    "is 0 after %d iterations): it will not stop the render%s\n",
            !c->quiet && sys_stderr_is_terminal() ? "\n" : "", capped ? "warning: " : "",
            r->target.x0, r->target.y0, r->target.x1, r->target.y1, r->target.iterations,
            capped ? "" : "; choose a lit region, or give --time or --iterations");
    *warned = 1;
    return capped ? 0 : 2;
}

/* Iterate until the target error, the iteration count or the time is
 * reached, or a signal came.  At least one iteration always completes
 * (unless a resumed checkpoint holds them all), so an interrupted render
 * still leaves a real image.  0, 1 on an error, 2 for a target no light
 * lets it reach (check_dark). */
static int render_loop(const struct cli *c, struct render *r, double t0)
{
    struct err e;
    double last_preview = t0, last_ckpt = t0;
    int show = !c->quiet && sys_stderr_is_terminal(), said = c->quiet, dark = 0;
    err_clear(&e);
    while (r->target.stopped_by != TARGET_BY_TARGET &&
           (!c->iterations || r->counters.iterations < c->iterations)) {
        double now;
        if (render_iterate(r, &e)) {
            print_err(&e);
            return 1;
        }
        now = sched_seconds();
        if (show)
            progress(c, r, now - t0);
        if (check_dark(c, r, &dark))
            return 2;
        note_withheld(r, &said);
        if (r->target.stopped_by == TARGET_BY_TARGET || sys_interrupted())
            break;
        if (c->iterations && r->counters.iterations >= c->iterations) {
            target_finish(&r->target, TARGET_BY_ITERATIONS);
            break;
        }
        if (c->time_limit > 0 && now - t0 >= c->time_limit) {
            target_finish(&r->target, TARGET_BY_TIME);
            break;
        }
        if (c->preview > 0 && now - last_preview >= c->preview) {
            if (write_outputs(c, r, -1))
                return 1;
            last_preview = now;
        }
        if (c->checkpoint && now - last_ckpt >= c->checkpoint_every) {
            if (save_checkpoint(c, r))
                return 1;
            last_ckpt = now;
        }
    }
    if (show)
        fprintf(stderr, "\n");
    return 0;
}

/* --resume: load the checkpoint into r (render_init done).  -1 to go on,
 * or the exit status (2: refused, nothing written; 1: out of memory). */
static int resume(const struct cli *c, struct render *r)
{
    struct err e;
    err_clear(&e);
    if (render_resume(r, c->resume, &e)) {
        print_err(&e);
        return e.oom ? 1 : 2;
    }
    if (c->iterations && r->counters.iterations > c->iterations) {
        fprintf(stderr, "mcpm: --resume '%s': the checkpoint holds %d iterations, more than "
                        "the %d asked for\n", c->resume, r->counters.iterations, c->iterations);
        return 2;
    }
    return -1;
}

/* The scene as the options amend it (--size, --camera), its warnings
 * printed; --materials prints the material table and ends the run (0, or
 * 1 if stdout failed); a scene nothing lights is refused (2).  -1 to go
 * on. */
static int amend_scene(const struct cli *c, struct scene *s, struct err *e)
{
    if (c->flat)
        scene_drop_normals(s);
    if (c->size_w) {
        s->width = c->size_w;
        s->height = c->size_h;
    }
    if (c->have_camera) {
        s->camera = c->camera;
        s->has_camera = 1;
        err_warning_forget(&s->warnings, "camera"); /* no default camera used */
    }
    print_warnings(&s->warnings);
    if (c->materials)
        return materials_write(s, c->scene, stdout) || fflush(stdout) ? 1 : 0;
    if (parse_check_light(s, c->scene, e)) {
        print_err(e);
        return 2;
    }
    return -1;
}

/* A region too small for the error bars cannot stop the render: with no
 * cap it would never end, so that is bad input; with one, a warning. */
static int check_target(const struct cli *c, const struct render *r)
{
    const struct target *t = &r->target;
    if (!(c->ro.target_error > 0) ||
        (t->x1 - t->x0 >= TARGET_MIN_EDGE && t->y1 - t->y0 >= TARGET_MIN_EDGE))
        return 0;
    fprintf(stderr, "mcpm: %s--target-error: the region is %dx%d pixels, under %dx%d, where the "
                    "error bars are too small (docs/error-bars.md): it will not stop the render%s\n",
            c->iterations || c->time_limit > 0 ? "warning: " : "", t->x1 - t->x0, t->y1 - t->y0,
            TARGET_MIN_EDGE, TARGET_MIN_EDGE,
            c->iterations || c->time_limit > 0 ? "" : "; give --time or --iterations");
    return c->iterations || c->time_limit > 0 ? 0 : 2;
}

int main(int argc, char **argv)
{
    struct cli c;
    struct scene s;
    struct render r;
    struct err e;
    double t0 = sched_seconds();
    int rc = cli_parse(&c, argc, argv);
    if (rc < 0) /* before the outputs are probed, so a signal only sets the flag */
        sys_interrupt_catch();
    if (rc >= 0 || (!c.materials && (rc = check_outputs(&c)) >= 0) ||
        (rc = sys_interrupted() ? 130 : -1) >= 0)
        return rc;
    err_clear(&e);
    scene_init(&s);
    if (parse_scene_file(c.scene, &s, &e)) {
        print_err(&e);
        scene_free(&s);
        return e.oom ? 1 : 2; /* out of memory is not bad input */
    }
    if ((rc = amend_scene(&c, &s, &e)) >= 0) {
        scene_free(&s);
        return rc;
    }
    if (render_init(&r, &s, &c.ro, &e)) {
        print_err(&e);
        render_free(&r);
        scene_free(&s);
        return e.oom ? 1 : 2;
    }
    if ((rc = check_target(&c, &r)) != 0) {
        render_free(&r);
        scene_free(&s);
        return rc;
    }
    if (!c.quiet) {
        fprintf(stderr, "mcpm: %s, %dx%d, %d thread(s); passes: %s (%s)\n",
                render_algo_name(c.ro.algo), s.width, s.height, c.ro.threads, r.an.passes,
                r.an.why);
    }
    if (r.an.warning[0])
        fprintf(stderr, "mcpm: warning: %s\n", r.an.warning);
    if (c.resume && (rc = resume(&c, &r)) >= 0) {
        render_free(&r);
        scene_free(&s);
        return rc;
    }
    rc = render_loop(&c, &r, t0);
    if (pt_imprecise_warning(&r.counters.pt, e.msg, sizeof e.msg))
        fprintf(stderr, "mcpm: warning: %s\n", e.msg);
    if (rc == 0 && (write_outputs(&c, &r, sched_seconds() - t0) || save_checkpoint(&c, &r)))
        rc = 1;
    if (rc == 0 && sys_interrupted())
        rc = 130;
    render_free(&r);
    scene_free(&s);
    return rc;
}
