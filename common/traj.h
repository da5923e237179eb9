/* traj.h — the trajectory file: every ball's keyframes, as the simulator writes them.
 *
 * CSV with a header row whose first columns are exactly `ball,t,x,y,z,qw,qx,qy,qz`; more columns
 * may follow (the simulator adds its motion state) and are ignored by readers. One row per
 * keyframe; rows of one ball have strictly increasing t; balls may be interleaved. Units: s, m;
 * (qw,qx,qy,qz) is the unit quaternion taking the ball's frame to the world. Between two keys a
 * reader interpolates the centre linearly and the orientation by slerp; before the first key and
 * after the last the ball holds that key. The simulator's files add a last column `state`, the
 * motion state that starts at the key (traj_state_name).
 */
#ifndef BREAKSHOT_TRAJ_H
#define BREAKSHOT_TRAJ_H

#include <stddef.h>
#include <stdio.h>

#include "breakshot/breakshot.h"
#include "scene.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The motion states of keys (the state of the motion that starts at the key; BS_STATE_UNKNOWN for
 * keys that did not come from the simulator) and the simulator's event types are the public
 * header's bs_state and bs_event_type, the one numbering of the simulator, the files, the library
 * and Python. Their names, written and read in the files and printed everywhere, are these
 * tables, X(constant, its number in breakshot.h, name): traj.c makes the name tables of them and
 * pins every number with a static assertion (a change to the public numbering fails to build). */
#define TRAJ_STATES(X)                      \
    X(BS_STATE_STATIONARY, 0, "stationary") \
    X(BS_STATE_SPINNING, 1, "spinning")     \
    X(BS_STATE_SLIDING, 2, "sliding")       \
    X(BS_STATE_ROLLING, 3, "rolling")       \
    X(BS_STATE_POCKETED, 4, "pocketed")
#define TRAJ_STATE_UNKNOWN_NAME "unknown" /* BS_STATE_UNKNOWN's (and any other number's) */
#define TRAJ_EVENT_TYPES(X)            \
    X(BS_EVENT_BALL, 0, "ball")        \
    X(BS_EVENT_CUSHION, 1, "cushion")  \
    X(BS_EVENT_POINT, 2, "point")      \
    X(BS_EVENT_POCKET, 3, "pocket")    \
    X(BS_EVENT_ROLL, 4, "roll")        \
    X(BS_EVENT_SPIN, 5, "spin")        \
    X(BS_EVENT_STOP, 6, "stop")        \
    X(BS_EVENT_STRIKE, 7, "strike")
#define TRAJ_COUNT_(c, n, name) +1
enum { TRAJ_NSTATES = 0 TRAJ_STATES(TRAJ_COUNT_), TRAJ_NEVENT_TYPES = 0 TRAJ_EVENT_TYPES(TRAJ_COUNT_) };

typedef struct {
    int number;
    int nkeys;
    scene_key *keys; /* owned */
    int *state;      /* owned: nkeys motion states, or NULL when they are unknown */
    int line;        /* the file's line of this ball's first row (0: not read from a file) */
} traj_ball;

/* The events of a simulation (the events file: t,type,a,b) are bs_event: t (s), type (bs_event_type,
 * named by traj_event_name), a (ball number), b (other ball number, segment, vertex or pocket
 * index, or -1). */

/* The states of an event's balls just before and just after it are bs_event_state: [0] ball a,
 * [1] ball b (a ball–ball event only; NaN otherwise, and NaN throughout where the integrator does
 * not record them: the fixed-step one), 9 numbers each: centre, velocity, angular velocity (SI). */

/* The one trajectory type: every ball's keyframes (balls in the order they were added: the
 * simulator's is by ball number) and, from a simulation, its events. */
typedef struct {
    int nballs;
    traj_ball balls[SCENE_MAX_BALLS];
    long nevents;
    bs_event *events; /* owned, or NULL */
    bs_event_state *event_states; /* owned: nevents states, or NULL (not from a simulation) */
} traj;

/* The names of TRAJ_STATES; "unknown" for anything else. */
const char *traj_state_name(int state);
/* The names of TRAJ_EVENT_TYPES; "?" otherwise. */
const char *traj_event_name(int type);
/* The name of what an event of this type met (docs/physics.md, "Names of cushions and pockets"):
 * a cushion segment ("foot-rail", "corner-4-jaw-1"...), a pocket point ("side-2-point-1"...) or a
 * pocket ("corner-1"...) of the pool table by its index b; "" for other events or indices. */
const char *traj_part_name(int type, int b);

/* Limits of a trajectory a reader accepts (the simulator never writes more: sim.h). */
#define TRAJ_MAX_KEYS 1000000L /* rows, all balls together */
#define TRAJ_MAX_LINE 4096     /* characters of one line */
/* The writers refuse a file beyond this many bytes (EFBIG): the output cap of a run. */
#define TRAJ_MAX_OUTPUT_BYTES (256L << 20)

/* Read a trajectory CSV (a `state` column after the nine is read when present). Returns 0, or
 * ST_INPUT with "FILE:LINE:COL: ..." in err, ST_IO if it cannot be opened, ST_NOMEM. The file is
 * opened without blocking and must be a regular file. Numbers follow common/number.h. */
int traj_read(const char *path, traj *t, char *err, size_t errlen);

/* The one range check of a key's time and centre (the CSV reader's and bs_traj_from_rows'):
 * |t| <= SCENE_MAX_TIME s and |x|, |y|, |z| <= SCENE_MAX_COORD m. Returns 0, or the column out of
 * range (1 t, 2 x, 3 y, 4 z; NaN is out of range) with "'x': 1e+300 must lie within -1000..1000 m"
 * in why. */
int traj_key_out_of_range(const double v[5], char *why, size_t whylen);
/* The same for a trajectory held in memory (len bytes); name stands for the file in messages. */
int traj_read_mem(const char *name, const char *data, size_t len, traj *t, char *err, size_t errlen);

/* The CSV rows of t on an open stream: the header and a row per key (full double precision);
 * the `state` column when some ball has states. 0, or -1 on a write error (errno says why; EFBIG
 * beyond TRAJ_MAX_OUTPUT_BYTES). */
int traj_write_csv(FILE *fp, const traj *t);
/* The events file on an open stream: t,type,a,b,name and each ball's state before and after
 * (docs/physics.md, "Events"). */
int traj_write_events_csv(FILE *fp, const traj *t);
/* The final state: each ball's last key (ball,t,x,y,z,qw,qx,qy,qz,state), to path atomically. */
int traj_write_final(const char *path, const traj *t, char *err, size_t errlen);

/* Write t to path and, when events_path is not NULL, its events: both or neither, each through
 * one temporary file (fileio_write_all). Returns 0 or a negative status with err. */
int traj_write_files(const char *path, const char *events_path, const traj *t, char *err, size_t errlen);
/* traj_write_files(path, NULL, t, ...). */
int traj_write(const char *path, const traj *t, char *err, size_t errlen);

/* Append a key (and its state, when the ball keeps states) to ball b; 0 or ST_NOMEM. cap is the
 * caller's record of the key array's capacity (0 for a new ball). */
int traj_ball_push(traj_ball *b, int *cap, scene_key k, int state);

/* Ball `number` of t, or NULL. */
const traj_ball *traj_find(const traj *t, int number);

/* A deep copy of src into dst; 0 or ST_NOMEM (dst then empty). */
int traj_copy(traj *dst, const traj *src);

void traj_free(traj *t);

/* The scene posed from the trajectory without copying: *out is a shallow copy of s whose balls
 * point at t's keys where t has them (so out lives no longer than s and t, and is not freed). A
 * trajectory ball the scene lacks is an error naming `path` (the trajectory's name) and its line. */
int traj_pose_scene(const scene *s, const traj *t, const char *path, scene *out, char *err, size_t errlen);

/* Give every ball of the scene the keyframes the trajectory has for it. A trajectory ball the
 * scene does not have is an error; a scene ball the trajectory lacks keeps its own keys. */
int traj_apply(scene *s, const traj *t, const char *path, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
