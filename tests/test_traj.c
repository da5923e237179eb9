/* test_traj.c — the trajectory file: a round trip, and one message per kind of bad file. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "testutil.h"
#include "traj.h"

static const char *header = "ball,t,x,y,z,qw,qx,qy,qz\n";

static void expect_bad(const char *body, int line, int col, const char *what)
{
    char *dir = tu_tempdir();
    char text[2048];
    snprintf(text, sizeof text, "%s%s", header, body);
    char *path = tu_write_file(dir, "t.csv", text);
    traj t;
    char err[1024];
    cr_assert_eq(traj_read(path, &t, err, sizeof err), -1, "accepted:\n%s", text);
    char prefix[700];
    snprintf(prefix, sizeof prefix, "%s:%d:%d: ", path, line, col);
    cr_expect(strncmp(err, prefix, strlen(prefix)) == 0, "expected '%s...', got '%s'", prefix, err);
    cr_expect(strstr(err, what) != NULL, "expected '%s' in '%s'", what, err);
    unlink(path);
    rmdir(dir);
    free(path);
    free(dir);
}

Test(traj_file, round_trip_is_exact)
{
    traj t = {0};
    t.nballs = 2;
    t.balls[0] = (traj_ball){.number = 0, .nkeys = 2, .keys = calloc(2, sizeof(scene_key))};
    t.balls[1] = (traj_ball){.number = 13, .nkeys = 1, .keys = calloc(1, sizeof(scene_key))};
    t.balls[0].keys[0] = (scene_key){0.0, {-0.5, 0.1, SCENE_BALL_RADIUS}, {1, 0, 0, 0}};
    t.balls[0].keys[1] = (scene_key){0.1 / 3.0, {PI / 10, -1e-300, SCENE_BALL_RADIUS}, q_axis_angle(v3(0, 1, 0), 1.0)};
    t.balls[1].keys[0] = (scene_key){0.7, {1.0 / 7.0, 0.3, SCENE_BALL_RADIUS}, q_axis_angle(v3_norm(v3(1, 1, 1)), 2.0)};
    char *dir = tu_tempdir();
    char path[600], err[512];
    snprintf(path, sizeof path, "%s/t.csv", dir);
    cr_assert_eq(traj_write(path, &t, err, sizeof err), 0, "%s", err);
    traj r;
    cr_assert_eq(traj_read(path, &r, err, sizeof err), 0, "%s", err);
    cr_assert_eq(r.nballs, 2);
    for (int b = 0; b < 2; b++) {
        cr_assert_eq(r.balls[b].number, t.balls[b].number);
        cr_assert_eq(r.balls[b].nkeys, t.balls[b].nkeys);
        for (int k = 0; k < t.balls[b].nkeys; k++) {
            const scene_key *a = &t.balls[b].keys[k], *c = &r.balls[b].keys[k];
            cr_expect(a->t == c->t && a->p.x == c->p.x && a->p.y == c->p.y && a->p.z == c->p.z, "ball %d key %d", b, k);
            /* the reader renormalises quaternions: unit ones come back to within an ulp or two */
            cr_expect(fabs(a->q.w - c->q.w) < 1e-15 && fabs(a->q.x - c->q.x) < 1e-15 && fabs(a->q.y - c->q.y) < 1e-15 &&
                          fabs(a->q.z - c->q.z) < 1e-15,
                      "ball %d key %d", b, k);
        }
    }
    traj_free(&t);
    traj_free(&r);
    unlink(path);
    rmdir(dir);
    free(dir);
}

Test(traj_file, bad_files_each_get_their_own_message)
{
    expect_bad("0,0,0,0,0.03,1,0,0\n", 2, 19, "missing column 'qz'");
    expect_bad("0,0,x0,0,0.03,1,0,0,0\n", 2, 5, "'x': 'x0' is not a number");
    expect_bad("0,0,0,nan,0.03,1,0,0,0\n", 2, 7, "'y': 'nan' is not a finite number");
    expect_bad("0,0,0,0,,1,0,0,0\n", 2, 9, "missing value for 'z'");
    expect_bad("16,0,0,0,0.03,1,0,0,0\n", 2, 1, "expected a ball number 0-15");
    expect_bad("2.5,0,0,0,0.03,1,0,0,0\n", 2, 1, "expected a ball number 0-15");
    expect_bad("3,0.5,0,0,0.03,1,0,0,0\n3,0.5,1,0,0.03,1,0,0,0\n", 3, 3, "does not come after");
    expect_bad("3,0,0,0,0.03,2,0,0,0\n", 2, 14, "has length 2, not 1");
    expect_bad("3,0,0,0,0.03,1,0,0,0 \n", 2, 20, "spaces around the number");
    expect_bad("3, 0,0,0,0.03,1,0,0,0\n", 2, 3, "spaces around the number");
}

Test(traj_file, bad_header)
{
    char *dir = tu_tempdir();
    const char *cases[][2] = {{"ball,time,x,y,z,qw,qx,qy,qz\n", "expected column 2 to be 't'"},
                              {"ball,t,x,y,z\n0,0,0,0,0\n", "missing column 'qw'"},
                              {"", "empty file"}};
    for (int i = 0; i < 3; i++) {
        char *path = tu_write_file(dir, "h.csv", cases[i][0]);
        traj t;
        char err[512];
        cr_expect_eq(traj_read(path, &t, err, sizeof err), -1, "case %d", i);
        cr_expect(strstr(err, cases[i][1]) != NULL, "case %d: %s", i, err);
        cr_expect(strstr(err, path) == err, "case %d names the file: %s", i, err);
        unlink(path);
        free(path);
    }
    traj t;
    char err[512];
    cr_expect_eq(traj_read(dir, &t, err, sizeof err), -1);
    cr_expect(strstr(err, "not a regular file") != NULL, "%s", err);
    rmdir(dir);
    free(dir);
}

Test(traj_file, a_ball_the_scene_lacks)
{
    char *dir = tu_tempdir();
    char *path = tu_write_file(dir, "t.csv", "ball,t,x,y,z,qw,qx,qy,qz\n0,0,0,0,0.03,1,0,0,0\n7,0,1,0,0.03,1,0,0,0\n");
    traj t;
    char err[512];
    cr_assert_eq(traj_read(path, &t, err, sizeof err), 0, "%s", err);
    scene s;
    tu_scene(&s, 8, 8, 1);
    tu_ball_static(&s, 0, v3(0, 0, SCENE_BALL_RADIUS));
    cr_expect_eq(traj_apply(&s, &t, path, err, sizeof err), -1);
    char want[700];
    snprintf(want, sizeof want, "%s:3:1: ball 7 is not in the scene", path);
    cr_expect(strncmp(err, want, strlen(want)) == 0, "%s", err);
    traj_free(&t);
    scene_free(&s);
    unlink(path);
    rmdir(dir);
    free(path);
    free(dir);
}
