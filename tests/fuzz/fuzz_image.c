/* fuzz_image.c — image_io_read on any bytes: the file formats OpenImageIO reads (PNG, EXR, PPM,
 * JPEG, TIFF, ...) chosen by content. The bytes go to an anonymous in-memory file (memfd), read
 * through its /proc/self/fd path, so no disk is touched. An accepted image must have a positive
 * size and as many planes as it says. */
#define _GNU_SOURCE
#include <assert.h>
#include <stdio.h>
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
        image_io_free(&img);
    }
    close(fd);
    return 0;
}
