/* rng.c — the study's counter-based random numbers and the text of a number.
 *
 * Job j's k-th draw is a pure function of (seed, j, k): no generator state is shared between
 * jobs, threads or ranks, so any job can be recomputed alone and in any order. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "study.h"

/* SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators", OOPSLA
 * 2014): the golden-ratio increment and the Stafford variant-13 finaliser. */
uint64_t st_splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

double st_uniform01(uint64_t seed, uint64_t job, uint64_t k)
{
    uint64_t state = st_splitmix64(st_splitmix64(seed) ^ job);
    uint64_t x = st_splitmix64(state + k * 0x9E3779B97F4A7C15ull);
    return (double)(x >> 11) * 0x1.0p-53;
}

/* The shortest of %.15g, %.16g, %.17g that reads back to v (17 digits always do; 15 give the
 * short form of short decimals such as 0.25).
 *
 * Faster, same text: unless v is a power of two (or 0, inf, NaN), if 16 digits do not read back
 * then 15 cannot either, so most random values cost two conversions and one read instead of
 * three and two. The 16-digit text is the 16-digit decimal nearest v, so no farther from v than
 * the 15-digit one; the decimals that read back to v form an interval centred on v except at a
 * power of two, where the gap below is half the gap above. */
void st_format_double(double v, char *buf, size_t cap)
{
    int e;
    double m = frexp(v, &e);
    if (isfinite(v) && v != 0 && fabs(m) != 0.5 && cap >= 32) {
        snprintf(buf, cap, "%.16g", v);
        if (strtod(buf, NULL) != v) {
            snprintf(buf, cap, "%.17g", v);
            return;
        }
        char b15[32];
        snprintf(b15, sizeof b15, "%.15g", v);
        if (strtod(b15, NULL) == v) memcpy(buf, b15, strlen(b15) + 1);
        return;
    }
    for (int p = 15; p < 17; p++) {
        snprintf(buf, cap, "%.*g", p, v);
        if (strtod(buf, NULL) == v) return;
    }
    snprintf(buf, cap, "%.17g", v);
}

