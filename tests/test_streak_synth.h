/* test_streak_synth.h — test helpers for the streak analyser: scenes built in code and an
 * independent coverage rasteriser.
 *
 * The rasteriser knows nothing of silhouette ellipses or moments: per pixel it shoots
 * n x n stratified jittered camera rays (camera_dir of common/camera.h) at stratified, shuffled
 * times in [open, open + shutter) and records which ball each ray hits first (exact ray-sphere
 * test against scene_ball_pose at the ray's time) — the renderer's `--aov coverage` definition.
 */
#ifndef BREAKSHOT_TEST_STREAK_SYNTH_H
#define BREAKSHOT_TEST_STREAK_SYNTH_H

#include "image_io.h"
#include "scene.h"

/* Add ball `number` moving through nkeys (t, x, y) keys at z = R (radius R). */
void synth_add_ball(scene *s, int number, int nkeys, const double *t, const double *x,
                    const double *y);

/* The seed scene (issue 2 item 9): cue ball and 1 ball moving, 14 balls at rest behind. */
void synth_seed_scene(scene *s);

/* Coverage image: width x height of s->camera, R,G,B = 0.1 everywhere, a `cov.N` plane per
 * ball, side*side samples per pixel. Deterministic for a given seed. */
void synth_coverage(const scene *s, double open, double shutter, int side, unsigned seed,
                    image_io_image *img);

#endif
