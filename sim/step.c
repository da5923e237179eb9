/* step.c — the fixed-step integrator, for comparing speed against accuracy with the event one.
 *
 * Same force and collision models as the event integrator (motion.c for the forces, resolve.c for
 * the impulses), integrated by semi-implicit (symplectic) Euler with step dt: velocities and spins
 * first from the forces of the current state, then positions from the new velocities. State
 * changes happen within a step when the change would overshoot: a slip smaller than what one step
 * of friction removes (7/2·μs·g·dt) snaps to rolling, a speed below μr·g·dt stops, a vertical spin
 * below spin_decel·dt stops. Contacts are found by overlap after the step: two balls that overlap
 * and approach collide (and are pushed apart along the line of centres), a ball closer to a
 * cushion segment (or point) than the contact distance and moving into it rebounds (and is put
 * back on the contact distance), a centre inside a capture circle falls. What a step integrator
 * cannot promise is exactly what the event integrator does: contacts are late by up to one step,
 * fast balls may tunnel through each other when |v_rel|·dt exceeds the overlap they would show,
 * and simultaneous contacts resolve in index order.
 *
 * Cost: every step costs O(n²); the step count over a world's life is capped (def.max_steps,
 * 10^8 by default) and reaching the cap is reported as SIM_STEP_CAP, so a tiny dt is never a hang.
 *
 * Keys: at every contact, and whenever the chord/rotation bound of keys.c says the last key is
 * too far behind (the same tolerance and 90° rule).
 */
#include <math.h>
#include <stdlib.h>

#include "internal.h"

static int active(const sim_body *b) { return b->state != SIM_STATIONARY && b->state != SIM_POCKETED; }

static double key_spacing(const sim_world *w, const sim_body *b)
{
    double la = b->state == SIM_SLIDING ? w->ph.mu_slide * w->ph.g
                : b->state == SIM_ROLLING ? w->ph.mu_roll * w->ph.g
                                          : 0.0;
    double hp = la > 0.0 ? sqrt(8.0 * w->tolerance / la) : SIM_INF;
    double lw = v3_len(b->w);
    double hr = lw > 0.0 ? 0.9 * (0.5 * SIM_PI) / lw : SIM_INF;
    return hp < hr ? hp : hr;
}

sim_status sim_step_advance(sim_world *w, double until, double dt)
{
    int n = w->n;
    const scene_physics *ph = &w->ph;
    quat *q = NULL;
    int *hit = calloc((size_t)(n > 0 ? n : 1), sizeof *hit);
    if (!hit) return SIM_BAD_INPUT;
    if (w->record_keys) {
        q = malloc((size_t)(n > 0 ? n : 1) * sizeof *q);
        if (!q) {
            free(hit);
            return SIM_BAD_INPUT;
        }
        for (int i = 0; i < n; i++) {
            sim_track_close(w, i, w->t, 1); /* bring the keys of the event integrator up to now */
            q[i] = w->track[i].q;
        }
    }
    double t = w->t;
    sim_status status = SIM_OK;
    while (t < until && !sim_at_rest(w)) {
        if (w->stats.steps >= w->max_steps) { /* reported like the event cap, never a hang */
            status = SIM_STEP_CAP;
            break;
        }
        double h = until - t < dt ? until - t : dt;
        if (!(h > 0.0)) break;
        t = w->t + h;
        w->stats.steps++;
        for (int i = 0; i < n; i++) {
            sim_body *b = &w->body[i];
            hit[i] = 0;
            if (!active(b)) continue;
            double R = w->param[i].radius;
            vec3 r = b->r, v = b->v, om = b->w;
            int st = b->state;
            if (st == SIM_SLIDING) {
                vec3 u = v3(v.x - R * om.y, v.y + R * om.x, 0.0);
                double lu = sim_hypot(u.x, u.y), f = ph->mu_slide * ph->g;
                if (lu <= 3.5 * f * h) {
                    om.x = -v.y / R;
                    om.y = v.x / R;
                    st = SIM_ROLLING;
                } else {
                    v.x -= f * h * u.x / lu;
                    v.y -= f * h * u.y / lu;
                    om.x += -u.y / lu * 2.5 * f / R * h;
                    om.y += u.x / lu * 2.5 * f / R * h;
                }
            }
            if (st == SIM_ROLLING) {
                double lv = sim_hypot(v.x, v.y), f = ph->mu_roll * ph->g;
                if (lv <= f * h) {
                    v = v3(0, 0, 0);
                } else {
                    v.x -= f * h * v.x / lv;
                    v.y -= f * h * v.y / lv;
                }
                om.x = -v.y / R;
                om.y = v.x / R;
            }
            if (om.z != 0.0) {
                double m = fabs(om.z) - ph->spin_decel * h;
                om.z = m > 0.0 ? (om.z > 0.0 ? m : -m) : 0.0;
            }
            if (q) q[i] = q_normalize(q_mul(q_from_rotvec(v3_scale(b->w, h)), q[i]));
            r.x += v.x * h;
            r.y += v.y * h;
            sim_set_body(w, i, t, r, v, om);
        }
        w->t = t;
        /* ball–ball contacts by overlap */
        for (int i = 0; i < n; i++) {
            sim_body *bi = &w->body[i];
            if (bi->state == SIM_POCKETED) continue;
            for (int j = i + 1; j < n; j++) {
                sim_body *bj = &w->body[j];
                if (bj->state == SIM_POCKETED || (!active(bi) && !active(bj))) continue;
                /* horizontal centre distance at contact (centres at z = R): 3D distance Ri + Rj */
                double Ri = w->param[i].radius, Rj = w->param[j].radius;
                double D = sqrt((Ri + Rj) * (Ri + Rj) - (Ri - Rj) * (Ri - Rj));
                double dx = bj->r.x - bi->r.x, dy = bj->r.y - bi->r.y;
                if (fabs(dx) >= D || fabs(dy) >= D) continue;
                double d = sim_hypot(dx, dy);
                if (d >= D || d == 0.0) continue;
                double nx = dx / d, ny = dy / d;
                if ((bi->v.x - bj->v.x) * nx + (bi->v.y - bj->v.y) * ny <= 0.0) continue;
                vec3 vi = bi->v, wi = bi->w, vj = bj->v, wj = bj->w;
                sim_resolve_balls(w, i, j, w->ph.e_ball, bi->r, bj->r, &vi, &wi, &vj, &wj);
                double push = 0.5 * (D - d);
                vec3 ri = v3(bi->r.x - nx * push, bi->r.y - ny * push, 0.0);
                vec3 rj = v3(bj->r.x + nx * push, bj->r.y + ny * push, 0.0);
                sim_set_body(w, i, t, ri, vi, wi);
                sim_set_body(w, j, t, rj, vj, wj);
                sim_log(w, t, SIM_EV_BALL, i, j);
                w->stats.collisions++;
                w->stats.events++;
                hit[i] = hit[j] = 1;
            }
        }
        /* cushions, points and pockets */
        const table_geometry *g = &w->table;
        for (int i = 0; i < n && g->kind == SCENE_TABLE_POOL; i++) {
            sim_body *b = &w->body[i];
            if (!active(b) || b->state == SIM_SPINNING) continue;
            double re = w->param[i].r_eff;
            int k = table_pocket_at(g, b->r);
            if (k >= 0) {
                b->state = SIM_POCKETED;
                b->pocket = k;
                b->t0 = t;
                b->t_end = SIM_INF;
                sim_log(w, t, SIM_EV_POCKET, i, k);
                w->stats.pocketed++;
                w->stats.events++;
                hit[i] = 1;
                continue;
            }
            for (int s = 0; s < g->nsegments; s++) {
                const table_segment *sg = &g->segments[s];
                double dist = sg->n.x * (b->r.x - sg->a.x) + sg->n.y * (b->r.y - sg->a.y);
                if (dist >= re || dist < -re) continue;
                double along = sg->t.x * (b->r.x - sg->a.x) + sg->t.y * (b->r.y - sg->a.y);
                if (along < 0.0 || along > sg->len) continue;
                if (sg->n.x * b->v.x + sg->n.y * b->v.y >= 0.0) continue;
                vec3 v = b->v, om = b->w;
                sim_resolve_cushion(w, i, sg->n, &v, &om);
                vec3 r = v3(b->r.x + sg->n.x * (re - dist), b->r.y + sg->n.y * (re - dist), 0.0);
                sim_set_body(w, i, t, r, v, om);
                sim_log(w, t, SIM_EV_CUSHION, i, s);
                w->stats.cushion_hits++;
                w->stats.events++;
                hit[i] = 1;
            }
            for (int k2 = 0; k2 < g->nvertices; k2++) {
                vec3 p = g->vertices[k2].p;
                double dx = b->r.x - p.x, dy = b->r.y - p.y, d = sim_hypot(dx, dy);
                if (d >= re || d == 0.0) continue;
                vec3 nn = v3(dx / d, dy / d, 0.0);
                if (nn.x * b->v.x + nn.y * b->v.y >= 0.0) continue;
                vec3 v = b->v, om = b->w;
                sim_resolve_cushion(w, i, nn, &v, &om);
                vec3 r = v3(p.x + nn.x * re, p.y + nn.y * re, 0.0);
                sim_set_body(w, i, t, r, v, om);
                sim_log(w, t, SIM_EV_POINT, i, k2);
                w->stats.cushion_hits++;
                w->stats.events++;
                hit[i] = 1;
            }
        }
        if (w->record_keys) {
            for (int i = 0; i < n; i++) {
                sim_body *b = &w->body[i];
                sim_track *tr = &w->track[i];
                if (b->state == SIM_POCKETED) {
                    if (hit[i]) {
                        tr->q = q[i];
                        sim_track_key(w, i, t, b->r);
                    }
                    sim_track_close(w, i, t, 0);
                    continue;
                }
                int changed = tr->n > 0 && tr->keys[tr->n - 1].state != b->state;
                if (hit[i] || changed || (active(b) && t - tr->t_last + dt > key_spacing(w, b))) {
                    tr->q = q[i];
                    sim_track_key(w, i, t, b->r);
                }
            }
        }
    }
    if (w->record_keys) {
        for (int i = 0; i < n; i++) {
            if (w->body[i].state == SIM_POCKETED) continue;
            if (active(&w->body[i]) && w->track[i].t_last < w->t) {
                w->track[i].q = q[i];
                sim_track_key(w, i, w->t, w->body[i].r);
            }
        }
    }
    if (status == SIM_OK && until > w->t && isfinite(until)) w->t = until;
    free(q);
    free(hit);
    /* the event cache must describe the new states if the event integrator continues */
    for (int i = 0; i < n; i++) {
        sim_body *b = &w->body[i];
        if (b->state != SIM_POCKETED) sim_set_body(w, i, w->t, b->r, b->v, b->w);
    }
    sim_cache_init(w);
    return status;
}
