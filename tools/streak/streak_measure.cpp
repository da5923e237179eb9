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
 *
 * This file drives the analysis of each ball (flags, the contract, the measured geometry, the
 * verdict); each method is its own file (streak_profile.cpp, streak_moments.cpp,
 * streak_crossings.cpp, streak_plate.cpp; what they share: streak_measure.h).
 */
#include "streak.h"
#include "streak_camera.h"
#include "streak_measure.h"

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

using namespace streak_internal;

namespace {

/* A ball at rest: its centroid is known to better than 0.05 px (seed scene, 16-256 spp: RMS
 * 0.001-0.006 px). Its excess second moment is not a usable length: it aliases with the
 * sub-pixel position (+-0.015 px^2, i.e. +-0.4 px of equivalent length, at 144 spp) and picks up
 * noise (up to 1.3 px equivalent at 16 spp), so only a spread like a streak of more than 2 px
 * counts as motion. */
constexpr double REST_POSITION_SIGMA = 0.05;
constexpr double REST_MOTION_PX = MOMENTS_MIN_LENGTH_PX;
/* The contract (docs/streak.md): a ball whose projected centre moves more than this during the
 * exposure, and of whose predicted coverage at least this much falls inside the image, must be
 * found in it (unless occluded). */
constexpr double CONTRACT_MIN_PATH_PX = 1.0;
constexpr double CONTRACT_MIN_VISIBLE_PX2 = 1.0;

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

/* Length of the projected centre path over the whole shutter, px (the prediction's samples). */
double path_length_px(const streak_prediction &p)
{
    double L = 0.0;
    for (int k = 1; k < p.nsamples; k++) L += std::hypot(p.c[k][0] - p.c[k - 1][0], p.c[k][1] - p.c[k - 1][1]);
    return L;
}

} // namespace

namespace streak_internal {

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

} // namespace streak_internal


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
    plate_state ps;
    if (plate_prepare(s, img, plate, balls, ps, err, errlen) != 0) return -1;
    const std::vector<plate_raster> &rasters = ps.rasters;
    const std::vector<char> &in_plate = ps.in_plate;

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
            plate_signal(ps, bi, s->nballs, img, plate, alpha, flags);
            if (must_be_found(true)) {
                bool any = false;
                const double chi2 = plate_found_chi2(ps, bi, &any);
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
                       flags_text(flags & ~(unsigned)STREAK_FLAG_AT_REST, STREAK_FLAGS_UNRELIABLE | STREAK_FLAG_CLIPPED).c_str());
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

        /* ---- profile: the predicted time density fitted to the visible coverage ---- */
        double ra = 0.5 * p.diameter;
        double pc_u = (cp[0] - cm[0]) * ax[0] + (cp[1] - cm[1]) * ax[1];
        fit_out fit;
        if (from_plate) fit = plate_fit(alpha, p, ax, cm, pc_u);
        else fit = marginal_fit(alpha, p, ax, cm, pc_u);
        if (fit.ok) profile_method(fit, p, ax, cm, cp, pc_u, from_plate, &r->profile);

        /* ---- moments (whole streak in the image) ---- */
        if (!from_plate && !p.clipped) moments_method(p, *g, ax, cm, cp, fit, &r->moments);

        /* ---- crossings (fully moving at constant speed, longer than the ball, in frame) ---- */
        crossings_method(s, ball, p, alpha, roi, ax, cm, cp, fit, from_plate, flags, opt, r);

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