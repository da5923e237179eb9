/* image_io.cpp — OpenImageIO adapter behind common/image_io.h (see there for the contract).
 *
 * Invariants: every buffer an image_io_image owns comes from malloc/calloc so that C callers can
 * rely on image_io_free(); no OpenImageIO type crosses the header; a write touches the
 * destination path only through fileio_commit(), after the temporary file was closed cleanly.
 * OpenImageIO encodes into memory (an IOProxy); the bytes reach the file through our own checked
 * write() and close(), because its PNG and PPM writers do not report a failed write (a full disk
 * gave exit 0 and a truncated file).
 */
#include "image_io.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cerrno>
#include <fcntl.h>
#include <unistd.h>

extern "C" {
#include "fileio.h"
#include "srgb.h"
}

namespace {

void set_err(char *err, size_t errlen, const std::string &msg)
{
    if (err && errlen) snprintf(err, errlen, "%s", msg.c_str());
}

/* OIIO messages sometimes end with a newline or are empty. */
std::string tidy(std::string s)
{
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s.empty() ? std::string("unknown error") : s;
}

std::string lower_ext(const char *path)
{
    std::string e = fileio_ext(path);
    for (auto &c : e) c = (char)tolower((unsigned char)c);
    return e;
}

uint8_t encode8(float lin)
{
    if (!(lin > 0.0f)) return 0; /* also NaN */
    if (lin >= 1.0f) return 255;
    float s = image_io_linear_to_srgb(lin);
    return (uint8_t)std::lround(s * 255.0f);
}

} // namespace

static int image_io_read_impl(const char *path, image_io_image *img, char *err, size_t errlen)
{
    memset(img, 0, sizeof *img);
    if (fileio_check_input(path, "image", err, errlen) != 0) return ST_INPUT;
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1); /* keep 8-bit colour as stored */
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        set_err(err, errlen, std::string(path) + ": cannot read image: " + tidy(OIIO::geterror()));
        return -1;
    }
    const OIIO::ImageSpec spec = in->spec();
    const int w = spec.width, h = spec.height, nc = spec.nchannels;
    if (w <= 0 || h <= 0 || nc <= 0 || spec.depth > 1) {
        set_err(err, errlen, std::string(path) + ": unsupported image layout");
        return -1;
    }
    const bool linear = spec.format.is_floating_point();
    const bool as_u8 = !linear && spec.format.basesize() == 1;

    /* Which file channel goes where. */
    int ch_r = -1, ch_g = -1, ch_b = -1, ch_a = -1, ch_y = -1;
    for (int c = 0; c < nc; c++) {
        const std::string &n = spec.channelnames[(size_t)c];
        if (n == "R") ch_r = c;
        else if (n == "G") ch_g = c;
        else if (n == "B") ch_b = c;
        else if (n == "A") ch_a = c;
        else if (n == "Y") ch_y = c;
    }
    if (ch_r < 0 || ch_g < 0 || ch_b < 0) {
        if (ch_y < 0 && (nc == 1 || (nc == 2 && ch_a == 1))) ch_y = 0;
        if (ch_y < 0) {
            set_err(err, errlen, std::string(path) + ": image has no R, G, B or grey channel");
            return -1;
        }
        ch_r = ch_g = ch_b = ch_y;
    }

    size_t npix = (size_t)w * (size_t)h;
    std::vector<float> buf;
    std::vector<uint8_t> buf8;
    bool ok;
    if (as_u8) {
        buf8.resize(npix * (size_t)nc);
        ok = in->read_image(0, 0, 0, nc, OIIO::TypeDesc::UINT8, buf8.data());
    } else {
        buf.resize(npix * (size_t)nc);
        ok = in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, buf.data());
    }
    if (!ok) {
        set_err(err, errlen, std::string(path) + ": cannot read pixels: " + tidy(in->geterror()));
        return -1;
    }
    in->close();

    int arc = image_io_alloc(img, w, h, ch_a >= 0, err, errlen);
    if (arc != 0) return arc;
    float lut[256];
    for (int i = 0; i < 256; i++) lut[i] = image_io_srgb_to_linear((float)i / 255.0f);
    auto colour = [&](size_t p, int c) -> float {
        size_t k = p * (size_t)nc + (size_t)c;
        if (as_u8) return lut[buf8[k]];
        return linear ? buf[k] : image_io_srgb_to_linear(buf[k]);
    };
    auto raw = [&](size_t p, int c) -> float {
        size_t k = p * (size_t)nc + (size_t)c;
        return as_u8 ? (float)buf8[k] / 255.0f : buf[k];
    };
    for (size_t p = 0; p < npix; p++) {
        img->rgb[3 * p + 0] = colour(p, ch_r);
        img->rgb[3 * p + 1] = colour(p, ch_g);
        img->rgb[3 * p + 2] = colour(p, ch_b);
        if (ch_a >= 0) img->alpha[p] = raw(p, ch_a);
    }
    for (int c = 0; c < nc; c++) {
        if (c == ch_r || c == ch_g || c == ch_b || c == ch_a || c == ch_y) continue;
        const std::string &n = spec.channelnames[(size_t)c];
        const bool bad_name = n.empty() || n.size() >= IMAGE_IO_NAME_MAX || image_io_find_channel(img, n.c_str());
        float *plane = bad_name ? nullptr : image_io_add_channel(img, n.c_str());
        if (!plane) {
            image_io_free(img);
            if (!bad_name) {
                set_err(err, errlen, std::string(path) + ": out of memory");
                return ST_NOMEM;
            }
            set_err(err, errlen, std::string(path) + ": bad or duplicate channel name '" + n + "'");
            return -1;
        }
        for (size_t p = 0; p < npix; p++) plane[p] = raw(p, c);
    }
    return 0;
}

/* lib/media/media.h: this build has the image code linked in, there is nothing to load */
extern "C" int media_preload(char *, size_t);
extern "C" int media_preload(char *, size_t) { return 0; }

extern "C" int image_io_read(const char *path, image_io_image *img, char *err, size_t errlen)
{
    /* no C++ exception crosses the C interface: std::vector and std::string throw bad_alloc */
    try {
        return image_io_read_impl(path, img, err, errlen);
    } catch (const std::bad_alloc &) {
        image_io_free(img);
        set_err(err, errlen, std::string(path ? path : "image") + ": out of memory");
        return ST_NOMEM;
    }
}

static int image_io_write_file_impl(const char *path, const image_io_image *img, char *err, size_t errlen);

/* Write n bytes to path (created or truncated), every write() and the close() checked; on failure
 * path is removed and err holds the system's reason. ST_IO on failure. */
static int write_bytes(const char *path, const unsigned char *data, size_t n, char *err, size_t errlen)
{
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) {
        set_err(err, errlen, std::strerror(errno));
        return ST_IO;
    }
    size_t done = 0;
    int e = 0;
    while (done < n) {
        ssize_t k = write(fd, data + done, n - done);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) {
            e = k < 0 ? errno : EIO;
            break;
        }
        done += (size_t)k;
    }
    if (close(fd) != 0 && e == 0) e = errno;
    if (e != 0) {
        unlink(path);
        set_err(err, errlen, std::strerror(e));
        return ST_IO;
    }
    return 0;
}

extern "C" int image_io_write_file(const char *path, const image_io_image *img, char *err, size_t errlen)
{
    try {
        return image_io_write_file_impl(path, img, err, errlen);
    } catch (const std::bad_alloc &) {
        if (err && errlen) snprintf(err, errlen, "%s: out of memory", path ? path : "image");
        return ST_NOMEM;
    }
}

static int image_io_write_file_impl(const char *path, const image_io_image *img, char *err, size_t errlen)
{
    const std::string ext = lower_ext(path);
    const bool exr = ext == "exr";
    const bool png = ext == "png";
    const bool jpg = ext == "jpg" || ext == "jpeg";
    const bool ppm = ext == "ppm";
    if (!exr && !png && !jpg && !ppm) {
        set_err(err, errlen, std::string(path) + ": unknown image format '." + ext +
                                 "' (use .exr, .png, .jpg or .ppm)");
        return -1;
    }
    if (!img || !img->rgb || img->width <= 0 || img->height <= 0) {
        set_err(err, errlen, std::string(path) + ": nothing to write (empty image)");
        return -1;
    }
    const int w = img->width, h = img->height;
    const size_t npix = (size_t)w * (size_t)h;
    const bool alpha = img->alpha && (exr || png);
    const int nextra = exr ? img->nextra : 0;
    const int nc = 3 + (alpha ? 1 : 0) + nextra;

    OIIO::ImageSpec spec(w, h, nc, exr ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
    spec.channelnames.clear();
    spec.channelnames.push_back("R");
    spec.channelnames.push_back("G");
    spec.channelnames.push_back("B");
    if (alpha) {
        spec.channelnames.push_back("A");
        spec.alpha_channel = 3;
    } else {
        spec.alpha_channel = -1;
    }
    for (int i = 0; i < nextra; i++) spec.channelnames.push_back(img->extra[i].name);
    if (exr) {
        spec.attribute("compression", "zip");
        spec.attribute("oiio:ColorSpace", "Linear");
        // OpenImageIO stamps EXR files with the current time unless a DateTime is given; an
        // empty one keeps the same pixels in the same bytes on every run.
        spec.attribute("DateTime", "");
    } else {
        spec.attribute("oiio:ColorSpace", "sRGB");
        spec.attribute("oiio:UnassociatedAlpha", 1);
        if (jpg) spec.attribute("Compression", "jpeg:95");
        if (ppm) spec.attribute("pnm:binary", 1);
    }

    std::vector<float> fbuf;
    std::vector<uint8_t> bbuf;
    if (exr) {
        fbuf.resize(npix * (size_t)nc);
        for (size_t p = 0; p < npix; p++) {
            float *o = &fbuf[p * (size_t)nc];
            o[0] = img->rgb[3 * p];
            o[1] = img->rgb[3 * p + 1];
            o[2] = img->rgb[3 * p + 2];
            int k = 3;
            if (alpha) o[k++] = img->alpha[p];
            for (int i = 0; i < nextra; i++) o[k++] = img->extra[i].data[p];
        }
    } else {
        bbuf.resize(npix * (size_t)nc);
        for (size_t p = 0; p < npix; p++) {
            uint8_t *o = &bbuf[p * (size_t)nc];
            o[0] = encode8(img->rgb[3 * p]);
            o[1] = encode8(img->rgb[3 * p + 1]);
            o[2] = encode8(img->rgb[3 * p + 2]);
            if (alpha) {
                float a = img->alpha[p];
                o[3] = !(a > 0.0f) ? 0 : a >= 1.0f ? 255 : (uint8_t)std::lround(a * 255.0f);
            }
        }
    }

    auto fail = [&](const std::string &msg) {
        set_err(err, errlen, "cannot encode image: " + tidy(msg));
        return -1;
    };
    // encode into memory: nothing touches the disk until the bytes are complete
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput sink(bytes);
    void *proxy = &sink;
    spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    auto out = OIIO::ImageOutput::create(path);
    if (!out) return fail(OIIO::geterror());
    if (!out->supports("ioproxy")) return fail("the writer for ." + ext + " cannot encode into memory");
    if (!out->open(path, spec)) return fail(out->geterror());
    bool ok = exr ? out->write_image(OIIO::TypeDesc::FLOAT, fbuf.data())
                  : out->write_image(OIIO::TypeDesc::UINT8, bbuf.data());
    if (!ok) {
        std::string m = out->geterror();
        out->close();
        return fail(m);
    }
    if (!out->close()) return fail(out->geterror());
    out.reset();
    fbuf = std::vector<float>();
    bbuf = std::vector<uint8_t>();
    return write_bytes(path, bytes.data(), bytes.size(), err, errlen);
}
