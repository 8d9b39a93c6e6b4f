/* pathexpr.h -- Heckbert path expressions compiled to minimal DFAs.
 *
 * What it does: a light path is a string over E (eye), L (light), D (diffuse
 * vertex: any non-delta BSDF) and S (specular vertex: a delta BSDF), written
 * eye-first ("E S D D L") or light-first ("L D S D E") [Heckbert 1990].  This
 * module compiles a regular expression over those four symbols to a complete,
 * minimal, canonically numbered DFA, so the path tracer and the photon pass
 * can classify a path vertex by vertex with one table look-up each
 * [paper §3.1, Eq. 3 and the subspaces S1..S5; docs/algorithm.md,
 * "The split"].
 * It knows nothing of rays.  The notation is in docs/path-expressions.md.
 *
 * Grammar (spaces, tabs and newlines are ignored; lowest precedence first):
 *   expr  := and ('|' and)*              union
 *   and   := not (('&' | '-') not)*      intersection / difference, left-assoc.
 *   not   := '!' not | seq               complement (see below)
 *   seq   := post post*                  concatenation (juxtaposition)
 *   post  := atom ('*' | '+' | '?')*     repetition (stacked ops collapse)
 *   atom  := E | L | D | S | '.' | NAME | '(' expr ')'
 * '.' is any one symbol.  A run of letters, digits and '_' is a NAME when it
 * is one of the named sets below, else it must consist of E L D S only and
 * reads as that many symbols ("ESDDL"); so separate a name from adjacent
 * symbols with a space ("E S1" not "ES1").  A name expands as a
 * parenthesised sub-expression.
 * `!X` is the complement of X within the well-formed complete paths
 *   W = E(S|D)*L | L(S|D)*E,  i.e. `!X` = W - X.
 * On eye-first paths it is "every eye path not in X", on light-first paths
 * "every light path not in X"; it never contains junk such as "LLL", and it
 * commutes with reversal (W is its own reverse).  `!` applies to a whole
 * alternative or group: `!E D L | E L` = `(!(E D L)) | (E L)`; `E !D` is an
 * error.  `A - B` is plain set difference, `A & B` intersection.
 *
 * Named sets (case-sensitive; eye-first unless marked light-first):
 *   all            E(S|D)*L                every eye path
 *   light_all      L(S|D)*E                every light path (light-first)
 *   caustic        E(S|D)*D+S+D?L          C, the caustic subspace [Eq. 3]
 *   noncaustic     all - caustic           = S1|S2|S3, the path tracer's part
 *   S1             ES*L                    light seen directly / via specular
 *   S2             ES*D+L                  direct and multi-bounce diffuse
 *   S3             ES*D(S|D)*DDL           indirect diffuse via other vertices
 *   S4             LS+D+(S|D)*E            direct caustics (light-first)
 *   S5             LDS+D+(S|D)*E           indirect caustics (light-first)
 *   photon_caustic LD?S+D+(S|D)*           light-first prefixes at which a
 *                                          caustic photon is stored (at a D)
 *   photon_all     L(S|D)*D                SPPM: store at every diffuse vertex
 * Note: the paper's S2 and S3 overlap in E S* D D D+ L (see the doc).
 *
 * Caps: sources longer than PATHEXPR_MAX_LEN, nesting deeper than
 * PATHEXPR_MAX_DEPTH, and any automaton (before or after minimisation) with
 * more than PATHEXPR_MAX_STATES states are errors, never crashes.
 *
 * Owns: the arrays of a struct pathexpr (freed by pathexpr_free).
 * Thread-safety: compiling is reentrant (no globals); a compiled automaton is
 * immutable and may be read by any number of threads at once.
 */
#ifndef MCPM_PATHEXPR_H
#define MCPM_PATHEXPR_H

#include "err.h"
#include "port.h"

enum path_sym { PATH_E = 0, PATH_L = 1, PATH_D = 2, PATH_S = 3, PATH_NSYM = 4 };

enum pathexpr_op { PATHEXPR_AND = 0, PATHEXPR_OR = 1, PATHEXPR_MINUS = 2 };

#define PATHEXPR_MAX_STATES 4096
#define PATHEXPR_MAX_LEN 4096
#define PATHEXPR_MAX_DEPTH 100

/* Invariants of every automaton this module returns: `next` is total (a
 * dead state exists when needed), the DFA is minimal, and states are
 * numbered in breadth-first order from start = 0, symbols taken in enum
 * order.  Equal languages therefore give identical arrays. */
struct pathexpr {             /* public so the hot-loop step is an inline table look-up */
    int nstates;              /* states 0..nstates-1; minimised DFA */
    int start;                /* state before any symbol */
    int *next;                /* next[state * PATH_NSYM + sym] (total function) */
    unsigned char *accept;    /* accept[state]: the string read so far matches */
    unsigned char *live;      /* live[state]: some continuation (possibly empty) can still match */
    char *source;             /* the expression text as given (descriptive for derived automata) */
    int nstates_raw;          /* states of the last determinised/product automaton before minimisation */
};

/* Compile `src` (grammar above) into `out`.  Returns 0, or -1 with `e`
 * holding e.g. "path expression 'E(D': missing ')' at column 4"; on error
 * `out` is zeroed (pathexpr_free on it is harmless). */
int pathexpr_compile(const char *src, struct pathexpr *out, struct err *e);

/* Release the arrays of `p` and zero it.  NULL-safe. */
void pathexpr_free(struct pathexpr *p);

/* The automaton of the reversed language (eye-first <-> light-first),
 * minimised.  Returns 0 or -1 (state cap, out of memory). */
int pathexpr_reverse(const struct pathexpr *p, struct pathexpr *out, struct err *e);

/* Intersection / union / difference (`op` an enum pathexpr_op) of two
 * compiled automata by the product construction, minimised.  0 or -1. */
int pathexpr_combine(const struct pathexpr *a, const struct pathexpr *b, int op,
                     struct pathexpr *out, struct err *e);

/* Hot-loop stepping: advance by one vertex symbol; does the string read so
 * far match; can any continuation still match (else stop tracing). */
MCPM_INLINE int pathexpr_step(const struct pathexpr *p, int state, int sym)
{
    return p->next[state * PATH_NSYM + sym];
}
MCPM_INLINE int pathexpr_accepts(const struct pathexpr *p, int state) { return p->accept[state]; }
MCPM_INLINE int pathexpr_live(const struct pathexpr *p, int state) { return p->live[state]; }

/* Whole-string match of e.g. "ESDDL" (spaces ignored): 1 match, 0 no match,
 * -1 if `str` holds a character other than E L D S and white space. */
int pathexpr_match(const struct pathexpr *p, const char *str);

/* 'E','L','D','S' -> enum path_sym, anything else -> -1. */
int pathexpr_sym(char c);

/* 1 if a and b accept the same language, else 0.  Because every automaton
 * here is minimal and canonically numbered, this is an array comparison
 * (the minimal DFA is unique up to renaming [Hopcroft & Ullman 1979, §3.4]). */
int pathexpr_equal(const struct pathexpr *a, const struct pathexpr *b);

/* 1 if the language is empty, else 0. */
int pathexpr_is_empty(const struct pathexpr *p);

/* The i-th named set (0-based): returns its name and sets *definition to its
 * expression text; NULL when i is out of range (for --help listings). */
const char *pathexpr_name(int i, const char **definition);

#endif
