/* hash.h: FNV-1a, 64 bit: the keys of the kernel-binary cache and of
 * resumable runs (identity, not security). */
#ifndef SV_HASH_H
#define SV_HASH_H

#include <stddef.h>
#include <stdint.h>

#define SV_FNV_SEED 1469598103934665603ull

static inline uint64_t sv_fnv1a(uint64_t h, const void *data, size_t n)
{
    const unsigned char *s = data;
    for (size_t i = 0; i < n; i++) {
        h ^= s[i];
        h *= 1099511628211ull;
    }
    return h;
}

#endif
