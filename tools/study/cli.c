/* cli.c — breakshot-study: the command line, the run of a study (threads in one process, or MPI
 * ranks under mpirun, or one shard of a scheduler array), resume, progress and --merge.
 *
 * Scheduling. The jobs to run (the shard's, less those a resume may skip) form one list, the
 * same on every rank. In one process the worker threads take its entries one at a time from a
 * shared counter. Under MPI rank 0 owns the counter: its own workers take entries one at a time,
 * and a coordinator thread hands the other ranks chunks on request, guided self-scheduling
 * (Polychronopoulos and Kuck 1987): a rank of T threads gets ceil(remaining x T / (2 x all
 * workers)), so the first chunks are large (a 0.3 ms job costs no message), the last are single
 * jobs (a long render still balances), and a run makes about 2 R ln(N / 2R) requests for R
 * ranks. A rank's workers share its chunk; one of them asks for the next. The coordinator polls
 * (MPI_Iprobe, sleeping 20 us after a message and up to 1 ms when idle) rather than blocking, so
 * it does not spin a core that a worker needs. Every rank writes its jobs' outputs and journal lines into DIR itself (a
 * shared folder, as on any cluster); rank 0 assembles the manifest at the end.
 */
#include <dirent.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <mpi.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "breakshot/breakshot.h"
#include "study.h"

#ifndef BREAKSHOT_VERSION
#define BREAKSHOT_VERSION "0.0.0"
#endif

enum { TAG_REQ = 1, TAG_CHUNK = 2, TAG_PROGRESS = 3 };

static const char *USAGE =
    "usage: breakshot-study STUDY.yaml -o DIR [--threads N] [--resume] [--shard K/N] [--dry-run] [-q]\n"
    "       breakshot-study --merge DIR... -o DIR\n";

static const char *HELP =
    "Run a study: a grid (vary) and/or Monte-Carlo draws (random) of a base scene, every job\n"
    "simulated (and rendered, measured) in this process, on threads, MPI ranks or array shards.\n"
    "\n"
    "  STUDY.yaml         the study file (docs/study.md)\n"
    "  -o, --output DIR   the study folder: DIR/manifest.csv, DIR/jobs/NNNNNN/...\n"
    "  -t, --threads N    worker threads per process (default: the cores, shared among the ranks\n"
    "                     of a node under mpirun)\n"
    "  --resume           continue a study in DIR: skip the jobs whose records and files are whole\n"
    "  --shard K/N        run only the jobs j with j mod N = K (for scheduler arrays)\n"
    "  --merge DIR...     check that shard folders cover one study exactly once, and write the one\n"
    "                     manifest (and links to the outputs) into -o DIR\n"
    "  --dry-run          check the study and list its jobs (CSV on stdout); run nothing\n"
    "  -q, --quiet        no progress line and no closing summary\n"
    "  -h, --help         this text;  -V, --version  the version\n"
    "\n"
    "Under mpirun the same binary spreads the jobs over the ranks (rank 0 hands them out).\n"
    "Exit status: 0 every job ok; 1 some job failed (see the manifest) or the run could not\n"
    "complete; 2 bad usage or a bad study file (nothing is run).\n";

/* ---- the run's shared state ---------------------------------------------------------------- */

typedef struct {
    const st_study *s;
    const char *dir;
    int run, rank, nranks, nthreads, mpi, noop, progress;
    long chunk_fixed;
    long *pending; /* NULL: every job of the shard, job(k) = shard_k + k shard_n */
    long npending, shard_k, shard_n;
    /* rank 0: the shared counter; others: the current chunk */
    pthread_mutex_t lock;
    long next, chunk_end, total_workers;
    int exhausted;
    long requests;
    atomic_long done, failed, remote_done, remote_failed;
    long sent_done, sent_failed;
    double last_report;
    atomic_int journal_error, workers_done;
    /* fault injection for the tests (BREAKSHOT_STUDY_CRASH=N:output|journal): SIGKILL this
       process once its N-th job has written its outputs, before or after its journal line */
    long crash_after;
    int crash_journal;
    atomic_long finished_jobs;
    atomic_long sim_ns; /* wall time inside bs_simulate, summed over this rank's jobs (--bench-time) */
    atomic_long fast_scenes; /* this rank's jobs whose scene came from the parsed base (fast.c) */
    /* --bench-time: the rest of a job's wall time by phase, summed over this rank's jobs (ns) */
    atomic_long job_ns, scene_ns, check_ns, free_ns, row_ns;
} run_state;

static double thread_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A rank with `threads` workers asks: its share of half the remaining jobs. */
static long guided(run_state *rs, long remaining, long threads)
{
    if (rs->chunk_fixed > 0) return rs->chunk_fixed < remaining ? rs->chunk_fixed : remaining;
    double c = ceil((double)remaining * (double)(threads > 0 ? threads : 1) / (2.0 * (double)rs->total_workers));
    return c < 1 ? 1 : c > (double)remaining ? remaining : (long)c;
}

/* The next job index (into pending), or -1 when there is none. */
static long next_job(run_state *rs)
{
    pthread_mutex_lock(&rs->lock);
    long k = -1;
    if (!rs->mpi || rs->rank == 0) {
        if (rs->next < rs->npending) k = rs->next++;
    } else {
        if (rs->next >= rs->chunk_end && !rs->exhausted) {
            long d = atomic_load(&rs->done), f = atomic_load(&rs->failed);
            long msg[3] = {d - rs->sent_done, f - rs->sent_failed, rs->nthreads}, got[2];
            rs->sent_done = d, rs->sent_failed = f;
            MPI_Send(msg, 3, MPI_LONG, 0, TAG_REQ, MPI_COMM_WORLD);
            MPI_Recv(got, 2, MPI_LONG, 0, TAG_CHUNK, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            rs->last_report = now();
            if (got[1] <= 0) rs->exhausted = 1;
            else rs->next = got[0], rs->chunk_end = got[0] + got[1];
        }
        if (rs->next < rs->chunk_end) k = rs->next++;
        /* a progress note now and then, while the chunks are long */
        if (rs->progress && !rs->exhausted && now() - rs->last_report > 1.0) {
            long d = atomic_load(&rs->done), f = atomic_load(&rs->failed);
            long msg[3] = {d - rs->sent_done, f - rs->sent_failed, rs->nthreads};
            rs->sent_done = d, rs->sent_failed = f;
            MPI_Send(msg, 3, MPI_LONG, 0, TAG_PROGRESS, MPI_COMM_WORLD);
            rs->last_report = now();
        }
    }
    pthread_mutex_unlock(&rs->lock);
    return k;
}

/* Rank 0's coordinator: serve chunk requests until every other rank has been told "no more". */
static void *coordinator(void *arg)
{
    run_state *rs = arg;
    int finished = 0;
    long nap = 20000; /* ns: 20 us after a message, doubling to 1 ms while nothing comes */
    while (finished < rs->nranks - 1) {
        int flag = 0;
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
        if (!flag) {
            struct timespec ts = {0, nap};
            nanosleep(&ts, NULL);
            if (nap < 1000000) nap *= 2;
            continue;
        }
        nap = 20000;
        long msg[3];
        MPI_Recv(msg, 3, MPI_LONG, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        atomic_fetch_add(&rs->remote_done, msg[0]);
        atomic_fetch_add(&rs->remote_failed, msg[1]);
        if (st.MPI_TAG != TAG_REQ) continue;
        pthread_mutex_lock(&rs->lock);
        long rem = rs->npending - rs->next, c = rem > 0 ? guided(rs, rem, msg[2]) : 0;
        long reply[2] = {rs->next, c};
        rs->next += c;
        rs->requests++;
        pthread_mutex_unlock(&rs->lock);
        if (c == 0) finished++;
        MPI_Send(reply, 2, MPI_LONG, st.MPI_SOURCE, TAG_CHUNK, MPI_COMM_WORLD);
    }
    return NULL;
}

typedef struct {
    run_state *rs;
    int thread;
} worker_arg;

static void *worker(void *arg)
{
    worker_arg *wa = arg;
    run_state *rs = wa->rs;
    st_journal jn = {.fd = -1};
    char err[512];
    if (!rs->noop && st_journal_open(&jn, rs->dir, rs->run, rs->rank, wa->thread, err, sizeof err)) {
        fprintf(stderr, "breakshot-study: %s\n", err);
        atomic_store(&rs->journal_error, 1);
    }
    long k;
    while ((k = next_job(rs)) >= 0) {
        if (rs->noop) {
            atomic_fetch_add(&rs->done, 1);
            continue;
        }
        long j = rs->pending ? rs->pending[k] : rs->shard_k + k * rs->shard_n;
        st_result *r = malloc(sizeof *r);
        if (!r) {
            atomic_store(&rs->journal_error, 2); /* memory: the job is not run, --resume runs it */
            continue;
        }
        st_run_job(rs->s, rs->dir, j, r);
        long nth = atomic_fetch_add(&rs->finished_jobs, 1) + 1;
        if (rs->crash_after == nth && !rs->crash_journal) raise(SIGKILL);
        double r0 = now();
        char *row = st_manifest_row(rs->s, j, r);
        if (!row) atomic_store(&rs->journal_error, 2);
        else if (jn.fd < 0 || st_journal_append(&jn, j, row, r)) atomic_store(&rs->journal_error, jn.fd >= 0 && errno == ENOMEM ? 2 : 1);
        if (rs->crash_after == nth && rs->crash_journal) raise(SIGKILL);
        free(row);
        if (r->status) atomic_fetch_add(&rs->failed, 1);
        atomic_fetch_add(&rs->done, 1);
        atomic_fetch_add(&rs->sim_ns, (long)(1e9 * r->sim_s));
        atomic_fetch_add(&rs->job_ns, (long)(1e9 * r->wall_s));
        atomic_fetch_add(&rs->scene_ns, (long)(1e9 * r->scene_s));
        atomic_fetch_add(&rs->check_ns, (long)(1e9 * r->check_s));
        atomic_fetch_add(&rs->free_ns, (long)(1e9 * r->free_s));
        atomic_fetch_add(&rs->row_ns, (long)(1e9 * (now() - r0)));
        if (r->fast) atomic_fetch_add(&rs->fast_scenes, 1);
        free(r);
    }
    if (jn.fd >= 0 && st_journal_close(&jn)) atomic_store(&rs->journal_error, 1);
    atomic_fetch_add(&rs->workers_done, 1);
    return NULL;
}

static void fmt_eta(double s, char *buf, size_t cap)
{
    if (!isfinite(s) || s < 0) snprintf(buf, cap, "--");
    else if (s < 60) snprintf(buf, cap, "%.0f s", s);
    else if (s < 3600) snprintf(buf, cap, "%.0f min %02.0f s", floor(s / 60), fmod(s, 60));
    else snprintf(buf, cap, "%.0f h %02.0f min", floor(s / 3600), floor(fmod(s, 3600) / 60));
}

static void show_progress(run_state *rs, double t0, int final)
{
    long d = atomic_load(&rs->done) + atomic_load(&rs->remote_done);
    long f = atomic_load(&rs->failed) + atomic_load(&rs->remote_failed);
    double el = now() - t0, rate = el > 0 ? (double)d / el : 0;
    char eta[32];
    fmt_eta(rate > 0 ? (double)(rs->npending - d) / rate : (double)NAN, eta, sizeof eta);
    fprintf(stderr, "\r\033[K  %ld/%ld jobs, %ld failed, %.1f jobs/s, ETA %s%s", d, rs->npending, f, rate, eta,
            final ? "\n" : "");
    fflush(stderr);
}

/* Run the pending jobs on this rank's threads (and, on rank 0 under MPI, the coordinator). */
static int run_jobs(run_state *rs)
{
    pthread_t *th = calloc((size_t)rs->nthreads, sizeof *th), coord;
    worker_arg *wa = calloc((size_t)rs->nthreads, sizeof *wa);
    if (!th || !wa) {
        free(th);
        free(wa);
        return -1;
    }
    int have_coord = rs->mpi && rs->rank == 0 && rs->nranks > 1;
    if (have_coord) pthread_create(&coord, NULL, coordinator, rs);
    for (int i = 0; i < rs->nthreads; i++) {
        wa[i] = (worker_arg){rs, i};
        pthread_create(&th[i], NULL, worker, &wa[i]);
    }
    double t0 = now();
    if (rs->progress && rs->rank == 0) {
        /* the main thread draws the line until this rank's workers are done */
        while (atomic_load(&rs->workers_done) < rs->nthreads) {
            show_progress(rs, t0, 0);
            struct timespec ts = {0, 250000000};
            nanosleep(&ts, NULL);
        }
    }
    for (int i = 0; i < rs->nthreads; i++) pthread_join(th[i], NULL);
    if (have_coord) pthread_join(coord, NULL);
    if (rs->progress && rs->rank == 0) show_progress(rs, t0, 1);
    free(th);
    free(wa);
    return 0;
}

/* ---- the study folder ---------------------------------------------------------------------- */

static int write_info(const char *dir, const st_study *s, long k, long n, char *err, size_t errlen)
{
    char path[4200], text[1024];
    snprintf(path, sizeof path, "%s/.jobs/study.info", dir);
    int len = snprintf(text, sizeof text, "study=%s\nbase=%s\nstudy_sha256=%s\njobs=%ld\nshard=%ld/%ld\n", s->path,
                       s->base_path, s->hash, s->njobs, k, n);
    return st_write_atomic(path, text, (size_t)len, err, errlen);
}

static int exists(const char *p)
{
    struct stat st;
    return lstat(p, &st) == 0;
}

/* ---- the benchmark of the bare simulation ------------------------------------------------------ */

/* The jobs' simulations alone, for the per-job overhead of the study: the base scene loaded once,
 * each job's shot.* values put into the sim def (no YAML, no journal, no manifest), simulated on
 * this thread. Only for studies that vary shot keys alone. */
static int bench_bare(const st_study *s)
{
    bs_scene *sc = NULL;
    bs_error e;
    if (bs_scene_load(s->base_path, &sc, &e) != BS_OK) {
        fprintf(stderr, "breakshot-study: %s\n", e.message);
        return 2;
    }
    int np = s->nvary + s->nrand;
    for (int i = 0; i < np; i++) {
        const char *k = i < s->nvary ? s->vary[i].key : s->rand[i - s->nvary].key;
        if (strncmp(k, "shot.", 5) || (strcmp(k + 5, "speed") && strcmp(k + 5, "aim") && strcmp(k + 5, "side") &&
                                        strcmp(k + 5, "follow") && strcmp(k + 5, "elevation"))) {
            fprintf(stderr, "breakshot-study: --bench-bare: %s is not one of shot.speed/aim/side/follow/elevation\n", k);
            bs_scene_free(sc);
            return 2;
        }
    }
    double t0 = now(), c0 = thread_cpu();
    long events = 0, failed = 0;
    for (long j = 0; j < s->njobs; j++) {
        char buf[ST_VALUES_MAX], *vals[ST_MAX_PARAMS];
        st_job_values(s, j, vals, buf, sizeof buf);
        bs_sim_def sd = bs_sim_def_default(sc);
        if (s->max_events > 0) sd.max_events = s->max_events;
        for (int i = 0; i < np; i++) {
            const char *k = (i < s->nvary ? s->vary[i].key : s->rand[i - s->nvary].key) + 5;
            double v = strtod(vals[i], NULL);
            if (!strcmp(k, "speed")) sd.shot.speed = v;
            else if (!strcmp(k, "aim")) sd.shot.aim_deg = v;
            else if (!strcmp(k, "side")) sd.shot.side = v;
            else if (!strcmp(k, "follow")) sd.shot.follow = v;
            else sd.shot.elevation_deg = v;
        }
        bs_traj *t = NULL;
        bs_sim_stats st;
        if (bs_simulate(sc, &sd, &t, &st, &e) != BS_OK) failed++;
        events += st.events;
        bs_traj_free(t);
    }
    double wall = now() - t0, cpu = thread_cpu() - c0;
    printf("bare: %ld simulations in %.3f s wall, %.3f s cpu (%.1f us each), %.1f events each, %ld failed\n", s->njobs,
           wall, cpu, 1e6 * cpu / (double)s->njobs, (double)events / (double)s->njobs, failed);
    bs_scene_free(sc);
    return 0;
}

/* ---- main ---------------------------------------------------------------------------------- */

static int usage_error(const char *fmt, const char *arg)
{
    fprintf(stderr, "breakshot-study: ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\n%s", USAGE);
    return 2;
}

/* The dataset's annotations.json: the COCO files of this run's (or shard's) jobs that succeeded,
 * in job order. */
static int dataset_annotations(const char *dir, const st_study *s, const st_records *rec, long shard_k, long shard_n,
                               char *err, size_t errlen)
{
    long n = 0, cap = st_shard_jobs(s->njobs, shard_k, shard_n);
    char **rel = malloc((size_t)(cap ? cap : 1) * sizeof *rel);
    int rc = rel ? 0 : -1;
    for (long j = shard_k; !rc && j < s->njobs; j += shard_n) {
        if (!rec->row[j] || rec->failed[j]) continue;
        char d[40];
        st_job_dir(s, j, d, sizeof d);
        if (!(rel[n] = malloc(strlen(d) + 12))) rc = -1;
        else sprintf(rel[n++], "%s/coco.json", d);
    }
    if (rc) snprintf(err, errlen, "out of memory");
    else rc = st_dataset_annotations(dir, rel, n, err, errlen);
    for (long i = 0; i < n; i++) free(rel[i]);
    free(rel);
    return rc;
}

static int finish(int mpi, int code)
{
    if (mpi) {
        MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
        MPI_Finalize();
    }
    return code;
}

/* A whole number in [lo, hi] (digits only, no sign, no overflow): 0 or -1. */
static int parse_count(const char *t, long lo, long hi, long *out)
{
    if (!*t || strlen(t) > 10) return -1;
    long v = 0;
    for (const char *p = t; *p; p++) {
        if (*p < '0' || *p > '9') return -1;
        v = 10 * v + (*p - '0');
    }
    if (v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

/* -o DIR: a folder's name (not empty, not an option), a folder if it exists: 0, or 2 with the
 * message printed. */
static int check_output(const char *out)
{
    struct stat st;
    if (!*out) return usage_error("%s", "-o: an empty folder name (the study folder is -o DIR)");
    if (out[0] == '-') return usage_error("-o needs a folder, got the option '%s' (a folder named so: -o ./NAME)", out);
    if (stat(out, &st) == 0 && !S_ISDIR(st.st_mode)) {
        fprintf(stderr, "breakshot-study: -o %s: not a folder (a study folder is a folder)\n", out);
        return 2;
    }
    return 0;
}

/* A run killed while renaming the manifest, the dataset's annotations.json or study.info leaves
 * their temporary siblings (".manifest.tmp-*", ".annotations.tmp-*", ".study.tmp-*"): --resume
 * removes them. */
static void remove_stale_temporaries(const char *out)
{
    const char *where[3] = {"", "", "/.jobs"}, *prefix[3] = {".manifest.tmp-", ".annotations.tmp-", ".study.tmp-"};
    for (int i = 0; i < 3; i++) {
        char d[4200];
        snprintf(d, sizeof d, "%s%s", out, where[i]);
        DIR *dir = opendir(d);
        if (!dir) continue;
        struct dirent *e;
        while ((e = readdir(dir))) {
            if (strncmp(e->d_name, prefix[i], strlen(prefix[i]))) continue;
            char p[4500];
            snprintf(p, sizeof p, "%s/%s", d, e->d_name);
            struct stat st;
            if (lstat(p, &st) == 0 && !S_ISDIR(st.st_mode)) unlink(p);
        }
        closedir(dir);
    }
}

int study_main(int argc, char **argv)
{
    const char *study_path = NULL, *out = NULL;
    int threads = 0, resume = 0, dry = 0, quiet = 0, merge = 0, noop = 0, bare = 0, bench_time = 0;
    long shard_k = 0, shard_n = 1, chunk = 0;
    enum { OPT_RESUME = 256, OPT_SHARD, OPT_DRY, OPT_MERGE, OPT_NOOP, OPT_TIME, OPT_BARE, OPT_CHUNK };
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'},     {"threads", required_argument, NULL, 't'},
        {"resume", no_argument, NULL, OPT_RESUME},     {"shard", required_argument, NULL, OPT_SHARD},
        {"dry-run", no_argument, NULL, OPT_DRY},       {"quiet", no_argument, NULL, 'q'},
        {"merge", no_argument, NULL, OPT_MERGE},       {"help", no_argument, NULL, 'h'},
        {"version", no_argument, NULL, 'V'},           {"bench-noop", no_argument, NULL, OPT_NOOP},
        {"bench-time", no_argument, NULL, OPT_TIME},   {"bench-bare", no_argument, NULL, OPT_BARE},
        {"chunk", required_argument, NULL, OPT_CHUNK}, {NULL, 0, NULL, 0}};
    opterr = 0;
    optind = 1;
    int c;
    long t;
    while ((c = getopt_long(argc, argv, ":o:t:qhV", longopts, NULL)) != -1) {
        switch (c) {
        case 'h':
            printf("%s\n%s", USAGE, HELP);
            return 0;
        case 'V':
            printf("breakshot-study %s (libbreakshot %s)\n", BREAKSHOT_VERSION, bs_version());
            return 0;
        case 'o':
            out = optarg;
            if (check_output(out)) return 2;
            break;
        case 't':
            if (parse_count(optarg, 1, 1024, &t)) return usage_error("--threads: expected 1..1024, got '%s'", optarg);
            threads = (int)t;
            break;
        case OPT_RESUME: resume = 1; break;
        case OPT_DRY: dry = 1; break;
        case 'q': quiet = 1; break;
        case OPT_MERGE: merge = 1; break;
        case OPT_NOOP: noop = 1; break;      /* the coordinator's benchmark: jobs do nothing */
        case OPT_TIME: bench_time = 1; break; /* report the run's and the simulations' times */
        case OPT_BARE: bare = 1; break;       /* the bare simulations of a study's jobs, timed */
        case OPT_CHUNK:                       /* a fixed chunk size, for the benchmark */
            if (parse_count(optarg, 1, ST_MAX_JOBS, &chunk)) return usage_error("--chunk: expected 1..2e9, got '%s'", optarg);
            break;
        case OPT_SHARD:
            if (st_parse_shard(optarg, &shard_k, &shard_n))
                return usage_error("--shard: expected K/N, whole numbers with 0 <= K < N <= 2000000000, got '%s'", optarg);
            break;
        case ':': return usage_error("%s needs a value", argv[optind - 1]);
        default: return usage_error("unknown option '%s'", argv[optind - 1]);
        }
    }
    static char *mdirs[ST_MAX_MERGE];
    int nm = 0;
    for (int i = optind; i < argc; i++) {
        if (merge) {
            if (nm == ST_MAX_MERGE) return usage_error("--merge: at most %s folders", "4096");
            mdirs[nm++] = argv[i];
        } else if (!study_path) {
            study_path = argv[i];
        } else {
            return usage_error("one study file only (got '%s' too)", argv[i]);
        }
    }
    if (merge) {
        if (!out || nm < 1 || study_path) return usage_error("%s", "--merge takes shard folders and -o DIR");
        return st_merge(mdirs, nm, out, quiet);
    }
    if (!study_path) return usage_error("%s", "no study file given");
    if (!out && !dry && !bare) return usage_error("%s", "no study folder given (-o DIR)");

    /* MPI only when launched by mpirun: a plain run never touches it */
    int mpi = getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMIX_RANK") || getenv("PMI_RANK");
    int rank = 0, nranks = 1;
    if (mpi) {
        int provided = 0;
        MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        MPI_Comm_size(MPI_COMM_WORLD, &nranks);
        if (provided < MPI_THREAD_SERIALIZED && threads != 1 && rank == 0)
            fprintf(stderr, "breakshot-study: this MPI gives no thread support; one thread per rank\n");
        if (provided < MPI_THREAD_SERIALIZED) threads = 1;
    }
    char err[2048];
    st_study s;
    int lrc = st_study_load(study_path, &s, err, sizeof err);
    if (lrc) {
        if (rank == 0) fprintf(stderr, "breakshot-study: %s\n", err);
        return finish(mpi, lrc == -2 ? 1 : 2); /* memory or I/O: 1; a bad study file: 2 */
    }
    if (bare) {
        int rc = bench_bare(&s);
        st_study_free(&s);
        return finish(mpi, rc);
    }
    if (dry) {
        int rc = 0;
        if (rank == 0) {
            char *h = st_manifest_header(&s);
            /* the header up to the status column */
            char *cut = h ? strstr(h, ",status,") : NULL;
            if (cut) *cut = 0;
            if (h) printf("%s\r\n", h);
            else rc = 1;
            free(h);
            for (long j = shard_k; !rc && j < s.njobs; j += shard_n) {
                char vbuf[ST_VALUES_MAX], *vals[ST_MAX_PARAMS], *buf = NULL;
                size_t len = 0, cap = 0;
                char num[32];
                snprintf(num, sizeof num, "%ld", j);
                st_csv_field(&buf, &len, &cap, num, 1);
                st_job_values(&s, j, vals, vbuf, sizeof vbuf);
                for (int i = 0; i < s.nvary + s.nrand; i++) st_csv_field(&buf, &len, &cap, vals[i], 0);
                if (buf) printf("%s\r\n", buf);
                else rc = 1;
                free(buf);
            }
            if (rc) fprintf(stderr, "breakshot-study: out of memory\n");
            else if (!quiet) fprintf(stderr, "breakshot-study: %s: %ld jobs (dry run: nothing run)\n", study_path, s.njobs);
        }
        st_study_free(&s);
        return finish(mpi, rc);
    }
    /* rank 0 prepares the folder and the list of jobs to run */
    int code = 0, run = 1;
    long npending = 0, *pending = NULL;
    st_records rec = {0};
    if (rank == 0 && !noop) {
        char jd[4200], mp[4200], jobs[4200];
        snprintf(jd, sizeof jd, "%s/.jobs", out);
        snprintf(mp, sizeof mp, "%s/manifest.csv", out);
        snprintf(jobs, sizeof jobs, "%s/jobs", out);
        st_info info;
        int ir = st_info_read(out, &info, err, sizeof err), has_info = ir == 0;
        long nshard = st_shard_jobs(s.njobs, shard_k, shard_n);
        if (ir < 0) {
            fprintf(stderr, "breakshot-study: %s\n", err);
            code = ir == -2 ? 1 : 2; /* cannot be read (memory, I/O), or not a study's */
        } else if (has_info && !resume) {
            fprintf(stderr, "breakshot-study: %s already holds a study; --resume continues it, or choose another -o\n", out);
            code = 2;
        } else if (!has_info && (exists(mp) || exists(jd) || exists(jobs))) {
            fprintf(stderr, "breakshot-study: %s holds a manifest, jobs/ or a journal of no known study; not overwriting it\n",
                    out);
            code = 2;
        } else if (has_info && (strcmp(info.hash, s.hash) || info.njobs != s.njobs)) {
            fprintf(stderr, "breakshot-study: --resume: %s holds another study (the study file or its base scene changed)\n", out);
            code = 2;
        } else if (has_info && (info.k != shard_k || info.n != shard_n)) {
            fprintf(stderr, "breakshot-study: --resume: %s holds shard %ld/%ld, not %ld/%ld\n", out, info.k, info.n, shard_k,
                    shard_n);
            code = 2;
        }
        /* a resume: the records and the list of jobs still to run, in memory before anything is
           written (a study too large for the memory fails here, leaving the folder as it was) */
        if (!code && has_info) {
            remove_stale_temporaries(out);
            int maxrun = st_records_read(out, s.njobs, &rec, err, sizeof err);
            if (maxrun < 0) {
                fprintf(stderr, "breakshot-study: %s\n", err);
                code = 1;
            }
            run = maxrun + 1;
            if (!code && !(pending = malloc((size_t)(nshard + 1) * sizeof *pending))) {
                fprintf(stderr, "breakshot-study: out of memory for the list of %ld jobs\n", nshard);
                code = 1;
            }
            for (long j = shard_k; !code && j < s.njobs; j += shard_n)
                if (!(!rec.failed[j] && st_record_valid(out, &rec, j))) pending[npending++] = j;
            st_records_free(&rec);
        } else if (!code) {
            npending = nshard; /* a new study: every job of the shard, no list */
        }
        int out_existed = exists(out);
        if (!code && st_mkdirs(jd)) {
            fprintf(stderr, "breakshot-study: %s: cannot create: %s\n", jd, strerror(errno));
            code = 1;
        } else if (!code && !has_info && write_info(out, &s, shard_k, shard_n, err, sizeof err)) {
            fprintf(stderr, "breakshot-study: %s\n", err);
            code = 1;
            /* a new study that could not start leaves no folder behind (a rerun would be refused) */
            rmdir(jd);
            if (!out_existed) rmdir(out);
        }
    } else if (rank == 0) {
        npending = st_shard_jobs(s.njobs, shard_k, shard_n);
    }
    /* every job of the shard to run: no list (10^8 jobs would be 800 MB on every rank) */
    if (rank == 0 && pending && npending == st_shard_jobs(s.njobs, shard_k, shard_n)) {
        free(pending);
        pending = NULL;
    }
    if (mpi) {
        MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
        if (!code) {
            MPI_Bcast(&run, 1, MPI_INT, 0, MPI_COMM_WORLD);
            MPI_Bcast(&npending, 1, MPI_LONG, 0, MPI_COMM_WORLD);
            int listed = pending != NULL;
            MPI_Bcast(&listed, 1, MPI_INT, 0, MPI_COMM_WORLD);
            if (listed) {
                if (rank && !(pending = malloc((size_t)(npending + 1) * sizeof *pending))) {
                    fprintf(stderr, "breakshot-study: rank %d: out of memory for the list of %ld jobs\n", rank, npending);
                    MPI_Abort(MPI_COMM_WORLD, 1);
                }
                /* in pieces: a count is an int */
                for (long off = 0; off < npending; off += 1 << 28) {
                    long n = npending - off < (1 << 28) ? npending - off : 1 << 28;
                    MPI_Bcast(pending + off, (int)n, MPI_LONG, 0, MPI_COMM_WORLD);
                }
            }
        }
    }
    if (code) {
        free(pending);
        st_study_free(&s);
        if (mpi) MPI_Finalize();
        return code;
    }
    if (!threads) {
        long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
        const char *ls = getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
        long local = mpi && ls ? atol(ls) : 1;
        threads = (int)(ncpu / (local > 0 ? local : 1));
        if (threads < 1) threads = 1;
    }
    if (threads > npending && npending > 0 && nranks == 1) threads = (int)npending;
    if (noop && nranks > 1 && rank == 0) threads = 0; /* the coordinator alone hands out */
    int progress = !quiet && isatty(STDERR_FILENO);
    if (mpi) MPI_Bcast(&progress, 1, MPI_INT, 0, MPI_COMM_WORLD);
    run_state rs = {.s = &s, .dir = out, .run = run, .rank = rank, .nranks = nranks, .nthreads = threads, .mpi = mpi,
                    .noop = noop, .progress = progress, .chunk_fixed = chunk, .pending = pending, .npending = npending,
                    .shard_k = shard_k, .shard_n = shard_n};
    pthread_mutex_init(&rs.lock, NULL);
    const char *crash = getenv("BREAKSHOT_STUDY_CRASH");
    if (crash) {
        rs.crash_after = atol(crash);
        rs.crash_journal = strstr(crash, ":journal") != NULL;
    }
    rs.total_workers = threads;
    if (mpi) MPI_Allreduce(MPI_IN_PLACE, &rs.total_workers, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
    if (rs.total_workers < 1) rs.total_workers = 1;
    double t0 = now();
    const int ran = run_jobs(&rs); /* -1: no memory for the workers, no job run */
    double wall = now() - t0;
    int jerr = atomic_load(&rs.journal_error);
    if (mpi) {
        int mine = jerr;
        MPI_Reduce(&mine, &jerr, 1, MPI_INT, MPI_MAX, 0, MPI_COMM_WORLD);
    }
    if (rank == 0 && ran != 0) {
        fprintf(stderr, "breakshot-study: out of memory for %d worker threads; run again with --resume\n", threads);
        code = 1;
    } else if (rank == 0) {
        if (noop) {
            printf("coordinator: %ld jobs handed out in %.3f s (%.0f jobs/s), %ld chunk requests (%.0f requests/s), %d ranks x %d threads\n",
                   npending, wall, (double)npending / wall, rs.requests, (double)rs.requests / wall, nranks, threads);
        } else {
            long nfailed = 0;
            int maxrun = st_records_read(out, s.njobs, &rec, err, sizeof err);
            if (maxrun < 0 || st_manifest_write(out, &s, &rec, shard_k, shard_n, &nfailed, err, sizeof err)) {
                fprintf(stderr, "breakshot-study: %s\n", err);
                code = 1;
            } else if ((s.outputs & ST_OUT_DATASET) && dataset_annotations(out, &s, &rec, shard_k, shard_n, err, sizeof err)) {
                fprintf(stderr, "breakshot-study: %s\n", err);
                code = 1;
            } else {
                if (!quiet)
                    printf("breakshot-study: %ld jobs (%ld run now), %ld failed; %s/manifest.csv\n",
                           st_shard_jobs(s.njobs, shard_k, shard_n), npending, nfailed, out);
                code = nfailed || jerr ? 1 : 0;
            }
            if (bench_time) {
                /* rank 0's own jobs (all of them without MPI); the CPU time of the whole process */
                long mine = atomic_load(&rs.done);
                double sim = 1e-9 * (double)atomic_load(&rs.sim_ns);
                struct rusage ru;
                getrusage(RUSAGE_SELF, &ru);
                double cpu = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec + (double)ru.ru_stime.tv_sec +
                             1e-6 * (double)ru.ru_stime.tv_usec;
                printf("jobs: %ld in %.3f s wall (the run, start-up and manifest apart), %.3f s process cpu so far\n",
                       npending, wall, cpu);
                printf("simulations: %ld on rank 0, %.6f s wall inside bs_simulate (%.1f us each)\n", mine, sim,
                       1e6 * sim / (double)(mine ? mine : 1));
                printf("scenes: %ld made from the parsed base, %ld from the job's YAML\n", atomic_load(&rs.fast_scenes),
                       mine - atomic_load(&rs.fast_scenes));
                /* the overhead by phase, per job: the job's scene, its checks, the frees, the rest
                   of st_run_job (files, stats), the manifest row and journal line, and what is
                   left of the run's wall time (scheduling, progress; on one thread) */
                double per = 1e6 / (double)(mine ? mine : 1), jw = 1e-9 * (double)atomic_load(&rs.job_ns);
                double sc = 1e-9 * (double)atomic_load(&rs.scene_ns), ck = 1e-9 * (double)atomic_load(&rs.check_ns);
                double fr = 1e-9 * (double)atomic_load(&rs.free_ns), rw = 1e-9 * (double)atomic_load(&rs.row_ns);
                printf("overhead per job (us): scene %.2f, checks %.2f, frees %.2f, rest of the job %.2f, manifest row "
                       "and journal %.2f, between jobs %.2f\n",
                       per * sc, per * ck, per * fr, per * (jw - sim - sc - ck - fr), per * rw,
                       per * (wall * (double)(threads > 0 ? threads : 1) - jw - rw));
            }
            if (jerr)
                fprintf(stderr, "breakshot-study: %s; --resume runs those jobs again\n",
                        jerr == 2 ? "out of memory for a job or its journal record" : "a journal record could not be written");
            st_records_free(&rec);
        }
    }
    pthread_mutex_destroy(&rs.lock);
    free(pending);
    st_study_free(&s);
    return finish(mpi, code);
}
