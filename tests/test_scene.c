/* test_scene.c — the scene parser: values, defaults, and one message per kind of bad input. */
#include <criterion/criterion.h>
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "scene.h"
#include "testutil.h"

static int load_text(const char *text, scene *s, char *err, size_t errlen, char **path)
{
    char *dir = tu_tempdir();
    *path = tu_write_file(dir, "scene.yaml", text);
    free(dir);
    return scene_load(*path, s, err, errlen);
}

/* Expect scene_load to fail with "PATH:LINE:COL: ..." containing `what`. */
static void expect_error(const char *text, int line, int col, const char *what)
{
    scene s;
    char err[1024], *path;
    int rc = load_text(text, &s, err, sizeof err, &path);
    cr_assert_eq(rc, -1, "accepted a bad scene:\n%s", text);
    char prefix[600];
    if (line > 0)
        snprintf(prefix, sizeof prefix, "%s:%d:%d: ", path, line, col);
    else /* the parser library chooses the position */
        snprintf(prefix, sizeof prefix, "%s:", path);
    cr_expect(strncmp(err, prefix, strlen(prefix)) == 0, "expected the message to start with '%s', got '%s'", prefix,
              err);
    cr_expect(strstr(err, what) != NULL, "expected '%s' in '%s'", what, err);
    free(path);
}

Test(scene_parse, seed_scene_values)
{
    scene s;
    char err[1024];
    char *path = tu_top("scenes/seed-motion-blur.yaml");
    cr_assert_eq(scene_load(path, &s, err, sizeof err), 0, "%s", err);
    cr_expect_eq(s.nballs, 16);
    cr_expect_eq(s.camera.width, 450);
    cr_expect_eq(s.camera.height, 300);
    cr_expect_eq(s.camera.spp, 144);
    cr_expect_float_eq(s.camera.fov, 28.0 * PI / 180.0, 1e-15);
    cr_expect_float_eq(s.camera.shutter, 0.5, 0.0);
    int cue = scene_find_ball(&s, 0), one = scene_find_ball(&s, 1);
    cr_assert(cue >= 0 && one >= 0);
    cr_expect_eq(s.balls[cue].nkeys, 2);
    cr_expect_float_eq(s.balls[cue].keys[1].t, 0.25, 0.0);
    cr_expect_float_eq(s.balls[cue].keys[1].p.x, -0.05715, 0.0);
    /* [x, y] rests on the bed: z = R */
    cr_expect_float_eq(s.balls[cue].keys[0].p.z, SCENE_BALL_RADIUS, 0.0);
    cr_expect_float_eq(s.balls[one].keys[1].p.x, 1.5, 0.0);
    cr_expect_eq(s.table.kind, SCENE_TABLE_CLOTH);
    scene_free(&s);
    free(path);
}

Test(scene_parse, empty_file_is_all_defaults)
{
    scene s, d;
    char err[1024], *path;
    cr_assert_eq(load_text("", &s, err, sizeof err, &path), 0, "%s", err);
    scene_defaults(&d);
    cr_expect_eq(s.camera.width, d.camera.width);
    cr_expect_eq(s.table.kind, SCENE_TABLE_POOL);
    cr_expect_float_eq(s.table.length, 2.54, 0.0);
    cr_expect_float_eq(s.table.width, 1.27, 0.0);
    cr_expect_float_eq(s.physics.mu_slide, 0.2, 0.0);
    cr_expect_eq(s.nballs, 0);
    scene_free(&s);
    free(path);
}

Test(scene_parse, orientation_axis_angle)
{
    scene s;
    char err[1024], *path;
    cr_assert_eq(load_text("balls:\n  - {number: 3, at: [0, 0], orientation: {axis: [0, 0, 2], angle: 90}}\n", &s,
                           err, sizeof err, &path),
                 0, "%s", err);
    /* 90 degrees about z takes local x to world y */
    vec3 v = q_rotate(s.balls[0].keys[0].q, v3(1, 0, 0));
    cr_expect_float_eq(v.x, 0.0, 1e-15);
    cr_expect_float_eq(v.y, 1.0, 1e-15);
    scene_free(&s);
    free(path);
}

Test(scene_errors, unknown_key)
{
    expect_error("camera:\n  eye: [0, -1, 1]\n  fob: 30\n", 3, 3, "unknown key 'fob' in camera");
}

Test(scene_errors, unknown_top_key)
{
    expect_error("ballz: []\n", 1, 1, "unknown key 'ballz'");
}

Test(scene_errors, wrong_type)
{
    expect_error("camera:\n  fov: wide\n", 2, 8, "camera.fov: expected a number");
    expect_error("camera:\n  eye: 3\n", 2, 8, "camera.eye: expected a list of 3 numbers");
}

Test(scene_errors, negative_radius)
{
    expect_error("balls:\n  - {number: 1, radius: -0.02, at: [0, 0]}\n", 2, 25, "must be greater than 0");
}

Test(scene_errors, zero_image_size)
{
    expect_error("camera: {width: 0}\n", 1, 17, "camera.width: must be in [1, 65536]");
}

Test(scene_errors, non_finite)
{
    expect_error("camera: {shutter: .nan}\n", 1, 19, "not a finite number");
    expect_error("camera: {eye: [0, .inf, 1]}\n", 1, 19, "not a finite number");
}

Test(scene_errors, overlapping_balls)
{
    expect_error("balls:\n  - {number: 1, at: [0, 0]}\n  - {number: 2, at: [0.05, 0]}\n", 3, 6,
                 "ball 2 overlaps ball 1");
}

Test(scene_errors, keyframes_out_of_order)
{
    expect_error("balls:\n  - number: 0\n    keyframes:\n      - {t: 0.5, at: [0, 0]}\n      - {t: 0.5, at: [1, 0]}\n", 5,
                 10, "does not come after the previous keyframe");
}

Test(scene_errors, duplicate_number_and_range)
{
    expect_error("balls:\n  - {number: 4, at: [0, 0]}\n  - {number: 4, at: [1, 0]}\n", 3, 6, "number already used");
    expect_error("balls:\n  - {number: 16, at: [0, 0]}\n", 2, 14, "must be in [0, 15]");
}

Test(scene_errors, yaml_syntax)
{
    /* where the library detects the error: the end of the file for an open bracket (any place is
     * fine there), the offending token for the others, which we can point at */
    expect_error("camera: {eye: [0, 1\n", 0, 0, "YAML syntax");
    expect_error("camera:\n  eye: [0, 1, 2]\n   fov: 3\n", 3, 4, "YAML syntax"); /* the misindented key */
    expect_error("camera: x: y\n", 1, 10, "YAML syntax");                      /* the second colon */
}

Test(scene_errors, missing_file)
{
    scene s;
    char err[512];
    cr_assert_eq(scene_load("/nonexistent/x.yaml", &s, err, sizeof err), ST_IO);
    cr_expect(strstr(err, "/nonexistent/x.yaml: cannot open") != NULL, "%s", err);
}

/* scene_ball_pose: clamped before the first key, exact at keys, linear between, held after. */
Test(scene_pose, interpolation_and_clamping)
{
    scene_ball b = {.number = 0, .radius = 0.03, .nkeys = 3};
    scene_key k[3] = {{1.0, {0, 0, 0.03}, {1, 0, 0, 0}},
                      {2.0, {1, 0, 0.03}, {1, 0, 0, 0}},
                      {4.0, {1, 2, 0.03}, {1, 0, 0, 0}}};
    b.keys = k;
    vec3 p;
    quat q;
    scene_ball_pose(&b, -5.0, &p, &q);
    cr_expect(p.x == 0.0 && p.y == 0.0);
    scene_ball_pose(&b, 1.0, &p, &q);
    cr_expect(p.x == 0.0);
    scene_ball_pose(&b, 1.25, &p, &q);
    cr_expect_float_eq(p.x, 0.25, 1e-15);
    scene_ball_pose(&b, 2.0, &p, &q);
    cr_expect(p.x == 1.0 && p.y == 0.0);
    scene_ball_pose(&b, 3.0, &p, &q);
    cr_expect_float_eq(p.y, 1.0, 1e-15);
    cr_expect(p.x == 1.0);
    scene_ball_pose(&b, 4.0, &p, &q);
    cr_expect(p.y == 2.0);
    scene_ball_pose(&b, 100.0, &p, &q);
    cr_expect(p.x == 1.0 && p.y == 2.0);
}

/* Orientation is slerped: halfway between identity and a 90 degree turn about z is 45 degrees. */
Test(scene_pose, slerp_orientation)
{
    scene_key k[2] = {{0.0, {0, 0, 0.03}, {1, 0, 0, 0}}, {1.0, {0, 0, 0.03}, {0, 0, 0, 0}}};
    k[1].q = q_axis_angle(v3(0, 0, 1), PI / 2);
    scene_ball b = {.number = 0, .radius = 0.03, .nkeys = 2, .keys = k};
    vec3 p;
    quat q;
    scene_ball_pose(&b, 0.5, &p, &q);
    vec3 v = q_rotate(q, v3(1, 0, 0));
    cr_expect_float_eq(atan2(v.y, v.x), PI / 4, 1e-12);
    cr_expect_float_eq(sqrt(q_dot(q, q)), 1.0, 1e-14);
}

Test(scene_errors, a_second_document_is_an_error)
{
    expect_error("camera: {fov: 30}\n---\ncamera: {fovv: 40}\n", 3, 1, "one YAML document");
}

Test(scene_errors, degenerate_camera)
{
    expect_error("camera: {eye: [0, 0, 1], look_at: [0, 0, 0]}\n", 1, 10, "up is parallel to the viewing direction");
    expect_error("camera: {eye: [1, 2, 3], look_at: [1, 2, 3]}\n", 1, 10, "eye and look_at are the same point");
}

Test(scene_errors, shot_before_the_world_starts)
{
    expect_error("shot: {t: -1, speed: 1}\nballs:\n  - {number: 0, at: [0, 0]}\n", 1, 11,
                 "shot.t: must not be negative");
}

Test(scene_errors, a_folder_is_not_a_scene)
{
    scene s;
    char err[512];
    char *dir = tu_tempdir();
    cr_assert_eq(scene_load(dir, &s, err, sizeof err), -1);
    cr_expect(strstr(err, "not a regular file") != NULL, "%s", err);
    rmdir(dir);
    free(dir);
}

/* physics.ball_friction: the speed model by default with Alciatore's TP A.14 constants, the
 * constant model on request, and the fit's ranges */
Test(scene_parse, ball_friction_model_and_fit)
{
    scene s;
    char err[1024], *path;
    cr_assert_eq(load_text("physics: {}\n", &s, err, sizeof err, &path), 0, "%s", err);
    cr_expect_eq(s.physics.ball_friction, SCENE_BALL_FRICTION_SPEED);
    cr_expect_float_eq(s.physics.mu_ball_a, 0.00995, 0.0);
    cr_expect_float_eq(s.physics.mu_ball_b, 0.108, 0.0);
    cr_expect_float_eq(s.physics.mu_ball_c, 1.088, 0.0);
    scene_free(&s);
    free(path);
    cr_assert_eq(load_text("physics:\n  ball_friction: constant\n  mu_ball: 0.05\n  ball_friction_fit: [0.01, 0.1, 2]\n",
                           &s, err, sizeof err, &path),
                 0, "%s", err);
    cr_expect_eq(s.physics.ball_friction, SCENE_BALL_FRICTION_CONSTANT);
    cr_expect_float_eq(s.physics.mu_ball, 0.05, 0.0);
    cr_expect_float_eq(s.physics.mu_ball_c, 2.0, 0.0);
    scene_free(&s);
    free(path);
}

Test(scene_errors, ball_friction_bad_model_and_fit)
{
    expect_error("physics:\n  ball_friction: marlow\n", 2, 18, "expected one of speed, constant");
    expect_error("physics:\n  ball_friction_fit: [1.5, 1, 1]\n", 2, 23, "a + b at most 2");
    expect_error("physics:\n  ball_friction_fit: [0.01, 0.1, -1]\n", 2, 23, "c must lie in [0, 100] s/m");
    expect_error("physics:\n  ball_friction_fit: [0.01, 0.1]\n", 2, 23, "expected 3 numbers");
}

/* shot.cue: the cue strike's keys, defaults (pooltool's cue) and bad input with file:line:col */
Test(scene_parse, shot_cue)
{
    scene s;
    char err[1024], *path;
    cr_assert_eq(load_text("balls:\n  - {number: 0, at: [0, 0]}\nshot:\n  cue: {speed: 2.5, aim: 90, a: 0.1, b: -0.2}\n",
                           &s, err, sizeof err, &path),
                 0, "%s", err);
    cr_expect(s.shot.cue.present);
    cr_expect_float_eq(s.shot.cue.speed, 2.5, 0.0);
    cr_expect_float_eq(s.shot.cue.aim, PI / 2, 1e-15);
    cr_expect_float_eq(s.shot.cue.a, 0.1, 0.0);
    cr_expect_float_eq(s.shot.cue.b, -0.2, 0.0);
    cr_expect_float_eq(s.shot.cue.mass, 0.567, 0.0);
    scene_free(&s);
    free(path);
    expect_error("balls:\n  - {number: 0, at: [0, 0]}\nshot:\n  cue: {speed: 2, a: 0.4, b: 0.4}\n", 4, 9,
                 "beyond the miscue limit");
    expect_error("balls:\n  - {number: 0, at: [0, 0]}\nshot:\n  speed: 2\n  cue: {speed: 2}\n", 5, 9,
                 "either shot.cue or speed");
    expect_error("shot:\n  cue: {a: 0.6}\n", 2, 12, "shot.cue.a");
}
