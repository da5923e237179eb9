/* test_break_util.h — the break's frames as make verifier-scan makes them, for the streak suites
 * that check the verifier on them (test_streak_calibration.c, test_streak_verdict.c,
 * test_streak_shear.c). */
#ifndef BREAKSHOT_TEST_BREAK_UTIL_H
#define BREAKSHOT_TEST_BREAK_UTIL_H

#include <stddef.h>

#include "image_io.h"
#include "scene.h"
#include "streak.h"

/* Run cmd; assert exit 0 (its output in the message otherwise). */
void tu_run_ok(const char *cmd);
/* The break's trajectory, breakshot-sim scenes/break.yaml, into DIR/break.csv (path in traj_path). */
void tu_break_traj(const char *dir, char *traj_path, size_t n);
/* Scene file scene_path loaded into *s with the trajectory traj_path applied (asserted). */
void tu_load_with_traj(const char *scene_path, const char *traj_path, scene *s);
/* scenes/break-broadcast.yaml with its camera edited as make verifier-scan edits it: the preset
 * line replaced by `camera` (NULL: kept), the size WxH, the spp line replaced by `spp_lines` (NULL:
 * kept; the curve and rolling shutter go after it), written to DIR/b.yaml and loaded into *s with
 * the trajectory applied; the scene file's path (the caller frees it). */
char *tu_break_scene(const char *dir, const char *traj_path, const char *camera, int w, int h, const char *spp_lines,
                     scene *s);
/* breakshot-render's coverage of scene file sc (DIR/f.exr) from open over shutter at spp and seed,
 * into *img (the caller frees it). */
void tu_break_render(const char *dir, const char *sc, const char *traj_path, double open, double shutter, int spp,
                     int seed, image_io_image *img);
/* img analysed from open over shutter with the scene's shutter curve and rolling shutter, the
 * other options the defaults: the report (the caller frees it). */
streak_report *tu_break_analyse(const scene *s, const image_io_image *img, double open, double shutter);
/* The same, every streak measured by its column sums where columns_only (streak_options: the
 * column fit's rules on frames whose short streaks the 2-D fit would measure). */
streak_report *tu_break_analyse_columns(const scene *s, const image_io_image *img, double open, double shutter,
                                        int columns_only);

#endif
