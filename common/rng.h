/* rng.h — SplitMix64, the one small random stream of the project (Steele, Lea & Flood, "Fast
 * splittable pseudorandom number generators", OOPSLA 2014): a Weyl sequence of step
 * 0x9e3779b97f4a7c15 through a 64-bit finaliser. Portable and exact: the same numbers on every
 * machine. Used by the rack jitter (common/table.c), the renderer's per-pixel streams and sensor noise, the
 * study's draws and the benchmarks.
 */
#ifndef BREAKSHOT_RNG_H
#define BREAKSHOT_RNG_H

#include <stdint.h>

/* The Weyl step, 2^64 / golden ratio, odd. */
#define SPLITMIX64_GAMMA 0x9e3779b97f4a7c15ULL

/* Advance the state and return the next 64-bit output. */
static inline uint64_t splitmix64_next(uint64_t *state)
{
    uint64_t z = (*state += SPLITMIX64_GAMMA);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* The output for state x (a stateless hash: splitmix64_next of a copy of x). */
static inline uint64_t splitmix64_hash(uint64_t x) { return splitmix64_next(&x); }

#endif
