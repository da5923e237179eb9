/* render.h — the motion-blur ray tracer's public interface.
 *
 * render_scene() traces a scene whose balls are posed from their keyframes (scene_ball_pose
 * semantics: linear centre, slerped orientation, held outside the keys). Every camera sample gets
 * a time in [open + r, open + r + shutter), r the rolling shutter's offset of its row, drawn from
 * the shutter curve by the inverse CDF; shadow and reflection rays keep it. The result depends only on
 * the scene, the options and the seed — never on the thread count.
 */
#ifndef BREAKSHOT_RENDER_H
#define BREAKSHOT_RENDER_H

#include <stddef.h>
#include <stdint.h>

#include "breakshot/breakshot.h"
#include "scene.h"
#include "shutter.h"

/* The samplers (bs_sampler, the public header's) and their names (breakshot-render's --sampler,
 * the settings' `sampler`), X(constant, its number in breakshot.h, name); pinned in sampler.c.
 * stratified: jittered n x n pixel strata, time strata shuffled against them; sobol:
 * Owen-scrambled Sobol over (x, y, t) jointly; joint: n x n strata with time strata from a Latin
 * square, (x, y), (x, t), (y, t) all stratified (an orthogonal array). */
#define RENDER_SAMPLERS(X)                    \
    X(BS_SAMPLER_STRATIFIED, 0, "stratified") \
    X(BS_SAMPLER_SOBOL, 1, "sobol")           \
    X(BS_SAMPLER_JOINT, 2, "joint")

typedef struct {
    int width, height;     /* pixels */
    int spp;               /* samples per pixel */
    double open, shutter;  /* s */
    uint64_t seed;
    int threads;           /* 0: OpenMP's default */
    int coverage;          /* also compute per-ball coverage (the `cov.N` EXR channels) */
    /* optional: called with the fraction done (0..1], from one thread at a time, at most once per
     * whole percent and once with 1 at the end */
    void (*progress)(void *user, double fraction);
    void *progress_user;
    bs_sampler sampler;
    int no_culling;        /* test every object with every ray (for tests of the culling) */
    shutter_curve curve;   /* exposure weight over [0, shutter) (common/shutter.h); box by default */
    rolling_shutter rolling; /* row j opens r(j) / height x readout after open; readout 0: global */
    /* optional: polled before every tile (atomically); once non-zero the render stops and
     * render_scene returns ST_CANCELLED with no image */
    const int *cancel;
} render_opts;

/* Options from the scene's camera, seed 1, default threads, no extras. */
render_opts render_default_opts(const scene *s);

typedef struct {
    int width, height;
    float *rgb;        /* width*height*3 linear radiance, row-major from the top */
    int ncov;          /* number of coverage channels (0 unless asked for) */
    int cov_ball[SCENE_MAX_BALLS]; /* ball number of each coverage channel */
    float *cov;        /* width*height*ncov, fraction of camera samples hitting the ball first */
} render_image;

/* The largest image render_scene() makes, in pixels: 2^28 (16384 x 16384; 3.2 GB of linear RGB
 * floats before coverage). A fixed limit, the same on every machine: a larger request is bad
 * input, not a question of the host's memory. */
#define RENDER_MAX_PIXELS 268435456.0

/* Bytes render_scene() allocates for an image with these options and nballs balls: 12 per pixel
 * (linear RGB floats), 4 per pixel and ball with coverage, and 16 per 16 x 16 tile (four masks). */
double render_memory_bytes(const render_opts *o, int nballs);

/* Render; returns 0, or ST_INPUT (bad options or scene) or ST_NOMEM (common/status.h) with a
 * message in err, or ST_LIMIT past RENDER_MAX_PIXELS. The image's buffers are malloc'd. Nothing
 * is printed. */
int render_scene(const scene *s, const render_opts *o, render_image *img, char *err, size_t errlen);

void render_image_free(render_image *img);

#endif
