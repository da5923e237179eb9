/* api_render.c — the public C API's images (through OpenImageIO, common/image_io.h) and the
 * renderer (render/render.h). See api.c for the conventions.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "api_internal.h"
#include "image_io.h"
#include "render.h"

/* ---- images ------------------------------------------------------------------------------------ */

BS_API void bs_image_free(bs_image *img)
{
    if (!img) return;
    free(img->rgb);
    free(img->cov);
    memset(img, 0, sizeof *img);
}

bs_status bs__image_check(const bs_image *img, const char *name, bs_error *err)
{
    if (!img || !img->rgb || img->width < 1 || img->height < 1 || img->ncov < 0 || img->ncov > BS_MAX_BALLS ||
        (img->ncov > 0 && !img->cov))
        return bs__fail(err, BS_ERR_INPUT, "%s: not an image (no pixels)", name);
    for (int k = 0; k < img->ncov; k++) {
        int dup = 0;
        for (int j = 0; j < k; j++) dup |= img->cov_ball[j] == img->cov_ball[k];
        if (img->cov_ball[k] < 0 || img->cov_ball[k] >= BS_MAX_BALLS || dup)
            return bs__fail(err, BS_ERR_INPUT, "%s: coverage channel %d is of ball %d: expected distinct ball numbers 0-15",
                            name, k, img->cov_ball[k]);
    }
    return BS_OK;
}

int bs__to_image_io(const bs_image *img, int with_cov, image_io_image *io, image_io_channel *chans, float **planes)
{
    memset(io, 0, sizeof *io);
    *planes = NULL;
    io->width = img->width;
    io->height = img->height;
    io->rgb = img->rgb;
    io->lossy = img->lossy != 0;
    if (!with_cov || img->ncov == 0) return 0;
    /* views into the caller's interleaved coverage (a stride of ncov values): no copy */
    for (int k = 0; k < img->ncov; k++) {
        snprintf(chans[k].name, sizeof chans[k].name, "cov.%d", img->cov_ball[k]);
        chans[k].data = img->cov + k;
        chans[k].stride = (size_t)img->ncov;
    }
    io->nextra = img->ncov;
    io->extra = chans;
    return 0;
}

BS_API bs_status bs_image_write_all(const char *const *paths, int n, const bs_image *img, bs_error *err)
{
    if (n < 1 || !paths) return bs__fail(err, BS_ERR_INPUT, "bs_image_write_all: no path");
    for (int i = 0; i < n; i++)
        if (!paths[i]) return bs__fail(err, BS_ERR_INPUT, "bs_image_write_all: path %d is NULL", i);
    if (bs__image_check(img, paths[0], err) != BS_OK) return BS_ERR_INPUT;
    image_io_image io;
    image_io_channel chans[BS_MAX_BALLS];
    float *planes;
    if (bs__to_image_io(img, 1, &io, chans, &planes) != 0)
        return bs__fail(err, BS_ERR_NOMEM, "%s: out of memory", paths[0]);
    char msg[BS_ERROR_MAX] = "";
    int rc = image_io_write_all(paths, n, &io, msg, sizeof msg);
    free(planes);
    return rc ? bs__fail_code(err, rc, msg) : bs__ok(err);
}

BS_API bs_status bs_image_write(const char *path, const bs_image *img, bs_error *err)
{
    const char *paths[1] = {path};
    return bs_image_write_all(paths, 1, img, err);
}

BS_API bs_status bs_image_read(const char *path, bs_image *img, bs_error *err)
{
    BS_NEED(img, "bs_image_read", "img");
    memset(img, 0, sizeof *img);
    if (!path) return bs__fail(err, BS_ERR_INPUT, "bs_image_read: no path");
    image_io_image io;
    char msg[BS_ERROR_MAX] = "";
    /* RGB and the cov.* channels only, the coverage already interleaved in ball order (natural order of
     * the names) in one block that becomes img->cov; every channel's values checked finite */
    int rc = image_io_read_interleaved(path, "cov.", &io, msg, sizeof msg);
    if (rc != 0) return bs__fail_code(err, rc, msg);
    /* the names checked in the order an OpenEXR file keeps them (by name), as before the channels
     * were read side by side: the first bad one is the one named */
    const int nord = io.nextra;
    int *order = nord ? malloc((size_t)nord * sizeof *order) : NULL;
    if (nord && !order) {
        image_io_free(&io);
        return bs__fail(err, BS_ERR_NOMEM, "%s: out of memory", path);
    }
    for (int i = 0; i < nord; i++) { /* insertion by strcmp (a few channels) */
        int j = i;
        for (; j > 0 && strcmp(io.extra[order[j - 1]].name, io.extra[i].name) > 0; j--) order[j] = order[j - 1];
        order[j] = i;
    }
    long nums[BS_MAX_BALLS + 1];
    for (int j = 0; j < nord; j++) {
        const char *nm = io.extra[order[j]].name;
        char *end;
        long num = strtol(nm + 4, &end, 10);
        int dup = 0;
        for (int k = 0; k < j; k++) dup |= nums[k] == num;
        if (end == nm + 4 || *end || num < 0 || num >= BS_MAX_BALLS || dup) {
            free(order);
            image_io_free(&io);
            return bs__fail(err, BS_ERR_INPUT, "%s: channel '%s' names no ball (cov.N with N a ball number 0-15)", path, nm);
        }
        nums[j] = num; /* j < 16 here: a 17th valid name repeats one of 16 ball numbers */
    }
    free(order);
    const int ncov = io.nextra;
    int idx[BS_MAX_BALLS];
    for (int k = 0; k < ncov; k++) { /* by ball number; the natural order of the names is that already */
        const int num = (int)strtol(io.extra[k].name + 4, NULL, 10);
        int j = k;
        for (; j > 0 && img->cov_ball[j - 1] > num; j--) img->cov_ball[j] = img->cov_ball[j - 1], idx[j] = idx[j - 1];
        img->cov_ball[j] = num;
        idx[j] = k;
    }
    int in_order = 1;
    for (int k = 0; k < ncov; k++) in_order &= idx[k] == k;
    const size_t npix = (size_t)io.width * (size_t)io.height;
    img->width = io.width;
    img->height = io.height;
    img->lossy = io.lossy;
    img->rgb = io.rgb; /* taken over: malloc'd by image_io */
    io.rgb = NULL;
    if (ncov && in_order) { /* the block is bs_image's coverage as it is: taken over */
        img->cov = io.extra_block;
        io.extra_block = NULL;
        io.nextra = 0;
    } else if (ncov) { /* a name such as cov.+3 that natural order puts elsewhere: reordered */
        img->cov = malloc(npix * (size_t)ncov * sizeof *img->cov);
        if (!img->cov) {
            image_io_free(&io);
            bs_image_free(img);
            return bs__fail(err, BS_ERR_NOMEM, "%s: out of memory", path);
        }
        for (size_t p = 0; p < npix; p++)
            for (int k = 0; k < ncov; k++) img->cov[p * (size_t)ncov + (size_t)k] = image_io_value(&io.extra[idx[k]], p);
    }
    img->ncov = ncov;
    image_io_free(&io);
    return bs__ok(err);
}

/* ---- rendering --------------------------------------------------------------------------------- */

BS_API bs_render_def bs_render_def_default(const bs_scene *h)
{
    bs_render_def d;
    memset(&d, 0, sizeof d);
    if (!h) return d; /* no scene: all zero (bs_render refuses its size) */
    render_opts o = render_default_opts(&h->s);
    d.width = o.width;
    d.height = o.height;
    d.spp = o.spp;
    d.open = o.open;
    d.shutter = o.shutter;
    d.seed = o.seed;
    d.threads = 0;
    d.sampler = BS_SAMPLER_STRATIFIED;
    d.readout = o.rolling.readout;
    return d;
}

/* Does ball b's centre move at some time in [t0, t1]? The centre is piecewise linear between
 * keys and held outside them, so comparing it at t0, at t1 and at every key strictly between is
 * exact. */
static int ball_moves(const scene_ball *b, double t0, double t1)
{
    vec3 p0, p;
    quat q;
    scene_ball_pose(b, t0, &p0, &q);
    for (int k = -1; k < b->nkeys; k++) {
        double t = k < 0 ? t1 : b->keys[k].t;
        if (k >= 0 && !(t > t0 && t < t1)) continue;
        scene_ball_pose(b, t, &p, &q);
        if (p.x != p0.x || p.y != p0.y || p.z != p0.z) return 1;
    }
    return 0;
}

typedef struct {
    bs_progress_fn fn;
    void *user;
} progress_ctx;

static void on_progress(void *user, double fraction)
{
    const progress_ctx *c = user;
    c->fn(c->user, "render", fraction);
}

BS_API bs_status bs_render(const bs_scene *h, const bs_render_def *def, bs_image *img, bs_error *err)
{
    BS_NEED(img, "bs_render", "img");
    memset(img, 0, sizeof *img);
    BS_NEED(h, "bs_render", "the scene");
    const char *name = h->s.path ? h->s.path : "scene";
    bs_render_def d = def ? *def : bs_render_def_default(h);
    /* the scene file's limits (common/scene.h, docs/scene-format.md), not wider ones */
    if (d.width < 1 || d.width > SCENE_MAX_SIZE || d.height < 1 || d.height > SCENE_MAX_SIZE)
        return bs__fail(err, BS_ERR_INPUT, "%s: image size %dx%d: width and height must be 1 to %d", name, d.width,
                        d.height, SCENE_MAX_SIZE);
    if (d.spp < 1 || d.spp > SCENE_MAX_SPP)
        return bs__fail(err, BS_ERR_INPUT, "%s: %d samples per pixel: expected 1 to %d", name, d.spp, SCENE_MAX_SPP);
    if (!(fabs(d.open) <= SCENE_MAX_TIME))
        return bs__fail(err, BS_ERR_INPUT, "%s: the shutter open time %g s is not a time within +-%g s", name, d.open,
                        SCENE_MAX_TIME);
    if (!(d.shutter >= 0.0 && d.shutter <= SCENE_MAX_TIME))
        return bs__fail(err, BS_ERR_INPUT, "%s: the shutter %g s is not a length of time in [0, %g] s", name, d.shutter,
                        SCENE_MAX_TIME);
    if (d.threads < 0 || d.threads > 1024)
        return bs__fail(err, BS_ERR_INPUT, "%s: %d threads: expected 0 (all cores) to 1024", name, d.threads);
    if (d.sampler != BS_SAMPLER_STRATIFIED && d.sampler != BS_SAMPLER_SOBOL && d.sampler != BS_SAMPLER_JOINT)
        return bs__fail(err, BS_ERR_INPUT, "%s: sampler %d is not a bs_sampler", name, (int)d.sampler);
    if (!(d.readout >= 0.0 && d.readout <= 1.0))
        return bs__fail(err, BS_ERR_INPUT, "%s: the rolling shutter readout %g s is not a time in [0, 1] s", name,
                        d.readout);
    {
        shutter_map m; /* the scene's shutter curve must fit in this exposure */
        char cmsg[BS_ERROR_MAX] = "";
        if (shutter_map_make(&h->s.camera.curve, d.shutter, &m, cmsg, sizeof cmsg) != 0)
            return bs__fail(err, BS_ERR_INPUT, "%s: %s", name, cmsg);
    }
    scene s;
    if (bs__posed_scene(h, d.traj, &s, err) != 0) return err ? err->status : BS_ERR_INPUT;
    render_opts o = render_default_opts(&s);
    o.width = d.width;
    o.height = d.height;
    o.spp = d.spp;
    o.open = d.open;
    o.shutter = d.shutter;
    o.seed = d.seed;
    o.threads = d.threads;
    o.coverage = d.coverage != 0;
    o.sampler = d.sampler;
    o.rolling.readout = d.readout;
    o.cancel = d.cancel;
    progress_ctx pc = {d.progress, d.progress_user};
    if (d.progress) {
        o.progress = on_progress;
        o.progress_user = &pc;
    }
    if ((double)o.width * (double)o.height > RENDER_MAX_PIXELS) /* a documented limit, not the host's RAM */
        return bs__fail(err, BS_ERR_LIMIT, "a %dx%d image has more than the %.0f pixels (16384x16384) the renderer makes",
                        o.width, o.height, RENDER_MAX_PIXELS);
    double need = render_memory_bytes(&o, s.nballs) * (o.coverage ? 2.0 : 1.0); /* + a file's planes */
    double have = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
    if (have > 0 && need > 0.8 * have)
        return bs__fail(err, BS_ERR_LIMIT, "a %dx%d image needs %.1f GB, more than this machine's memory (%.1f GB)",
                        o.width, o.height, need / 1e9, have / 1e9);
    int left[BS_MAX_BALLS], nleft = 0;
    if (d.clean_plate) { /* a shallow copy without the balls that move while the shutter is open */
        scene plate = s;
        plate.nballs = 0;
        for (int i = 0; i < s.nballs; i++) {
            if (ball_moves(&s.balls[i], o.open, o.open + o.shutter + o.rolling.readout)) /* every row's window */
                left[nleft++] = s.balls[i].number;
            else
                plate.balls[plate.nballs++] = s.balls[i];
        }
        s = plate;
    }
    render_image ri;
    char msg[BS_ERROR_MAX] = "";
    int rc = render_scene(&s, &o, &ri, msg, sizeof msg);
    if (rc != 0) return bs__fail_code(err, rc, msg);
    img->width = ri.width;
    img->height = ri.height;
    img->rgb = ri.rgb;
    img->ncov = ri.ncov;
    for (int k = 0; k < ri.ncov; k++) img->cov_ball[k] = ri.cov_ball[k];
    img->cov = ri.cov;
    img->nleft_out = nleft;
    for (int k = 0; k < nleft; k++) img->left_out[k] = left[k];
    return bs__ok(err);
}
