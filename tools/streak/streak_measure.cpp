/* streak_measure.cpp — measure each ball's streak on linear coverage and give a verdict.
 *
 * Coverage alpha of ball N (fraction of the exposure a pixel showed that ball) comes from the
 * renderer's `cov.N` channel; without it, from the image against a clean plate. On alpha:
 *
 *   moments    sum alpha = time-averaged silhouette area; alpha-weighted centroid and covariance
 *              (pixel centres as point masses, so the measured variance along any axis carries
 *              the pixel's own 1/12 px^2, removed here — Sheppard's correction). Along the axis a
 *              the prediction gives the centres' variance V and the silhouette's own mean
 *              variance s2; the measured streak is modelled as the predicted one stretched by k
 *              about its centroid, var = k^2 V + s2 (any speed profile, rest phases included);
 *              for constant velocity V = L^2/12, i.e. L = sqrt(12 (lambda1 - s2)).
 *   crossings  the coverage projected on the axis (each pixel spread over its square's
 *              footprint, 0.25 px bins) is a trapezoid for a fully moving ball; the rising and
 *              falling 50%-of-local-plateau crossings are the silhouette centre at open and
 *              close, shifted by the predicted centre-to-ellipse offset. Needs a plateau:
 *              L > D, fully moving, straight.
 *   profile    (clipped streaks) the projected profile inside the part of the axis whose
 *              cross-section lies in the image, fitted by least squares with the predicted
 *              profile (time density convolved with each instant's silhouette chord) under the
 *              same stretch-and-shift model.
 *
 * A method's error is the largest of |d start|, |d end| and |d length|; a ball's error the
 * largest over its applicable methods, so that all of them must agree with the trajectory.
 */
#include "streak.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace {

constexpr double PIXEL_VAR = 1.0 / 12.0; /* variance of a unit pixel along any axis */
constexpr double BIN = 0.25;             /* px, profile bin width */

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

/* Coverage of ball `number` from a clean plate: |I - P| normalised by the largest difference
 * inside the predicted swept region of this ball (a fully covered pixel). Rough: shading and
 * texture of the ball make it only approximately a coverage. */
cv::Mat plate_coverage(const image_io_image *img, const image_io_image *plate,
                       const streak_prediction &pr, unsigned *flags)
{
    int w = img->width, h = img->height;
    cv::Mat a = cv::Mat::zeros(h, w, CV_32F);
    int x0 = std::max(0, (int)std::floor(pr.geom.bbox[0]) - 2);
    int y0 = std::max(0, (int)std::floor(pr.geom.bbox[1]) - 2);
    int x1 = std::min(w, (int)std::ceil(pr.geom.bbox[2]) + 2);
    int y1 = std::min(h, (int)std::ceil(pr.geom.bbox[3]) + 2);
    std::vector<float> d;
    for (int j = y0; j < y1; j++)
        for (int i = x0; i < x1; i++) {
            size_t k = 3 * ((size_t)j * (size_t)w + (size_t)i);
            double s = 0;
            for (int c = 0; c < 3; c++) {
                double v = img->rgb[k + c];
                if (v >= 0.999 && v <= 1.0) *flags |= STREAK_FLAG_SATURATED;
                s += std::fabs(v - plate->rgb[k + c]);
            }
            a.at<float>(j, i) = (float)s;
            d.push_back((float)s);
        }
    if (d.empty()) return a;
    std::sort(d.begin(), d.end());
    float ref = d[(size_t)(0.995 * (double)(d.size() - 1))];
    float noise = d[(size_t)(0.5 * (double)(d.size() - 1))];
    if (ref <= 0) return a;
    for (int j = y0; j < y1; j++)
        for (int i = x0; i < x1; i++) {
            float v = a.at<float>(j, i);
            v = v <= 2 * noise ? 0.0f : std::min(1.0f, v / ref);
            a.at<float>(j, i) = v;
        }
    return a;
}

/* The pixel's effect on a measured profile: alpha is the pixel-square average of the true
 * coverage and is then spread over the square's footprint T, so on average the measured profile
 * is the true one convolved with T * T. Discretised on the bin grid, normalised to sum 1. */
std::vector<double> pixel_kernel(const double ax[2])
{
    double c = std::fabs(ax[0]), s = std::fabs(ax[1]);
    double h = 0.5 * (c + s);
    int nt = (int)std::ceil(h / BIN) + 1;
    std::vector<double> t((size_t)(2 * nt + 1));
    for (int i = -nt; i <= nt; i++)
        t[(size_t)(i + nt)] = square_cdf((i + 0.5) * BIN, c, s) - square_cdf((i - 0.5) * BIN, c, s);
    std::vector<double> k(2 * t.size() - 1, 0.0);
    for (size_t i = 0; i < t.size(); i++)
        for (size_t j = 0; j < t.size(); j++) k[i + j] += t[i] * t[j];
    double sum = 0;
    for (double v : k) sum += v;
    for (double &v : k) v /= sum;
    return k;
}

/* Least-squares fit of the predicted profile to the measured one on [ua, ub] (clipped
 * streaks): each instant's silhouette chord (a semi-ellipse of half-width sqrt(a^T Q a)) at
 * position b + k (u_pred - mu), weighted by its area, the sum convolved with the pixel kernel.
 * Gauss-Newton on (b, k); returns false if it does not converge. */
bool profile_fit(const profile &pr, const streak_prediction &p, const double ax[2],
                 const double o[2], double mu, double ua, double ub, double *b_out, double *k_out,
                 double cov_out[3])
{
    const int n = p.nsamples;
    std::vector<double> up((size_t)n), hw((size_t)n), w((size_t)n);
    for (int k = 0; k < n; k++) {
        up[(size_t)k] = (p.m[k][0] - o[0]) * ax[0] + (p.m[k][1] - o[1]) * ax[1];
        hw[(size_t)k] = std::sqrt(quad(ax, p.q[k][0], p.q[k][1], p.q[k][2]));
        w[(size_t)k] = p.area[k] / n;
    }
    const long nb = (long)pr.p.size();
    long ia = std::max(0L, index_of(pr, ua) + 1), ib = std::min(nb - 1, index_of(pr, ub) - 1);
    if (ib - ia < 8) return false;
    const std::vector<double> ker = pixel_kernel(ax);
    const long kh = (long)ker.size() / 2;
    auto cdf = [](double v, double h) {
        if (v <= -h) return 0.0;
        if (v >= h) return 1.0;
        double x = v / h;
        return 0.5 + (x * std::sqrt(1 - x * x) + std::asin(x)) / M_PI;
    };
    /* model on the window [ia, ib]; the true profile is needed kh bins further out */
    std::vector<double> tru;
    auto model = [&](double b, double k, std::vector<double> &out) {
        long lo = ia - kh, hi = ib + kh;
        tru.assign((size_t)(hi - lo + 1), 0.0);
        for (int s = 0; s < n; s++) {
            double c = b + k * (up[(size_t)s] - mu), h = hw[(size_t)s];
            long i0 = std::max(lo, index_of(pr, c - h)), i1 = std::min(hi, index_of(pr, c + h));
            if (i1 < i0) continue;
            double prev = cdf(pr.u_lo + i0 * BIN - c, h);
            for (long i = i0; i <= i1; i++) {
                double cur = cdf(pr.u_lo + (i + 1) * BIN - c, h);
                tru[(size_t)(i - lo)] += w[(size_t)s] * (cur - prev) / BIN;
                prev = cur;
            }
        }
        out.assign((size_t)(ib - ia + 1), 0.0);
        for (long i = ia; i <= ib; i++) {
            double acc = 0;
            for (long j = -kh; j <= kh; j++) acc += ker[(size_t)(j + kh)] * tru[(size_t)(i - j - lo)];
            out[(size_t)(i - ia)] = acc;
        }
    };
    double b = *b_out, k = *k_out;
    std::vector<double> m0, mb, mk;
    bool converged = false;
    double a11 = 0, a12 = 0, a22 = 0, rss = 0;
    for (int it = 0; it < 20; it++) {
        model(b, k, m0);
        double eb = 1e-3, ek = 1e-5;
        model(b + eb, k, mb);
        model(b, k + ek, mk);
        double r1 = 0, r2 = 0;
        a11 = a12 = a22 = rss = 0;
        for (size_t q = 0; q < m0.size(); q++) {
            double r = pr.p[(size_t)ia + q] - m0[q];
            rss += r * r;
            double jb = (mb[q] - m0[q]) / eb, jk = (mk[q] - m0[q]) / ek;
            a11 += jb * jb;
            a12 += jb * jk;
            a22 += jk * jk;
            r1 += jb * r;
            r2 += jk * r;
        }
        double det = a11 * a22 - a12 * a12;
        if (!(std::fabs(det) > 1e-300)) return false;
        double db = (a22 * r1 - a12 * r2) / det, dk = (a11 * r2 - a12 * r1) / det;
        /* damp large steps: the chord model is only locally linear */
        double scale = std::min(1.0, 2.0 / std::max(std::fabs(db), 1e-300));
        b += scale * db;
        k += scale * dk;
        if (!std::isfinite(b) || !std::isfinite(k) || k <= 0) return false;
        if (std::fabs(db) < 1e-5 && std::fabs(dk) < 1e-7) {
            converged = true;
            break;
        }
    }
    if (getenv("STREAK_DEBUG")) {
        model(b, k, m0);
        for (size_t q = 0; q < m0.size(); q++)
            fprintf(stderr, "%g %g %g\n", pr.u((size_t)ia + q), pr.p[(size_t)ia + q], m0[q]);
    }
    *b_out = b;
    *k_out = k;
    /* parameter covariance s^2 (J^T J)^-1; neighbouring bins share pixels (1/BIN bins per
     * pixel), so the residual variance is inflated by that factor */
    double det = a11 * a22 - a12 * a12;
    double s2 = rss / (double)std::max<size_t>(1, m0.size() - 2) / BIN;
    cov_out[0] = s2 * a22 / det;
    cov_out[1] = -s2 * a12 / det;
    cov_out[2] = s2 * a11 / det;
    return converged;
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
    for (int i = 0; i < rep->nballs; i++)
        if (rep->balls[i].verdict == STREAK_FAIL) return 1;
    return 0;
}

extern "C" int streak_analyse(const scene *s, const image_io_image *img, const streak_options *opt,
                              streak_report *rep, char *err, size_t errlen)
{
    memset(rep, 0, sizeof *rep);
    if (img->width != s->camera.width || img->height != s->camera.height) {
        snprintf(err, errlen, "image is %dx%d but the scene camera is %dx%d", img->width,
                 img->height, s->camera.width, s->camera.height);
        return -1;
    }
    if (opt->plate && (opt->plate->width != img->width || opt->plate->height != img->height)) {
        snprintf(err, errlen, "clean plate is %dx%d but the image is %dx%d", opt->plate->width,
                 opt->plate->height, img->width, img->height);
        return -1;
    }
    const int W = img->width, H = img->height;
    rep->width = W;
    rep->height = H;
    rep->open = opt->open;
    rep->shutter = opt->shutter;
    rep->tolerance = opt->tolerance;
    rep->nballs = s->nballs;

    std::vector<ball_ctx> balls((size_t)s->nballs);
    for (int i = 0; i < s->nballs; i++) {
        balls[(size_t)i].pred.reset(new streak_prediction);
        if (streak_predict(s, i, opt, balls[(size_t)i].pred.get(), err, errlen) != 0) return -1;
    }

    for (int bi = 0; bi < s->nballs; bi++) {
        const scene_ball *ball = &s->balls[bi];
        const streak_prediction &p = *balls[(size_t)bi].pred;
        streak_result *r = &rep->balls[bi];
        r->ball = ball->number;
        r->expected = p.geom;
        r->t0 = p.t0;
        r->t1 = p.t1;
        r->method = "none";
        unsigned flags = 0;
        const double *pa = p.axis;

        /* ---- flags from the prediction ---- */
        if (p.moving_fraction <= 0.0) flags |= STREAK_FLAG_AT_REST;
        else if (p.moving_fraction < 1.0 - 1e-9) flags |= STREAK_FLAG_PARTLY_AT_REST;
        if (p.geom.length < p.diameter && !(flags & STREAK_FLAG_AT_REST)) flags |= STREAK_FLAG_SHORT;
        if (p.max_deviation > 0.25) flags |= STREAK_FLAG_CURVED;
        if (p.clipped) {
            flags |= STREAK_FLAG_CLIPPED;
            bool moving_visible = p.t1 > p.t0 && p.geom.length > 0.0;
            if (!moving_visible && !(flags & STREAK_FLAG_AT_REST)) flags |= STREAK_FLAG_LEAVES_FRAME;
            if (p.t1 <= p.t0 && (flags & STREAK_FLAG_AT_REST)) flags |= STREAK_FLAG_LEAVES_FRAME;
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
                            double c = std::cos(a * M_PI / 32) * rr, sn = std::sin(a * M_PI / 32) * rr;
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

        /* ---- coverage ---- */
        char chan[32];
        snprintf(chan, sizeof chan, "cov.%d", ball->number);
        const float *cov = image_io_find_channel(img, chan);
        cv::Mat alpha;
        bool have = true;
        if (cov) {
            alpha = cv::Mat(H, W, CV_32F, const_cast<float *>(cov)).clone();
            cv::max(alpha, 0.0, alpha);
        } else if (opt->plate && !(flags & STREAK_FLAG_AT_REST)) {
            alpha = plate_coverage(img, opt->plate, p, &flags);
        } else {
            have = false;
        }
        if (!have) {
            flags |= STREAK_FLAG_NOT_FOUND;
            r->flags = flags;
            r->verdict = STREAK_INCONCLUSIVE;
            snprintf(r->reason, sizeof r->reason, "no coverage: the image has no %s channel%s", chan,
                     opt->plate ? " (a clean plate cannot show a ball at rest)" : " and no clean plate was given");
            continue;
        }
        cv::Mat mask = alpha > 1e-4f;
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
        if (significant > 1) flags |= STREAK_FLAG_FRAGMENTED;
        if (total <= 0.0) {
            flags |= STREAK_FLAG_NOT_FOUND;
            r->flags = flags;
            r->verdict = STREAK_INCONCLUSIVE;
            snprintf(r->reason, sizeof r->reason, "no coverage of ball %d in the image", ball->number);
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
        if (!p.clipped && std::fabs(mm.m0 - p.geom.area) > 0.03 * p.geom.area)
            flags |= STREAK_FLAG_MASS_MISMATCH;

        /* axis: principal direction of the measured covariance when elongated */
        double tr = g->cov[0] + g->cov[2], dt = g->cov[0] * g->cov[2] - g->cov[1] * g->cov[1];
        double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - dt));
        double l1 = 0.5 * tr + disc, l2 = 0.5 * tr - disc;
        double ax[2] = {pa[0], pa[1]};
        if (l1 - l2 > 0.5) {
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
            ax[0] = ex;
            ax[1] = ey;
            double pl = 0.5 * (p.geom.cov[0] + p.geom.cov[2]);
            double pdisc = std::sqrt(std::max(0.0, 0.25 * (p.geom.cov[0] - p.geom.cov[2]) *
                                                       (p.geom.cov[0] - p.geom.cov[2]) +
                                                   p.geom.cov[1] * p.geom.cov[1]));
            (void)pl;
            if (pdisc > 1.0 && std::fabs(ex * pa[1] - ey * pa[0]) > std::sin(2.0 * M_PI / 180.0))
                flags |= STREAK_FLAG_AXIS_MISMATCH;
        }
        r->axis[0] = ax[0];
        r->axis[1] = ax[1];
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
        const double *cp = p.geom.centroid, *cm = g->centroid;
        double var_m = quad(ax, g->cov[0], g->cov[1], g->cov[2]);
        /* measured position of a predicted point x under stretch k about the centroids */
        auto map = [&](const double x[2], double k, double out[2]) {
            double du = (x[0] - cp[0]) * ax[0] + (x[1] - cp[1]) * ax[1];
            double dn = (x[0] - cp[0]) * nx[0] + (x[1] - cp[1]) * nx[1];
            out[0] = cm[0] + k * du * ax[0] + dn * nx[0];
            out[1] = cm[1] + k * du * ax[1] + dn * nx[1];
        };

        if (!p.clipped && !(flags & STREAK_FLAG_CURVED)) {
            double st[2], en[2], len;
            if (var_c > 1e-6) {
                double k = std::sqrt(std::max(0.0, var_m - sil) / var_c);
                map(p.geom.start, k, st);
                map(p.geom.end, k, en);
                len = k * p.geom.length;
            } else { /* at rest: the length of a uniform streak with the excess variance */
                double ex = var_m - sil;
                len = std::copysign(std::sqrt(12.0 * std::fabs(ex)), ex);
                map(p.geom.start, 1.0, st);
                map(p.geom.end, 1.0, en);
            }
            set_method(&r->moments, st, en, len, p.geom);
            /* The second moment of a sharp silhouette on the pixel grid aliases by about
             * +-0.015 px^2 with the sub-pixel position (measured on static balls, 256 spp):
             * +-0.4 px of equivalent length at rest, negligible (< 0.01 px) once moving. */
            if (var_c <= 1e-6) r->moments.sigma = 0.2;
        }

        /* ---- crossings ---- */
        double ra = 0.5 * p.diameter;
        bool cross_ok = !p.clipped && !(flags & (STREAK_FLAG_CURVED | STREAK_FLAG_AT_REST |
                                                 STREAK_FLAG_PARTLY_AT_REST)) &&
                        p.geom.length > p.diameter + 2.0 && p.speed_ratio < 1.30;
        profile pr;
        if (cross_ok || p.clipped) pr = make_profile(alpha, cm, ax, roi);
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
            for (int it = 0; it < 2 && std::isfinite(us) && std::isfinite(ue); it++) {
                double hs = mean_over(pr, us + ra + 0.75, us + ra + 0.75 + wwin);
                double he = mean_over(pr, ue - ra - 0.75 - wwin, ue - ra - 0.75);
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
            }
        }

        /* ---- profile fit inside the image (clipped streaks) ---- */
        if (p.clipped && !(flags & (STREAK_FLAG_CURVED | STREAK_FLAG_LEAVES_FRAME)) && !pr.p.empty()) {
            /* the part of the axis whose cross-section (half-width ra + 2) lies in the image */
            double ua = -1e300, ub = 1e300;
            double hwid = ra + 2.0;
            for (double side : {-1.0, 1.0}) {
                double ox = cm[0] + side * hwid * nx[0], oy = cm[1] + side * hwid * nx[1];
                for (int d = 0; d < 2; d++) {
                    double o = d == 0 ? ox : oy, lim = d == 0 ? W : H;
                    if (std::fabs(ax[d]) < 1e-12) continue;
                    double t_a = (0.0 - o) / ax[d], t_b = (lim - o) / ax[d];
                    ua = std::max(ua, std::min(t_a, t_b));
                    ub = std::min(ub, std::max(t_a, t_b));
                }
            }
            ua += 1.0;
            ub -= 1.0;
            double b = 0.0, k = 1.0;
            double mu = 0.0; /* model positions relative to the measured centroid */
            double pc_u = (cp[0] - cm[0]) * ax[0] + (cp[1] - cm[1]) * ax[1];
            b = pc_u;
            mu = pc_u;
            /* model: u = b + k (u_pred - mu) with u_pred about cm; start at b = mu, k = 1 */
            double pcov[3];
            if (ub - ua > 4.0 && profile_fit(pr, p, ax, cm, mu, ua, ub, &b, &k, pcov)) {
                auto mapf = [&](const double x[2], double out[2]) {
                    double u = (x[0] - cm[0]) * ax[0] + (x[1] - cm[1]) * ax[1];
                    double dn = (x[0] - cp[0]) * nx[0] + (x[1] - cp[1]) * nx[1];
                    double um = b + k * (u - mu);
                    out[0] = cm[0] + um * ax[0] + dn * nx[0];
                    out[1] = cm[1] + um * ax[1] + dn * nx[1];
                };
                double st[2], en[2];
                mapf(p.geom.start, st);
                mapf(p.geom.end, en);
                set_method(&r->profile, st, en, k * p.geom.length, p.geom);
                /* 1-sigma uncertainty of start, end and length from the fit */
                double sig = 0;
                for (const double *x : {p.geom.start, p.geom.end}) {
                    double d = (x[0] - cm[0]) * ax[0] + (x[1] - cm[1]) * ax[1] - mu;
                    sig = std::max(sig, std::sqrt(std::max(0.0, pcov[0] + 2 * d * pcov[1] + d * d * pcov[2])));
                }
                sig = std::max(sig, p.geom.length * std::sqrt(std::max(0.0, pcov[2])));
                r->profile.sigma = sig;
            } else {
                flags |= STREAK_FLAG_LEAVES_FRAME;
            }
        }

        /* ---- choose, verdict ---- */
        const streak_method *primary = nullptr;
        if (r->crossings.applicable) {
            primary = &r->crossings;
            r->method = "crossings";
        } else if (r->moments.applicable) {
            primary = &r->moments;
            r->method = "moments";
        } else if (r->profile.applicable) {
            primary = &r->profile;
            r->method = "profile";
        }
        double e = 0, sig = 0;
        for (const streak_method *m : {&r->crossings, &r->moments, &r->profile})
            if (m->applicable) {
                e = std::max(e, m->error);
                sig = std::max(sig, m->sigma);
            }
        r->sigma_px = sig;
        r->error_px = primary ? e : NAN;
        if (primary) {
            g->start[0] = primary->start[0];
            g->start[1] = primary->start[1];
            g->end[0] = primary->end[0];
            g->end[1] = primary->end[1];
            g->length = primary->length;
        }
        r->flags = flags;
        std::string unrel = flags_text(flags, STREAK_FLAGS_UNRELIABLE);
        std::string weak = flags_text(flags, STREAK_FLAGS_WEAK);
        if (!unrel.empty()) {
            r->verdict = STREAK_INCONCLUSIVE;
            snprintf(r->reason, sizeof r->reason, "%s", unrel.c_str());
        } else if (!primary) {
            r->verdict = STREAK_INCONCLUSIVE;
            snprintf(r->reason, sizeof r->reason, "no method applies");
        } else if (e > opt->tolerance + 3.0 * sig) {
            r->verdict = STREAK_FAIL;
            snprintf(r->reason, sizeof r->reason, "off by %.2f px (tolerance %.2f px)", e, opt->tolerance);
        } else if (e > opt->tolerance || 3.0 * sig > opt->tolerance) {
            r->verdict = STREAK_INCONCLUSIVE;
            snprintf(r->reason, sizeof r->reason,
                     "measurement uncertainty: %.2f +- %.2f px against a tolerance of %.2f px", e,
                     sig, opt->tolerance);
        } else if (!weak.empty()) {
            r->verdict = STREAK_INCONCLUSIVE;
            snprintf(r->reason, sizeof r->reason, "%s (agrees within %.2f px)", weak.c_str(), e);
        } else {
            r->verdict = STREAK_PASS;
            snprintf(r->reason, sizeof r->reason, "within %.2f px", e);
        }
    }
    return 0;
}
