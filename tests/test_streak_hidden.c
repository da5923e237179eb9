/* test_streak_hidden.c — a ball partly behind a cushion (issue 19, item 2: the moments' tails on
 * long streaks). The break (scenes/break-broadcast.yaml, the trajectory of scenes/break.yaml) as
 * make verifier-scan's 640x360, 16 spp cell renders its frames 44, 110, 188 and 254: the broadcast
 * preset, 360 deg at 30 fps from 0.3 s, a 1/60 s rolling shutter read top to bottom. Ball 5's
 * 22.3 px streak runs along the near cushion, whose top hides the lower rim of its silhouette from
 * the camera; the prediction did not know it, and the moments method (which weighs the rim most)
 * read its length 0.6-0.8 px short at a sigma of 0.16-0.18 px on all four seeds (z 3.6-4.8).
 * Here at half that size (the fractions are the same). Asserted, against the renderer's coverage
 * at 256 spp (an independent computation: the ray tracer's own cushions): the prediction's hidden
 * fraction (streak_prediction.table_hidden, from the camera and the table's geometry) is the
 * coverage's deficit, 1 - sum of coverage / predicted area: ball 5's 2.6 % against 2.9 % (within
 * 0.5 %; the other balls' deficits are 0.0-0.4 % at 256 spp, one 0.9 %), every other ball moving in
 * the frame that no ball hides 0 and its deficit within 1 %; and the moments, compared with the
 * visible part's predicted moments, measure ball 5's length without the bias. */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "streak.h"
#include "test_break_util.h"
#include "testutil.h"

Test(streak_hidden, cushion_hides_what_the_coverage_lacks, .timeout = 300)
{
    char *dir = tu_tempdir();
    char traj_path[512], err[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    char *sc = tu_break_scene(dir, traj_path, NULL, 320, 180,
                              "  spp: 16\n  rolling_shutter: {readout: 0.016666666666666666, direction: top_to_bottom}\n",
                              &s);
    const double open = 0.3, shutter = 1.0 / 30.0;
    image_io_image img;
    tu_break_render(dir, sc, traj_path, open, shutter, 256, 1, &img);
    streak_report *r = tu_break_analyse(&s, &img, open, shutter);
    streak_options o = streak_default_options();
    o.open = open;
    o.shutter = shutter;
    o.rolling = s.camera.rolling;
    streak_prediction *p = malloc(sizeof *p);
    cr_assert_not_null(p);
    int nchecked = 0;
    double hid5 = -1.0, hid12 = -1.0, def5 = -1.0;
    for (int i = 0; i < r->pub.nballs; i++) {
        const bs_streak_ball *b = &r->pub.balls[i];
        cr_assert_eq(streak_predict(&s, i, &o, p, err, sizeof err), 0, "%s", err);
        if (b->ball == 5) hid5 = p->table_hidden;
        if (b->ball == 12) hid12 = p->table_hidden;
        if ((b->flags & (BS_FLAG_OCCLUDED | BS_FLAG_AT_REST | BS_FLAG_CLIPPED | BS_FLAG_BELOW_SLATE)) ||
            !(b->measured.area_px2 > 0.0))
            continue;
        const double deficit = 1.0 - b->measured.area_px2 / b->expected.area_px2;
        if (b->ball == 5) def5 = deficit;
        cr_expect(fabs(p->table_hidden - deficit) < 0.01,
                  "ball %d: the prediction hides %.4f of the silhouette, the coverage lacks %.4f (%.2f of %.2f px^2)",
                  b->ball, p->table_hidden, deficit, b->measured.area_px2, b->expected.area_px2);
        nchecked++;
    }
    cr_expect_geq(nchecked, 8, "%d balls compared", nchecked);
    cr_expect(hid5 > 0.02 && fabs(hid5 - def5) < 0.005,
              "ball 5 behind the near cushion: %.4f of its silhouette hidden, its coverage lacks %.4f", hid5, def5);
    cr_expect(hid12 == 0.0, "ball 12 in the open: %.4f hidden", hid12);
    free(r);
    image_io_free(&img);
    free(p);
    scene_free(&s);
    free(sc);
    free(dir);
}

/* The scan's frame itself (640x360, 16 spp) over render seeds 1-8: ball 5's moments against the
 * trajectory, which is right. Without the hidden part's correction (streak_moments.cpp) its length
 * read 0.63 px short on average over seeds 1-30 (every seed 0.4-0.85 px short, sigma 0.18: RMS z
 * 4.0, 29 of 30 beyond 3); with it 0.08 px short (RMS z 0.88, none beyond 3). Asserted: the mean
 * signed length error within 0.25 px of 0 and the RMS of z below 2; ball 12 (in the open, no
 * correction) the same. */
Test(streak_hidden, moments_compare_with_the_visible_part, .timeout = 300)
{
    char *dir = tu_tempdir();
    char traj_path[512];
    tu_break_traj(dir, traj_path, sizeof traj_path);
    scene s;
    char *sc = tu_break_scene(dir, traj_path, NULL, 640, 360,
                              "  spp: 16\n  rolling_shutter: {readout: 0.016666666666666666, direction: top_to_bottom}\n",
                              &s);
    const double open = 0.3, shutter = 1.0 / 30.0;
    const int nseeds = 8, balls[2] = {5, 12};
    double dl[2] = {0, 0}, z2[2] = {0, 0};
    int n[2] = {0, 0};
    for (int seed = 1; seed <= nseeds; seed++) {
        image_io_image img;
        tu_break_render(dir, sc, traj_path, open, shutter, 16, seed, &img);
        streak_report *r = tu_break_analyse(&s, &img, open, shutter);
        for (int i = 0; i < 2; i++) {
            const bs_streak_ball *b = tu_streak_ball(r, balls[i]);
            cr_expect(b->moments.applicable && b->moments.uncertainty_px > 0.0, "seed %d, ball %d: no moments", seed,
                      balls[i]);
            if (!(b->moments.applicable && b->moments.uncertainty_px > 0.0)) continue;
            dl[i] += b->moments.length_px - b->expected.length_px;
            z2[i] += pow(b->moments.error_px / b->moments.uncertainty_px, 2);
            n[i]++;
        }
        free(r);
        image_io_free(&img);
    }
    for (int i = 0; i < 2; i++) {
        cr_assert_eq(n[i], nseeds, "ball %d: moments on %d of %d seeds", balls[i], n[i], nseeds);
        cr_expect(fabs(dl[i] / n[i]) < 0.25, "ball %d: the moments' length off by %.3f px on average", balls[i], dl[i] / n[i]);
        cr_expect(sqrt(z2[i] / n[i]) < 2.0, "ball %d: RMS z %.2f over %d seeds", balls[i], sqrt(z2[i] / n[i]), n[i]);
    }
    scene_free(&s);
    free(sc);
    free(dir);
}
