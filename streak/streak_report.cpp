/* streak_report.cpp — the analyser's outputs: JSON report, CSV rows, a text table and the
 * overlay picture. Every file is written atomically (common/fileio.h; the overlay through
 * common/image_io.h), so a failed run leaves no partial output.
 */
#include "streak.h"
#include "streak_measure.h" /* coverage_copy */

#include <algorithm>
#include <cmath>
#include <memory>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

extern "C" {
#include "fileio.h"
#include "status.h"
}

namespace {

std::vector<std::string> flag_list(unsigned flags)
{
    std::vector<std::string> v;
    for (unsigned b = 1; b; b <<= 1)
        if ((flags & b) && streak_flag_name(b)) v.push_back(streak_flag_name(b));
    return v;
}

/* The JSON report is written by this small emitter, not by a JSON library: it only appends to
 * one std::string, so running out of memory anywhere (std::bad_alloc) leaves nothing behind,
 * where nlohmann::json leaked and could abort (found by the fault-injection sweep). Layout: two
 * spaces of indent, keys in the order written, "[]" / "{}" when empty; numbers in the shortest
 * form that reads back to the same double, non-finite ones as null; strings escaped as RFC 8259
 * asks, bytes that are not UTF-8 replaced by U+FFFD. */
class json_out {
  public:
    std::string text;

    void begin_object(const char *k = nullptr) { open(k, '{'); }
    void end_object() { close('}'); }
    void begin_array(const char *k = nullptr) { open(k, '['); }
    void end_array() { close(']'); }
    void num(const char *k, double v) { item(k), put_num(v); }
    void num(double v) { num(nullptr, v); }
    void integer(const char *k, long v) { item(k), text += std::to_string(v); }
    void str(const char *k, const char *v) { item(k), put_str(v ? v : ""); }
    void str(const char *v) { str(nullptr, v); }
    void pt(const char *k, const double p[2])
    {
        begin_array(k);
        num(p[0]);
        num(p[1]);
        end_array();
    }
    void nums(const char *k, const double *v, int n)
    {
        begin_array(k);
        for (int i = 0; i < n; i++) num(v[i]);
        end_array();
    }

  private:
    std::vector<int> count_; // items written at each open level

    void item(const char *k)
    {
        if (!count_.empty()) {
            if (count_.back()++ > 0) text += ',';
            text += '\n';
            text.append(2 * count_.size(), ' ');
        }
        if (k) {
            put_str(k);
            text += ": ";
        }
    }
    void open(const char *k, char c)
    {
        item(k);
        text += c;
        count_.push_back(0);
    }
    void close(char c)
    {
        const int n = count_.back();
        count_.pop_back();
        if (n > 0) {
            text += '\n';
            text.append(2 * count_.size(), ' ');
        }
        text += c;
    }
    void put_num(double v)
    {
        if (!std::isfinite(v)) {
            text += "null";
            return;
        }
        char b[32];
        for (int p = 1; p <= 17; p++) { // the shortest that reads back exactly
            snprintf(b, sizeof b, "%.*g", p, v);
            if (strtod(b, nullptr) == v) break;
        }
        text += b;
    }
    void put_str(const char *s)
    {
        text += '"';
        for (const unsigned char *u = reinterpret_cast<const unsigned char *>(s); *u;) {
            const unsigned c = *u;
            int len = c < 0x80 ? 1 : (c & 0xE0) == 0xC0 && c >= 0xC2 ? 2 : (c & 0xF0) == 0xE0 ? 3 : (c & 0xF8) == 0xF0 && c <= 0xF4 ? 4 : 0;
            bool ok = len > 0;
            for (int i = 1; ok && i < len; i++) ok = (u[i] & 0xC0) == 0x80;
            if (ok && len == 3) ok = !(c == 0xE0 && u[1] < 0xA0) && !(c == 0xED && u[1] >= 0xA0); // overlong, surrogate
            if (ok && len == 4) ok = !(c == 0xF0 && u[1] < 0x90) && !(c == 0xF4 && u[1] >= 0x90);
            if (!ok) {
                text += "\\ufffd";
                u++;
                continue;
            }
            if (len > 1) {
                text.append(reinterpret_cast<const char *>(u), (size_t)len);
                u += len;
                continue;
            }
            switch (c) {
            case '"': text += "\\\""; break;
            case '\\': text += "\\\\"; break;
            case '\n': text += "\\n"; break;
            case '\r': text += "\\r"; break;
            case '\t': text += "\\t"; break;
            default:
                if (c < 0x20) {
                    char e[8];
                    snprintf(e, sizeof e, "\\u%04x", c);
                    text += e;
                } else {
                    text += (char)c;
                }
            }
            u++;
        }
        text += '"';
    }
};

void geom_json(json_out &j, const char *key, const bs_streak_geom &g)
{
    j.begin_object(key);
    j.pt("start_px", g.start_px);
    j.pt("end_px", g.end_px);
    j.num("length_px", g.length_px);
    j.num("area_px2", g.area_px2);
    j.pt("centroid_px", g.centroid_px);
    j.nums("cov_px2", g.cov_px2, 3);
    j.nums("bbox_px", g.bbox_px, 4);
    j.end_object();
}

/* One CSV field as RFC 4180 has it: quoted when it holds a comma, a double quote, CR or LF,
 * with every double quote doubled; otherwise as it is. */
std::string csv_field(const std::string &v)
{
    if (v.find_first_of(",\"\r\n") == std::string::npos) return v;
    std::string q = "\"";
    for (char c : v) {
        if (c == '"') q += '"';
        q += c;
    }
    return q + "\"";
}

/* Straight to path (callers write to a temporary file: streak_write_outputs). */
int write_text(const char *path, const std::string &text, char *err, size_t errlen)
{
    FILE *fp = fopen(path, "w");
    if (!fp) {
        snprintf(err, errlen, "cannot create %s: %s", path, strerror(errno));
        return ST_IO;
    }
    size_t n = fwrite(text.data(), 1, text.size(), fp);
    int bad = n != text.size() || fflush(fp) != 0;
    int e = errno;
    if (fclose(fp) != 0) bad = 1, e = errno;
    if (bad) snprintf(err, errlen, "%s", strerror(e));
    return bad ? ST_IO : 0;
}

char *dup_text(const std::string &s)
{
    char *c = static_cast<char *>(malloc(s.size() + 1));
    if (c) memcpy(c, s.c_str(), s.size() + 1);
    return c;
}

} // namespace

static std::string json_text(const streak_report *rep, const char *image_path, const char *scene_path)
{
    json_out j;
    j.begin_object();
    j.str("image", image_path);
    j.str("scene", scene_path);
    j.str("version", BREAKSHOT_VERSION);
    j.integer("width", rep->pub.width);
    j.integer("height", rep->pub.height);
    j.num("shutter_open_s", rep->pub.shutter_open_s);
    j.num("shutter_s", rep->pub.shutter_s);
    j.str("shutter_curve", shutter_curve_name(rep->pub.shutter_curve));
    j.num("readout_s", rep->pub.readout_s);
    j.num("tolerance_px", rep->pub.tolerance_px);
    j.str("status", streak_status_name(streak_report_status(rep)));
    char summary[256];
    streak_report_summary(rep, summary, sizeof summary);
    j.str("summary", summary);
    j.begin_array("balls");
    for (int i = 0; i < rep->pub.nballs; i++) {
        const bs_streak_ball &r = rep->pub.balls[i];
        j.begin_object();
        j.integer("ball", r.ball);
        j.str("verdict", streak_verdict_name(r.verdict));
        j.str("reason", r.reason);
        j.begin_array("flags");
        for (unsigned b = 1; b; b <<= 1)
            if ((r.flags & b) && streak_flag_name(b)) j.str(streak_flag_name(b));
        j.end_array();
        j.str("method", r.method);
        j.str("signal", streak_from_plate(&r) ? "plate" : "coverage");
        j.num("error_px", r.error_px);
        j.num("uncertainty_px", r.uncertainty_px);
        geom_json(j, "expected", r.expected);
        geom_json(j, "measured", r.measured);
        const double interval[2] = {r.interval_s[0], r.interval_s[1]};
        j.pt("interval_s", interval);
        j.num("visible_fraction", r.visible_fraction);
        j.pt("axis", r.axis);
        j.begin_object("methods");
        const char *names[3] = {"crossings", "moments", streak_from_plate(&r) ? "plate_profile" : "profile"};
        const bs_streak_method *ms[3] = {&r.crossings, &r.moments, &r.profile};
        for (int k = 0; k < 3; k++)
            if (ms[k]->applicable) {
                j.begin_object(names[k]);
                j.pt("start_px", ms[k]->start_px);
                j.pt("end_px", ms[k]->end_px);
                j.num("length_px", ms[k]->length_px);
                j.num("error_px", ms[k]->error_px);
                j.num("uncertainty_px", ms[k]->uncertainty_px);
                j.end_object();
            }
        j.end_object();
        const streak_ball_shear &sh = rep->shear[i];
        if (sh.fit.applicable) {
            j.begin_object("shear");
            j.num("expected_px_per_px", sh.expected);
            j.num("measured_px_per_px", sh.measured);
            j.num("error_px", sh.fit.error_px);
            j.num("uncertainty_px", sh.fit.uncertainty_px);
            j.end_object();
        }
        j.end_object();
    }
    j.end_array();
    j.end_object();
    j.text += '\n';
    return std::move(j.text);
}

extern "C" int streak_write_json(const char *path, const streak_report *rep, const char *image_path,
                                 const char *scene_path, char *err, size_t errlen)
{
    return write_text(path, json_text(rep, image_path, scene_path), err, errlen);
}

extern "C" char *streak_format_json(const streak_report *rep, const char *image_path, const char *scene_path)
{
    try {
        return dup_text(json_text(rep, image_path, scene_path));
    } catch (...) {
        return nullptr;
    }
}

static std::string csv_text(const streak_report *rep)
{
    std::string s = "ball,verdict,method,error_px,uncertainty_px,exp_start_x,exp_start_y,exp_end_x,"
                    "exp_end_y,exp_length_px,meas_start_x,meas_start_y,meas_end_x,meas_end_y,"
                    "meas_length_px,flags,reason,visible_fraction\n";
    char line[2048];
    for (int i = 0; i < rep->pub.nballs; i++) {
        const bs_streak_ball &r = rep->pub.balls[i];
        std::string fl;
        for (auto &f : flag_list(r.flags)) fl += (fl.empty() ? "" : ";") + f;
        snprintf(line, sizeof line,
                 "%d,%s,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%s,%.4f\n",
                 r.ball, streak_verdict_name(r.verdict), r.method, r.error_px,
                 r.uncertainty_px, r.expected.start_px[0], r.expected.start_px[1], r.expected.end_px[0],
                 r.expected.end_px[1], r.expected.length_px, r.measured.start_px[0], r.measured.start_px[1],
                 r.measured.end_px[0], r.measured.end_px[1], r.measured.length_px, csv_field(fl).c_str(),
                 csv_field(r.reason).c_str(), r.visible_fraction);
        s += line;
    }
    return s;
}

extern "C" int streak_write_csv(const char *path, const streak_report *rep, char *err, size_t errlen)
{
    return write_text(path, csv_text(rep), err, errlen);
}

extern "C" char *streak_format_csv(const streak_report *rep)
{
    try {
        return dup_text(csv_text(rep));
    } catch (...) {
        return nullptr;
    }
}

extern "C" void streak_print_table(void *fp, const streak_report *rep)
{
    FILE *f = (FILE *)fp;
    fprintf(f, "ball  verdict       method     expected_px  measured_px  error_px  visible  reason\n");
    for (int i = 0; i < rep->pub.nballs; i++) {
        const bs_streak_ball &r = rep->pub.balls[i];
        fprintf(f, "%4d  %-12s  %-9s  %11.2f  %11.2f  %8.3f  %7.2f  %s\n", r.ball,
                streak_verdict_name(r.verdict), r.method, r.expected.length_px,
                r.measured.length_px, r.error_px, r.visible_fraction, r.reason);
    }
    char summary[256];
    streak_report_summary(rep, summary, sizeof summary);
    fprintf(f, "summary: %s\n", summary);
}

extern "C" int streak_write_overlay(const char *path, const scene *s, const image_io_image *img,
                                    const streak_options *opt, const streak_report *rep, char *err,
                                    size_t errlen)
{
    const int Z = 2; /* drawing scale */
    const int W = img->width, H = img->height;
    cv::Mat picture(H, W, CV_8UC3);
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            const float *p = &img->rgb[3 * ((size_t)j * (size_t)W + (size_t)i)];
            for (int c = 0; c < 3; c++) { /* BGR for OpenCV drawing; darkened for contrast */
                float v = image_io_linear_to_srgb(std::min(1.0f, std::max(0.0f, p[c]))) * 0.7f;
                picture.at<cv::Vec3b>(j, i)[2 - c] = (uint8_t)std::lround(v * 255.0f);
            }
        }
    std::vector<const bs_streak_ball *> rows;
    for (int i = 0; i < rep->pub.nballs; i++)
        if (!(rep->pub.balls[i].flags & BS_FLAG_AT_REST) || rep->pub.balls[i].verdict == BS_VERDICT_FAIL)
            rows.push_back(&rep->pub.balls[i]);
    const int row_h = 40, panel = 66 + row_h * (int)rows.size() + 8;
    cv::Mat canvas(H * Z + panel, W * Z, CV_8UC3, cv::Scalar(34, 30, 28));
    cv::Mat top = canvas(cv::Rect(0, 0, W * Z, H * Z));
    cv::resize(picture, top, top.size(), 0, 0, cv::INTER_NEAREST);
    const int SH = 4; /* sub-pixel bits for drawing */
    auto P = [&](double x, double y) { return cv::Point((int)std::lround(x * Z * (1 << SH)), (int)std::lround(y * Z * (1 << SH))); };
    /* BGR: predicted in cyan; measured in the colour of the verdict */
    const cv::Scalar c_pred(255, 210, 60), c_fail(70, 70, 255), c_pass(110, 230, 110), c_inc(40, 190, 255),
        c_rest(150, 150, 150);
    auto verdict_colour = [&](const bs_streak_ball &r) {
        return r.verdict == BS_VERDICT_PASS ? c_pass : r.verdict == BS_VERDICT_FAIL ? c_fail : c_inc;
    };

    std::unique_ptr<streak_prediction> pr(new streak_prediction);
    for (int bi = 0; bi < rep->pub.nballs; bi++) {
        const bs_streak_ball &r = rep->pub.balls[bi];
        int idx = scene_find_ball(s, r.ball);
        if (idx < 0) continue;
        char e2[128];
        if (streak_predict(s, idx, opt, pr.get(), e2, sizeof e2) != 0) continue;
        bool at_rest = (r.flags & BS_FLAG_AT_REST) != 0;
        /* measured contour of the coverage (alpha > 0.05) */
        char chan[32];
        snprintf(chan, sizeof chan, "cov.%d", r.ball);
        if (const image_io_channel *cov = image_io_channel_named(img, chan)) {
            const cv::Mat a = streak_internal::coverage_copy(cov, W, H);
            /* outline of the coverage, smoothed (5x5) against sampling noise, at 40 % of its median
             * level (a long exposure spreads a ball thin: 0.05 would lose it) */
            cv::Mat sm;
            cv::blur(a, sm, cv::Size(5, 5));
            std::vector<float> v;
            for (int j = 0; j < H; j++)
                for (int i = 0; i < W; i++)
                    if (sm.at<float>(j, i) > 1e-3f) v.push_back(sm.at<float>(j, i));
            float level = 0.05f;
            if (!v.empty()) {
                std::nth_element(v.begin(), v.begin() + (long)v.size() / 2, v.end());
                level = std::clamp(0.4f * v[v.size() / 2], 0.01f, 0.05f);
            }
            cv::Mat m = sm > level, mz;
            cv::resize(m, mz, cv::Size(W * Z, H * Z), 0, 0, cv::INTER_NEAREST);
            std::vector<std::vector<cv::Point>> cs;
            cv::findContours(mz, cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
            cv::drawContours(top, cs, -1, at_rest ? c_rest : verdict_colour(r), at_rest ? 1 : 2, cv::LINE_AA);
        }
        /* predicted outlines at the two ends of the interval and the centre path */
        for (int e = 0; e < 2; e++) {
            int k = e == 0 ? 0 : pr->nsamples - 1;
            for (int kk = 0; kk < pr->nsamples; kk++)
                if ((e == 0 && pr->t[kk] >= r.interval_s[0]) || (e == 1 && pr->t[kk] <= r.interval_s[1])) {
                    k = kk;
                    if (e == 0) break;
                }
            const double *q = pr->q[k];
            double tr = q[0] + q[2], d = std::sqrt(std::max(0.0, 0.25 * (q[0] - q[2]) * (q[0] - q[2]) + q[1] * q[1]));
            double l1 = 0.5 * tr + d, l2 = 0.5 * tr - d;
            double ang = 0.5 * std::atan2(2 * q[1], q[0] - q[2]) * 180.0 / PI;
            cv::ellipse(top, P(pr->m[k][0], pr->m[k][1]),
                        cv::Size((int)std::lround(std::sqrt(l1) * Z * (1 << SH)), (int)std::lround(std::sqrt(std::max(0.0, l2)) * Z * (1 << SH))),
                        ang, 0, 360, c_pred, 1, cv::LINE_AA, SH);
            if (at_rest) break;
        }
        if (!at_rest) {
            cv::line(top, P(r.expected.start_px[0], r.expected.start_px[1]), P(r.expected.end_px[0], r.expected.end_px[1]), c_pred, 1, cv::LINE_AA, SH);
            cv::circle(top, P(r.expected.start_px[0], r.expected.start_px[1]), 3 << SH, c_pred, 1, cv::LINE_AA, SH);
            cv::circle(top, P(r.expected.end_px[0], r.expected.end_px[1]), 3 << SH, c_pred, cv::FILLED, cv::LINE_AA, SH);
            if (std::string(r.method) != "none") {
                /* measured axis through the centroid, measured start/end marks */
                double L = 0.5 * (r.measured.bbox_px[2] - r.measured.bbox_px[0] + r.measured.bbox_px[3] - r.measured.bbox_px[1]);
                const double *c = r.measured.centroid_px, *a = r.axis;
                (void)L;
                (void)c;
                (void)a;
                for (const double *x : {r.measured.start_px, r.measured.end_px})
                    cv::drawMarker(top, cv::Point((int)std::lround(x[0] * Z), (int)std::lround(x[1] * Z)), verdict_colour(r),
                                   cv::MARKER_CROSS, 13, 2, cv::LINE_AA);
            }
            if (r.crossings.applicable)
                for (int e = 0; e < 2; e++) {
                    const double *x = r.crossing_px[e], *a = r.axis;
                    double t = 8.0;
                    cv::line(top, P(x[0] - a[1] * t, x[1] + a[0] * t), P(x[0] + a[1] * t, x[1] - a[0] * t), verdict_colour(r), 1, cv::LINE_AA, SH);
                }
        }
        /* label: the ball number above the ball (at rest: small and grey) */
        double lx = at_rest ? r.expected.centroid_px[0] : r.expected.end_px[0];
        double ly = r.expected.bbox_px[1] - 4;
        std::string lab = std::to_string(r.ball);
        double fs = at_rest ? 0.45 : 0.6;
        int base;
        cv::Size ts = cv::getTextSize(lab, cv::FONT_HERSHEY_SIMPLEX, fs, at_rest ? 1 : 2, &base);
        cv::Point org((int)std::lround(lx * Z) - ts.width / 2, std::max(ts.height + 2, (int)(ly * Z)));
        org.x = std::clamp(org.x, 2, W * Z - ts.width - 2);
        cv::putText(top, lab, org, cv::FONT_HERSHEY_SIMPLEX, fs, at_rest ? c_rest : verdict_colour(r), at_rest ? 1 : 2,
                    cv::LINE_AA);
    }
    /* the panel: a summary line, then two lines per moving ball (verdict and numbers; reason) */
    const int F = cv::FONT_HERSHEY_SIMPLEX;
    auto fit_text = [&](std::string t, double scale, int width) { /* cut to width with an ellipsis */
        int base;
        while (t.size() > 4 && cv::getTextSize(t, F, scale, 1, &base).width > width) t = t.substr(0, t.size() - 4) + "...";
        return t;
    };
    int npass = 0, nfail = 0, ninc = 0, nrest = 0, nhid = 0;
    for (int i = 0; i < rep->pub.nballs; i++) {
        const bs_streak_ball &r = rep->pub.balls[i];
        if (r.verdict == BS_VERDICT_HIDDEN) nhid++;
        else if ((r.flags & BS_FLAG_AT_REST) && r.verdict != BS_VERDICT_FAIL) nrest++;
        else if (r.verdict == BS_VERDICT_PASS) npass++;
        else if (r.verdict == BS_VERDICT_FAIL) nfail++;
        else ninc++;
    }
    int y = H * Z + 26;
    char line[320];
    {
        /* the settings, and the run's outcome at the right in the colour of a verdict */
        const int st = streak_report_status(rep);
        int base;
        const char *word = st == BS_STREAK_VERIFIED ? "VERIFIED" : st == BS_STREAK_FAILED ? "FAIL" : "NOTHING VERIFIED";
        const int ww = cv::getTextSize(word, F, 0.55, 2, &base).width;
        snprintf(line, sizeof line, "shutter %.3g s from %.3g s   tolerance %.2f px", rep->pub.shutter_s, rep->pub.shutter_open_s, rep->pub.tolerance_px);
        cv::putText(canvas, fit_text(line, 0.55, W * Z - ww - 36), cv::Point(10, y), F, 0.55, cv::Scalar(235, 235, 235), 1,
                    cv::LINE_AA);
        cv::putText(canvas, word, cv::Point(W * Z - 10 - ww, y), F, 0.55,
                    st == BS_STREAK_VERIFIED ? c_pass : st == BS_STREAK_FAILED ? c_fail : c_inc, 2, cv::LINE_AA);
    }
    y += 22;
    {
        /* the counts on a line of their own */
        int x = 10;
        const struct { int n; const char *what; cv::Scalar c; } parts[] = {
            {npass, streak_verdict_name(BS_VERDICT_PASS), c_pass}, {nfail, streak_verdict_name(BS_VERDICT_FAIL), c_fail},
            {ninc, streak_verdict_name(BS_VERDICT_INCONCLUSIVE), c_inc}, {nrest, "at rest", c_rest},
            {nhid, streak_verdict_name(BS_VERDICT_HIDDEN), c_rest}};
        for (const auto &pt : parts) {
            if (pt.n == 0 && pt.what == parts[4].what) continue; /* "hidden" only when some are */
            snprintf(line, sizeof line, "%d %s", pt.n, pt.what);
            int base;
            cv::Size ts = cv::getTextSize(line, F, 0.5, 1, &base);
            cv::putText(canvas, line, cv::Point(x, y), F, 0.5, pt.c, 1, cv::LINE_AA);
            x += ts.width + 16;
        }
    }
    cv::line(canvas, cv::Point(10, y + 10), cv::Point(W * Z - 10, y + 10), cv::Scalar(80, 80, 80), 1);
    for (const bs_streak_ball *r : rows) {
        y += row_h;
        cv::Scalar vc = verdict_colour(*r);
        /* badge */
        const char *vn = r->verdict == BS_VERDICT_PASS ? "PASS" : r->verdict == BS_VERDICT_FAIL ? "FAIL"
                         : r->verdict == BS_VERDICT_HIDDEN ? "HIDDEN" : "INCONCLUSIVE";
        int base;
        cv::Size ts = cv::getTextSize(vn, F, 0.45, 1, &base);
        cv::rectangle(canvas, cv::Rect(10, y - 16, 112, 22), vc, cv::FILLED);
        cv::putText(canvas, vn, cv::Point(10 + (112 - ts.width) / 2, y), F, 0.45, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
        if (std::isfinite(r->error_px))
            snprintf(line, sizeof line, "ball %d   %.2f px expected   %.2f measured   off by %.2f +- %.2f px   %s",
                     r->ball, r->expected.length_px, r->measured.length_px, r->error_px, r->uncertainty_px, r->method);
        else
            snprintf(line, sizeof line, "ball %d   length %.2f px expected, not measured", r->ball, r->expected.length_px);
        cv::putText(canvas, fit_text(line, 0.55, W * Z - 150), cv::Point(134, y), F, 0.55, cv::Scalar(240, 240, 240), 1,
                    cv::LINE_AA);
        cv::putText(canvas, fit_text(r->reason, 0.45, W * Z - 150), cv::Point(134, y + 17), F, 0.45, vc, 1, cv::LINE_AA);
    }
    /* through image_io: back to linear float, written as sRGB 8-bit */
    image_io_image out;
    int arc = image_io_alloc(&out, canvas.cols, canvas.rows, 0, err, errlen);
    if (arc != 0) return arc;
    float lut[256];
    for (int i = 0; i < 256; i++) lut[i] = image_io_srgb_to_linear((float)i / 255.0f);
    for (int j = 0; j < canvas.rows; j++)
        for (int i = 0; i < canvas.cols; i++) {
            const cv::Vec3b &v = canvas.at<cv::Vec3b>(j, i);
            float *o = &out.rgb[3 * ((size_t)j * (size_t)canvas.cols + (size_t)i)];
            o[0] = lut[v[2]];
            o[1] = lut[v[1]];
            o[2] = lut[v[0]];
        }
    int rc = image_io_write_file(path, &out, err, errlen);
    image_io_free(&out);
    return rc;
}

namespace {

struct outputs_ctx {
    const scene *s;
    const image_io_image *img;
    const streak_options *opt;
    const streak_report *rep;
    const char *image_path, *scene_path;
    int kind[3]; /* 0 json, 1 csv, 2 overlay, for each output written */
};

int write_output(void *ctx, int k, const char *tmp, char *why, size_t whylen)
{
    const outputs_ctx *c = static_cast<const outputs_ctx *>(ctx);
    try {
        switch (c->kind[k]) {
        case 0: return streak_write_json(tmp, c->rep, c->image_path, c->scene_path, why, whylen);
        case 1: return streak_write_csv(tmp, c->rep, why, whylen);
        default: return streak_write_overlay(tmp, c->s, c->img, c->opt, c->rep, why, whylen);
        }
    } catch (const std::bad_alloc &) {
        snprintf(why, whylen, "out of memory");
        return ST_NOMEM;
    } catch (const std::exception &e) {
        snprintf(why, whylen, "%s", e.what());
        return -1;
    }
}

} // namespace

extern "C" int streak_write_outputs(const char *json, const char *csv, const char *overlay, const scene *s,
                                    const image_io_image *img, const streak_options *opt, const streak_report *rep,
                                    const char *image_path, const char *scene_path, char *err, size_t errlen)
{
    outputs_ctx c = {s, img, opt, rep, image_path, scene_path, {0, 0, 0}};
    const char *paths[3];
    const char *given[3] = {json, csv, overlay};
    int n = 0;
    for (int k = 0; k < 3; k++)
        if (given[k]) {
            c.kind[n] = k;
            paths[n++] = given[k];
        }
    if (n == 0) return 0;
    return fileio_write_all(paths, n, write_output, &c, err, errlen);
}
