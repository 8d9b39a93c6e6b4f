/* rmath.h -- mcpm's own sine, cosine and tangent, the same bits everywhere.
 *
 * What it does: libm's sin/cos/tan are not correctly rounded, and libms
 * differ in the last bit (docs/porting.md, "Float reproducibility: what
 * changes the bits"), and one flipped bit in a sampled direction changes a
 * path.  These are written with + - * / on IEEE doubles only, which every
 * C99 platform with FLT_EVAL_METHOD 0 rounds identically, so an image no
 * longer depends on the libm.  port.h maps r_sin, r_cos, r_tan here.
 *
 * Method: x = k pi/2 + r with pi/2 in three parts (Cody and Waite), r kept
 * as a double-double, then the Taylor series of sin and cos on |r| <=
 * pi/4 (degree 17 and 16: the truncation is below 2^-58 relative), and the
 * quadrant k mod 4 picks the sign and function.  The float versions do
 * the same in double with shorter series and round once.  All are inline
 * here but the double tangent (rmath.c), so that sin and cos of one angle
 * side by side share one reduction.  Accuracy, asserted by
 * tests/unit/test_rmath.c against libm: double sin/cos within 1 ulp, tan
 * within 2.5 ulp, float sin/cos/tan within 0.5 ulp plus the one double
 * rounding (the measured errors: docs/porting.md, "rmath: sine, cosine and
 * tangent without libm").
 * The reduction is exact for |x| < 2^19 pi (k fits in 20 bits); beyond it
 * the result is still the same on every platform but loses accuracy as |x|
 * grows -- mcpm's arguments are angles below 2 pi.  NaN and infinities give
 * NaN.
 *
 * Thread-safety: pure functions.
 */
#ifndef MCPM_RMATH_H
#define MCPM_RMATH_H

/* port.h includes this file before it defines MCPM_INLINE. */
#define MCPM_RM_INLINE static inline

double rm_tan(double x);

/* Every constant is a hexadecimal literal: C99 lets a decimal constant
 * round to either neighbour of the nearest double (6.4.4.2), a hex one is
 * exact.  The Taylor coefficients are (-1)^n/(2n+1)! and (-1)^n/(2n)!
 * rounded to double; RM_PIO2_1 and RM_PIO2_2 are pi/2's first two 33-bit
 * pieces, so k * RM_PIO2_1 and k * RM_PIO2_2 are exact for |k| < 2^20, and
 * RM_PIO2_3 is the rest rounded (pi/2 to about 119 bits in all). */
#define RM_PIO2_1 0x1.921fb54400000p+0
#define RM_PIO2_2 0x1.0b4611a600000p-34
#define RM_PIO2_3 0x1.3198a2e037073p-69
#define RM_INV_PIO2 0x1.45f306dc9c883p-1
#define RM_K_MAX 0x1.ffffep19 /* 2^20 - 1: |x| up to about 2^19 pi */

#define RM_S1 -0x1.5555555555555p-3
#define RM_S2 0x1.1111111111111p-7
#define RM_S3 -0x1.a01a01a01a01ap-13
#define RM_S4 0x1.71de3a556c734p-19
#define RM_S5 -0x1.ae64567f544e4p-26
#define RM_S6 0x1.6124613a86d09p-33
#define RM_S7 -0x1.ae7f3e733b81fp-41
#define RM_S8 0x1.952c77030ad4ap-49

#define RM_C2 0x1.5555555555555p-5
#define RM_C3 -0x1.6c16c16c16c17p-10
#define RM_C4 0x1.a01a01a01a01ap-16
#define RM_C5 -0x1.27e4fb7789f5cp-22
#define RM_C6 0x1.1eed8eff8d898p-29
#define RM_C7 -0x1.93974a8c07c9dp-37
#define RM_C8 0x1.ae7f3e733b81fp-45

/* r = x - k pi/2 as hi + lo (|hi| <= pi/4 + tiny); returns k mod 4.
 * x - k*RM_PIO2_1 is exact (Sterbenz: the two are within a factor 2 for
 * k != 0), the subtraction of k*RM_PIO2_2 keeps its rounding error exactly
 * (Knuth's TwoSum), and k*RM_PIO2_3 only feeds the low part. */
MCPM_RM_INLINE int rm_reduce(double x, double *hi, double *lo)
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
MCPM_RM_INLINE double rm_ksin(double hi, double lo)
{
    double z = hi * hi;
    double p = RM_S2 + z * (RM_S3 + z * (RM_S4 + z * (RM_S5 + z * (RM_S6 + z * (RM_S7 + z * RM_S8)))));
    return hi + ((hi * z) * (RM_S1 + z * p) + (lo - 0.5 * z * lo));
}

/* cos(hi + lo) for |hi| <= pi/4: cos(hi) - lo sin(hi).  1 - z/2 loses up
 * to 2 bits to rounding; w + ((1 - w) - h) gets them back exactly (1 - w
 * is exact by Sterbenz, w lying in [0.69, 1]). */
MCPM_RM_INLINE double rm_kcos(double hi, double lo)
{
    double z = hi * hi, h = 0.5 * z, w = 1.0 - h;
    double q = RM_C2 + z * (RM_C3 + z * (RM_C4 + z * (RM_C5 + z * (RM_C6 + z * (RM_C7 + z * RM_C8)))));
    return w + (((1.0 - w) - h) + (z * z * q - hi * lo));
}

/* The quadrant picks the kernel and the sign by indexing, not branching
 * (a sampled angle's quadrant is random). */
MCPM_RM_INLINE double rm_sin(double x)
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

MCPM_RM_INLINE double rm_cos(double x)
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

/* The float versions, inline so that r_sin(phi) and r_cos(phi) side by
 * side share one reduction and both series (the compiler merges the
 * identical arithmetic), as glibc fuses sinf and cosf into sincosf (the
 * cost against it: docs/porting.md, "rmath: sine, cosine and tangent
 * without libm").  A float argument reduced in double keeps about 2^-60
 * relative accuracy, and degree 13 and 14 leave a truncation below 2^-45,
 * far under float's 2^-24: the one rounding to float is then correct but
 * in about one case in 2^20 (tests/unit/test_rmath.c counts them). */
MCPM_RM_INLINE double rm_reducef(float x, int *q)
{
    double d = (double)x, kf = d * RM_INV_PIO2;
    if (kf > RM_K_MAX)
        kf = RM_K_MAX;
    if (kf < -RM_K_MAX)
        kf = -RM_K_MAX;
    /* Round to the nearest integer without a branch: adding 1.5 * 2^52
     * leaves no fraction bits (IEEE round to nearest, FLT_EVAL_METHOD 0,
     * which port.h insists on). */
    kf = (kf + 0x1.8p52) - 0x1.8p52;
    *q = (int)((long)kf & 3);
    return ((d - kf * RM_PIO2_1) - kf * RM_PIO2_2) - kf * RM_PIO2_3;
}

MCPM_RM_INLINE double rm_ksinf(double r)
{
    double z = r * r;
    return r + r * z * (RM_S1 + z * (RM_S2 + z * (RM_S3 + z * (RM_S4 + z * (RM_S5 + z * RM_S6)))));
}

MCPM_RM_INLINE double rm_kcosf(double r)
{
    double z = r * r;
    return 1.0 + z * (-0.5 + z * (RM_C2 + z * (RM_C3 + z * (RM_C4 + z * (RM_C5 + z * (RM_C6 + z * RM_C7))))));
}

/* The quadrant picks sin(r) or cos(r) and a sign by indexing, not by
 * branching: a sampled angle's quadrant is random, and mispredicted
 * branches cost more than the series. */
MCPM_RM_INLINE float rm_sinf(float x)
{
    int q;
    double r, sc[2];
    if (x != x || x - x != 0)
        return x - x; /* NaN for NaN and the infinities */
    r = rm_reducef(x, &q);
    if (r == 0)
        return x; /* only x = +-0 reduces to 0: keep its sign */
    sc[0] = rm_ksinf(r);
    sc[1] = rm_kcosf(r);
    return (float)(sc[q & 1] * (double)(1 - (q & 2)));
}

MCPM_RM_INLINE float rm_cosf(float x)
{
    int q;
    double r, sc[2];
    if (x != x || x - x != 0)
        return x - x;
    r = rm_reducef(x, &q);
    sc[0] = rm_ksinf(r);
    sc[1] = rm_kcosf(r);
    return (float)(sc[(q & 1) ^ 1] * (double)(1 - ((q + 1) & 2)));
}

MCPM_RM_INLINE float rm_tanf(float x)
{
    int q;
    double r, s, c;
    if (x != x || x - x != 0)
        return x - x;
    r = rm_reducef(x, &q);
    if (r == 0)
        return x;
    s = rm_ksinf(r);
    c = rm_kcosf(r);
    return (float)(q & 1 ? -c / s : s / c);
}

#endif
