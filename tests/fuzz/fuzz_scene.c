/* fuzz_scene.c — the scene loader plus a short simulation, from bytes in memory.
 *
 * Every input must either be refused with a message (never a crash, a hang, a leak or undefined
 * behaviour) or load into a scene that keeps scene.h's invariants; a loaded scene whose balls
 * rest on the table is then simulated for at most 2 s of its time (and 2000 events), so that the
 * ranges the parser lets through are exercised by the physics too. */
#include <assert.h>
#include <math.h>
#include <string.h>

#include "fuzz.h"
#include "scene.h"
#include "sim.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    scene s;
    char err[1024];
    int rc = scene_load_string((const char *)data, size, "fuzz.yaml", &s, err, sizeof err);
    if (rc != 0) {
        assert(err[0] != 0); /* a refusal always says why */
        return 0;
    }
    for (int i = 0; i < s.nballs; i++) { /* the invariants scene.h promises */
        const scene_ball *b = &s.balls[i];
        assert(b->nkeys >= 1 && b->radius >= SCENE_MIN_RADIUS && b->radius <= SCENE_MAX_RADIUS);
        for (int k = 1; k < b->nkeys; k++) assert(b->keys[k].t > b->keys[k - 1].t);
    }
    sim_world_def def;
    sim_ball_def balls[SCENE_MAX_BALLS];
    if (sim_def_from_scene(&s, &def, balls, err, sizeof err) == SIM_OK) {
        def.max_events = 2000;
        sim_world *w = sim_create(&def, err, sizeof err);
        if (w) {
            double until = s.sim.until < 2.0 ? s.sim.until : 2.0;
            int st = SIM_OK;
            if (s.shot.present && s.shot.t <= until) {
                st = (int)sim_run(w, s.shot.t);
                int k = scene_find_ball(&s, s.shot.ball);
                if (st == SIM_OK)
                    st = sim_strike(w, k, s.shot.speed, s.shot.aim, s.shot.side, s.shot.follow, s.shot.elevation, err,
                                    sizeof err);
            }
            if (st == SIM_OK) st = (int)sim_run(w, until);
            for (int i = 0; i < sim_ball_count(w); i++) {
                sim_ball_info b = sim_ball(w, i);
                assert(isfinite(b.p.x) && isfinite(b.p.y) && isfinite(b.p.z));
            }
            sim_destroy(w);
        }
    }
    scene_free(&s);
    return 0;
}
