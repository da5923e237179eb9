/* motion.c — the closed-form motion of a ball in each state (Leckie & Greenspan 2005, "An
 * event-based pool physics simulator", ACG 11, §2; the same equations as pooltool's docs).
 *
 * A ball of radius R, centre r, velocity v (horizontal) and spin w touches the cloth at −R·ẑ; the
 * velocity of that contact point is u = v + w × (−R ẑ) = (v_x − R w_y, v_y + R w_x, 0).
 *   - Sliding (|u| > 0): the cloth's friction μs·m·g opposes u, whose direction û stays constant
 *     (L&G eq. 3–5):  a = −μs g û,  dw_xy/dt = (5 μs g / 2R)·(ẑ × û)  (the torque R·μs·m·g·(ẑ × û) of the force
 *     at the contact point over I = 2/5 m R²), so du/dt = −(7/2) μs g û and the slip ends after
 *     τ_s = 2|u0| / (7 μs g) (L&G eq. 6; docs/physics.md: the rolling speed is then 5/7·v0 for a stun).
 *   - Rolling (u = 0): rolling resistance decelerates the centre at μr·g along −v̂ and the spin
 *     follows the rolling constraint w_xy = (ẑ × v)/R (L&G eq. 8–9); the ball stops after
 *     |v0| / (μr g), having rolled v0² / (2 μr g).
 *   - Spinning (v = 0, w_z ≠ 0), and in every moving state: |w_z| decreases at spin_decel rad/s²
 *     until it is zero (L&G eq. 10 with 5 μsp g / 2R written as one constant); w_z reaching zero does
 *     not change the centre's path, so it is folded into the closed form (a clamp), not an event,
 *     except for a spinning ball, whose stop is its state transition.
 *   - Pocketed: the ball falls from the capture point under gravity, z = R − ½ g τ², while it drifts
 *     in a straight line to the centre of the pocket, until z = −pocket_depth (a drawing aid only).
 * Invariant: a body's t_end is the exact end of its closed form, where world.c re-classifies it.
 * Small slips/speeds are snapped to zero (SIM_EPS_*) so that a state never lasts a few ulp.
 */
#include <math.h>

#include "internal.h"

static double sgn(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

void sim_body_set(const sim_world *w, int i, sim_body *b, double t, vec3 r, vec3 v, vec3 om)
{
    const scene_physics *ph = &w->ph;
    double R = w->param[i].radius;
    r.z = R;
    v.z = 0.0;
    b->t0 = t;
    b->r = r;
    b->pocket = -1;
    b->a = v3(0, 0, 0);
    b->alpha = v3(0, 0, 0);
    b->wz_decel = ph->spin_decel;
    vec3 u = v3(v.x - R * om.y, v.y + R * om.x, 0.0);
    double lu = sim_hypot(u.x, u.y), lv = sim_hypot(v.x, v.y);
    double T;
    if (lu > SIM_EPS_SLIP) {
        b->state = BS_STATE_SLIDING;
        vec3 uh = v3(u.x / lu, u.y / lu, 0.0);
        double f = ph->mu_slide * ph->g;
        b->a = v3_scale(uh, -f);
        b->alpha = v3(-uh.y * 2.5 * f / R, uh.x * 2.5 * f / R, 0.0);
        T = f > 0.0 ? 2.0 * lu / (7.0 * f) : SIM_INF;
        b->reach = lv * T + 0.5 * f * T * T;
    } else if (lv > SIM_EPS_SPEED) {
        b->state = BS_STATE_ROLLING;
        om.x = -v.y / R; /* the rolling constraint, snapped exactly */
        om.y = v.x / R;
        double f = ph->mu_roll * ph->g;
        b->a = v3(-v.x / lv * f, -v.y / lv * f, 0.0);
        b->alpha = v3(-b->a.y / R, b->a.x / R, 0.0);
        T = f > 0.0 ? lv / f : SIM_INF;
        b->reach = f > 0.0 ? 0.5 * lv * T : SIM_INF;
    } else {
        v = v3(0, 0, 0);
        om.x = om.y = 0.0;
        b->reach = 0.0;
        if (fabs(om.z) > SIM_EPS_SPIN) {
            b->state = BS_STATE_SPINNING;
            T = ph->spin_decel > 0.0 ? fabs(om.z) / ph->spin_decel : SIM_INF;
        } else {
            b->state = BS_STATE_STATIONARY;
            om.z = 0.0;
            T = SIM_INF;
        }
    }
    b->v = v;
    b->w = om;
    b->t_end = t + T;
}

static double seg_tau(const sim_body *b, double t) { return sim_seg_tau(b, t); }

static double spin_z(const sim_body *b, double tau)
{
    double wz = b->w.z;
    if (wz == 0.0) return 0.0;
    double m = fabs(wz) - b->wz_decel * tau;
    return m > 0.0 ? sgn(wz) * m : 0.0;
}

vec3 sim_body_spin(const sim_body *b, double t)
{
    if (b->state == BS_STATE_STATIONARY || b->state == BS_STATE_POCKETED) return v3(0, 0, 0);
    double tau = seg_tau(b, t);
    return v3(b->w.x + b->alpha.x * tau, b->w.y + b->alpha.y * tau, spin_z(b, tau));
}

vec3 sim_body_turn(const sim_body *b, double t)
{
    if (b->state == BS_STATE_STATIONARY || b->state == BS_STATE_POCKETED) return v3(0, 0, 0);
    double tau = seg_tau(b, t);
    double h = 0.5 * tau * tau;
    double tz = 0.0;
    if (b->w.z != 0.0) {
        double wz = fabs(b->w.z), d = b->wz_decel;
        double ts = d > 0.0 ? wz / d : SIM_INF;
        double s = tau < ts ? tau : ts;
        tz = sgn(b->w.z) * (wz * s - 0.5 * d * s * s);
    }
    return v3(b->w.x * tau + b->alpha.x * h, b->w.y * tau + b->alpha.y * h, tz);
}

double sim_body_energy(const sim_world *w, const sim_body *b, double t)
{
    double m = w->ph.mass, R = b->r.z;
    vec3 v = sim_body_vel(b, t), om = sim_body_spin(b, t);
    return 0.5 * m * v3_dot(v, v) + 0.5 * (0.4 * m * R * R) * v3_dot(om, om);
}

void sim_pocket_fall(const sim_world *w, const sim_body *b, double t, vec3 *p)
{
    double tau = t - b->t0;
    double T = sim_fall_time(w, b);
    if (tau < 0.0) tau = 0.0;
    if (tau > T) tau = T;
    const table_pocket *pk = &w->table.pockets[b->pocket];
    double s = T > 0.0 ? tau / T : 1.0;
    double z = b->r.z - 0.5 * w->ph.g * tau * tau;
    if (tau >= T) z = -w->depth;
    *p = v3(b->r.x + (pk->centre.x - b->r.x) * s, b->r.y + (pk->centre.y - b->r.y) * s, z);
}

double sim_fall_time(const sim_world *w, const sim_body *b)
{
    return w->ph.g > 0.0 ? sqrt(2.0 * (b->r.z + w->depth) / w->ph.g) : 0.0;
}
