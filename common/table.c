/* table.c — table geometry and rack layouts (see table.h).
 *
 * Pockets are built in one local frame and mirrored: a corner pocket at (sx·L/2, sy·W/2) and a side
 * pocket at (0, sy·W/2), sx, sy = ±1. For the corner pocket at (+, +) the points are
 *   J1 = (L/2 − s, W/2) on the long rail and J2 = (L/2, W/2 − s) on the end rail, s = mouth / √2,
 * so |J1 − J2| = mouth. The jaw from J1 leaves the nose line at the cut angle α measured through the
 * cushion from the nose direction back towards the table (−x), i.e. along (−cos α, sin α): α = 135°
 * would be parallel to the pocket axis, WPA's 142° makes the throat narrow behind the mouth. The
 * jaw from J2 is its mirror image about the diagonal. Side pockets likewise with β = 104°.
 *
 * The drop circle of a pocket (table.h): with u the axis (unit normal of the mouth line, away from
 * the table), M the middle of the mouth, x_b the depth (B − M)·u of the jaws' back ends B and w_b
 * their distance from the axis, the circle touches the axis at depth D = shelf and passes through
 * both B: radius ρ = ((x_b − D)² + w_b²) / (2 (x_b − D)), centre M + (D + ρ) u. It needs D < x_b
 * (the drop edge in front of the back of the throat); the chord between the two B is then inside
 * the disc, so the throat is closed.
 *
 * Every value is a closed-form function of the scene_table fields, so the geometry is the same
 * bit for bit wherever it is built.
 */
#include "table.h"

#include "rng.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>

void table_defaults(scene_table *t)
{
    /* docs/scene-format.md; WPA equipment specifications (docs/physics.md) */
    *t = (scene_table){
        .kind = SCENE_TABLE_POOL,
        .length = 2.54,
        .width = 1.27,
        /* mouths and holes: D. G. Alciatore, TP 3.6 (corner) and TP 3.5 (side), "Effective target
         * sizes for slow shots into a corner / side pocket": corner mouth 4.5875 in, hole radius
         * 2.75 in starting 1.125 in behind the mouth line; side mouth 5.0625 in, hole radius 3 in
         * starting 0.1875 in behind it (within WPA's corner 4.5-4.625 in, side 5-5.125 in) */
        .corner_mouth = 4.5875 * 0.0254,
        .side_mouth = 5.0625 * 0.0254,
        .corner_angle = 142.0 * DEG,
        .side_angle = 104.0 * DEG,
        /* Shelf depths (the holes' setbacks), mouth line to the slate's hole: TP 3.6 / 3.5, within
         * the Billiard Congress of America's ranges (corner 1 5/8-1 7/8 in: 1.125 in is shallower;
         * side 0-3/8 in; WPA corner 1-2 1/4 in). */
        .corner_shelf = 1.125 * 0.0254,
        .side_shelf = 0.1875 * 0.0254,
        .corner_hole = 2.75 * 0.0254,
        .side_hole = 3.0 * 0.0254,
        .cushion_height = 0.635 * 2.0 * SCENE_BALL_RADIUS,
        .cushion_width = 0.05,
        .rail_width = 0.10,
        .pocket_depth = 0.10,
        .cloth_color = {0.03, 0.25, 0.09},
        .rail_color = {0.22, 0.08, 0.03},
    };
}

static vec3 bed(double x, double y) { return v3(x, y, 0.0); }

static void add_segment(table_geometry *g, vec3 a, vec3 b, vec3 inside_point, table_segment_kind kind, int pocket)
{
    table_segment *s = &g->segments[g->nsegments++];
    s->a = a;
    s->b = b;
    vec3 d = v3_sub(b, a);
    s->len = v3_len(d);
    s->t = v3_scale(d, 1.0 / s->len);
    s->n = v3(-s->t.y, s->t.x, 0.0);
    if (v3_dot(v3_sub(inside_point, a), s->n) < 0.0) s->n = v3_scale(s->n, -1.0);
    s->kind = kind;
    s->pocket = pocket;
}

static int finite_pos(double x) { return isfinite(x) && x > 0.0; }

/* The mouth, axis, throat and drop circle of pocket p, whose jaws are built (see the top): the hole of
 * radius `hole` whose nearest point lies `shelf` behind the middle of the mouth on the axis. */
static int drop_circle(table_geometry *g, table_pocket *p, double shelf, double hole, char *err, size_t errlen)
{
    p->mouth_mid = v3_lerp(p->point_a, p->point_b, 0.5);
    vec3 d = v3_sub(p->point_b, p->point_a);
    vec3 u = v3_scale(v3(-d.y, d.x, 0.0), 1.0 / v3_len(d));
    if (v3_dot(u, p->mouth_mid) < 0.0) u = v3_scale(u, -1.0); /* away from the table's centre */
    p->axis = u;
    p->back_a = g->segments[p->jaw_a].b;
    p->back_b = g->segments[p->jaw_b].b;
    vec3 mb = v3_sub(p->back_a, p->mouth_mid);
    double xb = v3_dot(mb, u);
    double wb = v3_len(v3_sub(mb, v3_scale(u, xb)));
    p->throat = xb;
    p->shelf = shelf;
    if (!(shelf < xb)) {
        snprintf(err, errlen, "table: the %s shelf (%.4g m) must end in front of the jaws' back ends, %.4g m behind the mouth",
                 p->corner ? "corner" : "side", shelf, xb);
        return -1;
    }
    /* the hole must take in both jaws' back ends (strictly), or the throat would open onto the slate
     * behind the jaws: at depth x_b its half width sqrt(ρ² − (D + ρ − x_b)²) must exceed w_b */
    double h = xb - shelf, need = (h * h + wb * wb) / (2.0 * h);
    if (!(hole > need)) {
        snprintf(err, errlen,
                 "table: the %s hole (radius %.4g m, %.4g m behind the mouth) must reach the jaws' back ends: a radius "
                 "above %.4g m",
                 p->corner ? "corner" : "side", hole, shelf, need);
        return -1;
    }
    p->radius = hole;
    p->centre = v3_add(p->mouth_mid, v3_scale(u, shelf + p->radius));
    return 0;
}

int table_build(const scene_table *t, table_geometry *g, char *err, size_t errlen)
{
    *g = (table_geometry){0};
    g->kind = t->kind;
    if (!finite_pos(t->length) || !finite_pos(t->width)) {
        snprintf(err, errlen, "table: length and width must be positive and finite");
        return -1;
    }
    g->half_length = 0.5 * t->length;
    g->half_width = 0.5 * t->width;
    g->cushion_height = t->cushion_height;
    g->cushion_top = t->cushion_height * 1.15;
    g->rail_top = g->cushion_top + 0.004;
    g->bed_half_length = g->half_length + t->cushion_width;
    g->bed_half_width = g->half_width + t->cushion_width;
    if (t->kind == SCENE_TABLE_CLOTH) return 0;
    if (t->kind != SCENE_TABLE_POOL) {
        snprintf(err, errlen, "table: unknown kind %d", (int)t->kind);
        return -1;
    }
    if (!finite_pos(t->corner_mouth) || !finite_pos(t->side_mouth) || !finite_pos(t->cushion_width) ||
        !finite_pos(t->cushion_height)) {
        snprintf(err, errlen, "table: pocket mouths and cushion sizes must be positive and finite");
        return -1;
    }
    if (!(t->corner_angle > 90.0 * DEG && t->corner_angle < 180.0 * DEG) ||
        !(t->side_angle > 90.0 * DEG && t->side_angle < 180.0 * DEG)) {
        snprintf(err, errlen, "table: pocket cut angles must lie strictly between 90 and 180 degrees");
        return -1;
    }
    double L2 = g->half_length, W2 = g->half_width;
    double s = t->corner_mouth / sqrt(2.0); /* distance of the corner points from the nose corner */
    double w2 = 0.5 * t->side_mouth;
    if (!(t->corner_shelf >= 0.0 && t->corner_shelf <= TABLE_SHELF_MAX) ||
        !(t->side_shelf >= 0.0 && t->side_shelf <= TABLE_SHELF_MAX)) {
        snprintf(err, errlen, "table: pocket shelves must lie in [0, %.4g] m", TABLE_SHELF_MAX);
        return -1;
    }
    if (!(t->corner_hole > 0.0 && t->corner_hole <= TABLE_HOLE_MAX) ||
        !(t->side_hole > 0.0 && t->side_hole <= TABLE_HOLE_MAX)) {
        snprintf(err, errlen, "table: pocket hole radii must lie in (0, %.4g] m", TABLE_HOLE_MAX);
        return -1;
    }
    if (s >= W2 || s + w2 >= L2) {
        snprintf(err, errlen, "table: pockets (corner mouth %.4g m, side mouth %.4g m) do not fit a %.4g x %.4g m bed",
                 t->corner_mouth, t->side_mouth, t->length, t->width);
        return -1;
    }
    vec3 origin = bed(0.0, 0.0);

    /* Rails: bottom (-y) left and right, top (+y) left and right, ends -x and +x. */
    add_segment(g, bed(-L2 + s, -W2), bed(-w2, -W2), origin, TABLE_SEG_RAIL, -1);
    add_segment(g, bed(w2, -W2), bed(L2 - s, -W2), origin, TABLE_SEG_RAIL, -1);
    add_segment(g, bed(-L2 + s, W2), bed(-w2, W2), origin, TABLE_SEG_RAIL, -1);
    add_segment(g, bed(w2, W2), bed(L2 - s, W2), origin, TABLE_SEG_RAIL, -1);
    add_segment(g, bed(-L2, -W2 + s), bed(-L2, W2 - s), origin, TABLE_SEG_RAIL, -1);
    add_segment(g, bed(L2, -W2 + s), bed(L2, W2 - s), origin, TABLE_SEG_RAIL, -1);

    double ca = cos(t->corner_angle), sa = sin(t->corner_angle);
    double cb = cos(t->side_angle), sb = sin(t->side_angle);
    double cw = t->cushion_width;
    for (int iy = 0; iy < 2; iy++) {
        double sy = iy ? 1.0 : -1.0;
        for (int ix = 0; ix < 3; ix++) {
            table_pocket *p = &g->pockets[g->npockets];
            int k = g->npockets++;
            if (ix == 1) { /* side pocket at (0, sy W/2) */
                vec3 ja = bed(-w2, sy * W2), jb = bed(w2, sy * W2);
                double len = cw / sb;
                vec3 da = bed(-cb * len, sy * sb * len); /* (−cos β, sin β) mirrored in y */
                vec3 db = bed(cb * len, sy * sb * len);
                vec3 mid = bed(0.0, sy * W2);
                add_segment(g, ja, v3_add(ja, da), mid, TABLE_SEG_JAW, k);
                add_segment(g, jb, v3_add(jb, db), mid, TABLE_SEG_JAW, k);
                p->corner = 0;
                p->point_a = ja;
                p->point_b = jb;
            } else { /* corner pocket at (sx L/2, sy W/2) */
                double sx = ix ? 1.0 : -1.0;
                vec3 j1 = bed(sx * (L2 - s), sy * W2); /* on the long rail */
                vec3 j2 = bed(sx * L2, sy * (W2 - s)); /* on the end rail */
                double len = cw / sa;
                vec3 d1 = bed(sx * -ca * len, sy * sa * len);
                vec3 d2 = bed(sx * sa * len, sy * -ca * len);
                vec3 mid = v3_lerp(j1, j2, 0.5);
                add_segment(g, j1, v3_add(j1, d1), mid, TABLE_SEG_JAW, k);
                add_segment(g, j2, v3_add(j2, d2), mid, TABLE_SEG_JAW, k);
                p->corner = 1;
                p->point_a = j1;
                p->point_b = j2;
            }
            g->vertices[g->nvertices++] = (table_vertex){p->point_a, k};
            g->vertices[g->nvertices++] = (table_vertex){p->point_b, k};
            p->jaw_a = g->nsegments - 2;
            p->jaw_b = g->nsegments - 1;
            if (drop_circle(g, p, p->corner ? t->corner_shelf : t->side_shelf, p->corner ? t->corner_hole : t->side_hole,
                            err, errlen) != 0)
                return -1;
        }
    }
    return 0;
}

int table_inside(const table_geometry *g, vec3 p, double margin)
{
    if (g->kind == SCENE_TABLE_CLOTH) return 1;
    return fabs(p.x) <= g->half_length + margin && fabs(p.y) <= g->half_width + margin;
}

double table_mouth_depth(const table_pocket *k, vec3 p)
{
    return k->axis.x * (p.x - k->mouth_mid.x) + k->axis.y * (p.y - k->mouth_mid.y);
}

int table_throat_at(const table_geometry *g, vec3 p, double margin)
{
    for (int k = 0; k < g->npockets; k++) {
        const table_pocket *pk = &g->pockets[k];
        double x = table_mouth_depth(pk, p);
        if (x < -margin || x > pk->throat + margin) continue;
        const table_segment *ja = &g->segments[pk->jaw_a], *jb = &g->segments[pk->jaw_b];
        if (ja->n.x * (p.x - ja->a.x) + ja->n.y * (p.y - ja->a.y) < -margin) continue;
        if (jb->n.x * (p.x - jb->a.x) + jb->n.y * (p.y - jb->a.y) < -margin) continue;
        return k;
    }
    return -1;
}

int table_in_play(const table_geometry *g, vec3 p, double margin)
{
    return table_inside(g, p, margin) || table_throat_at(g, p, margin) >= 0;
}

int table_pocket_at(const table_geometry *g, vec3 p)
{
    for (int k = 0; k < g->npockets; k++) {
        double dx = p.x - g->pockets[k].centre.x, dy = p.y - g->pockets[k].centre.y;
        if (dx * dx + dy * dy < g->pockets[k].radius * g->pockets[k].radius) return k;
    }
    return -1;
}

int table_slate_at(const table_geometry *g, vec3 p)
{
    if (g->kind != SCENE_TABLE_POOL) return 1;
    if (!(fabs(p.x) <= g->bed_half_length && fabs(p.y) <= g->bed_half_width)) return 0;
    return table_pocket_at(g, p) < 0;
}

static double uniform01(uint64_t *s) { return (double)(splitmix64_next(s) >> 11) * 0x1.0p-53; }

int table_rack_positions(const scene_table *t, const scene_rack *r, double radius, int numbers[SCENE_MAX_BALLS],
                         vec3 centres[SCENE_MAX_BALLS])
{
    (void)t;
    /* Row-major from the apex: rows of 1..5 balls (eight) or 1,2,3,2,1 (nine). */
    static const int eight[15] = {1, 9, 2, 10, 8, 3, 11, 7, 14, 4, 5, 13, 15, 6, 12};
    static const int eight_rows[5] = {1, 2, 3, 4, 5};
    static const int nine[9] = {1, 2, 3, 4, 9, 5, 6, 7, 8};
    static const int nine_rows[5] = {1, 2, 3, 2, 1};
    const int *nums, *rows;
    if (r->kind == SCENE_RACK_NONE) return 0;
    if (r->kind == SCENE_RACK_EIGHT) {
        nums = eight;
        rows = eight_rows;
    } else if (r->kind == SCENE_RACK_NINE) {
        nums = nine;
        rows = nine_rows;
    } else {
        return -1;
    }
    if (!(radius > 0.0) || !isfinite(radius)) return -1;
    double pitch = 2.0 * radius + (r->gap > 0.0 ? r->gap : 0.0); /* centre distance of neighbours */
    double row_dx = pitch * sqrt(3.0) * 0.5;
    int n = 0;
    for (int row = 0; row < 5; row++) {
        /* the widest row is the third: rows 3 and 4 of the diamond shrink again */
        int k = rows[row];
        for (int j = 0; j < k; j++) {
            double y = ((double)j - 0.5 * (double)(k - 1)) * pitch;
            numbers[n] = nums[n];
            centres[n] = v3(r->spot_x + row * row_dx, r->spot_y + y, radius);
            n++;
        }
    }
    if (r->jitter > 0.0) {
        uint64_t state = r->seed;
        double min_d2 = 4.0 * radius * radius;
        for (int i = 0; i < n; i++) {
            for (int attempt = 0; attempt < 64; attempt++) {
                double rad = r->jitter * sqrt(uniform01(&state));
                double ang = 2.0 * PI * uniform01(&state);
                vec3 c = v3(centres[i].x + rad * cos(ang), centres[i].y + rad * sin(ang), radius);
                int ok = 1;
                for (int j = 0; j < n && ok; j++) {
                    if (j == i) continue;
                    double dx = c.x - centres[j].x, dy = c.y - centres[j].y;
                    if (dx * dx + dy * dy < min_d2) ok = 0;
                }
                if (ok) {
                    centres[i] = c;
                    break;
                }
            }
        }
    }
    return n;
}
