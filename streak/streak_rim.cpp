/* streak_rim.cpp — the profile's time density fitted to a short streak's pixels (rim_fit).
 *
 * For a streak shorter than the ball the column sums see the length only through the spread it
 * adds to the ball's column profile (L^2 / 12): every column mixes the rim pixels that carry it
 * (the ends of the streak, whose rim the motion smears) with those that carry none but noise (the
 * rim along the path), and the column fit weighs the columns alike. Fitted pixel by pixel, with
 * each pixel weighed by its own sampling variance, the same time density measures L^2 with a
 * sigma 1.7-2.8 times smaller (the Fisher information of the two on a 9 px ball moving 0.3-1 px
 * at 144 spp, the pixels' variances taken over 200 renders of it; docs/streak.md, "The short
 * streak in two dimensions").
 *
 * The model: the ball's coverage of pixel p is the time average over T equally weighted instants
 * of the exact area of the instant's silhouette ellipse inside the pixel (an affine map takes the
 * ellipse to the unit disc and the pixel to a parallelogram: the disc's intersection with a
 * polygon is a sum over its edges of the disc's part of the triangle from the centre). Each
 * instant's centre moves as the column fit moves it, u -> b + k u along the axis about the
 * instants' mean, plus n across it; the fitted parameters are b, n and s = k^2 Lp^2 (the squared
 * length, px^2), s < 0 continued linearly from s = 0 (where the noise narrows a streak below the
 * ball at rest the estimate of L^2 is negative, as the column fit's held_square). Under a rolling
 * shutter the silhouettes are the prediction's, the region each row sees at its own time
 * (rolling_silhouette, streak_predict.cpp).
 *
 * The variance of pixel p's coverage under the stratified sampler (render/sampler.c: N = n^2
 * samples, one per cell of an n x n grid, jittered, the N time strata permuted against the cells):
 * conditioning on the permutation (the variance of a random assignment sum, as in
 * column_sampling_var of streak_profile.cpp), with F_jl the mean coverage over cell j and time
 * stratum l,
 *   Var a = N^-3 J + (N^2 a - J - N sum_j F_j.^2 - N sum_l F_.l^2 + N^2 a^2) / (N^2 (N - 1)),
 * J = sum_jl F_jl (1 - F_jl), F_j. the cell's time average, F_.l the pixel's at stratum l. That
 * is (a - E_j F_j.^2 - E_l F_.l^2 + a^2) / (N - 1) - J / (N^3 (N - 1)). Computed with P x P points
 * per cell and the T instants: against the exact sum over cells and strata (1152 instants, 4 x 4
 * points a cell) it is within 0.3-1.5 % at 64-144 spp, and the exact sum matches the variance over
 * 300 renders (0.99-1.03; docs/streak.md). The earlier large-N limit of column_sampling_var took
 * the coverage's variance at points, not over the sampler's cells, and read 0.72-0.84 of it.
 *
 * The fit is weighted least squares with the weights 1 / Var a at the prediction, then once
 * again at the first fit (a pixel the prediction holds still but the image has moved would
 * otherwise weigh as a pixel of no variance); its covariance is c (J^T W J)^-1 with c = 1, the
 * model's (the sampler's variance, not a scale estimated from a handful of pixels, so the error
 * over sigma is normal, not Student's t), or the residuals' chi^2 per degree of freedom where that
 * is larger (the image is not what the model says: another sampler, a filter). Taken at the fit
 * and at the prediction, as the column fit's.
 */
#include "streak_measure.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace streak_internal {

namespace {

inline double cross2(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

/* signed area of the unit disc's part of the triangle (0, a, b) */
double tri_disc(double ax, double ay, double bx, double by)
{
    const double da = ax * ax + ay * ay, db = bx * bx + by * by;
    if (da <= 1.0 && db <= 1.0) return 0.5 * cross2(ax, ay, bx, by);
    auto sector = [](double ux, double uy, double vx, double vy) {
        return 0.5 * std::atan2(cross2(ux, uy, vx, vy), ux * vx + uy * vy);
    };
    const double dx = bx - ax, dy = by - ay;
    const double A = dx * dx + dy * dy, B = ax * dx + ay * dy, C = da - 1.0;
    const double disc = B * B - A * C;
    if (!(A > 0.0) || disc <= 0.0) return sector(ax, ay, bx, by);
    const double sq = std::sqrt(disc);
    const double t1 = std::clamp((-B - sq) / A, 0.0, 1.0), t2 = std::clamp((-B + sq) / A, 0.0, 1.0);
    const double p1x = ax + t1 * dx, p1y = ay + t1 * dy, p2x = ax + t2 * dx, p2y = ay + t2 * dy;
    return sector(ax, ay, p1x, p1y) + 0.5 * cross2(p1x, p1y, p2x, p2y) + sector(p2x, p2y, bx, by);
}

/* One instant's silhouette: centre, shape Q, its Cholesky factor's inverse and bounds. */
struct ell {
    double mx, my, q0, q1, q2;
    double i00, i10, i11; /* A^-1, A lower triangular with A A^T = Q */
    double det;           /* det A: image area per unit disc area */
    double hx, hy;        /* half-extents along x and y */
};

bool ell_make(double mx, double my, const double q[3], ell &e)
{
    if (!(q[0] > 0.0)) return false;
    const double a11 = std::sqrt(q[0]), a21 = q[1] / a11, r = q[2] - a21 * a21;
    if (!(r > 0.0)) return false;
    const double a22 = std::sqrt(r);
    e.mx = mx;
    e.my = my;
    e.q0 = q[0];
    e.q1 = q[1];
    e.q2 = q[2];
    e.i00 = 1.0 / a11;
    e.i10 = -a21 / (a11 * a22);
    e.i11 = 1.0 / a22;
    e.det = a11 * a22;
    e.hx = std::sqrt(q[0]);
    e.hy = std::sqrt(q[2]);
    return true;
}

/* the exact area of ellipse e inside the unit pixel [x, x + 1] x [y, y + 1] */
double ell_pixel_area(const ell &e, double x, double y)
{
    if (x + 1.0 <= e.mx - e.hx || x >= e.mx + e.hx || y + 1.0 <= e.my - e.hy || y >= e.my + e.hy) return 0.0;
    double zx[4], zy[4];
    const double cx[4] = {x, x + 1.0, x + 1.0, x}, cy[4] = {y, y, y + 1.0, y + 1.0};
    bool all_in = true;
    for (int i = 0; i < 4; i++) {
        const double dx = cx[i] - e.mx, dy = cy[i] - e.my;
        zx[i] = e.i00 * dx;
        zy[i] = e.i10 * dx + e.i11 * dy;
        all_in = all_in && zx[i] * zx[i] + zy[i] * zy[i] <= 1.0;
    }
    if (all_in) return 1.0;
    double a = 0.0;
    for (int i = 0; i < 4; i++) a += tri_disc(zx[i], zy[i], zx[(i + 1) & 3], zy[(i + 1) & 3]);
    return std::clamp(a * e.det, 0.0, 1.0);
}

inline bool ell_inside(const ell &e, double x, double y)
{
    const double dx = x - e.mx, dy = y - e.my;
    const double zx = e.i00 * dx, zy = e.i10 * dx + e.i11 * dy;
    return zx * zx + zy * zy <= 1.0;
}

struct rim_frame {
    int x0 = 0, y0 = 0, w = 0, h = 0; /* the pixels fitted */
    int T = 0;
    /* per instant, the silhouette's centre along (u) and across (v) the axis from cp, and its shape */
    std::vector<double> u, v, q;
    double cp[2] = {0, 0};
    double ax[2] = {1, 0}, nx[2] = {0, 1};
    double lp = 0;
};

/* Instant t's silhouette, its centre moved to (b, n, k) */
inline bool instant_at(const rim_frame &f, int t, double b, double n, double k, ell &e)
{
    const size_t i = (size_t)t;
    const double ua = b + k * f.u[i], va = n + f.v[i];
    const double mx = f.cp[0] + ua * f.ax[0] + va * f.nx[0], my = f.cp[1] + ua * f.ax[1] + va * f.nx[1];
    return ell_make(mx, my, &f.q[3 * i], e);
}

/* the model coverage of every fitted pixel at (b, n, k >= 0) */
void model_k(const rim_frame &f, double b, double n, double k, std::vector<double> &out)
{
    out.assign((size_t)f.w * (size_t)f.h, 0.0);
    const double wt = 1.0 / f.T;
    for (int t = 0; t < f.T; t++) {
        ell e;
        if (!instant_at(f, t, b, n, k, e)) continue;
        const int j0 = std::max(0, (int)std::floor(e.my - e.hy) - f.y0), j1 = std::min(f.h - 1, (int)std::floor(e.my + e.hy) - f.y0);
        const int i0 = std::max(0, (int)std::floor(e.mx - e.hx) - f.x0), i1 = std::min(f.w - 1, (int)std::floor(e.mx + e.hx) - f.x0);
        for (int j = j0; j <= j1; j++) {
            double *o = out.data() + (size_t)j * (size_t)f.w;
            for (int i = i0; i <= i1; i++) o[i] += wt * ell_pixel_area(e, (double)(f.x0 + i), (double)(f.y0 + j));
        }
    }
}

/* the model at (b, n, s), s = k^2 lp^2; s < 0: continued linearly from s = 0 with the slope between
 * s = 0 and s = se */
void model_s(const rim_frame &f, double b, double n, double s, std::vector<double> &out,
             std::vector<double> &tmp)
{
    if (s >= 0.0) {
        model_k(f, b, n, std::sqrt(s) / f.lp, out);
        return;
    }
    const double se = std::max(1e-4, f.lp * f.lp);
    model_k(f, b, n, 0.0, out);
    model_k(f, b, n, std::sqrt(se) / f.lp, tmp);
    for (size_t i = 0; i < out.size(); i++) out[i] += s * (tmp[i] - out[i]) / se;
}

/* Var of each pixel's coverage under the stratified sampler at N = side^2 samples, for the
 * streak at (b, n, k) (the file comment); a: the model coverage there */
std::vector<double> pixel_var(const rim_frame &f, double b, double n, double k, int N,
                              const std::vector<double> &a)
{
    const int side = (int)std::lround(std::sqrt((double)N));
    const int P = std::max(2, (int)std::ceil(32.0 / side));
    const int G = side * P, NP = G * G;
    const size_t np = a.size();
    std::vector<double> var(np, 0.0);
    std::vector<float> fx((size_t)NP);
    std::vector<int> cell((size_t)N);
    std::vector<char> corner((size_t)(side + 1) * (size_t)(side + 1));
    /* the strata: T instants, each of N strata holding T / N of them when T >= N (T a multiple of
     * N then), else each instant stands for its own */
    const bool grouped = f.T >= N && f.T % N == 0;
    const int per = grouped ? f.T / N : 1;
    const int nstrata = grouped ? N : f.T;
    std::vector<double> ft((size_t)nstrata);
    for (int j = 0; j < f.h; j++) {
        const int row = f.y0 + j;
        for (int i = 0; i < f.w; i++) {
            const size_t q = (size_t)j * (size_t)f.w + (size_t)i;
            if (!(a[q] > 1e-12 && a[q] < 1.0 - 1e-12)) continue;
            const double px = f.x0 + i, py = row;
            std::fill(fx.begin(), fx.end(), 0.0f);
            std::fill(ft.begin(), ft.end(), 0.0);
            double J = 0.0;
            for (int t = 0; t < f.T; t++) {
                ell e;
                if (!instant_at(f, t, b, n, k, e)) continue;
                const double ar = ell_pixel_area(e, px, py);
                ft[(size_t)(t / per)] += ar / per;
                if (ar <= 0.0) continue;
                if (ar >= 1.0) {
                    for (float &v : fx) v += 1.0f;
                    continue;
                }
                std::fill(cell.begin(), cell.end(), 0);
                /* cell by cell: one whose corners are all inside is wholly inside (the ellipse is
                 * convex); one whose centre lies further outside than its half-diagonal over the
                 * minor semi-axis (in the unit disc's coordinates) has no point inside; the others
                 * point by point. The same points' verdicts as testing every point */
                for (int cy = 0; cy <= side; cy++)
                    for (int cx = 0; cx <= side; cx++)
                        corner[(size_t)(cy * (side + 1) + cx)] = ell_inside(e, px + (double)cx / side, py + (double)cy / side);
                const double lmin = 0.5 * (e.q0 + e.q2) - std::sqrt(0.25 * (e.q0 - e.q2) * (e.q0 - e.q2) + e.q1 * e.q1);
                const double reach = lmin > 0.0 ? 1.0 + 0.70710678118654752 / side / std::sqrt(lmin) : HUGE_VAL;
                for (int cy = 0; cy < side; cy++)
                    for (int cx = 0; cx < side; cx++) {
                        const size_t k0 = (size_t)(cy * (side + 1) + cx);
                        const bool c00 = corner[k0], c10 = corner[k0 + 1], c01 = corner[k0 + (size_t)side + 1],
                                   c11 = corner[k0 + (size_t)side + 2];
                        const size_t ci = (size_t)(cy * side + cx);
                        if (c00 && c10 && c01 && c11) {
                            cell[ci] = P * P;
                            for (int gy = cy * P; gy < (cy + 1) * P; gy++)
                                for (int gx = cx * P; gx < (cx + 1) * P; gx++) fx[(size_t)gy * (size_t)G + (size_t)gx] += 1.0f;
                            continue;
                        }
                        if (!c00 && !c10 && !c01 && !c11) {
                            const double dx = px + (cx + 0.5) / side - e.mx, dy = py + (cy + 0.5) / side - e.my;
                            const double zx = e.i00 * dx, zy = e.i10 * dx + e.i11 * dy;
                            if (std::sqrt(zx * zx + zy * zy) > reach) continue;
                        }
                        for (int gy = cy * P; gy < (cy + 1) * P; gy++) {
                            const double y = py + (gy + 0.5) / G;
                            float *fr = fx.data() + (size_t)gy * (size_t)G;
                            for (int gx = cx * P; gx < (cx + 1) * P; gx++)
                                if (ell_inside(e, px + (gx + 0.5) / G, y)) {
                                    fr[gx] += 1.0f;
                                    cell[ci]++;
                                }
                        }
                    }
                for (int c = 0; c < N; c++) {
                    const double F = (double)cell[(size_t)c] / (P * P);
                    J += F * (1.0 - F);
                }
            }
            /* J over cells and strata: each instant stands for N / T strata */
            J *= (double)N / f.T;
            double ej2 = 0.0;
            for (int cy = 0; cy < side; cy++)
                for (int cx = 0; cx < side; cx++) {
                    double sum = 0.0;
                    for (int gy = cy * P; gy < (cy + 1) * P; gy++)
                        for (int gx = cx * P; gx < (cx + 1) * P; gx++) sum += fx[(size_t)gy * (size_t)G + (size_t)gx];
                    const double F = sum / ((double)P * P * f.T);
                    ej2 += F * F;
                }
            ej2 /= N;
            double el2 = 0.0;
            for (double v : ft) el2 += v * v;
            el2 /= nstrata;
            const double aq = a[q];
            var[q] = std::max(0.0, (aq - ej2 - el2 + aq * aq) / (N - 1.0) - J / ((double)N * N * N * (N - 1.0)));
        }
    }
    return var;
}

} // namespace

bool rim_applies(const streak_prediction &p, int nsamples)
{
    const int side = (int)std::lround(std::sqrt((double)std::max(nsamples, 0)));
    if (nsamples < RIM_MIN_SAMPLES || side * side != nsamples || nsamples > STREAK_MAX_COVERAGE_SAMPLES) return false;
    const double lp = p.geom.length_px;
    return !p.partial && p.nbehind == 0 && p.nbelow == 0 && !(p.table_hidden > 0.0) && lp > 0.0 && lp < p.diameter;
}

namespace {
/* The fitted pixels and the instants' silhouettes of ball index (prediction p) on a W x H image;
 * false where the fit does not apply */
bool frame_make(const streak_prediction &p, const double axis[2], int N, int W, int H, rim_frame &f)
{
    const int n = p.nsamples;
    if (!rim_applies(p, N) || n < 2) return false;
    f.lp = p.geom.length_px;
    f.ax[0] = axis[0];
    f.ax[1] = axis[1];
    f.nx[0] = -f.ax[1];
    f.nx[1] = f.ax[0];
    /* the instants: at least 4 per px of the path and 48 in all, a multiple of N up to 64 spp (the
     * strata's own instants), at most the prediction's */
    int T = std::clamp((int)std::ceil(4.0 * f.lp) + 48, 48, 192);
    if (N <= 64) T = ((T + N - 1) / N) * N;
    T = std::min(T, n);
    f.T = T;
    std::vector<int> ks((size_t)T);
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (int t = 0; t < T; t++) {
        const int s = (int)(((double)t + 0.5) * n / T);
        ks[(size_t)t] = s;
        f.cp[0] += p.m[s][0] / T;
        f.cp[1] += p.m[s][1] / T;
        const double hx = std::sqrt(p.q[s][0]), hy = std::sqrt(p.q[s][2]);
        lo[0] = std::min(lo[0], p.m[s][0] - hx);
        hi[0] = std::max(hi[0], p.m[s][0] + hx);
        lo[1] = std::min(lo[1], p.m[s][1] - hy);
        hi[1] = std::max(hi[1], p.m[s][1] + hy);
    }
    /* the pixels: the silhouettes' box and 2 px beyond (the fit moves them), inside the image */
    const int x0 = (int)std::floor(lo[0]) - 2, x1 = (int)std::ceil(hi[0]) + 2;
    const int y0 = (int)std::floor(lo[1]) - 2, y1 = (int)std::ceil(hi[1]) + 2;
    if (x0 < 0 || y0 < 0 || x1 > W || y1 > H) return false;
    f.x0 = x0;
    f.y0 = y0;
    f.w = x1 - x0;
    f.h = y1 - y0;
    if ((size_t)f.w * (size_t)f.h > RIM_MAX_PIXELS) return false;
    /* the silhouettes: the prediction's (under a rolling shutter its rolling_silhouette, the region
     * each row sees at its own time, which the renderer opens row by row: common/shutter.h) */
    const size_t ni = (size_t)T;
    f.u.resize(ni);
    f.v.resize(ni);
    f.q.resize(3 * ni);
    for (int t = 0; t < T; t++) {
        const int s = ks[(size_t)t];
        const double dx = p.m[s][0] - f.cp[0], dy = p.m[s][1] - f.cp[1];
        f.u[(size_t)t] = dx * f.ax[0] + dy * f.ax[1];
        f.v[(size_t)t] = dx * f.nx[0] + dy * f.nx[1];
        for (int c = 0; c < 3; c++) f.q[3 * (size_t)t + (size_t)c] = p.q[s][c];
    }
    return true;
}

} // namespace

rim_out rim_fit(const cv::Mat &alpha, const streak_prediction &p, const double axis[2], int N)
{
    rim_out out;
    rim_frame f;
    if (!frame_make(p, axis, N, alpha.cols, alpha.rows, f)) return out;
    const int x0 = f.x0, y0 = f.y0;
    const size_t np = (size_t)f.w * (size_t)f.h;
    std::vector<double> data(np);
    for (int j = 0; j < f.h; j++) {
        const float *row = alpha.ptr<float>(y0 + j);
        for (int i = 0; i < f.w; i++) data[(size_t)j * (size_t)f.w + (size_t)i] = row[x0 + i];
    }
    const double s_pred = f.lp * f.lp;
    std::vector<double> m0, m1, tmp, jac[3];
    /* the weights from the variance at (b, n, s) */
    auto weights = [&](double b, double nn, double s, std::vector<double> &w, int *ninf) {
        std::vector<double> a;
        model_k(f, b, nn, std::sqrt(std::max(s, 0.0)) / f.lp, a);
        const std::vector<double> v = pixel_var(f, b, nn, std::sqrt(std::max(s, 0.0)) / f.lp, N, a);
        w.assign(np, 0.0);
        /* a pixel whose coverage cannot vary is still fitted, at the variance of a quarter of one
         * sample's share */
        const double vmin = 0.25 / ((double)N * N);
        *ninf = 0;
        for (size_t q = 0; q < np; q++) {
            w[q] = 1.0 / std::max(v[q], vmin);
            if (v[q] > vmin) (*ninf)++;
        }
    };
    /* the Jacobian at (b, n, s) by forward differences */
    auto jacobian = [&](double b, double nn, double s, const std::vector<double> &base) {
        const double hb = 1e-3, hs = std::max(1e-4, 1e-3 * s_pred);
        model_s(f, b + hb, nn, s, m1, tmp);
        jac[0].resize(np);
        for (size_t q = 0; q < np; q++) jac[0][q] = (m1[q] - base[q]) / hb;
        model_s(f, b, nn + hb, s, m1, tmp);
        jac[1].resize(np);
        for (size_t q = 0; q < np; q++) jac[1][q] = (m1[q] - base[q]) / hb;
        /* in s: a forward step, or backward where s + hs would cross to s >= 0 from below the
         * continued part (both sides are smooth; the continuation is linear) */
        model_s(f, b, nn, s + hs, m1, tmp);
        jac[2].resize(np);
        for (size_t q = 0; q < np; q++) jac[2][q] = (m1[q] - base[q]) / hs;
    };
    auto normal = [&](const std::vector<double> &w) {
        cv::Matx33d M = cv::Matx33d::zeros();
        for (size_t i = 0; i < np; i++) {
            const cv::Vec3d g(jac[0][i], jac[1][i], jac[2][i]);
            M += w[i] * (g * g.t());
        }
        return M;
    };
    /* (J^T W J)^-1 times the scale, row-major into out (false where singular) */
    auto covariance = [&](const std::vector<double> &w, double c, double out9[9]) {
        cv::Matx33d inv;
        if (cv::invert(normal(w), inv, cv::DECOMP_CHOLESKY) == 0) return false;
        for (int q = 0; q < 9; q++) out9[q] = c * inv.val[q];
        return true;
    };
    double par[3] = {0.0, 0.0, s_pred};
    std::vector<double> w;
    int ninf = 0;
    double chi2 = 0.0;
    bool ok = false;
    for (int stage = 0; stage < 2; stage++) {
        weights(par[0], par[1], par[2], w, &ninf);
        ok = false;
        for (int it = 0; it < 30; it++) {
            model_s(f, par[0], par[1], par[2], m0, tmp);
            jacobian(par[0], par[1], par[2], m0);
            cv::Vec3d r(0.0, 0.0, 0.0), dx;
            for (size_t i = 0; i < np; i++) {
                const double e = w[i] * (data[i] - m0[i]);
                r += e * cv::Vec3d(jac[0][i], jac[1][i], jac[2][i]);
            }
            if (!cv::solve(normal(w), r, dx, cv::DECOMP_CHOLESKY)) break;
            /* a step no longer than 1 px in the shift and the ball's diameter squared in s */
            const double step = std::max({1.0, std::fabs(dx[0]), std::fabs(dx[1]),
                                        std::fabs(dx[2]) / std::max(p.diameter * p.diameter, 1.0)});
            for (int q = 0; q < 3; q++) par[q] += dx[q] / step;
            if (!std::isfinite(par[0] + par[1] + par[2])) break;
            if (step == 1.0 && std::fabs(dx[0]) < 1e-6 && std::fabs(dx[1]) < 1e-6 &&
                std::fabs(dx[2]) < 1e-6 * std::max(s_pred, 0.01)) {
                ok = true;
                break;
            }
        }
        if (!ok) return out;
    }
    /* the fit's covariance (weights from the first fit) on the scale c (below) */
    model_s(f, par[0], par[1], par[2], m0, tmp);
    chi2 = 0.0;
    for (size_t i = 0; i < np; i++) chi2 += w[i] * (data[i] - m0[i]) * (data[i] - m0[i]);
    const int dof = ninf - 3;
    if (dof < 3) return out;
    /* the model's scale, 1, unless the residuals reject it: chi^2 per degree of freedom beyond its
     * 3-sigma range under the model, 1 + 3 sqrt(2 / nu) (the image varies more than the sampler
     * makes it: another sampler, a filter, a model that misses something), where it is the
     * residuals'. Not max(1, c_hat): at 16 spp on balls 3-6 px across a pixel's coverage is a few
     * samples' worth and its weighted square is heavy-tailed (c_hat's 90th percentile 1.5-2.0 at
     * nu = 25-60, against chi^2's 1.3), so that max inflated 60 % of the sigmas by chance, to an RMS
     * z of 0.72-0.77 on L^2 where the model's own is 0.80-0.84; the rejected fits (1-4 % of them)
     * do carry larger errors (docs/streak.md) */
    const double c_hat = chi2 / dof;
    const double c = c_hat > 1.0 + 3.0 * std::sqrt(2.0 / dof) ? c_hat : 1.0;
    jacobian(par[0], par[1], par[2], m0);
    if (!covariance(w, c, out.cov)) return out;
    /* at the prediction */
    model_s(f, 0.0, 0.0, s_pred, m0, tmp);
    jacobian(0.0, 0.0, s_pred, m0);
    if (!covariance(w, c, out.cov_pred)) return out;
    out.b = par[0];
    out.n = par[1];
    out.s = par[2];
    out.c_hat = c_hat;
    out.c = c;
    out.informative = ninf;
    out.cp[0] = f.cp[0];
    out.cp[1] = f.cp[1];
    out.ok = std::isfinite(out.cov[8]) && out.cov[8] > 0.0 && out.cov_pred[8] > 0.0;
    return out;
}

double rim_ellipse_pixel_area(const double m[2], const double q[3], double x, double y)
{
    ell e;
    return ell_make(m[0], m[1], q, e) ? ell_pixel_area(e, x, y) : 0.0;
}

rim_pixels rim_predicted_pixels(const streak_prediction &p, const double ax[2], int N, int W, int H)
{
    rim_pixels out;
    rim_frame f;
    if (!frame_make(p, ax, N, W, H, f)) return out;
    model_k(f, 0.0, 0.0, 1.0, out.a);
    out.var = pixel_var(f, 0.0, 0.0, 1.0, N, out.a);
    out.x0 = f.x0;
    out.y0 = f.y0;
    out.w = f.w;
    out.h = f.h;
    out.ok = true;
    return out;
}

} // namespace streak_internal
