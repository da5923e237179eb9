/* test_truth.c — breakshot-study's truth.json against a camera built here, independently of the
 * library: each preset's eye, look_at, up and field of view from the definition in docs/camera.md
 * ("Presets": the table of eyes and framed points, the broadcast centring, the fit of the field
 * of view), the pinhole model (f = (H/2) / tan(fov/2), principal point at the image centre, y
 * down), the rolling shutter's row times (row r of H opens r/H x readout late) and the balls'
 * centres interpolated linearly from the job's own traj.csv. Every pixel position of truth.json
 * (each ball's centre at the shutter's open, middle and close, and the streak's ends) must agree
 * to 0.01 px, for every preset, a global and a rolling shutter in both directions, a box and a
 * trapezoid curve. Its K, R and t must map the positions to the same pixels, and its streak ends
 * must be those of breakshot-streak's prediction for the same job. The dataset output's frame.json
 * (the library's dataset writer, docs/dataset.md) is held to the same camera, to 0.01 px.
 */
#include <criterion/criterion.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "breakshot/breakshot.h"
#include "testutil.h"

static char *bin;

static void setup(void) { bin = tu_program("breakshot-study"); }
static void teardown(void) { free(bin); }

TestSuite(study_truth, .init = setup, .fini = teardown, .timeout = 300);

/* ---- the camera of docs/camera.md, built here ------------------------------------------------ */

typedef struct {
    double eye[3], fwd[3], right[3], down[3], f, cx, cy;
    int w, h;
} tcam;

static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void crossp(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}
static void unit(double a[3])
{
    double l = sqrt(dot(a, a));
    for (int i = 0; i < 3; i++) a[i] /= l;
}

static void axes(const double eye[3], const double at[3], const double up[3], double fwd[3], double right[3], double down[3])
{
    for (int i = 0; i < 3; i++) fwd[i] = at[i] - eye[i];
    unit(fwd);
    crossp(fwd, up, right);
    unit(right);
    crossp(fwd, right, down);
}

/* The defaults of docs/scene-format.md: a 9 ft pool table, the nine-ball rack on the foot spot. */
#define L 2.54
#define WID 1.27
#define RIM (0.05 + 0.10)
#define TOP (1.2 * 0.635 * 2 * BALL_R) /* cushion_height: 63.5 % of a ball diameter */
#define BALL_R 0.028575

static tcam preset_camera(const char *preset, int w, int h)
{
    const double X = L / 2 + RIM, Y = WID / 2 + RIM, sx = L / 4, sy = 0.0;
    double eye[3], at[3], up[3] = {0, 0, 1}, pts[4][3], margin = 0.02;
    int n = 4;
    if (!strcmp(preset, "broadcast") || !strcmp(preset, "overhead")) {
        for (int k = 0; k < 4; k++) {
            pts[k][0] = k & 1 ? X : -X;
            pts[k][1] = k & 2 ? Y : -Y;
            pts[k][2] = TOP;
        }
        margin = 0.04;
        if (!strcmp(preset, "broadcast")) {
            double e[3] = {0, -(Y + 1.55), 2.15}, a[3] = {0, -0.04 * Y, 0};
            memcpy(eye, e, sizeof e);
            memcpy(at, a, sizeof a);
        } else {
            double e[3] = {0, 0, 3.2}, a[3] = {0, 0, 0};
            memcpy(eye, e, sizeof e);
            memcpy(at, a, sizeof a);
            up[1] = 1, up[2] = 0;
        }
    } else if (!strcmp(preset, "player")) {
        double e[3] = {-(X + 0.25), 0, 0.7}, a[3] = {0.3 * L / 2, 0, 0};
        double p[4][3] = {{X, Y, TOP}, {X, -Y, TOP}, {-L / 4, 0.3 * WID, 0}, {-L / 4, -0.3 * WID, 0}};
        memcpy(eye, e, sizeof e);
        memcpy(at, a, sizeof a);
        memcpy(pts, p, sizeof p);
    } else {
        cr_assert(!strcmp(preset, "rack"), "preset %s", preset);
        double e[3] = {sx + 0.06, sy - 0.95, 0.62}, a[3] = {sx + 0.06, sy, 0};
        double p[4][3] = {{sx - 0.35, sy, BALL_R}, {sx + 0.30, sy + 0.16, BALL_R}, {sx + 0.30, sy - 0.16, BALL_R},
                          {sx - 0.35, sy - 0.10, 0}};
        memcpy(eye, e, sizeof e);
        memcpy(at, a, sizeof a);
        memcpy(pts, p, sizeof p);
    }
    tcam c;
    if (!strcmp(preset, "broadcast")) /* centred: six turns towards the middle of the extent */
        for (int it = 0; it < 6; it++) {
            axes(eye, at, up, c.fwd, c.right, c.down);
            double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
            for (int k = 0; k < n; k++) {
                double r[3] = {pts[k][0] - eye[0], pts[k][1] - eye[1], pts[k][2] - eye[2]};
                double z = dot(r, c.fwd), x = dot(r, c.right) / z, y = dot(r, c.down) / z;
                a0 = fmin(a0, x), a1 = fmax(a1, x), b0 = fmin(b0, y), b1 = fmax(b1, y);
            }
            double d[3], dist = 0;
            for (int i = 0; i < 3; i++) dist += (at[i] - eye[i]) * (at[i] - eye[i]);
            dist = sqrt(dist);
            for (int i = 0; i < 3; i++) d[i] = c.fwd[i] + c.right[i] * (a0 + a1) / 2 + c.down[i] * (b0 + b1) / 2;
            unit(d);
            for (int i = 0; i < 3; i++) at[i] = eye[i] + dist * d[i];
        }
    axes(eye, at, up, c.fwd, c.right, c.down);
    double need = 1e-3, aspect = (double)w / h;
    for (int k = 0; k < n; k++) {
        double r[3] = {pts[k][0] - eye[0], pts[k][1] - eye[1], pts[k][2] - eye[2]};
        double z = dot(r, c.fwd);
        if (!(z > 1e-6)) continue;
        need = fmax(need, fabs(dot(r, c.down)) / z);
        need = fmax(need, fabs(dot(r, c.right)) / (z * aspect));
    }
    double fov = fmin(2 * atan(need * (1 + margin)), 2.6);
    memcpy(c.eye, eye, sizeof eye);
    c.w = w, c.h = h;
    c.f = 0.5 * h / tan(0.5 * fov);
    c.cx = 0.5 * w, c.cy = 0.5 * h;
    return c;
}

static void project(const tcam *c, const double p[3], double px[2])
{
    double r[3] = {p[0] - c->eye[0], p[1] - c->eye[1], p[2] - c->eye[2]};
    double z = dot(r, c->fwd);
    cr_assert(z > 0, "a ball behind the camera");
    px[0] = c->cx + c->f * dot(r, c->right) / z;
    px[1] = c->cy + c->f * dot(r, c->down) / z;
}

/* ---- the job's trajectory, interpolated here -------------------------------------------------- */

typedef struct {
    int n;
    int ball[4096];
    double t[4096], p[4096][3];
} keys;

static void read_traj(const char *path, keys *k)
{
    FILE *f = fopen(path, "r");
    cr_assert_not_null(f, "%s", path);
    char line[512];
    k->n = 0;
    cr_assert_not_null(fgets(line, sizeof line, f)); /* the header */
    while (fgets(line, sizeof line, f) && k->n < 4096) {
        int i = k->n;
        if (sscanf(line, "%d,%lf,%lf,%lf,%lf", &k->ball[i], &k->t[i], &k->p[i][0], &k->p[i][1], &k->p[i][2]) == 5) k->n++;
    }
    fclose(f);
}

/* The centre of a ball at t: linear between its keys, held before the first and after the last. */
static void centre(const keys *k, int ball, double t, double out[3])
{
    int first = -1, last = -1;
    for (int i = 0; i < k->n; i++)
        if (k->ball[i] == ball) {
            if (first < 0) first = i;
            last = i;
        }
    cr_assert(first >= 0, "ball %d not in traj.csv", ball);
    int i = first;
    if (t <= k->t[first]) i = last = first;
    else if (t >= k->t[last]) i = first = last;
    else
        while (k->t[i + 1] <= t) i++;
    if (i == last) {
        memcpy(out, k->p[i], sizeof k->p[i]);
        return;
    }
    double s = (t - k->t[i]) / (k->t[i + 1] - k->t[i]);
    for (int c = 0; c < 3; c++) out[c] = k->p[i][c] + s * (k->p[i + 1][c] - k->p[i][c]);
}

/* The pixel of the ball's centre at instant tau of the exposure: the world time w at which the
 * row through the centre was exposing, w = open + tau + delay(y(w)), solved by iteration. */
static void pixel_at(const tcam *c, const keys *k, int ball, double open, double tau, double readout, int bottom_up,
                     double px[2], double *w_out)
{
    double w = open + tau, p[3];
    for (int it = 0; it < 60; it++) {
        centre(k, ball, w, p);
        project(c, p, px);
        double row = bottom_up ? (c->h - 0.5) - px[1] : px[1] - 0.5; /* rows after the first read */
        w = open + tau + readout * row / c->h;
    }
    centre(k, ball, w, p);
    project(c, p, px);
    *w_out = w;
}

/* ---- truth.json, read here ---------------------------------------------------------------------- */

static int get2(const char *from, const char *key, double v[2])
{
    const char *q = strstr(from, key);
    if (!q) return 0;
    q += strlen(key);
    return sscanf(q, "\": [%lf, %lf]", &v[0], &v[1]) == 2;
}

static const char *ball_entry(const char *truth, int number)
{
    char key[32];
    snprintf(key, sizeof key, "{\"number\": %d,", number);
    return strstr(truth, key);
}

/* Run a study of the base over the presets and rolling shutters, and check every job. */
static void check_study(const char *dir, const char *base, const char *study, int njobs, int *checked)
{
    free(tu_write_file(dir, "base.yaml", base));
    free(tu_write_file(dir, "s.yaml", study));
    char cmd[2048], *out = NULL;
    snprintf(cmd, sizeof cmd, "cd '%s' && rm -rf out && '%s' s.yaml -o out -q", dir, bin);
    cr_assert_eq(tu_run(cmd, &out), 0, "%s", out);
    free(out);
    char p[1200];
    const int before = *checked;
    snprintf(p, sizeof p, "%s/out/manifest.csv", dir);
    char *man = tu_read_file(p);
    cr_assert_not_null(man);
    const char *line = strstr(man, "\r\n");
    int jobs = 0, nframe = 0;
    static keys k;
    for (; line && line[2]; line = strstr(line + 2, "\r\n")) {
        int job;
        char preset[32], dirn[32];
        double readout;
        cr_assert_eq(sscanf(line + 2, "%d,%31[a-z],%lf,%31[a-z_],ok,", &job, preset, &readout, dirn), 4, "%.120s", line + 2);
        int bottom_up = !strcmp(dirn, "bottom_to_top");
        snprintf(p, sizeof p, "%s/out/jobs/%06d/traj.csv", dir, job);
        read_traj(p, &k);
        snprintf(p, sizeof p, "%s/out/jobs/%06d/truth.json", dir, job);
        char *truth = tu_read_file(p);
        snprintf(p, sizeof p, "%s/out/jobs/%06d/streaks.json", dir, job);
        char *streaks = tu_read_file(p);
        cr_assert(truth && streaks, "job %d", job);
        /* with the dataset output, its frame.json (the library's dataset writer) too */
        snprintf(p, sizeof p, "%s/out/jobs/%06d/frame.json", dir, job);
        char *frame = strstr(study, "dataset") ? tu_read_file(p) : NULL;
        cr_assert(frame || !strstr(study, "dataset"), "job %d: no frame.json", job);
        int w = 0, h = 0;
        double open = 0, S = 0;
        cr_assert_eq(sscanf(strstr(truth, "\"width\""), "\"width\": %d,\n  \"height\": %d", &w, &h), 2);
        cr_assert_eq(sscanf(strstr(truth, "\"shutter_open_s\""), "\"shutter_open_s\": %lf,\n  \"shutter_s\": %lf", &open, &S), 2);
        cr_assert(w == 160 && h == 90 && open == 0.05 && S == 0.02, "job %d: %dx%d, %g + %g s", job, w, h, open, S);
        tcam c = preset_camera(preset, w, h);
        /* K, R and t as written */
        double K[9], R[9], t[3];
        const char *q = strstr(truth, "\"K\": ");
        cr_assert(q && sscanf(q, "\"K\": [[%lf, %lf, %lf], [%lf, %lf, %lf], [%lf, %lf, %lf]]", &K[0], &K[1], &K[2], &K[3], &K[4],
                              &K[5], &K[6], &K[7], &K[8]) == 9);
        q = strstr(truth, "\"R\": ");
        cr_assert(q && sscanf(q, "\"R\": [[%lf, %lf, %lf], [%lf, %lf, %lf], [%lf, %lf, %lf]]", &R[0], &R[1], &R[2], &R[3], &R[4],
                              &R[5], &R[6], &R[7], &R[8]) == 9);
        q = strstr(truth, "\"t\": [");
        cr_assert(q && sscanf(q, "\"t\": [%lf, %lf, %lf]", &t[0], &t[1], &t[2]) == 3);
        cr_expect(fabs(K[0] - c.f) < 1e-9 * c.f && K[4] == K[0] && K[2] == 80 && K[5] == 45 && K[8] == 1, "job %d: K f %.12g cx %g cy %g, want f %.12g", job, K[0], K[2], K[5], c.f);
        for (int number = 0; number < 16; number++) { /* the cue ball and the rack's nine */
            const char *e = ball_entry(truth, number);
            if (!e) continue;
            static const char *const inst[3] = {"\"open\"", "\"middle\"", "\"close\""};
            double got[3][2];
            for (int m = 0; m < 3; m++) {
                const char *qi = strstr(e, inst[m]);
                cr_assert_not_null(qi);
                cr_assert(get2(qi, "pixel_px", got[m]), "job %d ball %d %s", job, number, inst[m]);
                double want[2], wt, pos[3], C[3];
                pixel_at(&c, &k, number, open, 0.5 * m * S, readout, bottom_up, want, &wt);
                cr_expect(fabs(got[m][0] - want[0]) < 0.01 && fabs(got[m][1] - want[1]) < 0.01,
                          "job %d (%s, readout %g %s) ball %d %s: truth (%.4f, %.4f), camera of docs/camera.md (%.4f, %.4f)",
                          job, preset, readout, dirn, number, inst[m], got[m][0], got[m][1], want[0], want[1]);
                if (frame) {
                    double fp[2];
                    const char *fe = ball_entry(frame, number), *fi = fe ? strstr(fe, inst[m]) : NULL;
                    cr_assert(fi && get2(fi, "pixel_px", fp), "job %d ball %d %s: not in frame.json", job, number, inst[m]);
                    cr_expect(fabs(fp[0] - want[0]) < 0.01 && fabs(fp[1] - want[1]) < 0.01,
                              "job %d (%s, readout %g %s) ball %d %s: frame.json (%.4f, %.4f), camera of docs/camera.md "
                              "(%.4f, %.4f)", job, preset, readout, dirn, number, inst[m], fp[0], fp[1], want[0], want[1]);
                    nframe++;
                }
                /* K (R P + t) / z at the world time the truth says it was seen */
                double seen;
                const char *st = strstr(qi, "\"seen_t_s\": ");
                cr_assert(st && sscanf(st, "\"seen_t_s\": %lf", &seen) == 1);
                cr_expect(fabs(seen - wt) < 1e-12, "job %d ball %d: seen at %.12g, want %.12g", job, number, seen, wt);
                centre(&k, number, seen, pos);
                for (int r = 0; r < 3; r++) C[r] = R[3 * r] * pos[0] + R[3 * r + 1] * pos[1] + R[3 * r + 2] * pos[2] + t[r];
                double u = (K[0] * C[0] + K[2] * C[2]) / C[2], v = (K[4] * C[1] + K[5] * C[2]) / C[2];
                cr_expect(fabs(u - got[m][0]) < 1e-6 && fabs(v - got[m][1]) < 1e-6, "job %d ball %d: K R t give (%.6f, %.6f)",
                          job, number, u, v);
            }
            double s0[2], s1[2];
            const char *sk = strstr(e, "\"streak\"");
            cr_assert(sk && get2(sk, "start_px", s0) && get2(sk, "end_px", s1));
            cr_expect(s0[0] == got[0][0] && s0[1] == got[0][1] && s1[0] == got[2][0] && s1[1] == got[2][1]);
            /* the verifier's prediction for the same job, where it spans the whole shutter */
            char key[32];
            snprintf(key, sizeof key, "\"ball\": %d,", number);
            const char *sb = strstr(streaks, key);
            cr_assert_not_null(sb);
            double iv[2], e0[2], e1[2];
            const char *ivp = strstr(sb, "\"interval_s\"");
            cr_assert(ivp && sscanf(ivp, "\"interval_s\": [ %lf , %lf ]", &iv[0], &iv[1]) == 2);
            const char *ex = strstr(sb, "\"expected\"");
            cr_assert(ex && sscanf(strstr(ex, "\"start_px\""), "\"start_px\": [ %lf , %lf ]", &e0[0], &e0[1]) == 2 &&
                      sscanf(strstr(ex, "\"end_px\""), "\"end_px\": [ %lf , %lf ]", &e1[0], &e1[1]) == 2);
            if (iv[0] == open && iv[1] == open + S)
                for (int i = 0; i < 2; i++)
                    cr_expect(fabs(e0[i] - s0[i]) < 1e-9 && fabs(e1[i] - s1[i]) < 1e-9,
                              "job %d ball %d: truth's streak (%.6f, %.6f)-(%.6f, %.6f), the verifier's (%.6f, %.6f)-(%.6f, %.6f)",
                              job, number, s0[0], s0[1], s1[0], s1[1], e0[0], e0[1], e1[0], e1[1]);
            (*checked)++;
        }
        free(truth);
        free(streaks);
        free(frame);
        jobs++;
    }
    cr_expect_eq(jobs, njobs, "%d jobs in the manifest", jobs);
    if (strstr(study, "dataset")) cr_expect_eq(nframe, 3 * *checked - 3 * before, "%d frame.json pixels checked", nframe);
    free(man);
}

/* The cue ball at 6 m/s along 3 degrees into the nine-ball rack, the shutter open from 0.05 to
 * 0.07 s (the cue ball 12 cm, 5-30 px across the frame; the rack still at rest). */
#define BASE(curve)                                                                                                    \
    "camera:\n  width: 160\n  height: 90\n  shutter_open: 0.05\n  shutter: 0.02\n  spp: 1\n" curve                    \
    "table:\n  kind: pool\nrack:\n  kind: nine\nshot:\n  speed: 6\n  aim: 3\nsim:\n  until: 0.3\n"                    \
    "balls:\n  - {number: 0, at: [-0.9, 0.05]}\n"

Test(study_truth, every_preset_and_rolling_shutter_against_an_independent_camera)
{
    char *dir = tu_tempdir();
    int checked = 0;
    check_study(dir, BASE(""),
                "base: base.yaml\nvary:\n  camera.preset: [broadcast, overhead, player, rack]\n"
                "  camera.rolling_shutter.readout: [0, 0.03]\n"
                "  camera.rolling_shutter.direction: [top_to_bottom, bottom_to_top]\n"
                "outputs: [traj, streaks, truth, dataset]\n",
                16, &checked);
    /* a trapezoid curve (the instants are times since the row opened, whatever the weight) */
    check_study(dir, BASE("  shutter_curve: {open: 0.004, close: 0.006}\n"),
                "base: base.yaml\nvary:\n  camera.preset: [broadcast, overhead, player, rack]\n"
                "  camera.rolling_shutter.readout: [0.03]\n"
                "  camera.rolling_shutter.direction: [top_to_bottom, bottom_to_top]\n"
                "outputs: [traj, streaks, truth, dataset]\n",
                8, &checked);
    cr_expect_eq(checked, 24 * 10, "%d balls checked", checked);
    free(dir);
}

/* The public camera (bs_camera_get, bs_camera_project, bs_camera_row_time): K, R and t as
 * docs/camera.md states them (R orthonormal and right-handed, its third row the unit view
 * direction, t = -R eye), look_at at the principal point, a point projected through K (R P + t)
 * where bs_camera_project puts it, the render def's size and readout taken, and the rows' opening
 * times r / H x readout in both directions. */
Test(study_truth, the_public_camera_states_K_R_t_and_the_row_times)
{
    static const char yaml[] = "camera:\n  preset: broadcast\n  width: 320\n  height: 180\n  shutter_open: 0.1\n"
                               "  shutter: 0.01\n  rolling_shutter: {readout: 0.03, direction: bottom_to_top}\n"
                               "table:\n  kind: pool\nballs:\n  - {number: 0, at: [0.3, 0.1]}\n";
    bs_scene *sc;
    bs_error e;
    cr_assert_eq(bs_scene_from_yaml(yaml, (size_t)-1, "cam", &sc, &e), BS_OK, "%s", e.message);
    bs_camera c;
    cr_assert_eq(bs_camera_get(sc, NULL, &c, &e), BS_OK, "%s", e.message);
    cr_expect_eq(c.preset, BS_PRESET_BROADCAST);
    cr_expect(c.width == 320 && c.height == 180 && c.shutter_open == 0.1 && c.shutter == 0.01 && c.readout == 0.03);
    cr_expect_eq(c.readout_direction, BS_READOUT_BOTTOM_TO_TOP);
    tcam ref = preset_camera("broadcast", 320, 180);
    cr_expect(fabs(c.K[0][0] - ref.f) < 1e-9 && c.K[1][1] == c.K[0][0] && c.K[0][2] == 160 && c.K[1][2] == 90 && c.K[2][2] == 1 &&
              c.K[0][1] == 0 && c.K[1][0] == 0 && c.K[2][0] == 0 && c.K[2][1] == 0, "K");
    double d[3] = {c.look_at[0] - c.eye[0], c.look_at[1] - c.eye[1], c.look_at[2] - c.eye[2]};
    unit(d);
    for (int i = 0; i < 3; i++) {
        cr_expect(fabs(c.R[2][i] - d[i]) < 1e-12, "R's third row is the view direction");
        cr_expect(fabs(c.eye[i] - ref.eye[i]) < 1e-12 && fabs(c.R[0][i] - ref.right[i]) < 1e-9 &&
                  fabs(c.R[1][i] - ref.down[i]) < 1e-9, "the preset's eye and axes");
        cr_expect(fabs(c.t[i] + dot(c.R[i], c.eye)) < 1e-12, "t = -R eye");
        for (int k = 0; k < 3; k++)
            cr_expect(fabs(dot(c.R[i], c.R[k]) - (i == k)) < 1e-12, "R orthonormal");
    }
    double x[3];
    crossp(c.R[0], c.R[1], x);
    cr_expect(dot(x, c.R[2]) > 0.999999, "right x down = forward: right-handed");
    double px[2], z;
    cr_assert(bs_camera_project(&c, c.look_at, px, &z));
    cr_expect(fabs(px[0] - 160) < 1e-9 && fabs(px[1] - 90) < 1e-9, "look_at at (%g, %g)", px[0], px[1]);
    const double P[3] = {0.7, -0.3, 0.2};
    cr_assert(bs_camera_project(&c, P, px, &z));
    double C[3];
    for (int r = 0; r < 3; r++) C[r] = dot(c.R[r], P) + c.t[r];
    cr_expect(fabs(z - C[2]) < 1e-12, "depth is camera z");
    cr_expect(fabs((c.K[0][0] * C[0] + c.K[0][2] * C[2]) / C[2] - px[0]) < 1e-9 &&
              fabs((c.K[1][1] * C[1] + c.K[1][2] * C[2]) / C[2] - px[1]) < 1e-9, "K (R P + t)");
    const double behind[3] = {2 * c.eye[0] - c.look_at[0], 2 * c.eye[1] - c.look_at[1], 2 * c.eye[2] - c.look_at[2]};
    cr_expect(!bs_camera_project(&c, behind, px, &z) && isnan(px[0]) && z < 0, "behind the eye");
    /* rows: bottom to top, the last row opens first */
    cr_expect(bs_camera_row_time(&c, 179) == 0.1 && fabs(bs_camera_row_time(&c, 0) - (0.1 + 0.03 * 179 / 180)) < 1e-15);
    cr_expect(isnan(bs_camera_row_time(&c, 180)) && isnan(bs_camera_row_time(&c, -1)));
    /* the render def's size and readout */
    bs_render_def rd = bs_render_def_default(sc);
    rd.width = 64, rd.height = 36, rd.readout = 0.0;
    cr_assert_eq(bs_camera_get(sc, &rd, &c, &e), BS_OK, "%s", e.message);
    cr_expect(c.width == 64 && c.height == 36 && c.readout == 0 && bs_camera_row_time(&c, 0) == 0.1);
    cr_expect(fabs(c.K[1][1] - ref.f * 36 / 180) < 1e-9, "f scales with the height");
    rd.readout = 2;
    cr_expect_eq(bs_camera_get(sc, &rd, &c, &e), BS_ERR_INPUT);
    cr_expect(strstr(e.message, "readout 2 s"), "%s", e.message);
    /* a ball at rest: its pixel at any instant is its projection */
    cr_assert_eq(bs_camera_get(sc, NULL, &c, &e), BS_OK);
    double bp[2], bz, w;
    cr_assert_eq(bs_camera_ball_pixel(&c, sc, NULL, 0, 0.005, bp, &bz, &w, &e), BS_OK, "%s", e.message);
    const double B[3] = {0.3, 0.1, BALL_R};
    cr_assert(bs_camera_project(&c, B, px, &z));
    cr_expect(bp[0] == px[0] && bp[1] == px[1] && bz == z, "ball at rest");
    cr_expect(fabs(w - (0.1 + 0.005 + 0.03 * ((180 - 0.5) - px[1]) / 180)) < 1e-12, "seen when its row was open: %.12g", w);
    cr_expect_eq(bs_camera_ball_pixel(&c, sc, NULL, 5, 0.0, bp, NULL, NULL, &e), BS_ERR_INPUT);
    cr_expect(strstr(e.message, "no ball 5"), "%s", e.message);
    bs_scene_free(sc);
}

/* ---- the small truths of issue 18 ---------------------------------------------------------------- */

static int same_file(const char *a, const char *b)
{
    char *x = NULL;
    int rc = tu_runf(&x, "cmp -s '%s' '%s'", a, b);
    free(x);
    return rc == 0;
}

#define SHOT_SCENE                                                                                                     \
    "camera:\n  preset: overhead\n  width: 96\n  height: 54\n  shutter: 0.01\n  spp: 2\n%s"                            \
    "table:\n  kind: pool\nshot:\n  speed: 3\n  aim: 0\nballs:\n  - {number: 0, at: [-0.9, 0.0]}\n"

/* breakshot-study develops its 8-bit images through camera.sensor, as breakshot-render does: at
 * 20 electrons, 10^6 electrons and without a sensor the images differ, and each is byte for byte
 * the program's PNG of the same scene (which simulates the shot itself when given no --traj). */
Test(study_truth, the_study_develops_through_the_sensor_as_the_program_does)
{
    char *dir = tu_tempdir(), *out = NULL;
    char text[1024];
    snprintf(text, sizeof text, SHOT_SCENE, "");
    free(tu_write_file(dir, "base.yaml", text));
    free(tu_write_file(dir, "s.yaml", "base: base.yaml\nvary:\n  camera.sensor.electrons: [20, 1000000]\n"
                                      "outputs: [image]\nformat: png\n"));
    free(tu_write_file(dir, "plain.yaml", "base: base.yaml\noutputs: [image]\nformat: png\n"));
    char *render = tu_program("breakshot-render");
    cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o st -q && '%s' plain.yaml -o pl -q", dir, bin, bin), 0, "%s", out);
    free(out);
    const double electrons[2] = {20, 1000000};
    char img[2][1200], prog[2][1200], plain[1200], pprog[1200];
    for (int k = 0; k < 2; k++) {
        snprintf(text, sizeof text, SHOT_SCENE, "");
        char with[1400], name[32];
        snprintf(with, sizeof with, "%s", text);
        char *cam_end = strstr(with, "  spp: 2\n") + strlen("  spp: 2\n");
        char tail[1200];
        snprintf(tail, sizeof tail, "%s", cam_end);
        snprintf(cam_end, sizeof with - (size_t)(cam_end - with), "  sensor: {electrons: %g}\n%s", electrons[k], tail);
        snprintf(name, sizeof name, "s%d.yaml", k);
        free(tu_write_file(dir, name, with));
        snprintf(prog[k], sizeof prog[k], "%s/p%d.png", dir, k);
        cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' %s -o '%s' -q", dir, render, name, prog[k]), 0, "%s", out);
        free(out);
        snprintf(img[k], sizeof img[k], "%s/st/jobs/%06d/image.png", dir, k);
    }
    snprintf(plain, sizeof plain, "%s/pl/jobs/000000/image.png", dir);
    snprintf(pprog, sizeof pprog, "%s/pp.png", dir);
    cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' base.yaml -o '%s' -q", dir, render, pprog), 0, "%s", out);
    free(out);
    cr_expect(!same_file(img[0], img[1]) && !same_file(img[0], plain) && !same_file(img[1], plain),
              "20 e-, 10^6 e- and no sensor give three images");
    for (int k = 0; k < 2; k++) cr_expect(same_file(img[k], prog[k]), "study and program at %g e-", electrons[k]);
    cr_expect(same_file(plain, pprog), "study and program without a sensor");
    free(render);
    free(dir);
}

/* --frames on a scene with a shot renders the simulated shot: frame i is the single render at
 * open + i / fps, and both are the render from breakshot-sim's trajectory. */
Test(study_truth, frames_of_a_scene_with_a_shot_show_the_shot)
{
    char *dir = tu_tempdir(), *out = NULL;
    char text[1024];
    snprintf(text, sizeof text, SHOT_SCENE, "");
    free(tu_write_file(dir, "shot.yaml", text));
    char *render = tu_program("breakshot-render"), *sim = tu_program("breakshot-sim");
    cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' shot.yaml --frames 3 --fps 10 -o 'f%%d.png' -q && '%s' shot.yaml --open 0.2 -o one.png -q"
                          " && '%s' shot.yaml -o t.csv && '%s' shot.yaml --traj t.csv --open 0.2 -o traj.png -q",
                    dir, render, render, sim, render),
                 0, "%s", out);
    free(out);
    char f0[1200], f1[1200], f2[1200], one[1200], viatraj[1200];
    snprintf(f0, sizeof f0, "%s/f0.png", dir);
    snprintf(f1, sizeof f1, "%s/f1.png", dir);
    snprintf(f2, sizeof f2, "%s/f2.png", dir);
    snprintf(one, sizeof one, "%s/one.png", dir);
    snprintf(viatraj, sizeof viatraj, "%s/traj.png", dir);
    cr_expect(!same_file(f0, f1) && !same_file(f1, f2), "the ball moves from frame to frame");
    cr_expect(same_file(f2, one), "frame 2 is the single render at 0.2 s");
    cr_expect(same_file(one, viatraj), "the program's own simulation is breakshot-sim's");
    free(render);
    free(sim);
    free(dir);
}

/* The manifest's columns have distinct names (the events file and the event count were both
 * "events"). */
Test(study_truth, manifest_columns_are_distinct)
{
    char *dir = tu_tempdir(), *out = NULL;
    char text[1024];
    snprintf(text, sizeof text, SHOT_SCENE, "");
    free(tu_write_file(dir, "base.yaml", text));
    free(tu_write_file(dir, "s.yaml", "base: base.yaml\nvary:\n  shot.speed: [1, 2]\n"
                                      "outputs: [summary, traj, events, image, coverage, streaks, overlay, truth]\n"));
    cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o o -q", dir, bin), 0, "%s", out);
    free(out);
    char p[1200];
    snprintf(p, sizeof p, "%s/o/manifest.csv", dir);
    char *m = tu_read_file(p);
    cr_assert_not_null(m);
    *strstr(m, "\r\n") = 0;
    char *names[64];
    int n = 0;
    for (char *tok = strtok(m, ","); tok && n < 64; tok = strtok(NULL, ",")) names[n++] = tok;
    cr_expect(n > 20, "%d columns", n);
    for (int i = 0; i < n; i++)
        for (int k = i + 1; k < n; k++) cr_expect(strcmp(names[i], names[k]), "two columns named %s", names[i]);
    free(m);
    free(dir);
}

/* A typo in a key set on a base scene is the parser's "unknown key" with the known ones (bad
 * input), not "a key the base cannot set". */
Test(study_truth, a_typo_in_a_base_key_is_an_unknown_key)
{
    char text[1024];
    snprintf(text, sizeof text, SHOT_SCENE, "");
    bs_scene_base *b;
    bs_error e;
    cr_assert_eq(bs_scene_base_from_yaml(text, (size_t)-1, "b.yaml", &b, &e), BS_OK, "%s", e.message);
    static const struct {
        const char *key, *msg;
    } cases[] = {
        {"shot.sped", "b.yaml: unknown key 'sped' in shot (known: ball, t, speed, aim, side, follow, elevation"},
        {"camra.eye", "b.yaml: unknown key 'camra' in scene (known: camera, lights,"},
        {"camera.sensor.electron", "b.yaml: unknown key 'electron' in camera.sensor (known: exposure, electrons,"},
        {"camera.rolling_shutter.readot", "unknown key 'readot' in camera.rolling_shutter (known: readout, direction)"},
        {"balls.0.radus", "unknown key 'radus' in balls.0 (known: number, radius, at,"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *k[1] = {cases[i].key}, *v[1] = {"3"};
        bs_scene *s = NULL;
        cr_expect_eq(bs_scene_base_make(b, 1, k, v, &s, &e), BS_ERR_INPUT, "%s", cases[i].key);
        cr_expect(strstr(e.message, cases[i].msg), "%s: %s", cases[i].key, e.message);
        cr_expect_null(s);
    }
    /* a known key the base does not set stays unsupported */
    const char *k[1] = {"camera.shutter_curve"}, *v[1] = {"3"};
    bs_scene *s = NULL;
    cr_expect_eq(bs_scene_base_make(b, 1, k, v, &s, &e), BS_ERR_UNSUPPORTED, "%s", e.message);
    bs_scene_base_free(b);
}
