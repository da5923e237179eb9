/* test_streak_scan.c — the reduced verifier scan of `make test` (issue 19, "Done when"): correct
 * renders, each checked once with the inputs it was rendered with and again with wrong ones.
 *
 * Renders (breakshot-render --aov coverage): the break (scenes/break-broadcast.yaml with the
 * trajectory of breakshot-sim scenes/break.yaml) at 160x90 and 320x180 over 4-144 spp, cycling
 * through the broadcast and overhead presets, shutter angles 45-360 deg at 30 fps, open times
 * 0.05-2 s across the break, a box or a trapezoid shutter curve, and a global shutter or a 1/60 s
 * rolling shutter read top to bottom or bottom to top; plus the cue ball rolled into a corner
 * pocket (the scene of test_streak_pocket.c), frames from before the drop to the ball lying in it;
 * and an explicit camera (eye, look_at, fov; no preset) close on the rack at 320x180 and 16 spp,
 * whose frame cuts balls at its edges among a crowd that occludes itself, with 1024 spp frames at
 * 160x90.
 *
 * Asserted, on the correct inputs (every frame is right by construction):
 *   - no ball fails (a fail is a false fail);
 *   - calibration: z = error / stated sigma over the balls measured while moving (the reporting
 *     method: profile, moments or crossings), pooled into groups of cells (one per test); in each
 *     group with at least CAL_MIN_N (80) values the RMS of z within [0.8, 1.25] (issue 19, item 2).
 *     The statistical allowance: for n normal z the RMS has a relative spread of 1 / sqrt(2 n),
 *     8 % at n = 80 and 6 % at 150 (the groups hold 80-150); these z are not normal (near a zero
 *     length the error is one-sided, the sigma itself is estimated from 8-40 columns), so their
 *     RMS is known to about 10 %, and the interval is 2-2.5 of those spreads either side of 1.
 *     |z| > 3 for at most 2 % per group (0.3 % for a normal z; 2 % allows 1-3 values in 80-150).
 *     The renders are seeded: the figures are the same on every run (in the last: RMS z 0.83-1.02,
 *     z > 3 for 0-1.2 %, with Han's cushion; with Mathavan's, the default since, the break's
 *     trajectory differs and the 320x180 group at 4-8 spp reads 0.78).  The lower bound was 0.7
 *     while the stated sigma of a streak shorter than the ball was the larger of the linearisations
 *     at the fitted and the predicted length (conservative at 4-8 spp); since it is the RMS of its
 *     square's model (streak_measure.cpp, short_profile_sigma) the groups read 0.81-0.97 (160x90
 *     4-8 spp 0.85, 320x180 4-8 spp 0.81, 144 spp 0.81; z > 3 for 0-0.7 %), and it is 0.8 (with
 *     the sigma of before the two 4-8 spp groups read 0.72 and 0.72 and fail it).
 * and on the wrong inputs (power, issue 19, item 3): shutter -5 %, +5 %, -10 %, +10 %, open time
 * off by 2 ms, the rolling direction reversed, the trajectory shifted by 1 mm along x, a ball
 * missing (its coverage channel zeroed: the render without it). For each ball, d = how far the
 * wrong prediction lies from the right one (the largest of |d start|, |d end|, |d length|, and of
 * the predicted shear's change at the ball's edge), which is what the measurement then sees as its
 * error. A wrong check is *conclusive* when some ball, measured under the wrong input by a method
 * with an uncertainty, has d > tolerance + 7 sigma (the fail threshold tolerance + z sigma, z 3-3.46
 * for one to five checks, plus at least 3.5 sigma of noise): each such check must fail. A missing ball that the contract requires
 * (correctly it passed) must fail. And no ball passes with d > tolerance + 4 sigma (a wrong pass).
 *
 * At these sizes the shutter +-5 % and the 1 mm shift move no streak by more than the tolerance
 * (streaks of a few pixels): they are checked for wrong passes only (`make verifier-scan` has the
 * larger sizes). Seen to fail with the rule it guards broken (see the commit): the sandwich at the
 * prediction (cov_pred) left out of the sigma (4 of the 6 break tests: RMS z 1.31-1.84, a false
 * fail); the rolling shutter's shear left out of the prediction (rolling_shutter_shear_at_640x360).
 */
#include <criterion/criterion.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "streak.h"
#include "testutil.h"
#include "traj.h"

#define CAL_MIN_N 80
#define CAL_RMS_LO 0.8
#define CAL_RMS_HI 1.25
#define NWRONG 8

static void run_ok(const char *cmd)
{
    char *log = NULL;
    int rc = tu_run(cmd, &log);
    cr_assert_eq(rc, 0, "%s\n%s", cmd, log ? log : "");
    free(log);
}

/* An explicit camera (no preset) close on the break's rack, as make verifier-scan has it: the frame
 * cuts the rack's balls at its edges, and they stand in a crowd, occluding each other. */
static const char EXPLICIT_CAMERA[] = "  eye: [0.25, -0.62, 0.62]\n  look_at: [0.74, 0.03, 0]\n  fov: 13\n";

/* base with the camera's width, height, preset (if it names one; "explicit": EXPLICIT_CAMERA) replaced, and a shutter curve
 * and a rolling shutter added after its `  spp:` line. */
static char *scene_variant(const char *dir, const char *base, int w, int h, const char *preset, double ramp,
                           double readout, int bottom_to_top)
{
    static char out[32768];
    size_t n = 0;
    const char *p = base;
    while (*p) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) + 1 : strlen(p);
        char line[512];
        if (!strncmp(p, "  width: ", 9)) snprintf(line, sizeof line, "  width: %d\n", w);
        else if (!strncmp(p, "  height: ", 10)) snprintf(line, sizeof line, "  height: %d\n", h);
        else if (!strncmp(p, "  preset: ", 10) && !strcmp(preset, "explicit"))
            snprintf(line, sizeof line, "%s", EXPLICIT_CAMERA);
        else if (!strncmp(p, "  preset: ", 10)) snprintf(line, sizeof line, "  preset: %s\n", preset);
        else snprintf(line, sizeof line, "%.*s", (int)len, p);
        n += (size_t)snprintf(out + n, sizeof out - n, "%s", line);
        if (!strncmp(p, "  spp: ", 7)) {
            if (ramp > 0) n += (size_t)snprintf(out + n, sizeof out - n, "  shutter_curve: {open: %.17g, close: %.17g}\n", ramp, ramp);
            if (readout > 0)
                n += (size_t)snprintf(out + n, sizeof out - n, "  rolling_shutter: {readout: %.17g, direction: %s}\n",
                                      readout, bottom_to_top ? "bottom_to_top" : "top_to_bottom");
        }
        cr_assert_lt(n, sizeof out - 1, "scene too long");
        p += len;
    }
    return tu_write_file(dir, "scene.yaml", out);
}

typedef struct {
    const char *name;
    int n, n3;
    double z2;
} group;

typedef struct {
    const char *name;
    int checks, conclusive, failed, missed, wrong_pass, detectable_balls, failed_balls;
} wrong_stats;

typedef struct {
    int renders, verdicts, wrong_verdicts, fails, hidden, below;
    group g[8];
    int ng;
    wrong_stats w[NWRONG];
} scan;

static const char *const WRONG_NAME[NWRONG] = {"shutter -5 %", "shutter +5 %",  "shutter -10 %", "shutter +10 %",
                                              "open +-2 ms",  "rolling reversed", "shifted 1 mm", "ball missing"};

static int group_of(scan *sc, const char *name)
{
    for (int i = 0; i < sc->ng; i++)
        if (!strcmp(sc->g[i].name, name)) return i;
    cr_assert_lt(sc->ng, 8);
    sc->g[sc->ng].name = name;
    return sc->ng++;
}

static int measured_moving(const bs_streak_ball *b)
{
    if ((b->flags & BS_FLAG_AT_REST) || !(b->uncertainty_px > 0) || !isfinite(b->error_px)) return 0;
    return !strcmp(b->method, "profile") || !strcmp(b->method, "moments") || !strcmp(b->method, "crossings");
}

/* Whether ball i's wrong prediction lies further than tol + k sigma from the right one (rr: the
 * right report, rw: the wrong one): d is the largest of |d start|, |d end|, |d length| and of the
 * predicted shear's change at the ball's edge, which the measurement then sees as its error. */
static int detectable(const streak_report *rr, const streak_report *rw, int i, double tol, double k)
{
    const bs_streak_ball *right = &rr->pub.balls[i], *wrong = &rw->pub.balls[i];
    if (!measured_moving(wrong) || (wrong->flags & STREAK_FLAGS_UNRELIABLE)) return 0;
    /* a streak cut by the frame or the slate: its ends refer to a part of the exposure that
     * differs between the two, not comparable */
    if (fabs(right->interval_s[0] - rr->pub.shutter_open_s) > 1e-9 ||
        fabs(right->interval_s[1] - (rr->pub.shutter_open_s + rr->pub.shutter_s)) > 1e-9)
        return 0;
    if (fabs(wrong->interval_s[0] - rw->pub.shutter_open_s) > 1e-9 ||
        fabs(wrong->interval_s[1] - (rw->pub.shutter_open_s + rw->pub.shutter_s)) > 1e-9)
        return 0;
    const bs_streak_geom *a = &right->expected, *e = &wrong->expected;
    double d = fabs(a->length_px - e->length_px);
    d = fmax(d, hypot(a->start_px[0] - e->start_px[0], a->start_px[1] - e->start_px[1]));
    d = fmax(d, hypot(a->end_px[0] - e->end_px[0], a->end_px[1] - e->end_px[1]));
    if (d > tol + k * wrong->uncertainty_px) return 1;
    const streak_ball_shear *ws = &rw->shear[i], *rs = &rr->shear[i];
    const double dm = fabs(ws->measured - ws->expected);
    if (ws->fit.applicable && rs->fit.applicable && ws->fit.uncertainty_px > 0 && dm > 1e-12) {
        /* the shear's error is the slope difference times half the diameter (streak.h) */
        const double ds = fabs(ws->expected - rs->expected) * ws->fit.error_px / dm;
        if (ds > tol + k * ws->fit.uncertainty_px) return 1;
    }
    return 0;
}

static streak_report *analyse(const scene *s, const image_io_image *img, const streak_options *o, const char *label)
{
    streak_report *r = malloc(sizeof *r);
    cr_assert_not_null(r);
    char err[512];
    cr_assert_eq(streak_analyse(s, img, o, r, err, sizeof err), 0, "%s (open %g s, shutter %g s): %s", label, o->open,
                 o->shutter, err);
    return r;
}

static int any_fail(const streak_report *r)
{
    for (int i = 0; i < r->pub.nballs; i++)
        if (r->pub.balls[i].verdict == BS_VERDICT_FAIL) return 1;
    return 0;
}

/* One frame: render, the correct check, the wrong ones. */
static void frame(scan *sc, const char *dir, const char *base, const char *traj_path, int w, int h, int spp,
                  const char *preset, double open, double shutter, double ramp, double readout, int btt, int seed,
                  const char *gname, const char *label)
{
    char *scp = scene_variant(dir, base, w, h, preset, ramp, readout, btt);
    char *bin = tu_program("breakshot-render");
    char image[512], cmd[4096], err[512];
    snprintf(image, sizeof image, "%s/f.exr", dir);
    snprintf(cmd, sizeof cmd, "%s %s --traj %s -o %s --open %.17g --shutter %.17g --spp %d --seed %d --aov coverage -q",
             bin, scp, traj_path, image, open, shutter, spp, seed);
    run_ok(cmd);
    free(bin);
    sc->renders++;
    scene s;
    cr_assert_eq(scene_load(scp, &s, err, sizeof err), 0, "%s", err);
    traj t;
    cr_assert_eq(traj_read(traj_path, &t, err, sizeof err), 0, "%s", err);
    cr_assert_eq(traj_apply(&s, &t, traj_path, err, sizeof err), 0, "%s", err);
    traj_free(&t);
    image_io_image img;
    cr_assert_eq(image_io_read(image, &img, err, sizeof err), 0, "%s", err);
    streak_options o = streak_default_options();
    o.open = open;
    o.shutter = shutter;
    o.curve = s.camera.curve;
    o.rolling = s.camera.rolling;
    const double tol = o.tolerance;
    streak_report *r = analyse(&s, &img, &o, label);
    group *g = &sc->g[group_of(sc, gname)];
    for (int i = 0; i < r->pub.nballs; i++) {
        const bs_streak_ball *b = &r->pub.balls[i];
        sc->verdicts++;
        sc->hidden += b->verdict == BS_VERDICT_HIDDEN;
        sc->below += (b->flags & BS_FLAG_BELOW_SLATE) != 0;
        if (b->verdict == BS_VERDICT_FAIL) {
            sc->fails++;
            cr_log_error("false fail: %s, ball %d: %s", label, b->ball, b->reason);
        }
        if (!measured_moving(b)) continue;
        const double z = b->error_px / b->uncertainty_px;
        g->n++;
        g->z2 += z * z;
        g->n3 += z > 3.0;
    }
    /* the wrong checks */
    for (int q = 0; q < NWRONG; q++) {
        streak_options ow = o;
        int missing = -1;
        float *saved = NULL;
        switch (q) {
        case 0: ow.shutter = shutter * 0.95; break;
        case 1: ow.shutter = shutter * 1.05; break;
        case 2: ow.shutter = shutter * 0.90; break;
        case 3: ow.shutter = shutter * 1.10; break;
        case 4: ow.open = open + (seed % 2 ? 0.002 : -0.002); break;
        case 5:
            if (!(readout > 0)) continue;
            ow.rolling.direction = btt ? BS_READOUT_TOP_TO_BOTTOM : BS_READOUT_BOTTOM_TO_TOP;
            break;
        case 6:
            for (int i = 0; i < s.nballs; i++)
                for (int k = 0; k < s.balls[i].nkeys; k++) s.balls[i].keys[k].p.x += 0.001;
            break;
        case 7: {
            /* the ball whose correct verdict is a pass with the longest predicted streak */
            double best = 0;
            for (int i = 0; i < r->pub.nballs; i++)
                if (r->pub.balls[i].verdict == BS_VERDICT_PASS && r->pub.balls[i].expected.length_px > best) {
                    best = r->pub.balls[i].expected.length_px;
                    missing = i;
                }
            if (missing < 0) continue;
            char cname[32];
            snprintf(cname, sizeof cname, "cov.%d", r->pub.balls[missing].ball);
            for (int c = 0; c < img.nextra; c++)
                if (!strcmp(img.extra[c].name, cname)) {
                    size_t np = (size_t)img.width * (size_t)img.height;
                    saved = malloc(np * sizeof *saved);
                    memcpy(saved, img.extra[c].data, np * sizeof *saved);
                    memset(img.extra[c].data, 0, np * sizeof *saved);
                }
            cr_assert_not_null(saved, "%s: no %s channel", label, cname);
            break;
        }
        }
        wrong_stats *ws = &sc->w[q];
        ws->name = WRONG_NAME[q];
        streak_report *rw = analyse(&s, &img, &ow, label);
        sc->wrong_verdicts += rw->pub.nballs;
        int conclusive = 0;
        if (missing >= 0) {
            conclusive = 1;
            ws->detectable_balls++;
            ws->failed_balls += rw->pub.balls[missing].verdict == BS_VERDICT_FAIL;
        } else {
            for (int i = 0; i < rw->pub.nballs; i++) {
                const bs_streak_ball *bw = &rw->pub.balls[i];
                if (detectable(r, rw, i, tol, 7.0)) {
                    conclusive = 1;
                    ws->detectable_balls++;
                    ws->failed_balls += bw->verdict == BS_VERDICT_FAIL;
                }
                if (bw->verdict == BS_VERDICT_PASS && detectable(r, rw, i, tol, 4.0)) {
                    ws->wrong_pass++;
                    cr_log_error("wrong pass: %s, %s, ball %d: %s", label, WRONG_NAME[q], bw->ball, bw->reason);
                }
            }
        }
        ws->checks++;
        if (conclusive) {
            ws->conclusive++;
            if (any_fail(rw)) ws->failed++;
            else {
                ws->missed++;
                cr_log_error("missed: %s, %s", label, WRONG_NAME[q]);
            }
        }
        free(rw);
        if (q == 6)
            for (int i = 0; i < s.nballs; i++)
                for (int k = 0; k < s.balls[i].nkeys; k++) s.balls[i].keys[k].p.x -= 0.001;
        if (saved) {
            char cname[32];
            snprintf(cname, sizeof cname, "cov.%d", r->pub.balls[missing].ball);
            for (int c = 0; c < img.nextra; c++)
                if (!strcmp(img.extra[c].name, cname))
                    memcpy(img.extra[c].data, saved, (size_t)img.width * (size_t)img.height * sizeof *saved);
            free(saved);
        }
    }
    free(r);
    image_io_free(&img);
    scene_free(&s);
    free(scp);
}

typedef struct {
    char *dir, *traj_break, *traj_pocket, *break_text;
} scan_inputs;

/* The pocket cell's scene: the verifier's pocket shot (tests/testutil.h), overhead; frame() poses
 * each render with its own preset. */
static char pocket_scene[1024];

static void pocket_text(void)
{
    int n = snprintf(pocket_scene, sizeof pocket_scene, TU_POCKET_SHOT_FMT, "overhead");
    cr_assert(n > 0 && (size_t)n < sizeof pocket_scene);
}

static void inputs_open(scan_inputs *in, int pocket)
{
    char cmd[4096];
    in->dir = tu_tempdir();
    char *sim = tu_program("breakshot-sim");
    if (pocket) {
        in->traj_pocket = malloc(512);
        snprintf(in->traj_pocket, 512, "%s/pocket.csv", in->dir);
        pocket_text();
        char *pp = tu_write_file(in->dir, "pocket.yaml", pocket_scene);
        snprintf(cmd, sizeof cmd, "%s %s -o %s", sim, pp, in->traj_pocket);
        run_ok(cmd);
        free(pp);
    } else {
        in->traj_break = malloc(512);
        snprintf(in->traj_break, 512, "%s/break.csv", in->dir);
        char *bpath = tu_top("scenes/break.yaml");
        snprintf(cmd, sizeof cmd, "%s %s -o %s", sim, bpath, in->traj_break);
        run_ok(cmd);
        free(bpath);
        char *bb = tu_top("scenes/break-broadcast.yaml");
        in->break_text = tu_read_file(bb);
        cr_assert_not_null(in->break_text, "%s", bb);
        free(bb);
    }
    free(sim);
}

static void inputs_close(scan_inputs *in)
{
    free(in->traj_break);
    free(in->traj_pocket);
    free(in->break_text);
    free(in->dir);
}

/* Under the sanitizers (BREAKSHOT_ASAN) a quarter of the frames: the calibration groups are then
 * too small to be asserted, the false fails and the power still are. */
static int asan(void) { return getenv("BREAKSHOT_ASAN") != NULL; }

/* The assertions over what a test scanned (see the file comment). */
static void scan_assert(const scan *sc, int min_verdicts)
{
    cr_log_info("%d renders, %d verdicts on the right inputs (%d false fails, %d hidden, %d below the slate), %d on "
                "wrong ones", sc->renders, sc->verdicts, sc->fails, sc->hidden, sc->below, sc->wrong_verdicts);
    cr_expect_eq(sc->fails, 0, "%d false fails (the log names them)", sc->fails);
    if (!asan()) cr_expect_geq(sc->verdicts, min_verdicts, "the scan's size: %d verdicts", sc->verdicts);
    for (int i = 0; i < sc->ng; i++) {
        const group *g = &sc->g[i];
        const double rms = g->n ? sqrt(g->z2 / g->n) : -1.0, f3 = g->n ? (double)g->n3 / g->n : -1.0;
        cr_log_info("calibration %s: n %d, RMS z %.3f, z > 3 for %.1f %%", g->name, g->n, rms, 100 * f3);
        if (g->n < CAL_MIN_N) continue;
        cr_expect(rms >= CAL_RMS_LO && rms <= CAL_RMS_HI, "%s: RMS z %.3f over %d not in [%g, %g]", g->name, rms, g->n,
                  CAL_RMS_LO, CAL_RMS_HI);
        cr_expect_leq(f3, 0.02, "%s: z > 3 for %.1f %% of %d", g->name, 100 * f3, g->n);
    }
    for (int q = 0; q < NWRONG; q++) {
        const wrong_stats *w = &sc->w[q];
        if (!w->name) continue;
        cr_log_info("power %s: %d checks, %d conclusive, %d failed, %d missed; balls detectable %d, failed %d; "
                    "wrong passes %d",
                    w->name, w->checks, w->conclusive, w->failed, w->missed, w->detectable_balls, w->failed_balls,
                    w->wrong_pass);
        cr_expect_eq(w->missed, 0, "%s: %d conclusive wrong checks not failed", w->name, w->missed);
        cr_expect_eq(w->wrong_pass, 0, "%s: %d balls passed though off by more than tolerance + 4 sigma", w->name,
                     w->wrong_pass);
    }
}

/* The break at one size over the spps given, nframes renders each (see the file comment for the
 * cycle of presets, angles, open times, curves and rolling shutters). */
static void break_cells(int w, int h, const int *spps, int nspp, int nframes, const char *gname, int min_verdicts)
{
    scan_inputs in = {0};
    inputs_open(&in, 0);
    static const char *const presets[2] = {"broadcast", "overhead"};
    static const double angles[5] = {90, 180, 360, 270, 45};
    static const double opens[6] = {0.05, 0.12, 0.3, 0.6, 1.0, 2.0};
    scan *sc = calloc(1, sizeof *sc);
    for (int c = 0; c < nspp; c++)
        for (int k = 0; k < (asan() ? (nframes + 3) / 4 : nframes); k++) {
            const char *preset = presets[k % 2];
            const double angle = angles[k % 5], open = opens[(k + spps[c]) % 6], shutter = angle / 360.0 / 30.0;
            const int roll = (k / 2) % 3; /* none, top to bottom, bottom to top */
            const double ramp = k % 4 == 3 ? 0.2 * shutter : 0.0;
            char label[256];
            snprintf(label, sizeof label, "break %dx%d %d spp %s %g deg open %g%s%s seed %d", w, h, spps[c], preset,
                     angle, open, ramp > 0 ? " trapezoid" : "",
                     roll == 0 ? "" : roll == 1 ? " rolling down" : " rolling up", k + 1);
            frame(sc, in.dir, in.break_text, in.traj_break, w, h, spps[c], preset, open, shutter, ramp,
                  roll ? 1.0 / 60 : 0.0, roll == 2, k + 1, gname, label);
        }
    scan_assert(sc, min_verdicts);
    free(sc);
    inputs_close(&in);
}

/* The tests (about 75 s of CPU together in the optimised build before the explicit camera's test,
 * which adds 8 renders, 2 of them at 1024 spp; 118 renders, about 1680 verdicts on the right
 * inputs and 12000 on wrong ones); each under the runner's 300 s on a loaded machine. */
TestSuite(streak_scan);

Test(streak_scan, break_160x90_at_4_and_8_spp)
{
    const int spp[2] = {4, 8};
    break_cells(160, 90, spp, 2, 12, "160x90, 4-8 spp", 300);
}

Test(streak_scan, break_160x90_at_16_and_64_spp)
{
    const int spp[2] = {16, 64};
    break_cells(160, 90, spp, 2, 10, "160x90, 16-64 spp", 300);
}

Test(streak_scan, break_160x90_at_144_spp)
{
    const int spp[1] = {144};
    break_cells(160, 90, spp, 1, 12, "160x90, 144 spp", 180);
}

Test(streak_scan, break_320x180_at_4_and_8_spp)
{
    const int spp[2] = {4, 8};
    break_cells(320, 180, spp, 2, 10, "320x180, 4-8 spp", 300);
}

Test(streak_scan, break_320x180_at_16_and_64_spp_and_640x360_at_16)
{
    const int spp[2] = {16, 64};
    break_cells(320, 180, spp, 2, 7, "320x180, 16-64 spp", 200);
    const int spp640[1] = {16};
    break_cells(640, 360, spp640, 1, 6, "640x360, 16 spp", 90);
}

/* The explicit camera close on the rack (balls cut by the frame's edges, crowded, occluded) at
 * 320x180 and 16 spp over the cycle of break_cells, and a few frames at 1024 spp (the top of the
 * range users render at) at 160x90. */
Test(streak_scan, an_explicit_camera_at_the_frame_edge_and_1024_spp)
{
    scan_inputs in = {0};
    inputs_open(&in, 0);
    static const double angles[5] = {90, 180, 360, 270, 45};
    /* 1.0 and 1.2 s: ball 5 then passes under and behind this camera (outside the frame for
     * those instants; it stopped the analysis, "not in front of the camera", before) */
    static const double opens[6] = {0.05, 0.12, 0.3, 0.6, 1.0, 1.2};
    scan *sc = calloc(1, sizeof *sc);
    for (int k = 0; k < (asan() ? 2 : 8); k++) {
        const int w = k < 6 ? 320 : 160, h = k < 6 ? 180 : 90, spp = k < 6 ? 16 : 1024;
        const double angle = angles[k % 5], open = opens[(k + 1) % 6], shutter = angle / 360.0 / 30.0;
        const int roll = (k / 2) % 3;
        const double ramp = k % 4 == 3 ? 0.2 * shutter : 0.0;
        char label[256];
        snprintf(label, sizeof label, "break %dx%d %d spp explicit camera %g deg open %g%s%s seed %d", w, h, spp, angle,
                 open, ramp > 0 ? " trapezoid" : "", roll == 0 ? "" : roll == 1 ? " rolling down" : " rolling up", k + 1);
        frame(sc, in.dir, in.break_text, in.traj_break, w, h, spp, k < 6 ? "explicit" : "overhead", open, shutter, ramp,
              roll ? 1.0 / 60 : 0.0, roll == 2, k + 1, k < 6 ? "explicit camera, 320x180, 16 spp" : "160x90, 1024 spp",
              label);
    }
    scan_assert(sc, 100);
    free(sc);
    inputs_close(&in);
}

/* the cue ball rolling into the corner pocket, dropping, lying in it */
Test(streak_scan, a_ball_rolling_into_a_pocket)
{
    scan_inputs in = {0};
    inputs_open(&in, 1);
    static const char *const presets[2] = {"broadcast", "overhead"};
    static const double popen[6] = {0.45, 0.54, 0.555, 0.58, 0.62, 0.9};
    scan *sc = calloc(1, sizeof *sc);
    for (int k = 0; k < 12; k += asan() ? 4 : 1) {
        const char *preset = presets[k % 2];
        char label[256];
        snprintf(label, sizeof label, "pocket 320x180 16 spp %s open %g seed %d", preset, popen[k / 2], k + 1);
        frame(sc, in.dir, pocket_scene, in.traj_pocket, 320, 180, 16, preset, popen[k / 2], 1.0 / 30, 0.0,
              k % 4 == 1 ? 1.0 / 60 : 0.0, 0, k + 1, "pocket", label);
    }
    cr_expect_gt(sc->hidden, 0, "no ball hidden in the pocket");
    cr_expect_gt(sc->below, 0, "no ball dropping into the pocket");
    scan_assert(sc, 24);
    free(sc);
    inputs_close(&in);
}

/* A rolling shutter that shears: the fast cue ball and the rack's first movers at 640x360, 16 spp,
 * a 1/30 s readout (the whole frame time) read either way, 180-360 deg from 0.05-0.12 s. The
 * prediction shears each instant's silhouette by v_x readout / H per row (streak_predict.cpp); at
 * the small sizes above that shear is a fraction of a pixel across a ball and this test is what
 * sees it. */
Test(streak_scan, rolling_shutter_shear_at_640x360)
{
    scan_inputs in = {0};
    inputs_open(&in, 0);
    static const double opens[2] = {0.05, 0.12}, angles[2] = {360, 180};
    scan *sc = calloc(1, sizeof *sc);
    for (int k = 0; k < 8; k += asan() ? 4 : 1) {
        const char *preset = k % 2 ? "overhead" : "broadcast";
        const double open = opens[(k / 2) % 2], angle = angles[k / 4], shutter = angle / 360.0 / 30.0;
        char label[256];
        snprintf(label, sizeof label, "break 640x360 16 spp %s %g deg open %g rolling 1/30 s %s", preset, angle, open,
                 k % 4 < 2 ? "down" : "up");
        frame(sc, in.dir, in.break_text, in.traj_break, 640, 360, 16, preset, open, shutter, 0.0, 1.0 / 30,
              (k / 2) % 2, k + 1, "640x360, 16 spp, rolling 1/30 s", label);
    }
    scan_assert(sc, 120);
    free(sc);
    inputs_close(&in);
}

/* A rolling shutter on balls coming at the camera: the explicit camera close on the rack at
 * 450x300 and 64 spp, 360 deg from 0.15 s, a 1/60 s readout read either way. Balls 9 and 11, about
 * 80 px across, run towards the camera at some 1000 px/s: over the readout's 4.6 ms across a ball
 * its silhouette grows as well as moves, and each row sees it at its own time. The prediction's
 * rolling silhouette must follow both (streak_predict.cpp, rolling_silhouette): the coverage's
 * centroid within 0.04 px of the predicted one (with only the centre's velocity, a shear and a
 * stretch about it, 0.06-0.12 px off along y, the sign with the readout's direction: z up to 7),
 * and no ball fails. */
Test(streak_scan, a_rolling_shutter_on_balls_coming_at_the_camera)
{
    scan_inputs in = {0};
    inputs_open(&in, 0);
    int checked = 0;
    for (int btt = 0; btt < 2; btt++) {
        char *scp = scene_variant(in.dir, in.break_text, 450, 300, "explicit", 0.0, 1.0 / 60, btt);
        char *bin = tu_program("breakshot-render");
        char image[512], cmd[4096], err[512];
        const double open = 0.15, shutter = 1.0 / 30;
        snprintf(image, sizeof image, "%s/r.exr", in.dir);
        snprintf(cmd, sizeof cmd, "%s %s --traj %s -o %s --open %.17g --shutter %.17g --spp 64 --seed 3 --aov coverage -q",
                 bin, scp, in.traj_break, image, open, shutter);
        run_ok(cmd);
        free(bin);
        scene s;
        cr_assert_eq(scene_load(scp, &s, err, sizeof err), 0, "%s", err);
        traj t;
        cr_assert_eq(traj_read(in.traj_break, &t, err, sizeof err), 0, "%s", err);
        cr_assert_eq(traj_apply(&s, &t, in.traj_break, err, sizeof err), 0, "%s", err);
        traj_free(&t);
        image_io_image img;
        cr_assert_eq(image_io_read(image, &img, err, sizeof err), 0, "%s", err);
        streak_options o = streak_default_options();
        o.open = open;
        o.shutter = shutter;
        o.curve = s.camera.curve;
        o.rolling = s.camera.rolling;
        streak_report *r = analyse(&s, &img, &o, btt ? "rolling up" : "rolling down");
        for (int i = 0; i < r->pub.nballs; i++) {
            const bs_streak_ball *b = &r->pub.balls[i];
            cr_expect_neq(b->verdict, BS_VERDICT_FAIL, "ball %d: %s", b->ball, b->reason);
            if (b->ball != 9 && b->ball != 11) continue;
            cr_assert(measured_moving(b), "ball %d not measured: %s", b->ball, b->reason);
            const double dx = b->measured.centroid_px[0] - b->expected.centroid_px[0],
                         dy = b->measured.centroid_px[1] - b->expected.centroid_px[1];
            cr_log_info("rolling %s, ball %d: centroid off by (%.3f, %.3f) px; %s", btt ? "up" : "down", b->ball, dx, dy,
                        b->reason);
            cr_expect_leq(hypot(dx, dy), 0.04, "rolling %s, ball %d: centroid off by (%.3f, %.3f) px", btt ? "up" : "down",
                          b->ball, dx, dy);
            cr_expect_leq(b->error_px, 3.0 * b->uncertainty_px, "ball %d: %s", b->ball, b->reason);
            checked++;
        }
        free(r);
        image_io_free(&img);
        scene_free(&s);
        free(scp);
    }
    cr_expect_eq(checked, 4);
    inputs_close(&in);
}

/* Streaks cut by the frame: the explicit camera at 320x180 and 16 spp, 360 deg from 0.15 s, a
 * 1/60 s readout read bottom to top. Ball 13 leaves the frame's right edge and ball 0 its left
 * (both clipped, measured on what is wholly inside). Across the axis a clipped streak's place
 * cannot come from the measured centroid, which is the visible part's (profile_method): with it,
 * ball 13 failed by 1.02 +- 0.05 px (its visible centroid 1.0 px across the axis from the whole
 * streak's) and ball 0 read 0.75 px off. No ball fails, and each clipped ball measured with a
 * sigma is within 3 sigma of the prediction. */
Test(streak_scan, streaks_cut_by_the_frame_are_placed_across_the_axis_by_the_prediction)
{
    scan_inputs in = {0};
    inputs_open(&in, 0);
    char *scp = scene_variant(in.dir, in.break_text, 320, 180, "explicit", 0.0, 1.0 / 60, 1);
    char *bin = tu_program("breakshot-render");
    char image[512], cmd[4096], err[512];
    const double open = 0.15, shutter = 1.0 / 30;
    snprintf(image, sizeof image, "%s/c.exr", in.dir);
    snprintf(cmd, sizeof cmd, "%s %s --traj %s -o %s --open %.17g --shutter %.17g --spp 16 --seed 3 --aov coverage -q", bin,
             scp, in.traj_break, image, open, shutter);
    run_ok(cmd);
    free(bin);
    scene s;
    cr_assert_eq(scene_load(scp, &s, err, sizeof err), 0, "%s", err);
    traj t;
    cr_assert_eq(traj_read(in.traj_break, &t, err, sizeof err), 0, "%s", err);
    cr_assert_eq(traj_apply(&s, &t, in.traj_break, err, sizeof err), 0, "%s", err);
    traj_free(&t);
    image_io_image img;
    cr_assert_eq(image_io_read(image, &img, err, sizeof err), 0, "%s", err);
    streak_options o = streak_default_options();
    o.open = open;
    o.shutter = shutter;
    o.curve = s.camera.curve;
    o.rolling = s.camera.rolling;
    streak_report *r = analyse(&s, &img, &o, "explicit, cut by the frame");
    int clipped = 0;
    for (int i = 0; i < r->pub.nballs; i++) {
        const bs_streak_ball *b = &r->pub.balls[i];
        cr_expect_neq(b->verdict, BS_VERDICT_FAIL, "ball %d: %s", b->ball, b->reason);
        if (!(b->flags & BS_FLAG_CLIPPED) || !measured_moving(b)) continue;
        cr_log_info("ball %d (clipped): %s", b->ball, b->reason);
        cr_expect_leq(b->error_px, 3.0 * b->uncertainty_px, "ball %d: %s", b->ball, b->reason);
        clipped++;
    }
    cr_expect_geq(clipped, 2, "clipped balls measured: %d", clipped);
    free(r);
    image_io_free(&img);
    scene_free(&s);
    free(scp);
    inputs_close(&in);
}
