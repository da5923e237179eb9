/* streak_measure.cpp — measure each ball's streak on linear coverage and give a verdict.
 *
 * Coverage alpha of ball N (fraction of the exposure a pixel showed that ball) comes from the
 * renderer's `cov.N` channel. Without it, and given a clean plate, the ball is measured on the
 * difference image by "plate_profile" (see "the clean-plate path" below): no pixel's coverage
 * is read off the RGB (a ball's own shading is not one colour). On alpha, for a ball moving on a
 * straight path:
 *
 *   profile    (primary, any speed profile, rest phases, clipping) the coverage summed over
 *              whole columns (rows for a mostly vertical path) is exactly the integral over the
 *              column of the predicted marginal — each instant's ellipse a semi-ellipse of
 *              half-width sqrt(Q_xx) and mass = its area — so the predicted time density is
 *              fitted to the column sums (shift b and stretch k of the centres along the axis,
 *              Gauss-Newton, analytic Jacobian) on the columns whose band is wholly inside the
 *              image. Columns are independent; sigma is the heteroscedasticity-robust sandwich
 *              of the fit's residuals.
 *   moments    (whole streak inside) sum alpha, centroid, covariance minus the pixel's own
 *              1/12 px^2 (Sheppard). Along the axis the streak is the predicted one stretched by
 *              k about its centroid, var = k^2 V + s2 (V: centres' variance, s2: the
 *              silhouette's own); for constant velocity L = sqrt(12 (lambda1 - s2)). Sigma: the
 *              moments as linear functionals of the column sums, through the same residuals.
 *   crossings  (fully moving at constant speed, L > D + 2 px, inside) the coverage projected on
 *              the axis (each pixel spread over its square's footprint, 0.25 px bins) is a
 *              trapezoid; its 50%-of-local-plateau crossings are the silhouette centre at open
 *              and close, shifted by the predicted centre-to-ellipse offset.
 *
 * A method's error is the largest of |d start|, |d end| and |d length|. Any method off by more
 * than tolerance + 3 sigma fails the ball; the most precise one reports and passes it when its
 * error is within the tolerance and 3 sigma <= tolerance; otherwise inconclusive with the reason.
 * A ball at rest all exposure has no streak: inconclusive "at_rest", but its position is checked.
 */
#include "streak.h"
#include "streak_camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <new>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace {

constexpr double PIXEL_VAR = 1.0 / 12.0; /* variance of a unit pixel along any axis */
constexpr double BIN = 0.25;             /* px, profile bin width */
/* A ball at rest: its centroid is known to better than 0.05 px (seed scene, 16-256 spp: RMS
 * 0.001-0.006 px). Its excess second moment is not a usable length: it aliases with the
 * sub-pixel position (+-0.015 px^2, i.e. +-0.4 px of equivalent length, at 144 spp) and picks up
 * noise (up to 1.3 px equivalent at 16 spp), so only a spread like a streak of more than 2 px
 * counts as motion. */
constexpr double REST_POSITION_SIGMA = 0.05;
constexpr double REST_MOTION_PX = 2.0;
/* Stated sigma = SIGMA_SCALE x the cluster-robust estimate (calibrated against the spread of
 * actual errors over render seeds, see docs/streak.md). */
constexpr double SIGMA_SCALE = 1.0;
/* The contract (docs/streak.md): a ball whose projected centre moves more than this during the
 * exposure, and of whose predicted coverage at least this much falls inside the image, must be
 * found in it (unless occluded). */
constexpr double CONTRACT_MIN_PATH_PX = 1.0;
constexpr double CONTRACT_MIN_VISIBLE_PX2 = 1.0;

struct moments2 {
    double m0 = 0, cx = 0, cy = 0, xx = 0, xy = 0, yy = 0;
};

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

double quad(const double a[2], double xx, double xy, double yy)
{
    return a[0] * a[0] * xx + 2 * a[0] * a[1] * xy + a[1] * a[1] * yy;
}

/* Projected profile of alpha on axis a about origin o: bins of BIN px from u_lo. Each pixel's
 * mass is spread uniformly over its unit square, whose projection is a trapezoid. */
struct profile {
    double u_lo = 0;
    std::vector<double> p; /* mass per px of u (density), per bin */
    double u(size_t i) const { return u_lo + (i + 0.5) * BIN; }
};

/* CDF of the projection of a unit square (uniform) onto axis with |cos|=c, |sin|=s, centred 0. */
double square_cdf(double v, double c, double s)
{
    double w1 = std::min(c, s), w2 = std::max(c, s); /* trapezoid: box(w2) * box(w1) */
    double h = 0.5 * (w1 + w2);
    if (v <= -h) return 0.0;
    if (v >= h) return 1.0;
    if (w1 < 1e-9) return (v + 0.5 * w2) / w2;
    /* density: ramps over [-h, -h+w1], flat 1/w2 over [-h+w1, h-w1], ramps down */
    auto F = [&](double x) { /* for x in [-h, h] */
        double a = x + h;
        if (a <= w1) return a * a / (2.0 * w1 * w2);
        if (a <= w2) return (a - 0.5 * w1) / w2;
        double b = h - x;
        return 1.0 - b * b / (2.0 * w1 * w2);
    };
    return F(v);
}

profile make_profile(const cv::Mat &a, const double o[2], const double ax[2], const cv::Rect &roi)
{
    profile pr;
    double c = std::fabs(ax[0]), s = std::fabs(ax[1]);
    double h = 0.5 * (c + s);
    double umin = 1e300, umax = -1e300;
    for (int j = roi.y; j < roi.y + roi.height; j++)
        for (int i = roi.x; i < roi.x + roi.width; i++)
            if (a.at<float>(j, i) != 0.0f) {
                double u = (i + 0.5 - o[0]) * ax[0] + (j + 0.5 - o[1]) * ax[1];
                umin = std::min(umin, u);
                umax = std::max(umax, u);
            }
    if (umin > umax) return pr;
    pr.u_lo = std::floor((umin - h - 1.0) / BIN) * BIN;
    size_t nb = (size_t)std::ceil((umax + h + 1.0 - pr.u_lo) / BIN) + 1;
    pr.p.assign(nb, 0.0);
    int span = (int)std::ceil(2 * h / BIN) + 2;
    for (int j = roi.y; j < roi.y + roi.height; j++)
        for (int i = roi.x; i < roi.x + roi.width; i++) {
            double v = a.at<float>(j, i);
            if (v == 0.0) continue;
            double u = (i + 0.5 - o[0]) * ax[0] + (j + 0.5 - o[1]) * ax[1];
            int b0 = (int)std::floor((u - h - pr.u_lo) / BIN);
            double prev = 0.0;
            for (int b = b0; b <= b0 + span && b < (int)nb; b++) {
                if (b < 0) continue;
                double hi = pr.u_lo + (b + 1) * BIN - u;
                double cdf = square_cdf(hi, c, s);
                pr.p[(size_t)b] += v * (cdf - prev) / BIN;
                prev = cdf;
            }
        }
    return pr;
}

/* u where the profile first rises through level (searching from index i0 upward, or falls
 * through it searching downward when dir < 0), linear between bin centres; NAN if none. */
double crossing(const profile &pr, double level, long i0, int dir)
{
    long n = (long)pr.p.size();
    for (long i = std::clamp(i0, 0L, n - 1); i >= 0 && i + dir >= 0 && i + dir < n; i += dir) {
        double a = pr.p[(size_t)i], b = pr.p[(size_t)(i + dir)];
        if (a < level && b >= level) {
            double f = (level - a) / (b - a);
            return pr.u((size_t)i) + dir * f * BIN;
        }
    }
    return NAN;
}

double mean_over(const profile &pr, double u0, double u1)
{
    double s = 0;
    int n = 0;
    for (size_t i = 0; i < pr.p.size(); i++) {
        double u = pr.u(i);
        if (u >= u0 && u <= u1) {
            s += pr.p[i];
            n++;
        }
    }
    return n ? s / n : NAN;
}

long index_of(const profile &pr, double u) { return (long)std::floor((u - pr.u_lo) / BIN); }

void set_method(streak_method *m, const double st[2], const double en[2], double len,
                const streak_geom &e)
{
    m->applicable = 1;
    m->start[0] = st[0];
    m->start[1] = st[1];
    m->end[0] = en[0];
    m->end[1] = en[1];
    m->length = len;
    double ds = std::hypot(st[0] - e.start[0], st[1] - e.start[1]);
    double de = std::hypot(en[0] - e.end[0], en[1] - e.end[1]);
    m->error = std::max({ds, de, std::fabs(len - e.length)});
}

std::string flags_text(unsigned flags, unsigned mask)
{
    std::string s;
    for (unsigned b = 1; b; b <<= 1)
        if ((flags & mask & b) && streak_flag_name(b)) {
            if (!s.empty()) s += ", ";
            s += streak_flag_name(b);
        }
    return s;
}

/* Silhouette ellipse centre at time t (for the centre-to-silhouette offset at open/close). */
void ellipse_at(const scene *s, const scene_ball *b, double t, double m[2], double c[2])
{
    camera_model cam = camera_make(&s->camera);
    vec3 p;
    quat q;
    scene_ball_pose(b, t, &p, &q);
    double pc[3] = {p.x, p.y, p.z}, Q[3], A;
    if (streak_silhouette(&cam, pc, b->radius, m, Q, &A) != 0) m[0] = m[1] = NAN;
    camera_project(&cam, p, &c[0], &c[1]);
}
/* The predicted time density fitted to the measured coverage (see the file comment). */
struct fit_out {
    bool ok = false;
    int d = 0;                       /* 0: column sums (mostly horizontal axis), 1: row sums */
    double b = 0, k = 1;             /* shift (px along the axis) and stretch of the centres */
    double cov[3] = {0, 0, 0};       /* var b, cov(b, k), var k: heteroscedasticity-robust */
    int i0 = 0, i1 = -1;             /* the fitted columns (rows) */
    std::vector<double> data, model, resid; /* per fitted column (row), index i - i0 */
    std::vector<double> slope;       /* d model / d position, per px */
};

/* cdf and density of a unit-mass semi-ellipse of half-width h at offset v (the column
 * footprint of one instant's silhouette) */
static double semi_cdf(double v, double h)
{
    if (v <= -h) return 0.0;
    if (v >= h) return 1.0;
    double x = v / h;
    return 0.5 + (x * std::sqrt(1 - x * x) + std::asin(x)) / PI;
}

static double semi_pdf(double v, double h)
{
    if (v <= -h || v >= h) return 0.0;
    double x = v / h;
    return 2.0 * std::sqrt(1 - x * x) / (PI * h);
}

/* What both profile fits (coverage and plate) start from: the dominant image direction d of the
 * axis (0: columns, 1: rows), each instant's offsets along (us) and across (ns) the axis from o,
 * its half-width across the columns (hw) and weight (w, its area over the instants), the longest
 * run [i0, i1] of usable columns (inside the image, with the band around the path, +-2 px, inside
 * in the other direction) and the image's sums over those columns. False when fewer than 9
 * columns are usable. */
struct profile_frame {
    int d = 0, i0 = 0, i1 = -1;
    std::vector<double> us, ns, hw, w, sums;
};

static bool profile_frame_make(const cv::Mat &img, const streak_prediction &p, const double ax[2], const double o[2],
                               profile_frame &pf)
{
    const int W = img.cols, H = img.rows;
    const int d = std::fabs(ax[0]) >= std::fabs(ax[1]) ? 0 : 1, e = 1 - d;
    const int nd = d == 0 ? W : H, ne = d == 0 ? H : W;
    pf.d = d;
    const double nx[2] = {-ax[1], ax[0]};
    const int n = p.nsamples;
    pf.us.assign((size_t)n, 0.0);
    pf.ns.assign((size_t)n, 0.0);
    pf.hw.assign((size_t)n, 0.0);
    pf.w.assign((size_t)n, 0.0);
    std::vector<double> &hw = pf.hw;
    double lo = 1e300, hi = -1e300;
    for (int s = 0; s < n; s++) {
        double rx = p.m[s][0] - o[0], ry = p.m[s][1] - o[1];
        pf.us[(size_t)s] = rx * ax[0] + ry * ax[1];
        pf.ns[(size_t)s] = rx * nx[0] + ry * nx[1];
        hw[(size_t)s] = std::sqrt(d == 0 ? p.q[s][0] : p.q[s][2]);
        pf.w[(size_t)s] = p.area[s] / n;
        lo = std::min(lo, p.m[s][d] - hw[(size_t)s]);
        hi = std::max(hi, p.m[s][d] + hw[(size_t)s]);
    }
    int c0 = std::max(0, (int)std::floor(lo) - 2), c1 = std::min(nd - 1, (int)std::ceil(hi) + 2);
    if (c1 - c0 < 4) return false;
    std::vector<char> ok((size_t)(c1 - c0 + 1), 1);
    for (int s = 0; s < n; s++) {
        double he = std::sqrt(e == 0 ? p.q[s][0] : p.q[s][2]);
        if (p.m[s][e] - he - 2.0 >= 0.0 && p.m[s][e] + he + 2.0 <= ne) continue;
        int a = std::max(c0, (int)std::floor(p.m[s][d] - hw[(size_t)s]) - 2);
        int z = std::min(c1, (int)std::ceil(p.m[s][d] + hw[(size_t)s]) + 2);
        for (int i = a; i <= z; i++) ok[(size_t)(i - c0)] = 0;
    }
    int best0 = 0, best1 = -1;
    for (int i = c0; i <= c1;) {
        if (!ok[(size_t)(i - c0)]) { i++; continue; }
        int j = i;
        while (j + 1 <= c1 && ok[(size_t)(j + 1 - c0)]) j++;
        if (j - i > best1 - best0) { best0 = i; best1 = j; }
        i = j + 1;
    }
    if (best1 - best0 < 8) return false;
    pf.i0 = best0;
    pf.i1 = best1;
    pf.sums.assign((size_t)(best1 - best0 + 1), 0.0);
    for (int j = 0; j < H; j++) {
        const float *row = img.ptr<float>(j);
        if (d == 0) {
            for (int i = best0; i <= best1; i++) pf.sums[(size_t)(i - best0)] += row[i];
        } else if (j >= best0 && j <= best1) {
            double acc = 0;
            for (int i = 0; i < W; i++) acc += row[i];
            pf.sums[(size_t)(j - best0)] = acc;
        }
    }
    return true;
}

/* Marginal of the coverage along the dominant image direction of the axis: sums over whole
 * columns (rows). A column sum integrates the true coverage over the column's strip exactly,
 * whatever the streak's angle, so its expectation is the integral over [i, i+1) of the
 * predicted x-marginal: each instant's ellipse contributes a semi-ellipse of half-width
 * sqrt(Q_xx) and mass A. No pixel kernel, no binning; and columns are statistically
 * independent (distinct pixels). Columns whose part of the band around the path leaves the
 * image are not used (`clipped` streaks keep only what is wholly visible).
 *
 * Model: instant s of the prediction, centre u_s along the axis (about the measured centroid
 * o), is moved to b + k (u_s - mu) along the axis; Gauss-Newton on (b, k) with the analytic
 * Jacobian, starting from the prediction itself (b = mu, k = 1). */
fit_out marginal_fit(const cv::Mat &alpha, const streak_prediction &p, const double ax[2],
                     const double o[2], double mu)
{
    fit_out f;
    profile_frame pf;
    const bool usable = profile_frame_make(alpha, p, ax, o, pf);
    f.d = pf.d;
    if (!usable) return f;
    const int d = pf.d, n = p.nsamples, best0 = pf.i0, best1 = pf.i1;
    const double nx[2] = {-ax[1], ax[0]};
    const std::vector<double> &us = pf.us, &ns = pf.ns, &hw = pf.hw, &w = pf.w;
    f.i0 = best0;
    f.i1 = best1;
    const size_t m = (size_t)(best1 - best0 + 1);
    f.data = pf.sums;
    const auto cdf = semi_cdf;
    const auto pdf = semi_pdf;
    std::vector<double> jb(m), jk(m);
    auto model = [&](double b, double k, bool jac) {
        f.model.assign(m, 0.0);
        if (jac) {
            std::fill(jb.begin(), jb.end(), 0.0);
            std::fill(jk.begin(), jk.end(), 0.0);
        }
        for (int s = 0; s < n; s++) {
            double ud = b + k * (us[(size_t)s] - mu);
            double c = o[d] + ud * ax[d] + ns[(size_t)s] * nx[d], h = hw[(size_t)s];
            int a = std::max(best0, (int)std::floor(c - h)), z = std::min(best1, (int)std::floor(c + h));
            if (z < a) continue;
            double Fp = cdf((double)a - c, h), fp = pdf((double)a - c, h);
            for (int i = a; i <= z; i++) {
                double Fn = cdf((double)(i + 1) - c, h), fn = pdf((double)(i + 1) - c, h);
                size_t q = (size_t)(i - best0);
                f.model[q] += w[(size_t)s] * (Fn - Fp);
                if (jac) { /* d/dc of the column integral is f(i) - f(i+1); dc/db = ax[d] */
                    double g = w[(size_t)s] * (fp - fn) * ax[d];
                    jb[q] += g;
                    jk[q] += g * (us[(size_t)s] - mu);
                }
                Fp = Fn;
                fp = fn;
            }
        }
    };
    double b = mu, k = 1.0, span = 1.0;
    for (int s = 0; s < n; s++) span = std::max(span, std::fabs(us[(size_t)s] - mu));
    double a11 = 0, a12 = 0, a22 = 0;
    bool converged = false;
    double damp = 1.0, prev_db = 0, prev_dk = 0;
    for (int it = 0; it < 60; it++) {
        model(b, k, true);
        double r1 = 0, r2 = 0;
        a11 = a12 = a22 = 0;
        for (size_t q = 0; q < m; q++) {
            double r = f.data[q] - f.model[q];
            a11 += jb[q] * jb[q];
            a12 += jb[q] * jk[q];
            a22 += jk[q] * jk[q];
            r1 += jb[q] * r;
            r2 += jk[q] * r;
        }
        double det = a11 * a22 - a12 * a12;
        if (!(det > 1e-12 * a11 * a22)) return f;
        double db = (a22 * r1 - a12 * r2) / det, dk = (a11 * r2 - a12 * r1) / det;
        /* damp large steps (the model is only locally linear) and steps that reverse the
         * previous one */
        double step = std::max(std::fabs(db), std::fabs(dk) * span);
        if (it > 0 && db * prev_db + dk * prev_dk * span * span < 0) damp *= 0.5;
        else damp = std::min(1.0, 2.0 * damp);
        double scale = std::min(damp, 2.0 / std::max(step, 1e-300));
        b += scale * db;
        k += scale * dk;
        prev_db = db;
        prev_dk = dk;
        if (!std::isfinite(b) || !std::isfinite(k) || k <= 0) return f;
        /* the model is piecewise in the instants' column spans, so the iteration can cycle at
         * the 1e-4 px scale: a thousandth of a pixel is converged */
        if (step < 1e-3) {
            converged = true;
            break;
        }
    }
    if (!converged) return f;
    model(b, k, true);
    f.resid.resize(m);
    f.slope.resize(m);
    for (size_t q = 0; q < m; q++) {
        f.resid[q] = f.data[q] - f.model[q];
        f.slope[q] = -jb[q] / ax[d];
    }
    /* sandwich (J^T J)^-1 (sum_i J_i J_i^T r_i^2) (J^T J)^-1 with the small-sample factor
     * m / (m - 2) (HC1): columns are independent, their noise unequal */
    double det = a11 * a22 - a12 * a12;
    double i11 = a22 / det, i12 = -a12 / det, i22 = a11 / det;
    double vbb = 0, vbk = 0, vkk = 0;
    for (size_t q = 0; q < m; q++) {
        double cb = i11 * jb[q] + i12 * jk[q], ck = i12 * jb[q] + i22 * jk[q];
        double r2 = f.resid[q] * f.resid[q];
        vbb += cb * cb * r2;
        vbk += cb * ck * r2;
        vkk += ck * ck * r2;
    }
    double hc1 = (double)m / (double)(m - 2);
    f.cov[0] = vbb * hc1;
    f.cov[1] = vbk * hc1;
    f.cov[2] = vkk * hc1;
    f.b = b;
    f.k = k;
    f.ok = true;
    return f;
}

/* Variance of a linear functional sum_i c_i r_i of independent column residuals. */
double functional_var(const std::vector<double> &c, const std::vector<double> &r)
{
    double v = 0;
    for (size_t i = 0; i < r.size(); i++) v += c[i] * c[i] * r[i] * r[i];
    return v * (double)r.size() / std::max(1.0, (double)r.size() - 2.0);
}

/* ---- the clean-plate path ----
 *
 * Without a ball's coverage channel, the image minus the clean plate holds, at each pixel, the
 * exposure-weighted sum of (ball radiance - plate) over the instants the ball covered it, plus
 * the ball's moving shadow and its reflections in other balls. The ball's radiance is unknown
 * and not one colour (shading, highlight, number disc), so no pixel's coverage can be read off.
 * What is used instead:
 *   - shadow: a shadow on the cloth darkens the plate's own colour, so the difference is
 *     projected onto the plane orthogonal to the (smoothed) plate colour at each pixel; a
 *     shadow then drops out where its light has the colour of the rest of the illumination;
 *   - colour: the remaining 3-vector is read along the ball's mean difference colour (weighted
 *     by the predicted coverage), one signed number per pixel;
 *   - separation: only pixels within PLATE_BAND_PX of the ball's predicted coverage count, and a
 *     pixel in the bands of several moving balls is split in proportion to their predicted
 *     coverage (the balls at rest are in the plate and do not compete);
 *   - fit: the predicted time density is fitted to the column sums with the shift b and stretch
 *     k of the coverage path and, in addition, an amplitude linear along the path (A0 + A1 tau):
 *     the ball's contrast is a free scale, so only the shape of the profile (its ramps, a rest
 *     phase against the moving part) fixes the start and end. A streak with one end outside
 *     the image has no second ramp: k and the amplitude are then not separable and the fit
 *     says so through its uncertainty (or fails).
 * What does not drop out: the ball's contrast is not spread over its silhouette like coverage
 * (its column footprint is not a semi-ellipse); a footprint whose centroid along the path is off
 * the silhouette centre shifts start and end together. That is the systematic term
 * PLATE_SYS_FRAC (measured on the seed scene, docs/streak.md), added in quadrature. */
constexpr double PLATE_BAND_PX = 3.0;
constexpr double PLATE_FOUND_CHI2 = 25.0; /* below it, the ball is not in image - plate */
/* Seed scene (one light above the table centre): the footprint's centroid lies towards the light,
 * 0.07 px at x = 0 and 0.31, 0.49, 0.62-0.72 px at |x| = 0.2, 0.35, 0.41 m, i.e. up to 0.026 of
 * the ball's diameter (27-29 px); the length between two ends at different places inherits the
 * difference (0.69 px over x = 0 .. 0.41 m). Rounded up: */
constexpr double PLATE_SYS_FRAC = 0.03; /* of the ball's diameter, 1 sigma, start and end */
constexpr double PLATE_SYS_LEN_FRAC = 0.03; /* and the length */

struct plate_raster {
    cv::Mat cov;  /* CV_32F, approximate predicted coverage (1-px linear edge) */
    cv::Mat band; /* CV_8U, within PLATE_BAND_PX of some instant's silhouette */
};

plate_raster raster_prediction(const streak_prediction &p, int W, int H)
{
    plate_raster r;
    r.cov = cv::Mat::zeros(H, W, CV_32F);
    r.band = cv::Mat::zeros(H, W, CV_8U);
    const int n = p.nsamples, step = std::max(1, n / 256);
    int cnt = 0;
    for (int s = 0; s < n; s += step) cnt++;
    for (int s = 0; s < n; s += step) {
        const double *m = p.m[s], *q = p.q[s];
        double det = q[0] * q[2] - q[1] * q[1];
        if (!(det > 0)) continue;
        double rad = std::sqrt(std::sqrt(det));
        double hx = std::sqrt(q[0]) + PLATE_BAND_PX + 1.0, hy = std::sqrt(q[2]) + PLATE_BAND_PX + 1.0;
        int i0 = std::max(0, (int)std::floor(m[0] - hx)), i1 = std::min(W - 1, (int)std::ceil(m[0] + hx));
        int j0 = std::max(0, (int)std::floor(m[1] - hy)), j1 = std::min(H - 1, (int)std::ceil(m[1] + hy));
        for (int j = j0; j <= j1; j++) {
            float *cr = r.cov.ptr<float>(j);
            uint8_t *br = r.band.ptr<uint8_t>(j);
            double y = j + 0.5 - m[1];
            for (int i = i0; i <= i1; i++) {
                double x = i + 0.5 - m[0];
                double v = (q[2] * x * x - 2.0 * q[1] * x * y + q[0] * y * y) / det;
                double dist = (std::sqrt(v) - 1.0) * rad;
                if (dist >= PLATE_BAND_PX) continue;
                br[i] = 1;
                cr[i] += (float)(std::clamp(0.5 - dist, 0.0, 1.0) / cnt);
            }
        }
    }
    return r;
}

struct plate_fit_out {
    fit_out f;
    double a0 = 0, a1 = 0;
};

/* The predicted time density fitted to the column (row) sums of the plate signal, with a free
 * amplitude A0 + A1 tau_s (tau_s in [-1, 1] along the path) besides b and k. */
plate_fit_out plate_fit(const cv::Mat &sig, const streak_prediction &p, const double ax[2], const double o[2],
                        double mu)
{
    plate_fit_out out;
    fit_out &f = out.f;
    profile_frame pf;
    const bool usable = profile_frame_make(sig, p, ax, o, pf);
    f.d = pf.d;
    if (!usable) return out;
    const int d = pf.d, n = p.nsamples, best0 = pf.i0, best1 = pf.i1;
    const double nx[2] = {-ax[1], ax[0]};
    const std::vector<double> &us = pf.us, &ns = pf.ns, &hw = pf.hw, &w = pf.w;
    std::vector<double> tau((size_t)n);
    double span = 1.0;
    for (int s = 0; s < n; s++) span = std::max(span, std::fabs(us[(size_t)s] - mu));
    for (int s = 0; s < n; s++) tau[(size_t)s] = (us[(size_t)s] - mu) / span;
    f.i0 = best0;
    f.i1 = best1;
    const size_t m = (size_t)(best1 - best0 + 1);
    f.data = pf.sums;
    const auto cdf = semi_cdf;
    const auto pdf = semi_pdf;
    /* the (1 - x^2)^(3/2) kernel: the column footprint of a disc whose contrast falls off as
     * 1 - r^2 (s^3 against the semi-ellipse's s = sqrt(1 - x^2)); symmetric, so it changes the
     * footprint's width profile and not its centre */
    auto cdf3 = [](double v, double h) {
        if (v <= -h) return 0.0;
        if (v >= h) return 1.0;
        double x = v / h, r = std::sqrt(1 - x * x);
        return 0.5 + (x * (5 - 2 * x * x) * r + 3 * std::asin(x)) / (3 * PI);
    };
    auto pdf3 = [](double v, double h) {
        if (v <= -h || v >= h) return 0.0;
        double x = v / h, r = 1 - x * x;
        return 8.0 * r * std::sqrt(r) / (3 * PI * h);
    };
    /* parameters: b, k, A0, A1 (amplitude of the semi-ellipse kernel, linear along the path),
     * B0 (of the s^3 kernel) */
    constexpr int NP = 5;
    typedef cv::Vec<double, NP> vecp;
    typedef cv::Matx<double, NP, NP> matp;
    std::vector<vecp> J(m);
    auto model = [&](const vecp &x) {
        f.model.assign(m, 0.0);
        std::fill(J.begin(), J.end(), vecp::all(0.0));
        const double b = x[0], k = x[1], a0 = x[2], a1 = x[3], b0 = x[4];
        for (int s = 0; s < n; s++) {
            double ud = b + k * (us[(size_t)s] - mu);
            double c = o[d] + ud * ax[d] + ns[(size_t)s] * nx[d], h = hw[(size_t)s];
            int a = std::max(best0, (int)std::floor(c - h)), z = std::min(best1, (int)std::floor(c + h));
            if (z < a) continue;
            const double ws = w[(size_t)s], ts = tau[(size_t)s], amp = a0 + a1 * ts;
            double Fp = cdf((double)a - c, h), fp = pdf((double)a - c, h);
            double Gp = cdf3((double)a - c, h), gp = pdf3((double)a - c, h);
            for (int i = a; i <= z; i++) {
                double Fn = cdf((double)(i + 1) - c, h), fn = pdf((double)(i + 1) - c, h);
                double Gn = cdf3((double)(i + 1) - c, h), gn = pdf3((double)(i + 1) - c, h);
                size_t q = (size_t)(i - best0);
                double C = ws * (Fn - Fp), C3 = ws * (Gn - Gp);
                f.model[q] += amp * C + b0 * C3;
                double g = ws * (amp * (fp - fn) + b0 * (gp - gn)) * ax[d];
                J[q][0] += g;
                J[q][1] += g * (us[(size_t)s] - mu);
                J[q][2] += C;
                J[q][3] += C * ts;
                J[q][4] += C3;
                Fp = Fn;
                fp = fn;
                Gp = Gn;
                gp = gn;
            }
        }
    };
    vecp x = vecp::all(0.0);
    x[0] = mu;
    x[1] = 1.0;
    x[2] = 1.0;
    model(x);
    {
        double sc = 0, cc = 0;
        for (size_t q = 0; q < m; q++) {
            sc += f.data[q] * f.model[q];
            cc += f.model[q] * f.model[q];
        }
        if (!(cc > 0) || !(sc > 0)) return out;
        x[2] = sc / cc;
    }
    auto normal = [&](matp &A, vecp *rhs) {
        A = matp::zeros();
        if (rhs) *rhs = vecp::all(0.0);
        for (size_t q = 0; q < m; q++) {
            double r = f.data[q] - f.model[q];
            for (int u = 0; u < NP; u++) {
                if (rhs) (*rhs)[u] += J[q][u] * r;
                for (int v = 0; v < NP; v++) A(u, v) += J[q][u] * J[q][v];
            }
        }
    };
    matp A;
    bool converged = false;
    double damp = 1.0, prev_db = 0, prev_dk = 0;
    for (int it = 0; it < 80; it++) {
        model(x);
        vecp rhs;
        normal(A, &rhs);
        cv::Mat dxm;
        if (!cv::solve(cv::Mat(A), cv::Mat(rhs), dxm, cv::DECOMP_CHOLESKY)) return out;
        vecp dx;
        for (int u = 0; u < NP; u++) dx[u] = dxm.at<double>(u);
        double db = dx[0], dk = dx[1];
        double step = std::max(std::fabs(db), std::fabs(dk) * span);
        if (it > 0 && db * prev_db + dk * prev_dk * span * span < 0) damp *= 0.5;
        else damp = std::min(1.0, 2.0 * damp);
        double scale = std::min(damp, 2.0 / std::max(step, 1e-300));
        x += dx * scale;
        prev_db = db;
        prev_dk = dk;
        bool finite = true;
        for (int u = 0; u < NP; u++) finite = finite && std::isfinite(x[u]);
        if (!finite || x[1] <= 0) return out;
        if (step < 1e-3) {
            converged = true;
            break;
        }
    }
    if (!converged || m <= (size_t)NP) return out;
    model(x);
    normal(A, nullptr);
    cv::Mat Aim;
    if (cv::invert(cv::Mat(A), Aim, cv::DECOMP_CHOLESKY) == 0) return out;
    matp Ai;
    for (int u = 0; u < NP; u++)
        for (int v = 0; v < NP; v++) Ai(u, v) = Aim.at<double>(u, v);
    f.resid.resize(m);
    f.slope.resize(m);
    matp meat = matp::zeros();
    for (size_t q = 0; q < m; q++) {
        f.resid[q] = f.data[q] - f.model[q];
        f.slope[q] = -J[q][0] / ax[d];
        double r2 = f.resid[q] * f.resid[q];
        for (int u = 0; u < NP; u++)
            for (int v = 0; v < NP; v++) meat(u, v) += J[q][u] * J[q][v] * r2;
    }
    matp V = Ai * meat * Ai * ((double)m / (double)(m - NP));
    f.cov[0] = V(0, 0);
    f.cov[1] = V(0, 1);
    f.cov[2] = V(1, 1);
    const double b = x[0], k = x[1], a0 = x[2], a1 = x[3];
    f.b = b;
    f.k = k;
    f.ok = true;
    out.a0 = a0;
    out.a1 = a1;
    return out;
}

/* Length of the projected centre path over the whole shutter, px (the prediction's samples). */
double path_length_px(const streak_prediction &p)
{
    double L = 0.0;
    for (int k = 1; k < p.nsamples; k++) L += std::hypot(p.c[k][0] - p.c[k - 1][0], p.c[k][1] - p.c[k - 1][1]);
    return L;
}

struct ball_ctx {
    std::unique_ptr<streak_prediction> pred;
};

} // namespace

extern "C" const char *streak_flag_name(unsigned bit)
{
    switch (bit) {
    case STREAK_FLAG_OCCLUDED: return "occluded";
    case STREAK_FLAG_CURVED: return "curved";
    case STREAK_FLAG_LEAVES_FRAME: return "leaves_frame";
    case STREAK_FLAG_SATURATED: return "saturated";
    case STREAK_FLAG_NOT_FOUND: return "not_found";
    case STREAK_FLAG_SHORT: return "shorter_than_ball";
    case STREAK_FLAG_AT_REST: return "at_rest";
    case STREAK_FLAG_PARTLY_AT_REST: return "partly_at_rest";
    case STREAK_FLAG_CLIPPED: return "clipped";
    case STREAK_FLAG_FRAGMENTED: return "fragmented";
    case STREAK_FLAG_MASS_MISMATCH: return "mass_mismatch";
    case STREAK_FLAG_AXIS_MISMATCH: return "axis_mismatch";
    default: return nullptr;
    }
}

extern "C" const char *streak_verdict_name(streak_verdict v)
{
    return v == STREAK_PASS ? "pass" : v == STREAK_FAIL ? "fail" : "inconclusive";
}

extern "C" int streak_report_status(const streak_report *rep)
{
    bool verified = false;
    for (int i = 0; i < rep->nballs; i++) {
        if (rep->balls[i].verdict == STREAK_FAIL) return STREAK_STATUS_FAIL;
        /* a pass is only ever given to a moving streak (a ball at rest is inconclusive) */
        if (rep->balls[i].verdict == STREAK_PASS && !(rep->balls[i].flags & STREAK_FLAG_AT_REST)) verified = true;
    }
    return verified ? STREAK_STATUS_VERIFIED : STREAK_STATUS_NOTHING_VERIFIED;
}

extern "C" const char *streak_status_name(int status)
{
    return status == STREAK_STATUS_VERIFIED ? "verified" : status == STREAK_STATUS_FAIL ? "fail" : "nothing_verified";
}

extern "C" void streak_report_summary(const streak_report *rep, char *buf, size_t n)
{
    int npass = 0, nfail = 0, ninc = 0, nrest = 0;
    for (int i = 0; i < rep->nballs; i++) {
        const streak_result &r = rep->balls[i];
        if (r.verdict == STREAK_FAIL) nfail++;
        else if (r.flags & STREAK_FLAG_AT_REST) nrest++;
        else if (r.verdict == STREAK_PASS) npass++;
        else ninc++;
    }
    const int st = streak_report_status(rep);
    const char *what = st == STREAK_STATUS_VERIFIED ? "verified: every conclusive streak within tolerance"
                       : st == STREAK_STATUS_FAIL   ? "FAIL: some ball does not match the trajectory"
                                                    : "nothing verified: no moving streak is conclusive";
    snprintf(buf, n, "%d pass, %d fail, %d inconclusive, %d at rest: %s", npass, nfail, ninc, nrest, what);
}

static int streak_analyse_impl(const scene *s, const image_io_image *img, const streak_options *opt,
                               streak_report *rep, char *err, size_t errlen)
{
    memset(rep, 0, sizeof *rep);
    if (img->width != s->camera.width || img->height != s->camera.height) {
        snprintf(err, errlen, "image is %dx%d but the scene camera is %dx%d", img->width,
                 img->height, s->camera.width, s->camera.height);
        return -1;
    }
    const int W = img->width, H = img->height;
    const double tol = opt->tolerance;
    rep->width = W;
    rep->height = H;
    rep->open = opt->open;
    rep->shutter = opt->shutter;
    rep->tolerance = tol;
    rep->curve = opt->curve.kind;
    rep->readout = opt->rolling.readout;
    rep->nballs = s->nballs;

    std::vector<ball_ctx> balls((size_t)s->nballs);
    for (int i = 0; i < s->nballs; i++) {
        balls[(size_t)i].pred.reset(new streak_prediction);
        if (streak_predict(s, i, opt, balls[(size_t)i].pred.get(), err, errlen) != 0) return -1;
    }

    /* ---- clean plate: the difference with the plate's own colour projected out (shadows), and
     * the predicted coverage of every ball the plate lacks (those whose centre moves) ---- */
    const image_io_image *plate = opt->plate;
    cv::Mat dperp;
    std::vector<plate_raster> rasters((size_t)s->nballs);
    std::vector<char> in_plate((size_t)s->nballs, 1);
    double plate_noise_var[3] = {0, 0, 0};
    if (plate) {
        if (plate->width != W || plate->height != H) {
            snprintf(err, errlen, "the clean plate is %dx%d but the image is %dx%d", plate->width, plate->height, W, H);
            return -1;
        }
        cv::Mat I(H, W, CV_32FC3, const_cast<float *>(img->rgb)), P(H, W, CV_32FC3, const_cast<float *>(plate->rgb));
        cv::Mat Pb;
        cv::blur(P, Pb, cv::Size(5, 5));
        dperp = I - P;
        for (int j = 0; j < H; j++) {
            cv::Vec3f *dr = dperp.ptr<cv::Vec3f>(j);
            const cv::Vec3f *pr = Pb.ptr<cv::Vec3f>(j);
            for (int i = 0; i < W; i++) {
                double pn = std::sqrt((double)pr[i].dot(pr[i]));
                if (!(pn > 1e-6)) continue;
                cv::Vec3d u(pr[i][0] / pn, pr[i][1] / pn, pr[i][2] / pn), dv(dr[i][0], dr[i][1], dr[i][2]);
                double a = dv.dot(u);
                dr[i] = cv::Vec3f((float)(dv[0] - a * u[0]), (float)(dv[1] - a * u[1]), (float)(dv[2] - a * u[2]));
            }
        }
        for (int i = 0; i < s->nballs; i++) {
            const streak_prediction &p = *balls[(size_t)i].pred;
            for (int k = 1; k < p.nsamples; k++)
                if (p.c[k][0] != p.c[0][0] || p.c[k][1] != p.c[0][1]) {
                    in_plate[(size_t)i] = 0;
                    break;
                }
            if (!in_plate[(size_t)i]) rasters[(size_t)i] = raster_prediction(p, W, H);
        }
        /* the noise of image - plate per colour channel, where no moving ball can be: for the
         * test whether a moving ball is in the image at all */
        double n = 0;
        for (int j = 0; j < H; j++)
            for (int i = 0; i < W; i++) {
                bool band = false;
                for (int b = 0; b < s->nballs && !band; b++)
                    band = !in_plate[(size_t)b] && rasters[(size_t)b].band.at<uint8_t>(j, i);
                if (band) continue;
                const cv::Vec3f &dv = dperp.at<cv::Vec3f>(j, i);
                for (int c = 0; c < 3; c++) plate_noise_var[c] += (double)dv[c] * dv[c];
                n++;
            }
        for (int c = 0; c < 3; c++) plate_noise_var[c] = n > 0 ? plate_noise_var[c] / n : 0.0;
    }

    bool any_coverage = false; /* the image carries the renderer's coverage of some ball */
    for (int i = 0; i < img->nextra && !any_coverage; i++)
        any_coverage = strncmp(img->extra[i].name, "cov.", 4) == 0;

    for (int bi = 0; bi < s->nballs; bi++) {
        const scene_ball *ball = &s->balls[bi];
        const streak_prediction &p = *balls[(size_t)bi].pred;
        streak_result *r = &rep->balls[bi];
        r->ball = ball->number;
        r->expected = p.geom;
        r->t0 = p.t0;
        r->t1 = p.t1;
        r->method = "none";
        r->error_px = NAN;
        unsigned flags = 0;
        const double *pa = p.axis;
        auto finish = [&](streak_verdict v, unsigned fl, const char *fmt, auto... args) {
            r->flags = fl;
            r->verdict = v;
            snprintf(r->reason, sizeof r->reason, fmt, args...);
        };

        /* ---- flags from the prediction ---- */
        const bool at_rest = p.moving_fraction <= 0.0;
        if (at_rest) flags |= STREAK_FLAG_AT_REST;
        else if (p.moving_fraction < 1.0 - 1e-9) flags |= STREAK_FLAG_PARTLY_AT_REST;
        if (p.geom.length < p.diameter && !at_rest) flags |= STREAK_FLAG_SHORT;
        if (p.max_deviation > 0.25) flags |= STREAK_FLAG_CURVED;
        if (p.clipped) {
            flags |= STREAK_FLAG_CLIPPED;
            /* nothing left to measure: the ball is never wholly inside, or it is but does not
             * move while it is */
            if (p.t1 <= p.t0 || (!at_rest && !(p.geom.length > 0.0))) flags |= STREAK_FLAG_LEAVES_FRAME;
        }
        for (int bj = 0; bj < s->nballs; bj++) {
            if (bj == bi) continue;
            const streak_prediction &o = *balls[(size_t)bj].pred;
            /* two balls at rest look the same at every instant: one check is enough */
            int kmax = std::min(p.nsamples, o.nsamples);
            if (p.moving_fraction <= 0.0 && o.moving_fraction <= 0.0) kmax = std::min(kmax, 1);
            for (int k = 0; k < kmax; k++) {
                if (o.depth[k] >= p.depth[k]) continue;
                double ri = std::sqrt(std::max(p.q[k][0], p.q[k][2])) * 1.5;
                double rj = std::sqrt(std::max(o.q[k][0], o.q[k][2])) * 1.5;
                double d = std::hypot(p.m[k][0] - o.m[k][0], p.m[k][1] - o.m[k][1]);
                if (d < ri + rj) {
                    /* the bounding discs overlap: check the ellipses by sampling the nearer one's
                     * outline against the farther one's interior */
                    const double *qi = p.q[k], *qj = o.q[k];
                    double det = qi[0] * qi[2] - qi[1] * qi[1];
                    double L[2][2]; /* Q_j^(1/2) via Cholesky */
                    L[0][0] = std::sqrt(qj[0]);
                    L[1][0] = qj[1] / L[0][0];
                    L[1][1] = std::sqrt(std::max(0.0, qj[2] - L[1][0] * L[1][0]));
                    bool hit = false;
                    for (int a = 0; a < 64 && !hit; a++) {
                        for (double rr : {1.0, 0.5, 0.0}) {
                            double c = std::cos(a * PI / 32) * rr, sn = std::sin(a * PI / 32) * rr;
                            double x = o.m[k][0] + L[0][0] * c - p.m[k][0];
                            double y = o.m[k][1] + L[1][0] * c + L[1][1] * sn - p.m[k][1];
                            double v = (qi[2] * x * x - 2 * qi[1] * x * y + qi[0] * y * y) / det;
                            if (v < 1.0) {
                                hit = true;
                                break;
                            }
                        }
                    }
                    if (hit) {
                        flags |= STREAK_FLAG_OCCLUDED;
                        break;
                    }
                }
            }
        }

        /* ---- the contract: a ball that the trajectory puts in the frame, unoccluded, and that
         * moves by more than a pixel during the exposure must be found; not finding it is a
         * fail, not "inconclusive". (In the coverage path a ball at rest in the frame too: its
         * position is checked.) Its visible part is the predicted coverage inside the image. ---- */
        const double path = path_length_px(p);
        double visible = -1.0; /* px^2, computed when needed */
        auto must_be_found = [&](bool by_plate) {
            if (flags & STREAK_FLAG_OCCLUDED) return false;
            if (!(path > CONTRACT_MIN_PATH_PX) && !(at_rest && !by_plate)) return false;
            if (visible < 0.0)
                visible = cv::sum(plate && !in_plate[(size_t)bi] ? rasters[(size_t)bi].cov : raster_prediction(p, W, H).cov)[0];
            return visible >= CONTRACT_MIN_VISIBLE_PX2;
        };

        /* ---- coverage ---- */
        char chan[32];
        snprintf(chan, sizeof chan, "cov.%d", ball->number);
        const float *cov = image_io_find_channel(img, chan);
        if (!cov && !plate) {
            if (any_coverage && must_be_found(false))
                finish(STREAK_FAIL, flags | STREAK_FLAG_NOT_FOUND,
                       "not_found: the image has coverage channels but no %s, and the trajectory puts ball %d in the "
                       "frame (%.0f px^2 of it, moving %.1f px)", chan, ball->number, visible, path);
            else
                finish(STREAK_INCONCLUSIVE, flags | STREAK_FLAG_NOT_FOUND,
                       "not_found: the image has no %s channel (render with --aov coverage, or give --plate)", chan);
            continue;
        }
        cv::Mat alpha;
        const bool from_plate = !cov;
        r->from_plate = from_plate;
        if (from_plate && in_plate[(size_t)bi]) {
            /* at rest all exposure: the plate holds it too, there is nothing to measure */
            finish(STREAK_INCONCLUSIVE, flags | STREAK_FLAG_AT_REST,
                   "at_rest for the whole exposure: no streak; the clean plate holds the ball too, so its position "
                   "is not checked (no %s channel)", chan);
            continue;
        }
        if (from_plate) {
            /* the plate signal: a signed number per pixel, zero outside the ball's band */
            const plate_raster &rb = rasters[(size_t)bi];
            alpha = cv::Mat::zeros(H, W, CV_32F);
            cv::Mat omega = cv::Mat::zeros(H, W, CV_32F);
            cv::Vec3d colour(0, 0, 0);
            for (int j = 0; j < H; j++)
                for (int i = 0; i < W; i++) {
                    if (!rb.band.at<uint8_t>(j, i)) continue;
                    double sa = 0;
                    int nb = 0;
                    for (int bj = 0; bj < s->nballs; bj++)
                        if (!in_plate[(size_t)bj] && rasters[(size_t)bj].band.at<uint8_t>(j, i)) {
                            sa += rasters[(size_t)bj].cov.at<float>(j, i);
                            nb++;
                        }
                    double om = sa > 0 ? rb.cov.at<float>(j, i) / sa : 1.0 / nb;
                    omega.at<float>(j, i) = (float)om;
                    const cv::Vec3f &dv = dperp.at<cv::Vec3f>(j, i);
                    colour += cv::Vec3d(dv[0], dv[1], dv[2]) * (om * rb.cov.at<float>(j, i));
                }
            double cn = std::sqrt(colour.dot(colour));
            if (cn > 0) colour /= cn;
            long clip = 0, inside = 0;
            for (int j = 0; j < H; j++)
                for (int i = 0; i < W; i++) {
                    float om = omega.at<float>(j, i);
                    if (om == 0.0f) continue;
                    const cv::Vec3f &dv = dperp.at<cv::Vec3f>(j, i);
                    alpha.at<float>(j, i) = (float)(om * (colour[0] * dv[0] + colour[1] * dv[1] + colour[2] * dv[2]));
                    if (rb.cov.at<float>(j, i) > 0.0f) {
                        inside++;
                        const float *a = &img->rgb[3 * ((size_t)j * W + i)], *b = &plate->rgb[3 * ((size_t)j * W + i)];
                        /* full scale of an 8-bit file (decoded exactly to 1): clipped radiance */
                        if (a[0] == 1.0f || a[1] == 1.0f || a[2] == 1.0f || b[0] == 1.0f || b[1] == 1.0f || b[2] == 1.0f)
                            clip++;
                    }
                }
            if (clip > 0 && clip * 100 > inside) flags |= STREAK_FLAG_SATURATED;
            /* Is the ball there at all? The difference filtered with the predicted coverage w,
             * per channel T_c = sum w d_c, is N(0, sum w^2 var_c) where image and plate differ
             * only by noise: chi^2 = sum_c T_c^2 / (sum w^2 var_c) with 3 degrees of freedom.
             * A ball in the frame gives chi^2 of 1e4 and more (seed scene, 16 spp); below 25
             * (beyond the 1e-4 quantile of chi^2_3 is 21) it is not found. */
            if (must_be_found(true)) {
                double T[3] = {0, 0, 0}, w2 = 0;
                for (int j = 0; j < H; j++)
                    for (int i = 0; i < W; i++) {
                        const double w = rb.cov.at<float>(j, i);
                        if (w == 0.0) continue;
                        const cv::Vec3f &dv = dperp.at<cv::Vec3f>(j, i);
                        for (int c = 0; c < 3; c++) T[c] += w * dv[c];
                        w2 += w * w;
                    }
                double chi2 = 0;
                bool any = false;
                for (int c = 0; c < 3; c++) {
                    any = any || T[c] != 0.0;
                    if (T[c] != 0.0) chi2 += plate_noise_var[c] > 0 ? T[c] * T[c] / (w2 * plate_noise_var[c]) : INFINITY;
                }
                if (any && chi2 < PLATE_FOUND_CHI2) {
                    finish(STREAK_FAIL, flags | STREAK_FLAG_NOT_FOUND,
                           "not_found: ball %d is predicted in the frame (%.0f px^2, moving %.1f px); image - plate "
                           "is only noise there (chi^2 %.1f < %.0f)",
                           ball->number, visible, path, chi2, PLATE_FOUND_CHI2);
                    continue;
                }
            }
        } else {
            alpha = cv::Mat(H, W, CV_32F, const_cast<float *>(cov)).clone();
            cv::max(alpha, 0.0, alpha);
            if (cv::checkRange(alpha, true, nullptr, 0.0, 1.0 + 1e-5) == false) flags |= STREAK_FLAG_SATURATED;
        }
        cv::Mat mask = from_plate ? (rasters[(size_t)bi].cov > 0.0f) : (alpha > 1e-4f);
        cv::Mat labels, stats, cents;
        int ncomp = cv::connectedComponentsWithStats(mask, labels, stats, cents, 8, CV_32S);
        std::vector<double> cmass((size_t)ncomp, 0.0);
        for (int j = 0; j < H; j++)
            for (int i = 0; i < W; i++) cmass[(size_t)labels.at<int>(j, i)] += alpha.at<float>(j, i);
        double total = 0;
        for (int c = 1; c < ncomp; c++) total += cmass[(size_t)c];
        int significant = 0;
        for (int c = 1; c < ncomp; c++)
            if (cmass[(size_t)c] >= std::max(1.0, 0.01 * total)) significant++;
        if (significant > 1 && !from_plate) flags |= STREAK_FLAG_FRAGMENTED;
        if (total <= 0.0) {
            if (must_be_found(from_plate))
                finish(STREAK_FAIL, flags | STREAK_FLAG_NOT_FOUND,
                       "not_found: the trajectory puts ball %d in the frame (%.0f px^2 of it, moving %.1f px) but the "
                       "image has %s", ball->number, visible, path,
                       from_plate ? "no difference from the clean plate there" : "no coverage of it");
            else if (flags & STREAK_FLAG_LEAVES_FRAME) /* as predicted: outside the image */
                finish(STREAK_INCONCLUSIVE, flags, "leaves_frame: ball %d is outside the image during the exposure",
                       ball->number);
            else if (from_plate)
                finish(STREAK_INCONCLUSIVE, flags | STREAK_FLAG_NOT_FOUND,
                       "not_found: the image does not differ from the clean plate where ball %d is predicted", ball->number);
            else
                finish(STREAK_INCONCLUSIVE, flags | STREAK_FLAG_NOT_FOUND, "not_found: no coverage of ball %d in the image",
                       ball->number);
            continue;
        }
        cv::Rect roi = cv::boundingRect(mask);

        /* ---- moments ---- */
        moments2 mm = image_moments(alpha);
        streak_geom *g = &r->measured;
        g->area = mm.m0;
        g->centroid[0] = mm.cx;
        g->centroid[1] = mm.cy;
        g->cov[0] = mm.xx - PIXEL_VAR;
        g->cov[1] = mm.xy;
        g->cov[2] = mm.yy - PIXEL_VAR;
        g->bbox[0] = roi.x;
        g->bbox[1] = roi.y;
        g->bbox[2] = roi.x + roi.width;
        g->bbox[3] = roi.y + roi.height;
        if (!from_plate && !p.clipped && std::fabs(mm.m0 - p.geom.area) > 0.03 * p.geom.area)
            flags |= STREAK_FLAG_MASS_MISMATCH;
        if (from_plate) { /* signal units, not pixels of coverage: no area or spread to report */
            g->area = NAN;
            g->cov[0] = g->cov[1] = g->cov[2] = NAN;
        }

        /* axis: principal direction of the measured covariance when elongated */
        double tr = g->cov[0] + g->cov[2], dt = g->cov[0] * g->cov[2] - g->cov[1] * g->cov[1];
        double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - dt));
        double l1 = 0.5 * tr + disc, l2 = 0.5 * tr - disc;
        double ax[2] = {pa[0], pa[1]};
        if (!at_rest && !from_plate && l1 - l2 > 0.5) {
            double ex = g->cov[1], ey = l1 - g->cov[0];
            if (std::hypot(ex, ey) < 1e-12) {
                ex = l1 - g->cov[2];
                ey = g->cov[1];
            }
            double nrm = std::hypot(ex, ey);
            ex /= nrm;
            ey /= nrm;
            if (ex * pa[0] + ey * pa[1] < 0) {
                ex = -ex;
                ey = -ey;
            }
            if (std::fabs(ex * pa[1] - ey * pa[0]) > std::sin(2.0 * PI / 180.0)) flags |= STREAK_FLAG_AXIS_MISMATCH;
            /* the measured axis only where it is well defined (long streak, not clipped);
             * otherwise the predicted one, which a wrong trajectory cannot exploit: the
             * profile along it then simply disagrees */
            if (!p.clipped && p.geom.length > p.diameter) {
                ax[0] = ex;
                ax[1] = ey;
            }
        }
        r->axis[0] = ax[0];
        r->axis[1] = ax[1];
        const double nx[2] = {-ax[1], ax[0]};
        /* origin of the fits: the measured centroid, or on the plate signal (whose centroid is
         * the ball's contrast's, not its coverage's) the predicted one */
        const double *cp = p.geom.centroid, *cm = from_plate ? cp : g->centroid;

        /* ---- a ball at rest for the whole exposure: no streak; check its position ---- */
        if (at_rest) {
            r->method = "position";
            if (from_plate) {
                r->method = "none";
                finish(STREAK_INCONCLUSIVE, flags, "at_rest while in the image: no streak; the plate signal gives no "
                       "position check (no %s channel)", chan);
                continue;
            }
            if (p.clipped || (flags & STREAK_FLAGS_UNRELIABLE)) {
                finish(STREAK_INCONCLUSIVE, flags, "at_rest, %s: no streak to measure",
                       flags_text(flags & ~STREAK_FLAG_AT_REST, STREAK_FLAGS_UNRELIABLE | STREAK_FLAG_CLIPPED).c_str());
                continue;
            }
            double de = std::hypot(cm[0] - cp[0], cm[1] - cp[1]);
            /* equivalent length of the measured excess second moment (a uniform streak) */
            double tr_p = p.geom.cov[0] + p.geom.cov[2];
            double dt_p = p.geom.cov[0] * p.geom.cov[2] - p.geom.cov[1] * p.geom.cov[1];
            double l1_p = 0.5 * tr_p + std::sqrt(std::max(0.0, 0.25 * tr_p * tr_p - dt_p));
            double ex = std::max(0.0, l1 - l1_p);
            double leq = std::sqrt(12.0 * ex);
            for (int d = 0; d < 2; d++) {
                g->start[d] = g->end[d] = cm[d] + (p.geom.start[d] - cp[d]);
            }
            g->length = leq;
            r->error_px = de;
            r->sigma_px = REST_POSITION_SIGMA;
            if (de > tol + 3.0 * REST_POSITION_SIGMA)
                finish(STREAK_FAIL, flags, "predicted at rest, but its centre is %.2f px off the predicted position", de);
            else if (leq > REST_MOTION_PX)
                finish(STREAK_FAIL, flags, "predicted at rest, but its coverage is spread like a %.1f px streak", leq);
            else
                finish(STREAK_INCONCLUSIVE, flags, "at_rest for the whole exposure: no streak to measure "
                       "(centre within %.2f px of the predicted position)", de);
            continue;
        }
        if (flags & STREAK_FLAGS_UNRELIABLE) {
            std::string why = flags_text(flags, STREAK_FLAGS_UNRELIABLE);
            if (flags & STREAK_FLAG_CURVED)
                finish(STREAK_INCONCLUSIVE, flags, "%s: the centre path bends %.2f px off its chord within the exposure",
                       why.c_str(), p.max_deviation);
            else if (flags & STREAK_FLAG_LEAVES_FRAME)
                finish(STREAK_INCONCLUSIVE, flags, "%s: the ball is never wholly inside the image while it moves",
                       why.c_str());
            else
                finish(STREAK_INCONCLUSIVE, flags, "%s", why.c_str());
            continue;
        }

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
        double var_m = quad(ax, g->cov[0], g->cov[1], g->cov[2]);
        /* measured position of a predicted point x under stretch k about the centroids */
        auto map = [&](const double x[2], double k, double out[2]) {
            double du = (x[0] - cp[0]) * ax[0] + (x[1] - cp[1]) * ax[1];
            double dn = (x[0] - cp[0]) * nx[0] + (x[1] - cp[1]) * nx[1];
            out[0] = cm[0] + k * du * ax[0] + dn * nx[0];
            out[1] = cm[1] + k * du * ax[1] + dn * nx[1];
        };

        /* ---- profile: the predicted time density fitted to the visible coverage ---- */
        double ra = 0.5 * p.diameter;
        double pc_u = (cp[0] - cm[0]) * ax[0] + (cp[1] - cm[1]) * ax[1];
        fit_out fit;
        if (from_plate) fit = plate_fit(alpha, p, ax, cm, pc_u).f;
        else fit = marginal_fit(alpha, p, ax, cm, pc_u);
        if (fit.ok) {
            auto mapf = [&](const double x[2], double out[2]) {
                double u = (x[0] - cm[0]) * ax[0] + (x[1] - cm[1]) * ax[1];
                double dn = (x[0] - cp[0]) * nx[0] + (x[1] - cp[1]) * nx[1];
                double um = fit.b + fit.k * (u - pc_u);
                out[0] = cm[0] + um * ax[0] + dn * nx[0];
                out[1] = cm[1] + um * ax[1] + dn * nx[1];
            };
            double st[2], en[2];
            mapf(p.geom.start, st);
            mapf(p.geom.end, en);
            set_method(&r->profile, st, en, fit.k * p.geom.length, p.geom);
            /* 1-sigma of start, end and length from the fit's covariance */
            double sig = p.geom.length * std::sqrt(std::max(0.0, fit.cov[2]));
            /* on the plate signal: plus the systematic terms (quadrature) */
            const double sys_end = from_plate ? PLATE_SYS_FRAC * p.diameter : 0.0;
            if (from_plate) sig = std::hypot(sig, PLATE_SYS_LEN_FRAC * p.diameter);
            for (const double *x : {p.geom.start, p.geom.end}) {
                double dd = (x[0] - cm[0]) * ax[0] + (x[1] - cm[1]) * ax[1] - pc_u;
                double se = std::sqrt(std::max(0.0, fit.cov[0] + 2 * dd * fit.cov[1] + dd * dd * fit.cov[2]));
                sig = std::max(sig, from_plate ? std::hypot(se, sys_end) : se);
            }
            r->profile.sigma = sig * SIGMA_SCALE;
        }

        /* ---- moments (whole streak in the image) ---- */
        if (!from_plate && !p.clipped && var_c > 1e-6) {
            double k = std::sqrt(std::max(0.0, var_m - sil) / var_c);
            double st[2], en[2];
            map(p.geom.start, k, st);
            map(p.geom.end, k, en);
            set_method(&r->moments, st, en, k * p.geom.length, p.geom);
            if (fit.ok && k > 0) {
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
                double du_s = (p.geom.start[0] - cp[0]) * ax[0] + (p.geom.start[1] - cp[1]) * ax[1];
                double du_e = (p.geom.end[0] - cp[0]) * ax[0] + (p.geom.end[1] - cp[1]) * ax[1];
                double a2 = ax[d] * ax[d], sig = 0;
                std::vector<double> c(m);
                for (int which = 0; which < 3; which++) {
                    for (size_t q = 0; q < m; q++) {
                        double x = fit.i0 + (double)q + 0.5 - mu;
                        double dvar = (x * x - var) / M / a2, dmu = x / M / std::fabs(ax[d]);
                        double dk = dvar / (2.0 * k * var_c);
                        c[q] = which == 0 ? p.geom.length * dk : dmu + (which == 1 ? du_s : du_e) * dk;
                    }
                    sig = std::max(sig, std::sqrt(functional_var(c, fit.resid)));
                }
                r->moments.sigma = sig * SIGMA_SCALE;
            }
        }

        /* ---- crossings (fully moving at constant speed, longer than the ball, in frame) ---- */
        /* (a box shutter of a global-shutter camera only: the 50% crossings are the ends there) */
        bool cross_ok = !from_plate && !p.clipped && !(flags & STREAK_FLAG_PARTLY_AT_REST) &&
                        p.geom.length > p.diameter + 2.0 && p.speed_ratio < 1.30 && opt->curve.kind == SHUTTER_BOX &&
                        !(opt->rolling.readout > 0.0);
        profile pr;
        if (cross_ok) pr = make_profile(alpha, cm, ax, roi);
        if (cross_ok && !pr.p.empty()) {
            /* global plateau: median over the middle half of the support */
            size_t first = 0, last = pr.p.size() - 1;
            while (first < last && pr.p[first] <= 0) first++;
            while (last > first && pr.p[last] <= 0) last--;
            std::vector<double> mid(pr.p.begin() + (long)(first + (last - first) / 4),
                                    pr.p.begin() + (long)(first + 3 * (last - first) / 4) + 1);
            std::nth_element(mid.begin(), mid.begin() + (long)mid.size() / 2, mid.end());
            double hg = mid[mid.size() / 2];
            double us = crossing(pr, 0.5 * hg, (long)first - 1, +1);
            double ue = crossing(pr, 0.5 * hg, (long)last + 1, -1);
            double plen = p.geom.length - p.diameter; /* plateau length */
            double wwin = std::clamp(plen / 3.0, 1.0, 8.0);
            double hs = hg, he = hg;
            for (int it = 0; it < 2 && std::isfinite(us) && std::isfinite(ue); it++) {
                hs = mean_over(pr, us + ra + 0.75, us + ra + 0.75 + wwin);
                he = mean_over(pr, ue - ra - 0.75 - wwin, ue - ra - 0.75);
                if (!std::isfinite(hs) || !std::isfinite(he)) break;
                us = crossing(pr, 0.5 * hs, index_of(pr, us - ra - 2.0), +1);
                ue = crossing(pr, 0.5 * he, index_of(pr, ue + ra + 2.0), -1);
            }
            if (std::isfinite(us) && std::isfinite(ue)) {
                double m0[2], c0[2], m1[2], c1[2];
                ellipse_at(s, ball, p.t0, m0, c0);
                ellipse_at(s, ball, p.t1, m1, c1);
                double off0 = (c0[0] - m0[0]) * ax[0] + (c0[1] - m0[1]) * ax[1];
                double off1 = (c1[0] - m1[0]) * ax[0] + (c1[1] - m1[1]) * ax[1];
                double n0 = (p.geom.start[0] - cp[0]) * nx[0] + (p.geom.start[1] - cp[1]) * nx[1];
                double n1 = (p.geom.end[0] - cp[0]) * nx[0] + (p.geom.end[1] - cp[1]) * nx[1];
                double st[2], en[2];
                for (int d = 0; d < 2; d++) {
                    st[d] = cm[d] + (us + off0) * ax[d] + n0 * nx[d];
                    en[d] = cm[d] + (ue + off1) * ax[d] + n1 * nx[d];
                    r->cross_pos[0][d] = cm[d] + us * ax[d] + n0 * nx[d];
                    r->cross_pos[1][d] = cm[d] + ue * ax[d] + n1 * nx[d];
                }
                set_method(&r->crossings, st, en, std::hypot(en[0] - st[0], en[1] - st[1]), p.geom);
                if (fit.ok) {
                    /* a crossing moves by the noise of the coverage there over the slope of
                     * the profile: both from the fit's columns around it */
                    double s2[2];
                    const double *cr[2] = {r->cross_pos[0], r->cross_pos[1]};
                    for (int ee = 0; ee < 2; ee++) {
                        long ic = (long)std::floor(cr[ee][fit.d]) - fit.i0;
                        double rr = 0, sl = 0;
                        int nr = 0;
                        for (long q = ic - 1; q <= ic + 1; q++)
                            if (q >= 0 && q < (long)fit.resid.size()) {
                                rr += fit.resid[(size_t)q] * fit.resid[(size_t)q];
                                sl += std::fabs(fit.slope[(size_t)q]);
                                nr++;
                            }
                        /* the 50% level is interpolated between neighbouring columns: about one
                         * column's noise; the slope per px along the axis */
                        double sp = nr ? rr / nr : 0.0, slope = nr ? sl / nr * std::fabs(ax[fit.d]) : 0.0;
                        s2[ee] = slope > 0 ? sp / (slope * slope) : 1e6;
                    }
                    r->crossings.sigma = SIGMA_SCALE * std::sqrt(std::max({s2[0], s2[1], s2[0] + s2[1]}));
                }
            }
        }

        /* ---- shear (streak_camera.cpp): what a rolling shutter does to a moving ball ---- */
        if (!from_plate && !p.clipped) {
            streak_shear_out sh = streak_shear(alpha, p);
            if (sh.ok) {
                r->shear_expected = sh.expected;
                r->shear_measured = sh.measured;
                r->shear.applicable = 1;
                r->shear.error = std::fabs(sh.measured - sh.expected) * ra;
                r->shear.sigma = sh.sigma * ra * SIGMA_SCALE;
                r->shear.start[0] = r->shear.start[1] = r->shear.end[0] = r->shear.end[1] = NAN;
                r->shear.length = NAN;
            }
        }

        /* ---- choose, verdict ---- */
        /* Every applicable method must agree with the trajectory; the most precise one decides
         * a pass and gives the reported numbers. A method without an uncertainty estimate (the
         * fit failed) is only a cross-check for gross errors. */
        const streak_method *primary = nullptr;
        const char *names[3] = {"crossings", "moments", from_plate ? "plate_profile" : "profile"};
        const streak_method *ms[3] = {&r->crossings, &r->moments, &r->profile};
        bool any_fail = false;
        const char *fail_name = nullptr;
        const streak_method *fail_m = nullptr;
        for (int q = 0; q < 3; q++) {
            const streak_method *m = ms[q];
            if (!m->applicable) continue;
            double sg = m->sigma > 0 ? m->sigma : tol;
            if (m->error > tol + 3.0 * sg && !any_fail) {
                any_fail = true;
                fail_name = names[q];
                fail_m = m;
            }
            if (m->sigma > 0 && (!primary || m->sigma < primary->sigma)) {
                primary = m;
                r->method = names[q];
            }
        }
        /* the shear only checks: it has no start or end to report */
        if (r->shear.applicable && !any_fail && r->shear.error > tol + 3.0 * r->shear.sigma) {
            any_fail = true;
            fail_name = "shear";
            fail_m = &r->shear;
        }
        if (!primary && any_fail) {
            primary = fail_m;
            r->method = fail_name;
        }
        if (primary) {
            r->error_px = primary->error;
            r->sigma_px = primary->sigma;
            g->start[0] = primary->start[0];
            g->start[1] = primary->start[1];
            g->end[0] = primary->end[0];
            g->end[1] = primary->end[1];
            g->length = primary->length;
        }
        /* on the plate signal, a streak cut by the image border while the ball moves has a
         * single ramp: with the amplitude free nothing but photometry fixes its length, so no
         * verdict either way (the fit's numbers are still reported) */
        bool cut_moving = false;
        if (from_plate && p.clipped) {
            const double close = opt->open + opt->shutter;
            for (int q = 0; q + 1 < p.nsamples; q++) {
                bool moving = p.c[q + 1][0] != p.c[q][0] || p.c[q + 1][1] != p.c[q][1];
                if (!moving) continue;
                if ((p.t0 > opt->open + 1e-12 && p.t[q] <= p.t0 && p.t[q + 1] >= p.t0) ||
                    (p.t1 < close - 1e-12 && p.t[q] <= p.t1 && p.t[q + 1] >= p.t1))
                    cut_moving = true;
            }
        }
        if (cut_moving) {
            const bool enters = p.t0 > opt->open + 1e-12, leaves = p.t1 < opt->open + opt->shutter - 1e-12;
            finish(STREAK_INCONCLUSIVE, flags | STREAK_FLAG_LEAVES_FRAME,
                   "leaves_frame: %s the image while moving; with a free amplitude the visible part does not fix "
                   "the length (plate_profile %.1f px)",
                   enters && leaves ? "enters and leaves" : enters ? "enters" : "leaves",
                   r->profile.applicable ? r->profile.length : NAN);
        } else if (any_fail) {
            r->method = fail_name;
            r->error_px = fail_m->error;
            r->sigma_px = fail_m->sigma;
            finish(STREAK_FAIL, flags, "off by %.2f +- %.2f px (%s; tolerance %.2f px)", fail_m->error,
                   fail_m->sigma, fail_name, tol);
        } else if (!primary) {
            finish(STREAK_INCONCLUSIVE, flags | (p.clipped ? (unsigned)STREAK_FLAG_LEAVES_FRAME : 0u), "%s",
                   p.clipped ? (from_plate ? "leaves_frame: the plate_profile fit on the visible part failed (with a free "
                                             "amplitude the length needs both ends of the streak, or a rest phase, in the frame)"
                                           : "leaves_frame: the profile fit on the visible part failed (too little of it, or too noisy)")
                             : from_plate ? "the plate_profile fit failed (too noisy, or too little contrast against the plate)"
                                          : "the profile fit failed (too noisy) and no other method applies");
        } else if (primary->error > tol || 3.0 * primary->sigma > tol) {
            /* too imprecise to pass, not clearly wrong */
            const bool enters = p.t0 > opt->open + 1e-12, leaves = p.t1 < opt->open + opt->shutter - 1e-12;
            const char *why = "measurement uncertainty";
            if (p.clipped) {
                flags |= STREAK_FLAG_LEAVES_FRAME;
                why = enters && leaves ? "leaves_frame: enters and leaves the image during the exposure"
                      : enters         ? "leaves_frame: enters the image during the exposure"
                                       : "leaves_frame: leaves the image during the exposure";
            }
            finish(STREAK_INCONCLUSIVE, flags, "%s; %s fixes it to +-%.2f px, a verdict needs 3 sigma <= %.2f px (off by %.2f px)",
                   why, r->method, primary->sigma, tol, primary->error);
        } else {
            finish(STREAK_PASS, flags, "within %.2f +- %.2f px (%s)", primary->error, primary->sigma, r->method);
        }
    }
    return 0;
}

/* No C++ exception crosses the C interface: a std::bad_alloc from a container becomes
 * ST_NOMEM. */
template <class F> static int streak_guard(char *err, size_t errlen, F &&f)
{
    try {
        return f();
    } catch (const std::bad_alloc &) {
        if (err && errlen) snprintf(err, errlen, "out of memory");
        return ST_NOMEM;
    }
}

extern "C" int streak_analyse(const scene *s, const image_io_image *img, const streak_options *opt,
                              streak_report *rep, char *err, size_t errlen)
{
    return streak_guard(err, errlen, [&] { return streak_analyse_impl(s, img, opt, rep, err, errlen); });
}
