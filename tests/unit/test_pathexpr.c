/* test_pathexpr.c -- proofs by enumeration for the path-space split, and
 * random expressions against a brute-force matcher.
 *
 * Oracles that share no code with src/pathexpr.c:
 *  - hand-written predicates for every named set (pred_*), read directly
 *    off the paper's expressions [paper §3.1, Eq. 3; docs/algorithm.md,
 *    "The split"];
 *  - a memoised backtracking matcher over randomly generated ASTs (the
 *    generator prints them with the minimal parentheses the documented
 *    precedence needs, so the parser's precedence is under test too);
 *  - table-filling (Moore) distinguishability for minimality.
 */
#include <stdlib.h>
#include <string.h>

#include "pathexpr.h"
#include "rng.h"
#include "test.h"

#define MAXN 24 /* longest string handed to the brute-force matcher */

/* ------------------------------------------------ named-set predicates */

static int mid_sd(const char *s, int i, int j)
{
    for (; i < j; i++)
        if (s[i] != 'S' && s[i] != 'D')
            return 0;
    return 1;
}

static int pred_all(const char *s, int n) { return n >= 2 && s[0] == 'E' && s[n - 1] == 'L' && mid_sd(s, 1, n - 1); }
static int pred_light_all(const char *s, int n) { return n >= 2 && s[0] == 'L' && s[n - 1] == 'E' && mid_sd(s, 1, n - 1); }
static int pred_w(const char *s, int n) { return pred_all(s, n) || pred_light_all(s, n); }

/* x[0..m) = (S|D)* D+ S+ D? : drop an optional final D, then the trailing
 * S run (it must be non-empty) must be preceded by a D. */
static int caustic_mid(const char *x, int m)
{
    int strip, k;
    for (strip = 0; strip <= 1; strip++) {
        if (strip && (m < 1 || x[m - 1] != 'D'))
            continue;
        k = m - strip;
        if (k < 1 || x[k - 1] != 'S')
            continue;
        while (k > 0 && x[k - 1] == 'S')
            k--;
        if (k > 0 && x[k - 1] == 'D')
            return 1;
    }
    return 0;
}

/* x[0..m) = S+ D+ (S|D)* */
static int s4_mid(const char *x, int m)
{
    int k = 0;
    while (k < m && x[k] == 'S')
        k++;
    return k >= 1 && k < m && x[k] == 'D';
}

static int pred_caustic(const char *s, int n) { return pred_all(s, n) && caustic_mid(s + 1, n - 2); }
static int pred_noncaustic(const char *s, int n) { return pred_all(s, n) && !caustic_mid(s + 1, n - 2); }

static int pred_S1(const char *s, int n)
{
    int i;
    for (i = 1; pred_all(s, n) && i < n - 1; i++)
        if (s[i] != 'S')
            return 0;
    return pred_all(s, n);
}

static int pred_S2(const char *s, int n)
{
    int i = 1;
    if (!pred_all(s, n))
        return 0;
    while (i < n - 1 && s[i] == 'S')
        i++;
    if (i == n - 1)
        return 0;
    for (; i < n - 1; i++)
        if (s[i] != 'D')
            return 0;
    return 1;
}

/* E S^a D z D D L */
static int pred_S3(const char *s, int n)
{
    int i = 1;
    if (!pred_all(s, n))
        return 0;
    while (i < n - 1 && s[i] == 'S')
        i++;
    return i < n - 1 && s[i] == 'D' && (n - 1) - (i + 1) >= 2 && s[n - 2] == 'D' && s[n - 3] == 'D';
}

static int pred_S4(const char *s, int n) { return pred_light_all(s, n) && s4_mid(s + 1, n - 2); }
static int pred_S5(const char *s, int n) { return pred_light_all(s, n) && n >= 3 && s[1] == 'D' && s4_mid(s + 2, n - 3); }

static int pred_photon_caustic(const char *s, int n)
{
    int strip;
    if (n < 1 || s[0] != 'L' || !mid_sd(s, 1, n))
        return 0;
    for (strip = 0; strip <= 1; strip++)
        if ((!strip || (n >= 2 && s[1] == 'D')) && s4_mid(s + 1 + strip, n - 1 - strip))
            return 1;
    return 0;
}

static int pred_photon_all(const char *s, int n) { return n >= 2 && s[0] == 'L' && mid_sd(s, 1, n) && s[n - 1] == 'D'; }

typedef int (*pred_fn)(const char *, int);
static const struct { const char *name; pred_fn f; } names[] = {
    {"all", pred_all}, {"light_all", pred_light_all}, {"caustic", pred_caustic},
    {"noncaustic", pred_noncaustic}, {"S1", pred_S1}, {"S2", pred_S2}, {"S3", pred_S3},
    {"S4", pred_S4}, {"S5", pred_S5}, {"photon_caustic", pred_photon_caustic},
    {"photon_all", pred_photon_all},
};
#define NNAMES ((int)(sizeof names / sizeof names[0]))

/* --------------------------------------------------------------- helpers */

static struct pathexpr compile_ok(const char *src)
{
    struct pathexpr p;
    struct err e;
    err_clear(&e);
    if (pathexpr_compile(src, &p, &e)) {
        TEST_ASSERT(0, "compile '%s': %s", src, e.msg);
        if (pathexpr_compile("E & L", &p, &e)) /* the empty language, so callers go on */
            exit(TEST_REPORT("pathexpr"));
    }
    return p;
}

static int m(const struct pathexpr *p, const char *s) { return pathexpr_match(p, s) == 1; }

static void reverse_str(const char *s, char *out)
{
    int n = (int)strlen(s), i;
    for (i = 0; i < n; i++)
        out[i] = s[n - 1 - i];
    out[n] = '\0';
}

/* Counts mismatches of one property and remembers the first witness. */
struct tally { int bad; char first[64]; };

static void tally(struct tally *t, int ok, const char *s)
{
    if (!ok && t->bad++ == 0) {
        strncpy(t->first, s, sizeof t->first - 1);
        t->first[sizeof t->first - 1] = '\0';
    }
}

#define TALLY_CHECK(t, what) TEST_ASSERT((t).bad == 0, "%s: %d bad, e.g. '%s'", what, (t).bad, (t).first)

/* ------------------------------------------ enumeration over all paths */

/* The k-th string of length n over {S,D} between `head` and `tail`. */
static void make_path(char head, char tail, int len, unsigned bits, char *w)
{
    int i;
    w[0] = head;
    for (i = 0; i < len; i++)
        w[1 + i] = (bits >> i) & 1u ? 'S' : 'D';
    w[len + 1] = tail;
    w[len + 2] = '\0';
}

static void test_named_sets(void)
{
    struct pathexpr p[NNAMES];
    struct tally t = {0, ""};
    char w[32];
    int i, k, count = 0;
    unsigned b;
    const char *def;
    for (i = 0; pathexpr_name(i, &def); i++) {
        size_t j, n = strlen(pathexpr_name(i, NULL)), letters = 0;
        for (j = 0; j < n; j++)
            letters += pathexpr_sym(pathexpr_name(i, NULL)[j]) >= 0;
        TEST_ASSERT(i < NNAMES && strcmp(pathexpr_name(i, NULL), names[i].name) == 0,
                    "name %d is '%s'", i, pathexpr_name(i, NULL));
        TEST_ASSERT(letters < n, "name '%s' would read as symbols", pathexpr_name(i, NULL));
    }
    TEST_ASSERT(i == NNAMES, "%d named sets", i);
    for (i = 0; i < NNAMES; i++)
        p[i] = compile_ok(names[i].name);
    /* Every named set against its predicate on every eye- and light-first
     * path with up to 14 interior vertices, and on every prefix L(S|D)^k. */
    for (k = 0; k <= 14; k++)
        for (b = 0; b < (1u << k); b++) {
            int h;
            for (h = 0; h < 3; h++) {
                make_path(h == 0 ? 'E' : 'L', h == 0 ? 'L' : 'E', k, b, w);
                if (h == 2)
                    w[k + 1] = '\0'; /* the photon prefix L(S|D)^k */
                for (i = 0; i < NNAMES; i++)
                    tally(&t, m(&p[i], w) == names[i].f(w, (int)strlen(w)), w), count++;
            }
        }
    TALLY_CHECK(t, "named sets agree with their predicates");
    TEST_ASSERT(count > 1000000, "%d comparisons", count);
    for (i = 0; i < NNAMES; i++)
        pathexpr_free(&p[i]);
}

/* The split of paper §3.1 as [docs/algorithm.md, "The split"] states it,
 * string by string. */
static void test_split_enumeration(void)
{
    struct pathexpr s1 = compile_ok("S1"), s2 = compile_ok("S2"), s3 = compile_ok("S3");
    struct pathexpr c = compile_ok("caustic"), nc = compile_ok("noncaustic");
    struct pathexpr s45 = compile_ok("S4 | S5"), pc = compile_ok("photon_caustic");
    struct pathexpr pa = compile_ok("photon_all"), rc, ov = compile_ok("E S* D D D+ L");
    struct tally disj = {0, ""}, cover = {0, ""}, ncs = {0, ""}, rev = {0, ""}, over = {0, ""};
    struct tally gath = {0, ""}, sppm = {0, ""};
    struct err e;
    char w[32], r[32];
    int k, n, f;
    unsigned b;
    TEST_ASSERT(pathexpr_reverse(&s45, &rc, &e) == 0, "reverse S4|S5: %s", e.msg);
    for (k = 0; k <= 14; k++)
        for (b = 0; b < (1u << k); b++) {
            int a1, a2, a3, ac;
            make_path('E', 'L', k, b, w);
            n = k + 2;
            a1 = m(&s1, w), a2 = m(&s2, w), a3 = m(&s3, w), ac = m(&c, w);
            /* Pairwise disjoint, except the paper's S2 and S3 share E S* D D D+ L. */
            tally(&disj, !(a1 && a2) && !(a1 && a3) && !(a1 && ac) && !(a2 && ac) && !(a3 && ac), w);
            tally(&over, (a2 && a3) == m(&ov, w), w);
            tally(&cover, a1 || a2 || a3 || ac, w);
            tally(&ncs, (a1 || a2 || a3) == m(&nc, w), w);
            reverse_str(w, r);
            tally(&rev, m(&s45, r) == ac && m(&rc, w) == ac, w);
            /* Gather: the hitpoint is the first D from the eye; the photon
             * stored there has the light-first prefix P = reverse(w[f..n)).
             * Storing by photon_caustic must complete exactly C. */
            for (f = 1; f < n - 1 && w[f] != 'D'; f++)
                ;
            if (f == n - 1) { /* no diffuse vertex: no hitpoint, never caustic */
                tally(&gath, !ac, w);
                tally(&sppm, a1, w);
            } else {
                reverse_str(w + f, r);
                tally(&gath, m(&pc, r) == ac, w);
                tally(&sppm, m(&pa, r) && !a1, w);
            }
        }
    TALLY_CHECK(disj, "S1, S2, S3, C pairwise disjoint (but S2/S3)");
    TALLY_CHECK(over, "S2 & S3 == E S* D D D+ L");
    TALLY_CHECK(cover, "S1|S2|S3|C covers E(S|D)*L");
    TALLY_CHECK(ncs, "S1|S2|S3 == noncaustic");
    TALLY_CHECK(rev, "reverse(S4|S5) == C");
    TALLY_CHECK(gath, "photon_caustic at the first eye D completes exactly C");
    TALLY_CHECK(sppm, "photon_all at the first eye D + E S* L covers all, disjointly");
    pathexpr_free(&s1), pathexpr_free(&s2), pathexpr_free(&s3), pathexpr_free(&c);
    pathexpr_free(&nc), pathexpr_free(&s45), pathexpr_free(&pc), pathexpr_free(&pa);
    pathexpr_free(&rc), pathexpr_free(&ov);
}

/* `!X` is the complement within W = E(S|D)*L | L(S|D)*E. */
static void test_complement(void)
{
    static const char *const xs[] = {"caustic", "S1", "E D L", "S2 | S1", "E (S|D)* D L",
                                     "S4", ".*", "E D* L & E D D L", "L . E"};
    struct tally t = {0, ""};
    struct rng g = rng_make(7, RNG_STREAM_TEST, 1, 0);
    char src[64], w[32];
    int i, k, j;
    unsigned b;
    for (i = 0; i < (int)(sizeof xs / sizeof xs[0]); i++) {
        struct pathexpr x = compile_ok(xs[i]), nx;
        snprintf(src, sizeof src, "!(%s)", xs[i]);
        nx = compile_ok(src);
        for (k = 0; k <= 10; k++)
            for (b = 0; b < (1u << k); b++) {
                make_path('E', 'L', k, b, w);
                tally(&t, m(&nx, w) == !m(&x, w), w);
                make_path('L', 'E', k, b, w);
                tally(&t, m(&nx, w) == !m(&x, w), w);
            }
        for (j = 0; j < 3000; j++) { /* junk never matches `!X` */
            int n = (int)(rng_uniform(&g) * 9);
            for (k = 0; k < n; k++)
                w[k] = "ELDS"[(int)(rng_uniform(&g) * 4)];
            w[n] = '\0';
            if (!pred_w(w, n))
                tally(&t, !m(&nx, w), w);
        }
        pathexpr_free(&x), pathexpr_free(&nx);
    }
    TALLY_CHECK(t, "!X == W - X");
}

/* Language identities through the API (minimal canonical DFAs compared). */
static void check_equal(const char *a, const char *b, int want)
{
    struct pathexpr x = compile_ok(a), y = compile_ok(b);
    TEST_ASSERT(pathexpr_equal(&x, &y) == want, "'%s' %s '%s'", a, want ? "==" : "!=", b);
    pathexpr_free(&x), pathexpr_free(&y);
}

static void check_empty(const char *a, int want)
{
    struct pathexpr x = compile_ok(a);
    TEST_ASSERT(pathexpr_is_empty(&x) == want, "'%s' empty: %d", a, want);
    pathexpr_free(&x);
}

static void check_reverse(const char *a, const char *b)
{
    struct pathexpr x = compile_ok(a), y = compile_ok(b), r, rr;
    struct err e;
    TEST_ASSERT(pathexpr_reverse(&x, &r, &e) == 0, "reverse '%s': %s", a, e.msg);
    TEST_ASSERT(pathexpr_equal(&r, &y), "reverse('%s') == '%s'", a, b);
    TEST_ASSERT(pathexpr_reverse(&r, &rr, &e) == 0 && pathexpr_equal(&rr, &x), "reverse twice '%s'", a);
    pathexpr_free(&x), pathexpr_free(&y), pathexpr_free(&r), pathexpr_free(&rr);
}

static void test_identities(void)
{
    static const char *const ops[] = {"&", "|", "-"};
    struct pathexpr a = compile_ok("S2"), b = compile_ok("S3"), c, d;
    struct err e;
    char src[64];
    int op;
    check_equal("S1|S2|S3|caustic", "all", 1);
    check_equal("S1|S2|S3", "noncaustic", 1);
    check_equal("!caustic & all", "noncaustic", 1);
    check_equal("!caustic", "noncaustic", 0); /* W also holds light-first paths */
    check_equal("!!caustic", "caustic", 1);
    check_equal("S2 & S3", "E S* D D D+ L", 1);
    check_equal("S4 | S5", "L D? S+ D+ (S|D)* E", 1);
    check_equal("E ( S | D ) *\tL", "all", 1);
    check_equal("ESDDL", "E S D D L", 1);
    check_equal("D**", "D*", 1);
    check_equal("(D+)?", "D*", 1);
    check_equal("D?+", "D*", 1);
    check_equal("!E D L | E L", "(all | light_all) - E D L", 1);
    check_equal("E L & E .", "E L", 1);
    check_equal("E . - E D", "E (E|L|S)", 1);
    check_equal("photon_all", "L (S|D)* D", 1);
    check_empty("S1 & S2", 1), check_empty("S1 & S3", 1), check_empty("S1 & caustic", 1);
    check_empty("S2 & caustic", 1), check_empty("S3 & caustic", 1), check_empty("S4 & S5", 1);
    check_empty("S2 & S3", 0), check_empty("all - noncaustic - caustic", 1);
    check_reverse("S4 | S5", "caustic");
    check_reverse("caustic", "S4|S5");
    check_reverse("!caustic", "!(S4|S5)");
    check_reverse("all", "light_all");
    check_reverse("photon_caustic", "(S|D)* D+ S+ D? L");
    for (op = PATHEXPR_AND; op <= PATHEXPR_MINUS; op++) {
        TEST_ASSERT(pathexpr_combine(&a, &b, op, &c, &e) == 0, "combine %d: %s", op, e.msg);
        snprintf(src, sizeof src, "S2 %s S3", ops[op]);
        d = compile_ok(src);
        TEST_ASSERT(pathexpr_equal(&c, &d), "combine == '%s'", src);
        TEST_ASSERT(strcmp(c.source, op == 0 ? "(S2)&(S3)" : op == 1 ? "(S2)|(S3)" : "(S2)-(S3)") == 0,
                    "source '%s'", c.source);
        pathexpr_free(&c), pathexpr_free(&d);
    }
    TEST_ASSERT(pathexpr_combine(&a, &b, 9, &c, &e) == -1, "bad op rejected");
    TEST_ASSERT(pathexpr_match(&a, "E S D x L") == -1 && pathexpr_match(&a, " E S D L ") == 1,
                "match on text");
    TEST_ASSERT(strcmp(a.source, "S2") == 0, "source kept");
    pathexpr_free(&a), pathexpr_free(&b);
    pathexpr_free(&a); /* twice is harmless */
}

/* How pt/ppm use the DFA: one step per vertex, the contribution completes
 * with L (implicit hit or NEE), the photon stops once the state is dead. */
static void test_vertex_stepping(void)
{
    struct pathexpr nc = compile_ok("noncaustic"), pc = compile_ok("photon_caustic");
    int s = pathexpr_step(&nc, nc.start, PATH_E), t;
    s = pathexpr_step(&nc, s, PATH_D);                       /* E D */
    TEST_ASSERT(pathexpr_accepts(&nc, pathexpr_step(&nc, s, PATH_L)), "E D L kept (NEE)");
    s = pathexpr_step(&nc, s, PATH_S);                       /* E D S */
    TEST_ASSERT(!pathexpr_accepts(&nc, pathexpr_step(&nc, s, PATH_L)), "E D S L skipped");
    s = pathexpr_step(&nc, s, PATH_D);                       /* E D S D */
    TEST_ASSERT(!pathexpr_accepts(&nc, pathexpr_step(&nc, s, PATH_L)), "E D S D L skipped");
    s = pathexpr_step(&nc, s, PATH_D);                       /* E D S D D */
    TEST_ASSERT(pathexpr_accepts(&nc, pathexpr_step(&nc, s, PATH_L)), "E D S D D L kept");
    t = pathexpr_step(&pc, pc.start, PATH_L);
    t = pathexpr_step(&pc, t, PATH_D);
    TEST_ASSERT(pathexpr_live(&pc, t) && !pathexpr_accepts(&pc, t), "L D: go on, do not store");
    TEST_ASSERT(!pathexpr_live(&pc, pathexpr_step(&pc, t, PATH_D)), "L D D: terminate");
    t = pathexpr_step(&pc, pathexpr_step(&pc, t, PATH_S), PATH_D);
    TEST_ASSERT(pathexpr_accepts(&pc, t), "L D S D: store");
    pathexpr_free(&nc), pathexpr_free(&pc);
}

/* ------------------------------------ random expressions, brute force */

enum { G_SYM, G_ANY, G_NAME, G_CAT, G_ALT, G_STAR, G_PLUS, G_OPT, G_NOT, G_AND, G_MINUS };
struct gnode { int type, val, nk, k[3]; };

struct gen {
    struct gnode n[128];
    int nn;
    struct rng r;
    char text[1024];
    int len;
    /* brute-force state: the string and a memo over (node, i, j) */
    const char *s;
    int sn;
    unsigned char memo[128 * (MAXN + 1) * (MAXN + 1)];
};

static int rnd(struct gen *g, int n) { return (int)(rng_uniform(&g->r) * (real)n) % n; }

static int gen_node(struct gen *g, int depth)
{
    int i = g->nn++, u = rnd(g, 100), j;
    struct gnode *nd = &g->n[i];
    nd->nk = 0;
    if (depth >= 4 || u < 35) {
        u = rnd(g, 100);
        nd->type = u < 75 ? G_SYM : u < 83 ? G_ANY : G_NAME;
        nd->val = nd->type == G_SYM ? rnd(g, 4) : nd->type == G_NAME ? rnd(g, NNAMES) : 0;
        return i;
    }
    u = rnd(g, 100);
    nd->type = u < 30 ? G_CAT : u < 50 ? G_ALT : u < 58 ? G_STAR : u < 66 ? G_PLUS
             : u < 74 ? G_OPT : u < 82 ? G_NOT : u < 91 ? G_AND : G_MINUS;
    nd->nk = nd->type == G_CAT || nd->type == G_ALT ? 2 + rnd(g, 2)
           : nd->type == G_AND || nd->type == G_MINUS ? 2 : 1;
    for (j = 0; j < nd->nk; j++) {
        int c = gen_node(g, depth + 1);
        g->n[i].k[j] = c; /* g->n does not move, but keep the index form */
    }
    return i;
}

/* Precedence levels of the documented grammar. */
static int glevel(int type)
{
    switch (type) {
    case G_ALT: return 0;
    case G_AND: case G_MINUS: return 1;
    case G_NOT: return 2;
    case G_CAT: return 3;
    case G_STAR: case G_PLUS: case G_OPT: return 4;
    default: return 5;
    }
}

static void put(struct gen *g, const char *s)
{
    size_t n = strlen(s);
    if (g->len + (int)n < (int)sizeof g->text) {
        memcpy(g->text + g->len, s, n);
        g->len += (int)n;
        g->text[g->len] = '\0';
    }
}

static void space(struct gen *g) { if (rnd(g, 3) == 0) put(g, " "); }

static void gen_print(struct gen *g, int i, int minlevel)
{
    const struct gnode *nd = &g->n[i];
    int j, paren = glevel(nd->type) < minlevel;
    static const char *const syms[] = {"E", "L", "D", "S"};
    if (paren)
        put(g, "("), space(g);
    switch (nd->type) {
    case G_SYM: put(g, syms[nd->val]); break;
    case G_ANY: put(g, "."); break;
    case G_NAME: put(g, names[nd->val].name); break;
    case G_ALT:
        for (j = 0; j < nd->nk; j++) {
            if (j)
                space(g), put(g, "|"), space(g);
            gen_print(g, nd->k[j], 1);
        }
        break;
    case G_AND: case G_MINUS:
        gen_print(g, nd->k[0], 1);
        space(g), put(g, nd->type == G_AND ? "&" : "-"), space(g);
        gen_print(g, nd->k[1], 2);
        break;
    case G_NOT: put(g, "!"), space(g), gen_print(g, nd->k[0], 2); break;
    case G_CAT:
        for (j = 0; j < nd->nk; j++) {
            /* symbols may be glued ("ESD"); names need a separator */
            if (j && !(g->n[nd->k[j - 1]].type == G_SYM && g->n[nd->k[j]].type == G_SYM && rnd(g, 2)))
                put(g, " ");
            gen_print(g, nd->k[j], 3);
        }
        break;
    default:
        gen_print(g, nd->k[0], 5);
        put(g, nd->type == G_STAR ? "*" : nd->type == G_PLUS ? "+" : "?");
    }
    if (paren)
        space(g), put(g, ")");
}

static int bf(struct gen *g, int i, int a, int b);

static int bf_cat(struct gen *g, const struct gnode *nd, int k, int a, int b)
{
    int c;
    if (k == nd->nk - 1)
        return bf(g, nd->k[k], a, b);
    for (c = a; c <= b; c++)
        if (bf(g, nd->k[k], a, c) && bf_cat(g, nd, k + 1, c, b))
            return 1;
    return 0;
}

/* Does s[a..b) belong to the language of node i?  Straight from the
 * definitions; memoised so starred sub-terms stay polynomial. */
static int bf(struct gen *g, int i, int a, int b)
{
    const struct gnode *nd = &g->n[i];
    unsigned char *mm = &g->memo[(i * (g->sn + 1) + a) * (g->sn + 1) + b];
    int r = 0, c, j;
    if (*mm)
        return *mm - 1;
    switch (nd->type) {
    case G_SYM: r = b == a + 1 && g->s[a] == "ELDS"[nd->val]; break;
    case G_ANY: r = b == a + 1; break;
    case G_NAME: r = names[nd->val].f(g->s + a, b - a); break;
    case G_CAT: r = bf_cat(g, nd, 0, a, b); break;
    case G_ALT:
        for (j = 0; j < nd->nk && !r; j++)
            r = bf(g, nd->k[j], a, b);
        break;
    case G_STAR: case G_PLUS: /* X* = e | X X*,  X+ = X | X X+  (non-empty first X) */
        r = nd->type == G_STAR ? a == b : bf(g, nd->k[0], a, b);
        for (c = a + 1; c <= b && !r; c++)
            r = bf(g, nd->k[0], a, c) && bf(g, i, c, b);
        break;
    case G_OPT: r = a == b || bf(g, nd->k[0], a, b); break;
    case G_NOT: r = pred_w(g->s + a, b - a) && !bf(g, nd->k[0], a, b); break;
    case G_AND: r = bf(g, nd->k[0], a, b) && bf(g, nd->k[1], a, b); break;
    default: r = bf(g, nd->k[0], a, b) && !bf(g, nd->k[1], a, b); break;
    }
    *mm = (unsigned char)(r + 1);
    return r;
}

static int bf_match(struct gen *g, int root, const char *s)
{
    g->s = s;
    g->sn = (int)strlen(s);
    memset(g->memo, 0, (size_t)(g->nn * (g->sn + 1) * (g->sn + 1)));
    return bf(g, root, 0, g->sn);
}

static void random_string(struct gen *g, char *w)
{
    int n = rnd(g, 13), i, wf = n >= 2 && rnd(g, 2);
    for (i = 0; i < n; i++)
        w[i] = wf ? "SD"[rnd(g, 2)] : "ELDS"[rnd(g, 4)];
    if (wf)
        w[0] = rnd(g, 2) ? 'E' : 'L', w[n - 1] = w[0] == 'E' ? 'L' : 'E';
    w[n] = '\0';
}

/* Independent checks of the automaton's invariants: total, every state
 * reachable, no two states equivalent (table filling), live exact. */
static int check_minimal(const struct pathexpr *p)
{
    static unsigned char dist[64 * 64];
    int n = p->nstates, i, j, a, changed = 1, reach[64], nr = 1, q[64];
    if (n > 64)
        return 1;
    for (i = 0; i < n * 4; i++)
        if (p->next[i] < 0 || p->next[i] >= n)
            return 0;
    for (i = 0; i < n; i++)
        reach[i] = 0;
    reach[p->start] = 1, q[0] = p->start;
    for (i = 0; i < nr; i++)
        for (a = 0; a < 4; a++)
            if (!reach[p->next[q[i] * 4 + a]])
                reach[p->next[q[i] * 4 + a]] = 1, q[nr++] = p->next[q[i] * 4 + a];
    if (nr != n)
        return 0;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++)
            dist[i * n + j] = p->accept[i] != p->accept[j];
    while (changed)
        for (changed = 0, i = 0; i < n; i++)
            for (j = 0; j < n; j++)
                for (a = 0; a < 4 && !dist[i * n + j]; a++)
                    if (dist[p->next[i * 4 + a] * n + p->next[j * 4 + a]])
                        dist[i * n + j] = 1, changed = 1;
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++)
            if (!dist[i * n + j])
                return 0;
    for (i = 0; i < n; i++) { /* live[i] iff an accepting state is reachable from i */
        int seen[64] = {0}, nq = 1, found = 0, k;
        q[0] = i, seen[i] = 1;
        for (k = 0; k < nq; k++) {
            found |= p->accept[q[k]];
            for (a = 0; a < 4; a++)
                if (!seen[p->next[q[k] * 4 + a]])
                    seen[p->next[q[k] * 4 + a]] = 1, q[nq++] = p->next[q[k] * 4 + a];
        }
        if (found != p->live[i])
            return 0;
    }
    return 1;
}

/* Some accepted continuation of length <= depth from DFA state s? */
static int any_continuation(const struct pathexpr *p, int s, int depth)
{
    int a;
    if (p->accept[s])
        return 1;
    for (a = 0; a < 4 && depth > 0; a++)
        if (any_continuation(p, pathexpr_step(p, s, a), depth - 1))
            return 1;
    return 0;
}

/* live/accept at every prefix: accept == brute force on the prefix; for
 * small DFAs (<= 9 states, so 8 steps reach every reachable state) live ==
 * some continuation of length <= 8 is accepted; and a brute-force accepted
 * continuation of length <= 2 implies live. */
static void check_prefixes(struct gen *g, int root, const struct pathexpr *p, const char *w,
                           struct tally *t)
{
    char buf[MAXN + 1], c2[3];
    int n = (int)strlen(w), i, s = p->start, a, b;
    for (i = 0; i <= n; i++) {
        int live = p->live[s], found = 0;
        memcpy(buf, w, (size_t)i), buf[i] = '\0';
        tally(t, p->accept[s] == bf_match(g, root, buf), buf);
        if (p->nstates <= 9)
            tally(t, live == any_continuation(p, s, 8), buf);
        for (a = -1; a < 4 && !found; a++)
            for (b = -1; b < 4 && !found; b++) {
                c2[0] = a < 0 ? '\0' : "ELDS"[a];
                c2[1] = a < 0 || b < 0 ? '\0' : "ELDS"[b];
                c2[2] = '\0';
                memcpy(buf + i, c2, 3);
                found = bf_match(g, root, buf);
            }
        tally(t, !found || live, w);
        if (i < n)
            s = pathexpr_step(p, s, pathexpr_sym(w[i]));
    }
}

static void test_random(void)
{
    static struct gen g;
    struct tally fwd = {0, ""}, rev = {0, ""}, mini = {0, ""}, pre = {0, ""}, cap = {0, ""};
    char w[MAXN + 1], r[MAXN + 1];
    int x, j, root, compiled = 0, capped = 0, nonempty = 0, hits = 0;
    g.r = rng_make(2010, RNG_STREAM_TEST, 2, 0);
    for (x = 0; x < 400; x++) {
        struct pathexpr p, q;
        struct err e;
        int nrev;
        g.nn = 0, g.len = 0, g.text[0] = '\0';
        root = gen_node(&g, 0);
        gen_print(&g, root, 0);
        if (pathexpr_compile(g.text, &p, &e)) {
            tally(&cap, strstr(e.msg, "exceeds") != NULL, g.text);
            capped++;
            continue;
        }
        compiled++;
        nonempty += !pathexpr_is_empty(&p);
        nrev = pathexpr_reverse(&p, &q, &e) == 0;
        tally(&mini, p.nstates <= p.nstates_raw && check_minimal(&p) &&
                     (!nrev || (q.nstates <= q.nstates_raw && check_minimal(&q))), g.text);
        for (j = 0; j < 150; j++) {
            int want;
            random_string(&g, w);
            want = bf_match(&g, root, w);
            hits += want;
            tally(&fwd, m(&p, w) == want, g.text);
            reverse_str(w, r);
            if (nrev)
                tally(&rev, m(&q, r) == want, g.text);
            if (j < 4 && g.nn <= 8)
                check_prefixes(&g, root, &p, w, &pre);
        }
        pathexpr_free(&p), pathexpr_free(&q);
    }
    TALLY_CHECK(fwd, "random expressions == brute force");
    TALLY_CHECK(rev, "reversed automata == brute force on reversed strings");
    TALLY_CHECK(mini, "minimal, total, reachable, live exact, <= raw states");
    TALLY_CHECK(pre, "accept/live at every prefix");
    TALLY_CHECK(cap, "only the state cap rejects a generated expression");
    printf("# random: %d expressions compiled, %d over the state cap, %d non-empty, "
           "%d of %d strings matched\n", compiled, capped, nonempty, hits, compiled * 150);
    TEST_ASSERT(compiled > 350 && nonempty > 200 && hits > 2000, "too few interesting cases");
}

/* ------------------------------------------------------------- errors */

static void check_error(const char *src, const char *want)
{
    struct pathexpr p;
    struct err e;
    err_clear(&e);
    TEST_ASSERT(pathexpr_compile(src, &p, &e) == -1 && strcmp(e.msg, want) == 0,
                "'%.40s': got \"%s\", want \"%s\"", src, e.msg, want);
    TEST_ASSERT(p.nstates == 0 && p.next == NULL, "out zeroed on error");
    pathexpr_free(&p);
}

static void test_errors(void)
{
    char *big = malloc(1000001);
    struct pathexpr p;
    struct err e;
    int i;
    check_error("E(D", "path expression 'E(D': missing ')' at column 4");
    check_error("E)", "path expression 'E)': unexpected ')' at column 2");
    check_error("caustc", "path expression 'caustc': unknown name 'caustc' at column 1");
    check_error("E(x", "path expression 'E(x': unexpected character 'x' at column 3");
    check_error("", "path expression '': empty expression");
    check_error(" \t ", "path expression ' \\x09 ': empty expression");
    check_error("E|", "path expression 'E|': unexpected end of expression at column 3");
    check_error("*E", "path expression '*E': unexpected '*' at column 1");
    check_error("()", "path expression '()': unexpected ')' at column 2");
    check_error("E !D", "path expression 'E !D': unexpected '!' at column 3");
    check_error("ES1", "path expression 'ES1': unknown name 'ES1' at column 1");
    check_error("E # L", "path expression 'E # L': unexpected character '#' at column 3");
    check_error("E \001", "path expression 'E \\x01': unexpected byte 0x01 at column 3");
    check_error(". * D . . . . . . . . . . . .",
                "path expression '. * D . . . . . . . . . . . .': automaton exceeds 4096 states");
    TEST_ASSERT(pathexpr_compile(NULL, &p, &e) == -1, "NULL source");
    if (!big)
        return;
    for (i = 0; i < 10000; i++) /* deep nesting: an error, not a stack overflow */
        big[i] = '(', big[10001 + i] = ')';
    big[10000] = 'E', big[20001] = '\0';
    TEST_ASSERT(pathexpr_compile(big, &p, &e) == -1 && strstr(e.msg, "longer than") != NULL,
                "%s", e.msg);
    memmove(big + 2000, big + 10000, 2002), big[4001] = '\0'; /* 2000 deep, short enough */
    TEST_ASSERT(pathexpr_compile(big, &p, &e) == -1 &&
                strstr(e.msg, "nesting deeper than 100 levels at column 101") != NULL, "%s", e.msg);
    memset(big, '!', 4000), big[4000] = 'E', big[4001] = '\0';
    TEST_ASSERT(pathexpr_compile(big, &p, &e) == -1 &&
                strstr(e.msg, "nesting deeper than 100 levels at column 101") != NULL, "%s", e.msg);
    memset(big, '(', 100), memset(big + 101, ')', 100), big[100] = 'E', big[201] = '\0';
    TEST_ASSERT(pathexpr_compile(big, &p, &e) == 0 && pathexpr_match(&p, "E") == 1, "100 deep is fine");
    pathexpr_free(&p);
    memset(big, 'D', 1000000), big[1000000] = '\0';
    TEST_ASSERT(pathexpr_compile(big, &p, &e) == -1 &&
                strcmp(e.msg, "path expression 'DDDDDDDDDDDDDDDDDDDDDDDDDDDDDDDDDDDDDDDD...': "
                              "longer than 4096 characters") == 0, "%s", e.msg);
    big[4095] = '\0'; /* D^4095: 4097 subset states, one too many */
    TEST_ASSERT(pathexpr_compile(big, &p, &e) == -1 && strstr(e.msg, "exceeds 4096 states"), "%s", e.msg);
    big[4000] = '\0'; /* D^4000 fits: 4002 states, long paths are fine */
    TEST_ASSERT(pathexpr_compile(big, &p, &e) == 0 && p.nstates == 4002, "D^4000: %s", e.msg);
    if (p.nstates == 4002) {
        TEST_ASSERT(pathexpr_match(&p, big) == 1, "D^4000 matches itself");
        big[3999] = '\0';
        TEST_ASSERT(pathexpr_match(&p, big) == 0, "D^3999 does not");
    }
    pathexpr_free(&p);
    for (i = 0; i < 4096; i++) /* the longest source: 1366 alternatives, a small DFA */
        big[i] = "E|D"[i % 3];
    big[4096] = '\0';
    big[4095] = 'S';
    err_clear(&e);
    TEST_ASSERT(pathexpr_compile(big, &p, &e) == 0 && p.nstates == 4 && pathexpr_match(&p, "DS") == 1,
                "wide: %d states %s", p.nstates, e.msg);
    pathexpr_free(&p);
    free(big);
}

int main(void)
{
    test_named_sets();
    test_split_enumeration();
    test_complement();
    test_identities();
    test_vertex_stepping();
    test_random();
    test_errors();
    return TEST_REPORT("pathexpr");
}
