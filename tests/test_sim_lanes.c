/* test_sim_lanes.c — the pair bound test in lanes (detect.c, sim_pair_keep) against the exact
 * prediction it stands in front of: every pair whose contact sim_predict_pair_side finds is kept,
 * every pair dropped is one the exact prediction finds no contact for, the generic and the AVX2
 * lanes give the same bits, and the test does drop pairs (it is not trivially true). */
#include <criterion/criterion.h>
#include <math.h>

#include "internal.h"
#include "test_sim_util.h"

/* Breaks stopped at times along the way (balls sliding, rolling, at rest, pocketed): every ball
 * x against every other ball k at that instant. */
Test(sim_lanes, bound_lanes_keep_every_pair_the_exact_prediction_finds)
{
    long kept = 0, dropped = 0, contacts = 0, pocketed = 0;
    int avx2 = sim_lanes_avx2();
    for (int run = 0; run < 40; run++) {
        uint64_t s = 0x9E3779B97F4A7C15ull * ((uint64_t)run + 1u);
        sim_world_def def = sim_default_world_def();
        sim_ball_def b[16];
        double gap = run % 2 ? 0.0 : 0.002 * tu_rand(&s), jit = run % 3 ? 0.0 : 0.0005 * tu_rand(&s);
        def.nballs = tu_break_balls(&def.table, gap, jit, (uint64_t)run + 1, -0.64 - 0.5 * tu_rand(&s),
                                    0.5 * tu_rand(&s) - 0.25, b);
        def.balls = b;
        def.record_keys = def.record_events = 0;
        char err[256];
        sim_world *w = sim_create(&def, err, sizeof err);
        cr_assert(w, "%s", err);
        cr_assert(w->lanes.on);
        double speed = 2.0 + 14.0 * tu_rand(&s), aim = 0.1 * (2.0 * tu_rand(&s) - 1.0);
        cr_assert_eq(sim_strike(w, 0, speed, aim, 0.2 * tu_rand(&s), 0.2 * tu_rand(&s) - 0.1, 0.0, err, sizeof err), 0);
        for (int stop = 0; stop < 12; stop++) {
            sim_run(w, 0.02 + 0.25 * stop * stop * tu_rand(&s));
            double t = sim_time(w);
            for (int x = 0; x < w->n; x++) {
                sim_pair_side xs;
                sim_pair_side_make(w, x, t, &xs);
                if (xs.pocketed) {
                    pocketed++;
                    continue;
                }
                uint64_t keep = sim_pair_keep(w, &xs, t, 0);
                if (avx2) cr_assert_eq(sim_pair_keep(w, &xs, t, 1), keep, "the AVX2 lanes differ from the generic");
                cr_assert_eq(keep >> w->n, 0, "a padding row kept");
                for (int k = 0; k < w->n; k++) {
                    if (k == x) continue;
                    double tmax = w->own[x].t < w->own[k].t ? w->own[x].t : w->own[k].t;
                    double tp = sim_predict_pair_side(w, &xs, k, t, tmax);
                    int kk = (int)(keep >> k & 1);
                    if (tp < SIM_INF) {
                        contacts++;
                        cr_assert(kk, "run %d t %.6f: pair (%d, %d) has a contact at %.9f but was dropped", run, t, x,
                                  k, tp);
                    }
                    kept += kk;
                    dropped += !kk;
                }
            }
        }
        sim_destroy(w);
    }
    cr_assert_gt(contacts, 100);
    cr_assert_gt(dropped, kept / 4, "the lanes drop %ld pairs, keep %ld", dropped, kept);
    cr_assert_gt(pocketed, 0);
}
