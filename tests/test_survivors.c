/* test_survivors.c — direct checks for what issue 22's independent mutants found unguarded: the
 * drop circle of every pocket, checked against its definition (common/table.c: it touches the
 * axis at the shelf depth, has the table's hole radius and takes in both jaws' back ends, its
 * centre on the axis), not only through the balls that fall. */
#include <criterion/criterion.h>
#include <math.h>

#include "table.h"

static double dist(vec3 a, vec3 b) { return hypot(a.x - b.x, a.y - b.y); }

Test(survivors, drop_circle_centre_from_its_definition)
{
    scene_table t;
    table_defaults(&t);
    const double shelves[2][2] = {{t.corner_shelf, t.side_shelf}, {0.0, 0.02}};
    for (int v = 0; v < 2; v++) {
        t.corner_shelf = shelves[v][0];
        t.side_shelf = shelves[v][1];
        table_geometry g;
        char err[256];
        cr_assert_eq(table_build(&t, &g, err, sizeof err), 0, "%s", err);
        cr_assert_eq(g.npockets, 6);
        for (int k = 0; k < g.npockets; k++) {
            const table_pocket *p = &g.pockets[k];
            const double shelf = p->corner ? t.corner_shelf : t.side_shelf;
            const vec3 mid = v3((p->point_a.x + p->point_b.x) / 2, (p->point_a.y + p->point_b.y) / 2, 0);
            /* the axis: unit, normal to the mouth line, away from the table's centre */
            const vec3 ab = v3(p->point_b.x - p->point_a.x, p->point_b.y - p->point_a.y, 0);
            cr_assert_float_eq(hypot(p->axis.x, p->axis.y), 1.0, 1e-12, "pocket %d", k);
            cr_assert_float_eq(p->axis.x * ab.x + p->axis.y * ab.y, 0.0, 1e-12, "pocket %d", k);
            cr_assert_gt(p->axis.x * mid.x + p->axis.y * mid.y, 0.0, "pocket %d: axis towards the table", k);
            /* the centre on the axis, shelf + radius behind the middle of the mouth */
            const vec3 mc = v3(p->centre.x - mid.x, p->centre.y - mid.y, 0);
            cr_assert_float_eq(mc.x * p->axis.y - mc.y * p->axis.x, 0.0, 1e-12, "pocket %d: centre off the axis", k);
            cr_assert_float_eq(mc.x * p->axis.x + mc.y * p->axis.y, shelf + p->radius, 1e-12, "pocket %d", k);
            /* the hole of the table's radius (TP 3.6 / 3.5), touching the axis at the shelf depth,
             * and taking in both jaws' back ends, so that the throat opens onto the hole */
            cr_assert_float_eq(p->radius, p->corner ? t.corner_hole : t.side_hole, 1e-15, "pocket %d: radius", k);
            const vec3 edge = v3(mid.x + shelf * p->axis.x, mid.y + shelf * p->axis.y, 0);
            cr_assert_float_eq(dist(p->centre, edge), p->radius, 1e-12, "pocket %d: the drop edge", k);
            cr_assert_lt(dist(p->centre, p->back_a), p->radius, "pocket %d: back end a outside the hole", k);
            cr_assert_lt(dist(p->centre, p->back_b), p->radius, "pocket %d: back end b outside the hole", k);
        }
    }
}
