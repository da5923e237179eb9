/* test_sim_break.c — invariants over many random breaks, keyframe rules on a break, the default
 * break against physics (strike energy, energy never rising, at rest on the table) and its
 * determinism. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim.h"
#include "test_sim_util.h"


typedef struct {
    double speed, aim, side, follow, elev, gap, jitter, cx, cy;
    uint64_t seed;
} break_params;

static break_params random_break(uint64_t *s)
{
    break_params p;
    p.speed = 16.0 * tu_rand(s);
    p.cx = -0.64 - 0.5 * tu_rand(s);
    p.cy = 0.5 * tu_rand(s) - 0.25;
    /* aim at the head ball, give or take a ball's width */
    p.aim = atan2(-p.cy + (2 * tu_rand(s) - 1) * 2 * T_R, 0.635 - p.cx);
    double r = 0.5 * sqrt(tu_rand(s)), a = 2 * PI * tu_rand(s);
    p.side = r * cos(a);
    p.follow = r * sin(a);
    p.elev = tu_rand(s) < 0.2 ? 0.5 * tu_rand(s) : 0.0;
    p.gap = tu_rand(s) < 0.5 ? 0.0 : 0.002 * tu_rand(s);
    p.jitter = tu_rand(s) < 0.5 ? 0.0 : 0.0005 * tu_rand(s);
    p.seed = (uint64_t)(tu_rand(s) * 1e9) + 1;
    return p;
}

static sim_world *make_break(const break_params *p, int keys)
{
    char err[256];
    sim_world_def def = sim_default_world_def();
    sim_ball_def b[16];
    def.nballs = tu_break_balls(&def.table, p->gap, p->jitter, p->seed, p->cx, p->cy, b);
    def.balls = b;
    def.record_keys = keys;
    def.record_events = keys;
    def.check_invariants = 1;
    sim_world *w = sim_create(&def, err, sizeof err);
    cr_assert_not_null(w, "%s", err);
    cr_assert_eq(sim_strike(w, 0, p->speed, p->aim, p->side, p->follow, p->elev, err, sizeof err), 0, "%s", err);
    return w;
}

static void check_world_now(sim_world *w, const char *what)
{
    int n = sim_ball_count(w);
    const table_geometry *g = sim_table(w);
    for (int i = 0; i < n; i++) {
        sim_ball_info a = sim_ball(w, i);
        cr_assert(isfinite(a.p.x) && isfinite(a.p.y) && isfinite(a.v.x) && isfinite(a.w.z), "%s: NaN", what);
        if (a.state == BS_STATE_POCKETED) continue;
        cr_assert(table_in_play(g, a.p, 1e-6), "%s: ball %d off the table at (%g, %g)", what, a.number, a.p.x, a.p.y);
        for (int j = 0; j < i; j++) {
            sim_ball_info b = sim_ball(w, j);
            if (b.state == BS_STATE_POCKETED) continue;
            double d = hypot(a.p.x - b.p.x, a.p.y - b.p.y);
            cr_assert_geq(d, a.radius + b.radius - 1e-6, "%s: balls %d and %d overlap by %g m", what, a.number,
                          b.number, a.radius + b.radius - d);
        }
    }
}

Test(sim_break, invariants_over_random_breaks, .timeout = 120)
{
    int nbreaks = tu_asan() ? 300 : 3000;
    uint64_t s = 2024;
    long events = 0, pocketed = 0;
    for (int k = 0; k < nbreaks; k++) {
        break_params p = random_break(&s);
        sim_world *w = make_break(&p, 0);
        char what[160];
        snprintf(what, sizeof what, "break %d (speed %.3f, gap %.4g, jitter %.4g)", k, p.speed, p.gap, p.jitter);
        if (k % 50 == 0) { /* also look between events: every 2 ms of the first 3 s */
            for (double t = 0.002; t < 3.0 && !sim_at_rest(w); t += 0.002) {
                cr_assert_eq(sim_run(w, t), SIM_OK, "%s", what);
                check_world_now(w, what);
            }
        }
        cr_assert_eq(sim_run(w, 300.0), SIM_OK, "%s: event cap", what);
        sim_stats st = sim_get_stats(w);
        cr_assert_eq(st.invariant_failures, 0, "%s: %ld invariant failures (max overlap %g m)", what,
                     st.invariant_failures, st.max_overlap);
        cr_assert_eq(st.energy_increases, 0, "%s: a collision added energy", what);
        cr_assert(sim_at_rest(w), "%s: not at rest after 300 s", what);
        check_world_now(w, what);
        events += st.events;
        pocketed += st.pocketed;
        sim_destroy(w);
    }
    cr_log_info("%d breaks, %ld events, %ld balls pocketed", nbreaks, events, pocketed);
    cr_assert_gt(pocketed, nbreaks / 4); /* balls do fall (the pockets work) */
}

Test(sim_break, keys_of_a_break_follow_the_rules)
{
    break_params p = {.speed = 11.0, .aim = 0.0, .cx = -0.9, .cy = 0.0, .gap = 0.0, .seed = 1};
    sim_world *w = make_break(&p, 1);
    sim_run(w, 60.0);
    cr_assert(sim_at_rest(w));
    int pocketed = 0;
    for (int i = 0; i < sim_ball_count(w); i++) {
        long n;
        const scene_key *k = sim_keys(w, i, &n);
        cr_assert_geq(n, 1);
        for (long m = 1; m < n; m++) {
            cr_assert_gt(k[m].t, k[m - 1].t, "ball %d key %ld", i, m);
            cr_assert_lt(q_angle_between(k[m - 1].q, k[m].q), 0.5 * PI, "ball %d key %ld", i, m);
            cr_assert_float_eq(k[m].q.w * k[m].q.w + k[m].q.x * k[m].q.x + k[m].q.y * k[m].q.y + k[m].q.z * k[m].q.z,
                               1.0, 1e-12);
        }
        if (sim_ball(w, i).state == BS_STATE_POCKETED) {
            pocketed++;
            cr_assert_float_eq(k[n - 1].p.z, -0.10, 1e-12, "a pocketed ball ends below the bed");
        } else {
            cr_assert_float_eq(k[n - 1].p.z, T_R, 0);
        }
    }
    /* every event of a ball has a key at its time */
    long ne;
    const bs_event *e = sim_events(w, &ne);
    for (long m = 0; m < ne; m++) {
        int idx = -1;
        for (int i = 0; i < sim_ball_count(w); i++)
            if (sim_ball(w, i).number == e[m].a) idx = i;
        long n;
        const scene_key *k = sim_keys(w, idx, &n);
        int found = 0;
        for (long q = 0; q < n && !found; q++) found = k[q].t == e[m].t;
        cr_assert(found, "event %ld (%s at %.17g) has no key", m, traj_event_name(e[m].type), e[m].t);
    }
    sim_destroy(w);
}

Test(sim_break, cloth_table_has_no_cushion_or_pocket_events)
{
    char err[256];
    sim_world_def def = sim_default_world_def();
    sim_ball_def b[16];
    def.nballs = tu_break_balls(&def.table, 0.0, 0.0, 1, -0.9, 0.0, b);
    def.table.kind = SCENE_TABLE_CLOTH;
    def.balls = b;
    sim_world *w = sim_create(&def, err, sizeof err);
    sim_strike(w, 0, 11.0, 0.0, 0.0, 0.0, 0.0, err, sizeof err);
    sim_run(w, 100.0);
    sim_stats st = sim_get_stats(w);
    cr_assert_eq(st.cushion_hits, 0);
    cr_assert_eq(st.pocketed, 0);
    cr_assert_gt(st.collisions, 15);
    cr_assert(sim_at_rest(w));
    sim_destroy(w);
}

Test(sim_break, newtons_cradle_passes_the_speed_along)
{
    /* five frozen balls in a line, hit head-on, e = 1, no friction anywhere: the last ball leaves
     * with the cue ball's speed and every other ball is at rest (a chain of τ = 0 collisions) */
    scene_physics ph = tu_physics_frictionless(1.0, 0.0); /* e = 1, no friction anywhere */
    sim_ball_def b[6];
    b[0] = tu_ball(0, -0.5, 0.0);
    b[0].v = v3(2.0, 0, 0);
    for (int i = 1; i < 6; i++) b[i] = tu_ball(i, 2 * T_R * (i - 1), 0.0);
    sim_world *w = tu_cloth_world(b, 6, &ph);
    sim_run(w, 1.0);
    cr_assert_eq(sim_get_stats(w).collisions, 5);
    for (int i = 0; i < 5; i++) cr_assert_float_eq(sim_ball(w, i).v.x, 0.0, 1e-12, "ball %d", i);
    cr_assert_float_eq(sim_ball(w, 5).v.x, 2.0, 1e-12);
    sim_destroy(w);
}

static double kinetic_energy_in_play(const sim_world *w, double m)
{
    double e = 0.0;
    for (int i = 0; i < sim_ball_count(w); i++) {
        sim_ball_info b = sim_ball(w, i);
        if (b.state == BS_STATE_POCKETED) continue; /* out of play (and falling: gravity's work is not ours) */
        e += 0.5 * m * v3_dot(b.v, b.v) + 0.2 * m * b.radius * b.radius * v3_dot(b.w, b.w);
    }
    return e;
}

/* The default break (the set-up of scenes/break.yaml: cue ball at (−0.9, 0), 11 m/s at the head
 * ball, centre hit) against physics: right after the strike the kinetic energy is that of the cue
 * strike's closed form (docs/physics.md: v = J/m, w = Q × J/I with Q = −R·d for a centre hit, so no
 * spin: ½ m v² exactly); from there the kinetic energy of the balls in play never rises (cloth
 * friction, rolling resistance, spin decay and every collision only dissipate), sampled every 5 ms
 * and at every event (the energy_increases counter); after 60 s every ball rests, on the table or
 * in a pocket, and no invariant failed. Determinism: the same bits with or without recorded keys
 * and events, and when the run is stopped at every sample time. */
Test(sim_break, default_break_is_physical_and_deterministic)
{
    break_params p = {.speed = 11.0, .aim = 0.0, .cx = -0.9, .cy = 0.0, .gap = 0.0, .seed = 1};
    const double m = sim_default_world_def().physics.mass;
    uint64_t h[3];
    for (int k = 0; k < 3; k++) {
        sim_world *w = make_break(&p, k == 1);
        if (k == 2) {
            sim_ball_info c = sim_ball(w, 0);
            cr_assert_float_eq(c.v.x, 11.0, 1e-15);
            cr_assert_float_eq(c.v.y, 0.0, 1e-15);
            cr_assert_float_eq(v3_len(c.w), 0.0, 1e-12, "a centre hit gives no spin");
            double e0 = kinetic_energy_in_play(w, m);
            cr_assert_float_eq(e0, 0.5 * m * 11.0 * 11.0, 1e-12 * e0, "after the strike %.17g J", e0);
            long samples = 0;
            for (double t = 0.005; t <= 60.0 + 1e-9; t += 0.005) {
                cr_assert_eq(sim_run(w, t), SIM_OK);
                double e1 = kinetic_energy_in_play(w, m);
                cr_assert_leq(e1, e0 * (1 + 1e-12) + 1e-15, "the kinetic energy rose at t = %.3f s: %.17g > %.17g J", t,
                              e1, e0);
                e0 = e1;
                samples++;
            }
            cr_assert_eq(e0, 0.0, "still %g J in play at 60 s", e0);
            cr_assert_gt(samples, 11000);
        } else {
            cr_assert_eq(sim_run(w, 60.0), SIM_OK);
        }
        sim_stats st = sim_get_stats(w);
        cr_assert(sim_at_rest(w), "run %d: not at rest after 60 s", k);
        cr_assert_eq(st.invariant_failures, 0, "run %d: %ld invariant failures (max overlap %g m)", k,
                     st.invariant_failures, st.max_overlap);
        cr_assert_eq(st.energy_increases, 0, "run %d: a collision added energy", k);
        cr_assert_gt(st.collisions, 15, "run %d: the rack did not open", k);
        check_world_now(w, "the default break at 60 s");
        h[k] = sim_state_hash(w);
        sim_destroy(w);
    }
    cr_assert_eq(h[0], h[1], "recording keys and events must not change the physics");
    cr_assert_eq(h[0], h[2], "stopping at intermediate times must not change the physics");
}

Test(sim_break, break_scene_loads_and_matches_the_c_set_up)
{
    const char *top = getenv("BREAKSHOT_TOP");
    char path[1024], err[1024];
    snprintf(path, sizeof path, "%s/scenes/break.yaml", top ? top : ".");
    scene s;
    cr_assert_eq(scene_load(path, &s, err, sizeof err), 0, "%s", err);
    sim_world *w = NULL;
    sim_status st = sim_run_scene(&s, SIM_INTEGRATOR_EVENT, 0.0, -1.0, -1.0, &w, err, sizeof err);
    cr_assert_eq(st, SIM_OK, "%s", err);
    cr_assert(sim_at_rest(w));
    break_params p = {.speed = 11.0, .aim = 0.0, .cx = -0.9, .cy = 0.0, .gap = 0.0, .seed = 1};
    sim_world *c = make_break(&p, 0);
    sim_run(c, 60.0);
    cr_assert_eq(sim_state_hash(w), sim_state_hash(c), "scenes/break.yaml and the C break differ");
    sim_destroy(c);
    sim_destroy(w);
    scene_free(&s);
}

Test(sim_break, study_job_895533_ends_without_the_event_cap)
{
    /* job 895533 of studies/random-breaks.yaml (seed 1): the cue ball ends up at the foot rail
     * with backspin that the cloth turns into a push against the rail; its rebounds became a
     * geometric series (0.57-0.83 s) and then, fed by the 1 pm separation of every contact, one
     * contact every 3 µs, until the event cap of 180000 events at 1.347 s. With the resting
     * contact (docs/physics.md, "Resting on a cushion") the break ends at rest like the others
     * (the largest of the first 10^4 jobs of that study has 462 events). */
    const char *top = getenv("BREAKSHOT_TOP");
    char path[1024], err[1024];
    snprintf(path, sizeof path, "%s/scenes/break.yaml", top ? top : ".");
    FILE *fp = fopen(path, "rb");
    cr_assert_not_null(fp, "%s", path);
    static char text[1 << 16];
    size_t len = fread(text, 1, sizeof text, fp);
    fclose(fp);
    scene_base *base = NULL;
    cr_assert_eq(scene_base_load(text, len, path, &base, err, sizeof err), 0, "%s", err);
    const char *keys[] = {"sim.until", "balls.0.at.0", "balls.0.at.1", "shot.speed", "shot.aim", "shot.side",
                          "shot.follow", "shot.elevation", "rack.gap", "rack.jitter", "rack.seed",
                          "physics.ball_friction", "physics.cushion_model"};
    /* the job ran with the constant ball friction and Han's cushion of its time: those models
     * reproduce its push into the rail (with the speed-dependent friction or Mathavan's cushion
     * the balls take other paths) */
    const char *vals[] = {"300", "-1.121126574564955", "-0.03456094435925176", "10.085197967179285",
                          "3.0103672610166976", "0.12602215274869916", "0.3278454330899009", "0", "0", "0", "2",
                          "constant", "han"};
    scene s;
    cr_assert_eq(scene_base_apply(base, 13, keys, vals, "job 895533", &s, err, sizeof err), 0, "%s", err);
    sim_world *w = NULL;
    sim_status st = sim_run_scene(&s, SIM_INTEGRATOR_EVENT, 0.0, -1.0, -1.0, &w, err, sizeof err);
    cr_assert_not_null(w);
    sim_stats ss = sim_get_stats(w);
    cr_assert_eq(st, SIM_OK, "status %d after %ld events at t = %.9g s", st, ss.events, sim_time(w));
    cr_assert(sim_at_rest(w));
    cr_assert_lt(ss.events, 1000, "%ld events", ss.events);
    cr_assert_geq(ss.cushion_rests, 1);
    check_world_now(w, "job 895533 at rest");
    sim_destroy(w);
    scene_free(&s);
    scene_base_free(base);
}

/* A run's results as bytes: every logged event (time, type, balls), every key of every ball and
 * the final state; two runs give the same bits iff these match. */
static void same_run_bits(sim_world *a, sim_world *b, const char *what)
{
    long na, nb;
    const bs_event *ea = sim_events(a, &na), *eb = sim_events(b, &nb);
    cr_assert_eq(na, nb, "%s: %ld events against %ld", what, na, nb);
    for (long m = 0; m < na; m++)
        cr_assert(memcmp(&ea[m].t, &eb[m].t, sizeof ea[m].t) == 0 && ea[m].type == eb[m].type && ea[m].a == eb[m].a &&
                      ea[m].b == eb[m].b,
                  "%s: event %ld differs (%.17g %d %d %d against %.17g %d %d %d)", what, m, ea[m].t, ea[m].type,
                  ea[m].a, ea[m].b, eb[m].t, eb[m].type, eb[m].a, eb[m].b);
    for (int i = 0; i < sim_ball_count(a); i++) {
        long ka, kb;
        const scene_key *qa = sim_keys(a, i, &ka), *qb = sim_keys(b, i, &kb);
        cr_assert(ka == kb && memcmp(qa, qb, (size_t)ka * sizeof *qa) == 0, "%s: the keys of ball %d differ", what, i);
    }
    cr_assert_eq(sim_state_hash(a), sim_state_hash(b), "%s: final states differ", what);
}

/* The cell lists (world.c) decide only when a pair is predicted, never what: a world with them
 * gives the bits of the same world with every pair predicted at every change (the independent,
 * plain O(n) computation). Many balls spread over a cloth that they leave (crossings far out),
 * a dense crowd on a large pool table (cushions, groups), and random breaks with cells forced on. */
Test(sim_break, cell_lists_give_the_bits_of_every_pair_predicted, .timeout = 120)
{
    for (int c = 0; c < 2; c++) {
        int n = c == 0 ? 400 : 300;
        double L = c == 0 ? 12.7 : 8.0, W = c == 0 ? 6.35 : 4.0;
        sim_ball_def *bd = calloc((size_t)n, sizeof *bd);
        int cols = (int)ceil(sqrt(2.0 * n)), rows = (n + cols - 1) / cols;
        double dx = (L - 0.4) / cols, dy = (W - 0.4) / rows;
        uint64_t s = 11 + (uint64_t)c;
        for (int i = 0; i < n; i++) {
            double sp = 3.0 * tu_rand(&s), an = 2 * PI * tu_rand(&s);
            bd[i] = tu_ball(i % 16, -0.5 * L + 0.2 + (i % cols + 0.5) * dx, -0.5 * W + 0.2 + (i / cols + 0.5) * dy);
            bd[i].v = v3(sp * cos(an), sp * sin(an), 0.0);
        }
        sim_world *w[2];
        for (int g = 0; g < 2; g++) {
            char err[256];
            sim_world_def def = sim_default_world_def();
            if (c == 0) {
                def.table.kind = SCENE_TABLE_CLOTH; /* (unbounded: the table's size does not matter) */
            } else {
                def.table.length = L;
                def.table.width = W;
            }
            def.nballs = n;
            def.balls = bd;
            def.check_invariants = 1;
            def.cell_lists = g == 0 ? 1 : -1;
            w[g] = sim_create(&def, err, sizeof err);
            cr_assert_not_null(w[g], "%s", err);
            cr_assert_eq(sim_run(w[g], 600.0), SIM_OK);
            cr_assert_eq(sim_get_stats(w[g]).invariant_failures, 0);
        }
        cr_assert_gt(sim_get_stats(w[0]).collisions, n / 4, "the balls meet");
        same_run_bits(w[0], w[1], c == 0 ? "cloth" : "pool table");
        sim_destroy(w[0]);
        sim_destroy(w[1]);
        free(bd);
    }
    uint64_t s = 77;
    for (int k = 0; k < 200; k++) {
        break_params p = random_break(&s);
        sim_world *w[2];
        for (int g = 0; g < 2; g++) {
            char err[256];
            sim_world_def def = sim_default_world_def();
            sim_ball_def b[16];
            def.nballs = tu_break_balls(&def.table, p.gap, p.jitter, p.seed, p.cx, p.cy, b);
            def.balls = b;
            def.cell_lists = g == 0 ? 1 : -1;
            w[g] = sim_create(&def, err, sizeof err);
            cr_assert_not_null(w[g], "%s", err);
            sim_strike(w[g], 0, p.speed, p.aim, p.side, p.follow, p.elev, err, sizeof err);
            sim_run(w[g], 300.0);
        }
        char what[64];
        snprintf(what, sizeof what, "break %d", k);
        same_run_bits(w[0], w[1], what);
        sim_destroy(w[0]);
        sim_destroy(w[1]);
    }
}
