/* keys.c — keyframes: the exact motion, sampled so that a renderer's interpolation reproduces it.
 *
 * A reader interpolates centres linearly and orientations by slerp (traj.h). Keys are placed:
 *   - at every event of a ball (so velocity jumps fall exactly on keys), and at its first time;
 *   - between events, uniformly over the segment at the largest spacing h that keeps
 *       (1) the chord error of the centre within the tolerance: on a quadratic path with constant
 *           acceleration a the linear interpolant is off by |a|·h²/8 at most (at mid-chord), so
 *           h_pos = sqrt(8·tol / |a|);
 *       (2) every key-to-key rotation below 90° (slerp takes the short arc, so < 180° would be
 *           unambiguous; 90° is the brief): |w(t)| is convex on a segment (each component is
 *           linear, or linear then clamped at 0 for w_z), so max |w| is at an end, and a step of
 *           h_rot = 0.9·(π/2) / max|w| turns at most 81°;
 *   - a pocketed ball falls along z = R − ½ g τ² (chord error g·h²/8) to z = −pocket_depth;
 *   - a ball at rest gets no keys until something moves it.
 * Orientation is integrated here (the physics never needs it): from key to key it is turned by the
 * rotation vector ΔΘ = ∫ w dt over that step, q ← exp(ΔΘ/2) ⊗ q (world-frame angular velocity,
 * dq/dt = ½ w ⊗ q). This is exact when w keeps its direction (a ball rolling straight turns by
 * distance / R about a fixed axis) and second order in the step otherwise.
 */
#include <math.h>
#include <stdlib.h>

#include "internal.h"

/* Append a key; on the run's key cap or for want of memory record why in w->failed (the run
 * then stops at its next event) and keep the track as it was. */
static int push_key(sim_world *w, sim_track *tr, scene_key k, int state)
{
    if (w->failed) return -1;
    if (w->nkeys >= SIM_MAX_KEYS) {
        w->failed = SIM_KEY_CAP;
        return -1;
    }
    if (tr->n == tr->cap) {
        long cap = tr->cap ? 2 * tr->cap : 16;
        scene_key *nk = realloc(tr->keys, (size_t)cap * sizeof *nk);
        if (nk) tr->keys = nk;
        int *ns = nk ? realloc(tr->state, (size_t)cap * sizeof *ns) : NULL;
        if (ns) tr->state = ns;
        if (!nk || !ns) {
            w->failed = SIM_NO_MEMORY;
            return -1;
        }
        tr->cap = cap;
    }
    tr->state[tr->n] = state;
    w->nkeys++;
    tr->keys[tr->n++] = k;
    tr->t_last = k.t;
    tr->q = k.q;
    return 0;
}

double sim_key_spacing(double tol, double accel, double spin)
{
    double h_pos = accel > 0.0 ? sqrt(8.0 * tol / accel) : SIM_INF;    /* chord error |a| h^2 / 8 */
    double h_rot = spin > 0.0 ? 0.9 * (0.5 * PI) / spin : SIM_INF; /* 0.9 of 90 degrees per step */
    return h_pos < h_rot ? h_pos : h_rot;
}

int sim_track_init(sim_world *w)
{
    w->track = calloc((size_t)(w->n > 0 ? w->n : 1), sizeof *w->track);
    return w->track ? 0 : -1;
}

void sim_track_free(sim_world *w)
{
    if (!w->track) return;
    for (int i = 0; i < w->n; i++) {
        free(w->track[i].keys);
        free(w->track[i].state);
    }
    free(w->track);
    w->track = NULL;
}

void sim_track_key(sim_world *w, int i, double t, vec3 p)
{
    if (!w->record_keys) return;
    sim_track *tr = &w->track[i];
    const sim_body *b = &w->body[i];
    if (tr->n > 0 && tr->keys[tr->n - 1].t == t) {
        tr->keys[tr->n - 1].p = p;
        tr->state[tr->n - 1] = b->state;
        return;
    }
    push_key(w, tr, (scene_key){t, p, tr->q}, b->state);
}

void sim_track_close(sim_world *w, int i, double t1, int force)
{
    (void)force;
    if (!w->record_keys) return;
    sim_track *tr = &w->track[i];
    const sim_body *b = &w->body[i];
    double ts = tr->t_last;
    if (!(t1 > ts)) return;
    double tol = w->tolerance;
    if (b->state == BS_STATE_POCKETED) {
        double te = b->t0 + sim_fall_time(w, b);
        if (te > t1) te = t1;
        if (!(te > ts)) return;
        double h = w->ph.g > 0.0 ? sqrt(8.0 * tol / w->ph.g) : SIM_INF;
        double nf = ceil((te - ts) / h);
        if (!(nf <= (double)(SIM_MAX_KEYS - w->nkeys))) { /* the run's cap: do not even start */
            w->failed = SIM_KEY_CAP;
            return;
        }
        long n = nf < 1.0 ? 1 : (long)nf;
        for (long k = 1; k <= n; k++) {
            double tk = k == n ? te : ts + (te - ts) * (double)k / (double)n;
            vec3 p;
            sim_pocket_fall(w, b, tk, &p);
            if (push_key(w, tr, (scene_key){tk, p, tr->q}, BS_STATE_POCKETED) != 0) return;
        }
        return;
    }
    if (b->state == BS_STATE_STATIONARY) return;
    double te = t1 < b->t_end ? t1 : b->t_end;
    if (!(te > ts)) return;
    double w0 = v3_len(sim_body_spin(b, ts)), w1 = v3_len(sim_body_spin(b, te));
    double h = sim_key_spacing(tol, v3_len(b->a), w0 > w1 ? w0 : w1);
    double nf = ceil((te - ts) / h);
    if (!(nf <= (double)(SIM_MAX_KEYS - w->nkeys))) { /* the run's key cap (also NaN, inf) */
        w->failed = SIM_KEY_CAP;
        return;
    }
    long n = nf < 1.0 ? 1 : (long)nf;
    vec3 th_prev = sim_body_turn(b, ts);
    quat q = tr->q;
    for (long k = 1; k <= n; k++) {
        double tk = k == n ? te : ts + (te - ts) * (double)k / (double)n;
        vec3 th = sim_body_turn(b, tk);
        q = q_normalize(q_mul(q_from_rotvec(v3_sub(th, th_prev)), q));
        th_prev = th;
        if (push_key(w, tr, (scene_key){tk, sim_body_pos(b, tk), q}, b->state) != 0) return;
    }
}

void sim_log(sim_world *w, double t, int type, int a, int b)
{
    if (!w->record_events || w->failed) return;
    if (w->nlog == w->caplog) {
        long cap = w->caplog ? 2 * w->caplog : 256;
        bs_event *nl = realloc(w->log, (size_t)cap * sizeof *nl);
        if (!nl) { /* the log would be incomplete: the run stops, reported */
            w->failed = SIM_NO_MEMORY;
            return;
        }
        w->log = nl;
        sim_event_state *ns = realloc(w->log_state, (size_t)cap * sizeof *ns);
        if (!ns) {
            w->failed = SIM_NO_MEMORY;
            return;
        }
        w->log_state = ns;
        w->caplog = cap;
    }
    int na = a >= 0 ? w->param[a].number : -1;
    int nb = b;
    if (type == BS_EVENT_BALL && b >= 0) nb = w->param[b].number;
    const double nan = (double)NAN;
    sim_ball_state none = {v3(nan, nan, nan), v3(nan, nan, nan), v3(nan, nan, nan)};
    w->log_state[w->nlog] = (sim_event_state){{none, none}, {none, none}, a, type == BS_EVENT_BALL ? b : -1};
    w->log[w->nlog++] = (bs_event){t, type, na, nb};
}

static sim_ball_state body_state(const sim_world *w, int i, double t)
{
    const sim_body *b = &w->body[i];
    if (b->state == BS_STATE_POCKETED) return (sim_ball_state){b->r, b->v, b->w};
    return (sim_ball_state){sim_body_pos(b, t), sim_body_vel(b, t), sim_body_spin(b, t)};
}

void sim_log_before(sim_world *w, double t)
{
    if (!w->record_events || !w->snap) return;
    for (int i = 0; i < w->n; i++) w->snap[i] = body_state(w, i, t);
}

void sim_log_after(sim_world *w, double t, long nlog0)
{
    if (!w->record_events || !w->snap || w->failed) return;
    for (long m = nlog0; m < w->nlog; m++) {
        sim_event_state *s = &w->log_state[m];
        int ix[2] = {s->ia, s->ib};
        for (int p = 0; p < 2; p++) {
            if (ix[p] < 0) continue;
            s->before[p] = w->snap[ix[p]];
            s->after[p] = body_state(w, ix[p], t);
        }
    }
}
