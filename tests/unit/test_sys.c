/* test_sys.c -- the OS seam (sys.h) and io's file identity, in whichever
 * implementation the build chose (POSIX, or ISO C99 with PLATFORM=iso).
 *
 * Oracles: the clock never goes backwards and advances over busy work;
 * the CPU count respects its bounds; raise() after sys_interrupt_catch()
 * sets the flag instead of ending the process; threads, a mutex and a
 * condition hand a counter back and forth; io_file_id tells one file from
 * another (POSIX) or admits it cannot (ISO).  Only ISO C is used here, so
 * the test runs on every target the seam supports.
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>

#include "io.h"
#include "sys.h"
#include "test.h"

static void test_clock(void)
{
    double t0 = sys_seconds(), t1 = t0, x = 1;
    long i;
    /* Busy work until the clock moves (clock() ticks can be 10 ms). */
    for (i = 0; i < 400000000L && t1 <= t0; i++) {
        x = x * 1.0000001 + 1e-9;
        if (i % 100000 == 0)
            t1 = sys_seconds();
    }
    TEST_ASSERT(t0 >= 0, "sys_seconds %g", t0);
    TEST_ASSERT(t1 > t0, "the clock never advanced (%g -> %g, x=%g)", t0, t1, x);
    TEST_ASSERT(sys_seconds() >= t1, "the clock went backwards");
}

static void test_counts(void)
{
    int n = sys_cpu_count(4), one = sys_cpu_count(1);
    TEST_ASSERT(n >= 1 && n <= 4, "sys_cpu_count(4) = %d", n);
    TEST_ASSERT(one == 1, "sys_cpu_count(1) = %d", one);
#if defined(MCPM_ISO) || !MCPM_HAVE_THREADS
    TEST_ASSERT(n == 1, "one CPU without POSIX or threads, got %d", n);
#endif
    TEST_ASSERT(sys_peak_rss_bytes() >= 0, "peak rss %g", sys_peak_rss_bytes());
#ifdef MCPM_ISO
    TEST_ASSERT(sys_peak_rss_bytes() == 0, "ISO cannot say the memory");
    TEST_ASSERT(sys_stderr_is_terminal() == 0, "ISO cannot tell a terminal");
#else
    TEST_ASSERT(sys_peak_rss_bytes() > 0, "getrusage says nothing");
#endif
}

static void test_interrupt(void)
{
    TEST_ASSERT(!sys_interrupted(), "flag set before any signal");
    sys_interrupt_catch();
    raise(SIGINT);
    TEST_ASSERT(sys_interrupted(), "SIGINT did not set the flag");
}

static void test_file_id(void)
{
    const char *a = "scenes/cornell.scene", *b = "scenes/ring.scene";
    struct io_file_id ia, ia2, ib;
    int ha = io_file_id(a, &ia), ha2 = io_file_id("scenes/../scenes/cornell.scene", &ia2);
    int hb = io_file_id(b, &ib), hn = io_file_id("scenes/no such file", &ib);
    TEST_ASSERT(!hn, "a missing file has an identity");
#ifdef MCPM_ISO
    TEST_ASSERT(!ha && !ha2 && !hb, "ISO claims to know file identities");
#else
    TEST_ASSERT(ha && ha2, "no identity for %s", a);
    TEST_ASSERT(io_file_id_equal(&ia, &ia2), "two names of one file differ");
    hb = io_file_id(b, &ib);
    TEST_ASSERT(hb && !io_file_id_equal(&ia, &ib), "two files share an identity");
#endif
}

#if MCPM_HAVE_THREADS
struct ping {
    struct sys_mutex *mu;
    struct sys_cond *cv;
    int turn, count; /* turn 0: main's, 1: the thread's */
};

static void *ping_thread(void *arg)
{
    struct ping *p = arg;
    int i;
    for (i = 0; i < 1000; i++) {
        sys_mutex_lock(p->mu);
        while (p->turn != 1)
            sys_cond_wait(p->cv, p->mu);
        p->count++;
        p->turn = 0;
        sys_cond_broadcast(p->cv);
        sys_mutex_unlock(p->mu);
    }
    return NULL;
}

static void test_threads(void)
{
    struct ping p = {NULL, NULL, 0, 0};
    struct sys_thread *t;
    int i, rc;
    TEST_ASSERT(sys_mutex_new(&p.mu) == 0 && sys_cond_new(&p.cv) == 0, "sync objects");
    rc = sys_thread_start(&t, ping_thread, &p);
    TEST_ASSERT(rc == 0, "thread start: %d", rc);
    if (rc != 0)
        return;
    for (i = 0; i < 1000; i++) {
        sys_mutex_lock(p.mu);
        p.count++;
        p.turn = 1;
        sys_cond_signal(p.cv);
        while (p.turn != 0)
            sys_cond_wait(p.cv, p.mu);
        sys_mutex_unlock(p.mu);
    }
    sys_thread_join(t);
    TEST_ASSERT(p.count == 2000, "ping-pong count %d", p.count);
    sys_cond_free(p.cv);
    sys_mutex_free(p.mu);
    sys_mutex_free(NULL);
    sys_cond_free(NULL);
}
#endif

int main(void)
{
    test_clock();
    test_counts();
    test_interrupt();
    test_file_id();
#if MCPM_HAVE_THREADS
    test_threads();
#endif
    return TEST_REPORT("sys");
}
