/* sys.h -- the operating-system seam: clock, CPU count, memory, terminal,
 * interrupts and threads.
 *
 * What it does: every call mcpm makes outside ISO C99 and outside the file
 * system goes through here (the file system is io.c's half of the seam;
 * docs/porting.md names both).  Two implementations sit in sys.c, chosen
 * at build time:
 *
 *   POSIX (the default): clock_gettime(CLOCK_MONOTONIC), sysconf,
 *   getrusage, isatty, sigaction.
 *   ISO C99 only (-DMCPM_ISO, `make PLATFORM=iso`): clock() for time, one
 *   CPU, no memory figure, no terminal, ISO signal() for the interrupt.
 *
 * The threads (sys_thread_*, sys_mutex_*, sys_cond_*) exist only when
 * MCPM_HAVE_THREADS (port.h) is 1 and use pthreads; with THREADS=0 (the
 * default of PLATFORM=iso) they are not even declared, so nothing can
 * reference them.  They follow pthreads' meaning, one object per malloc'd
 * handle, so a port to another thread API rewrites only their bodies.
 *
 * Owns: the one mutable global of the program, the interrupt flag (a
 * signal handler can reach nothing else [C99 7.14.1.1]).
 * Thread-safety: all functions may be called from any thread; the thread
 * objects are as safe as their pthread counterparts.
 */
#ifndef MCPM_SYS_H
#define MCPM_SYS_H

#include "port.h"

/* Seconds on a clock that never goes backwards, for timings and --time.
 * POSIX: CLOCK_MONOTONIC wall time.  ISO: clock(), which is processor time
 * on most systems (wall time on Windows' C library); 0 if unavailable. */
double sys_seconds(void);

/* Online CPUs, at least 1 and at most `cap`; 1 when the OS cannot say,
 * in the single-threaded build and under PLATFORM=iso. */
int sys_cpu_count(int cap);

/* Peak resident memory of the process in bytes, 0 where it cannot say
 * (ISO, or a system without getrusage). */
double sys_peak_rss_bytes(void);

/* 1 if standard error is a terminal (a progress line makes sense); always
 * 0 under ISO, which cannot tell. */
int sys_stderr_is_terminal(void);

/* From now on SIGINT and SIGTERM only set the flag sys_interrupted()
 * returns, so the caller can finish its iteration and write the image. */
void sys_interrupt_catch(void);
int sys_interrupted(void);

#if MCPM_HAVE_THREADS
struct sys_thread;
struct sys_mutex;
struct sys_cond;

/* Each returns 0, or an errno-style code (for strerror) with *out NULL. */
int sys_thread_start(struct sys_thread **out, void *(*fn)(void *), void *arg);
int sys_mutex_new(struct sys_mutex **out);
int sys_cond_new(struct sys_cond **out);

/* Wait for the thread's function to return, then free the handle. */
void sys_thread_join(struct sys_thread *t);
/* Free a mutex or condition nobody waits on; NULL is a no-op. */
void sys_mutex_free(struct sys_mutex *m);
void sys_cond_free(struct sys_cond *c);

void sys_mutex_lock(struct sys_mutex *m);
void sys_mutex_unlock(struct sys_mutex *m);
/* Atomically unlock m and sleep until woken, then relock m; may wake
 * spuriously, so callers loop on their predicate. */
void sys_cond_wait(struct sys_cond *c, struct sys_mutex *m);
void sys_cond_signal(struct sys_cond *c);
void sys_cond_broadcast(struct sys_cond *c);
#endif

#endif
