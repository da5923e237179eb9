/* test_sim_util.h — helpers shared by the simulator's tests (not a test file itself). */
#ifndef BREAKSHOT_TEST_SIM_UTIL_H
#define BREAKSHOT_TEST_SIM_UTIL_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "sim.h"

#define T_R SCENE_BALL_RADIUS

/* A world on a plain cloth (no cushions, no pockets) with the given balls. */
static inline sim_world *tu_cloth_world(sim_ball_def *b, int n, scene_physics *ph)
{
    char err[512];
    sim_world_def def = sim_default_world_def();
    def.table.kind = SCENE_TABLE_CLOTH;
    if (ph) def.physics = *ph;
    def.nballs = n;
    def.balls = b;
    return sim_create(&def, err, sizeof err);
}

static inline sim_ball_def tu_ball(int number, double x, double y)
{
    return (sim_ball_def){.number = number, .radius = T_R, .p = {x, y, T_R}, .q = {1, 0, 0, 0}};
}

/* A 15-ball rack on the foot spot plus the cue ball at (cx, cy): balls[0] is the cue ball. */
static inline int tu_break_balls(const scene_table *t, double gap, double jitter, uint64_t seed, double cx, double cy,
                                 sim_ball_def out[16])
{
    scene_rack r = {.kind = SCENE_RACK_EIGHT, .spot_x = 0.25 * t->length, .spot_y = 0.0, .gap = gap,
                    .jitter = jitter, .seed = seed};
    int nums[16];
    vec3 c[16];
    int n = table_rack_positions(t, &r, T_R, nums, c);
    out[0] = tu_ball(0, cx, cy);
    for (int i = 0; i < n; i++) out[i + 1] = tu_ball(nums[i], c[i].x, c[i].y);
    return n + 1;
}

/* A frictionless cloth: balls keep their velocities and spins between collisions; the ball-ball
 * restitution e and the constant ball-ball friction mu_ball. */
static inline scene_physics tu_physics_frictionless(double e, double mu_ball)
{
    scene_physics ph;
    sim_default_physics(&ph);
    ph.mu_slide = ph.mu_roll = ph.spin_decel = 0.0;
    ph.e_ball = e;
    ph.mu_ball = mu_ball;
    ph.ball_friction = SCENE_BALL_FRICTION_CONSTANT; /* the constant mu_ball */
    return ph;
}

/* Han 2005 in full, in the cushion frame (x into the cushion, y = z × x along it, z up), with the
 * spin: slips s_x = v_x sinθ + R w_y, s_y = −v_y − R w_z cosθ + R w_x sinθ and normal speed
 * c = v_x cosθ (θ the cushion's contact angle); impulses (stick, or forward sliding
 * at φ = atan2(s_y, s_x)) P_X, P_Y, P_Z, then Δv = (P_X, P_Y)/m (the bed takes P_Z) and
 *     Δw_x = −R/I·P_Y·sinθ,  Δw_y = R/I·(P_X·sinθ − P_Z·cosθ),  Δw_z = R/I·P_Y·cosθ.
 * (Coulomb's law decides stick against slide: |s|·2m/7 <= μ·P_N, see resolve.c.) */
static inline void tu_han_cushion(vec3 v, vec3 w, double e, double mu, double th, double m, vec3 *dv, vec3 *dw)
{
    double R = T_R, I = 0.4 * m * R * R, A = 7.0 / (2.0 * m), B = 1.0 / m;
    double sx = v.x * sin(th) + R * w.y;
    double sy = -v.y - R * w.z * cos(th) + R * w.x * sin(th);
    double c = v.x * cos(th);
    double PN = (1 + e) * c / B, PS = hypot(sx, sy) / A;
    double PX, PY, PZ;
    if (PS <= mu * PN) {
        PX = -sx / A * sin(th) - PN * cos(th);
        PY = sy / A;
        PZ = sx / A * cos(th) - PN * sin(th);
    } else {
        double ph = atan2(sy, sx);
        PX = -mu * PN * cos(ph) * sin(th) - PN * cos(th);
        PY = mu * PN * sin(ph);
        PZ = mu * PN * cos(ph) * cos(th) - PN * sin(th);
    }
    *dv = v3(PX / m, PY / m, 0);
    *dw = v3(-R / I * PY * sin(th), R / I * (PX * sin(th) - PZ * cos(th)), R / I * PY * cos(th));
}

/* xorshift64* for test randomness (deterministic). */
static inline double tu_rand(uint64_t *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return (double)((*s * 0x2545F4914F6CDD1Dull) >> 11) * 0x1.0p-53;
}

static inline int tu_asan(void) { return getenv("BREAKSHOT_ASAN") != NULL; }

#endif
