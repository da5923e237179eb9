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
 *              image. Columns are independent; sigma is the sandwich with each column's
 *              variance modelled from its partial coverage and the pooled residuals
 *              (streak_profile.cpp), the larger of the spreads at the fit and the prediction.
 *   moments    (whole streak inside) sum alpha, centroid, covariance minus the pixel's own
 *              1/12 px^2 (Sheppard). Along the axis the streak is the predicted one stretched by
 *              k about its centroid, var = k^2 V + s2 (V: centres' variance, s2: the
 *              silhouette's own); for constant velocity L = sqrt(12 (lambda1 - s2)). Sigma: the
 *              moments as linear functionals of the pixels, their variances from the predicted
 *              coverage at the same scale, k's interval from E's.
 *   crossings  (fully moving at constant speed, L > D + 2 px, inside) the coverage projected on
 *              the axis (each pixel spread over its square's footprint, 0.25 px bins) is a
 *              trapezoid; its 50%-of-local-plateau crossings are the silhouette centre at open
 *              and close, shifted by the predicted centre-to-ellipse offset.
 *
 * A method's error is the largest of |d start|, |d end| and |d length|. Any method off by more
 * than tolerance + z_m sigma fails the ball, z_m the family-wise threshold of the m checks that
 * apply to it (fail_sigmas: 3 for one, 3.2-3.5 for two to five; the ball's false-fail risk that of
 * one 3-sigma check); the most precise one reports and passes it when its error is within the
 * tolerance and 3 sigma <= tolerance; otherwise inconclusive with the reason.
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
 * 0.001-0.006 px). Its excess second moment (measured over predicted, along the measured
 * principal direction) has two errors: the coverage's sampling noise, whose variance is
 * second_moment_noise times the sampler's scale (coverage_noise_scale: N^-1.5 for N samples per
 * pixel), and the pixel grid's aliasing of a disc's sharp rim, which Sheppard's 1/12 px^2 does not
 * remove: measured on exact (48 x 48 supersampled) pixel coverage of discs of radius r = 2-15 px at
 * 30 random sub-pixel centres each, its standard deviation is 0.025, 0.014, 0.012, 0.010, 0.009 px^2
 * at r = 2, 4, 8, 11, 15, i.e. REST_ALIAS_PX2 / sqrt(r). A spread counts as motion when the excess
 * exceeds that of a streak as long as the tolerance (tol^2 / 12) by REST_MOTION_SIGMAS of its
 * sigma: the excess is taken along the larger of two noisy principal moments (biased up by about
 * 0.56 sigma on a round ball), and at 4 spp its tail is not normal (the break's ball 15 under the
 * explicit camera at 160x90, 30 render seeds: z up to 3.6 at the N^-1.5 scale). Where the samples
 * per pixel are not known (coverage that is not a fraction of samples) the noise has no model and
 * the fixed REST_MOTION_PX of before is used. */
constexpr double REST_POSITION_SIGMA = 0.05;
/* The at-rest centroid's sampling noise. A pixel's coverage is the fraction of its N samples that
 * hit the ball; on a still rim only the strata the edge cuts vary, about 1.27 sqrt(N) of the N
 * (a straight edge of random direction crosses |cos| + |sin| = 4 / pi sqrt(N) strata), each a
 * Bernoulli of mean p with variance p (1 - p) / N^2 (mean 1/6 over a uniform p), so the pixel's
 * variance is 1.27 N^-1.5 / 6 where its mean a (1 - a) is 1/6 (a uniform over the rim): v = kappa
 * N^-1.5 a (1 - a), kappa = 4 / pi = 1.27 (the coverage scale of coverage_noise_scale; the profile
 * fits' pooled c is 1-4 N^-1.5 on moving balls). The centroid's variance is then, per axis,
 * sum v_i (x_i - cm)^2 / M^2; the error being the 2-D distance, its stated sigma is the RMS of that
 * distance, the square root of the two axes' variances summed (then E z^2 = 1 and a normal pair
 * leaves exp(-9) = 0.01 % beyond 3 sigma). Plus the pixel grid's aliasing of the rim, which moves
 * the coverage-weighted centroid off the disc's centre: on exact (64 x 64 supersampled) coverage
 * of discs at 40 random sub-pixel centres each, RMS 0.022, 0.0077, 0.0029, 0.0011 px at r = 1, 2,
 * 4, 8 px, i.e. REST_ALIAS_CENTRE_PX r^-1.5. And the mass the prediction misses (rest_verdict).
 * Before, a constant 0.05 px: at 4 spp at 160x90 a 3 px ball's centroid spreads 0.1 px (the
 * pocket and side cells: 10 % beyond 3 sigma; now the break at 8 s, 160x90, 4 spp, 8 seeds, 112
 * positions: RMS z 0.95, before 2.50). */
constexpr double REST_EDGE_KAPPA = 4.0 / PI;
constexpr double REST_ALIAS_CENTRE_PX = 0.022;
constexpr double REST_MOTION_PX = MOMENTS_MIN_LENGTH_PX;
constexpr double REST_ALIAS_PX2 = 0.035;
constexpr double REST_MOTION_SIGMAS = 5.0;
/* The weight, in columns, of the image's pooled column-variance scale against a ball's own
 * (streak_analyse_impl, after the balls' loop). */
constexpr double COVERAGE_POOL_DOF = 3.0;
/* The same where the column variances' shape is the sampler's (column_sampling_var): the other
 * balls' informative degrees of freedom, up to this many. */
constexpr double COVERAGE_POOL_DOF_SHAPE = 40.0;
/* The weight, in columns, of the sampler's model scale (c = 1 where the column variances' shape is
 * the sampler's, column_sampling_var: its variance, not a shape) in each fit's scale, beside the
 * ball's own and the image's pool. The model is exact for the stratified sampler (the seeds'
 * column variance over the model 0.97-1.03 on the break's frames at 4 and 16 spp; per ball
 * 0.78-1.07 at 4 spp, 0.59-1.34 at 16, a spread of about 0.2: a chi^2's of some 50 degrees of
 * freedom, so 40 is the weaker side of it); a ball with no other fit in its image (the pocket
 * scene: the cue ball and a ball at rest) had only its own 1-3 columns and the pool's 3, which was
 * itself, and Student's factor 1.6-2.2 on its sigma (docs/streak.md). */
constexpr double COVERAGE_MODEL_DOF = 40.0;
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

void set_method(bs_streak_method *m, const double st[2], const double en[2], double len,
                const bs_streak_geom &e)
{
    m->applicable = 1;
    m->start_px[0] = st[0];
    m->start_px[1] = st[1];
    m->end_px[0] = en[0];
    m->end_px[1] = en[1];
    m->length_px = len;
    double ds = std::hypot(st[0] - e.start_px[0], st[1] - e.start_px[1]);
    double de = std::hypot(en[0] - e.end_px[0], en[1] - e.end_px[1]);
    m->error_px = std::max({ds, de, std::fabs(len - e.length_px)});
}

} // namespace streak_internal


/* The public numbering, pinned: each constant has the number (the bit) its table gives it. */
#define STREAK_PIN_(c, n, name) static_assert((c) == (n), #c " is numbered " #n " (include/breakshot/breakshot.h)");
STREAK_VERDICTS(STREAK_PIN_)
STREAK_STATUSES(STREAK_PIN_)
STREAK_FLAGS(STREAK_PIN_)
static_assert((STREAK_FLAGS_UNRELIABLE & STREAK_FLAGS_WEAK) == 0, "a flag is of one group");

extern "C" const char *streak_flag_name(unsigned bit)
{
    const long key = (long)bit;
#define STREAK_NAME_(c, n, name) \
    if (key == (long)(n)) return name;
    STREAK_FLAGS(STREAK_NAME_)
    return nullptr;
}

extern "C" const char *streak_verdict_name(bs_verdict v)
{
    const long key = (long)v;
    STREAK_VERDICTS(STREAK_NAME_)
    return "inconclusive";
}

extern "C" bs_streak_status streak_report_status(const streak_report *rep)
{
    bool verified = false;
    for (int i = 0; i < rep->pub.nballs; i++) {
        if (rep->pub.balls[i].verdict == BS_VERDICT_FAIL) return BS_STREAK_FAILED;
        /* a pass is only ever given to a moving streak (a ball at rest is inconclusive) */
        if (rep->pub.balls[i].verdict == BS_VERDICT_PASS && !(rep->pub.balls[i].flags & BS_FLAG_AT_REST)) verified = true;
    }
    return verified ? BS_STREAK_VERIFIED : BS_STREAK_NOTHING_VERIFIED;
}

extern "C" const char *streak_status_name(int status)
{
    const long key = (long)status;
    STREAK_STATUSES(STREAK_NAME_)
    return "nothing_verified";
}

extern "C" void streak_set_method(bs_streak_ball *r, const char *method)
{
    snprintf(r->method, sizeof r->method, "%s", method);
}

extern "C" int streak_from_plate(const bs_streak_ball *r) { return !strcmp(r->signal, "plate"); }

extern "C" void streak_report_summary(const streak_report *rep, char *buf, size_t n)
{
    int npass = 0, nfail = 0, ninc = 0, nrest = 0, nhid = 0;
    for (int i = 0; i < rep->pub.nballs; i++) {
        const bs_streak_ball &r = rep->pub.balls[i];
        if (r.verdict == BS_VERDICT_FAIL) nfail++;
        else if (r.verdict == BS_VERDICT_HIDDEN) nhid++;
        else if (r.flags & BS_FLAG_AT_REST) nrest++;
        else if (r.verdict == BS_VERDICT_PASS) npass++;
        else ninc++;
    }
    const int st = streak_report_status(rep);
    const char *what = st == BS_STREAK_VERIFIED ? "verified: every conclusive streak within tolerance"
                       : st == BS_STREAK_FAILED   ? "FAIL: some ball does not match the trajectory"
                                                    : "nothing verified: no moving streak is conclusive";
    /* "N hidden" (balls in a pocket all exposure) only when there are some */
    char hid[32] = "";
    if (nhid) snprintf(hid, sizeof hid, ", %d hidden", nhid);
    snprintf(buf, n, "%d pass, %d fail, %d inconclusive, %d at rest%s: %s", npass, nfail, ninc, nrest, hid, what);
}

/* ---- the analysis of one ball, step by step (streak_analyse_impl below is the outline) ---- */

/* What the steps of one ball's analysis share: the inputs, the ball's prediction and the result
 * being filled in, the flags raised so far (they reach the result with the verdict) and what the
 * contract needs (the path length and, once computed, the visible part). */
namespace {
struct ball_run {
    const scene *s;
    const image_io_image *img;
    const streak_options *opt;
    const plate_state *ps;        /* the clean plate's difference and rasters (see plate_prepare) */
    int bi;                       /* the ball's index in the scene */
    const scene_ball *ball;
    const streak_prediction *p;
    bs_streak_ball *r;
    streak_ball_shear *sh;        /* the shear of it, which the public report does not carry */
    bool at_rest;                 /* the centre does not move during the exposure */
    /* what the steps find out, in the order they do */
    unsigned flags = 0;
    bool from_plate = false;      /* measured on image - plate: the image has no cov.N of it */
    double path = 0.0;            /* px, the projected centre's path over the whole shutter */
    double visible = -1.0;        /* px^2 of predicted coverage inside the image (< 0: not yet) */
    char chan[32] = {0};          /* the coverage channel's name, "cov.N" */
    double c_floor = 0.0;         /* the sampler's least column-variance scale (coverage_noise_floor) */
    bs_streak_method mid{};       /* through a plate, a streak shorter than the ball: its midpoint (plate_method) */
    plate_trust trust{};          /* through a plate, why the fit cannot be trusted (plate_fit) */
    double pcolour[3] = {0, 0, 0}; /* through a plate, the signal's colour (plate_signal) */
    int spp = 0;                  /* the coverage's samples per pixel (coverage_samples; 0: unknown) */
    double mass_sd = 0.0;         /* the sampling spread of the coverage's total, predicted (0: unknown) */
    /* the profile fit's column-variance scale as its sigmas used it (0: none, or not modelled),
     * its parts sum r^2 and sum u (1 - h), and its degrees of freedom (columns less parameters) */
    double fit_c = 0.0, fit_rr = 0.0, fit_uh = 0.0;
    int fit_nu = 0;
    bool fit_shape = false; /* the fit's column variances are the sampler's (fit_out::sampler_shape) */
    /* the coverage profile's sigmas as measure_methods left them (x SIGMA_SCALE; 0: none): the
     * stated one, the largest term of the fit's covariance it was made from, and the parts of that
     * covariance the interval rule needs (give_verdict, interval_pass) */
    double prof_sig0 = 0.0, prof_sig_fit = 0.0;
    double prof_sig_len[2] = {0.0, 0.0}; /* the length's, linearised at the fit and at the prediction */
    double prof_sig_b = 0.0;             /* the shift's */
    double prof_rho = 0.0;               /* the shift's and the stretch's correlation (the prediction's sandwich) */
    double prof_db = 0.0;                /* the fitted shift less the prediction's (px along the axis) */
    double prof_d[2] = {0.0, 0.0};       /* the predicted start and end, px along the axis from the fit's origin */
    double prof_ax[2] = {0.0, 0.0};      /* the axis */
    bool prof_pinned = false;            /* its stretch held at k = 0 (fit_out::pinned): it fails no ball */
    double prof_s_hat = NAN, prof_sig_s = 0.0; /* its L^2 unconstrained and that one's sigma (fit_out::s_hat) */
    double pool_dof = 0.0; /* the pooled scale's degrees of freedom, nu + nu0 (0 before the pool) */
    double prof_sig[2] = {0.0, 0.0}; /* the profile's sigma from the fit's and the prediction's linearisation */
    /* what the image's pooled scale did to those two since (streak_analyse_impl): sqrt(c / c_own)
     * times Student's factor for the fit's, sqrt(c / c_own) for the prediction's; 1 before it */
    double prof_f[2] = {1.0, 1.0};
    bool shear_pooled = false;           /* the shear's sigma is the fit's scale's (rescaled with it) */
    /* the profile's numbers are the 2-D fit's (rim_fit): its sigma is the sampler's, not the pool's */
    bool rim = false;
    bool fit_pinned = false; /* the column fit held at k = 0 (prof_pinned is the profile's, rim or not) */
    cv::Mat pred = cv::Mat();            /* the predicted coverage, once (ball_pred) */
};

/* The ball's predicted coverage (raster_prediction at the image's size), rasterised once for the
 * steps that use it (the contract's visible part, the sum's noise, the moments' and the shear's
 * sigmas): the plate path's raster where it has one, which is the same. */
const cv::Mat &ball_pred(ball_run &b)
{
    if (b.pred.empty())
        b.pred = b.opt->plate && !b.ps->in_plate[(size_t)b.bi] ? b.ps->rasters[(size_t)b.bi].cov
                                                                : raster_prediction(*b.p, b.img->width, b.img->height).cov;
    return b.pred;
}
} // namespace

/* The verdict: the flags and the reason (printf format) go into the result. */
template <class... A>
static void finish(bs_streak_ball *r, bs_verdict v, unsigned fl, const char *fmt, A... args)
{
    r->flags = fl;
    r->verdict = v;
    snprintf(r->reason, sizeof r->reason, fmt, args...);
}

/* What the result holds before anything is measured: the prediction, no method, no error. */
static void result_begin(bs_streak_ball *r, const scene_ball *ball, const streak_prediction &p)
{
    r->ball = ball->number;
    r->expected = p.geom;
    r->interval_s[0] = p.t0;
    r->interval_s[1] = p.t1;
    streak_set_method(r, "none");
    snprintf(r->signal, sizeof r->signal, "coverage");
    r->error_px = NAN;
    r->visible_fraction = p.visible_fraction;
}

/* The flags the prediction alone raises: at rest for all or part of the exposure, a streak
 * shorter than the ball, a centre path bending more than 0.25 px off its chord (the methods
 * measure a straight streak), a silhouette that leaves the image and, when that leaves nothing to
 * measure, leaves_frame. */
static unsigned prediction_flags(const streak_prediction &p)
{
    unsigned flags = 0;
    const bool at_rest = p.moving_fraction <= 0.0;
    if (at_rest) flags |= BS_FLAG_AT_REST;
    else if (p.moving_fraction < 1.0 - 1e-9) flags |= BS_FLAG_PARTLY_AT_REST;
    if (p.geom.length_px < p.diameter && !at_rest) flags |= BS_FLAG_SHORT;
    if (p.max_deviation > 0.25) flags |= BS_FLAG_CURVED;
    if (p.nbelow > 0) flags |= BS_FLAG_BELOW_SLATE;
    if (p.clipped) {
        flags |= BS_FLAG_CLIPPED;
        /* nothing left to measure: the ball is never wholly inside, or it is but does not
         * move while it is */
        if (p.t1 <= p.t0 || (!at_rest && !(p.geom.length_px > 0.0))) flags |= BS_FLAG_LEAVES_FRAME;
    }
    return flags;
}

/* Whether the silhouette of ball o, the nearer one, overlaps that of ball p at instant k (both
 * ellipses: centre m, shape Q). Their bounding discs first: 1.5 x the root of Q's larger diagonal
 * term is at least the larger half-axis (at most sqrt 2 times that root). When the discs meet,
 * points of o's ellipse (outline, half-way and centre in 64 directions, through the Cholesky
 * factor of Q_o) are tested against p's interior. */
static bool silhouettes_overlap(const streak_prediction &p, const streak_prediction &o, int k)
{
    double ri = std::sqrt(std::max(p.q[k][0], p.q[k][2])) * 1.5;
    double rj = std::sqrt(std::max(o.q[k][0], o.q[k][2])) * 1.5;
    double d = std::hypot(p.m[k][0] - o.m[k][0], p.m[k][1] - o.m[k][1]);
    if (!(d < ri + rj)) return false;
    /* the bounding discs overlap: check the ellipses by sampling the nearer one's
     * outline against the farther one's interior */
    const double *qi = p.q[k], *qj = o.q[k];
    double det = qi[0] * qi[2] - qi[1] * qi[1];
    double L[2][2]; /* Q_j^(1/2) via Cholesky */
    L[0][0] = std::sqrt(qj[0]);
    L[1][0] = qj[1] / L[0][0];
    L[1][1] = std::sqrt(std::max(0.0, qj[2] - L[1][0] * L[1][0]));
    for (int a = 0; a < 64; a++) {
        for (double rr : {1.0, 0.5, 0.0}) {
            double c = std::cos(a * PI / 32) * rr, sn = std::sin(a * PI / 32) * rr;
            double x = o.m[k][0] + L[0][0] * c - p.m[k][0];
            double y = o.m[k][1] + L[1][0] * c + L[1][1] * sn - p.m[k][1];
            double v = (qi[2] * x * x - 2 * qi[1] * x * y + qi[0] * y * y) / det;
            if (v < 1.0) return true;
        }
    }
    return false;
}

/* Whether ball o hides part of ball p at some sampled instant: nearer to the eye then, and its
 * silhouette over p's. (Both predictions sample the same instants.) */
static bool occluded_by(const streak_prediction &p, const streak_prediction &o)
{
    /* two balls at rest look the same at every instant: one check is enough */
    int kmax = std::min(p.nsamples, o.nsamples);
    if (p.moving_fraction <= 0.0 && o.moving_fraction <= 0.0) kmax = std::min(kmax, 1);
    for (int k = 0; k < kmax; k++) {
        if (o.depth[k] >= p.depth[k]) continue;
        if (silhouettes_overlap(p, o, k)) return true;
    }
    return false;
}

/* The contract: a ball that the trajectory puts in the frame, unoccluded, and that moves by more
 * than a pixel during the exposure must be found; not finding it is a fail, not "inconclusive".
 * (In the coverage path a ball at rest in the frame too: its position is checked.) Its visible
 * part is the predicted coverage inside the image, computed once into b.visible (the not_found
 * reasons quote it). */
static bool must_be_found(ball_run &b, bool by_plate)
{
    if (b.flags & BS_FLAG_OCCLUDED) return false;
    /* through a plate only a ball that moves is in the difference; coverage shows every ball,
     * moving or not (a ball moving under a pixel passed there, and its channel emptied was only
     * inconclusive, which the power scan found: tests/test_streak_scan.c) */
    if (by_plate && !(b.path > CONTRACT_MIN_PATH_PX)) return false;
    /* nor one whose contrast against the cloth lies in spots (a ball of the cloth's colour: its disc
     * and highlights), which need not stand out of a noisy difference (the 6 ball at 20 e-) */
    if (by_plate && b.ps->shade[(size_t)b.bi].ok && b.ps->shade[(size_t)b.bi].spread < PLATE_MIN_SPREAD) return false;
    /* nor one whose contrast the model predicts would not stand out of the difference's noise */
    if (by_plate && plate_expected_chi2(*b.ps, b.s, b.bi) < PLATE_FOUND_PRED_CHI2) return false;
    if (b.visible < 0.0)
        b.visible = cv::sum(ball_pred(b))[0];
    return b.visible >= CONTRACT_MIN_VISIBLE_PX2;
}

/* The coverage path's signal: the renderer's coverage of the ball, clamped at 0; above 1 (with
 * 1e-5 for the float sums) the ball is saturated. */
static void coverage_alpha(ball_run &b, const image_io_channel *cov, cv::Mat &alpha)
{
    alpha = coverage_copy(cov, b.img->width, b.img->height);
    cv::max(alpha, 0.0, alpha);
    if (cv::checkRange(alpha, true, nullptr, 0.0, 1.0 + 1e-5) == false) b.flags |= BS_FLAG_SATURATED;
}

/* The clean-plate path's signal (streak_plate.cpp). A ball at rest all exposure is in the plate
 * too: nothing to measure. One the contract requires must stand out of the plate noise in
 * image - plate filtered with its predicted coverage (chi^2 >= PLATE_FOUND_CHI2), or it fails
 * not_found. False when the verdict is given. */
static bool plate_alpha(ball_run &b, cv::Mat &alpha)
{
    if (b.ps->in_plate[(size_t)b.bi]) {
        /* at rest all exposure: the plate holds it too, there is no streak to measure; but the
         * plate must then hold it where the image has it (plate_rest_check) */
        const unsigned fl = b.flags | BS_FLAG_AT_REST;
        streak_set_method(b.r, "position");
        plate_rest_out rc;
        if (!b.p->clipped && !(b.flags & STREAK_FLAGS_UNRELIABLE))
            rc = plate_rest_check(*b.ps, *b.p, b.s->nballs, b.img, b.opt->plate);
        if (rc.ncore < 4) {
            streak_set_method(b.r, "none");
            finish(b.r, BS_VERDICT_INCONCLUSIVE, fl,
                   "at_rest all exposure: in the plate too, and too little of it clear of the moving balls to "
                   "check its place (no %s channel)", b.chan);
        } else if (b.ps->differ_frac > PLATE_REST_NOISE_FRAC) {
            finish(b.r, BS_VERDICT_INCONCLUSIVE, fl,
                   "at_rest all exposure; its place not checked: image and plate differ at %.0f %% of the pixels "
                   "where nothing moves (a plate of another seed?)",
                   100.0 * b.ps->differ_frac);
        } else if (rc.differ_frac > PLATE_REST_FAIL_FRAC) {
            b.r->error_px = NAN;
            finish(b.r, BS_VERDICT_FAIL, fl,
                   "predicted at rest, but image and clean plate differ over %.0f %% of its silhouette: the plate lacks "
                   "it, so it moves within the exposure", 100.0 * rc.differ_frac);
        } else {
            finish(b.r, BS_VERDICT_INCONCLUSIVE, fl,
                   "at_rest for the whole exposure: no streak; image and plate agree over its silhouette (%.0f %% of "
                   "%d px differ): it rests there", 100.0 * rc.differ_frac, rc.ncore);
        }
        return false;
    }
    plate_signal(*b.ps, b.bi, b.s->nballs, b.img, b.opt->plate, alpha, b.flags, b.pcolour);
    if (must_be_found(b, true)) {
        bool any = false;
        const double chi2 = plate_found_chi2(*b.ps, b.bi, &any);
        if (any && chi2 < PLATE_FOUND_CHI2) {
            finish(b.r, BS_VERDICT_FAIL, b.flags | BS_FLAG_NOT_FOUND,
                   "not_found: ball %d is predicted in the frame (%.0f px^2, moving %.1f px); image - plate "
                   "is only noise there (chi^2 %.1f < %.0f)",
                   b.ball->number, b.visible, b.path, chi2, PLATE_FOUND_CHI2);
            return false;
        }
    }
    return true;
}

/* The signal the ball is measured on, into alpha: its cov.N channel when the image has one,
 * otherwise, given a clean plate, its plate signal. Neither: not_found, a fail when the image
 * has other balls' coverage and the contract requires this one. False when the verdict is
 * given. */
static bool ball_signal(ball_run &b, bool any_coverage, cv::Mat &alpha)
{
    const image_io_channel *cov = image_io_channel_named(b.img, b.chan);
    if (!cov && !b.opt->plate) {
        if (any_coverage && must_be_found(b, false))
            finish(b.r, BS_VERDICT_FAIL, b.flags | BS_FLAG_NOT_FOUND,
                   "not_found: the image has coverage channels but no %s, and the trajectory puts ball %d in the "
                   "frame (%.0f px^2 of it, moving %.1f px)", b.chan, b.ball->number, b.visible, b.path);
        else
            finish(b.r, BS_VERDICT_INCONCLUSIVE, b.flags | BS_FLAG_NOT_FOUND,
                   "not_found: the image has no %s channel (render with --aov coverage, or give --plate)", b.chan);
        return false;
    }
    b.from_plate = !cov;
    if (b.from_plate) snprintf(b.r->signal, sizeof b.r->signal, "plate");
    if (b.from_plate) return plate_alpha(b, alpha);
    coverage_alpha(b, cov, alpha);
    return true;
}

/* Where the ball's signal is: its support (coverage above 1e-4; for the plate signal, which is
 * signed, where the ball's predicted coverage is) split into 8-connected components, each with the
 * sum of alpha over it. On coverage, more than one component holding at least 1 px^2 and 1 % of
 * the total is fragmented. No signal at all (total <= 0): not_found, a fail where the contract
 * requires the ball, or leaves_frame as predicted. Into roi: the support's bounding box. False
 * when the verdict is given. */
static bool find_signal(ball_run &b, const cv::Mat &alpha, cv::Rect &roi)
{
    const int W = b.img->width, H = b.img->height;
    cv::Mat mask = b.from_plate ? (b.ps->rasters[(size_t)b.bi].cov > 0.0f) : (alpha > 1e-4f);
    cv::Mat labels, stats, cents;
    int ncomp = cv::connectedComponentsWithStats(mask, labels, stats, cents, 8, CV_32S);
    std::vector<double> cmass((size_t)ncomp, 0.0);
    for (int j = 0; j < H; j++) /* the background (label 0) is never summed: its pixels skipped */
        for (int i = 0; i < W; i++)
            if (const int l = labels.at<int>(j, i)) cmass[(size_t)l] += alpha.at<float>(j, i);
    double total = 0;
    for (int c = 1; c < ncomp; c++) total += cmass[(size_t)c];
    int significant = 0;
    for (int c = 1; c < ncomp; c++)
        if (cmass[(size_t)c] >= std::max(1.0, 0.01 * total)) significant++;
    if (significant > 1 && !b.from_plate) b.flags |= BS_FLAG_FRAGMENTED;
    if (total <= 0.0) {
        const int n = b.ball->number;
        if (must_be_found(b, b.from_plate))
            finish(b.r, BS_VERDICT_FAIL, b.flags | BS_FLAG_NOT_FOUND,
                   "not_found: the trajectory puts ball %d in the frame (%.0f px^2 of it, moving %.1f px) but the "
                   "image has %s", n, b.visible, b.path,
                   b.from_plate ? "no difference from the clean plate there" : "no coverage of it");
        else if ((b.flags & BS_FLAG_LEAVES_FRAME) && b.p->nbehind > 0) /* as predicted: behind the camera */
            finish(b.r, BS_VERDICT_INCONCLUSIVE, b.flags,
                   b.p->nbehind == b.p->nsamples
                       ? "leaves_frame: ball %d is behind the camera for the whole exposure (%.0f %%)"
                       : "leaves_frame: ball %d is behind the camera for %.0f %% of the exposure and outside the image "
                         "for the rest",
                   n, 100.0 * b.p->nbehind / b.p->nsamples);
        else if (b.flags & BS_FLAG_LEAVES_FRAME) /* as predicted: outside the image */
            finish(b.r, BS_VERDICT_INCONCLUSIVE, b.flags, "leaves_frame: ball %d is outside the image during the exposure",
                   n);
        else if (b.from_plate)
            finish(b.r, BS_VERDICT_INCONCLUSIVE, b.flags | BS_FLAG_NOT_FOUND,
                   "not_found: the image does not differ from the clean plate where ball %d is predicted", n);
        else
            finish(b.r, BS_VERDICT_INCONCLUSIVE, b.flags | BS_FLAG_NOT_FOUND, "not_found: no coverage of ball %d in the image",
                   n);
        return false;
    }
    roi = cv::boundingRect(mask);
    return true;
}

/* The measured geometry from the image moments of alpha: its sum, centroid and covariance less
 * the pixel's own 1/12 px^2 (Sheppard), and the support's bounding box. On coverage of a ball
 * wholly inside, a sum off the predicted area by more than 3 sigma of its sampling noise (and more
 * than 3 %) is mass_mismatch (against the part no cushion or rail hides). On the plate signal
 * (signal units, not pixels of coverage) no area or spread is reported. */
static void measure_moments(ball_run &b, const cv::Mat &alpha, const cv::Rect &roi)
{
    const streak_prediction &p = *b.p;
    moments2 mm = image_moments(alpha);
    bs_streak_geom *g = &b.r->measured;
    g->area_px2 = mm.m0;
    g->centroid_px[0] = mm.cx;
    g->centroid_px[1] = mm.cy;
    g->cov_px2[0] = mm.xx - PIXEL_VAR;
    g->cov_px2[1] = mm.xy;
    g->cov_px2[2] = mm.yy - PIXEL_VAR;
    g->bbox_px[0] = roi.x;
    g->bbox_px[1] = roi.y;
    g->bbox_px[2] = roi.x + roi.width;
    g->bbox_px[3] = roi.y + roi.height;
    if (!b.from_plate && !p.partial) {
        /* more than its noise: the sum's variance is the pixels', kappa N^-1.5 a (1 - a) each over
         * the predicted coverage (REST_EDGE_KAPPA; the break at 160x90 and 320x180, 4 spp, 90-249
         * render seeds, 32 balls: the sum's variance over N^-1.5 sum a (1 - a) is 0.6-1.6), and at
         * least 3 % (the prediction's own); before, 3 % alone, which the noise at 4 spp exceeds on
         * about half the balls a few pixels across (the sum's sd 0.4-0.5 px^2 of 4-6 px^2) */
        double tol_m = 0.03 * p.geom.area_px2;
        if (b.spp > 0) {
            const cv::Mat &pc = ball_pred(b);
            /* over the predicted coverage's bounding box (its silhouettes' 1 px edge), which holds
             * every nonzero term of the image's sum */
            const int i0 = std::max(0, (int)std::floor(p.geom.bbox_px[0]) - 2), i1 = std::min(pc.cols, (int)std::ceil(p.geom.bbox_px[2]) + 2);
            const int j0 = std::max(0, (int)std::floor(p.geom.bbox_px[1]) - 2), j1 = std::min(pc.rows, (int)std::ceil(p.geom.bbox_px[3]) + 2);
            double u = 0.0;
            for (int j = j0; j < j1; j++) {
                const float *row = pc.ptr<float>(j);
                for (int i = i0; i < i1; i++) {
                    const double a = std::clamp((double)row[i], 0.0, 1.0);
                    u += a * (1.0 - a);
                }
            }
            b.mass_sd = std::sqrt(REST_EDGE_KAPPA * coverage_noise_scale(b.spp) * u);
            tol_m = std::max(tol_m, 3.0 * b.mass_sd);
        }
        /* against the part a cushion or rail leaves seen (streak_prediction.table_hidden) */
        if (std::fabs(mm.m0 - p.geom.area_px2 * (1.0 - p.table_hidden)) > tol_m) b.flags |= BS_FLAG_MASS_MISMATCH;
    }
    if (b.from_plate) { /* signal units, not pixels of coverage: no area or spread to report */
        g->area_px2 = NAN;
        g->cov_px2[0] = g->cov_px2[1] = g->cov_px2[2] = NAN;
    }
}

/* The axis the methods measure along, into ax (and the result). On the coverage of a moving ball
 * whose measured covariance is elongated (eigenvalues more than 0.5 px^2 apart) its principal
 * direction is compared with the predicted axis (axis_mismatch beyond 2 degrees) and, for a
 * streak longer than the ball and not clipped, replaces it; otherwise the predicted axis.
 * Returns the measured covariance's larger eigenvalue (the at-rest check's spread). */
static double measure_axis(ball_run &b, double ax[2])
{
    const streak_prediction &p = *b.p;
    const bs_streak_geom *g = &b.r->measured;
    const double *pa = p.axis;
    /* axis: principal direction of the measured covariance when elongated */
    double tr = g->cov_px2[0] + g->cov_px2[2], dt = g->cov_px2[0] * g->cov_px2[2] - g->cov_px2[1] * g->cov_px2[1];
    double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - dt));
    double l1 = 0.5 * tr + disc, l2 = 0.5 * tr - disc;
    ax[0] = pa[0];
    ax[1] = pa[1];
    if (!b.at_rest && !b.from_plate && l1 - l2 > 0.5) {
        double ex = g->cov_px2[1], ey = l1 - g->cov_px2[0];
        if (std::hypot(ex, ey) < 1e-12) {
            ex = l1 - g->cov_px2[2];
            ey = g->cov_px2[1];
        }
        double nrm = std::hypot(ex, ey);
        ex /= nrm;
        ey /= nrm;
        if (ex * pa[0] + ey * pa[1] < 0) {
            ex = -ex;
            ey = -ey;
        }
        if (std::fabs(ex * pa[1] - ey * pa[0]) > std::sin(2.0 * PI / 180.0)) b.flags |= BS_FLAG_AXIS_MISMATCH;
        /* the measured axis only where it is well defined (long streak, not clipped);
         * otherwise the predicted one, which a wrong trajectory cannot exploit: the
         * profile along it then simply disagrees */
        if (!p.partial && p.geom.length_px > p.diameter) {
            ax[0] = ex;
            ax[1] = ey;
        }
    }
    b.r->axis[0] = ax[0];
    b.r->axis[1] = ax[1];
    return l1;
}

/* sum over the partial pixels of a (1 - a) |x - c|^2 over (sum a)^2: the centroid's variance (both
 * axes summed) per unit of the pixels' variance scale; *u: the sum of a (1 - a) (the mass's) */
static double centroid_noise(const cv::Mat &a, const double c[2], double *u)
{
    double M = 0, v = 0;
    *u = 0.0;
    for (int j = 0; j < a.rows; j++) {
        const float *row = a.ptr<float>(j);
        for (int i = 0; i < a.cols; i++) {
            const double x = std::clamp((double)row[i], 0.0, 1.0);
            M += row[i];
            if (!(x > 0.0 && x < 1.0)) continue;
            const double dx = i + 0.5 - c[0], dy = j + 0.5 - c[1];
            v += x * (1.0 - x) * (dx * dx + dy * dy);
            *u += x * (1.0 - x);
        }
    }
    return M > 0 ? v / (M * M) : 0.0;
}

/* A ball at rest for the whole exposure: no streak; check its position. The measured centroid cm
 * must be within tolerance + 3 sigma of the predicted cp (sigma: the centroid's sampling noise,
 * aliasing and hidden mass, REST_EDGE_KAPPA above; REST_POSITION_SIGMA without a known N), and the excess of the
 * measured larger second moment l1 over the predicted one within tol^2 / 12 + REST_MOTION_SIGMAS
 * of its noise (sampling and aliasing, above; without a model of the sampling, no spread like a
 * streak of more than REST_MOTION_PX); otherwise inconclusive "at_rest". The plate signal gives no position, and a
 * clipped or unreliable ball no check. */
static void rest_verdict(ball_run &b, const cv::Mat &alpha, const double cm[2], const double cp[2], double l1)
{
    const streak_prediction &p = *b.p;
    bs_streak_ball *r = b.r;
    bs_streak_geom *g = &r->measured;
    const unsigned flags = b.flags;
    const double tol = b.opt->tolerance;
    streak_set_method(r, "position");
    if (b.from_plate) {
        streak_set_method(r, "none");
        finish(r, BS_VERDICT_INCONCLUSIVE, flags, "at_rest while in the image: no streak; the plate signal gives no "
               "position check (no %s channel)", b.chan);
        return;
    }
    if (p.clipped || (flags & STREAK_FLAGS_UNRELIABLE)) {
        finish(r, BS_VERDICT_INCONCLUSIVE, flags, "at_rest, %s: no streak to measure",
               flags_text(flags & ~(unsigned)BS_FLAG_AT_REST, STREAK_FLAGS_UNRELIABLE | BS_FLAG_CLIPPED).c_str());
        return;
    }
    double de = std::hypot(cm[0] - cp[0], cm[1] - cp[1]);
    /* equivalent length of the measured excess second moment (a uniform streak) */
    double tr_p = p.geom.cov_px2[0] + p.geom.cov_px2[2];
    double dt_p = p.geom.cov_px2[0] * p.geom.cov_px2[2] - p.geom.cov_px2[1] * p.geom.cov_px2[1];
    double l1_p = 0.5 * tr_p + std::sqrt(std::max(0.0, 0.25 * tr_p * tr_p - dt_p));
    double ex = std::max(0.0, l1 - l1_p);
    double leq = std::sqrt(12.0 * ex);
    /* the largest equivalent length the noise allows: the excess's sigma along the measured
     * principal direction e (the eigenvector of l1; any direction for a round one) */
    double motion_px = REST_MOTION_PX;
    if (b.spp > 0) {
        const double *cv = g->cov_px2;
        double e[2] = {cv[1], l1 - cv[0]};
        if (std::hypot(e[0], e[1]) < 1e-12) e[0] = l1 - cv[2], e[1] = cv[1];
        const double en = std::hypot(e[0], e[1]);
        if (en > 0) e[0] /= en, e[1] /= en;
        else e[0] = 1, e[1] = 0;
        const double v = coverage_noise_scale(b.spp) * second_moment_noise(alpha, cm, e, l1 + PIXEL_VAR);
        const double alias = REST_ALIAS_PX2 / std::sqrt(std::max(0.5 * p.diameter, 1.0));
        motion_px = std::sqrt(12.0 * (tol * tol / 12.0 + REST_MOTION_SIGMAS * std::sqrt(v + alias * alias)));
    }
    for (int d = 0; d < 2; d++) {
        g->start_px[d] = g->end_px[d] = cm[d] + (p.geom.start_px[d] - cp[d]);
    }
    g->length_px = leq;
    /* the centroid's sigma: sampling noise and aliasing (above); without a model of the sampling
     * the fixed REST_POSITION_SIGMA */
    double pos_sigma = REST_POSITION_SIGMA;
    if (b.spp > 0) {
        const double al = REST_ALIAS_CENTRE_PX * std::pow(std::max(0.5 * p.diameter, 1.0), -1.5);
        const double scale = REST_EDGE_KAPPA * coverage_noise_scale(b.spp);
        double um = 0.0;
        const double vc = scale * centroid_noise(alpha, cm, &um);
        /* coverage missing from (or added to) the predicted silhouette beyond its noise:
         * something the prediction does not know hides part of the ball (a cushion's edge); mass
         * dA missing at the rim, at most a radius from the centre, moves the centroid by up to
         * dA r / M. dA^2 less the mass's noise variance (scale sum a (1 - a)) estimates dA^2 (the
         * break at 8 s, broadcast, 160x90, 4 spp: ball 9 at 5.5-5.75 of 6.83 px^2, its centre
         * 0.24 px off on average over 8 seeds at a sampling sigma of 0.1 px) */
        const double M = g->area_px2, dA = M - p.geom.area_px2;
        const double dA2 = std::max(0.0, dA * dA - scale * um);
        const double hid = M > 0.0 ? std::sqrt(dA2) * 0.5 * p.diameter / M : 0.0;
        pos_sigma = std::sqrt(vc + al * al + hid * hid);
    }
    r->error_px = de;
    r->uncertainty_px = pos_sigma;
    if (de > tol + 3.0 * pos_sigma)
        finish(r, BS_VERDICT_FAIL, flags, "predicted at rest, but its centre is %.2f px off the predicted position", de);
    else if (leq > motion_px)
        finish(r, BS_VERDICT_FAIL, flags, "predicted at rest, but its coverage is spread like a %.2f px streak (its "
               "noise allows %.2f px)", leq, motion_px);
    else
        finish(r, BS_VERDICT_INCONCLUSIVE, flags, "at_rest for the whole exposure: no streak to measure "
               "(centre within %.2f px of the predicted position; spread %.2f px, noise allows %.2f)", de, leq,
               motion_px);
}

/* A moving ball with an unreliable flag (occluded, curved, leaves_frame, saturated, not_found) is
 * not measured: inconclusive, the flags and, for a curved path or one never wholly inside, why. */
static void unreliable_verdict(ball_run &b)
{
    const unsigned flags = b.flags;
    std::string why = flags_text(flags, STREAK_FLAGS_UNRELIABLE);
    if (flags & BS_FLAG_CURVED)
        finish(b.r, BS_VERDICT_INCONCLUSIVE, flags, "%s: the centre path bends %.2f px off its chord within the exposure",
               why.c_str(), b.p->max_deviation);
    else if ((flags & BS_FLAG_LEAVES_FRAME) && b.p->nbehind > 0)
        finish(b.r, BS_VERDICT_INCONCLUSIVE, flags,
               "%s: behind the camera for %.0f %% of the exposure, never wholly inside the image while it moves",
               why.c_str(), 100.0 * b.p->nbehind / b.p->nsamples);
    else if (flags & BS_FLAG_LEAVES_FRAME)
        finish(b.r, BS_VERDICT_INCONCLUSIVE, flags, "%s: the ball is never wholly inside the image while it moves",
               why.c_str());
    else
        finish(b.r, BS_VERDICT_INCONCLUSIVE, flags, "%s", why.c_str());
}

/* Every method that applies, on alpha along ax about the fits' origin cm (cp: the predicted
 * centroid), into the result: the profile fit (on the plate signal with a free amplitude), the
 * moments (coverage, whole streak inside), the crossings and, on coverage wholly inside, the
 * shear (streak_camera.cpp): its error is the difference of the slopes (px per px) times the
 * ball's radius, what it moves the top of the ball against its centre. */
static double short_profile_sigma(const ball_run &b, double sc, double tf);

static void measure_methods(ball_run &b, const cv::Mat &alpha, const cv::Rect &roi, const double ax[2],
                            const double cm[2], const double cp[2])
{
    const streak_prediction &p = *b.p;
    bs_streak_ball *r = b.r;
    const bool from_plate = b.from_plate;

    /* ---- profile: the predicted time density fitted to the visible coverage ---- */
    double ra = 0.5 * p.diameter;
    double pc_u = (cp[0] - cm[0]) * ax[0] + (cp[1] - cm[1]) * ax[1];
    fit_out fit;
    if (from_plate) fit = plate_fit(alpha, p, ax, cm, pc_u, &b.ps->shade[(size_t)b.bi], &b.trust);
    else fit = marginal_fit(alpha, p, ax, cm, pc_u, b.c_floor, b.spp, b.mass_sd);
    if (fit.ok && from_plate) plate_method(fit, p, ax, cm, cp, pc_u, b.trust, &r->profile, &b.mid);
    /* the forward model (plate_fwd_fit): where it applies, its (b, k) and sandwich sigma replace
     * plate_profile's, without the footprint's systematic and width terms it does not have. Not
     * on a lossy image or plate (image_io_image.lossy: a JPEG's chroma, in which the signal lies
     * orthogonal to the cloth's colour, is subsampled and quantised): the scan's 1000 e- cells
     * through the sensor fitted gains of 0.5-1.1 at JPEG quality 50 and 0.8-1.0 at 100 (PNG at
     * 10^5 e-: 0.97-1.03, as without a sensor), and at quality 50 failed 3 correct balls of 20
     * frames within the gain rule (frame 11, ball 5: 1.73 +- 0.28 px; docs/streak.md) */
    if (from_plate && !b.img->lossy && !(b.opt->plate && b.opt->plate->lossy)) {
        const shade_field fld = shade_contrast_field(b.s, b.bi, p);
        plate_fwd_diag dg;
        const fit_out f2 = plate_fwd_fit(*b.ps, b.bi, b.s->nballs, b.img, b.opt->plate, alpha, b.pcolour, fld, p, ax,
                                         cm, pc_u, &dg);
        /* through the sensor the field is linear and the fit applies the tone curve after the
         * instants' sum (shade_field.linear): the frame holds the tone of each pixel's whole
         * exposure, not the sum of its instants' tones (they differ where the curve bends: the
         * ACES curve, the full well) */
        if (f2.ok && dg.npix >= PLATE_FWD_MIN_FITTED * dg.nband &&
            std::fabs(dg.g - 1.0) <= PLATE_FWD_MAX_GAIN_DEV && !(b.trust.clipped > 0.0)) {
            profile_method(f2, p, ax, cm, cp, pc_u, false, &r->profile, nullptr);
            b.mid = bs_streak_method();
            b.trust.negative = false;
        }
    } else if (fit.ok && !from_plate) {
        profile_method(fit, p, ax, cm, cp, pc_u, false, &r->profile, b.prof_sig);
    }
    /* a streak shorter than the ball at 16-4096 spp: the same time density fitted to its pixels
     * (streak_rim.cpp), whose (b, s) replace the column fit's in the profile's numbers; the column
     * fit stays the moments', the crossings' and the shear's noise scale (fo below) */
    fit_out fr;
    double pr_u = pc_u; /* the fit's predicted centroid along the axis from cm */
    if (!from_plate && !b.opt->columns_only && rim_applies(p, b.spp)) {
        const rim_out rm = rim_fit(alpha, p, ax, b.spp);
        if (rm.ok) {
            const double lp = p.geom.length_px, l2 = lp * lp;
            pr_u = (rm.cp[0] - cm[0]) * ax[0] + (rm.cp[1] - cm[1]) * ax[1];
            fr.ok = true;
            fr.npar = 3;
            fr.b = pr_u + rm.b;
            fr.pinned = !(rm.s > 0.0);
            fr.k = fr.pinned ? 0.0 : std::sqrt(rm.s) / lp;
            /* (b, s) to (b, k): ds = 2 k lp^2 dk, at the fit and at the prediction (k = 1) */
            fr.cov_pred[0] = rm.cov_pred[0];
            fr.cov_pred[1] = rm.cov_pred[2] / (2.0 * l2);
            fr.cov_pred[2] = rm.cov_pred[8] / (4.0 * l2 * l2);
            if (fr.pinned) {
                for (int q = 0; q < 3; q++) fr.cov[q] = fr.cov_pred[q];
            } else {
                const double g = 2.0 * fr.k * l2;
                fr.cov[0] = rm.cov[0];
                fr.cov[1] = rm.cov[2] / g;
                fr.cov[2] = rm.cov[8] / (g * g);
            }
            fr.s_hat = rm.s;
            fr.s_var = rm.cov[8];
            b.rim = true;
            profile_method(fr, p, ax, cm, cp, pr_u, false, &r->profile, b.prof_sig);
        }
    }
    const fit_out &pfit = b.rim ? fr : fit;
    if (pfit.ok && !from_plate && r->profile.applicable && r->profile.uncertainty_px > 0.0) {
        auto along = [&](const double x[2]) { return (x[0] - cm[0]) * ax[0] + (x[1] - cm[1]) * ax[1] - pr_u; };
        double sig_fit = 0.0; /* profile_method's largest term (the length or an end) */
        for (const double *x : {p.geom.start_px, p.geom.end_px}) {
            const double dd = along(x);
            sig_fit = std::max(sig_fit, std::sqrt(std::max({0.0, pfit.cov[0] + 2 * dd * pfit.cov[1] + dd * dd * pfit.cov[2],
                                                            pfit.cov_pred[0] + 2 * dd * pfit.cov_pred[1] + dd * dd * pfit.cov_pred[2]})));
        }
        const double lf = p.geom.length_px * std::sqrt(std::max(0.0, pfit.cov[2]));
        const double lq = p.geom.length_px * std::sqrt(std::max(0.0, pfit.cov_pred[2]));
        b.prof_sig0 = r->profile.uncertainty_px;
        if (pfit.pinned) {
            /* held at k = 0 the length is 0 and its interval [0, sqrt(3 sigma_s)], sigma_s = 2 Lp
             * sigma_L the noise of L^2 at the prediction (interval_pass): stated as a third of it
             * where that is more than the linear sigma (which about a zero length says nothing) */
            const double ss = 2.0 * p.geom.length_px * SIGMA_SCALE * p.geom.length_px * std::sqrt(std::max(0.0, pfit.cov_pred[2]));
            r->profile.uncertainty_px = std::max(r->profile.uncertainty_px, std::sqrt(ss / 3.0));
        }
        b.prof_sig_fit = SIGMA_SCALE * std::max({sig_fit, lf, lq});
        b.prof_sig_len[0] = SIGMA_SCALE * lf;
        b.prof_sig_len[1] = SIGMA_SCALE * lq;
        b.prof_sig_b = SIGMA_SCALE * std::sqrt(std::max({0.0, pfit.cov[0], pfit.cov_pred[0]}));
        if (pfit.cov_pred[0] > 0.0 && pfit.cov_pred[2] > 0.0 && std::isfinite(pfit.cov_pred[0] * pfit.cov_pred[2]))
            b.prof_rho = std::clamp(pfit.cov_pred[1] / std::sqrt(pfit.cov_pred[0] * pfit.cov_pred[2]), -1.0, 1.0);
        b.prof_db = pfit.b - pr_u;
        b.prof_d[0] = along(p.geom.start_px);
        b.prof_d[1] = along(p.geom.end_px);
        b.prof_ax[0] = ax[0];
        b.prof_ax[1] = ax[1];
    }
    b.prof_pinned = pfit.ok && pfit.pinned;
    b.fit_pinned = fit.ok && fit.pinned;
    if (b.prof_pinned && std::isfinite(pfit.s_hat) && pfit.s_var > 0.0) {
        b.prof_s_hat = pfit.s_hat;
        b.prof_sig_s = SIGMA_SCALE * std::sqrt(pfit.s_var);
    }
    /* the 2-D fit's sigma is the sampler's variance's (c = 1, or its chi^2 where larger), which
     * the image's pooled scale does not rescale: the RMS of the length read off its square now,
     * at least a third of its interval held at k = 0 (as the column fit's, streak_analyse_impl) */
    if (b.rim && r->profile.applicable) {
        const double ss = 2.0 * p.geom.length_px * b.prof_sig_len[1];
        double sg = short_profile_sigma(b, 1.0, 1.0);
        if (b.prof_pinned) sg = std::isfinite(sg) ? std::max(std::sqrt(ss / 3.0), sg) : std::sqrt(ss / 3.0);
        if (std::isfinite(sg) && sg > 0.0) r->profile.uncertainty_px = sg;
    }
    if (fit.ok && !from_plate && fit.c > 0.0) { /* for the image's pooled scale (streak_analyse_impl) */
        b.fit_c = fit.c_shape;
        b.fit_rr = fit.c_rr;
        b.fit_uh = fit.c_uh;
        /* the columns whose sum can vary less the fitted parameters (held at k = 0: the stretch
         * not among them) */
        b.fit_nu = std::max(0, fit.informative - fit.npar);
        b.fit_shape = fit.sampler_shape;
    }

    /* the other methods take the fit's column variances as they were before the bound: a fit held
     * at k = 0 is not given to them (it failed there) */
    const fit_out unfit;
    const fit_out &fo = fit.pinned ? unfit : fit;

    /* ---- moments (whole streak in the image, at most MOMENTS_MAX_HIDDEN of it behind a cushion
     * or rail: the coverage lacks the hidden part, and the moments compare with the visible
     * part's; streak_moments.cpp) ---- */
    if (!from_plate && !p.partial && p.table_hidden <= MOMENTS_MAX_HIDDEN)
        moments_method(p, r->measured, ax, cm, cp, fo, b.spp > 0 ? coverage_noise_scale(b.spp) : 0.0, ball_pred(b),
                       &r->moments);

    /* ---- crossings (fully moving at constant speed, longer than the ball, in frame) ---- */
    crossings_method(b.s, b.ball, p, alpha, roi, ax, cm, cp, fo, from_plate, b.flags, b.opt, r);

    /* ---- shear (streak_camera.cpp): what a rolling shutter does to a moving ball; its sigma
     * from the pixels' variances at the fit's column-variance scale (pooled afterwards, as the
     * moments'), or the sampler's where the fit failed ---- */
    if (!from_plate && !p.partial) {
        const double c_sh = fo.ok && fo.c > 0.0 ? fo.c : b.spp > 0 ? coverage_noise_scale(b.spp) : 0.0;
        streak_shear_out sh = streak_shear(alpha, p, ball_pred(b), c_sh);
        b.shear_pooled = sh.ok && sh.modelled && fo.ok && fo.c > 0.0;
        if (sh.ok) {
            b.sh->expected = sh.expected;
            b.sh->measured = sh.measured;
            b.sh->fit.applicable = 1;
            b.sh->fit.error_px = std::fabs(sh.measured - sh.expected) * ra;
            b.sh->fit.uncertainty_px = sh.sigma * ra * SIGMA_SCALE;
            b.sh->fit.start_px[0] = b.sh->fit.start_px[1] = b.sh->fit.end_px[0] = b.sh->fit.end_px[1] = NAN;
            b.sh->fit.length_px = NAN;
        }
    }
}

/* Which method reports, and which fails the ball if any. */
namespace {
struct method_choice {
    const bs_streak_method *primary = nullptr; /* reports; null: none has a sigma, none fails */
    const bs_streak_method *fail_m = nullptr;  /* the first off by more than tolerance + z sigma */
    const char *fail_name = nullptr;        /* and its name */
    int nchecks = 0;                        /* the checks that applied (fail_sigmas) */
    double z = 3.0;                         /* and their threshold */
};
} // namespace

/* The threshold, in sigmas, of each of a ball's m checks (the methods, the shear, the plate
 * midpoint), such that the m together fail a correct ball no more often than one check at 3 sigma
 * does (a normal's two tails, 2 Phi(-3) = 0.27 %): m 2 Phi(-z) = 2 Phi(-3) (Bonferroni's bound,
 * which holds whatever the checks' correlation; they measure one streak and are correlated, so the
 * family's risk is less). z = 3 for one check, 3.205 for two, 3.320 for three, 3.400 for four,
 * 3.460 for five. Each 3-sigma check alone had the ball's risk grow with its number of checks:
 * the whole scan on a846c04 failed the correct ball 12 of the 160x90, 4 spp cell's frame 1664 (its
 * 3.5 px streak read 0.92 px long by the profile, 2.59 +- 0.68 px off, 3.07 sigma beyond the
 * tolerance) that its moments read 0.92 +- 0.60 px off; over 200 render seeds of that frame the
 * profile's error over its sigma had RMS 1.05, so it was a tail the 105,300 verdicts make likely
 * (docs/streak.md). */
static double fail_sigmas(int m)
{
    if (m <= 1) return 3.0;
    const double a = std::erfc(3.0 / std::sqrt(2.0)) / m; /* each check's two-tailed risk */
    double lo = 3.0, hi = 8.0;
    for (int i = 0; i < 60; i++) {
        const double z = 0.5 * (lo + hi);
        (std::erfc(z / std::sqrt(2.0)) > a ? lo : hi) = z;
    }
    return 0.5 * (lo + hi);
}

static bool short_profile(const ball_run &b, const bs_streak_method *m);
static bool interval_fail(const ball_run &b, const bs_streak_method *m, double z);

/* Every applicable method must agree with the trajectory; the most precise one decides a pass and
 * gives the reported numbers. A method without an uncertainty estimate (the fit failed) is only a
 * cross-check for gross errors. The reported method's name, error, sigma and measured ends and
 * length go into the result. */
static method_choice choose_method(ball_run &b)
{
    bs_streak_ball *r = b.r;
    const double tol = b.opt->tolerance;
    method_choice ch;
    const bs_streak_method *&primary = ch.primary;
    const char *names[3] = {"crossings", "moments", b.from_plate ? "plate_profile" : "profile"};
    const bs_streak_method *ms[3] = {&r->crossings, &r->moments, &r->profile};
    bool any_fail = false;
    /* the checks that apply, and each one's threshold (fail_sigmas) */
    for (int q = 0; q < 3; q++) ch.nchecks += ms[q]->applicable ? 1 : 0;
    ch.nchecks += (b.sh->fit.applicable ? 1 : 0) + (b.mid.applicable ? 1 : 0);
    const double z = ch.z = fail_sigmas(ch.nchecks);
    for (int q = 0; q < 3; q++) {
        const bs_streak_method *m = ms[q];
        if (!m->applicable) continue;
        double sg = m->uncertainty_px > 0 ? m->uncertainty_px : tol;
        /* held at its bound the profile only bounds the length from above: no fail from it */
        const bool pinned = m == &r->profile && b.prof_pinned;
        /* a streak shorter than the ball: on its intervals about L^2 (interval_fail) */
        const bool off = short_profile(b, m) ? interval_fail(b, m, z) : m->error_px > tol + z * sg;
        if (off && !any_fail && !pinned) {
            any_fail = true;
            ch.fail_name = names[q];
            ch.fail_m = m;
        }
        if (m->uncertainty_px > 0 && (!primary || m->uncertainty_px < primary->uncertainty_px)) {
            primary = m;
            streak_set_method(r, names[q]);
        }
    }
    /* the shear only checks: it has no start or end to report */
    if (b.sh->fit.applicable && !any_fail && b.sh->fit.error_px > tol + z * b.sh->fit.uncertainty_px) {
        any_fail = true;
        ch.fail_name = "shear";
        ch.fail_m = &b.sh->fit;
    }
    /* through a plate, a streak shorter than the ball: the midpoint of its ends checks on its own */
    if (b.mid.applicable && !any_fail && b.mid.error_px > tol + z * b.mid.uncertainty_px) {
        any_fail = true;
        ch.fail_name = "plate_profile";
        ch.fail_m = &b.mid;
    }
    if (!primary && any_fail) {
        primary = ch.fail_m;
        streak_set_method(r, ch.fail_name);
    }
    if (primary) {
        bs_streak_geom *g = &r->measured;
        r->error_px = primary->error_px;
        r->uncertainty_px = primary->uncertainty_px;
        g->start_px[0] = primary->start_px[0];
        g->start_px[1] = primary->start_px[1];
        g->end_px[0] = primary->end_px[0];
        g->end_px[1] = primary->end_px[1];
        g->length_px = primary->length_px;
    }
    return ch;
}

/* Whether the streak is cut by the image border while the ball moves: the visible part [t0, t1]
 * starts after the shutter opens, or ends before it closes, within a sampled interval in which
 * the centre moves. */
static bool cut_while_moving(const streak_prediction &p, const streak_options *opt)
{
    bool cut_moving = false;
    const double close = opt->open + opt->shutter;
    for (int q = 0; q + 1 < p.nsamples; q++) {
        bool moving = p.c[q + 1][0] != p.c[q][0] || p.c[q + 1][1] != p.c[q][1];
        if (!moving) continue;
        if ((p.t0 > opt->open + 1e-12 && p.t[q] <= p.t0 && p.t[q + 1] >= p.t0) ||
            (p.t1 < close - 1e-12 && p.t[q] <= p.t1 && p.t[q + 1] >= p.t1))
            cut_moving = true;
    }
    return cut_moving;
}

/* A coverage profile fit held at k = 0 (marginal_fit: the columns of a streak shorter than the
 * ball read narrower than the ball at rest): its L^2 estimated without the bound, s_hat (may be
 * negative), into *s, and *ss raised to that estimate's sigma (the pooled scale's rescaling as for
 * the prediction's linearisation). The interval of L is then Neyman's about s_hat,
 * [sqrt(max(0, s_hat - 3 sigma_s)), sqrt(max(0, s_hat + 3 sigma_s))]: for the true L^2 = s it
 * misses s on each side with s_hat's tail beyond 3 sigma, as the interval about a fitted L^2 does;
 * the held L = 0 and [0, sqrt(3 sigma_s)] instead made the upper end as wide at s_hat = -2 sigma_s
 * as at 0. sigma_s is s_hat's sandwich on the pooled scale times Student's factor of the pool's
 * degrees of freedom (as the fit's linearisation there; without it (s_hat - Lp^2) / sigma_s over
 * the 606 sub-ball fits of the scan's first 63 frames at 450x300/144 spp had RMS 1.14, with it
 * 0.99), and at least the prediction's linearisation *ss. Where s_hat + 3 sigma_s < 0 no length
 * >= 0 fits within 3 sigma: a misfit, no pass. False where the fit was not held (or the estimate
 * was not made): *s, *ss unchanged. square_sigma: the noise of L^2 from the fit's linearisations
 * (interval_pass, below), sigma_s = 2 max(L sigma_fit, Lp sigma_pred). */
static double square_sigma(const ball_run &b, double lm)
{
    return 2.0 * std::max(lm * b.prof_f[0] * b.prof_sig_len[0], b.r->expected.length_px * b.prof_f[1] * b.prof_sig_len[1]);
}

static bool held_square(const ball_run &b, double *s, double *ss)
{
    if (!b.prof_pinned || !std::isfinite(b.prof_s_hat) || !(b.prof_sig_s > 0.0)) return false;
    *s = b.prof_s_hat;
    /* Student's factor of the pooled scale's degrees of freedom (the pool's own, once pooled) */
    const double dof = b.pool_dof > 0.0 ? b.pool_dof : b.fit_nu + COVERAGE_POOL_DOF;
    /* the 2-D fit's sigma is the sampler's variance's: no scale estimated, no Student's factor */
    *ss = std::max(*ss, (b.rim ? 1.0 : t_sigma_factor(dof)) * b.prof_f[1] * b.prof_sig_s);
    return true;
}

/* The stated sigma of a coverage profile streak shorter than the ball (NaN where it does not apply:
 * the plate signal, a streak cut by the frame or the slate, a streak or fit as long as the ball), on
 * the pooled scale sc with Student's factor tf. Its column sums measure L^2 (the profile's variance
 * grows by k^2 L^2 / 12), with noise sigma_s = 2 max(L sigma_fit, Lp sigma_pred) (square_sigma; held
 * at k = 0, at least its unconstrained estimate's, held_square), and the length read is
 * L_hat = sqrt(max(0, L^2 + e)): the sigma is the RMS of L_hat - Lp the measurement model predicts
 * at the truth (square_root_rms), sigma_s / 2 Lp for Lp^2 >> sigma_s and sqrt(sigma_s / sqrt(2 pi))
 * at Lp -> 0. Before, the larger of sigma_s / 2 L at the fitted L (which grows without bound as the
 * fit's L -> 0) and sigma_s / 2 Lp, and held at k = 0 sqrt(sigma_s / 3): RMS z 0.55-0.77 in the
 * scan's 4-16 spp cells (docs/streak.md). The ends move with the shift b and half the length's
 * change (an end at d along the axis from the fit's origin is off by db + (d / Lp) dL): their
 * sigma is the shift's and the length's with the prediction's correlation. The stated sigma is
 * the largest of the length's and the ends', as profile_method's. */
static double short_profile_sigma(const ball_run &b, double sc, double tf)
{
    const bs_streak_ball *r = b.r;
    if (b.from_plate || b.p->partial || !r->profile.applicable) return NAN;
    const double lp = r->expected.length_px, lm = r->profile.length_px;
    if (!(lp > 0.0) || !std::isfinite(lm) || !(std::max(lp, lm) < b.p->diameter)) return NAN;
    double ss = 2.0 * sc * tf * std::max(lm * b.prof_sig_len[0], lp * b.prof_sig_len[1]);
    if (b.prof_pinned && b.prof_sig_s > 0.0) ss = std::max(ss, sc * tf * b.prof_sig_s);
    if (!(ss > 0.0) || !std::isfinite(ss)) return NAN;
    const double sl = square_root_rms(lp, ss), sb = sc * tf * b.prof_sig_b;
    double sig = sl;
    for (int q = 0; q < 2; q++) {
        const double w = b.prof_d[q] / lp;
        sig = std::max(sig, std::sqrt(std::max(0.0, sb * sb + 2.0 * w * b.prof_rho * sb * sl + w * w * sl * sl)));
    }
    return sig;
}

/* Whether the coverage profile's result is of a streak shorter than the ball that short_profile_sigma
 * (and the interval rules) weigh through its square. */
static bool short_profile(const ball_run &b, const bs_streak_method *m)
{
    const bs_streak_ball *r = b.r;
    if (b.from_plate || b.p->partial || m != &r->profile || !(m->uncertainty_px > 0.0)) return false;
    const double lp = r->expected.length_px, lm = m->length_px;
    return lp > 0.0 && std::isfinite(lm) && lm >= 0.0 && std::max(lp, lm) < b.p->diameter;
}

/* A fail of a streak shorter than the ball (short_profile), the mirror of interval_pass: the
 * measurement wholly outside the tolerance at z sigma (the ball's checks' threshold, fail_sigmas;
 * 3 where it is the only check, and "3" below reads z). The length is read through its square, so
 * its 3-sigma interval is the one about L^2, [sqrt(max(0, L^2 - 3 sigma_s)), sqrt(L^2 + 3 sigma_s)]
 * (interval_pass's, its systematic x added), and the length fails when that interval lies wholly
 * outside Lp +- tolerance. The ends, linear in the shift and the stretch (an end at d from the
 * fit's origin is off by db + (d / Lp) dL along the axis), keep the rule "off by more than
 * tolerance + 3 sigma", sigma the stated one (short_profile_sigma: the largest of the length's
 * RMS and the ends'). With that stated sigma, far smaller than the linearisation at a small fitted
 * L, "off by more than tolerance + 3 sigma" on the length failed a correct ball (the scan's
 * 160x90, 4 spp frame 154, the explicit camera, ball 2: its 1.47 px streak read 0.11 px, L^2 3.2
 * sigma_s below Lp^2, "off by 1.36 +- 0.23 px"), whose interval [0, 1.33] px reaches Lp - tol. A
 * bound on the ends from the shift's 3-sigma range and the length's interval taken apart was tried
 * and not kept: at 1 spp the shift's own sigma is several times too small and it failed a correct
 * ball (96x54, 1 spp, ball 5, off by 1.16 +- 0.30 px) that the ends' stated sigma does not. */
static bool interval_fail(const ball_run &b, const bs_streak_method *m, double z)
{
    const bs_streak_ball *r = b.r;
    const double tol = b.opt->tolerance, lp = r->expected.length_px, lm = m->length_px;
    const double f = std::max(b.prof_f[0], b.prof_f[1]);
    const double x = f * std::sqrt(std::max(0.0, b.prof_sig0 * b.prof_sig0 - b.prof_sig_fit * b.prof_sig_fit));
    const double ss = square_sigma(b, lm), sh = lm * lm;
    const double lo = std::max(0.0, std::sqrt(std::max(0.0, sh - z * ss)) - z * x);
    const double hi = std::sqrt(std::max(0.0, sh + z * ss)) + z * x;
    if (lo > lp + tol || hi < lp - tol) return true;
    const double ds = std::hypot(m->start_px[0] - r->expected.start_px[0], m->start_px[1] - r->expected.start_px[1]);
    const double de = std::hypot(m->end_px[0] - r->expected.end_px[0], m->end_px[1] - r->expected.end_px[1]);
    return std::max(ds, de) > tol + z * m->uncertainty_px;
}

/* A pass by the 3-sigma intervals of the coverage profile's length and ends, where the rule "within
 * tolerance and 3 sigma <= tolerance" cannot decide: mostly sub-pixel streaks, whose length's
 * sigma linearised about a near-zero length is large though the column sums measure it well.
 * - The length. For a streak shorter than the ball the column profile sees the length through its
 *   square (the profile's variance grows by k^2 L^2 / 12; docs/streak.md), so the fit's noise is
 *   that of L^2: sigma_s = 2 max(L sigma_fit, Lp sigma_pred), the length's sigma from the fit's
 *   covariance linearised at the fit (at L) and at the prediction (at Lp), each times its own
 *   length (d L^2 = 2 L dL). A length is not negative: the interval of its noise part is
 *   [sqrt(max(0, L^2 - 3 sigma_s)), sqrt(L^2 + 3 sigma_s)]. What the stated sigma holds beyond the
 *   fit's covariance (systematic terms: x^2 = stated^2 - the fit's largest term^2, times the
 *   pooled rescaling since) is taken linear in L and added to both ends (3 x): a systematic does
 *   not shrink as L^2's noise does, so a sigma raised elsewhere passes fewer balls, never more.
 *   A streak as long as the ball or longer: [max(0, L - 3 sigma), L + 3 sigma], the stated sigma.
 * - The ends, which no bound at zero holds: the profile maps every predicted point u (along the
 *   axis, from the fit's origin) to b + k u, so an end's error along the axis is db + (k - 1) d,
 *   d its distance from the origin: each end lies within |across| + |db| + 3 sigma_b +
 *   |d| max|k - 1| of its predicted place, k over the length's interval (k = L / Lp), sigma_b
 *   the shift's from the same covariance plus x in quadrature, across its measured offset across
 *   the axis (the two 3-sigma bounds added: conservative whatever their correlation).
 * Pass when the length's interval lies within Lp +- tolerance and the ends' bound within the
 * tolerance (ISO 14253-1's conformance: the measurement's interval inside the tolerance zone);
 * *lo, *hi the length's interval, *ends the ends' bound. */
static bool interval_pass(const ball_run &b, const bs_streak_method *m, double *lo, double *hi, double *ends)
{
    const bs_streak_ball *r = b.r;
    const double tol = b.opt->tolerance;
    if (b.from_plate || b.p->partial || m != &r->profile || !(b.prof_sig0 > 0.0) || !(m->uncertainty_px > 0.0)) return false;
    const double sg = m->uncertainty_px, lp = r->expected.length_px, lm = m->length_px;
    if (!std::isfinite(lm) || !std::isfinite(sg) || !(lm >= 0.0)) return false;
    /* the pooled scale's rescaling since measure_methods, of the fit's and the prediction's
     * linearisation (Student's factor in the first), and the larger for the rest */
    const double f0 = b.prof_f[0], f1 = b.prof_f[1], f = std::max(f0, f1);
    const double x = f * std::sqrt(std::max(0.0, b.prof_sig0 * b.prof_sig0 - b.prof_sig_fit * b.prof_sig_fit));
    if (std::max(lp, lm) < b.p->diameter) {
        double sh = lm * lm, ss = square_sigma(b, lm);
        /* held at k = 0 the fitted L = 0 says only that L^2 wanted to be negative: the interval is
         * the one about its unconstrained estimate (held_square) */
        if (held_square(b, &sh, &ss) && sh + 3.0 * ss < 0.0) return false;
        *lo = std::max(0.0, std::sqrt(std::max(0.0, sh - 3.0 * ss)) - 3.0 * x);
        *hi = std::sqrt(std::max(0.0, sh + 3.0 * ss)) + 3.0 * x;
    } else {
        *lo = std::max(0.0, lm - 3.0 * sg);
        *hi = lm + 3.0 * sg;
    }
    const double dl = std::max(*hi - lp, lp - *lo);
    if (!(lp > 0.0)) return false;
    /* the stretch's range, and each end's worst place: its measured offset across the axis, the
     * shift's 3-sigma bound and the stretch's range times the end's distance from the fit's origin */
    const double kr = std::max(std::fabs(*lo / lp - 1.0), std::fabs(*hi / lp - 1.0));
    const double sb = std::hypot(f * b.prof_sig_b, x);
    const double nx[2] = {-b.prof_ax[1], b.prof_ax[0]};
    *ends = 0.0;
    for (int q = 0; q < 2; q++) {
        const double *me = q ? m->end_px : m->start_px, *ex = q ? r->expected.end_px : r->expected.start_px;
        const double across = std::fabs((me[0] - ex[0]) * nx[0] + (me[1] - ex[1]) * nx[1]);
        *ends = std::max(*ends, across + std::fabs(b.prof_db) + 3.0 * sb + std::fabs(b.prof_d[q]) * kr);
    }
    return dl <= tol && *ends <= tol;
}

/* The verdict of a measured moving ball: fail when some method is off by more than tolerance +
 * 3 sigma, pass when the reporting one is within the tolerance with 3 sigma <= tolerance,
 * otherwise inconclusive with the reason (no method has a sigma, too imprecise, and on the plate
 * signal a streak cut by the border while moving). */
static void give_verdict(ball_run &b, const method_choice &ch)
{
    const streak_prediction &p = *b.p;
    const streak_options *opt = b.opt;
    bs_streak_ball *r = b.r;
    const double tol = opt->tolerance;
    const bool from_plate = b.from_plate;
    const bs_streak_method *primary = ch.primary;
    double ilo = NAN, ihi = NAN, iends = NAN; /* interval_pass's (NaN: not computed) */
    /* a profile held at k = 0: its unconstrained L^2 (held_square), for the reason */
    double hs = NAN, hss = square_sigma(b, r->profile.length_px);
    std::string held;
    if (primary == &r->profile && held_square(b, &hs, &hss)) {
        char buf[96];
        snprintf(buf, sizeof buf, "; held at k = 0, L^2 %.3g +- %.3g px^2", hs, hss);
        held = buf;
    }
    /* on the plate signal, a streak cut by the image border while the ball moves has a
     * single ramp: with the amplitude free nothing but photometry fixes its length, so no
     * verdict either way (the fit's numbers are still reported) */
    if (from_plate && p.partial && cut_while_moving(p, opt)) {
        const bool enters = p.t0 > opt->open + 1e-12, leaves = p.t1 < opt->open + opt->shutter - 1e-12;
        if (p.clipped)
            finish(r, BS_VERDICT_INCONCLUSIVE, b.flags | BS_FLAG_LEAVES_FRAME,
                   "leaves_frame: %s the image while moving; with a free amplitude the visible part does not fix "
                   "the length (plate_profile %.1f px)",
                   enters && leaves ? "enters and leaves" : enters ? "enters" : "leaves",
                   r->profile.applicable ? r->profile.length_px : NAN);
        else
            finish(r, BS_VERDICT_INCONCLUSIVE, b.flags,
                   "below_slate: drops into pocket %d while moving; with a free amplitude the part above the slate "
                   "does not fix the length (plate_profile %.1f px)", p.pocket,
                   r->profile.applicable ? r->profile.length_px : NAN);
    } else if (from_plate && (b.trust.spots || b.trust.negative || b.ps->off_cloth[(size_t)b.bi] > PLATE_MAX_OFF_CLOTH) &&
               primary) {
        /* the plate signal's footprint is not the ball's silhouette: the fit's numbers are reported,
         * no verdict either way (docs/streak.md, "Against a clean plate") */
        if (b.ps->off_cloth[(size_t)b.bi] > PLATE_MAX_OFF_CLOTH)
            finish(r, BS_VERDICT_INCONCLUSIVE, b.flags,
                   "no cloth behind %.0f %% of it (a pocket's hole, a rail; > %.0f %%), the contrast model's "
                   "background (plate_profile off by %.3g +- %.3g px)",
                   100.0 * b.ps->off_cloth[(size_t)b.bi], 100.0 * PLATE_MAX_OFF_CLOTH, primary->error_px,
                   primary->uncertainty_px);
        else if (b.trust.spots)
            finish(r, BS_VERDICT_INCONCLUSIVE, b.flags,
                   "contrast in spots: spread over %.2g of its silhouette (contrast model; < %.2g), not its footprint "
                   "(plate_profile off by %.3g +- %.3g px)",
                   b.trust.spread, PLATE_MIN_SPREAD, primary->error_px, primary->uncertainty_px);
        else
            finish(r, BS_VERDICT_INCONCLUSIVE, b.flags,
                   "the fitted footprint is negative at its rim or centre: its width traded for length (plate_profile "
                   "off by %.3g +- %.3g px)", primary->error_px, primary->uncertainty_px);
        /* and no sigma is stated for it: the ball is not measured (the fit stays in r->profile) */
        streak_set_method(r, "none");
        r->error_px = NAN;
        r->uncertainty_px = 0.0;
    } else if (ch.fail_m) {
        streak_set_method(r, ch.fail_name);
        r->error_px = ch.fail_m->error_px;
        r->uncertainty_px = ch.fail_m->uncertainty_px;
        /* the result's measured ends and length are the failing method's, whose error it states
         * (choose_method gave it the reporting one's); the shear has none, and keeps those */
        if (std::isfinite(ch.fail_m->length_px)) {
            bs_streak_geom *g = &r->measured;
            for (int d = 0; d < 2; d++) {
                g->start_px[d] = ch.fail_m->start_px[d];
                g->end_px[d] = ch.fail_m->end_px[d];
            }
            g->length_px = ch.fail_m->length_px;
        }
        char thr[64] = "";
        if (ch.nchecks > 1) snprintf(thr, sizeof thr, "; %.2f sigma for %d checks", ch.z, ch.nchecks);
        finish(r, BS_VERDICT_FAIL, b.flags, "off by %.2f +- %.2f px (%s%s; tolerance %.2f px%s)", ch.fail_m->error_px,
               ch.fail_m->uncertainty_px, ch.fail_name, ch.fail_m == &b.mid ? ", the midpoint of start and end" : "",
               tol, thr);
    } else if (!primary) {
        finish(r, BS_VERDICT_INCONCLUSIVE, b.flags | (p.clipped ? (unsigned)BS_FLAG_LEAVES_FRAME : 0u), "%s",
               p.clipped ? (from_plate ? "leaves_frame: the plate_profile fit on the visible part failed (with a free "
                                         "amplitude the length needs both ends of the streak, or a rest phase, in the frame)"
                                       : "leaves_frame: the profile fit on the visible part failed (too little of it, or too noisy)")
                         : from_plate ? "the plate_profile fit failed (too noisy, or too little contrast against the plate)"
                                      : "the profile fit failed (too noisy) and no other method applies");
    } else if ((primary->error_px > tol || 3.0 * primary->uncertainty_px > tol) &&
               interval_pass(b, primary, &ilo, &ihi, &iends)) {
        finish(r, BS_VERDICT_PASS, b.flags, "within the tolerance at 3 sigma: length in [%.2f, %.2f] px (predicted %.2f), "
               "ends within %.2f px (%s, +-%.2f px%s)", ilo, ihi, p.geom.length_px, iends, r->method, primary->uncertainty_px,
               held.c_str());
    } else if (primary->error_px > tol || 3.0 * primary->uncertainty_px > tol) {
        /* too imprecise to pass, not clearly wrong */
        const bool enters = p.t0 > opt->open + 1e-12, leaves = p.t1 < opt->open + opt->shutter - 1e-12;
        const char *why = "measurement uncertainty";
        if (!p.clipped && p.nbelow > 0) why = "below_slate: drops into a pocket during the exposure";
        if (p.clipped) {
            b.flags |= BS_FLAG_LEAVES_FRAME;
            why = enters && leaves ? "leaves_frame: enters and leaves the image during the exposure"
                  : enters         ? "leaves_frame: enters the image during the exposure"
                                   : "leaves_frame: leaves the image during the exposure";
        }
        /* where interval_pass weighed it, its intervals say which side is not inside the tolerance
         * (the length's lower end where the noise of L^2 reaches zero, its upper end, or an end) */
        if (std::isfinite(ilo) && std::isfinite(ihi) && std::isfinite(iends) && !p.clipped && p.nbelow == 0)
            finish(r, BS_VERDICT_INCONCLUSIVE, b.flags, "measurement uncertainty; profile's 3-sigma length [%.2f, %.2f] px "
                   "(predicted %.2f), ends within %.2f px: not inside the tolerance %.2f px%s", ilo, ihi, p.geom.length_px,
                   iends, tol, held.c_str());
        else if (!held.empty() && hs + 3.0 * hss < 0.0 && !p.clipped && p.nbelow == 0)
            finish(r, BS_VERDICT_INCONCLUSIVE, b.flags, "misfit: the profile held at k = 0 reads L^2 %.3g +- %.3g px^2, "
                   "no length >= 0 within 3 sigma (predicted %.2f px)", hs, hss, p.geom.length_px);
        else
            finish(r, BS_VERDICT_INCONCLUSIVE, b.flags, "%s; %s fixes it to +-%.2f px, a verdict needs 3 sigma <= %.2f px (off by %.2f px)",
                   why, r->method, primary->uncertainty_px, tol, primary->error_px);
    } else {
        finish(r, BS_VERDICT_PASS, b.flags, "within %.2f +- %.2f px (%s)", primary->error_px, primary->uncertainty_px, r->method);
    }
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
    if (image_io_check_finite(img, "image", err, errlen) != 0) return ST_INPUT;
    if (opt->plate && image_io_check_finite(opt->plate, "plate", err, errlen) != 0) return ST_INPUT;
    const int W = img->width, H = img->height;
    const double tol = opt->tolerance;
    rep->pub.width = W;
    rep->pub.height = H;
    rep->pub.shutter_open_s = opt->open;
    rep->pub.shutter_s = opt->shutter;
    rep->pub.tolerance_px = tol;
    rep->pub.shutter_curve = opt->curve.kind;
    rep->pub.readout_s = opt->rolling.readout;
    rep->pub.nballs = s->nballs;

    std::vector<ball_ctx> balls((size_t)s->nballs);
    for (int i = 0; i < s->nballs; i++) {
        balls[(size_t)i].pred.reset(new streak_prediction);
        if (streak_predict(s, i, opt, balls[(size_t)i].pred.get(), err, errlen) != 0) return -1;
    }

    /* ---- clean plate: the difference with the plate's own colour projected out (shadows), and
     * the predicted coverage of every ball the plate lacks (those whose centre moves) ---- */
    plate_state ps;
    if (plate_prepare(s, img, opt->plate, balls, ps, err, errlen) != 0) return -1;

    bool any_coverage = false; /* the image carries the renderer's coverage of some ball */
    for (int i = 0; i < img->nextra && !any_coverage; i++)
        any_coverage = strncmp(img->extra[i].name, "cov.", 4) == 0;
    const int cov_spp = any_coverage ? coverage_samples(img) : 0;
    const double c_floor = coverage_noise_floor(cov_spp);

    std::vector<ball_run> measured; /* the balls whose coverage fit has a modelled scale */
    for (int bi = 0; bi < s->nballs; bi++) {
        const streak_prediction &p = *balls[(size_t)bi].pred;
        ball_run b = {s, img, opt, &ps, bi, &s->balls[bi], &p, &rep->pub.balls[bi], &rep->shear[bi], p.moving_fraction <= 0.0};
        snprintf(b.chan, sizeof b.chan, "cov.%d", b.ball->number);
        b.c_floor = c_floor;
        b.spp = cov_spp;
        result_begin(b.r, b.ball, p);

        /* ---- flags: from the prediction, and whether a nearer ball hides this one at some
         * instant; the path for the contract ---- */
        b.flags = prediction_flags(p);
        for (int bj = 0; bj < s->nballs; bj++)
            if (bj != bi && occluded_by(p, *balls[(size_t)bj].pred)) {
                b.flags |= BS_FLAG_OCCLUDED;
                break;
            }
        b.path = path_length_px(p);

        /* ---- below the slate (in a pocket) all exposure: hidden, its own verdict; partly below
         * and never wholly above it and inside the image while moving: nothing to measure ---- */
        if (p.nbelow == p.nsamples) {
            finish(b.r, BS_VERDICT_HIDDEN, b.flags,
                   "hidden: below the slate, in pocket %d, for the whole exposure (%.0f %% of its silhouette seen "
                   "through the hole): not measured", p.pocket, 100.0 * p.visible_fraction);
            continue;
        }
        if (p.nbelow > 0 && !(b.flags & STREAK_FLAGS_UNRELIABLE) &&
            (p.t1 <= p.t0 || (!b.at_rest && !(p.geom.length_px > 0.0)))) {
            finish(b.r, BS_VERDICT_INCONCLUSIVE, b.flags,
                   "below_slate: drops into pocket %d, and never moves while wholly above the slate and inside the "
                   "image", p.pocket);
            continue;
        }

        /* ---- the signal: coverage, or image - plate; where it is ---- */
        cv::Mat alpha;
        if (!ball_signal(b, any_coverage, alpha)) continue;
        cv::Rect roi;
        if (!find_signal(b, alpha, roi)) continue;

        /* ---- the measured geometry and the axis ---- */
        measure_moments(b, alpha, roi);
        double ax[2];
        const double l1 = measure_axis(b, ax);
        /* origin of the fits: the measured centroid, or on the plate signal (whose centroid is
         * the ball's contrast's, not its coverage's) the predicted one */
        const double *cp = p.geom.centroid_px, *cm = b.from_plate ? cp : b.r->measured.centroid_px;

        /* ---- a ball at rest for the whole exposure: no streak; check its position ---- */
        if (b.at_rest) {
            rest_verdict(b, alpha, cm, cp, l1);
            continue;
        }
        if (b.flags & STREAK_FLAGS_UNRELIABLE) {
            unreliable_verdict(b);
            continue;
        }

        /* ---- the methods, the choice of the reporting one, the verdict ---- */
        measure_methods(b, alpha, roi, ax, cm, cp);
        b.pred.release(); /* its last use: the balls kept for the pooled scale need no image each */
        give_verdict(b, choose_method(b));
        if (b.fit_c > 0.0) measured.push_back(b);
    }
    /* The column-variance scale c of each ball's coverage fit, estimated from its own residuals,
     * has as many degrees of freedom as it has columns less two: for balls a few pixels across
     * that is a handful, and the sigma it gives is itself off by a factor of 2 from seed to seed
     * (the break at 160x90 and 1024 spp: one 0.86 px streak's sigma 0.006-0.027 px over four
     * seeds, its error 0.013-0.056). The image's other balls have the same sampler and samples per
     * pixel: their residuals pooled, sum r^2 / sum u (1 - h), are the prior the ball's own estimate
     * is combined with, weighted as COVERAGE_POOL_DOF columns (a scaled inverse chi^2 prior's
     * posterior mean), c = (nu c_own + nu0 c_pool) / (nu + nu0), floored as before. Every sigma
     * that comes from the fit's column variances (profile, moments, crossings) scales as sqrt(c),
     * so each is rescaled and the verdict given again.
     * An error over a scale estimated with nu + nu0 degrees of freedom is Student's t, not normal
     * (the posterior predictive of the scaled inverse chi^2), and the balls' scales differ more
     * than their chi^2 allows (the break at 450x300/144 spp and 160x90/1024 spp, 23 frames, 421
     * fits: the variance of c_own / c_pool is 1.16, 0.43, 0.21 at nu = 5-9, 10-15, 16-39 against
     * chi^2's 0.27, 0.15, 0.09), so the pool is no stronger a prior than its 3 columns. At nu + nu0 =
     * 16 t puts 0.85 % beyond 3 (a normal 0.27 %): the scan's profile tails, 0.35-1.9 % of the
     * conclusive balls beyond 3 sigma, short streaks of a ball 3-9 px across with 7-15 columns,
     * whose errors at 4096 spp are within 0.015 px (no systematic of the model; docs/streak.md).
     * The profile's sigma is therefore the t's: its 3-sigma interval covers what a normal's does,
     * sigma x t_nu^-1(Phi(3)) / 3 (t_sigma_factor; 1.18 at 16, 1.32 at 10), for the sigma
     * linearised at the fit; the one linearised at the prediction, the larger for a sub-pixel
     * streak, where it overstates the spread (docs/streak.md: RMS z 0.6-0.7 at 4-8 spp), is kept
     * as it is: the stated sigma is the larger of the two; but a streak shorter than the ball
     * states the RMS of its square's model (short_profile_sigma), Student's factor on its sigma_s.
     * A fit held at k = 0 (marginal_fit: the columns of a streak shorter than the ball read
     * narrower than the ball at rest) takes the pool too, on its whole length interval (its own
     * scale alone, from the 3-5 partial columns of a ball 3 px across, gave 5 of the 9 profile
     * results beyond 3 sigma of the whole scan's 160x90, 1024 spp cell, e.g. a scale 28 times the
     * pool's below it); it gives nothing to the pool (residuals of a fit at its bound), and its
     * moments and crossings, not fitted on its columns, are left as they are. */
    if (!measured.empty()) {
        /* two pools: the fits whose column variances are the sampler's (their scale c ~ 1) and
         * those of the single scale of a (1 - a) (the same image has one kind, from its N) */
        double prr[2] = {0.0, 0.0}, puh[2] = {0.0, 0.0}, pnu[2] = {0.0, 0.0};
        for (const ball_run &b : measured) {
            if (b.fit_pinned) continue; /* it takes the pool, gives nothing to it (below) */
            prr[b.fit_shape] += b.fit_rr;
            puh[b.fit_shape] += b.fit_uh;
            pnu[b.fit_shape] += b.fit_nu;
        }
        for (ball_run &b : measured) {
            const int kind = b.fit_shape;
            /* a fit with no residual degrees of freedom (marginal_fit's exact fit) has its model's
             * scale, fit_c, and no residuals to weigh: nu = 0 */
            const double own = b.fit_uh > 0.0 ? b.fit_rr / b.fit_uh : b.fit_c, nu = (double)b.fit_nu;
            const double c_pool = puh[kind] > 0.0 ? prr[kind] / puh[kind] : own;
            /* with the sampler's shape the balls' scales are one scale (the seeds' column variance
             * over the model's 0.98-1.00, tests/test_streak_colvar.cpp): the pool weighs as the
             * other balls' informative columns, up to COVERAGE_POOL_DOF_SHAPE; with the single
             * scale, whose balls differ more than their chi^2 allows, as COVERAGE_POOL_DOF */
            const double others = pnu[kind] - (b.fit_pinned ? 0.0 : nu);
            const double nu0 = kind ? std::max(COVERAGE_POOL_DOF, std::min(others, COVERAGE_POOL_DOF_SHAPE))
                                    : COVERAGE_POOL_DOF;
            const double floor_c = kind ? COVERAGE_SCALE_FLOOR : b.c_floor;
            /* with the sampler's shape its model's own scale, 1, is a prior too, worth
             * COVERAGE_MODEL_DOF columns: a ball alone in its image (the pocket scenes) has no
             * other fit to pool with, and its own c 1-3 degrees of freedom */
            const double nm = kind ? COVERAGE_MODEL_DOF : 0.0;
            const double c = std::max((nu * own + nu0 * c_pool + nm * 1.0) / (nu + nu0 + nm), floor_c);
            const double sc = std::sqrt(c / b.fit_c), tf = t_sigma_factor(nu + nu0 + nm);
            b.pool_dof = nu + nu0 + nm;
            /* the moments' and the crossings' sigma are the pooled scale's through and through
             * (their pixels' variances c a (1 - a)): Student's t as a whole. Before, the moments
             * had sqrt(c / c_fit) only: over the whole scan (docs/verifier-scan.md, 25cb88a) their
             * RMS z was 1.10-1.37 and z > 3 for 1.0-2.0 % at 16-1024 spp, t's at nu = 10-16 */
            for (bs_streak_method *m : {&b.r->moments, &b.r->crossings})
                if (!b.fit_pinned && m->applicable && m->uncertainty_px > 0.0) m->uncertainty_px *= sc * tf;
            /* and the shear's, from the same pixels' variances (streak_camera.cpp) */
            if (b.shear_pooled && b.sh->fit.applicable) b.sh->fit.uncertainty_px *= sc * tf;
            /* the profile's: the 3-sigma interval of Student's t with the scale's nu + nu0 degrees
             * of freedom (above), for its sigma linearised at the fit */
            const double short_sig = short_profile_sigma(b, sc, tf);
            if (b.rim) {
                /* the 2-D fit's: as measure_methods stated it */
            } else if (b.r->profile.applicable && b.r->profile.uncertainty_px > 0.0 && std::isfinite(short_sig) && !b.prof_pinned) {
                /* shorter than the ball: the RMS of the length read off its square */
                b.r->profile.uncertainty_px = short_sig;
                b.prof_f[0] = sc * tf;
                b.prof_f[1] = sc;
            } else if (b.r->profile.applicable && b.r->profile.uncertainty_px > 0.0 && !b.prof_pinned) {
                b.r->profile.uncertainty_px = sc * std::max(b.prof_sig[0] * tf, b.prof_sig[1]);
                b.prof_f[0] = sc * tf;
                b.prof_f[1] = sc;
            } else if (b.r->profile.applicable && b.r->profile.uncertainty_px > 0.0) {
                /* held at k = 0 the fit's spread is the prediction's (marginal_fit), and so is the
                 * length's interval [0, sqrt(3 sigma_s)] (measure_methods), sigma_s = 2 Lp sigma_L
                 * the noise of L^2 linearised at the prediction, linear in the column noise: both
                 * take the pooled scale, sc, and as the prediction's linearisation above, not t */
                const double lp = b.p->geom.length_px, ss = 2.0 * lp * b.prof_sig_len[1] * sc;
                b.r->profile.uncertainty_px = std::max(sc * std::max(b.prof_sig[0], b.prof_sig[1]), std::sqrt(ss / 3.0));
                /* shorter than the ball, at least the RMS of its square's model (short_profile_sigma),
                 * but not less than a third of its interval: the RMS is over every reading, and
                 * held at k = 0 the reading is L_hat = 0, off by all of Lp, which the model gives
                 * probability Phi(-Lp^2 / sigma_s): at Lp^2 = 2 sigma_s, 2.3 % of the readings at
                 * 3.5 RMS. With the RMS alone the scan's profile results beyond 3 sigma at 4-16 spp
                 * were mostly these (0.07-0.29 % -> 0.21-1.14 % of a cell, 320x180/16: 9 of 12
                 * held at k = 0; docs/streak.md); a third of [0, sqrt(3 sigma_s)] puts L_hat = 0
                 * beyond 3 sigma only where Lp^2 > 3 sigma_s, Phi(-3) of the readings. And not the
                 * linear sigma above: for a sub-pixel streak the length's linearised at the
                 * prediction is sigma_s / 2 Lp, without bound as Lp -> 0 (the side scene at 160x90
                 * and 4 spp: 2-70 px stated on streaks of 0.01-0.25 px, z ~ 0.1 on 196 held fits),
                 * which the unheld fits' sigma left for the RMS of the same model (2026-12-25) */
                if (std::isfinite(short_sig)) b.r->profile.uncertainty_px = std::max(std::sqrt(ss / 3.0), short_sig);
                b.prof_f[0] = b.prof_f[1] = sc;
            }
            give_verdict(b, choose_method(b));
        }
    }
    /* the run's outcome, as the public report carries it */
    rep->pub.status = streak_report_status(rep);
    rep->pub.failed = rep->pub.status == BS_STREAK_FAILED;
    streak_report_summary(rep, rep->pub.summary, sizeof rep->pub.summary);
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