/* bench-api — the seed shutter sweep through the public API in one process: for each shutter time
 * the scene is rendered with coverage (its own size and spp), its streaks measured and verified,
 * and the EXR and the JSON report written, as `make sweep` does with breakshot-render and
 * breakshot-streak. tools/scripts/bench.sh runs it beside that program loop.
 *
 *   bench-api SCENE OUT_DIR SHUTTER...
 *
 * Prints "verdict SHUTTER BALL VERDICT" per streak, then "in_process_s T" (from before the scene
 * is loaded to after the last report is written).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "breakshot/breakshot.h"
#include "studies.h"

int main(int argc, char **argv)
{
    st_standard_options(argc, argv, "bench-api", "SCENE OUT_DIR SHUTTER...\n");
    if (argc < 4) {
        fprintf(stderr, "usage: bench-api SCENE OUT_DIR SHUTTER...\n");
        return 2;
    }
    double t0 = st_now();
    bs_error e;
    bs_scene *s;
    if (bs_scene_load(argv[1], &s, &e) != BS_OK) {
        fprintf(stderr, "bench-api: %s\n", e.message);
        return 2;
    }
    int rc = 0;
    for (int k = 3; k < argc && rc == 0; k++) {
        char *end;
        double shutter = strtod(argv[k], &end);
        if (end == argv[k] || *end || !(shutter >= 0)) {
            fprintf(stderr, "bench-api: '%s' is not a shutter time\n", argv[k]);
            rc = 2;
            break;
        }
        bs_render_def rd = bs_render_def_default(s);
        rd.shutter = shutter;
        rd.coverage = 1;
        bs_image img;
        if (bs_render(s, &rd, &img, &e) != BS_OK) {
            fprintf(stderr, "bench-api: %s\n", e.message);
            rc = 1;
            break;
        }
        bs_streak_def sd = bs_streak_def_default(s);
        sd.shutter = shutter;
        bs_streak_report rep;
        char exr[4096], json[4096];
        snprintf(exr, sizeof exr, "%s/shutter-%s.exr", argv[2], argv[k]);
        snprintf(json, sizeof json, "%s/shutter-%s.json", argv[2], argv[k]);
        bs_streak_outputs out = {.json_path = json, .image_name = exr, .scene_name = argv[1]};
        if (bs_image_write(exr, &img, &e) != BS_OK || bs_measure_streaks(s, &img, &sd, &rep, &e) != BS_OK ||
            bs_streak_write(s, &img, &sd, &rep, &out, &e) != BS_OK) {
            fprintf(stderr, "bench-api: %s\n", e.message);
            rc = 1;
        } else {
            for (int i = 0; i < rep.nballs; i++)
                printf("verdict %s %d %s\n", argv[k], rep.balls[i].ball, bs_verdict_name(rep.balls[i].verdict));
        }
        bs_image_free(&img);
    }
    bs_scene_free(s);
    printf("in_process_s %.4f\n", st_now() - t0);
    return rc;
}
