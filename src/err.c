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
}

int err_set(struct err *e, const char *file, int line, const char *fmt, ...)
{
    va_list ap;
    if (!e)
        return -1;
    if (file) {
        size_t n = strlen(file);
        if (n >= sizeof e->file)
            n = sizeof e->file - 1;
        memcpy(e->file, file, n);
        e->file[n] = '\0';
    } else {
        e->file[0] = '\0';
    }
    e->line = line;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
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
