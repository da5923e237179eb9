/* rt.h — internals of the ray tracer shared by its files (not a public interface).
 *
 * Balls are prepared once per render for the shutter window [t0, t1]: a ball keeps only the
 * keyframes that bracket the window, a ball whose pose does not change inside it is marked static
 * (its pose is then a constant and costs no interpolation), and every ball gets a bounding box and
 * a bounding sphere of everything it sweeps during the window. Camera rays are culled per image
 * tile with these bounds, shadow rays from the cloth per tile as well.
 */
#ifndef BREAKSHOT_RT_H
#define BREAKSHOT_RT_H

#include <stdint.h>

#include "camera.h"
#include "glyphs.h"
#include "render.h"
#include "scene.h"
#include "vec.h"

/* ---- balls ---------------------------------------------------------------------------------- */

typedef struct {
    int number;
    double r, r2;      /* m, m^2 */
    int moving;        /* centre changes inside the window */
    int turning;       /* orientation changes inside the window */
    vec3 c0;           /* centre when not moving */
    quat q0;           /* orientation when not turning */
    int nk;            /* keys in the window (>= 1) */
    const scene_key *k;
    vec3 bmin, bmax;   /* box around the swept ball */
    vec3 bc;           /* bounding sphere of the swept ball */
    double br2;
    rt_ball_palette pal; /* its linear colours (common/glyphs.h) */
} rt_ball;

/* Centre and, when q != NULL, orientation of ball b at time t (scene_ball_pose semantics). */
static inline vec3 rt_ball_centre(const rt_ball *b, double t, quat *q)
{
    if (!b->moving && (!q || !b->turning)) {
        if (q) *q = b->q0;
        return b->c0;
    }
    double s;
    int lo = scene_key_locate(b->k, b->nk, t, &s);
    if (s == 0.0) {
        if (q) *q = b->k[lo].q;
        return b->k[lo].p;
    }
    if (q) *q = q_slerp(b->k[lo].q, b->k[lo + 1].q, s);
    return v3_lerp(b->k[lo].p, b->k[lo + 1].p, s);
}

/* Nearest hit s in (smin, smax) of the unit ray o + s d with the sphere (c, r2); 0 if none.
 * Uses the perpendicular-offset form of the discriminant (r^2 - |h|^2, h the offset of the centre
 * from the ray), which stays accurate when the ray starts far away (Haines et al., "Precision
 * Improvements for Ray/Sphere Intersection", Ray Tracing Gems, 2019). */
static inline int rt_sphere_hit(vec3 o, vec3 d, vec3 c, double r2, double smin, double smax, double *s)
{
    vec3 oc = v3_sub(c, o);
    double b = v3_dot(oc, d);
    vec3 h = v3_sub(oc, v3_scale(d, b));
    double disc = r2 - v3_dot(h, h);
    if (disc < 0.0) return 0;
    double q = sqrt(disc);
    double s0 = b - q;
    if (s0 > smin && s0 < smax) {
        *s = s0;
        return 1;
    }
    double s1 = b + q;
    if (s1 > smin && s1 < smax) {
        *s = s1;
        return 1;
    }
    return 0;
}

/* Prepare the balls of s for the window [t0, t1]. */
void rt_balls_prepare(const scene *s, double t0, double t1, rt_ball *out);

/* Linear albedo of ball b at unit direction d given in the ball's own frame. */
vec3 rt_ball_albedo(const rt_ball *b, const rt_glyphs *g, vec3 d);

/* ---- sampling ------------------------------------------------------------------------------- */

typedef struct {
    uint64_t state, inc;
} rt_rng;

void rt_rng_seed(rt_rng *r, uint64_t seed, uint64_t stream);
uint32_t rt_rng_u32(rt_rng *r);
uint64_t rt_rng_u64(rt_rng *r);
static inline double rt_rng_01(rt_rng *r) { return rt_rng_u32(r) * (1.0 / 4294967296.0); }

/* One camera sample: position inside the pixel, time and light sample, all in [0, 1). */
typedef struct {
    double px, py, t, lu, lv;
} rt_sample;

/* Exact Fresnel reflectance for unpolarised light arriving from air at a dielectric of index eta,
 * cos_i the cosine of the angle of incidence (the balls' clear coat, index 1.55). */
double rt_fresnel_dielectric(double cos_i, double eta);

/* SIMD over the balls at rest (trace.c), for the rays that test every ball (from ball surfaces):
 * 2 the AVX2 kernels, 1 the SSE2 ones (the x86-64 baseline), 0 the scalar loops of one ball at a
 * time; all three give the same bits. rt_simd_level() is what the next render uses: the CPU's best
 * (2 when it has AVX2, else 1) unless rt_simd_force(level) chose one (tests and benchmarks compare
 * them); rt_simd_force(-1) gives the choice back to the CPU. Not thread-safe against a running
 * render. */
int rt_simd_level(void);
void rt_simd_force(int level);

/* Build the tables the samplers need; call before any parallel region. */
void rt_sampler_init(void);

/* Fill out[0..n-1] with the samples of one pixel (scratch: RT_SCRATCH_INTS(n) ints). */
#define RT_SCRATCH_INTS(n) (2 * (n) + 64)
void rt_pixel_samples(bs_sampler kind, int n, rt_rng *rng, rt_sample *out, int *scratch);

#endif
