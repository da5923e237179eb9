/* fuzz.h — the entry every harness defines: libFuzzer's, called by libFuzzer (`make fuzz`, clang)
 * or by replay.c's main() over the saved corpus (`make test`, gcc with ASan/UBSan). */
#ifndef BREAKSHOT_FUZZ_H
#define BREAKSHOT_FUZZ_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#ifdef __cplusplus
}
#endif

#endif
