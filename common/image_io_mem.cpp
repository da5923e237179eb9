/* image_io_mem.cpp — the half of common/image_io.h that needs no image library: images in memory
 * (alloc, extra planes, free), the sRGB curve, and the atomic writes (image_io_write,
 * image_io_write_all: a temporary sibling per file through common/fileio.h, filled by
 * image_io_write_file). Kept apart from image_io.cpp (OpenImageIO) so that a program can make and
 * free images, and own the temporary files of a write, without loading OpenImageIO: the programs
 * and libbreakshot.so reach image_io.cpp through the media module (lib/media/).
 */
#include "image_io.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <string>

extern "C" {
#include "fileio.h"
#include "srgb.h"
#include "status.h"
}

namespace {

void set_err(char *err, size_t errlen, const std::string &msg)
{
    if (err && errlen) snprintf(err, errlen, "%s", msg.c_str());
}

} // namespace

extern "C" float image_io_srgb_to_linear(float v) { return (float)srgb_decode((double)v); }

extern "C" float image_io_linear_to_srgb(float v) { return (float)srgb_encode((double)v); }

extern "C" int image_io_alloc(image_io_image *img, int width, int height, int with_alpha,
                              char *err, size_t errlen)
{
    memset(img, 0, sizeof *img);
    if (width <= 0 || height <= 0 || (size_t)width * (size_t)height > ((size_t)1 << 31)) {
        set_err(err, errlen, "image_io_alloc: bad size " + std::to_string(width) + "x" +
                                 std::to_string(height));
        return -1;
    }
    size_t n = (size_t)width * (size_t)height;
    img->rgb = (float *)calloc(3 * n, sizeof(float));
    img->alpha = with_alpha ? (float *)calloc(n, sizeof(float)) : nullptr;
    if (!img->rgb || (with_alpha && !img->alpha)) {
        image_io_free(img);
        set_err(err, errlen, "image_io_alloc: out of memory");
        return ST_NOMEM;
    }
    img->width = width;
    img->height = height;
    return 0;
}

extern "C" float *image_io_add_channel(image_io_image *img, const char *name)
{
    if (!name || !name[0] || strlen(name) >= IMAGE_IO_NAME_MAX) return nullptr;
    if (image_io_find_channel(img, name)) return nullptr;
    size_t n = (size_t)img->width * (size_t)img->height;
    float *plane = (float *)calloc(n ? n : 1, sizeof(float));
    if (!plane) return nullptr;
    auto *ex = (image_io_channel *)realloc(img->extra, (size_t)(img->nextra + 1) * sizeof(image_io_channel));
    if (!ex) {
        free(plane);
        return nullptr;
    }
    img->extra = ex;
    image_io_channel *c = &img->extra[img->nextra++];
    memset(c->name, 0, sizeof c->name);
    memcpy(c->name, name, strlen(name));
    c->data = plane;
    c->stride = 1;
    return plane;
}

extern "C" const float *image_io_find_channel(const image_io_image *img, const char *name)
{
    for (int i = 0; i < img->nextra; i++)
        if (strcmp(img->extra[i].name, name) == 0) return img->extra[i].data;
    return nullptr;
}

extern "C" const image_io_channel *image_io_channel_named(const image_io_image *img, const char *name)
{
    for (int i = 0; i < img->nextra; i++)
        if (strcmp(img->extra[i].name, name) == 0) return &img->extra[i];
    return nullptr;
}

extern "C" int image_io_check_finite(const image_io_image *img, const char *name, char *err, size_t errlen)
{
    const size_t npix = (size_t)img->width * (size_t)img->height;
    /* the common case first, in one pass over each buffer as it lies in memory (an interleaved
     * block once, not once per channel); only a value that is not finite takes the search below,
     * channel by channel, for the first one in the order the message has always named */
    bool clean = (!img->rgb || image_io_all_finite(img->rgb, 3 * npix)) &&
                 (!img->alpha || image_io_all_finite(img->alpha, npix));
    bool block = img->nextra > 1; /* the extras side by side in one block of nextra values a pixel */
    for (int i = 0; i < img->nextra && block; i++)
        block = img->extra[i].data == img->extra[0].data + i && img->extra[i].stride == (size_t)img->nextra;
    if (clean && block) clean = image_io_all_finite(img->extra[0].data, npix * (size_t)img->nextra);
    else
        for (int i = 0; i < img->nextra && clean; i++) {
            const image_io_channel *c = &img->extra[i];
            if (c->stride > 1) {
                for (size_t p = 0; p < npix && clean; p++) clean = std::isfinite(c->data[p * c->stride]);
            } else {
                clean = image_io_all_finite(c->data, npix);
            }
        }
    if (clean) return 0;
    auto bad = [&](size_t p, const char *chan, float v) {
        if (err && errlen)
            snprintf(err, errlen, "%s: pixel (%zu, %zu) of channel %s is %s: not a finite value", name,
                     p % (size_t)img->width, p / (size_t)img->width, chan, std::isnan(v) ? "nan" : "infinite");
        return ST_INPUT;
    };
    static const char *const rgb[3] = {"R", "G", "B"};
    if (img->rgb)
        for (size_t k = 0; k < 3 * npix; k++)
            if (!std::isfinite(img->rgb[k])) return bad(k / 3, rgb[k % 3], img->rgb[k]);
    if (img->alpha)
        for (size_t p = 0; p < npix; p++)
            if (!std::isfinite(img->alpha[p])) return bad(p, "A", img->alpha[p]);
    for (int i = 0; i < img->nextra; i++)
        for (size_t p = 0; p < npix; p++) {
            const float v = image_io_value(&img->extra[i], p);
            if (!std::isfinite(v)) return bad(p, img->extra[i].name, v);
        }
    return 0;
}

extern "C" void image_io_free(image_io_image *img)
{
    if (!img) return;
    free(img->rgb);
    free(img->alpha);
    if (img->extra_block) free(img->extra_block);
    else
        for (int i = 0; i < img->nextra; i++) free(img->extra[i].data);
    free(img->extra);
    memset(img, 0, sizeof *img);
}

namespace {

int write_one(void *ctx, int, const char *tmp, char *why, size_t whylen)
{
    return image_io_write_file(tmp, static_cast<const image_io_image *>(ctx), why, whylen);
}

} // namespace

extern "C" int image_io_write_all(const char *const *paths, int n, const image_io_image *img, char *err,
                                  size_t errlen)
{
    return fileio_write_all(paths, n, write_one, const_cast<image_io_image *>(img), err, errlen);
}

extern "C" int image_io_write(const char *path, const image_io_image *img, char *err, size_t errlen)
{
    const char *paths[1] = {path};
    return image_io_write_all(paths, 1, img, err, errlen);
}
