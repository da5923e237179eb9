/* test_sim_cli.c — breakshot-sim as a program: bad usage and bad scenes exit 2 with a message
 * naming the file (and line:col), write nothing and leave an existing output untouched; a good
 * scene writes a trajectory the reader accepts. The program is found through BREAKSHOT_BIN. */
#include <criterion/criterion.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "traj.h"

static char dir[256];
static char bin[1024];

static void setup(void)
{
    const char *b = getenv("BREAKSHOT_BIN");
    snprintf(bin, sizeof bin, "%s/breakshot-sim", b ? b : "build/bin");
    snprintf(dir, sizeof dir, "/tmp/breakshot-sim-test-XXXXXX");
    cr_assert_not_null(mkdtemp(dir));
}

static void teardown(void)
{
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) cr_log_warn("could not remove %s", dir);
}

static void write_file(const char *name, const char *text)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    cr_assert_not_null(f);
    fputs(text, f);
    fclose(f);
}

static int exists(const char *name)
{
    char p[512];
    struct stat st;
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return stat(p, &st) == 0;
}

/* Run breakshot-sim with args (relative names live in dir); stderr into *msg. Returns the status. */
static int run(const char *args, char *msg, size_t msglen)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s >out.txt 2>err.txt", dir, bin, args);
    int rc = system(cmd);
    char p[512];
    snprintf(p, sizeof p, "%s/err.txt", dir);
    FILE *f = fopen(p, "r");
    size_t n = f ? fread(msg, 1, msglen - 1, f) : 0;
    msg[n] = '\0';
    if (f) fclose(f);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static const char *good = "shot: {ball: 0, speed: 2.0, aim: 10}\n"
                          "balls:\n"
                          "  - {number: 0, at: [-0.5, 0.0]}\n"
                          "  - {number: 3, at: [0.2, 0.1]}\n";

TestSuite(sim_cli, .init = setup, .fini = teardown, .timeout = 60);

Test(sim_cli, good_scene_writes_a_readable_trajectory)
{
    write_file("good.yaml", good);
    char msg[4096];
    cr_assert_eq(run("good.yaml -o traj.csv --events ev.csv", msg, sizeof msg), 0, "%s", msg);
    char p[512], err[1024];
    snprintf(p, sizeof p, "%s/traj.csv", dir);
    traj t;
    cr_assert_eq(traj_read(p, &t, err, sizeof err), 0, "%s", err);
    cr_assert_eq(t.nballs, 2);
    cr_assert_gt(t.balls[0].nkeys, 2);
    traj_free(&t);
    FILE *f = fopen(p, "r");
    char line[256];
    cr_assert_not_null(fgets(line, sizeof line, f));
    fclose(f);
    cr_assert(strncmp(line, "ball,t,x,y,z,qw,qx,qy,qz", 24) == 0, "%s", line);
    cr_assert(exists("ev.csv"));
    /* the step integrator too */
    cr_assert_eq(run("good.yaml -o step.csv --integrator step --dt 0.0005", msg, sizeof msg), 0, "%s", msg);
    snprintf(p, sizeof p, "%s/step.csv", dir);
    cr_assert_eq(traj_read(p, &t, err, sizeof err), 0, "%s", err);
    traj_free(&t);
}

Test(sim_cli, help_and_version)
{
    char msg[4096];
    cr_assert_eq(run("--help", msg, sizeof msg), 0);
    cr_assert_eq(run("--version", msg, sizeof msg), 0);
}

static void expect_bad(const char *scene_text, const char *args, const char *needle)
{
    if (scene_text) write_file("bad.yaml", scene_text);
    write_file("keep.csv", "precious\n");
    char msg[4096], a[512];
    snprintf(a, sizeof a, "%s -o keep.csv", args);
    cr_assert_eq(run(a, msg, sizeof msg), 2, "%s: %s", args, msg);
    cr_assert(strstr(msg, needle) != NULL, "message '%s' lacks '%s'", msg, needle);
    snprintf(a, sizeof a, "%s -o new.csv", args);
    cr_assert_eq(run(a, msg, sizeof msg), 2);
    cr_assert(!exists("new.csv"), "an output was written for %s", args);
    char p[512], buf[32] = {0};
    snprintf(p, sizeof p, "%s/keep.csv", dir);
    FILE *f = fopen(p, "r");
    cr_assert_not_null(f);
    cr_assert_not_null(fgets(buf, sizeof buf, f));
    fclose(f);
    cr_assert_str_eq(buf, "precious\n");
}

Test(sim_cli, bad_usage)
{
    write_file("good.yaml", good);
    expect_bad(NULL, "good.yaml --integrator rk4", "--integrator");
    expect_bad(NULL, "good.yaml --dt -1", "--dt");
    expect_bad(NULL, "good.yaml --dt nan", "--dt");
    expect_bad(NULL, "good.yaml --keyframe-tolerance 0", "--keyframe-tolerance");
    expect_bad(NULL, "good.yaml --until x", "--until");
    expect_bad(NULL, "good.yaml --frobnicate", "unknown option");
    expect_bad(NULL, "missing.yaml", "missing.yaml");
    char msg[1024];
    cr_assert_eq(run("good.yaml", msg, sizeof msg), 2); /* no -o */
}

Test(sim_cli, bad_scenes)
{
    expect_bad("balls:\n  - {number: 0, at: [-0.5, 0.0]}\n  - {number: 1, at: [-0.48, 0.0]}\n", "bad.yaml",
               "bad.yaml:3:");                                                             /* overlap */
    expect_bad("balls:\n  - {number: 0, at: [3.0, 0.0]}\n", "bad.yaml", "bad.yaml:2:");   /* off the table */
    expect_bad("balls:\n  - {number: 0, at: [1.26, 0.62]}\n", "bad.yaml", "bad.yaml:2:"); /* in a cushion/pocket */
    expect_bad("balls:\n  - {number: 0, at: [0.0, 0.0, 0.2]}\n", "bad.yaml", "resting on the bed");
    expect_bad("balls:\n  - {number: 0, at: [.nan, 0.0]}\n", "bad.yaml", "bad.yaml");
    expect_bad("shot: {speed: -3}\nballs:\n  - {number: 0, at: [0.0, 0.0]}\n", "bad.yaml", "bad.yaml");
    expect_bad("shot: {speed: 3, side: 0.9, follow: 0.9}\nballs:\n  - {number: 0, at: [0.0, 0.0]}\n", "bad.yaml",
               "bad.yaml:1:");
    expect_bad("rack: {kind: snooker}\n", "bad.yaml", "bad.yaml:1:");
    expect_bad("physics: {e_ball: 1.5}\nballs:\n  - {number: 0, at: [0.0, 0.0]}\n", "bad.yaml", "bad.yaml");
    expect_bad("physics: {mu_slide: -0.2}\nballs:\n  - {number: 0, at: [0.0, 0.0]}\n", "bad.yaml", "bad.yaml");
    expect_bad("balls: [\n", "bad.yaml", "bad.yaml");
}

Test(sim_cli, keyframed_balls_are_refused)
{
    /* the simulator starts from balls at rest and a shot: a ball moved by keyframes (for the
     * renderer) is an error, not silently simulated from its first key */
    const char *keyed = "balls:\n"
                        "  - {number: 3, at: [0.2, 0.1]}\n"
                        "  - number: 0\n"
                        "    keyframes:\n"
                        "      - {t: 0.0, at: [-0.5, 0]}\n"
                        "      - {t: 0.25, at: [-0.05715, 0]}\n";
    expect_bad(keyed, "bad.yaml", "bad.yaml:3:");
    expect_bad(keyed, "bad.yaml", "ball 0 has keyframes; the simulator starts from balls at rest (`at:`) and a shot");
    /* one keyframe is a position */
    write_file("one.yaml", "balls:\n  - number: 0\n    keyframes:\n      - {t: 0.0, at: [-0.5, 0]}\n");
    char msg[4096];
    cr_assert_eq(run("one.yaml -o one.csv", msg, sizeof msg), 0, "%s", msg);
    /* the seed scene moves its balls by keyframes */
    const char *top = getenv("BREAKSHOT_TOP");
    if (!top) cr_skip_test("BREAKSHOT_TOP is not set");
    char a[1200];
    snprintf(a, sizeof a, "'%s/scenes/seed-motion-blur.yaml'", top);
    expect_bad(NULL, a, "seed-motion-blur.yaml:");
    expect_bad(NULL, a, "has keyframes");
}

Test(sim_cli, tiny_dt_is_refused_not_a_hang)
{
    write_file("good.yaml", good);
    expect_bad(NULL, "good.yaml --integrator step --dt 1e-12 --until 60", "--dt");
    expect_bad(NULL, "good.yaml --integrator step --dt 5e-10", "smallest step");
}

static int count_temporaries(void)
{
    char cmd[600], p[512];
    snprintf(cmd, sizeof cmd, "cd '%s' && ls -a | grep -c '\\.tmp' > count.txt", dir);
    if (system(cmd) == -1) return -1;
    snprintf(p, sizeof p, "%s/count.txt", dir);
    FILE *f = fopen(p, "r");
    int n = -1;
    if (f) {
        if (fscanf(f, "%d", &n) != 1) n = -1;
        fclose(f);
    }
    return n;
}

Test(sim_cli, a_failed_run_writes_nothing_and_keeps_old_files)
{
    write_file("good.yaml", good);
    char msg[4096];
    /* an events folder that does not exist: exit 2 before any work, no trajectory either */
    cr_assert_eq(run("good.yaml -o t.csv --events /nonexistent/dir/ev.csv", msg, sizeof msg), 2, "%s", msg);
    cr_assert(strstr(msg, "/nonexistent/dir") != NULL, "%s", msg);
    cr_assert(!exists("t.csv"), "the trajectory was written although the run failed");
    /* the user's old files stay as they were */
    write_file("t.csv", "precious\n");
    cr_assert_eq(run("good.yaml -o t.csv --events /nonexistent/dir/ev.csv", msg, sizeof msg), 2, "%s", msg);
    char p[512], buf[32] = {0};
    snprintf(p, sizeof p, "%s/t.csv", dir);
    FILE *f = fopen(p, "r");
    cr_assert_not_null(f);
    cr_assert_not_null(fgets(buf, sizeof buf, f));
    fclose(f);
    cr_assert_str_eq(buf, "precious\n");
    /* the trajectory's folder missing, the events' fine */
    cr_assert_eq(run("good.yaml -o /nonexistent/dir/t.csv --events ev.csv", msg, sizeof msg), 2, "%s", msg);
    cr_assert(!exists("ev.csv"));
    /* an output that is a folder */
    snprintf(p, sizeof p, "%s/sub", dir);
    cr_assert_eq(mkdir(p, 0755), 0);
    cr_assert_eq(run("good.yaml -o t2.csv --events sub", msg, sizeof msg), 2, "%s", msg);
    cr_assert(!exists("t2.csv"));
    /* both outputs the same file */
    cr_assert_eq(run("good.yaml -o t3.csv --events t3.csv", msg, sizeof msg), 2, "%s", msg);
    cr_assert(!exists("t3.csv"));
    cr_assert_eq(count_temporaries(), 0, "temporary files were left behind");
    /* and a good run writes both */
    cr_assert_eq(run("good.yaml -o t.csv --events ev.csv", msg, sizeof msg), 0, "%s", msg);
    cr_assert(exists("t.csv") && exists("ev.csv"));
    cr_assert_eq(count_temporaries(), 0);
}
