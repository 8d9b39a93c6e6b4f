/* pathexpr.c -- see pathexpr.h.
 *
 * Pipeline: text -> AST -> automata.
 *  - Parser: recursive descent over the grammar in pathexpr.h into a
 *    malloc'd node pool (indices, no pointers, so the pool may grow).  Names
 *    expand in place by parsing their definition text; a definition may only
 *    use names listed before it, so expansion terminates.  Depth is bounded
 *    (PATHEXPR_MAX_DEPTH) so "((((..." is an error, not a stack overflow.
 *  - Regular nodes (symbols, '.', concatenation, |, *, +, ?) become one
 *    Thompson NFA [Thompson68].  A `!`, `&` or `-` node is first compiled to
 *    its own minimal DFA (product construction [Rabin-Scott59]; `!X` is the
 *    product W - X with W = E(S|D)*L | L(S|D)*E) and then embedded in the
 *    enclosing NFA as a box of states with epsilon entry and exits.
 *  - Subset construction determinises (sets of NFA states are sorted int
 *    arrays in a hash table; the empty set is the dead state, so `next` is
 *    total), Hopcroft's partition refinement minimises [Hopcroft71], and a
 *    breadth-first renumbering from the start state makes the result
 *    canonical: equal languages give identical arrays.
 * Every automaton is capped at PATHEXPR_MAX_STATES states and every subset
 * table at SET_POOL_MAX ints, so hostile input costs bounded time and memory.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pathexpr.h"

#define EPS PATH_NSYM               /* NFA edge label for epsilon moves */
#define SET_POOL_MAX (1 << 22)      /* ints held by one subset table */
#define NFA_MAX_STATES (1 << 20)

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
    struct pe_node *nodes;
    int nnodes, cap;
    struct err *e;
};

/* Every message reads "path expression 'SRC': WHAT at column N"; the quoted
 * source is shortened and control bytes replaced so the line stays sane. */
static int pe_fail(struct err *e, const char *user, int col, const char *fmt, ...)
{
    char what[256], q[48];
    size_t i, n = strlen(user);
    va_list ap;
    for (i = 0; i < n && i < 40; i++)
        q[i] = (user[i] >= 32 && user[i] < 127) ? user[i] : '?';
    q[i] = '\0';
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    if (col > 0)
        return err_set(e, NULL, 0, "path expression '%s%s': %s at column %d", q,
                       n > 40 ? "..." : "", what, col);
    return err_set(e, NULL, 0, "path expression '%s%s': %s", q, n > 40 ? "..." : "", what);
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
        return pe_fail(p->e, p->user, at + 1, "unexpected character '%c'", c);
    return pe_fail(p->e, p->user, at + 1, "unexpected byte 0x%02x", (unsigned)c);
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
        return pe_fail(p->e, p->user, i + 1, "unknown name '%.*s'", n > 40 ? 40 : n, s + i);
    }
    if ((op = strchr(ops, s[i])) == NULL)
        return bad_char(p, i);
    t->type = optok[op - ops];
    return 0;
}

static int unexpected(struct pe_parser *p, const struct pe_tok *t, const char *at_end)
{
    if (t->type == T_END)
        return pe_fail(p->e, p->user, t->at + 1, "%s",
                       at_end ? at_end : "unexpected end of expression");
    return pe_fail(p->e, p->user, t->at + 1, "unexpected '%c'", p->src[t->at]);
}

static int node_new(struct pe_parser *p, int type, int sym, int a, int b)
{
    struct pe_node *n;
    if (p->nnodes == p->cap) {
        int cap = p->cap ? 2 * p->cap : 64;
        struct pe_node *g = realloc(p->nodes, (size_t)cap * sizeof *g);
        if (!g)
            return pe_fail(p->e, p->user, 0, "out of memory");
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
    return pe_fail(p->e, p->user, t->at + 1, "nesting deeper than %d levels",
                   PATHEXPR_MAX_DEPTH);
}

/* A name expands to its definition, parsed as if parenthesised. */
static int parse_name(struct pe_parser *p, int idx, int depth)
{
    const char *src = p->src;
    int pos = p->pos, limit = p->name_limit, n;
    struct pe_tok t;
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
    case T_NAME: return parse_name(p, t.val, depth + 1);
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

/* ---------------------------------------------------- DFA bookkeeping */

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

static int too_many(struct err *e)
{
    return err_set(e, NULL, 0, "path expression: automaton exceeds %d states",
                   PATHEXPR_MAX_STATES);
}

/* Hash table of int arrays (sets of NFA states, or state pairs) -> index. */
struct settab {
    int *pool, *off, *len, *slot;
    int np, capp, n, capn, nslot;
};

static unsigned set_hash(const int *k, int n)
{
    unsigned h = 2166136261u;
    int i;
    for (i = 0; i < n; i++)
        h = (h ^ (unsigned)k[i]) * 16777619u;
    return h;
}

static int settab_grow(struct settab *t)
{
    int i, ns = t->nslot ? 2 * t->nslot : 256, *sl = malloc((size_t)ns * sizeof *sl);
    if (!sl)
        return -1;
    for (i = 0; i < ns; i++)
        sl[i] = -1;
    for (i = 0; i < t->n; i++) {
        unsigned h = set_hash(t->pool + t->off[i], t->len[i]) & (unsigned)(ns - 1);
        while (sl[h] >= 0)
            h = (h + 1) & (unsigned)(ns - 1);
        sl[h] = i;
    }
    free(t->slot);
    t->slot = sl;
    t->nslot = ns;
    return 0;
}

/* Index of key k[0..n) (added if new); -1 out of memory, -2 over the state
 * cap, -3 over the pool cap. */
static int settab_get(struct settab *t, const int *k, int n)
{
    unsigned h;
    if (2 * (t->n + 1) > t->nslot && settab_grow(t))
        return -1;
    for (h = set_hash(k, n) & (unsigned)(t->nslot - 1); t->slot[h] >= 0;
         h = (h + 1) & (unsigned)(t->nslot - 1)) {
        int i = t->slot[h];
        if (t->len[i] == n && memcmp(t->pool + t->off[i], k, (size_t)n * sizeof *k) == 0)
            return i;
    }
    if (t->n >= PATHEXPR_MAX_STATES || t->np + n > SET_POOL_MAX)
        return t->n >= PATHEXPR_MAX_STATES ? -2 : -3;
    if (t->n == t->capn) {
        int c = t->capn ? 2 * t->capn : 64, *o = realloc(t->off, (size_t)c * sizeof *o), *l;
        if (o)
            t->off = o;
        l = o ? realloc(t->len, (size_t)c * sizeof *l) : NULL;
        if (!l)
            return -1;
        t->len = l;
        t->capn = c;
    }
    while (t->np + n > t->capp) {
        int c = t->capp ? 2 * t->capp : 1024, *g = realloc(t->pool, (size_t)c * sizeof *g);
        if (!g)
            return -1;
        t->pool = g;
        t->capp = c;
    }
    memcpy(t->pool + t->np, k, (size_t)n * sizeof *k);
    t->off[t->n] = t->np;
    t->len[t->n] = n;
    t->np += n;
    t->slot[h] = t->n;
    return t->n++;
}

static void settab_free(struct settab *t)
{
    free(t->pool);
    free(t->off);
    free(t->len);
    free(t->slot);
}

/* Grow a DFA under construction to hold state index `s`. */
static int dfa_reserve(struct pathexpr *d, int *cap, int s)
{
    if (s < *cap)
        return 0;
    while (*cap <= s)
        *cap = *cap ? 2 * *cap : 64;
    {
        int *nx = realloc(d->next, (size_t)*cap * PATH_NSYM * sizeof *nx);
        unsigned char *ac;
        if (nx)
            d->next = nx;
        ac = nx ? realloc(d->accept, (size_t)*cap) : NULL;
        if (!ac)
            return -1;
        d->accept = ac;
    }
    return 0;
}

/* ------------------------------------------------ Hopcroft minimisation */

/* Predecessor lists: inv[inv_off[a*n + t] .. inv_off[a*n + t + 1]) are the
 * states s with next[s][a] = t.  `cur` is scratch of 4n ints. */
static void inverse(const struct pathexpr *d, int *inv_off, int *inv, int *cur)
{
    int n = d->nstates, i, a;
    memset(inv_off, 0, (size_t)(4 * n + 1) * sizeof *inv_off);
    for (i = 0; i < n; i++)
        for (a = 0; a < 4; a++)
            inv_off[a * n + d->next[i * 4 + a] + 1]++;
    for (i = 0; i < 4 * n; i++)
        inv_off[i + 1] += inv_off[i];
    memcpy(cur, inv_off, (size_t)(4 * n) * sizeof *cur);
    for (i = 0; i < n; i++)
        for (a = 0; a < 4; a++)
            inv[cur[a * n + d->next[i * 4 + a]]++] = i;
}

/* Refine {accepting, rejecting} until every block is closed under all
 * symbols; each split re-queues the smaller half [Hopcroft71].  Blocks are
 * ranges first[b]..past[b] of elem[]; the marked states of a block are
 * moved to its front, so a split is two index updates. */
static void hopcroft(const struct pathexpr *d, int *w, int *blk, int *first, int *past, int *nb)
{
    int n = d->nstates, i, j, a, nwl = 0;
    int *inv_off = w, *inv = inv_off + 4 * n + 1, *elem = inv + 4 * n, *pos = elem + n;
    int *mark = pos + n, *wl = mark + n, *xs = wl + 4 * n, *touched = xs + n;
    int *inwl = touched + n;
    inverse(d, inv_off, inv, wl);
    *nb = 0;
    for (j = 1; j >= 0; j--) { /* block 0: accepting states, then the rest */
        int b = *nb, k = b ? past[0] : 0;
        first[b] = k;
        for (i = 0; i < n; i++)
            if (d->accept[i] == j)
                elem[k] = i, pos[i] = k++, blk[i] = b;
        past[b] = k;
        if (k > first[b])
            mark[(*nb)++] = 0;
    }
    memset(inwl, 0, (size_t)(4 * n) * sizeof *w);
    if (*nb == 2)
        for (a = 0; a < 4; a++) {
            int b = past[0] - first[0] <= past[1] - first[1] ? 0 : 1;
            wl[nwl++] = b * 4 + a, inwl[b * 4 + a] = 1;
        }
    while (nwl > 0) {
        int k = wl[--nwl], bb = k / 4, nx = 0, nt = 0;
        a = k % 4;
        inwl[k] = 0;
        for (i = first[bb]; i < past[bb]; i++)
            for (j = inv_off[a * n + elem[i]]; j < inv_off[a * n + elem[i] + 1]; j++)
                xs[nx++] = inv[j];
        for (i = 0; i < nx; i++) { /* move marked states to the block's front */
            int s = xs[i], b = blk[s], p0 = pos[s], p1 = first[b] + mark[b], u = elem[p1];
            if (mark[b]++ == 0)
                touched[nt++] = b;
            elem[p1] = s, pos[s] = p1, elem[p0] = u, pos[u] = p0;
        }
        for (i = 0; i < nt; i++) {
            int b = touched[i], c, nbk = *nb;
            if (mark[b] < past[b] - first[b]) {
                (*nb)++;
                first[nbk] = first[b], past[nbk] = first[b] + mark[b], first[b] = past[nbk];
                mark[nbk] = 0;
                for (j = first[nbk]; j < past[nbk]; j++)
                    blk[elem[j]] = nbk;
                for (c = 0; c < 4; c++) {
                    int small = past[nbk] - first[nbk] <= past[b] - first[b] ? nbk : b;
                    int q = inwl[b * 4 + c] ? nbk : small;
                    wl[nwl++] = q * 4 + c, inwl[q * 4 + c] = 1;
                }
            }
            mark[b] = 0;
        }
    }
}

/* Minimise `d` in place, renumber breadth-first from the start state (so
 * the result is canonical) and fill `live` (states that reach acceptance). */
static int dfa_finish(struct pathexpr *d, struct err *e)
{
    int n = d->nstates, i, a, nb, m = 0, changed = 1;
    int *w = malloc((size_t)(21 * n + 1) * sizeof *w);
    int *blk = malloc((size_t)(4 * n) * sizeof *blk), *first = blk + n, *past = first + n;
    int *map = past + n, *nx = NULL;
    unsigned char *ac = NULL, *lv = NULL;
    if (w && blk) {
        /* hopcroft() leaves elem[] at w + 8n + 1: the representative of block
         * b is elem[first[b]]; its pos[] (w + 9n + 1) becomes the BFS queue. */
        int *elem = w + 8 * n + 1, *q = w + 9 * n + 1;
        hopcroft(d, w, blk, first, past, &nb);
        for (i = 0; i < nb; i++)
            map[i] = -1;
        map[blk[d->start]] = 0, q[m++] = blk[d->start];
        for (i = 0; i < m; i++)
            for (a = 0; a < 4; a++) {
                int tb = blk[d->next[elem[first[q[i]]] * 4 + a]];
                if (map[tb] < 0)
                    map[tb] = m, q[m++] = tb;
            }
        nx = malloc((size_t)m * 4 * sizeof *nx);
        ac = malloc((size_t)m);
        lv = malloc((size_t)m);
        if (nx && ac && lv)
            for (i = 0; i < m; i++) {
                int rep = elem[first[q[i]]];
                for (a = 0; a < 4; a++)
                    nx[i * 4 + a] = map[blk[d->next[rep * 4 + a]]];
                ac[i] = lv[i] = d->accept[rep];
            }
    }
    free(w);
    free(blk);
    if (!nx || !ac || !lv) {
        free(nx), free(ac), free(lv);
        pathexpr_free(d);
        return err_set(e, NULL, 0, "path expression: out of memory");
    }
    /* Backward sweeps converge fast: BFS numbering puts successors late. */
    while (changed)
        for (changed = 0, i = m - 1; i >= 0; i--)
            for (a = 0; a < 4 && !lv[i]; a++)
                if (lv[nx[i * 4 + a]])
                    lv[i] = 1, changed = 1;
    free(d->next), free(d->accept), free(d->live);
    d->next = nx, d->accept = ac, d->live = lv;
    d->nstates = m;
    d->start = 0;
    return 0;
}

/* ------------------------------------------------ NFA and determinising */

/* Edges in insertion order; nfa_index() sorts them into per-state lists. */
struct nfa {
    int n, ne, cape;
    int *from, *to, *sym;
    int *off, *adj; /* after nfa_index: edges of state q are adj[off[q]..off[q+1]) */
};

static int nfa_state(struct nfa *f)
{
    return f->n < NFA_MAX_STATES ? f->n++ : -1;
}

static int nfa_edge(struct nfa *f, int from, int sym, int to)
{
    if (f->ne == f->cape) {
        int c = f->cape ? 2 * f->cape : 256, *a = realloc(f->from, (size_t)c * sizeof *a), *b, *s;
        if (a)
            f->from = a;
        b = a ? realloc(f->to, (size_t)c * sizeof *b) : NULL;
        if (b)
            f->to = b;
        s = b ? realloc(f->sym, (size_t)c * sizeof *s) : NULL;
        if (!s)
            return -1;
        f->sym = s;
        f->cape = c;
    }
    f->from[f->ne] = from, f->to[f->ne] = to, f->sym[f->ne++] = sym;
    return 0;
}

static int nfa_index(struct nfa *f)
{
    int i;
    f->off = calloc((size_t)f->n + 1, sizeof *f->off);
    f->adj = malloc(((size_t)f->ne + 1) * sizeof *f->adj);
    if (!f->off || !f->adj)
        return -1;
    for (i = 0; i < f->ne; i++)
        f->off[f->from[i] + 1]++;
    for (i = 0; i < f->n; i++)
        f->off[i + 1] += f->off[i];
    for (i = 0; i < f->ne; i++) /* counting sort by source, off[] as cursors */
        f->adj[f->off[f->from[i]]++] = i;
    for (i = f->n; i > 0; i--)
        f->off[i] = f->off[i - 1];
    f->off[0] = 0;
    return 0;
}

static void nfa_free(struct nfa *f)
{
    free(f->from), free(f->to), free(f->sym), free(f->off), free(f->adj);
}

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

/* Epsilon closure of set[0..n) in place (capacity f->n), sorted.  `stamp`
 * marks members with the value `gen` so each state enters once. */
static int closure(const struct nfa *f, int *set, int n, int *stack, int *stamp, int gen)
{
    int i, sp = 0, k;
    for (i = 0; i < n; i++)
        stack[sp++] = set[i];
    n = 0;
    while (sp > 0) {
        int q = stack[--sp];
        if (stamp[q] == gen)
            continue;
        stamp[q] = gen;
        set[n++] = q;
        for (k = f->off[q]; k < f->off[q + 1]; k++)
            if (f->sym[f->adj[k]] == EPS && stamp[f->to[f->adj[k]]] != gen)
                stack[sp++] = f->to[f->adj[k]];
    }
    qsort(set, (size_t)n, sizeof *set, cmp_int);
    return n;
}

/* Subset construction [Rabin-Scott59] from NFA state `start`; a DFA state
 * accepts when its set holds `final`.  Result in d (not yet minimised). */
static int subset(struct nfa *f, int start, int final, struct pathexpr *d, struct err *e)
{
    struct settab tab = {0};
    int *buf = NULL, *stack = NULL, *stamp = NULL, gen = 0, cap = 0, ds, a, n, k, i, rc = -1;
    memset(d, 0, sizeof *d);
    if (nfa_index(f) || !(buf = malloc((size_t)f->n * sizeof *buf)) ||
        !(stack = malloc(((size_t)f->ne + f->n + 1) * sizeof *stack)) ||
        !(stamp = calloc((size_t)f->n, sizeof *stamp)))
        goto oom;
    buf[0] = start;
    n = closure(f, buf, 1, stack, stamp, ++gen);
    if (settab_get(&tab, buf, n) < 0)
        goto oom;
    for (ds = 0; ds < tab.n; ds++) {
        if (dfa_reserve(d, &cap, ds))
            goto oom;
        for (a = 0; a < PATH_NSYM; a++) {
            const int *set = tab.pool + tab.off[ds];
            ++gen;
            for (n = 0, i = 0; i < tab.len[ds]; i++)
                for (k = f->off[set[i]]; k < f->off[set[i] + 1]; k++)
                    if (f->sym[f->adj[k]] == a && stamp[f->to[f->adj[k]]] != gen)
                        stamp[buf[n++] = f->to[f->adj[k]]] = gen;
            n = closure(f, buf, n, stack, stamp, ++gen);
            if ((k = settab_get(&tab, buf, n)) < 0) {
                if (k == -1)
                    goto oom;
                if (k == -2)
                    too_many(e);
                else
                    err_set(e, NULL, 0, "path expression: automaton too large");
                goto fail;
            }
            d->next[ds * 4 + a] = k;
        }
        d->accept[ds] = bsearch(&final, tab.pool + tab.off[ds], (size_t)tab.len[ds],
                                sizeof final, cmp_int) != NULL;
    }
    d->nstates = d->nstates_raw = tab.n;
    rc = 0;
    goto done;
oom:
    err_set(e, NULL, 0, "path expression: out of memory");
fail:
    pathexpr_free(d);
done:
    settab_free(&tab);
    free(buf), free(stack), free(stamp);
    return rc;
}

/* Product construction over the reachable pairs [Rabin-Scott59]. */
static int product(const struct pathexpr *x, const struct pathexpr *y, int op,
                   struct pathexpr *d, struct err *e)
{
    struct settab tab = {0};
    int key[2], ds, a, k, cap = 0;
    memset(d, 0, sizeof *d);
    key[0] = x->start, key[1] = y->start;
    if (settab_get(&tab, key, 2) < 0)
        goto oom;
    for (ds = 0; ds < tab.n; ds++) {
        int px = tab.pool[2 * ds], py = tab.pool[2 * ds + 1], ax = x->accept[px], ay = y->accept[py];
        if (dfa_reserve(d, &cap, ds))
            goto oom;
        d->accept[ds] = (unsigned char)(op == PATHEXPR_AND ? ax && ay
                                        : op == PATHEXPR_OR ? ax || ay : ax && !ay);
        for (a = 0; a < PATH_NSYM; a++) {
            key[0] = x->next[px * 4 + a], key[1] = y->next[py * 4 + a];
            if ((k = settab_get(&tab, key, 2)) < 0) {
                if (k == -1)
                    goto oom;
                too_many(e);
                goto fail;
            }
            d->next[ds * 4 + a] = k;
        }
    }
    d->nstates = d->nstates_raw = tab.n;
    settab_free(&tab);
    return 0;
oom:
    err_set(e, NULL, 0, "path expression: out of memory");
fail:
    settab_free(&tab);
    pathexpr_free(d);
    return -1;
}

/* W = E(S|D)*L | L(S|D)*E, the universe of `!` (states: 0 start, 1 eye-first
 * middle, 2 light-first middle, 3 complete, 4 dead). */
static const int w_next[5 * 4] = {1, 2, 4, 4, 4, 3, 1, 1, 3, 4, 2, 2, 4, 4, 4, 4, 4, 4, 4, 4};
static const unsigned char w_accept[5] = {0, 0, 0, 1, 0};

/* --------------------------------------------- AST -> automata compiler */

struct pe_build {
    const struct pe_node *nodes;
    struct err *e;
};

static int build_dfa(const struct pe_build *c, int node, struct pathexpr *out);

/* Copy a compiled DFA into f as a box: *in -eps-> start, accepting -eps-> *out.
 * Only live states are copied; edges into dead ones are dropped. */
static int embed(struct nfa *f, const struct pathexpr *d, int *in, int *out)
{
    int base = f->n, s, a;
    for (s = 0; s < d->nstates; s++)
        if (nfa_state(f) < 0)
            return -1;
    if ((*in = nfa_state(f)) < 0 || (*out = nfa_state(f)) < 0)
        return -1;
    if (d->live[d->start] && nfa_edge(f, *in, EPS, base + d->start))
        return -1;
    for (s = 0; s < d->nstates; s++) {
        if (!d->live[s])
            continue;
        for (a = 0; a < PATH_NSYM; a++)
            if (d->live[d->next[s * 4 + a]] && nfa_edge(f, base + s, a, base + d->next[s * 4 + a]))
                return -1;
        if (d->accept[s] && nfa_edge(f, base + s, EPS, *out))
            return -1;
    }
    return 0;
}

/* Thompson fragment of `node`: entry *in, single exit *out [Thompson68]. */
static int thompson(const struct pe_build *c, struct nfa *f, int node, int *in, int *out)
{
    const struct pe_node *nd = &c->nodes[node];
    int s, t, i, o, k, a;
    if (nd->type == N_NOT || nd->type == N_AND || nd->type == N_MINUS) {
        struct pathexpr d;
        if (build_dfa(c, node, &d))
            return -2;
        k = embed(f, &d, in, out);
        pathexpr_free(&d);
        return k;
    }
    if (nd->type == N_CAT) {
        if ((k = thompson(c, f, nd->a, in, out)) != 0)
            return k;
        for (node = c->nodes[nd->a].next; node >= 0; node = c->nodes[node].next) {
            if ((k = thompson(c, f, node, &i, &o)) != 0)
                return k;
            if (nfa_edge(f, *out, EPS, i))
                return -1;
            *out = o;
        }
        return 0;
    }
    if ((s = nfa_state(f)) < 0 || (t = nfa_state(f)) < 0)
        return -1;
    *in = s, *out = t;
    if (nd->type == N_SYM)
        return nfa_edge(f, s, nd->sym, t);
    if (nd->type == N_ANY) {
        for (a = 0; a < PATH_NSYM; a++)
            if (nfa_edge(f, s, a, t))
                return -1;
        return 0;
    }
    if (nd->type == N_ALT) {
        for (node = nd->a; node >= 0; node = c->nodes[node].next)
            if ((k = thompson(c, f, node, &i, &o)) != 0 || nfa_edge(f, s, EPS, i) ||
                nfa_edge(f, o, EPS, t))
                return k ? k : -1;
        return 0;
    }
    if ((k = thompson(c, f, nd->a, &i, &o)) != 0)
        return k;
    /* X* = (s->X->t) + skip + loop; X+ drops the skip, X? drops the loop. */
    if (nfa_edge(f, s, EPS, i) || nfa_edge(f, o, EPS, t) ||
        (nd->type != N_PLUS && nfa_edge(f, s, EPS, t)) ||
        (nd->type != N_OPT && nfa_edge(f, o, EPS, i)))
        return -1;
    return 0;
}

/* The minimal DFA of the AST rooted at `node`. */
static int build_dfa(const struct pe_build *c, int node, struct pathexpr *out)
{
    const struct pe_node *nd = &c->nodes[node];
    struct pathexpr x, y;
    int rc;
    memset(out, 0, sizeof *out);
    if (nd->type == N_NOT || nd->type == N_AND || nd->type == N_MINUS) {
        if (nd->type == N_NOT) {
            y.nstates = 5, y.start = 0, y.next = (int *)w_next, y.accept = (unsigned char *)w_accept;
            if (build_dfa(c, nd->a, &x))
                return -1;
            rc = product(&y, &x, PATHEXPR_MINUS, out, c->e);
            pathexpr_free(&x);
        } else {
            if (build_dfa(c, nd->a, &x))
                return -1;
            if (build_dfa(c, nd->b, &y)) {
                pathexpr_free(&x);
                return -1;
            }
            rc = product(&x, &y, nd->type == N_AND ? PATHEXPR_AND : PATHEXPR_MINUS, out, c->e);
            pathexpr_free(&x), pathexpr_free(&y);
        }
    } else {
        struct nfa f = {0};
        int in, fin;
        rc = thompson(c, &f, node, &in, &fin);
        if (rc == -1)
            err_set(c->e, NULL, 0, "path expression: automaton too large");
        if (rc == 0)
            rc = subset(&f, in, fin, out, c->e);
        nfa_free(&f);
    }
    return rc ? -1 : dfa_finish(out, c->e);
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
        return err_set(e, NULL, 0, "path expression: out of memory");
    }
    p->source = s;
    return 0;
}

int pathexpr_compile(const char *src, struct pathexpr *out, struct err *e)
{
    struct pe_parser p;
    struct pe_build c;
    struct pe_tok t;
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
        if ((rc = build_dfa(&c, root, out)) != 0 && e) {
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
    struct nfa f = {0};
    int s, a, rc = -1, start = p->nstates;
    memset(out, 0, sizeof *out);
    /* Reversed edges; a fresh start state moves by epsilon to every old
     * accepting state; the old start is the only final state. */
    for (s = 0; s <= p->nstates; s++)
        nfa_state(&f);
    for (s = 0; s < p->nstates; s++) {
        for (a = 0; a < PATH_NSYM; a++)
            if (nfa_edge(&f, p->next[s * 4 + a], a, s))
                goto oom;
        if (p->accept[s] && nfa_edge(&f, start, EPS, s))
            goto oom;
    }
    if ((rc = subset(&f, start, p->start, out, e)) == 0 && (rc = dfa_finish(out, e)) == 0)
        rc = set_source(out, str_dup("reverse(", p->source, ")", NULL, NULL), e);
    nfa_free(&f);
    return rc;
oom:
    nfa_free(&f);
    return err_set(e, NULL, 0, "path expression: out of memory");
}

int pathexpr_combine(const struct pathexpr *a, const struct pathexpr *b, int op,
                     struct pathexpr *out, struct err *e)
{
    static const char *const ops[] = {")&(", ")|(", ")-("};
    memset(out, 0, sizeof *out);
    if (op < PATHEXPR_AND || op > PATHEXPR_MINUS)
        return err_set(e, NULL, 0, "path expression: unknown operation %d", op);
    if (product(a, b, op, out, e) || dfa_finish(out, e))
        return -1;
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
    return a->nstates == b->nstates && a->start == b->start &&
           memcmp(a->next, b->next, (size_t)a->nstates * 4 * sizeof *a->next) == 0 &&
           memcmp(a->accept, b->accept, (size_t)a->nstates) == 0;
}

int pathexpr_is_empty(const struct pathexpr *p)
{
    return !p->live[p->start];
}
