/* dfa.c -- see dfa.h.
 *
 * Data layout: a DFA is a flat transition table next[s * DFA_NSYM + a]
 * plus byte arrays accept[] and live[]; an NFA is three parallel edge
 * arrays indexed on demand by a counting sort into per-state lists.
 *  - Subset construction: sets of NFA states are sorted int arrays, interned
 *    in a hash table (struct dfa_settab) whose index is the DFA state; the
 *    empty set is the dead state, so `next` comes out total.  The product
 *    construction interns state pairs in the same table.
 *  - Minimisation: Hopcroft's refinement [Hopcroft 1971] on blocks that are
 *    ranges of one permutation array, then a breadth-first renumbering from
 *    the start state (canonical form), then `live` by backward sweeps.
 * Invariants: every DFA is capped at DFA_MAX_STATES states and every subset
 * table at DFA_SET_POOL_MAX ints; a failing function leaves its output
 * zeroed.  All scratch memory is freed before returning.
 */
#include <stdlib.h>
#include <string.h>

#include "dfa.h"

#define DFA_SET_POOL_MAX (1 << 22) /* ints held by one subset table */

void dfa_free(struct dfa *d)
{
    if (!d)
        return;
    free(d->next);
    free(d->accept);
    free(d->live);
    memset(d, 0, sizeof *d);
}

/* ------------------------------------------------------ the subset table */

/* Hash table of int arrays (sets of NFA states, or state pairs) -> index. */
struct dfa_settab {
    int *pool, *off, *len, *slot;
    int np, capp, n, capn, nslot;
};

static unsigned dfa_set_hash(const int *k, int n)
{
    unsigned h = 2166136261u; /* FNV-1a over the ints */
    int i;
    for (i = 0; i < n; i++)
        h = (h ^ (unsigned)k[i]) * 16777619u;
    return h;
}

static int dfa_settab_grow(struct dfa_settab *t)
{
    int i, ns = t->nslot ? 2 * t->nslot : 256, *sl = malloc((size_t)ns * sizeof *sl);
    if (!sl)
        return -1;
    for (i = 0; i < ns; i++)
        sl[i] = -1;
    for (i = 0; i < t->n; i++) {
        unsigned h = dfa_set_hash(t->pool + t->off[i], t->len[i]) & (unsigned)(ns - 1);
        while (sl[h] >= 0)
            h = (h + 1) & (unsigned)(ns - 1);
        sl[h] = i;
    }
    free(t->slot);
    t->slot = sl;
    t->nslot = ns;
    return 0;
}

/* Index of key k[0..n) (added if new), or DFA_ENOMEM, DFA_ESTATES (over the
 * state cap), DFA_ETOOBIG (over the pool cap). */
static int dfa_settab_get(struct dfa_settab *t, const int *k, int n)
{
    unsigned h;
    if (2 * (t->n + 1) > t->nslot && dfa_settab_grow(t))
        return DFA_ENOMEM;
    for (h = dfa_set_hash(k, n) & (unsigned)(t->nslot - 1); t->slot[h] >= 0;
         h = (h + 1) & (unsigned)(t->nslot - 1)) {
        int i = t->slot[h];
        if (t->len[i] == n && memcmp(t->pool + t->off[i], k, (size_t)n * sizeof *k) == 0)
            return i;
    }
    if (t->n >= DFA_MAX_STATES || t->np + n > DFA_SET_POOL_MAX)
        return t->n >= DFA_MAX_STATES ? DFA_ESTATES : DFA_ETOOBIG;
    if (t->n == t->capn) {
        int c = t->capn ? 2 * t->capn : 64, *o = realloc(t->off, (size_t)c * sizeof *o), *l;
        if (o)
            t->off = o;
        l = o ? realloc(t->len, (size_t)c * sizeof *l) : NULL;
        if (!l)
            return DFA_ENOMEM;
        t->len = l;
        t->capn = c;
    }
    while (t->np + n > t->capp) {
        int c = t->capp ? 2 * t->capp : 1024, *g = realloc(t->pool, (size_t)c * sizeof *g);
        if (!g)
            return DFA_ENOMEM;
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

static void dfa_settab_free(struct dfa_settab *t)
{
    free(t->pool);
    free(t->off);
    free(t->len);
    free(t->slot);
}

/* Grow a DFA under construction to hold state index `s`. */
static int dfa_reserve(struct dfa *d, int *cap, int s)
{
    if (s < *cap)
        return 0;
    while (*cap <= s)
        *cap = *cap ? 2 * *cap : 64;
    {
        int *nx = realloc(d->next, (size_t)*cap * DFA_NSYM * sizeof *nx);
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
static void dfa_inverse(const struct dfa *d, int *inv_off, int *inv, int *cur)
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
 * symbols; each split re-queues the smaller half [Hopcroft 1971].  Blocks are
 * ranges first[b]..past[b] of elem[]; the marked states of a block are
 * moved to its front, so a split is two index updates. */
static void dfa_hopcroft(const struct dfa *d, int *w, int *blk, int *first, int *past, int *nb)
{
    int n = d->nstates, i, j, a, nwl = 0;
    int *inv_off = w, *inv = inv_off + 4 * n + 1, *elem = inv + 4 * n, *pos = elem + n;
    int *mark = pos + n, *wl = mark + n, *xs = wl + 4 * n, *touched = xs + n;
    int *inwl = touched + n;
    dfa_inverse(d, inv_off, inv, wl);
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

int dfa_minimise(struct dfa *d)
{
    int n = d->nstates, i, a, nb, m = 0, changed = 1;
    int *w = malloc((size_t)(21 * n + 1) * sizeof *w);
    int *blk = malloc((size_t)(4 * n) * sizeof *blk), *first = blk + n, *past = first + n;
    int *map = past + n, *nx = NULL;
    unsigned char *ac = NULL, *lv = NULL;
    if (w && blk) {
        /* dfa_hopcroft() leaves elem[] at w + 8n + 1: the representative of
         * block b is elem[first[b]]; its pos[] (w + 9n + 1) becomes the BFS
         * queue. */
        int *elem = w + 8 * n + 1, *q = w + 9 * n + 1;
        dfa_hopcroft(d, w, blk, first, past, &nb);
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
        dfa_free(d);
        return DFA_ENOMEM;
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
    return DFA_OK;
}

/* ------------------------------------------------ NFA and determinising */

int dfa_nfa_state(struct dfa_nfa *f)
{
    return f->n < DFA_NFA_MAX_STATES ? f->n++ : -1;
}

int dfa_nfa_edge(struct dfa_nfa *f, int from, int sym, int to)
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

int dfa_nfa_embed(struct dfa_nfa *f, const struct dfa *d, int *in, int *out)
{
    int base = f->n, s, a;
    for (s = 0; s < d->nstates; s++)
        if (dfa_nfa_state(f) < 0)
            return -1;
    if ((*in = dfa_nfa_state(f)) < 0 || (*out = dfa_nfa_state(f)) < 0)
        return -1;
    if (d->live[d->start] && dfa_nfa_edge(f, *in, DFA_EPS, base + d->start))
        return -1;
    for (s = 0; s < d->nstates; s++) {
        if (!d->live[s])
            continue;
        for (a = 0; a < DFA_NSYM; a++)
            if (d->live[d->next[s * 4 + a]] &&
                dfa_nfa_edge(f, base + s, a, base + d->next[s * 4 + a]))
                return -1;
        if (d->accept[s] && dfa_nfa_edge(f, base + s, DFA_EPS, *out))
            return -1;
    }
    return 0;
}

void dfa_nfa_free(struct dfa_nfa *f)
{
    if (!f)
        return;
    free(f->from), free(f->to), free(f->sym), free(f->off), free(f->adj);
    memset(f, 0, sizeof *f);
}

/* Sort the edges into per-state lists (counting sort by source). */
static int dfa_nfa_index(struct dfa_nfa *f)
{
    int i;
    free(f->off), free(f->adj);
    f->off = calloc((size_t)f->n + 1, sizeof *f->off);
    f->adj = malloc(((size_t)f->ne + 1) * sizeof *f->adj);
    if (!f->off || !f->adj)
        return -1;
    for (i = 0; i < f->ne; i++)
        f->off[f->from[i] + 1]++;
    for (i = 0; i < f->n; i++)
        f->off[i + 1] += f->off[i];
    for (i = 0; i < f->ne; i++) /* off[] as cursors */
        f->adj[f->off[f->from[i]]++] = i;
    for (i = f->n; i > 0; i--)
        f->off[i] = f->off[i - 1];
    f->off[0] = 0;
    return 0;
}

static int dfa_cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

/* Epsilon closure of set[0..n) in place (capacity f->n), sorted.  `stamp`
 * marks members with the value `gen` so each state enters once. */
static int dfa_closure(const struct dfa_nfa *f, int *set, int n, int *stack, int *stamp, int gen)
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
            if (f->sym[f->adj[k]] == DFA_EPS && stamp[f->to[f->adj[k]]] != gen)
                stack[sp++] = f->to[f->adj[k]];
    }
    qsort(set, (size_t)n, sizeof *set, dfa_cmp_int);
    return n;
}

/* Subset construction [Rabin & Scott 1959] from NFA state `start`; a DFA state
 * accepts when its set holds `final`.  Result in d (not yet minimised). */
static int dfa_subset(struct dfa_nfa *f, int start, int final, struct dfa *d)
{
    struct dfa_settab tab = {0};
    int *buf = NULL, *stack = NULL, *stamp = NULL, gen = 0, cap = 0, ds, a, n, k, i;
    int rc = DFA_ENOMEM;
    memset(d, 0, sizeof *d);
    if (dfa_nfa_index(f) || !(buf = malloc((size_t)f->n * sizeof *buf)) ||
        !(stack = malloc(((size_t)f->ne + f->n + 1) * sizeof *stack)) ||
        !(stamp = calloc((size_t)f->n, sizeof *stamp)))
        goto done;
    buf[0] = start;
    n = dfa_closure(f, buf, 1, stack, stamp, ++gen);
    if (dfa_settab_get(&tab, buf, n) < 0)
        goto done;
    for (ds = 0; ds < tab.n; ds++) {
        if (dfa_reserve(d, &cap, ds))
            goto done;
        for (a = 0; a < DFA_NSYM; a++) {
            const int *set = tab.pool + tab.off[ds];
            ++gen;
            for (n = 0, i = 0; i < tab.len[ds]; i++)
                for (k = f->off[set[i]]; k < f->off[set[i] + 1]; k++)
                    if (f->sym[f->adj[k]] == a && stamp[f->to[f->adj[k]]] != gen)
                        stamp[buf[n++] = f->to[f->adj[k]]] = gen;
            n = dfa_closure(f, buf, n, stack, stamp, ++gen);
            if ((k = dfa_settab_get(&tab, buf, n)) < 0) {
                rc = k;
                goto done;
            }
            d->next[ds * 4 + a] = k;
        }
        d->accept[ds] = bsearch(&final, tab.pool + tab.off[ds], (size_t)tab.len[ds],
                                sizeof final, dfa_cmp_int) != NULL;
    }
    d->nstates = d->nstates_raw = tab.n;
    rc = DFA_OK;
done:
    if (rc != DFA_OK)
        dfa_free(d);
    dfa_settab_free(&tab);
    free(buf), free(stack), free(stamp);
    return rc;
}

int dfa_determinise(struct dfa_nfa *f, int start, int final, struct dfa *out)
{
    int rc = dfa_subset(f, start, final, out);
    return rc != DFA_OK ? rc : dfa_minimise(out);
}

/* ------------------------------------------- product, reversal, queries */

int dfa_product(const struct dfa *x, const struct dfa *y, int op, struct dfa *out)
{
    struct dfa_settab tab = {0};
    int key[2], ds, a, k, cap = 0, rc = DFA_ENOMEM;
    memset(out, 0, sizeof *out);
    key[0] = x->start, key[1] = y->start;
    if (dfa_settab_get(&tab, key, 2) < 0)
        goto done;
    for (ds = 0; ds < tab.n; ds++) {
        int px = tab.pool[2 * ds], py = tab.pool[2 * ds + 1], ax = x->accept[px], ay = y->accept[py];
        if (dfa_reserve(out, &cap, ds))
            goto done;
        out->accept[ds] = (unsigned char)(op == DFA_AND  ? ax && ay
                                          : op == DFA_OR ? ax || ay
                                                         : ax && !ay);
        for (a = 0; a < DFA_NSYM; a++) {
            key[0] = x->next[px * 4 + a], key[1] = y->next[py * 4 + a];
            if ((k = dfa_settab_get(&tab, key, 2)) < 0) {
                /* 2 ints a state never reach the pool cap: over the states */
                rc = k == DFA_ENOMEM ? DFA_ENOMEM : DFA_ESTATES;
                goto done;
            }
            out->next[ds * 4 + a] = k;
        }
    }
    out->nstates = out->nstates_raw = tab.n;
    rc = DFA_OK;
done:
    dfa_settab_free(&tab);
    if (rc != DFA_OK) {
        dfa_free(out);
        return rc;
    }
    return dfa_minimise(out);
}

int dfa_reverse(const struct dfa *d, struct dfa *out)
{
    struct dfa_nfa f = {0};
    int s, a, rc = DFA_ENOMEM, start = d->nstates;
    memset(out, 0, sizeof *out);
    /* Reversed edges; a fresh start state moves by epsilon to every old
     * accepting state; the old start is the only final state.  At most
     * DFA_MAX_STATES + 1 states, far below the NFA cap. */
    for (s = 0; s <= d->nstates; s++)
        dfa_nfa_state(&f);
    for (s = 0; s < d->nstates; s++) {
        for (a = 0; a < DFA_NSYM; a++)
            if (dfa_nfa_edge(&f, d->next[s * 4 + a], a, s))
                goto done;
        if (d->accept[s] && dfa_nfa_edge(&f, start, DFA_EPS, s))
            goto done;
    }
    rc = dfa_determinise(&f, start, d->start, out);
done:
    dfa_nfa_free(&f);
    return rc;
}

int dfa_equal(const struct dfa *a, const struct dfa *b)
{
    return a->nstates == b->nstates && a->start == b->start &&
           memcmp(a->next, b->next, (size_t)a->nstates * 4 * sizeof *a->next) == 0 &&
           memcmp(a->accept, b->accept, (size_t)a->nstates) == 0;
}

int dfa_is_empty(const struct dfa *d)
{
    return !d->live[d->start];
}
