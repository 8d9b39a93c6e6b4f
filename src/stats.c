/* stats.c -- see stats.h.
 *
 * The file is one table, `stats_rows`: each row is a key, the C type and
 * format of its value (`enum kind`), the struct the value lives in (`enum
 * src`: the input, its analysis, its counters, or the few values derived
 * here) and its offset there.  stats_write() is one loop over the rows, so
 * a key is added, moved or documented in one line, and the writer cannot
 * print a key the table lacks.  A row may be conditional (`only`): the
 * variance keys exist only with --variance, the error.* keys with
 * --target-error, the balance.* keys with --balance auto.
 *
 * Each kind keeps the printf format its value has always had, so a file
 * read by scripts keeps its bytes: seconds %.6f, counts held in doubles
 * %.0f, options %g, the error-bar estimate %.6g, integers in full.
 */
#include <stddef.h>

#include "port.h"
#include "stats.h"

enum kind {
    K_STR,   /* const char * */
    K_CHARS, /* char array */
    K_ONOFF, /* int: "on" / "off" */
    K_INT,   /* int, %d */
    K_LONG,  /* long, %ld */
    K_U64,   /* uint64_t, in full */
    K_ULL,   /* unsigned long long, in full */
    K_SIZE,  /* size_t, in full */
    K_SEC,   /* double seconds, %.6f */
    K_COUNT, /* double holding an integer count, %.0f */
    K_OPT,   /* double option, %g */
    K_EST,   /* double estimate, %.6g */
    K_CHECKPOINTS, /* struct target: its checkpoints (target_write_checkpoints) */
    K_DECISIONS    /* struct balance: its decisions (balance_write_decisions) */
};

enum src { S_IN, S_AN, S_CNT, S_DER, S_TARGET, S_BALANCE };
enum only { ALWAYS, IF_VARIANCE, IF_TARGET, IF_BALANCE };

/* The values computed from the input rather than read from it. */
struct derived {
    int imprecise_warning;        /* pt_imprecise_warning() */
    unsigned long long rays_traced; /* every ray, the pilot's included */
    const char *bias_clamp;       /* no clamp exists (design.md, "Numbers") */
    const char *real;             /* REAL_NAME: float or double */
    char region[64];              /* the target's region, x0,y0,x1,y1 */
    const char *stopped_by, *withheld_why; /* target_stop_name, target_why_text */
    const char *balance;          /* "auto" */
    double scale_min, scale_max;  /* the photon budget's floor and cap (balance.h) */
    int spp_min, spp_max;         /* the eye samples' floor and cap (balance.h) */
};

struct row {
    const char *key;
    enum kind kind;
    enum src src;
    size_t off;
    enum only only;
};

#define IN(k, kind, f) {k, kind, S_IN, offsetof(struct stats_input, f), ALWAYS}
#define AN(k, kind, f) {k, kind, S_AN, offsetof(struct analyse_result, f), ALWAYS}
#define CNT(k, kind, f) {k, kind, S_CNT, offsetof(struct stats_counters, f), ALWAYS}
#define DER(k, kind, f) {k, kind, S_DER, offsetof(struct derived, f), ALWAYS}
#define VAR(k, kind, f) {k, kind, S_IN, offsetof(struct stats_input, f), IF_VARIANCE}
#define TGT(k, kind, f) {k, kind, S_TARGET, offsetof(struct target, f), IF_TARGET}
#define TGD(k, kind, f) {k, kind, S_DER, offsetof(struct derived, f), IF_TARGET}
#define BAL(k, kind, f) {k, kind, S_BALANCE, offsetof(struct balance, f), IF_BALANCE}
#define BAD(k, kind, f) {k, kind, S_DER, offsetof(struct derived, f), IF_BALANCE}

/* The --stats keys, in the file's order (README.md and docs/ name them). */
static const struct row stats_rows[] = {
    IN("algo", K_STR, algo),
    AN("passes", K_CHARS, passes),
    AN("passes.why", K_CHARS, why),
    AN("warning.coincident_emitters", K_INT, coincident_emitters),
    AN("warning.points_enclosed", K_INT, points_behind_specular),
    DER("warning.imprecise", K_INT, imprecise_warning),
    CNT("warning.imprecise_vertices", K_U64, pt.imprecise),
    AN("photons.pilot_emitted", K_LONG, pilot_emitted),
    AN("warning.photons_rare", K_INT, photons_rare),
    IN("photons.aim", K_ONOFF, aim_on),
    IN("photons.aim_targets", K_INT, aim_targets),
    IN("photons.aim_lights", K_INT, aim_lights),
    IN("width", K_INT, width),
    IN("height", K_INT, height),
    IN("spp", K_INT, spp),
    IN("seed", K_ULL, seed),
    IN("threads", K_INT, threads),
    CNT("iterations", K_INT, iterations),
    IN("seconds.total", K_SEC, seconds_total),
    CNT("seconds.pt", K_SEC, seconds_pt),
    CNT("seconds.photon_trace", K_SEC, seconds_photon_trace),
    CNT("seconds.gather", K_SEC, seconds_gather),
    IN("seconds.kd_build", K_SEC, seconds_kd_build), /* part of seconds.gather */
    CNT("seconds.reconstruct", K_SEC, seconds_reconstruct),
    AN("seconds.pilot", K_SEC, pilot_seconds), /* in render_init */
    DER("rays.traced", K_ULL, rays_traced),
    AN("rays.pilot", K_U64, pilot_rays),
    CNT("rays.primary", K_U64, pt.rays_primary),
    CNT("rays.bounce", K_U64, pt.rays_bounce),
    CNT("rays.shadow", K_U64, pt.rays_shadow),
    CNT("rays.photon", K_U64, rays_photon),
    CNT("rays.photon_kept", K_U64, rays_photon_kept), /* what --balance auto counts */
    CNT("samples.nonfinite", K_U64, pt.nonfinite),
    CNT("photons.nonfinite", K_U64, photons_nonfinite),
    CNT("contributions", K_U64, pt.contributions),
    CNT("excluded.direct_caustic", K_U64, pt.excluded_direct_caustic),
    CNT("excluded.indirect_caustic", K_U64, pt.excluded_indirect_caustic),
    CNT("photons.emitted", K_COUNT, photons_emitted),
    CNT("photons.deposited", K_COUNT, photons_deposited),
    IN("photons.budget_deposit", K_LONG, photons_deposit),
    IN("photons.budget_emit", K_LONG, photons_emit),
    CNT("gather.hitpoints", K_U64, gather.hitpoints),
    CNT("gather.photons_found", K_U64, gather.photons_found),
    IN("ppm.alpha", K_OPT, alpha),
    IN("ppm.radius_scale", K_OPT, radius_scale),
    IN("pt.max_depth", K_INT, max_depth),
    IN("pt.rr_depth", K_INT, rr_depth),
    DER("bias.clamp", K_STR, bias_clamp),
    IN("materials", K_INT, materials.n),
    IN("materials.from_mtl", K_INT, materials.from_mtl),
    IN("materials.from_scene", K_INT, materials.from_scene),
    IN("materials.default", K_INT, materials.dflt),
    IN("materials.replaced", K_INT, materials.replaced),
    IN("materials.changed", K_INT, materials.changed),
    IN("materials.ignored_statements", K_INT, materials.ignored),
    IN("materials.unused", K_INT, materials.unused),
    IN("materials.emissive", K_INT, materials.emissive),
    CNT("memory.peak_bytes", K_SIZE, memory_peak_bytes),
    IN("memory.rss_peak_bytes", K_COUNT, rss_peak_bytes),
    VAR("variance.rel_rmse_estimate", K_EST, rel_rmse_estimate),
    VAR("variance.untrusted_pixels", K_LONG, untrusted_pixels),
    TGT("error.target", K_OPT, error),
    TGD("error.region", K_CHARS, region),
    TGT("error.estimate", K_EST, estimate),
    TGT("error.checkpoints", K_CHECKPOINTS, nck),
    TGD("error.stopped_by", K_STR, stopped_by),
    TGT("error.withheld", K_INT, withheld),
    TGD("error.withheld_why", K_STR, withheld_why),
    BAD("balance", K_STR, balance),
    BAD("balance.scale_min", K_OPT, scale_min),
    BAD("balance.scale_max", K_OPT, scale_max),
    BAD("balance.spp_min", K_INT, spp_min),
    BAD("balance.spp_max", K_INT, spp_max),
    BAL("balance.decisions", K_DECISIONS, ndec),
    DER("real", K_STR, real),
};
#undef IN
#undef AN
#undef ST
#undef DER
#undef VAR
#undef TGT
#undef TGD
#undef BAL
#undef BAD
#define NROWS ((int)(sizeof stats_rows / sizeof stats_rows[0]))

int stats_nrows(void)
{
    return NROWS;
}

const char *stats_row_key(int i)
{
    return i >= 0 && i < NROWS ? stats_rows[i].key : NULL;
}

static void derive(const struct stats_input *in, struct derived *d)
{
    const struct stats_counters *s = in->counters;
    d->imprecise_warning = pt_imprecise_warning(&s->pt, NULL, 0);
    d->rays_traced = (unsigned long long)(s->pt.rays_primary + s->pt.rays_bounce +
                                          s->pt.rays_shadow + s->rays_photon + in->an->pilot_rays);
    d->bias_clamp = "none";
    d->real = REAL_NAME;
    d->region[0] = '\0';
    if (in->target) {
        const struct target *t = in->target;
        snprintf(d->region, sizeof d->region, "%d,%d,%d,%d", t->x0, t->y0, t->x1, t->y1);
        d->stopped_by = target_stop_name(t->stopped_by);
        d->withheld_why = t->withheld ? target_why_text(t->withheld_why) : "none";
    }
    d->balance = "auto";
    d->scale_min = BALANCE_SCALE_MIN;
    d->scale_max = BALANCE_SCALE_MAX;
    d->spp_min = BALANCE_SPP_MIN;
    d->spp_max = in->balance ? balance_spp_max(in->balance) : 0;
}

/* One `key=value` line; p points at the row's value (for the two list
 * kinds, at a field of the struct target or balance that base is). */
static void write_row(FILE *f, const struct row *r, const void *p, const void *base)
{
    fprintf(f, "%s=", r->key);
    switch (r->kind) {
    case K_STR: fputs(*(const char *const *)p, f); break;
    case K_CHARS: fputs((const char *)p, f); break;
    case K_ONOFF: fputs(*(const int *)p ? "on" : "off", f); break;
    case K_INT: fprintf(f, "%d", *(const int *)p); break;
    case K_LONG: fprintf(f, "%ld", *(const long *)p); break;
    case K_U64: fprintf(f, "%llu", (unsigned long long)*(const uint64_t *)p); break;
    case K_ULL: fprintf(f, "%llu", *(const unsigned long long *)p); break;
    case K_SIZE: fprintf(f, "%llu", (unsigned long long)*(const size_t *)p); break;
    case K_SEC: fprintf(f, "%.6f", *(const double *)p); break;
    case K_COUNT: fprintf(f, "%.0f", *(const double *)p); break;
    case K_OPT: fprintf(f, "%g", *(const double *)p); break;
    case K_EST: fprintf(f, "%.6g", *(const double *)p); break;
    case K_CHECKPOINTS: target_write_checkpoints(base, f); break;
    case K_DECISIONS: balance_write_decisions(base, f); break;
    }
    fputc('\n', f);
}

int stats_write(const struct stats_input *in, FILE *f)
{
    struct derived d;
    const void *base[6];
    int i;
    derive(in, &d);
    base[S_IN] = in;
    base[S_AN] = in->an;
    base[S_CNT] = in->counters;
    base[S_DER] = &d;
    base[S_TARGET] = in->target;
    base[S_BALANCE] = in->balance;
    for (i = 0; i < NROWS; i++) {
        const struct row *r = &stats_rows[i];
        if ((r->only == IF_VARIANCE && !in->variance) || (r->only == IF_TARGET && !in->target) ||
            (r->only == IF_BALANCE && !in->balance))
            continue;
        write_row(f, r, (const char *)base[r->src] + r->off, base[r->src]);
    }
    return ferror(f) ? -1 : 0;
}
