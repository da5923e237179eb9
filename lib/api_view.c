/* api_view.c — the public API's camera (bs_camera): the scene's resolved camera as the renderer
 * uses it, its projection and its rolling shutter's clock. Every number here comes from
 * common/camera.h and common/shutter.h, the definitions the renderer and the streak analyser
 * use, so that a point projected through this API lands where the renderer draws it.
 */
#include <math.h>
#include <string.h>

#include "api_internal.h"
#include "camera.h"
#include "render.h"
#include "scene.h"
#include "shutter.h"

/* The camera_model of c: the one common/camera.h makes for the renderer. */
static camera_model model_of(const bs_camera *c)
{
    scene_camera sc;
    memset(&sc, 0, sizeof sc);
    sc.eye = v3(c->eye[0], c->eye[1], c->eye[2]);
    sc.look_at = v3(c->look_at[0], c->look_at[1], c->look_at[2]);
    sc.up = v3(c->up[0], c->up[1], c->up[2]);
    sc.fov = c->fov;
    sc.width = c->width;
    sc.height = c->height;
    return camera_make(&sc);
}

static rolling_shutter rolling_of(const bs_camera *c)
{
    rolling_shutter r;
    r.readout = c->readout;
    /* a caller's camera: any other number reads top to bottom */
    r.direction = c->readout_direction == BS_READOUT_BOTTOM_TO_TOP ? BS_READOUT_BOTTOM_TO_TOP : BS_READOUT_TOP_TO_BOTTOM;
    return r;
}

BS_API bs_status bs_camera_get(const bs_scene *h, const bs_render_def *def, bs_camera *out, bs_error *err)
{
    if (!out) return bs__fail(err, BS_ERR_INPUT, "bs_camera_get: no camera to fill");
    memset(out, 0, sizeof *out);
    if (!h) return bs__fail(err, BS_ERR_INPUT, "bs_camera_get: no scene");
    const char *name = h->s.path ? h->s.path : "scene";
    const bs_render_def d = def ? *def : bs_render_def_default(h);
    if (d.width < 1 || d.width > 65536 || d.height < 1 || d.height > 65536)
        return bs__fail(err, BS_ERR_INPUT, "%s: image size %dx%d: width and height must be 1 to 65536", name, d.width,
                        d.height);
    if (!isfinite(d.open)) return bs__fail(err, BS_ERR_INPUT, "%s: the shutter open time is not finite", name);
    if (!(d.shutter >= 0.0 && isfinite(d.shutter)))
        return bs__fail(err, BS_ERR_INPUT, "%s: the shutter %g s is not a length of time >= 0", name, d.shutter);
    if (!(d.readout >= 0.0 && d.readout <= 1.0))
        return bs__fail(err, BS_ERR_INPUT, "%s: the rolling shutter readout %g s is not a time in [0, 1] s", name,
                        d.readout);
    const scene_camera *sc = &h->s.camera;
    out->preset = sc->preset;
    const vec3 *src[3] = {&sc->eye, &sc->look_at, &sc->up};
    double *dst[3] = {out->eye, out->look_at, out->up};
    for (int k = 0; k < 3; k++) {
        dst[k][0] = src[k]->x;
        dst[k][1] = src[k]->y;
        dst[k][2] = src[k]->z;
    }
    out->fov = sc->fov;
    out->fov_deg = sc->fov * (180.0 / PI);
    out->width = d.width;
    out->height = d.height;
    const camera_model m = model_of(out);
    const vec3 axes[3] = {m.right, m.down, m.forward};
    for (int r = 0; r < 3; r++) {
        out->R[r][0] = axes[r].x;
        out->R[r][1] = axes[r].y;
        out->R[r][2] = axes[r].z;
        out->t[r] = -v3_dot(axes[r], m.eye);
    }
    out->K[0][0] = out->K[1][1] = m.focal;
    out->K[0][2] = m.cx;
    out->K[1][2] = m.cy;
    out->K[2][2] = 1.0;
    out->shutter_open = d.open;
    out->shutter = d.shutter;
    out->fps = sc->fps;
    out->shutter_angle_deg = sc->shutter_angle;
    out->curve = sc->curve.kind;
    out->curve_open = sc->curve.ramp_open;
    out->curve_close = sc->curve.ramp_close;
    out->curve_npoints = sc->curve.npoints;
    for (int k = 0; k < sc->curve.npoints && k < SHUTTER_MAX_POINTS; k++) {
        out->curve_t[k] = sc->curve.t[k];
        out->curve_w[k] = sc->curve.w[k];
    }
    out->readout = d.readout;
    out->readout_direction = sc->rolling.direction;
    return bs__ok(err);
}

BS_API int bs_camera_project(const bs_camera *c, const double point[3], double pixel[2], double *depth)
{
    double x = (double)NAN, y = (double)NAN, z = (double)NAN;
    int front = 0;
    if (c && point) {
        const camera_model m = model_of(c);
        const vec3 p = v3(point[0], point[1], point[2]);
        z = v3_dot(v3_sub(p, m.eye), m.forward);
        front = camera_project(&m, p, &x, &y);
        if (!front) x = y = (double)NAN;
    }
    if (pixel) {
        pixel[0] = x;
        pixel[1] = y;
    }
    if (depth) *depth = z;
    return front;
}

BS_API double bs_camera_row_time(const bs_camera *c, int row)
{
    if (!c || row < 0 || row >= c->height) return (double)NAN;
    const rolling_shutter r = rolling_of(c);
    return c->shutter_open + rolling_row_offset(&r, row, c->height);
}

BS_API bs_status bs_camera_ball_pixel(const bs_camera *c, const bs_scene *h, const bs_traj *tr, int number,
                                      double tau, double pixel[2], double *depth, double *world_t, bs_error *err)
{
    if (pixel) pixel[0] = pixel[1] = (double)NAN;
    if (depth) *depth = (double)NAN;
    if (world_t) *world_t = (double)NAN;
    if (!c || !h) return bs__fail(err, BS_ERR_INPUT, "bs_camera_ball_pixel: no camera or no scene");
    if (!isfinite(tau)) return bs__fail(err, BS_ERR_INPUT, "bs_camera_ball_pixel: the instant %g s is not finite", tau);
    scene s;
    if (bs__posed_scene(h, tr, &s, err) != 0) return err ? err->status : BS_ERR_INPUT;
    int i = scene_find_ball(&s, number);
    if (i < 0) return bs__fail(err, BS_ERR_INPUT, "the scene has no ball %d", number);
    const camera_model m = model_of(c);
    const rolling_shutter r = rolling_of(c);
    double ra, rb;
    rolling_line(&r, c->height, &ra, &rb);
    const double w = camera_ball_time(&m, ra, rb, &s.balls[i], c->shutter_open + tau);
    vec3 p;
    quat q;
    scene_ball_pose(&s.balls[i], w, &p, &q);
    double px[2], z;
    const double pt[3] = {p.x, p.y, p.z};
    if (!bs_camera_project(c, pt, px, &z))
        return bs__fail(err, BS_ERR_INPUT, "ball %d is not in front of the camera at t = %g s", number, w);
    if (pixel) pixel[0] = px[0], pixel[1] = px[1];
    if (depth) *depth = z;
    if (world_t) *world_t = w;
    return bs__ok(err);
}

/* ---- the names of the camera's and the renderer's enumerations, from their one tables
 * (SCENE_PRESETS in scene.h, SHUTTER_CURVES and SHUTTER_DIRECTIONS in shutter.h, RENDER_SAMPLERS
 * in render.h) ---- */

#define BS_NAME_CASE_(c, n, name) \
    case c: return name;

BS_API const char *bs_camera_preset_name(bs_camera_preset p)
{
    switch (p) { SCENE_PRESETS(BS_NAME_CASE_) }
    return NULL;
}

BS_API const char *bs_shutter_curve_name(bs_shutter_curve c)
{
    switch (c) { SHUTTER_CURVES(BS_NAME_CASE_) }
    return NULL;
}

BS_API const char *bs_readout_direction_name(bs_readout_direction d)
{
    switch (d) { SHUTTER_DIRECTIONS(BS_NAME_CASE_) }
    return NULL;
}

BS_API const char *bs_sampler_name(bs_sampler s)
{
    switch (s) { RENDER_SAMPLERS(BS_NAME_CASE_) }
    return NULL;
}
