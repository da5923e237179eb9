/* glyphs.h — number textures for the balls, drawn with a real font through OpenImageIO.
 *
 * rt_glyphs_make() draws the numbers 1..15 (6 and 9 underlined, as on real balls) centred in
 * square single-channel masks, size x size texels, row 0 at the top, 1 where there is ink.
 * rt_glyph_ink() reads a mask as the renderer textures a ball's disc with it (render/balls.c) and
 * the streak verifier's forward model shades it (streak/streak_shade.cpp); rt_ball_albedo_at()
 * is the whole surface (body, band, discs and their ink) for both: one definition.
 */
#ifndef BREAKSHOT_GLYPHS_H
#define BREAKSHOT_GLYPHS_H

#include <math.h>
#include <stddef.h>

#include "scene.h"
#include "shading.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RT_GLYPH_SIZE 96

typedef struct {
    int size;
    float *mask[SCENE_MAX_BALLS]; /* mask[n] for n = 1..15; mask[0] is NULL (the cue ball has no number) */
} rt_glyphs;

/* 0, ST_NOMEM when memory ran out, or -1 (no font, or the text could not be drawn). */
int rt_glyphs_make(rt_glyphs *g, char *err, size_t errlen);
void rt_glyphs_free(rt_glyphs *g);

/* The glyphs of the process: made on the first call (under a lock, safe from any number of
 * threads at once), kept until the process ends and shared read-only by every render. NULL with
 * rt_glyphs_make's code in *code (code may be NULL) and the reason in err if they could not be
 * made. Out of memory is tried again on the next call; any other failure is final. */
const rt_glyphs *rt_glyphs_get(int *code, char *err, size_t errlen);

/* The ink of ball `number`'s glyph at (u, v) in [-1, 1] across its disc, v up (bilinear between
 * texel centres at (i + 0.5) / size; 0 outside the mask and for a number without a glyph); may
 * exceed 1 by rounding: callers clamp. */
static inline double rt_glyph_ink(const rt_glyphs *g, int number, double u, double v)
{
    const float *m = number > 0 && number < SCENE_MAX_BALLS ? g->mask[number] : NULL;
    if (!m) return 0.0;
    int n = g->size;
    double x = (0.5 + 0.5 * u) * n - 0.5, y = (0.5 - 0.5 * v) * n - 0.5;
    int ix = (int)floor(x), iy = (int)floor(y);
    double fx = x - ix, fy = y - iy;
    double acc = 0.0;
    for (int dy = 0; dy < 2; dy++)
        for (int dx = 0; dx < 2; dx++) {
            int xx = ix + dx, yy = iy + dy;
            if (xx < 0 || yy < 0 || xx >= n || yy >= n) continue;
            double w = (dx ? fx : 1.0 - fx) * (dy ? fy : 1.0 - fy);
            acc += w * (double)m[yy * n + xx];
        }
    return acc;
}

/* A ball's linear colours: its body (white for the cue ball and the stripes), a stripe's band, and
 * the white of the discs under its number (common/shading.h's set). */
typedef struct {
    vec3 base, band, white;
} rt_ball_palette;

static inline rt_ball_palette rt_ball_palette_of(int number)
{
    const int n8 = number == 0 ? 0 : number > 8 ? number - 8 : number;
    rt_ball_palette p;
    p.base = shading_ball_colour(number > 8 ? 0 : n8);
    p.band = shading_ball_colour(n8);
    p.white = shading_ball_colour(0);
    return p;
}

/* The albedo of ball `number` (palette p, rt_ball_palette_of) at the unit direction d of its own
 * frame (docs/scene-format.md's layout, common/shading.h): the number discs about -y and +y, white
 * under the glyph's ink (g NULL: no ink), the number reading the right way round from outside
 * (u the reader's right); a stripe ball's band within SHADING_BAND_SIN of the equator of z; the
 * cue ball white all over. */
static inline vec3 rt_ball_albedo_at(const rt_ball_palette *p, const rt_glyphs *g, int number, vec3 d)
{
    if (number == 0) return p->base;
    if (fabs(d.y) > SHADING_DISC_COS) {
        if (!g) return p->white;
        const double u = d.y < 0.0 ? d.x : -d.x;
        const double ink = rt_glyph_ink(g, number, u / SHADING_DISC_SIN, d.z / SHADING_DISC_SIN);
        return v3_lerp(p->white, v3(SHADING_INK_ALBEDO, SHADING_INK_ALBEDO, SHADING_INK_ALBEDO), ink > 1.0 ? 1.0 : ink);
    }
    if (number > 8) return fabs(d.z) < SHADING_BAND_SIN ? p->band : p->base;
    return p->base;
}

#ifdef __cplusplus
}
#endif

#endif
