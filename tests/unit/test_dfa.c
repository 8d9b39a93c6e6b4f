/* test_dfa.c -- the automaton machinery of src/dfa.c on arbitrary automata.
 *
 * test_pathexpr.c reaches dfa.c only through expressions; here random
 * DFAs and NFAs that no expression would produce (any start state,
 * unreachable and equivalent states, epsilon cycles) go in directly.
 * Oracles that share no code with src/dfa.c:
 *  - direct simulation of the table (DFA) or of state sets as bit masks
 *    with an iterated epsilon closure (NFA), on every string up to MAXLEN;
 *  - Moore table filling for minimality, forward search for `live` and
 *    emptiness, and a breadth-first walk over state pairs for equivalence;
 *  - the textbook family "the k-th symbol from the end is 0", whose minimal
 *    DFA has exactly 2^k states, for the state cap at its boundary.
 */
#include <stdlib.h>
#include <string.h>

#include "dfa.h"
#include "rng.h"
#include "test.h"

#define MAXLEN 7   /* every string up to this length: 21845 of them */
#define NFA_MAX 12 /* random NFAs: states fit a bit mask */

static int rnd(struct rng *r, int n)
{
    return (int)(rng_bits(r) % (uint64_t)n);
}

/* String number `idx` of length len over {0..3}, base-4 digits. */
static void nth_string(long idx, int len, int *s)
{
    int i;
    for (i = 0; i < len; i++, idx /= 4)
        s[i] = (int)(idx % 4);
}

static int dfa_run(const struct dfa *d, const int *s, int len)
{
    int q = d->start, i;
    for (i = 0; i < len; i++)
        q = d->next[q * DFA_NSYM + s[i]];
    return d->accept[q];
}

/* A random complete DFA with malloc'd arrays (dfa_minimise replaces them). */
static void random_dfa(struct rng *r, int n, struct dfa *d)
{
    int i;
    memset(d, 0, sizeof *d);
    d->nstates = n;
    d->start = rnd(r, n);
    d->next = malloc((size_t)n * DFA_NSYM * sizeof *d->next);
    d->accept = malloc((size_t)n);
    for (i = 0; i < n * DFA_NSYM; i++)
        d->next[i] = rnd(r, n);
    for (i = 0; i < n; i++)
        d->accept[i] = (unsigned char)(rnd(r, 3) == 0);
}

static void copy_dfa(const struct dfa *a, struct dfa *b)
{
    *b = *a;
    b->next = malloc((size_t)a->nstates * DFA_NSYM * sizeof *b->next);
    b->accept = malloc((size_t)a->nstates);
    b->live = NULL;
    memcpy(b->next, a->next, (size_t)a->nstates * DFA_NSYM * sizeof *b->next);
    memcpy(b->accept, a->accept, (size_t)a->nstates);
}

/* 1 if every string up to MAXLEN gets want(s) from d (reversed if rev). */
static int same_on_strings(const struct dfa *d, const struct dfa *ref, int rev)
{
    int s[MAXLEN], t[MAXLEN], len, i;
    long idx, count;
    for (len = 0, count = 1; len <= MAXLEN; len++, count *= 4)
        for (idx = 0; idx < count; idx++) {
            nth_string(idx, len, s);
            for (i = 0; i < len; i++)
                t[i] = rev ? s[len - 1 - i] : s[i];
            if (dfa_run(d, s, len) != dfa_run(ref, t, len))
                return 0;
        }
    return 1;
}

/* Shape of a dfa.c result: start 0, breadth-first numbering, no two
 * states equivalent (Moore), and live[] right (forward search). */
static int well_formed(const struct dfa *d)
{
    int n = d->nstates, i, j, a, changed = 1, m = 1, ok = d->start == 0;
    unsigned char *diff = calloc((size_t)n * (size_t)n, 1);
    int *order = malloc((size_t)n * sizeof *order), *seen = calloc((size_t)n, sizeof *seen);
    order[0] = 0, seen[0] = 1;
    for (i = 0; i < m; i++) /* BFS with symbols in order must meet 0, 1, 2, ... */
        for (a = 0; a < DFA_NSYM; a++) {
            int t = d->next[order[i] * DFA_NSYM + a];
            if (!seen[t])
                seen[t] = 1, order[m++] = t;
        }
    for (i = 0; i < n; i++)
        ok = ok && i < m && order[i] == i;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++)
            diff[i * n + j] = d->accept[i] != d->accept[j];
    while (changed)
        for (changed = 0, i = 0; i < n; i++)
            for (j = 0; j < n; j++)
                for (a = 0; a < DFA_NSYM && !diff[i * n + j]; a++)
                    if (diff[d->next[i * DFA_NSYM + a] * n + d->next[j * DFA_NSYM + a]])
                        diff[i * n + j] = 1, changed = 1;
    for (i = 0; i < n; i++) {
        int reach = 0, k; /* does some path from i reach acceptance? */
        memset(seen, 0, (size_t)n * sizeof *seen);
        order[0] = i, seen[i] = 1, m = 1;
        for (k = 0; k < m; k++) {
            reach = reach || d->accept[order[k]];
            for (a = 0; a < DFA_NSYM; a++)
                if (!seen[d->next[order[k] * DFA_NSYM + a]])
                    seen[d->next[order[k] * DFA_NSYM + a]] = 1,
                    order[m++] = d->next[order[k] * DFA_NSYM + a];
        }
        ok = ok && d->live[i] == reach;
        for (j = 0; j < i; j++)
            ok = ok && diff[i * n + j];
    }
    free(diff), free(order), free(seen);
    return ok;
}

/* Language equality by a walk over the reachable pairs. */
static int equivalent(const struct dfa *x, const struct dfa *y)
{
    int nx = x->nstates, ny = y->nstates, m = 1, i, a, ok = 1;
    int *q = malloc((size_t)nx * (size_t)ny * sizeof *q);
    unsigned char *seen = calloc((size_t)nx * (size_t)ny, 1);
    q[0] = x->start * ny + y->start, seen[q[0]] = 1;
    for (i = 0; i < m && ok; i++) {
        int p = q[i] / ny, r = q[i] % ny;
        ok = x->accept[p] == y->accept[r];
        for (a = 0; a < DFA_NSYM; a++) {
            int k = x->next[p * DFA_NSYM + a] * ny + y->next[r * DFA_NSYM + a];
            if (!seen[k])
                seen[k] = 1, q[m++] = k;
        }
    }
    free(q), free(seen);
    return ok;
}

static void test_minimise(struct rng *r)
{
    int t, bad_lang = 0, bad_form = 0, bad_perm = 0, bad_eq = 0, bad_empty = 0, rc;
    for (t = 0; t < 300; t++) {
        struct dfa a, m, p, m2, b, mb;
        int n = 1 + rnd(r, 9), i, *perm = malloc((size_t)n * sizeof *perm);
        random_dfa(r, n, &a);
        copy_dfa(&a, &m);
        rc = dfa_minimise(&m);
        TEST_ASSERT(rc == DFA_OK, "minimise status %d", rc);
        bad_lang += !same_on_strings(&m, &a, 0) || !equivalent(&m, &a) || m.nstates > n;
        bad_form += !well_formed(&m);
        /* rename the states at random: the canonical form must not change */
        for (i = 0; i < n; i++)
            perm[i] = i;
        for (i = n - 1; i > 0; i--) {
            int j = rnd(r, i + 1), s = perm[i];
            perm[i] = perm[j], perm[j] = s;
        }
        copy_dfa(&a, &p);
        p.start = perm[a.start];
        for (i = 0; i < n * DFA_NSYM; i++)
            p.next[perm[i / DFA_NSYM] * DFA_NSYM + i % DFA_NSYM] = perm[a.next[i]];
        for (i = 0; i < n; i++)
            p.accept[perm[i]] = a.accept[i];
        copy_dfa(&p, &m2);
        dfa_minimise(&m2);
        bad_perm += !dfa_equal(&m, &m2) || m.nstates != m2.nstates ||
                    memcmp(m.live, m2.live, (size_t)m.nstates) != 0;
        /* dfa_equal against the pair walk on an unrelated automaton */
        random_dfa(r, 1 + rnd(r, 3), &b);
        copy_dfa(&b, &mb);
        dfa_minimise(&mb);
        bad_eq += dfa_equal(&m, &mb) != equivalent(&a, &b);
        bad_empty += dfa_is_empty(&m) != !m.live[0] ||
                     dfa_is_empty(&m) != (m.nstates == 1 && !m.accept[0]);
        dfa_free(&a), dfa_free(&m), dfa_free(&p), dfa_free(&m2), dfa_free(&b), dfa_free(&mb);
        free(perm);
    }
    TEST_ASSERT(bad_lang == 0, "%d minimised DFAs changed the language", bad_lang);
    TEST_ASSERT(bad_form == 0, "%d minimised DFAs not minimal/canonical/live-correct", bad_form);
    TEST_ASSERT(bad_perm == 0, "%d renamed DFAs minimised differently", bad_perm);
    TEST_ASSERT(bad_eq == 0, "%d dfa_equal answers disagree with the pair walk", bad_eq);
    TEST_ASSERT(bad_empty == 0, "%d dfa_is_empty answers wrong", bad_empty);
}

static void test_product_reverse(struct rng *r)
{
    int t, op, bad_prod = 0, bad_rev = 0, bad_form = 0, rc;
    for (t = 0; t < 150; t++) {
        struct dfa x, y, out, rv, rr, mx;
        int s[MAXLEN], len;
        long idx, count;
        random_dfa(r, 1 + rnd(r, 6), &x);
        random_dfa(r, 1 + rnd(r, 6), &y);
        for (op = DFA_AND; op <= DFA_MINUS; op++) {
            if ((rc = dfa_product(&x, &y, op, &out)) != DFA_OK) {
                TEST_ASSERT(rc == DFA_OK, "product status %d", rc);
                continue;
            }
            bad_form += !well_formed(&out) || out.nstates_raw < out.nstates ||
                        out.nstates_raw > x.nstates * y.nstates;
            for (len = 0, count = 1; len <= MAXLEN; len++, count *= 4)
                for (idx = 0; idx < count; idx++) {
                    int ax, ay, want;
                    nth_string(idx, len, s);
                    ax = dfa_run(&x, s, len), ay = dfa_run(&y, s, len);
                    want = op == DFA_AND ? ax && ay : op == DFA_OR ? ax || ay : ax && !ay;
                    bad_prod += dfa_run(&out, s, len) != want;
                }
            dfa_free(&out);
        }
        rc = dfa_reverse(&x, &rv);
        TEST_ASSERT(rc == DFA_OK, "reverse status %d", rc);
        bad_form += !well_formed(&rv);
        bad_rev += !same_on_strings(&rv, &x, 1);
        rc = dfa_reverse(&rv, &rr); /* reversing twice: the minimal DFA of x */
        copy_dfa(&x, &mx);
        dfa_minimise(&mx);
        bad_rev += rc != DFA_OK || !dfa_equal(&rr, &mx);
        dfa_free(&x), dfa_free(&y), dfa_free(&rv), dfa_free(&rr), dfa_free(&mx);
    }
    TEST_ASSERT(bad_prod == 0, "%d product memberships wrong", bad_prod);
    TEST_ASSERT(bad_rev == 0, "%d reversal errors", bad_rev);
    TEST_ASSERT(bad_form == 0, "%d product/reverse results not minimal/canonical", bad_form);
}

/* Set of NFA states reachable by epsilon moves from `set`. */
static unsigned nfa_close(const int *from, const int *sym, const int *to, int ne, unsigned set)
{
    unsigned old;
    int i;
    do {
        old = set;
        for (i = 0; i < ne; i++)
            if (sym[i] == DFA_EPS && (set >> from[i] & 1u))
                set |= 1u << to[i];
    } while (set != old);
    return set;
}

static void test_determinise(struct rng *r)
{
    int t, bad = 0, bad_form = 0, bad_box = 0, rc;
    for (t = 0; t < 200; t++) {
        int n = 2 + rnd(r, NFA_MAX - 1), ne = rnd(r, 3 * n + 1), i, len, s[MAXLEN];
        int from[3 * NFA_MAX + 1], sym[3 * NFA_MAX + 1], to[3 * NFA_MAX + 1];
        int fin = rnd(r, n), in2, out2;
        struct dfa_nfa f = {0}, g = {0};
        struct dfa d, boxed;
        long idx, count;
        for (i = 0; i < n; i++)
            dfa_nfa_state(&f);
        for (i = 0; i < ne; i++) {
            from[i] = rnd(r, n), sym[i] = rnd(r, DFA_NSYM + 1), to[i] = rnd(r, n);
            dfa_nfa_edge(&f, from[i], sym[i], to[i]);
        }
        if ((rc = dfa_determinise(&f, 0, fin, &d)) != DFA_OK) {
            TEST_ASSERT(rc == DFA_OK, "determinise status %d", rc);
            dfa_nfa_free(&f);
            continue;
        }
        bad_form += !well_formed(&d);
        for (len = 0, count = 1; len <= MAXLEN; len++, count *= 4)
            for (idx = 0; idx < count; idx++) {
                unsigned set = nfa_close(from, sym, to, ne, 1u);
                int k, e;
                nth_string(idx, len, s);
                for (k = 0; k < len; k++) {
                    unsigned nx = 0;
                    for (e = 0; e < ne; e++)
                        if (sym[e] == s[k] && (set >> from[e] & 1u))
                            nx |= 1u << to[e];
                    set = nfa_close(from, sym, to, ne, nx);
                }
                bad += dfa_run(&d, s, len) != (int)(set >> fin & 1u);
            }
        /* a DFA boxed into another NFA (behind a junk state) keeps its language */
        dfa_nfa_state(&g);
        rc = dfa_nfa_embed(&g, &d, &in2, &out2);
        bad_box += rc != 0 || dfa_determinise(&g, in2, out2, &boxed) != DFA_OK ||
                   !dfa_equal(&boxed, &d);
        dfa_free(&boxed);
        dfa_free(&d), dfa_nfa_free(&f), dfa_nfa_free(&g);
    }
    TEST_ASSERT(bad == 0, "%d determinised memberships differ from the NFA", bad);
    TEST_ASSERT(bad_form == 0, "%d determinised DFAs not minimal/canonical", bad_form);
    TEST_ASSERT(bad_box == 0, "%d embedded DFAs changed language", bad_box);
}

/* NFA of "the k-th symbol from the end is 0": its minimal DFA has 2^k
 * states.  With `skip`, a first symbol is read and ignored first: 2^k + 1. */
static int kth_from_end(int k, int skip, struct dfa *out)
{
    struct dfa_nfa f = {0};
    int i, a, rc;
    for (i = 0; i <= k + 1; i++) /* state k + 1: the start when skipping */
        dfa_nfa_state(&f);
    for (a = 0; a < DFA_NSYM; a++)
        dfa_nfa_edge(&f, k + 1, a, 0);
    for (a = 0; a < DFA_NSYM; a++)
        dfa_nfa_edge(&f, 0, a, 0);
    dfa_nfa_edge(&f, 0, 0, 1);
    for (i = 1; i < k; i++)
        for (a = 0; a < DFA_NSYM; a++)
            dfa_nfa_edge(&f, i, a, i + 1);
    rc = dfa_determinise(&f, skip ? k + 1 : 0, k, out);
    dfa_nfa_free(&f);
    return rc;
}

static void test_caps(void)
{
    struct dfa d, par, out;
    struct dfa_nfa f = {0};
    int s[14] = {0, 1, 2, 3, 0, 0, 1, 1, 2, 2, 3, 3, 1, 2}, i, rc, last = 0;
    rc = kth_from_end(12, 0, &d); /* 4096 states: exactly at the cap */
    TEST_ASSERT(rc == DFA_OK && d.nstates == DFA_MAX_STATES && d.nstates_raw == DFA_MAX_STATES,
                "k = 12: status %d, %d states", rc, d.nstates);
    if (rc == DFA_OK) {
        TEST_ASSERT(dfa_run(&d, s, 12) == 1 && dfa_run(&d, s, 13) == 0 &&
                    dfa_run(&d, s, 14) == 0 && dfa_run(&d, s, 11) == 0,
                    "k = 12 memberships (12th symbol from the end)");
        /* x (2^12 states) times length parity (2) needs 8192 pairs */
        memset(&par, 0, sizeof par);
        par.nstates = 2;
        par.next = malloc(2 * DFA_NSYM * sizeof *par.next);
        par.accept = malloc(2);
        for (i = 0; i < 2 * DFA_NSYM; i++)
            par.next[i] = 1 - i / DFA_NSYM;
        par.accept[0] = 1, par.accept[1] = 0;
        rc = dfa_product(&d, &par, DFA_AND, &out);
        TEST_ASSERT(rc == DFA_ESTATES && out.nstates == 0 && !out.next && !out.accept,
                    "product over the cap: status %d, output not zeroed", rc);
        dfa_free(&par);
    }
    dfa_free(&d);
    rc = kth_from_end(12, 1, &d);
    TEST_ASSERT(rc == DFA_ESTATES && d.nstates == 0 && !d.next && !d.live,
                "4097 states must exceed the cap: status %d", rc);
    dfa_free(&d);
    rc = kth_from_end(11, 1, &d);
    TEST_ASSERT(rc == DFA_OK && d.nstates == 2049, "k = 11 skipping: %d states", d.nstates);
    dfa_free(&d);
    for (i = 0; i < DFA_NFA_MAX_STATES; i++)
        last = dfa_nfa_state(&f);
    TEST_ASSERT(last == DFA_NFA_MAX_STATES - 1 && dfa_nfa_state(&f) == -1,
                "NFA cap: last %d", last);
    dfa_nfa_free(&f);
    TEST_ASSERT(f.n == 0 && !f.from, "dfa_nfa_free zeroes");
    dfa_free(NULL), dfa_nfa_free(NULL);
}

int main(void)
{
    struct rng r = rng_make(20240611u, RNG_STREAM_TEST, 0, 0);
    test_minimise(&r);
    test_product_reverse(&r);
    test_determinise(&r);
    test_caps();
    return TEST_REPORT("dfa");
}
