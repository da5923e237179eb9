/* sampler.c — per-pixel sample patterns and the random number generator.
 *
 * The stratified sampler jitters the pixel position in n x n strata (n = sqrt(spp) when spp is a
 * square, else spp x spp "rooks" strata, one per row and column) and stratifies time and the light
 * sample in spp strata each, shuffled against the pixel strata so that no dimension is
 * correlated with another. Each pixel draws from its own PCG32 stream seeded by (seed, pixel), so
 * the image is the same whatever the number of threads.
 *
 * PCG32: M. E. O'Neill, "PCG: A family of simple fast space-efficient statistically good
 * algorithms for random number generation", 2014 (XSH-RR output, 64-bit LCG state).
 */
#include <math.h>

#include "rt.h"

static uint64_t splitmix64(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

void rt_rng_seed(rt_rng *r, uint64_t seed, uint64_t stream)
{
    r->state = 0;
    r->inc = (splitmix64(stream ^ 0x5851f42d4c957f2dULL) << 1) | 1u;
    rt_rng_u32(r);
    r->state += splitmix64(seed ^ splitmix64(stream));
    rt_rng_u32(r);
}

uint32_t rt_rng_u32(rt_rng *r)
{
    uint64_t old = r->state;
    r->state = old * 6364136223846793005ULL + r->inc;
    uint32_t xorshifted = (uint32_t)(((old >> 18) ^ old) >> 27);
    uint32_t rot = (uint32_t)(old >> 59);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31u));
}

/* Uniform integer in [0, n) without modulo bias (Lemire's method). */
static uint32_t rng_below(rt_rng *r, uint32_t n)
{
    uint64_t m = (uint64_t)rt_rng_u32(r) * n;
    uint32_t l = (uint32_t)m;
    if (l < n) {
        uint32_t t = (uint32_t)(-n) % n;
        while (l < t) {
            m = (uint64_t)rt_rng_u32(r) * n;
            l = (uint32_t)m;
        }
    }
    return (uint32_t)(m >> 32);
}

static void shuffle(int *a, int n, rt_rng *r)
{
    for (int i = 0; i < n; i++) a[i] = i;
    for (int i = n - 1; i > 0; i--) {
        int j = (int)rng_below(r, (uint32_t)(i + 1));
        int t = a[i];
        a[i] = a[j];
        a[j] = t;
    }
}

void rt_pixel_samples(render_sampler kind, int n, rt_rng *rng, rt_sample *out, int *scratch)
{
    (void)kind;
    int side = (int)floor(sqrt((double)n) + 0.5);
    int square = side * side == n;
    int *perm_a = scratch, *perm_b = scratch + n;
    /* pixel position */
    if (square) {
        for (int k = 0; k < n; k++) {
            out[k].px = ((k % side) + rt_rng_01(rng)) / side;
            out[k].py = ((k / side) + rt_rng_01(rng)) / side;
        }
    } else {
        shuffle(perm_a, n, rng);
        for (int k = 0; k < n; k++) {
            out[k].px = (k + rt_rng_01(rng)) / n;
            out[k].py = (perm_a[k] + rt_rng_01(rng)) / n;
        }
    }
    /* time: n strata, shuffled against the pixel strata */
    shuffle(perm_a, n, rng);
    for (int k = 0; k < n; k++) out[k].t = (perm_a[k] + rt_rng_01(rng)) / n;
    /* light: 2D strata like the pixel's, shuffled against both */
    shuffle(perm_a, n, rng);
    if (square) {
        for (int k = 0; k < n; k++) {
            int p = perm_a[k];
            out[k].lu = ((p % side) + rt_rng_01(rng)) / side;
            out[k].lv = ((p / side) + rt_rng_01(rng)) / side;
        }
    } else {
        shuffle(perm_b, n, rng);
        for (int k = 0; k < n; k++) {
            out[k].lu = (perm_a[k] + rt_rng_01(rng)) / n;
            out[k].lv = (perm_b[k] + rt_rng_01(rng)) / n;
        }
    }
}
