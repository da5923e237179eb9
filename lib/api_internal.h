/* api_internal.h — what the two halves of the public API (api.c, api_streak.cpp) share: the
 * handles' layouts and the error helpers. Not installed.
 */
#ifndef BREAKSHOT_API_INTERNAL_H
#define BREAKSHOT_API_INTERNAL_H

#include <stdarg.h>

#include "breakshot/breakshot.h"
#include "image_io.h"
#include "scene.h"
#include "status.h"
#include "traj.h"

#ifdef __cplusplus
extern "C" {
#endif

struct bs_scene {
    scene s;
};

struct bs_traj {
    traj t;
    char *name; /* for messages: the file or the scene it was simulated from */
};

bs_status bs__ok(bs_error *err);
/* The contract for pointers (include/breakshot/breakshot.h): a NULL where a function needs a
 * pointer is BS_ERR_INPUT with a message naming the function and the argument, never a crash. */
#define BS_NEED(p, fn, what)                                                                   \
    do {                                                                                       \
        if (!(p)) return bs__fail(err, BS_ERR_INPUT, "%s: %s is NULL", fn, what);              \
    } while (0)
bs_status bs__fail(bs_error *err, bs_status st, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* A module's status code (common/status.h) as a bs_status, and a failure with its message. */
bs_status bs__from_code(int code);
bs_status bs__fail_code(bs_error *err, int code, const char *msg);

/* The scene posed from t (the scene itself when t is NULL), shallow (scene_pose semantics);
 * 0 or a status code with err filled. */
int bs__posed_scene(const bs_scene *s, const bs_traj *t, scene *out, bs_error *err);

/* Is img an image the library writes and reads back: pixels, a size, 0..BS_MAX_BALLS coverage
 * channels of distinct ball numbers 0..15 (bs_image_read refuses any other cov.N)? BS_OK, or
 * BS_ERR_INPUT with "NAME: ..." in err. */
bs_status bs__image_check(const bs_image *img, const char *name, bs_error *err);

/* A bs_image as an image_io_image over the same RGB buffer; with with_cov the coverage is copied
 * into planes (*planes, caller frees) named cov.N in chans (room for BS_MAX_BALLS). */
int bs__to_image_io(const bs_image *img, int with_cov, image_io_image *io, image_io_channel *chans, float **planes);

#ifdef __cplusplus
}
#endif

#endif
