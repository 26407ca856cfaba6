/* rng.h — a small random number generator for the examples. */
#ifndef CT_EXAMPLES_RNG_H
#define CT_EXAMPLES_RNG_H

#include <stdint.h>

/* A small per-sample random generator (PCG32), seeded from the pixel and the sample index so
 * that the picture does not depend on how tiles are spread over threads. */
typedef struct { uint64_t state; } rng;
static inline uint32_t rng_next(rng *r) {
    uint64_t old = r->state;
    r->state = old * 6364136223846793005ULL + 1442695040888963407ULL;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
}
static inline float rng_float(rng *r) { return (float)(rng_next(r) >> 8) * (1.0f / 16777216.0f); }
static inline rng rng_seed(uint32_t pixel, uint32_t sample) {
    rng r = {((uint64_t)pixel << 32) ^ (uint64_t)sample * 0x9E3779B97F4A7C15ULL};
    rng_next(&r);
    rng_next(&r);
    return r;
}

#endif
