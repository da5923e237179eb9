/* image_io.h — the one place images are read and written (OpenImageIO behind a C interface).
 *
 * In memory an image is always LINEAR float: interleaved RGB, an optional alpha plane and any
 * number of named extra planes (for example the renderer's per-ball coverage mattes `cov.N`).
 * Row 0 is the top of the image, pixel (i, j) is at rgb[3 * (j * width + i)].
 *
 * Encoding rule on read: a file whose pixels are floating point (EXR, float TIFF, HDR) is taken
 * as linear and kept as it is; a file with integer pixels (PNG, JPEG, PPM, 8/16-bit TIFF) is
 * taken as sRGB-encoded and decoded to linear with the exact sRGB curve (IEC 61966-2-1). Alpha is
 * never curve-coded. A grey file is replicated into R, G and B.
 *
 * On write the format follows the extension (case-insensitive):
 *   .exr           32-bit float RGB(A) plus every extra plane as a float channel of that name,
 *                  RLE-compressed (read fastest; docs/tradeoffs.md, "(f) EXR compression");
 *   .png           sRGB 8-bit RGB(A) (alpha stored as given, not un-premultiplied);
 *   .jpg / .jpeg   sRGB 8-bit RGB, quality 95, alpha and extras dropped;
 *   .ppm           sRGB 8-bit binary P6, alpha and extras dropped.
 * Every write goes to a temporary sibling (common/fileio.h) that is renamed over the destination
 * only once it is complete, so a failed write leaves no partial file and keeps the old one.
 *
 * Errors: functions return 0 on success or -1 with a message naming the file in err (errlen
 * bytes; err may be NULL). On failure of image_io_read the image holds nothing to free.
 */
#ifndef BREAKSHOT_IMAGE_IO_H
#define BREAKSHOT_IMAGE_IO_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "status.h"

/* Are all n floats finite (their bits: an exponent not all ones)? One pass without branches; the
 * reader's bands and the in-memory image's check both use it. */
static inline int image_io_all_finite(const float *v, size_t n)
{
    unsigned bad = 0;
    for (size_t k = 0; k < n; k++) {
        uint32_t u;
        memcpy(&u, &v[k], sizeof u);
        bad |= (unsigned)((u & 0x7f800000u) == 0x7f800000u);
    }
    return !bad;
}

#ifdef __cplusplus
extern "C" {
#endif

#define IMAGE_IO_NAME_MAX 64

/* The functions below return 0 or a status of common/status.h: ST_INPUT (bad input, an unreadable
 * file, message in err), ST_IO (a file could not be written: a full disk, a size limit), ST_NOMEM
 * (memory ran out). */

typedef struct {
    char name[IMAGE_IO_NAME_MAX]; /* e.g. "cov.3" */
    float *data;                  /* width * height values, row-major, row 0 at the top: pixel p's at */
    size_t stride;                /* data[p * stride]; 0 is 1, a plane (an interleaved block: > 1) */
} image_io_channel;

typedef struct {
    int width, height;       /* pixels */
    float *rgb;              /* 3 * width * height, interleaved linear RGB */
    float *alpha;            /* width * height, or NULL when there is no alpha */
    int nextra;              /* number of extra planes */
    image_io_channel *extra; /* nextra named planes */
    float *extra_block;      /* NULL, or the one block the extras are views into (interleaved, from
                                image_io_read_interleaved): image_io_free frees it, not each data */
    int lossy;               /* read from a lossy coding (image_io_read: JPEG, JPEG 2000, HEIF, WebP, an
                                OpenEXR with DWA, B44 or PXR24 compression) */
} image_io_image;

/* Pixel p's value of channel c. */
static inline float image_io_value(const image_io_channel *c, size_t p)
{
    return c->data[p * (c->stride > 1 ? c->stride : 1)];
}

/* Allocate a zero-filled image (with an alpha plane if with_alpha). Free with image_io_free(). */
int image_io_alloc(image_io_image *img, int width, int height, int with_alpha, char *err,
                   size_t errlen);

/* Add a zero-filled extra plane called name to an image from image_io_alloc/image_io_read;
 * returns the plane (owned by img) or NULL if out of memory, name is empty, too long or taken. */
float *image_io_add_channel(image_io_image *img, const char *name);

/* The extra plane called name, or NULL (of a channel with a stride, its first value: see
 * image_io_channel_named). */
const float *image_io_find_channel(const image_io_image *img, const char *name);

/* The extra channel called name, or NULL. */
const image_io_channel *image_io_channel_named(const image_io_image *img, const char *name);

/* Read any file OpenImageIO can read (first subimage) into linear float, see the rule above.
 * The path is first opened without blocking and must be a regular file (a FIFO is refused, never
 * waited on).
 * Channels named R, G, B, A (or Y for grey) fill rgb/alpha; every other channel becomes an
 * extra plane under its file name. */
int image_io_read(const char *path, image_io_image *img, char *err, size_t errlen);

/* Read as image_io_read does (the same checks, the same values), but into one layout, for a
 * reader that wants the extra channels of each pixel side by side (the streak analyser's
 * bs_image): only the extra channels whose names begin with prefix are kept, as views into one
 * block of width * height * n floats (img->extra_block; extra[k].data = block + k, stride n),
 * in natural order of their names (digits compared as numbers: cov.2 before cov.10); alpha is
 * not kept. A value that is not finite in any channel of the file, kept or not, is ST_INPUT
 * with the message image_io_check_finite gives on what image_io_read reads. The file is decoded
 * a band of rows at a time into a small buffer and each band spread into RGB and the block at
 * once: no buffer of the whole file's pixels. */
int image_io_read_interleaved(const char *path, const char *prefix, image_io_image *img, char *err, size_t errlen);

/* The most bytes one image_io_read may decode into (the file's pixels plus the float copy),
 * default 4 GiB (the renderer's largest image); larger images are refused from their header, and
 * so is a PNG chunk longer than its file. Process-wide; set it before the first read (the fuzz
 * harness sets 256 MB). OpenImageIO's limits:imagesize_MB is set to it on the first read. */
void image_io_set_read_limit(size_t bytes);

/* Write img atomically, format from the extension of path (see above). img is only read, so
 * its buffers may belong to the caller (a struct pointing at a renderer's framebuffer works).
 * Non-finite values are written as 0 to 8-bit files; 8-bit values are rounded to nearest. */
int image_io_write(const char *path, const image_io_image *img, char *err, size_t errlen);

/* Write several files of the same image, all or none (common/fileio.h: fileio_write_all). */
int image_io_write_all(const char *const *paths, int n, const image_io_image *img, char *err, size_t errlen);

/* Write img straight to path, not atomically (what the two above call on their temporary
 * files); on failure path is removed. */
int image_io_write_file(const char *path, const image_io_image *img, char *err, size_t errlen);

/* Write w x h 8-bit sRGB RGB (3 w h bytes, row 0 at the top) straight to path, not atomically:
 * .png, .jpg at quality 1..100 or .ppm by extension, encoded in memory and written with checked
 * writes as image_io_write_file does; on failure path is removed. */
int image_io_write8_file(const char *path, int w, int h, const uint8_t *rgb8, int quality, char *err, size_t errlen);

/* Write w x h 16-bit grey values (row 0 at the top) as they are (labels, not light: no transfer
 * curve) straight to path, a .png, not atomically, as image_io_write8_file does; on failure path
 * is removed. (An instance-id mask: breakshot.h, bs_dataset_write_frame.) */
int image_io_write16_file(const char *path, int w, int h, const uint16_t *grey16, char *err, size_t errlen);

/* Is every value of img (RGB, alpha, extra planes) finite? 0, or ST_INPUT with "NAME: pixel (X, Y)
 * of channel C is nan" in err: a NaN or an infinity is no light a camera measures, and would hide
 * a ball from the streak verifier (NaN compares false with every threshold). */
int image_io_check_finite(const image_io_image *img, const char *name, char *err, size_t errlen);

/* Free what image_io_alloc / image_io_read / image_io_add_channel allocated; img is zeroed. */
void image_io_free(image_io_image *img);

/* The sRGB transfer curve (IEC 61966-2-1), for values in [0, 1]. */
float image_io_srgb_to_linear(float v);
float image_io_linear_to_srgb(float v);

#ifdef __cplusplus
}
#endif

#endif
