/* step.c — the fixed-step integrator, for comparing speed against accuracy with the event one.
 *
 * Same force and collision models as the event integrator (the cloth's forces of motion.c, the
 * impulses of resolve.c and its resting contact on a cushion, the contact groups, contact policy
 * and chatter rules of world.c and roots.c), integrated by semi-implicit (symplectic) Euler with
 * a fixed step dt:
 *
 *   kick   at the start of a step every ball's velocity and spin take the forces of the whole step
 *          (kick() below: Leckie & Greenspan 2005 eqs. 3–10 as in motion.c). A slide that ends
 *          inside the step ends exactly: the ball takes the state the slide ends in, v − 2/7·u
 *          (v − 2/7·u is constant while the ball slides: L&G eq. 6), and rolls for the rest of the
 *          step; a roll or a spin about z that would stop inside the step stops.
 *   drift  then every centre moves in a straight line with its new velocity, r ← r + v·τ.
 *
 * Contacts are located inside the step on those straight lines, at their time of first touch —
 * never resolved at an overlap: for a pair the squared distance |C + B τ|² − D² is a quadratic in
 * τ, for a cushion segment the distance to its nose line is linear, for a pocket point or a
 * pocket's drop circle again a quadratic; each goes through sim_first_contact() (roots.c), so the contact
 * policy is the event finder's (touching within SIM_TOUCH and approaching ⇒ now; touching and
 * separating ⇒ none). The earliest contact of the step (ties ordered as the event loop orders
 * them: time, type, lower ball, higher) moves every ball to its time; a ball–ball contact then
 * gathers, as the event loop does, every pair touching and approaching at that instant among its
 * balls and their neighbours (simultaneous to within rounding: the finder's τ = 0 test, SIM_TOUCH
 * = 1 nm), and the group is solved jointly by the event integrator's own code
 * (sim_group_collide: world.c and resolve.c's sim_resolve_group; its chatter rules included).
 * Contacts that begin to approach because of the group (a Newton's cradle, a frozen rack) are the
 * next contacts found, at τ = 0, and make the next round at the same instant. Then the search goes
 * on from there to the end of the step.
 *
 * A contact in mid-step splits the step of the balls it changes. The impulses act on each ball's
 * state at the contact time (state_at(): the kick from its last state up to that time — not on
 * its drift velocity, which holds the friction of the whole step), and from the new state the
 * ball is kicked afresh for the rest of the step (account()). So the cloth acts on a struck ball
 * from the contact on and on the striking one with its slip of before until then, and the error
 * does not depend on where in its step a contact falls. Every stage (kick, impulse, kick) is
 * dissipative, so the kinetic energy never rises over a step. A contact found on the drift lines
 * that does not approach at its time by those states (a grazing touch: the two differ by the
 * cloth's forces over the rest of the step) is left out for the rest of that step (step_skip),
 * else it would be found again at once; the overlap it leaves is below μs·g·dt², and the next
 * step resolves it if the balls still approach.
 *
 * What is left is semi-implicit Euler's own error: positions lag the exact ones by a·τ·dt/2
 * (a the deceleration, τ the time it acted), so contacts are late by O(dt) and the solution
 * converges to the event-based one at first order in dt; the state transitions, the contact
 * times within a step and the splits each add only O(dt²). Measured: docs/physics.md.
 *
 * Cost: every step costs O(n²) (every pair's quadratic, after a cheap bound), plus a search of
 * the same size per contact; the step count over a world's life is capped (def.max_steps, 10^8 by
 * default) and so are the contacts (def.max_events), reported as SIM_STEP_CAP and SIM_EVENT_CAP,
 * so a tiny dt is never a hang.
 *
 * Keys: at every contact (at its time), at every change of state, and whenever the chord/rotation
 * bound of keys.c says the last key is too far behind (the same tolerance and 90° rule).
 */
#include <math.h>
#include <stdlib.h>

#include "internal.h"

typedef struct {
    vec3 r;      /* centre at the current time of the step (z = radius) */
    vec3 v, w;   /* the velocity (drift) and spin the ball moves with until the step ends */
    vec3 v0, w0; /* the state its last kick started from ... */
    double s0;   /* ... at this time, s after the start of the step */
    double sq;   /* its orientation is integrated up to this time, s after the start of the step */
    int out;     /* pocketed */
} step_ball;

typedef struct {
    double tau; /* s after the current time */
    int type;   /* BS_EVENT_BALL, BS_EVENT_CUSHION, BS_EVENT_POINT or BS_EVENT_POCKET */
    int a, b;   /* ball (the lower index for a pair); other ball, segment, vertex or pocket */
} step_event;

/* The order of the event loop (sim_next_less): time, type, a, b. */
static int step_less(const step_event *x, const step_event *y)
{
    if (x->tau != y->tau) return x->tau < y->tau;
    if (x->type != y->type) return x->type < y->type;
    if (x->a != y->a) return x->a < y->a;
    return x->b < y->b;
}

/* Contacts found along the drift lines that did not approach at their time (by at most the
 * cloth's forces over the rest of a step): left out for the rest of that step, else the finder
 * would report them again at once. At most STEP_SKIP_MAX per step. */
#define STEP_SKIP_MAX 64
typedef struct {
    step_event e[STEP_SKIP_MAX];
    int n;
} step_skip;

static int skipped(const step_skip *k, int type, int a, int b)
{
    for (int m = 0; m < k->n; m++)
        if (k->e[m].type == type && k->e[m].a == a && k->e[m].b == b) return 1;
    return 0;
}

static int active(const sim_body *b) { return b->state != BS_STATE_STATIONARY && b->state != BS_STATE_POCKETED; }

static double key_spacing(const sim_world *w, const sim_body *b)
{
    double la = b->state == BS_STATE_SLIDING ? w->ph.mu_slide * w->ph.g
                : b->state == BS_STATE_ROLLING ? w->ph.mu_roll * w->ph.g
                                          : 0.0;
    return sim_key_spacing(w->tolerance, la, v3_len(b->w));
}

/* Semi-implicit Euler's velocity update: the velocity and spin of ball i after L seconds of the
 * cloth's forces, from (v, om) (the models of motion.c, Leckie & Greenspan 2005):
 *   - sliding (slip u = v + w × (−R ẑ), |u| > SIM_EPS_SLIP): a = −μs g û and
 *     dw_xy/dt = (5 μs g / 2R)(ẑ × û) (L&G eqs. 3–5), so |u| falls at 7/2·μs g. If it would reach
 *     0 within L, the slide ends after 2|u|/(7 μs g) (eq. 6) in the state it always ends in,
 *     v − 2/7·u with the rolling spin (v − 2/7·u does not change during a slide), and the ball
 *     rolls for the rest of L;
 *   - rolling: |v| falls at μr g (eq. 8), stopping at 0; w_xy = (ẑ × v)/R (eq. 9);
 *   - |w_z| falls at spin_decel in every state, stopping at 0 (eq. 10).
 * L = 0 changes nothing (but snaps a rolling ball onto the rolling constraint, as motion.c does). */
static void kick(const sim_world *w, int i, vec3 *vp, vec3 *wp, double L)
{
    const scene_physics *ph = &w->ph;
    const double R = w->param[i].radius;
    vec3 v = *vp, om = *wp;
    double Lr = L; /* time left to roll */
    int rolls = 1;
    double ux = v.x - R * om.y, uy = v.y + R * om.x, lu = sim_hypot(ux, uy);
    if (lu > SIM_EPS_SLIP) {
        double f = ph->mu_slide * ph->g;
        if (lu > 3.5 * f * L) {
            double ex = ux / lu, ey = uy / lu, k = 2.5 * f * L / R;
            v.x -= f * L * ex;
            v.y -= f * L * ey;
            om.x -= k * ey;
            om.y += k * ex;
            rolls = 0;
        } else {
            v.x -= 2.0 / 7.0 * ux;
            v.y -= 2.0 / 7.0 * uy;
            Lr = L - lu / (3.5 * f);
            if (!(Lr > 0.0)) Lr = 0.0;
        }
    }
    if (rolls) {
        double lv = sim_hypot(v.x, v.y), f = ph->mu_roll * ph->g;
        if (lv <= SIM_EPS_SPEED || lv <= f * Lr) {
            v.x = v.y = 0.0;
        } else {
            double s = f * Lr / lv;
            v.x -= s * v.x;
            v.y -= s * v.y;
        }
        om.x = -v.y / R;
        om.y = v.x / R;
    }
    if (om.z != 0.0) {
        double m = fabs(om.z) - ph->spin_decel * L;
        om.z = m > 0.0 ? (om.z > 0.0 ? m : -m) : 0.0;
    }
    *vp = v;
    *wp = om;
}

/* The state of ball i at s into the step: the kick from its last state up to s (semi-implicit
 * Euler's velocity after a step that ends at s; the drift velocity is that of the whole step). */
static void state_at(const sim_world *w, const step_ball *b, int i, double s, vec3 *v, vec3 *om)
{
    *v = b->v0;
    *om = b->w0;
    kick(w, i, v, om, s - b->s0);
}

/* A contact at s (into a step of length h) left ball i at centre r with velocity v and spin om:
 * the ball's step is split there, and it is kicked afresh for the rest of the step. */
static void account(const sim_world *w, step_ball *b, int i, double s, double h, vec3 r, vec3 v, vec3 om)
{
    v.z = 0.0;
    b->v0 = v;
    b->w0 = om;
    b->s0 = s;
    kick(w, i, &v, &om, h - s);
    b->r = r;
    b->v = v;
    b->w = om;
}

static int moving(const step_ball *b) { return !b->out && (b->v.x != 0.0 || b->v.y != 0.0); }

/* Touching and approaching at s (the balls' states there), by the very test of the event finder
 * (sim_first_contact's τ = 0 branch on the coefficients of sim_predict_pair; sim_pair_contact_now
 * in the event loop). */
static int contact_now(const sim_world *w, const step_ball *sb, int i, int j, double s)
{
    if (sb[i].out || sb[j].out) return 0;
    double Ri = w->param[i].radius, Rj = w->param[j].radius;
    double D2 = (Ri + Rj) * (Ri + Rj) - (Ri - Rj) * (Ri - Rj);
    vec3 C = v3(sb[i].r.x - sb[j].r.x, sb[i].r.y - sb[j].r.y, 0.0);
    double c0 = (C.x * C.x + C.y * C.y) - D2;
    if (c0 > 2.0 * (Ri + Rj) * SIM_TOUCH) return 0;
    double D = sqrt(D2);
    if (!(c0 <= 2.0 * D * SIM_TOUCH)) return 0;
    vec3 vi, wi, vj, wj;
    state_at(w, &sb[i], i, s, &vi, &wi);
    state_at(w, &sb[j], j, s, &vj, &wj);
    vec3 B = v3(vi.x - vj.x, vi.y - vj.y, 0.0);
    double c1 = 2.0 * (B.x * C.x + B.y * C.y);
    return c1 < -(2.0 * D * SIM_V_APPROACH);
}

/* The first contact of pair (i, j), i < j, within T on the straight drift lines. */
static double pair_contact(const sim_world *w, const step_ball *sb, int i, int j, double T)
{
    const step_ball *bi = &sb[i], *bj = &sb[j];
    double Ri = w->param[i].radius, Rj = w->param[j].radius;
    vec3 C = v3(bi->r.x - bj->r.x, bi->r.y - bj->r.y, 0.0);
    vec3 B = v3(bi->v.x - bj->v.x, bi->v.y - bj->v.y, 0.0);
    /* bound: neither coordinate of the centres' difference can change by more than |B_x| + |B_y|
     * per second, and at contact both are within D <= Ri + Rj */
    double reach = Ri + Rj + (fabs(B.x) + fabs(B.y)) * T + 4.0 * SIM_TOUCH;
    if (fabs(C.x) > reach || fabs(C.y) > reach) return SIM_INF;
    double D2 = (Ri + Rj) * (Ri + Rj) - (Ri - Rj) * (Ri - Rj);
    double D = sqrt(D2);
    double c[3];
    c[0] = (C.x * C.x + C.y * C.y) - D2;
    c[1] = 2.0 * (B.x * C.x + B.y * C.y);
    c[2] = B.x * B.x + B.y * B.y;
    return sim_first_contact(c, 2, T, 2.0 * D * SIM_TOUCH, 2.0 * D * SIM_V_APPROACH);
}

/* How deep inside the nose rectangle a table feature can reach (m): a ball centre deeper than
 * this plus its contact distance touches no cushion, point or drop circle. depth(p) =
 * min(hl − |x|, hw − |y|); over a segment it is at most min(hl − min|x|, hw − min|y|). */
static double feature_depth(const table_geometry *g)
{
    double m = 0.0;
    for (int s = 0; s < g->nsegments; s++) {
        const table_segment *sg = &g->segments[s];
        double mx = sg->a.x * sg->b.x <= 0.0 ? 0.0 : fmin(fabs(sg->a.x), fabs(sg->b.x));
        double my = sg->a.y * sg->b.y <= 0.0 ? 0.0 : fmin(fabs(sg->a.y), fabs(sg->b.y));
        m = fmax(m, fmin(g->half_length - mx, g->half_width - my));
    }
    for (int k = 0; k < g->nvertices; k++) {
        vec3 p = g->vertices[k].p;
        m = fmax(m, fmin(g->half_length - fabs(p.x), g->half_width - fabs(p.y)));
    }
    return m;
}

static double pocket_depth_reach(const table_geometry *g)
{
    double m = 0.0;
    for (int k = 0; k < g->npockets; k++) {
        vec3 c = g->pockets[k].centre;
        m = fmax(m, fmin(g->half_length - fabs(c.x), g->half_width - fabs(c.y)) + g->pockets[k].radius);
    }
    return m;
}

/* The first cushion, point or capture of ball i within T (into *best if earlier). */
static void own_contact(const sim_world *w, const step_ball *b, int i, double T, double seg_reach, double pk_reach,
                        const step_skip *skip, step_event *best)
{
    const table_geometry *g = &w->table;
    const sim_param *pa = &w->param[i];
    vec3 r = b->r, v = b->v;
    double sweep = sim_hypot(v.x, v.y) * T;
    double depth = fmin(g->half_length - fabs(r.x), g->half_width - fabs(r.y)) - sweep;
    if (depth > seg_reach + pa->r_eff + 4.0 * SIM_TOUCH && depth > pk_reach + 4.0 * SIM_TOUCH) return;
    /* the tests of sim_predict_own (detect.c), on a straight line */
    for (int s = 0; s < g->nsegments; s++) {
        const table_segment *sg = &g->segments[s];
        double d0 = sg->n.x * (r.x - sg->a.x) + sg->n.y * (r.y - sg->a.y) - pa->r_eff;
        if (d0 < -pa->radius) continue;       /* behind the segment (the other side of a jaw) */
        if (d0 - SIM_TOUCH > sweep) continue; /* too far to reach it */
        double c[2] = {d0, sg->n.x * v.x + sg->n.y * v.y};
        double tau = sim_first_contact(c, 1, T, SIM_TOUCH, SIM_V_APPROACH);
        if (!isfinite(tau) || (skip->n && skipped(skip, BS_EVENT_CUSHION, i, s))) continue;
        double along = sg->t.x * (r.x + v.x * tau - sg->a.x) + sg->t.y * (r.y + v.y * tau - sg->a.y);
        if (along < 0.0 || along > sg->len) continue;
        step_event e = {tau, BS_EVENT_CUSHION, i, s};
        if (step_less(&e, best)) *best = e;
    }
    double vv = v.x * v.x + v.y * v.y;
    for (int k = 0; k < g->nvertices; k++) {
        vec3 C = v3(r.x - g->vertices[k].p.x, r.y - g->vertices[k].p.y, 0.0);
        if (sim_hypot(C.x, C.y) - pa->r_eff - SIM_TOUCH > sweep) continue;
        double c[3] = {(C.x * C.x + C.y * C.y) - pa->r_eff * pa->r_eff, 2.0 * (v.x * C.x + v.y * C.y), vv};
        double tau = sim_first_contact(c, 2, T, 2.0 * pa->r_eff * SIM_TOUCH, 2.0 * pa->r_eff * SIM_V_APPROACH);
        if (!isfinite(tau) || (skip->n && skipped(skip, BS_EVENT_POINT, i, k))) continue;
        step_event e = {tau, BS_EVENT_POINT, i, k};
        if (step_less(&e, best)) *best = e;
    }
    for (int k = 0; k < g->npockets; k++) {
        const table_pocket *p = &g->pockets[k];
        vec3 C = v3(r.x - p->centre.x, r.y - p->centre.y, 0.0);
        if (sim_hypot(C.x, C.y) - p->radius > sweep) continue;
        double c[3] = {(C.x * C.x + C.y * C.y) - p->radius * p->radius, 2.0 * (v.x * C.x + v.y * C.y), vv};
        double tau = sim_first_contact(c, 2, T, 0.0, 0.0);
        if (!isfinite(tau)) continue;
        step_event e = {tau, BS_EVENT_POCKET, i, k};
        if (step_less(&e, best)) *best = e;
    }
}

/* Bring ball i's orientation up to s (it turned with its drift spin since sb->sq). */
static void turn(step_ball *b, quat *q, double s)
{
    if (!(s > b->sq)) return;
    *q = q_normalize(q_mul(q_from_rotvec(v3_scale(b->w, s - b->sq)), *q));
    b->sq = s;
}

/* A key for ball i at time t after a contact changed it (record_keys only). */
static void contact_key(sim_world *w, step_ball *sb, int i, double t, quat *q)
{
    if (!q) return;
    if (sb[i].out) {
        w->track[i].q = q[i];
        sim_track_key(w, i, t, sb[i].r);
        return;
    }
    sim_set_body(w, i, t, sb[i].r, sb[i].v, sb[i].w);
    w->track[i].q = q[i];
    sim_track_key(w, i, t, sb[i].r);
}

/* A ball–ball contact of pair (a, b) at s into the step (time t): its group, solved jointly on
 * the balls' states at s. Returns 0 if no contact of the group approaches at s (then nothing was
 * changed or logged). */
static int step_balls(sim_world *w, step_ball *sb, int a, int b, double t, double s, double h, quat *q)
{
    const int n = w->n;
    int gb[SIM_GROUP_MAX + 1], ng = 0, nc = 0;
    sim_contact c[SIM_GROUP_MAX];
    sim_group_add_ball(w, gb, &ng, a);
    sim_group_add_ball(w, gb, &ng, b);
    c[nc++] = (sim_contact){.i = a, .j = b};
    for (int p = 0; p < ng && nc < SIM_GROUP_MAX; p++) {
        int x = gb[p];
        for (int k = 0; k < n && nc < SIM_GROUP_MAX; k++) {
            if (k == x) continue;
            int lo = x < k ? x : k, hi = x < k ? k : x, have = 0;
            if (w->slot[k] >= 0)
                for (int m = 0; m < nc && !have; m++) have = c[m].i == lo && c[m].j == hi;
            if (have || !contact_now(w, sb, x, k, s)) continue;
            sim_group_add_ball(w, gb, &ng, k);
            c[nc++] = (sim_contact){.i = lo, .j = hi};
        }
    }
    sim_group_order(w, gb, ng, c, nc);
    vec3 r[SIM_GROUP_MAX + 1], v[SIM_GROUP_MAX + 1], om[SIM_GROUP_MAX + 1];
    for (int p = 0; p < ng; p++) {
        r[p] = sb[gb[p]].r;
        state_at(w, &sb[gb[p]], gb[p], s, &v[p], &om[p]);
    }
    /* the found pair approaches along its drift lines; if at s no contact of the group approaches
     * by the resolver's own test (the velocities differ by the cloth's forces over the rest of the
     * step), there is nothing to resolve */
    int any = 0;
    for (int k = 0; k < nc && !any; k++) {
        int x = c[k].a, y = c[k].b;
        any = (v[x].x - v[y].x) * (r[x].x - r[y].x) + (v[x].y - v[y].y) * (r[x].y - r[y].y) < 0.0;
    }
    if (!any) {
        for (int p = 0; p < ng; p++) w->slot[gb[p]] = -1;
        return 0;
    }
    for (int p = 0; p < ng; p++)
        if (q) turn(&sb[gb[p]], &q[gb[p]], s);
    sim_group_collide(w, t, c, nc, r, v, om);
    for (int p = 0; p < ng; p++) {
        int x = gb[p];
        account(w, &sb[x], x, s, h, r[p], v[p], om[p]);
        contact_key(w, sb, x, t, q);
        w->slot[x] = -1;
    }
    return 1;
}

/* A cushion segment or pocket point (type) k of ball i at s into the step (time t), on the ball's
 * state at s. Returns 0 if the ball does not move into it at s (then nothing was changed). */
static int step_cushion(sim_world *w, step_ball *sb, int i, int type, int k, double t, double s, double h, quat *q)
{
    step_ball *b = &sb[i];
    vec3 r = b->r, v, om, n;
    state_at(w, b, i, s, &v, &om);
    double re = w->param[i].r_eff, gap;
    if (type == BS_EVENT_CUSHION) {
        const table_segment *sg = &w->table.segments[k];
        n = sg->n;
        gap = n.x * (r.x - sg->a.x) + n.y * (r.y - sg->a.y) - re;
    } else {
        vec3 p = w->table.vertices[k].p;
        n = v3(r.x - p.x, r.y - p.y, 0.0);
        double l = sim_hypot(n.x, n.y);
        n = v3(n.x / l, n.y / l, 0.0);
        gap = l - re;
    }
    /* the resolver's test (sim_resolve_cushion acts only on a ball moving into the cushion) */
    if (!(v.x * -n.x + v.y * -n.y > 0.0)) return 0;
    /* as the event loop: a body closer than SIM_SEPARATE is moved out to it */
    if (gap < SIM_SEPARATE) {
        r.x += n.x * (SIM_SEPARATE - gap);
        r.y += n.y * (SIM_SEPARATE - gap);
    }
    if (q) turn(b, &q[i], s);
    if (sim_cushion_contact(w, i, t, r, n, &v, &om)) w->stats.cushion_rests++;
    account(w, b, i, s, h, r, v, om);
    sim_log(w, t, type, i, k);
    w->stats.cushion_hits++;
    contact_key(w, sb, i, t, q);
    return 1;
}

static void step_pocket(sim_world *w, step_ball *sb, int i, int k, double t, double s, quat *q)
{
    step_ball *b = &sb[i];
    sim_body *bd = &w->body[i];
    if (q) turn(b, &q[i], s);
    b->out = 1;
    bd->state = BS_STATE_POCKETED;
    bd->pocket = k;
    bd->t0 = t;
    bd->r = b->r;
    bd->v = b->v;
    bd->w = b->w;
    bd->a = v3(0, 0, 0);
    bd->alpha = v3(0, 0, 0);
    bd->reach = 0.0;
    bd->t_end = SIM_INF;
    sim_log(w, t, BS_EVENT_POCKET, i, k);
    w->stats.pocketed++;
    contact_key(w, sb, i, t, q);
}

sim_status sim_step_advance(sim_world *w, double until, double dt)
{
    const int n = w->n;
    quat *q = NULL;
    step_ball *sb = calloc((size_t)(n > 0 ? n : 1), sizeof *sb);
    if (!sb) return SIM_NO_MEMORY;
    if (w->record_keys) {
        q = malloc((size_t)(n > 0 ? n : 1) * sizeof *q);
        if (!q) {
            free(sb);
            return SIM_NO_MEMORY;
        }
        for (int i = 0; i < n; i++) {
            sim_track_close(w, i, w->t, 1); /* bring the keys of the event integrator up to now */
            q[i] = w->track[i].q;
        }
    }
    const int pool = w->table.kind == SCENE_TABLE_POOL;
    const double seg_reach = pool ? feature_depth(&w->table) : 0.0;
    const double pk_reach = pool ? pocket_depth_reach(&w->table) : 0.0;
    double t = w->t;
    sim_status status = SIM_OK;
    while (t < until && !sim_at_rest(w) && status == SIM_OK && !w->failed) {
        if (w->stats.steps >= w->max_steps) { /* reported like the event cap, never a hang */
            status = SIM_STEP_CAP;
            break;
        }
        double h = until - t < dt ? until - t : dt;
        if (!(h > 0.0)) break;
        w->stats.steps++;
        /* kick */
        for (int i = 0; i < n; i++) {
            const sim_body *bd = &w->body[i];
            step_ball *b = &sb[i];
            b->out = bd->state == BS_STATE_POCKETED;
            b->s0 = b->sq = 0.0;
            if (b->out) continue;
            b->r = sim_body_pos(bd, w->t);
            b->v0 = sim_body_vel(bd, w->t);
            b->w0 = sim_body_spin(bd, w->t);
            b->v = b->v0;
            b->w = b->w0;
            if (active(bd)) kick(w, i, &b->v, &b->w, h);
        }
        /* contacts inside the step, earliest first, each at its time of first touch */
        double s = 0.0;
        step_skip skip;
        skip.n = 0;
        for (;;) {
            double T = h - s;
            step_event best = {SIM_INF, BS_EVENT_POCKET + 1, n, n};
            for (int i = 0; i < n; i++) {
                if (sb[i].out) continue;
                int mi = moving(&sb[i]);
                if (mi && pool) own_contact(w, &sb[i], i, T, seg_reach, pk_reach, &skip, &best);
                for (int j = i + 1; j < n; j++) {
                    if (sb[j].out || (!mi && !moving(&sb[j]))) continue;
                    double tau = pair_contact(w, sb, i, j, T);
                    if (!isfinite(tau) || (skip.n && skipped(&skip, BS_EVENT_BALL, i, j))) continue;
                    step_event e = {tau, BS_EVENT_BALL, i, j};
                    if (step_less(&e, &best)) best = e;
                }
            }
            if (!isfinite(best.tau)) break;
            if (w->stats.events >= w->max_events) { /* a collapse: stop here, reported */
                status = SIM_EVENT_CAP;
                h = s;
                break;
            }
            double tau = best.tau;
            for (int i = 0; i < n; i++) {
                if (sb[i].out) continue;
                sb[i].r.x += sb[i].v.x * tau;
                sb[i].r.y += sb[i].v.y * tau;
            }
            s += tau;
            if (s > h) s = h; /* (rounding) so that a contact's key never follows the step's end */
            double tc = w->t + s;
            int done = 1;
            if (best.type == BS_EVENT_BALL) done = step_balls(w, sb, best.a, best.b, tc, s, h, q);
            else if (best.type == BS_EVENT_POCKET) step_pocket(w, sb, best.a, best.b, tc, s, q);
            else done = step_cushion(w, sb, best.a, best.type, best.b, tc, s, h, q);
            if (done) {
                w->stats.events++;
            } else {
                if (skip.n == STEP_SKIP_MAX) break; /* the rest of this step drifts */
                skip.e[skip.n++] = best;
            }
        }
        /* drift to the end of the step */
        double T = h - s;
        t = w->t + h;
        for (int i = 0; i < n; i++) {
            step_ball *b = &sb[i];
            if (b->out) continue;
            b->r.x += b->v.x * T;
            b->r.y += b->v.y * T;
            if (q) turn(b, &q[i], h);
            sim_set_body(w, i, t, b->r, b->v, b->w);
        }
        w->t = t;
        if (w->record_keys) {
            for (int i = 0; i < n; i++) {
                sim_body *b = &w->body[i];
                sim_track *tr = &w->track[i];
                if (b->state == BS_STATE_POCKETED) {
                    sim_track_close(w, i, t, 0);
                    continue;
                }
                int changed = tr->n > 0 && tr->state[tr->n - 1] != b->state;
                if (changed || (active(b) && t - tr->t_last + dt > key_spacing(w, b))) {
                    tr->q = q[i];
                    sim_track_key(w, i, t, b->r);
                }
            }
        }
    }
    if (w->record_keys) {
        for (int i = 0; i < n; i++) {
            if (w->body[i].state == BS_STATE_POCKETED) continue;
            if (active(&w->body[i]) && w->track[i].t_last < w->t) {
                w->track[i].q = q[i];
                sim_track_key(w, i, w->t, w->body[i].r);
            }
        }
    }
    if (status == SIM_OK && until > w->t && isfinite(until)) w->t = until;
    free(q);
    free(sb);
    /* the event cache must describe the new states if the event integrator continues */
    for (int i = 0; i < n; i++) {
        sim_body *b = &w->body[i];
        if (b->state != BS_STATE_POCKETED) sim_set_body(w, i, w->t, b->r, b->v, b->w);
    }
    sim_cache_init(w);
    return status;
}
