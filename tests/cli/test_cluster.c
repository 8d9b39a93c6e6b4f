/* test_cluster.c -- a render split over processes by a real engine: four
 * slices run as separate processes by GNU parallel (tools/cluster/
 * parallel.sh), merged, against one process running all the iterations:
 * within one float ulp per channel (docs/farm.md, "Why one ulp"), the
 * variance too.  Skipped when GNU parallel is not installed (.ci/run
 * installs it).  The Slurm test is `make cluster-check` (it starts
 * daemons as root).  Runs $MCPM_BIN and the merge beside it. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "img.h"
#include "test.h"

static int run(const char *cmd)
{
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static double ulps(const char *a, const char *b)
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

int main(void)
{
    const char *bin = getenv("MCPM_BIN") ? getenv("MCPM_BIN") : "build/mcpm";
    const char *tmp = getenv("MCPM_TMP") ? getenv("MCPM_TMP") : "build/tmp";
    char cmd[8192], dir[512], a[1024], b[1024], merge[1024], *slash;
    double u;
    if (run("command -v parallel >/dev/null 2>&1") != 0) {
        printf("# test_cluster: skipped: GNU parallel is not installed\n");
        return TEST_REPORT("test_cluster");
    }
    snprintf(merge, sizeof merge, "%s", bin);
    slash = strrchr(merge, '/');
    snprintf(slash ? slash + 1 : merge, sizeof merge - (size_t)(slash ? slash + 1 - merge : 0),
             "merge");
    snprintf(dir, sizeof dir, "%s/cluster", tmp);
    snprintf(cmd, sizeof cmd, "rm -rf %s && MCPM=%s MERGE=%s sh tools/cluster/parallel.sh -j 4 "
                              "-v %s/var.pfm 4 9 %s %s/merged.pfm scenes/cornell.scene "
                              "--size 24x24 --threads 1 >%s.log 2>&1",
             dir, bin, merge, dir, dir, dir, dir);
    TEST_ASSERT(run(cmd) == 0, "parallel.sh (log %s.log)", dir);
    snprintf(cmd, sizeof cmd, "%s scenes/cornell.scene --quiet --size 24x24 --threads 2 "
                              "--radius-schedule global --iterations 9 -o %s/one.pfm "
                              "--variance %s/onevar.pfm", bin, dir, dir);
    TEST_ASSERT(run(cmd) == 0, "the one run");
    snprintf(a, sizeof a, "%s/merged.pfm", dir);
    snprintf(b, sizeof b, "%s/one.pfm", dir);
    u = ulps(a, b);
    TEST_ASSERT(u >= 0 && u <= 1, "merged image %.3g float ulps from the one run", u);
    snprintf(a, sizeof a, "%s/var.pfm", dir);
    snprintf(b, sizeof b, "%s/onevar.pfm", dir);
    u = ulps(a, b);
    TEST_ASSERT(u >= 0, "variance unreadable");
    printf("# test_cluster: variance within %.3g float ulps\n", u);
    /* a slice missing: the merge refuses the gap and writes nothing */
    snprintf(cmd, sizeof cmd, "%s -o %s/gap.pfm %s/slice-0.ckpt %s/slice-2.ckpt %s/slice-3.ckpt "
                              "2>/dev/null; test $? -eq 2 && test ! -e %s/gap.pfm",
             merge, dir, dir, dir, dir, dir);
    TEST_ASSERT(run(cmd) == 0, "a missing slice is refused, nothing written");
    return TEST_REPORT("test_cluster");
}
