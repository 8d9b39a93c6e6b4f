/* test_identity.c -- every output byte of small renders is what it was.
 *
 * Reshaping the code (moving functions between modules, renaming, splitting
 * files) must not change a single bit of what mcpm writes.  This test
 * renders the four scenes that have references in scenes/ref/ with each of
 * the three algorithms, small (32x32, 3 iterations, 2,000 photons) but with
 * every output on: the image, the variance file (--variance), two AOVs
 * (--aov; the photon subspace and a part without it) and --stats.  It hashes
 * each file (64-bit FNV-1a) and compares the hashes with the table below.
 * Of the stats file it hashes the keys a render determines: every line but
 * seconds.*, memory.*, threads, and the rays the photon and pilot passes
 * traced (rays.photon, rays.pilot and their share of rays.traced count the
 * batches traced past the budget too, so they grow with the thread count;
 * docs/algorithm.md, "Determinism under a budget").
 *
 * The table holds float renders: PFM bytes are little-endian on every
 * host, and a build with FLT_EVAL_METHOD 0, -ffp-contract=off and mcpm's
 * own sine, cosine and tangent (src/rmath.c) gives the same bits on any
 * compiler, thread count and libm (docs/porting.md, "Float
 * reproducibility").  A REAL=double build renders other bits, and an
 * excess-precision build (FLT_EVAL_METHOD != 0) too: there the test says
 * "skipped" and checks nothing.  tools/ports/cross.sh, tools/ports/windows.sh and
 * tools/ports/baremetal.sh compare other architectures' and libms' renders with
 * the native ones.
 *
 * A change that is meant to change images regenerates the table and says
 * so in its commit: MCPM_IDENTITY_PRINT=1 build/test_identity prints the
 * rows from the build it runs.  Runs $MCPM_BIN (default build/mcpm) from the
 * repository root with scratch files in $MCPM_TMP (default build/tmp). */
#include <float.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "test.h"

/* One render's hashes: image, variance, AOV 1, AOV 2, stats. */
enum { ID_IMAGE, ID_VARIANCE, ID_AOV1, ID_AOV2, ID_STATS, ID_N };
static const char *const id_what[ID_N] = {"image", "variance", "aov1", "aov2", "stats"};

struct id_row {
    const char *scene, *algo;
    uint64_t h[ID_N];
};

/* Generated at commit 5f4585d (gcc 12, x86-64, REAL=float); the stats
 * column again at main 850b221, whose --stats has the materials.* keys
 * (the image, variance and AOV columns are 5f4585d's). */
static const struct id_row id_table[] = {
    {"cornell", "pt", {0xc9add8047a2eb499u, 0x4f2a0688aaf7b1b4u, 0xa4b35c0db88ccaf7u, 0xb1aa1f20a6326b07u, 0x452e80f501742e69u}},
    {"cornell", "sppm", {0x12560388487245acu, 0xb72abdea7bfa8303u, 0x0bfba7fca495f63bu, 0x7bbfe2fabcb55171u, 0x428d183904962553u}},
    {"cornell", "hybrid", {0xb9be5ca4fa2fce48u, 0x10ecadefe9d12ba6u, 0x2dedadfd213e67e5u, 0xb1aa1f20a6326b07u, 0x9206225839c9682fu}},
    {"glass_point", "pt", {0x65175fd30bdbc889u, 0x65175fd30bdbc889u, 0x65175fd30bdbc889u, 0x65175fd30bdbc889u, 0x0bbf30e21b513634u}},
    {"glass_point", "sppm", {0xcf2e56d247cc1fe5u, 0xd79be972f80cc639u, 0xcf2e56d247cc1fe5u, 0x65175fd30bdbc889u, 0x69c4a581ff7519d4u}},
    {"glass_point", "hybrid", {0xfb9b7efb50846bf5u, 0x08eb738a117189dbu, 0xfb9b7efb50846bf5u, 0x65175fd30bdbc889u, 0xea2c169090b5daafu}},
    {"ring", "pt", {0x87781700c080a922u, 0xccfa955a99ef5338u, 0xed4d7ca7a244909cu, 0x084543edadd391b3u, 0x6085999a930f9a0au}},
    {"ring", "sppm", {0x0e89b051b0a8845au, 0x32a39941ec3690e5u, 0x0e89b051b0a8845au, 0x65175fd30bdbc889u, 0xb63593a1881b4405u}},
    {"ring", "hybrid", {0x75e01b06dc070b05u, 0xa2aae077f7c12babu, 0x5b02b7a5abca9d31u, 0x084543edadd391b3u, 0xc6aaaaf8e76914c5u}},
    {"shapes", "pt", {0x73a6b1d158b45a90u, 0x6e93bcfec686cea9u, 0xeb06ced8bc31cf24u, 0xe48294b43a7f8ec4u, 0xf072922e15d53416u}},
    {"shapes", "sppm", {0x8374346319919dd2u, 0x4664ad92cf002f52u, 0x4037c7c227bc7f0eu, 0xa84bf3a6c30b4e8du, 0x986d5aa5a4701ccdu}},
    {"shapes", "hybrid", {0xda7a515fa29bdc40u, 0x0838756070ae983eu, 0x3ea21901db2508f5u, 0xe48294b43a7f8ec4u, 0x8451a970c44d3525u}},
};

/* 64-bit FNV-1a of n bytes, continuing from h. */
static uint64_t fnv(uint64_t h, const unsigned char *p, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211u;
    }
    return h;
}

#define FNV_START 14695981039346656037u

/* Hash of a whole file; 0 if it cannot be read. */
static uint64_t hash_file(const char *path)
{
    unsigned char buf[65536];
    uint64_t h = FNV_START;
    size_t n;
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0)
        h = fnv(h, buf, n);
    fclose(f);
    return h;
}

/* A stats line whose value depends on the machine, the build or the thread
 * count, not on the render alone. */
static int machine_key(const char *line)
{
    static const char *const prefix[] = {"seconds.", "memory.", "threads=", "rays.traced=",
                                         "rays.photon=", "rays.pilot="};
    size_t i;
    for (i = 0; i < sizeof prefix / sizeof prefix[0]; i++)
        if (strncmp(line, prefix[i], strlen(prefix[i])) == 0)
            return 1;
    return 0;
}

/* Hash of the render-determined lines of a stats file (0 if unreadable);
 * real is set to the value of its `real` key. */
static uint64_t hash_stats(const char *path, char *real, size_t cap)
{
    char line[512];
    uint64_t h = FNV_START;
    FILE *f = fopen(path, "r");
    real[0] = '\0';
    if (!f)
        return 0;
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "real=", 5) == 0)
            snprintf(real, cap, "%.*s", (int)strcspn(line + 5, "\n"), line + 5);
        if (!machine_key(line))
            h = fnv(h, (const unsigned char *)line, strlen(line));
    }
    fclose(f);
    return h;
}

/* Render scene s with algorithm a into tmp/id.*; fills h[] (0 for a file
 * that is missing) and real; returns mcpm's exit status. */
static int render(const char *bin, const char *tmp, const char *s, const char *a, uint64_t *h,
                  char *real, size_t cap)
{
    static const char *const ext[ID_N] = {"pfm", "var.pfm", "aov1.pfm", "aov2.pfm", "stats"};
    /* The photon subspace whole, and a part with none of it. */
    const char *aov1 = strcmp(a, "sppm") == 0 ? "!S1" : "caustic";
    const char *aov2 = strcmp(a, "sppm") == 0 ? "S1" : "E S* D L";
    char cmd[8192], path[ID_N][1024];
    int i, rc;
    for (i = 0; i < ID_N; i++) {
        snprintf(path[i], sizeof path[i], "%s/id.%s", tmp, ext[i]);
        remove(path[i]);
    }
    snprintf(cmd, sizeof cmd,
             "%s --quiet --algo %s --size 32x32 --iterations 3 --photons-deposit 2000 "
             "--variance %s --aov '%s=%s' --aov '%s=%s' --stats %s -o %s scenes/%s.scene 2>/dev/null",
             bin, a, path[ID_VARIANCE], path[ID_AOV1], aov1, path[ID_AOV2], aov2, path[ID_STATS],
             path[ID_IMAGE], s);
    rc = system(cmd);
    for (i = 0; i < ID_STATS; i++)
        h[i] = hash_file(path[i]);
    h[ID_STATS] = hash_stats(path[ID_STATS], real, cap);
    return rc != -1 && WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* Compare one row's renders with the table (or print the row). */
static void check_row(const char *bin, const char *tmp, const struct id_row *row, int print,
                      char *real, size_t cap)
{
    uint64_t h[ID_N];
    int i, rc = render(bin, tmp, row->scene, row->algo, h, real, cap);
    TEST_ASSERT(rc == 0, "%s %s: mcpm exited %d", row->scene, row->algo, rc);
    if (print) {
        printf("    {\"%s\", \"%s\", {", row->scene, row->algo);
        for (i = 0; i < ID_N; i++)
            printf("0x%016llxu%s", (unsigned long long)h[i], i + 1 < ID_N ? ", " : "}},\n");
        return;
    }
    if (strcmp(real, "double") == 0)
        return;
    for (i = 0; i < ID_N; i++)
        TEST_ASSERT(h[i] == row->h[i], "%s %s %s: hash %016llx, want %016llx (an output changed)",
                    row->scene, row->algo, id_what[i], (unsigned long long)h[i],
                    (unsigned long long)row->h[i]);
}

int main(void)
{
    const char *bin = getenv("MCPM_BIN"), *tmp = getenv("MCPM_TMP");
    const char *pr = getenv("MCPM_IDENTITY_PRINT");
    int print = pr && strcmp(pr, "1") == 0;
    char real[32] = "";
    size_t i;
    if (!bin)
        bin = "build/mcpm";
    if (!tmp)
        tmp = "build/tmp";
    if (FLT_EVAL_METHOD != 0 && !print) {
        printf("# identity: skipped: FLT_EVAL_METHOD is %d, the table is of builds with 0\n",
               (int)FLT_EVAL_METHOD);
        return TEST_REPORT("identity");
    }
    for (i = 0; i < sizeof id_table / sizeof id_table[0]; i++) {
        check_row(bin, tmp, &id_table[i], print, real, sizeof real);
        if (!print && strcmp(real, "double") == 0) {
            printf("# identity: skipped: real=double, the table is of REAL=float renders\n");
            break;
        }
    }
    return TEST_REPORT("identity");
}
