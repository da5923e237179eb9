/* test_dataset.cpp — breakshot-study's `dataset` output (the library's dataset writer,
 * lib/api_dataset.c; docs/dataset.md), read back here with readers that are not the project's:
 * the JSON with nlohmann::json, the 16-bit mask with OpenCV (libpng), the .npy by its format's
 * definition (numpy's "NEP 1"), and each COCO RLE decoded here (runs alternating 0, 1, ... over
 * the pixels in column-major order).
 *
 * Checked: the COCO file has what COCO readers use (images with id, file_name, width, height;
 * annotations with id, image_id, category_id, bbox, area, iscrowd, segmentation {size, counts};
 * categories), of the types they expect, every id unique and every reference resolved; each RLE
 * decodes to exactly the mask's pixels of that ball, area is their count and bbox their box; the
 * mask is the coverage rule (the largest channel, at least 1/2) applied to the .npy; the frame's
 * verdicts are the verifier's (streaks.json of the same job); the study's files and
 * annotations.json are the same on 1 and 2 threads, and two shards merged give the same
 * annotations.json as the single run.
 */
#include <criterion/criterion.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

extern "C" {
#include "testutil.h"
}

using nlohmann::json;

namespace {

std::string slurp(const std::string &path)
{
    char *t = tu_read_file(path.c_str());
    cr_assert_not_null(t, "cannot read %s", path.c_str());
    std::string s(t);
    free(t);
    return s;
}

std::string slurp_bytes(const std::string &path)
{
    FILE *f = fopen(path.c_str(), "rb");
    cr_assert_not_null(f, "%s", path.c_str());
    std::string s;
    char buf[65536];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
    fclose(f);
    return s;
}

int sh(const std::string &cmd)
{
    char *out = nullptr;
    int rc = tu_run(cmd.c_str(), &out);
    if (rc) cr_log_info("%s\n%s", cmd.c_str(), out ? out : "");
    free(out);
    return rc;
}

/* COCO's uncompressed RLE decoded: h x w, row-major here. */
std::vector<unsigned char> decode_rle(const json &seg, int &h, int &w)
{
    h = seg["size"][0].get<int>();
    w = seg["size"][1].get<int>();
    std::vector<unsigned char> m((size_t)h * (size_t)w, 0);
    long pos = 0;
    int val = 0;
    for (const auto &c : seg["counts"]) {
        long n = c.get<long>();
        for (long k = 0; k < n; k++, pos++) {
            cr_assert(pos < (long)m.size(), "RLE longer than %d x %d", h, w);
            long col = pos / h, row = pos % h; /* column-major */
            m[(size_t)row * (size_t)w + (size_t)col] = (unsigned char)val;
        }
        val ^= 1;
    }
    cr_assert_eq(pos, (long)h * w, "RLE covers %ld of %d pixels", pos, h * w);
    return m;
}

/* A .npy of float32, by the format's definition: magic, version 1.0, header length, the dict. */
std::vector<float> read_npy(const std::string &path, int shape[3])
{
    std::string b = slurp_bytes(path);
    cr_assert(b.size() > 10 && b.compare(0, 6, "\x93NUMPY") == 0 && b[6] == 1 && b[7] == 0, "%s: not a .npy 1.0", path.c_str());
    size_t hl = (unsigned char)b[8] | ((size_t)(unsigned char)b[9] << 8);
    cr_assert_eq((10 + hl) % 64, 0u, "header padded to 64 bytes");
    std::string hdr = b.substr(10, hl);
    cr_assert(hdr.find("'descr': '<f4'") != std::string::npos && hdr.find("'fortran_order': False") != std::string::npos,
              "%s", hdr.c_str());
    cr_assert_eq(sscanf(hdr.c_str() + hdr.find("'shape': ("), "'shape': (%d, %d, %d)", &shape[0], &shape[1], &shape[2]), 3);
    size_t n = (size_t)shape[0] * (size_t)shape[1] * (size_t)shape[2];
    cr_assert_eq(b.size(), 10 + hl + 4 * n);
    std::vector<float> v(n);
    memcpy(v.data(), b.data() + 10 + hl, 4 * n); /* little-endian host */
    return v;
}

} // namespace

static char *bin;
static void setup(void) { bin = tu_program("breakshot-study"); }
static void teardown(void) { free(bin); }

TestSuite(dataset, .init = setup, .fini = teardown, .timeout = 300);

/* The cue ball into two object balls, 96 x 54 px, a 20 ms shutter while the cue ball runs. */
static const char *BASE = "camera:\n  width: 96\n  height: 54\n  shutter_open: 0.05\n  shutter: 0.02\n  spp: 9\n"
                          "table:\n  kind: pool\nshot:\n  speed: 4\n  aim: 8\nsim:\n  until: 0.5\n"
                          "balls:\n  - {number: 0, at: [-0.9, 0.0]}\n  - {number: 3, at: [0.3, 0.2]}\n"
                          "  - {number: 5, at: [0.6, -0.3]}\n";
static const char *STUDY = "base: base.yaml\nvary:\n  camera.preset: [broadcast, overhead]\n"
                           "  camera.rolling_shutter.readout: [0, 0.02]\noutputs: [summary, streaks, dataset]\n";

Test(dataset, a_study_writes_a_coco_dataset_that_independent_readers_take)
{
    char *d = tu_tempdir();
    const std::string dir = d;
    free(d);
    free(tu_write_file(dir.c_str(), "base.yaml", BASE));
    free(tu_write_file(dir.c_str(), "s.yaml", STUDY));
    cr_assert_eq(sh("cd '" + dir + "' && '" + bin + "' s.yaml -o out -t 2 -q"), 0);
    const std::string out = dir + "/out";
    json coco = json::parse(slurp(out + "/annotations.json"));
    /* categories, images */
    cr_assert(coco["categories"].is_array() && !coco["categories"].empty());
    std::vector<long> cats;
    for (const auto &c : coco["categories"]) {
        cr_assert(c["id"].is_number_integer() && c["name"].is_string() && c["supercategory"].is_string());
        cats.push_back(c["id"].get<long>());
        cr_expect_eq(c["keypoints"].size(), 3u);
    }
    cr_assert_eq(coco["images"].size(), 4u);
    std::vector<long> images;
    for (size_t i = 0; i < coco["images"].size(); i++) {
        const json &im = coco["images"][i];
        cr_assert(im["id"].is_number_integer() && im["file_name"].is_string() && im["width"].is_number_integer() &&
                  im["height"].is_number_integer());
        cr_expect_eq(im["id"].get<long>(), (long)i, "images in job order, id = job");
        cr_expect(im["width"] == 96 && im["height"] == 54);
        cr_expect(tu_exists((out + "/" + im["file_name"].get<std::string>()).c_str()), "%s", im["file_name"].dump().c_str());
        images.push_back(im["id"].get<long>());
    }
    /* the annotations, each against the mask read by OpenCV */
    std::vector<long> ids;
    int per_image[4] = {0};
    for (const auto &a : coco["annotations"]) {
        cr_assert(a["id"].is_number_integer() && a["image_id"].is_number_integer() && a["category_id"].is_number_integer());
        cr_assert(a["area"].is_number_integer() && a["iscrowd"] == 0 && a["bbox"].is_array() && a["bbox"].size() == 4);
        for (const auto &v : a["bbox"]) cr_assert(v.is_number());
        const long id = a["id"].get<long>(), img = a["image_id"].get<long>();
        for (long q : ids) cr_assert_neq(q, id, "annotation id %ld twice", id);
        ids.push_back(id);
        cr_assert(img >= 0 && img < 4, "image_id %ld of no image", img);
        cr_assert(std::find(cats.begin(), cats.end(), a["category_id"].get<long>()) != cats.end());
        per_image[img]++;
        const json &seg = a["segmentation"];
        cr_assert(seg["size"].is_array() && seg["counts"].is_array());
        for (const auto &c : seg["counts"]) cr_assert(c.is_number_integer() && c.get<long>() >= 0);
        int h, w;
        std::vector<unsigned char> m = decode_rle(seg, h, w);
        cr_assert(h == 54 && w == 96);
        char jd[64];
        snprintf(jd, sizeof jd, "/jobs/%06ld/", img);
        cv::Mat mask = cv::imread(out + jd + "mask.png", cv::IMREAD_UNCHANGED);
        cr_assert(!mask.empty() && mask.type() == CV_16UC1 && mask.rows == 54 && mask.cols == 96);
        const int value = a["ball"].get<int>() + 1;
        long area = 0;
        int x0 = w, y0 = h, x1 = -1, y1 = -1;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                const int on = mask.at<uint16_t>(y, x) == value;
                cr_assert_eq((int)m[(size_t)y * (size_t)w + (size_t)x], on, "image %ld ball %d: RLE and mask differ at (%d, %d)",
                             img, value - 1, x, y);
                if (!on) continue;
                area++;
                x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
            }
        cr_expect_eq(a["area"].get<long>(), area);
        cr_expect(a["bbox"][0] == x0 && a["bbox"][1] == y0 && a["bbox"][2] == x1 - x0 + 1 && a["bbox"][3] == y1 - y0 + 1,
                  "bbox %s, mask's [%d, %d, %d, %d]", a["bbox"].dump().c_str(), x0, y0, x1 - x0 + 1, y1 - y0 + 1);
        cr_assert_eq(a["keypoints"].size(), 9u);
    }
    /* each frame: the mask is the coverage rule on the .npy; the verdicts are the verifier's */
    for (long j = 0; j < 4; j++) {
        char jd[64];
        snprintf(jd, sizeof jd, "/jobs/%06ld/", j);
        json fr = json::parse(slurp(out + jd + "frame.json"));
        json st = json::parse(slurp(out + jd + "streaks.json"));
        int shape[3];
        std::vector<float> cov = read_npy(out + jd + "coverage.npy", shape);
        cr_assert(shape[0] == 54 && shape[1] == 96 && shape[2] == 3);
        cv::Mat mask = cv::imread(out + jd + "mask.png", cv::IMREAD_UNCHANGED);
        const json &cb = fr["coverage_balls"];
        cr_assert_eq(cb.size(), 3u);
        int visible = 0;
        for (int y = 0; y < 54; y++)
            for (int x = 0; x < 96; x++) {
                const float *c = &cov[((size_t)y * 96 + (size_t)x) * 3];
                int best = 0;
                for (int k = 1; k < 3; k++)
                    if (c[k] > c[best]) best = k;
                const int want = c[best] >= 0.5f ? cb[(size_t)best].get<int>() + 1 : 0;
                cr_assert_eq((int)mask.at<uint16_t>(y, x), want, "job %ld pixel (%d, %d)", j, x, y);
                visible += want != 0;
            }
        cr_expect(visible > 0, "job %ld: no ball in the mask", j);
        cr_expect(fr["camera"]["K"][0][2] == 48.0 && fr["camera"]["K"][1][2] == 27.0);
        for (const auto &b : fr["balls"]) {
            const int n = b["number"].get<int>();
            for (const auto &sb : st["balls"])
                if (sb["ball"] == n) cr_expect(b["verdict"] == sb["verdict"], "job %ld ball %d", j, n);
            for (const char *inst : {"open", "middle", "close"}) {
                cr_expect(b[inst]["position_m"].size() == 3 && b[inst]["velocity_m_s"].size() == 3 &&
                          b[inst]["angular_velocity_rad_s"].size() == 3 && b[inst]["pixel_px"].size() == 2);
            }
            cr_expect(b["in_pocket"] == false);
        }
    }
    cr_expect(per_image[0] > 0 && per_image[1] > 0);
    /* the same on one thread, and from two shards merged */
    cr_assert_eq(sh("cd '" + dir + "' && '" + bin + "' s.yaml -o out1 -t 1 -q"), 0);
    cr_assert_eq(sh("cd '" + dir + "' && '" + bin + "' s.yaml -o sh0 --shard 0/2 -q && '" + bin +
                    "' s.yaml -o sh1 --shard 1/2 -q && '" + bin + "' --merge sh0 sh1 -o merged -q"),
                 0);
    const std::string a0 = slurp(out + "/annotations.json");
    cr_expect(a0 == slurp(dir + "/out1/annotations.json"), "annotations.json differs between 2 threads and 1");
    cr_expect(a0 == slurp(dir + "/merged/annotations.json"), "annotations.json differs between a run and two shards merged");
    cr_expect_eq(sh("cd '" + dir + "' && diff -r out/jobs out1/jobs >/dev/null && diff -r out/jobs merged/jobs >/dev/null"), 0,
                 "the jobs' files differ");
}
