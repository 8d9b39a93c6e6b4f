/* dfa.h -- finite automata over a four-letter alphabet: Thompson NFAs,
 * subset construction, Hopcroft minimisation, products and reversal.
 *
 * What it does: the automaton machinery behind pathexpr (which owns the
 * grammar, the named sets and every error message).  A caller builds an
 * NFA state by state and edge by edge (the Thompson fragments themselves
 * are pathexpr's job, since they follow its AST [Thompson 1968]), then
 * determinises it by the subset construction [Rabin & Scott 1959].  Every
 * struct dfa this module returns is then minimised by Hopcroft's partition
 * refinement [Hopcroft 1971] and renumbered breadth-first from its start
 * state, symbols taken in index order, so equal languages give identical
 * arrays (the minimal DFA is unique up to renaming [Hopcroft & Ullman
 * 1979, §3.4]) and language equality is an array comparison.  Symbols are the
 * indices 0..DFA_NSYM-1; what they mean (E L D S) is the caller's business.
 *
 * Errors: functions return DFA_OK (0) or a negative enum dfa_status code
 * and never print; the caller turns a code into its own message.  Caps:
 * DFA_MAX_STATES states per DFA (before and after minimisation), a bounded
 * subset table and DFA_NFA_MAX_STATES NFA states, so hostile input costs
 * bounded time and memory.
 *
 * Owns: the arrays of a struct dfa (dfa_free) and of a struct dfa_nfa
 * (dfa_nfa_free).  Both structs start zero-initialised.
 * Thread-safety: no globals; distinct automata may be built by distinct
 * threads at once, and a finished struct dfa may be read by any number.
 */
#ifndef MCPM_DFA_H
#define MCPM_DFA_H

#define DFA_NSYM 4                /* alphabet size */
#define DFA_EPS DFA_NSYM          /* NFA edge label of an epsilon move */
#define DFA_MAX_STATES 4096       /* states of any one DFA */
#define DFA_NFA_MAX_STATES (1 << 20)

enum dfa_status {
    DFA_OK = 0,
    DFA_ENOMEM = -1,  /* out of memory (dfa_nfa_*: also over the NFA cap) */
    DFA_ESTATES = -2, /* a DFA would exceed DFA_MAX_STATES states */
    DFA_ETOOBIG = -3  /* the subset table would exceed its bound */
};

/* How dfa_product combines the two acceptance bits. */
enum dfa_op { DFA_AND = 0, DFA_OR = 1, DFA_MINUS = 2 };

/* Invariants after dfa_minimise (so of every DFA the functions below
 * return): `next` is total (a dead state exists when needed), minimal,
 * canonically numbered, start = 0, and `live` is filled. */
struct dfa {
    int nstates;           /* states 0..nstates-1 */
    int start;             /* state before any symbol */
    int *next;             /* next[state * DFA_NSYM + sym] (total function) */
    unsigned char *accept; /* accept[state]: the string read so far is in the language */
    unsigned char *live;   /* live[state]: some continuation (possibly empty) is */
    int nstates_raw;       /* states of the determinised/product automaton before minimising */
};

/* An NFA under construction: edges (from, sym, to) in insertion order, sym
 * in 0..DFA_NSYM-1 or DFA_EPS.  off/adj are an index built by
 * dfa_determinise (edges of state q: adj[off[q]..off[q+1])). */
struct dfa_nfa {
    int n, ne, cape;
    int *from, *to, *sym;
    int *off, *adj;
};

/* A new NFA state: its index, or -1 over DFA_NFA_MAX_STATES. */
int dfa_nfa_state(struct dfa_nfa *f);

/* Add the edge from -sym-> to.  0, or -1 out of memory. */
int dfa_nfa_edge(struct dfa_nfa *f, int from, int sym, int to);

/* Copy the DFA d into f as a box of fresh states: *in -eps-> d's start and
 * every accepting state -eps-> *out.  Only live states are copied (edges
 * into dead ones are dropped), so d must have `live` filled.  0, or -1
 * (out of memory or over the NFA cap). */
int dfa_nfa_embed(struct dfa_nfa *f, const struct dfa *d, int *in, int *out);

/* Release the arrays of f and zero it.  NULL-safe. */
void dfa_nfa_free(struct dfa_nfa *f);

/* The minimal DFA of the language of f from state `start` to state
 * `final` (subset construction, then dfa_minimise).  f gains its index but
 * is otherwise unchanged.  DFA_OK or a status; on failure *out is zeroed. */
int dfa_determinise(struct dfa_nfa *f, int start, int final, struct dfa *out);

/* The minimal DFA of the pairs (x, y) read in step, accepting by `op` (an
 * enum dfa_op) [Rabin & Scott 1959].  Only x's and y's nstates, start, next and
 * accept are read (live may be NULL).  DFA_OK or a status (never
 * DFA_ETOOBIG); on failure *out is zeroed. */
int dfa_product(const struct dfa *x, const struct dfa *y, int op, struct dfa *out);

/* The minimal DFA of the reversed language of d (live not read).  DFA_OK
 * or a status; on failure *out is zeroed. */
int dfa_reverse(const struct dfa *d, struct dfa *out);

/* Minimise d in place [Hopcroft 1971], renumber it canonically and fill
 * `live`.  d->next and d->accept must be malloc'd (they are replaced);
 * d->live is freed if set.  DFA_OK, or DFA_ENOMEM with d freed. */
int dfa_minimise(struct dfa *d);

/* 1 if a and b, both minimal and canonical, accept the same language. */
int dfa_equal(const struct dfa *a, const struct dfa *b);

/* 1 if the language of d (live filled) is empty. */
int dfa_is_empty(const struct dfa *d);

/* Release the arrays of d and zero it.  NULL-safe. */
void dfa_free(struct dfa *d);

#endif
