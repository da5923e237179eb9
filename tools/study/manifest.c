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
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fileio.h"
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
    if (*len == ST_CSV_FAILED) return;
    size_t tl = strlen(text);
    if (grow(buf, cap, *len + 2 * tl + 4)) { /* memory: the record is lost, not cut short */
        free(*buf);
        *buf = NULL;
        *cap = 0;
        *len = ST_CSV_FAILED;
        return;
    }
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

void st_job_dir_of(long njobs, long j, char *buf, size_t cap)
{
    int width = 6;
    for (long n = njobs - 1; n >= 1000000; n /= 10) width++;
    snprintf(buf, cap, "jobs/%0*ld", width, j);
}

void st_job_dir(const st_study *s, long j, char *buf, size_t cap) { st_job_dir_of(s->njobs, j, buf, cap); }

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
             {ST_OUT_OVERLAY, "overlay", "overlay.png"},  {ST_OUT_TRUTH, "truth", "truth.json"},
             /* the dataset (docs/dataset.md): its coverage .exr is the coverage output's file */
             {ST_OUT_DATASET, "ds_rgb", "rgb.png"},       {ST_OUT_DATASET, "ds_mask", "mask.png"},
             {ST_OUT_DATASET, "ds_npy", "coverage.npy"},  {ST_OUT_DATASET, "ds_frame", "frame.json"},
             {ST_OUT_DATASET, "ds_coco", "coco.json"}};
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) {
        unsigned want = f[i].bit == ST_OUT_COVERAGE ? ST_OUT_COVERAGE | ST_OUT_DATASET : f[i].bit;
        if (!(s->outputs & want)) continue;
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
    return len == ST_CSV_FAILED ? NULL : buf;
}

char *st_manifest_row(const st_study *s, long j, const st_result *r)
{
    char *buf = NULL;
    size_t len = 0, cap = 0;
    char num[64];
    snprintf(num, sizeof num, "%ld", j);
    st_csv_field(&buf, &len, &cap, num, 1);
    char vbuf[ST_VALUES_MAX];
    char *vals[ST_MAX_PARAMS];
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
    return len == ST_CSV_FAILED ? NULL : buf;
}

/* ---- files ----------------------------------------------------------------------------------
 *
 * The rule for paths (docs/study.md): every file a study, a merge or a resume reads or writes is
 * inside its folder. A path it takes from a journal or a shard's manifest is relative, made of
 * words of [A-Za-z0-9._-] (no empty, "." or ".." part), and no part of it below the folder is a
 * symbolic link (checked with lstat); a file it reads is a regular file (common/fileio's
 * fileio_open_input: opened without blocking, so a FIFO is refused, never waited on). */

int st_rel_path_ok(const char *rel)
{
    if (!rel || !*rel || *rel == '/' || strlen(rel) > 255) return 0;
    for (const char *p = rel; *p;) {
        const char *e = strchr(p, '/');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (n == 0 || (n == 1 && p[0] == '.') || (n == 2 && p[0] == '.' && p[1] == '.')) return 0;
        for (size_t i = 0; i < n; i++) {
            char c = p[i];
            if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
                  c == '-'))
                return 0;
        }
        if (!e) break;
        p = e + 1;
        if (!*p) return 0; /* a trailing slash */
    }
    return 1;
}

int st_path_in(const char *dir, const char *rel, char *out, size_t cap, char *err, size_t errlen)
{
    if (!st_rel_path_ok(rel)) {
        snprintf(err, errlen, "%s: '%.80s' is not a path inside the study folder (relative, no '..', plain names)", dir,
                 rel ? rel : "");
        return -1;
    }
    int n = snprintf(out, cap, "%s/%s", dir, rel);
    if (n < 0 || (size_t)n >= cap) {
        snprintf(err, errlen, "%s/%.80s: the path is too long", dir, rel);
        return -1;
    }
    /* every part below dir: not a symbolic link (a missing part is the caller's to find) */
    size_t base = strlen(dir) + 1;
    for (size_t i = base;; i++) {
        if (out[i] != '/' && out[i]) continue;
        char c = out[i];
        out[i] = 0;
        struct stat st;
        int link = lstat(out, &st) == 0 && S_ISLNK(st.st_mode);
        if (link) snprintf(err, errlen, "%s: a symbolic link inside the study folder; not followed", out);
        out[i] = c;
        if (link) return -1;
        if (!c) break;
    }
    return 0;
}

int st_open_in(const char *dir, const char *rel, char *err, size_t errlen)
{
    char path[4400];
    if (st_path_in(dir, rel, path, sizeof path, err, errlen)) return -1;
    int fd = fileio_open_input(path, "study folder's file", err, errlen);
    return fd < 0 ? -1 : fd;
}

struct buffer_out {
    const void *data;
    size_t len;
};

static int write_buffer(void *ctx, int k, FILE *fp)
{
    (void)k;
    const struct buffer_out *b = ctx;
    return b->len && fwrite(b->data, 1, b->len, fp) != b->len ? -1 : 0;
}

/* Through common/fileio's one sequence (temporary sibling, write, check, rename). */
int st_write_atomic(const char *path, const void *data, size_t len, char *err, size_t errlen)
{
    struct buffer_out b = {data, len};
    const char *paths[1] = {path};
    return fileio_write_all_streams(paths, 1, write_buffer, &b, err, errlen) ? -1 : 0;
}

int st_mkdirs(const char *path)
{
    char buf[4096];
    if (!*path || snprintf(buf, sizeof buf, "%s", path) >= (int)sizeof buf) return errno = ENAMETOOLONG, -1;
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/') continue;
        *p = 0;
        if (mkdir(buf, 0755) && errno != EEXIST) return -1;
        *p = '/';
    }
    if (mkdir(buf, 0755) && errno != EEXIST) return -1;
    struct stat st;
    return stat(buf, &st) == 0 && S_ISDIR(st.st_mode) ? 0 : (errno = ENOTDIR, -1);
}

int st_mkdirs_in(const char *dir, const char *rel)
{
    char buf[4400];
    if (!st_rel_path_ok(rel) || snprintf(buf, sizeof buf, "%s/%s", dir, rel) >= (int)sizeof buf) return errno = EINVAL, -1;
    for (size_t i = strlen(dir) + 1;; i++) {
        if (buf[i] != '/' && buf[i]) continue;
        char c = buf[i];
        buf[i] = 0;
        struct stat st;
        if (mkdir(buf, 0755) && errno != EEXIST) return -1;
        if (lstat(buf, &st) || !S_ISDIR(st.st_mode)) return errno = ENOTDIR, -1; /* a link or a file */
        buf[i] = c;
        if (!c) break;
    }
    return 0;
}

int st_dataset_annotations(const char *dir, char *const *rel, long n, char *err, size_t errlen)
{
    bs_dataset_coco *c = NULL;
    bs_error e;
    char path[4400];
    int rc = bs_dataset_coco_new(&c, &e) == BS_OK ? 0 : -1;
    for (long i = 0; !rc && i < n; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, rel[i]);
        if (bs_dataset_coco_add(c, path, &e) != BS_OK) rc = -1;
    }
    snprintf(path, sizeof path, "%s/annotations.json", dir);
    if (!rc && bs_dataset_coco_write(c, path, &e) != BS_OK) rc = -1;
    if (rc) snprintf(err, errlen, "%s", e.message);
    bs_dataset_coco_free(c);
    return rc;
}
