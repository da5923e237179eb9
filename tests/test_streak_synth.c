/* test_streak_synth.c — see test_streak_synth.h. */
#include "test_streak_synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "camera.h"
#include "testutil.h"

void synth_add_ball(scene *s, int number, int nkeys, const double *t, const double *x,
                    const double *y)
{
    scene_ball *b = tu_ball_add(s, number, nkeys);
    for (int i = 0; i < nkeys; i++) {
        b->keys[i].t = t[i];
        b->keys[i].p = v3(x[i], y[i], SCENE_BALL_RADIUS);
    }
}

void synth_seed_scene(scene *s)
{
    scene_defaults(s);
    tu_camera_look(s, v3(0, -1.1, 0.55), v3(0, 0.15, 0), 28.0, 450, 300);
    const double t0[2] = {0.0, 0.25}, x0[2] = {-0.5, -0.05715}, y0[2] = {0, 0};
    synth_add_ball(s, 0, 2, t0, x0, y0);
    const double t1[2] = {0.2, 1.3}, x1[2] = {0.0, 1.5}, y1[2] = {0, 0};
    synth_add_ball(s, 1, 2, t1, x1, y1);
    /* a loose cluster behind the line of the shot, y in [0.25, 0.55] */
    for (int n = 2; n <= 15; n++) {
        int k = n - 2;
        double t = 0.0, x = -0.35 + 0.1 * (k % 7), y = 0.25 + 0.15 * (k / 7) + 0.02 * (k % 2);
        synth_add_ball(s, n, 1, &t, &x, &y);
    }
}

/* xorshift, deterministic */
static unsigned next(unsigned *st)
{
    unsigned x = *st;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return *st = x;
}
static double uni(unsigned *st) { return (next(st) >> 8) * (1.0 / 16777216.0); }

void synth_coverage(const scene *s, double open, double shutter, int side, unsigned seed,
                    image_io_image *img)
{
    const scene_camera *c = &s->camera;
    camera_model cam = camera_make(c);
    image_io_alloc(img, c->width, c->height, 0, NULL, 0);
    for (int p = 0; p < 3 * c->width * c->height; p++) img->rgb[p] = 0.1f;
    float *cov[SCENE_MAX_BALLS];
    int box[SCENE_MAX_BALLS][4];
    for (int b = 0; b < s->nballs; b++) {
        char name[16];
        snprintf(name, sizeof name, "cov.%d", s->balls[b].number);
        cov[b] = image_io_add_channel(img, name);
        /* conservative pixel box of the ball over the shutter */
        double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
        for (int k = 0; k <= 256; k++) {
            vec3 P;
            quat q;
            scene_ball_pose(&s->balls[b], open + shutter * k / 256.0, &P, &q);
            double x = 0, y = 0;
            camera_project(&cam, P, &x, &y);
            double z = v3_dot(v3_sub(P, cam.eye), cam.forward);
            double r = 1.3 * cam.focal * s->balls[b].radius / (z - s->balls[b].radius) + 3.0;
            x0 = fmin(x0, x - r);
            x1 = fmax(x1, x + r);
            y0 = fmin(y0, y - r);
            y1 = fmax(y1, y + r);
        }
        box[b][0] = (int)fmax(0, floor(x0));
        box[b][1] = (int)fmax(0, floor(y0));
        box[b][2] = (int)fmin(c->width, ceil(x1));
        box[b][3] = (int)fmin(c->height, ceil(y1));
    }
    int n = side * side;
    int *perm = malloc((size_t)n * sizeof *perm);
    for (int j = 0; j < c->height; j++)
        for (int i = 0; i < c->width; i++) {
            int cand[SCENE_MAX_BALLS], nc = 0;
            for (int b = 0; b < s->nballs; b++)
                if (i >= box[b][0] && i < box[b][2] && j >= box[b][1] && j < box[b][3]) cand[nc++] = b;
            if (!nc) continue;
            unsigned st = seed * 2654435761u ^ (unsigned)(j * c->width + i) * 40503u ^ 0x9e3779b9u;
            if (!st) st = 1;
            for (int k = 0; k < 4; k++) next(&st);
            for (int k = 0; k < n; k++) perm[k] = k;
            for (int k = n - 1; k > 0; k--) {
                int r = (int)(next(&st) % (unsigned)(k + 1));
                int tmp = perm[k];
                perm[k] = perm[r];
                perm[r] = tmp;
            }
            int hits[SCENE_MAX_BALLS] = {0};
            for (int k = 0; k < n; k++) {
                double x = i + ((k % side) + uni(&st)) / side;
                double y = j + ((k / side) + uni(&st)) / side;
                double t = open + shutter * (perm[k] + uni(&st)) / n;
                vec3 d = camera_dir(&cam, x, y);
                double best = INFINITY;
                int who = -1;
                for (int q = 0; q < nc; q++) {
                    const scene_ball *bl = &s->balls[cand[q]];
                    vec3 P;
                    quat qq;
                    scene_ball_pose(bl, t, &P, &qq);
                    vec3 oc = v3_sub(cam.eye, P);
                    double a = v3_dot(d, d), hb = v3_dot(d, oc);
                    double cc = v3_dot(oc, oc) - bl->radius * bl->radius;
                    double disc = hb * hb - a * cc;
                    if (disc < 0) continue;
                    double sh = (-hb - sqrt(disc)) / a;
                    if (sh > 0 && sh < best) {
                        best = sh;
                        who = cand[q];
                    }
                }
                if (who >= 0) hits[who]++;
            }
            for (int q = 0; q < nc; q++)
                cov[cand[q]][j * c->width + i] = (float)hits[cand[q]] / (float)n;
        }
    free(perm);
}
