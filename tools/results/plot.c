/* plot.c -- the figures and tables of docs/results.md (tools/results/results.sh):
 *
 *   plot curves CSV --scene S --floor F [--bias B] [--svg OUT] [--slopes MD]
 *               [--ttt MD] [--final MD] [--alpha A] [--targets 0.2,0.1,...]
 *   plot final CSV [--algo A]
 *
 * curves reads build/convergence's --csv lines of one scene (a curve per
 * algorithm and seed, relative RMSE at checkpoints in time) and writes the
 * paper's Fig. 3 as an SVG (the median over seeds of each algorithm, the
 * reference's noise floor dashed), and appends markdown rows to three
 * tables: the fitted slopes next to theory's, the seconds to reach each
 * target error, and the equal-time errors at the last checkpoint.
 * final prints one algorithm's median error at the last checkpoint (the
 * balance sweep).  tools/results/pictures.c draws the crops and error maps,
 * tools/results/refcombine.c makes the references.  The pure parts are in
 * results_lib.h. */
#include "results_lib.h"

#include "img.h"
#include "tool.h"

#define TOOL "plot" /* the name its messages start with */

#define MAX_CURVES 64
/* The CSV's algorithms; `auto` is the hybrid under --balance auto. */
#define NALGO 4
#define AUTO 3
static const char *const algo_names[NALGO] = {"pt", "sppm", "hybrid", "auto"};
static const char *const algo_labels[NALGO] = {"pt", "sppm", "hybrid", "hybrid, --balance auto"};
static const char *const algo_colours[NALGO] = {"#1f77b4", "#2ca02c", "#d62728", "#9467bd"};

struct curve {
    char algo[16];
    unsigned long seed;
    int n;
    double t[RL_MAX_POINTS], e[RL_MAX_POINTS], it[RL_MAX_POINTS];
};

struct curves {
    int n;
    struct curve c[MAX_CURVES];
};

/* The column of `name` in a CSV header, or -1. */
static int column(const char *header, const char *name)
{
    char buf[512], *tok;
    int i = 0;
    snprintf(buf, sizeof buf, "%s", header);
    for (tok = strtok(buf, ",\r\n"); tok; tok = strtok(NULL, ",\r\n"), i++)
        if (strcmp(tok, name) == 0)
            return i;
    return -1;
}

/* Splits a CSV line in place into at most 16 fields. */
static int split(char *line, char **f)
{
    int n = 0;
    char *p = line;
    while (n < 16) {
        f[n++] = p;
        p = strchr(p, ',');
        if (!p)
            break;
        *p++ = '\0';
    }
    return n;
}

static struct curve *curve_of(struct curves *cs, const char *algo, unsigned long seed)
{
    int i;
    for (i = 0; i < cs->n; i++)
        if (cs->c[i].seed == seed && strcmp(cs->c[i].algo, algo) == 0)
            return &cs->c[i];
    if (cs->n == MAX_CURVES)
        return NULL;
    memset(&cs->c[cs->n], 0, sizeof cs->c[0]);
    snprintf(cs->c[cs->n].algo, sizeof cs->c[0].algo, "%s", algo);
    cs->c[cs->n].seed = seed;
    return &cs->c[cs->n++];
}

/* Reads convergence's CSV by its header's names; a later row for the same
 * algorithm and seed continues that curve. */
static int read_csv(const char *path, struct curves *cs)
{
    char line[512], *f[16];
    int col[5], i;
    static const char *const names[5] = {"algo", "seed", "seconds", "iterations", "rel_rmse"};
    FILE *in = fopen(path, "r");
    cs->n = 0;
    if (!in || !fgets(line, sizeof line, in))
        return in ? fclose(in), tool_die(TOOL, "empty CSV", path) : tool_die(TOOL, "cannot read", path);
    for (i = 0; i < 5; i++)
        if ((col[i] = column(line, names[i])) < 0)
            return fclose(in), tool_die(TOOL, "CSV header lacks a column", names[i]);
    while (fgets(line, sizeof line, in)) {
        struct curve *c;
        line[strcspn(line, "\r\n")] = '\0';
        if (!line[0] || line[0] == '#' || split(line, f) <= col[4] ||
            strcmp(f[col[0]], "algo") == 0)
            continue;
        c = curve_of(cs, f[col[0]], strtoul(f[col[1]], NULL, 10));
        if (!c || c->n == RL_MAX_POINTS)
            return fclose(in), tool_die(TOOL, "too many curves or points", path);
        c->t[c->n] = atof(f[col[2]]);
        c->it[c->n] = atof(f[col[3]]);
        c->e[c->n++] = atof(f[col[4]]);
    }
    fclose(in);
    return 0;
}

/* The median curve of one algorithm over its seeds: checkpoint k's median
 * time, iterations and error (the runs share their checkpoints). */
static int median_curve(const struct curves *cs, const char *algo, struct curve *m)
{
    double v[3][MAX_CURVES], lo, hi;
    int i, k, nr, n = RL_MAX_POINTS;
    memset(m, 0, sizeof *m);
    for (i = nr = 0; i < cs->n; i++)
        if (strcmp(cs->c[i].algo, algo) == 0) {
            n = cs->c[i].n < n ? cs->c[i].n : n;
            nr++;
        }
    if (!nr)
        return 0;
    for (k = 0; k < n; k++) {
        for (i = nr = 0; i < cs->n; i++)
            if (strcmp(cs->c[i].algo, algo) == 0) {
                v[0][nr] = cs->c[i].t[k];
                v[1][nr] = cs->c[i].it[k];
                v[2][nr++] = cs->c[i].e[k];
            }
        m->t[k] = rl_median(v[0], nr, &lo, &hi);
        m->it[k] = rl_median(v[1], nr, &lo, &hi);
        m->e[k] = rl_median(v[2], nr, &lo, &hi);
    }
    m->n = n;
    return nr;
}

static int write_svg(const char *path, const char *scene, const struct curve *m, double floor_)
{
    static struct rl_plot p;
    char title[128];
    FILE *f;
    int a, k;
    memset(&p, 0, sizeof p);
    snprintf(title, sizeof title, "%s: relative RMSE against time (median of seeds)", scene);
    p.title = title;
    p.xlabel = "wall time (s), log scale";
    p.ylabel = "relative RMSE (RMSE / reference mean), log scale";
    for (a = 0; a < NALGO; a++) {
        if (!m[a].n)
            continue;
        p.s[p.nseries] = (struct rl_series){algo_labels[a], algo_colours[a], 0, m[a].n, {0}, {0}};
        memcpy(p.s[p.nseries].x, m[a].t, sizeof m[a].t);
        memcpy(p.s[p.nseries++].y, m[a].e, sizeof m[a].e);
    }
    if (floor_ > 0 && p.nseries) {
        struct rl_series *s = &p.s[p.nseries++];
        double t0 = RL_INF, t1 = 0;
        for (a = 0; a < p.nseries - 1; a++)
            for (k = 0; k < p.s[a].n; k++) {
                t0 = p.s[a].x[k] < t0 ? p.s[a].x[k] : t0;
                t1 = p.s[a].x[k] > t1 ? p.s[a].x[k] : t1;
            }
        *s = (struct rl_series){"reference noise", "#555", 1, 2, {t0, t1}, {floor_, floor_}};
    }
    if (!(f = fopen(path, "w")))
        return tool_die(TOOL, "cannot write", path);
    if (rl_svg_plot(f, &p) | fclose(f))
        return tool_die(TOOL, "cannot write", path);
    return 0;
}

/* The converged part of a median curve: checkpoints with at least 8
 * iterations (past the start-up, where one iteration is a large share of
 * the time) and an error at least twice the reference's noise floor, with
 * that noise taken out in quadrature (it adds to every point alike and
 * would flatten the fitted line). */
static int converged_part(const struct curve *m, double floor_, double *x, double *y)
{
    int k, n = 0;
    for (k = 0; k < m->n; k++)
        if (m->it[k] >= 8 && m->e[k] >= 2 * floor_) {
            x[n] = m->t[k];
            y[n++] = sqrt(m->e[k] * m->e[k] - floor_ * floor_);
        }
    return n;
}

/* Theory's slope of each algorithm's RMSE in time.  PT: -1/2.  SPPM with
 * Eq. 1/2: noise ~ i^(-alpha/2), interior (smooth) bias ~ R^2 ~
 * i^(alpha-1) [Knaus & Zwicker 2011], edge bias ~ R ~ i^((alpha-1)/2)
 * (docs/edge-bias.md), the last to vanish. */
static void theory(char *buf, size_t n, int a, double alpha)
{
    if (a == 0)
        snprintf(buf, n, "-0.5");
    else
        snprintf(buf, n, "%s-%.2f noise, -%.2f bias, -%.3g edge bias", a == 1 ? "" : "-0.5, then ",
                 alpha / 2, 1 - alpha, (1 - alpha) / 2);
}

static void slopes_rows(FILE *f, const char *scene, const struct curve *m, double floor_,
                        double alpha)
{
    int a;
    for (a = 0; a < NALGO; a++) {
        double x[RL_MAX_POINTS], y[RL_MAX_POINTS], s, se;
        int n = converged_part(&m[a], floor_, x, y);
        char th[128];
        if (!m[a].n)
            continue;
        rl_fit_loglog(x, y, n, &s, &se);
        theory(th, sizeof th, a, alpha);
        if (s == s && se == se)
            fprintf(f, "| %s | %s | %.2f ± %.1g | %d (%.3g-%.3g s) | %s |\n", scene,
                    algo_names[a], s, se, n, x[0], x[n - 1], th);
        else if (s == s)
            fprintf(f, "| %s | %s | %.2f | %d (%.3g-%.3g s) | %s |\n", scene, algo_names[a], s, n,
                    x[0], x[n - 1], th);
        else
            fprintf(f, "| %s | %s | n/a | %d | %s |\n", scene, algo_names[a], n, th);
    }
}

/* Seconds each seed of `algo` needs to reach `target`: median, min, max,
 * and whether each of the three is only an upper bound (a seed
 * already below the target at its first checkpoint: rl_time_to_target's
 * where = -1). */
struct ttt {
    double med, lo, hi;
    int med_bound, lo_bound, hi_bound, nseeds;
};

static struct ttt time_to(const struct curves *cs, const char *algo, double target)
{
    struct ttt r = {RL_INF, RL_INF, RL_INF, 0, 0, 0, 0};
    double v[MAX_CURVES], bound[MAX_CURVES];
    int i, where, nb = 0;
    for (i = 0; i < cs->n; i++)
        if (strcmp(cs->c[i].algo, algo) == 0) {
            v[r.nseeds] = rl_time_to_target(cs->c[i].t, cs->c[i].e, cs->c[i].n, target, &where);
            if (where == -1)
                bound[nb++] = v[r.nseeds];
            r.nseeds++;
        }
    if (!r.nseeds)
        return r;
    r.med = rl_median(v, r.nseeds, &r.lo, &r.hi); /* v is sorted now */
    /* a seed's true time is at most its value: the min is a bound as soon
     * as one seed is, the median if a bound sits at or above its lower
     * middle value, the max if the bound is the max */
    r.lo_bound = nb > 0;
    for (i = 0; i < nb; i++) {
        r.med_bound |= bound[i] >= v[(r.nseeds - 1) / 2];
        r.hi_bound |= bound[i] == r.hi;
    }
    return r;
}

static void ttt_cell(FILE *f, struct ttt r, double t_last)
{
    if (!r.nseeds)
        fprintf(f, " – |");
    else if (r.med == RL_INF)
        fprintf(f, " > %.3g |", t_last);
    else
        fprintf(f, " %s%.3g (%s%.3g – %s%.3g) |", r.med_bound ? "≤ " : "", r.med,
                r.lo_bound ? "≤ " : "", r.lo, r.hi == RL_INF ? ">" : r.hi_bound ? "≤ " : "",
                r.hi == RL_INF ? t_last : r.hi);
}

/* The hybrid's speed-up over the faster baseline, `best` (its median
 * seconds, a bound if best_bound): exact, a lower bound (the hybrid's
 * time is a bound, or the baseline never got there) or an upper bound. */
static void speedup_cell(FILE *f, double best, int best_bound, struct ttt h, double t_last)
{
    if (h.med == RL_INF)
        fprintf(f, " – |");
    else if (best == RL_INF)
        fprintf(f, " > %.2g |", t_last / h.med);
    else if (h.med_bound && best_bound)
        fprintf(f, " – |");
    else
        fprintf(f, " %s%.2f |", h.med_bound ? "≥ " : best_bound ? "≤ " : "", best / h.med);
}

/* One row per target of the ladder that lies at least twice above the
 * reference's noise floor: seconds for pt, sppm, hybrid (`> t`: not
 * reached in that algorithm's own run of t seconds), the hybrid's
 * speed-up over the faster of pt and sppm, and, when the CSV has auto
 * runs, auto's seconds and speed-up. */
static void ttt_rows(FILE *f, const char *scene, const struct curves *cs, const struct curve *m,
                     double floor_, const double *targets, int nt)
{
    double t_last[NALGO], t_base;
    int i, a;
    for (a = 0; a < NALGO; a++)
        t_last[a] = m[a].n ? m[a].t[m[a].n - 1] : 0;
    t_base = t_last[0] > t_last[1] ? t_last[0] : t_last[1];
    for (i = 0; i < nt; i++) {
        struct ttt r[NALGO];
        int b;
        if (targets[i] < 2 * floor_)
            continue;
        fprintf(f, "| %s | %g |", scene, targets[i]);
        for (a = 0; a < NALGO; a++) {
            r[a] = time_to(cs, algo_names[a], targets[i]);
            if (a != AUTO)
                ttt_cell(f, r[a], t_last[a]);
        }
        b = r[1].med < r[0].med;
        speedup_cell(f, r[b].med, r[b].med_bound, r[2], t_base);
        if (m[AUTO].n) {
            ttt_cell(f, r[AUTO], t_last[AUTO]);
            speedup_cell(f, r[b].med, r[b].med_bound, r[AUTO], t_base);
        }
        fprintf(f, "\n");
    }
}

/* The equal-time row: each algorithm's median error at the last
 * checkpoint, the reference's noise and the bias it may share with the
 * hybrid, hybrid / better baseline measured, with the noise removed, in
 * the best and in the worst case (rl_equal_time), and the verdict, which
 * tools/results/results_doc.sh reads from this row, so the table and the text
 * under it cannot disagree; then, when the CSV has auto runs, auto's
 * error, auto / better measured and noise removed, and auto / hybrid. */
static void final_row(FILE *f, const char *scene, const struct curve *m, double floor_, double bias)
{
    static const char *const verdict[4] = {"yes", "yes as measured, not beyond doubt",
                                           "**no** as measured, within the reference's reach",
                                           "**no**"};
    double e[NALGO];
    struct rl_equal r;
    int a;
    for (a = 0; a < NALGO; a++)
        e[a] = m[a].n ? m[a].e[m[a].n - 1] : RL_INF;
    r = rl_equal_time(e, floor_, bias);
    fprintf(f, "| %s | %.3g | %.4f | %.4f | %.4f | %.4f | %.4f | %s | %.3f | %.3f | %.3f | %.3f "
               "| %s |", scene, m[2].n ? m[2].t[m[2].n - 1] : 0.0, e[0], e[1], e[2], floor_, bias,
            algo_names[r.better], r.ratio, r.clean, r.best, r.worst, verdict[r.verdict]);
    if (m[AUTO].n) { /* auto's error, its ratio to the same better baseline, noise removed */
        double ea[3];
        struct rl_equal ra;
        ea[0] = e[0];
        ea[1] = e[1];
        ea[2] = e[AUTO];
        ra = rl_equal_time(ea, floor_, bias);
        fprintf(f, " %.4f | %.3f | %.3f | %.3f |", e[AUTO], ra.ratio, ra.clean, e[AUTO] / e[2]);
    }
    fprintf(f, "\n");
}

static FILE *append(const char *path)
{
    FILE *f = path ? fopen(path, "a") : NULL;
    if (path && !f)
        tool_die(TOOL, "cannot append to", path);
    return f;
}

static int parse_targets(const char *s, double *t)
{
    int n = 0;
    char *end;
    while (n < 32 && *s) {
        t[n] = strtod(s, &end);
        if (end == s || !(t[n] > 0))
            return -1;
        n++;
        s = *end == ',' ? end + 1 : end;
    }
    return n;
}

static int cmd_curves(int argc, char **argv)
{
    static struct curves cs;
    struct curve m[NALGO];
    const char *scene = "scene", *svg = NULL, *md[3] = {NULL, NULL, NULL};
    double floor_ = 0, bias = 0, alpha = 0.7, targets[32];
    int i, a, nt = parse_targets("0.5,0.2,0.1,0.05,0.03,0.02,0.01,0.005", targets);
    FILE *f;
    if (argc < 3)
        return tool_die(TOOL, "curves needs a CSV", NULL);
    for (i = 3; i + 1 < argc; i += 2) {
        if (strcmp(argv[i], "--scene") == 0) scene = argv[i + 1];
        else if (strcmp(argv[i], "--floor") == 0) floor_ = atof(argv[i + 1]);
        else if (strcmp(argv[i], "--bias") == 0) bias = atof(argv[i + 1]);
        else if (strcmp(argv[i], "--alpha") == 0) alpha = atof(argv[i + 1]);
        else if (strcmp(argv[i], "--svg") == 0) svg = argv[i + 1];
        else if (strcmp(argv[i], "--slopes") == 0) md[0] = argv[i + 1];
        else if (strcmp(argv[i], "--ttt") == 0) md[1] = argv[i + 1];
        else if (strcmp(argv[i], "--final") == 0) md[2] = argv[i + 1];
        else if (strcmp(argv[i], "--targets") == 0) {
            if ((nt = parse_targets(argv[i + 1], targets)) < 1)
                return tool_die(TOOL, "bad --targets", argv[i + 1]);
        } else
            return tool_die(TOOL, "unknown option", argv[i]);
    }
    if (i != argc || read_csv(argv[2], &cs))
        return tool_die(TOOL, "bad arguments or CSV", argv[2]);
    for (a = 0; a < NALGO; a++)
        median_curve(&cs, algo_names[a], &m[a]);
    if (svg && write_svg(svg, scene, m, floor_))
        return 1;
    if ((f = append(md[0])) != NULL) {
        slopes_rows(f, scene, m, floor_, alpha);
        fclose(f);
    }
    if ((f = append(md[1])) != NULL) {
        ttt_rows(f, scene, &cs, m, floor_, targets, nt);
        fclose(f);
    }
    if ((f = append(md[2])) != NULL) {
        final_row(f, scene, m, floor_, bias);
        fclose(f);
    }
    return 0;
}

/* The median error (and iterations) of one algorithm at its last
 * checkpoint: one cell of the balance sweep. */
static int cmd_final(int argc, char **argv)
{
    static struct curves cs;
    struct curve m;
    const char *algo = argc >= 5 && strcmp(argv[3], "--algo") == 0 ? argv[4] : "hybrid";
    if (argc < 3 || read_csv(argv[2], &cs))
        return tool_die(TOOL, "final needs a readable CSV", argc >= 3 ? argv[2] : NULL);
    if (!median_curve(&cs, algo, &m))
        return tool_die(TOOL, "no such algorithm in the CSV", algo);
    printf("rel_rmse=%.6g\niterations=%.0f\nseconds=%.4g\n", m.e[m.n - 1], m.it[m.n - 1],
           m.t[m.n - 1]);
    return 0;
}

int main(int argc, char **argv)
{
    const char *c = argc > 1 ? argv[1] : "";
    if (strcmp(c, "curves") == 0)
        return cmd_curves(argc, argv);
    if (strcmp(c, "final") == 0)
        return cmd_final(argc, argv);
    fprintf(stderr, "usage: plot curves|final ... "
                    "(tools/results/plot.c says what each does)\n");
    return 2;
}
