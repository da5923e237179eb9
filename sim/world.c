/* world.c — the world and the event loop.
 *
 * The loop (classic event-driven molecular dynamics, Alder & Wainwright 1959; for pool Leckie &
 * Greenspan 2005): take the earliest event, advance only the balls it involves to its time,
 * resolve it, re-predict only what those balls can do next, repeat. Each ball caches its own next
 * event and its pairs' next contacts (invariants in internal.h), so an event costs the predictions
 * of its balls against their neighbours (every ball, or with cell lists those of the cells
 * around), most of them rejected by a bound before any root search, and balls at rest cost
 * nothing until something comes their way.
 *
 * Determinism and ties: events are ordered by (time, type, lower ball index, higher index).
 * Ball–ball contacts at the same instant are gathered into a connected group and solved jointly
 * (process_balls below, resolve.c), so a symmetric set-up keeps its symmetry; contacts that start
 * to approach because of it make the next round at the same instant (a Newton's cradle passes the
 * speed along ball by ball). Other events at the very same time (a ball touching two cushions) are
 * processed one by one in the fixed order, each re-predicting the next, and a contact at τ = 0 is
 * an event only while the pair approaches (roots.c). The cap on the
 * number of events (def.max_events) turns a collapse into a reported SIM_EVENT_CAP, never a hang.
 *
 * Invariants checked (def.check_invariants) after every event, for the balls involved: finite
 * state, no overlap deeper than 1 µm with any ball, the centre on the slate unless pocketed (inside
 * the nose rectangle or on a pocket's shelf, and not inside a drop disc), a capture only with the
 * centre beyond the pocket's mouth line, kinetic energy not increased by a collision.
 */
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

void sim_default_physics(scene_physics *p) { scene_physics_defaults(p); }

sim_world_def sim_default_world_def(void)
{
    sim_world_def d;
    memset(&d, 0, sizeof d);
    table_defaults(&d.table);
    sim_default_physics(&d.physics);
    d.keyframe_tolerance = SCENE_DEFAULT_KEY_TOL;
    d.record_keys = 1;
    d.record_events = 1;
    return d;
}

static int fin(double x) { return isfinite(x); }
static int fin3(vec3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }

/* Where a ball's centre sits from the nose line at contact, from the nose height (Han 2005). */
static void cushion_contact(const scene_table *t, double R, double *sin_th, double *cos_th, double *r_eff)
{
    if (t->kind == SCENE_TABLE_CLOTH) {
        *sin_th = 0.0;
        *cos_th = 1.0;
        *r_eff = R;
        return;
    }
    double s = (t->cushion_height - R) / R;
    *sin_th = s;
    *cos_th = sqrt(1.0 - s * s);
    *r_eff = R * *cos_th;
}

/* 1 if a ball centre at p (r_eff from a cushion at contact) lies on a pocket's shelf: in its throat,
 * clear of both jaws and both points (the drop disc is tested separately). */
static int on_shelf(const table_geometry *g, vec3 p, double re)
{
    int k = table_throat_at(g, p, 0.0);
    if (k < 0) return 0;
    const table_pocket *pk = &g->pockets[k];
    const table_segment *jaw[2] = {&g->segments[pk->jaw_a], &g->segments[pk->jaw_b]};
    for (int m = 0; m < 2; m++) {
        const table_segment *sg = jaw[m];
        if (sg->n.x * (p.x - sg->a.x) + sg->n.y * (p.y - sg->a.y) < re - 1e-9) return 0;
        if (sim_hypot(p.x - sg->a.x, p.y - sg->a.y) < re - 1e-9) return 0;
    }
    return 1;
}

/* lo <= x <= hi (false for NaN) */
static int within(double x, double lo, double hi) { return x >= lo && x <= hi; }

static int by_x(const void *a, const void *b)
{
    double x = ((const sim_ball_def *)a)->p.x, y = ((const sim_ball_def *)b)->p.x;
    return (x > y) - (x < y);
}

/* 1 if two balls of def overlap by the test of sim_check_def, or memory is short (then the full
 * test decides): a sweep along x over a sorted copy, O(n log n) for a spread-out world. */
static int any_overlap(const sim_world_def *def)
{
    int n = def->nballs;
    sim_ball_def *s = malloc((size_t)n * sizeof *s);
    if (!s) return 1;
    memcpy(s, def->balls, (size_t)n * sizeof *s);
    qsort(s, (size_t)n, sizeof *s, by_x);
    double rmax = 0.0;
    for (int i = 0; i < n; i++) rmax = fmax(rmax, s[i].radius);
    int found = 0;
    for (int i = 0; i < n && !found; i++)
        for (int j = i + 1; j < n && s[j].p.x - s[i].p.x < s[i].radius + rmax && !found; j++) {
            const sim_ball_def *a = &s[i], *b = &s[j];
            double dx = a->p.x - b->p.x, dy = a->p.y - b->p.y, dz = a->radius - b->radius;
            if (fabs(dy) >= a->radius + b->radius) continue;
            double d = sqrt(dx * dx + dy * dy + dz * dz);
            found = d < a->radius + b->radius - 1e-9;
        }
    free(s);
    return found;
}

int sim_check_def(const sim_world_def *def, char *err, size_t errlen)
{
    const scene_physics *p = &def->physics;
    if (!within(p->g, SCENE_MIN_G, SCENE_MAX_G) || !within(p->mass, SCENE_MIN_MASS, SCENE_MAX_MASS)) {
        snprintf(err, errlen, "physics: g must lie in [%g, %g] m/s^2 and mass in [%g, %g] kg", SCENE_MIN_G,
                 SCENE_MAX_G, SCENE_MIN_MASS, SCENE_MAX_MASS);
        return SIM_BAD_INPUT;
    }
    if (!within(p->mu_slide, 0.0, SCENE_MAX_MU) || !within(p->mu_roll, 0.0, SCENE_MAX_MU) ||
        !within(p->spin_decel, 0.0, SCENE_MAX_SPIN_DECEL) || !within(p->mu_ball, 0.0, SCENE_MAX_MU) ||
        !within(p->mu_cushion, 0.0, SCENE_MAX_MU)) {
        snprintf(err, errlen, "physics: friction coefficients must lie in [0, %g] and spin_decel in [0, %g] rad/s^2",
                 SCENE_MAX_MU, SCENE_MAX_SPIN_DECEL);
        return SIM_BAD_INPUT;
    }
    if (!(p->ball_friction == SCENE_BALL_FRICTION_SPEED || p->ball_friction == SCENE_BALL_FRICTION_CONSTANT) ||
        !within(p->mu_ball_a, 0.0, SCENE_MAX_MU) || !within(p->mu_ball_b, 0.0, SCENE_MAX_MU - p->mu_ball_a) ||
        !within(p->mu_ball_c, 0.0, SCENE_MAX_FRICTION_DECAY)) {
        snprintf(err, errlen, "physics: ball friction: a known model, a, b >= 0 with a + b <= %g, c in [0, %g] s/m",
                 SCENE_MAX_MU, SCENE_MAX_FRICTION_DECAY);
        return SIM_BAD_INPUT;
    }
    if (!(p->cushion_model == SCENE_CUSHION_HAN || p->cushion_model == SCENE_CUSHION_MATHAVAN) ||
        !within(p->e_mathavan, 0.0, 1.0) || !within(p->mu_mathavan, 0.0, SCENE_MAX_MU)) {
        snprintf(err, errlen, "physics: cushion model han or mathavan, e_mathavan in [0, 1], mu_mathavan in [0, %g]",
                 SCENE_MAX_MU);
        return SIM_BAD_INPUT;
    }
    if (!(p->e_ball >= 0.0 && p->e_ball <= 1.0) || !(p->e_cushion >= 0.0 && p->e_cushion <= 1.0) ||
        !(p->e_table >= 0.0 && p->e_table <= 1.0)) {
        snprintf(err, errlen, "physics: restitution coefficients must lie in [0, 1]");
        return SIM_BAD_INPUT;
    }
    if (!within(def->keyframe_tolerance, SCENE_MIN_KEY_TOL, SCENE_MAX_KEY_TOL)) {
        snprintf(err, errlen, "keyframe tolerance must lie in [%g, %g] m", SCENE_MIN_KEY_TOL, SCENE_MAX_KEY_TOL);
        return SIM_BAD_INPUT;
    }
    if (!within(def->t0, -SCENE_MAX_TIME, SCENE_MAX_TIME) || def->nballs < 0 || (def->nballs > 0 && !def->balls) ||
        def->max_events < 0 || def->max_events > SIM_MAX_EVENTS || def->max_steps < 0) {
        snprintf(err, errlen, "bad world definition (t0 within %g s, nballs, balls, max_events <= %ld or max_steps)",
                 SCENE_MAX_TIME, SIM_MAX_EVENTS);
        return SIM_BAD_INPUT;
    }
    const scene_table *tb = &def->table;
    if (!within(tb->length, SCENE_MIN_TABLE, SCENE_MAX_TABLE) || !within(tb->width, SCENE_MIN_TABLE, SCENE_MAX_TABLE)) {
        snprintf(err, errlen, "table: length and width must lie in [%g, %g] m", SCENE_MIN_TABLE, SCENE_MAX_TABLE);
        return SIM_BAD_INPUT;
    }
    if (tb->kind == SCENE_TABLE_POOL &&
        (!within(tb->corner_mouth, 0.0, SCENE_MAX_TABLE_PART) || !within(tb->side_mouth, 0.0, SCENE_MAX_TABLE_PART) ||
         !within(tb->cushion_height, 0.0, SCENE_MAX_TABLE_PART) || !within(tb->cushion_width, 0.0, SCENE_MAX_TABLE_PART) ||
         !within(tb->pocket_depth, 0.0, SCENE_MAX_TABLE_PART))) {
        snprintf(err, errlen, "table: pocket mouths, cushion sizes and pocket_depth must lie in [0, %g] m",
                 SCENE_MAX_TABLE_PART);
        return SIM_BAD_INPUT;
    }
    table_geometry g;
    if (table_build(&def->table, &g, err, errlen) != 0) return SIM_BAD_INPUT;
    for (int i = 0; i < def->nballs; i++) {
        const sim_ball_def *b = &def->balls[i];
        if (!within(b->radius, SCENE_MIN_RADIUS, SCENE_MAX_RADIUS)) {
            snprintf(err, errlen, "ball %d: radius must lie in [%g, %g] m", b->number, SCENE_MIN_RADIUS,
                     SCENE_MAX_RADIUS);
            return SIM_BAD_INPUT;
        }
        if (!fin3(b->p) || !fin3(b->v) || !fin3(b->w) || !fin(b->q.w) || !fin(b->q.x) || !fin(b->q.y) ||
            !fin(b->q.z)) {
            snprintf(err, errlen, "ball %d: position, velocity, spin and orientation must be finite", b->number);
            return SIM_BAD_INPUT;
        }
        if (fabs(b->p.x) > SCENE_MAX_COORD || fabs(b->p.y) > SCENE_MAX_COORD || fabs(b->p.z) > SCENE_MAX_COORD) {
            snprintf(err, errlen, "ball %d: position must lie within %g m of the origin in x, y and z", b->number,
                     SCENE_MAX_COORD);
            return SIM_BAD_INPUT;
        }
        /* |v| and |w| R, from the components' bounds first so that the squares cannot overflow */
        double vmax = fmax(fabs(b->v.x), fmax(fabs(b->v.y), fabs(b->v.z)));
        double wmax = fmax(fabs(b->w.x), fmax(fabs(b->w.y), fabs(b->w.z)));
        if (vmax > SCENE_MAX_SPEED || v3_len(b->v) > SCENE_MAX_SPEED) {
            snprintf(err, errlen, "ball %d: speed must be at most %g m/s", b->number, SCENE_MAX_SPEED);
            return SIM_BAD_INPUT;
        }
        if (wmax * b->radius > SCENE_MAX_SURFACE_SPEED || v3_len(b->w) * b->radius > SCENE_MAX_SURFACE_SPEED) {
            snprintf(err, errlen, "ball %d: spin times radius must be at most %g m/s", b->number,
                     SCENE_MAX_SURFACE_SPEED);
            return SIM_BAD_INPUT;
        }
        if (def->table.kind == SCENE_TABLE_POOL) {
            double h = def->table.cushion_height;
            if (!(h > 0.0 && h < 2.0 * b->radius)) {
                snprintf(err, errlen, "ball %d: the cushion nose (%.4g m) must be above the bed and below the top of the ball (%.4g m)",
                         b->number, h, 2.0 * b->radius);
                return SIM_BAD_INPUT;
            }
            double s, c, re;
            cushion_contact(&def->table, b->radius, &s, &c, &re);
            int on_bed = fabs(b->p.x) <= g.half_length - re + 1e-9 && fabs(b->p.y) <= g.half_width - re + 1e-9;
            if (!on_bed && !on_shelf(&g, b->p, re)) {
                snprintf(err, errlen, "ball %d at (%.6g, %.6g) is off the table or inside a cushion (the bed is %.6g x %.6g m, and the pockets' shelves)",
                         b->number, b->p.x, b->p.y, 2.0 * g.half_length, 2.0 * g.half_width);
                return SIM_BAD_INPUT;
            }
            int k = table_pocket_at(&g, b->p);
            if (k >= 0) {
                snprintf(err, errlen, "ball %d at (%.6g, %.6g) is inside pocket %d", b->number, b->p.x, b->p.y, k);
                return SIM_BAD_INPUT;
            }
        }
    }
    if (def->nballs >= SIM_GRID_MIN_BALLS && !any_overlap(def)) return SIM_OK;
    for (int i = 0; i < def->nballs; i++)
        for (int j = 0; j < i; j++) {
            const sim_ball_def *a = &def->balls[i], *b = &def->balls[j];
            double dx = a->p.x - b->p.x, dy = a->p.y - b->p.y, dz = a->radius - b->radius;
            if (fabs(dx) >= a->radius + b->radius || fabs(dy) >= a->radius + b->radius) continue; /* d > that */
            double d = sqrt(dx * dx + dy * dy + dz * dz);
            if (d < a->radius + b->radius - 1e-9) {
                snprintf(err, errlen, "ball %d overlaps ball %d (centres %.6g m apart, radii sum %.6g m)", a->number,
                         b->number, d, a->radius + b->radius);
                return SIM_BAD_INPUT;
            }
        }
    return SIM_OK;
}

/* ---- the event cache ------------------------------------------------------------------------- *
 *
 * The pair cache is sparse: ball i's list (w->plist[i]) holds its finite cached contacts. A pair's
 * cached contact is a function of the two balls' current segments alone: it is predicted by the
 * ball that changed last (the larger w->seq; of balls changed together, the first in the order of
 * repredict), from its side at the time of its change (w->tpred), up to the earlier of their own
 * events. So a pair may be predicted whenever it is needed, with the same bits as if predicted at
 * the change (pair_value).
 *
 * For many balls (grid.on) a change predicts only the pairs of the balls in the 3 x 3 cells around
 * the ball's home cell, and a ball that leaves its home cell (widened by grid.margin: a crossing,
 * processed before every event at the same time and no event itself) predicts the pairs of the
 * cells that became neighbours (Rapaport, The Art of Molecular Dynamics Simulation, 2004, §14.2:
 * cell crossings in event-driven dynamics). Two balls whose home cells are not neighbours are more
 * than L - 2 margin > 2 R_max apart and cannot touch before one of them crosses, so every contact
 * is cached before its time: the events, their order and every bit of the trajectory are those of
 * predicting every pair at every change (the cells decide only what is predicted when). A
 * tournament tree over the balls (the earlier of each ball's best event and next crossing) gives the next of them in
 * O(log n) (grid.tree); without the grid the n best events are scanned. */

static double pair_value(sim_world *w, int a, int b, const sim_pair_side *xs)
{
    int x = w->seq[a] > w->seq[b] ? a : b, k = x == a ? b : a;
    sim_pair_side s;
    if (!xs || xs->i != x) {
        sim_pair_side_make(w, x, w->tpred[x], &s);
        xs = &s;
    }
    double tmax = w->own[x].t < w->own[k].t ? w->own[x].t : w->own[k].t;
    return sim_predict_pair_side(w, xs, k, w->tpred[x], tmax);
}

static sim_next pair_ev(double t, int i, int k)
{
    sim_next e = {t, BS_EVENT_BALL, i < k ? i : k, i < k ? k : i};
    return e;
}

static int plist_push(sim_world *w, int i, int k, double t)
{
    sim_plist *l = &w->plist[i];
    if (l->n == l->cap) {
        int cap = l->cap ? 2 * l->cap : 4;
        sim_pent *e = realloc(l->e, (size_t)cap * sizeof *e);
        if (!e) {
            w->failed = SIM_NO_MEMORY;
            return -1;
        }
        l->e = e;
        l->cap = cap;
    }
    l->e[l->n++] = (sim_pent){t, k};
    return 0;
}

static void plist_remove(sim_world *w, int i, int k)
{
    sim_plist *l = &w->plist[i];
    for (int m = 0; m < l->n; m++)
        if (l->e[m].k == k) {
            l->e[m] = l->e[--l->n];
            return;
        }
}

static int plist_has(const sim_world *w, int i, int k)
{
    const sim_plist *l = &w->plist[i];
    for (int m = 0; m < l->n; m++)
        if (l->e[m].k == k) return 1;
    return 0;
}

/* ---- the tournament tree (grid.on) ---- */

static const sim_next sim_none = {SIM_INF, BS_EVENT_STRIKE + 1, 1 << 30, 1 << 30};

/* ball i's leaf: the earlier of its best event and its next crossing */
static const sim_next *leaf_key(const sim_world *w, int i)
{
    if (i >= w->n) return &sim_none;
    return sim_next_less(&w->grid.xev[i], &w->best[i]) ? &w->grid.xev[i] : &w->best[i];
}

/* node's winner from its children's (the times first, the whole order on a tie) */
static inline void tree_node(const sim_world *w, int *tr, double *tt, int node)
{
    int l = 2 * node, r = l + 1;
    int right = tt[r] < tt[l] || (tt[r] == tt[l] && sim_next_less(leaf_key(w, tr[r]), leaf_key(w, tr[l])));
    tr[node] = tr[right ? r : l];
    tt[node] = tt[right ? r : l];
}

static void tree_fix(sim_world *w, int leaf)
{
    sim_grid *g = &w->grid;
    if (!g->on) return;
    int *tr = g->tree;
    double *tt = g->tt;
    tt[g->P + leaf] = leaf_key(w, leaf)->t;
    for (int node = (g->P + leaf) >> 1; node >= 1; node >>= 1) {
        int was = tr[node];
        double wast = tt[node];
        tree_node(w, tr, tt, node);
        /* a winner other than the leaf, unchanged: so are the nodes above */
        if (tr[node] == was && was != leaf && tt[node] == wast) break;
    }
}

static void tree_build(sim_world *w)
{
    sim_grid *g = &w->grid;
    for (int leaf = 0; leaf < g->P; leaf++) {
        g->tree[g->P + leaf] = leaf;
        g->tt[g->P + leaf] = leaf_key(w, leaf)->t;
    }
    for (int node = g->P - 1; node >= 1; node--) tree_node(w, g->tree, g->tt, node);
}

static void best_fix(sim_world *w, int i) { tree_fix(w, i); }

/* ---- the grid ---- */

static unsigned cell_hash(const sim_grid *g, long cx, long cy)
{
    uint64_t h = (uint64_t)cx * 0x9E3779B97F4A7C15ull ^ (uint64_t)cy * 0xC2B2AE3D27D4EB4Full;
    return (unsigned)(h >> 32) & g->mask;
}

static void grid_unlink(sim_world *w, int i)
{
    sim_grid *g = &w->grid;
    int bk = g->bucket[i];
    if (bk < 0) return;
    if (g->prev[i] >= 0) g->next[g->prev[i]] = g->next[i];
    else g->head[bk] = g->next[i];
    if (g->next[i] >= 0) g->prev[g->next[i]] = g->prev[i];
    g->bucket[i] = -1;
}

static void grid_link(sim_world *w, int i, long cx, long cy)
{
    sim_grid *g = &w->grid;
    int bk = (int)cell_hash(g, cx, cy);
    g->cx[i] = cx;
    g->cy[i] = cy;
    g->bucket[i] = bk;
    g->prev[i] = -1;
    g->next[i] = g->head[bk];
    if (g->head[bk] >= 0) g->prev[g->head[bk]] = i;
    g->head[bk] = i;
}

/* The first τ > 0 at which c0 + c1 τ + c2 τ² (> 0 at τ = 0) is zero, INFINITY if none. */
static double first_exit(double c0, double c1, double c2)
{
    if (c2 == 0.0) return c1 < 0.0 ? -c0 / c1 : SIM_INF;
    double d = c1 * c1 - 4.0 * c2 * c0;
    if (d < 0.0) return SIM_INF;
    double q = -0.5 * (c1 + (c1 < 0.0 ? -sqrt(d) : sqrt(d)));
    double r1 = q / c2, r2 = q != 0.0 ? c0 / q : SIM_INF;
    double best = SIM_INF;
    if (r1 > 0.0 && r1 < best) best = r1;
    if (r2 > 0.0 && r2 < best) best = r2;
    return best;
}

/* Ball i's home cell from its centre at t, and its next crossing after t. */
static void grid_home(sim_world *w, int i, double t)
{
    sim_grid *g = &w->grid;
    const sim_body *b = &w->body[i];
    grid_unlink(w, i);
    g->xev[i] = (sim_next){SIM_INF, SIM_XING, i, -1};
    if (b->state == BS_STATE_POCKETED) return;
    vec3 p = sim_body_pos(b, t);
    long cx = (long)floor(p.x / g->L), cy = (long)floor(p.y / g->L);
    grid_link(w, i, cx, cy);
    if (b->state != BS_STATE_SLIDING && b->state != BS_STATE_ROLLING) return;
    vec3 v = sim_body_vel(b, t);
    double ax = 0.5 * b->a.x, ay = 0.5 * b->a.y;
    double lo_x = (double)cx * g->L - g->margin, hi_x = (double)(cx + 1) * g->L + g->margin;
    double lo_y = (double)cy * g->L - g->margin, hi_y = (double)(cy + 1) * g->L + g->margin;
    double tau = first_exit(hi_x - p.x, -v.x, -ax);
    double s = first_exit(p.x - lo_x, v.x, ax);
    if (s < tau) tau = s;
    s = first_exit(hi_y - p.y, -v.y, -ay);
    if (s < tau) tau = s;
    s = first_exit(p.y - lo_y, v.y, ay);
    if (s < tau) tau = s;
    double tc = t + tau;
    if (tc < b->t_end) g->xev[i].t = tc; /* after its segment the ball stands still */
}

/* The balls of the cells around (cx, cy) into w->cand (each once, not i), leaving out the cells
 * around (ox, oy) when skip_old; returns their number. */
static inline __attribute__((always_inline)) int grid_candidates(sim_world *w, int i, long cx, long cy, int skip_old,
                                                                  long ox, long oy)
{
    sim_grid *g = &w->grid;
    int nc = 0, gen = ++w->mark_gen;
    w->mark[i] = gen;
    for (long dy = -1; dy <= 1; dy++)
        for (long dx = -1; dx <= 1; dx++) {
            long x = cx + dx, y = cy + dy;
            if (skip_old && labs(x - ox) <= 1 && labs(y - oy) <= 1) continue;
            for (int k = g->head[cell_hash(g, x, y)]; k >= 0; k = g->next[k])
                if (w->mark[k] != gen) {
                    w->mark[k] = gen;
                    w->cand[nc++] = k;
                }
        }
    return nc;
}

/* ---- the bests ---- */

static void rescan(sim_world *w, int i)
{
    sim_next best = w->own[i];
    const sim_plist *l = &w->plist[i];
    for (int m = 0; m < l->n; m++) {
        if (!(l->e[m].t <= best.t)) continue;
        sim_next e = pair_ev(l->e[m].t, i, l->e[m].k);
        if (sim_next_less(&e, &best)) best = e;
    }
    w->best[i] = best;
    best_fix(w, i);
}

static void set_dirty(sim_world *w, int k)
{
    if (!w->dirty[k]) {
        w->dirty[k] = 1;
        w->dlist[w->ndirty++] = k;
    }
}

/* A new finite contact t of pair (x, k) into both lists and k's best (unless k is dirty). */
static void pair_add(sim_world *w, int x, int k, double t)
{
    if (plist_push(w, x, k, t) || plist_push(w, k, x, t)) return;
    sim_next *bk = &w->best[k];
    if (!w->dirty[k] && t <= bk->t) {
        sim_next e = pair_ev(t, x, k);
        if (sim_next_less(&e, bk)) {
            *bk = e;
            best_fix(w, k);
        }
    }
}

/* Re-predict everything of the balls inv[0..ninv) after they changed at time t. */
static void repredict(sim_world *w, const int *inv, int ninv, double t)
{
    int n = w->n;
    for (int m = 0; m < ninv; m++) w->own[inv[m]] = sim_predict_own(w, inv[m], t);
    for (int m = ninv - 1; m >= 0; m--) {
        w->seq[inv[m]] = ++w->seq_next;
        w->tpred[inv[m]] = t;
    }
    /* every cached contact of a changed ball is stale */
    for (int m = 0; m < ninv; m++) {
        int x = inv[m];
        set_dirty(w, x);
        sim_plist *l = &w->plist[x];
        for (int q = 0; q < l->n; q++) {
            int k = l->e[q].k;
            plist_remove(w, k, x);
            sim_next *bk = &w->best[k];
            if (bk->type == BS_EVENT_BALL && (bk->a == x || bk->b == x)) set_dirty(w, k);
        }
        l->n = 0;
        if (w->grid.on) grid_home(w, x, t);
    }
    if (w->lanes.on)
        for (int m = 0; m < ninv; m++) sim_lanes_set(w, inv[m]);
    for (int m = 0; m < ninv; m++) {
        int x = inv[m];
        sim_pair_side xs;
        sim_pair_side_make(w, x, t, &xs);
        if (w->lanes.on && !w->grid.on) {
            /* the bound test over the row in lanes; the pairs it keeps, in index order as below */
            sim_pair_row row;
            uint64_t keep = xs.pocketed ? 0 : sim_pair_keep(w, &xs, t, w->lanes.avx2, &row);
            keep &= ~(1ull << x);
            for (int q = 0; q < m; q++) keep &= ~(1ull << inv[q]);
            for (; keep; keep &= keep - 1) {
                int k = __builtin_ctzll(keep);
                double tp = sim_predict_pair_kept(w, &xs, k, t, &row);
                if (tp < SIM_INF) pair_add(w, x, k, tp);
            }
            continue;
        }
        int nc;
        const int *cand;
        if (w->grid.on) {
            if (w->grid.bucket[x] < 0) continue; /* pocketed: no contacts */
            nc = grid_candidates(w, x, w->grid.cx[x], w->grid.cy[x], 0, 0, 0);
            cand = w->cand;
            if (w->lanes.on && nc <= SIM_LANES_MAX) {
                /* the bound test over the candidates in lanes; the pairs it keeps, in their order */
                sim_pair_row row;
                uint64_t keep = sim_pair_keep_cand(w, &xs, t, w->cand, nc, w->lanes.avx2, &row);
                for (; keep; keep &= keep - 1) {
                    int c = __builtin_ctzll(keep), k = cand[c];
                    int done = 0;
                    for (int q = 0; q < m; q++)
                        if (inv[q] == k) done = 1;
                    if (done) continue;
                    double tp = sim_predict_pair_kept_at(w, &xs, k, c, t, &row);
                    if (tp < SIM_INF) pair_add(w, x, k, tp);
                }
                continue;
            }
        } else {
            nc = n;
            cand = NULL;
        }
        for (int c = 0; c < nc; c++) {
            int k = cand ? cand[c] : c;
            if (k == x) continue;
            int done = 0;
            for (int q = 0; q < m; q++)
                if (inv[q] == k) done = 1;
            if (done) continue;
            double tmax = w->own[x].t < w->own[k].t ? w->own[x].t : w->own[k].t;
            double tp = sim_predict_pair_side(w, &xs, k, t, tmax);
            if (tp < SIM_INF) pair_add(w, x, k, tp);
        }
    }
    for (int d = 0; d < w->ndirty; d++) {
        int k = w->dlist[d];
        w->dirty[k] = 0;
        rescan(w, k);
    }
    w->ndirty = 0;
}

/* Ball i leaves its home cell at its crossing time: the pairs of its new neighbour cells. */
static void cross(sim_world *w, int i)
{
    sim_grid *g = &w->grid;
    double t = g->xev[i].t;
    long ox = g->cx[i], oy = g->cy[i];
    grid_home(w, i, t);
    if (g->bucket[i] < 0) {
        tree_fix(w, i);
        return;
    }
    int nc = grid_candidates(w, i, g->cx[i], g->cy[i], 1, ox, oy);
    for (int c = 0; c < nc; c++) {
        int k = w->cand[c];
        if (plist_has(w, i, k)) continue;
        double tp = pair_value(w, i, k, NULL);
        if (tp < SIM_INF) {
            pair_add(w, i, k, tp);
            sim_next *bi = &w->best[i];
            if (tp <= bi->t) {
                sim_next e = pair_ev(tp, i, k);
                if (sim_next_less(&e, bi)) *bi = e;
            }
        }
    }
    tree_fix(w, i);
}

void sim_cache_init(sim_world *w)
{
    int n = w->n;
    for (int i = 0; i < n; i++) {
        w->own[i] = sim_predict_own(w, i, w->t);
        w->plist[i].n = 0;
        w->seq[i] = w->seq_next + (n - i); /* a lower index predicts the pair */
        w->tpred[i] = w->t;
    }
    w->seq_next += n;
    if (w->lanes.on)
        for (int i = 0; i < n; i++) sim_lanes_set(w, i);
    if (w->grid.on) {
        for (int i = 0; i < n; i++) w->grid.bucket[i] = -1;
        for (unsigned k = 0; k <= w->grid.mask; k++) w->grid.head[k] = -1;
        for (int i = 0; i < n; i++) grid_home(w, i, w->t);
    }
    for (int i = 0; i < n; i++) {
        sim_pair_side xs;
        sim_pair_side_make(w, i, w->t, &xs);
        if (w->grid.on) {
            if (w->grid.bucket[i] < 0) continue;
            int nc = grid_candidates(w, i, w->grid.cx[i], w->grid.cy[i], 0, 0, 0);
            for (int c = 0; c < nc; c++) {
                int k = w->cand[c];
                if (k < i) continue;
                double tmax = w->own[i].t < w->own[k].t ? w->own[i].t : w->own[k].t;
                double tp = sim_predict_pair_side(w, &xs, k, w->t, tmax);
                if (tp < SIM_INF && (plist_push(w, i, k, tp) || plist_push(w, k, i, tp))) return;
            }
        } else {
            for (int k = i + 1; k < n; k++) {
                double tmax = w->own[i].t < w->own[k].t ? w->own[i].t : w->own[k].t;
                double tp = sim_predict_pair_side(w, &xs, k, w->t, tmax);
                if (tp < SIM_INF && (plist_push(w, i, k, tp) || plist_push(w, k, i, tp))) return;
            }
        }
    }
    for (int i = 0; i < n; i++) {
        sim_next best = w->own[i];
        const sim_plist *l = &w->plist[i];
        for (int m = 0; m < l->n; m++) {
            if (!(l->e[m].t <= best.t)) continue;
            sim_next e = pair_ev(l->e[m].t, i, l->e[m].k);
            if (sim_next_less(&e, &best)) best = e;
        }
        w->best[i] = best;
    }
    if (w->grid.on) tree_build(w);
}

/* The grid of a world of many balls: cells of about the area per ball at the start (at least
 * 5 R_max, so that L - 2 margin > 2 R_max), a hash of 2^k >= 2n buckets, the tree's leaves. */
static int grid_init(sim_world *w, const sim_world_def *def)
{
    sim_grid *g = &w->grid;
    int n = def->nballs;
    double rmax = 0.0, x0 = SIM_INF, x1 = -SIM_INF, y0 = SIM_INF, y1 = -SIM_INF;
    for (int i = 0; i < n; i++) {
        const sim_ball_def *b = &def->balls[i];
        if (b->radius > rmax) rmax = b->radius;
        x0 = fmin(x0, b->p.x);
        x1 = fmax(x1, b->p.x);
        y0 = fmin(y0, b->p.y);
        y1 = fmax(y1, b->p.y);
    }
    double area = (x1 - x0 + 2.0 * rmax) * (y1 - y0 + 2.0 * rmax);
    g->L = fmax(5.0 * rmax, SIM_GRID_CELL * sqrt(area / n));
    g->margin = 0.2 * g->L;
    unsigned nb = 1;
    while (nb < 2u * (unsigned)n) nb <<= 1;
    g->mask = nb - 1;
    g->P = 1;
    while (g->P < n) g->P <<= 1;
    size_t nn = (size_t)n;
    g->head = malloc(nb * sizeof *g->head);
    g->next = malloc(nn * sizeof *g->next);
    g->prev = malloc(nn * sizeof *g->prev);
    g->bucket = malloc(nn * sizeof *g->bucket);
    g->cx = malloc(nn * sizeof *g->cx);
    g->cy = malloc(nn * sizeof *g->cy);
    g->xev = malloc(nn * sizeof *g->xev);
    g->tree = malloc(2 * (size_t)g->P * sizeof *g->tree);
    g->tt = malloc(2 * (size_t)g->P * sizeof *g->tt);
    if (!g->head || !g->next || !g->prev || !g->bucket || !g->cx || !g->cy || !g->xev || !g->tree || !g->tt) return -1;
    for (unsigned k = 0; k < nb; k++) g->head[k] = -1;
    for (int i = 0; i < n; i++) {
        g->bucket[i] = -1;
        g->xev[i] = (sim_next){SIM_INF, SIM_XING, i, -1};
    }
    g->on = 1;
    return 0;
}

static void grid_free(sim_grid *g)
{
    free(g->head);
    free(g->next);
    free(g->prev);
    free(g->bucket);
    free(g->cx);
    free(g->cy);
    free(g->xev);
    free(g->tree);
    free(g->tt);
}

/* ---- creation ---------------------------------------------------------------------------------- */

void sim_complete_slide(const sim_world *w, int i, vec3 *v, vec3 *om)
{
    double R = w->param[i].radius;
    double ux = v->x - R * om->y, uy = v->y + R * om->x;
    v->x -= 2.0 / 7.0 * ux;
    v->y -= 2.0 / 7.0 * uy;
    om->x += 5.0 / (7.0 * R) * -uy;
    om->y += 5.0 / (7.0 * R) * ux;
}

void sim_set_body(sim_world *w, int i, double t, vec3 r, vec3 v, vec3 om)
{
    sim_body_set(w, i, &w->body[i], t, r, v, om);
}

/* The bodies' rows of the lanes (sim_lanes): 14 arrays of n rounded up to 4 and 4 more, the padding out. */
static int lanes_init(sim_world *w)
{
    sim_lanes *L = &w->lanes;
    int n4 = (w->n + 3) & ~3, stride = n4 + 4;
    L->mem = calloc(14 * (size_t)stride, sizeof *L->mem);
    if (!L->mem) return -1;
    double **col[14] = {&L->rx, &L->ry, &L->vx, &L->vy, &L->ax, &L->ay, &L->t0,
                        &L->len, &L->la, &L->reach, &L->radius, &L->own_t, &L->mov, &L->out};
    for (int c = 0; c < 14; c++) *col[c] = L->mem + (size_t)c * (size_t)stride;
    for (int k = w->n; k < stride; k++) L->out[k] = 1.0;
    L->n4 = n4;
    L->pad = n4;
    L->avx2 = sim_lanes_avx2();
    L->on = 1;
    return 0;
}

sim_world *sim_create(const sim_world_def *def, char *err, size_t errlen)
{
    if (sim_check_def(def, err, errlen) != SIM_OK) return NULL;
    sim_world *w = calloc(1, sizeof *w);
    if (!w) goto oom;
    int n = def->nballs;
    w->n = n;
    w->t = def->t0;
    w->ph = def->physics;
    table_build(&def->table, &w->table, err, errlen);
    sim_table_lanes_set(w);
    w->depth = def->table.pocket_depth;
    w->tolerance = def->keyframe_tolerance;
    w->max_events = def->max_events > 0 ? def->max_events : 100000 + 5000L * n;
    if (w->max_events > SIM_MAX_EVENTS) w->max_events = SIM_MAX_EVENTS;
    w->max_steps = def->max_steps > 0 ? def->max_steps : 100000000L;
    w->record_keys = def->record_keys;
    w->record_events = def->record_events;
    w->check = def->check_invariants;
    size_t nn = n > 0 ? (size_t)n : 1;
    w->body = calloc(nn, sizeof *w->body);
    w->param = calloc(nn, sizeof *w->param);
    w->own = calloc(nn, sizeof *w->own);
    w->best = calloc(nn, sizeof *w->best);
    w->dirty = calloc(nn, sizeof *w->dirty);
    w->slot = malloc(nn * sizeof *w->slot);
    w->plist = calloc(nn, sizeof *w->plist);
    w->seq = calloc(nn, sizeof *w->seq);
    w->tpred = calloc(nn, sizeof *w->tpred);
    w->dlist = calloc(nn, sizeof *w->dlist);
    w->mark = calloc(nn, sizeof *w->mark);
    w->cand = calloc(nn + 4, sizeof *w->cand); /* + the lanes' padding (sim_pair_keep_cand) */
    w->soon = calloc(nn, sizeof *w->soon);
    w->recent = calloc(nn, sizeof *w->recent);
    if (!w->body || !w->param || !w->own || !w->best || !w->dirty || !w->slot || !w->plist || !w->seq || !w->tpred ||
        !w->dlist || !w->mark || !w->cand || !w->soon || !w->recent)
        goto oom;
    for (size_t k = 0; k < nn; k++) w->slot[k] = -1;
    if ((def->cell_lists > 0 || (def->cell_lists == 0 && n >= SIM_GRID_MIN_BALLS)) && n > 0 && grid_init(w, def) != 0)
        goto oom;
    if (n > 0 && (w->grid.on || n <= SIM_LANES_MAX) && lanes_init(w) != 0) goto oom;
    w->ext2int = calloc(nn, sizeof *w->ext2int);
    w->int2ext = calloc(nn, sizeof *w->int2ext);
    if (!w->ext2int || !w->int2ext) goto oom;
    if (w->record_keys && sim_track_init(w) != 0) goto oom;
    if (w->record_events && !(w->snap = malloc(nn * sizeof *w->snap))) goto oom;
    /* Internal order: by ball number, then by position in def. Ties between simultaneous events
     * are broken by internal index, so the result does not depend on the order balls are listed. */
    for (int i = 0; i < n; i++) w->int2ext[i] = i;
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0; j--) {
            int a = w->int2ext[j - 1], b = w->int2ext[j];
            if (def->balls[a].number < def->balls[b].number) break;
            if (def->balls[a].number == def->balls[b].number && a < b) break;
            w->int2ext[j - 1] = b;
            w->int2ext[j] = a;
        }
    for (int i = 0; i < n; i++) w->ext2int[w->int2ext[i]] = i;
    for (int i = 0; i < n; i++) {
        const sim_ball_def *b = &def->balls[w->int2ext[i]];
        sim_param *pa = &w->param[i];
        pa->radius = b->radius;
        pa->number = b->number;
        cushion_contact(&def->table, b->radius, &pa->sin_th, &pa->cos_th, &pa->r_eff);
        sim_set_body(w, i, w->t, b->p, b->v, b->w);
        if (w->record_keys) {
            quat q = b->q;
            if (q.w == 0.0 && q.x == 0.0 && q.y == 0.0 && q.z == 0.0) q = q_identity();
            w->track[i].q = q_normalize(q);
            w->track[i].t_last = -SIM_INF;
            sim_track_key(w, i, w->t, w->body[i].r);
        }
    }
    if (w->failed) goto oom; /* the first keys could not be recorded */
    sim_cache_init(w);
    if (w->failed) goto oom;
    return w;
oom:
    snprintf(err, errlen, "out of memory for a world of %d balls", def->nballs);
    sim_destroy(w);
    return NULL;
}

void sim_destroy(sim_world *w)
{
    if (!w) return;
    sim_track_free(w);
    free(w->body);
    free(w->param);
    free(w->own);
    free(w->best);
    free(w->dirty);
    free(w->slot);
    if (w->plist)
        for (int i = 0; i < w->n; i++) free(w->plist[i].e);
    free(w->plist);
    free(w->seq);
    free(w->tpred);
    free(w->dlist);
    free(w->mark);
    free(w->cand);
    free(w->soon);
    grid_free(&w->grid);
    free(w->lanes.mem);
    if (w->recent)
        for (int i = 0; i < w->n; i++) free(w->recent[i].e);
    free(w->recent);
    free(w->log);
    free(w->log_state);
    free(w->snap);
    free(w->ext2int);
    free(w->int2ext);
    free(w);
}

/* ---- invariants -------------------------------------------------------------------------------- */

static void check_ball(sim_world *w, int i, double t)
{
    const sim_body *b = &w->body[i];
    if (b->state == BS_STATE_POCKETED) return;
    vec3 p = sim_body_pos(b, t), v = sim_body_vel(b, t), om = sim_body_spin(b, t);
    if (!fin3(p) || !fin3(v) || !fin3(om)) {
        w->stats.invariant_failures++;
        return;
    }
    /* on the slate: the nose rectangle or a pocket's throat (its shelf), and not inside a drop disc
     * by more than rounding (a capture the event finder missed) */
    if (!table_in_play(&w->table, p, 1e-6)) w->stats.invariant_failures++;
    if (w->table.kind == SCENE_TABLE_POOL)
        for (int k = 0; k < w->table.npockets; k++) {
            const table_pocket *pk = &w->table.pockets[k];
            if (sim_hypot(p.x - pk->centre.x, p.y - pk->centre.y) < pk->radius - 1e-9) w->stats.invariant_failures++;
        }
    for (int k = 0; k < w->n; k++) {
        if (k == i || w->body[k].state == BS_STATE_POCKETED) continue;
        /* the centres' distance in 3D (each at z = its radius) against Ri + Rj: the measure of
         * the contact test (detect.c, whose horizontal D is this distance projected) */
        vec3 q = sim_body_pos(&w->body[k], t);
        double dz = w->param[i].radius - w->param[k].radius;
        double d = sqrt((p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) + dz * dz);
        double ov = w->param[i].radius + w->param[k].radius - d;
        if (ov > w->stats.max_overlap) w->stats.max_overlap = ov;
        if (ov > 1e-6) w->stats.invariant_failures++;
    }
}

void sim_check_now(sim_world *w, double t)
{
    for (int i = 0; i < w->n; i++) check_ball(w, i, t);
}

/* ---- events ------------------------------------------------------------------------------------ */

/* ---- simultaneous ball–ball contacts ------------------------------------------------------------
 *
 * A ball–ball event at time t starts a group: the pair, then every pair among the group's balls
 * and their neighbours that the event finder reports at t, or a rounding error later (cached within
 * SIM_GROUP_LOOKAHEAD and touching and approaching now by the finder's τ = 0 test), grown until
 * closed (a connected group, at most SIM_GROUP_MAX contacts). Only the cached contact times are
 * scanned: a pair that touches and approaches at t has its contact cached at t or just after (it
 * was predicted when either ball last changed), unless an own event of one ball comes first, which
 * re-predicts it at once.
 * The group is solved jointly (resolve.c): Newton's restitution holds at every contact at once, so
 * a ball striking two touching balls symmetrically leaves a symmetric result. Contacts that start
 * to approach because of it (a Newton's cradle: 1 hits 2, which touches 3) are found by the event
 * finder at τ = 0 and make the next round at the same instant; so a cradle still passes the speed
 * along, ball by ball. Groups are ordered by ball index (internal order: by number). */

int sim_group_add_ball(sim_world *w, int *gb, int *ng, int k)
{
    if (w->slot[k] < 0) {
        w->slot[k] = *ng;
        gb[(*ng)++] = k;
    }
    return w->slot[k];
}

void sim_group_order(sim_world *w, int *gb, int ng, sim_contact *c, int nc)
{
    for (int p = 1; p < ng; p++)
        for (int q = p; q > 0 && gb[q - 1] > gb[q]; q--) {
            int tmp = gb[q];
            gb[q] = gb[q - 1];
            gb[q - 1] = tmp;
        }
    for (int p = 0; p < ng; p++) w->slot[gb[p]] = p;
    for (int p = 1; p < nc; p++)
        for (int q = p; q > 0 && (c[q - 1].i > c[q].i || (c[q - 1].i == c[q].i && c[q - 1].j > c[q].j)); q--) {
            sim_contact tmp = c[q];
            c[q] = c[q - 1];
            c[q - 1] = tmp;
        }
    for (int k = 0; k < nc; k++) {
        c[k].a = w->slot[c[k].i];
        c[k].b = w->slot[c[k].j];
    }
}

/* The chatter record of pair (i, j), i < j, at t: ball i's list of the pairs that collided less
 * than SIM_CHATTER_DT ago (an older record acts as none: the chatter test fails and resets it);
 * a new one {-inf, 0} if none. NULL (w->failed set) if out of memory. */
static sim_recent *recent_of(sim_world *w, int i, int j, double t)
{
    sim_rlist *l = &w->recent[i];
    for (int m = 0; m < l->n;) {
        if (l->e[m].j == j) return &l->e[m];
        if (!(t - l->e[m].last < SIM_CHATTER_DT)) l->e[m] = l->e[--l->n];
        else m++;
    }
    if (l->n == l->cap) {
        int cap = l->cap ? 2 * l->cap : 4;
        sim_recent *e = realloc(l->e, (size_t)cap * sizeof *e);
        if (!e) {
            w->failed = SIM_NO_MEMORY;
            return NULL;
        }
        l->e = e;
        l->cap = cap;
    }
    l->e[l->n] = (sim_recent){.j = j, .chatter = 0, .last = -SIM_INF};
    return &l->e[l->n++];
}

int sim_group_collide(sim_world *w, double t, sim_contact *c, int nc, vec3 *r, vec3 *v, vec3 *om)
{
    int slow[SIM_GROUP_MAX];
    for (int k = 0; k < nc; k++) {
        int a = c[k].a, b = c[k].b;
        /* bodies closer than SIM_SEPARATE (by rounding) are moved apart to it */
        double Ri = w->param[c[k].i].radius, Rj = w->param[c[k].j].radius;
        double Dh = sqrt((Ri + Rj) * (Ri + Rj) - (Ri - Rj) * (Ri - Rj));
        double dx = r[b].x - r[a].x, dy = r[b].y - r[a].y, d = sim_hypot(dx, dy);
        if (d > 0.0 && d < Dh + SIM_SEPARATE) {
            double sc = 0.5 * (Dh + SIM_SEPARATE - d) / d;
            r[a].x -= dx * sc;
            r[a].y -= dy * sc;
            r[b].x += dx * sc;
            r[b].y += dy * sc;
        }
        double dot = (v[a].x - v[b].x) * (r[a].x - r[b].x) + (v[a].y - v[b].y) * (r[a].y - r[b].y);
        slow[k] = -dot < SIM_CHATTER_V * 2.0 * Ri;
    }
    int nimp = sim_resolve_group(w, w->ph.e_ball, r, v, om, c, nc);
    for (int k = 0; k < nc; k++) {
        if (!(c[k].lambda > 0.0) && !(nimp == 0 && k == 0)) continue;
        int a = c[k].a, b = c[k].b;
        sim_recent *rc = recent_of(w, c[k].i, c[k].j, t);
        if (!rc) return nimp;
        double *last = &rc->last;
        int *chat = &rc->chatter;
        /* (without cloth friction nothing presses a pair together: no chatter) */
        if (!(t - *last < SIM_CHATTER_DT && slow[k] && w->ph.mu_slide > 0.0)) {
            *chat = 0;
        } else if (++*chat >= SIM_CHATTER_MAX) {
            /* sustained pressing contact, which impulses can only approximate by ever more
             * collisions (inelastic collapse, McNamara & Young 1994): the pair is at rest
             * relative to the cloth to within SIM_CHATTER_V, so stop both (their spin about the
             * vertical stays: it moves nothing). Dissipative; moves a ball's final position by
             * less than SIM_CHATTER_V²/(2 μr g) ≈ 0.5 mm. */
            v[a] = v[b] = v3(0, 0, 0);
            om[a].x = om[a].y = om[b].x = om[b].y = 0.0;
            *chat = 0;
            w->stats.chatter_stops++;
        } else {
            /* chatter: the cloth's friction keeps pressing the pair together; give each sliding
             * ball at once the impulse its slide would have received in total, -2m/7·u (the
             * sticking impulse at the contact point, mobility 7/(2m)), which ends the slide and
             * the push: dissipative, and the same end state as the slide without the chatter */
            sim_complete_slide(w, c[k].i, &v[a], &om[a]);
            sim_complete_slide(w, c[k].j, &v[b], &om[b]);
            w->stats.chatter++;
        }
        *last = t;
        sim_log(w, t, BS_EVENT_BALL, c[k].i, c[k].j);
        w->stats.collisions++;
    }
    if (nimp > 1) {
        w->stats.events += nimp - 1;
        w->stats.groups++;
    }
    return nimp;
}

static void process_balls(sim_world *w, sim_next e)
{
    const double t = e.t;
    int gb[SIM_GROUP_MAX + 1], ng = 0, nc = 0;
    sim_contact c[SIM_GROUP_MAX];
    sim_pent *soon = w->soon;
    sim_group_add_ball(w, gb, &ng, e.a);
    sim_group_add_ball(w, gb, &ng, e.b);
    c[nc++] = (sim_contact){.i = e.a, .j = e.b};
    for (int q = 0; q < ng && nc < SIM_GROUP_MAX; q++) {
        int x = gb[q];
        vec3 rx = sim_body_pos(&w->body[x], t), vx = sim_body_vel(&w->body[x], t);
        /* the contacts cached soon, by ball index (the order of discovery of a full scan) */
        const sim_plist *l = &w->plist[x];
        int ns = 0;
        for (int m = 0; m < l->n; m++)
            if (l->e[m].t <= t + SIM_GROUP_LOOKAHEAD) {
                sim_pent pe = l->e[m];
                int p = ns++;
                for (; p > 0 && soon[p - 1].k > pe.k; p--) soon[p] = soon[p - 1];
                soon[p] = pe;
            }
        for (int s = 0; s < ns && nc < SIM_GROUP_MAX; s++) {
            int k = soon[s].k;
            int lo = x < k ? x : k, hi = x < k ? k : x, have = 0;
            if (w->slot[k] >= 0)
                for (int p = 0; p < nc && !have; p++) have = c[p].i == lo && c[p].j == hi;
            if (have) continue;
            if (!(soon[s].t == t) && !sim_pair_contact_now(w, x, rx, vx, k, t)) continue;
            sim_group_add_ball(w, gb, &ng, k);
            c[nc++] = (sim_contact){.i = lo, .j = hi};
        }
    }
    /* a fixed order, whatever the order of discovery: balls by index, contacts by (i, j) */
    sim_group_order(w, gb, ng, c, nc);
    vec3 r[SIM_GROUP_MAX + 1], v[SIM_GROUP_MAX + 1], om[SIM_GROUP_MAX + 1];
    double e0 = 0.0;
    for (int p = 0; p < ng; p++) {
        const sim_body *b = &w->body[gb[p]];
        r[p] = sim_body_pos(b, t);
        v[p] = sim_body_vel(b, t);
        om[p] = sim_body_spin(b, t);
        if (w->check) e0 += sim_body_energy(w, b, t);
        sim_track_close(w, gb[p], t, 1);
    }
    sim_group_collide(w, t, c, nc, r, v, om);
    double e1 = 0.0;
    for (int p = 0; p < ng; p++) {
        int x = gb[p];
        sim_set_body(w, x, t, r[p], v[p], om[p]);
        sim_track_key(w, x, t, r[p]);
        if (w->check) e1 += sim_body_energy(w, &w->body[x], t);
        w->slot[x] = -1;
    }
    if (w->check && e1 > e0 * (1.0 + 1e-9) + 1e-12) w->stats.energy_increases++;
    repredict(w, gb, ng, t);
    if (w->check)
        for (int p = 0; p < ng; p++) check_ball(w, gb[p], t);
}

static void process(sim_world *w, sim_next e)
{
    double t = e.t;
    if (e.type == BS_EVENT_BALL) {
        w->t = t;
        w->stats.events++;
        process_balls(w, e);
        return;
    }
    int inv[2] = {e.a, e.b};
    int ninv = 1;
    w->t = t;
    w->stats.events++;
    int i = e.a;
    sim_body *b = &w->body[i];
    vec3 r = sim_body_pos(b, t), v = sim_body_vel(b, t), om = sim_body_spin(b, t);
    switch (e.type) {
    case BS_EVENT_CUSHION:
    case BS_EVENT_POINT: {
        vec3 n;
        double re = w->param[i].r_eff, gap;
        if (e.type == BS_EVENT_CUSHION) {
            const table_segment *sg = &w->table.segments[e.b];
            n = sg->n;
            gap = n.x * (r.x - sg->a.x) + n.y * (r.y - sg->a.y) - re;
        } else {
            vec3 p = w->table.vertices[e.b].p;
            n = v3(r.x - p.x, r.y - p.y, 0.0);
            double l = sim_hypot(n.x, n.y);
            n = v3(n.x / l, n.y / l, 0.0);
            gap = l - re;
        }
        if (gap < SIM_SEPARATE) {
            r.x += n.x * (SIM_SEPARATE - gap);
            r.y += n.y * (SIM_SEPARATE - gap);
        }
        double e0 = w->check ? sim_body_energy(w, b, t) : 0.0;
        sim_track_close(w, i, t, 1);
        if (sim_cushion_contact(w, i, t, r, n, &v, &om)) w->stats.cushion_rests++;
        sim_set_body(w, i, t, r, v, om);
        sim_track_key(w, i, t, r);
        sim_log(w, t, e.type, i, e.b);
        w->stats.cushion_hits++;
        if (w->check && sim_body_energy(w, b, t) > e0 * (1.0 + 1e-9) + 1e-12) w->stats.energy_increases++;
        break;
    }
    case BS_EVENT_POCKET:
        /* invariant: captured only beyond the mouth line (the drop disc lies behind it) */
        if (w->check && table_mouth_depth(&w->table.pockets[e.b], r) < -1e-9) w->stats.invariant_failures++;
        sim_track_close(w, i, t, 1);
        b->state = BS_STATE_POCKETED;
        b->pocket = e.b;
        b->t0 = t;
        b->r = r;
        b->v = v;
        b->w = om;
        b->a = v3(0, 0, 0);
        b->alpha = v3(0, 0, 0);
        b->reach = 0.0;
        b->t_end = SIM_INF;
        sim_track_key(w, i, t, r);
        sim_log(w, t, BS_EVENT_POCKET, i, e.b);
        w->stats.pocketed++;
        break;
    default: { /* the end of the current closed form: the next state */
        sim_track_close(w, i, t, 1);
        double R = w->param[i].radius;
        int old = b->state;
        if (old == BS_STATE_SLIDING) { /* the slip has vanished: roll (snap the constraint exactly) */
            om.x = -v.y / R;
            om.y = v.x / R;
        } else if (old == BS_STATE_ROLLING) {
            v = v3(0, 0, 0);
            om.x = om.y = 0.0;
        } else {
            om = v3(0, 0, 0);
            v = v3(0, 0, 0);
        }
        sim_set_body(w, i, t, r, v, om);
        sim_track_key(w, i, t, r);
        int ty = b->state == BS_STATE_ROLLING ? BS_EVENT_ROLL : b->state == BS_STATE_SPINNING ? BS_EVENT_SPIN : BS_EVENT_STOP;
        if (b->state == BS_STATE_SLIDING) ty = BS_EVENT_ROLL; /* unreachable: u = 0 was just imposed */
        sim_log(w, t, ty, i, -1);
        break;
    }
    }
    repredict(w, inv, ninv, t);
    if (w->check)
        for (int m = 0; m < ninv; m++) check_ball(w, inv[m], t);
}

static int next_event(const sim_world *w, sim_next *out)
{
    if (w->grid.on) {
        *out = *leaf_key(w, w->grid.tree[1]);
        return isfinite(out->t);
    }
    if (w->n <= 0) return 0;
    /* the earliest time first, the whole order only on a tie: the winner of a scan by sim_next_less */
    int k = 0;
    double tk = w->best[0].t;
    for (int i = 1; i < w->n; i++) {
        double ti = w->best[i].t;
        if (ti < tk || (ti == tk && sim_next_less(&w->best[i], &w->best[k]))) {
            k = i;
            tk = ti;
        }
    }
    *out = w->best[k];
    return isfinite(out->t);
}

sim_status sim_run(sim_world *w, double until)
{
    assert(w);
    sim_next e;
    if (w->failed) return (sim_status)w->failed;
    while (next_event(w, &e) && e.t <= until) {
        if (e.type == SIM_XING) {
            cross(w, e.a);
            if (w->failed) return (sim_status)w->failed;
            continue;
        }
        if (w->stats.events >= w->max_events) return SIM_EVENT_CAP;
        long nlog0 = w->nlog;
        sim_log_before(w, e.t);
        process(w, e);
        sim_log_after(w, e.t, nlog0);
        if (w->failed) return (sim_status)w->failed; /* a key cap or want of memory: stop here */
    }
    if (isfinite(until) && until > w->t) w->t = until;
    return SIM_OK;
}

sim_status sim_run_step(sim_world *w, double until, double dt)
{
    assert(w);
    if (!(dt >= SIM_STEP_DT_MIN) || !isfinite(dt)) return SIM_BAD_INPUT;
    if (w->failed) return (sim_status)w->failed;
    sim_status st = sim_step_advance(w, until, dt);
    return w->failed ? (sim_status)w->failed : st;
}

/* ---- shots and queries ------------------------------------------------------------------------- */

static void set_motion(sim_world *w, int i, vec3 v, vec3 omega)
{
    double t = w->t;
    sim_body *b = &w->body[i];
    if (b->state == BS_STATE_POCKETED) return;
    vec3 r = sim_body_pos(b, t);
    sim_track_close(w, i, t, 1);
    sim_set_body(w, i, t, r, v, omega);
    sim_track_key(w, i, t, r);
    int inv[1] = {i};
    repredict(w, inv, 1, t);
}

void sim_set_motion(sim_world *w, int i, vec3 v, vec3 omega)
{
    assert(w && i >= 0 && i < w->n);
    set_motion(w, w->ext2int[i], v, omega);
}

int sim_strike(sim_world *w, int i, double speed, double aim, double side, double follow, double elevation,
               char *err, size_t errlen)
{
    assert(w && i >= 0 && i < w->n);
    i = w->ext2int[i];
    if (!fin(speed) || speed < 0.0 || !fin(aim) || !fin(side) || !fin(follow) || !fin(elevation)) {
        snprintf(err, errlen, "shot: speed, aim, side, follow and elevation must be finite, speed >= 0");
        return SIM_BAD_INPUT;
    }
    if (speed > SCENE_MAX_SPEED) {
        snprintf(err, errlen, "shot: speed must be at most %g m/s, got %.9g", SCENE_MAX_SPEED, speed);
        return SIM_BAD_INPUT;
    }
    if (!(side * side + follow * follow < 1.0)) {
        snprintf(err, errlen, "shot: the tip offset (side %.3g, follow %.3g) must lie inside the ball (side² + follow² < 1)",
                 side, follow);
        return SIM_BAD_INPUT;
    }
    if (!(elevation >= 0.0 && elevation < 0.5 * PI)) {
        snprintf(err, errlen, "shot: elevation must lie in [0, 90) degrees");
        return SIM_BAD_INPUT;
    }
    if (w->body[i].state == BS_STATE_POCKETED) {
        snprintf(err, errlen, "shot: ball %d is in a pocket", w->param[i].number);
        return SIM_BAD_INPUT;
    }
    vec3 v, om;
    sim_cue_strike(w->param[i].radius, speed, aim, side, follow, elevation, &v, &om);
    long nlog0 = w->nlog;
    sim_log_before(w, w->t);
    sim_log(w, w->t, BS_EVENT_STRIKE, i, -1);
    w->stats.events++;
    set_motion(w, i, v, om);
    sim_log_after(w, w->t, nlog0);
    if (w->failed) {
        snprintf(err, errlen, "%s", w->failed == SIM_NO_MEMORY ? "out of memory" : "the keyframe cap was reached");
        return w->failed;
    }
    return SIM_OK;
}

int sim_strike_cue(sim_world *w, int i, const scene_cue *cu, char *err, size_t errlen)
{
    assert(w && cu && i >= 0 && i < w->n);
    i = w->ext2int[i];
    if (!within(cu->speed, 0.0, SCENE_MAX_CUE_SPEED) || !fin(cu->aim) ||
        !(cu->elevation >= 0.0 && cu->elevation < 0.5 * PI) ||
        !within(cu->mass, SCENE_CUE_MIN_MASS, SCENE_CUE_MAX_MASS) ||
        !(cu->end_mass > 0.0 && cu->end_mass <= SCENE_CUE_MAX_END_MASS) || !within(cu->tip_e, 0.0, 1.0) ||
        !fin(cu->a) || !fin(cu->b)) {
        snprintf(err, errlen,
                 "shot.cue: speed in [0, %g] m/s, elevation in [0, 90) degrees, mass in [%g, %g] kg, "
                 "end_mass in (0, %g] kg, tip_e in [0, 1]",
                 SCENE_MAX_CUE_SPEED, SCENE_CUE_MIN_MASS, SCENE_CUE_MAX_MASS, SCENE_CUE_MAX_END_MASS);
        return SIM_BAD_INPUT;
    }
    if (!(cu->a * cu->a + cu->b * cu->b <= SCENE_CUE_MISCUE * SCENE_CUE_MISCUE)) {
        snprintf(err, errlen,
                 "shot.cue: the tip offset (a %g, b %g) lies beyond the miscue limit, %g ball radii from the centre",
                 cu->a, cu->b, SCENE_CUE_MISCUE);
        return SIM_BAD_INPUT;
    }
    if (w->body[i].state == BS_STATE_POCKETED) {
        snprintf(err, errlen, "shot: ball %d is in a pocket", w->param[i].number);
        return SIM_BAD_INPUT;
    }
    vec3 v, om;
    double jm = sim_cue_impulse(w->ph.mass, w->param[i].radius, cu, &v, &om);
    if (!(sim_hypot(v.x, v.y) <= SCENE_MAX_SPEED)) {
        snprintf(err, errlen, "shot.cue: the ball would leave at %.4g m/s, above %g m/s", sim_hypot(v.x, v.y),
                 SCENE_MAX_SPEED);
        return SIM_BAD_INPUT;
    }
    /* no hop model: the bed takes the downward part J/m·sin θ and, with the ball–table restitution,
     * would throw the ball up to (e_table·J/m·sin θ)²/(2g); refuse what would lift it visibly */
    double vz = w->ph.e_table * jm * sin(cu->elevation), hop = vz * vz / (2.0 * w->ph.g);
    if (hop > SIM_CUE_MAX_HOP) {
        snprintf(err, errlen,
                 "shot.cue: at %.4g degrees the bed would throw the ball %.3g mm up (the limit of a model without hops "
                 "is %g mm): lower the elevation or the speed",
                 cu->elevation / PI * 180.0, hop * 1e3, SIM_CUE_MAX_HOP * 1e3);
        return SIM_BAD_INPUT;
    }
    long nlog0 = w->nlog;
    sim_log_before(w, w->t);
    sim_log(w, w->t, BS_EVENT_STRIKE, i, -1);
    w->stats.events++;
    set_motion(w, i, v, om);
    sim_log_after(w, w->t, nlog0);
    if (w->failed) {
        snprintf(err, errlen, "%s", w->failed == SIM_NO_MEMORY ? "out of memory" : "the keyframe cap was reached");
        return w->failed;
    }
    return SIM_OK;
}

double sim_time(const sim_world *w) { return w->t; }
int sim_ball_count(const sim_world *w) { return w->n; }
sim_stats sim_get_stats(const sim_world *w) { return w->stats; }
const table_geometry *sim_table(const sim_world *w) { return &w->table; }

static sim_ball_info ball_info(const sim_world *w, int i)
{
    const sim_body *b = &w->body[i];
    sim_ball_info o;
    o.number = w->param[i].number;
    o.radius = w->param[i].radius;
    o.state = (bs_state)b->state;
    o.pocket = b->pocket;
    if (b->state == BS_STATE_POCKETED) {
        sim_pocket_fall(w, b, w->t, &o.p);
        o.v = v3(0, 0, 0);
        o.w = v3(0, 0, 0);
    } else {
        o.p = sim_body_pos(b, w->t);
        o.v = sim_body_vel(b, w->t);
        o.w = sim_body_spin(b, w->t);
    }
    return o;
}

sim_ball_info sim_ball(const sim_world *w, int i)
{
    assert(w && i >= 0 && i < w->n);
    return ball_info(w, w->ext2int[i]);
}

int sim_at_rest(const sim_world *w)
{
    for (int i = 0; i < w->n; i++)
        if (w->body[i].state != BS_STATE_STATIONARY && w->body[i].state != BS_STATE_POCKETED) return 0;
    return 1;
}

const bs_event *sim_events(const sim_world *w, long *n)
{
    *n = w->nlog;
    return w->log;
}

const sim_event_state *sim_event_states(const sim_world *w, long *n)
{
    *n = w->nlog;
    return w->log_state;
}

const scene_key *sim_keys(sim_world *w, int i, long *n)
{
    assert(w && i >= 0 && i < w->n);
    i = w->ext2int[i];
    if (!w->record_keys) {
        *n = 0;
        return NULL;
    }
    sim_track_close(w, i, w->t, 0);
    *n = w->track[i].n;
    return w->track[i].keys;
}

const int *sim_key_states(sim_world *w, int i)
{
    assert(w && i >= 0 && i < w->n);
    return w->record_keys ? w->track[w->ext2int[i]].state : NULL;
}

sim_status sim_get_traj(sim_world *w, traj *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    if (!w->record_keys) {
        snprintf(err, errlen, "the world was created without keyframe recording");
        return SIM_BAD_INPUT;
    }
    if (w->n > SCENE_MAX_BALLS) {
        snprintf(err, errlen, "a trajectory holds at most %d balls, the world has %d", SCENE_MAX_BALLS, w->n);
        return SIM_BAD_INPUT;
    }
    for (int i = 0; i < w->n; i++) sim_track_close(w, i, w->t, 0); /* closing may fail too */
    if (w->failed) { /* records a cap or want of memory left incomplete are not handed out */
        snprintf(err, errlen, "the run's records are incomplete (%s)",
                 w->failed == SIM_NO_MEMORY ? "out of memory" : "the keyframe cap was reached");
        return (sim_status)w->failed;
    }
    for (int i = 0; i < w->n; i++) { /* internal order: by ball number */
        int number = w->param[i].number;
        if (number < 0 || number >= SCENE_MAX_BALLS) {
            snprintf(err, errlen, "ball %d: a trajectory's ball numbers are 0..%d", number, SCENE_MAX_BALLS - 1);
            traj_free(out);
            return SIM_BAD_INPUT;
        }
        sim_track_close(w, i, w->t, 0);
        const sim_track *tr = &w->track[i];
        traj_ball *b = &out->balls[out->nballs++];
        b->number = number;
        size_t n = (size_t)(tr->n > 0 ? tr->n : 1);
        b->keys = malloc(n * sizeof *b->keys);
        b->state = malloc(n * sizeof *b->state);
        if (!b->keys || !b->state) goto oom;
        if (tr->n > 0) {
            memcpy(b->keys, tr->keys, (size_t)tr->n * sizeof *b->keys);
            memcpy(b->state, tr->state, (size_t)tr->n * sizeof *b->state);
        }
        b->nkeys = (int)tr->n;
    }
    if (w->failed) goto oom;
    if (w->nlog > 0) {
        out->events = malloc((size_t)w->nlog * sizeof *out->events);
        if (!out->events) goto oom;
        memcpy(out->events, w->log, (size_t)w->nlog * sizeof *out->events);
        out->nevents = w->nlog;
        out->event_states = malloc((size_t)w->nlog * sizeof *out->event_states);
        if (!out->event_states) goto oom;
        for (long m = 0; m < w->nlog; m++)
            for (int p = 0; p < 2; p++) {
                const sim_ball_state *x[2] = {&w->log_state[m].before[p], &w->log_state[m].after[p]};
                double *y[2] = {out->event_states[m].before[p], out->event_states[m].after[p]};
                for (int k = 0; k < 2; k++) {
                    const vec3 *src[3] = {&x[k]->r, &x[k]->v, &x[k]->w}; /* x, y, z, vx, ..., wz */
                    for (int c = 0; c < 3; c++)
                        y[k][3 * c] = src[c]->x, y[k][3 * c + 1] = src[c]->y, y[k][3 * c + 2] = src[c]->z;
                }
            }
    }
    return SIM_OK;
oom:
    traj_free(out);
    snprintf(err, errlen, "out of memory for the trajectory of %d balls", w->n);
    return SIM_NO_MEMORY;
}

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *c = p;
    for (size_t k = 0; k < n; k++) {
        h ^= c[k];
        h *= 0x100000001b3ull;
    }
    return h;
}

uint64_t sim_state_hash(const sim_world *w)
{
    uint64_t h = 0xcbf29ce484222325ull;
    for (int i = 0; i < w->n; i++) {
        sim_ball_info b = ball_info(w, i); /* internal order: by number */
        int st = (int)b.state;
        double d[9] = {b.p.x, b.p.y, b.p.z, b.v.x, b.v.y, b.v.z, b.w.x, b.w.y, b.w.z};
        h = fnv(h, &b.number, sizeof b.number);
        h = fnv(h, &st, sizeof st);
        h = fnv(h, d, sizeof d);
    }
    return h;
}

