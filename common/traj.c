/* traj.c — trajectory CSV reader and writer (format in traj.h).
 *
 * The reader is strict: the header's first nine names must match exactly, every row needs at
 * least those nine fields, numbers must parse completely and be finite, ball numbers 0..15,
 * times strictly increasing per ball, quaternions of unit length to 1e-3 (then renormalised).
 * Errors name the file, line and column of the offending field.
 */
#include "traj.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fileio.h"
#include "number.h"
#include "status.h"

static const char *const traj_columns[9] = {"ball", "t", "x", "y", "z", "qw", "qx", "qy", "qz"};

static int traj_fail(char *err, size_t errlen, const char *path, int line, int col, const char *fmt, ...)
    __attribute__((format(printf, 6, 7)));
static int traj_fail(char *err, size_t errlen, const char *path, int line, int col, const char *fmt, ...)
{
    int n = snprintf(err, errlen, "%s:%d:%d: ", path, line, col);
    if (n >= 0 && (size_t)n < errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
        va_end(ap);
    }
    return -1;
}

/* The name tables, indexed by the public numbers, which are pinned here: each constant has the
 * number its table gives it, and the numbers run 0..count-1 (a gap would leave a NULL name). */
#define TRAJ_PIN_(c, n, name)                                                                 \
    _Static_assert((c) == (n), #c " is numbered " #n " (include/breakshot/breakshot.h)");    \
    _Static_assert((n) >= 0 && (n) < TRAJ_NSTATES_OR_TYPES_, #c " lies within its table");
#define TRAJ_NAME_(c, n, name) [n] = name,
#define TRAJ_NSTATES_OR_TYPES_ TRAJ_NSTATES
TRAJ_STATES(TRAJ_PIN_)
#undef TRAJ_NSTATES_OR_TYPES_
#define TRAJ_NSTATES_OR_TYPES_ TRAJ_NEVENT_TYPES
TRAJ_EVENT_TYPES(TRAJ_PIN_)
_Static_assert(BS_STATE_UNKNOWN == -1, "BS_STATE_UNKNOWN is numbered -1 (include/breakshot/breakshot.h)");
static const char *const state_names[TRAJ_NSTATES] = {TRAJ_STATES(TRAJ_NAME_)};
static const char *const event_names[TRAJ_NEVENT_TYPES] = {TRAJ_EVENT_TYPES(TRAJ_NAME_)};

const char *traj_state_name(int state)
{
    return state >= 0 && state < TRAJ_NSTATES ? state_names[state] : TRAJ_STATE_UNKNOWN_NAME;
}

const char *traj_event_name(int type)
{
    return type >= 0 && type < TRAJ_NEVENT_TYPES ? event_names[type] : "?";
}

void traj_free(traj *t)
{
    for (int i = 0; i < t->nballs; i++) {
        free(t->balls[i].keys);
        free(t->balls[i].state);
    }
    free(t->events);
    free(t->event_states);
    memset(t, 0, sizeof *t);
}

const traj_ball *traj_find(const traj *t, int number)
{
    for (int i = 0; i < t->nballs; i++)
        if (t->balls[i].number == number) return &t->balls[i];
    return NULL;
}

int traj_copy(traj *dst, const traj *src)
{
    memset(dst, 0, sizeof *dst);
    for (int i = 0; i < src->nballs; i++) {
        const traj_ball *a = &src->balls[i];
        traj_ball *b = &dst->balls[dst->nballs++];
        *b = *a;
        b->keys = NULL;
        b->state = NULL;
        size_t n = (size_t)(a->nkeys > 0 ? a->nkeys : 1);
        b->keys = malloc(n * sizeof *b->keys);
        if (a->state) b->state = malloc(n * sizeof *b->state);
        if (!b->keys || (a->state && !b->state)) goto oom;
        memcpy(b->keys, a->keys, (size_t)a->nkeys * sizeof *b->keys);
        if (a->state) memcpy(b->state, a->state, (size_t)a->nkeys * sizeof *b->state);
    }
    if (src->nevents > 0) {
        dst->events = malloc((size_t)src->nevents * sizeof *dst->events);
        if (!dst->events) goto oom;
        memcpy(dst->events, src->events, (size_t)src->nevents * sizeof *dst->events);
        dst->nevents = src->nevents;
        if (src->event_states) {
            dst->event_states = malloc((size_t)src->nevents * sizeof *dst->event_states);
            if (!dst->event_states) goto oom;
            memcpy(dst->event_states, src->event_states, (size_t)src->nevents * sizeof *dst->event_states);
        }
    }
    return 0;
oom:
    traj_free(dst);
    return ST_NOMEM;
}

static traj_ball *traj_ball_for(traj *t, int number)
{
    for (int i = 0; i < t->nballs; i++)
        if (t->balls[i].number == number) return &t->balls[i];
    if (t->nballs >= SCENE_MAX_BALLS) return NULL;
    traj_ball *b = &t->balls[t->nballs++];
    memset(b, 0, sizeof *b);
    b->number = number;
    return b;
}

int traj_ball_push(traj_ball *b, int *cap, scene_key k, int state)
{
    if (b->nkeys == *cap) {
        int nc = *cap ? 2 * *cap : 64;
        scene_key *nk = realloc(b->keys, (size_t)nc * sizeof *nk);
        if (!nk) return ST_NOMEM;
        b->keys = nk;
        if (b->state || (b->nkeys == 0 && state != BS_STATE_UNKNOWN)) {
            int *ns = realloc(b->state, (size_t)nc * sizeof *ns);
            if (!ns) return ST_NOMEM;
            b->state = ns;
        }
        *cap = nc;
    }
    if (b->state) b->state[b->nkeys] = state;
    b->keys[b->nkeys++] = k;
    return 0;
}

/* The state named by the text s (n bytes), or -2 if it names none. */
static int state_from_name(const char *s, size_t n)
{
    for (int i = 0; i < TRAJ_NSTATES; i++)
        if (strlen(state_names[i]) == n && strncmp(s, state_names[i], n) == 0) return i;
    if (strlen(TRAJ_STATE_UNKNOWN_NAME) == n && strncmp(s, TRAJ_STATE_UNKNOWN_NAME, n) == 0) return BS_STATE_UNKNOWN;
    return -2;
}

static int traj_read_stream(FILE *fp, const char *path, traj *t, char *err, size_t errlen);

int traj_key_out_of_range(const double v[5], char *why, size_t whylen)
{
    for (int i = 1; i <= 4; i++) {
        double lim = i == 1 ? SCENE_MAX_TIME : SCENE_MAX_COORD;
        if (!(fabs(v[i]) <= lim)) {
            snprintf(why, whylen, "'%s': %.9g must lie within -%g..%g %s", traj_columns[i], v[i], lim, lim,
                     i == 1 ? "s" : "m");
            return i;
        }
    }
    return 0;
}

int traj_read(const char *path, traj *t, char *err, size_t errlen)
{
    memset(t, 0, sizeof *t);
    int fd = fileio_open_input(path, "trajectory", err, errlen);
    if (fd < 0) return fd;
    FILE *fp = fdopen(fd, "r");
    if (!fp) {
        close(fd);
        snprintf(err, errlen, "%s: out of memory", path);
        return ST_NOMEM;
    }
    int rc = traj_read_stream(fp, path, t, err, errlen);
    fclose(fp);
    return rc;
}

int traj_read_mem(const char *name, const char *data, size_t len, traj *t, char *err, size_t errlen)
{
    memset(t, 0, sizeof *t);
    if (len == 0) return traj_fail(err, errlen, name, 1, 1, "empty file: expected the header ball,t,x,y,z,qw,qx,qy,qz");
    FILE *fp = fmemopen((void *)data, len, "r");
    if (!fp) {
        snprintf(err, errlen, "%s: out of memory", name);
        return ST_NOMEM;
    }
    int rc = traj_read_stream(fp, name, t, err, errlen);
    fclose(fp);
    return rc;
}

static int traj_read_stream(FILE *fp, const char *path, traj *t, char *err, size_t errlen)
{
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    int lineno = 0, rc = 0;
    int caps[SCENE_MAX_BALLS] = {0};
    bool header = false, has_state = false;
    long nrows = 0;
    while ((len = getline(&line, &cap, fp)) >= 0) {
        lineno++;
        if (len > TRAJ_MAX_LINE + 2) {
            rc = traj_fail(err, errlen, path, lineno, TRAJ_MAX_LINE + 1, "line longer than %d characters",
                           TRAJ_MAX_LINE);
            goto done;
        }
        if (memchr(line, 0, (size_t)len)) {
            rc = traj_fail(err, errlen, path, lineno, (int)((char *)memchr(line, 0, (size_t)len) - line) + 1,
                           "NUL byte in the text");
            goto done;
        }
        while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r')) line[--len] = 0;
        if (len == 0) continue;
        if (!header) {
            char *p = line;
            for (int i = 0; i < 9; i++) {
                size_t n = strcspn(p, ",");
                if (n != strlen(traj_columns[i]) || strncmp(p, traj_columns[i], n) != 0) {
                    rc = traj_fail(err, errlen, path, lineno, (int)(p - line) + 1,
                                   "header: expected column %d to be '%s' (the columns must start with "
                                   "ball,t,x,y,z,qw,qx,qy,qz)",
                                   i + 1, traj_columns[i]);
                    goto done;
                }
                p += n;
                if (i < 8) {
                    if (*p != ',') {
                        rc = traj_fail(err, errlen, path, lineno, (int)(p - line) + 1,
                                       "header: missing column '%s'", traj_columns[i + 1]);
                        goto done;
                    }
                    p++;
                }
            }
            has_state = strncmp(p, ",state", 6) == 0 && (p[6] == 0 || p[6] == ',');
            header = true;
            continue;
        }
        double v[9];
        int cols[9];
        char *p = line;
        for (int i = 0; i < 9; i++) {
            cols[i] = (int)(p - line) + 1;
            int col = (int)(p - line) + 1;
            size_t n = strcspn(p, ",");
            if (n == 0) {
                rc = traj_fail(err, errlen, path, lineno, col, "missing value for '%s'", traj_columns[i]);
                goto done;
            }
            char save = p[n];
            p[n] = 0;
            if (isspace((unsigned char)p[0]) || isspace((unsigned char)p[n - 1])) {
                rc = traj_fail(err, errlen, path, lineno, col, "'%s': '%s' has spaces around the number",
                               traj_columns[i], p);
                goto done;
            }
            num_status ns = num_parse(p, n, &v[i]);
            if (ns != NUM_OK) {
                rc = traj_fail(err, errlen, path, lineno, col, "'%s': '%.*s%s' %s", traj_columns[i],
                               n < 60 ? (int)n : 48, p, n < 60 ? "" : "...", num_reason(ns));
                goto done;
            }
            p[n] = save;
            p += n;
            if (i < 8) {
                if (*p != ',') {
                    rc = traj_fail(err, errlen, path, lineno, (int)(p - line) + 1, "missing column '%s'",
                                   traj_columns[i + 1]);
                    goto done;
                }
                p++;
            }
        }
        if (v[0] != floor(v[0]) || v[0] < 0 || v[0] >= SCENE_MAX_BALLS) {
            rc = traj_fail(err, errlen, path, lineno, 1, "ball: expected a ball number 0-15, got %g", v[0]);
            goto done;
        }
        {
            char why[160];
            int bad = traj_key_out_of_range(v, why, sizeof why);
            if (bad) {
                rc = traj_fail(err, errlen, path, lineno, cols[bad], "%s", why);
                goto done;
            }
        }
        quat q = {v[5], v[6], v[7], v[8]};
        double qn = sqrt(q_dot(q, q));
        if (fabs(qn - 1.0) > 1e-3) {
            rc = traj_fail(err, errlen, path, lineno, cols[5], "orientation (qw,qx,qy,qz) has length %g, not 1", qn);
            goto done;
        }
        traj_ball *b = traj_ball_for(t, (int)v[0]);
        if (!b) {
            rc = traj_fail(err, errlen, path, lineno, 1, "more than %d balls", SCENE_MAX_BALLS);
            goto done;
        }
        if (b->nkeys > 0 && !(v[1] > b->keys[b->nkeys - 1].t)) {
            rc = traj_fail(err, errlen, path, lineno, cols[1],
                           "ball %d: time %.17g does not come after its previous keyframe's %.17g", b->number,
                           v[1], b->keys[b->nkeys - 1].t);
            goto done;
        }
        if (++nrows > TRAJ_MAX_KEYS) {
            rc = traj_fail(err, errlen, path, lineno, 1, "more than %ld keyframes", TRAJ_MAX_KEYS);
            goto done;
        }
        int state = BS_STATE_UNKNOWN;
        if (has_state) {
            /* p is at the end of the ninth field */
            size_t n = *p == ',' ? strcspn(p + 1, ",") : 0;
            state = *p == ',' ? state_from_name(p + 1, n) : -2;
            if (state == -2) {
                rc = traj_fail(err, errlen, path, lineno, (int)(p - line) + 2,
                               "state: expected stationary, spinning, sliding, rolling, pocketed or unknown");
                goto done;
            }
        }
        if (b->nkeys == 0) b->line = lineno;
        scene_key k = {v[1], v3(v[2], v[3], v[4]), q_normalize(q)};
        if (traj_ball_push(b, &caps[b - t->balls], k, state) != 0) {
            snprintf(err, errlen, "%s: out of memory", path);
            rc = ST_NOMEM;
            goto done;
        }
    }
    if (ferror(fp) && rc == 0) {
        /* getline fails with ENOMEM as well as on a read error */
        int nomem = errno == ENOMEM;
        snprintf(err, errlen, "%s: %s", path, nomem ? "out of memory" : "cannot read");
        rc = nomem ? ST_NOMEM : ST_INPUT;
        goto done;
    }
    if (!header) rc = traj_fail(err, errlen, path, 1, 1, "empty file: expected the header ball,t,x,y,z,qw,qx,qy,qz");
done:
    free(line);
    if (rc != 0) traj_free(t);
    return rc;
}

/* fprintf's count into *bytes; false once the file would pass TRAJ_MAX_OUTPUT_BYTES (errno EFBIG) */
static bool counted(long *bytes, int n)
{
    if (n > 0) *bytes += n;
    if (*bytes <= TRAJ_MAX_OUTPUT_BYTES) return true;
    errno = EFBIG;
    return false;
}

int traj_write_csv(FILE *fp, const traj *t)
{
    int with_state = 0;
    for (int i = 0; i < t->nballs; i++) with_state |= t->balls[i].state != NULL;
    long bytes = 0;
    counted(&bytes, fprintf(fp, "ball,t,x,y,z,qw,qx,qy,qz%s\n", with_state ? ",state" : ""));
    for (int i = 0; i < t->nballs; i++) {
        const traj_ball *b = &t->balls[i];
        for (int k = 0; k < b->nkeys; k++) {
            const scene_key *s = &b->keys[k];
            if (!counted(&bytes, fprintf(fp, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g%s%s\n", b->number, s->t,
                                         s->p.x, s->p.y, s->p.z, s->q.w, s->q.x, s->q.y, s->q.z, with_state ? "," : "",
                                         with_state ? traj_state_name(b->state ? b->state[k] : BS_STATE_UNKNOWN) : "")))
                return -1;
        }
    }
    return ferror(fp) ? -1 : 0;
}

/* Table parts by index, in table_build()'s order (common/table.h): rails, then two jaws per pocket;
 * two points per pocket; pockets (-x,-y) (0,-y) (+x,-y) (-x,+y) (0,+y) (+x,+y). The head end is -x;
 * looking from it to the foot, -y is the right. */
static const char *const part_segments[] = {
    "right-head-rail", "right-foot-rail", "left-head-rail", "left-foot-rail", "head-rail", "foot-rail",
    "corner-1-jaw-1", "corner-1-jaw-2", "side-1-jaw-1", "side-1-jaw-2", "corner-2-jaw-1", "corner-2-jaw-2",
    "corner-3-jaw-1", "corner-3-jaw-2", "side-2-jaw-1", "side-2-jaw-2", "corner-4-jaw-1", "corner-4-jaw-2"};
static const char *const part_points[] = {"corner-1-point-1", "corner-1-point-2", "side-1-point-1", "side-1-point-2",
                                          "corner-2-point-1", "corner-2-point-2", "corner-3-point-1", "corner-3-point-2",
                                          "side-2-point-1",   "side-2-point-2",   "corner-4-point-1", "corner-4-point-2"};
static const char *const part_pockets[] = {"corner-1", "side-1", "corner-2", "corner-3", "side-2", "corner-4"};

const char *traj_part_name(int type, int b)
{
    if (type == 1 && b >= 0 && b < 18) return part_segments[b];
    if (type == 2 && b >= 0 && b < 12) return part_points[b];
    if (type == 3 && b >= 0 && b < 6) return part_pockets[b];
    return "";
}

/* One ball's state columns: empty for NaN (no state). */
static int state_cols(FILE *fp, long *bytes, const double s[9])
{
    for (int c = 0; c < 9; c++) {
        int ok = isnan(s[c]) ? counted(bytes, fprintf(fp, ",")) : counted(bytes, fprintf(fp, ",%.17g", s[c]));
        if (!ok) return 0;
    }
    return 1;
}

int traj_write_events_csv(FILE *fp, const traj *t)
{
    long bytes = 0;
    static const char *const who[2] = {"a", "b"}, *const when[2] = {"before", "after"};
    static const char *const q[9] = {"x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"};
    counted(&bytes, fprintf(fp, "t,type,a,b,name"));
    for (int p = 0; p < 2; p++)
        for (int k = 0; k < 2; k++)
            for (int c = 0; c < 9; c++) counted(&bytes, fprintf(fp, ",%s_%s_%s", who[p], q[c], when[k]));
    counted(&bytes, fprintf(fp, "\n"));
    double none[9];
    for (int c = 0; c < 9; c++) none[c] = NAN;
    for (long m = 0; m < t->nevents; m++) {
        const bs_event *e = &t->events[m];
        if (!counted(&bytes, fprintf(fp, "%.17g,%s,%d,%d,%s", e->t, traj_event_name(e->type), e->a, e->b,
                                     traj_part_name(e->type, e->b))))
            return -1;
        const bs_event_state *s = t->event_states ? &t->event_states[m] : NULL;
        for (int p = 0; p < 2; p++) {
            if (!state_cols(fp, &bytes, s ? s->before[p] : none)) return -1;
            if (!state_cols(fp, &bytes, s ? s->after[p] : none)) return -1;
        }
        if (!counted(&bytes, fprintf(fp, "\n"))) return -1;
    }
    return ferror(fp) ? -1 : 0;
}

static int write_final_csv(void *ctx, int k, FILE *fp)
{
    (void)k;
    const traj *t = ctx;
    long bytes = 0;
    counted(&bytes, fprintf(fp, "ball,t,x,y,z,qw,qx,qy,qz,state\n"));
    for (int i = 0; i < t->nballs; i++) {
        const traj_ball *b = &t->balls[i];
        if (b->nkeys < 1) continue;
        const scene_key *s = &b->keys[b->nkeys - 1];
        int st = b->state ? b->state[b->nkeys - 1] : BS_STATE_UNKNOWN;
        if (!counted(&bytes, fprintf(fp, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%s\n", b->number, s->t, s->p.x,
                                     s->p.y, s->p.z, s->q.w, s->q.x, s->q.y, s->q.z, traj_state_name(st))))
            return -1;
    }
    return ferror(fp) ? -1 : 0;
}

int traj_write_final(const char *path, const traj *t, char *err, size_t errlen)
{
    const char *paths[1] = {path};
    return fileio_write_all_streams(paths, 1, write_final_csv, (void *)t, err, errlen);
}

static int write_one(void *ctx, int k, FILE *fp)
{
    return k == 0 ? traj_write_csv(fp, ctx) : traj_write_events_csv(fp, ctx);
}

int traj_write_files(const char *path, const char *events_path, const traj *t, char *err, size_t errlen)
{
    const char *paths[2] = {path, events_path};
    return fileio_write_all_streams(paths, events_path ? 2 : 1, write_one, (void *)t, err, errlen);
}

int traj_write(const char *path, const traj *t, char *err, size_t errlen)
{
    return traj_write_files(path, NULL, t, err, errlen);
}

int traj_pose_scene(const scene *s, const traj *t, const char *path, scene *out, char *err, size_t errlen)
{
    *out = *s;
    for (int i = 0; i < t->nballs; i++) {
        const traj_ball *tb = &t->balls[i];
        int bi = scene_find_ball(s, tb->number);
        if (bi < 0) {
            if (tb->line > 0)
                snprintf(err, errlen, "%s:%d:1: ball %d is not in the scene %s", path, tb->line, tb->number,
                         s->path ? s->path : "");
            else
                snprintf(err, errlen, "%s: ball %d is not in the scene %s", path, tb->number, s->path ? s->path : "");
            return ST_INPUT;
        }
        if (tb->nkeys < 1) continue;
        out->balls[bi].keys = tb->keys;
        out->balls[bi].nkeys = tb->nkeys;
    }
    return 0;
}

int traj_apply(scene *s, const traj *t, const char *path, char *err, size_t errlen)
{
    for (int i = 0; i < t->nballs; i++) {
        const traj_ball *tb = &t->balls[i];
        int bi = scene_find_ball(s, tb->number);
        if (bi < 0) {
            snprintf(err, errlen, "%s:%d:1: ball %d is not in the scene %s", path, tb->line, tb->number,
                     s->path ? s->path : "");
            return -1;
        }
        if (tb->nkeys < 1) continue;
        scene_key *keys = malloc((size_t)tb->nkeys * sizeof *keys);
        if (!keys) {
            snprintf(err, errlen, "%s: out of memory", path);
            return ST_NOMEM;
        }
        memcpy(keys, tb->keys, (size_t)tb->nkeys * sizeof *keys);
        free(s->balls[bi].keys);
        s->balls[bi].keys = keys;
        s->balls[bi].nkeys = tb->nkeys;
    }
    return 0;
}
