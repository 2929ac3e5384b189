#pragma once
// Heap settings for long runs (executables call this first thing in main).
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace dda {

/// Each DDA step builds and frees contact lists and the system matrix. By default glibc gives the
/// top of the heap back to the kernel and faults it in again at the next step: about 10 % of a
/// run went to system time. Keep up to 512 MiB of freed memory instead.
inline void keep_freed_heap() {
#if defined(__GLIBC__)
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  mallopt(M_TOP_PAD, 64 << 20);
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
#endif
}

}  // namespace dda
