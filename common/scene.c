/* scene.c — scene file parser and checker (libfyaml document API).
 *
 * The YAML document is read whole with libfyaml, then walked section by section. Every mapping
 * is checked against the keys its section allows, so a typo is an error and never silently does
 * nothing. Every value is checked for type, finiteness and range where it is read, and the first
 * problem aborts the load with "FILE:LINE:COL: message". Checks that need the whole scene
 * (overlapping balls, unique numbers) run after the walk and point at the ball they concern.
 *
 * libfyaml 0.7 gives positions for scalar tokens only; a mapping or sequence is located by its
 * first scalar, and an empty one by the key that introduced it.
 */
#include "scene.h"

#include <errno.h>
#include <float.h>
#include <libfyaml.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "fileio.h"
#include "number.h"
#include "table.h"

typedef struct {
    const char *path;
    char *err;
    size_t errlen;
    bool failed;
    bool nomem; /* an allocation failed (reported as ST_NOMEM, not as bad input) */
} parse_ctx;

/* ---- positions and messages ---------------------------------------------------------------- */

static scene_pos node_pos(struct fy_node *n, scene_pos fallback)
{
    if (!n) return fallback;
    switch (fy_node_get_type(n)) {
    case FYNT_SCALAR: {
        struct fy_token *t = fy_node_get_scalar_token(n);
        const struct fy_mark *m = t ? fy_token_start_mark(t) : NULL;
        if (m) return (scene_pos){m->line + 1, m->column + 1};
        return fallback;
    }
    case FYNT_MAPPING: {
        void *it = NULL;
        struct fy_node_pair *p = fy_node_mapping_iterate(n, &it);
        return p ? node_pos(fy_node_pair_key(p), fallback) : fallback;
    }
    case FYNT_SEQUENCE: {
        void *it = NULL;
        struct fy_node *c = fy_node_sequence_iterate(n, &it);
        return c ? node_pos(c, fallback) : fallback;
    }
    }
    return fallback;
}

static void fail_at(parse_ctx *c, scene_pos p, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void fail_at(parse_ctx *c, scene_pos p, const char *fmt, ...)
{
    if (c->failed) return;
    c->failed = true;
    int n = snprintf(c->err, c->errlen, "%s:%d:%d: ", c->path, p.line, p.col);
    if (n < 0 || (size_t)n >= c->errlen) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->err + n, c->errlen - (size_t)n, fmt, ap);
    va_end(ap);
}

/* ---- typed values --------------------------------------------------------------------------- */

/* A value node together with the key that introduced it (for positions and messages). A base
 * scene's value that is a plain word or number comes as its text alone (node NULL, text set):
 * making a libfyaml node for it cost more than the rest of setting it. */
typedef struct {
    struct fy_node *node;
    const char *name; /* "camera.fov" */
    scene_pos pos;    /* of the value, or of the key when the value has none */
    const char *text; /* with node NULL: a plain scalar's text, of textlen bytes */
    size_t textlen;
} field;

static const char *scalar_text(struct fy_node *n, size_t *len)
{
    if (!n || fy_node_get_type(n) != FYNT_SCALAR) return NULL;
    return fy_node_get_scalar(n, len);
}

/* The scalar a field holds, as a node or as text; NULL for none or a list or mapping. */
static const char *field_text(field f, size_t *len)
{
    if (f.node || !f.text) return scalar_text(f.node, len);
    *len = f.textlen;
    return f.text;
}

static bool parse_text(parse_ctx *c, const char *s, size_t len, const char *name, scene_pos pos, double *out)
{
    if (!s) {
        fail_at(c, pos, "%s: expected a number", name);
        return false;
    }
    num_status st = num_parse(s, len, out);
    if (st == NUM_OK) return true;
    /* the text in the message: whole up to 60 characters, else its start */
    int shown = (int)(len < 60 ? len : 48);
    const char *more = len < 60 ? "" : "...";
    if (st == NUM_SYNTAX || st == NUM_EMPTY)
        fail_at(c, pos, "%s: expected a number, got '%.*s%s'", name, shown, s, more);
    else if (st == NUM_TOO_LONG)
        fail_at(c, pos, "%s: the number '%.*s%s' %s", name, shown, s, more, num_reason(st));
    else
        fail_at(c, pos, "%s: '%.*s%s' %s", name, shown, s, more, num_reason(st));
    return false;
}

static bool parse_number(parse_ctx *c, struct fy_node *n, const char *name, scene_pos pos, double *out)
{
    size_t len = 0;
    const char *s = scalar_text(n, &len);
    return parse_text(c, s, len, name, pos, out);
}

static bool parse_field(parse_ctx *c, field f, double *out)
{
    size_t len = 0;
    const char *s = field_text(f, &len);
    return parse_text(c, s, len, f.name, f.pos, out);
}

/* A number in [lo, hi] (unit for the message: "m", "s", ""). Below lo the message keeps the
 * words of get_num's checks ("greater than 0" for a positive quantity, "not negative" for lo = 0). */
static bool get_range(parse_ctx *c, field f, double *out, double lo, double hi, const char *unit)
{
    double v;
    if (!parse_field(c, f, &v)) return false;
    const char *sp = unit[0] ? " " : "";
    if (lo > 0.0 && !(v > 0.0)) {
        fail_at(c, f.pos, "%s: must be greater than 0, got %g", f.name, v);
        return false;
    }
    if (lo == 0.0 && v < 0.0) {
        fail_at(c, f.pos, "%s: must not be negative, got %g", f.name, v);
        return false;
    }
    if (v < lo) {
        fail_at(c, f.pos, "%s: must be at least %g%s%s, got %.9g", f.name, lo, sp, unit, v);
        return false;
    }
    if (v > hi) {
        fail_at(c, f.pos, "%s: must be at most %g%s%s, got %.9g", f.name, hi, sp, unit, v);
        return false;
    }
    *out = v;
    return true;
}

/* A number with |v| <= max. */
static bool get_abs(parse_ctx *c, field f, double *out, double max, const char *unit)
{
    double v;
    if (!parse_field(c, f, &v)) return false;
    if (fabs(v) > max) {
        fail_at(c, f.pos, "%s: must lie within -%g..%g%s%s, got %.9g", f.name, max, max, unit[0] ? " " : "", unit, v);
        return false;
    }
    *out = v;
    return true;
}

static bool get_num_in(parse_ctx *c, field f, double *out, double lo, double hi, bool lo_open, bool hi_open)
{
    double v;
    if (!parse_field(c, f, &v)) return false;
    if (v < lo || v > hi || (lo_open && v == lo) || (hi_open && v == hi)) {
        fail_at(c, f.pos, "%s: must be in %c%g, %g%c, got %g", f.name, lo_open ? '(' : '[', lo, hi,
                hi_open ? ')' : ']', v);
        return false;
    }
    *out = v;
    return true;
}

static bool get_int(parse_ctx *c, field f, int *out, long lo, long hi)
{
    double v;
    if (!parse_field(c, f, &v)) return false;
    if (v != floor(v)) {
        fail_at(c, f.pos, "%s: expected a whole number, got %g", f.name, v);
        return false;
    }
    if (v < (double)lo || v > (double)hi) {
        fail_at(c, f.pos, "%s: must be in [%ld, %ld], got %g", f.name, lo, hi, v);
        return false;
    }
    *out = (int)v;
    return true;
}

/* A sequence of n numbers (n2 accepted as an alternative length, 0 for none). Returns count. */
static int get_vec(parse_ctx *c, field f, double *out, int n, int n2)
{
    if (!f.node || fy_node_get_type(f.node) != FYNT_SEQUENCE) {
        fail_at(c, f.pos, "%s: expected a list of %d numbers", f.name, n);
        return 0;
    }
    int count = fy_node_sequence_item_count(f.node);
    if (count != n && (n2 == 0 || count != n2)) {
        if (n2)
            fail_at(c, f.pos, "%s: expected %d or %d numbers, got %d", f.name, n2, n, count);
        else
            fail_at(c, f.pos, "%s: expected %d numbers, got %d", f.name, n, count);
        return 0;
    }
    void *it = NULL;
    struct fy_node *item;
    int i = 0;
    while ((item = fy_node_sequence_iterate(f.node, &it)) != NULL) {
        if (!parse_number(c, item, f.name, node_pos(item, f.pos), &out[i])) return 0;
        i++;
    }
    return count;
}

static bool get_vec3(parse_ctx *c, field f, vec3 *out)
{
    double v[3];
    if (get_vec(c, f, v, 3, 0) != 3) return false;
    *out = v3(v[0], v[1], v[2]);
    return true;
}

/* Every component of v[0..n) within -max..max; the message names the component (1-based). */
static bool check_coords(parse_ctx *c, field f, const double *v, int n, double max, const char *unit)
{
    for (int i = 0; i < n; i++)
        if (fabs(v[i]) > max) {
            fail_at(c, f.pos, "%s: component %d must lie within -%g..%g %s, got %.9g", f.name, i + 1, max, max,
                    unit, v[i]);
            return false;
        }
    return true;
}

/* A point or direction [x, y, z] with every coordinate within SCENE_MAX_COORD m. */
static bool get_point(parse_ctx *c, field f, vec3 *out)
{
    if (!get_vec3(c, f, out)) return false;
    double v[3] = {out->x, out->y, out->z};
    return check_coords(c, f, v, 3, SCENE_MAX_COORD, "m");
}

static bool get_color(parse_ctx *c, field f, vec3 *out)
{
    if (!get_vec3(c, f, out)) return false;
    if (out->x < 0 || out->y < 0 || out->z < 0) {
        fail_at(c, f.pos, "%s: colour components must not be negative", f.name);
        return false;
    }
    if (out->x > SCENE_MAX_RADIANCE || out->y > SCENE_MAX_RADIANCE || out->z > SCENE_MAX_RADIANCE) {
        fail_at(c, f.pos, "%s: colour components must be at most %g", f.name, SCENE_MAX_RADIANCE);
        return false;
    }
    return true;
}

static bool get_albedo(parse_ctx *c, field f, vec3 *out)
{
    if (!get_color(c, f, out)) return false;
    if (out->x > 1 || out->y > 1 || out->z > 1) {
        fail_at(c, f.pos, "%s: albedo components must be in [0, 1]", f.name);
        return false;
    }
    return true;
}

static bool get_word(parse_ctx *c, field f, const char *const *words, int *out)
{
    size_t len = 0;
    const char *s = field_text(f, &len);
    if (s) {
        for (int i = 0; words[i]; i++)
            if (strlen(words[i]) == len && memcmp(words[i], s, len) == 0) {
                *out = i;
                return true;
            }
    }
    char list[160] = "";
    for (int i = 0; words[i]; i++) {
        strncat(list, i ? ", " : "", sizeof list - strlen(list) - 1);
        strncat(list, words[i], sizeof list - strlen(list) - 1);
    }
    fail_at(c, f.pos, "%s: expected one of %s, got '%.*s'", f.name, list, s ? (int)(len < 40 ? len : 40) : 0,
            s ? s : "");
    return false;
}

/* ---- mappings ------------------------------------------------------------------------------- */

/* Iterate the pairs of a mapping, checking keys against `allowed` (NULL-terminated). Calls
 * handle(ctx, section, key index, field, user) for each; returns false on the first error. */
typedef bool (*pair_fn)(parse_ctx *c, int key, field f, void *user);

static bool walk_map(parse_ctx *c, struct fy_node *map, const char *section, scene_pos pos,
                     const char *const *allowed, pair_fn fn, void *user)
{
    if (!map || fy_node_get_type(map) != FYNT_MAPPING) {
        fail_at(c, node_pos(map, pos), "%s: expected a mapping of keys", section);
        return false;
    }
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(map, &it)) != NULL) {
        struct fy_node *k = fy_node_pair_key(p);
        struct fy_node *v = fy_node_pair_value(p);
        scene_pos kpos = node_pos(k, pos);
        size_t len = 0;
        const char *ks = scalar_text(k, &len);
        if (!ks) {
            fail_at(c, kpos, "%s: keys must be plain words", section);
            return false;
        }
        int idx = -1;
        for (int i = 0; allowed[i]; i++)
            if (strlen(allowed[i]) == len && memcmp(allowed[i], ks, len) == 0) idx = i;
        if (idx < 0) {
            char list[400] = "";
            for (int i = 0; allowed[i]; i++) {
                strncat(list, i ? ", " : "", sizeof list - strlen(list) - 1);
                strncat(list, allowed[i], sizeof list - strlen(list) - 1);
            }
            fail_at(c, kpos, "unknown key '%.*s' in %s (known: %s)", (int)(len < 60 ? len : 60), ks, section,
                    list);
            return false;
        }
        char name[96];
        snprintf(name, sizeof name, "%s%s%s", section[0] == '(' ? "" : section, section[0] == '(' ? "" : ".",
                 allowed[idx]);
        field f = {v, name, node_pos(v, kpos), NULL, 0};
        if (v && fy_node_get_type(v) != FYNT_SCALAR) f.pos = node_pos(v, kpos);
        if (!v || (fy_node_get_type(v) == FYNT_SCALAR && fy_node_is_null(v))) {
            /* "key:" with nothing after it */
            if (!(v && fy_node_get_type(v) == FYNT_SCALAR && scalar_text(v, &len) && len > 0)) {
                fail_at(c, kpos, "%s: missing value", name);
                return false;
            }
        }
        if (!fn(c, idx, f, user)) return false;
    }
    return true;
}

/* ---- sections ------------------------------------------------------------------------------- */

static const char *const camera_keys[] = {"eye", "look_at", "up", "fov", "width", "height",
                                          "shutter_open", "shutter", "spp", "fps", "shutter_angle",
                                          "shutter_curve", "rolling_shutter", "preset", "sensor", NULL};
static const char *const preset_names[] = {"none", "broadcast", "overhead", "player", "rack", NULL};

/* What the camera section said, for the checks that need all of it. */
typedef struct {
    scene_camera *cam;
    bool shutter_given, fps_given, angle_given, curve_given;
    scene_pos shutter_pos, angle_pos, curve_pos;
} camera_user;

static const char *const trapezoid_keys[] = {"open", "close", NULL};

static bool trapezoid_pair(parse_ctx *c, int key, field f, void *user)
{
    shutter_curve *sc = user;
    return get_range(c, f, key == 0 ? &sc->ramp_open : &sc->ramp_close, 0.0, SCENE_MAX_TIME, "s");
}

/* camera.shutter_curve: {open: S, close: S} (a trapezoid) or a list of [t, weight] points. */
static bool get_shutter_curve(parse_ctx *c, field f, shutter_curve *sc)
{
    memset(sc, 0, sizeof *sc);
    if (f.node && fy_node_get_type(f.node) == FYNT_MAPPING) {
        sc->kind = SHUTTER_TRAPEZOID;
        return walk_map(c, f.node, f.name, f.pos, trapezoid_keys, trapezoid_pair, sc);
    }
    if (!f.node || fy_node_get_type(f.node) != FYNT_SEQUENCE) {
        fail_at(c, f.pos, "%s: expected {open: S, close: S} or a list of [t, weight] points", f.name);
        return false;
    }
    int n = fy_node_sequence_item_count(f.node);
    if (n < 2 || n > SHUTTER_MAX_POINTS) {
        fail_at(c, f.pos, "%s: expected 2 to %d [t, weight] points, got %d", f.name, SHUTTER_MAX_POINTS, n);
        return false;
    }
    sc->kind = SHUTTER_POINTS;
    void *it = NULL;
    struct fy_node *item;
    double wsum = 0.0;
    while ((item = fy_node_sequence_iterate(f.node, &it)) != NULL) {
        field pf = {item, f.name, node_pos(item, f.pos), NULL, 0};
        double v[2];
        if (get_vec(c, pf, v, 2, 0) != 2) return false;
        int i = sc->npoints;
        if (v[0] < 0.0 || (i > 0 && !(v[0] > sc->t[i - 1]))) {
            fail_at(c, pf.pos, "%s: the times must be >= 0 and strictly increasing, got %g after %g", f.name, v[0],
                    i > 0 ? sc->t[i - 1] : 0.0);
            return false;
        }
        if (v[1] < 0.0) {
            fail_at(c, pf.pos, "%s: a weight must not be negative, got %g", f.name, v[1]);
            return false;
        }
        sc->t[i] = v[0];
        sc->w[i] = v[1];
        sc->npoints++;
        wsum += v[1];
    }
    if (!(wsum > 0.0)) {
        fail_at(c, f.pos, "%s: every weight is 0", f.name);
        return false;
    }
    return true;
}

static const char *const rolling_keys[] = {"readout", "direction", NULL};
static const char *const rolling_dirs[] = {"top_to_bottom", "bottom_to_top", NULL};

static bool rolling_pair(parse_ctx *c, int key, field f, void *user)
{
    rolling_shutter *r = user;
    int d;
    if (key == 0) return get_num_in(c, f, &r->readout, 0.0, 1.0, false, false);
    if (!get_word(c, f, rolling_dirs, &d)) return false;
    r->direction = (rolling_direction)d;
    return true;
}

static const char *const sensor_keys[] = {"exposure", "electrons", "full_well", "read_noise", "gain", "tone",
                                          "quality", "seed", "noise", NULL};
static const char *const tone_names[] = {"srgb", "aces", NULL};
static const char *const bool_words[] = {"false", "true", NULL};

static bool sensor_pair(parse_ctx *c, int key, field f, void *user)
{
    scene_sensor *z = user;
    int w;
    double v;
    switch (key) {
    case 0: return get_num_in(c, f, &z->exposure, -16.0, 16.0, false, false);
    case 1: return get_num_in(c, f, &z->electrons, 0.0, 1e7, true, false);
    case 2: return get_num_in(c, f, &z->full_well, 0.0, 1e7, true, false);
    case 3: return get_num_in(c, f, &z->read_noise, 0.0, 1e4, false, false);
    case 4: return get_num_in(c, f, &z->gain, 0.0, 1e4, true, false);
    case 5:
        if (!get_word(c, f, tone_names, &w)) return false;
        z->tone = (scene_tone)w;
        return true;
    case 6: return get_int(c, f, &z->quality, 1, 100);
    case 7:
        if (!get_num_in(c, f, &v, 0.0, 2147483647.0, false, false)) return false;
        if (v != floor(v)) {
            fail_at(c, f.pos, "%s: expected a whole number, got %g", f.name, v);
            return false;
        }
        z->seed = (uint64_t)v;
        return true;
    case 8:
        if (!get_word(c, f, bool_words, &w)) return false;
        z->noise = w;
        return true;
    }
    return false;
}

static bool camera_pair(parse_ctx *c, int key, field f, void *user)
{
    camera_user *u = user;
    scene_camera *cam = u->cam;
    double deg;
    int w;
    switch (key) {
    case 0: cam->eye_given = 1; return get_point(c, f, &cam->eye);
    case 1: cam->look_at_given = 1; return get_point(c, f, &cam->look_at);
    case 2: cam->up_given = 1; return get_point(c, f, &cam->up);
    case 3:
        if (!get_num_in(c, f, &deg, SCENE_MIN_FOV, SCENE_MAX_FOV, false, false)) return false;
        cam->fov = deg * DEG;
        cam->fov_given = 1;
        return true;
    case 4: return get_int(c, f, &cam->width, 1, SCENE_MAX_SIZE);
    case 5: return get_int(c, f, &cam->height, 1, SCENE_MAX_SIZE);
    case 6: return get_abs(c, f, &cam->shutter_open, SCENE_MAX_TIME, "s");
    case 7:
        u->shutter_given = true;
        u->shutter_pos = f.pos;
        return get_range(c, f, &cam->shutter, 0.0, SCENE_MAX_TIME, "s");
    case 8: return get_int(c, f, &cam->spp, 1, SCENE_MAX_SPP);
    case 9: u->fps_given = true; return get_num_in(c, f, &cam->fps, 0.0, 100000.0, true, false);
    case 10:
        u->angle_given = true;
        u->angle_pos = f.pos;
        return get_num_in(c, f, &cam->shutter_angle, 0.0, 360.0, true, false);
    case 11:
        u->curve_given = true;
        u->curve_pos = f.pos;
        return get_shutter_curve(c, f, &cam->curve);
    case 12: return walk_map(c, f.node, f.name, f.pos, rolling_keys, rolling_pair, &cam->rolling);
    case 13:
        if (!get_word(c, f, preset_names, &w)) return false;
        cam->preset = (scene_preset)w;
        return true;
    case 14:
        cam->sensor.enabled = 1;
        return walk_map(c, f.node, f.name, f.pos, sensor_keys, sensor_pair, &cam->sensor);
    }
    return false;
}

/* After the camera section: the exposure from fps and shutter angle, and the curve against it. */
static bool camera_check(parse_ctx *c, camera_user *u)
{
    scene_camera *cam = u->cam;
    if (u->angle_given) {
        if (u->shutter_given) {
            fail_at(c, u->angle_pos, "camera.shutter_angle: give either camera.shutter (s) or camera.shutter_angle "
                                     "(degrees, with camera.fps), not both");
            return false;
        }
        if (!u->fps_given) {
            fail_at(c, u->angle_pos, "camera.shutter_angle: needs camera.fps (the exposure is angle / 360 / fps)");
            return false;
        }
        cam->shutter = scene_shutter_from_angle(cam->shutter_angle, cam->fps);
    }
    if (u->curve_given) {
        shutter_map m;
        char msg[256];
        if (shutter_map_make(&cam->curve, cam->shutter, &m, msg, sizeof msg) != 0) {
            fail_at(c, u->curve_pos, "%s", msg);
            return false;
        }
    }
    const scene_sensor *z = &cam->sensor;
    if (z->enabled && z->full_well < 1.0) {
        fail_at(c, cam->pos, "camera.sensor.full_well: must be at least 1 electron, got %g", z->full_well);
        return false;
    }
    return true;
}

static const char *const light_keys[] = {"center", "size", "radiance", NULL};

static bool light_pair(parse_ctx *c, int key, field f, void *user)
{
    scene_light *l = user;
    double v[2];
    switch (key) {
    case 0: return get_point(c, f, &l->center);
    case 1:
        if (get_vec(c, f, v, 2, 0) != 2) return false;
        if (!(v[0] > 0 && v[1] > 0)) {
            fail_at(c, f.pos, "%s: both sides must be greater than 0", f.name);
            return false;
        }
        if (v[0] > SCENE_MAX_LIGHT_SIZE || v[1] > SCENE_MAX_LIGHT_SIZE) {
            fail_at(c, f.pos, "%s: both sides must be at most %g m", f.name, SCENE_MAX_LIGHT_SIZE);
            return false;
        }
        l->size_x = v[0];
        l->size_y = v[1];
        return true;
    case 2: return get_color(c, f, &l->radiance);
    }
    return false;
}

static const char *const table_keys[] = {"kind", "length", "width", "corner_mouth", "side_mouth",
                                         "corner_angle", "side_angle", "cushion_height", "cushion_width",
                                         "rail_width", "pocket_depth", "cloth_color", "rail_color", "corner_shelf",
                                         "side_shelf", "corner_hole", "side_hole", NULL};
static const char *const hole_keys[] = {"radius", "setback", NULL};

/* A pocket's hole: its radius and its setback, the shelf from the mouth line to the hole's edge
 * (the very value of table.corner_shelf / side_shelf). */
typedef struct {
    double *radius, *setback;
} hole_user;

static bool hole_pair(parse_ctx *c, int key, field f, void *user)
{
    hole_user *h = user;
    if (key == 0) return get_num_in(c, f, h->radius, 0.0, TABLE_HOLE_MAX, true, false);
    return get_num_in(c, f, h->setback, 0.0, TABLE_SHELF_MAX, false, false);
}

/* table.corner_hole / table.side_hole: {radius: M, setback: M} (either may be left out);
 * table_build() also needs the hole to take in the jaws' back ends. */
static bool get_hole(parse_ctx *c, field f, double *radius, double *setback)
{
    hole_user h = {radius, setback};
    return walk_map(c, f.node, f.name, f.pos, hole_keys, hole_pair, &h);
}
static const char *const table_kinds[] = {"pool", "cloth", NULL};

static bool table_pair(parse_ctx *c, int key, field f, void *user)
{
    scene_table *t = user;
    int k;
    double deg;
    switch (key) {
    case 0:
        if (!get_word(c, f, table_kinds, &k)) return false;
        t->kind = (scene_table_kind)k;
        return true;
    case 1: return get_range(c, f, &t->length, SCENE_MIN_TABLE, SCENE_MAX_TABLE, "m");
    case 2: return get_range(c, f, &t->width, SCENE_MIN_TABLE, SCENE_MAX_TABLE, "m");
    case 3: return get_range(c, f, &t->corner_mouth, DBL_MIN, SCENE_MAX_TABLE_PART, "m");
    case 4: return get_range(c, f, &t->side_mouth, DBL_MIN, SCENE_MAX_TABLE_PART, "m");
    case 5:
        if (!get_num_in(c, f, &deg, 90.0, 180.0, true, true)) return false;
        t->corner_angle = deg * DEG;
        return true;
    case 6:
        if (!get_num_in(c, f, &deg, 90.0, 180.0, true, true)) return false;
        t->side_angle = deg * DEG;
        return true;
    case 7: return get_range(c, f, &t->cushion_height, DBL_MIN, SCENE_MAX_TABLE_PART, "m");
    case 8: return get_range(c, f, &t->cushion_width, DBL_MIN, SCENE_MAX_TABLE_PART, "m");
    case 9: return get_range(c, f, &t->rail_width, DBL_MIN, SCENE_MAX_TABLE_PART, "m");
    case 10: return get_range(c, f, &t->pocket_depth, DBL_MIN, SCENE_MAX_TABLE_PART, "m");
    case 11: return get_albedo(c, f, &t->cloth_color);
    case 12: return get_albedo(c, f, &t->rail_color);
    /* shelves: 0 (the ball drops at the mouth line) to 2.5 in, just beyond WPA's deepest corner
     * shelf (2 1/4 in); table_build() also needs the drop edge in front of the jaws' back ends */
    case 13: return get_num_in(c, f, &t->corner_shelf, 0.0, TABLE_SHELF_MAX, false, false);
    case 14: return get_num_in(c, f, &t->side_shelf, 0.0, TABLE_SHELF_MAX, false, false);
    case 15: return get_hole(c, f, &t->corner_hole, &t->corner_shelf);
    case 16: return get_hole(c, f, &t->side_hole, &t->side_shelf);
    }
    return false;
}

static const char *const physics_keys[] = {"g", "mass", "mu_slide", "mu_roll", "spin_decel", "e_ball",
                                           "mu_ball", "e_cushion", "mu_cushion", "e_table",
                                           "ball_friction", "ball_friction_fit", "cushion_model", "e_mathavan",
                                           "mu_mathavan", NULL};
static const char *const cushion_models[] = {"han", "mathavan", NULL};

/* physics.cushion_model: `han` (Han 2005, e_cushion, mu_cushion) or `mathavan` (Mathavan et al.
 * 2010, e_mathavan, mu_mathavan; Han above SCENE_MATHAVAN_VMAX). */
static bool get_cushion_model(parse_ctx *c, field f, scene_physics *p)
{
    int k;
    if (!get_word(c, f, cushion_models, &k)) return false;
    p->cushion_model = k;
    return true;
}
static const char *const ball_friction_models[] = {"speed", "constant", NULL};

/* physics.ball_friction: the ball–ball friction model, `speed` (mu from the slip speed, the
 * default) or `constant` (physics.mu_ball). */
static bool get_ball_friction(parse_ctx *c, field f, scene_physics *p)
{
    int k;
    if (!get_word(c, f, ball_friction_models, &k)) return false;
    p->ball_friction = k;
    return true;
}

/* physics.ball_friction_fit: [a, b, c] of mu(v) = a + b exp(-c v): a, b >= 0 with a + b (the
 * friction at zero slip) at most SCENE_MAX_MU, c in [0, SCENE_MAX_FRICTION_DECAY] s/m. */
static bool get_ball_friction_fit(parse_ctx *c, field f, scene_physics *p)
{
    double v[3];
    if (get_vec(c, f, v, 3, 0) != 3) return false;
    if (!(v[0] >= 0.0 && v[1] >= 0.0 && v[0] + v[1] <= SCENE_MAX_MU)) {
        fail_at(c, f.pos, "%s: a and b must be >= 0 with a + b at most %g, got [%g, %g, ...]", f.name, SCENE_MAX_MU,
                v[0], v[1]);
        return false;
    }
    if (!(v[2] >= 0.0 && v[2] <= SCENE_MAX_FRICTION_DECAY)) {
        fail_at(c, f.pos, "%s: c must lie in [0, %g] s/m, got %g", f.name, SCENE_MAX_FRICTION_DECAY, v[2]);
        return false;
    }
    p->mu_ball_a = v[0];
    p->mu_ball_b = v[1];
    p->mu_ball_c = v[2];
    return true;
}

static bool physics_pair(parse_ctx *c, int key, field f, void *user)
{
    scene_physics *p = user;
    switch (key) {
    case 0: return get_range(c, f, &p->g, SCENE_MIN_G, SCENE_MAX_G, "m/s^2");
    case 1: return get_range(c, f, &p->mass, SCENE_MIN_MASS, SCENE_MAX_MASS, "kg");
    case 2: return get_range(c, f, &p->mu_slide, 0.0, SCENE_MAX_MU, "");
    case 3: return get_range(c, f, &p->mu_roll, 0.0, SCENE_MAX_MU, "");
    case 4: return get_range(c, f, &p->spin_decel, 0.0, SCENE_MAX_SPIN_DECEL, "rad/s^2");
    case 5: return get_num_in(c, f, &p->e_ball, 0.0, 1.0, false, false);
    case 6: return get_range(c, f, &p->mu_ball, 0.0, SCENE_MAX_MU, "");
    case 7: return get_num_in(c, f, &p->e_cushion, 0.0, 1.0, false, false);
    case 8: return get_range(c, f, &p->mu_cushion, 0.0, SCENE_MAX_MU, "");
    case 9: return get_num_in(c, f, &p->e_table, 0.0, 1.0, false, false);
    case 10: return get_ball_friction(c, f, p);
    case 11: return get_ball_friction_fit(c, f, p);
    case 12: return get_cushion_model(c, f, p);
    case 13: return get_num_in(c, f, &p->e_mathavan, 0.0, 1.0, false, false);
    case 14: return get_range(c, f, &p->mu_mathavan, 0.0, SCENE_MAX_MU, "");
    }
    return false;
}

static const char *const rack_keys[] = {"kind", "spot", "gap", "jitter", "seed", NULL};
static const char *const rack_kinds[] = {"none", "eight", "nine", NULL};

typedef struct {
    scene_rack *rack;
    bool spot_given;
} rack_user;

static bool rack_pair(parse_ctx *c, int key, field f, void *user)
{
    rack_user *u = user;
    scene_rack *r = u->rack;
    int k;
    double v[2], seed;
    switch (key) {
    case 0:
        if (!get_word(c, f, rack_kinds, &k)) return false;
        r->kind = (scene_rack_kind)k;
        return true;
    case 1:
        if (get_vec(c, f, v, 2, 0) != 2) return false;
        if (!check_coords(c, f, v, 2, SCENE_MAX_COORD, "m")) return false;
        r->spot_x = v[0];
        r->spot_y = v[1];
        u->spot_given = true;
        return true;
    case 2: return get_range(c, f, &r->gap, 0.0, SCENE_MAX_GAP, "m");
    case 3: return get_range(c, f, &r->jitter, 0.0, SCENE_MAX_JITTER, "m");
    case 4:
        if (!get_num_in(c, f, &seed, 0.0, 9007199254740992.0, false, false)) return false;
        if (seed != floor(seed)) {
            fail_at(c, f.pos, "%s: expected a whole number", f.name);
            return false;
        }
        r->seed = (uint64_t)seed;
        return true;
    }
    return false;
}

static const char *const shot_keys[] = {"ball", "t", "speed", "aim", "side", "follow", "elevation", "cue", NULL};
static const char *const cue_keys[] = {"speed", "aim", "elevation", "a", "b", "mass", "end_mass", "tip_e", NULL};

void scene_cue_defaults(scene_cue *cu)
{
    /* pooltool's default cue (M 0.567 kg, end mass m/30 of its 0.170097 kg ball); the tip's
     * restitution is our choice (docs/physics.md, "Cue") */
    *cu = (scene_cue){.mass = 0.567, .end_mass = 0.170097 / 30.0, .tip_e = 0.75};
}

static bool cue_pair(parse_ctx *c, int key, field f, void *user)
{
    scene_cue *cu = user;
    double deg;
    switch (key) {
    case 0: return get_range(c, f, &cu->speed, 0.0, SCENE_MAX_CUE_SPEED, "m/s");
    case 1:
        if (!get_abs(c, f, &deg, SCENE_MAX_ANGLE, "degrees")) return false;
        cu->aim = deg * DEG;
        return true;
    case 2:
        if (!get_num_in(c, f, &deg, 0.0, 90.0, false, true)) return false;
        cu->elevation = deg * DEG;
        return true;
    case 3: return get_num_in(c, f, &cu->a, -SCENE_CUE_MISCUE, SCENE_CUE_MISCUE, false, false);
    case 4: return get_num_in(c, f, &cu->b, -SCENE_CUE_MISCUE, SCENE_CUE_MISCUE, false, false);
    case 5: return get_range(c, f, &cu->mass, SCENE_CUE_MIN_MASS, SCENE_CUE_MAX_MASS, "kg");
    case 6: return get_num_in(c, f, &cu->end_mass, 0.0, SCENE_CUE_MAX_END_MASS, true, false);
    case 7: return get_num_in(c, f, &cu->tip_e, 0.0, 1.0, false, false);
    }
    return false;
}

/* shot.cue: {speed, aim, elevation, a, b, mass, end_mass, tip_e}; the tip inside the miscue limit
 * (a² + b² at most SCENE_CUE_MISCUE², Alciatore) — beyond it the tip slips off: bad input. */
static bool get_cue(parse_ctx *c, field f, scene_cue *cu)
{
    scene_cue_defaults(cu);
    cu->present = 1;
    cu->pos = f.pos;
    if (!walk_map(c, f.node, f.name, f.pos, cue_keys, cue_pair, cu)) return false;
    if (cu->a * cu->a + cu->b * cu->b > SCENE_CUE_MISCUE * SCENE_CUE_MISCUE) {
        fail_at(c, f.pos, "%s: the tip offset (a %g, b %g) lies %.3g ball radii from the centre, beyond the miscue limit %g",
                f.name, cu->a, cu->b, sqrt(cu->a * cu->a + cu->b * cu->b), SCENE_CUE_MISCUE);
        return false;
    }
    return true;
}

static bool shot_pair(parse_ctx *c, int key, field f, void *user)
{
    scene_shot *s = user;
    double deg;
    s->given |= 1u << key;
    if ((s->given & (1u << 7)) && (s->given & 0x7cu)) {
        fail_at(c, f.pos, "shot: give either shot.cue or speed, aim, side, follow and elevation, not both");
        return false;
    }
    switch (key) {
    case 0: return get_int(c, f, &s->ball, 0, 15);
    case 1: return get_range(c, f, &s->t, 0.0, SCENE_MAX_TIME, "s"); /* the world starts at t = 0 */
    case 2: return get_range(c, f, &s->speed, 0.0, SCENE_MAX_SPEED, "m/s");
    case 3:
        if (!get_abs(c, f, &deg, SCENE_MAX_ANGLE, "degrees")) return false;
        s->aim = deg * DEG;
        return true;
    case 4: return get_num_in(c, f, &s->side, -1.0, 1.0, false, false);
    case 5: return get_num_in(c, f, &s->follow, -1.0, 1.0, false, false);
    case 6:
        if (!get_num_in(c, f, &deg, 0.0, 90.0, false, true)) return false;
        s->elevation = deg * DEG;
        return true;
    case 7: return get_cue(c, f, &s->cue);
    }
    return false;
}

static const char *const sim_keys[] = {"until", "keyframe_tolerance", NULL};

static bool sim_pair(parse_ctx *c, int key, field f, void *user)
{
    scene_sim *s = user;
    switch (key) {
    case 0: return get_range(c, f, &s->until, 0.0, SCENE_MAX_TIME, "s");
    case 1: return get_range(c, f, &s->keyframe_tolerance, SCENE_MIN_KEY_TOL, SCENE_MAX_KEY_TOL, "m");
    }
    return false;
}

/* orientation: {axis: [x, y, z], angle: degrees} */
static const char *const orient_keys[] = {"axis", "angle", NULL};

typedef struct {
    vec3 axis;
    double angle;
    bool has_axis;
    scene_pos axis_pos;
} orient_user;

static bool orient_pair(parse_ctx *c, int key, field f, void *user)
{
    orient_user *o = user;
    switch (key) {
    case 0:
        if (!get_point(c, f, &o->axis)) return false;
        o->has_axis = true;
        o->axis_pos = f.pos;
        return true;
    case 1: return get_abs(c, f, &o->angle, SCENE_MAX_ANGLE, "degrees");
    }
    return false;
}

static bool get_orientation(parse_ctx *c, field f, quat *q)
{
    orient_user o = {v3(0, 0, 1), 0.0, false, f.pos};
    if (!walk_map(c, f.node, f.name, f.pos, orient_keys, orient_pair, &o)) return false;
    if (o.has_axis && v3_len(o.axis) < 1e-12) {
        fail_at(c, o.axis_pos, "%s.axis: must not be the zero vector", f.name);
        return false;
    }
    *q = q_axis_angle(v3_norm(o.axis), o.angle * DEG);
    return true;
}

/* A centre: [x, y] (resting on the bed: z = radius, filled in later) or [x, y, z]. */
typedef struct {
    vec3 p;
    bool has_z;
} centre;

static bool get_centre(parse_ctx *c, field f, centre *out)
{
    double v[3];
    int n = get_vec(c, f, v, 3, 2);
    if (!n) return false;
    if (!check_coords(c, f, v, n, SCENE_MAX_COORD, "m")) return false;
    out->p = v3(v[0], v[1], n == 3 ? v[2] : 0.0);
    out->has_z = n == 3;
    return true;
}

static const char *const key_keys[] = {"t", "at", "orientation", NULL};

typedef struct {
    scene_key key;
    centre at;
    bool has_t, has_at, has_q;
} key_user;

static bool key_pair(parse_ctx *c, int key, field f, void *user)
{
    key_user *k = user;
    switch (key) {
    case 0:
        k->has_t = true;
        return get_abs(c, f, &k->key.t, SCENE_MAX_TIME, "s");
    case 1:
        k->has_at = true;
        return get_centre(c, f, &k->at);
    case 2:
        k->has_q = true;
        return get_orientation(c, f, &k->key.q);
    }
    return false;
}

static const char *const ball_keys[] = {"number", "radius", "at", "orientation", "keyframes", NULL};

typedef struct {
    scene_ball *ball;
    bool has_number, has_at, has_keys, has_q;
    centre at;
    quat q;
    scene_pos keys_pos;
    struct fy_node *keys;
    const char *keys_name;
} ball_user;

static bool ball_pair(parse_ctx *c, int key, field f, void *user)
{
    ball_user *b = user;
    switch (key) {
    case 0:
        b->has_number = true;
        return get_int(c, f, &b->ball->number, 0, 15);
    case 1: return get_range(c, f, &b->ball->radius, SCENE_MIN_RADIUS, SCENE_MAX_RADIUS, "m");
    case 2:
        b->has_at = true;
        return get_centre(c, f, &b->at);
    case 3:
        b->has_q = true;
        return get_orientation(c, f, &b->q);
    case 4:
        if (!f.node || fy_node_get_type(f.node) != FYNT_SEQUENCE || fy_node_sequence_item_count(f.node) < 1) {
            fail_at(c, f.pos, "%s: expected a list of at least one {t, at} keyframe", f.name);
            return false;
        }
        if (fy_node_sequence_item_count(f.node) > SCENE_MAX_KEYS) {
            fail_at(c, f.pos, "%s: at most %d keyframes, got %d", f.name, SCENE_MAX_KEYS,
                    fy_node_sequence_item_count(f.node));
            return false;
        }
        b->has_keys = true;
        b->keys = f.node;
        b->keys_pos = f.pos;
        return true;
    }
    return false;
}

static bool parse_ball(parse_ctx *c, struct fy_node *n, scene_pos pos, scene_ball *ball)
{
    ball_user u = {.ball = ball, .q = q_identity()};
    ball->radius = SCENE_BALL_RADIUS;
    ball->number = -1;
    ball->pos = node_pos(n, pos);
    if (!walk_map(c, n, "ball", pos, ball_keys, ball_pair, &u)) return false;
    if (!u.has_number) {
        fail_at(c, ball->pos, "ball: missing 'number' (0-15)");
        return false;
    }
    if (u.has_at == u.has_keys) {
        fail_at(c, ball->pos, "ball %d: give either 'at' or 'keyframes'", ball->number);
        return false;
    }
    if (u.has_at) {
        ball->nkeys = 1;
        ball->keys = calloc(1, sizeof *ball->keys);
        if (!ball->keys) return c->nomem = true, false;
        ball->keys[0] = (scene_key){0.0, u.at.p, u.q};
        if (!u.at.has_z) ball->keys[0].p.z = ball->radius;
        return true;
    }
    int nk = fy_node_sequence_item_count(u.keys);
    ball->keys = calloc((size_t)nk, sizeof *ball->keys);
    if (!ball->keys) return c->nomem = true, false;
    ball->nkeys = nk;
    void *it = NULL;
    struct fy_node *kn;
    int i = 0;
    while ((kn = fy_node_sequence_iterate(u.keys, &it)) != NULL) {
        scene_pos kpos = node_pos(kn, u.keys_pos);
        key_user k = {.key = {.q = u.q}};
        char name[48];
        snprintf(name, sizeof name, "ball %d keyframe %d", ball->number, i + 1);
        if (!walk_map(c, kn, name, kpos, key_keys, key_pair, &k)) return false;
        if (!k.has_t || !k.has_at) {
            fail_at(c, kpos, "%s: needs both 't' and 'at'", name);
            return false;
        }
        k.key.p = k.at.p;
        if (!k.at.has_z) k.key.p.z = ball->radius;
        if (i > 0 && !(k.key.t > ball->keys[i - 1].t)) {
            fail_at(c, kpos, "%s: time %g does not come after the previous keyframe's %g", name, k.key.t,
                    ball->keys[i - 1].t);
            return false;
        }
        ball->keys[i++] = k.key;
    }
    return true;
}

/* ---- the document --------------------------------------------------------------------------- */

/* The viewing direction is defined and not parallel to up. */
static bool camera_axes_ok(parse_ctx *c, const scene_camera *cam)
{
    vec3 fwd = v3_sub(cam->look_at, cam->eye);
    if (!(v3_len(fwd) > 0.0)) {
        fail_at(c, cam->pos, "camera: eye and look_at are the same point");
        return false;
    }
    if (!(v3_len(v3_cross(v3_norm(fwd), v3_norm(cam->up))) > 1e-9)) {
        fail_at(c, cam->pos, "camera: up is parallel to the viewing direction (eye to look_at)");
        return false;
    }
    return true;
}

static const char *const top_keys[] = {"camera", "lights", "environment", "table", "physics", "rack",
                                       "shot", "sim", "balls", NULL};

typedef struct {
    scene *s;
    bool lights_given;
    rack_user rack;
} top_user;

static bool top_pair(parse_ctx *c, int key, field f, void *user)
{
    top_user *u = user;
    scene *s = u->s;
    switch (key) {
    case 0: {
        camera_user cu = {.cam = &s->camera};
        s->camera.pos = f.pos;
        if (!walk_map(c, f.node, "camera", f.pos, camera_keys, camera_pair, &cu) || !camera_check(c, &cu))
            return false;
        return s->camera.preset != SCENE_PRESET_NONE || camera_axes_ok(c, &s->camera);
    }
    case 1: {
        if (!f.node || fy_node_get_type(f.node) != FYNT_SEQUENCE) {
            fail_at(c, f.pos, "lights: expected a list of lights");
            return false;
        }
        int n = fy_node_sequence_item_count(f.node);
        if (n > SCENE_MAX_LIGHTS) {
            fail_at(c, f.pos, "lights: at most %d lights, got %d", SCENE_MAX_LIGHTS, n);
            return false;
        }
        s->nlights = 0;
        void *it = NULL;
        struct fy_node *ln;
        while ((ln = fy_node_sequence_iterate(f.node, &it)) != NULL) {
            scene_light *l = &s->lights[s->nlights];
            *l = (scene_light){v3(0, 0, 1.6), 1.2, 0.6, v3(12, 12, 11.5)};
            if (!walk_map(c, ln, "light", node_pos(ln, f.pos), light_keys, light_pair, l)) return false;
            s->nlights++;
        }
        u->lights_given = true;
        return true;
    }
    case 2: return get_color(c, f, &s->environment);
    case 3:
        s->table.pos = f.pos;
        return walk_map(c, f.node, "table", f.pos, table_keys, table_pair, &s->table);
    case 4: return walk_map(c, f.node, "physics", f.pos, physics_keys, physics_pair, &s->physics);
    case 5:
        s->rack.pos = f.pos;
        u->rack.rack = &s->rack;
        return walk_map(c, f.node, "rack", f.pos, rack_keys, rack_pair, &u->rack);
    case 6:
        s->shot.present = 1;
        s->shot.pos = f.pos;
        return walk_map(c, f.node, "shot", f.pos, shot_keys, shot_pair, &s->shot);
    case 7: return walk_map(c, f.node, "sim", f.pos, sim_keys, sim_pair, &s->sim);
    case 8: {
        if (!f.node || fy_node_get_type(f.node) != FYNT_SEQUENCE) {
            fail_at(c, f.pos, "balls: expected a list of balls");
            return false;
        }
        void *it = NULL;
        struct fy_node *bn;
        while ((bn = fy_node_sequence_iterate(f.node, &it)) != NULL) {
            scene_pos bpos = node_pos(bn, f.pos);
            if (s->nballs >= SCENE_MAX_BALLS) {
                fail_at(c, bpos, "balls: at most %d balls", SCENE_MAX_BALLS);
                return false;
            }
            scene_ball *b = &s->balls[s->nballs++];
            memset(b, 0, sizeof *b);
            if (!parse_ball(c, bn, bpos, b)) return false;
        }
        return true;
    }
    }
    return false;
}

void scene_physics_defaults(scene_physics *p)
{
    /* typical values with their sources in docs/physics.md (ball mass as pooltool's) */
    *p = (scene_physics){
        .g = 9.81,
        .mass = 0.170097,
        .mu_slide = 0.2,
        .mu_roll = 0.01,
        .spin_decel = 10.0,
        .e_ball = 0.95,
        .mu_ball = 0.06,
        .ball_friction = SCENE_BALL_FRICTION_SPEED,
        /* Alciatore TP A.14's fit to Marlow's table 10 */
        .mu_ball_a = 0.00995,
        .mu_ball_b = 0.108,
        .mu_ball_c = 1.088,
        .e_cushion = 0.85,
        .mu_cushion = 0.2,
        .cushion_model = SCENE_CUSHION_MATHAVAN, /* Han 2005 above SCENE_MATHAVAN_VMAX */
        /* Mathavan, Jackson, Parkin 2010's fitted values */
        .e_mathavan = 0.98,
        .mu_mathavan = 0.14,
        .e_table = 0.5,
    };
}

void scene_defaults(scene *s)
{
    memset(s, 0, sizeof *s);
    s->camera = (scene_camera){
        .eye = v3(0, -1.1, 0.55),
        .look_at = v3(0, 0.15, 0),
        .up = v3(0, 0, 1),
        .fov = 28.0 * DEG,
        .width = 450,
        .height = 300,
        .shutter_open = 0.0,
        .shutter = 0.5,
        .spp = 144,
        .fps = 60.0,
        .sensor = {.enabled = 0, .exposure = 0.0, .electrons = 1000.0, .full_well = 10000.0, .read_noise = 3.0,
                   .gain = 1.0, .tone = SCENE_TONE_SRGB, .quality = 95, .seed = 1, .noise = 1},
    };
    s->nlights = 1;
    s->lights[0] = (scene_light){v3(0, 0, 1.6), 1.2, 0.6, v3(12, 12, 11.5)};
    s->environment = v3(0.08, 0.08, 0.09);
    table_defaults(&s->table);
    scene_physics_defaults(&s->physics);
    s->rack = (scene_rack){.kind = SCENE_RACK_NONE, .seed = 1};
    s->shot = (scene_shot){.present = 0};
    s->sim = (scene_sim){.until = 60.0, .keyframe_tolerance = SCENE_DEFAULT_KEY_TOL};
}

void scene_free(scene *s)
{
    for (int i = 0; i < s->nballs; i++) {
        free(s->balls[i].keys);
        s->balls[i].keys = NULL;
    }
    s->nballs = 0;
    free(s->path);
    s->path = NULL;
}

int scene_find_ball(const scene *s, int number)
{
    for (int i = 0; i < s->nballs; i++)
        if (s->balls[i].number == number) return i;
    return -1;
}

void scene_ball_pose(const scene_ball *b, double t, vec3 *p, quat *q)
{
    double s;
    int lo = scene_key_locate(b->keys, b->nkeys, t, &s);
    if (s == 0.0) {
        *p = b->keys[lo].p;
        *q = b->keys[lo].q;
        return;
    }
    *p = v3_lerp(b->keys[lo].p, b->keys[lo + 1].p, s);
    *q = q_slerp(b->keys[lo].q, b->keys[lo + 1].q, s);
}

/* Checks that need the whole scene. */
/* The table's values together must make a table (the holes take in the jaws' back ends, the
 * pockets fit the rails...): table_build()'s own checks, reported at the table section. */
static bool check_table(parse_ctx *c, const scene *s)
{
    if (s->table.kind != SCENE_TABLE_POOL) return true;
    table_geometry g;
    char msg[256];
    if (table_build(&s->table, &g, msg, sizeof msg) == 0) return true;
    fail_at(c, s->table.pos.line > 0 ? s->table.pos : (scene_pos){1, 1}, "%s", msg);
    return false;
}

static bool check_scene(parse_ctx *c, scene *s)
{
    for (int i = 0; i < s->nballs; i++)
        for (int j = 0; j < i; j++)
            if (s->balls[i].number == s->balls[j].number) {
                fail_at(c, s->balls[i].pos, "ball %d: number already used by the ball at line %d",
                        s->balls[i].number, s->balls[j].pos.line);
                return false;
            }
    for (int i = 0; i < s->nballs; i++)
        for (int j = 0; j < i; j++) {
            const scene_ball *a = &s->balls[i], *b = &s->balls[j];
            double d = v3_len(v3_sub(a->keys[0].p, b->keys[0].p));
            if (d < a->radius + b->radius - 1e-9) {
                fail_at(c, a->pos, "ball %d overlaps ball %d (centres %.6g m apart, radii sum %.6g m)", a->number,
                        b->number, d, a->radius + b->radius);
                return false;
            }
        }
    if (s->shot.present && scene_find_ball(s, s->shot.ball) < 0) {
        fail_at(c, s->shot.pos, "shot.ball: the scene has no ball %d", s->shot.ball);
        return false;
    }
    return check_table(c, s);
}

static bool expand_rack(parse_ctx *c, scene *s, bool spot_given)
{
    if (s->rack.kind == SCENE_RACK_NONE) return true;
    if (!spot_given) {
        s->rack.spot_x = 0.25 * s->table.length;
        s->rack.spot_y = 0.0;
    }
    int numbers[SCENE_MAX_BALLS];
    vec3 centres[SCENE_MAX_BALLS];
    int n = table_rack_positions(&s->table, &s->rack, SCENE_BALL_RADIUS, numbers, centres);
    if (n < 0) {
        fail_at(c, s->rack.pos, "rack: cannot build this rack");
        return false;
    }
    for (int i = 0; i < n; i++) {
        if (scene_find_ball(s, numbers[i]) >= 0) {
            fail_at(c, s->rack.pos, "rack: ball %d is both racked and listed in balls", numbers[i]);
            return false;
        }
        if (s->nballs >= SCENE_MAX_BALLS) {
            fail_at(c, s->rack.pos, "rack: too many balls with those listed (at most %d)", SCENE_MAX_BALLS);
            return false;
        }
        scene_ball *b = &s->balls[s->nballs++];
        *b = (scene_ball){.number = numbers[i], .radius = SCENE_BALL_RADIUS, .nkeys = 1, .pos = s->rack.pos};
        b->keys = calloc(1, sizeof *b->keys);
        if (!b->keys) return c->nomem = true, false;
        b->keys[0] = (scene_key){0.0, centres[i], q_identity()};
    }
    return true;
}

/* libfyaml diagnostics → our message format. */
static bool report_yaml_errors(parse_ctx *c, struct fy_diag *diag)
{
    void *it = NULL;
    struct fy_diag_error *e;
    while ((e = fy_diag_errors_iterate(diag, &it)) != NULL) {
        if (e->type >= FYET_ERROR) {
            fail_at(c, (scene_pos){e->line, e->column}, "YAML syntax: %s", e->msg); /* 1-based already */
            return true;
        }
    }
    return false;
}

/* ---- the bytes, before any parser sees them -------------------------------------------------- */

/* Decode one UTF-8 character at p (n bytes left): its code point and length, or length 0 for an
 * invalid sequence (truncated, overlong, a surrogate, beyond U+10FFFF). */
static size_t utf8_decode(const unsigned char *p, size_t n, unsigned long *cp)
{
    unsigned char b = p[0];
    if (b < 0x80) {
        *cp = b;
        return 1;
    }
    size_t len;
    unsigned long min, v;
    if (b >= 0xc2 && b <= 0xdf) len = 2, min = 0x80, v = b & 0x1fu;
    else if (b >= 0xe0 && b <= 0xef) len = 3, min = 0x800, v = b & 0x0fu;
    else if (b >= 0xf0 && b <= 0xf4) len = 4, min = 0x10000, v = b & 0x07u;
    else return 0; /* a continuation byte, 0xc0/0xc1 (overlong) or 0xf5..0xff */
    if (n < len) return 0;
    for (size_t k = 1; k < len; k++) {
        if ((p[k] & 0xc0u) != 0x80u) return 0;
        v = (v << 6) | (p[k] & 0x3fu);
    }
    if (v < min || v > 0x10ffffUL || (v >= 0xd800UL && v <= 0xdfffUL)) return 0;
    *cp = v;
    return len;
}

/* YAML 1.2, production [1] c-printable, plus the line breaks and tab it allows in a stream. */
static bool yaml_printable(unsigned long cp)
{
    return cp == 0x09 || cp == 0x0a || cp == 0x0d || (cp >= 0x20 && cp <= 0x7e) || cp == 0x85 ||
           (cp >= 0xa0 && cp <= 0xd7ff) || (cp >= 0xe000 && cp <= 0xfffd) || (cp >= 0x10000 && cp <= 0x10ffff);
}

int scene_check_bytes(const char *name, const char *text, size_t len, char *err, size_t errlen)
{
    if (len > (size_t)SCENE_MAX_BYTES) {
        snprintf(err, errlen, "%s: the scene is %zu bytes, more than the limit of %ld bytes", name, len,
                 (long)SCENE_MAX_BYTES);
        return -1;
    }
    const unsigned char *p = (const unsigned char *)text;
    long line = 1, col = 1;
    for (size_t i = 0; i < len;) {
        unsigned long cp = 0;
        size_t k = utf8_decode(p + i, len - i, &cp);
        if (k == 0) {
            snprintf(err, errlen, "%s:%ld:%ld: byte 0x%02x is not valid UTF-8 (the file must be UTF-8 text)", name,
                     line, col, p[i]);
            return -1;
        }
        if (!yaml_printable(cp)) {
            if (cp < 0x80)
                snprintf(err, errlen, "%s:%ld:%ld: control byte 0x%02lx is not allowed in YAML text", name, line, col,
                         cp);
            else
                snprintf(err, errlen, "%s:%ld:%ld: character U+%04lX is not allowed in YAML text", name, line, col,
                         cp);
            return -1;
        }
        i += k;
        if (cp == 0x0a) {
            line++;
            col = 1;
        } else {
            col++;
        }
    }
    return 0;
}

int scene_load(const char *path, scene *s, char *err, size_t errlen)
{
    scene_defaults(s);
    char *data = NULL;
    size_t len = 0;
    int rc = fileio_read_input(path, "scene", (size_t)SCENE_MAX_BYTES, &data, &len, err, errlen);
    if (rc != 0) return rc;
    rc = scene_load_string(data, len, path, s, err, errlen);
    free(data);
    return rc;
}

/* What every scene goes through after its keys, from a file or from a parsed base with a job's
 * values (scene_base_apply): the rack expanded, the preset's framing, the whole-scene checks. */
static bool finish_scene(parse_ctx *c, scene *s, bool spot_given)
{
    if (!expand_rack(c, s, spot_given)) return false;
    if (s->camera.preset != SCENE_PRESET_NONE) {
        scene_apply_preset(s);
        if (!camera_axes_ok(c, &s->camera)) return false;
    }
    return check_scene(c, s);
}

/* The end of a load: the scene keeps its name, or is freed with the status of what went wrong. */
static int load_result(parse_ctx *c, scene *s, bool ok, const char *name, char *err, size_t errlen)
{
    if (ok) {
        s->path = strdup(name);
        if (!s->path) c->nomem = true, ok = false;
    }
    if (ok) return 0;
    scene_free(s);
    if (c->nomem) {
        snprintf(err, errlen, "%s: out of memory", name);
        return ST_NOMEM;
    }
    if (!c->failed) snprintf(err, errlen, "%s: could not be read", name);
    return ST_INPUT;
}

/* The one YAML document of a scene's text, read the same way for scene_load_string and
 * scene_base_load: libfyaml's diagnostics collected (its syntax errors reported with their
 * place, nothing printed), one document at most (a second is an error), and a stream without a
 * document (empty, only comments) a scene of defaults (doc NULL). 0, or ST_INPUT / ST_NOMEM with
 * the message; yaml_close releases it either way. */
typedef struct {
    struct fy_diag *diag;
    struct fy_parser *fyp;
    struct fy_document *doc;
} scene_yaml;

static void yaml_close(scene_yaml *y)
{
    if (y->doc) fy_parse_document_destroy(y->fyp, y->doc);
    if (y->fyp) fy_parser_destroy(y->fyp);
    if (y->diag) fy_diag_destroy(y->diag);
    memset(y, 0, sizeof *y);
}

static int yaml_open(parse_ctx *c, const char *text, size_t len, scene_yaml *y)
{
    memset(y, 0, sizeof *y);
    if (len == 0) return 0; /* an empty file is a scene of defaults */
    struct fy_diag_cfg dcfg;
    fy_diag_cfg_default(&dcfg);
    dcfg.fp = NULL;
    dcfg.output_fn = NULL;
    dcfg.colorize = false;
    y->diag = fy_diag_create(&dcfg);
    if (y->diag) fy_diag_set_collect_errors(y->diag, true);
    struct fy_parse_cfg cfg = {.search_path = "", .flags = FYPCF_QUIET | FYPCF_COLLECT_DIAG, .diag = y->diag};
    y->fyp = y->diag ? fy_parser_create(&cfg) : NULL;
    struct fy_document *extra = NULL;
    if (y->fyp && fy_parser_set_string(y->fyp, text, len) == 0) {
        y->doc = fy_parse_load_document(y->fyp);
        /* a scene is one document: a second one would be silently ignored */
        if (y->doc) extra = fy_parse_load_document(y->fyp);
    }
    bool yaml_error = y->diag && report_yaml_errors(c, y->diag);
    if (!y->doc && !extra && !yaml_error && y->fyp) return 0; /* a stream without a document */
    if (y->doc && !extra && !yaml_error) return 0;
    int rc = ST_INPUT;
    if (extra && !c->failed)
        fail_at(c, node_pos(fy_document_root(extra), (scene_pos){1, 1}),
                "a scene file holds one YAML document; a second one starts here");
    else if (!c->failed && (!y->diag || !y->fyp))
        snprintf(c->err, c->errlen, "%s: out of memory", c->path), rc = ST_NOMEM; /* libfyaml's set-up */
    else if (!c->failed)
        snprintf(c->err, c->errlen, "%s: not a valid YAML file", c->path);
    if (extra) fy_parse_document_destroy(y->fyp, extra);
    yaml_close(y);
    return rc;
}

struct scene_yaml_doc {
    scene_yaml y;
};

int scene_yaml_document(const char *text, size_t len, const char *name, scene_yaml_doc **out, struct fy_document **doc,
                        char *err, size_t errlen)
{
    *out = NULL;
    *doc = NULL;
    parse_ctx c = {name ? name : "<string>", err, errlen, false, false};
    scene_yaml_doc *d = calloc(1, sizeof *d);
    if (!d) {
        snprintf(err, errlen, "%s: out of memory", c.path);
        return ST_NOMEM;
    }
    int rc = yaml_open(&c, text, len, &d->y);
    if (rc != 0) {
        free(d);
        return rc;
    }
    *out = d;
    *doc = d->y.doc;
    return 0;
}

void scene_yaml_document_free(scene_yaml_doc *d)
{
    if (!d) return;
    yaml_close(&d->y);
    free(d);
}

int scene_load_string(const char *text, size_t len, const char *name, scene *s, char *err, size_t errlen)
{
    if (!name) name = "<string>";
    parse_ctx c = {name, err, errlen, false, false};
    scene_defaults(s);
    if (scene_check_bytes(name, text, len, err, errlen) != 0) return ST_INPUT;
    scene_yaml y;
    int rc = yaml_open(&c, text, len, &y);
    if (rc != 0) return rc;
    struct fy_node *root = y.doc ? fy_document_root(y.doc) : NULL;
    top_user u = {.s = s};
    /* no document, or an empty one: a scene of defaults */
    bool ok = root ? walk_map(&c, root, "scene", (scene_pos){1, 1}, top_keys, top_pair, &u) : true;
    if (ok) ok = finish_scene(&c, s, u.rack.spot_given);
    yaml_close(&y);
    return load_result(&c, s, ok, name, err, errlen);
}

/* ---- a base scene with keys set in it (breakshot-study's per-job overrides) -------------------
 *
 * A study runs thousands of jobs of one base scene, each with a few dotted keys set. Parsing the
 * base's YAML once per job costs more than a short simulation, so scene_base keeps the base as
 * the walk of its document leaves it (every key read and checked, no rack expanded, no preset
 * applied, no whole-scene check made), and scene_base_apply copies it, reads each job value
 * through the same per-key function the walk uses (camera_pair, shot_pair, ...: the same checks,
 * the same messages), then runs the steps scene_load_string runs after the walk (the camera's
 * own checks, the rack, the preset, check_scene). The result is the scene the parser makes of
 * the base with those values written in: every per-key handler sets its own fields only, and
 * the steps that need several keys run after all of them, as after the walk. */

#include <pthread.h>

struct scene_base {
    scene raw;                                  /* the base as walked (no path) */
    bool shutter_given, fps_given, angle_given, curve_given;
    scene_pos shutter_pos, angle_pos, curve_pos;
    bool spot_given;
    int nlisted;                                /* balls listed in `balls:` (before the rack's) */
    int at_len[SCENE_MAX_BALLS];                /* numbers in the listed ball's `at:`; 0: keyframes */
};

typedef struct {
    scene_base *b;
    top_user top;
} base_user;

static bool base_pair(parse_ctx *c, int key, field f, void *user)
{
    base_user *u = user;
    scene_base *b = u->b;
    if (key == 0) { /* the camera, without the checks that need the job's values too */
        camera_user cu = {.cam = &b->raw.camera};
        b->raw.camera.pos = f.pos;
        if (!walk_map(c, f.node, "camera", f.pos, camera_keys, camera_pair, &cu)) return false;
        b->shutter_given = cu.shutter_given, b->fps_given = cu.fps_given;
        b->angle_given = cu.angle_given, b->curve_given = cu.curve_given;
        b->shutter_pos = cu.shutter_pos, b->angle_pos = cu.angle_pos, b->curve_pos = cu.curve_pos;
        return true;
    }
    if (!top_pair(c, key, f, &u->top)) return false;
    if (key == 8) {
        void *it = NULL;
        struct fy_node *bn;
        int i = 0;
        while ((bn = fy_node_sequence_iterate(f.node, &it)) != NULL && i < SCENE_MAX_BALLS) {
            struct fy_node *at = fy_node_mapping_lookup_by_string(bn, "at", FY_NT);
            b->at_len[i++] = at && fy_node_get_type(at) == FYNT_SEQUENCE ? fy_node_sequence_item_count(at) : 0;
        }
        b->nlisted = b->raw.nballs;
    }
    return true;
}

void scene_base_free(scene_base *b)
{
    if (!b) return;
    scene_free(&b->raw);
    free(b);
}

int scene_base_load(const char *text, size_t len, const char *name, scene_base **out, char *err, size_t errlen)
{
    *out = NULL;
    if (!name) name = "<string>";
    /* a bad base is refused as scene_load_string refuses it, with its message: the loader checks
     * the camera's axes when its section ends, the base's walk only when the keys are applied,
     * so the base's own walk could name a later error first */
    scene whole;
    int lrc = scene_load_string(text, len, name, &whole, err, errlen);
    if (lrc != 0) return lrc;
    scene_free(&whole);
    scene_base *b = calloc(1, sizeof *b);
    if (!b) {
        snprintf(err, errlen, "%s: out of memory", name);
        return ST_NOMEM;
    }
    scene_defaults(&b->raw);
    parse_ctx c = {name, err, errlen, false, false};
    scene_yaml y;
    int yrc = yaml_open(&c, text, len, &y);
    if (yrc != 0) {
        scene_base_free(b);
        return yrc;
    }
    struct fy_node *root = y.doc ? fy_document_root(y.doc) : NULL;
    bool ok = true;
    if (root) {
        base_user u = {.b = b, .top = {.s = &b->raw}};
        ok = walk_map(&c, root, "scene", (scene_pos){1, 1}, top_keys, base_pair, &u);
        b->spot_given = u.top.rack.spot_given;
        if (!ok && !c.failed) snprintf(err, errlen, "%s: %s", name, c.nomem ? "out of memory" : "could not be read");
    }
    yaml_close(&y);
    if (!ok) {
        int rc = c.nomem ? ST_NOMEM : ST_INPUT;
        scene_base_free(b);
        return rc;
    }
    /* the base alone must load as scene_load_string loads it */
    scene s;
    int rc = scene_base_apply(b, 0, NULL, NULL, name, &s, err, errlen);
    if (rc != 0) {
        scene_base_free(b);
        return rc;
    }
    scene_free(&s);
    *out = b;
    return 0;
}

/* What a dotted key is to scene_base_apply. */
typedef struct {
    int section;  /* index in top_keys: 0 camera, 3 table, 4 physics, 5 rack, 6 shot, 7 sim, 8 balls */
    int sub;      /* camera: 12 rolling_shutter.KEY, 14 sensor.KEY, else -1 */
    int key;      /* index in the (sub)section's key list */
    int ball;     /* balls: the listed ball */
    int comp;     /* balls.N.at.K: K, else -1 */
} base_key;

static int key_index(const char *const *keys, const char *k, size_t len)
{
    for (int i = 0; keys[i]; i++)
        if (strlen(keys[i]) == len && memcmp(keys[i], k, len) == 0) return i;
    return -1;
}

/* A whole number of at most 4 digits, or -1. */
static int small_index(const char *k, size_t len)
{
    if (len < 1 || len > 4) return -1;
    int v = 0;
    for (size_t i = 0; i < len; i++) {
        if (k[i] < '0' || k[i] > '9') return -1;
        v = 10 * v + (k[i] - '0');
    }
    return v;
}

static bool base_resolve(const scene_base *b, const char *key, base_key *k)
{
    const char *part[5];
    size_t plen[5];
    int n = 0;
    for (const char *p = key;; n++) {
        if (n == 4) return false;
        const char *dot = strchr(p, '.');
        part[n] = p;
        plen[n] = dot ? (size_t)(dot - p) : strlen(p);
        if (!dot) {
            n++;
            break;
        }
        p = dot + 1;
    }
    *k = (base_key){.section = key_index(top_keys, part[0], plen[0]), .sub = -1, .key = -1, .ball = -1, .comp = -1};
    if (n < 2) return false;
    switch (k->section) {
    case 0:
        k->key = key_index(camera_keys, part[1], plen[1]);
        if (k->key == 12 || k->key == 14) {
            if (n != 3) return false;
            k->sub = k->key;
            k->key = key_index(k->sub == 12 ? rolling_keys : sensor_keys, part[2], plen[2]);
            return k->key >= 0;
        }
        return n == 2 && k->key >= 0 && k->key != 11; /* shutter_curve: a mapping or a list of points */
    case 3: /* corner_hole, side_hole: mappings */
        k->key = key_index(table_keys, part[1], plen[1]);
        return n == 2 && k->key >= 0 && k->key != 15 && k->key != 16;
    case 4: k->key = key_index(physics_keys, part[1], plen[1]); return n == 2 && k->key >= 0;
    case 5: k->key = key_index(rack_keys, part[1], plen[1]); return n == 2 && k->key >= 0;
    case 6: /* shot.cue: a mapping */
        k->key = key_index(shot_keys, part[1], plen[1]);
        return n == 2 && k->key >= 0 && k->key != 7;
    case 7: k->key = key_index(sim_keys, part[1], plen[1]); return n == 2 && k->key >= 0;
    case 8:
        /* balls.N.radius, balls.N.at, balls.N.at.K of a ball placed with `at:` */
        k->ball = small_index(part[1], plen[1]);
        if (k->ball < 0 || k->ball >= b->nlisted || b->at_len[k->ball] == 0 || n < 3) return false;
        k->key = key_index(ball_keys, part[2], plen[2]);
        if (k->key == 1) return n == 3;
        if (k->key != 2) return false;
        if (n == 3) return true;
        k->comp = small_index(part[3], plen[3]);
        return k->comp >= 0 && k->comp < b->at_len[k->ball];
    }
    return false;
}

/* A plain scalar the YAML parser reads as the same text it is: a word or a number. */
static bool plain_word(const char *v, size_t len)
{
    if (len == 0) return false;
    if ((v[0] == '-' || v[0] == '+') && !(len > 1 && ((v[1] >= '0' && v[1] <= '9') || v[1] == '.'))) return false;
    for (size_t i = 0; i < len; i++) {
        char ch = v[i];
        if (!((ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || ch == '_' ||
              ch == '.' || ch == '+' || ch == '-'))
            return false;
    }
    return true;
}

/* A value's form: 1 a plain word or number, 2 a flow list of them ("[a, b, c]"), 0 anything else
 * (the caller then writes it into the YAML). With doc, a list's node is made (NULL for memory);
 * a word or number needs none (the field holds its text). */
static int base_value(const char *v, struct fy_document *doc, struct fy_node **node)
{
    size_t len = strlen(v);
    if (plain_word(v, len)) return 1;
    if (len < 2 || v[0] != '[' || v[len - 1] != ']') return 0;
    struct fy_node *seq = doc ? fy_node_create_sequence(doc) : NULL;
    int form = 2;
    const char *p = v + 1, *end = v + len - 1;
    if (doc && !seq) goto out;
    while (p < end && *p == ' ') p++;
    while (p < end) {
        const char *q = p;
        while (q < end && *q != ',' && *q != ' ') q++;
        if (!plain_word(p, (size_t)(q - p))) {
            form = 0;
            goto out;
        }
        if (doc) {
            struct fy_node *item = fy_node_create_scalar_copy(doc, p, (size_t)(q - p));
            if (!item || fy_node_sequence_append(seq, item)) {
                fy_node_free(item);
                fy_node_free(seq);
                seq = NULL;
                goto out;
            }
        }
        while (q < end && *q == ' ') q++;
        if (q < end) {
            if (*q != ',') {
                form = 0;
                goto out;
            }
            q++;
            while (q < end && *q == ' ') q++;
            if (q == end) { /* a trailing comma */
                form = 0;
                goto out;
            }
        }
        p = q;
    }
out:
    if (form == 0 && seq) {
        fy_node_free(seq);
        seq = NULL;
    }
    if (doc) *node = seq;
    return form;
}

/* The document a thread makes the values' nodes in: made once per thread (making one costs more
 * than reading a value), each value's node freed after use, the document freed with the thread. */
static pthread_key_t base_doc_key;
static pthread_once_t base_doc_once = PTHREAD_ONCE_INIT;
static bool base_doc_key_made;

static void base_doc_destroy(void *doc) { fy_document_destroy(doc); }
static void base_doc_make_key(void) { base_doc_key_made = pthread_key_create(&base_doc_key, base_doc_destroy) == 0; }

static struct fy_document *base_doc(void)
{
    pthread_once(&base_doc_once, base_doc_make_key);
    if (!base_doc_key_made) return NULL;
    struct fy_document *doc = pthread_getspecific(base_doc_key);
    if (!doc) {
        doc = fy_document_create(NULL);
        if (doc && pthread_setspecific(base_doc_key, doc) != 0) {
            fy_document_destroy(doc);
            doc = NULL;
        }
    }
    return doc;
}

int scene_base_can_set(const scene_base *b, const char *key, const char *value)
{
    base_key k;
    return base_resolve(b, key, &k) && base_value(value, NULL, NULL) != 0;
}

/* The centre of a listed ball as its `at:` gave it, while a job's values change it. */
typedef struct {
    double v[3];
    int n;         /* 2 or 3 numbers */
    bool touched;
} base_centre;

static bool base_set(parse_ctx *c, const base_key *k, struct fy_node *v, const char *text, scene *s, camera_user *cu,
                     rack_user *ru, base_centre *at)
{
    char name[96];
    field f = {v, name, node_pos(v, (scene_pos){1, 1}), v ? NULL : text, v ? 0 : strlen(text)};
    switch (k->section) {
    case 0:
        if (k->sub == 12) {
            snprintf(name, sizeof name, "camera.rolling_shutter.%s", rolling_keys[k->key]);
            return rolling_pair(c, k->key, f, &s->camera.rolling);
        }
        if (k->sub == 14) {
            snprintf(name, sizeof name, "camera.sensor.%s", sensor_keys[k->key]);
            s->camera.sensor.enabled = 1;
            return sensor_pair(c, k->key, f, &s->camera.sensor);
        }
        snprintf(name, sizeof name, "camera.%s", camera_keys[k->key]);
        return camera_pair(c, k->key, f, cu);
    case 3: snprintf(name, sizeof name, "table.%s", table_keys[k->key]); return table_pair(c, k->key, f, &s->table);
    case 4:
        snprintf(name, sizeof name, "physics.%s", physics_keys[k->key]);
        return physics_pair(c, k->key, f, &s->physics);
    case 5: snprintf(name, sizeof name, "rack.%s", rack_keys[k->key]); return rack_pair(c, k->key, f, ru);
    case 6:
        snprintf(name, sizeof name, "shot.%s", shot_keys[k->key]);
        s->shot.present = 1;
        return shot_pair(c, k->key, f, &s->shot);
    case 7: snprintf(name, sizeof name, "sim.%s", sim_keys[k->key]); return sim_pair(c, k->key, f, &s->sim);
    case 8: {
        scene_ball *ball = &s->balls[k->ball];
        base_centre *bc = &at[k->ball];
        bc->touched = true;
        if (k->key == 1) {
            snprintf(name, sizeof name, "ball.radius");
            return get_range(c, f, &ball->radius, SCENE_MIN_RADIUS, SCENE_MAX_RADIUS, "m");
        }
        snprintf(name, sizeof name, "ball.at");
        if (k->comp >= 0) return parse_field(c, f, &bc->v[k->comp]);
        centre ce;
        if (!get_centre(c, f, &ce)) return false;
        bc->v[0] = ce.p.x, bc->v[1] = ce.p.y, bc->v[2] = ce.p.z;
        bc->n = ce.has_z ? 3 : 2;
        return true;
    }
    }
    return false;
}

/* A key a base cannot set because some part of it is no scene key at all (a typo): the parser's
 * message for it, "unknown key 'sped' in shot (known: ...)", into err; false for a key whose
 * names are all known (a key the base cannot set for another reason). */
static bool base_unknown_key(const char *name, const char *key, char *err, size_t errlen)
{
    static const char *const *const by_section[] = {camera_keys, NULL, NULL, table_keys, physics_keys,
                                                   rack_keys,   shot_keys, sim_keys, NULL};
    const char *const *keys = top_keys;
    char section[64] = "scene";
    for (int depth = 0; keys; depth++) {
        const char *dot = strchr(key, '.');
        size_t len = dot ? (size_t)(dot - key) : strlen(key);
        int idx = key_index(keys, key, len);
        if (idx < 0) {
            char list[400] = "";
            for (int i = 0; keys[i]; i++) {
                strncat(list, i ? ", " : "", sizeof list - strlen(list) - 1);
                strncat(list, keys[i], sizeof list - strlen(list) - 1);
            }
            snprintf(err, errlen, "%s: unknown key '%.*s' in %s (known: %s)", name, (int)(len < 60 ? len : 60), key,
                     section, list);
            return true;
        }
        if (!dot) return false;
        const char *const *next = NULL;
        if (depth == 0 && (size_t)idx < sizeof by_section / sizeof by_section[0]) next = by_section[idx];
        if (depth == 1 && keys == camera_keys)
            next = !strcmp(keys[idx], "rolling_shutter") ? rolling_keys : !strcmp(keys[idx], "sensor") ? sensor_keys : NULL;
        char sub[64];
        snprintf(sub, sizeof sub, "%s%s%s", depth ? section : "", depth ? "." : "", keys[idx]);
        if (depth == 0 && keys[idx] == top_keys[8]) { /* balls.N.KEY */
            const char *d2 = strchr(dot + 1, '.');
            if (!d2 || small_index(dot + 1, (size_t)(d2 - dot - 1)) < 0) return false;
            snprintf(sub, sizeof sub, "balls.%.*s", (int)(d2 - dot - 1), dot + 1);
            dot = d2;
            next = ball_keys;
        }
        memcpy(section, sub, sizeof section);
        keys = next;
        key = dot + 1;
    }
    return false;
}

int scene_base_apply(const scene_base *b, int n, const char *const *keys, const char *const *values, const char *name,
                     scene *s, char *err, size_t errlen)
{
    if (!name) name = "<string>";
    parse_ctx c = {name, err, errlen, false, false};
    *s = b->raw;
    s->path = NULL;
    int ncopied = 0;
    bool ok = true;
    for (; ncopied < s->nballs && ok; ncopied++) {
        const scene_ball *from = &b->raw.balls[ncopied];
        scene_key *keys_copy = malloc((size_t)from->nkeys * sizeof *keys_copy);
        if (!keys_copy) {
            c.nomem = true;
            ok = false;
            break;
        }
        memcpy(keys_copy, from->keys, (size_t)from->nkeys * sizeof *keys_copy);
        s->balls[ncopied].keys = keys_copy;
    }
    if (!ok) s->nballs = ncopied; /* free what was copied */
    camera_user cu = {.cam = &s->camera, .shutter_given = b->shutter_given, .fps_given = b->fps_given,
                      .angle_given = b->angle_given, .curve_given = b->curve_given, .shutter_pos = b->shutter_pos,
                      .angle_pos = b->angle_pos, .curve_pos = b->curve_pos};
    rack_user ru = {.rack = &s->rack, .spot_given = b->spot_given};
    base_centre at[SCENE_MAX_BALLS];
    for (int i = 0; i < b->nlisted; i++) {
        const scene_key *k0 = &b->raw.balls[i].keys[0];
        at[i] = (base_centre){{k0->p.x, k0->p.y, k0->p.z}, b->at_len[i], false};
    }
    struct fy_document *doc = ok && n > 0 ? base_doc() : NULL;
    if (ok && n > 0 && !doc) c.nomem = true, ok = false;
    bool unsupported = false;
    for (int i = 0; i < n && ok; i++) {
        base_key k;
        struct fy_node *v = NULL;
        int form = base_resolve(b, keys[i], &k) ? base_value(values[i], doc, &v) : 0;
        if (!form) {
            if (base_unknown_key(name, keys[i], err, errlen)) { /* a typo: bad input, as in the YAML */
                c.failed = true;
                ok = false;
                break;
            }
            snprintf(err, errlen, "%s: %s: not a key and value that a base scene sets (a scene key of docs/scene-format.md, "
                     "a word, a number or a flow list of them); give it in the YAML", name, keys[i]);
            c.failed = true;
            unsupported = true;
            ok = false;
            break;
        }
        if (form == 2 && !v) {
            c.nomem = true;
            ok = false;
            break;
        }
        ok = base_set(&c, &k, v, values[i], s, &cu, &ru, at);
        fy_node_free(v);
    }
    /* the listed balls' centres, as parse_ball makes them: z = radius when `at:` gave x, y */
    for (int i = 0; i < b->nlisted && ok; i++) {
        if (!at[i].touched) continue;
        field f = {NULL, "ball.at", s->balls[i].pos, NULL, 0};
        if (!check_coords(&c, f, at[i].v, at[i].n, SCENE_MAX_COORD, "m")) {
            ok = false;
            break;
        }
        s->balls[i].keys[0].p = v3(at[i].v[0], at[i].v[1], at[i].n == 3 ? at[i].v[2] : s->balls[i].radius);
    }
    /* what the walk and scene_load_string check after the keys */
    if (ok) ok = camera_check(&c, &cu);
    if (ok && s->camera.preset == SCENE_PRESET_NONE) ok = camera_axes_ok(&c, &s->camera);
    if (ok) ok = finish_scene(&c, s, ru.spot_given);
    int rc = load_result(&c, s, ok, name, err, errlen);
    return rc == ST_INPUT && unsupported ? ST_UNSUPPORTED : rc;
}
