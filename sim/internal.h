/* internal.h — the simulator's private data layout, shared by the files of sim/.
 *
 * Layout (hot and cold apart, after Box2D v3):
 *   - sim_body (hot): the motion segment of a ball, everything an event touches: its start time
 *     t0, centre r, velocity v, spin w at t0, the constant accelerations of the segment, its state
 *     and the time its closed form ends (the next transition). A ball's position at any t in
 *     [t0, t_end] is r + v·τ + ½·a·τ², τ = t − t0 (motion.c). Bodies are updated lazily: only the
 *     balls involved in an event are re-based to the event time.
 *   - sim_param (cold): radius, number, mass-derived constants.
 *   - the event cache: for every ball its own next event (transition, cushion, point, pocket), a
 *     list of its pairs' finite next contacts (sim_plist: a pair not listed has none cached) and
 *     its best event (the minimum of its own and its list). world.c keeps these consistent: after
 *     an event only the lists of the balls involved are recomputed; with many balls the cell
 *     lists (sim_grid) decide which pairs are predicted when (world.c, "the event cache").
 *   - the recorder (keys.c): per-ball keyframe arrays and the orientation at the last key.
 *
 * Invariant of the cache: for every ball i, own[i] is the earliest own event of i's current
 * segment, pair (i, j) is listed with the earliest contact of i and j within min(own[i].t,
 * own[j].t) if there is one (a later contact is found again when either ball's own event
 * re-predicts it; with the grid, every pair whose home cells are neighbours is listed if it has
 * one), and best[i] is the smallest of own[i] and i's list under the order (t, type, lower index,
 * higher index).
 */
#ifndef BREAKSHOT_SIM_INTERNAL_H
#define BREAKSHOT_SIM_INTERNAL_H

#include <math.h>
#include <stdint.h>

#include "sim.h"

#define SIM_INF ((double)INFINITY)

/* Below these a slip speed / speed / spin counts as zero (the state is snapped). */
#define SIM_EPS_SLIP 1e-9  /* m/s */
#define SIM_EPS_SPEED 1e-12 /* m/s */
#define SIM_EPS_SPIN 1e-9  /* rad/s */
/* Two surfaces closer than this count as touching (root policy, docs/physics.md). */
#define SIM_TOUCH 1e-9 /* m */
/* Touching bodies collide at once only if they approach faster than this; slower, they collide
 * once they overlap by SIM_TOUCH more. It keeps every impulse far above the rounding of the
 * velocities, so a resolved contact always separates (no Zeno loop of zero-time collisions). */
#define SIM_V_APPROACH 1e-9 /* m/s */
/* At a contact event, bodies closer than this (by rounding: positions come from separate closed
 * forms) are moved apart to this gap, so that rounding can never accumulate into an overlap. */
#define SIM_SEPARATE 1e-12 /* m */
/* Chatter: a pair that collides again within SIM_CHATTER_DT at a normal speed below
 * SIM_CHATTER_V is being pressed together by cloth friction (a sliding ball pushing another, or a
 * cluster). world.c then completes the slide of both balls at once (docs/physics.md). */
#define SIM_CHATTER_DT 1e-3 /* s */
#define SIM_CHATTER_V 1e-2  /* m/s */
#define SIM_CHATTER_MAX 8   /* chatter collisions of a pair in a row before both balls are stopped */
/* Ball–ball contacts at one instant solved jointly (resolve.c); a larger group leaves the rest to
 * the next round at the same instant (the event finder sees them again at τ = 0). */
#define SIM_GROUP_MAX 48
/* Contacts cached at most this much after the group's instant are tested for touching and
 * approaching now (simultaneous but for rounding; a pair 1 nm apart closing at 1 mm/s is 1 µs
 * away). */
#define SIM_GROUP_LOOKAHEAD 1e-6 /* s */
/* Cell lists from this many balls on (world.c); cells of SIM_GRID_CELL times the side of the
 * area per ball (measured: bench-sim's ball-count rows). */
#define SIM_GRID_MIN_BALLS 64
#define SIM_GRID_CELL 0.6

/* A contact of a group solved jointly: slots a, b index the group's arrays of positions,
 * velocities and spins; i, j are the balls (for their radii); lambda is the normal impulse found. */
typedef struct {
    int a, b;      /* slots */
    int i, j;      /* ball indices */
    double lambda; /* N·s, out */
} sim_contact;

typedef struct {
    double t0;     /* s, start of the segment */
    double t_end;  /* s, end of the closed form (next transition), INFINITY if none */
    vec3 r;        /* m, centre at t0 (z = radius) */
    vec3 v;        /* m/s, at t0 (z = 0) */
    vec3 w;        /* rad/s, at t0 */
    vec3 a;        /* m/s², constant acceleration of the centre */
    vec3 alpha;    /* rad/s², constant angular acceleration of w.x, w.y */
    double wz_decel; /* rad/s², deceleration of |w.z| (w.z stops at 0) */
    double reach;  /* m, an upper bound of |r(t) - r| over the segment (INFINITY if unbounded) */
    int state;     /* bs_state */
    int pocket;    /* pocket index while pocketed, else -1 */
} sim_body;

typedef struct {
    double radius; /* m */
    double r_eff;  /* m, distance of the centre from the nose line at cushion contact */
    double sin_th, cos_th; /* contact angle θ of the cushion nose above the centre (Han 2005) */
    int number;
} sim_param;

/* A cell crossing of the grid (world.c): sorts before every event at the same time. */
#define SIM_XING (-1)

typedef struct {
    double t;   /* s, absolute */
    int type;   /* bs_event_type (BS_EVENT_ROLL stands for any transition in the cache) */
    int a, b;   /* ball index; other ball index / segment / vertex / pocket, or -1 */
} sim_next;

/* The sparse pair cache: ball i's list holds (k, t) for every other ball k whose cached next
 * contact with i is finite (a pair not listed has none cached). */
typedef struct {
    double t;
    int k;
} sim_pent;

typedef struct {
    sim_pent *e;
    int n, cap;
} sim_plist;

/* A pair's last collision (chatter detection): time, chatter collisions in a row. */
typedef struct {
    double last;
    int j, chatter;
} sim_recent;

typedef struct {
    sim_recent *e;
    int n, cap;
} sim_rlist;

/* Cell lists (world.c): square cells of side L in a hash of 2^bits buckets; ball i's home cell
 * (cx[i], cy[i]) holds it until its centre leaves the cell widened by margin on every side
 * (at xev[i].t, a crossing: no event of the physics). */
typedef struct {
    int on;
    double L, margin;
    unsigned mask;          /* buckets - 1 */
    int *head;              /* buckets: first ball, or -1 */
    int *next, *prev;       /* n: the bucket's doubly linked list */
    int *bucket;            /* n: the ball's bucket, or -1 (pocketed: out of the grid) */
    long *cx, *cy;          /* n: home cell */
    sim_next *xev;          /* n: next crossing {t, SIM_XING, i, -1} */
    int *tree, P;           /* tournament tree over the n balls (the earlier of best[i], xev[i]): 2P nodes */
    double *tt;             /* 2P: the time of each node's winner */
} sim_grid;

/* The bodies' motion in arrays of their own (SoA), for the pair bound test over a whole row in
 * lanes (detect.c, sim_pair_keep): without the grid for at most SIM_LANES_MAX balls, and with the
 * grid for the cell lists' candidates of a changed ball (sim_pair_keep_cand). Row k is
 * ball k's segment as sim_body_pos and sim_body_vel read it (velocity and acceleration zero unless
 * it moves) and its own event's time; world.c sets the rows of the balls that changed at every
 * re-prediction (sim_lanes_set). Padded to a multiple of 4, and 4 rows more, with rows that are out. */
#define SIM_LANES_MAX 64
typedef struct {
    int on, avx2, n4, pad; /* pad: a row that is out (past n4) */
    double *rx, *ry, *vx, *vy, *ax, *ay; /* m, m/s, m/s² at t0 */
    double *t0, *len;                    /* s: segment start, t_end - t0 */
    double *la, *reach, *radius, *own_t; /* |a| (0 unless moving), m, m, s */
    double *mov, *out;                   /* 1 if moving / pocketed or padding, else 0 */
    double *mem;
} sim_lanes;

/* The table's segments, jaw points and pockets in arrays of their own for the own predictions'
 * first tests in lanes (detect.c, sim_predict_own), padded to a multiple of 4; set at creation. */
#define SIM_PAD4(n) (((n) + 3) & ~3)
#define SIM_TSEG SIM_PAD4(TABLE_MAX_SEGMENTS)
#define SIM_TVERT SIM_PAD4(TABLE_MAX_VERTICES)
#define SIM_TPOCK SIM_PAD4(TABLE_MAX_POCKETS)
typedef struct {
    double sax[SIM_TSEG], say[SIM_TSEG], snx[SIM_TSEG], sny[SIM_TSEG]; /* segments: start a, normal n */
    double px[SIM_TVERT], py[SIM_TVERT];                               /* jaw points */
    double cx[SIM_TPOCK], cy[SIM_TPOCK], rad[SIM_TPOCK];               /* pockets: drop circle */
    int avx2;                                  /* the AVX2 lanes (sim_lanes_avx2) */
} sim_table_lanes;

typedef struct {
    scene_key *keys;
    int *state;     /* n: the bs_state of the motion that starts at each key */
    long n, cap;
    quat q;         /* orientation at the last key */
    double t_last;  /* time of the last key */
} sim_track;

struct sim_world {
    int n;
    double t;               /* s, current time */
    scene_physics ph;
    table_geometry table;
    double tolerance;       /* m, keyframe tolerance */
    long max_events;
    long max_steps;
    int record_keys, record_events, check;
    double depth;           /* m, pocket depth below the bed */

    sim_body *body;         /* n, hot */
    sim_param *param;       /* n, cold */
    sim_next *own;          /* n */
    sim_next *best;         /* n */
    sim_plist *plist;       /* n, every ball's finite pair contacts (the sparse pair cache) */
    long *seq;              /* n, order of the balls' last changes (pair_value: who predicts) */
    double *tpred;          /* n, time of each ball's last change (re-prediction) */
    long seq_next;
    sim_rlist *recent;      /* n: ball i's pairs (i, j > i) that collided lately (chatter detection) */
    int *dirty;             /* n, scratch: rows whose best must be rescanned */
    int *dlist, ndirty;     /* n, the dirty rows */
    int *mark, mark_gen;    /* n, scratch: candidates seen in this sweep */
    int *cand;              /* n, scratch: candidate list */
    sim_pent *soon;         /* n, scratch: a group's contacts cached soon */
    sim_grid grid;          /* cell lists for many balls (grid.on = 0: every ball is a candidate) */
    sim_lanes lanes;        /* the bodies in arrays of their own (lanes.on: the grid, or n <= SIM_LANES_MAX) */
    sim_table_lanes tlanes; /* the table in arrays of their own */
    int *slot;              /* n, scratch: a ball's slot in the contact group being built, or -1 */

    sim_track *track;       /* n, with record_keys */
    bs_event *log;         /* with record_events */
    sim_event_state *log_state; /* with record_events: nlog states (parallel to log) */
    sim_ball_state *snap;   /* n, scratch: every ball's state just before the event being processed */
    long nlog, caplog;

    int *ext2int;           /* n: def index -> internal index (internal order: by number, then def index) */
    int *int2ext;           /* n */

    long nkeys;             /* keyframes recorded, all balls (capped at SIM_MAX_KEYS) */
    int failed;             /* 0, or SIM_KEY_CAP / SIM_NO_MEMORY: recording failed, the run stops */

    sim_stats stats;
};

/* motion.c (the centre's position and velocity inline: the event finder's hot path) */
void sim_body_set(const sim_world *w, int i, sim_body *b, double t, vec3 r, vec3 v, vec3 om);
static inline double sim_seg_tau(const sim_body *b, double t)
{
    double tau = t - b->t0;
    double T = b->t_end - b->t0;
    if (tau > T) tau = T;
    return tau > 0.0 ? tau : 0.0;
}
static inline vec3 sim_body_pos(const sim_body *b, double t)
{
    if (b->state == BS_STATE_STATIONARY || b->state == BS_STATE_SPINNING || b->state == BS_STATE_POCKETED) return b->r;
    double tau = sim_seg_tau(b, t);
    double h = 0.5 * tau * tau;
    return v3(b->r.x + b->v.x * tau + b->a.x * h, b->r.y + b->v.y * tau + b->a.y * h, b->r.z);
}
static inline vec3 sim_body_vel(const sim_body *b, double t)
{
    if (b->state != BS_STATE_SLIDING && b->state != BS_STATE_ROLLING) return v3(0, 0, 0);
    double tau = sim_seg_tau(b, t);
    return v3(b->v.x + b->a.x * tau, b->v.y + b->a.y * tau, 0.0);
}
vec3 sim_body_spin(const sim_body *b, double t);
/* Θ(t) − Θ(t0) = ∫ w dt from the segment start, rad */
vec3 sim_body_turn(const sim_body *b, double t);
double sim_body_energy(const sim_world *w, const sim_body *b, double t);
void sim_pocket_fall(const sim_world *w, const sim_body *b, double t, vec3 *p);
double sim_fall_time(const sim_world *w, const sim_body *b); /* s, capture to the pocket bottom */

/* detect.c */
double sim_predict_pair(const sim_world *w, int i, int j, double t, double t_max);
/* Ball i's side of its pair predictions at t, made once for a whole row (repredict,
 * sim_cache_init): sim_predict_pair_side(w, x, j, t, t_max) is sim_predict_pair(w, i, j, t, t_max)
 * to the bit, without recomputing i's motion for every j. */
typedef struct {
    int i;
    int pocketed, moving;
    vec3 r, v, a;        /* at t; a zero unless moving */
    double len_v, len_a; /* |v|, |a| */
} sim_pair_side;
void sim_pair_side_make(const sim_world *w, int i, double t, sim_pair_side *x);
double sim_predict_pair_side(const sim_world *w, const sim_pair_side *x, int j, double t, double t_max);
/* The pair bound test of sim_predict_pair_side (states, window, the distance bound) for ball
 * x->i against every ball k of the lanes at once: bit k is clear only where
 * sim_predict_pair_side(w, x, k, t, min(own[x->i].t, own[k].t)) returns INFINITY at its bound
 * test (the same operations in every lane, and a margin of 1e-9 on the distance bound, so that a
 * pair the exact test keeps is always kept). avx2: the AVX2 lanes (only where the CPU has them),
 * else the generic ones; the same bits either way. x->i's row and the rows of the others must be
 * current (sim_lanes_set). */
typedef struct {
    double T[SIM_LANES_MAX], D[SIM_LANES_MAX], dist2[SIM_LANES_MAX], lim2[SIM_LANES_MAX];
} sim_pair_row;
uint64_t sim_pair_keep(const sim_world *w, const sim_pair_side *x, double t, int avx2, sim_pair_row *row);
/* sim_predict_pair_side(w, x, j, t, min(own[x->i].t, own[j].t)) to the bit for a pair that
 * sim_pair_keep kept, from the lanes' values in row (the window T, the contact distance D, the
 * squared distance and its bound: the same operations as the scalar test, so the same bits),
 * without making the bound test again. */
double sim_predict_pair_kept(const sim_world *w, const sim_pair_side *x, int j, double t, const sim_pair_row *row);
/* sim_pair_keep over the balls cand[0..nc) alone (nc <= SIM_LANES_MAX; with the grid: the cell lists'
 * candidates), each lane reading its ball's row: bit c is ball cand[c]'s, row's entry c its
 * values; the same decisions as sim_pair_keep's. cand has room for nc rounded up to 4 (the
 * padding is set to lanes.pad, a row that is out). sim_predict_pair_kept_at(w, x, j, c, t, row) is
 * sim_predict_pair_kept for ball j from row's entry c. */
uint64_t sim_pair_keep_cand(const sim_world *w, const sim_pair_side *x, double t, int *cand, int nc, int avx2,
                            sim_pair_row *row);
double sim_predict_pair_kept_at(const sim_world *w, const sim_pair_side *x, int j, int c, double t,
                                const sim_pair_row *row);
void sim_lanes_set(sim_world *w, int i); /* row i from body[i], param[i], own[i] */
int sim_lanes_avx2(void);                /* 1 if this CPU runs the AVX2 lanes */
void sim_table_lanes_set(sim_world *w);  /* w->tlanes from w->table */
sim_next sim_predict_own(const sim_world *w, int i, double t);
/* 1 if balls i (not pocketed; centre ri and velocity vi at t) and j touch and approach at t by
 * the test that makes the event finder report a contact at τ = 0 (so a group gathers exactly what
 * the finder would report next). */
int sim_pair_contact_now(const sim_world *w, int i, vec3 ri, vec3 vi, int j, double t);

/* resolve.c */
/* Contacts c[0..nc) among the slots of r, v, om, solved jointly (Newton's restitution at every
 * approaching contact at once, then friction): v and om are updated and c[k].lambda set. Returns
 * the number of contacts that received an impulse. */
int sim_resolve_group(const sim_world *w, double e, const vec3 *r, vec3 *v, vec3 *om, sim_contact *c, int nc);
/* One pair (a group of one contact). */
void sim_resolve_balls(const sim_world *w, int i, int j, double e, vec3 ri, vec3 rj, vec3 *vi, vec3 *wi, vec3 *vj, vec3 *wj);
void sim_resolve_cushion(const sim_world *w, int i, vec3 n_in, vec3 *v, vec3 *om);
/* Mathavan 2010's cushion integrated in `steps` midpoint steps per phase (SIM_MATHAVAN_STEPS in
 * sim_resolve_cushion); returns 1 when Mathavan's law was used, 0 for Han's (the model, the
 * validity limit or the energy guard). */
#define SIM_MATHAVAN_STEPS 10
int sim_resolve_cushion_steps(const sim_world *w, int i, vec3 n_in, vec3 *v, vec3 *om, int steps);
/* A cushion contact of ball i at t (centre r): Han's impulse, or a resting contact when the cloth
 * presses the ball into the cushion and the rebound would return within SIM_CHATTER_DT (1). */
int sim_cushion_contact(const sim_world *w, int i, double t, vec3 r, vec3 n_in, vec3 *v, vec3 *om);
void sim_cue_strike(double radius, double speed, double aim, double side, double follow, double elevation,
                    vec3 *v, vec3 *om);
/* A cue strike (scene_cue) on a ball of mass m and radius R: *v (horizontal, squirt included) and
 * *om after the impulse; returns the speed of the ball's centre along the cue, J/m (m/s). */
double sim_cue_impulse(double m, double R, const scene_cue *cu, vec3 *v, vec3 *om);

/* keys.c */
int sim_track_init(sim_world *w);
void sim_track_free(sim_world *w);
/* Emit the keys of ball i's current segment up to time t; with force also a key at t. */
void sim_track_close(sim_world *w, int i, double t, int force);
/* A key at t with the body's state, replacing a key at the same time. */
void sim_track_key(sim_world *w, int i, double t, vec3 p);
/* The largest key spacing (s) that keeps the chord error of a path with acceleration |a| = accel
 * within tol (m) and every key-to-key turn at spin |w| <= spin below 81 degrees (keys.c). */
double sim_key_spacing(double tol, double accel, double spin);
void sim_log(sim_world *w, double t, int type, int a, int b);
/* Around the processing of one event at t (the event loop): sim_log_before keeps every ball's state
 * at t, sim_log_after gives the events logged since (from nlog0 on) their balls' states before
 * (kept) and after (the bodies now). */
void sim_log_before(sim_world *w, double t);
void sim_log_after(sim_world *w, double t, long nlog0);

/* step.c */
sim_status sim_step_advance(sim_world *w, double until, double dt);

/* world.c, shared with step.c */
void sim_set_body(sim_world *w, int i, double t, vec3 r, vec3 v, vec3 om);
/* Apply the cloth's sticking impulse -2m/7·u to a ball: its slip u becomes 0. */
void sim_complete_slide(const sim_world *w, int i, vec3 *v, vec3 *om);
void sim_check_now(sim_world *w, double t);
void sim_cache_init(sim_world *w); /* predict everything afresh at the current time */
/* Contact groups (world.c), shared by both integrators. sim_group_add_ball gives ball k a slot in
 * gb (w->slot[k]) unless it has one and returns it. sim_group_order puts a group into the fixed
 * order (balls by index, contacts by (i, j)), whatever the order of discovery, and sets w->slot
 * and every c[k].a, c[k].b; the caller clears w->slot of its balls when done. sim_group_collide
 * resolves the group at time t on the slot arrays r, v, om: bodies closer than SIM_SEPARATE are
 * moved apart to it, sim_resolve_group solves the contacts jointly, the chatter rules act on the
 * pairs that received an impulse, which are logged and counted (collisions; events beyond the
 * first and groups). Returns the number of contacts that received an impulse. */
int sim_group_add_ball(sim_world *w, int *gb, int *ng, int k);
void sim_group_order(sim_world *w, int *gb, int ng, sim_contact *c, int nc);
int sim_group_collide(sim_world *w, double t, sim_contact *c, int nc, vec3 *r, vec3 *v, vec3 *om);

/* |(x, y)| without hypot's overflow care (our lengths are metres and m/s): faster, same result
 * on every machine with IEEE sqrt. */
static inline double sim_hypot(double x, double y) { return sqrt(x * x + y * y); }

/* The order of events: time, then type, then ball index a, then b (pair events keep a < b). */
static inline int sim_next_less(const sim_next *x, const sim_next *y)
{
    if (x->t != y->t) return x->t < y->t;
    if (x->type != y->type) return x->type < y->type;
    if (x->a != y->a) return x->a < y->a;
    return x->b < y->b;
}

#endif
