/* fileio.c — atomic output files (see fileio.h). */
#include "fileio.h"

#include "status.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Registered temporary files, removed by the signal handler. Fixed size: a program has a handful
 * of outputs at most. Access from the handler is read-only. */
#define FILEIO_MAX_TEMPS 32
static char *g_temps[FILEIO_MAX_TEMPS]; /* slots taken and released with atomic operations:
                                            several threads may write outputs at once */

static void fileio_register(char *tmp)
{
    for (int i = 0; i < FILEIO_MAX_TEMPS; i++) {
        char *expected = NULL;
        if (__atomic_compare_exchange_n(&g_temps[i], &expected, tmp, 0, __ATOMIC_SEQ_CST, __ATOMIC_SEQ_CST)) return;
    }
}

static void fileio_forget(const char *tmp)
{
    for (int i = 0; i < FILEIO_MAX_TEMPS; i++) {
        char *expected = (char *)tmp;
        __atomic_compare_exchange_n(&g_temps[i], &expected, NULL, 0, __ATOMIC_SEQ_CST, __ATOMIC_SEQ_CST);
    }
}

static void fileio_on_signal(int sig)
{
    for (int i = 0; i < FILEIO_MAX_TEMPS; i++) {
        char *t = __atomic_load_n(&g_temps[i], __ATOMIC_SEQ_CST);
        if (t) unlink(t);
    }
    signal(sig, SIG_DFL);
    raise(sig);
}

void fileio_install_signal_cleanup(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = fileio_on_signal;
    sigemptyset(&sa.sa_mask);
    /* SIGINT and SIGHUP stay ignored where the caller ignores them (a background job, nohup) */
    int sigs[] = {SIGINT, SIGHUP, SIGTERM};
    for (int i = 0; i < 3; i++) {
        struct sigaction old;
        if (sigaction(sigs[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN && sigs[i] != SIGTERM) continue;
        sigaction(sigs[i], &sa, NULL);
    }
}

const char *fileio_ext(const char *path)
{
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    const char *dot = strrchr(base, '.');
    return (dot && dot != base) ? dot + 1 : "";
}

char *fileio_temp_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    size_t dirlen = slash ? (size_t)(slash - path + 1) : 0;
    const char *base = path + dirlen;
    const char *ext = fileio_ext(path);
    size_t stem = strlen(base) - (ext[0] ? strlen(ext) + 1 : 0);
    size_t n = strlen(path) + 64;
    char *tmp = malloc(n);
    if (!tmp) return NULL;
    snprintf(tmp, n, "%.*s.%.*s.tmp-%ld%s%s", (int)dirlen, path, (int)stem, base, (long)getpid(),
             ext[0] ? "." : "", ext);
    fileio_register(tmp);
    return tmp;
}

int fileio_commit(const char *tmp, const char *path, char *err, size_t errlen)
{
    if (rename(tmp, path) != 0) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        unlink(tmp);
        fileio_forget(tmp);
        return ST_IO;
    }
    fileio_forget(tmp);
    return 0;
}

int fileio_commit_all(char *const *tmps, const char *const *paths, int n, char *err, size_t errlen)
{
    for (int i = 0; i < n; i++)
        if (access(tmps[i], F_OK) != 0) {
            snprintf(err, errlen, "%s: was not written", paths[i]);
            for (int j = 0; j < n; j++) fileio_discard(tmps[j]);
            return -1;
        }
    for (int i = 0; i < n; i++)
        if (fileio_commit(tmps[i], paths[i], err, errlen) != 0) {
            for (int j = i + 1; j < n; j++) fileio_discard(tmps[j]);
            return -1;
        }
    return 0;
}

int fileio_check_writable(const char *path, char *err, size_t errlen)
{
    const char *slash = strrchr(path, '/');
    char dir[4096];
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else if (slash == path)
        snprintf(dir, sizeof dir, "/");
    else
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        snprintf(err, errlen, "%s: no such folder: %s", path, dir);
        return ST_IO;
    }
    if (access(dir, W_OK | X_OK) != 0) {
        snprintf(err, errlen, "%s: cannot create files in %s: %s", path, dir, strerror(errno));
        return ST_IO;
    }
    struct stat pst;
    if (stat(path, &pst) == 0 && S_ISDIR(pst.st_mode)) {
        snprintf(err, errlen, "%s: is a folder, not a file", path);
        return ST_IO;
    }
    return 0;
}

int fileio_write_bytes(const char *path, const void *data, size_t n, char *err, size_t errlen)
{
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) {
        snprintf(err, errlen, "%s", strerror(errno));
        return ST_IO;
    }
    const unsigned char *p = data;
    size_t done = 0;
    int e = 0;
    while (done < n) {
        ssize_t k = write(fd, p + done, n - done);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) {
            e = k < 0 ? errno : EIO;
            break;
        }
        done += (size_t)k;
    }
    if (close(fd) != 0 && e == 0) e = errno;
    if (e != 0) {
        unlink(path);
        snprintf(err, errlen, "%s", strerror(e));
        return ST_IO;
    }
    return 0;
}

void fileio_discard(const char *tmp)
{
    if (!tmp) return;
    unlink(tmp);
    fileio_forget(tmp);
}

int fileio_write_all(const char *const *paths, int n, fileio_write_fn write, void *ctx, char *err, size_t errlen)
{
    enum { MAX = FILEIO_MAX_TEMPS / 2 };
    char *tmps[MAX] = {0};
    if (n > MAX) {
        snprintf(err, errlen, "%s: more than %d outputs at once", paths[0], MAX);
        return ST_INPUT;
    }
    /* a folder that does not exist or cannot take files: said as such (naming it) before any
     * output is begun, not found as a temporary file that cannot be created */
    for (int k = 0; k < n; k++) {
        int wrc = fileio_check_writable(paths[k], err, errlen);
        if (wrc != 0) return wrc;
    }
    int rc = 0;
    for (int k = 0; k < n && rc == 0; k++) {
        tmps[k] = fileio_temp_name(paths[k]);
        char why[768] = "out of memory";
        if (!tmps[k]) {
            rc = ST_NOMEM;
        } else if ((rc = write(ctx, k, tmps[k], why, sizeof why)) != 0) {
            if (rc > 0) rc = ST_IO;
        }
        if (rc != 0) snprintf(err, errlen, "%s: not written (%s)", paths[k], why);
    }
    if (rc == 0 && fileio_commit_all(tmps, paths, n, err, errlen) != 0) rc = ST_IO;
    for (int k = 0; k < n; k++) {
        if (rc != 0 && tmps[k]) fileio_discard(tmps[k]);
        free(tmps[k]);
    }
    return rc;
}

typedef struct {
    fileio_stream_fn write;
    void *ctx;
} stream_ctx;

static int write_stream(void *ctx, int k, const char *tmp, char *why, size_t whylen)
{
    const stream_ctx *c = ctx;
    FILE *fp = fopen(tmp, "w");
    if (!fp) {
        snprintf(why, whylen, "cannot create %s: %s", tmp, strerror(errno));
        return ST_IO;
    }
    errno = 0;
    int bad = c->write(c->ctx, k, fp) != 0 || fflush(fp) != 0 || ferror(fp);
    int e = errno;
    if (fclose(fp) != 0 && !bad) bad = 1, e = errno;
    if (bad) snprintf(why, whylen, "%s", e ? strerror(e) : "write error");
    return bad ? ST_IO : 0;
}

int fileio_write_all_streams(const char *const *paths, int n, fileio_stream_fn write, void *ctx, char *err,
                             size_t errlen)
{
    stream_ctx c = {write, ctx};
    return fileio_write_all(paths, n, write_stream, &c, err, errlen);
}

/* ---- inputs -------------------------------------------------------------------------------- */

static const char *file_kind(mode_t m)
{
    if (S_ISFIFO(m)) return "a FIFO (named pipe)";
    if (S_ISDIR(m)) return "a folder";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
    if (S_ISSOCK(m)) return "a socket";
    return "of another kind";
}

int fileio_open_input(const char *path, const char *what, char *err, size_t errlen)
{
    /* O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer forever */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return ST_IO;
    }
    struct stat st;
    if (fstat(fd, &st) != 0) {
        snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno));
        close(fd);
        return ST_IO;
    }
    if (!S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: not a regular file (it is %s): the %s is read from regular files only", path,
                 file_kind(st.st_mode), what);
        close(fd);
        return -1;
    }
    int fl = fcntl(fd, F_GETFL);
    if (fl >= 0) fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    return fd;
}

int fileio_check_input(const char *path, const char *what, char *err, size_t errlen)
{
    int fd = fileio_open_input(path, what, err, errlen);
    if (fd < 0) return fd;
    close(fd);
    return 0;
}

int fileio_read_input(const char *path, const char *what, size_t max, char **data, size_t *len, char *err,
                      size_t errlen)
{
    *data = NULL;
    *len = 0;
    int fd = fileio_open_input(path, what, err, errlen);
    if (fd < 0) return fd;
    struct stat st;
    if (fstat(fd, &st) != 0 || st.st_size < 0 || (unsigned long long)st.st_size > (unsigned long long)max) {
        snprintf(err, errlen, "%s: the %s file is %lld bytes, more than the limit of %zu bytes", path, what,
                 (long long)st.st_size, max);
        close(fd);
        return ST_INPUT;
    }
    /* read to the end (the file may grow or shrink while we read): at most max + 1 bytes */
    size_t cap = (size_t)st.st_size + 1, n = 0;
    char *buf = malloc(cap + 1);
    if (!buf) {
        close(fd);
        snprintf(err, errlen, "%s: out of memory", path);
        return ST_NOMEM;
    }
    for (;;) {
        if (n == cap) {
            if (cap > max) break;
            size_t nc = cap * 2 > max + 1 ? max + 1 : cap * 2;
            char *nb = realloc(buf, nc + 1);
            if (!nb) {
                free(buf);
                close(fd);
                snprintf(err, errlen, "%s: out of memory", path);
                return ST_NOMEM;
            }
            buf = nb;
            cap = nc;
        }
        ssize_t r = read(fd, buf + n, cap - n);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) {
            snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno));
            free(buf);
            close(fd);
            return ST_INPUT;
        }
        if (r == 0) break;
        n += (size_t)r;
    }
    close(fd);
    if (n > max) {
        snprintf(err, errlen, "%s: the %s file is more than the limit of %zu bytes", path, what, max);
        free(buf);
        return ST_INPUT;
    }
    buf[n] = 0;
    *data = buf;
    *len = n;
    return 0;
}
