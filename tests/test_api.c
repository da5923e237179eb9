/* test_api.c — the public C API (include/breakshot/breakshot.h), checked against closed forms
 * and geometry: a straight shot's time to rest and distance (REFERENCE.md's sliding/rolling
 * formulas), a streak's length under a camera looking straight down (pinhole projection of a
 * plane parallel to the image), status codes and messages at each boundary, trajectories through
 * rows and files, and the same bytes from renders run in two threads at once as one after the
 * other. */
#include <criterion/criterion.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "breakshot/breakshot.h"
#include "glyphs.h"
#include "image_io.h"
#include "scene.h"
#include "testutil.h"

/* One ball on an endless cloth, struck centrally along +x at 2 m/s. */
static const char *straight_shot = "table: {kind: cloth}\n"
                                   "shot: {ball: 0, speed: 2.0, aim: 0}\n"
                                   "balls:\n"
                                   "  - {number: 0, at: [0.0, 0.0]}\n";

static bs_scene *yaml_scene(const char *text, const char *name)
{
    bs_error e;
    bs_scene *s = NULL;
    cr_assert_eq(bs_scene_from_yaml(text, (size_t)-1, name, &s, &e), BS_OK, "%s", e.message);
    cr_assert_eq(e.status, BS_OK);
    cr_assert_str_empty(e.message);
    return s;
}

/* Time and distance to rest of a ball struck centrally at v0 on the cloth (uniform sphere): it
 * slides for 2 v0 / (7 mu_s g) over 12 v0^2 / (49 mu_s g), then rolls from 5/7 v0 to rest at a
 * deceleration mu_r g. */
static void straight_shot_rest(double v0, double *t, double *d)
{
    scene_physics ph;
    scene_physics_defaults(&ph);
    double ts = 2.0 * v0 / (7.0 * ph.mu_slide * ph.g), ds = 12.0 * v0 * v0 / (49.0 * ph.mu_slide * ph.g);
    double vr = 5.0 / 7.0 * v0;
    *t = ts + vr / (ph.mu_roll * ph.g);
    *d = ds + vr * vr / (2.0 * ph.mu_roll * ph.g);
}

Test(api, status_names)
{
    const char *want[7] = {"ok", "input", "nomem", "io", "limit", "unsupported", "cancelled"};
    for (int k = 0; k < 7; k++) cr_expect_str_eq(bs_status_name((bs_status)k), want[k]);
    cr_expect_str_eq(bs_status_name((bs_status)77), "unknown");
    cr_expect_str_eq(bs_version(), BS_VERSION_STRING);
}

Test(api, scene_errors_name_the_place_and_the_kind)
{
    bs_error e;
    bs_scene *s = (bs_scene *)&e; /* must come back NULL */
    /* "camera: {spp: " is 14 characters: the bad value starts at column 15 */
    cr_assert_eq(bs_scene_from_yaml("camera: {spp: -3}\n", (size_t)-1, "inline.yaml", &s, &e), BS_ERR_INPUT);
    cr_expect_null(s);
    cr_expect_eq(e.status, BS_ERR_INPUT);
    cr_expect(strncmp(e.message, "inline.yaml:1:15: ", 18) == 0, "%s", e.message);
    /* no name: the messages say <string> */
    cr_assert_eq(bs_scene_from_yaml("balls: [\n", (size_t)-1, NULL, &s, &e), BS_ERR_INPUT);
    cr_expect(strncmp(e.message, "<string>:2:1: ", 14) == 0, "%s", e.message);
    /* a length shorter than the text: only that much is parsed */
    const char *two = "camera: {spp: 16}\ncamera: {spp: 32}\n";
    cr_assert_eq(bs_scene_from_yaml(two, 18, "cut.yaml", &s, &e), BS_OK, "%s", e.message);
    cr_expect_eq(bs_scene_get_info(s).spp, 16);
    cr_expect_str_eq(bs_scene_get_info(s).name, "cut.yaml");
    bs_scene_free(s);
    /* a file that is not there is an I/O failure, a folder is bad input */
    cr_assert_eq(bs_scene_load("/nonexistent/x.yaml", &s, &e), BS_ERR_IO);
    cr_expect(strstr(e.message, "/nonexistent/x.yaml: cannot open") == e.message, "%s", e.message);
    char *dir = tu_tempdir();
    cr_assert_eq(bs_scene_load(dir, &s, &e), BS_ERR_INPUT);
    rmdir(dir);
    free(dir);
    /* NULL error objects are allowed */
    cr_expect_eq(bs_scene_load("/nonexistent/x.yaml", &s, NULL), BS_ERR_IO);
}

Test(api, a_straight_shot_comes_to_rest_when_and_where_the_closed_form_says)
{
    bs_scene *s = yaml_scene(straight_shot, "shot.yaml");
    const double speeds[2] = {2.0, 0.7}; /* the scene's, then an override */
    for (int k = 0; k < 2; k++) {
        bs_sim_def d = bs_sim_def_default(s);
        cr_assert_float_eq(d.shot.speed, 2.0, 0.0);
        d.shot.speed = speeds[k];
        bs_traj *t;
        bs_sim_stats st;
        bs_error e;
        cr_assert_eq(bs_simulate(s, &d, &t, &st, &e), BS_OK, "%s", e.message);
        double t_rest, d_rest;
        straight_shot_rest(speeds[k], &t_rest, &d_rest);
        cr_expect(st.at_rest);
        cr_expect_eq(st.cap, BS_CAP_NONE);
        cr_expect(fabs(st.time_to_rest - t_rest) < 1e-9, "v0 %g: at rest after %.12g s, closed form %.12g s", speeds[k],
                  st.time_to_rest, t_rest);
        cr_expect_eq(st.events, 3, "strike, roll, stop: %ld events", st.events);
        cr_expect_eq(st.ball_ball, 0);
        cr_expect_eq(st.cushion, 0);
        /* the events, in order */
        size_t ne;
        const bs_event *ev = bs_traj_events(t, &ne);
        cr_assert_eq(ne, 3);
        cr_expect_eq(ev[0].type, BS_EVENT_STRIKE);
        cr_expect_eq(ev[1].type, BS_EVENT_ROLL);
        cr_expect_eq(ev[2].type, BS_EVENT_STOP);
        cr_expect(fabs(ev[2].t - t_rest) < 1e-9);
        /* the rows: the last key is where the ball stops, the states go sliding, rolling, stationary */
        size_t n = bs_traj_row_count(t);
        cr_assert_gt(n, 2);
        bs_key *rows = calloc(n, sizeof *rows);
        cr_assert_eq(bs_traj_copy_rows(t, rows, n), n);
        cr_expect(fabs(rows[n - 1].x - d_rest) < 1e-9, "stopped at x = %.12g m, closed form %.12g m", rows[n - 1].x,
                  d_rest);
        cr_expect(fabs(rows[n - 1].y) < 1e-12);
        cr_expect_eq(rows[0].state, BS_STATE_SLIDING);
        cr_expect_eq(rows[n - 1].state, BS_STATE_STATIONARY);
        cr_expect_str_eq(bs_state_name((bs_state)rows[n - 2].state), "rolling");
        free(rows);
        bs_traj_free(t);
    }
    /* the aim turns the path: at 90 degrees the ball ends on +y */
    bs_sim_def d = bs_sim_def_default(s);
    d.shot.aim_deg = 90.0;
    bs_traj *t;
    bs_error e;
    cr_assert_eq(bs_simulate(s, &d, &t, NULL, &e), BS_OK, "%s", e.message);
    double p[3], q[4], t_rest, d_rest;
    straight_shot_rest(2.0, &t_rest, &d_rest);
    cr_assert_eq(bs_traj_pose(t, 0, 1e3, p, q, &e), BS_OK, "%s", e.message);
    cr_expect(fabs(p[0]) < 1e-9 && fabs(p[1] - d_rest) < 1e-9, "ended at (%g, %g)", p[0], p[1]);
    cr_expect_eq(bs_traj_pose(t, 7, 0.0, p, q, &e), BS_ERR_INPUT);
    bs_traj_free(t);
    bs_scene_free(s);
}

Test(api, bad_simulation_defs_are_refused)
{
    bs_scene *s = yaml_scene(straight_shot, "shot.yaml");
    bs_traj *t = (bs_traj *)s;
    bs_error e;
    bs_sim_def d = bs_sim_def_default(s);
    d.shot.side = 1.5;
    cr_expect_eq(bs_simulate(s, &d, &t, NULL, &e), BS_ERR_INPUT);
    cr_expect_null(t);
    cr_expect(strstr(e.message, "shot.yaml: shot: side 1.5") == e.message, "%s", e.message);
    d = bs_sim_def_default(s);
    d.until = NAN;
    cr_expect_eq(bs_simulate(s, &d, &t, NULL, &e), BS_ERR_INPUT);
    d = bs_sim_def_default(s);
    d.keyframe_tolerance = 0.0;
    cr_expect_eq(bs_simulate(s, &d, &t, NULL, &e), BS_ERR_INPUT);
    d = bs_sim_def_default(s);
    d.integrator = BS_INTEGRATOR_STEP;
    d.dt = 1e-12;
    cr_expect_eq(bs_simulate(s, &d, &t, NULL, &e), BS_ERR_INPUT);
    d = bs_sim_def_default(s);
    d.shot.ball = 9;
    cr_expect_eq(bs_simulate(s, &d, &t, NULL, &e), BS_ERR_INPUT);
    cr_expect(strstr(e.message, "no ball 9") != NULL, "%s", e.message);
    bs_scene_free(s);
}

Test(api, the_event_cap_is_a_limit_with_the_trajectory_so_far)
{
    char *path = tu_top("scenes/break.yaml");
    bs_scene *s;
    bs_error e;
    cr_assert_eq(bs_scene_load(path, &s, &e), BS_OK, "%s", e.message);
    bs_sim_def d = bs_sim_def_default(s);
    d.max_events = 10;
    bs_traj *t;
    bs_sim_stats st;
    cr_assert_eq(bs_simulate(s, &d, &t, &st, &e), BS_ERR_LIMIT, "%s", e.message);
    cr_assert_not_null(t);
    cr_expect_eq(st.cap, BS_CAP_EVENTS);
    cr_expect(st.events >= 10 && st.events <= 11, "%ld events with a cap of 10", st.events);
    cr_expect(!st.at_rest && isnan(st.time_to_rest));
    cr_expect(st.end_time < 0.2, "stopped at %g s, long before the balls rest", st.end_time);
    cr_expect(strstr(e.message, "the event cap of") != NULL, "%s", e.message);
    cr_expect_eq(bs_traj_ball_count(t), 16);
    bs_traj_free(t);
    bs_scene_free(s);
    free(path);
}

Test(api, trajectories_through_rows_and_files)
{
    const bs_key rows[4] = {
        {.ball = 3, .state = BS_STATE_ROLLING, .t = 0.0, .x = 0.0, .y = 0.0, .z = 0.028575, .qw = 1},
        {.ball = 0, .state = BS_STATE_SLIDING, .t = 0.25, .x = -1.0 / 3.0, .y = 0.1, .z = 0.028575, .qw = 1},
        {.ball = 3, .state = BS_STATE_STATIONARY, .t = 2.0, .x = 1.0, .y = -0.5, .z = 0.028575, .qw = 1},
        {.ball = 0, .state = BS_STATE_UNKNOWN, .t = 0.5, .x = 0.2, .y = 0.1, .z = 0.028575, .qw = 0, .qz = 1},
    };
    bs_traj *t;
    bs_error e;
    cr_assert_eq(bs_traj_from_rows(rows, 4, "mine", &t, &e), BS_OK, "%s", e.message);
    cr_expect_eq(bs_traj_ball_count(t), 2);
    cr_expect_eq(bs_traj_ball_number(t, 0), 0); /* ascending numbers */
    cr_expect_eq(bs_traj_ball_number(t, 1), 3);
    cr_expect_eq(bs_traj_ball_number(t, 2), -1);
    cr_expect_eq(bs_traj_key_count(t, 3), 2);
    cr_expect_eq(bs_traj_key_count(t, 5), 0);
    /* linear centre between keys, held outside them */
    double p[3], q[4];
    cr_assert_eq(bs_traj_pose(t, 3, 0.5, p, q, &e), BS_OK);
    cr_expect(p[0] == 0.25 && p[1] == -0.125, "(%g, %g)", p[0], p[1]);
    cr_assert_eq(bs_traj_pose(t, 3, -1.0, p, q, &e), BS_OK);
    cr_expect(p[0] == 0.0 && p[1] == 0.0);
    cr_assert_eq(bs_traj_pose(t, 3, 9.0, p, q, &e), BS_OK);
    cr_expect(p[0] == 1.0 && p[1] == -0.5);
    /* through the CSV and back: exact doubles, states kept */
    char *dir = tu_tempdir();
    char path[600], events[600];
    snprintf(path, sizeof path, "%s/t.csv", dir);
    snprintf(events, sizeof events, "%s/e.csv", dir);
    cr_assert_eq(bs_traj_write(t, path, events, &e), BS_OK, "%s", e.message);
    bs_traj *r;
    cr_assert_eq(bs_traj_read(path, &r, &e), BS_OK, "%s", e.message);
    bs_key back[4];
    cr_assert_eq(bs_traj_copy_rows(r, back, 4), 4);
    const int order[4] = {1, 3, 0, 2}; /* ball 0's rows, then ball 3's */
    for (int k = 0; k < 4; k++) {
        const bs_key *a = &rows[order[k]], *b = &back[k];
        cr_expect(a->ball == b->ball && a->state == b->state && a->t == b->t && a->x == b->x && a->y == b->y &&
                      a->z == b->z && a->qw == b->qw && a->qz == b->qz,
                  "row %d", k);
    }
    bs_traj_free(r);
    /* the same file twice, a folder that does not exist: refused, nothing written */
    cr_expect_eq(bs_traj_write(t, path, path, &e), BS_ERR_INPUT);
    char bad[700];
    snprintf(bad, sizeof bad, "%s/nope/e.csv", dir);
    snprintf(path, sizeof path, "%s/u.csv", dir);
    cr_expect_eq(bs_traj_write(t, path, bad, &e), BS_ERR_IO);
    cr_expect(access(path, F_OK) != 0, "the trajectory was written although its events were not");
    /* bad rows */
    bs_key twice[2] = {rows[0], rows[0]};
    cr_expect_eq(bs_traj_from_rows(twice, 2, "mine", &r, &e), BS_ERR_INPUT);
    cr_expect(strstr(e.message, "mine: row 1: ball 3: time 0 does not come after") == e.message, "%s", e.message);
    bs_key skew = rows[0];
    skew.qw = 2.0;
    cr_expect_eq(bs_traj_from_rows(&skew, 1, NULL, &r, &e), BS_ERR_INPUT);
    cr_expect(strstr(e.message, "<rows>: row 0: orientation") == e.message, "%s", e.message);
    bs_traj_free(r);
    bs_traj_free(t);
    snprintf(path, sizeof path, "rm -rf '%s'", dir);
    cr_expect_eq(system(path), 0);
    free(dir);
}

/* A camera straight down at height H over an endless cloth, ball 1 moving along x at the image
 * centre, ball 2 at rest. */
static const char *down_scene = "camera: {eye: [0, 0, 2.0], look_at: [0, 0, 0], up: [0, 1, 0], fov: 30,\n"
                                "         width: 160, height: 120, shutter_open: 0.25, shutter: 0.5, spp: 64}\n"
                                "table: {kind: cloth}\n"
                                "balls:\n"
                                "  - number: 1\n"
                                "    keyframes:\n"
                                "      - {t: 0.0, at: [-0.1, 0.0]}\n"
                                "      - {t: 1.0, at: [0.1, 0.0]}\n"
                                "  - {number: 2, at: [0.0, 0.2]}\n";

/* bs_traj_rates against the keys' own closed form: ball 5 moves (0, 0) -> (1, 2) m in 2 s while
 * turning a quarter turn about z (q = (cos pi/4, 0, 0, sin pi/4) at the end: v = (0.5, 1, 0) m/s,
 * w = (0, 0, pi/4) rad/s), then holds still from 2 s to 3 s. At the key time 2 s the segment it
 * ends is taken from the left (the shutter's close) and the still one from the right; before
 * the first and after the last key the rates are 0. */
Test(api, the_rates_of_a_key_segment_are_its_slope_and_its_turn)
{
    const double h = M_PI / 4; /* the half angle of a quarter turn */
    const bs_key rows[3] = {
        {.ball = 5, .state = BS_STATE_SLIDING, .t = 0.0, .x = 0.0, .y = 0.0, .z = 0.028575, .qw = 1},
        {.ball = 5, .state = BS_STATE_STATIONARY, .t = 2.0, .x = 1.0, .y = 2.0, .z = 0.028575, .qw = cos(h), .qz = sin(h)},
        {.ball = 5, .state = BS_STATE_STATIONARY, .t = 3.0, .x = 1.0, .y = 2.0, .z = 0.028575, .qw = cos(h), .qz = sin(h)},
    };
    bs_traj *t;
    bs_error e;
    cr_assert_eq(bs_traj_from_rows(rows, 3, "rates", &t, &e), BS_OK, "%s", e.message);
    double v[3], w[3];
    for (int side = 0; side < 2; side++) {
        cr_assert_eq(bs_traj_rates(t, 5, 1.0, side, v, w, &e), BS_OK, "%s", e.message);
        cr_expect(fabs(v[0] - 0.5) < 1e-15 && fabs(v[1] - 1.0) < 1e-15 && v[2] == 0.0, "v (%g, %g, %g)", v[0], v[1], v[2]);
        cr_expect(fabs(w[0]) < 1e-15 && fabs(w[1]) < 1e-15 && fabs(w[2] - M_PI / 4) < 1e-12, "w (%g, %g, %g)", w[0], w[1], w[2]);
    }
    cr_assert_eq(bs_traj_rates(t, 5, 2.0, 1, v, w, &e), BS_OK);
    cr_expect(fabs(v[1] - 1.0) < 1e-15 && fabs(w[2] - M_PI / 4) < 1e-12, "from the left at 2 s: v_y %g, w_z %g", v[1], w[2]);
    cr_assert_eq(bs_traj_rates(t, 5, 2.0, 0, v, w, &e), BS_OK);
    cr_expect(v[0] == 0.0 && v[1] == 0.0 && w[2] == 0.0, "from the right at 2 s: v_y %g, w_z %g", v[1], w[2]);
    for (int k = 0; k < 2; k++) {
        cr_assert_eq(bs_traj_rates(t, 5, k ? 9.0 : -1.0, 0, v, w, &e), BS_OK);
        cr_expect(v[0] == 0.0 && v[1] == 0.0 && w[2] == 0.0, "outside the keys");
    }
    cr_expect_eq(bs_traj_rates(t, 4, 1.0, 0, v, w, &e), BS_ERR_INPUT);
    cr_expect_eq(bs_traj_rates(t, 5, NAN, 0, v, w, &e), BS_ERR_INPUT);
    bs_traj_free(t);
}

Test(api, a_streak_under_a_camera_looking_down_has_the_projected_length)
{
    bs_scene *s = yaml_scene(down_scene, "down.yaml");
    bs_render_def rd = bs_render_def_default(s);
    cr_expect(rd.width == 160 && rd.height == 120 && rd.spp == 64 && rd.open == 0.25 && rd.shutter == 0.5);
    rd.coverage = 1;
    bs_image img;
    bs_error e;
    cr_assert_eq(bs_render(s, &rd, &img, &e), BS_OK, "%s", e.message);
    cr_assert_eq(img.ncov, 2);
    cr_expect(img.cov_ball[0] == 1 && img.cov_ball[1] == 2);
    bs_streak_def sd = bs_streak_def_default(s);
    cr_expect(sd.open == 0.25 && sd.shutter == 0.5 && sd.tolerance == 0.5);
    bs_streak_report rep;
    cr_assert_eq(bs_measure_streaks(s, &img, &sd, &rep, &e), BS_OK, "%s", e.message);
    cr_assert_eq(rep.nballs, 2);
    /* the centre moves 0.1 m in the plane z = R, at depth H - R: a pinhole maps that plane to the
     * image linearly, by f / depth with f = (height / 2) / tan(fov / 2) pixels */
    const double R = 0.028575, f = 60.0 / tan(15.0 * PI / 180.0);
    const double want = 0.1 * f / (2.0 - R);
    const bs_streak_ball *b = &rep.balls[0];
    cr_assert_eq(b->ball, 1);
    cr_expect(fabs(b->expected.length_px - want) < 1e-6 * want, "expected %.9g px, projection %.9g px",
              b->expected.length_px, want);
    cr_expect_eq(b->verdict, BS_VERDICT_PASS, "%s: %s", bs_verdict_name(b->verdict), b->reason);
    cr_expect(fabs(b->measured.length_px - want) < 0.5, "measured %.3f px, projection %.3f px", b->measured.length_px,
              want);
    cr_expect_str_eq(b->signal, "coverage");
    cr_expect(b->interval_s[0] == 0.25 && b->interval_s[1] == 0.75);
    cr_expect_eq(rep.balls[1].ball, 2);
    cr_expect(rep.balls[1].flags & BS_FLAG_AT_REST);
    cr_expect_eq(rep.failed, 0);
    /* the JSON is the report: its length first, then the text */
    size_t n = bs_streak_report_json(&rep, "img.exr", "down.yaml", NULL, 0);
    cr_assert_gt(n, 100);
    char *json = malloc(n + 1);
    cr_assert_eq(bs_streak_report_json(&rep, "img.exr", "down.yaml", json, n + 1), n);
    cr_expect_eq(strlen(json), n);
    cr_expect(strstr(json, "\"verdict\": \"pass\"") && strstr(json, "\"scene\": \"down.yaml\""), "%s", json);
    char want_len[64];
    snprintf(want_len, sizeof want_len, "\"length_px\": %.3f", b->expected.length_px);
    cr_expect(strstr(json, want_len) != NULL, "no %s in the JSON", want_len);
    free(json);
    /* outputs all or none: a CSV into a folder that does not exist keeps the JSON from being written */
    char *dir = tu_tempdir();
    char jpath[600], cpath[600];
    snprintf(jpath, sizeof jpath, "%s/r.json", dir);
    snprintf(cpath, sizeof cpath, "%s/nope/r.csv", dir);
    bs_streak_outputs out = {.json_path = jpath, .csv_path = cpath};
    cr_expect_eq(bs_streak_write(s, &img, &sd, &rep, &out, &e), BS_ERR_IO);
    cr_expect(access(jpath, F_OK) != 0);
    out.csv_path = NULL;
    cr_expect_eq(bs_streak_write(s, &img, &sd, &rep, &out, &e), BS_OK, "%s", e.message);
    cr_expect(access(jpath, F_OK) == 0);
    unlink(jpath);
    rmdir(dir);
    free(dir);
    /* a clean plate leaves out the moving ball and keeps the other */
    rd.clean_plate = 1;
    bs_image plate;
    cr_assert_eq(bs_render(s, &rd, &plate, &e), BS_OK, "%s", e.message);
    cr_expect(plate.nleft_out == 1 && plate.left_out[0] == 1);
    cr_expect(plate.ncov == 1 && plate.cov_ball[0] == 2);
    bs_image_free(&plate);
    bs_image_free(&img);
    bs_scene_free(s);
}

Test(api, bad_render_and_streak_defs_are_refused)
{
    bs_scene *s = yaml_scene(down_scene, "down.yaml");
    bs_error e;
    bs_image img;
    bs_render_def rd = bs_render_def_default(s);
    rd.spp = 0;
    cr_expect_eq(bs_render(s, &rd, &img, &e), BS_ERR_INPUT);
    rd = bs_render_def_default(s);
    rd.shutter = -1.0;
    cr_expect_eq(bs_render(s, &rd, &img, &e), BS_ERR_INPUT);
    /* an image beyond the documented 2^28 pixels is a limit on any host, found before anything
     * is allocated */
    rd = bs_render_def_default(s);
    rd.width = rd.height = 65536;
    rd.coverage = 1;
    cr_expect_eq(bs_render(s, &rd, &img, &e), BS_ERR_LIMIT);
    cr_expect(strstr(e.message, "a 65536x65536 image has more than the 268435456 pixels") == e.message, "%s",
              e.message);
    /* a trajectory with a ball the scene lacks */
    bs_key k = {.ball = 9, .t = 0, .z = 0.028575, .qw = 1};
    bs_traj *t;
    cr_assert_eq(bs_traj_from_rows(&k, 1, "nine", &t, &e), BS_OK);
    rd = bs_render_def_default(s);
    rd.traj = t;
    cr_expect_eq(bs_render(s, &rd, &img, &e), BS_ERR_INPUT);
    cr_expect(strstr(e.message, "nine: ball 9 is not in the scene") == e.message, "%s", e.message);
    cr_expect_eq(bs_traj_check_scene(t, s, &e), BS_ERR_INPUT);
    /* an image of another size than the camera's */
    float px[3 * 4] = {0};
    bs_image small = {.width = 2, .height = 2, .rgb = px};
    bs_streak_report rep;
    cr_expect_eq(bs_measure_streaks(s, &small, NULL, &rep, &e), BS_ERR_INPUT);
    bs_traj_free(t);
    bs_scene_free(s);
}

Test(api, images_round_trip_through_exr_with_coverage)
{
    float rgb[2 * 3 * 3], cov[2 * 3 * 2];
    for (int i = 0; i < 18; i++) rgb[i] = (float)i / 7.0f;
    for (int i = 0; i < 12; i++) cov[i] = (float)i / 11.0f;
    bs_image a = {.width = 3, .height = 2, .rgb = rgb, .ncov = 2, .cov_ball = {4, 12}, .cov = cov};
    char *dir = tu_tempdir();
    char path[600];
    snprintf(path, sizeof path, "%s/a.exr", dir);
    bs_error e;
    cr_assert_eq(bs_image_write(path, &a, &e), BS_OK, "%s", e.message);
    bs_image b;
    cr_assert_eq(bs_image_read(path, &b, &e), BS_OK, "%s", e.message);
    cr_assert(b.width == 3 && b.height == 2 && b.ncov == 2);
    cr_expect(b.cov_ball[0] == 4 && b.cov_ball[1] == 12);
    cr_expect(memcmp(b.rgb, rgb, sizeof rgb) == 0);
    cr_expect(memcmp(b.cov, cov, sizeof cov) == 0);
    bs_image_free(&b);
    cr_expect_eq(bs_image_read("/nonexistent/a.exr", &b, &e), BS_ERR_INPUT);
    unlink(path);
    rmdir(dir);
    free(dir);
}

/* bs_image_read keeps the coverage in ball order whatever the channels' names look like: "cov.+3"
 * names ball 3 (strtol reads the sign), which the natural order of the names puts before cov.2, so
 * the block the reader made is reordered, not taken over as it is. */
Test(api, coverage_comes_in_ball_order_even_when_the_names_sort_otherwise)
{
    image_io_image a;
    cr_assert_eq(image_io_alloc(&a, 3, 2, 0, NULL, 0), 0);
    float *c2 = image_io_add_channel(&a, "cov.2"), *c3 = image_io_add_channel(&a, "cov.+3");
    cr_assert(c2 && c3);
    for (int p = 0; p < 6; p++) {
        c2[p] = 0.25f + (float)p;
        c3[p] = 0.5f + (float)p;
    }
    char *dir = tu_tempdir();
    char path[600], msg[512];
    snprintf(path, sizeof path, "%s/o.exr", dir);
    cr_assert_eq(image_io_write(path, &a, msg, sizeof msg), 0, "%s", msg);
    bs_image b;
    bs_error e;
    cr_assert_eq(bs_image_read(path, &b, &e), BS_OK, "%s", e.message);
    cr_assert_eq(b.ncov, 2);
    cr_expect(b.cov_ball[0] == 2 && b.cov_ball[1] == 3, "%d %d", b.cov_ball[0], b.cov_ball[1]);
    for (int p = 0; p < 6; p++) {
        cr_expect_eq(b.cov[2 * p], 0.25f + (float)p, "ball 2 at pixel %d", p);
        cr_expect_eq(b.cov[2 * p + 1], 0.5f + (float)p, "ball 3 at pixel %d", p);
    }
    bs_image_free(&b);
    image_io_free(&a);
    unlink(path);
    rmdir(dir);
    free(dir);
}

/* An image into a folder that does not exist is a file that cannot be written (BS_ERR_IO, as
 * breakshot.h promises), not bad input; the message names the folder, and nothing is created:
 * neither the folder nor, with several outputs, the one whose folder exists. */
Test(api, image_into_a_missing_folder_is_an_io_error)
{
    float rgb[2 * 2 * 3] = {0};
    bs_image a = {.width = 2, .height = 2, .rgb = rgb};
    char *dir = tu_tempdir();
    char missing[600], path[700], good[700];
    snprintf(missing, sizeof missing, "%s/no-such-dir", dir);
    snprintf(path, sizeof path, "%s/x.exr", missing);
    snprintf(good, sizeof good, "%s/y.png", dir);
    bs_error e;
    const char *exts[] = {"exr", "png", "ppm"};
    for (int k = 0; k < 3; k++) {
        snprintf(path, sizeof path, "%s/x.%s", missing, exts[k]);
        cr_expect_eq(bs_image_write(path, &a, &e), BS_ERR_IO, "%s: %s", path, e.message);
        cr_expect_eq(e.status, BS_ERR_IO);
        char want[700];
        snprintf(want, sizeof want, "no such folder: %s", missing);
        cr_expect(strstr(e.message, want) != NULL, "%s", e.message);
    }
    const char *both[2] = {good, path};
    cr_expect_eq(bs_image_write_all(both, 2, &a, &e), BS_ERR_IO, "%s", e.message);
    cr_expect(access(good, F_OK) != 0, "an output was written although another could not be");
    cr_expect(access(missing, F_OK) != 0, "the missing folder was created");
    /* the folder exists: the same image is written */
    cr_expect_eq(bs_image_write(good, &a, &e), BS_OK, "%s", e.message);
    unlink(good);
    rmdir(dir);
    free(dir);
}

/* Two renders of different scenes at once in two threads give the bytes the same renders give one
 * after the other. The threads go first, in a fresh worker process, so that the once-per-process
 * tables (the Sobol directions, the number glyphs) are made while both threads want them. */
typedef struct {
    const bs_scene *s;
    bs_render_def d;
    bs_image img;
    bs_status st;
} render_job;

static void *render_thread(void *p)
{
    render_job *j = p;
    j->st = bs_render(j->s, &j->d, &j->img, NULL);
    return NULL;
}

static int same_image(const bs_image *a, const bs_image *b)
{
    size_t n = (size_t)a->width * (size_t)a->height;
    return a->width == b->width && a->height == b->height && a->ncov == b->ncov &&
           memcmp(a->rgb, b->rgb, n * 3 * sizeof(float)) == 0 &&
           (a->ncov == 0 || memcmp(a->cov, b->cov, n * (size_t)a->ncov * sizeof(float)) == 0);
}

Test(api, renders_in_two_threads_at_once_give_the_same_bytes)
{
    char *seed = tu_top("scenes/seed-motion-blur.yaml");
    bs_scene *a;
    bs_error e;
    cr_assert_eq(bs_scene_load(seed, &a, &e), BS_OK, "%s", e.message);
    bs_scene *b = yaml_scene(down_scene, "down.yaml");
    render_job j[2] = {{.s = a, .d = bs_render_def_default(a)}, {.s = b, .d = bs_render_def_default(b)}};
    j[0].d.width = 90;
    j[0].d.height = 60;
    j[0].d.spp = 16;
    j[0].d.sampler = BS_SAMPLER_SOBOL;
    j[0].d.threads = 2;
    j[1].d.spp = 9;
    j[1].d.coverage = 1;
    j[1].d.sampler = BS_SAMPLER_SOBOL;
    j[1].d.threads = 1;
    pthread_t th[2];
    for (int k = 0; k < 2; k++) cr_assert_eq(pthread_create(&th[k], NULL, render_thread, &j[k]), 0);
    for (int k = 0; k < 2; k++) pthread_join(th[k], NULL);
    for (int k = 0; k < 2; k++) {
        cr_assert_eq(j[k].st, BS_OK);
        bs_image one;
        cr_assert_eq(bs_render(j[k].s, &j[k].d, &one, &e), BS_OK, "%s", e.message);
        cr_expect(same_image(&one, &j[k].img), "render %d in a thread differs from the same render alone", k);
        bs_image_free(&one);
        bs_image_free(&j[k].img);
    }
    bs_scene_free(a);
    bs_scene_free(b);
    free(seed);
}

/* The number glyphs are made once per process and shared, whichever thread asks first. */
static void *glyphs_thread(void *p)
{
    char err[256];
    *(const rt_glyphs **)p = rt_glyphs_get(NULL, err, sizeof err);
    return NULL;
}

Test(api, the_number_glyphs_are_made_once_per_process)
{
    const rt_glyphs *g[3] = {NULL, NULL, NULL};
    pthread_t th[2];
    for (int k = 0; k < 2; k++) cr_assert_eq(pthread_create(&th[k], NULL, glyphs_thread, &g[k]), 0);
    for (int k = 0; k < 2; k++) pthread_join(th[k], NULL);
    char err[256];
    g[2] = rt_glyphs_get(NULL, err, sizeof err);
    cr_assert_not_null(g[2], "%s", err);
    cr_expect(g[0] == g[2] && g[1] == g[2], "three calls, %p %p %p", (const void *)g[0], (const void *)g[1],
              (const void *)g[2]);
    cr_expect_not_null(g[2]->mask[8]);
}

/* The camera fields added with docs/camera.md: bs_scene_info and the defs default to the scene's
 * camera (180 degrees at 25 fps is a shutter of 1 / 50 s), and a rolling-shutter readout given
 * to bs_render shifts the streak by v x (the row's delay): the analyser, told the same readout,
 * passes it, told a global shutter, fails it. */
Test(api, the_camera_model_through_the_defs)
{
    bs_scene *c = yaml_scene("camera: {fps: 25, shutter_angle: 180, rolling_shutter: {readout: 0.03},\n"
                             "         sensor: {quality: 80}}\n"
                             "table: {kind: cloth}\n"
                             "balls: [{number: 0, at: [0.0, 0.0]}]\n",
                             "cam.yaml");
    const bs_scene_info ci = bs_scene_get_info(c);
    cr_expect(ci.fps == 25.0 && ci.shutter_angle == 180.0, "fps %g, angle %g", ci.fps, ci.shutter_angle);
    cr_expect(ci.shutter == 180.0 / (360.0 * 25.0), "shutter %.17g", ci.shutter);
    cr_expect(ci.readout == 0.03 && ci.has_sensor == 1 && ci.sensor_quality == 80);
    cr_expect(bs_render_def_default(c).readout == 0.03);
    cr_expect(bs_streak_def_default(c).readout == 0.03 && bs_streak_def_default(c).box_shutter == 0);
    cr_expect(bs_develop_def_default(c).sensor == 1);
    bs_scene_free(c);

    bs_scene *s = yaml_scene(down_scene, "down.yaml");
    const bs_scene_info si = bs_scene_get_info(s);
    cr_expect(si.readout == 0.0 && si.has_sensor == 0 && si.fps == 60.0);
    cr_expect(bs_render_def_default(s).readout == 0.0 && bs_develop_def_default(s).sensor == 0);
    bs_render_def rd = bs_render_def_default(s);
    rd.open = 0.1;
    rd.shutter = 0.3;
    rd.readout = 0.3; /* the ball's rows (the middle of 120) open about 0.15 s late: 0.03 m, ~3.4 px */
    rd.coverage = 1;
    bs_image img;
    bs_error e;
    cr_assert_eq(bs_render(s, &rd, &img, &e), BS_OK, "%s", e.message);
    bs_streak_def sd = bs_streak_def_default(s);
    sd.open = rd.open;
    sd.shutter = rd.shutter;
    sd.readout = rd.readout;
    bs_streak_report rep;
    cr_assert_eq(bs_measure_streaks(s, &img, &sd, &rep, &e), BS_OK, "%s", e.message);
    cr_expect_eq(rep.balls[0].verdict, BS_VERDICT_PASS, "%s", rep.balls[0].reason);
    cr_expect(rep.readout_s == 0.3 && rep.shutter_curve == BS_SHUTTER_BOX);
    char json[65536];
    cr_assert_lt(bs_streak_report_json(&rep, NULL, NULL, json, sizeof json), sizeof json);
    cr_expect(strstr(json, "\"readout_s\": 0.3") && strstr(json, "\"shutter_curve\": \"box\""), "%s", json);
    sd.readout = 0.0; /* a global shutter's prediction misses the shifted streak */
    cr_assert_eq(bs_measure_streaks(s, &img, &sd, &rep, &e), BS_OK, "%s", e.message);
    cr_expect_eq(rep.balls[0].verdict, BS_VERDICT_FAIL, "%s", rep.balls[0].reason);
    sd.readout = 2.0;
    cr_expect_eq(bs_measure_streaks(s, &img, &sd, &rep, &e), BS_ERR_INPUT);
    bs_image_free(&img);
    rd.readout = -1.0;
    cr_expect_eq(bs_render(s, &rd, &img, &e), BS_ERR_INPUT);
    bs_scene_free(s);
}

/* A base scene with keys set: the scene made must be the scene the YAML with those values
 * written in gives (same rows, bit for bit), its shot obeys the closed form, bad values get the
 * parser's range message, and keys a base cannot set are refused as unsupported. */
Test(api, a_base_scene_with_keys_set_is_the_scene_of_its_yaml)
{
    bs_error e;
    bs_scene_base *b = NULL;
    cr_assert_eq(bs_scene_base_from_yaml(straight_shot, (size_t)-1, "base.yaml", &b, &e), BS_OK, "%s", e.message);
    const char *keys[2] = {"shot.speed", "balls.0.at"}, *vals[2] = {"0.7", "[0.1, 0.2]"};
    cr_assert(bs_scene_base_can_set(b, keys[0], vals[0]) && bs_scene_base_can_set(b, keys[1], vals[1]));
    bs_scene *made = NULL;
    cr_assert_eq(bs_scene_base_make(b, 2, keys, vals, &made, &e), BS_OK, "%s", e.message);
    cr_expect_str_eq(bs_scene_get_info(made).name, "base.yaml");
    bs_scene *written = yaml_scene("table: {kind: cloth}\n"
                                   "shot: {ball: 0, speed: 0.7, aim: 0}\n"
                                   "balls:\n"
                                   "  - {number: 0, at: [0.1, 0.2]}\n",
                                   "written.yaml");
    bs_traj *t[2];
    bs_sim_stats st[2];
    bs_scene *sc[2] = {made, written};
    for (int k = 0; k < 2; k++) {
        bs_sim_def d = bs_sim_def_default(sc[k]);
        cr_assert_eq(bs_simulate(sc[k], &d, &t[k], &st[k], &e), BS_OK, "%s", e.message);
    }
    size_t n = bs_traj_row_count(t[0]);
    cr_assert_eq(n, bs_traj_row_count(t[1]));
    bs_key *rows[2] = {calloc(n, sizeof(bs_key)), calloc(n, sizeof(bs_key))};
    for (int k = 0; k < 2; k++) cr_assert_eq(bs_traj_copy_rows(t[k], rows[k], n), n);
    cr_expect_eq(memcmp(rows[0], rows[1], n * sizeof(bs_key)), 0, "the made scene's rows differ from the YAML's");
    double t_rest, d_rest;
    straight_shot_rest(0.7, &t_rest, &d_rest);
    cr_expect(fabs(st[0].time_to_rest - t_rest) < 1e-9, "at rest after %.12g s, closed form %.12g s", st[0].time_to_rest,
              t_rest);
    cr_expect(fabs(rows[0][n - 1].x - (0.1 + d_rest)) < 1e-9 && fabs(rows[0][n - 1].y - 0.2) < 1e-12,
              "stopped at (%.12g, %.12g)", rows[0][n - 1].x, rows[0][n - 1].y);
    for (int k = 0; k < 2; k++) {
        free(rows[k]);
        bs_traj_free(t[k]);
    }
    bs_scene_free(made);
    bs_scene_free(written);
    /* n = 0: the base's own scene (the shot at 2 m/s) */
    cr_assert_eq(bs_scene_base_make(b, 0, NULL, NULL, &made, &e), BS_OK, "%s", e.message);
    bs_sim_def d = bs_sim_def_default(made);
    cr_expect_float_eq(d.shot.speed, 2.0, 0.0);
    bs_scene_free(made);
    /* a value out of range: the parser's message, naming the key and the limit */
    const char *fast[1] = {"60"};
    cr_expect_eq(bs_scene_base_make(b, 1, keys, fast, &made, &e), BS_ERR_INPUT);
    cr_expect_null(made);
    cr_expect(strstr(e.message, "base.yaml") && strstr(e.message, "speed") && strstr(e.message, "50"), "%s", e.message);
    /* what a base does not set: refused before any work, as unsupported */
    const char *kf[1] = {"balls.0.keyframes"}, *kv[1] = {"[]"};
    cr_expect(!bs_scene_base_can_set(b, kf[0], kv[0]));
    cr_expect_eq(bs_scene_base_make(b, 1, kf, kv, &made, &e), BS_ERR_UNSUPPORTED);
    cr_expect(strstr(e.message, "balls.0.keyframes"), "%s", e.message);
    const char *nokey[1] = {"shot.sped"};
    cr_expect(!bs_scene_base_can_set(b, nokey[0], vals[0]));
    /* a typo is bad input, with the parser's message (issue 18) */
    cr_expect_eq(bs_scene_base_make(b, 1, nokey, vals, &made, &e), BS_ERR_INPUT);
    cr_expect(strstr(e.message, "unknown key 'sped' in shot (known: "), "%s", e.message);
    bs_scene_base_free(b);
    /* a bad base: the scene loader's FILE:LINE:COL */
    cr_expect_eq(bs_scene_base_from_yaml("shot: {speed: 1e154}\n", (size_t)-1, "bad.yaml", &b, &e), BS_ERR_INPUT);
    cr_expect_null(b);
    cr_expect(strstr(e.message, "bad.yaml:1:"), "%s", e.message);
    cr_expect_eq(bs_scene_base_load("/nonexistent/base.yaml", &b, &e), BS_ERR_IO);
    cr_expect(strstr(e.message, "/nonexistent/base.yaml"), "%s", e.message);
}

/* A base scene is refused exactly as the scene loader refuses the same text (status and
 * message), and accepted where it is accepted: YAML syntax errors keep their place, a second
 * document is an error, a stream of directives alone is a scene of defaults, and the camera's
 * axes are checked before a later key's error (the base's own walk checks them only when keys
 * are applied). Cases the differential fuzz_scene found. */
Test(api, a_base_scene_is_refused_as_the_loader_refuses_it)
{
    const char *texts[] = {
        "shot: {speed: 'abc}\n",
        "balls: [\n",
        "table: {kind: cloth}\n---\ntable: {kind: pool}\n",
        "%\n%\n",
        ("camera: {eye: [0, 0, 2], look_at: [0, 0, 0], up: [0, 0, 1]}\n"
         "lights:\n  - {center: [0, 0, 1], size: [1], radiance: [1, 1, 1]}\n"),
        "shot: {speed: 60}\n",
    };
    for (size_t k = 0; k < sizeof texts / sizeof *texts; k++) {
        bs_error e1, e2;
        bs_scene *s = NULL;
        bs_scene_base *b = NULL;
        bs_status a = bs_scene_from_yaml(texts[k], (size_t)-1, "t.yaml", &s, &e1);
        bs_status c = bs_scene_base_from_yaml(texts[k], (size_t)-1, "t.yaml", &b, &e2);
        cr_expect_eq(a, c, "case %zu: loader %d [%s], base %d [%s]", k, a, e1.message, c, e2.message);
        cr_expect_str_eq(e1.message, e2.message, "case %zu", k);
        if (k < 3 || k >= 4) cr_expect_eq(a, BS_ERR_INPUT, "case %zu: %s", k, e1.message);
        if (k < 2)
            cr_expect(strstr(e1.message, k == 0 ? "t.yaml:1:" : "t.yaml:2:1:") && strstr(e1.message, "YAML syntax"), "%s",
                      e1.message);
        if (k == 4) cr_expect(strstr(e1.message, "t.yaml:1:") && strstr(e1.message, "up is parallel"), "%s", e1.message);
        bs_scene_free(s);
        bs_scene_base_free(b);
    }
}
