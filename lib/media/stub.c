/* stub.c — the programs' and libbreakshot.so's side of the media module (media.h): functions named
 * as in common/image_io.h, common/glyphs.h and render/video.h that load libbreakshot-media.so.0 on
 * the first call that needs it (once per process, under a lock) and forward to it.
 *
 * The module is looked up by its soname through the dynamic loader, which searches the RUNPATH of
 * the object holding this code: $ORIGIN/../lib for a program, $ORIGIN for libbreakshot.so (the
 * Makefile sets both), so the build tree and an installed prefix each find their own copy; where
 * dlopen is interposed (AddressSanitizer's runtime calls it from its own object, whose RUNPATH is
 * not ours) the same two places are tried by path.
 * A module that cannot be loaded is an error of the call that needed it, never of the process:
 * ST_NOMEM when the memory (address space) for its libraries ran out, tried again on the next call,
 * else ST_IO, final; the loader's reason in err.
 */
#define _GNU_SOURCE /* dladdr */
#include <dlfcn.h>
#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "fileio.h"
#include "media.h"

static pthread_mutex_t g_lock = PTHREAD_MUTEX_INITIALIZER;
static const media_table *g_media;
static int g_failed;  /* a final failure: not the module, or not there */
static char g_why[512];

/* Did dlopen fail for want of memory (address space for the libraries' segments, say)? */
static int out_of_memory(int e, const char *why)
{
    return e == ENOMEM || strstr(why, "failed to map segment") || strstr(why, "annot allocate memory");
}

/* The file MEDIA_SONAME in the folder of file, under rel (a relative folder ending in '/', or ""). */
static int sibling(const char *file, const char *rel, char *out, size_t n)
{
    const char *slash = strrchr(file, '/');
    int len = snprintf(out, n, "%.*s/%s%s", (int)(slash - file), file, rel, MEDIA_SONAME);
    return len > 0 && (size_t)len < n;
}

/* Under g_lock: load the module; 0, or ST_NOMEM (tried again on the next call) or ST_IO. */
static int media_load(void)
{
    errno = 0;
    void *h = dlopen(MEDIA_SONAME, RTLD_NOW | RTLD_LOCAL);
    int e = errno;
    const char *why = h ? NULL : dlerror();
    snprintf(g_why, sizeof g_why, "cannot load the image module %s: %s", MEDIA_SONAME, why ? why : "unknown error");
    if (!h) { /* a dlopen interposed (AddressSanitizer's) searches another object's RUNPATH: the paths */
        char path[4096];
        Dl_info info;
        if (dladdr(&g_lock, &info) && info.dli_fname && strchr(info.dli_fname, '/') &&
            sibling(info.dli_fname, "", path, sizeof path))
            h = dlopen(path, RTLD_NOW | RTLD_LOCAL); /* libbreakshot.so: the module beside it */
        char exe[4096];
        ssize_t n = h ? -1 : readlink("/proc/self/exe", exe, sizeof exe - 1);
        if (n > 0) {
            exe[n] = '\0';
            if (sibling(exe, "../lib/", path, sizeof path)) h = dlopen(path, RTLD_NOW | RTLD_LOCAL); /* a program */
        }
    }
    if (!h) {
        if (out_of_memory(e, g_why)) return ST_NOMEM;
        g_failed = 1;
        return ST_IO;
    }
    const media_table *(*get)(void);
    *(void **)&get = dlsym(h, MEDIA_SYMBOL);
    const media_table *t = get ? get() : NULL;
    if (!t || t->abi != MEDIA_ABI) {
        snprintf(g_why, sizeof g_why, "%s: not the image module of this build (no %s of ABI %d)", MEDIA_SONAME,
                 MEDIA_SYMBOL, MEDIA_ABI);
        g_failed = 1;
        return ST_IO; /* kept loaded: its constructors have run, unloading buys nothing */
    }
    __atomic_store_n(&g_media, t, __ATOMIC_RELEASE);
    return 0;
}

/* The module's table, or NULL with the reason in err and the status in *code. */
static const media_table *media(int *code, char *err, size_t errlen)
{
    const media_table *m = __atomic_load_n(&g_media, __ATOMIC_ACQUIRE);
    if (m) return m;
    pthread_mutex_lock(&g_lock);
    int rc = g_media ? 0 : g_failed ? ST_IO : media_load();
    m = g_media;
    if (!m && err && errlen) snprintf(err, errlen, "%s", g_why);
    pthread_mutex_unlock(&g_lock);
    *code = rc;
    return m;
}

int media_preload(char *err, size_t errlen)
{
    int rc;
    return media(&rc, err, errlen) ? 0 : rc;
}

int image_io_read(const char *path, image_io_image *img, char *err, size_t errlen)
{
    memset(img, 0, sizeof *img);
    int rc;
    const media_table *m = media(&rc, err, errlen);
    return m ? m->image_io_read(path, img, err, errlen) : rc;
}

int image_io_read_interleaved(const char *path, const char *prefix, image_io_image *img, char *err, size_t errlen)
{
    memset(img, 0, sizeof *img);
    int rc;
    const media_table *m = media(&rc, err, errlen);
    return m ? m->image_io_read_interleaved(path, prefix, img, err, errlen) : rc;
}

int image_io_write_file(const char *path, const image_io_image *img, char *err, size_t errlen)
{
    int rc;
    const media_table *m = media(&rc, err, errlen);
    if (!m) {
        remove(path); /* the contract: on failure path is removed */
        return rc;
    }
    return m->image_io_write_file(path, img, err, errlen);
}

int rt_glyphs_make(rt_glyphs *g, char *err, size_t errlen)
{
    memset(g, 0, sizeof *g);
    int rc;
    const media_table *m = media(&rc, err, errlen);
    return m ? m->rt_glyphs_make(g, err, errlen) : rc == ST_NOMEM ? ST_NOMEM : -1;
}

void rt_glyphs_free(rt_glyphs *g)
{
    const media_table *m = __atomic_load_n(&g_media, __ATOMIC_ACQUIRE);
    if (m) m->rt_glyphs_free(g); /* without the module nothing was made */
}

const rt_glyphs *rt_glyphs_get(int *code, char *err, size_t errlen)
{
    int rc;
    const media_table *m = media(&rc, err, errlen);
    if (!m) {
        if (code) *code = rc == ST_NOMEM ? ST_NOMEM : -1;
        return NULL;
    }
    return m->rt_glyphs_get(code, err, errlen);
}

/* As in render/video.cpp; by the name alone, so that asking costs no module. */
int video_is_video(const char *path)
{
    return !strcmp(fileio_ext(path), "mp4") || !strcmp(fileio_ext(path), "gif");
}

int video_open(const char *tmp_path, double fps, int w, int h, video_writer **out, char *err, size_t errlen)
{
    *out = NULL;
    int rc;
    const media_table *m = media(&rc, err, errlen);
    return m ? m->video_open(tmp_path, fps, w, h, out, err, errlen) : rc;
}

/* A writer exists only once the module is loaded. */
int video_frame(video_writer *v, const uint8_t *rgb8, char *err, size_t errlen)
{
    return g_media->video_frame(v, rgb8, err, errlen);
}

int video_close(video_writer *v, char *err, size_t errlen)
{
    return g_media->video_close(v, err, errlen);
}

const char *video_codec(const video_writer *v) { return g_media->video_codec(v); }

int image_io_write8_file(const char *path, int w, int h, const uint8_t *rgb8, int quality, char *err, size_t errlen)
{
    int rc;
    const media_table *m = media(&rc, err, errlen);
    if (!m) {
        remove(path); /* as image_io_write_file: on failure path is removed */
        return rc;
    }
    return m->image_io_write8_file(path, w, h, rgb8, quality, err, errlen);
}

int image_io_write16_file(const char *path, int w, int h, const uint16_t *grey16, char *err, size_t errlen)
{
    int rc;
    const media_table *m = media(&rc, err, errlen);
    if (!m) {
        remove(path); /* as image_io_write_file: on failure path is removed */
        return rc;
    }
    return m->image_io_write16_file(path, w, h, grey16, err, errlen);
}
