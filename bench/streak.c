/* bench-streak — the streak analyser's speed on the seed scene, in-process, as markdown.
 *
 * Renders scenes/seed-motion-blur.yaml at 450x300, 144 spp, with coverage, at each of the seed's
 * five shutter times (once, untimed), writes each as EXR, then times — interleaved over the five
 * images, RUNS rounds (default 9) — what breakshot-streak does in-process: reading the EXR
 * (bs_image_read) and the analysis (bs_measure_streaks), in wall time and in the process's CPU
 * time (every thread: the EXR decoder's too). Process start-up (loading OpenImageIO's shared
 * libraries) is left out: it is the same for every program and measured separately
 * (docs/benchmarks.md, start-up).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "breakshot/breakshot.h"
#include "image_io.h"
#include "render.h"
#include "scene.h"
#include "studies.h"

/* the process's CPU time, every thread (the EXR decoder's threads too), s */
static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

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
        memset(ch, 0, sizeof ch); /* a stride of 0: planes */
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
    bs_scene *bs;
    bs_error e;
    if (bs_scene_load(path, &bs, &e) != BS_OK) {
        fprintf(stderr, "%s\n", e.message);
        return 2;
    }
    static bs_streak_report rep;
    size_t nt = (size_t)runs * 5;
    double *tr = malloc(sizeof(double) * nt), *ta = malloc(sizeof(double) * nt);
    double *cr = malloc(sizeof(double) * nt), *ca = malloc(sizeof(double) * nt), *cb = malloc(sizeof(double) * nt);
    int n = 0;
    for (int r = 0; r < runs; r++)
        for (int k = 0; k < 5; k++) {
            bs_image img;
            double a = st_now(), a_cpu = cpu_now();
            if (bs_image_read(files[k], &img, &e) != BS_OK) {
                fprintf(stderr, "%s\n", e.message);
                return 1;
            }
            double b = st_now(), b_cpu = cpu_now();
            bs_streak_def d = bs_streak_def_default(bs);
            d.shutter = shutters[k];
            if (bs_measure_streaks(bs, &img, &d, &rep, &e) != BS_OK) {
                fprintf(stderr, "%s\n", e.message);
                return 1;
            }
            double c = st_now(), c_cpu = cpu_now();
            tr[n] = b - a;
            ta[n] = c - b;
            cr[n] = b_cpu - a_cpu;
            ca[n] = c_cpu - b_cpu;
            cb[n] = c_cpu - a_cpu;
            n++;
            bs_image_free(&img);
        }
    bs_scene_free(bs);
    double lo_r = tr[0], hi_r = tr[0], lo_a = ta[0], hi_a = ta[0];
    for (int i = 1; i < n; i++) {
        lo_r = tr[i] < lo_r ? tr[i] : lo_r;
        hi_r = tr[i] > hi_r ? tr[i] : hi_r;
        lo_a = ta[i] < lo_a ? ta[i] : lo_a;
        hi_a = ta[i] > hi_a ? ta[i] : hi_a;
    }
    double mr = st_median(tr, n), ma = st_median(ta, n);
    double mcr = st_median(cr, n), mca = st_median(ca, n), mcb = st_median(cb, n);
    printf("`breakshot-streak` on `%s` (450x300, 144 spp, 16 balls, coverage channels), the seed's five\n"
           "shutter times, %d rounds interleaved (medians over %d analyses), in-process:\n\n",
           path, runs, n);
    printf("| step | median | min – max | CPU, median | target |\n| --- | ---: | ---: | ---: | ---: |\n");
    printf("| read the EXR (RGB + 16 coverage channels) | %.1f ms | %.1f – %.1f ms | %.1f ms | |\n", 1e3 * mr,
           1e3 * lo_r, 1e3 * hi_r, 1e3 * mcr);
    printf("| analyse (predict, measure, verify every ball) | %.1f ms | %.1f – %.1f ms | %.1f ms | |\n", 1e3 * ma,
           1e3 * lo_a, 1e3 * hi_a, 1e3 * mca);
    printf("| both | %.1f ms | | %.1f ms | 50 ms |\n\n", 1e3 * (mr + ma), 1e3 * mcb);
    printf("Through the library as breakshot-streak runs it (bs_image_read, bs_measure_streaks). The\n"
           "read is OpenImageIO's decoding of the RLE-compressed float EXR (10 MB of pixels) with\n"
           "OpenEXR's core decoder; CPU is the process's (every thread). Wall times on a loaded machine\n"
           "wait for a core (this run's spread is the min – max column).\n");
    for (int k = 0; k < 5; k++) unlink(files[k]);
    rmdir(dir);
    free(tr);
    free(ta);
    free(cr);
    free(ca);
    free(cb);
    scene_free(&s);
    return 0;
}
