/* test_streak_colvar.cpp — the coverage fit's column variances are the renderer's sampling
 * variance (streak_profile.cpp, column_sampling_var: the stratified sampler's n x n jittered
 * cells with their time strata permuted, Var a = N^-3 sum F (1 - F) + sum d^2 / (N^2 (N - 1))).
 *
 * The expected value is measured, not computed: one frame of the break rendered with many seeds
 * (independent renders of the same frame), and each fitted column's sum varies from seed to seed
 * by the sampler alone. Over all the frame's fitted columns, sum_i var_seeds(sum_i) / sum_i g_i
 * (g_i the model's variance of column i, the fit's colvar / c_shape) must be 1 within the ratio's
 * own noise: its seeds-1 degrees of freedom per column, over ~100 columns of ~12 balls, give a
 * relative standard error of about 4 % at 24 seeds; the band is [0.85, 1.15], from both sides (a
 * model too large makes sigma conservative, one too small fails correct frames). Measured
 * (2026-12-24): 0.97 at 4 spp (48 seeds) and 1.03 at 16 spp (32 seeds); per ball 0.78-1.07 at 4 spp.
 * The single scale of before (g_i = sum of a (1 - a) over the column) is not a variance at all:
 * its ratio is 0.16 at 4 spp and 0.023 at 16 spp (c = 1.26 and 1.49 N^-1.5), and per ball it varied
 * 3-fold at 16 spp. */
#include <criterion/criterion.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <vector>

#include "streak.h"
#include "streak_measure.h"

extern "C" {
#include "test_break_util.h"
#include "testutil.h"
}

using streak_internal::fit_out;

namespace {

struct column_acc {
    double s = 0, s2 = 0, g = 0;
    int n = 0;
};

/* sum over the frame's fitted columns of var_seeds(sum) and of the mean model variance */
double variance_ratio(int spp, int nseeds, double open, double angle)
{
    char *dir = tu_tempdir();
    char traj_path[512], err[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    char *sc = tu_break_scene(dir, traj_path, NULL, 160, 90, NULL, &s);
    const double shutter = angle / 360.0 / 30.0;
    streak_options o = streak_default_options();
    o.open = open;
    o.shutter = shutter;
    std::vector<streak_prediction *> pred((size_t)s.nballs);
    for (int b = 0; b < s.nballs; b++) {
        pred[(size_t)b] = static_cast<streak_prediction *>(std::malloc(sizeof(streak_prediction)));
        cr_assert_eq(streak_predict(&s, b, &o, pred[(size_t)b], err, sizeof err), 0, "%s", err);
    }
    std::map<std::pair<int, int>, column_acc> acc;
    for (int seed = 1; seed <= nseeds; seed++) {
        image_io_image img;
        tu_break_render(dir, sc, traj_path, open, shutter, spp, seed, &img);
        for (int b = 0; b < s.nballs; b++) {
            const streak_prediction &p = *pred[(size_t)b];
            if (p.moving_fraction <= 0.0 || p.partial || p.nbelow > 0 || !(p.geom.length_px > 0.0)) continue;
            char name[32];
            std::snprintf(name, sizeof name, "cov.%d", s.balls[b].number);
            const image_io_channel *ch = image_io_channel_named(&img, name);
            if (!ch) continue;
            cv::Mat alpha = streak_internal::coverage_copy(ch, img.width, img.height);
            const double dx = p.geom.end_px[0] - p.geom.start_px[0], dy = p.geom.end_px[1] - p.geom.start_px[1];
            const double len = std::hypot(dx, dy), ax[2] = {dx / len, dy / len};
            const fit_out f = streak_internal::marginal_fit(alpha, p, ax, p.geom.centroid_px, 0.0, 0.0, spp, 0.0);
            if (!f.ok || !(f.c_shape > 0.0)) continue;
            for (int i = f.i0; i <= f.i1; i++) {
                column_acc &a = acc[{b, i}];
                const size_t q = (size_t)(i - f.i0);
                a.s += f.data[q];
                a.s2 += f.data[q] * f.data[q];
                a.g += f.colvar[q] / f.c_shape;
                a.n++;
            }
        }
        image_io_free(&img);
    }
    double sv = 0.0, sg = 0.0;
    int ncol = 0;
    for (const auto &kv : acc) {
        const column_acc &a = kv.second;
        if (a.n < nseeds) continue; /* a column every seed fitted */
        const double m = a.s / a.n;
        sv += (a.s2 - a.n * m * m) / (a.n - 1);
        sg += a.g / a.n;
        ncol++;
    }
    cr_log_info("%d spp, %d seeds: %d columns, sum of the seeds' variances %.4g, of the model's %.4g: ratio %.3f", spp,
                nseeds, ncol, sv, sg, sv / sg);
    cr_assert_geq(ncol, 60, "too few fitted columns (%d)", ncol);
    for (streak_prediction *p : pred) std::free(p);
    scene_free(&s);
    std::free(sc);
    std::free(dir);
    return sv / sg;
}

} // namespace

TestSuite(streak_colvar, .timeout = 300);

/* the break at 160x90, the broadcast preset, 180 deg at 30 fps from 0.5 s: balls 3 px across
 * running 0.2-2 px */
Test(streak_colvar, column_variance_is_the_samplers_at_4_spp)
{
    const double r = variance_ratio(4, 24, 0.5, 180.0);
    cr_expect(r >= 0.85 && r <= 1.15, "4 spp: the seeds' column variance / the model's = %.3f", r);
}

Test(streak_colvar, column_variance_is_the_samplers_at_16_spp)
{
    const double r = variance_ratio(16, 24, 0.5, 180.0);
    cr_expect(r >= 0.85 && r <= 1.15, "16 spp: the seeds' column variance / the model's = %.3f", r);
}
