/* journal.c — the study's journal: what lets a killed study resume.
 *
 * Every worker (a thread of a rank) appends one line per finished job to its own file
 * DIR/.jobs/journal-RUN-RANK-THREAD.log, with one write(2) of the whole line, after the job's
 * outputs have been renamed into place:
 *
 *     job TAB wall_s TAB failed TAB path=sha256;path=sha256 TAB manifest-row TAB fnv1a64 LF
 *
 * (the row with \\, TAB, LF and CR escaped). A line cut short by kill -9 has no LF or a wrong
 * FNV-1a checksum and is ignored: its job runs again. RUN numbers the runs of a folder (a resume
 * is a new run); when a job has records in several runs, the latest run's wins. No fsync: a
 * killed process loses nothing the kernel already has; a machine crash may lose the last
 * records, whose jobs then run again.
 *
 * Batches. A write(2) per line costs some 8 us (2-3 % of a 0.3 ms simulation job), so the lines
 * of short jobs that wrote no file are gathered and written together: when ST_JOURNAL_BATCH_BYTES
 * are gathered, when the oldest is ST_JOURNAL_BATCH_S old, when a job wrote files or took longer
 * than ST_JOURNAL_SHORT_JOB_S (then with the gathered lines before it), and at the end. A kill
 * loses the gathered lines, whose jobs (short, without files) run again on --resume; each write
 * holds whole lines, so what reaches the file is still whole lines and at most one torn one.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fileio.h"
#include "study.h"

static uint64_t fnv1a(const char *p, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; i++) h = (h ^ (unsigned char)p[i]) * 0x100000001b3ull;
    return h;
}

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int st_journal_open(st_journal *jn, const char *dir, int run, int rank, int thread, char *err, size_t errlen)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/.jobs/journal-%06d-%05d-%03d.log", dir, run, rank, thread);
    memset(jn, 0, sizeof *jn);
    /* a new run's file: created here, never opened through a link, never waited on (a FIFO of
       that name is refused, not opened for writing until a reader comes) */
    jn->fd = open(path, O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0644);
    if (jn->fd < 0) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    struct stat st;
    if (fstat(jn->fd, &st) || !S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: not a regular file; the journal is not written", path);
        close(jn->fd);
        jn->fd = -1;
        return -1;
    }
    int fl = fcntl(jn->fd, F_GETFL);
    if (fl >= 0) fcntl(jn->fd, F_SETFL, fl & ~O_NONBLOCK);
    return 0;
}

int st_journal_flush(st_journal *jn)
{
    const char *p = jn->buf;
    size_t left = jn->len;
    int rc = 0;
    while (left) {
        ssize_t w = write(jn->fd, p, left);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
            if (w == 0 || errno == ENOMEM) errno = EIO;
            rc = -1;
            break;
        }
        p += w;
        left -= (size_t)w;
    }
    jn->len = 0;
    return rc;
}

int st_journal_append(st_journal *jn, long j, const char *row, const st_result *r)
{
    size_t rl = strlen(row);
    size_t need = jn->len + 2 * rl + 128 + (size_t)r->nfiles * 140;
    if (need > jn->cap) {
        size_t nc = jn->cap ? jn->cap : 4096;
        while (nc < need) nc *= 2;
        char *nb = realloc(jn->buf, nc);
        if (!nb) return errno = ENOMEM, -1;
        jn->buf = nb;
        jn->cap = nc;
    }
    if (jn->len == 0) jn->first = mono();
    char *buf = jn->buf + jn->len;
    size_t cap = jn->cap - jn->len;
    size_t n = (size_t)snprintf(buf, cap, "%ld\t%.6f\t%d\t", j, r->wall_s, r->status);
    for (int i = 0; i < r->nfiles; i++)
        n += (size_t)snprintf(buf + n, cap - n, "%s%s=%s", i ? ";" : "", r->file_path[i], r->file_sha[i]);
    buf[n++] = '\t';
    for (const char *p = row; *p; p++) {
        char e = *p == '\\' ? '\\' : *p == '\t' ? 't' : *p == '\n' ? 'n' : *p == '\r' ? 'r' : 0;
        if (e) buf[n++] = '\\', buf[n++] = e;
        else buf[n++] = *p;
    }
    uint64_t h = fnv1a(buf, n);
    n += (size_t)snprintf(buf + n, cap - n, "\t%016llx\n", (unsigned long long)h);
    jn->len += n;
    if (r->nfiles || r->wall_s > ST_JOURNAL_SHORT_JOB_S || jn->len >= ST_JOURNAL_BATCH_BYTES ||
        mono() - jn->first >= ST_JOURNAL_BATCH_S)
        return st_journal_flush(jn);
    return 0;
}

int st_journal_close(st_journal *jn)
{
    int rc = 0;
    if (jn->fd >= 0) {
        rc = st_journal_flush(jn);
        if (close(jn->fd)) rc = -1;
    }
    free(jn->buf);
    memset(jn, 0, sizeof *jn);
    jn->fd = -1;
    return rc;
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

static int parse_line(char *line, size_t len, st_records *rec)
{
    /* the checksum covers everything before the last TAB */
    char *tab = NULL;
    for (size_t i = len; i-- > 0;)
        if (line[i] == '\t') {
            tab = line + i;
            break;
        }
    if (!tab || (size_t)(line + len - tab - 1) != 16) return 0;
    char *end = NULL;
    unsigned long long h = strtoull(tab + 1, &end, 16);
    if (end != line + len || h != fnv1a(line, (size_t)(tab - line))) return 0;
    *tab = 0;
    char *f[5];
    char *s = line;
    for (int i = 0; i < 5; i++) {
        f[i] = s;
        char *t = i < 4 ? strchr(s, '\t') : NULL;
        if (i < 4 && !t) return 0;
        if (t) *t = 0, s = t + 1;
    }
    long j = strtol(f[0], &end, 10);
    if (*end || end == f[0] || j < 0 || j >= rec->njobs) return 0;
    /* the row is the job's own: it starts with its number */
    size_t jl = strlen(f[0]);
    if (strncmp(f[4], f[0], jl) || f[4][jl] != ',') return 0;
    /* unescape the row */
    char *w = f[4];
    for (char *p = f[4]; *p; p++) {
        if (*p == '\\' && p[1]) {
            p++;
            *w++ = *p == 't' ? '\t' : *p == 'n' ? '\n' : *p == 'r' ? '\r' : *p;
        } else {
            *w++ = *p;
        }
    }
    *w = 0;
    char *row = strdup(f[4]), *files = strdup(f[3]);
    if (!row || !files) {
        free(row);
        free(files);
        return -1; /* memory: the reading fails (a record dropped would look like a lost one) */
    }
    free(rec->row[j]);
    free(rec->files[j]);
    rec->row[j] = row;
    rec->files[j] = files;
    double wall = strtod(f[1], NULL);
    rec->wall[j] = isfinite(wall) && wall >= 0 ? wall : 0;
    rec->failed[j] = f[2][0] == '1';
    return 0;
}

/* "journal-RUN-RANK-THREAD.log" as st_journal_open names it (digits of fixed widths, at least). */
static int journal_name(const char *name)
{
    int run, rank, thread, used = 0;
    if (sscanf(name, "journal-%6d-%5d-%3d.log%n", &run, &rank, &thread, &used) != 3 || used == 0 || name[used]) return 0;
    return run >= 0 && rank >= 0 && thread >= 0;
}

int st_records_read(const char *dir, long njobs, st_records *rec, char *err, size_t errlen)
{
    memset(rec, 0, sizeof *rec);
    rec->njobs = njobs;
    rec->row = calloc((size_t)njobs, sizeof *rec->row);
    rec->files = calloc((size_t)njobs, sizeof *rec->files);
    rec->wall = calloc((size_t)njobs, sizeof *rec->wall);
    rec->failed = calloc((size_t)njobs, 1);
    if (!rec->row || !rec->files || !rec->wall || !rec->failed) {
        snprintf(err, errlen, "out of memory for %ld job records", njobs);
        return -1;
    }
    char jdir[4200];
    snprintf(jdir, sizeof jdir, "%s/.jobs", dir);
    DIR *d = opendir(jdir);
    if (!d) return errno == ENOENT ? 0 : (snprintf(err, errlen, "%s: cannot read: %s", jdir, strerror(errno)), -1);
    char **names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!journal_name(e->d_name)) continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 16;
            char **nn = realloc(names, cap * sizeof *names);
            if (!nn) break;
            names = nn;
        }
        if (!(names[n] = strdup(e->d_name))) break;
        n++;
    }
    closedir(d);
    if (n) qsort(names, n, sizeof *names, cmp_str); /* zero-padded: run order, then rank, thread */
    int maxrun = 0;
    for (size_t i = 0; i < n && maxrun >= 0; i++) {
        int run = atoi(names[i] + 8);
        if (run > maxrun) maxrun = run;
        char path[4400];
        snprintf(path, sizeof path, "%s/%s", jdir, names[i]);
        free(names[i]);
        names[i] = NULL;
        /* a regular file only, opened without blocking: a FIFO or a link is refused */
        struct stat lst;
        if (lstat(path, &lst) || !S_ISREG(lst.st_mode)) {
            snprintf(err, errlen, "%s: not a regular file; a journal is one", path);
            maxrun = -1;
            break;
        }
        int fd = fileio_open_input(path, "journal", err, errlen);
        FILE *f = fd >= 0 ? fdopen(fd, "rb") : NULL;
        if (!f) {
            if (fd >= 0) close(fd), snprintf(err, errlen, "%s: out of memory", path);
            maxrun = -1;
            break;
        }
        char *line = NULL;
        size_t lcap = 0;
        ssize_t len;
        while ((len = getline(&line, &lcap, f)) > 0) {
            if (line[len - 1] != '\n') break; /* torn last line */
            if (parse_line(line, (size_t)len - 1, rec)) {
                snprintf(err, errlen, "%s: out of memory for the job records", path);
                maxrun = -1;
                break;
            }
        }
        free(line);
        fclose(f);
    }
    for (size_t i = 0; i < n; i++) free(names[i]);
    free(names);
    return maxrun;
}

void st_records_free(st_records *rec)
{
    for (long j = 0; j < rec->njobs; j++) {
        if (rec->row) free(rec->row[j]);
        if (rec->files) free(rec->files[j]);
    }
    free(rec->row);
    free(rec->files);
    free(rec->wall);
    free(rec->failed);
    memset(rec, 0, sizeof *rec);
}

int st_record_valid(const char *dir, const st_records *rec, long j)
{
    if (!rec->row[j]) return 0;
    char *files = strdup(rec->files[j] ? rec->files[j] : "");
    if (!files) return 0;
    int ok = 1;
    char *save = NULL;
    for (char *f = strtok_r(files, ";", &save); f && ok; f = strtok_r(NULL, ";", &save)) {
        char *eq = strchr(f, '=');
        if (!eq) {
            ok = 0;
            break;
        }
        *eq = 0;
        char hex[65], err[256];
        /* inside the folder only (the rule for paths): a record naming another file is not whole */
        int fd = st_open_in(dir, f, err, sizeof err);
        ok = fd >= 0 && st_sha256_fd(fd, hex) == 0 && !strcmp(hex, eq + 1);
        if (fd >= 0) close(fd);
    }
    free(files);
    return ok;
}

typedef struct {
    const st_study *s;
    const st_records *rec;
    long shard_k, shard_n;
} manifest_ctx;

static int manifest_rows(void *ctx, int k, FILE *f)
{
    (void)k;
    const manifest_ctx *m = ctx;
    char *hdr = st_manifest_header(m->s);
    if (!hdr) return errno = ENOMEM, -1;
    fprintf(f, "%s\r\n", hdr);
    free(hdr);
    for (long j = m->shard_k; j < m->s->njobs; j += m->shard_n)
        if (fprintf(f, "%s,%.3f\r\n", m->rec->row[j], m->rec->wall[j]) < 0) return -1;
    return 0;
}

int st_manifest_write(const char *dir, const st_study *s, const st_records *rec, long shard_k, long shard_n,
                      long *nfailed, char *err, size_t errlen)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/manifest.csv", dir);
    *nfailed = 0;
    for (long j = shard_k; j < s->njobs; j += shard_n) {
        if (!rec->row[j]) {
            snprintf(err, errlen, "%s: job %ld has no record; run again with --resume", path, j);
            return -1;
        }
        *nfailed += rec->failed[j];
    }
    /* common/fileio's one write sequence: a temporary sibling, checked, renamed over the name */
    manifest_ctx m = {s, rec, shard_k, shard_n};
    const char *paths[1] = {path};
    return fileio_write_all_streams(paths, 1, manifest_rows, &m, err, errlen) ? -1 : 0;
}
