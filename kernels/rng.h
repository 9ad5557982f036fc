/* rng.h: counter-based random numbers for the synthetic renderer.  A value
 * depends only on (seed, pixel, image, channel), never on tiling or on the
 * device, so a capture is the same however it is cut into bands. */
#ifndef SV_RNG_H
#define SV_RNG_H

#include "sv_port.h"

SV_FN uint sv_hash32(uint x)
{
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

/* Uniform in (0, 1]. */
SV_FN float sv_uniform(uint h) { return ((float)(h >> 8) + 1.0f) * (1.0f / 16777216.0f); }

/* Standard normal from two hashes (Box-Muller). */
SV_FN float sv_gauss(uint seed, uint pixel, uint stream)
{
    uint h1 = sv_hash32(seed ^ sv_hash32(pixel ^ sv_hash32(stream * 2u + 0x9e3779b9u)));
    uint h2 = sv_hash32(h1 ^ 0x85ebca6bu);
    float u1 = sv_uniform(h1), u2 = sv_uniform(h2);
    return sqrt(-2.0f * log(u1)) * cos(2.0f * SV_PI * u2);
}

#endif
