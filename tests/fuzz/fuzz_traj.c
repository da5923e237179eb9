/* fuzz_traj.c — the trajectory reader, from bytes in memory, and traj_apply onto a one-ball scene.
 * An accepted trajectory must keep traj.h's promises: ball numbers 0..15, strictly increasing
 * times per ball, unit quaternions, finite values. */
#include <assert.h>
#include <math.h>
#include <string.h>

#include "fuzz.h"
#include "scene.h"
#include "traj.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    traj t;
    char err[1024];
    if (traj_read_mem("fuzz.csv", (const char *)data, size, &t, err, sizeof err) != 0) {
        assert(err[0] != 0);
        return 0;
    }
    for (int i = 0; i < t.nballs; i++) {
        const traj_ball *b = &t.balls[i];
        assert(b->number >= 0 && b->number <= 15 && b->nkeys >= 1);
        for (int k = 0; k < b->nkeys; k++) {
            const scene_key *q = &b->keys[k];
            assert(isfinite(q->t) && isfinite(q->p.x) && isfinite(q->p.y) && isfinite(q->p.z));
            assert(fabs(q_dot(q->q, q->q) - 1.0) < 1e-9);
            if (k) assert(q->t > b->keys[k - 1].t);
        }
    }
    scene s;
    scene_defaults(&s);
    static const char one[] = "balls:\n  - {number: 0, at: [0, 0]}\n";
    if (scene_load_string(one, sizeof one - 1, "one.yaml", &s, err, sizeof err) == 0) {
        traj_apply(&s, &t, "fuzz.csv", err, sizeof err);
        scene_free(&s);
    }
    traj_free(&t);
    return 0;
}
