/* shutter.h — when a camera sample is exposed: the shutter curve and the rolling shutter, shared
 * by the renderer (which draws sample times from them) and the streak analyser (which predicts
 * the streak from them), so that both use one definition of the exposure.
 *
 * The exposure of a pixel in row j (0 at the top) is the interval [open + r(j), open + r(j) + S)
 * of length S, weighted over it by the shutter curve w(τ), τ in [0, S) the time since the row
 * opened:
 *   - box (the default): w = 1, the global box shutter;
 *   - trapezoid {open: a, close: b}: w rises linearly from 0 to 1 over [0, a], stays 1, and
 *     falls to 0 over [S − b, S] (a + b <= S); a leaf or focal-plane shutter that takes time to
 *     open and close;
 *   - points [[τ0, w0], [τ1, w1], ...]: w piecewise linear between the points (τ in s since the
 *     row opened, strictly increasing), 0 outside [τ0, τ_last]; only its part inside [0, S)
 *     counts.
 * A rolling shutter reads the rows one after another: row r of H (r counted from the first row
 * read, j for top_to_bottom, H − 1 − j for bottom_to_top) opens r / H × readout after row 0.
 *
 * A sample with a uniform number u in [0, 1) gets τ = W^-1(u), W the normalised cumulative
 * weight (the inverse CDF): a monotone map, so a sampler's strata in u stay strata in τ and the
 * curve costs no extra rays. For the box the map is exactly τ = u S (the images are bit for bit
 * those of a renderer without shutter curves).
 */
#ifndef BREAKSHOT_SHUTTER_H
#define BREAKSHOT_SHUTTER_H

#include <stddef.h>

#include "breakshot/breakshot.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SHUTTER_MAX_POINTS BS_SHUTTER_MAX_POINTS

/* The curve's kind (bs_shutter_curve) and the readout direction (bs_readout_direction) are the
 * public header's; their names (camera.shutter_curve's, camera.rolling_shutter.direction's, the
 * streak JSON's) are these tables, X(constant, its number in breakshot.h, name), pinned in
 * shutter.c. */
#define SHUTTER_CURVES(X)                   \
    X(BS_SHUTTER_BOX, 0, "box")             \
    X(BS_SHUTTER_TRAPEZOID, 1, "trapezoid") \
    X(BS_SHUTTER_POINTS, 2, "points")
#define SHUTTER_DIRECTIONS(X)                       \
    X(BS_READOUT_TOP_TO_BOTTOM, 0, "top_to_bottom") \
    X(BS_READOUT_BOTTOM_TO_TOP, 1, "bottom_to_top")
/* The name of a curve kind ("box" for a number that is none). */
const char *shutter_curve_name(bs_shutter_curve kind);

typedef struct {
    bs_shutter_curve kind;
    double ramp_open, ramp_close; /* s, trapezoid: time to open fully and to close */
    int npoints;                  /* points */
    double t[SHUTTER_MAX_POINTS]; /* s since the row opened, strictly increasing */
    double w[SHUTTER_MAX_POINTS]; /* weight >= 0 (any scale) */
} shutter_curve;

typedef struct {
    double readout;              /* s from the first row's opening to the last's (0: global) */
    bs_readout_direction direction;
} rolling_shutter;

/* A shutter curve compiled for an exposure of S seconds: w piecewise linear over n + 1 knots. */
typedef struct {
    int box;                            /* the plain box: tau = u S */
    double S;                           /* s */
    int n;                              /* segments */
    double t[SHUTTER_MAX_POINTS + 2];   /* knots in [0, S] */
    double w[SHUTTER_MAX_POINTS + 2];   /* weights at the knots */
    double cum[SHUTTER_MAX_POINTS + 2]; /* normalised cumulative weight at the knots (cum[n] = 1) */
} shutter_map;

/* Compile curve c for an exposure of S >= 0 seconds. Returns 0, or -1 with a message when the
 * curve does not fit the exposure (trapezoid ramps longer than S, no weight inside [0, S)). */
int shutter_map_make(const shutter_curve *c, double S, shutter_map *m, char *err, size_t errlen);

/* τ in [0, S) for u in [0, 1): the inverse of the normalised cumulative weight. */
double shutter_map_time(const shutter_map *m, double u);

/* The normalised weight density at τ (integrates to 1 over [0, S]); 1/S for the box. */
double shutter_map_density(const shutter_map *m, double tau);

/* Offset of the opening of pixel row j (0 at the top) of an image of `height` rows, s. */
static inline double rolling_row_offset(const rolling_shutter *r, int j, int height)
{
    if (!(r->readout > 0.0)) return 0.0;
    int row = r->direction == BS_READOUT_BOTTOM_TO_TOP ? height - 1 - j : j;
    return r->readout * (double)row / (double)height;
}

/* The same for a continuous image y (pixel rows centred at j + 0.5), for predictions: a + b y. */
static inline void rolling_line(const rolling_shutter *r, int height, double *a, double *b)
{
    if (!(r->readout > 0.0)) {
        *a = *b = 0.0;
        return;
    }
    double rho = r->readout / (double)height;
    if (r->direction == BS_READOUT_BOTTOM_TO_TOP) {
        *a = rho * ((double)height - 0.5);
        *b = -rho;
    } else {
        *a = -0.5 * rho;
        *b = rho;
    }
}

#ifdef __cplusplus
}
#endif

#endif
