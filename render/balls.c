/* balls.c — pool balls for the tracer: shutter-window preparation and the ball textures.
 *
 * Texture layout, in the ball's own frame (see docs/scene-format.md): the two number discs are
 * centred on -y and +y, a stripe ball's band runs round the equator of z. A number reads the right
 * way round from outside on both discs: looking at the -y disc (from -y, z up) the reader's right
 * is +x; looking at the +y disc it is -x. Getting this mirror right is what the seed's 13 ball
 * did not. The layout and its colours are common/glyphs.h's rt_ball_albedo_at (the streak
 * verifier's forward model shades the same surface).
 */
#include <math.h>
#include <string.h>

#include "rt.h"
#include "shading.h"

void rt_balls_prepare(const scene *s, double t0, double t1, rt_ball *out)
{
    for (int i = 0; i < s->nballs; i++) {
        const scene_ball *sb = &s->balls[i];
        rt_ball *b = &out[i];
        memset(b, 0, sizeof *b);
        b->number = sb->number;
        b->r = sb->radius;
        b->r2 = sb->radius * sb->radius;
        /* keys bracketing the window: k[lo].t <= t0 (or lo = 0), k[hi].t >= t1 (or hi = n-1) */
        int n = sb->nkeys, lo = 0, hi = n - 1;
        while (lo + 1 < n && sb->keys[lo + 1].t <= t0) lo++;
        while (hi - 1 >= 0 && sb->keys[hi - 1].t >= t1) hi--;
        if (hi < lo) hi = lo;
        b->k = sb->keys + lo;
        b->nk = hi - lo + 1;
        for (int j = 1; j < b->nk; j++) {
            const scene_key *a = &b->k[j - 1], *c = &b->k[j];
            if (a->p.x != c->p.x || a->p.y != c->p.y || a->p.z != c->p.z) b->moving = 1;
            if (a->q.w != c->q.w || a->q.x != c->q.x || a->q.y != c->q.y || a->q.z != c->q.z) b->turning = 1;
        }
        if (b->nk == 1 || (t0 >= b->k[b->nk - 1].t)) {
            const scene_key *k = t0 >= b->k[b->nk - 1].t ? &b->k[b->nk - 1] : &b->k[0];
            b->moving = b->turning = 0;
            b->c0 = k->p;
            b->q0 = k->q;
        } else if (t1 <= b->k[0].t) {
            b->moving = b->turning = 0;
            b->c0 = b->k[0].p;
            b->q0 = b->k[0].q;
        } else {
            b->c0 = rt_ball_centre(&(rt_ball){.moving = 1, .nk = b->nk, .k = b->k}, t0, &b->q0);
        }
        /* swept bounds: the centre path inside the window is the polyline through the centre at
         * t0, the keys strictly inside the window and the centre at t1 */
        vec3 lo_p = b->c0, hi_p = b->c0;
        if (b->moving) {
            vec3 pts[2];
            pts[0] = rt_ball_centre(b, t0, NULL);
            pts[1] = rt_ball_centre(b, t1, NULL);
            lo_p = hi_p = pts[0];
            for (int j = 0; j < b->nk + 1; j++) {
                vec3 p = j < b->nk ? b->k[j].p : pts[1];
                if (j < b->nk && (b->k[j].t <= t0 || b->k[j].t >= t1)) continue;
                lo_p = v3(fmin(lo_p.x, p.x), fmin(lo_p.y, p.y), fmin(lo_p.z, p.z));
                hi_p = v3(fmax(hi_p.x, p.x), fmax(hi_p.y, p.y), fmax(hi_p.z, p.z));
            }
        }
        b->bmin = v3_sub(lo_p, v3(b->r, b->r, b->r));
        b->bmax = v3_add(hi_p, v3(b->r, b->r, b->r));
        b->bc = v3_scale(v3_add(lo_p, hi_p), 0.5);
        double br = v3_len(v3_sub(hi_p, lo_p)) * 0.5 + b->r;
        b->br2 = br * br * (1.0 + 1e-12);
        b->pal = rt_ball_palette_of(b->number);
    }
}

vec3 rt_ball_albedo(const rt_ball *b, const rt_glyphs *g, vec3 d)
{
    return rt_ball_albedo_at(&b->pal, g, b->number, d);
}
