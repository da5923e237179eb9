/* test_streak_flags.c — every flag of the streak analyser, each from a scene made to produce it,
 * and the verifier's contract (a ball that should be in the image and is not fails).
 *
 * The images are the independent brute-force coverage rasteriser of test_streak_synth.c (rays
 * against spheres at stratified times), on a small oblique camera (160x120, a ball about 11 px
 * across), so every case takes milliseconds. Where a flag needs an image the renderer cannot
 * make (coverage above 1, a missing piece, too little mass) the rasterised coverage is altered
 * the way a broken renderer or a damaged file would alter it.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "streak.h"
#include "test_streak_synth.h"
#include "testutil.h"

#define R SCENE_BALL_RADIUS

static void ball_line(scene *s, int number, double t0, double x0, double y0, double t1, double x1, double y1)
{
    double t[2] = {t0, t1}, x[2] = {x0, x1}, y[2] = {y0, y1};
    synth_add_ball(s, number, 2, t, x, y);
}

static void ball_rest(scene *s, int number, double x, double y)
{
    double t = 0;
    synth_add_ball(s, number, 1, &t, &x, &y);
}

static float *channel(image_io_image *img, int number)
{
    char name[16];
    snprintf(name, sizeof name, "cov.%d", number);
    float *c = (float *)image_io_find_channel(img, name);
    cr_assert_not_null(c, "%s", name);
    return c;
}

/* Render (rasterise) s over [0, shutter), analyse the image against s; flags of ball `number`. */
static void expect_flag(const scene *s, double shutter, int number, unsigned flag, int verdict)
{
    image_io_image img;
    synth_coverage(s, 0.0, shutter, 6, 3, &img);
    streak_report *r = tu_streak_analyse(s, &img, shutter);
    const bs_streak_ball *b = tu_streak_ball(r, number);
    cr_assert(b->flags & flag, "ball %d: flag %s missing: %s", number, streak_flag_name(flag), b->reason);
    if (verdict >= 0)
        cr_assert_eq((int)b->verdict, verdict, "ball %d: %s: %s", number, streak_verdict_name(b->verdict), b->reason);
    free(r);
    image_io_free(&img);
}

/* Flags that none of the following cases may raise on a clean, straight, wholly visible streak. */
Test(streak_flags, clean_streak_has_none_and_passes)
{
    scene s;
    tu_scene_near_camera(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    streak_report *r = tu_streak_analyse(&s, &img, 0.1);
    const bs_streak_ball *b = tu_streak_ball(r, 3);
    cr_assert_eq(b->verdict, BS_VERDICT_PASS, "%s", b->reason);
    cr_assert_eq(b->flags, 0u, "flags 0x%x: %s", b->flags, b->reason);
    cr_assert_eq(streak_report_status(r), BS_STREAK_VERIFIED);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

Test(streak_flags, at_rest)
{
    scene s;
    tu_scene_near_camera(&s);
    ball_rest(&s, 3, 0.0, 0.0);
    expect_flag(&s, 0.1, 3, BS_FLAG_AT_REST, BS_VERDICT_INCONCLUSIVE);
    scene_free(&s);
}

Test(streak_flags, partly_at_rest)
{
    scene s;
    tu_scene_near_camera(&s);
    ball_line(&s, 3, 0.05, -0.10, 0.0, 0.1, 0.10, 0.0); /* rests for the first half */
    expect_flag(&s, 0.1, 3, BS_FLAG_PARTLY_AT_REST, BS_VERDICT_PASS);
    scene_free(&s);
}

Test(streak_flags, shorter_than_ball)
{
    scene s;
    tu_scene_near_camera(&s);
    ball_line(&s, 3, 0.0, -0.01, 0.0, 0.1, 0.01, 0.0); /* 2 cm: about 4 px, the ball 11 px */
    expect_flag(&s, 0.1, 3, BS_FLAG_SHORT, -1);
    scene_free(&s);
}

/* Runs out of the right edge during the exposure: clipped (the part wholly inside is still
 * measured, and passes); starting on the edge and leaving, it is never wholly inside while it
 * moves: leaves_frame. */
Test(streak_flags, clipped_and_leaves_frame)
{
    scene s;
    tu_scene_near_camera(&s);
    ball_line(&s, 3, 0.0, 0.20, 0.0, 0.1, 0.45, 0.0);
    expect_flag(&s, 0.1, 3, BS_FLAG_CLIPPED, BS_VERDICT_PASS);
    scene_free(&s);
    tu_scene_near_camera(&s);
    ball_line(&s, 3, 0.0, 0.36, 0.0, 0.1, 0.70, 0.0); /* starts on the edge (at x = 0.37 m) */
    expect_flag(&s, 0.1, 3, BS_FLAG_LEAVES_FRAME, BS_VERDICT_INCONCLUSIVE);
    scene_free(&s);
}

Test(streak_flags, curved)
{
    scene s;
    tu_scene_near_camera(&s);
    double t[3] = {0, 0.05, 0.1}, x[3] = {-0.12, 0.0, 0.12}, y[3] = {-0.05, 0.05, -0.05};
    synth_add_ball(&s, 3, 3, t, x, y);
    expect_flag(&s, 0.1, 3, BS_FLAG_CURVED, BS_VERDICT_INCONCLUSIVE);
    scene_free(&s);
}

/* The 3 ball rests in front; the 5 ball runs behind it (further from the camera), its silhouette
 * partly hidden: occluded, no verdict. */
Test(streak_flags, occluded)
{
    scene s;
    tu_scene_near_camera(&s);
    ball_rest(&s, 3, 0.0, 0.0);
    ball_line(&s, 5, 0.0, -0.08, 0.065, 0.1, 0.08, 0.065);
    expect_flag(&s, 0.1, 5, BS_FLAG_OCCLUDED, BS_VERDICT_INCONCLUSIVE);
    scene_free(&s);
}

/* Coverage above 1 (a broken or rescaled channel): saturated, no verdict. */
Test(streak_flags, saturated)
{
    scene s;
    tu_scene_near_camera(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    float *c = channel(&img, 3);
    /* a moving ball covers a pixel for a fifth of the exposure at most: 6x takes it above 1 */
    for (int k = 0; k < img.width * img.height; k++) c[k] *= 6.0f;
    streak_report *r = tu_streak_analyse(&s, &img, 0.1);
    cr_assert(tu_streak_ball(r, 3)->flags & BS_FLAG_SATURATED, "%s", tu_streak_ball(r, 3)->reason);
    cr_assert_eq(tu_streak_ball(r, 3)->verdict, BS_VERDICT_INCONCLUSIVE, "%s", tu_streak_ball(r, 3)->reason);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* A gap cut across the middle of the streak: two pieces (fragmented), and the summed coverage
 * short of the silhouette area by more than 3 % (mass_mismatch). */
Test(streak_flags, fragmented_and_mass_mismatch)
{
    scene s;
    tu_scene_near_camera(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    float *c = channel(&img, 3);
    const int W = img.width, H = img.height;
    for (int j = 0; j < H; j++)
        for (int i = W / 2 - 3; i < W / 2 + 3; i++) c[j * W + i] = 0.0f;
    streak_report *r = tu_streak_analyse(&s, &img, 0.1);
    cr_assert(tu_streak_ball(r, 3)->flags & BS_FLAG_FRAGMENTED, "%s", tu_streak_ball(r, 3)->reason);
    cr_assert(tu_streak_ball(r, 3)->flags & BS_FLAG_MASS_MISMATCH, "%s", tu_streak_ball(r, 3)->reason);
    free(r);
    image_io_free(&img);
    /* 10 % less coverage everywhere: one piece, but too little mass */
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    c = channel(&img, 3);
    for (int k = 0; k < W * H; k++) c[k] *= 0.9f;
    r = tu_streak_analyse(&s, &img, 0.1);
    cr_assert(tu_streak_ball(r, 3)->flags & BS_FLAG_MASS_MISMATCH, "%s", tu_streak_ball(r, 3)->reason);
    cr_assert(!(tu_streak_ball(r, 3)->flags & BS_FLAG_FRAGMENTED), "%s", tu_streak_ball(r, 3)->reason);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* The image shows the ball running along x; the trajectory says 8 degrees off it. */
Test(streak_flags, axis_mismatch)
{
    scene s, claimed;
    tu_scene_near_camera(&s);
    ball_line(&s, 3, 0.0, -0.12, 0.0, 0.1, 0.12, 0.0);
    tu_scene_near_camera(&claimed);
    const double a = 8.0 * PI / 180.0;
    ball_line(&claimed, 3, 0.0, -0.12 * cos(a), -0.12 * sin(a), 0.1, 0.12 * cos(a), 0.12 * sin(a));
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    streak_report *r = tu_streak_analyse(&claimed, &img, 0.1);
    cr_assert(tu_streak_ball(r, 3)->flags & BS_FLAG_AXIS_MISMATCH, "%s", tu_streak_ball(r, 3)->reason);
    cr_assert_neq(tu_streak_ball(r, 3)->verdict, BS_VERDICT_PASS, "%s", tu_streak_ball(r, 3)->reason);
    free(r);
    /* the same image against its own trajectory: no axis mismatch */
    r = tu_streak_analyse(&s, &img, 0.1);
    cr_assert(!(tu_streak_ball(r, 3)->flags & BS_FLAG_AXIS_MISMATCH), "%s", tu_streak_ball(r, 3)->reason);
    free(r);
    image_io_free(&img);
    scene_free(&claimed);
    scene_free(&s);
}

/* ---- the contract: what should be in the image and is not ---- */

/* No coverage channel at all and no plate: nothing can be measured, so not_found and
 * inconclusive, and the run has verified nothing. */
Test(streak_flags, not_found_without_any_coverage_is_nothing_verified)
{
    scene s;
    tu_scene_near_camera(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    image_io_image img;
    cr_assert_eq(image_io_alloc(&img, 160, 120, 0, NULL, 0), 0);
    streak_report *r = tu_streak_analyse(&s, &img, 0.1);
    cr_assert(tu_streak_ball(r, 3)->flags & BS_FLAG_NOT_FOUND, "%s", tu_streak_ball(r, 3)->reason);
    cr_assert_eq(tu_streak_ball(r, 3)->verdict, BS_VERDICT_INCONCLUSIVE, "%s", tu_streak_ball(r, 3)->reason);
    cr_assert_eq(streak_report_status(r), BS_STREAK_NOTHING_VERIFIED, "5: %s; 6: %s", tu_streak_ball(r, 5)->reason,
                 tu_streak_ball(r, 6)->reason);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* The channel is there but empty (the ball was rendered elsewhere, or not at all): a moving ball
 * in the frame that is not found fails; so does a resting one (its position is checked). */
Test(streak_flags, not_found_in_the_frame_fails)
{
    scene s;
    tu_scene_near_camera(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    ball_rest(&s, 4, 0.0, 0.15);
    ball_line(&s, 5, 0.0, -0.10, -0.12, 0.1, 0.10, -0.12);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    memset(channel(&img, 3), 0, sizeof(float) * 160 * 120);
    memset(channel(&img, 4), 0, sizeof(float) * 160 * 120);
    streak_report *r = tu_streak_analyse(&s, &img, 0.1);
    for (int n = 3; n <= 4; n++) {
        cr_assert_eq(tu_streak_ball(r, n)->verdict, BS_VERDICT_FAIL, "ball %d: %s", n, tu_streak_ball(r, n)->reason);
        cr_assert(tu_streak_ball(r, n)->flags & BS_FLAG_NOT_FOUND, "ball %d: %s", n, tu_streak_ball(r, n)->reason);
    }
    cr_assert_eq(tu_streak_ball(r, 5)->verdict, BS_VERDICT_PASS, "%s", tu_streak_ball(r, 5)->reason);
    cr_assert_eq(streak_report_status(r), BS_STREAK_FAILED);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* The image carries coverage channels, but not the moving ball's (a clean plate rendered with
 * --aov coverage): fail. */
Test(streak_flags, missing_channel_among_others_fails)
{
    scene s, drawn;
    tu_scene_near_camera(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    ball_rest(&s, 4, 0.0, 0.15);
    tu_scene_near_camera(&drawn);
    ball_rest(&drawn, 4, 0.0, 0.15);
    image_io_image img;
    synth_coverage(&drawn, 0.0, 0.1, 6, 3, &img);
    streak_report *r = tu_streak_analyse(&s, &img, 0.1);
    cr_assert_eq(tu_streak_ball(r, 3)->verdict, BS_VERDICT_FAIL, "%s", tu_streak_ball(r, 3)->reason);
    cr_assert(tu_streak_ball(r, 3)->flags & BS_FLAG_NOT_FOUND, "%s", tu_streak_ball(r, 3)->reason);
    cr_assert(strstr(tu_streak_ball(r, 3)->reason, "cov.3"), "%s", tu_streak_ball(r, 3)->reason);
    free(r);
    image_io_free(&img);
    scene_free(&drawn);
    scene_free(&s);
}

/* Not found, but not required to be: behind a nearer ball (occluded), or predicted wholly
 * outside the image. Neither fails. A ball moving less than a pixel is required on coverage (its
 * coverage is there whether it moves or not): its channel empty fails, as a resting one's does
 * (it was inconclusive before; the power scan of tests/test_streak_scan.c found the render without
 * a ball that passed there not failed). */
Test(streak_flags, not_found_where_it_need_not_be_is_inconclusive)
{
    scene s;
    tu_scene_near_camera(&s);
    ball_rest(&s, 3, 0.0, 0.0);
    ball_line(&s, 5, 0.0, -0.08, 0.065, 0.1, 0.08, 0.065); /* behind the 3 */
    ball_line(&s, 6, 0.0, 0.0, 1.5, 0.1, 0.05, 1.5);       /* beyond the top edge */
    ball_line(&s, 7, 0.0, 0.2, -0.1, 0.1, 0.202, -0.1);    /* 2 mm: under half a pixel */
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    memset(channel(&img, 5), 0, sizeof(float) * 160 * 120);
    memset(channel(&img, 7), 0, sizeof(float) * 160 * 120);
    streak_report *r = tu_streak_analyse(&s, &img, 0.1);
    cr_assert(tu_streak_ball(r, 5)->flags & BS_FLAG_OCCLUDED, "%s", tu_streak_ball(r, 5)->reason);
    for (int n = 5; n <= 6; n++) {
        cr_assert_eq(tu_streak_ball(r, n)->verdict, BS_VERDICT_INCONCLUSIVE, "ball %d: %s", n, tu_streak_ball(r, n)->reason);
        cr_assert(n == 6 || (tu_streak_ball(r, n)->flags & BS_FLAG_NOT_FOUND), "ball %d: %s", n, tu_streak_ball(r, n)->reason);
    }
    cr_assert(tu_streak_ball(r, 6)->flags & BS_FLAG_LEAVES_FRAME, "%s", tu_streak_ball(r, 6)->reason);
    cr_assert_eq(tu_streak_ball(r, 7)->verdict, BS_VERDICT_FAIL, "%s", tu_streak_ball(r, 7)->reason);
    cr_assert(tu_streak_ball(r, 7)->flags & BS_FLAG_NOT_FOUND, "%s", tu_streak_ball(r, 7)->reason);
    free(r);
    image_io_free(&img);
    /* without the sub-pixel one emptied: nothing fails */
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    memset(channel(&img, 5), 0, sizeof(float) * 160 * 120);
    r = tu_streak_analyse(&s, &img, 0.1);
    cr_assert_neq(tu_streak_ball(r, 7)->verdict, BS_VERDICT_FAIL, "%s", tu_streak_ball(r, 7)->reason);
    cr_assert_neq(streak_report_status(r), BS_STREAK_FAILED);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* The fail rule at its boundary (docs/streak.md, "Verdicts": fail when some method is off by more
 * than tolerance + z sigma, z the threshold of the ball's m checks, m 2 Phi(-z) = 2 Phi(-3)). A clean
 * streak is checked against a prediction 3 % too long (the shutter stated 3 % long), so every
 * method is off by about a pixel; the measurement does not depend on the tolerance, so with each
 * method's error e and sigma s the tolerance can be put just below and just above max(e - z s):
 * below, the ball must fail; above, it must not. z is computed here from erfc by bisection. */
static double checks_z(int m)
{
    if (m <= 1) return 3.0;
    const double a = erfc(3.0 / sqrt(2.0)) / m;
    double lo = 0.0, hi = 10.0;
    while (hi - lo > 1e-12) {
        const double z = 0.5 * (lo + hi);
        if (erfc(z / sqrt(2.0)) > a) lo = z;
        else hi = z;
    }
    return 0.5 * (lo + hi);
}

/* the checks of the ball of index i: its applicable methods and its shear */
static int nchecks(const streak_report *r, int i)
{
    const bs_streak_ball *b = &r->pub.balls[i];
    return b->crossings.applicable + b->moments.applicable + b->profile.applicable + r->shear[i].fit.applicable;
}

static bool fails_at(const bs_streak_ball *b, double tol, double z)
{
    const bs_streak_method *ms[3] = {&b->crossings, &b->moments, &b->profile};
    bool fail = false;
    for (int q = 0; q < 3; q++)
        if (ms[q]->applicable) fail |= ms[q]->error_px > tol + z * (ms[q]->uncertainty_px > 0 ? ms[q]->uncertainty_px : tol);
    return fail;
}

Test(streak_flags, fail_rule_is_tolerance_plus_three_sigma)
{
    scene s;
    tu_scene_near_camera(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    streak_report *r = tu_streak_analyse(&s, &img, 0.103);
    const bs_streak_ball *b0 = tu_streak_ball(r, 3);
    const int m = nchecks(r, (int)(b0 - r->pub.balls));
    const double z = checks_z(m);
    cr_assert_geq(m, 3, "the case: several checks apply (%d)", m);
    const bs_streak_method *ms[3] = {&b0->crossings, &b0->moments, &b0->profile};
    double edge = -1.0, smin = INFINITY;
    for (int q = 0; q < 3; q++)
        if (ms[q]->applicable && ms[q]->uncertainty_px > 0) {
            edge = fmax(edge, ms[q]->error_px - z * ms[q]->uncertainty_px);
            smin = fmin(smin, ms[q]->uncertainty_px);
        }
    cr_assert_gt(edge, 0.1, "the shifted prediction must put some method past z sigma (edge %g px)", edge);
    const double below = edge - 0.25 * smin, above = edge + 0.25 * smin;
    cr_assert(fails_at(b0, below, z) && !fails_at(b0, above, z), "the rule of the docs, on the measured numbers");
    /* at the tolerance just below the edge no method is 30 sigma off: a rule of 30 sigma passes it */
    for (int q = 0; q < 3; q++)
        if (ms[q]->applicable && ms[q]->uncertainty_px > 0) cr_assert_lt(ms[q]->error_px, below + 30.0 * ms[q]->uncertainty_px);
    const double tols[2] = {below, above};
    for (int k = 0; k < 2; k++) {
        streak_options o = streak_default_options();
        o.open = 0.0;
        o.shutter = 0.103;
        o.tolerance = tols[k];
        streak_report *rk = malloc(sizeof *rk);
        char err[256];
        cr_assert_eq(streak_analyse(&s, &img, &o, rk, err, sizeof err), 0, "%s", err);
        const bs_streak_ball *b = tu_streak_ball(rk, 3);
        if (k == 0)
            cr_expect_eq(b->verdict, BS_VERDICT_FAIL, "tolerance %g px: %s", tols[k], b->reason);
        else
            cr_expect_neq(b->verdict, BS_VERDICT_FAIL, "tolerance %g px: %s", tols[k], b->reason);
        free(rk);
    }
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* A ball predicted at rest whose coverage is spread like a streak moves: its centroid can be right
 * (a motion symmetric about the resting place) and only the spread tells. The 3 ball running
 * 8 mm (about 1.5 px) through its predicted resting place at constant speed, rasterised at 36
 * samples per pixel, checked against the scene with it at rest there: the excess second moment
 * (about 1.5^2 / 12 px^2) is far beyond its noise at 36 spp, a fail. With the fixed 2 px of before
 * (REST_MOTION_PX whatever the noise) it was only inconclusive; held still, it is inconclusive. */
Test(streak_flags, a_ball_predicted_at_rest_but_spread_fails)
{
    scene moving, resting;
    tu_scene_near_camera(&moving);
    ball_line(&moving, 3, 0.0, -0.004, 0.0, 0.1, 0.004, 0.0);
    tu_scene_near_camera(&resting);
    ball_rest(&resting, 3, 0.0, 0.0);
    image_io_image img;
    synth_coverage(&moving, 0.0, 0.1, 6, 3, &img);
    streak_report *r = tu_streak_analyse(&resting, &img, 0.1);
    const bs_streak_ball *b = tu_streak_ball(r, 3);
    cr_assert(b->flags & BS_FLAG_AT_REST, "%s", b->reason);
    cr_assert_eq(b->verdict, BS_VERDICT_FAIL, "%s", b->reason);
    cr_assert(strstr(b->reason, "spread like"), "%s", b->reason);
    cr_assert(b->measured.length_px > 1.0 && b->measured.length_px < 2.0, "spread like %g px", b->measured.length_px);
    free(r);
    image_io_free(&img);
    synth_coverage(&resting, 0.0, 0.1, 6, 3, &img);
    r = tu_streak_analyse(&resting, &img, 0.1);
    b = tu_streak_ball(r, 3);
    cr_assert_eq(b->verdict, BS_VERDICT_INCONCLUSIVE, "%s", b->reason);
    free(r);
    image_io_free(&img);
    scene_free(&moving);
    scene_free(&resting);
}
