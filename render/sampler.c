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

#include <pthread.h>

#include "rng.h"
#include "rt.h"

#define RENDER_PIN_(c, n, name) _Static_assert((c) == (n), #c " is numbered " #n " (include/breakshot/breakshot.h)");
RENDER_SAMPLERS(RENDER_PIN_)

void rt_rng_seed(rt_rng *r, uint64_t seed, uint64_t stream)
{
    r->state = splitmix64_hash(seed ^ splitmix64_hash(stream + 0x632be59bd9b4e019ULL));
    r->inc = 0;
}

/* SplitMix64 (common/rng.h); each call yields two 32-bit draws. */
uint64_t rt_rng_u64(rt_rng *r) { return splitmix64_next(&r->state); }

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

/* ---- Owen-scrambled Sobol -------------------------------------------------------------------- */

static uint32_t reverse_bits(uint32_t x)
{
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
    return (x >> 16) | (x << 16);
}

/* Burley 2020, listing 4: a hash that permutes only towards higher bits (Laine-Karras style);
 * applied to the bit-reversed value it is a nested uniform (Owen) scramble. */
static uint32_t laine_karras(uint32_t x, uint32_t seed)
{
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

static uint32_t owen_scramble(uint32_t x, uint32_t seed)
{
    return reverse_bits(laine_karras(reverse_bits(x), seed));
}

static uint32_t hash32(uint32_t x)
{
    /* a 32-bit integer finaliser (the "lowbias32" constants of C. Wellons' hash prospector) */
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

/* sobol_t[d][b][v]: the XOR of the direction numbers of dimension d selected by the bits of byte
 * value v in byte position b of the index — a Sobol point is then four table look-ups. */
static uint32_t sobol_t[3][4][256];

/* Direction numbers of Sobol dimensions 0..2 (32 bits each), built once. */
static uint32_t sobol_v[3][32];

static void sampler_tables(void)
{
    for (int i = 0; i < 32; i++) sobol_v[0][i] = 1u << (31 - i); /* van der Corput */
    /* dimensions 1 and 2 from (s, a, m) = (1, 0, {1}) and (2, 1, {1, 3}) */
    static const int S[2] = {1, 2}, A[2] = {0, 1};
    static const uint32_t M[2][2] = {{1, 0}, {1, 3}};
    for (int d = 0; d < 2; d++) {
        uint32_t *v = sobol_v[d + 1];
        int sd = S[d];
        for (int i = 0; i < sd; i++) v[i] = M[d][i] << (31 - i);
        for (int i = sd; i < 32; i++) {
            uint32_t x = v[i - sd] ^ (v[i - sd] >> sd);
            for (int k = 1; k < sd; k++)
                if ((A[d] >> (sd - 1 - k)) & 1) x ^= v[i - k];
            v[i] = x;
        }
    }
    for (int d = 0; d < 3; d++)
        for (int b = 0; b < 4; b++)
            for (int v = 0; v < 256; v++) {
                uint32_t x = 0;
                for (int i = 0; i < 8; i++)
                    if (v & (1 << i)) x ^= sobol_v[d][8 * b + i];
                sobol_t[d][b][v] = x;
            }
}

/* Once per process, whatever the number of threads that render at once (pthread_once makes the
 * tables visible to every thread that returns from it). */
void rt_sampler_init(void)
{
    static pthread_once_t once = PTHREAD_ONCE_INIT;
    pthread_once(&once, sampler_tables);
}

static uint32_t sobol(uint32_t index, int dim)
{
    return sobol_t[dim][0][index & 255u] ^ sobol_t[dim][1][(index >> 8) & 255u] ^
           sobol_t[dim][2][(index >> 16) & 255u] ^ sobol_t[dim][3][index >> 24];
}

static double u32_01(uint32_t x) { return (double)x * (1.0 / 4294967296.0); }

static void sobol_samples(int n, rt_rng *rng, rt_sample *out)
{
    uint64_t seeds = rt_rng_u64(rng), seeds2 = rt_rng_u64(rng);
    uint32_t shuf_a = (uint32_t)seeds, shuf_b = (uint32_t)(seeds >> 32);
    uint32_t sx = (uint32_t)seeds2, sy = hash32(sx ^ 0x9e3779b9u), st = hash32(sy ^ 0x85ebca6bu);
    uint32_t su = (uint32_t)(seeds2 >> 32), sv = hash32(su ^ 0xc2b2ae35u);
    for (int k = 0; k < n; k++) {
        uint32_t ia = owen_scramble((uint32_t)k, shuf_a); /* shuffled order: any prefix is a good set */
        out[k].px = u32_01(owen_scramble(sobol(ia, 0), sx));
        out[k].py = u32_01(owen_scramble(sobol(ia, 1), sy));
        out[k].t = u32_01(owen_scramble(sobol(ia, 2), st));
        uint32_t ib = owen_scramble((uint32_t)k, shuf_b);
        out[k].lu = u32_01(owen_scramble(sobol(ib, 0), su));
        out[k].lv = u32_01(owen_scramble(sobol(ib, 1), sv));
    }
}

/* ---- joint stratification of position and time -------------------------------------------- */

/* For n = side^2 samples: the pixel in side x side jittered strata (cell (i, j)), time in n fine
 * strata, and the coarse time stratum of cell (i, j) given by a random Latin square
 * L(i, j) = sym[(col[i] + row[j]) mod side] — every coarse time stratum once in each column and
 * once in each row of cells. So (x, y), (x, t) and (y, t) are each stratified side x side, and t
 * alone in n strata: an orthogonal array of strength 2 over (x, y, t) with jitter inside (as in
 * Jarosz et al., "Orthogonal Array Sampling for Monte Carlo Rendering", EGSR 2019). Within a
 * coarse stratum the fine one is the cell's row, shuffled. Motion blur lives in the (x, t) and
 * (y, t) projections, which plain stratification leaves unstratified. */
static void joint_samples(int n, int side, rt_rng *rng, rt_sample *out, int *scratch)
{
    int *col = scratch, *row = scratch + side, *sym = scratch + 2 * side, *fine = scratch + 3 * side;
    shuffle(col, side, rng);
    shuffle(row, side, rng);
    shuffle(sym, side, rng);
    shuffle(fine, side, rng);
    double inv = 1.0 / side, invn = 1.0 / n;
    for (int k = 0; k < n; k++) {
        int i = k % side, j = k / side;
        double a, b;
        two_01(rng, &a, &b);
        out[k].px = (i + a) * inv;
        out[k].py = (j + b) * inv;
        int coarse = sym[(col[i] + row[j]) % side];
        out[k].t = (coarse * side + fine[j] + rt_rng_01(rng)) * invn;
    }
    /* the light sample: its own side x side strata, shuffled against the rest */
    int *perm = scratch + 4 * side;
    shuffle(perm, n, rng);
    for (int k = 0; k < n; k++) {
        int p = perm[k];
        double a, b;
        two_01(rng, &a, &b);
        out[k].lu = ((p % side) + a) * inv;
        out[k].lv = ((p / side) + b) * inv;
    }
}

void rt_pixel_samples(bs_sampler kind, int n, rt_rng *rng, rt_sample *out, int *scratch)
{
    if (kind == BS_SAMPLER_SOBOL) {
        sobol_samples(n, rng, out);
        return;
    }
    if (kind == BS_SAMPLER_JOINT) {
        int side = (int)floor(sqrt((double)n) + 0.5);
        if (side * side == n) {
            joint_samples(n, side, rng, out, scratch);
            return;
        }
        /* not a square: the stratified sampler's rooks pattern, already a Latin hypercube */
    }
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
