/* test_streak_plate.c — the clean-plate path: `breakshot-render --clean-plate` and
 * `breakshot-streak IMAGE --plate PLATE` on real renders.
 *
 * What is asserted comes from the scene's geometry and the definitions, not from earlier output
 * of the code: the plate is the render of the scene without the balls whose centre moves in the
 * shutter (byte for byte the render of a scene file that lacks them); a streak wholly inside the
 * frame is measured within 3 sigma of the length, start and end the camera projection gives; a
 * wrong claimed shutter fails through the plate path; a ball alone in its band is measured by the
 * forward model of its contrast within 1.5x of the coverage path's sigma on the same render;
 * bad plates exit 2 and write nothing.
 *
 * Renders are small (the seed camera at 225x150 or less, 16-64 spp) so that each test takes a
 * few seconds, and fewer samples under the sanitizers (BREAKSHOT_ASAN).
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image_io.h"
#include "streak.h"
#include "testutil.h"
#include "srgb.h"
#include "test_break_util.h"
#include "test_streak_synth.h"
#include "traj.h"

static int asan(void) { return getenv("BREAKSHOT_ASAN") != NULL; }

/* The seed camera at width x height on a plain cloth, with the balls given as YAML lines. */
static char *write_scene(const char *dir, const char *name, int width, int height, const char *balls)
{
    char text[4096];
    snprintf(text, sizeof text,
             "camera:\n  eye: [0, -1.1, 0.55]\n  look_at: [0, 0.15, 0]\n  up: [0, 0, 1]\n  fov: 28\n"
             "  width: %d\n  height: %d\n  shutter_open: 0\n  shutter: 0.5\n  spp: 16\n"
             "table:\n  kind: cloth\nballs:\n%s",
             width, height, balls);
    return tu_write_file(dir, name, text);
}

static void remove_dir(char *dir)
{
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (tu_run(cmd, NULL) != 0) cr_log_warn("could not remove %s", dir);
    free(dir);
}

static void read_image(const char *path, image_io_image *img)
{
    char err[512];
    cr_assert_eq(image_io_read(path, img, err, sizeof err), 0, "%s", err);
}

/* Ball 1 runs 0.3 m along x inside the frame over the whole 0.5 s shutter; ball 2 rests; ball 3
 * only moves after the shutter has closed (t 1 .. 2 s), so it is at rest within it. */
static const char *k_balls =
    "  - number: 1\n    keyframes:\n      - {t: 0.0, at: [-0.15, -0.1]}\n      - {t: 0.5, at: [0.15, -0.1]}\n"
    "  - {number: 2, at: [0.12, 0.2]}\n"
    "  - number: 3\n    keyframes:\n      - {t: 1.0, at: [-0.2, 0.25]}\n      - {t: 2.0, at: [-0.1, 0.25]}\n";
/* the same without ball 1 */
static const char *k_balls_rest =
    "  - {number: 2, at: [0.12, 0.2]}\n"
    "  - number: 3\n    keyframes:\n      - {t: 1.0, at: [-0.2, 0.25]}\n      - {t: 2.0, at: [-0.1, 0.25]}\n";

TestSuite(streak_plate, .timeout = 180);

Test(streak_plate, help_names_the_options)
{
    char *log = NULL;
    cr_assert_eq(tu_run_program("breakshot-render", "--help", &log), 0);
    cr_assert(strstr(log, "--clean-plate"), "%s", log);
    free(log);
    cr_assert_eq(tu_run_program("breakshot-streak", "--help", &log), 0);
    cr_assert(strstr(log, "--plate PLATE"), "%s", log);
    free(log);
}

/* The plate is the scene without the balls that move in the shutter: byte for byte the render
 * of a scene file without ball 1, with the resting balls' coverage unchanged; in a window where
 * nothing moves the plate is the image itself. */
Test(streak_plate, clean_plate_leaves_out_exactly_the_moving_balls)
{
    char *dir = tu_tempdir();
    char *sc = write_scene(dir, "s.yaml", 120, 80, k_balls);
    char *sc_rest = write_scene(dir, "rest.yaml", 120, 80, k_balls_rest);
    char args[2048];
    snprintf(args, sizeof args, "%s -o %s/img.exr --aov coverage -q", sc, dir);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/plate.exr -o %s/plate.png --aov coverage --clean-plate -q", sc, dir, dir);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/rest.exr -o %s/rest.png --aov coverage -q", sc_rest, dir, dir);
    tu_render_ok(args);
    char a[512], b[512];
    snprintf(a, sizeof a, "%s/plate.exr", dir);
    snprintf(b, sizeof b, "%s/rest.exr", dir);
    cr_assert(tu_same_bytes(a, b), "the clean plate differs from the scene without ball 1");
    snprintf(a, sizeof a, "%s/plate.png", dir);
    snprintf(b, sizeof b, "%s/rest.png", dir);
    cr_assert(tu_same_bytes(a, b), "the clean plate (.png) differs from the scene without ball 1");

    image_io_image img, plate;
    snprintf(a, sizeof a, "%s/img.exr", dir);
    snprintf(b, sizeof b, "%s/plate.exr", dir);
    read_image(a, &img);
    read_image(b, &plate);
    cr_assert_not_null(image_io_find_channel(&img, "cov.1"));
    cr_assert_null(image_io_find_channel(&plate, "cov.1"), "the moving ball is in the plate");
    size_t npix = (size_t)img.width * (size_t)img.height;
    double moving = 0;
    const float *c1 = image_io_find_channel(&img, "cov.1");
    for (size_t i = 0; i < npix; i++) moving += (double)c1[i];
    cr_assert_gt(moving, 50.0, "ball 1 is not in the image (coverage %g px)", moving);
    for (int n = 2; n <= 3; n++) { /* the balls at rest: in the plate, the same samples */
        char ch[16];
        snprintf(ch, sizeof ch, "cov.%d", n);
        const float *ci = image_io_find_channel(&img, ch), *cp = image_io_find_channel(&plate, ch);
        cr_assert(ci && cp, "%s missing", ch);
        double mass = 0;
        for (size_t i = 0; i < npix; i++) {
            cr_assert_eq(ci[i], cp[i], "%s differs at pixel %zu", ch, i);
            mass += (double)ci[i];
        }
        cr_assert_gt(mass, 10.0, "ball %d is not in the image", n);
    }
    image_io_free(&img);
    image_io_free(&plate);

    /* between ball 1's last key (0.5 s) and ball 3's first (1 s) nothing moves: the plate is the
     * image */
    snprintf(args, sizeof args, "%s -o %s/late.exr --open 0.55 --shutter 0.4 --aov coverage -q", sc, dir);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/late-plate.exr --open 0.55 --shutter 0.4 --aov coverage --clean-plate -q",
             sc, dir);
    tu_render_ok(args);
    snprintf(a, sizeof a, "%s/late.exr", dir);
    snprintf(b, sizeof b, "%s/late-plate.exr", dir);
    cr_assert(tu_same_bytes(a, b), "a window without motion: the plate must be the image");
    free(sc);
    free(sc_rest);
    remove_dir(dir);
}

/* A streak wholly inside the frame, from PNG (decoded from sRGB) and from EXR without coverage
 * channels: plate_profile recovers the projected start, end and length within 3 sigma and its
 * uncertainty; the systematic term keeps it from passing at 0.5 px; at a tolerance the method
 * can reach it passes. With coverage channels the plate is not used. */
Test(streak_plate, streak_inside_the_frame_png_and_exr)
{
    char *dir = tu_tempdir();
    char *sc = write_scene(dir, "s.yaml", 225, 150, k_balls);
    const int spp = asan() ? 16 : 64;
    char args[2048];
    snprintf(args, sizeof args, "%s -o %s/img.png -o %s/img.exr --spp %d -q", sc, dir, dir, spp);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/plate.png -o %s/plate.exr --spp %d --clean-plate -q", sc, dir, dir, spp);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/cov.exr --spp %d --aov coverage -q", sc, dir, spp);
    tu_render_ok(args);
    scene s;
    char err[512];
    cr_assert_eq(scene_load(sc, &s, err, sizeof err), 0, "%s", err);

    /* the coverage path's sigma of ball 1 on the same render (its coverage channels) */
    double sg_cov = 0.0;
    {
        char a[512];
        snprintf(a, sizeof a, "%s/cov.exr", dir);
        image_io_image img;
        read_image(a, &img);
        streak_options o = streak_default_options();
        o.open = 0.0;
        o.shutter = 0.5;
        streak_report *r = malloc(sizeof *r);
        cr_assert_eq(streak_analyse(&s, &img, &o, r, err, sizeof err), 0, "%s", err);
        sg_cov = tu_streak_ball(r, 1)->uncertainty_px;
        cr_assert_gt(sg_cov, 0.0, "%s", tu_streak_ball(r, 1)->reason);
        free(r);
        image_io_free(&img);
    }

    for (int fmt = 0; fmt < 2; fmt++) {
        const char *ext = fmt ? "exr" : "png";
        char a[512], b[512];
        snprintf(a, sizeof a, "%s/img.%s", dir, ext);
        snprintf(b, sizeof b, "%s/plate.%s", dir, ext);
        image_io_image img, plate;
        read_image(a, &img);
        read_image(b, &plate);
        streak_options o = streak_default_options();
        o.open = 0.0;
        o.shutter = 0.5;
        o.plate = &plate;
        streak_report *r = malloc(sizeof *r);
        cr_assert_eq(streak_analyse(&s, &img, &o, r, err, sizeof err), 0, "%s", err);

        /* geometry: the projected centre at open and close (independent of the analyser) */
        camera_model cam = camera_make(&s.camera);
        double st[2] = {0, 0}, en[2] = {0, 0};
        cr_assert(camera_project(&cam, v3(-0.15, -0.1, SCENE_BALL_RADIUS), &st[0], &st[1]));
        cr_assert(camera_project(&cam, v3(0.15, -0.1, SCENE_BALL_RADIUS), &en[0], &en[1]));
        double len = hypot(en[0] - st[0], en[1] - st[1]);

        const bs_streak_ball *b1 = tu_streak_ball(r, 1);
        cr_assert(streak_from_plate(b1), "%s", ext);
        cr_assert_str_eq(b1->method, "plate_profile", "%s: %s", ext, b1->reason);
        cr_assert(b1->profile.applicable, "%s: %s", ext, b1->reason);
        const double sg = b1->uncertainty_px;
        cr_assert_float_eq(b1->expected.length_px, len, 1e-6);
        cr_assert_float_eq(b1->measured.length_px, len, 3.0 * sg, "%s: length %g vs %g +- %g", ext, b1->measured.length_px,
                           len, sg);
        cr_assert_leq(hypot(b1->measured.start_px[0] - st[0], b1->measured.start_px[1] - st[1]), 3.0 * sg, "%s", ext);
        cr_assert_leq(hypot(b1->measured.end_px[0] - en[0], b1->measured.end_px[1] - en[1]), 3.0 * sg, "%s", ext);
        /* alone in its band, its contrast the model's: the forward model (plate_fwd_fit) measures
         * it, its sigma the residuals' sandwich, within 1.5x of the coverage path's (issue 19; 1.1x
         * measured at 64 spp; plate_profile's, with its 0.03 D systematic, was 5x) */
        cr_log_info("%s: plate sigma %.3f px, coverage path's %.3f px (%.2fx)", ext, sg, sg_cov, sg / sg_cov);
        /* at the ASan lane's 16 spp the shading's noise inside the ball weighs more (measured: 0.35
         * against 0.22 px, 1.6x, inconclusive): the ratio is held at 64 spp */
        if (!asan()) {
            cr_assert_leq(sg, 1.5 * sg_cov, "%s: sigma %g, the coverage path's %g", ext, sg, sg_cov);
            cr_assert_eq(b1->verdict, BS_VERDICT_PASS, "%s: %s", ext, b1->reason);
        } else {
            cr_assert_neq(b1->verdict, BS_VERDICT_FAIL, "%s: %s", ext, b1->reason);
        }
        /* resting balls are in the plate: nothing to measure, never a verdict */
        cr_assert_eq(tu_streak_ball(r, 2)->verdict, BS_VERDICT_INCONCLUSIVE);
        cr_assert(tu_streak_ball(r, 2)->flags & BS_FLAG_AT_REST);
        cr_assert_eq(tu_streak_ball(r, 3)->verdict, BS_VERDICT_INCONCLUSIVE);
        cr_assert_eq(streak_report_status(r),
                     asan() && b1->verdict != BS_VERDICT_PASS ? BS_STREAK_NOTHING_VERIFIED : BS_STREAK_VERIFIED);

        free(r);
        image_io_free(&img);
        image_io_free(&plate);
    }

    /* coverage channels take precedence over the plate */
    {
        char a[512], b[512];
        snprintf(a, sizeof a, "%s/cov.exr", dir);
        snprintf(b, sizeof b, "%s/plate.exr", dir);
        image_io_image img, plate;
        read_image(a, &img);
        read_image(b, &plate);
        streak_options o = streak_default_options();
        o.open = 0.0;
        o.shutter = 0.5;
        o.plate = &plate;
        streak_report *r = malloc(sizeof *r);
        cr_assert_eq(streak_analyse(&s, &img, &o, r, err, sizeof err), 0, "%s", err);
        cr_assert(!streak_from_plate(tu_streak_ball(r, 1)));
        cr_assert_str_neq(tu_streak_ball(r, 1)->method, "plate_profile");
        free(r);
        image_io_free(&img);
        image_io_free(&plate);
    }
    scene_free(&s);
    free(sc);
    remove_dir(dir);
}

/* The verifier can fail through the plate path: the seed scene rendered for 0.5 s (PNG, no
 * coverage) and checked as a 0.25 s exposure fails the 1 ball; checked as 0.5 s nothing fails. */
Test(streak_plate, wrong_shutter_fails_through_the_plate)
{
    char *dir = tu_tempdir();
    char *path = tu_top("scenes/seed-motion-blur.yaml");
    const int spp = asan() ? 16 : 64;
    char args[2048], *log = NULL;
    snprintf(args, sizeof args, "%s -o %s/img.png --size 225x150 --spp %d -q", path, dir, spp);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/plate.png --size 225x150 --spp %d --clean-plate -q", path, dir, spp);
    tu_render_ok(args);
    /* the analyser needs the scene at the image's size */
    FILE *f = fopen(path, "rb");
    cr_assert_not_null(f);
    static char text[16384], out[16384];
    size_t n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = 0;
    char *w = strstr(text, "  width: 450\n"), *h = strstr(text, "  height: 300\n");
    cr_assert(w && h && w < h);
    snprintf(out, sizeof out, "%.*s  width: 225\n%.*s  height: 150\n%s", (int)(w - text), text, (int)(h - (w + 13)),
             w + 13, h + 14);
    char *sc = tu_write_file(dir, "seed-small.yaml", out);

    snprintf(args, sizeof args, "%s/img.png --plate %s/plate.png --scene %s --shutter 0.5 --json %s/ok.json", dir, dir, sc,
             dir);
    int rc = tu_run_program("breakshot-streak", args, &log);
    /* the 1 ball alone in its band: the forward model passes it at 0.5 px (plate_profile, with its
     * 0.03 D systematic, left it inconclusive: exit 3) */
    cr_assert(rc == 0 || (asan() && rc == 3), "verified at 0.5 px through the plate (at 64 spp): %s", log);
    cr_assert(strstr(log, "plate_profile"), "%s", log);
    free(log);
    snprintf(args, sizeof args, "%s/img.png --plate %s/plate.png --scene %s --shutter 0.25 --json %s/bad.json", dir, dir,
             sc, dir);
    rc = tu_run_program("breakshot-streak", args, &log);
    cr_assert_eq(rc, 1, "%s", log);
    free(log);
    char jp[512];
    snprintf(jp, sizeof jp, "%s/bad.json", dir);
    f = fopen(jp, "rb");
    cr_assert_not_null(f);
    n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = 0;
    char *b1 = strstr(text, "\"ball\": 1,");
    cr_assert_not_null(b1, "%s", text);
    char *next = strstr(b1 + 1, "\"ball\": 2,");
    if (next) *next = 0;
    cr_assert(strstr(b1, "\"verdict\": \"fail\""), "%s", b1);
    cr_assert(strstr(b1, "\"method\": \"plate_profile\""), "%s", b1);
    cr_assert(strstr(b1, "\"signal\": \"plate\""), "%s", b1);
    free(sc);
    free(path);
    remove_dir(dir);
}

/* A plate of another size, an unreadable one, a missing one: exit 2, the message names the
 * plate file, and no output is written. */
Test(streak_plate, bad_plate_exits_2_and_writes_nothing)
{
    char *dir = tu_tempdir();
    char *sc = write_scene(dir, "s.yaml", 80, 60, k_balls);
    char args[2048], *log = NULL;
    snprintf(args, sizeof args, "%s -o %s/img.png --spp 4 -q", sc, dir);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/small.png --spp 4 --size 40x30 --clean-plate -q", sc, dir);
    tu_render_ok(args);
    char *junk = tu_write_file(dir, "junk.png", "this is not an image\n");
    char plates[3][512];
    snprintf(plates[0], sizeof plates[0], "%s/small.png", dir);
    snprintf(plates[1], sizeof plates[1], "%s", junk);
    snprintf(plates[2], sizeof plates[2], "%s/missing.png", dir);
    for (int i = 0; i < 3; i++) {
        snprintf(args, sizeof args, "%s/img.png --plate %s --scene %s --json %s/r.json --csv %s/r.csv --overlay %s/o.png",
                 dir, plates[i], sc, dir, dir, dir);
        int rc = tu_run_program("breakshot-streak", args, &log);
        cr_assert_eq(rc, 2, "%s\n%s", plates[i], log);
        cr_assert(strstr(log, plates[i]), "the message does not name %s: %s", plates[i], log);
        free(log);
        const char *outs[3] = {"r.json", "r.csv", "o.png"};
        for (int k = 0; k < 3; k++) {
            char p[600];
            snprintf(p, sizeof p, "%s/%s", dir, outs[k]);
            cr_assert(!tu_exists(p), "%s written for plate %s", p, plates[i]);
        }
    }
    free(junk);
    free(sc);
    remove_dir(dir);
}

/* Issue 19, item 5: a ball predicted at rest is checked for being at rest. The seed scene rendered
 * for 0.25 s (the 1 ball rests until 0.2 s, then runs) and checked as 0.2 s: the 1 ball is
 * predicted at rest all exposure, but the image has it blurred. Through the plate (rendered, as it
 * should be, with the image's options: it lacks the 1 ball, which moves in that window) the image
 * differs from the plate over the whole silhouette: a fail. On the coverage path its centroid is
 * off: a fail too. Checked as 0.25 s, neither fails, and the resting balls' places are confirmed
 * through the plate. */
static streak_report *analyse_with(const scene *s, const image_io_image *img, const image_io_image *plate,
                                   double shutter)
{
    streak_options o = streak_default_options();
    o.open = 0.0;
    o.shutter = shutter;
    o.plate = plate;
    streak_report *r = malloc(sizeof *r);
    char err[256];
    cr_assert_eq(streak_analyse(s, img, &o, r, err, sizeof err), 0, "%s", err);
    return r;
}

Test(streak_plate, a_ball_predicted_at_rest_but_moving_fails)
{
    char *dir = tu_tempdir();
    char *path = tu_top("scenes/seed-motion-blur.yaml");
    char args[2048];
    snprintf(args, sizeof args, "%s -o %s/img.png --size 225x150 --spp 16 --shutter 0.25 -q", path, dir);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/plate.png --size 225x150 --spp 16 --shutter 0.25 --clean-plate -q", path, dir);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/cov.exr --size 225x150 --spp 16 --shutter 0.25 --aov coverage -q", path, dir);
    tu_render_ok(args);
    scene s;
    char err[512];
    cr_assert_eq(scene_load(path, &s, err, sizeof err), 0, "%s", err);
    s.camera.width = 225;
    s.camera.height = 150;
    image_io_image img, plate, cov;
    char p[600];
    snprintf(p, sizeof p, "%s/img.png", dir);
    read_image(p, &img);
    snprintf(p, sizeof p, "%s/plate.png", dir);
    read_image(p, &plate);
    snprintf(p, sizeof p, "%s/cov.exr", dir);
    read_image(p, &cov);

    /* through the plate */
    streak_report *r = analyse_with(&s, &img, &plate, 0.2);
    const bs_streak_ball *b = tu_streak_ball(r, 1);
    cr_assert_eq(b->verdict, BS_VERDICT_FAIL, "%s", b->reason);
    cr_assert(b->flags & BS_FLAG_AT_REST);
    cr_assert(strstr(b->reason, "predicted at rest"), "%s", b->reason);
    free(r);
    r = analyse_with(&s, &img, &plate, 0.25);
    for (int i = 0; i < r->pub.nballs; i++) {
        b = &r->pub.balls[i];
        cr_assert_neq(b->verdict, BS_VERDICT_FAIL, "ball %d: %s", b->ball, b->reason);
        if (b->ball >= 2) {
            cr_assert(b->flags & BS_FLAG_AT_REST, "ball %d: %s", b->ball, b->reason);
            cr_assert(strstr(b->reason, "agree over its silhouette"), "ball %d: %s", b->ball, b->reason);
        }
    }
    free(r);
    /* on the coverage path */
    r = analyse_with(&s, &cov, NULL, 0.2);
    b = tu_streak_ball(r, 1);
    cr_assert_eq(b->verdict, BS_VERDICT_FAIL, "%s", b->reason);
    cr_assert(strstr(b->reason, "predicted at rest"), "%s", b->reason);
    free(r);
    r = analyse_with(&s, &cov, NULL, 0.25);
    for (int i = 0; i < r->pub.nballs; i++)
        cr_assert_neq(r->pub.balls[i].verdict, BS_VERDICT_FAIL, "ball %d: %s", r->pub.balls[i].ball, r->pub.balls[i].reason);
    free(r);
    image_io_free(&img);
    image_io_free(&plate);
    image_io_free(&cov);
    scene_free(&s);
    free(path);
    remove_dir(dir);
}

/* The contrast model (streak/streak_shade.cpp): a ball off to the side of the seed's light shows
 * its contrast towards the light, which a footprint centred on the silhouette takes for a shift of
 * start and end together (before the model: 0.026 of the diameter at 0.35-0.41 m, docs/streak.md).
 * Ball 1 runs from x = 0.15 to 0.38 m, wholly to one side; the mean of the start and end errors
 * along the path, against the camera's projection of the keyframes, must be well under that. */
Test(streak_plate, the_contrast_model_takes_the_lights_offset)
{
    char *dir = tu_tempdir();
    static const char *balls = "  - number: 1\n    keyframes:\n      - {t: 0.0, at: [0.15, -0.1]}\n"
                               "      - {t: 0.5, at: [0.38, -0.1]}\n";
    char *sc = write_scene(dir, "s.yaml", 225, 150, balls);
    const int spp = asan() ? 16 : 64;
    char args[2048];
    snprintf(args, sizeof args, "%s -o %s/img.png -o %s/img.exr --spp %d -q", sc, dir, dir, spp);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/plate.png -o %s/plate.exr --spp %d --clean-plate -q", sc, dir, dir, spp);
    tu_render_ok(args);
    scene s;
    char err[512];
    cr_assert_eq(scene_load(sc, &s, err, sizeof err), 0, "%s", err);
    camera_model cam = camera_make(&s.camera);
    double st[2], en[2];
    cr_assert(camera_project(&cam, v3(0.15, -0.1, SCENE_BALL_RADIUS), &st[0], &st[1]));
    cr_assert(camera_project(&cam, v3(0.38, -0.1, SCENE_BALL_RADIUS), &en[0], &en[1]));
    const double len = hypot(en[0] - st[0], en[1] - st[1]), ax[2] = {(en[0] - st[0]) / len, (en[1] - st[1]) / len};
    for (int fmt = 0; fmt < 2; fmt++) {
        const char *ext = fmt ? "exr" : "png";
        char a[512], b[512];
        snprintf(a, sizeof a, "%s/img.%s", dir, ext);
        snprintf(b, sizeof b, "%s/plate.%s", dir, ext);
        image_io_image img, plate;
        read_image(a, &img);
        read_image(b, &plate);
        streak_report *r = analyse_with(&s, &img, &plate, 0.5);
        const bs_streak_ball *b1 = tu_streak_ball(r, 1);
        cr_assert_str_eq(b1->method, "plate_profile", "%s: %s", ext, b1->reason);
        const double es = (b1->measured.start_px[0] - st[0]) * ax[0] + (b1->measured.start_px[1] - st[1]) * ax[1];
        const double ee = (b1->measured.end_px[0] - en[0]) * ax[0] + (b1->measured.end_px[1] - en[1]) * ax[1];
        const double d = b1->expected.bbox_px[3] - b1->expected.bbox_px[1]; /* across a horizontal path */
        cr_log_info("%s: start %+.3f end %+.3f px along the path, common %+.3f, diameter %.1f px", ext, es, ee,
                    0.5 * (es + ee), d);
        cr_assert_lt(fabs(0.5 * (es + ee)), 0.008 * d, "%s: start %+.3f, end %+.3f px: shifted together", ext, es, ee);
        cr_assert_neq(b1->verdict, BS_VERDICT_FAIL, "%s: %s", ext, b1->reason);
        free(r);
        image_io_free(&img);
        image_io_free(&plate);
    }
    scene_free(&s);
    free(sc);
    remove_dir(dir);
}

/* The break through the plate (scenes/break.yaml at 400x250, its trajectory from breakshot-sim):
 * balls 6-8 px across with streaks of 0.7-3 px, the two lights ahead of the camera, neighbours in
 * the rack. No correct ball may fail, through the EXR or the PNG. Before the contrast model the
 * cue ball at 0.2 s over 1/30 s (its contrast 0.2 D towards the lights) failed by 6.6 +- 0.9 px;
 * with the model but a free slope of the contrast along a path shorter than the ball, the 13 ball
 * at 0.2 s over 1/120 s (0.7 px) was fitted as a 7.6 px ramp, off by 6.9 +- 0.6 px. */
Test(streak_plate, the_breaks_correct_balls_never_fail_through_the_plate, .timeout = 600)
{
    char *dir = tu_tempdir();
    char *bpath = tu_top("scenes/break.yaml");
    char traj_path[512], cmd[4096];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    char err[512];
    cr_assert_eq(scene_load(bpath, &s, err, sizeof err), 0, "%s", err);
    s.camera.width = 400;
    s.camera.height = 250;
    traj t;
    cr_assert_eq(traj_read(traj_path, &t, err, sizeof err), 0, "%s", err);
    cr_assert_eq(traj_apply(&s, &t, traj_path, err, sizeof err), 0, "%s", err);
    traj_free(&t);
    const int spp = asan() ? 16 : 144;
    const double cells[2][2] = {{0.2, 1.0 / 30}, {0.2, 1.0 / 120}};
    int measured = 0;
    for (int c = 0; c < 2; c++) {
        const char *common = "--size 400x250 -q";
        snprintf(cmd, sizeof cmd, "%s --traj %s -o %s/i.exr -o %s/i.png --open %.17g --shutter %.17g --spp %d %s", bpath,
                 traj_path, dir, dir, cells[c][0], cells[c][1], spp, common);
        tu_render_ok(cmd);
        snprintf(cmd, sizeof cmd, "%s --traj %s -o %s/p.exr -o %s/p.png --open %.17g --shutter %.17g --spp %d --clean-plate %s",
                 bpath, traj_path, dir, dir, cells[c][0], cells[c][1], spp, common);
        tu_render_ok(cmd);
        for (int fmt = 0; fmt < 2; fmt++) {
            const char *ext = fmt ? "exr" : "png";
            char a[512], b[512];
            snprintf(a, sizeof a, "%s/i.%s", dir, ext);
            snprintf(b, sizeof b, "%s/p.%s", dir, ext);
            image_io_image img, plate;
            read_image(a, &img);
            read_image(b, &plate);
            streak_options o = streak_default_options();
            o.open = cells[c][0];
            o.shutter = cells[c][1];
            o.plate = &plate;
            streak_report *r = malloc(sizeof *r);
            cr_assert_eq(streak_analyse(&s, &img, &o, r, err, sizeof err), 0, "%s", err);
            for (int i = 0; i < r->pub.nballs; i++) {
                const bs_streak_ball *bb = &r->pub.balls[i];
                cr_log_info("%.2f s + %.4f s %s: ball %d %s %.3f +- %.3f (%s)", cells[c][0], cells[c][1], ext, bb->ball,
                            bs_verdict_name(bb->verdict), bb->error_px, bb->uncertainty_px, bb->reason);
                cr_expect_neq(bb->verdict, BS_VERDICT_FAIL, "%.2f s + %.4f s %s: ball %d: %s", cells[c][0], cells[c][1],
                              ext, bb->ball, bb->reason);
                /* a correct ball measured with a stated sigma is within 3 sigma of its prediction: the
                 * forward model (plate_fwd_fit) is taken only for a ball alone in its band; the rack's
                 * balls, sharing theirs, have neighbours' shadows and reflections in the pixels it would
                 * fit (ball 2 through the PNG over 1/120 s, 30 of its 135 band pixels left: 0.69 +- 0.18
                 * px without the rule's PLATE_FWD_MIN_FITTED) */
                if (!strcmp(bb->method, "plate_profile") && bb->uncertainty_px > 0.0 && isfinite(bb->error_px))
                    cr_expect_leq(bb->error_px, 3.0 * bb->uncertainty_px, "%.2f s + %.4f s %s: ball %d off by %.3f +- %.3f px",
                                  cells[c][0], cells[c][1], ext, bb->ball, bb->error_px, bb->uncertainty_px);
                if (!strcmp(bb->method, "plate_profile")) measured++;
            }
            free(r);
            image_io_free(&img);
            image_io_free(&plate);
        }
    }
    /* and the balls are measured, not all left out: 25 at 144 spp, 15 at the ASan lane's 16 (where
     * more fits fail), of which the rule for a ball with no cloth behind part of it (the far rail
     * seen past balls 5 and 12 over 1/120 s: 10 % of them) takes 4 at either */
    const int least = asan() ? 12 : 16;
    cr_assert_geq(measured, least, "only %d plate_profile results", measured);
    scene_free(&s);
    free(bpath);
    remove_dir(dir);
}

/* Issue 19, item 6: an image Breakshot's tracer did not render. Image and plate are synthesised
 * here from the geometry alone (test_streak_synth.h's ray rasteriser: a box pixel filter, the
 * exposure a box average over the shutter): the plate a uniform cloth colour, the image the plate
 * plus each pixel's coverage of ball 1 times a flat ball colour minus the cloth's — a ball under
 * uniform light (the scene has no area light, so the contrast model predicts no offset). As
 * linear floats and as 8-bit sRGB (encoded and decoded with the IEC curve, as a PNG would be),
 * the streak is measured within 3 sigma of the camera's projection, never fails, and passes at
 * the tolerance the method reaches. */
Test(streak_plate, an_image_not_rendered_by_breakshot_is_measured)
{
    scene s;
    tu_scene(&s, 225, 150, 36);
    tu_camera_look(&s, v3(0, -1.1, 0.55), v3(0, 0.15, 0), 28.0, 225, 150);
    s.nlights = 0;
    const double t[2] = {0.0, 0.5}, x[2] = {-0.15, 0.15}, y[2] = {-0.1, -0.1};
    synth_add_ball(&s, 1, 2, t, x, y);
    image_io_image cov;
    synth_coverage(&s, 0.0, 0.5, 6, 7, &cov);
    const float *c1 = NULL;
    for (int i = 0; i < cov.nextra; i++)
        if (!strcmp(cov.extra[i].name, "cov.1")) c1 = cov.extra[i].data;
    cr_assert(c1);
    const double cloth[3] = {0.04, 0.20, 0.06}, ball[3] = {0.80, 0.75, 0.60};
    camera_model cam = camera_make(&s.camera);
    double st[2], en[2];
    cr_assert(camera_project(&cam, v3(-0.15, -0.1, SCENE_BALL_RADIUS), &st[0], &st[1]));
    cr_assert(camera_project(&cam, v3(0.15, -0.1, SCENE_BALL_RADIUS), &en[0], &en[1]));
    const double len = hypot(en[0] - st[0], en[1] - st[1]);
    for (int srgb8 = 0; srgb8 < 2; srgb8++) {
        image_io_image img, plate;
        char err[256];
        cr_assert_eq(image_io_alloc(&img, 225, 150, 0, err, sizeof err), 0, "%s", err);
        cr_assert_eq(image_io_alloc(&plate, 225, 150, 0, err, sizeof err), 0, "%s", err);
        for (size_t k = 0; k < (size_t)225 * 150; k++)
            for (int c = 0; c < 3; c++) {
                double p = cloth[c], v = cloth[c] + (double)c1[k] * (ball[c] - cloth[c]);
                if (srgb8) { /* an 8-bit sRGB file, decoded as image_io decodes a PNG */
                    p = srgb_decode(round(srgb_encode(p) * 255.0) / 255.0);
                    v = srgb_decode(round(srgb_encode(v) * 255.0) / 255.0);
                }
                plate.rgb[3 * k + (size_t)c] = (float)p;
                img.rgb[3 * k + (size_t)c] = (float)v;
            }
        streak_report *r = analyse_with(&s, &img, &plate, 0.5);
        const bs_streak_ball *b1 = tu_streak_ball(r, 1);
        const char *what = srgb8 ? "8-bit sRGB" : "linear";
        cr_assert_str_eq(b1->method, "plate_profile", "%s: %s", what, b1->reason);
        const double sg = b1->uncertainty_px;
        cr_log_info("%s: length %.3f (true %.3f) +- %.3f, start off %.3f, end off %.3f px", what,
                    b1->measured.length_px, len, sg, hypot(b1->measured.start_px[0] - st[0], b1->measured.start_px[1] - st[1]),
                    hypot(b1->measured.end_px[0] - en[0], b1->measured.end_px[1] - en[1]));
        cr_assert_float_eq(b1->measured.length_px, len, 3.0 * sg, "%s", what);
        cr_assert_leq(hypot(b1->measured.start_px[0] - st[0], b1->measured.start_px[1] - st[1]), 3.0 * sg, "%s", what);
        cr_assert_leq(hypot(b1->measured.end_px[0] - en[0], b1->measured.end_px[1] - en[1]), 3.0 * sg, "%s", what);
        cr_assert_neq(b1->verdict, BS_VERDICT_FAIL, "%s: %s", what, b1->reason);
        free(r);
        streak_options o = streak_default_options();
        o.open = 0.0;
        o.shutter = 0.5;
        o.plate = &plate;
        o.tolerance = 2.0;
        r = malloc(sizeof *r);
        cr_assert_eq(streak_analyse(&s, &img, &o, r, err, sizeof err), 0, "%s", err);
        cr_assert_eq(tu_streak_ball(r, 1)->verdict, BS_VERDICT_PASS, "%s: %s", what, tu_streak_ball(r, 1)->reason);
        free(r);
        image_io_free(&img);
        image_io_free(&plate);
    }
    image_io_free(&cov);
    scene_free(&s);
}

/* Two frames of the scan's plate cells (make verifier-scan: the break under the overhead preset at
 * 450x300 and 16 spp, 270 degrees with a trapezoid shutter curve, a 1/60 s rolling shutter read
 * bottom to top, an 8-bit PNG through the sensor at 1e5 electrons, its clean plate with another
 * sensor seed), each a false fail of one of the plate path's rules for what it cannot measure
 * (docs/streak.md, "Streaks shorter than the ball", "What the plate path does not trust"):
 *   - open 0.8 s: the 1 ball (0.5 px) and the 12 ball (8.4 px, of a ball about 9 px across),
 *     streaks shorter than the ball, failed by 2.26 +- 0.30 and 3.58 +- 0.45 px without the
 *     footprint's width in their sigma; the green 6 ball, whose contrast against the green cloth
 *     is its disc and highlights, by 2.15 +- 0.31 px at its midpoint without the spread rule;
 *   - open 0.6 s: the 5 and 12 balls (10.4 and 10.2 px, longer than the ball), fitted with a
 *     footprint negative at its rim as 18.5 and 17.6 px, failed by 8.07 +- 0.45 and 7.40 +- 0.43 px
 *     without the negative-footprint rule;
 *   - the first plate cell's frame 19 (20 electrons, 180 degrees from 0.15 s, read top to bottom):
 *     the 6 ball, whose contrast the model predicts to stand out of this noise at chi^2 < 100,
 *     failed not_found (chi^2 < 25 through the plate) without the rule that such a ball need not
 *     be found.
 * No correct ball may fail; some are measured. */
static char *scan_plate_scene(const char *dir, const char *name, double ramp, const char *direction, int electrons,
                              int sensor_seed)
{
    char *text = tu_read_top("scenes/break-broadcast.yaml");
    const char *cam_old = "  preset: broadcast\n  width: 640\n  height: 360\n", *spp_old = "  spp: 16\n";
    char *a = strstr(text, cam_old), *b = strstr(text, spp_old);
    cr_assert(a && b && a < b, "scenes/break-broadcast.yaml has changed its camera block");
    char *out = malloc(strlen(text) + 1024);
    *a = '\0';
    *b = '\0';
    sprintf(out,
            "%s  preset: overhead\n  width: 450\n  height: 300\n%s  spp: 16\n"
            "  shutter_curve: {open: %.17g, close: %.17g}\n"
            "  rolling_shutter: {readout: 0.016666666666666666, direction: %s}\n"
            "  sensor: {electrons: %d, seed: %d}\n%s",
            text, a + strlen(cam_old), ramp, ramp, direction, electrons, sensor_seed, b + strlen(spp_old));
    char *path = tu_write_file(dir, name, out);
    free(out);
    free(text);
    return path;
}

Test(streak_plate, short_and_degenerate_fits_of_the_scans_plate_cells_never_fail, .timeout = 600)
{
    char *dir = tu_tempdir();
    char traj_path[512], cmd[4096], err[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    /* the scan's frames 15 and 3 of its second plate cell, 19 of its first */
    const struct {
        double open, shutter;
        const char *direction;
        int electrons, seed;
    } frames[3] = {{0.8, 270.0 / 360.0 / 30.0, "bottom_to_top", 100000, 15},
                   {0.6, 270.0 / 360.0 / 30.0, "bottom_to_top", 100000, 3},
                   {0.15, 180.0 / 360.0 / 30.0, "top_to_bottom", 20, 19}};
    int measured = 0;
    for (int f = 0; f < 3; f++) {
        const double shutter = frames[f].shutter, ramp = 0.2 * shutter;
        char *isc = scan_plate_scene(dir, "i.yaml", ramp, frames[f].direction, frames[f].electrons, 2 * frames[f].seed + 1);
        char *psc = scan_plate_scene(dir, "p.yaml", ramp, frames[f].direction, frames[f].electrons, 2 * frames[f].seed + 2);
        for (int w = 0; w < 2; w++) {
            snprintf(cmd, sizeof cmd, "%s --traj %s -o %s/%s.png --open %.17g --shutter %.17g --spp 16 --seed %d %s -q",
                     w ? psc : isc, traj_path, dir, w ? "p" : "i", frames[f].open, shutter, frames[f].seed + 1,
                     w ? "--clean-plate" : "");
            tu_render_ok(cmd);
        }
        scene s;
        cr_assert_eq(scene_load(isc, &s, err, sizeof err), 0, "%s", err);
        traj t;
        cr_assert_eq(traj_read(traj_path, &t, err, sizeof err), 0, "%s", err);
        cr_assert_eq(traj_apply(&s, &t, traj_path, err, sizeof err), 0, "%s", err);
        traj_free(&t);
        char a[512], b[512];
        snprintf(a, sizeof a, "%s/i.png", dir);
        snprintf(b, sizeof b, "%s/p.png", dir);
        image_io_image img, plate;
        read_image(a, &img);
        read_image(b, &plate);
        streak_options o = streak_default_options();
        o.open = frames[f].open;
        o.shutter = shutter;
        o.curve = s.camera.curve;
        o.rolling = s.camera.rolling;
        o.plate = &plate;
        streak_report *r = malloc(sizeof *r);
        cr_assert_eq(streak_analyse(&s, &img, &o, r, err, sizeof err), 0, "%s", err);
        for (int i = 0; i < r->pub.nballs; i++) {
            const bs_streak_ball *bb = &r->pub.balls[i];
            cr_log_info("open %.2f s: ball %d %s %.3f +- %.3f (%s)", frames[f].open, bb->ball,
                        bs_verdict_name(bb->verdict), bb->error_px, bb->uncertainty_px, bb->reason);
            cr_expect_neq(bb->verdict, BS_VERDICT_FAIL, "open %.2f s: ball %d: %s", frames[f].open, bb->ball, bb->reason);
            if (!strcmp(bb->method, "plate_profile")) measured++;
        }
        free(r);
        image_io_free(&img);
        image_io_free(&plate);
        scene_free(&s);
        free(isc);
        free(psc);
    }
    cr_assert_geq(measured, 10, "only %d plate_profile results", measured);
    remove_dir(dir);
}

/* text with the block `from` replaced by `to` (both present once), in a new string */
static char *replace_once(const char *text, const char *from, const char *to)
{
    const char *a = strstr(text, from);
    cr_assert(a, "the scene text has changed: no \"%s\"", from);
    char *out = malloc(strlen(text) + strlen(to) + 1);
    sprintf(out, "%.*s%s%s", (int)(a - text), text, to, a + strlen(from));
    return out;
}

/* One frame of the scan's plate cells (tools/scripts/verifier-scan.py): the scene texts of the
 * image and of the plate (their sensor seeds differ) rendered at 16 spp with render seed `seed`
 * over the trajectory, the plate with --clean-plate, both as PNG; the report of the image against
 * the plate (*s: the image's scene, to free). */
static streak_report *plate_frame_q(const char *dir, const char *itext, const char *ptext, const char *traj_path,
                                    double open, double shutter, int seed, int quality, scene *s)
{
    char cmd[4096], err[512], a[512], b[512], q[32] = "";
    const char *ext = quality ? "jpg" : "png";
    if (quality) snprintf(q, sizeof q, "--quality %d", quality);
    char *isc = tu_write_file(dir, "i.yaml", itext), *psc = tu_write_file(dir, "p.yaml", ptext);
    for (int w = 0; w < 2; w++) {
        snprintf(cmd, sizeof cmd, "%s --traj %s -o %s/%s.%s --open %.17g --shutter %.17g --spp 16 --seed %d %s %s -q",
                 w ? psc : isc, traj_path, dir, w ? "p" : "i", ext, open, shutter, seed, w ? "--clean-plate" : "", q);
        tu_render_ok(cmd);
    }
    cr_assert_eq(scene_load(isc, s, err, sizeof err), 0, "%s", err);
    traj t;
    cr_assert_eq(traj_read(traj_path, &t, err, sizeof err), 0, "%s", err);
    cr_assert_eq(traj_apply(s, &t, traj_path, err, sizeof err), 0, "%s", err);
    traj_free(&t);
    snprintf(a, sizeof a, "%s/i.%s", dir, ext);
    snprintf(b, sizeof b, "%s/p.%s", dir, ext);
    image_io_image img, plate;
    read_image(a, &img);
    read_image(b, &plate);
    cr_assert(img.lossy == (quality != 0) && plate.lossy == (quality != 0), "%s: lossy %d, %s: lossy %d", a, img.lossy,
              b, plate.lossy);
    streak_options o = streak_default_options();
    o.open = open;
    o.shutter = shutter;
    o.curve = s->camera.curve;
    o.rolling = s->camera.rolling;
    o.plate = &plate;
    streak_report *r = malloc(sizeof *r);
    cr_assert_eq(streak_analyse(s, &img, &o, r, err, sizeof err), 0, "%s", err);
    image_io_free(&img);
    image_io_free(&plate);
    free(isc);
    free(psc);
    return r;
}

static streak_report *plate_frame(const char *dir, const char *itext, const char *ptext, const char *traj_path,
                                  double open, double shutter, int seed, scene *s)
{
    return plate_frame_q(dir, itext, ptext, traj_path, open, shutter, seed, 0, s);
}

/* The scan's 10^5 e- plate cell (its cell index 10 in the default scan): the sensor's full well
 * (10^4 e-, the default) is a tenth of the 10^5 e- at a value of 1, so every ball clips at 0.1 of
 * full scale (code 89; docs/camera.md, "Sensor"): in the frame a ball is a flat disc, its
 * contrast centred on its silhouette, not towards the two lights as the contrast model puts it
 * for the radiance. Frame 19: the explicit close camera on the rack at 0.15 s, 180 degrees,
 * shutter ramps of 0.2 of the shutter, sensor seeds 39 and 40, render seed 20; the contrast model
 * of the radiance alone put the midpoints of the rack's balls 9 and 11 (17.7 and 15.8 px streaks
 * of balls 41 px across) 11.3 +- 2.5 px and 11.1 +- 2.4 px off. And frame 2 of the 20 e- cell
 * (index 9; sensor seeds 5 and 6, render seed 3: the explicit camera at 0.5 s, 360 degrees,
 * rolling bottom to top), where the black 8 ball's contrast lies in spots (its disc and
 * highlights; the spread of the radiance's contrast below 0.4): measured, its 1.1 px streak's
 * midpoint was 7.94 +- 2.43 px off. Frames 8 and 14: the broadcast
 * preset, 360 degrees, rolling top to bottom, at 0.15 s (the cue ball, a 6.3 px streak) and 0.6 s
 * (ball 5, 11.1 px): the sensor's clipping is not linear in the coverage, a partly covered pixel
 * of a ball brighter than the full well is full, so the streak's ends read further out (ball 5:
 * 14.1 px, both ends 1.4 px out); without that in the sigma they were 4.07 +- 1.04 px and
 * 3.02 +- 0.44 px off. Modelled with the radiance through the sensor, the spread of the radiance
 * and the clipping's term in the sigma, no ball fails. */
Test(streak_plate, a_ball_the_sensor_clips_is_a_flat_disc_to_the_contrast_model, .timeout = 600)
{
    char *dir = tu_tempdir();
    char traj_path[512], extra[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    char *text = tu_read_top("scenes/break-broadcast.yaml");
    const struct {
        const char *camera, *rolling;
        double open, angle;
        int ramp, k, electrons;
    } frames[4] = {{"  eye: [0.25, -0.62, 0.62]\n  look_at: [0.74, 0.03, 0]\n  fov: 13\n  width: 450\n  height: 300\n",
                    "", 0.15, 180.0, 1, 19, 100000},
                   {"  eye: [0.25, -0.62, 0.62]\n  look_at: [0.74, 0.03, 0]\n  fov: 13\n  width: 450\n  height: 300\n",
                    "  rolling_shutter: {readout: 0.016666666666666666, direction: bottom_to_top}\n", 0.5, 360.0, 0, 2, 20},
                   {"  preset: broadcast\n  width: 450\n  height: 300\n",
                    "  rolling_shutter: {readout: 0.016666666666666666, direction: top_to_bottom}\n", 0.15, 360.0, 0, 8,
                    100000},
                   {"  preset: broadcast\n  width: 450\n  height: 300\n",
                    "  rolling_shutter: {readout: 0.016666666666666666, direction: top_to_bottom}\n", 0.6, 360.0, 0, 14,
                    100000}};
    int measured = 0;
    for (int f = 0; f < 4; f++) {
        const double shutter = frames[f].angle / 360.0 / 30.0, ramp = 0.2 * shutter;
        const int k = frames[f].k;
        char *cam = replace_once(text, "  preset: broadcast\n  width: 640\n  height: 360\n", frames[f].camera);
        char *texts[2];
        for (int w = 0; w < 2; w++) {
            char curve[256] = "";
            if (frames[f].ramp) snprintf(curve, sizeof curve, "  shutter_curve: {open: %.17g, close: %.17g}\n", ramp, ramp);
            snprintf(extra, sizeof extra, "  spp: 16\n%s%s  sensor: {electrons: %d, seed: %d}\n", curve,
                     frames[f].rolling, frames[f].electrons, 2 * k + 1 + w);
            texts[w] = replace_once(cam, "  spp: 16\n", extra);
        }
        scene s;
        streak_report *r = plate_frame(dir, texts[0], texts[1], traj_path, frames[f].open, shutter, k + 1, &s);
        for (int i = 0; i < r->pub.nballs; i++) {
            const bs_streak_ball *bb = &r->pub.balls[i];
            cr_log_info("frame %d: ball %d %s %.3f +- %.3f (%s)", k, bb->ball, bs_verdict_name(bb->verdict),
                        bb->error_px, bb->uncertainty_px, bb->reason);
            cr_expect_neq(bb->verdict, BS_VERDICT_FAIL, "frame %d: ball %d: %s", k, bb->ball, bb->reason);
            if (k == 19 && (bb->ball == 9 || bb->ball == 11) && bb->profile.applicable) measured++;
        }
        free(r);
        scene_free(&s);
        for (int w = 0; w < 2; w++) free(texts[w]);
        free(cam);
    }
    /* and frame 19's two were measured through the plate (not left out for another reason) */
    cr_expect_eq(measured, 2, "balls 9 and 11: %d plate_profile results", measured);
    free(text);
    remove_dir(dir);
}

/* The scan's pocket plate cell (PNG at 1000 e-), its frame 36: the cue ball, captured by the
 * (+x, +y) corner pocket at 0.549 s (its centre inside the drop circle), falling, seen by the
 * overhead preset over 0.58 s + 1/120 s, a rolling shutter top to bottom over 1/60 s, sensor seeds
 * 73 and 74, render seed 37. Behind its silhouette the camera sees the pocket's hole, not the
 * cloth: the plate there is black, and the ball's contrast against it is not the contrast model's
 * against the cloth. Through the plate it gets no verdict ("no cloth behind N % of it"); measured
 * as if on the cloth its 0.25 px streak's midpoint was 1.36 +- 0.25 px off, a fail. */
Test(streak_plate, a_ball_over_a_pockets_hole_gets_no_verdict_through_the_plate, .timeout = 300)
{
    char *dir = tu_tempdir();
    char *sim = tu_program("breakshot-sim");
    char text[2048], cmd[4096], extra[512], traj_path[512];
    snprintf(text, sizeof text, TU_POCKET_SHOT_FMT, "overhead");
    char *shot = tu_write_file(dir, "shot.yaml", text);
    snprintf(traj_path, sizeof traj_path, "%s/shot.csv", dir);
    snprintf(cmd, sizeof cmd, "%s %s -o %s", sim, shot, traj_path);
    cr_assert_eq(tu_run(cmd, NULL), 0, "%s", cmd);
    char *texts[2];
    for (int w = 0; w < 2; w++) {
        snprintf(extra, sizeof extra, "  spp: 8\n  rolling_shutter: {readout: 0.016666666666666666, direction: "
                 "top_to_bottom}\n  sensor: {electrons: 1000, seed: %d}\n", w ? 74 : 73);
        texts[w] = replace_once(text, "  spp: 8\n", extra);
    }
    scene s;
    streak_report *r = plate_frame(dir, texts[0], texts[1], traj_path, 0.58, 90.0 / 360.0 / 30.0, 37, &s);
    int seen = 0;
    for (int i = 0; i < r->pub.nballs; i++) {
        const bs_streak_ball *bb = &r->pub.balls[i];
        cr_log_info("ball %d %s %.3f +- %.3f (%s)", bb->ball, bs_verdict_name(bb->verdict), bb->error_px,
                    bb->uncertainty_px, bb->reason);
        cr_expect_neq(bb->verdict, BS_VERDICT_FAIL, "ball %d: %s", bb->ball, bb->reason);
        if (bb->ball != 0) continue;
        seen = 1;
        cr_expect_eq(bb->verdict, BS_VERDICT_INCONCLUSIVE, "%s", bb->reason);
        cr_expect(strstr(bb->reason, "no cloth behind") != NULL, "%s", bb->reason);
    }
    cr_expect(seen, "no cue ball in the report");
    free(r);
    scene_free(&s);
    for (int w = 0; w < 2; w++) free(texts[w]);
    free(shot);
    free(sim);
    remove_dir(dir);
}

/* The forward model (plate_fwd_fit) is taken only where the model's contrast is the frame's: its
 * fitted gain g within PLATE_FWD_MAX_GAIN_DEV of 1. The seed scene rendered for 0.25 s (450x300,
 * 144 spp, PNG) and analysed with a scene that calls the moving ball the 9 (a white ball with a
 * yellow band) where the render has the 1 (solid yellow), and the resting 9 the 1: the geometry is
 * right, the contrast model is not. Without the gain's rule the forward model measured the 9 ball
 * 0.58 +- 0.19 px off (beyond 3 sigma; through the EXR 0.55 +- 0.19); with it plate_profile keeps
 * the ball, inconclusive. */
Test(streak_plate, a_ball_whose_contrast_the_model_gets_wrong_keeps_plate_profile, .timeout = 300)
{
    char *dir = tu_tempdir();
    char *path = tu_top("scenes/seed-motion-blur.yaml");
    const int spp = asan() ? 16 : 144;
    char args[2048];
    snprintf(args, sizeof args, "%s -o %s/img.png --shutter 0.25 --spp %d --seed 1 -q", path, dir, spp);
    tu_render_ok(args);
    snprintf(args, sizeof args, "%s -o %s/plate.png --shutter 0.25 --spp %d --seed 1 --clean-plate -q", path, dir, spp);
    tu_render_ok(args);
    FILE *f = fopen(path, "rb");
    cr_assert_not_null(f);
    static char text[16384];
    size_t n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = 0;
    char *t1 = replace_once(text, "  - number: 1\n", "  - number: 9\n");
    char *t2 = replace_once(t1, "{number: 9, ", "{number: 1, ");
    char *sc = tu_write_file(dir, "swapped.yaml", t2);
    scene s;
    char err[512];
    cr_assert_eq(scene_load(sc, &s, err, sizeof err), 0, "%s", err);
    char a[512], b[512];
    snprintf(a, sizeof a, "%s/img.png", dir);
    snprintf(b, sizeof b, "%s/plate.png", dir);
    image_io_image img, plate;
    read_image(a, &img);
    read_image(b, &plate);
    streak_report *r = analyse_with(&s, &img, &plate, 0.25);
    const bs_streak_ball *b9 = tu_streak_ball(r, 9);
    cr_log_info("ball 9: %s %.3f +- %.3f (%s)", bs_verdict_name(b9->verdict), b9->error_px, b9->uncertainty_px,
                b9->reason);
    cr_assert_neq(b9->verdict, BS_VERDICT_FAIL, "%s", b9->reason);
    if (b9->uncertainty_px > 0.0 && isfinite(b9->error_px))
        cr_assert_leq(b9->error_px, 3.0 * b9->uncertainty_px, "ball 9 off by %.3f +- %.3f px", b9->error_px,
                      b9->uncertainty_px);
    free(r);
    image_io_free(&img);
    image_io_free(&plate);
    scene_free(&s);
    free(t1);
    free(t2);
    free(sc);
    free(path);
    remove_dir(dir);
}

/* The forward model is not used on a lossy frame (image_io_image.lossy, bs_image.lossy): a JPEG's
 * chroma, in which the plate signal lies (orthogonal to the cloth's colour), is subsampled and
 * quantised, which the model does not model. The whole verifier scan on 64ebf5e failed a correct
 * ball through it: the scan's JPEG-50 plate cell at 1000 e- (its cell index 11), frame 11: the
 * overhead preset at 450x300 and 16 spp, 180 degrees at 30 fps from 0.3 s with the trapezoid
 * shutter curve (ramps of 0.2 of the shutter), no rolling shutter, sensor seeds 23 and 24, render
 * seed 12. Ball 5, alone in its band (316 of 316 pixels), fitted with a gain of 0.915 (within the
 * gain rule's 10 %), was off by 1.73 +- 0.25 px; with the sensor's tone applied after the
 * instants' sum (shade_field.linear), 1.73 +- 0.28 px: the error is the JPEG's. Asserted: the
 * image and the plate read as lossy, no ball of the frame fails, ball 5 is measured. */
Test(streak_plate, the_forward_model_is_not_used_on_a_lossy_frame, .timeout = 300)
{
    char *dir = tu_tempdir();
    char traj_path[512], extra[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    char *text = tu_read_top("scenes/break-broadcast.yaml");
    const double shutter = 180.0 / 360.0 / 30.0, ramp = 0.2 * shutter;
    const int k = 11;
    char *cam = replace_once(text, "  preset: broadcast\n  width: 640\n  height: 360\n",
                             "  preset: overhead\n  width: 450\n  height: 300\n");
    char *texts[2];
    for (int w = 0; w < 2; w++) {
        snprintf(extra, sizeof extra,
                 "  spp: 16\n  shutter_curve: {open: %.17g, close: %.17g}\n"
                 "  sensor: {electrons: 1000, full_well: 10000, seed: %d}\n", ramp, ramp, 2 * k + 1 + w);
        texts[w] = replace_once(cam, "  spp: 16\n", extra);
    }
    scene s;
    streak_report *r = plate_frame_q(dir, texts[0], texts[1], traj_path, 0.3, shutter, k + 1, 50, &s);
    int five = 0;
    for (int i = 0; i < r->pub.nballs; i++) {
        const bs_streak_ball *bb = &r->pub.balls[i];
        cr_log_info("ball %d %s %.3f +- %.3f (%s)", bb->ball, bs_verdict_name(bb->verdict), bb->error_px,
                    bb->uncertainty_px, bb->reason);
        cr_expect_neq(bb->verdict, BS_VERDICT_FAIL, "ball %d: %s", bb->ball, bb->reason);
        five += bb->ball == 5 && bb->profile.applicable;
    }
    cr_expect_eq(five, 1, "ball 5 is measured through the plate");
    free(r);
    scene_free(&s);
    for (int w = 0; w < 2; w++) free(texts[w]);
    free(cam);
    free(text);
    remove_dir(dir);
}

/* A frame of the scan's no-sensor plate cell (tools/scripts/verifier-scan.py, ELECTRONS `none`):
 * the break at 450x300 and 16 spp through `camera` (a preset's line or the explicit camera's
 * block), a box shutter of `angle` degrees at 30 fps from `open`, the rolling shutter `direction`
 * (1/60 s readout; NULL: none), no sensor model; image and clean plate of render seed `seed`, 8-bit
 * sRGB PNGs. The report (*s: the image's scene, to free). */
static streak_report *nosensor_frame(const char *dir, const char *traj_path, const char *camera, double angle,
                                     double open, const char *direction, int seed, scene *s)
{
    char *text = tu_read_top("scenes/break-broadcast.yaml");
    char cam[512], spp[256] = "  spp: 16\n";
    snprintf(cam, sizeof cam, "%s\n  width: 450\n  height: 300\n", camera);
    if (direction)
        snprintf(spp, sizeof spp, "  spp: 16\n  rolling_shutter: {readout: 0.016666666666666666, direction: %s}\n",
                 direction);
    char *a = replace_once(text, "  preset: broadcast\n  width: 640\n  height: 360\n", cam);
    char *b = replace_once(a, "  spp: 16\n", spp);
    streak_report *r = plate_frame(dir, b, b, traj_path, open, angle / 360.0 / 30.0, seed, s);
    free(b);
    free(a);
    free(text);
    return r;
}

/* The no-sensor frame's report (nosensor_frame) checked: no ball fails, ball `number` is measured
 * through the plate and, where `bound` > 0, within 2 sigma and `bound` px (INFINITY: 2 sigma only). */
static void expect_nosensor_ball(const char *camera, double angle, double open, const char *direction, int seed,
                                 int number, double bound)
{
    char *dir = tu_tempdir();
    char traj_path[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    streak_report *r = nosensor_frame(dir, traj_path, camera, angle, open, direction, seed, &s);
    for (int i = 0; i < r->pub.nballs; i++) {
        const bs_streak_ball *bb = &r->pub.balls[i];
        cr_log_info("ball %d %s %.3f +- %.3f (%s)", bb->ball, bs_verdict_name(bb->verdict), bb->error_px,
                    bb->uncertainty_px, bb->reason);
        cr_expect_neq(bb->verdict, BS_VERDICT_FAIL, "ball %d: %s", bb->ball, bb->reason);
    }
    const bs_streak_ball *b = tu_streak_ball(r, number);
    cr_assert(b && b->profile.applicable && b->uncertainty_px > 0.0, "ball %d is measured through the plate", number);
    if (bound > 0.0) {
        cr_expect_leq(b->error_px, 2.0 * b->uncertainty_px, "ball %d off by %.3f +- %.3f px", number, b->error_px,
                      b->uncertainty_px);
        if (isfinite(bound))
            cr_expect_leq(b->error_px, bound, "ball %d off by %.3f +- %.3f px", number, b->error_px, b->uncertainty_px);
    }
    free(r);
    scene_free(&s);
    remove_dir(dir);
}

static const char *k_explicit_camera = "  eye: [0.25, -0.62, 0.62]\n  look_at: [0.74, 0.03, 0]\n  fov: 13";

/* The explicit camera close on the rack at 450x300 and 16 spp, 45 degrees at 30 fps from 0.8 s, no
 * rolling shutter, through camera.sensor `sensor` (its seed keys after it: 9 for the image, 10 for
 * the plate), render seed 5, PNG: no ball fails, and ball 7 (a 1.5 px streak of a ball 40 px
 * across) passes within 2 sigma with a sigma under 0.3 px, which only the forward model gives it. */
static void expect_sensor_forward_ball(const char *sensor)
{
    char *dir = tu_tempdir();
    char traj_path[512], cam[512], extra[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    char *text = tu_read_top("scenes/break-broadcast.yaml");
    snprintf(cam, sizeof cam, "%s\n  width: 450\n  height: 300\n", k_explicit_camera);
    char *c = replace_once(text, "  preset: broadcast\n  width: 640\n  height: 360\n", cam);
    char *texts[2];
    for (int w = 0; w < 2; w++) {
        snprintf(extra, sizeof extra, "  spp: 16\n  sensor: {%s, seed: %d}\n", sensor, 9 + w);
        texts[w] = replace_once(c, "  spp: 16\n", extra);
    }
    scene s;
    streak_report *r = plate_frame(dir, texts[0], texts[1], traj_path, 0.8, 45.0 / 360.0 / 30.0, 5, &s);
    for (int i = 0; i < r->pub.nballs; i++) {
        const bs_streak_ball *bb = &r->pub.balls[i];
        cr_log_info("ball %d %s %.3f +- %.3f (%s)", bb->ball, bs_verdict_name(bb->verdict), bb->error_px,
                    bb->uncertainty_px, bb->reason);
        cr_expect_neq(bb->verdict, BS_VERDICT_FAIL, "ball %d: %s", bb->ball, bb->reason);
    }
    const bs_streak_ball *b = tu_streak_ball(r, 7);
    cr_expect_eq(b->verdict, BS_VERDICT_PASS, "%s: ball 7: %s", sensor, b->reason);
    cr_expect_lt(b->uncertainty_px, 0.3, "%s: ball 7: %s", sensor, b->reason);
    cr_expect_leq(b->error_px, 2.0 * b->uncertainty_px, "%s: ball 7: %s", sensor, b->reason);
    free(r);
    scene_free(&s);
    for (int w = 0; w < 2; w++) free(texts[w]);
    free(c);
    free(text);
    remove_dir(dir);
}

/* Through the sensor, on a lossless frame, the forward model applies: its field is the ball's linear
 * contrast at the sensor's scale and the fit applies the tone curve to each pixel's whole exposure
 * (shade_field.linear, plate_fwd_fit). A frame of the scan's 10^5 e- plate cell (full well 10^5
 * e-; expect_sensor_forward_ball), its frame 4 in a run of the seven plate cells alone. Ball 7:
 * through plate_profile (the forward model kept off through the sensor, as before) 2.28 +- 37.2 px,
 * inconclusive; through the forward model 0.020 +- 0.089 px, a pass (over that cell's 20 frames the
 * fitted gains of the PNG frames lie within 0.97-1.03 but for a few, as without a sensor). */
Test(streak_plate, the_forward_model_takes_the_sensor_on_a_lossless_frame, .timeout = 300)
{
    expect_sensor_forward_ball("electrons: 100000, full_well: 100000");
}

/* The same frame through the ACES tone curve at 1000 e- (the default full well): the curve bends,
 * so the model's contrast is the frame's only through it. Ball 7 passes 0.003 +- 0.102 px (render
 * seeds 5, 11, 17 with sensor seeds 2k - 1, 2k: 0.003 +- 0.102, 0.162 +- 0.119, 0.080 +- 0.095 px);
 * with the curve left out of the fit (the signal taken as g I, linear) the gain leaves the gain
 * rule's 10 % and ball 7 is plate_profile's, sigma over 0.5 px, inconclusive, on all three. */
Test(streak_plate, the_forward_model_fits_through_the_sensors_tone_curve, .timeout = 300)
{
    expect_sensor_forward_ball("electrons: 1000, tone: aces");
}


/* Under a rolling shutter image row y is seen row_s (y - c_y) after the world time of the ball's
 * centre, and the forward model's contrast field is the ball posed row by row at those times (the
 * silhouette's shear and the number's spin), from the instant's world time (streak_prediction.w),
 * not from the shutter clock's row-0 time (p.t). The scan's no-sensor cell, frame 5: the explicit
 * camera close on the rack, 180 degrees from 1.0 s, read bottom to top (row 0 read 1/60 s after
 * the last), render seed 6; ball 7, a 5.6 px streak of a ball 40 px across, alone in its band.
 * With the fields posed at p.t (up to 17 ms early) it read 0.267 +- 0.076 px off (z 3.5; over
 * render seeds 6 + 1000 j, j = 0-7: mean error 0.27 px, RMS z 3.75); posed at each row's world
 * time 0.025 +- 0.077 px (those seeds: 0.053 px, RMS z 1.03); at the world time without the rows'
 * own times 0.284 +- 0.076 px. Asserted: ball 7 measured through the plate, within 2 sigma and
 * 0.15 px, and no ball fails. */
Test(streak_plate, the_forward_model_sees_each_row_of_a_rolling_shutter_at_its_time, .timeout = 300)
{
    expect_nosensor_ball(k_explicit_camera, 180.0, 1.0, "bottom_to_top", 6, 7, 0.15);
}

/* A streak much shorter than the ball depends on its length at second order, so noise that
 * lengthens the forward fit shrinks the spread linearised at the fit; its sigma is the larger of
 * that and the spread at the prediction's stretch (cov_pred, as on the coverage path). The scan's
 * no-sensor cell's frame 16 without its rolling shutter: the overhead preset, 45 degrees from
 * 1.0 s, render seed 1017; ball 4's 0.31 px streak read "off by 1.60 +- 0.21 px", a false fail,
 * with the fit's spread alone before the field's 0.2 px cells and the numbers' ink; on this tree
 * 0.765 +- 0.223 px (z 3.4) with it alone, 0.765 +- 0.722 px with the prediction's. Asserted: no
 * ball fails, ball 4 within 2 sigma. */
Test(streak_plate, a_short_streak_through_the_forward_model_takes_the_predictions_spread, .timeout = 300)
{
    expect_nosensor_ball("  preset: overhead", 45.0, 1.0, NULL, 1017, 4, INFINITY);
}

/* The forward model's contrast field shades each disc with its number's ink as the renderer draws
 * it (common/glyphs.h's masks, rt_glyph_ink), not a white disc. The scan's no-sensor cell, frame
 * 17: the explicit camera close on the rack, 180 degrees from 1.2 s, read bottom to top, render
 * seed 18; ball 7 (maroon, its white disc and black 7 towards the camera), a 5.8 px streak of a
 * ball 40 px across, alone in its band. With white discs it read 0.211 +- 0.070 px off (over
 * render seeds 18 + 1000 j, j = 0-3: 0.11-0.23 px, z 1.5-3.2; at 144 spp 0.19-0.22 px at sigma
 * 0.035, z 5-6, and 0.05-0.08 px when rendered without the ink); with the ink 0.061 +- 0.051 px
 * (j = 0-7: mean 0.057 px, RMS z 1.24; at 144 spp 0.04-0.07 px at sigma 0.023). Asserted: ball 7
 * within 2 sigma and 0.12 px, no ball fails. */
Test(streak_plate, the_forward_model_shades_the_numbers_ink, .timeout = 300)
{
    expect_nosensor_ball(k_explicit_camera, 180.0, 1.2, "bottom_to_top", 18, 7, 0.12);
}

/* The forward model's contrast field is fine enough (SHADE_FIELD_CELL_PX): the seed's 1 ball on
 * its own as a white ball without a number (the seed camera on a plain cloth, at rest until 0.2 s,
 * then 33.7 px to the right by 0.25 s), rendered for 0.25 s at 450x300 and 576 spp with render
 * seeds 1-3, EXR, against the clean plate of each seed. Its end through the plate must be where
 * the trajectory puts it on average over the seeds: within 0.025 px (each seed's sigma about
 * 0.03 px). With 0.3 px cells the end read 0.056 px long on average (0.057, 0.053, 0.058); with
 * 0.2 px cells -0.008. Under the ASan lane (16 spp) the ball is only required not to fail. */
Test(streak_plate, the_forward_models_field_puts_the_streaks_end_where_it_is, .timeout = 300)
{
    char *dir = tu_tempdir();
    char *path = write_scene(dir, "alone.yaml", 450, 300,
                             "  - number: 0\n    keyframes:\n      - {t: 0.2, at: [0, 0]}\n      - {t: 1.3, at: [1.5, 0]}\n");
    scene s;
    char err[512];
    cr_assert_eq(scene_load(path, &s, err, sizeof err), 0, "%s", err);
    const int spp = asan() ? 16 : 576, nseed = asan() ? 1 : 3;
    double sum = 0.0;
    for (int seed = 1; seed <= nseed; seed++) {
        char args[2048], a[512], b[512];
        snprintf(a, sizeof a, "%s/img%d.exr", dir, seed);
        snprintf(b, sizeof b, "%s/plate%d.exr", dir, seed);
        snprintf(args, sizeof args, "%s -o %s --shutter 0.25 --spp %d --seed %d -q", path, a, spp, seed);
        tu_render_ok(args);
        snprintf(args, sizeof args, "%s -o %s --shutter 0.25 --spp %d --seed %d --clean-plate -q", path, b, spp, seed);
        tu_render_ok(args);
        image_io_image img, plate;
        read_image(a, &img);
        read_image(b, &plate);
        streak_report *r = analyse_with(&s, &img, &plate, 0.25);
        const bs_streak_ball *b0 = tu_streak_ball(r, 0);
        const double de = b0->measured.end_px[0] - b0->expected.end_px[0];
        cr_log_info("seed %d: %s, end %+.3f px, %.3f +- %.3f px (%s)", seed, bs_verdict_name(b0->verdict), de,
                    b0->error_px, b0->uncertainty_px, b0->reason);
        cr_assert_neq(b0->verdict, BS_VERDICT_FAIL, "%s", b0->reason);
        if (!asan()) {
            cr_assert_eq(b0->verdict, BS_VERDICT_PASS, "%s", b0->reason);
            cr_assert_lt(b0->uncertainty_px, 0.05, "sigma %.3f px", b0->uncertainty_px);
        }
        sum += de;
        free(r);
        image_io_free(&img);
        image_io_free(&plate);
    }
    if (!asan())
        cr_assert_leq(fabs(sum / nseed), 0.025, "the end read %+.3f px off on average over %d seeds", sum / nseed, nseed);
    scene_free(&s);
    free(path);
    remove_dir(dir);
}
