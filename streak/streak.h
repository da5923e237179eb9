/* streak.h — measure each ball's motion-blur streak in an image and verify it against the
 * trajectory (C-callable interface of the streak analyser; C++/OpenCV inside).
 *
 * Two halves that never look at each other's numbers:
 *   - streak_predict(): from the scene camera (common/camera.h) and the ball's keyframes
 *     (scene_ball_pose) only — the projected centre and the exact perspective silhouette (the
 *     ellipse of the cone tangent to the sphere) at many instants across the shutter, and from
 *     them the expected start, end, path length, time-averaged coverage moments.
 *   - streak_analyse(): from the image's linear coverage of each ball — the predicted time
 *     density fitted to the coverage's column sums, moments, 50%-of-plateau crossings, each
 *     with a 1-sigma uncertainty from the image — then a verdict. A ball without coverage is
 *     measured, given a clean plate, on image minus plate with a free amplitude
 *     ("plate_profile", a systematic term in its uncertainty).
 *
 * Image coordinates are continuous pixels, x right, y down, pixel (i, j) centred at
 * (i + 0.5, j + 0.5), as in camera.h. Lengths are pixels, times seconds.
 */
#ifndef BREAKSHOT_STREAK_H
#define BREAKSHOT_STREAK_H

#include <stddef.h>

#include "breakshot/breakshot.h"
#include "image_io.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The shared headers are plain C without linkage guards; they are given C linkage here. */
#include "camera.h"
#include "scene.h"
#include "shutter.h"

#define STREAK_MAX_BALLS SCENE_MAX_BALLS /* the one ball limit (scene.h) */
#define STREAK_MAX_SAMPLES 4096
/* The tolerance's range, px (the flag's, the C API's and Python's): a streak measured to better
 * than a thousandth of a pixel is beyond any method here (their 1 sigma is 0.01-0.1 px), and a
 * tolerance of more than 100 px passes a ball that is not where the trajectory puts it. */
#define STREAK_DEFAULT_TOLERANCE 0.5 /* streak_default_options, bs_streak_def_default, the flag */
#define STREAK_MIN_TOLERANCE 1e-3
#define STREAK_MAX_TOLERANCE 100.0

typedef struct {
    double open;      /* s, shutter open time */
    double shutter;   /* s, exposure length (0: one instant) */
    double tolerance; /* px, largest error that passes (default 0.5) */
    int nsamples;     /* instants sampled across the shutter for the prediction (default 1024) */
    /* Clean plate: the same render without the balls that move within the shutter
     * (`breakshot-render --clean-plate`), same size, linear. A ball without a `cov.N` channel is
     * then measured on the difference image (method "plate_profile"); NULL: no plate. */
    const image_io_image *plate;
    /* The camera's exposure (common/shutter.h): the shutter curve weights the prediction's
     * instants (drawn by the inverse CDF, as the renderer draws its sample times), the rolling
     * shutter exposes image row y at open + a + b y. Defaults: box, global shutter. */
    shutter_curve curve;
    rolling_shutter rolling;
    /* For tests of the column fit's rules on frames the 2-D fit of a short streak
     * (streak_rim.cpp) would measure: every streak through its column sums. Default 0. */
    int columns_only;
} streak_options;

/* Defaults: open/shutter from nothing (0, 0.5 — callers take them from the scene camera),
 * tolerance 0.5 px, 1024 samples, no plate. */
streak_options streak_default_options(void);

/* The verdicts (bs_verdict; BS_VERDICT_HIDDEN: the ball is below the slate, in a pocket, for the
 * whole exposure, so the geometry says there is nothing to see of it, or too little to measure;
 * never a fail, never "not found"), the flag bits (BS_FLAG_*), the run's status
 * (bs_streak_status) and the report itself (bs_streak_report, below) are the public header's:
 * the analyser fills the type the library hands out. Their names are these tables,
 * X(constant, its number in breakshot.h, name); streak_measure.cpp makes the name functions of
 * them and pins every number with a static assertion.
 *
 * Flags say why a result is what it is. The first group (STREAK_FLAGS_UNRELIABLE) makes a verdict
 * inconclusive whatever the measurement says (the measurement cannot be trusted); the second
 * (STREAK_FLAGS_WEAK) only turns a pass into "inconclusive" (the measurement is sound but there
 * is too little streak to verify), while a clear mismatch still fails; the rest inform. */
#define STREAK_VERDICTS(X)                        \
    X(BS_VERDICT_PASS, 0, "pass")                 \
    X(BS_VERDICT_FAIL, 1, "fail")                 \
    X(BS_VERDICT_INCONCLUSIVE, 2, "inconclusive") \
    X(BS_VERDICT_HIDDEN, 3, "hidden")
#define STREAK_STATUSES(X)                                \
    X(BS_STREAK_VERIFIED, 0, "verified")                  \
    X(BS_STREAK_FAILED, 1, "fail")                        \
    X(BS_STREAK_NOTHING_VERIFIED, 3, "nothing_verified")
/* occluded: another ball covers part of the streak; curved: the centre path bends within the
 * exposure; leaves_frame: too little of the path inside the image; saturated: clipped pixel
 * values where coverage is estimated; not_found: no coverage for this ball in the image;
 * shorter_than_ball: path shorter than the ball's diameter; at_rest: the ball does not move
 * during the exposure; partly_at_rest: at rest for part of it; clipped: the streak touches the
 * image border; fragmented: coverage in more than one connected component; mass_mismatch: the
 * summed coverage differs from the silhouette area; axis_mismatch: the measured axis differs from
 * the predicted one; below_slate: (partly) below the slate, in a pocket, for part of the
 * exposure, measured on the rest. */
#define STREAK_FLAGS(X)                                   \
    X(BS_FLAG_OCCLUDED, 1u << 0, "occluded")              \
    X(BS_FLAG_CURVED, 1u << 1, "curved")                  \
    X(BS_FLAG_LEAVES_FRAME, 1u << 2, "leaves_frame")      \
    X(BS_FLAG_SATURATED, 1u << 3, "saturated")            \
    X(BS_FLAG_NOT_FOUND, 1u << 4, "not_found")            \
    X(BS_FLAG_SHORT, 1u << 8, "shorter_than_ball")        \
    X(BS_FLAG_AT_REST, 1u << 9, "at_rest")                \
    X(BS_FLAG_PARTLY_AT_REST, 1u << 16, "partly_at_rest") \
    X(BS_FLAG_CLIPPED, 1u << 17, "clipped")               \
    X(BS_FLAG_FRAGMENTED, 1u << 18, "fragmented")         \
    X(BS_FLAG_MASS_MISMATCH, 1u << 19, "mass_mismatch")   \
    X(BS_FLAG_AXIS_MISMATCH, 1u << 20, "axis_mismatch")   \
    X(BS_FLAG_BELOW_SLATE, 1u << 21, "below_slate")
#define STREAK_FLAGS_UNRELIABLE 0xffu
#define STREAK_FLAGS_WEAK 0xff00u

/* Name of one flag bit ("occluded", "curved", ...), or NULL. */
const char *streak_flag_name(unsigned bit);
/* Name of a verdict; "inconclusive" for a number that is none. */
const char *streak_verdict_name(bs_verdict v);

/* The geometry of a streak is bs_streak_geom (the centre at the start and end of interval_s, px,
 * clipped: see interval_s; the centre path length; the time-averaged silhouette area = sum of
 * coverage, px^2; the coverage-weighted centroid and covariance xx, xy, yy; the bbox x0, y0, x1,
 * y1 of everything the ball covers); a measurement by one method is bs_streak_method (its start,
 * end and length, px; error_px the max of |d start|, |d end|, |d length|; uncertainty_px its 1
 * sigma when the method can tell, else 0). */

/* Prediction of one ball over the shutter (all from geometry). */
typedef struct {
    int ball;             /* ball number */
    int nsamples;         /* instants used (midpoints of equal sub-intervals) */
    double t0, t1;        /* s, the part of the shutter the start/end/length refer to */
    bs_streak_geom geom;     /* moments of the time-averaged coverage, unclipped */
    double diameter;      /* px, mean silhouette extent along the path axis */
    double axis[2];       /* unit direction start -> end (or the silhouette's, at rest) */
    double moving_fraction; /* of the exposure time during which the centre moves */
    double max_deviation; /* px, largest distance of the centre path from its chord */
    double speed_ratio;   /* max/min image speed over the moving part (1: constant) */
    int clipped;          /* some silhouette leaves the image */
    /* Below the slate (common/table.h): instants at which some of the ball is under the bed
     * plane (it is falling into, or lies in, a pocket). Those are never measured: start, end and
     * length refer to the instants wholly inside the image and wholly above the slate. */
    int nbelow;              /* instants (partly) below the slate */
    int pocket;              /* the pocket of the first of them (its centre's drop disc), or -1 */
    double visible_fraction; /* time-averaged silhouette area not hidden by the slate / all of it */
    int partial;             /* clipped, or nbelow > 0: start/end refer to a part of the exposure */
    /* time-averaged fraction of the silhouette area that a cushion or a rail (common/table.h's
     * cushion_top, rail_top) hides from the camera: the coverage lacks it (not modelled) */
    double table_hidden;
    double table_hidden_c[2], table_hidden_cov[3]; /* the hidden part's centroid and covariance, px (0: none) */
    /* per-instant samples, for profiles and drawings */
    double t[STREAK_MAX_SAMPLES];       /* s, the instant on the shutter's clock (row 0's, rolling) */
    /* s, the world time the ball is seen at in instant k: t[k] under a global shutter, its centre's
     * row's time under a rolling one (camera_ball_time of common/camera.h) */
    double w[STREAK_MAX_SAMPLES];
    /* a rolling shutter's seconds per image row (rolling_line's b of common/shutter.h, signed;
     * 0 without one): image row y is seen row_s (y - c[k][1]) after w[k] */
    double row_s;
    double c[STREAK_MAX_SAMPLES][2];    /* projected centre, px */
    double m[STREAK_MAX_SAMPLES][2];    /* silhouette ellipse centre, px */
    double q[STREAK_MAX_SAMPLES][3];    /* ellipse shape Q (xx, xy, yy): (x-m)^T Q^-1 (x-m) <= 1 */
    double area[STREAK_MAX_SAMPLES];    /* ellipse area, px^2 */
    double depth[STREAK_MAX_SAMPLES];   /* distance of the centre from the eye, m */
    double vis[STREAK_MAX_SAMPLES];     /* fraction of the silhouette the slate does not hide */
    unsigned char below[STREAK_MAX_SAMPLES]; /* some of the ball under the bed plane */
    /* Behind the camera: instants at which the ball is not wholly in front of the eye plane, so
     * outside the frame (the streak is clipped there). Such an instant is a stand-in at
     * (STREAK_BEHIND_PX, STREAK_BEHIND_PX) with no area, visibility 0 and an infinite depth. */
    int nbehind;
    unsigned char behind[STREAK_MAX_SAMPLES];
} streak_prediction;
#define STREAK_BEHIND_PX (-1e6)

/* Project ball `index` of scene s over [opt->open, opt->open + opt->shutter]. Returns 0, or -1
 * with a message (a shutter curve or table that cannot be built). A ball behind the camera at
 * some instants is outside the frame then (nbehind, behind[]), not an error. */
int streak_predict(const scene *s, int index, const streak_options *opt, streak_prediction *p,
                   char *err, size_t errlen);

/* Exact perspective silhouette of a sphere (centre p, radius r, world metres) for the camera
 * `cam`: ellipse centre m and shape Q as above, area in px^2. Returns 0,
 * or -1 if the sphere is not entirely in front of the camera. */
int streak_silhouette(const camera_model *cam, const double p[3], double r, double m[2], double q[3],
                      double *area);

/* One ball's result is bs_streak_ball: method "crossings", "moments", "profile" (the most precise
 * that applies), "plate_profile" (measured against a clean plate), "position" (at rest) or
 * "none"; signal "plate" when measured on the image minus the clean plate (no cov.N channel: the
 * `profile` slot then holds the plate_profile fit), else "coverage"; error_px and uncertainty_px
 * that method's (the failing method's on a fail); reason the verdict's in words; interval_s the
 * part of the shutter start and end refer to; visible_fraction of the time-averaged silhouette
 * predicted not hidden by the slate (1 unless the ball drops into or lies in a pocket). */
void streak_set_method(bs_streak_ball *r, const char *method); /* one of the names above */
int streak_from_plate(const bs_streak_ball *r);                /* signal is "plate" */

/* The shear of a streak, which the public report does not carry (the JSON's "shear"): the slope
 * of its per-row centroid against the row (per-column, for a mostly vertical path), px per px,
 * predicted and measured; `fit` holds its error and uncertainty in px at the ball's edge (slope
 * difference x half the diameter). A rolling shutter shears a ball moving at v px/s by
 * v readout / H per row. */
typedef struct {
    double expected, measured;
    bs_streak_method fit;
} streak_ball_shear;

/* The analyser's report: the public one as the library returns it (width, height, shutter_open_s,
 * shutter_s, tolerance_px, the camera model the prediction used: shutter_curve, readout_s; the
 * balls; status, failed and summary once streak_analyse is done), and each ball's shear. */
typedef struct {
    bs_streak_report pub;
    streak_ball_shear shear[STREAK_MAX_BALLS]; /* parallel to pub.balls */
} streak_report;

/* Measure every ball of scene s in img and verify it (against opt->plate for the balls img has
 * no cov.N channel for). Returns 0 (report filled), or -1 with a message for bad input (size
 * differs from the scene camera, a plate of another size). */
int streak_analyse(const scene *s, const image_io_image *img, const streak_options *opt,
                   streak_report *rep, char *err, size_t errlen);

/* The run's outcome, also breakshot-streak's exit status (bs_streak_status). "Nothing verified"
 * is not "verified": a run in which no moving streak passes (every ball inconclusive or at rest)
 * has a status of its own. */
bs_streak_status streak_report_status(const streak_report *rep);
/* Name of a status: "verified", "fail", "nothing_verified". */
const char *streak_status_name(int status);
/* The summary line of a report ("2 pass, 0 fail, 1 inconclusive, 13 at rest: verified"), into
 * buf (NUL-terminated, cut to n). */
void streak_report_summary(const streak_report *rep, char *buf, size_t n);

/* Outputs, each written straight to path (not atomically: streak_write_outputs does that); 0 or
 * -1 with the reason in err. */
int streak_write_json(const char *path, const streak_report *rep, const char *image_path,
                      const char *scene_path, char *err, size_t errlen);
int streak_write_csv(const char *path, const streak_report *rep, char *err, size_t errlen);
/* Overlay drawn on the image (2x size): predicted path and outlines, measured contour, axis,
 * crossing ticks and a box of numbers per ball. Needs the scene for the outlines. */
int streak_write_overlay(const char *path, const scene *s, const image_io_image *img,
                         const streak_options *opt, const streak_report *rep, char *err,
                         size_t errlen);
/* A one-line-per-ball table on f (FILE *). */
void streak_print_table(void *f, const streak_report *rep);

/* Any of the three outputs (NULL: not written), all or none, each through one temporary file
 * (common/fileio.h). 0, or a negative status with "PATH: not written (...)" in err. */
int streak_write_outputs(const char *json, const char *csv, const char *overlay, const scene *s,
                         const image_io_image *img, const streak_options *opt, const streak_report *rep,
                         const char *image_path, const char *scene_path, char *err, size_t errlen);

/* The JSON and the CSV as malloc'd text (NULL if memory ran out). */
char *streak_format_json(const streak_report *rep, const char *image_path, const char *scene_path);
char *streak_format_csv(const streak_report *rep);

#ifdef __cplusplus
}
#endif

#endif
