/* test_streak_shear.c — the shear check's uncertainty (streak_camera.cpp; issue 19, item 1: no false
 * fails on correct renders). The shear is the slope of the coverage's per-row centroid against the
 * row; it fails a ball like a method (tolerance + 3 sigma) and so needs a true sigma. The frames
 * are make verifier-scan's: the break (scenes/break-broadcast.yaml, the trajectory of breakshot-sim
 * scenes/break.yaml) rendered with breakshot-render's coverage; the trajectory is right, so every
 * fail is false. */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "streak.h"
#include "test_break_util.h"
#include "testutil.h"

/* The scan's frame 761 of 320x180 at 4 spp (cell 2): overhead, 180 deg at 30 fps from 0.15 s, a
 * box global shutter, render seed 762. Ball 5's 10.1 px diagonal streak (about 6 px across) read
 * "off by 1.03 +- 0.08 px (shear)", a false fail of the whole scan: the sigma was the residuals'
 * sandwich over the ball's 9 rows, a handful of degrees of freedom, small by chance. The error's
 * true spread, independently: the same frame rendered with 249 other seeds (1000-1248), ball 5's
 * shear error (the slope difference times half the diameter) has an RMS of 0.315 px (the slope
 * difference: mean -0.005, sd 0.098 px per px); the sandwich stated a median of 0.26 px and under
 * 0.1 px in 7 % of them (21 of the 249 beyond 3 sigma). Asserted: no ball fails; ball 5's stated shear sigma lies within a factor
 * 1.6 of that spread (the model's, from the pixels' variances, cannot be small by chance). */
Test(streak_shear, a_diagonal_streak_at_4_spp_states_its_spread, .timeout = 300)
{
    char *dir = tu_tempdir();
    char traj_path[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    char *sc = tu_break_scene(dir, traj_path, "  preset: overhead\n", 320, 180, NULL, &s);
    image_io_image img;
    const double open = 0.15, shutter = 180.0 / 360.0 / 30.0;
    tu_break_render(dir, sc, traj_path, open, shutter, 4, 762, &img);
    streak_report *r = tu_break_analyse(&s, &img, open, shutter);
    for (int i = 0; i < r->pub.nballs; i++)
        cr_expect_neq(r->pub.balls[i].verdict, BS_VERDICT_FAIL, "ball %d: %s", r->pub.balls[i].ball, r->pub.balls[i].reason);
    const bs_streak_ball *b = tu_streak_ball(r, 5);
    const streak_ball_shear *sh = &r->shear[b - r->pub.balls];
    cr_assert(sh->fit.applicable, "ball 5: no shear check (%s)", b->reason);
    const double spread = 0.315; /* px, over 249 other seeds */
    cr_expect(sh->fit.uncertainty_px > spread / 1.6 && sh->fit.uncertainty_px < spread * 1.6,
              "ball 5: shear sigma %.3f px against a spread of %.3f px (error %.3f px)", sh->fit.uncertainty_px, spread,
              sh->fit.error_px);
    free(r);
    image_io_free(&img);
    scene_free(&s);
    free(sc);
    free(dir);
}

/* The predicted slope: per row the instants' midpoints weighted by their chords' area over the
 * row's height, not by the chord at the row's centre, which misses an instant whose ellipse only
 * grazes the row (the streak's ends). The same frame at 1024 spp (render seed 1): the diagonal
 * streaks of balls 5 and 12 (mirror images, slopes +-0.84 px per px) read a measured slope
 * smaller in magnitude than the predicted one by 0.017 and 0.013 px per px with the chord at the
 * centre (0.055 and 0.040 px at the ball's edge, 3-8 times their sigma), by 0.003 and -0.002 with
 * the chord's area; the noise of their mean is 0.0034 px per px (the stated sigmas, 0.018 and
 * 0.012 px at the edge, over half the diameter, 3.1 px). Asserted: that mean within 0.0075 px per px
 * of 0. Not under the sanitizers (a 1024-spp render). */
Test(streak_shear, the_predicted_slope_weighs_each_row_by_its_area, .timeout = 300)
{
    if (getenv("BREAKSHOT_ASAN")) cr_skip_test("a 1024 spp render: the optimised build only");
    char *dir = tu_tempdir();
    char traj_path[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    char *sc = tu_break_scene(dir, traj_path, "  preset: overhead\n", 320, 180, NULL, &s);
    image_io_image img;
    const double open = 0.15, shutter = 180.0 / 360.0 / 30.0;
    tu_break_render(dir, sc, traj_path, open, shutter, 1024, 1, &img);
    streak_report *r = tu_break_analyse(&s, &img, open, shutter);
    double toward = 0.0;
    const int diag[2] = {5, 12};
    for (int q = 0; q < 2; q++) {
        const bs_streak_ball *b = tu_streak_ball(r, diag[q]);
        const streak_ball_shear *sh = &r->shear[b - r->pub.balls];
        cr_assert(sh->fit.applicable, "ball %d: no shear check (%s)", b->ball, b->reason);
        cr_assert_gt(fabs(sh->expected), 0.8, "ball %d: the diagonal streak (slope %.3f)", b->ball, sh->expected);
        toward += 0.5 * (fabs(sh->expected) - fabs(sh->measured));
        cr_expect_neq(b->verdict, BS_VERDICT_FAIL, "ball %d: %s", b->ball, b->reason);
    }
    cr_expect_lt(fabs(toward), 0.0075, "measured slopes smaller than predicted by %.4f px per px on average", toward);
    free(r);
    image_io_free(&img);
    scene_free(&s);
    free(sc);
    free(dir);
}

/* mass_mismatch is the coverage's sum off the predicted area by more than its noise. The scan's
 * frame 335 of 160x90 at 4 spp (cell 1): broadcast, 180 deg at 30 fps from 0.5 s, a trapezoid
 * shutter curve (ramps of a fifth of the exposure), a 1/60 s rolling shutter read top to bottom,
 * render seed 336. Its balls are 2.4-2.8 px across (4.4-6.2 px^2): over 90 other render seeds
 * (1000-1089) each ball's coverage sum spreads 0.36-0.56 px^2 (sd), 7-10 % of it, so the fixed 3 %
 * flagged 10 of the frame's 16 balls (the cue ball: 4.75 of 5.03 px^2, 0.6 of its spread).
 * Asserted: no unoccluded ball whose sum is within 3 x 0.36 px^2 of its predicted area is
 * flagged, among them the cue ball at more than 3 % (a sum short of a synthetic streak's by a
 * gap or by 10 %, well beyond its noise, is still flagged: streak_flags/fragmented_and_mass_mismatch). */
Test(streak_shear, mass_mismatch_is_beyond_the_sums_noise, .timeout = 300)
{
    char *dir = tu_tempdir();
    char traj_path[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    char *sc = tu_break_scene(dir, traj_path, NULL, 160, 90,
                              "  spp: 4\n  shutter_curve: {open: 0.0033333333333333335, close: 0.0033333333333333335}\n"
                              "  rolling_shutter: {readout: 0.016666666666666666, direction: top_to_bottom}\n",
                              &s);
    image_io_image img;
    const double open = 0.5, shutter = 180.0 / 360.0 / 30.0;
    tu_break_render(dir, sc, traj_path, open, shutter, 4, 336, &img);
    streak_report *r = tu_break_analyse(&s, &img, open, shutter);
    const bs_streak_ball *cue = tu_streak_ball(r, 0);
    cr_assert_gt(fabs(cue->measured.area_px2 - cue->expected.area_px2), 0.03 * cue->expected.area_px2,
                 "the case: %.2f of %.2f px^2", cue->measured.area_px2, cue->expected.area_px2);
    int nquiet = 0;
    for (int i = 0; i < r->pub.nballs; i++) {
        const bs_streak_ball *b = &r->pub.balls[i];
        const double dm = fabs(b->measured.area_px2 - b->expected.area_px2);
        if (b->flags & BS_FLAG_OCCLUDED || !(dm < 3.0 * 0.36)) continue;
        nquiet++;
        cr_expect(!(b->flags & BS_FLAG_MASS_MISMATCH), "ball %d: %.2f of %.2f px^2 flagged mass_mismatch", b->ball,
                  b->measured.area_px2, b->expected.area_px2);
    }
    cr_expect_geq(nquiet, 10, "%d unoccluded balls within their noise", nquiet);
    free(r);
    image_io_free(&img);
    scene_free(&s);
    free(sc);
    free(dir);
}
