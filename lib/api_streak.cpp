// api_streak.cpp — the streak half of the public API (include/breakshot/breakshot.h) over
// streak/: the report in the JSON's terms, and its outputs. C++ only because the analyser's
// internals are; nothing here throws across the C boundary.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>

#include "api_internal.h"
#include "streak.h"

namespace {

// The analyser's report is the public one (streak/streak.h), so a measured report is handed
// out as it is. A report from the caller is the analyser's again once its text fields are made
// safe to read: the ball count clamped, the strings NUL-terminated, the method one of the
// analyser's names ("none" otherwise) and the signal "plate" or "coverage"; the shear, which
// the public report does not carry, is left out (zero: not applicable).
void report_in(const bs_streak_report &o, streak_report &r)
{
    memset(&r, 0, sizeof r);
    r.pub = o;
    r.pub.nballs = o.nballs < 0 ? 0 : o.nballs > STREAK_MAX_BALLS ? STREAK_MAX_BALLS : o.nballs;
    for (int i = 0; i < r.pub.nballs; i++) {
        bs_streak_ball &b = r.pub.balls[i];
        static const char *const methods[] = {"crossings", "moments", "profile", "plate_profile", "position"};
        const char *m = "none";
        for (const char *n : methods)
            if (!strncmp(b.method, n, sizeof b.method)) m = n;
        streak_set_method(&b, m);
        const bool plate = !strncmp(b.signal, "plate", sizeof b.signal);
        snprintf(b.signal, sizeof b.signal, "%s", plate ? "plate" : "coverage");
        b.reason[sizeof b.reason - 1] = 0;
    }
}

// Everything bs_measure_streaks and bs_streak_write need from the caller's objects, in the
// analyser's types; owns the copies it makes.
struct prepared {
    scene s{};
    image_io_image img{};
    image_io_image plate{};
    image_io_channel chans[BS_MAX_BALLS];
    float *planes = nullptr;
    streak_options opt{};
    ~prepared() { free(planes); }
};

bs_status prepare(const bs_scene *h, const bs_image *img, const bs_streak_def *def, prepared &p, bs_error *err)
{
    const char *name = h->s.path ? h->s.path : "scene";
    if (bs__image_check(img, name, err) != BS_OK) return BS_ERR_INPUT;
    bs_streak_def d = def ? *def : bs_streak_def_default(h);
    if (!std::isfinite(d.open) || !(d.shutter >= 0.0 && std::isfinite(d.shutter)))
        return bs__fail(err, BS_ERR_INPUT, "%s: the shutter (open %g s, %g s long) is not a finite time", name, d.open,
                        d.shutter);
    if (!(d.tolerance >= STREAK_MIN_TOLERANCE && d.tolerance <= STREAK_MAX_TOLERANCE))
        return bs__fail(err, BS_ERR_INPUT, "%s: the tolerance %g px is not a length in [%g, %g] px", name, d.tolerance,
                        STREAK_MIN_TOLERANCE, STREAK_MAX_TOLERANCE);
    if (d.nsamples < 2 || d.nsamples > STREAK_MAX_SAMPLES)
        return bs__fail(err, BS_ERR_INPUT, "%s: %d samples across the shutter: expected 2 to %d", name, d.nsamples,
                        STREAK_MAX_SAMPLES);
    if (bs__posed_scene(h, d.traj, &p.s, err) != 0) return err ? err->status : BS_ERR_INPUT;
    for (int k = 0; k < img->ncov; k++)
        if (scene_find_ball(&p.s, img->cov_ball[k]) < 0)
            return bs__fail(err, BS_ERR_INPUT, "channel 'cov.%d' names a ball the scene does not have", img->cov_ball[k]);
    if (bs__to_image_io(img, 1, &p.img, p.chans, &p.planes) != 0)
        return bs__fail(err, BS_ERR_NOMEM, "%s: out of memory", name);
    p.opt = streak_default_options();
    p.opt.open = d.open;
    p.opt.shutter = d.shutter;
    p.opt.tolerance = d.tolerance;
    p.opt.nsamples = d.nsamples;
    if (!(d.readout >= 0.0 && d.readout <= 1.0))
        return bs__fail(err, BS_ERR_INPUT, "%s: the rolling shutter readout %g s is not a time in [0, 1] s", name,
                        d.readout);
    p.opt.curve = p.s.camera.curve;
    if (d.box_shutter) p.opt.curve.kind = BS_SHUTTER_BOX;
    p.opt.rolling = p.s.camera.rolling;
    p.opt.rolling.readout = d.readout;
    if (d.plate) {
        if (!d.plate->rgb || d.plate->width != img->width || d.plate->height != img->height)
            return bs__fail(err, BS_ERR_INPUT, "the plate is %dx%d but the image is %dx%d", d.plate->width,
                            d.plate->height, img->width, img->height);
        p.plate.width = d.plate->width;
        p.plate.height = d.plate->height;
        p.plate.rgb = d.plate->rgb;
        p.plate.lossy = d.plate->lossy != 0;
        p.opt.plate = &p.plate;
    }
    return BS_OK;
}

} // namespace

extern "C" {

BS_API bs_streak_def bs_streak_def_default(const bs_scene *h)
{
    streak_options o = streak_default_options();
    bs_streak_def d;
    memset(&d, 0, sizeof d);
    if (!h) return d; // no scene: all zero (bs_measure_streaks refuses its tolerance)
    d.open = h->s.camera.shutter_open;
    d.shutter = h->s.camera.shutter;
    d.tolerance = o.tolerance;
    d.nsamples = o.nsamples;
    d.box_shutter = 0;
    d.readout = h->s.camera.rolling.readout;
    return d;
}

BS_API const char *bs_verdict_name(bs_verdict v) { return streak_verdict_name(v); }

BS_API const char *bs_streak_flag_name(unsigned bit) { return streak_flag_name(bit); }

BS_API bs_status bs_measure_streaks(const bs_scene *h, const bs_image *img, const bs_streak_def *def,
                                    bs_streak_report *rep, bs_error *err)
{
    BS_NEED(rep, "bs_measure_streaks", "rep");
    memset(rep, 0, sizeof *rep);
    BS_NEED(h, "bs_measure_streaks", "the scene");
    try {
        prepared p;
        bs_status st = prepare(h, img, def, p, err);
        if (st != BS_OK) return st;
        std::unique_ptr<streak_report> r(new streak_report);
        char msg[BS_ERROR_MAX] = "";
        int rc = streak_analyse(&p.s, &p.img, &p.opt, r.get(), msg, sizeof msg);
        if (rc != 0) return bs__fail_code(err, rc, msg);
        *rep = r->pub;
        return bs__ok(err);
    } catch (const std::bad_alloc &) {
        return bs__fail(err, BS_ERR_NOMEM, "out of memory measuring the streaks");
    } catch (const std::exception &e) {
        return bs__fail(err, BS_ERR_INPUT, "measuring the streaks: %s", e.what());
    }
}

static size_t give_text(char *text, char *buf, size_t cap)
{
    if (!text) return 0;
    size_t n = strlen(text);
    if (buf && cap) snprintf(buf, cap, "%s", text);
    free(text);
    return n;
}

BS_API size_t bs_streak_report_json(const bs_streak_report *rep, const char *image_name, const char *scene_name,
                                    char *buf, size_t cap)
{
    if (!rep) return 0;
    try {
        std::unique_ptr<streak_report> r(new streak_report);
        report_in(*rep, *r);
        return give_text(streak_format_json(r.get(), image_name, scene_name), buf, cap);
    } catch (...) {
        return 0;
    }
}

BS_API size_t bs_streak_report_csv(const bs_streak_report *rep, char *buf, size_t cap)
{
    if (!rep) return 0;
    try {
        std::unique_ptr<streak_report> r(new streak_report);
        report_in(*rep, *r);
        return give_text(streak_format_csv(r.get()), buf, cap);
    } catch (...) {
        return 0;
    }
}

BS_API size_t bs_streak_report_table(const bs_streak_report *rep, char *buf, size_t cap)
{
    if (!rep) return 0;
    try {
        std::unique_ptr<streak_report> r(new streak_report);
        report_in(*rep, *r);
        char *text = nullptr;
        size_t len = 0;
        FILE *f = open_memstream(&text, &len);
        if (!f) return 0;
        streak_print_table(f, r.get());
        if (fclose(f) != 0) {
            free(text);
            return 0;
        }
        return give_text(text, buf, cap);
    } catch (...) {
        return 0;
    }
}

BS_API bs_status bs_streak_write(const bs_scene *h, const bs_image *img, const bs_streak_def *def,
                                 const bs_streak_report *rep, const bs_streak_outputs *out, bs_error *err)
{
    if (!out) return bs__ok(err);
    BS_NEED(h, "bs_streak_write", "the scene");
    BS_NEED(rep, "bs_streak_write", "rep");
    try {
        prepared p;
        bs_status st = prepare(h, img, def, p, err);
        if (st != BS_OK) return st;
        std::unique_ptr<streak_report> r(new streak_report);
        report_in(*rep, *r);
        char msg[BS_ERROR_MAX] = "";
        int rc = streak_write_outputs(out->json_path, out->csv_path, out->overlay_path, &p.s, &p.img, &p.opt, r.get(),
                                      out->image_name, out->scene_name, msg, sizeof msg);
        return rc ? bs__fail_code(err, rc, msg) : bs__ok(err);
    } catch (const std::bad_alloc &) {
        return bs__fail(err, BS_ERR_NOMEM, "out of memory writing the streak report");
    } catch (const std::exception &e) {
        return bs__fail(err, BS_ERR_IO, "writing the streak report: %s", e.what());
    }
}

} // extern "C"
