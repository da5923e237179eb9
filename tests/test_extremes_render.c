/* test_extremes_render.c — the renderer at the extremes of time, distance and size.
 *
 * Each case asserts the limit the image must reach, not only that nothing crashed: a shutter of
 * 0 s or 1e-9 s is the instant; a 1000 s shutter over a 0.25 s motion is an exposure of the rest
 * positions; keyframes 1e-12 s apart are a jump; rays exactly on keyframe times see the key; a
 * camera 10^4 m away still puts the ball where the pinhole says; a 1x1 image is the mean of the
 * view; 8192x8192 costs exactly its framebuffer (stated below) and nothing per pixel besides;
 * one sample per pixel gives 0/1 coverage that still conserves the silhouette area. Images are
 * tiny and sample counts low so that the whole file runs in seconds under ASan; the one large
 * render runs in the optimised build only (BREAKSHOT_ASAN unset).
 */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include "camera.h"
#include "render.h"
#include "status.h"
#include "rt.h"
#include "testutil.h"

#define R SCENE_BALL_RADIUS

static render_image render_ok(const scene *s, render_opts o)
{
    render_image img;
    char err[512];
    int rc = render_scene(s, &o, &img, err, sizeof err);
    cr_assert_eq(rc, 0, "render failed: %s", err);
    return img;
}

/* Every radiance and coverage value is finite; coverage lies in [0, 1]. */
static void expect_sane(const render_image *img)
{
    size_t n = (size_t)img->width * (size_t)img->height;
    size_t bad = 0, badcov = 0;
    for (size_t i = 0; i < 3 * n; i++)
        if (!isfinite(img->rgb[i]) || img->rgb[i] < 0.0f) bad++;
    for (size_t i = 0; img->cov && i < n * (size_t)img->ncov; i++)
        if (!(img->cov[i] >= 0.0f && img->cov[i] <= 1.0f)) badcov++;
    cr_expect_eq(bad, 0, "%zu radiance values are NaN, infinite or negative", bad);
    cr_expect_eq(badcov, 0, "%zu coverage values outside [0, 1]", badcov);
}

static float cov_at(const render_image *img, int k, double x, double y)
{
    int i = (int)floor(x), j = (int)floor(y);
    cr_assert(i >= 0 && i < img->width && j >= 0 && j < img->height, "(%g, %g) outside the image", x, y);
    return img->cov[((size_t)j * (size_t)img->width + (size_t)i) * (size_t)img->ncov + (size_t)k];
}

/* A camera straight above the origin at height H over the ball centres (image axes: x right = +x,
 * y down = -y), so that the silhouette of a ball at (X, Y) is centred on its projection. */
static void top_camera(scene *s, double H, double fov_deg)
{
    s->camera.eye = v3(0, 0, H + R);
    s->camera.look_at = v3(0, 0, R);
    s->camera.up = v3(0, 1, 0);
    s->camera.fov = fov_deg * PI / 180.0;
}

/* Area of the silhouette of a ball of radius R at distance D on the optical axis, px^2: a circle
 * of radius f tan(asin(R / D)). */
static double silhouette_area(const scene *s, double D)
{
    double f = 0.5 * s->camera.height / tan(0.5 * s->camera.fov);
    double r = f * tan(asin(R / D));
    return PI * r * r;
}

static double max_abs_diff(const float *a, const float *b, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++) m = fmax(m, fabs((double)a[i] - (double)b[i]));
    return m;
}

/* ---- time --------------------------------------------------------------------------------------- */

/* Shutter 1e-9 s on a ball moving 0.4 m/s (0.4 nm of travel, ~1e-8 px) is the instant: the same
 * image as shutter 0 at the same open time, to a few samples flipping at the silhouette edge. */
Test(extremes_time, shutter_1e_9_is_the_instant)
{
    scene s;
    tu_scene(&s, 64, 48, 16);
    top_camera(&s, 1.0, 20.0);
    tu_ball_linear(&s, 3, 0.0, v3(-0.2, 0, R), 1.0, v3(0.2, 0, R));
    render_opts o = render_default_opts(&s);
    o.coverage = 1;
    o.open = 0.5;
    o.shutter = 0.0;
    render_image a = render_ok(&s, o);
    o.shutter = 1e-9;
    render_image b = render_ok(&s, o);
    expect_sane(&a);
    expect_sane(&b);
    double ca = tu_coverage_sum(&a, 0, NULL, NULL), cb = tu_coverage_sum(&b, 0, NULL, NULL);
    cr_expect(fabs(ca - cb) <= 2.0 / 16, "coverage %g px^2 at 0 s, %g px^2 at 1e-9 s", ca, cb);
    size_t n = 3 * (size_t)64 * 48, differ = 0;
    for (size_t i = 0; i < n; i++) differ += fabsf(a.rgb[i] - b.rgb[i]) > 1e-6f * fmaxf(a.rgb[i], 1e-3f);
    cr_expect(differ <= 3, "%zu of %zu values differ between shutter 0 and 1e-9 s (largest difference %g)", differ, n,
              max_abs_diff(a.rgb, b.rgb, n));
    /* and the ball is where it is at t = 0.5: the image centre */
    double cx, cy;
    tu_coverage_sum(&b, 0, &cx, &cy);
    cr_expect(fabs(cx - 32.0) < 0.05 && fabs(cy - 24.0) < 0.05, "centroid (%g, %g), expected (32, 24)", cx, cy);
    render_image_free(&a);
    render_image_free(&b);
    scene_free(&s);
}

/* The seed's cue ball moves from -0.3 m to 0 in 0.25 s and rests there. A 1000 s exposure is
 * dominated by the rest position: coverage there is (1000 - 0.25) / 1000 = 0.99975 of the samples
 * (at 64 spp: 1 or 63/64), where it started about 0.25 / 1000 (0 or 1/64), the summed coverage is
 * still the silhouette area, and the image differs from the static ball's only in the samples
 * whose time falls in the first 0.25 s (about 1.6 % of the pixels at most). */
Test(extremes_time, shutter_1000_s_is_an_exposure_of_the_rest_positions)
{
    scene s, st;
    tu_scene(&s, 96, 64, 64);
    tu_scene(&st, 96, 64, 64);
    top_camera(&s, 1.0, 40.0);
    top_camera(&st, 1.0, 40.0);
    tu_ball_linear(&s, 0, 0.0, v3(-0.3, 0, R), 0.25, v3(0.0, 0, R));
    tu_ball_static(&st, 0, v3(0.0, 0, R));
    render_opts o = render_default_opts(&s);
    o.coverage = 1;
    o.open = 0.0;
    o.shutter = 1000.0;
    render_image a = render_ok(&s, o), b = render_ok(&st, o);
    expect_sane(&a);
    camera_model m = camera_make(&s.camera);
    double xr, yr, xs, ys;
    cr_assert(camera_project(&m, v3(0, 0, R), &xr, &yr));
    cr_assert(camera_project(&m, v3(-0.3, 0, R), &xs, &ys));
    cr_expect(cov_at(&a, 0, xr, yr) >= 63.0f / 64.0f, "coverage at the rest point %g", (double)cov_at(&a, 0, xr, yr));
    cr_expect(cov_at(&a, 0, xs, ys) <= 1.0f / 64.0f, "coverage at the start point %g", (double)cov_at(&a, 0, xs, ys));
    double area = silhouette_area(&s, 1.0), sum = tu_coverage_sum(&a, 0, NULL, NULL);
    cr_expect(fabs(sum - area) < 0.02 * area, "summed coverage %g px^2, silhouette %g px^2", sum, area);
    size_t npix = (size_t)96 * 64, differ = 0;
    for (size_t p = 0; p < npix; p++)
        if (fabsf(a.rgb[3 * p + 1] - b.rgb[3 * p + 1]) > 1e-6f) differ++;
    cr_expect(differ <= npix / 50, "%zu of %zu pixels differ from the static exposure", differ, npix);
    render_image_free(&a);
    render_image_free(&b);
    scene_free(&s);
    scene_free(&st);
}

/* Two keys 1e-12 s apart make a jump (1e11 m/s): over [0, 1) the ball spends half the exposure
 * at each end, so each centre is covered about half the time and the summed coverage is two
 * halves of one silhouette. An instant between the two keys poses the ball on the segment, with
 * nothing non-finite from the tiny denominator. */
Test(extremes_time, keyframes_1e_12_s_apart)
{
    scene s;
    tu_scene(&s, 96, 64, 64);
    top_camera(&s, 1.0, 40.0);
    tu_ball_linear(&s, 5, 0.5, v3(-0.2, 0, R), 0.5 + 1e-12, v3(0.2, 0, R));
    render_opts o = render_default_opts(&s);
    o.coverage = 1;
    o.open = 0.0;
    o.shutter = 1.0;
    render_image a = render_ok(&s, o);
    expect_sane(&a);
    camera_model m = camera_make(&s.camera);
    double x0, y0, x1, y1;
    cr_assert(camera_project(&m, v3(-0.2, 0, R), &x0, &y0));
    cr_assert(camera_project(&m, v3(0.2, 0, R), &x1, &y1));
    double c0 = cov_at(&a, 0, x0, y0), c1 = cov_at(&a, 0, x1, y1);
    cr_expect(fabs(c0 - 0.5) <= 2.0 / 64 && fabs(c1 - 0.5) <= 2.0 / 64, "coverage at the two ends %g and %g", c0, c1);
    /* the streak between them is empty: 1e-12 of the exposure */
    cr_expect(cov_at(&a, 0, 0.5 * (x0 + x1), 0.5 * (y0 + y1)) == 0.0f);
    /* the off-axis silhouettes are slightly larger than the on-axis one: compare with a static
     * render of each end instead of the formula */
    double want = 0;
    for (int e = 0; e < 2; e++) {
        scene t;
        tu_scene(&t, 96, 64, 64);
        t.camera = s.camera;
        tu_ball_static(&t, 5, v3(e ? 0.2 : -0.2, 0, R));
        render_opts ot = o;
        ot.shutter = 0;
        render_image b = render_ok(&t, ot);
        want += 0.5 * tu_coverage_sum(&b, 0, NULL, NULL);
        render_image_free(&b);
        scene_free(&t);
    }
    double got = tu_coverage_sum(&a, 0, NULL, NULL);
    cr_expect(fabs(got - want) < 0.02 * want, "summed coverage %g px^2, half of each end %g px^2", got, want);
    render_image_free(&a);

    /* the instant halfway between the keys: the ball at the origin, the image centre */
    o.open = 0.5 + 0.5e-12;
    o.shutter = 0.0;
    render_image mid = render_ok(&s, o);
    expect_sane(&mid);
    double cx, cy;
    tu_coverage_sum(&mid, 0, &cx, &cy);
    cr_expect(fabs(cx - 48.0) < 0.5 && fabs(cy - 32.0) < 0.05, "centroid (%g, %g) between the keys, expected (48, 32)",
              cx, cy);
    render_image_free(&mid);
    scene_free(&s);
}

/* Ray times exactly on keyframe times (shutter 0 with open = a key's time) see the ball at that
 * key: the first key, a corner where the path turns, and the last key, each against the ball
 * placed statically there. The renderer's window keeps only the keys bracketing [t0, t1]; at a
 * key time the bracket is that key alone or its neighbours, and either must give the key. */
Test(extremes_time, ray_times_exactly_on_keyframe_times)
{
    const double kt[3] = {0.125, 0.375, 0.875}; /* exact in binary */
    const vec3 kp[3] = {v3(-0.2, -0.1, R), v3(0.05, 0.12, R), v3(0.2, -0.08, R)};
    scene s;
    tu_scene(&s, 64, 48, 16);
    top_camera(&s, 1.0, 40.0);
    tu_ball_linear(&s, 9, kt[0], kp[0], kt[1], kp[1]);
    scene_ball *b = &s.balls[0];
    b->keys = realloc(b->keys, 3 * sizeof *b->keys);
    b->nkeys = 3;
    b->keys[2] = (scene_key){kt[2], kp[2], q_identity()};
    for (int k = 0; k < 3; k++) {
        scene st;
        tu_scene(&st, 64, 48, 16);
        st.camera = s.camera;
        tu_ball_static(&st, 9, kp[k]);
        render_opts o = render_default_opts(&s);
        o.coverage = 1;
        o.open = kt[k];
        o.shutter = 0.0;
        render_image a = render_ok(&s, o), c = render_ok(&st, o);
        expect_sane(&a);
        double d = max_abs_diff(a.rgb, c.rgb, 3 * (size_t)64 * 48);
        cr_expect(d <= 1e-6, "key %d (t = %g): largest difference from the static ball %g", k, kt[k], d);
        double dc = max_abs_diff(a.cov, c.cov, (size_t)64 * 48);
        cr_expect(dc == 0.0, "key %d: coverage differs by %g", k, dc);
        /* and an exposure that ends exactly on a key (the end is excluded) or starts on one: its
         * coverage centroid is that of the ball at rest at its mean position over the exposure,
         * computed here from the keys by hand (before the first key and after the last the ball
         * rests there; between keys it moves linearly). */
        o.open = kt[k] - 0.01;
        o.shutter = 0.01;
        o.spp = 256; /* a centroid to about 0.015 px (1 sigma) on a ball 2.5 px in radius */
        render_image e = render_ok(&s, o);
        expect_sane(&e);
        o.open = kt[k];
        render_image f = render_ok(&s, o);
        expect_sane(&f);
        for (int side = 0; side < 2; side++) {
            double ta = side ? kt[k] : kt[k] - 0.01, tb = ta + 0.01, tm = 0.5 * (ta + tb);
            vec3 mean;
            if (tm <= kt[0]) mean = kp[0];
            else if (tm >= kt[2]) mean = kp[2];
            else {
                int g = tm < kt[1] ? 0 : 1;
                double u = (tm - kt[g]) / (kt[g + 1] - kt[g]);
                mean = v3_add(kp[g], v3_scale(v3_sub(kp[g + 1], kp[g]), u));
            }
            scene sm;
            tu_scene(&sm, 64, 48, 16);
            sm.camera = s.camera;
            tu_ball_static(&sm, 9, mean);
            render_opts om = o;
            om.open = 0.0;
            om.shutter = 0.0;
            render_image m = render_ok(&sm, om);
            double mx, my, ex, ey;
            tu_coverage_sum(&m, 0, &mx, &my);
            tu_coverage_sum(side ? &f : &e, 0, &ex, &ey);
            cr_expect(hypot(ex - mx, ey - my) < 0.05, "key %d, exposure %s it: centroid (%.3f, %.3f), at rest at the mean "
                      "position (%.3f, %.3f)", k, side ? "starting on" : "ending on", ex, ey, mx, my);
            render_image_free(&m);
            scene_free(&sm);
        }
        render_image_free(&a);
        render_image_free(&c);
        render_image_free(&e);
        render_image_free(&f);
        scene_free(&st);
    }
    scene_free(&s);
}

/* ---- distance ----------------------------------------------------------------------------------- */

/* A camera 10^4 m away with a field of view of a few 1e-5 rad (a telescope): the ball (about 6 px
 * in radius) lands where the pinhole model projects its centre and covers its silhouette area. */
Test(extremes_distance, camera_1e4_m_away)
{
    scene s;
    tu_scene(&s, 64, 48, 64);
    const double D = 1e4;
    s.camera.eye = v3(0, -D, 0.0);
    s.camera.eye.z = D * tan(10.0 * PI / 180.0); /* looking down at 10 degrees */
    s.camera.look_at = v3(0, 0, R);
    s.camera.up = v3(0, 0, 1);
    double f = 6.0 * D / R; /* px: a ball radius of about 6 px */
    s.camera.fov = 2.0 * atan(0.5 * 48 / f);
    vec3 c = v3(0.04, 0.0, R); /* about 8 px right of the centre */
    tu_ball_static(&s, 8, c);
    render_opts o = render_default_opts(&s);
    o.coverage = 1;
    o.shutter = 0;
    render_image a = render_ok(&s, o);
    expect_sane(&a);
    camera_model m = camera_make(&s.camera);
    double px = NAN, py = NAN, cx, cy;
    cr_assert(camera_project(&m, c, &px, &py));
    double sum = tu_coverage_sum(&a, 0, &cx, &cy);
    cr_expect(fabs(cx - px) < 0.05 && fabs(cy - py) < 0.05, "centroid (%g, %g), pinhole (%g, %g)", cx, cy, px, py);
    double dist = v3_len(v3_sub(c, s.camera.eye));
    double area = PI * pow(m.focal * tan(asin(R / dist)), 2);
    cr_expect(fabs(sum - area) < 0.02 * area, "coverage %g px^2, silhouette %g px^2", sum, area);
    render_image_free(&a);
    scene_free(&s);
}

/* ---- size and samples -------------------------------------------------------------------------- */

/* A 1x1 image is one pixel spanning the whole view: its value is the mean of a finer image of
 * the same view, to the sampling noise. */
Test(extremes_size, one_by_one_is_the_mean_of_the_view)
{
    scene s;
    tu_scene(&s, 1, 1, 4096);
    top_camera(&s, 0.3, 30.0);
    tu_ball_linear(&s, 1, 0.0, v3(-0.02, 0, R), 1.0, v3(0.03, 0.01, R));
    tu_ball_static(&s, 11, v3(0.06, -0.04, R));
    render_opts o = render_default_opts(&s);
    o.coverage = 1;
    o.shutter = 1.0;
    render_image one = render_ok(&s, o);
    expect_sane(&one);
    o.width = o.height = 32;
    o.spp = 16;
    render_image fine = render_ok(&s, o);
    for (int ch = 0; ch < 3; ch++) {
        double mean = 0;
        for (size_t p = 0; p < 32 * 32; p++) mean += (double)fine.rgb[3 * p + (size_t)ch] / (32.0 * 32.0);
        cr_expect(fabs((double)one.rgb[ch] - mean) < 0.02 * mean + 1e-4, "channel %d: 1x1 %g, mean of 32x32 %g", ch,
                  (double)one.rgb[ch], mean);
    }
    for (int k = 0; k < 2; k++) {
        double mean = tu_coverage_sum(&fine, k, NULL, NULL) / (32.0 * 32.0);
        cr_expect(fabs((double)one.cov[k] - mean) < 0.01, "ball %d coverage: 1x1 %g, mean of 32x32 %g", k,
                  (double)one.cov[k], mean);
    }
    render_image_free(&one);
    render_image_free(&fine);
    scene_free(&s);
}

static long max_rss_kib(void)
{
    struct rusage u;
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss;
}

/* 8192x8192: 67.1 M pixels. What render_scene() returns is 12 bytes a pixel of float RGB (and 4 a
 * pixel per coverage channel when asked for); render_memory_bytes(), by which breakshot-render
 * refuses what does not fit, must count at least that, and the process's peak memory may grow by
 * no more than its estimate plus 64 MB (per-thread sample buffers, the glyph atlas, the table)
 * while rendering it at 1 spp. The extreme aspect ratios 8192x2 and 2x8192 are rendered in every
 * build; the 8192x8192 render is skipped under ASan, whose shadow memory multiplies the peak. */
Test(extremes_size, image_8192_squared_is_memory_bounded, .timeout = 120)
{
    const size_t W = 8192, H = 8192;
    scene s;
    tu_scene(&s, 8, 8, 1);
    top_camera(&s, 1.0, 20.0);
    tu_ball_static(&s, 2, v3(0, 0, R));
    render_opts o = render_default_opts(&s);
    o.spp = 1;
    o.shutter = 0;
    o.threads = 2;
    const int strips[2][2] = {{8192, 2}, {2, 8192}};
    for (int k = 0; k < 2; k++) {
        o.width = strips[k][0];
        o.height = strips[k][1];
        o.coverage = k;
        render_image a = render_ok(&s, o);
        expect_sane(&a);
        /* the estimate covers what was returned */
        const double returned = (double)a.width * a.height * (3.0 + a.ncov) * sizeof(float);
        cr_expect_geq(render_memory_bytes(&o, s.nballs), returned, "%dx%d, coverage %d: estimate %.0f < returned %.0f",
                      o.width, o.height, k, render_memory_bytes(&o, s.nballs), returned);
        render_image_free(&a);
    }
    o.coverage = 0;
    if (getenv("BREAKSHOT_ASAN")) {
        scene_free(&s);
        cr_skip("8192x8192: the peak memory is not measurable under ASan (shadow memory)");
    }
    o.width = (int)W;
    o.height = (int)H;
    const double bound = render_memory_bytes(&o, s.nballs);
    long before = max_rss_kib();
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    render_image a = render_ok(&s, o);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    long after = max_rss_kib();
    double grew = 1024.0 * (double)(after - before);
    cr_expect_geq(bound, (double)W * (double)H * 3 * sizeof(float), "the estimate misses the framebuffer");
    cr_expect(grew <= bound + 64e6, "peak memory grew by %.0f MB, estimate %.0f MB", grew / 1e6, bound / 1e6);
    /* a real measurement: the framebuffer was touched, so the peak grew by most of it */
    cr_expect(grew >= 0.5 * (double)W * (double)H * 3 * sizeof(float), "peak memory grew by only %.0f MB", grew / 1e6);
    /* the ball is in the middle, the corners are cloth, nothing is NaN */
    size_t mid = (H / 2) * W + W / 2;
    cr_expect(a.rgb[3 * mid + 0] > 2.0f * a.rgb[3 * 0 + 0], "the ball is not in the centre");
    expect_sane(&a);
    fprintf(stderr, "extremes: 8192x8192 at 1 spp rendered in %.1f s, peak memory grew %.0f MB (estimate %.0f MB)\n",
            (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec), grew / 1e6, bound / 1e6);
    render_image_free(&a);
    scene_free(&s);
}

/* Beyond the documented limit of 2^28 pixels render_scene() refuses, whatever the host's memory:
 * before allocating anything, with the limit in the message. Outside ASan the test process may
 * not grow by more than 1 GB (RLIMIT_AS), so a renderer that let such an image through fails at
 * its first allocation instead of rendering 3 GB. */
Test(extremes_size, beyond_2_28_pixels_is_refused)
{
    if (!getenv("BREAKSHOT_ASAN")) {
        long pages = 0, page = sysconf(_SC_PAGESIZE);
        FILE *f = fopen("/proc/self/statm", "r");
        if (f) {
            if (fscanf(f, "%ld", &pages) != 1) pages = 0;
            fclose(f);
        }
        struct rlimit lim;
        if (pages > 0 && getrlimit(RLIMIT_AS, &lim) == 0) {
            rlim_t want = (rlim_t)pages * (rlim_t)page + ((rlim_t)1 << 30);
            if (lim.rlim_max == RLIM_INFINITY || want < lim.rlim_max) lim.rlim_cur = want;
            cr_assert_eq(setrlimit(RLIMIT_AS, &lim), 0);
        }
    }
    scene s;
    tu_scene(&s, 8, 8, 1);
    tu_ball_static(&s, 2, v3(0, 0, R));
    render_opts o = render_default_opts(&s);
    o.spp = 1;
    const int sizes[3][2] = {{65536, 65536}, {16385, 16384}, {65536, 4097}};
    for (int k = 0; k < 3; k++) {
        o.width = sizes[k][0];
        o.height = sizes[k][1];
        render_image img;
        char err[256] = "";
        cr_expect_eq(render_scene(&s, &o, &img, err, sizeof err), ST_LIMIT, "%dx%d", o.width, o.height);
        cr_expect(strstr(err, "268435456 pixels"), "%dx%d: %s", o.width, o.height, err);
        cr_expect_null(img.rgb);
    }
    scene_free(&s);
}

/* One sample per pixel: every coverage value is 0 or 1, the image is finite, and the summed
 * coverage of a moving ball is still its silhouette area to binomial noise (at most
 * 5 sqrt(sum a(1 - a)) with the high-sample coverage a, about 15 % here). */
Test(extremes_size, one_sample_per_pixel)
{
    scene s;
    tu_scene(&s, 96, 64, 1);
    top_camera(&s, 1.0, 12.0);
    tu_ball_linear(&s, 4, 0.0, v3(-0.06, 0, R), 1.0, v3(0.06, 0, R));
    render_opts o = render_default_opts(&s);
    o.coverage = 1;
    o.shutter = 1.0;
    render_image a = render_ok(&s, o);
    expect_sane(&a);
    size_t npix = (size_t)96 * 64, odd = 0;
    for (size_t p = 0; p < npix; p++) odd += a.cov[p] != 0.0f && a.cov[p] != 1.0f;
    cr_expect_eq(odd, 0, "%zu pixels with fractional coverage at 1 spp", odd);
    o.spp = 256;
    render_image ref = render_ok(&s, o);
    double var = 0;
    for (size_t p = 0; p < npix; p++) var += (double)ref.cov[p] * (1.0 - (double)ref.cov[p]);
    double got = tu_coverage_sum(&a, 0, NULL, NULL), want = tu_coverage_sum(&ref, 0, NULL, NULL);
    cr_expect(fabs(got - want) <= 5.0 * sqrt(var), "1 spp coverage %g px^2, 256 spp %g px^2 (sigma %g)", got, want,
              sqrt(var));
    render_image_free(&a);
    render_image_free(&ref);
    scene_free(&s);
}

/* What cannot be rendered is a clear error, not an empty or garbage image. */
Test(extremes_size, zero_sizes_and_samples_are_errors)
{
    scene s;
    tu_scene(&s, 8, 8, 1);
    render_opts o = render_default_opts(&s);
    const int bad[3][3] = {{0, 8, 1}, {8, 0, 1}, {8, 8, 0}};
    for (int k = 0; k < 3; k++) {
        o.width = bad[k][0];
        o.height = bad[k][1];
        o.spp = bad[k][2];
        render_image img;
        char err[256] = "";
        cr_expect_eq(render_scene(&s, &o, &img, err, sizeof err), -1, "case %d rendered", k);
        cr_expect(strstr(err, "at least 1") != NULL, "case %d: message '%s'", k, err);
        cr_expect(img.rgb == NULL && img.cov == NULL);
    }
    scene_free(&s);
}
