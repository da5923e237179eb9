/* sim.h — Breakshot's pool physics: an event-based simulator (and a fixed-step one for comparison).
 *
 * Usage (Box2D style: a def with defaults, then only what differs):
 *
 *     sim_world_def def = sim_default_world_def();   // 9-ft table, docs/physics.md constants
 *     def.nballs = n; def.balls = balls;              // any number of balls, copied
 *     sim_world *w = sim_create(&def, err, sizeof err);
 *     sim_strike(w, 0, 11.0, 0.0, 0.0, 0.0, 0.0);     // cue ball: 11 m/s towards +x
 *     sim_run(w, 60.0);                              // events up to t = 60 s or until all rest
 *     traj t;
 *     sim_get_traj(w, &t, err, sizeof err);            // keys and events, in memory
 *     traj_write_files("traj.csv", NULL, &t, err, sizeof err);
 *     sim_destroy(w);
 *
 * Between events every ball moves by the closed form of its motion state (sliding, rolling,
 * spinning in place, stationary, pocketed); events (ball–ball and ball–cushion contacts, pocket
 * captures, state transitions) are roots of polynomials in time, found earliest first
 * (docs/physics.md). Units are SI: m, s, kg, rad; z is up, the bed is z = 0.
 *
 * Errors: functions that can fail on bad input return a status (0 = success) and write a message
 * to err; misuse (a NULL world, a ball index out of range) is a programmer error and asserts.
 * Nothing here prints or exits.
 */
#ifndef BREAKSHOT_SIM_H
#define BREAKSHOT_SIM_H

#include <stddef.h>
#include <stdint.h>

#include "scene.h"
#include "table.h"
#include "traj.h"
#include "vec.h"

/* The motion states (bs_state: BS_STATE_STATIONARY at rest, BS_STATE_SPINNING at rest but spinning
 * about the vertical, BS_STATE_SLIDING with the contact point slipping on the cloth,
 * BS_STATE_ROLLING without slipping, BS_STATE_POCKETED out of play) and the event types
 * (bs_event_type) are the public header's: one numbering from the simulator to the files and the
 * library (common/traj.h names them). The event types' order is the tie-break rule for events
 * at the same time (then ball indices). */

typedef enum {
    SIM_OK = 0,
    SIM_EVENT_CAP = 1,  /* the event cap was reached; the world stopped at sim_time() */
    SIM_BAD_INPUT = 2,  /* a bad argument (message in err where there is one) */
    SIM_STEP_CAP = 3,   /* the fixed-step integrator reached its step cap; stopped at sim_time() */
    SIM_NO_MEMORY = 4,  /* memory ran out (creating the world or storing its keys); a world that
                           exists stopped at sim_time() and its records are incomplete */
    SIM_KEY_CAP = 5     /* the run would record more than SIM_MAX_KEYS keyframes; stopped there */
} sim_status;

/* Caps of a whole run (a world's life), whatever its scene: they turn a runaway input into a
 * clean failure instead of unbounded memory and output. The largest scene in scenes/ writes 1442
 * keys and 150 events; its break at the finest keyframe tolerance (1e-7 m) 3.4e4 keys.
 *   keys:   SIM_MAX_KEYS keyframes, all balls together (72 bytes each in memory, at most 223
 *           bytes a row in the trajectory CSV);
 *   events: def.max_events (default 100000 + 5000 per ball), at most SIM_MAX_EVENTS;
 *   output: each file written from a trajectory (traj_write_files) at most SIM_MAX_OUTPUT_BYTES. */
#define SIM_MAX_KEYS 1000000L
#define SIM_MAX_EVENTS 1000000L
#define SIM_MAX_OUTPUT_BYTES TRAJ_MAX_OUTPUT_BYTES /* common/traj.h: the writers enforce it */

/* The fixed-step integrator refuses steps below this (s): common/scene.h, which the programs see. */
#define SIM_STEP_DT_MIN SCENE_MIN_DT

typedef enum { SIM_INTEGRATOR_EVENT = 0, SIM_INTEGRATOR_STEP = 1 } sim_integrator;

typedef struct {
    int number;    /* label in the output files (0 is the cue ball in scenes; any int here) */
    double radius; /* m */
    vec3 p;        /* centre, m; z is ignored: a ball rests on the bed at z = radius */
    vec3 v;        /* initial velocity, m/s (z ignored) */
    vec3 w;        /* initial angular velocity, rad/s */
    quat q;        /* initial orientation, ball frame -> world */
} sim_ball_def;


/* The states of an event's balls just before and just after it ([0] ball a, [1] ball b of a
 * ball–ball event; NaN where there is no such ball, and NaN throughout from the fixed-step
 * integrator, which does not record them), parallel to sim_events(). */
typedef struct {
    vec3 r, v, w; /* centre (m), velocity (m/s), angular velocity (rad/s) */
} sim_ball_state;
typedef struct {
    sim_ball_state before[2], after[2];
    int ia, ib; /* internal: the balls' indices in the world, or -1 */
} sim_event_state;

/* What sim_ball() reports at the current time. */
typedef struct {
    int number;
    double radius; /* m */
    vec3 p;        /* m */
    vec3 v;        /* m/s */
    vec3 w;        /* rad/s */
    bs_state state;
    int pocket;    /* pocket index if pocketed, else -1 */
} sim_ball_info;

typedef struct {
    scene_table table;          /* geometry (kind cloth: no cushions and no pockets) */
    scene_physics physics;      /* constants */
    int nballs;                 /* any number >= 0 */
    const sim_ball_def *balls;  /* nballs entries, copied by sim_create */
    double t0;                  /* s, start time */
    long max_events;            /* event cap; 0: automatic (100000 + 5000 per ball) */
    long max_steps;             /* step cap of the fixed-step integrator; 0: automatic (10^8) */
    int record_keys;            /* keep keyframes (needed for sim_get_traj) */
    int record_events;          /* keep the event log (the events of sim_get_traj) */
    double keyframe_tolerance;  /* m, max distance of the linearly interpolated path from the exact one */
    int check_invariants;       /* count invariant failures as events are processed (tests, bench) */
    /* cell lists for the pair predictions (world.c): 0 from SIM_GRID_MIN_BALLS balls on (the
     * default), 1 always, -1 never; the results are the same to the bit either way */
    int cell_lists;
} sim_world_def;

typedef struct sim_world sim_world;

/* Counters of a world, for benchmarks and tests. */
typedef struct {
    long events;              /* events processed (collisions, captures, transitions, strikes) */
    long collisions;          /* ball–ball */
    long groups;              /* instants where several ball–ball contacts were solved jointly */
    long cushion_hits;        /* segments and points */
    long pocketed;            /* captures */
    long chatter;             /* collisions resolved as chatter (slides completed at once) */
    long chatter_stops;       /* pairs stopped after SIM_CHATTER_MAX chatter collisions in a row */
    long cushion_rests;       /* cushion contacts resolved as resting (the cloth pressing the ball in) */
    long predictions;         /* pair predictions that reached the polynomial solver */
    long steps;               /* steps of the fixed-step integrator */
    long invariant_failures;  /* with check_invariants: NaN, overlap > 1 µm, a ball off the table */
    long energy_increases;    /* with check_invariants: collisions that raised the kinetic energy */
    double max_overlap;       /* m, with check_invariants */
} sim_stats;

/* Defaults: the 9-ft table and the physics constants of docs/physics.md (the same values as scene_defaults()). */
void sim_default_physics(scene_physics *p);
sim_world_def sim_default_world_def(void);

/* Check a def: finite values within the ranges of scene.h (SCENE_MAX_SPEED, SCENE_MIN_RADIUS..
 * SCENE_MAX_RADIUS, table sizes, physics constants, keyframe tolerance, |t0| <= SCENE_MAX_TIME,
 * max_events <= SIM_MAX_EVENTS), balls resting on the table (not in a cushion or a pocket) and not
 * overlapping. Returns 0, or SIM_BAD_INPUT with a message naming the ball (by number). */
int sim_check_def(const sim_world_def *def, char *err, size_t errlen);

/* Create a world from def (checked with sim_check_def). NULL with a message on bad input or if
 * memory runs out (a def that sim_check_def accepts fails only for want of memory). */
sim_world *sim_create(const sim_world_def *def, char *err, size_t errlen);
void sim_destroy(sim_world *w);

/* Strike ball index i at the current time with the cue: horizontal speed after the strike (m/s),
 * aim (rad, from +x counter-clockwise), tip offset side (right, fraction of R) and follow (up,
 * fraction of R), with side² + follow² < 1, and cue elevation (rad, [0, π/2)); speed at most
 * SCENE_MAX_SPEED. Returns 0, SIM_BAD_INPUT, or SIM_NO_MEMORY / SIM_KEY_CAP if recording failed. */
int sim_strike(sim_world *w, int i, double speed, double aim, double side, double follow, double elevation,
               char *err, size_t errlen);

/* Strike ball index i at the current time with a cue (scene_cue, docs/physics.md "Cue"): the ball's
 * velocity and spin from the cue–ball impulse, squirt from the cue's end mass. Bad input
 * (SIM_BAD_INPUT, with a message): a value outside its scene range, a tip offset beyond the miscue
 * limit, a ball speed above SCENE_MAX_SPEED, or an elevation whose bed rebound would lift the ball
 * more than SIM_CUE_MAX_HOP (there is no hop model). */
#define SIM_CUE_MAX_HOP 1e-3 /* m */
int sim_strike_cue(sim_world *w, int i, const scene_cue *cue, char *err, size_t errlen);

/* Give ball i velocity v and angular velocity w at the current time (tests, custom shots). */
void sim_set_motion(sim_world *w, int i, vec3 v, vec3 omega);

/* Advance by events to time until (or until every ball is at rest, which leaves the clock at
 * until as well). Returns SIM_OK, or SIM_EVENT_CAP / SIM_KEY_CAP if a cap stopped it early
 * (sim_time() says where), or SIM_NO_MEMORY. */
sim_status sim_run(sim_world *w, double until);

/* Advance with the fixed-step integrator (semi-implicit Euler, step dt s) over the same force
 * and collision models, contacts located at their time of first touch inside a step and solved
 * in groups as the event loop solves them (docs/physics.md). Returns SIM_OK, SIM_STEP_CAP if the
 * step cap (def.max_steps, counted over the world's life) or SIM_EVENT_CAP if the event cap
 * (def.max_events, on contacts) stopped it early (sim_time() says where), or SIM_BAD_INPUT for a
 * dt that is not finite or below SIM_STEP_DT_MIN. */
sim_status sim_run_step(sim_world *w, double until, double dt);

double sim_time(const sim_world *w);
int sim_ball_count(const sim_world *w);
sim_ball_info sim_ball(const sim_world *w, int i);
/* 1 if every ball is at rest or pocketed */
int sim_at_rest(const sim_world *w);
sim_stats sim_get_stats(const sim_world *w);
const table_geometry *sim_table(const sim_world *w);

/* The event log (record_events) and the keyframes of ball i (record_keys; closed at the current
 * time first). Pointers stay valid until the world advances or is destroyed. */
const bs_event *sim_events(const sim_world *w, long *n);
/* The n states of those events (see sim_event_state), or NULL when events are not recorded. */
const sim_event_state *sim_event_states(const sim_world *w, long *n);
const scene_key *sim_keys(sim_world *w, int i, long *n);
/* The bs_state of the motion that starts at each of ball i's keys (n as sim_keys gives). */
const int *sim_key_states(sim_world *w, int i);

/* The trajectory so far (keys closed at the current time first) into *out: every ball's keys and
 * states by ball number, and the event log. Ball numbers must be 0..15 and at most
 * SCENE_MAX_BALLS balls (SIM_BAD_INPUT otherwise); SIM_NO_MEMORY if memory ran out, now or while
 * the keys were recorded. The world may go on. */
sim_status sim_get_traj(sim_world *w, traj *out, char *err, size_t errlen);

/* FNV-1a hash of every ball's number, state, position, velocity and spin at the current time:
 * the bits of the result, for determinism tests. */
uint64_t sim_state_hash(const sim_world *w);

/* Name of an event type or a state as written in the CSV files ("ball", "rolling", ...). */

/* ---- building a world from a scene --------------------------------------------------------- */

/* Fill def (and balls[], room for s->nballs) from a loaded scene: table, physics, balls at their
 * first keyframe, keyframe tolerance. Checks the result like sim_check_def, naming the scene file
 * and the ball's line:col. Returns 0 or SIM_BAD_INPUT. */
int sim_def_from_scene(const scene *s, sim_world_def *def, sim_ball_def *balls, char *err, size_t errlen);

/* Simulate a loaded scene: create the world, run to the shot, strike, run to `until` with the
 * chosen integrator (dt for the step integrator). On success *out is the world (caller destroys)
  * and the status is SIM_OK, or a cap (SIM_EVENT_CAP, SIM_STEP_CAP, SIM_KEY_CAP) or SIM_NO_MEMORY
 * with a message in err; on bad input *out is NULL and the status SIM_BAD_INPUT; if memory runs
 * out before a world exists, *out is NULL and the status SIM_NO_MEMORY. */
sim_status sim_run_scene(const scene *s, sim_integrator integ, double dt, double until, double tolerance,
                         sim_world **out, char *err, size_t errlen);
/* The same with an event cap (0: automatic). */
sim_status sim_run_scene_capped(const scene *s, sim_integrator integ, double dt, double until, double tolerance,
                                long max_events, sim_world **out, char *err, size_t errlen);

/* ---- polynomial roots (exposed for tests) ----------------------------------------------------- */

/* Real roots of c[0] + c[1] x + ... + c[deg] x^deg (deg <= 4) in [lo, hi], ascending, a multiple
 * root once. Leading coefficients may vanish. Returns the count (<= 4). */
int sim_poly_roots(const double *c, int deg, double lo, double hi, double *roots);

/* The contact policy of the event finder, for f(x) = c[0] + ... + c[deg] x^deg on [0, hi], where
 * f <= 0 means contact: the earliest x at which contact begins with the bodies approaching
 * (f decreasing), or INFINITY. Touching now (f(0) <= tol) and approaching faster than tol_rate
 * (f'(0) < -tol_rate): contact now (0). Otherwise the first decreasing crossing of f = 0, except
 * where f is already <= 0 at the start of a decreasing stretch (overlapping by rounding): there the
 * contact is when f has fallen by tol more. So a touching pair that separates is never given an
 * event, and an event always changes something. */
double sim_first_contact(const double *c, int deg, double hi, double tol, double tol_rate);

#endif
