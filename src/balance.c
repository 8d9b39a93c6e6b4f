/* balance.c -- see balance.h.
 *
 * The scale is kept as an integer step (2^(step/2)), so that the budgets
 * are exact functions of the step and a decision that changes nothing
 * writes the same numbers again.
 */
#include <math.h>
#include <string.h>

#include "balance.h"

void balance_init(struct balance *b, int on, long deposit, long emit, int spp)
{
    memset(b, 0, sizeof *b);
    b->on = on;
    b->deposit = deposit;
    b->emit = emit;
    b->spp_base = b->spp = spp;
}

int balance_spp(const struct balance *b)
{
    return b->spp;
}

int balance_spp_max(const struct balance *b)
{
    long m = (long)b->spp_base * BALANCE_SPP_FACTOR;
    return m > 65536 ? 65536 : (int)m;
}

int balance_due(const struct balance *b, int iterations)
{
    return b->on && iterations >= BALANCE_FIRST && (iterations & (iterations - 1)) == 0;
}

double balance_scale(const struct balance *b)
{
    return pow(2.0, 0.5 * (double)b->step);
}

/* The budget n scaled, rounded, at least 1 (and within a long). */
static long scaled(long n, const struct balance *b)
{
    double v = floor((double)n * balance_scale(b) + 0.5);
    return v < 1 ? 1 : v > 2e9 ? 2000000000L : (long)v;
}

long balance_deposit(const struct balance *b)
{
    return scaled(b->deposit, b);
}

long balance_emit(const struct balance *b)
{
    return scaled(b->emit, b);
}

/* The step whose scale is nearest (in log) to s, not yet within the
 * floors (clamped to +-64 so that it is an int). */
static double step_raw(double s)
{
    double k = floor(2.0 * log(s) / log(2.0) + 0.5);
    return k < -64 ? -64 : k > 64 ? 64 : k;
}

static int step_of(double s)
{
    double k = step_raw(s);
    return k < BALANCE_STEP_MIN ? BALANCE_STEP_MIN : k > BALANCE_STEP_MAX ? BALANCE_STEP_MAX : (int)k;
}

/* The pair for q, the scale per eye sample wanted (photon rays per PT
 * ray go as scale / spp): spp as it is while q spp is a scale within the
 * floors, else halved or doubled until it is or spp meets its own. */
static void choose(struct balance *b, double q)
{
    int spp = b->spp, top = balance_spp_max(b);
    while (step_raw(q * spp) > BALANCE_STEP_MAX && spp > BALANCE_SPP_MIN)
        spp /= 2;
    while (step_raw(q * spp) < BALANCE_STEP_MIN && spp * 2 <= top)
        spp *= 2;
    b->spp = spp;
    b->step = step_of(q * spp);
}

void balance_decide(struct balance *b, const struct balance_evidence *ev)
{
    double d_pt = ev->rays_pt - b->last_pt, d_ph = ev->rays_ph - b->last_ph;
    double shot = ev->v_shot < ev->v_ph ? ev->v_shot : ev->v_ph;
    /* the photon part's hitpoint noise falls with the passes, which at
     * one spp the PT rays count: it sides with the PT part (balance.h) */
    double a = (ev->v_pt + (ev->v_ph - shot)) * ev->rays_pt, c = shot * ev->rays_ph;
    struct balance_decision *d;
    /* Without both parts' evidence (a part with no variance or no rays)
     * there is nothing to trade: keep the scale. */
    if (a > 0 && c > 0 && d_pt > 0 && d_ph > 0 && isfinite(a) && isfinite(c)) {
        double want = sqrt(c / a);  /* photon rays per PT ray that minimise V */
        double now = d_ph / d_pt;   /* what the current pair has been spending */
        choose(b, balance_scale(b) * want / now / b->spp);
    }
    b->last_pt = ev->rays_pt;
    b->last_ph = ev->rays_ph;
    if (b->ndec < BALANCE_MAX_DECISIONS) {
        d = &b->dec[b->ndec++];
        d->iteration = ev->iterations;
        d->step = b->step;
        d->spp = b->spp;
        d->v_pt = ev->v_pt;
        d->v_ph = ev->v_ph;
        d->v_shot = shot;
        d->rays_pt = ev->rays_pt;
        d->rays_ph = ev->rays_ph;
    }
}

void balance_write_decisions(const struct balance *b, FILE *f)
{
    int i;
    for (i = 0; i < b->ndec; i++) {
        const struct balance_decision *d = &b->dec[i];
        double v = d->v_pt + d->v_ph;
        fprintf(f, "%s%d:%.4g:%.3f:%d:%.3f", i ? " " : "", d->iteration,
                pow(2.0, 0.5 * (double)d->step), v > 0 ? d->v_pt / v : 0, d->spp,
                d->v_ph > 0 ? d->v_shot / d->v_ph : 0);
    }
}
