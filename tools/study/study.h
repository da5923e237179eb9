/* study.h — breakshot-study's internals: the study file, its jobs, the job runner, the journal and
 * the manifest, the schedulers (threads, MPI ranks, shards). Only tools/study/ includes it.
 *
 * Invariants
 *   - A study is a pure function of its file and its base scene: job j's scene text, its outputs
 *     and its manifest row (less the wall time) depend on (study, j) only.
 *   - Nothing here prints or exits except study_main (cli.c) and the progress line.
 *   - Every file is written to a temporary sibling and renamed over its name (st_write_atomic).
 */
#ifndef BREAKSHOT_STUDY_H
#define BREAKSHOT_STUDY_H

#include <stddef.h>
#include <stdint.h>

#include "breakshot/breakshot.h"

/* ---- SHA-256 (sha256.c) ------------------------------------------------------------------- */
typedef struct {
    uint32_t h[8];
    uint64_t len;
    uint8_t buf[64];
    size_t fill;
} st_sha256;

void st_sha256_init(st_sha256 *s);
void st_sha256_update(st_sha256 *s, const void *data, size_t n);
void st_sha256_final(st_sha256 *s, uint8_t out[32]);
void st_sha256_hex(const uint8_t d[32], char hex[65]);
int st_sha256_file(const char *path, char hex[65]); /* 0, or -1 if it cannot be read (or is no regular file) */
int st_sha256_fd(int fd, char hex[65]);            /* of what is left to read on fd: 0 or -1 */

/* ---- counter-based random numbers (spec.c) ------------------------------------------------ */
/* SplitMix64 is common/rng.h's (splitmix64_hash). */
double st_uniform01(uint64_t seed, uint64_t job, uint64_t k); /* k-th draw of job: [0, 1) */

/* ---- the study file (spec.c) -------------------------------------------------------------- */
enum {
    ST_OUT_SUMMARY = 1 << 0,
    ST_OUT_TRAJ = 1 << 1,
    ST_OUT_EVENTS = 1 << 2,
    ST_OUT_IMAGE = 1 << 3,
    ST_OUT_COVERAGE = 1 << 4,
    ST_OUT_STREAKS = 1 << 5,
    ST_OUT_TRUTH = 1 << 6,
    ST_OUT_OVERLAY = 1 << 7,
    ST_OUT_DATASET = 1 << 8  /* the frame as a dataset (bs_dataset_write_frame; annotations.json at the end) */
};
#define ST_RENDER_OUTPUTS (ST_OUT_IMAGE | ST_OUT_COVERAGE | ST_OUT_STREAKS | ST_OUT_OVERLAY | ST_OUT_DATASET)

typedef enum { ST_DIST_UNIFORM, ST_DIST_NORMAL, ST_DIST_CHOICE } st_dist;

/* Limits of a study file, each refused with its own message before any work: */
#define ST_MAX_PARAMS 128      /* varied keys (vary and random.set together) */
#define ST_MAX_KEY_PARTS 16    /* dotted parts of a key (the scene's deepest are 4: balls.0.at.1) */
#define ST_MAX_KEY_LEN 200     /* bytes of a key */
#define ST_VALUES_MAX 16384    /* bytes of one job's values as text, NULs included */
#define ST_MAX_VALUE_LEN 4096  /* bytes of one value as text */

typedef struct {
    char *key;        /* dotted scene key ("camera.shutter", "balls.0.at.1") */
    int line, col;    /* of the key in the study file */
    int nvalues;      /* vary: the grid values; random choice: the choices */
    char **values;    /* each as one-line flow YAML ("0.25", "[-0.9, 0]", "eight") */
    int *vline, *vcol; /* position of each value in the study file */
    st_dist dist;     /* random only */
    double a, b;      /* uniform [a, b); normal mean a, standard deviation b */
} st_param;

/* The base scene text with a slot where each parameter's value goes. */
typedef struct {
    int nseg;
    char **seg;   /* nseg + 1 text pieces; slot[i] goes between seg[i] and seg[i + 1] */
    int *slot;    /* parameter index of each slot: vary first, then random */
    size_t textlen;
} st_template;

typedef struct {
    char *path;          /* the study file as given */
    char *base_path;     /* the base scene, resolved against the study file's folder */
    int nvary, nrand;
    st_param *vary, *rand;
    long count;          /* random draws per grid point (1 without `random`) */
    uint64_t seed;
    int has_random;
    unsigned long uid;   /* this load's number in the process (1, 2, ...): what st_job_values' cache is keyed by */
    unsigned outputs;    /* ST_OUT_* */
    char format[8];      /* exr, png, jpg */
    long max_events;     /* the simulator's event cap per job; 0: its automatic one */
    bs_settings render;  /* the `render:` section: breakshot-render's settings by their names */
    long ngrid, njobs;
    st_template tmpl;
    char hash[65];       /* SHA-256 of the study file and the base scene */
    struct bs_scene_base *fast; /* the base parsed once, when every key is one it sets (fast.c); NULL: YAML */
} st_study;

/* Parse and check a study file: 0, or -1 with "FILE:LINE:COL: ..." in err (bad input), or -2
 * (memory ran out, or a file could not be read). Checks, before any work, that the base scene
 * loads and that every key names a scene key. */
int st_study_load(const char *path, st_study *s, char *err, size_t errlen);
/* The same from len bytes of text in memory; path names it in messages and is the folder the
 * base scene is relative to. The bytes pass scene_check_bytes first. */
int st_study_load_string(const char *text, size_t len, const char *path, st_study *s, char *err, size_t errlen);
void st_study_free(st_study *s);

/* The values of job j (nvary + nrand strings, written into buf one after the other). */
void st_job_values(const st_study *s, long j, char **vals, char *buf, size_t cap);
/* Job j's scene as YAML text (malloc'd, caller frees); NULL if memory ran out. */
char *st_job_yaml(const st_study *s, long j, size_t *len);
/* Text a scene value stands as in YAML and in the manifest: %.15g, %.16g or %.17g, the first that reads back. */
void st_format_double(double v, char *buf, size_t cap);

/* ---- the jobs' scenes without YAML (fast.c) --------------------------------------------- */
/* Set s->fast when every varied key and value is one bs_scene_base_make sets (and the environment
 * does not hold BREAKSHOT_STUDY_YAML=1); leave it NULL otherwise. */
void st_fast_init(st_study *s, const char *btext, size_t blen);
void st_fast_free(st_study *s);
/* Job j's scene from s->fast: 0, or -1 (no fast path, a value refused, memory): the caller then
 * loads the job's YAML, whose parser gives the message. */
struct bs_scene;
int st_fast_scene(const st_study *s, long j, struct bs_scene **out);

/* ---- outputs and the manifest (manifest.c) ------------------------------------------------ */
#define ST_MAX_FILES 16

typedef struct {
    int status;            /* 0 ok, 1 failed */
    char message[1100];
    int nfiles;
    char file_kind[ST_MAX_FILES][12];  /* "traj", "image", ... */
    char file_path[ST_MAX_FILES][64];  /* relative to the study folder */
    char file_sha[ST_MAX_FILES][65];
    /* summary */
    int have_sim;
    long events, ball_ball, cushion, pocketed;
    double time_to_rest;
    char invariants[96];
    int have_render;
    int pass, fail, inconclusive;
    double max_error_px;   /* NaN: no conclusive streak */
    double wall_s;
    double sim_s;          /* wall time inside bs_simulate (for the per-job overhead benchmark) */
    double scene_s;        /* ... making the job's scene (fast.c or the YAML) */
    double check_s;        /* ... the invariant checks */
    double free_s;         /* ... freeing the trajectory, image and scene */
    int fast;              /* the scene was made from the parsed base (fast.c), not from YAML */
} st_result;

/* Header and row of the manifest (CSV, RFC 4180), without the final newline; malloc'd. */
char *st_manifest_header(const st_study *s);
char *st_manifest_row(const st_study *s, long j, const st_result *r); /* less the wall time */
/* Append a CSV field (quoted when it holds a comma, a quote, CR or LF). When memory runs out the
 * buffer is freed and *len becomes ST_CSV_FAILED, after which further fields are ignored. */
#define ST_CSV_FAILED ((size_t)-1)
void st_csv_field(char **buf, size_t *len, size_t *cap, const char *text, int first);

/* The output files job j writes, in manifest order (kind and relative path). */
int st_job_files(const st_study *s, long j, char kind[][12], char path[][64]);
void st_job_dir(const st_study *s, long j, char *buf, size_t cap); /* "jobs/000012" */
void st_job_dir_of(long njobs, long j, char *buf, size_t cap);      /* the same from the number of jobs */
/* With the dataset output: DIR/annotations.json (atomically) from the n COCO files DIR/rel[i]
 * (the ds_coco files of the jobs that succeeded, in job order), through bs_dataset_coco_*; 0, or
 * -1 with err. */
int st_dataset_annotations(const char *dir, char *const *rel, long n, char *err, size_t errlen);

/* Write len bytes to path atomically (temporary sibling, rename). 0 or -1 with err. */
int st_write_atomic(const char *path, const void *data, size_t len, char *err, size_t errlen);
int st_mkdirs(const char *path); /* mkdir -p; 0 or -1 (errno set) */

/* The rule for paths (docs/study.md): a path read from a journal or a shard's manifest is
 * relative, of plain names ([A-Za-z0-9._-], no "", "." or ".." part, at most 255 bytes). */
int st_rel_path_ok(const char *rel);
/* dir/rel into out, when rel is such a path and no part of it below dir is a symbolic link: 0, or
 * -1 with the reason in err. */
int st_path_in(const char *dir, const char *rel, char *out, size_t cap, char *err, size_t errlen);
/* Open dir/rel for reading under that rule, a regular file only (fileio_open_input: a FIFO is
 * refused, never waited on): the descriptor, or -1 with err. */
int st_open_in(const char *dir, const char *rel, char *err, size_t errlen);
/* mkdir -p of dir/rel, every part below dir a real folder (not a link): 0 or -1 (errno set). */
int st_mkdirs_in(const char *dir, const char *rel);

/* ---- the journal (journal.c) -------------------------------------------------------------- */
/* Each worker appends one line per finished job to its own journal file under DIR/.jobs/ (a torn
 * last line fails its checksum and is ignored). The lines of short jobs without files are
 * gathered and written together (st_journal_append says when); the manifest is assembled from
 * the journals. */
typedef struct {
    int fd;
    char *buf;       /* lines not yet written */
    size_t len, cap;
    double first;    /* when the oldest of them was added (monotonic s) */
} st_journal;

#define ST_JOURNAL_BATCH_BYTES 65536 /* gathered lines are written at this size, */
#define ST_JOURNAL_BATCH_S 1.0       /* or when the oldest is this old, */
#define ST_JOURNAL_SHORT_JOB_S 0.05  /* and a job that took longer or wrote files is written at once */

int st_journal_open(st_journal *jn, const char *dir, int run, int rank, int thread, char *err, size_t errlen);
int st_journal_append(st_journal *jn, long j, const char *row, const st_result *r);
int st_journal_flush(st_journal *jn);  /* write what is gathered: 0 or -1 */
int st_journal_close(st_journal *jn);  /* flush and close: 0 or -1 */

typedef struct {
    long njobs;
    char **row;         /* manifest row less wall time, per job (NULL: no record) */
    double *wall;
    unsigned char *failed;
    char **files;       /* per job: "path=sha256;path=sha256" */
} st_records;

/* Read every journal under DIR/.jobs (runs in order; a later record of a job replaces an earlier
 * one). Returns the highest run number found (0 if none), -1 on error. */
int st_records_read(const char *dir, long njobs, st_records *rec, char *err, size_t errlen);
void st_records_free(st_records *rec);
/* Does job j's record hold and do its files exist with their checksums? */
int st_record_valid(const char *dir, const st_records *rec, long j);

/* Write DIR/manifest.csv from the records of the jobs `want` says (NULL: every job); 0, or -1
 * with err (a wanted job without a record is an error). *nfailed counts failed rows. */
int st_manifest_write(const char *dir, const st_study *s, const st_records *rec, long shard_k, long shard_n,
                      long *nfailed, char *err, size_t errlen);

/* ---- the job runner (job.c) --------------------------------------------------------------- */
/* Run job j of the study into DIR: write its outputs, fill r. Never fails as a function: a job's
 * failure is r->status = 1 with the message. noop: do nothing (scheduler benchmarks). */
void st_run_job(const st_study *s, const char *dir, long j, st_result *r);

/* ---- the study folder's identity and --merge (merge.c) -------------------------------------- */
#define ST_MAX_JOBS 2000000000L   /* jobs of a study */
#define ST_MAX_SHARDS ST_MAX_JOBS /* N of --shard K/N */
#define ST_MAX_MERGE 4096         /* shard folders of one --merge */

typedef struct {
    char hash[65];    /* study_sha256 */
    long njobs, k, n; /* jobs=, shard=K/N */
} st_info;

/* Read DIR/.jobs/study.info strictly (a regular file under the rule for paths; every number in
 * range): 0; 1 if there is none; -1 (not a study's: bad input) or -2 (cannot be read: memory or
 * I/O) with the reason in err. */
int st_info_read(const char *dir, st_info *info, char *err, size_t errlen);
/* "K/N": digits only, 0 <= K < N <= ST_MAX_SHARDS: 0 or -1. */
int st_parse_shard(const char *text, long *k, long *n);
/* How many of njobs jobs have j mod n = k (no overflow for any n). */
long st_shard_jobs(long njobs, long k, long n);
/* --merge DIR... -o OUT: the exit status (0, 1 some job failed or a file could not be read or
 * written, 2 the folders are not the shards of one study, or OUT holds something). Atomic: OUT
 * appears whole or not at all. */
int st_merge(char **dirs, int ndirs, const char *out, int quiet);

/* ---- the program (cli.c, sched.c) --------------------------------------------------------- */
int study_main(int argc, char **argv);

#endif
