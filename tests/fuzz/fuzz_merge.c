/* fuzz_merge.c — breakshot-study's --merge and --resume over shard folders made from the input.
 *
 * The input is a list of entries separated by a line "%%": each entry is a path line then the
 * file's bytes. The path (under s0/ or s1/, plain names, at most 6 parts) is made in a fresh
 * work folder: a file with those bytes, or, when the bytes start with "@link " or are "@fifo", a
 * symbolic link to the rest of the line or a FIFO. A real study's two shard folders (the corpus'
 * seeds) are such a list. Then:
 *   - st_merge(s0, s1 -> out): whatever the folders hold, it returns 0, 1 or 2, never waits (a
 *     FIFO), never crashes; out exists only as a whole merge (manifest.csv and .jobs/study.info
 *     regular files: exit 0, or 1 with failed jobs), never after exit 2, and no temporary folder
 *     is left;
 *   - the resume's reading of s0: st_info_read, st_records_read with the study.info's job count
 *     (at most 64), st_record_valid of every job, and st_manifest_write of those records for a
 *     study of that many jobs into a scratch folder when every record is there;
 *   - the rule for paths: nothing outside s0, s1, out and scratch changes (a sentinel folder
 *     "outside" with one file, beside them, stays as it was; the work folder holds nothing else).
 * Messages go to stderr (libFuzzer's -close_fd_mask=2 hides them). */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fuzz.h"
#include "study.h"

static char root[256];
static st_study study4; /* a loaded study, for st_manifest_write */
static int have_study;

static int rm_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)st, (void)flag;
    if (ftw->level > 0) remove(path);
    return 0;
}

/* The work folder and the study's two files go when the process ends (replays, merges). */
static void cleanup(void)
{
    char p[400];
    nftw(root, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
    rmdir(root);
    snprintf(p, sizeof p, "%s.base.yaml", root);
    unlink(p);
    snprintf(p, sizeof p, "%s.study.yaml", root);
    unlink(p);
}

static void setup(void)
{
    const char *base = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    snprintf(root, sizeof root, "%s/breakshot-fuzz-merge-XXXXXX", base);
    if (!mkdtemp(root)) abort();
    atexit(cleanup);
    /* a 4-job study (its base scene beside it) for the manifest writer */
    char p[400];
    snprintf(p, sizeof p, "%s.base.yaml", root);
    FILE *f = fopen(p, "w");
    static const char scene_text[] = "shot: {ball: 0, speed: 2}\nballs:\n  - {number: 0, at: [-0.6, 0]}\n";
    if (!f || fwrite(scene_text, 1, sizeof scene_text - 1, f) != sizeof scene_text - 1 || fclose(f)) abort();
    char text[600], err[1024];
    const char *slash = strrchr(p, '/');
    int n = snprintf(text, sizeof text, "base: %s\nvary:\n  shot.speed: [1, 2, 3, 4]\noutputs: [summary, traj]\n", slash + 1);
    char spath[400];
    snprintf(spath, sizeof spath, "%s.study.yaml", root);
    have_study = st_study_load_string(text, (size_t)n, spath, &study4, err, sizeof err) == 0;
    if (!have_study) {
        fprintf(stderr, "fuzz_merge: %s\n", err);
        abort();
    }
}

/* A path the harness may make: s0/... or s1/..., plain names, at most 6 parts. */
static int entry_path_ok(const char *p)
{
    if (strncmp(p, "s0/", 3) && strncmp(p, "s1/", 3)) return 0;
    int parts = 0;
    for (const char *q = p; *q; q++) parts += *q == '/';
    return parts < 6 && st_rel_path_ok(p);
}

static void make_entry(const char *rel, const char *data, size_t len)
{
    char path[600];
    snprintf(path, sizeof path, "%s/%s", root, rel);
    /* the folders above it */
    for (char *q = path + strlen(root) + 1; *q; q++)
        if (*q == '/') {
            *q = 0;
            mkdir(path, 0755);
            *q = '/';
        }
    if (len >= 6 && !memcmp(data, "@link ", 6)) {
        char target[256];
        size_t tl = len - 6 < sizeof target - 1 ? len - 6 : sizeof target - 1;
        memcpy(target, data + 6, tl);
        target[tl] = 0;
        char *nl = strchr(target, '\n');
        if (nl) *nl = 0;
        (void)!symlink(target, path); /* anywhere: the program must not follow it */
        return;
    }
    if (len == 5 && !memcmp(data, "@fifo", 5)) {
        mkfifo(path, 0644);
        return;
    }
    /* the harness itself never waits either (an earlier entry may have made a FIFO here) */
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_NONBLOCK, 0644);
    if (fd < 0) return;
    if (len) (void)!write(fd, data, len);
    close(fd);
}

/* The work folder holds only s0, s1, out, scratch and outside (with its one file, unchanged). */
static void check_outside(void)
{
    DIR *d = opendir(root);
    if (!d) abort();
    struct dirent *e;
    while ((e = readdir(d))) {
        const char *n = e->d_name;
        if (!strcmp(n, ".") || !strcmp(n, "..") || !strcmp(n, "s0") || !strcmp(n, "s1") || !strcmp(n, "out") ||
            !strcmp(n, "scratch") || !strcmp(n, "outside"))
            continue;
        fprintf(stderr, "fuzz_merge: %s/%s was made\n", root, n);
        abort();
    }
    closedir(d);
    char p[600];
    snprintf(p, sizeof p, "%s/outside", root);
    d = opendir(p);
    if (!d) abort();
    int n = 0;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
    closedir(d);
    snprintf(p, sizeof p, "%s/outside/file", root);
    char buf[16] = {0};
    int fd = open(p, O_RDONLY);
    ssize_t got = fd >= 0 ? read(fd, buf, sizeof buf - 1) : -1;
    if (fd >= 0) close(fd);
    if (n != 1 || got != 4 || strcmp(buf, "mine")) {
        fprintf(stderr, "fuzz_merge: %s/outside changed\n", root);
        abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!root[0]) setup();
    nftw(root, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
    char p[600];
    snprintf(p, sizeof p, "%s/outside", root);
    mkdir(p, 0755);
    snprintf(p, sizeof p, "%s/outside/file", root);
    int sfd = open(p, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (sfd < 0 || write(sfd, "mine", 4) != 4) abort();
    close(sfd);
    snprintf(p, sizeof p, "%s/s0", root);
    mkdir(p, 0755);
    snprintf(p, sizeof p, "%s/s1", root);
    mkdir(p, 0755);
    /* the entries */
    const char *s = (const char *)data, *end = s + size;
    int nentries = 0;
    while (s < end && nentries < 64) {
        const char *sep = NULL;
        for (const char *q = s; q + 4 <= end; q++)
            if (!memcmp(q, "\n%%\n", 4)) {
                sep = q;
                break;
            }
        const char *stop = sep ? sep : end;
        const char *nl = memchr(s, '\n', (size_t)(stop - s));
        char rel[300];
        size_t pl = (size_t)((nl ? nl : stop) - s);
        if (pl < sizeof rel) {
            memcpy(rel, s, pl);
            rel[pl] = 0;
            if (entry_path_ok(rel) && !memchr(rel, 0, pl)) {
                const char *body = nl ? nl + 1 : stop;
                make_entry(rel, body, (size_t)(stop - body));
            }
        }
        nentries++;
        s = sep ? sep + 4 : end;
    }
    char s0[600], s1[600], out[600], scratch[600];
    snprintf(s0, sizeof s0, "%s/s0", root);
    snprintf(s1, sizeof s1, "%s/s1", root);
    snprintf(out, sizeof out, "%s/out", root);
    snprintf(scratch, sizeof scratch, "%s/scratch", root);
    char *dirs[2] = {s0, s1};
    int rc = st_merge(dirs, 2, out, 1);
    if (rc < 0 || rc > 2) abort();
    /* out exists only as a whole merge (exit 0, or 1 with failed jobs in it), never after exit 2
       or when the merge ran out of memory or space (1, no folder) */
    struct stat st;
    if (lstat(out, &st) == 0) {
        char m[700];
        if (rc == 2) abort();
        snprintf(m, sizeof m, "%s/manifest.csv", out);
        if (lstat(m, &st) || !S_ISREG(st.st_mode)) abort();
        snprintf(m, sizeof m, "%s/.jobs/study.info", out);
        if (lstat(m, &st) || !S_ISREG(st.st_mode)) abort();
    } else if (rc == 0) {
        abort(); /* a merge that succeeded wrote its folder */
    }
    /* the resume's side: the records of s0 */
    st_info info;
    char err[4600];
    long nj = st_info_read(s0, &info, err, sizeof err) == 0 && info.njobs <= 64 ? info.njobs : 4;
    st_records rec;
    if (st_records_read(s0, nj, &rec, err, sizeof err) >= 0) {
        int all = 1;
        for (long j = 0; j < nj; j++) {
            (void)st_record_valid(s0, &rec, j);
            all &= rec.row[j] != NULL;
        }
        if (all && nj == study4.njobs && mkdir(scratch, 0755) == 0) {
            long nfailed = 0;
            (void)st_manifest_write(scratch, &study4, &rec, 0, 1, &nfailed, err, sizeof err);
        }
    }
    st_records_free(&rec);
    check_outside();
    return 0;
}
