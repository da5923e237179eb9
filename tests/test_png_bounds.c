/* test_png_bounds.c — a PNG's zlib streams are bounded before libpng inflates them (issue 22,
 * item 7): the compressed text and colour profiles (zTXt, iTXt, iCCP) may inflate to 16 MB in
 * all, and the image data (IDAT) must hold the bytes its header declares. The files are made
 * here with zlib's own deflate and CRC-32, their sizes from the PNG specification (2nd ed.,
 * 7.2 scanlines and filter bytes, 8.2 Adam7's seven passes), not from the reader's code. */
#include <criterion/criterion.h>
#include <malloc.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "breakshot/breakshot.h"
#include "image_io.h"
#include "testutil.h"

typedef struct {
    unsigned char *p;
    size_t n, cap;
} buf;

static void put(buf *b, const void *d, size_t n)
{
    if (b->n + n > b->cap) {
        b->cap = 2 * (b->n + n) + 64;
        b->p = realloc(b->p, b->cap);
        cr_assert_not_null(b->p);
    }
    memcpy(b->p + b->n, d, n);
    b->n += n;
}

static void put32(buf *b, uint32_t v)
{
    unsigned char c[4] = {(unsigned char)(v >> 24), (unsigned char)(v >> 16), (unsigned char)(v >> 8),
                          (unsigned char)v};
    put(b, c, 4);
}

static void chunk(buf *b, const char *type, const unsigned char *d, size_t n)
{
    put32(b, (uint32_t)n);
    put(b, type, 4);
    if (n) put(b, d, n);
    uLong crc = crc32(0, (const Bytef *)type, 4);
    if (n) crc = crc32(crc, d, (uInt)n);
    put32(b, (uint32_t)crc);
}

/* the zlib stream of n bytes of the byte c, deflated in 1 MiB blocks */
static buf deflated(size_t n, unsigned char c)
{
    static unsigned char block[1 << 20];
    memset(block, c, sizeof block);
    buf out = {0};
    z_stream z;
    memset(&z, 0, sizeof z);
    cr_assert_eq(deflateInit(&z, 9), Z_OK);
    unsigned char o[1 << 16];
    for (size_t left = n;;) {
        size_t k = left < sizeof block ? left : sizeof block;
        left -= k;
        z.next_in = block;
        z.avail_in = (uInt)k;
        const int flush = left == 0 ? Z_FINISH : Z_NO_FLUSH;
        int r;
        do {
            z.next_out = o;
            z.avail_out = sizeof o;
            r = deflate(&z, flush);
            put(&out, o, sizeof o - z.avail_out);
        } while (z.avail_out == 0);
        if (flush == Z_FINISH) {
            cr_assert_eq(r, Z_STREAM_END);
            break;
        }
    }
    deflateEnd(&z);
    return out;
}

static buf zlib_of(const unsigned char *raw, size_t n)
{
    buf out = {0};
    uLongf len = compressBound(n);
    out.p = malloc(len);
    cr_assert_eq(compress2(out.p, &len, raw, n, 9), Z_OK);
    out.n = out.cap = len;
    return out;
}

static void header(buf *b, uint32_t w, uint32_t h, int depth, int colour, int interlace)
{
    put(b, "\x89PNG\r\n\x1a\n", 8);
    unsigned char d[13];
    for (int k = 0; k < 4; k++) {
        d[k] = (unsigned char)(w >> (24 - 8 * k));
        d[4 + k] = (unsigned char)(h >> (24 - 8 * k));
    }
    d[8] = (unsigned char)depth, d[9] = (unsigned char)colour, d[10] = 0, d[11] = 0, d[12] = (unsigned char)interlace;
    chunk(b, "IHDR", d, 13);
}

/* channel c of pixel (x, y) of the test pattern: 0 or 255, so that its sRGB decoding is exact */
static unsigned char pattern(int x, int y, int c) { return (x + 2 * y + c) % 3 == 0 ? 255 : 0; }

/* the scanlines of a w x h 8-bit RGB image (filter 0 on each), in Adam7's pass order when
 * interlaced: pass k takes the pixels x0 + i dx, y0 + j dy (PNG 2nd ed., 8.2) */
static buf scanlines(int w, int h, int interlace)
{
    static const int x0[7] = {0, 4, 0, 2, 0, 1, 0}, y0[7] = {0, 0, 4, 0, 2, 0, 1};
    static const int dx[7] = {8, 8, 4, 4, 2, 2, 1}, dy[7] = {8, 8, 8, 4, 4, 2, 2};
    buf raw = {0};
    const int passes = interlace ? 7 : 1;
    for (int k = 0; k < passes; k++) {
        const int ax = interlace ? x0[k] : 0, ay = interlace ? y0[k] : 0;
        const int sx = interlace ? dx[k] : 1, sy = interlace ? dy[k] : 1;
        if (ax >= w) continue; /* an empty pass has no scanlines, so no filter bytes */
        for (int y = ay; y < h; y += sy) {
            put(&raw, "", 1);
            for (int x = ax; x < w; x += sx)
                for (int c = 0; c < 3; c++) {
                    unsigned char v = pattern(x, y, c);
                    put(&raw, &v, 1);
                }
        }
    }
    return raw;
}

static char *write_png(const char *dir, const char *name, const buf *b)
{
    char p[1024];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "wb");
    cr_assert_not_null(f);
    cr_assert_eq(fwrite(b->p, 1, b->n, f), b->n);
    cr_assert_eq(fclose(f), 0);
    return strdup(p);
}

/* a 4 x 4 image (the pattern) with the chunks `extra` between its header and its data */
static buf small_png(const buf *extra)
{
    buf b = {0};
    header(&b, 4, 4, 8, 2, 0);
    if (extra && extra->n) put(&b, extra->p, extra->n);
    buf raw = scanlines(4, 4, 0);
    buf z = zlib_of(raw.p, raw.n);
    chunk(&b, "IDAT", z.p, z.n);
    chunk(&b, "IEND", NULL, 0);
    free(raw.p);
    free(z.p);
    return b;
}

static void expect_pattern(const bs_image *img, int w, int h)
{
    cr_assert_eq(img->width, w);
    cr_assert_eq(img->height, h);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int c = 0; c < 3; c++)
                cr_assert_eq(img->rgb[3 * (y * w + x) + c], pattern(x, y, c) ? 1.0f : 0.0f, "pixel (%d, %d) channel %d",
                             x, y, c);
}

/* reads path: BS_OK with the 4 x 4 pattern when want is NULL, else BS_ERR_INPUT with want in the
 * message */
static void expect_read(const char *path, const char *want, int w, int h)
{
    bs_image img;
    bs_error e;
    bs_status s = bs_image_read(path, &img, &e);
    if (!want) {
        cr_assert_eq(s, BS_OK, "%s", e.message);
        expect_pattern(&img, w, h);
        bs_image_free(&img);
    } else {
        cr_assert_eq(s, BS_ERR_INPUT, "%s: status %d, want '%s'", path, s, want);
        cr_assert(strstr(e.message, want), "%s: want '%s'", e.message, want);
    }
}

/* a text or profile chunk: the fields, then the zlib stream z */
static void text_chunk(buf *b, const char *type, const char *fields, size_t nfields, const buf *z)
{
    buf d = {0};
    put(&d, fields, nfields);
    if (z) put(&d, z->p, z->n);
    chunk(b, type, d.p, d.n);
    free(d.p);
}

Test(hostile_png, compressed_text_and_profiles_inflate_to_16_mb_in_all)
{
    char *dir = tu_tempdir();
    const size_t MiB = (size_t)1 << 20;
    buf bomb = deflated(64 * MiB, 0), seven = deflated(7 * MiB, 'a');
    /* zTXt: keyword\0, method 0; iTXt: keyword\0, flag 1, method 0, language\0, translated\0;
     * iCCP: name\0, method 0. At byte 33: after the signature (8) and IHDR (25). */
    struct {
        const char *type, *fields;
        size_t nfields;
    } kinds[] = {{"zTXt", "Comment\0", 9}, {"iTXt", "Comment\0\1\0\0", 12}, {"iCCP", "icc\0", 5}};
    for (int k = 0; k < 3; k++) {
        buf extra = {0};
        text_chunk(&extra, kinds[k].type, kinds[k].fields, kinds[k].nfields, &bomb);
        buf b = small_png(&extra);
        char name[32];
        snprintf(name, sizeof name, "bomb-%s.png", kinds[k].type);
        char *p = write_png(dir, name, &b);
        char want[160];
        snprintf(want, sizeof want, "PNG chunk '%s' at byte 33: the compressed text and profiles inflate to more than 16 MB",
                 kinds[k].type);
        expect_read(p, want, 4, 4);
        free(p), free(b.p), free(extra.p);
    }
    /* two zTXt chunks of 7 MiB (14 MiB in all): read; three (21 MiB): the third is refused */
    buf two = {0}, three = {0};
    size_t third_at = 33;
    for (int k = 0; k < 3; k++) {
        buf one = {0};
        text_chunk(&one, "zTXt", "Comment\0", 9, &seven);
        if (k < 2) put(&two, one.p, one.n), third_at += one.n;
        put(&three, one.p, one.n);
        free(one.p);
    }
    buf b2 = small_png(&two), b3 = small_png(&three);
    char *p2 = write_png(dir, "two.png", &b2), *p3 = write_png(dir, "three.png", &b3);
    expect_read(p2, NULL, 4, 4);
    char want[160];
    snprintf(want, sizeof want, "PNG chunk 'zTXt' at byte %zu: the compressed text and profiles inflate to more than 16 MB",
             third_at);
    expect_read(p3, want, 4, 4);
    /* an uncompressed iTXt is not inflated; a damaged zlib stream in a zTXt is refused */
    buf plain = {0}, damaged = {0};
    text_chunk(&plain, "iTXt", "Comment\0\0\0\0\0plain text", 22, NULL);
    buf cut = seven;
    cut.n = seven.n / 2; /* the stream stops in the middle */
    text_chunk(&damaged, "zTXt", "Comment\0", 9, &cut);
    buf bp = small_png(&plain), bd = small_png(&damaged);
    char *pp = write_png(dir, "plain.png", &bp), *pd = write_png(dir, "damaged.png", &bd);
    expect_read(pp, NULL, 4, 4);
    expect_read(pd, "PNG chunk 'zTXt' at byte 33: its compressed data is damaged", 4, 4);
    free(p2), free(p3), free(pp), free(pd), free(b2.p), free(b3.p), free(bp.p), free(bd.p);
    free(two.p), free(three.p), free(plain.p), free(damaged.p), free(bomb.p), free(seven.p), free(dir);
}

/* an image of w x h pixels, 8-bit RGB, whose data is the scanlines less `short_by` bytes */
static char *image_png(const char *dir, const char *name, int w, int h, int interlace, size_t short_by, size_t *raw_n)
{
    buf b = {0};
    header(&b, (uint32_t)w, (uint32_t)h, 8, 2, interlace);
    buf raw = scanlines(w, h, interlace);
    *raw_n = raw.n;
    buf z = zlib_of(raw.p, raw.n - short_by);
    chunk(&b, "IDAT", z.p, z.n);
    chunk(&b, "IEND", NULL, 0);
    char *p = write_png(dir, name, &b);
    free(raw.p), free(z.p), free(b.p);
    return p;
}

Test(hostile_png, image_data_must_hold_what_the_header_declares)
{
    char *dir = tu_tempdir();
    size_t n;
    char want[200];
    /* whole images read, plain and interlaced (7 x 5: Adam7's passes 2 and 4 have one column,
     * 11 x 9 every pass some pixels, 1 x 1 only the first pass) */
    const int sizes[][2] = {{4, 4}, {7, 5}, {11, 9}, {1, 1}};
    for (int il = 0; il < 2; il++)
        for (int k = 0; k < 4; k++) {
            const int w = sizes[k][0], h = sizes[k][1];
            char name[64];
            snprintf(name, sizeof name, "whole-%d-%dx%d.png", il, w, h);
            char *p = image_png(dir, name, w, h, il, 0, &n);
            expect_read(p, NULL, w, h);
            free(p);
            /* one byte short: refused before libpng, with both counts */
            snprintf(name, sizeof name, "short-%d-%dx%d.png", il, w, h);
            p = image_png(dir, name, w, h, il, 1, &n);
            snprintf(want, sizeof want, "the PNG's image data ends after %zu of the %zu bytes its header declares", n - 1, n);
            expect_read(p, want, w, h);
            free(p);
        }
    /* 4096 x 4096 pixels declared (within the read limit), 1000 bytes of data: 4096 rows of
     * 1 + 3 * 4096 bytes */
    buf b = {0};
    header(&b, 4096, 4096, 8, 2, 0);
    static unsigned char zeros[1000];
    buf z = zlib_of(zeros, sizeof zeros);
    chunk(&b, "IDAT", z.p, z.n);
    chunk(&b, "IEND", NULL, 0);
    char *p = write_png(dir, "huge.png", &b);
    snprintf(want, sizeof want, "the PNG's image data ends after 1000 of the %llu bytes its header declares",
             4096ULL * (1 + 3 * 4096ULL));
    expect_read(p, want, 0, 0);
    free(p), free(z.p);
    /* a damaged zlib stream (a block of the reserved type 3) */
    b.n = 0;
    header(&b, 4, 4, 8, 2, 0);
    static const unsigned char bad[] = {0x78, 0x9c, 0xff, 0xff, 0xff, 0xff};
    chunk(&b, "IDAT", bad, sizeof bad);
    chunk(&b, "IEND", NULL, 0);
    p = write_png(dir, "bad.png", &b);
    expect_read(p, "PNG chunk 'IDAT' at byte 33: the image data is damaged", 4, 4);
    free(p), free(b.p), free(dir);
}

/* The read limit counts what one read holds at once: the file's pixels as decoded (w h nc bytes
 * for 8-bit channels) and the float planes made of them, budgeted at (nc + 3) floats a pixel
 * (common/image_io.cpp). For a 4 x 4 RGB PNG that is 16 (3 + 6 * 4) = 432 bytes: read at a limit of
 * 432, refused at 431. (The PNG's header alone gives the same count, so it is refused there.) */
Test(hostile_png, the_read_limit_counts_the_decoded_pixels_and_their_float_planes)
{
    char *dir = tu_tempdir();
    buf b = small_png(NULL);
    char *p = write_png(dir, "small.png", &b);
    image_io_set_read_limit(432);
    expect_read(p, NULL, 4, 4);
    image_io_set_read_limit(431);
    expect_read(p, "image of 3 channels needs more than", 4, 4);
    free(p), free(b.p), free(dir);
}

/* A PNG whose header claims more than the read limit is refused from its header, before any of
 * its data is inflated (a few hundred kB of zlib can hold a gigabyte of pixels), with the budget
 * of the test above counted from IHDR's fields: 16384 x 16384 RGB is 16384^2 (3 + 6 * 4) bytes,
 * 7.2 GB, over the 4 GiB default; at the fuzz harness's 256 MB, 5000 x 5000 grey is 25e6 (1 + 4 * 4),
 * 425 MB. Each file has 1000 bytes of data, so a reader that looked further would refuse it for
 * its short data instead. Through breakshot-streak too: exit 2, the message, no report written. */
Test(hostile_png, a_header_over_the_read_limit_is_refused_before_its_data)
{
    char *dir = tu_tempdir();
    static unsigned char zeros[1000];
    buf z = zlib_of(zeros, sizeof zeros);
    buf b = {0};
    header(&b, 16384, 16384, 8, 2, 0);
    chunk(&b, "IDAT", z.p, z.n);
    chunk(&b, "IEND", NULL, 0);
    char *p = write_png(dir, "huge.png", &b);
    const char *want = "huge.png: a 16384x16384 image of 3 channels needs more than the 4294 MB an image may take";
    expect_read(p, want, 0, 0);
    char *scn = tu_top("scenes/seed-motion-blur.yaml"), *out = NULL, args[4096], report[1024];
    snprintf(report, sizeof report, "%s/r.json", dir);
    snprintf(args, sizeof args, "%s --scene %s --json %s", p, scn, report);
    const int rc = tu_run_program("breakshot-streak", args, &out);
    cr_expect_eq(rc, 2, "exit %d: %s", rc, out ? out : "");
    cr_expect(out && strstr(out, want), "%s", out ? out : "");
    cr_expect(!tu_exists(report), "a report was written");
    free(out), free(p), free(scn);

    b.n = 0;
    header(&b, 5000, 5000, 8, 0, 0);
    chunk(&b, "IDAT", z.p, z.n);
    chunk(&b, "IEND", NULL, 0);
    p = write_png(dir, "grey.png", &b);
    image_io_set_read_limit((size_t)256 << 20);
    expect_read(p, "grey.png: a 5000x5000 image of 1 channel needs more than the 268 MB an image may take", 0, 0);
    free(p), free(b.p), free(z.p), free(dir);
}

/* The offset just past attribute `name`'s NUL-terminated name and type in an OpenEXR file's
 * first header: where its 32-bit size is (the OpenEXR file layout), or 0 when it is not there. */
static size_t exr_attribute_size_at(const unsigned char *d, size_t n, const char *name)
{
    for (size_t off = 8; off < n && d[off];) {
        const size_t nl = strlen((const char *)d + off), tl = strlen((const char *)d + off + nl + 1);
        const size_t at = off + nl + 1 + tl + 1;
        if (!strcmp((const char *)d + off, name)) return at;
        off = at + 4 + (size_t)((uint32_t)d[at] | (uint32_t)d[at + 1] << 8 | (uint32_t)d[at + 2] << 16 | (uint32_t)d[at + 3] << 24);
    }
    return 0;
}

/* An OpenEXR whose header claims more than it holds is refused before OpenEXR reads it: an
 * attribute's size past the end of the file (OpenEXR allocated the claimed 1.6 GB of a 5 KB file
 * the image fuzzer made), a dataWindow over the read limit and a channel with an absurd
 * sampling (the fuzzer's second artefact). The file is one the library wrote,
 * patched; unpatched it reads. */
Test(hostile_exr, a_header_that_claims_more_than_the_file_is_refused_before_openexr)
{
    float rgb[2 * 3 * 3] = {0};
    bs_image a = {.width = 3, .height = 2, .rgb = rgb};
    char *dir = tu_tempdir(), path[600];
    snprintf(path, sizeof path, "%s/a.exr", dir);
    bs_error e;
    cr_assert_eq(bs_image_write(path, &a, &e), BS_OK, "%s", e.message);
    FILE *f = fopen(path, "rb");
    cr_assert_not_null(f);
    unsigned char d[65536];
    const size_t n = fread(d, 1, sizeof d, f);
    fclose(f);
    bs_image b;
    cr_assert_eq(bs_image_read(path, &b, &e), BS_OK, "%s", e.message);
    bs_image_free(&b);

    /* pixelAspectRatio (a float, 4 bytes) claiming 1.6 GB */
    const size_t at = exr_attribute_size_at(d, n, "pixelAspectRatio");
    cr_assert_gt(at, 0, "no pixelAspectRatio in the written EXR");
    unsigned char p[65536];
    memcpy(p, d, n);
    const uint32_t big = 1634692198u;
    for (int k = 0; k < 4; k++) p[at + (size_t)k] = (unsigned char)(big >> (8 * k));
    char bad[600];
    snprintf(bad, sizeof bad, "%s/claims.exr", dir);
    f = fopen(bad, "wb");
    fwrite(p, 1, n, f);
    fclose(f);
    char want[256];
    snprintf(want, sizeof want, "claims.exr: OpenEXR attribute 'pixelAspectRatio' at byte %zu claims 1634692198 bytes, "
             "more than the file's %zu", at - strlen("pixelAspectRatio") - 1 - strlen("float") - 1, n);
    expect_read(bad, want, 0, 0);

    /* a dataWindow of 65536 x 65536 pixels of 3 channels */
    const size_t dw = exr_attribute_size_at(d, n, "dataWindow");
    cr_assert_gt(dw, 0, "no dataWindow in the written EXR");
    memcpy(p, d, n);
    const unsigned char side[4] = {0xff, 0xff, 0x00, 0x00}; /* xmax = ymax = 65535 */
    memcpy(p + dw + 4 + 8, side, 4);
    memcpy(p + dw + 4 + 12, side, 4);
    snprintf(bad, sizeof bad, "%s/window.exr", dir);
    f = fopen(bad, "wb");
    fwrite(p, 1, n, f);
    fclose(f);
    expect_read(bad, "window.exr: a 65536x65536 image of 3 channels needs more than", 0, 0);

    /* a channel list whose first channel's y sampling is 1660944384 (the fuzzer's second
     * artefact, which made OpenEXR allocate 1.6 GB) */
    const size_t ch = exr_attribute_size_at(d, n, "channels");
    cr_assert_gt(ch, 0, "no channels in the written EXR");
    memcpy(p, d, n);
    const size_t first = ch + 4 + strlen((const char *)d + ch + 4) + 1; /* after the first name */
    const uint32_t ys = 1660944384u;
    for (int k = 0; k < 4; k++) p[first + 12 + (size_t)k] = (unsigned char)(ys >> (8 * k));
    snprintf(bad, sizeof bad, "%s/sampling.exr", dir);
    f = fopen(bad, "wb");
    fwrite(p, 1, n, f);
    fclose(f);
    expect_read(bad, "sampling.exr: OpenEXR attribute 'channels' at byte", 0, 0);
    expect_read(bad, "a channel's sampling is not 1 (subsampled channels are not read)", 0, 0);

    /* the same list under another name (the fuzzer's third artefact: OpenEXRCore unpacks a
     * chlist by its type, and a "chennels" list with that sampling made it allocate 1.6 GB) */
    memcpy(p + ch - strlen("chlist") - 1 - strlen("channels") - 1, "chennels", strlen("chennels"));
    snprintf(bad, sizeof bad, "%s/renamed.exr", dir);
    f = fopen(bad, "wb");
    fwrite(p, 1, n, f);
    fclose(f);
    expect_read(bad, "renamed.exr: OpenEXR attribute 'chennels' at byte", 0, 0);
    expect_read(bad, "a channel's sampling is not 1 (subsampled channels are not read)", 0, 0);

    /* a sampling of 2 in x, which OpenImageIO does not read (the fuzzer's fourth artefact had
     * 294 x 256 and no dataWindow: OpenEXRCore sized a 1.6 GB buffer from them) */
    memcpy(p, d, n);
    p[first + 8] = 2;
    snprintf(bad, sizeof bad, "%s/subsampled.exr", dir);
    f = fopen(bad, "wb");
    fwrite(p, 1, n, f);
    fclose(f);
    expect_read(bad, "subsampled.exr: OpenEXR attribute 'channels' at byte", 0, 0);
    expect_read(bad, "a channel's sampling is not 1", 0, 0);

    /* no dataWindow (renamed), and no channels (renamed): the two attributes every header has */
    memcpy(p, d, n);
    memcpy(p + dw - strlen("box2i") - 1 - strlen("dataWindow") - 1, "dataWindoX", strlen("dataWindoX"));
    snprintf(bad, sizeof bad, "%s/nowindow.exr", dir);
    f = fopen(bad, "wb");
    fwrite(p, 1, n, f);
    fclose(f);
    expect_read(bad, "nowindow.exr: the OpenEXR header has no 'dataWindow'", 0, 0);
    memcpy(p, d, n);
    memcpy(p + ch - strlen("chlist") - 1 - strlen("channels") - 1, "channelX", strlen("channelX"));
    snprintf(bad, sizeof bad, "%s/nochannels.exr", dir);
    f = fopen(bad, "wb");
    fwrite(p, 1, n, f);
    fclose(f);
    expect_read(bad, "nochannels.exr: the OpenEXR header has no 'channels' list", 0, 0);
    free(dir);
}

/* A small OpenEXR the library wrote (3 x 2, RGB, one part of scanlines), read into d. */
static size_t written_exr(const char *dir, unsigned char *d, size_t cap)
{
    float rgb[2 * 3 * 3] = {0};
    bs_image a = {.width = 3, .height = 2, .rgb = rgb};
    char path[600];
    snprintf(path, sizeof path, "%s/a.exr", dir);
    bs_error e;
    cr_assert_eq(bs_image_write(path, &a, &e), BS_OK, "%s", e.message);
    FILE *f = fopen(path, "rb");
    cr_assert_not_null(f);
    const size_t n = fread(d, 1, cap, f);
    fclose(f);
    return n;
}

/* d (n bytes, one part of scanlines) with the attribute attr (m bytes: name, NUL, type, NUL,
 * 32-bit size, value) put first in its header, written as dir/name; the offsets of its chunk
 * table (which follows the header and ends where the first chunk starts) are moved on by m, so
 * that the file is whole apart from what attr holds. Returns the path (free it). */
static char *exr_with(const char *dir, const char *name, const unsigned char *d, size_t n, const void *attr, size_t m)
{
    size_t end = 8;
    while (d[end]) { /* the header's end, as the file layout gives it */
        const size_t nl = strlen((const char *)d + end), tl = strlen((const char *)d + end + nl + 1);
        const size_t at = end + nl + 1 + tl + 1;
        end = at + 4 + (size_t)((uint32_t)d[at] | (uint32_t)d[at + 1] << 8 | (uint32_t)d[at + 2] << 16 |
                                (uint32_t)d[at + 3] << 24);
    }
    const size_t table = end + 1;
    uint64_t first = 0;
    for (int k = 7; k >= 0; k--) first = first << 8 | d[table + (size_t)k];
    unsigned char *p = malloc(n + m);
    memcpy(p, d, 8);
    memcpy(p + 8, attr, m);
    memcpy(p + 8 + m, d + 8, n - 8);
    for (size_t c = 0; c < (first - table) / 8; c++) {
        unsigned char *o = p + m + table + 8 * c;
        uint64_t v = 0;
        for (int k = 7; k >= 0; k--) v = v << 8 | o[k];
        v += m;
        for (int k = 0; k < 8; k++) o[k] = (unsigned char)(v >> (8 * k));
    }
    char *path = malloc(strlen(dir) + strlen(name) + 2);
    sprintf(path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    cr_assert_not_null(f);
    fwrite(p, 1, n + m, f);
    fclose(f);
    free(p);
    return path;
}

/* an attribute's bytes: name, type, the 32-bit size of the value, the value */
static size_t exr_attr(unsigned char *out, const char *name, const char *type, const void *value, size_t len)
{
    size_t k = 0;
    memcpy(out + k, name, strlen(name) + 1), k += strlen(name) + 1;
    memcpy(out + k, type, strlen(type) + 1), k += strlen(type) + 1;
    for (int b = 0; b < 4; b++) out[k++] = (unsigned char)((uint32_t)len >> (8 * b));
    memcpy(out + k, value, len);
    return k + len;
}

/* a channel list's entry: name, pixel type, pLinear and 3 reserved bytes, x and y sampling */
static size_t exr_channel(unsigned char *out, const char *name, int type, int plinear, int xs, int ys)
{
    size_t k = strlen(name) + 1;
    memcpy(out, name, k);
    const int32_t f[4] = {type, plinear, xs, ys};
    for (int i = 0; i < 4; i++)
        for (int b = 0; b < 4; b++) out[k++] = (unsigned char)((uint32_t)f[i] >> (8 * b));
    return k;
}

/* OpenEXRCore, as OpenImageIO opens it, reads each attribute by its type and goes on after one
 * it cannot parse from wherever that parse stopped, inside the value: the image fuzzer's 252-byte
 * file (corpus/image/finding-d9a5b19a7b23b19d) had a channel list named 'chennels' whose channels
 * ran past its size, after which 4 bytes of it were read as a size and 1.6 GB allocated. Every
 * attribute of a type OpenEXR parses must be whole for that type, and is refused before OpenEXR
 * sees it otherwise; a well-formed attribute of the same kinds still reads. */
Test(hostile_exr, an_attribute_openexr_cannot_parse_is_refused_before_openexr)
{
    char *dir = tu_tempdir();
    unsigned char d[65536], a[1024], v[512];
    const size_t n = written_exr(dir, d, sizeof d);
    bs_image img;
    bs_error e;

    /* well formed: a string, a second channel list, a string vector, a float vector, a preview */
    size_t m = exr_attr(a, "note", "string", "hi", 2), k = exr_channel(v, "A", 2, 0, 1, 1);
    v[k++] = 0;
    m += exr_attr(a + m, "chennels", "chlist", v, k);
    m += exr_attr(a + m, "names", "stringvector", "\2\0\0\0hi\0\0\0\0", 10);
    m += exr_attr(a + m, "floats", "floatvector", "\0\0\0\0\0\0\x80\x3f", 8);
    m += exr_attr(a + m, "thumb", "preview", "\1\0\0\0\1\0\0\0\1\2\3\4", 12);
    char *p = exr_with(dir, "sound.exr", d, n, a, m);
    cr_expect_eq(bs_image_read(p, &img, &e), BS_OK, "%s", e.message);
    bs_image_free(&img);
    free(p);

    struct {
        const char *file, *want;
    } bad[13] = {{"runs.exr", "runs.exr: OpenEXR attribute 'chennels' at byte 8, a chlist: a channel runs past its end"},
                 {"v2f.exr", "v2f.exr: OpenEXR attribute 'zz' at byte 8, a v2f: its size is not its type's"},
                 {"twice.exr", "twice.exr: OpenEXR attribute 'note' at byte 26: a second attribute of that name"},
                 {"notype.exr", "notype.exr: OpenEXR attribute at byte 8: its name or type is empty"},
                 {"long.exr", "long.exr: OpenEXR attribute at byte 8: its name or type is empty, longer than 31"},
                 {"strings.exr", "strings.exr: OpenEXR attribute 'names' at byte 8, a stringvector: a string runs past"},
                 {"preview.exr", "preview.exr: OpenEXR attribute 'thumb' at byte 8, a preview: its size is not 8 + 4"},
                 {"after.exr", "after.exr: OpenEXR attribute 'chennels' at byte 8, a chlist: bytes follow its end"},
                 {"dup.exr", "dup.exr: OpenEXR attribute 'chennels' at byte 8, a chlist: a channel's name comes twice"},
                 {"linear.exr", "linear.exr: OpenEXR attribute 'chennels' at byte 8, a chlist: a channel's pLinear is not"},
                 {"floats.exr", "floats.exr: OpenEXR attribute 'floats' at byte 8, a floatvector: its size is not a whole"},
                 {"int.exr", "int.exr: OpenEXR attribute 'n' at byte 8, a int: its size is not its type's"},
                 {"short.exr", "short.exr: OpenEXR attribute 'chennels' at byte 8, a chlist: a channel runs past its end"}};
    for (int c = 0; c < 13; c++) {
        m = 0;
        switch (c) {
        case 0: /* the fuzzer's kind: the channel's 16 bytes run past the list's size */
            k = exr_channel(v, "B", 2, 0, 1, 1);
            m = exr_attr(a, "chennels", "chlist", v, k - 6);
            break;
        case 1: m = exr_attr(a, "zz", "v2f", "\0\0\0\0", 4); break;
        case 2:
            m = exr_attr(a, "note", "string", "hi", 2);
            m += exr_attr(a + m, "note", "string", "ho", 2);
            break;
        case 3: m = exr_attr(a, "note", "", "hi", 2); break;
        case 4: m = exr_attr(a, "a_name_of_thirty_two_bytes_long_", "string", "hi", 2); break;
        case 5: m = exr_attr(a, "names", "stringvector", "\3\0\0\0hi", 6); break;
        case 6: m = exr_attr(a, "thumb", "preview", "\1\0\0\0\1\0\0\0", 8); break;
        case 7:
            k = exr_channel(v, "A", 2, 0, 1, 1);
            v[k++] = 0, v[k++] = 'x';
            m = exr_attr(a, "chennels", "chlist", v, k);
            break;
        case 8:
            k = exr_channel(v, "A", 2, 0, 1, 1);
            k += exr_channel(v + k, "A", 2, 0, 1, 1);
            v[k++] = 0;
            m = exr_attr(a, "chennels", "chlist", v, k);
            break;
        case 9:
            k = exr_channel(v, "A", 2, 2, 1, 1);
            v[k++] = 0;
            m = exr_attr(a, "chennels", "chlist", v, k);
            break;
        case 10: m = exr_attr(a, "floats", "floatvector", "\0\0\0\0\0\0", 6); break;
        case 11: m = exr_attr(a, "n", "int", "\0\0\0\0\0", 5); break;
        case 12: /* a channel name that runs to the list's end with no NUL inside it */
            m = exr_attr(a, "chennels", "chlist", "ABCDEFGH", 8);
            break;
        }
        p = exr_with(dir, bad[c].file, d, n, a, m);
        expect_read(p, bad[c].want, 0, 0);
        free(p);
    }

    /* the fuzzer's two files: the list named 'chennels'; then (the campaign restarted) a list
     * named 'channels' whose closing NUL follows its first channel (sampled 294 x 256), 80 bytes
     * before its end, after which OpenEXR read the rest as attributes ('G', of an empty type, 1.6
     * GB); and the same early end with a channel sampled 1, made by hand, which a walk that only
     * checked the sampling let through (corpus/image/exr-list-ends-early-1.6GB) */
    char *fz = tu_top("tests/fuzz/corpus/image/finding-d9a5b19a7b23b19d");
    expect_read(fz, "finding-d9a5b19a7b23b19d: OpenEXR attribute 'chennels' at byte 27, a chlist: ", 0, 0);
    free(fz);
    fz = tu_top("tests/fuzz/corpus/image/finding-be7e0e01c118621c");
    expect_read(fz, "finding-be7e0e01c118621c: OpenEXR attribute 'channels' at byte 27, a chlist: ", 0, 0);
    free(fz);
    fz = tu_top("tests/fuzz/corpus/image/exr-list-ends-early-1.6GB");
    expect_read(fz, "exr-list-ends-early-1.6GB: OpenEXR attribute 'chennels' at byte 8, a chlist: bytes follow its end", 0,
                0);
    free(fz), free(dir);
}

/* One malloc arena for every thread of the test's process: glibc gives a thread that finds the
 * arenas busy an arena of its own, 64 MB of address space reserved at once, so a reader whose
 * threads happen to contend grows the address space by 64 MB a thread. A test of what a read
 * allocates measures that, not the scheduling: once 4 such arenas took the growth of the tiled
 * file below to 431 MB, over its 391 MB chunk table, on a correct reader. */
static void one_arena(void)
{
    (void)mallopt(M_ARENA_MAX, 1); /* 0 under ASan, whose allocator has no such arenas */
}

/* The process's largest address space so far (VmPeak) or its present one (VmSize), in bytes. */
static double vm_bytes(const char *key)
{
    FILE *f = fopen("/proc/self/status", "r");
    cr_assert_not_null(f);
    char line[256];
    double kb = -1;
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, key, strlen(key))) kb = atof(line + strlen(key) + 1);
    fclose(f);
    cr_assert_geq(kb, 0, "no %s in /proc/self/status", key);
    return kb * 1024.0;
}

/* OpenImageIO 2.4.7 tells OpenEXR the file's size as its position (0), so OpenEXR's own checks of
 * what a header claims against the file are off: a 424-byte tiled file of 3500 x 3500 pixels in
 * 1 x 1 tiles with ripmap levels (49 million tiles) made OpenEXR allocate its 391 MB chunk table,
 * again for each row of tiles it tried. OpenEXR is now told the size and refuses the table; the
 * read still fails (no tile is there) without the table's memory: the address space grows by the
 * float planes the read holds (147 MB) and the reader's threads, less than the table. */
Test(hostile_exr, openexr_is_told_the_files_size)
{
    one_arena();
    char *dir = tu_tempdir();
    unsigned char d[65536], t[65536];
    written_exr(dir, d, sizeof d);
    bs_image img;
    bs_error e;
    char path[600];
    snprintf(path, sizeof path, "%s/a.exr", dir);
    cr_assert_eq(bs_image_read(path, &img, &e), BS_OK, "%s", e.message); /* the libraries loaded, their threads up */
    bs_image_free(&img);

    /* the same header as tiles: the version's bit 9, the windows 3500 x 3500, a tiledesc of 1 x 1
     * tiles in ripmap levels (mode 2); the chunk table and the chunks are not there */
    memcpy(t, d, 8);
    t[5] |= 0x02;
    size_t k = 8, off = 8;
    while (d[off]) {
        const size_t nl = strlen((const char *)d + off), tl = strlen((const char *)d + off + nl + 1);
        const size_t at = off + nl + 1 + tl + 1;
        const size_t len = (size_t)((uint32_t)d[at] | (uint32_t)d[at + 1] << 8 | (uint32_t)d[at + 2] << 16 |
                                    (uint32_t)d[at + 3] << 24);
        memcpy(t + k, d + off, at + 4 + len - off);
        if (!strcmp((const char *)d + off, "dataWindow") || !strcmp((const char *)d + off, "displayWindow")) {
            const unsigned char win[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0xab, 0x0d, 0, 0, 0xab, 0x0d, 0, 0}; /* 0 to 3499 */
            memcpy(t + k + (at + 4 - off), win, 16);
        }
        k += at + 4 + len - off;
        off = at + 4 + len;
    }
    k += exr_attr(t + k, "tiles", "tiledesc", "\1\0\0\0\1\0\0\0\2", 9);
    t[k++] = 0;
    memset(t + k, 0, 64), k += 64;
    snprintf(path, sizeof path, "%s/tiles.exr", dir);
    FILE *f = fopen(path, "wb");
    cr_assert_not_null(f);
    fwrite(t, 1, k, f);
    fclose(f);

    /* the chunk table: 8 bytes a tile, (3500 + 1750 + ... + 1)^2 = 6993^2 tiles over the levels */
    double per_axis = 0;
    for (int s = 3500; s >= 1; s /= 2) per_axis += s;
    const double table = 8.0 * per_axis * per_axis;
    const double before = vm_bytes("VmSize:");
    cr_expect_neq(bs_image_read(path, &img, &e), BS_OK, "a file without its tiles was read");
    const double grew = vm_bytes("VmPeak:") - before;
    cr_expect_lt(grew, table, "reading a %zu-byte file took %.0f MB of address space (the chunk table is %.0f MB)", k,
                 grew / 1e6, table / 1e6);
    free(dir);
}

/* A WebP's canvas is bounded by the read limit before OpenImageIO opens it: its WebP reader
 * allocates the decoded canvas from the header, and tries any file no other reader takes. The
 * image fuzzer's 28-byte file (corpus/image/finding-cb535bb3a29a4d9d, a lossless bitstream
 * without its container) claims 12663 x 10245 pixels, 389 MB of RGB; at the harness's 256 MB
 * limit it is refused by its header, and so are the same canvas in a RIFF container as VP8L and
 * as VP8X, and a lossy VP8 frame of 16383 x 16383, written here from the WebP specifications. */
Test(hostile_webp, a_canvas_over_the_read_limit_is_refused_before_openimageio)
{
    one_arena();
    image_io_set_read_limit((size_t)256 << 20);
    char *fz = tu_top("tests/fuzz/corpus/image/finding-cb535bb3a29a4d9d");
    const char *want = "a 12663x10245 image of 3 channels needs more than the 268 MB an image may take";
    /* refused by its header, not after OpenImageIO has made the canvas (whose size our check of
     * the opened image would refuse with the same message): the address space grows by less */
    const double before = vm_bytes("VmSize:");
    expect_read(fz, want, 0, 0);
    const double grew = vm_bytes("VmPeak:") - before, canvas = 12663.0 * 10245.0 * 3.0;
    cr_expect_lt(grew, canvas, "reading 28 bytes took %.0f MB of address space (the canvas is %.0f MB)", grew / 1e6,
                 canvas / 1e6);
    free(fz);
    char *dir = tu_tempdir();
    /* VP8L: 0x2f, then (w - 1) | (h - 1) << 14 little-endian: 12662 | 10244 << 14 */
    const uint32_t v = 12662u | 10244u << 14;
    unsigned char l[5] = {0x2f, (unsigned char)v, (unsigned char)(v >> 8), (unsigned char)(v >> 16),
                          (unsigned char)(v >> 24)};
    unsigned char riff[64] = "RIFF\0\0\0\0WEBPVP8L";
    riff[4] = 36, riff[16] = 24;
    memcpy(riff + 20, l, 5);
    char *p = write_png(dir, "vp8l.webp", &(buf){.p = riff, .n = 44});
    expect_read(p, want, 0, 0);
    free(p);
    unsigned char x[64] = "RIFF\0\0\0\0WEBPVP8X";
    x[4] = 36, x[16] = 10;
    x[24] = 12662 & 0xff, x[25] = 12662 >> 8, x[27] = 10244 & 0xff, x[28] = 10244 >> 8;
    p = write_png(dir, "vp8x.webp", &(buf){.p = x, .n = 44});
    expect_read(p, want, 0, 0);
    free(p);
    unsigned char k[64] = {0x10, 0x02, 0x00, 0x9d, 0x01, 0x2a, 0xff, 0x3f, 0xff, 0x3f};
    p = write_png(dir, "vp8.webp", &(buf){.p = k, .n = 40});
    expect_read(p, "a 16383x16383 image of 3 channels needs more than the 268 MB", 0, 0);
    free(p), free(dir);
}

/* A PNG signature and nothing after it (10 bytes of the image fuzzer's corpus) is refused as a
 * PNG without its header, and nothing is printed: before, OpenImageIO probed it and libpng wrote
 * "libpng error: ... Read error: hit end of file" on stderr. Through breakshot-streak: exit 2,
 * the message, no word from libpng. */
Test(hostile_png, a_signature_without_a_header_is_refused_silently)
{
    char *dir = tu_tempdir();
    buf b = {0};
    put(&b, "\x89PNG\r\n\x1a\n;\xdd", 10);
    char *p = write_png(dir, "sig.png", &b);
    expect_read(p, "sig.png: the PNG has no header (IHDR)", 0, 0);
    char *scn = tu_top("scenes/seed-motion-blur.yaml"), *out = NULL, args[4096];
    snprintf(args, sizeof args, "%s --scene %s", p, scn);
    const int rc = tu_run_program("breakshot-streak", args, &out);
    cr_expect_eq(rc, 2, "exit %d: %s", rc, out ? out : "");
    cr_expect(out && strstr(out, "the PNG has no header (IHDR)"), "%s", out ? out : "");
    cr_expect(out && !strstr(out, "libpng"), "libpng printed: %s", out ? out : "");
    free(out), free(scn), free(p), free(b.p), free(dir);
}
