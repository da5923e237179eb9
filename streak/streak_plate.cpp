/* streak_plate.cpp — the clean-plate path: a ball without a coverage channel measured on the
 * image minus the clean plate (method "plate_profile").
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
 *   - contrast model: the footprint's centroid lies off the silhouette centre (towards the
 *     lights), which shifts start and end together; streak_shade.cpp predicts each instant's
 *     offset from the scene's lights and the ball's colours, and the fit moves the footprint by it;
 *   - a streak shorter than the ball: its contrast slope A1 is held at 0 (see plate_fit_amp).
 *   - background: the contrast model has the ball against the cloth; a ball with more than
 *     PLATE_MAX_OFF_CLOTH of its silhouette in front of something else (a pocket's hole, a rail:
 *     plate_off_cloth, from the camera and the table's geometry) gets no verdict.
 *   - forward model (plate_fwd_fit, at the end): for a ball alone in its band whose contrast the
 *     model gets right, the plate signal is predicted pixel by pixel from the contrast model's
 *     shading and fitted in b, k and a gain; its numbers then replace the profile fit's.
 * What does not drop out: the ball's contrast is not spread over its silhouette like coverage
 * (its column footprint is not a semi-ellipse), and neighbours' shadows, reflections and shared
 * band pixels are not modelled. That is the systematic term PLATE_SYS_FRAC (docs/streak.md),
 * added in quadrature.
 * The constants are in streak_measure.h. */
#include "streak_measure.h"
#include "sensor_tone.h"

extern "C" {
#include "table.h"
}

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace streak_internal {

/* Whether image and plate differ at pixel k by more than PLATE_REST_REL_DIFF of the larger
 * radiance (linear RGB, Euclidean). */
static int pixels_differ(const image_io_image *img, const image_io_image *plate, size_t k)
{
    const float *a = &img->rgb[3 * k], *b = &plate->rgb[3 * k];
    double d2 = 0, a2 = 0, b2 = 0;
    for (int c = 0; c < 3; c++) {
        d2 += ((double)a[c] - (double)b[c]) * ((double)a[c] - (double)b[c]);
        a2 += (double)a[c] * (double)a[c];
        b2 += (double)b[c] * (double)b[c];
    }
    const double ref = std::max(a2, b2);
    return ref > 1e-12 && d2 > PLATE_REST_REL_DIFF * PLATE_REST_REL_DIFF * ref;
}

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
                /* an instant (partly) below the slate counts with the part of it seen */
                cr[i] += (float)(std::clamp(0.5 - dist, 0.0, 1.0) * p.vis[s] / cnt);
            }
        }
    }
    return r;
}

namespace {

struct plate_fit_out {
    fit_out f;
    double a0 = 0, a1 = 0, b0 = 0;
    bool spots = false, negative = false;
    double spread = 0;
};

/* The predicted time density fitted to the column (row) sums of the plate signal, with a free
 * amplitude A0 + A1 tau_s (tau_s in [-1, 1] along the path) besides b and k. */
plate_fit_out plate_fit_amp(const cv::Mat &sig, const streak_prediction &p, const double ax[2], const double o[2],
                            double mu, const shade_offsets *off)
{
    plate_fit_out out;
    fit_out &f = out.f;
    if (off && off->ok && off->spread < PLATE_MIN_SPREAD) {
        out.spots = true;
        out.spread = off->spread;
    }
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
    /* each instant's contrast centroid off its silhouette centre, along the summed direction */
    std::vector<double> sh((size_t)n, 0.0);
    const bool moved = off && off->ok;
    /* a streak shorter than the ball: its contrast cannot change along a path shorter than the
     * ball itself, and a free slope A1 with the stretch turns a single bump into a long ramp (the
     * break's 13 ball, moving 0.7 px, fitted as 7.6 px): A1 is held at 0 */
    const bool flat = p.geom.length_px < p.diameter;
    if (moved)
        for (int s = 0; s < n; s++) sh[(size_t)s] = d == 0 ? off->dx[(size_t)s] : off->dy[(size_t)s];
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
            double c = o[d] + ud * ax[d] + ns[(size_t)s] * nx[d] + sh[(size_t)s], h = hw[(size_t)s];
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
                if (!flat) J[q][3] += C * ts;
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
        if (flat) A(3, 3) = 1.0; /* A1 held at 0 */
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
    const int npar = flat ? NP - 1 : NP;
    if (!converged || m <= (size_t)npar) return out;
    model(x);
    normal(A, nullptr);
    cv::Mat Aim;
    if (cv::invert(cv::Mat(A), Aim, cv::DECOMP_CHOLESKY) == 0) return out;
    matp Ai;
    for (int u = 0; u < NP; u++)
        for (int v = 0; v < NP; v++) Ai(u, v) = Aim.at<double>(u, v);
    f.resid.resize(m);
    f.slope.resize(m);
    f.colvar.resize(m);
    matp meat = matp::zeros();
    for (size_t q = 0; q < m; q++) {
        f.resid[q] = f.data[q] - f.model[q];
        f.colvar[q] = f.resid[q] * f.resid[q] * ((double)m / (double)(m - (size_t)npar));
        f.slope[q] = -J[q][0] / ax[d];
        double r2 = f.resid[q] * f.resid[q];
        for (int u = 0; u < NP; u++)
            for (int v = 0; v < NP; v++) meat(u, v) += J[q][u] * J[q][v] * r2;
    }
    matp V = Ai * meat * Ai * ((double)m / (double)(m - (size_t)npar));
    f.cov[0] = V(0, 0);
    f.cov[1] = V(0, 1);
    f.cov[2] = V(1, 1);
    const double b = x[0], k = x[1], a0 = x[2], a1 = x[3];
    f.b = b;
    f.k = k;
    f.ok = true;
    out.a0 = a0;
    out.a1 = a1;
    out.b0 = x[4];
    /* the footprint a0 s + b0 s^3 (s = sqrt(1 - x^2) in [0, 1]) is non-negative everywhere iff a0 >= 0
     * and a0 + b0 >= 0. A streak longer than the ball fitted with one negative at its rim or centre
     * has traded the footprint's width against the stretch: on the scan's plate cells such fits were
     * 2-8 px long on 8-26 px streaks at sigma 0.3-0.45 px (8 false fails of 11); the others 1 of 14 */
    out.negative = !flat && (a0 < 0 || a0 + x[4] < 0);
    return out;
}

} // namespace

fit_out plate_fit(const cv::Mat &sig, const streak_prediction &p, const double ax[2], const double o[2], double mu,
                  const shade_offsets *off, plate_trust *trust)
{
    plate_fit_out r = plate_fit_amp(sig, p, ax, o, mu, off);
    trust->spots = r.spots;
    trust->spread = r.spread;
    trust->negative = r.f.ok && r.negative;
    trust->clipped = off && off->ok ? off->clipped : 0.0;
    return r.f;
}

/* A streak shorter than the ball (docs/streak.md, "Streaks shorter than the ball"). Its column
 * profile is the ball's footprint widened by the motion: the profile's second moment is the
 * footprint's plus k^2 L^2 / 12, so the fit reads the length off a width, and the plate signal's
 * footprint (the ball's contrast against the cloth: its shading, highlights, number disc, a rim
 * reflecting the cloth) is not the fit's two kernels. An error dF in the footprint's variance
 * moves L^2 by 12 dF; with dF = PLATE_FOOTPRINT_VAR_FRAC of a uniform disc's D^2 / 16 (a third:
 * D^2 / 4 in L^2), L is known only to sqrt(L^2 + D^2 / 4) - L, D / 2 at L -> 0. That term goes
 * into the stated sigma (start, end and length move with it; it is what the method can say of
 * them). What a width does not move is the midpoint of start and end, the profile's centre: a
 * footprint symmetric about its (modelled) contrast centroid widens both ramps alike. So the
 * midpoint is checked on its own, with the fit's sigma of it and the systematic term of the
 * ends: a wrong exposure whose streak's centre lies elsewhere still fails (a 180 degree frame
 * checked as 90 degrees: the centre a quarter of the streak off). */
void plate_method(const fit_out &fit, const streak_prediction &p, const double ax[2], const double cm[2],
                  const double cp[2], double pc_u, const plate_trust &trust, bs_streak_method *out,
                  bs_streak_method *mid)
{
    profile_method(fit, p, ax, cm, cp, pc_u, true, out);
    *mid = bs_streak_method();
    const double L = p.geom.length_px, D = p.diameter;
    /* A ball the sensor clips: at a pixel the frame holds min(alpha L_ball + (1 - alpha) L_cloth,
     * full well), not a signal linear in the coverage alpha; where the ball is brighter than the
     * full well, a pixel it covers partly is full already, so the ramps at the streak's ends (alpha
     * from 0 to 1 over the ball's diameter) read as full from further out: each end moves outwards
     * by up to D / 2 (all of the ball far beyond the full well). Not modelled in the fit: its
     * uncertainty, uniform over [0, D / 2] times the clipped fraction of the silhouette, goes into
     * the stated sigma of start, end and length (the break at 10^5 e-: ball 5, 11 px, both ends
     * 1.4 px out; the cue ball 4 px off). */
    const double clip_sd = trust.clipped * 0.5 * D / std::sqrt(3.0);
    out->uncertainty_px = std::hypot(out->uncertainty_px, SIGMA_SCALE * clip_sd);
    if (!(L < D)) return;
    const double dl2 = 12.0 * PLATE_FOOTPRINT_VAR_FRAC * D * D / 16.0;
    out->uncertainty_px = std::hypot(out->uncertainty_px, SIGMA_SCALE * (std::sqrt(L * L + dl2) - L));
    double em[2], mm[2];
    for (int c = 0; c < 2; c++) {
        em[c] = 0.5 * (p.geom.start_px[c] + p.geom.end_px[c]);
        mm[c] = 0.5 * (out->start_px[c] + out->end_px[c]);
    }
    const double dd = (em[0] - cm[0]) * ax[0] + (em[1] - cm[1]) * ax[1] - pc_u;
    const double vm = std::max(0.0, fit.cov[0] + 2 * dd * fit.cov[1] + dd * dd * fit.cov[2]);
    const double sys = PLATE_SYS_FRAC * D;
    mid->applicable = 1;
    mid->start_px[0] = out->start_px[0];
    mid->start_px[1] = out->start_px[1];
    mid->end_px[0] = out->end_px[0];
    mid->end_px[1] = out->end_px[1];
    mid->length_px = out->length_px;
    mid->error_px = std::hypot(mm[0] - em[0], mm[1] - em[1]);
    mid->uncertainty_px = SIGMA_SCALE * std::sqrt(vm + sys * sys);
}

/* The fraction of a ball's silhouette, over the exposure, behind which the camera sees no cloth.
 * The plate signal there is the ball against what the plate shows behind it; the contrast model
 * (streak_shade.cpp) has the ball against the cloth, and the projection orthogonal to the plate's
 * colour removes a shadow on the cloth only. A ray through a point of the silhouette, continued
 * past the ball, meets the bed plane (z = 0) where table_slate_at() (the renderer's own test)
 * finds the slate and table_inside() the playing area within the nose lines, or it sees no cloth:
 * a pocket's hole, a cushion or rail, or it never comes down to the bed. PLATE_OFF_CLOTH_INSTANTS
 * instants of the exposure, 8 x 16 points of equal area on each silhouette (radial and angular
 * strata of the ellipse). */
constexpr int PLATE_OFF_CLOTH_INSTANTS = 17;
static double plate_off_cloth(const scene *s, const table_geometry &tg, const streak_prediction &p)
{
    const camera_model cam = camera_make(&s->camera);
    const int n = p.nsamples, ni = std::min(n, PLATE_OFF_CLOTH_INSTANTS);
    long off = 0, all = 0;
    for (int j = 0; j < ni; j++) {
        const int k = ni > 1 ? (int)std::lround((double)j * (n - 1) / (ni - 1)) : 0;
        if (p.behind[k]) continue;
        const double *m = p.m[k], *q = p.q[k];
        if (!(q[0] > 0)) continue;
        const double l00 = std::sqrt(q[0]), l10 = q[1] / l00, l11 = std::sqrt(std::max(0.0, q[2] - l10 * l10));
        for (int a = 0; a < 8; a++)
            for (int c = 0; c < 16; c++) {
                const double r = std::sqrt((a + 0.5) / 8), t = 2.0 * PI * (c + 0.5 * (a & 1) + 0.5) / 16;
                const double ux = r * std::cos(t), uy = r * std::sin(t);
                const vec3 d = camera_dir(&cam, m[0] + l00 * ux, m[1] + l10 * ux + l11 * uy);
                all++;
                if (!(d.z < 0)) {
                    off++;
                    continue;
                }
                const double u = -cam.eye.z / d.z;
                const vec3 Q = v3_add(cam.eye, v3_scale(d, u));
                if (!table_slate_at(&tg, Q) || !table_inside(&tg, Q, 0.0)) off++;
            }
    }
    return all > 0 ? (double)off / (double)all : 0.0;
}

int plate_prepare(const scene *s, const image_io_image *img, const image_io_image *plate,
                  const std::vector<ball_ctx> &balls, plate_state &ps, char *err, size_t errlen)
{
    const int W = img->width, H = img->height;
    ps.rasters.assign((size_t)s->nballs, plate_raster());
    ps.in_plate.assign((size_t)s->nballs, 1);
    ps.shade.assign((size_t)s->nballs, shade_offsets());
    if (!plate) return 0;
    cv::Mat &dperp = ps.dperp;
    std::vector<plate_raster> &rasters = ps.rasters;
    std::vector<char> &in_plate = ps.in_plate;
    double *plate_noise_var = ps.noise_var;
    if (plate->width != W || plate->height != H) {
        snprintf(err, errlen, "the clean plate is %dx%d but the image is %dx%d", plate->width, plate->height, W, H);
        return -1;
    }
    cv::Mat I(H, W, CV_32FC3, const_cast<float *>(img->rgb)), P(H, W, CV_32FC3, const_cast<float *>(plate->rgb));
    cv::Mat Pb;
    cv::blur(P, Pb, cv::Size(5, 5));
    dperp = I - P;
    ps.pu = cv::Mat::zeros(H, W, CV_32FC3);
    for (int j = 0; j < H; j++) {
        cv::Vec3f *dr = dperp.ptr<cv::Vec3f>(j), *ur = ps.pu.ptr<cv::Vec3f>(j);
        const cv::Vec3f *pr = Pb.ptr<cv::Vec3f>(j);
        for (int i = 0; i < W; i++) {
            double pn = std::sqrt((double)pr[i].dot(pr[i]));
            if (!(pn > 1e-6)) continue;
            cv::Vec3d u(pr[i][0] / pn, pr[i][1] / pn, pr[i][2] / pn), dv(dr[i][0], dr[i][1], dr[i][2]);
            ur[i] = cv::Vec3f((float)u[0], (float)u[1], (float)u[2]);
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
    for (int i = 0; i < s->nballs; i++)
        if (!in_plate[(size_t)i]) ps.shade[(size_t)i] = shade_contrast_offsets(s, i, *balls[(size_t)i].pred);
    ps.off_cloth.assign((size_t)s->nballs, 0.0);
    {
        table_geometry tg;
        if (table_build(&s->table, &tg, err, errlen) != 0) return -1;
        for (int i = 0; i < s->nballs; i++)
            if (!in_plate[(size_t)i]) ps.off_cloth[(size_t)i] = plate_off_cloth(s, tg, *balls[(size_t)i].pred);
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
    /* and how often image and plate differ there (the at-rest check's floor) */
    long nd = 0, nall = 0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            bool band = false;
            for (int b = 0; b < s->nballs && !band; b++)
                band = !in_plate[(size_t)b] && rasters[(size_t)b].band.at<uint8_t>(j, i);
            if (band) continue;
            nall++;
            nd += pixels_differ(img, plate, (size_t)j * (size_t)W + (size_t)i);
        }
    ps.differ_frac = nall > 0 ? (double)nd / (double)nall : 0.0;
    return 0;
}

plate_rest_out plate_rest_check(const plate_state &ps, const streak_prediction &p, int nballs,
                                const image_io_image *img, const image_io_image *plate)
{
    plate_rest_out out;
    const int W = img->width, H = img->height;
    const plate_raster r = raster_prediction(p, W, H);
    long nd = 0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            if (!(r.cov.at<float>(j, i) >= 1.0f - 1e-4f)) continue;
            bool band = false;
            for (int b = 0; b < nballs && !band; b++)
                band = !ps.in_plate[(size_t)b] && ps.rasters[(size_t)b].band.at<uint8_t>(j, i);
            if (band) continue;
            out.ncore++;
            nd += pixels_differ(img, plate, (size_t)j * (size_t)W + (size_t)i);
        }
    out.differ_frac = out.ncore > 0 ? (double)nd / out.ncore : 0.0;
    return out;
}

void plate_signal(const plate_state &ps, int bi, int nballs, const image_io_image *img, const image_io_image *plate,
                  cv::Mat &alpha, unsigned &flags, double *colour_out)
{
    const int W = img->width, H = img->height;
    const cv::Mat &dperp = ps.dperp;
    const std::vector<plate_raster> &rasters = ps.rasters;
    const std::vector<char> &in_plate = ps.in_plate;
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
            for (int bj = 0; bj < nballs; bj++)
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
    if (colour_out)
        for (int c = 0; c < 3; c++) colour_out[c] = colour[c];
    long clip = 0, inside = 0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            float om = omega.at<float>(j, i);
            if (om == 0.0f) continue;
            const cv::Vec3f &dv = dperp.at<cv::Vec3f>(j, i);
            alpha.at<float>(j, i) = (float)(om * (colour[0] * dv[0] + colour[1] * dv[1] + colour[2] * dv[2]));
            if (rb.cov.at<float>(j, i) > 0.0f) {
                inside++;
                const size_t px = (size_t)j * (size_t)W + (size_t)i;
                const float *a = &img->rgb[3 * px], *b = &plate->rgb[3 * px];
                /* full scale of an 8-bit file (decoded exactly to 1): clipped radiance */
                if (a[0] == 1.0f || a[1] == 1.0f || a[2] == 1.0f || b[0] == 1.0f || b[1] == 1.0f || b[2] == 1.0f)
                    clip++;
            }
        }
    if (clip > 0 && clip * 100 > inside) flags |= BS_FLAG_SATURATED;
}

/* Is the ball there at all? The difference filtered with the predicted coverage w,
 * per channel T_c = sum w d_c, is N(0, sum w^2 var_c) where image and plate differ
 * only by noise: chi^2 = sum_c T_c^2 / (sum w^2 var_c) with 3 degrees of freedom.
 * A ball in the frame gives chi^2 of 1e4 and more (seed scene, 16 spp); below 25
 * (beyond the 1e-4 quantile of chi^2_3 is 21) it is not found. */
double plate_found_chi2(const plate_state &ps, int bi, bool *any_out)
{
    const cv::Mat &dperp = ps.dperp;
    const plate_raster &rb = ps.rasters[(size_t)bi];
    const double *plate_noise_var = ps.noise_var;
    const int W = dperp.cols, H = dperp.rows;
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
    *any_out = any;
    return chi2;
}

double plate_expected_chi2(const plate_state &ps, const scene *s, int bi)
{
    const shade_offsets &sh = ps.shade[(size_t)bi];
    if (!sh.ok) return HUGE_VAL;
    const cv::Mat &cov = ps.rasters[(size_t)bi].cov;
    const double w2 = cv::norm(cov, cv::NORM_L2SQR);
    /* a PNG through the sensor is scaled by 2^exposure x gain, an EXR is not: the smaller */
    const double g = s->camera.sensor.enabled
                         ? std::min(1.0, sensor_value_scale(&s->camera.sensor))
                         : 1.0;
    double chi2 = 0;
    for (int c = 0; c < 3; c++) {
        const double t = g * sh.contrast[c];
        if (ps.noise_var[c] > 0) chi2 += t * t * w2 / ps.noise_var[c];
        else if (t != 0.0) return HUGE_VAL;
    }
    return chi2;
}

} // namespace streak_internal

namespace streak_internal {

/* The plate forward model (docs/streak.md, "Against a clean plate", "The forward model"): the
 * plate signal of each pixel predicted as g sum_s w_s (the integral over the pixel of the contrast
 * field of the modelled instant nearest s, shade_contrast_field, moved with the fitted centre of s,
 * b + k (u_s - mu) along the axis), w_s = 1 / n the instants' weight; b, k and the gain g fitted
 * to the signal over the ball's band pixels that no other moving ball's band reaches and that an
 * 8-bit file does not clip, by Gauss-Newton (the field's pixel integrals exact for a field
 * constant over its cells: bilinear reads of its summed-area table; d/db by central differences
 * of 0.1 px). The covariance of (b, k) is the heteroscedasticity-robust sandwich on the pixels'
 * residuals. The model has no footprint to fit: where it is right the ends come from where the
 * contrast field's rims must be, and g (1 where the model's radiance is the frame's) is a check
 * of it (plate_fwd_applies). */
fit_out plate_fwd_fit(const plate_state &ps, int bi, int nballs, const image_io_image *img, const image_io_image *plate,
                      const cv::Mat &alpha, const double colour[3],
                      const shade_field &fld, const streak_prediction &p, const double ax[2], const double o[2],
                      double mu, plate_fwd_diag *diag)
{
    fit_out f;
    if (!fld.ok) return f;
    const int n = p.nsamples, G = fld.G;
    for (int s = 0; s < n; s++)
        if (p.below[s]) return f;
    const int W = alpha.cols, H = alpha.rows;
    const plate_raster &rb = ps.rasters[(size_t)bi];
    /* the fitted pixels */
    int x0 = W, x1 = -1, y0 = H, y1 = -1;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++)
            if (rb.band.at<uint8_t>(j, i)) {
                x0 = std::min(x0, i);
                x1 = std::max(x1, i);
                y0 = std::min(y0, j);
                y1 = std::max(y1, j);
            }
    if (x1 < x0) return f;
    const int RW = x1 - x0 + 1, RH = y1 - y0 + 1;
    const size_t RWz = (size_t)RW;
    std::vector<char> use(RWz * (size_t)RH, 0);
    std::vector<double> data(RWz * (size_t)RH, 0.0);
    int nband = 0;
    for (int j = y0; j <= y1; j++)
        for (int i = x0; i <= x1; i++) {
            if (!rb.band.at<uint8_t>(j, i)) continue;
            nband++;
            bool other = false;
            for (int b2 = 0; b2 < nballs && !other; b2++)
                other = b2 != bi && !ps.in_plate[(size_t)b2] && ps.rasters[(size_t)b2].band.at<uint8_t>(j, i);
            if (other) continue;
            /* full scale of an 8-bit file: the pixel is clipped, not linear in the ball's signal */
            const size_t px = (size_t)j * (size_t)W + (size_t)i;
            const float *ia = &img->rgb[3 * px], *pa = &plate->rgb[3 * px];
            if (ia[0] == 1.0f || ia[1] == 1.0f || ia[2] == 1.0f || pa[0] == 1.0f || pa[1] == 1.0f || pa[2] == 1.0f) continue;
            const size_t q = (size_t)(j - y0) * RWz + (size_t)(i - x0);
            use[q] = 1;
            data[q] = alpha.at<float>(j, i);
        }
    /* each modelled instant's summed-area table of its field read along the signal's colour or,
     * through the sensor (fld.linear), one per channel of the linear contrast */
    const int ni = (int)fld.ks.size(), NC = fld.linear ? 3 : 1;
    const size_t Gz = (size_t)G, G1 = Gz + 1, NCz = (size_t)NC;
    auto sat_at = [&](int y, int x) { return (size_t)y * G1 + (size_t)x; };
    std::vector<double> sat((size_t)ni * NCz * G1 * G1, 0.0);
    for (int jn = 0; jn < ni; jn++) {
        const vec3 *fj = &fld.f[(size_t)jn * Gz * Gz];
        for (int ch = 0; ch < NC; ch++) {
            double *S = &sat[((size_t)jn * NCz + (size_t)ch) * G1 * G1];
            for (int gy = 0; gy < G; gy++)
                for (int gx = 0; gx < G; gx++) {
                    const vec3 &v = fj[(size_t)gy * Gz + (size_t)gx];
                    const double val = NC == 1 ? colour[0] * v.x + colour[1] * v.y + colour[2] * v.z
                                               : ch == 0 ? v.x : ch == 1 ? v.y : v.z;
                    S[sat_at(gy + 1, gx + 1)] = val + S[sat_at(gy, gx + 1)] + S[sat_at(gy + 1, gx)] - S[sat_at(gy, gx)];
                }
        }
    }
    /* through the sensor, each fitted pixel's operating point: the plate's linear value x_c =
     * tone^-1(plate_c) per channel (the cloth there at the sensor's scale), and the signal's
     * direction v = colour less its part along the blurred plate's colour (plate_signal's
     * projection: the signal is v . (image - plate)) */
    std::vector<double> xop, txop, vop; /* x_c, tone(x_c), v_c */
    if (NC == 3) {
        xop.assign(RWz * (size_t)RH * 3, 0.0);
        txop.assign(RWz * (size_t)RH * 3, 0.0);
        vop.assign(RWz * (size_t)RH * 3, 0.0);
        for (int j = y0; j <= y1; j++)
            for (int i = x0; i <= x1; i++) {
                const size_t q = (size_t)(j - y0) * RWz + (size_t)(i - x0);
                if (!use[q]) continue;
                const float *pa = &plate->rgb[3 * ((size_t)j * (size_t)W + (size_t)i)];
                const cv::Vec3f &u = ps.pu.at<cv::Vec3f>(j, i);
                const double cu = colour[0] * u[0] + colour[1] * u[1] + colour[2] * u[2];
                for (int ch = 0; ch < 3; ch++) {
                    xop[3 * q + (size_t)ch] = sensor_tone_inverse(fld.tone, (double)pa[ch]);
                    txop[3 * q + (size_t)ch] = sensor_tone_curve(fld.tone, xop[3 * q + (size_t)ch]);
                    vop[3 * q + (size_t)ch] = colour[ch] - cu * u[ch];
                }
            }
    }
    auto S_at = [&](const double *S, double X, double Y) {
        X = std::clamp(X, 0.0, (double)G);
        Y = std::clamp(Y, 0.0, (double)G);
        int ix = std::min((int)X, G - 1), iy = std::min((int)Y, G - 1);
        double fx = X - ix, fy = Y - iy;
        const double a = S[sat_at(iy, ix)], bq = S[sat_at(iy, ix + 1)];
        const double c = S[sat_at(iy + 1, ix)], d = S[sat_at(iy + 1, ix + 1)];
        return a + fx * (bq - a) + fy * (c - a) + fx * fy * (d - c - bq + a);
    };
    std::vector<int> inst((size_t)n);
    for (int s = 0; s < n; s++) {
        int best = 0;
        for (int jn = 1; jn < ni; jn++)
            if (std::abs(fld.ks[(size_t)jn] - s) < std::abs(fld.ks[(size_t)best] - s)) best = jn;
        inst[(size_t)s] = best;
    }
    const double nx[2] = {-ax[1], ax[0]};
    std::vector<double> us((size_t)n), ns((size_t)n);
    for (int s = 0; s < n; s++) {
        const double rx = p.m[s][0] - o[0], ry = p.m[s][1] - o[1];
        us[(size_t)s] = rx * ax[0] + ry * ax[1];
        ns[(size_t)s] = rx * nx[0] + ry * nx[1];
    }
    const size_t NPX = RWz * (size_t)RH;
    std::vector<double> I0(NPX * NCz), Ib(NPX * NCz), Ik(NPX * NCz);
    constexpr double HD = 0.1;
    auto model = [&](double b, double k) {
        std::fill(I0.begin(), I0.end(), 0.0);
        std::fill(Ib.begin(), Ib.end(), 0.0);
        std::fill(Ik.begin(), Ik.end(), 0.0);
        for (int s = 0; s < n; s++) {
            if (p.behind[s]) continue;
            const int jn = inst[(size_t)s];
            const double hx = fld.hx[(size_t)jn], hy = fld.hy[(size_t)jn];
            const double ud = b + k * (us[(size_t)s] - mu);
            const double cx = o[0] + ud * ax[0] + ns[(size_t)s] * nx[0], cy = o[1] + ud * ax[1] + ns[(size_t)s] * nx[1];
            const double sx = G / (2 * hx), sy = G / (2 * hy), ca = 1.0 / (sx * sy), w = 1.0 / n;
            const int i0 = std::max(x0, (int)std::floor(cx - hx - HD)), i1 = std::min(x1, (int)std::floor(cx + hx + HD));
            const int j0 = std::max(y0, (int)std::floor(cy - hy - HD)), j1 = std::min(y1, (int)std::floor(cy + hy + HD));
            for (int j = j0; j <= j1; j++)
                for (int i = i0; i <= i1; i++) {
                    const size_t q = (size_t)(j - y0) * RWz + (size_t)(i - x0);
                    if (!use[q]) continue;
                    for (int ch = 0; ch < NC; ch++) {
                        const double *S = &sat[((size_t)jn * NCz + (size_t)ch) * G1 * G1];
                        auto rect = [&](double ox, double oy) {
                            const double X0 = (i - (ox - hx)) * sx, X1 = X0 + sx, Y0 = (j - (oy - hy)) * sy, Y1 = Y0 + sy;
                            return (S_at(S, X1, Y1) - S_at(S, X0, Y1) - S_at(S, X1, Y0) + S_at(S, X0, Y0)) * ca;
                        };
                        const double v = rect(cx, cy);
                        const double dv =
                            (rect(cx + HD * ax[0], cy + HD * ax[1]) - rect(cx - HD * ax[0], cy - HD * ax[1])) / (2 * HD);
                        const size_t qc = q * NCz + (size_t)ch;
                        I0[qc] += w * v;
                        Ib[qc] += w * dv;
                        Ik[qc] += w * dv * (us[(size_t)s] - mu);
                    }
                }
        }
    };
    typedef cv::Matx<double, 3, 3> m3;
    typedef cv::Vec<double, 3> v3d;
    /* pixel q's predicted signal at gain g and its derivatives in (b, k, g) (the model's last
     * (b, k)): g I0 without a sensor; through it sum_c v_c (tone(min(x_c + g I0_c, top)) - tone(x_c)),
     * the derivatives through the tone curve's slope (0 where the full well clips) */
    auto eval = [&](size_t q, double gg, v3d &J) {
        if (NC == 1) {
            J = v3d(gg * Ib[q], gg * Ik[q], I0[q]);
            return gg * I0[q];
        }
        double pred = 0.0;
        J = v3d::all(0.0);
        for (int ch = 0; ch < 3; ch++) {
            const size_t qc = 3 * q + (size_t)ch;
            const double x = xop[qc], y = std::min(x + gg * I0[qc], fld.top);
            const double t = sensor_tone_curve(fld.tone, y) - txop[qc];
            const double sl = y < fld.top ? sensor_tone_slope(fld.tone, y) : 0.0, vs = vop[qc] * sl;
            pred += vop[qc] * t;
            J += v3d(vs * gg * Ib[qc], vs * gg * Ik[qc], vs * I0[qc]);
        }
        return pred;
    };
    double b = mu, k = 1.0, g = 1.0;
    model(b, k);
    {
        /* the gain's start: least squares on the model linearised at g = 0 (exact without a sensor) */
        double sc = 0, cc = 0;
        v3d J;
        for (size_t q = 0; q < NPX; q++)
            if (use[q]) {
                eval(q, 0.0, J);
                sc += data[q] * J[2];
                cc += J[2] * J[2];
            }
        if (!(cc > 0) || !(sc > 0)) return f;
        g = sc / cc;
    }
    bool converged = false;
    double span = 1.0;
    for (int s = 0; s < n; s++) span = std::max(span, std::fabs(us[(size_t)s] - mu));
    for (int it = 0; it < 40; it++) {
        model(b, k);
        m3 A = m3::zeros();
        v3d r3 = v3d::all(0.0);
        for (size_t q = 0; q < NPX; q++) {
            if (!use[q]) continue;
            v3d J;
            const double r = data[q] - eval(q, g, J);
            A += J * J.t();
            r3 += J * r;
        }
        cv::Matx<double, 3, 1> dx;
        if (!cv::solve(A, cv::Matx<double, 3, 1>(r3[0], r3[1], r3[2]), dx, cv::DECOMP_CHOLESKY)) return f;
        double step = std::max(std::fabs(dx(0)), std::fabs(dx(1)) * span);
        double scale = std::min(1.0, 2.0 / std::max(step, 1e-300));
        b += scale * dx(0);
        k += scale * dx(1);
        g += scale * dx(2);
        if (!std::isfinite(b) || !std::isfinite(k) || !(k > 0)) return f;
        if (step < 1e-4) {
            converged = true;
            break;
        }
    }
    if (!converged) return f;
    model(b, k);
    m3 A = m3::zeros(), meat = m3::zeros();
    size_t m = 0;
    double rr = 0;
    std::vector<double> res(NPX, 0.0); /* the fit's residuals, for the prediction's sandwich too */
    for (int j = 0; j < RH; j++)
        for (int i = 0; i < RW; i++) {
            const size_t q = (size_t)j * RWz + (size_t)i;
            if (!use[q]) continue;
            v3d J;
            const double r = data[q] - eval(q, g, J);
            res[q] = r;
            A += J * J.t();
            meat += J * J.t() * (r * r);
            rr += r * r;
            m++;
        }
    cv::Matx<double, 3, 3> Ai;
    if (cv::invert(A, Ai, cv::DECOMP_CHOLESKY) == 0 || m <= 3) return f;
    const double dof = (double)m / (double)(m - 3);
    m3 V = Ai * meat * Ai * dof;
    /* and linearised at the prediction's stretch (k = 1, the fit's b and g, the fit's residuals),
     * as the coverage path's profile does (cov_pred; profile_method states the larger): for a
     * streak much shorter than the ball the signal depends on the length at second order, and
     * noise that lengthens the fit shrinks the spread linearised there (the scan's no-sensor cell,
     * frame 16 without its rolling shutter, render seed 1017: the overhead preset at 1.0 s over
     * 1/240 s, ball 4's 0.31 px streak "off by 1.60 +- 0.21 px", a false fail) */
    model(b, 1.0);
    m3 Ap = m3::zeros(), meat_p = m3::zeros();
    for (size_t q = 0; q < NPX; q++) {
        if (!use[q]) continue;
        v3d J;
        eval(q, g, J);
        Ap += J * J.t();
        meat_p += J * J.t() * (res[q] * res[q]);
    }
    cv::Matx<double, 3, 3> Pi;
    if (cv::invert(Ap, Pi, cv::DECOMP_CHOLESKY) != 0) {
        const m3 Vp = Pi * meat_p * Pi * dof;
        f.cov_pred[0] = Vp(0, 0);
        f.cov_pred[1] = Vp(0, 1);
        f.cov_pred[2] = Vp(1, 1);
    } else {
        f.cov_pred[0] = f.cov_pred[2] = HUGE_VAL; /* the prediction does not fix the length */
        f.cov_pred[1] = 0;
    }
    f.ok = true;
    f.b = b;
    f.k = k;
    f.npar = 3;
    f.cov[0] = V(0, 0);
    f.cov[1] = V(0, 1);
    f.cov[2] = V(1, 1);
    if (diag) {
        diag->g = g;
        diag->npix = (int)m;
        diag->nband = nband;
        diag->sig_g = std::sqrt(std::max(0.0, V(2, 2)));
        diag->rms = std::sqrt(rr / (double)m);
    }
    return f;
}

} // namespace streak_internal
