/* test_sim_cue.c — the cue strike from the cue's speed (shot.cue, docs/physics.md "Cue") against the
 * cue–ball impulse written out here (Alciatore TP A.30, TP A.31; pooltool's cue): ball speed, spin
 * components, squirt, the sign convention of a, and the bad input of the model's limits. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim.h"
#include "test_sim_util.h"

static sim_world *one_ball(void)
{
    sim_ball_def b = tu_ball(0, 0.0, 0.0);
    return tu_cloth_world(&b, 1, NULL);
}

static scene_cue cue(double V0, double aim_deg, double elev_deg, double a, double b)
{
    scene_cue c;
    scene_cue_defaults(&c);
    c.present = 1;
    c.speed = V0;
    c.aim = aim_deg * PI / 180.0;
    c.elevation = elev_deg * PI / 180.0;
    c.a = a;
    c.b = b;
    return c;
}

/* A level cue along +x: the tip meets the ball at Q = R(−c, a, b) (a to the left, +y), the
 * impulse J = m·u x̂ with u = (1 + e)·V0/(1 + m/M + 5/2 (a² + b²)) (the ball's and the cue's
 * mobilities in series, Newton's restitution at the tip), so w = Q × J / I = 5u/(2R)·(0, b, −a);
 * the ball leaves turned by the squirt α = −atan(5/2 a √(1 − a²)/(1 + m/m_e + 5/2 (1 − a²))). */
Test(sim_cue, level_strike_speed_spin_and_squirt)
{
    const double as[5] = {0.0, 0.3, -0.3, 0.0, 0.2}, bs[5] = {0.0, 0.0, 0.0, 0.4, -0.3};
    const double m = 0.170097, M = 0.567, me = 0.170097 / 30.0, e = 0.75, V0 = 2.0;
    for (int k = 0; k < 5; k++) {
        sim_world *w = one_ball();
        scene_cue c = cue(V0, 0.0, 0.0, as[k], bs[k]);
        char err[256];
        cr_assert_eq(sim_strike_cue(w, 0, &c, err, sizeof err), SIM_OK, "%s", err);
        sim_ball_info o = sim_ball(w, 0);
        double a = as[k], b = bs[k];
        double u = (1 + e) * V0 / (1 + m / M + 2.5 * (a * a + b * b));
        double alpha = -atan(2.5 * a * sqrt(1 - a * a) / (1 + m / me + 2.5 * (1 - a * a)));
        cr_assert_float_eq(o.v.x, u * cos(alpha), 1e-12, "k %d: vx %.17g", k, o.v.x);
        cr_assert_float_eq(o.v.y, u * sin(alpha), 1e-12, "k %d: vy %.17g", k, o.v.y);
        cr_assert_float_eq(o.w.x, 0.0, 1e-9);
        cr_assert_float_eq(o.w.y, 2.5 * u * b / T_R, 1e-9, "k %d: wy %.17g", k, o.w.y);
        cr_assert_float_eq(o.w.z, -2.5 * u * a / T_R, 1e-9, "k %d: wz %.17g", k, o.w.z);
        sim_destroy(w);
    }
}

/* The published sizes: a centre-ball hit leaves at (1 + e)/(1 + m/M) V0; b = 2/5 rolls at once
 * (w_y = v/R); squirt at half a tip of side (here at a = 0.5, the miscue limit, with pooltool's end mass m/30: 1.89 deg) of a
 * standard shaft is a degree or two (Alciatore: about 1.8 deg at half a tip with a standard shaft);
 * left english (a > 0) clockwise from above (w_z < 0) and squirted to the right (v_y < 0). */
Test(sim_cue, natural_roll_and_signs)
{
    char err[256];
    sim_world *w = one_ball();
    scene_cue c = cue(3.0, 0.0, 0.0, 0.0, 0.4);
    cr_assert_eq(sim_strike_cue(w, 0, &c, err, sizeof err), SIM_OK, "%s", err);
    sim_ball_info o = sim_ball(w, 0);
    cr_assert_float_eq(o.w.y * T_R, o.v.x, 1e-12, "natural roll: w_y R %.17g, v %.17g", o.w.y * T_R, o.v.x);
    sim_destroy(w);
    w = one_ball();
    c = cue(3.0, 90.0, 0.0, 0.5, 0.0); /* towards +y, left english at the miscue limit */
    cr_assert_eq(sim_strike_cue(w, 0, &c, err, sizeof err), SIM_OK, "%s", err);
    o = sim_ball(w, 0);
    double squirt = atan2(o.v.y, o.v.x) - PI / 2;
    cr_assert_lt(o.w.z, 0.0, "left english spins clockwise: w_z %g", o.w.z);
    cr_assert_lt(squirt, 0.0, "left english squirts right (clockwise): %g deg", squirt * 180 / PI);
    cr_assert(fabs(squirt) * 180 / PI > 1.0 && fabs(squirt) * 180 / PI < 4.0, "squirt %g deg", squirt * 180 / PI);
    sim_destroy(w);
}

/* An elevated cue: the ball's centre takes J/m along the cue, the bed its downward part, so the
 * horizontal speed is u·cos θ, and |w| = |Q × J|/I = 5u/(2R)·sqrt(a² + b²) whatever θ. */
Test(sim_cue, elevated_strike_keeps_the_horizontal_part)
{
    const double m = 0.170097, M = 0.567, e = 0.75, V0 = 1.0, a = 0.2, b = -0.25, th = 12.0;
    sim_world *w = one_ball();
    scene_cue c = cue(V0, 30.0, th, a, b);
    char err[256];
    cr_assert_eq(sim_strike_cue(w, 0, &c, err, sizeof err), SIM_OK, "%s", err);
    sim_ball_info o = sim_ball(w, 0);
    double u = (1 + e) * V0 / (1 + m / M + 2.5 * (a * a + b * b));
    cr_assert_float_eq(hypot(o.v.x, o.v.y), u * cos(th * PI / 180), 1e-12);
    cr_assert_float_eq(v3_len(o.w), 2.5 * u / T_R * sqrt(a * a + b * b), 1e-9);
    sim_destroy(w);
}

/* What the model cannot take is bad input, with the reason. */
Test(sim_cue, the_models_limits_are_bad_input)
{
    char err[256];
    sim_world *w = one_ball();
    scene_cue c = cue(2.0, 0.0, 0.0, 0.4, 0.4); /* 0.57 R from the centre */
    cr_assert_eq(sim_strike_cue(w, 0, &c, err, sizeof err), SIM_BAD_INPUT);
    cr_assert(strstr(err, "miscue"), "%s", err);
    c = cue(5.0, 0.0, 45.0, 0.0, 0.0); /* a hop of (0.5·u sin 45°)²/2g, 289 mm */
    cr_assert_eq(sim_strike_cue(w, 0, &c, err, sizeof err), SIM_BAD_INPUT);
    cr_assert(strstr(err, "throw the ball") && strstr(err, "mm up"), "%s", err);
    c = cue(0.5, 0.0, 10.0, 0.0, 0.0); /* a slow elevated stroke hops less than the limit */
    cr_assert_eq(sim_strike_cue(w, 0, &c, err, sizeof err), SIM_OK, "%s", err);
    sim_destroy(w);
}
