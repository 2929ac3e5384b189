// One libFuzzer harness per reader: this file is compiled once per target with
// -DDDA_FUZZ_TARGET="<name>" (fuzz/CMakeLists.txt). A non-InputError exception aborts, so
// libFuzzer keeps the input as a crash.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  try {
    dda::fuzz::accepts_or_refuses(DDA_FUZZ_TARGET, input);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz %s: exception other than InputError: %s\n", DDA_FUZZ_TARGET, e.what());
    std::abort();
  }
  return 0;
}
