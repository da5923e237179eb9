/* test_survivors.c — direct checks for what issue 22's independent mutants found unguarded: the
 * drop circle of every pocket, checked against its definition (common/table.c: it touches the
 * axis at the shelf depth, has the table's hole radius and takes in both jaws' back ends, its
 * centre on the axis), not only through the balls that fall; and a study manifest's event counts,
 * checked against the event list breakshot-sim writes for the same scene. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "breakshot/breakshot.h"
#include "table.h"
#include "testutil.h"

static double dist(vec3 a, vec3 b) { return hypot(a.x - b.x, a.y - b.y); }

Test(survivors, drop_circle_centre_from_its_definition)
{
    scene_table t;
    table_defaults(&t);
    const double shelves[2][2] = {{t.corner_shelf, t.side_shelf}, {0.0, 0.02}};
    for (int v = 0; v < 2; v++) {
        t.corner_shelf = shelves[v][0];
        t.side_shelf = shelves[v][1];
        table_geometry g;
        char err[256];
        cr_assert_eq(table_build(&t, &g, err, sizeof err), 0, "%s", err);
        cr_assert_eq(g.npockets, 6);
        for (int k = 0; k < g.npockets; k++) {
            const table_pocket *p = &g.pockets[k];
            const double shelf = p->corner ? t.corner_shelf : t.side_shelf;
            const vec3 mid = v3((p->point_a.x + p->point_b.x) / 2, (p->point_a.y + p->point_b.y) / 2, 0);
            /* the axis: unit, normal to the mouth line, away from the table's centre */
            const vec3 ab = v3(p->point_b.x - p->point_a.x, p->point_b.y - p->point_a.y, 0);
            cr_assert_float_eq(hypot(p->axis.x, p->axis.y), 1.0, 1e-12, "pocket %d", k);
            cr_assert_float_eq(p->axis.x * ab.x + p->axis.y * ab.y, 0.0, 1e-12, "pocket %d", k);
            cr_assert_gt(p->axis.x * mid.x + p->axis.y * mid.y, 0.0, "pocket %d: axis towards the table", k);
            /* the centre on the axis, shelf + radius behind the middle of the mouth */
            const vec3 mc = v3(p->centre.x - mid.x, p->centre.y - mid.y, 0);
            cr_assert_float_eq(mc.x * p->axis.y - mc.y * p->axis.x, 0.0, 1e-12, "pocket %d: centre off the axis", k);
            cr_assert_float_eq(mc.x * p->axis.x + mc.y * p->axis.y, shelf + p->radius, 1e-12, "pocket %d", k);
            /* the hole of the table's radius (TP 3.6 / 3.5), touching the axis at the shelf depth,
             * and taking in both jaws' back ends, so that the throat opens onto the hole */
            cr_assert_float_eq(p->radius, p->corner ? t.corner_hole : t.side_hole, 1e-15, "pocket %d: radius", k);
            const vec3 edge = v3(mid.x + shelf * p->axis.x, mid.y + shelf * p->axis.y, 0);
            cr_assert_float_eq(dist(p->centre, edge), p->radius, 1e-12, "pocket %d: the drop edge", k);
            cr_assert_lt(dist(p->centre, p->back_a), p->radius, "pocket %d: back end a outside the hole", k);
            cr_assert_lt(dist(p->centre, p->back_b), p->radius, "pocket %d: back end b outside the hole", k);
        }
    }
}

/* the index of column name in a CSV header line, or -1 */
static int column(const char *header, const char *name)
{
    int k = 0;
    for (const char *p = header; *p; k++) {
        const char *e = strpbrk(p, ",\n");
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (n == strlen(name) && !strncmp(p, name, n)) return k;
        if (!e || *e == '\n') break;
        p = e + 1;
    }
    return -1;
}

/* field k of a CSV line (no quoted fields), as a long */
static long field(const char *line, int k)
{
    for (int i = 0; i < k; i++) line = strchr(line, ',') + 1;
    return strtol(line, NULL, 10);
}

/* A study's manifest says, per job, how many events the simulation processed and how many were
 * ball-ball collisions, cushion contacts (segments and jaw points) and pockets. Each is counted
 * here from the event list that breakshot-sim writes for the job's scene, written by hand. */
Test(survivors, study_manifest_event_counts_are_the_simulators)
{
    static const char *scene_fmt = "table:\n  kind: pool\nshot:\n  ball: 0\n  speed: %s\n  aim: %s\nsim:\n  until: 30\n"
                                   "balls:\n  - {number: 0, at: [-0.6, 0.0]}\n  - {number: 1, at: [0.3, 0.01]}\n"
                                   "  - {number: 2, at: [0.5, -0.1]}\n";
    static const char *speeds[] = {"2", "6"}, *aims[] = {"0", "10", "40"};
    char *dir = tu_tempdir();
    char text[1024];
    snprintf(text, sizeof text, scene_fmt, "1", "0");
    free(tu_write_file(dir, "three.yaml", text));
    free(tu_write_file(dir, "s.yaml", "base: three.yaml\nvary:\n  shot.speed: [2, 6]\n  shot.aim: [0, 10, 40]\n"
                                      "outputs: [summary]\n"));
    char *study = tu_program("breakshot-study"), *sim = tu_program("breakshot-sim");
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' s.yaml -o out", dir, study);
    char *log = NULL;
    cr_assert_eq(tu_run(cmd, &log), 0, "%s", log);
    free(log);
    snprintf(cmd, sizeof cmd, "%s/out/manifest.csv", dir);
    char *m = tu_read_file(cmd);
    cr_assert_not_null(m);
    const int c_job = column(m, "job"), c_ev = column(m, "sim_events"), c_bb = column(m, "ball_ball"),
              c_cu = column(m, "cushion"), c_po = column(m, "pocketed");
    cr_assert(c_job >= 0 && c_ev >= 0 && c_bb >= 0 && c_cu >= 0 && c_po >= 0, "%s", m);
    int jobs = 0, balls = 0, cushions = 0, pockets = 0;
    for (const char *row = strchr(m, '\n') + 1; *row; row = strchr(row, '\n') + 1, jobs++) {
        const long j = field(row, c_job);
        cr_assert(j >= 0 && j < 6, "%s", row);
        /* the grid's order: the first key varies slowest (docs/study.md) */
        snprintf(text, sizeof text, scene_fmt, speeds[j / 3], aims[j % 3]);
        free(tu_write_file(dir, "job.yaml", text));
        snprintf(cmd, sizeof cmd, "cd '%s' && '%s' job.yaml -o t.csv --events e.csv", dir, sim);
        cr_assert_eq(tu_run(cmd, &log), 0, "%s", log);
        free(log);
        snprintf(cmd, sizeof cmd, "%s/e.csv", dir);
        char *ev = tu_read_file(cmd);
        cr_assert_not_null(ev);
        long n = 0, bb = 0, cu = 0, po = 0;
        for (const char *l = strchr(ev, '\n') + 1; *l; l = strchr(l, '\n') + 1) {
            const char *type = strchr(l, ',') + 1;
            n++;
            bb += !strncmp(type, "ball,", 5);
            cu += !strncmp(type, "cushion,", 8) || !strncmp(type, "point,", 6);
            po += !strncmp(type, "pocket,", 7);
        }
        free(ev);
        cr_expect_eq(field(row, c_ev), n, "job %ld: sim_events", j);
        cr_expect_eq(field(row, c_bb), bb, "job %ld: ball_ball", j);
        cr_expect_eq(field(row, c_cu), cu, "job %ld: cushion", j);
        cr_expect_eq(field(row, c_po), po, "job %ld: pocketed", j);
        balls += bb > 0, cushions += cu > 0, pockets += po > 0;
    }
    cr_assert_eq(jobs, 6);
    /* the grid is chosen so that each count is nonzero somewhere and differs between jobs */
    cr_assert(balls > 0 && balls < 6 && cushions > 0 && pockets > 0 && pockets < 6, "%d %d %d", balls, cushions, pockets);
    free(m), free(study), free(sim), free(dir);
}

/* Generated mutant g70 (lib/api.c, bs_simulate's check of dt flipped) survived the API's suites:
 * no test ran the step integrator through bs_simulate with a dt it accepts. The smallest dt it
 * takes (1e-9 s, header) runs 1000 steps in 1 us; at 1e-4 s a straight shot comes to rest within
 * 1 mm of where the event integrator puts it (the step integrator is first order in dt:
 * sim_step/cut_shot_converges_at_first_order). */
Test(survivors, the_step_integrator_runs_through_the_api)
{
    static const char *text = "table: {kind: pool}\nshot: {ball: 0, speed: 1.5, aim: 0}\n"
                              "balls:\n  - {number: 0, at: [-0.6, 0.1]}\n";
    bs_scene *s;
    bs_error e;
    cr_assert_eq(bs_scene_from_yaml(text, (size_t)-1, "x.yaml", &s, &e), BS_OK, "%s", e.message);
    bs_sim_def d = bs_sim_def_default(s);
    d.integrator = BS_INTEGRATOR_STEP;
    d.dt = 1e-9;
    d.until = 1e-6;
    bs_traj *t;
    bs_sim_stats st;
    cr_assert_eq(bs_simulate(s, &d, &t, &st, &e), BS_OK, "%s", e.message);
    cr_expect(st.steps >= 999 && st.steps <= 1001, "%ld steps of 1 ns in 1 us", st.steps);
    bs_traj_free(t);
    double p[2][3], q[4];
    for (int k = 0; k < 2; k++) {
        d = bs_sim_def_default(s);
        if (k) d.integrator = BS_INTEGRATOR_STEP, d.dt = 1e-4;
        cr_assert_eq(bs_simulate(s, &d, &t, &st, &e), BS_OK, "%s", e.message);
        cr_assert(st.at_rest, "integrator %d: the ball comes to rest", k);
        cr_assert_eq(st.steps > 0, k == 1);
        cr_assert_eq(bs_traj_pose(t, 0, st.end_time, p[k], q, &e), BS_OK, "%s", e.message);
        bs_traj_free(t);
    }
    cr_expect(hypot(p[1][0] - p[0][0], p[1][1] - p[0][1]) < 1e-3, "step (%g, %g), event (%g, %g)", p[1][0], p[1][1],
              p[0][0], p[0][1]);
    cr_expect(hypot(p[0][0] + 0.6, p[0][1] - 0.1) > 0.1, "the ball moved: (%g, %g)", p[0][0], p[0][1]);
    bs_scene_free(s);
}
