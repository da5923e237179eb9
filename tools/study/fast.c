/* fast.c — a job's scene without its YAML: the base scene parsed once (bs_scene_base, the public API)
 * and each job's values set into a copy of it, with the scene parser's own per-key checks.
 *
 * The fast path takes a study only when every varied key and every value it can take is one that
 * bs_scene_base_make sets (the scene keys the library's key table marks `base`: shot.* and
 * shot.cue.*, rack.*, camera.*, sim.*, table.* and its holes, physics.*, balls.N.at ... with
 * numbers and words); otherwise every job goes through the YAML (st_job_yaml and the parser),
 * and so does any job the fast path refuses, so that its message is the YAML parser's (which
 * names the first bad key in file order). BREAKSHOT_STUDY_YAML=1 in the environment forces the
 * YAML for every job (the tests compare the two).
 *
 * The base is the public API's (bs_scene_base_*, include/breakshot/breakshot.h), which a C or
 * Python user's own Monte-Carlo loop may use the same way. */
#include <stdlib.h>
#include <string.h>

#include "breakshot/breakshot.h"
#include "study.h"

static const char *param_key(const st_study *s, int i) { return i < s->nvary ? s->vary[i].key : s->rand[i - s->nvary].key; }

void st_fast_init(st_study *s, const char *btext, size_t blen)
{
    s->fast = NULL;
    const char *force = getenv("BREAKSHOT_STUDY_YAML");
    if (force && *force && strcmp(force, "0")) return;
    int np = s->nvary + s->nrand;
    if (np > ST_MAX_PARAMS) return;
    bs_scene_base *b = NULL;
    bs_error err;
    if (bs_scene_base_from_yaml(btext, blen, "scene", &b, &err) != BS_OK) return;
    for (int i = 0; i < np; i++) {
        const st_param *p = i < s->nvary ? &s->vary[i] : &s->rand[i - s->nvary];
        int ok = 1;
        if (i < s->nvary || p->dist == ST_DIST_CHOICE) {
            for (int v = 0; v < p->nvalues && ok; v++) ok = bs_scene_base_can_set(b, p->key, p->values[v]);
        } else {
            ok = bs_scene_base_can_set(b, p->key, "0.5"); /* a number: st_format_double's text */
        }
        if (!ok) {
            bs_scene_base_free(b);
            return;
        }
    }
    s->fast = b;
}

void st_fast_free(st_study *s)
{
    bs_scene_base_free(s->fast);
    s->fast = NULL;
}

int st_fast_scene(const st_study *s, long j, bs_scene **out)
{
    *out = NULL;
    if (!s->fast) return -1;
    int np = s->nvary + s->nrand;
    char buf[ST_VALUES_MAX], *vals[ST_MAX_PARAMS];
    const char *keys[ST_MAX_PARAMS];
    st_job_values(s, j, vals, buf, sizeof buf);
    for (int i = 0; i < np; i++) keys[i] = param_key(s, i);
    bs_error err;
    return bs_scene_base_make(s->fast, np, keys, (const char *const *)vals, out, &err) == BS_OK ? 0 : -1;
}
