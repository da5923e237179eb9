/* streak_measure.h — internal to the streak analyser: what the measuring methods share.
 *
 * streak_measure.cpp drives the analysis of each ball (flags, the contract, the measured
 * geometry, the verdict, see its file comment); each method is its own file:
 *   streak_profile.cpp    the predicted time density fitted to the coverage's column sums
 *                         ("profile"), the fit the other methods take their noise from;
 *   streak_moments.cpp    the image moments and the "moments" method;
 *   streak_crossings.cpp  the projected profile and its 50%-of-plateau crossings ("crossings");
 *   streak_plate.cpp      the clean-plate path: image minus plate, the plate signal of a ball and
 *                         its fit with a free amplitude ("plate_profile").
 * Not part of streak.h's interface; C++ only.
 */
#ifndef BREAKSHOT_STREAK_MEASURE_H
#define BREAKSHOT_STREAK_MEASURE_H

#include "streak.h"

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

namespace streak_internal {

constexpr double PIXEL_VAR = 1.0 / 12.0; /* variance of a unit pixel along any axis */
/* Stated sigma = SIGMA_SCALE x the cluster-robust estimate (calibrated against the spread of
 * actual errors over render seeds, see docs/streak.md). */
constexpr double SIGMA_SCALE = 1.0;
/* The shortest streak the moments method measures: its length is sqrt(12 x the excess of the
 * second moment over the silhouette's), and that excess aliases on the pixel grid and picks up
 * coverage noise (+-0.015 px^2 at 144 spp, 0.35 px^2 at 4 spp: a ball moving 0.06 px measured
 * as a 2.0 +- 0.46 px streak on the break), so below this many px the moments say nothing of a
 * length (as for a ball at rest, streak_measure.cpp) and the method does not apply. */
constexpr double MOMENTS_MIN_LENGTH_PX = 2.0;
/* The largest part of a ball's silhouette (time-averaged) a cushion or rail may hide for the
 * moments: they compare with the visible part's moments (streak_moments.cpp), which the
 * prediction samples on 16 x 16 points of each silhouette; beyond a quarter hidden not applied. */
constexpr double MOMENTS_MAX_HIDDEN = 0.25;
/* The most samples per pixel coverage_samples looks for (a 64 x 64 stratified pixel). */
constexpr int STREAK_MAX_COVERAGE_SAMPLES = 4096;

/* Plate path constants (see streak_plate.cpp). */
constexpr double PLATE_BAND_PX = 3.0;
constexpr double PLATE_FOUND_CHI2 = 25.0; /* below it, the ball is not in image - plate */
/* A moving ball must be found through a plate only where the contrast model predicts its chi^2
 * at least this (a noncentral chi^2_3 of noncentrality 100 falls below 25 with probability
 * under 1e-4): a ball whose contrast would not stand out of the noise need not (plate_expected_chi2). */
constexpr double PLATE_FOUND_PRED_CHI2 = 100.0;
/* A ball predicted at rest all exposure is in the plate (the plate leaves out only the balls that
 * move), so where its silhouette is, image and plate are the same render of the same ball: they
 * differ only by what the moving balls add (their shadows and reflections on it) and, for a plate
 * of another seed, the noise. A pixel "differs" when |image - plate| exceeds this fraction of the
 * larger of the two radiances; a ball that the plate lacks (it moves within the image's exposure,
 * the plate was rendered for it) differs by its whole contrast against the cloth. */
constexpr double PLATE_REST_REL_DIFF = 0.25;
constexpr double PLATE_REST_FAIL_FRAC = 0.5;    /* of its core pixels differ: the plate lacks it */
constexpr double PLATE_REST_NOISE_FRAC = 0.05;  /* beyond it where nothing moves: no check */
/* Seed scene (one light above the table centre): without the contrast model the footprint's
 * centroid lay towards the light, 0.07 px at x = 0 and 0.31, 0.49, 0.62-0.72 px at |x| = 0.2, 0.35,
 * 0.41 m, i.e. up to 0.026 of the ball's diameter (27-29 px). The model (streak_shade.cpp) takes
 * that out (0.75 -> 0.19 px at 0.41 m), but crowds on the break (neighbours' shadows, reflections,
 * shared band pixels) still reach 0.16 D, and at 0.015 D a correct 800x500 break ball failed
 * (docs/streak.md). Kept: */
constexpr double PLATE_SYS_FRAC = 0.03; /* of the ball's diameter, 1 sigma, start and end */
constexpr double PLATE_SYS_LEN_FRAC = 0.03; /* and the length */
/* A streak shorter than the ball: its column profile is the footprint widened by the motion (its
 * second moment the footprint's plus L^2 / 12), and the plate signal's footprint is not known to
 * better than this fraction of a uniform disc's variance D^2 / 16 (plate_method). */
constexpr double PLATE_FOOTPRINT_VAR_FRAC = 1.0 / 3.0;
/* The contrast model's spread of a ball's contrast over its silhouette (shade_offsets.spread: 1
 * for a contrast uniform over it) below which the footprint is not the silhouette's: a ball of
 * the cloth's colour, whose contrast is its number disc and highlights (plate_fit). */
constexpr double PLATE_MIN_SPREAD = 0.4;
/* Above this fraction of its silhouette with no cloth behind it (a pocket's hole, the rails),
 * a ball's contrast against the plate is not the contrast model's (against the cloth): no verdict
 * through the plate (docs/streak.md, "Against a clean plate") */
constexpr double PLATE_MAX_OFF_CLOTH = 0.05;

struct ball_ctx {
    std::unique_ptr<streak_prediction> pred;
};

/* Method m applies with these ends and length; its error against the expected geometry e. */
void set_method(bs_streak_method *m, const double st[2], const double en[2], double len, const bs_streak_geom &e);

/* ---- profile (streak_profile.cpp) ---- */

/* The predicted time density fitted to the measured coverage (or plate signal). */
struct fit_out {
    bool ok = false;
    int d = 0;                       /* 0: column sums (mostly horizontal axis), 1: row sums */
    double b = 0, k = 1;             /* shift (px along the axis) and stretch of the centres */
    double a = 1;                    /* the amplitude: a scale on the predicted mass (1 where held) */
    int npar = 2;                    /* the parameters fitted (b, k, and a where free; b, a at k = 0) */
    double cov[3] = {0, 0, 0};       /* var b, cov(b, k), var k: heteroscedasticity-robust */
    /* the same sandwich with the Jacobian taken at the prediction (k = 1) instead of the fit: the
     * spread of the estimate if the trajectory is right. For a streak shorter than the ball the
     * profile depends on the length only at second order (its variance grows as L^2 / 12), so
     * the Jacobian in k, and with it the linearised sigma, scales with the fitted length: noise
     * that lengthens the fit shrinks its own sigma (a 0.1 px streak read as 1.08 +- 0.06 px).
     * Zero when not computed (the plate fit). */
    double cov_pred[3] = {0, 0, 0};
    /* the stretch held at its bound k = 0 (a streak shorter than the ball whose profile noise
     * narrows below the ball's at rest; marginal_fit): the spread of k is the prediction's, and the
     * result only bounds the length from above (give_verdict's interval rule; it fails no ball) */
    bool pinned = false;
    int i0 = 0, i1 = -1;             /* the fitted columns (rows) */
    std::vector<double> data, model, resid; /* per fitted column (row), index i - i0 */
    std::vector<double> slope;       /* d model / d position, per px */
    /* the variance of each fitted column's sum (streak_profile.cpp: modelled from its partial
     * coverage, scaled by the pooled residuals; the plate fit: the residual squared) */
    std::vector<double> colvar;
    /* the pooled scale's parts (coverage fit): sum r_i^2, sum u_i (1 - h_i), and the scale used */
    double c_rr = 0, c_uh = 0, c = 0;
    /* held at k = 0 (coverage fit): the squared length s = L^2 (px^2) estimated without the bound
     * k >= 0, one Gauss-Newton step in (b, s) from k = 0, and its variance (the same sandwich); NaN
     * and 0 where not computed */
    double s_hat = NAN, s_var = 0;
    /* the scale of the column variances' own shape (v_i = c_shape g_i: g_i the stratified sampler's
     * variance of column sum i, column_sampling_var, c_shape ~ 1; where the samples per pixel are
     * not known g_i = u_i and c_shape = c), and the columns whose sum can vary (g_i > 2 % of the
     * largest): the scale's degrees of freedom are those less the fitted parameters */
    double c_shape = 0;
    int informative = 0;
    bool sampler_shape = false; /* g_i is column_sampling_var's (else u_i) */
};

/* What both profile fits (coverage and plate) start from: the dominant image direction d of the
 * axis (0: columns, 1: rows), each instant's offsets along (us) and across (ns) the axis from o,
 * its half-width across the columns (hw) and weight (w, its area over the instants), the longest
 * run [i0, i1] of usable columns (inside the image, with the band around the path, +-2 px, inside
 * in the other direction) and the image's sums over those columns. False when fewer than 9
 * columns are usable. */
struct profile_frame {
    int d = 0, i0 = 0, i1 = -1;
    std::vector<double> us, ns, hw, w, sums;
    /* per column: the sum of a (1 - a) over its pixels (a clamped to [0, 1]), the shape of the
     * sampling variance of the column sum (a pixel's coverage is a fraction of its samples) */
    std::vector<double> vsums;
};
bool profile_frame_make(const cv::Mat &img, const streak_prediction &p, const double ax[2], const double o[2],
                        profile_frame &pf);

/* cdf and density of a unit-mass semi-ellipse of half-width h at offset v (the column
 * footprint of one instant's silhouette) */
double semi_cdf(double v, double h);
double semi_pdf(double v, double h);

/* The least scale of the column variances in units of the stratified sampler's own variance
 * (column_sampling_var), for the same reason as coverage_noise_floor's quarter: a scale from a
 * handful of informative columns falls below a quarter of the true one with probability 0.22 at
 * 2 of them. */
constexpr double COVERAGE_SCALE_FLOOR = 0.25;

/* The fit on the coverage alpha along axis ax about the origin o (the measured centroid), the
 * predicted centre's offset mu along the axis. c_floor: the least scale of the column variances
 * (v_i = c u_i) the sampler allows, from the samples per pixel (coverage_noise_floor); 0: none.
 * nsamples: the coverage's samples per pixel (0: unknown); known, the column variances' shape is
 * the stratified sampler's (column_sampling_var) and their scale's floor COVERAGE_SCALE_FLOOR.
 * mass_sd: the sampling spread of the coverage's total the prediction expects (0: unknown), which
 * decides whether the amplitude is fitted (streak_profile.cpp, amp_free). */
fit_out marginal_fit(const cv::Mat &alpha, const streak_prediction &p, const double ax[2], const double o[2],
                     double mu, double c_floor, int nsamples, double mass_sd);

/* The samples per pixel N of a renderer's coverage (every value a multiple of 1 / N: the
 * fraction of a pixel's N samples that hit the ball), read off the image's cov.N channels; 0 when
 * they are not such fractions (another renderer, a filtered or resampled image) or hold no
 * partial pixel. */
int coverage_samples(const image_io_image *img);

/* Channel c of a W x H image as a CV_32F matrix of its own (a copy: of a plane, or gathered from
 * an interleaved block, a bs_image's coverage, by its stride). */
cv::Mat coverage_copy(const image_io_channel *c, int W, int H);

/* The least scale c of the column variances v_i = c u_i, u_i = sum of a (1 - a) over the column,
 * for N samples per pixel (0: unknown, no floor). Binomial sampling gives c = 1 / N; a stratified
 * sampler less: on a still edge only the ~2 sqrt(N) strata the edge cuts vary, c ~ N^-1.5, and the
 * break's fits give a median c of 0.7-0.9 N^-1.5 at 4-16 spp (a median of a chi^2 with 2 degrees
 * of freedom, 0.69 of its mean). A ball's own c has as few degrees of freedom as it has
 * informative columns less two, and falls below a quarter of the true one with probability 0.22
 * at 2 of them: the floor is that quarter, 0.25 N^-1.5 (docs/streak.md, "Method"). */
double coverage_noise_floor(int nsamples);
/* The model scale itself, N^-1.5 (0 for N = 0): what a pixel's coverage variance is, per unit of
 * its a (1 - a), on a still edge under the stratified sampler. */
double coverage_noise_scale(int nsamples);
/* t_nu^-1(Phi(3)) / 3: how much wider the 3-sigma interval of an error over a scale estimated
 * with nu degrees of freedom (Student's t) is than a normal error's; 1 as nu grows, HUGE_VAL at
 * nu <= 0 */
double t_sigma_factor(double nu);
/* The RMS error of a length read off its square (a coverage profile streak shorter than the ball,
 * whose column sums measure L^2): sqrt(E[(sqrt(max(0, lp^2 + e)) - lp)^2]) for e ~ N(0, ss^2).
 * ss / (2 lp) where lp^2 >> ss (the linearisation at lp), sqrt(ss / sqrt(2 pi)) at lp = 0; 0 for
 * ss <= 0 */
double square_root_rms(double lp, double ss);

/* The "profile" (or, on the plate signal, "plate_profile") method from a successful fit: ends,
 * length and their 1-sigma; cm: the fits' origin, cp: the predicted centroid, pc_u: cp's offset
 * along the axis from cm. */
void profile_method(const fit_out &fit, const streak_prediction &p, const double ax[2], const double cm[2],
                    const double cp[2], double pc_u, bool from_plate, bs_streak_method *out,
                    double sig_split[2] = nullptr);

/* ---- the short streak's pixels (streak_rim.cpp) ---- */

/* The 2-D fit of a streak shorter than the ball applies from this many samples per pixel (a
 * square: the stratified sampler's n x n cells) up to STREAK_MAX_COVERAGE_SAMPLES: its pixel
 * variance matches the renders' at 16 and 144 spp (tests/test_streak_rim.cpp). */
constexpr int RIM_MIN_SAMPLES = 16;
constexpr size_t RIM_MAX_PIXELS = 40000; /* the fitted box, at most (a 200 x 200 px ball) */

/* What the 2-D fit found: the shift b along the axis and n across it (px, from the instants' mean
 * centre cp), the squared length s (px^2; negative where the noise narrowed the streak below the
 * ball at rest), their covariance at the fit and at the prediction ((b, n, s) row-major), the
 * residuals' chi^2 per degree of freedom against the sampler's variance (c_hat) and the scale the
 * covariances carry, max(1, c_hat), and the pixels whose coverage can vary. */
struct rim_out {
    bool ok = false;
    double b = 0, n = 0, s = 0;
    double cov[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    double cov_pred[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    double c_hat = 0, c = 0;
    int informative = 0;
    double cp[2] = {0, 0};
};
/* Whether the 2-D fit applies to p at N samples per pixel: a streak predicted shorter than the ball
 * (its length > 0), wholly in the image, above the slate, nothing of it behind a cushion or the
 * camera, N a square in [RIM_MIN_SAMPLES, STREAK_MAX_COVERAGE_SAMPLES]. */
bool rim_applies(const streak_prediction &p, int nsamples);
/* The fit on the coverage alpha (not ok where it does not apply, or does not converge). */
rim_out rim_fit(const cv::Mat &alpha, const streak_prediction &p, const double ax[2], int nsamples);

/* For tests: the exact area of the ellipse (x - m)^T q^-1 (x - m) <= 1 inside the unit pixel
 * [x, x + 1] x [y, y + 1]; and the 2-D fit's model of ball index at its prediction, each fitted
 * pixel's expected coverage a and its variance under the stratified sampler at N samples (the box
 * x0, y0, w x h, row-major; not ok where the fit does not apply). */
double rim_ellipse_pixel_area(const double m[2], const double q[3], double x, double y);
struct rim_pixels {
    bool ok = false;
    int x0 = 0, y0 = 0, w = 0, h = 0;
    std::vector<double> a, var;
};
rim_pixels rim_predicted_pixels(const streak_prediction &p, const double ax[2], int N, int W, int H);

/* ---- moments (streak_moments.cpp) ---- */

struct moments2 {
    double m0 = 0, cx = 0, cy = 0, xx = 0, xy = 0, yy = 0;
};
/* Sum, centroid and covariance of a CV_32F image (pixel (i, j) at (i + 0.5, j + 0.5)). */
moments2 image_moments(const cv::Mat &a);

/* The variance of the second moment S (about the centroid c, along the unit direction e) of a
 * CV_32F coverage a per unit scale of the pixels' variances, c_scale a (1 - a) each (independent
 * pixels): sum over the pixels of a (1 - a) ((u - mu)^2 - S)^2 / M^2, M the coverage's sum. To
 * first order the centroid's own noise does not enter (the moment is taken about it). */
double second_moment_noise(const cv::Mat &a, const double c[2], const double e[2], double S);

/* The "moments" method (the whole streak inside the image): g the measured geometry (its cov
 * with Sheppard's correction); sigma from the predicted coverage's pixel variances at the fit's
 * column-variance scale, or at c_model (the sampler's, 0 when unknown) where the fit failed;
 * pred the predicted coverage (raster_prediction of p, the image's size). */
void moments_method(const streak_prediction &p, const bs_streak_geom &g, const double ax[2], const double cm[2],
                    const double cp[2], const fit_out &fit, double c_model, const cv::Mat &pred, bs_streak_method *out);

/* ---- crossings (streak_crossings.cpp) ---- */

/* The "crossings" method when it applies (a box global shutter, fully moving at constant speed,
 * longer than the ball by 2 px, wholly inside): r->crossings and r->crossing_px. */
void crossings_method(const scene *s, const scene_ball *ball, const streak_prediction &p, const cv::Mat &alpha,
                      const cv::Rect &roi, const double ax[2], const double cm[2], const double cp[2],
                      const fit_out &fit, bool from_plate, unsigned flags, const streak_options *opt,
                      bs_streak_ball *r);

/* ---- the clean-plate path (streak_plate.cpp) ---- */

/* ---- the contrast model (streak_shade.cpp) ---- */

/* Per instant of p, the offset (image px, x and y) of ball index's predicted plate-signal
 * centroid from its silhouette's centre: the scene's lights, environment and cloth shading the
 * ball's colours with common/shading.h's formulas. ok false (offsets 0): no light, or the ball
 * not in front of the camera. */
struct shade_offsets {
    bool ok = false;
    std::vector<double> dx, dy;
    double spread = 0; /* (sum w)^2 / (n sum w^2) over the silhouette's points, mean over the instants */
    /* the fraction of the silhouette's points whose radiance the scene's sensor clips (in some
     * channel) at full coverage: there the frame is not linear in the ball's coverage */
    double clipped = 0;
    double contrast[3] = {0, 0, 0}; /* the mean projected radiance over the silhouette, linear RGB */
};
shade_offsets shade_contrast_offsets(const scene *s, int index, const streak_prediction &p);

/* The plate forward model's contrast field (streak_shade.cpp): per modelled instant (ks: its
 * sample), a G x G grid of the projected radiance over the box [c - h, c + h] of the silhouette. */
struct shade_field {
    bool ok = false;
    int G = 0;
    std::vector<int> ks;
    std::vector<double> cx, cy, hx, hy;
    std::vector<vec3> f; /* instant-major, row-major G x G */
    /* through the scene's sensor: f is the ball's radiance less the cloth's under it, linear and
     * scaled by the exposure (2^exposure gain: the sensor's v per unit radiance), which the frame
     * holds as tone(min(v, top)) of the pixel's whole exposure (plate_fwd_fit); without a sensor,
     * f is the contrast as the frame holds it, orthogonal to the cloth's colour */
    bool linear = false;
    scene_tone tone = SCENE_TONE_SRGB;
    double top = 0.0; /* the full well's v, gain full_well / electrons */
};
shade_field shade_contrast_field(const scene *s, int index, const streak_prediction &p);

/* What the forward fit found besides (b, k): the gain g on the model's contrast and its sigma,
 * the RMS residual, the pixels fitted and the band's (the rest: in another moving ball's band, or
 * clipped in an 8-bit file). */
struct plate_fwd_diag {
    double g = 0, rms = 0, sig_g = 0;
    int npix = 0, nband = 0;
};
/* The forward fit replaces the plate_profile's numbers where the ball is alone in its band (at
 * least PLATE_FWD_MIN_FITTED of its band's pixels fitted) and the model's contrast is the frame's
 * (|g - 1| <= PLATE_FWD_MAX_GAIN_DEV), and the sensor clips none of it (docs/streak.md). */
constexpr double PLATE_FWD_MIN_FITTED = 0.95;
constexpr double PLATE_FWD_MAX_GAIN_DEV = 0.1;

struct plate_raster {
    cv::Mat cov;  /* CV_32F, approximate predicted coverage (1-px linear edge) */
    cv::Mat band; /* CV_8U, within PLATE_BAND_PX of some instant's silhouette */
};
plate_raster raster_prediction(const streak_prediction &p, int W, int H);

/* Image minus plate with the plate's own colour projected out, the rasters of the balls the
 * plate lacks (those whose centre moves) and the noise of the difference where no moving ball
 * can be. Without a plate: every ball "in the plate", nothing else. */
struct plate_state {
    cv::Mat dperp;
    cv::Mat pu; /* the unit colour of the 5 x 5 blurred plate, along which dperp has no part (0: none) */
    std::vector<plate_raster> rasters;
    std::vector<char> in_plate;
    std::vector<shade_offsets> shade; /* of each ball the plate lacks (shade_contrast_offsets) */
    double noise_var[3] = {0, 0, 0};
    /* where no moving ball can be, the fraction of pixels at which image and plate differ by more
     * than PLATE_REST_REL_DIFF of their radiance (0 for a plate rendered with the image's seed) */
    double differ_frac = 0;
    /* of each moving ball, the fraction of its silhouette (over the exposure) behind which the
     * camera sees no cloth: a pocket's hole, the rails or beyond the table (plate_off_cloth) */
    std::vector<double> off_cloth;
};
/* 0, or -1 with a message when the plate's size is not the image's. */
int plate_prepare(const scene *s, const image_io_image *img, const image_io_image *plate,
                  const std::vector<ball_ctx> &balls, plate_state &ps, char *err, size_t errlen);

/* The plate signal of ball bi (a signed number per pixel, zero outside its band) into alpha;
 * raises BS_FLAG_SATURATED in flags where the radiance is clipped. */
void plate_signal(const plate_state &ps, int bi, int nballs, const image_io_image *img, const image_io_image *plate,
                  cv::Mat &alpha, unsigned &flags, double *colour_out = nullptr);

/* Ball bi, predicted at rest all exposure: over its core (pixels its predicted silhouette covers
 * wholly, outside every moving ball's band) the fraction of pixels at which image and plate differ
 * (PLATE_REST_REL_DIFF), and their number. */
struct plate_rest_out {
    int ncore = 0;
    double differ_frac = 0;
};
plate_rest_out plate_rest_check(const plate_state &ps, const streak_prediction &p, int nballs,
                                const image_io_image *img, const image_io_image *plate);

/* chi^2 (3 degrees of freedom) of image - plate filtered with ball bi's predicted coverage
 * against the plate noise; *any: whether the filter saw any difference at all. */
double plate_found_chi2(const plate_state &ps, int bi, bool *any);

/* The chi^2 of plate_found_chi2 that the contrast model predicts for ball bi (its mean projected
 * radiance over the predicted coverage, scaled by the scene sensor's exposure and gain where they
 * lower it), against the same noise; HUGE_VAL without a model. */
double plate_expected_chi2(const plate_state &ps, const scene *s, int bi);

/* The predicted time density fitted to the plate signal with a free amplitude, each instant's
 * footprint moved by its contrast centroid's offset (off; NULL or not ok: none). */
struct plate_trust {
    bool spots = false;    /* the contrast model's spread below PLATE_MIN_SPREAD (spread: its value) */
    double spread = 0;
    bool negative = false; /* a streak longer than the ball fitted with a footprint negative somewhere */
    double clipped = 0;    /* shade_offsets::clipped of the ball */
};
fit_out plate_fit(const cv::Mat &sig, const streak_prediction &p, const double ax[2], const double o[2], double mu,
                  const shade_offsets *off, plate_trust *trust);
fit_out plate_fwd_fit(const plate_state &ps, int bi, int nballs, const image_io_image *img, const image_io_image *plate,
                      const cv::Mat &alpha, const double colour[3],
                      const shade_field &fld, const streak_prediction &p, const double ax[2], const double o[2],
                      double mu, plate_fwd_diag *diag);

/* The "plate_profile" method from a successful plate fit (profile_method with the plate's
 * systematic terms) and, for a streak predicted shorter than the ball, the footprint's width in
 * its sigma and the midpoint of start and end checked on its own (mid: applicable, error, sigma;
 * not applicable otherwise). */
void plate_method(const fit_out &fit, const streak_prediction &p, const double ax[2], const double cm[2],
                  const double cp[2], double pc_u, const plate_trust &trust, bs_streak_method *out,
                  bs_streak_method *mid);

} // namespace streak_internal

#endif
