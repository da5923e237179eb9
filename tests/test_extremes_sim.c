/* test_extremes_sim.c — the physics at the extremes: speeds from 0 to 30 m/s, exactly touching
 * balls, grazing contacts 1e-12 m either side of touching, simultaneous collisions, a ball frozen
 * to a cushion, and time running on long after everything has stopped.
 *
 * What the physics engineer's tests already cover is not repeated here (tests/test_sim_*.c: the
 * closed forms, a 5-ball frictionless cradle, random-break invariants, the cloth table's lack of
 * cushion events, determinism). Every case asserts its limit: the closed-form distance, no event
 * where nothing can happen, symmetry where the set-up is symmetric, and the world invariants
 * (sim_world_def.check_invariants: no NaN, no overlap deeper than 1 µm, no ball off the table,
 * no collision that raises the kinetic energy).
 */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"
#include "testutil.h"

#define R SCENE_BALL_RADIUS

static sim_ball_def ball_at(int number, double x, double y)
{
    return (sim_ball_def){.number = number, .radius = R, .p = {x, y, R}, .q = {1, 0, 0, 0}};
}

static sim_world *world(sim_ball_def *b, int n, scene_table_kind kind, const scene_physics *ph)
{
    char err[512];
    sim_world_def def = sim_default_world_def();
    def.table.kind = kind;
    if (ph) def.physics = *ph;
    def.nballs = n;
    def.balls = b;
    def.check_invariants = 1;
    sim_world *w = sim_create(&def, err, sizeof err);
    cr_assert(w, "sim_create: %s", err);
    return w;
}

static void expect_invariants(const sim_world *w, const char *what)
{
    sim_stats st = sim_get_stats(w);
    cr_expect_eq(st.invariant_failures, 0, "%s: %ld invariant failures (max overlap %g m)", what,
                 st.invariant_failures, st.max_overlap);
    cr_expect_eq(st.energy_increases, 0, "%s: %ld collisions raised the kinetic energy", what, st.energy_increases);
    cr_expect(st.max_overlap <= 1e-6, "%s: overlap %g m", what, st.max_overlap);
    for (int i = 0; i < sim_ball_count(w); i++) {
        sim_ball_info b = sim_ball(w, i);
        cr_expect(isfinite(b.p.x) && isfinite(b.p.y) && isfinite(b.p.z) && isfinite(b.v.x) && isfinite(b.v.y) &&
                      isfinite(b.w.x) && isfinite(b.w.y) && isfinite(b.w.z),
                  "%s: ball %d is not finite", what, b.number);
    }
}

/* ---- cue speeds --------------------------------------------------------------------------------- */

/* Speed 0: the strike is the only event, nothing moves, ever. */
Test(extremes_speed, cue_speed_zero_moves_nothing)
{
    sim_ball_def b[2] = {ball_at(0, -0.5, 0.0), ball_at(1, 0.3, 0.0)};
    sim_world *w = world(b, 2, SCENE_TABLE_POOL, NULL);
    char err[256];
    cr_assert_eq(sim_strike(w, 0, 0.0, 0.0, 0.0, 0.0, 0.0, err, sizeof err), 0, "%s", err);
    cr_expect_eq(sim_run(w, 60.0), SIM_OK);
    cr_expect(sim_get_stats(w).events <= 1, "%ld events", sim_get_stats(w).events);
    cr_expect(sim_at_rest(w));
    cr_expect(sim_ball(w, 0).p.x == -0.5 && sim_ball(w, 0).p.y == 0.0, "the cue ball moved to (%.17g, %.17g)",
              sim_ball(w, 0).p.x, sim_ball(w, 0).p.y);
    expect_invariants(w, "speed 0");
    sim_destroy(w);
}

/* 1e-6 m/s, a stun shot: it slides 12 v0^2 / (49 mu_s g), then rolls at 5/7 v0 for
 * (5/7 v0)^2 / (2 mu_r g): 2.7e-12 m in all, to 1e-3 relative. Nothing underflows to a NaN and
 * the whole shot takes a handful of events. */
Test(extremes_speed, cue_speed_1e_6_travels_the_closed_form_distance)
{
    sim_ball_def b[1] = {ball_at(0, -0.5, 0.1)};
    sim_world *w = world(b, 1, SCENE_TABLE_POOL, NULL);
    scene_physics ph;
    sim_default_physics(&ph);
    char err[256];
    const double v0 = 1e-6;
    cr_assert_eq(sim_strike(w, 0, v0, 0.0, 0.0, 0.0, 0.0, err, sizeof err), 0, "%s", err);
    cr_expect_eq(sim_run(w, 10.0), SIM_OK);
    cr_expect(sim_at_rest(w));
    double v1 = 5.0 / 7.0 * v0;
    double want = 12.0 * v0 * v0 / (49.0 * ph.mu_slide * ph.g) + v1 * v1 / (2.0 * ph.mu_roll * ph.g);
    double got = sim_ball(w, 0).p.x + 0.5;
    cr_expect(fabs(got - want) <= 1e-3 * want + 1e-16, "travelled %.6g m, closed form %.6g m", got, want);
    cr_expect(fabs(sim_ball(w, 0).p.y - 0.1) < 1e-15);
    cr_expect(sim_get_stats(w).events <= 4, "%ld events for a 1e-6 m/s shot", sim_get_stats(w).events);
    expect_invariants(w, "speed 1e-6");
    sim_destroy(w);
}

/* 30 m/s (twice an extreme break) into a frozen rack: every invariant holds, every ball ends at
 * rest or in a pocket, no event cap. */
Test(extremes_speed, break_at_30_m_per_s)
{
    scene_table t;
    scene s;
    scene_defaults(&s);
    t = s.table;
    scene_rack r = {.kind = SCENE_RACK_EIGHT, .spot_x = 0.25 * t.length, .gap = 0.0};
    int nums[16];
    vec3 c[16];
    int n = table_rack_positions(&t, &r, R, nums, c);
    cr_assert_eq(n, 15);
    sim_ball_def b[16];
    b[0] = ball_at(0, -0.9, 0.0);
    for (int i = 0; i < n; i++) b[i + 1] = ball_at(nums[i], c[i].x, c[i].y);
    for (int k = 0; k < 3; k++) {
        sim_world *w = world(b, 16, SCENE_TABLE_POOL, NULL);
        char err[256];
        const double aims[3] = {0.0, 0.01, -0.03}; /* radians: straight, and slightly off */
        cr_assert_eq(sim_strike(w, 0, 30.0, aims[k], 0.0, 0.0, 0.0, err, sizeof err), 0, "%s", err);
        cr_expect_eq(sim_run(w, 120.0), SIM_OK, "aim %g: the event cap stopped it", aims[k]);
        cr_expect(sim_at_rest(w), "aim %g: not at rest after 120 s", aims[k]);
        expect_invariants(w, "30 m/s break");
        for (int i = 0; i < 16; i++) {
            sim_ball_info bi = sim_ball(w, i);
            cr_expect(bi.state == BS_STATE_POCKETED || table_inside(sim_table(w), bi.p, 1e-6), "ball %d left the table",
                      bi.number);
        }
        sim_destroy(w);
    }
}

/* ---- touching ----------------------------------------------------------------------------------- */

/* A frozen rack (every neighbour exactly 2R apart) that nobody strikes: touching balls at rest must
 * never produce a collision (the degenerate quartic at t = 0, a known hard case of event-based simulators, docs/physics.md). */
Test(extremes_touching, frozen_rack_at_rest_has_no_events)
{
    scene s;
    scene_defaults(&s);
    scene_rack r = {.kind = SCENE_RACK_EIGHT, .spot_x = 0.25 * s.table.length, .gap = 0.0};
    int nums[16];
    vec3 c[16];
    int n = table_rack_positions(&s.table, &r, R, nums, c);
    sim_ball_def b[16];
    for (int i = 0; i < n; i++) b[i] = ball_at(nums[i], c[i].x, c[i].y);
    sim_world *w = world(b, n, SCENE_TABLE_POOL, NULL);
    cr_expect_eq(sim_run(w, 60.0), SIM_OK);
    cr_expect_eq(sim_get_stats(w).events, 0, "%ld events in a rack at rest", sim_get_stats(w).events);
    for (int i = 0; i < n; i++) cr_expect(sim_ball(w, i).p.x == c[i].x && sim_ball(w, i).p.y == c[i].y);
    sim_destroy(w);
}

/* Grazing: the cue ball runs along x past a ball whose centre is 2R + 1e-12 m off its line
 * (a miss by a picometre) or 2R - 1e-12 m (a touch by one). The miss is no collision and leaves the
 * ball exactly where it was; the touch is at most one collision that moves it at ~1e-5 m/s
 * (the normal makes an angle of 90° - 6e-6 rad with the motion), by ~4e-10 m in all; both keep
 * every invariant. */
Test(extremes_touching, grazing_at_2r_plus_minus_1e_12)
{
    const double off[3] = {2 * R + 1e-12, 2 * R, 2 * R - 1e-12};
    for (int k = 0; k < 3; k++) {
        sim_ball_def b[2] = {ball_at(0, -0.5, 0.0), ball_at(1, 0.0, off[k])};
        b[0].v = v3(2.0, 0, 0);
        b[0].w = v3(0, 2.0 / R, 0); /* rolling: no slide to change the path */
        sim_world *w = world(b, 2, SCENE_TABLE_CLOTH, NULL);
        cr_expect_eq(sim_run(w, 60.0), SIM_OK);
        long coll = sim_get_stats(w).collisions;
        sim_ball_info o = sim_ball(w, 1);
        double moved = hypot(o.p.x, o.p.y - off[k]);
        if (k == 0) {
            cr_expect_eq(coll, 0, "a miss by 1e-12 m gave %ld collisions", coll);
            cr_expect(moved == 0.0, "the missed ball moved %g m", moved);
        } else {
            cr_expect(coll <= 1, "offset 2R%s: %ld collisions", k == 1 ? "" : " - 1e-12", coll);
            /* the touch by 1e-12 m: the normal makes 90° − δ with the motion, sin δ =
             * sqrt(1 − (1 − 1e-12/2R)²) = 5.9e-6, so the normal speed is 2 m/s·5.9e-6 = 1.18e-5 m/s and
             * the ball leaves at (1 + e)/2 of it, 1.15e-5 m/s (friction adds μ = 6 % across): it
             * slides 12 v²/(49 μs g) = 1.6e-11 m and rolls (5/7 v)²/(2 μr g) = 3.4e-10 m, ~3.6e-10 m
             * in all. Exactly touching (offset 2R) the normal speed is 0: at most the 0.5 pm that
             * moves touching balls apart to 1 pm. Both within 1e-9 m; the touch moves it > 1e-10 m. */
            cr_expect(moved < 1e-9, "offset %d: the grazed ball moved %g m", k, moved);
            if (k == 2) cr_expect(moved > 1e-10, "the touch by 1e-12 m moved the ball only %g m", moved);
        }
        /* the cue ball's path turns by at most the contact angle's cosine, ~6e-6 rad (over the
         * 20 m it rolls on the endless cloth: ~1e-4 m) */
        sim_ball_info cb = sim_ball(w, 0);
        double turn = fabs(cb.p.y) / (cb.p.x + 0.5);
        cr_expect(k == 0 ? cb.p.y == 0.0 : turn < 2e-5, "offset %d: the cue ball turned by %g rad (y = %g m)", k, turn,
                  cb.p.y);
        expect_invariants(w, "grazing");
        sim_destroy(w);
    }
}

/* ---- simultaneous collisions ----------------------------------------------------------------- */

/* A 7-ball Newton's cradle with the real physics (cloth friction, e = 0.95, ball friction): the
 * chain of touching collisions passes the momentum along, nobody leaves the line, nobody overtakes
 * the ball in front, the last ball goes furthest, and the run is the same twice (bit for bit). */
Test(extremes_simultaneous, seven_ball_newtons_cradle)
{
    uint64_t hash[2];
    for (int run = 0; run < 2; run++) {
        sim_ball_def b[8];
        b[0] = ball_at(0, -0.6, 0.0);
        for (int i = 1; i < 8; i++) b[i] = ball_at(i, -0.2 + 2 * R * (i - 1), 0.0);
        sim_world *w = world(b, 8, SCENE_TABLE_CLOTH, NULL);
        char err[256];
        cr_assert_eq(sim_strike(w, 0, 2.0, 0.0, 0.0, 0.0, 0.0, err, sizeof err), 0, "%s", err);
        cr_expect_eq(sim_run(w, 60.0), SIM_OK);
        cr_expect(sim_at_rest(w));
        expect_invariants(w, "7-ball cradle");
        cr_expect(sim_get_stats(w).collisions >= 7, "%ld collisions", sim_get_stats(w).collisions);
        for (int i = 0; i < 8; i++) cr_expect(fabs(sim_ball(w, i).p.y) < 1e-9, "ball %d left the line", i);
        for (int i = 1; i < 8; i++)
            cr_expect(sim_ball(w, i).p.x >= sim_ball(w, i - 1).p.x + 2 * R - 1e-6, "ball %d passed ball %d", i - 1, i);
        double far7 = sim_ball(w, 7).p.x - b[7].p.x;
        for (int i = 1; i < 7; i++)
            cr_expect(far7 > sim_ball(w, i).p.x - b[i].p.x, "ball %d went further than the last ball", i);
        hash[run] = sim_state_hash(w);
        sim_destroy(w);
    }
    cr_expect_eq(hash[0], hash[1]);
}

/* A ball striking two touching balls symmetrically: the cue ball on y = 0 hits the pair at (0, +R)
 * and (0, -R) at the same instant. Both with and without ball-ball friction the run must keep
 * every invariant and end at rest. */
static void symmetric_strike(int friction, sim_ball_info out[3])
{
    scene_physics ph;
    sim_default_physics(&ph);
    if (!friction) ph.mu_ball = 0.0, ph.ball_friction = SCENE_BALL_FRICTION_CONSTANT;
    sim_ball_def b[3] = {ball_at(0, -0.5, 0.0), ball_at(1, 0.0, R), ball_at(2, 0.0, -R)};
    sim_world *w = world(b, 3, SCENE_TABLE_CLOTH, &ph);
    char err[256];
    cr_assert_eq(sim_strike(w, 0, 2.0, 0.0, 0.0, 0.0, 0.0, err, sizeof err), 0, "%s", err);
    cr_expect_eq(sim_run(w, 60.0), SIM_OK);
    cr_expect(sim_at_rest(w));
    expect_invariants(w, "two touching balls");
    for (int i = 0; i < 3; i++) out[i] = sim_ball(w, i);
    sim_destroy(w);
}

Test(extremes_simultaneous, ball_striking_two_touching_balls_keeps_the_invariants)
{
    sim_ball_info r[3];
    for (int fr = 0; fr < 2; fr++) {
        symmetric_strike(fr, r);
        cr_expect(r[1].p.y > R && r[2].p.y < -R, "friction %d: the struck balls did not spread", fr);
    }
}

/* The set-up is mirror-symmetric about y = 0, so the outcome must be too: the struck balls mirror
 * images (y1 = -y2, x1 = x2, to 1 µm) and the cue ball still on y = 0. (Resolving the two contacts
 * one after the other, as the engine once did, left the cue ball 0.35-0.43 m off the line; they
 * are now solved jointly.) */
Test(extremes_simultaneous, ball_striking_two_touching_balls_symmetrically)
{
    sim_ball_info r[3];
    for (int fr = 0; fr < 2; fr++) {
        symmetric_strike(fr, r);
        cr_expect(fabs(r[0].p.y) < 1e-6, "friction %d: the cue ball ended at y = %g", fr, r[0].p.y);
        cr_expect(fabs(r[1].p.y + r[2].p.y) < 1e-6 && fabs(r[1].p.x - r[2].p.x) < 1e-6,
                  "friction %d: struck balls at (%g, %g) and (%g, %g), not mirror images", fr, r[1].p.x, r[1].p.y,
                  r[2].p.x, r[2].p.y);
    }
}

/* ---- a ball frozen to a cushion ----------------------------------------------------------------- */

/* Centre distance from the nose line at contact (Han 2005 geometry, as sim/world.c): R cos θ with
 * sin θ = (h - R) / R for a nose at height h. */
static double frozen_offset(void)
{
    scene s;
    scene_defaults(&s);
    double sn = (s.table.cushion_height - R) / R;
    return R * sqrt(1.0 - sn * sn);
}

/* A ball exactly touching the foot cushion: at rest it has no event; rolling along the cushion it
 * has no cushion event and keeps its distance; driven into the cushion by another ball it
 * rebounds with every invariant kept. */
Test(extremes_cushion, ball_frozen_to_a_cushion)
{
    scene s;
    scene_defaults(&s);
    double xf = 0.5 * s.table.length - frozen_offset();

    sim_ball_def a[1] = {ball_at(3, xf, -0.2)};
    sim_world *w = world(a, 1, SCENE_TABLE_POOL, NULL);
    cr_expect_eq(sim_run(w, 60.0), SIM_OK);
    cr_expect_eq(sim_get_stats(w).events, 0, "frozen at rest: %ld events", sim_get_stats(w).events);
    sim_destroy(w);

    w = world(a, 1, SCENE_TABLE_POOL, NULL);
    sim_set_motion(w, 0, v3(0, 0.3, 0), v3(-0.3 / R, 0, 0)); /* rolling along the cushion */
    cr_expect_eq(sim_run(w, 60.0), SIM_OK);
    cr_expect(sim_at_rest(w));
    cr_expect_eq(sim_get_stats(w).cushion_hits, 0, "rolling along the cushion: %ld cushion hits",
                 sim_get_stats(w).cushion_hits);
    cr_expect(fabs(sim_ball(w, 0).p.x - xf) < 1e-9, "drifted %g m off the cushion", sim_ball(w, 0).p.x - xf);
    cr_expect(sim_ball(w, 0).p.y > 0.2, "rolled only to y = %g", sim_ball(w, 0).p.y);
    expect_invariants(w, "rolling along a cushion");
    sim_destroy(w);

    sim_ball_def b[2] = {ball_at(0, xf - 0.5, -0.2), ball_at(3, xf, -0.2)};
    w = world(b, 2, SCENE_TABLE_POOL, NULL);
    char err[256];
    cr_assert_eq(sim_strike(w, 0, 2.0, 0.0, 0.0, 0.0, 0.0, err, sizeof err), 0, "%s", err);
    cr_expect_eq(sim_run(w, 60.0), SIM_OK);
    cr_expect(sim_at_rest(w));
    cr_expect(sim_get_stats(w).collisions >= 1 && sim_get_stats(w).cushion_hits >= 1, "%ld collisions, %ld cushion hits",
              sim_get_stats(w).collisions, sim_get_stats(w).cushion_hits);
    expect_invariants(w, "driven into the cushion");
    for (int i = 0; i < 2; i++) cr_expect(table_inside(sim_table(w), sim_ball(w, i).p, 1e-6));
    sim_destroy(w);
}

/* ---- time after rest ---------------------------------------------------------------------------- */

/* Once every ball rests, more simulated time is free: a break run to 60 s, 10^6 s, 10^12 s or
 * forever (INFINITY) has the same events, keys and polynomial solves and the same final state.
 * The work is counted, not timed (timings on a shared machine are noise; bench-model times it). */
Test(extremes_time, long_times_after_rest_cost_nothing)
{
    scene s;
    scene_defaults(&s);
    scene_rack r = {.kind = SCENE_RACK_EIGHT, .spot_x = 0.25 * s.table.length, .gap = 0.0};
    int nums[16];
    vec3 c[16];
    int n = table_rack_positions(&s.table, &r, R, nums, c);
    sim_ball_def b[16];
    b[0] = ball_at(0, -0.9, 0.0);
    for (int i = 0; i < n; i++) b[i + 1] = ball_at(nums[i], c[i].x, c[i].y);
    const double until[4] = {60.0, 1e6, 1e12, INFINITY};
    long events[4], keys[4], predictions[4];
    uint64_t hash[4];
    for (int k = 0; k < 4; k++) {
        sim_world *w = world(b, 16, SCENE_TABLE_POOL, NULL);
        char err[256];
        cr_assert_eq(sim_strike(w, 0, 11.0, 0.0, 0.0, 0.0, 0.0, err, sizeof err), 0, "%s", err);
        cr_expect_eq(sim_run(w, until[k]), SIM_OK);
        events[k] = sim_get_stats(w).events;
        predictions[k] = sim_get_stats(w).predictions;
        hash[k] = sim_state_hash(w);
        keys[k] = 0;
        for (int i = 0; i < 16; i++) {
            long nk;
            const scene_key *kk = sim_keys(w, i, &nk);
            keys[k] += nk;
            cr_expect(isfinite(kk[nk - 1].t) && kk[nk - 1].t <= 60.0, "until %g: ball %d's last key at %g s", until[k],
                      i, kk[nk - 1].t);
        }
        sim_destroy(w);
    }
    for (int k = 1; k < 4; k++) {
        cr_expect_eq(events[k], events[0], "until %g: %ld events, %ld to 60 s", until[k], events[k], events[0]);
        cr_expect_eq(keys[k], keys[0], "until %g: %ld keys, %ld to 60 s", until[k], keys[k], keys[0]);
        cr_expect_eq(hash[k], hash[0], "until %g: a different final state", until[k]);
        cr_expect_eq(predictions[k], predictions[0], "until %g: %ld polynomial solves, %ld to 60 s", until[k],
                     predictions[k], predictions[0]);
    }
}

/* The same through the program: `breakshot-sim --until` 60 s or 3600 s (the longest a scene may
 * ask for, SCENE_MAX_TIME) writes the same events. */
Test(extremes_time, breakshot_sim_until_does_not_add_events)
{
    char *dir = tu_tempdir(), *sim = tu_program("breakshot-sim"), *scene_path = tu_top("scenes/break.yaml");
    char cmd[4096];
    char *out[2];
    const char *until[2] = {"60", "3600"};
    for (int k = 0; k < 2; k++) {
        snprintf(cmd, sizeof cmd, "'%s' '%s' -o '%s/t%d.csv' --events '%s/e%d.csv' --until %s && cat '%s/e%d.csv'", sim,
                 scene_path, dir, k, dir, k, until[k], dir, k);
        cr_assert_eq(tu_run(cmd, &out[k]), 0, "%s", out[k]);
    }
    cr_expect_str_eq(out[0], out[1], "the event logs differ between --until 60 and 3600");
    free(out[0]);
    free(out[1]);
    free(dir);
    free(sim);
    free(scene_path);
}
