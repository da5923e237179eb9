/* sampler.c — per-pixel sample patterns and the random number generator.
 *
 * The stratified sampler jitters the pixel position in n x n strata (n = sqrt(spp) when spp is a
 * square, else spp x spp "rooks" strata, one per row and column) and stratifies time and the light
 * sample in spp strata each, shuffled against the pixel strata so that no dimension is
 * correlated with another. Each pixel draws from its own SplitMix64 stream seeded by (seed, pixel), so
 * the image is the same whatever the number of threads.
 *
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
    r->state = splitmix64(seed ^ splitmix64(stream + 0x632be59bd9b4e019ULL));
    r->inc = 0;
}

/* SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number generators", OOPSLA
 * 2014): a Weyl sequence through a 64-bit finaliser; each call yields two 32-bit draws. */
uint64_t rt_rng_u64(rt_rng *r)
{
    r->state += 0x9e3779b97f4a7c15ULL;
    uint64_t z = r->state;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

uint32_t rt_rng_u32(rt_rng *r) { return (uint32_t)(rt_rng_u64(r) >> 32); }

/* Random permutation of 0..n-1 (Fisher-Yates). Each index is drawn by multiply-shift from one
 * 32-bit half of a 64-bit output; the bias, below n / 2^32, is far under sampling noise. */
static void shuffle(int *a, int n, rt_rng *r)
{
    for (int i = 0; i < n; i++) a[i] = i;
    uint64_t bits = 0;
    for (int i = n - 1, half = 0; i > 0; i--, half ^= 1) {
        if (!half) bits = rt_rng_u64(r);
        uint32_t u = half ? (uint32_t)bits : (uint32_t)(bits >> 32);
        int j = (int)(((uint64_t)u * (uint64_t)(i + 1)) >> 32);
        int t = a[i];
        a[i] = a[j];
        a[j] = t;
    }
}

/* Two uniforms in [0, 1) from one 64-bit draw (32 bits of resolution each). */
static inline void two_01(rt_rng *r, double *a, double *b)
{
    uint64_t v = rt_rng_u64(r);
    *a = (double)(uint32_t)(v >> 32) * (1.0 / 4294967296.0);
    *b = (double)(uint32_t)v * (1.0 / 4294967296.0);
}

void rt_pixel_samples(render_sampler kind, int n, rt_rng *rng, rt_sample *out, int *scratch)
{
    (void)kind;
    int side = (int)floor(sqrt((double)n) + 0.5);
    int square = side * side == n;
    int *perm_a = scratch, *perm_b = scratch + n;
    /* pixel position */
    if (square) {
        double inv = 1.0 / side;
        for (int k = 0; k < n; k++) {
            double a, b;
            two_01(rng, &a, &b);
            out[k].px = ((k % side) + a) * inv;
            out[k].py = ((k / side) + b) * inv;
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
    double invn = 1.0 / n;
    for (int k = 0; k < n; k++) out[k].t = (perm_a[k] + rt_rng_01(rng)) * invn;
    /* light: 2D strata like the pixel's, shuffled against both */
    shuffle(perm_a, n, rng);
    if (square) {
        double inv = 1.0 / side;
        for (int k = 0; k < n; k++) {
            int p = perm_a[k];
            double a, b;
            two_01(rng, &a, &b);
            out[k].lu = ((p % side) + a) * inv;
            out[k].lv = ((p / side) + b) * inv;
        }
    } else {
        shuffle(perm_b, n, rng);
        for (int k = 0; k < n; k++) {
            out[k].lu = (perm_a[k] + rt_rng_01(rng)) / n;
            out[k].lv = (perm_b[k] + rt_rng_01(rng)) / n;
        }
    }
}
