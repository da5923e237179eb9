/* test_render_motion.c — the renderer poses a ball at each ray's time, orientation included, and
 * every frame of a sequence at its own time.
 *
 * Truth is computed here, not by the renderer: where a ball's number disc is comes from a ray
 * cast of this file's own (camera_dir of the shared pinhole, a ray-sphere test, the rotation
 * written out as a matrix), and where a ball is comes from the shared projection of its keyed
 * position (streak_silhouette: the centre of the exact silhouette ellipse).
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "camera.h"
#include "render.h"
#include "streak.h"
#include "testutil.h"

#define R SCENE_BALL_RADIUS
#define W 64
#define H 64
#define COS_DISC 0.89100652418836786 /* a number disc's angular radius is 27 degrees */

/* The 1 ball (yellow; white discs on its local -y and +y) under a camera 0.2 m above its top,
 * looking straight down: the ball is about 60 px across. */
static void disc_scene(scene *s, int number)
{
    tu_scene(s, W, H, 16);
    s->camera.eye = v3(0, 0, R + 0.2);
    s->camera.look_at = v3(0, 0, R);
    s->camera.up = v3(0, 1, 0);
    s->camera.fov = 20.0 * PI / 180.0;
    tu_ball_static(s, number, v3(0, 0, R));
}

/* Turning about x: keys at 0, 0.5 and 1 s at -90, 0 and +90 degrees; slerp between keys of
 * one axis turns at a constant rate, so the angle at t is -90 + 180 t degrees. */
static double turn_angle(double t) { return (-90.0 + 180.0 * t) * PI / 180.0; }

static void make_turning(scene *s)
{
    scene_ball *b = &s->balls[s->nballs - 1];
    free(b->keys);
    b->nkeys = 3;
    b->keys = calloc(3, sizeof *b->keys);
    for (int k = 0; k < 3; k++) {
        b->keys[k].t = 0.5 * k;
        b->keys[k].p = v3(0, 0, R);
        b->keys[k].q = q_axis_angle(v3(1, 0, 0), turn_angle(0.5 * k));
    }
}

/* Fraction of pixel (i, j) (4x4 subsamples) that sees the ball's -y disc when the ball is turned
 * by angle a about x: the hit normal n, taken back into the ball's frame by the rotation by -a
 * about x, lies within 27 degrees of -y. */
static double disc_fraction(const scene *s, int i, int j, double a)
{
    camera_model cam = camera_make(&s->camera);
    int in = 0;
    for (int sy = 0; sy < 4; sy++)
        for (int sx = 0; sx < 4; sx++) {
            vec3 d = v3_norm(camera_dir(&cam, i + (sx + 0.5) / 4.0, j + (sy + 0.5) / 4.0));
            vec3 oc = v3_sub(cam.eye, v3(0, 0, R));
            double b = v3_dot(oc, d), c = v3_dot(oc, oc) - R * R, disc = b * b - c;
            if (disc < 0) continue;
            double t = -b - sqrt(disc);
            vec3 n = v3_scale(v3_add(oc, v3_scale(d, t)), 1.0 / R);
            double ly = n.y * cos(-a) - n.z * sin(-a); /* y of R_x(-a) n */
            if (ly < -COS_DISC) in++;
        }
    return in / 16.0;
}

/* |image - reference| summed over the channels, where the reference is the same ball with its
 * discs turned to the sides (out of view from above): only the visible disc differs. */
static void disc_signal(const render_image *img, const render_image *ref, double *sig)
{
    for (int p = 0; p < W * H; p++) {
        double d = 0;
        for (int c = 0; c < 3; c++) d += fabs((double)img->rgb[3 * p + c] - (double)ref->rgb[3 * p + c]);
        sig[p] = d;
    }
}

static void moments(const double *w, double *m0, double *mx, double *my, double *vy)
{
    double s = 0, sx = 0, sy = 0, syy = 0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            double a = w[j * W + i];
            s += a;
            sx += a * (i + 0.5);
            sy += a * (j + 0.5);
            syy += a * (j + 0.5) * (j + 0.5);
        }
    *m0 = s;
    *mx = sx / s;
    *my = sy / s;
    *vy = syy / s - *my * *my;
}

static render_image render_at(const scene *s, double open, double shutter, int spp)
{
    render_opts o = render_default_opts(s);
    o.open = open;
    o.shutter = shutter;
    o.spp = spp;
    o.threads = 2;
    render_image img;
    char err[256];
    cr_assert_eq(render_scene(s, &o, &img, err, sizeof err), 0, "%s", err);
    return img;
}

/* Reference: the 1 ball with its discs on the sides (the ball's y along world x). */
static render_image side_reference(int spp)
{
    scene s;
    disc_scene(&s, 1);
    s.balls[0].keys[0].q = q_axis_angle(v3(0, 0, 1), PI / 2);
    render_image ref = render_at(&s, 0.0, 0.0, spp);
    scene_free(&s);
    return ref;
}

/* A turning ball at shutter 0, at three times: the visible disc (the pixels that differ from the
 * side-on reference) sits where this file's ray cast of the keyed orientation puts it — centred
 * under the camera at 0 s, then moving towards the limb as it turns (to 54 degrees from the view
 * direction: nearer the limb the shading darkens the disc's edge below the threshold). */
Test(render_motion, turning_ball_disc_follows_the_orientation)
{
    scene s;
    disc_scene(&s, 1);
    make_turning(&s);
    render_image ref = side_reference(16);
    static double sig[W * H], want[W * H];
    const double times[3] = {0.0, 0.1, 0.2};
    double first_y = 0;
    for (int k = 0; k < 3; k++) {
        render_image img = render_at(&s, times[k], 0.0, 16);
        disc_signal(&img, &ref, sig);
        double smax = 0;
        for (int p = 0; p < W * H; p++) smax = fmax(smax, sig[p]);
        cr_assert_gt(smax, 0.05, "t = %g: no disc in view", times[k]);
        /* the disc's pixels: more than a quarter of the largest difference */
        for (int p = 0; p < W * H; p++) sig[p] = sig[p] > 0.25 * smax ? 1.0 : 0.0;
        for (int j = 0; j < H; j++)
            for (int i = 0; i < W; i++) want[j * W + i] = disc_fraction(&s, i, j, turn_angle(times[k]));
        double m0, mx, my, vy, w0, wx, wy, wvy;
        moments(sig, &m0, &mx, &my, &vy);
        moments(want, &w0, &wx, &wy, &wvy);
        cr_expect_float_eq(m0, w0, 0.15 * w0, "t = %g: disc area %g px^2, expected %g", times[k], m0, w0);
        cr_expect_float_eq(mx, wx, 0.5, "t = %g: disc centre x %g, expected %g", times[k], mx, wx);
        cr_expect_float_eq(my, wy, 0.5, "t = %g: disc centre y %g, expected %g", times[k], my, wy);
        if (k == 0) first_y = wy;
        render_image_free(&img);
    }
    /* the three expected positions are far apart: 0.1 s of turning moves the disc by pixels */
    double m0, mx, my, vy;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) want[j * W + i] = disc_fraction(&s, i, j, turn_angle(0.15));
    moments(want, &m0, &mx, &my, &vy);
    cr_assert_gt(fabs(my - first_y), 5.0, "the test's own cases do not separate");
    render_image_free(&ref);
    scene_free(&s);
}

/* A blur of rotation: the ball turns 54 degrees during a 0.3 s exposure, so its disc is smeared
 * along its arc. An exposure is the time average of instants: the blurred image equals, to
 * sampling noise, the mean of 30 renders at shutter 0 at the midpoints of 30 equal parts of the
 * exposure (whose disc positions the test above checks against the ray cast). Compared: the
 * disc signal's centre and spread along the arc, and the image itself. A pose taken once per
 * pixel or at the shutter's opening instead of at each ray's time gives a disc as narrow as a
 * frozen one. */
Test(render_motion, rotation_blurs_the_disc_along_its_arc)
{
    scene s;
    disc_scene(&s, 1);
    make_turning(&s);
    render_image ref = side_reference(64);
    render_image img = render_at(&s, 0.0, 0.3, 64);
    static double sig[W * H], avg_sig[W * H], frozen[W * H];
    static double avg[3 * W * H];
    memset(avg, 0, sizeof avg);
    const int n = 30;
    for (int q = 0; q < n; q++) {
        render_image a = render_at(&s, 0.3 * (q + 0.5) / n, 0.0, 16);
        for (int p = 0; p < 3 * W * H; p++) avg[p] += (double)a.rgb[p] / n;
        if (q == 0)
            for (int p = 0; p < W * H; p++) frozen[p] = (double)a.rgb[3 * p + 2] - (double)ref.rgb[3 * p + 2];
        render_image_free(&a);
    }
    /* the signal along the arc: blue against the reference (the white disc is blue where the
     * yellow ball is not; the black ink is neither): signed, so sampling noise averages out */
    double num = 0, den = 0;
    for (int p = 0; p < W * H; p++) {
        sig[p] = (double)img.rgb[3 * p + 2] - (double)ref.rgb[3 * p + 2];
        avg_sig[p] = avg[3 * p + 2] - (double)ref.rgb[3 * p + 2];
        for (int c = 0; c < 3; c++) {
            double dv = avg[3 * p + c] - (double)img.rgb[3 * p + c], dr = avg[3 * p + c] - (double)ref.rgb[3 * p + c];
            num += dv * dv;
            den += dr * dr;
        }
    }
    double m0, mx, my, vy, a0, ax, ay, avy, f0, fx, fy, fvy;
    moments(sig, &m0, &mx, &my, &vy);
    moments(avg_sig, &a0, &ax, &ay, &avy);
    moments(frozen, &f0, &fx, &fy, &fvy);
    cr_assert_gt(m0, 1.0, "no disc signal");
    cr_expect_float_eq(mx, ax, 0.3, "centre x %g, mean of instants %g", mx, ax);
    cr_expect_float_eq(my, ay, 0.3, "centre y %g, mean of instants %g", my, ay);
    cr_expect_float_eq(sqrt(vy), sqrt(avy), 0.05 * sqrt(avy), "spread along the arc %g px, mean of instants %g",
                       sqrt(vy), sqrt(avy));
    cr_expect_lt(sqrt(num / den), 0.1, "blurred image against the mean of instants: relative RMS %g", sqrt(num / den));
    /* the blur is wider than a frozen disc by more than the tolerances above */
    cr_assert_gt(sqrt(avy), 1.1 * sqrt(fvy), "blur %g px, frozen %g px: the test cannot tell", sqrt(avy), sqrt(fvy));
    cr_assert_gt(fabs(ay - fy), 2.0, "the blurred disc's centre %g is not off the frozen one's %g", ay, fy);
    render_image_free(&img);
    render_image_free(&ref);
    scene_free(&s);
}

/* ---- frames: frame i is exposed from open + i / fps ---- */

static char *g_dir;

/* Coverage centroid of channel 0 of an EXR written by breakshot-render --aov coverage. */
static void exr_centroid(const char *path, double *cx, double *cy)
{
    image_io_image img;
    char err[512];
    cr_assert_eq(image_io_read(path, &img, err, sizeof err), 0, "%s", err);
    cr_assert_geq(img.nextra, 1, "%s has no coverage channel", path);
    const float *a = img.extra[0].data;
    double s = 0, sx = 0, sy = 0;
    for (int j = 0; j < img.height; j++)
        for (int i = 0; i < img.width; i++) {
            double v = a[j * img.width + i];
            s += v;
            sx += v * (i + 0.5);
            sy += v * (j + 0.5);
        }
    cr_assert_gt(s, 1.0, "%s: no ball", path);
    *cx = sx / s;
    *cy = sy / s;
    image_io_free(&img);
}

/* Five frames at 10 fps from --open 0.05, shutter 0: the ball (keyed from x = -0.2 m at 0 s to
 * +0.2 m at 1 s, seen from above) is in frame i where its keys put it at 0.05 + i / 10 s —
 * the centre of its exact silhouette, to 0.05 px. Then the same with a 0.04 s shutter: the
 * time-averaged silhouette centre. */
Test(render_motion, frame_i_is_at_open_plus_i_over_fps)
{
    g_dir = tu_tempdir();
    char *prog = tu_program("breakshot-render");
    const char *text = "camera: {eye: [0, 0, 1.0], look_at: [0, 0, 0.028575], up: [0, 1, 0], fov: 30,\n"
                       "         width: 96, height: 64, spp: 16}\n"
                       "table: {kind: cloth}\n"
                       "balls:\n"
                       "  - number: 3\n"
                       "    keyframes:\n"
                       "      - {t: 0, at: [-0.2, 0]}\n"
                       "      - {t: 1, at: [0.2, 0]}\n";
    char *scene_path = tu_write_file(g_dir, "frames.yaml", text);
    scene s;
    char err[512];
    cr_assert_eq(scene_load(scene_path, &s, err, sizeof err), 0, "%s", err);
    camera_model cam = camera_make(&s.camera);
    const double shutters[2] = {0.0, 0.04};
    for (int k = 0; k < 2; k++) {
        char cmd[2048], *log = NULL;
        snprintf(cmd, sizeof cmd, "'%s' '%s' -o '%s/f%d-%%03d.exr' --aov coverage --frames 5 --fps 10 --open 0.05 --shutter %g -q",
                 prog, scene_path, g_dir, k, shutters[k]);
        cr_assert_eq(tu_run(cmd, &log), 0, "%s\n%s", cmd, log);
        free(log);
        for (int i = 0; i < 5; i++) {
            char path[700];
            snprintf(path, sizeof path, "%s/f%d-%03d.exr", g_dir, k, i);
            double cx, cy;
            exr_centroid(path, &cx, &cy);
            /* the expected centre: the silhouette ellipse centre averaged over the exposure */
            const double t0 = 0.05 + i / 10.0;
            double ex = 0, ey = 0;
            const int n = shutters[k] > 0 ? 64 : 1;
            for (int q = 0; q < n; q++) {
                double t = t0 + shutters[k] * (q + 0.5) / n;
                double p[3] = {-0.2 + 0.4 * t, 0.0, R}, m[2], qq[3], area;
                cr_assert_eq(streak_silhouette(&cam, p, R, m, qq, &area), 0);
                ex += m[0] / n;
                ey += m[1] / n;
            }
            cr_expect_float_eq(cx, ex, 0.05, "shutter %g, frame %d (t = %g s): centre x %g px, expected %g", shutters[k],
                               i, t0, cx, ex);
            cr_expect_float_eq(cy, ey, 0.05, "shutter %g, frame %d: centre y %g px, expected %g", shutters[k], i, cy, ey);
        }
    }
    scene_free(&s);
    free(scene_path);
    free(prog);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_dir);
    tu_run(cmd, NULL);
    free(g_dir);
}
