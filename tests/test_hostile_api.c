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

static int run_prog(const char *prog, const char *args, char **log)
{
    char *p = tu_program(prog);
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s %s", p, args);
    free(p);
    return tu_run(cmd, log);
}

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
    cr_expect_eq(run_prog("breakshot-streak", args, &log), 1, "zeros: the missing ball fails: %s", log);
    free(log);
    const float bad[3] = {NAN, INFINITY, -INFINITY};
    const char *word[3] = {"nan", "infinite", "infinite"};
    for (int k = 0; k < 3; k++) {
        char *p = flat_exr(dir, "bad.exr", bad[k]);
        snprintf(args, sizeof args, "%s --scene %s -q", p, sc);
        cr_expect_eq(run_prog("breakshot-streak", args, &log), 2, "%g: %s", (double)bad[k], log);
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
