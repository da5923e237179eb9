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

#include "streak/streak.h"
#include "test_streak_synth.h"

#define R SCENE_BALL_RADIUS

/* Camera 0.9 m behind and 0.5 m above the origin, looking at it (about 29 degrees down). */
static void flag_scene(scene *s)
{
    scene_defaults(s);
    s->nballs = 0;
    s->camera.eye = v3(0, -0.9, 0.5);
    s->camera.look_at = v3(0, 0, 0);
    s->camera.up = v3(0, 0, 1);
    s->camera.fov = 30.0 * PI / 180.0;
    s->camera.width = 160;
    s->camera.height = 120;
}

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

static streak_report *analyse(const scene *s, const image_io_image *img, double shutter)
{
    streak_options o = streak_default_options();
    o.open = 0.0;
    o.shutter = shutter;
    streak_report *r = malloc(sizeof *r);
    char err[256];
    cr_assert_eq(streak_analyse(s, img, &o, r, err, sizeof err), 0, "%s", err);
    return r;
}

static const streak_result *ball(const streak_report *r, int number)
{
    for (int i = 0; i < r->nballs; i++)
        if (r->balls[i].ball == number) return &r->balls[i];
    cr_assert_fail("ball %d not in the report", number);
    return NULL;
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
    streak_report *r = analyse(s, &img, shutter);
    const streak_result *b = ball(r, number);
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
    flag_scene(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    streak_report *r = analyse(&s, &img, 0.1);
    const streak_result *b = ball(r, 3);
    cr_assert_eq(b->verdict, STREAK_PASS, "%s", b->reason);
    cr_assert_eq(b->flags, 0u, "flags 0x%x: %s", b->flags, b->reason);
    cr_assert_eq(streak_report_status(r), STREAK_STATUS_VERIFIED);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

Test(streak_flags, at_rest)
{
    scene s;
    flag_scene(&s);
    ball_rest(&s, 3, 0.0, 0.0);
    expect_flag(&s, 0.1, 3, STREAK_FLAG_AT_REST, STREAK_INCONCLUSIVE);
    scene_free(&s);
}

Test(streak_flags, partly_at_rest)
{
    scene s;
    flag_scene(&s);
    ball_line(&s, 3, 0.05, -0.10, 0.0, 0.1, 0.10, 0.0); /* rests for the first half */
    expect_flag(&s, 0.1, 3, STREAK_FLAG_PARTLY_AT_REST, STREAK_PASS);
    scene_free(&s);
}

Test(streak_flags, shorter_than_ball)
{
    scene s;
    flag_scene(&s);
    ball_line(&s, 3, 0.0, -0.01, 0.0, 0.1, 0.01, 0.0); /* 2 cm: about 4 px, the ball 11 px */
    expect_flag(&s, 0.1, 3, STREAK_FLAG_SHORT, -1);
    scene_free(&s);
}

/* Runs out of the right edge during the exposure: clipped (the part wholly inside is still
 * measured, and passes); starting on the edge and leaving, it is never wholly inside while it
 * moves: leaves_frame. */
Test(streak_flags, clipped_and_leaves_frame)
{
    scene s;
    flag_scene(&s);
    ball_line(&s, 3, 0.0, 0.20, 0.0, 0.1, 0.45, 0.0);
    expect_flag(&s, 0.1, 3, STREAK_FLAG_CLIPPED, STREAK_PASS);
    scene_free(&s);
    flag_scene(&s);
    ball_line(&s, 3, 0.0, 0.36, 0.0, 0.1, 0.70, 0.0); /* starts on the edge (at x = 0.37 m) */
    expect_flag(&s, 0.1, 3, STREAK_FLAG_LEAVES_FRAME, STREAK_INCONCLUSIVE);
    scene_free(&s);
}

Test(streak_flags, curved)
{
    scene s;
    flag_scene(&s);
    double t[3] = {0, 0.05, 0.1}, x[3] = {-0.12, 0.0, 0.12}, y[3] = {-0.05, 0.05, -0.05};
    synth_add_ball(&s, 3, 3, t, x, y);
    expect_flag(&s, 0.1, 3, STREAK_FLAG_CURVED, STREAK_INCONCLUSIVE);
    scene_free(&s);
}

/* The 3 ball rests in front; the 5 ball runs behind it (further from the camera), its silhouette
 * partly hidden: occluded, no verdict. */
Test(streak_flags, occluded)
{
    scene s;
    flag_scene(&s);
    ball_rest(&s, 3, 0.0, 0.0);
    ball_line(&s, 5, 0.0, -0.08, 0.065, 0.1, 0.08, 0.065);
    expect_flag(&s, 0.1, 5, STREAK_FLAG_OCCLUDED, STREAK_INCONCLUSIVE);
    scene_free(&s);
}

/* Coverage above 1 (a broken or rescaled channel): saturated, no verdict. */
Test(streak_flags, saturated)
{
    scene s;
    flag_scene(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    float *c = channel(&img, 3);
    /* a moving ball covers a pixel for a fifth of the exposure at most: 6x takes it above 1 */
    for (int k = 0; k < img.width * img.height; k++) c[k] *= 6.0f;
    streak_report *r = analyse(&s, &img, 0.1);
    cr_assert(ball(r, 3)->flags & STREAK_FLAG_SATURATED, "%s", ball(r, 3)->reason);
    cr_assert_eq(ball(r, 3)->verdict, STREAK_INCONCLUSIVE, "%s", ball(r, 3)->reason);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* A gap cut across the middle of the streak: two pieces (fragmented), and the summed coverage
 * short of the silhouette area by more than 3 % (mass_mismatch). */
Test(streak_flags, fragmented_and_mass_mismatch)
{
    scene s;
    flag_scene(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    float *c = channel(&img, 3);
    const int W = img.width, H = img.height;
    for (int j = 0; j < H; j++)
        for (int i = W / 2 - 3; i < W / 2 + 3; i++) c[j * W + i] = 0.0f;
    streak_report *r = analyse(&s, &img, 0.1);
    cr_assert(ball(r, 3)->flags & STREAK_FLAG_FRAGMENTED, "%s", ball(r, 3)->reason);
    cr_assert(ball(r, 3)->flags & STREAK_FLAG_MASS_MISMATCH, "%s", ball(r, 3)->reason);
    free(r);
    image_io_free(&img);
    /* 10 % less coverage everywhere: one piece, but too little mass */
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    c = channel(&img, 3);
    for (int k = 0; k < W * H; k++) c[k] *= 0.9f;
    r = analyse(&s, &img, 0.1);
    cr_assert(ball(r, 3)->flags & STREAK_FLAG_MASS_MISMATCH, "%s", ball(r, 3)->reason);
    cr_assert(!(ball(r, 3)->flags & STREAK_FLAG_FRAGMENTED), "%s", ball(r, 3)->reason);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* The image shows the ball running along x; the trajectory says 8 degrees off it. */
Test(streak_flags, axis_mismatch)
{
    scene s, claimed;
    flag_scene(&s);
    ball_line(&s, 3, 0.0, -0.12, 0.0, 0.1, 0.12, 0.0);
    flag_scene(&claimed);
    const double a = 8.0 * PI / 180.0;
    ball_line(&claimed, 3, 0.0, -0.12 * cos(a), -0.12 * sin(a), 0.1, 0.12 * cos(a), 0.12 * sin(a));
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    streak_report *r = analyse(&claimed, &img, 0.1);
    cr_assert(ball(r, 3)->flags & STREAK_FLAG_AXIS_MISMATCH, "%s", ball(r, 3)->reason);
    cr_assert_neq(ball(r, 3)->verdict, STREAK_PASS, "%s", ball(r, 3)->reason);
    free(r);
    /* the same image against its own trajectory: no axis mismatch */
    r = analyse(&s, &img, 0.1);
    cr_assert(!(ball(r, 3)->flags & STREAK_FLAG_AXIS_MISMATCH), "%s", ball(r, 3)->reason);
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
    flag_scene(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    image_io_image img;
    cr_assert_eq(image_io_alloc(&img, 160, 120, 0, NULL, 0), 0);
    streak_report *r = analyse(&s, &img, 0.1);
    cr_assert(ball(r, 3)->flags & STREAK_FLAG_NOT_FOUND, "%s", ball(r, 3)->reason);
    cr_assert_eq(ball(r, 3)->verdict, STREAK_INCONCLUSIVE, "%s", ball(r, 3)->reason);
    cr_assert_eq(streak_report_status(r), STREAK_STATUS_NOTHING_VERIFIED, "5: %s; 6: %s", ball(r, 5)->reason,
                 ball(r, 6)->reason);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* The channel is there but empty (the ball was rendered elsewhere, or not at all): a moving ball
 * in the frame that is not found fails; so does a resting one (its position is checked). */
Test(streak_flags, not_found_in_the_frame_fails)
{
    scene s;
    flag_scene(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    ball_rest(&s, 4, 0.0, 0.15);
    ball_line(&s, 5, 0.0, -0.10, -0.12, 0.1, 0.10, -0.12);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    memset(channel(&img, 3), 0, sizeof(float) * 160 * 120);
    memset(channel(&img, 4), 0, sizeof(float) * 160 * 120);
    streak_report *r = analyse(&s, &img, 0.1);
    for (int n = 3; n <= 4; n++) {
        cr_assert_eq(ball(r, n)->verdict, STREAK_FAIL, "ball %d: %s", n, ball(r, n)->reason);
        cr_assert(ball(r, n)->flags & STREAK_FLAG_NOT_FOUND, "ball %d: %s", n, ball(r, n)->reason);
    }
    cr_assert_eq(ball(r, 5)->verdict, STREAK_PASS, "%s", ball(r, 5)->reason);
    cr_assert_eq(streak_report_status(r), STREAK_STATUS_FAIL);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* The image carries coverage channels, but not the moving ball's (a clean plate rendered with
 * --aov coverage): fail. */
Test(streak_flags, missing_channel_among_others_fails)
{
    scene s, drawn;
    flag_scene(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    ball_rest(&s, 4, 0.0, 0.15);
    flag_scene(&drawn);
    ball_rest(&drawn, 4, 0.0, 0.15);
    image_io_image img;
    synth_coverage(&drawn, 0.0, 0.1, 6, 3, &img);
    streak_report *r = analyse(&s, &img, 0.1);
    cr_assert_eq(ball(r, 3)->verdict, STREAK_FAIL, "%s", ball(r, 3)->reason);
    cr_assert(ball(r, 3)->flags & STREAK_FLAG_NOT_FOUND, "%s", ball(r, 3)->reason);
    cr_assert(strstr(ball(r, 3)->reason, "cov.3"), "%s", ball(r, 3)->reason);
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
    flag_scene(&s);
    ball_rest(&s, 3, 0.0, 0.0);
    ball_line(&s, 5, 0.0, -0.08, 0.065, 0.1, 0.08, 0.065); /* behind the 3 */
    ball_line(&s, 6, 0.0, 0.0, 1.5, 0.1, 0.05, 1.5);       /* beyond the top edge */
    ball_line(&s, 7, 0.0, 0.2, -0.1, 0.1, 0.202, -0.1);    /* 2 mm: under half a pixel */
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    memset(channel(&img, 5), 0, sizeof(float) * 160 * 120);
    memset(channel(&img, 7), 0, sizeof(float) * 160 * 120);
    streak_report *r = analyse(&s, &img, 0.1);
    cr_assert(ball(r, 5)->flags & STREAK_FLAG_OCCLUDED, "%s", ball(r, 5)->reason);
    for (int n = 5; n <= 6; n++) {
        cr_assert_eq(ball(r, n)->verdict, STREAK_INCONCLUSIVE, "ball %d: %s", n, ball(r, n)->reason);
        cr_assert(n == 6 || (ball(r, n)->flags & STREAK_FLAG_NOT_FOUND), "ball %d: %s", n, ball(r, n)->reason);
    }
    cr_assert(ball(r, 6)->flags & STREAK_FLAG_LEAVES_FRAME, "%s", ball(r, 6)->reason);
    cr_assert_eq(ball(r, 7)->verdict, STREAK_FAIL, "%s", ball(r, 7)->reason);
    cr_assert(ball(r, 7)->flags & STREAK_FLAG_NOT_FOUND, "%s", ball(r, 7)->reason);
    free(r);
    image_io_free(&img);
    /* without the sub-pixel one emptied: nothing fails */
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    memset(channel(&img, 5), 0, sizeof(float) * 160 * 120);
    r = analyse(&s, &img, 0.1);
    cr_assert_neq(ball(r, 7)->verdict, STREAK_FAIL, "%s", ball(r, 7)->reason);
    cr_assert_neq(streak_report_status(r), STREAK_STATUS_FAIL);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* The fail rule at its boundary (docs/streak.md, "Verdicts": fail when some method is off by more
 * than tolerance + 3 sigma). A clean streak is checked against a prediction 3 % too long (the
 * shutter stated 3 % long), so every method is off by about a pixel; the measurement does not
 * depend on the tolerance, so with each method's error e and sigma s the tolerance can be put
 * just below and just above max(e - 3 s): below, the ball must fail; above, it must not. */
static bool fails_at(const streak_result *b, double tol)
{
    const streak_method *ms[3] = {&b->crossings, &b->moments, &b->profile};
    bool fail = false;
    for (int q = 0; q < 3; q++)
        if (ms[q]->applicable) fail |= ms[q]->error > tol + 3.0 * (ms[q]->sigma > 0 ? ms[q]->sigma : tol);
    return fail;
}

Test(streak_flags, fail_rule_is_tolerance_plus_three_sigma)
{
    scene s;
    flag_scene(&s);
    ball_line(&s, 3, 0.0, -0.10, 0.0, 0.1, 0.10, 0.0);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.1, 6, 3, &img);
    streak_report *r = analyse(&s, &img, 0.103);
    const streak_result *b0 = ball(r, 3);
    const streak_method *ms[3] = {&b0->crossings, &b0->moments, &b0->profile};
    double edge = -1.0, smin = INFINITY;
    for (int q = 0; q < 3; q++)
        if (ms[q]->applicable && ms[q]->sigma > 0) {
            edge = fmax(edge, ms[q]->error - 3.0 * ms[q]->sigma);
            smin = fmin(smin, ms[q]->sigma);
        }
    cr_assert_gt(edge, 0.1, "the shifted prediction must put some method past 3 sigma (edge %g px)", edge);
    const double below = edge - 0.25 * smin, above = edge + 0.25 * smin;
    cr_assert(fails_at(b0, below) && !fails_at(b0, above), "the rule of the docs, on the measured numbers");
    /* at the tolerance just below the edge no method is 30 sigma off: a rule of 30 sigma passes it */
    for (int q = 0; q < 3; q++)
        if (ms[q]->applicable && ms[q]->sigma > 0) cr_assert_lt(ms[q]->error, below + 30.0 * ms[q]->sigma);
    const double tols[2] = {below, above};
    for (int k = 0; k < 2; k++) {
        streak_options o = streak_default_options();
        o.open = 0.0;
        o.shutter = 0.103;
        o.tolerance = tols[k];
        streak_report *rk = malloc(sizeof *rk);
        char err[256];
        cr_assert_eq(streak_analyse(&s, &img, &o, rk, err, sizeof err), 0, "%s", err);
        const streak_result *b = ball(rk, 3);
        if (k == 0)
            cr_expect_eq(b->verdict, STREAK_FAIL, "tolerance %g px: %s", tols[k], b->reason);
        else
            cr_expect_neq(b->verdict, STREAK_FAIL, "tolerance %g px: %s", tols[k], b->reason);
        free(rk);
    }
    free(r);
    image_io_free(&img);
    scene_free(&s);
}
