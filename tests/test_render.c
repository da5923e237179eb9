/* test_render.c — the tracer: intersections, posing at ray times, images against geometry. */
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "camera.h"
#include "render.h"
#include "rng.h"
#include "rt.h"
#include "shading.h"
#include "testutil.h"
#include "traj.h"

#define R SCENE_BALL_RADIUS

/* ---- ray-sphere ----------------------------------------------------------------------------- */

Test(render_geom, sphere_hit_from_outside)
{
    double s;
    cr_assert(rt_sphere_hit(v3(0, -5, 0), v3(0, 1, 0), v3(0, 0, 0), 1.0, 0.0, INFINITY, &s));
    cr_expect_float_eq(s, 4.0, 1e-14);
    /* beyond smax: no hit */
    cr_expect(!rt_sphere_hit(v3(0, -5, 0), v3(0, 1, 0), v3(0, 0, 0), 1.0, 0.0, 3.9, &s));
    /* behind the origin: no hit */
    cr_expect(!rt_sphere_hit(v3(0, 5, 0), v3(0, 1, 0), v3(0, 0, 0), 1.0, 0.0, INFINITY, &s));
}

Test(render_geom, sphere_hit_grazing)
{
    double s;
    /* a ray passing at distance exactly r touches the sphere at its tangent point */
    cr_expect(rt_sphere_hit(v3(1, -5, 0), v3(0, 1, 0), v3(0, 0, 0), 1.0, 0.0, INFINITY, &s));
    cr_expect_float_eq(s, 5.0, 1e-12);
    /* 1e-9 outside misses, 1e-9 inside hits near the tangent point (s = 5 - sqrt(2e-9)) */
    cr_expect(!rt_sphere_hit(v3(1 + 1e-9, -5, 0), v3(0, 1, 0), v3(0, 0, 0), 1.0, 0.0, INFINITY, &s));
    cr_assert(rt_sphere_hit(v3(1 - 1e-9, -5, 0), v3(0, 1, 0), v3(0, 0, 0), 1.0, 0.0, INFINITY, &s));
    cr_expect_float_eq(s, 5.0 - sqrt(2e-9 - 1e-18), 1e-9);
}

Test(render_geom, sphere_hit_from_inside)
{
    double s;
    vec3 d = v3_norm(v3(1, 2, 3));
    cr_assert(rt_sphere_hit(v3(0.1, 0.2, -0.1), d, v3(0.1, 0.2, -0.1), 0.25, 0.0, INFINITY, &s));
    cr_expect_float_eq(s, 0.5, 1e-14); /* from the centre the exit is one radius away */
}

Test(render_geom, sphere_hit_far_camera)
{
    /* 10^4 m away, a ball of radius R: the hit point lies on the sphere to a few ulps of the
     * distance travelled (ulp(1e4 m) = 1.8e-12 m) */
    double s;
    vec3 o = v3(0, -1e4, 0), d = v3_norm(v3(0.5 * R / 1e4, 1, 0));
    cr_assert(rt_sphere_hit(o, d, v3(0, 0, 0), R * R, 0.0, INFINITY, &s));
    vec3 p = v3_add(o, v3_scale(d, s));
    cr_expect_float_eq(v3_len(p), R, 1e-11, "|p| - R = %g", v3_len(p) - R);
}

/* ---- poses at ray times --------------------------------------------------------------------- */

Test(render_pose, window_pose_equals_scene_pose)
{
    scene_key k[4] = {{0.1, {0, 0, R}, {1, 0, 0, 0}},
                      {0.3, {0.2, 0.1, R}, {1, 0, 0, 0}},
                      {0.35, {0.25, 0.3, R}, {1, 0, 0, 0}},
                      {0.9, {0.5, 0.3, R}, {1, 0, 0, 0}}};
    k[2].q = q_axis_angle(v3(1, 0, 0), 1.0);
    k[3].q = q_axis_angle(v3(0, 1, 0), 2.0);
    scene s;
    scene_defaults(&s);
    s.nballs = 1;
    s.balls[0] = (scene_ball){.number = 3, .radius = R, .nkeys = 4, .keys = k};
    double windows[][2] = {{0.0, 1.0}, {0.2, 0.32}, {0.3, 0.35}, {0.95, 2.0}, {-1.0, 0.05}, {0.3, 0.3}};
    for (size_t w = 0; w < sizeof windows / sizeof windows[0]; w++) {
        rt_ball b;
        rt_balls_prepare(&s, windows[w][0], windows[w][1], &b);
        for (int i = 0; i <= 100; i++) {
            double t = windows[w][0] + (windows[w][1] - windows[w][0]) * i / 100.0;
            vec3 p0, p1;
            quat q0, q1;
            scene_ball_pose(&s.balls[0], t, &p0, &q0);
            p1 = rt_ball_centre(&b, t, &q1);
            cr_expect(p0.x == p1.x && p0.y == p1.y && p0.z == p1.z, "window %zu t=%.17g", w, t);
            cr_expect(q0.w == q1.w && q0.x == q1.x && q0.y == q1.y && q0.z == q1.z, "window %zu t=%.17g", w, t);
            /* the swept box holds the ball */
            cr_expect(p1.x - R >= b.bmin.x && p1.x + R <= b.bmax.x && p1.y - R >= b.bmin.y && p1.y + R <= b.bmax.y);
        }
        /* ray times exactly on the key times */
        for (int j = 0; j < 4; j++) {
            vec3 p1 = rt_ball_centre(&b, k[j].t, NULL);
            if (k[j].t >= windows[w][0] && k[j].t <= windows[w][1])
                cr_expect(p1.x == k[j].p.x && p1.y == k[j].p.y, "key %d in window %zu", j, w);
        }
    }
}

/* The swept box of a ball whose path turns inside the window holds the ball at the turn: keys at
 * 0, 1 and 2 s along a V, (0, 0) -> (0.5, 0.5) -> (1, 0), seen in [0.5, 1.5]; the centres at the
 * window's ends are (0.25, 0.25) and (0.75, 0.25), and the box must reach the key at 1 s, half a
 * metre up, radius included (a cushion's rebound inside the shutter, drawn large). */
Test(render_pose, the_swept_box_holds_the_ball_where_its_path_turns)
{
    scene s;
    scene_defaults(&s);
    scene_ball *sb = tu_ball_add(&s, 3, 3);
    for (int j = 0; j < 3; j++) {
        sb->keys[j].t = j;
        sb->keys[j].p = v3(0.5 * j, j == 1 ? 0.5 : 0.0, R);
    }
    rt_ball b;
    rt_balls_prepare(&s, 0.5, 1.5, &b);
    for (int i = 0; i <= 100; i++) {
        const double t = 0.5 + i / 100.0, u = t <= 1.0 ? t : 2.0 - t;
        const vec3 p = v3(0.5 * t, 0.5 * u, R); /* the V by hand */
        cr_expect(p.x - R >= b.bmin.x && p.x + R <= b.bmax.x && p.y - R >= b.bmin.y && p.y + R <= b.bmax.y,
                  "t = %g: the ball at (%g, %g) is outside the box [%g, %g] x [%g, %g]", t, p.x, p.y, b.bmin.x,
                  b.bmax.x, b.bmin.y, b.bmax.y);
    }
    scene_free(&s);
}

Test(render_pose, rest_outside_the_window_costs_no_interpolation)
{
    scene s;
    tu_scene(&s, 8, 8, 1);
    tu_ball_linear(&s, 1, 1.0, v3(0, 0, R), 2.0, v3(1, 0, R));
    rt_ball b;
    rt_balls_prepare(&s, 0.0, 0.5, &b); /* before it moves */
    cr_expect(!b.moving && !b.turning);
    cr_expect(b.c0.x == 0.0);
    rt_balls_prepare(&s, 2.5, 3.0, &b); /* after it stopped */
    cr_expect(!b.moving && b.c0.x == 1.0);
    rt_balls_prepare(&s, 0.5, 1.5, &b);
    cr_expect(b.moving);
    scene_free(&s);
}

/* ---- images --------------------------------------------------------------------------------- */

static render_image render_or_die(const scene *s, render_opts o)
{
    render_image img;
    char err[512];
    cr_assert_eq(render_scene(s, &o, &img, err, sizeof err), 0, "%s", err);
    return img;
}

/* A moving ball rendered with shutter 0 at time t is the ball placed statically where it is at
 * t: the same bits. */
Test(render_image, shutter_zero_equals_static_ball)
{
    scene a, b;
    tu_scene(&a, 64, 48, 16);
    tu_scene(&b, 64, 48, 16);
    a.camera.eye = b.camera.eye = v3(0, -0.5, 0.25);
    a.camera.look_at = b.camera.look_at = v3(0, 0, 0.02);
    tu_ball_linear(&a, 9, 0.0, v3(-0.2, 0, R), 1.0, v3(0.2, 0, R));
    tu_ball_static(&b, 9, v3(0.0, 0, R)); /* -0.2 + 0.4 * 0.5 is exactly 0 */
    render_opts o = render_default_opts(&a);
    o.open = 0.5;
    o.shutter = 0.0;
    render_image ia = render_or_die(&a, o), ib = render_or_die(&b, o);
    cr_expect(memcmp(ia.rgb, ib.rgb, sizeof(float) * 3 * 64 * 48) == 0);
    /* and the ball is really in the picture: the centre pixel differs from the empty cloth */
    scene e;
    tu_scene(&e, 64, 48, 16);
    e.camera = a.camera;
    render_image ie = render_or_die(&e, o);
    double x = 0, y = 0;
    camera_model m = camera_make(&a.camera);
    cr_assert(camera_project(&m, v3(0, 0, R), &x, &y));
    size_t p = (size_t)floor(y) * 64 + (size_t)floor(x);
    cr_expect(fabsf(ia.rgb[3 * p + 1] - ie.rgb[3 * p + 1]) > 0.01f);
    render_image_free(&ia);
    render_image_free(&ib);
    render_image_free(&ie);
    scene_free(&a);
    scene_free(&b);
    scene_free(&e);
}

/* Top-down camera: the static ball's coverage is the area of its silhouette, pi (f r / D)^2 to
 * first order (the exact perspective silhouette of a sphere is a circle of radius
 * f tan(asin(r / D)) on the axis), and blur spreads that area along the streak without changing
 * it. */
Test(render_image, blur_conserves_coverage)
{
    const double H = 1.0; /* eye height above the ball centre */
    scene s;
    tu_scene(&s, 96, 64, 64);
    s.camera.eye = v3(0, 0, H + R);
    s.camera.look_at = v3(0, 0, R);
    s.camera.up = v3(0, 1, 0);
    s.camera.fov = 12.0 * PI / 180.0;
    tu_ball_static(&s, 2, v3(0, 0, R));
    render_opts o = render_default_opts(&s);
    o.coverage = 1;
    o.shutter = 0.0;
    render_image st = render_or_die(&s, o);
    double f = 0.5 * 64 / tan(0.5 * s.camera.fov);
    double rpx = f * tan(asin(R / H));
    double area = PI * rpx * rpx;
    double a0 = tu_coverage_sum(&st, 0, NULL, NULL);
    cr_expect(fabs(a0 - area) < 0.01 * area, "static coverage %g px^2, silhouette %g px^2", a0, area);

    /* the same ball moving 0.12 m sideways during the exposure (a streak of ~ 2 diameters) */
    scene m;
    tu_scene(&m, 96, 64, 64);
    m.camera = s.camera;
    tu_ball_linear(&m, 2, 0.0, v3(-0.06, 0, R), 1.0, v3(0.06, 0, R));
    render_opts om = render_default_opts(&m);
    om.coverage = 1;
    om.shutter = 1.0;
    render_image mv = render_or_die(&m, om);
    double cx, cy;
    double a1 = tu_coverage_sum(&mv, 0, &cx, &cy);
    cr_expect(fabs(a1 - a0) < 0.01 * a0, "moving coverage %g px^2, static %g px^2", a1, a0);
    /* the coverage-weighted centroid is the time-averaged centre: the image centre */
    cr_expect(fabs(cx - 48.0) < 0.05 && fabs(cy - 32.0) < 0.05, "centroid (%g, %g)", cx, cy);
    /* and it is a streak: the pixel 1.5 radii right of the centre is covered while the centre
     * is within one radius of it, (x - r, 0.06] out of [-0.06, 0.06] (x in metres on the ball's
     * plane, a pixel spanning H / f m) */
    int ipx = 48 + (int)floor(rpx * 1.5);
    double x = (ipx + 0.5 - 48.0) * H / f;
    double want = (0.06 - (x - R)) / 0.12;
    double edge = 0.5 * ((double)mv.cov[31 * 96 + ipx] + (double)mv.cov[32 * 96 + ipx]);
    cr_expect(fabs(edge - want) < 0.04, "coverage at 1.5 radii along the streak: %g, expected %g", edge, want);
    render_image_free(&st);
    render_image_free(&mv);
    scene_free(&s);
    scene_free(&m);
}

/* Pinhole geometry worked out by hand: eye at (0, 0, 1) looking along +y, z up, 90 degree
 * vertical field of view on a 200 x 100 image: focal length 50 px, principal point (100, 50).
 * A point (X, Y, Z) lands at x = 100 + 50 X / Y, y = 50 - 50 (Z - 1) / Y. */
Test(render_image, projected_centre_lands_where_the_pinhole_says)
{
    const double pts[][3] = {{0.5, 2.0, 1.25}, {-0.79, 2.5, 0.72}, {0.1, 3.0, 0.95}};
    for (int k = 0; k < 3; k++) {
        scene s;
        tu_scene(&s, 200, 100, 256);
        s.camera.eye = v3(0, 0, 1);
        s.camera.look_at = v3(0, 1, 1);
        s.camera.up = v3(0, 0, 1);
        s.camera.fov = PI / 2;
        tu_ball_static(&s, 5, v3(pts[k][0], pts[k][1], pts[k][2]));
        s.balls[0].radius = 0.1;
        render_opts o = render_default_opts(&s);
        o.coverage = 1;
        o.shutter = 0;
        render_image img = render_or_die(&s, o);
        double cx, cy;
        tu_coverage_sum(&img, 0, &cx, &cy);
        double ex = 100.0 + 50.0 * pts[k][0] / pts[k][1];
        double ey = 50.0 - 50.0 * (pts[k][2] - 1.0) / pts[k][1];
        /* The silhouette of a sphere is the section of its tangent cone (half-angle
         * a = asin(r / D)) by the image plane: an ellipse whose extremes along the radial
         * direction sit at f tan(th -/+ a), th the angle of the centre off the axis. Its centroid
         * is its centre, f (tan(th + a) + tan(th - a)) / 2 from the principal point. */
        double dx = ex - 100.0, dy = ey - 50.0, dpx = hypot(dx, dy);
        double D = v3_len(v3_sub(v3(pts[k][0], pts[k][1], pts[k][2]), s.camera.eye));
        double th = atan(dpx / 50.0), a = asin(0.1 / D);
        double rad = 25.0 * (tan(th + a) + tan(th - a));
        double gx = dpx > 0 ? 100.0 + dx / dpx * rad : 100.0, gy = dpx > 0 ? 50.0 + dy / dpx * rad : 50.0;
        cr_expect(fabs(cx - gx) < 0.02 && fabs(cy - gy) < 0.02, "point %d: centroid (%g, %g), expected (%g, %g)", k,
                  cx, cy, gx, gy);
        cr_expect_eq((int)floor(cx), (int)floor(ex));
        cr_expect_eq((int)floor(cy), (int)floor(ey));
        render_image_free(&img);
        scene_free(&s);
    }
}

/* The balls at rest are tested in SIMD lanes by rays from ball surfaces (trace.c): the AVX2 and the
 * SSE2 kernels and the scalar loops must give the same image to the bit, on the seed (two moving
 * balls among fourteen at rest: the kernels' results merged with the moving balls' in index
 * order) and on the break on a pool table (prisms, pockets; most balls moving). */
Test(render_image, simd_kernels_and_scalar_loops_give_the_same_bits)
{
    const char *scenes[2] = {"scenes/seed-motion-blur.yaml", "scenes/break-rack.yaml"};
    for (int k = 0; k < 2; k++) {
        scene s;
        char err[1024];
        char *path = tu_top(scenes[k]);
        cr_assert_eq(scene_load(path, &s, err, sizeof err), 0, "%s", err);
        if (k == 1) /* every other ball of the rack moves 8 cm while the shutter is open */
            for (int i = 1; i < s.nballs; i += 2) {
                scene_ball *b = &s.balls[i];
                scene_key k0 = b->keys[0];
                b->keys = realloc(b->keys, 2 * sizeof *b->keys);
                cr_assert(b->keys);
                b->nkeys = 2;
                b->keys[0] = k0;
                b->keys[0].t = s.camera.shutter_open;
                b->keys[1] = k0;
                b->keys[1].t = s.camera.shutter_open + s.camera.shutter;
                b->keys[1].p = v3_add(k0.p, v3(0.08 * cos(i), 0.08 * sin(i), 0.0));
            }
        render_opts o = render_default_opts(&s);
        o.width = 120;
        o.height = 80;
        o.spp = 9;
        o.coverage = 1;
        o.threads = 1;
        render_image img[3];
        int levels = __builtin_cpu_supports("avx2") ? 3 : 2;
        for (int level = 0; level < levels; level++) {
            rt_simd_force(level);
            img[level] = render_or_die(&s, o);
        }
        rt_simd_force(-1);
        cr_expect_eq(rt_simd_level(), levels - 1, "the CPU's choice is its best kernels");
        for (int level = 1; level < levels; level++) {
            cr_expect(memcmp(img[0].rgb, img[level].rgb, sizeof(float) * 3 * 120 * 80) == 0, "%s: level %d", scenes[k], level);
            cr_expect(memcmp(img[0].cov, img[level].cov, sizeof(float) * 120 * 80 * (size_t)img[0].ncov) == 0,
                      "%s: level %d coverage", scenes[k], level);
        }
        for (int level = 0; level < levels; level++) render_image_free(&img[level]);
        scene_free(&s);
        free(path);
    }
}

Test(render_image, bit_identical_across_thread_counts)
{
    scene s;
    char err[1024];
    char *path = tu_top("scenes/seed-motion-blur.yaml");
    cr_assert_eq(scene_load(path, &s, err, sizeof err), 0, "%s", err);
    render_opts o = render_default_opts(&s);
    o.width = 90;
    o.height = 60;
    o.spp = 9;
    o.coverage = 1;
    o.seed = 7;
    render_image ref;
    for (int threads = 1; threads <= 3; threads++) {
        o.threads = threads;
        render_image img = render_or_die(&s, o);
        if (threads == 1) {
            ref = img;
            continue;
        }
        cr_expect(memcmp(ref.rgb, img.rgb, sizeof(float) * 3 * 90 * 60) == 0, "%d threads", threads);
        cr_expect(memcmp(ref.cov, img.cov, sizeof(float) * 90 * 60 * (size_t)img.ncov) == 0, "%d threads", threads);
        render_image_free(&img);
    }
    /* the Sobol and joint samplers too, coverage included */
    const bs_sampler others[2] = {BS_SAMPLER_SOBOL, BS_SAMPLER_JOINT};
    for (int k = 0; k < 2; k++) {
        o.sampler = others[k];
        o.threads = 1;
        render_image s1 = render_or_die(&s, o);
        for (int threads = 2; threads <= 3; threads++) {
            o.threads = threads;
            render_image s2 = render_or_die(&s, o);
            cr_expect(memcmp(s1.rgb, s2.rgb, sizeof(float) * 3 * 90 * 60) == 0, "sampler %d, 1 and %d threads", k, threads);
            cr_expect(memcmp(s1.cov, s2.cov, sizeof(float) * 90 * 60 * (size_t)s1.ncov) == 0, "sampler %d, %d threads",
                      k, threads);
            render_image_free(&s2);
        }
        cr_expect(memcmp(s1.rgb, ref.rgb, sizeof(float) * 3 * 90 * 60) != 0, "sampler %d differs from stratified", k);
        render_image_free(&s1);
    }
    o.sampler = BS_SAMPLER_STRATIFIED;
    /* a different seed gives a different image (the seed is really used) */
    o.seed = 8;
    render_image other = render_or_die(&s, o);
    cr_expect(memcmp(ref.rgb, other.rgb, sizeof(float) * 3 * 90 * 60) != 0);
    render_image_free(&other);
    render_image_free(&ref);
    scene_free(&s);
    free(path);
}

/* ---- numbers -------------------------------------------------------------------------------- */

/* Correlation of two equally long arrays. */
static double correlation(const double *a, const double *b, int n)
{
    double ma = 0, mb = 0;
    for (int i = 0; i < n; i++) {
        ma += a[i];
        mb += b[i];
    }
    ma /= n;
    mb /= n;
    double sab = 0, saa = 0, sbb = 0;
    for (int i = 0; i < n; i++) {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
    }
    return sab / sqrt(saa * sbb);
}

static double mask_at(const rt_glyphs *g, int number, double u, double v)
{
    /* nearest texel of the glyph at disc coordinates (u right, v up) in [-1, 1] */
    int n = g->size;
    int x = (int)floor((0.5 + 0.5 * u) * n), y = (int)floor((0.5 - 0.5 * v) * n);
    if (x < 0 || y < 0 || x >= n || y >= n) return 0.0;
    return g->mask[number][y * n + x];
}

/* Render ball 13 face-on from the front (-y) and from the back (+y) through a long lens, and
 * check that the dark ink in the picture matches the glyph as a reader sees it — not its mirror
 * image (the seed's 13 ball was wrong). Geometry by hand: with the camera on the disc's axis at
 * distance D and focal length f px, a point of the ball at lateral offset (a, b) (a to the
 * viewer's right, b up) lands at (cx + f a / D, cy - f b / D) to within (r/D) ~ 1 %; on the disc,
 * a = r sin(27°) u and b = r sin(27°) v for disc coordinates (u, v). */
Test(render_texture, numbers_read_the_right_way_round_on_both_sides)
{
    rt_glyphs g;
    char err[256];
    cr_assert_eq(rt_glyphs_make(&g, err, sizeof err), 0, "%s", err);
    const int W = 128;
    const double D = 3.0, sin_disc = sin(27.0 * PI / 180.0);
    for (int side = 0; side < 2; side++) {
        scene s;
        tu_scene(&s, W, W, 16);
        double y = side == 0 ? -D : D;
        s.camera.eye = v3(0, y, R);
        s.camera.look_at = v3(0, 0, R);
        s.camera.up = v3(0, 0, 1);
        double f = 60.0 * D / R; /* the ball's radius spans 60 px */
        s.camera.fov = 2.0 * atan(0.5 * W / f);
        s.environment = v3(0.5, 0.5, 0.5);
        s.nlights = 1;
        s.lights[0] = (scene_light){v3(0, y * 0.5, 2.0), 0.5, 0.5, v3(40, 40, 40)};
        tu_ball_static(&s, 13, v3(0, 0, R));
        render_opts o = render_default_opts(&s);
        o.shutter = 0;
        render_image img = render_or_die(&s, o);
        double *ink = malloc(sizeof(double) * (size_t)W * (size_t)W), *want = malloc(sizeof(double) * (size_t)W * (size_t)W),
               *mirror = malloc(sizeof(double) * (size_t)W * (size_t)W);
        int n = 0;
        for (int j = 0; j < W; j++)
            for (int i = 0; i < W; i++) {
                double a = (i + 0.5 - 0.5 * W) * D / f, b = -(j + 0.5 - 0.5 * W) * D / f;
                double u = a / (R * sin_disc), v = b / (R * sin_disc);
                if (u * u + v * v > 0.8) continue; /* inside the white disc only */
                const float *px = &img.rgb[3 * (j * W + i)];
                ink[n] = -(px[0] + px[1] + px[2]);
                want[n] = mask_at(&g, 13, u, v);
                mirror[n] = mask_at(&g, 13, -u, v);
                n++;
            }
        cr_assert(n > 1000, "disc pixels: %d", n);
        double c_ok = correlation(ink, want, n), c_mirror = correlation(ink, mirror, n);
        cr_expect(c_ok > 0.8, "side %d: correlation with the glyph %g", side, c_ok);
        cr_expect(c_ok - c_mirror > 0.3, "side %d: glyph %g vs mirror image %g", side, c_ok, c_mirror);
        free(ink);
        free(want);
        free(mirror);
        render_image_free(&img);
        scene_free(&s);
    }
    rt_glyphs_free(&g);
}

/* Stripe balls are white at the poles and coloured on the band; solids are coloured all over
 * but for the discs; the cue ball is plain white. */
Test(render_texture, solids_stripes_and_cue_ball)
{
    rt_glyphs g;
    char err[256];
    cr_assert_eq(rt_glyphs_make(&g, err, sizeof err), 0, "%s", err);
    scene s;
    tu_scene(&s, 8, 8, 1);
    tu_ball_static(&s, 0, v3(0, 0, R));
    tu_ball_static(&s, 3, v3(0.1, 0, R));
    tu_ball_static(&s, 11, v3(0.2, 0, R));
    rt_ball b[3];
    rt_balls_prepare(&s, 0, 0, b);
    vec3 pole = v3(0, 0, 1), band = v3(1, 0, 0);
    vec3 cue = rt_ball_albedo(&b[0], &g, band);
    cr_expect(cue.x > 0.8 && cue.y > 0.8 && cue.z > 0.7);
    vec3 red_pole = rt_ball_albedo(&b[1], &g, pole), red_band = rt_ball_albedo(&b[1], &g, band);
    cr_expect(red_pole.x > 0.5 && red_pole.y < 0.05 && red_band.x > 0.5 && red_band.y < 0.05);
    vec3 st_pole = rt_ball_albedo(&b[2], &g, pole), st_band = rt_ball_albedo(&b[2], &g, band);
    cr_expect(st_pole.x > 0.8 && st_pole.y > 0.8, "stripe pole is white");
    cr_expect(st_band.x > 0.5 && st_band.y < 0.05, "11's band is red like the 3");
    /* The 3's disc on -y: a point well inside the glyph's paper is white, one well inside its ink
     * is black. Disc coordinates (u, v) map to the local direction (sin 27° u, -cos, sin 27° v)
     * (numbers_read_the_right_way_round_on_both_sides checks that mapping against the image);
     * "well inside" means the glyph mask is the same over a 0.1-wide neighbourhood. */
    const double sd = sin(27.0 * PI / 180.0);
    int found_paper = 0, found_ink = 0;
    for (double v = -0.6; v <= 0.6 && !(found_paper && found_ink); v += 0.02)
        for (double u = -0.6; u <= 0.6; u += 0.02) {
            if (u * u + v * v > 0.6) continue;
            double lo = 1.0, hi = 0.0;
            for (int k = 0; k < 9; k++) {
                double m = mask_at(&g, 3, u + 0.05 * (k % 3 - 1), v + 0.05 * (k / 3 - 1));
                lo = fmin(lo, m);
                hi = fmax(hi, m);
            }
            int paper = hi < 0.01, ink = lo > 0.99;
            if (!(paper && !found_paper) && !(ink && !found_ink)) continue;
            double x = sd * u, z = sd * v;
            vec3 d = rt_ball_albedo(&b[1], &g, v3(x, -sqrt(1.0 - x * x - z * z), z));
            if (paper) {
                cr_expect(d.x > 0.8 && d.y > 0.8 && d.z > 0.7, "paper of the 3's disc at (%g, %g) is white: %g %g %g", u,
                          v, d.x, d.y, d.z);
                found_paper = 1;
            } else {
                cr_expect(d.x < 0.1 && d.y < 0.1 && d.z < 0.1, "ink of the 3's disc at (%g, %g) is black: %g %g %g", u, v,
                          d.x, d.y, d.z);
                found_ink = 1;
            }
        }
    cr_expect(found_paper && found_ink, "the glyph has paper %d and ink %d away from its edges", found_paper, found_ink);
    scene_free(&s);
    rt_glyphs_free(&g);
}

/* ---- samplers ------------------------------------------------------------------------------- */

/* Stratified, 144 spp: one pixel sample in each of the 12 x 12 cells, one time in each of the 144
 * time strata, one light sample in each 12 x 12 light cell. */
Test(render_sampler, stratified_fills_every_stratum_once)
{
    rt_sample smp[144];
    int scratch[RT_SCRATCH_INTS(144)];
    for (uint64_t pix = 0; pix < 20; pix++) {
        rt_rng rng;
        rt_rng_seed(&rng, 1, pix);
        rt_pixel_samples(BS_SAMPLER_STRATIFIED, 144, &rng, smp, scratch);
        int cell[144] = {0}, tcell[144] = {0}, lcell[144] = {0};
        for (int k = 0; k < 144; k++) {
            cr_assert(smp[k].px >= 0 && smp[k].px < 1 && smp[k].t >= 0 && smp[k].t < 1);
            cell[(int)(smp[k].py * 12) * 12 + (int)(smp[k].px * 12)]++;
            tcell[(int)(smp[k].t * 144)]++;
            lcell[(int)(smp[k].lv * 12) * 12 + (int)(smp[k].lu * 12)]++;
        }
        for (int c = 0; c < 144; c++) cr_assert(cell[c] == 1 && tcell[c] == 1 && lcell[c] == 1, "pixel %d cell %d", (int)pix, c);
    }
}

/* Stratified, a count that is not a square (2, 3, 5, 8, 12): the rooks pattern, a Latin hypercube
 * in each pair — one sample in each of the n columns and each of the n rows of the pixel, in each
 * of the n time strata, in each of the n light strata of u and of v — and the sampler writes only
 * its RT_SCRATCH_INTS(n) ints of scratch (the 64 ints on either side are left as they were). */
Test(render_sampler, a_count_that_is_not_a_square_gets_the_rooks_pattern)
{
    static const int counts[5] = {2, 3, 5, 8, 12};
    enum { GUARD = 64 };
    for (int c = 0; c < 5; c++) {
        const int n = counts[c], ns = RT_SCRATCH_INTS(n);
        rt_sample smp[12];
        int buf[GUARD + RT_SCRATCH_INTS(12) + GUARD];
        for (int i = 0; i < GUARD + ns + GUARD; i++) buf[i] = -12345;
        rt_rng rng;
        rt_rng_seed(&rng, 3, (uint64_t)n);
        rt_pixel_samples(BS_SAMPLER_STRATIFIED, n, &rng, smp, buf + GUARD);
        int touched = 0;
        for (int i = 0; i < GUARD; i++) touched += (buf[i] != -12345) + (buf[GUARD + ns + i] != -12345);
        cr_expect_eq(touched, 0, "%d samples: %d ints outside the scratch were written", n, touched);
        int col[12] = {0}, row[12] = {0}, ts[12] = {0}, lu[12] = {0}, lv[12] = {0};
        for (int k = 0; k < n; k++) {
            const double v[5] = {smp[k].px, smp[k].py, smp[k].t, smp[k].lu, smp[k].lv};
            int *h[5] = {col, row, ts, lu, lv};
            for (int d = 0; d < 5; d++) {
                cr_assert(v[d] >= 0.0 && v[d] < 1.0, "%d samples: sample %d, value %d is %g", n, k, d, v[d]);
                h[d][(int)(v[d] * n)]++;
            }
        }
        for (int i = 0; i < n; i++)
            cr_expect(col[i] == 1 && row[i] == 1 && ts[i] == 1 && lu[i] == 1 && lv[i] == 1,
                      "%d samples, stratum %d: %d %d %d %d %d", n, i, col[i], row[i], ts[i], lu[i], lv[i]);
    }
}

/* The stratified sampler's definition (sampler.c), written out one SplitMix64 draw at a time in
 * its order: the positions (two 32-bit halves of a draw each, cell k = r side + q), a Fisher-Yates
 * shuffle of the time strata (an index from each half of a draw, the high half first, i from n - 1
 * down), the times (the high half of a draw each), a shuffle of the light cells, the light
 * points. The sampler makes its uniforms four draws at a time (SSE2, AVX2) and its light cells
 * without a division: every SIMD level must give these samples to the bit, for squares below,
 * at and above the four lanes and the 64-draw chunks (1, 4, 9, 144, 289 samples). */
static uint64_t ref_draw(uint64_t *st) { return splitmix64_next(st); }
static void ref_shuffle(int *a, int n, uint64_t *st)
{
    for (int i = 0; i < n; i++) a[i] = i;
    uint64_t bits = 0;
    for (int i = n - 1, h = 0; i > 0; i--, h ^= 1) {
        if (!h) bits = ref_draw(st);
        uint32_t u = h ? (uint32_t)bits : (uint32_t)(bits >> 32);
        int j = (int)(((uint64_t)u * (uint64_t)(i + 1)) >> 32);
        int x = a[i];
        a[i] = a[j];
        a[j] = x;
    }
}
Test(render_sampler, stratified_samples_are_the_scalar_definition_at_every_simd_level)
{
    static const int sides[5] = {1, 2, 3, 12, 17};
    static rt_sample smp[289];
    static int scratch[RT_SCRATCH_INTS(289)], perm[289];
    const double u = 1.0 / 4294967296.0;
    int levels = __builtin_cpu_supports("avx2") ? 3 : 2;
    for (int level = 0; level < levels; level++) {
        rt_simd_force(level);
        for (int si = 0; si < 5; si++)
            for (uint64_t pix = 0; pix < 5; pix++) {
                const int side = sides[si], n = side * side;
                rt_rng rng;
                rt_rng_seed(&rng, 7, pix);
                uint64_t st = rng.state;
                rt_pixel_samples(BS_SAMPLER_STRATIFIED, n, &rng, smp, scratch);
                int bad = 0;
                for (int k = 0; k < n; k++) {
                    uint64_t v = ref_draw(&st);
                    bad += smp[k].px != ((k % side) + (double)(uint32_t)(v >> 32) * u) * (1.0 / side);
                    bad += smp[k].py != ((k / side) + (double)(uint32_t)v * u) * (1.0 / side);
                }
                ref_shuffle(perm, n, &st);
                for (int k = 0; k < n; k++) bad += smp[k].t != (perm[k] + (double)(uint32_t)(ref_draw(&st) >> 32) * u) * (1.0 / n);
                ref_shuffle(perm, n, &st);
                for (int k = 0; k < n; k++) {
                    uint64_t v = ref_draw(&st);
                    bad += smp[k].lu != ((perm[k] % side) + (double)(uint32_t)(v >> 32) * u) * (1.0 / side);
                    bad += smp[k].lv != ((perm[k] / side) + (double)(uint32_t)v * u) * (1.0 / side);
                }
                cr_expect_eq(bad, 0, "level %d, %d samples, pixel %d: %d values differ", level, n, (int)pix, bad);
                cr_expect_eq(rng.state, st, "level %d, %d samples: the stream ends where the definition's does", level, n);
            }
    }
    rt_simd_force(-1);
}

/* Sobol, 64 spp: (x, y) is a (0, 6, 2)-net — every elementary box of area 1/64 holds one point —
 * and so is the light pair; t alone has one point in each of the 64 strata. Owen scrambling keeps
 * these properties (Owen 1995), so they hold for every pixel. */
Test(render_sampler, sobol_points_are_a_net)
{
    rt_sample smp[64];
    int scratch[RT_SCRATCH_INTS(64)];
    rt_sampler_init();
    for (uint64_t pix = 0; pix < 20; pix++) {
        rt_rng rng;
        rt_rng_seed(&rng, 3, pix);
        rt_pixel_samples(BS_SAMPLER_SOBOL, 64, &rng, smp, scratch);
        for (int a = 0; a <= 6; a++) {
            int nx = 1 << a, ny = 1 << (6 - a);
            int box[64] = {0}, lbox[64] = {0};
            for (int k = 0; k < 64; k++) {
                box[(int)(smp[k].py * ny) * nx + (int)(smp[k].px * nx)]++;
                lbox[(int)(smp[k].lv * ny) * nx + (int)(smp[k].lu * nx)]++;
            }
            for (int c = 0; c < 64; c++) cr_assert(box[c] == 1 && lbox[c] == 1, "pixel %d, %dx%d boxes", (int)pix, nx, ny);
        }
        int tbox[64] = {0};
        for (int k = 0; k < 64; k++) tbox[(int)(smp[k].t * 64)]++;
        for (int c = 0; c < 64; c++) cr_assert(tbox[c] == 1);
        /* and (x, t) is stratified jointly too: 8 x 8 boxes hold one point each */
        int xt[64] = {0};
        for (int k = 0; k < 64; k++) xt[(int)(smp[k].t * 8) * 8 + (int)(smp[k].px * 8)]++;
        for (int c = 0; c < 64; c++) cr_assert(xt[c] == 1, "pixel %d (x, t) box %d", (int)pix, c);
    }
}

/* ---- the pool table ------------------------------------------------------------------------- */

#include "table.h"

/* Looking straight down at the (+x, +y) corner pocket of the default table: the pixels over the
 * pocket's hole (inside its drop disc, table_pocket_at) are black, the bed is lit cloth, and
 * the cushion between the nose line and the rail shows above the bed, all where the shared table
 * geometry puts them. */
Test(render_table, pocket_cushion_and_bed_where_the_geometry_says)
{
    scene s;
    tu_scene(&s, 160, 160, 4);
    s.table.kind = SCENE_TABLE_POOL;
    table_geometry g;
    char err[256];
    cr_assert_eq(table_build(&s.table, &g, err, sizeof err), 0, "%s", err);
    const table_pocket *p = &g.pockets[5]; /* (+x, +y) */
    cr_assert(p->corner && p->centre.x > 0 && p->centre.y > 0);
    s.camera.eye = v3(p->centre.x - 0.1, p->centre.y - 0.1, 2.0);
    s.camera.look_at = v3(p->centre.x - 0.1, p->centre.y - 0.1, 0.0);
    s.camera.up = v3(0, 1, 0);
    s.camera.fov = 12.0 * PI / 180.0;
    s.nlights = 1;
    s.lights[0] = (scene_light){v3(p->centre.x - 0.3, p->centre.y - 0.3, 1.0), 0.4, 0.4, v3(10, 10, 10)};
    render_opts o = render_default_opts(&s);
    o.shutter = 0;
    render_image img = render_or_die(&s, o);
    camera_model m = camera_make(&s.camera);
    double x, y;
    /* 1. deep in the drop disc: the hole */
    vec3 hole = v3(p->centre.x + 0.3 * p->radius * 0.7071, p->centre.y + 0.3 * p->radius * 0.7071, 0.0);
    cr_assert(camera_project(&m, hole, &x, &y));
    const float *px = &img.rgb[3 * ((int)y * 160 + (int)x)];
    cr_expect(px[0] + px[1] + px[2] < 0.01f, "pocket hole is dark: %g %g %g", (double)px[0], (double)px[1], (double)px[2]);
    /* 2. the bed 0.15 m in from the corner along the diagonal: cloth, green */
    cr_assert(camera_project(&m, v3(p->centre.x - 0.15, p->centre.y - 0.15, 0.0), &x, &y));
    px = &img.rgb[3 * ((int)y * 160 + (int)x)];
    cr_expect(px[1] > 2.0f * px[0] && px[1] > 2.0f * px[2] && px[1] > 0.05f, "bed is green cloth: %g %g %g",
              (double)px[0], (double)px[1], (double)px[2]);
    /* 3. behind the long rail's nose, half a cushion width in, 0.2 m from the corner: cushion top,
     *    which is lit cloth of the cushion's colour, not a hole and not the floor */
    vec3 cush = v3(p->centre.x - 0.25, g.half_width + 0.5 * s.table.cushion_width, s.table.cushion_height);
    cr_assert(camera_project(&m, cush, &x, &y));
    px = &img.rgb[3 * ((int)y * 160 + (int)x)];
    cr_expect(px[1] > 1.5f * px[0] && px[1] > 0.03f, "cushion is cloth: %g %g %g", (double)px[0], (double)px[1],
              (double)px[2]);
    render_image_free(&img);
    scene_free(&s);
}

/* The apron under a side pocket is wood, not the pocket: the side pocket's published hole (3 in
 * behind a 0.1875 in setback) reaches past the default rail's outer edge, and the hole is cut
 * through the rail's top and inner walls only. A camera in front of the -y side looks
 * horizontally at the apron 0.1 m below the slate: the pixel straight below the side pocket's
 * centre has the colour of the apron 0.4 m along the rail, in the same light. */
Test(render_table, the_apron_under_a_side_pocket_is_not_cut)
{
    scene s;
    tu_scene(&s, 120, 80, 4);
    s.table.kind = SCENE_TABLE_POOL;
    table_geometry g;
    char err[256];
    cr_assert_eq(table_build(&s.table, &g, err, sizeof err), 0, "%s", err);
    const table_pocket *p = NULL;
    for (int i = 0; i < g.npockets; i++)
        if (!g.pockets[i].corner && g.pockets[i].centre.y < 0) p = &g.pockets[i];
    cr_assert_not_null(p, "the -y side pocket");
    const double face = -(g.half_width + s.table.cushion_width + s.table.rail_width); /* the apron's y */
    cr_assert_gt(p->radius - (p->centre.y - face), 0.0, "the hole reaches past the rail's outer edge (else this tests nothing)");
    s.camera.eye = v3(p->centre.x, face - 1.0, -0.1);
    s.camera.look_at = v3(p->centre.x, face, -0.1);
    s.camera.up = v3(0, 0, 1);
    s.camera.fov = 40.0 * PI / 180.0;
    s.nlights = 1;
    s.lights[0] = (scene_light){v3(p->centre.x, face - 1.0, 0.5), 0.4, 0.4, v3(10, 10, 10)};
    render_opts o = render_default_opts(&s);
    o.shutter = 0;
    render_image img = render_or_die(&s, o);
    camera_model m = camera_make(&s.camera);
    double x, y, x2, y2;
    cr_assert(camera_project(&m, v3(p->centre.x, face, -0.1), &x, &y));
    cr_assert(camera_project(&m, v3(p->centre.x + 0.4, face, -0.1), &x2, &y2));
    const float *a = &img.rgb[3 * ((int)y * 120 + (int)x)], *b = &img.rgb[3 * ((int)y2 * 120 + (int)x2)];
    cr_expect(b[0] + b[1] + b[2] > 0.05f, "the apron is lit: %g %g %g", (double)b[0], (double)b[1], (double)b[2]);
    for (int k = 0; k < 3; k++)
        cr_expect(fabsf(a[k] - b[k]) <= 0.25f * b[k] + 1e-3f, "channel %d under the pocket %g, along the rail %g", k,
                  (double)a[k], (double)b[k]);
    render_image_free(&img);
    scene_free(&s);
}

/* A cushion shadows the cloth in front of it when the light is behind it: a small light beyond the
 * long rail, low over the table, lights the bed only where the segment to it clears the
 * cushion's top edge at the nose line and the rail's inner top edge. By similar triangles, a bed
 * point (x0, y, 0) sees a light at (x0, Ly, H) over an edge at (e, z) when y <= (H e - z Ly)/(H - z);
 * beyond the innermost such y the bed gets the ambient term only. The camera looks straight down
 * at the predicted edge, half-way between the side and the corner pocket. Each pixel's lit
 * fraction is its value over the same pixel on a cloth table (no cushion: lit everywhere, and the
 * same samples), both less the ambient term; its 50 % crossing along the image column must lie
 * within a pixel of the edge, the shadowed bed must get the ambient term exactly and the lit bed
 * exactly what the cloth table gets. The cushion top is drawn at 1.15 x the nose height and the
 * rail 4 mm above that (docs/rendering.md). */
Test(render_table, a_cushion_shadows_the_cloth_where_similar_triangles_say)
{
    scene s;
    tu_scene(&s, 64, 256, 16);
    s.table.kind = SCENE_TABLE_POOL;
    s.environment = v3(0.05, 0.05, 0.05);
    table_geometry g;
    char err[256];
    cr_assert_eq(table_build(&s.table, &g, err, sizeof err), 0, "%s", err);
    double W2 = g.half_width, Y = W2 + s.table.cushion_width, Rw = s.table.rail_width;
    double top = 1.15 * s.table.cushion_height, rtop = top + 0.004;
    double Ly = Y + Rw + 0.2, H = 0.25;
    double edge_nose = (H * W2 - top * Ly) / (H - top), edge_rail = (H * Y - rtop * Ly) / (H - rtop);
    double ystar = fmin(edge_nose, edge_rail);
    cr_assert(ystar < W2 - 0.01, "the shadow reaches %g m in front of the nose", W2 - ystar);
    double x0 = 0.5 * (g.pockets[4].centre.x + g.pockets[5].centre.x); /* pockets 4, 5: side, corner (+y) */
    cr_assert(fabs(x0) > 0.5, "x0 = %g m lies between a side and a corner pocket", x0);
    s.nlights = 1;
    s.lights[0] = (scene_light){v3(x0, Ly, H), 0.001, 0.001, v3(1e6, 1e6, 1e6)};
    s.camera.eye = v3(x0, ystar, 1.0);
    s.camera.look_at = v3(x0, ystar, 0.0);
    s.camera.up = v3(0, 1, 0);
    s.camera.fov = 2.0 * atan(0.01 / 1.0); /* 2 cm of bed over 256 rows */
    render_opts o = render_default_opts(&s);
    o.shutter = 0;
    camera_model m = camera_make(&s.camera);
    double x, row_pred;
    cr_assert(camera_project(&m, v3(x0, ystar, 0.0), &x, &row_pred));
    render_image pool = render_or_die(&s, o);
    s.table.kind = SCENE_TABLE_CLOTH;
    render_image cloth = render_or_die(&s, o);
    const double ambient = s.table.cloth_color.y * s.environment.y;
    double lit[256];
    for (int j = 0; j < 256; j++) {
        double a = 0.0, b = 0.0;
        for (int i = 24; i < 40; i++) {
            double vp = pool.rgb[3 * (j * 64 + i) + 1], vc = cloth.rgb[3 * (j * 64 + i) + 1];
            cr_assert(vc > 5.0 * ambient, "a cloth table is lit everywhere: %g at row %d", vc, j);
            a += vp - ambient;
            b += vc - ambient;
        }
        lit[j] = a / b;
    }
    /* rows 0.. look at larger y (up = +y): shadowed at the top, lit at the bottom */
    cr_expect(fabs(lit[0]) < 1e-5, "shadowed bed gets the ambient term only (lit fraction %g)", lit[0]);
    cr_expect(fabs(lit[255] - 1.0) < 1e-5, "lit bed gets what an open cloth gets (lit fraction %g)", lit[255]);
    int cross = -1;
    for (int j = 1; j < 256; j++)
        if ((lit[j - 1] - 0.5) * (lit[j] - 0.5) <= 0.0 && lit[j - 1] != lit[j]) {
            cr_expect(cross < 0, "one edge only (rows %d and %d)", cross, j);
            cross = j;
        }
    cr_assert(cross > 0, "no shadow edge in view");
    double row = cross - 1 + 0.5 + (0.5 - lit[cross - 1]) / (lit[cross] - lit[cross - 1]); /* centres at j + 0.5 */
    cr_expect(fabs(row - row_pred) < 1.0, "shadow edge at row %.2f, similar triangles say %.2f", row, row_pred);
    render_image_free(&pool);
    render_image_free(&cloth);
    scene_free(&s);
}

/* Culling never changes the picture: the break, mid-way (balls moving fast, some falling into
 * pockets), with lights off to the side, rendered with the tile masks and with every object
 * tested by every ray, gives the same bits. */
Test(render_table, culling_changes_nothing)
{
    char *dir = tu_tempdir();
    char *sim = tu_program("breakshot-sim"), *brk = tu_top("scenes/break.yaml");
    char csv[600], cmd[2000];
    snprintf(csv, sizeof csv, "%s/break.csv", dir);
    snprintf(cmd, sizeof cmd, "'%s' '%s' -o '%s'", sim, brk, csv);
    cr_assert_eq(tu_run(cmd, NULL), 0);
    scene s;
    char err[1024];
    cr_assert_eq(scene_load(brk, &s, err, sizeof err), 0, "%s", err);
    traj t;
    cr_assert_eq(traj_read(csv, &t, err, sizeof err), 0, "%s", err);
    cr_assert_eq(traj_apply(&s, &t, csv, err, sizeof err), 0, "%s", err);
    s.lights[0].center = v3(-1.5, -1.0, 0.9); /* low and off the table: long shadows */
    double times[2] = {0.14, 0.9};
    for (int k = 0; k < 2; k++) {
        render_opts o = render_default_opts(&s);
        o.width = 160;
        o.height = 100;
        o.spp = 4;
        o.open = times[k];
        o.shutter = 0.02;
        o.coverage = 1;
        render_image a = render_or_die(&s, o);
        o.no_culling = 1;
        render_image b = render_or_die(&s, o);
        cr_expect(memcmp(a.rgb, b.rgb, sizeof(float) * 3 * 160 * 100) == 0, "t = %g: culled and unculled differ", times[k]);
        cr_expect(memcmp(a.cov, b.cov, sizeof(float) * 160 * 100 * (size_t)a.ncov) == 0, "t = %g: coverage", times[k]);
        render_image_free(&a);
        render_image_free(&b);
    }
    traj_free(&t);
    scene_free(&s);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    tu_run(cmd, NULL);
    free(dir);
    free(sim);
    free(brk);
}

/* The same under cameras whose image axes are not the table's: the tile masks come from the
 * projected corners of each swept box, and seen obliquely every corner counts (along the table,
 * straight down or from the side, two opposite corners give nearly the bounds of all eight, and
 * the tiles' margin hides the rest). Five views of the break at 0.14 s (the balls moving fast):
 * from a corner of the table high up, low across a diagonal, rolled 30 degrees about the view,
 * and two close-ups of the rack (rolled, and low from the foot end) where a ball spans tens of
 * pixels. */
Test(render_table, culling_changes_nothing_under_oblique_cameras)
{
    char *dir = tu_tempdir();
    char *sim = tu_program("breakshot-sim"), *brk = tu_top("scenes/break.yaml");
    char csv[600], cmd[2000];
    snprintf(csv, sizeof csv, "%s/break.csv", dir);
    snprintf(cmd, sizeof cmd, "'%s' '%s' -o '%s'", sim, brk, csv);
    cr_assert_eq(tu_run(cmd, NULL), 0);
    scene s;
    char err[1024];
    cr_assert_eq(scene_load(brk, &s, err, sizeof err), 0, "%s", err);
    traj t;
    cr_assert_eq(traj_read(csv, &t, err, sizeof err), 0, "%s", err);
    cr_assert_eq(traj_apply(&s, &t, csv, err, sizeof err), 0, "%s", err);
    const vec3 eyes[5] = {v3(-1.9, -1.3, 1.6), v3(1.7, -1.1, 0.35), v3(0.0, -1.8, 1.2), v3(0.3, -0.5, 0.3), v3(1.1, 0.4, 0.25)};
    const vec3 looks[5] = {v3(0.5, 0.2, 0.0), v3(0.2, 0.15, 0.0), v3(0.4, 0.0, 0.0), v3(0.75, 0.0, 0.0), v3(0.6, 0.0, 0.0)};
    const vec3 ups[5] = {v3(0, 0, 1), v3(0, 0, 1), v3(0.5, 0.0, 0.866), v3(0.3, 0, 0.95), v3(0, 0, 1)};
    for (int k = 0; k < 5; k++) {
        s.camera.eye = eyes[k];
        s.camera.look_at = looks[k];
        s.camera.up = ups[k];
        s.camera.fov = k < 3 ? 0.9 : 0.7;
        render_opts o = render_default_opts(&s);
        o.width = 160;
        o.height = 100;
        o.spp = 4;
        o.open = 0.14;
        o.shutter = 0.02;
        o.coverage = 1;
        render_image a = render_or_die(&s, o);
        o.no_culling = 1;
        render_image b = render_or_die(&s, o);
        cr_expect(memcmp(a.rgb, b.rgb, sizeof(float) * 3 * 160 * 100) == 0, "view %d: culled and unculled differ", k);
        cr_expect(memcmp(a.cov, b.cov, sizeof(float) * 160 * 100 * (size_t)a.ncov) == 0, "view %d: coverage", k);
        render_image_free(&a);
        render_image_free(&b);
    }
    traj_free(&t);
    scene_free(&s);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    tu_run(cmd, NULL);
    free(dir);
    free(sim);
    free(brk);
}

/* Joint, 144 spp: (x, y) in 12 x 12 cells, t in 144 strata, and also (x, t) and (y, t) in
 * 12 x 12 cells, one sample each — what plain stratification does not give. */
Test(render_sampler, joint_stratifies_position_and_time_together)
{
    rt_sample smp[144];
    int scratch[RT_SCRATCH_INTS(144)];
    int xt_hits_stratified = 0;
    for (uint64_t pix = 0; pix < 20; pix++) {
        for (int kind = 0; kind < 2; kind++) {
            rt_rng rng;
            rt_rng_seed(&rng, 5, pix);
            rt_pixel_samples(kind ? BS_SAMPLER_JOINT : BS_SAMPLER_STRATIFIED, 144, &rng, smp, scratch);
            int xy[144] = {0}, t[144] = {0}, xt[144] = {0}, yt[144] = {0}, l[144] = {0};
            for (int k = 0; k < 144; k++) {
                xy[(int)(smp[k].py * 12) * 12 + (int)(smp[k].px * 12)]++;
                t[(int)(smp[k].t * 144)]++;
                xt[(int)(smp[k].t * 12) * 12 + (int)(smp[k].px * 12)]++;
                yt[(int)(smp[k].t * 12) * 12 + (int)(smp[k].py * 12)]++;
                l[(int)(smp[k].lv * 12) * 12 + (int)(smp[k].lu * 12)]++;
            }
            int all_xt = 1;
            for (int c = 0; c < 144; c++) {
                cr_assert(xy[c] == 1 && t[c] == 1 && l[c] == 1, "kind %d pixel %d cell %d", kind, (int)pix, c);
                if (kind) cr_assert(xt[c] == 1 && yt[c] == 1, "joint: pixel %d, (x,t) or (y,t) cell %d", (int)pix, c);
                all_xt &= xt[c] == 1;
            }
            if (!kind) xt_hits_stratified += all_xt;
        }
    }
    /* the plain stratified sampler, with time shuffled freely, almost never stratifies (x, t) */
    cr_expect(xt_hits_stratified < 2, "stratified stratified (x, t) in %d of 20 pixels", xt_hits_stratified);
}

/* The balls' clear coat reflects by Fresnel's equations for unpolarised light. Closed forms:
 * at normal incidence R = ((n - 1) / (n + 1))^2 (0.04 for n = 1.5); at Brewster's angle
 * (tan i = n) the p-polarised part vanishes and R = ((n^2 - 1) / (n^2 + 1))^2 / 2; at grazing
 * incidence R -> 1; without a change of index (n = 1) nothing is reflected. */
Test(render_coat, fresnel_reflectance_closed_forms)
{
    const double n = 1.5;
    cr_expect_float_eq(rt_fresnel_dielectric(1.0, n), 0.04, 1e-15);
    const double cb = 1.0 / sqrt(1.0 + n * n); /* cos of Brewster's angle */
    const double rs = (n * n - 1.0) / (n * n + 1.0);
    cr_expect_float_eq(rt_fresnel_dielectric(cb, n), 0.5 * rs * rs, 1e-14);
    cr_expect_float_eq(rt_fresnel_dielectric(1e-9, n), 1.0, 1e-8);
    for (double c = 0.05; c <= 1.0; c += 0.05) {
        cr_expect_float_eq(rt_fresnel_dielectric(c, 1.0), 0.0, 1e-15, "cos %g", c);
        /* and it grows monotonically towards grazing incidence from Brewster's angle */
        if (c < cb) cr_expect_gt(rt_fresnel_dielectric(c * 0.5, n), rt_fresnel_dielectric(c, n), "cos %g", c);
    }
    /* the coat's own index, 1.55: 4.65 % at normal incidence */
    cr_expect_float_eq(rt_fresnel_dielectric(1.0, 1.55), (0.55 / 2.55) * (0.55 / 2.55), 1e-15);
}

/* The number's ink between texels is the bilinear mix of the four texels around it (texel
 * centres at (i + 0.5) / size across the disc, v up): a mask of 4 x 4 texels whose two top rows
 * are paper (0) and two bottom rows ink (1), read through rt_ball_albedo at the disc's centre
 * column (u = 0, halfway between columns 1 and 2) at v = 0.5 (texel row 0.5: halfway between
 * rows 0 and 1, both paper) and v = 0 (row 1.5: halfway between paper and ink), against the
 * white and black of the disc mixed by hand. */
Test(render_texture, the_number_is_the_bilinear_mix_of_its_mask)
{
    float mask[16];
    for (int i = 0; i < 16; i++) mask[i] = i >= 8 ? 1.0f : 0.0f; /* rows 2 and 3 ink */
    rt_glyphs g = {.size = 4};
    g.mask[3] = mask;
    scene s;
    tu_scene(&s, 8, 8, 1);
    tu_ball_static(&s, 3, v3(0, 0, R));
    rt_ball b;
    rt_balls_prepare(&s, 0, 0, &b);
    const double sd = sin(27.0 * PI / 180.0);
    const vec3 white = shading_ball_colour(0), black = v3(0.004, 0.004, 0.004);
    const double vs[2] = {0.5, 0.0}, ink[2] = {0.0, 0.5};
    for (int k = 0; k < 2; k++) {
        const double z = sd * vs[k];
        vec3 a = rt_ball_albedo(&b, &g, v3(0.0, -sqrt(1.0 - z * z), z));
        vec3 want = v3_lerp(white, black, ink[k]);
        cr_expect(fabs(a.x - want.x) < 1e-12 && fabs(a.y - want.y) < 1e-12 && fabs(a.z - want.z) < 1e-12,
                  "v = %g: albedo %.6f %.6f %.6f, the mix of ink %g is %.6f %.6f %.6f", vs[k], a.x, a.y, a.z, ink[k],
                  want.x, want.y, want.z);
    }
    scene_free(&s);
}
