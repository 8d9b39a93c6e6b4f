/* sys.c -- see sys.h.
 *
 * Layout: the shared interrupt flag, then one section per implementation
 * (POSIX, ISO C99), then the threads.  A port to a new OS replaces the
 * bodies of one section; the declarations in sys.h stay.  Each section
 * includes its own headers, so the ISO build sees no POSIX header at all.
 */
#include <errno.h>
#include <signal.h>
#include <stdlib.h>
#include <time.h>

#include "sys.h"

/* The handler may touch only a volatile sig_atomic_t [C99 7.14.1.1]. */
static volatile sig_atomic_t sys_flag;

static void sys_on_signal(int sig)
{
    (void)sig;
    sys_flag = 1;
}

int sys_interrupted(void)
{
    return sys_flag != 0;
}

#ifndef MCPM_ISO
/* ---- POSIX ---------------------------------------------------------------- */
#include <sys/resource.h>
#include <unistd.h>

double sys_seconds(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0)
        return 0.0;
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

int sys_cpu_count(int cap)
{
    /* _SC_NPROCESSORS_ONLN is a common extension, not POSIX.1-2008. */
#if MCPM_HAVE_THREADS && defined(_SC_NPROCESSORS_ONLN)
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    if (n < 1)
        return 1;
    return n > cap ? cap : (int)n;
#else
    (void)cap;
    return 1;
#endif
}

double sys_peak_rss_bytes(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0)
        return 0;
#if defined(__APPLE__)
    return (double)ru.ru_maxrss; /* bytes on macOS (not tested) */
#else
    return (double)ru.ru_maxrss * 1024.0; /* kilobytes on Linux and the BSDs */
#endif
}

int sys_stderr_is_terminal(void)
{
    return isatty(2);
}

void sys_interrupt_catch(void)
{
    /* sigaction, not signal(): System V signal() resets the handler after
     * the first signal, so a second Ctrl-C would kill the write. */
    struct sigaction sa = {0};
    sa.sa_handler = sys_on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

#else
/* ---- ISO C99 only ----------------------------------------------------------- */

double sys_seconds(void)
{
    clock_t c = clock();
    return c == (clock_t)-1 ? 0.0 : (double)c / (double)CLOCKS_PER_SEC;
}

int sys_cpu_count(int cap)
{
    (void)cap;
    return 1;
}

double sys_peak_rss_bytes(void)
{
    return 0;
}

int sys_stderr_is_terminal(void)
{
    return 0;
}

void sys_interrupt_catch(void)
{
    /* ISO signal(); where the handler is reset after one signal the next
     * one ends the process, as it would without mcpm's handler. */
    signal(SIGINT, sys_on_signal);
    signal(SIGTERM, sys_on_signal);
}
#endif

#if MCPM_HAVE_THREADS
/* ---- threads: pthreads ---------------------------------------------------- */
#include <pthread.h>

struct sys_thread {
    pthread_t t;
};
struct sys_mutex {
    pthread_mutex_t m;
};
struct sys_cond {
    pthread_cond_t c;
};

int sys_thread_start(struct sys_thread **out, void *(*fn)(void *), void *arg)
{
    struct sys_thread *t = malloc(sizeof *t);
    int rc = t ? pthread_create(&t->t, NULL, fn, arg) : ENOMEM;
    if (rc != 0) {
        free(t);
        t = NULL;
    }
    *out = t;
    return rc;
}

void sys_thread_join(struct sys_thread *t)
{
    pthread_join(t->t, NULL);
    free(t);
}

int sys_mutex_new(struct sys_mutex **out)
{
    struct sys_mutex *m = malloc(sizeof *m);
    int rc = m ? pthread_mutex_init(&m->m, NULL) : ENOMEM;
    if (rc != 0) {
        free(m);
        m = NULL;
    }
    *out = m;
    return rc;
}

void sys_mutex_free(struct sys_mutex *m)
{
    if (m)
        pthread_mutex_destroy(&m->m);
    free(m);
}

int sys_cond_new(struct sys_cond **out)
{
    struct sys_cond *c = malloc(sizeof *c);
    int rc = c ? pthread_cond_init(&c->c, NULL) : ENOMEM;
    if (rc != 0) {
        free(c);
        c = NULL;
    }
    *out = c;
    return rc;
}

void sys_cond_free(struct sys_cond *c)
{
    if (c)
        pthread_cond_destroy(&c->c);
    free(c);
}

void sys_mutex_lock(struct sys_mutex *m)
{
    pthread_mutex_lock(&m->m);
}

void sys_mutex_unlock(struct sys_mutex *m)
{
    pthread_mutex_unlock(&m->m);
}

void sys_cond_wait(struct sys_cond *c, struct sys_mutex *m)
{
    pthread_cond_wait(&c->c, &m->m);
}

void sys_cond_signal(struct sys_cond *c)
{
    pthread_cond_signal(&c->c);
}

void sys_cond_broadcast(struct sys_cond *c)
{
    pthread_cond_broadcast(&c->c);
}
#endif
