/* detect.c — when is the next event? Contact times as roots of polynomials in τ = t − now.
 *
 * Every moving ball's centre is a quadratic in τ within its segment: r(τ) = C + B τ + A τ² with
 * A = a/2. So:
 *   - ball–ball: |r_i − r_j|² − D² is a quartic (Leckie & Greenspan 2005 §3.1), D the horizontal
 *     centre distance at contact (R_i + R_j for equal radii);
 *   - ball–cushion segment: n·(r − a) − r_eff is a quadratic; the contact counts only if the centre
 *     then projects inside the segment (the ends are covered by the points below);
 *   - ball–point (the convex jaw vertices): |r − p|² − r_eff² is a quartic;
 *   - pocket capture: |r − c|² − ρ² is a quartic, c and ρ the pocket's drop circle (the edge of the
 *     slate's hole behind the shelf, common/table.h): the ball falls when its centre passes it.
 * Every one is handed to sim_first_contact() (roots.c), which applies the contact policy: a contact
 * is an event only when the bodies approach (f decreasing), a touching pair (within SIM_TOUCH) that
 * approaches is an event now, a touching pair that separates is no event. That policy is what makes
 * frozen racks and Newton's-cradle chains work: after a collision the pair separates, the next pair
 * in the chain approaches at τ = 0, and so on.
 *
 * Cheap exclusion first (most pairs are far apart): a bound on how far the two centres can move in
 * the window, then a Bernstein-coefficient test (all Bernstein coefficients of f on [0, T] positive
 * means f > 0 on [0, T]: Farouki & Rajan 1987, the convex hull property), which rejects most close
 * but non-colliding pairs without a root search.
 */
#include <math.h>
#include <string.h>

#include "internal.h"

static int moving(const sim_body *b) { return b->state == BS_STATE_SLIDING || b->state == BS_STATE_ROLLING; }

/* f > 0 on [0, T] certified by the Bernstein coefficients of the quartic c on [0, T]. */
static inline __attribute__((always_inline)) int bernstein_positive(const double *c, double T)
{
    double c1 = c[1] * T, c2 = c[2] * T * T, c3 = c[3] * T * T * T, c4 = c[4] * T * T * T * T;
    double b0 = c[0];
    double b1 = b0 + 0.25 * c1;
    double b2 = b0 + 0.5 * c1 + c2 / 6.0;
    double b3 = b0 + 0.75 * c1 + 0.5 * c2 + 0.25 * c3;
    double b4 = b0 + c1 + c2 + c3 + c4;
    return b0 > 0.0 && b1 > 0.0 && b2 > 0.0 && b3 > 0.0 && b4 > 0.0;
}

/* f > 0 on [0, T] certified with a margin by the Bernstein coefficients of each half of [0, T]
 * (one de Casteljau split of those of bernstein_positive): every coefficient above
 * 1e-12 · Σ|c_k| T^k, a thousand times the rounding of this computation and of any Horner
 * evaluation of f on [0, T], so that f evaluates positive everywhere on [0, T] and
 * sim_first_contact could only have answered "no contact". Most close pairs that the whole
 * interval's test leaves (a minimum of f inside) it rejects without the root search. */
static int bernstein_positive_split(const double *c, double T)
{
    double c1 = c[1] * T, c2 = c[2] * T * T, c3 = c[3] * T * T * T, c4 = c[4] * T * T * T * T;
    double m = 1e-12 * (fabs(c[0]) + fabs(c1) + fabs(c2) + fabs(c3) + fabs(c4));
    double b0 = c[0], b1 = c[0] + 0.25 * c1, b2 = c[0] + 0.5 * c1 + c2 / 6.0, b3 = c[0] + 0.75 * c1 + 0.5 * c2 + 0.25 * c3,
           b4 = c[0] + c1 + c2 + c3 + c4;
    /* de Casteljau at 1/2, level by level: the left half's coefficients are the first of each
     * level (b0, q0, p0, s0, u), the right's the last (b4, q3, p2, s1, u) */
    if (!(b0 > m) || !(b4 > m)) return 0;
    double q0 = 0.5 * (b0 + b1), q1 = 0.5 * (b1 + b2), q2 = 0.5 * (b2 + b3), q3 = 0.5 * (b3 + b4);
    if (!(q0 > m) || !(q3 > m)) return 0;
    double p0 = 0.5 * (q0 + q1), p1 = 0.5 * (q1 + q2), p2 = 0.5 * (q2 + q3);
    if (!(p0 > m) || !(p2 > m)) return 0;
    double s0 = 0.5 * (p0 + p1), s1 = 0.5 * (p1 + p2);
    if (!(s0 > m) || !(s1 > m)) return 0;
    return 0.5 * (s0 + s1) > m;
}

/* The end of the window past which a contact would come strictly after best_t (the best own
 * event found so far): best_t − t widened by 1e-6 of itself and 1 ns, far beyond the rounding of
 * best_t − t and of t + τ (|t| <= SCENE_MAX_TIME: an ulp is at most 4.6e-13 s), and never past T.
 * A contact polynomial certified positive over [0, window] (below) has no contact that could
 * become the best: either none at all or one later than best_t, which sim_next_less rejects. */
static double window_before(double t, double best_t, double T)
{
    double Wb = best_t - t;
    if (!(Wb < T)) return T;
    double W = Wb + 1e-6 * Wb + 1e-9;
    return W < T ? W : T;
}

/* f = c[0] + ... + c[deg] τ^deg (deg 2 or 4) above floor_ on [0, W], certified with a margin by
 * its Bernstein coefficients on [0, W] (the convex hull property, as bernstein_positive): every
 * coefficient above floor_ + 1e-12 · Σ|c_k| W^k, a thousand times the rounding of this
 * computation and of any Horner evaluation of f on [0, W]. Then sim_first_contact (tol <= floor_)
 * evaluates f above tol everywhere on [0, W], and a root it finds lies beyond W: a Newton step
 * from where f exceeds the margin moves by more than its stopping size, and the bracket's end
 * with f <= 0 lies beyond W. */
static int positive_on(const double *c, int deg, double W, double floor_)
{
    if (deg == 2) {
        double c1 = c[1] * W, c2 = c[2] * W * W;
        double m = floor_ + 1e-12 * (fabs(c[0]) + fabs(c1) + fabs(c2));
        return c[0] > m && c[0] + 0.5 * c1 > m && c[0] + c1 + c2 > m;
    }
    double c1 = c[1] * W, c2 = c[2] * W * W, c3 = c[3] * W * W * W, c4 = c[4] * W * W * W * W;
    double m = floor_ + 1e-12 * (fabs(c[0]) + fabs(c1) + fabs(c2) + fabs(c3) + fabs(c4));
    return c[0] > m && c[0] + 0.25 * c1 > m && c[0] + 0.5 * c1 + c2 / 6.0 > m &&
           c[0] + 0.75 * c1 + 0.5 * c2 + 0.25 * c3 > m && c[0] + c1 + c2 + c3 + c4 > m;
}

/* 1 if the centre's projection along segment sg, over τ in [0, W] of the path r + v τ + ½ a τ²,
 * stays outside [0, len] by more than 1 nm (the rounding of the position at a contact time and
 * of this bound is below 1e-10 m): a contact with the segment's line in that window projects
 * outside the segment, which the cushion test rejects. */
static int along_outside(const table_segment *sg, vec3 r, vec3 v, vec3 a, double W)
{
    double al = sg->t.x * (r.x - sg->a.x) + sg->t.y * (r.y - sg->a.y);
    double be = sg->t.x * v.x + sg->t.y * v.y;
    double ga = 0.5 * (sg->t.x * a.x + sg->t.y * a.y);
    double e = al + be * W + ga * W * W;
    double lo = al < e ? al : e, hi = al < e ? e : al;
    if (ga != 0.0) {
        double tv = -be / (2.0 * ga);
        if (tv > 0.0 && tv < W) {
            double m = al + be * tv + ga * tv * tv;
            if (m < lo) lo = m;
            if (m > hi) hi = m;
        }
    }
    double margin = 1e-9 + 1e-12 * (fabs(al) + fabs(be) * W + fabs(ga) * W * W);
    return hi < -margin || lo > sg->len + margin;
}

/* Coefficients of |C + B τ + A τ²|² − D², ascending. */
static inline __attribute__((always_inline)) void distance_quartic(vec3 C, vec3 B, vec3 A, double D2, double *c)
{
    c[0] = (C.x * C.x + C.y * C.y) - D2;
    c[1] = 2.0 * (B.x * C.x + B.y * C.y);
    c[2] = (B.x * B.x + B.y * B.y) + 2.0 * (A.x * C.x + A.y * C.y);
    c[3] = 2.0 * (A.x * B.x + A.y * B.y);
    c[4] = A.x * A.x + A.y * A.y;
}

void sim_pair_side_make(const sim_world *w, int i, double t, sim_pair_side *x)
{
    const sim_body *bi = &w->body[i];
    x->i = i;
    x->pocketed = bi->state == BS_STATE_POCKETED;
    x->moving = moving(bi);
    if (x->pocketed) return;
    x->r = sim_body_pos(bi, t);
    x->v = sim_body_vel(bi, t);
    x->a = x->moving ? bi->a : v3(0, 0, 0);
    x->len_v = v3_len(x->v);
    x->len_a = v3_len(x->a);
}

double sim_predict_pair(const sim_world *w, int i, int j, double t, double t_max)
{
    sim_pair_side x;
    sim_pair_side_make(w, i, t, &x);
    return sim_predict_pair_side(w, &x, j, t, t_max);
}

static inline __attribute__((always_inline)) double pair_tail(const sim_world *w, const sim_pair_side *x,
                                                              const sim_body *bj, double t, double T, vec3 rj,
                                                              vec3 vj, vec3 aj, double D2, double D, double dist2);

double sim_predict_pair_side(const sim_world *w, const sim_pair_side *x, int j, double t, double t_max)
{
    const int i = x->i;
    const sim_body *bi = &w->body[i], *bj = &w->body[j];
    if (x->pocketed || bj->state == BS_STATE_POCKETED) return SIM_INF;
    int mi = x->moving, mj = moving(bj);
    if (!mi && !mj) return SIM_INF;
    double T = t_max - t;
    if (!(T >= 0.0)) return SIM_INF;
    vec3 ri = x->r, rj = sim_body_pos(bj, t);
    vec3 vj = sim_body_vel(bj, t);
    vec3 aj = mj ? bj->a : v3(0, 0, 0);
    double Ri = w->param[i].radius, Rj = w->param[j].radius;
    double D2 = (Ri + Rj) * (Ri + Rj) - (Ri - Rj) * (Ri - Rj); /* horizontal, centres at z = R */
    double D = sqrt(D2);
    vec3 C = v3(ri.x - rj.x, ri.y - rj.y, 0.0);
    double dist2 = C.x * C.x + C.y * C.y;
    double sweep = 2.0 * (bi->reach + bj->reach);
    if (isfinite(T)) {
        double s = (x->len_v + v3_len(vj)) * T + 0.5 * (x->len_a + v3_len(aj)) * T * T;
        if (s < sweep) sweep = s;
    }
    double lim = D + sweep + SIM_TOUCH;
    if (dist2 > lim * lim) return SIM_INF;
    return pair_tail(w, x, bj, t, T, rj, vj, aj, D2, D, dist2);
}

double sim_predict_pair_kept(const sim_world *w, const sim_pair_side *x, int j, double t, const sim_pair_row *row)
{
    return sim_predict_pair_kept_at(w, x, j, j, t, row);
}

double sim_predict_pair_kept_at(const sim_world *w, const sim_pair_side *x, int j, int c, double t,
                                const sim_pair_row *row)
{
    if (row->dist2[c] > row->lim2[c]) return SIM_INF; /* the bound test, on the lanes' values */
    const sim_body *bj = &w->body[j];
    int mj = moving(bj);
    double Ri = w->param[x->i].radius, Rj = w->param[j].radius;
    double D2 = (Ri + Rj) * (Ri + Rj) - (Ri - Rj) * (Ri - Rj);
    return pair_tail(w, x, bj, t, row->T[c], sim_body_pos(bj, t), sim_body_vel(bj, t), mj ? bj->a : v3(0, 0, 0), D2,
                     row->D[c], row->dist2[c]);
}

/* sim_predict_pair_side past its bound test: the distance quartic, its Bernstein tests, the root. */
static inline __attribute__((always_inline)) double pair_tail(const sim_world *w, const sim_pair_side *x,
                                                              const sim_body *bj, double t, double T, vec3 rj,
                                                              vec3 vj, vec3 aj, double D2, double D, double dist2)
{
    const sim_body *bi = &w->body[x->i];
    vec3 ri = x->r, vi = x->v, ai = x->a;
    vec3 C = v3(ri.x - rj.x, ri.y - rj.y, 0.0);
    double dist = sqrt(dist2);
    vec3 B = v3(vi.x - vj.x, vi.y - vj.y, 0.0);
    vec3 A = v3(0.5 * (ai.x - aj.x), 0.5 * (ai.y - aj.y), 0.0);
    double c[5];
    distance_quartic(C, B, A, D2, c);
    double tol = 2.0 * D * SIM_TOUCH;
    if (!isfinite(T)) {
        /* one ball without an end (no friction): bound the window by when the gap could close */
        T = bi->t_end < bj->t_end ? bi->t_end - t : bj->t_end - t;
        if (!isfinite(T)) {
            double s = v3_len(B);
            T = s > 0.0 ? (dist + D) / s * 2.0 + 1.0 : 0.0;
        }
    }
    if (c[0] > tol && (bernstein_positive(c, T) || bernstein_positive_split(c, T))) return SIM_INF;
    ((sim_world *)w)->stats.predictions++;
    double tau = sim_first_contact(c, 4, T, tol, 2.0 * D * SIM_V_APPROACH);
    return isfinite(tau) ? t + tau : SIM_INF;
}

/* ---- the pair bound test over a row, in lanes ---- */

void sim_lanes_set(sim_world *w, int i)
{
    sim_lanes *L = &w->lanes;
    const sim_body *b = &w->body[i];
    int mv = moving(b);
    L->rx[i] = b->r.x;
    L->ry[i] = b->r.y;
    L->vx[i] = mv ? b->v.x : 0.0;
    L->vy[i] = mv ? b->v.y : 0.0;
    L->ax[i] = mv ? b->a.x : 0.0;
    L->ay[i] = mv ? b->a.y : 0.0;
    L->t0[i] = b->t0;
    L->len[i] = b->t_end - b->t0; /* as sim_seg_tau */
    L->la[i] = mv ? v3_len(b->a) : 0.0;
    L->reach[i] = b->reach;
    L->radius[i] = w->param[i].radius;
    L->own_t[i] = w->own[i].t;
    L->mov[i] = mv ? 1.0 : 0.0;
    L->out[i] = b->state == BS_STATE_POCKETED ? 1.0 : 0.0;
}

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define SIM_HAVE_AVX2 1
#endif

typedef double v4d __attribute__((vector_size(32)));
typedef double v4du __attribute__((vector_size(32), aligned(8)));
typedef long long v4i __attribute__((vector_size(32)));
typedef double v2d __attribute__((vector_size(16)));
typedef double v2du __attribute__((vector_size(16), aligned(8)));
typedef long long v2i __attribute__((vector_size(16)));

/* The lanes of sim_predict_pair_side's bound test, operation for operation (a ball at rest of
 * the row has velocity and acceleration zero, so its position r + 0 τ + 0 h is r as
 * sim_body_pos's): written once and compiled twice, W lanes of type VD at a time: 2 for the
 * generic target (SSE2 on x86-64), 4 for AVX2; SQRTV (correctly rounded square roots) and MASKV
 * (the lanes' signs as bits) per target. */
#define LD(p) (*(const VDU *)(p))
#define SEL(m, a, b) ((VD)(((m) & (VI)(a)) | (~(m) & (VI)(b))))
#define KEEP_BODY                                                                                              \
    {                                                                                                          \
        const int i = x->i;                                                                                    \
        const double Ri = w->param[i].radius, ot = w->own[i].t;                                                \
        const VD tv = BR(t), rix = BR(x->r.x), riy = BR(x->r.y), ri = BR(Ri), oti = BR(ot);                   \
        const VD reach_i = BR(w->body[i].reach), lvi = BR(x->len_v), lai = BR(x->len_a);                      \
        const VD zero = BR(0.0), half = BR(0.5), two = BR(2.0), touch = BR(SIM_TOUCH), slack = BR(1e-9);     \
        const long long mi = x->moving ? -1 : 0;                                                               \
        const VI movi = BR(mi);                                                                                \
        uint64_t keep = 0;                                                                                     \
        for (int k = 0; k < NK; k += W     ) {                                                                   \
            VD own = LK(L->own_t);                                                                         \
            VD T = SEL(oti < own, oti, own) - tv; /* t_max - t */                                              \
            VD tau = tv - LK(L->t0), len = LK(L->len);                                                 \
            tau = SEL(tau > len, len, tau);                                                                    \
            tau = SEL(tau > zero, tau, zero);                                                                  \
            VD h = half * tau * tau;                                                                           \
            VD vx = LK(L->vx), vy = LK(L->vy), ax = LK(L->ax), ay = LK(L->ay);                 \
            VD rx = LK(L->rx) + vx * tau + ax * h, ry = LK(L->ry) + vy * tau + ay * h;                 \
            VD ux = vx + ax * tau, uy = vy + ay * tau;                                                         \
            VD lv = ux * ux + uy * uy;                                                                         \
            SQRTV(&lv);                                                                                        \
            VD Rk = LK(L->radius), sp = ri + Rk, sm = ri - Rk;                                             \
            VD D = sp * sp - sm * sm;                                                                          \
            SQRTV(&D);                                                                                         \
            VD cx = rix - rx, cy = riy - ry;                                                                   \
            VD dist2 = cx * cx + cy * cy;                                                                      \
            VD sweep = two * (reach_i + LK(L->reach));                                                     \
            VD s = (lvi + lv) * T + half * (lai + LK(L->la)) * T * T;                                      \
            sweep = SEL(s < sweep, s, sweep); /* s is not below sweep where T is infinite */                  \
            VD lim = D + sweep + touch, lim2 = lim * lim;                                                      \
            *(VDU *)(row->T + k) = T;                                                                          \
            *(VDU *)(row->D + k) = D;                                                                          \
            *(VDU *)(row->dist2 + k) = dist2;                                                                  \
            *(VDU *)(row->lim2 + k) = lim2;                                                                    \
            VI ok = (LK(L->out) == zero) & (movi | (LK(L->mov) != zero)) & (T >= zero) &               \
                    ~(dist2 > lim2 + lim2 * slack);                                                            \
            keep |= (uint64_t)MASKV(ok) << k;                                                                  \
        }                                                                                                      \
        return keep;                                                                                           \
    }

#define VD v2d
#define VDU v2du
#define VI v2i
#define W 2
#define BR(x) {(x), (x)}
#ifdef SIM_HAVE_AVX2 /* x86-64: SSE2 */
static inline void sqrt2_base(v2d *v) { *v = (v2d)_mm_sqrt_pd((__m128d)*v); }
static inline unsigned mask2_base(v2i m) { return (unsigned)_mm_movemask_pd((__m128d)m); }
#else
static inline void sqrt2_base(v2d *v)
{
    (*v)[0] = sqrt((*v)[0]);
    (*v)[1] = sqrt((*v)[1]);
}
static inline unsigned mask2_base(v2i m) { return (unsigned)((m[0] & 1) | (m[1] & 2)); }
#endif
#define SQRTV sqrt2_base
#define MASKV mask2_base
#define LK(p) LD((p) + k)
#define NK L->n4
static uint64_t keep_base(const sim_world *w, const sim_lanes *L, const sim_pair_side *x, double t, sim_pair_row *row)
    KEEP_BODY
#undef LK
#undef NK
#define LK(p) ((VD){(p)[ix[k]], (p)[ix[k + 1]]})
#define NK nk
static uint64_t keepg_base(const sim_world *w, const sim_lanes *L, const sim_pair_side *x, double t, const int *ix,
                           int nk, sim_pair_row *row) KEEP_BODY
#undef LK
#undef NK
#undef SQRTV
#undef MASKV
#undef VD
#undef VDU
#undef VI
#undef W
#undef BR
#ifdef SIM_HAVE_AVX2
#define VD v4d
#define VDU v4du
#define VI v4i
#define W 4
#define BR(x) {(x), (x), (x), (x)}
__attribute__((target("avx2"))) static inline void sqrt4_avx2(v4d *v) { *v = (v4d)_mm256_sqrt_pd((__m256d)*v); }
__attribute__((target("avx2"))) static inline unsigned mask4_avx2(v4i m)
{
    return (unsigned)_mm256_movemask_pd((__m256d)m);
}
#define SQRTV sqrt4_avx2
#define MASKV mask4_avx2
#define LK(p) LD((p) + k)
#define NK L->n4
__attribute__((target("avx2"))) static uint64_t keep_avx2(const sim_world *w, const sim_lanes *L, const sim_pair_side *x,
                                                         double t, sim_pair_row *row) KEEP_BODY
#undef LK
#undef NK
#define LK(p) ((VD){(p)[ix[k]], (p)[ix[k + 1]], (p)[ix[k + 2]], (p)[ix[k + 3]]})
#define NK nk
__attribute__((target("avx2"))) static uint64_t keepg_avx2(const sim_world *w, const sim_lanes *L,
                                                          const sim_pair_side *x, double t, const int *ix, int nk,
                                                          sim_pair_row *row) KEEP_BODY
#undef LK
#undef NK
#undef SQRTV
#undef MASKV
#undef VD
#undef VDU
#undef VI
#undef W
#undef BR
#endif

int sim_lanes_avx2(void)
{
#ifdef SIM_HAVE_AVX2
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") ? 1 : 0;
#else
    return 0;
#endif
}

uint64_t sim_pair_keep(const sim_world *w, const sim_pair_side *x, double t, int avx2, sim_pair_row *row)
{
#ifdef SIM_HAVE_AVX2
    if (avx2) return keep_avx2(w, &w->lanes, x, t, row);
#endif
    (void)avx2;
    return keep_base(w, &w->lanes, x, t, row);
}

uint64_t sim_pair_keep_cand(const sim_world *w, const sim_pair_side *x, double t, int *cand, int nc, int avx2,
                            sim_pair_row *row)
{
    /* the lanes read the candidates' rows where they are; the padding up to 4 reads a row that is out */
    int nk = (nc + 3) & ~3;
    for (int c = nc; c < nk; c++) cand[c] = w->lanes.pad;
#ifdef SIM_HAVE_AVX2
    if (avx2) return keepg_avx2(w, &w->lanes, x, t, cand, nk, row);
#endif
    (void)avx2;
    return keepg_base(w, &w->lanes, x, t, cand, nk, row);
}

int sim_pair_contact_now(const sim_world *w, int i, vec3 ri, vec3 vi, int j, double t)
{
    const sim_body *bi = &w->body[i], *bj = &w->body[j];
    if (bj->state == BS_STATE_POCKETED || (!moving(bi) && !moving(bj))) return 0;
    /* the same operations as sim_predict_pair and sim_first_contact's τ = 0 branch */
    vec3 rj = sim_body_pos(bj, t);
    double Ri = w->param[i].radius, Rj = w->param[j].radius;
    double D2 = (Ri + Rj) * (Ri + Rj) - (Ri - Rj) * (Ri - Rj);
    vec3 C = v3(ri.x - rj.x, ri.y - rj.y, 0.0);
    double c0 = (C.x * C.x + C.y * C.y) - D2;
    if (c0 > 2.0 * (Ri + Rj) * SIM_TOUCH) return 0; /* D <= Ri + Rj: a superset, decided below */
    double D = sqrt(D2);
    if (!(c0 <= 2.0 * D * SIM_TOUCH)) return 0;
    vec3 vj = sim_body_vel(bj, t);
    vec3 B = v3(vi.x - vj.x, vi.y - vj.y, 0.0);
    double c1 = 2.0 * (B.x * C.x + B.y * C.y);
    return c1 < -(2.0 * D * SIM_V_APPROACH);
}

/* ---- the own predictions' first tests over the whole table, in lanes ---- */

void sim_table_lanes_set(sim_world *w)
{
    sim_table_lanes *L = &w->tlanes;
    const table_geometry *g = &w->table;
    memset(L, 0, sizeof *L);
    for (int s = 0; s < g->nsegments; s++) {
        L->sax[s] = g->segments[s].a.x;
        L->say[s] = g->segments[s].a.y;
        L->snx[s] = g->segments[s].n.x;
        L->sny[s] = g->segments[s].n.y;
    }
    for (int k = 0; k < g->nvertices; k++) {
        L->px[k] = g->vertices[k].p.x;
        L->py[k] = g->vertices[k].p.y;
    }
    for (int k = 0; k < g->npockets; k++) {
        L->cx[k] = g->pockets[k].centre.x;
        L->cy[k] = g->pockets[k].centre.y;
        L->rad[k] = g->pockets[k].radius;
    }
    L->avx2 = sim_lanes_avx2();
}

/* A moving ball's first, state-free tests against every segment, jaw point and pocket
 * (sim_predict_own's, operation for operation): a bit per object that passes them, and each
 * segment's distance polynomial d0 + d1 τ + d2 τ². */
typedef struct {
    double d0[SIM_TSEG], d1[SIM_TSEG], d2[SIM_TSEG];
    uint32_t seg, vert, pock;
} own_lanes;

#define OWN_BODY                                                                                               \
    {                                                                                                          \
        const sim_table_lanes *L = &w->tlanes;                                                                 \
        const VD rx = BR(r.x), ry = BR(r.y), vx = BR(v.x), vy = BR(v.y), ax = BR(a.x), ay = BR(a.y);           \
        const VD reff = BR(r_eff), sw = BR(sweep), touch = BR(SIM_TOUCH), zero = BR(0.0), half = BR(0.5);      \
        uint32_t m = 0;                                                                                        \
        for (int k = 0; k < SIM_TSEG; k += W) {                                                                \
            VD nx = LD(L->snx + k), ny = LD(L->sny + k);                                                       \
            VD d0 = nx * (rx - LD(L->sax + k)) + ny * (ry - LD(L->say + k)) - reff;                            \
            VD d1 = nx * vx + ny * vy;                                                                         \
            VD d2 = half * (nx * ax + ny * ay);                                                                \
            *(VDU *)(o->d0 + k) = d0;                                                                          \
            *(VDU *)(o->d1 + k) = d1;                                                                          \
            *(VDU *)(o->d2 + k) = d2;                                                                          \
            VI out = (d0 - touch > sw) | ((d1 >= zero) & (d2 >= zero));                                        \
            m |= MASKV(~out) << k;                                                                             \
        }                                                                                                      \
        o->seg = m;                                                                                            \
        m = 0;                                                                                                 \
        for (int k = 0; k < SIM_TVERT; k += W) {                                                               \
            VD cx = rx - LD(L->px + k), cy = ry - LD(L->py + k);                                               \
            VD h = cx * cx + cy * cy;                                                                          \
            SQRTV(&h);                                                                                         \
            m |= MASKV(~(h - reff - touch > sw)) << k;                                                         \
        }                                                                                                      \
        o->vert = m;                                                                                           \
        m = 0;                                                                                                 \
        for (int k = 0; k < SIM_TPOCK; k += W) {                                                               \
            VD cx = rx - LD(L->cx + k), cy = ry - LD(L->cy + k);                                               \
            VD h = cx * cx + cy * cy;                                                                          \
            SQRTV(&h);                                                                                         \
            m |= MASKV(~(h - LD(L->rad + k) > sw)) << k;                                                       \
        }                                                                                                      \
        o->pock = m;                                                                                           \
    }

#define VD v2d
#define VDU v2du
#define VI v2i
#define W 2
#define BR(x) {(x), (x)}
#define SQRTV sqrt2_base
#define MASKV mask2_base
static void own_base(const sim_world *w, vec3 r, vec3 v, vec3 a, double r_eff, double sweep, own_lanes *o) OWN_BODY
#undef SQRTV
#undef MASKV
#undef VD
#undef VDU
#undef VI
#undef W
#undef BR
#ifdef SIM_HAVE_AVX2
#define VD v4d
#define VDU v4du
#define VI v4i
#define W 4
#define BR(x) {(x), (x), (x), (x)}
#define SQRTV sqrt4_avx2
#define MASKV mask4_avx2
__attribute__((target("avx2"))) static void own_avx2(const sim_world *w, vec3 r, vec3 v, vec3 a, double r_eff,
                                                     double sweep, own_lanes *o) OWN_BODY
#undef SQRTV
#undef MASKV
#undef VD
#undef VDU
#undef VI
#undef W
#undef BR
#endif

static void own_tests(const sim_world *w, vec3 r, vec3 v, vec3 a, double r_eff, double sweep, own_lanes *o)
{
    const table_geometry *g = &w->table;
#ifdef SIM_HAVE_AVX2
    if (w->tlanes.avx2) own_avx2(w, r, v, a, r_eff, sweep, o);
    else
#endif
        own_base(w, r, v, a, r_eff, sweep, o);
    o->seg &= (1u << g->nsegments) - 1u;
    o->vert &= (1u << g->nvertices) - 1u;
    o->pock &= (1u << g->npockets) - 1u;
}

sim_next sim_predict_own(const sim_world *w, int i, double t)
{
    const sim_body *b = &w->body[i];
    sim_next best = {SIM_INF, BS_EVENT_ROLL, i, -1};
    if (b->state == BS_STATE_POCKETED || b->state == BS_STATE_STATIONARY) return best;
    best.t = b->t_end;
    if (!moving(b) || w->table.kind == SCENE_TABLE_CLOTH) return best;
    const sim_param *pa = &w->param[i];
    double T = b->t_end - t;
    vec3 r = sim_body_pos(b, t), v = sim_body_vel(b, t), a = b->a;
    double sv = v3_len(v), sa = v3_len(a);
    double sweep = isfinite(T) ? sv * T + 0.5 * sa * T * T : SIM_INF;
    if (!isfinite(T)) T = 1e9; /* frictionless: a far horizon; the table is finite */
    const table_geometry *g = &w->table;
    /* the state-free first tests over the whole table at once (own_tests): a segment too far to
     * reach, or never closer (sim_first_contact finds no approach); a point or pocket too far */
    own_lanes ol;
    own_tests(w, r, v, a, pa->r_eff, sweep, &ol);
    double sweep_b = sweep;
    for (uint32_t ms = ol.seg; ms; ms &= ms - 1) {
        int s = __builtin_ctz(ms);
        const table_segment *sg = &g->segments[s];
        double d0 = ol.d0[s], d1 = ol.d1[s], d2 = ol.d2[s];
        if (d0 - 2.0 * SIM_TOUCH > sweep_b) continue; /* too far to reach it before the best so far (see below) */
        double tau;
        if (d0 < -SIM_TOUCH) {
            /* behind the segment's line (beyond rounding: the other side of a jaw, whose line runs
             * on across the table): only a later approach from its front is a contact, which a
             * curved path (d2 < 0) makes after turning at τm = −d1 / (2 d2) in front of the line */
            tau = SIM_INF;
            double tm = d2 < 0.0 ? -d1 / (2.0 * d2) : -1.0;
            if (tm > 0.0 && tm < T) {
                double e[3] = {d0 + d1 * tm + d2 * tm * tm, 0.0, d2};
                if (e[0] > 0.0) {
                    double s2 = sim_first_contact(e, 2, T - tm, SIM_TOUCH, SIM_V_APPROACH);
                    if (isfinite(s2)) tau = tm + s2;
                }
            }
        } else {
            double c[3] = {d0, d1, d2};
            /* exact exclusions (see window_before): no contact before the best so far, or none
             * inside the segment in that window */
            double W = window_before(t, best.t, T);
            if (positive_on(c, 2, W, SIM_TOUCH) || along_outside(sg, r, v, a, W)) continue;
            tau = sim_first_contact(c, 2, T, SIM_TOUCH, SIM_V_APPROACH);
        }
        if (!isfinite(tau) || t + tau > best.t) continue;
        vec3 rc = sim_body_pos(b, t + tau);
        double along = sg->t.x * (rc.x - sg->a.x) + sg->t.y * (rc.y - sg->a.y);
        if (along < 0.0 || along > sg->len) continue;
        sim_next e = {t + tau, BS_EVENT_CUSHION, i, s};
        if (sim_next_less(&e, &best)) {
            best = e;
            double Tc = best.t - t;
            sweep_b = Tc < T ? sv * Tc + 0.5 * sa * Tc * Tc : sweep;
        }
    }
    vec3 B = v, A = v3_scale(a, 0.5);
    /* A point or pocket the ball cannot reach (by a nanometre) before the best event so far would
     * be later than it if found: an exact exclusion (the contact polynomial then evaluates
     * positive over that window by far more than its rounding, so no root could fall inside). */
    double Tb = best.t - t, reach_b = Tb < T ? sv * Tb + 0.5 * sa * Tb * Tb : sweep;
    for (uint32_t mv = ol.vert; mv; mv &= mv - 1) {
        int k = __builtin_ctz(mv);
        vec3 C = v3(r.x - g->vertices[k].p.x, r.y - g->vertices[k].p.y, 0.0);
        if (sim_hypot(C.x, C.y) - pa->r_eff - SIM_TOUCH > reach_b) continue;
        double c[5];
        distance_quartic(C, B, A, pa->r_eff * pa->r_eff, c);
        double tol = 2.0 * pa->r_eff * SIM_TOUCH;
        if (c[0] > tol && bernstein_positive(c, T)) continue;
        if (positive_on(c, 4, window_before(t, best.t, T), tol)) continue; /* none before the best */
        double tau = sim_first_contact(c, 4, T, tol, 2.0 * pa->r_eff * SIM_V_APPROACH);
        if (!isfinite(tau)) continue;
        sim_next e = {t + tau, BS_EVENT_POINT, i, k};
        if (sim_next_less(&e, &best)) {
            best = e;
            Tb = best.t - t;
            reach_b = Tb < T ? sv * Tb + 0.5 * sa * Tb * Tb : sweep;
        }
    }
    for (uint32_t mp = ol.pock; mp; mp &= mp - 1) {
        int k = __builtin_ctz(mp);
        const table_pocket *p = &g->pockets[k];
        vec3 C = v3(r.x - p->centre.x, r.y - p->centre.y, 0.0);
        if (sim_hypot(C.x, C.y) - p->radius - SIM_TOUCH > reach_b) continue;
        double c[5];
        distance_quartic(C, B, A, p->radius * p->radius, c);
        if (c[0] > 0.0 && bernstein_positive(c, T)) continue;
        if (positive_on(c, 4, window_before(t, best.t, T), 0.0)) continue; /* none before the best */
        double tau = sim_first_contact(c, 4, T, 0.0, 0.0);
        if (!isfinite(tau)) continue;
        sim_next e = {t + tau, BS_EVENT_POCKET, i, k};
        if (sim_next_less(&e, &best)) best = e;
    }
    return best;
}
