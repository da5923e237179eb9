/* vec.h — small 3-vector and quaternion helpers shared by every stage.
 *
 * Everything is double precision and inline; there is no hidden state. Quaternions are stored
 * (w, x, y, z) and are unit quaternions wherever they describe an orientation. The orientation of
 * a ball is the rotation that takes the ball's own frame to the world frame:
 * p_world = centre + q ⊗ p_local ⊗ q*.
 */
#ifndef BREAKSHOT_VEC_H
#define BREAKSHOT_VEC_H

#include <math.h>

#ifdef __cplusplus
extern "C" {
#endif

/* π, the one definition in the project (C17's <math.h> need not define M_PI). */
#define PI 3.14159265358979323846
/* One degree in radians, the one definition too. */
#define DEG (PI / 180.0)

typedef struct {
    double x, y, z;
} vec3;

typedef struct {
    double w, x, y, z;
} quat;

/* Constructors (no compound literals, so that C++ includes this header cleanly). */
static inline vec3 v3(double x, double y, double z)
{
    vec3 r = {x, y, z};
    return r;
}
static inline quat qt(double w, double x, double y, double z)
{
    quat r = {w, x, y, z};
    return r;
}
static inline vec3 v3_add(vec3 a, vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline vec3 v3_sub(vec3 a, vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline vec3 v3_scale(vec3 a, double s) { return v3(a.x * s, a.y * s, a.z * s); }
static inline vec3 v3_mul(vec3 a, vec3 b) { return v3(a.x * b.x, a.y * b.y, a.z * b.z); }
static inline double v3_dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline vec3 v3_cross(vec3 a, vec3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline double v3_len(vec3 a) { return sqrt(v3_dot(a, a)); }
static inline vec3 v3_norm(vec3 a)
{
    double l = v3_len(a);
    return l > 0.0 ? v3_scale(a, 1.0 / l) : a;
}
/* a + (b - a) * s */
static inline vec3 v3_lerp(vec3 a, vec3 b, double s)
{
    return v3(a.x + (b.x - a.x) * s, a.y + (b.y - a.y) * s, a.z + (b.z - a.z) * s);
}

static inline quat q_identity(void) { return qt(1.0, 0.0, 0.0, 0.0); }
static inline quat q_mul(quat a, quat b)
{
    return qt(a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
                  a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
                  a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
                  a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w);
}
static inline quat q_conj(quat a) { return qt(a.w, -a.x, -a.y, -a.z); }
static inline double q_dot(quat a, quat b) { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }
static inline quat q_normalize(quat a)
{
    double l = sqrt(q_dot(a, a));
    return l > 0.0 ? qt(a.w / l, a.x / l, a.y / l, a.z / l) : q_identity();
}
/* Rotation by `angle` radians about the unit vector `axis`. */
static inline quat q_axis_angle(vec3 axis, double angle)
{
    double s = sin(0.5 * angle);
    return qt(cos(0.5 * angle), axis.x * s, axis.y * s, axis.z * s);
}
/* q ⊗ v ⊗ q* for unit q (the expanded form: v + 2w(u×v) + 2u×(u×v)). */
static inline vec3 q_rotate(quat q, vec3 v)
{
    vec3 u = v3(q.x, q.y, q.z);
    vec3 t = v3_scale(v3_cross(u, v), 2.0);
    return v3_add(v3_add(v, v3_scale(t, q.w)), v3_cross(u, t));
}
/* Rotation vector → quaternion: rotate by |w| radians about w/|w|; exact for any size. */
static inline quat q_from_rotvec(vec3 w)
{
    double a = v3_len(w);
    if (a < 1e-300) return q_identity();
    return q_axis_angle(v3_scale(w, 1.0 / a), a);
}
/* Spherical linear interpolation along the shorter arc, s in [0, 1]. */
static inline quat q_slerp(quat a, quat b, double s)
{
    double c = q_dot(a, b);
    if (c < 0.0) {
        b = qt(-b.w, -b.x, -b.y, -b.z);
        c = -c;
    }
    double wa, wb;
    if (c > 0.9995) { /* nearly parallel: normalized lerp is exact to ~1e-7 rad and stable */
        wa = 1.0 - s;
        wb = s;
        quat r = {wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z};
        return q_normalize(r);
    }
    double th = acos(c), sn = sin(th);
    wa = sin((1.0 - s) * th) / sn;
    wb = sin(s * th) / sn;
    return qt(wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z);
}
/* Angle in radians of the rotation taking a to b (0 … π). */
static inline double q_angle_between(quat a, quat b)
{
    double c = fabs(q_dot(a, b));
    if (c > 1.0) c = 1.0;
    return 2.0 * acos(c);
}

#ifdef __cplusplus
}
#endif

#endif
