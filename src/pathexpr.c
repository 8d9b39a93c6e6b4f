/* pathexpr.c -- see pathexpr.h.  The compiler from syntax tree to
 * automata and the operations on compiled expressions; the language
 * itself (grammar, named sets, syntax messages) is in pathexpr_parse.c,
 * the automaton algorithms in dfa.c.
 *
 *  - Parser (pathexpr_parse.c, pe_parse): recursive descent over the
 *    grammar in pathexpr.h into a node pool (pathexpr_impl.h).
 *  - Regular nodes (symbols, '.', concatenation, |, *, +, ?) become one
 *    Thompson NFA [Thompson 1968], built here with dfa_nfa_edge.  A `!`, `&`
 *    or `-` node is first compiled to its own minimal DFA (dfa_product;
 *    `!X` = W - X with W = E(S|D)*L | L(S|D)*E) and embedded in the
 *    enclosing NFA as a box of states (dfa_nfa_embed).
 *  - dfa.c returns minimal, canonically numbered DFAs with bounded caps
 *    (DFA_MAX_STATES = PATHEXPR_MAX_STATES, checked below); a struct
 *    pathexpr adopts their arrays, so equal languages give equal arrays.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dfa.h"
#include "pathexpr_impl.h"

/* dfa.c shares the alphabet and the cap (else a negative array size). */
typedef char pe_dfa_agrees[DFA_NSYM == PATH_NSYM && DFA_MAX_STATES == PATHEXPR_MAX_STATES ? 1 : -1];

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
    struct pe_node *nodes = NULL;
    struct pe_build c;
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
    root = pe_parse(src, &nodes, e);
    rc = -1;
    if (root >= 0) {
        c.nodes = nodes;
        c.e = e;
        if ((rc = pe_build_dfa(&c, root, &d)) == 0) {
            pe_adopt(out, &d);
        } else if (e) {
            char why[ERR_MSG_MAX]; /* the state cap: name the expression */
            memcpy(why, e->msg, sizeof why);
            pe_fail(e, src, 0, "%s", why + strlen("path expression: "));
        }
    }
    free(nodes);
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
