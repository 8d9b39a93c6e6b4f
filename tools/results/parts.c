/* parts.c -- the two parts of the hybrid's variance, read two ways
 * (docs/verification.md, "Rendering to an error, and the automatic
 * balance"):
 *
 *   parts SCENE [--size N] [--iterations K] [--seed S] [--photons D,E]
 *
 * Renders the hybrid (NxN, K iterations, --variance on; D stored / E
 * emitted photons per pass, mcpm's defaults without) and prints, for
 * the PT part and for the photon part, the image's variance summed over
 * pixels and channels as the iterations' spread gives it (v_iid: the PT
 * part's sum of squares, bars_photon_variance) and as the two replicates'
 * difference gives it (v_rep: each part's own term, pixel_bars in bars.c),
 * and the ratio of the two.  v_rep sees what the (0,2)-sequence's
 * stratification of the pixel positions leaves, v_iid does not: where the
 * PT part's ratio is well below 1 the stratification removes that much of
 * its variance, and a balance that read v_iid would see the PT part that
 * much too large.  --balance auto reads v_rep for the PT part (bars_parts).
 * It also prints the photon noise in the photon part's v_iid
 * (bars_photon_shot) and its share: the rest is the noise of the
 * hitpoints, which more photons per pass do not reduce.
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

/* The four sums of a render that has run (render.bars filled): the two
 * the balance reads from bars_parts (the PT part's v_rep, the photons'
 * v_iid), and the other two, the PT part's sum of squares as v_iid
 * (bars.h) and the photon part's own term of v_rep (pixel_bars). */
static void sums(const struct render *r, double *pt_iid, double *pt_rep, double *ph_iid,
                 double *ph_rep, double *shot)
{
    const struct bars *b = &r->bars;
    const struct sppm_state *ppm = r->an.run_photons ? &r->ppm : NULL;
    double sr = (double)b->spp_ref, dn = (r->counters.samples[0] + r->counters.samples[1]) / sr;
    double n = (double)r->counters.iterations;
    size_t p;
    int c;
    bars_parts(b, r->sum, r->counters.iterations, r->counters.samples, ppm, pt_rep, ph_iid, shot);
    *pt_iid = *ph_rep = 0;
    for (p = 0; p < b->np; p++) {
        double c0[3], c1[3], u0 = ppm ? bars_photon_replicates(b, ppm, p, c0, c1) : 0;
        for (c = 0; c < 3; c++) {
            size_t k = 3 * p + (size_t)c;
            double ss = b->sum2[k] - r->sum[k] * r->sum[k] / dn;
            double dp = ppm ? sqrt(u0 * (1 - u0)) * (c0[c] - c1[c]) : 0;
            *pt_iid += (ss > 0 ? ss : 0) / (sr * sr * dn * (n - 1));
            if (isfinite(dp))
                *ph_rep += dp * dp;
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
    double a, b, c, d, sh;
    render_opts_default(&o);
    o.variance = 1;
    for (i = 1; i < argc; i++) {
        if (i + 1 < argc && strcmp(argv[i], "--size") == 0)
            size = atoi(argv[++i]);
        else if (i + 1 < argc && strcmp(argv[i], "--iterations") == 0)
            iters = atoi(argv[++i]);
        else if (i + 1 < argc && strcmp(argv[i], "--seed") == 0)
            o.seed = (uint64_t)strtoull(argv[++i], NULL, 10);
        else if (i + 1 < argc && strcmp(argv[i], "--photons") == 0 &&
                 sscanf(argv[i + 1], "%ld,%ld", &o.photons_deposit, &o.photons_emit) == 2 &&
                 o.photons_deposit > 0 && o.photons_emit > 0)
            i++;
        else if (argv[i][0] != '-' && !path)
            path = argv[i];
        else
            return tool_die(TOOL, "usage: parts SCENE [--size N] [--iterations K] [--seed S] [--photons D,E]", argv[i]);
    }
    if (!path || size < 1 || iters < 2)
        return tool_die(TOOL, "usage: parts SCENE [--size N] [--iterations K >= 2] [--seed S] [--photons D,E]", NULL);
    scene_init(&s);
    if (parse_scene_file(path, &s, &e))
        return fprintf(stderr, "%s:%d: %s\n", e.file, e.line, e.msg), 2;
    s.width = s.height = size;
    if (render_init(&r, &s, &o, &e))
        return tool_die(TOOL, e.msg, path);
    for (i = 0; i < iters; i++)
        if (render_iterate(&r, &e))
            return tool_die(TOOL, e.msg, path);
    sums(&r, &a, &b, &c, &d, &sh);
    printf("pt.v_iid=%.6g\npt.v_rep=%.6g\npt.rep_over_iid=%.4g\n", a, b, a > 0 ? b / a : 0.0);
    printf("photons.v_iid=%.6g\nphotons.v_rep=%.6g\nphotons.rep_over_iid=%.4g\n", c, d,
           c > 0 ? d / c : 0.0);
    printf("photons.v_shot=%.6g\nphotons.shot_over_iid=%.4g\n", sh, c > 0 ? sh / c : 0.0);
    render_free(&r);
    scene_free(&s);
    return 0;
}
