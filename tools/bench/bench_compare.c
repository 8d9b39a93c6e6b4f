/* bench_compare.c -- two runs of `make bench` side by side (build/bench_compare).
 *
 *   bench_compare A.txt B.txt
 *
 * A and B are build/bench.txt files (tools/bench/bench.sh): `#` comment lines,
 * blank lines and figures `key=median min max` (a lone `key=value` counts
 * as median = min = max).  For every key in both files it prints A's
 * median, B's median and B/A, in A's order, and marks with `*` a key whose
 * [min, max] ranges do not overlap: a difference larger than either run's
 * own spread, worth a second look; overlapping ranges are within the noise
 * of this machine.  Then it lists the keys found in only one file, so a
 * figure that appeared or vanished between two commits is not silently
 * dropped.
 *
 * Exit status: 0 compared (even with keys in one file only), 2 a file that
 * cannot be read or a line that is not a figure (file:line: message).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BC_KEY 160
#define BC_LINE 1024

struct bc_fig {
    char key[BC_KEY];
    double med, lo, hi;
    int matched; /* the key is in the other file too */
};

struct bc_file {
    const char *path;
    struct bc_fig *f;
    size_t n, cap;
};

/* Strip the line end and surrounding blanks in place; returns the start. */
static char *bc_trim(char *s)
{
    char *end;
    while (*s == ' ' || *s == '\t')
        s++;
    end = s + strlen(s);
    while (end > s && (end[-1] == '\n' || end[-1] == '\r' || end[-1] == ' ' || end[-1] == '\t'))
        *--end = '\0';
    return s;
}

/* Parse "key=median [min max]" into g; returns 0 or -1 with why set. */
static int bc_parse(char *s, struct bc_fig *g, const char **why)
{
    char *eq = strchr(s, '='), *p, *end;
    double v[3];
    int k;
    if (!eq || eq == s) {
        *why = "expected key=median min max";
        return -1;
    }
    if ((size_t)(eq - s) >= BC_KEY) {
        *why = "key too long";
        return -1;
    }
    memcpy(g->key, s, (size_t)(eq - s));
    g->key[eq - s] = '\0';
    p = eq + 1;
    for (k = 0; k < 3; k++) {
        errno = 0;
        v[k] = strtod(p, &end);
        if (end == p)
            break;
        if (errno == ERANGE) {
            *why = "number out of range";
            return -1;
        }
        p = end;
    }
    while (*p == ' ' || *p == '\t')
        p++;
    if (*p != '\0' || (k != 1 && k != 3)) {
        *why = "expected a median, or a median, a min and a max";
        return -1;
    }
    g->med = v[0];
    g->lo = k == 3 ? v[1] : v[0];
    g->hi = k == 3 ? v[2] : v[0];
    g->matched = 0;
    return 0;
}

static struct bc_fig *bc_find(const struct bc_file *b, const char *key)
{
    size_t i;
    for (i = 0; i < b->n; i++)
        if (!strcmp(b->f[i].key, key))
            return &b->f[i];
    return NULL;
}

/* Read every figure of b->path; returns 0 or -1 after printing why.  A key
 * given twice is an error: which one would be compared? */
static int bc_read(struct bc_file *b)
{
    char line[BC_LINE];
    FILE *fp = fopen(b->path, "r");
    long no = 0;
    if (!fp) {
        fprintf(stderr, "bench_compare: %s: %s\n", b->path, strerror(errno));
        return -1;
    }
    while (fgets(line, sizeof line, fp)) {
        const char *why = NULL;
        char *s = bc_trim(line);
        struct bc_fig g;
        no++;
        if (*s == '\0' || *s == '#')
            continue;
        if (bc_parse(s, &g, &why) == 0 && bc_find(b, g.key))
            why = "key given twice";
        if (!why && b->n == b->cap) {
            size_t nc = b->cap ? 2 * b->cap : 256;
            struct bc_fig *nf = realloc(b->f, nc * sizeof *nf);
            if (!nf)
                why = "out of memory";
            else {
                b->f = nf;
                b->cap = nc;
            }
        }
        if (why) {
            fprintf(stderr, "%s:%ld: %s\n", b->path, no, why);
            fclose(fp);
            return -1;
        }
        b->f[b->n++] = g;
    }
    if (ferror(fp)) {
        fprintf(stderr, "bench_compare: %s: read error\n", b->path);
        fclose(fp);
        return -1;
    }
    fclose(fp);
    return 0;
}

/* The table of keys in both files, then the keys in one file only. */
static void bc_print(struct bc_file *a, struct bc_file *b)
{
    size_t i, width = 3, both = 0, only = 0;
    for (i = 0; i < a->n; i++)
        if (strlen(a->f[i].key) > width)
            width = strlen(a->f[i].key);
    printf("# A = %s, B = %s; * = the min..max ranges do not overlap\n", a->path, b->path);
    printf("%-*s %14s %14s %9s\n", (int)width, "key", "A", "B", "B/A");
    for (i = 0; i < a->n; i++) {
        struct bc_fig *x = &a->f[i], *y = bc_find(b, x->key);
        if (!y)
            continue;
        x->matched = y->matched = 1;
        both++;
        printf("%-*s %14.8g %14.8g ", (int)width, x->key, x->med, y->med);
        if (x->med != 0)
            printf("%9.4f", y->med / x->med);
        else
            printf("%9s", y->med == 0 ? "1" : "-");
        printf("%s\n", y->lo > x->hi || y->hi < x->lo ? " *" : "");
    }
    for (i = 0; i < a->n; i++)
        if (!a->f[i].matched) {
            printf("only in A: %s=%g\n", a->f[i].key, a->f[i].med);
            only++;
        }
    for (i = 0; i < b->n; i++)
        if (!b->f[i].matched) {
            printf("only in B: %s=%g\n", b->f[i].key, b->f[i].med);
            only++;
        }
    printf("# %lu keys in both, %lu in one file only\n", (unsigned long)both, (unsigned long)only);
}

int main(int argc, char **argv)
{
    struct bc_file a, b;
    int rc = 0;
    if (argc != 3) {
        fprintf(stderr, "usage: bench_compare A.txt B.txt   (build/bench.txt of two runs)\n");
        return 2;
    }
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    a.path = argv[1];
    b.path = argv[2];
    if (bc_read(&a) || bc_read(&b))
        rc = 2;
    else
        bc_print(&a, &b);
    free(a.f);
    free(b.f);
    return rc;
}
