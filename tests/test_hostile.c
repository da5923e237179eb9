/* test_hostile.c — hostile inputs found by fuzzing, each refused at the right depth with an exact
 * message: bytes no YAML parser should see (the libfyaml hang), quantities beyond their physical
 * range (a shot at 1.3e154 m/s, a ball of radius 1e15 m) both in scenes and at the simulator's own
 * entry, the keyframe cap of a whole run, inputs that are FIFOs (never waited on), and numbers
 * whose reasons are exact (subnormal, overflow, a 200-character number). Every expected value is
 * written from the rule it checks (the UTF-8 and YAML definitions, the range tables of scene.h,
 * the closed form of a rolling ball's key spacing), never from an earlier run. */
#include <criterion/criterion.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fileio.h"
#include "image_io.h"
#include "number.h"
#include "scene.h"
#include "sim.h"
#include "testutil.h"
#include "traj.h"
#include "study.h"

/* ---- bytes ------------------------------------------------------------------------------------ */

/* scene_load_string on len bytes: expect refusal with a message starting "x.yaml:LINE:COL: "
 * and containing what. */
static void expect_bytes_refused(const char *text, size_t len, int line, int col, const char *what)
{
    scene s;
    char err[512];
    int rc = scene_load_string(text, len, "x.yaml", &s, err, sizeof err);
    cr_assert_eq(rc, ST_INPUT, "accepted bytes (rc %d)", rc);
    char prefix[64];
    snprintf(prefix, sizeof prefix, "x.yaml:%d:%d: ", line, col);
    cr_expect(strncmp(err, prefix, strlen(prefix)) == 0, "expected '%s' at the start of '%s'", prefix, err);
    cr_expect(strstr(err, what) != NULL, "expected '%s' in '%s'", what, err);
}

TestSuite(hostile_bytes, .timeout = 30);

/* the fuzzer's hang: '%', 0x80, newline made every program spin in libfyaml's directive scanner */
Test(hostile_bytes, percent_0x80_newline_is_refused_before_libfyaml)
{
    expect_bytes_refused("%\x80\n", 3, 1, 2, "byte 0x80 is not valid UTF-8");
    char *dir = tu_tempdir();
    char *path = tu_write_file(dir, "hang.yaml", "%\x80\n");
    scene s;
    char err[512];
    cr_assert_eq(scene_load(path, &s, err, sizeof err), ST_INPUT);
    char want[600];
    snprintf(want, sizeof want, "%s:1:2: byte 0x80", path);
    cr_expect(strncmp(err, want, strlen(want)) == 0, "%s", err);
    free(path);
    free(dir);
}

Test(hostile_bytes, invalid_utf8_forms)
{
    /* RFC 3629: overlong forms (C0 80 for U+0000, E0 80 80), surrogates (ED A0 80 = U+D800),
     * beyond U+10FFFF (F4 90 80 80), a stray continuation byte, a truncated sequence */
    expect_bytes_refused("a: 1\nb: \xc0\x80\n", 11, 2, 4, "byte 0xc0 is not valid UTF-8");
    expect_bytes_refused("# \xe0\x80\x80\n", 6, 1, 3, "byte 0xe0");
    expect_bytes_refused("# \xed\xa0\x80\n", 6, 1, 3, "byte 0xed");
    expect_bytes_refused("# \xf4\x90\x80\x80\n", 7, 1, 3, "byte 0xf4");
    expect_bytes_refused("#\xbf\n", 3, 1, 2, "byte 0xbf");
    expect_bytes_refused("# \xc3", 3, 1, 3, "byte 0xc3");
}

Test(hostile_bytes, control_characters_outside_yamls_set)
{
    /* YAML 1.2 [1] c-printable: tab, LF, CR, 0x20-0x7E, U+0085, U+00A0.. ; everything else is not */
    expect_bytes_refused("a: 1\n  \x00", 8, 2, 3, "control byte 0x00");
    expect_bytes_refused("a: \x1b[0m\n", 8, 1, 4, "control byte 0x1b");
    expect_bytes_refused("a: \x7f\n", 5, 1, 4, "control byte 0x7f");
    expect_bytes_refused("# \xc2\x86\n", 5, 1, 3, "U+0086");         /* a C1 control */
    expect_bytes_refused("# \xef\xbf\xbe\n", 6, 1, 3, "U+FFFE");     /* a non-character */
    /* the column counts characters: '#', ' ', 'é' (2 bytes), then the control at column 4 */
    expect_bytes_refused("# \xc3\xa9\x01\n", 6, 1, 4, "0x01");
    /* allowed: tab, CRLF, U+0085, é, a 4-byte character, the BOM */
    const char *ok = "\xef\xbb\xbf# caf\xc3\xa9 \xc2\x85 \xf0\x9f\x8e\xb1\r\ncamera: {spp:\t4}\n";
    scene s;
    char err[512];
    cr_assert_eq(scene_load_string(ok, strlen(ok), "ok.yaml", &s, err, sizeof err), 0, "%s", err);
    cr_expect_eq(s.camera.spp, 4);
    scene_free(&s);
}

Test(hostile_bytes, size_limit)
{
    /* comment lines of 64 bytes, then one more byte: SCENE_MAX_BYTES + 1 in all */
    size_t n = (size_t)SCENE_MAX_BYTES + 1;
    char *big = malloc(n);
    cr_assert_not_null(big);
    for (size_t i = 0; i < n - 1; i++) big[i] = i % 64 == 0 ? '#' : i % 64 == 63 ? '\n' : 'c';
    big[n - 1] = '\n';
    scene s;
    char err[512];
    cr_expect_eq(scene_load_string(big, n, "big.yaml", &s, err, sizeof err), ST_INPUT);
    cr_expect(strstr(err, "big.yaml: the scene is 1048577 bytes, more than the limit of 1048576 bytes") != NULL,
              "%s", err);
    /* exactly at the limit: a comment of SCENE_MAX_BYTES bytes is a scene of defaults */
    cr_expect_eq(scene_load_string(big, n - 1, "big.yaml", &s, err, sizeof err), 0, "%s", err);
    scene_free(&s);
    /* the same through a file: refused from its size before it is read */
    char *dir = tu_tempdir();
    char path[600];
    snprintf(path, sizeof path, "%s/big.yaml", dir);
    FILE *f = fopen(path, "wb");
    cr_assert_not_null(f);
    cr_assert_eq(fwrite(big, 1, n, f), n);
    fclose(f);
    cr_expect_eq(scene_load(path, &s, err, sizeof err), ST_INPUT);
    cr_expect(strstr(err, "more than the limit of 1048576 bytes") != NULL, "%s", err);
    free(big);
    free(dir);
}

/* ---- ranges ----------------------------------------------------------------------------------- */

static void expect_scene_refused(const char *text, int line, int col, const char *what)
{
    scene s;
    char err[512];
    int rc = scene_load_string(text, strlen(text), "r.yaml", &s, err, sizeof err);
    cr_assert_eq(rc, ST_INPUT, "accepted:\n%s", text);
    char prefix[64];
    snprintf(prefix, sizeof prefix, "r.yaml:%d:%d: ", line, col);
    cr_expect(strncmp(err, prefix, strlen(prefix)) == 0, "expected '%s' at the start of '%s'", prefix, err);
    cr_expect(strstr(err, what) != NULL, "expected '%s' in '%s'", what, err);
}

static void expect_scene_ok(const char *text)
{
    scene s;
    char err[512];
    cr_assert_eq(scene_load_string(text, strlen(text), "r.yaml", &s, err, sizeof err), 0, "%s\n%s", err, text);
    scene_free(&s);
}

TestSuite(hostile_ranges, .timeout = 60);

Test(hostile_ranges, the_fuzzers_shot_and_ball)
{
    expect_scene_refused("shot: {speed: 1.3e154}\nballs:\n  - {number: 0, at: [0, 0]}\n", 1, 15,
                         "shot.speed: must be at most 50 m/s, got 1.3e+154");
    expect_scene_refused("balls:\n  - {number: 0, radius: 1e15, at: [0, 0]}\n", 2, 25,
                         "ball.radius: must be at most 0.5 m, got 1e+15");
    /* the bounds themselves are in range */
    expect_scene_ok("shot: {speed: 50}\nballs:\n  - {number: 0, at: [0, 0]}\n");
    expect_scene_refused("shot: {speed: 50.000001}\n", 1, 15, "must be at most 50 m/s");
    expect_scene_ok("balls:\n  - {number: 0, radius: 0.5, at: [0, 0]}\n");
    expect_scene_refused("balls:\n  - {number: 0, radius: 0.0009, at: [0, 0]}\n", 2, 25,
                         "ball.radius: must be at least 0.001 m");
}

Test(hostile_ranges, every_kind_of_quantity)
{
    expect_scene_refused("table: {length: 10.5}\n", 1, 17, "table.length: must be at most 10 m");
    expect_scene_refused("table: {width: 0.05}\n", 1, 16, "table.width: must be at least 0.1 m");
    expect_scene_refused("table: {pocket_depth: 2}\n", 1, 23, "table.pocket_depth: must be at most 1 m");
    expect_scene_refused("sim: {until: 3601}\n", 1, 14, "sim.until: must be at most 3600 s");
    expect_scene_refused("sim: {keyframe_tolerance: 1e-8}\n", 1, 27, "must be at least 1e-07 m");
    expect_scene_refused("sim: {keyframe_tolerance: 0}\n", 1, 27, "must be greater than 0");
    expect_scene_refused("camera: {shutter: 4000}\n", 1, 19, "camera.shutter: must be at most 3600 s");
    expect_scene_refused("camera: {shutter_open: -3601}\n", 1, 24, "must lie within -3600..3600 s");
    expect_scene_refused("camera: {fov: 1e-191}\n", 1, 15, "camera.fov: must be in [0.1, 170]");
    expect_scene_refused("camera: {eye: [0, -1001, 1]}\n", 1, 16, "component 2 must lie within -1000..1000 m");
    expect_scene_refused("camera: {width: 65537}\n", 1, 17, "camera.width: must be in [1, 65536]");
    expect_scene_refused("physics: {g: 1000}\n", 1, 14, "physics.g: must be at most 100 m/s^2");
    expect_scene_refused("physics: {mass: 0}\n", 1, 17, "physics.mass: must be greater than 0");
    expect_scene_refused("physics: {mu_slide: 3}\n", 1, 21, "physics.mu_slide: must be at most 2");
    expect_scene_refused("lights:\n  - {radiance: [1e7, 1, 1]}\n", 2, 17, "at most 1e+06");
    expect_scene_refused("rack: {kind: eight, gap: 0.5}\n", 1, 26, "rack.gap: must be at most 0.1 m");
    expect_scene_refused("shot: {aim: 720}\n", 1, 13, "shot.aim: must lie within -360..360 degrees");
    expect_scene_refused("balls:\n  - {number: 0, keyframes: [{t: 1e9, at: [0, 0]}]}\n", 2, 33,
                         "must lie within -3600..3600 s");
}

/* The simulator's own entry refuses the same ranges for a world built in code. */
Test(hostile_ranges, sim_entry_points)
{
    char err[512];
    sim_ball_def b = {.number = 0, .radius = 1e15, .q = {1, 0, 0, 0}};
    sim_world_def def = sim_default_world_def();
    def.nballs = 1;
    def.balls = &b;
    cr_expect_eq(sim_check_def(&def, err, sizeof err), SIM_BAD_INPUT);
    cr_expect(strstr(err, "ball 0: radius must lie in [0.001, 0.5] m") != NULL, "%s", err);
    b.radius = SCENE_BALL_RADIUS;
    b.v = v3(60.0, 0.0, 0.0);
    cr_expect_eq(sim_check_def(&def, err, sizeof err), SIM_BAD_INPUT);
    cr_expect(strstr(err, "speed must be at most 50 m/s") != NULL, "%s", err);
    b.v = v3(0, 0, 0);
    def.table.length = 1e300;
    cr_expect_eq(sim_check_def(&def, err, sizeof err), SIM_BAD_INPUT);
    cr_expect(strstr(err, "length and width must lie in [0.1, 10] m") != NULL, "%s", err);
    def.table.length = 2.54;
    def.max_events = SIM_MAX_EVENTS + 1;
    cr_expect_eq(sim_check_def(&def, err, sizeof err), SIM_BAD_INPUT);
    def.max_events = 0;
    def.keyframe_tolerance = 1e-12;
    cr_expect_eq(sim_check_def(&def, err, sizeof err), SIM_BAD_INPUT);
    def.keyframe_tolerance = 1e-4;
    sim_world *w = sim_create(&def, err, sizeof err);
    cr_assert_not_null(w, "%s", err);
    cr_expect_eq(sim_strike(w, 0, 1.3e154, 0, 0, 0, 0, err, sizeof err), SIM_BAD_INPUT);
    cr_expect(strstr(err, "speed must be at most 50 m/s, got 1.3e+154") != NULL, "%s", err);
    cr_expect_eq(sim_strike(w, 0, 50.0, 0, 0, 0, 0, err, sizeof err), SIM_OK, "%s", err);
    sim_destroy(w);
}

/* ---- the key cap of a whole run -------------------------------------------------------------- */

TestSuite(hostile_caps, .timeout = 120);

/* A 1 mm ball shot at 50 m/s on a plain cloth. Once rolling (after the slide, v = 5/7·50 m/s) it
 * spins at ω = v/R = 3.6e4 rad/s and decelerates at μ_roll·g = 0.0981 m/s², so it rolls for
 * v/(μ_roll g) = 364 s; keys are at most 0.9·(π/2)/ω = 3.96e-5 s apart (keys.c): 9.2e6 keys,
 * beyond the run's cap of 10^6, in the first rolling segment. */
static const char *runaway = "table: {kind: cloth}\n"
                             "sim: {until: 3600}\n"
                             "shot: {ball: 0, speed: 50}\n"
                             "balls:\n"
                             "  - {number: 0, radius: 0.001, at: [0, 0]}\n";

Test(hostile_caps, a_run_beyond_the_key_cap_stops_cleanly)
{
    double v = 5.0 / 7.0 * 50.0, R = 0.001, omega = v / R;
    double keys = (v / (0.01 * 9.81)) / (0.9 * 0.5 * PI / omega);
    cr_assert_gt(keys, (double)SIM_MAX_KEYS, "the scene must need more keys than the cap (%g)", keys);
    scene s;
    char err[512];
    cr_assert_eq(scene_load_string(runaway, strlen(runaway), "runaway.yaml", &s, err, sizeof err), 0, "%s", err);
    sim_world *w = NULL;
    sim_status st = sim_run_scene(&s, SIM_INTEGRATOR_EVENT, 1e-4, -1.0, -1.0, &w, err, sizeof err);
    cr_expect_eq(st, SIM_KEY_CAP, "status %d: %s", st, err);
    cr_expect(strstr(err, "more than 1000000 keyframes") != NULL, "%s", err);
    cr_assert_not_null(w);
    /* the records are incomplete: no trajectory is handed out, so nothing can be written */
    traj t;
    cr_expect_eq(sim_get_traj(w, &t, err, sizeof err), SIM_KEY_CAP);
    cr_expect(strstr(err, "incomplete") != NULL, "%s", err);
    cr_expect_eq(t.nballs, 0);
    sim_destroy(w);
    scene_free(&s);
}

Test(hostile_caps, the_cli_exits_1_and_writes_nothing)
{
    char *dir = tu_tempdir();
    char *scene_path = tu_write_file(dir, "runaway.yaml", runaway);
    char *prog = tu_program("breakshot-sim");
    char cmd[2048], *out = NULL;
    snprintf(cmd, sizeof cmd, "cd '%s' && timeout 120 '%s' runaway.yaml -o t.csv --events e.csv", dir, prog);
    int rc = tu_run(cmd, &out);
    cr_expect_eq(rc, 1, "%s", out);
    cr_expect(strstr(out, "more than 1000000 keyframes") != NULL, "%s", out);
    cr_expect(strstr(out, "nothing written") != NULL, "%s", out);
    char p[700];
    snprintf(p, sizeof p, "%s/t.csv", dir);
    cr_expect(!tu_exists(p));
    snprintf(p, sizeof p, "%s/e.csv", dir);
    cr_expect(!tu_exists(p));
    free(out);
    free(prog);
    free(scene_path);
    free(dir);
}

/* ---- FIFOs: refused, never waited on ---------------------------------------------------------- */

TestSuite(hostile_fifo, .timeout = 60);

static char *make_fifo(const char *name)
{
    char *dir = tu_tempdir();
    size_t n = strlen(dir) + strlen(name) + 2;
    char *p = malloc(n);
    snprintf(p, n, "%s/%s", dir, name);
    cr_assert_eq(mkfifo(p, 0600), 0);
    free(dir);
    return p;
}

Test(hostile_fifo, scene_trajectory_and_image)
{
    char err[512];
    char *f = make_fifo("in.yaml");
    scene s;
    cr_expect_eq(scene_load(f, &s, err, sizeof err), ST_INPUT);
    cr_expect(strstr(err, "not a regular file (it is a FIFO (named pipe)): the scene") != NULL, "%s", err);
    traj t;
    cr_expect_eq(traj_read(f, &t, err, sizeof err), ST_INPUT);
    cr_expect(strstr(err, "it is a FIFO (named pipe)): the trajectory") != NULL, "%s", err);
    image_io_image img;
    cr_expect_eq(image_io_read(f, &img, err, sizeof err), ST_INPUT);
    cr_expect(strstr(err, "it is a FIFO (named pipe)): the image") != NULL, "%s", err);
    free(f);
}

Test(hostile_fifo, every_program_refuses_a_fifo)
{
    char *f = make_fifo("in.exr");
    char *dir = tu_tempdir();
    char *sc = tu_write_file(dir, "one.yaml", "camera: {width: 16, height: 8}\nballs:\n  - {number: 0, at: [0, 0]}\n");
    char *sim = tu_program("breakshot-sim"), *render = tu_program("breakshot-render"),
         *streak = tu_program("breakshot-streak");
    static char cmds[5][8192];
    snprintf(cmds[0], sizeof cmds[0], "'%s' '%s' -o '%s/t.csv'", sim, f, dir);            /* scene */
    snprintf(cmds[1], sizeof cmds[1], "'%s' '%s' -o '%s/x.png'", render, f, dir);         /* scene */
    snprintf(cmds[2], sizeof cmds[2], "'%s' '%s' --traj '%s' -o '%s/x.png'", render, sc, f, dir); /* trajectory */
    snprintf(cmds[3], sizeof cmds[3], "'%s' '%s' --scene '%s'", streak, f, sc);           /* image */
    snprintf(cmds[4], sizeof cmds[4], "'%s' '%s' --scene '%s'", streak, sc, f);           /* scene */
    for (int k = 0; k < 5; k++) {
        static char cmd[41000];
        char *out = NULL;
        snprintf(cmd, sizeof cmd, "timeout 60 %s", cmds[k]);
        int rc = tu_run(cmd, &out);
        cr_expect_eq(rc, 2, "%s: exit %d\n%s", cmds[k], rc, out);
        cr_expect(strstr(out, "not a regular file (it is a FIFO (named pipe))") != NULL, "%s: %s", cmds[k], out);
        free(out);
    }
    free(sim);
    free(render);
    free(streak);
    free(sc);
    free(dir);
    free(f);
}

/* ---- numbers ---------------------------------------------------------------------------------- */

TestSuite(hostile_numbers);

Test(hostile_numbers, the_one_parser)
{
    double v = -1;
    cr_expect_eq(num_parse_str("1e-310", &v), NUM_SUBNORMAL);
    cr_expect_eq(num_parse_str("-4.9e-324", &v), NUM_SUBNORMAL);  /* the smallest subnormal */
    cr_expect_eq(num_parse_str("1e-400", &v), NUM_SUBNORMAL);     /* rounds to 0, but is not 0 */
    cr_expect_eq(num_parse_str("2.2250738585072009e-308", &v), NUM_SUBNORMAL); /* the largest subnormal */
    cr_expect_eq(num_parse_str("2.2250738585072014e-308", &v), NUM_OK);        /* DBL_MIN */
    cr_expect(v == DBL_MIN);
    cr_expect_eq(num_parse_str("0e-400", &v), NUM_OK);
    cr_expect(v == 0.0);
    cr_expect_eq(num_parse_str("1.7976931348623157e308", &v), NUM_OK);
    cr_expect(v == DBL_MAX);
    cr_expect_eq(num_parse_str("1.8e308", &v), NUM_TOO_LARGE);
    cr_expect_eq(num_parse_str("-1e309", &v), NUM_TOO_LARGE);
    cr_expect_eq(num_parse_str(".5", &v), NUM_OK);
    cr_expect(v == 0.5);
    cr_expect_eq(num_parse_str("-5.", &v), NUM_OK);
    cr_expect(v == -5.0);
    cr_expect_eq(num_parse_str("+2E+2", &v), NUM_OK);
    cr_expect(v == 200.0);
    const char *syntax[] = {".", "1e", "e5", "0x10", " 1", "1 ", "1,5", "--1", "1e+", "", "0x1p3", NULL};
    for (int i = 0; syntax[i]; i++)
        cr_expect_eq(num_parse_str(syntax[i], &v), syntax[i][0] ? NUM_SYNTAX : NUM_EMPTY, "'%s'", syntax[i]);
    const char *special[] = {".inf", "-.Inf", ".NaN", "nan", "inf", "+infinity", NULL};
    for (int i = 0; special[i]; i++) cr_expect_eq(num_parse_str(special[i], &v), NUM_NOT_FINITE, "'%s'", special[i]);
    /* 200 characters: "0." then 197 zeros then "1" is 1e-198; a 200-digit integer is 1e199 */
    char s[NUM_MAX_LEN + 2];
    snprintf(s, sizeof s, "0.");
    memset(s + 2, '0', 197);
    s[199] = '1';
    s[200] = 0;
    cr_expect_eq(num_parse_str(s, &v), NUM_OK);
    cr_expect(v == 1e-198, "%.17g", v);
    s[0] = '1';
    memset(s + 1, '0', 199);
    s[200] = 0;
    cr_expect_eq(num_parse_str(s, &v), NUM_OK);
    cr_expect(v == 1e199, "%.17g", v);
    memset(s, '1', NUM_MAX_LEN + 1);
    s[NUM_MAX_LEN + 1] = 0;
    cr_expect_eq(num_parse_str(s, &v), NUM_TOO_LONG);
    s[NUM_MAX_LEN] = 0; /* 4096 ones: 1.1e4095, too large, not too long */
    cr_expect_eq(num_parse_str(s, &v), NUM_TOO_LARGE);
}

Test(hostile_numbers, messages_in_scenes_and_trajectories)
{
    expect_scene_refused("camera: {fov: 1e-310}\n", 1, 15,
                         "camera.fov: '1e-310' is too small (subnormal: nonzero magnitudes below 2.2e-308 are refused)");
    expect_scene_refused("camera: {fov: 1e400}\n", 1, 15, "camera.fov: '1e400' is too large");
    /* a 200-character number is read whole (then checked against its range), not cut at a buffer */
    char text[400];
    int n = snprintf(text, sizeof text, "camera: {fov: 30.");
    memset(text + n, '0', 196);
    snprintf(text + n + 196, sizeof text - (size_t)(n + 196), "}\n");
    scene s;
    char err[512];
    cr_assert_eq(scene_load_string(text, strlen(text), "long.yaml", &s, err, sizeof err), 0, "%s", err);
    cr_expect(s.camera.fov == 30.0 * PI / 180.0);
    scene_free(&s);
    n = snprintf(text, sizeof text, "camera: {fov: 0.");
    memset(text + n, '0', 196);
    snprintf(text + n + 196, sizeof text - (size_t)(n + 196), "1}\n");
    expect_scene_refused(text, 1, 15, "camera.fov: must be in [0.1, 170], got 1e-197");

    const char *tr = "ball,t,x,y,z,qw,qx,qy,qz\n0,0,1e-310,0,0.03,1,0,0,0\n";
    traj t;
    cr_expect_eq(traj_read_mem("t.csv", tr, strlen(tr), &t, err, sizeof err), ST_INPUT);
    cr_expect(strstr(err, "t.csv:2:5: 'x': '1e-310' is too small (subnormal") != NULL, "%s", err);
    tr = "ball,t,x,y,z,qw,qx,qy,qz\n0,0,1e300,0,0.03,1,0,0,0\n";
    cr_expect_eq(traj_read_mem("t.csv", tr, strlen(tr), &t, err, sizeof err), ST_INPUT);
    cr_expect(strstr(err, "t.csv:2:5: 'x': 1e+300 must lie within -1000..1000 m") != NULL, "%s", err);
}

/* The study file is read the way a scene is: its bytes checked before libfyaml sees them (the
 * '%', 0x80 hang), a FIFO refused without waiting, and a key that is not made of words joined by
 * dots refused with its place (the fuzzer's first finding: a '`' in a key reached libfyaml's
 * lookups, leaked the new nodes and was reported as "out of memory"). */
Test(hostile_study, bytes_fifo_and_keys)
{
    char err[1024];
    st_study st;
    static const char hang[] = "%\x80\n";
    cr_expect_eq(st_study_load_string(hang, sizeof hang - 1, "s.yaml", &st, err, sizeof err), -1);
    cr_expect(strstr(err, "s.yaml:1:2: byte 0x80 is not valid UTF-8") != NULL, "%s", err);

    char *f = make_fifo("study.yaml");
    cr_expect_eq(st_study_load(f, &st, err, sizeof err), -1);
    cr_expect(strstr(err, "not a regular file (it is a FIFO (named pipe)): the study") != NULL, "%s", err);
    free(f);

    char *dir = tu_tempdir();
    char *base = tu_write_file(dir, "base.yaml", "balls:\n  - {number: 0, at: [0, 0]}\n");
    char path[4096];
    snprintf(path, sizeof path, "%s/study.yaml", dir);
    static const char *const bad_keys[] = {"camera.`shot", "camera..fov", ".camera", "camera.", "shot.spe ed"};
    for (int k = 0; k < 5; k++) {
        char text[256];
        snprintf(text, sizeof text, "base: base.yaml\nvary:\n  \"%s\": [1]\n", bad_keys[k]);
        err[0] = 0;
        cr_expect_eq(st_study_load_string(text, strlen(text), path, &st, err, sizeof err), -1, "%s", bad_keys[k]);
        char want[512];
        snprintf(want, sizeof want, "'%s' is not a ", bad_keys[k]);
        cr_expect(strstr(err, "study.yaml:3:") && strstr(err, want) && strstr(err, "scene key"), "%s: %s", bad_keys[k], err);
    }
    /* and a good key still loads */
    static const char good[] = "base: base.yaml\nvary:\n  camera.fov: [30, 40]\n";
    cr_expect_eq(st_study_load_string(good, sizeof good - 1, path, &st, err, sizeof err), 0, "%s", err);
    cr_expect_eq(st.njobs, 2);
    st_study_free(&st);
    free(base);
    free(dir);
}
