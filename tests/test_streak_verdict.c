/* test_streak_verdict.c — the verdict by the 3-sigma intervals (issue 19, item 3: the conclusive
 * rate of sub-pixel streaks; streak_measure.cpp, interval_pass, and the profile's stretch bounded at
 * k = 0, marginal_fit). A length cannot be negative: a streak predicted shorter than the tolerance
 * passes when the upper end of its length's interval lies within predicted + tolerance and its ends'
 * worst places within the tolerance, though 3 sigma of the linearised length exceeds the tolerance.
 * The frames are make verifier-scan's: the break (scenes/break-broadcast.yaml, the trajectory of
 * breakshot-sim scenes/break.yaml) rendered with breakshot-render's coverage; the trajectory is
 * right, so every fail on the right inputs is false and a ball's true length is the one predicted
 * from the right inputs (the projection of the simulated path: geometry, not the verifier's
 * reading).
 *
 * Since the 2-D fit of a short streak (streak/streak_rim.cpp, 16-4096 spp) the frames at 144 spp
 * below measure those streaks on their pixels, 3-6 times more precisely, and they pass by the plain
 * rule; the tests of the column fit's rules (the interval pass, the held fit's square, the
 * interval's lower end) analyse them with the column fit alone (streak_options.columns_only),
 * which is what 1-9 spp and N not a square get. */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "streak.h"
#include "test_break_util.h"
#include "testutil.h"
#include "traj.h"

/* The scan's frame 6 of 450x300 at 144 spp: broadcast, 90 deg at 30 fps from 0.5 s, no rolling
 * shutter, render seed 7. */
static const double F_OPEN = 0.5, F_SHUTTER = 90.0 / 360.0 / 30.0;

/* Balls 1, 7 and 8 run 0.17, 0.03 and 0.03 px. Noise narrows their column profiles below the ball's
 * at rest, so the unbounded stretch asked for k <= 0 and the fit failed ("the profile fit failed
 * (too noisy)": inconclusive, 3 of the frame's 9 inconclusive moving balls). Held at k = 0 the
 * length reads 0, its interval is [0, sqrt(3 sigma_s)] with sigma_s the noise of L^2, and with the
 * predicted length under the tolerance that lies within predicted +- tolerance: pass, though
 * 3 sigma of the length (the old rule's 3 sigma <= tolerance) is 0.7-1.0 px. Since a held fit of a
 * streak shorter than the ball no longer states the length's sigma linearised at the prediction
 * (sigma_s / 2 Lp, without bound as Lp -> 0; streak_measure.cpp, 2026-12-25), ball 7 states
 * 0.095 px and ball 8 0.078 px (the RMS of the square's model, at least a third of the interval)
 * and they pass by the old rule as well. Asserted: the three pass with a zero length, their
 * predicted length (the truth) within 3 sigma; ball 1 with a stated 3 sigma over the tolerance,
 * by its interval, the truth within the interval's upper end; no ball fails (ball 10, 0.65 px,
 * also held at k = 0, stays inconclusive: its interval reaches below predicted - tolerance). */
Test(streak_verdict, a_sub_pixel_streak_passes_by_its_interval, .timeout = 300)
{
    char *dir = tu_tempdir();
    char traj_path[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    char *sc = tu_break_scene(dir, traj_path, NULL, 450, 300, "  spp: 144\n", &s);
    image_io_image img;
    tu_break_render(dir, sc, traj_path, F_OPEN, F_SHUTTER, 144, 7, &img);
    streak_report *r = tu_break_analyse_columns(&s, &img, F_OPEN, F_SHUTTER, 1);
    const double tol = r->pub.tolerance_px;
    for (int i = 0; i < r->pub.nballs; i++)
        cr_expect_neq(r->pub.balls[i].verdict, BS_VERDICT_FAIL, "ball %d: %s", r->pub.balls[i].ball, r->pub.balls[i].reason);
    const int held[3] = {1, 7, 8};
    for (int q = 0; q < 3; q++) {
        const bs_streak_ball *b = tu_streak_ball(r, held[q]);
        cr_assert(b->expected.length_px < tol, "ball %d: predicted %.3f px", b->ball, b->expected.length_px);
        cr_expect_eq(b->verdict, BS_VERDICT_PASS, "ball %d: %s", b->ball, b->reason);
        cr_expect_str_eq(b->method, "profile", "ball %d", b->ball);
        cr_expect_eq(b->profile.length_px, 0.0, "ball %d: held at k = 0, length %.3f", b->ball, b->profile.length_px);
        cr_expect_leq(b->expected.length_px, 3.0 * b->uncertainty_px, "ball %d: %s", b->ball, b->reason);
        if (held[q] != 1) continue;
        cr_expect_gt(3.0 * b->uncertainty_px, tol, "ball %d: the old rule could pass it (+-%.3f px)", b->ball,
                     b->uncertainty_px);
        double lo, hi, pred, ends;
        cr_assert_eq(sscanf(strstr(b->reason, "length in ") ? strstr(b->reason, "length in ") : "", "length in [%lf, %lf] px "
                            "(predicted %lf), ends within %lf", &lo, &hi, &pred, &ends), 4, "ball %d: %s", b->ball, b->reason);
        cr_expect(lo <= b->expected.length_px && b->expected.length_px <= hi, "ball %d: %.3f px outside [%.3f, %.3f]",
                  b->ball, b->expected.length_px, lo, hi);
        cr_expect_leq(hi, b->expected.length_px + tol, "ball %d", b->ball);
        cr_expect_leq(ends, tol, "ball %d", b->ball);
    }
    free(r);
    image_io_free(&img);
    scene_free(&s);
    free(sc);
    free(dir);
}

/* The same render checked with a quarter of the shutter (a wrong input): the streaks shorter than
 * the ball of 3.23, 2.44 and 1.21 px (balls 5, 12, 13 on the right inputs) are predicted 0.81, 0.61
 * and 0.31 px, the last under the tolerance, where the interval rule passes what the bound at zero
 * allows. Asserted: those three still fail, and every ball that passes by the interval rule ("at 3
 * sigma") has its true length (the right inputs' prediction) within the tolerance of the wrong
 * prediction — what its pass claims. */
Test(streak_verdict, a_wrong_shutter_on_a_short_streak_still_fails, .timeout = 300)
{
    char *dir = tu_tempdir();
    char traj_path[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    char *sc = tu_break_scene(dir, traj_path, NULL, 450, 300, "  spp: 144\n", &s);
    image_io_image img;
    tu_break_render(dir, sc, traj_path, F_OPEN, F_SHUTTER, 144, 7, &img);
    streak_report *right = tu_break_analyse(&s, &img, F_OPEN, F_SHUTTER);
    streak_report *r = tu_break_analyse(&s, &img, F_OPEN, 0.25 * F_SHUTTER);
    const double tol = r->pub.tolerance_px;
    const int longer[3] = {5, 12, 13};
    for (int q = 0; q < 3; q++) {
        const bs_streak_ball *b = tu_streak_ball(r, longer[q]), *t = tu_streak_ball(right, longer[q]);
        cr_assert_gt(t->expected.length_px - b->expected.length_px, 0.5, "ball %d: %.3f against %.3f px", b->ball,
                     t->expected.length_px, b->expected.length_px);
        cr_assert(t->flags & BS_FLAG_SHORT, "ball %d: a streak shorter than the ball", b->ball);
        cr_expect_eq(b->verdict, BS_VERDICT_FAIL, "ball %d: %s", b->ball, b->reason);
    }
    int nint = 0;
    for (int i = 0; i < r->pub.nballs; i++) {
        const bs_streak_ball *b = &r->pub.balls[i], *t = tu_streak_ball(right, b->ball);
        if (b->verdict != BS_VERDICT_PASS || !strstr(b->reason, "at 3 sigma")) continue;
        nint++;
        cr_expect_leq(fabs(t->expected.length_px - b->expected.length_px), tol, "ball %d: true %.3f px, predicted %.3f: %s",
                      b->ball, t->expected.length_px, b->expected.length_px, b->reason);
    }
    cr_log_info("%d balls pass by the interval rule under the wrong shutter", nint);
    free(r);
    free(right);
    image_io_free(&img);
    scene_free(&s);
    free(sc);
    free(dir);
}

/* A frame of the scan's 160x90, 4 spp cell with its 1/60 s rolling shutter read top to bottom (the
 * broadcast preset, 360 degrees at 30 fps from `open`, render seed `seed`): its report, no ball
 * failing (each fail named), the scene in *s and the image in *img (the caller frees both). */
static const double ROLL_SHUTTER = 360.0 / 360.0 / 30.0;
static streak_report *rolling_160x90_frame(double open, int seed, scene *s, image_io_image *img)
{
    char *dir = tu_tempdir();
    char traj_path[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    char *sc = tu_break_scene(dir, traj_path, NULL, 160, 90,
                              "  spp: 4\n  rolling_shutter: {readout: 0.016666666666666666, direction: top_to_bottom}\n", s);
    tu_break_render(dir, sc, traj_path, open, ROLL_SHUTTER, 4, seed, img);
    streak_report *r = tu_break_analyse(s, img, open, ROLL_SHUTTER);
    for (int i = 0; i < r->pub.nballs; i++)
        cr_expect_neq(r->pub.balls[i].verdict, BS_VERDICT_FAIL, "ball %d: %s", r->pub.balls[i].ball, r->pub.balls[i].reason);
    free(sc);
    free(dir);
    return r;
}

/* Held at k = 0 the profile fails no ball: the scan's frame 20 of 160x90 at 4 spp (broadcast,
 * 360 deg at 30 fps from 0.2 s, a 1/60 s rolling shutter read top to bottom, render seed 21): the cue
 * ball's 2.11 px streak (mass_mismatch; about 3 px across) fits at the bound as "off by 2.11 +- 0.46
 * px", beyond tolerance + 3 sigma; the unbounded fit failed there and left it inconclusive, and a
 * bound that fails made it the false fail of the first attempt (docs/streak.md). Asserted: no ball
 * fails. */
Test(streak_verdict, a_stretch_held_at_zero_fails_no_ball, .timeout = 300)
{
    scene s;
    image_io_image img;
    streak_report *r = rolling_160x90_frame(0.2, 21, &s, &img);
    const bs_streak_ball *b = tu_streak_ball(r, 0);
    cr_expect_str_eq(b->method, "profile", "%s", b->reason);
    cr_expect_eq(b->profile.length_px, 0.0, "the case: held at k = 0 (%s)", b->reason);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* The other side of the interval rule: a streak predicted longer than the tolerance whose length's
 * interval reaches below predicted - tolerance must not pass, whatever its upper end and ends: its
 * true length may be more than the tolerance short. The scan's frame 6 of 450x300 at 144 spp (as
 * above): ball 10 runs 0.65 px and is held at k = 0 (a fitted length of 0, so L^2's interval
 * reaches 0 for any noise: a zero length is 0.65 px short of the prediction), ball 4 runs 0.53 px,
 * fitted 0.24 px with L^2's 3-sigma interval reaching 0 (the noise of L^2 there, about 0.1 px^2,
 * against 0.24^2 = 0.056 px^2). Both have their upper end within predicted + tolerance and their
 * ends within the tolerance (0.30 and 0.38 px): only the lower end keeps them from a pass.
 * Asserted: both inconclusive, the reason's interval [lo, hi] starting below the true length (the
 * prediction) and below predicted - tolerance (ball 10's at 0), the upper end and the ends inside
 * the tolerance. (Not asserted: the truth below the upper end. Ball 10's [0, 0.62] px misses its
 * 0.65 px, L^2 3.35 of its sigma_s short: over the 1044 sub-ball profile results of the scan's first
 * 120 frames at 450x300, 4 lie beyond 3 sigma_s on that side, a normal's 1.4; docs/streak.md.) */
Test(streak_verdict, a_length_interval_short_of_the_tolerance_is_inconclusive, .timeout = 300)
{
    char *dir = tu_tempdir();
    char traj_path[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    char *sc = tu_break_scene(dir, traj_path, NULL, 450, 300, "  spp: 144\n", &s);
    image_io_image img;
    tu_break_render(dir, sc, traj_path, F_OPEN, F_SHUTTER, 144, 7, &img);
    streak_report *r = tu_break_analyse_columns(&s, &img, F_OPEN, F_SHUTTER, 1);
    const double tol = r->pub.tolerance_px;
    const int shy[2] = {10, 4};
    for (int q = 0; q < 2; q++) {
        const bs_streak_ball *b = tu_streak_ball(r, shy[q]);
        const double lp = b->expected.length_px;
        cr_assert(lp > tol && (b->flags & BS_FLAG_SHORT), "ball %d: predicted %.3f px", b->ball, lp);
        cr_expect_eq(b->verdict, BS_VERDICT_INCONCLUSIVE, "ball %d: %s", b->ball, b->reason);
        cr_expect_str_eq(b->method, "profile", "ball %d", b->ball);
        if (q == 0) cr_expect_eq(b->profile.length_px, 0.0, "ball 10: held at k = 0 (%s)", b->reason);
        const char *at = strstr(b->reason, "length [");
        double lo, hi, pred, ends;
        const int got = sscanf(at ? at : "", "length [%lf, %lf] px (predicted %lf), ends within %lf", &lo, &hi, &pred, &ends);
        cr_expect_eq(got, 4, "ball %d: %s", b->ball, b->reason);
        if (got != 4) continue;
        cr_expect_leq(lo, lp, "ball %d: %.3f px below [%.3f, %.3f]", b->ball, lp, lo, hi);
        cr_expect_lt(lo, lp - tol, "ball %d: [%.3f, %.3f]", b->ball, lo, hi);
        if (q == 0) cr_expect_eq(lo, 0.0, "ball 10: held at k = 0, its interval reaches 0");
        cr_expect_leq(hi, lp + tol, "ball %d: the case: only the lower end blocks", b->ball);
        cr_expect_leq(ends, tol, "ball %d: the case: only the lower end blocks", b->ball);
    }
    free(r);
    image_io_free(&img);
    scene_free(&s);
    free(sc);
    free(dir);
}

/* A fit held at k = 0 bounds the length from its unconstrained L^2 (held_square, streak_measure.cpp):
 * the scan's frame 40 of 450x300 at 144 spp (the overhead preset, 45 deg at 30 fps from 0.6 s, a
 * 1/60 s rolling shutter read top to bottom, render seed 41). Ball 7 runs 0.016 px; its columns read
 * narrower than the ball at rest, the fit holds k = 0, and one Gauss-Newton step in s = L^2 from there
 * reads L^2 about -0.1 px^2 with sigma_s about 0.08 px^2. The held interval [0, sqrt(3 sigma_s)]
 * (about 0.48 px) put the ends' bound, which grows with the upper end (the stretch over the
 * interval, k up to 30 here, times the end's distance from the fit's origin), past the tolerance
 * (0.51 px): inconclusive. Neyman's upper end about the unconstrained estimate,
 * sqrt(max(0, s_hat + 3 sigma_s)) (about 0.36 px), misses the true L^2 only when s_hat lies more
 * than 3 sigma_s below it, as any 3-sigma interval does. Asserted: the ball passes with a zero
 * fitted length, its reason's s_hat negative, the upper end a tenth of a pixel or more below
 * sqrt(3 sigma_s), within predicted + tolerance and above the true length (the prediction from
 * the right inputs), the ends within the tolerance, and no ball of the frame fails. */
Test(streak_verdict, a_held_fit_bounds_its_length_from_the_unconstrained_square, .timeout = 300)
{
    char *dir = tu_tempdir();
    char traj_path[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    char *sc = tu_break_scene(dir, traj_path, "  preset: overhead\n", 450, 300,
                              "  spp: 144\n  rolling_shutter: {readout: 0.016666666666666666, direction: top_to_bottom}\n", &s);
    image_io_image img;
    const double open = 0.6, shutter = 45.0 / 360.0 / 30.0;
    tu_break_render(dir, sc, traj_path, open, shutter, 144, 41, &img);
    streak_report *r = tu_break_analyse_columns(&s, &img, open, shutter, 1);
    const double tol = r->pub.tolerance_px;
    for (int i = 0; i < r->pub.nballs; i++)
        cr_expect_neq(r->pub.balls[i].verdict, BS_VERDICT_FAIL, "ball %d: %s", r->pub.balls[i].ball, r->pub.balls[i].reason);
    const bs_streak_ball *b = tu_streak_ball(r, 7);
    const double lp = b->expected.length_px;
    cr_assert(lp < tol && (b->flags & BS_FLAG_SHORT), "predicted %.3f px", lp);
    cr_expect_str_eq(b->method, "profile", "%s", b->reason);
    cr_expect_eq(b->profile.length_px, 0.0, "the case: held at k = 0 (%s)", b->reason);
    cr_expect_eq(b->verdict, BS_VERDICT_PASS, "%s", b->reason);
    const char *at = strstr(b->reason, "length in "), *hk = strstr(b->reason, "held at k = 0, L^2 ");
    double lo, hi, pred, ends, sh, ss;
    cr_assert_eq(sscanf(at ? at : "", "length in [%lf, %lf] px (predicted %lf), ends within %lf", &lo, &hi, &pred, &ends), 4,
                 "%s", b->reason);
    cr_assert_eq(sscanf(hk ? hk : "", "held at k = 0, L^2 %lf +- %lf px^2", &sh, &ss), 2, "%s", b->reason);
    cr_expect_lt(sh, 0.0, "the unconstrained L^2 is negative (held at the bound)");
    cr_expect_gt(sqrt(3.0 * ss) - hi, 0.1, "[%.3f, %.3f] px against the held [0, %.3f]", lo, hi, sqrt(3.0 * ss));
    cr_expect_leq(hi, lp + tol, "[%.3f, %.3f] px", lo, hi);
    cr_expect(lo <= lp && lp <= hi, "the true %.3f px outside [%.3f, %.3f]", lp, lo, hi);
    cr_expect_leq(ends, tol, "ends within %.3f px", ends);
    free(r);
    image_io_free(&img);
    scene_free(&s);
    free(sc);
    free(dir);
}

/* A ball's checks together fail it no more often than one 3-sigma check (fail_sigmas,
 * streak_measure.cpp): the whole scan's frame 1664 of 160x90 at 4 spp (broadcast, 360 deg at 30
 * fps from 0.5 s, a 1/60 s rolling shutter read top to bottom, render seed 1665). Ball 12, about
 * 1.1 px across, runs 3.5 px; the noise of 4 samples heaps its coverage in the middle of the
 * streak and the profile reads it 0.92 px long, 2.59 +- 0.68 px off: beyond tolerance + 3 sigma
 * (2.53 px), the false fail of that scan, while its moments read it 0.92 +- 0.60 px off. The
 * frame's profile errors for that ball over 200 render seeds had RMS 1.05 sigma: a tail of its
 * noise, which each of a ball's two or three checks drew on. Asserted: no ball of the frame fails;
 * ball 12 is the case (its profile off by more than tolerance + 3 sigma and applicable beside
 * its moments); the same render checked with a 10 % longer shutter still fails a ball (the
 * threshold in its reason, z for m checks, m 2 Phi(-z) = 2 Phi(-3) computed here with erfc). */
Test(streak_verdict, a_balls_checks_share_one_checks_false_fail_risk, .timeout = 300)
{
    scene s;
    image_io_image img;
    const double open = 0.5;
    streak_report *r = rolling_160x90_frame(open, 1665, &s, &img);
    const double tol = r->pub.tolerance_px;
    const bs_streak_ball *b = tu_streak_ball(r, 12);
    cr_assert(b->profile.applicable && b->moments.applicable, "ball 12: profile and moments apply (%s)", b->reason);
    cr_expect_gt(b->profile.error_px, tol + 3.0 * b->profile.uncertainty_px, "the case: the profile %.3f +- %.3f px",
                 b->profile.error_px, b->profile.uncertainty_px);
    cr_expect_gt(b->expected.length_px, 3.0, "the case: a streak longer than the ball (%.3f px)", b->expected.length_px);
    streak_report *w = tu_break_analyse(&s, &img, open, 1.1 * ROLL_SHUTTER);
    int nfail = 0, nz = 0;
    for (int i = 0; i < w->pub.nballs; i++) {
        const bs_streak_ball *f = &w->pub.balls[i];
        if (f->verdict != BS_VERDICT_FAIL) continue;
        nfail++;
        const char *at = strstr(f->reason, " sigma for ");
        if (!at) continue;
        while (at > f->reason && at[-1] != ' ') at--;
        double z;
        int m;
        cr_assert_eq(sscanf(at, "%lf sigma for %d checks", &z, &m), 2, "ball %d: %s", f->ball, f->reason);
        cr_expect_gt(m, 1, "ball %d", f->ball);
        nz++;
        /* printed to 2 decimals: within 0.005 of the root of m erfc(z / sqrt 2) = erfc(3 / sqrt 2) */
        const double a = erfc(3.0 / sqrt(2.0));
        cr_expect(m * erfc((z - 0.005) / sqrt(2.0)) > a && m * erfc((z + 0.005) / sqrt(2.0)) < a,
                  "ball %d: %.2f sigma for %d checks", f->ball, z, m);
    }
    cr_expect_gt(nfail, 0, "a 10 %% longer shutter fails some ball of the frame");
    cr_expect_gt(nz, 0, "some fail states its checks' threshold");
    free(w);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}
