/* preload.h — the one entry of the media module (media.h) that a program calls itself:
 * breakshot-streak --timing loads the image libraries before its clock starts.  Apart from
 * media.h so that a program's include path can hold it without the renderer's headers that
 * media.h needs (README, "Layout"). */
#ifndef BREAKSHOT_MEDIA_PRELOAD_H
#define BREAKSHOT_MEDIA_PRELOAD_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Load the module now (the stubs' first call would): 0, or ST_NOMEM / ST_IO with the reason in err.
 * For a program that times its first image read apart from the load (breakshot-streak --timing).
 * In a build that links the image code itself (the archives) it loads nothing and returns 0. */
int media_preload(char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
