/* test_sim_lanes.c — the pair bound test in lanes (detect.c, sim_pair_keep) against the exact
 * prediction it stands in front of: every pair whose contact sim_predict_pair_side finds is kept
 * and its contact found again from the lanes' values (sim_predict_pair_kept) to the bit,
 * the generic and the AVX2 lanes give the same bits, and the test does drop pairs (it is not
 * trivially true); whole breaks on either kind of lanes, the own predictions' included. */
#include <criterion/criterion.h>
#include <math.h>
#include <string.h>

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
                sim_pair_row row, row2;
                uint64_t keep = sim_pair_keep(w, &xs, t, 0, &row);
                if (avx2) cr_assert_eq(sim_pair_keep(w, &xs, t, 1, &row2), keep, "the AVX2 lanes differ from the generic");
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
                    if (kk) { /* from the lanes' values: the exact prediction's bits */
                        double tk = sim_predict_pair_kept(w, &xs, k, t, &row);
                        cr_assert(tk == tp || (isinf(tk) && isinf(tp)), "pair (%d, %d): %.17g, exact %.17g", x, k, tk, tp);
                        if (avx2) cr_assert(sim_predict_pair_kept(w, &xs, k, t, &row2) == tk || isinf(tk));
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

/* The generic lanes (2 wide) and the AVX2 lanes (4 wide) of the pair bound test and of the own
 * predictions' first tests: the same events, times and final states for whole breaks (this
 * machine runs the AVX2 ones by default, so the generic ones are otherwise not exercised here). */
Test(sim_lanes, generic_and_avx2_lanes_give_the_same_breaks)
{
    if (!sim_lanes_avx2()) cr_skip_test("no AVX2 on this CPU");
    for (int run = 0; run < 30; run++) {
        uint64_t s = 0xD1B54A32D192ED03ull * ((uint64_t)run + 1u);
        uint64_t h[2];
        long nev[2];
        double speed = 1.0 + 15.0 * tu_rand(&s), aim = 0.2 * (2.0 * tu_rand(&s) - 1.0);
        double side = 0.3 * tu_rand(&s) - 0.15, follow = 0.3 * tu_rand(&s) - 0.15, cx = -0.64 - 0.5 * tu_rand(&s);
        for (int path = 0; path < 2; path++) {
            sim_world_def def = sim_default_world_def();
            sim_ball_def b[16];
            def.nballs = tu_break_balls(&def.table, run % 2 ? 0.0 : 0.001, 0.0, (uint64_t)run + 1, cx, 0.0, b);
            def.balls = b;
            def.record_keys = 0;
            def.record_events = 1;
            char err[256];
            sim_world *w = sim_create(&def, err, sizeof err);
            cr_assert(w, "%s", err);
            w->lanes.avx2 = w->tlanes.avx2 = path;
            cr_assert_eq(sim_strike(w, 0, speed, aim, side, follow, 0.0, err, sizeof err), 0);
            cr_assert_eq(sim_run(w, 60.0), SIM_OK);
            long n;
            const bs_event *ev = sim_events(w, &n);
            uint64_t x = sim_state_hash(w);
            for (long m = 0; m < n; m++) {
                uint64_t tb;
                memcpy(&tb, &ev[m].t, sizeof tb);
                x = (x ^ tb ^ ((uint64_t)(uint32_t)ev[m].type << 40) ^ ((uint64_t)(uint32_t)ev[m].a << 20) ^
                     (uint64_t)(uint32_t)ev[m].b) * 0x100000001b3ull;
            }
            h[path] = x;
            nev[path] = n;
            sim_destroy(w);
        }
        cr_assert_eq(nev[0], nev[1], "run %d: %ld events generic, %ld AVX2", run, nev[0], nev[1]);
        cr_assert_eq(h[0], h[1], "run %d: the events or final states differ", run);
    }
}

/* With the grid (a world of many balls on a cloth) the lanes read the rows of a list of
 * candidates (sim_pair_keep_cand): for lists of balls in any order, every pair whose contact
 * sim_predict_pair_side finds is kept and found again to the bit from the lanes' values
 * (sim_predict_pair_kept_at), the generic and AVX2 lanes agree, the padding is never kept, and
 * pairs are dropped. */
Test(sim_lanes, candidate_lanes_keep_every_pair_the_exact_prediction_finds)
{
    long kept = 0, dropped = 0, contacts = 0;
    int avx2 = sim_lanes_avx2();
    for (int run = 0; run < 6; run++) {
        uint64_t s = 0xA0761D6478BD642Full * ((uint64_t)run + 1u);
        int n = 150 + 50 * run;
        double scale = sqrt((double)n / 16.0) * (0.6 + 0.3 * tu_rand(&s));
        sim_world_def def = sim_default_world_def();
        double L = def.table.length * scale, W = def.table.width * scale;
        def.table.kind = SCENE_TABLE_CLOTH;
        def.record_keys = def.record_events = 0;
        sim_ball_def *b = calloc((size_t)n, sizeof *b);
        cr_assert(b);
        int cols = (int)ceil(sqrt(2.0 * n)), rows = (n + cols - 1) / cols;
        double dx = (L - 0.4) / cols, dy = (W - 0.4) / rows;
        for (int i = 0; i < n; i++) {
            double sp = 4.0 * tu_rand(&s), an = 6.283185307179586 * tu_rand(&s);
            b[i] = (sim_ball_def){.number = i, .radius = SCENE_BALL_RADIUS,
                                  .p = {-0.5 * L + 0.2 + (i % cols + 0.5) * dx, -0.5 * W + 0.2 + (i / cols + 0.5) * dy,
                                        SCENE_BALL_RADIUS},
                                  .v = {sp * cos(an), sp * sin(an), 0},
                                  .q = {1, 0, 0, 0}};
        }
        def.nballs = n;
        def.balls = b;
        char err[256];
        sim_world *w = sim_create(&def, err, sizeof err);
        cr_assert(w, "%s", err);
        cr_assert(w->grid.on && w->lanes.on);
        for (int stop = 0; stop < 6; stop++) {
            sim_run(w, 0.01 + 0.3 * stop * stop * tu_rand(&s));
            double t = sim_time(w);
            for (int x = 0; x < w->n; x++) {
                sim_pair_side xs;
                sim_pair_side_make(w, x, t, &xs);
                if (xs.pocketed) continue;
                /* candidates: 1 to 64 balls other than x, from a random start, stepping through */
                int cand[SIM_LANES_MAX + 4], cand2[SIM_LANES_MAX + 4];
                int nc = 1 + (int)(64.0 * tu_rand(&s)) % 64, k0 = (int)(n * tu_rand(&s)), st = 1 + (int)(7 * tu_rand(&s));
                int m = 0;
                for (int c = 0; m < nc && c < n; c++) {
                    int k = (k0 + c * st) % n;
                    if (k != x) cand[m++] = k;
                }
                nc = m;
                memcpy(cand2, cand, sizeof cand);
                sim_pair_row row, row2;
                uint64_t keep = sim_pair_keep_cand(w, &xs, t, cand, nc, 0, &row);
                if (avx2) cr_assert_eq(sim_pair_keep_cand(w, &xs, t, cand2, nc, 1, &row2), keep, "the AVX2 lanes differ");
                cr_assert(nc == 64 || keep >> nc == 0, "a padding lane kept");
                for (int c = 0; c < nc; c++) {
                    int k = cand[c];
                    double tmax = w->own[x].t < w->own[k].t ? w->own[x].t : w->own[k].t;
                    double tp = sim_predict_pair_side(w, &xs, k, t, tmax);
                    int kk = (int)(keep >> c & 1);
                    if (tp < SIM_INF) {
                        contacts++;
                        cr_assert(kk, "run %d t %.6f: pair (%d, %d) has a contact at %.9f but was dropped", run, t, x, k,
                                  tp);
                    }
                    if (kk) {
                        double tk = sim_predict_pair_kept_at(w, &xs, k, c, t, &row);
                        cr_assert(tk == tp || (isinf(tk) && isinf(tp)), "pair (%d, %d): %.17g, exact %.17g", x, k, tk, tp);
                    }
                    kept += kk;
                    dropped += !kk;
                }
            }
        }
        sim_destroy(w);
        free(b);
    }
    cr_assert_gt(contacts, 20, "%ld contacts", contacts);
    cr_assert_gt(dropped, kept / 4, "the lanes drop %ld pairs, keep %ld", dropped, kept);
}
