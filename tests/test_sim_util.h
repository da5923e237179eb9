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
