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
} streak_options;

/* Defaults: open/shutter from nothing (0, 0.5 — callers take them from the scene camera),
 * tolerance 0.5 px, 1024 samples, no plate. */
streak_options streak_default_options(void);

/* Hidden: the ball is below the slate (in a pocket) for the whole exposure, so the geometry says
 * there is nothing to see of it, or too little to measure; never a fail, never "not found". */
typedef enum { STREAK_PASS = 0, STREAK_FAIL = 1, STREAK_INCONCLUSIVE = 2, STREAK_HIDDEN = 3 } streak_verdict;

/* Flags: why a result is what it is. The first group makes a verdict inconclusive whatever
 * the measurement says (the measurement cannot be trusted); the second only turns a pass into
 * "inconclusive" (the measurement is sound but there is too little streak to verify), while a
 * clear mismatch still fails. */
enum {
    STREAK_FLAG_OCCLUDED = 1u << 0,     /* another ball covers part of the streak */
    STREAK_FLAG_CURVED = 1u << 1,       /* centre path bends within the exposure */
    STREAK_FLAG_LEAVES_FRAME = 1u << 2, /* too little of the path inside the image */
    STREAK_FLAG_SATURATED = 1u << 3,    /* clipped pixel values where coverage is estimated */
    STREAK_FLAG_NOT_FOUND = 1u << 4,    /* no coverage for this ball in the image */
    STREAK_FLAG_SHORT = 1u << 8,        /* path shorter than the ball's diameter */
    STREAK_FLAG_AT_REST = 1u << 9,      /* ball does not move during the exposure */
    /* informational */
    STREAK_FLAG_PARTLY_AT_REST = 1u << 16, /* at rest for part of the exposure */
    STREAK_FLAG_CLIPPED = 1u << 17,        /* streak touches the image border */
    STREAK_FLAG_FRAGMENTED = 1u << 18,     /* coverage in more than one connected component */
    STREAK_FLAG_MASS_MISMATCH = 1u << 19,  /* summed coverage differs from the silhouette area */
    STREAK_FLAG_AXIS_MISMATCH = 1u << 20,  /* measured axis differs from the predicted one */
    STREAK_FLAG_BELOW_SLATE = 1u << 21     /* (partly) below the slate, in a pocket, for part of
                                              the exposure: measured on the rest */
};
#define STREAK_FLAGS_UNRELIABLE 0xffu
#define STREAK_FLAGS_WEAK 0xff00u

/* Name of one flag bit ("occluded", "curved", ...), or NULL. */
const char *streak_flag_name(unsigned bit);
const char *streak_verdict_name(streak_verdict v);

/* Where the ball's centre was and how its coverage is spread. */
typedef struct {
    double start[2], end[2]; /* px, centre at shutter open / close (clipped: see t0, t1) */
    double length;           /* px, centre path length between start and end */
    double area;             /* px^2, time-averaged silhouette area = sum of coverage */
    double centroid[2];      /* px, coverage-weighted centroid */
    double cov[3];           /* px^2, coverage-weighted covariance xx, xy, yy */
    double bbox[4];          /* px, x0, y0, x1, y1 of everything the ball covers */
} streak_geom;

/* Prediction of one ball over the shutter (all from geometry). */
typedef struct {
    int ball;             /* ball number */
    int nsamples;         /* instants used (midpoints of equal sub-intervals) */
    double t0, t1;        /* s, the part of the shutter the start/end/length refer to */
    streak_geom geom;     /* moments of the time-averaged coverage, unclipped */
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
    /* per-instant samples, for profiles and drawings */
    double t[STREAK_MAX_SAMPLES];
    double c[STREAK_MAX_SAMPLES][2];    /* projected centre, px */
    double m[STREAK_MAX_SAMPLES][2];    /* silhouette ellipse centre, px */
    double q[STREAK_MAX_SAMPLES][3];    /* ellipse shape Q (xx, xy, yy): (x-m)^T Q^-1 (x-m) <= 1 */
    double area[STREAK_MAX_SAMPLES];    /* ellipse area, px^2 */
    double depth[STREAK_MAX_SAMPLES];   /* distance of the centre from the eye, m */
    double vis[STREAK_MAX_SAMPLES];     /* fraction of the silhouette the slate does not hide */
    unsigned char below[STREAK_MAX_SAMPLES]; /* some of the ball under the bed plane */
} streak_prediction;

/* Project ball `index` of scene s over [opt->open, opt->open + opt->shutter]. Returns 0, or -1
 * with a message (ball behind the camera). */
int streak_predict(const scene *s, int index, const streak_options *opt, streak_prediction *p,
                   char *err, size_t errlen);

/* Exact perspective silhouette of a sphere (centre p, radius r, world metres) for the camera
 * `cam`: ellipse centre m and shape Q as above, area in px^2. Returns 0,
 * or -1 if the sphere is not entirely in front of the camera. */
int streak_silhouette(const camera_model *cam, const double p[3], double r, double m[2], double q[3],
                      double *area);

/* A measurement by one method. */
typedef struct {
    int applicable;
    double start[2], end[2], length; /* px */
    double error;                    /* px, max of |d start|, |d end|, |d length| */
    double sigma;                    /* px, 1-sigma uncertainty when the method can tell (else 0) */
} streak_method;

typedef struct {
    int ball;
    streak_geom expected, measured;
    const char *method;  /* "crossings", "moments", "profile" (the most precise that applies),
                            "plate_profile" (measured against a clean plate), "position" (at
                            rest) or "none" */
    int from_plate;      /* measured on the image minus the clean plate (no cov.N channel);
                            the `profile` slot then holds the plate_profile fit */
    double error_px;     /* px, that method's error (the failing method's on a fail) */
    double sigma_px;     /* px, its 1-sigma uncertainty */
    streak_verdict verdict;
    unsigned flags;
    char reason[160];    /* human-readable reason for the verdict */
    streak_method crossings, moments, profile;
    double axis[2];      /* measured axis (unit) */
    double cross_pos[2][2]; /* px, the two 50%-of-plateau crossings (when applicable) */
    double t0, t1;       /* s, interval the start/end refer to */
    double visible_fraction; /* of the time-averaged silhouette, predicted not hidden by the slate
                                (1 unless the ball drops into or lies in a pocket) */
    /* The shear of the streak: the slope of its per-row centroid against the row (per-column,
     * for a mostly vertical path), px per px, predicted and measured; `shear` holds its error
     * and sigma in px at the ball's edge (slope difference x half the diameter). A rolling
     * shutter shears a ball moving at v px/s by v readout / H per row. */
    double shear_expected, shear_measured;
    streak_method shear;
} streak_result;

typedef struct {
    int nballs;
    streak_result balls[STREAK_MAX_BALLS];
    int width, height;
    double open, shutter, tolerance;
    shutter_kind curve;  /* the camera model the prediction used */
    double readout;      /* s */
} streak_report;

/* Measure every ball of scene s in img and verify it (against opt->plate for the balls img has
 * no cov.N channel for). Returns 0 (report filled), or -1 with a message for bad input (size
 * differs from the scene camera, a plate of another size, a ball behind the camera). */
int streak_analyse(const scene *s, const image_io_image *img, const streak_options *opt,
                   streak_report *rep, char *err, size_t errlen);

/* The run's outcome, also breakshot-streak's exit status. "Nothing verified" is not "verified":
 * a run in which no moving streak passes (every ball inconclusive or at rest) has a status of its
 * own. */
enum {
    STREAK_STATUS_VERIFIED = 0,         /* no fail, and at least one moving streak passes */
    STREAK_STATUS_FAIL = 1,             /* some ball fails */
    STREAK_STATUS_NOTHING_VERIFIED = 3  /* no fail, but no moving streak is conclusive */
};
int streak_report_status(const streak_report *rep);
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
