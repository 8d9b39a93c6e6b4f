/* plot.c -- the figures and tables of docs/results.md (tools/results.sh):
 *
 *   plot curves CSV --scene S --floor F [--svg OUT] [--slopes MD] [--ttt MD]
 *               [--final MD] [--alpha A] [--targets 0.2,0.1,...]
 *   plot final CSV [--algo A]
 *   plot images --ref REF.pfm --dir D --name S [--scale K]
 *               --rect NAME=x,y,w,h ... ALGO=IMAGE.pfm ...
 *   plot colorbar OUT.svg
 *
 * curves reads build/convergence's --csv lines of one scene (a curve per
 * algorithm and seed, relative RMSE at checkpoints in time) and writes the
 * paper's Fig. 3 as an SVG (the median over seeds of each algorithm, the
 * reference's noise floor dashed), and appends markdown rows to three
 * tables: the fitted slopes next to theory's, the seconds to reach each
 * target error, and the equal-time errors at the last checkpoint.
 * final prints one algorithm's median error at the last checkpoint (the
 * balance sweep).  images writes PNG crops and per-pixel error maps;
 * colorbar their scale (tools/refcombine.c makes the references).  The
 * pure parts are in results_lib.h. */
#include "results_lib.h"

#include "img.h"

#define MAX_CURVES 64
#define NALGO 3
static const char *const algo_names[NALGO] = {"pt", "sppm", "hybrid"};
static const char *const algo_colours[NALGO] = {"#1f77b4", "#2ca02c", "#d62728"};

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

static int die(const char *msg, const char *what)
{
    fprintf(stderr, "plot: %s%s%s\n", msg, what ? ": " : "", what ? what : "");
    return 2;
}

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
        return in ? fclose(in), die("empty CSV", path) : die("cannot read", path);
    for (i = 0; i < 5; i++)
        if ((col[i] = column(line, names[i])) < 0)
            return fclose(in), die("CSV header lacks a column", names[i]);
    while (fgets(line, sizeof line, in)) {
        struct curve *c;
        line[strcspn(line, "\r\n")] = '\0';
        if (!line[0] || line[0] == '#' || split(line, f) <= col[4] ||
            strcmp(f[col[0]], "algo") == 0)
            continue;
        c = curve_of(cs, f[col[0]], strtoul(f[col[1]], NULL, 10));
        if (!c || c->n == RL_MAX_POINTS)
            return fclose(in), die("too many curves or points", path);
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
        p.s[p.nseries] = (struct rl_series){algo_names[a], algo_colours[a], 0, m[a].n, {0}, {0}};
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
        return die("cannot write", path);
    if (rl_svg_plot(f, &p) | fclose(f))
        return die("cannot write", path);
    return 0;
}

/* The converged part of a median curve: checkpoints with at least 8
 * iterations (past the start-up, where one iteration is a large share of
 * the time) and an error at least twice the reference's noise floor
 * (below that the floor flattens the curve). */
static int converged_part(const struct curve *m, double floor_, double *x, double *y)
{
    int k, n = 0;
    for (k = 0; k < m->n; k++)
        if (m->it[k] >= 8 && m->e[k] >= 2 * floor_) {
            x[n] = m->t[k];
            y[n++] = m->e[k];
        }
    return n;
}

static void slopes_rows(FILE *f, const char *scene, const struct curve *m, double floor_,
                        double alpha)
{
    int a;
    for (a = 0; a < NALGO; a++) {
        double x[RL_MAX_POINTS], y[RL_MAX_POINTS], s;
        int n = converged_part(&m[a], floor_, x, y);
        char theory[96];
        if (!m[a].n)
            continue;
        rl_fit_loglog(x, y, n, &s);
        if (a == 0)
            snprintf(theory, sizeof theory, "-0.5");
        else if (a == 1)
            snprintf(theory, sizeof theory, "-%.2f (noise -%.2f, bias -%.2f)",
                     alpha / 2 < 1 - alpha ? alpha / 2 : 1 - alpha, alpha / 2, 1 - alpha);
        else
            snprintf(theory, sizeof theory, "-0.5 while PT's noise dominates, -%.2f at the end",
                     alpha / 2 < 1 - alpha ? alpha / 2 : 1 - alpha);
        if (s == s)
            fprintf(f, "| %s | %s | %.2f | %d (%.3g-%.3g s) | %s |\n", scene, algo_names[a], s, n,
                    x[0], x[n - 1], theory);
        else
            fprintf(f, "| %s | %s | n/a | %d | %s |\n", scene, algo_names[a], n, theory);
    }
}

/* Seconds each seed of `algo` needs to reach `target`: median, min, max,
 * and whether every seed was already there at its first checkpoint. */
struct ttt {
    double med, lo, hi;
    int all_before, nseeds;
};

static struct ttt time_to(const struct curves *cs, const char *algo, double target)
{
    struct ttt r = {RL_INF, RL_INF, RL_INF, 1, 0};
    double v[MAX_CURVES];
    int i, where;
    for (i = 0; i < cs->n; i++)
        if (strcmp(cs->c[i].algo, algo) == 0) {
            v[r.nseeds++] = rl_time_to_target(cs->c[i].t, cs->c[i].e, cs->c[i].n, target, &where);
            r.all_before &= where == -1;
        }
    if (r.nseeds)
        r.med = rl_median(v, r.nseeds, &r.lo, &r.hi);
    return r;
}

static void ttt_cell(FILE *f, struct ttt r, double t_last)
{
    if (!r.nseeds)
        fprintf(f, " – |");
    else if (r.med == RL_INF)
        fprintf(f, " > %.3g |", t_last);
    else if (r.all_before)
        fprintf(f, " ≤ %.3g |", r.hi);
    else if (r.hi == RL_INF)
        fprintf(f, " %.3g (%.3g – >%.3g) |", r.med, r.lo, t_last);
    else
        fprintf(f, " %.3g (%.3g – %.3g) |", r.med, r.lo, r.hi);
}

/* One row per target of the ladder that lies at least twice above the
 * reference's noise floor: seconds for pt, sppm, hybrid and the hybrid's
 * speed-up over the faster of pt and sppm. */
static void ttt_rows(FILE *f, const char *scene, const struct curves *cs, const struct curve *m,
                     double floor_, const double *targets, int nt)
{
    double t_last = 0;
    int i, a;
    for (a = 0; a < NALGO; a++)
        if (m[a].n && m[a].t[m[a].n - 1] > t_last)
            t_last = m[a].t[m[a].n - 1];
    for (i = 0; i < nt; i++) {
        struct ttt r[NALGO];
        double best;
        if (targets[i] < 2 * floor_)
            continue;
        fprintf(f, "| %s | %g |", scene, targets[i]);
        for (a = 0; a < NALGO; a++) {
            r[a] = time_to(cs, algo_names[a], targets[i]);
            ttt_cell(f, r[a], t_last);
        }
        best = r[0].med < r[1].med ? r[0].med : r[1].med;
        if (r[2].all_before) /* the hybrid's time is at most r[2].hi */
            fprintf(f, " ≥ %.2g |\n", (best == RL_INF ? t_last : best) / r[2].hi);
        else if (r[2].med == RL_INF)
            fprintf(f, " – |\n");
        else if (best == RL_INF)
            fprintf(f, " > %.2g |\n", t_last / r[2].med);
        else
            fprintf(f, " %.2f |\n", best / r[2].med);
    }
}

/* The equal-time row: each algorithm's median error at the last
 * checkpoint, the ratio hybrid / better baseline, the same ratio with the
 * reference's noise taken out in quadrature (E[rmse^2] = error^2 +
 * floor^2 when the reference's noise is independent of the image's), and
 * whether the project's target (ratio <= 0.5) is met. */
static void final_row(FILE *f, const char *scene, const struct curve *m, double floor_)
{
    double e[NALGO], c[NALGO], best, cbest;
    int a;
    for (a = 0; a < NALGO; a++) {
        e[a] = m[a].n ? m[a].e[m[a].n - 1] : RL_INF;
        c[a] = e[a] * e[a] > floor_ * floor_ ? sqrt(e[a] * e[a] - floor_ * floor_) : 0;
    }
    best = e[0] < e[1] ? e[0] : e[1];
    cbest = c[0] < c[1] ? c[0] : c[1];
    fprintf(f, "| %s | %.3g | %.4f | %.4f | %.4f | %.4f | %.2f | %.2f | %s |\n", scene,
            m[2].n ? m[2].t[m[2].n - 1] : 0.0, e[0], e[1], e[2], floor_, e[2] / best,
            cbest > 0 ? c[2] / cbest : (double)NAN, e[2] / best <= 0.5 ? "yes" : "**no**");
}

static FILE *append(const char *path)
{
    FILE *f = path ? fopen(path, "a") : NULL;
    if (path && !f)
        die("cannot append to", path);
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
    double floor_ = 0, alpha = 0.7, targets[32];
    int i, a, nt = parse_targets("0.5,0.2,0.1,0.05,0.03,0.02,0.01,0.005", targets);
    FILE *f;
    if (argc < 3)
        return die("curves needs a CSV", NULL);
    for (i = 3; i + 1 < argc; i += 2) {
        if (strcmp(argv[i], "--scene") == 0) scene = argv[i + 1];
        else if (strcmp(argv[i], "--floor") == 0) floor_ = atof(argv[i + 1]);
        else if (strcmp(argv[i], "--alpha") == 0) alpha = atof(argv[i + 1]);
        else if (strcmp(argv[i], "--svg") == 0) svg = argv[i + 1];
        else if (strcmp(argv[i], "--slopes") == 0) md[0] = argv[i + 1];
        else if (strcmp(argv[i], "--ttt") == 0) md[1] = argv[i + 1];
        else if (strcmp(argv[i], "--final") == 0) md[2] = argv[i + 1];
        else if (strcmp(argv[i], "--targets") == 0) {
            if ((nt = parse_targets(argv[i + 1], targets)) < 1)
                return die("bad --targets", argv[i + 1]);
        } else
            return die("unknown option", argv[i]);
    }
    if (i != argc || read_csv(argv[2], &cs))
        return die("bad arguments or CSV", argv[2]);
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
        final_row(f, scene, m, floor_);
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
        return die("final needs a readable CSV", argc >= 3 ? argv[2] : NULL);
    if (!median_curve(&cs, algo, &m))
        return die("no such algorithm in the CSV", algo);
    printf("rel_rmse=%.6g\niterations=%.0f\nseconds=%.4g\n", m.e[m.n - 1], m.it[m.n - 1],
           m.t[m.n - 1]);
    return 0;
}

struct rect {
    char name[32];
    int x, y, w, h;
};

/* 8-bit sRGB -> the linear value img_write_png encodes back to it. */
static float linear_of(unsigned char c)
{
    double v = c / 255.0;
    return (float)(v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4));
}

/* Pixel (x, y)'s channel mean, the quantity the error maps compare. */
static double lum(const struct img *im, int x, int y)
{
    const float *p = im->rgb + 3 * ((size_t)y * (size_t)im->w + (size_t)x);
    return ((double)p[0] + (double)p[1] + (double)p[2]) / 3;
}

static double mean_lum(const struct img *im)
{
    double s = 0;
    int x, y;
    for (y = 0; y < im->h; y++)
        for (x = 0; x < im->w; x++)
            s += lum(im, x, y);
    return s / ((double)im->w * im->h);
}

/* Writes the rectangle r of src, each pixel scaled to k x k (nearest, so
 * the noise stays visible), as a PNG. */
static int write_crop(const struct img *src, const struct rect *r, int k, const char *path)
{
    struct img o;
    struct err e;
    int x, y, c, rc;
    if (img_alloc(&o, r->w * k, r->h * k, &e))
        return die("out of memory", path);
    for (y = 0; y < o.h; y++)
        for (x = 0; x < o.w; x++)
            for (c = 0; c < 3; c++)
                o.rgb[3 * ((size_t)y * o.w + x) + c] =
                    src->rgb[3 * ((size_t)(r->y + y / k) * src->w + (size_t)(r->x + x / k)) + c];
    rc = img_write_file(&o, path, &e);
    img_free(&o);
    return rc ? die(e.msg, path) : 0;
}

/* White outlines of the crop rectangles, so a reader finds them. */
static void outline(struct img *o, const struct rect *r, int nr)
{
    int i, x, y, c;
    for (i = 0; i < nr; i++)
        for (y = r[i].y; y < r[i].y + r[i].h; y++)
            for (x = r[i].x; x < r[i].x + r[i].w; x++)
                if (y == r[i].y || y == r[i].y + r[i].h - 1 || x == r[i].x ||
                    x == r[i].x + r[i].w - 1)
                    for (c = 0; c < 3; c++)
                        o->rgb[3 * ((size_t)y * o->w + x) + c] = 1.0f;
}

/* The error map: |image - reference| / reference per pixel on the
 * channel mean, the reference floored at 1 % of its image mean (black
 * background would divide by zero), coloured on a log scale from 1 % to
 * 100 % (plot colorbar draws the scale). */
static int write_errmap(const struct img *im, const struct img *ref, const struct rect *r, int nr,
                        const char *path)
{
    struct img o;
    struct err e;
    double floor_ = 0.01 * mean_lum(ref);
    int x, y, c, rc;
    if (img_alloc(&o, im->w, im->h, &e))
        return die("out of memory", path);
    for (y = 0; y < im->h; y++)
        for (x = 0; x < im->w; x++) {
            double rv = lum(ref, x, y), d = fabs(lum(im, x, y) - rv);
            unsigned char rgb[3];
            rl_colour(rl_errpos(d / (rv > floor_ ? rv : floor_), 0.01, 1.0), rgb);
            for (c = 0; c < 3; c++)
                o.rgb[3 * ((size_t)y * o.w + x) + c] = linear_of(rgb[c]);
        }
    outline(&o, r, nr);
    rc = img_write_file(&o, path, &e);
    img_free(&o);
    return rc ? die(e.msg, path) : 0;
}

/* Relative RMSE inside r: RMSE over its pixels and channels / the
 * reference's mean there. */
static double region_rel_rmse(const struct img *im, const struct img *ref, const struct rect *r)
{
    double s2 = 0, sr = 0;
    int x, y, c;
    for (y = r->y; y < r->y + r->h; y++)
        for (x = r->x; x < r->x + r->w; x++)
            for (c = 0; c < 3; c++) {
                size_t i = 3 * ((size_t)y * ref->w + x) + c;
                double d = (double)im->rgb[i] - (double)ref->rgb[i];
                s2 += d * d;
                sr += (double)ref->rgb[i];
            }
    return sr > 0 ? sqrt(s2 / (3.0 * r->w * r->h)) / (sr / (3.0 * r->w * r->h)) : (double)NAN;
}

static int parse_rect(const char *s, struct rect *r, int w, int h)
{
    const char *eq = strchr(s, '=');
    if (!eq || eq - s >= (long)sizeof r->name ||
        sscanf(eq + 1, "%d,%d,%d,%d", &r->x, &r->y, &r->w, &r->h) != 4)
        return -1;
    memcpy(r->name, s, (size_t)(eq - s));
    r->name[eq - s] = '\0';
    return r->x >= 0 && r->y >= 0 && r->w > 0 && r->h > 0 && r->x + r->w <= w && r->y + r->h <= h
               ? 0
               : -1;
}

/* One image's files and its markdown row: a crop per rectangle, the
 * error map (not for the reference itself), relative RMSE per region. */
static int one_image(const char *label, const struct img *im, const struct img *ref,
                     const struct rect *r, int nr, int k, const char *dir, const char *name)
{
    char path[1024];
    int i, isref = strcmp(label, "ref") == 0;
    printf("| %s |", label);
    for (i = 0; i < nr; i++) {
        snprintf(path, sizeof path, "%s/%s-%s-%s.png", dir, name, label, r[i].name);
        if (write_crop(im, &r[i], k, path))
            return 1;
        if (!isref)
            printf(" %.4f |", region_rel_rmse(im, ref, &r[i]));
    }
    if (!isref) {
        struct rect all = {"all", 0, 0, ref->w, ref->h};
        snprintf(path, sizeof path, "%s/%s-%s-err.png", dir, name, label);
        if (write_errmap(im, ref, r, nr, path))
            return 1;
        printf(" %.4f |", region_rel_rmse(im, ref, &all));
    }
    printf("\n");
    return 0;
}

static int cmd_images(int argc, char **argv)
{
    struct img ref, im;
    struct err e;
    struct rect r[4];
    const char *refp = NULL, *dir = ".", *name = "scene";
    int i, nr = 0, k = 3, rc = 0;
    for (i = 2; i + 1 < argc && argv[i][0] == '-'; i += 2) {
        if (strcmp(argv[i], "--ref") == 0) refp = argv[i + 1];
        else if (strcmp(argv[i], "--dir") == 0) dir = argv[i + 1];
        else if (strcmp(argv[i], "--name") == 0) name = argv[i + 1];
        else if (strcmp(argv[i], "--scale") == 0) k = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--rect") != 0 || nr == 4 || !refp)
            return die("bad option (give --ref before --rect)", argv[i]);
        else if (img_read_pfm(refp, &ref, &e) || parse_rect(argv[i + 1], &r[nr++], ref.w, ref.h))
            return die("bad --ref or --rect", argv[i + 1]);
        else
            img_free(&ref);
    }
    if (!refp || k < 1 || k > 16 || img_read_pfm(refp, &ref, &e))
        return die("images needs a readable --ref", refp);
    if (one_image("ref", &ref, &ref, r, nr, k, dir, name))
        return 1;
    for (; i < argc && rc == 0; i++) {
        const char *eq = strchr(argv[i], '=');
        char label[32];
        if (!eq || eq - argv[i] >= (long)sizeof label || img_read_pfm(eq + 1, &im, &e))
            return die("expected ALGO=IMAGE.pfm", argv[i]);
        memcpy(label, argv[i], (size_t)(eq - argv[i]));
        label[eq - argv[i]] = '\0';
        rc = im.w != ref.w || im.h != ref.h ? die("size differs from the reference", eq + 1)
                                             : one_image(label, &im, &ref, r, nr, k, dir, name);
        img_free(&im);
    }
    img_free(&ref);
    return rc;
}

/* The colour bar of the error maps as an SVG: the map sampled in 64
 * steps, ticks at 1, 3, 10, 30 and 100 %. */
static int cmd_colorbar(int argc, char **argv)
{
    static const double ticks[5] = {0.01, 0.03, 0.1, 0.3, 1.0};
    FILE *f;
    int i;
    if (argc != 3 || !(f = fopen(argv[2], "w")))
        return die("colorbar needs an output file", argc >= 3 ? argv[2] : NULL);
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
               "width=\"440\" height=\"70\" font-family=\"sans-serif\" font-size=\"12\">\n"
               "<rect width=\"440\" height=\"70\" fill=\"white\"/>\n");
    for (i = 0; i < 64; i++) {
        unsigned char c[3];
        rl_colour((i + 0.5) / 64, c);
        fprintf(f, "<rect x=\"%.2f\" y=\"22\" width=\"6.3\" height=\"20\" fill=\"#%02x%02x%02x\"/>\n",
                20 + i * 6.25, c[0], c[1], c[2]);
    }
    for (i = 0; i < 5; i++) {
        double x = 20 + 400 * rl_errpos(ticks[i], 0.01, 1.0);
        fprintf(f, "<line x1=\"%.1f\" y1=\"42\" x2=\"%.1f\" y2=\"48\" stroke=\"black\"/>\n"
                   "<text x=\"%.1f\" y=\"62\" text-anchor=\"middle\">%g %%</text>\n",
                x, x, x, ticks[i] * 100);
    }
    fprintf(f, "<text x=\"220\" y=\"15\" text-anchor=\"middle\">|image - reference| / reference "
               "(channel mean), log scale</text>\n</svg>\n");
    return fclose(f) ? die("cannot write", argv[2]) : 0;
}

int main(int argc, char **argv)
{
    const char *c = argc > 1 ? argv[1] : "";
    if (strcmp(c, "curves") == 0)
        return cmd_curves(argc, argv);
    if (strcmp(c, "final") == 0)
        return cmd_final(argc, argv);
    if (strcmp(c, "images") == 0)
        return cmd_images(argc, argv);
    if (strcmp(c, "colorbar") == 0)
        return cmd_colorbar(argc, argv);
    fprintf(stderr, "usage: plot curves|final|images|colorbar ... "
                    "(tools/plot.c says what each does)\n");
    return 2;
}
