/* test_sim_step.c — the fixed-step integrator (sim/step.c) against the event-based solution and
 * against closed forms: first-order convergence on a straight shot, a cut shot with cushions and
 * a pocket point, and the break (its contacts and its state at t = 0.2 s); a symmetric double hit
 * against the closed form of the joint solution and its mirror symmetry with friction; a 3-ball
 * frozen line (Newton's cradle); kinetic energy never rising from one step to the next.
 *
 * The reference is the event-based solution (closed forms between events, events as polynomial
 * roots: no step error). Semi-implicit Euler lags the exact path by a·τ·dt/2 (a the deceleration,
 * τ the time it acted), so its error should fall as dt: by 10 per 10× smaller dt; the brief's
 * bar, asserted here, is a factor of at least 5 per decade. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "test_sim_util.h"


static double ball_energy(const sim_ball_info *b, double m)
{
    return 0.5 * m * v3_dot(b->v, b->v) + 0.2 * m * b->radius * b->radius * v3_dot(b->w, b->w);
}

static double total_energy(const sim_world *w, double m)
{
    double e = 0.0;
    for (int i = 0; i < sim_ball_count(w); i++) {
        sim_ball_info b = sim_ball(w, i);
        if (b.state != BS_STATE_POCKETED) e += ball_energy(&b, m);
    }
    return e;
}

/* Largest distance between the two worlds' balls (same indices), pocketed balls by their pocket. */
static double max_position_error(const sim_world *a, const sim_world *b)
{
    double m = 0.0;
    for (int i = 0; i < sim_ball_count(a); i++) {
        sim_ball_info x = sim_ball(a, i), y = sim_ball(b, i);
        if ((x.state == BS_STATE_POCKETED) != (y.state == BS_STATE_POCKETED) || x.pocket != y.pocket) return INFINITY;
        if (x.state == BS_STATE_POCKETED) continue;
        m = fmax(m, v3_len(v3_sub(x.p, y.p)));
    }
    return m;
}

static double max_velocity_error(const sim_world *a, const sim_world *b)
{
    double m = 0.0;
    for (int i = 0; i < sim_ball_count(a); i++) {
        sim_ball_info x = sim_ball(a, i), y = sim_ball(b, i);
        m = fmax(m, v3_len(v3_sub(x.v, y.v)));
    }
    return m;
}

/* The contact events (ball, cushion, point, pocket) in a canonical order: consecutive events less
 * than 1e-8 s apart form one instant and are sorted by (type, a, b) within it, so that two mirror
 * contacts 1e-10 s apart by rounding in one run and at the same instant in the other compare
 * equal. A point counts as a cushion (a jaw vertex or the segment next to it). */
typedef struct {
    double t;
    int type, a, b;
} contact;

static int contact_cmp(const void *x, const void *y)
{
    const contact *p = x, *q = y;
    if (p->type != q->type) return p->type - q->type;
    if (p->a != q->a) return p->a - q->a;
    return p->b - q->b;
}

static int contacts(const sim_world *w, double until, contact *out, int cap)
{
    long n = 0;
    const bs_event *ev = sim_events((sim_world *)w, &n);
    int m = 0;
    for (long k = 0; k < n && m < cap; k++) {
        if (ev[k].type > BS_EVENT_POCKET || ev[k].t > until) continue;
        int type = ev[k].type == BS_EVENT_POINT ? BS_EVENT_CUSHION : (int)ev[k].type;
        int a = ev[k].a, b = ev[k].b;
        if (type == BS_EVENT_BALL && a > b) {
            int x = a;
            a = b;
            b = x;
        }
        if (type == BS_EVENT_CUSHION) b = 0;
        out[m++] = (contact){ev[k].t, type, a, b};
    }
    for (int i = 0; i < m;) {
        int j = i + 1;
        while (j < m && out[j].t - out[j - 1].t < 1e-8) j++;
        qsort(out + i, (size_t)(j - i), sizeof *out, contact_cmp);
        i = j;
    }
    return m;
}

/* Asserts the same contacts in the same order; returns the largest difference of their times. */
static double assert_same_contacts(const sim_world *ref, const sim_world *x, double until, const char *what)
{
    enum { CAP = 4096 };
    contact *a = malloc(CAP * sizeof *a), *b = malloc(CAP * sizeof *b);
    int na = contacts(ref, until, a, CAP), nb = contacts(x, until, b, CAP);
    cr_assert_eq(na, nb, "%s: %d contacts, the event solution has %d", what, nb, na);
    double worst = 0.0;
    for (int k = 0; k < na; k++) {
        cr_assert(a[k].type == b[k].type && a[k].a == b[k].a && a[k].b == b[k].b,
                  "%s: contact %d differs: (%d %d %d) at %.6f s against (%d %d %d) at %.6f s", what, k, b[k].type,
                  b[k].a, b[k].b, b[k].t, a[k].type, a[k].a, a[k].b, a[k].t);
        worst = fmax(worst, fabs(a[k].t - b[k].t));
    }
    free(a);
    free(b);
    return worst;
}

/* A pool-table world (the default 9-ft table) with the given balls, ball 0 struck. */
static sim_world *pool_world_with(sim_ball_def *b, int n, double speed, double aim, scene_cushion_model cushion)
{
    char err[512];
    sim_world_def def = sim_default_world_def();
    def.physics.cushion_model = (int)cushion;
    def.nballs = n;
    def.balls = b;
    sim_world *w = sim_create(&def, err, sizeof err);
    cr_assert_not_null(w, "%s", err);
    cr_assert_eq(sim_strike(w, 0, speed, aim, 0.0, 0.0, 0.0, err, sizeof err), SIM_OK, "%s", err);
    return w;
}

static sim_world *pool_world(sim_ball_def *b, int n, double speed, double aim)
{
    return pool_world_with(b, n, speed, aim, SCENE_CUSHION_MATHAVAN);
}

static sim_world *run_world(sim_world *w, double dt, double until)
{
    sim_status st = dt > 0.0 ? sim_run_step(w, until, dt) : sim_run(w, until);
    cr_assert_eq(st, SIM_OK, "dt %g: status %d", dt, (int)st);
    return w;
}

/* Errors at the dts against a reference: each at least 5x the next (the dts are decades). */
static void assert_first_order(const double *dts, const double *err, int n, const char *what)
{
    for (int k = 0; k < n; k++) cr_log_info("%s: dt %g error %.3g", what, dts[k], err[k]);
    for (int k = 0; k + 1 < n; k++)
        cr_assert_geq(err[k], 5.0 * err[k + 1], "%s: the error fell only from %.3g (dt %g) to %.3g (dt %g)", what,
                      err[k], dts[k], err[k + 1], dts[k + 1]);
}

Test(sim_step, straight_shot_converges_at_first_order)
{
    /* the cue ball slides (stun) 0.6 m into a ball at rest, head-on, on the plain cloth: both
     * positions at t = 1.5 s (the cue ball rolls after its second slide, the object ball after
     * its own), after the collision at about 0.32 s */
    const double dts[4] = {1e-3, 1e-4, 1e-5, 1e-6};
    int nd = tu_asan() ? 3 : 4;
    double err[4];
    for (int k = 0; k < nd; k++) {
        sim_ball_def b[2] = {tu_ball(0, -0.6, 0.0), tu_ball(1, 0.0, 0.0)};
        b[0].v = v3(2.0, 0, 0);
        sim_world *ref = run_world(tu_cloth_world(b, 2, NULL), 0.0, 1.5);
        sim_world *w = run_world(tu_cloth_world(b, 2, NULL), dts[k], 1.5);
        err[k] = max_position_error(ref, w);
        /* semi-implicit Euler's lag a·τ·dt/2 with a = μs g ≈ 2 m/s² over τ ≤ 1.5 s is 1.5 dt m;
         * allow a few times that for what the collision passes on */
        cr_assert_lt(err[k], 10.0 * dts[k], "dt %g: error %.3g m", dts[k], err[k]);
        double wt = assert_same_contacts(ref, w, 1.5, "straight shot");
        cr_assert_lt(wt, dts[k], "dt %g: a contact %.3g s off", dts[k], wt);
        sim_destroy(ref);
        sim_destroy(w);
    }
    assert_first_order(dts, err, nd, "straight shot");
}

Test(sim_step, cut_shot_converges_at_first_order)
{
    /* scenes/studies-cut.yaml to 2 s: a cut at 3 m/s about a quarter-ball thick, both balls into
     * cushions, the cue ball onto a pocket point at 1.16 s */
    const double dts[4] = {1e-3, 1e-4, 1e-5, 1e-6};
    int nd = tu_asan() ? 3 : 4;
    double err[4];
    for (int k = 0; k < nd; k++) {
        sim_ball_def b[2] = {tu_ball(0, -0.6, 0.0), tu_ball(1, 0.3, 0.04)};
        sim_world *ref = run_world(pool_world(b, 2, 3.0, 0.0), 0.0, 2.0);
        sim_world *w = run_world(pool_world(b, 2, 3.0, 0.0), dts[k], 2.0);
        err[k] = max_position_error(ref, w);
        double wt = assert_same_contacts(ref, w, 2.0, "cut shot");
        cr_assert_lt(wt, dts[k], "dt %g: a contact %.3g s off", dts[k], wt);
        cr_assert(sim_get_stats(ref).cushion_hits >= 4);
        sim_destroy(ref);
        sim_destroy(w);
    }
    assert_first_order(dts, err, nd, "cut shot");
}

Test(sim_step, break_converges_early_and_keeps_the_contacts)
{
    /* the break of scenes/studies-break.yaml (frozen rack, cue ball at 11 m/s): every contact up
     * to 0.2 s in the event solution's order (the cue ball reaches the rack at 0.136 s, the rack
     * resolves in rounds at that instant), positions and velocities at 0.14 and 0.2 s */
    const double dts[4] = {1e-3, 1e-4, 1e-5, 1e-6};
    int nd = tu_asan() ? 3 : 4;
    double ep[2][4], ev[4];
    const double times[2] = {0.14, 0.2};
    scene_table tab;
    table_defaults(&tab);
    for (int k = 0; k < nd; k++)
        for (int m = 0; m < 2; m++) {
            sim_ball_def b[16];
            int n = tu_break_balls(&tab, 0.0, 0.0, 0, -0.9, 0.0, b);
            sim_world *ref = run_world(pool_world(b, n, 11.0, 0.0), 0.0, times[m]);
            sim_world *w = run_world(pool_world(b, n, 11.0, 0.0), dts[k], times[m]);
            ep[m][k] = max_position_error(ref, w);
            if (m == 0) ev[k] = max_velocity_error(ref, w);
            if (m == 1) {
                cr_assert_gt(sim_get_stats(ref).collisions, 20);
                double wt = assert_same_contacts(ref, w, times[m], "break");
                cr_assert_lt(wt, dts[k], "dt %g: a contact %.3g s off", dts[k], wt);
            }
            sim_destroy(ref);
            sim_destroy(w);
        }
    assert_first_order(dts, ep[0], nd, "break, positions at 0.14 s");
    assert_first_order(dts, ev, nd, "break, velocities at 0.14 s");
    assert_first_order(dts, ep[1], nd, "break, positions at 0.2 s");
}

Test(sim_step, whole_break_has_the_event_solutions_contacts)
{
    /* the same break to rest at dt = 1e-4 s: the same contacts in the same order as the event
     * solution, every ball within 5 cm of where the event solution leaves it. With Han's cushion
     * (the default until issue 20) to rest; with Mathavan's (the default) the first 2.5 s (62
     * contacts): after that the two solutions part, at dt = 1e-4 and at 1e-5 s alike (a contact
     * of the cue ball 9 ms apart at 2.67 s, then 0.13 s at 2.86 s), the break's sensitivity to
     * its state growing the integrator's error over a livelier cushion's longer run (docs/physics.md,
     * "Fixed-step integrator"). */
    scene_table tab;
    table_defaults(&tab);
    sim_ball_def b[16];
    int n = tu_break_balls(&tab, 0.0, 0.0, 0, -0.9, 0.0, b);
    sim_world *ref = run_world(pool_world_with(b, n, 11.0, 0.0, SCENE_CUSHION_HAN), 0.0, 60.0);
    sim_world *w = run_world(pool_world_with(b, n, 11.0, 0.0, SCENE_CUSHION_HAN), 1e-4, 60.0);
    cr_assert(sim_at_rest(ref) && sim_at_rest(w));
    assert_same_contacts(ref, w, 60.0, "whole break");
    double e = max_position_error(ref, w);
    cr_log_info("whole break at dt 1e-4: final error %.3g m", e);
    cr_assert_lt(e, 0.05);
    sim_destroy(ref);
    sim_destroy(w);
    ref = run_world(pool_world(b, n, 11.0, 0.0), 0.0, 2.5);
    w = run_world(pool_world(b, n, 11.0, 0.0), 1e-4, 2.5);
    double wt = assert_same_contacts(ref, w, 2.5, "break to 2.5 s (Mathavan)");
    cr_assert_lt(wt, 0.02, "a contact %.3g s off (measured 0.0125 s)", wt);
    sim_destroy(ref);
    sim_destroy(w);
}

/* The cue ball on y = 0 moving +x at v strikes two touching balls at (0, ±R): the contact normals
 * are at ±30° (test_sim_group.c has the derivation). Equal masses, e = 1, no friction anywhere:
 * λ/m = (1 + e)·v·cos30°/(1 + 2cos²30°) = 0.6928 v; the struck balls leave at λ/m along ±30°, the
 * cue ball at v − 2(λ/m)cos30° = −0.2 v. With no forces the step integrator's drift is exact and
 * the contact is located at its time, so this holds at any dt. */
Test(sim_step, symmetric_double_hit_matches_the_joint_closed_form)
{
    const double dts[2] = {1e-3, 1e-4};
    for (int k = 0; k < 2; k++) {
        scene_physics ph;
        sim_default_physics(&ph);
        ph.mu_slide = ph.mu_roll = ph.spin_decel = ph.mu_ball = 0.0;
        ph.ball_friction = SCENE_BALL_FRICTION_CONSTANT;
        ph.e_ball = 1.0;
        double v = 2.0;
        sim_ball_def b[3] = {tu_ball(0, -0.5, 0.0), tu_ball(1, 0.0, T_R), tu_ball(2, 0.0, -T_R)};
        b[0].v = v3(v, 0, 0);
        sim_world *w = tu_cloth_world(b, 3, &ph);
        cr_assert_eq(sim_run_step(w, 0.5, dts[k]), SIM_OK);
        sim_stats st = sim_get_stats(w);
        cr_assert_eq(st.collisions, 2, "dt %g: %ld collisions", dts[k], st.collisions);
        cr_assert_eq(st.groups, 1, "dt %g: the two contacts are one joint group", dts[k]);
        double c30 = cos(PI / 6), lm = 2.0 * v * c30 / (1 + 2 * c30 * c30);
        sim_ball_info c = sim_ball(w, 0), p = sim_ball(w, 1), q = sim_ball(w, 2);
        cr_assert_float_eq(c.v.x, -0.2 * v, 1e-10, "dt %g: cue %.17g", dts[k], c.v.x);
        cr_assert_float_eq(c.v.y, 0.0, 1e-11);
        cr_assert_float_eq(p.v.x, lm * c30, 1e-10);
        cr_assert_float_eq(p.v.y, lm * 0.5, 1e-10);
        cr_assert_float_eq(q.v.x, p.v.x, 1e-11);
        cr_assert_float_eq(q.v.y, -p.v.y, 1e-11);
        double m = ph.mass;
        cr_assert_float_eq((ball_energy(&c, m) + ball_energy(&p, m) + ball_energy(&q, m)) / (0.5 * m * v * v), 1.0,
                           1e-12);
        sim_destroy(w);
    }
}

Test(sim_step, symmetric_double_hit_stays_symmetric_with_friction)
{
    /* the same set-up with the default cloth and ball friction, stun, follow and draw, to rest:
     * the cue ball ends on its line and the struck balls are mirror images */
    const double spins[3] = {0.0, 2.0 / T_R, -1.5 / T_R};
    for (int s = 0; s < 3; s++) {
        sim_ball_def b[3] = {tu_ball(0, -0.5, 0.0), tu_ball(1, 0.0, T_R), tu_ball(2, 0.0, -T_R)};
        b[0].v = v3(2.0, 0, 0);
        b[0].w = v3(0, spins[s], 0);
        sim_world *w = tu_cloth_world(b, 3, NULL);
        cr_assert_eq(sim_run_step(w, 60.0, 1e-4), SIM_OK);
        cr_assert(sim_at_rest(w));
        sim_ball_info c = sim_ball(w, 0), p = sim_ball(w, 1), q = sim_ball(w, 2);
        cr_assert_float_eq(c.p.y, 0.0, 1e-9, "spin %g: cue ends %.3g m off its line", spins[s], c.p.y);
        cr_assert_float_eq(p.p.x, q.p.x, 1e-9, "spin %g", spins[s]);
        cr_assert_float_eq(p.p.y, -q.p.y, 1e-9, "spin %g: %.17g %.17g", spins[s], p.p.y, q.p.y);
        cr_assert_gt(p.p.y, 0.1, "spin %g: ball 1 moved off to +y", spins[s]);
        cr_assert_eq(sim_get_stats(w).groups, 1, "spin %g", spins[s]);
        sim_destroy(w);
    }
}

Test(sim_step, frozen_line_passes_the_speed_to_the_last_ball)
{
    /* Newton's cradle: the cue ball at v hits ball 1, which touches ball 2, all on a line. Equal
     * masses, e = 1, no friction: round one at the contact instant gives ball 1 the speed v,
     * round two (same instant) passes it to ball 2; balls 0 and 1 stop. With the default
     * physics, the step integrator's final state converges to the event solution's. */
    scene_physics ph = tu_physics_frictionless(1.0, 0.0); /* e = 1, no friction anywhere */
    double v = 1.5;
    for (int k = 0; k < 2; k++) {
        sim_ball_def b[3] = {tu_ball(0, -0.4, 0.0), tu_ball(1, 0.0, 0.0), tu_ball(2, 2.0 * T_R, 0.0)};
        b[0].v = v3(v, 0, 0);
        sim_world *w = tu_cloth_world(b, 3, &ph);
        cr_assert_eq(sim_run_step(w, 1.0, k ? 1e-4 : 1e-3), SIM_OK);
        sim_ball_info b0 = sim_ball(w, 0), b1 = sim_ball(w, 1), b2 = sim_ball(w, 2);
        cr_assert_float_eq(b0.v.x, 0.0, 1e-12);
        cr_assert_float_eq(b1.v.x, 0.0, 1e-12);
        cr_assert_float_eq(b2.v.x, v, 1e-12);
        cr_assert_eq(sim_get_stats(w).collisions, 2);
        sim_destroy(w);
    }
    /* default physics (e = 0.95, cloth and ball friction): the cue ball slides into the line */
    const double dts[3] = {1e-3, 1e-4, 1e-5};
    double err[3];
    for (int k = 0; k < 3; k++) {
        sim_ball_def b[3] = {tu_ball(0, -0.4, 0.0), tu_ball(1, 0.0, 0.0), tu_ball(2, 2.0 * T_R, 0.0)};
        b[0].v = v3(1.5, 0, 0);
        sim_world *ref = run_world(tu_cloth_world(b, 3, NULL), 0.0, 1.0);
        sim_world *w = run_world(tu_cloth_world(b, 3, NULL), dts[k], 1.0);
        err[k] = max_position_error(ref, w);
        /* the last ball leaves with (1 + e)²/4 of the cue ball's speed at contact, and ends
         * farthest */
        cr_assert_gt(sim_ball(w, 2).p.x, sim_ball(w, 1).p.x + 0.2);
        assert_same_contacts(ref, w, 1.0, "cradle");
        sim_destroy(ref);
        sim_destroy(w);
    }
    assert_first_order(dts, err, 3, "cradle");
}

Test(sim_step, energy_never_increases)
{
    /* random breaks (rack gap and jitter, cue ball place, speed, aim, side and follow) on the
     * pool table, with the default physics and with elastic frictionless balls: the total kinetic
     * energy after every step is at most that before it (to rounding) */
    uint64_t seed = 0x5eed5eedull;
    int nb = tu_asan() ? 2 : 8;
    scene_table tab;
    table_defaults(&tab);
    long steps = 0;
    for (int k = 0; k < nb; k++) {
        sim_ball_def b[16];
        double gap = tu_rand(&seed) < 0.5 ? 0.0 : 1e-4 * tu_rand(&seed);
        int n = tu_break_balls(&tab, gap, 2e-4 * tu_rand(&seed), seed, -0.9 + 0.3 * tu_rand(&seed),
                               0.3 * (tu_rand(&seed) - 0.5), b);
        char err[256];
        sim_world_def def = sim_default_world_def();
        def.nballs = n;
        def.balls = b;
        def.record_keys = def.record_events = 0;
        if (k % 2) {
            def.physics.e_ball = 1.0;
            def.physics.mu_ball = 0.0;
            def.physics.ball_friction = SCENE_BALL_FRICTION_CONSTANT;
        }
        sim_world *w = sim_create(&def, err, sizeof err);
        cr_assert_not_null(w, "%s", err);
        double aim = atan2(-b[0].p.y, 0.25 * tab.length - b[0].p.x) + 0.02 * (tu_rand(&seed) - 0.5);
        cr_assert_eq(sim_strike(w, 0, 8.0 + 6.0 * tu_rand(&seed), aim, 0.4 * (tu_rand(&seed) - 0.5),
                                0.6 * (tu_rand(&seed) - 0.5), 0.0, err, sizeof err),
                     SIM_OK);
        const double dt = 1e-3, m = def.physics.mass;
        double e = total_energy(w, m), t = 0.0;
        while (!sim_at_rest(w) && t < 60.0) {
            t += dt;
            cr_assert_eq(sim_run_step(w, t, dt), SIM_OK);
            double e1 = total_energy(w, m);
            cr_assert_leq(e1, e * (1.0 + 1e-12) + 1e-15, "break %d: energy %.17g -> %.17g at %.4f s", k, e, e1, t);
            e = e1;
            steps++;
        }
        cr_assert(sim_at_rest(w), "break %d", k);
        sim_destroy(w);
    }
    cr_log_info("%ld steps checked", steps);
}

Test(sim_step, a_fast_ball_does_not_tunnel)
{
    /* 20 m/s with dt = 10 ms: the ball moves 0.2 m per step, more than three diameters, so no
     * overlap is ever seen at a step's end; the contact is found on its path inside the step.
     * Head-on, no spin and no ball friction: the struck ball leaves at (1 + e)/2 of the cue ball's
     * speed at contact (docs/physics.md, closed forms), the cue ball at (1 − e)/2 of it. */
    scene_physics ph;
    sim_default_physics(&ph);
    ph.mu_slide = ph.mu_roll = ph.spin_decel = ph.mu_ball = 0.0;
    ph.ball_friction = SCENE_BALL_FRICTION_CONSTANT;
    sim_ball_def b[2] = {tu_ball(0, -0.3, 0.0), tu_ball(1, 0.0, 0.0)};
    b[0].v = v3(20.0, 0, 0);
    sim_world *w = tu_cloth_world(b, 2, &ph);
    cr_assert_eq(sim_run_step(w, 0.1, 1e-2), SIM_OK);
    cr_assert_eq(sim_get_stats(w).collisions, 1);
    double e = ph.e_ball;
    cr_assert_float_eq(sim_ball(w, 1).v.x, 0.5 * (1 + e) * 20.0, 1e-9);
    cr_assert_float_eq(sim_ball(w, 0).v.x, 0.5 * (1 - e) * 20.0, 1e-9);
    long n = 0;
    const bs_event *ev = sim_events(w, &n);
    int k = 0;
    while (k < n && ev[k].type != BS_EVENT_BALL) k++;
    cr_assert_lt(k, n);
    /* the centres 2R apart: after (0.3 − 2R)/20 s */
    cr_assert_float_eq(ev[k].t, (0.3 - 2 * T_R) / 20.0, 1e-12, "contact at %.17g s", ev[k].t);
    sim_destroy(w);
}
