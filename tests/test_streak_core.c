/* test_streak_core.c — the streak analyser against geometry it does not compute itself.
 *
 * Truth comes from (a) closed forms (the on-axis silhouette radius f R / sqrt(D^2 - R^2)),
 * (b) camera_project of keyframe positions, and (c) coverage images rasterised by brute-force
 * ray-sphere sampling (test_streak_synth.c), which knows nothing of ellipses or moments.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "breakshot/breakshot.h"
#include "streak.h"
#include "testutil.h"
#include "test_streak_synth.h"

TestSuite(streak_core);

Test(streak_core, silhouette_on_axis_is_the_tangent_cone_circle)
{
    scene s;
    scene_defaults(&s);
    camera_model cam = camera_make(&s.camera);
    double D = 1.3, R = SCENE_BALL_RADIUS;
    vec3 P = v3_add(cam.eye, v3_scale(cam.forward, D));
    double p[3] = {P.x, P.y, P.z}, m[2], q[3], area;
    cr_assert_eq(streak_silhouette(&cam, p, R, m, q, &area), 0);
    double r = cam.focal * R / sqrt(D * D - R * R);
    cr_assert_float_eq(m[0], cam.cx, 1e-9);
    cr_assert_float_eq(m[1], cam.cy, 1e-9);
    cr_assert_float_eq(q[0], r * r, 1e-9 * r * r);
    cr_assert_float_eq(q[1], 0.0, 1e-9);
    cr_assert_float_eq(area, PI * r * r, 1e-9 * r * r);
    /* a sphere reaching behind the eye plane has no ellipse */
    P = v3_add(cam.eye, v3_scale(cam.forward, 0.5 * R));
    double p2[3] = {P.x, P.y, P.z};
    cr_assert_eq(streak_silhouette(&cam, p2, R, m, q, &area), -1);
}

/* Off-axis the ellipse is shifted outward and stretched; brute-force coverage agrees. */
Test(streak_core, silhouette_off_axis_matches_ray_sampling)
{
    scene s;
    scene_defaults(&s);
    s.camera.width = 120;
    s.camera.height = 90;
    s.camera.fov = 60.0 * PI / 180.0;
    camera_model cam = camera_make(&s.camera);
    /* a ball near the top-left corner of the view */
    vec3 P = v3_add(cam.eye, v3_add(v3_scale(cam.forward, 0.5),
                                    v3_add(v3_scale(cam.right, -0.3), v3_scale(cam.down, -0.2))));
    double t = 0.0;
    synth_add_ball(&s, 3, 1, &t, &P.x, &P.y);
    s.balls[0].keys[0].p = P;
    image_io_image img;
    synth_coverage(&s, 0.0, 0.0, 16, 7, &img);
    const float *c = image_io_find_channel(&img, "cov.3");
    double m0 = 0, mx = 0, my = 0;
    for (int j = 0; j < 90; j++)
        for (int i = 0; i < 120; i++) {
            double a = c[j * 120 + i];
            m0 += a;
            mx += a * (i + 0.5);
            my += a * (j + 0.5);
        }
    mx /= m0;
    my /= m0;
    double p[3] = {P.x, P.y, P.z}, m[2], q[3], area, pc[2] = {0, 0};
    cr_assert_eq(streak_silhouette(&cam, p, SCENE_BALL_RADIUS, m, q, &area), 0);
    camera_project(&cam, P, &pc[0], &pc[1]);
    cr_assert_float_eq(m0, area, 0.003 * area, "area %g vs %g", m0, area);
    cr_assert_float_eq(mx, m[0], 0.02, "centroid x %g vs %g", mx, m[0]);
    cr_assert_float_eq(my, m[1], 0.02, "centroid y %g vs %g", my, m[1]);
    /* outward of the projected centre, i.e. further from the principal point */
    cr_assert_lt(m[0], pc[0] - 0.1);
    cr_assert_lt(m[1], pc[1] - 0.1);
    /* stretched along the radial direction: larger extent in the radial than tangential */
    double rad[2] = {m[0] - cam.cx, m[1] - cam.cy}, l = hypot(rad[0], rad[1]);
    rad[0] /= l;
    rad[1] /= l;
    double er = rad[0] * rad[0] * q[0] + 2 * rad[0] * rad[1] * q[1] + rad[1] * rad[1] * q[2];
    double et = rad[1] * rad[1] * q[0] - 2 * rad[0] * rad[1] * q[1] + rad[0] * rad[0] * q[2];
    cr_assert_gt(er, et * 1.05);
    image_io_free(&img);
    scene_free(&s);
}

Test(streak_core, prediction_follows_the_keyframes)
{
    scene s;
    synth_seed_scene(&s);
    camera_model cam = camera_make(&s.camera);
    streak_options o = streak_default_options();
    o.open = 0.0;
    o.shutter = 0.5;
    streak_prediction *p = malloc(sizeof *p);
    char err[256];
    /* 1 ball: at rest until 0.2 s, then (0,0,R) -> (1.5,0,R) over 1.1 s */
    cr_assert_eq(streak_predict(&s, 1, &o, p, err, sizeof err), 0, "%s", err);
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    camera_project(&cam, v3(0, 0, SCENE_BALL_RADIUS), &x0, &y0);
    camera_project(&cam, v3(1.5 * 0.3 / 1.1, 0, SCENE_BALL_RADIUS), &x1, &y1);
    cr_assert_float_eq(p->geom.start_px[0], x0, 1e-9);
    cr_assert_float_eq(p->geom.start_px[1], y0, 1e-9);
    cr_assert_float_eq(p->geom.end_px[0], x1, 1e-9);
    cr_assert_float_eq(p->geom.end_px[1], y1, 1e-9);
    cr_assert_float_eq(p->geom.length_px, hypot(x1 - x0, y1 - y0), 1e-9);
    cr_assert_float_eq(p->moving_fraction, 0.6, 1e-9);
    cr_assert_eq(p->clipped, 0);
    cr_assert_lt(p->max_deviation, 1e-6);
    /* a static ball */
    cr_assert_eq(streak_predict(&s, 5, &o, p, err, sizeof err), 0, "%s", err);
    cr_assert_eq(p->moving_fraction, 0.0);
    cr_assert_eq(p->geom.length_px, 0.0);
    /* the cue ball enters from the left edge of the frame */
    cr_assert_eq(streak_predict(&s, 0, &o, p, err, sizeof err), 0, "%s", err);
    cr_assert_eq(p->clipped, 1);
    cr_assert_gt(p->t0, 0.0);
    free(p);
    scene_free(&s);
}

/* The seed scene at a shutter of 0.25 s, 64 samples per pixel: the 1 ball is at rest for 80% of
 * the exposure, the cue ball enters from the edge; every conclusive streak within 0.5 px. */
Test(streak_core, seed_scene_streaks_within_half_a_pixel, .timeout = 60)
{
    scene s;
    synth_seed_scene(&s);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.25, 8, 1, &img);
    streak_report *r = tu_streak_analyse(&s, &img, 0.25);
    cr_assert_eq(streak_report_status(r), 0);
    int conclusive = 0;
    for (int i = 0; i < r->pub.nballs; i++) {
        const bs_streak_ball *b = &r->pub.balls[i];
        if (b->verdict != BS_VERDICT_INCONCLUSIVE) {
            conclusive++;
            cr_assert_lt(b->error_px, 0.5, "ball %d: %s", b->ball, b->reason);
        }
    }
    const bs_streak_ball *one = &r->pub.balls[1];
    cr_assert_eq(one->verdict, BS_VERDICT_PASS, "1 ball: %s", one->reason);
    cr_assert(one->moments.applicable && one->profile.applicable);
    cr_assert(one->flags & BS_FLAG_PARTLY_AT_REST);
    cr_assert_float_eq(one->measured.length_px, one->expected.length_px, 0.5);
    /* the cue ball enters from the edge: its start at the moment it is wholly in frame is known
     * only through the plateau height (photometry), so it may be inconclusive but never fails */
    cr_assert_neq(r->pub.balls[0].verdict, BS_VERDICT_FAIL, "cue ball: %s", r->pub.balls[0].reason);
    cr_assert_str_eq(r->pub.balls[0].method, "profile");
    cr_assert_geq(conclusive, 1);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* A ball moving wholly inside the frame at constant velocity, longer than itself: the
 * 50%-of-plateau crossings apply and agree with the moments. */
Test(streak_core, constant_velocity_streak_by_crossings, .timeout = 60)
{
    scene s;
    scene_defaults(&s); /* the seed camera, no balls */
    const double t[2] = {0.0, 0.5}, x[2] = {-0.25, 0.15}, y[2] = {0.05, -0.02};
    synth_add_ball(&s, 0, 2, t, x, y);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.5, 8, 3, &img);
    streak_report *r = tu_streak_analyse(&s, &img, 0.5);
    const bs_streak_ball *b = &r->pub.balls[0];
    cr_assert_eq(b->verdict, BS_VERDICT_PASS, "%s", b->reason);
    cr_assert(b->crossings.applicable && b->moments.applicable && b->profile.applicable);
    cr_assert_lt(b->crossings.error_px, 0.5);
    cr_assert_lt(b->moments.error_px, 0.5);
    cr_assert_lt(b->profile.error_px, 0.5);
    /* every method states an uncertainty, and the most precise one reports */
    cr_assert_gt(b->crossings.uncertainty_px, 0.0);
    cr_assert_gt(b->moments.uncertainty_px, 0.0);
    cr_assert_gt(b->profile.uncertainty_px, 0.0);
    cr_assert_leq(b->uncertainty_px, fmin(b->crossings.uncertainty_px, fmin(b->moments.uncertainty_px, b->profile.uncertainty_px)));
    cr_assert_gt(b->expected.length_px, 100.0);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* The verifier can fail: a 0.5 s exposure checked as if it were 0.25 s, and a trajectory
 * that puts the 1 ball's end 10 cm further. */
Test(streak_core, wrong_shutter_and_wrong_trajectory_fail, .timeout = 60)
{
    scene s;
    synth_seed_scene(&s);
    image_io_image img;
    synth_coverage(&s, 0.0, 0.5, 6, 2, &img);
    streak_report *r = tu_streak_analyse(&s, &img, 0.5);
    cr_assert_eq(streak_report_status(r), 0, "1 ball: %s", r->pub.balls[1].reason);
    free(r);

    r = tu_streak_analyse(&s, &img, 0.25);
    cr_assert_eq(streak_report_status(r), 1);
    cr_assert_eq(r->pub.balls[1].verdict, BS_VERDICT_FAIL);
    free(r);

    s.balls[1].keys[1].p.x = 1.6;
    r = tu_streak_analyse(&s, &img, 0.5);
    cr_assert_eq(streak_report_status(r), 1);
    cr_assert_eq(r->pub.balls[1].verdict, BS_VERDICT_FAIL, "%s", r->pub.balls[1].reason);
    cr_assert_gt(r->pub.balls[1].error_px, 5.0);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

Test(streak_core, bad_input_is_reported)
{
    scene s;
    synth_seed_scene(&s);
    image_io_image img;
    cr_assert_eq(image_io_alloc(&img, 100, 80, 0, NULL, 0), 0);
    streak_options o = streak_default_options();
    streak_report *r = malloc(sizeof *r);
    char err[256];
    cr_assert_eq(streak_analyse(&s, &img, &o, r, err, sizeof err), -1);
    cr_assert_not_null(strstr(err, "100x80"), "%s", err);
    image_io_free(&img);

    /* no coverage channel and no plate: every ball inconclusive, nothing fails, nothing is verified */
    cr_assert_eq(image_io_alloc(&img, 450, 300, 0, NULL, 0), 0);
    cr_assert_eq(streak_analyse(&s, &img, &o, r, err, sizeof err), 0, "%s", err);
    for (int i = 0; i < r->pub.nballs; i++) {
        cr_assert_eq(r->pub.balls[i].verdict, BS_VERDICT_INCONCLUSIVE);
        cr_assert(r->pub.balls[i].flags & BS_FLAG_NOT_FOUND);
    }
    cr_assert_eq(streak_report_status(r), BS_STREAK_NOTHING_VERIFIED);
    free(r);
    image_io_free(&img);
    scene_free(&s);
}

/* A streak a few pixels long seen from straight above, rasterised with 48 x 48 stratified rays
 * per pixel: its moments length must match the trajectory's to a few hundredths of a pixel.
 * Each pixel integrates the coverage over its own unit square, which adds 1/12 px^2 to the
 * measured variance along any axis (Sheppard's correction); left in, it lengthens a streak of
 * L px by about 1/(2L) px, 0.10 px here. One rasterisation scatters the length by about
 * 0.013 px (its random times and positions), so the test takes the mean of six. */
Test(streak_core, short_streak_moments_include_the_pixel_width, .timeout = 60)
{
    scene s;
    scene_defaults(&s);
    s.camera.eye = v3(0, 0, 2.5);
    s.camera.look_at = v3(0, 0, 0);
    s.camera.up = v3(0, 1, 0);
    s.camera.fov = 14.0 * PI / 180.0;
    s.camera.width = 64;
    s.camera.height = 48;
    /* about 78 px per metre at the table: the ball is 4.4 px across and moves 4.8 px */
    const double t[2] = {0.0, 0.5}, x[2] = {-0.03, 0.03}, y[2] = {0.011, 0.003};
    synth_add_ball(&s, 0, 2, t, x, y);
    const int runs = 6;
    double mean = 0, expected = 0;
    for (int k = 0; k < runs; k++) {
        image_io_image img;
        synth_coverage(&s, 0.0, 0.5, 48, 101u + (unsigned)k, &img);
        streak_report *r = tu_streak_analyse(&s, &img, 0.5);
        const bs_streak_ball *b = &r->pub.balls[0];
        cr_assert(b->moments.applicable, "%s", b->reason);
        cr_assert(b->expected.length_px > 4.0 && b->expected.length_px < 6.0, "%.4f px", b->expected.length_px);
        mean += b->moments.length_px / runs;
        expected = b->expected.length_px;
        free(r);
        image_io_free(&img);
    }
    cr_assert_lt(fabs(mean - expected), 0.03, "moments %.4f px (mean of %d), trajectory %.4f px", mean, runs,
                 expected);
    scene_free(&s);
}

/* A ball that barely moves has no length the second moment can tell: on the break at 1/120 s,
 * 4 spp (seed 1), ball 8 moves 0.06 px and its coverage's excess second moment (0.35 px^2 of
 * aliasing and noise) read as a 2.0 +- 0.46 px streak, failing a correct render through the
 * moments cross-check. Below MOMENTS_MIN_LENGTH_PX (2 px) the moments method does not apply; the
 * profile fit still measures the ball, and no ball of the correct render fails. */
Test(streak_core, a_ball_that_barely_moves_is_not_failed_by_its_moments, .timeout = 60)
{
    char *path = tu_top("scenes/break.yaml");
    bs_scene *sc = NULL;
    bs_error e;
    cr_assert_eq(bs_scene_load(path, &sc, &e), BS_OK, "%s", e.message);
    free(path);
    bs_sim_def sd = bs_sim_def_default(sc);
    bs_traj *traj = NULL;
    cr_assert_eq(bs_simulate(sc, &sd, &traj, NULL, &e), BS_OK, "%s", e.message);
    bs_render_def rd = bs_render_def_default(sc);
    rd.traj = traj;
    rd.shutter = 1.0 / 120.0;
    rd.spp = 4;
    rd.seed = 1;
    rd.coverage = 1;
    bs_image img;
    cr_assert_eq(bs_render(sc, &rd, &img, &e), BS_OK, "%s", e.message);
    bs_streak_def kd = bs_streak_def_default(sc);
    kd.traj = traj;
    kd.open = rd.open;
    kd.shutter = rd.shutter;
    bs_streak_report rep;
    cr_assert_eq(bs_measure_streaks(sc, &img, &kd, &rep, &e), BS_OK, "%s", e.message);
    int seen = 0;
    for (int b = 0; b < rep.nballs; b++) {
        const bs_streak_ball *r = &rep.balls[b];
        cr_expect_neq(r->verdict, BS_VERDICT_FAIL, "ball %d: %s", r->ball, r->reason);
        if (r->ball == 8) {
            seen = 1;
            cr_assert_lt(r->expected.length_px, 0.5, "ball 8 was to barely move: %.3f px", r->expected.length_px);
            cr_expect_eq(r->moments.applicable, 0, "the moments measure a %.3f px streak", r->expected.length_px);
            cr_expect(r->profile.applicable, "%s", r->reason);
        }
    }
    cr_expect(seen);
    bs_image_free(&img);
    bs_traj_free(traj);
    bs_scene_free(sc);
}
