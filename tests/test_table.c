/* test_table.c — table geometry and rack layouts against their definitions (WPA dimensions). */
#include <criterion/criterion.h>
#include <math.h>

#include "table.h"
#include "testutil.h"

#define R SCENE_BALL_RADIUS

Test(table_geometry, counts_and_nose_lines)
{
    table_geometry g = tu_table_geometry();
    cr_assert_eq(g.nsegments, 18);
    cr_assert_eq(g.nvertices, 12);
    cr_assert_eq(g.npockets, 6);
    cr_assert_float_eq(g.half_length, 1.27, 1e-15);
    cr_assert_float_eq(g.half_width, 0.635, 1e-15);
    for (int s = 0; s < 6; s++) { /* rails lie on the nose lines, normals towards the centre */
        const table_segment *sg = &g.segments[s];
        cr_assert_eq(sg->kind, TABLE_SEG_RAIL);
        int on_long = fabs(fabs(sg->a.y) - 0.635) < 1e-15 && fabs(fabs(sg->b.y) - 0.635) < 1e-15;
        int on_end = fabs(fabs(sg->a.x) - 1.27) < 1e-15 && fabs(fabs(sg->b.x) - 1.27) < 1e-15;
        cr_assert(on_long || on_end);
        cr_assert_lt(v3_dot(sg->n, sg->a), 0.0);
        cr_assert_float_eq(v3_len(sg->n), 1.0, 1e-15);
        cr_assert_float_eq(v3_dot(sg->n, sg->t), 0.0, 1e-15);
    }
}

Test(table_geometry, mouth_widths_and_cut_angles)
{
    scene_table t;
    table_defaults(&t);
    table_geometry g = tu_table_geometry();
    for (int k = 0; k < 6; k++) {
        const table_pocket *p = &g.pockets[k];
        double mouth = v3_len(v3_sub(p->point_a, p->point_b));
        cr_assert_float_eq(mouth, p->corner ? t.corner_mouth : t.side_mouth, 1e-12);
        /* the hole takes in the back ends of both jaws and touches the pocket's axis a shelf (its
         * setback) behind the middle of the mouth: its centre is on the axis, shelf + radius deep */
        cr_assert_lt(v3_len(v3_sub(p->back_a, p->centre)), p->radius);
        cr_assert_lt(v3_len(v3_sub(p->back_b, p->centre)), p->radius);
        cr_assert_float_eq(p->radius, p->corner ? t.corner_hole : t.side_hole, 0);
        vec3 mid = v3_lerp(p->point_a, p->point_b, 0.5);
        vec3 mc = v3_sub(p->centre, mid);
        cr_assert_float_eq(v3_dot(mc, v3_sub(p->point_b, p->point_a)), 0.0, 1e-12); /* on the axis */
        cr_assert_float_eq(v3_len(mc) - p->radius, p->corner ? t.corner_shelf : t.side_shelf, 1e-12);
        cr_assert_gt(v3_dot(mc, mid), 0.0); /* behind the mouth, away from the table */
    }
    /* every jaw: the angle between the jaw and the nose direction back to the table equals the cut angle */
    for (int s = 6; s < 18; s++) {
        const table_segment *sg = &g.segments[s];
        cr_assert_eq(sg->kind, TABLE_SEG_JAW);
        const table_pocket *p = &g.pockets[sg->pocket];
        vec3 back; /* along the nose, from the point away from the pocket */
        if (fabs(fabs(sg->a.y) - 0.635) < 1e-12) back = v3(sg->a.x > p->centre.x ? 1 : -1, 0, 0);
        else back = v3(0, sg->a.y > p->centre.y ? 1 : -1, 0);
        if (!p->corner) back = v3(sg->a.x > 0 ? 1 : -1, 0, 0);
        double ang = acos(v3_dot(back, sg->t));
        cr_assert_float_eq(ang, p->corner ? 142.0 * DEG : 104.0 * DEG, 1e-12, "jaw %d: %g deg", s, ang / DEG);
        /* a jaw reaches the back of the cushion */
        double depth = p->corner ? fmax(fabs(sg->b.x) - 1.27, fabs(sg->b.y) - 0.635) : fabs(sg->b.y) - 0.635;
        cr_assert_float_eq(depth, t.cushion_width, 1e-12);
        /* its normal faces the middle of the mouth */
        vec3 mid = v3_lerp(p->point_a, p->point_b, 0.5);
        cr_assert_gt(v3_dot(v3_sub(mid, sg->a), sg->n), 0.0);
    }
}

/* The default holes are Alciatore's (TP 3.6 corner: mouth 4.5875 in, hole radius 2.75 in starting
 * 1.125 in behind the mouth line; TP 3.5 side: mouth 5.0625 in, 3 in, 0.1875 in). A jaw of a pocket
 * with cut angle α leaves the nose at τ = α − 135° (corner) or α − 90° (side) from the pocket's
 * axis towards it and is cushion_width / sin α long, so its back end lies x_b = len·cos τ behind
 * the mouth and w_b = mouth/2 − len·sin τ off the axis; the smallest hole touching the axis at
 * depth D (the setback) that takes it in has radius ((x_b − D)² + w_b²) / (2 (x_b − D)): the
 * published holes are larger, so the throats close; a smaller hole is refused. */
Test(table_geometry, holes_from_the_published_pocket_geometry)
{
    const double in = 0.0254;
    scene_table t;
    table_defaults(&t);
    table_geometry g = tu_table_geometry();
    cr_assert_float_eq(t.corner_mouth, 4.5875 * in, 1e-15);
    cr_assert_float_eq(t.side_mouth, 5.0625 * in, 1e-15);
    cr_assert_float_eq(t.corner_shelf, 1.125 * in, 1e-15);
    cr_assert_float_eq(t.side_shelf, 0.1875 * in, 1e-15);
    cr_assert_float_eq(t.corner_hole, 2.75 * in, 1e-15);
    cr_assert_float_eq(t.side_hole, 3.0 * in, 1e-15);
    double need[2] = {0, 0};
    for (int k = 0; k < 6; k++) {
        const table_pocket *p = &g.pockets[k];
        double alpha = p->corner ? t.corner_angle : t.side_angle;
        double tau = alpha - (p->corner ? 135.0 : 90.0) * DEG;
        double len = t.cushion_width / sin(alpha);
        double xb = len * cos(tau), wb = 0.5 * (p->corner ? t.corner_mouth : t.side_mouth) - len * sin(tau);
        double D = p->corner ? t.corner_shelf : t.side_shelf;
        double rho = ((xb - D) * (xb - D) + wb * wb) / (2.0 * (xb - D));
        need[p->corner] = rho;
        cr_assert_float_eq(p->throat, xb, 1e-12);
        cr_assert_float_eq(p->radius, p->corner ? 2.75 * in : 3.0 * in, 0, "pocket %d", k);
        cr_assert_gt(p->radius, rho, "pocket %d: hole %g must exceed %g", k, p->radius, rho);
        cr_assert_float_eq(p->shelf, D, 0);
        /* the centre a setback plus a radius behind the middle of the mouth */
        cr_assert_float_eq(v3_dot(v3_sub(p->centre, p->mouth_mid), p->axis), D + p->radius, 1e-12);
    }
    char err[256];
    table_geometry g2;
    scene_table t2 = t;
    t2.corner_hole = 0.999 * need[1];
    cr_assert_neq(table_build(&t2, &g2, err, sizeof err), 0);
    cr_assert(strstr(err, "corner hole"), "%s", err);
    t2 = t;
    t2.side_hole = 0.999 * need[0];
    cr_assert_neq(table_build(&t2, &g2, err, sizeof err), 0);
    cr_assert(strstr(err, "side hole"), "%s", err);
    t2 = t;
    t2.side_hole = 1.001 * need[0];
    cr_assert_eq(table_build(&t2, &g2, err, sizeof err), 0, "%s", err);
}

/* A ball's centre can leave the nose rectangle only into a throat, and a throat only back or into
 * the hole: every point of the rectangle's boundary that is not on a rail segment lies in a throat,
 * the back of every throat (the chord between the jaws' back ends) lies in the drop disc, and the
 * disc lies wholly a shelf beyond the mouth line (so the table side of the mouth never drops). */
Test(table_geometry, throats_close_every_exit)
{
    table_geometry g = tu_table_geometry();
    for (int side = 0; side < 4; side++)
        for (int k = 0; k <= 2000; k++) {
            double s = k / 2000.0;
            vec3 p = side < 2 ? v3(-1.27 + 2.54 * s, side ? 0.635 : -0.635, 0) : v3(side == 2 ? -1.27 : 1.27, -0.635 + 1.27 * s, 0);
            int on_rail = 0;
            for (int r = 0; r < 6; r++) {
                const table_segment *sg = &g.segments[r];
                double along = v3_dot(v3_sub(p, sg->a), sg->t), off = fabs(v3_dot(v3_sub(p, sg->a), sg->n));
                if (off < 1e-12 && along >= -1e-12 && along <= sg->len + 1e-12) on_rail = 1;
            }
            if (!on_rail) cr_assert_geq(table_throat_at(&g, p, 1e-12), 0, "(%g, %g)", p.x, p.y);
            cr_assert(table_in_play(&g, p, 0.0));
        }
    for (int k = 0; k < 6; k++) {
        const table_pocket *p = &g.pockets[k];
        for (int j = 1; j < 100; j++) {
            vec3 q = v3_lerp(p->back_a, p->back_b, j / 100.0);
            cr_assert_eq(table_pocket_at(&g, q), k, "pocket %d: the back of the throat at (%g, %g) is on the slate", k, q.x, q.y);
        }
        for (int j = 0; j < 3600; j++) {
            double a = 2.0 * PI * j / 3600.0;
            vec3 q = v3(p->centre.x + p->radius * cos(a), p->centre.y + p->radius * sin(a), 0.0);
            cr_assert_geq(table_mouth_depth(p, q), p->shelf - 1e-12, "pocket %d", k);
        }
        /* just in front of the drop edge on the axis: on the slate, in the throat; just behind: hole */
        vec3 front = v3_add(p->mouth_mid, v3_scale(p->axis, p->shelf - 1e-6));
        vec3 back = v3_add(p->mouth_mid, v3_scale(p->axis, p->shelf + 1e-6));
        cr_assert_eq(table_pocket_at(&g, front), -1);
        cr_assert_eq(table_throat_at(&g, front, 0.0), k);
        cr_assert_eq(table_pocket_at(&g, back), k);
        /* the throat ends at the jaws: a point just outside a jaw is not in play */
        const table_segment *ja = &g.segments[p->jaw_a];
        vec3 outside = v3_sub(v3_lerp(ja->a, ja->b, 0.5), v3_scale(ja->n, 1e-6));
        cr_assert(!table_in_play(&g, outside, 0.0), "pocket %d: behind its jaw", k);
    }
}

Test(table_geometry, shelves_out_of_range_are_refused)
{
    scene_table t;
    table_geometry g;
    char err[256];
    table_defaults(&t);
    t.corner_shelf = -0.001;
    cr_assert_eq(table_build(&t, &g, err, sizeof err), -1);
    table_defaults(&t);
    t.side_shelf = NAN;
    cr_assert_eq(table_build(&t, &g, err, sizeof err), -1);
    /* a side shelf of 0.051 m would lie behind the jaws' back ends (cushion_width = 0.05 m behind the nose) */
    table_defaults(&t);
    t.side_shelf = 0.051;
    cr_assert_eq(table_build(&t, &g, err, sizeof err), -1);
    cr_assert(strstr(err, "side shelf") != NULL, "%s", err);
    t.side_shelf = 0.0; /* the drop edge at the mouth line itself */
    cr_assert_eq(table_build(&t, &g, err, sizeof err), 0, "%s", err);
}

Test(table_geometry, cloth_has_nothing_to_hit)
{
    scene_table t;
    table_defaults(&t);
    t.kind = SCENE_TABLE_CLOTH;
    table_geometry g;
    char err[256];
    cr_assert_eq(table_build(&t, &g, err, sizeof err), 0);
    cr_assert_eq(g.nsegments + g.nvertices + g.npockets, 0);
    cr_assert(table_inside(&g, v3(100, 100, 0), 0.0));
}

Test(table_geometry, bad_tables_are_refused)
{
    scene_table t;
    table_geometry g;
    char err[256];
    table_defaults(&t);
    t.length = -1;
    cr_assert_eq(table_build(&t, &g, err, sizeof err), -1);
    table_defaults(&t);
    t.side_mouth = 2.4;
    cr_assert_eq(table_build(&t, &g, err, sizeof err), -1);
    cr_assert(strstr(err, "do not fit") != NULL, "%s", err);
    table_defaults(&t);
    t.corner_angle = 80 * DEG;
    cr_assert_eq(table_build(&t, &g, err, sizeof err), -1);
    table_defaults(&t);
    t.width = NAN;
    cr_assert_eq(table_build(&t, &g, err, sizeof err), -1);
}

static int is_solid(int n) { return n >= 1 && n <= 7; }
static int is_stripe(int n) { return n >= 9 && n <= 15; }

Test(table_rack, eight_ball_triangle)
{
    scene_table t;
    table_defaults(&t);
    scene_rack r = {.kind = SCENE_RACK_EIGHT, .spot_x = 0.635, .spot_y = 0.0, .gap = 0.0};
    int num[16];
    vec3 c[16];
    cr_assert_eq(table_rack_positions(&t, &r, R, num, c), 15);
    int seen[16] = {0};
    for (int i = 0; i < 15; i++) {
        cr_assert(num[i] >= 1 && num[i] <= 15);
        seen[num[i]]++;
        cr_assert_float_eq(c[i].z, R, 0);
        cr_assert_geq(c[i].x, 0.635 - 1e-15); /* the apex points to the head end */
    }
    for (int k = 1; k <= 15; k++) cr_assert_eq(seen[k], 1);
    cr_assert_eq(num[0], 1);
    cr_assert_float_eq(c[0].x, 0.635, 0);
    cr_assert_float_eq(c[0].y, 0.0, 0);
    /* the 8 in the centre of the third row: two rows of 2R·√3/2 behind the apex, on the axis */
    cr_assert_eq(num[4], 8);
    cr_assert_float_eq(c[4].x, 0.635 + 2 * R * sqrt(3.0), 1e-12);
    cr_assert_float_eq(c[4].y, 0.0, 1e-15);
    /* back corners: one solid, one stripe */
    cr_assert((is_solid(num[10]) && is_stripe(num[14])) || (is_stripe(num[10]) && is_solid(num[14])));
    cr_assert_float_eq(fabs(c[10].y), 4 * R, 1e-12);
    /* frozen: every ball touches its neighbours, none overlaps */
    int touching = 0;
    for (int i = 0; i < 15; i++)
        for (int j = 0; j < i; j++) {
            double d = v3_len(v3_sub(c[i], c[j]));
            cr_assert_geq(d, 2 * R - 1e-12);
            if (d < 2 * R + 1e-12) touching++;
        }
    cr_assert_eq(touching, 30); /* the contact graph of a triangle of 15 */
}

Test(table_rack, nine_ball_diamond_and_gap)
{
    scene_table t;
    table_defaults(&t);
    scene_rack r = {.kind = SCENE_RACK_NINE, .spot_x = 0.6, .spot_y = 0.1, .gap = 0.001};
    int num[16];
    vec3 c[16];
    cr_assert_eq(table_rack_positions(&t, &r, R, num, c), 9);
    cr_assert_eq(num[0], 1);
    cr_assert_eq(num[4], 9);
    cr_assert_float_eq(c[4].y, 0.1, 1e-15);
    cr_assert_float_eq(c[8].x - c[0].x, 4 * (2 * R + 0.001) * sqrt(3.0) / 2, 1e-12);
    for (int i = 0; i < 9; i++)
        for (int j = 0; j < i; j++) cr_assert_geq(v3_len(v3_sub(c[i], c[j])), 2 * R + 0.001 - 1e-12);
    r.kind = (scene_rack_kind)7;
    cr_assert_eq(table_rack_positions(&t, &r, R, num, c), -1);
    r.kind = SCENE_RACK_NONE;
    cr_assert_eq(table_rack_positions(&t, &r, R, num, c), 0);
}

Test(table_rack, jitter_is_bounded_deterministic_and_never_overlaps)
{
    scene_table t;
    table_defaults(&t);
    for (int gap10 = 0; gap10 < 3; gap10++)
        for (uint64_t seed = 1; seed < 60; seed++) {
            scene_rack r0 = {.kind = SCENE_RACK_EIGHT, .spot_x = 0.635, .gap = gap10 * 0.0002};
            scene_rack r = r0;
            r.jitter = 0.0005;
            r.seed = seed;
            int n0[16], n1[16], n2[16];
            vec3 c0[16], c1[16], c2[16];
            table_rack_positions(&t, &r0, R, n0, c0);
            table_rack_positions(&t, &r, R, n1, c1);
            table_rack_positions(&t, &r, R, n2, c2);
            for (int i = 0; i < 15; i++) {
                cr_assert_leq(v3_len(v3_sub(c1[i], c0[i])), 0.0005 + 1e-15);
                cr_assert(c1[i].x == c2[i].x && c1[i].y == c2[i].y); /* same seed, same rack */
                for (int j = 0; j < i; j++) cr_assert_geq(v3_len(v3_sub(c1[i], c1[j])), 2 * R - 1e-12);
            }
        }
}
