/* test_fileio.c — atomic outputs (common/fileio.h): what a signal, a failed write or a partial set
 * of outputs leaves behind. The programs' own interrupt tests stop them mid-render, before any
 * output exists; these stop a process while its temporary file is open and half written. */
#include <criterion/criterion.h>
#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fileio.h"
#include "testutil.h"

/* Names in dir other than . and .., joined by spaces (malloc'd), and their count. */
static char *listing(const char *dir, int *count)
{
    DIR *d = opendir(dir);
    cr_assert(d, "cannot list %s", dir);
    char *out = calloc(1, 4096);
    *count = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        strncat(out, e->d_name, 4000 - strlen(out));
        strncat(out, " ", 4000 - strlen(out));
        (*count)++;
    }
    closedir(d);
    return out;
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) return NULL;
    char *buf = calloc(1, 256);
    size_t n = fread(buf, 1, 255, f);
    buf[n] = 0;
    fclose(f);
    return buf;
}

/* SIGTERM and SIGINT while a temporary file is open and written: the process dies of the signal,
 * the temporary file is gone, and the file the user had is untouched. The child reports over a
 * pipe once its temporary file exists, so the signal always lands while there is one to remove. */
static int half_a_file(void *ctx, int k, FILE *fp)
{
    int fd = *(int *)ctx;
    fputs("half a file\n", fp);
    fflush(fp);
    if (write(fd, "x", 1) != 1) _exit(4);
    for (;;) pause();
    return 0;
}

static void killed_while_writing(int sig)
{
    char *dir = tu_tempdir();
    char *path = tu_write_file(dir, "out.csv", "precious\n");
    int ready[2];
    cr_assert_eq(pipe(ready), 0);
    pid_t pid = fork();
    cr_assert(pid >= 0);
    if (pid == 0) {
        close(ready[0]);
        /* as a program started from a terminal has it: a background job of a shell without job
         * control inherits SIGINT ignored, and the clean-up keeps an ignored signal ignored */
        signal(sig, SIG_DFL);
        fileio_install_signal_cleanup();
        char err[256];
        const char *paths[1] = {path};
        fileio_write_all_streams(paths, 1, half_a_file, &ready[1], err, sizeof err);
        _exit(3);
    }
    close(ready[1]);
    char c;
    cr_assert_eq(read(ready[0], &c, 1), 1, "the child did not open its temporary file");
    close(ready[0]);
    int n;
    char *before = listing(dir, &n);
    cr_assert_eq(n, 2, "the temporary file exists before the signal: %s", before);
    cr_assert_eq(kill(pid, sig), 0);
    int status;
    cr_assert_eq(waitpid(pid, &status, 0), pid);
    cr_expect(WIFSIGNALED(status) && WTERMSIG(status) == sig, "the process dies of signal %d (status 0x%x)", sig,
              status);
    char *after = listing(dir, &n);
    cr_expect_eq(n, 1, "only the user's file is left: %s", after);
    char *text = slurp(path);
    cr_expect(text && !strcmp(text, "precious\n"), "the user's file is untouched: '%s'", text ? text : "(gone)");
    free(before);
    free(after);
    free(text);
    free(path);
    free(dir);
}

Test(fileio, sigterm_while_writing_removes_the_temporary_file) { killed_while_writing(SIGTERM); }
Test(fileio, sigint_while_writing_removes_the_temporary_file) { killed_while_writing(SIGINT); }

/* A set of outputs is committed together or not at all: with one temporary file missing, no
 * destination changes and every temporary file is removed. */
Test(fileio, commit_all_is_all_or_nothing)
{
    char *dir = tu_tempdir();
    char *a = tu_write_file(dir, "a.txt", "old a\n"), *b = tu_write_file(dir, "b.txt", "old b\n");
    char *ta = fileio_temp_name(a), *tb = fileio_temp_name(b);
    FILE *f = fopen(ta, "w");
    cr_assert(f);
    fputs("new a\n", f);
    fclose(f); /* tb is never written: its output failed */
    char *tmps[2] = {ta, tb};
    const char *paths[2] = {a, b};
    char err[512] = "";
    cr_expect_neq(fileio_commit_all(tmps, paths, 2, err, sizeof err), 0, "a missing output must fail the set");
    cr_expect(err[0] != 0, "with a message");
    char *ra = slurp(a), *rb = slurp(b);
    cr_expect_str_eq(ra, "old a\n");
    cr_expect_str_eq(rb, "old b\n");
    int n;
    char *names = listing(dir, &n);
    cr_expect_eq(n, 2, "no temporary file is left: %s", names);
    /* and with both written, both change */
    f = fopen(ta, "w");
    fputs("new a\n", f);
    fclose(f);
    f = fopen(tb, "w");
    fputs("new b\n", f);
    fclose(f);
    cr_expect_eq(fileio_commit_all(tmps, paths, 2, err, sizeof err), 0, "%s", err);
    free(ra);
    free(rb);
    ra = slurp(a);
    rb = slurp(b);
    cr_expect_str_eq(ra, "new a\n");
    cr_expect_str_eq(rb, "new b\n");
    free(names);
    names = listing(dir, &n);
    cr_expect_eq(n, 2, "%s", names);
    free(names);
    free(ra);
    free(rb);
    free(ta);
    free(tb);
    free(a);
    free(b);
    free(dir);
}
