/* spec.c — the study file: parse and check it, expand it into jobs, and give each job its scene.
 *
 * Jobs. `vary` is a grid: every combination of its keys' values, the first key varying slowest
 * (nested loops in file order). `random` adds `count` draws per grid point. Job j is grid point
 * g = j / count and draw r = j % count (count = 1 without `random`); njobs = grid size x count.
 * Job j's random values depend on (seed, j) only: the k-th uniform number of job j is the
 * SplitMix64 finaliser of a state made from seed and j (st_uniform01), so no stream is shared
 * and any job can be recomputed alone, on any rank, in any order.
 *
 * Scenes. A varied key is a dotted path into the base scene's YAML ("camera.shutter",
 * "balls.0.at.1": a number indexes a list). At load the base scene is parsed once, each path's
 * node is replaced by a placeholder (missing mappings and keys are created), and the document is
 * emitted as text split at the placeholders (st_template). A job's scene is that text with its
 * values in the slots, loaded by bs_scene_from_yaml: every check and message is the scene
 * parser's own. That costs a YAML parse per job; for the keys and values it knows, fast.c makes
 * the same scene from the base parsed once (st_fast_init, called at the end of the load).
 */
#include <errno.h>
#include <libfyaml.h>
#include <math.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "breakshot/breakshot.h"
#include "fileio.h"
#include "number.h"
#include "vec.h"
#include "scene.h"
#include "status.h"
#include "study.h"

/* ---- messages ------------------------------------------------------------------------------ */

typedef struct {
    const char *path;
    char *err;
    size_t errlen;
    int failed;
} ctx;

/* A message that ends "out of memory" (ours, the scene parser's, fileio's) is not bad input:
 * the load returns -2 for it (exit 1, not 2). */
static int is_nomem(const char *m)
{
    size_t n = strlen(m), k = strlen("out of memory");
    return n >= k && !strcmp(m + n - k, "out of memory");
}

/* Position of a node: a scalar's token; a mapping's first key; a sequence's first item. */
static void pos_of(struct fy_node *n, int *line, int *col)
{
    *line = 1, *col = 1;
    for (int depth = 0; n && depth < 64; depth++) {
        void *it = NULL;
        switch (fy_node_get_type(n)) {
        case FYNT_SCALAR: {
            struct fy_token *t = fy_node_get_scalar_token(n);
            const struct fy_mark *m = t ? fy_token_start_mark(t) : NULL;
            if (m) *line = m->line + 1, *col = m->column + 1;
            return;
        }
        case FYNT_MAPPING: {
            struct fy_node_pair *p = fy_node_mapping_iterate(n, &it);
            n = p ? fy_node_pair_key(p) : NULL;
            break;
        }
        case FYNT_SEQUENCE:
            n = fy_node_sequence_iterate(n, &it);
            break;
        }
    }
}

static int fail_at(ctx *c, struct fy_node *n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int fail_at(ctx *c, struct fy_node *n, const char *fmt, ...)
{
    if (c->failed) return -1;
    c->failed = 1;
    int line, col;
    pos_of(n, &line, &col);
    int k = snprintf(c->err, c->errlen, "%s:%d:%d: ", c->path, line, col);
    if (k < 0 || (size_t)k >= c->errlen) return -1;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->err + k, c->errlen - (size_t)k, fmt, ap);
    va_end(ap);
    return -1;
}

/* A whole message (it names its own place). */
static int fail_msg(ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail_msg(ctx *c, const char *fmt, ...)
{
    if (c->failed) return -1;
    c->failed = 1;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->err, c->errlen, fmt, ap);
    va_end(ap);
    return -1;
}

static char *scalar_dup(struct fy_node *n)
{
    size_t len = 0;
    const char *t = fy_node_get_scalar(n, &len);
    char *s = malloc(len + 1);
    if (s) {
        memcpy(s, t, len);
        s[len] = 0;
    }
    return s;
}

static int is_scalar(struct fy_node *n) { return n && fy_node_get_type(n) == FYNT_SCALAR; }

static int get_double(ctx *c, struct fy_node *n, const char *what, double *out)
{
    if (!is_scalar(n)) return fail_at(c, n, "%s: expected a number", what);
    if (fy_node_get_style(n) != FYNS_PLAIN) /* "10" is a string, not a number */
        return fail_at(c, n, "%s: expected a number, got a quoted string", what);
    size_t len = 0;
    const char *s = fy_node_get_scalar(n, &len);
    double v;
    /* the project's one number parser (common/number.h), with its reasons */
    const num_status st = s ? num_parse(s, len, &v) : NUM_EMPTY;
    if (st != NUM_OK)
        return fail_at(c, n, "%s: '%.*s%s' %s", what, (int)(len < 40 ? len : 40), s ? s : "", len > 40 ? "..." : "",
                       num_reason(st));
    *out = v;
    return 0;
}

static int get_long(ctx *c, struct fy_node *n, const char *what, long lo, long hi, long *out)
{
    double v;
    if (get_double(c, n, what, &v)) return -1;
    if (v != floor(v) || v < (double)lo || v > (double)hi)
        return fail_at(c, n, "%s: expected a whole number in [%ld, %ld], got %g", what, lo, hi, v);
    *out = (long)v;
    return 0;
}

/* One-line flow YAML of a node, as it goes into a scene and into the manifest. */
static char *flow_text(struct fy_node *n)
{
    if (is_scalar(n)) {
        /* a plain scalar as written; a quoted one keeps its quotes through the emitter */
        enum fy_node_style st = fy_node_get_style(n);
        if (st == FYNS_PLAIN) return scalar_dup(n);
    }
    char *s = fy_emit_node_to_string(n, FYECF_MODE_FLOW_ONELINE | FYECF_WIDTH_INF);
    if (!s) return NULL;
    size_t len = strlen(s);
    while (len && (s[len - 1] == '\n' || s[len - 1] == ' ')) s[--len] = 0;
    return s;
}

/* ---- parsing ------------------------------------------------------------------------------- */

/* What the scene's rules refuse, refused in a study file before anything reads it: an alias (a
 * scene takes no alias either: its value is not a number), and nesting deeper than a scene's
 * (libfyaml's emitter recurses). */
#define ST_MAX_DEPTH 16
static int check_nodes(ctx *c, struct fy_node *n, int depth)
{
    if (!n) return 0;
    if (fy_node_get_style(n) == FYNS_ALIAS) {
        size_t len = 0;
        const char *t = fy_node_get_scalar(n, &len);
        return fail_at(c, n, "an alias (*%.*s): a study file, as a scene file, takes none", (int)(len < 40 ? len : 40),
                       t ? t : "");
    }
    if (depth > ST_MAX_DEPTH) return fail_at(c, n, "nested more than %d levels deep", ST_MAX_DEPTH);
    void *it = NULL;
    if (fy_node_get_type(n) == FYNT_MAPPING) {
        struct fy_node_pair *p;
        while ((p = fy_node_mapping_iterate(n, &it)))
            if (check_nodes(c, fy_node_pair_key(p), depth + 1) || check_nodes(c, fy_node_pair_value(p), depth + 1))
                return -1;
    } else if (fy_node_get_type(n) == FYNT_SEQUENCE) {
        struct fy_node *v;
        while ((v = fy_node_sequence_iterate(n, &it)))
            if (check_nodes(c, v, depth + 1)) return -1;
    }
    return 0;
}

static const char *const OUTPUT_NAMES[] = {"summary", "traj", "events", "image", "coverage", "streaks", "truth", "overlay", "dataset", NULL};

static int check_keys(ctx *c, struct fy_node *map, const char *section, const char *const *allowed)
{
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(map, &it))) {
        struct fy_node *k = fy_node_pair_key(p);
        if (!is_scalar(k)) return fail_at(c, k, "%s: keys must be plain words", section);
        const char *ks = fy_node_get_scalar0(k);
        int ok = 0;
        for (int i = 0; allowed[i]; i++) ok |= ks && !strcmp(ks, allowed[i]);
        if (!ok) {
            char list[200] = "";
            for (int i = 0; allowed[i]; i++) {
                strncat(list, i ? ", " : "", sizeof list - strlen(list) - 1);
                strncat(list, allowed[i], sizeof list - strlen(list) - 1);
            }
            return fail_at(c, k, "unknown key '%.60s' in %s (known: %s)", ks ? ks : "", section, list);
        }
    }
    return 0;
}

static int param_key(ctx *c, struct fy_node *k, st_param *p, const char *section)
{
    if (!is_scalar(k)) return fail_at(c, k, "%s: a key must be a dotted scene key such as camera.shutter", section);
    p->key = scalar_dup(k);
    if (!p->key) return fail_at(c, k, "out of memory");
    pos_of(k, &p->line, &p->col);
    size_t n = strlen(p->key), parts = 1;
    for (const char *q = p->key; *q; q++) parts += *q == '.';
    if (n > ST_MAX_KEY_LEN)
        return fail_at(c, k, "%s: a key of %zu bytes; at most %d", section, n, ST_MAX_KEY_LEN);
    if (parts > ST_MAX_KEY_PARTS)
        return fail_at(c, k, "%s: '%.40s...' has %zu dotted parts; a scene key has at most %d", section, p->key, parts,
                       ST_MAX_KEY_PARTS);
    if (!n || p->key[0] == '.' || p->key[n - 1] == '.' || strstr(p->key, ".."))
        return fail_at(c, k, "%s: '%s' is not a dotted scene key such as camera.shutter", section, p->key);
    return 0;
}

static int param_values(ctx *c, struct fy_node *seq, st_param *p, const char *what, int min)
{
    if (!seq || fy_node_get_type(seq) != FYNT_SEQUENCE || fy_node_sequence_item_count(seq) < min)
        return fail_at(c, seq, "%s: expected a list of at least %d value%s", what, min, min > 1 ? "s" : "");
    int n = fy_node_sequence_item_count(seq);
    p->values = calloc((size_t)n, sizeof *p->values);
    p->vline = calloc((size_t)n, sizeof *p->vline);
    p->vcol = calloc((size_t)n, sizeof *p->vcol);
    if (!p->values || !p->vline || !p->vcol) return fail_at(c, seq, "out of memory");
    p->nvalues = n;
    for (int i = 0; i < n; i++) {
        struct fy_node *v = fy_node_sequence_get_by_index(seq, i);
        pos_of(v, &p->vline[i], &p->vcol[i]);
        if (is_scalar(v) && fy_node_is_null(v) && fy_node_get_style(v) == FYNS_PLAIN)
            return fail_at(c, v, "%s: an empty value", what);
        p->values[i] = flow_text(v);
        if (!p->values[i]) return fail_at(c, v, "out of memory");
    }
    return 0;
}

static int parse_vary(ctx *c, struct fy_node *map, st_study *s)
{
    if (fy_node_get_type(map) != FYNT_MAPPING)
        return fail_at(c, map, "vary: expected a mapping of scene keys to lists of values");
    int n = fy_node_mapping_item_count(map);
    s->vary = calloc((size_t)(n ? n : 1), sizeof *s->vary);
    if (!s->vary) return fail_at(c, map, "out of memory");
    void *it = NULL;
    struct fy_node_pair *pr;
    while ((pr = fy_node_mapping_iterate(map, &it))) {
        st_param *p = &s->vary[s->nvary++];
        if (param_key(c, fy_node_pair_key(pr), p, "vary")) return -1;
        char what[160];
        snprintf(what, sizeof what, "vary.%s", p->key);
        if (param_values(c, fy_node_pair_value(pr), p, what, 1)) return -1;
        if (s->ngrid > 100000000L / p->nvalues) return fail_at(c, fy_node_pair_key(pr), "vary: more than 10^8 grid points");
        s->ngrid *= p->nvalues;
    }
    return 0;
}

static int parse_dist(ctx *c, struct fy_node *spec, st_param *p)
{
    char what[160];
    if (!spec || fy_node_get_type(spec) != FYNT_MAPPING || fy_node_mapping_item_count(spec) != 1)
        return fail_at(c, spec, "random.set.%s: expected one of {uniform: [a, b]}, {normal: [mean, sd]}, {choice: [v, ...]}",
                       p->key);
    static const char *const kinds[] = {"uniform", "normal", "choice", NULL};
    snprintf(what, sizeof what, "random.set.%s", p->key);
    if (check_keys(c, spec, what, kinds)) return -1;
    void *it = NULL;
    struct fy_node_pair *pr = fy_node_mapping_iterate(spec, &it);
    const char *kind = fy_node_get_scalar0(fy_node_pair_key(pr));
    struct fy_node *v = fy_node_pair_value(pr);
    snprintf(what, sizeof what, "random.set.%s.%s", p->key, kind);
    if (!strcmp(kind, "choice")) {
        p->dist = ST_DIST_CHOICE;
        return param_values(c, v, p, what, 1);
    }
    p->dist = !strcmp(kind, "uniform") ? ST_DIST_UNIFORM : ST_DIST_NORMAL;
    if (!v || fy_node_get_type(v) != FYNT_SEQUENCE || fy_node_sequence_item_count(v) != 2)
        return fail_at(c, v, "%s: expected [%s]", what, p->dist == ST_DIST_UNIFORM ? "a, b" : "mean, sd");
    if (get_double(c, fy_node_sequence_get_by_index(v, 0), what, &p->a) ||
        get_double(c, fy_node_sequence_get_by_index(v, 1), what, &p->b))
        return -1;
    if (p->dist == ST_DIST_UNIFORM && !(p->a <= p->b))
        return fail_at(c, v, "%s: needs a <= b, got [%g, %g]", what, p->a, p->b);
    if (p->dist == ST_DIST_UNIFORM && !isfinite(p->b - p->a)) /* a + (b - a) u must be a number */
        return fail_at(c, v, "%s: b - a must be a finite number, got [%g, %g]", what, p->a, p->b);
    if (p->dist == ST_DIST_NORMAL && !(p->b >= 0))
        return fail_at(c, v, "%s: the standard deviation must not be negative, got %g", what, p->b);
    return 0;
}

static int parse_random(ctx *c, struct fy_node *map, st_study *s)
{
    static const char *const keys[] = {"count", "seed", "set", NULL};
    if (fy_node_get_type(map) != FYNT_MAPPING) return fail_at(c, map, "random: expected a mapping with count, seed, set");
    if (check_keys(c, map, "random", keys)) return -1;
    struct fy_node *cn = fy_node_mapping_lookup_by_string(map, "count", FY_NT);
    struct fy_node *sn = fy_node_mapping_lookup_by_string(map, "seed", FY_NT);
    struct fy_node *set = fy_node_mapping_lookup_by_string(map, "set", FY_NT);
    if (!cn) return fail_at(c, map, "random: missing 'count'");
    if (get_long(c, cn, "random.count", 1, 1000000000L, &s->count)) return -1;
    long seed = 1;
    if (sn && get_long(c, sn, "random.seed", 0, 9007199254740992L, &seed)) return -1;
    s->seed = (uint64_t)seed;
    s->has_random = 1;
    if (!set) return 0; /* repeats of the same job: a check of determinism */
    if (fy_node_get_type(set) != FYNT_MAPPING) return fail_at(c, set, "random.set: expected a mapping of scene keys");
    int n = fy_node_mapping_item_count(set);
    s->rand = calloc((size_t)(n ? n : 1), sizeof *s->rand);
    if (!s->rand) return fail_at(c, set, "out of memory");
    void *it = NULL;
    struct fy_node_pair *pr;
    while ((pr = fy_node_mapping_iterate(set, &it))) {
        st_param *p = &s->rand[s->nrand++];
        if (param_key(c, fy_node_pair_key(pr), p, "random.set")) return -1;
        if (parse_dist(c, fy_node_pair_value(pr), p)) return -1;
    }
    return 0;
}

/* The fixed room of a job's values (ST_MAX_PARAMS keys, ST_VALUES_MAX bytes of text): refused
 * here, before any work, rather than cut short in a job. */
static int check_limits(ctx *c, const st_study *s, struct fy_node *vary, struct fy_node *rnd)
{
    int np = s->nvary + s->nrand;
    if (np > ST_MAX_PARAMS)
        return fail_at(c, s->nvary > ST_MAX_PARAMS ? vary : rnd, "%d varied keys (vary and random.set); at most %d", np,
                       ST_MAX_PARAMS);
    size_t total = 0;
    for (int i = 0; i < np; i++) {
        const st_param *p = i < s->nvary ? &s->vary[i] : &s->rand[i - s->nvary];
        size_t longest = 32; /* a drawn number's text is shorter */
        for (int v = 0; v < p->nvalues; v++) {
            size_t l = strlen(p->values[v]);
            if (l > ST_MAX_VALUE_LEN)
                return fail_msg(c, "%s:%d:%d: a value of %zu bytes as text; at most %d", c->path, p->vline[v], p->vcol[v], l,
                                ST_MAX_VALUE_LEN);
            if (l > longest) longest = l;
        }
        total += longest + 1;
        if (total > ST_VALUES_MAX)
            return fail_msg(c, "%s:%d:%d: the values of one job would take more than %d bytes as text", c->path, p->line,
                            p->col, ST_VALUES_MAX);
    }
    return 0;
}

static int parse_outputs(ctx *c, struct fy_node *seq, st_study *s)
{
    if (fy_node_get_type(seq) != FYNT_SEQUENCE)
        return fail_at(c, seq, "outputs: expected a list of: summary, traj, events, image, coverage, streaks, truth, overlay, dataset");
    void *it = NULL;
    struct fy_node *v;
    while ((v = fy_node_sequence_iterate(seq, &it))) {
        const char *t = is_scalar(v) ? fy_node_get_scalar0(v) : NULL;
        int k = -1;
        for (int i = 0; t && OUTPUT_NAMES[i]; i++)
            if (!strcmp(t, OUTPUT_NAMES[i])) k = i;
        if (k < 0)
            return fail_at(c, v, "outputs: unknown output '%.40s' (known: summary, traj, events, image, coverage, streaks, truth, overlay, dataset)",
                           t ? t : "");
        if (s->outputs & (1u << k)) return fail_at(c, v, "outputs: '%s' given twice", t);
        s->outputs |= 1u << k;
    }
    return 0;
}

/* ---- the template -------------------------------------------------------------------------- */

#define SLOT_FMT "__bs_study_slot_%d__"

/* Put a placeholder for parameter `slot` at the dotted path `key` of doc. */
static int place(ctx *c, struct fy_document *doc, const st_param *p, int slot, const char *text)
{
    char mark[48];
    snprintf(mark, sizeof mark, SLOT_FMT, slot);
    if (!text) text = mark;
    struct fy_node *node = fy_document_root(doc);
    if (!node || (is_scalar(node) && fy_node_is_null(node))) {
        node = fy_node_create_mapping(doc);
        if (!node || fy_document_set_root(doc, node)) goto nomem;
    }
    /* a scene key is words of letters, digits and '_' joined by dots (and libfyaml's lookups
     * parse the word as YAML: an indicator such as '`' must not reach them) */
    for (const char *k = p->key;; k++) {
        const bool word = (*k >= 'a' && *k <= 'z') || (*k >= 'A' && *k <= 'Z') || (*k >= '0' && *k <= '9') || *k == '_';
        const bool dot_ok = *k == '.' && k != p->key && k[-1] != '.' && k[1] && k[1] != '.';
        if (!*k) break;
        if (!word && !dot_ok)
            return fail_msg(c, "%s:%d:%d: '%s' is not a scene key: expected words of letters, digits and '_' joined by dots",
                            c->path, p->line, p->col, p->key);
    }
    char *path = strdup(p->key);
    if (!path) goto nomem;
    char *save = NULL, *comp = strtok_r(path, ".", &save);
    char done[256] = "";
    int rc = -1;
    while (comp) {
        char *next = strtok_r(NULL, ".", &save);
        struct fy_node *val = NULL;
        if (fy_node_get_type(node) == FYNT_MAPPING) {
            struct fy_node_pair *pr = fy_node_mapping_lookup_pair_by_string(node, comp, FY_NT);
            if (!next) {
                struct fy_node *nv = fy_node_create_scalar_copy(doc, text, FY_NT);
                if (!nv) goto nomem_path;
                if (pr) {
                    if (fy_node_pair_set_value(pr, nv)) goto nomem_path;
                } else {
                    struct fy_node *nk = fy_node_create_scalar_copy(doc, comp, FY_NT);
                    if (!nk || fy_node_mapping_append(node, nk, nv)) {
                        fy_node_free(nk);
                        fy_node_free(nv);
                        goto nomem_path;
                    }
                }
                rc = 0;
                break;
            }
            if (pr) {
                val = fy_node_pair_value(pr);
                if (!val || fy_node_get_type(val) == FYNT_SCALAR) {
                    fail_msg(c, "%s:%d:%d: '%s': %s%s%s in the base scene is a value, not a section", c->path,
                             p->line, p->col, p->key, done, *done ? "." : "", comp);
                    goto out;
                }
            } else {
                val = fy_node_create_mapping(doc);
                struct fy_node *nk = fy_node_create_scalar_copy(doc, comp, FY_NT);
                if (!val || !nk || fy_node_mapping_append(node, nk, val)) {
                    fy_node_free(nk);
                    fy_node_free(val);
                    goto nomem_path;
                }
            }
        } else if (fy_node_get_type(node) == FYNT_SEQUENCE) {
            char *end = NULL;
            long idx = strtol(comp, &end, 10);
            int count = fy_node_sequence_item_count(node);
            if (end == comp || *end || idx < 0 || idx >= count) {
                fail_msg(c, "%s:%d:%d: '%s': %s is a list of %d in the base scene; '%s' is not an index 0..%d",
                         c->path, p->line, p->col, p->key, *done ? done : "the scene", count, comp, count - 1);
                goto out;
            }
            struct fy_node *item = fy_node_sequence_get_by_index(node, (int)idx);
            if (!next) {
                struct fy_node *nv = fy_node_create_scalar_copy(doc, text, FY_NT);
                if (!nv || fy_node_sequence_insert_after(node, item, nv)) {
                    fy_node_free(nv);
                    goto nomem_path;
                }
                fy_node_sequence_remove(node, item);
                fy_node_free(item);
                rc = 0;
                break;
            }
            val = item;
            if (fy_node_get_type(val) == FYNT_SCALAR) {
                fail_msg(c, "%s:%d:%d: '%s': %s.%s in the base scene is a value, not a section", c->path,
                         p->line, p->col, p->key, done, comp);
                goto out;
            }
        }
        strncat(done, *done ? "." : "", sizeof done - strlen(done) - 1);
        strncat(done, comp, sizeof done - strlen(done) - 1);
        node = val;
        comp = next;
    }
out:
    free(path);
    return rc;
nomem_path:
    free(path);
nomem:
    return fail_at(c, NULL, "out of memory");
}

static struct fy_document *load_base(ctx *c, const char *base, const char *text, size_t len)
{
    struct fy_parse_cfg cfg = {.search_path = "", .flags = FYPCF_QUIET};
    struct fy_document *doc = fy_document_build_from_string(&cfg, text, len);
    if (!doc) {
        fail_msg(c, "%s: not a valid YAML file", base);
    }
    return doc;
}

static char *emit(struct fy_document *doc)
{
    return fy_emit_document_to_string(doc, FYECF_MODE_ORIGINAL | FYECF_WIDTH_INF | FYECF_INDENT_2);
}

static int build_template(ctx *c, st_study *s, const char *text, size_t len)
{
    struct fy_document *doc = load_base(c, s->base_path, text, len);
    if (!doc) return -1;
    int np = s->nvary + s->nrand;
    for (int i = 0; i < np; i++) {
        const st_param *p = i < s->nvary ? &s->vary[i] : &s->rand[i - s->nvary];
        for (int k = 0; k < i; k++) {
            const st_param *q = k < s->nvary ? &s->vary[k] : &s->rand[k - s->nvary];
            size_t lq = strlen(q->key), lp = strlen(p->key);
            size_t m = lq < lp ? lq : lp;
            if (!strncmp(q->key, p->key, m) && (lq == lp || (lq < lp ? p->key[m] : q->key[m]) == '.')) {
                fail_msg(c, "%s:%d:%d: '%s' overlaps '%s' (line %d): a scene key is set once", c->path,
                         p->line, p->col, p->key, q->key, q->line);
                fy_document_destroy(doc);
                return -1;
            }
        }
        if (place(c, doc, p, i, NULL)) {
            fy_document_destroy(doc);
            return -1;
        }
    }
    char *out = emit(doc);
    fy_document_destroy(doc);
    if (!out) return fail_at(c, NULL, "out of memory");
    /* split at the placeholders, in text order */
    st_template *t = &s->tmpl;
    t->seg = calloc((size_t)np + 1, sizeof *t->seg);
    t->slot = calloc((size_t)np + 1, sizeof *t->slot);
    if (!t->seg || !t->slot) {
        free(out);
        return fail_at(c, NULL, "out of memory");
    }
    char *cur = out;
    for (;;) {
        char *hit = strstr(cur, "__bs_study_slot_");
        if (!hit) break;
        int slot = -1, used = 0;
        if (sscanf(hit, "__bs_study_slot_%d__%n", &slot, &used) != 1 || slot < 0 || slot >= np || t->nseg >= np) {
            free(out);
            return fail_at(c, NULL, "the base scene holds the text __bs_study_slot_, which the study reserves");
        }
        t->seg[t->nseg] = strndup(cur, (size_t)(hit - cur));
        t->slot[t->nseg++] = slot;
        cur = hit + used;
    }
    t->seg[t->nseg] = strdup(cur);
    free(out);
    if (t->nseg != np) return fail_at(c, NULL, "the base scene could not take every varied key");
    for (int i = 0; i <= t->nseg; i++) {
        if (!t->seg[i]) return fail_at(c, NULL, "out of memory");
        t->textlen += strlen(t->seg[i]);
    }
    return 0;
}

/* The value a key is checked with before any work: its first grid value or choice, or the
 * distribution's lower bound or mean. */
static void probe_value(const st_param *p, int is_vary, char *buf, size_t cap)
{
    if (is_vary || p->dist == ST_DIST_CHOICE) snprintf(buf, cap, "%s", p->values[0]);
    else st_format_double(p->a, buf, cap);
}

/* Does each key name a scene key? The base with that key alone set to its probe value is loaded;
 * the scene parser's "unknown key" makes it a bad study file. Other messages (a value out of
 * range) are the jobs' to report. */
static int check_scene_keys(ctx *c, st_study *s, const char *text, size_t len)
{
    int np = s->nvary + s->nrand;
    for (int i = 0; i < np; i++) {
        const st_param *p = i < s->nvary ? &s->vary[i] : &s->rand[i - s->nvary];
        char val[4096];
        probe_value(p, i < s->nvary, val, sizeof val);
        struct fy_document *doc = load_base(c, s->base_path, text, len);
        if (!doc) return -1;
        if (place(c, doc, p, i, val)) {
            fy_document_destroy(doc);
            return -1;
        }
        char *y = emit(doc);
        fy_document_destroy(doc);
        if (!y) return fail_at(c, NULL, "out of memory");
        bs_scene *sc = NULL;
        bs_error e;
        bs_status st = bs_scene_from_yaml(y, (size_t)-1, "scene", &sc, &e);
        free(y);
        bs_scene_free(sc);
        if (st != BS_OK && strstr(e.message, "not both")) { /* a key that conflicts with the base, whatever its value */
            const char *m = e.message;
            const char *colon = strstr(m, ": ");
            if (!strncmp(m, "scene:", 6) && colon) m = colon + 2;
            fail_msg(c, "%s:%d:%d: '%s' cannot be set on this base: %s", c->path, p->line, p->col, p->key, m);
            return -1;
        }
        if (st != BS_OK && strstr(e.message, "unknown key")) {
            const char *m = e.message;
            /* drop the position in the generated text: the key's place in the study is the one */
            const char *colon = strstr(m, ": ");
            if (!strncmp(m, "scene:", 6) && colon) m = colon + 2;
            fail_msg(c, "%s:%d:%d: '%s' is not a scene key: %s", c->path, p->line, p->col, p->key, m);
            return -1;
        }
    }
    return 0;
}

int st_study_load(const char *path, st_study *s, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    char *text = NULL;
    size_t len = 0;
    /* opened without blocking (a FIFO is refused), at most a scene's size */
    int frc = fileio_read_input(path, "study", SCENE_MAX_BYTES, &text, &len, err, errlen);
    if (frc != 0) return frc == ST_NOMEM ? -2 : -1; /* a missing file is bad usage (2) */
    int rc = st_study_load_string(text, len, path, s, err, errlen);
    free(text);
    return rc;
}

/* `render:` — breakshot-render's settings by the library's names (bs_settings_set: the same
 * names, ranges and messages as the program's flags and Python's keywords). A job renders one
 * image, so frames is refused. */
static int parse_render(ctx *c, struct fy_node *n, st_study *s)
{
    if (fy_node_get_type(n) != FYNT_MAPPING)
        return fail_at(c, n, "render: expected a mapping of render settings (shutter: 0.01, seed: 3, ...)");
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(n, &it))) {
        struct fy_node *k = fy_node_pair_key(p), *v = fy_node_pair_value(p);
        const char *key = k && is_scalar(k) ? fy_node_get_scalar0(k) : NULL;
        if (!key) return fail_at(c, k ? k : n, "render: keys must be plain words");
        const char *val = v && is_scalar(v) && !fy_node_is_null(v) ? fy_node_get_scalar0(v) : NULL;
        bs_error e;
        if (bs_settings_set(&s->render, key, val ? val : "", &e) != BS_OK) {
            if (!strncmp(e.message, "unknown setting", 15)) return fail_at(c, k, "render: %s", e.message);
            return fail_at(c, v ? v : k, "render.%s: %s", key, e.message);
        }
        if (!strcmp(key, "frames") && s->render.frames != 1)
            return fail_at(c, v, "render.frames: a study's job renders one image; vary camera.shutter_open for more");
        if ((s->render.given & BS_SET_SHUTTER) && (s->render.given & BS_SET_SHUTTER_ANGLE))
            return fail_at(c, k, "render: give either shutter or shutter_angle, not both");
    }
    return 0;
}

int st_study_load_string(const char *text, size_t len, const char *path, st_study *s, char *err, size_t errlen)
{
    static const char *const top[] = {"base", "vary", "random", "outputs", "format", "max_events", "render", NULL};
    static atomic_ulong loads;
    memset(s, 0, sizeof *s);
    s->uid = atomic_fetch_add(&loads, 1) + 1;
    /* the bytes are checked before libfyaml sees them (its scanner can hang on bad UTF-8) */
    if (scene_check_bytes(path, text, len, err, errlen) != 0) return -1;
    s->ngrid = 1;
    s->count = 1;
    snprintf(s->format, sizeof s->format, "exr");
    s->path = strdup(path);
    ctx c = {path, err, errlen, 0};
    size_t blen = 0;
    char *btext = NULL;
    /* read as a scene file is (common/scene.c): one document, libfyaml's errors with their place */
    scene_yaml_doc *ydoc = NULL;
    struct fy_document *doc = NULL;
    int rc = -1;
    if (scene_yaml_document(text, len, path, &ydoc, &doc, err, errlen) != 0) {
        char *sc = strstr(err, "a scene file holds one YAML document");
        if (sc) memcpy(sc, "a study", 7); /* "a study file holds one ..." */
        goto done;
    }
    struct fy_node *root = doc ? fy_document_root(doc) : NULL;
    if (!root || fy_node_get_type(root) != FYNT_MAPPING) {
        fail_at(&c, root, "a study file is a mapping with base, vary, random, outputs, format, max_events, render");
        goto done;
    }
    if (check_nodes(&c, root, 0)) goto done;
    if (check_keys(&c, root, "the study", top)) goto done;
    struct fy_node *base = fy_node_mapping_lookup_by_string(root, "base", FY_NT);
    struct fy_node *vary = fy_node_mapping_lookup_by_string(root, "vary", FY_NT);
    struct fy_node *rnd = fy_node_mapping_lookup_by_string(root, "random", FY_NT);
    struct fy_node *outs = fy_node_mapping_lookup_by_string(root, "outputs", FY_NT);
    struct fy_node *fmt = fy_node_mapping_lookup_by_string(root, "format", FY_NT);
    struct fy_node *cap = fy_node_mapping_lookup_by_string(root, "max_events", FY_NT);
    if (cap && get_long(&c, cap, "max_events", 1, 1000000000L, &s->max_events)) goto done;
    s->render = bs_settings_none();
    struct fy_node *rset = fy_node_mapping_lookup_by_string(root, "render", FY_NT);
    if (rset && parse_render(&c, rset, s)) goto done;
    if (!base || !is_scalar(base) || fy_node_is_null(base)) {
        fail_at(&c, base ? base : root, "base: expected the path of a scene file");
        goto done;
    }
    if (vary && parse_vary(&c, vary, s)) goto done;
    if (rnd && parse_random(&c, rnd, s)) goto done;
    if (check_limits(&c, s, vary, rnd)) goto done;
    if (!outs) {
        s->outputs = ST_OUT_SUMMARY;
    } else if (parse_outputs(&c, outs, s)) {
        goto done;
    }
    if (fmt) {
        const char *f = is_scalar(fmt) ? fy_node_get_scalar0(fmt) : NULL;
        if (!f || (strcmp(f, "exr") && strcmp(f, "png") && strcmp(f, "jpg"))) {
            fail_at(&c, fmt, "format: expected exr, png or jpg");
            goto done;
        }
        snprintf(s->format, sizeof s->format, "%s", f);
    }
    if ((double)s->ngrid * (double)s->count > 2e9) {
        fail_at(&c, rnd ? rnd : root, "the study has more than 2e9 jobs");
        goto done;
    }
    s->njobs = s->ngrid * s->count;
    /* the base scene, relative to the study file's folder */
    const char *b = fy_node_get_scalar0(base);
    const char *slash = strrchr(path, '/');
    if (b[0] == '/' || !slash) {
        s->base_path = strdup(b);
    } else {
        size_t dl = (size_t)(slash - path) + 1;
        s->base_path = malloc(dl + strlen(b) + 1);
        if (s->base_path) {
            memcpy(s->base_path, path, dl);
            strcpy(s->base_path + dl, b);
        }
    }
    if (!s->base_path) {
        fail_at(&c, base, "out of memory");
        goto done;
    }
    char berr[1024];
    if (fileio_read_input(s->base_path, "scene", SCENE_MAX_BYTES, &btext, &blen, berr, sizeof berr) != 0) {
        fail_at(&c, base, "base: %s", berr);
        goto done;
    }
    bs_scene *sc = NULL;
    bs_error e;
    if (bs_scene_load(s->base_path, &sc, &e) != BS_OK) {
        fail_at(&c, base, "base: %s", e.message);
        goto done;
    }
    bs_scene_free(sc);
    if (build_template(&c, s, btext, blen)) goto done;
    if (check_scene_keys(&c, s, btext, blen)) goto done;
    st_fast_init(s, btext, blen);
    /* the study's identity: its file and its base scene */
    st_sha256 h;
    uint8_t d[32];
    st_sha256_init(&h);
    st_sha256_update(&h, text, len);
    st_sha256_update(&h, "", 1);
    st_sha256_update(&h, btext, blen);
    st_sha256_final(&h, d);
    st_sha256_hex(d, s->hash);
    rc = 0;
done:
    if (rc && is_nomem(err)) rc = -2;
    scene_yaml_document_free(ydoc);
    free(btext);
    if (rc) st_study_free(s);
    return rc;
}

static void free_params(st_param *p, int n)
{
    for (int i = 0; i < n; i++) {
        free(p[i].key);
        for (int k = 0; k < p[i].nvalues; k++) free(p[i].values[k]);
        free(p[i].values);
        free(p[i].vline);
        free(p[i].vcol);
    }
    free(p);
}

void st_study_free(st_study *s)
{
    free(s->path);
    free(s->base_path);
    free_params(s->vary, s->nvary);
    free_params(s->rand, s->nrand);
    if (s->tmpl.seg)
        for (int i = 0; i <= s->tmpl.nseg; i++) free(s->tmpl.seg[i]);
    free(s->tmpl.seg);
    free(s->tmpl.slot);
    st_fast_free(s);
    memset(s, 0, sizeof *s);
}

/* ---- jobs ---------------------------------------------------------------------------------- */

static void job_values(const st_study *s, long j, char **vals, char *buf, size_t cap)
{
    long g = j / s->count;
    size_t used = 0;
    /* grid point g: mixed radix, the last key fastest */
    long rest = g;
    int n = s->nvary;
    long idx[ST_MAX_PARAMS];
    for (int i = n - 1; i >= 0; i--) {
        idx[i] = rest % s->vary[i].nvalues;
        rest /= s->vary[i].nvalues;
    }
    for (int i = 0; i < n + s->nrand; i++) {
        char *out = buf + used;
        size_t room = cap - used;
        if (i < n) {
            snprintf(out, room, "%s", s->vary[i].values[idx[i]]);
        } else {
            const st_param *p = &s->rand[i - n];
            /* key k of the random set uses draws 2k and 2k + 1 of the job */
            uint64_t k = 2 * (uint64_t)(i - n);
            double u = st_uniform01(s->seed, (uint64_t)j, k);
            if (p->dist == ST_DIST_UNIFORM) {
                double v = p->a + (p->b - p->a) * u;
                st_format_double(v < p->b || p->a == p->b ? v : p->a, out, room);
            } else if (p->dist == ST_DIST_NORMAL) {
                /* Box–Muller (Box and Muller 1958): 1 - u is in (0, 1], so the log is finite */
                double u2 = st_uniform01(s->seed, (uint64_t)j, k + 1);
                double z = sqrt(-2.0 * log(1.0 - u)) * cos(2.0 * PI * u2);
                st_format_double(p->a + p->b * z, out, room);
            } else {
                int c = (int)(u * p->nvalues);
                snprintf(out, room, "%s", p->values[c < p->nvalues ? c : p->nvalues - 1]);
            }
        }
        vals[i] = out;
        used += strlen(out) + 1;
        if (used >= cap) used = cap - 1;
    }
}

/* A job's values are asked for twice (its scene, its manifest row): the last job's are kept per
 * thread, keyed by the study's load number (not its address: a study loaded where another was
 * freed would get the other's values; the study fuzzer found it) and the job. */
void st_job_values(const st_study *s, long j, char **vals, char *buf, size_t cap)
{
    static _Thread_local unsigned long last_uid;
    static _Thread_local long last_j = -1;
    static _Thread_local size_t last_len;
    static _Thread_local char last[ST_VALUES_MAX];
    int n = s->nvary + s->nrand;
    if (s->uid == 0 || last_uid != s->uid || last_j != j || cap < last_len) {
        job_values(s, j, vals, buf, cap);
        size_t used = n ? (size_t)(vals[n - 1] - buf) + strlen(vals[n - 1]) + 1 : 0;
        last_uid = 0;
        if (used <= sizeof last && s->uid != 0) {
            memcpy(last, buf, used);
            last_len = used, last_uid = s->uid, last_j = j;
        }
        return;
    }
    memcpy(buf, last, last_len);
    for (int i = 0, off = 0; i < n; i++) {
        vals[i] = buf + off;
        off += (int)strlen(vals[i]) + 1;
    }
}

char *st_job_yaml(const st_study *s, long j, size_t *len)
{
    int np = s->nvary + s->nrand;
    char buf[ST_VALUES_MAX];
    char *vals[ST_MAX_PARAMS];
    if (np > ST_MAX_PARAMS) return NULL;
    st_job_values(s, j, vals, buf, sizeof buf);
    size_t total = s->tmpl.textlen;
    for (int i = 0; i < np; i++) total += strlen(vals[i]);
    char *out = malloc(total + 1), *w = out;
    if (!out) return NULL;
    for (int i = 0; i <= s->tmpl.nseg; i++) {
        size_t l = strlen(s->tmpl.seg[i]);
        memcpy(w, s->tmpl.seg[i], l);
        w += l;
        if (i < s->tmpl.nseg) {
            const char *v = vals[s->tmpl.slot[i]];
            l = strlen(v);
            memcpy(w, v, l);
            w += l;
        }
    }
    *w = 0;
    if (len) *len = (size_t)(w - out);
    return out;
}
