/* fuzz_image.c — image_io_read on any bytes: the file formats OpenImageIO reads (PNG, EXR, PPM,
 * JPEG, TIFF, ...) chosen by content. The bytes go to an anonymous in-memory file (memfd), read
 * through its /proc/self/fd path, so no disk is touched. An accepted image must have a positive
 * size and as many planes as it says. Differentially, image_io_read_interleaved of the same bytes
 * (the cov.* channels side by side, what bs_image_read uses) must accept what image_io_read accepts
 * with finite values, with the same RGB and cov.* values to the bit, and refuse one that is not
 * finite with the same message. */
#define _GNU_SOURCE
#include <assert.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "fuzz.h"
#include "image_io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int once;
    if (!once++) image_io_set_read_limit((size_t)256 << 20); /* no input may cost more than 256 MB */
    int fd = memfd_create("fuzz-image", 0);
    if (fd < 0) return 0;
    size_t off = 0;
    while (off < size) {
        ssize_t w = write(fd, data + off, size - off);
        if (w <= 0) break;
        off += (size_t)w;
    }
    char path[64];
    snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    image_io_image img;
    char err[1024];
    if (off == size && image_io_read(path, &img, err, sizeof err) == 0) {
        assert(img.width > 0 && img.height > 0 && img.rgb);
        for (int i = 0; i < img.nextra; i++) assert(img.extra[i].data && img.extra[i].name[0]);
        char fin[1024], err2[1024];
        const int finite = image_io_check_finite(&img, path, fin, sizeof fin);
        image_io_image in;
        const int rc = image_io_read_interleaved(path, "cov.", &in, err2, sizeof err2);
        if (finite == 0) {
            assert(rc == 0 && in.width == img.width && in.height == img.height);
            const size_t np = (size_t)img.width * (size_t)img.height;
            assert(!memcmp(in.rgb, img.rgb, 3 * np * sizeof(float)));
            int k = 0;
            for (int i = 0; i < img.nextra; i++) {
                if (strncmp(img.extra[i].name, "cov.", 4) != 0) continue;
                const image_io_channel *c = image_io_channel_named(&in, img.extra[i].name);
                assert(c);
                for (size_t p = 0; p < np; p++) assert(image_io_value(c, p) == img.extra[i].data[p]);
                k++;
            }
            assert(k == in.nextra);
            image_io_free(&in);
        } else {
            assert(rc == ST_INPUT && !strcmp(fin, err2));
        }
        image_io_free(&img);
    }
    close(fd);
    return 0;
}
