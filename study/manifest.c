/* manifest.c — the manifest's columns and rows (CSV, RFC 4180), the job's output files, and
 * atomic file writes.
 *
 * Columns: job, one per varied key (vary in file order, then random.set), status, message, a
 * pair <output>,<output>_sha256 per file output, then with `summary` the simulation's figures
 * (sim_events, ball_ball, cushion, pocketed, time_to_rest_s, invariants) and, when the study
 * measures streaks, their verdict counts and largest conclusive error; wall_s last. A row less
 * its wall time is a function of the study and the job only.
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "study.h"

static int grow(char **buf, size_t *cap, size_t need)
{
    if (need <= *cap) return 0;
    size_t nc = *cap ? *cap : 256;
    while (nc < need) nc *= 2;
    char *nb = realloc(*buf, nc);
    if (!nb) return -1;
    *buf = nb;
    *cap = nc;
    return 0;
}

void st_csv_field(char **buf, size_t *len, size_t *cap, const char *text, int first)
{
    size_t tl = strlen(text);
    if (grow(buf, cap, *len + 2 * tl + 4)) return;
    char *w = *buf + *len;
    if (!first) *w++ = ',';
    if (strpbrk(text, ",\"\r\n")) {
        *w++ = '"';
        for (const char *p = text; *p; p++) {
            if (*p == '"') *w++ = '"';
            *w++ = *p;
        }
        *w++ = '"';
    } else {
        memcpy(w, text, tl);
        w += tl;
    }
    *w = 0;
    *len = (size_t)(w - *buf);
}

static int wants_streaks(const st_study *s) { return (s->outputs & (ST_OUT_STREAKS | ST_OUT_OVERLAY)) != 0; }

void st_job_dir(const st_study *s, long j, char *buf, size_t cap)
{
    int width = 6;
    for (long n = s->njobs - 1; n >= 1000000; n /= 10) width++;
    snprintf(buf, cap, "jobs/%0*ld", width, j);
}

int st_job_files(const st_study *s, long j, char kind[][12], char path[][64])
{
    char dir[40];
    st_job_dir(s, j, dir, sizeof dir);
    int n = 0;
    struct {
        unsigned bit;
        const char *kind, *name;
    } f[] = {{ST_OUT_TRAJ, "traj", "traj.csv"},          {ST_OUT_EVENTS, "events", "events.csv"},
             {ST_OUT_IMAGE, "image", NULL},               {ST_OUT_COVERAGE, "coverage", "coverage.exr"},
             {ST_OUT_STREAKS, "streaks", "streaks.json"}, {ST_OUT_STREAKS, "streaks_csv", "streaks.csv"},
             {ST_OUT_OVERLAY, "overlay", "overlay.png"},  {ST_OUT_TRUTH, "truth", "truth.json"}};
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) {
        if (!(s->outputs & f[i].bit)) continue;
        snprintf(kind[n], 12, "%s", f[i].kind);
        if (f[i].name) snprintf(path[n], 64, "%s/%s", dir, f[i].name);
        else snprintf(path[n], 64, "%s/image.%s", dir, s->format);
        n++;
    }
    return n;
}

char *st_manifest_header(const st_study *s)
{
    char *buf = NULL;
    size_t len = 0, cap = 0;
    st_csv_field(&buf, &len, &cap, "job", 1);
    for (int i = 0; i < s->nvary; i++) st_csv_field(&buf, &len, &cap, s->vary[i].key, 0);
    for (int i = 0; i < s->nrand; i++) st_csv_field(&buf, &len, &cap, s->rand[i].key, 0);
    st_csv_field(&buf, &len, &cap, "status", 0);
    st_csv_field(&buf, &len, &cap, "message", 0);
    char kind[ST_MAX_FILES][12], path[ST_MAX_FILES][64];
    int nf = st_job_files(s, 0, kind, path);
    for (int i = 0; i < nf; i++) {
        char h[32];
        st_csv_field(&buf, &len, &cap, kind[i], 0);
        snprintf(h, sizeof h, "%.11s_sha256", kind[i]);
        st_csv_field(&buf, &len, &cap, h, 0);
    }
    if (s->outputs & ST_OUT_SUMMARY) {
        const char *c[] = {"sim_events", "ball_ball", "cushion", "pocketed", "time_to_rest_s", "invariants"}; /* not "events": that is the events file's column */
        for (int i = 0; i < 6; i++) st_csv_field(&buf, &len, &cap, c[i], 0);
        if (wants_streaks(s)) {
            const char *d[] = {"streaks_pass", "streaks_fail", "streaks_inconclusive", "max_error_px"};
            for (int i = 0; i < 4; i++) st_csv_field(&buf, &len, &cap, d[i], 0);
        }
    }
    st_csv_field(&buf, &len, &cap, "wall_s", 0);
    return buf;
}

char *st_manifest_row(const st_study *s, long j, const st_result *r)
{
    char *buf = NULL;
    size_t len = 0, cap = 0;
    char num[64];
    snprintf(num, sizeof num, "%ld", j);
    st_csv_field(&buf, &len, &cap, num, 1);
    char vbuf[16384];
    char *vals[128];
    st_job_values(s, j, vals, vbuf, sizeof vbuf);
    for (int i = 0; i < s->nvary + s->nrand; i++) st_csv_field(&buf, &len, &cap, vals[i], 0);
    st_csv_field(&buf, &len, &cap, r->status ? "failed" : "ok", 0);
    st_csv_field(&buf, &len, &cap, r->message, 0);
    char kind[ST_MAX_FILES][12], path[ST_MAX_FILES][64];
    int nf = st_job_files(s, j, kind, path);
    for (int i = 0; i < nf; i++) {
        int k = -1;
        for (int q = 0; q < r->nfiles; q++)
            if (!strcmp(r->file_kind[q], kind[i])) k = q;
        st_csv_field(&buf, &len, &cap, k >= 0 ? r->file_path[k] : "", 0);
        st_csv_field(&buf, &len, &cap, k >= 0 ? r->file_sha[k] : "", 0);
    }
    if (s->outputs & ST_OUT_SUMMARY) {
        long v[4] = {r->events, r->ball_ball, r->cushion, r->pocketed};
        for (int i = 0; i < 4; i++) {
            if (r->have_sim) snprintf(num, sizeof num, "%ld", v[i]);
            else num[0] = 0;
            st_csv_field(&buf, &len, &cap, num, 0);
        }
        num[0] = 0;
        if (r->have_sim && isfinite(r->time_to_rest)) st_format_double(r->time_to_rest, num, sizeof num);
        st_csv_field(&buf, &len, &cap, num, 0);
        st_csv_field(&buf, &len, &cap, r->have_sim ? r->invariants : "", 0);
        if (wants_streaks(s)) {
            int c[3] = {r->pass, r->fail, r->inconclusive};
            for (int i = 0; i < 3; i++) {
                if (r->have_render) snprintf(num, sizeof num, "%d", c[i]);
                else num[0] = 0;
                st_csv_field(&buf, &len, &cap, num, 0);
            }
            num[0] = 0;
            if (r->have_render && isfinite(r->max_error_px)) st_format_double(r->max_error_px, num, sizeof num);
            st_csv_field(&buf, &len, &cap, num, 0);
        }
    }
    return buf;
}

/* ---- files --------------------------------------------------------------------------------- */

static unsigned long temp_counter;
static pthread_mutex_t temp_lock = PTHREAD_MUTEX_INITIALIZER;

/* "dir/.name.tmp-PID-N.ext": hidden, unique per process and call, keeping the extension. */
void st_temp_name(const char *path, char *out, size_t cap);
void st_temp_name(const char *path, char *out, size_t cap)
{
    pthread_mutex_lock(&temp_lock);
    unsigned long n = ++temp_counter;
    pthread_mutex_unlock(&temp_lock);
    const char *slash = strrchr(path, '/');
    const char *name = slash ? slash + 1 : path;
    const char *dot = strrchr(name, '.');
    int dl = (int)(name - path);
    if (dot && dot != name)
        snprintf(out, cap, "%.*s.%.*s.tmp-%ld-%lu%s", dl, path, (int)(dot - name), name, (long)getpid(), n, dot);
    else
        snprintf(out, cap, "%.*s.%s.tmp-%ld-%lu", dl, path, name, (long)getpid(), n);
}

int st_write_atomic(const char *path, const void *data, size_t len, char *err, size_t errlen)
{
    char tmp[4200];
    st_temp_name(path, tmp, sizeof tmp);
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    const char *p = data;
    size_t left = len;
    while (left) {
        ssize_t w = write(fd, p, left);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
            snprintf(err, errlen, "%s: cannot write: %s", path, strerror(w < 0 ? errno : ENOSPC));
            close(fd);
            unlink(tmp);
            return -1;
        }
        p += w;
        left -= (size_t)w;
    }
    if (close(fd) || rename(tmp, path)) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        unlink(tmp);
        return -1;
    }
    return 0;
}

int st_mkdirs(const char *path)
{
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/') continue;
        *p = 0;
        if (mkdir(buf, 0755) && errno != EEXIST) return -1;
        *p = '/';
    }
    if (mkdir(buf, 0755) && errno != EEXIST) return -1;
    struct stat st;
    return stat(buf, &st) == 0 && S_ISDIR(st.st_mode) ? 0 : -1;
}
