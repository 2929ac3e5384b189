#pragma once
// Threads (OpenMP) for the loops of a step. Every parallel loop writes each item's result into its
// own slot and combines the slots in a fixed order, so results are bit-identical for any thread
// count (docs/performance.md). The thread count is passed explicitly (no omp_set_num_threads).
#include <algorithm>

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace dda {

/// The threads a run uses: `requested` if > 0, else OpenMP's default, every core unless the
/// environment's OMP_NUM_THREADS says otherwise (omp_get_max_threads; a shared machine or a test
/// suite run in parallel sets OMP_NUM_THREADS=1); 1 without OpenMP.
inline int resolve_threads(int requested) {
#if defined(_OPENMP)
  if (requested > 0) return requested;
  const int n = omp_get_max_threads();
  return n > 0 ? n : 1;
#else
  (void)requested;
  return 1;
#endif
}

/// Index of the calling thread inside a parallel region (0 outside one, or without OpenMP).
inline int thread_index() {
#if defined(_OPENMP)
  return omp_get_thread_num();
#else
  return 0;
#endif
}

/// Loops with fewer items than this run on the calling thread: a parallel region costs a few
/// microseconds, more than a few dozen contacts' worth of work.
constexpr int kParallelMinItems = 64;

/// The same for the step's loops over blocks and over contacts outside detection, whose items
/// cost well under a microsecond each (a 12x12 block product, one contact's law): below these
/// counts a parallel region costs more than it saves (docs/performance.md). The loop over
/// off-diagonal runs counts as a block loop.
constexpr int kParallelMinBlocks = 128;
constexpr int kParallelMinContacts = 256;

/// The threads a loop of `items` items uses: 1 when it is short.
inline int loop_threads(int threads, long items, long min_items = kParallelMinItems) {
  return (threads > 1 && items >= min_items) ? threads : 1;
}

/// fn(i) for i in [0, n), on loop_threads(threads, n, min_items) threads, statically scheduled.
/// On one thread no parallel region is entered: libgomp allocates a team for every region of one
/// thread (a team of several is kept for the next region), and a steady step allocates nothing.
template <class Fn>
inline void parallel_for(long n, int threads, long min_items, Fn&& fn) {
  const int t = loop_threads(threads, n, min_items);
#if defined(_OPENMP)
  if (t > 1) {
#pragma omp parallel for schedule(static) num_threads(t)
    for (long i = 0; i < n; ++i) fn(i);
    return;
  }
#endif
  for (long i = 0; i < n; ++i) fn(i);
}

/// The same, dynamically scheduled in chunks of `chunk` items (items of uneven cost: contact pairs).
template <class Fn>
inline void parallel_for_dynamic(long n, int threads, long min_items, int chunk, Fn&& fn) {
  const int t = loop_threads(threads, n, min_items);
#if defined(_OPENMP)
  if (t > 1) {
#pragma omp parallel for schedule(dynamic, chunk) num_threads(t)
    for (long i = 0; i < n; ++i) fn(i);
    return;
  }
#endif
  (void)chunk;
  for (long i = 0; i < n; ++i) fn(i);
}

/// At most this many chunks in parallel_chunks (their partial results live on the stack).
constexpr int kMaxChunks = 64;

/// fn(begin, end, chunk) over at most kMaxChunks contiguous chunks of [0, n), one per thread:
/// for loops that combine partial results per chunk (in an order-independent way: integer sums,
/// maxima). Returns the number of chunks.
template <class Fn>
inline int parallel_chunks(long n, int threads, long min_items, Fn&& fn) {
  const int t = std::min(loop_threads(threads, n, min_items), kMaxChunks);
  if (t <= 1) {
    fn(0L, n, 0);
    return 1;
  }
#if defined(_OPENMP)
#pragma omp parallel for schedule(static, 1) num_threads(t)
#endif
  for (int c = 0; c < t; ++c) fn(n * c / t, n * (c + 1) / t, c);
  return t;
}

}  // namespace dda
