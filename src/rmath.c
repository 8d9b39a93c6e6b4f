/* rmath.c -- see rmath.h.
 *
 * Only the double tangent lives here: sin and cos of both precisions are
 * inline in rmath.h, so that a call of each on one angle shares the work.
 */
#include "rmath.h"

double rm_tan(double x)
{
    double hi, lo;
    int q;
    if (x != x || x - x != 0)
        return x - x;
    if (RM_TINY(x))
        return x;
    q = rm_reduce(x, &hi, &lo);
    /* tan = sin/cos in quadrants 0 and 2, -cos/sin in 1 and 3 */
    if (q & 1)
        return -rm_kcos(hi, lo) / rm_ksin(hi, lo);
    return rm_ksin(hi, lo) / rm_kcos(hi, lo);
}
