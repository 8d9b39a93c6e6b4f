/* rmse.c -- compare two PFM images: `rmse A.pfm B.pfm [--max-rel X]`.
 *
 * Prints the RMSE over all pixels and channels, the relative RMSE (RMSE /
 * mean of B), the two image means and the largest absolute difference.
 * With --max-rel X it exits 1 when the relative RMSE exceeds X, so a script
 * can check a render against a reference output with a tolerance (bit-exact
 * references are not portable across libms, docs/porting.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"

int main(int argc, char **argv)
{
    struct img a, b;
    struct err e;
    double se = 0, ma = 0, mb = 0, mx = 0, rel, max_rel = -1;
    size_t i, n;
    if (argc != 3 && !(argc == 5 && strcmp(argv[3], "--max-rel") == 0)) {
        fprintf(stderr, "usage: rmse A.pfm B.pfm [--max-rel X]\n");
        return 2;
    }
    if (argc == 5)
        max_rel = atof(argv[4]);
    if (img_read_pfm(argv[1], &a, &e) || img_read_pfm(argv[2], &b, &e)) {
        fprintf(stderr, "rmse: %s: %s\n", e.file[0] ? e.file : "?", e.msg);
        return 2;
    }
    if (a.w != b.w || a.h != b.h) {
        fprintf(stderr, "rmse: sizes differ: %dx%d vs %dx%d\n", a.w, a.h, b.w, b.h);
        return 2;
    }
    n = (size_t)a.w * (size_t)a.h * 3;
    for (i = 0; i < n; i++) {
        double d = (double)a.rgb[i] - (double)b.rgb[i];
        se += d * d;
        ma += (double)a.rgb[i];
        mb += (double)b.rgb[i];
        if (fabs(d) > mx)
            mx = fabs(d);
    }
    ma /= (double)n;
    mb /= (double)n;
    /* Relative to the reference's mean; a black reference makes any
     * non-black image infinitely far, and NaN anywhere fails the check. */
    rel = mb > 0 ? sqrt(se / (double)n) / mb : (se > 0 ? (double)INFINITY : (se == 0 ? 0.0 : se));
    printf("rmse=%.6g\nrel_rmse=%.6g\nmean_a=%.6g\nmean_b=%.6g\nmax_abs_diff=%.6g\n",
           sqrt(se / (double)n), rel, ma, mb, mx);
    img_free(&a);
    img_free(&b);
    return max_rel >= 0 && !(rel <= max_rel) ? 1 : 0;
}
