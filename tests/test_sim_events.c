/* test_sim_events.c — events with states (docs/physics.md, "Events"): each event's balls just before
 * and just after against the closed forms, the names of cushions and pockets against the table's
 * geometry, the events CSV's columns and the final-state file. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"
#include "table.h"
#include "test_sim_util.h"
#include "testutil.h"
#include "traj.h"

/* Head-on stun, constant friction 0, cloth without friction: just before, the cue ball moves at v
 * and the object ball rests, 2R apart; just after, (1 − e)/2·v and (1 + e)/2·v (Newton's
 * restitution with momentum), same places. */
Test(sim_events, ball_event_states_are_the_closed_form)
{
    scene_physics ph;
    sim_default_physics(&ph);
    ph.mu_slide = ph.mu_roll = ph.spin_decel = 0.0;
    ph.ball_friction = SCENE_BALL_FRICTION_CONSTANT;
    ph.mu_ball = 0.0;
    const double v = 2.0, e = ph.e_ball;
    sim_ball_def bl[2] = {tu_ball(0, -0.5, 0.0), tu_ball(1, 0.0, 0.0)};
    bl[0].v = v3(v, 0, 0);
    sim_world *w = tu_cloth_world(bl, 2, &ph);
    sim_run(w, 1.0);
    long n = 0, ns = 0;
    const bs_event *ev = sim_events(w, &n);
    const sim_event_state *st = sim_event_states(w, &ns);
    cr_assert_eq(n, ns);
    int found = 0;
    for (long k = 0; k < n; k++) {
        if (ev[k].type != BS_EVENT_BALL) continue;
        found++;
        const sim_event_state *s = &st[k];
        cr_assert_eq(ev[k].a, 0);
        cr_assert_eq(ev[k].b, 1);
        cr_assert_float_eq(s->before[0].v.x, v, 1e-15);
        cr_assert_float_eq(s->before[1].v.x, 0.0, 1e-15);
        cr_assert_float_eq(s->after[0].v.x, 0.5 * (1 - e) * v, 1e-13);
        cr_assert_float_eq(s->after[1].v.x, 0.5 * (1 + e) * v, 1e-13);
        cr_assert_float_eq(s->before[1].r.x - s->before[0].r.x, 2 * T_R, 1e-9);
        cr_assert_float_eq(s->after[0].r.x, s->before[0].r.x, 1e-11);
        cr_assert_float_eq(s->before[0].r.x, -0.5 + v * ev[k].t, 1e-12, "the cue ball's place at the event time");
    }
    cr_assert_eq(found, 1);
    /* the strike: at rest before, at v after */
    cr_assert_eq(ev[0].type, BS_EVENT_BALL); /* (a ball given a velocity in code has no strike event) */
    sim_destroy(w);
}

/* A ball rolled into each rail and pocket: the event names what it met, and the names follow the
 * table: head = −x, foot = +x, right = −y (looking from the head to the foot); corner-1 (−x, −y),
 * side-1 (0, −y), corner-2 (+x, −y), corner-3 (−x, +y), side-2 (0, +y), corner-4 (+x, +y). */
Test(sim_events, cushions_and_pockets_have_names_that_follow_the_table)
{
    scene_table t;
    table_defaults(&t);
    table_geometry g;
    char err[256];
    cr_assert_eq(table_build(&t, &g, err, sizeof err), 0, "%s", err);
    for (int s = 0; s < 6; s++) {
        const table_segment *sg = &g.segments[s];
        vec3 m = v3_lerp(sg->a, sg->b, 0.5);
        const char *name = traj_part_name(BS_EVENT_CUSHION, s);
        if (fabs(m.x) > 1.0) cr_assert_str_eq(name, m.x < 0 ? "head-rail" : "foot-rail");
        else {
            char want[32];
            snprintf(want, sizeof want, "%s-%s-rail", m.y < 0 ? "right" : "left", m.x < 0 ? "head" : "foot");
            cr_assert_str_eq(name, want);
        }
    }
    for (int k = 0; k < 6; k++) {
        const table_pocket *p = &g.pockets[k];
        char want[32];
        if (p->corner) snprintf(want, sizeof want, "corner-%d", 1 + (p->centre.x > 0) + 2 * (p->centre.y > 0));
        else snprintf(want, sizeof want, "side-%d", 1 + (p->centre.y > 0));
        cr_assert_str_eq(traj_part_name(BS_EVENT_POCKET, k), want);
        char jaw[48], pt[48];
        snprintf(jaw, sizeof jaw, "%s-jaw-1", want);
        cr_assert_str_eq(traj_part_name(BS_EVENT_CUSHION, p->jaw_a), jaw);
        snprintf(pt, sizeof pt, "%s-point-2", want);
        int vb = -1;
        for (int v = 0; v < g.nvertices; v++)
            if (v3_len(v3_sub(g.vertices[v].p, p->point_b)) < 1e-12) vb = v;
        cr_assert_str_eq(traj_part_name(BS_EVENT_POINT, vb), pt);
    }
    cr_assert_str_eq(traj_part_name(BS_EVENT_ROLL, 0), "");
    /* in a run: a stun shot along +x meets the foot rail, reversing v.x */
    sim_world_def def = sim_default_world_def();
    sim_ball_def b = tu_ball(0, 0.0, 0.1);
    b.v = v3(2.0, 0, 0);
    def.nballs = 1;
    def.balls = &b;
    sim_world *w = sim_create(&def, err, sizeof err);
    cr_assert_not_null(w, "%s", err);
    sim_run(w, 60.0);
    long n = 0;
    const bs_event *ev = sim_events(w, &n);
    const sim_event_state *st = sim_event_states(w, &n);
    int k = 0;
    while (k < n && ev[k].type != BS_EVENT_CUSHION) k++;
    cr_assert_lt(k, n);
    cr_assert_str_eq(traj_part_name((int)ev[k].type, ev[k].b), "foot-rail");
    cr_assert_gt(st[k].before[0].v.x, 0.0);
    cr_assert_lt(st[k].after[0].v.x, 0.0);
    cr_assert(isnan(st[k].before[1].v.x), "no ball b");
    sim_destroy(w);
}

/* The events CSV has t,type,a,b,name and 36 state columns; the final-state file each ball's last
 * key. */
Test(sim_events, csv_columns_and_the_final_state)
{
    sim_world_def def = sim_default_world_def();
    sim_ball_def b[2] = {tu_ball(0, -0.5, 0.0), tu_ball(1, 0.3, 0.0)};
    def.nballs = 2;
    def.balls = b;
    char err[256];
    sim_world *w = sim_create(&def, err, sizeof err);
    cr_assert_not_null(w, "%s", err);
    cr_assert_eq(sim_strike(w, 0, 2.0, 0.0, 0.0, 0.0, 0.0, err, sizeof err), SIM_OK, "%s", err);
    sim_run(w, 60.0);
    traj t;
    cr_assert_eq(sim_get_traj(w, &t, err, sizeof err), SIM_OK, "%s", err);
    char *dir = tu_tempdir(), path[512];
    snprintf(path, sizeof path, "%s/events.csv", dir);
    FILE *fp = fopen(path, "w");
    cr_assert_not_null(fp);
    cr_assert_eq(traj_write_events_csv(fp, &t), 0);
    fclose(fp);
    fp = fopen(path, "r");
    char line[8192];
    cr_assert_not_null(fgets(line, sizeof line, fp));
    int commas = 0;
    for (char *p = line; *p; p++) commas += *p == ',';
    cr_assert_eq(commas, 4 + 36, "%s", line);
    cr_assert(strncmp(line, "t,type,a,b,name,a_x_before,", 27) == 0, "%s", line);
    cr_assert_not_null(fgets(line, sizeof line, fp));
    cr_assert(strncmp(line, "0,strike,0,-1,,-0.5,0,", 22) == 0, "%s", line); /* at rest before the strike */
    fclose(fp);
    snprintf(path, sizeof path, "%s/final.csv", dir);
    cr_assert_eq(traj_write_final(path, &t, err, sizeof err), 0, "%s", err);
    fp = fopen(path, "r");
    cr_assert_not_null(fgets(line, sizeof line, fp));
    cr_assert_str_eq(line, "ball,t,x,y,z,qw,qx,qy,qz,state\n");
    for (int i = 0; i < 2; i++) {
        int num;
        double tt, x;
        cr_assert_not_null(fgets(line, sizeof line, fp));
        cr_assert_eq(sscanf(line, "%d,%lf,%lf", &num, &tt, &x), 3);
        const traj_ball *tb = traj_find(&t, num);
        cr_assert_not_null(tb);
        cr_assert_float_eq(x, tb->keys[tb->nkeys - 1].p.x, 0.0);
        sim_ball_info o = sim_ball(w, i);
        cr_assert_float_eq(x, o.p.x, 1e-12, "the last key is where the run left ball %d", num);
        cr_assert(strstr(line, "stationary") || strstr(line, "pocketed"), "%s", line);
    }
    cr_assert_null(fgets(line, sizeof line, fp));
    fclose(fp);
    traj_free(&t);
    free(dir);
    sim_destroy(w);
}
