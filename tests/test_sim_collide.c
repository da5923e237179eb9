/* test_sim_collide.c — collisions against closed forms: the head-on stun, the 90° rule, momentum
 * and energy at every collision, the cushion rebound of Han 2005 written out component-wise. */
#include <criterion/criterion.h>
#include <math.h>

#include "internal.h"
#include "test_sim_util.h"


Test(sim_collide, head_on_stun_leaves_one_plus_e_over_two)
{
    double es[3] = {0.92, 0.95, 1.0}, mus[2] = {0.0, 0.06};
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 2; b++) {
            scene_physics ph = tu_physics_frictionless(es[a], mus[b]);
            sim_ball_def bl[2] = {tu_ball(0, -0.5, 0.1), tu_ball(1, 0.0, 0.1)};
            double v = 3.0;
            bl[0].v = v3(v, 0, 0); /* stun: no spin at impact */
            sim_world *w = tu_cloth_world(bl, 2, &ph);
            sim_run(w, 1.0);
            cr_assert_eq(sim_get_stats(w).collisions, 1);
            sim_ball_info c = sim_ball(w, 0), o = sim_ball(w, 1);
            cr_assert_float_eq(o.v.x, 0.5 * (1 + es[a]) * v, 1e-13);
            cr_assert_float_eq(c.v.x, 0.5 * (1 - es[a]) * v, 1e-13);
            cr_assert_float_eq(o.v.y, 0.0, 1e-15); /* no throw head-on */
            cr_assert_float_eq(v3_len(o.w), 0.0, 1e-12);
            sim_destroy(w);
        }
}

Test(sim_collide, stun_cut_shots_separate_at_90_degrees)
{
    scene_physics ph = tu_physics_frictionless(1.0, 0.0);
    for (int k = 1; k < 18; k++) {
        double cut = k * 5.0 * PI / 180.0; /* 5 … 85 degrees */
        double b_off = 2 * T_R * sin(cut);  /* offset of the object ball from the cue ball's line */
        sim_ball_def bl[2] = {tu_ball(0, -0.4, 0.0), tu_ball(1, 0.0, b_off)};
        bl[0].v = v3(2.0, 0, 0);
        sim_world *w = tu_cloth_world(bl, 2, &ph);
        sim_run(w, 1.0);
        cr_assert_eq(sim_get_stats(w).collisions, 1);
        sim_ball_info c = sim_ball(w, 0), o = sim_ball(w, 1);
        cr_assert_float_eq(v3_dot(c.v, o.v) / 4.0, 0.0, 1e-12, "cut %d deg", k * 5);
        /* the object ball leaves along the line of centres at v·cos(cut) */
        cr_assert_float_eq(v3_len(o.v), 2.0 * cos(cut), 1e-9);
        cr_assert_float_eq(atan2(o.v.y, o.v.x), cut, 1e-9);
        sim_destroy(w);
    }
}

/* Cut-induced throw, the ball–ball friction model of docs/physics.md (Alciatore TP A.14): a stun
 * cue ball at v meets the object ball at cut angle φ (the line of centres n at +φ from the cue
 * ball's path). Normal impulse Pn = m/2·(1 + e)·v cos φ along n; the contact points slip at
 * |u_t| = v sin φ along t = (sin φ, −cos φ) (no spin; the normal impulse changes no slip); the
 * friction impulse on the object ball is min(μ·Pn, m·|u_t|/7) along t. So the object ball leaves
 * at Pn/m along n plus F/m along t: thrown by atan(F/Pn) = atan(min(μ, 2 tan φ/(7(1 + e)))) from
 * n, towards the cue ball's path, at speed sqrt(Pn² + F²)/m. Both regimes: μ = 0.06 slides at a
 * 30° cut (2 tan 30°/(7·1.95) = 0.0846 > μ), μ = 0.2 sticks there. */
Test(sim_collide, cut_induced_throw_matches_the_friction_model)
{
    const double mus[2] = {0.06, 0.2}, e = 0.95, v = 2.0;
    for (int a = 0; a < 2; a++) {
        scene_physics ph = tu_physics_frictionless(e, mus[a]);
        double cut = 30.0 * PI / 180.0, yo = 2 * T_R * sin(cut);
        sim_ball_def bl[2] = {tu_ball(0, -0.4, 0.0), tu_ball(1, 0.0, yo)};
        bl[0].v = v3(v, 0, 0);
        sim_world *w = tu_cloth_world(bl, 2, &ph);
        sim_run(w, 1.0);
        cr_assert_eq(sim_get_stats(w).collisions, 1);
        sim_ball_info o = sim_ball(w, 1);
        /* the line of centres at contact, from the geometry as placed (yo is 2R sin φ rounded) */
        double cn = sqrt(4 * T_R * T_R - yo * yo) / (2 * T_R), sn = yo / (2 * T_R);
        double pn = 0.5 * (1 + e) * v * cn;         /* Pn/m */
        double f = fmin(mus[a] * pn, v * sn / 7.0); /* friction impulse / m */
        double want_throw = atan2(f, pn);
        if (a == 0) cr_assert_float_eq(want_throw, atan(mus[a]), 1e-15, "μ %g should slide", mus[a]);
        else cr_assert_lt(want_throw, atan(mus[a]), "μ %g should stick", mus[a]);
        double dir = atan2(o.v.y, o.v.x);
        cr_assert_float_eq(atan2(sn, cn) - dir, want_throw, 1e-12, "μ %g: throw %.17g rad, model %.17g rad", mus[a],
                           atan2(sn, cn) - dir, want_throw);
        cr_assert_float_eq(hypot(o.v.x, o.v.y), hypot(pn, f), 1e-12, "μ %g: speed %.17g, model %.17g", mus[a],
                           hypot(o.v.x, o.v.y), hypot(pn, f));
        /* the same velocity component-wise: Pn/m·n + F/m·t */
        cr_assert_float_eq(o.v.x, pn * cn + f * sn, 1e-12);
        cr_assert_float_eq(o.v.y, pn * sn - f * cn, 1e-12);
        sim_destroy(w);
    }
}

/* Throw with the default, speed-dependent ball friction (Alciatore TP A.14, fit to Marlow's
 * measurements): μ(v) = 0.00995 + 0.108·exp(−1.088 v), v the contact's slip speed at impact. For a
 * stun cut at φ the slip is |u_t| = v sin φ (the normal impulse changes no slip), so, as in the
 * test above, throw = atan(min(μ(v sin φ), 2 tan φ / (7 (1 + e)))). Written here from the
 * published constants, not the code's: slow cuts throw more than fast ones. */
Test(sim_collide, cut_induced_throw_falls_with_the_slip_speed)
{
    const double e = 0.95, speeds[4] = {0.3, 1.0, 3.0, 7.0}, cuts[5] = {10, 20, 30, 45, 70};
    double half_slow = 0.0, half_fast = 0.0;
    for (int a = 0; a < 4; a++)
        for (int b = 0; b < 5; b++) {
            scene_physics ph;
            sim_default_physics(&ph);
            ph.mu_slide = ph.mu_roll = ph.spin_decel = 0.0;
            ph.e_ball = e;
            double v = speeds[a], cut = cuts[b] * PI / 180.0, yo = 2 * T_R * sin(cut);
            sim_ball_def bl[2] = {tu_ball(0, -0.4, 0.0), tu_ball(1, 0.0, yo)};
            bl[0].v = v3(v, 0, 0);
            sim_world *w = tu_cloth_world(bl, 2, &ph);
            sim_run(w, 3.0);
            cr_assert_eq(sim_get_stats(w).collisions, 1, "v %g cut %g: %ld collisions", v, cuts[b], sim_get_stats(w).collisions);
            sim_ball_info o = sim_ball(w, 1);
            double cn = sqrt(4 * T_R * T_R - yo * yo) / (2 * T_R), sn = yo / (2 * T_R);
            double slip = v * sn, mu = 0.00995 + 0.108 * exp(-1.088 * slip);
            double want = atan(fmin(mu, 2 * (sn / cn) / (7 * (1 + e))));
            double got = atan2(sn, cn) - atan2(o.v.y, o.v.x);
            cr_assert_float_eq(got, want, 1e-12, "v %g cut %g: throw %.17g deg, model %.17g deg", v, cuts[b],
                               got / PI * 180, want / PI * 180);
            if (b == 2 && a == 0) half_slow = got;
            if (b == 2 && a == 3) half_fast = got;
            sim_destroy(w);
        }
    /* the published trend (TP A.14): about 5 degrees on a slow half-ball cut, about 1 on a fast one */
    cr_assert_gt(half_slow * 180 / PI, 4.5, "slow half-ball throw %g deg", half_slow * 180 / PI);
    cr_assert_lt(half_fast * 180 / PI, 1.5, "fast half-ball throw %g deg", half_fast * 180 / PI);
}

static double energy(double m, double R, vec3 v, vec3 w) { return 0.5 * m * v3_dot(v, v) + 0.2 * m * R * R * v3_dot(w, w); }

Test(sim_collide, momentum_conserved_energy_never_increases)
{
    /* random approaching pairs with random spins, resolved directly */
    char err[256];
    sim_ball_def bl[2] = {tu_ball(0, 0.0, 0.0), tu_ball(1, 0.5, 0.0)};
    sim_world_def def = sim_default_world_def();
    def.table.kind = SCENE_TABLE_CLOTH;
    def.nballs = 2;
    def.balls = bl;
    sim_world *w = sim_create(&def, err, sizeof err);
    uint64_t s = 99;
    double m = def.physics.mass;
    for (int k = 0; k < 20000; k++) {
        double a = 2 * PI * tu_rand(&s);
        vec3 ri = v3(0, 0, T_R), rj = v3(2 * T_R * cos(a), 2 * T_R * sin(a), T_R);
        vec3 vi = v3(8 * tu_rand(&s) - 4, 8 * tu_rand(&s) - 4, 0), vj = v3(4 * tu_rand(&s) - 2, 4 * tu_rand(&s) - 2, 0);
        vec3 wi = v3(400 * tu_rand(&s) - 200, 400 * tu_rand(&s) - 200, 400 * tu_rand(&s) - 200);
        vec3 wj = v3(400 * tu_rand(&s) - 200, 400 * tu_rand(&s) - 200, 400 * tu_rand(&s) - 200);
        w->ph.mu_ball = 0.2 * tu_rand(&s);
        w->ph.ball_friction = k % 2 ? SCENE_BALL_FRICTION_CONSTANT : SCENE_BALL_FRICTION_SPEED;
        w->ph.e_ball = 0.5 + 0.5 * tu_rand(&s);
        vec3 p0 = v3_add(vi, vj);
        double e0 = energy(m, T_R, vi, wi) + energy(m, T_R, vj, wj);
        double vn = v3_dot(v3_sub(vi, vj), v3_norm(v3_sub(rj, ri)));
        sim_resolve_balls(w, 0, 1, w->ph.e_ball, ri, rj, &vi, &wi, &vj, &wj);
        vec3 p1 = v3_add(vi, vj);
        double e1 = energy(m, T_R, vi, wi) + energy(m, T_R, vj, wj);
        cr_assert_float_eq(p1.x, p0.x, 1e-12);
        cr_assert_float_eq(p1.y, p0.y, 1e-12);
        cr_assert_leq(e1, e0 * (1 + 1e-12), "case %d: %.17g > %.17g", k, e1, e0);
        if (vn > 0) /* separating afterwards */
            cr_assert_leq(v3_dot(v3_sub(vi, vj), v3_norm(v3_sub(rj, ri))), 1e-12);
    }
    sim_destroy(w);
}

/* Han 2005 in the cushion frame, component-wise as in the paper (x into the cushion, y along it,
 * z up; θ the contact angle): slip s_x = v_x sinθ + R w_y, s_y = −v_y − R w_z cosθ + R w_x sinθ,
 * c = v_x cosθ; stick impulse |s|·2m/7, normal impulse (1+e)·m·c. Returns v after the impact. */
static void han(double vx, double vy, double wx, double wy, double wz, double e, double mu, double th, double m,
                double *vxo, double *vyo)
{
    double sx = vx * sin(th) + T_R * wy;
    double sy = -vy - T_R * wz * cos(th) + T_R * wx * sin(th);
    double c = vx * cos(th);
    double PN = (1 + e) * m * c;
    double PS = hypot(sx, sy) * 2.0 * m / 7.0;
    double PX, PY;
    if (PS <= mu * PN) { /* stick */
        PX = -sx * 2.0 * m / 7.0 * sin(th) - PN * cos(th);
        PY = sy * 2.0 * m / 7.0;
    } else {
        double ph = atan2(sy, sx);
        PX = -mu * PN * cos(ph) * sin(th) - PN * cos(th);
        PY = mu * PN * sin(ph);
    }
    *vxo = vx + PX / m;
    *vyo = vy + PY / m;
}

Test(sim_collide, cushion_rebound_follows_han_2005)
{
    scene_table t;
    table_defaults(&t);
    double th = asin((t.cushion_height - T_R) / T_R);
    double mus[2] = {0.2, 0.02}; /* stick and slide regimes */
    for (int a = 0; a < 2; a++)
        for (int k = 0; k < 6; k++) {
            double inc = k * 10.0 * PI / 180.0; /* angle of incidence from the normal */
            scene_physics ph = tu_physics_frictionless(0.95, 0.0);
            ph.mu_cushion = mus[a];
            ph.e_cushion = 0.85;
            char err[256];
            sim_ball_def b[1] = {tu_ball(0, 0.6, -0.35)};
            double v = 2.0;
            b[0].v = v3(v * cos(inc), v * sin(inc), 0); /* towards the +x end rail (x into the cushion) */
            sim_world_def def = sim_default_world_def();
            def.physics = ph;
            def.physics.cushion_model = SCENE_CUSHION_HAN; /* the expectations are Han 2005's */
            def.nballs = 1;
            def.balls = b;
            sim_world *w = sim_create(&def, err, sizeof err);
            cr_assert_not_null(w, "%s", err);
            double t_hit = (1.27 - T_R * cos(th) - 0.6) / (v * cos(inc));
            sim_run(w, t_hit + 1e-3);
            long n;
            const bs_event *e = sim_events(w, &n);
            cr_assert_eq(e[n - 1].type, BS_EVENT_CUSHION);
            cr_assert_float_eq(e[n - 1].t, t_hit, 1e-12);
            double vxo, vyo;
            /* in the cushion frame of the +x rail: y along the rail is the world's -y... the frame is
             * right-handed with x into the cushion and z up, so y_c = y_world */
            han(v * cos(inc), v * sin(inc), 0, 0, 0, 0.85, mus[a], th, ph.mass, &vxo, &vyo);
            sim_ball_info bi = sim_ball(w, 0);
            cr_assert_float_eq(bi.v.x, vxo, 1e-12, "mu %g inc %d: %.17g vs %.17g", mus[a], k * 10, bi.v.x, vxo);
            cr_assert_float_eq(bi.v.y, vyo, 1e-12, "mu %g inc %d: %.17g vs %.17g", mus[a], k * 10, bi.v.y, vyo);
            cr_assert_lt(bi.v.x, 0.0);
            sim_destroy(w);
        }
}

Test(sim_collide, cushion_rebound_with_spin_follows_han_2005)
{
    /* random incidence, speed and spin (all three components) on a frictionless cloth (the spin
     * reaches the cushion unchanged), at the +x end rail (cushion frame = world frame) and the +y
     * side rail (x_c = +y, y_c = −x: a quarter turn, which also checks the code's rotation) */
    scene_table t;
    table_defaults(&t);
    double th = asin((t.cushion_height - T_R) / T_R);
    uint64_t s = 77;
    int nstick = 0, nslide = 0;
    for (int k = 0; k < 400; k++) {
        int side_rail = k & 1;
        scene_physics ph = tu_physics_frictionless(0.95, 0.0);
        ph.mu_cushion = k % 4 < 2 ? 0.2 : 0.05 * tu_rand(&s);
        ph.e_cushion = 0.6 + 0.3 * tu_rand(&s);
        /* up to 50° at the side rail (from x = 0.3 away from the side pocket), 30° at the end
         * rail (from y = 0: it reaches the rail inside its straight part) */
        double inc = (tu_rand(&s) * 2 - 1) * (side_rail ? 50.0 : 30.0) * PI / 180.0, v = 0.5 + 3.0 * tu_rand(&s);
        /* in the cushion frame */
        vec3 vc = v3(v * cos(inc), v * sin(inc), 0);
        vec3 wc = v3(300 * tu_rand(&s) - 150, 300 * tu_rand(&s) - 150, 300 * tu_rand(&s) - 150);
        if (side_rail) vc.y = -fabs(vc.y); /* world +x: away from the side pocket */
        char err[256];
        sim_ball_def b[1] = {tu_ball(0, side_rail ? 0.3 : 0.6, side_rail ? 0.2 : 0.0)};
        b[0].v = side_rail ? v3(-vc.y, vc.x, 0) : vc;
        b[0].w = side_rail ? v3(-wc.y, wc.x, wc.z) : wc;
        sim_world_def def = sim_default_world_def();
        def.physics = ph;
        def.physics.cushion_model = SCENE_CUSHION_HAN; /* the expectations are Han 2005's */
        def.nballs = 1;
        def.balls = b;
        sim_world *w = sim_create(&def, err, sizeof err);
        cr_assert_not_null(w, "%s", err);
        double gap = side_rail ? 0.635 - T_R * cos(th) - 0.2 : 1.27 - T_R * cos(th) - 0.6;
        double t_hit = gap / vc.x;
        sim_run(w, t_hit + 1e-4);
        long n;
        const bs_event *e = sim_events(w, &n);
        cr_assert_eq(e[n - 1].type, BS_EVENT_CUSHION, "case %d", k);
        cr_assert_float_eq(e[n - 1].t, t_hit, 1e-12);
        vec3 dv, dw;
        tu_han_cushion(vc, wc, ph.e_cushion, ph.mu_cushion, th, ph.mass, &dv, &dw);
        double PS = 0; /* which regime (for coverage) */
        {
            double sx = vc.x * sin(th) + T_R * wc.y, sy = -vc.y - T_R * wc.z * cos(th) + T_R * wc.x * sin(th);
            PS = hypot(sx, sy) * 2.0 * ph.mass / 7.0;
            if (PS <= ph.mu_cushion * (1 + ph.e_cushion) * ph.mass * vc.x * cos(th)) nstick++;
            else nslide++;
        }
        sim_ball_info bi = sim_ball(w, 0);
        vec3 vo = side_rail ? v3(bi.v.y, -bi.v.x, 0) : bi.v; /* back to the cushion frame */
        vec3 wo = side_rail ? v3(bi.w.y, -bi.w.x, bi.w.z) : bi.w;
        cr_assert_float_eq(vo.x - vc.x, dv.x, 1e-11, "case %d: dvx %.17g vs %.17g", k, vo.x - vc.x, dv.x);
        cr_assert_float_eq(vo.y - vc.y, dv.y, 1e-11, "case %d: dvy %.17g vs %.17g", k, vo.y - vc.y, dv.y);
        cr_assert_float_eq(wo.x - wc.x, dw.x, 1e-9, "case %d: dwx %.17g vs %.17g", k, wo.x - wc.x, dw.x);
        cr_assert_float_eq(wo.y - wc.y, dw.y, 1e-9, "case %d: dwy %.17g vs %.17g", k, wo.y - wc.y, dw.y);
        cr_assert_float_eq(wo.z - wc.z, dw.z, 1e-9, "case %d: dwz %.17g vs %.17g", k, wo.z - wc.z, dw.z);
        sim_destroy(w);
    }
    cr_assert_gt(nstick, 20);
    cr_assert_gt(nslide, 20);
}

Test(sim_collide, mixed_radii_touching_is_no_overlap)
{
    /* a standard ball strikes a ball of 0.8 R: the invariant's overlap measure is the 3D distance
     * of the centres (each at z = its radius) against R_i + R_j, the same as the contact test, so
     * a contact between different radii is not counted as an overlap (the horizontal distance
     * against R_i + R_j called it 0.3 mm) */
    char err[256];
    for (int k = 0; k < 2; k++) {
        sim_ball_def b[2] = {tu_ball(0, -0.3, 0.0), tu_ball(1, 0.0, k ? 0.02 : 0.0)};
        b[1].radius = 0.8 * T_R;
        b[1].p.z = 0.8 * T_R;
        b[0].v = v3(2.0, 0, 0);
        sim_world_def def = sim_default_world_def();
        def.table.kind = SCENE_TABLE_CLOTH;
        def.nballs = 2;
        def.balls = b;
        def.check_invariants = 1;
        sim_world *w = sim_create(&def, err, sizeof err);
        cr_assert_not_null(w, "%s", err);
        sim_run(w, 60.0);
        sim_stats st = sim_get_stats(w);
        cr_assert_eq(st.collisions, 1);
        cr_assert_eq(st.invariant_failures, 0, "max overlap %g m", st.max_overlap);
        cr_assert_lt(st.max_overlap, 1e-9);
        sim_destroy(w);
    }
}

/* ---- resting on a cushion: the cloth pressing a sliding ball into a rail ---------------------
 * A ball at the +x end rail (normal out of the cushion n = −x), sliding with backspin about y
 * (w_y > 0: its contact point slips towards −x, so the cloth's friction μs·m·g pushes it into the
 * rail). Without the resting contact its rebounds form a geometric series that no event loop ends
 * (docs/physics.md, "Resting on a cushion"); with it the cushion takes the approach speed and holds
 * the ball while the cloth ends the slide: the ball then rolls along the rail at v_t − 2/7·u_t,
 * v_t and u_t its velocity and slip along the rail at the contact. */

static double ball_ke(const sim_ball_info *b, double m)
{
    return 0.5 * m * (b->v.x * b->v.x + b->v.y * b->v.y) + 0.2 * m * b->radius * b->radius * v3_dot(b->w, b->w);
}

static sim_world *rail_world(double gap, vec3 v, vec3 om, double y0, double re)
{
    char err[256];
    sim_ball_def b[1] = {tu_ball(0, 1.27 - re - gap, y0)};
    b[0].v = v;
    b[0].w = om;
    sim_world_def def = sim_default_world_def();
    def.physics.cushion_model = SCENE_CUSHION_HAN; /* the expectations are Han 2005's */
    def.nballs = 1;
    def.balls = b;
    def.check_invariants = 1;
    sim_world *w = sim_create(&def, err, sizeof err);
    cr_assert_not_null(w, "%s", err);
    return w;
}

Test(sim_collide, a_ball_pressed_into_a_cushion_rests_on_it_and_rolls_along)
{
    scene_table t;
    table_defaults(&t);
    scene_physics ph;
    sim_default_physics(&ph);
    const double R = T_R, th = asin((t.cushion_height - R) / R), re = R * cos(th), f = ph.mu_slide * ph.g;
    const double gap = 1e-8, y0 = -0.3;
    const vec3 v0 = v3(1e-4, 0.5, 0), w0 = v3(0, 300, 20);
    /* the time of the contact, from a first run */
    sim_world *w = rail_world(gap, v0, w0, y0, re);
    cr_assert_eq(sim_run(w, 0.01), SIM_OK);
    long n;
    const bs_event *ev = sim_events(w, &n);
    cr_assert_geq(n, 1);
    cr_assert_eq(ev[0].type, BS_EVENT_CUSHION, "the first event is %s", traj_event_name(ev[0].type));
    const double tc = ev[0].t;
    cr_assert_lt(tc, 1e-3);
    sim_destroy(w);
    /* the slide up to tc in closed form (L&G eqs. 3-5), then the resting contact written out */
    vec3 u0 = v3(v0.x - R * w0.y, v0.y + R * w0.x, 0);
    double lu = hypot(u0.x, u0.y);
    vec3 uh = v3(u0.x / lu, u0.y / lu, 0);
    cr_assert_gt(-uh.x, 0.0, "the slip points away from the rail (n = -x): the cloth presses the ball in");
    vec3 vc = v3(v0.x - f * uh.x * tc, v0.y - f * uh.y * tc, 0);
    vec3 wc = v3(w0.x - 2.5 * f / R * uh.y * tc, w0.y + 2.5 * f / R * uh.x * tc, w0.z - ph.spin_decel * tc);
    double yc = y0 + v0.y * tc - 0.5 * f * uh.y * tc * tc;
    double ut = vc.y + R * wc.x;       /* the slip along the rail */
    double vend = vc.y - 2.0 / 7.0 * ut; /* the velocity along the rail when the slide ends */
    double m = ph.mass, I = 0.4 * m * R * R;
    double ke_c = 0.5 * m * (vc.x * vc.x + vc.y * vc.y) + 0.5 * I * (wc.x * wc.x + wc.y * wc.y + wc.z * wc.z);

    w = rail_world(gap, v0, w0, y0, re);
    cr_assert_eq(sim_run(w, tc), SIM_OK);
    sim_ball_info b = sim_ball(w, 0);
    cr_assert_eq(b.state, BS_STATE_ROLLING, "state %d after the contact", b.state);
    cr_assert_float_eq(b.v.x, 0.0, 1e-12, "the cushion took the approach speed: v_x %.3g", b.v.x);
    cr_assert_float_eq(b.v.y, vend, 1e-9, "v_y %.17g vs v_t - 2/7 u_t = %.17g", b.v.y, vend);
    cr_assert_float_eq(b.w.x, -vend / R, 1e-6);
    cr_assert_float_eq(b.w.y, 0.0, 1e-6);
    cr_assert_float_eq(b.w.z, wc.z, 1e-9, "the spin about z is kept: %.17g vs %.17g", b.w.z, wc.z);
    cr_assert_lt(ball_ke(&b, m), ke_c, "the resting contact must dissipate");
    cr_assert_float_eq(b.p.y, yc, 1e-12);
    /* then it rolls along the rail and stops after vend²/(2 μr g), still touching it */
    cr_assert_eq(sim_run(w, 60.0), SIM_OK);
    cr_assert(sim_at_rest(w));
    b = sim_ball(w, 0);
    cr_assert_float_eq(b.p.x, 1.27 - re, 1e-9, "x %.17g: off the rail", b.p.x);
    cr_assert_float_eq(b.p.y, yc + vend * vend / (2.0 * ph.mu_roll * ph.g), 1e-9);
    sim_stats st = sim_get_stats(w);
    cr_assert_eq(st.cushion_hits, 1, "%ld cushion contacts", st.cushion_hits);
    cr_assert_eq(st.cushion_rests, 1);
    cr_assert_eq(st.invariant_failures, 0);
    cr_assert_eq(st.energy_increases, 0);
    sim_destroy(w);
}

Test(sim_collide, a_ball_spun_into_a_cushion_bounces_to_rest_in_few_events)
{
    /* from 2 mm off the rail: it arrives at sqrt(2 a_n d) and bounces; Han's rebound keeps at most
     * rho = (1 + e)cos²θ − 1 + μc (1 + e) sinθ cosθ of the approach speed (restitution along the
     * tilted normal, plus at most the friction's share along it), and once the rebound would come
     * back within SIM_CHATTER_DT the contact is a resting one: at most
     * 1 + ln(2 v1 / (a_n dt)) / ln(1 / rho) contacts. Before the resting contact existed this ball
     * made ~3e5 contacts (the event cap) in its 1.25 s slide. */
    scene_table t;
    table_defaults(&t);
    scene_physics ph;
    sim_default_physics(&ph);
    const double R = T_R, th = asin((t.cushion_height - R) / R), re = R * cos(th), f = ph.mu_slide * ph.g;
    const double d = 2e-3, e = ph.e_cushion, mu = ph.mu_cushion;
    const vec3 v0 = v3(0, 0.5, 0), w0 = v3(0, 300, 0);
    double ux = v0.x - R * w0.y, uy = v0.y + R * w0.x, an = f * fabs(ux) / hypot(ux, uy);
    double v1 = sqrt(2.0 * an * d);
    double rho = (1 + e) * cos(th) * cos(th) - 1 + mu * (1 + e) * sin(th) * cos(th);
    /* a_n changes a little from bounce to bounce (the cushion's friction turns the slip): 0.9 a_n */
    long bound = 1 + (long)ceil(log(2.0 * v1 / (0.9 * an * 1e-3)) / log(1.0 / rho));
    sim_world *w = rail_world(d, v0, w0, -0.3, re);
    double m = ph.mass, e0 = INFINITY;
    for (double tt = 1e-3; tt <= 5.0 + 1e-9; tt += 1e-3) {
        cr_assert_eq(sim_run(w, tt), SIM_OK, "stopped at t = %g s (%ld events)", sim_time(w), sim_get_stats(w).events);
        sim_ball_info b = sim_ball(w, 0);
        double e1 = ball_ke(&b, m);
        cr_assert_leq(e1, e0, "the kinetic energy rose at t = %.3f s", tt);
        cr_assert_leq(b.p.x, 1.27 - re + 1e-9, "t = %.3f s: the ball went into the cushion (x %.17g)", tt, b.p.x);
        e0 = e1;
    }
    cr_assert_eq(sim_run(w, 60.0), SIM_OK);
    cr_assert(sim_at_rest(w));
    sim_stats st = sim_get_stats(w);
    cr_assert_leq(st.cushion_hits, bound, "%ld cushion contacts, bound %ld", st.cushion_hits, bound);
    cr_assert_geq(st.cushion_hits, 3, "it bounces first");
    cr_assert_eq(st.cushion_rests, 1);
    cr_assert_eq(st.invariant_failures, 0);
    cr_assert_eq(st.energy_increases, 0);
    sim_destroy(w);
}

/* The same spun ball at low restitution (issue 22: every resting test used e = 0.85, so the
 * resting-contact limit was never reached from a nearly dead rebound). At e = 0, 0.05 and 0.3 Han's
 * rebound keeps rho = (1 + e)cos²θ − 1 + μc (1 + e) sinθ cosθ of the approach speed (small, or
 * below 0 at e = 0: the ball still moves into the rail after the impulse), the series ends in the resting contact after at most 1 + ln(2 v1 / (a_n dt)) / ln(1/rho)
 * contacts, and the ball ends as the limit says: held on the rail (x = L/2 − re), at rest, its
 * energy never rising. */
Test(sim_collide, a_ball_spun_into_a_dead_cushion_comes_to_rest_on_it)
{
    const double es[3] = {0.0, 0.05, 0.3};
    for (int k = 0; k < 3; k++) {
        scene_table t;
        table_defaults(&t);
        scene_physics ph;
        sim_default_physics(&ph);
        ph.e_cushion = es[k];
        const double R = T_R, th = asin((t.cushion_height - R) / R), re = R * cos(th), f = ph.mu_slide * ph.g;
        const double d = 2e-3, e = ph.e_cushion, mu = ph.mu_cushion;
        const vec3 v0 = v3(0, 0.5, 0), w0 = v3(0, 300, 0);
        double ux = v0.x - R * w0.y, uy = v0.y + R * w0.x, an = f * fabs(ux) / hypot(ux, uy);
        double v1 = sqrt(2.0 * an * d);
        double rho = (1 + e) * cos(th) * cos(th) - 1 + mu * (1 + e) * sin(th) * cos(th);
        long bound = rho > 0 ? 1 + (long)ceil(log(2.0 * v1 / (0.9 * an * 1e-3)) / log(1.0 / rho)) : 2;
        char err[256];
        sim_ball_def b[1] = {tu_ball(0, 1.27 - re - d, -0.3)};
        b[0].v = v0;
        b[0].w = w0;
        sim_world_def def = sim_default_world_def();
        def.physics = ph;
        def.physics.cushion_model = SCENE_CUSHION_HAN; /* the expectations are Han 2005's */
        def.nballs = 1;
        def.balls = b;
        def.check_invariants = 1;
        sim_world *w = sim_create(&def, err, sizeof err);
        cr_assert_not_null(w, "%s", err);
        double m = ph.mass, e0 = INFINITY;
        for (double tt = 1e-3; tt <= 2.0 + 1e-9; tt += 1e-3) {
            cr_assert_eq(sim_run(w, tt), SIM_OK, "e %g: stopped at t = %g s (%ld events)", e, sim_time(w),
                         sim_get_stats(w).events);
            sim_ball_info bi = sim_ball(w, 0);
            double e1 = ball_ke(&bi, m);
            cr_assert_leq(e1, e0, "e %g: the kinetic energy rose at t = %.3f s", e, tt);
            cr_assert_leq(bi.p.x, 1.27 - re + 1e-9, "e %g, t = %.3f s: into the cushion (x %.17g)", e, tt, bi.p.x);
            e0 = e1;
        }
        cr_assert_eq(sim_run(w, 60.0), SIM_OK);
        cr_assert(sim_at_rest(w));
        sim_ball_info bi = sim_ball(w, 0);
        cr_assert_float_eq(bi.p.x, 1.27 - re, 1e-9, "e %g: x %.17g: off the rail", e, bi.p.x);
        sim_stats st = sim_get_stats(w);
        cr_assert_leq(st.cushion_hits, bound, "e %g: %ld cushion contacts, bound %ld", e, st.cushion_hits, bound);
        cr_assert_eq(st.cushion_rests, 1, "e %g", e);
        cr_assert_eq(st.invariant_failures, 0);
        cr_assert_eq(st.energy_increases, 0);
        sim_destroy(w);
    }
}

Test(sim_collide, a_pressed_ball_whose_slide_ends_before_it_is_back_rebounds_by_han)
{
    /* touching the rail, approaching at 0.1 mm/s, with a slip of a few 1e-4 m/s away from the
     * rail: the cloth presses it in, but its slide ends (2|u|/(7 μs g), ~30 µs) long before the
     * rebound would bring it back (2 v_out / a_n, ~80 µs): no resting contact, Han's rebound */
    scene_table t;
    table_defaults(&t);
    scene_physics ph;
    sim_default_physics(&ph);
    const double R = T_R, th = asin((t.cushion_height - R) / R), re = R * cos(th);
    const vec3 v0 = v3(1e-4, 0.2, 0), w0 = v3(-0.2 / R, (1e-4 + 2e-5) / R, 0);
    sim_world *w = rail_world(1e-10, v0, w0, -0.3, re);
    cr_assert_eq(sim_run(w, 0.0), SIM_OK);
    long n;
    const bs_event *ev = sim_events(w, &n);
    cr_assert_eq(n, 1);
    cr_assert_eq(ev[0].type, BS_EVENT_CUSHION);
    cr_assert_eq(ev[0].t, 0.0);
    double vxo, vyo;
    han(v0.x, v0.y, w0.x, w0.y, w0.z, ph.e_cushion, ph.mu_cushion, th, ph.mass, &vxo, &vyo);
    sim_ball_info b = sim_ball(w, 0);
    cr_assert_float_eq(b.v.x, vxo, 1e-15, "v_x %.17g vs Han %.17g", b.v.x, vxo);
    cr_assert_float_eq(b.v.y, vyo, 1e-15, "v_y %.17g vs Han %.17g", b.v.y, vyo);
    cr_assert_lt(b.v.x, 0.0);
    cr_assert_eq(sim_get_stats(w).cushion_rests, 0);
    cr_assert_eq(sim_run(w, 60.0), SIM_OK);
    cr_assert(sim_at_rest(w));
    cr_assert_eq(sim_get_stats(w).cushion_hits, 1);
    sim_destroy(w);
}

/* ---- Mathavan et al. 2010's cushion (physics.cushion_model: mathavan) ---------------------------- */

static sim_world *mathavan_world(double mu_w, double mu_s)
{
    char err[256];
    sim_world_def def = sim_default_world_def();
    static sim_ball_def b;
    b = tu_ball(0, 0.0, 0.0);
    def.nballs = 1;
    def.balls = &b;
    def.physics.cushion_model = SCENE_CUSHION_MATHAVAN;
    def.physics.mu_mathavan = mu_w;
    def.physics.mu_slide = mu_s;
    sim_world *w = sim_create(&def, err, sizeof err);
    cr_assert_not_null(w, "%s", err);
    return w;
}

/* Without friction at the cushion and the cloth the impulse is along the normal only and the
 * restitution is energetic: the normal speed returns as e·v_n, the tangential one and the spin
 * are kept, so the rebound angle equals the incidence at e = 1 and tan(out) = tan(in)/e otherwise. */
Test(sim_collide, mathavan_without_friction_returns_e_and_keeps_the_angle)
{
    sim_world *w = mathavan_world(0.0, 0.0);
    const double e = w->ph.e_mathavan;
    uint64_t s = 11;
    for (int k = 0; k < 2000; k++) {
        double ang = 1.5 * tu_rand(&s) - 0.75, sp = 0.05 + 2.4 * tu_rand(&s), dir = 2 * PI * tu_rand(&s);
        vec3 n_in = v3(cos(dir), sin(dir), 0), t = v3(-n_in.y, n_in.x, 0);
        vec3 v = v3_add(v3_scale(n_in, -sp * cos(ang)), v3_scale(t, sp * sin(ang)));
        vec3 om = v3(100 * tu_rand(&s) - 50, 100 * tu_rand(&s) - 50, 100 * tu_rand(&s) - 50), om0 = om;
        double vn = v3_dot(v, n_in), vt = v3_dot(v, t);
        sim_resolve_cushion(w, 0, n_in, &v, &om);
        cr_assert_float_eq(v3_dot(v, n_in), -e * vn, 1e-12 * sp, "k %d: %.17g against %.17g", k, v3_dot(v, n_in), -e * vn);
        cr_assert_float_eq(v3_dot(v, t), vt, 1e-12 * sp);
        cr_assert_float_eq(v3_len(v3_sub(om, om0)), 0.0, 1e-9);
    }
    w->ph.e_mathavan = 1.0;
    vec3 v = v3(0.8, 1.1, 0), om = v3(0, 0, 0);
    double in = atan2(0.8, 1.1);
    sim_resolve_cushion(w, 0, v3(0, -1, 0), &v, &om);
    cr_assert_float_eq(atan2(v.x, -v.y), in, 1e-12, "the rebound angle equals the incidence");
    sim_destroy(w);
}

/* Never more energy: random approach (normal speed up to the model's limit), random spin. */
Test(sim_collide, mathavan_never_adds_energy)
{
    sim_world *w = mathavan_world(0.14, 0.2);
    const double m = w->ph.mass;
    uint64_t s = 12;
    for (int k = 0; k < 20000; k++) {
        double dir = 2 * PI * tu_rand(&s);
        vec3 n_in = v3(cos(dir), sin(dir), 0), t = v3(-n_in.y, n_in.x, 0);
        vec3 v = v3_add(v3_scale(n_in, -2.5 * tu_rand(&s)), v3_scale(t, 6 * tu_rand(&s) - 3));
        vec3 om = v3(400 * tu_rand(&s) - 200, 400 * tu_rand(&s) - 200, 400 * tu_rand(&s) - 200);
        double e0 = energy(m, T_R, v, om);
        sim_resolve_cushion(w, 0, n_in, &v, &om);
        cr_assert_leq(energy(m, T_R, v, om), e0 * (1 + 1e-12), "k %d", k);
        cr_assert_geq(v3_dot(v, n_in), 0.0, "k %d: the ball leaves the cushion", k);
    }
    sim_destroy(w);
}

/* A rolling ball (the figures from the paper's model: 0.95–0.97 of the normal speed back,
 * Han's rigid law 0.74–0.81): at 0–60 degrees and 0.5–2.5 m/s the normal speed ratio lies in
 * [0.95, 0.975] and the rebound leaves closer to the normal than it came; a head-on stun ball keeps
 * no sideways speed or spin about z (the mirror symmetry of the equations); above the validity
 * limit (2.5 m/s of normal speed) the law is Han's. */
Test(sim_collide, mathavan_rolling_ball_and_its_limit)
{
    sim_world *w = mathavan_world(0.14, 0.2);
    for (int a = 0; a <= 60; a += 10)
        for (double sp = 0.5; sp <= 2.5; sp += 0.5) {
            double ang = a * PI / 180;
            vec3 v = v3(sp * sin(ang), sp * cos(ang), 0), om = v3(-v.y / T_R, v.x / T_R, 0);
            double vy0 = v.y;
            sim_resolve_cushion(w, 0, v3(0, -1, 0), &v, &om);
            double ratio = -v.y / vy0;
            cr_assert(ratio >= 0.95 && ratio <= 0.975, "%d deg %g m/s: normal speed ratio %g", a, sp, ratio);
            if (a > 0) cr_assert_lt(atan2(v.x, -v.y), ang, "%d deg: rebound %g deg", a, atan2(v.x, -v.y) * 180 / PI);
        }
    vec3 v = v3(0, 1.5, 0), om = v3(0, 0, 0);
    sim_resolve_cushion(w, 0, v3(0, -1, 0), &v, &om);
    cr_assert_float_eq(v.x, 0.0, 1e-15);
    cr_assert_float_eq(om.z, 0.0, 1e-12);
    /* above the limit: Han's impulse exactly */
    vec3 vm = v3(0.4, 3.0, 0), wm = v3(-50, 14, 20), vh = vm, wh = wm;
    sim_resolve_cushion(w, 0, v3(0, -1, 0), &vm, &wm);
    w->ph.cushion_model = SCENE_CUSHION_HAN;
    sim_resolve_cushion(w, 0, v3(0, -1, 0), &vh, &wh);
    cr_assert(vm.x == vh.x && vm.y == vh.y && wm.x == wh.x && wm.y == wh.y && wm.z == wh.z);
    sim_destroy(w);
}

/* The step count: the default (SIM_MATHAVAN_STEPS midpoint steps per phase) against 10^4 steps per
 * phase on 300 random contacts (rolling balls, rolling with side spin, random spin in all three
 * components; normal speed 0.05–2.5 m/s, tangential up to ±3 m/s). The scheme is first order
 * where a slip stops or reverses (the chatter of a vanished slip), so the bound is stated, not
 * tight: the velocity and R·ω differ by at most 3 % of the approach speed and by 0.3 % on average
 * (measured 2.4 % and 0.17 % with 10 steps); and the error falls with more steps. */
Test(sim_collide, mathavan_converges_to_ten_thousand_steps)
{
    sim_world *w = mathavan_world(0.14, 0.2);
    const double R = T_R;
    uint64_t s = 21;
    double maxe = 0.0, sum = 0.0, maxe40 = 0.0;
    const int n = 300;
    for (int k = 0; k < n; k++) {
        double vn = 0.05 + 2.45 * tu_rand(&s), vt = 6 * tu_rand(&s) - 3;
        vec3 v = v3(vt, vn, 0), om;
        if (k % 2) om = v3(-vn / R, vt / R, k % 4 == 1 ? 200 * tu_rand(&s) - 100 : 0.0);
        else om = v3(400 * tu_rand(&s) - 200, 400 * tu_rand(&s) - 200, 400 * tu_rand(&s) - 200);
        vec3 va = v, wa = om, vr = v, wr = om, v4 = v, w4 = om;
        cr_assert_eq(sim_resolve_cushion_steps(w, 0, v3(0, -1, 0), &vr, &wr, 10000), 1);
        sim_resolve_cushion(w, 0, v3(0, -1, 0), &va, &wa);
        sim_resolve_cushion_steps(w, 0, v3(0, -1, 0), &v4, &w4, 4 * SIM_MATHAVAN_STEPS);
        double sp = v3_len(v);
        double ev = fmax(v3_len(v3_sub(va, vr)), R * v3_len(v3_sub(wa, wr))) / sp;
        double e4 = fmax(v3_len(v3_sub(v4, vr)), R * v3_len(v3_sub(w4, wr))) / sp;
        maxe = fmax(maxe, ev);
        maxe40 = fmax(maxe40, e4);
        sum += ev;
    }
    cr_log_info("Mathavan, %d steps per phase against 10^4: max %.3g, mean %.3g of the speed; %d steps: max %.3g",
                SIM_MATHAVAN_STEPS, maxe, sum / n, 4 * SIM_MATHAVAN_STEPS, maxe40);
    cr_assert_lt(maxe, 0.03, "max %g", maxe);
    cr_assert_lt(sum / n, 0.003, "mean %g", sum / n);
    cr_assert_lt(maxe40, 0.5 * maxe, "4x the steps: %g against %g", maxe40, maxe);
    sim_destroy(w);
}

/* Against pooltool's implementation of the same model (ekiefl/pooltool,
 * physics/resolve/ball_cushion/mathavan_2010/model.py: Euler steps in P, a vanished slip's angle
 * atan2(0, 0) = 0), its formulas re-run outside this project in plain Python with 2·10^5 steps of
 * at least 1e-9 N·s per phase (e 0.98, μw 0.14, μs 0.2, m 0.170097 kg, R 0.028575 m, nose
 * 0.635·2R): 1 and 2 m/s at 0–75° of incidence, each rolling, stun and rolling with side spin
 * ω_z = 2v/R. Columns: speed, incidence (deg), kind (0 roll, 1 stun, 2 side), then pooltool's
 * v_x, v_y, ω_x, ω_y, ω_z after, in the cushion frame (ŷ into the cushion, x̂ = ŷ × ẑ). The
 * implementations agree to 10^4 steps within 2e-4 of the speed; at the default step count
 * within the convergence bound above. */
static const double pooltool_mathavan[][8] = {
    {1.0, 0, 0, -1.2303592925985988e-08, -0.95992249220424497, -8.5945796187908385, 1.2172422716086646e-06, -1.0675804369783543e-07},
    {1.0, 0, 1, -6.355000488746811e-10, -0.88976249408770758, -5.4447639103776222, 6.3216901237944513e-08, -5.7753399830211522e-09},
    {1.0, 0, 2, 0.26217610316677425, -0.97249817705866726, -16.387111806841627, 6.6824475222041366, 47.534627082282285},
    {1.0, 15, 0, 0.16607284672909717, -0.93121985899375104, -8.4349558784243559, 6.7239919810288464, 7.9210958992293223},
    {1.0, 15, 1, 0.14280211517775754, -0.86243544176834552, -5.805388636956244, 2.4031590736502983, 5.8734885404396735},
    {1.0, 15, 2, 0.50321798054104105, -0.93885342508130398, -14.81554850624501, 15.276924147595091, 49.064866514430143},
    {1.0, 30, 0, 0.3438893581647523, -0.84138996857762172, -8.610993596200192, 13.570123509771685, 13.332706545318812},
    {1.0, 30, 1, 0.2948425622006936, -0.78101690317115813, -4.7877034406677783, 2.7513784613048795, 11.522218704103135},
    {1.0, 30, 2, 0.71290463438588114, -0.84150481825050594, -12.645443224045255, 22.90913490456019, 51.766542301270874},
    {1.0, 45, 0, 0.54215084917170697, -0.68687352464790785, -9.5140655637240812, 20.561711546094237, 14.113692017260266},
    {1.0, 45, 1, 0.45836713717844996, -0.65485793688816718, -1.6513685445529684, 1.6884554418873514, 15.218911994539059},
    {1.0, 45, 2, 0.87963029251848779, -0.68704410034538121, -10.197661559885304, 29.12924829513652, 55.224215133221001},
    {1.0, 60, 0, 0.73159303950161814, -0.48651425557520217, -8.6265667117668574, 26.876520286074555, 11.517888445421065},
    {1.0, 60, 1, 0.67282714336362448, -0.47606038833234104, -0.11995289282249202, 1.2349721123546793, 11.878635565827819},
    {1.0, 60, 2, 0.9925035323245972, -0.4859850505723558, -7.66564404843459, 33.5256421589675, 59.161730206561856},
    {1.0, 75, 0, 0.89087512782169387, -0.25264706287339528, -5.4428089860716877, 31.880135870758618, 6.4361207954161408},
    {1.0, 75, 1, 0.8636699255664928, -0.25047860050835691, 0.0014122878541567518, 0.72345432999982573, 6.2341935919067151},
    {1.0, 75, 2, 1.0376351080960615, -0.25206578507422195, -4.7814595975546759, 35.635911260223914, 63.845237331006622},
    {2.0, 0, 0, -2.4607188785115845e-08, -1.9198429801450299, -17.189146973198945, 2.4344848230739166e-06, -2.135161050142818e-07},
    {2.0, 0, 1, -3.3262109322008216e-09, -1.7795230824982824, -10.889456309018307, 3.3087765511573014e-07, -3.0228184361637484e-08},
    {2.0, 0, 2, 0.52435185058197786, -1.9449941099497472, -32.774235277600908, 13.364885901506646, 95.069284693511875},
    {2.0, 15, 0, 0.33214568849059428, -1.8624379794258528, -16.869876485464985, 13.447984465224851, 15.842191746483682},
    {2.0, 15, 1, 0.28560417857547993, -1.7248691210556162, -11.610737645171723, 4.8063231528607284, 11.746976720470554},
    {2.0, 15, 2, 1.0064356254978994, -1.8777047636755333, -29.631107865441582, 30.553839679736189, 98.129761820203697},
    {2.0, 30, 0, 0.68777902319987783, -1.6827783077182283, -17.221993192395722, 27.140254792806207, 26.665386842409475},
    {2.0, 30, 1, 0.58968509463212226, -1.5620323863899648, -9.5753979120501267, 5.5027598331803, 23.044437176147273},
    {2.0, 30, 2, 1.4258089965367853, -1.6830079634224036, -25.290895156060955, 45.818262827071415, 103.53310795352347},
    {2.0, 45, 0, 1.0843018829375004, -1.3737459382652908, -19.028136903693341, 41.123427816702147, 28.227368208374148},
    {2.0, 45, 1, 0.91673431220943868, -1.3097149243151518, -3.3027273218758091, 3.3769086498656273, 30.437823171961476},
    {2.0, 45, 2, 1.7592604031063286, -1.3740870859859187, -20.395328921965188, 58.258491925588238, 110.44844587056612},
    {2.0, 60, 0, 1.4631861672892119, -0.97302794845123231, -17.253136347839838, 53.75304284245636, 23.035769313542644},
    {2.0, 60, 1, 1.3456543899341906, -0.95212025655898425, -0.23990490723472288, 2.4699435350948873, 23.757264808726362},
    {2.0, 60, 2, 1.9850069747228605, -0.97196954208765907, -15.3312910048368, 67.051282009268988, 118.32346812831297},
    {2.0, 75, 0, 1.7817502789273989, -0.50529397294384548, -10.885618768839201, 63.760272340499867, 12.872239592263863},
    {2.0, 75, 1, 1.7273398821730059, -0.50095705267890445, 0.0028245095854596415, 1.4469084190953589, 12.468385307547701},
    {2.0, 75, 2, 2.0752701927222206, -0.50413141873382072, -9.5629199825756732, 71.27182191664285, 127.69047667655397}
};

Test(sim_collide, mathavan_agrees_with_pooltools_implementation)
{
    sim_world *w = mathavan_world(0.14, 0.2);
    const double R = T_R;
    double max4 = 0.0, maxd = 0.0;
    for (size_t k = 0; k < sizeof pooltool_mathavan / sizeof pooltool_mathavan[0]; k++) {
        const double *c = pooltool_mathavan[k];
        double sp = c[0], a = c[1] * PI / 180;
        vec3 v = v3(sp * sin(a), sp * cos(a), 0);
        vec3 om = c[2] == 1 ? v3(0, 0, 0) : v3(-v.y / R, v.x / R, c[2] == 2 ? 2 * sp / R : 0.0);
        vec3 vf = v, wf = om, vd = v, wd = om;
        sim_resolve_cushion_steps(w, 0, v3(0, -1, 0), &vf, &wf, 10000);
        sim_resolve_cushion(w, 0, v3(0, -1, 0), &vd, &wd);
        vec3 pv = v3(c[3], c[4], 0), pw = v3(c[5], c[6], c[7]);
        double d4 = fmax(v3_len(v3_sub(vf, pv)), R * v3_len(v3_sub(wf, pw))) / sp;
        double dd = fmax(v3_len(v3_sub(vd, pv)), R * v3_len(v3_sub(wd, pw))) / sp;
        cr_assert_lt(d4, 2e-4, "case %zu (%g m/s, %g deg, kind %g): %g of the speed at 10^4 steps", k, c[0], c[1], c[2], d4);
        cr_assert_lt(dd, 0.03, "case %zu: %g of the speed at the default steps", k, dd);
        max4 = fmax(max4, d4);
        maxd = fmax(maxd, dd);
    }
    cr_log_info("against pooltool's formulas: max %.3g (10^4 steps), %.3g (default) of the speed", max4, maxd);
    sim_destroy(w);
}
