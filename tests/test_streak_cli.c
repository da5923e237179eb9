/* test_streak_cli.c — breakshot-streak end to end on a real render: exit codes, outputs, and
 * that bad input gives exit 2 with no output file. Uses BREAKSHOT_BIN / BREAKSHOT_TOP. */
#include <criterion/criterion.h>

#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static char g_dir[128];
static char g_cmd[2048];

static int run(const char *fmt, const char *a)
{
    const char *bin = getenv("BREAKSHOT_BIN"), *top = getenv("BREAKSHOT_TOP");
    char part[1024];
    snprintf(part, sizeof part, fmt, a);
    snprintf(g_cmd, sizeof g_cmd, "cd %s && %s/%s >/dev/null 2>&1", top ? top : ".", bin ? bin : "build/bin", part);
    int rc = system(g_cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static int exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

static void setup(void)
{
    snprintf(g_dir, sizeof g_dir, "/tmp/breakshot-streak-cli-XXXXXX");
    cr_assert_not_null(mkdtemp(g_dir));
}
static void teardown(void)
{
    char c[256];
    snprintf(c, sizeof c, "rm -rf %s", g_dir);
    if (system(c) != 0) cr_log_warn("could not remove %s", g_dir);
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
    char arg[1024];
    snprintf(arg, sizeof arg, "%s/none.exr --scene scenes/seed-motion-blur.yaml --json %s/r.json", g_dir, g_dir);
    cr_assert_eq(run("breakshot-streak %s", arg), 2, "%s", g_cmd);
    char p[512];
    snprintf(p, sizeof p, "%s/r.json", g_dir);
    cr_assert(!exists(p));
    /* image of the wrong size */
    snprintf(p, sizeof p, "%s/small.exr", g_dir);
    cr_assert_eq(run("breakshot-render scenes/seed-motion-blur.yaml -o %s --size 90x60 --spp 1 --aov coverage", p), 0, "%s", g_cmd);
    snprintf(arg, sizeof arg, "%s --scene scenes/seed-motion-blur.yaml --csv %s/r.csv", p, g_dir);
    cr_assert_eq(run("breakshot-streak %s", arg), 2, "%s", g_cmd);
    snprintf(p, sizeof p, "%s/r.csv", g_dir);
    cr_assert(!exists(p));
    cr_assert_eq(run("breakshot-streak %s", "--bogus"), 2);
    cr_assert_eq(run("breakshot-streak %s", "--version"), 0);
}
