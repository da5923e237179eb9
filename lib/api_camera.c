/* api_camera.c — the camera's 8-bit side of the public API: developing a rendered image through
 * the scene camera's sensor (render/sensor.c) and writing videos (render/video.cpp). Kept apart
 * from api_render.c so that a program that only renders to float images does not pull in the
 * video encoder.
 */
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "api_internal.h"
#include "fileio.h"
#include "image_io.h"
#include "sensor.h"
#include "video.h"

#define MAX_PATHS 16 /* outputs of one call */

struct bs_video {
    video_writer *w;
    char *tmp;  /* the temporary file the encoder writes */
    char *path; /* where bs_video_close puts it */
    int width, height;
};

BS_API bs_develop_def bs_develop_def_default(const bs_scene *s)
{
    bs_develop_def d;
    memset(&d, 0, sizeof d);
    d.sensor = s && s->s.camera.sensor.enabled != 0; /* no scene: all zero */
    return d;
}

BS_API int bs_is_video_path(const char *path) { return path && video_is_video(path); }

BS_API bs_status bs_video_open(const char *path, double fps, int width, int height, bs_video **out, bs_error *err)
{
    BS_NEED(out, "bs_video_open", "out");
    *out = NULL;
    if (!path || !bs_is_video_path(path))
        return bs__fail(err, BS_ERR_INPUT, "%s: a video must end in .mp4 or .gif", path ? path : "(null)");
    if (!(fps > 0.0 && fps <= 1000.0))
        return bs__fail(err, BS_ERR_INPUT, "%s: %g frames per second: expected (0, 1000]", path, fps);
    if (width < 1 || height < 1 || width > 65536 || height > 65536)
        return bs__fail(err, BS_ERR_INPUT, "%s: frame size %dx%d: expected 1 to 65536", path, width, height);
    bs_video *v = calloc(1, sizeof *v);
    if (!v) return bs__fail(err, BS_ERR_NOMEM, "%s: out of memory", path);
    v->tmp = fileio_temp_name(path);
    v->path = strdup(path);
    if (!v->tmp || !v->path) {
        free(v->tmp);
        free(v->path);
        free(v);
        return bs__fail(err, BS_ERR_NOMEM, "%s: out of memory", path);
    }
    char msg[BS_ERROR_MAX] = "";
    int rc = fileio_check_writable(path, msg, sizeof msg);
    if (rc == 0) rc = video_open(v->tmp, fps, width, height, &v->w, msg, sizeof msg);
    if (rc != 0) {
        fileio_discard(v->tmp);
        free(v->tmp);
        free(v->path);
        free(v);
        return rc == ST_IO && !strncmp(msg, path, strlen(path)) ? bs__fail(err, BS_ERR_IO, "%s", msg)
                                                               : bs__fail(err, bs__from_code(rc), "%s: %s", path, msg);
    }
    v->width = width;
    v->height = height;
    *out = v;
    return bs__ok(err);
}

BS_API bs_status bs_video_close(bs_video *v, int commit, bs_error *err)
{
    if (!v) return bs__ok(err);
    char msg[BS_ERROR_MAX] = "";
    int rc = video_close(v->w, msg, sizeof msg) != 0 ? ST_IO : 0; /* an MP4 is read back whole first */
    if (rc == 0 && commit && fileio_commit(v->tmp, v->path, msg, sizeof msg) != 0) rc = ST_IO;
    if (rc != 0 || !commit) fileio_discard(v->tmp);
    bs_status st = rc ? bs__fail(err, BS_ERR_IO, "%s: %s", v->path, msg) : bs__ok(err);
    free(v->tmp);
    free(v->path);
    free(v);
    return st;
}

static int is_exr(const char *path) { return !strcasecmp(fileio_ext(path), "exr"); }

/* What the files of one developed frame are written from. */
typedef struct {
    image_io_image io, io_exr; /* the linear image, and the .exr's (the sensor's noisy one) */
    image_io_channel chans[BS_MAX_BALLS], chans_exr[BS_MAX_BALLS];
    const uint8_t *rgb8; /* the developed 8-bit frame */
    int w, h, quality;
    int eight; /* the 8-bit files come from rgb8 (a sensor or a quality), not from io */
} developed_ctx;

static int write_developed(void *ctx, int k, const char *tmp, char *why, size_t whylen)
{
    (void)k;
    const developed_ctx *c = ctx;
    if (is_exr(tmp)) return image_io_write_file(tmp, &c->io_exr, why, whylen);
    if (c->eight) return image_io_write8_file(tmp, c->w, c->h, c->rgb8, c->quality, why, whylen);
    return image_io_write_file(tmp, &c->io, why, whylen);
}

BS_API bs_status bs_image_write_developed(const bs_scene *s, const bs_develop_def *def, double frame_time,
                                          const char *const *paths, int n, const bs_image *img, bs_video *video,
                                          bs_error *err)
{
    BS_NEED(s, "bs_image_write_developed", "the scene");
    const bs_develop_def d = def ? *def : bs_develop_def_default(s);
    if (n < 0 || (n > 0 && !paths)) return bs__fail(err, BS_ERR_INPUT, "bs_image_write_developed: no path");
    if (n > MAX_PATHS) return bs__fail(err, BS_ERR_INPUT, "bs_image_write_developed: more than %d paths", MAX_PATHS);
    for (int i = 0; i < n; i++)
        if (!paths[i]) return bs__fail(err, BS_ERR_INPUT, "bs_image_write_developed: path %d is NULL", i);
    if (bs__image_check(img, "bs_image_write_developed", err) != BS_OK) return BS_ERR_INPUT;
    if (video && (video->width != img->width || video->height != img->height))
        return bs__fail(err, BS_ERR_INPUT, "%s: a %dx%d frame cannot go into a video of %dx%d frames", video->path,
                        img->width, img->height, video->width, video->height);
    if (d.quality < 0 || d.quality > 100)
        return bs__fail(err, BS_ERR_INPUT, "JPEG quality %d: expected 1 to 100", d.quality);
    const scene_sensor *sensor = d.sensor && s->s.camera.sensor.enabled ? &s->s.camera.sensor : NULL;
    int quality = d.quality ? d.quality : sensor ? s->s.camera.sensor.quality : 0;
    /* the plain path: no sensor, no quality, no video */
    if (!sensor && !quality && !video) {
        int nf = 0;
        const char *files[MAX_PATHS];
        for (int i = 0; i < n; i++)
            if (!bs_is_video_path(paths[i])) files[nf++] = paths[i];
        return nf ? bs_image_write_all(files, nf, img, err) : bs__ok(err);
    }
    const size_t nval = (size_t)img->width * (size_t)img->height * 3;
    uint8_t *rgb8 = malloc(nval);
    float *sensed = sensor && d.sensor_exr ? malloc(nval * sizeof *sensed) : NULL;
    if (!rgb8 || (sensor && d.sensor_exr && !sensed)) {
        free(rgb8);
        free(sensed);
        return bs__fail(err, BS_ERR_NOMEM, "out of memory");
    }
    uint64_t key;
    memcpy(&key, &frame_time, sizeof key); /* frames differ by their opening time */
    if (sensor)
        sensor_develop(sensor, img->rgb, img->width, img->height, key, rgb8, sensed);
    else
        sensor_plain8(img->rgb, img->width, img->height, rgb8);
    char msg[BS_ERROR_MAX] = "";
    if (video && video_frame(video->w, rgb8, msg, sizeof msg) != 0) {
        free(rgb8);
        free(sensed);
        return bs__fail(err, BS_ERR_IO, "%s: %s", video->path, msg);
    }
    bs_image exr = *img;
    if (sensed) exr.rgb = sensed;
    developed_ctx c = {.rgb8 = rgb8, .w = img->width, .h = img->height, .quality = quality ? quality : 95,
                       .eight = sensor || quality};
    float *planes = NULL, *planes_exr = NULL;
    if (bs__to_image_io(img, 0, &c.io, c.chans, &planes) != 0 ||
        bs__to_image_io(&exr, 1, &c.io_exr, c.chans_exr, &planes_exr) != 0) {
        free(rgb8);
        free(sensed);
        free(planes_exr);
        return bs__fail(err, BS_ERR_NOMEM, "out of memory");
    }
    /* every file through one temporary each, committed together or none (fileio_write_all) */
    const char *names[MAX_PATHS];
    int nf = 0;
    for (int i = 0; i < n; i++)
        if (!bs_is_video_path(paths[i])) names[nf++] = paths[i]; /* a video is committed on close */
    int rc = nf ? fileio_write_all(names, nf, write_developed, &c, msg, sizeof msg) : 0;
    free(rgb8);
    free(sensed);
    free(planes);
    free(planes_exr);
    return rc ? bs__fail(err, bs__from_code(rc), "%s", msg) : bs__ok(err);
}

