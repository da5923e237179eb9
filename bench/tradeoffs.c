/* bench-tradeoffs — speed against accuracy, measured side by side in one run (docs/tradeoffs.md).
 *
 * usage: bench-tradeoffs                      quick look (physics at dt 1e-3..1e-5, keyframes) for
 *                                             `make bench`; a markdown section on stdout
 *        bench-tradeoffs physics   DIR        fixed-step integrator at dt 1e-3..1e-6 against the
 *                                             event-based solution of the same break
 *        bench-tradeoffs keyframes DIR        keyframe tolerance against key count, position error
 *                                             and render time
 *        bench-tradeoffs render    DIR        samples per pixel against RMSE to a high-sample
 *                                             reference and render time, per sampler
 * Each study prints its markdown table on stdout and writes whitespace-separated data files for
 * gnuplot into DIR (tools/scripts/tradeoffs.sh draws and assembles them). Run from the top folder.
 *
 * Definitions (also in docs/tradeoffs.md):
 *  - final-position error: |p_step - p_event| of each ball at the end (both at rest), max and RMS;
 *  - missed / extra collisions: per unordered ball pair (and per ball and cushion segment), the
 *    events the event integrator has that the step one lacks, and the other way round;
 *  - keyframe position error: the largest distance between the linearly interpolated keys and the
 *    exact closed-form centre, sampled every 0.1 ms over the whole break;
 *  - render RMSE: over linear RGB, against the mean of two independent references whose own noise
 *    (half their RMS difference) is subtracted in quadrature; "moving edges" are the pixels whose
 *    reference coverage of a moving ball lies strictly between 0 and 1, "static edges" those of a
 *    ball at rest (and no moving ball).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "studies.h"

#define BREAK_SCENE "scenes/studies-break.yaml"
#define SEED_SCENE "scenes/seed-motion-blur.yaml"
#define CUT_SCENE "scenes/studies-cut.yaml"

static FILE *open_dat(const char *dir, const char *name)
{
    if (!dir) return NULL;
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (!f) {
        perror(path);
        exit(1);
    }
    return f;
}

/* ---- (a) physics ----------------------------------------------------------------------------- */

typedef struct {
    int type, a, b, n;
} ev_key;

/* Count events of the kinds that are contacts (ball, cushion, point, pocket) per (type, a, b). */
static int contact_counts(sim_world *w, ev_key *out, int cap)
{
    long n = 0;
    const bs_event *ev = sim_events(w, &n);
    int m = 0;
    for (long i = 0; i < n; i++) {
        int t = (int)ev[i].type;
        if (t != BS_EVENT_BALL && t != BS_EVENT_CUSHION && t != BS_EVENT_POINT && t != BS_EVENT_POCKET) continue;
        int a = ev[i].a, b = ev[i].b;
        if (t == BS_EVENT_BALL && a > b) {
            int x = a;
            a = b;
            b = x;
        }
        int k = 0;
        while (k < m && !(out[k].type == t && out[k].a == a && out[k].b == b)) k++;
        if (k == m) {
            if (m == cap) continue;
            out[m++] = (ev_key){t, a, b, 0};
        }
        out[k].n++;
    }
    return m;
}

/* A contact as compared: type (a point counts as a cushion), and the balls (a <= b for a pair;
 * b left out for a cushion). */
typedef struct {
    int type, a, b;
} contact_id;

static contact_id contact_of(const bs_event *e)
{
    contact_id c = {(int)e->type == BS_EVENT_POINT ? BS_EVENT_CUSHION : (int)e->type, e->a, e->b};
    if (c.type == BS_EVENT_BALL && c.a > c.b) {
        int t = c.a;
        c.a = c.b;
        c.b = t;
    }
    if (c.type == BS_EVENT_CUSHION) c.b = 0;
    return c;
}

static int contact_cmp(const void *p, const void *q)
{
    const contact_id *a = p, *b = q;
    if (a->type != b->type) return a->type < b->type ? -1 : 1;
    if (a->a != b->a) return a->a < b->a ? -1 : 1;
    return (a->b > b->b) - (a->b < b->b);
}

/* The next instant's contacts from e[*i]: every contact within SAME_INSTANT of the first (one
 * instant but for rounding: the event run may order mirror-image contacts 1e-10 s apart that
 * the step run finds at one instant), sorted; returns their number (at most cap). */
#define SAME_INSTANT 1e-8
static int next_instant(const bs_event *e, long n, long *i, contact_id *out, int cap, double *t)
{
    while (*i < n && e[*i].type > BS_EVENT_POCKET) (*i)++;
    if (*i >= n) return 0;
    *t = e[*i].t;
    int k = 0;
    while (*i < n && e[*i].t <= *t + SAME_INSTANT) {
        if (e[*i].type <= BS_EVENT_POCKET && k < cap) out[k++] = contact_of(&e[*i]);
        (*i)++;
    }
    qsort(out, (size_t)k, sizeof *out, contact_cmp);
    return k;
}

/* The time (in the reference) of the first instant whose contacts differ, or -1 if none do. */
static double first_divergence(sim_world *ref, sim_world *x)
{
    long nr = 0, nx = 0;
    const bs_event *er = sim_events(ref, &nr), *ex = sim_events(x, &nx);
    long i = 0, j = 0;
    contact_id cr[64], cx[64];
    for (;;) {
        double tr = -1.0, tx = -1.0;
        int kr = next_instant(er, nr, &i, cr, 64, &tr), kx = next_instant(ex, nx, &j, cx, 64, &tx);
        if (kr == 0 && kx == 0) return -1.0;
        if (kr != kx) return kr ? tr : tx;
        for (int k = 0; k < kr; k++)
            if (contact_cmp(&cr[k], &cx[k]) != 0) return tr;
    }
}

/* missed: in ref but not in x; extra: in x but not in ref (by type, a, b, counted) */
static void compare_contacts(const ev_key *ref, int nr, const ev_key *x, int nx, int type, long *missed, long *extra)
{
    *missed = *extra = 0;
    for (int i = 0; i < nr; i++) {
        if (ref[i].type != type) continue;
        int have = 0;
        for (int j = 0; j < nx; j++)
            if (x[j].type == type && x[j].a == ref[i].a && x[j].b == ref[i].b) have = x[j].n;
        if (have < ref[i].n) *missed += ref[i].n - have;
    }
    for (int j = 0; j < nx; j++) {
        if (x[j].type != type) continue;
        int have = 0;
        for (int i = 0; i < nr; i++)
            if (ref[i].type == type && ref[i].a == x[j].a && ref[i].b == x[j].b) have = ref[i].n;
        if (have < x[j].n) *extra += x[j].n - have;
    }
}

static void study_physics(const char *dir, int ndt, const char *path, const char *tag, const char *what)
{
    static const double dts[4] = {1e-3, 1e-4, 1e-5, 1e-6};
    scene s;
    st_load(path, &s);
    double until = s.sim.until;
    /* the event solution, timed as the median of several runs */
    double te[15];
    sim_world *ref = NULL;
    for (int r = 0; r < 15; r++) {
        double a = st_now();
        sim_world *w = st_simulate(&s, SIM_INTEGRATOR_EVENT, 0, until, 0);
        te[r] = st_now() - a;
        if (!ref) ref = w;
        else sim_destroy(w);
    }
    double t_event = st_median(te, 15);
    enum { CAP = 512 };
    ev_key *er = malloc(CAP * sizeof *er), *ex = malloc(CAP * sizeof *ex);
    int nr = contact_counts(ref, er, CAP);
    sim_stats rs = sim_get_stats(ref);
    char name[128];
    snprintf(name, sizeof name, "physics-%s.dat", tag);
    FILE *f = open_dat(dir, name);
    if (f)
        fprintf(f, "# dt_s wall_s max_err_m rms_err_m missed_ball extra_ball missed_cushion extra_cushion "
                   "pocket_mismatch collisions first_divergence_s\n");
    printf("`%s` (%s, simulated to %g s): the fixed-step integrator (`--integrator step --dt`) against the\n"
           "event-based solution:\n\n",
           path, what, until);
    printf("| integrator | wall time | ball–ball collisions | missed / extra ball–ball | missed / extra cushion | "
           "balls pocketed differently | first differing contact | final position error, max | RMS |\n");
    printf("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    printf("| event-based | %.3f ms | %ld | — | — | — | — | — | — |\n", 1e3 * t_event, rs.collisions);
    for (int k = 0; k < ndt; k++) {
        double a = st_now();
        sim_world *w = st_simulate(&s, SIM_INTEGRATOR_STEP, dts[k], until, 0);
        double t = st_now() - a;
        int nx = contact_counts(w, ex, CAP);
        long mb, xb, mc, xc, mp, xp;
        compare_contacts(er, nr, ex, nx, BS_EVENT_BALL, &mb, &xb);
        compare_contacts(er, nr, ex, nx, BS_EVENT_CUSHION, &mc, &xc);
        long mv, xv;
        compare_contacts(er, nr, ex, nx, BS_EVENT_POINT, &mv, &xv);
        mc += mv;
        xc += xv;
        compare_contacts(er, nr, ex, nx, BS_EVENT_POCKET, &mp, &xp);
        double emax = 0, esum = 0;
        int np = 0, pocket_diff = 0;
        for (int i = 0; i < sim_ball_count(w); i++) {
            sim_ball_info bs = sim_ball(w, i), be = sim_ball(ref, i);
            if ((bs.state == BS_STATE_POCKETED) != (be.state == BS_STATE_POCKETED) || bs.pocket != be.pocket) {
                pocket_diff++;
                continue;
            }
            if (be.state == BS_STATE_POCKETED) continue;
            double e = v3_len(v3_sub(bs.p, be.p));
            emax = fmax(emax, e);
            esum += e * e;
            np++;
        }
        double erms = np ? sqrt(esum / np) : 0;
        sim_stats ss = sim_get_stats(w);
        double div = first_divergence(ref, w);
        char divs[32];
        if (div < 0) snprintf(divs, sizeof divs, "none");
        else snprintf(divs, sizeof divs, "at %.3f s", div);
        printf("| step, dt = %g s | %.3f s | %ld | %ld / %ld | %ld / %ld | %d | %s | %.3g m | %.3g m |\n", dts[k], t,
               ss.collisions, mb, xb, mc, xc, pocket_diff, divs, emax, erms);
        if (f)
            fprintf(f, "%g %.6g %.6g %.6g %ld %ld %ld %ld %d %ld %.6g\n", dts[k], t, emax, erms, mb, xb, mc, xc,
                    pocket_diff, ss.collisions, div);
        fflush(stdout);
        sim_destroy(w);
    }
    if (f) {
        fprintf(f, "# event-based: wall_s %.6g collisions %ld\n", t_event, rs.collisions);
        fclose(f);
        snprintf(name, sizeof name, "physics-%s-event.dat", tag);
        FILE *g = open_dat(dir, name);
        fprintf(g, "%.6g %ld\n", t_event, rs.collisions);
        fclose(g);
    }
    printf("\nFinal-position errors leave out balls pocketed in one run and not in the other (counted in\n"
           "their own column).\n");
    free(er);
    free(ex);
    sim_destroy(ref);
    scene_free(&s);
}

/* ---- (b) keyframes ---------------------------------------------------------------------------- */

static void study_keyframes(const char *dir, int render)
{
    static const double tols[6] = {1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7};
    const int ntol = 6;
    scene s;
    st_load(BREAK_SCENE, &s);
    double until = s.sim.until;
    /* the exact centres, from one world advanced by events to each sample time */
    sim_world *probe = st_simulate(&s, SIM_INTEGRATOR_EVENT, 0, until, 0);
    double t_end = 0; /* last key time of any ball: everything rests after it */
    for (int i = 0; i < sim_ball_count(probe); i++) {
        long n;
        const scene_key *k = sim_keys(probe, i, &n);
        t_end = fmax(t_end, k[n - 1].t);
    }
    sim_destroy(probe);
    const double dts = 1e-4;
    long ns = (long)ceil((t_end - s.shot.t) / dts) + 1;
    int nb = s.nballs;
    vec3 *exact = malloc((size_t)ns * (size_t)nb * sizeof *exact);
    {
        sim_ball_def balls[SCENE_MAX_BALLS];
        sim_world_def def;
        char err[512];
        if (sim_def_from_scene(&s, &def, balls, err, sizeof err) != SIM_OK) {
            fprintf(stderr, "%s\n", err);
            exit(2);
        }
        def.record_keys = 0;
        def.record_events = 0;
        sim_world *w = sim_create(&def, err, sizeof err);
        sim_run(w, s.shot.t);
        if (sim_strike(w, scene_find_ball(&s, s.shot.ball), s.shot.speed, s.shot.aim, s.shot.side, s.shot.follow,
                       s.shot.elevation, err, sizeof err) != SIM_OK) {
            fprintf(stderr, "%s\n", err);
            exit(2);
        }
        for (long j = 0; j < ns; j++) {
            sim_run(w, s.shot.t + (double)j * dts);
            for (int i = 0; i < nb; i++) exact[(size_t)j * (size_t)nb + (size_t)i] = sim_ball(w, i).p;
        }
        sim_destroy(w);
    }
    /* a render whose exposure spans much of the break, so that many keys fall in the shutter */
    render_opts ro = render_default_opts(&s);
    ro.width = 240;
    ro.height = 150;
    ro.spp = 16;
    ro.open = s.shot.t;
    ro.shutter = 1.0;
    render_image ref_img = {0};
    double *rt = malloc(sizeof(double) * (size_t)ntol);
    double *rmse = malloc(sizeof(double) * (size_t)ntol);
    long *nkeys = malloc(sizeof(long) * (size_t)ntol);
    double *emax = malloc(sizeof(double) * (size_t)ntol);
    double *tsim = malloc(sizeof(double) * (size_t)ntol);
    scene *posed = malloc(sizeof(scene) * (size_t)ntol);
    for (int k = 0; k < ntol; k++) {
        st_load(BREAK_SCENE, &posed[k]);
        double ts[5];
        sim_world *w = NULL;
        for (int r = 0; r < 5; r++) {
            double a = st_now();
            sim_world *x = st_simulate(&s, SIM_INTEGRATOR_EVENT, 0, until, tols[k]);
            ts[r] = st_now() - a;
            if (!w) w = x;
            else sim_destroy(x);
        }
        tsim[k] = st_median(ts, 5);
        st_pose_from(&posed[k], w);
        nkeys[k] = 0;
        for (int i = 0; i < nb; i++) nkeys[k] += posed[k].balls[i].nkeys;
        double e = 0;
        for (long j = 0; j < ns; j++)
            for (int i = 0; i < nb; i++) {
                vec3 p;
                quat q;
                scene_ball_pose(&posed[k].balls[i], s.shot.t + (double)j * dts, &p, &q);
                e = fmax(e, v3_len(v3_sub(p, exact[(size_t)j * (size_t)nb + (size_t)i])));
            }
        emax[k] = e;
        sim_destroy(w);
    }
    if (render) {
        /* render times: interleaved runs, median; image error against the finest tolerance */
        const int runs = 3;
        double *t = malloc(sizeof(double) * (size_t)(ntol * runs));
        for (int r = 0; r < runs; r++)
            for (int k = ntol - 1; k >= 0; k--) {
                render_image img;
                t[k * runs + r] = st_render(&posed[k], &ro, &img);
                if (r == 0 && k == ntol - 1) ref_img = img;
                else if (r == 0) {
                    double acc = 0;
                    size_t n = 3 * (size_t)img.width * (size_t)img.height;
                    for (size_t p = 0; p < n; p++) {
                        double d = (double)img.rgb[p] - (double)ref_img.rgb[p];
                        acc += d * d;
                    }
                    rmse[k] = sqrt(acc / (double)n);
                    render_image_free(&img);
                } else render_image_free(&img);
            }
        rmse[ntol - 1] = 0;
        for (int k = 0; k < ntol; k++) rt[k] = st_median(t + k * runs, runs);
        free(t);
        render_image_free(&ref_img);
    }
    FILE *f = open_dat(dir, "keyframes.dat");
    if (f) fprintf(f, "# tolerance_m keys max_err_m sim_wall_s render_wall_s image_rmse\n");
    printf("The break of `%s`, keyframe tolerance (`--keyframe-tolerance`) against the keys written and the\n"
           "largest distance of the interpolated centre from the exact one (sampled every %g ms over the\n"
           "%.2f s the balls move)%s:\n\n",
           BREAK_SCENE, dts * 1e3, t_end - s.shot.t,
           render ? "; render time of a 1 s exposure of the break (240x150, 16 spp, median of 3 interleaved runs)"
                    " and its RMS difference from the render at the finest tolerance"
                  : "");
    printf("| tolerance | keys | max position error | simulation time%s |\n| ---: | ---: | ---: | ---: |%s\n",
           render ? " | render time | image RMSE to finest" : "", render ? " ---: | ---: |" : "");
    for (int k = 0; k < ntol; k++) {
        printf("| %g m | %ld | %.3g m | %.2f ms", tols[k], nkeys[k], emax[k], 1e3 * tsim[k]);
        if (render) printf(" | %.3f s | %.2g", rt[k], rmse[k]);
        printf(" |\n");
        if (f)
            fprintf(f, "%g %ld %.6g %.6g %.6g %.6g\n", tols[k], nkeys[k], emax[k], tsim[k], render ? rt[k] : 0.0,
                    render ? rmse[k] : 0.0);
    }
    if (f) fclose(f);
    for (int k = 0; k < ntol; k++) scene_free(&posed[k]);
    free(posed);
    free(rt);
    free(rmse);
    free(nkeys);
    free(emax);
    free(tsim);
    free(exact);
    scene_free(&s);
}

/* ---- (c) rendering ---------------------------------------------------------------------------- */

typedef struct {
    const char *name;
    bs_sampler kind;
} sampler_def;

#define SAMPLER_DEF_(c, n, name) {name, c},
static const sampler_def samplers[] = {RENDER_SAMPLERS(SAMPLER_DEF_)};
#define NSAMPLERS ((int)(sizeof samplers / sizeof samplers[0]))

static void study_render(const char *dir)
{
    static const int spps[] = {1, 4, 16, 64, 144, 256, 1024};
    const int nspp = (int)(sizeof spps / sizeof spps[0]);
    const int W = 180, H = 120, REF_SPP = 4096;
    scene s;
    st_load(SEED_SCENE, &s);
    render_opts o = render_default_opts(&s);
    o.width = W;
    o.height = H;
    o.coverage = 1;
    /* two independent references; their mean is the reference, half their difference its noise */
    render_image r1, r2;
    o.spp = REF_SPP;
    o.seed = 1000001;
    double tref = st_render(&s, &o, &r1);
    o.seed = 1000002;
    tref += st_render(&s, &o, &r2);
    size_t npix = (size_t)W * (size_t)H;
    float *ref = malloc(3 * npix * sizeof *ref);
    unsigned char *mask = calloc(npix, 1); /* 1 moving edge, 2 static edge */
    int moving[SCENE_MAX_BALLS] = {0};
    for (int b = 0; b < s.nballs; b++) {
        const scene_ball *sb = &s.balls[b];
        for (int k = 1; k < sb->nkeys; k++)
            if (sb->keys[k].t > o.open && sb->keys[k - 1].t < o.open + o.shutter) moving[b] = 1;
    }
    for (size_t p = 0; p < npix; p++) {
        for (size_t c = 0; c < 3; c++) ref[3 * p + c] = 0.5f * (r1.rgb[3 * p + c] + r2.rgb[3 * p + c]);
        for (int b = 0; b < r1.ncov; b++) {
            double a = 0.5 * ((double)r1.cov[p * (size_t)r1.ncov + (size_t)b] + (double)r2.cov[p * (size_t)r1.ncov + (size_t)b]);
            if (a > 0.0 && a < 1.0) {
                if (moving[b]) mask[p] = 1;
                else if (!mask[p]) mask[p] = 2;
            }
        }
    }
    /* the reference's own noise per region: RMS(r1 - r2) / 2 */
    double rn[3] = {0, 0, 0};
    long cnt[3] = {0, 0, 0};
    for (size_t p = 0; p < npix; p++)
        for (size_t c = 0; c < 3; c++) {
            double d = (double)r1.rgb[3 * p + c] - (double)r2.rgb[3 * p + c];
            rn[0] += d * d;
            cnt[0]++;
            if (mask[p]) {
                rn[mask[p]] += d * d;
                cnt[mask[p]]++;
            }
        }
    for (int m = 0; m < 3; m++) rn[m] = cnt[m] ? 0.5 * sqrt(rn[m] / (double)cnt[m]) : 0;
    double covnoise = 0;
    {
        double a = 0;
        long c = 0;
        for (size_t p = 0; p < npix; p++) {
            if (mask[p] != 1) continue;
            for (int b = 0; b < r1.ncov; b++) {
                if (!moving[b]) continue;
                size_t q = p * (size_t)r1.ncov + (size_t)b;
                double d = (double)r1.cov[q] - (double)r2.cov[q];
                a += d * d;
                c++;
            }
        }
        covnoise = c ? 0.5 * sqrt(a / (double)c) : 0;
    }
    printf("`%s` at %dx%d (shutter %g s): RMSE of linear RGB against a reference of 2 x %d spp\n"
           "(reference noise %.2g overall, %.2g on moving edges, subtracted in quadrature; %.1f s to render).\n"
           "Moving edges: %ld pixels whose reference coverage of a moving ball is strictly between 0 and 1;\n"
           "static edges: %ld pixels on the rim of a ball at rest. The last column is the RMSE of the moving\n"
           "balls' coverage (the fraction of a pixel's samples whose ray hits the ball, an integral over x, y\n"
           "and t alone, free of the shading noise of the light and reflection samples) on moving edges.\n"
           "Render times are medians of 3 runs, the samplers interleaved.\n\n",
           SEED_SCENE, W, H, o.shutter, REF_SPP, rn[0], rn[1], tref, cnt[1] / 3, cnt[2] / 3);
    printf("| sampler | spp | render time | RMSE overall | RMSE moving edges | RMSE static edges | coverage RMSE, moving edges |\n"
           "| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    double errs[8][16][4];
    /* render times first, every sampler interleaved at each spp (medians of 3), so that the load of
     * the shared machine hits them alike */
    double times[8][16];
    for (int k = 0; k < nspp; k++) {
        double ts[8][3];
        for (int r = 0; r < 3; r++)
            for (int sm = 0; sm < NSAMPLERS; sm++) {
                o.spp = spps[k];
                o.sampler = samplers[sm].kind;
                o.seed = 7;
                ts[sm][r] = st_render(&s, &o, NULL);
            }
        for (int sm = 0; sm < NSAMPLERS; sm++) times[sm][k] = st_median(ts[sm], 3);
    }
    for (int sm = 0; sm < NSAMPLERS; sm++) {
        char name[64];
        snprintf(name, sizeof name, "render-%s.dat", samplers[sm].name);
        FILE *f = open_dat(dir, name);
        if (f) fprintf(f, "# spp wall_s rmse_all rmse_moving rmse_static coverage_rmse_moving\n");
        for (int k = 0; k < nspp; k++) {
            o.spp = spps[k];
            o.sampler = samplers[sm].kind;
            o.seed = 7;
            render_image img;
            st_render(&s, &o, &img);
            double t = times[sm][k];
            double acc[3] = {0, 0, 0};
            for (size_t p = 0; p < npix; p++)
                for (size_t c = 0; c < 3; c++) {
                    double d = (double)img.rgb[3 * p + c] - (double)ref[3 * p + c];
                    acc[0] += d * d;
                    if (mask[p]) acc[mask[p]] += d * d;
                }
            double e[4];
            for (int m = 0; m < 3; m++) {
                double v = cnt[m] ? acc[m] / (double)cnt[m] - rn[m] * rn[m] : 0;
                e[m] = sqrt(v > 0 ? v : 0);
            }
            /* coverage of the moving balls on moving edges, against the mean reference coverage */
            double ca = 0;
            long cn = 0;
            for (size_t p = 0; p < npix; p++) {
                if (mask[p] != 1) continue;
                for (int b = 0; b < img.ncov; b++) {
                    if (!moving[b]) continue;
                    size_t q = p * (size_t)img.ncov + (size_t)b;
                    double rc = 0.5 * ((double)r1.cov[q] + (double)r2.cov[q]);
                    double d = (double)img.cov[q] - rc;
                    ca += d * d;
                    cn++;
                }
            }
            double cv = cn ? ca / (double)cn - covnoise * covnoise : 0;
            e[3] = sqrt(cv > 0 ? cv : 0);
            for (int m = 0; m < 4; m++) errs[sm][k][m] = e[m];
            printf("| %s | %d | %.3f s | %.4g | %.4g | %.4g | %.4g |\n", samplers[sm].name, spps[k], t, e[0], e[1], e[2],
                   e[3]);
            if (f) fprintf(f, "%d %.6g %.6g %.6g %.6g %.6g\n", spps[k], t, e[0], e[1], e[2], e[3]);
            fflush(stdout);
            render_image_free(&img);
        }
        if (f) fclose(f);
    }
    for (int sm = 1; sm < NSAMPLERS; sm++) {
        printf("\nError of %s relative to stratified at the same spp (below 1: %s is better):\n\n", samplers[sm].name,
               samplers[sm].name);
        printf("| spp | overall | moving edges | static edges | coverage on moving edges |\n"
               "| ---: | ---: | ---: | ---: | ---: |\n");
        for (int k = 0; k < nspp; k++) {
            printf("| %d |", spps[k]);
            for (int m = 0; m < 4; m++)
                printf(" %.2f |", errs[0][k][m] > 0 ? errs[sm][k][m] / errs[0][k][m] : (double)NAN);
            printf("\n");
        }
    }
    free(ref);
    free(mask);
    render_image_free(&r1);
    render_image_free(&r2);
    scene_free(&s);
}

int main(int argc, char **argv)
{
    st_standard_options(argc, argv, "bench-tradeoffs",
                        "[physics|keyframes|render DIR]\nSpeed against accuracy studies (make tradeoffs runs them); markdown on stdout. Run from the top\nfolder.\n");
    if (argc == 1) {
        printf("Quick look (`make tradeoffs` writes the full study to docs/tradeoffs.md).\n\n");
        study_physics(NULL, 3, CUT_SCENE, "cut", "a cut shot at 3 m/s, two balls");
        printf("\n");
        study_physics(NULL, 3, BREAK_SCENE, "break", "the break: 15-ball frozen rack, cue ball at 11 m/s");
        printf("\n");
        study_keyframes(NULL, 0);
        return 0;
    }
    if (argc != 3) {
        fprintf(stderr, "usage: bench-tradeoffs [physics|keyframes|render DIR]\n");
        return 2;
    }
    mkdir(argv[2], 0777);
    if (!strcmp(argv[1], "physics")) {
        study_physics(argv[2], 4, CUT_SCENE, "cut", "a cut shot at 3 m/s, two balls");
        printf("\n");
        study_physics(argv[2], 4, BREAK_SCENE, "break", "the break: 15-ball frozen rack, cue ball at 11 m/s");
    }
    else if (!strcmp(argv[1], "keyframes")) study_keyframes(argv[2], 1);
    else if (!strcmp(argv[1], "render")) study_render(argv[2]);
    else {
        fprintf(stderr, "bench-tradeoffs: unknown study '%s'\n", argv[1]);
        return 2;
    }
    return 0;
}
