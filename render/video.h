/* video.h — 8-bit outputs of the renderer: still images at a JPEG quality, and videos through
 * OpenCV's VideoWriter (FFmpeg backend). Both write to a temporary sibling of the destination
 * (common/fileio.h) that the caller commits, so a failed run leaves no partial file.
 */
#ifndef BREAKSHOT_VIDEO_H
#define BREAKSHOT_VIDEO_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct video_writer video_writer;

/* Is path a video the renderer can write (.mp4, or .gif through OpenImageIO)? */
int video_is_video(const char *path);

/* Open a video at tmp_path (a temporary name ending in the destination's extension) for w x h
 * frames at fps into *out; checks that the file can be written and the codec is there by opening
 * the encoder now. 0, or with a message ST_IO (the file cannot be created or take a byte: a full
 * disk), ST_UNSUPPORTED (no FFmpeg backend, no H.264 or MPEG-4 encoder), ST_INPUT (odd size).
 * FFmpeg's and OpenCV's messages are kept from stderr (the library never prints). */
int video_open(const char *tmp_path, double fps, int w, int h, video_writer **out, char *err, size_t errlen);

/* Append one frame of 8-bit sRGB RGB (3 w h bytes, row 0 at the top). */
int video_frame(video_writer *v, const uint8_t *rgb8, char *err, size_t errlen);

/* Finish the file (its trailer) and free v. A GIF is encoded into memory and written here with
 * checked writes; an MP4 is read back and must hold every frame at its size. Returns 0 or a
 * negative status (ST_IO: the file is not whole, a full disk) with a message. */
int video_close(video_writer *v, char *err, size_t errlen);

/* The codec the writer uses ("avc1" or "mp4v"). */
const char *video_codec(const video_writer *v);

#ifdef __cplusplus
}
#endif

#endif
