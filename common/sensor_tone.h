/* sensor_tone.h — the sensor's tone curves (docs/camera.md, "Sensor"), the one definition: the
 * renderer develops 8-bit frames with it (render/sensor.c) and the streak analyser reads from it
 * the code value at which a frame is clipped (streak/streak_plate.cpp), and its forward model the
 * frame's values through the sensor (streak/streak_shade.cpp, streak_plate.cpp). */
#ifndef BREAKSHOT_SENSOR_TONE_H
#define BREAKSHOT_SENSOR_TONE_H

#include <math.h>

#include "scene.h"

/* The tone curve on a linear value v >= 0, to a linear display value in [0, 1]: srgb clips at 1;
 * aces is K. Narkowicz's fit of the ACES filmic curve at x = 0.6 v, clipped at 1. */
static inline double sensor_tone_curve(scene_tone tone, double v)
{
    if (!(v > 0.0)) return 0.0;
    if (tone == SCENE_TONE_ACES) {
        double x = 0.6 * v;
        v = x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14);
    }
    return v < 1.0 ? v : 1.0;
}

/* The sensor's noise-free value v per unit of linear radiance, 2^exposure gain (docs/camera.md,
 * "Sensor": v = gain N / electrons, N's mean L 2^exposure electrons), and the v at which the full
 * well clips, gain full_well / electrons. */
static inline double sensor_value_scale(const scene_sensor *z) { return exp2(z->exposure) * z->gain; }
static inline double sensor_value_top(const scene_sensor *z) { return z->gain * z->full_well / z->electrons; }

/* The tone curve's slope d tone / dv at v (0 where it clips, and for v <= 0). */
static inline double sensor_tone_slope(scene_tone tone, double v)
{
    if (!(v > 0.0) || !(sensor_tone_curve(tone, v) < 1.0)) return 0.0;
    if (tone != SCENE_TONE_ACES) return 1.0;
    const double x = 0.6 * v, n = x * (2.51 * x + 0.03), d = x * (2.43 * x + 0.59) + 0.14;
    const double dn = 5.02 * x + 0.03, dd = 4.86 * x + 0.59;
    return 0.6 * (dn * d - n * dd) / (d * d);
}

/* The linear value v >= 0 whose tone is t, for t in [0, 1) (a clipped t = 1 has no single v: the
 * least, tone's v at 1, is returned). aces: the positive root of
 * (2.51 - 2.43 t) x^2 + (0.03 - 0.59 t) x - 0.14 t = 0, x = 0.6 v, in the form without
 * cancellation for either sign of its linear term. */
static inline double sensor_tone_inverse(scene_tone tone, double t)
{
    if (!(t > 0.0)) return 0.0;
    if (tone != SCENE_TONE_ACES) return t < 1.0 ? t : 1.0;
    if (t > 1.0) t = 1.0;
    const double a = 2.51 - 2.43 * t, B = 0.03 - 0.59 * t, disc = sqrt(B * B + 0.56 * a * t);
    const double x = B >= 0.0 ? 0.28 * t / (B + disc) : (disc - B) / (2.0 * a);
    return x / 0.6;
}

#endif
