/* shading.h — the balls' and the lights' shading formulas, one definition for the renderer
 * (render/trace.c, render/balls.c) and the analyser's contrast model (streak/streak_shade.cpp):
 * the pool-ball colours, the coat's index and Fresnel reflectance, and the geometry term of a
 * rectangular area light. Knows no renderer and no analyser.
 */
#ifndef BREAKSHOT_SHADING_H
#define BREAKSHOT_SHADING_H

#include "srgb.h"
#include "vec.h"

/* A ball is a smooth dielectric coat of this index over a Lambertian base. */
#define SHADING_BALL_IOR 1.55

/* Exact unpolarised Fresnel reflectance of a dielectric interface of relative index eta, for the
 * cosine cos_i of the angle of incidence. */
static inline double shading_fresnel_dielectric(double cos_i, double eta)
{
    if (cos_i > 1.0) cos_i = 1.0;
    double sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    double cos_t = sqrt(1.0 - sin2_t);
    double rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    double rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    return 0.5 * (rs * rs + rp * rp);
}

/* Ball colour i (0 white: the cue ball, the stripes' base and the number discs; 1-8 the colours
 * of balls 1-8, 9-15 use n - 8) as linear RGB albedo, from the sRGB 0-255 values of a standard
 * pool ball set. */
static inline vec3 shading_ball_colour(int i)
{
    static const unsigned char ball_srgb[9][3] = {
        {244, 242, 232}, /* white (cue ball, stripes, discs) */
        {252, 196, 12},  /* 1 yellow */
        {22, 58, 178},   /* 2 blue */
        {212, 28, 30},   /* 3 red */
        {92, 36, 138},   /* 4 purple */
        {246, 106, 16},  /* 5 orange */
        {12, 118, 58},   /* 6 green */
        {122, 22, 30},   /* 7 maroon */
        {16, 16, 18},    /* 8 black */
    };
    return v3(srgb_decode(ball_srgb[i][0] / 255.0), srgb_decode(ball_srgb[i][1] / 255.0),
              srgb_decode(ball_srgb[i][2] / 255.0));
}

/* The texture's layout in the ball's own frame (docs/scene-format.md): number discs of this
 * angular radius centred on -y and +y (white under the ink), a stripe ball's band within this
 * latitude of the equator of z. */
#define SHADING_DISC_COS 0.89100652418836786 /* cos 27° */
#define SHADING_DISC_SIN 0.45399049973954675 /* sin 27° */
#define SHADING_BAND_SIN 0.57357643635104609 /* sin 35° */
/* the numbers' ink on a disc (common/glyphs.h's masks), linear, in each channel */
#define SHADING_INK_ALBEDO 0.004

/* Irradiance / π at a point from one point of a rectangular area light of sides sx, sy facing
 * down, at offset w from it (d2 = |w|^2): cs = n.w with the surface normal n, cl = w.z with the
 * light's normal -z, cs cl A / (d2^2 π) per unit radiance. cs, cl > 0 is the caller's test. */
static inline double shading_area_light_g(double cs, double cl, double sx, double sy, double d2)
{
    return cs * cl * sx * sy / (d2 * d2 * PI);
}

#endif
