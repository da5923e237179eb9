/* test_sim_motion.c — single-ball motion against the closed forms of docs/physics.md (uniform sphere,
 * I = 2/5 m R², sliding friction μs·g, rolling resistance μr·g), the cue strike formulas, and the
 * keyframes against the exact path. Expected values are written from the formulas here, never
 * taken from the simulator's output. */
#include <criterion/criterion.h>
#include <math.h>

#include "sim.h"
#include "test_sim_util.h"


static const bs_event *find_event(sim_world *w, int type, int a, int nth)
{
    long n;
    const bs_event *e = sim_events(w, &n);
    for (long i = 0; i < n; i++)
        if (e[i].type == type && e[i].a == a && nth-- == 0) return &e[i];
    return NULL;
}

Test(sim_motion, stun_shot_slides_then_rolls_at_five_sevenths)
{
    scene_physics ph;
    sim_default_physics(&ph);
    double g = ph.g, mus = ph.mu_slide, mur = ph.mu_roll;
    for (double v0 = 0.5; v0 <= 12.0; v0 *= 2.0) {
        sim_ball_def b[1] = {tu_ball(0, -1.0, 0.2)};
        b[0].v = v3(v0 * 0.6, v0 * 0.8, 0); /* struck centrally: no spin */
        sim_world *w = tu_cloth_world(b, 1, NULL);
        cr_assert_eq(sim_ball(w, 0).state, BS_STATE_SLIDING);
        double t_roll = 2.0 * v0 / (7.0 * mus * g);
        double d_roll = 12.0 * v0 * v0 / (49.0 * mus * g);
        sim_run(w, t_roll);
        const bs_event *e = find_event(w, BS_EVENT_ROLL, 0, 0);
        cr_assert_not_null(e);
        cr_assert_float_eq(e->t, t_roll, 1e-12 * t_roll);
        sim_ball_info bi = sim_ball(w, 0);
        cr_assert_eq(bi.state, BS_STATE_ROLLING);
        cr_assert_float_eq(hypot(bi.p.x + 1.0, bi.p.y - 0.2), d_roll, 1e-12 * d_roll);
        cr_assert_float_eq(v3_len(bi.v), 5.0 / 7.0 * v0, 1e-12 * v0);
        /* then it rolls v²/(2 μr g) further and stops after v/(μr g) */
        double v1 = 5.0 / 7.0 * v0;
        sim_run(w, 1e3);
        e = find_event(w, BS_EVENT_STOP, 0, 0);
        cr_assert_not_null(e);
        cr_assert_float_eq(e->t, t_roll + v1 / (mur * g), 1e-10 * e->t);
        bi = sim_ball(w, 0);
        cr_assert_eq(bi.state, BS_STATE_STATIONARY);
        cr_assert_float_eq(hypot(bi.p.x + 1.0, bi.p.y - 0.2), d_roll + v1 * v1 / (2.0 * mur * g), 1e-10);
        sim_destroy(w);
    }
}

/* While a stun shot slides, friction's torque R x F (contact point -R z, F = -mus m g u) spins the
 * ball up at alpha = (5/2) mus g / R about z x u: halfway through the slide the spin is
 * alpha t_roll / 2 about that axis, and at the end of the slide it is exactly the rolling spin of
 * the 5/7 v0 the ball keeps. */
Test(sim_motion, stun_shot_spins_up_about_z_cross_v)
{
    scene_physics ph;
    sim_default_physics(&ph);
    double mus = ph.mu_slide * ph.g;
    const double v0 = 3.0, cx = 0.6, cy = 0.8;
    const double t_roll = 2.0 * v0 / (7.0 * mus), alpha = 2.5 * mus / T_R;
    const double fractions[2] = {0.5, 1.0 - 1e-9};
    for (int k = 0; k < 2; k++) {
        sim_ball_def b[1] = {tu_ball(0, -1.0, 0.2)};
        b[0].v = v3(v0 * cx, v0 * cy, 0);
        sim_world *w = tu_cloth_world(b, 1, NULL);
        double t = fractions[k] * t_roll;
        sim_run(w, t);
        sim_ball_info bi = sim_ball(w, 0);
        cr_assert_eq(bi.state, BS_STATE_SLIDING);
        /* z x (cx, cy) = (-cy, cx) */
        cr_expect_float_eq(bi.w.x, -cy * alpha * t, 1e-9 * alpha * t_roll, "t = %g", t);
        cr_expect_float_eq(bi.w.y, cx * alpha * t, 1e-9 * alpha * t_roll, "t = %g", t);
        cr_expect_float_eq(bi.w.z, 0.0, 1e-12);
        if (k == 1) /* the rolling constraint: |w| R = 5/7 v0 */
            cr_expect_float_eq(hypot(bi.w.x, bi.w.y) * T_R, 5.0 / 7.0 * v0, 1e-6 * v0);
        sim_destroy(w);
    }
}

Test(sim_motion, rolling_ball_stops_after_v2_over_2_mur_g)
{
    scene_physics ph;
    sim_default_physics(&ph);
    for (double v = 0.1; v < 8.0; v *= 1.7) {
        sim_ball_def b[1] = {tu_ball(0, 0.0, 0.0)};
        b[0].v = v3(0, -v, 0);
        b[0].w = v3(v / T_R, 0, 0); /* rolling: w = ẑ × v / R */
        sim_world *w = tu_cloth_world(b, 1, NULL);
        cr_assert_eq(sim_ball(w, 0).state, BS_STATE_ROLLING);
        sim_run(w, 1e4);
        cr_assert_null(find_event(w, BS_EVENT_ROLL, 0, 0)); /* never slid */
        sim_ball_info bi = sim_ball(w, 0);
        cr_assert_eq(bi.state, BS_STATE_STATIONARY);
        cr_assert_float_eq(-bi.p.y, v * v / (2.0 * ph.mu_roll * ph.g), 1e-11 * (1 + v * v));
        sim_destroy(w);
    }
}

Test(sim_motion, spin_in_place_decays_at_spin_decel)
{
    scene_physics ph;
    sim_default_physics(&ph);
    sim_ball_def b[1] = {tu_ball(0, 0.0, 0.0)};
    b[0].w = v3(0, 0, -25.0);
    sim_world *w = tu_cloth_world(b, 1, NULL);
    cr_assert_eq(sim_ball(w, 0).state, BS_STATE_SPINNING);
    sim_run(w, 1.0);
    cr_assert_float_eq(sim_ball(w, 0).w.z, -25.0 + ph.spin_decel * 1.0, 1e-12);
    sim_run(w, 100.0);
    const bs_event *e = find_event(w, BS_EVENT_STOP, 0, 0);
    cr_assert_not_null(e);
    cr_assert_float_eq(e->t, 25.0 / ph.spin_decel, 1e-12);
    cr_assert_float_eq(sim_ball(w, 0).p.x, 0.0, 0);
    sim_destroy(w);
}

Test(sim_motion, cue_strike_offsets_give_the_textbook_spins)
{
    /* impulse J = m v at Q = R(a ŝ + b û − c d): w = Q × J / I = (5 v / 2R²)·(Q × d) */
    sim_ball_def b[1] = {tu_ball(0, 0.0, 0.0)};
    char err[256];
    double v = 2.0;
    struct {
        double side, follow;
        vec3 w_expect; /* for aim = 0 (d = +x, ŝ = −y, û = +z) */
    } cases[] = {
        {0.0, 0.4, {0, 2.5 * v * 0.4 / T_R, 0}},  /* follow 2/5 R: natural roll, w_y = v/R */
        {0.0, -0.5, {0, -2.5 * v * 0.5 / T_R, 0}}, /* draw */
        {0.3, 0.0, {0, 0, 2.5 * v * 0.3 / T_R}},  /* right side: w_z > 0 (counter-clockwise from above) */
    };
    for (int k = 0; k < 3; k++) {
        sim_world *w = tu_cloth_world(b, 1, NULL);
        cr_assert_eq(sim_strike(w, 0, v, 0.0, cases[k].side, cases[k].follow, 0.0, err, sizeof err), 0, "%s", err);
        sim_ball_info bi = sim_ball(w, 0);
        cr_assert_float_eq(bi.v.x, v, 1e-15);
        cr_assert_float_eq(bi.w.x, cases[k].w_expect.x, 1e-12);
        cr_assert_float_eq(bi.w.y, cases[k].w_expect.y, 1e-12);
        cr_assert_float_eq(bi.w.z, cases[k].w_expect.z, 1e-12);
        if (k == 0) cr_assert_eq(bi.state, BS_STATE_ROLLING, "natural roll needs no slide");
        sim_destroy(w);
    }
    /* a rotated aim rotates the same spin */
    sim_world *w = tu_cloth_world(b, 1, NULL);
    sim_strike(w, 0, v, 0.5 * PI, 0.0, 0.4, 0.0, err, sizeof err);
    sim_ball_info bi = sim_ball(w, 0);
    cr_assert_float_eq(bi.v.y, v, 1e-15);
    cr_assert_float_eq(bi.w.x, -v / T_R, 1e-12);
    sim_destroy(w);
    /* bad offsets are refused */
    w = tu_cloth_world(b, 1, NULL);
    cr_assert_eq(sim_strike(w, 0, v, 0.0, 0.9, 0.9, 0.0, err, sizeof err), SIM_BAD_INPUT);
    cr_assert_eq(sim_strike(w, 0, -1.0, 0.0, 0.0, 0.0, 0.0, err, sizeof err), SIM_BAD_INPUT);
    cr_assert_eq(sim_strike(w, 0, 1.0, 0.0, 0.0, 0.0, 1.6, err, sizeof err), SIM_BAD_INPUT);
    sim_destroy(w);
}

Test(sim_motion, rolling_ball_turns_by_distance_over_r)
{
    double v = 10.0; /* 350 rad/s */
    sim_ball_def b[1] = {tu_ball(0, 0.0, 0.0)};
    b[0].v = v3(v, 0, 0);
    b[0].w = v3(0, v / T_R, 0);
    sim_world *w = tu_cloth_world(b, 1, NULL);
    sim_run(w, 2.0);
    long n;
    const scene_key *k = sim_keys(w, 0, &n);
    cr_assert_gt(n, 2);
    double total = 0.0;
    for (long i = 1; i < n; i++) {
        double dist = v3_len(v3_sub(k[i].p, k[i - 1].p));
        double ang = q_angle_between(k[i - 1].q, k[i].q);
        cr_assert_lt(ang, 0.5 * PI, "key %ld turns %g rad", i, ang);
        cr_assert_float_eq(ang, dist / T_R, 1e-9, "key %ld", i);
        /* about the rolling axis ẑ × v̂ = +y */
        quat d = q_mul(k[i].q, q_conj(k[i - 1].q));
        if (d.w < 0) d = (quat){-d.w, -d.x, -d.y, -d.z};
        if (ang > 1e-6) cr_assert_gt(d.y / sin(0.5 * ang), 1.0 - 1e-9);
        total += ang;
    }
    cr_assert_float_eq(total, (k[n - 1].p.x - k[0].p.x) / T_R, 1e-9 * total);
    sim_destroy(w);
}

/* The exact centre of a ball struck at (0, 0) with velocity v0 along +x and spin w0y = s (no side
 * spin), written from the closed forms: slide with u = v − R w_y, then roll. */
static double exact_x(double v0, double s, double t, const scene_physics *ph)
{
    double u0 = v0 - T_R * s, mus = ph->mu_slide * ph->g, mur = ph->mu_roll * ph->g;
    double sg = u0 > 0 ? 1.0 : -1.0;
    double ts = 2.0 * fabs(u0) / (7.0 * mus);
    if (t <= ts) return v0 * t - 0.5 * mus * sg * t * t;
    double x1 = v0 * ts - 0.5 * mus * sg * ts * ts, v1 = v0 - mus * sg * ts;
    double tr = fabs(v1) / mur, tau = fmin(t - ts, tr);
    double sv = v1 > 0 ? 1.0 : -1.0;
    return x1 + v1 * tau - 0.5 * mur * sv * tau * tau;
}

Test(sim_motion, keyframes_interpolate_within_tolerance)
{
    scene_physics ph;
    sim_default_physics(&ph);
    double tols[3] = {1e-4, 1e-5, 1e-3};
    double spins[3] = {0.0, -200.0, 150.0}; /* stun, draw, follow (rad/s about +y) */
    for (int a = 0; a < 3; a++)
        for (int c = 0; c < 3; c++) {
            char err[256];
            sim_ball_def b[1] = {tu_ball(0, 0.0, 0.0)};
            b[0].v = v3(6.0, 0, 0);
            b[0].w = v3(0, spins[c], 0);
            sim_world_def def = sim_default_world_def();
            def.table.kind = SCENE_TABLE_CLOTH;
            def.nballs = 1;
            def.balls = b;
            def.keyframe_tolerance = tols[a];
            sim_world *w = sim_create(&def, err, sizeof err);
            sim_run(w, 100.0);
            long n;
            const scene_key *k = sim_keys(w, 0, &n);
            double worst = 0.0;
            for (long i = 0; i + 1 < n; i++) {
                cr_assert_gt(k[i + 1].t, k[i].t);
                cr_assert_float_eq(k[i].p.x, exact_x(6.0, spins[c], k[i].t, &ph), 1e-9); /* keys on the path */
                cr_assert_lt(q_angle_between(k[i].q, k[i + 1].q), 0.5 * PI);
                for (int m = 1; m < 16; m++) {
                    double s = m / 16.0, t = k[i].t + s * (k[i + 1].t - k[i].t);
                    double xi = k[i].p.x + s * (k[i + 1].p.x - k[i].p.x);
                    worst = fmax(worst, fabs(xi - exact_x(6.0, spins[c], t, &ph)));
                }
            }
            cr_assert_leq(worst, tols[a] * (1.0 + 1e-6), "tol %g spin %g: %g", tols[a], spins[c], worst);
            sim_destroy(w);
        }
}

Test(sim_motion, a_ball_at_rest_has_one_key)
{
    sim_ball_def b[2] = {tu_ball(0, 0.0, 0.0), tu_ball(3, 0.5, 0.5)};
    b[0].v = v3(1, 0, 0);
    sim_world *w = tu_cloth_world(b, 2, NULL);
    sim_run(w, 60.0);
    long n;
    sim_keys(w, 1, &n);
    cr_assert_eq(n, 1);
    sim_keys(w, 0, &n);
    cr_assert_gt(n, 2);
    cr_assert_eq(sim_key_states(w, 0)[n - 1], BS_STATE_STATIONARY);
    sim_destroy(w);
}

/* The exact centre of a ball on the cloth from its state at t = 0 (p0, v0, w0), written from the
 * closed forms: slide with constant slip direction û = u0/|u0| (u = v + w × (−R ẑ)), a = −μs g û,
 * for 2|u0|/(7 μs g); then roll straight, decelerating at μr g, until it stops. A slip that is not
 * along v bends the slide into a parabola (massé, or side spin with elevation). */
static vec3 exact_curved(vec3 p0, vec3 v0, vec3 w0, double t, const scene_physics *ph)
{
    double mus = ph->mu_slide * ph->g, mur = ph->mu_roll * ph->g;
    vec3 u0 = v3(v0.x - T_R * w0.y, v0.y + T_R * w0.x, 0);
    double lu = hypot(u0.x, u0.y);
    vec3 uh = lu > 0 ? v3(u0.x / lu, u0.y / lu, 0) : v3(0, 0, 0);
    double ts = 2.0 * lu / (7.0 * mus), tau = fmin(t, ts);
    vec3 p = v3(p0.x + v0.x * tau - 0.5 * mus * uh.x * tau * tau, p0.y + v0.y * tau - 0.5 * mus * uh.y * tau * tau, p0.z);
    if (t <= ts) return p;
    vec3 v1 = v3(v0.x - mus * uh.x * ts, v0.y - mus * uh.y * ts, 0);
    double lv = hypot(v1.x, v1.y);
    if (!(lv > 0)) return p;
    double tr = lv / mur, s = fmin(t - ts, tr);
    double d = lv * s - 0.5 * mur * s * s;
    return v3(p.x + v1.x / lv * d, p.y + v1.y / lv * d, p.z);
}

Test(sim_motion, keyframes_follow_a_curved_slide_within_tolerance)
{
    /* side spin with cue elevation (and a massé-like steep cue): the slide curves; the keyframed
     * path (linear between keys) must stay within the tolerance of the exact path at every time,
     * checked at 32 points per key interval, and no key-to-key rotation may reach 90° */
    scene_physics ph;
    sim_default_physics(&ph);
    struct {
        double speed, aim, side, follow, elev;
    } shots[3] = {
        {3.0, 0.3, 0.4, 0.0, 0.35},   /* side spin, cue raised 20° */
        {2.0, -1.0, -0.5, -0.3, 0.9}, /* massé-like: steep cue (52°), left side and draw */
        {6.0, 2.0, 0.3, 0.4, 0.6},    /* fast, follow and side, 34° */
    };
    double tols[2] = {1e-4, 1e-5};
    for (int a = 0; a < 2; a++)
        for (int c = 0; c < 3; c++) {
            char err[256];
            sim_ball_def b[1] = {tu_ball(0, 0.0, 0.0)};
            sim_world_def def = sim_default_world_def();
            def.table.kind = SCENE_TABLE_CLOTH;
            def.nballs = 1;
            def.balls = b;
            def.keyframe_tolerance = tols[a];
            sim_world *w = sim_create(&def, err, sizeof err);
            cr_assert_eq(sim_strike(w, 0, shots[c].speed, shots[c].aim, shots[c].side, shots[c].follow, shots[c].elev,
                                    err, sizeof err),
                         0, "%s", err);
            sim_ball_info b0 = sim_ball(w, 0);
            sim_run(w, 100.0);
            cr_assert(sim_at_rest(w));
            /* the path really bends: the final displacement leaves the aim line */
            vec3 pend = exact_curved(b0.p, b0.v, b0.w, 100.0, &ph);
            double bend = fabs(remainder(atan2(pend.y - b0.p.y, pend.x - b0.p.x) - shots[c].aim, 2 * PI));
            cr_assert_gt(bend, 2.0 * PI / 180.0, "shot %d bends only %g rad", c, bend);
            long n;
            const scene_key *k = sim_keys(w, 0, &n);
            cr_assert_gt(n, 3);
            double worst = 0.0;
            for (long i = 0; i + 1 < n; i++) {
                cr_assert_gt(k[i + 1].t, k[i].t);
                vec3 e = exact_curved(b0.p, b0.v, b0.w, k[i].t, &ph);
                cr_assert_lt(hypot(k[i].p.x - e.x, k[i].p.y - e.y), 1e-9, "shot %d key %ld off the path", c, i);
                cr_assert_lt(q_angle_between(k[i].q, k[i + 1].q), 0.5 * PI, "shot %d key %ld", c, i);
                for (int m = 1; m < 32; m++) {
                    double s = m / 32.0, t = k[i].t + s * (k[i + 1].t - k[i].t);
                    vec3 x = exact_curved(b0.p, b0.v, b0.w, t, &ph);
                    double dx = k[i].p.x + s * (k[i + 1].p.x - k[i].p.x) - x.x;
                    double dy = k[i].p.y + s * (k[i + 1].p.y - k[i].p.y) - x.y;
                    worst = fmax(worst, hypot(dx, dy));
                }
            }
            cr_assert_leq(worst, tols[a] * (1.0 + 1e-6), "tol %g shot %d: %g", tols[a], c, worst);
            sim_destroy(w);
        }
}

Test(sim_motion, step_integrator_cap_is_reported)
{
    char err[256];
    sim_ball_def b[1] = {tu_ball(0, 0.0, 0.0)};
    b[0].v = v3(1.0, 0, 0);
    sim_world_def def = sim_default_world_def();
    def.table.kind = SCENE_TABLE_CLOTH;
    def.nballs = 1;
    def.balls = b;
    def.max_steps = 1000;
    sim_world *w = sim_create(&def, err, sizeof err);
    cr_assert_eq(sim_run_step(w, 1e-13, 1e-12), SIM_BAD_INPUT, "a step below SIM_STEP_DT_MIN");
    cr_assert_eq(sim_run_step(w, 60.0, 1e-4), SIM_STEP_CAP);
    cr_assert_eq(sim_get_stats(w).steps, 1000);
    cr_assert_float_eq(sim_time(w), 0.1, 1e-9, "stopped where the cap was reached");
    cr_assert_gt(sim_ball(w, 0).p.x, 0.09);
    sim_destroy(w);
}
