/* streak_moments.cpp — the image moments of a ball's coverage and the "moments" method (the
 * whole streak inside): along the axis the streak is the predicted one stretched by k about its
 * centroid, var = k^2 V + s2 (V: the centres' variance, s2: the silhouette's own), so
 * k = sqrt((var - s2) / V); its sigma: the moments as linear functionals of the pixels'
 * coverage, each pixel's variance from the predicted coverage at the fit's column-variance scale
 * (streak_profile.cpp), and k's interval mapped from the excess's. What a cushion or rail hides
 * (streak_prediction.table_hidden) the coverage lacks: the moments are compared with the visible
 * part's (moments_method).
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
                    const double cp_all[2], const fit_out &fit, double c_model, const cv::Mat &pred, bs_streak_method *out)
{
    const int W = pred.cols, H = pred.rows;
    /* The part of the silhouette a cushion or rail hides (streak_prediction.table_hidden, its
     * centroid and covariance): the coverage lacks it, so what the measured moments are compared
     * with is the visible part's: its centroid cp, and along the axis its variance less the whole
     * streak's, dv, which the stretch model var = k^2 V + s2 + dv carries at k = 1 (the hidden
     * part is where the cushion is, not stretched with the streak). The break at 640x360, 16 spp,
     * broadcast, 360 deg from 0.3 s, rolling top to bottom: ball 5's 22.3 px streak along the near
     * cushion, 2.6 % of it hidden, read 0.61-0.82 px short at sigma 0.16-0.18 without it. */
    const double M_all = p.geom.area_px2, Mh = p.table_hidden * M_all, Mv = M_all - Mh;
    double cp[2] = {cp_all[0], cp_all[1]}, dv = 0.0;
    if (Mh > 0.0 && Mv > 0.0) {
        const double v_all = quad(ax, p.geom.cov_px2[0], p.geom.cov_px2[1], p.geom.cov_px2[2]);
        const double dh = (p.table_hidden_c[0] - cp_all[0]) * ax[0] + (p.table_hidden_c[1] - cp_all[1]) * ax[1];
        const double vh = quad(ax, p.table_hidden_cov[0], p.table_hidden_cov[1], p.table_hidden_cov[2]);
        const double mean_v = -Mh * dh / Mv; /* the visible part's mean along the axis, from cp_all's */
        dv = (M_all * v_all - Mh * (vh + dh * dh)) / Mv - mean_v * mean_v - v_all;
        for (int d = 0; d < 2; d++) cp[d] = (M_all * cp_all[d] - Mh * p.table_hidden_c[d]) / Mv;
    }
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
    double k = std::sqrt(std::max(0.0, var_m - sil - dv) / var_c);
    double st[2], en[2];
    map(p.geom.start_px, k, st);
    map(p.geom.end_px, k, en);
    set_method(out, st, en, k * p.geom.length_px, p.geom);
    /* sigma. The moments are linear functionals of the pixels' coverage, pixels independent:
     * var(a_i) = c a_i (1 - a_i), c the fit's column-variance scale (pooled with the image's
     * afterwards, streak_analyse_impl) or, where the fit failed, the sampler's own
     * (c_model: coverage_noise_scale; 0 where the samples per pixel are not known, then no
     * sigma). a_i is the predicted coverage (raster_prediction), not the measured: the measured
     * a (1 - a) is 0 wherever the noise left a pixel empty, so a frame whose faint ends came
     * out empty (a short, compact streak, often mass_mismatch) stated its smallest sigma
     * exactly when its second moment was furthest off. The break at 160x90 and 4 spp, the cue
     * ball's 2.1 px streak (open 0.2 s, 360 degrees, rolling top to bottom) over 300 render
     * seeds: its measured second moment along the axis spreads 0.149 px^2; the pixels'
     * variances (across the seeds) through the linear functional give 0.161; the measured
     * a (1 - a) at N^-1.5 gave a z RMS 1.81 (14 beyond 3, the stated sigma anticorrelated
     * with the error, -0.24), the predicted coverage's 1.06 (4). The test is of the
     * trajectory: its sigma is the spread if it is right. Not bounded below by the sampler's
     * N^-1.5, though the moments weigh the streak's ends (u^2), the ball's moving edges, whose
     * pixels vary more than its still sides (320x180, 4 spp, overhead, 360 deg from 0.35 s,
     * ball 5's 11.3 px streak over 60 seeds: the pixels' variance over their a (1 - a) is
     * 0.70 N^-1.5 over the whole ball, 0.99 N^-1.5 weighted as the second moment weighs them):
     * with that bound the moments' z beyond 3 went from 1.0 and 0.6 % to 0 at 160x90 and 320x180,
     * 4 spp, but streak_scan's 160x90 group at 4-8 spp read RMS z 0.69, below its 0.7. */
    const double c_scale = fit.ok && fit.c > 0.0 ? fit.c : c_model;
    if (!(c_scale > 0.0) || !(p.geom.area_px2 > 0.0)) return;
    /* linearised about the prediction: its area, centroid and spread along the axis */
    const double M = Mv, var_raw = quad(ax, p.geom.cov_px2[0], p.geom.cov_px2[1], p.geom.cov_px2[2]) + dv + PIXEL_VAR;
    /* the predicted coverage lies within its bounding box (its silhouettes' 1 px edge) */
    const int i0 = std::max(0, (int)std::floor(p.geom.bbox_px[0]) - 2), i1 = std::min(W, (int)std::ceil(p.geom.bbox_px[2]) + 2);
    const int j0 = std::max(0, (int)std::floor(p.geom.bbox_px[1]) - 2), j1 = std::min(H, (int)std::ceil(p.geom.bbox_px[3]) + 2);
    /* the excess E = var_m - s2 is near normal; k = sqrt(E / V) is not near k = 0 (noise that
     * takes the whole excess reads a length 0, and dk/dE = 1 / (2 k V) is infinite there). Its
     * 1-sigma interval is E's mapped through the root, [sqrt(max(0, E - sE) / V),
     * sqrt((E + sE) / V)]: sigma_k its side towards the prediction's k = 1 (the one the check
     * compares against), and at least the slope at k = 1 (a noisy excess that lengthens k must
     * not shrink its sigma). The ends: along the
     * axis the centroid's functional plus their offset times that of k, dk = gk dE; across it
     * the centroid's (an end's error is its distance, both components: its sigma the RMS of
     * that distance). */
    double vE = 0;
    for (int j = j0; j < j1; j++) {
        const float *row = pred.ptr<float>(j);
        for (int i = i0; i < i1; i++) {
            const double ap = std::clamp((double)row[i], 0.0, 1.0);
            if (!(ap > 0.0 && ap < 1.0)) continue;
            const double u = (i + 0.5 - cp[0]) * ax[0] + (j + 0.5 - cp[1]) * ax[1], w = (u * u - var_raw) / M;
            vE += c_scale * ap * (1.0 - ap) * w * w;
        }
    }
    const double sE = std::sqrt(vE), E = var_m - sil - dv;
    const double k_lo = std::sqrt(std::max(0.0, E - sE) / var_c), k_hi = std::sqrt(std::max(0.0, E + sE) / var_c);
    const double sk = std::max(k < 1.0 ? k_hi - k : k - k_lo, sE / (2.0 * var_c));
    const double gk = sE > 0.0 ? sk / sE : 0.0;
    const double du_s = (p.geom.start_px[0] - cp[0]) * ax[0] + (p.geom.start_px[1] - cp[1]) * ax[1];
    const double du_e = (p.geom.end_px[0] - cp[0]) * ax[0] + (p.geom.end_px[1] - cp[1]) * ax[1];
    double v_s = 0, v_e = 0;
    for (int j = j0; j < j1; j++) {
        const float *row = pred.ptr<float>(j);
        for (int i = i0; i < i1; i++) {
            const double ap = std::clamp((double)row[i], 0.0, 1.0);
            if (!(ap > 0.0 && ap < 1.0)) continue;
            const double u = (i + 0.5 - cp[0]) * ax[0] + (j + 0.5 - cp[1]) * ax[1];
            const double n = (i + 0.5 - cp[0]) * nx[0] + (j + 0.5 - cp[1]) * nx[1];
            const double dk = gk * (u * u - var_raw) / M, dmu = u / M, dn = n / M, v = c_scale * ap * (1.0 - ap);
            v_s += ((dmu + du_s * dk) * (dmu + du_s * dk) + dn * dn) * v;
            v_e += ((dmu + du_e * dk) * (dmu + du_e * dk) + dn * dn) * v;
        }
    }
    out->uncertainty_px = std::max({p.geom.length_px * sk, std::sqrt(v_s), std::sqrt(v_e)}) * SIGMA_SCALE;
}

} // namespace streak_internal
