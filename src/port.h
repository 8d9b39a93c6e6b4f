/* port.h -- the one portability header of mcpm.
 *
 * What it does: picks the scalar type `real` (float by default, double with
 * -DMCPM_REAL_DOUBLE), maps the maths calls onto it (r_sqrt, r_sin, ...), and
 * holds the few compiler checks the project needs.  Every other file
 * includes this first (directly or through vec.h).  The OS calls are in
 * sys.c and io.c; docs/porting.md says which files a porter edits.  Accumulators (pixel sums, tau, N, energy totals) are
 * always `double`, whatever `real` is [docs/design.md, "Numbers"].
 *
 * Thread-safety: constants and pure inline functions only.
 */
#ifndef MCPM_PORT_H
#define MCPM_PORT_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "rmath.h"

/* The maths an image depends on must give the same bits on every
 * platform: sqrt, fabs, floor, fmin and fmax are exact in IEEE arithmetic
 * (any libm), sin, cos and tan are mcpm's own (rmath.h), because libms
 * round them differently (docs/porting.md, "libm").  atan2, acos, pow, exp
 * and log stay libm's: only tests and tools call them, no code in src/
 * (keep it so, or add them to rmath). */
#ifdef MCPM_REAL_DOUBLE
typedef double real;
#define R(x) (x)
#define r_sqrt sqrt
#define r_sin rm_sin
#define r_cos rm_cos
#define r_tan rm_tan
#define r_atan2 atan2
#define r_acos acos
#define r_fabs fabs
#define r_pow pow
#define r_exp exp
#define r_log log
#define r_floor floor
#define r_fmin fmin
#define r_fmax fmax
#define REAL_MAX DBL_MAX
#define REAL_EPSILON DBL_EPSILON
#define REAL_NAME "double"
#else
typedef float real;
#define R(x) (x##f)
#define r_sqrt sqrtf
#define r_sin rm_sinf
#define r_cos rm_cosf
#define r_tan rm_tanf
#define r_atan2 atan2f
#define r_acos acosf
#define r_fabs fabsf
#define r_pow powf
#define r_exp expf
#define r_log logf
#define r_floor floorf
#define r_fmin fminf
#define r_fmax fmaxf
#define REAL_MAX FLT_MAX
#define REAL_EPSILON FLT_EPSILON
#define REAL_NAME "float"
#endif

#define MCPM_PI 3.14159265358979323846
#define R_PI ((real)MCPM_PI)
#define R_INV_PI ((real)(1.0 / MCPM_PI))

/* C99 has `inline`, but a plain `static inline` in a header is the portable
 * spelling that every compiler of the last 25 years accepts. */
#define MCPM_INLINE static inline

/* MCPM_PREFETCH(p): a hint to start loading the cache line at p, which
 * must point into (or one past) an object.  It changes no result, only
 * when memory arrives: the BVH traversal asks for the nodes it will visit
 * next while it still works on the current one (docs/performance.md,
 * "What the BVH does, and why").
 * gcc and clang have the builtin; elsewhere it is nothing. */
#if defined(__GNUC__) || defined(__clang__)
#define MCPM_PREFETCH(p) __builtin_prefetch(p)
#else
#define MCPM_PREFETCH(p) ((void)(p))
#endif

/* isfinite() is a C99 macro; wrap it so the call sites read as intent. */
#define r_isfinite(x) (isfinite(x))

/* Build-time switch for the single-threaded configuration: with THREADS=0
 * the Makefile passes -DMCPM_NO_THREADS and nothing includes <pthread.h>. */
#ifdef MCPM_NO_THREADS
#define MCPM_HAVE_THREADS 0
#else
#define MCPM_HAVE_THREADS 1
#endif

/* Excess precision (x87 without SSE, s390x gcc in ISO mode) silently changes
 * every float result, so images and the tests' exact comparisons differ from
 * other platforms.  Refuse such a build unless asked; docs/porting.md lists
 * the switches (-msse2 -mfpmath=sse, -fexcess-precision=fast).  tcc has no
 * FLT_EVAL_METHOD, hence the #ifdef. */
#if defined(FLT_EVAL_METHOD) && !defined(MCPM_ALLOW_EXCESS_PRECISION)
#if FLT_EVAL_METHOD != 0 && FLT_EVAL_METHOD != -1
#error "FLT_EVAL_METHOD != 0: build with -msse2 -mfpmath=sse (i686) or -fexcess-precision=fast (s390x), or define MCPM_ALLOW_EXCESS_PRECISION (docs/porting.md)"
#endif
#endif

#define MCPM_VERSION "0.1.0"

#endif
