/* glyphs.h — number textures for the balls, drawn with a real font through OpenImageIO.
 *
 * rt_glyphs_make() draws the numbers 1..15 (6 and 9 underlined, as on real balls) centred in
 * square single-channel masks, size x size texels, row 0 at the top, 1 where there is ink.
 */
#ifndef BREAKSHOT_GLYPHS_H
#define BREAKSHOT_GLYPHS_H

#include <stddef.h>

#include "scene.h"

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

#ifdef __cplusplus
}
#endif

#endif
