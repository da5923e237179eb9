/* test_util.c — implementation of testutil.h (no tests here). */
#include <criterion/criterion.h>
#include <ftw.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "testutil.h"

/* The temporary folders of this process, removed with everything in them when it exits (each
 * Criterion test runs in a worker process of its own, which ends with exit()). */
#define TU_MAX_TEMPDIRS 64
static char tu_dirs[TU_MAX_TEMPDIRS][32];
static int tu_ndirs;
static pid_t tu_owner;

static int tu_remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)st;
    (void)flag;
    (void)ftw;
    remove(path);
    return 0;
}

static void tu_remove_tempdirs(void)
{
    if (getpid() != tu_owner) return; /* a forked child leaves its parent's folders alone */
    for (int i = 0; i < tu_ndirs; i++) nftw(tu_dirs[i], tu_remove_entry, 16, FTW_DEPTH | FTW_PHYS);
    tu_ndirs = 0;
}

char *tu_tempdir(void)
{
    char tmpl[] = "/tmp/breakshot-test-XXXXXX";
    char *d = mkdtemp(tmpl);
    if (!d) return NULL;
    if (tu_owner != getpid()) { /* first folder of this process */
        tu_owner = getpid();
        tu_ndirs = 0;
        atexit(tu_remove_tempdirs);
    }
    if (tu_ndirs < TU_MAX_TEMPDIRS) snprintf(tu_dirs[tu_ndirs++], sizeof tu_dirs[0], "%s", d);
    return strdup(d);
}

char *tu_write_file(const char *dir, const char *name, const char *text)
{
    size_t n = strlen(dir) + strlen(name) + 2;
    char *p = malloc(n);
    snprintf(p, n, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
    return p;
}

char *tu_program(const char *name)
{
    const char *bin = getenv("BREAKSHOT_BIN");
    if (!bin) bin = "build/bin";
    size_t n = strlen(bin) + strlen(name) + 2;
    char *p = malloc(n);
    snprintf(p, n, "%s/%s", bin, name);
    return p;
}

char *tu_top(const char *rel)
{
    const char *top = getenv("BREAKSHOT_TOP");
    if (!top) top = ".";
    size_t n = strlen(top) + strlen(rel) + 2;
    char *p = malloc(n);
    snprintf(p, n, "%s/%s", top, rel);
    return p;
}

int tu_run(const char *cmd, char **output)
{
    /* timeout 300 sh -c '(cmd) 2>&1', the command's quotes escaped: a program that hangs is
     * killed (status 124) rather than outliving the test that started it */
    size_t n = 4 * strlen(cmd) + 64;
    char *full = malloc(n), *o = full;
    o += sprintf(o, "timeout 300 sh -c '(");
    for (const char *c = cmd; *c; c++) {
        if (*c == '\'') {
            memcpy(o, "'\\''", 4);
            o += 4;
        } else {
            *o++ = *c;
        }
    }
    sprintf(o, ") 2>&1'");
    FILE *p = popen(full, "r");
    free(full);
    if (!p) return -1;
    size_t cap = 4096, len = 0;
    char *buf = malloc(cap);
    size_t r;
    while ((r = fread(buf + len, 1, cap - len - 1, p)) > 0) {
        len += r;
        if (cap - len < 2) buf = realloc(buf, cap *= 2);
    }
    buf[len] = 0;
    int st = pclose(p);
    if (output)
        *output = buf;
    else
        free(buf);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int tu_runf(char **output, const char *fmt, ...)
{
    char cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    return tu_run(cmd, output);
}

int tu_run_program(const char *name, const char *args, char **output)
{
    char *bin = tu_program(name);
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s %s", bin, args);
    free(bin);
    return tu_run(cmd, output);
}

void tu_render_ok(const char *args)
{
    char *log = NULL;
    int rc = tu_run_program("breakshot-render", args, &log);
    cr_assert_eq(rc, 0, "breakshot-render %s\n%s", args, log ? log : "");
    free(log);
}

int tu_same_bytes(const char *a, const char *b)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "cmp -s %s %s", a, b);
    return tu_run(cmd, NULL) == 0;
}

void tu_expect_study_refused(const char *bin, const char *dir, const char *text, const char *message, size_t i)
{
    free(tu_write_file(dir, "bad.yaml", text));
    char *out = NULL;
    int rc = tu_runf(&out, "cd '%s' && '%s' bad.yaml -o out%zu -q", dir, bin, i);
    cr_expect_eq(rc, 2, "case %zu: exit %d: %.600s", i, rc, out);
    cr_expect(strstr(out, message) != NULL, "case %zu: want '%s', got: %.600s", i, message, out);
    char p[2048];
    snprintf(p, sizeof p, "%s/out%zu", dir, i);
    struct stat st;
    cr_expect(lstat(p, &st) != 0, "case %zu: the study folder was created", i);
    free(out);
}

int tu_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

char *tu_read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    size_t got = fread(b, 1, (size_t)n, f);
    b[got] = 0;
    fclose(f);
    return b;
}

char *tu_read_top(const char *rel)
{
    char *path = tu_top(rel);
    char *text = tu_read_file(path);
    cr_assert_not_null(text, "%s", path);
    free(path);
    return text;
}

const char TU_SCENE3[] = "table:\n"
                         "  kind: pool\n"
                         "shot:\n"
                         "  ball: 0\n"
                         "  speed: 3\n"
                         "  aim: 0\n"
                         "sim:\n"
                         "  until: 30\n"
                         "balls:\n"
                         "  - {number: 0, at: [-0.6, 0.0]}\n"
                         "  - {number: 1, at: [0.3, 0.01]}\n"
                         "  - {number: 2, at: [0.5, -0.1]}\n";

void tu_scene(scene *s, int width, int height, int spp)
{
    scene_defaults(s);
    s->table.kind = SCENE_TABLE_CLOTH;
    s->camera.width = width;
    s->camera.height = height;
    s->camera.spp = spp;
}

scene_ball *tu_ball_add(scene *s, int number, int nkeys)
{
    scene_ball *b = &s->balls[s->nballs++];
    memset(b, 0, sizeof *b);
    b->number = number;
    b->radius = SCENE_BALL_RADIUS;
    b->nkeys = nkeys;
    b->keys = calloc((size_t)nkeys, sizeof *b->keys);
    for (int i = 0; i < nkeys; i++) b->keys[i].q = q_identity();
    return b;
}

void tu_ball_static(scene *s, int number, vec3 p)
{
    scene_ball *b = tu_ball_add(s, number, 1);
    b->keys[0].p = p;
}

void tu_ball_linear(scene *s, int number, double t0, vec3 p0, double t1, vec3 p1)
{
    scene_ball *b = tu_ball_add(s, number, 2);
    b->keys[0].t = t0;
    b->keys[0].p = p0;
    b->keys[1].t = t1;
    b->keys[1].p = p1;
}

void tu_camera_look(scene *s, vec3 eye, vec3 look_at, double fov_deg, int width, int height)
{
    s->camera.eye = eye;
    s->camera.look_at = look_at;
    s->camera.up = v3(0, 0, 1);
    s->camera.fov = fov_deg * PI / 180.0;
    s->camera.width = width;
    s->camera.height = height;
}

void tu_scene_near_camera(scene *s)
{
    scene_defaults(s);
    s->nballs = 0;
    tu_camera_look(s, v3(0, -0.9, 0.5), v3(0, 0, 0), 30.0, 160, 120);
}

double tu_coverage_sum(const render_image *img, int channel, double *cx, double *cy)
{
    double sum = 0, sx = 0, sy = 0;
    for (int j = 0; j < img->height; j++)
        for (int i = 0; i < img->width; i++) {
            double a = img->cov[((size_t)j * (size_t)img->width + (size_t)i) * (size_t)img->ncov + (size_t)channel];
            sum += a;
            sx += a * (i + 0.5);
            sy += a * (j + 0.5);
        }
    if (cx) *cx = sum > 0 ? sx / sum : (double)NAN;
    if (cy) *cy = sum > 0 ? sy / sum : (double)NAN;
    return sum;
}

table_geometry tu_table_geometry(void)
{
    scene_table t;
    table_defaults(&t);
    table_geometry g;
    char err[256];
    cr_assert_eq(table_build(&t, &g, err, sizeof err), 0, "%s", err);
    return g;
}

streak_report *tu_streak_analyse(const scene *s, const image_io_image *img, double shutter)
{
    streak_options o = streak_default_options();
    o.open = 0.0;
    o.shutter = shutter;
    streak_report *r = malloc(sizeof *r);
    char err[256];
    cr_assert_eq(streak_analyse(s, img, &o, r, err, sizeof err), 0, "%s", err);
    return r;
}

const bs_streak_ball *tu_streak_ball(const streak_report *r, int number)
{
    for (int i = 0; i < r->pub.nballs; i++)
        if (r->pub.balls[i].ball == number) return &r->pub.balls[i];
    cr_assert_fail("ball %d not in the report", number);
    return NULL;
}
