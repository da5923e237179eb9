/* test_streak_rim.cpp — the 2-D fit of a streak shorter than the ball (streak/streak_rim.cpp): its
 * model of each pixel's coverage (the exact area of the silhouette in the pixel, over the
 * exposure's instants), its model of each pixel's sampling variance under the stratified sampler,
 * and the verdicts it gives.
 *
 * The expected values are independent of the code under test: the area against the ellipse's
 * closed form pi sqrt(det Q) and a fine point count; the coverage and its variance against the
 * mean and the spread of the same frame rendered with many seeds (the renderer's sampler alone
 * makes them differ); the verdicts against the scene's own trajectory (a correct render) and a
 * shutter twice the true one (a wrong check). */
#include <criterion/criterion.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <vector>

#include "streak.h"
#include "streak_measure.h"

extern "C" {
#include "test_break_util.h"
#include "testutil.h"
}

using streak_internal::rim_ellipse_pixel_area;
using streak_internal::rim_pixels;
using streak_internal::rim_predicted_pixels;

/* The area of an ellipse in a pixel: summed over every pixel it touches, the ellipse's area
 * pi sqrt(det Q) (to rounding); pixel by pixel, a 600 x 600 point count of the pixel (its own error
 * about 1 / 600 of the rim's length in the pixel). Ellipses of 0.3-12 px semi-axes at any
 * orientation, centred anywhere in their pixel. */
Test(streak_rim, an_ellipses_area_in_a_pixel_is_exact)
{
    unsigned seed = 12345u;
    auto uni = [&seed]() {
        seed = seed * 1103515245u + 12345u;
        return (double)((seed >> 8) & 0xffffff) / 16777216.0;
    };
    for (int c = 0; c < 40; c++) {
        const double a = 0.3 + 11.7 * uni(), b = 0.3 + 11.7 * uni(), th = 3.14159265358979 * uni();
        const double cs = std::cos(th), sn = std::sin(th);
        const double q[3] = {a * a * cs * cs + b * b * sn * sn, (a * a - b * b) * cs * sn, a * a * sn * sn + b * b * cs * cs};
        const double m[2] = {20.0 + uni(), 30.0 + uni()};
        double sum = 0.0;
        for (int y = 14; y < 46; y++)
            for (int x = 4; x < 36; x++) sum += rim_ellipse_pixel_area(m, q, x, y);
        const double area = 3.14159265358979323846 * std::sqrt(q[0] * q[2] - q[1] * q[1]);
        cr_expect(std::fabs(sum - area) <= 1e-9 * area, "ellipse %d (%.2f x %.2f px at %.2f rad): the pixels' areas sum to %.12g, "
                  "pi sqrt(det Q) = %.12g", c, a, b, th, sum, area);
        /* one rim pixel against a point count */
        const int px = (int)std::floor(m[0] + std::sqrt(q[0]) - 0.5), py = (int)std::floor(m[1]);
        const double det = q[0] * q[2] - q[1] * q[1];
        const int G = 600;
        long in = 0;
        for (int j = 0; j < G; j++)
            for (int i = 0; i < G; i++) {
                const double dx = px + (i + 0.5) / G - m[0], dy = py + (j + 0.5) / G - m[1];
                if ((q[2] * dx * dx - 2.0 * q[1] * dx * dy + q[0] * dy * dy) / det <= 1.0) in++;
            }
        const double count = (double)in / ((double)G * G), exact = rim_ellipse_pixel_area(m, q, px, py);
        cr_expect(std::fabs(exact - count) <= 3.0 / G, "ellipse %d, pixel (%d, %d): area %.6f, point count %.6f", c, px, py,
                  exact, count);
    }
}

namespace {

/* The break at 160x90 (each ball about 3 px across) from `open` over `angle` degrees at 30 fps,
 * rendered with nseeds seeds at spp (a rolling shutter read top to bottom where `roll`): over the
 * pixels of every ball the 2-D fit applies to, the seeds' variance of each pixel's coverage summed
 * against the model's, and the seeds' mean against the model's coverage (chi^2 per pixel at the
 * model's variance over nseeds). */
struct pixel_check {
    double var_ratio = 0.0, chi2_per_pixel = 0.0;
    int balls = 0, pixels = 0, still_off = 0, still = 0;
};

pixel_check check_pixels(int spp, int nseeds, double open, double angle, bool roll)
{
    char *dir = tu_tempdir();
    char traj_path[512], err[512], lines[256];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    std::snprintf(lines, sizeof lines, "  spp: %d\n%s", spp,
                  roll ? "  rolling_shutter: {readout: 0.016666666666666666, direction: top_to_bottom}\n" : "");
    char *sc = tu_break_scene(dir, traj_path, NULL, 160, 90, lines, &s);
    const double shutter = angle / 360.0 / 30.0;
    streak_options o = streak_default_options();
    o.open = open;
    o.shutter = shutter;
    o.rolling = s.camera.rolling;
    std::vector<rim_pixels> model((size_t)s.nballs);
    std::vector<streak_prediction *> pred((size_t)s.nballs);
    for (int b = 0; b < s.nballs; b++) {
        streak_prediction *p = pred[(size_t)b] = static_cast<streak_prediction *>(std::malloc(sizeof(streak_prediction)));
        cr_assert_eq(streak_predict(&s, b, &o, p, err, sizeof err), 0, "%s", err);
        const double dx = p->geom.end_px[0] - p->geom.start_px[0], dy = p->geom.end_px[1] - p->geom.start_px[1];
        const double len = std::hypot(dx, dy);
        if (len > 0.0) {
            const double ax[2] = {dx / len, dy / len};
            model[(size_t)b] = rim_predicted_pixels(*p, ax, spp, 160, 90);
        }
    }
    /* a ball whose silhouette another's overlaps at some instant is occluded in part (the coverage
     * is of the first ball a ray meets): the analyser flags it and measures nothing of it, and so
     * the test leaves it out (the discs of the silhouettes' larger semi-axes, every 8th instant) */
    for (int b = 0; b < s.nballs; b++)
        for (int other = 0; other < s.nballs && model[(size_t)b].ok; other++) {
            if (other == b) continue;
            const streak_prediction &p = *pred[(size_t)b], &q = *pred[(size_t)other];
            for (int k = 0; k < p.nsamples; k += 8) {
                const double rp = std::sqrt(std::max(p.q[k][0], p.q[k][2])), rq = std::sqrt(std::max(q.q[k][0], q.q[k][2]));
                if (std::hypot(p.m[k][0] - q.m[k][0], p.m[k][1] - q.m[k][1]) < 1.05 * (rp + rq)) {
                    model[(size_t)b].ok = false;
                    break;
                }
            }
        }
    for (streak_prediction *p : pred) std::free(p);
    std::vector<std::vector<double>> sum((size_t)s.nballs), sum2((size_t)s.nballs);
    for (int b = 0; b < s.nballs; b++) {
        sum[(size_t)b].assign(model[(size_t)b].a.size(), 0.0);
        sum2[(size_t)b].assign(model[(size_t)b].a.size(), 0.0);
    }
    for (int seed = 1; seed <= nseeds; seed++) {
        image_io_image img;
        tu_break_render(dir, sc, traj_path, open, shutter, spp, seed, &img);
        for (int b = 0; b < s.nballs; b++) {
            const rim_pixels &m = model[(size_t)b];
            if (!m.ok) continue;
            char name[32];
            std::snprintf(name, sizeof name, "cov.%d", s.balls[b].number);
            const image_io_channel *ch = image_io_channel_named(&img, name);
            cr_assert(ch, "the render has %s", name);
            const size_t st = ch->stride > 1 ? ch->stride : 1;
            for (int j = 0; j < m.h; j++)
                for (int i = 0; i < m.w; i++) {
                    const double v = ch->data[((size_t)(m.y0 + j) * 160u + (size_t)(m.x0 + i)) * st];
                    const size_t q = (size_t)j * (size_t)m.w + (size_t)i;
                    sum[(size_t)b][q] += v;
                    sum2[(size_t)b][q] += v * v;
                }
        }
        image_io_free(&img);
    }
    pixel_check out;
    double vs = 0.0, vm = 0.0, chi2 = 0.0;
    for (int b = 0; b < s.nballs; b++) {
        const rim_pixels &m = model[(size_t)b];
        if (!m.ok) continue;
        out.balls++;
        for (size_t q = 0; q < m.a.size(); q++) {
            const double mean = sum[(size_t)b][q] / nseeds;
            const double var = (sum2[(size_t)b][q] - nseeds * mean * mean) / (nseeds - 1);
            if (m.var[q] > 0.0) {
                vs += var;
                vm += m.var[q];
                chi2 += (mean - m.a[q]) * (mean - m.a[q]) / (m.var[q] / nseeds);
                out.pixels++;
            } else {
                /* a pixel the model holds wholly covered or empty all exposure */
                out.still++;
                if (std::fabs(mean - m.a[q]) > 0.5 / spp) out.still_off++;
            }
        }
    }
    out.var_ratio = vm > 0.0 ? vs / vm : NAN;
    out.chi2_per_pixel = out.pixels ? chi2 / out.pixels : NAN;
    cr_log_info("%d spp, %d seeds, open %.2f s, %.0f deg%s: %d balls, %d pixels: seeds' variance / model's %.3f, "
                "chi^2 of the mean per pixel %.3f; %d of %d still pixels off", spp, nseeds, open, angle,
                roll ? ", rolling" : "", out.balls, out.pixels, out.var_ratio, out.chi2_per_pixel, out.still_off, out.still);
    scene_free(&s);
    free(sc);
    free(dir);
    return out;
}

void expect_pixels(const pixel_check &c, const char *what)
{
    cr_assert_geq(c.balls, 3, "%s: the 2-D fit applies to %d balls", what, c.balls);
    cr_assert_geq(c.pixels, 100, "%s: %d pixels whose coverage varies", what, c.pixels);
    /* the ratio's own noise: each pixel's variance over nseeds - 1 degrees of freedom, over a few
     * hundred pixels, a relative standard error of 2-3 % */
    cr_expect(c.var_ratio >= 0.9 && c.var_ratio <= 1.1, "%s: the seeds' variance is %.3f of the model's", what, c.var_ratio);
    cr_expect(c.chi2_per_pixel >= 0.75 && c.chi2_per_pixel <= 1.3, "%s: the seeds' mean off the model's coverage by "
              "chi^2 %.3f per pixel", what, c.chi2_per_pixel);
    cr_expect_leq(c.still_off, c.still / 100, "%s: %d of %d pixels the model holds still are not", what, c.still_off, c.still);
}

} // namespace

/* The pixels' coverage and variance at 144 spp, a global shutter and a rolling one. Measured
 * (2026-12-25): variance ratio 0.919 (10 balls, 134 pixels; 1.003 on 13 balls from 1.0 s) and
 * 1.005 (rolling, 10 balls), the mean's chi^2 per pixel 1.08 and 1.13. The large-N limit column_sampling_var had taken (the
 * coverage's variance at points, not over the sampler's cells) is 1.2-1.3 times the seeds'
 * variance, a ratio of 0.77-0.84 (a synthetic 9 px ball at 144 spp; docs/streak.md). */
Test(streak_rim, the_pixels_coverage_and_variance_are_the_samplers_at_144_spp, .timeout = 600)
{
    expect_pixels(check_pixels(144, 32, 0.5, 180.0, false), "144 spp, global shutter");
    expect_pixels(check_pixels(144, 32, 0.8, 360.0, true), "144 spp, rolling shutter");
}

/* At 16 spp (a pixel's coverage a few samples' worth). Measured (2026-12-25): variance ratio
 * 1.012, the mean's chi^2 per pixel 0.94 (10 balls, 134 pixels). */
Test(streak_rim, the_pixels_coverage_and_variance_are_the_samplers_at_16_spp, .timeout = 600)
{
    expect_pixels(check_pixels(16, 48, 0.5, 180.0, false), "16 spp, global shutter");
}

namespace {

/* A frame of make verifier-scan's 450x300, 144 spp cell: `camera` (a preset line or an explicit
 * camera), `angle` degrees at 30 fps from `open`, the rolling shutter lines (empty: none), render
 * seed `seed`, analysed with `shutter_scale` times the true shutter (1: the right inputs). */
struct frame {
    char *dir = nullptr, *sc = nullptr;
    char traj[512] = {0};
    scene s;
    image_io_image img;
    double open = 0, shutter = 0;
};

void frame_open(frame &f, const char *camera, double angle, double open, const char *roll, int seed)
{
    f.dir = tu_tempdir();
    tu_break_traj(f.dir, f.traj, sizeof f.traj);
    char lines[256];
    std::snprintf(lines, sizeof lines, "  spp: 144\n%s", roll);
    f.sc = tu_break_scene(f.dir, f.traj, camera, 450, 300, lines, &f.s);
    f.open = open;
    f.shutter = angle / 360.0 / 30.0;
    tu_break_render(f.dir, f.sc, f.traj, f.open, f.shutter, 144, seed, &f.img);
}

void frame_close(frame &f)
{
    image_io_free(&f.img);
    scene_free(&f.s);
    free(f.sc);
    free(f.dir);
}

void expect_no_fail(const streak_report *r, const char *what)
{
    for (int i = 0; i < r->pub.nballs; i++)
        cr_expect_neq(r->pub.balls[i].verdict, BS_VERDICT_FAIL, "%s, ball %d: %s", what, r->pub.balls[i].ball,
                      r->pub.balls[i].reason);
}

} // namespace

/* The 2-D fit's precision, and its power: the scan's frame 0 of 450x300 at 144 spp (broadcast, 90
 * deg at 30 fps from 0.15 s, no rolling shutter, render seed 1). Ball 11 runs 0.70 px: the column
 * fit read it inconclusive (its length's interval [0.00, 1.22] px, the stated sigma 0.29 px), the
 * 2-D fit within 0.02 +- 0.07 px. Checked with twice the shutter (a wrong input: predicted 1.4 px,
 * the streak 0.7 px), it fails; the column fit's interval reached 1.22 px, past predicted -
 * tolerance, and could not fail it. Asserted: on the right inputs ball 11 passes by the profile
 * with a sigma under a third of the tolerance (the plain rule) and its true length (the
 * prediction) within 3 sigma, and no ball fails; on the wrong shutter ball 11 fails. */
Test(streak_rim, a_short_streak_is_measured_on_its_pixels, .timeout = 600)
{
    frame f;
    frame_open(f, NULL, 90.0, 0.15, "", 1);
    streak_report *r = tu_break_analyse(&f.s, &f.img, f.open, f.shutter);
    expect_no_fail(r, "frame 0, right inputs");
    const bs_streak_ball *b = tu_streak_ball(r, 11);
    cr_log_info("ball 11: %s (%.4f +- %.4f px)", b->reason, b->error_px, b->uncertainty_px);
    cr_assert(b->flags & BS_FLAG_SHORT, "ball 11 is shorter than the ball: %s", b->reason);
    cr_expect_eq(b->verdict, BS_VERDICT_PASS, "ball 11: %s", b->reason);
    cr_expect_str_eq(b->method, "profile", "ball 11: %s", b->reason);
    cr_expect_lt(3.0 * b->uncertainty_px, r->pub.tolerance_px, "ball 11: +-%.3f px", b->uncertainty_px);
    cr_expect_leq(b->error_px, 3.0 * b->uncertainty_px, "ball 11: off by %.4f +- %.4f px", b->error_px, b->uncertainty_px);
    streak_report *w = tu_break_analyse(&f.s, &f.img, f.open, 2.0 * f.shutter);
    const bs_streak_ball *bw = tu_streak_ball(w, 11);
    cr_log_info("ball 11, twice the shutter: %s", bw->reason);
    cr_expect_eq(bw->verdict, BS_VERDICT_FAIL, "ball 11 under twice the shutter: %s", bw->reason);
    free(w);
    free(r);
    frame_close(f);
}

/* A rolling shutter: the scan's frame 5 of 450x300 at 144 spp (the explicit camera close on the
 * rack, 180 deg at 30 fps from 0.4 s, a 1/60 s rolling shutter read bottom to top, render seed 6;
 * its balls some 30 px across, the scan's strongest shear). The 2-D fit takes the prediction's
 * silhouettes, the region each row sees at its own time (rolling_silhouette); a first version
 * that moved each row's centre by the velocity times its row's time offset on top of that shear
 * read balls 1, 7 and 8 (3.83, 0.76 and 0.69 px) 0.15-0.17 px short at sigma 0.02-0.04 (z 4-8,
 * chi^2 per degree of freedom 18, 4.4, 3.9); with them 0.007-0.016 px at sigma 0.010-0.014 (the
 * column fit: 0.003-0.077 px at sigma 0.035-0.096; each row's own exact silhouette at its row's
 * time, tried, moves the three by at most 0.007 px, under a sigma). Asserted: the three pass by
 * the profile within 3 sigma, each sigma under 0.03 px, and no ball fails. */
Test(streak_rim, a_rolling_shutters_silhouettes_are_sheared_once, .timeout = 600)
{
    frame f;
    frame_open(f, "  eye: [0.25, -0.62, 0.62]\n  look_at: [0.74, 0.03, 0]\n  fov: 13\n", 180.0, 0.4,
               "  rolling_shutter: {readout: 0.016666666666666666, direction: bottom_to_top}\n", 6);
    streak_report *r = tu_break_analyse(&f.s, &f.img, f.open, f.shutter);
    expect_no_fail(r, "frame 5");
    const int balls[3] = {1, 7, 8};
    for (int q = 0; q < 3; q++) {
        const bs_streak_ball *b = tu_streak_ball(r, balls[q]);
        cr_log_info("ball %d: %s (%.4f +- %.4f px)", b->ball, b->reason, b->error_px, b->uncertainty_px);
        cr_expect_eq(b->verdict, BS_VERDICT_PASS, "ball %d: %s", b->ball, b->reason);
        cr_expect_str_eq(b->method, "profile", "ball %d: %s", b->ball, b->reason);
        cr_expect_lt(b->uncertainty_px, 0.03, "ball %d: +-%.4f px", b->ball, b->uncertainty_px);
        cr_expect_leq(b->error_px, 3.0 * b->uncertainty_px, "ball %d: off by %.4f +- %.4f px", b->ball, b->error_px,
                      b->uncertainty_px);
    }
    free(r);
    frame_close(f);
}

/* The 2-D fit's scale: the sampler's variance (c = 1) unless the residuals reject it, chi^2 per
 * degree of freedom beyond 1 + 3 sqrt(2 / nu) (streak_rim.cpp). Fed a coverage that is the model's
 * own plus normal noise of the model's variance (a fixed generator; several draws, among them
 * those whose chi^2 per degree of freedom exceeds 1 by chance), the fit keeps c = 1; fed noise of
 * four times the variance, it takes the residuals' scale (c = c_hat: 2.5-6.2 over 12 draws of about
 * 30 pixels whose coverage varies).
 * Against c = max(1, c_hat), which the draws above 1 tell apart (at 16 spp on balls 3-6 px across
 * it inflated 60 % of the sigmas by chance: RMS z 0.72-0.77 on L^2), and against c = 1 always. The
 * ball: the break at 160x90 from 1.0 s over 360 deg, the first ball the 2-D fit applies to (its
 * coverage synthetic, no other ball in it). */
Test(streak_rim, the_fits_scale_is_the_samplers_unless_the_residuals_reject_it)
{
    char *dir = tu_tempdir();
    char traj_path[512], err[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    char *sc = tu_break_scene(dir, traj_path, NULL, 160, 90, "  spp: 144\n", &s);
    streak_options o = streak_default_options();
    o.open = 1.0;
    o.shutter = 1.0 / 30.0;
    streak_prediction *p = static_cast<streak_prediction *>(std::malloc(sizeof(streak_prediction)));
    rim_pixels m;
    double ax[2] = {1, 0};
    for (int b = 0; b < s.nballs && !m.ok; b++) {
        cr_assert_eq(streak_predict(&s, b, &o, p, err, sizeof err), 0, "%s", err);
        const double dx = p->geom.end_px[0] - p->geom.start_px[0], dy = p->geom.end_px[1] - p->geom.start_px[1];
        const double len = std::hypot(dx, dy);
        if (!(len > 0.0)) continue;
        ax[0] = dx / len;
        ax[1] = dy / len;
        m = rim_predicted_pixels(*p, ax, 144, 160, 90);
    }
    cr_assert(m.ok, "a ball the 2-D fit applies to");
    unsigned long long st = 88172645463325252ull;
    auto normal = [&st]() {
        auto u = [&st]() {
            st ^= st << 13;
            st ^= st >> 7;
            st ^= st << 17;
            return ((double)(st >> 11) + 0.5) / 9007199254740992.0;
        };
        const double a = u(), b = u();
        return std::sqrt(-2.0 * std::log(a)) * std::cos(6.283185307179586 * b);
    };
    int above = 0;
    for (int draw = 0; draw < 12; draw++) {
        for (double scale : {1.0, 4.0}) {
            cv::Mat alpha(90, 160, CV_32F, cv::Scalar(0.0f));
            for (int j = 0; j < m.h; j++)
                for (int i = 0; i < m.w; i++) {
                    const size_t q = (size_t)j * (size_t)m.w + (size_t)i;
                    alpha.at<float>(m.y0 + j, m.x0 + i) = (float)(m.a[q] + std::sqrt(scale * m.var[q]) * normal());
                }
            const streak_internal::rim_out r = streak_internal::rim_fit(alpha, *p, ax, 144);
            cr_assert(r.ok, "draw %d, noise x %.0f: the fit converges", draw, scale);
            if (scale == 1.0) {
                above += r.c_hat > 1.0;
                cr_expect_eq(r.c, 1.0, "draw %d, the model's noise: c %.3f (c_hat %.3f over %d pixels)", draw, r.c, r.c_hat,
                             r.informative);
            } else {
                cr_expect_eq(r.c, r.c_hat, "draw %d, 4 x the model's noise: c %.3f, c_hat %.3f", draw, r.c, r.c_hat);
                cr_expect(r.c_hat > 1.8 && r.c_hat < 8.0, "draw %d, 4 x the model's noise: c_hat %.3f", draw, r.c_hat);
            }
        }
    }
    cr_log_info("the model's noise: c_hat above 1 in %d of 12 draws", above);
    cr_assert_geq(above, 2, "the case: draws with c_hat above 1 by chance (%d)", above);
    std::free(p);
    scene_free(&s);
    free(sc);
    free(dir);
}
