// glyphs.cpp — thin C++ adapter: OpenImageIO's text rendering (FreeType) makes the number masks.
#include "glyphs.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cstdio>
#include <pthread.h>
#include <cstdlib>
#include <cstring>
#include <string>
#include <new>
#include <unistd.h>

#include "status.h"

namespace {

const char *font_path()
{
    static const char *candidates[] = {
        "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf",
        "/usr/share/fonts/truetype/dejavu/DejaVuSansCondensed-Bold.ttf",
    };
    for (const char *c : candidates)
        if (access(c, R_OK) == 0) return c;
    return nullptr;
}

} // namespace

static int glyphs_make(rt_glyphs *g, char *err, size_t errlen)
{
    std::memset(g, 0, sizeof *g);
    g->size = RT_GLYPH_SIZE;
    const char *font = font_path();
    if (!font) {
        std::snprintf(err, errlen, "no font found for the ball numbers (install fonts-dejavu-core)");
        return -1;
    }
    const int n = RT_GLYPH_SIZE;
    for (int num = 1; num <= 15; num++) {
        OIIO::ImageSpec spec(n, n, 1, OIIO::TypeDesc::FLOAT);
        OIIO::ImageBuf buf(spec);
        OIIO::ImageBufAlgo::zero(buf);
        std::string text = std::to_string(num);
        int fontsize = num < 10 ? 66 : 54;
        float white = 1.0f;
        bool ok = OIIO::ImageBufAlgo::render_text(buf, n / 2, n / 2, text, fontsize, font, white,
                                                  OIIO::ImageBufAlgo::TextAlignX::Center,
                                                  OIIO::ImageBufAlgo::TextAlignY::Center);
        if (!ok) {
            std::snprintf(err, errlen, "cannot draw ball number %d with font %s: %s", num, font,
                          buf.geterror().c_str());
            rt_glyphs_free(g);
            return -1;
        }
        if (num == 6 || num == 9) { // the underline that tells 6 from 9
            OIIO::ROI bar(n / 2 - 16, n / 2 + 16, n / 2 + 27, n / 2 + 33, 0, 1, 0, 1);
            OIIO::ImageBufAlgo::fill(buf, white, bar);
        }
        g->mask[num] = static_cast<float *>(std::malloc(sizeof(float) * n * n));
        if (!g->mask[num]) {
            std::snprintf(err, errlen, "out of memory drawing the ball numbers");
            rt_glyphs_free(g);
            return ST_NOMEM;
        }
        buf.get_pixels(OIIO::ROI(0, n, 0, n, 0, 1, 0, 1), OIIO::TypeDesc::FLOAT, g->mask[num]);
    }
    return 0;
}

extern "C" int rt_glyphs_make(rt_glyphs *g, char *err, size_t errlen)
{
    try {
        return glyphs_make(g, err, errlen);
    } catch (const std::bad_alloc &) { // OpenImageIO's own allocations
        rt_glyphs_free(g);
        std::snprintf(err, errlen, "out of memory drawing the ball numbers");
        return ST_NOMEM;
    }
}

namespace {

rt_glyphs g_glyphs;
int g_glyphs_rc = 1; // 1: not made yet
char g_glyphs_err[512];
pthread_mutex_t g_glyphs_lock = PTHREAD_MUTEX_INITIALIZER;

} // namespace

extern "C" const rt_glyphs *rt_glyphs_get(int *code, char *err, size_t errlen)
{
    pthread_mutex_lock(&g_glyphs_lock);
    // made once; a failure for want of memory is tried again on the next call, any other
    // failure (no font) is final
    if (g_glyphs_rc == 1 || g_glyphs_rc == ST_NOMEM) g_glyphs_rc = rt_glyphs_make(&g_glyphs, g_glyphs_err, sizeof g_glyphs_err);
    const int rc = g_glyphs_rc;
    if (rc != 0) std::snprintf(err, errlen, "%s", g_glyphs_err);
    pthread_mutex_unlock(&g_glyphs_lock);
    if (code) *code = rc;
    return rc == 0 ? &g_glyphs : nullptr;
}

extern "C" void rt_glyphs_free(rt_glyphs *g)
{
    for (float *&m : g->mask) {
        std::free(m);
        m = nullptr;
    }
}
