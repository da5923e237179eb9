/* test_image_io.c — common/image_io.h: formats, the sRGB rule, extra channels, atomic writes.
 *
 * Expected values come from the sRGB standard worked by hand (e.g. linear 0.5 encodes to 8-bit
 * 188) and from files whose bytes the test writes or parses itself (PPM/PGM), never from an
 * earlier run of the code under test.
 */
#include <criterion/criterion.h>

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "breakshot/breakshot.h"
#include "image_io.h"

static char g_dir[256];

static void make_dir(void)
{
    snprintf(g_dir, sizeof g_dir, "/tmp/breakshot-image-io-XXXXXX");
    cr_assert_not_null(mkdtemp(g_dir));
}

static void remove_dir(void)
{
    DIR *d = opendir(g_dir);
    if (!d) return;
    struct dirent *e;
    char p[512];
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) {
            snprintf(p, sizeof p, "%s/%s", g_dir, e->d_name);
            unlink(p);
        }
    closedir(d);
    rmdir(g_dir);
}

static const char *in_dir(const char *name)
{
    static char p[4][512];
    static int k;
    k = (k + 1) % 4;
    snprintf(p[k], sizeof p[k], "%s/%s", g_dir, name);
    return p[k];
}

static int count_files(void)
{
    DIR *d = opendir(g_dir);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
    closedir(d);
    return n;
}

static double srgb_decode_ref(int code)
{
    double v = code / 255.0;
    return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
}

TestSuite(image_io_, .init = make_dir, .fini = remove_dir);

Test(image_io_, srgb_curve_known_values)
{
    cr_assert_float_eq(image_io_srgb_to_linear(0.0f), 0.0f, 1e-9);
    cr_assert_float_eq(image_io_srgb_to_linear(1.0f), 1.0f, 1e-6);
    cr_assert_float_eq(image_io_srgb_to_linear(0.5f), 0.2140411f, 1e-6);
    cr_assert_float_eq(image_io_linear_to_srgb(0.5f), 0.7353570f, 1e-6);
    /* the two pieces meet at the threshold */
    cr_assert_float_eq(image_io_srgb_to_linear(0.04045f), 0.04045f / 12.92f, 1e-7);
    cr_assert_float_eq(image_io_linear_to_srgb(0.0031308f), 0.0031308f * 12.92f, 1e-6);
    for (int c = 0; c < 256; c++) {
        float lin = image_io_srgb_to_linear((float)c / 255.0f);
        cr_assert_float_eq(image_io_linear_to_srgb(lin) * 255.0f, (float)c, 1e-3, "code %d", c);
    }
}

Test(image_io_, exr_round_trip_is_exact_with_alpha_and_extras)
{
    image_io_image a, b;
    cr_assert_eq(image_io_alloc(&a, 7, 5, 1, NULL, 0), 0);
    float *c0 = image_io_add_channel(&a, "cov.0");
    float *c15 = image_io_add_channel(&a, "cov.15");
    cr_assert(c0 && c15);
    for (int p = 0; p < 35; p++) {
        a.rgb[3 * p] = (float)p * 0.1f - 1.0f; /* negative and > 1 survive in EXR */
        a.rgb[3 * p + 1] = (float)p * 1e-3f;
        a.rgb[3 * p + 2] = 100.0f + (float)p;
        a.alpha[p] = (float)p / 34.0f;
        c0[p] = (float)(p % 7) / 6.0f;
        c15[p] = 1.0f / (float)(p + 1);
    }
    char err[512];
    const char *path = in_dir("a.exr");
    cr_assert_eq(image_io_write(path, &a, err, sizeof err), 0, "%s", err);
    cr_assert_eq(image_io_read(path, &b, err, sizeof err), 0, "%s", err);
    cr_assert_eq(b.width, 7);
    cr_assert_eq(b.height, 5);
    cr_assert_not_null(b.alpha);
    cr_assert_eq(b.nextra, 2);
    const float *r0 = image_io_find_channel(&b, "cov.0");
    const float *r15 = image_io_find_channel(&b, "cov.15");
    cr_assert(r0 && r15);
    cr_assert_null(image_io_find_channel(&b, "cov.1"));
    cr_assert_eq(memcmp(a.rgb, b.rgb, 3 * 35 * sizeof(float)), 0);
    cr_assert_eq(memcmp(a.alpha, b.alpha, 35 * sizeof(float)), 0);
    cr_assert_eq(memcmp(c0, r0, 35 * sizeof(float)), 0);
    cr_assert_eq(memcmp(c15, r15, 35 * sizeof(float)), 0);
    cr_assert_eq(count_files(), 1, "a temporary file was left behind");
    image_io_free(&a);
    image_io_free(&b);
}

Test(image_io_, exr_without_alpha_reads_without_alpha)
{
    image_io_image a, b;
    cr_assert_eq(image_io_alloc(&a, 3, 2, 0, NULL, 0), 0);
    a.rgb[4] = 0.25f;
    char err[512];
    cr_assert_eq(image_io_write(in_dir("b.exr"), &a, err, sizeof err), 0, "%s", err);
    cr_assert_eq(image_io_read(in_dir("b.exr"), &b, err, sizeof err), 0, "%s", err);
    cr_assert_null(b.alpha);
    cr_assert_eq(b.nextra, 0);
    cr_assert_eq(b.rgb[4], 0.25f);
    image_io_free(&a);
    image_io_free(&b);
}

/* The PPM writer's bytes are checked against codes worked out from the sRGB formula by hand. */
Test(image_io_, ppm_bytes_are_srgb_encoded_and_decode_back_to_linear)
{
    const float lin[6] = {0.0f, 1.0f, 0.5f, 0.18f, 0.05f, 0.001f};
    const int code[6] = {0, 255, 188, 118, 63, 3};
    image_io_image a, b;
    cr_assert_eq(image_io_alloc(&a, 2, 1, 0, NULL, 0), 0);
    for (int k = 0; k < 6; k++) a.rgb[k] = lin[k];
    char err[512];
    const char *path = in_dir("c.ppm");
    cr_assert_eq(image_io_write(path, &a, err, sizeof err), 0, "%s", err);

    FILE *f = fopen(path, "rb");
    cr_assert_not_null(f);
    int w, h, maxv;
    cr_assert_eq(fscanf(f, "P6 %d %d %d", &w, &h, &maxv), 3);
    fgetc(f); /* the single whitespace after maxval */
    unsigned char px[6];
    cr_assert_eq(fread(px, 1, 6, f), 6u);
    fclose(f);
    cr_assert_eq(w, 2);
    cr_assert_eq(h, 1);
    cr_assert_eq(maxv, 255);
    for (int k = 0; k < 6; k++) cr_assert_eq(px[k], code[k], "value %g: byte %d", (double)lin[k], px[k]);

    cr_assert_eq(image_io_read(path, &b, err, sizeof err), 0, "%s", err);
    for (int k = 0; k < 6; k++)
        cr_assert_float_eq(b.rgb[k], srgb_decode_ref(code[k]), 1e-6, "k=%d", k);
    image_io_free(&a);
    image_io_free(&b);
}

Test(image_io_, png_round_trip_with_alpha)
{
    image_io_image a, b;
    cr_assert_eq(image_io_alloc(&a, 4, 3, 1, NULL, 0), 0);
    image_io_add_channel(&a, "cov.2"); /* dropped in PNG */
    for (int p = 0; p < 12; p++) {
        for (int c = 0; c < 3; c++) a.rgb[3 * p + c] = (float)srgb_decode_ref(20 * p + c);
        a.alpha[p] = (float)p / 11.0f;
    }
    char err[512];
    const char *path = in_dir("d.png");
    cr_assert_eq(image_io_write(path, &a, err, sizeof err), 0, "%s", err);
    cr_assert_eq(image_io_read(path, &b, err, sizeof err), 0, "%s", err);
    cr_assert_eq(b.width, 4);
    cr_assert_eq(b.height, 3);
    cr_assert_not_null(b.alpha);
    cr_assert_eq(b.nextra, 0);
    for (int p = 0; p < 12; p++) {
        for (int c = 0; c < 3; c++)
            cr_assert_float_eq(b.rgb[3 * p + c], a.rgb[3 * p + c], 1e-6, "p=%d c=%d", p, c);
        /* alpha is stored as is: round(255 a) / 255 */
        cr_assert_float_eq(b.alpha[p], roundf(a.alpha[p] * 255.0f) / 255.0f, 1e-6);
    }
    image_io_free(&a);
    image_io_free(&b);
}

Test(image_io_, jpeg_flat_colour_survives)
{
    image_io_image a, b;
    cr_assert_eq(image_io_alloc(&a, 16, 16, 1, NULL, 0), 0);
    for (int p = 0; p < 256; p++) {
        a.rgb[3 * p] = 0.5f;
        a.rgb[3 * p + 1] = 0.18f;
        a.rgb[3 * p + 2] = 0.05f;
    }
    char err[512];
    cr_assert_eq(image_io_write(in_dir("e.jpg"), &a, err, sizeof err), 0, "%s", err);
    cr_assert_eq(image_io_read(in_dir("e.jpg"), &b, err, sizeof err), 0, "%s", err);
    cr_assert_null(b.alpha);
    /* within two 8-bit codes of the encoded value */
    cr_assert_float_eq(b.rgb[3 * 100], srgb_decode_ref(188), 0.01);
    cr_assert_float_eq(b.rgb[3 * 100 + 1], srgb_decode_ref(118), 0.006);
    cr_assert_float_eq(b.rgb[3 * 100 + 2], srgb_decode_ref(63), 0.003);
    image_io_free(&a);
    image_io_free(&b);
}

/* A file's coding says whether it lost information (image_io_image.lossy, which the streak
 * analyser's plate forward model heeds): a JPEG is lossy, a PNG, a PPM and an OpenEXR (its default
 * compression) are not; each read through both readers, and bs_image_read carries it. */
Test(image_io_, a_jpeg_reads_as_lossy_and_lossless_files_do_not)
{
    image_io_image a;
    cr_assert_eq(image_io_alloc(&a, 8, 8, 0, NULL, 0), 0);
    for (int p = 0; p < 64; p++) a.rgb[3 * p] = a.rgb[3 * p + 1] = a.rgb[3 * p + 2] = (float)p / 64.0f;
    const char *names[4] = {"l.jpg", "l.png", "l.ppm", "l.exr"};
    char err[512];
    for (int k = 0; k < 4; k++) {
        cr_assert_eq(image_io_write(in_dir(names[k]), &a, err, sizeof err), 0, "%s", err);
        image_io_image b, c;
        cr_assert_eq(image_io_read(in_dir(names[k]), &b, err, sizeof err), 0, "%s", err);
        cr_assert_eq(image_io_read_interleaved(in_dir(names[k]), "cov.", &c, err, sizeof err), 0, "%s", err);
        cr_expect_eq(b.lossy, k == 0, "%s: lossy %d", names[k], b.lossy);
        cr_expect_eq(c.lossy, k == 0, "%s (interleaved): lossy %d", names[k], c.lossy);
        bs_image bi;
        bs_error e;
        cr_assert_eq(bs_image_read(in_dir(names[k]), &bi, &e), BS_OK, "%s", e.message);
        cr_expect_eq(bi.lossy, k == 0, "%s (bs_image_read): lossy %d", names[k], bi.lossy);
        bs_image_free(&bi);
        image_io_free(&b);
        image_io_free(&c);
    }
    image_io_free(&a);
}

/* A grey file (bytes written here) is replicated into R, G and B and decoded from sRGB. */
Test(image_io_, grey_pgm_is_replicated)
{
    const char *path = in_dir("g.pgm");
    FILE *f = fopen(path, "wb");
    fprintf(f, "P5\n3 1\n255\n");
    unsigned char px[3] = {0, 188, 255};
    fwrite(px, 1, 3, f);
    fclose(f);
    image_io_image b;
    char err[512];
    cr_assert_eq(image_io_read(path, &b, err, sizeof err), 0, "%s", err);
    cr_assert_eq(b.width, 3);
    for (int i = 0; i < 3; i++)
        for (int c = 0; c < 3; c++)
            cr_assert_float_eq(b.rgb[3 * i + c], srgb_decode_ref(px[i]), 1e-6);
    image_io_free(&b);
}

Test(image_io_, missing_and_garbage_files_are_errors_naming_the_file)
{
    image_io_image b;
    char err[512];
    const char *missing = in_dir("nope.exr");
    cr_assert_eq(image_io_read(missing, &b, err, sizeof err), -1);
    cr_assert_not_null(strstr(err, missing), "%s", err);
    cr_assert_null(b.rgb);

    const char *junk = in_dir("junk.exr");
    FILE *f = fopen(junk, "w");
    fprintf(f, "this is not an image\n");
    fclose(f);
    cr_assert_eq(image_io_read(junk, &b, err, sizeof err), -1);
    cr_assert_not_null(strstr(err, junk), "%s", err);
    cr_assert_null(b.rgb);
}

Test(image_io_, failed_writes_leave_nothing_and_keep_the_old_file)
{
    image_io_image a;
    char err[512];
    cr_assert_eq(image_io_alloc(&a, 2, 2, 0, NULL, 0), 0);

    cr_assert_eq(image_io_write(in_dir("x.bmpx"), &a, err, sizeof err), -1);
    cr_assert_not_null(strstr(err, "x.bmpx"), "%s", err);
    cr_assert_eq(count_files(), 0);

    /* a folder that does not exist: a write failure (ST_IO), naming the file */
    cr_assert_eq(image_io_write(in_dir("no/such/dir/x.png"), &a, err, sizeof err), ST_IO);
    cr_assert_not_null(strstr(err, "no/such/dir/x.png"), "%s", err);
    cr_assert_eq(count_files(), 0);

    /* an existing file survives a failed write over it */
    const char *old = in_dir("old.png");
    FILE *f = fopen(old, "w");
    fprintf(f, "precious");
    fclose(f);
    image_io_image empty;
    memset(&empty, 0, sizeof empty);
    cr_assert_eq(image_io_write(old, &empty, err, sizeof err), -1);
    char buf[16] = {0};
    f = fopen(old, "r");
    cr_assert_eq(fread(buf, 1, sizeof buf - 1, f), 8u);
    fclose(f);
    cr_assert_str_eq(buf, "precious");
    cr_assert_eq(count_files(), 1);

    /* and a successful write replaces it completely */
    cr_assert_eq(image_io_write(old, &a, err, sizeof err), 0, "%s", err);
    cr_assert_eq(count_files(), 1);
    image_io_image b;
    cr_assert_eq(image_io_read(old, &b, err, sizeof err), 0, "%s", err);
    cr_assert_eq(b.width, 2);
    image_io_free(&b);
    image_io_free(&a);
}

Test(image_io_, channel_names_are_checked)
{
    image_io_image a;
    cr_assert_eq(image_io_alloc(&a, 2, 2, 0, NULL, 0), 0);
    cr_assert_not_null(image_io_add_channel(&a, "cov.1"));
    cr_assert_null(image_io_add_channel(&a, "cov.1"));
    cr_assert_null(image_io_add_channel(&a, ""));
    char longname[IMAGE_IO_NAME_MAX + 8];
    memset(longname, 'x', sizeof longname - 1);
    longname[sizeof longname - 1] = 0;
    cr_assert_null(image_io_add_channel(&a, longname));
    cr_assert_eq(a.nextra, 1);
    image_io_free(&a);
    char err[128];
    image_io_image z;
    cr_assert_eq(image_io_alloc(&z, 0, 3, 0, err, sizeof err), -1);
    cr_assert_null(z.rgb);
}

/* The one-layout read (image_io_read_interleaved): only the channels named with the prefix, side
 * by side in one block in natural order (cov.2 before cov.10, where an EXR keeps cov.10 first),
 * the same values as written, over more rows than one decoded band (32) so that every band lands
 * at its own rows; image_io_read of the same file gives the same values as planes. */
Test(image_io_, interleaved_read_keeps_the_prefixed_channels_side_by_side_in_natural_order)
{
    enum { W = 5, H = 37, N = W * H };
    image_io_image a, b, c;
    cr_assert_eq(image_io_alloc(&a, W, H, 1, NULL, 0), 0);
    float *c10 = image_io_add_channel(&a, "cov.10"), *c2 = image_io_add_channel(&a, "cov.2");
    float *c0 = image_io_add_channel(&a, "cov.0"), *z = image_io_add_channel(&a, "Z");
    cr_assert(c10 && c2 && c0 && z);
    for (int p = 0; p < N; p++) {
        a.rgb[3 * p] = (float)p;
        a.rgb[3 * p + 1] = -(float)p;
        a.rgb[3 * p + 2] = 0.5f * (float)p;
        a.alpha[p] = 0.25f;
        c0[p] = (float)p + 0.125f;
        c2[p] = (float)p + 0.25f;
        c10[p] = (float)p + 0.5f;
        z[p] = 1000.0f + (float)p;
    }
    char err[512];
    const char *path = in_dir("i.exr");
    cr_assert_eq(image_io_write(path, &a, err, sizeof err), 0, "%s", err);
    cr_assert_eq(image_io_read_interleaved(path, "cov.", &b, err, sizeof err), 0, "%s", err);
    cr_assert_eq(b.width, W);
    cr_assert_eq(b.height, H);
    cr_assert_null(b.alpha, "alpha is not kept");
    cr_assert_eq(b.nextra, 3, "only the cov.* channels, not Z");
    cr_assert_not_null(b.extra_block);
    static const char *const names[3] = {"cov.0", "cov.2", "cov.10"};
    static const float frac[3] = {0.125f, 0.25f, 0.5f};
    for (int k = 0; k < 3; k++) {
        cr_assert_str_eq(b.extra[k].name, names[k]);
        cr_assert_eq(b.extra[k].data, b.extra_block + k);
        cr_assert_eq(b.extra[k].stride, 3);
    }
    for (int p = 0; p < N; p++) {
        cr_assert_eq(b.rgb[3 * p], (float)p, "R of pixel %d", p);
        cr_assert_eq(b.rgb[3 * p + 1], -(float)p);
        cr_assert_eq(b.rgb[3 * p + 2], 0.5f * (float)p);
        for (int k = 0; k < 3; k++)
            cr_assert_eq(b.extra_block[3 * p + k], (float)p + frac[k], "pixel %d, %s", p, names[k]);
    }
    cr_assert_eq(image_io_read(path, &c, err, sizeof err), 0, "%s", err);
    cr_assert_eq(c.nextra, 4);
    cr_assert_not_null(c.alpha);
    const float *r0 = image_io_find_channel(&c, "cov.0"), *r10 = image_io_find_channel(&c, "cov.10"),
                *rz = image_io_find_channel(&c, "Z");
    cr_assert(r0 && r10 && rz);
    for (int p = 0; p < N; p++) {
        cr_assert_eq(r0[p], (float)p + 0.125f, "pixel %d", p);
        cr_assert_eq(r10[p], (float)p + 0.5f, "pixel %d", p);
        cr_assert_eq(rz[p], 1000.0f + (float)p, "pixel %d", p);
        cr_assert_eq(c.alpha[p], 0.25f);
        cr_assert_eq(c.rgb[3 * p], (float)p);
    }
    image_io_free(&b);
    image_io_free(&c);
    /* a NaN in a channel the interleaved read does not keep (Z, pixel (3, 36), the last band) is
     * still bad input, named as the plain read's check names it */
    z[36 * W + 3] = NAN;
    cr_assert_eq(image_io_write(path, &a, err, sizeof err), 0, "%s", err);
    cr_assert_eq(image_io_read_interleaved(path, "cov.", &b, err, sizeof err), ST_INPUT);
    char want[600];
    snprintf(want, sizeof want, "%s: pixel (3, 36) of channel Z is nan: not a finite value", path);
    cr_assert_str_eq(err, want);
    cr_assert_null(b.rgb);
    image_io_free(&a);
}

/* image_io_check_finite on channels that are views into one interleaved block (a bs_image's
 * coverage): the value that is not finite is found whichever channel and pixel holds it, and
 * named by its own channel and pixel. */
Test(image_io_, finite_check_finds_a_bad_value_in_an_interleaved_block)
{
    enum { W = 4, H = 3, N = W * H, K = 3 };
    float rgb[3 * N], block[K * N];
    for (int i = 0; i < 3 * N; i++) rgb[i] = 0.5f;
    image_io_channel ch[K];
    memset(ch, 0, sizeof ch);
    for (int k = 0; k < K; k++) {
        snprintf(ch[k].name, sizeof ch[k].name, "cov.%d", 4 + k);
        ch[k].data = block + k;
        ch[k].stride = K;
    }
    image_io_image img = {.width = W, .height = H, .rgb = rgb, .nextra = K, .extra = ch};
    for (int bad = 0; bad < K * N; bad++) {
        for (int i = 0; i < K * N; i++) block[i] = 0.25f;
        block[bad] = INFINITY;
        char err[256], want[256];
        cr_assert_eq(image_io_check_finite(&img, "img", err, sizeof err), ST_INPUT, "value %d", bad);
        const int p = bad / K;
        snprintf(want, sizeof want, "img: pixel (%d, %d) of channel cov.%d is infinite: not a finite value", p % W,
                 p / W, 4 + bad % K);
        cr_assert_str_eq(err, want);
    }
    for (int i = 0; i < K * N; i++) block[i] = 0.25f;
    cr_assert_eq(image_io_check_finite(&img, "img", NULL, 0), 0);
}
