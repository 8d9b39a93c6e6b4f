/* test.h -- mcpm's whole test framework (after Redis' testhelp.h).
 *
 * Each tests/KIND/test_NAME.c is one binary.  TEST_ASSERT / TEST_NEAR count a
 * check, print the failing ones with file:line, and TEST_REPORT() prints
 * "# NAME: P passed, F failed" and returns the exit status.  tests/run.sh
 * sums the binaries' counts into the one closing line "N passed, N failed".
 */
#ifndef MCPM_TEST_H
#define MCPM_TEST_H

#include <math.h>
#include <stdio.h>

static int test_passed_, test_failed_;

#define TEST_ASSERT(cond, ...)                                               \
    do {                                                                     \
        if (cond) {                                                          \
            test_passed_++;                                                  \
        } else {                                                             \
            test_failed_++;                                                  \
            printf("FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);           \
            printf(__VA_ARGS__);                                             \
            printf("\n");                                                    \
        }                                                                    \
    } while (0)

/* |a - b| <= tol, with both converted to double. */
#define TEST_NEAR(a, b, tol, what)                                           \
    do {                                                                     \
        double ta_ = (double)(a), tb_ = (double)(b), tt_ = (double)(tol);    \
        if (fabs(ta_ - tb_) <= tt_) {                                        \
            test_passed_++;                                                  \
        } else {                                                             \
            test_failed_++;                                                  \
            printf("FAIL %s:%d: %s: %.9g vs %.9g (tol %.3g)\n", __FILE__,    \
                   __LINE__, what, ta_, tb_, tt_);                           \
        }                                                                    \
    } while (0)

/* Print the binary's tally; returns the process exit status. */
#define TEST_REPORT(name)                                                    \
    (printf("# %s: %d checks passed, %d failed\n", name, test_passed_,       \
            test_failed_),                                                   \
     test_failed_ ? 1 : 0)

#endif
