/* bench-model — "model only what a scene requires", measured. Prints a markdown section.
 *
 * usage: bench-model [RUNS]   (default 5; run from the top folder, as `make bench` does)
 *
 *   (i)   the break of scenes/studies-break.yaml on its 9-ft table and on a plain cloth (same
 *         balls, same shot): events by type. A cloth has no cushion or pocket, so it must have
 *         no cushion, point or pocket event — and pays nothing to look for them.
 *   (ii)  a scene in which every ball is at rest during the exposure renders as fast with the
 *         shutter open (0.5 s) as with it closed (0 s): the racked table before the shot, and the
 *         same table after the break has come to rest, posed from the simulated keyframes (the
 *         balls have many keys, all before the shutter opens).
 *   (iii) coverage mattes cost nothing unless asked for: the seed scene with and without
 *         `coverage`.
 * Render timings are medians of interleaved runs (machine load hits every variant alike).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "studies.h"

#define BREAK_SCENE "scenes/studies-break.yaml"
#define SEED_SCENE "scenes/seed-motion-blur.yaml"

static void count_events(sim_world *w, long counts[8])
{
    long n = 0;
    const bs_event *ev = sim_events(w, &n);
    memset(counts, 0, 8 * sizeof *counts);
    for (long i = 0; i < n; i++)
        if ((int)ev[i].type >= 0 && (int)ev[i].type < 8) counts[ev[i].type]++;
}

/* Keyframes recorded over all balls. */
static long count_keys(sim_world *w)
{
    long all = 0;
    for (int i = 0; i < sim_ball_count(w); i++) {
        long n = 0;
        sim_keys(w, i, &n);
        all += n;
    }
    return all;
}

/* Median render times of nv variants, interleaved over runs. */
static void time_variants(int nv, const scene *const *sc, const render_opts *op, int runs, double *med)
{
    double *t = malloc(sizeof(double) * (size_t)(nv * runs));
    if (!t) exit(1);
    for (int k = 0; k < nv; k++) st_render(sc[k], &op[k], NULL); /* warm-up */
    for (int r = 0; r < runs; r++)
        for (int k = 0; k < nv; k++) t[k * runs + r] = st_render(sc[k], &op[k], NULL);
    for (int k = 0; k < nv; k++) med[k] = st_median(t + k * runs, runs);
    free(t);
}

int main(int argc, char **argv)
{
    st_standard_options(argc, argv, "bench-model",
                        "[RUNS]\nShows that what a scene lacks costs nothing (cushion events, motion work, coverage, event logs);\nmarkdown on stdout. Run from the top folder.\n");
    int runs = argc > 1 ? atoi(argv[1]) : 5;
    if (runs < 1) runs = 1;

    /* (i) cushions and pockets only where the table has them */
    scene pool, cloth;
    st_load(BREAK_SCENE, &pool);
    st_load(BREAK_SCENE, &cloth);
    cloth.table.kind = SCENE_TABLE_CLOTH;
    long cp[8], cc[8];
    double tp[64], tc[64];
    int nsim = 31;
    sim_stats sp = {0}, sc = {0};
    long kp = 0, kc = 0;
    for (int r = 0; r < nsim; r++) {
        double a = st_now();
        sim_world *w = st_simulate(&pool, SIM_INTEGRATOR_EVENT, 0, -1, 0);
        tp[r] = st_now() - a;
        if (r == 0) {
            count_events(w, cp);
            sp = sim_get_stats(w);
            kp = count_keys(w);
        }
        sim_destroy(w);
        a = st_now();
        w = st_simulate(&cloth, SIM_INTEGRATOR_EVENT, 0, -1, 0);
        tc[r] = st_now() - a;
        if (r == 0) {
            count_events(w, cc);
            sc = sim_get_stats(w);
            kc = count_keys(w);
        }
        sim_destroy(w);
    }
    printf("What a scene does not have costs nothing: each part below compares a scene with the same scene\n"
           "lacking one feature, measured side by side in one run.\n\n");
    printf("**(i) No cushion events without cushions.** The break of `%s` (15-ball frozen rack, cue ball\n"
           "at 11 m/s) on its 9-ft table and on a plain cloth (`table: {kind: cloth}`), events by type:\n\n",
           BREAK_SCENE);
    printf("| event | 9-ft table | cloth |\n| --- | ---: | ---: |\n");
    for (int k = 0; k < 8; k++)
        printf("| %s | %ld | %ld |\n", traj_event_name(k), cp[k], cc[k]);
    printf("| all events | %ld | %ld |\n", sp.events, sc.events);
    printf("| pair predictions reaching the polynomial solver | %ld | %ld |\n", sp.predictions, sc.predictions);
    printf("| keyframes recorded | %ld | %ld |\n", kp, kc);
    printf("| wall time of the whole break (median of %d, interleaved) | %.3f ms | %.3f ms |\n\n", nsim,
           1e3 * st_median(tp, nsim), 1e3 * st_median(tc, nsim));
    printf("The cloth takes longer with fewer events because of its keyframes: with no cushion to stop\n"
           "them the balls roll for metres, and a rolling ball gets a key at least every 81 degrees of\n"
           "turn (every 4 cm of roll: the keyframer keeps each key-to-key rotation under 90 degrees,\n"
           "sim/keys.c), so that slerp between keys shows the turn.\n\n");
    long cushion_like = cc[BS_EVENT_CUSHION] + cc[BS_EVENT_POINT] + cc[BS_EVENT_POCKET];
    printf("Cushion, point and pocket events on the cloth: %ld%s.\n\n", cushion_like,
           cushion_like == 0 ? " (none, as it must be)" : " — WRONG: a cloth has none");

    /* (ii) balls at rest cost no motion work */
    scene rack, after, seed;
    st_load(BREAK_SCENE, &rack); /* before the shot: every ball has one key */
    st_load(BREAK_SCENE, &after);
    sim_world *w = st_simulate(&after, SIM_INTEGRATOR_EVENT, 0, -1, 0);
    double rest_t = sim_time(w);
    long nkeys = 0;
    for (int i = 0; i < sim_ball_count(w); i++) {
        long n;
        sim_keys(w, i, &n);
        nkeys += n;
    }
    st_pose_from(&after, w);
    sim_destroy(w);
    render_opts ro[4];
    const scene *rs[4] = {&rack, &rack, &after, &after};
    for (int k = 0; k < 4; k++) {
        ro[k] = render_default_opts(&rack);
        ro[k].width = 320;
        ro[k].height = 200;
        ro[k].spp = 16;
        ro[k].open = k < 2 ? 0.0 : rest_t + 1.0;
        ro[k].shutter = k % 2 == 0 ? 0.5 : 0.0;
    }
    double rm[4];
    time_variants(4, rs, ro, runs, rm);
    printf("**(ii) Balls at rest cost no motion work.** `%s` at %dx%d, %d spp, every ball at rest during\n"
           "the exposure; median of %d interleaved runs:\n\n",
           BREAK_SCENE, ro[0].width, ro[0].height, ro[0].spp, runs);
    printf("| scene | shutter 0.5 s | shutter 0 | ratio |\n| --- | ---: | ---: | ---: |\n");
    printf("| the rack before the shot (one key per ball) | %.3f s | %.3f s | %.2fx |\n", rm[0], rm[1], rm[0] / rm[1]);
    printf("| after the break, at %.1f s (%ld keys in all, every one before the shutter) | %.3f s | %.3f s | %.2fx |\n\n",
           rest_t + 1.0, nkeys, rm[2], rm[3], rm[2] / rm[3]);

    /* (iii) coverage mattes only on request */
    st_load(SEED_SCENE, &seed);
    render_opts co[2];
    co[0] = co[1] = render_default_opts(&seed);
    co[0].spp = co[1].spp = 64;
    co[1].coverage = 1;
    const scene *cs[2] = {&seed, &seed};
    double cm[2];
    time_variants(2, cs, co, runs, cm);
    printf("**(iii) Coverage mattes only when asked for.** `%s` (%dx%d, %d spp, shutter %g s), median of %d\n"
           "interleaved runs; the mattes add %d float channels (%.1f MB) when asked for and none otherwise:\n\n",
           SEED_SCENE, co[0].width, co[0].height, co[0].spp, co[0].shutter, runs, seed.nballs,
           (double)co[0].width * co[0].height * seed.nballs * 4.0 / 1e6);
    printf("| outputs | render time | ratio |\n| --- | ---: | ---: |\n");
    printf("| radiance only | %.3f s | 1.00x |\n", cm[0]);
    printf("| radiance + `coverage` | %.3f s | %.2fx |\n", cm[1], cm[1] / cm[0]);
    /* (iv) event logs and keyframes only on request */
    double tv[4][64];
    const char *vname[4] = {"nothing recorded", "event log", "keyframes", "event log + keyframes"};
    for (int r = 0; r < nsim; r++)
        for (int v = 0; v < 4; v++) {
            sim_ball_def balls[SCENE_MAX_BALLS];
            sim_world_def def;
            char err[512];
            if (sim_def_from_scene(&pool, &def, balls, err, sizeof err) != SIM_OK) {
                fprintf(stderr, "%s\n", err);
                return 2;
            }
            def.record_events = v & 1;
            def.record_keys = (v >> 1) & 1;
            double a = st_now();
            sim_world *wv = sim_create(&def, err, sizeof err);
            if (!wv) {
                fprintf(stderr, "%s\n", err);
                return 2;
            }
            sim_strike(wv, scene_find_ball(&pool, pool.shot.ball), pool.shot.speed, pool.shot.aim, pool.shot.side,
                       pool.shot.follow, pool.shot.elevation, err, sizeof err);
            sim_run(wv, pool.sim.until);
            tv[v][r] = st_now() - a;
            sim_destroy(wv);
        }
    printf("\n**(iv) Event logs and keyframes only when asked for.** The break of `%s`, median of %d\n"
           "interleaved runs of the whole simulation with each output recorded or not:\n\n", BREAK_SCENE, nsim);
    printf("| recorded | wall time | ratio |\n| --- | ---: | ---: |\n");
    double base = st_median(tv[0], nsim);
    for (int v = 0; v < 4; v++) {
        double m = st_median(tv[v], nsim);
        printf("| %s | %.3f ms | %.2fx |\n", vname[v], 1e3 * m, m / base);
    }
    scene_free(&pool);
    scene_free(&cloth);
    scene_free(&rack);
    scene_free(&after);
    scene_free(&seed);
    return 0;
}
