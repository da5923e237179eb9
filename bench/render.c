/* bench-render — render-time benchmarks, printed as a markdown table.
 *
 * usage: bench-render [SCENE] [RUNS]   (default scenes/seed-motion-blur.yaml, 7 runs)
 *
 * Runs, side by side and interleaved so that machine load hits all alike: the scene as it is
 * (motion blur), the same scene with every ball static where it is at mid-shutter, and that
 * static scene with the shutter closed (0 s). Reports the median and the minimum wall time of
 * render_scene() (scene loading and image writing excluded) and the ratios of the medians.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "render.h"
#include "scene.h"
#include "studies.h"

int main(int argc, char **argv)
{
    st_standard_options(argc, argv, "bench-render",
                        "[SCENE] [RUNS]\nRender time of SCENE (default the seed scene) against the same scene with every ball static;\nmarkdown on stdout. Run from the top folder.\n");
    const char *path = argc > 1 ? argv[1] : "scenes/seed-motion-blur.yaml";
    int runs = argc > 2 ? atoi(argv[2]) : 7;
    if (runs < 1) runs = 1;
    char err[1024];
    scene moving, still;
    if (scene_load(path, &moving, err, sizeof err) != 0 || scene_load(path, &still, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    double mid = moving.camera.shutter_open + 0.5 * moving.camera.shutter;
    for (int i = 0; i < still.nballs; i++) {
        scene_ball *b = &still.balls[i];
        vec3 p;
        quat q;
        scene_ball_pose(b, mid, &p, &q);
        b->nkeys = 1;
        b->keys[0] = (scene_key){0.0, p, q};
    }
    render_opts om = render_default_opts(&moving), os = render_default_opts(&still), oc = os;
    oc.shutter = 0.0;
    const char *names[3] = {"motion blur (the scene as it is)", "all balls static, shutter open",
                            "all balls static, shutter 0"};
    const scene *sc[3] = {&moving, &still, &still};
    const render_opts *op[3] = {&om, &os, &oc};
    double *t[3];
    for (int k = 0; k < 3; k++) t[k] = malloc(sizeof(double) * (size_t)runs);
    render_image img;
    render_scene(&moving, &om, &img, err, sizeof err); /* warm-up: page in, glyph font cache */
    render_image_free(&img);
    for (int r = 0; r < runs; r++)
        for (int k = 0; k < 3; k++) {
            double a = st_now();
            if (render_scene(sc[k], op[k], &img, err, sizeof err) != 0) {
                fprintf(stderr, "%s\n", err);
                return 1;
            }
            t[k][r] = st_now() - a;
            render_image_free(&img);
        }
    double mins[3], meds[3];
    for (int k = 0; k < 3; k++) {
        double m = t[k][0];
        for (int r = 1; r < runs; r++) m = m < t[k][r] ? m : t[k][r];
        mins[k] = m;
        meds[k] = st_median(t[k], runs);
    }
    printf("Render of `%s`, %dx%d, %d spp, shutter %g s, %d runs each, interleaved:\n\n", path, om.width, om.height,
           om.spp, om.shutter, runs);
    printf("| variant | median (s) | min (s) | ratio to static |\n| --- | --- | --- | --- |\n");
    for (int k = 0; k < 3; k++)
        printf("| %s | %.3f | %.3f | %.2fx |\n", names[k], meds[k], mins[k], meds[k] / meds[1]);
    printf("\nMotion-blur overhead (median moving / median static): %.2fx\n", meds[0] / meds[1]);
    for (int k = 0; k < 3; k++) free(t[k]);
    scene_free(&moving);
    scene_free(&still);
    return 0;
}
