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
    {"cornell", "pt", {0x4da621d9262f6919u, 0xeec268f2e245414eu, 0x92354adb6280d559u, 0x30e7ac8e5246d5b5u, 0x00ba088e8e945ac9u}},
    {"cornell", "sppm", {0x6972edfe55e54359u, 0x95e8f73e9c7d0a0du, 0x2cb612b1daca2ab0u, 0x0ecb739522c8f042u, 0xa5232b75c6be36f2u}},
    {"cornell", "hybrid", {0xe9c6cc476ace512eu, 0xf18fdc522c93631du, 0x63f8f7fc4d8227f8u, 0x30e7ac8e5246d5b5u, 0x269805e396a075f1u}},
    {"glass_point", "pt", {0x65175fd30bdbc889u, 0x65175fd30bdbc889u, 0x65175fd30bdbc889u, 0x65175fd30bdbc889u, 0xe45d225893c93fe2u}},
    {"glass_point", "sppm", {0xaae0584d4b1de353u, 0x07ed60a1d26590dfu, 0xaae0584d4b1de353u, 0x65175fd30bdbc889u, 0x6cf647c6344c5b7bu}},
    {"glass_point", "hybrid", {0xc8389346604d23fdu, 0x437219e4a7acf8b4u, 0xc8389346604d23fdu, 0x65175fd30bdbc889u, 0x11dd57e97f1b8f64u}},
    {"ring", "pt", {0x87781700c080a922u, 0xccfa955a99ef5338u, 0xed4d7ca7a244909cu, 0x084543edadd391b3u, 0x363ef67e3daf86f9u}},
    {"ring", "sppm", {0x0e89b051b0a8845au, 0x32a39941ec3690e5u, 0x0e89b051b0a8845au, 0x65175fd30bdbc889u, 0x400fd12efe0044ddu}},
    {"ring", "hybrid", {0x75e01b06dc070b05u, 0xa2aae077f7c12babu, 0x5b02b7a5abca9d31u, 0x084543edadd391b3u, 0xff80018d446e462cu}},
    {"shapes", "pt", {0x0a51ecc77bd3eb4bu, 0x660350d7af786cf5u, 0x883a3cd7396c1c3bu, 0x7a8407f6b755c1d3u, 0x1035cf5ed4eae5cau}},
    {"shapes", "sppm", {0x5eed361bb77f9f5cu, 0x8d3d8773f862db54u, 0x069230fcf5931f38u, 0x74acf77343c25bb6u, 0xca37d118d9e1cd7bu}},
    {"shapes", "hybrid", {0x5f9dce081eb4ca13u, 0xab0c4168576fedb6u, 0x5d41b9e0ccf8d05eu, 0x7a8407f6b755c1d3u, 0x2fe483a8c4ed05b9u}},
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
