/* presets.c — camera framings computed from the table's geometry (camera.preset).
 *
 * Each preset places the eye and the point looked at from the table's size (and the rack's spot),
 * then picks the narrowest vertical field of view that still holds every point the framing must
 * show — the corners of the rails, or the rack and its approach — with a margin, for the
 * camera's own aspect ratio. A point p seen from the eye at camera coordinates (X right, Y down,
 * Z forward) is inside the image when |Y| / Z <= tan(fov / 2) and |X| / Z <= aspect tan(fov / 2).
 * The broadcast framing is then centred on the table (the view turned to the middle of the
 * table's extent in the image). What the scene gives explicitly (eye, look_at, up, fov) is kept.
 *
 *   broadcast  high behind the near long rail, looking across and down at about 50 degrees: the
 *              wide master shot of televised pool, the whole table with the long axis across the
 *              frame, every ball at a similar size;
 *   overhead   straight down over the centre, the long axis across the frame;
 *   player     behind the head rail at the eye height of a player bent over the cue (0.7 m),
 *              down the long axis, from the head string to the foot rail;
 *   rack       a close-up of the rack from the side and above, wide enough to show the last
 *              0.35 m of the cue ball's approach from the head end (it comes in from the left).
 */
#include <math.h>

#include "scene.h"

/* tan(fov/2) needed to hold the points seen from eye towards look_at, with a margin. */
static double fit_tan(const scene_camera *cam, const vec3 *pts, int n, double margin)
{
    vec3 f = v3_norm(v3_sub(cam->look_at, cam->eye));
    vec3 r = v3_norm(v3_cross(f, cam->up));
    vec3 d = v3_cross(f, r);
    double aspect = (double)cam->width / (double)cam->height, need = 1e-3;
    for (int i = 0; i < n; i++) {
        vec3 w = v3_sub(pts[i], cam->eye);
        double z = v3_dot(w, f);
        if (!(z > 1e-6)) continue;
        need = fmax(need, fabs(v3_dot(w, d)) / z);
        need = fmax(need, fabs(v3_dot(w, r)) / (z * aspect));
    }
    return need * (1.0 + margin);
}

/* Turn the camera towards the middle of the points' extent on the image (a few fixed-point
 * steps: the extent's centre in tangent coordinates becomes the new viewing direction). */
static void centre_on(scene_camera *cam, const vec3 *pts, int n)
{
    for (int it = 0; it < 6; it++) {
        vec3 f = v3_norm(v3_sub(cam->look_at, cam->eye));
        vec3 r = v3_norm(v3_cross(f, cam->up));
        vec3 d = v3_cross(f, r);
        double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
        for (int i = 0; i < n; i++) {
            vec3 w = v3_sub(pts[i], cam->eye);
            double z = v3_dot(w, f);
            if (!(z > 1e-6)) return;
            double x = v3_dot(w, r) / z, y = v3_dot(w, d) / z;
            x0 = fmin(x0, x);
            x1 = fmax(x1, x);
            y0 = fmin(y0, y);
            y1 = fmax(y1, y);
        }
        double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
        double dist = v3_len(v3_sub(cam->look_at, cam->eye));
        vec3 nd = v3_norm(v3_add(f, v3_add(v3_scale(r, cx), v3_scale(d, cy))));
        cam->look_at = v3_add(cam->eye, v3_scale(nd, dist));
    }
}

void scene_apply_preset(scene *s)
{
    scene_camera *cam = &s->camera;
    if (cam->preset == BS_PRESET_NONE) return;
    const scene_table *t = &s->table;
    double L2 = 0.5 * t->length, W2 = 0.5 * t->width;
    double rim = t->kind == SCENE_TABLE_POOL ? t->cushion_width + t->rail_width : 0.0;
    double X = L2 + rim, Y = W2 + rim, top = t->kind == SCENE_TABLE_POOL ? 1.2 * t->cushion_height : 0.0;
    double spot_x = s->rack.kind != SCENE_RACK_NONE ? s->rack.spot_x : 0.5 * L2;
    double spot_y = s->rack.kind != SCENE_RACK_NONE ? s->rack.spot_y : 0.0;
    vec3 eye = cam->eye, look = cam->look_at, up = v3(0, 0, 1);
    vec3 pts[8];
    int n = 0;
    double margin = 0.04;
    switch (cam->preset) {
    case BS_PRESET_BROADCAST:
        eye = v3(0.0, -(Y + 1.55), 2.15);
        look = v3(0.0, -0.04 * Y, 0.0);
        for (int k = 0; k < 4; k++) pts[n++] = v3(k & 1 ? X : -X, k & 2 ? Y : -Y, top);
        break;
    case BS_PRESET_OVERHEAD:
        eye = v3(0.0, 0.0, 3.2);
        look = v3(0.0, 0.0, 0.0);
        up = v3(0.0, 1.0, 0.0);
        for (int k = 0; k < 4; k++) pts[n++] = v3(k & 1 ? X : -X, k & 2 ? Y : -Y, top);
        break;
    case BS_PRESET_PLAYER:
        eye = v3(-(X + 0.25), 0.0, 0.70);
        look = v3(0.3 * L2, 0.0, 0.0);
        pts[n++] = v3(X, Y, top);
        pts[n++] = v3(X, -Y, top);
        pts[n++] = v3(-0.5 * L2, 0.6 * W2, 0.0);
        pts[n++] = v3(-0.5 * L2, -0.6 * W2, 0.0);
        margin = 0.02;
        break;
    case BS_PRESET_RACK: {
        double cx = spot_x + 0.06;
        eye = v3(cx, spot_y - 0.95, 0.62);
        look = v3(cx, spot_y, 0.0);
        double R = SCENE_BALL_RADIUS;
        pts[n++] = v3(spot_x - 0.35, spot_y, R);          /* the cue ball's approach */
        pts[n++] = v3(spot_x + 0.30, spot_y + 0.16, R);   /* the back row of the rack */
        pts[n++] = v3(spot_x + 0.30, spot_y - 0.16, R);
        pts[n++] = v3(spot_x - 0.35, spot_y - 0.10, 0.0);
        margin = 0.02;
        break;
    }
    case BS_PRESET_NONE: return;
    }
    if (!cam->eye_given) cam->eye = eye;
    if (!cam->up_given) cam->up = up;
    if (!cam->look_at_given) {
        cam->look_at = look;
        if (cam->preset == BS_PRESET_BROADCAST) centre_on(cam, pts, n);
    }
    if (!cam->fov_given) {
        double tn = fit_tan(cam, pts, n, margin);
        cam->fov = 2.0 * atan(tn);
        if (cam->fov > 2.6) cam->fov = 2.6;
    }
}
