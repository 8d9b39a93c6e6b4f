/* test_rmath.c -- mcpm's own sin, cos, tan (src/rmath.c) against libm.
 *
 * Oracles: libm, in the widest type it has.  On x86-64 sinl/cosl/tanl
 * carry 64 bits, so the measured error is rmath's own; where long double
 * is double (ARM) the reference is itself off by up to about one ulp, so
 * the bound is one ulp wider there; where libm is far off (mingw-w64's
 * sinl, see ref_good) only the bits are judged.  Arguments: 200,000 uniform
 * in [-8 pi, 8 pi], 20,000 within 1e-6 of a multiple of pi/2 (where the
 * reduction cancels), 20,000 log-uniform in [2^-30, 2^19 pi], and the
 * special values.  The worst errors are printed, and asserted: double
 * sin/cos <= 1 ulp, tan <= 2.5 ulp (2.01 measured: a quotient of two
 * results of 0.78 ulp each); float (computed in double, rounded once)
 * <= 1 ulp of float for all three, and correctly rounded in at least
 * 99.9 % of the cases.  Everywhere: a hash of the bits of all results, and
 * a few single results, must equal x86-64's (the point of rmath).
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rmath.h"
#include "rng.h"
#include "test.h"

#if LDBL_MANT_DIG > DBL_MANT_DIG
#define REF_WIDE 1
#else
#define REF_WIDE 0
#endif

enum { F_SIN, F_COS, F_TAN };

static long double ref(int f, double x)
{
#if REF_WIDE
    long double lx = (long double)x;
    return f == F_SIN ? sinl(lx) : f == F_COS ? cosl(lx) : tanl(lx);
#else
    return f == F_SIN ? sin(x) : f == F_COS ? cos(x) : tan(x);
#endif
}

static double mine(int f, double x)
{
    return f == F_SIN ? rm_sin(x) : f == F_COS ? rm_cos(x) : rm_tan(x);
}

static float mine_f(int f, float x)
{
    return f == F_SIN ? rm_sinf(x) : f == F_COS ? rm_cosf(x) : rm_tanf(x);
}

/* The size of one unit in the last place of y, for `mant` mantissa bits. */
static long double ulp_of(long double y, int mant)
{
    int e;
    frexp((double)y, &e);
    return (long double)ldexp(1.0, e - mant);
}

/* Is libm good enough to judge rmath?  sin of the double nearest 1024 pi
 * (that double is 1024 times the one nearest pi) is 1024 pi minus it,
 * -0x1.1a62633145c07p-43 rounded; mingw-w64's sinl, like an x87 fsin,
 * reduces with a 66-bit pi and is off by millions of ulps near multiples
 * of pi/2.  Then only the bits are checked. */
static int ref_good(void)
{
    volatile double x = 0x1.921fb54442d18p+11; /* volatile: no folding by the compiler */
    long double r = ref(F_SIN, x), want = -(long double)0x1.1a62633145c07p-43;
    return fabsl(r - want) <= ulp_of(want, DBL_MANT_DIG);
}

static uint64_t mix(uint64_t h, uint64_t v)
{
    return rng_mix64(h ^ v);
}

/* The i-th test argument of n. */
static double arg(uint64_t i, int n)
{
    struct rng r = rng_make(12345, i, 0, 0);
    double u = rng_uniform_d(&r);
    if ((int)i < n * 10 / 12)
        return (2 * u - 1) * 8 * MCPM_PI;
    if (i % 2) /* near k pi/2 */
        return floor(u * 64) * (MCPM_PI / 2) + (u - 0.5) * 2e-6;
    return ldexp(1.0, -30 + (int)(u * 51)) * (1 + u); /* up to ~2^21 */
}

/* The bits of every result over the arguments below, as computed on
 * x86-64 with glibc: each platform must reproduce them exactly. */
static const uint64_t bits_want[3] = {
    UINT64_C(0x8e05c71a1fc25394), UINT64_C(0x0f66205c40fd2917), UINT64_C(0x63292d81c2d1c6bb)};

static void test_accuracy(void)
{
    static const char *name[3] = {"sin", "cos", "tan"};
    const int n = 240000, good = ref_good();
    int f, i;
    if (!good)
        printf("  libm's sin(1024 pi) is off by more than 1 ulp: accuracy not judged, bits only\n");
    for (f = 0; f < 3; f++) {
        long double worst = 0, worst_f = 0;
        double at = 0, at_f = 0;
        long exact_f = 0, tested = 0;
        uint64_t h = 0;
        for (i = 0; i < n; i++) {
            double x = arg((uint64_t)i, n), y = mine(f, x);
            float xf = (float)x, yf = mine_f(f, xf);
            long double r = ref(f, x), rf = ref(f, (double)xf);
            long double e = fabsl((long double)y - r) / ulp_of(r, DBL_MANT_DIG);
            long double ef = fabsl((long double)yf - rf) / ulp_of(rf, FLT_MANT_DIG);
            uint64_t u;
            uint32_t uf;
            memcpy(&u, &y, sizeof u);
            memcpy(&uf, &yf, sizeof uf);
            h = mix(mix(h, u), uf);
            if (x > 0x1p19 * MCPM_PI)
                continue; /* outside the exact reduction (rmath.h) */
            tested++;
            if (e > worst) {
                worst = e;
                at = x;
            }
            if (ef > worst_f) {
                worst_f = ef;
                at_f = (double)xf;
            }
            exact_f += yf == (float)rf;
        }
        printf("  %s: bits %016llx\n", name[f], (unsigned long long)h);
        TEST_ASSERT(h == bits_want[f], "%s: the results' bits differ from x86-64's", name[f]);
        if (!good)
            continue;
        printf("  %s: max %.3f ulp (x=%.17g), float max %.3f ulp (x=%.9g), float correctly "
               "rounded %.4f %%\n",
               name[f], (double)worst, at, (double)worst_f, at_f,
               100.0 * (double)exact_f / (double)tested);
        TEST_ASSERT(worst <= (f == F_TAN ? 2.5L : 1.0L) + (REF_WIDE ? 0 : 1),
                    "%s: %.3f ulp at %.17g", name[f], (double)worst, at);
        TEST_ASSERT(worst_f <= 1.0L, "%sf: %.3f ulp at %.9g", name[f], (double)worst_f, at_f);
        TEST_ASSERT(exact_f >= tested - tested / 1000, "%sf: only %ld of %ld correctly rounded",
                    name[f], exact_f, tested);
        TEST_ASSERT(tested > n * 99 / 100, "%s: %ld arguments tested", name[f], tested);
    }
}

static void test_special(void)
{
    double inf = HUGE_VAL, nan = inf - inf, negz = -0.0;
    TEST_ASSERT(rm_sin(0.0) == 0 && !signbit(rm_sin(0.0)), "sin(+0)");
    TEST_ASSERT(rm_sin(negz) == 0 && signbit(rm_sin(negz)), "sin(-0) keeps the sign");
    TEST_ASSERT(rm_cos(0.0) == 1 && rm_cosf(0.0f) == 1, "cos(0)");
    TEST_ASSERT(rm_tan(negz) == 0 && signbit(rm_tan(negz)), "tan(-0)");
    TEST_ASSERT(isnan(rm_sin(inf)) && isnan(rm_cos(-inf)) && isnan(rm_tan(nan)), "inf/nan");
    TEST_ASSERT(isnan(rm_sinf((float)inf)) && isnan(rm_cosf((float)nan)), "float inf/nan");
    TEST_ASSERT(rm_sin(1e-300) == 1e-300 && rm_sinf(1e-30f) == 1e-30f, "tiny sin is x");
    {
        int i, odd = 1;
        for (i = 0; i < 10000; i++) {
            double x = arg((uint64_t)i, 12);
            odd &= rm_sin(-x) == -rm_sin(x) && rm_cos(-x) == rm_cos(x) && rm_tan(-x) == -rm_tan(x);
        }
        TEST_ASSERT(odd, "sin and tan odd, cos even, bit for bit");
    }
}

/* Bits of a few results as computed on x86-64; every platform must give
 * exactly these, whatever its libm (float ones as they feed the images). */
static void test_bits(void)
{
    static const struct {
        float x;
        uint32_t s, c, t;
    } g[4] = {
        {0.5f, 0x3ef57744u, 0x3f60a940u, 0x3f0bda7bu},
        {2.39996314f, 0x3f2cecf0u, 0xbf3cc434u, 0xbf6a845bu},
        {6.2831850f, 0xb4a22169u, 0x3f800000u, 0xb4a22169u},
        {100.5f, 0xbcfd9fc2u, 0x3f7fe095u, 0xbcfdbee5u},
    };
    int i;
    for (i = 0; i < 4; i++) {
        float v[3];
        uint32_t u[3];
        v[0] = rm_sinf(g[i].x);
        v[1] = rm_cosf(g[i].x);
        v[2] = rm_tanf(g[i].x);
        memcpy(u, v, sizeof u);
        TEST_ASSERT(u[0] == g[i].s && u[1] == g[i].c && u[2] == g[i].t,
                    "x=%.9g: %08lx %08lx %08lx", (double)g[i].x, (unsigned long)u[0],
                    (unsigned long)u[1], (unsigned long)u[2]);
    }
}

int main(void)
{
    test_accuracy();
    test_special();
    test_bits();
    return TEST_REPORT("rmath");
}
