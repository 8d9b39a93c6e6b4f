/* test_ckpt.c -- checkpoints, resume and slices (src/ckpt.c,
 * src/render_ckpt.c, tools/user/merge.c), as a user meets them:
 *   - the bytes of a field are little-endian IEEE whatever the host;
 *   - a render stopped by --iterations, by SIGINT or by SIGKILL between
 *     checkpoints and resumed is bit-identical (image, AOV, --variance, the
 *     stats but for seconds.* and memory.*) to one uninterrupted run, for
 *     every --algo and --threads 1/2;
 *   - so is one of --balance auto stopped between its decisions, and one
 *     of --target-error with its error.* keys;
 *   - a truncated, corrupted, foreign-version, other-scene or
 *     other-options checkpoint is refused (and --iterations-range with
 *     --balance auto or --target-error), exit 2, the difference named,
 *     nothing written;
 *   - slices of the global schedule merged in any order give one file, and
 *     the image of one run over their union within one float ulp
 *     (docs/farm.md, "Why one ulp"); gaps and overlaps are refused.
 * Runs $MCPM_BIN and the merge beside it, scratch files in $MCPM_TMP.
 * MCPM_TEST_QUICK=1 (the sanitizer build): hybrid only. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "ckpt.h"
#include "img.h"
#include "sppm.h"
#include "test.h"

static const char *bin, *tmp;
static char merge[1024];

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static int run(const char *cmd)
{
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* Byte-identical files (0 if either is missing). */
static int same_file(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int ca = 0, cb = 0, same = fa && fb;
    while (same && (ca = getc(fa)) == (cb = getc(fb)) && ca != EOF)
        ;
    same = same && ca == cb;
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return same;
}

/* The stats file without its timings and memory: the deterministic keys. */
static void strip_stats(const char *in, const char *out)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "grep -v '^seconds\\.\\|^memory\\.' %s > %s", in, out);
    run(cmd);
}

static const char *aov_of(const char *algo)
{
    return strcmp(algo, "sppm") == 0 ? "ES*L" : "caustic";
}

/* One render into tmp/NAME.{pfm,var.pfm,aov.pfm,stats}; `extra` appended. */
static int render(const char *algo, const char *name, const char *extra)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd,
             "%s scenes/cornell.scene --quiet --photons-deposit 4000 --size 24x24 --algo %s -o %s/%s.pfm "
             "--variance %s/%s.var.pfm --aov %s/%s.aov.pfm=%s --stats %s/%s.stats %s "
             "2>%s/%s.err",
             bin, algo, tmp, name, tmp, name, tmp, name, aov_of(algo), tmp, name, extra, tmp,
             name);
    return run(cmd);
}

/* tmp/A.* and tmp/B.* hold the same image, variance, AOV and stats keys. */
static void check_same(const char *a, const char *b, int stats, const char *what)
{
    static const char *ext[] = {"pfm", "var.pfm", "aov.pfm"};
    char pa[1024], pb[1024];
    size_t i;
    for (i = 0; i < 3; i++) {
        snprintf(pa, sizeof pa, "%s/%s.%s", tmp, a, ext[i]);
        snprintf(pb, sizeof pb, "%s/%s.%s", tmp, b, ext[i]);
        TEST_ASSERT(same_file(pa, pb), "%s: %s .%s differs from the uninterrupted run", what, b,
                    ext[i]);
    }
    if (!stats)
        return;
    snprintf(pa, sizeof pa, "%s/%s.stats", tmp, a);
    snprintf(pb, sizeof pb, "%s/%s.stats.keys", tmp, a);
    strip_stats(pa, pb);
    snprintf(pa, sizeof pa, "%s/%s.stats", tmp, b);
    snprintf(pb, sizeof pb, "%s/%s.stats.keys", tmp, b);
    strip_stats(pa, pb);
    snprintf(pa, sizeof pa, "%s/%s.stats.keys", tmp, a);
    TEST_ASSERT(same_file(pa, pb), "%s: the stats of %s differ from the uninterrupted run", what,
                b);
}

/* Every double of a field is written as its IEEE bits, low byte first. */
static void test_bytes(void)
{
    char path[1024];
    double d[2] = {1.0, -2.5};
    uint64_t u = UINT64_C(0x0102030405060708);
    struct ckpt_field f[2] = {{"d", CKPT_F64, NULL, 2, 0}, {"u", CKPT_U64, NULL, 1, 0}};
    struct ckpt_head h;
    struct ckpt_file cf;
    struct err e;
    static const unsigned char one[8] = {0, 0, 0, 0, 0, 0, 0xf0, 0x3f};
    unsigned char buf[256];
    FILE *fp;
    size_t n = 0, i;
    int found = 0;
    f[0].p = d;
    f[1].p = &u;
    memset(&h, 0, sizeof h);
    strcpy(h.opts, "a=1\n");
    snprintf(path, sizeof path, "%s/bytes.ckpt", tmp);
    err_clear(&e);
    TEST_ASSERT(ckpt_write(path, &h, f, 2, &e) == 0, "write: %s", e.msg);
    if ((fp = fopen(path, "rb")) != NULL) {
        n = fread(buf, 1, sizeof buf, fp);
        fclose(fp);
    }
    for (i = 0; i + 8 <= n; i++)
        found += memcmp(buf + i, one, 8) == 0;
    TEST_ASSERT(found == 1, "1.0 as 00 00 00 00 00 00 f0 3f: found %d times", found);
    TEST_ASSERT(n > 16 && buf[n - 9] != 0x08, "sanity");
    d[0] = d[1] = 0;
    u = 0;
    TEST_ASSERT(ckpt_read(path, &cf, &e) == 0 && ckpt_get(&cf, f, 2, 1, &e) == 0, "read: %s",
                e.msg);
    TEST_ASSERT(d[0] == 1.0 && d[1] == -2.5 && u == UINT64_C(0x0102030405060708),
                "read back %g %g %llx", d[0], d[1], (unsigned long long)u);
    ckpt_file_free(&cf);
}

/* Stopped by --iterations 5, resumed to 10, for each --threads. */
static void test_resume(const char *algo)
{
    char extra[2048], what[64];
    int t;
    snprintf(what, sizeof what, "%s resume", algo);
    for (t = 1; t <= 2; t++) {
        snprintf(extra, sizeof extra, "--iterations 10 --threads %d", t);
        TEST_ASSERT(render(algo, t == 1 ? "full1" : "full2", extra) == 0, "%s full run", algo);
    }
    snprintf(extra, sizeof extra, "--iterations 5 --threads 1 --checkpoint %s/half.ckpt", tmp);
    TEST_ASSERT(render(algo, "half", extra) == 0, "%s first half", algo);
    for (t = 1; t <= 2; t++) {
        snprintf(extra, sizeof extra, "--iterations 10 --threads %d --resume %s/half.ckpt", t, tmp);
        TEST_ASSERT(render(algo, "resumed", extra) == 0, "%s resumed (threads %d)", algo, t);
        check_same(t == 1 ? "full1" : "full2", "resumed", t == 1, what);
    }
}

/* The key's line in tmp/NAME (empty if none). */
static void stat_line(const char *name, const char *key, char *out, size_t n)
{
    char path[1024];
    size_t k = strlen(key);
    FILE *f;
    out[0] = '\0';
    snprintf(path, sizeof path, "%s/%s", tmp, name);
    if ((f = fopen(path, "r")) == NULL)
        return;
    while (fgets(out, (int)n, f))
        if (strncmp(out, key, k) == 0 && out[k] == '=')
            break;
    if (strncmp(out, key, k) != 0 || out[k] != '=')
        out[0] = '\0';
    fclose(f);
}

/* Did a decision `ITERATION:SCALE:PT_SHARE:SPP:SHOT` of the list choose an
 * spp other than 2? */
static int spp_moved(const char *list)
{
    const char *p = list;
    while ((p = strchr(p, ':')) != NULL) {
        const char *q = strchr(p + 1, ':'), *r = q ? strchr(q + 1, ':') : NULL;
        if (!r)
            return 0;
        if (atoi(r + 1) != 2)
            return 1;
        p = strchr(r, ' ');
        if (!p)
            return 0;
    }
    return 0;
}

/* The state that steers the iterations to come: --balance auto decides
 * spp and the photon budget after 8 and 16 iterations (balance.h; on this
 * small box the PT part's variance is nearly all, so spp moves), so a render
 * stopped at 10 and resumed to 20 resumes past one decision and takes the
 * next; --target-error keeps the estimates behind its error.* keys.  The
 * stats are compared at one thread (the photon pass's rays.* count each
 * thread's last batch), the images at 1 and 2. */
static void test_steered(void)
{
    static const char *const how[] = {"--balance auto", "--target-error 0.0001"};
    static const char *const key[] = {"balance.decisions", "error.checkpoints"};
    char extra[2048], line[2][512];
    int i, t;
    for (i = 0; i < 2; i++) {
        snprintf(extra, sizeof extra, "--iterations 20 --threads 1 %s", how[i]);
        TEST_ASSERT(render("hybrid", "sfull", extra) == 0, "%s: the full run", how[i]);
        snprintf(extra, sizeof extra, "--iterations 10 --threads 1 %s --checkpoint %s/s.ckpt",
                 how[i], tmp);
        TEST_ASSERT(render("hybrid", "shalf", extra) == 0, "%s: the first half", how[i]);
        for (t = 2; t >= 1; t--) {
            snprintf(extra, sizeof extra, "--iterations 20 --threads %d %s --resume %s/s.ckpt", t,
                     how[i], tmp);
            TEST_ASSERT(render("hybrid", "sresumed", extra) == 0, "%s: resumed", how[i]);
            check_same("sfull", "sresumed", t == 1, how[i]);
        }
        stat_line("sfull.stats", key[i], line[0], sizeof line[0]);
        stat_line("sresumed.stats", key[i], line[1], sizeof line[1]);
        TEST_ASSERT(strchr(line[0], ' ') && strcmp(line[0], line[1]) == 0,
                    "%s: '%s' and, resumed, '%s'", how[i], line[0], line[1]);
        if (i == 0) /* the decisions moved spp off --spp 2: resumed past a change of spp */
            TEST_ASSERT(spp_moved(line[0]), "%s: spp never left 2 in '%s'", how[i], line[0]);
    }
}

/* --shading-normals off and --camera change the scene a checkpoint was
 * rendered from: its hash (ckpt_scene_hash) refuses the resume. */
static void test_scene_options(void)
{
    static const char *const other[] = {"--shading-normals off", "--camera 0,1,4,0,1,0,0,1,0,40"};
    char cmd[4096];
    int i;
    snprintf(cmd, sizeof cmd, "%s scenes/objdemo.scene --quiet --size 16x16 --photons-deposit 2000 "
                              "--iterations 2 -o %s/o.pfm --checkpoint %s/o.ckpt 2>/dev/null",
             bin, tmp, tmp);
    TEST_ASSERT(run(cmd) == 0, "the smooth-shaded checkpoint");
    for (i = 0; i < 2; i++) {
        snprintf(cmd, sizeof cmd, "%s scenes/objdemo.scene --quiet --size 16x16 --photons-deposit "
                                  "2000 --iterations 4 -o %s/o2.pfm --resume %s/o.ckpt %s "
                                  "2>%s/o.err && exit 0; grep -q 'another scene' %s/o.err && exit 2",
                 bin, tmp, tmp, other[i], tmp, tmp);
        TEST_ASSERT(run(cmd) == 2, "%s: resumed from a checkpoint of the scene without it", other[i]);
    }
}

/* Start a render in the background, a checkpoint after every iteration;
 * returns its pid. */
static pid_t start(void)
{
    pid_t pid = fork();
    if (pid == 0) {
        char cmd[4096];
        snprintf(cmd, sizeof cmd,
                 "exec %s scenes/cornell.scene --quiet --photons-deposit 4000 --size 48x48 -o %s/sig.pfm --iterations 100 "
                 "--threads 1 --checkpoint %s/sig.ckpt --checkpoint-every 0 2>/dev/null",
                 bin, tmp, tmp);
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    return pid;
}

static void nap(long ms)
{
    struct timespec ts;
    ts.tv_sec = ms / 1000;
    ts.tv_nsec = (ms % 1000) * 1000000L;
    nanosleep(&ts, NULL);
}

/* SIGINT, and SIGKILL, once the first checkpoint is there (so with most
 * of the 100 iterations still to go): the resumed image is the
 * uninterrupted one. */
static void test_signals(void)
{
    char sig[1024], cmd[4096], full[1024], ck[1024];
    int st, k, rc, i;
    pid_t pid;
    snprintf(sig, sizeof sig, "%s/sig.pfm", tmp);
    snprintf(full, sizeof full, "%s/sigfull.pfm", tmp);
    snprintf(ck, sizeof ck, "%s/sig.ckpt", tmp);
    snprintf(cmd, sizeof cmd, "%s scenes/cornell.scene --quiet --photons-deposit 4000 --size 48x48 -o %s "
                              "--iterations 100 --threads 1", bin, full);
    TEST_ASSERT(run(cmd) == 0, "the uninterrupted run");
    for (k = 0; k < 2; k++) {
        remove(ck);
        pid = start();
        for (i = 0; i < 6000 && !exists(ck); i++) /* up to a minute (sanitizers) */
            nap(10);
        kill(pid, k ? SIGKILL : SIGINT);
        waitpid(pid, &st, 0);
        rc = WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1;
        TEST_ASSERT(rc == (k ? 137 : 130), "%s: exit %d (the render ended before the signal?)",
                    k ? "SIGKILL" : "SIGINT", rc);
        TEST_ASSERT(exists(ck), "%s: no checkpoint", k ? "SIGKILL" : "SIGINT");
        snprintf(cmd, sizeof cmd, "%s scenes/cornell.scene --quiet --photons-deposit 4000 --size 48x48 -o %s "
                                  "--iterations 100 --threads 2 --resume %s", bin, sig, ck);
        TEST_ASSERT(run(cmd) == 0, "resume after %s", k ? "SIGKILL" : "SIGINT");
        TEST_ASSERT(same_file(sig, full), "resumed after %s: not the uninterrupted image",
                    k ? "SIGKILL" : "SIGINT");
    }
}

/* Refused checkpoints: exit 2, the difference named, nothing written. */
static void test_refused(void)
{
    static const struct {
        const char *setup, *args, *expect;
    } cases[] = {
        {"head -c 3000 C > X", "", "truncated"},
        {"cp C X && printf 'Z' | dd of=X bs=1 seek=2000 conv=notrunc 2>/dev/null", "", "corrupted"},
        {"cp C X && printf '\\007' | dd of=X bs=1 seek=8 conv=notrunc 2>/dev/null", "",
         "format version 7"},
        {"printf 'hello' > X", "", "not an mcpm checkpoint"},
        {"cp C X", "--spp 3", "written with spp=2, this render has spp=3"},
        {"cp C X", "--alpha 0.5", "written with alpha=0.7"},
        {"cp C X", "--iterations 2", "holds 4 iterations, more than the 2"},
        {"cp C X", "SCENE", "another scene"},
        {"cp C X", "--balance auto", "written with balance=fixed, this render has balance=auto"},
        {"cp C X", "--target-error 0.5 --target-region 0,0,16,16",
         "written with target_region=0,0,0,0"},
        {"cp C X", "--iterations-range 0:4 --radius-schedule global --balance auto",
         "--iterations-range cannot take --balance auto"},
        {"cp C X", "--iterations-range 0:4 --radius-schedule global --target-error 0.1",
         "no --target-error"},
    };
    char c[1024], x[1024], out[1024], cmd[8192], setup[4096], msg[4096];
    size_t i;
    snprintf(c, sizeof c, "%s/ref.ckpt", tmp);
    snprintf(x, sizeof x, "%s/bad.ckpt", tmp);
    snprintf(out, sizeof out, "%s/refused.pfm", tmp);
    snprintf(cmd, sizeof cmd, "%s scenes/cornell.scene --quiet --photons-deposit 4000 --size 24x24 -o %s/r.pfm "
                              "--iterations 4 --checkpoint %s", bin, tmp, c);
    TEST_ASSERT(run(cmd) == 0, "the checkpoint to spoil");
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *s = cases[i].setup, *p;
        size_t n = 0;
        FILE *f;
        for (p = s; *p && n + 1100 < sizeof setup; p++)
            n += (size_t)(*p == 'C' ? snprintf(setup + n, sizeof setup - n, "%s", c)
                          : *p == 'X' ? snprintf(setup + n, sizeof setup - n, "%s", x)
                                      : snprintf(setup + n, sizeof setup - n, "%c", *p));
        run(setup);
        remove(out);
        snprintf(cmd, sizeof cmd, "%s %s --quiet --photons-deposit 4000 --size 24x24 -o %s --iterations 8 "
                                  "--resume %s --checkpoint %s/w.ckpt %s 2>%s/refused.err",
                 bin, strcmp(cases[i].args, "SCENE") ? "scenes/cornell.scene" : "scenes/diffuse.scene",
                 out, x, tmp, strcmp(cases[i].args, "SCENE") ? cases[i].args : "", tmp);
        TEST_ASSERT(run(cmd) == 2, "case %u: exit status not 2", (unsigned)i);
        TEST_ASSERT(!exists(out), "case %u: an image was written", (unsigned)i);
        msg[0] = '\0';
        snprintf(setup, sizeof setup, "%s/refused.err", tmp);
        if ((f = fopen(setup, "r")) != NULL) {
            msg[fread(msg, 1, sizeof msg - 1, f)] = '\0';
            fclose(f);
        }
        TEST_ASSERT(strstr(msg, cases[i].expect) != NULL, "case %u: '%s' not in: %s",
                    (unsigned)i, cases[i].expect, msg);
    }
}

/* The largest distance in float ulps between two images (-1: unreadable;
 * img_difference). */
static double max_ulps(const char *a, const char *b)
{
    struct img ia, ib;
    struct img_diff d;
    struct err e;
    double u = -1;
    memset(&ia, 0, sizeof ia);
    memset(&ib, 0, sizeof ib);
    if (img_read_pfm(a, &ia, &e) == 0 && img_read_pfm(b, &ib, &e) == 0 &&
        img_difference(&ia, &ib, &d, &e) == 0)
        u = d.max_ulps;
    img_free(&ia);
    img_free(&ib);
    return u;
}

/* Four slices merged, in two orders, against one run over 0:8. */
static void test_slices(const char *algo)
{
    static const char *const ranges[] = {"0:2", "2:3", "3:6", "6:8"};
    char cmd[8192], extra[1024], a[1024], b[1024];
    double u;
    int i;
    snprintf(extra, sizeof extra, "--radius-schedule global --iterations 8 --threads 2");
    TEST_ASSERT(render(algo, "one", extra) == 0, "%s: one run", algo);
    for (i = 0; i < 4; i++) {
        snprintf(cmd, sizeof cmd, "%s scenes/cornell.scene --quiet --photons-deposit 4000 --size 24x24 --algo %s "
                                  "--variance %s/s.var.pfm --aov %s/s.aov.pfm=%s "
                                  "--radius-schedule global --iterations-range %s --threads 1 "
                                  "--checkpoint %s/slice%d.ckpt",
                 bin, algo, tmp, tmp, aov_of(algo), ranges[i], tmp, i);
        TEST_ASSERT(run(cmd) == 0, "%s: slice %s", algo, ranges[i]);
    }
    for (i = 0; i < 2; i++) {
        snprintf(cmd, sizeof cmd, "%s -o %s/m%d.pfm --variance %s/m%d.var.pfm --aov %s/m%d.aov.pfm "
                                  "--stats %s/m%d.stats %s/slice%d.ckpt %s/slice%d.ckpt "
                                  "%s/slice%d.ckpt %s/slice%d.ckpt",
                 merge, tmp, i, tmp, i, tmp, i, tmp, i, tmp, i ? 3 : 0, tmp, i ? 1 : 1, tmp,
                 i ? 0 : 2, tmp, i ? 2 : 3);
        TEST_ASSERT(run(cmd) == 0, "%s: merge %d", algo, i);
    }
    check_same("m0", "m1", 1, "merge order");
    snprintf(a, sizeof a, "%s/one.pfm", tmp);
    snprintf(b, sizeof b, "%s/m0.pfm", tmp);
    u = max_ulps(a, b);
    TEST_ASSERT(u >= 0 && u <= 1, "%s: merged image %.3g float ulps from one run", algo, u);
    snprintf(a, sizeof a, "%s/one.aov.pfm", tmp);
    snprintf(b, sizeof b, "%s/m0.aov.pfm", tmp);
    u = max_ulps(a, b);
    TEST_ASSERT(u >= 0 && u <= 1, "%s: merged AOV %.3g float ulps from one run", algo, u);
    snprintf(a, sizeof a, "%s/one.var.pfm", tmp);
    snprintf(b, sizeof b, "%s/m0.var.pfm", tmp);
    u = max_ulps(a, b);
    TEST_ASSERT(u >= 0 && u <= 1, "%s: merged variance %.3g float ulps from one run", algo, u);
    /* a merge of merges: 0:3 and 3:8 as slices, then their union */
    snprintf(cmd, sizeof cmd, "%s --checkpoint %s/ma.ckpt %s/slice0.ckpt %s/slice1.ckpt && "
                              "%s --checkpoint %s/mb.ckpt %s/slice3.ckpt %s/slice2.ckpt && "
                              "%s -o %s/mm.pfm %s/mb.ckpt %s/ma.ckpt",
             merge, tmp, tmp, tmp, merge, tmp, tmp, tmp, merge, tmp, tmp, tmp);
    TEST_ASSERT(run(cmd) == 0, "%s: a merge of merges", algo);
    snprintf(a, sizeof a, "%s/one.pfm", tmp);
    snprintf(b, sizeof b, "%s/mm.pfm", tmp);
    u = max_ulps(a, b);
    TEST_ASSERT(u >= 0 && u <= 1, "%s: merge of merges %.3g float ulps from one run", algo, u);
    snprintf(cmd, sizeof cmd, "%s -o %s/gap.pfm %s/slice0.ckpt %s/slice2.ckpt 2>%s/gap.err && "
                              "exit 9; grep -q 'leave a gap' %s/gap.err",
             merge, tmp, tmp, tmp, tmp, tmp);
    TEST_ASSERT(run(cmd) == 0, "%s: a gap is refused", algo);
    snprintf(cmd, sizeof cmd, "%s -o %s/gap.pfm %s/slice1.ckpt %s/slice1.ckpt 2>%s/gap.err && "
                              "exit 9; grep -q 'overlap' %s/gap.err",
             merge, tmp, tmp, tmp, tmp, tmp);
    TEST_ASSERT(run(cmd) == 0, "%s: an overlap is refused", algo);
}

/* A stats key's value from tmp/NAME (-1 if absent). */
static double stat_of(const char *name, const char *key)
{
    char path[1024], line[512];
    double v = -1;
    size_t n = strlen(key);
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", tmp, name);
    if ((f = fopen(path, "r")) == NULL)
        return -1;
    while (fgets(line, sizeof line, f))
        if (strncmp(line, key, n) == 0 && line[n] == '=')
            v = atof(line + n + 1);
    fclose(f);
    return v;
}

/* The global schedule shrinks the gather disk of pass i by
 * prod_{k<i} (k + alpha) / (k + 1) (0.340 at pass 50 for alpha 0.7): the
 * photons found per hitpoint in slice 49:50 over those of slice 0:1 is
 * that ratio where the photon density is flat across the disk; the box's
 * corners and the caustic tilt it by a few percent, so 15 %. */
static void test_global_shrinks(void)
{
    char cmd[4096];
    double f[2];
    int i;
    for (i = 0; i < 2; i++) {
        snprintf(cmd, sizeof cmd, "%s scenes/cornell.scene --quiet --photons-deposit 4000 --size 24x24 --algo sppm "
                                  "--radius-schedule global --iterations-range %s --checkpoint "
                                  "%s/g.ckpt --stats %s/g%d.stats",
                 bin, i ? "49:50" : "0:1", tmp, tmp, i);
        TEST_ASSERT(run(cmd) == 0, "global slice %d", i);
        snprintf(cmd, sizeof cmd, "g%d.stats", i);
        f[i] = stat_of(cmd, "gather.photons_found") / stat_of(cmd, "gather.hitpoints");
    }
    TEST_NEAR(f[1] / f[0], sppm_global_shrink(49, 0.7), 0.15 * sppm_global_shrink(49, 0.7),
              "photons found per hitpoint, pass 50 over pass 1");
}

int main(void)
{
    static const char *const algos[] = {"hybrid", "pt", "sppm"};
    const char *q = getenv("MCPM_TEST_QUICK");
    int i, nalgo = q && *q == '1' ? 1 : 3;
    char *slash;
    bin = getenv("MCPM_BIN") ? getenv("MCPM_BIN") : "build/mcpm";
    tmp = getenv("MCPM_TMP") ? getenv("MCPM_TMP") : "build/tmp";
    snprintf(merge, sizeof merge, "%s", bin);
    slash = strrchr(merge, '/');
    snprintf(slash ? slash + 1 : merge, sizeof merge - (size_t)(slash ? slash + 1 - merge : 0),
             "merge");
    test_bytes();
    test_global_shrinks();
    for (i = 0; i < nalgo; i++)
        test_resume(algos[i]);
    test_signals();
    test_refused();
    test_steered();
    test_scene_options();
    for (i = 0; i < nalgo; i++)
        test_slices(algos[i]);
    return TEST_REPORT("test_ckpt");
}
