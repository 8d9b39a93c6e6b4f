/* rng.h -- counter-based random numbers.
 *
 * What it does: every random number in mcpm is a pure function of a key
 * built from (seed, iteration, pixel, sample) or (seed, iteration, photon)
 * and a running dimension counter.  No generator state is carried between
 * pixels or photons, so an image does not depend on how tiles or photon
 * batches are spread over threads [docs/design.md, "Determinism"; Salmon
 * et al. 2011, "Parallel random numbers: as easy as 1, 2, 3" for the idea; the
 * mixer is SplitMix64's finaliser, Steele et al. 2014].
 *
 * Usage: struct rng r = rng_make(seed, stream, a, b); u = rng_uniform(&r);
 * `stream` names the consumer (RNG_STREAM_EYE, RNG_STREAM_PHOTON, ...), so
 * eye paths and photons never share numbers.  `rng_uniform` returns a real
 * in [0, 1), never 1.
 *
 * Thread-safety: a struct rng is a value owned by one thread.
 */
#ifndef MCPM_RNG_H
#define MCPM_RNG_H

#include "port.h"

enum rng_stream {
    RNG_STREAM_EYE = 1,     /* a = iteration, b = pixel*spp + sample */
    RNG_STREAM_PHOTON = 2,  /* a = iteration, b = photon index */
    RNG_STREAM_TEST = 3,    /* unit tests and tools */
    RNG_STREAM_BENCH = 4,
    RNG_STREAM_HITPOINT = 5, /* a = iteration, b = pixel: which sample records it */
    RNG_STREAM_RADIUS = 6,   /* a = pixel, b = sample: R_0's own samples (pt.c) */
    RNG_STREAM_SPLIT = 7     /* seed = an eye sample's key, a = its counter: the other
                                lobe of a Fresnel split (pt.c) */
};

struct rng {
    uint64_t key;
    uint64_t dim;
};

MCPM_INLINE uint64_t rng_mix64(uint64_t z)
{
    z += UINT64_C(0x9E3779B97F4A7C15);
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

MCPM_INLINE struct rng rng_make(uint64_t seed, uint64_t stream, uint64_t a, uint64_t b)
{
    struct rng r;
    uint64_t k = rng_mix64(seed);
    k = rng_mix64(k ^ stream);
    k = rng_mix64(k ^ a);
    k = rng_mix64(k ^ b);
    r.key = k;
    r.dim = 0;
    return r;
}

/* The next 64 random bits of this key (dimension counter advances). */
MCPM_INLINE uint64_t rng_bits(struct rng *r)
{
    r->dim++;
    return rng_mix64(r->key ^ rng_mix64(r->dim));
}

/* Uniform in [0,1): 24 (float) or 53 (double) random mantissa bits. */
MCPM_INLINE real rng_uniform(struct rng *r)
{
#ifdef MCPM_REAL_DOUBLE
    return (real)(rng_bits(r) >> 11) * (1.0 / 9007199254740992.0);
#else
    return (real)(uint32_t)(rng_bits(r) >> 40) * R(5.9604644775390625e-08);
#endif
}

/* rng_uniform, and in *full the same draw to 53 bits (in the float build
 * its first 24 bits are the real's, so *full - u < 2^-24): for a sampler
 * that must resolve more than 2^-24 of its range in one place (aim.c, a
 * target that is a tiny part of its cone, at the cone's axis). */
MCPM_INLINE real rng_uniform_full(struct rng *r, double *full)
{
    uint64_t b = rng_bits(r);
    *full = (double)(b >> 11) * (1.0 / 9007199254740992.0);
#ifdef MCPM_REAL_DOUBLE
    return (real)*full;
#else
    return (real)(uint32_t)(b >> 40) * R(5.9604644775390625e-08);
#endif
}

/* Uniform double in [0,1) regardless of `real`. */
MCPM_INLINE double rng_uniform_d(struct rng *r)
{
    return (double)(rng_bits(r) >> 11) * (1.0 / 9007199254740992.0);
}

#endif
