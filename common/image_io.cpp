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

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <mutex>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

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

/* The most bytes one read may decode into (the file's pixels and our float copy): 4 GiB holds the
 * renderer's largest image (16384 x 16384 RGB float, 3 GiB); a harness may lower it. */
static std::atomic<size_t> g_read_limit{(size_t)4 << 30};

extern "C" void image_io_set_read_limit(size_t bytes) { g_read_limit = bytes; }

/* What one read of a w x h image of nc channels, pixel_bytes a pixel in the file's own types, holds
 * at once: the file's pixels as decoded and the float planes made of them, budgeted at (nc + 3) floats a pixel. The read
 * limit bounds it, once for a PNG from its header (before any of its data is inflated, with a
 * channel count that is a lower bound) and again for every image from the header OpenImageIO
 * reports. 0 when it fits, else ST_INPUT with the message. */
static int read_budget(const char *path, double w, double h, int nc, double pixel_bytes, char *err, size_t errlen)
{
    if (w * h * pixel_bytes + w * h * (nc + 3) * 4.0 <= (double)g_read_limit) return 0;
    snprintf(err, errlen, "%s: a %.0fx%.0f image of %d channel%s needs more than the %zu MB an image may take", path,
             w, h, nc, nc == 1 ? "" : "s", (size_t)(g_read_limit / 1000000));
    return ST_INPUT;
}

static void set_oiio_limits()
{
    static std::once_flag once;
    std::call_once(once, [] {
        /* OpenImageIO's own checks of a header's size: our limit, and no more than 65536 px a side */
        OIIO::attribute("limits:imagesize_MB", (int)std::min<size_t>(g_read_limit / (1u << 20), 1u << 30));
        OIIO::attribute("limits:resolution", 65536);
        /* OpenEXR's C core decoder (OpenEXRCore, through OpenImageIO's own reader): the same pixels,
         * decoded without the C++ library's value-by-value copy into the frame buffer; the seed's
         * EXR with coverage (19 float channels) costs 12 ms of CPU written as RLE instead of 58 ms
         * (docs/benchmarks.md, "The streak read") */
        OIIO::attribute("openexr:core", 1);
    });
}

static uint32_t be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | (uint32_t)p[3];
}

/* CRC-32 of PNG (ISO 3309, polynomial 0xedb88320), over a chunk's type and data. */
static uint32_t crc32_update(uint32_t c, const unsigned char *p, size_t n)
{
    static uint32_t table[256];
    static std::once_flag once;
    std::call_once(once, [] {
        for (uint32_t k = 0; k < 256; k++) {
            uint32_t v = k;
            for (int b = 0; b < 8; b++) v = v & 1 ? 0xedb88320u ^ (v >> 1) : v >> 1;
            table[k] = v;
        }
    });
    for (size_t i = 0; i < n; i++) c = table[(c ^ p[i]) & 0xff] ^ (c >> 8);
    return c;
}

/* How many bytes the compressed text and colour-profile chunks of one PNG (zTXt, iTXt, iCCP) may
 * inflate to, all together. libpng keeps each such chunk inflated (up to 8 MB each in Debian's
 * build, PNG_USER_CHUNK_MALLOC_MAX, and up to 1000 chunks) and OpenImageIO copies each into the
 * image's metadata, which the library never uses: 100 zTXt chunks of 7.9 MB each, a file of
 * 0.77 MB, cost 0.9 GB and 20 s. An ICC profile is at most a few MB. */
static const uint64_t PNG_INFLATED_META_MAX = (uint64_t)16 << 20;

/* One zlib stream of a PNG that the precheck inflates only to count its bytes (into a scratch
 * buffer), up to a cap: a chunk's compressed text, or the IDAT chunks' image data. */
struct png_inflater {
    z_stream z;
    bool on = false, ended = false, failed = false;
    uint64_t out = 0, cap = 0;
    ~png_inflater() { stop(); }
    bool start(uint64_t c)
    {
        memset(&z, 0, sizeof z);
        out = 0, cap = c, ended = failed = false;
        on = inflateInit(&z) == Z_OK;
        return on;
    }
    void stop()
    {
        if (on) inflateEnd(&z);
        on = false;
    }
    /* feeds n bytes; stops (ended) at the stream's end or once the cap is passed */
    void feed(const unsigned char *p, size_t n)
    {
        static thread_local unsigned char sink[65536];
        if (!on || ended || failed) return;
        z.next_in = const_cast<unsigned char *>(p);
        z.avail_in = (uInt)n;
        while (z.avail_in > 0 && out <= cap) {
            z.next_out = sink;
            z.avail_out = sizeof sink;
            const int r = inflate(&z, Z_NO_FLUSH);
            out += sizeof sink - z.avail_out;
            if (r == Z_STREAM_END) {
                ended = true;
                return;
            }
            if (r != Z_OK && !(r == Z_BUF_ERROR && z.avail_out == 0)) {
                failed = true;
                return;
            }
        }
        if (out > cap) ended = true;
    }
};

/* The bytes a PNG's image data inflates to (each row's filter byte and its pixels; the seven
 * passes of Adam7 when interlaced), from IHDR's fields (PNG specification, 2nd ed., 7.2, 8.2). */
static uint64_t png_raw_bytes(uint64_t w, uint64_t h, int depth, int colour, int interlace)
{
    const uint64_t chans = colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1; /* 3: palette */
    auto rows = [&](uint64_t pw, uint64_t ph) { return pw == 0 || ph == 0 ? 0 : ph * (1 + (pw * chans * (uint64_t)depth + 7) / 8); };
    if (!interlace) return rows(w, h);
    static const int x0[7] = {0, 4, 0, 2, 0, 1, 0}, y0[7] = {0, 0, 4, 0, 2, 0, 1}, dx[7] = {8, 8, 4, 4, 2, 2, 1},
                     dy[7] = {8, 8, 8, 4, 4, 2, 2};
    uint64_t sum = 0;
    for (int k = 0; k < 7; k++)
        sum += rows(w > (uint64_t)x0[k] ? (w - (uint64_t)x0[k] + (uint64_t)dx[k] - 1) / (uint64_t)dx[k] : 0,
                    h > (uint64_t)y0[k] ? (h - (uint64_t)y0[k] + (uint64_t)dy[k] - 1) / (uint64_t)dy[k] : 0);
    return sum;
}

/* Where a compressed text or profile chunk's zlib data starts (after its keyword and fields), or
 * 0 when the chunk is not compressed; -1 when its fields are malformed. */
static long png_zdata_offset(const char *type, const unsigned char *d, size_t n)
{
    const unsigned char *nul = (const unsigned char *)memchr(d, 0, n);
    if (!nul) return -1;
    size_t k = (size_t)(nul - d) + 1; /* after the keyword (or the profile's name) */
    if (!memcmp(type, "zTXt", 4) || !memcmp(type, "iCCP", 4)) return k + 1 <= n ? (long)(k + 1) : -1;
    /* iTXt: compression flag, method, language tag\0, translated keyword\0, text */
    if (k + 2 > n) return -1;
    if (d[k] == 0) return 0;
    k += 2;
    for (int f = 0; f < 2; f++) {
        nul = (const unsigned char *)memchr(d + k, 0, n - k);
        if (!nul) return -1;
        k = (size_t)(nul - d) + 1;
    }
    return (long)k;
}

/* A PNG's chunks are walked before libpng sees them: a chunk whose length runs past the end of
 * the file is refused (a 61-byte file whose tEXt chunk claimed 1.9 GB made libpng allocate 2 GB
 * and spend 6 s before it found the end), and so is an IHDR whose pixels exceed the read limit, a
 * chunk type that is not four letters or a chunk whose CRC is wrong: libpng, as OpenImageIO
 * calls it, prints those errors on stderr itself ("libpng error: ..."), and the library never
 * prints. The zlib streams are inflated here too, into nothing, each with a byte cap: the
 * compressed text and profiles (zTXt, iTXt, iCCP) may inflate to PNG_INFLATED_META_MAX in all,
 * and the image data (IDAT) must hold at least the bytes IHDR declares, without a zlib error,
 * before anything is allocated for it (a 1 KB file declaring 16384 x 16384 pixels cost 3 GB of
 * buffers before libpng found the data short, and printed). 0 for a file that is not a PNG or is
 * a sound one, else ST_INPUT with a message (called by image_precheck below on the open file). */
static int png_precheck(int fd, uint64_t size, const char *path, char *err, size_t errlen)
{
    unsigned char h[29];
    int rc = 0;
    png_inflater idat, meta;
    uint64_t raw = 0, meta_bytes = 0;
    bool have_ihdr = false;
    for (uint64_t off = 8; off + 8 <= size;) {
        if (pread(fd, h, 8, (off_t)off) != 8) break;
        const uint64_t len = be32(h);
        char type[5];
        for (int k = 0; k < 4; k++) type[k] = isprint(h[4 + k]) ? (char)h[4 + k] : '?';
        type[4] = 0;
        if (len > 0x7fffffffu || off + 12 + len > size) {
            snprintf(err, errlen, "%s: PNG chunk '%s' at byte %llu claims %llu bytes, more than the file's %llu", path,
                     type, (unsigned long long)off, (unsigned long long)len, (unsigned long long)size);
            rc = ST_INPUT;
            break;
        }
        bool letters = true;
        for (int k = 0; k < 4; k++) letters = letters && isalpha(h[4 + k]) && h[4 + k] < 128;
        if (!letters) {
            snprintf(err, errlen, "%s: PNG chunk at byte %llu has no chunk type (not four letters)", path,
                     (unsigned long long)off);
            rc = ST_INPUT;
            break;
        }
        const bool is_idat = !memcmp(type, "IDAT", 4);
        const bool zchunk = !memcmp(type, "zTXt", 4) || !memcmp(type, "iTXt", 4) || !memcmp(type, "iCCP", 4);
        if (is_idat && !have_ihdr) {
            snprintf(err, errlen, "%s: PNG chunk 'IDAT' at byte %llu comes before the header (IHDR)", path,
                     (unsigned long long)off);
            rc = ST_INPUT;
            break;
        }
        {
            uint32_t crc = crc32_update(0xffffffffu, h + 4, 4);
            unsigned char buf[65536];
            for (uint64_t done = 0; done < len;) {
                size_t n = (size_t)std::min<uint64_t>(sizeof buf, len - done);
                if (pread(fd, buf, n, (off_t)(off + 8 + done)) != (ssize_t)n) break;
                crc = crc32_update(crc, buf, n);
                if (is_idat) idat.feed(buf, n);
                if (zchunk && done == 0) { /* the fields before the zlib data fit the first block */
                    const long z0 = png_zdata_offset(type, buf, n);
                    if (z0 < 0) {
                        snprintf(err, errlen, "%s: PNG chunk '%s' at byte %llu: malformed fields", path, type,
                                 (unsigned long long)off);
                        rc = ST_INPUT;
                        break;
                    }
                    if (z0 > 0 && meta.start(PNG_INFLATED_META_MAX - meta_bytes)) meta.feed(buf + z0, n - (size_t)z0);
                } else if (zchunk && meta.on) {
                    meta.feed(buf, n);
                }
                done += n;
            }
            if (rc != 0) break;
            unsigned char c4[4];
            if (pread(fd, c4, 4, (off_t)(off + 8 + len)) != 4 || be32(c4) != (crc ^ 0xffffffffu)) {
                snprintf(err, errlen, "%s: PNG chunk '%s' at byte %llu: CRC error", path, type, (unsigned long long)off);
                rc = ST_INPUT;
                break;
            }
        }
        if (zchunk && meta.on) {
            const bool over = meta.out > PNG_INFLATED_META_MAX - meta_bytes;
            if (over || meta.failed || !meta.ended) {
                if (over)
                    snprintf(err, errlen,
                             "%s: PNG chunk '%s' at byte %llu: the compressed text and profiles inflate to more than "
                             "%llu MB",
                             path, type, (unsigned long long)off, (unsigned long long)(PNG_INFLATED_META_MAX >> 20));
                else
                    snprintf(err, errlen, "%s: PNG chunk '%s' at byte %llu: its compressed data is damaged", path, type,
                             (unsigned long long)off);
                rc = ST_INPUT;
                break;
            }
            meta_bytes += meta.out;
            meta.stop();
        }
        if (!memcmp(type, "IHDR", 4) && len >= 13 && pread(fd, h + 8, 13, (off_t)(off + 8)) == 13 && !have_ihdr) {
            have_ihdr = true;
            const int depth = h[16], colour = h[17];
            /* the channels OpenImageIO gives at the least: a palette expands to RGB, a tRNS
             * chunk may add alpha to any type, a depth under 8 is read as 8 bits */
            const int chans = colour == 2 || colour == 3 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1;
            rc = read_budget(path, be32(h + 8), be32(h + 12), chans, chans * (depth > 8 ? 2.0 : 1.0), err, errlen);
            if (rc != 0) break;
            raw = png_raw_bytes(be32(h + 8), be32(h + 12), depth, colour, h[20]);
            if (!idat.start(raw)) {
                snprintf(err, errlen, "%s: out of memory", path);
                rc = ST_NOMEM;
                break;
            }
        }
        if (is_idat && idat.failed) {
            snprintf(err, errlen, "%s: PNG chunk 'IDAT' at byte %llu: the image data is damaged (zlib: %s)", path,
                     (unsigned long long)off, idat.z.msg ? idat.z.msg : "invalid data");
            rc = ST_INPUT;
            break;
        }
        if (!memcmp(type, "IEND", 4)) break;
        off += 12 + len;
    }
    if (rc == 0 && have_ihdr && idat.out < raw) {
        snprintf(err, errlen, "%s: the PNG's image data ends after %llu of the %llu bytes its header declares", path,
                 (unsigned long long)idat.out, (unsigned long long)raw);
        rc = ST_INPUT;
    }
    /* a signature without a header: libpng, probed by OpenImageIO, prints its "hit end of file"
     * (a 10-byte file of the image fuzzer's corpus) */
    if (rc == 0 && !have_ihdr) {
        snprintf(err, errlen, "%s: the PNG has no header (IHDR)", path);
        rc = ST_INPUT;
    }
    return rc;
}

/* A WebP's canvas is bounded by the read limit before OpenImageIO sees the file: its WebP reader
 * (2.4.7) allocates the decoded canvas, width x height x 3 or 4 bytes, from the header before it
 * decodes anything, and it is tried on any file OpenImageIO does not recognise otherwise, so a
 * 28-byte lossless bitstream claiming 12663 x 10245 pixels cost 389 MB (the image fuzzer). The
 * header, as libwebp reads it (the WebP container and bitstream specifications): either a RIFF
 * container ("RIFF", size, "WEBP") whose first chunk is VP8X (flags, 3 reserved bytes, canvas
 * width - 1 and height - 1 in 24 bits each), VP8L or "VP8 ", or such a bitstream without the
 * container; VP8L: the signature 0x2f, then width - 1 and height - 1 in 14 bits each of a 32-bit
 * little-endian word; VP8 (lossy): a 3-byte frame tag, the start code 9d 01 2a, then width and
 * height in the low 14 bits of two 16-bit words. 0 for a file that is none of these or fits,
 * else ST_INPUT with read_budget's message (3 channels, the fewest a WebP decodes to). */
static int webp_precheck(const unsigned char h[40], ssize_t got, const char *path, char *err, size_t errlen)
{
    if (got < 10) return 0;
    const unsigned char *b = h; /* the bitstream or the first chunk's data */
    const char *kind = NULL;    /* "VP8X", "VP8L" or "VP8 " */
    if (got >= 30 && !memcmp(h, "RIFF", 4) && !memcmp(h + 8, "WEBP", 4)) {
        static const char *const kinds[3] = {"VP8X", "VP8L", "VP8 "};
        for (const char *k : kinds)
            if (!memcmp(h + 12, k, 4)) kind = k;
        b = h + 20;
    } else if (h[0] == 0x2f) {
        kind = "VP8L";
    } else if (h[3] == 0x9d && h[4] == 0x01 && h[5] == 0x2a) {
        kind = "VP8 ";
    }
    if (!kind) return 0;
    double w, hh;
    if (!strcmp(kind, "VP8X")) {
        w = 1.0 + (double)(b[4] | b[5] << 8 | b[6] << 16);
        hh = 1.0 + (double)(b[7] | b[8] << 8 | b[9] << 16);
    } else if (!strcmp(kind, "VP8L")) {
        if (b[0] != 0x2f) return 0;
        const uint32_t v = (uint32_t)b[1] | (uint32_t)b[2] << 8 | (uint32_t)b[3] << 16 | (uint32_t)b[4] << 24;
        w = 1.0 + (double)(v & 0x3fff);
        hh = 1.0 + (double)((v >> 14) & 0x3fff);
    } else {
        if (b[3] != 0x9d || b[4] != 0x01 || b[5] != 0x2a) return 0;
        w = (double)((b[6] | b[7] << 8) & 0x3fff);
        hh = (double)((b[8] | b[9] << 8) & 0x3fff);
    }
    return read_budget(path, w, hh, 3, 3.0, err, errlen);
}

static int32_t le32s(const unsigned char *p)
{
    return (int32_t)((uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24);
}

/* The value's size an OpenEXR attribute of a type OpenEXR parses must have (the OpenEXR file
 * layout, as OpenEXRCore 3.1 reads each type): a fixed size, or -1 for the types of variable size
 * (checked by exr_value_ok), or 0 for a type OpenEXR does not know (kept as opaque bytes). */
static int exr_fixed_size(const char *type)
{
    static const struct {
        const char *type;
        int size;
    } t[] = {{"box2i", 16},  {"box2f", 16},     {"chromaticities", 32}, {"compression", 1}, {"double", 8},
             {"envmap", 1},  {"float", 4},      {"int", 4},             {"keycode", 28},    {"lineOrder", 1},
             {"m33f", 36},   {"m33d", 72},      {"m44f", 64},           {"m44d", 128},      {"rational", 8},
             {"tiledesc", 9}, {"timecode", 8},  {"v2i", 8},             {"v2f", 8},         {"v2d", 16},
             {"v3i", 12},    {"v3f", 12},       {"v3d", 24},            {"chlist", -1},     {"floatvector", -1},
             {"preview", -1}, {"string", -1},   {"stringvector", -1}};
    for (const auto &e : t)
        if (!strcmp(type, e.type)) return e.size;
    return 0;
}

/* Whether a value of a variable-size type is whole as OpenEXR reads it; NULL when it is, else why
 * not. A channel list: each channel a name of 1 to maxlen bytes and its NUL, its pixel type (0
 * uint, 1 half, 2 float), pLinear (0 or 1) and 3 reserved bytes, x and y sampling (1 here:
 * OpenImageIO reads no subsampled channel), no name twice, the list's closing NUL its last byte. A
 * string vector: strings of a 32-bit length and that many bytes, filling the value exactly. A
 * preview: a width and height and 4 bytes a pixel, exactly. A float vector: 4 bytes a float. */
static const char *exr_value_ok(const char *type, const std::vector<unsigned char> &c, size_t maxlen, int *nch)
{
    const size_t n = c.size();
    if (!strcmp(type, "floatvector")) return n % 4 ? "its size is not a whole number of floats" : NULL;
    if (!strcmp(type, "preview")) {
        if (n < 8) return "it is shorter than its width and height";
        const uint64_t w = (uint32_t)le32s(c.data()), h = (uint32_t)le32s(c.data() + 4);
        return w * h == 0 || 8 + 4 * w * h != (uint64_t)n ? "its size is not 8 + 4 bytes a pixel of its width and height"
                                                           : NULL;
    }
    if (!strcmp(type, "stringvector")) {
        for (size_t k = 0; k < n;) {
            if (n - k < 4) return "a string's length runs past its end";
            const int32_t len = le32s(c.data() + k);
            if (len < 0 || (uint64_t)len > n - k - 4) return "a string runs past its end";
            k += 4 + (size_t)len;
        }
        return NULL;
    }
    if (strcmp(type, "chlist") != 0) return NULL; /* a string: any bytes */
    std::vector<std::string> names;
    for (size_t k = 0;;) {
        if (k >= n) return "it has no end";
        if (c[k] == 0) return k + 1 == n ? NULL : "bytes follow its end";
        const unsigned char *z = (const unsigned char *)memchr(c.data() + k, 0, n - k);
        if (!z || (size_t)(z - (c.data() + k)) > maxlen || (size_t)(z - c.data()) + 17 > n)
            return "a channel runs past its end";
        const unsigned char *f = z + 1;
        const int32_t pt = le32s(f), xs = le32s(f + 8), ys = le32s(f + 12);
        if (pt < 0 || pt > 2) return "a channel's pixel type is not 0, 1 or 2";
        if (f[4] > 1) return "a channel's pLinear is not 0 or 1";
        if (xs != 1 || ys != 1) return "a channel's sampling is not 1 (subsampled channels are not read)";
        std::string name((const char *)c.data() + k, (size_t)(z - (c.data() + k)));
        if (std::find(names.begin(), names.end(), name) != names.end()) return "a channel's name comes twice";
        names.push_back(name);
        k = (size_t)(z - c.data()) + 17;
        if (nch) (*nch)++;
    }
}

/* An OpenEXR file's headers are walked before OpenEXR sees them (the OpenEXR file layout:
 * magic 76 2f 31 01, a version word whose bit 10 allows names of 255 bytes instead of 31 and whose
 * bit 12 marks a multi-part file, then per part a list of attributes, each a NUL-terminated name
 * and type and a 32-bit little-endian size, closed by an empty name; a multi-part file's list of
 * headers is closed by an empty header). OpenEXRCore, as OpenImageIO opens it, reads an attribute
 * by its type and goes on after one it cannot parse from wherever that parse stopped, inside the
 * value, where any 4 bytes may be read as the next attribute's size (a 252-byte file found by the
 * image fuzzer: a channel list named 'chennels' whose channels ran past its size, after which a
 * "size" of 1.6 GB was allocated). So every attribute must be whole for its type, as OpenEXR
 * parses it (exr_fixed_size, exr_value_ok), and the walk here is then the walk OpenEXR makes. An
 * attribute whose size is negative or runs past the end of the file is refused (OpenEXR allocates
 * what the size says before it reads), a name given twice in a header (OpenEXR would read the
 * second into the first), and a part whose dataWindow and channel list exceed the read limit. 0
 * for headers that are sound, else ST_INPUT with a message (called by image_precheck below on the
 * open file). */
static int exr_precheck(int fd, uint64_t size, const unsigned char h[8], const char *path, char *err, size_t errlen)
{
    const bool multipart = (le32s(h + 4) & 0x1000) != 0;
    const size_t maxlen = (le32s(h + 4) & 0x400) ? 255 : 31;
    int rc = 0;
    uint64_t off = 8;
    for (int part = 0; rc == 0 && part < 65536; part++) {
        unsigned char a[520];
        int64_t w = -1, hh = -1;
        bool dw = false;
        int nch = 0;
        std::vector<std::string> seen;
        for (int attr = 0; rc == 0; attr++) {
            const ssize_t got = pread(fd, a, sizeof a, (off_t)off);
            if (got <= 0) {
                snprintf(err, errlen, "%s: the OpenEXR header ends at byte %llu, inside its attribute list", path,
                         (unsigned long long)off);
                rc = ST_INPUT;
                break;
            }
            if (a[0] == 0) { /* the end of this header's attributes */
                off += 1;
                break;
            }
            const unsigned char *n0 = (const unsigned char *)memchr(a, 0, (size_t)got);
            const unsigned char *t0 = n0 ? (const unsigned char *)memchr(n0 + 1, 0, (size_t)(a + got - n0 - 1)) : NULL;
            if (!n0 || !t0 || (size_t)(n0 - a) > maxlen || t0 == n0 + 1 || (size_t)(t0 - n0 - 1) > maxlen ||
                t0 + 5 > a + got) {
                snprintf(err, errlen,
                         "%s: OpenEXR attribute at byte %llu: its name or type is empty, longer than %zu bytes or not "
                         "terminated",
                         path, (unsigned long long)off, maxlen);
                rc = ST_INPUT;
                break;
            }
            const char *name = (const char *)a, *type = (const char *)n0 + 1;
            char shown[65]; /* the name as a message may show it */
            size_t ns = 0;
            for (; name[ns] && ns < 64; ns++) shown[ns] = isprint((unsigned char)name[ns]) ? name[ns] : '?';
            shown[ns] = 0;
            const int32_t len = le32s(t0 + 1);
            const uint64_t value = off + (uint64_t)(t0 + 5 - a);
            if (len < 0 || value + (uint64_t)len > size) {
                snprintf(err, errlen, "%s: OpenEXR attribute '%s' at byte %llu claims %lld bytes, more than the file's %llu",
                         path, shown, (unsigned long long)off, (long long)len, (unsigned long long)size);
                rc = ST_INPUT;
                break;
            }
            if (std::find(seen.begin(), seen.end(), name) != seen.end()) {
                snprintf(err, errlen, "%s: OpenEXR attribute '%s' at byte %llu: a second attribute of that name", path,
                         shown, (unsigned long long)off);
                rc = ST_INPUT;
                break;
            }
            seen.push_back(name);
            if (!strcmp(name, "dataWindow") && (strcmp(type, "box2i") != 0 || len != 16)) {
                snprintf(err, errlen, "%s: OpenEXR attribute 'dataWindow' at byte %llu is not a box2i of 16 bytes", path,
                         (unsigned long long)off);
                rc = ST_INPUT;
                break;
            }
            const int fixed = exr_fixed_size(type);
            const char *why = NULL;
            if (fixed > 0 && len != fixed) {
                why = "its size is not its type's";
            } else if (fixed < 0) {
                std::vector<unsigned char> c((size_t)len);
                if (len > 0 && pread(fd, c.data(), (size_t)len, (off_t)value) != (ssize_t)len) why = "it cannot be read";
                else why = exr_value_ok(type, c, maxlen, !strcmp(name, "channels") ? &nch : NULL);
            } else if (!strcmp(name, "dataWindow")) { /* a box2i of 16 bytes (above) */
                unsigned char b[16];
                dw = true;
                if (pread(fd, b, 16, (off_t)value) == 16) {
                    w = (int64_t)le32s(b + 8) - le32s(b) + 1;
                    hh = (int64_t)le32s(b + 12) - le32s(b + 4) + 1;
                }
            }
            if (why) {
                snprintf(err, errlen, "%s: OpenEXR attribute '%s' at byte %llu, a %.31s: %s", path, shown,
                         (unsigned long long)off, type, why);
                rc = ST_INPUT;
                break;
            }
            off = value + (uint64_t)len;
        }
        /* the header's two required attributes that size its pixels (OpenEXR's file layout:
         * every part has them; OpenEXR refuses a header without them only once it has read it all) */
        if (rc == 0 && (w < 1 || hh < 1 || nch < 1)) {
            snprintf(err, errlen, "%s: the OpenEXR header%s has %s", path, multipart ? " of a part" : "",
                     nch < 1 ? "no 'channels' list with a channel" : !dw ? "no 'dataWindow'"
                                                                       : "an empty or inverted 'dataWindow'");
            rc = ST_INPUT;
        }
        if (rc == 0)
            rc = read_budget(path, (double)w, (double)hh, nch, 4.0 * nch, err, errlen);
        if (rc != 0 || !multipart) break;
        unsigned char z;
        if (pread(fd, &z, 1, (off_t)off) != 1 || z == 0) break; /* the empty header: no more parts */
    }
    return rc;
}

/* The file opened once (a regular file, as fileio_open_input has it) and its first bytes read: a
 * PNG or an OpenEXR goes through its own precheck above on that descriptor, a WebP's canvas is
 * put to the read budget, any other format goes straight to OpenImageIO; *is_exr: an OpenEXR. 0, or the status of fileio_open_input or of the precheck. */
static int image_precheck(const char *path, bool *is_exr, char *err, size_t errlen)
{
    *is_exr = false;
    const int fd = fileio_open_input(path, "image", err, errlen);
    if (fd < 0) return fd;
    struct stat st;
    unsigned char h[40] = {0};
    int rc = 0;
    const ssize_t got = fstat(fd, &st) == 0 ? pread(fd, h, sizeof h, 0) : -1;
    if (got >= 8 && !memcmp(h, "\x89PNG\r\n\x1a\n", 8)) {
        rc = png_precheck(fd, (uint64_t)st.st_size, path, err, errlen);
    } else if (got >= 8 && !memcmp(h, "\x76\x2f\x31\x01", 4)) {
        *is_exr = true;
        rc = exr_precheck(fd, (uint64_t)st.st_size, h, path, err, errlen);
    } else {
        rc = webp_precheck(h, got, path, err, errlen);
    }
    close(fd);
    return rc;
}

/* OpenImageIO 2.4.7's OpenEXR reader tells OpenEXR the file's size as its IOProxy's tell(), the
 * position, 0 when it opens: OpenEXR then takes the size as unknown and its own checks of what a
 * header claims against the file (an attribute, a string of a vector, a preview, the chunk table)
 * are off. An OpenEXR is opened through this proxy, whose tell() is the file's size; that reader
 * reads only by offset (pread), so the position serves nothing else. */
class exr_sized_file final : public OIIO::Filesystem::IOFile {
public:
    explicit exr_sized_file(const std::string &p) : IOFile(p, OIIO::Filesystem::IOProxy::Read) {}
    int64_t tell() override { return (int64_t)size(); }
};

/* Names in natural order: runs of digits compared as numbers (cov.2 before cov.10), ties by strcmp. */
static bool natural_less(const std::string &a, const std::string &b)
{
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (isdigit((unsigned char)a[i]) && isdigit((unsigned char)b[j])) {
            size_t i1 = i, j1 = j;
            while (i1 < a.size() && a[i1] == '0') i1++;
            while (j1 < b.size() && b[j1] == '0') j1++;
            size_t i2 = i1, j2 = j1;
            while (i2 < a.size() && isdigit((unsigned char)a[i2])) i2++;
            while (j2 < b.size() && isdigit((unsigned char)b[j2])) j2++;
            if (i2 - i1 != j2 - j1) return i2 - i1 < j2 - j1;
            const int c = a.compare(i1, i2 - i1, b, j1, j2 - j1);
            if (c != 0) return c < 0;
            i = i2, j = j2;
        } else {
            if (a[i] != b[j]) return (unsigned char)a[i] < (unsigned char)b[j];
            i++, j++;
        }
    }
    if (i < a.size() || j < b.size()) return j < b.size() && i >= a.size();
    return a < b;
}

/* A buffer of n bytes that free() releases. One of several MB is aligned to 2 MB and asked to be
 * backed by transparent huge pages (where the kernel has them on madvise): its first touch then
 * faults once per 2 MB rather than once per 4 KB page, and on these virtual machines a fault of
 * fresh memory cost more than decoding into it (docs/benchmarks.md, "The streak read"). */
static void *big_alloc(size_t n)
{
    const size_t huge = (size_t)2 << 20;
    if (n < 2 * huge) return malloc(n);
    void *p = nullptr;
    if (posix_memalign(&p, huge, n) != 0) return nullptr;
    madvise(p, n / huge * huge, MADV_HUGEPAGE); /* advice: on failure the pages are small ones */
    return p;
}

/* image_io_read (prefix NULL: every channel, extras as planes, alpha kept) and
 * image_io_read_interleaved (prefix: the extras so named, side by side in one block, no alpha).
 * A scanline OpenEXR is decoded a band of rows at a time (BAND_ROWS, a multiple of every OpenEXR
 * compression's lines per chunk: 1, 16, 32) into one small buffer, each band spread at once into
 * RGB, alpha and the extras while it is in cache; a tiled OpenEXR and any other format are
 * decoded whole. *nonfinite: the interleaved read met a value that is not finite (then img is
 * freed and the caller reads again the plain way for the message). */
/* Whether a file's coding loses information beyond its bit depth: JPEG (chroma subsampled, DCT
 * coefficients quantised), JPEG 2000 and HEIF (lossy as usually written), WebP (taken as lossy: its
 * lossless mode is not told apart), and an OpenEXR compressed with DWAA/DWAB, B44/B44A or PXR24. */
static bool lossy_coding(const char *format, const OIIO::ImageSpec &spec)
{
    const std::string f = format ? format : "";
    if (f == "jpeg" || f == "jpeg2000" || f == "heif" || f == "webp") return true;
    if (f != "openexr") return false;
    std::string c = spec.get_string_attribute("compression");
    for (char &ch : c) ch = (char)std::tolower((unsigned char)ch);
    return c.rfind("dwa", 0) == 0 || c.rfind("b44", 0) == 0 || c == "pxr24";
}

static int read_impl(const char *path, const char *prefix, image_io_image *img, bool *nonfinite, char *err,
                     size_t errlen)
{
    memset(img, 0, sizeof *img);
    set_oiio_limits();
    bool is_exr = false;
    const int pre = image_precheck(path, &is_exr, err, errlen); /* also: a regular file, opened without blocking */
    if (pre != 0) return pre == ST_NOMEM ? ST_NOMEM : ST_INPUT;
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1); /* keep 8-bit colour as stored */
    std::unique_ptr<exr_sized_file> exr_io(is_exr ? new exr_sized_file(path) : nullptr); /* outlives `in` */
    OIIO::Filesystem::IOProxy *proxy = exr_io.get();
    /* through the configuration: OpenImageIO 2.4.7's open() does not use its proxy argument when a
     * configuration is given */
    if (proxy) config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        set_err(err, errlen, std::string(path) + ": cannot read image: " + tidy(OIIO::geterror()));
        return -1;
    }
    const OIIO::ImageSpec spec = in->spec();
    img->lossy = lossy_coding(in->format_name(), spec) ? 1 : 0;
    const int w = spec.width, h = spec.height, nc = spec.nchannels;
    if (w <= 0 || h <= 0 || nc <= 0 || spec.depth > 1) {
        set_err(err, errlen, std::string(path) + ": unsupported image layout");
        return -1;
    }
    if (read_budget(path, w, h, nc, (double)spec.pixel_bytes(), err, errlen) != 0) return -1;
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
    /* the extra channels, their names checked in the file's order (every one, kept or not) */
    std::vector<int> keep;
    for (int c = 0; c < nc; c++) {
        if (c == ch_r || c == ch_g || c == ch_b || c == ch_a || c == ch_y) continue;
        const std::string &n = spec.channelnames[(size_t)c];
        bool dup = false;
        for (int k : keep) dup = dup || spec.channelnames[(size_t)k] == n;
        for (int k = 0; k < c && !dup; k++) /* one not kept of the same name */
            dup = k != ch_r && k != ch_g && k != ch_b && k != ch_a && k != ch_y && spec.channelnames[(size_t)k] == n;
        if (n.empty() || n.size() >= IMAGE_IO_NAME_MAX || dup) {
            set_err(err, errlen, std::string(path) + ": bad or duplicate channel name '" + n + "'");
            return -1;
        }
        if (!prefix || n.compare(0, strlen(prefix), prefix) == 0) keep.push_back(c);
    }
    /* the names are distinct (above) and natural_less is a total order on them, so std::sort's order
     * is the only one; not std::stable_sort, whose buffer is a nothrow allocation it silently does
     * without (make test-fault: its failure must be an out-of-memory exit) */
    if (prefix)
        std::sort(keep.begin(), keep.end(),
                  [&](int a, int b) { return natural_less(spec.channelnames[(size_t)a], spec.channelnames[(size_t)b]); });

    const size_t npix = (size_t)w * (size_t)h, nk = keep.size();
    /* every value below is written by the spreading: malloc, not calloc (no pass over fresh memory) */
    auto oom = [&]() {
        image_io_free(img);
        set_err(err, errlen, std::string(path) + ": out of memory");
        return ST_NOMEM;
    };
    img->width = w;
    img->height = h;
    img->rgb = (float *)big_alloc(3 * npix * sizeof(float));
    if (!img->rgb) return oom();
    const bool with_alpha = ch_a >= 0 && !prefix;
    if (with_alpha && !(img->alpha = (float *)malloc(npix * sizeof(float)))) return oom();
    if (nk) {
        img->extra = (image_io_channel *)calloc(nk, sizeof(image_io_channel));
        if (!img->extra) return oom();
        if (prefix && !(img->extra_block = (float *)big_alloc(npix * nk * sizeof(float)))) return oom();
        for (size_t k = 0; k < nk; k++) {
            image_io_channel *c = &img->extra[k];
            snprintf(c->name, sizeof c->name, "%s", spec.channelnames[(size_t)keep[k]].c_str());
            c->data = prefix ? img->extra_block + k : (float *)big_alloc(npix * sizeof(float));
            c->stride = prefix ? nk : 1;
            img->nextra = (int)k + 1;
            if (!c->data) return oom();
        }
    }

    /* a file whose every channel is float is read as it is stored (TypeDesc::UNKNOWN, the file's own
     * type: the same bits); asking for FLOAT would take OpenImageIO's path of a temporary buffer and
     * a conversion pass, 24 ms more of the seed EXR's read */
    bool all_float = spec.format == OIIO::TypeDesc::FLOAT;
    for (const OIIO::TypeDesc &t : spec.channelformats) all_float = all_float && t == OIIO::TypeDesc::FLOAT;
    const OIIO::TypeDesc type = as_u8 ? OIIO::TypeDesc::UINT8 : all_float ? OIIO::TypeDesc::UNKNOWN : OIIO::TypeDesc::FLOAT;
    const size_t vsize = as_u8 ? 1 : sizeof(float);
    enum { BAND_ROWS = 32 };
    /* bands for an OpenEXR only: OpenImageIO's other readers (JPEG, for one) allocate a buffer of
     * the whole image on every read_scanlines call, so a 54 x 65296 JPEG of 707 bytes read in bands
     * cost 2040 such buffers (the image fuzzer's timeout: 135 s under ASan, which fills each freed
     * one); they are read whole, as before the bands */
    const int band = spec.tile_width > 0 || !is_exr ? h : std::min(h, (int)BAND_ROWS);
    std::unique_ptr<unsigned char[]> scratch(new unsigned char[(size_t)band * (size_t)w * (size_t)nc * vsize]);
    const float *buf = (const float *)scratch.get();
    const uint8_t *buf8 = scratch.get();
    float lut[256];
    for (int i = 0; i < 256; i++) lut[i] = image_io_srgb_to_linear((float)i / 255.0f);
    auto colour = [&](size_t k) -> float { return as_u8 ? lut[buf8[k]] : linear ? buf[k] : image_io_srgb_to_linear(buf[k]); };
    auto raw = [&](size_t k) -> float { return as_u8 ? (float)buf8[k] / 255.0f : buf[k]; };
    for (int y0 = 0; y0 < h; y0 += band) {
        const int y1 = std::min(h, y0 + band);
        const bool ok = spec.tile_width > 0 ? in->read_image(0, 0, 0, nc, type, scratch.get())
                                            : in->read_scanlines(0, 0, spec.y + y0, spec.y + y1, spec.z, 0, nc, type,
                                                                 scratch.get());
        if (!ok) {
            image_io_free(img);
            set_err(err, errlen, std::string(path) + ": cannot read pixels: " + tidy(in->geterror()));
            return -1;
        }
        const size_t p0 = (size_t)y0 * (size_t)w, n = (size_t)(y1 - y0) * (size_t)w;
        if (prefix && !as_u8 && !image_io_all_finite(buf, n * (size_t)nc)) {
            image_io_free(img);
            *nonfinite = true;
            return ST_INPUT;
        }
        float *rgb = img->rgb + 3 * p0;
        if (linear && !as_u8) { /* float: RGB as it is */
            const float *src = buf;
            for (size_t p = 0; p < n; p++, src += nc) {
                rgb[3 * p + 0] = src[ch_r];
                rgb[3 * p + 1] = src[ch_g];
                rgb[3 * p + 2] = src[ch_b];
            }
        } else {
            for (size_t p = 0; p < n; p++) {
                const size_t k = p * (size_t)nc;
                rgb[3 * p + 0] = colour(k + (size_t)ch_r);
                rgb[3 * p + 1] = colour(k + (size_t)ch_g);
                rgb[3 * p + 2] = colour(k + (size_t)ch_b);
            }
        }
        if (with_alpha)
            for (size_t p = 0; p < n; p++) img->alpha[p0 + p] = raw(p * (size_t)nc + (size_t)ch_a);
        if (prefix) { /* pixel by pixel: the block's pixel is one run of nk values */
            float *dst = img->extra_block + p0 * nk;
            for (size_t p = 0; p < n; p++, dst += nk)
                for (size_t k = 0; k < nk; k++) dst[k] = raw(p * (size_t)nc + (size_t)keep[k]);
        } else { /* plane by plane over the band (in cache) */
            for (size_t k = 0; k < nk; k++) {
                float *plane = img->extra[k].data + p0;
                const size_t c = (size_t)keep[k];
                for (size_t p = 0; p < n; p++) plane[p] = raw(p * (size_t)nc + c);
            }
        }
    }
    in->close();
    return 0;
}

static int image_io_read_impl(const char *path, image_io_image *img, char *err, size_t errlen)
{
    bool nonfinite = false;
    return read_impl(path, nullptr, img, &nonfinite, err, errlen);
}

static int image_io_read_interleaved_impl(const char *path, const char *prefix, image_io_image *img, char *err,
                                          size_t errlen)
{
    bool nonfinite = false;
    int rc = read_impl(path, prefix ? prefix : "", img, &nonfinite, err, errlen);
    if (rc == 0 || !nonfinite) return rc;
    /* a value that is not finite somewhere: the message of the plain read's check, which names the
     * first such value in its own order (RGB, alpha, the extras as the file has them) */
    image_io_image all;
    rc = read_impl(path, nullptr, &all, &nonfinite, err, errlen);
    if (rc == 0) {
        rc = image_io_check_finite(&all, path, err, errlen);
        image_io_free(&all);
        if (rc == 0) { /* cannot be: the same values; said rather than passed */
            set_err(err, errlen, std::string(path) + ": a value that is not finite");
            rc = ST_INPUT;
        }
    }
    return rc;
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

extern "C" int image_io_read_interleaved(const char *path, const char *prefix, image_io_image *img, char *err,
                                         size_t errlen)
{
    try {
        return image_io_read_interleaved_impl(path, prefix, img, err, errlen);
    } catch (const std::bad_alloc &) {
        image_io_free(img);
        set_err(err, errlen, std::string(path ? path : "image") + ": out of memory");
        return ST_NOMEM;
    }
}

static int image_io_write_file_impl(const char *path, const image_io_image *img, char *err, size_t errlen);

/* Encode one image of spec's size and channels from data (of type) into memory, then write the
 * bytes to path through fileio_write_bytes: every image file is written so (the writers of
 * OpenImageIO for PNG, PPM, JPEG do not report a failed write, and libjpeg prints on one). */
static int encode_to_file(const char *path, OIIO::ImageSpec spec, OIIO::TypeDesc type, const void *data, char *err,
                          size_t errlen)
{
    auto fail = [&](const std::string &msg) {
        set_err(err, errlen, "cannot encode image: " + tidy(msg));
        return -1;
    };
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput sink(bytes);
    void *proxy = &sink;
    spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    auto out = OIIO::ImageOutput::create(path);
    if (!out) return fail(OIIO::geterror());
    if (!out->supports("ioproxy")) return fail("the writer for ." + lower_ext(path) + " cannot encode into memory");
    if (!out->open(path, spec)) return fail(out->geterror());
    if (!out->write_image(type, data)) {
        std::string m = out->geterror();
        out->close();
        return fail(m);
    }
    if (!out->close()) return fail(out->geterror());
    out.reset();
    return fileio_write_bytes(path, bytes.data(), bytes.size(), err, errlen);
}

extern "C" int image_io_write8_file(const char *path, int w, int h, const uint8_t *rgb8, int quality, char *err,
                                    size_t errlen)
{
    try {
        const std::string ext = lower_ext(path);
        const bool jpg = ext == "jpg" || ext == "jpeg";
        if (!jpg && ext != "png" && ext != "ppm") {
            set_err(err, errlen, std::string(path) + ": not an 8-bit image format (.png, .jpg or .ppm)");
            return -1;
        }
        if (!rgb8 || w <= 0 || h <= 0 || quality < 1 || quality > 100) {
            set_err(err, errlen, std::string(path) + ": nothing to write (empty image or bad quality)");
            return -1;
        }
        OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
        spec.attribute("oiio:ColorSpace", "sRGB");
        if (jpg) spec.attribute("Compression", "jpeg:" + std::to_string(quality));
        if (ext == "ppm") spec.attribute("pnm:binary", 1);
        return encode_to_file(path, spec, OIIO::TypeDesc::UINT8, rgb8, err, errlen);
    } catch (const std::bad_alloc &) {
        set_err(err, errlen, std::string(path) + ": out of memory");
        return ST_NOMEM;
    }
}

extern "C" int image_io_write16_file(const char *path, int w, int h, const uint16_t *grey16, char *err, size_t errlen)
{
    try {
        if (lower_ext(path) != "png") {
            set_err(err, errlen, std::string(path) + ": a 16-bit grey image is written as .png only");
            return -1;
        }
        if (!grey16 || w <= 0 || h <= 0) {
            set_err(err, errlen, std::string(path) + ": nothing to write (empty image)");
            return -1;
        }
        OIIO::ImageSpec spec(w, h, 1, OIIO::TypeDesc::UINT16); /* values as given: no transfer curve */
        return encode_to_file(path, spec, OIIO::TypeDesc::UINT16, grey16, err, errlen);
    } catch (const std::bad_alloc &) {
        set_err(err, errlen, std::string(path) + ": out of memory");
        return ST_NOMEM;
    }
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
        /* RLE: the coverage mattes are mostly runs of zeros; 10 % larger than zip on the seed and
         * decoded in a fifth of its time (docs/tradeoffs.md, "EXR compression") */
        spec.attribute("compression", "rle");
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
            for (int i = 0; i < nextra; i++) o[k++] = image_io_value(&img->extra[i], p);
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

    return encode_to_file(path, spec, exr ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8,
                          exr ? (const void *)fbuf.data() : (const void *)bbuf.data(), err, errlen);
}
