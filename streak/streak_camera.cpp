/* streak_camera.cpp — the shear of a streak, predicted and measured (streak_camera.h).
 *
 * Predicted: instant k of the prediction is an ellipse (centre m, shape Q); its chord along
 * image line y (a row, for a mostly horizontal path) has half-length sqrt(det Q (Q_yy - y^2)) /
 * Q_yy and midpoint m_x + (Q_xy / Q_yy) y, y from m_y (the conic's polar line). The time-averaged
 * coverage's centroid in row [l, l + 1] is the instants' midpoints, each at the row's centre (the
 * renderer's rolling shutter is constant over a row and the prediction's row clock is exact
 * there; a shear along the row keeps each chord's length), weighted by the chord's area over the
 * row's height, in closed form (an ellipse's chord is sqrt(Q_yy - y^2) scaled). Until 2026-12-24
 * the weight was the chord at the row's centre, which misses an instant whose ellipse only grazes
 * the row (the streak's ends): on a diagonal streak (the break at 320x180, overhead, 180 deg from
 * 0.15 s, ball 5's 10.1 px streak, 1024 spp) the predicted slope was 0.017 px per px off the
 * coverage's, 0.055 px at the ball's edge (0.009 now). Under a rolling shutter each ellipse is
 * already sheared (streak_predict): a ball moving at v px/s along x gets Q'_xy / Q'_yy =
 * v readout / H.
 * Measured: the same centroid on the coverage. The two slopes are fitted by weighted least
 * squares over the rows (weight: the measured row mass), and the difference of the centroids as
 * an offset plus a slope; rows are independent (no pixel is in two rows). Its sigma: the slope is
 * a linear functional of the row centroids, each of the pixels' coverage, pixels independent with
 * variance c a (1 - a) (the coverage's model, streak_moments.cpp), a the predicted coverage: the
 * spread if the trajectory is right. Before, the residuals' sandwich (heteroscedasticity-robust,
 * m / (m - 2)): over the 7-12 rows of a ball a few pixels across it has a handful of degrees of
 * freedom, and the rows at the ends, which the slope weighs most, have the most leverage, so it
 * was small by chance and biased low: the same frame at 4 spp over 249 render seeds, 12 balls,
 * the shear's RMS z was 1.46-2.29 and 8 % beyond 3 (seed 762 read ball 5 "off by 1.03 +- 0.08 px
 * (shear)", its error's RMS 0.32 px over the seeds: the scan's false fail); with the model, over
 * 80 of those seeds, 0.82-1.05 and 5 of 960 beyond 3. Without a model (c = 0)
 * the sandwich is kept.
 */
#include "streak_camera.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace {
/* The integral of sqrt(R^2 - y^2) (an ellipse's chord, scaled) from 0 to y (clamped to [-R, R]). */
double chord_area(double y, double r2)
{
    const double r = std::sqrt(r2), yc = std::clamp(y, -r, r);
    return 0.5 * (yc * std::sqrt(std::max(0.0, r2 - yc * yc)) + r2 * std::asin(yc / r));
}
} // namespace

streak_shear_out streak_shear(const cv::Mat &alpha, const streak_prediction &p, const cv::Mat &pred, double c_scale)
{
    streak_shear_out out;
    const int W = alpha.cols, H = alpha.rows;
    const double ax = p.axis[0], ay = p.axis[1];
    const int d = std::fabs(ax) >= std::fabs(ay) ? 1 : 0; /* 1: lines are rows (y), 0: columns */
    const int nl = d ? H : W, nc = d ? W : H;
    const int n = p.nsamples;
    std::vector<double> pm((size_t)nl, 0.0), pc((size_t)nl, 0.0);
    for (int k = 0; k < n; k++) {
        const double *m = p.m[k], *q = p.q[k];
        const double qa = d ? q[2] : q[0]; /* along the line index */
        const double ma = m[d], mb = m[1 - d];
        const double det = q[0] * q[2] - q[1] * q[1];
        if (!(qa > 0) || !(det > 0)) continue;
        const double ext = std::sqrt(qa), sc = 2.0 * std::sqrt(det) / qa, tilt = q[1] / qa;
        int l0 = std::max(0, (int)std::floor(ma - ext)), l1 = std::min(nl - 1, (int)std::ceil(ma + ext));
        for (int l = l0; l <= l1; l++) {
            /* the line's pixels span [l, l + 1]: the instant weighs as the chord's area over it;
             * its midpoint is taken at the line's centre, the renderer's row clock (a shear along
             * the line keeps each chord's length) */
            const double y0 = l - ma, y1 = l + 1.0 - ma;
            const double a = sc * (chord_area(y1, qa) - chord_area(y0, qa));
            if (!(a > 0)) continue;
            pm[(size_t)l] += a;
            pc[(size_t)l] += a * (mb + tilt * (l + 0.5 - ma));
        }
    }
    double pmax = 0;
    for (int l = 0; l < nl; l++) pmax = std::max(pmax, pm[(size_t)l]);
    if (!(pmax > 0)) return out;
    std::vector<double> ls, wm, xm, xp;
    for (int l = 0; l < nl; l++) {
        if (pm[(size_t)l] < 0.5 * pmax) continue;
        double s = 0, sx = 0;
        for (int c = 0; c < nc; c++) {
            double a = d ? alpha.at<float>(l, c) : alpha.at<float>(c, l);
            s += a;
            sx += a * (c + 0.5);
        }
        if (!(s > 0.5)) continue;
        ls.push_back(l + 0.5);
        wm.push_back(s);
        xm.push_back(sx / s);
        xp.push_back(pc[(size_t)l] / pm[(size_t)l]);
    }
    const size_t m = ls.size();
    if (m < 5) return out;
    double sw = 0, sl = 0;
    for (size_t i = 0; i < m; i++) {
        sw += wm[i];
        sl += wm[i] * ls[i];
    }
    double lbar = sl / sw, sll = 0;
    for (size_t i = 0; i < m; i++) sll += wm[i] * (ls[i] - lbar) * (ls[i] - lbar);
    if (!(sll > 0)) return out;
    auto slope = [&](const std::vector<double> &x, double *icpt) {
        double sxl = 0, sx = 0;
        for (size_t i = 0; i < m; i++) {
            sxl += wm[i] * (ls[i] - lbar) * x[i];
            sx += wm[i] * x[i];
        }
        *icpt = sx / sw;
        return sxl / sll;
    };
    double im, ip;
    out.measured = slope(xm, &im);
    out.expected = slope(xp, &ip);
    double ds = out.measured - out.expected, di = im - ip, v = 0;
    if (c_scale > 0.0) {
        /* the model: each row centroid's variance from its pixels' (c a (1 - a), a predicted),
         * linearised about the prediction (d xbar / d a_i = (x_i - xbar) / mass) */
        for (size_t i = 0; i < m; i++) {
            const int l = (int)(ls[i] - 0.5);
            double vl = 0;
            for (int c = 0; c < nc; c++) {
                const double a = std::clamp((double)(d ? pred.at<float>(l, c) : pred.at<float>(c, l)), 0.0, 1.0);
                if (!(a > 0.0 && a < 1.0)) continue;
                const double dx = c + 0.5 - xp[i];
                vl += a * (1.0 - a) * dx * dx;
            }
            const double g = wm[i] * (ls[i] - lbar) / sll, mp = pm[(size_t)l] / n; /* the instants' mean */
            v += g * g * c_scale * vl / (mp * mp);
        }
    } else {
        for (size_t i = 0; i < m; i++) {
            double r = (xm[i] - xp[i]) - (di + ds * (ls[i] - lbar));
            double g = wm[i] * (ls[i] - lbar) / sll;
            v += g * g * r * r;
        }
        v *= (double)m / (double)(m - 2);
    }
    out.sigma = std::sqrt(v);
    out.modelled = c_scale > 0.0;
    out.lines = (int)m;
    out.ok = true;
    return out;
}
