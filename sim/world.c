/* world.c — the world and the event loop.
 *
 * The loop (classic event-driven molecular dynamics, Alder & Wainwright 1959; for pool Leckie &
 * Greenspan 2005): take the earliest event, advance only the balls it involves to its time,
 * resolve it, re-predict only what those balls can do next, repeat. Each ball caches its own next
 * event and the n×n matrix caches every pair's next contact (invariants in internal.h), so an
 * event costs O(n) predictions, most of them rejected by a bound before any root search, and balls
 * at rest cost nothing until something comes their way.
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
    for (int i = 0; i < def->nballs; i++)
        for (int j = 0; j < i; j++) {
            const sim_ball_def *a = &def->balls[i], *b = &def->balls[j];
            double dx = a->p.x - b->p.x, dy = a->p.y - b->p.y, dz = a->radius - b->radius;
            double d = sqrt(dx * dx + dy * dy + dz * dz);
            if (d < a->radius + b->radius - 1e-9) {
                snprintf(err, errlen, "ball %d overlaps ball %d (centres %.6g m apart, radii sum %.6g m)", a->number,
                         b->number, d, a->radius + b->radius);
                return SIM_BAD_INPUT;
            }
        }
    return SIM_OK;
}

/* ---- the event cache ------------------------------------------------------------------------- */

static sim_next pair_next(const sim_world *w, int i, int k)
{
    sim_next e = {w->pair[(size_t)i * (size_t)w->n + (size_t)k], BS_EVENT_BALL, i < k ? i : k, i < k ? k : i};
    return e;
}

static void rescan(sim_world *w, int i)
{
    sim_next best = w->own[i];
    const double *row = w->pair + (size_t)i * (size_t)w->n;
    for (int k = 0; k < w->n; k++) {
        if (k == i || !(row[k] <= best.t)) continue;
        sim_next e = pair_next(w, i, k);
        if (sim_next_less(&e, &best)) best = e;
    }
    w->best[i] = best;
}

/* Re-predict everything of the balls inv[0..ninv) after they changed at time t. */
static void repredict(sim_world *w, const int *inv, int ninv, double t)
{
    int n = w->n;
    for (int m = 0; m < ninv; m++) w->own[inv[m]] = sim_predict_own(w, inv[m], t);
    for (int m = 0; m < ninv; m++) {
        int x = inv[m];
        sim_pair_side xs;
        sim_pair_side_make(w, x, t, &xs);
        for (int k = 0; k < n; k++) {
            if (k == x) continue;
            int done = 0;
            for (int q = 0; q < m; q++)
                if (inv[q] == k) done = 1;
            if (done) continue;
            double tmax = w->own[x].t < w->own[k].t ? w->own[x].t : w->own[k].t;
            double tp = sim_predict_pair_side(w, &xs, k, t, tmax);
            w->pair[(size_t)x * (size_t)n + (size_t)k] = tp;
            w->pair[(size_t)k * (size_t)n + (size_t)x] = tp;
            sim_next *bk = &w->best[k];
            if (bk->type == BS_EVENT_BALL && (bk->a == x || bk->b == x)) {
                w->dirty[k] = 1;
            } else if (tp <= bk->t) {
                sim_next e = pair_next(w, x, k);
                if (sim_next_less(&e, bk)) *bk = e;
            }
        }
    }
    for (int m = 0; m < ninv; m++) {
        rescan(w, inv[m]);
        w->dirty[inv[m]] = 0;
    }
    for (int k = 0; k < n; k++)
        if (w->dirty[k]) {
            rescan(w, k);
            w->dirty[k] = 0;
        }
}

void sim_cache_init(sim_world *w)
{
    int n = w->n;
    for (int i = 0; i < n; i++) w->own[i] = sim_predict_own(w, i, w->t);
    for (int i = 0; i < n; i++) {
        w->pair[(size_t)i * (size_t)n + (size_t)i] = SIM_INF;
        sim_pair_side xs;
        sim_pair_side_make(w, i, w->t, &xs);
        for (int k = i + 1; k < n; k++) {
            double tmax = w->own[i].t < w->own[k].t ? w->own[i].t : w->own[k].t;
            double tp = sim_predict_pair_side(w, &xs, k, w->t, tmax);
            w->pair[(size_t)i * (size_t)n + (size_t)k] = tp;
            w->pair[(size_t)k * (size_t)n + (size_t)i] = tp;
        }
    }
    for (int i = 0; i < n; i++) rescan(w, i);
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
    w->pair = malloc(nn * nn * sizeof *w->pair);
    w->pair_last = malloc(nn * nn * sizeof *w->pair_last);
    if (!w->body || !w->param || !w->own || !w->best || !w->dirty || !w->slot || !w->pair || !w->pair_last) goto oom;
    for (size_t k = 0; k < nn; k++) w->slot[k] = -1;
    for (size_t k = 0; k < nn * nn; k++) w->pair_last[k] = -SIM_INF;
    w->pair_chatter = calloc(nn * nn, sizeof *w->pair_chatter);
    if (!w->pair_chatter) goto oom;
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
    free(w->pair);
    free(w->pair_last);
    free(w->pair_chatter);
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

int sim_group_collide(sim_world *w, double t, sim_contact *c, int nc, vec3 *r, vec3 *v, vec3 *om)
{
    const int n = w->n;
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
        size_t ij = (size_t)c[k].i * (size_t)n + (size_t)c[k].j;
        double *last = &w->pair_last[ij];
        int *chat = &w->pair_chatter[ij];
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
    const int n = w->n;
    int gb[SIM_GROUP_MAX + 1], ng = 0, nc = 0;
    sim_contact c[SIM_GROUP_MAX];
    sim_group_add_ball(w, gb, &ng, e.a);
    sim_group_add_ball(w, gb, &ng, e.b);
    c[nc++] = (sim_contact){.i = e.a, .j = e.b};
    for (int q = 0; q < ng && nc < SIM_GROUP_MAX; q++) {
        int x = gb[q];
        const double *row = w->pair + (size_t)x * (size_t)n;
        vec3 rx = sim_body_pos(&w->body[x], t), vx = sim_body_vel(&w->body[x], t);
        for (int k = 0; k < n && nc < SIM_GROUP_MAX; k++) {
            if (k == x) continue;
            int lo = x < k ? x : k, hi = x < k ? k : x, have = 0;
            if (w->slot[k] >= 0)
                for (int p = 0; p < nc && !have; p++) have = c[p].i == lo && c[p].j == hi;
            if (have) continue;
            if (!(row[k] <= t + SIM_GROUP_LOOKAHEAD)) continue; /* no contact cached soon */
            if (!(row[k] == t) && !sim_pair_contact_now(w, x, rx, vx, k, t)) continue;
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
    int k = -1;
    for (int i = 0; i < w->n; i++)
        if (k < 0 || sim_next_less(&w->best[i], &w->best[k])) k = i;
    if (k < 0) return 0;
    *out = w->best[k];
    return isfinite(out->t);
}

sim_status sim_run(sim_world *w, double until)
{
    assert(w);
    sim_next e;
    if (w->failed) return (sim_status)w->failed;
    while (next_event(w, &e) && e.t <= until) {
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
                traj_ball_state *y[2] = {&out->event_states[m].before[p], &out->event_states[m].after[p]};
                for (int k = 0; k < 2; k++) {
                    const vec3 *src[3] = {&x[k]->r, &x[k]->v, &x[k]->w};
                    double *dst[3] = {y[k]->r, y[k]->v, y[k]->w};
                    for (int c = 0; c < 3; c++) dst[c][0] = src[c]->x, dst[c][1] = src[c]->y, dst[c][2] = src[c]->z;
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

