/* test_streak_outputs.cpp — the contents of breakshot-streak's reports: the JSON parsed and its
 * numbers checked against the prediction (streak_predict, called here on its own) and against
 * the analysis; the CSV read back with an RFC 4180 parser (fields with commas, double quotes and
 * line breaks survive); the overlay's size and what is drawn where the prediction says.
 *
 * The image is the brute-force coverage rasteriser of test_streak_synth.c on a 160x120 camera:
 * one ball running wholly inside the frame (passes), one at rest, one whose channel is empty
 * (fails: the contract).
 */
#include <criterion/criterion.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "streak.h"

extern "C" {
#include "test_streak_synth.h"
#include "testutil.h"
}

namespace {

void outputs_scene(scene *s)
{
    tu_scene_near_camera(s);
    double t2[2] = {0.0, 0.1}, x2[2] = {-0.10, 0.10}, y2[2] = {0.0, 0.0};
    synth_add_ball(s, 2, 2, t2, x2, y2);
    double t4 = 0, x4 = 0.0, y4 = 0.15;
    synth_add_ball(s, 4, 1, &t4, &x4, &y4);
    double t6[2] = {0.0, 0.1}, x6[2] = {-0.10, 0.10}, y6[2] = {-0.12, -0.12};
    synth_add_ball(s, 6, 2, t6, x6, y6);
}

std::string slurp(const std::string &path)
{
    std::ifstream f(path, std::ios::binary);
    cr_assert(f.good(), "%s", path.c_str());
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

/* RFC 4180: records of fields separated by commas; a field in double quotes may hold commas,
 * CR/LF and doubled double quotes. A quote inside an unquoted field, or text after a closing
 * quote, is a format error (the test fails). */
std::vector<std::vector<std::string>> parse_csv(const std::string &text)
{
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> row;
    std::string field;
    size_t i = 0;
    bool at_start = true;
    while (i < text.size()) {
        char c = text[i];
        if (at_start && c == '"') {
            i++;
            for (;;) {
                cr_assert_lt(i, text.size(), "CSV: unterminated quoted field");
                if (text[i] == '"') {
                    if (i + 1 < text.size() && text[i + 1] == '"') {
                        field += '"';
                        i += 2;
                        continue;
                    }
                    i++;
                    break;
                }
                field += text[i++];
            }
            cr_assert(i >= text.size() || text[i] == ',' || text[i] == '\n' || text[i] == '\r',
                      "CSV: text after a closing quote at byte %zu", i);
            at_start = false;
            continue;
        }
        if (c == ',') {
            row.push_back(field);
            field.clear();
            at_start = true;
            i++;
        } else if (c == '\n' || c == '\r') {
            row.push_back(field);
            field.clear();
            rows.push_back(row);
            row.clear();
            at_start = true;
            i += (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ? 2 : 1;
        } else {
            cr_assert_neq(c, '"', "CSV: a double quote inside an unquoted field at byte %zu", i);
            field += c;
            at_start = false;
            i++;
        }
    }
    if (!at_start || !row.empty()) {
        row.push_back(field);
        rows.push_back(row);
    }
    return rows;
}

struct fixture {
    scene s;
    image_io_image img;
    streak_options opt;
    streak_report *rep;
    char *dir;
};

void open_fixture(fixture *f)
{
    outputs_scene(&f->s);
    synth_coverage(&f->s, 0.0, 0.1, 6, 5, &f->img);
    float *c6 = const_cast<float *>(image_io_find_channel(&f->img, "cov.6"));
    cr_assert_not_null(c6);
    std::memset(c6, 0, sizeof(float) * 160 * 120);
    f->opt = streak_default_options();
    f->opt.open = 0.0;
    f->opt.shutter = 0.1;
    f->rep = static_cast<streak_report *>(std::malloc(sizeof *f->rep));
    char err[256];
    cr_assert_eq(streak_analyse(&f->s, &f->img, &f->opt, f->rep, err, sizeof err), 0, "%s", err);
    f->dir = tu_tempdir();
}

void close_fixture(fixture *f)
{
    std::free(f->rep);
    image_io_free(&f->img);
    scene_free(&f->s);
    std::free(f->dir);
}

const bs_streak_ball &result(const streak_report *r, int number)
{
    for (int i = 0; i < r->pub.nballs; i++)
        if (r->pub.balls[i].ball == number) return r->pub.balls[i];
    cr_assert_fail("ball %d not in the report", number);
    return r->pub.balls[0];
}

} // namespace

TestSuite(streak_outputs);

Test(streak_outputs, json_fields_match_the_prediction_and_the_analysis)
{
    fixture f;
    open_fixture(&f);
    const std::string path = std::string(f.dir) + "/r.json";
    char err[256];
    cr_assert_eq(streak_write_json(path.c_str(), f.rep, "img.exr", "scene.yaml", err, sizeof err), 0, "%s", err);
    nlohmann::json j = nlohmann::json::parse(slurp(path));
    cr_assert_eq(j["image"].get<std::string>(), "img.exr");
    cr_assert_eq(j["scene"].get<std::string>(), "scene.yaml");
    cr_assert_eq(j["width"].get<int>(), 160);
    cr_assert_eq(j["height"].get<int>(), 120);
    cr_assert_float_eq(j["shutter_s"].get<double>(), 0.1, 1e-15);
    cr_assert_float_eq(j["tolerance_px"].get<double>(), 0.5, 1e-15);
    /* the 6 ball is not in the image although it runs through the frame: the run fails */
    cr_assert_eq(j["status"].get<std::string>(), "fail");
    cr_assert(j["summary"].get<std::string>().find("1 pass, 1 fail, 0 inconclusive, 1 at rest") == 0, "%s",
              j["summary"].get<std::string>().c_str());
    cr_assert_eq(j["balls"].size(), 3u);

    streak_prediction *p = static_cast<streak_prediction *>(std::malloc(sizeof *p));
    for (int bi = 0; bi < f.s.nballs; bi++) {
        const nlohmann::json &b = j["balls"][(size_t)bi];
        const int number = f.s.balls[bi].number;
        cr_assert_eq(b["ball"].get<int>(), number);
        cr_assert_eq(streak_predict(&f.s, bi, &f.opt, p, err, sizeof err), 0, "%s", err);
        /* expected: the prediction, to the last digit JSON keeps */
        const nlohmann::json &e = b["expected"];
        for (int d = 0; d < 2; d++) {
            cr_assert_float_eq(e["start_px"][(size_t)d].get<double>(), p->geom.start_px[d], 1e-9, "ball %d", number);
            cr_assert_float_eq(e["end_px"][(size_t)d].get<double>(), p->geom.end_px[d], 1e-9, "ball %d", number);
            cr_assert_float_eq(e["centroid_px"][(size_t)d].get<double>(), p->geom.centroid_px[d], 1e-9, "ball %d", number);
        }
        cr_assert_float_eq(e["length_px"].get<double>(), p->geom.length_px, 1e-9, "ball %d", number);
        cr_assert_float_eq(e["area_px2"].get<double>(), p->geom.area_px2, 1e-9 * p->geom.area_px2, "ball %d", number);
        /* the analysis as reported */
        const bs_streak_ball &r = result(f.rep, number);
        cr_assert_eq(b["verdict"].get<std::string>(), streak_verdict_name(r.verdict), "ball %d", number);
        cr_assert_eq(b["reason"].get<std::string>(), std::string(r.reason), "ball %d", number);
        cr_assert_eq(b["method"].get<std::string>(), std::string(r.method), "ball %d", number);
        std::vector<std::string> flags = b["flags"].get<std::vector<std::string>>();
        unsigned bits = 0;
        for (const std::string &name : flags) {
            unsigned bit = 0;
            for (unsigned k = 1; k; k <<= 1)
                if (streak_flag_name(k) && name == streak_flag_name(k)) bit = k;
            cr_assert_neq(bit, 0u, "ball %d: unknown flag %s", number, name.c_str());
            bits |= bit;
        }
        cr_assert_eq(bits, r.flags, "ball %d: flags", number);
    }
    std::free(p);

    /* the moving ball passes: its measured numbers are within the stated error of the expected */
    const nlohmann::json &b2 = j["balls"][0];
    cr_assert_eq(b2["verdict"].get<std::string>(), "pass", "%s", b2["reason"].get<std::string>().c_str());
    const double err2 = b2["error_px"].get<double>(), sg2 = b2["uncertainty_px"].get<double>();
    cr_assert(err2 <= 0.5 && 3 * sg2 <= 0.5, "%g +- %g", err2, sg2);
    for (const char *k : {"start_px", "end_px"})
        cr_assert_leq(std::hypot(b2["measured"][k][0].get<double>() - b2["expected"][k][0].get<double>(),
                                 b2["measured"][k][1].get<double>() - b2["expected"][k][1].get<double>()),
                      err2 + 1e-9, "%s", k);
    cr_assert_leq(std::fabs(b2["measured"]["length_px"].get<double>() - b2["expected"]["length_px"].get<double>()),
                  err2 + 1e-9);
    cr_assert(b2["methods"].contains(b2["method"].get<std::string>()));
    /* the 4 ball rests, the 6 ball is not found; a number that is not measured is null */
    cr_assert_eq(j["balls"][1]["verdict"].get<std::string>(), "inconclusive");
    cr_assert(j["balls"][2]["error_px"].is_null());
    cr_assert_eq(j["balls"][2]["verdict"].get<std::string>(), "fail");
    close_fixture(&f);
}

Test(streak_outputs, csv_is_rfc_4180)
{
    fixture f;
    open_fixture(&f);
    /* a reason with a comma, double quotes and a line break must survive as one field */
    const char *nasty = "off by \"2\" px, see\nthe \"overlay\"";
    std::snprintf(f.rep->pub.balls[1].reason, sizeof f.rep->pub.balls[1].reason, "%s", nasty);
    const std::string path = std::string(f.dir) + "/r.csv";
    char err[256];
    cr_assert_eq(streak_write_csv(path.c_str(), f.rep, err, sizeof err), 0, "%s", err);
    std::vector<std::vector<std::string>> rows = parse_csv(slurp(path));
    cr_assert_eq(rows.size(), 4u, "a header and a row per ball");
    const std::vector<std::string> &h = rows[0];
    cr_assert_eq(h.size(), 18u);
    cr_assert_eq(h[0], "ball");
    cr_assert_eq(h[1], "verdict");
    cr_assert_eq(h[16], "reason");
    cr_assert_eq(h[17], "visible_fraction"); /* last: the columns before keep their places */
    for (size_t k = 1; k < rows.size(); k++) {
        const std::vector<std::string> &row = rows[k];
        cr_assert_eq(row.size(), 18u, "row %zu has %zu fields", k, row.size());
        const bs_streak_ball &r = f.rep->pub.balls[k - 1];
        cr_assert_eq(std::atoi(row[0].c_str()), r.ball);
        cr_assert_eq(row[1], streak_verdict_name(r.verdict));
        cr_assert_eq(row[16], std::string(r.reason));
        cr_assert_float_eq(std::atof(row[17].c_str()), r.visible_fraction, 5e-5);
        /* expected start x and length, to the 4 decimals written */
        cr_assert_float_eq(std::atof(row[5].c_str()), r.expected.start_px[0], 5e-5);
        cr_assert_float_eq(std::atof(row[9].c_str()), r.expected.length_px, 5e-5);
    }
    cr_assert_eq(rows[2][16], std::string(nasty));
    close_fixture(&f);
}

/* The overlay is the image at twice the size over a panel of two header lines and one row per
 * ball that moves (or fails); the predicted path is drawn cyan and the measured ends of a pass
 * green, where the prediction puts them. */
Test(streak_outputs, overlay_draws_where_the_prediction_says)
{
    fixture f;
    open_fixture(&f);
    const std::string path = std::string(f.dir) + "/o.png";
    char err[256];
    cr_assert_eq(streak_write_overlay(path.c_str(), &f.s, &f.img, &f.opt, f.rep, err, sizeof err), 0, "%s", err);
    image_io_image o;
    cr_assert_eq(image_io_read(path.c_str(), &o, err, sizeof err), 0, "%s", err);
    const int rows = 2; /* the 2 ball (pass) and the 6 ball (fail); the 4 ball rests */
    cr_assert_eq(o.width, 320);
    cr_assert_eq(o.height, 240 + 66 + 40 * rows + 8);
    auto srgb = [&](int x, int y, int c) {
        return 255.0f * image_io_linear_to_srgb(o.rgb[3 * ((size_t)y * (size_t)o.width + (size_t)x) + (size_t)c]);
    };
    /* search a 5x5 neighbourhood of (x, y) (overlay pixels) for a colour */
    auto near = [&](double x, double y, bool (*is)(float, float, float)) {
        for (int dy = -2; dy <= 2; dy++)
            for (int dx = -2; dx <= 2; dx++) {
                int i = (int)std::lround(x) + dx, jj = (int)std::lround(y) + dy;
                if (i < 0 || jj < 0 || i >= o.width || jj >= o.height) continue;
                if (is(srgb(i, jj, 0), srgb(i, jj, 1), srgb(i, jj, 2))) return true;
            }
        return false;
    };
    auto cyan = [](float r, float g, float b) { return r < 140 && g > 150 && b > 200; };
    auto green = [](float r, float g, float b) { return g > 180 && r < 170 && b < 170; };
    const bs_streak_ball &b2 = result(f.rep, 2);
    const double mx = b2.expected.start_px[0] + b2.expected.end_px[0], my = b2.expected.start_px[1] + b2.expected.end_px[1];
    cr_assert(near(mx, my, cyan), "no predicted path at the middle of the streak (%g, %g)", mx, my);
    cr_assert(near(2 * b2.measured.end_px[0], 2 * b2.measured.end_px[1], green), "no green mark at the measured end");
    cr_assert(!near(mx, my - 60, cyan), "cyan where nothing is predicted");
    image_io_free(&o);
    close_fixture(&f);
}
