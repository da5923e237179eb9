/* wrap.cpp — fault injection for the $(BUILD)/fault programs (SQLite's way: the n-th allocation
 * fails). The programs are linked with -Wl,--wrap=malloc,... so that every call to malloc, calloc,
 * realloc, strdup and operator new made from OUR objects comes here; allocations made inside the
 * shared libraries (libc's own getline/fopen, libfyaml, OpenImageIO, OpenCV, libgomp) do not, so
 * their out-of-memory paths are out of reach and are not tested here.
 *
 * BREAKSHOT_FAIL_ALLOC=n: the n-th counted allocation fails (returns NULL, or throws
 * std::bad_alloc from operator new), once; all others succeed. When it happens, the file named by
 * BREAKSHOT_FAIL_MARK is created, so that the driver (run.sh) knows the n-th allocation was reached
 * and the program must then have failed cleanly. Without BREAKSHOT_FAIL_ALLOC nothing fails;
 * BREAKSHOT_ALLOC_COUNT=1 prints the number of allocations counted at exit. */
#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <new>

#include <fcntl.h>
#include <unistd.h>

extern "C" {
void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t size);
void *__real_realloc(void *p, size_t n);
char *__real_strdup(const char *s);
void *__real__Znwm(size_t n);
void *__real__Znam(size_t n);
void *__real__ZnwmRKSt9nothrow_t(size_t n, const std::nothrow_t &);
void *__real__ZnamRKSt9nothrow_t(size_t n, const std::nothrow_t &);
}

namespace {

std::atomic<long> g_count{0};
std::atomic<long> g_fail_at{-1}; /* -1: not read yet; 0: never fail */
std::atomic<bool> g_armed{false};

/* Counting starts when the program's own start-up does: the shared libraries' initialisers run
 * before it, and they may call template code (a std::vector<std::string> growing) that the
 * dynamic linker binds to the copy in our executable, so it would pass through the wrappers. */
__attribute__((constructor(101))) void arm() { g_armed.store(true); }

bool fail_now()
{
    if (!g_armed.load(std::memory_order_relaxed)) return false;
    long at = g_fail_at.load(std::memory_order_relaxed);
    if (at < 0) {
        const char *e = getenv("BREAKSHOT_FAIL_ALLOC"); /* getenv does not allocate */
        at = e ? atol(e) : 0;
        if (at < 0) at = 0;
        g_fail_at.store(at, std::memory_order_relaxed);
    }
    long n = g_count.fetch_add(1) + 1;
    if (at == 0 || n != at) return false;
    const char *mark = getenv("BREAKSHOT_FAIL_MARK");
    if (mark) {
        int fd = open(mark, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) close(fd);
    }
    return true;
}

/* BREAKSHOT_ALLOC_COUNT=1: print how many allocations were counted, at exit (for run.sh's figures) */
struct report_count {
    ~report_count()
    {
        if (getenv("BREAKSHOT_ALLOC_COUNT")) {
            char buf[64];
            int len = snprintf(buf, sizeof buf, "allocations counted: %ld\n", g_count.load());
            if (len > 0 && write(2, buf, (size_t)len) < 0) return;
        }
    }
} g_report;

} // namespace

extern "C" void *__wrap_malloc(size_t n) { return fail_now() ? nullptr : __real_malloc(n); }
extern "C" void *__wrap_calloc(size_t n, size_t size) { return fail_now() ? nullptr : __real_calloc(n, size); }
extern "C" void *__wrap_realloc(void *p, size_t n) { return fail_now() ? nullptr : __real_realloc(p, n); }
extern "C" char *__wrap_strdup(const char *s) { return fail_now() ? nullptr : __real_strdup(s); }
extern "C" void *__wrap__Znwm(size_t n)
{
    if (fail_now()) throw std::bad_alloc();
    return __real__Znwm(n);
}
extern "C" void *__wrap__Znam(size_t n)
{
    if (fail_now()) throw std::bad_alloc();
    return __real__Znam(n);
}
extern "C" void *__wrap__ZnwmRKSt9nothrow_t(size_t n, const std::nothrow_t &t)
{
    return fail_now() ? nullptr : __real__ZnwmRKSt9nothrow_t(n, t);
}
extern "C" void *__wrap__ZnamRKSt9nothrow_t(size_t n, const std::nothrow_t &t)
{
    return fail_now() ? nullptr : __real__ZnamRKSt9nothrow_t(n, t);
}
