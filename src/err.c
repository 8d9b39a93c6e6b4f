/* err.c -- see err.h. */
#include <stdio.h>
#include <string.h>

#include "err.h"

void err_clear(struct err *e)
{
    if (!e)
        return;
    e->file[0] = '\0';
    e->line = 0;
    e->msg[0] = '\0';
    e->oom = 0;
}

int err_oom(struct err *e, const char *file, int line, const char *what, size_t bytes)
{
    err_set(e, file, line, "out of memory allocating %llu bytes (%.1f MiB) for %s",
            (unsigned long long)bytes, (double)bytes / 1048576.0, what);
    if (e)
        e->oom = bytes ? bytes : 1;
    return -1;
}

size_t err_escape(char *out, size_t n, const char *s)
{
    static const char hex[] = "0123456789abcdef";
    const unsigned char *u = (const unsigned char *)s;
    size_t k = 0;
    if (n == 0)
        return 0;
    for (; *u; u++) {
        char esc[8];
        size_t m = 1;
        esc[0] = (char)*u;
        if (u[0] == 0xEF && u[1] == 0xBB && u[2] == 0xBF) {
            memcpy(esc, "\\ufeff", 6); /* invisible in a terminal, so named */
            m = 6;
            u += 2;
        } else if (*u < 0x20 || *u == 0x7f) {
            esc[0] = '\\', esc[1] = 'x', esc[2] = hex[*u >> 4], esc[3] = hex[*u & 15];
            m = 4;
        }
        if (k + m >= n)
            break; /* never split an escape */
        memcpy(out + k, esc, m);
        k += m;
    }
    out[k] = '\0';
    return k;
}

int err_set(struct err *e, const char *file, int line, const char *fmt, ...)
{
    char raw[ERR_MSG_MAX];
    va_list ap;
    if (!e)
        return -1;
    err_escape(e->file, sizeof e->file, file ? file : "");
    e->line = line;
    e->oom = 0;
    va_start(ap, fmt);
    vsnprintf(raw, sizeof raw, fmt, ap);
    va_end(ap);
    err_escape(e->msg, sizeof e->msg, raw);
    return -1;
}

int err_at(struct err *e, const char *file, int line)
{
    size_t n;
    if (!e)
        return -1;
    n = file ? strlen(file) : 0;
    if (n >= sizeof e->file)
        n = sizeof e->file - 1;
    memmove(e->file, file ? file : "", n);
    e->file[n] = '\0';
    e->line = line;
    return -1;
}

void err_format(const struct err *e, char *buf, size_t n)
{
    if (e->file[0] && e->line > 0)
        snprintf(buf, n, "%s:%d: %s", e->file, e->line, e->msg);
    else if (e->file[0])
        snprintf(buf, n, "%s: %s", e->file, e->msg);
    else
        snprintf(buf, n, "%s", e->msg);
}

/* The index of kind's record in w, or -1. */
static int warning_index(const struct err_warnings *w, const char *kind)
{
    int i;
    for (i = 0; i < w->n; i++)
        if (strncmp(w->kind[i], kind, ERR_KIND_MAX - 1) == 0)
            return i;
    return -1;
}

const struct err *err_warning_find(const struct err_warnings *w, const char *kind, int *count)
{
    int i = w ? warning_index(w, kind) : -1;
    if (count)
        *count = i < 0 ? 0 : w->count[i];
    return i < 0 ? NULL : &w->at[i];
}

void err_warning_forget(struct err_warnings *w, const char *kind)
{
    int i = w ? warning_index(w, kind) : -1, j;
    if (i < 0)
        return;
    for (j = i + 1; j < w->n; j++) {
        memcpy(w->kind[j - 1], w->kind[j], sizeof w->kind[j]);
        w->count[j - 1] = w->count[j];
        w->at[j - 1] = w->at[j];
    }
    w->n--;
}

void err_warn(struct err_warnings *w, const char *kind, const char *file, int line,
              const char *fmt, ...)
{
    char raw[ERR_MSG_MAX];
    va_list ap;
    int i;
    if (!w)
        return;
    if ((i = warning_index(w, kind)) >= 0) {
        w->count[i]++;
        return;
    }
    if (w->n == ERR_WARN_MAX) {
        w->dropped++;
        return;
    }
    va_start(ap, fmt);
    vsnprintf(raw, sizeof raw, fmt, ap);
    va_end(ap);
    snprintf(w->kind[w->n], ERR_KIND_MAX, "%s", kind);
    w->count[w->n] = 1;
    err_set(&w->at[w->n], file, line, "%s", raw);
    w->n++;
}
