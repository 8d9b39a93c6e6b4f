/* test_photon.c -- the photon pass: flux is conserved through glass (no
 * eta^2 factor for photons), the on-the-fly filter stores exactly the
 * photons of its subspace, the budget gives the same photon set for
 * any thread count, and every ray traced is counted once. */
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "photon.h"
#include "test.h"

struct collect {
    struct photon *ph;
    int n, cap;
};

static void keep(void *ctx, const struct photon *p)
{
    struct collect *c = ctx;
    if (c->n < c->cap)
        c->ph[c->n] = *p;
    c->n++;
}

static int setup(const char *text, const char *path, struct scene *s, struct bvh **b,
                 struct light_set *ls)
{
    struct err e;
    int rc = text ? parse_scene_string(text, "t.scene", s, &e) : parse_scene_file(path, s, &e);
    if (rc || bvh_build(s, b, &e) || light_build(s, ls, &e)) {
        printf("setup: %s\n", e.msg);
        return -1;
    }
    return 0;
}

/* A photon pass over the scene (s, b, ls) storing by `store`. */
static struct photon_pass popts(const struct scene *s, const struct bvh *b,
                                const struct light_set *ls, const struct pathexpr *store,
                                uint64_t seed, long dep, long emit)
{
    struct photon_pass o;
    memset(&o, 0, sizeof o);
    o.scene = s;
    o.bvh = b;
    o.lights = ls;
    o.store = store;
    o.seed = seed;
    o.deposit_max = dep;
    o.emit_max = emit;
    o.max_depth = 1024;
    o.rr_depth = 3;
    return o;
}

/* A point light inside lossless glass inside a diffuse sphere: every photon
 * reaches the wall carrying exactly its emitted flux. */
static void test_flux_through_glass(void)
{
    const char *text = "camera 0 0 -5  0 0 0  0 1 0  60\n"
                       "material wall diffuse 0.5 0.5 0.5\n"
                       "material glass glass 1.5\n"
                       "use wall\nsphere 0 0 0 10\n"
                       "use glass\nsphere 0 0 0 1\n"
                       "pointlight 0.3 0.2 0.1  2 2 2\n";
    struct scene s;
    struct bvh *b = NULL;
    struct light_set ls;
    struct pathexpr first;
    struct err e;
    struct photon_pass o;
    struct collect c;
    double sum = 0, power = 4 * MCPM_PI * 2;
    uint64_t rays = 0;
    long q, N = 20000;
    int stored = 0, through = 0;
    scene_init(&s);
    if (setup(text, NULL, &s, &b, &ls))
        return;
    pathexpr_compile("LS*D", &first, &e);
    o = popts(&s, b, &ls, &first, 5, 1 << 30, 1 << 30);
    c.cap = 4;
    c.ph = malloc(4 * sizeof *c.ph);
    for (q = 0; q < N; q++) {
        c.n = 0;
        photon_trace_one(&o, 0, q, keep, &c, &rays);
        stored += c.n;
        if (c.n == 1)
            sum += (double)c.ph[0].flux.x;
        through += c.n == 1 && v3_len(c.ph[0].pos) > R(9.9);
    }
    TEST_ASSERT(stored == N, "every photon reaches the wall once (%d of %ld)", stored, N);
    TEST_ASSERT(through == stored, "stored on the outer wall");
    TEST_NEAR(sum / N, power, 1e-4 * power, "photon flux unchanged by the glass (no eta^2)");
    free(c.ph);
    pathexpr_free(&first);
    light_free(&ls);
    bvh_free(b);
    scene_free(&s);
}

/* Caustic photons are exactly the SPPM photons whose string is caustic:
 * same random numbers, so the caustic list is a subsequence of the full
 * list, bit for bit. */
static void test_filter(void)
{
    struct scene s;
    struct bvh *b = NULL;
    struct light_set ls;
    struct pathexpr all, caus;
    struct err e;
    struct photon_pass oa, oc;
    struct collect ca, cc;
    long q;
    int bad = 0, ncaus = 0, nall = 0;
    scene_init(&s);
    if (setup(NULL, "scenes/cornell.scene", &s, &b, &ls))
        return;
    pathexpr_compile("photon_all", &all, &e);
    pathexpr_compile("photon_caustic", &caus, &e);
    oa = popts(&s, b, &ls, &all, 3, 1 << 30, 1 << 30);
    oc = popts(&s, b, &ls, &caus, 3, 1 << 30, 1 << 30);
    ca.cap = cc.cap = 4096;
    ca.ph = malloc(4096 * sizeof *ca.ph);
    cc.ph = malloc(4096 * sizeof *cc.ph);
    for (q = 0; q < 20000; q++) {
        int i, j = 0;
        uint64_t rays = 0;
        ca.n = cc.n = 0;
        photon_trace_one(&oa, 1, q, keep, &ca, &rays);
        photon_trace_one(&oc, 1, q, keep, &cc, &rays);
        for (i = 0; i < cc.n; i++) {
            while (j < ca.n && memcmp(&ca.ph[j], &cc.ph[i], sizeof(struct photon)) != 0)
                j++;
            if (j == ca.n)
                bad++;
        }
        ncaus += cc.n;
        nall += ca.n;
    }
    TEST_ASSERT(bad == 0, "%d caustic photons not among the SPPM photons", bad);
    TEST_ASSERT(ncaus > 0 && ncaus < nall / 4, "caustic photons are a small part (%d of %d)",
                ncaus, nall);
    free(ca.ph);
    free(cc.ph);
    pathexpr_free(&all);
    pathexpr_free(&caus);
    light_free(&ls);
    bvh_free(b);
    scene_free(&s);
}

static void test_budget(void)
{
    struct scene s;
    struct bvh *b = NULL;
    struct light_set ls;
    struct pathexpr caus;
    struct err e;
    struct photon_map m1, m2;
    struct sched *p1, *p2;
    struct photon_pass o;
    scene_init(&s);
    if (setup(NULL, "scenes/cornell.scene", &s, &b, &ls))
        return;
    pathexpr_compile("photon_caustic", &caus, &e);
    sched_create(&p1, 1, &e);
    sched_create(&p2, 2, &e);
    photon_map_init(&m1);
    photon_map_init(&m2);
    o = popts(&s, b, &ls, &caus, 9, 5000, 1000000);
    o.pm = &m1;
    photon_run(&o, 2, p1, &e);
    o.pm = &m2;
    photon_run(&o, 2, p2, &e);
    TEST_ASSERT(m1.n >= 5000 && m1.n < 5010, "deposit cap: %ld stored", m1.n);
    TEST_ASSERT(m1.n == m2.n && m1.emitted == m2.emitted &&
                    memcmp(m1.ph, m2.ph, (size_t)m1.n * sizeof *m1.ph) == 0,
                "same photons for 1 and 2 threads (%ld/%ld emitted)", m1.emitted, m2.emitted);
    o = popts(&s, b, &ls, &caus, 9, 1 << 30, 3000);
    o.pm = &m1;
    photon_run(&o, 2, p2, &e);
    TEST_ASSERT(m1.emitted == 3000, "emit cap: %ld emitted", m1.emitted);
    photon_map_free(&m1);
    photon_map_free(&m2);
    sched_destroy(p1);
    sched_destroy(p2);
    pathexpr_free(&caus);
    light_free(&ls);
    bvh_free(b);
    scene_free(&s);
}

/* A point light inside a closed diffuse sphere, photons stored at their
 * first vertex (store "LD"): every photon traces exactly two rays (to the
 * wall, where it is stored; to the wall again, where no continuation can
 * match), so a pass's rays are twice the photons it traced -- all of them,
 * also the batches traced past the photon where the deposit budget ended
 * the pass (their work is done, then discarded). */
static void test_ray_count(void)
{
    const char *text = "camera 0 0 -5  0 0 0  0 1 0  60\nmaterial w diffuse 0.5 0.5 0.5\n"
                       "use w\nsphere 0 0 0 10\npointlight 0 0 0  1 1 1\n";
    struct scene s;
    struct bvh *b = NULL;
    struct light_set ls;
    struct pathexpr first;
    struct err e;
    struct photon_map m;
    struct sched *pool;
    struct photon_pass o;
    int t;
    scene_init(&s);
    if (setup(text, NULL, &s, &b, &ls))
        return;
    pathexpr_compile("LD", &first, &e);
    photon_map_init(&m);
    for (t = 1; t <= 2; t++) {
        sched_create(&pool, t, &e);
        /* the emit cap ends it: exactly emit_max photons, one ray each */
        o = popts(&s, b, &ls, &first, 3, 1 << 30, 5000);
        o.pm = &m;
        photon_run(&o, 0, pool, &e);
        TEST_ASSERT(m.emitted == 5000 && m.traced == 5000 && m.rays == 10000,
                    "%d thread(s), emit cap: %llu rays for %ld photons traced (want 10000, 5000)", t,
                    (unsigned long long)m.rays, m.traced);
        /* the deposit cap ends it inside the first round */
        o = popts(&s, b, &ls, &first, 3, 1000, 1 << 30);
        o.pm = &m;
        photon_run(&o, 0, pool, &e);
        TEST_ASSERT(m.n == 1000 && m.emitted == 1000 && m.traced > m.emitted &&
                        m.rays == 2 * (uint64_t)m.traced,
                    "%d thread(s), deposit cap: %llu rays for %ld photons traced (%ld emitted)", t,
                    (unsigned long long)m.rays, m.traced, m.emitted);
        sched_destroy(pool);
    }
    photon_map_free(&m);
    pathexpr_free(&first);
    light_free(&ls);
    bvh_free(b);
    scene_free(&s);
}

int main(void)
{
    test_flux_through_glass();
    test_filter();
    test_budget();
    test_ray_count();
    return TEST_REPORT("photon");
}
