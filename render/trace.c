/* trace.c — intersection, shading and the pixel loop.
 *
 * Light transport, per camera sample (one ray time t for everything it spawns):
 *   - the cloth is Lambertian: direct light from the area lights (one stratified point per light
 *     and sample, with a shadow ray) plus a constant ambient term albedo * environment;
 *   - a ball is a smooth dielectric coat (index 1.55) over a Lambertian base: the base, weighted
 *     by 1 - F, is shaded like the cloth; the coat adds F times the radiance along the mirror
 *     direction, traced recursively (up to RT_MAX_DEPTH bounces) — this is what shows the lights'
 *     highlights and the neighbouring balls in each ball;
 *   - rays that leave the scene see the area lights (from below) or the environment.
 * F is the exact unpolarised Fresnel reflectance of a dielectric interface.
 *
 * Culling: the image is cut into RT_TILE x RT_TILE tiles. Each tile keeps a bit mask of the balls
 * whose swept bounds project onto it (camera rays test only these) and a mask of the balls that
 * can shadow the cloth seen in it (shadow rays from the cloth test only these). Rays from balls
 * test all balls, through each ball's swept bounding sphere first.
 *
 * Invariants: a pixel's value depends only on (scene, options, seed, pixel); tiles are
 * independent, so any thread schedule gives the same bits.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <immintrin.h>
#include <omp.h>

#include "rt.h"
#include "shading.h"
#include "status.h"
#include "table.h"

#define RT_TILE 16
#define RT_MAX_DEPTH 3
#define RT_EPS 1e-7 /* m, offset of secondary ray origins along the normal */

typedef enum { HIT_NONE = 0, HIT_CLOTH, HIT_BALL, HIT_LIGHT, HIT_PRISM, HIT_POCKET, HIT_FLOOR } hit_kind;

#define RT_MAX_PRISMS 16
#define RT_FLOOR_Z (-0.78) /* m, the room's floor under a pool table */

/* A vertical prism over a convex polygon: the cushions and the wooden rails of a pool table.
 * Inside: nx[e] x + ny[e] y <= d[e] for every edge e, and z0 <= z <= z1. */
typedef struct {
    int n;
    double nx[6], ny[6], d[6];
    double z0, z1;
    vec3 albedo;
    int holes; /* pocket circles cut through its top */
    vec3 bmin, bmax;
} rt_prism;

typedef struct {
    double s;     /* ray parameter (distance, d is unit) */
    hit_kind kind;
    vec3 n;       /* normal of a prism hit */
    int prism;
    int ball;     /* index when kind == HIT_BALL */
    vec3 centre;  /* ball centre at the ray's time */
    int light;
} rt_hit;

/* The balls at rest of a ball mask, packed for SIMD lanes (structure of arrays, 4 doubles per
 * vector), padded to a multiple of RT_LANES with entries that never hit (r2 < 0). The kernels
 * below do per lane exactly the scalar code's operations in its order (-ffp-contract=off), so a
 * lane's result is the scalar result bit for bit whatever the vector width. */
#define RT_LANES 4
#define RT_LIST_MAX (SCENE_MAX_BALLS + RT_LANES)
typedef struct {
    int n; /* entries, a multiple of RT_LANES */
    int ball[RT_LIST_MAX];
    _Alignas(32) double x[RT_LIST_MAX];
    _Alignas(32) double y[RT_LIST_MAX];
    _Alignas(32) double z[RT_LIST_MAX];
    _Alignas(32) double r2[RT_LIST_MAX];
} rt_list;

/* cand[k] for every entry k of L: the hit distance the scalar sphere test (rt_sphere_hit) returns
 * within (smin, smax), or +inf */
typedef void (*rt_cand_fn)(const rt_list *L, vec3 o, vec3 d, double smin, double smax, double *cand);
/* Does a ball of L block the segment o + s w, s in (0, 1) (segment_blocked's test)? inv = 1 / w.w */
typedef int (*rt_block_fn)(const rt_list *L, vec3 o, vec3 w, double inv);

typedef struct {
    const scene *s;
    camera_model cam;
    int nballs;
    rt_ball balls[SCENE_MAX_BALLS];
    uint32_t all_mask;
    uint32_t moving;         /* balls whose centre moves in the window */
    rt_list all_static;      /* the balls at rest, for rays that test every ball */
    const rt_list *all_list; /* &all_static, or NULL for the scalar loops (rt_simd_force(0)) */
    rt_cand_fn cand;         /* the AVX2 kernels when the CPU has them, else the SSE2 ones */
    rt_block_fn block;
    const rt_glyphs *glyphs; /* the process's (rt_glyphs_get) */
    int tiles_x, tiles_y;
    uint32_t *tile_cam;    /* per tile: balls that camera rays must test */
    uint32_t *tile_shadow; /* per tile: balls that can shadow the cloth seen in the tile */
    vec3 cloth_albedo;
    double light_zmin;
    int pool;                /* a pool table: bed with pockets, cushions, rails, floor */
    table_geometry tg;
    double bed_x, bed_y;     /* half extents of the bed (under the cushions, to the rails) */
    double pocket_free_y;    /* every drop disc lies where |y| >= this: no pocket test inside */
    int nprisms;
    rt_prism prisms[RT_MAX_PRISMS];
    uint32_t all_prisms;
    uint32_t *tile_prism;    /* per tile: prisms that camera rays must test */
    uint32_t *tile_pshadow;  /* per tile: prisms that can shadow the cloth seen in the tile */
    vec3 body_min, body_max; /* the table's body (bed slab and rails), which shadows the floor */
    /* cells of RT_CELL x RT_CELL m on the cloth around the balls: the balls that can shadow the
     * cloth in each (may_shadow), for the shadow rays from cloth points that rays from balls hit;
     * outside the grid, or NULL: every ball */
    uint32_t *cell_shadow;
    int cells_x, cells_y;
    double cell_x0, cell_y0;
} rt_ctx;

/* inlined where the camera samples are shaded, so that their path calls nothing it need not */
#define RT_INLINE static inline __attribute__((always_inline))

#define RT_CELL 0.02   /* m */
#define RT_CELLS_MAX 256 /* per side */

/* ---- intersection --------------------------------------------------------------------------- */

/* Does the unit ray come within the swept bounding sphere of ball b before smax? */
static inline int bound_hit(const rt_ball *b, vec3 o, vec3 d, double smax)
{
    vec3 oc = v3_sub(b->bc, o);
    double bb = v3_dot(oc, d);
    vec3 h = v3_sub(oc, v3_scale(d, bb));
    double disc = b->br2 - v3_dot(h, h);
    if (disc < 0.0) return 0;
    double q = sqrt(disc);
    return bb + q > 0.0 && bb - q < smax;
}

/* ---- SIMD over the balls at rest ------------------------------------------------------------- */

typedef double v4d __attribute__((vector_size(32)));
typedef long long v4i __attribute__((vector_size(32)));
typedef double v4du __attribute__((vector_size(32), aligned(8))); /* memory that may be 8-byte aligned */

/* The kernels' bodies, compiled twice: for the baseline (SSE2: GCC splits each 4-lane operation in
 * two) and for AVX2, picked at run time (rt_simd_select). */
#define RT_CAND_BODY                                                                                           \
    {                                                                                                          \
        const v4d ox = {o.x, o.x, o.x, o.x}, oy = {o.y, o.y, o.y, o.y}, oz = {o.z, o.z, o.z, o.z};           \
        const v4d dx = {d.x, d.x, d.x, d.x}, dy = {d.y, d.y, d.y, d.y}, dz = {d.z, d.z, d.z, d.z};           \
        const v4d lo = {smin, smin, smin, smin}, hi = {smax, smax, smax, smax};                               \
        const v4d inf = {HUGE_VAL, HUGE_VAL, HUGE_VAL, HUGE_VAL};                                             \
        for (int k = 0; k < L->n; k += RT_LANES) {                                                             \
            v4d ocx = *(const v4du *)&L->x[k] - ox, ocy = *(const v4du *)&L->y[k] - oy;                          \
            v4d ocz = *(const v4du *)&L->z[k] - oz;                                                             \
            v4d b = ocx * dx + ocy * dy + ocz * dz;                                                            \
            v4d hx = ocx - dx * b, hy = ocy - dy * b, hz = ocz - dz * b;                                       \
            v4d disc = *(const v4du *)&L->r2[k] - (hx * hx + hy * hy + hz * hz);                                \
            v4d q = disc;                                                                                      \
            SQRT4(&q);                                                                                         \
            v4d s0 = b - q, s1 = b + q;                                                                        \
            v4i in0 = (s0 > lo) & (s0 < hi), in1 = (s1 > lo) & (s1 < hi);                                      \
            v4i r = (in0 & (v4i)s0) | (~in0 & ((in1 & (v4i)s1) | (~in1 & (v4i)inf)));                          \
            *(v4du *)&cand[k] = (v4d)r;                                                                           \
        }                                                                                                      \
    }
#define RT_BLOCK_BODY                                                                                          \
    {                                                                                                          \
        const v4d ox = {o.x, o.x, o.x, o.x}, oy = {o.y, o.y, o.y, o.y}, oz = {o.z, o.z, o.z, o.z};           \
        const v4d wx = {w.x, w.x, w.x, w.x}, wy = {w.y, w.y, w.y, w.y}, wz = {w.z, w.z, w.z, w.z};           \
        const v4d iv = {inv, inv, inv, inv}, eps = {1e-9, 1e-9, 1e-9, 1e-9}, one = {1.0, 1.0, 1.0, 1.0};    \
        v4i any = {0, 0, 0, 0};                                                                                \
        for (int k = 0; k < L->n; k += RT_LANES) {                                                             \
            v4d ocx = *(const v4du *)&L->x[k] - ox, ocy = *(const v4du *)&L->y[k] - oy;                          \
            v4d ocz = *(const v4du *)&L->z[k] - oz;                                                             \
            v4d sc = (ocx * wx + ocy * wy + ocz * wz) * iv;                                                    \
            v4d hx = ocx - wx * sc, hy = ocy - wy * sc, hz = ocz - wz * sc;                                    \
            v4d dd = (*(const v4du *)&L->r2[k] - (hx * hx + hy * hy + hz * hz)) * iv;                           \
            v4d half = dd;                                                                                     \
            SQRT4(&half);                                                                                      \
            v4d s0 = sc - half, s1 = sc + half;                                                                \
            any |= ((s0 > eps) & (s0 < one)) | ((s1 > eps) & (s1 < one));                                      \
        }                                                                                                      \
        return (any[0] | any[1] | any[2] | any[3]) != 0;                                                       \
    }

/* correctly rounded square roots, lane by lane (as sqrt()) */
static inline void sqrt4_base(v4d *v)
{
    double *p = (double *)v;
    _mm_store_pd(p, _mm_sqrt_pd(_mm_load_pd(p)));
    _mm_store_pd(p + 2, _mm_sqrt_pd(_mm_load_pd(p + 2)));
}
__attribute__((target("avx2"))) static inline void sqrt4_avx2(v4d *v) { *v = (v4d)_mm256_sqrt_pd((__m256d)*v); }

#define SQRT4 sqrt4_base
static void cand_base(const rt_list *L, vec3 o, vec3 d, double smin, double smax, double *cand) RT_CAND_BODY
static int block_base(const rt_list *L, vec3 o, vec3 w, double inv) RT_BLOCK_BODY
#undef SQRT4
#define SQRT4 sqrt4_avx2
__attribute__((target("avx2"))) static void cand_avx2(const rt_list *L, vec3 o, vec3 d, double smin, double smax,
                                                      double *cand) RT_CAND_BODY
__attribute__((target("avx2"))) static int block_avx2(const rt_list *L, vec3 o, vec3 w, double inv) RT_BLOCK_BODY
#undef SQRT4

static int g_simd = -1; /* rt_simd_force */

void rt_simd_force(int level) { g_simd = level; }

int rt_simd_level(void)
{
    __builtin_cpu_init();
    return g_simd >= 0 ? g_simd : __builtin_cpu_supports("avx2") ? 2 : 1;
}

/* The balls at rest of mask into L. */
static void list_make(const rt_ctx *c, uint32_t mask, rt_list *L)
{
    int n = 0;
    for (uint32_t m = mask & ~c->moving; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        const rt_ball *b = &c->balls[i];
        L->ball[n] = i;
        L->x[n] = b->c0.x;
        L->y[n] = b->c0.y;
        L->z[n] = b->c0.z;
        L->r2[n] = b->r2;
        n++;
    }
    for (; n % RT_LANES; n++) {
        L->ball[n] = -1;
        L->x[n] = L->y[n] = L->z[n] = 0.0;
        L->r2[n] = -1.0; /* no hit: the discriminant is negative, its root NaN */
    }
    L->n = n;
}

RT_INLINE int light_hit(const rt_ctx *c, vec3 o, vec3 d, double smax, double *s, int *which)
{
    int found = 0;
    if (d.z <= 0.0) return 0; /* lights face down: seen from below only */
    for (int i = 0; i < c->s->nlights; i++) {
        const scene_light *l = &c->s->lights[i];
        double sl = (l->center.z - o.z) / d.z;
        if (!(sl > 0.0 && sl < smax)) continue;
        double x = o.x + d.x * sl - l->center.x, y = o.y + d.y * sl - l->center.y;
        if (fabs(x) <= 0.5 * l->size_x && fabs(y) <= 0.5 * l->size_y) {
            smax = sl;
            *s = sl;
            *which = i;
            found = 1;
        }
    }
    return found;
}

/* Entry of the unit ray into prism p within (RT_EPS, smax); sets *s and the entry normal. */
static int prism_hit(const rt_prism *p, vec3 o, vec3 d, double smax, double *s, vec3 *n)
{
    double t0 = RT_EPS, t1 = smax;
    vec3 nin = v3(0, 0, 0);
    if (d.z != 0.0) {
        double a = (p->z0 - o.z) / d.z, b = (p->z1 - o.z) / d.z;
        if (a > b) {
            double tmp = a;
            a = b;
            b = tmp;
        }
        if (a > t0) {
            t0 = a;
            nin = v3(0, 0, d.z < 0.0 ? 1.0 : -1.0);
        }
        if (b < t1) t1 = b;
    } else if (o.z < p->z0 || o.z > p->z1) {
        return 0;
    }
    for (int e = 0; e < p->n && t0 < t1; e++) {
        double num = p->d[e] - (p->nx[e] * o.x + p->ny[e] * o.y);
        double den = p->nx[e] * d.x + p->ny[e] * d.y;
        if (den == 0.0) {
            if (num < 0.0) return 0;
        } else if (den > 0.0) {
            double t = num / den;
            if (t < t1) t1 = t;
        } else {
            double t = num / den;
            if (t > t0) {
                t0 = t;
                nin = v3(p->nx[e], p->ny[e], 0.0);
            }
        }
    }
    if (!(t0 < t1) || (nin.x == 0.0 && nin.y == 0.0 && nin.z == 0.0)) return 0;
    *s = t0;
    *n = nin;
    return 1;
}

/* Is bed point (x, y) in a pocket's hole: the physics' drop disc (table_pocket_at, the region a
 * ball's centre falls in), so the renderer draws the slate, shelves included, exactly where a ball
 * can rest. */
/* Is a rail prism's face with normal n at (x, y) one of its outer faces (vertical, facing away
 * from the table's centre: the apron and the frame's ends)? A pocket's hole is cut through the
 * rail's top and its inner walls only; the hole's disc may reach past the rail's outer edge (a
 * corner's or a side's published hole behind a narrow rail), and a face cut there would show a
 * slot down the apron to the floor. */
static int rail_outer_face(vec3 n, double x, double y) { return fabs(n.z) < 0.5 && n.x * x + n.y * y > 0.0; }

static int in_pocket(const rt_ctx *c, double x, double y)
{
    if (fabs(y) < c->pocket_free_y) return 0; /* most bed hits: exact, no circle test */
    return table_pocket_at(&c->tg, v3(x, y, 0.0)) >= 0;
}

/* The nearest ball of mask within smax, its balls at rest (L, not empty: exactly the balls at rest
 * of mask, in index order) tested in SIMD lanes; then every ball of mask in index order, as one
 * loop testing each would. That loop's smax when it comes to ball j is the least of smax and the
 * distances of the balls before j (a distance not below the running smax changes no minimum), and
 * a ball's distance within a bound is its distance within no bound if that is below the bound: so a
 * ball at rest is taken when its distance (found within the smax of the loop's start) beats the
 * current smax, and the walk below visits the balls at rest in L's order and each moving ball of
 * mask where its index falls among them, with the same smax at each as that loop. Returns the new
 * smax. Kept out of intersect (noinline) so that the camera rays' frames stay small. */
__attribute__((noinline)) static double balls_hit_lanes(const rt_ctx *c, vec3 o, vec3 d, double t, uint32_t mask,
                                                        const rt_list *L, double smax, rt_hit *hit)
{
    _Alignas(32) double cand[RT_LIST_MAX];
    c->cand(L, o, d, RT_EPS, smax, cand);
    int k = 0, best = -1;
    for (uint32_t m = mask & c->moving; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        for (; k < L->n && L->ball[k] >= 0 && L->ball[k] < i; k++)
            if (cand[k] < smax) {
                smax = cand[k];
                best = k;
            }
        const rt_ball *b = &c->balls[i];
        if (!bound_hit(b, o, d, smax)) continue;
        vec3 centre = rt_ball_centre(b, t, NULL);
        double s;
        if (rt_sphere_hit(o, d, centre, b->r2, RT_EPS, smax, &s)) {
            smax = s;
            best = -1;
            hit->s = s;
            hit->kind = HIT_BALL;
            hit->ball = i;
            hit->centre = centre;
        }
    }
    for (; k < L->n; k++) /* the padding's entries are +inf */
        if (cand[k] < smax) {
            smax = cand[k];
            best = k;
        }
    if (best >= 0) {
        int i = L->ball[best];
        hit->s = smax;
        hit->kind = HIT_BALL;
        hit->ball = i;
        hit->centre = c->balls[i].c0;
    }
    return smax;
}

/* The nearest hit along the unit ray o + s d at time t among the balls of mask (L: its balls at rest,
 * list_make), the prisms of pmask, the bed or floor and the lights. */
RT_INLINE void intersect(const rt_ctx *c, vec3 o, vec3 d, double t, uint32_t mask, const rt_list *L, uint32_t pmask,
                         rt_hit *hit)
{
    double smax = HUGE_VAL;
    hit->kind = HIT_NONE;
    hit->s = 0.0; /* ball, centre, light, prism and n are set with the kinds that read them */
    int hole = 0;
    /* the bed plane z = 0, seen from above */
    if (d.z < 0.0 && o.z > 0.0) {
        double s = -o.z / d.z;
        if (!c->pool) {
            smax = s;
            hit->s = s;
            hit->kind = HIT_CLOTH;
        } else {
            double x = o.x + d.x * s, y = o.y + d.y * s;
            /* the slate (table_slate_at: its rectangle less the drop discs), the test the streak
             * analyser's visibility below the slate makes */
            if (fabs(x) <= c->bed_x && fabs(y) <= c->bed_y) {
                if (fabs(y) >= c->pocket_free_y && !table_slate_at(&c->tg, v3(x, y, 0.0))) {
                    hole = 1; /* through the pocket's mouth: whatever is in it, else darkness */
                } else {
                    smax = s;
                    hit->s = s;
                    hit->kind = HIT_CLOTH;
                }
            }
        }
    }
    if (c->pool && hit->kind == HIT_NONE && !hole && d.z < 0.0 && o.z > RT_FLOOR_Z) {
        double s = (RT_FLOOR_Z - o.z) / d.z;
        smax = s;
        hit->s = s;
        hit->kind = HIT_FLOOR;
    }
    while (pmask) {
        int i = __builtin_ctz(pmask);
        pmask &= pmask - 1;
        const rt_prism *p = &c->prisms[i];
        double s;
        vec3 n;
        if (prism_hit(p, o, d, smax, &s, &n)) {
            smax = s;
            hit->s = s;
            hit->kind = HIT_PRISM;
            /* the pocket's opening through the rail (the drop disc cut through its top and its
             * inner walls): its dark inside; the rail's outer face (the apron) is not cut, even
             * where the disc reaches past it */
            const double hx = o.x + d.x * s, hy = o.y + d.y * s;
            if (p->holes && !rail_outer_face(n, hx, hy) && in_pocket(c, hx, hy)) hit->kind = HIT_POCKET;
            hit->prism = i;
            hit->n = n;
        }
    }
    if (L && L->n) {
        smax = balls_hit_lanes(c, o, d, t, mask, L, smax, hit);
    } else {
        while (mask) {
            int i = __builtin_ctz(mask);
            mask &= mask - 1;
            const rt_ball *b = &c->balls[i];
            if (b->moving && !bound_hit(b, o, d, smax)) continue;
            vec3 centre = rt_ball_centre(b, t, NULL);
            double s;
            if (rt_sphere_hit(o, d, centre, b->r2, RT_EPS, smax, &s)) {
                smax = s;
                hit->s = s;
                hit->kind = HIT_BALL;
                hit->ball = i;
                hit->centre = centre;
            }
        }
    }
    /* through the hole: a falling ball is seen, anything else below the bed (the floor, the rails'
     * inner walls under the slate) is the pocket's dark inside */
    if (hole && (hit->kind == HIT_NONE || hit->kind == HIT_FLOOR || (hit->kind == HIT_PRISM && o.z + d.z * hit->s < 0.0))) {
        hit->kind = HIT_POCKET;
        return;
    }
    double sl;
    int which;
    if (light_hit(c, o, d, smax, &sl, &which)) {
        hit->s = sl;
        hit->kind = HIT_LIGHT;
        hit->light = which;
    }
}

/* Is the segment o + s w, s in (0, 1), blocked by a ball? w need not be unit (ww = w.w): the
 * shadow test needs no square root unless the segment comes near a ball. */
static int segment_blocked(const rt_ctx *c, vec3 o, vec3 w, double ww, double t, uint32_t mask, const rt_list *L)
{
    double inv = 1.0 / ww;
    if (L) {
        if (L->n && c->block(L, o, w, inv)) return 1; /* the balls at rest of mask */
        mask &= c->moving;
    }
    while (mask) {
        int i = __builtin_ctz(mask);
        mask &= mask - 1;
        const rt_ball *b = &c->balls[i];
        vec3 centre;
        if (b->moving) {
            /* the swept bounding sphere first */
            vec3 oc = v3_sub(b->bc, o);
            double sb = v3_dot(oc, w) * inv;
            if (sb < 0.0) sb = 0.0;
            if (sb > 1.0) sb = 1.0;
            vec3 h = v3_sub(oc, v3_scale(w, sb));
            if (v3_dot(h, h) > b->br2) continue;
            centre = rt_ball_centre(b, t, NULL);
        } else {
            centre = b->c0;
        }
        vec3 oc = v3_sub(centre, o);
        double sc = v3_dot(oc, w) * inv;            /* closest approach along the segment */
        vec3 h = v3_sub(oc, v3_scale(w, sc));
        double disc = b->r2 - v3_dot(h, h);        /* squared half-chord, in m^2 */
        if (disc < 0.0) continue;
        double half = sqrt(disc * inv);            /* half-chord in units of the segment */
        double s0 = sc - half, s1 = sc + half;
        if ((s0 > 1e-9 && s0 < 1.0) || (s1 > 1e-9 && s1 < 1.0)) return 1;
    }
    return 0;
}

/* Is the segment o + s w, s in (0, 1), blocked by a prism of pmask? Where a pocket is cut through
 * a rail, a segment that enters the rail inside the pocket's circle passes through the hole. */
static int segment_blocked_prism(const rt_ctx *c, vec3 o, vec3 w, uint32_t pmask)
{
    while (pmask) {
        int i = __builtin_ctz(pmask);
        pmask &= pmask - 1;
        const rt_prism *p = &c->prisms[i];
        double s;
        vec3 n;
        if (!prism_hit(p, o, w, 1.0, &s, &n)) continue;
        const double hx = o.x + w.x * s, hy = o.y + w.y * s;
        if (p->holes && !rail_outer_face(n, hx, hy) && in_pocket(c, hx, hy)) continue;
        return 1;
    }
    return 0;
}

/* Does the segment o + s w, s in (0, 1), pass through the box (lo, hi)? (slab test) */
static int segment_hits_box(vec3 o, vec3 w, vec3 lo, vec3 hi)
{
    double s0 = 0.0, s1 = 1.0;
    const double oa[3] = {o.x, o.y, o.z}, wa[3] = {w.x, w.y, w.z};
    const double la[3] = {lo.x, lo.y, lo.z}, ha[3] = {hi.x, hi.y, hi.z};
    for (int k = 0; k < 3; k++) {
        if (wa[k] == 0.0) {
            if (oa[k] < la[k] || oa[k] > ha[k]) return 0;
            continue;
        }
        double a = (la[k] - oa[k]) / wa[k], b = (ha[k] - oa[k]) / wa[k];
        if (a > b) {
            double tmp = a;
            a = b;
            b = tmp;
        }
        if (a > s0) s0 = a;
        if (b < s1) s1 = b;
        if (!(s0 < s1)) return 0;
    }
    return 1;
}

/* ---- shading -------------------------------------------------------------------------------- */

double rt_fresnel_dielectric(double cos_i, double eta) { return shading_fresnel_dielectric(cos_i, eta); }

/* Irradiance / π at p with normal n from every area light (one point each at (lu, lv)).
 * For a light point at offset w (d2 = |w|^2) the geometry term is
 * cos_surface cos_light / d2 = (n.w)(w.z) / d2^2 — no square root needed. */
/* Occluders: the balls of mask, the prisms of pmask, and with body set the table's body (for the
 * floor under it). */
static vec3 direct_light(const rt_ctx *c, vec3 p, vec3 n, double t, double lu, double lv, uint32_t mask,
                         const rt_list *L, uint32_t pmask, int body)
{
    vec3 sum = v3(0, 0, 0);
    vec3 o = v3_add(p, v3_scale(n, RT_EPS));
    for (int i = 0; i < c->s->nlights; i++) {
        const scene_light *l = &c->s->lights[i];
        vec3 lp = v3(l->center.x + (lu - 0.5) * l->size_x, l->center.y + (lv - 0.5) * l->size_y, l->center.z);
        vec3 w = v3_sub(lp, p);
        double cs = v3_dot(n, w), cl = w.z; /* the light's normal is -z */
        if (cs <= 0.0 || cl <= 0.0) continue;
        double d2 = v3_dot(w, w);
        if (mask | pmask || body) {
            vec3 wo = v3_sub(lp, o);
            if (body && segment_hits_box(o, wo, c->body_min, c->body_max)) continue;
            if (pmask && segment_blocked_prism(c, o, wo, pmask)) continue;
            if (mask && segment_blocked(c, o, wo, v3_dot(wo, wo), t, mask, L)) continue;
        }
        double g = shading_area_light_g(cs, cl, l->size_x, l->size_y, d2);
        sum = v3_add(sum, v3_scale(l->radiance, g));
    }
    return sum;
}

/* direct_light for the normal +z (the cloth, the floor) without body, with the same operations
 * on the same values: o = p + n RT_EPS and n.w written out for n = (0, 0, 1) (0 x + 0 y adds a
 * zero to w.z, which changes no bit of the sum nor the sign test; x + 0.0 is kept). Every cloth
 * sample comes here, 95 % of the seed's camera samples. */
RT_INLINE vec3 direct_light_up(const rt_ctx *c, vec3 p, double t, double lu, double lv, uint32_t mask,
                               const rt_list *L, uint32_t pmask)
{
    vec3 sum = v3(0, 0, 0);
    vec3 o = v3(p.x + 0.0, p.y + 0.0, p.z + RT_EPS);
    const int nl = c->s->nlights;
    for (int i = 0; i < nl; i++) {
        const scene_light *l = &c->s->lights[i];
        vec3 lp = v3(l->center.x + (lu - 0.5) * l->size_x, l->center.y + (lv - 0.5) * l->size_y, l->center.z);
        vec3 w = v3_sub(lp, p);
        double cs = (0.0 * w.x + 0.0 * w.y) + w.z, cl = w.z;
        if (cs <= 0.0 || cl <= 0.0) continue;
        double d2 = v3_dot(w, w);
        if (mask | pmask) {
            vec3 wo = v3_sub(lp, o);
            if (pmask && segment_blocked_prism(c, o, wo, pmask)) continue;
            if (mask && segment_blocked(c, o, wo, v3_dot(wo, wo), t, mask, L)) continue;
        }
        double g = shading_area_light_g(cs, cl, l->size_x, l->size_y, d2);
        sum = v3_add(sum, v3_scale(l->radiance, g));
    }
    return sum;
}

static vec3 radiance(const rt_ctx *c, vec3 o, vec3 d, double t, const rt_sample *smp, uint32_t cam_mask,
                     const rt_list *cam_list, uint32_t prism_mask, uint32_t shadow_mask, const rt_list *shadow_list,
                     uint32_t pshadow_mask, int depth, int *first_ball);

/* The radiance the cloth sends back along d from its hit h (kind HIT_CLOTH) of the ray o + s d. */
RT_INLINE vec3 shade_cloth(const rt_ctx *c, vec3 o, vec3 d, double t, const rt_sample *smp, const rt_hit *h,
                           uint32_t shadow_mask, const rt_list *shadow_list, uint32_t pshadow_mask)
{
    vec3 p = v3_add(o, v3_scale(d, h->s));
    p.z = 0.0;
    vec3 e = direct_light_up(c, p, t, smp->lu, smp->lv, shadow_mask, shadow_list, pshadow_mask);
    return v3_mul(c->cloth_albedo, v3_add(e, c->s->environment));
}

/* The radiance along d from the hit h of the ray o + s d (intersect); shadow_list: the balls at
 * rest of shadow_mask (list_make). Kept out of line: the camera samples come here only when they
 * do not hit the cloth (shade_cloth, inline in the pixel loop). */
__attribute__((noinline)) static vec3 shade(const rt_ctx *c, vec3 o, vec3 d, double t, const rt_sample *smp,
                                            const rt_hit *hp, uint32_t shadow_mask, const rt_list *shadow_list,
                                            uint32_t pshadow_mask, int depth)
{
    const rt_hit h = *hp;
    switch (h.kind) {
    case HIT_NONE: return c->s->environment;
    case HIT_LIGHT: return c->s->lights[h.light].radiance;
    case HIT_POCKET: return v3(0.0, 0.0, 0.0);
    case HIT_FLOOR: {
        vec3 p = v3_add(o, v3_scale(d, h.s));
        vec3 e = direct_light(c, p, v3(0, 0, 1), t, smp->lu, smp->lv, 0, c->all_list, 0, c->pool);
        return v3_mul(v3(0.05, 0.045, 0.04), v3_add(e, c->s->environment));
    }
    case HIT_PRISM: {
        vec3 p = v3_add(o, v3_scale(d, h.s));
        vec3 e = direct_light(c, p, h.n, t, smp->lu, smp->lv, c->all_mask, c->all_list, c->all_prisms, 0);
        return v3_mul(c->prisms[h.prism].albedo, v3_add(e, c->s->environment));
    }
    case HIT_CLOTH:
        if (c->cell_shadow && shadow_mask == c->all_mask) { /* a ray from a ball: its cell's balls */
            vec3 p = v3_add(o, v3_scale(d, h.s));
            double fx = (p.x - c->cell_x0) * (1.0 / RT_CELL), fy = (p.y - c->cell_y0) * (1.0 / RT_CELL);
            if (fx >= 0.0 && fy >= 0.0 && fx < c->cells_x && fy < c->cells_y) {
                uint32_t m = c->cell_shadow[(int)fy * c->cells_x + (int)fx];
                return shade_cloth(c, o, d, t, smp, &h, m, NULL, pshadow_mask);
            }
        }
        return shade_cloth(c, o, d, t, smp, &h, shadow_mask, shadow_list, pshadow_mask);
    case HIT_BALL: {
        const rt_ball *b = &c->balls[h.ball];
        vec3 p = v3_add(o, v3_scale(d, h.s));
        vec3 n = v3_scale(v3_sub(p, h.centre), 1.0 / b->r);
        double cos_o = -v3_dot(n, d);
        if (cos_o < 0.0) { /* inside the ball (a camera placed in it): see nothing but the ball */
            n = v3_scale(n, -1.0);
            cos_o = -cos_o;
        }
        quat q;
        rt_ball_centre(b, t, &q);
        vec3 local = q_rotate(q_conj(q), n);
        vec3 albedo = rt_ball_albedo(b, c->glyphs, local);
        double F = rt_fresnel_dielectric(cos_o, SHADING_BALL_IOR);
        vec3 e = direct_light(c, p, n, t, smp->lu, smp->lv, c->all_mask, c->all_list, c->all_prisms, 0);
        vec3 col = v3_scale(v3_mul(albedo, v3_add(e, c->s->environment)), 1.0 - F);
        if (depth < RT_MAX_DEPTH) {
            vec3 r = v3_add(d, v3_scale(n, 2.0 * cos_o));
            vec3 ro = v3_add(p, v3_scale(n, RT_EPS));
            vec3 lr = radiance(c, ro, r, t, smp, c->all_mask, c->all_list, c->all_prisms, c->all_mask, c->all_list,
                                c->all_prisms, depth + 1, NULL);
            col = v3_add(col, v3_scale(lr, F));
        } else {
            col = v3_add(col, v3_scale(c->s->environment, F));
        }
        return col;
    }
    }
    return v3(0, 0, 0);
}

/* cam_list and shadow_list: the balls at rest of cam_mask and shadow_mask (list_make) */
static vec3 radiance(const rt_ctx *c, vec3 o, vec3 d, double t, const rt_sample *smp, uint32_t cam_mask,
                     const rt_list *cam_list, uint32_t prism_mask, uint32_t shadow_mask, const rt_list *shadow_list,
                     uint32_t pshadow_mask, int depth, int *first_ball)
{
    rt_hit h;
    intersect(c, o, d, t, cam_mask, cam_list, prism_mask, &h);
    if (first_ball) *first_ball = h.kind == HIT_BALL ? h.ball : -1;
    return shade(c, o, d, t, smp, &h, shadow_mask, shadow_list, pshadow_mask, depth);
}

/* ---- culling -------------------------------------------------------------------------------- */

/* Set `bit` in masks[] of every tile onto which the box (lo, hi) may project. */
static void mark_box_tiles(const rt_ctx *c, vec3 lo, vec3 hi, uint32_t *masks, uint32_t bit)
{
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    int behind = 0;
    for (int k = 0; k < 8; k++) {
        vec3 p = v3(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z);
        double x, y;
        if (!camera_project(&c->cam, p, &x, &y)) {
            behind = 1; /* a corner behind the eye: no bound on the screen */
            break;
        }
        x0 = fmin(x0, x);
        x1 = fmax(x1, x);
        y0 = fmin(y0, y);
        y1 = fmax(y1, y);
    }
    int tx0 = 0, ty0 = 0, tx1 = c->tiles_x - 1, ty1 = c->tiles_y - 1;
    if (!behind) {
        tx0 = (int)fmax(0.0, floor((x0 - 1.0) / RT_TILE));
        ty0 = (int)fmax(0.0, floor((y0 - 1.0) / RT_TILE));
        tx1 = (int)fmin((double)(c->tiles_x - 1), floor((x1 + 1.0) / RT_TILE));
        ty1 = (int)fmin((double)(c->tiles_y - 1), floor((y1 + 1.0) / RT_TILE));
    }
    for (int ty = ty0; ty <= ty1; ty++)
        for (int tx = tx0; tx <= tx1; tx++) masks[ty * c->tiles_x + tx] |= bit;
}

/* Can an object in the box (lo, hi) shadow a cloth point of area = {x0, y0, x1, y1}, lit by lights
 * within lights = {x0, y0, x1, y1} at heights of at least light_zmin? A segment from a cloth point
 * P to a light point passes below the object's top only within the area's box moved towards the
 * lights' box by at most (top / light height). */
static int may_shadow(const rt_ctx *c, const double area[4], const double lights[4], vec3 lo, vec3 hi)
{
    if (c->s->nlights == 0 || !(c->light_zmin > hi.z)) return 1;
    double f = fmax(0.0, hi.z) / c->light_zmin;
    double bx0 = fmin(area[0], area[0] + (lights[0] - area[0]) * f);
    double bx1 = fmax(area[2], area[2] + (lights[2] - area[2]) * f);
    double by0 = fmin(area[1], area[1] + (lights[1] - area[1]) * f);
    double by1 = fmax(area[3], area[3] + (lights[3] - area[3]) * f);
    double pad = 1e-6;
    return hi.x >= bx0 - pad && lo.x <= bx1 + pad && hi.y >= by0 - pad && lo.y <= by1 + pad;
}

static void build_tiles(rt_ctx *c)
{
    int nt = c->tiles_x * c->tiles_y;
    /* camera masks from the projected swept boxes */
    for (int t = 0; t < nt; t++) c->tile_cam[t] = c->tile_prism[t] = 0;
    for (int i = 0; i < c->nballs; i++) mark_box_tiles(c, c->balls[i].bmin, c->balls[i].bmax, c->tile_cam, 1u << i);
    for (int i = 0; i < c->nprisms; i++)
        mark_box_tiles(c, c->prisms[i].bmin, c->prisms[i].bmax, c->tile_prism, 1u << i);
    /* shadow masks of balls and prisms (may_shadow) */
    double lx0 = HUGE_VAL, ly0 = HUGE_VAL, lx1 = -HUGE_VAL, ly1 = -HUGE_VAL;
    for (int i = 0; i < c->s->nlights; i++) {
        const scene_light *l = &c->s->lights[i];
        lx0 = fmin(lx0, l->center.x - 0.5 * l->size_x);
        lx1 = fmax(lx1, l->center.x + 0.5 * l->size_x);
        ly0 = fmin(ly0, l->center.y - 0.5 * l->size_y);
        ly1 = fmax(ly1, l->center.y + 0.5 * l->size_y);
    }
    for (int ty = 0; ty < c->tiles_y; ty++)
        for (int tx = 0; tx < c->tiles_x; tx++) {
            uint32_t m = 0;
            double ax0 = HUGE_VAL, ay0 = HUGE_VAL, ax1 = -HUGE_VAL, ay1 = -HUGE_VAL;
            int open = 0; /* the tile sees past the horizon: no bound */
            for (int k = 0; k < 4; k++) {
                double px = (double)((tx + (k & 1)) * RT_TILE), py = (double)((ty + (k >> 1)) * RT_TILE);
                vec3 d = camera_dir(&c->cam, px, py);
                if (!(d.z < 0.0) || !(c->cam.eye.z > 0.0)) {
                    open = 1;
                    break;
                }
                double s = -c->cam.eye.z / d.z;
                double x = c->cam.eye.x + d.x * s, y = c->cam.eye.y + d.y * s;
                ax0 = fmin(ax0, x);
                ax1 = fmax(ax1, x);
                ay0 = fmin(ay0, y);
                ay1 = fmax(ay1, y);
            }
            double area[4] = {ax0, ay0, ax1, ay1}, lights[4] = {lx0, ly0, lx1, ly1};
            for (int i = 0; i < c->nballs; i++)
                if (open || may_shadow(c, area, lights, c->balls[i].bmin, c->balls[i].bmax)) m |= 1u << i;
            c->tile_shadow[ty * c->tiles_x + tx] = m;
            uint32_t pm = 0;
            for (int i = 0; i < c->nprisms; i++)
                if (open || may_shadow(c, area, lights, c->prisms[i].bmin, c->prisms[i].bmax)) pm |= 1u << i;
            c->tile_pshadow[ty * c->tiles_x + tx] = pm;
        }
    /* the cloth's cells around the balls (a cell's area is its square, the same test) */
    if (!c->cell_shadow) return;
    for (int cy = 0; cy < c->cells_y; cy++)
        for (int cx = 0; cx < c->cells_x; cx++) {
            double area[4] = {c->cell_x0 + cx * RT_CELL, c->cell_y0 + cy * RT_CELL, c->cell_x0 + (cx + 1) * RT_CELL,
                              c->cell_y0 + (cy + 1) * RT_CELL};
            double lights[4] = {lx0, ly0, lx1, ly1};
            uint32_t m = 0;
            for (int i = 0; i < c->nballs; i++)
                if (may_shadow(c, area, lights, c->balls[i].bmin, c->balls[i].bmax)) m |= 1u << i;
            c->cell_shadow[cy * c->cells_x + cx] = m;
        }
}

/* The grid of cells: the balls' swept boxes on the cloth and what their shadows can reach, within
 * RT_CELLS_MAX cells a side (0: no grid, every ball is tested). */
static int cells_make(rt_ctx *c)
{
    if (c->nballs == 0 || c->s->nlights == 0) return 0;
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    for (int i = 0; i < c->nballs; i++) {
        const rt_ball *b = &c->balls[i];
        x0 = fmin(x0, b->bmin.x);
        y0 = fmin(y0, b->bmin.y);
        x1 = fmax(x1, b->bmax.x);
        y1 = fmax(y1, b->bmax.y);
    }
    const double pad = 0.25; /* m: the shadows' reach around the boxes that the grid covers */
    x0 -= pad;
    y0 -= pad;
    x1 += pad;
    y1 += pad;
    if (!(x1 - x0 < RT_CELLS_MAX * RT_CELL) || !(y1 - y0 < RT_CELLS_MAX * RT_CELL)) return 0;
    c->cell_x0 = x0;
    c->cell_y0 = y0;
    c->cells_x = (int)ceil((x1 - x0) / RT_CELL);
    c->cells_y = (int)ceil((y1 - y0) / RT_CELL);
    c->cell_shadow = malloc((size_t)c->cells_x * (size_t)c->cells_y * sizeof *c->cell_shadow);
    return c->cell_shadow ? 0 : -1;
}

/* ---- the pool table ------------------------------------------------------------------------ */

/* A prism over the convex polygon v[0..n-1] (either winding). */
static void add_prism(rt_ctx *c, const vec3 *v, int n, double z0, double z1, vec3 albedo, int holes)
{
    rt_prism *p = &c->prisms[c->nprisms++];
    memset(p, 0, sizeof *p);
    p->n = n;
    vec3 centroid = v3(0, 0, 0);
    for (int i = 0; i < n; i++) centroid = v3_add(centroid, v3_scale(v[i], 1.0 / n));
    p->bmin = v3(HUGE_VAL, HUGE_VAL, z0);
    p->bmax = v3(-HUGE_VAL, -HUGE_VAL, z1);
    for (int i = 0; i < n; i++) {
        vec3 a = v[i], b = v[(i + 1) % n];
        double nx = b.y - a.y, ny = -(b.x - a.x), l = hypot(nx, ny);
        nx /= l;
        ny /= l;
        if (nx * (centroid.x - a.x) + ny * (centroid.y - a.y) > 0.0) { /* outward */
            nx = -nx;
            ny = -ny;
        }
        p->nx[i] = nx;
        p->ny[i] = ny;
        p->d[i] = nx * a.x + ny * a.y;
        p->bmin.x = fmin(p->bmin.x, a.x);
        p->bmin.y = fmin(p->bmin.y, a.y);
        p->bmax.x = fmax(p->bmax.x, a.x);
        p->bmax.y = fmax(p->bmax.y, a.y);
    }
    p->z0 = z0;
    p->z1 = z1;
    p->albedo = albedo;
    p->holes = holes;
}

/* The jaw segment starting at bed point a, or NULL. */
static const table_segment *jaw_at(const table_geometry *g, vec3 a)
{
    for (int i = 0; i < g->nsegments; i++) {
        const table_segment *s = &g->segments[i];
        if (s->kind == TABLE_SEG_JAW && fabs(s->a.x - a.x) < 1e-12 && fabs(s->a.y - a.y) < 1e-12) return s;
    }
    return NULL;
}

/* Cushions (cloth-covered, from the nose line back to the rail, with the pocket jaws as their
 * ends) and the wooden rails around them, from the same geometry the physics uses. The cushion
 * top is drawn a little above the nose height (the nose is the rubber's furthest point; the top
 * slopes up behind it). */
static int build_table(rt_ctx *c, char *err, size_t errlen)
{
    const scene_table *t = &c->s->table;
    c->pool = t->kind == SCENE_TABLE_POOL;
    if (!c->pool) return 0;
    if (table_build(t, &c->tg, err, errlen) != 0) return -1;
    const table_geometry *g = &c->tg;
    double L2 = g->half_length, W2 = g->half_width, cw = t->cushion_width, rw = t->rail_width;
    double top = g->cushion_top;
    vec3 cushion = v3_scale(t->cloth_color, 0.85);
    for (int i = 0; i < g->nsegments; i++) {
        const table_segment *s = &g->segments[i];
        if (s->kind != TABLE_SEG_RAIL) continue;
        const table_segment *ja = jaw_at(g, s->a), *jb = jaw_at(g, s->b);
        if (!ja || !jb) continue;
        vec3 quad[4] = {s->a, s->b, jb->b, ja->b};
        add_prism(c, quad, 4, 0.0, top, cushion, 0);
    }
    /* the rails: a frame of four boxes outside the cushions, cut by the drop discs */
    double X = L2 + cw, Y = W2 + cw, rtop = g->rail_top;
    vec3 wood = t->rail_color;
    vec3 b0[4] = {v3(-X - rw, -Y - rw, 0), v3(X + rw, -Y - rw, 0), v3(X + rw, -Y, 0), v3(-X - rw, -Y, 0)};
    vec3 b1[4] = {v3(-X - rw, Y, 0), v3(X + rw, Y, 0), v3(X + rw, Y + rw, 0), v3(-X - rw, Y + rw, 0)};
    vec3 b2[4] = {v3(-X - rw, -Y, 0), v3(-X, -Y, 0), v3(-X, Y, 0), v3(-X - rw, Y, 0)};
    vec3 b3[4] = {v3(X, -Y, 0), v3(X + rw, -Y, 0), v3(X + rw, Y, 0), v3(X, Y, 0)};
    add_prism(c, b0, 4, -0.25, rtop, wood, 1);
    add_prism(c, b1, 4, -0.25, rtop, wood, 1);
    add_prism(c, b2, 4, -0.25, rtop, wood, 1);
    add_prism(c, b3, 4, -0.25, rtop, wood, 1);
    c->bed_x = g->bed_half_length; /* = X, Y: one definition of the slate (table.h) */
    c->bed_y = g->bed_half_width;
    c->body_min = v3(-X - rw, -Y - rw, -0.25);
    c->body_max = v3(X + rw, Y + rw, 0.0);
    c->pocket_free_y = HUGE_VAL;
    for (int k = 0; k < g->npockets; k++)
        c->pocket_free_y = fmin(c->pocket_free_y, fabs(g->pockets[k].centre.y) - g->pockets[k].radius);
    c->all_prisms = c->nprisms ? (uint32_t)((1ull << c->nprisms) - 1) : 0;
    return 0;
}

/* ---- the image ------------------------------------------------------------------------------ */

render_opts render_default_opts(const scene *s)
{
    render_opts o;
    memset(&o, 0, sizeof o);
    o.width = s->camera.width;
    o.height = s->camera.height;
    o.spp = s->camera.spp;
    o.open = s->camera.shutter_open;
    o.shutter = s->camera.shutter;
    o.seed = 1;
    o.curve = s->camera.curve;
    o.rolling = s->camera.rolling;
    return o;
}

double render_memory_bytes(const render_opts *o, int nballs)
{
    double npix = (double)o->width * (double)o->height;
    double tiles = ceil(o->width / (double)RT_TILE) * ceil(o->height / (double)RT_TILE);
    return npix * (12.0 + (o->coverage ? 4.0 * nballs : 0.0)) + 16.0 * tiles;
}

void render_image_free(render_image *img)
{
    free(img->rgb);
    free(img->cov);
    memset(img, 0, sizeof *img);
}

int render_scene(const scene *s, const render_opts *o, render_image *img, char *err, size_t errlen)
{
    memset(img, 0, sizeof *img);
    if (o->width < 1 || o->height < 1 || o->spp < 1) {
        snprintf(err, errlen, "image size and samples per pixel must be at least 1");
        return -1;
    }
    if ((double)o->width * (double)o->height > RENDER_MAX_PIXELS) {
        snprintf(err, errlen, "a %dx%d image has more than the %.0f pixels (16384x16384) the renderer makes", o->width,
                 o->height, RENDER_MAX_PIXELS);
        return ST_LIMIT;
    }
    if (s->nballs > 32) {
        snprintf(err, errlen, "at most 32 balls can be rendered");
        return -1;
    }
    rt_ctx *c = calloc(1, sizeof *c);
    if (!c) {
        snprintf(err, errlen, "out of memory");
        return ST_NOMEM;
    }
    c->s = s;
    scene_camera cam = s->camera;
    cam.width = o->width;
    cam.height = o->height;
    c->cam = camera_make(&cam);
    if (!(v3_len(v3_cross(v3_sub(cam.look_at, cam.eye), cam.up)) > 0.0)) {
        snprintf(err, errlen, "%s: camera: eye, look_at and up must not be in line", s->path ? s->path : "scene");
        free(c);
        return -1;
    }
    c->nballs = s->nballs;
    c->all_mask = c->nballs ? (uint32_t)((1ull << c->nballs) - 1) : 0;
    shutter_map smap;
    if (shutter_map_make(&o->curve, o->shutter, &smap, err, errlen) != 0) {
        free(c);
        return -1;
    }
    const double readout = o->rolling.readout > 0.0 ? o->rolling.readout : 0.0;
    /* the window every row's exposure lies in (the last row opens `readout` late at most) */
    double t0 = o->open, t1 = o->open + o->shutter + readout;
    rt_balls_prepare(s, t0, t1, c->balls);
    for (int i = 0; i < c->nballs; i++)
        if (c->balls[i].moving) c->moving |= 1u << i;
    list_make(c, c->all_mask, &c->all_static);
    int level = rt_simd_level();
    c->all_list = level > 0 ? &c->all_static : NULL;
    c->cand = level > 1 ? cand_avx2 : cand_base;
    c->block = level > 1 ? block_avx2 : block_base;
    c->cloth_albedo = s->table.cloth_color;
    c->light_zmin = HUGE_VAL;
    for (int i = 0; i < s->nlights; i++) c->light_zmin = fmin(c->light_zmin, s->lights[i].center.z);
    if (build_table(c, err, errlen) != 0) {
        free(c);
        return -1;
    }
    int gcode = 0;
    if (!(c->glyphs = rt_glyphs_get(&gcode, err, errlen))) {
        free(c);
        return gcode == ST_NOMEM ? ST_NOMEM : -1;
    }
    c->tiles_x = (o->width + RT_TILE - 1) / RT_TILE;
    c->tiles_y = (o->height + RT_TILE - 1) / RT_TILE;
    size_t nt = (size_t)c->tiles_x * (size_t)c->tiles_y;
    size_t npix = (size_t)o->width * (size_t)o->height;
    c->tile_cam = malloc(nt * sizeof *c->tile_cam);
    c->tile_shadow = malloc(nt * sizeof *c->tile_shadow);
    c->tile_prism = malloc(nt * sizeof *c->tile_prism);
    c->tile_pshadow = malloc(nt * sizeof *c->tile_pshadow);
    img->width = o->width;
    img->height = o->height;
    img->rgb = malloc(npix * 3 * sizeof *img->rgb);
    if (o->coverage) {
        img->ncov = c->nballs;
        for (int i = 0; i < c->nballs; i++) img->cov_ball[i] = c->balls[i].number;
        img->cov = calloc(npix * (size_t)(img->ncov ? img->ncov : 1), sizeof *img->cov);
    }
    /* the cloth's cells are made only once the buffers above exist (|| stops at the first failure) */
    if (!c->tile_cam || !c->tile_shadow || !c->tile_prism || !c->tile_pshadow || !img->rgb ||
        (o->coverage && !img->cov) || (!o->no_culling && cells_make(c) != 0)) {
        snprintf(err, errlen, "out of memory for a %dx%d image", o->width, o->height);
        free(c->tile_cam);
        free(c->tile_shadow);
        free(c->tile_prism);
        free(c->tile_pshadow);
        free(c);
        render_image_free(img);
        return ST_NOMEM;
    }
    build_tiles(c);
    if (o->no_culling)
        for (size_t t = 0; t < nt; t++) {
            c->tile_cam[t] = c->tile_shadow[t] = c->all_mask;
            c->tile_prism[t] = c->tile_pshadow[t] = c->all_prisms;
        }
    rt_sampler_init();

    int threads = o->threads > 0 ? o->threads : omp_get_max_threads();
    int done = 0, shown = -1;
    int alloc_fail = 0;
    const int spp = o->spp;
    const int box = smap.box;       /* read once: smap's address is taken, so a load per sample */
    const double box_s = smap.S;
#pragma omp parallel num_threads(threads)
    {
        rt_sample *smp = malloc((size_t)spp * sizeof *smp);
        int *scratch = malloc((size_t)RT_SCRATCH_INTS(spp) * sizeof *scratch);
        if (!smp || !scratch) {
#pragma omp atomic write
            alloc_fail = 1;
        }
#pragma omp for schedule(dynamic, 1)
        for (long tile = 0; tile < (long)nt; tile++) {
            if (!smp || !scratch) continue;
            if (o->cancel && __atomic_load_n(o->cancel, __ATOMIC_RELAXED)) continue; /* a tile at most */
            int tx = (int)(tile % c->tiles_x), ty = (int)(tile / c->tiles_x);
            uint32_t cam_mask = c->tile_cam[tile], shadow_mask = c->tile_shadow[tile];
            uint32_t prism_mask = c->tile_prism[tile], pshadow_mask = c->tile_pshadow[tile];
            /* a tile's masks hold few balls: the scalar loops, no lists (NULL) */
            const rt_list *cam_list = NULL, *shadow_list = NULL;
            for (int j = ty * RT_TILE; j < (ty + 1) * RT_TILE && j < o->height; j++) {
                const double row_open = readout > 0.0 ? t0 + rolling_row_offset(&o->rolling, j, o->height) : t0;
                for (int i = tx * RT_TILE; i < (tx + 1) * RT_TILE && i < o->width; i++) {
                    size_t pix = (size_t)j * (size_t)o->width + (size_t)i;
                    rt_rng rng;
                    rt_rng_seed(&rng, o->seed, (uint64_t)pix);
                    rt_pixel_samples(o->sampler, spp, &rng, smp, scratch);
                    double acc[3] = {0, 0, 0};
                    int hits[32] = {0};
                    for (int k = 0; k < spp; k++) {
                        double x = i + smp[k].px, y = j + smp[k].py;
                        vec3 d = v3_norm(camera_dir(&c->cam, x, y));
                        double t = row_open + (box ? smp[k].t * box_s : shutter_map_time(&smap, smp[k].t));
                        /* radiance() at depth 0, with the cloth's shading inline */
                        rt_hit h;
                        intersect(c, c->cam.eye, d, t, cam_mask, cam_list, prism_mask, &h);
                        int first = h.kind == HIT_BALL ? h.ball : -1;
                        vec3 L = h.kind == HIT_CLOTH
                                     ? shade_cloth(c, c->cam.eye, d, t, &smp[k], &h, shadow_mask, shadow_list, pshadow_mask)
                                     : shade(c, c->cam.eye, d, t, &smp[k], &h, shadow_mask, shadow_list, pshadow_mask, 0);
                        acc[0] += L.x;
                        acc[1] += L.y;
                        acc[2] += L.z;
                        if (first >= 0) hits[first]++;
                    }
                    img->rgb[3 * pix + 0] = (float)(acc[0] / spp);
                    img->rgb[3 * pix + 1] = (float)(acc[1] / spp);
                    img->rgb[3 * pix + 2] = (float)(acc[2] / spp);
                    if (o->coverage)
                        for (int b = 0; b < img->ncov; b++)
                            img->cov[pix * (size_t)img->ncov + (size_t)b] = (float)((double)hits[b] / spp);
                }
            }
            if (o->progress) {
                int d;
#pragma omp atomic capture
                d = ++done;
                int pct = (int)(100.0 * d / (double)nt);
                if (omp_get_thread_num() == 0 && pct != shown) {
                    shown = pct;
                    o->progress(o->progress_user, (double)d / (double)nt);
                }
            }
        }
        free(smp);
        free(scratch);
    }
    const int cancelled = o->cancel && __atomic_load_n(o->cancel, __ATOMIC_RELAXED);
    if (o->progress && !alloc_fail && !cancelled) o->progress(o->progress_user, 1.0);
    free(c->tile_cam);
    free(c->tile_shadow);
    free(c->tile_prism);
    free(c->tile_pshadow);
    free(c->cell_shadow);
    free(c);
    if (alloc_fail) {
        snprintf(err, errlen, "out of memory for the samples");
        render_image_free(img);
        return ST_NOMEM;
    }
    if (cancelled) {
        snprintf(err, errlen, "the render was cancelled");
        render_image_free(img);
        return ST_CANCELLED;
    }
    return 0;
}
