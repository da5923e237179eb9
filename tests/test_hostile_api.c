/* test_hostile_api.c — hostile inputs of issue 22 on the library's surfaces (images, the
 * limits shared by the flags, the C API and the scene file). Each expected value comes from the
 * rule it checks (a NaN is no light; a limit is the scene file's), never from an earlier run. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "breakshot/breakshot.h"
#include "image_io.h"
#include "testutil.h"

/* A 24 x 16 camera straight down on ball 1, which rolls across the frame while the shutter is
 * open. */
static const char *moving_scene = "camera: {eye: [0, 0, 0.8], look_at: [0, 0, 0], up: [0, 1, 0], fov: 30, width: 24, "
                                  "height: 16, shutter: 0.1, spp: 4}\n"
                                  "table: {kind: cloth}\n"
                                  "balls:\n"
                                  "  - number: 1\n"
                                  "    keyframes:\n"
                                  "      - {t: 0, at: [-0.05, 0]}\n"
                                  "      - {t: 0.1, at: [0.05, 0]}\n";

/* An EXR of the camera's size whose every value is v, with a cov.1 channel of v. */
static char *flat_exr(const char *dir, const char *name, float v)
{
    image_io_image img;
    char err[512];
    cr_assert_eq(image_io_alloc(&img, 24, 16, 0, err, sizeof err), 0, "%s", err);
    for (int k = 0; k < 3 * 24 * 16; k++) img.rgb[k] = v;
    float *c = image_io_add_channel(&img, "cov.1");
    for (int k = 0; k < 24 * 16; k++) c[k] = v;
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    cr_assert_eq(image_io_write(path, &img, err, sizeof err), 0, "%s", err);
    image_io_free(&img);
    return strdup(path);
}

/* A frame of zeros has no ball where the trajectory puts one: it fails (exit 1). A frame of NaN
 * (or of infinities) must not pass as "nothing verified" (exit 3, what it gave): NaN is no light,
 * the image is bad input (exit 2, naming the pixel and the channel), read from a file or given
 * in memory. */
Test(hostile_api, nan_and_infinite_pixels_are_bad_input)
{
    char *dir = tu_tempdir();
    char *sc = tu_write_file(dir, "s.yaml", moving_scene);
    char *zeros = flat_exr(dir, "zeros.exr", 0.0f);
    char args[2048], *log = NULL;
    snprintf(args, sizeof args, "%s --scene %s -q", zeros, sc);
    cr_expect_eq(tu_run_program("breakshot-streak", args, &log), 1, "zeros: the missing ball fails: %s", log);
    free(log);
    const float bad[3] = {NAN, INFINITY, -INFINITY};
    const char *word[3] = {"nan", "infinite", "infinite"};
    for (int k = 0; k < 3; k++) {
        char *p = flat_exr(dir, "bad.exr", bad[k]);
        snprintf(args, sizeof args, "%s --scene %s -q", p, sc);
        cr_expect_eq(tu_run_program("breakshot-streak", args, &log), 2, "%g: %s", (double)bad[k], log);
        cr_expect(strstr(log, "pixel (0, 0) of channel R") && strstr(log, word[k]), "%s", log);
        free(log);
        bs_image img;
        bs_error e;
        cr_expect_eq(bs_image_read(p, &img, &e), BS_ERR_INPUT, "bs_image_read of %g", (double)bad[k]);
        free(p);
    }
    /* in memory: one NaN in the coverage of an otherwise good render */
    bs_error e;
    bs_scene *s;
    cr_assert_eq(bs_scene_load(sc, &s, &e), BS_OK, "%s", e.message);
    bs_render_def rd = bs_render_def_default(s);
    rd.coverage = 1;
    bs_image img;
    cr_assert_eq(bs_render(s, &rd, &img, &e), BS_OK, "%s", e.message);
    bs_streak_def kd = bs_streak_def_default(s);
    bs_streak_report rep;
    cr_expect_eq(bs_measure_streaks(s, &img, &kd, &rep, &e), BS_OK, "the render itself: %s", e.message);
    img.cov[(5 * 24 + 7) * img.ncov] = NAN;
    cr_expect_eq(bs_measure_streaks(s, &img, &kd, &rep, &e), BS_ERR_INPUT, "a NaN coverage value");
    cr_expect(strstr(e.message, "pixel (7, 5) of channel cov.1 is nan"), "%s", e.message);
    bs_image_free(&img);
    bs_scene_free(s);
    free(zeros);
    free(sc);
    free(dir);
}

/* ---- limits: the scene file's, for the flags and the C API alike ---------------------------- */

/* breakshot-render with a time beyond the scene file's +-3600 s: exit 2 naming the limit, before
 * anything is written. */
Test(hostile_api, render_times_beyond_the_scene_limits)
{
    char *dir = tu_tempdir();
    char *sc = tu_write_file(dir, "s.yaml", moving_scene);
    const char *flags[] = {"--shutter 1e300", "--open 1e300", "--open -1e300", "--shutter 3601", "--open 3600.5",
                           "--open 3599.9 --frames 10 --fps 10 -o %s/f%%d.png"};
    for (size_t k = 0; k < sizeof flags / sizeof flags[0]; k++) {
        char f[512], args[2048], *log = NULL;
        snprintf(f, sizeof f, flags[k], dir);
        snprintf(args, sizeof args, "%s %s -o %s/x.exr -q", sc, f, dir);
        if (strstr(f, "--frames")) snprintf(args, sizeof args, "%s %s -q", sc, f);
        cr_expect_eq(tu_run_program("breakshot-render", args, &log), 2, "%s: %s", f, log);
        cr_expect(strstr(log, "3600") != NULL, "%s: the limit is not named: %s", f, log);
        free(log);
        char p[1024];
        snprintf(p, sizeof p, "%s/x.exr", dir);
        cr_expect(!tu_exists(p), "%s wrote %s", f, p);
        snprintf(p, sizeof p, "%s/f0.png", dir);
        cr_expect(!tu_exists(p), "%s wrote %s", f, p);
    }
    free(sc);
    free(dir);
}

Test(hostile_api, render_and_simulation_defs_beyond_the_scene_limits)
{
    bs_error e;
    bs_scene *s;
    cr_assert_eq(bs_scene_from_yaml(moving_scene, (size_t)-1, "s.yaml", &s, &e), BS_OK, "%s", e.message);
    bs_image img;
    const double opens[] = {1e300, -1e300, 3600.5, NAN}, shutters[] = {1e300, 3601, -1, NAN};
    for (int k = 0; k < 4; k++) {
        bs_render_def d = bs_render_def_default(s);
        d.open = opens[k];
        cr_expect_eq(bs_render(s, &d, &img, &e), BS_ERR_INPUT, "open %g", opens[k]);
        cr_expect(strstr(e.message, "3600"), "%s", e.message);
        d = bs_render_def_default(s);
        d.shutter = shutters[k];
        cr_expect_eq(bs_render(s, &d, &img, &e), BS_ERR_INPUT, "shutter %g", shutters[k]);
        cr_expect(strstr(e.message, "3600"), "%s", e.message);
    }
    bs_sim_def sd = bs_sim_def_default(s);
    bs_traj *t;
    sd.until = 3601;
    cr_expect_eq(bs_simulate(s, &sd, &t, NULL, &e), BS_ERR_INPUT, "until 3601 s");
    sd.until = INFINITY;
    cr_expect_eq(bs_simulate(s, &sd, &t, NULL, &e), BS_ERR_INPUT, "until inf");
    sd = bs_sim_def_default(s);
    sd.keyframe_tolerance = 1.0; /* the scene's range is [1e-7, 0.01] m */
    cr_expect_eq(bs_simulate(s, &sd, &t, NULL, &e), BS_ERR_INPUT, "keyframe tolerance 1 m");
    sd = bs_sim_def_default(s);
    sd.shot = (bs_shot){.present = 1, .ball = 1, .speed = 51}; /* SCENE_MAX_SPEED is 50 m/s */
    cr_expect_eq(bs_simulate(s, &sd, &t, NULL, &e), BS_ERR_INPUT, "speed 51 m/s");
    bs_scene_free(s);
}

/* What the library writes it reads back: trajectory rows beyond +-1000 m (which the CSV reader
 * refuses) are refused as rows; the largest accepted ones go through a file and come back. */
Test(hostile_api, trajectory_rows_are_those_the_reader_takes_back)
{
    bs_error e;
    bs_traj *t;
    bs_key k = {.ball = 0, .state = BS_STATE_UNKNOWN, .t = 0, .x = 1e300, .qw = 1};
    cr_expect_eq(bs_traj_from_rows(&k, 1, "rows", &t, &e), BS_ERR_INPUT);
    cr_expect(strstr(e.message, "row 0") && strstr(e.message, "1000"), "%s", e.message);
    k.x = 0;
    k.t = -3601;
    cr_expect_eq(bs_traj_from_rows(&k, 1, "rows", &t, &e), BS_ERR_INPUT);
    k.t = -3600;
    k.x = -1000;
    k.z = 1000;
    cr_assert_eq(bs_traj_from_rows(&k, 1, "rows", &t, &e), BS_OK, "%s", e.message);
    char *dir = tu_tempdir();
    char p[1024];
    snprintf(p, sizeof p, "%s/t.csv", dir);
    cr_assert_eq(bs_traj_write(t, p, NULL, &e), BS_OK, "%s", e.message);
    bs_traj *back;
    cr_expect_eq(bs_traj_read(p, &back, &e), BS_OK, "%s", e.message);
    bs_traj_free(back);
    bs_traj_free(t);
    free(dir);
}

/* An image whose coverage names ball 99 is not written (bs_image_read refuses cov.99). */
Test(hostile_api, images_are_those_the_reader_takes_back)
{
    float rgb[3 * 4] = {0}, cov[4] = {0};
    bs_image img = {.width = 2, .height = 2, .rgb = rgb, .ncov = 1, .cov = cov};
    img.cov_ball[0] = 99;
    char *dir = tu_tempdir();
    char p[1024];
    snprintf(p, sizeof p, "%s/i.exr", dir);
    bs_error e;
    cr_expect_eq(bs_image_write(p, &img, &e), BS_ERR_INPUT);
    cr_expect(strstr(e.message, "ball 99"), "%s", e.message);
    cr_expect(!tu_exists(p));
    img.cov_ball[0] = 15;
    cr_assert_eq(bs_image_write(p, &img, &e), BS_OK, "%s", e.message);
    bs_image back;
    cr_expect_eq(bs_image_read(p, &back, &e), BS_OK, "%s", e.message);
    cr_expect_eq(back.ncov, 1);
    cr_expect_eq(back.cov_ball[0], 15);
    bs_image_free(&back);
    free(dir);
}

/* The streak tolerance has a range, [0.001, 100] px: 1e300 px passed anything as "verified". */
Test(hostile_api, the_streak_tolerance_has_a_range)
{
    char *dir = tu_tempdir();
    char *sc = tu_write_file(dir, "s.yaml", moving_scene);
    char args[2048], *log = NULL;
    snprintf(args, sizeof args, "%s -o %s/i.exr --aov coverage -q", sc, dir);
    cr_assert_eq(tu_run_program("breakshot-render", args, &log), 0, "%s", log);
    free(log);
    const char *bad[] = {"1e300", "100.5", "0.0001", "0", "nan"};
    for (int k = 0; k < 5; k++) {
        snprintf(args, sizeof args, "%s/i.exr --scene %s --tolerance %s -q", dir, sc, bad[k]);
        cr_expect_eq(tu_run_program("breakshot-streak", args, &log), 2, "--tolerance %s: %s", bad[k], log);
        cr_expect(k == 4 || strstr(log, "100") != NULL, "--tolerance %s: the range is not named: %s", bad[k], log);
        free(log);
    }
    free(sc);
    free(dir);
}

/* A 61-byte PNG whose tEXt chunk claims 1.9 GB (libpng allocated 2 GB and took 6 s to find the
 * end of the file): refused from its chunk lengths, before libpng. */
Test(hostile_api, a_png_chunk_longer_than_its_file)
{
    static const unsigned char png[] = {
        0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R', 0, 0, 0, 4, 0, 0, 0, 4, 8, 2, 0,
        0, 0, 0x26, 0x93, 0x09, 0x29, 0x71, 0, 0, 0, 't', 'E', 'X', 't', 'C', 'o', 'm', 'm', 'e', 'n', 't', 0, 'a',
        'b', 'c', 'd', 'e', 'f', 'g', 'h', 'i', 'j', 'k', 'l'};
    cr_assert_eq(sizeof png, 61);
    char *dir = tu_tempdir();
    char p[1024];
    snprintf(p, sizeof p, "%s/bomb.png", dir);
    FILE *f = fopen(p, "wb");
    cr_assert_not_null(f);
    fwrite(png, 1, sizeof png, f);
    fclose(f);
    bs_image img;
    bs_error e;
    cr_expect_eq(bs_image_read(p, &img, &e), BS_ERR_INPUT);
    cr_expect(strstr(e.message, "PNG chunk 'tEXt' at byte 33 claims 1895825408 bytes, more than the file's 61"), "%s",
              e.message);
    free(dir);
}
