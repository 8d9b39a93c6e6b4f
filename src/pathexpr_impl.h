/* pathexpr_impl.h -- private to pathexpr.c and pathexpr_parse.c: the
 * syntax tree the parser builds and the compiler walks.  Not part of the
 * contract (pathexpr.h is). */
#ifndef MCPM_PATHEXPR_IMPL_H
#define MCPM_PATHEXPR_IMPL_H

#include "pathexpr.h"

enum { N_SYM, N_ANY, N_CAT, N_ALT, N_STAR, N_PLUS, N_OPT, N_NOT, N_AND, N_MINUS };

/* a: only/first child, b: second child (AND, MINUS), next: sibling (CAT, ALT). */
struct pe_node { int type, sym, a, b, next; };

/* Parse `src` (the grammar of pathexpr.h, names expanded in place) into a
 * malloc'd node pool *nodes (the caller frees it, also on failure);
 * returns the root's index, or -1 with e set. */
int pe_parse(const char *src, struct pe_node **nodes, struct err *e);

/* Fill e with "path expression 'USER': WHAT[ at column COL]" (the quoted
 * text shortened, col 0 = no column); returns -1. */
int pe_fail(struct err *e, const char *user, int col, const char *fmt, ...)
#if defined(__GNUC__) || defined(__clang__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

#endif
