/* test_sim_group.c — simultaneous ball–ball contacts solved jointly: the mirror-symmetric
 * double hit against its closed form, symmetry with friction and spin, momentum and energy over
 * random groups, Newton's restitution at every active contact, a 7-ball chain against the 1D pair
 * law (the last ball at v·((1 + e)/2)^7). */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>

#include "internal.h"
#include "test_sim_util.h"


static double ball_energy(const sim_ball_info *b, double m)
{
    return 0.5 * m * v3_dot(b->v, b->v) + 0.2 * m * b->radius * b->radius * v3_dot(b->w, b->w);
}

/* The cue ball on y = 0 moving +x at v strikes two touching balls at (0, ±R): at contact the cue
 * centre is at (−√3 R, 0), so the contact normals point at ±30°.
 *
 * Worked check (equal masses m, e = 1, no friction). By symmetry λ1 = λ2 = λ. The approach speed
 * of each contact is v·cos30°; the joint system A λ = b has A_11 = A_22 = 2/m and
 * A_12 = (n1·n2)/m = cos60°/m (the two contacts share the cue ball), b = (1 + e)·v·cos30°, so
 *     λ/m·(2 + cos60°) = (1 + e)·v·cos30°,   λ/m = (1 + e)·v·cos30°/(1 + 2cos²30°)
 * (2 + cos60° = 1 + 2cos²30°). With e = 1: λ/m = 2·0.8660·v/2.5 = 0.6928 v. Each struck ball
 * leaves along its normal (±30°) at λ/m; the cue ball keeps v − 2·(λ/m)·cos30° = v − 1.2 v =
 * −0.2 v. Kinetic energy: 0.04 + 2·0.48 = 1 (× ½ m v²), conserved. */
Test(sim_group, double_hit_matches_the_closed_form)
{
    double es[3] = {1.0, 0.95, 0.6};
    for (int a = 0; a < 3; a++) {
        double e = es[a], v = 2.0;
        scene_physics ph = tu_physics_frictionless(e, 0.0);
        sim_ball_def b[3] = {tu_ball(0, -0.5, 0.0), tu_ball(1, 0.0, T_R), tu_ball(2, 0.0, -T_R)};
        b[0].v = v3(v, 0, 0);
        sim_world *w = tu_cloth_world(b, 3, &ph);
        cr_assert_not_null(w);
        sim_run(w, 0.5);
        sim_stats st = sim_get_stats(w);
        cr_assert_eq(st.collisions, 2, "e %g: %ld collisions", e, st.collisions);
        cr_assert_eq(st.groups, 1);
        double c30 = cos(PI / 6), lm = (1 + e) * v * c30 / (1 + 2 * c30 * c30);
        sim_ball_info c = sim_ball(w, 0), p = sim_ball(w, 1), q = sim_ball(w, 2);
        /* (1e-10: at contact the balls are set 1 pm apart, contact by contact, which turns the
         * normals by ~1e-11 and leaves a mirror asymmetry of ~1e-12 m/s) */
        cr_assert_float_eq(c.v.x, v - 2 * lm * c30, 1e-10, "e %g: cue %.17g", e, c.v.x);
        cr_assert_float_eq(c.v.y, 0.0, 1e-11, "e %g: cue v.y %.17g, %.17g %.17g", e, c.v.y, p.v.y, q.v.y);
        cr_assert_float_eq(p.v.x, lm * c30, 1e-10);
        cr_assert_float_eq(p.v.y, lm * 0.5, 1e-10);
        cr_assert_float_eq(q.v.x, p.v.x, 1e-11);
        cr_assert_float_eq(q.v.y, -p.v.y, 1e-11);
        if (e == 1.0) {
            cr_assert_float_eq(c.v.x, -0.2 * v, 1e-10);
            double m = ph.mass, e1 = ball_energy(&c, m) + ball_energy(&p, m) + ball_energy(&q, m);
            cr_assert_float_eq(e1 / (0.5 * m * v * v), 1.0, 1e-12);
        }
        /* Newton's restitution at both contacts at once */
        vec3 n1 = v3(c30, 0.5, 0), n2 = v3(c30, -0.5, 0);
        cr_assert_float_eq(v3_dot(v3_sub(p.v, c.v), n1), e * v * c30, 1e-10);
        cr_assert_float_eq(v3_dot(v3_sub(q.v, c.v), n2), e * v * c30, 1e-10);
        sim_destroy(w);
    }
}

/* Mirror y -> -y: positions and velocities flip y; the angular velocity (a pseudo-vector) becomes
 * (−w_x, w_y, −w_z). */
static void assert_mirror(const sim_ball_info *p, const sim_ball_info *q, const char *what)
{
    cr_assert_float_eq(p->p.x, q->p.x, 1e-9, "%s: x %.17g %.17g", what, p->p.x, q->p.x);
    cr_assert_float_eq(p->p.y, -q->p.y, 1e-9, "%s: y %.17g %.17g", what, p->p.y, q->p.y);
    cr_assert_float_eq(p->v.x, q->v.x, 1e-9, "%s", what);
    cr_assert_float_eq(p->v.y, -q->v.y, 1e-9, "%s", what);
    cr_assert_float_eq(p->w.x, -q->w.x, 1e-9, "%s", what);
    cr_assert_float_eq(p->w.y, q->w.y, 1e-9, "%s", what);
    cr_assert_float_eq(p->w.z, -q->w.z, 1e-9, "%s", what);
    cr_assert_eq(p->state, q->state, "%s", what);
}

Test(sim_group, double_hit_stays_mirror_symmetric_with_friction_and_spin)
{
    /* the brief's set-up (cue on y = 0 at 2 m/s), with the default cloth and ball friction, and
     * with stun, follow and draw (w_y is its own mirror image), run until everything rests */
    double spins[3] = {0.0, 2.0 / T_R, -1.5 / T_R};
    double mus[2] = {0.0, 0.06};
    for (int s = 0; s < 3; s++)
        for (int f = 0; f < 2; f++) {
            scene_physics ph;
            sim_default_physics(&ph);
            ph.mu_ball = mus[f];
            ph.ball_friction = SCENE_BALL_FRICTION_CONSTANT;
            sim_ball_def b[3] = {tu_ball(0, -0.5, 0.0), tu_ball(1, 0.0, T_R), tu_ball(2, 0.0, -T_R)};
            b[0].v = v3(2.0, 0, 0);
            b[0].w = v3(0, spins[s], 0);
            sim_world *w = tu_cloth_world(b, 3, &ph);
            sim_run(w, 60.0);
            cr_assert(sim_at_rest(w));
            sim_ball_info c = sim_ball(w, 0), p = sim_ball(w, 1), q = sim_ball(w, 2);
            char what[64];
            snprintf(what, sizeof what, "spin %g mu %g", spins[s], mus[f]);
            cr_assert_float_eq(c.p.y, 0.0, 1e-9, "%s: cue ends %.3g m off the line", what, c.p.y);
            assert_mirror(&p, &q, what);
            sim_destroy(w);
        }
}

Test(sim_group, symmetric_star_stays_symmetric)
{
    /* the cue hits ball 1 head-on; ball 1 touches balls 2 and 3 at ±30° behind it: round one is
     * the head-on hit, round two (same instant) pushes 2 and 3 jointly */
    scene_physics ph;
    sim_default_physics(&ph);
    double s3 = sqrt(3.0);
    sim_ball_def b[4] = {tu_ball(0, -0.6, 0.0), tu_ball(1, 0.0, 0.0), tu_ball(2, s3 * T_R, T_R),
                         tu_ball(3, s3 * T_R, -T_R)};
    b[0].v = v3(3.0, 0, 0);
    sim_world *w = tu_cloth_world(b, 4, &ph);
    sim_run(w, 60.0);
    cr_assert(sim_at_rest(w));
    cr_assert_geq(sim_get_stats(w).groups, 1);
    sim_ball_info c = sim_ball(w, 0), o = sim_ball(w, 1), p = sim_ball(w, 2), q = sim_ball(w, 3);
    cr_assert_float_eq(c.p.y, 0.0, 1e-9);
    cr_assert_float_eq(o.p.y, 0.0, 1e-9);
    assert_mirror(&p, &q, "star");
    sim_destroy(w);
}

Test(sim_group, momentum_conserved_energy_never_increases_at_a_group)
{
    /* frictionless cloth (nothing but the collision changes momentum), ball friction and spin on:
     * measure momentum and energy just before and just after the double hit */
    uint64_t s = 11;
    for (int k = 0; k < 200; k++) {
        scene_physics ph = tu_physics_frictionless(0.5 + 0.5 * tu_rand(&s), 0.2 * tu_rand(&s));
        sim_ball_def b[3] = {tu_ball(0, -0.5, 0.0), tu_ball(1, 0.0, T_R), tu_ball(2, 0.0, -T_R)};
        double v = 0.5 + 5 * tu_rand(&s);
        b[0].v = v3(v, 0, 0);
        b[0].w = v3(400 * tu_rand(&s) - 200, 400 * tu_rand(&s) - 200, 400 * tu_rand(&s) - 200);
        b[1].w = v3(100 * tu_rand(&s) - 50, 100 * tu_rand(&s) - 50, 100 * tu_rand(&s) - 50);
        sim_world *w = tu_cloth_world(b, 3, &ph);
        double tc = (0.5 - sqrt(3.0) * T_R) / v;
        sim_run(w, tc * (1 - 1e-9));
        cr_assert_eq(sim_get_stats(w).collisions, 0);
        vec3 p0 = v3(0, 0, 0);
        double e0 = 0;
        for (int i = 0; i < 3; i++) {
            sim_ball_info bi = sim_ball(w, i);
            p0 = v3_add(p0, bi.v);
            e0 += ball_energy(&bi, ph.mass);
        }
        sim_run(w, tc * (1 + 1e-9));
        cr_assert_eq(sim_get_stats(w).collisions, 2, "case %d", k);
        vec3 p1 = v3(0, 0, 0);
        double e1 = 0;
        for (int i = 0; i < 3; i++) {
            sim_ball_info bi = sim_ball(w, i);
            p1 = v3_add(p1, bi.v);
            e1 += ball_energy(&bi, ph.mass);
        }
        cr_assert_float_eq(p1.x, p0.x, 1e-12, "case %d", k);
        cr_assert_float_eq(p1.y, p0.y, 1e-12, "case %d", k);
        cr_assert_leq(e1, e0 * (1 + 1e-12), "case %d: %.17g > %.17g", k, e1, e0);
        sim_destroy(w);
    }
}

/* Random groups solved directly: a centre ball touched by up to four balls (at least 60° apart, so
 * they do not overlap), some of those touching one more ball, random velocities, spins, e, μ. */
Test(sim_group, random_groups_conserve_momentum_dissipate_and_restitute)
{
    char err[256];
    sim_ball_def bl[9];
    for (int i = 0; i < 9; i++) bl[i] = tu_ball(i, 0.2 * i, 0.0);
    sim_world_def def = sim_default_world_def();
    def.table.kind = SCENE_TABLE_CLOTH;
    def.nballs = 9;
    def.balls = bl;
    sim_world *w = sim_create(&def, err, sizeof err);
    cr_assert_not_null(w, "%s", err);
    uint64_t s = 5;
    double m = def.physics.mass;
    long solved_many = 0;
    for (int it = 0; it < 20000; it++) {
        vec3 r[9], v[9], om[9];
        int nb = 1;
        r[0] = v3(0, 0, T_R);
        int around = 1 + (int)(4 * tu_rand(&s));
        double a0 = 2 * PI * tu_rand(&s);
        for (int k = 0; k < around; k++) {
            double a = a0 + k * (2 * PI / around) * (around > 1 ? 1.0 : 0.0) + 0.3 * (tu_rand(&s) - 0.5);
            r[nb++] = v3(2 * T_R * cos(a), 2 * T_R * sin(a), T_R);
            if (tu_rand(&s) < 0.4) { /* a second ball behind it, on the same line */
                r[nb] = v3(4 * T_R * cos(a), 4 * T_R * sin(a), T_R);
                nb++;
            }
        }
        for (int i = 0; i < nb; i++) {
            v[i] = v3(6 * tu_rand(&s) - 3, 6 * tu_rand(&s) - 3, 0);
            om[i] = v3(300 * tu_rand(&s) - 150, 300 * tu_rand(&s) - 150, 300 * tu_rand(&s) - 150);
        }
        sim_contact c[16];
        int nc = 0;
        for (int i = 0; i < nb; i++)
            for (int j = i + 1; j < nb; j++)
                if (fabs(hypot(r[i].x - r[j].x, r[i].y - r[j].y) - 2 * T_R) < 1e-12)
                    c[nc++] = (sim_contact){.a = i, .b = j, .i = i, .j = j};
        double e = 0.5 + 0.5 * tu_rand(&s);
        w->ph.mu_ball = tu_rand(&s) < 0.3 ? 0.0 : 0.3 * tu_rand(&s);
        /* the constant model when frictionless (checked below), else either model */
        w->ph.ball_friction = w->ph.mu_ball == 0.0 || it % 2 ? SCENE_BALL_FRICTION_CONSTANT : SCENE_BALL_FRICTION_SPEED;
        vec3 p0 = v3(0, 0, 0), v0[9];
        double e0 = 0, approach0[16];
        for (int i = 0; i < nb; i++) {
            p0 = v3_add(p0, v[i]);
            e0 += 0.5 * m * v3_dot(v[i], v[i]) + 0.2 * m * T_R * T_R * v3_dot(om[i], om[i]);
            v0[i] = v[i];
        }
        for (int k = 0; k < nc; k++)
            approach0[k] = v3_dot(v3_sub(v[c[k].a], v[c[k].b]), v3_norm(v3_sub(r[c[k].b], r[c[k].a])));
        int nimp = sim_resolve_group(w, e, r, v, om, c, nc);
        if (nimp >= 3) solved_many++;
        vec3 p1 = v3(0, 0, 0);
        double e1 = 0;
        for (int i = 0; i < nb; i++) {
            p1 = v3_add(p1, v[i]);
            e1 += 0.5 * m * v3_dot(v[i], v[i]) + 0.2 * m * T_R * T_R * v3_dot(om[i], om[i]);
        }
        cr_assert_float_eq(p1.x, p0.x, 1e-11, "it %d", it);
        cr_assert_float_eq(p1.y, p0.y, 1e-11, "it %d", it);
        cr_assert_leq(e1, e0 * (1 + 1e-12), "it %d (%d contacts, mu %g): %.17g > %.17g", it, nc, w->ph.mu_ball, e1, e0);
        for (int k = 0; k < nc; k++) {
            cr_assert_geq(c[k].lambda, 0.0);
            if (c[k].lambda > 0.0) cr_assert_gt(approach0[k], 0.0, "an impulse at a contact that did not approach");
            if (w->ph.mu_ball == 0.0 && c[k].lambda > 0.0) {
                /* Newton's restitution at every active contact at once */
                double sep = v3_dot(v3_sub(v[c[k].b], v[c[k].a]), v3_norm(v3_sub(r[c[k].b], r[c[k].a])));
                cr_assert_float_eq(sep, e * approach0[k], 1e-10, "it %d contact %d", it, k);
            }
        }
        (void)v0;
    }
    cr_assert_gt(solved_many, 100);
    sim_destroy(w);
}

/* A 7-ball frozen chain hit head-on at v by the cue ball (8 balls in a line, no friction anywhere):
 * every contact is a pair on one line, so each collision is the 1D pair law for equal masses,
 *     u_a' = a·u_a + b·u_b,  u_b' = b·u_a + a·u_b,   a = (1 − e)/2, b = (1 + e)/2,
 * and the touching pairs that approach afterwards collide at the same instant, lowest pair first
 * (the event order). Closed forms: the front ball k is struck once, by ball k − 1 carrying v·b^(k−1)
 * (the ball behind it carries a·b^(k−1)·v < b^k·v and cannot catch up), so the last ball leaves at
 * v·b^7 exactly; e = 1 gives a = 0, b = 1: one collision per ball, the others stop. For e < 1 the
 * residuals a·b^(k−1)·v left behind run back down the chain; their end state is computed here by
 * applying the pair law in that order until no pair approaches (1D arithmetic only: no geometry,
 * no event finding, no group solver). */
static int chain_1d(double e, double v, int n, double *u)
{
    const double a = 0.5 * (1 - e), b = 0.5 * (1 + e);
    int ncoll = 0;
    u[0] = v;
    for (int i = 1; i < n; i++) u[i] = 0.0;
    for (;;) {
        int k = -1;
        for (int i = 0; i + 1 < n && k < 0; i++)
            if (u[i] > u[i + 1]) k = i;
        if (k < 0) return ncoll;
        double ua = u[k], ub = u[k + 1];
        u[k] = a * ua + b * ub;
        u[k + 1] = b * ua + a * ub;
        ncoll++;
    }
}

Test(sim_group, seven_ball_cradle_against_the_pair_law)
{
    const double es[2] = {1.0, 0.95}, v = 2.0;
    for (int c = 0; c < 2; c++) {
        const double e = es[c];
        scene_physics ph = tu_physics_frictionless(e, 0.0);
        sim_ball_def b[8];
        b[0] = tu_ball(0, -0.5, 0.0);
        b[0].v = v3(v, 0, 0);
        for (int i = 1; i < 8; i++) b[i] = tu_ball(i, 2 * T_R * (i - 1), 0.0);
        sim_world *w = tu_cloth_world(b, 8, &ph);
        double tc = (0.5 - 2 * T_R) / v;
        sim_run(w, tc + 1e-9);
        sim_stats st = sim_get_stats(w);
        double u[8];
        int ncoll = chain_1d(e, v, 8, u);
        cr_assert_eq(st.groups, 0, "e %g: a chain is resolved pair by pair, round by round", e);
        cr_assert_eq(st.collisions, ncoll, "e %g: %ld collisions, the pair law needs %d", e, st.collisions, ncoll);
        double last = sim_ball(w, 7).v.x;
        cr_assert_float_eq(last, v * pow(0.5 * (1 + e), 7), 1e-12 * v, "e %g: last ball %.17g", e, last);
        cr_assert_float_eq(u[7], v * pow(0.5 * (1 + e), 7), 1e-12 * v);
        double p = 0;
        for (int i = 0; i < 8; i++) {
            sim_ball_info bi = sim_ball(w, i);
            p += bi.v.x;
            cr_assert_float_eq(bi.v.y, 0.0, 0.0, "e %g: ball %d left the line", e, i);
            if (e == 1.0) cr_assert_eq(u[i], i == 7 ? v : 0.0);
            cr_assert(fabs(bi.v.x - u[i]) <= 1e-12 * fabs(u[i]) + 1e-15, "e %g: ball %d at %.17g, the pair law %.17g",
                      e, i, bi.v.x, u[i]);
            if (i > 0) cr_assert_geq(bi.v.x, sim_ball(w, i - 1).v.x, "e %g: ball %d still approaches ball %d", e, i - 1, i);
        }
        cr_assert_float_eq(p, v, 1e-12);
        if (e == 1.0) cr_assert_eq(ncoll, 7);
        sim_destroy(w);
    }
}

Test(sim_group, frozen_rack_hit_on_its_axis_breaks_mirror_symmetrically)
{
    /* A frozen 15-ball triangle laid out exactly mirror-symmetric (row r, place k at y = (2k − r)R),
     * hit by a stun cue ball on its axis at 11 m/s, on a plain cloth: every instant of the break is
     * a chain of groups (head ball, then the 2nd row jointly, ...), and the result is the mirror
     * image of itself. Sequential impulses in index order ended 148 m (!) off here. Tolerance 1e-8 m
     * for balls that travel up to ~90 m on the endless cloth (measured: 3e-10 m). */
    scene_physics ph;
    sim_default_physics(&ph);
    sim_ball_def b[16];
    int n = 0, mirror[16];
    b[n] = tu_ball(0, -0.9, 0.0);
    mirror[n++] = 0;
    for (int row = 0; row < 5; row++)
        for (int k = 0; k <= row; k++) {
            b[n] = tu_ball(n, 0.635 + row * sqrt(3.0) * T_R, (2 * k - row) * T_R);
            mirror[n++] = 1 + row * (row + 1) / 2 + (row - k);
        }
    b[0].v = v3(11.0, 0, 0);
    char err[256];
    sim_world_def def = sim_default_world_def();
    def.table.kind = SCENE_TABLE_CLOTH;
    def.physics = ph;
    def.nballs = n;
    def.balls = b;
    def.check_invariants = 1;
    sim_world *w = sim_create(&def, err, sizeof err);
    cr_assert_not_null(w, "%s", err);
    sim_run(w, 300.0);
    cr_assert(sim_at_rest(w));
    sim_stats st = sim_get_stats(w);
    cr_assert_gt(st.groups, 0);
    cr_assert_eq(st.invariant_failures, 0);
    cr_assert_eq(st.energy_increases, 0);
    double worst = 0.0;
    for (int i = 0; i < n; i++) {
        sim_ball_info p = sim_ball(w, i), q = sim_ball(w, mirror[i]);
        worst = fmax(worst, fmax(fabs(p.p.x - q.p.x), fabs(p.p.y + q.p.y)));
    }
    cr_log_info("frozen rack: mirror asymmetry %.3g m, %ld groups, %ld collisions", worst, st.groups, st.collisions);
    cr_assert_lt(worst, 1e-8, "mirror asymmetry %.3g m", worst);
    sim_destroy(w);
}
