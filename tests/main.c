/* main.c — the test runner's entry point.
 *
 * Criterion runs every test in a worker process of its own; this process only schedules them and
 * collects the results, and runs no project code. Under the sanitizers each worker checks for
 * leaks when it exits and writes any report to the log folder the Makefile names (ASAN_OPTIONS
 * log_path); `make test-asan` fails when a report exists. This runner itself ends with _exit, so
 * that LeakSanitizer does not check it: Debian's libcriterion 2.4.1 leaks a 48-byte block in its
 * runner now and then (seen in CI), which is not ours to fix and must not fail the build.
 * Every test gets a default timeout. */
#include <criterion/criterion.h>
#include <stdio.h>
#include <unistd.h>

int main(int argc, char *argv[])
{
    struct criterion_test_set *tests = criterion_initialize();
    /* No test may hang CI: a test without its own timeout gets this one (the slowest take well
     * under a minute under the sanitizers; --timeout on the command line overrides it). */
    criterion_options.timeout = 300.0;
    int status = 0;
    if (criterion_handle_args(argc, argv, true)) status = !criterion_run_all_tests(tests);
    criterion_finalize(tests);
    fflush(stdout);
    fflush(stderr);
    _exit(status);
}
