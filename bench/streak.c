/* bench-streak — the streak analyser's speed on the seed scene, in-process, as markdown.
 *
 * Renders scenes/seed-motion-blur.yaml at 450x300, 144 spp, with coverage, at each of the seed's
 * five shutter times (once, untimed), writes each as EXR, then times — interleaved over the five
 * images, RUNS rounds (default 9) — reading the EXR (image_io_read) and the analysis alone
 * (streak_analyse). Process start-up (loading OpenImageIO's shared libraries) is left out: it is
 * the same for every program and measured separately in docs/streak.md.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "image_io.h"
#include "render.h"
#include "scene.h"
#include "studies.h"
#include "streak.h"

int main(int argc, char **argv)
{
    st_standard_options(argc, argv, "bench-streak",
                        "[RUNS]\nIn-process speed of breakshot-streak on the five shutter times of the seed scene; markdown on\nstdout. Run from the top folder.\n");
    const char *path = "scenes/seed-motion-blur.yaml";
    int runs = argc > 1 ? atoi(argv[1]) : 9;
    if (runs < 1) runs = 1;
    static const double shutters[5] = {0.1, 0.25, 0.5, 0.75, 1.5};
    char err[1024];
    scene s;
    if (scene_load(path, &s, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    char dir[] = "/tmp/bench-streak-XXXXXX";
    if (!mkdtemp(dir)) return 1;
    char files[5][64];
    for (int k = 0; k < 5; k++) {
        render_opts o = render_default_opts(&s);
        o.shutter = shutters[k];
        o.coverage = 1;
        render_image img;
        if (render_scene(&s, &o, &img, err, sizeof err) != 0) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
        size_t npix = (size_t)img.width * (size_t)img.height;
        image_io_channel ch[SCENE_MAX_BALLS];
        float *planes = malloc(npix * (size_t)img.ncov * sizeof *planes);
        for (int b = 0; b < img.ncov; b++) {
            snprintf(ch[b].name, sizeof ch[b].name, "cov.%d", img.cov_ball[b]);
            ch[b].data = planes + npix * (size_t)b;
            for (size_t p = 0; p < npix; p++) ch[b].data[p] = img.cov[p * (size_t)img.ncov + (size_t)b];
        }
        image_io_image io = {.width = img.width, .height = img.height, .rgb = img.rgb, .nextra = img.ncov, .extra = ch};
        snprintf(files[k], sizeof files[k], "%s/s%d.exr", dir, k);
        if (image_io_write(files[k], &io, err, sizeof err) != 0) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
        free(planes);
        render_image_free(&img);
    }
    double *tr = malloc(sizeof(double) * (size_t)runs * 5), *ta = malloc(sizeof(double) * (size_t)runs * 5);
    int n = 0;
    for (int r = 0; r < runs; r++)
        for (int k = 0; k < 5; k++) {
            image_io_image img;
            double a = st_now();
            if (image_io_read(files[k], &img, err, sizeof err) != 0) {
                fprintf(stderr, "%s\n", err);
                return 1;
            }
            double b = st_now();
            streak_options opt = streak_default_options();
            opt.open = s.camera.shutter_open;
            opt.shutter = shutters[k];
            streak_report rep;
            if (streak_analyse(&s, &img, &opt, &rep, err, sizeof err) != 0) {
                fprintf(stderr, "%s\n", err);
                return 1;
            }
            double c = st_now();
            tr[n] = b - a;
            ta[n] = c - b;
            n++;
            image_io_free(&img);
        }
    double lo_r = tr[0], hi_r = tr[0], lo_a = ta[0], hi_a = ta[0];
    for (int i = 1; i < n; i++) {
        lo_r = tr[i] < lo_r ? tr[i] : lo_r;
        hi_r = tr[i] > hi_r ? tr[i] : hi_r;
        lo_a = ta[i] < lo_a ? ta[i] : lo_a;
        hi_a = ta[i] > hi_a ? ta[i] : hi_a;
    }
    double mr = st_median(tr, n), ma = st_median(ta, n);
    printf("`breakshot-streak` on `%s` (450x300, 144 spp, 16 balls, coverage channels), the seed's five\n"
           "shutter times, %d rounds interleaved (medians over %d analyses), in-process:\n\n",
           path, runs, n);
    printf("| step | median | min – max | target |\n| --- | ---: | ---: | ---: |\n");
    printf("| read the EXR (RGB + 16 coverage channels) | %.1f ms | %.1f – %.1f ms | |\n", 1e3 * mr, 1e3 * lo_r,
           1e3 * hi_r);
    printf("| analyse (predict, measure, verify every ball) | %.1f ms | %.1f – %.1f ms | |\n", 1e3 * ma, 1e3 * lo_a,
           1e3 * hi_a);
    printf("| both | %.1f ms | | 50 ms |\n\n", 1e3 * (mr + ma));
    printf("The read is OpenImageIO's decoding of the zip-compressed float EXR (10 MB of pixels); on\n"
           "these virtual machines the same read of the same file takes from about 50 to 150 ms from one\n"
           "call to the next (page faults of fresh memory and the decoder's threads; a plain OpenImageIO\n"
           "read_image of the file varies alike), so the median moves between runs of `make bench`\n"
           "(this run's spread is the min – max column). The analysis itself varies little.\n");
    for (int k = 0; k < 5; k++) unlink(files[k]);
    rmdir(dir);
    free(tr);
    free(ta);
    scene_free(&s);
    return 0;
}
