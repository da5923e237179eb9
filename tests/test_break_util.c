/* test_break_util.c — the break's frames for the streak suites (test_break_util.h). */
#include "test_break_util.h"

#include <criterion/criterion.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "traj.h"

void tu_run_ok(const char *cmd)
{
    char *log = NULL;
    int rc = tu_run(cmd, &log);
    cr_assert_eq(rc, 0, "%s\n%s", cmd, log ? log : "");
    free(log);
}

void tu_break_traj(const char *dir, char *traj_path, size_t n)
{
    snprintf(traj_path, n, "%s/break.csv", dir);
    char *sim = tu_program("breakshot-sim"), *scene_path = tu_top("scenes/break.yaml"), cmd[2048];
    snprintf(cmd, sizeof cmd, "%s %s -o %s", sim, scene_path, traj_path);
    tu_run_ok(cmd);
    free(sim);
    free(scene_path);
}

void tu_load_with_traj(const char *scene_path, const char *traj_path, scene *s)
{
    char err[512];
    cr_assert_eq(scene_load(scene_path, s, err, sizeof err), 0, "%s", err);
    traj t;
    cr_assert_eq(traj_read(traj_path, &t, err, sizeof err), 0, "%s", err);
    cr_assert_eq(traj_apply(s, &t, traj_path, err, sizeof err), 0, "%s", err);
    traj_free(&t);
}

char *tu_break_scene(const char *dir, const char *traj_path, const char *camera, int w, int h, const char *spp_lines,
                     scene *s)
{
    char *text = tu_read_top("scenes/break-broadcast.yaml");
    static char out[16384];
    char *p = strstr(text, "  preset: broadcast\n"), *wl = strstr(text, "  width: 640\n"),
         *hl = strstr(text, "  height: 360\n"), *sl = strstr(text, "  spp: 16\n");
    cr_assert(p && wl && hl && sl && p < wl && wl < hl && hl < sl, "break-broadcast camera lines not found");
    snprintf(out, sizeof out, "%.*s%s%.*s  width: %d\n  height: %d\n%.*s%s%s", (int)(p - text), text,
             camera ? camera : "  preset: broadcast\n", (int)(wl - (p + 20)), p + 20, w, h, (int)(sl - (hl + 14)),
             hl + 14, spp_lines ? spp_lines : "  spp: 16\n", sl + 10);
    free(text);
    char *sc = tu_write_file(dir, "b.yaml", out);
    tu_load_with_traj(sc, traj_path, s);
    return sc;
}

void tu_break_render(const char *dir, const char *sc, const char *traj_path, double open, double shutter, int spp,
                     int seed, image_io_image *img)
{
    char *bin = tu_program("breakshot-render");
    char image[512], cmd[4096], err[512];
    snprintf(image, sizeof image, "%s/f.exr", dir);
    snprintf(cmd, sizeof cmd, "%s %s --traj %s -o %s --open %.17g --shutter %.17g --spp %d --seed %d --aov coverage -q",
             bin, sc, traj_path, image, open, shutter, spp, seed);
    tu_run_ok(cmd);
    free(bin);
    cr_assert_eq(image_io_read(image, img, err, sizeof err), 0, "%s", err);
}

streak_report *tu_break_analyse(const scene *s, const image_io_image *img, double open, double shutter)
{
    return tu_break_analyse_columns(s, img, open, shutter, 0);
}

streak_report *tu_break_analyse_columns(const scene *s, const image_io_image *img, double open, double shutter,
                                        int columns_only)
{
    char err[512];
    streak_options o = streak_default_options();
    o.columns_only = columns_only;
    o.open = open;
    o.shutter = shutter;
    o.curve = s->camera.curve;
    o.rolling = s->camera.rolling;
    streak_report *r = malloc(sizeof *r);
    cr_assert_not_null(r);
    cr_assert_eq(streak_analyse(s, img, &o, r, err, sizeof err), 0, "%s", err);
    return r;
}
