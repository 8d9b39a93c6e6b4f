/* pathexpr.c -- see pathexpr.h.  The language lives here (grammar, named
 * sets, the AST walk, every message); the automaton algorithms in dfa.c.
 *
 *  - Parser: recursive descent over the grammar in pathexpr.h into a
 *    malloc'd node pool (indices, no pointers, so the pool may grow).  Names
 *    expand in place by parsing their definition text; a definition may only
 *    use names listed before it, so expansion terminates.  Depth is bounded
 *    (PATHEXPR_MAX_DEPTH) so "((((..." is an error, not a stack overflow.
 *  - Regular nodes (symbols, '.', concatenation, |, *, +, ?) become one
 *    Thompson NFA [Thompson 1968], built here with dfa_nfa_edge.  A `!`, `&`
 *    or `-` node is first compiled to its own minimal DFA (dfa_product;
 *    `!X` = W - X with W = E(S|D)*L | L(S|D)*E) and embedded in the
 *    enclosing NFA as a box of states (dfa_nfa_embed).
 *  - dfa.c returns minimal, canonically numbered DFAs with bounded caps
 *    (DFA_MAX_STATES = PATHEXPR_MAX_STATES, checked below); a struct
 *    pathexpr adopts their arrays, so equal languages give equal arrays.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dfa.h"
#include "pathexpr.h"

/* dfa.c shares the alphabet and the cap (else a negative array size). */
typedef char pe_dfa_agrees[DFA_NSYM == PATH_NSYM && DFA_MAX_STATES == PATHEXPR_MAX_STATES ? 1 : -1];

/* ---------------------------------------------------------------- names */

static const char *const pe_names[][2] = {
    {"all", "E(S|D)*L"},
    {"light_all", "L(S|D)*E"},
    {"caustic", "E(S|D)*D+S+D?L"},
    {"noncaustic", "all - caustic"},
    {"S1", "ES*L"},
    {"S2", "ES*D+L"},
    {"S3", "ES*D(S|D)*DDL"},
    {"S4", "LS+D+(S|D)*E"},
    {"S5", "LDS+D+(S|D)*E"},
    {"photon_caustic", "LD?S+D+(S|D)*"},
    {"photon_all", "L(S|D)*D"},
};
#define PE_NNAMES ((int)(sizeof pe_names / sizeof pe_names[0]))

const char *pathexpr_name(int i, const char **definition)
{
    if (i < 0 || i >= PE_NNAMES)
        return NULL;
    if (definition)
        *definition = pe_names[i][1];
    return pe_names[i][0];
}

int pathexpr_sym(char c)
{
    switch (c) {
    case 'E': return PATH_E;
    case 'L': return PATH_L;
    case 'D': return PATH_D;
    case 'S': return PATH_S;
    default: return -1;
    }
}

/* --------------------------------------------------------------- parser */

enum { N_SYM, N_ANY, N_CAT, N_ALT, N_STAR, N_PLUS, N_OPT, N_NOT, N_AND, N_MINUS };

/* a: only/first child, b: second child (AND, MINUS), next: sibling (CAT, ALT). */
struct pe_node { int type, sym, a, b, next; };

enum { T_END, T_SYM, T_ANY, T_NAME, T_LP, T_RP, T_BAR, T_AMP, T_MINUS,
       T_STAR, T_PLUS, T_OPT, T_NOT, T_OTHER };
struct pe_tok { int type, val, at, len; };

struct pe_parser {
    const char *user;  /* the caller's text, quoted in messages */
    const char *src;   /* text being read: the caller's or a name's definition */
    int pos, name_limit;
    int name_at;       /* inside a definition: where the outermost name is in `user` */
    struct pe_node *nodes;
    int nnodes, cap;
    struct err *e;
};

/* Every message reads "path expression 'SRC': WHAT at column N"; the quoted
 * source is shortened here, and its control bytes escaped by err_set. */
static int pe_fail(struct err *e, const char *user, int col, const char *fmt, ...)
{
    char what[256], q[48];
    size_t n = strlen(user), i = n < 40 ? n : 40;
    va_list ap;
    memcpy(q, user, i);
    q[i] = '\0';
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    if (col > 0)
        return err_set(e, NULL, 0, "path expression '%s%s': %s at column %d", q,
                       n > 40 ? "..." : "", what, col);
    return err_set(e, NULL, 0, "path expression '%s%s': %s", q, n > 40 ? "..." : "", what);
}

/* The 1-based column in the user's text of position `at` in p->src: inside
 * a named set's definition that is the name the user wrote, since the user
 * never saw the definition's own columns. */
static int pe_col(const struct pe_parser *p, int at)
{
    return (p->src == p->user ? at : p->name_at) + 1;
}

static int is_word(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_';
}

static int name_find(const char *s, int n, int limit)
{
    int i;
    for (i = 0; i < limit; i++)
        if ((int)strlen(pe_names[i][0]) == n && memcmp(pe_names[i][0], s, (size_t)n) == 0)
            return i;
    return -1;
}

static int bad_char(struct pe_parser *p, int at)
{
    unsigned char c = (unsigned char)p->src[at];
    if (c >= 32 && c < 127)
        return pe_fail(p->e, p->user, pe_col(p, at), "unexpected character '%c'", c);
    return pe_fail(p->e, p->user, pe_col(p, at), "unexpected byte 0x%02x", (unsigned)c);
}

/* Read the token at p->pos without consuming it. */
static int lex(struct pe_parser *p, struct pe_tok *t)
{
    static const char ops[] = ".()|&-*+?!";
    static const int optok[] = {T_ANY, T_LP, T_RP, T_BAR, T_AMP, T_MINUS,
                                T_STAR, T_PLUS, T_OPT, T_NOT};
    const char *s = p->src, *op;
    int i = p->pos, n, syms = 1;
    while (s[i] == ' ' || s[i] == '\t' || s[i] == '\n' || s[i] == '\r')
        i++;
    t->at = i;
    t->len = 1;
    t->val = 0;
    if (!s[i]) {
        t->type = T_END;
        t->len = 0;
        return 0;
    }
    if (is_word(s[i])) {
        for (n = 0; is_word(s[i + n]); n++)
            syms = syms && pathexpr_sym(s[i + n]) >= 0;
        if ((t->val = name_find(s + i, n, p->name_limit)) >= 0) {
            t->type = T_NAME;
            t->len = n;
            return 0;
        }
        if (syms) { /* a run of symbols, one token per letter ("ESDDL") */
            t->type = T_SYM;
            t->val = pathexpr_sym(s[i]);
            return 0;
        }
        if (n == 1)
            return bad_char(p, i);
        return pe_fail(p->e, p->user, pe_col(p, i), "unknown name '%.*s'", n > 40 ? 40 : n,
                       s + i);
    }
    if ((op = strchr(ops, s[i])) == NULL)
        return bad_char(p, i);
    t->type = optok[op - ops];
    return 0;
}

static int unexpected(struct pe_parser *p, const struct pe_tok *t, const char *at_end)
{
    if (t->type == T_END)
        return pe_fail(p->e, p->user, pe_col(p, t->at), "%s",
                       at_end ? at_end : "unexpected end of expression");
    return pe_fail(p->e, p->user, pe_col(p, t->at), "unexpected '%c'", p->src[t->at]);
}

static int node_new(struct pe_parser *p, int type, int sym, int a, int b)
{
    struct pe_node *n;
    if (p->nnodes == p->cap) {
        int cap = p->cap ? 2 * p->cap : 64;
        struct pe_node *g = realloc(p->nodes, (size_t)cap * sizeof *g);
        if (!g)
            return err_oom(p->e, NULL, 0, "a path expression", (size_t)cap * sizeof *g);
        p->nodes = g;
        p->cap = cap;
    }
    n = &p->nodes[p->nnodes];
    n->type = type;
    n->sym = sym;
    n->a = a;
    n->b = b;
    n->next = -1;
    return p->nnodes++;
}

static int parse_alt(struct pe_parser *p, int depth);

static int too_deep(struct pe_parser *p, const struct pe_tok *t)
{
    return pe_fail(p->e, p->user, pe_col(p, t->at), "nesting deeper than %d levels",
                   PATHEXPR_MAX_DEPTH);
}

/* A name expands to its definition, parsed as if parenthesised; `at` is
 * where the name stands in p->src. */
static int parse_name(struct pe_parser *p, int idx, int at, int depth)
{
    const char *src = p->src;
    int pos = p->pos, limit = p->name_limit, n;
    struct pe_tok t;
    if (p->src == p->user)
        p->name_at = at;
    p->src = pe_names[idx][1];
    p->pos = 0;
    p->name_limit = idx;
    n = parse_alt(p, depth);
    if (n >= 0 && (lex(p, &t) || t.type != T_END))
        n = pe_fail(p->e, p->user, 0, "bad definition of '%s'", pe_names[idx][0]);
    p->src = src;
    p->pos = pos;
    p->name_limit = limit;
    return n;
}

static int parse_atom(struct pe_parser *p, int depth)
{
    struct pe_tok t;
    int n;
    if (lex(p, &t))
        return -1;
    if (t.type == T_SYM || t.type == T_ANY || t.type == T_NAME || t.type == T_LP)
        p->pos = t.at + t.len;
    switch (t.type) {
    case T_SYM: return node_new(p, N_SYM, t.val, -1, -1);
    case T_ANY: return node_new(p, N_ANY, 0, -1, -1);
    case T_NAME: return parse_name(p, t.val, t.at, depth + 1);
    case T_LP:
        if (depth + 1 > PATHEXPR_MAX_DEPTH)
            return too_deep(p, &t);
        if ((n = parse_alt(p, depth + 1)) < 0 || lex(p, &t))
            return -1;
        if (t.type != T_RP)
            return unexpected(p, &t, "missing ')'");
        p->pos = t.at + t.len;
        return n;
    default: return unexpected(p, &t, NULL);
    }
}

/* Stacked repetitions collapse: X** = X*, X++ = X+, X?? = X?, and any mix
 * of two different ones is X* -- so "D*****" never builds a deep tree. */
static int parse_post(struct pe_parser *p, int depth)
{
    struct pe_tok t;
    int n = parse_atom(p, depth), ty;
    while (n >= 0) {
        if (lex(p, &t))
            return -1;
        if (t.type != T_STAR && t.type != T_PLUS && t.type != T_OPT)
            return n;
        p->pos = t.at + t.len;
        ty = t.type == T_STAR ? N_STAR : t.type == T_PLUS ? N_PLUS : N_OPT;
        if (p->nodes[n].type >= N_STAR && p->nodes[n].type <= N_OPT)
            p->nodes[n].type = p->nodes[n].type == ty ? ty : N_STAR;
        else
            n = node_new(p, ty, 0, n, -1);
    }
    return n;
}

static int parse_seq(struct pe_parser *p, int depth)
{
    struct pe_tok t;
    int first = -1, last = -1, count = 0, n;
    for (;;) {
        if (lex(p, &t))
            return -1;
        if (t.type != T_SYM && t.type != T_ANY && t.type != T_NAME && t.type != T_LP)
            break;
        if ((n = parse_post(p, depth)) < 0)
            return -1;
        if (last >= 0)
            p->nodes[last].next = n;
        else
            first = n;
        last = n;
        count++;
    }
    if (count == 0)
        return unexpected(p, &t, NULL);
    return count == 1 ? first : node_new(p, N_CAT, 0, first, -1);
}

static int parse_not(struct pe_parser *p, int depth)
{
    struct pe_tok t;
    int n;
    if (lex(p, &t))
        return -1;
    if (t.type != T_NOT)
        return parse_seq(p, depth);
    if (depth + 1 > PATHEXPR_MAX_DEPTH)
        return too_deep(p, &t);
    p->pos = t.at + t.len;
    if ((n = parse_not(p, depth + 1)) < 0)
        return -1;
    return node_new(p, N_NOT, 0, n, -1);
}

static int parse_and(struct pe_parser *p, int depth)
{
    struct pe_tok t;
    int l = parse_not(p, depth), r;
    while (l >= 0) {
        if (lex(p, &t))
            return -1;
        if (t.type != T_AMP && t.type != T_MINUS)
            return l;
        p->pos = t.at + t.len;
        if ((r = parse_not(p, depth)) < 0)
            return -1;
        l = node_new(p, t.type == T_AMP ? N_AND : N_MINUS, 0, l, r);
    }
    return l;
}

static int parse_alt(struct pe_parser *p, int depth)
{
    struct pe_tok t;
    int first = parse_and(p, depth), last = first, n;
    if (first < 0)
        return -1;
    for (;;) {
        if (lex(p, &t))
            return -1;
        if (t.type != T_BAR)
            break;
        p->pos = t.at + t.len;
        if ((n = parse_and(p, depth)) < 0)
            return -1;
        p->nodes[last].next = n;
        last = n;
    }
    return last == first ? first : node_new(p, N_ALT, 0, first, -1);
}

/* ------------------------------------------------- automata and errors */

void pathexpr_free(struct pathexpr *p)
{
    if (!p)
        return;
    free(p->next);
    free(p->accept);
    free(p->live);
    free(p->source);
    memset(p, 0, sizeof *p);
}

/* The message of a dfa.c status (pathexpr_compile names the expression). */
static int pe_status(int rc, struct err *e)
{
    if (rc == DFA_ESTATES)
        return err_set(e, NULL, 0, "path expression: automaton exceeds %d states",
                       PATHEXPR_MAX_STATES);
    if (rc == DFA_ETOOBIG)
        return err_set(e, NULL, 0, "path expression: automaton too large");
    return err_oom(e, NULL, 0, "a path expression's automaton", 0);
}

/* Move the arrays of a finished DFA into *p (source still NULL). */
static void pe_adopt(struct pathexpr *p, struct dfa *d)
{
    p->nstates = d->nstates, p->start = d->start, p->nstates_raw = d->nstates_raw;
    p->next = d->next, p->accept = d->accept, p->live = d->live, p->source = NULL;
    memset(d, 0, sizeof *d);
}

/* A dfa.c view of a compiled automaton, sharing its arrays (read only). */
static struct dfa pe_view(const struct pathexpr *p)
{
    struct dfa d;
    d.nstates = p->nstates, d.start = p->start, d.nstates_raw = p->nstates_raw;
    d.next = p->next, d.accept = p->accept, d.live = p->live;
    return d;
}

/* W = E(S|D)*L | L(S|D)*E, the universe of `!` (states: 0 start, 1 eye-first
 * middle, 2 light-first middle, 3 complete, 4 dead). */
static const int pe_w_next[5 * 4] = {1, 2, 4, 4, 4, 3, 1, 1, 3, 4, 2, 2, 4, 4, 4, 4, 4, 4, 4, 4};
static const unsigned char pe_w_accept[5] = {0, 0, 0, 1, 0};

/* --------------------------------------------- AST -> automata compiler */

struct pe_build {
    const struct pe_node *nodes;
    struct err *e;
};

static int pe_build_dfa(const struct pe_build *c, int node, struct dfa *out);

/* Thompson fragment of `node`: entry *in, single exit *out [Thompson 1968].
 * 0, -1 (NFA cap or out of memory), -2 (a sub-DFA failed, e is set). */
static int pe_thompson(const struct pe_build *c, struct dfa_nfa *f, int node, int *in, int *out)
{
    const struct pe_node *nd = &c->nodes[node];
    int s, t, i, o, k, a;
    if (nd->type == N_NOT || nd->type == N_AND || nd->type == N_MINUS) {
        struct dfa d;
        if (pe_build_dfa(c, node, &d))
            return -2;
        k = dfa_nfa_embed(f, &d, in, out);
        dfa_free(&d);
        return k;
    }
    if (nd->type == N_CAT) {
        if ((k = pe_thompson(c, f, nd->a, in, out)) != 0)
            return k;
        for (node = c->nodes[nd->a].next; node >= 0; node = c->nodes[node].next) {
            if ((k = pe_thompson(c, f, node, &i, &o)) != 0)
                return k;
            if (dfa_nfa_edge(f, *out, DFA_EPS, i))
                return -1;
            *out = o;
        }
        return 0;
    }
    if ((s = dfa_nfa_state(f)) < 0 || (t = dfa_nfa_state(f)) < 0)
        return -1;
    *in = s, *out = t;
    if (nd->type == N_SYM)
        return dfa_nfa_edge(f, s, nd->sym, t);
    if (nd->type == N_ANY) {
        for (a = 0; a < PATH_NSYM; a++)
            if (dfa_nfa_edge(f, s, a, t))
                return -1;
        return 0;
    }
    if (nd->type == N_ALT) {
        for (node = nd->a; node >= 0; node = c->nodes[node].next)
            if ((k = pe_thompson(c, f, node, &i, &o)) != 0 || dfa_nfa_edge(f, s, DFA_EPS, i) ||
                dfa_nfa_edge(f, o, DFA_EPS, t))
                return k ? k : -1;
        return 0;
    }
    if ((k = pe_thompson(c, f, nd->a, &i, &o)) != 0)
        return k;
    /* X* = (s->X->t) + skip + loop; X+ drops the skip, X? drops the loop. */
    if (dfa_nfa_edge(f, s, DFA_EPS, i) || dfa_nfa_edge(f, o, DFA_EPS, t) ||
        (nd->type != N_PLUS && dfa_nfa_edge(f, s, DFA_EPS, t)) ||
        (nd->type != N_OPT && dfa_nfa_edge(f, o, DFA_EPS, i)))
        return -1;
    return 0;
}

/* The minimal DFA of the AST rooted at `node`: 0, or -1 with c->e set. */
static int pe_build_dfa(const struct pe_build *c, int node, struct dfa *out)
{
    const struct pe_node *nd = &c->nodes[node];
    struct dfa x, y;
    int rc;
    memset(out, 0, sizeof *out);
    if (nd->type == N_NOT) {
        memset(&y, 0, sizeof y); /* W as a read-only dfa.c view */
        y.nstates = 5, y.next = (int *)pe_w_next, y.accept = (unsigned char *)pe_w_accept;
        if (pe_build_dfa(c, nd->a, &x))
            return -1;
        rc = dfa_product(&y, &x, DFA_MINUS, out);
        dfa_free(&x);
    } else if (nd->type == N_AND || nd->type == N_MINUS) {
        if (pe_build_dfa(c, nd->a, &x))
            return -1;
        if (pe_build_dfa(c, nd->b, &y))
            return dfa_free(&x), -1;
        rc = dfa_product(&x, &y, nd->type == N_AND ? DFA_AND : DFA_MINUS, out);
        dfa_free(&x), dfa_free(&y);
    } else {
        struct dfa_nfa f = {0};
        int in, fin, k = pe_thompson(c, &f, node, &in, &fin);
        rc = k == 0 ? dfa_determinise(&f, in, fin, out) : DFA_OK;
        dfa_nfa_free(&f);
        if (k == -1)
            return err_set(c->e, NULL, 0, "path expression: automaton too large");
        if (k != 0)
            return -1;
    }
    return rc == DFA_OK ? 0 : pe_status(rc, c->e);
}

/* ------------------------------------------------------------ public API */

static char *str_dup(const char *a, const char *b, const char *c, const char *d, const char *f)
{
    size_t n[5], i, k = 0;
    const char *s[5];
    char *r;
    s[0] = a, s[1] = b, s[2] = c, s[3] = d, s[4] = f;
    for (i = 0; i < 5; i++)
        k += n[i] = s[i] ? strlen(s[i]) : 0;
    if (!(r = malloc(k + 1)))
        return NULL;
    for (k = 0, i = 0; i < 5; k += n[i++])
        memcpy(r + k, s[i] ? s[i] : "", n[i]);
    r[k] = '\0';
    return r;
}

static int set_source(struct pathexpr *p, char *s, struct err *e)
{
    if (!s) {
        pathexpr_free(p);
        return err_oom(e, NULL, 0, "a path expression", 0);
    }
    p->source = s;
    return 0;
}

int pathexpr_compile(const char *src, struct pathexpr *out, struct err *e)
{
    struct pe_parser p;
    struct pe_build c;
    struct pe_tok t;
    struct dfa d;
    size_t n;
    int root, rc;
    memset(out, 0, sizeof *out);
    if (!src)
        return err_set(e, NULL, 0, "path expression: no expression given");
    if ((n = strlen(src)) > PATHEXPR_MAX_LEN)
        return pe_fail(e, src, 0, "longer than %d characters", PATHEXPR_MAX_LEN);
    if (strspn(src, " \t\r\n") == n)
        return pe_fail(e, src, 0, "empty expression");
    memset(&p, 0, sizeof p);
    p.user = p.src = src;
    p.name_limit = PE_NNAMES;
    p.e = e;
    root = parse_alt(&p, 0);
    if (root >= 0 && lex(&p, &t) == 0 && t.type != T_END)
        root = unexpected(&p, &t, NULL);
    rc = -1;
    if (root >= 0) {
        c.nodes = p.nodes;
        c.e = e;
        if ((rc = pe_build_dfa(&c, root, &d)) == 0) {
            pe_adopt(out, &d);
        } else if (e) {
            char why[ERR_MSG_MAX]; /* the state cap: name the expression */
            memcpy(why, e->msg, sizeof why);
            pe_fail(e, src, 0, "%s", why + strlen("path expression: "));
        }
    }
    free(p.nodes);
    return rc ? -1 : set_source(out, str_dup(src, NULL, NULL, NULL, NULL), e);
}

int pathexpr_reverse(const struct pathexpr *p, struct pathexpr *out, struct err *e)
{
    struct dfa v = pe_view(p), d;
    int rc;
    memset(out, 0, sizeof *out);
    if ((rc = dfa_reverse(&v, &d)) != DFA_OK)
        return pe_status(rc, e);
    pe_adopt(out, &d);
    return set_source(out, str_dup("reverse(", p->source, ")", NULL, NULL), e);
}

int pathexpr_combine(const struct pathexpr *a, const struct pathexpr *b, int op,
                     struct pathexpr *out, struct err *e)
{
    static const char *const ops[] = {")&(", ")|(", ")-("}; /* by enum pathexpr_op */
    static const int dop[] = {DFA_AND, DFA_OR, DFA_MINUS};
    struct dfa va, vb, d;
    int rc;
    memset(out, 0, sizeof *out);
    if (op < PATHEXPR_AND || op > PATHEXPR_MINUS)
        return err_set(e, NULL, 0, "path expression: unknown operation %d", op);
    va = pe_view(a), vb = pe_view(b);
    if ((rc = dfa_product(&va, &vb, dop[op], &d)) != DFA_OK)
        return pe_status(rc, e);
    pe_adopt(out, &d);
    return set_source(out, str_dup("(", a->source, ops[op], b->source, ")"), e);
}

int pathexpr_match(const struct pathexpr *p, const char *str)
{
    int state = p->start, sym;
    for (; *str; str++) {
        if (*str == ' ' || *str == '\t' || *str == '\n' || *str == '\r')
            continue;
        if ((sym = pathexpr_sym(*str)) < 0)
            return -1;
        state = pathexpr_step(p, state, sym);
    }
    return p->accept[state];
}

int pathexpr_equal(const struct pathexpr *a, const struct pathexpr *b)
{
    struct dfa va = pe_view(a), vb = pe_view(b);
    return dfa_equal(&va, &vb);
}

int pathexpr_is_empty(const struct pathexpr *p)
{
    struct dfa v = pe_view(p);
    return dfa_is_empty(&v);
}
