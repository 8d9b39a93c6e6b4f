/* parts.c -- the two parts of the hybrid's variance, read two ways
 * (docs/verification.md, "Rendering to an error, and the automatic
 * balance"):
 *
 *   parts SCENE [--size N] [--iterations K] [--seed S]
 *
 * Renders the hybrid (NxN, K iterations, --variance on) and prints, for
 * the PT part and for the photon part, the image's variance summed over
 * pixels and channels as the iterations' spread gives it (v_iid: the PT
 * part's sum of squares, bars_photon_variance) and as the two replicates'
 * difference gives it (v_rep: each part's own term, pixel_bars in bars.c),
 * and the ratio of the two.  v_rep sees what the (0,2)-sequence's
 * stratification of the pixel positions leaves, v_iid does not: where the
 * PT part's ratio is well below 1 the stratification removes that much of
 * its variance, and a balance that read v_iid would see the PT part that
 * much too large.  --balance auto reads v_rep for the PT part (bars_parts).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bars.h"
#include "parse.h"
#include "render.h"
#include "tool.h"

#define TOOL "parts"

/* The four sums of a render that has run (render.bars filled). */
static void sums(const struct render *r, double *pt_iid, double *pt_rep, double *ph_iid,
                 double *ph_rep)
{
    const struct bars *b = &r->bars;
    double sr = (double)b->spp_ref, n0 = r->counters.samples[0] / sr;
    double n1 = r->counters.samples[1] / sr, dn = n0 + n1, wpt = sqrt(n0 * n1) / dn;
    double n = (double)r->counters.iterations;
    size_t p;
    int c;
    *pt_iid = *pt_rep = *ph_iid = *ph_rep = 0;
    for (p = 0; p < b->np; p++) {
        double c0[3], c1[3], vc[3], u0 = 0;
        if (r->an.run_photons) {
            u0 = bars_photon_replicates(b, &r->ppm, p, c0, c1);
            bars_photon_variance(b, &r->ppm, p, vc);
        }
        for (c = 0; c < 3; c++) {
            size_t k = 3 * p + (size_t)c;
            double ss = b->sum2[k] - r->sum[k] * r->sum[k] / dn;
            double d = wpt * (b->rep[k] / (sr * n0) - (r->sum[k] - b->rep[k]) / (sr * n1));
            *pt_iid += (ss > 0 ? ss : 0) / (sr * sr * dn * (n - 1));
            *pt_rep += d * d;
            if (r->an.run_photons && isfinite(vc[c])) {
                double dp = sqrt(u0 * (1 - u0)) * (c0[c] - c1[c]);
                *ph_iid += vc[c];
                *ph_rep += dp * dp;
            }
        }
    }
}

int main(int argc, char **argv)
{
    struct scene s;
    struct render r;
    struct render_opts o;
    struct err e;
    const char *path = NULL;
    int i, size = 256, iters = 32;
    double a, b, c, d;
    render_opts_default(&o);
    o.variance = 1;
    for (i = 1; i < argc; i++) {
        if (i + 1 < argc && strcmp(argv[i], "--size") == 0)
            size = atoi(argv[++i]);
        else if (i + 1 < argc && strcmp(argv[i], "--iterations") == 0)
            iters = atoi(argv[++i]);
        else if (i + 1 < argc && strcmp(argv[i], "--seed") == 0)
            o.seed = (uint64_t)strtoull(argv[++i], NULL, 10);
        else if (argv[i][0] != '-' && !path)
            path = argv[i];
        else
            return tool_die(TOOL, "usage: parts SCENE [--size N] [--iterations K] [--seed S]", argv[i]);
    }
    if (!path || size < 1 || iters < 2)
        return tool_die(TOOL, "usage: parts SCENE [--size N] [--iterations K >= 2] [--seed S]", NULL);
    scene_init(&s);
    if (parse_scene_file(path, &s, &e))
        return fprintf(stderr, "%s:%d: %s\n", e.file, e.line, e.msg), 2;
    s.width = s.height = size;
    if (render_init(&r, &s, &o, &e))
        return tool_die(TOOL, e.msg, path);
    for (i = 0; i < iters; i++)
        if (render_iterate(&r, &e))
            return tool_die(TOOL, e.msg, path);
    sums(&r, &a, &b, &c, &d);
    printf("pt.v_iid=%.6g\npt.v_rep=%.6g\npt.rep_over_iid=%.4g\n", a, b, a > 0 ? b / a : 0.0);
    printf("photons.v_iid=%.6g\nphotons.v_rep=%.6g\nphotons.rep_over_iid=%.4g\n", c, d,
           c > 0 ? d / c : 0.0);
    render_free(&r);
    scene_free(&s);
    return 0;
}
