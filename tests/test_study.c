/* test_study.c — breakshot-study: SHA-256 against the FIPS 180-4 examples, SplitMix64 against its
 * published outputs, and the program: the jobs' values recomputed from the documented formula,
 * an override giving the same trajectory as the scene file written out by hand, byte-identical
 * manifests and outputs across threads, MPI ranks and shards, kill -9 and --resume (with the
 * journal lines written at once and in batches), failing jobs recorded, bad study files
 * (FILE:LINE:COL, exit 2, nothing written), a tiny render job whose ground truth agrees with the
 * streak analyser's prediction and with constant deceleration; the jobs' scenes made from the
 * parsed base against the scene parser (key by key, and whole studies against the YAML of every
 * job), and the text of a number against its documented rule.
 *
 * The studies are small (sim-only jobs of a 3-ball scene, one 96 x 64 render) so that the suite
 * stays fast; MPI runs use `mpirun --oversubscribe --allow-run-as-root`. */
#include <criterion/criterion.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "study.h"
#include "rng.h"
#include "scene.h"
#include "status.h"
#include "testutil.h"

/* ---- SHA-256 ------------------------------------------------------------------------------- */

static void sha_hex(const void *data, size_t n, char hex[65])
{
    st_sha256 s;
    uint8_t d[32];
    st_sha256_init(&s);
    st_sha256_update(&s, data, n);
    st_sha256_final(&s, d);
    st_sha256_hex(d, hex);
}

/* FIPS 180-4 / the NIST example values (SHA256.pdf, SHA2_Additional): "abc", the 448-bit and
 * 896-bit messages, the empty message, and one million 'a'. */
Test(study, sha256_standard_vectors)
{
    char hex[65];
    sha_hex("abc", 3, hex);
    cr_expect_str_eq(hex, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    sha_hex("", 0, hex);
    cr_expect_str_eq(hex, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    const char *m448 = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    sha_hex(m448, strlen(m448), hex);
    cr_expect_str_eq(hex, "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    const char *m896 = "abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu";
    sha_hex(m896, strlen(m896), hex);
    cr_expect_str_eq(hex, "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
    char *a = malloc(1000000);
    memset(a, 'a', 1000000);
    sha_hex(a, 1000000, hex);
    cr_expect_str_eq(hex, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
    /* the same digest fed in pieces of every length 1..130 (block and padding boundaries) */
    for (size_t piece = 1; piece <= 130; piece++) {
        st_sha256 s;
        uint8_t d[32];
        char h2[65];
        st_sha256_init(&s);
        for (size_t off = 0; off < 1000000; off += piece)
            st_sha256_update(&s, a + off, off + piece <= 1000000 ? piece : 1000000 - off);
        st_sha256_final(&s, d);
        st_sha256_hex(d, h2);
        cr_expect_str_eq(h2, hex, "pieces of %zu bytes", piece);
    }
    /* every length 0..129 (each padding case: 55, 56, 63, 64 bytes mod 64) against sha256sum */
    char *ref = NULL;
    cr_assert_eq(tu_run("for n in $(seq 0 129); do head -c $n /dev/zero | tr '\\0' a | sha256sum; done", &ref), 0);
    const char *line = ref;
    for (size_t n = 0; n < 130; n++) {
        sha_hex(a, n, hex);
        cr_expect(!strncmp(line, hex, 64), "length %zu: %.64s vs %s", n, line, hex);
        line = strchr(line, '\n');
        cr_assert_not_null(line);
        line++;
    }
    free(ref);
    free(a);
}

/* ---- random numbers ------------------------------------------------------------------------ */

/* SplitMix64 from state 1234567: the first outputs of the reference generator (Vigna's
 * splitmix64.c, as in Java's SplittableRandom): next() adds the golden gamma then mixes. */
Test(study, splitmix64_reference_outputs)
{
    const uint64_t g = 0x9E3779B97F4A7C15ull;
    cr_expect_eq(splitmix64_hash(1234567), 6457827717110365317ull);
    cr_expect_eq(splitmix64_hash(1234567 + g), 3203168211198807973ull);
    cr_expect_eq(splitmix64_hash(1234567 + 2 * g), 9817491932198370423ull);
    cr_expect_eq(splitmix64_hash(0), 0xE220A8397B1DCDAFull);
}

/* The job draws are uniform on [0, 1): mean 1/2 and variance 1/12 within 5 sigma over 2e5 jobs,
 * and draws of neighbouring jobs and keys are uncorrelated. */
Test(study, job_draws_are_uniform_and_independent)
{
    const int n = 200000;
    double sum = 0, sum2 = 0, cj = 0, ck = 0;
    for (int j = 0; j < n; j++) {
        double u = st_uniform01(7, (uint64_t)j, 0), v = st_uniform01(7, (uint64_t)j + 1, 0),
               w = st_uniform01(7, (uint64_t)j, 2);
        cr_assert(u >= 0 && u < 1);
        sum += u;
        sum2 += u * u;
        cj += (u - 0.5) * (v - 0.5);
        ck += (u - 0.5) * (w - 0.5);
    }
    double mean = sum / n, var = sum2 / n - mean * mean;
    cr_expect(fabs(mean - 0.5) < 5 * sqrt(1.0 / 12 / n), "mean %g", mean);
    cr_expect(fabs(var - 1.0 / 12) < 5 * sqrt(1.0 / 180 / n), "variance %g", var);
    /* covariance of independent U(0,1): 0, standard error 1/(12 sqrt(n)) */
    cr_expect(fabs(cj / n) < 5.0 / 12 / sqrt(n), "neighbouring jobs %g", cj / n);
    cr_expect(fabs(ck / n) < 5.0 / 12 / sqrt(n), "keys of a job %g", ck / n);
}

/* ---- the text of a number ------------------------------------------------------------------ */

/* The documented rule (docs/study.md): the first of %.15g, %.16g, %.17g that reads back. */
static void shortest_by_rule(double v, char *buf, size_t cap)
{
    for (int p = 15; p <= 17; p++) {
        snprintf(buf, cap, "%.*g", p, v);
        if (p == 17 || strtod(buf, NULL) == v) return;
    }
}

/* st_format_double takes a shortcut (16 digits first); its text must be the rule's for short
 * decimals, random doubles of every magnitude, random bit patterns, and the powers of two, where
 * the decimals that read back are not centred on the value. */
Test(study, number_text_is_the_first_of_15_16_17_digits_that_reads_back)
{
    char a[64], b[64];
    uint64_t x = 0x2545F4914F6CDD1Dull;
    long n = 0;
    for (int e = -1074; e <= 1023; e++) {
        double v[2] = {ldexp(1.0, e), -ldexp(1.0, e)};
        for (int k = 0; k < 2; k++, n++) {
            shortest_by_rule(v[k], a, sizeof a);
            st_format_double(v[k], b, sizeof b);
            cr_expect_str_eq(b, a, "2^%d", e);
        }
    }
    /* the doubles nearest the powers of ten, most of them a little below: their 15 or 16 digits
       round up to the power itself (1e23 is 9.9999999999999992e+22 and reads back from 1e+23) */
    for (int k = -320; k <= 308; k++) {
        char t[16];
        snprintf(t, sizeof t, "1e%d", k);
        double p10 = strtod(t, NULL);
        double v[3] = {p10, nextafter(p10, 0), nextafter(p10, INFINITY)};
        for (int i = 0; i < 3; i++, n++) {
            if (!isfinite(v[i])) continue;
            shortest_by_rule(v[i], a, sizeof a);
            st_format_double(v[i], b, sizeof b);
            cr_expect_str_eq(b, a, "%a (near 1e%d)", v[i], k);
        }
    }
    const double special[] = {0.0, -0.0, 0.1, 0.25, 1.0 / 3, 16, 1e21, 1e-5, 123456789012345678.0, 5e-324,
                              2.2250738585072014e-308, 1.7976931348623157e308, INFINITY, -INFINITY, NAN};
    for (size_t i = 0; i < sizeof special / sizeof special[0]; i++, n++) {
        shortest_by_rule(special[i], a, sizeof a);
        st_format_double(special[i], b, sizeof b);
        cr_expect_str_eq(b, a, "%.17g", special[i]);
    }
    for (long i = 0; i < 400000; i++, n++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        double v;
        if (i % 3 == 0) {
            memcpy(&v, &x, sizeof v);
            if (!isfinite(v)) continue;
        } else if (i % 3 == 1) {
            v = ldexp((double)(x >> 11), -53) * 32 - 16;
        } else {
            v = (double)(x % 1000000) / 1000.0;
        }
        shortest_by_rule(v, a, sizeof a);
        st_format_double(v, b, sizeof b);
        if (strcmp(a, b)) cr_expect_str_eq(b, a, "%a", v);
    }
    cr_expect(n > 400000);
}

/* ---- the scene of a job without YAML (scene_base, common/scene.h) ------------------------------ */

/* A message less its "NAME:LINE:COL: ". */
static const char *without_place(const char *m)
{
    const char *p = strchr(m, ':');
    for (int k = 0; p && k < 2; k++) p = strchr(p + 1, ':');
    return p && p[1] == ' ' ? p + 2 : m;
}

/* A value out of range set into the parsed base fails with the scene parser's own message for
 * that value written into the YAML (each case is the base with the value written in by hand),
 * and a good value gives the parser's scene. */
/* Two studies loaded one after the other into the same st_study (the same address, the same
 * thread): job 0's values are each study's own. st_job_values keeps the last job's values, and
 * keyed by the study's address it gave the second study the first one's (found by fuzz_study). */
Test(study, job_values_belong_to_the_study_loaded_last)
{
    char *dir = tu_tempdir();
    free(tu_write_file(dir, "base.yaml", "table: {kind: cloth}\nballs:\n  - {number: 0, at: [0, 0]}\n"));
    char path[512];
    snprintf(path, sizeof path, "%s/s.yaml", dir);
    const char *texts[2] = {"base: base.yaml\nvary:\n  shot.speed: [1.5, 2]\n",
                            "base: base.yaml\nvary:\n  shot.speed: [3.25, 4]\n"};
    const char *want[2] = {"1.5", "3.25"};
    st_study st;
    for (int k = 0; k < 2; k++) {
        char err[1024];
        cr_assert_eq(st_study_load_string(texts[k], strlen(texts[k]), path, &st, err, sizeof err), 0, "%s", err);
        char buf[256], *vals[1];
        st_job_values(&st, 0, vals, buf, sizeof buf);
        cr_expect_str_eq(vals[0], want[k], "study %d", k);
        st_job_values(&st, 0, vals, buf, sizeof buf); /* asked again, as the manifest row does */
        cr_expect_str_eq(vals[0], want[k], "study %d, again", k);
        st_study_free(&st);
    }
    free(dir);
}

Test(study, scene_base_sets_a_key_as_the_parser_reads_it)
{
    const char *base = "table:\n  kind: pool\nballs:\n  - {number: 0, at: [-0.6, 0.0]}\n  - {number: 1, at: [0.3, 0.01]}\n";
    scene_base *b = NULL;
    char err[1024];
    cr_assert_eq(scene_base_load(base, strlen(base), "scene", &b, err, sizeof err), 0, "%s", err);
    struct {
        const char *key, *value, *yaml;
    } cases[] = {
        {"shot.speed", "-1", "shot:\n  speed: -1\n"},
        {"shot.speed", "51", "shot:\n  speed: 51\n"},
        {"shot.aim", "400", "shot:\n  aim: 400\n"},
        {"shot.side", "abc", "shot:\n  side: abc\n"},
        {"shot.ball", "7", "shot:\n  ball: 7\n"},
        {"camera.fov", "200", "camera:\n  fov: 200\n"},
        {"camera.width", "0", "camera:\n  width: 0\n"},
        {"camera.eye", "[0, 0.15, 0]", "camera:\n  eye: [0, 0.15, 0]\n"},
        {"camera.eye", "[0, 1]", "camera:\n  eye: [0, 1]\n"},
        {"camera.shutter_angle", "180", "camera:\n  shutter_angle: 180\n"},
        {"camera.sensor.quality", "0", "camera:\n  sensor:\n    quality: 0\n"},
        {"camera.rolling_shutter.direction", "sideways", "camera:\n  rolling_shutter:\n    direction: sideways\n"},
        {"table.length", "20", "table:\n  kind: pool\n  length: 20\n"},
        {"table.kind", "snooker", "table:\n  kind: snooker\n"},
        {"physics.e_ball", "1.5", "physics:\n  e_ball: 1.5\n"},
        {"rack.jitter", "1", "rack:\n  jitter: 1\n"},
        {"rack.kind", "nine", "rack:\n  kind: nine\n"},
        {"sim.until", "-1", "sim:\n  until: -1\n"},
        {"sim.keyframe_tolerance", "1", "sim:\n  keyframe_tolerance: 1\n"},
        {"balls.1.at.1", "2000", NULL},
        {"balls.1.at", "[0.3, 0.01, 1e9]", NULL},
        {"balls.1.radius", "0", NULL},
        {"balls.1.at.0", "-0.6", NULL},
    };
    const char *balls_yaml[] = {"  - {number: 1, at: [0.3, 2000]}\n", "  - {number: 1, at: [0.3, 0.01, 1e9]}\n",
                                "  - {number: 1, at: [0.3, 0.01], radius: 0}\n", "  - {number: 1, at: [-0.6, 0.01]}\n"};
    int nballs_case = 0;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char yaml[1024];
        if (cases[i].yaml && !strncmp(cases[i].yaml, "table:", 6))
            snprintf(yaml, sizeof yaml, "%sballs:\n  - {number: 0, at: [-0.6, 0.0]}\n  - {number: 1, at: [0.3, 0.01]}\n",
                     cases[i].yaml);
        else if (cases[i].yaml)
            snprintf(yaml, sizeof yaml, "%s%s", base, cases[i].yaml);
        else
            snprintf(yaml, sizeof yaml, "table:\n  kind: pool\nballs:\n  - {number: 0, at: [-0.6, 0.0]}\n%s",
                     balls_yaml[nballs_case++]);
        scene want, got;
        char werr[1024] = "", gerr[1024] = "";
        int wrc = scene_load_string(yaml, strlen(yaml), "scene", &want, werr, sizeof werr);
        cr_assert(scene_base_can_set(b, cases[i].key, cases[i].value), "%s", cases[i].key);
        const char *k[1] = {cases[i].key}, *v[1] = {cases[i].value};
        int grc = scene_base_apply(b, 1, k, v, "scene", &got, gerr, sizeof gerr);
        cr_expect_eq(grc, wrc, "%s = %s: %d (%s) vs the parser's %d (%s)", cases[i].key, cases[i].value, grc, gerr, wrc, werr);
        cr_expect_neq(wrc, 0, "case %zu should be refused", i);
        if (grc && wrc) cr_expect_str_eq(without_place(gerr), without_place(werr), "%s = %s", cases[i].key, cases[i].value);
        if (!grc) scene_free(&got);
        if (!wrc) scene_free(&want);
    }
    /* good values: the parser's scene (the fields the keys set, the rack built from them, a ball
       resting on the bed at its new radius) */
    const char *k[5] = {"shot.speed", "rack.kind", "balls.0.radius", "camera.shutter", "rack.spot"};
    const char *v[5] = {"4.5", "nine", "0.03", "0.02", "[0.7, 0.01]"};
    const char *yaml = "table:\n  kind: pool\nshot:\n  speed: 4.5\nrack:\n  kind: nine\n  spot: [0.7, 0.01]\n"
                       "camera:\n  shutter: 0.02\nballs:\n  - {number: 0, at: [-0.6, 0.0], radius: 0.03}\n";
    const char *base2 = "table:\n  kind: pool\nballs:\n  - {number: 0, at: [-0.6, 0.0]}\n";
    scene_base *b2 = NULL;
    cr_assert_eq(scene_base_load(base2, strlen(base2), "scene", &b2, err, sizeof err), 0, "%s", err);
    scene want, got;
    cr_assert_eq(scene_load_string(yaml, strlen(yaml), "scene", &want, err, sizeof err), 0, "%s", err);
    cr_assert_eq(scene_base_apply(b2, 5, k, v, "scene", &got, err, sizeof err), 0, "%s", err);
    cr_expect_eq(got.shot.present, 1);
    cr_expect_eq(got.shot.speed, want.shot.speed);
    cr_expect_eq(got.camera.shutter, 0.02);
    cr_expect_eq(got.nballs, 10);
    cr_expect_eq(got.nballs, want.nballs);
    for (int i = 0; i < got.nballs && i < want.nballs; i++) {
        cr_expect_eq(got.balls[i].number, want.balls[i].number);
        cr_expect_eq(got.balls[i].radius, want.balls[i].radius);
        cr_expect(!memcmp(&got.balls[i].keys[0].p, &want.balls[i].keys[0].p, sizeof(vec3)), "ball %d", got.balls[i].number);
    }
    cr_expect_eq(got.balls[0].keys[0].p.z, 0.03, "the cue ball rests on the bed at its radius");
    scene_free(&got);
    scene_free(&want);
    /* what it does not set is for the YAML */
    cr_expect(!scene_base_can_set(b, "camera.shutter_curve", "[[0, 1], [1, 1]]"));
    cr_expect(!scene_base_can_set(b, "lights.0.center", "[0, 0, 2]"));
    cr_expect(!scene_base_can_set(b, "balls.2.at", "[0, 0]"), "no third listed ball");
    cr_expect(!scene_base_can_set(b, "shot.speed", "'3'"));
    cr_expect(!scene_base_can_set(b, "shot.speed", "3 # three"));
    scene_base_free(b);
    scene_base_free(b2);
}

/* ---- helpers for the program tests --------------------------------------------------------- */

/* 3 x 2 grid x 4 draws = 24 jobs; shot.speed -1 makes 8 of them fail. */
static const char *STUDY24 = "base: three.yaml\n"
                             "vary:\n"
                             "  shot.speed: [2, 5, -1]\n"
                             "  balls.1.at.1: [0.0, 0.02]\n"
                             "random:\n"
                             "  count: 4\n"
                             "  seed: 11\n"
                             "  set:\n"
                             "    shot.aim: {uniform: [-3, 3]}\n"
                             "    shot.side: {normal: [0, 0.1]}\n"
                             "    shot.follow: {choice: [-0.2, 0, 0.3]}\n"
                             "outputs: [summary, traj, events]\n";

static char *bin;

static void setup(void) { bin = tu_program("breakshot-study"); }
static void teardown(void) { free(bin); }

/* The manifest without its last column (wall_s), which is the one allowed to differ. */
static char *manifest_less_wall(const char *dir)
{
    char p[1024];
    snprintf(p, sizeof p, "%s/manifest.csv", dir);
    char *t = tu_read_file(p);
    if (!t) return NULL;
    char *out = malloc(strlen(t) + 1), *w = out;
    for (char *line = t; *line;) {
        char *end = strstr(line, "\r\n");
        if (!end) end = line + strlen(line);
        char *comma = end;
        while (comma > line && *comma != ',') comma--;
        memcpy(w, line, (size_t)(comma - line));
        w += comma - line;
        *w++ = '\n';
        line = *end ? end + 2 : end;
    }
    *w = 0;
    free(t);
    return out;
}

/* sha256sum of every output file (an independent SHA-256), by path. */
static char *outputs_listing(const char *dir)
{
    char cmd[1200], *out = NULL;
    snprintf(cmd, sizeof cmd, "cd '%s' && find jobs -type f | LC_ALL=C sort | xargs -r sha256sum", dir);
    cr_assert_eq(tu_run(cmd, &out), 0);
    return out;
}

/* The study folder DIR/NAME against a reference: its manifest less wall_s must be ref and, unless
 * refo is NULL, its outputs' sha256sum listing refo; what names the run in a failure. */
static void expect_study_equals(const char *dir, const char *name, const char *ref, const char *refo, const char *what)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    char *m = manifest_less_wall(path);
    cr_expect_not_null(m, "%s: no manifest", what);
    if (m) cr_expect_str_eq(m, ref, "%s: the manifests differ", what);
    if (refo) {
        char *o = outputs_listing(path);
        cr_expect_str_eq(o, refo, "%s: the outputs differ", what);
        free(o);
    }
    free(m);
}

static int run(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int run(const char *fmt, ...)
{
    char cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    char *out = NULL;
    int rc = tu_run(cmd, &out);
    if (rc != 0 && rc != 1) cr_log_info("%s\n%s", cmd, out);
    free(out);
    return rc;
}

/* mpirun in a sandbox: no network, any number of ranks on 2 cores, shared memory only. */
#define MPIRUN "OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none " \
               "OMPI_MCA_rmaps_base_oversubscribe=1 mpirun --oversubscribe --allow-run-as-root"

static int count_lines(const char *s, const char *needle)
{
    int n = 0;
    for (const char *p = s; (p = strstr(p, needle)); p++) n++;
    return n;
}

/* ---- the program --------------------------------------------------------------------------- */

TestSuite(study_cli, .init = setup, .fini = teardown, .timeout = 280);

/* Job j = grid point j / count, draw j % count; the grid's first key varies slowest; the k-th
 * key of random.set takes draws 2k (and 2k + 1 for normal) of SplitMix64(SplitMix64(seed) ^ j),
 * recomputed here from the formula in docs/study.md. */
static uint64_t mix(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}
static double draw(uint64_t seed, uint64_t j, uint64_t k)
{
    uint64_t s = mix(mix(seed) ^ j);
    return (double)(mix(s + k * 0x9E3779B97F4A7C15ull) >> 11) / 9007199254740992.0;
}

Test(study_cli, job_values_follow_the_documented_order_and_draws)
{
    char *dir = tu_tempdir();
    free(tu_write_file(dir, "three.yaml", TU_SCENE3));
    free(tu_write_file(dir, "s.yaml", STUDY24));
    char *out = NULL;
    cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' --dry-run -q s.yaml", dir, bin), 0, "%s", out);
    const char *line = strstr(out, "\r\n");
    cr_assert_not_null(line);
    cr_expect(!strncmp(out, "job,shot.speed,balls.1.at.1,shot.aim,shot.side,shot.follow\r\n", 60), "%s", out);
    const double speeds[3] = {2, 5, -1}, ys[2] = {0.0, 0.02}, follows[3] = {-0.2, 0, 0.3};
    int rows = 0;
    for (line += 2; *line; rows++) {
        long j;
        double sp, y, aim, side, fol;
        cr_assert_eq(sscanf(line, "%ld,%lf,%lf,%lf,%lf,%lf", &j, &sp, &y, &aim, &side, &fol), 6, "%s", line);
        cr_expect_eq(j, rows);
        long g = j / 4;
        cr_expect_eq(sp, speeds[g / 2], "job %ld speed", j);
        cr_expect_eq(y, ys[g % 2], "job %ld y", j);
        cr_expect_eq(aim, -3 + 6 * draw(11, (uint64_t)j, 0), "job %ld aim", j);
        double z = sqrt(-2 * log(1 - draw(11, (uint64_t)j, 2))) * cos(2 * PI * draw(11, (uint64_t)j, 3));
        cr_expect(fabs(side - 0.1 * z) <= 1e-15, "job %ld side %.17g vs %.17g", j, side, 0.1 * z);
        cr_expect_eq(fol, follows[(int)(draw(11, (uint64_t)j, 4) * 3)], "job %ld follow", j);
        line = strstr(line, "\r\n");
        cr_assert_not_null(line);
        line += 2;
    }
    cr_expect_eq(rows, 24);
    free(out);
    free(dir);
}

/* A varied key gives the trajectory of the scene file with that value written in by hand. */
Test(study_cli, override_equals_the_scene_written_by_hand)
{
    char *dir = tu_tempdir();
    free(tu_write_file(dir, "three.yaml", TU_SCENE3));
    free(tu_write_file(dir, "s.yaml", "base: three.yaml\nvary:\n  shot.speed: [4.25]\n  balls.2.at: [[0.45, -0.12]]\n"
                                      "  physics.mu_roll: [0.015]\noutputs: [traj, events]\n"));
    char text[2048];
    snprintf(text, sizeof text,
             "table:\n  kind: pool\nshot:\n  ball: 0\n  speed: 4.25\n  aim: 0\nsim:\n  until: 30\nballs:\n"
             "  - {number: 0, at: [-0.6, 0.0]}\n  - {number: 1, at: [0.3, 0.01]}\n  - {number: 2, at: [0.45, -0.12]}\n"
             "physics:\n  mu_roll: 0.015\n");
    free(tu_write_file(dir, "hand.yaml", text));
    char *sim = tu_program("breakshot-sim");
    cr_assert_eq(run("cd '%s' && '%s' s.yaml -o out -q", dir, bin), 0);
    cr_assert_eq(run("cd '%s' && '%s' hand.yaml -o hand.csv --events hand-events.csv", dir, sim), 0);
    cr_expect_eq(run("cd '%s' && cmp out/jobs/000000/traj.csv hand.csv && cmp out/jobs/000000/events.csv hand-events.csv",
                     dir),
                 0);
    /* the manifest's checksums are the files' SHA-256 (sha256sum, an independent one) */
    char *m = manifest_less_wall(strcat(strcpy(text, dir), "/out")), *l = outputs_listing(text);
    char h[65];
    cr_assert_eq(sscanf(l, "%64s", h), 1);
    cr_expect_not_null(strstr(m, h), "%s\n%s", m, l);
    free(m);
    free(l);
    free(sim);
    free(dir);
}

/* One study, every way of running it: the manifests less wall time and all outputs agree byte
 * for byte. */
Test(study_cli, identical_across_threads_ranks_and_shards)
{
    char *dir = tu_tempdir();
    free(tu_write_file(dir, "three.yaml", TU_SCENE3));
    free(tu_write_file(dir, "s.yaml", STUDY24));
    cr_assert_eq(run("cd '%s' && '%s' s.yaml -o t1 --threads 1 -q", dir, bin), 1);
    cr_assert_eq(run("cd '%s' && '%s' s.yaml -o t2 --threads 2 -q", dir, bin), 1);
    /* OpenMPI's own allocations are reported as leaks by the sanitized build, and mpirun of a
       sanitized binary outlasts the suite's timeout: the ranks are tested in the release build */
    int mpi = !getenv("BREAKSHOT_ASAN");
    for (int np = 1; np <= 3 && mpi; np++)
        cr_assert_eq(run("cd '%s' && " MPIRUN " -np %d '%s' s.yaml -o np%d -q", dir, np, bin, np), 1, "mpirun -np %d", np);
    for (int k = 0; k < 3; k++) cr_assert_eq(run("cd '%s' && '%s' s.yaml -o shard%d --shard %d/3 -q", dir, bin, k, k), 1);
    cr_assert_eq(run("cd '%s' && '%s' --merge shard0 shard1 shard2 -o merged -q", dir, bin), 1);
    char path[1024];
    snprintf(path, sizeof path, "%s/t1", dir);
    char *ref = manifest_less_wall(path), *refo = outputs_listing(path);
    cr_assert_not_null(ref);
    cr_expect_eq(count_lines(ref, "\n"), 25);
    cr_expect_eq(count_lines(ref, ",failed,"), 8);
    cr_expect_eq(count_lines(ref, ",ok,"), 16);
    cr_expect_eq(count_lines(refo, "jobs/"), 32, "16 ok jobs x traj, events:\n%s", refo);
    const char *others[] = {"t2", "np1", "np2", "np3", "merged"};
    for (int i = 0; i < 5; i++) {
        if (!mpi && others[i][0] == 'n') continue;
        expect_study_equals(dir, others[i], ref, refo, others[i]);
    }
    /* ranks really shared the work: np3 has journals of three ranks */
    char *ls = NULL;
    if (mpi) {
        tu_runf(&ls, "ls '%s/np3/.jobs'", dir);
        cr_expect(strstr(ls, "-00000-") && strstr(ls, "-00001-") && strstr(ls, "-00002-"), "%s", ls);
        free(ls);
    }
    /* a merge of shards that do not cover the study: exit 2, nothing written */
    char *msg = NULL;
    cr_expect_eq(tu_runf(&msg, "cd '%s' && '%s' --merge shard0 shard2 -o bad", dir, bin), 2);
    cr_expect(strstr(msg, "shard 1/3 is missing"), "%s", msg);
    free(msg);
    cr_expect_eq(tu_runf(&msg, "cd '%s' && '%s' --merge shard0 shard1 shard1 -o bad", dir, bin), 2);
    cr_expect(strstr(msg, "given twice"), "%s", msg);
    free(msg);
    snprintf(path, sizeof path, "%s/bad/manifest.csv", dir);
    cr_expect(!tu_exists(path));
    free(ref);
    free(refo);
    free(dir);
}

/* A merge whose shards are on another filesystem than -o (a tmpfs under /dev/shm): a file cannot
 * be hard-linked across filesystems (EXDEV), so each job file is copied; the merged study equals
 * the single run, file for file, and its files are copies (one link each), not links to the
 * shards'. Skipped where /dev/shm is missing or the same filesystem as the test's folder. */
static char merge_shm[] = "/dev/shm/breakshot-merge-XXXXXX";
/* the tmpfs folder goes whatever the test's end: a failed assertion ends the test early */
static void remove_merge_shm(void)
{
    if (strcmp(merge_shm + strlen(merge_shm) - 6, "XXXXXX") != 0) tu_runf(NULL, "rm -rf '%s'", merge_shm);
}
Test(study_cli, merge_copies_the_files_it_cannot_link, .fini = remove_merge_shm)
{
    char *dir = tu_tempdir();
    char *shm = merge_shm;
    struct stat a, b;
    if (!mkdtemp(shm)) cr_skip_test("no /dev/shm here");
    if (stat(dir, &a) != 0 || stat(shm, &b) != 0 || a.st_dev == b.st_dev)
        cr_skip_test("/dev/shm is the test folder's filesystem");
    free(tu_write_file(dir, "three.yaml", TU_SCENE3));
    free(tu_write_file(dir, "s.yaml", STUDY24));
    cr_assert_eq(run("cd '%s' && '%s' s.yaml -o t1 -q", dir, bin), 1);
    for (int k = 0; k < 3; k++)
        cr_assert_eq(run("cd '%s' && '%s' s.yaml -o '%s/shard%d' --shard %d/3 -q", dir, bin, shm, k, k), 1);
    cr_expect_eq(run("cd '%s' && '%s' --merge '%s/shard0' '%s/shard1' '%s/shard2' -o merged -q", dir, bin, shm, shm, shm),
                 1);
    char path[1024];
    snprintf(path, sizeof path, "%s/t1", dir);
    char *ref = manifest_less_wall(path), *refo = outputs_listing(path);
    cr_assert_not_null(ref);
    expect_study_equals(dir, "merged", ref, refo, "the merge across filesystems");
    char *listing = NULL;
    cr_assert_eq(tu_runf(&listing, "cd '%s/merged' && find jobs -type f -links +1", dir), 0);
    cr_expect_str_eq(listing, "", "files of the merge are links: %s", listing);
    free(listing), free(ref), free(refo), free(dir);
}

/* kill -9 at a job's outputs (before its journal line), after its journal line, from outside
 * while two threads run; a torn journal line and a damaged output: --resume ends with the same
 * manifest and outputs as an uninterrupted run, and runs only what it must. */
Test(study_cli, kill_and_resume)
{
    char *dir = tu_tempdir();
    free(tu_write_file(dir, "three.yaml", TU_SCENE3));
    free(tu_write_file(dir, "s.yaml", STUDY24));
    cr_assert_eq(run("cd '%s' && '%s' s.yaml -o ref -t 1 -q", dir, bin), 1);
    char path[1024], *out = NULL;
    snprintf(path, sizeof path, "%s/ref", dir);
    char *ref = manifest_less_wall(path), *refo = outputs_listing(path);
    const char *stage[2] = {"output", "journal"};
    for (int s = 0; s < 2; s++) {
        int rc = run("cd '%s' && BREAKSHOT_STUDY_CRASH=5:%s '%s' s.yaml -o c%d -t 1 -q", dir, stage[s], bin, s);
        cr_expect_eq(rc, 128 + SIGKILL, "crash at %s: exit %d", stage[s], rc);
        snprintf(path, sizeof path, "%s/c%d/manifest.csv", dir, s);
        cr_expect(!tu_exists(path), "no manifest after a kill");
        cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o c%d -t 2 --resume", dir, bin, s), 1);
        /* 4 jobs journaled before the crash at the output stage, 5 after it */
        char want[64];
        snprintf(want, sizeof want, "24 jobs (%d run now)", s ? 19 : 20);
        cr_expect(strstr(out, want), "%s: %s", want, out);
        free(out);
        char name[8], what[64];
        snprintf(name, sizeof name, "c%d", s);
        snprintf(what, sizeof what, "after the crash at %s", stage[s]);
        expect_study_equals(dir, name, ref, refo, what);
    }
    /* a torn journal line is ignored; a damaged output is made again; a complete study resumes
       to the same manifest, running nothing else */
    cr_assert_eq(run("cd '%s/c0' && printf '3\\t0.1\\t0\\tjobs/000003/traj.csv=00' >> .jobs/journal-000001-00000-000.log && "
                     "printf x >> jobs/000006/traj.csv",
                     dir),
                 0);
    cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o c0 --resume", dir, bin), 1);
    cr_expect(strstr(out, "24 jobs (9 run now)"), "the damaged job and the 8 failed ones: %s", out);
    free(out);
    expect_study_equals(dir, "c0", ref, refo, "a torn journal line and a damaged output, resumed");
    /* kill -9 from outside, some time into a 2-thread run of a longer study */
    free(tu_write_file(dir, "long.yaml", "base: three.yaml\nrandom:\n  count: 400\n  seed: 3\n  set:\n"
                                         "    shot.speed: {uniform: [1, 6]}\n    shot.aim: {uniform: [-5, 5]}\n"
                                         "outputs: [summary, traj]\n"));
    cr_assert_eq(run("cd '%s' && '%s' long.yaml -o lref -t 2 -q", dir, bin), 0);
    int rc = run("cd '%s' && ('%s' long.yaml -o lk -t 2 -q & pid=$!; "
                 "while [ $(cat lk/.jobs/journal-* 2>/dev/null | wc -l) -lt 30 ]; do sleep 0.01; done; "
                 "kill -9 $pid; wait $pid; echo \"killed $?\")",
                 dir, bin);
    (void)rc;
    cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' long.yaml -o lk -t 2 --resume", dir, bin), 0, "%s", out);
    cr_expect(!strstr(out, "(400 run now)"), "the resume ran every job again: %s", out);
    free(out);
    snprintf(path, sizeof path, "%s/lref", dir);
    char *lm = manifest_less_wall(path), *lo = outputs_listing(path);
    expect_study_equals(dir, "lk", lm, lo, "killed from outside, resumed");
    free(lm);
    free(lo);
    /* without --resume a folder holding a study is refused and kept */
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o c1", dir, bin), 2);
    cr_expect(strstr(out, "already holds a study; --resume continues it"), "%s", out);
    free(out);
    free(ref);
    free(refo);
    free(dir);
}

/* Bad parameters, the event cap and a write error fail their jobs, recorded with the message;
 * the other jobs go on; exit 1. */
Test(study_cli, failing_jobs_are_recorded)
{
    char *dir = tu_tempdir();
    free(tu_write_file(dir, "three.yaml", TU_SCENE3));
    free(tu_write_file(dir, "s.yaml", "base: three.yaml\nvary:\n  shot.speed: [2, -1, 3, 4]\noutputs: [summary, traj]\n"));
    /* job 3's trajectory cannot be renamed into place: a folder stands there (put there after a
       first run, since a new study refuses a folder with jobs/ in it; --resume reruns job 3) */
    char *out = NULL;
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o out -q", dir, bin), 1, "%s", out);
    free(out);
    cr_assert_eq(run("rm '%s/out/jobs/000003/traj.csv' && mkdir -p '%s/out/jobs/000003/traj.csv'", dir, dir), 0);
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o out -q --resume", dir, bin), 1, "%s", out);
    free(out);
    char path[1024];
    snprintf(path, sizeof path, "%s/out", dir);
    char *m = manifest_less_wall(path);
    cr_assert_not_null(m);
    cr_expect(strstr(m, "\n1,-1,failed,\"shot.speed: must not be negative, got -1\",,,,,,,,\n"), "%s", m);
    cr_expect(strstr(m, "\n3,4,failed,") && strstr(m, "traj.csv"), "%s", m);
    cr_expect(strstr(m, "\n0,2,ok,,jobs/000000/traj.csv,") && strstr(m, "\n2,3,ok,,jobs/000002/traj.csv,"), "%s", m);
    free(m);
    /* the event cap */
    free(tu_write_file(dir, "cap.yaml", "base: three.yaml\nmax_events: 3\nvary:\n  shot.speed: [2]\n"));
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' cap.yaml -o cap -q && cat cap/manifest.csv", dir, bin), 1);
    free(out);
    snprintf(path, sizeof path, "%s/cap", dir);
    m = manifest_less_wall(path);
    cr_expect(strstr(m, "0,2,failed,simulation: the event cap of 3 events was reached at t = "), "%s", m);
    free(m);
    free(dir);
}

/* A bad study file: FILE:LINE:COL and what is wrong, exit 2, before any work (no folder). */
Test(study_cli, bad_study_files)
{
    char *dir = tu_tempdir();
    free(tu_write_file(dir, "three.yaml", TU_SCENE3));
    struct {
        const char *text, *message;
    } cases[] = {
        {"base: three.yaml\noutputz: [summary]\n", "bad.yaml:2:1: unknown key 'outputz' in the study"},
        {"base: three.yaml\nvary:\n  camera.shuter: [0.1]\n",
         "bad.yaml:3:3: 'camera.shuter' is not a scene key: unknown key 'shuter' in camera"},
        {"base: three.yaml\nvary:\n  shot.speed.x: [1]\n", "bad.yaml:3:3: 'shot.speed.x': shot.speed in the base scene is a value"},
        {"base: three.yaml\nvary:\n  balls.5.at: [[0, 0]]\n", "bad.yaml:3:3: 'balls.5.at': balls is a list of 3 in the base scene"},
        {"base: three.yaml\nrandom:\n  count: 0\n", "bad.yaml:3:10: random.count: expected a whole number in [1, 1000000000], got 0"},
        {"base: three.yaml\nrandom:\n  count: 2\n  set:\n    shot.aim: {uniform: [3, 1]}\n",
         "bad.yaml:5:26: random.set.shot.aim.uniform: needs a <= b"},
        {"base: three.yaml\nrandom:\n  count: 2\n  set:\n    shot.aim: {gauss: [3, 1]}\n",
         "bad.yaml:5:16: unknown key 'gauss' in random.set.shot.aim"},
        {"base: three.yaml\noutputs: [summary, movie]\n", "bad.yaml:2:20: outputs: unknown output 'movie'"},
        {"base: three.yaml\nformat: tiff\n", "bad.yaml:2:9: format: expected exr, png or jpg"},
        {"base: nothere.yaml\n", "bad.yaml:1:7: base: "},
        {"base: three.yaml\nvary: [1, 2\n", "bad.yaml:3:1: YAML syntax"},
        {"base: three.yaml\nvary:\n  shot.speed: [1]\n  shot: [{speed: 2}]\n", "bad.yaml:4:3: 'shot' overlaps 'shot.speed'"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        tu_expect_study_refused(bin, dir, cases[i].text, cases[i].message, i);
    /* a bad usage */
    char *out = NULL;
    cr_expect_eq(tu_runf(&out, "'%s' --shard 3/3 x.yaml -o y", bin), 2);
    cr_expect(strstr(out, "--shard: expected K/N, whole numbers with 0 <= K < N <= 2000000000, got '3/3'"), "%s", out);
    free(out);
    cr_expect_eq(tu_runf(&out, "'%s' --help", bin), 0);
    cr_expect(strstr(out, "usage: breakshot-study STUDY.yaml -o DIR") && strstr(out, "Exit status"), "%s", out);
    free(out);
    cr_expect_eq(tu_runf(&out, "'%s' --version", bin), 0);
    cr_expect(!strncmp(out, "breakshot-study 0.", 18), "%s", out);
    free(out);
    free(dir);
}

/* A tiny render job: image, coverage, streaks and truth. The truth's expected streaks equal the
 * streak analyser's prediction (another implementation of the camera and the path), and its
 * velocities agree with the displacement across the shutter under constant deceleration:
 * p(close) - p(open) = S (v(open) + v(close)) / 2, to the keyframe tolerance. */
/* A tiny render job: image, coverage, streaks and truth. The cue ball is hit in its centre at
 * 2 m/s along 20 degrees, so it slides through the whole shutter (it rolls only after
 * 2 v0 / (7 mu_s g) = 0.29 s) with the constant deceleration mu_s g = 1.962 m/s^2. The truth must
 * give the position x0 + (v0 t - mu_s g t^2 / 2) u and velocity (v0 - mu_s g t) u at the shutter's
 * open and close: position to 2e-4 m (twice the keyframe tolerance), velocity to the slope error
 * of a keyframe chord, mu_s g h / 2 with h = sqrt(8 tol / (mu_s g)) = 0.02 s: 0.02 m/s. Its
 * expected streaks equal the streak analyser's prediction (another implementation of the camera
 * and the path) to 1e-9 px. */
Test(study_cli, render_job_truth)
{
    char *dir = tu_tempdir();
    free(tu_write_file(dir, "tiny.yaml", "camera:\n  eye: [-0.1, -0.3, 1.0]\n  look_at: [-0.1, 0.03, 0]\n  up: [0, 1, 0]\n"
                                         "  fov: 30\n  width: 96\n  height: 64\n  shutter_open: 0.05\n  shutter: 0.1\n  spp: 4\n"
                                         "table:\n  kind: pool\nshot:\n  ball: 0\n  speed: 2\n  aim: 20\n"
                                         "balls:\n  - {number: 0, at: [-0.3, 0.0]}\n  - {number: 1, at: [0.6, 0.3]}\n"));
    free(tu_write_file(dir, "s.yaml", "base: tiny.yaml\noutputs: [summary, image, coverage, streaks, truth]\nformat: png\n"));
    char *out = NULL;
    cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o out -t 1 -q", dir, bin), 0, "%s", out);
    free(out);
    char p[1024];
    snprintf(p, sizeof p, "%s/out/jobs/000000/truth.json", dir);
    char *truth = tu_read_file(p);
    snprintf(p, sizeof p, "%s/out/jobs/000000/streaks.json", dir);
    char *streaks = tu_read_file(p);
    cr_assert_not_null(truth);
    cr_assert_not_null(streaks);
    const char *b0 = strstr(truth, "{\"number\": 0");
    cr_assert_not_null(b0);
    const double a = 0.2 * 9.81, u[2] = {cos(20 * PI / 180), sin(20 * PI / 180)};
    const char *names[2] = {"\"open\"", "\"close\""};
    for (int e = 0; e < 2; e++) {
        double t = e ? 0.15 : 0.05, pos[3], vel[3];
        const char *q = strstr(b0, names[e]);
        cr_assert_not_null(q);
        cr_assert_eq(sscanf(strstr(q, "position_m"), "position_m\": [%lf, %lf, %lf]", &pos[0], &pos[1], &pos[2]), 3);
        cr_assert_eq(sscanf(strstr(q, "velocity_m_s"), "velocity_m_s\": [%lf, %lf, %lf]", &vel[0], &vel[1], &vel[2]), 3);
        double d = 2 * t - 0.5 * a * t * t, v = 2 - a * t;
        double want_p[2] = {-0.3 + d * u[0], d * u[1]};
        for (int i = 0; i < 2; i++) {
            cr_expect(fabs(pos[i] - want_p[i]) < 2e-4, "%s position %d: %.6f, physics %.6f", names[e], i, pos[i], want_p[i]);
            cr_expect(fabs(vel[i] - v * u[i]) < 0.02, "%s velocity %d: %.5f, physics %.5f", names[e], i, vel[i], v * u[i]);
        }
        cr_expect(fabs(pos[2] - 0.028575) < 1e-12 && vel[2] == 0, "on the bed");
    }
    double s0[2], s1[2], len, es0[2], es1[2], elen;
    const char *q = strstr(b0, "\"streak\"");
    cr_assert_eq(sscanf(q, "\"streak\": {\"start_px\": [%lf, %lf], \"end_px\": [%lf, %lf], \"length_px\": %lf", &s0[0], &s0[1],
                        &s1[0], &s1[1], &len),
                 5, "%s", q);
    const char *a0 = strstr(streaks, "\"ball\": 0");
    cr_assert_not_null(a0);
    const char *ex = strstr(a0, "\"expected\"");
    cr_assert_not_null(ex);
    cr_assert_eq(sscanf(strstr(ex, "\"end_px\""), "\"end_px\": [ %lf , %lf ]", &es1[0], &es1[1]), 2);
    cr_assert_eq(sscanf(strstr(ex, "\"length_px\""), "\"length_px\": %lf", &elen), 1);
    cr_assert_eq(sscanf(strstr(ex, "\"start_px\""), "\"start_px\": [ %lf , %lf ]", &es0[0], &es0[1]), 2);
    cr_expect(len > 15, "a streak of %g px", len);
    for (int i = 0; i < 2; i++) {
        cr_expect(fabs(s0[i] - es0[i]) < 1e-9, "start %d: %.12g vs %.12g", i, s0[i], es0[i]);
        cr_expect(fabs(s1[i] - es1[i]) < 1e-9, "end %d: %.12g vs %.12g", i, s1[i], es1[i]);
    }
    cr_expect(fabs(len - elen) < 1e-9, "length %.12g vs %.12g", len, elen);
    /* the verdict counts in the manifest add up to the scene's two balls, none failing */
    snprintf(p, sizeof p, "%s/out", dir);
    char *m = manifest_less_wall(p);
    cr_expect(strstr(m, "streaks_pass,streaks_fail,streaks_inconclusive,max_error_px\n"), "%s", m);
    const char *inv = strstr(m, "\n0,ok,");
    cr_assert_not_null(inv, "%s", m);
    inv = strstr(inv + 5, ",ok,");
    int pass = -1, fail = -1, inc = -1;
    cr_assert_not_null(inv, "%s", m);
    cr_expect_eq(sscanf(inv, ",ok,%d,%d,%d", &pass, &fail, &inc), 3, "%s", inv);
    cr_expect_eq(pass + fail + inc, 2, "%s", m);
    cr_expect_eq(fail, 0, "%s", m);
    free(m);
    free(truth);
    free(streaks);
    free(dir);
}

/* The jobs' scenes made from the parsed base (fast.c) against the YAML of every job
 * (BREAKSHOT_STUDY_YAML=1): the same manifest (values, status, messages, summaries, checksums)
 * and the same files, for keys of every kind the fast path sets, values out of range (a failed
 * job with the parser's message), two bad values in one job (the message names the first in the
 * scene file, as the parser does), a rack the cue ball overlaps, a listed ball's radius (its
 * resting height), and the camera's checks across keys (eye and look_at; camera.shutter on this
 * base, which gives shutter_angle, is refused before any job: test_truth.c and the door test). And the fast path was taken: --bench-time counts the scenes made each way. */
Test(study_cli, fast_path_equals_the_yaml_path)
{
    char *dir = tu_tempdir();
    free(tu_write_file(dir, "rack.yaml", "camera:\n  fps: 60\n  shutter_angle: 180\n  spp: 4\ntable:\n  kind: pool\n"
                                         "rack:\n  kind: nine\nshot:\n  speed: 6\n  aim: 0\nsim:\n  until: 20\n"
                                         "balls:\n  - {number: 0, at: [-0.9, 0.0]}\n"));
    free(tu_write_file(dir, "a.yaml", "base: rack.yaml\n"
                                      "vary:\n"
                                      "  rack.kind: [nine, eight]\n"
                                      "  rack.gap: [0, 0.0005, 0.5]\n"
                                      "  balls.0.at: [[-0.9, 0.0], [-0.9, 0.02, 0.03], [0.635, 0]]\n"
                                      "random:\n"
                                      "  count: 3\n"
                                      "  seed: 5\n"
                                      "  set:\n"
                                      "    shot.speed: {uniform: [-1, 8]}\n"
                                      "    shot.aim: {normal: [0, 1]}\n"
                                      "    balls.0.radius: {choice: [0.028575, 0.03]}\n"
                                      "    camera.fps: {choice: [60, 60, 0]}\n"
                                      "    physics.mu_roll: {uniform: [0.005, 0.02]}\n"
                                      "    sim.keyframe_tolerance: {choice: [0.0001, 0.0002]}\n"
                                      "    table.length: {choice: [2.54, 2.34]}\n"
                                      "outputs: [summary, traj, events, truth]\n"));
    free(tu_write_file(dir, "b.yaml", "base: rack.yaml\n"
                                      "vary:\n"
                                      "  camera.eye: [[0, -1.1, 0.55]]\n"
                                      "  camera.look_at: [[0, 0.15, 0], [0, -1.1, 0.55]]\n"
                                      "  balls.0.at.1: [0.05, 3000]\n"
                                      "outputs: [summary]\n"));
    free(tu_write_file(dir, "c.yaml", "base: rack.yaml\n"
                                      "vary:\n"
                                      "  camera.shutter_angle: [90, 720]\n"
                                      "  camera.up: [[0, 0, 1], [0, 0, 0]]\n"
                                      "  camera.rolling_shutter.readout: [0.5]\n"
                                      "  camera.sensor.exposure: [1, 20]\n"
                                      "  shot.elevation: [0, 30]\n"
                                      "outputs: [summary]\n"));
    /* the keys the fast path sets through the key table since issue 18: a cue strike (over the
       cue's defaults, the miscue limit after all the values), a pocket's hole, the friction and
       cushion models */
    free(tu_write_file(dir, "cue.yaml", "camera:\n  spp: 4\ntable:\n  kind: pool\nsim:\n  until: 20\n"
                                        "balls:\n  - {number: 0, at: [-0.9, 0.0]}\n  - {number: 1, at: [0.3, 0.1]}\n"));
    free(tu_write_file(dir, "d.yaml", "base: cue.yaml\n"
                                      "vary:\n"
                                      "  shot.cue.speed: [2.5, 30]\n"
                                      "  shot.cue.a: [0, 0.45]\n"
                                      "  shot.cue.b: [-0.45]\n"
                                      "  table.corner_hole.radius: [0.07, 0.2]\n"
                                      "  physics.cushion_model: [han, mathavan]\n"
                                      "  physics.ball_friction: [constant]\n"
                                      "  physics.mu_ball: [0.05]\n"
                                      "outputs: [summary, traj, events]\n"));
    const char *names[4] = {"a", "b", "c", "d"};
    const int njobs[4] = {54, 4, 16, 16};
    for (int k = 0; k < 4; k++) {
        char *fo = NULL, *yo = NULL;
        int frc = tu_runf(&fo, "cd '%s' && '%s' %s.yaml -o f%s -t 2 -q --bench-time", dir, bin, names[k], names[k]);
        int yrc = tu_runf(&yo, "cd '%s' && BREAKSHOT_STUDY_YAML=1 '%s' %s.yaml -o y%s -t 2 -q --bench-time", dir, bin,
                          names[k], names[k]);
        cr_expect_eq(frc, 1, "%s: some jobs fail: %s", names[k], fo);
        cr_expect_eq(yrc, frc);
        char path[1024];
        snprintf(path, sizeof path, "%s/f%s", dir, names[k]);
        char *fm = manifest_less_wall(path), *ff = outputs_listing(path);
        snprintf(path, sizeof path, "%s/y%s", dir, names[k]);
        char *ym = manifest_less_wall(path), *yf = outputs_listing(path);
        cr_assert_not_null(fm);
        cr_assert_not_null(ym);
        cr_expect_str_eq(fm, ym, "study %s: the manifests differ", names[k]);
        cr_expect_str_eq(ff, yf, "study %s: the outputs differ", names[k]);
        cr_expect_eq(count_lines(fm, "\n"), njobs[k] + 1, "%s", fm);
        /* every scene the parser accepts came from the parsed base (jobs failing in the simulation
           had their scene); none did with the YAML forced */
        int nfailed = count_lines(fm, ",failed,"), nsim = count_lines(fm, ",failed,\"simulation: "), nfast = -1, nyaml = -1;
        const char *sl = strstr(fo, "scenes: ");
        cr_assert_not_null(sl, "%s", fo);
        cr_assert_eq(sscanf(sl, "scenes: %d made from the parsed base, %d from", &nfast, &nyaml), 2, "%s", sl);
        cr_expect_eq(nfast, njobs[k] - nfailed + nsim, "%s: %s", names[k], sl);
        cr_expect(nfailed > 0 && (nfailed < njobs[k] || k == 1), "%s: %d failed", names[k], nfailed);
        sl = strstr(yo, "scenes: ");
        cr_assert_not_null(sl, "%s", yo);
        cr_expect(!strncmp(sl, "scenes: 0 made from the parsed base", 35), "%s", sl);
        if (k == 0) {
            cr_expect(strstr(fm, ",failed,\"rack.gap: must be at most 0.1 m, got 0.5\""), "%s", fm);
            cr_expect(strstr(fm, ",failed,\"camera.fps: must be in (0, 100000], got 0\""), "%s", fm);
            cr_expect(strstr(fm, ",failed,\"shot.speed: must not be negative, got -"), "%s", fm);
            cr_expect(strstr(fm, ",failed,\"ball 1 overlaps ball 0 (centres"), "%s", fm);
            /* a cue ball of radius 0.03 m resting at [-0.9, 0]: its own height, not the default's */
            cr_expect(nfast > 5 && nsim > 0, "%d fast, %d failed in the simulation", nfast, nsim);
        }
        if (k == 1) {
            cr_expect_eq(count_lines(fm, ",failed,camera: eye and look_at are the same point"), 2, "%s", fm);
            /* look_at and a ball out of range: the camera comes first in the file */
            cr_expect(!strstr(fm, "0.55]\",3000,failed,\"balls"), "%s", fm);
        }
        if (k == 2) {
            cr_expect(strstr(fm, ",failed,camera: up is parallel to the viewing direction"), "%s", fm);
            cr_expect(strstr(fm, ",failed,\"camera.shutter_angle: must be in (0, 360], got 720\""), "%s", fm);
            cr_expect(strstr(fm, ",failed,\"camera.sensor.exposure: must be in [-16, 16], got 20\""), "%s", fm);
            /* shutter_angle 720 and exposure 20 in one job: the parser names the first in the file */
            cr_expect(strstr(fm, "\n10,720,\"[0, 0, 1]\",0.5,20,0,failed,\"camera.shutter_angle: must be"), "%s", fm);
        }
        free(fm);
        free(ff);
        free(ym);
        free(yf);
        free(fo);
        free(yo);
    }
    free(dir);
}

/* Journal lines of short jobs without files are written in batches: a kill -9 loses the gathered
 * ones, and --resume runs their jobs again and ends with the manifest of an uninterrupted run. */
Test(study_cli, kill_and_resume_with_batched_journal_lines)
{
    char *dir = tu_tempdir();
    free(tu_write_file(dir, "three.yaml", TU_SCENE3));
    free(tu_write_file(dir, "s.yaml", "base: three.yaml\nrandom:\n  count: 120\n  seed: 9\n  set:\n"
                                      "    shot.speed: {uniform: [-0.5, 6]}\n    shot.aim: {uniform: [-5, 5]}\n"
                                      "outputs: [summary]\n"));
    cr_assert_eq(run("cd '%s' && '%s' s.yaml -o ref -t 1 -q", dir, bin), 1);
    const char *stage[2] = {"output", "journal"};
    for (int s = 0; s < 2; s++) {
        int rc = run("cd '%s' && BREAKSHOT_STUDY_CRASH=40:%s '%s' s.yaml -o k%d -t 1 -q", dir, stage[s], bin, s);
        cr_expect_eq(rc, 128 + SIGKILL, "crash at %s: exit %d", stage[s], rc);
        char *out = NULL;
        cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o k%d -t 2 --resume", dir, bin, s), 1, "%s", out);
        cr_expect(strstr(out, "120 jobs ("), "%s", out);
        free(out);
        char path[1024], name[8], what[64];
        snprintf(path, sizeof path, "%s/ref", dir);
        char *ref = manifest_less_wall(path);
        snprintf(name, sizeof name, "k%d", s);
        snprintf(what, sizeof what, "after the crash at %s", stage[s]);
        expect_study_equals(dir, name, ref, NULL, what);
        free(ref);
    }
    free(dir);
}
