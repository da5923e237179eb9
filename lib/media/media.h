/* media.h — the media module: what the programs and libbreakshot.so reach only through dlopen.
 *
 * OpenImageIO as Debian builds it needs 260 shared libraries (its own plugins link FFmpeg, DCMTK,
 * OpenVDB, OpenCV videoio and what those need) and is bound at load time (BIND_NOW): loading it
 * costs a process about 0.3 s of CPU, 80 % of it the dynamic linker's symbol lookup
 * (docs/benchmarks.md, "start-up"). So the code that calls OpenImageIO or OpenCV's video writer —
 * common/image_io.cpp, common/glyphs.cpp, render/video.cpp — is linked into its own shared object,
 * libbreakshot-media.so.0 (next to libbreakshot.so; found through the caller's RUNPATH), and the
 * programs and libbreakshot.so link lib/media/stub.c instead: functions of the same names that load
 * the module on their first call and forward to it. A run that reads or writes no image file and
 * draws no ball (--version, --help, a bad scene, a simulation) never loads it.
 *
 * The archives (libbreakshot_image.a, libbreakshot_render.a, libbreakshot.a) keep the real
 * functions: the tests, benchmarks, fuzzers and the fault-injection programs link them directly.
 *
 * The module exports one symbol, breakshot_media_v1: a table of the functions below with their
 * headers' signatures. MEDIA_ABI changes whenever the table does; a module of another ABI is
 * refused.
 */
#ifndef BREAKSHOT_MEDIA_H
#define BREAKSHOT_MEDIA_H

#include <stddef.h>
#include <stdint.h>

#include "glyphs.h"
#include "image_io.h"
#include "video.h"
#include "preload.h" /* media_preload */

#ifdef __cplusplus
extern "C" {
#endif

#define MEDIA_ABI 4
#define MEDIA_SONAME "libbreakshot-media.so.0"
#define MEDIA_SYMBOL "breakshot_media_v1"

typedef struct {
    int abi; /* MEDIA_ABI */
    int (*image_io_read)(const char *path, image_io_image *img, char *err, size_t errlen);
    int (*image_io_write_file)(const char *path, const image_io_image *img, char *err, size_t errlen);
    int (*rt_glyphs_make)(rt_glyphs *g, char *err, size_t errlen);
    void (*rt_glyphs_free)(rt_glyphs *g);
    const rt_glyphs *(*rt_glyphs_get)(int *code, char *err, size_t errlen);
    int (*video_open)(const char *tmp_path, double fps, int w, int h, video_writer **out, char *err, size_t errlen);
    int (*video_frame)(video_writer *v, const uint8_t *rgb8, char *err, size_t errlen);
    int (*video_close)(video_writer *v, char *err, size_t errlen);
    const char *(*video_codec)(const video_writer *v);
    int (*image_io_write8_file)(const char *path, int w, int h, const uint8_t *rgb8, int quality, char *err, size_t errlen);
    int (*image_io_write16_file)(const char *path, int w, int h, const uint16_t *grey16, char *err, size_t errlen);
    int (*image_io_read_interleaved)(const char *path, const char *prefix, image_io_image *img, char *err, size_t errlen);
} media_table;

#ifdef __cplusplus
}
#endif

#endif
