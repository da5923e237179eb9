/* fast.c — a job's scene without its YAML: the base scene parsed once (scene_base, common/scene.h)
 * and each job's values set into a copy of it, with the scene parser's own per-key checks.
 *
 * The fast path takes a study only when every varied key and every value it can take is one that
 * scene_base_apply sets (shot.*, rack.*, camera.*, sim.*, table.*, physics.*, balls.N.at ... with
 * numbers and words); otherwise every job goes through the YAML (st_job_yaml and the parser),
 * and so does any job the fast path refuses, so that its message is the YAML parser's (which
 * names the first bad key in file order). BREAKSHOT_STUDY_YAML=1 in the environment forces the
 * YAML for every job (the tests compare the two).
 *
 * The job's bs_scene wraps the scene as the library's own loaders do (lib/api_internal.h): the
 * public API has no call that takes a parsed scene. */
#include <stdlib.h>
#include <string.h>

#include "api_internal.h"
#include "scene.h"
#include "study.h"

static const char *param_key(const st_study *s, int i) { return i < s->nvary ? s->vary[i].key : s->rand[i - s->nvary].key; }

void st_fast_init(st_study *s, const char *btext, size_t blen)
{
    s->fast = NULL;
    const char *force = getenv("BREAKSHOT_STUDY_YAML");
    if (force && *force && strcmp(force, "0")) return;
    int np = s->nvary + s->nrand;
    if (np > 128) return;
    scene_base *b = NULL;
    char err[512];
    if (scene_base_load(btext, blen, "scene", &b, err, sizeof err) != 0) return;
    for (int i = 0; i < np; i++) {
        const st_param *p = i < s->nvary ? &s->vary[i] : &s->rand[i - s->nvary];
        int ok = 1;
        if (i < s->nvary || p->dist == ST_DIST_CHOICE) {
            for (int v = 0; v < p->nvalues && ok; v++) ok = scene_base_can_set(b, p->key, p->values[v]);
        } else {
            ok = scene_base_can_set(b, p->key, "0.5"); /* a number: st_format_double's text */
        }
        if (!ok) {
            scene_base_free(b);
            return;
        }
    }
    s->fast = b;
}

void st_fast_free(st_study *s)
{
    scene_base_free(s->fast);
    s->fast = NULL;
}

int st_fast_scene(const st_study *s, long j, bs_scene **out)
{
    *out = NULL;
    if (!s->fast) return -1;
    int np = s->nvary + s->nrand;
    char buf[16384], *vals[128];
    const char *keys[128];
    st_job_values(s, j, vals, buf, sizeof buf);
    for (int i = 0; i < np; i++) keys[i] = param_key(s, i);
    bs_scene *h = malloc(sizeof *h);
    if (!h) return -1;
    char err[BS_ERROR_MAX];
    if (scene_base_apply(s->fast, np, keys, (const char *const *)vals, "scene", &h->s, err, sizeof err) != 0) {
        free(h);
        return -1;
    }
    *out = h;
    return 0;
}
