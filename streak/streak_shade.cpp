/* streak_shade.cpp — the clean-plate path's contrast model: where, on a ball's silhouette, its
 * contrast against the plate lies, predicted from the scene's lights, environment, cloth and the
 * ball's colours with the renderer's shading formulas (common/shading.h), never the renderer.
 *
 * The plate signal of a pixel (streak_plate.cpp) is the difference image - plate with the plate's
 * colour projected out, read along the ball's mean colour. Over the ball the plate is the cloth,
 * whose colour the projection removes, so the signal is the ball's own radiance projected
 * orthogonally to the cloth's colour and onto the ball's: w = c . (L - (L . u) u). That weight is
 * not spread over the silhouette like coverage: the base is brighter where it faces the lights,
 * the coat shows their highlights off-centre and the cloth towards the limb. Its centroid lies
 * off the silhouette centre, towards the lights (0.2 D on the break, 0.026 D on the seed), and a
 * profile fit whose kernel is centred on the silhouette takes that offset for a shift of the
 * streak's start and end. The model here gives each instant's offset; the fit moves the
 * instant's footprint by it.
 *
 * Radiance of a point of the ball seen along d (as render/trace.c shades it, without shadows from
 * other balls and the neighbours' reflections, the number's ink in the forward model's field only
 * (common/glyphs.h; the offsets here keep white discs, their systematic term covering the ink),
 * and with the mirror ray seeing only the lights, the cloth plane and the environment):
 *   L = (1 - F) albedo (E + env) + F L_mirror,
 *   E = sum over the lights of radiance cs cl A / (d^2 π d^2) over 4 x 4 points of each light,
 *   F the Fresnel reflectance of the coat, L_mirror the light hit by the mirror ray, else the
 *   cloth it meets (lit the same way, shadowed by the ball itself), else the environment.
 * With a sensor in the scene, where the offsets come from is what the 8-bit frame holds: ball and
 * cloth through the sensor without its noise (gain 2^exposure L clipped at the full well, the tone
 * curve; `sensed`), the difference projected as above. A ball brighter than the full well is a
 * flat disc there, its contrast centred on its silhouette. The contrast's size (for the predicted
 * chi^2, which applies the sensor's scale itself) and its spread (the "spots" rule, PLATE_MIN_SPREAD,
 * measured on it) stay those of the radiance. */
#include "streak_measure.h"
#include "sensor_tone.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "glyphs.h"
#include "shading.h"

namespace streak_internal {

namespace {

constexpr int SHADE_LIGHT_PTS = 4; /* per side of each light */
constexpr int SHADE_GRID = 24;     /* points per side over each silhouette's bounding box */
constexpr int SHADE_INSTANTS = 33; /* instants modelled over the exposure (linear in between) */

struct shade_ctx {
    const scene *s;
    vec3 env;
    const rt_glyphs *glyphs = nullptr; /* the numbers' ink on the discs (NULL: white discs) */
    rt_ball_palette pal{};             /* the ball's colours (rt_ball_palette_of) */
};

/* Irradiance / π at p with normal n from every light; with sphere (c, r) given, the light points
 * it hides are left out. */
vec3 irradiance(const shade_ctx &c, vec3 p, vec3 n, const vec3 *sc, double sr)
{
    vec3 sum = v3(0, 0, 0);
    for (int i = 0; i < c.s->nlights; i++) {
        const scene_light *l = &c.s->lights[i];
        for (int a = 0; a < SHADE_LIGHT_PTS; a++)
            for (int b = 0; b < SHADE_LIGHT_PTS; b++) {
                const double lu = (a + 0.5) / SHADE_LIGHT_PTS, lv = (b + 0.5) / SHADE_LIGHT_PTS;
                vec3 lp = v3(l->center.x + (lu - 0.5) * l->size_x, l->center.y + (lv - 0.5) * l->size_y, l->center.z);
                vec3 w = v3_sub(lp, p);
                double cs = v3_dot(n, w), cl = w.z;
                if (cs <= 0.0 || cl <= 0.0) continue;
                double d2 = v3_dot(w, w);
                if (sc) { /* the segment p -> lp against the sphere */
                    vec3 oc = v3_sub(p, *sc);
                    double B = v3_dot(oc, w), C = v3_dot(oc, oc) - sr * sr, disc = B * B - d2 * C;
                    if (disc > 0) {
                        double t = (-B - std::sqrt(disc)) / d2;
                        if (t > 1e-9 && t < 1.0) continue;
                    }
                }
                double g = shading_area_light_g(cs, cl, l->size_x, l->size_y, d2) / (SHADE_LIGHT_PTS * SHADE_LIGHT_PTS);
                sum = v3_add(sum, v3_scale(l->radiance, g));
            }
    }
    return sum;
}

/* Radiance seen along the mirror direction r from x on the ball centred at P (radius R). */
vec3 mirror_radiance(const shade_ctx &c, vec3 x, vec3 r, vec3 P, double R)
{
    if (r.z > 0.0) {
        for (int i = 0; i < c.s->nlights; i++) {
            const scene_light *l = &c.s->lights[i];
            double t = (l->center.z - x.z) / r.z;
            if (!(t > 0)) continue;
            vec3 h = v3_add(x, v3_scale(r, t));
            if (std::fabs(h.x - l->center.x) <= 0.5 * l->size_x && std::fabs(h.y - l->center.y) <= 0.5 * l->size_y)
                return l->radiance;
        }
        return c.env;
    }
    if (r.z < 0.0) {
        vec3 y = v3_add(x, v3_scale(r, -x.z / r.z));
        y.z = 0.0;
        vec3 e = irradiance(c, y, v3(0, 0, 1), &P, R);
        return v3_mul(c.s->table.cloth_color, v3_add(e, c.env));
    }
    return c.env;
}

} // namespace

/* What the scene's sensor makes of a radiance in the 8-bit frame, decoded to linear (docs/camera.md,
 * "Sensor", without the noise): v = gain 2^exposure L per channel, clipped at the full well
 * (gain full_well / electrons), through the tone curve. A ball brighter than the full well is a
 * flat disc in the frame: its contrast's centroid is then its silhouette's, not towards the
 * lights (the break at 10^5 e-, full well 10^4: everything above 0.1 of full scale clips). */
static vec3 sensed(const scene_sensor &z, vec3 L)
{
    const double g = sensor_value_scale(&z), top = sensor_value_top(&z);
    auto f = [&](double x) { return sensor_tone_curve(z.tone, std::min(g * x, top)); };
    return v3(f(L.x), f(L.y), f(L.z));
}

/* The radiance the camera sees where the ray through image point (x, y) first meets ball `number`
 * (centre P, radius R, qc the conjugate of its orientation): (1 - F) albedo (E + environment) + F x
 * what the mirror ray meets, as the renderer shades it (common/shading.h); false where the ray
 * misses the ball. */
static bool ball_point_radiance(const shade_ctx &c, const camera_model &cam, int number, vec3 P, double R, quat qc,
                                double x, double y, vec3 *out)
{
    vec3 d = v3_norm(camera_dir(&cam, x, y));
    vec3 oc = v3_sub(cam.eye, P);
    double B = v3_dot(oc, d), C = v3_dot(oc, oc) - R * R, disc = B * B - C;
    if (!(disc > 0)) return false;
    const double t = -B - std::sqrt(disc);
    if (!(t > 0)) return false;
    vec3 X = v3_add(cam.eye, v3_scale(d, t));
    vec3 nn = v3_scale(v3_sub(X, P), 1.0 / R);
    const double cos_o = -v3_dot(nn, d);
    const double F = shading_fresnel_dielectric(cos_o, SHADING_BALL_IOR);
    vec3 alb = rt_ball_albedo_at(&c.pal, c.glyphs, number, q_rotate(qc, nn));
    vec3 L = v3_scale(v3_mul(alb, v3_add(irradiance(c, X, nn, nullptr, 0), c.env)), 1.0 - F);
    vec3 r = v3_add(d, v3_scale(nn, 2.0 * cos_o));
    *out = v3_add(L, v3_scale(mirror_radiance(c, X, r, P, R), F));
    return true;
}

/* The cloth's radiance where a ball centred at P stands, without the ball (as in the plate). */
static vec3 cloth_under(const shade_ctx &c, vec3 P)
{
    return v3_mul(c.s->table.cloth_color, v3_add(irradiance(c, v3(P.x, P.y, 0.0), v3(0, 0, 1), nullptr, 0), c.env));
}

shade_offsets shade_contrast_offsets(const scene *s, int index, const streak_prediction &p)
{
    shade_offsets out;
    const int n = p.nsamples;
    out.dx.assign((size_t)n, 0.0);
    out.dy.assign((size_t)n, 0.0);
    if (n < 1 || s->nlights < 1) return out;
    const scene_ball *b = &s->balls[index];
    const camera_model cam = camera_make(&s->camera);
    const shade_ctx c{s, s->environment, nullptr, rt_ball_palette_of(s->balls[index].number)};
    const scene_sensor &z = s->camera.sensor;
    const double R = b->radius;
    const int ni = std::min(n, SHADE_INSTANTS);
    std::vector<int> ks((size_t)ni);
    for (int j = 0; j < ni; j++) ks[(size_t)j] = ni > 1 ? (int)std::lround((double)j * (n - 1) / (ni - 1)) : 0;
    /* per modelled instant and grid point: the image point and the radiance, projected orthogonally
     * to the cloth's colour under the ball; the ball's colour is then their mean, as the plate
     * signal's is */
    struct pt {
        double x, y;
        vec3 l, lr; /* what the frame holds; the radiance before the sensor */
    };
    std::vector<std::vector<pt>> pts((size_t)ni);
    std::vector<double> mx((size_t)ni), my((size_t)ni);
    vec3 mean = v3(0, 0, 0), raw = v3(0, 0, 0);
    long nclip = 0;
    for (int j = 0; j < ni; j++) {
        const int k = ks[(size_t)j];
        vec3 P;
        quat q;
        scene_ball_pose(b, p.w[k], &P, &q);
        const double pc[3] = {P.x, P.y, P.z};
        double m[2], Q[3], A;
        if (streak_silhouette(&cam, pc, R, m, Q, &A) != 0) return out;
        mx[(size_t)j] = m[0];
        my[(size_t)j] = m[1];
        /* the cloth's colour where the ball stands, without the ball (as in the plate) */
        vec3 u = cloth_under(c, P);
        const vec3 u_img = sensed(z, u);
        vec3 u_raw = u;
        if (v3_len(u_raw) > 0) u_raw = v3_scale(u_raw, 1.0 / v3_len(u_raw));
        if (z.enabled) u = u_img;
        const double un = v3_len(u);
        if (un > 0) u = v3_scale(u, 1.0 / un);
        const double hx = std::sqrt(Q[0]), hy = std::sqrt(Q[2]);
        const quat qc = q_conj(q);
        for (int gy = 0; gy < SHADE_GRID; gy++)
            for (int gx = 0; gx < SHADE_GRID; gx++) {
                const double x = m[0] + hx * (2.0 * (gx + 0.5) / SHADE_GRID - 1.0);
                const double y = m[1] + hy * (2.0 * (gy + 0.5) / SHADE_GRID - 1.0);
                vec3 L;
                if (!ball_point_radiance(c, cam, b->number, P, R, qc, x, y, &L)) continue;
                /* the radiance for the contrast's size (plate_expected_chi2 scales it itself), and
                 * what the frame holds, for where the contrast lies */
                const vec3 Lr = v3_sub(L, v3_scale(u_raw, v3_dot(L, u_raw)));
                raw = v3_add(raw, Lr);
                if (z.enabled) {
                    const double g = sensor_value_scale(&z), top = sensor_value_top(&z);
                    nclip += g * std::max(L.x, std::max(L.y, L.z)) > top;
                    L = v3_sub(sensed(z, L), u_img);
                }
                L = v3_sub(L, v3_scale(u, v3_dot(L, u)));
                pts[(size_t)j].push_back(pt{x, y, L, Lr});
                mean = v3_add(mean, L);
            }
    }
    const double mn = v3_len(mean);
    if (!(mn > 0)) return out;
    size_t npt = 0;
    for (const auto &v : pts) npt += v.size();
    out.clipped = npt > 0 ? (double)nclip / (double)npt : 0.0;
    out.contrast[0] = raw.x / (double)npt;
    out.contrast[1] = raw.y / (double)npt;
    out.contrast[2] = raw.z / (double)npt;
    mean = v3_scale(mean, 1.0 / mn);
    const double rn = v3_len(raw);
    const vec3 rdir = rn > 0 ? v3_scale(raw, 1.0 / rn) : mean;
    std::vector<double> ox((size_t)ni, 0.0), oy((size_t)ni, 0.0);
    for (int j = 0; j < ni; j++) {
        double sw = 0, sx = 0, sy = 0, rw = 0, rw2 = 0;
        for (const pt &e : pts[(size_t)j]) {
            const double w = v3_dot(mean, e.l), wr = v3_dot(rdir, e.lr);
            sw += w;
            sx += w * e.x;
            sy += w * e.y;
            rw += wr;
            rw2 += wr * wr;
        }
        if (!(std::fabs(sw) > 0)) return out;
        if (rw2 > 0) out.spread += rw * rw / ((double)pts[(size_t)j].size() * rw2) / ni;
        ox[(size_t)j] = sx / sw - mx[(size_t)j];
        oy[(size_t)j] = sy / sw - my[(size_t)j];
    }
    for (int k = 0; k < n; k++) {
        int j = 0;
        while (j + 1 < ni && ks[(size_t)(j + 1)] < k) j++;
        const int k0 = ks[(size_t)j], k1 = ks[(size_t)std::min(j + 1, ni - 1)];
        const double f = k1 > k0 ? std::clamp((double)(k - k0) / (k1 - k0), 0.0, 1.0) : 0.0;
        const size_t j1 = (size_t)std::min(j + 1, ni - 1);
        out.dx[(size_t)k] = ox[(size_t)j] + f * (ox[j1] - ox[(size_t)j]);
        out.dy[(size_t)k] = oy[(size_t)j] + f * (oy[j1] - oy[(size_t)j]);
    }
    out.ok = true;
    return out;
}

} // namespace streak_internal

namespace streak_internal {

/* The contrast field of the plate forward model (plate_fwd_fit, streak_plate.cpp): at
 * SHADE_FIELD_INSTANTS instants of the exposure, the ball's radiance projected orthogonally to the
 * cloth's colour under it (what the frame holds) or, through the scene's sensor, less the cloth's
 * radiance and at the sensor's scale (shade_field.linear: the frame holds the tone of a pixel's
 * whole exposure, not the instants' tones, so the fit applies the curve after their sum), on a
 * G x G grid of cells over the silhouette's bounding box (zero where the cell's centre misses the
 * sphere). The cells are 0.2 px: at 0.3 px the model of a ball alone (the seed's 1 ball as a
 * white ball without a number, 576 spp, 0.25 s from rest) read its streak's end 0.053 px long on
 * average over six render seeds at sigma 0.040, and the same with each cell the mean of 2 x 2 or
 * 4 x 4 points of it (0.04 px); at 0.22 px and below within 0.01 px of the truth (between 0.25 and
 * 0.4 px it varies irregularly, 0 to 0.056 px, like aliasing with the pixel grid; docs/streak.md,
 * "The field's cells"). A silhouette over 38 px across (G's cap of 192) gets coarser cells. */
constexpr int SHADE_FIELD_INSTANTS = 65;
constexpr double SHADE_FIELD_CELL_PX = 0.2;

shade_field shade_contrast_field(const scene *s, int index, const streak_prediction &p)
{
    shade_field out;
    const int n = p.nsamples;
    if (n < 1) return out;
    const scene_ball *b = &s->balls[index];
    const camera_model cam = camera_make(&s->camera);
    /* the numbers' ink as the renderer draws it (the process's glyphs; without them, white discs):
     * a ball 40 px across shows its number's asymmetric ink, which moved the fit of a white disc
     * 0.2 px (the scan's no-sensor cell, docs/streak.md) */
    char gerr[256];
    const shade_ctx c{s, s->environment, rt_glyphs_get(nullptr, gerr, sizeof gerr), rt_ball_palette_of(s->balls[index].number)};
    const scene_sensor &z = s->camera.sensor;
    const double R = b->radius;
    const int ni = std::min(n, SHADE_FIELD_INSTANTS);
    /* through the sensor: the linear contrast at the sensor's scale, which plate_fwd_fit takes
     * through its tone curve after the instants' sum (sensed()'s v and top) */
    const double gs = sensor_value_scale(&z);
    out.linear = z.enabled != 0;
    out.tone = z.tone;
    out.top = z.enabled ? sensor_value_top(&z) : 0.0;
    out.ks.resize((size_t)ni);
    for (int j = 0; j < ni; j++) out.ks[(size_t)j] = ni > 1 ? (int)std::lround((double)j * (n - 1) / (ni - 1)) : 0;
    double hmax = 0;
    for (int k = 0; k < n; k++) hmax = std::max(hmax, std::sqrt(std::max(p.q[k][0], p.q[k][2])));
    const int G = std::clamp((int)std::ceil(2.0 * hmax / SHADE_FIELD_CELL_PX), 8, 192);
    out.G = G;
    out.cx.resize((size_t)ni);
    out.cy.resize((size_t)ni);
    out.hx.resize((size_t)ni);
    out.hy.resize((size_t)ni);
    out.f.assign((size_t)ni * (size_t)G * (size_t)G, v3(0, 0, 0));
    for (int j = 0; j < ni; j++) {
        const int k = out.ks[(size_t)j];
        vec3 P;
        quat q;
        scene_ball_pose(b, p.w[k], &P, &q);
        const double pc[3] = {P.x, P.y, P.z};
        double m[2], Q[3], A;
        if (streak_silhouette(&cam, pc, R, m, Q, &A) != 0) return out;
        vec3 u = cloth_under(c, P);
        const vec3 u_lin = u;
        const double un = v3_len(u);
        if (un > 0) u = v3_scale(u, 1.0 / un);
        /* Under a rolling shutter image row y is seen p.row_s (y - c_y) after the instant's world
         * time: the field is the frame's image of the ball, each grid row the ball posed at its own
         * time (its position and its spin: a shear of the silhouette and of the number on it), over
         * the box of the prediction's sheared silhouette (p.m, p.q: rolling_silhouette), half a
         * pixel wider. Without one, p.m and p.q are this silhouette's and every row the instant's. */
        const bool rolling = p.row_s != 0.0;
        if (rolling) {
            m[0] = p.m[k][0];
            m[1] = p.m[k][1];
            Q[0] = p.q[k][0];
            Q[2] = p.q[k][2];
        }
        /* a margin of a cell beyond the silhouette's half-widths */
        const double pad = rolling ? 0.5 : 0.0;
        const double hx = std::sqrt(Q[0]) * (1.0 + 2.0 / G) + pad, hy = std::sqrt(Q[2]) * (1.0 + 2.0 / G) + pad;
        out.cx[(size_t)j] = m[0];
        out.cy[(size_t)j] = m[1];
        out.hx[(size_t)j] = hx;
        out.hy[(size_t)j] = hy;
        quat qc = q_conj(q);
        vec3 *fj = &out.f[(size_t)j * (size_t)G * (size_t)G];
        for (int gy = 0; gy < G; gy++) {
            const double y = m[1] + hy * (2.0 * (gy + 0.5) / G - 1.0);
            if (rolling) {
                quat qr;
                scene_ball_pose(b, p.w[k] + p.row_s * (y - p.c[k][1]), &P, &qr);
                qc = q_conj(qr);
            }
            for (int gx = 0; gx < G; gx++) {
                const double x = m[0] + hx * (2.0 * (gx + 0.5) / G - 1.0);
                vec3 L;
                if (!ball_point_radiance(c, cam, b->number, P, R, qc, x, y, &L)) continue;
                if (z.enabled) L = v3_scale(v3_sub(L, u_lin), gs);
                else L = v3_sub(L, v3_scale(u, v3_dot(L, u)));
                fj[(size_t)gy * (size_t)G + (size_t)gx] = L;
            }
        }
    }
    out.ok = true;
    return out;
}

} // namespace streak_internal
