/* balance.h -- --balance auto: the eye samples per pixel and the photon
 * budget of the next iterations, chosen from the estimated variance of
 * each part of the image and the rays each part costs.
 *
 * Not the paper: it fixes 2 eye samples per pixel and 50,000 stored /
 * 400,000 emitted photons per iteration and names automatic balancing as
 * future work [paper §5].  The model: the image's variance is the PT
 * part's plus the photon part's (bars.h keeps them apart).  The photon
 * part's is itself two: the photons' own noise V_shot, which more photons
 * per pass reduce, and the noise of the hitpoints it gathers at (where
 * in the pixel, which lobe of a glass surface, the eye path's weight),
 * which only more passes reduce, and at a fixed spp the passes go as the
 * PT rays (bars_photon_shot).  So V = a / R_pt + b / R_ph with
 * a = (V_pt + V_ph - V_shot) R_pt and b = V_shot R_ph read off the
 * render so far (bars_parts gives each level right on its own, the PT
 * part's from the replicates, which see what the sequence's
 * stratification leaves).  For a fixed total of rays V is least when
 * R_ph / R_pt = sqrt(b / a): a caustic seen through glass, whose noise
 * is mostly the lobe its hitpoint took, gets no more photons for it.  At
 * iterations 8, 16, 32, ... (a power of two each, so a decision rests on
 * twice the evidence of the one before), the pair (spp, photon scale) is
 * chosen so that the next iterations spend photon rays and PT rays in
 * that ratio, from the rays the iterations since the last decision
 * counted per part: photon rays per PT ray go as scale / spp.  The scale
 * does the work while it stays within its floors; where the ratio needs
 * a scale beyond one, spp moves instead, in factors of 2: halved (towards
 * BALANCE_SPP_MIN) when more photons per PT ray are wanted than the
 * largest scale gives, doubled (up to balance_spp_max) when fewer are
 * wanted than the smallest scale gives.  A scene whose caustics are
 * nearly noiseless thus spends its rays on eye samples, and one whose
 * PT part is nearly noiseless on photons, beyond the 32-fold range of the
 * scale alone.
 *
 * Cost is counted rays, never seconds: every input is an exact count or
 * an error-bar sum that is the same for any thread count, so the
 * decisions, and with them the image, are bit-identical for any --threads
 * and on every platform that renders the same image.
 *
 * What a changing spp asks of the rest: the PT pass walks each replicate's
 * (0,2)-sequence on from the samples it has taken (pt.h, pt_pass.seq),
 * the image divides by the samples taken, not iterations times --spp,
 * and the error bars weight each iteration by its samples (bars.h).  With
 * spp at --spp throughout every one of them is the fixed balance's.
 * Floors: PT keeps at least BALANCE_SPP_MIN sample per pixel in every
 * iteration, and the photon budget stays within BALANCE_SCALE_MIN and
 * BALANCE_SCALE_MAX times the fixed one (--photons-deposit and
 * --photons-emit), in steps of sqrt(2), so neither part is starved.
 *
 * The whole state is one small plain struct (no pointers), for a resumed
 * render to save and restore.  Owns nothing; not thread-safe (the driver
 * calls it between iterations).
 */
#ifndef MCPM_BALANCE_H
#define MCPM_BALANCE_H

#include <stdint.h>
#include <stdio.h>

#define BALANCE_FIRST 8        /* the first decision, after this many iterations */
#define BALANCE_STEP_MIN (-4)  /* scale 2^(step/2): 1/4 ... */
#define BALANCE_STEP_MAX 6     /* ... 8 */
#define BALANCE_SCALE_MIN 0.25
#define BALANCE_SCALE_MAX 8.0
#define BALANCE_MAX_DECISIONS 40
#define BALANCE_SPP_MIN 1
#define BALANCE_SPP_FACTOR 16  /* spp at most 16 times --spp (and 65536, --spp's own cap) */

/* What one decision read and chose. */
struct balance_decision {
    int iteration;           /* iterations done when it was taken */
    int step;                /* the scale chosen, 2^(step/2) */
    int spp;                 /* the eye samples per pixel chosen */
    double v_pt, v_ph;       /* the parts' variance summed over pixels and channels */
    double v_shot;           /* the photon noise in v_ph (at most v_ph) */
    double rays_pt, rays_ph; /* the rays spent on each part so far */
};

struct balance {
    int on;
    long deposit, emit;      /* the fixed budget, scale 1 */
    int spp_base;            /* --spp */
    int step;                /* the current scale, 2^(step/2) */
    int spp;                 /* the current eye samples per pixel */
    double last_pt, last_ph; /* the rays of each part at the last decision */
    int ndec;
    struct balance_decision dec[BALANCE_MAX_DECISIONS];
};

/* What a decision needs from the render. */
struct balance_evidence {
    int iterations;          /* done */
    double v_pt, v_ph;       /* bars_parts */
    double rays_pt, rays_ph; /* totals so far: PT rays, photon-pass rays */
    double v_shot;           /* bars_parts: the photon noise in v_ph */
};

void balance_init(struct balance *b, int on, long deposit, long emit, int spp);

/* Is a decision due after `iterations` iterations? */
int balance_due(const struct balance *b, int iterations);

/* Decide spp and the scale for the iterations to come (call when
 * balance_due). */
void balance_decide(struct balance *b, const struct balance_evidence *ev);

/* The photon budget of the next pass at the current scale (at least 1). */
long balance_deposit(const struct balance *b);
long balance_emit(const struct balance *b);
double balance_scale(const struct balance *b);
/* The eye samples per pixel of the next pass, and their cap. */
int balance_spp(const struct balance *b);
int balance_spp_max(const struct balance *b);

/* The decisions as `ITERATION:SCALE:PT_SHARE:SPP:SHOT`, space separated
 * (stats): PT_SHARE is the PT part's share of the variance the decision
 * read, SPP the eye samples per pixel it chose, SHOT the photon noise's
 * share of the photon part's variance. */
void balance_write_decisions(const struct balance *b, FILE *f);

#endif
