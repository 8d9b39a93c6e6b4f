/* err.h -- errors are values.
 *
 * A function that can fail returns int (0 = ok, -1 = error) and fills a
 * caller-owned `struct err`.  The library never prints or exits; main.c
 * prints `file:line: message` (or just `message` when no file is known) and
 * chooses the exit status [docs/design.md, "Errors are values"; Lua, llex.c].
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
    size_t oom; /* > 0: out of memory, an allocation of this many bytes failed */
};

/* Warnings: located messages about input that was accepted, but not all of
 * it as written (an MTL statement skipped, a material replaced by the
 * default).  The library collects them (it never prints) with at most one
 * record per kind -- `kind` is a short key such as "Kd xyz" -- counting
 * the repeats; the CLI prints them.  Kinds beyond ERR_WARN_MAX are only
 * counted in `dropped`.  Zero-initialised memory is an empty list. */
#define ERR_WARN_MAX 16
#define ERR_KIND_MAX 32

struct err_warnings {
    int n;       /* records in use, <= ERR_WARN_MAX */
    int dropped; /* warnings of kinds that found no free record */
    char kind[ERR_WARN_MAX][ERR_KIND_MAX];
    int count[ERR_WARN_MAX]; /* occurrences of that kind, >= 1 */
    struct err at[ERR_WARN_MAX]; /* the first occurrence: file, line, message */
};

/* Record a warning of `kind` at (file, line); a kind already recorded only
 * has its count raised (the first message is kept).  NULL-safe. */
void err_warn(struct err_warnings *w, const char *kind, const char *file, int line,
              const char *fmt, ...)
#if defined(__GNUC__) || defined(__clang__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;

/* The record of warnings of `kind` in w, or NULL; *count (when not NULL)
 * gets how often that kind occurred (0 if never). */
const struct err *err_warning_find(const struct err_warnings *w, const char *kind, int *count);

/* Drop the record of `kind` (it spoke of something no longer so: a
 * definition replaced, a camera given).  NULL-safe. */
void err_warning_forget(struct err_warnings *w, const char *kind);

/* Clear an error record. */
void err_clear(struct err *e);

/* Out of memory: "out of memory allocating N bytes (M MiB) for WHAT" at
 * (file, line), and e->oom = bytes (at least 1), so the CLI can exit 1 (a
 * runtime failure) rather than 2 (bad input).  Returns -1. */
int err_oom(struct err *e, const char *file, int line, const char *what, size_t bytes);

/* Fill `e` (if non-NULL) with a location and a printf-style message;
 * returns -1 so callers can write `return err_set(e, ...)`.  The file name
 * and the message pass through err_escape(), so user text quoted in a
 * message (a token, a path, an expression) can never put a raw control
 * byte on the user's terminal. */
int err_set(struct err *e, const char *file, int line, const char *fmt, ...)
#if defined(__GNUC__) || defined(__clang__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* Copy NUL-terminated `s` into out[0..n) (always terminated, cut before
 * an escape that would not fit), writing each control byte (< 0x20, 0x7f)
 * as \xNN and the UTF-8 byte-order mark EF BB BF as \ufeff.  Other bytes,
 * UTF-8 included, pass unchanged.  Returns the length written.  The one
 * escaper of the program: err_set uses it for every message. */
size_t err_escape(char *out, size_t n, const char *s);

/* Keep e->msg but move the error to (file, line); returns -1.  For errors
 * of location-free functions (the scene appenders: out of memory). */
int err_at(struct err *e, const char *file, int line);

/* Format the record as "file:line: msg" (or "msg") into buf. */
void err_format(const struct err *e, char *buf, size_t n);

#endif
