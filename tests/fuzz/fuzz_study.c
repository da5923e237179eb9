/* fuzz_study.c — the study file (breakshot-study's input), from bytes in memory.
 *
 * The bytes are parsed as a study file whose base scene is a small fixed scene written once into
 * a temporary folder (the study is named as if it lay beside it, so `base: base.yaml` resolves).
 * Every input must be refused with a message or load into a study that keeps study.h's promises;
 * for a loaded study the scenes of its first and last jobs are made and parsed (no job is run):
 * a job whose values are out of range is refused with a message, as a study run records it.
 *
 * Differentially: where the study takes the fast path (the base parsed once, each job's values
 * set into it: tools/study/fast.c, bs_scene_base_make), the job's scene made so must be the scene of
 * the job's YAML, byte for byte (the scene struct with its pointers set aside, then each ball's
 * keys), and the two must accept and refuse the same jobs. */
#include <assert.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "api_internal.h"
#include "fuzz.h"
#include "scene.h"
#include "study.h"

static char study_path[256];

static const char base_scene[] = "table: {kind: pool}\n"
                                 "camera: {width: 32, height: 24, spp: 1, shutter: 0.1}\n"
                                 "shot: {ball: 0, speed: 2, aim: 0}\n"
                                 "balls:\n"
                                 "  - {number: 0, at: [-0.6, 0]}\n"
                                 "  - {number: 1, at: [0.3, 0.01]}\n";

static void setup(void)
{
    char dir[] = "/tmp/breakshot-fuzz-study-XXXXXX";
    if (!mkdtemp(dir)) abort();
    char base[200];
    snprintf(base, sizeof base, "%s/base.yaml", dir);
    FILE *f = fopen(base, "w");
    if (!f || fwrite(base_scene, 1, sizeof base_scene - 1, f) != sizeof base_scene - 1 || fclose(f) != 0) abort();
    snprintf(study_path, sizeof study_path, "%s/study.yaml", dir);
}

/* The two scenes hold the same bytes, less their own pointers (the name, each ball's keys) and
 * the places in the text (for messages: the base's file against the job's YAML), and the same
 * keys. */
static void same_scene(const scene *a, const scene *b)
{
    static scene x, y;
    x = *a;
    y = *b;
    x.path = y.path = NULL;
    const scene_pos none = {0, 0};
    x.camera.pos = y.camera.pos = x.rack.pos = y.rack.pos = x.shot.pos = y.shot.pos = none;
    x.table.pos = y.table.pos = x.shot.cue.pos = y.shot.cue.pos = none;
    for (int i = 0; i < SCENE_MAX_BALLS; i++) {
        x.balls[i].keys = y.balls[i].keys = NULL;
        x.balls[i].pos = y.balls[i].pos = none;
    }
    if (memcmp(&x, &y, sizeof x) != 0) abort(); /* the fast path's scene differs from the YAML's */
    for (int i = 0; i < a->nballs; i++)
        if (memcmp(a->balls[i].keys, b->balls[i].keys, (size_t)a->balls[i].nkeys * sizeof *a->balls[i].keys) != 0)
            abort(); /* a ball's keys differ */
}

static void check_job(const st_study *st, long j)
{
    size_t len = 0;
    char *yaml = st_job_yaml(st, j, &len);
    if (!yaml) return; /* out of memory */
    scene s;
    char err[1024] = "";
    int ok = scene_load_string(yaml, len, "scene", &s, err, sizeof err) == 0;
    if (!ok) assert(err[0] != 0);
    free(yaml);
    bs_scene *fast = NULL;
    if (st->fast && st_fast_scene(st, j, &fast) == 0) {
        assert(ok); /* the fast path accepted what the YAML refuses */
        same_scene(&fast->s, &s);
        bs_scene_free(fast);
    } else if (st->fast && ok) {
        abort(); /* the fast path refused what the YAML accepts */
    }
    if (ok) scene_free(&s);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!study_path[0]) setup();
    st_study st;
    char err[1024] = "";
    if (st_study_load_string((const char *)data, size, study_path, &st, err, sizeof err) != 0) {
        assert(err[0] != 0); /* a refusal always says why */
        return 0;
    }
    assert(st.njobs >= 1 && st.njobs == st.ngrid * st.count && strlen(st.hash) == 64);
    check_job(&st, 0);
    if (st.njobs > 1) check_job(&st, st.njobs - 1);
    st_study_free(&st);
    return 0;
}
