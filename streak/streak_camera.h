/* streak_camera.h — checks of the streak that come from the camera model (internal, C++). */
#ifndef BREAKSHOT_STREAK_CAMERA_H
#define BREAKSHOT_STREAK_CAMERA_H

#include <opencv2/core.hpp>

#include "streak.h"

struct streak_shear_out {
    bool ok = false;
    int lines = 0;         /* rows (columns) used */
    double expected = 0;   /* slope of the predicted per-row centroid against the row, px/px */
    double measured = 0;   /* the same on the coverage */
    double sigma = 0;      /* 1 sigma of measured - expected, px/px */
    bool modelled = false; /* sigma from c_scale's model (scales as sqrt(c_scale)), not the residuals */
};

/* The streak's shear on the coverage alpha (CV_32F, the image's size) against the prediction:
 * per image row (per column when the path is mostly vertical), the coverage-weighted centroid
 * across the path, on the rows where the predicted streak is at least half its widest; both
 * slopes by weighted least squares. The uncertainty: from the pixels' variances c_scale a (1 - a),
 * a the predicted coverage pred (CV_32F, the image's size; raster_prediction), c_scale the
 * coverage's noise scale (the profile fit's, else the sampler's); with c_scale 0 (no model) from
 * the residuals. */
streak_shear_out streak_shear(const cv::Mat &alpha, const streak_prediction &p, const cv::Mat &pred, double c_scale);

#endif
