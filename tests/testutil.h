/* testutil.h — helpers shared by the tests: temporary folders, running the programs, scenes
 * built in code. */
#ifndef BREAKSHOT_TESTUTIL_H
#define BREAKSHOT_TESTUTIL_H

#include <stddef.h>

#include "scene.h"

/* A fresh temporary folder (malloc'd path), removed with its contents when the process exits. */
char *tu_tempdir(void);

/* Write text to dir/name; returns the malloc'd path. */
char *tu_write_file(const char *dir, const char *name, const char *text);

/* Path of a program built by the Makefile (BREAKSHOT_BIN), malloc'd. */
char *tu_program(const char *name);

/* Path of a file in the source tree (BREAKSHOT_TOP or "."), malloc'd. */
char *tu_top(const char *rel);

/* Run a shell command; returns its exit status (or -1); stdout+stderr go to *output
 * (malloc'd, NUL-terminated) when output is not NULL. */
int tu_run(const char *cmd, char **output);

int tu_exists(const char *path);
/* The whole file at path as a NUL-terminated string (free it), or NULL if it cannot be opened. */
char *tu_read_file(const char *path);

/* Start a scene of defaults on a plain cloth, no balls, the given image size and spp. */
void tu_scene(scene *s, int width, int height, int spp);

/* Add a ball at rest (centre p) or moving linearly from p0 at t0 to p1 at t1. */
void tu_ball_static(scene *s, int number, vec3 p);
void tu_ball_linear(scene *s, int number, double t0, vec3 p0, double t1, vec3 p1);

#endif
