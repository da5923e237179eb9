/* sensor.c — shot noise, read noise, saturation, tone curve and quantisation (sensor.h).
 *
 * Random numbers: SplitMix64 (Steele, Lea & Flood, OOPSLA 2014) seeded by a hash of (seed, frame
 * key, pixel, channel): a counter-based stream per value, the same whatever the thread schedule.
 *
 * Poisson variates: for λ < 10 by inversion (the cumulative probabilities summed from
 * P(0) = e^-λ, P(k) = P(k-1) λ / k); for λ >= 10 by transformed rejection with squeeze, "PTRS"
 * (W. Hörmann, "The transformed rejection method for generating Poisson random variables",
 * Insurance: Mathematics and Economics 12, 1993, 39–45), whose constants are those of the paper.
 * log k! in its acceptance test is the Stirling series (Abramowitz & Stegun 6.1.41), exact to
 * double precision for k >= 10. Normal variates by Box–Muller.
 *
 * Tone curves: "srgb" is the identity clipped to [0, 1]; "aces" is K. Narkowicz's fit of the ACES
 * reference rendering and sRGB output transforms ("ACES Filmic Tone Mapping Curve", 2016):
 * f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14) on x = 0.6 v (his exposure of 0.6 for
 * scene-referred input), a shoulder that rolls highlights off instead of clipping them. Both are
 * then encoded with the exact sRGB curve (IEC 61966-2-1).
 */
#include "sensor.h"
#include "sensor_tone.h"

#include <math.h>

#include "image_io.h"
#include "rng.h"
#include "vec.h"

/* common/rng.h's SplitMix64 hash */
static uint64_t mix64(uint64_t x) { return splitmix64_hash(x); }

typedef struct {
    uint64_t s;
} stream;

/* uniform in (0, 1): 53 bits, never 0 */
static double next01(stream *r)
{
    uint64_t z = splitmix64_next(&r->s);
    return ((double)(z >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

/* log k! (Stirling series in x = k + 1 for k >= 10, a table below) */
static double log_factorial(double k)
{
    static const double small[10] = {0.0,
                                     0.0,
                                     0.69314718055994531,
                                     1.79175946922805500,
                                     3.17805383034794562,
                                     4.78749174278204599,
                                     6.57925121201010100,
                                     8.52516136106541430,
                                     10.60460290274525023,
                                     12.80182748008146961};
    if (k < 10.0) return small[(int)k];
    double x = k + 1.0, x2 = x * x;
    return (x - 0.5) * log(x) - x + 0.91893853320467274 + 1.0 / (12.0 * x) - 1.0 / (360.0 * x * x2) +
           1.0 / (1260.0 * x * x2 * x2);
}

static double poisson_stream(double lambda, stream *r)
{
    if (!(lambda > 0.0)) return 0.0;
    if (lambda < 10.0) {
        double u = next01(r), p = exp(-lambda), F = p;
        double k = 0.0;
        while (u > F && k < 1000.0) {
            k += 1.0;
            p *= lambda / k;
            F += p;
        }
        return k;
    }
    const double slam = sqrt(lambda), loglam = log(lambda);
    const double b = 0.931 + 2.53 * slam, a = -0.059 + 0.02483 * b;
    const double inv_alpha = 1.1239 + 1.1328 / (b - 3.4), vr = 0.9277 - 3.6224 / (b - 2.0);
    for (;;) {
        double U = next01(r) - 0.5, V = next01(r);
        double us = 0.5 - fabs(U);
        double k = floor((2.0 * a / us + b) * U + lambda + 0.43);
        if (us >= 0.07 && V <= vr) return k;
        if (k < 0.0 || (us < 0.013 && V > us)) continue;
        if (log(V) + log(inv_alpha) - log(a / (us * us) + b) <= -lambda + k * loglam - log_factorial(k)) return k;
    }
}

double sensor_poisson(double lambda, uint64_t key)
{
    stream r = {mix64(key)};
    return poisson_stream(lambda, &r);
}

static double normal_stream(stream *r)
{
    double u1 = next01(r), u2 = next01(r);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * PI * u2);
}

double sensor_normal(uint64_t key)
{
    stream r = {mix64(key ^ 0x5bd1e995ULL)};
    return normal_stream(&r);
}

double sensor_tone(scene_tone tone, double v) { return sensor_tone_curve(tone, v); }

/* as common/image_io.cpp encodes 8-bit files, so that the sensor's "srgb" without noise and the
 * plain path give the same bytes */
static uint8_t code8(float lin)
{
    if (!(lin > 0.0f)) return 0;
    if (lin >= 1.0f) return 255;
    return (uint8_t)lroundf(image_io_linear_to_srgb(lin) * 255.0f);
}

void sensor_plain8(const float *rgb, int w, int h, uint8_t *out8)
{
    size_t n = (size_t)w * (size_t)h * 3;
    for (size_t i = 0; i < n; i++) {
        float v = rgb[i];
        out8[i] = code8(v);
    }
}

void sensor_develop(const scene_sensor *z, const float *rgb, int w, int h, uint64_t frame_key, uint8_t *out8,
                    float *linear)
{
    size_t n = (size_t)w * (size_t)h * 3;
    const double scale = z->electrons * exp2(z->exposure);
    const uint64_t base = mix64(mix64(z->seed) ^ frame_key);
    for (size_t i = 0; i < n; i++) {
        double L = isfinite(rgb[i]) && rgb[i] > 0.0f ? (double)rgb[i] : 0.0;
        double lambda = L * scale, N = lambda;
        if (z->noise) {
            stream r = {mix64(base ^ mix64((uint64_t)i))};
            N = poisson_stream(lambda, &r);
            if (z->read_noise > 0.0) N += z->read_noise * normal_stream(&r);
        }
        if (N < 0.0) N = 0.0;
        if (N > z->full_well) N = z->full_well;
        double v = z->gain * N / z->electrons;
        if (linear) linear[i] = (float)v;
        out8[i] = code8((float)sensor_tone(z->tone, v));
    }
}
