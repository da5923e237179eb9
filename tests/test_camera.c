/* test_camera.c — the camera model: frame rate and shutter angle, shutter curves, the rolling
 * shutter, the sensor, presets and the video output; and the streak analyser under each.
 *
 * Expected values come from closed forms, not from earlier output: the inverse CDF of a
 * trapezoid; the exposure angle / 360 / fps; the image speed of a ball on a plane parallel to the
 * image, v = f u / Z, and from it the rolling shutter's shear v readout / H; the variance of a
 * symmetric trapezoid density, (a² + b²) / 6 for plateau and support half-widths a and b; the
 * mean and variance of Poisson and Gaussian noise.
 *
 * The renders are small (at most 240 x 160, 16-64 spp) so that each test takes seconds.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "camera.h"
#include "image_io.h"
#include "sensor.h"
#include "sensor_tone.h"
#include "shutter.h"
#include "streak.h"
#include "testutil.h"

TestSuite(camera, .timeout = 240);

/* An overhead camera 1.5 m above a plain cloth (image x = world x, image y = -world y), ball 1
 * running along x at `speed` m/s through the centre from t = 0 (keys at +-0.6 s), and the extra
 * camera lines given. */
static char *overhead_scene(const char *dir, const char *name, int w, int h, int spp, double speed,
                            const char *camera_extra)
{
    char text[4096];
    snprintf(text, sizeof text,
             "camera:\n  eye: [0, 0, 1.5]\n  look_at: [0, 0, 0]\n  up: [0, 1, 0]\n  fov: 20\n"
             "  width: %d\n  height: %d\n  spp: %d\n%s"
             "table: {kind: cloth}\nballs:\n  - number: 1\n    keyframes:\n"
             "      - {t: -0.6, at: [%.17g, 0.01]}\n      - {t: 0.6, at: [%.17g, 0.01]}\n",
             w, h, spp, camera_extra, -0.6 * speed, 0.6 * speed);
    return tu_write_file(dir, name, text);
}

/* Image speed of the ball of overhead_scene, px/s: f u / Z with Z the depth of its centre. */
static double overhead_speed(int h, double speed)
{
    double f = 0.5 * h / tan(10.0 * PI / 180.0);
    return f * speed / (1.5 - SCENE_BALL_RADIUS);
}

static const bs_streak_ball *ball1(const streak_report *r)
{
    for (int i = 0; i < r->pub.nballs; i++)
        if (r->pub.balls[i].ball == 1) return &r->pub.balls[i];
    cr_assert_fail("ball 1 not in the report");
    return NULL;
}

/* Analyse image path against scene sc with the scene's camera model, then let `tweak` change the
 * options (may be NULL). */
static void analyse(const char *sc, const char *path, const image_io_image *plate, double open,
                    void (*tweak)(streak_options *), streak_report *r)
{
    scene s;
    char err[512];
    cr_assert_eq(scene_load(sc, &s, err, sizeof err), 0, "%s", err);
    image_io_image img;
    cr_assert_eq(image_io_read(path, &img, err, sizeof err), 0, "%s", err);
    streak_options o = streak_default_options();
    o.open = open;
    o.shutter = s.camera.shutter;
    o.curve = s.camera.curve;
    o.rolling = s.camera.rolling;
    o.plate = plate;
    if (tweak) tweak(&o);
    cr_assert_eq(streak_analyse(&s, &img, &o, r, err, sizeof err), 0, "%s", err);
    image_io_free(&img);
    scene_free(&s);
}

/* ---- the shutter curve ------------------------------------------------------------------- */

/* The inverse CDF of a trapezoid with ramps a (open) and b (close) over S: mass M = S - (a + b) / 2;
 * in the opening ramp W(tau) = tau^2 / (2 a M), so tau = sqrt(2 a M u); in the plateau
 * tau = u M + a / 2; in the closing ramp S - tau = sqrt(2 b M (1 - u)). */
Test(camera, trapezoid_inverse_cdf_closed_form)
{
    const double S = 0.02, a = 0.004, b = 0.006, M = S - 0.5 * (a + b);
    shutter_curve c = {.kind = BS_SHUTTER_TRAPEZOID, .ramp_open = a, .ramp_close = b};
    shutter_map m;
    char err[256];
    cr_assert_eq(shutter_map_make(&c, S, &m, err, sizeof err), 0, "%s", err);
    double prev = -1.0;
    for (int k = 0; k < 1000; k++) {
        double u = (k + 0.5) / 1000.0, want;
        if (u < 0.5 * a / M)
            want = sqrt(2.0 * a * M * u);
        else if (u <= 1.0 - 0.5 * b / M)
            want = u * M + 0.5 * a;
        else
            want = S - sqrt(2.0 * b * M * (1.0 - u));
        double got = shutter_map_time(&m, u);
        cr_assert_float_eq(got, want, 1e-12, "u = %g: %.15g vs %.15g", u, got, want);
        cr_assert_gt(got, prev, "not monotone at u = %g", u); /* strata stay strata */
        prev = got;
        /* the density is w / M */
        double w = want < a ? want / a : want > S - b ? (S - want) / b : 1.0;
        cr_assert_float_eq(shutter_map_density(&m, want), w / M, 1e-9);
    }
    /* the box is exactly u S */
    shutter_curve box = {.kind = BS_SHUTTER_BOX};
    cr_assert_eq(shutter_map_make(&box, S, &m, err, sizeof err), 0);
    for (int k = 0; k < 100; k++) cr_assert(shutter_map_time(&m, k / 100.0) == (k / 100.0) * S);
    /* ramps longer than the exposure do not fit */
    c.ramp_open = 0.015;
    cr_assert_neq(shutter_map_make(&c, S, &m, err, sizeof err), 0);
    cr_assert(strstr(err, "longer than the exposure"), "%s", err);
}

/* ---- scene keys -------------------------------------------------------------------------- */

static void scene_error(const char *camera_lines, const char *want_pos, const char *want_text)
{
    char *dir = tu_tempdir();
    char text[2048];
    snprintf(text, sizeof text, "camera:\n%s", camera_lines);
    char *p = tu_write_file(dir, "bad.yaml", text);
    scene s;
    char err[512];
    cr_assert_neq(scene_load(p, &s, err, sizeof err), 0, "accepted:\n%s", camera_lines);
    char pos[600];
    snprintf(pos, sizeof pos, "%s:%s:", p, want_pos);
    cr_assert(strstr(err, pos) == err, "'%s' does not start with %s", err, pos);
    cr_assert(strstr(err, want_text), "'%s' lacks '%s'", err, want_text);
    free(p);
    free(dir);
}

Test(camera, keys_ranges_and_errors)
{
    char *dir = tu_tempdir();
    char *p = tu_write_file(dir, "ok.yaml",
                            "camera:\n  fps: 24\n  shutter_angle: 172.8\n"
                            "  shutter_curve: [[0, 0], [0.002, 1], [0.006, 1], [0.0072, 0]]\n"
                            "  rolling_shutter: {readout: 0.02, direction: bottom_to_top}\n");
    scene s;
    char err[512];
    cr_assert_eq(scene_load(p, &s, err, sizeof err), 0, "%s", err);
    cr_assert_float_eq(s.camera.shutter, 172.8 / 360.0 / 24.0, 1e-15);
    cr_assert_eq(s.camera.curve.kind, BS_SHUTTER_POINTS);
    cr_assert_eq(s.camera.curve.npoints, 4);
    cr_assert_float_eq(s.camera.rolling.readout, 0.02, 0);
    cr_assert_eq(s.camera.rolling.direction, BS_READOUT_BOTTOM_TO_TOP);
    scene_free(&s);
    free(p);
    free(dir);

    /* whole frame rates give the correctly rounded exposure: the double of 1/60 s, of 0.02 s */
    cr_assert(scene_shutter_from_angle(180.0, 30.0) == 1.0 / 60.0);
    cr_assert(scene_shutter_from_angle(180.0, 25.0) == 0.02);
    cr_assert(scene_shutter_from_angle(360.0, 24.0) == 1.0 / 24.0);

    scene_error("  shutter_angle: 180\n", "2:18", "needs camera.fps");
    scene_error("  fps: 30\n  shutter: 0.01\n  shutter_angle: 180\n", "4:18", "not both");
    scene_error("  fps: 30\n  shutter_angle: 400\n", "3:18", "(0, 360]");
    scene_error("  fps: 0\n", "2:8", "(0, 100000]");
    scene_error("  shutter: 0.01\n  shutter_curve: {open: 0.006, close: 0.006}\n", "3:19", "longer than the exposure");
    scene_error("  shutter_curve: [[0, 1], [0.2, 1], [0.1, 0]]\n", "2:38", "strictly increasing");
    scene_error("  shutter_curve: [[0, 1], [0.2, -1]]\n", "2:28", "negative");
    scene_error("  shutter_curve: {open: 0.1, shut: 0.1}\n", "2:30", "unknown key 'shut'");
    scene_error("  rolling_shutter: {readout: 2}\n", "2:30", "[0, 1]");
    scene_error("  rolling_shutter: {readout: 0.01, direction: left_to_right}\n", "2:47", "top_to_bottom");
    scene_error("  preset: tv\n", "2:11", "broadcast");
    scene_error("  sensor: {read_noise: -1}\n", "2:24", "[0, 10000]");
    scene_error("  sensor: {quality: 101}\n", "2:21", "[1, 100]");
    scene_error("  sensor: {tone: log}\n", "2:18", "srgb, aces");
}

/* (d) fps + shutter angle give the exposure angle / 360 / fps: the same bits as the exposure in
 * seconds, frame by frame (--frames opens frame i at open + i / fps); a trapezoid and the same
 * trapezoid written as points are the same curve. */
Test(camera, shutter_angle_and_seconds_render_the_same_bits)
{
    char *dir = tu_tempdir();
    char extra[256];
    snprintf(extra, sizeof extra, "  fps: 30\n  shutter_angle: 180\n  shutter_open: -0.05\n");
    char *a = overhead_scene(dir, "angle.yaml", 96, 64, 16, 2.0, extra);
    snprintf(extra, sizeof extra, "  fps: 30\n  shutter: %.17g\n  shutter_open: -0.05\n", 1.0 / 60.0);
    char *b = overhead_scene(dir, "seconds.yaml", 96, 64, 16, 2.0, extra);
    char args[2048];
    snprintf(args, sizeof args, "%s -o %s/a-%%d.exr --frames 3 --aov coverage -q", a, dir);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/b-%%d.exr --frames 3 --aov coverage -q", b, dir);
    tu_render_ok(args);
    /* the angle on the command line, at the scene's fps */
    snprintf(args, sizeof args, "%s -o %s/c-%%d.exr --frames 3 --aov coverage --shutter-angle 180 -q", b, dir);
    tu_render_ok(args);
    for (int f = 0; f < 3; f++) {
        char pa[512], pb[512], pc[512];
        snprintf(pa, sizeof pa, "%s/a-%d.exr", dir, f);
        snprintf(pb, sizeof pb, "%s/b-%d.exr", dir, f);
        snprintf(pc, sizeof pc, "%s/c-%d.exr", dir, f);
        cr_assert(tu_same_bytes(pa, pb), "frame %d: 180 degrees at 30 fps differs from 1/60 s", f);
        cr_assert(tu_same_bytes(pa, pc), "frame %d: --shutter-angle 180 differs from camera.shutter_angle", f);
    }
    /* the frames differ (the ball moves 6.7 cm between them) */
    char p0[512], p1[512];
    snprintf(p0, sizeof p0, "%s/a-0.exr", dir);
    snprintf(p1, sizeof p1, "%s/a-1.exr", dir);
    cr_assert(!tu_same_bytes(p0, p1));

    /* a trapezoid and its points */
    snprintf(extra, sizeof extra, "  shutter: 0.02\n  shutter_curve: {open: 0.005, close: 0.005}\n");
    char *t = overhead_scene(dir, "trap.yaml", 96, 64, 16, 2.0, extra);
    snprintf(extra, sizeof extra, "  shutter: 0.02\n  shutter_curve: [[0, 0], [0.005, 1], [0.015, 1], [0.02, 0]]\n");
    char *q = overhead_scene(dir, "points.yaml", 96, 64, 16, 2.0, extra);
    snprintf(args, sizeof args, "%s -o %s/t.exr -q", t, dir);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/q.exr -q", q, dir);
    tu_render_ok(args);
    snprintf(p0, sizeof p0, "%s/t.exr", dir);
    snprintf(p1, sizeof p1, "%s/q.exr", dir);
    cr_assert(tu_same_bytes(p0, p1), "the trapezoid and its points render differently");
    free(a);
    free(b);
    free(t);
    free(q);
    free(dir);
}

/* ---- (a) the rolling shutter ------------------------------------------------------------- */

static double g_readout;
static void set_readout(streak_options *o) { o->rolling.readout = g_readout; }

/* A ball crossing the frame along x under a rolling shutter (30 ms readout, top to bottom): the
 * streak is sheared by v readout / H per row, v = f u / Z. The analyser predicts that shear,
 * measures it within 3 sigma, passes the streak; analysed with a wrong readout it fails. */
Test(camera, rolling_shutter_shear_matches_closed_form)
{
    char *dir = tu_tempdir();
    const int W = 240, H = 160;
    const double u = 6.0, readout = 0.03;
    char extra[256];
    snprintf(extra, sizeof extra, "  shutter: 0.01\n  rolling_shutter: {readout: %g, direction: top_to_bottom}\n",
             readout);
    char *sc = overhead_scene(dir, "rs.yaml", W, H, 64, u, extra);
    char args[2048];
    /* opened so that the ball's row (the middle) is exposed around t = 0 */
    const double open = -0.5 * readout - 0.005;
    snprintf(args, sizeof args, "%s -o %s/rs.exr --aov coverage --open %.17g -q", sc, dir, open);
    tu_render_ok(args);
    char path[512];
    snprintf(path, sizeof path, "%s/rs.exr", dir);
    streak_report *r = malloc(sizeof *r);
    analyse(sc, path, NULL, open, NULL, r);
    const bs_streak_ball *b = ball1(r);
    const streak_ball_shear *sh = &r->shear[b - r->pub.balls];
    const double shear = overhead_speed(H, u) * readout / H; /* px per row */
    cr_assert(sh->fit.applicable, "%s", b->reason);
    cr_assert_float_eq(sh->expected, shear, 1e-3 * shear, "predicted shear %g, closed form %g",
                       sh->expected, shear);
    const double sig = sh->fit.uncertainty_px / (0.5 * 17.0); /* px/px: sigma at the edge over about half the diameter */
    cr_assert_lt(fabs(sh->measured - shear), 3.0 * sig + 0.01, "measured shear %g vs %g (sigma %g)",
                 sh->measured, shear, sig);
    cr_assert_gt(shear, 10.0 * sig, "the shear is not resolved (%g vs sigma %g)", shear, sig);
    cr_assert_eq(b->verdict, BS_VERDICT_PASS, "%s", b->reason);
    /* a global-shutter model and a readout off by a third both fail */
    const double wrong[2] = {0.0, readout * 4.0 / 3.0};
    for (int k = 0; k < 2; k++) {
        g_readout = wrong[k];
        analyse(sc, path, NULL, open, set_readout, r);
        cr_assert_eq(ball1(r)->verdict, BS_VERDICT_FAIL, "readout %g: %s", wrong[k], ball1(r)->reason);
    }
    /* the shear check alone: a readout off by a third, with the rows' times shifted so that the
     * ball's own row (y = H/2 - f 0.01 / Z) is on time, still fails on the shear */
    g_readout = readout * 4.0 / 3.0;
    const double yc = 0.5 * H - overhead_speed(H, 1.0) * 0.01;
    analyse(sc, path, NULL, open - (g_readout - readout) * (yc - 0.5) / H, set_readout, r);
    b = ball1(r);
    sh = &r->shear[b - r->pub.balls];
    cr_assert_eq(b->verdict, BS_VERDICT_FAIL, "%s", b->reason);
    cr_assert_gt(sh->fit.error_px, 0.5 + 3.0 * sh->fit.uncertainty_px, "shear off by %g +- %g px", sh->fit.error_px,
                 sh->fit.uncertainty_px);
    cr_assert_leq(b->profile.error_px, 0.5 + 3.0 * b->profile.uncertainty_px, "the profile should not see it: %g +- %g",
                  b->profile.error_px, b->profile.uncertainty_px);
    free(r);
    free(sc);
    free(dir);
}

/* The same crossing read out from the bottom up (issue 22: only top_to_bottom was ever rendered,
 * so nothing compared the renderer's row times, rolling_row_offset, with the analyser's,
 * rolling_line). Row j opens readout (H - 1 - j) / H after row 0's time: the shear is the opposite
 * of the top-down one, -v readout / H px per row; the analyser predicts and passes it, and the
 * same frame analysed as top_to_bottom fails. Both row clocks against that closed form too. */
static void top_down(streak_options *o) { o->rolling.direction = BS_READOUT_TOP_TO_BOTTOM; }

Test(camera, rolling_shutter_bottom_to_top_shear_matches_closed_form)
{
    for (int d = 0; d < 2; d++) {
        const int Hr = 160;
        rolling_shutter rs = {.readout = 0.03, .direction = d ? BS_READOUT_BOTTOM_TO_TOP : BS_READOUT_TOP_TO_BOTTOM};
        double a, b;
        rolling_line(&rs, Hr, &a, &b);
        for (int j = 0; j < Hr; j++) {
            const double want = 0.03 * (d ? Hr - 1 - j : j) / Hr;
            cr_assert_float_eq(rolling_row_offset(&rs, j, Hr), want, 1e-15, "renderer, row %d", j);
            cr_assert_float_eq(a + b * (j + 0.5), want, 1e-15, "analyser, row %d", j);
        }
    }
    char *dir = tu_tempdir();
    const int W = 240, H = 160;
    const double u = 6.0, readout = 0.03;
    char extra[256];
    snprintf(extra, sizeof extra, "  shutter: 0.01\n  rolling_shutter: {readout: %g, direction: bottom_to_top}\n",
             readout);
    char *sc = overhead_scene(dir, "rs.yaml", W, H, 64, u, extra);
    char args[2048];
    const double open = -0.5 * readout - 0.005;
    snprintf(args, sizeof args, "%s -o %s/rs.exr --aov coverage --open %.17g -q", sc, dir, open);
    tu_render_ok(args);
    char path[512];
    snprintf(path, sizeof path, "%s/rs.exr", dir);
    streak_report *r = malloc(sizeof *r);
    analyse(sc, path, NULL, open, NULL, r);
    const bs_streak_ball *b = ball1(r);
    const streak_ball_shear *sh = &r->shear[b - r->pub.balls];
    const double shear = -overhead_speed(H, u) * readout / H; /* px per row */
    cr_assert(sh->fit.applicable, "%s", b->reason);
    cr_assert_float_eq(sh->expected, shear, 1e-3 * fabs(shear), "predicted shear %g, closed form %g",
                       sh->expected, shear);
    const double sig = sh->fit.uncertainty_px / (0.5 * 17.0);
    cr_assert_lt(fabs(sh->measured - shear), 3.0 * sig + 0.01, "measured shear %g vs %g (sigma %g)",
                 sh->measured, shear, sig);
    cr_assert_eq(b->verdict, BS_VERDICT_PASS, "%s", b->reason);
    analyse(sc, path, NULL, open, top_down, r);
    cr_assert_eq(ball1(r)->verdict, BS_VERDICT_FAIL, "read as top_to_bottom: %s", ball1(r)->reason);
    free(r);
    free(sc);
    free(dir);
}

/* ---- (b) a trapezoid shutter --------------------------------------------------------------- */

static void box_model(streak_options *o) { o->curve.kind = BS_SHUTTER_BOX; }

/* Over an exposure S with ramps r at both ends the centre's positions along the path have the
 * variance v^2 ((S/2)^2 + (S/2 - r)^2) / 6 instead of v^2 S^2 / 12: the ramps, measured as the
 * difference of the second moments of a trapezoid and a box render (the silhouette's own spread
 * cancels). The trapezoid model measures the streak within 3 sigma; the box model fails on it. */
Test(camera, trapezoid_ramps_measured_box_model_fails)
{
    char *dir = tu_tempdir();
    const int W = 240, H = 160;
    const double u = 4.0, S = 0.08, ramp = 0.03;
    char extra[256];
    snprintf(extra, sizeof extra, "  shutter: %g\n  shutter_open: %g\n  shutter_curve: {open: %g, close: %g}\n", S,
             -0.5 * S, ramp, ramp);
    char *tz = overhead_scene(dir, "tz.yaml", W, H, 64, u, extra);
    snprintf(extra, sizeof extra, "  shutter: %g\n  shutter_open: %g\n", S, -0.5 * S);
    char *bx = overhead_scene(dir, "box.yaml", W, H, 64, u, extra);
    char args[2048];
    snprintf(args, sizeof args, "%s -o %s/tz.exr --aov coverage -q", tz, dir);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/box.exr --aov coverage -q", bx, dir);
    tu_render_ok(args);
    char pt[512], pb[512];
    snprintf(pt, sizeof pt, "%s/tz.exr", dir);
    snprintf(pb, sizeof pb, "%s/box.exr", dir);
    streak_report *rt = malloc(sizeof *rt), *rb = malloc(sizeof *rb);
    analyse(tz, pt, NULL, -0.5 * S, NULL, rt);
    analyse(bx, pb, NULL, -0.5 * S, NULL, rb);
    const double v = overhead_speed(H, u);
    const double var_tz = (0.25 * S * S + (0.5 * S - ramp) * (0.5 * S - ramp)) / 6.0, var_box = S * S / 12.0;
    const double want = v * v * (var_tz - var_box); /* px^2, negative: the ramps pull the mass inwards */
    const double got = ball1(rt)->measured.cov_px2[0] - ball1(rb)->measured.cov_px2[0];
    cr_assert_float_eq(got, want, 0.03 * fabs(want), "second-moment difference %g px^2, closed form %g", got, want);
    /* soft ends fix the streak less well than hard ones: within 3 sigma, not necessarily a pass */
    cr_assert_neq(ball1(rt)->verdict, BS_VERDICT_FAIL, "%s", ball1(rt)->reason);
    cr_assert_leq(ball1(rt)->error_px, 3.0 * ball1(rt)->uncertainty_px, "%s", ball1(rt)->reason);
    cr_assert_eq(ball1(rb)->verdict, BS_VERDICT_PASS, "%s", ball1(rb)->reason);
    analyse(tz, pt, NULL, -0.5 * S, box_model, rt);
    cr_assert_eq(ball1(rt)->verdict, BS_VERDICT_FAIL, "the box model passed a trapezoid exposure: %s", ball1(rt)->reason);
    free(rt);
    free(rb);
    free(tz);
    free(bx);
    free(dir);
}

/* ---- (c) noisy JPEG frames through the clean plate ----------------------------------------- */

static double g_angle;
static void set_angle(streak_options *o) { o->shutter = scene_shutter_from_angle(g_angle, 30.0); }

/* Frames of a 30 fps, 180 degree video with a noisy sensor (shot noise for 400 electrons at a
 * value of 1, 5 electrons of read noise), written as JPEG at quality 85 beside the .mp4, against
 * a noise-free plate (the mean of the same sensor): the ball's start, end and length are within
 * 3 sigma of the projection; checked as a 90 degree shutter the streak fails. */
Test(camera, noisy_jpeg_video_frames_through_the_plate)
{
    char *dir = tu_tempdir();
    const int W = 240, H = 160;
    char extra[512];
    snprintf(extra, sizeof extra,
             "  fps: 30\n  shutter_angle: 180\n  shutter_open: -0.0083333333333333332\n"
             "  sensor: {electrons: 400, read_noise: 5, quality: 85, seed: 7}\n");
    char *sc = overhead_scene(dir, "v.yaml", W, H, 64, 4.0, extra);
    char args[2048];
    snprintf(args, sizeof args, "%s -o %s/f-%%d.jpg -o %s/v.mp4 --frames 2 -q", sc, dir, dir);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/p-%%d.png --frames 2 --clean-plate --no-sensor -q", sc, dir);
    tu_render_ok(args);
    char img[512], plate[512], mp4[512];
    snprintf(mp4, sizeof mp4, "%s/v.mp4", dir);
    cr_assert(tu_exists(mp4));
    for (int f = 0; f < 2; f++) {
        snprintf(img, sizeof img, "%s/f-%d.jpg", dir, f);
        snprintf(plate, sizeof plate, "%s/p-%d.png", dir, f);
        image_io_image pl;
        char err[512];
        cr_assert_eq(image_io_read(plate, &pl, err, sizeof err), 0, "%s", err);
        streak_report *r = malloc(sizeof *r);
        const double open = -1.0 / 120.0 + f / 30.0;
        analyse(sc, img, &pl, open, NULL, r);
        const bs_streak_ball *b = ball1(r);
        cr_assert(streak_from_plate(b) && b->profile.applicable, "%s", b->reason);
        /* the projection at open and close (the ball crosses y = 0.01 m at 4 m/s) */
        double f_px = 0.5 * H / tan(10.0 * PI / 180.0), z = 1.5 - SCENE_BALL_RADIUS;
        double xs = 0.5 * W + f_px * 4.0 * open / z, xe = 0.5 * W + f_px * 4.0 * (open + 1.0 / 60.0) / z;
        cr_assert_leq(fabs(b->measured.start_px[0] - xs), 3.0 * b->uncertainty_px, "frame %d: start %g vs %g +- %g", f,
                      b->measured.start_px[0], xs, b->uncertainty_px);
        cr_assert_leq(fabs(b->measured.end_px[0] - xe), 3.0 * b->uncertainty_px, "frame %d: end %g vs %g +- %g", f,
                      b->measured.end_px[0], xe, b->uncertainty_px);
        cr_assert_leq(fabs(b->measured.length_px - (xe - xs)), 3.0 * b->uncertainty_px, "frame %d", f);
        cr_assert_neq(b->verdict, BS_VERDICT_FAIL, "frame %d: %s", f, b->reason);
        g_angle = 90.0;
        analyse(sc, img, &pl, open, set_angle, r);
        cr_assert_eq(ball1(r)->verdict, BS_VERDICT_FAIL, "frame %d checked at 90 degrees: %s", f, ball1(r)->reason);
        free(r);
        image_io_free(&pl);
    }
    free(sc);
    free(dir);
}

/* ---- the sensor through the program (issue 22's surviving mutants) --------------------------- */

static int read_codes(const char *path, image_io_image *img)
{
    char err[512];
    return image_io_read(path, img, err, sizeof err);
}

static double srgb_oetf(double v) /* IEC 61966-2-1, written again */
{
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

/* Two frames of a still scene through a noisy sensor: the same light, other noise (the noise is
 * keyed by the frame's time: a key that ignored it gave both frames the same noise and nothing
 * noticed); a rerun gives the same bytes. */
Test(camera, sensor_noise_differs_between_frames_of_a_still_scene)
{
    char *dir = tu_tempdir();
    char *sc = overhead_scene(dir, "still.yaml", 48, 32, 4, 0.0, "  sensor: {electrons: 200, seed: 5}\n");
    char args[2048], a[512], b[512], c[512];
    snprintf(args, sizeof args, "%s -o %s/f-%%d.png --frames 2 --fps 30 -q", sc, dir);
    tu_render_ok(args);
    snprintf(a, sizeof a, "%s/f-0.png", dir);
    snprintf(b, sizeof b, "%s/f-1.png", dir);
    snprintf(args, sizeof args, "%s -o %s/g-%%d.png --frames 1 --fps 30 -q", sc, dir);
    tu_render_ok(args);
    snprintf(c, sizeof c, "%s/g-0.png", dir);
    cr_expect(tu_same_bytes(a, c), "a rerun of frame 0 gives other bytes");
    image_io_image i0, i1;
    cr_assert_eq(read_codes(a, &i0), 0);
    cr_assert_eq(read_codes(b, &i1), 0);
    size_t n = 3 * 48 * 32, differ = 0;
    for (size_t k = 0; k < n; k++) differ += i0.rgb[k] != i1.rgb[k];
    /* shot noise of 200 electrons: nearly every lit value differs between independent draws */
    cr_expect_gt(differ, n / 4, "only %zu of %zu values differ between the two frames' noise", differ, n);
    image_io_free(&i0);
    image_io_free(&i1);
    free(sc);
    free(dir);
}

/* camera.sensor.tone: aces without noise: every 8-bit code is round(255 sRGB(f(0.6 v))), f
 * Narkowicz's fit written again here, v the linear render (gain 1, exposure 0), to 1 code; it
 * differs from the plain sRGB encoding, which a developer ignoring the tone would write. */
Test(camera, sensor_tone_aces_against_an_independent_curve)
{
    char *dir = tu_tempdir();
    char *sc = overhead_scene(dir, "aces.yaml", 48, 32, 4, 0.0,
                              "  sensor: {noise: false, tone: aces, electrons: 1000, full_well: 10000000}\n");
    char args[2048], png[512], exr[512];
    snprintf(args, sizeof args, "%s -o %s/t.png -o %s/t.exr -q", sc, dir, dir);
    tu_render_ok(args);
    snprintf(png, sizeof png, "%s/t.png", dir);
    snprintf(exr, sizeof exr, "%s/t.exr", dir);
    image_io_image p, e;
    cr_assert_eq(read_codes(png, &p), 0);
    cr_assert_eq(read_codes(exr, &e), 0);
    size_t n = 3 * 48 * 32, other = 0;
    for (size_t k = 0; k < n; k++) {
        const double v = e.rgb[k] > 0 ? (double)e.rgb[k] : 0.0, x = 0.6 * v;
        double t = x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14);
        t = t < 1.0 ? t : 1.0;
        const long want = lround(255.0 * srgb_oetf(t)), plain = lround(255.0 * srgb_oetf(v < 1.0 ? v : 1.0));
        const long got = lround(255.0 * srgb_oetf(p.rgb[k])); /* the file's code (decoded exactly) */
        cr_assert_leq(labs(got - want), 1, "value %zu: code %ld, ACES gives %ld (linear %g)", k, got, want, v);
        other += labs(plain - want) > 2;
    }
    cr_expect_gt(other, n / 4, "the test image does not tell ACES from sRGB (%zu of %zu)", other, n);
    image_io_free(&p);
    image_io_free(&e);
    free(sc);
    free(dir);
}

/* ---- the sensor ------------------------------------------------------------------------------ */

/* A flat field: the electrons' mean and variance are those of Poisson(lambda) plus a Gaussian of
 * the read noise (mean lambda, variance lambda + sigma_r^2), within 4 standard errors; with
 * lambda = 3.7 the fraction of zeros is e^-lambda. The same seed gives the same bytes. */
Test(camera, sensor_noise_statistics_flat_field)
{
    const int W = 200, H = 200;
    const size_t n = (size_t)W * (size_t)H * 3;
    const double nd = (double)n; /* exact: n < 2^53 */
    float *rgb = malloc(n * sizeof *rgb), *lin = malloc(n * sizeof *lin);
    uint8_t *o8 = malloc(n), *o8b = malloc(n);
    struct {
        double lambda, read;
    } cases[3] = {{3.7, 0.0}, {250.0, 0.0}, {400.0, 50.0}};
    for (int c = 0; c < 3; c++) {
        scene_sensor z = {.enabled = 1, .electrons = 1000.0, .full_well = 1e6, .read_noise = cases[c].read,
                          .gain = 1.0, .tone = SCENE_TONE_SRGB, .quality = 95, .seed = 3, .noise = 1};
        for (size_t i = 0; i < n; i++) rgb[i] = (float)(cases[c].lambda / z.electrons);
        sensor_develop(&z, rgb, W, H, 42, o8, lin);
        double lam = (double)rgb[0] * z.electrons; /* the float's own value */
        double s = 0, s2 = 0, zeros = 0;
        for (size_t i = 0; i < n; i++) {
            double e = (double)lin[i] * z.electrons / z.gain;
            s += e;
            s2 += e * e;
            zeros += lin[i] == 0.0f;
        }
        double mean = s / nd, var = s2 / nd - mean * mean, want_var = lam + cases[c].read * cases[c].read;
        double se_mean = sqrt(want_var / nd);
        /* var of the sample variance: (mu4 - sigma^4) / n, mu4 = lam (1 + 3 lam) + Gaussian terms */
        double mu4 = lam * (1.0 + 3.0 * lam) + 6.0 * lam * cases[c].read * cases[c].read +
                     3.0 * pow(cases[c].read, 4);
        double se_var = sqrt((mu4 - want_var * want_var) / nd);
        cr_assert_lt(fabs(mean - lam), 4.0 * se_mean, "lambda %g: mean %g", lam, mean);
        cr_assert_lt(fabs(var - want_var), 4.0 * se_var, "lambda %g, read %g: variance %g vs %g (se %g)", lam,
                     cases[c].read, var, want_var, se_var);
        if (c == 0) {
            double p0 = exp(-lam), se0 = sqrt(p0 * (1 - p0) / nd);
            cr_assert_lt(fabs(zeros / nd - p0), 4.0 * se0, "P(0) %g vs %g", zeros / nd, p0);
        }
        sensor_develop(&z, rgb, W, H, 42, o8b, NULL);
        cr_assert(memcmp(o8, o8b, n) == 0, "not deterministic");
        sensor_develop(&z, rgb, W, H, 43, o8b, NULL);
        cr_assert(memcmp(o8, o8b, n) != 0, "another frame key gives the same noise");
    }
    /* without noise, sRGB, gain 1: the sensor is the plain 8-bit encoding */
    scene_sensor q = {.enabled = 1, .electrons = 1000.0, .full_well = 1e6, .gain = 1.0, .tone = SCENE_TONE_SRGB,
                      .noise = 0};
    for (size_t i = 0; i < n; i++) rgb[i] = (float)i / (float)n;
    sensor_develop(&q, rgb, W, H, 1, o8, NULL);
    sensor_plain8(rgb, W, H, o8b);
    cr_assert(memcmp(o8, o8b, n) == 0);
    /* the ACES fit: f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14) at x = 0.6 v */
    double x = 0.6 * 1.0;
    cr_assert_float_eq(sensor_tone(SCENE_TONE_ACES, 1.0), x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 1e-15);
    cr_assert_lt(sensor_tone(SCENE_TONE_ACES, 100.0), 1.0 + 1e-12);
    free(rgb);
    free(lin);
    free(o8);
    free(o8b);
}

/* The tone curve's inverse and slope (common/sensor_tone.h), which the plate forward model takes
 * through the sensor: the inverse returns v with tone(v) = t across [0, 1) for both curves (the
 * ACES fit's quadratic root in both of its forms, t below and above 0.03 / 0.59), and the slope is
 * the curve's central difference; at and beyond the clip the slope is 0. */
Test(camera, sensor_tone_inverse_and_slope)
{
    const scene_tone tones[2] = {SCENE_TONE_SRGB, SCENE_TONE_ACES};
    for (int k = 0; k < 2; k++) {
        for (int i = 1; i < 1000; i++) {
            const double t = i / 1000.0, v = sensor_tone_inverse(tones[k], t);
            cr_assert_float_eq(sensor_tone_curve(tones[k], v), t, 1e-13, "tone %d: t %.3f, v %.17g", k, t, v);
        }
        const double vclip = sensor_tone_inverse(tones[k], 1.0);
        for (int i = 1; i < 400; i++) {
            const double v = vclip * i / 400.0, h = 1e-6 * v;
            const double fd = (sensor_tone_curve(tones[k], v + h) - sensor_tone_curve(tones[k], v - h)) / (2.0 * h);
            cr_assert_float_eq(sensor_tone_slope(tones[k], v), fd, 1e-6 * fmax(1.0, fd), "tone %d: v %.6f", k, v);
        }
        cr_assert_eq(sensor_tone_slope(tones[k], 1.01 * vclip), 0.0, "tone %d: clipped", k);
        cr_assert_eq(sensor_tone_inverse(tones[k], 0.0), 0.0);
    }
    /* the ACES fit below its linear term's sign change: t = 0.01 (x small, the cancelling form) */
    const double x = 0.6 * sensor_tone_inverse(SCENE_TONE_ACES, 0.01);
    cr_assert_float_eq(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.01, 1e-15);
}

/* ---- presets and the video ---------------------------------------------------------------- */

/* The broadcast preset holds the whole table with its rails in the frame, fills it to within 15 %
 * on one side, and an explicit eye wins over the preset's. */
Test(camera, broadcast_preset_frames_the_table)
{
    char *dir = tu_tempdir();
    char *p = tu_write_file(dir, "b.yaml", "camera: {preset: broadcast, width: 480, height: 270}\n");
    scene s;
    char err[512];
    cr_assert_eq(scene_load(p, &s, err, sizeof err), 0, "%s", err);
    camera_model cam = camera_make(&s.camera);
    double X = 0.5 * s.table.length + s.table.cushion_width + s.table.rail_width;
    double Y = 0.5 * s.table.width + s.table.cushion_width + s.table.rail_width;
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
    for (int k = 0; k < 4; k++) {
        double x, y;
        cr_assert(camera_project(&cam, v3(k & 1 ? X : -X, k & 2 ? Y : -Y, 0.0), &x, &y));
        x0 = fmin(x0, x);
        x1 = fmax(x1, x);
        y0 = fmin(y0, y);
        y1 = fmax(y1, y);
    }
    cr_assert(x0 >= 0 && x1 <= 480 && y0 >= 0 && y1 <= 270, "table outside: %g %g %g %g", x0, x1, y0, y1);
    cr_assert((x1 - x0) > 0.85 * 480 || (y1 - y0) > 0.85 * 270, "the table is small in the frame");
    scene_free(&s);
    char *q = tu_write_file(dir, "e.yaml", "camera: {preset: broadcast, eye: [0, -3, 1]}\n");
    cr_assert_eq(scene_load(q, &s, err, sizeof err), 0, "%s", err);
    cr_assert_float_eq(s.camera.eye.y, -3.0, 0);
    scene_free(&s);
    free(p);
    free(q);
    free(dir);
}

/* A rolling shutter reads rows 0..H between t + a and t + a + readout (rolling_line), so the
 * world time at which a ball is seen lies within that readout, give or take one more for a
 * silhouette that reaches into the frame from a centre outside it (camera_ball_time bounds the
 * row to [-H, 2H]). A ball at rest near the plane of an explicit camera projects thousands of
 * rows off its frame; before the bound its time was that many row delays away (0.4 s after the
 * shutter closed on the break seen so). A ball in the frame keeps t + a + b y exactly. */
Test(camera, a_rolling_shutters_ball_time_stays_within_a_readout)
{
    char *dir = tu_tempdir();
    char *p = tu_write_file(dir, "r.yaml",
                            "camera: {eye: [0.25, -0.62, 0.62], look_at: [0.74, 0.03, 0], fov: 13, width: 320, "
                            "height: 180, rolling_shutter: {readout: 0.016666666666666666}}\n"
                            "balls:\n  - {number: 0, at: [-0.9, 0.0]}\n  - {number: 1, at: [0.74, 0.03]}\n");
    scene s;
    char err[512];
    cr_assert_eq(scene_load(p, &s, err, sizeof err), 0, "%s", err);
    camera_model cam = camera_make(&s.camera);
    double ra, rb;
    rolling_line(&s.camera.rolling, cam.height, &ra, &rb);
    const double t = 0.5, readout = s.camera.rolling.readout;
    for (int i = 0; i < 2; i++) {
        vec3 c;
        quat q;
        scene_ball_pose(&s.balls[i], t, &c, &q);
        double x, y;
        cr_assert(camera_project(&cam, c, &x, &y), "ball %d behind the camera", i);
        const double w = camera_ball_time(&cam, ra, rb, &s.balls[i], t);
        if (i == 0) {
            cr_assert(fabs(y) > 10.0 * cam.height, "ball 0 is meant to project far off the frame (y = %g)", y);
            cr_expect(w >= t + ra - readout - 1e-12 && w <= t + ra + 2 * readout + 1e-12,
                      "ball 0 (row %g) seen at %g s, more than a readout from the exposure [%g, %g]", y, w, t + ra,
                      t + ra + readout);
        } else {
            cr_assert(y >= 0 && y <= cam.height, "ball 1 is meant to be in the frame (y = %g)", y);
            cr_expect_float_eq(w, t + ra + rb * y, 1e-12, "ball 1 seen at %g s, not at its row's %g", w, t + ra + rb * y);
        }
    }
    scene_free(&s);
    free(p);
    free(dir);
}

/* A video: an MP4 container ('ftyp' box) from --frames, a GIF with a subimage per frame; an odd
 * size exits 2 before rendering and leaves no file. */
Test(camera, video_output)
{
    char *dir = tu_tempdir();
    char *sc = overhead_scene(dir, "v.yaml", 64, 48, 4, 2.0, "  fps: 30\n  shutter_angle: 180\n");
    char args[2048];
    snprintf(args, sizeof args, "%s -o %s/v.mp4 --frames 3 -q", sc, dir);
    tu_render_ok(args);
    char path[512];
    snprintf(path, sizeof path, "%s/v.mp4", dir);
    FILE *f = fopen(path, "rb");
    cr_assert_not_null(f);
    char head[12] = {0};
    cr_assert_eq(fread(head, 1, 12, f), 12);
    fclose(f);
    cr_assert(memcmp(head + 4, "ftyp", 4) == 0, "not an MP4 file");
    /* an animated GIF: one subimage per frame */
    snprintf(args, sizeof args, "%s -o %s/v.gif --frames 3 -q", sc, dir);
    tu_render_ok(args);
    snprintf(path, sizeof path, "%s/v.gif", dir);
    char cmd[1024], *info = NULL;
    snprintf(cmd, sizeof cmd, "oiiotool --info %s", path);
    cr_assert_eq(tu_run(cmd, &info), 0);
    cr_assert(strstr(info, "3 subimages"), "%s", info);
    free(info);
    char *log = NULL;
    snprintf(args, sizeof args, "%s -o %s/odd.mp4 --frames 2 --size 63x48 -q", sc, dir);
    cr_assert_eq(tu_run_program("breakshot-render", args, &log), 2, "%s", log);
    cr_assert(strstr(log, "even"), "%s", log);
    snprintf(path, sizeof path, "%s/odd.mp4", dir);
    cr_assert(!tu_exists(path));
    free(log);
    free(sc);
    free(dir);
}
