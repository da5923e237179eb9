/* from_scene.c — a world from a loaded scene (common/scene.h), and the whole scene run.
 *
 * The scene parser has checked syntax, ranges, unique numbers and overlaps; what only the physics
 * knows is checked here, with the scene file and the ball's line:col in the message: a ball must
 * have one position (`at:`, not several keyframes), rest on the bed (z = radius), lie on the bed
 * inside the cushions and outside the pockets.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "internal.h"

int sim_def_from_scene(const scene *s, sim_world_def *def, sim_ball_def *balls, char *err, size_t errlen)
{
    const char *path = s->path ? s->path : "scene";
    *def = sim_default_world_def();
    def->table = s->table;
    def->physics = s->physics;
    def->keyframe_tolerance = s->sim.keyframe_tolerance;
    def->nballs = s->nballs;
    def->balls = balls;
    char msg[512];
    for (int i = 0; i < s->nballs; i++) {
        const scene_ball *sb = &s->balls[i];
        sim_ball_def *b = &balls[i];
        if (sb->nkeys > 1) {
            /* keyframed motion is for the renderer; taking keys[0] and dropping the rest would
             * silently simulate a different scene */
            snprintf(err, errlen,
                     "%s:%d:%d: ball %d has keyframes; the simulator starts from balls at rest (`at:`) and a shot",
                     path, sb->pos.line, sb->pos.col, sb->number);
            return SIM_BAD_INPUT;
        }
        memset(b, 0, sizeof *b);
        b->number = sb->number;
        b->radius = sb->radius;
        b->p = sb->keys[0].p;
        b->q = sb->keys[0].q;
        if (fabs(sb->keys[0].p.z - sb->radius) > 1e-9) {
            snprintf(err, errlen, "%s:%d:%d: ball %d: the simulator needs balls resting on the bed (z = radius = %.6g m, not %.6g m)",
                     path, sb->pos.line, sb->pos.col, sb->number, sb->radius, sb->keys[0].p.z);
            return SIM_BAD_INPUT;
        }
        /* the per-ball checks of sim_check_def, one ball at a time, to name its place */
        sim_world_def one = *def;
        one.nballs = 1;
        one.balls = b;
        if (sim_check_def(&one, msg, sizeof msg) != SIM_OK) {
            if (strncmp(msg, "ball ", 5) == 0)
                snprintf(err, errlen, "%s:%d:%d: %s", path, sb->pos.line, sb->pos.col, msg);
            else
                snprintf(err, errlen, "%s: %s", path, msg);
            return SIM_BAD_INPUT;
        }
    }
    if (sim_check_def(def, msg, sizeof msg) != SIM_OK) {
        snprintf(err, errlen, "%s: %s", path, msg);
        return SIM_BAD_INPUT;
    }
    return SIM_OK;
}

sim_status sim_run_scene(const scene *s, sim_integrator integ, double dt, double until, double tolerance,
                         sim_world **out, char *err, size_t errlen)
{
    return sim_run_scene_capped(s, integ, dt, until, tolerance, 0, out, err, errlen);
}

sim_status sim_run_scene_capped(const scene *s, sim_integrator integ, double dt, double until, double tolerance,
                                long max_events, sim_world **out, char *err, size_t errlen)
{
    *out = NULL;
    sim_ball_def balls[SCENE_MAX_BALLS];
    sim_world_def def;
    if (sim_def_from_scene(s, &def, balls, err, errlen) != SIM_OK) return SIM_BAD_INPUT;
    if (tolerance > 0.0) def.keyframe_tolerance = tolerance;
    if (max_events > 0) def.max_events = max_events;
    if (!(until >= 0.0)) until = s->sim.until;
    if (until > SCENE_MAX_TIME) {
        snprintf(err, errlen, "simulate until at most %g s (got %g s)", SCENE_MAX_TIME, until);
        return SIM_BAD_INPUT;
    }
    if (integ == SIM_INTEGRATOR_STEP && !(dt >= SIM_STEP_DT_MIN && isfinite(dt))) {
        snprintf(err, errlen, "the step integrator needs a time step dt >= %g s (got %g s)", SIM_STEP_DT_MIN, dt);
        return SIM_BAD_INPUT;
    }
    if (sim_check_def(&def, err, errlen) != SIM_OK) return SIM_BAD_INPUT;
    /* the def has passed sim_check_def: sim_create fails only when memory runs out */
    sim_world *w = sim_create(&def, err, errlen);
    if (!w) return SIM_NO_MEMORY;
    const char *path = s->path ? s->path : "scene";
    sim_status st = SIM_OK;
    if (s->shot.present && s->shot.t <= until) {
        int k = scene_find_ball(s, s->shot.ball);
        st = integ == SIM_INTEGRATOR_STEP ? sim_run_step(w, s->shot.t, dt) : sim_run(w, s->shot.t);
        char msg[400];
        int sst = st != SIM_OK ? SIM_OK
                  : s->shot.cue.present
                      ? sim_strike_cue(w, k, &s->shot.cue, msg, sizeof msg)
                      : sim_strike(w, k, s->shot.speed, s->shot.aim, s->shot.side, s->shot.follow, s->shot.elevation, msg,
                                   sizeof msg);
        if (sst == SIM_BAD_INPUT) {
            scene_pos at = s->shot.cue.present ? s->shot.cue.pos : s->shot.pos;
            snprintf(err, errlen, "%s:%d:%d: %s", path, at.line, at.col, msg);
            sim_destroy(w);
            return SIM_BAD_INPUT;
        }
        if (sst != SIM_OK) st = (sim_status)sst;
    }
    if (st == SIM_OK) st = integ == SIM_INTEGRATOR_STEP ? sim_run_step(w, until, dt) : sim_run(w, until);
    if (st == SIM_NO_MEMORY)
        snprintf(err, errlen, "%s: out of memory at t = %.9g s", path, sim_time(w));
    else if (st == SIM_KEY_CAP)
        snprintf(err, errlen, "%s: the run would record more than %ld keyframes (the cap of a run) at t = %.9g s",
                 path, SIM_MAX_KEYS, sim_time(w));
    *out = w;
    return st;
}
