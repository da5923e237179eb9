/* test_render_cli.c — breakshot-render as a user runs it: usage, bad input, atomic output. */
#include <criterion/criterion.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "testutil.h"

static char *dir;
static char *prog;

static void setup(void)
{
    dir = tu_tempdir();
    prog = tu_program("breakshot-render");
}

static void teardown(void)
{
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    tu_run(cmd, NULL);
    free(dir);
    free(prog);
}

static const char *small_ok = "camera: {width: 24, height: 16, spp: 4}\ntable: {kind: cloth}\n"
                              "balls:\n  - {number: 1, at: [0, 0]}\n";

/* Run the renderer on a scene text; expect exit 2, `want` in the message and no output. */
static void expect_bad_scene(const char *name, const char *text, const char *want)
{
    char *scene_path = tu_write_file(dir, name, text);
    char out[600], cmd[2000];
    snprintf(out, sizeof out, "%s/%s.png", dir, name);
    snprintf(cmd, sizeof cmd, "'%s' '%s' -o '%s' -q", prog, scene_path, out);
    char *msg;
    int rc = tu_run(cmd, &msg);
    cr_expect_eq(rc, 2, "%s: exit %d, output: %s", name, rc, msg);
    char where[700];
    snprintf(where, sizeof where, "%s:", scene_path);
    cr_expect(strstr(msg, where) != NULL, "%s: the message names the file: %s", name, msg);
    cr_expect(strstr(msg, want) != NULL, "%s: expected '%s' in: %s", name, want, msg);
    cr_expect(!tu_exists(out), "%s: no output file", name);
    free(msg);
    free(scene_path);
}

Test(render_cli, bad_scenes_each_get_their_own_message, .init = setup, .fini = teardown)
{
    expect_bad_scene("unknown", "camera: {fovy: 30}\n", ":1:10: unknown key 'fovy' in camera");
    expect_bad_scene("type", "camera: {spp: many}\n", ":1:15: camera.spp: expected a number");
    expect_bad_scene("radius", "balls:\n  - {number: 1, radius: -1, at: [0, 0]}\n", ":2:25: ball.radius: must be greater than 0");
    expect_bad_scene("size", "camera: {height: 0}\n", ":1:18: camera.height: must be in [1, 65536]");
    expect_bad_scene("nonfinite", "lights:\n  - {center: [0, 0, .inf]}\n", ":2:21: light.center: '.inf' is not a finite number");
    expect_bad_scene("overlap", "balls:\n  - {number: 1, at: [0, 0]}\n  - {number: 2, at: [0.03, 0.03]}\n",
                     ":3:6: ball 2 overlaps ball 1");
    expect_bad_scene("order",
                     "balls:\n  - number: 1\n    keyframes:\n      - {t: 1, at: [0, 0]}\n      - {t: 0.5, at: [1, 0]}\n",
                     ":5:10: ball 1 keyframe 2: time 0.5 does not come after");
}

Test(render_cli, bad_usage_exits_2, .init = setup, .fini = teardown)
{
    char *scene_path = tu_write_file(dir, "ok.yaml", small_ok);
    const char *args[] = {"--size 65536x65536 -o %s/a.png", "-o x.png", "--bogus -o %s/a.png", "--spp 0 -o %s/a.png",
                          "--size 10 -o %s/a.png", "--shutter -1 -o %s/a.png", "-o %s/a.tiff", "--aov coverage -o %s/a.png",
                          "" /* no output */};
    for (size_t i = 0; i < sizeof args / sizeof args[0]; i++) {
        char a[400], cmd[1200];
        snprintf(a, sizeof a, args[i], dir);
        if (i == 1)
            snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s", dir, prog, a); /* no scene */
        else
            snprintf(cmd, sizeof cmd, "'%s' '%s' %s", prog, scene_path, a);
        char *msg;
        cr_expect_eq(tu_run(cmd, &msg), 2, "args '%s': %s", a, msg);
        cr_expect(strstr(msg, "breakshot-render") != NULL, "args '%s': %s", a, msg);
        free(msg);
    }
    char a[600];
    snprintf(a, sizeof a, "%s/a.png", dir);
    cr_expect(!tu_exists(a));
    free(scene_path);
}

Test(render_cli, help_and_version, .init = setup)
{
    char cmd[600], *msg;
    snprintf(cmd, sizeof cmd, "'%s' --help", prog);
    cr_expect_eq(tu_run(cmd, &msg), 0);
    cr_expect(strstr(msg, "usage: breakshot-render SCENE -o OUT") != NULL);
    free(msg);
    snprintf(cmd, sizeof cmd, "'%s' --version", prog);
    cr_expect_eq(tu_run(cmd, &msg), 0);
    cr_expect(strstr(msg, "breakshot-render ") == msg);
    free(msg);
    free(dir);
    free(prog);
}


/* OpenImageIO (260 shared libraries) is loaded through the media module only when an image is
 * drawn, read or written (lib/media/media.h): the dynamic loader's own log (LD_DEBUG=files) names
 * every object it opens. */
Test(render_cli, the_image_libraries_are_loaded_only_for_an_image, .init = setup, .fini = teardown)
{
    char *scene_path = tu_write_file(dir, "small.yaml", small_ok);
    const char *lean[] = {"--version", "--help", "-o x.png", "--no-such-option"};
    char cmd[2000], *msg;
    for (int k = 0; k < 4; k++) {
        snprintf(cmd, sizeof cmd, "cd '%s' && LD_DEBUG=files '%s' %s", dir, prog, lean[k]);
        tu_run(cmd, &msg);
        cr_expect(strstr(msg, "file=libbreakshot-media") == NULL && strstr(msg, "libOpenImageIO") == NULL,
                  "%s loads the image libraries", lean[k]);
        free(msg);
    }
    snprintf(cmd, sizeof cmd, "LD_DEBUG=files '%s' '%s' -o '%s/small.png' -q", prog, scene_path, dir);
    cr_expect_eq(tu_run(cmd, &msg), 0, "%s", msg);
    cr_expect(strstr(msg, "file=libbreakshot-media") != NULL && strstr(msg, "libOpenImageIO") != NULL,
              "a render loads the image module");
    free(msg);
    /* a program without its module: the render fails with the loader's reason and writes nothing */
    snprintf(cmd, sizeof cmd, "mkdir -p '%s/bin' && cp '%s' '%s/bin/' && '%s/bin/breakshot-render' '%s' -o '%s/lone.png' -q",
             dir, prog, dir, dir, scene_path, dir);
    int rc = tu_run(cmd, &msg);
    cr_expect(rc != 0, "exit %d without the module", rc);
    cr_expect(strstr(msg, "cannot load the image module libbreakshot-media.so.0") != NULL, "%s", msg);
    snprintf(cmd, sizeof cmd, "%s/lone.png", dir);
    cr_expect(!tu_exists(cmd));
    free(msg);
    free(scene_path);
}
Test(render_cli, writes_every_format_and_keeps_files_on_failure, .init = setup, .fini = teardown)
{
    char *scene_path = tu_write_file(dir, "ok.yaml", small_ok);
    const char *exts[] = {"png", "exr", "jpg", "ppm"};
    for (int i = 0; i < 4; i++) {
        char cmd[1200], out[600];
        snprintf(out, sizeof out, "%s/img.%s", dir, exts[i]);
        snprintf(cmd, sizeof cmd, "'%s' '%s' -o '%s' -q", prog, scene_path, out);
        cr_expect_eq(tu_run(cmd, NULL), 0, "%s", exts[i]);
        cr_expect(tu_exists(out), "%s", exts[i]);
    }
    /* a failing run leaves the existing image exactly as it was */
    char *precious = tu_write_file(dir, "keep.png", "not really a png, but mine");
    char *bad = tu_write_file(dir, "bad.yaml", "camera: {width: -3}\n");
    char cmd[1500];
    snprintf(cmd, sizeof cmd, "'%s' '%s' -o '%s' -q", prog, bad, precious);
    cr_expect_eq(tu_run(cmd, NULL), 2);
    FILE *f = fopen(precious, "r");
    char buf[64] = {0};
    cr_assert(f);
    cr_expect(fgets(buf, sizeof buf, f) != NULL);
    fclose(f);
    cr_expect_str_eq(buf, "not really a png, but mine");
    /* and no temporary file is left in the folder */
    snprintf(cmd, sizeof cmd, "ls -a '%s' | grep -c tmp", dir);
    char *count;
    tu_run(cmd, &count);
    cr_expect_eq(atoi(count), 0, "temporary files left: %s", count);
    free(count);
    free(precious);
    free(bad);
    free(scene_path);
}

/* Interrupted while rendering: no output, no temporary file, the old file intact. (The outputs are
 * written only once the image is complete, so the signal lands before any temporary file exists;
 * test_fileio.c stops a process while its temporary file is open.) */
Test(render_cli, interrupted_render_leaves_nothing, .init = setup, .fini = teardown)
{
    char *scene_path = tu_write_file(dir, "big.yaml", "camera: {width: 1200, height: 800, spp: 400}\ntable: {kind: cloth}\n"
                                                 "balls:\n  - {number: 1, at: [0, 0]}\n");
    char *old = tu_write_file(dir, "out.png", "old");
    char cmd[1500];
    snprintf(cmd, sizeof cmd,
             "timeout 60 '%s' '%s' -o '%s' -q --threads 1 & p=$!; sleep 1.5; kill -TERM $p; wait $p; echo rc=$?; ls -a '%s'", prog,
             scene_path, old, dir);
    char *msg;
    tu_run(cmd, &msg);
    cr_expect(strstr(msg, "rc=0") == NULL, "the render was not interrupted: %s", msg);
    cr_expect(strstr(msg, ".tmp") == NULL, "temporary file left: %s", msg);
    FILE *f = fopen(old, "r");
    char buf[16] = {0};
    cr_assert(f);
    cr_expect(fgets(buf, sizeof buf, f) != NULL);
    fclose(f);
    cr_expect_str_eq(buf, "old");
    free(msg);
    free(old);
    free(scene_path);
}

/* Same input, same output: the files themselves are byte-identical across runs and thread
 * counts (no time stamps in them). */
Test(render_cli, files_are_byte_identical_across_runs_and_threads, .init = setup, .fini = teardown)
{
    char *scene_path = tu_write_file(dir, "ok.yaml", "camera: {width: 40, height: 30, spp: 9, shutter: 0.5}\n"
                                                      "table: {kind: cloth}\nballs:\n"
                                                      "  - number: 3\n    keyframes: [{t: 0, at: [-0.1, 0]}, {t: 1, at: [0.1, 0]}]\n");
    char cmd[2000];
    snprintf(cmd, sizeof cmd,
             "cd '%s' && '%s' ok.yaml -o a.exr -o a.png --aov coverage --threads 1 -q && sleep 1.1 && "
             "'%s' ok.yaml -o b.exr -o b.png --aov coverage --threads 3 -q && cmp a.exr b.exr && cmp a.png b.png",
             dir, prog, prog);
    char *msg;
    cr_expect_eq(tu_run(cmd, &msg), 0, "%s", msg);
    free(msg);
    free(scene_path);
}

/* Several outputs are committed together: when one cannot be written, none is, and the file
 * the user had under the other name is kept. */
Test(render_cli, several_outputs_all_or_nothing, .init = setup, .fini = teardown)
{
    char *scene_path = tu_write_file(dir, "ok.yaml", small_ok);
    char *mine = tu_write_file(dir, "a.png", "mine");
    char cmd[2000], *msg;
    snprintf(cmd, sizeof cmd, "'%s' '%s' -o '%s' -o '%s/no/such/folder/b.png' -q", prog, scene_path, mine, dir);
    cr_expect_eq(tu_run(cmd, &msg), 2, "%s", msg);
    cr_expect(strstr(msg, "no such folder") != NULL, "%s", msg);
    free(msg);
    FILE *f = fopen(mine, "r");
    char buf[16] = {0};
    cr_assert(f);
    cr_expect(fgets(buf, sizeof buf, f) != NULL);
    fclose(f);
    cr_expect_str_eq(buf, "mine");
    free(mine);
    free(scene_path);
}

/* --sampler and --seed as a user gives them: the seed changes the image and only the seed does
 * (the same seed twice, and the same seed at 1 and 3 threads, give the same bytes, for every
 * sampler); each sampler gives its own image; --sampler joint at 1 and 2 threads is byte
 * identical; an unknown sampler or a bad seed is bad usage, named in the message. */
Test(render_cli, sampler_and_seed_options, .init = setup, .fini = teardown)
{
    char *scene_path = tu_write_file(dir, "ok.yaml", "camera: {width: 40, height: 30, spp: 9, shutter: 0.5}\n"
                                                      "table: {kind: cloth}\nballs:\n"
                                                      "  - number: 3\n    keyframes: [{t: 0, at: [-0.1, 0]}, {t: 1, at: [0.1, 0]}]\n");
    const char *samplers[3] = {"stratified", "sobol", "joint"};
    char cmd[3000], *msg;
    for (int k = 0; k < 3; k++) {
        snprintf(cmd, sizeof cmd,
                 "cd '%s' && '%s' ok.yaml -o %s-s5-t1.exr --aov coverage --sampler %s --seed 5 --threads 1 -q && "
                 "'%s' ok.yaml -o %s-s5-t3.exr --aov coverage --sampler %s --seed 5 --threads 3 -q && "
                 "'%s' ok.yaml -o %s-s6.exr --aov coverage --sampler %s --seed 6 -q && "
                 "cmp %s-s5-t1.exr %s-s5-t3.exr && ! cmp -s %s-s5-t1.exr %s-s6.exr",
                 dir, prog, samplers[k], samplers[k], prog, samplers[k], samplers[k], prog, samplers[k], samplers[k],
                 samplers[k], samplers[k], samplers[k], samplers[k]);
        cr_expect_eq(tu_run(cmd, &msg), 0, "%s: %s", samplers[k], msg);
        free(msg);
    }
    /* the samplers differ from each other at the same seed; the default is stratified */
    snprintf(cmd, sizeof cmd,
             "cd '%s' && ! cmp -s stratified-s5-t1.exr sobol-s5-t1.exr && ! cmp -s stratified-s5-t1.exr joint-s5-t1.exr && "
             "! cmp -s sobol-s5-t1.exr joint-s5-t1.exr && '%s' ok.yaml -o default.exr --aov coverage --seed 5 -q && "
             "cmp default.exr stratified-s5-t1.exr",
             dir, prog);
    cr_expect_eq(tu_run(cmd, &msg), 0, "%s", msg);
    free(msg);
    const char *bad[3][2] = {{"--sampler halton", "halton"}, {"--seed -1", "--seed"}, {"--seed x", "--seed"}};
    for (int k = 0; k < 3; k++) {
        snprintf(cmd, sizeof cmd, "'%s' '%s' -o '%s/bad.png' %s -q", prog, scene_path, dir, bad[k][0]);
        cr_expect_eq(tu_run(cmd, &msg), 2, "%s: %s", bad[k][0], msg);
        cr_expect(strstr(msg, bad[k][1]) != NULL, "%s: %s", bad[k][0], msg);
        free(msg);
    }
    free(scene_path);
}

/* An image beyond the documented 2^28 pixels is refused on any host, however much memory it has:
 * exit 2 at once with the limit named, from --size and from the scene's camera alike. */
Test(render_cli, size_beyond_the_limit_is_refused_on_any_host, .init = setup, .fini = teardown)
{
    char *scene_path = tu_write_file(dir, "ok.yaml", small_ok);
    char *big = tu_write_file(dir, "big.yaml", "camera: {width: 65536, height: 65536}\ntable: {kind: cloth}\n");
    char cmd[2000], *msg;
    const char *cases[3] = {"'%s' '%s' -o '%s/a.png' --size 65536x65536 -q", "'%s' '%s' -o '%s/a.png' --size 16385x16384 -q",
                            "'%s' '%s' -o '%s/a.png' -q"};
    for (int k = 0; k < 3; k++) {
        snprintf(cmd, sizeof cmd, cases[k], prog, k < 2 ? scene_path : big, dir);
        cr_expect_eq(tu_run(cmd, &msg), 2, "%s: %s", cmd, msg);
        cr_expect(strstr(msg, "268435456 pixels") != NULL, "%s: %s", cmd, msg);
        free(msg);
    }
    char a[600];
    snprintf(a, sizeof a, "%s/a.png", dir);
    cr_expect(!tu_exists(a));
    free(big);
    free(scene_path);
}
