/* table.h — the geometry of the table, derived from `scene_table`: shared by the physics (what a
 * ball can hit and where it falls) and the renderer (what to draw), so that both agree exactly.
 *
 * Frame: z up, the bed is the plane z = 0, the table is centred at the origin with its long axis
 * along x (head end at -x, foot end at +x). `length` x `width` is the playing surface measured
 * between the cushion noses, so the nose lines are x = ±length/2 and y = ±width/2.
 *
 * The cushion is described by its nose line (the line the rubber's nose follows, at height
 * cushion_height above the bed), split into straight segments by the six pockets:
 *   - six rail segments (two per long rail, one per end rail), normals pointing into the table;
 *   - twelve jaw segments: at every pocket the nose turns into the pocket at the mouth cut angle
 *     (WPA: corner 142 deg, side 104 deg, the angle between the nose and the jaw measured through
 *     the cushion) and runs back `cushion_width` to the rail; normals point into the pocket throat;
 *   - twelve convex vertices where a rail segment meets a jaw (the "points" of the pocket).
 * The mouth width is the distance between the two points of a pocket (corner: along the diagonal,
 * side: along the rail).
 *
 * Pockets (docs/pockets.md). Behind the mouth line (the line through the two points) the ball is
 * still on the slate: the shelf, bounded by the two jaws. The slate ends at the drop edge, an arc
 * of the drop circle (the hole cut in the slate): its nearest point lies on the pocket's axis
 * `shelf` behind the middle of the mouth, and it passes through the back ends of both jaws, so the
 * back of the throat lies inside the hole. A ball falls when its centre enters the drop disc (its
 * contact point has left the slate). The disc lies wholly beyond the line `shelf` behind the mouth
 * (its tangent at the nearest point is parallel to the mouth line), so no ball is captured with its
 * centre on the table side of the mouth line; and since the jaws run from the points to the circle,
 * a ball can leave the nose rectangle only into a throat (mouth line, two jaws, the chord between
 * the jaws' back ends), and leave a throat only back onto the table or into the hole. The renderer
 * draws the hole from table_pocket_at(), the very test the physics' drop polynomial solves.
 *
 * A `SCENE_TABLE_CLOTH` table has no segments, vertices or pockets at all.
 *
 * This module knows no physics: the physics decides how far from the nose a ball's centre is at
 * contact (that depends on the ball radius and the nose height).
 */
#ifndef BREAKSHOT_TABLE_H
#define BREAKSHOT_TABLE_H

#include <stddef.h>

#include "scene.h"
#include "vec.h"

#define TABLE_MAX_SEGMENTS 18
#define TABLE_MAX_VERTICES 12
#define TABLE_MAX_POCKETS 6
/* The deepest shelf a scene may ask for, m (2.5 in: beyond WPA's deepest corner shelf, 2 1/4 in). */
#define TABLE_SHELF_MAX 0.0635
/* The largest hole radius a scene may ask for, m (8 in across: twice the published holes). */
#define TABLE_HOLE_MAX 0.1016

typedef enum { TABLE_SEG_RAIL = 0, TABLE_SEG_JAW = 1 } table_segment_kind;

/* A straight piece of cushion nose, on the bed plane (z = 0). */
typedef struct {
    vec3 a, b;   /* endpoints, m */
    vec3 t;      /* unit tangent, (b - a) / len */
    vec3 n;      /* unit normal, pointing to the side a ball comes from */
    double len;  /* m */
    table_segment_kind kind;
    int pocket;  /* the pocket a jaw belongs to, -1 for a rail segment */
} table_segment;

/* A convex corner of the nose: where a rail segment meets a jaw. */
typedef struct {
    vec3 p;     /* m, on the bed plane */
    int pocket; /* the pocket it belongs to */
} table_vertex;

typedef struct {
    vec3 centre;        /* m, centre of the drop circle (the slate's hole) on the bed plane */
    double radius;      /* m, its radius: a ball whose centre enters this disc falls */
    vec3 point_a;       /* the two points (jaw vertices) of the mouth */
    vec3 point_b;
    vec3 mouth_mid;     /* the middle of the mouth line */
    vec3 axis;          /* unit, the pocket's axis: normal to the mouth line, away from the table */
    double shelf;       /* m, the drop edge's nearest point behind the mouth line, along the axis */
    double throat;      /* m, depth of the jaws' back ends behind the mouth line */
    vec3 back_a, back_b; /* the back ends of the jaws from point_a and point_b (on the drop circle) */
    int jaw_a, jaw_b;   /* segment indices of the two jaws */
    int corner;         /* 1 for a corner pocket, 0 for a side pocket */
} table_pocket;

typedef struct {
    scene_table_kind kind;
    double half_length, half_width; /* m, the nose lines are x = ±half_length, y = ±half_width */
    double cushion_height;          /* m, nose height above the bed */
    /* m, the drawn cushion's top (its top slopes up behind the nose, the rubber's furthest point)
     * and the wooden rails' (both above the bed): what hides the lower part of a ball near a
     * cushion from a low camera (the renderer draws them, the streak prediction allows for them) */
    double cushion_top, rail_top;
    /* m, half extents of the slate (the bed under the cushions, out to the rails): the nose lines
     * plus cushion_width. What a ray crossing the bed plane meets there is table_slate_at(). */
    double bed_half_length, bed_half_width;
    int nsegments;
    table_segment segments[TABLE_MAX_SEGMENTS]; /* rails first (0..5), then jaws */
    int nvertices;
    table_vertex vertices[TABLE_MAX_VERTICES];
    int npockets;
    table_pocket pockets[TABLE_MAX_POCKETS]; /* order: (-x,-y) (0,-y) (+x,-y) (-x,+y) (0,+y) (+x,+y) */
} table_geometry;

/* Fill t with the defaults of docs/scene-format.md (9-ft pool table, WPA pockets). */
void table_defaults(scene_table *t);

/* Derive the geometry of t. Returns 0, or -1 with a message in err if the dimensions do not
 * make a table (non-positive or non-finite sizes, pockets wider than the rails, cut angles outside
 * (90, 180) degrees). */
int table_build(const scene_table *t, table_geometry *g, char *err, size_t errlen);

/* 1 if the bed point p (x, y; z ignored) lies within the rectangle of the nose lines, grown by
 * margin (m); always 1 for a cloth. */
int table_inside(const table_geometry *g, vec3 p, double margin);

/* Index of the pocket whose drop disc contains the bed point p (strictly inside: a centre on the
 * drop edge is still on the slate), or -1. The physics' capture and the renderer's hole. */
int table_pocket_at(const table_geometry *g, vec3 p);

/* 1 if a ray crossing the bed plane (z = 0) at p meets the slate: inside the slate's rectangle
 * (bed_half_length x bed_half_width) and not in a pocket's hole (table_pocket_at); 0 where it
 * passes (a hole, or beyond the slate, where the rails are); 1 everywhere for a cloth. What the
 * renderer draws and what the streak analyser predicts hidden below the slate. */
int table_slate_at(const table_geometry *g, vec3 p);

/* Signed depth of the bed point p behind pocket k's mouth line, m (negative on the table side). */
double table_mouth_depth(const table_pocket *k, vec3 p);

/* Index of the pocket whose throat (beyond the mouth line, between the two jaws, in front of the
 * jaws' back ends, everything grown by margin) contains the bed point p, or -1. */
int table_throat_at(const table_geometry *g, vec3 p, double margin);

/* 1 if a ball centre at the bed point p is where balls can be: inside the nose rectangle or a
 * pocket's throat (both grown by margin, m); always 1 for a cloth. */
int table_in_play(const table_geometry *g, vec3 p, double margin);

/* Ball centres of a rack (r->kind eight: the 15-ball triangle, nine: the 9-ball diamond), resting
 * on the bed (z = radius). The apex ball (number 1) sits on (spot_x, spot_y) and the rack extends
 * towards +x (the apex points to the head end). 8-ball: the 8 in the centre of the third row, a
 * solid and a stripe in the back corners. 9-ball: the 9 in the centre. Neighbours are 2 radius +
 * gap apart. Every ball is then displaced uniformly in a disc of radius r->jitter (a splitmix64
 * stream seeded by r->seed, the same on every machine); a displacement that would make two balls
 * overlap is redrawn, and after 64 rejected draws the ball keeps its place, so the rack never
 * overlaps. Returns the number of balls written to numbers[] and centres[] (15 or 9; 0 for
 * SCENE_RACK_NONE, -1 for an unknown kind or radius <= 0). The table is not used yet beyond its
 * kind but is passed so that racks can depend on it later. */
int table_rack_positions(const scene_table *t, const scene_rack *r, double radius, int numbers[SCENE_MAX_BALLS],
                         vec3 centres[SCENE_MAX_BALLS]);

#endif
