/* test_memory.c -- the render's memory: it does not grow with iterations,
 * and the budget of docs/performance.md ("Memory budget") explains it.
 *
 * For pt, hybrid and sppm on scenes/cornell.scene (area light) and on
 * scenes/glass_point.scene (a point light inside glass, where every photon
 * path is L S+ D), at 128x128 with the default photon budgets (50,000
 * stored / 400,000 emitted per pass, the paper's):
 *   - st.memory_peak_bytes after iteration 3 equals the peak after
 *     iteration 12 (every buffer is sized by the first passes, and the
 *     photon arrays keep headroom so that later passes, which stop at
 *     slightly different counts, never reallocate);
 *   - the budget formula, computed here from the image size, the thread
 *     count, sizeof of the records, bvh_memory_bytes and the photons each
 *     pass stored, matches st.memory_peak_bytes within BUDGET_TOL.
 * tests/oracle/test_render.c checks the non-growth for the hybrid on Cornell at
 * 16x16; this test adds the other algorithms, a point light and the
 * budget.  MCPM_TEST_QUICK=1 (sanitizers): 64x64. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "render.h"
#include "test.h"

/* The formula leaves out the 32 photon batches' headers (private to
 * photon.c, 64 bytes each on LP64) and the kd build's chunk records (about
 * 22 of 60 bytes): 3.4 KiB, 0.04 % of the smallest photon case here.  A missing or doubled
 * term is off by far more: the smallest, the kd-tree's split-axis bytes,
 * is 0.45 % of hybrid Cornell's 12.6 MB at 128x128, the hitpoints 7 %. */
#define BUDGET_TOL 0.001

/* A change to what the render allocates changes these and the table of
 * docs/performance.md, "Memory budget", together. */
#define BATCH_PHOTONS 1024 /* photons traced per batch (src/photon.c) */
#define BATCHES 32         /* batches per round (src/photon.c) */
/* kd-tree bytes per slot (src/kd.h): point index, position, split axis;
 * from KD_PAR_MIN points on also the parallel build's scratch, a second
 * position and index (src/kd_build.c) */
#define KD_SLOT_BYTES (sizeof(int) + sizeof(vec3) + 1)
#define KD_SCRATCH_BYTES (sizeof(vec3) + sizeof(int))
#define KD_PAR_MIN 16384
/* the gather's copies per slot (src/sppm.c): the positions the tree is
 * built over, the photons in tree-slot order */
#define GATHER_SLOT_BYTES (sizeof(vec3) + sizeof(struct photon))

/* What the passes stored: the largest pass, the first pass, the largest
 * number of photons stored per photon emitted in a pass. */
struct pass_log {
    long n_max, n_first;
    double per_emitted_max;
};

/* The smallest c0 * 2^k >= n (the growth of the photon arrays). */
static size_t pow2_cap(size_t c0, double n)
{
    size_t c = c0;
    while ((double)c < n)
        c *= 2;
    return c;
}

/* docs/performance.md, "Memory budget", term by term. */
static size_t budget(const struct render *r, const struct pass_log *pl)
{
    size_t px = (size_t)r->w * (size_t)r->h, kd_cap, b;
    /* framebuffers: the PT sum (3 doubles) and the image (3 floats) */
    b = px * (3 * sizeof(double) + 3 * sizeof(float));
    b += (size_t)r->opt.threads * (sizeof(struct pt_counters) + sizeof(struct sppm_counters));
    b += bvh_memory_bytes(r->bvh);
    if (!r->an.run_photons)
        return b;
    /* per pixel: the hitpoint, the eye-path length sum and count
     * (radius_initial), the SPPM statistics N, R^2, tau */
    b += px * (sizeof(struct pt_hitpoint) + 2 * sizeof(double) + sizeof(struct sppm_pixel));
    /* one pass of photons, in capacities that double */
    b += pow2_cap(4096, (double)pl->n_max) * sizeof(struct photon);
    b += BATCHES * pow2_cap(BATCH_PHOTONS, BATCH_PHOTONS * pl->per_emitted_max) *
         (sizeof(struct photon) + sizeof(long));
    /* the kd-tree and the gather's copies, sized by the first pass plus 1/8 */
    kd_cap = (size_t)pl->n_first + (size_t)pl->n_first / 8;
    b += kd_cap * (KD_SLOT_BYTES + GATHER_SLOT_BYTES);
    if (pl->n_max >= KD_PAR_MIN)
        b += kd_cap * KD_SCRATCH_BYTES;
    return b;
}

static void log_pass(const struct render *r, struct pass_log *pl, int first)
{
    double d = r->pm.emitted > 0 ? (double)r->pm.n / (double)r->pm.emitted : 0;
    if (first)
        pl->n_first = r->pm.n;
    if (r->pm.n > pl->n_max)
        pl->n_max = r->pm.n;
    if (d > pl->per_emitted_max)
        pl->per_emitted_max = d;
}

static void check(const char *path, enum render_algo algo, int size)
{
    struct scene s;
    struct render r;
    struct render_opts o;
    struct pass_log pl;
    struct err e;
    size_t m3 = 0, b;
    int i, rc = 0;
    const char *name = render_algo_name(algo);
    scene_init(&s);
    err_clear(&e);
    if (parse_scene_file(path, &s, &e)) {
        TEST_ASSERT(0, "%s: %s:%d: %s", path, e.file, e.line, e.msg);
        return;
    }
    s.width = s.height = size;
    render_opts_default(&o);
    o.algo = algo;
    o.threads = 2;
    memset(&pl, 0, sizeof pl);
    rc = render_init(&r, &s, &o, &e);
    for (i = 0; i < 12 && rc == 0; i++) {
        rc = render_iterate(&r, &e);
        log_pass(&r, &pl, i == 0);
        if (i == 2)
            m3 = r.counters.memory_peak_bytes;
    }
    TEST_ASSERT(rc == 0, "%s %s: renders (%s)", path, name, e.msg);
    if (rc == 0) {
        TEST_ASSERT(r.counters.memory_peak_bytes == m3, "%s %s: memory does not grow (%lu -> %lu)", path,
                    name, (unsigned long)m3, (unsigned long)r.counters.memory_peak_bytes);
        b = budget(&r, &pl);
        TEST_NEAR((double)b / (double)r.counters.memory_peak_bytes, 1.0, BUDGET_TOL,
                  "the budget of docs/performance.md / memory.peak_bytes");
        printf("# %s %s %dx%d: peak %lu bytes, budget %lu (%+.3f %%)\n", path, name, size, size,
               (unsigned long)r.counters.memory_peak_bytes, (unsigned long)b,
               100.0 * ((double)b / (double)r.counters.memory_peak_bytes - 1));
    }
    render_free(&r);
    scene_free(&s);
}

int main(void)
{
    const char *scenes[2] = {"scenes/cornell.scene", "scenes/glass_point.scene"};
    int size = getenv("MCPM_TEST_QUICK") ? 64 : 128, i;
    enum render_algo a;
    for (i = 0; i < 2; i++)
        for (a = RENDER_HYBRID; a <= RENDER_SPPM; a = (enum render_algo)(a + 1))
            check(scenes[i], a, size);
    return TEST_REPORT("memory");
}
