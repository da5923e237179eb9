/* resolve.c — what a collision does: instantaneous impulses on rigid spheres (mass m, I = 2/5 m R²).
 *
 * Every model here is an impulse P on the ball at a contact point r_c (from its centre), so that
 *     Δv = P/m,  Δw = (r_c × P)/I,
 * with a normal part from a coefficient of restitution and a tangential part from Coulomb friction
 * that is capped at the impulse that stops the slip of the contact point ("stick"). Capping is
 * what keeps friction dissipative: the slip never reverses, so friction never adds energy.
 * The balls stay on the bed: any vertical part of an impulse is taken by the bed (dropped from Δv,
 * kept in the torque); jumps are not modelled.
 *
 * Ball–ball (equal masses): normal impulse Pn = m/2·(1 + e)·v_n (Newton's restitution law along the
 * line of centres; head-on stun: the struck ball leaves at (1 + e)/2·v, REFERENCE.md). Friction:
 * the contact points' relative slip u_t (from translation, cut angle and all three spin
 * components) meets a tangential mobility 1/m + R²/I per ball = 7/(2m), so the sticking impulse is
 * m·|u_t|/7 and the friction impulse is min(μ·Pn, m·|u_t|/7) against u_t. This is the throw model of
 * Alciatore, TP A.14 "The effects of cut angle, speed, and spin on object ball throw" (2006): it
 * gives cut-induced and spin-induced throw, zero throw head-on without spin.
 *
 * Ball–cushion: Han 2005, "Dynamics in carom and three cushion billiards", J. Mech. Sci. Tech.
 * 19(4), eqs. 11–21: the nose touches the ball above its centre at the angle θ with
 * sin θ = (h − R)/R (h the nose height), contact point r_c = R(cos θ n̂ + sin θ ẑ), n̂ the
 * horizontal direction into the cushion. Normal impulse along the contact normal
 * Pn = (1 + e_c)·m·c with c = v·n̂·cos θ the normal approach speed (eq. 17); tangential impulse: stick
 * (P_t = −u_t·2m/7, mobility A = 7/(2m) as Han's eq. 16) if that needs no more than μ_c·Pn,
 * otherwise sliding P_t = −μ_c·Pn·û_t (eq. 20). (pooltool's han_2005 compares the stick impulse
 * with Pn without μ; we keep Coulomb's law as in Han's derivation.) The point of a pocket jaw is a
 * cushion whose normal is the line from the point to the ball.
 *
 * Cue strike: the "instantaneous point" model (Leckie & Greenspan 2005 §4; pooltool's
 * instantaneous_point): a single impulse J along the cue direction d (aim φ, elevation θe) at the
 * point Q = R(a·ŝ + b·û − sqrt(1 − a² − b²)·d) of the surface (a = side, b = follow, ŝ the cue's
 * right, û its up), so v = J/m (the bed absorbs the downward part) and w = (Q × J)/I. The scene
 * gives the horizontal speed v after the strike, hence |J| = m v / cos θe. A follow offset of 2/5
 * gives natural roll (w = v/R).
 */
#include <math.h>

#include "internal.h"

void sim_resolve_balls(const sim_world *w, int i, int j, double e, vec3 ri, vec3 rj, vec3 *vi, vec3 *wi, vec3 *vj, vec3 *wj)
{
    const double m = w->ph.mass, mu = w->ph.mu_ball;
    const double Ri = w->param[i].radius, Rj = w->param[j].radius;
    vec3 d = v3(rj.x - ri.x, rj.y - ri.y, 0.0);
    double ld = sim_hypot(d.x, d.y);
    if (!(ld > 0.0)) return;
    vec3 n = v3(d.x / ld, d.y / ld, 0.0); /* from i to j */
    /* approach rate with the very operations of the event finder (detect.c), so that the two can
     * never disagree on whether the balls approach */
    double dot = (vi->x - vj->x) * (ri.x - rj.x) + (vi->y - vj->y) * (ri.y - rj.y);
    if (!(dot < 0.0)) return; /* not approaching: no impulse */
    double vn = -dot / ld;
    double Pn = 0.5 * m * (1.0 + e) * vn;
    /* slip of i's contact point relative to j's */
    vec3 ui = v3_add(*vi, v3_cross(*wi, v3_scale(n, Ri)));
    vec3 uj = v3_add(*vj, v3_cross(*wj, v3_scale(n, -Rj)));
    vec3 u = v3_sub(ui, uj);
    vec3 ut = v3_sub(u, v3_scale(n, v3_dot(u, n)));
    double lu = v3_len(ut);
    vec3 Pt = v3(0, 0, 0);
    if (lu > 0.0 && mu > 0.0) {
        double stick = m * lu / 7.0, slide = mu * Pn;
        Pt = v3_scale(ut, -(stick < slide ? stick : slide) / lu);
    }
    /* impulse on i: -Pn n + Pt; on j the opposite */
    vec3 Ji = v3_add(v3_scale(n, -Pn), Pt);
    vi->x += Ji.x / m;
    vi->y += Ji.y / m;
    vj->x -= Ji.x / m;
    vj->y -= Ji.y / m;
    double Ii = 0.4 * m * Ri * Ri, Ij = 0.4 * m * Rj * Rj;
    vec3 ti = v3_cross(v3_scale(n, Ri), Pt), tj = v3_cross(v3_scale(n, Rj), Pt);
    *wi = v3_add(*wi, v3_scale(ti, 1.0 / Ii));
    *wj = v3_add(*wj, v3_scale(tj, 1.0 / Ij));
}

void sim_resolve_cushion(const sim_world *w, int i, vec3 n_in, vec3 *v, vec3 *om)
{
    const sim_param *pa = &w->param[i];
    const double m = w->ph.mass, e = w->ph.e_cushion, mu = w->ph.mu_cushion;
    const double R = pa->radius, I = 0.4 * m * R * R;
    vec3 nc = v3(-n_in.x, -n_in.y, 0.0); /* horizontal, into the cushion */
    double c = pa->cos_th * (v->x * nc.x + v->y * nc.y);
    if (!(c > 0.0)) return;
    vec3 dir = v3(pa->cos_th * nc.x, pa->cos_th * nc.y, pa->sin_th); /* centre -> contact, unit */
    vec3 rc = v3_scale(dir, R);
    vec3 N = v3_scale(dir, -1.0);
    double Pn = (1.0 + e) * m * c;
    vec3 uc = v3_add(*v, v3_cross(*om, rc));
    vec3 ut = v3_sub(uc, v3_scale(N, v3_dot(uc, N)));
    double lu = v3_len(ut);
    vec3 P = v3_scale(N, Pn);
    if (lu > 0.0 && mu > 0.0) {
        double stick = 2.0 * m * lu / 7.0, slide = mu * Pn;
        P = v3_add(P, v3_scale(ut, -(stick < slide ? stick : slide) / lu));
    }
    v->x += P.x / m;
    v->y += P.y / m;
    *om = v3_add(*om, v3_scale(v3_cross(rc, P), 1.0 / I));
}

void sim_cue_strike(double radius, double speed, double aim, double side, double follow, double elevation,
                    vec3 *v, vec3 *om)
{
    double ce = cos(elevation), se = sin(elevation);
    double ca = cos(aim), sa = sin(aim);
    vec3 d = v3(ce * ca, ce * sa, -se);   /* cue direction */
    vec3 s = v3(sa, -ca, 0.0);            /* the cue's right, horizontal */
    vec3 up = v3_cross(s, d);             /* the cue's up */
    double back = sqrt(1.0 - side * side - follow * follow);
    vec3 Q = v3_scale(v3_add(v3_add(v3_scale(s, side), v3_scale(up, follow)), v3_scale(d, -back)), radius);
    /* per unit mass: J/m = speed / cos θe along d; w = Q × J / I = (5 / 2R²) Q × (J/m) */
    double jm = speed / ce;
    *v = v3(speed * ca, speed * sa, 0.0);
    *om = v3_scale(v3_cross(Q, d), 2.5 * jm / (radius * radius));
}
