/* streak_profile.cpp — the "profile" method: the predicted time density fitted to the column
 * (row) sums of a ball's coverage (see streak_measure.cpp's file comment and docs/streak.md).
 * The fit's residuals also give the moments and crossings their uncertainty.
 */
#include "streak_measure.h"

#include <algorithm>
#include <cmath>
#include <vector>
#include <cstdint>
#include <cstring>

namespace streak_internal {

double semi_cdf(double v, double h)
{
    if (v <= -h) return 0.0;
    if (v >= h) return 1.0;
    double x = v / h;
    return 0.5 + (x * std::sqrt(1 - x * x) + std::asin(x)) / PI;
}

double semi_pdf(double v, double h)
{
    if (v <= -h || v >= h) return 0.0;
    double x = v / h;
    return 2.0 * std::sqrt(1 - x * x) / (PI * h);
}

bool profile_frame_make(const cv::Mat &img, const streak_prediction &p, const double ax[2], const double o[2],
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
    int last_front = -1;
    for (int s = 0; s < n; s++) {
        if (p.behind[s]) continue;
        double rx = p.m[s][0] - o[0], ry = p.m[s][1] - o[1];
        pf.us[(size_t)s] = rx * ax[0] + ry * ax[1];
        pf.ns[(size_t)s] = rx * nx[0] + ry * nx[1];
        hw[(size_t)s] = std::sqrt(d == 0 ? p.q[s][0] : p.q[s][2]);
        pf.w[(size_t)s] = p.area[s] / n;
        lo = std::min(lo, p.m[s][d] - hw[(size_t)s]);
        hi = std::max(hi, p.m[s][d] + hw[(size_t)s]);
        last_front = s;
    }
    if (last_front < 0) return false; /* behind the camera all exposure */
    /* an instant behind the camera (streak_predict's stand-in off the image) weighs nothing: it
     * takes the place of the last instant in front before it (the first one, before any), so
     * that its stand-in position enters neither the fitted columns nor the fits' span */
    int first_front = 0;
    while (p.behind[first_front]) first_front++;
    for (int s = 0, near = first_front; s < n; s++) {
        if (!p.behind[s]) {
            near = s;
            continue;
        }
        const size_t u = (size_t)s, t = (size_t)near;
        pf.us[u] = pf.us[t];
        pf.ns[u] = pf.ns[t];
        hw[u] = hw[t];
        pf.w[u] = 0.0;
    }
    int c0 = std::max(0, (int)std::floor(lo) - 2), c1 = std::min(nd - 1, (int)std::ceil(hi) + 2);
    if (c1 - c0 < 4) return false;
    std::vector<char> ok((size_t)(c1 - c0 + 1), 1);
    for (int s = 0; s < n; s++) {
        /* an instant whose band leaves the image, or at which the ball is (partly) below the
         * slate (its column footprint is not the semi-ellipse), leaves its columns out */
        if (p.behind[s]) continue; /* off the image: no column of it */
        double he = std::sqrt(e == 0 ? p.q[s][0] : p.q[s][2]);
        if (!p.below[s] && p.m[s][e] - he - 2.0 >= 0.0 && p.m[s][e] + he + 2.0 <= ne) continue;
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
    pf.vsums.assign((size_t)(best1 - best0 + 1), 0.0);
    auto av = [](double a) {
        a = std::clamp(a, 0.0, 1.0);
        return a * (1.0 - a);
    };
    for (int j = 0; j < H; j++) {
        const float *row = img.ptr<float>(j);
        if (d == 0) {
            for (int i = best0; i <= best1; i++) {
                pf.sums[(size_t)(i - best0)] += row[i];
                pf.vsums[(size_t)(i - best0)] += av(row[i]);
            }
        } else if (j >= best0 && j <= best1) {
            double acc = 0, vacc = 0;
            for (int i = 0; i < W; i++) {
                acc += row[i];
                vacc += av(row[i]);
            }
            pf.sums[(size_t)(j - best0)] = acc;
            pf.vsums[(size_t)(j - best0)] = vacc;
        }
    }
    return true;
}

/* The sampling variance of each fitted column's sum under the renderer's stratified sampler
 * (render/sampler.c, BS_SAMPLER_STRATIFIED), from the geometry of the fitted streak (the
 * prediction's instants moved as the fit moved them). For N = n^2 samples a pixel's samples are
 * n x n jittered cells of the pixel (cell j), each given one of N time strata (l) by a random
 * permutation shuffled against the cells, uniform inside both; the light sample does not touch
 * the coverage. With F_jl the mean coverage over cell j and time stratum l, the estimate
 * a = (1/N) sum_j f(x_j, t_pi(j)) has, conditioning on the permutation (the variance of a random
 * assignment sum, sum_j F_j,pi(j): sum_jl d_jl^2 / (N - 1), d the doubly centred F, as in the
 * permutation test, e.g. Lehmann, "Nonparametrics", 1975, appendix),
 *   Var a = N^-3 sum_jl F_jl (1 - F_jl) + sum_jl d_jl^2 / (N^2 (N - 1)).
 * The first part is the jitter's: on a still edge only the ~n L cells it cuts vary, each as
 * p (1 - p), which over the edge's offset averages to L / (6 n) for any orientation (1/6
 * axis-aligned, 0.1650 at 45 degrees): N^-1.5 L / 6, L the edge's length in the pixel. The second
 * is position and time's interaction, which a random permutation leaves unstratified: for N large
 * about I / N, I = a - E_x f_x^2 - E_t f_t^2 + a^2 (f_x the time-averaged coverage at a point, f_t
 * the area fraction at an instant), 0 on a still edge, a (1 - a) / 3 for an edge that sweeps the
 * pixel at constant speed over the exposure, about delta / 6 for a still edge moved by delta px.
 * So a pixel on a still rim varies as N^-1.5 and one in the swept band as N^-1: no one scale of
 * a (1 - a) fits both. Computed cell by cell and stratum by stratum on an 8 x 8 grid of points
 * per pixel (G / n x G / n per cell) and T / N instants per stratum, for N = 1, 4, 16 (n divides
 * 8). Measured over render seeds of one frame (tests/test_streak_colvar.cpp): the seeds' variance
 * of the column sums over this model's, 0.98 at 4 spp and 1.00 at 16 spp. Its limit for large N,
 * (I + the time-averaged coverage's variance within a cell) / N, read 0.72 of the seeds' variance at
 * 144 spp (not understood yet, docs/streak.md): other N (and N not a square: the rooks pattern)
 * keep the single scale of a (1 - a), an empty result. */
static std::vector<double> column_sampling_var(const streak_prediction &p, const double ax[2], const double o[2],
                                               const profile_frame &pf, double mu, double b, double k, int N,
                                               int W, int H)
{
    constexpr int G = 8;
    const int side = (int)std::lround(std::sqrt((double)std::max(N, 0)));
    const int n = p.nsamples;
    /* instants: at least two per px of the path, a whole number per time stratum */
    const int T0 = std::clamp((int)std::ceil(2.0 * p.geom.length_px) + 16, 32, n);
    const int T = N > 0 ? ((T0 + N - 1) / N) * N : 0;
    if (N <= 0 || side * side != N || side > 4 || G % side != 0 || T > n) return {};
    const int d = pf.d;
    const size_t m = (size_t)(pf.i1 - pf.i0 + 1);
    std::vector<double> out(m, 0.0);
    const double nx[2] = {-ax[1], ax[0]};
    /* the rectangle of pixels: the fitted columns, across them the band */
    double lo = 1e300, hi = -1e300;
    for (int s = 0; s < n; s++) {
        if (p.behind[s]) continue;
        const double he = std::sqrt(d == 0 ? p.q[s][2] : p.q[s][0]);
        lo = std::min(lo, p.m[s][1 - d] - he);
        hi = std::max(hi, p.m[s][1 - d] + he);
    }
    const int ne = d == 0 ? H : W;
    const int e0 = std::max(0, (int)std::floor(lo) - 3), e1 = std::min(ne - 1, (int)std::ceil(hi) + 3);
    if (e1 < e0) return out;
    const int ce = e1 - e0 + 1, NC = N * N, cw = G / side;
    const size_t R = m * (size_t)ce;
    /* per pixel: the points' hits per (cell, stratum), and the instants that cover it whole */
    std::vector<uint16_t> cjl(R * (size_t)NC, 0), fl(R * (size_t)N, 0);
    std::vector<char> touched(R, 0);
    for (int t = 0; t < T; t++) {
        const int s = (int)(((double)t + 0.5) * n / T), l = t * N / T;
        if (p.behind[s]) continue;
        const double ud = b + k * (pf.us[(size_t)s] - mu);
        const double cx = o[0] + ud * ax[0] + pf.ns[(size_t)s] * nx[0];
        const double cy = o[1] + ud * ax[1] + pf.ns[(size_t)s] * nx[1];
        const double q0 = p.q[s][0], q1 = p.q[s][1], q2 = p.q[s][2], det = q0 * q2 - q1 * q1;
        if (!(det > 0.0)) continue;
        const double i00 = q2 / det, i01 = -q1 / det, i11 = q0 / det;
        const double c[2] = {cx, cy}, hwx = std::sqrt(q0), hwy = std::sqrt(q2);
        const double hd = d == 0 ? hwx : hwy, he = d == 0 ? hwy : hwx;
        const int a0 = std::max(pf.i0, (int)std::floor(c[d] - hd) - 1), a1 = std::min(pf.i1, (int)std::ceil(c[d] + hd) + 1);
        const int b0 = std::max(e0, (int)std::floor(c[1 - d] - he) - 1), b1 = std::min(e1, (int)std::ceil(c[1 - d] + he) + 1);
        for (int ia = a0; ia <= a1; ia++)
            for (int ib = b0; ib <= b1; ib++) {
                const size_t r = (size_t)(ia - pf.i0) * (size_t)ce + (size_t)(ib - e0);
                const double px = d == 0 ? ia : ib, py = d == 0 ? ib : ia;
                const double dx = px + 0.5 - cx, dy = py + 0.5 - cy;
                const double gx = i00 * dx + i01 * dy, gy = i01 * dx + i11 * dy;
                const double gn = std::hypot(gx, gy), rr = std::sqrt(dx * gx + dy * gy);
                /* signed distance to the rim (> 0 outside), exact for a circle */
                const double dist = gn > 0.0 ? (rr - 1.0) * rr / gn : -1e300;
                if (dist > 1.0) continue;
                touched[r] = 1;
                if (dist < -1.0) {
                    fl[r * (size_t)N + (size_t)l]++;
                    continue;
                }
                uint16_t *h = &cjl[r * (size_t)NC];
                for (int v = 0; v < G; v++)
                    for (int u = 0; u < G; u++) {
                        const double ex = px + (u + 0.5) / G - cx, ey = py + (v + 0.5) / G - cy;
                        if (ex * (i00 * ex + i01 * ey) + ey * (i01 * ex + i11 * ey) <= 1.0)
                            h[((v / cw) * side + u / cw) * N + l]++;
                    }
            }
    }
    const double per = (double)(cw * cw) * (T / N), nn = (double)N;
    std::vector<double> F((size_t)NC), Fj((size_t)N), Fl((size_t)N);
    for (size_t r = 0; r < R; r++) {
        if (!touched[r]) continue;
        double within = 0.0, all = 0.0;
        std::fill(Fj.begin(), Fj.end(), 0.0);
        std::fill(Fl.begin(), Fl.end(), 0.0);
        for (int j = 0; j < N; j++)
            for (int l = 0; l < N; l++) {
                const size_t q = (size_t)(j * N + l);
                const double v = (cjl[r * (size_t)NC + q] + (double)fl[r * (size_t)N + (size_t)l] * cw * cw) / per;
                F[q] = v;
                within += v * (1.0 - v);
                Fj[(size_t)j] += v / nn;
                Fl[(size_t)l] += v / nn;
                all += v / (nn * nn);
            }
        double dd = 0.0;
        for (int j = 0; j < N; j++)
            for (int l = 0; l < N; l++) {
                const double e = F[(size_t)(j * N + l)] - Fj[(size_t)j] - Fl[(size_t)l] + all;
                dd += e * e;
            }
        out[r / (size_t)ce] += within / (nn * nn * nn) + (N > 1 ? dd / (nn * nn * (nn - 1.0)) : 0.0);
    }
    return out;
}

/* Marginal of the coverage along the dominant image direction of the axis: sums over whole
 * columns (rows). A column sum integrates the true coverage over the column's strip exactly,
 * whatever the streak's angle, so its expectation is the integral over [i, i+1) of the
 * predicted x-marginal: each instant's ellipse contributes a semi-ellipse of half-width
 * sqrt(Q_xx) and mass A. No pixel kernel, no binning; and columns are statistically
 * independent (distinct pixels). Columns whose part of the band around the path leaves the
 * image, or that an instant below the slate touches, are not used (`clipped` streaks, and a ball
 * dropping into a pocket, keep only what is wholly visible).
 *
 * Model: instant s of the prediction, centre u_s along the axis (about the measured centroid
 * o), is moved to b + k (u_s - mu) along the axis, and the whole scaled by the amplitude a (a
 * scale on the predicted mass, fitted where amp_free says below, else held at 1); Gauss-Newton on
 * (b, k, a) with the analytic Jacobian (the model is linear in a: its column is the model at a = 1),
 * starting from the prediction itself (b = mu, k = 1, a = 1). The amplitude is a third parameter of
 * the same iteration rather than profiled out (a = m.d / m.m at each (b, k)): the two give the same
 * fit, and the 3 x 3 normal matrix gives the covariance and the leverages of all three directly. */
fit_out marginal_fit(const cv::Mat &alpha, const streak_prediction &p, const double ax[2],
                     const double o[2], double mu, double c_floor, int nsamples, double mass_sd)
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
    double b = mu, k = 1.0, a = 1.0, span = 1.0;
    for (int s = 0; s < n; s++) span = std::max(span, std::fabs(us[(size_t)s] - mu));
    /* A streak shorter than the ball: its stretch is bounded at k = 0. Noise that narrows such a
     * profile below the ball's at rest asks for k^2 < 0; a streak of zero length is a legal answer
     * and a negative one is not, so the fit then holds k = 0 and fits the shift (and the
     * amplitude) alone (at k = 0 the model's slope in k vanishes by symmetry). */
    const bool short_streak = p.geom.length_px < p.diameter;
    /* Whether the amplitude is fitted. The true mass is the predicted area times the exposure
     * exactly, but the coverage's total carries the sampling noise of every partial pixel, and with
     * the mass held a total short by its noise can only be matched by a lower, wider profile. For a
     * streak shorter than the ball the length is read from the width of a profile the ball itself
     * mostly makes, which moves with its squared length: the held fit's stretch answers a relative
     * change e of the whole data by dk = e (J^T J)^-1 J^T m in its k row (J, m at the prediction).
     * Where the total's predicted spread (mass_sd, the pixels' kappa N^-1.5 a (1 - a) over the
     * predicted coverage, streak_measure.cpp) moves k by more than 1/2, i.e. L^2 by more than L^2
     * itself, the held fit's length is mostly a reading of the mass's noise and its linearised sigma
     * means nothing: make verifier-scan's 160x90, 4 spp frame 335, ball 0, 2.5 px across, a 0.77 px
     * streak, its total's spread 0.44 of 5.03 px^2 (dk / de about -27, 2.3 for a 1-sigma total):
     * over 200 render seeds the held fit's mean length was 1.5-1.8 px where the total was 4.5-5.0
     * px^2 and 0.74-0.82 px where it was 5.25-5.75, and the scan's one coverage false fail, "off by
     * 1.34 +- 0.27 px". There the amplitude is fitted: the length is the profile's shape alone
     * (coverage scaled by any factor reads the same length), at the price of the mass's
     * information. Elsewhere the mass's share of the length is the sandwich's to carry, and the
     * mass is held: fitting the amplitude on every streak shorter than the ball made the sigma at
     * the prediction 5 % larger (median of 245 such fits at 450x300, 144 spp and 640x360, 16 spp)
     * and failed a 2.1 px streak of a 2.5 px ball at 160x90, 4 spp whose faint ends came out empty
     * in 3 of 60 seeds, where the held mass reads them back (dk / de -1.3; docs/streak.md). A
     * streak cut by the frame or the slate keeps it held: with an end cut off, the visible plateau's
     * height is what fixes the stretch. */
    bool amp_free = false;
    if (short_streak && !p.partial && mass_sd > 0.0) {
        model(mu, 1.0, true);
        double h11 = 0, h12 = 0, h22 = 0, g1 = 0, g2 = 0, mass = 0;
        for (size_t q = 0; q < m; q++) {
            h11 += jb[q] * jb[q];
            h12 += jb[q] * jk[q];
            h22 += jk[q] * jk[q];
            g1 += jb[q] * f.model[q];
            g2 += jk[q] * f.model[q];
            mass += f.model[q];
        }
        const double hd = h11 * h22 - h12 * h12;
        if (hd > 1e-12 * h11 * h22 && mass > 0.0) {
            const double dk_de = (h11 * g2 - h12 * g1) / hd; /* the stretch per relative change of the data */
            amp_free = std::fabs(dk_de) * mass_sd / mass > 0.5;
        }
    }
    bool pinned = false;
    typedef cv::Matx<double, 3, 3> mat3;
    typedef cv::Vec<double, 3> vec3;
    /* the parameters' columns of the Jacobian at column q: (b, k, a), the model a m_q(b, k) */
    auto jrow = [&](size_t q, double aa) { return vec3(aa * jb[q], aa * jk[q], f.model[q]); };
    /* the normal matrix of the free parameters (a held one: its row and column the identity's) */
    auto active = [&](int u) { return u == 0 || (u == 1 && !pinned) || (u == 2 && amp_free); };
    auto normal = [&](double aa, mat3 &A) {
        A = mat3::zeros();
        for (size_t q = 0; q < m; q++) {
            const vec3 J = jrow(q, aa);
            for (int u = 0; u < 3; u++)
                for (int v = 0; v < 3; v++)
                    if (active(u) && active(v)) A(u, v) += J[u] * J[v];
        }
        for (int u = 0; u < 3; u++)
            if (!active(u)) A(u, u) = 1.0;
    };
    /* A^-1 of the free parameters, zero in a held one's row and column; false when A is singular
     * at the scale of its diagonal */
    auto inverse = [&](const mat3 &A, mat3 &Ai) {
        const double det = cv::determinant(A);
        if (!(det > 1e-12 * A(0, 0) * A(1, 1) * A(2, 2))) return false;
        Ai = A.inv(cv::DECOMP_LU);
        for (int u = 0; u < 3; u++)
            for (int v = 0; v < 3; v++)
                if (!active(u) || !active(v)) Ai(u, v) = 0.0;
        return true;
    };
    mat3 Ai;
    bool converged = false;
    double damp = 1.0, prev_db = 0, prev_dk = 0, prev_da = 0;
    for (int it = 0; it < 60; it++) {
        model(b, k, true);
        mat3 A;
        normal(a, A);
        vec3 g(0, 0, 0);
        for (size_t q = 0; q < m; q++) {
            const vec3 J = jrow(q, a);
            const double r = f.data[q] - a * f.model[q];
            for (int u = 0; u < 3; u++)
                if (active(u)) g[u] += J[u] * r;
        }
        if (!inverse(A, Ai)) return f;
        const vec3 dx = Ai * g;
        const double db = dx[0], dk = dx[1], da = dx[2];
        /* damp large steps (the model is only locally linear) and steps that reverse the
         * previous one; the amplitude's step counts as its relative change of every column */
        double step = std::max({std::fabs(db), std::fabs(dk) * span, std::fabs(da)});
        if (it > 0 && db * prev_db + dk * prev_dk * span * span + da * prev_da < 0) damp *= 0.5;
        else damp = std::min(1.0, 2.0 * damp);
        double scale = std::min(damp, 2.0 / std::max(step, 1e-300));
        const double k_prev = k;
        b += scale * db;
        k += scale * dk;
        a += scale * da;
        prev_db = db;
        prev_dk = dk;
        prev_da = da;
        if (!std::isfinite(b) || !std::isfinite(k) || !(a > 0.0)) return f;
        if (k <= 0) {
            if (!short_streak) return f;
            /* towards the bound by halves (a long step from k = 1 is not yet the bound's answer);
             * held there once the stretch is a hundredth of a pixel */
            if (k_prev * p.geom.length_px > 0.01) {
                k = 0.5 * k_prev;
                continue;
            }
            k = 0.0;
            pinned = true;
            /* held at the bound the amplitude is held too, as the fit was before it was ever free:
             * there the length is the interval [0, sqrt(3 sigma_s)] of the prediction's sandwich,
             * and (b, a) fitted the 3-4 partial columns of a ball 2-3 px across almost exactly, its
             * own scale (weighed by its columns in the pool) at the sampler's floor: make
             * verifier-scan at SCAN_FRAMES_SCALE=0.1, such fits' sigma fell by up to 4x (160x90,
             * 4 spp, frame 110, ball 11: 0.43 -> 0.10 px for a 0.79 px streak read 0), 5 results
             * beyond 3 sigma more at 160x90, 4 and 16 spp */
            amp_free = false;
            a = 1.0;
        }
        /* the model is piecewise in the instants' column spans, so the iteration can cycle at
         * the 1e-4 px scale: a thousandth of a pixel is converged */
        if (step < 1e-3) {
            converged = true;
            break;
        }
    }
    const int npar = 1 + (pinned ? 0 : 1) + (amp_free ? 1 : 0);
    if (!converged || m <= (size_t)npar) return f;
    model(b, k, true);
    {
        mat3 A;
        normal(a, A);
        if (!inverse(A, Ai)) return f;
    }
    /* the Jacobian's rows at the fit, before f.model takes the amplitude */
    std::vector<vec3> J(m);
    for (size_t q = 0; q < m; q++) J[q] = jrow(q, a);
    f.resid.resize(m);
    f.slope.resize(m);
    for (size_t q = 0; q < m; q++) {
        f.model[q] *= a;
        f.resid[q] = f.data[q] - f.model[q];
        f.slope[q] = -a * jb[q] / ax[d];
    }
    /* The variance of the fit: the sandwich (J^T J)^-1 (sum_i J_i J_i^T v_i) (J^T J)^-1, columns
     * independent, v_i the variance of column sum i. A column's sum is a sum of pixels' coverage,
     * each a fraction of the pixel's samples, whose variance vanishes where the coverage is 0 or
     * 1 and is largest where it is partial: v_i = c u_i, u_i = sum over the column of a (1 - a)
     * (binomial in shape; the sampler's stratification and the samples per pixel set the scale c).
     * c pools the residuals of all columns, each corrected for its leverage h_i (a column that
     * steers the fit keeps a residual smaller than its noise, E r_i^2 = v_i (1 - h_i)):
     * c = sum r_i^2 / sum u_i (1 - h_i). Using each column's own r_i^2 instead (HC1) puts a
     * 1-degree-of-freedom estimate of each v_i into sigma, with the leverage ignored: with the
     * 8-12 columns of a short streak at small size that sigma was itself off by a factor 2 from
     * seed to seed, and smallest where the error was largest. Without any partial coverage in the
     * fitted columns (u = 0) the HC1 form is used. The leverages are those of the npar fitted
     * parameters (the shift alone held at k = 0, the amplitude where it is free). Where the
     * samples per pixel allow it (column_sampling_var: N = 1, 4, 16) u_i is replaced by g_i, the
     * stratified sampler's own variance of column sum i, and c ~ 1. */
    /* the column variances' shape: the stratified sampler's variance of each column sum at the
     * fitted geometry (column_sampling_var), c ~ 1; where N is not known, sum a (1 - a) (c ~ N^-1.5
     * on still edges, see coverage_noise_floor) */
    const std::vector<double> gv = column_sampling_var(p, ax, o, pf, mu, b, k, nsamples, alpha.cols, alpha.rows);
    const bool geometric = !gv.empty();
    const std::vector<double> &shape = geometric ? gv : pf.vsums;
    double rr = 0, uh = 0, smax = 0;
    for (size_t q = 0; q < m; q++) smax = std::max(smax, shape[q]);
    int informative = 0;
    for (size_t q = 0; q < m; q++) {
        const double h = J[q].dot(Ai * J[q]);
        rr += f.resid[q] * f.resid[q];
        uh += shape[q] * std::max(0.0, 1.0 - h);
        /* a column whose sum can vary (the margins about the band, empty, cannot): what gives the
         * scale its degrees of freedom */
        if (shape[q] > 0.02 * smax) informative++;
    }
    /* the single scale of before keeps its degrees of freedom of before (every fitted column) */
    f.informative = geometric ? informative : (int)m;
    f.sampler_shape = geometric;
    /* A fit with as many parameters as columns that can vary (b, k and the amplitude on the 3
     * partial columns of a ball 2.8 px across at 4 spp: the break at 160x90, frame 602 of the
     * scan's cell, ball 2) matches its data exactly: every leverage is 1, sum u (1 - h) = 0 and
     * the residuals are rounding (1e-21), and the HC1 form of them stated sigma 1.4e-8 px, "off by
     * 0.81 +- 0.00 px", a false fail (4 in the whole scan). Its residuals then say nothing of the
     * scale: it is the model's own, 1 with the sampler's shape (its variance, not a shape) and the
     * sampler's floor c_floor with the single scale, and the image's pool (streak_analyse_impl)
     * weighs it with no degrees of freedom of its own. */
    bool exact = false;
    for (size_t q = 0; q < m && !(uh > 0.0) && (geometric || c_floor > 0.0); q++) exact = exact || shape[q] > 0.0;
    const bool modelled = (uh > 0.0 && rr > 0.0) || exact;
    /* c from the residuals has as many degrees of freedom as there are informative columns less
     * the fitted parameters: for a ball a few pixels across, at few samples per pixel, that is 1-3,
     * and quantised column sums can then be fitted exactly (the break at 160x90 and 4 spp: row
     * sums 1, 2.75, 2.75, 1 of a 0.37 px streak matched to 0.005 by a stretch of 4, c = 0.0002,
     * "off by 1.11 +- 0.13 px", a false fail). The sampler's own variance bounds c from below. */
    const double c_least = geometric ? COVERAGE_SCALE_FLOOR : c_floor;
    const double c = exact ? (geometric ? 1.0 : c_floor) : modelled ? std::max(rr / uh, c_least) : 0.0;
    f.c_rr = rr;
    f.c_uh = uh;
    f.c_shape = c;
    /* c as the scale of a pixel's a (1 - a), which the moments and the shear take */
    double su = 0, sg = 0;
    for (size_t q = 0; q < m; q++) {
        su += pf.vsums[q];
        sg += shape[q];
    }
    f.c = geometric ? (su > 0.0 ? c * sg / su : 0.0) : c;
    f.npar = npar;
    const double hc1 = (double)m / (double)(m - (size_t)npar);
    auto column_var = [&](size_t q) { return modelled ? c * shape[q] : f.resid[q] * f.resid[q] * hc1; };
    /* (b, k) of Ei (sum_q J_q J_q^T v_q) Ei into out: var b, cov(b, k), var k */
    auto sandwich = [&](const mat3 &Ei, const std::vector<vec3> &Jr, double out[3]) {
        mat3 meat = mat3::zeros();
        for (size_t q = 0; q < m; q++) meat += Jr[q] * Jr[q].t() * column_var(q);
        const mat3 V = Ei * meat * Ei;
        out[0] = V(0, 0);
        out[1] = V(0, 1);
        out[2] = V(1, 1);
    };
    sandwich(Ai, J, f.cov);
    f.colvar.resize(m);
    for (size_t q = 0; q < m; q++) f.colvar[q] = column_var(q);
    /* and at the prediction: the Jacobian at (b, k = 1, a = 1), the same column variances and
     * the same free parameters (the stretch free: the prediction is no bound) */
    {
        const std::vector<double> model_fit = f.model;
        const bool pinned_fit = pinned;
        pinned = false;
        model(b, 1.0, true);
        std::vector<vec3> Jp(m);
        for (size_t q = 0; q < m; q++) Jp[q] = jrow(q, 1.0);
        mat3 A, Pi;
        normal(1.0, A);
        if (inverse(A, Pi)) {
            sandwich(Pi, Jp, f.cov_pred);
        } else {
            f.cov_pred[0] = f.cov_pred[2] = HUGE_VAL; /* the prediction does not fix the length */
            f.cov_pred[1] = 0;
        }
        pinned = pinned_fit;
        model(b, k, true); /* leave the fit's Jacobian, as before */
        f.model = model_fit;
    }
    /* held at k = 0 the fit's own sandwich has no k: the stretch's spread is the prediction's */
    if (pinned) {
        f.cov[0] = std::max(f.cov[0], f.cov_pred[0]);
        f.cov[1] = f.cov_pred[1];
        f.cov[2] = f.cov_pred[2];
    }
    f.b = b;
    f.k = k;
    f.a = a;
    f.pinned = pinned;
    f.ok = true;
    /* Held at k = 0: the squared length s = k^2 Lp^2 without the bound (s_hat, may be negative;
     * the length's interval of interval_pass, streak_measure.cpp). The column profile is linear in
     * s to first order (its variance grows by s / 12; docs/streak.md), so one Gauss-Newton step in
     * (b, s) from (b, s = 0), with the slope in s the secant (M(b, k = 1) - M(b, k = 0)) / Lp^2 (at
     * k = 0 the slope in k vanishes), is s's least-squares estimate on the line through the held
     * answer and the prediction; its variance is the same sandwich, the same column variances. */
    if (pinned && p.geom.length_px > 0.0) {
        const std::vector<double> model_fit = f.model;
        const double lp2 = p.geom.length_px * p.geom.length_px;
        model(b, 1.0, false);
        const std::vector<double> m1 = f.model;
        model(b, 0.0, true);
        double s11 = 0, s12 = 0, s22 = 0, g1 = 0, g2 = 0;
        std::vector<double> js(m);
        /* at the fitted amplitude a (held at it: the step is in (b, s) alone) */
        for (size_t q = 0; q < m; q++) {
            jb[q] *= a;
            js[q] = a * (m1[q] - f.model[q]) / lp2;
            const double r = f.data[q] - a * f.model[q];
            s11 += jb[q] * jb[q];
            s12 += jb[q] * js[q];
            s22 += js[q] * js[q];
            g1 += jb[q] * r;
            g2 += js[q] * r;
        }
        const double sd = s11 * s22 - s12 * s12;
        if (sd > 1e-12 * s11 * s22) {
            double vs = 0;
            for (size_t q = 0; q < m; q++) {
                const double cq = (-s12 * jb[q] + s11 * js[q]) / sd;
                vs += cq * cq * column_var(q);
            }
            f.s_hat = (s11 * g2 - s12 * g1) / sd;
            f.s_var = vs;
        }
        model(b, k, true); /* leave the fit's model and Jacobian, as before */
        f.model = model_fit;
    }
    return f;
}

void profile_method(const fit_out &fit, const streak_prediction &p, const double ax[2], const double cm[2],
                    const double cp[2], double pc_u, bool from_plate, bs_streak_method *out, double sig_split[2])
{
    const double nx[2] = {-ax[1], ax[0]};
    /* Across the axis the streak's place is the measured centroid's (plus each point's predicted
     * offset from the predicted centroid). Not for a streak cut by the frame or the slate: the
     * measured centroid is then the visible part's and the predicted one the whole streak's, which
     * differ across the axis as much as the cut is oblique (the explicit camera at 320x180: ball 13
     * leaving the frame's right edge, its visible centroid 1.0 px across the axis from the whole
     * one's, a false fail "off by 1.02 +- 0.05 px"); there the place across the axis is the
     * prediction's, and only the fit along it is measured. */
    const double cross = p.partial ? (cp[0] - cm[0]) * nx[0] + (cp[1] - cm[1]) * nx[1] : 0.0;
    auto mapf = [&](const double x[2], double o[2]) {
        double u = (x[0] - cm[0]) * ax[0] + (x[1] - cm[1]) * ax[1];
        double dn = (x[0] - cp[0]) * nx[0] + (x[1] - cp[1]) * nx[1] + cross;
        double um = fit.b + fit.k * (u - pc_u);
        o[0] = cm[0] + um * ax[0] + dn * nx[0];
        o[1] = cm[1] + um * ax[1] + dn * nx[1];
    };
    double st[2], en[2];
    mapf(p.geom.start_px, st);
    mapf(p.geom.end_px, en);
    set_method(out, st, en, fit.k * p.geom.length_px, p.geom);
    /* 1-sigma of start, end and length from the fit's covariance */
    /* the larger of the spreads linearised at the fit and at the prediction (cov_pred): near a
     * zero length the first shrinks as noise lengthens the fit */
    const double vk = std::max(fit.cov[2], fit.cov_pred[2]);
    double sig = p.geom.length_px * std::sqrt(std::max(0.0, vk));
    /* the same from each linearisation alone (for the t interval of the pooled scale) */
    double sf = p.geom.length_px * std::sqrt(std::max(0.0, fit.cov[2]));
    double sp = p.geom.length_px * std::sqrt(std::max(0.0, fit.cov_pred[2]));
    /* on the plate signal: plus the systematic terms (quadrature) */
    const double sys_end = from_plate ? PLATE_SYS_FRAC * p.diameter : 0.0;
    if (from_plate) sig = std::hypot(sig, PLATE_SYS_LEN_FRAC * p.diameter);
    for (const double *x : {p.geom.start_px, p.geom.end_px}) {
        double dd = (x[0] - cm[0]) * ax[0] + (x[1] - cm[1]) * ax[1] - pc_u;
        const double ef = std::sqrt(std::max(0.0, fit.cov[0] + 2 * dd * fit.cov[1] + dd * dd * fit.cov[2]));
        const double ep = std::sqrt(std::max(0.0, fit.cov_pred[0] + 2 * dd * fit.cov_pred[1] + dd * dd * fit.cov_pred[2]));
        const double se = std::max(ef, ep);
        sig = std::max(sig, from_plate ? std::hypot(se, sys_end) : se);
        sf = std::max(sf, ef);
        sp = std::max(sp, ep);
    }
    out->uncertainty_px = sig * SIGMA_SCALE;
    if (sig_split) {
        sig_split[0] = sf * SIGMA_SCALE;
        sig_split[1] = sp * SIGMA_SCALE;
    }
}

} // namespace streak_internal

namespace streak_internal {

cv::Mat coverage_copy(const image_io_channel *c, int W, int H)
{
    const size_t st = c->stride > 1 ? c->stride : 1;
    if (st == 1) return cv::Mat(H, W, CV_32F, const_cast<float *>(c->data)).clone();
    cv::Mat m(H, W, CV_32F);
    float *dst = m.ptr<float>(0);
    const float *src = c->data;
    const size_t np = (size_t)W * (size_t)H;
    for (size_t p = 0; p < np; p++) dst[p] = src[p * st];
    return m;
}

int coverage_samples(const image_io_image *img)
{
    const size_t np = (size_t)img->width * (size_t)img->height;
    float vmin = 2.0f;
    bool any = false;
    /* the channels' values as they lie in memory (an interleaved block: each pixel's once); the
     * order does not change a minimum */
    for (int c = 0; c < img->nextra; c++) {
        if (std::strncmp(img->extra[c].name, "cov.", 4) != 0) continue;
        const size_t st = img->extra[c].stride > 1 ? img->extra[c].stride : 1;
        const float *v = img->extra[c].data;
        for (size_t i = 0; i < np; i++)
            if (v[i * st] > 0.0f && v[i * st] < 1.0f) {
                vmin = std::min(vmin, v[i * st]);
                any = true;
            }
    }
    if (!any) return 0;
    /* the smallest partial value is 1 / N where some pixel has a single hit, else a multiple:
     * the least N that makes every value a whole number of samples */
    const int n0 = (int)std::lround(1.0 / (double)vmin);
    for (int n = std::max(1, n0); n <= STREAK_MAX_COVERAGE_SAMPLES; n += std::max(1, n0)) {
        bool whole = true;
        for (int c = 0; c < img->nextra && whole; c++) {
            if (std::strncmp(img->extra[c].name, "cov.", 4) != 0) continue;
            const size_t st = img->extra[c].stride > 1 ? img->extra[c].stride : 1;
            const float *v = img->extra[c].data;
            for (size_t i = 0; i < np && whole; i++) {
                if (!(v[i * st] > 0.0f && v[i * st] < 1.0f)) continue;
                const double h = (double)v[i * st] * n;
                whole = std::fabs(h - std::round(h)) <= 1e-4 * n;
            }
        }
        if (whole) return n;
    }
    return 0;
}

/* Student's t density with nu degrees of freedom at x (the t of a normal error over a scale
 * estimated with nu degrees of freedom) */
static double t_density(double x, double nu, double lnorm)
{
    return std::exp(lnorm - 0.5 * (nu + 1.0) * std::log1p(x * x / nu));
}

double t_sigma_factor(double nu)
{
    if (!(nu > 0.0)) return HUGE_VAL;
    if (nu > 1e6) return 1.0;
    /* P(|Z| <= 3) of a normal Z, halved: the two-sided 3-sigma coverage 0.99730 */
    const double half = 0.5 * std::erf(3.0 / std::sqrt(2.0));
    const double lnorm = std::lgamma(0.5 * (nu + 1.0)) - std::lgamma(0.5 * nu) - 0.5 * std::log(nu * PI);
    /* F(t) - 1/2 = int_0^t density, Simpson's rule on [0, t] in 2048 parts (the density is smooth
     * on the scale 1; t = 236 at nu = 1); Newton on t from 3 */
    auto cdf_half = [&](double t) {
        const int m = 2048;
        const double h = t / m;
        double acc = t_density(0.0, nu, lnorm) + t_density(t, nu, lnorm);
        for (int i = 1; i < m; i++) acc += (i & 1 ? 4.0 : 2.0) * t_density(i * h, nu, lnorm);
        return acc * h / 3.0;
    };
    double t = 3.0;
    for (int it = 0; it < 100; it++) {
        const double f = cdf_half(t) - half, step = f / t_density(t, nu, lnorm);
        /* F is concave on t > 0: Newton from below stays below the root */
        t = std::max(3.0, t - step);
        if (std::fabs(step) < 1e-10 * t) break;
    }
    return t / 3.0;
}

double square_root_rms(double lp, double ss)
{
    if (!(ss > 0.0) || !std::isfinite(ss) || !std::isfinite(lp)) return 0.0;
    lp = std::fabs(lp);
    /* in units of ss: m = lp^2 / ss, L_hat^2 / ss = max(0, m + w), w ~ N(0, 1); the mean square
     * error over ss is g(m) = m Phi(-m) (w < -m: L_hat = 0, off by lp) + the integral over
     * L_hat > 0, in t = L_hat / sqrt(ss) (w = t^2 - m, dw = 2 t dt), of (t - sqrt m)^2 2 t phi(t^2 - m):
     * smooth in t, and nil (below e^-72) outside |t^2 - m| <= 12 */
    const double m = lp * lp / ss;
    if (m > 1e6) return ss / (2.0 * lp); /* the next term is 15 / (16 m^2) of it */
    const double r = std::sqrt(m), t0 = std::sqrt(std::max(0.0, m - 12.0)), t1 = std::sqrt(m + 12.0);
    const int n = 2048;
    const double h = (t1 - t0) / n;
    auto f = [&](double t) {
        const double w = t * t - m;
        return (t - r) * (t - r) * 2.0 * t * std::exp(-0.5 * w * w);
    };
    double acc = f(t0) + f(t1);
    for (int i = 1; i < n; i++) acc += (i & 1 ? 4.0 : 2.0) * f(t0 + i * h);
    const double g = m * 0.5 * std::erfc(m / std::sqrt(2.0)) + acc * h / 3.0 / std::sqrt(2.0 * PI);
    return std::sqrt(ss * g);
}

double coverage_noise_scale(int nsamples)
{
    return nsamples > 0 ? std::pow((double)nsamples, -1.5) : 0.0;
}

double coverage_noise_floor(int nsamples)
{
    return 0.25 * coverage_noise_scale(nsamples);
}

} // namespace streak_internal
