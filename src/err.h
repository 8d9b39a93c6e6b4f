/* err.h -- errors are values.
 *
 * A function that can fail returns int (0 = ok, -1 = error) and fills a
 * caller-owned `struct err`.  The library never prints or exits; main.c
 * prints `file:line: message` (or just `message` when no file is known) and
 * chooses the exit status [DESIGN.md, "Errors are values"; Lua llex.c].
 *
 * Thread-safety: a struct err is owned by one thread.
 */
#ifndef MCPM_ERR_H
#define MCPM_ERR_H

#include <stdarg.h>
#include <stddef.h>

#define ERR_MSG_MAX 512
#define ERR_FILE_MAX 512

struct err {
    char file[ERR_FILE_MAX]; /* "" when the error is not tied to a file */
    int line;                /* 1-based; 0 when unknown */
    char msg[ERR_MSG_MAX];
};

/* Clear an error record. */
void err_clear(struct err *e);

/* Fill `e` (if non-NULL) with a location and a printf-style message;
 * returns -1 so callers can write `return err_set(e, ...)`. */
int err_set(struct err *e, const char *file, int line, const char *fmt, ...)
#if defined(__GNUC__) || defined(__clang__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* Keep e->msg but move the error to (file, line); returns -1.  For errors
 * of location-free functions (the scene appenders: out of memory). */
int err_at(struct err *e, const char *file, int line);

/* Format the record as "file:line: msg" (or "msg") into buf. */
void err_format(const struct err *e, char *buf, size_t n);

#endif
