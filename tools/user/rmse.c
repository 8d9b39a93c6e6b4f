/* rmse.c -- compare two PFM images: `rmse A.pfm B.pfm [--max-rel X]`.
 *
 * Prints the RMSE over all pixels and channels, the relative RMSE (RMSE /
 * mean of B), the two image means and the largest absolute difference.
 * With --max-rel X it exits 1 when the relative RMSE exceeds X, so a script
 * can check a render against a reference output with a tolerance (bit-exact
 * references are not portable across libms, docs/porting.md). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"

int main(int argc, char **argv)
{
    struct img a, b;
    struct img_diff d;
    struct err e;
    double max_rel = -1;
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
    if (img_difference(&a, &b, &d, &e)) {
        fprintf(stderr, "rmse: %s\n", e.msg);
        return 2;
    }
    printf("rmse=%.6g\nrel_rmse=%.6g\nmean_a=%.6g\nmean_b=%.6g\nmax_abs_diff=%.6g\n", d.rmse,
           d.rel_rmse, d.mean_a, d.mean_b, d.max_abs);
    img_free(&a);
    img_free(&b);
    return max_rel >= 0 && !(d.rel_rmse <= max_rel) ? 1 : 0;
}
