/* streak_predict.cpp — what the streak of a ball should look like, from geometry alone.
 *
 * The silhouette of a sphere under a pinhole camera is the image of the cone from the eye
 * tangent to the sphere. In camera coordinates (right, down, forward) let W = (X, Y, Z) be the
 * centre relative to the eye and K = |W|^2 - R^2. An image offset u = (x - cx, y - cy) is inside
 * the silhouette iff its ray v = (u, f) satisfies (v.W)^2 >= K |v|^2, a conic
 *     u^T C u + 2 b^T u + c >= 0,  C = [[X^2-K, XY], [XY, Y^2-K]],  b = f Z (X, Y),
 *     c = f^2 (Z^2 - K).
 * C is negative definite exactly when Z > R (the whole sphere in front of the eye plane); then
 * the ellipse centre is m = -C^-1 b and (u-m)^T N (u-m) <= s with N = -C, s = c + m^T N m, i.e.
 * shape Q = s N^-1 (area pi sqrt(det Q), second moment Q/4). Its centre lies outward of the
 * projected ball centre, and it grows and stretches off-axis.
 *
 * Over the shutter the ball is sampled at the midpoints of nsamples equal sub-intervals; the
 * time-averaged coverage has area mean(A), centroid sum(A m)/sum(A) and covariance
 * sum(A (Q/4 + m m^T))/sum(A) - centroid centroid^T. Between keyframes the centre moves on a
 * straight line, whose image is a straight line, so the path length is exact from the key
 * times alone.
 */
#include "streak.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

extern "C" {
#include "table.h"
}

namespace {

/* Below the slate. A ball whose lowest point is under the bed plane is falling into, or lies in, a
 * pocket (sim/motion.c's fall). A point of its silhouette is seen where the ray from the eye meets
 * the sphere first above the bed plane, or meets it below the plane after crossing the plane where
 * table_slate_at() (common/table.h, the renderer's own test) finds no slate: a pocket's hole. The
 * instant is "below" when some ray meets the sphere first below the plane (then the slate, the
 * hole's walls under it and the pocket's darkness decide what is seen there, and the analysis does
 * not use that instant); a ball just captured whose lowest part is still hidden behind itself is
 * not. The silhouette is sampled on VIS_N x VIS_N points of equal area (radial and angular strata
 * of the ellipse) for the fraction seen, and on 4 VIS_N points of its outline for "below". */
constexpr int VIS_N = 16;
constexpr double BELOW_EPS = 1e-7; /* m: a centre this far under its radius may be below the slate */

/* Point (ux, uy) of the unit disc on the silhouette ellipse m + L u (L the Cholesky factor
 * l00, l10, l11 of q): the ray d from the eye through it and where it first meets the sphere
 * (centre P, radius R), *h; false where it misses (the outline's own rounding). */
static bool silhouette_hit(const camera_model *cam, vec3 P, double R, const double m[2], double l00, double l10,
                           double l11, double ux, double uy, vec3 *d, vec3 *h)
{
    *d = camera_dir(cam, m[0] + l00 * ux, m[1] + l10 * ux + l11 * uy);
    /* nearest root of |eye + s d - P|^2 = R^2 */
    const vec3 oc = v3_sub(cam->eye, P);
    const double A = v3_dot(*d, *d), B = v3_dot(oc, *d), C = v3_dot(oc, oc) - R * R;
    const double disc = B * B - A * C;
    if (!(disc >= 0.0)) return false;
    *h = v3_add(cam->eye, v3_scale(*d, (-B - std::sqrt(disc)) / A));
    return true;
}

double slate_visible_fraction(const camera_model *cam, const table_geometry *tg, vec3 P, double R,
                              const double m[2], const double q[3], bool *below)
{
    const double l00 = std::sqrt(q[0]), l10 = q[1] / l00, l11 = std::sqrt(std::max(0.0, q[2] - l10 * l10));
    int seen = 0, all = 0;
    *below = false;
    for (int i = 0; i <= VIS_N; i++) {
        const bool outline = i == VIS_N; /* the last ring: the outline, for "below" only */
        const double r = outline ? 1.0 - 1e-9 : std::sqrt((i + 0.5) / VIS_N);
        const int nj = outline ? 4 * VIS_N : VIS_N;
        for (int j = 0; j < nj; j++) {
            const double a = 2.0 * PI * (j + 0.5 * (i & 1) + 0.5) / nj;
            const double ux = r * std::cos(a), uy = r * std::sin(a);
            vec3 d, h;
            if (!silhouette_hit(cam, P, R, m, l00, l10, l11, ux, uy, &d, &h)) continue;
            if (h.z < 0.0) *below = true;
            if (outline) continue;
            all++;
            if (h.z >= 0.0 || !(cam->eye.z > 0.0)) {
                seen++;
                continue;
            }
            const double s0 = -cam->eye.z / d.z; /* where the ray crosses the bed plane */
            if (!table_slate_at(tg, v3_add(cam->eye, v3_scale(d, s0)))) seen++;
        }
    }
    return all ? (double)seen / all : 0.0;
}

/* A rail segment's face that can hide a ball: the nose line's vertical plane up to the cushion's
 * top (face 0), or the wooden rail's inner side cushion_width behind it up to the rail's (face 1);
 * *o a point of its plane at the bed. */
static void rail_face(const table_geometry *tg, const table_segment *sg, int face, double cushion_width, vec3 *o,
                      double *top)
{
    *o = face ? v3_sub(sg->a, v3_scale(sg->n, cushion_width)) : sg->a;
    *top = face ? tg->rail_top : tg->cushion_top;
}

/* The fraction of a silhouette (centre P, radius R; ellipse m, q, sampled as slate_visible_fraction
 * does) that the table's cushions or rails hide: the ray from the eye to the point where it first
 * meets the sphere passes, on its way, through the inner face of a cushion (the vertical plane of a
 * rail segment's nose line, from the bed up to cushion_top, over the segment's extent) or of the
 * wooden rail behind it (cushion_width further out, up to rail_top), the prisms the renderer draws
 * (render/trace.c build_table). The rays are straight lines descending from the eye, so where one
 * crosses a face above its top it passes over the whole prism. */
double table_hidden_fraction(const camera_model *cam, const table_geometry *tg, double cushion_width, vec3 P,
                             double R, const double m[2], const double q[3], double hs[5])
{
    const vec3 E = cam->eye;
    /* first, whether any face can hide a point of the sphere at all: a ray from the eye (above the
     * ball) to a point h of it (h.z >= P.z - R, within R of P across the face's plane) crosses the
     * plane no lower than E.z - (E.z - P.z + R) |de| / (|de| + dP - R) */
    bool maybe = !(E.z > P.z + R);
    for (int k = 0; k < tg->nsegments && !maybe; k++) {
        const table_segment *sg = &tg->segments[k];
        if (sg->kind != TABLE_SEG_RAIL) continue;
        for (int face = 0; face < 2 && !maybe; face++) {
            vec3 o;
            double top;
            rail_face(tg, sg, face, cushion_width, &o, &top);
            const double de = v3_dot(sg->n, v3_sub(E, o)), dP = v3_dot(sg->n, v3_sub(P, o));
            if (!(de < 0.0) || !(dP + R > 0.0)) continue; /* the eye inside, or the ball wholly outside */
            maybe = !(dP - R > 0.0) || !(E.z - (E.z - P.z + R) * -de / (-de + dP - R) >= top);
        }
    }
    if (!maybe) return 0.0;
    const double l00 = std::sqrt(q[0]), l10 = q[1] / l00, l11 = std::sqrt(std::max(0.0, q[2] - l10 * l10));
    int hidden = 0, all = 0;
    for (int i = 0; i < VIS_N; i++) {
        const double r = std::sqrt((i + 0.5) / VIS_N);
        for (int j = 0; j < VIS_N; j++) {
            const double a = 2.0 * PI * (j + 0.5 * (i & 1) + 0.5) / VIS_N;
            const double ux = r * std::cos(a), uy = r * std::sin(a);
            vec3 d, h;
            if (!silhouette_hit(cam, P, R, m, l00, l10, l11, ux, uy, &d, &h)) continue;
            all++;
            bool hid = false;
            for (int k = 0; k < tg->nsegments && !hid; k++) {
                const table_segment *sg = &tg->segments[k];
                if (sg->kind != TABLE_SEG_RAIL) continue;
                for (int face = 0; face < 2 && !hid; face++) {
                    vec3 o;
                    double top;
                    rail_face(tg, sg, face, cushion_width, &o, &top);
                    const double de = v3_dot(sg->n, v3_sub(E, o)), dh = v3_dot(sg->n, v3_sub(h, o));
                    if (!(de < 0.0 && dh > 0.0)) continue; /* the face is not between the eye and the point */
                    const vec3 X = v3_add(E, v3_scale(v3_sub(h, E), de / (de - dh)));
                    const double along = v3_dot(sg->t, v3_sub(X, o));
                    /* the rail's face runs on past the nose segment's ends (to the pockets' drop discs) */
                    const double ext = face ? cushion_width : 0.0;
                    hid = X.z < top && along >= -ext && along <= sg->len + ext;
                }
            }
            hidden += hid;
            if (hid) { /* the hidden points' sums, about the silhouette's centre: x, y, xx, xy, yy */
                const double px = l00 * ux, py = l10 * ux + l11 * uy;
                hs[0] += px;
                hs[1] += py;
                hs[2] += px * px;
                hs[3] += px * py;
                hs[4] += py * py;
            }
        }
    }
    for (int i = 0; i < 5 && all; i++) hs[i] /= all;
    return all ? (double)hidden / all : 0.0;
}

vec3 pose_at(const scene_ball *b, double t)
{
    vec3 p;
    quat q;
    scene_ball_pose(b, t, &p, &q);
    return p;
}

bool project(const camera_model *cam, vec3 p, double out[2])
{
    return camera_project(cam, p, &out[0], &out[1]) != 0;
}

/* The projection, or the stand-in off the image for a point behind the camera. */
void project_or_behind(const camera_model *cam, vec3 p, double out[2])
{
    if (!project(cam, p, out)) out[0] = out[1] = STREAK_BEHIND_PX;
}

/* Polygon moments about the origin: area (signed), centroid, central second moments xx, xy, yy. */
struct poly_moments {
    double a = 0, cx = 0, cy = 0, sxx = 0, sxy = 0, syy = 0;
};
poly_moments polygon_moments(const double (*v)[2], int nv)
{
    double a = 0, sx = 0, sy = 0, ixx = 0, ixy = 0, iyy = 0;
    for (int i = 0; i < nv; i++) {
        const double *u = v[i], *w = v[(i + 1) % nv];
        const double cr = u[0] * w[1] - w[0] * u[1];
        a += cr;
        sx += (u[0] + w[0]) * cr;
        sy += (u[1] + w[1]) * cr;
        ixx += (u[0] * u[0] + u[0] * w[0] + w[0] * w[0]) * cr;
        iyy += (u[1] * u[1] + u[1] * w[1] + w[1] * w[1]) * cr;
        ixy += (u[0] * w[1] + 2 * u[0] * u[1] + 2 * w[0] * w[1] + w[0] * u[1]) * cr;
    }
    poly_moments m;
    m.a = 0.5 * a;
    m.cx = sx / (3.0 * a);
    m.cy = sy / (3.0 * a);
    m.sxx = ixx / (6.0 * a) - m.cx * m.cx;
    m.syy = iyy / (6.0 * a) - m.cy * m.cy;
    m.sxy = ixy / (12.0 * a) - m.cx * m.cy;
    return m;
}

/* Under a rolling shutter each silhouette point is seen at its own row's time: a point x is
 * covered at instant tau when x lies in E(w + rb (x_y - c_y)), E(t) the silhouette at world time
 * t, c the projected centre and w its time (camera_ball_time). To first order in the time offset
 * delta, E(w + delta) = {m + m' delta + (L + L' delta) z : |z| <= 1} with m the silhouette's centre,
 * L L^T = Q its shape (Cholesky) and ' the time derivatives (from the silhouettes at w -+ h): the
 * ellipse moves with its own centre's velocity and grows or shrinks as the ball nears or leaves
 * the camera. The boundary point of direction z solves x = m + L z + delta (m' + L' z) with
 * delta = rb (x_y - c_y), linear in x_y: delta = rb (m_y - c_y + (L z)_y) / (1 - rb (m' + L' z)_y).
 * The region is then described by the moments of that boundary (NB points), taken as the
 * difference from the same polygon without the rolling shutter added to the exact ellipse's (so
 * the polygon's own error cancels): centre, second moments and area of the sheared silhouette.
 * Before, only the projected centre's velocity entered (a shear rb v_x per row and a stretch
 * 1 / (1 - rb v_y) about c, which is the same region for a silhouette that keeps its size and
 * moves with c): under the explicit camera close on the rack (450x300, 1/60 s readout), balls
 * 80 px across coming at the camera put their coverage's centroid 0.06-0.12 px off the prediction
 * along y, the sign with the readout's direction, at sigma 0.015-0.025 px (z up to 7). */
constexpr int ROLL_NB = 64;
void rolling_silhouette(const camera_model *cam, const scene_ball *b, double w, double rb, const double c[2],
                        double m[2], double q[3], double *area)
{
    const double h = 1e-4;
    double ma[2], qa[3], mb[2], qb[3], aa, ab;
    const vec3 Pa = pose_at(b, w - h), Pb = pose_at(b, w + h);
    const double pa[3] = {Pa.x, Pa.y, Pa.z}, pb[3] = {Pb.x, Pb.y, Pb.z};
    const bool ok = streak_silhouette(cam, pa, b->radius, ma, qa, &aa) == 0 &&
                    streak_silhouette(cam, pb, b->radius, mb, qb, &ab) == 0;
    auto chol = [](const double *Q, double L[3]) { /* L = [[l0, 0], [l1, l2]] */
        L[0] = std::sqrt(Q[0]);
        L[1] = Q[1] / L[0];
        L[2] = std::sqrt(std::max(0.0, Q[2] - L[1] * L[1]));
    };
    double L[3], La[3], Lb[3], Ld[3] = {0, 0, 0}, md[2] = {0, 0};
    chol(q, L);
    if (ok) {
        chol(qa, La);
        chol(qb, Lb);
        for (int i = 0; i < 3; i++) Ld[i] = (Lb[i] - La[i]) / (2 * h);
        md[0] = (mb[0] - ma[0]) / (2 * h);
        md[1] = (mb[1] - ma[1]) / (2 * h);
    }
    double vr[ROLL_NB][2], vu[ROLL_NB][2];
    const double dy = m[1] - c[1];
    /* the polygon's vertices on a circle of radius rho: a regular N-gon inscribed in the unit circle
     * has a second moment per axis (2 + cos(2 pi / N)) / 12 of its area against the disc's 1 / 4, so
     * the moments the rolling shutter adds (a shear, linear in them) would come out short by that
     * ratio (0.16 % at N = 64: the predicted shear of a ball crossing an overhead frame 0.11 % below
     * the closed form, camera/rolling_shutter_shear_matches_closed_form); on radius rho the
     * polygon's second moments are the ellipse's */
    const double rho = std::sqrt(3.0 / (2.0 + std::cos(2.0 * PI / ROLL_NB)));
    for (int j = 0; j < ROLL_NB; j++) {
        const double th = 2.0 * PI * j / ROLL_NB, z0 = rho * std::cos(th), z1 = rho * std::sin(th);
        const double lz0 = L[0] * z0, lz1 = L[1] * z0 + L[2] * z1;
        const double w0 = md[0] + Ld[0] * z0, w1 = md[1] + Ld[1] * z0 + Ld[2] * z1;
        const double delta = rb * (dy + lz1) / (1.0 - rb * w1);
        vu[j][0] = lz0;
        vu[j][1] = lz1;
        vr[j][0] = lz0 + delta * w0;
        vr[j][1] = lz1 + delta * w1;
    }
    const poly_moments r = polygon_moments(vr, ROLL_NB), u = polygon_moments(vu, ROLL_NB);
    m[0] += r.cx - u.cx;
    m[1] += r.cy - u.cy;
    q[0] += 4.0 * (r.sxx - u.sxx);
    q[1] += 4.0 * (r.sxy - u.sxy);
    q[2] += 4.0 * (r.syy - u.syy);
    *area *= std::fabs(r.a / u.a);
}

/* The rolling shutter exposes image row y at open + tau + ra + rb y; the centre's own row sets
 * the world time of instant tau (camera_ball_time of common/camera.h, the one definition the
 * library's bs_camera_ball_pixel uses too). */
struct row_clock {
    const camera_model *cam;
    const scene_ball *b;
    double ra = 0, rb = 0;
    double world(double t_row0) const { return camera_ball_time(cam, ra, rb, b, t_row0); }
};

} // namespace

extern "C" int streak_silhouette(const camera_model *cam, const double p[3], double r,
                                 double m[2], double q[3], double *area)
{
    vec3 w = v3_sub(v3(p[0], p[1], p[2]), cam->eye);
    double X = v3_dot(w, cam->right), Y = v3_dot(w, cam->down), Z = v3_dot(w, cam->forward);
    if (!(Z > r)) return -1;
    double f = cam->focal;
    double K = X * X + Y * Y + Z * Z - r * r;
    /* N = -C */
    double n00 = K - X * X, n01 = -X * Y, n11 = K - Y * Y;
    double det = n00 * n11 - n01 * n01; /* = K (K - X^2 - Y^2) = K (Z^2 - r^2) > 0 */
    double b0 = f * Z * X, b1 = f * Z * Y;
    /* m = -C^-1 b = N^-1 b */
    double i00 = n11 / det, i01 = -n01 / det, i11 = n00 / det;
    double mu0 = i00 * b0 + i01 * b1, mu1 = i01 * b0 + i11 * b1;
    double c = f * f * (Z * Z - K);
    double s = c + mu0 * (n00 * mu0 + n01 * mu1) + mu1 * (n01 * mu0 + n11 * mu1);
    if (!(s > 0.0)) return -1;
    m[0] = cam->cx + mu0;
    m[1] = cam->cy + mu1;
    q[0] = s * i00;
    q[1] = s * i01;
    q[2] = s * i11;
    *area = PI * std::sqrt(q[0] * q[2] - q[1] * q[1]);
    return 0;
}

extern "C" streak_options streak_default_options(void)
{
    streak_options o;
    o.open = 0.0;
    o.shutter = 0.5;
    o.tolerance = STREAK_DEFAULT_TOLERANCE;
    o.nsamples = 1024;
    o.plate = nullptr;
    memset(&o.curve, 0, sizeof o.curve);
    o.curve.kind = BS_SHUTTER_BOX;
    o.rolling.readout = 0.0;
    o.rolling.direction = BS_READOUT_TOP_TO_BOTTOM;
    o.columns_only = 0;
    return o;
}

extern "C" int streak_predict(const scene *s, int index, const streak_options *opt,
                              streak_prediction *p, char *err, size_t errlen)
{
    const scene_ball *b = &s->balls[index];
    const camera_model cam = camera_make(&s->camera);
    const double t_open = opt->open, S = opt->shutter > 0.0 ? opt->shutter : 0.0;
    int n = S > 0.0 ? std::clamp(opt->nsamples, 1, STREAK_MAX_SAMPLES) : 1;
    p->ball = b->number;
    p->nsamples = n;
    shutter_map smap;
    if (shutter_map_make(&opt->curve, S, &smap, err, errlen) != 0) return -1;
    row_clock clk;
    clk.cam = &cam;
    clk.b = b;
    rolling_line(&opt->rolling, cam.height, &clk.ra, &clk.rb);
    p->row_s = clk.rb;
    table_geometry tg;
    if (table_build(&s->table, &tg, err, errlen) != 0) return -1;
    p->nbelow = 0;
    p->nbehind = 0;
    p->pocket = -1;
    double vis_sum = 0.0, hid_sum = 0.0, hid_w = 0.0, hid_m[5] = {0, 0, 0, 0, 0};
    /* how much of the ball a cushion or rail hides (table_hidden_fraction), on about 64 of the instants */
    const int hid_step = std::max(1, n / 64);

    double sw = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0;
    double bb[4] = {1e300, 1e300, -1e300, -1e300};
    int first_in = -1, last_in = -1;
    p->clipped = 0;
    for (int k = 0; k < n; k++) {
        /* the instants: midpoints of n equal parts of the shutter curve's mass */
        double t = S > 0.0 ? (smap.box ? t_open + (k + 0.5) * S / n : t_open + shutter_map_time(&smap, (k + 0.5) / n))
                           : t_open;
        const double w = clk.world(t);
        vec3 P = pose_at(b, w);
        double pc[3] = {P.x, P.y, P.z};
        double A;
        p->t[k] = t;
        p->w[k] = w;
        if (!project(&cam, P, p->c[k]) ||
            streak_silhouette(&cam, pc, b->radius, p->m[k], p->q[k], &A) != 0) {
            /* Not wholly in front of the eye plane: behind the camera (or reaching past its
             * plane), so outside the frame — a pinhole's image of a point at 90 degrees or more
             * off the axis is at infinity. The instant is a stand-in off the image (no area,
             * no coverage, infinitely deep: it hides nothing and nothing hides it), which makes
             * the streak clipped there, measured on its part in the frame like any other. */
            p->behind[k] = 1;
            p->nbehind++;
            p->c[k][0] = p->c[k][1] = p->m[k][0] = p->m[k][1] = STREAK_BEHIND_PX;
            p->q[k][0] = p->q[k][2] = 1.0;
            p->q[k][1] = 0.0;
            p->area[k] = 0.0;
            p->depth[k] = HUGE_VAL;
            p->vis[k] = 0.0;
            p->below[k] = 0;
            p->clipped = 1;
            continue;
        }
        p->behind[k] = 0;
        /* below the slate: how much of the (unsheared) silhouette the slate leaves seen */
        bool below = false;
        p->vis[k] = P.z < b->radius - BELOW_EPS ? slate_visible_fraction(&cam, &tg, P, b->radius, p->m[k], p->q[k], &below)
                                                : 1.0;
        p->below[k] = below;
        if (p->below[k] && p->nbelow++ == 0) p->pocket = table_pocket_at(&tg, P);
        if (s->table.kind == SCENE_TABLE_POOL && k % hid_step == 0) {
            double hs[5] = {0, 0, 0, 0, 0};
            const double f = table_hidden_fraction(&cam, &tg, s->table.cushion_width, P, b->radius, p->m[k], p->q[k], hs);
            hid_sum += A * f;
            hid_w += A;
            if (f > 0.0) { /* per unit of the silhouette's area, about the image's origin */
                const double *mk = p->m[k];
                hid_m[0] += A * (hs[0] + f * mk[0]);
                hid_m[1] += A * (hs[1] + f * mk[1]);
                hid_m[2] += A * (hs[2] + 2.0 * mk[0] * hs[0] + f * mk[0] * mk[0]);
                hid_m[3] += A * (hs[3] + mk[0] * hs[1] + mk[1] * hs[0] + f * mk[0] * mk[1]);
                hid_m[4] += A * (hs[4] + 2.0 * mk[1] * hs[1] + f * mk[1] * mk[1]);
            }
        }
        if (clk.rb != 0.0) rolling_silhouette(&cam, b, w, clk.rb, p->c[k], p->m[k], p->q[k], &A);
        p->area[k] = A;
        p->depth[k] = v3_len(v3_sub(P, cam.eye));
        const double *m = p->m[k], *q = p->q[k];
        sw += A;
        vis_sum += A * p->vis[k];
        sx += A * m[0];
        sy += A * m[1];
        sxx += A * (0.25 * q[0] + m[0] * m[0]);
        sxy += A * (0.25 * q[1] + m[0] * m[1]);
        syy += A * (0.25 * q[2] + m[1] * m[1]);
        double hx = std::sqrt(q[0]), hy = std::sqrt(q[2]);
        double e[4] = {m[0] - hx, m[1] - hy, m[0] + hx, m[1] + hy};
        bb[0] = std::min(bb[0], e[0]);
        bb[1] = std::min(bb[1], e[1]);
        bb[2] = std::max(bb[2], e[2]);
        bb[3] = std::max(bb[3], e[3]);
        bool inside = e[0] >= 0.5 && e[1] >= 0.5 && e[2] <= cam.width - 0.5 && e[3] <= cam.height - 0.5;
        if (e[0] < 0.0 || e[1] < 0.0 || e[2] > cam.width || e[3] > cam.height) p->clipped = 1;
        if (inside && !p->below[k]) {
            if (first_in < 0) first_in = k;
            last_in = k;
        }
    }
    bs_streak_geom *g = &p->geom;
    if (!(sw > 0.0)) { /* behind the camera all exposure: nothing of it in the frame */
        sw = 1.0;
        sx = sy = STREAK_BEHIND_PX;
        sxx = syy = sxy = STREAK_BEHIND_PX * STREAK_BEHIND_PX;
        bb[0] = bb[1] = bb[2] = bb[3] = STREAK_BEHIND_PX;
    }
    g->area_px2 = sw / n;
    g->centroid_px[0] = sx / sw;
    g->centroid_px[1] = sy / sw;
    g->cov_px2[0] = sxx / sw - g->centroid_px[0] * g->centroid_px[0];
    g->cov_px2[1] = sxy / sw - g->centroid_px[0] * g->centroid_px[1];
    g->cov_px2[2] = syy / sw - g->centroid_px[1] * g->centroid_px[1];
    for (int i = 0; i < 4; i++) g->bbox_px[i] = bb[i];

    /* The interval the start/end refer to: the whole shutter, or the part of it in which the
     * silhouette lies wholly inside the image and the ball wholly above the slate. */
    p->visible_fraction = sw > 0.0 ? vis_sum / sw : 0.0;
    p->table_hidden = hid_w > 0.0 ? hid_sum / hid_w : 0.0;
    p->table_hidden_c[0] = p->table_hidden_c[1] = 0.0;
    p->table_hidden_cov[0] = p->table_hidden_cov[1] = p->table_hidden_cov[2] = 0.0;
    if (hid_sum > 0.0) {
        const double cx = hid_m[0] / hid_sum, cy = hid_m[1] / hid_sum;
        p->table_hidden_c[0] = cx;
        p->table_hidden_c[1] = cy;
        p->table_hidden_cov[0] = hid_m[2] / hid_sum - cx * cx;
        p->table_hidden_cov[1] = hid_m[3] / hid_sum - cx * cy;
        p->table_hidden_cov[2] = hid_m[4] / hid_sum - cy * cy;
    }
    p->partial = p->clipped || p->nbelow > 0;
    double t0 = t_open, t1 = t_open + S;
    if (p->partial) {
        if (first_in < 0 && p->nbelow == n) {
            /* below the slate all exposure (hidden): the whole shutter, so that the motion is
             * still described */
        } else if (first_in < 0) {
            t0 = t1 = p->t[0];
        } else {
            t0 = first_in == 0 ? t_open : p->t[first_in];
            t1 = last_in == n - 1 ? t_open + S : p->t[last_in];
        }
    }
    p->t0 = t0;
    p->t1 = t1;
    /* the centre's world times at open and close (its own row's, under a rolling shutter) */
    const double w0 = clk.world(t0), w1 = clk.world(t1);
    project_or_behind(&cam, pose_at(b, w0), g->start_px);
    project_or_behind(&cam, pose_at(b, w1), g->end_px);

    /* Exact path length and moving time: straight image segments between key times. */
    std::vector<double> ts{w0};
    for (int i = 0; i < b->nkeys; i++)
        if (b->keys[i].t > w0 && b->keys[i].t < w1) ts.push_back(b->keys[i].t);
    ts.push_back(w1);
    double len = 0.0, moving = 0.0;
    for (size_t i = 0; i + 1 < ts.size(); i++) {
        double a[2] = {0, 0}, c2[2] = {0, 0};
        vec3 pa = pose_at(b, ts[i]), pb = pose_at(b, ts[i + 1]);
        if (project(&cam, pa, a) && project(&cam, pb, c2)) len += std::hypot(c2[0] - a[0], c2[1] - a[1]);
        if (v3_len(v3_sub(pb, pa)) > 1e-12) moving += ts[i + 1] - ts[i];
    }
    g->length_px = len;
    p->moving_fraction = w1 > w0 ? moving / (w1 - w0) : 0.0;

    /* Axis, deviation from the chord, speed variation. */
    double dx = g->end_px[0] - g->start_px[0], dy = g->end_px[1] - g->start_px[1];
    double chord = std::hypot(dx, dy);
    if (chord > 1e-9) {
        p->axis[0] = dx / chord;
        p->axis[1] = dy / chord;
    } else {
        p->axis[0] = 1.0;
        p->axis[1] = 0.0;
    }
    double dev = 0.0, vmin = 1e300, vmax = 0.0, diam = 0.0;
    int ndiam = 0;
    for (int k = 0; k < n; k++) {
        if (p->behind[k]) continue;
        double ox = p->c[k][0] - g->start_px[0], oy = p->c[k][1] - g->start_px[1];
        if (p->t[k] >= t0 && p->t[k] <= t1)
            dev = std::max(dev, chord > 1e-9 ? std::fabs(ox * p->axis[1] - oy * p->axis[0])
                                             : std::hypot(ox, oy));
        const double *q = p->q[k];
        const double *a = p->axis;
        diam += 2.0 * std::sqrt(a[0] * a[0] * q[0] + 2.0 * a[0] * a[1] * q[1] + a[1] * a[1] * q[2]);
        ndiam++;
        if (S > 0.0 && p->t[k] >= t0 && p->t[k] <= t1) {
            double h = 0.25 * S / n, u[2] = {0, 0}, w[2] = {0, 0};
            const double wk = clk.world(p->t[k]);
            vec3 pa = pose_at(b, wk - h), pb = pose_at(b, wk + h);
            if (v3_len(v3_sub(pb, pa)) > 1e-12 && project(&cam, pa, u) && project(&cam, pb, w)) {
                double v = std::hypot(w[0] - u[0], w[1] - u[1]) / (2.0 * h);
                vmin = std::min(vmin, v);
                vmax = std::max(vmax, v);
            }
        }
    }
    p->max_deviation = dev;
    p->diameter = ndiam ? diam / ndiam : 0.0;
    p->speed_ratio = vmax > 0.0 && vmin > 0.0 ? vmax / vmin : 1.0;
    return 0;
}
