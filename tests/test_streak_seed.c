/* test_streak_seed.c — the analyser on real renders (breakshot-render --aov coverage) of the seed
 * scene at its five shutter times, and of a break-like trajectory given through --traj.
 *
 * The renders are the seed camera at half size (225x150) and 64 samples per pixel, so each takes
 * well under a second (a few in the sanitizer build). Asserted: a pass for every moving streak
 * wholly in the frame, the geometric flag (and no fail) for those that leave it, at rest for the
 * balls that rest, every conclusive streak within 0.5 px, and that the verifier fails on a wrong
 * shutter and on a wrong trajectory.
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "streak.h"
#include "testutil.h"
#include "traj.h"

/* The seed scene with its camera at width x height. */
static char *small_seed_scene(const char *dir, int width, int height)
{
    char *text = tu_read_top("scenes/seed-motion-blur.yaml");
    static char out[16384];
    char *w = strstr(text, "  width: 450\n"), *h = strstr(text, "  height: 300\n");
    cr_assert(w && h && w < h, "seed scene camera lines not found");
    snprintf(out, sizeof out, "%.*s  width: %d\n%.*s  height: %d\n%s", (int)(w - text), text, width,
             (int)(h - (w + 13)), w + 13, height, h + 14);
    free(text);
    return tu_write_file(dir, "seed-small.yaml", out);
}

static void render(const char *scene_path, const char *out, double shutter, const char *extra)
{
    char *bin = tu_program("breakshot-render");
    char cmd[2048], *log = NULL;
    snprintf(cmd, sizeof cmd, "%s %s -o %s --shutter %g --spp 64 --aov coverage -q %s", bin, scene_path, out,
             shutter, extra ? extra : "");
    int rc = tu_run(cmd, &log);
    cr_assert_eq(rc, 0, "%s\n%s", cmd, log ? log : "");
    free(log);
    free(bin);
}

/* Accuracy, asserted for every ball that was measured whatever its verdict (a streak cut by the
 * frame is inconclusive at 0.5 px but still measured): the stated sigma is finite and positive
 * and the actual error (largest of |d start|, |d end|, |d length| against the prediction) within
 * 4 sigma of it, as well as within 0.5 px + 3 sigma (no fail); a pass within 0.5 px at
 * 3 sigma <= 0.5 px. Every moving ball of the seed (0 and 1) is measured at every shutter time
 * (at 64 spp), so this is never vacuous. The balls at rest inconclusive "at rest", their centre
 * within 0.05 px. No fail; the run verified something only if some streak passed. */
static void check_common(const streak_report *r)
{
    int measured = 0, passed = 0, nmoving = 0;
    for (int i = 0; i < r->pub.nballs; i++) {
        const bs_streak_ball *b = &r->pub.balls[i];
        cr_assert_neq(b->verdict, BS_VERDICT_FAIL, "ball %d: %s", b->ball, b->reason);
        const int moving = !(b->flags & BS_FLAG_AT_REST);
        nmoving += moving;
        if (moving && strcmp(b->method, "none") != 0) {
            measured++;
            cr_assert(isfinite(b->error_px) && isfinite(b->uncertainty_px) && b->uncertainty_px > 0, "ball %d: %s", b->ball,
                      b->reason);
            cr_assert_leq(b->error_px, 4.0 * b->uncertainty_px, "ball %d: error %.3f px beyond 4 sigma (%.3f px): %s", b->ball,
                          b->error_px, b->uncertainty_px, b->reason);
            cr_assert_leq(b->error_px, 0.5 + 3.0 * b->uncertainty_px, "ball %d: %s", b->ball, b->reason);
            cr_assert_float_eq(b->measured.length_px, b->expected.length_px, 0.5 + 3.0 * b->uncertainty_px, "ball %d", b->ball);
        }
        if (b->verdict == BS_VERDICT_PASS) {
            passed++;
            cr_assert_leq(b->error_px, 0.5, "ball %d: %s", b->ball, b->reason);
            cr_assert_leq(3.0 * b->uncertainty_px, 0.5, "ball %d: %s", b->ball, b->reason);
            cr_assert_float_eq(b->measured.length_px, b->expected.length_px, 0.5, "ball %d", b->ball);
        }
        if (b->ball >= 2) {
            cr_assert_eq(b->verdict, BS_VERDICT_INCONCLUSIVE, "ball %d: %s", b->ball, b->reason);
            cr_assert(b->flags & BS_FLAG_AT_REST, "ball %d: %s", b->ball, b->reason);
            cr_assert_lt(b->error_px, 0.05, "ball %d position: %s", b->ball, b->reason);
        }
    }
    cr_assert_eq(measured, nmoving, "every moving ball measured");
    cr_assert_geq(nmoving, 1);
    cr_assert_eq(streak_report_status(r), passed ? BS_STREAK_VERIFIED : BS_STREAK_NOTHING_VERIFIED);
}

static void expect(const streak_report *r, int ball, bs_verdict v, unsigned flag)
{
    const bs_streak_ball *b = tu_streak_ball(r, ball);
    cr_assert_eq(b->verdict, v, "ball %d: %s %s", ball, streak_verdict_name(b->verdict), b->reason);
    if (flag) cr_assert(b->flags & flag, "ball %d: flag %s missing: %s", ball, streak_flag_name(flag), b->reason);
}

/* A streak that leaves the frame is fixed only photometrically, by the plateau height of what is
 * visible: whether that reaches 0.5 px at 3 sigma depends on the noise, not on geometry. Asserted:
 * the geometric flag, and no fail (check_common: a pass must also be within 0.5 px). */
static void expect_clipped(const streak_report *r, int ball)
{
    const bs_streak_ball *b = tu_streak_ball(r, ball);
    cr_assert(b->flags & BS_FLAG_LEAVES_FRAME, "ball %d: flag leaves_frame missing: %s", ball, b->reason);
    cr_assert_neq(b->verdict, BS_VERDICT_FAIL, "ball %d: %s", ball, b->reason);
}

typedef struct {
    char *dir, *scene_path, *image;
    scene s;
    image_io_image img;
} seed_case;

static void seed_open(seed_case *c, double shutter)
{
    c->dir = tu_tempdir();
    c->scene_path = small_seed_scene(c->dir, 225, 150);
    c->image = malloc(strlen(c->dir) + 32);
    sprintf(c->image, "%s/seed.exr", c->dir);
    render(c->scene_path, c->image, shutter, NULL);
    char err[512];
    cr_assert_eq(scene_load(c->scene_path, &c->s, err, sizeof err), 0, "%s", err);
    cr_assert_eq(image_io_read(c->image, &c->img, err, sizeof err), 0, "%s", err);
}

static void seed_close(seed_case *c)
{
    image_io_free(&c->img);
    scene_free(&c->s);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf %s", c->dir);
    if (tu_run(cmd, NULL) != 0) cr_log_warn("could not remove %s", c->dir);
    free(c->image);
    free(c->scene_path);
    free(c->dir);
}

TestSuite(streak_seed, .timeout = 120);

/* 0.1 s: the cue ball enters from the left edge and moves throughout; the 1 ball rests. */
Test(streak_seed, shutter_0_1)
{
    seed_case c;
    seed_open(&c, 0.1);
    streak_report *r = tu_streak_analyse(&c.s, &c.img, 0.1);
    check_common(r);
    expect(r, 0, BS_VERDICT_PASS, BS_FLAG_CLIPPED);
    expect(r, 1, BS_VERDICT_INCONCLUSIVE, BS_FLAG_AT_REST);
    free(r);
    seed_close(&c);
}

/* 0.25 s: the 1 ball is at rest for 80 % of the exposure, wholly in the frame, and must pass on
 * its profile; the cue ball's start is outside the frame. */
Test(streak_seed, shutter_0_25)
{
    seed_case c;
    seed_open(&c, 0.25);
    streak_report *r = tu_streak_analyse(&c.s, &c.img, 0.25);
    check_common(r);
    expect_clipped(r, 0);
    expect(r, 1, BS_VERDICT_PASS, BS_FLAG_PARTLY_AT_REST);
    cr_assert(strstr(tu_streak_ball(r, 0)->reason, "enters the image"), "%s", tu_streak_ball(r, 0)->reason);
    free(r);
    seed_close(&c);
}

/* 0.5 s, and the verifier failing: the same image claimed to be a 0.25 s exposure, and a
 * trajectory (through breakshot-streak --traj) whose 1 ball ends 10 cm further. */
Test(streak_seed, shutter_0_5_and_the_verifier_fails)
{
    seed_case c;
    seed_open(&c, 0.5);
    streak_report *r = tu_streak_analyse(&c.s, &c.img, 0.5);
    check_common(r);
    expect_clipped(r, 0);
    expect(r, 1, BS_VERDICT_PASS, BS_FLAG_PARTLY_AT_REST);
    free(r);

    r = tu_streak_analyse(&c.s, &c.img, 0.25);
    cr_assert_eq(streak_report_status(r), 1);
    expect(r, 1, BS_VERDICT_FAIL, 0);
    free(r);

    /* the scene's own keys as a trajectory pass; the 1 ball's end key moved fails */
    char *bin = tu_program("breakshot-streak");
    const char *hdr = "ball,t,x,y,z,qw,qx,qy,qz\n";
    char good[1024], bad[1024], cmd[2048], *log = NULL;
    double R = SCENE_BALL_RADIUS;
    snprintf(good, sizeof good,
             "%s0,0,-0.5,0,%.17g,1,0,0,0\n0,0.25,-0.05715,0,%.17g,1,0,0,0\n1,0.2,0,0,%.17g,1,0,0,0\n"
             "1,1.3,1.5,0,%.17g,1,0,0,0\n", hdr, R, R, R, R);
    snprintf(bad, sizeof bad,
             "%s0,0,-0.5,0,%.17g,1,0,0,0\n0,0.25,-0.05715,0,%.17g,1,0,0,0\n1,0.2,0,0,%.17g,1,0,0,0\n"
             "1,1.3,1.6,0,%.17g,1,0,0,0\n", hdr, R, R, R, R);
    char *gp = tu_write_file(c.dir, "good.csv", good), *bp = tu_write_file(c.dir, "bad.csv", bad);
    snprintf(cmd, sizeof cmd, "%s %s --scene %s --shutter 0.5 --traj %s", bin, c.image, c.scene_path, gp);
    cr_assert_eq(tu_run(cmd, &log), 0, "%s\n%s", cmd, log);
    free(log);
    snprintf(cmd, sizeof cmd, "%s %s --scene %s --shutter 0.5 --traj %s --json %s/bad.json", bin, c.image,
             c.scene_path, bp, c.dir);
    cr_assert_eq(tu_run(cmd, &log), 1, "%s\n%s", cmd, log);
    cr_assert(strstr(log, "fail"), "%s", log);
    free(log);
    free(gp);
    free(bp);
    free(bin);
    seed_close(&c);
}

/* 0.75 s and 1.5 s: the cue ball enters and the 1 ball leaves the frame. */
Test(streak_seed, shutter_0_75)
{
    seed_case c;
    seed_open(&c, 0.75);
    streak_report *r = tu_streak_analyse(&c.s, &c.img, 0.75);
    check_common(r);
    expect_clipped(r, 0);
    expect_clipped(r, 1);
    cr_assert(strstr(tu_streak_ball(r, 1)->reason, "leaves the image"), "%s", tu_streak_ball(r, 1)->reason);
    free(r);
    seed_close(&c);
}

Test(streak_seed, shutter_1_5)
{
    seed_case c;
    seed_open(&c, 1.5);
    streak_report *r = tu_streak_analyse(&c.s, &c.img, 1.5);
    check_common(r);
    expect_clipped(r, 0);
    expect_clipped(r, 1);
    free(r);
    seed_close(&c);
}

/* Break-like motion given as a trajectory CSV to both programs (--traj): the cue ball turns
 * within the exposure (curved), the 1 ball is never wholly inside the image while it moves
 * (leaves the frame), the 2 ball runs straight wholly inside (measured). */
Test(streak_seed, trajectory_with_a_turn_and_a_ball_leaving_the_frame)
{
    char *dir = tu_tempdir();
    char *scene_path = small_seed_scene(dir, 225, 150);
    double R = SCENE_BALL_RADIUS;
    char csv[2048];
    snprintf(csv, sizeof csv,
             "ball,t,x,y,z,qw,qx,qy,qz\n"
             "0,0,-0.30,-0.05,%.17g,1,0,0,0\n0,0.05,-0.15,0.05,%.17g,1,0,0,0\n0,0.1,0.0,-0.05,%.17g,1,0,0,0\n"
             "1,0,0.43,0,%.17g,1,0,0,0\n1,0.1,1.2,0,%.17g,1,0,0,0\n"
             "2,0,-0.42,0.24,%.17g,1,0,0,0\n2,0.1,-0.30,0.12,%.17g,1,0,0,0\n",
             R, R, R, R, R, R, R);
    char *tp = tu_write_file(dir, "break.csv", csv);
    char image[512], extra[600];
    snprintf(image, sizeof image, "%s/break.exr", dir);
    snprintf(extra, sizeof extra, "--traj %s", tp);
    render(scene_path, image, 0.1, extra);

    scene s;
    char err[512];
    cr_assert_eq(scene_load(scene_path, &s, err, sizeof err), 0, "%s", err);
    traj t;
    cr_assert_eq(traj_read(tp, &t, err, sizeof err), 0, "%s", err);
    cr_assert_eq(traj_apply(&s, &t, tp, err, sizeof err), 0, "%s", err);
    traj_free(&t);
    image_io_image img;
    cr_assert_eq(image_io_read(image, &img, err, sizeof err), 0, "%s", err);
    streak_report *r = tu_streak_analyse(&s, &img, 0.1);
    expect(r, 0, BS_VERDICT_INCONCLUSIVE, BS_FLAG_CURVED);
    cr_assert(strstr(tu_streak_ball(r, 0)->reason, "curved"), "%s", tu_streak_ball(r, 0)->reason);
    expect(r, 1, BS_VERDICT_INCONCLUSIVE, BS_FLAG_LEAVES_FRAME); /* never wholly inside: geometric */
    cr_assert(strstr(tu_streak_ball(r, 1)->reason, "leaves_frame"), "%s", tu_streak_ball(r, 1)->reason);
    expect(r, 2, BS_VERDICT_PASS, 0);
    cr_assert_eq(streak_report_status(r), 0);
    free(r);

    /* the CLI agrees (exit 0); the 2 ball's end key moved by 3 cm fails (exit 1) */
    char *bin = tu_program("breakshot-streak");
    char cmd[2048], *log = NULL;
    snprintf(cmd, sizeof cmd, "%s %s --scene %s --shutter 0.1 --traj %s", bin, image, scene_path, tp);
    cr_assert_eq(tu_run(cmd, &log), 0, "%s\n%s", cmd, log);
    free(log);
    char *moved = strstr(csv, "2,0.1,-0.30,0.12");
    cr_assert_not_null(moved);
    memcpy(moved, "2,0.1,-0.27,0.12", 16);
    char *bp = tu_write_file(dir, "moved.csv", csv);
    snprintf(cmd, sizeof cmd, "%s %s --scene %s --shutter 0.1 --traj %s", bin, image, scene_path, bp);
    cr_assert_eq(tu_run(cmd, &log), 1, "%s\n%s", cmd, log);
    free(log);

    image_io_free(&img);
    scene_free(&s);
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (tu_run(cmd, NULL) != 0) cr_log_warn("could not remove %s", dir);
    free(bp);
    free(bin);
    free(tp);
    free(scene_path);
    free(dir);
}
