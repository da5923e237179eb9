/* test_streak_cli.c — breakshot-streak end to end on a real render: exit codes, outputs, and
 * that bad input gives exit 2 with no output file. Uses BREAKSHOT_BIN / BREAKSHOT_TOP. */
#include <criterion/criterion.h>

#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <string.h>
#include <unistd.h>

#include "testutil.h"

static char *g_dir; /* tu_tempdir: removed when the test's process exits */
static char g_cmd[2048];
static char *g_out; /* stdout and stderr of the last run */

/* Run a program of BREAKSHOT_BIN from the top folder; its output goes to g_out. Paths are
 * quoted, so folders with spaces work. */
static int run(const char *fmt, const char *a)
{
    const char *bin = getenv("BREAKSHOT_BIN"), *top = getenv("BREAKSHOT_TOP");
    char part[1024];
    snprintf(part, sizeof part, fmt, a);
    snprintf(g_cmd, sizeof g_cmd, "cd '%s' && '%s'/%s", top ? top : ".", bin ? bin : "build/bin", part);
    free(g_out);
    g_out = NULL;
    return tu_run(g_cmd, &g_out);
}

static int exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

static void setup(void)
{
    cr_assert_not_null(g_dir = tu_tempdir());
}
static void teardown(void)
{
    free(g_dir);
    free(g_out);
    g_out = NULL;
}

TestSuite(streak_cli, .init = setup, .fini = teardown, .timeout = 120);

Test(streak_cli, real_render_passes_and_a_wrong_shutter_fails)
{
    char p[512];
    snprintf(p, sizeof p, "%s/seed.exr", g_dir);
    cr_assert_eq(run("breakshot-render scenes/seed-motion-blur.yaml -o %s --shutter 0.5 --spp 36 --aov coverage", p), 0, "%s", g_cmd);
    char arg[1024];
    snprintf(arg, sizeof arg, "%s --scene scenes/seed-motion-blur.yaml --shutter 0.5 --json %s/r.json --csv %s/r.csv --overlay %s/o.png",
             p, g_dir, g_dir, g_dir);
    cr_assert_eq(run("breakshot-streak %s", arg), 0, "%s", g_cmd);
    snprintf(p, sizeof p, "%s/r.json", g_dir);
    cr_assert(exists(p));
    snprintf(p, sizeof p, "%s/o.png", g_dir);
    cr_assert(exists(p));
    snprintf(arg, sizeof arg, "%s/seed.exr --scene scenes/seed-motion-blur.yaml --shutter 0.25", g_dir);
    cr_assert_eq(run("breakshot-streak %s", arg), 1, "%s", g_cmd);
}

Test(streak_cli, bad_input_exits_2_and_writes_nothing)
{
    char arg[1024], p[512];
    /* a missing image: named in the message, no report written */
    snprintf(arg, sizeof arg, "%s/none.exr --scene scenes/seed-motion-blur.yaml --json %s/r.json", g_dir, g_dir);
    cr_assert_eq(run("breakshot-streak %s", arg), 2, "%s", g_cmd);
    cr_expect(strstr(g_out, "breakshot-streak: ") && strstr(g_out, "none.exr"), "message names the image: %s", g_out);
    snprintf(p, sizeof p, "%s/r.json", g_dir);
    cr_assert(!exists(p));
    /* image of the wrong size: both sizes in the message */
    snprintf(p, sizeof p, "%s/small.exr", g_dir);
    cr_assert_eq(run("breakshot-render scenes/seed-motion-blur.yaml -o %s --size 90x60 --spp 1 --aov coverage", p), 0, "%s", g_cmd);
    snprintf(arg, sizeof arg, "%s --scene scenes/seed-motion-blur.yaml --csv %s/r.csv", p, g_dir);
    cr_assert_eq(run("breakshot-streak %s", arg), 2, "%s", g_cmd);
    cr_expect(strstr(g_out, "90x60") && strstr(g_out, "450x300"), "message gives both sizes: %s", g_out);
    snprintf(p, sizeof p, "%s/r.csv", g_dir);
    cr_assert(!exists(p));
    /* a scene with an error: FILE:LINE:COL */
    char *bad = tu_write_file(g_dir, "bad.yaml", "camera:\n  spp: -4\n");
    snprintf(arg, sizeof arg, "%s/small.exr --scene %s", g_dir, bad);
    cr_assert_eq(run("breakshot-streak %s", arg), 2, "%s", g_cmd);
    char want[600];
    snprintf(want, sizeof want, "%s:2:8:", bad);
    cr_expect(strstr(g_out, want) != NULL, "message points at %s: %s", want, g_out);
    free(bad);
    cr_assert_eq(run("breakshot-streak %s", "--bogus"), 2);
    cr_expect(strstr(g_out, "--bogus") && strstr(g_out, "usage: breakshot-streak"), "%s", g_out);
}

Test(streak_cli, help_and_version)
{
    cr_assert_eq(run("breakshot-streak %s", "--version"), 0);
    cr_expect_str_eq(g_out, "breakshot-streak " BREAKSHOT_VERSION "\n");
    cr_assert_eq(run("breakshot-streak %s", "-V"), 0);
    cr_expect_str_eq(g_out, "breakshot-streak " BREAKSHOT_VERSION "\n");
    cr_assert_eq(run("breakshot-streak %s", "--help"), 0);
    cr_expect(strncmp(g_out, "usage: breakshot-streak IMAGE --scene SCENE", 43) == 0, "%s", g_out);
    const char *opts[] = {"--traj", "--plate", "--open", "--shutter", "--json", "--csv", "--overlay", "--tolerance", "--allow-inconclusive", "3 nothing",
                          "exit status"};
    for (size_t i = 0; i < sizeof opts / sizeof *opts; i++)
        cr_expect(strstr(g_out, opts[i]) != NULL, "--help names %s", opts[i]);
    cr_assert_eq(run("breakshot-streak %s", "-h"), 0);
}

/* Several outputs are written all together or not at all: with one of them in a folder that does
 * not exist, the run exits 2 before any work, and the other output's old file is kept. */
Test(streak_cli, outputs_all_or_nothing)
{
    char p[512], arg[1024];
    snprintf(p, sizeof p, "%s/seed.exr", g_dir);
    cr_assert_eq(run("breakshot-render scenes/seed-motion-blur.yaml -o %s --spp 1 --aov coverage", p), 0, "%s", g_cmd);
    char *old = tu_write_file(g_dir, "r.json", "precious\n");
    snprintf(arg, sizeof arg,
             "%s --scene scenes/seed-motion-blur.yaml --json %s/r.json --csv %s/no/such/folder/r.csv", p, g_dir, g_dir);
    cr_assert_eq(run("breakshot-streak %s", arg), 2, "%s", g_cmd);
    cr_expect(strstr(g_out, "no/such/folder"), "message names the folder: %s", g_out);
    FILE *f = fopen(old, "r");
    char buf[32] = {0};
    cr_assert(f);
    cr_expect(fgets(buf, sizeof buf, f) != NULL);
    fclose(f);
    cr_expect_str_eq(buf, "precious\n", "the old report is kept");
    char cmd[700], *ls = NULL;
    snprintf(cmd, sizeof cmd, "ls -a '%s' | grep -c tmp", g_dir);
    tu_run(cmd, &ls);
    cr_expect_eq(atoi(ls), 0, "no temporary file is left: %s", ls);
    free(ls);
    free(old);
}

/* The verifier's contract, the two cases of issue 11. (1) The seed scene's clean plate, rendered
 * with --aov coverage, has no moving ball at all: checked as the seed image it must fail (it
 * exited 0, "every conclusive streak within tolerance"). (2) An image with the two moving balls
 * moved behind the camera (a trajectory 0.9 m behind the eye) fails, through the coverage
 * channels and through a clean plate of another seed. --allow-inconclusive does not turn a fail
 * into a success. */
Test(streak_cli, a_ball_that_should_be_in_the_image_and_is_not_fails)
{
    char p[512], arg[1400];
    const char *scn = "scenes/seed-motion-blur.yaml";
    snprintf(arg, sizeof arg, "%s -o %s/plate.exr -o %s/plate.png --shutter 0.25 --spp 4 --aov coverage --clean-plate -q", scn,
             g_dir, g_dir);
    cr_assert_eq(run("breakshot-render %s", arg), 0, "%s", g_out);
    snprintf(arg, sizeof arg, "%s/plate.exr --scene %s --shutter 0.25 --json %s/r.json", g_dir, scn, g_dir);
    cr_assert_eq(run("breakshot-streak %s", arg), 1, "%s", g_out);
    cr_expect(strstr(g_out, "no cov.0") && strstr(g_out, "no cov.1"), "%s", g_out);
    cr_expect(strstr(g_out, "summary: 0 pass, 2 fail"), "%s", g_out);
    strcat(arg, " --allow-inconclusive");
    cr_assert_eq(run("breakshot-streak %s", arg), 1, "%s", g_out);

    char *traj = tu_write_file(g_dir, "behind.csv",
                               "ball,t,x,y,z,qw,qx,qy,qz\n"
                               "0,0,-0.5,-2,0.028575,1,0,0,0\n0,0.25,-0.05715,-2,0.028575,1,0,0,0\n"
                               "1,0.2,0,-2,0.028575,1,0,0,0\n1,1.3,1.5,-2,0.028575,1,0,0,0\n");
    snprintf(arg, sizeof arg, "%s -o %s/behind.exr -o %s/behind.png --traj %s --shutter 0.25 --spp 4 --seed 2 --aov coverage -q",
             scn, g_dir, g_dir, traj);
    cr_assert_eq(run("breakshot-render %s", arg), 0, "%s", g_out);
    snprintf(arg, sizeof arg, "%s/behind.exr --scene %s --shutter 0.25", g_dir, scn);
    cr_assert_eq(run("breakshot-streak %s", arg), 1, "%s", g_out);
    cr_expect(strstr(g_out, "no coverage of it"), "%s", g_out);
    snprintf(arg, sizeof arg, "%s/behind.png --plate %s/plate.png --scene %s --shutter 0.25 --csv %s/r.csv", g_dir, g_dir,
             scn, g_dir);
    cr_assert_eq(run("breakshot-streak %s", arg), 1, "%s", g_out);
    cr_expect(strstr(g_out, "only noise"), "%s", g_out);
    /* the report says so too */
    snprintf(p, sizeof p, "%s/r.json", g_dir);
    FILE *f = fopen(p, "r");
    cr_assert_not_null(f);
    char buf[65536];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    cr_expect(strstr(buf, "\"status\": \"fail\""), "%s", buf);
    free(traj);
}

/* Nothing verified is not verified: a PNG without a plate, where no ball can be measured, and the
 * seed at 0.25 s from 4 spp, where both moving streaks are inconclusive, exit 3; with
 * --allow-inconclusive 0. Even with -q the summary is said (on stderr). (A run that verifies a
 * streak exits 0: real_render_passes_and_a_wrong_shutter_fails.) */
Test(streak_cli, nothing_verified_exits_3)
{
    char arg[1400];
    const char *scn = "scenes/seed-motion-blur.yaml";
    snprintf(arg, sizeof arg, "%s -o %s/s.png -o %s/s.exr --shutter 0.25 --spp 4 --aov coverage -q", scn, g_dir, g_dir);
    cr_assert_eq(run("breakshot-render %s", arg), 0, "%s", g_out);
    snprintf(arg, sizeof arg, "%s/s.png --scene %s --shutter 0.25 -q", g_dir, scn);
    cr_assert_eq(run("breakshot-streak %s", arg), 3, "%s", g_out);
    cr_expect(strstr(g_out, "nothing verified"), "%s", g_out);
    strcat(arg, " --allow-inconclusive");
    cr_assert_eq(run("breakshot-streak %s", arg), 0, "%s", g_out);
    snprintf(arg, sizeof arg, "%s/s.exr --scene %s --shutter 0.25 --json %s/r.json", g_dir, scn, g_dir);
    cr_assert_eq(run("breakshot-streak %s", arg), 3, "%s", g_out);
    cr_expect(strstr(g_out, "summary: 0 pass, 0 fail, 2 inconclusive, 14 at rest: nothing verified"), "%s", g_out);
    char p[512];
    snprintf(p, sizeof p, "%s/r.json", g_dir);
    FILE *f = fopen(p, "r");
    cr_assert_not_null(f);
    char buf[65536];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    cr_expect(strstr(buf, "\"status\": \"nothing_verified\""), "%s", buf);
}

/* A ball that passes behind the camera is outside the frame for that part of the exposure, not
 * bad input: an explicit camera 12 cm above the cloth looking along the table, a ball rolling
 * towards it and under it (in the frame at the shutter's opening, behind the eye plane before it
 * closes), one rolling and one resting behind it all exposure, and a ball at rest in the frame.
 * Before, the analysis stopped ("ball 1 is not in front of the camera", exit 2); now every ball
 * has a verdict, none fails, and the ones behind the camera say so. */
Test(streak_cli, a_ball_behind_the_camera_is_outside_the_frame)
{
    char arg[1400], path[512];
    char *scn = tu_write_file(g_dir, "behind.yaml",
                              "camera:\n  eye: [0, -0.45, 0.12]\n  look_at: [0, 0.5, 0]\n  up: [0, 0, 1]\n  fov: 40\n"
                              "  width: 240\n  height: 160\n  shutter_open: 0.2\n  shutter: 0.5\n  spp: 16\n"
                              "table:\n  kind: cloth\n"
                              "balls:\n"
                              "  - number: 1\n    keyframes:\n      - {t: 0.0, at: [0.02, 0.4]}\n"
                              "      - {t: 1.0, at: [0.02, -0.8]}\n"
                              "  - number: 2\n    keyframes:\n      - {t: 0.0, at: [-0.1, -0.7]}\n"
                              "      - {t: 1.0, at: [-0.1, -1.1]}\n"
                              "  - {number: 3, at: [0.12, -0.75]}\n"
                              "  - {number: 4, at: [-0.08, 0.3]}\n");
    snprintf(arg, sizeof arg, "%s -o %s/behind.exr --aov coverage -q", scn, g_dir);
    cr_assert_eq(run("breakshot-render %s", arg), 0, "%s", g_out);
    snprintf(arg, sizeof arg, "%s/behind.exr --scene %s --json %s/b.json --allow-inconclusive", g_dir, scn, g_dir);
    cr_assert_eq(run("breakshot-streak %s", arg), 0, "%s", g_out);
    snprintf(path, sizeof path, "%s/b.json", g_dir);
    char *json = tu_read_file(path);
    cr_assert_not_null(json);
    cr_expect(strstr(json, "\"status\": \"nothing_verified\"") || strstr(json, "\"status\": \"verified\""), "%s", json);
    cr_expect_null(strstr(json, "\"verdict\": \"fail\""), "%s", json);
    /* ball 1: in the frame, then under the camera: a streak cut by the frame */
    cr_expect(strstr(g_out, "leaves_frame"), "%s", g_out);
    /* balls 2 and 3: behind the camera all exposure */
    const char *p2 = strstr(json, "behind the camera for the whole exposure");
    cr_expect(p2 && strstr(p2 + 1, "behind the camera for the whole exposure"), "%s", json);
    free(json);
    free(scn);
}
