/* breakshot.h — Breakshot as a library: load a scene, simulate its shot, render it with motion
 * blur and measure the blur streaks, all in one process. The one public header of libbreakshot.
 *
 *     bs_error err;
 *     bs_scene *scene;
 *     if (bs_scene_load("scenes/break.yaml", &scene, &err) != BS_OK) { puts(err.message); ... }
 *     bs_sim_def sd = bs_sim_def_default(scene);      // the scene's shot, until, tolerance
 *     sd.shot.speed = 9.0;                            // state only what differs
 *     bs_traj *traj;
 *     bs_sim_stats stats;
 *     bs_simulate(scene, &sd, &traj, &stats, &err);
 *     bs_render_def rd = bs_render_def_default(scene); // the scene's camera
 *     rd.traj = traj; rd.shutter = 0.25; rd.coverage = 1;
 *     bs_image img;
 *     bs_render(scene, &rd, &img, &err);
 *     bs_streak_def kd = bs_streak_def_default(scene);
 *     kd.traj = traj; kd.shutter = rd.shutter;
 *     bs_streak_report rep;
 *     bs_measure_streaks(scene, &img, &kd, &rep, &err);
 *     bs_image_write("shot.exr", &img, &err);
 *     bs_image_free(&img); bs_traj_free(traj); bs_scene_free(scene);
 *
 * Conventions
 *   - Objects are created from a def struct filled by its defaults function (Box2D's way): new
 *     fields get defaults, callers set only what differs. Defaults come from the scene.
 *   - Every function that can fail returns a bs_status and, when `err` is not NULL, fills it
 *     with the status and a message ("FILE:LINE:COL: what is wrong" where there is a place). The
 *     error object is the caller's: there is no global last error. On success err->status is
 *     BS_OK and err->message is empty.
 *   - Handles (bs_scene, bs_traj) are opaque; the library allocates them, the caller frees them
 *     with the matching _free function (NULL is accepted). Nothing is shared between handles, so
 *     different handles may be used from different threads at once; one handle may be read
 *     (simulated, rendered, measured) from several threads at once. Same input, same def ->
 *     bit-identical output, whatever the thread count and whatever runs in other threads.
 *   - The library never prints and never exits. Long work reports progress through an optional
 *     callback.
 *   - Units are SI (m, s, kg) unless a field's name says otherwise (`_deg`, `_px`).
 *   - Files are written atomically: to a temporary sibling, renamed over the destination once
 *     complete; a failure leaves no partial file and keeps the old one.
 */
#ifndef BREAKSHOT_BREAKSHOT_H
#define BREAKSHOT_BREAKSHOT_H

#include <stddef.h>
#include <stdint.h>

#if defined(BS_BUILDING_LIBRARY) && defined(__GNUC__)
#define BS_API __attribute__((visibility("default")))
#else
#define BS_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

#define BS_VERSION_MAJOR 0
#define BS_VERSION_MINOR 1
#define BS_VERSION_PATCH 0
#define BS_VERSION_STRING "0.1.0"

/* The library's version ("0.1.0"), which may differ from the header's BS_VERSION_STRING. */
BS_API const char *bs_version(void);

/* ---- status and errors ---------------------------------------------------------------------- */

typedef enum {
    BS_OK = 0,
    BS_ERR_INPUT = 1,      /* bad input: a scene, a trajectory, an image, a def field out of range */
    BS_ERR_NOMEM = 2,      /* memory ran out */
    BS_ERR_IO = 3,         /* a file could not be read or written */
    BS_ERR_LIMIT = 4,      /* a limit stopped the work (the simulator's event or step cap, an
                              image larger than the machine's memory); see the function */
    BS_ERR_UNSUPPORTED = 5 /* a request this build or function cannot do */
} bs_status;

/* "ok", "input", "nomem", "io", "limit", "unsupported" (or "unknown"). */
BS_API const char *bs_status_name(bs_status s);

#define BS_ERROR_MAX 1024

typedef struct {
    bs_status status;
    char message[BS_ERROR_MAX]; /* NUL-terminated; "" on success */
} bs_error;

/* The most balls a scene holds (numbers 0..15, 0 is the cue ball). */
#define BS_MAX_BALLS 16

/* Optional progress report of long work: stage ("render"), fraction done in [0, 1]. Called from
 * the thread that called the library function or from one of its workers, never from two at
 * once; it must not call back into the library with the same objects. */
typedef void (*bs_progress_fn)(void *user, const char *stage, double fraction);

/* ---- scenes ------------------------------------------------------------------------------- */

typedef struct bs_scene bs_scene;

/* Load and check a scene file (YAML, docs/scene-format.md). BS_ERR_INPUT with
 * "FILE:LINE:COL: ..." for a bad scene, BS_ERR_IO if it cannot be read, BS_ERR_NOMEM. */
BS_API bs_status bs_scene_load(const char *path, bs_scene **out, bs_error *err);

/* The same from YAML text in memory (len bytes; len may be (size_t)-1 for a NUL-terminated
 * string). `name` stands for the file in messages ("NAME:LINE:COL: ..."); NULL gives "<string>". */
BS_API bs_status bs_scene_from_yaml(const char *yaml, size_t len, const char *name, bs_scene **out,
                                    bs_error *err);

BS_API void bs_scene_free(bs_scene *s);

/* What a scene holds, for callers that need its camera and balls. Pointers stay valid as long as
 * the scene. */
typedef struct {
    const char *name;       /* the file path or the name given to bs_scene_from_yaml */
    int width, height;      /* camera image size, px */
    int spp;                /* samples per pixel */
    double shutter_open;    /* s */
    double shutter;         /* s */
    int nballs;
    int ball_number[BS_MAX_BALLS];
    double ball_radius[BS_MAX_BALLS]; /* m */
    int has_shot;           /* the scene has a `shot:` */
    /* the camera model (docs/camera.md); added in 0.1 with the camera keys */
    double fps;             /* camera.fps, frames per second (default 60) */
    double shutter_angle;   /* camera.shutter_angle, degrees, when given; else 0 */
    double readout;         /* camera.rolling_shutter.readout, s (0: a global shutter) */
    int has_sensor;         /* the scene has a camera.sensor */
    int sensor_quality;     /* its JPEG quality, 1..100 (0 without a sensor) */
} bs_scene_info;

BS_API bs_scene_info bs_scene_get_info(const bs_scene *s);

/* ---- a base scene with keys set in it (many shots of one scene) ---------------------------
 * A base is a scene parsed and checked once; bs_scene_base_make then makes scenes of it with
 * dotted keys set ("shot.speed" = "3.5", "balls.0.at.1" = "0.05", "camera.eye" = "[0, -1, 2]"),
 * reading each value with the scene parser's own rules, ranges and messages, without writing or
 * parsing YAML again: what a Monte-Carlo loop of shots needs (breakshot-study's jobs are made so).
 * The keys it sets: camera.* (camera.shutter_curve not), table.*, physics.*, rack.*, shot.*,
 * sim.*, and balls.N.radius, balls.N.at, balls.N.at.K of a listed ball placed with `at:`; the
 * values: a plain word or number, or a flow list of them ("[a, b]"). bs_scene_base_can_set says
 * whether a key and value are of those (anything else needs the YAML: bs_scene_from_yaml). A base
 * is read-only once made: threads may make scenes of one base at once. */
typedef struct bs_scene_base bs_scene_base;

/* As bs_scene_load / bs_scene_from_yaml, the same checks and messages. */
BS_API bs_status bs_scene_base_load(const char *path, bs_scene_base **out, bs_error *err);
BS_API bs_status bs_scene_base_from_yaml(const char *yaml, size_t len, const char *name, bs_scene_base **out,
                                         bs_error *err);
/* 1 if bs_scene_base_make can set this key to this value (whether the value is in range or not:
 * that is make's to say), else 0. */
BS_API int bs_scene_base_can_set(const bs_scene_base *b, const char *key, const char *value);
/* The base's scene with keys[i] set to values[i] for i < n (n = 0: the base's own scene). The
 * scene, checks and messages of the base's YAML with those values written in ("NAME: shot.speed:
 * must be at most 50 m/s"): BS_ERR_INPUT for a bad value, BS_ERR_UNSUPPORTED for a key or value
 * bs_scene_base_can_set refuses, BS_ERR_NOMEM. */
BS_API bs_status bs_scene_base_make(const bs_scene_base *b, int n, const char *const *keys, const char *const *values,
                                    bs_scene **out, bs_error *err);
BS_API void bs_scene_base_free(bs_scene_base *b);

/* ---- trajectories ------------------------------------------------------------------------- */

/* Motion state of a keyframe (what the simulator says starts at it); BS_STATE_UNKNOWN for keys
 * that did not come from the simulator (scene keyframes, a CSV without a `state` column). */
typedef enum {
    BS_STATE_UNKNOWN = -1,
    BS_STATE_STATIONARY = 0,
    BS_STATE_SPINNING = 1,
    BS_STATE_SLIDING = 2,
    BS_STATE_ROLLING = 3,
    BS_STATE_POCKETED = 4
} bs_state;

/* "stationary", "spinning", "sliding", "rolling", "pocketed" or "unknown". */
BS_API const char *bs_state_name(bs_state s);

/* One keyframe: one row of the trajectory CSV (ball,t,x,y,z,qw,qx,qy,qz,state). Between two keys
 * of a ball the centre is interpolated linearly and the orientation by slerp; before the first
 * and after the last key the ball holds it. The layout is fixed (a numpy structured dtype of
 * int32 ball, int32 state, then nine float64 may map it). */
typedef struct {
    int32_t ball;   /* ball number 0..15 */
    int32_t state;  /* bs_state */
    double t;       /* s */
    double x, y, z; /* centre, m */
    double qw, qx, qy, qz; /* unit quaternion, ball frame -> world */
} bs_key;

typedef enum {
    BS_EVENT_BALL = 0,    /* ball–ball collision: a, b = ball numbers */
    BS_EVENT_CUSHION = 1, /* ball–cushion: a = ball, b = cushion segment */
    BS_EVENT_POINT = 2,   /* ball hits a jaw vertex: b = vertex index */
    BS_EVENT_POCKET = 3,  /* captured: b = pocket index */
    BS_EVENT_ROLL = 4,    /* sliding -> rolling */
    BS_EVENT_SPIN = 5,    /* rolling -> spinning in place */
    BS_EVENT_STOP = 6,    /* -> stationary */
    BS_EVENT_STRIKE = 7   /* the cue strikes ball a */
} bs_event_type;

/* "ball", "cushion", "point", "pocket", "roll", "spin", "stop", "strike" (as in the events CSV). */
BS_API const char *bs_event_name(bs_event_type t);

typedef struct {
    double t;      /* s */
    int32_t type;  /* bs_event_type */
    int32_t a, b;  /* see bs_event_type; -1 where unused */
} bs_event;

typedef struct bs_traj bs_traj;

/* Rows in CSV order: grouped by ball (ascending ball number), times increasing within a ball. */
BS_API size_t bs_traj_row_count(const bs_traj *t);
/* Copy min(cap, count) rows into rows; returns the number copied. */
BS_API size_t bs_traj_copy_rows(const bs_traj *t, bs_key *rows, size_t cap);

/* Balls of a trajectory (ascending number) and their keys. */
BS_API int bs_traj_ball_count(const bs_traj *t);
BS_API int bs_traj_ball_number(const bs_traj *t, int i);     /* -1 if i is out of range */
BS_API int bs_traj_key_count(const bs_traj *t, int number);  /* keys of ball `number`; 0 if absent */

/* Pose of ball `number` at time t (interpolated as the renderer does): centre p[3] (m) and
 * orientation q[4] (w, x, y, z). BS_ERR_INPUT if the trajectory has no such ball. */
BS_API bs_status bs_traj_pose(const bs_traj *t, int number, double time, double p[3], double q[4],
                              bs_error *err);

/* The event log of a simulated trajectory (empty for one read from a file). Valid as long as t. */
BS_API const bs_event *bs_traj_events(const bs_traj *t, size_t *n);

/* A trajectory from rows in any ball order (times strictly increasing per ball, unit
 * quaternions to 1e-3, renormalised); `name` stands for the source in messages
 * ("NAME: row R: ..."), NULL gives "<rows>". */
BS_API bs_status bs_traj_from_rows(const bs_key *rows, size_t n, const char *name, bs_traj **out,
                                   bs_error *err);

/* Check that every ball of t is in the scene (what bs_render and bs_measure_streaks check when
 * given t): BS_ERR_INPUT naming the trajectory's line of the first ball the scene lacks. */
BS_API bs_status bs_traj_check_scene(const bs_traj *t, const bs_scene *s, bs_error *err);

/* Read a trajectory CSV (first columns ball,t,x,y,z,qw,qx,qy,qz; an optional `state` column).
 * BS_ERR_INPUT with "FILE:LINE:COL: ..." on a bad file. */
BS_API bs_status bs_traj_read(const char *path, bs_traj **out, bs_error *err);

/* Write the keyframes (ball,t,x,y,z,qw,qx,qy,qz,state, 17 significant digits) and, when
 * events_path is not NULL, the events (t,type,a,b): both or neither, each atomically. */
BS_API bs_status bs_traj_write(const bs_traj *t, const char *path, const char *events_path, bs_error *err);

BS_API void bs_traj_free(bs_traj *t);

/* ---- simulation --------------------------------------------------------------------------- */

typedef enum { BS_INTEGRATOR_EVENT = 0, BS_INTEGRATOR_STEP = 1 } bs_integrator;

/* The cue shot (the scene's `shot:`; same ranges as the scene file, docs/scene-format.md). */
typedef struct {
    int present;          /* 0: no shot, the balls keep their initial state */
    int ball;             /* number of the struck ball */
    double t;             /* s, time of the strike */
    double speed;         /* m/s, >= 0, ball speed just after the strike */
    double aim_deg;       /* direction in the table plane, degrees from +x counter-clockwise */
    double side;          /* tip offset right of centre, fraction of R, (-1, 1) */
    double follow;        /* tip offset above centre (> 0 follow, < 0 draw), fraction of R, (-1, 1) */
    double elevation_deg; /* cue elevation above horizontal, degrees, [0, 90) */
} bs_shot;

typedef struct {
    bs_integrator integrator;  /* default event */
    double dt;                 /* s, step of the fixed-step integrator (default 1e-4, >= 1e-9) */
    double until;              /* s, simulate at most until then (default the scene's sim.until) */
    double keyframe_tolerance; /* m, > 0 (default the scene's sim.keyframe_tolerance) */
    bs_shot shot;              /* default the scene's shot */
    long max_events;           /* event cap; 0: automatic (100000 + 5000 per ball) */
} bs_sim_def;

BS_API bs_sim_def bs_sim_def_default(const bs_scene *s);

typedef struct {
    long events;         /* events processed (collisions, captures, transitions, the strike) */
    long ball_ball;      /* ball–ball collisions */
    long cushion;        /* cushion contacts (segments and jaw points) */
    long pocketed;       /* balls pocketed */
    long steps;          /* steps of the fixed-step integrator (0 for the event integrator) */
    double end_time;     /* s, where the simulation stopped */
    double time_to_rest; /* s, when the last ball came to rest; NaN if some ball still moves */
    int at_rest;         /* every ball at rest or pocketed at end_time */
    int cap;             /* what stopped the run early: BS_CAP_NONE, BS_CAP_EVENTS, BS_CAP_STEPS,
                            BS_CAP_KEYS */
} bs_sim_stats;

enum { BS_CAP_NONE = 0, BS_CAP_EVENTS = 1, BS_CAP_STEPS = 2, BS_CAP_KEYS = 3 };

/* Simulate the scene's balls from rest (`at:` positions) with the def's shot. On BS_OK *out is
 * the trajectory (keys and events; caller frees). On BS_ERR_LIMIT the event or step cap stopped
 * the run: *out still holds the trajectory up to stats->end_time and the message says so; the
 * keyframe cap of a run (10^6 keys, BS_CAP_KEYS) is BS_ERR_LIMIT too, but with *out NULL (the
 * records are incomplete). On any other status *out is NULL. stats may be NULL. */
BS_API bs_status bs_simulate(const bs_scene *s, const bs_sim_def *def, bs_traj **out, bs_sim_stats *stats,
                             bs_error *err);

/* ---- images ------------------------------------------------------------------------------- */

/* A linear float image: interleaved RGB and, optionally, per-ball coverage (the fraction of a
 * pixel's camera samples whose first hit is the ball), interleaved per pixel. Row 0 is the top;
 * pixel (i, j) is rgb[3 * (j * width + i)], its coverage of ball cov_ball[k] is
 * cov[(j * width + i) * ncov + k]. Images from bs_render or bs_image_read own their buffers
 * (free them with bs_image_free); a caller may also fill the struct with its own buffers to
 * pass an image in (then it does not call bs_image_free). */
typedef struct {
    int width, height;
    float *rgb;                    /* width * height * 3 */
    int ncov;                      /* coverage channels (0: none) */
    int cov_ball[BS_MAX_BALLS];    /* ball number of each channel */
    float *cov;                    /* width * height * ncov, or NULL */
    int nleft_out;                 /* a clean plate: the balls left out of it */
    int left_out[BS_MAX_BALLS];
} bs_image;

/* Read any image OpenImageIO reads: float files are linear, 8/16-bit files are decoded from sRGB;
 * EXR channels cov.N become coverage channels. BS_ERR_INPUT for a file that is not an image or a
 * cov channel whose name is not cov.N with N in 0..15. */
BS_API bs_status bs_image_read(const char *path, bs_image *img, bs_error *err);

/* Write img; the format follows the extension: .exr (linear float, with the cov.N channels),
 * .png/.jpg (sRGB 8-bit), .ppm. Atomic. BS_ERR_IO, with a message naming the folder, when the
 * folder of path does not exist or cannot take files (nothing is written); BS_ERR_INPUT for an
 * extension that is none of these. */
BS_API bs_status bs_image_write(const char *path, const bs_image *img, bs_error *err);

/* Write img to every path, all or none (each to a temporary file, then all renamed). */
BS_API bs_status bs_image_write_all(const char *const *paths, int n, const bs_image *img, bs_error *err);

BS_API void bs_image_free(bs_image *img);

/* ---- rendering ---------------------------------------------------------------------------- */

typedef enum {
    BS_SAMPLER_STRATIFIED = 0, /* jittered n x n pixel strata, time strata shuffled against them */
    BS_SAMPLER_SOBOL = 1,      /* Owen-scrambled Sobol over pixel position and time jointly */
    BS_SAMPLER_JOINT = 2       /* n x n strata whose time strata form a Latin square */
} bs_sampler;

typedef struct {
    int width, height;     /* px, 1..65536 (default the scene camera's) */
    int spp;               /* samples per pixel, 1..1048576 (default the scene's) */
    double open;           /* s, when the shutter opens (default the scene's) */
    double shutter;        /* s, >= 0, how long it stays open; 0 renders the instant `open` */
    uint64_t seed;         /* sampling seed (default 1) */
    int threads;           /* 0: all cores; the image does not depend on it */
    bs_sampler sampler;    /* default stratified */
    int coverage;          /* also compute the per-ball coverage channels */
    int clean_plate;       /* leave out every ball whose centre moves while the shutter is open */
    const bs_traj *traj;   /* pose the balls from this trajectory (NULL: the scene's keyframes);
                              a scene ball the trajectory lacks keeps its own keys */
    bs_progress_fn progress; /* optional, stage "render" */
    void *progress_user;
    double readout;        /* rolling shutter: s from the first row's opening to the last's, 0..1
                              (default the scene's camera.rolling_shutter; 0: global). The shutter
                              curve is always the scene's. */
} bs_render_def;

BS_API bs_render_def bs_render_def_default(const bs_scene *s);

/* Render the scene with motion blur into *img (caller frees with bs_image_free). BS_ERR_INPUT for
 * a def out of range or a trajectory ball the scene lacks; BS_ERR_LIMIT for an image that needs
 * more memory than the machine has; BS_ERR_NOMEM. */
BS_API bs_status bs_render(const bs_scene *s, const bs_render_def *def, bs_image *img, bs_error *err);

/* ---- the camera's 8-bit side: sensor and video ------------------------------------------ */

/* How a rendered image becomes files: through the scene camera's sensor (noise, tone curve,
 * quantisation; render/sensor.c) or the plain sRGB encoding. */
typedef struct {
    int sensor;            /* 1: develop the 8-bit outputs through camera.sensor (default: 1 if the
                              scene has one); 0: plain sRGB */
    int sensor_exr;        /* with the sensor: an .exr gets its noisy linear output (default 0) */
    int quality;           /* JPEG quality 1..100; 0: the sensor's, or 95 (default) */
} bs_develop_def;

BS_API bs_develop_def bs_develop_def_default(const bs_scene *s);

/* A video being written (.mp4: H.264 through OpenCV/FFmpeg; .gif: animated, OpenImageIO), to a
 * temporary file renamed onto the path by bs_video_close. */
typedef struct bs_video bs_video;

/* 1 if path names a video (.mp4 or .gif), else 0. */
BS_API int bs_is_video_path(const char *path);

/* Open a video of width x height frames played at fps (0 < fps <= 1000). BS_ERR_IO if the
 * encoder cannot be opened (nothing is left behind). */
BS_API bs_status bs_video_open(const char *path, double fps, int width, int height, bs_video **out,
                               bs_error *err);

/* Finish the video: commit != 0 renames it onto its path, 0 discards it. Frees v (NULL: BS_OK). */
BS_API bs_status bs_video_close(bs_video *v, int commit, bs_error *err);

/* Write img to every path that is not a video, all or none, as bs_image_write_all does but with
 * the 8-bit files (.png, .jpg, .ppm) developed as def says; the sensor's noise is keyed by
 * frame_time (the frame's opening time: frames differ, reruns do not). If video is not NULL the
 * developed frame is also appended to it. def NULL: bs_develop_def_default. */
BS_API bs_status bs_image_write_developed(const bs_scene *s, const bs_develop_def *def, double frame_time,
                                          const char *const *paths, int n, const bs_image *img, bs_video *video,
                                          bs_error *err);

/* ---- streak measurement ------------------------------------------------------------------- */

typedef struct {
    double open;           /* s (default the scene's) */
    double shutter;        /* s (default the scene's) */
    double tolerance;      /* px, > 0, largest error that passes (default 0.5) */
    int nsamples;          /* instants across the shutter for the prediction (default 1024) */
    const bs_traj *traj;   /* the trajectory the streaks are checked against (NULL: the scene's) */
    const bs_image *plate; /* clean plate (same size): balls without coverage are measured on
                              image - plate; NULL: none */
    int box_shutter;       /* predict with a box shutter whatever camera.shutter_curve says (default 0) */
    double readout;        /* rolling shutter readout, s, 0..1 (default the scene's) */
} bs_streak_def;

BS_API bs_streak_def bs_streak_def_default(const bs_scene *s);

/* BS_VERDICT_HIDDEN: the ball is below the slate (in a pocket) for the whole exposure, so it is
 * not measured; never a fail. */
typedef enum {
    BS_VERDICT_PASS = 0,
    BS_VERDICT_FAIL = 1,
    BS_VERDICT_INCONCLUSIVE = 2,
    BS_VERDICT_HIDDEN = 3
} bs_verdict;

/* "pass", "fail", "inconclusive", "hidden". */
BS_API const char *bs_verdict_name(bs_verdict v);

/* Flag bits of a result (docs/streak.md); bs_streak_flag_name gives the JSON's names. */
enum {
    BS_FLAG_OCCLUDED = 1u << 0,
    BS_FLAG_CURVED = 1u << 1,
    BS_FLAG_LEAVES_FRAME = 1u << 2,
    BS_FLAG_SATURATED = 1u << 3,
    BS_FLAG_NOT_FOUND = 1u << 4,
    BS_FLAG_SHORT = 1u << 8,
    BS_FLAG_AT_REST = 1u << 9,
    BS_FLAG_PARTLY_AT_REST = 1u << 16,
    BS_FLAG_CLIPPED = 1u << 17,
    BS_FLAG_FRAGMENTED = 1u << 18,
    BS_FLAG_MASS_MISMATCH = 1u << 19,
    BS_FLAG_AXIS_MISMATCH = 1u << 20,
    BS_FLAG_BELOW_SLATE = 1u << 21 /* (partly) below the slate for part of the exposure */
};

/* Name of one flag bit ("occluded", ...), or NULL. */
BS_API const char *bs_streak_flag_name(unsigned bit);

/* The JSON report's fields, by the same names. */
typedef struct {
    double start_px[2], end_px[2]; /* centre at the start and end of interval_s */
    double length_px;              /* centre path length */
    double area_px2;               /* time-averaged silhouette area (sum of coverage) */
    double centroid_px[2];
    double cov_px2[3];             /* xx, xy, yy */
    double bbox_px[4];             /* x0, y0, x1, y1 */
} bs_streak_geom;

typedef struct {
    int applicable;
    double start_px[2], end_px[2], length_px;
    double error_px;       /* max of |d start|, |d end|, |d length| */
    double uncertainty_px; /* 1 sigma (0: the method cannot tell) */
} bs_streak_method;

typedef struct {
    int ball;
    bs_streak_geom expected, measured;
    char method[16];       /* "profile", "moments", "crossings", "plate_profile", "position", "none" */
    char signal[16];       /* "coverage" or "plate" */
    double error_px;
    double uncertainty_px;
    bs_verdict verdict;
    char reason[160];
    unsigned flags;        /* BS_FLAG_* */
    double interval_s[2];  /* the part of the shutter start/end refer to */
    double axis[2];        /* measured axis, unit */
    /* the methods ("methods" in the JSON; `profile` is "plate_profile" when signal is "plate") */
    bs_streak_method crossings, moments, profile;
    double crossing_px[2][2]; /* the two 50%-of-plateau crossings (the overlay's ticks), when the
                                 crossings method applies */
    /* Pockets: the fraction of the time-averaged silhouette the slate does not hide (1 unless the
     * ball drops into or lies in a pocket; the JSON's "visible_fraction"). */
    double visible_fraction;
} bs_streak_ball;

/* The exposure's weight over the shutter (camera.shutter_curve; docs/camera.md). */
typedef enum { BS_SHUTTER_BOX = 0, BS_SHUTTER_TRAPEZOID = 1, BS_SHUTTER_POINTS = 2 } bs_shutter_curve;

/* The outcome of a whole report (the JSON's "status"; breakshot-streak's exit status). */
typedef enum {
    BS_STREAK_VERIFIED = 0,        /* "verified": no ball fails and some moving streak passes */
    BS_STREAK_FAILED = 1,          /* "fail": some ball fails */
    BS_STREAK_NOTHING_VERIFIED = 3 /* "nothing_verified": no fail, but no moving streak is conclusive */
} bs_streak_status;

typedef struct {
    int width, height;
    double shutter_open_s, shutter_s, tolerance_px;
    int failed;            /* 1 if some ball fails (status == BS_STREAK_FAILED), else 0 */
    bs_streak_status status;
    char summary[256];     /* the one-line summary the table, the JSON and the overlay end with */
    int nballs;
    bs_streak_ball balls[BS_MAX_BALLS];
    bs_shutter_curve shutter_curve; /* the camera model the prediction used (the JSON's "shutter_curve") */
    double readout_s;               /* its rolling shutter readout, s (the JSON's "readout_s") */
} bs_streak_report;

/* Measure every ball's streak in img (coverage channels, or image - plate) and verify it against
 * the trajectory. BS_ERR_INPUT for an image whose size is not the scene camera's, a coverage
 * channel of a ball the scene lacks, a plate of another size, a ball behind the camera. */
BS_API bs_status bs_measure_streaks(const bs_scene *s, const bs_image *img, const bs_streak_def *def,
                                    bs_streak_report *rep, bs_error *err);

/* The report as the JSON breakshot-streak writes (image and scene names may be NULL), the CSV
 * (a row per ball) and the terminal table, into buf (cap bytes, NUL-terminated, truncated if
 * short). They return the full length (without the NUL), as snprintf does, or 0 if memory ran
 * out. */
BS_API size_t bs_streak_report_json(const bs_streak_report *rep, const char *image_name, const char *scene_name,
                                    char *buf, size_t cap);
BS_API size_t bs_streak_report_csv(const bs_streak_report *rep, char *buf, size_t cap);
BS_API size_t bs_streak_report_table(const bs_streak_report *rep, char *buf, size_t cap);

/* Write any of the JSON, the CSV and the overlay picture (predicted and measured streaks on the
 * image, 2x size, .png); NULL paths are skipped; all or none are written. */
typedef struct {
    const char *json_path, *csv_path, *overlay_path;
    const char *image_name, *scene_name; /* for the JSON; NULL: "" */
} bs_streak_outputs;

BS_API bs_status bs_streak_write(const bs_scene *s, const bs_image *img, const bs_streak_def *def,
                                 const bs_streak_report *rep, const bs_streak_outputs *out, bs_error *err);

#ifdef __cplusplus
}
#endif

#endif
