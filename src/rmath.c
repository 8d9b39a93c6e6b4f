/* rmath.c -- see rmath.h.
 *
 * Every constant is a hexadecimal literal: C99 lets a decimal constant
 * round to either neighbour of the nearest double (6.4.4.2), a hex one is
 * exact.  The Taylor coefficients are (-1)^n/(2n+1)! and (-1)^n/(2n)!
 * rounded to double; RM_PIO2_1 and RM_PIO2_2 are pi/2's first two 33-bit pieces,
 * so k * RM_PIO2_1 and k * RM_PIO2_2 are exact for |k| < 2^20, and RM_PIO2_3 is the
 * rest rounded (pi/2 to about 119 bits in all).
 */
#include "rmath.h"

/* r = x - k pi/2 as hi + lo (|hi| <= pi/4 + tiny); returns k mod 4.
 * x - k*RM_PIO2_1 is exact (Sterbenz: the two are within a factor 2 for
 * k != 0), the subtraction of k*RM_PIO2_2 keeps its rounding error exactly
 * (Knuth's TwoSum), and k*RM_PIO2_3 only feeds the low part. */
static int rm_reduce(double x, double *hi, double *lo)
{
    double kf, t, w, s, bb, err;
    long k;
    if (x > -0x1.921fb54442d18p-1 && x < 0x1.921fb54442d18p-1) { /* |x| < pi/4 */
        *hi = x;
        *lo = 0;
        return 0;
    }
    kf = x * RM_INV_PIO2;
    /* Large arguments: clamp k to what the pieces handle exactly; the
     * answer stays deterministic but no longer accurate (rmath.h). */
    if (kf > RM_K_MAX)
        kf = RM_K_MAX;
    if (kf < -RM_K_MAX)
        kf = -RM_K_MAX;
    k = (long)(kf + (kf >= 0 ? 0.5 : -0.5));
    kf = (double)k;
    t = x - kf * RM_PIO2_1;
    w = kf * RM_PIO2_2;
    s = t - w;
    bb = s - t;
    err = (t - (s - bb)) + (-w - bb);
    err -= kf * RM_PIO2_3;
    *hi = s + err;
    *lo = err - (*hi - s);
    return (int)(k & 3);
}

/* |x| < 2^-27: sin x and tan x round to x itself (the next term, x^3/6
 * or x^3/3, is below 2^-54 of x), and -0 keeps its sign. */
#define RM_TINY(x) ((x) > -0x1p-27 && (x) < 0x1p-27)

/* sin(hi + lo) for |hi| <= pi/4: sin(hi) + lo cos(hi), cos(hi) ~ 1 - hi^2/2. */
static double rm_ksin(double hi, double lo)
{
    double z = hi * hi;
    double p = RM_S2 + z * (RM_S3 + z * (RM_S4 + z * (RM_S5 + z * (RM_S6 + z * (RM_S7 + z * RM_S8)))));
    return hi + ((hi * z) * (RM_S1 + z * p) + (lo - 0.5 * z * lo));
}

/* cos(hi + lo) for |hi| <= pi/4: cos(hi) - lo sin(hi).  1 - z/2 loses up
 * to 2 bits to rounding; w + ((1 - w) - h) gets them back exactly (1 - w
 * is exact by Sterbenz, w lying in [0.69, 1]). */
static double rm_kcos(double hi, double lo)
{
    double z = hi * hi, h = 0.5 * z, w = 1.0 - h;
    double q = RM_C2 + z * (RM_C3 + z * (RM_C4 + z * (RM_C5 + z * (RM_C6 + z * (RM_C7 + z * RM_C8)))));
    return w + (((1.0 - w) - h) + (z * z * q - hi * lo));
}

/* The quadrant picks the kernel and the sign by indexing, not branching
 * (a sampled angle's quadrant is random; see rm_sinf in rmath.h). */
double rm_sin(double x)
{
    double hi, lo, sc[2];
    int q;
    if (x != x || x - x != 0)
        return x - x; /* NaN for NaN and the infinities */
    if (RM_TINY(x))
        return x;
    q = rm_reduce(x, &hi, &lo);
    sc[0] = rm_ksin(hi, lo);
    sc[1] = rm_kcos(hi, lo);
    return sc[q & 1] * (double)(1 - (q & 2));
}

double rm_cos(double x)
{
    double hi, lo, sc[2];
    int q;
    if (x != x || x - x != 0)
        return x - x;
    q = rm_reduce(x, &hi, &lo);
    sc[0] = rm_ksin(hi, lo);
    sc[1] = rm_kcos(hi, lo);
    return sc[(q & 1) ^ 1] * (double)(1 - ((q + 1) & 2));
}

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
