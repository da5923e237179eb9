/* module.cpp — the media module's one export (lib/media/media.h): the table of the real functions
 * of common/image_io.cpp, common/glyphs.cpp and render/video.cpp, which are linked into
 * libbreakshot-media.so.0 with hidden visibility. */
#include "media.h"

namespace {

const media_table table = {
    MEDIA_ABI,           image_io_read, image_io_write_file, rt_glyphs_make, rt_glyphs_free, rt_glyphs_get,
    video_open,          video_frame,   video_close,         video_codec,    image_io_write8_file,
    image_io_write16_file, image_io_read_interleaved,
};

} // namespace

extern "C" __attribute__((visibility("default"))) const media_table *breakshot_media_v1(void);

extern "C" const media_table *breakshot_media_v1(void) { return &table; }
