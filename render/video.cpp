/* video.cpp — OpenCV VideoWriter and OpenImageIO 8-bit writers behind a C interface (video.h).
 *
 * Videos: the FFmpeg backend only (cv::CAP_FFMPEG), H.264 ("avc1") at the requested frame rate,
 * falling back to MPEG-4 part 2 ("mp4v") when Debian's FFmpeg has no H.264 encoder. Opening the
 * encoder is the codec check: it happens before any frame is rendered. Frames are 8-bit sRGB;
 * OpenCV wants BGR. Animated GIFs (.gif) go through OpenImageIO's GIF writer instead, one subimage
 * per frame at the frame rate (GIF stores delays in 1/100 s, so rates are rounded to those).
 */
#include "video.h"

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <sys/statvfs.h>
#include <unistd.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

extern "C" {
#include <libavutil/log.h>

#include "fileio.h"
#include "status.h"
}

struct video_writer {
    cv::VideoWriter w;
    std::unique_ptr<OIIO::ImageOutput> gif; /* an animated GIF through OpenImageIO instead */
    std::vector<unsigned char> gif_bytes;    /* the GIF, encoded into memory (written at close) */
    std::unique_ptr<OIIO::Filesystem::IOVecOutput> gif_sink;
    void *gif_proxy = nullptr;
    std::string path;
    int frames = 0;
    double fps = 0;
    int width = 0, height = 0;
    const char *codec = nullptr;
};

static void set_err(char *err, size_t n, const std::string &m)
{
    if (err && n) snprintf(err, n, "%s", m.c_str());
}

/* FFmpeg (and libx264 through it) print to stderr by default; the library never prints. Its
 * messages go to this thread's last message instead, which a failure's error text quotes. OpenCV
 * only sets FFmpeg's level (unless OPENCV_FFMPEG_DEBUG asks for its own logging), not the
 * callback, so this one stays. */
static thread_local char ffmpeg_last[256];

static void ffmpeg_log(void *, int level, const char *fmt, va_list ap)
{
    if (level > AV_LOG_ERROR) return;
    vsnprintf(ffmpeg_last, sizeof ffmpeg_last, fmt, ap);
    size_t n = strlen(ffmpeg_last);
    while (n && (ffmpeg_last[n - 1] == '\n' || ffmpeg_last[n - 1] == ' ')) ffmpeg_last[--n] = 0;
}

static void quiet_codecs()
{
    static std::once_flag once;
    std::call_once(once, [] {
        av_log_set_callback(ffmpeg_log);
        cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    });
}

extern "C" int video_is_video(const char *path)
{
    return !strcmp(fileio_ext(path), "mp4") || !strcmp(fileio_ext(path), "gif");
}

/* Can the temporary file be created and take a byte? Tells a full disk or a file size limit
 * (ST_IO, with the system's reason) apart from a missing encoder, which OpenCV does not. */
static int probe_writable(const char *path, char *err, size_t errlen)
{
    char why[256] = "";
    if (fileio_write_bytes(path, "\0", 1, why, sizeof why) != 0) {
        set_err(err, errlen, std::string("cannot write the video: ") + why);
        return ST_IO;
    }
    unlink(path);
    return 0;
}

extern "C" int video_open(const char *tmp_path, double fps, int w, int h, video_writer **out, char *err,
                          size_t errlen)
{
    *out = nullptr;
    if (w % 2 || h % 2) {
        set_err(err, errlen, std::string("a video needs an even width and height (4:2:0 colour), got ") +
                                 std::to_string(w) + "x" + std::to_string(h));
        return ST_INPUT;
    }
    quiet_codecs();
    int prc = probe_writable(tmp_path, err, errlen);
    if (prc != 0) return prc;
    auto *v = new video_writer;
    v->width = w;
    v->height = h;
    v->fps = fps;
    v->path = tmp_path;
    if (!strcmp(fileio_ext(tmp_path), "gif")) {
        /* OpenImageIO's GIF writer: every frame a subimage, 256 colours per frame, into memory */
        v->gif = OIIO::ImageOutput::create(tmp_path);
        if (!v->gif || !v->gif->supports("appendsubimage") || !v->gif->supports("ioproxy")) {
            delete v;
            set_err(err, errlen, "cannot write an animated GIF: this OpenImageIO has no GIF writer with frames");
            return ST_UNSUPPORTED;
        }
        v->gif_sink.reset(new OIIO::Filesystem::IOVecOutput(v->gif_bytes));
        v->gif_proxy = v->gif_sink.get();
        v->codec = "gif";
        *out = v;
        return 0;
    }
    static const char *const codecs[] = {"avc1", "mp4v"};
    for (const char *c : codecs) {
        try {
            if (v->w.open(tmp_path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(c[0], c[1], c[2], c[3]), fps,
                          cv::Size(w, h), true)) {
                v->codec = c;
                *out = v;
                return 0;
            }
        } catch (const cv::Exception &) {
        }
    }
    delete v;
    unlink(tmp_path);
    set_err(err, errlen,
            "cannot write a video: OpenCV's FFmpeg backend has no H.264 (avc1) or MPEG-4 (mp4v) encoder here "
            "(Debian: libopencv-videoio4.6 with libavcodec; write PNG frames with %04d instead)");
    return ST_UNSUPPORTED;
}

extern "C" int video_frame(video_writer *v, const uint8_t *rgb8, char *err, size_t errlen)
{
    if (v->gif) {
        OIIO::ImageSpec spec(v->width, v->height, 3, OIIO::TypeDesc::UINT8);
        spec.attribute("FramesPerSecond", OIIO::TypeRational, std::vector<int>{(int)std::lround(v->fps), 1}.data());
        spec.attribute("oiio:LoopCount", 0);
        spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &v->gif_proxy);
        bool ok = v->gif->open(v->path, spec, v->frames ? OIIO::ImageOutput::AppendSubimage : OIIO::ImageOutput::Create) &&
                  v->gif->write_image(OIIO::TypeDesc::UINT8, rgb8);
        if (!ok) {
            set_err(err, errlen, "gif: " + v->gif->geterror());
            return -1;
        }
        v->frames++;
        return 0;
    }
    cv::Mat rgb(v->height, v->width, CV_8UC3, const_cast<uint8_t *>(rgb8)), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    try {
        v->w.write(bgr);
    } catch (const cv::Exception &e) {
        set_err(err, errlen, std::string("video: ") + e.what());
        return -1;
    }
    v->frames++;
    return 0;
}

/* OpenCV's VideoWriter reports no failed write (a full disk gave an empty MP4 and exit 0): the
 * finished file is read back, and it must hold every frame written at the size written. */
static int verify_mp4(const video_writer *v, char *err, size_t errlen)
{
    ffmpeg_last[0] = 0;
    cv::VideoCapture cap;
    int got = 0;
    bool size_ok = true;
    try {
        if (cap.open(v->path, cv::CAP_FFMPEG)) {
            cv::Mat m;
            while (got <= v->frames && cap.read(m)) {
                size_ok = size_ok && m.cols == v->width && m.rows == v->height;
                got++;
            }
        }
    } catch (const cv::Exception &) {
    }
    if (got == v->frames && size_ok) return 0;
    struct statvfs fs;
    std::string dir = v->path.substr(0, v->path.rfind('/') == std::string::npos ? 0 : v->path.rfind('/'));
    bool full = statvfs(dir.empty() ? "." : dir.c_str(), &fs) == 0 && (double)fs.f_bavail * (double)fs.f_frsize < 65536.0;
    set_err(err, errlen, "the encoded video does not read back whole (" + std::to_string(got) + " of " +
                             std::to_string(v->frames) + " frames" +
                             (full ? std::string("; ") + strerror(ENOSPC) : std::string()) +
                             (ffmpeg_last[0] ? std::string("; FFmpeg: ") + ffmpeg_last : std::string()) + ")");
    return ST_IO;
}

extern "C" int video_close(video_writer *v, char *err, size_t errlen)
{
    if (!v) return 0;
    int rc = 0;
    if (v->gif) {
        if (v->frames && !v->gif->close()) {
            set_err(err, errlen, "gif: " + v->gif->geterror());
            rc = -1;
        }
        v->gif.reset();
        if (rc == 0) rc = fileio_write_bytes(v->path.c_str(), v->gif_bytes.data(), v->gif_bytes.size(), err, errlen);
    } else {
        v->w.release();
        rc = verify_mp4(v, err, errlen);
    }
    delete v;
    return rc;
}

extern "C" const char *video_codec(const video_writer *v) { return v->codec; }
