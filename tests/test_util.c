/* test_util.c — implementation of testutil.h (no tests here). */
#include <ftw.h>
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

void tu_scene(scene *s, int width, int height, int spp)
{
    scene_defaults(s);
    s->table.kind = SCENE_TABLE_CLOTH;
    s->camera.width = width;
    s->camera.height = height;
    s->camera.spp = spp;
}

static scene_ball *tu_add(scene *s, int number, int nkeys)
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
    scene_ball *b = tu_add(s, number, 1);
    b->keys[0].p = p;
}

void tu_ball_linear(scene *s, int number, double t0, vec3 p0, double t1, vec3 p1)
{
    scene_ball *b = tu_add(s, number, 2);
    b->keys[0].t = t0;
    b->keys[0].p = p0;
    b->keys[1].t = t1;
    b->keys[1].p = p1;
}
