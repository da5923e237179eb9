/* fuzz_streak.c — the streak analyser's image path, fast enough to fuzz: no file I/O, a tiny
 * built-in scene (32x24 pixels, a ball streaking across and one at rest), and an in-memory
 * image_io_image made from the fuzz bytes.
 *
 * Input layout: byte 0 chooses the image's planes (bit 0: a cov.0 channel, bit 1: a cov.3
 * channel, bit 2: an alpha plane, bit 3: a clean plate, bit 4: a plate of the wrong size), byte 1
 * the shutter (0..0.5 s), then the pixel values, one byte each, in the order rgb, alpha, cov.0,
 * cov.3, plate rgb (missing bytes are 0). A byte maps to [0, 1] except the top six values, which
 * stand for NaN, +inf, -inf, -1, 2 and 1e30, the values a hostile EXR can hold. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz.h"
#include "image_io.h"
#include "scene.h"
#include "streak.h"

enum { W = 32, H = 24 };

static const char scene_text[] =
    "camera: {eye: [0, 0, 1.0], look_at: [0, 0, 0], up: [0, 1, 0], fov: 20, width: 32, height: 24,\n"
    "         shutter_open: 0, shutter: 0.5, spp: 1}\n"
    "table: {kind: cloth}\n"
    "balls:\n"
    "  - {number: 0, keyframes: [{t: 0, at: [-0.1, -0.02]}, {t: 0.5, at: [0.1, 0.02]}]}\n"
    "  - {number: 3, at: [0.0, 0.09]}\n";

static float value(const uint8_t *data, size_t size, size_t *pos)
{
    uint8_t b = *pos < size ? data[*pos] : 0;
    (*pos)++;
    switch (b) {
    case 255: return NAN;
    case 254: return INFINITY;
    case 253: return -INFINITY;
    case 252: return -1.0f;
    case 251: return 2.0f;
    case 250: return 1e30f;
    default: return (float)b / 249.0f;
    }
}

static void fill(float *p, size_t n, const uint8_t *data, size_t size, size_t *pos)
{
    for (size_t k = 0; k < n; k++) p[k] = value(data, size, pos);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static scene s;
    static int loaded;
    char err[1024];
    if (!loaded) {
        if (scene_load_string(scene_text, sizeof scene_text - 1, "builtin.yaml", &s, err, sizeof err) != 0) abort();
        loaded = 1;
    }
    unsigned flags = size > 0 ? data[0] : 0;
    double shutter = size > 1 ? 0.5 * data[1] / 255.0 : 0.5;
    size_t pos = 2;
    image_io_image img, plate;
    memset(&plate, 0, sizeof plate);
    if (image_io_alloc(&img, W, H, (flags & 4) != 0, err, sizeof err) != 0) return 0;
    fill(img.rgb, 3 * (size_t)W * H, data, size, &pos);
    if (img.alpha) fill(img.alpha, (size_t)W * H, data, size, &pos);
    if (flags & 1) {
        float *c = image_io_add_channel(&img, "cov.0");
        if (c) fill(c, (size_t)W * H, data, size, &pos);
    }
    if (flags & 2) {
        float *c = image_io_add_channel(&img, "cov.3");
        if (c) fill(c, (size_t)W * H, data, size, &pos);
    }
    streak_options opt = streak_default_options();
    opt.open = 0.0;
    opt.shutter = shutter;
    opt.nsamples = 64;
    if (flags & 8) {
        int pw = (flags & 16) ? W / 2 : W;
        if (image_io_alloc(&plate, pw, H, 0, err, sizeof err) == 0) {
            fill(plate.rgb, 3 * (size_t)pw * H, data, size, &pos);
            opt.plate = &plate;
        }
    }
    static streak_report rep;
    if (streak_analyse(&s, &img, &opt, &rep, err, sizeof err) == 0) {
        for (int i = 0; i < rep.pub.nballs; i++)
            if (rep.pub.balls[i].verdict != BS_VERDICT_PASS && rep.pub.balls[i].verdict != BS_VERDICT_FAIL &&
                rep.pub.balls[i].verdict != BS_VERDICT_INCONCLUSIVE)
                abort();
        (void)streak_report_status(&rep);
    }
    image_io_free(&plate);
    image_io_free(&img);
    return 0;
}
