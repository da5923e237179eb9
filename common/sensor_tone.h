/* sensor_tone.h — the sensor's tone curves (docs/camera.md, "Sensor"), the one definition: the
 * renderer develops 8-bit frames with it (render/sensor.c) and the streak analyser reads from it
 * the code value at which a frame is clipped (streak/streak_plate.cpp). */
#ifndef BREAKSHOT_SENSOR_TONE_H
#define BREAKSHOT_SENSOR_TONE_H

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

#endif
