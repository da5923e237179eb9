/* merge.c — a study folder's identity (DIR/.jobs/study.info) and --merge of shard folders.
 *
 * The merge is atomic: the merged folder is built in a temporary folder beside OUT (in OUT's
 * parent, so that the last step is one rename), ".NAME.merge-tmp-PID", and renamed to OUT only
 * when every file is in it and the manifest written; any failure (a full disk among them) removes
 * the temporary folder and leaves OUT as it was. OUT must not exist or be an empty folder: a merge
 * never writes into a folder that holds something (another study's manifest, say).
 *
 * What the shards say is checked, not trusted (docs/study.md, "The rule for paths"): study.info's
 * numbers are in range, every shard's manifest has the first one's header, each row is one of its
 * shard's jobs, and a file column names exactly the file the study writes for that job
 * (jobs/NNNNNN/NAME, no "..", no link followed), read as a regular file (a FIFO is refused) whose
 * SHA-256 is the manifest's. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fileio.h"
#include "status.h"
#include "study.h"

/* ---- study.info ---------------------------------------------------------------------------- */

/* A whole number of at most 10 digits, no sign, in [lo, hi]: 0 or -1. */
static int whole(const char *s, size_t n, long lo, long hi, long *out)
{
    if (n == 0 || n > 10) return -1;
    long v = 0;
    for (size_t i = 0; i < n; i++) {
        if (s[i] < '0' || s[i] > '9') return -1;
        v = 10 * v + (s[i] - '0');
    }
    if (v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

int st_parse_shard(const char *text, long *k, long *n)
{
    const char *slash = strchr(text, '/');
    if (!slash) return -1;
    long kk, nn;
    if (whole(text, (size_t)(slash - text), 0, ST_MAX_SHARDS - 1, &kk) ||
        whole(slash + 1, strlen(slash + 1), 1, ST_MAX_SHARDS, &nn) || kk >= nn)
        return -1;
    *k = kk, *n = nn;
    return 0;
}

long st_shard_jobs(long njobs, long k, long n) { return k < njobs ? (njobs - 1 - k) / n + 1 : 0; }

int st_info_read(const char *dir, st_info *info, char *err, size_t errlen)
{
    char path[4200], *text = NULL;
    size_t len = 0;
    memset(info, 0, sizeof *info);
    snprintf(path, sizeof path, "%s/.jobs/study.info", dir);
    struct stat st;
    if (lstat(path, &st) && errno == ENOENT) {
        snprintf(err, errlen, "%s: no such file", path);
        return 1; /* no study here */
    }
    char rerr[512];
    if (st_path_in(dir, ".jobs/study.info", path, sizeof path, err, errlen)) return -1;
    int rc = fileio_read_input(path, "study.info", 65536, &text, &len, rerr, sizeof rerr);
    if (rc) {
        snprintf(err, errlen, "%s", rerr);
        return rc == ST_NOMEM || rc == ST_IO ? -2 : -1;
    }
    int got = 0;
    for (char *line = text; line && *line;) {
        char *nl = strchr(line, '\n');
        size_t ll = nl ? (size_t)(nl - line) : strlen(line);
        if (ll > 13 && !strncmp(line, "study_sha256=", 13)) {
            int ok = ll == 13 + 64;
            for (size_t i = 13; ok && i < ll; i++) ok = (line[i] >= '0' && line[i] <= '9') || (line[i] >= 'a' && line[i] <= 'f');
            if (ok) memcpy(info->hash, line + 13, 64), info->hash[64] = 0, got |= 1;
            else got |= 8;
        } else if (ll > 5 && !strncmp(line, "jobs=", 5)) {
            if (whole(line + 5, ll - 5, 1, ST_MAX_JOBS, &info->njobs) == 0) got |= 2;
            else got |= 8;
        } else if (ll > 6 && !strncmp(line, "shard=", 6)) {
            char sh[32];
            if (ll - 6 < sizeof sh) {
                memcpy(sh, line + 6, ll - 6);
                sh[ll - 6] = 0;
            } else {
                sh[0] = 0;
            }
            if (st_parse_shard(sh, &info->k, &info->n) == 0) got |= 4;
            else got |= 8;
        }
        line = nl ? nl + 1 : NULL;
    }
    free(text);
    if (got != 7) {
        snprintf(err, errlen, "%s: not a study's (study_sha256=64 hex digits, jobs=1..%ld and shard=K/N with 0 <= K < N <= %ld)",
                 path, (long)ST_MAX_JOBS, (long)ST_MAX_SHARDS);
        return -1;
    }
    return 0;
}

/* ---- merge ---------------------------------------------------------------------------------- */

/* Split one CSV record (RFC 4180) starting at *p; fields into out (malloc'd), returns the count,
 * -1 at the end of the text, -2 when memory ran out. */
static int csv_record(const char **p, char ***out)
{
    const char *s = *p;
    if (!*s) return -1;
    int n = 0, cap = 16;
    char **f = malloc((size_t)cap * sizeof *f);
    if (!f) return -2;
    for (;;) {
        size_t len = 0, fc = 64;
        char *fld = malloc(fc);
        if (!fld) goto nomem;
        if (*s == '"') {
            s++;
            for (;;) {
                if (!*s) break;
                if (*s == '"' && s[1] == '"') s++;
                else if (*s == '"') {
                    s++;
                    break;
                }
                if (len + 2 > fc) {
                    char *nf = realloc(fld, fc *= 2);
                    if (!nf) goto nomem_fld;
                    fld = nf;
                }
                fld[len++] = *s++;
            }
        }
        while (*s && *s != ',' && *s != '\r' && *s != '\n') {
            if (len + 2 > fc) {
                char *nf = realloc(fld, fc *= 2);
                if (!nf) goto nomem_fld;
                fld = nf;
            }
            fld[len++] = *s++;
        }
        fld[len] = 0;
        if (n == cap) {
            char **nf = realloc(f, (size_t)(cap *= 2) * sizeof *f);
            if (!nf) goto nomem_fld;
            f = nf;
        }
        f[n++] = fld;
        if (*s == ',') {
            s++;
            continue;
        }
        if (*s == '\r') s++;
        if (*s == '\n') s++;
        break;
    nomem_fld:
        free(fld);
    nomem:
        for (int i = 0; i < n; i++) free(f[i]);
        free(f);
        return -2;
    }
    *p = s;
    *out = f;
    return n;
}

static void free_fields(char **f, int n)
{
    for (int i = 0; i < n; i++) free(f[i]);
    free(f);
}

static int rm_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)st, (void)flag, (void)ftw;
    remove(path);
    return 0;
}

/* Remove the temporary folder and what is in it (links are removed, not followed). */
static void remove_tree(const char *dir) { nftw(dir, rm_entry, 16, FTW_DEPTH | FTW_PHYS); }

/* from_fd (at its start) into a new file `to` (O_EXCL: nothing is unlinked or overwritten). */
static int copy_fd(int from_fd, const char *to)
{
    if (lseek(from_fd, 0, SEEK_SET) != 0) return -1;
    int out = open(to, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (out < 0) return -1;
    char buf[65536];
    int rc = 0;
    for (;;) {
        ssize_t n = read(from_fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            rc = n < 0 ? -1 : 0;
            break;
        }
        for (ssize_t off = 0; off < n && rc == 0;) {
            ssize_t w = write(out, buf + off, (size_t)(n - off));
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) {
                if (w == 0) errno = ENOSPC;
                rc = -1;
            } else {
                off += w;
            }
        }
        if (rc) break;
    }
    int e = errno;
    if (close(out) && !rc) rc = -1, e = errno;
    errno = e;
    return rc;
}

/* Is OUT free for a merge (absent, or an empty folder)? 0, or -1 with the reason. */
static int out_free(const char *out, char *err, size_t errlen)
{
    struct stat st;
    if (lstat(out, &st)) {
        if (errno == ENOENT) return 0;
        snprintf(err, errlen, "%s: %s", out, strerror(errno));
        return -1;
    }
    if (!S_ISDIR(st.st_mode)) {
        snprintf(err, errlen, "-o %s: not a folder", out);
        return -1;
    }
    int fd = open(out, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) {
        snprintf(err, errlen, "%s: %s", out, strerror(errno));
        return -1;
    }
    /* empty: only . and .. */
    DIR *d = fdopendir(fd);
    int entries = 0;
    if (d) {
        struct dirent *e;
        while ((e = readdir(d)))
            if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) entries++;
        closedir(d);
    } else {
        close(fd);
    }
    if (entries) {
        snprintf(err, errlen, "-o %s: the folder holds files; --merge writes a new folder (or an empty one) and "
                 "overwrites nothing", out);
        return -1;
    }
    return 0;
}

typedef struct {
    char **row;
    long n, cap;
} shard_rows;

static int grow_rows(shard_rows *r)
{
    if (r->n < r->cap) return 0;
    long nc = r->cap ? 2 * r->cap : 64;
    char **nr = realloc(r->row, (size_t)nc * sizeof *nr);
    if (!nr) return -1;
    r->row = nr;
    r->cap = nc;
    return 0;
}

/* job j's row: its shard's (j mod N), the (j / N)-th */
#define ROW(j) (sr[of_k[(j) % info0.n]].row[(j) / info0.n])

int st_merge(char **dirs, int ndirs, const char *out, int quiet)
{
    char err[4600];
    st_info info0 = {0}, *info = calloc((size_t)ndirs, sizeof *info);
    unsigned char *seen = NULL;
    if (!info) {
        fprintf(stderr, "breakshot-study: --merge: out of memory\n");
        return 1;
    }
    int status = 0;
    for (int i = 0; i < ndirs && !status; i++) {
        int r = st_info_read(dirs[i], &info[i], err, sizeof err);
        if (r > 0) {
            fprintf(stderr, "breakshot-study: --merge: %s is not a study folder (no .jobs/study.info)\n", dirs[i]);
            status = 2;
        } else if (r < 0) {
            fprintf(stderr, "breakshot-study: --merge: %s\n", err);
            status = r == -2 ? 1 : 2;
        } else if (i == 0) {
            info0 = info[0];
            if (info0.n > ST_MAX_MERGE) {
                fprintf(stderr, "breakshot-study: --merge: %s is shard %ld/%ld; at most %d shards are merged\n", dirs[0],
                        info0.k, info0.n, ST_MAX_MERGE);
                status = 2;
            } else if (!(seen = calloc((size_t)info0.n, 1))) {
                fprintf(stderr, "breakshot-study: --merge: out of memory\n");
                status = 1;
            }
        }
        if (status) break;
        if (strcmp(info[i].hash, info0.hash) || info[i].njobs != info0.njobs) {
            fprintf(stderr, "breakshot-study: --merge: %s holds another study (or another version of it) than %s\n", dirs[i],
                    dirs[0]);
            status = 2;
        } else if (info[i].n != info0.n) {
            fprintf(stderr, "breakshot-study: --merge: %s is shard %ld/%ld, %s is of %ld shards\n", dirs[i], info[i].k,
                    info[i].n, dirs[0], info0.n);
            status = 2;
        } else if (seen[info[i].k]) {
            fprintf(stderr, "breakshot-study: --merge: shard %ld/%ld given twice (%s)\n", info[i].k, info[i].n, dirs[i]);
            status = 2;
        } else {
            seen[info[i].k] = 1;
        }
    }
    for (long k = 0; !status && k < info0.n; k++)
        if (!seen[k]) {
            fprintf(stderr, "breakshot-study: --merge: shard %ld/%ld is missing\n", k, info0.n);
            status = 2;
        }
    free(seen);
    if (!status && out_free(out, err, sizeof err)) {
        fprintf(stderr, "breakshot-study: --merge: %s\n", err);
        status = 2;
    }
    if (status) {
        free(info);
        return status;
    }
    long njobs = info0.njobs, nfailed = 0;
    /* the temporary folder beside OUT: OUT's parent, ".NAME.merge-tmp-PID" */
    char tmp[4300], parent[4200];
    snprintf(parent, sizeof parent, "%s", out);
    size_t pl = strlen(parent);
    while (pl > 1 && parent[pl - 1] == '/') parent[--pl] = 0;
    char *slash = strrchr(parent, '/');
    const char *name = slash ? slash + 1 : parent;
    if (slash == parent) snprintf(tmp, sizeof tmp, "/.%s.merge-tmp-%ld", name, (long)getpid());
    else if (slash) snprintf(tmp, sizeof tmp, "%.*s/.%s.merge-tmp-%ld", (int)(slash - parent), parent, name, (long)getpid());
    else snprintf(tmp, sizeof tmp, ".%s.merge-tmp-%ld", name, (long)getpid());
    /* each shard's rows in its job order (j = K, K + N, ...), as many as its manifest holds: the
       memory follows the files, not study.info's job count */
    shard_rows *sr = calloc((size_t)ndirs, sizeof *sr);
    int *of_k = malloc((size_t)info0.n * sizeof *of_k);
    char *header = NULL;
    if (!sr || !of_k) {
        fprintf(stderr, "breakshot-study: --merge: out of memory\n");
        free(sr);
        free(of_k);
        free(info);
        return 1;
    }
    for (int i = 0; i < ndirs; i++) of_k[info[i].k] = i;
    if (mkdir(tmp, 0755) || st_mkdirs_in(tmp, ".jobs")) {
        fprintf(stderr, "breakshot-study: --merge: %s: cannot create: %s\n", tmp, strerror(errno));
        free(sr);
        free(of_k);
        free(info);
        return 1;
    }
    int ncols = 0;
    for (int i = 0; i < ndirs && !status; i++) {
        char mp[4400], *text = NULL;
        size_t len;
        if (st_path_in(dirs[i], "manifest.csv", mp, sizeof mp, err, sizeof err) ||
            fileio_read_input(mp, "manifest", (size_t)1 << 40, &text, &len, err, sizeof err)) {
            fprintf(stderr, "breakshot-study: --merge: %s (did the shard finish?)\n", err);
            status = 1;
            break;
        }
        const char *p = text, *rec_start = p;
        char **f;
        int nf = csv_record(&p, &f);
        if (nf == -2) fprintf(stderr, "breakshot-study: --merge: out of memory\n"), status = 1;
        if (nf > 0) {
            size_t hl = (size_t)(p - rec_start);
            if (i == 0) {
                header = strndup(rec_start, hl);
                ncols = nf;
                if (!header) fprintf(stderr, "breakshot-study: --merge: out of memory\n"), status = 1;
            } else if (strlen(header) != hl || strncmp(header, rec_start, hl)) {
                fprintf(stderr, "breakshot-study: --merge: %s: its header is not %s's\n", mp, dirs[0]);
                status = 2;
            }
            free_fields(f, nf);
        } else if (nf == -1) {
            fprintf(stderr, "breakshot-study: --merge: %s: empty\n", mp);
            status = 2;
        }
        long k = info[i].k, n = info[i].n, expect = st_shard_jobs(njobs, k, n), got = 0;
        while (!status) {
            rec_start = p;
            nf = csv_record(&p, &f);
            if (nf == -1) break;
            if (nf == -2) {
                fprintf(stderr, "breakshot-study: --merge: out of memory\n");
                status = 1;
                break;
            }
            char *end = NULL;
            errno = 0;
            long j = strtol(f[0], &end, 10);
            if (nf != ncols || *end || end == f[0] || errno || got >= expect || j != k + got * n) {
                fprintf(stderr, "breakshot-study: --merge: %s: a row that is not the next of shard %ld/%ld's jobs\n", mp, k, n);
                status = 2;
            } else if (grow_rows(&sr[i]) || !(sr[i].row[sr[i].n] = strndup(rec_start, (size_t)(p - rec_start)))) {
                fprintf(stderr, "breakshot-study: --merge: out of memory\n");
                status = 1;
            } else {
                sr[i].n++;
                got++;
            }
            free_fields(f, nf);
        }
        free(text);
        if (!status && got != expect) {
            fprintf(stderr, "breakshot-study: --merge: %s has %ld of the shard's %ld jobs\n", mp, got, expect);
            status = 1;
        }
    }
    /* the output files: the columns whose next one is named <name>_sha256 */
    char **h = NULL, **coco = NULL; /* the dataset's COCO files, for annotations.json */
    int nh = 0, status_col = -1, has_coco = 0;
    long ncoco = 0;
    if (!status) {
        const char *p = header;
        nh = csv_record(&p, &h);
        if (nh < 0) fprintf(stderr, "breakshot-study: --merge: out of memory\n"), status = 1, nh = 0;
        for (int q = 0; q < nh; q++) {
            if (!strcmp(h[q], "status")) status_col = q;
            if (!strcmp(h[q], "ds_coco")) has_coco = 1;
        }
        if (has_coco && !(coco = malloc((size_t)(njobs > 0 ? njobs : 1) * sizeof *coco)))
            fprintf(stderr, "breakshot-study: --merge: out of memory\n"), status = 1;
    }
    for (long j = 0; j < njobs && !status; j++) {
        const char *r = ROW(j);
        char **f;
        int nf = csv_record(&r, &f);
        if (nf < 0) {
            fprintf(stderr, "breakshot-study: --merge: out of memory\n");
            status = 1;
            break;
        }
        if (status_col >= 0 && status_col < nf && !strcmp(f[status_col], "failed")) nfailed++;
        int src = 0;
        for (int i = 0; i < ndirs; i++)
            if (j % info[i].n == info[i].k) src = i;
        char jobdir[40];
        st_job_dir_of(njobs, j, jobdir, sizeof jobdir);
        size_t jl = strlen(jobdir);
        for (int q = 0; q + 1 < nf && q + 1 < nh && !status; q++) {
            char want[80];
            snprintf(want, sizeof want, "%.60s_sha256", h[q]);
            if (strcmp(h[q + 1], want) || !f[q][0]) continue;
            /* the rule for paths: exactly jobs/NNNNNN/NAME of this job, inside the shard's folder */
            const char *rel = f[q];
            if (strncmp(rel, jobdir, jl) || rel[jl] != '/' || strchr(rel + jl + 1, '/') || !st_rel_path_ok(rel)) {
                fprintf(stderr, "breakshot-study: --merge: %s/manifest.csv: job %ld's %s is '%.80s', not a file of %s/\n",
                        dirs[src], j, h[q], rel, jobdir);
                status = 2;
                break;
            }
            char from[4400], to[4400], hex[65];
            int fd = st_open_in(dirs[src], rel, err, sizeof err);
            if (fd < 0) {
                fprintf(stderr, "breakshot-study: --merge: %s\n", err);
                status = 1;
                break;
            }
            snprintf(from, sizeof from, "%s/%s", dirs[src], rel);
            snprintf(to, sizeof to, "%s/%s", tmp, rel);
            if (st_sha256_fd(fd, hex) || strcmp(hex, f[q + 1])) {
                fprintf(stderr, "breakshot-study: --merge: %s: missing or not the file the manifest lists\n", from);
                status = 1;
            } else if (st_mkdirs_in(tmp, jobdir) || (link(from, to) && copy_fd(fd, to))) {
                fprintf(stderr, "breakshot-study: --merge: %s: cannot write: %s\n", to, strerror(errno));
                status = 1;
            } else if (has_coco && !strcmp(h[q], "ds_coco") && !(coco[ncoco++] = strdup(rel))) {
                fprintf(stderr, "breakshot-study: --merge: out of memory\n");
                status = 1;
            }
            close(fd);
        }
        free_fields(f, nf);
    }
    if (h) free_fields(h, nh);
    /* the dataset's annotations.json, made again from the jobs' COCO files (as a single run makes it) */
    if (!status && has_coco && st_dataset_annotations(tmp, coco, ncoco, err, sizeof err)) {
        fprintf(stderr, "breakshot-study: --merge: %s\n", err);
        status = 1;
    }
    for (long q = 0; q < ncoco; q++) free(coco[q]);
    free(coco);
    char mp[4400];
    snprintf(mp, sizeof mp, "%s/manifest.csv", out);
    if (!status) {
        size_t total = strlen(header);
        for (long j = 0; j < njobs; j++) total += strlen(ROW(j));
        char *all = malloc(total + 1), *w = all, info_text[1024], ip[4400], tp[4400];
        if (!all) {
            fprintf(stderr, "breakshot-study: --merge: out of memory\n");
            status = 1;
        } else {
            w += sprintf(w, "%s", header);
            for (long j = 0; j < njobs; j++) w += sprintf(w, "%s", ROW(j));
            int il = snprintf(info_text, sizeof info_text, "merged=%d shards\nstudy_sha256=%s\njobs=%ld\nshard=0/1\n", ndirs,
                              info0.hash, njobs);
            snprintf(ip, sizeof ip, "%s/.jobs/study.info", tmp);
            snprintf(tp, sizeof tp, "%s/manifest.csv", tmp);
            if (st_write_atomic(ip, info_text, (size_t)il, err, sizeof err) || st_write_atomic(tp, all, total, err, sizeof err)) {
                fprintf(stderr, "breakshot-study: --merge: %s\n", err);
                status = 1;
            } else if (rename(tmp, out)) {
                fprintf(stderr, "breakshot-study: --merge: %s: cannot rename the merged folder %s to it: %s\n", out, tmp,
                        strerror(errno));
                status = 1;
            }
            free(all);
        }
    }
    if (status) remove_tree(tmp);
    if (!status && !quiet) printf("breakshot-study: merged %d shards: %ld jobs, %ld failed; %s\n", ndirs, njobs, nfailed, mp);
    if (!status && nfailed) status = 1;
    for (int i = 0; i < ndirs; i++) {
        for (long q = 0; q < sr[i].n; q++) free(sr[i].row[q]);
        free(sr[i].row);
    }
    free(sr);
    free(of_k);
    free(header);
    free(info);
    return status;
}
