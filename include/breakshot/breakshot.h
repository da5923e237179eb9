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
 *   - A NULL where a function needs a pointer (a handle, an out-pointer, a path, an image) is
 *     BS_ERR_INPUT with a message naming the function and the argument, never a crash; `err`
 *     and a def may be NULL (the defaults). Functions that return no bs_status return a neutral
 *     value for a NULL handle: 0 counts, -1 for bs_traj_ball_number, NULL from bs_traj_events,
 *     an all-zero struct from bs_scene_get_info and the bs_*_def_default functions (a def that
 *     the function it is for refuses, except the develop def, whose zeros are valid), 0 from the
 *     report formatters. The _free functions and bs_video_close accept NULL.
 *     (tests/test_api_contract.c walks every function of this header so.)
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
    BS_ERR_UNSUPPORTED = 5, /* a request this build or function cannot do */
    BS_ERR_CANCELLED = 6   /* the caller stopped the work (bs_render_def.cancel) */
} bs_status;

/* "ok", "input", "nomem", "io", "limit", "unsupported", "cancelled" (or "unknown"). */
BS_API const char *bs_status_name(bs_status s);

#define BS_ERROR_MAX 1024

typedef struct {
    bs_status status;
    char message[BS_ERROR_MAX]; /* NUL-terminated; "" on success */
} bs_error;

/* The most balls a scene holds (numbers 0..15, 0 is the cue ball). */
#define BS_MAX_BALLS 16
/* The scene file's limits (docs/scene-format.md; defined in common/scene.h, these mirror them and
 * the library checks at build time that they agree): any time within +-BS_MAX_TIME s (a shutter,
 * sim.until in [0, BS_MAX_TIME]), any coordinate within +-BS_MAX_COORD m. */
#define BS_MAX_TIME 3600.0
#define BS_MAX_COORD 1000.0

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
 * The keys it sets: those bs_scene_key_get marks `base` (camera.* but camera.shutter_curve,
 * environment, table.* with the holes' radius and setback, physics.*, rack.*, shot.* with
 * shot.cue.*, sim.*), and balls.N.radius, balls.N.at, balls.N.at.K of a listed ball placed with `at:`; the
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
 * must be at most 50 m/s"): BS_ERR_INPUT for a bad value or a key whose name is no scene key (the
 * parser's "unknown key 'sped' in shot (known: ...)"), BS_ERR_UNSUPPORTED for another key or value
 * bs_scene_base_can_set refuses, BS_ERR_NOMEM. */
BS_API bs_status bs_scene_base_make(const bs_scene_base *b, int n, const char *const *keys, const char *const *values,
                                    bs_scene **out, bs_error *err);
BS_API void bs_scene_base_free(bs_scene_base *b);

/* ---- the scene keys --------------------------------------------------------------------------
 * Every key a scene may hold, from the library's one table of keys (common/scene_keys.c): the
 * parser, bs_scene_base_make, a study's keys, Python's keywords and the key table of
 * docs/scene-format.md all come from it. A key in a list's items is named with [] ("lights[].size",
 * "balls[].radius"; the base sets balls.N.radius); a mapping's keys under it ("camera.sensor.gain"). */
typedef struct {
    const char *path;     /* the dotted key: "camera.fov" */
    const char *value;    /* its form and range as the documentation gives it: "[0.1, 170] degrees" */
    const char *unit;     /* "m", "s", "degrees", ... or "" */
    const char *fallback; /* its default as documented, or "" */
    const char *doc;      /* one line on what it is */
    const char *flag;     /* a program's flag that overrides it ("--until"), or "" */
    int base;             /* 1: bs_scene_base_make sets it with a plain value (a study's vary and random
                           * without YAML, Python's SceneBase, the programs' --set KEY=VALUE) */
    int mapping;          /* 1: it holds a mapping (or a list of them) of the keys that follow it */
} bs_scene_key;

/* bs_scene_load with keys[i] set to values[i] (i < n), as bs_scene_base_make sets them (the
 * programs' --set KEY=VALUE): the same checks and messages, a bad value's message naming the
 * file and the key ("break.yaml: shot.speed: must be at most 50 m/s, got 60"); n = 0 is
 * bs_scene_load. */
BS_API bs_status bs_scene_load_set(const char *path, int n, const char *const *keys, const char *const *values,
                                   bs_scene **out, bs_error *err);

/* Key i (0 <= i < count) into *out: 1; 0 (out untouched) for another i or out NULL. The strings
 * are static. */
BS_API int bs_scene_key_get(int i, bs_scene_key *out);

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

/* Rates of ball `number` at time t, of the key segment holding t (the slope the renderer
 * interpolates along; from the left when from_left is non-zero, so that a shutter's close takes the
 * segment it ends, from the right otherwise): centre velocity v[3] (m/s) and angular velocity w[3]
 * (rad/s, world frame, the constant rate of the segment's slerp). Both 0 outside the keys.
 * BS_ERR_INPUT if the trajectory has no such ball or t is not finite. */
BS_API bs_status bs_traj_rates(const bs_traj *t, int number, double time, int from_left, double v[3], double w[3],
                               bs_error *err);

/* The event log of a simulated trajectory (empty for one read from a file). Valid as long as t. */
BS_API const bs_event *bs_traj_events(const bs_traj *t, size_t *n);

/* A trajectory from rows in any ball order (times strictly increasing per ball, |t| <= 3600 s,
 * |x|, |y|, |z| <= 1000 m as bs_traj_read takes them back, unit quaternions to 1e-3,
 * renormalised); `name` stands for the source in messages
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

/* ---- events with states, the final state (issue 20) ---------------------------------------------
 * Each event of a simulated trajectory with its balls' states just before and just after it:
 * [0] ball a, [1] ball b (a ball–ball event only); 9 numbers each, x, y, z (m), vx, vy, vz (m/s),
 * wx, wy, wz (rad/s); NaN where there is no such ball and throughout from the fixed-step
 * integrator (it records none). Parallel to bs_traj_events; NULL (n = 0) for a trajectory read from
 * a file. Valid as long as t. */
typedef struct {
    double before[2][9];
    double after[2][9];
} bs_event_state;

BS_API const bs_event_state *bs_traj_event_states(const bs_traj *t, size_t *n);
/* What an event met, by name (docs/physics.md, "Names of cushions and pockets"): "foot-rail",
 * "corner-1-jaw-2", "side-2-point-1", "corner-4"...; "" for other events. */
BS_API const char *bs_event_part_name(bs_event_type type, int b);
/* Write each ball's last key (ball,t,x,y,z,qw,qx,qy,qz,state: where the run left it), atomically. */
BS_API bs_status bs_traj_write_final(const bs_traj *t, const char *path, bs_error *err);

/* ---- simulation --------------------------------------------------------------------------- */

typedef enum { BS_INTEGRATOR_EVENT = 0, BS_INTEGRATOR_STEP = 1 } bs_integrator;

/* A strike by the cue as pooltool defines it (the scene's `shot.cue:`; docs/physics.md, "Cue";
 * ranges as in docs/scene-format.md). */
typedef struct {
    int present;          /* 0: the shot is the ball-speed shot of bs_shot's other fields */
    double speed;         /* m/s, V0: the cue's speed at impact, [0, 25] */
    double aim_deg;       /* the cue's direction, degrees from +x counter-clockwise */
    double elevation_deg; /* cue elevation above horizontal, degrees, [0, 90) */
    double a;             /* tip offset, ball radii, POSITIVE LEFT of centre (pooltool's a) */
    double b;             /* tip offset above centre, ball radii; sqrt(a^2 + b^2) <= 0.5 (miscue) */
    double mass;          /* kg, the cue's mass, [0.1, 2] */
    double end_mass;      /* kg, the shaft's end mass (squirt), (0, 0.1] */
    double tip_e;         /* restitution of the tip, [0, 1] */
} bs_cue;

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
    bs_cue cue;           /* cue.present: the strike is this cue's (speed..elevation_deg unused) */
} bs_shot;

typedef struct {
    bs_integrator integrator;  /* default event */
    double dt;                 /* s, step of the fixed-step integrator (default 1e-4, >= 1e-9) */
    double until;              /* s, [0, 3600], simulate at most until then (default the scene's sim.until) */
    double keyframe_tolerance; /* m, [1e-7, 0.01] (default the scene's sim.keyframe_tolerance) */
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
    int lossy;                     /* 1: decoded from a lossy file (JPEG; bs_image_read sets it), whose
                                      chroma is subsampled and quantised: measured through a plate, such
                                      an image (or plate) is not given the forward model (docs/streak.md) */
} bs_image;

/* Read any image OpenImageIO reads: float files are linear, 8/16-bit files are decoded from sRGB;
 * EXR channels cov.N become coverage channels. BS_ERR_INPUT for a file that is not an image, a
 * cov channel whose name is not cov.N with N in 0..15, or a NaN or infinite value in any channel
 * ("FILE: pixel (X, Y) of channel C is nan"; bs_measure_streaks refuses them in memory too). */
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

/* "stratified", "sobol", "joint" (the names --sampler and the settings take); NULL for a number that
 * is none, so that 0, 1, ... until NULL lists them. */
BS_API const char *bs_sampler_name(bs_sampler s);

typedef struct {
    int width, height;     /* px, 1..65536 (default the scene camera's) */
    int spp;               /* samples per pixel, 1..1048576 (default the scene's) */
    double open;           /* s, when the shutter opens, within +-3600 (default the scene's) */
    double shutter;        /* s, [0, 3600], how long it stays open; 0 renders the instant `open`
                              (the scene file's time limits, docs/scene-format.md) */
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
    const int *cancel;     /* optional: once *cancel is non-zero (set from any thread, or from the
                              progress callback) the render stops within a tile (16 x 16 px) and
                              returns BS_ERR_CANCELLED with no image; read atomically */
} bs_render_def;

BS_API bs_render_def bs_render_def_default(const bs_scene *s);

/* Render the scene with motion blur into *img (caller frees with bs_image_free). BS_ERR_INPUT for
 * a def out of range or a trajectory ball the scene lacks; BS_ERR_LIMIT for an image that needs
 * more memory than the machine has; BS_ERR_NOMEM; BS_ERR_CANCELLED when def->cancel stopped it. */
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

/* Open a video of width x height frames played at fps (0 < fps <= 1000). BS_ERR_IO if its file
 * cannot be created or written (a folder that takes no files, a full disk), BS_ERR_UNSUPPORTED
 * if this build has no encoder for it, BS_ERR_INPUT for a bad size or rate; nothing is left
 * behind. The encoders' own messages (FFmpeg, libx264, OpenCV) never reach stderr. */
BS_API bs_status bs_video_open(const char *path, double fps, int width, int height, bs_video **out,
                               bs_error *err);

/* Finish the video: commit != 0 renames it onto its path, 0 discards it. Frees v (NULL: BS_OK).
 * Before it replaces anything the finished file is checked: an MP4 is read back and must hold
 * every frame appended, a GIF is encoded in memory and written with checked writes; BS_ERR_IO
 * (the old file kept) if not. */
BS_API bs_status bs_video_close(bs_video *v, int commit, bs_error *err);

/* Write img to every path that is not a video, all or none, as bs_image_write_all does but with
 * the 8-bit files (.png, .jpg, .ppm) developed as def says; the sensor's noise is keyed by
 * frame_time (the frame's opening time: frames differ, reruns do not). If video is not NULL the
 * developed frame is also appended to it (BS_ERR_INPUT if img is not of the video's frame size).
 * def NULL: bs_develop_def_default. */
BS_API bs_status bs_image_write_developed(const bs_scene *s, const bs_develop_def *def, double frame_time,
                                          const char *const *paths, int n, const bs_image *img, bs_video *video,
                                          bs_error *err);

/* ---- streak measurement ------------------------------------------------------------------- */

typedef struct {
    double open;           /* s (default the scene's) */
    double shutter;        /* s (default the scene's) */
    double tolerance;      /* px, largest error that passes, [0.001, 100] (default 0.5) */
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
    char method[16];       /* "profile", "moments", "crossings", "plate_profile", "position", "shear" (a fail by
                              the rolling-shutter shear check), "none" */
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

/* "box", "trapezoid", "points" (the JSON's shutter_curve kind); NULL for a number that is none. */
BS_API const char *bs_shutter_curve_name(bs_shutter_curve c);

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

/* ---- the camera: one resolved pinhole camera ---------------------------------------------
 * The camera a render uses, resolved from the scene (camera.preset's framing applied, every
 * default filled in) and the render def: the one model the renderer's rays, the streak
 * analyser's prediction, breakshot-study's truth.json and Python's scene.camera share
 * (common/camera.h; docs/camera.md, "The camera model").
 *
 * Image coordinates are continuous pixels: x to the right, y down, the top-left corner of the
 * image at (0, 0) and the centre of pixel (i, j) at (i + 0.5, j + 0.5) (OpenCV puts that centre
 * at (i, j): subtract 0.5 from K's cx and cy for cv2.projectPoints).
 * Camera axes: x to the right of the image, y down the image, z forward along the optical axis
 * (OpenCV's convention), right-handed. A world point P has camera coordinates C = R P + t
 * (world to camera; R's rows are the camera's right, down and forward unit vectors in world
 * coordinates, t = -R eye), and its pixel is (K C) / C_z with
 *     K = [[f, 0, cx], [0, f, cy], [0, 0, 1]],  f = (height / 2) / tan(fov / 2),
 *     cx = width / 2, cy = height / 2 (square pixels, no skew, no distortion).
 * The exposure of image row j (0 at the top) is [row_time(j), row_time(j) + shutter): row r of H
 * counted from the first row read (r = j top to bottom, H - 1 - j bottom to top) opens at
 * shutter_open + r / H * readout (docs/camera.md, "Rolling shutter"). */

#define BS_SHUTTER_MAX_POINTS 32

typedef enum {
    BS_PRESET_NONE = 0,
    BS_PRESET_BROADCAST = 1,
    BS_PRESET_OVERHEAD = 2,
    BS_PRESET_PLAYER = 3,
    BS_PRESET_RACK = 4
} bs_camera_preset;

typedef enum { BS_READOUT_TOP_TO_BOTTOM = 0, BS_READOUT_BOTTOM_TO_TOP = 1 } bs_readout_direction;

/* "none", "broadcast", "overhead", "player", "rack" (camera.preset) and "top_to_bottom",
 * "bottom_to_top" (rolling_shutter.direction); NULL for a number that is none. */
BS_API const char *bs_camera_preset_name(bs_camera_preset p);
BS_API const char *bs_readout_direction_name(bs_readout_direction d);

typedef struct {
    bs_camera_preset preset;  /* the framing the scene asked for (its eye etc. are below) */
    double eye[3];            /* m, world */
    double look_at[3];        /* m, world */
    double up[3];             /* world, as given (not orthogonalised) */
    double fov;               /* vertical field of view, radians (the authority) */
    double fov_deg;           /* the same in degrees */
    int width, height;        /* px */
    double K[3][3];           /* intrinsics (above), px */
    double R[3][3];           /* world to camera rotation: rows right, down, forward */
    double t[3];              /* world to camera translation, m: C = R P + t */
    double shutter_open;      /* s, when the first-read row opens */
    double shutter;           /* s, how long each row stays open */
    double fps;               /* frames per second of --frames */
    double shutter_angle_deg; /* when the scene gave one (shutter = angle / 360 / fps), else 0 */
    bs_shutter_curve curve;   /* the exposure's weight over [0, shutter) (docs/camera.md) */
    double curve_open, curve_close;        /* s, a trapezoid's ramps */
    int curve_npoints;                     /* a points curve's knots */
    double curve_t[BS_SHUTTER_MAX_POINTS]; /* s since the row opened */
    double curve_w[BS_SHUTTER_MAX_POINTS];
    double readout;                         /* s, rolling shutter: first row's opening to the last's (0: global) */
    bs_readout_direction readout_direction;
} bs_camera;

/* The camera bs_render(s, def, ...) uses: the scene's, with def's width, height, open, shutter
 * and readout (def NULL: bs_render_def_default's). BS_ERR_INPUT for a def out of range. */
BS_API bs_status bs_camera_get(const bs_scene *s, const bs_render_def *def, bs_camera *out, bs_error *err);

/* Project world point `point` (m): pixel[2] (the convention above) and *depth, its camera z (m,
 * along the optical axis; depth may be NULL). Returns 1 when the point is in front of the eye
 * (depth > 0), else 0 with pixel NaN. Uses eye, look_at, up, fov, width and height of c (K, R and
 * t are derived from them by bs_camera_get and agree with this to rounding). */
BS_API int bs_camera_project(const bs_camera *c, const double point[3], double pixel[2], double *depth);

/* When image row `row` (0 at the top, 0..height-1) opens, s: shutter_open + r / H * readout
 * (the renderer's time for every sample of that row, plus the shutter curve's tau). NaN for a row
 * outside the image. */
BS_API double bs_camera_row_time(const bs_camera *c, int row);

/* Where ball `number`'s centre is seen at instant tau of the exposure (s, 0 = shutter open,
 * shutter = close): under a rolling shutter each row sees the ball at its own time, so the centre
 * is where the row through it was exposing at shutter_open + tau + that row's delay (the fixed
 * point of docs/camera.md; the streak analyser's start and end points are these). pixel[2],
 * *depth (camera z, m) and *world_t (the world time of that sighting, s) may each be NULL.
 * The ball is posed from traj (NULL: the scene's keyframes). BS_ERR_INPUT if the scene has no
 * such ball or it is not in front of the camera then. */
BS_API bs_status bs_camera_ball_pixel(const bs_camera *c, const bs_scene *s, const bs_traj *tr, int number,
                                      double tau, double pixel[2], double *depth, double *world_t, bs_error *err);

/* ---- render settings by name: the same names and checks from every front door -------------
 * What breakshot-render's flags set, by the flags' names with '_' for '-' (--shutter-angle is
 * "shutter_angle"), from text, checked once here: the program's flags, a study's `render:`
 * section and Python's keyword arguments all go through bs_settings_set, and bs_settings_apply
 * turns them into the render and develop defs of a frame of a scene (docs/api.md, "Settings").
 *   open S, shutter S (>= 0), shutter_angle DEG ((0, 360]; not with shutter), fps F ((0, 1000]),
 *   readout S ([0, 1]), spp N (1..1048576), size WxH (1..65536), threads N (0..1024), seed N
 *   (0..2147483647), sampler stratified|sobol|joint, frames N (1..1000000), clean_plate,
 *   coverage, sensor, sensor_exr (true|false), quality Q (1..100; 0: the sensor's or 95). */
enum {
    BS_SET_OPEN = 1u << 0, BS_SET_SHUTTER = 1u << 1, BS_SET_SHUTTER_ANGLE = 1u << 2, BS_SET_FPS = 1u << 3,
    BS_SET_READOUT = 1u << 4, BS_SET_SPP = 1u << 5, BS_SET_SIZE = 1u << 6, BS_SET_THREADS = 1u << 7,
    BS_SET_SEED = 1u << 8, BS_SET_SAMPLER = 1u << 9, BS_SET_FRAMES = 1u << 10, BS_SET_CLEAN_PLATE = 1u << 11,
    BS_SET_COVERAGE = 1u << 12, BS_SET_SENSOR = 1u << 13, BS_SET_SENSOR_EXR = 1u << 14, BS_SET_QUALITY = 1u << 15
};

typedef struct {
    unsigned given;            /* BS_SET_* bits of the settings set */
    double open, shutter, shutter_angle_deg, fps, readout;
    int width, height, spp, threads;
    uint64_t seed;
    bs_sampler sampler;
    long frames;
    int clean_plate, coverage, sensor, sensor_exr, quality;
} bs_settings;

/* Nothing set (every value the scene's or the defs' default). */
BS_API bs_settings bs_settings_none(void);

/* Set `name` from text. BS_ERR_INPUT with the message "expected ..., got 'VALUE'" (the caller
 * puts its own spelling of the name before it: "--shutter: ", "render.shutter: ") for a bad
 * value, "unknown setting 'NAME' (known: ...)" for a bad name. */
BS_API bs_status bs_settings_set(bs_settings *st, const char *name, const char *value, bs_error *err);

/* The names bs_settings_set takes, i = 0, 1, ...; NULL past the last. */
BS_API const char *bs_setting_name(int i);

/* The render def (and develop def, either may be NULL) of frame `frame` (0-based: the shutter
 * opens at open + frame / fps) of scene s under these settings: the scene's own values where a
 * setting is not given; shutter_angle (or the scene's camera.shutter_angle at another fps) gives
 * the exposure angle / (360 fps). BS_ERR_INPUT for shutter with shutter_angle, a frame outside
 * 0..frames-1, or open + shutter not finite. */
BS_API bs_status bs_settings_apply(const bs_scene *s, const bs_settings *st, long frame, bs_render_def *rd,
                                   bs_develop_def *dev, bs_error *err);

/* ---- datasets: ground truth a vision model can be trained on ------------------------------
 * One frame of a dataset (docs/dataset.md) is written from the render of a scene and, where the
 * verifier ran, its streak report: the developed image, an instance-id mask (16-bit grey PNG:
 * ball number + 1 where that ball's coverage is the pixel's largest and at least 1/2, else 0),
 * the per-ball coverage (.exr with cov.N channels, and .npy: float32 H x W x N, the channels'
 * order in the JSON's "coverage_balls"), the frame's JSON (the camera: K, R, t, size, shutter
 * timing and curve, readout, sensor; per ball: the 3-D position, velocity and angular velocity
 * at the shutter's open, middle and close, the centre's pixel at those instants through
 * bs_camera_ball_pixel, the expected streak's end points, the mask's bounding box, the visible
 * fraction, in a pocket or not, the verifier's verdict) and a COCO file of the frame alone
 * (image, annotations with bbox, area, iscrowd, uncompressed RLE segmentation, keypoints open,
 * middle, close; categories). The COCO files of many frames are merged by bs_dataset_coco_*.
 * breakshot-study's `dataset` output and Python's breakshot.dataset.write are both this. */
typedef struct {
    long id;                /* the frame's number (>= 0): COCO image id; annotation ids 100 id + ball + 1 */
    const char *root;       /* the dataset folder: the names below are relative to it ("/" inside) */
    const char *image;      /* the developed image (.png, .jpg), or NULL: none */
    const char *mask;       /* the instance-id mask (.png), or NULL */
    const char *coverage;   /* the coverage .exr, or NULL */
    const char *coverage_npy; /* the coverage .npy, or NULL */
    const char *json;       /* the frame's JSON, or NULL */
    const char *coco;       /* the frame's COCO JSON, or NULL */
    const char *scene_name; /* for the JSON (NULL: the scene's name) */
} bs_dataset_frame;

/* Write the files of frame f of scene s rendered as rd says (rd->traj poses the balls; NULL:
 * the scene's keyframes) into *img, which must hold the coverage of every scene ball (render
 * with rd->coverage set); dev develops the image (NULL: bs_develop_def_default), its noise keyed
 * by rd->open. rep: the streak report of img (NULL: measured here, as breakshot-streak does with
 * rd's open, shutter and readout; a frame the verifier cannot measure has null verdicts).
 * Every file is written to a temporary sibling and renamed: the image first, then the others
 * all or none. BS_ERR_INPUT for an image without coverage or of another size than rd's, BS_ERR_IO
 * for a file that cannot be written (its folder must exist). */
BS_API bs_status bs_dataset_write_frame(const bs_scene *s, const bs_render_def *rd, const bs_develop_def *dev,
                                        const bs_image *img, const bs_streak_report *rep, const bs_dataset_frame *f,
                                        bs_error *err);

/* A COCO annotations file gathered from the frames' COCO files: add them (each a file
 * bs_dataset_write_frame wrote, in the order they are to appear), then write the one file
 * (atomically) with every image and annotation in that order and the categories once. */
typedef struct bs_dataset_coco bs_dataset_coco;

BS_API bs_status bs_dataset_coco_new(bs_dataset_coco **out, bs_error *err);
/* BS_ERR_INPUT for a file that is not such a COCO file (one image; annotations of that image). */
BS_API bs_status bs_dataset_coco_add(bs_dataset_coco *c, const char *path, bs_error *err);
BS_API bs_status bs_dataset_coco_write(const bs_dataset_coco *c, const char *path, bs_error *err);
BS_API void bs_dataset_coco_free(bs_dataset_coco *c);

#ifdef __cplusplus
}
#endif

#endif
