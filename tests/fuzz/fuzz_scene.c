/* fuzz_scene.c — the scene loader plus a short simulation, from bytes in memory.
 *
 * Every input must either be refused with a message (never a crash, a hang, a leak or undefined
 * behaviour) or load into a scene that keeps scene.h's invariants; a loaded scene whose balls
 * rest on the table is then simulated for at most 2 s of its time (and 2000 events), so that the
 * ranges the parser lets through are exercised by the physics too.
 *
 * Differentially: the same bytes loaded as a base scene (scene_base_load, what breakshot-study
 * and bs_scene_base_* parse once) must be refused with the same status and message, or give,
 * with no key set, the same scene byte for byte (its name and key pointers set aside). */
#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz.h"
#include "scene.h"
#include "sim.h"

/* The base's own scene against the loader's: same status and message, or the same bytes. */
static void same_as_base(const uint8_t *data, size_t size, int rc, const scene *s, const char *err)
{
    scene_base *b = NULL;
    char berr[1024] = "";
    int brc = scene_base_load((const char *)data, size, "fuzz.yaml", &b, berr, sizeof berr);
    if (brc != rc || (rc != 0 && strcmp(berr, err) != 0)) abort(); /* the base refuses otherwise */
    if (rc != 0) return;
    static scene x, y;
    if (scene_base_apply(b, 0, NULL, NULL, "fuzz.yaml", &y, berr, sizeof berr) != 0) abort();
    x = *s;
    scene made = y;
    x.path = y.path = NULL;
    for (int i = 0; i < SCENE_MAX_BALLS; i++) x.balls[i].keys = y.balls[i].keys = NULL;
    if (memcmp(&x, &y, sizeof x) != 0) abort(); /* the base's scene differs from the loader's */
    for (int i = 0; i < s->nballs; i++)
        if (memcmp(s->balls[i].keys, made.balls[i].keys, (size_t)s->balls[i].nkeys * sizeof *s->balls[i].keys) != 0)
            abort();
    scene_free(&made);
    scene_base_free(b);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    scene s;
    char err[1024];
    int rc = scene_load_string((const char *)data, size, "fuzz.yaml", &s, err, sizeof err);
    same_as_base(data, size, rc, &s, err);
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
