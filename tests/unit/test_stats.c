/* test_stats.c -- the --stats writer (stats.h): the bytes of the file.
 *
 * Scripts read the file, so its keys, their order and each value's format
 * are a contract: one input with a value of every kind (seconds %.6f,
 * counts held in doubles %.0f, options %g, the estimate %.6g, 64-bit
 * integers past 2^32 in full) must give exactly the text below; the
 * variance keys appear only with variance on; the table's key list is the
 * file's; a stream error is reported. */
#include <stdlib.h>
#include <string.h>

#include "port.h"
#include "stats.h"
#include "test.h"

static const char expect_head[] =
    "algo=sppm\npasses=pt+photons+gather\npasses.why=a reason\n"
    "warning.coincident_emitters=1\nwarning.points_enclosed=2\n"
    "warning.imprecise=0\nwarning.imprecise_vertices=0\n"
    "photons.pilot_emitted=123456\nwarning.photons_rare=1\n"
    "photons.aim=off\nphotons.aim_targets=3\nphotons.aim_lights=1\n"
    "width=32\nheight=24\nspp=2\nseed=18446744073709551615\nthreads=4\niterations=7\n"
    "seconds.total=12.345679\nseconds.pt=0.333333\nseconds.photon_trace=2.500000\n"
    "seconds.gather=0.000000\nseconds.kd_build=0.500000\nseconds.reconstruct=0.000000\n"
    "seconds.pilot=0.250000\n"
    "rays.traced=5000000160\nrays.pilot=5000000000\nrays.primary=10\nrays.bounce=20\n"
    "rays.shadow=30\nrays.photon=100\nrays.photon_kept=90\nsamples.nonfinite=5\nphotons.nonfinite=8\n"
    "contributions=40\nexcluded.direct_caustic=6\nexcluded.indirect_caustic=7\n"
    "photons.emitted=4000000000\nphotons.deposited=12346\n"
    "photons.budget_deposit=50000\nphotons.budget_emit=400000\n"
    "gather.hitpoints=11\ngather.photons_found=12\n"
    "ppm.alpha=0.7\nppm.radius_scale=2\npt.max_depth=1024\npt.rr_depth=3\n"
    "bias.clamp=none\nmaterials=9\nmaterials.from_mtl=6\nmaterials.from_scene=2\n"
    "materials.default=1\nmaterials.replaced=1\nmaterials.changed=3\n"
    "materials.ignored_statements=12\nmaterials.unused=2\nmaterials.emissive=1\n"
    "memory.peak_bytes=1048576\nmemory.rss_peak_bytes=2500000\n";
static const char expect_var[] =
    "variance.rel_rmse_estimate=0.0123457\nvariance.untrusted_pixels=9\n";
static const char expect_tail[] = "real=" REAL_NAME "\n";

static void fill(struct analyse_result *an, struct stats_counters *st, struct stats_input *in)
{
    memset(an, 0, sizeof *an);
    strcpy(an->passes, "pt+photons+gather");
    strcpy(an->why, "a reason");
    an->coincident_emitters = 1;
    an->points_behind_specular = 2;
    an->pilot_emitted = 123456;
    an->pilot_rays = 5000000000u;
    an->pilot_seconds = 0.25;
    an->photons_rare = 1;
    memset(st, 0, sizeof *st);
    st->iterations = 7;
    st->seconds_pt = 1.0 / 3;
    st->seconds_photon_trace = 2.5;
    st->seconds_reconstruct = 1e-7;
    st->pt.rays_primary = 10;
    st->pt.rays_bounce = 20;
    st->pt.rays_shadow = 30;
    st->pt.contributions = 40;
    st->pt.nonfinite = 5;
    st->pt.excluded_direct_caustic = 6;
    st->pt.excluded_indirect_caustic = 7;
    st->rays_photon = 100;
    st->rays_photon_kept = 90;
    st->photons_nonfinite = 8;
    st->photons_emitted = 4e9;
    st->photons_deposited = 12345.6;
    st->gather.hitpoints = 11;
    st->gather.photons_found = 12;
    st->memory_peak_bytes = 1048576;
    memset(in, 0, sizeof *in);
    in->algo = "sppm";
    in->an = an;
    in->counters = st;
    in->aim_targets = 3;
    in->aim_lights = 1;
    in->width = 32;
    in->height = 24;
    in->spp = 2;
    in->threads = 4;
    in->seed = 18446744073709551615ull;
    in->seconds_total = 12.3456789;
    in->seconds_kd_build = 0.5;
    in->photons_deposit = 50000;
    in->photons_emit = 400000;
    in->alpha = 0.7;
    in->radius_scale = 2;
    in->max_depth = 1024;
    in->rr_depth = 3;
    in->variance = 1;
    in->rel_rmse_estimate = 0.0123456789;
    in->untrusted_pixels = 9;
    in->rss_peak_bytes = 2.5e6;
    in->materials.n = 9;
    in->materials.from_mtl = 6;
    in->materials.from_scene = 2;
    in->materials.dflt = 1;
    in->materials.replaced = 1;
    in->materials.changed = 3;
    in->materials.ignored = 12;
    in->materials.unused = 2;
    in->materials.emissive = 1;
}

/* stats_write(in) as a string in buf; returns its return value. */
static int write_to(const struct stats_input *in, char *buf, size_t n)
{
    FILE *f = tmpfile();
    size_t got;
    int rc;
    if (!f)
        return -2;
    rc = stats_write(in, f);
    rewind(f);
    got = fread(buf, 1, n - 1, f);
    buf[got] = '\0';
    fclose(f);
    return rc;
}

/* The keys of text, in order, are the table's (skipping the variance keys
 * when skip_var, and the error.* and balance.* keys unless `all`). */
static int keys_match(const char *text, int skip_var, int all)
{
    int i, n = 0;
    for (i = 0; i < stats_nrows(); i++) {
        const char *k = stats_row_key(i);
        size_t kl = strlen(k);
        if ((skip_var && strncmp(k, "variance.", 9) == 0) ||
            (!all && (strncmp(k, "error.", 6) == 0 || strncmp(k, "balance", 7) == 0)))
            continue;
        if (strncmp(text, k, kl) != 0 || text[kl] != '=')
            return 0;
        text = strchr(text, '\n') + 1;
        n++;
    }
    return *text == '\0' && n > 0 && stats_row_key(stats_nrows()) == NULL;
}

/* With a target and the balance: their keys after the variance keys,
 * the checkpoints and decisions as lists. */
static void target_and_balance(struct stats_input *in, char *buf, size_t n)
{
    static struct target t;
    static struct balance b;
    struct err e;
    char want[8192];
    TEST_ASSERT(target_init(&t, 0.01, 8, 16, 40, 48, 64, 64, &e) == 0, "the region");
    t.estimate = 0.0098765;
    t.nck = 2;
    t.ck_iteration[0] = 1;
    t.ck_estimate[0] = (double)INFINITY;
    t.ck_iteration[1] = 37;
    t.ck_estimate[1] = 0.0098765;
    t.stopped_by = TARGET_BY_TARGET;
    t.withheld = 3;
    t.withheld_why = TARGET_NO_PHOTONS;
    balance_init(&b, 1, 1000, 8000, 2);
    b.ndec = 2;
    b.dec[0].iteration = 8;
    b.dec[0].step = -1;
    b.dec[1].iteration = 16;
    b.dec[1].step = 2;
    b.dec[1].v_pt = 3;
    b.dec[1].v_ph = 1;
    b.dec[1].v_shot = 0.25;
    b.dec[0].spp = 2;
    b.dec[1].spp = 4;
    in->target = &t;
    in->balance = &b;
    snprintf(want, sizeof want, "%s%s%s%s", expect_head, expect_var,
             "error.target=0.01\nerror.region=8,16,40,48\nerror.estimate=0.0098765\n"
             "error.checkpoints=1:inf 37:0.0098765\nerror.stopped_by=target\nerror.withheld=3\n"
             "error.withheld_why=no photon found yet\nbalance=auto\nbalance.scale_min=0.25\n"
             "balance.scale_max=8\nbalance.spp_min=1\nbalance.spp_max=32\n"
             "balance.decisions=8:0.7071:0.000:2:0.000 16:2:0.750:4:0.250\n",
             expect_tail);
    TEST_ASSERT(write_to(in, buf, n) == 0, "write");
    TEST_ASSERT(strcmp(buf, want) == 0, "the file with a target and the balance:\n%s", buf);
    TEST_ASSERT(keys_match(buf, 0, 1), "the table's keys are the file's, all of them");
}

int main(void)
{
    struct analyse_result an;
    struct stats_counters st;
    struct stats_input in;
    static char buf[8192], want[8192];
    FILE *ro;
    fill(&an, &st, &in);
    snprintf(want, sizeof want, "%s%s%s", expect_head, expect_var, expect_tail);
    TEST_ASSERT(write_to(&in, buf, sizeof buf) == 0, "write");
    TEST_ASSERT(strcmp(buf, want) == 0, "the file with variance:\n%s", buf);
    TEST_ASSERT(keys_match(buf, 0, 0), "the table's keys are the file's");
    in.variance = 0;
    snprintf(want, sizeof want, "%s%s", expect_head, expect_tail);
    TEST_ASSERT(write_to(&in, buf, sizeof buf) == 0, "write");
    TEST_ASSERT(strcmp(buf, want) == 0, "the file without variance:\n%s", buf);
    TEST_ASSERT(keys_match(buf, 1, 0), "the table's keys are the file's, variance skipped");
    in.variance = 1;
    target_and_balance(&in, buf, sizeof buf);
    in.target = NULL;
    in.balance = NULL;
    st.pt.imprecise = st.pt.rays_bounce; /* every bounce segment imprecise */
    TEST_ASSERT(write_to(&in, buf, sizeof buf) == 0 && strstr(buf, "\nwarning.imprecise=1\n"),
                "the imprecision warning is pt_imprecise_warning's");
    ro = fopen("Makefile", "r"); /* run from the repository root */
    TEST_ASSERT(ro && stats_write(&in, ro) == -1, "a write error is reported");
    if (ro)
        fclose(ro);
    return TEST_REPORT("test_stats");
}
