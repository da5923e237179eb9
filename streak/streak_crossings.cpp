/* streak_crossings.cpp — the "crossings" method (fully moving at constant speed, L > D + 2 px,
 * inside, a box global shutter): the coverage projected on the axis (each pixel spread over its
 * square's footprint, 0.25 px bins) is a trapezoid; its 50%-of-local-plateau crossings are the
 * silhouette centre at open and close, shifted by the predicted centre-to-ellipse offset. Its
 * sigma: the noise of the profile fit's columns around each crossing over the slope there.
 */
#include "streak_measure.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace streak_internal {

namespace {

constexpr double BIN = 0.25; /* px, profile bin width */

/* Projected profile of alpha on axis a about origin o: bins of BIN px from u_lo. Each pixel's
 * mass is spread uniformly over its unit square, whose projection is a trapezoid. */
struct profile {
    double u_lo = 0;
    std::vector<double> p; /* mass per px of u (density), per bin */
    double u(size_t i) const { return u_lo + ((double)i + 0.5) * BIN; }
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

} // namespace

void crossings_method(const scene *s, const scene_ball *ball, const streak_prediction &p, const cv::Mat &alpha,
                      const cv::Rect &roi, const double ax[2], const double cm[2], const double cp[2],
                      const fit_out &fit, bool from_plate, unsigned flags, const streak_options *opt,
                      bs_streak_ball *r)
{
    const double nx[2] = {-ax[1], ax[0]};
    const double ra = 0.5 * p.diameter;
    /* (a box shutter of a global-shutter camera only: the 50% crossings are the ends there) */
    bool cross_ok = !from_plate && !p.partial && !(flags & BS_FLAG_PARTLY_AT_REST) &&
                    p.geom.length_px > p.diameter + 2.0 && p.speed_ratio < 1.30 && opt->curve.kind == BS_SHUTTER_BOX &&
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
        double plen = p.geom.length_px - p.diameter; /* plateau length */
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
            double n0 = (p.geom.start_px[0] - cp[0]) * nx[0] + (p.geom.start_px[1] - cp[1]) * nx[1];
            double n1 = (p.geom.end_px[0] - cp[0]) * nx[0] + (p.geom.end_px[1] - cp[1]) * nx[1];
            double st[2], en[2];
            for (int d = 0; d < 2; d++) {
                st[d] = cm[d] + (us + off0) * ax[d] + n0 * nx[d];
                en[d] = cm[d] + (ue + off1) * ax[d] + n1 * nx[d];
                r->crossing_px[0][d] = cm[d] + us * ax[d] + n0 * nx[d];
                r->crossing_px[1][d] = cm[d] + ue * ax[d] + n1 * nx[d];
            }
            set_method(&r->crossings, st, en, std::hypot(en[0] - st[0], en[1] - st[1]), p.geom);
            if (fit.ok) {
                /* a crossing moves by the noise of the coverage there over the slope of
                 * the profile: both from the fit's columns around it */
                double s2[2];
                const double *cr[2] = {r->crossing_px[0], r->crossing_px[1]};
                for (int ee = 0; ee < 2; ee++) {
                    long ic = (long)std::floor(cr[ee][fit.d]) - fit.i0;
                    double rr = 0, sl = 0;
                    int nr = 0;
                    for (long q = ic - 1; q <= ic + 1; q++)
                        if (q >= 0 && q < (long)fit.colvar.size()) {
                            rr += fit.colvar[(size_t)q];
                            sl += std::fabs(fit.slope[(size_t)q]);
                            nr++;
                        }
                    /* the 50% level is interpolated between neighbouring columns: about one
                     * column's noise; the slope per px along the axis */
                    double sp = nr ? rr / nr : 0.0, slope = nr ? sl / nr * std::fabs(ax[fit.d]) : 0.0;
                    s2[ee] = slope > 0 ? sp / (slope * slope) : 1e6;
                }
                r->crossings.uncertainty_px = SIGMA_SCALE * std::sqrt(std::max({s2[0], s2[1], s2[0] + s2[1]}));
            }
        }
    }
}

} // namespace streak_internal
