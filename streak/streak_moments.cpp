/* streak_moments.cpp — the image moments of a ball's coverage and the "moments" method (the
 * whole streak inside): along the axis the streak is the predicted one stretched by k about its
 * centroid, var = k^2 V + s2 (V: the centres' variance, s2: the silhouette's own), so
 * k = sqrt((var - s2) / V); its sigma: the moments as linear functionals of the column sums,
 * through the profile fit's residuals (streak_profile.cpp).
 */
#include "streak_measure.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace streak_internal {

namespace {

double quad(const double a[2], double xx, double xy, double yy)
{
    return a[0] * a[0] * xx + 2 * a[0] * a[1] * xy + a[1] * a[1] * yy;
}

/* Variance of a linear functional sum_i c_i r_i of independent column residuals. */
double functional_var(const std::vector<double> &c, const std::vector<double> &colvar)
{
    double v = 0;
    for (size_t i = 0; i < colvar.size(); i++) v += c[i] * c[i] * colvar[i];
    return v;
}

} // namespace

moments2 image_moments(const cv::Mat &a)
{
    double s = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    for (int j = 0; j < a.rows; j++) {
        const float *row = a.ptr<float>(j);
        double y = j + 0.5, rs = 0, rsx = 0, rsxx = 0;
        for (int i = 0; i < a.cols; i++) {
            double v = row[i];
            if (v == 0.0) continue;
            double x = i + 0.5;
            rs += v;
            rsx += v * x;
            rsxx += v * x * x;
        }
        s += rs;
        sx += rsx;
        sy += rs * y;
        sxx += rsxx;
        sxy += rsx * y;
        syy += rs * y * y;
    }
    moments2 m;
    m.m0 = s;
    if (s <= 0) return m;
    m.cx = sx / s;
    m.cy = sy / s;
    m.xx = sxx / s - m.cx * m.cx;
    m.xy = sxy / s - m.cx * m.cy;
    m.yy = syy / s - m.cy * m.cy;
    return m;
}

double second_moment_noise(const cv::Mat &a, const double c[2], const double e[2], double S)
{
    double M = 0, v = 0;
    for (int j = 0; j < a.rows; j++) {
        const float *row = a.ptr<float>(j);
        for (int i = 0; i < a.cols; i++) {
            const double x = std::clamp((double)row[i], 0.0, 1.0);
            M += row[i];
            if (!(x > 0.0 && x < 1.0)) continue;
            const double u = (i + 0.5 - c[0]) * e[0] + (j + 0.5 - c[1]) * e[1], w = u * u - S;
            v += x * (1.0 - x) * w * w;
        }
    }
    return M > 0 ? v / (M * M) : 0.0;
}

void moments_method(const streak_prediction &p, const bs_streak_geom &g, const double ax[2], const double cm[2],
                    const double cp[2], const fit_out &fit, bs_streak_method *out)
{
    const double nx[2] = {-ax[1], ax[0]};
    /* predicted moments along the axis */
    double sw = 0, su = 0;
    for (int k = 0; k < p.nsamples; k++) {
        sw += p.area[k];
        su += p.area[k] * (p.m[k][0] * ax[0] + p.m[k][1] * ax[1]);
    }
    double mu_p = su / sw, var_c = 0, sil = 0;
    for (int k = 0; k < p.nsamples; k++) {
        double u = p.m[k][0] * ax[0] + p.m[k][1] * ax[1] - mu_p;
        var_c += p.area[k] * u * u;
        sil += p.area[k] * 0.25 * quad(ax, p.q[k][0], p.q[k][1], p.q[k][2]);
    }
    var_c /= sw;
    sil /= sw;
    double var_m = quad(ax, g.cov_px2[0], g.cov_px2[1], g.cov_px2[2]);
    /* measured position of a predicted point x under stretch k about the centroids */
    auto map = [&](const double x[2], double k, double o[2]) {
        double du = (x[0] - cp[0]) * ax[0] + (x[1] - cp[1]) * ax[1];
        double dn = (x[0] - cp[0]) * nx[0] + (x[1] - cp[1]) * nx[1];
        o[0] = cm[0] + k * du * ax[0] + dn * nx[0];
        o[1] = cm[1] + k * du * ax[1] + dn * nx[1];
    };
    if (!(var_c > 1e-6) || !(p.geom.length_px >= MOMENTS_MIN_LENGTH_PX)) return;
    double k = std::sqrt(std::max(0.0, var_m - sil) / var_c);
    double st[2], en[2];
    map(p.geom.start_px, k, st);
    map(p.geom.end_px, k, en);
    set_method(out, st, en, k * p.geom.length_px, p.geom);
    /* a measured excess of zero (k = 0: noise took the whole excess, as at 4 spp on a 2.5 px
     * streak of a 60 px ball at 1920x1080) still has the noise of the excess: its sigma is taken
     * at the prediction's k = 1. Without it the moments had no sigma there, acted as the
     * sigma-less gross check (fail beyond 4 x the tolerance) and failed a correct ball by its
     * whole length (docs/verifier-scan.md). */
    if (fit.ok) {
        /* the moments are linear functionals of the coverage; along the dominant
         * direction their noise follows from the column residuals (the spread across
         * the axis adds little) */
        const size_t m = fit.resid.size();
        const int d = fit.d;
        double M = 0, mu = 0, var = 0;
        for (size_t q = 0; q < m; q++) {
            double x = fit.i0 + (double)q + 0.5;
            M += fit.data[q];
            mu += fit.data[q] * x;
        }
        mu /= M;
        for (size_t q = 0; q < m; q++) {
            double x = fit.i0 + (double)q + 0.5 - mu;
            var += fit.data[q] * x * x;
        }
        var /= M;
        double du_s = (p.geom.start_px[0] - cp[0]) * ax[0] + (p.geom.start_px[1] - cp[1]) * ax[1];
        double du_e = (p.geom.end_px[0] - cp[0]) * ax[0] + (p.geom.end_px[1] - cp[1]) * ax[1];
        double a2 = ax[d] * ax[d], sig = 0;
        std::vector<double> c(m);
        for (int which = 0; which < 3; which++) {
            for (size_t q = 0; q < m; q++) {
                double x = fit.i0 + (double)q + 0.5 - mu;
                double dvar = (x * x - var) / M / a2, dmu = x / M / std::fabs(ax[d]);
                /* dk = dvar / (2 k var_c) at the measured k and at the prediction's k = 1,
                 * the larger (a noisy excess that lengthens k must not shrink its sigma) */
                double dk = dvar / (2.0 * (k > 0 ? std::min(k, 1.0) : 1.0) * var_c);
                c[q] = which == 0 ? p.geom.length_px * dk : dmu + (which == 1 ? du_s : du_e) * dk;
            }
            sig = std::max(sig, std::sqrt(functional_var(c, fit.colvar)));
        }
        out->uncertainty_px = sig * SIGMA_SCALE;
    }
}

} // namespace streak_internal
