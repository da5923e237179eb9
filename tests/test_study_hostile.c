/* test_study_hostile.c — breakshot-study against a hostile user, hostile folders and a full disk
 * (issue 22): the -o folder's rules, --shard's strict numbers, the study file's limits and the
 * scene's YAML rules, the rule for paths (every file read or written inside the study folder:
 * hostile shard manifests, journals, study.info and links), FIFOs never waited on, an atomic
 * --merge, the stale temporary files a kill leaves, and a study too large for the memory.
 *
 * Each case is a small sim-only study of a 3-ball scene (milliseconds a job); the programs run
 * under `timeout` so that a FIFO waited on fails as exit 124, not as a hung suite. */
#include <criterion/criterion.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "testutil.h"

/* 4 jobs, each with its trajectory file */
static const char *STUDY4 = "base: three.yaml\nvary:\n  shot.speed: [2, 3, 4, 5]\noutputs: [summary, traj]\n";

static char *bin;
static void setup(void) { bin = tu_program("breakshot-study"); }
static void teardown(void) { free(bin); }

static char *slurp(const char *dir, const char *rel)
{
    char p[2048];
    snprintf(p, sizeof p, "%s/%s", dir, rel);
    return tu_read_file(p);
}

static int exists_in(const char *dir, const char *rel)
{
    char p[2048];
    snprintf(p, sizeof p, "%s/%s", dir, rel);
    struct stat st;
    return lstat(p, &st) == 0;
}

/* A folder with the scene, STUDY4 and, with shards, the study run as 2 shards (s0, s1). */
static char *setup_study(int shards)
{
    char *dir = tu_tempdir();
    free(tu_write_file(dir, "three.yaml", TU_SCENE3));
    free(tu_write_file(dir, "s.yaml", STUDY4));
    if (shards) {
        cr_assert_eq(tu_runf(NULL, "cd '%s' && '%s' s.yaml --shard 0/2 -o s0 -q && '%s' s.yaml --shard 1/2 -o s1 -q", dir,
                             bin, bin),
                     0);
    }
    return dir;
}

TestSuite(study_hostile, .init = setup, .fini = teardown, .timeout = 240);

/* -o: empty, an option, a regular file, a folder holding jobs/ of no study: exit 2, nothing
 * written, nothing the user had changed. */
Test(study_hostile, output_folder_rules)
{
    char *dir = setup_study(0), *out = NULL;
    /* -o "": once wrote /.jobs, /jobs/... and /manifest.csv */
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o '' -q", dir, bin), 2, "%s", out);
    cr_expect(strstr(out, "-o: an empty folder name"), "%s", out);
    free(out);
    cr_expect(!tu_exists("/manifest.csv") && !tu_exists("/.jobs/study.info"));
    /* -o naming a regular file: exit 2 (was 1), the file unchanged */
    free(tu_write_file(dir, "file", "mine\n"));
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o file -q", dir, bin), 2, "%s", out);
    cr_expect(strstr(out, "-o file: not a folder"), "%s", out);
    free(out);
    char *f = slurp(dir, "file");
    cr_expect_str_eq(f, "mine\n");
    free(f);
    /* -o swallowing the next option: "-o --threads 2" made a folder named --threads */
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o --threads 2 -q", dir, bin), 2, "%s", out);
    cr_expect(strstr(out, "-o needs a folder, got the option '--threads'"), "%s", out);
    free(out);
    cr_expect(!exists_in(dir, "--threads"));
    /* a folder with jobs/ but no .jobs/: refused, its file untouched (was overwritten silently) */
    cr_assert_eq(tu_runf(NULL, "mkdir -p '%s/old/jobs/000000' && echo mine > '%s/old/jobs/000000/traj.csv'", dir, dir), 0);
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o old -q", dir, bin), 2, "%s", out);
    cr_expect(strstr(out, "not overwriting it"), "%s", out);
    free(out);
    f = slurp(dir, "old/jobs/000000/traj.csv");
    cr_expect_str_eq(f, "mine\n");
    free(f);
    cr_expect(!exists_in(dir, "old/.jobs") && !exists_in(dir, "old/manifest.csv"));
    free(dir);
}

/* --shard K/N: digits only, 0 <= K < N <= 2e9; overflow and silent clamping refused with exit 2;
 * a shard past the last job is legal and empty. */
Test(study_hostile, shard_numbers_are_strict)
{
    char *dir = setup_study(0), *out = NULL;
    const char *bad[] = {"5/9223372036854775807", "0/99999999999999999999", "-1/3", "1/1",  "3/2", " 1/2",
                         "1/2x",                  "+1/2",                   "1/+2", "1/",   "/2",  "0x1/2",
                         "0/2000000001",          "1e3/2000"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int rc = tu_runf(&out, "cd '%s' && '%s' s.yaml --shard '%s' -o o%zu -q", dir, bin, bad[i], i);
        cr_expect_eq(rc, 2, "--shard '%s': exit %d: %s", bad[i], rc, out);
        cr_expect(strstr(out, "--shard: expected K/N"), "--shard '%s': %s", bad[i], out);
        free(out);
        char p[64];
        snprintf(p, sizeof p, "o%zu", i);
        cr_expect(!exists_in(dir, p), "--shard '%s' made its folder", bad[i]);
    }
    /* shard 9/2000000000 of 4 jobs: none of them, an empty manifest; the largest N */
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml --shard 9/2000000000 -o big -q", dir, bin), 0, "%s", out);
    free(out);
    char *m = slurp(dir, "big/manifest.csv");
    cr_assert_not_null(m);
    cr_expect(strstr(m, "job,shot.speed,") == m && !strstr(m, "\r\n0,") && !strchr(strstr(m, "\r\n") + 2, '\n'), "%s", m);
    free(m);
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml --shard 3/2000000000 -o big3 -q", dir, bin), 0, "%s", out);
    free(out);
    m = slurp(dir, "big3/manifest.csv");
    cr_expect(m && strstr(m, "\r\n3,5,ok,,jobs/000003/traj.csv,"), "%s", m);
    free(m);
    free(dir);
}

/* What the scene's rules refuse, refused in a study file too (exit 2, no folder), and the
 * study's own limits, each with its message. */
Test(study_hostile, study_file_rules_and_limits)
{
    char *dir = setup_study(0);
    /* 64 dotted parts, 80 KB key, 129 keys, a value too long */
    size_t big = 90000;
    char *deep = malloc(big), *longkey = malloc(big), *many = malloc(big), *longval = malloc(big);
    char *w = deep + sprintf(deep, "base: three.yaml\nvary:\n  shot");
    for (int i = 0; i < 64; i++) w += sprintf(w, ".a");
    sprintf(w, ": [1]\n");
    w = longkey + sprintf(longkey, "base: three.yaml\nvary:\n  ");
    for (int i = 0; i < 80000; i++) *w++ = 'k';
    sprintf(w, ": [1]\n");
    w = many + sprintf(many, "base: three.yaml\nvary:\n");
    for (int i = 0; i < 129; i++) w += sprintf(w, "  k%d: [1]\n", i);
    w = longval + sprintf(longval, "base: three.yaml\nvary:\n  rack.kind: [");
    for (int i = 0; i < 5000; i++) *w++ = 'x';
    sprintf(w, "]\n");
    struct {
        const char *text, *message;
    } cases[] = {
        {"base: three.yaml\nvary:\n  shot.speed: [2]\n---\nbase: other.yaml\n",
         "bad.yaml:5:1: a study file holds one YAML document; a second one starts here"},
        {"base: three.yaml\nvary:\n  shot.speed: [*nope]\n", "bad.yaml:3:17: an alias (*nope)"},
        {"base: three.yaml\nvary:\n  shot.speed: [&a 2, *a]\n", "bad.yaml:3:23: an alias (*a)"},
        {"base: three.yaml\nrandom:\n  count: \"10\"\n", "bad.yaml:3:11: random.count: expected a number, got a quoted string"},
        {"base: three.yaml\nrandom:\n  count: 2\n  set:\n    shot.aim: {uniform: ['1', 2]}\n",
         "random.set.shot.aim.uniform: expected a number, got a quoted string"},
        {"base: three.yaml\nrandom:\n  count: 2\n  set:\n    shot.aim: {uniform: [-1.7e308, 1.7e308]}\n",
         "bad.yaml:5:26: random.set.shot.aim.uniform: b - a must be a finite number, got [-1.7e+308, 1.7e+308]"},
        {deep, "bad.yaml:3:3: vary: 'shot.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a...' has 65 dotted parts; a scene key has at most 16"},
        {longkey, "bad.yaml:3:3: vary: a key of 80000 bytes; at most 200"},
        {many, "bad.yaml:3:3: 129 varied keys (vary and random.set); at most 128"},
        {longval, "bad.yaml:3:15: a value of 5000 bytes as text; at most 4096"},
        {"base: three.yaml\nvary:\n  shot.speed: [[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]\n", "nested more than 16 levels deep"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        tu_expect_study_refused(bin, dir, cases[i].text, cases[i].message, i);
    free(deep);
    free(longkey);
    free(many);
    free(longval);
    free(dir);
}

/* More than 64 varied keys: each job's values are its own (idx[64] once made keys 64 and up
 * share one index). 66 keys of the base's 16 balls (at.0, at.1 of each, radius) and the shot's:
 * the first 64 with one value, the last two with two, so the grid is 2 x 2 and the values of
 * job j are (j / 2, j % 2) of those two lists, in the manifest as the documented order says. */
Test(study_hostile, more_than_64_varied_keys)
{
    char *dir = tu_tempdir();
    char scene_text[4096], *w = scene_text;
    w += sprintf(w, "table: {kind: pool}\nshot: {ball: 0, speed: 1}\nsim: {until: 0.1}\nballs:\n");
    for (int b = 0; b < 16; b++) w += sprintf(w, "  - {number: %d, at: [%.2f, %.2f]}\n", b, -0.9 + 0.12 * b, (b % 2) * 0.2);
    free(tu_write_file(dir, "sixteen.yaml", scene_text));
    char study[8192];
    w = study + sprintf(study, "base: sixteen.yaml\nvary:\n");
    int nkeys = 0;
    for (int b = 0; b < 16; b++) {
        w += sprintf(w, "  balls.%d.radius: [0.0285]\n", b), nkeys++;
        w += sprintf(w, "  balls.%d.at.1: [%.2f]\n", b, (b % 2) * 0.2), nkeys++;
    }
    for (int b = 1; b < 16; b++) w += sprintf(w, "  balls.%d.at.0: [%.2f]\n", b, -0.9 + 0.12 * b), nkeys++;
    const char *more[] = {"camera.fov: [40]",       "camera.width: [64]",     "camera.height: [48]",  "camera.spp: [4]",
                          "camera.shutter: [0.1]",  "physics.g: [9.81]",      "physics.mass: [0.17]", "physics.mu_slide: [0.2]",
                          "physics.e_ball: [0.95]", "physics.e_cushion: [0.8]", "physics.e_table: [0.5]",
                          "physics.spin_decel: [10]", "sim.until: [0.1]",     "sim.keyframe_tolerance: [0.0001]",
                          "shot.side: [0]",         "shot.elevation: [0]",    "shot.follow: [0]"};
    for (size_t i = 0; i < sizeof more / sizeof more[0]; i++) w += sprintf(w, "  %s\n", more[i]), nkeys++;
    /* keys 65 and 66 (0-based 64, 65) */
    w += sprintf(w, "  shot.speed: [1.5, 2.5]\n  shot.aim: [10, 20]\n");
    cr_assert_eq(nkeys, 64);
    free(tu_write_file(dir, "s.yaml", study));
    char *out = NULL;
    cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml --dry-run -q", dir, bin), 0, "%s", out);
    /* the last two columns of each row */
    const char *want[4] = {",1.5,10\r\n", ",1.5,20\r\n", ",2.5,10\r\n", ",2.5,20\r\n"};
    for (int j = 0; j < 4; j++) {
        char start[16];
        snprintf(start, sizeof start, "\r\n%d,", j);
        const char *row = strstr(out, start);
        cr_assert_not_null(row, "job %d: %s", j, out);
        const char *end = strstr(row + 2, "\r\n");
        cr_assert_not_null(end);
        size_t wl = strlen(want[j]);
        cr_expect(!strncmp(end + 2 - wl, want[j], wl), "job %d: %.*s", j, (int)(end - row), row);
    }
    free(out);
    free(dir);
}

/* --merge and hostile shard folders: "../" and absolute paths in a manifest's file column, a link
 * inside a shard, study.info's numbers out of range, a header of another study: refused, with
 * nothing written anywhere (no merged folder, nothing outside). */
Test(study_hostile, merge_refuses_hostile_shards)
{
    char *dir = setup_study(1), *out = NULL;
    cr_assert_eq(tu_runf(&out, "cd '%s' && '%s' --merge s0 s1 -o good -q", dir, bin), 0, "%s", out);
    free(out);
    cr_expect(exists_in(dir, "good/manifest.csv") && exists_in(dir, "good/jobs/000003/traj.csv"));
    /* a copy of shard 0 whose manifest names ../../outside/x.csv (a file made to match) */
    cr_assert_eq(tu_runf(NULL,
                         "cd '%s' && mkdir -p outside && cp s0/jobs/000000/traj.csv outside/x.csv && "
                         "cp -r s0 h0 && sed -i 's|jobs/000000/traj.csv|jobs/000000/../../outside/x.csv|' h0/manifest.csv",
                         dir),
                 0);
    int rc = tu_runf(&out, "cd '%s' && '%s' --merge h0 s1 -o m1 -q", dir, bin);
    cr_expect_eq(rc, 2, "%s", out);
    cr_expect(strstr(out, "not a file of jobs/000000/"), "%s", out);
    free(out);
    cr_expect(!exists_in(dir, "m1") && !exists_in(dir, "outside/x.csv.tmp") && !exists_in(dir, "m1/../outside"));
    /* an absolute path */
    cr_assert_eq(tu_runf(NULL, "cd '%s' && cp -r s0 h1 && sed -i \"s|jobs/000000/traj.csv|$PWD/outside/x.csv|\" h1/manifest.csv",
                         dir),
                 0);
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' --merge h1 s1 -o m2 -q", dir, bin), 2, "%s", out);
    free(out);
    cr_expect(!exists_in(dir, "m2"));
    /* a job folder of the shard that is a link out of it */
    cr_assert_eq(tu_runf(NULL, "cd '%s' && cp -r s0 h2 && mv h2/jobs/000002 outside/j2 && ln -s ../../outside/j2 h2/jobs/000002",
                         dir),
                 0);
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' --merge h2 s1 -o m3 -q", dir, bin), 1, "%s", out);
    cr_expect(strstr(out, "a symbolic link inside the study folder; not followed"), "%s", out);
    free(out);
    cr_expect(!exists_in(dir, "m3"));
    /* study.info out of range: shards, jobs, K, N (once heap overflows) */
    const char *infos[] = {"shard=5/2", "shard=0/9223372036854775807", "jobs=-1", "jobs=99999999999", "shard=-1/2",
                           "shard=0/0"};
    for (size_t i = 0; i < sizeof infos / sizeof infos[0]; i++) {
        const char *key = infos[i][0] == 's' ? "shard" : "jobs";
        cr_assert_eq(tu_runf(NULL, "cd '%s' && rm -rf h3 && cp -r s0 h3 && sed -i 's|^%s=.*|%s|' h3/.jobs/study.info", dir, key,
                             infos[i]),
                     0);
        rc = tu_runf(&out, "cd '%s' && '%s' --merge h3 s1 -o m4 -q", dir, bin);
        cr_expect_eq(rc, 2, "%s: exit %d: %s", infos[i], rc, out);
        cr_expect(strstr(out, "h3/.jobs/study.info: not a study's"), "%s: %s", infos[i], out);
        free(out);
        cr_expect(!exists_in(dir, "m4"));
    }
    /* N of 5000 (more than --merge takes) */
    cr_assert_eq(tu_runf(NULL, "cd '%s' && rm -rf h3 && cp -r s0 h3 && sed -i 's|^shard=.*|shard=0/5000|' h3/.jobs/study.info", dir),
                 0);
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' --merge h3 s1 -o m4 -q", dir, bin), 2, "%s", out);
    cr_expect(strstr(out, "at most 4096 shards are merged"), "%s", out);
    free(out);
    /* a shard whose header is not the other's */
    cr_assert_eq(tu_runf(NULL, "cd '%s' && cp -r s1 h4 && sed -i '1s|shot.speed|shot.aim|' h4/manifest.csv", dir), 0);
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' --merge s0 h4 -o m5 -q", dir, bin), 2, "%s", out);
    cr_expect(strstr(out, "its header is not s0's"), "%s", out);
    free(out);
    cr_expect(!exists_in(dir, "m5"));
    free(dir);
}

/* --merge -o onto a folder that holds something (another study's): refused, its manifest
 * byte-identical; an empty folder is taken; the merged folder equals the shards' files. */
Test(study_hostile, merge_never_overwrites)
{
    char *dir = setup_study(1), *out = NULL;
    cr_assert_eq(tu_runf(NULL, "cd '%s' && '%s' s.yaml -o other -q", dir, bin), 0);
    char *before = slurp(dir, "other/manifest.csv");
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' --merge s0 s1 -o other -q", dir, bin), 2, "%s", out);
    cr_expect(strstr(out, "-o other: the folder holds files"), "%s", out);
    free(out);
    char *after = slurp(dir, "other/manifest.csv");
    cr_expect_str_eq(after, before);
    free(before);
    free(after);
    /* into a shard's own folder: refused as well (it holds files) */
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' --merge s0 s1 -o s0 -q", dir, bin), 2, "%s", out);
    free(out);
    /* an empty folder: merged into */
    cr_assert_eq(tu_runf(&out, "cd '%s' && mkdir empty && '%s' --merge s0 s1 -o empty -q && "
                               "cmp empty/jobs/000001/traj.csv s1/jobs/000001/traj.csv && ls -A . | grep -c merge-tmp",
                         dir, bin),
                 1, "%s", out); /* grep -c: 0 temporary folders left (its exit 1) */
    free(out);
    free(dir);
}

/* A FIFO where a study, a resume or a merge reads a file: refused, never waited on (exit 124 from
 * timeout would be a hang). */
Test(study_hostile, fifo_is_never_waited_on)
{
    char *dir = setup_study(1), *out = NULL;
    /* .jobs/study.info of a folder: a plain run, a resume, a merge */
    cr_assert_eq(tu_runf(NULL, "cd '%s' && mkdir -p f1/.jobs && mkfifo f1/.jobs/study.info", dir), 0);
    int rc = tu_runf(&out, "cd '%s' && timeout 20 '%s' s.yaml -o f1 -q", dir, bin);
    cr_expect_eq(rc, 2, "plain run, study.info a FIFO: exit %d: %s", rc, out);
    cr_expect(strstr(out, "FIFO"), "%s", out);
    free(out);
    rc = tu_runf(&out, "cd '%s' && timeout 20 '%s' s.yaml -o f1 -q --resume", dir, bin);
    cr_expect_eq(rc, 2, "resume, study.info a FIFO: exit %d: %s", rc, out);
    free(out);
    rc = tu_runf(&out, "cd '%s' && timeout 20 '%s' --merge f1 s1 -o m -q", dir, bin);
    cr_expect_eq(rc, 2, "merge, study.info a FIFO: exit %d: %s", rc, out);
    free(out);
    /* a journal */
    cr_assert_eq(tu_runf(NULL, "cd '%s' && '%s' s.yaml -o f2 -q && mkfifo f2/.jobs/journal-000005-00000-000.log", dir, bin), 0);
    rc = tu_runf(&out, "cd '%s' && timeout 20 '%s' s.yaml -o f2 -q --resume", dir, bin);
    cr_expect_eq(rc, 1, "resume, a journal a FIFO: exit %d: %s", rc, out);
    cr_expect(strstr(out, "journal-000005-00000-000.log: not a regular file"), "%s", out);
    free(out);
    /* a job's file: the resume reruns the job, whose file replaces the FIFO */
    cr_assert_eq(tu_runf(NULL, "cd '%s' && '%s' s.yaml -o f3 -q && rm f3/jobs/000002/traj.csv && mkfifo f3/jobs/000002/traj.csv",
                         dir, bin),
                 0);
    rc = tu_runf(&out, "cd '%s' && timeout 20 '%s' s.yaml -o f3 --resume", dir, bin);
    cr_expect_eq(rc, 0, "resume, a job file a FIFO: exit %d: %s", rc, out);
    cr_expect(strstr(out, "4 jobs (1 run now)"), "%s", out);
    free(out);
    struct stat st;
    char p[1024];
    snprintf(p, sizeof p, "%s/f3/jobs/000002/traj.csv", dir);
    cr_expect(stat(p, &st) == 0 && S_ISREG(st.st_mode));
    /* a shard's manifest and a shard's job file, for --merge */
    cr_assert_eq(tu_runf(NULL, "cd '%s' && cp -r s0 g0 && rm g0/manifest.csv && mkfifo g0/manifest.csv", dir), 0);
    rc = tu_runf(&out, "cd '%s' && timeout 20 '%s' --merge g0 s1 -o m -q", dir, bin);
    cr_expect_eq(rc, 1, "merge, a manifest a FIFO: exit %d: %s", rc, out);
    cr_expect(strstr(out, "FIFO"), "%s", out);
    free(out);
    cr_assert_eq(tu_runf(NULL, "cd '%s' && cp -r s0 g1 && rm g1/jobs/000002/traj.csv && mkfifo g1/jobs/000002/traj.csv", dir), 0);
    rc = tu_runf(&out, "cd '%s' && timeout 20 '%s' --merge g1 s1 -o m -q", dir, bin);
    cr_expect_eq(rc, 1, "merge, a job file a FIFO: exit %d: %s", rc, out);
    cr_expect(strstr(out, "FIFO"), "%s", out);
    free(out);
    cr_expect(!exists_in(dir, "m"));
    free(dir);
}

/* kill -9 during the manifest's (or study.info's) rename leaves their temporary siblings:
 * --resume removes them. A journal or job folder that is a link: not followed. */
Test(study_hostile, resume_cleans_up_and_follows_no_link)
{
    char *dir = setup_study(0), *out = NULL;
    cr_assert_eq(tu_runf(NULL, "cd '%s' && '%s' s.yaml -o r -q && touch r/.manifest.tmp-4242.csv r/.manifest.tmp-17-3.csv "
                               "r/.jobs/.study.tmp-4242.info",
                         dir, bin),
                 0);
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o r -q --resume && ls -A r r/.jobs", dir, bin), 0, "%s", out);
    cr_expect(!strstr(out, ".tmp-"), "%s", out);
    free(out);
    /* a job folder replaced by a link out of the study folder: the resume does not write there */
    cr_assert_eq(tu_runf(NULL, "cd '%s' && mkdir elsewhere && rm -r r/jobs/000001 && ln -s ../../elsewhere r/jobs/000001", dir), 0);
    int rc = tu_runf(&out, "cd '%s' && '%s' s.yaml -o r -q --resume", dir, bin);
    cr_expect_eq(rc, 1, "%s", out);
    free(out);
    char *m = slurp(dir, "r/manifest.csv");
    cr_expect(m && strstr(m, "\r\n1,3,failed,jobs/000001: cannot create: Not a directory,"), "%s", m);
    free(m);
    cr_expect_eq(tu_runf(&out, "ls -A '%s/elsewhere'", dir), 0);
    cr_expect_str_eq(out, "");
    free(out);
    /* a journal line (checksum and all) naming a file outside the folder, of the right SHA-256:
       that record is not whole (it was taken), its job reruns */
    cr_assert_eq(tu_runf(NULL, "cd '%s' && '%s' s.yaml -o r2 -q && echo x > outside.csv", dir, bin), 0);
    char *sha = NULL;
    cr_assert_eq(tu_runf(&sha, "cd '%s' && sha256sum outside.csv | cut -c1-64", dir), 0);
    sha[64] = 0;
    char line[512];
    int n = snprintf(line, sizeof line, "0\t0.001000\t0\t../outside.csv=%s\t0,2,forged", sha);
    unsigned long long h = 0xcbf29ce484222325ull; /* FNV-1a 64 of what precedes the last TAB (journal.c) */
    for (int i = 0; i < n; i++) h = (h ^ (unsigned char)line[i]) * 0x100000001b3ull;
    snprintf(line + n, sizeof line - (size_t)n, "\t%016llx\n", h);
    free(sha);
    char jp[1024];
    snprintf(jp, sizeof jp, "%s/r2/.jobs/journal-000009-00000-000.log", dir);
    FILE *jf = fopen(jp, "w");
    cr_assert_not_null(jf);
    fputs(line, jf);
    fclose(jf);
    cr_expect_eq(tu_runf(&out, "cd '%s' && '%s' s.yaml -o r2 --resume", dir, bin), 0, "%s", out);
    cr_expect(strstr(out, "4 jobs (1 run now)"), "%s", out);
    free(out);
    m = slurp(dir, "r2/manifest.csv");
    cr_expect(m && strstr(m, "\r\n0,2,ok,,jobs/000000/traj.csv,") && !strstr(m, "forged"), "%s", m);
    free(m);
    free(dir);
}

/* 3e8 jobs when memory is short (ulimit -v 1 GB; not under ASan, whose shadow memory needs
 * more): a new run allocates nothing per job before it starts (it once crashed on an unchecked
 * malloc of 33 bytes a job, or left study.info behind on the clean path so that a rerun was
 * refused); a resume, which needs every job's record (25 bytes a job), says "out of memory" and
 * exits 1 before it changes anything. */
Test(study_hostile, huge_study_when_memory_is_short)
{
    if (getenv("BREAKSHOT_ASAN")) cr_skip_test("ulimit -v and ASan's shadow memory do not mix");
    char *dir = setup_study(0), *out = NULL;
    free(tu_write_file(dir, "huge.yaml", "base: three.yaml\nrandom:\n  count: 300000000\n  set:\n    shot.aim: {uniform: [-1, 1]}\n"));
    /* the new run works until it is killed after 3 s */
    cr_assert_eq(tu_runf(&out, "cd '%s' && (ulimit -v 1000000; timeout -s KILL 3 '%s' huge.yaml -o h -q -t 1); echo rc=$?", dir, bin),
                 0);
    cr_expect(strstr(out, "rc=137"), "%s", out);
    free(out);
    cr_expect(exists_in(dir, "h/.jobs/study.info") && exists_in(dir, "h/.jobs/journal-000001-00000-000.log"));
    cr_assert_eq(tu_runf(NULL, "cd '%s' && ls -lA h/.jobs > before", dir), 0);
    int rc = tu_runf(&out, "cd '%s' && ulimit -v 1000000 && '%s' huge.yaml -o h -q -t 1 --resume", dir, bin);
    cr_expect_eq(rc, 1, "%s", out);
    cr_expect(strstr(out, "out of memory for 300000000 job records"), "%s", out);
    free(out);
    cr_expect_eq(tu_runf(&out, "cd '%s' && ls -lA h/.jobs | cmp - before", dir), 0, "%s", out);
    free(out);
    free(dir);
}
