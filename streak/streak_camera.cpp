/* streak_camera.cpp — the shear of a streak, predicted and measured (streak_camera.h).
 *
 * Predicted: instant k of the prediction is an ellipse (centre m, shape Q); its chord along
 * image row y (for a mostly horizontal path) has half-length sqrt(det Q (Q_yy - (y - m_y)^2)) /
 * Q_yy and midpoint m_x + (Q_xy / Q_yy)(y - m_y) (the conic's polar line). The time-averaged
 * coverage's centroid in row y is the chord-weighted mean of the midpoints over the instants,
 * evaluated at the row's centre (the renderer's rolling shutter is constant over a row and the
 * prediction's row clock is exact there). Under a rolling shutter each ellipse is already sheared
 * (streak_predict): a ball moving at v px/s along x gets Q'_xy / Q'_yy = v readout / H.
 * Measured: the same centroid on the coverage. The two slopes are fitted by weighted least
 * squares over the rows (weight: the measured row mass), and the difference of the centroids is
 * fitted as an offset plus a slope, whose sandwich variance (heteroscedasticity-robust, with the
 * m / (m - 2) factor) gives sigma; rows are independent (no pixel is in two rows).
 */
#include "streak_camera.h"

#include <algorithm>
#include <cmath>
#include <vector>

streak_shear_out streak_shear(const cv::Mat &alpha, const streak_prediction &p)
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
        double ext = std::sqrt(qa);
        int l0 = std::max(0, (int)std::floor(ma - ext)), l1 = std::min(nl - 1, (int)std::ceil(ma + ext));
        for (int l = l0; l <= l1; l++) {
            double y = l + 0.5 - ma;
            double r2 = qa - y * y;
            if (r2 <= 0) continue;
            double half = std::sqrt(det * r2) / qa;
            double mid = mb + q[1] / qa * y;
            pm[(size_t)l] += 2 * half;
            pc[(size_t)l] += 2 * half * mid;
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
    for (size_t i = 0; i < m; i++) {
        double r = (xm[i] - xp[i]) - (di + ds * (ls[i] - lbar));
        double g = wm[i] * (ls[i] - lbar) / sll;
        v += g * g * r * r;
    }
    v *= (double)m / (double)(m - 2);
    out.sigma = std::sqrt(v);
    out.lines = (int)m;
    out.ok = true;
    return out;
}
