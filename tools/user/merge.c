/* merge.c -- join slices of one render into the image of their union.
 *
 *   build/merge -o OUT [--aov FILE]... [--variance V] [--stats S]
 *               [--checkpoint C] [--threads N] [--expect REF.pfm] SLICE...
 *
 * Each SLICE is a file `mcpm --iterations-range A:B --checkpoint SLICE`
 * wrote (or a checkpoint; docs/farm.md).  The slices, in any order, must
 * be of one scene and one set of options and cover consecutive ranges with
 * neither gap nor overlap; they are summed in order of their first
 * iteration, so any order of the arguments writes the same bytes, and the
 * image is that of one run over the union within one float ulp (the
 * double sums are associated differently: docs/farm.md, "Why one ulp").
 * --aov FILE names the slices' i-th AOV (in the order they were given to
 * mcpm), --checkpoint C writes the union as one slice again, so merges
 * can be merged.  --expect REF.pfm (after writing) compares the union's
 * image with REF, one run over the same iterations, and exits 3 when a
 * channel differs by more than one float ulp.  Needs neither the scene nor mcpm.  Exit 0, 1 (a write
 * or memory failure), 2 (bad usage or a refused slice: nothing written).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render.h"

#define MERGE_MAX_OUT (PT_MAX_AOV + 3)

static int usage(const char *why)
{
    fprintf(stderr, "merge: %s\nusage: merge -o OUT [--aov FILE]... [--variance V] "
                    "[--stats S] [--checkpoint C] [--threads N] [--expect REF.pfm] SLICE...\n", why);
    return 2;
}

struct merge_args {
    const char *out, *variance, *stats, *checkpoint, *expect;
    const char *aov[PT_MAX_AOV];
    int naov, threads, nslices;
    const char **slices;
};

static int parse(struct merge_args *a, int argc, char **argv)
{
    int i;
    memset(a, 0, sizeof *a);
    a->threads = 1;
    a->slices = (const char **)argv;
    for (i = 1; i < argc; i++) {
        const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (o[0] != '-') {
            a->slices[a->nslices++] = o;
            continue;
        }
        if (!v)
            return usage("an option without its value");
        if (strcmp(o, "-o") == 0)
            a->out = v;
        else if (strcmp(o, "--variance") == 0)
            a->variance = v;
        else if (strcmp(o, "--stats") == 0)
            a->stats = v;
        else if (strcmp(o, "--checkpoint") == 0)
            a->checkpoint = v;
        else if (strcmp(o, "--expect") == 0)
            a->expect = v;
        else if (strcmp(o, "--aov") == 0 && a->naov < PT_MAX_AOV)
            a->aov[a->naov++] = v;
        else if (strcmp(o, "--threads") == 0 && atoi(v) >= 1 && atoi(v) <= SCHED_MAX_THREADS)
            a->threads = atoi(v);
        else
            return usage("unknown option or bad value");
        i++;
    }
    if (!a->out && !a->checkpoint)
        return usage("no output (-o or --checkpoint)");
    return a->nslices ? 0 : usage("no slice given");
}

/* Write every output to its temporary, then rename them all. */
static int write_all(const struct merge_args *a, const struct render *r, double seconds)
{
    struct io_out o[MERGE_MAX_OUT];
    struct err e;
    int n = 0, i, bad = 0;
    err_clear(&e);
    memset(o, 0, sizeof o);
    if (a->out && !(bad = io_out_open(&o[n], img_file_part(a->out), &e) ||
                          img_write_named(&r->image, a->out, &o[n], &e)))
        n++;
    for (i = 0; i < a->naov && !bad; i++)
        if (!(bad = io_out_open(&o[n], img_file_part(a->aov[i]), &e) ||
                    img_write_named(&r->aov_image[i], a->aov[i], &o[n], &e)))
            n++;
    if (a->variance && !bad &&
        !(bad = io_out_open(&o[n], img_file_part(a->variance), &e) ||
                img_write_named(&r->variance, a->variance, &o[n], &e)))
        n++;
    if (a->stats && !bad &&
        !(bad = io_out_open(&o[n], a->stats, &e) || render_write_stats_to(r, &o[n], seconds, &e)))
        n++;
    for (i = 0; i < n && !bad; i++)
        bad = io_out_commit(&o[i], &e);
    if (!bad)
        return 0;
    for (i = 0; i < MERGE_MAX_OUT; i++)
        io_out_abort(&o[i]);
    fprintf(stderr, "merge: %s\n", e.msg);
    return 1;
}

/* --expect: within one float ulp of ref, channel by channel?  0, or 3. */
static int expect(const struct render *r, const char *ref)
{
    struct img im;
    struct img_diff d;
    struct err e;
    memset(&im, 0, sizeof im);
    err_clear(&e);
    if (img_read_pfm(ref, &im, &e) || img_difference(&r->image, &im, &d, &e)) {
        fprintf(stderr, "merge: --expect '%s': %s\n", ref, e.msg);
        img_free(&im);
        return 3;
    }
    img_free(&im);
    printf("merge: the union's image is within %.3g float ulp of '%s'\n", d.max_ulps, ref);
    return d.max_ulps <= 1 ? 0 : 3;
}

int main(int argc, char **argv)
{
    struct merge_args a;
    struct render r;
    struct err e;
    double t0 = sched_seconds();
    int rc = parse(&a, argc, argv);
    if (rc)
        return rc;
    err_clear(&e);
    if (render_merge(&r, a.slices, a.nslices, a.threads, &e)) {
        fprintf(stderr, "merge: %s\n", e.msg);
        render_free(&r);
        return e.oom ? 1 : 2;
    }
    if (a.naov > r.opt.naov || (a.variance && !r.opt.variance)) {
        fprintf(stderr, "merge: the slices hold %d AOVs and %s variance\n", r.opt.naov,
                r.opt.variance ? "a" : "no");
        render_free(&r);
        return 2;
    }
    rc = write_all(&a, &r, sched_seconds() - t0);
    if (rc == 0 && a.checkpoint && render_checkpoint(&r, a.checkpoint, &e)) {
        fprintf(stderr, "merge: %s\n", e.msg);
        rc = 1;
    }
    if (rc == 0 && a.expect)
        rc = expect(&r, a.expect);
    render_free(&r);
    return rc;
}
