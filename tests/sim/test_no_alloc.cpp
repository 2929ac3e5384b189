// [alloc] A steady step allocates nothing on the heap: scratch and contact arrays are reused from
// step to step (docs/performance.md, "No allocation in a steady step").
//
// How allocations are counted: this translation unit replaces malloc, calloc, realloc, free,
// memalign, aligned_alloc and posix_memalign of the test executable (the executable's definitions
// interpose on libc's for the whole process, libdda and libstdc++'s operator new included) with
// counting forwarders to glibc's __libc_* entry points; glibc 2.34+ has no malloc hooks. Under
// AddressSanitizer (which owns malloc) the sanitizer's own hooks count instead. Counting is on only
// between start() and stop().
// The scenes use the CG solver (`solver cg`), which allocates nothing once warm; CHOLMOD
// allocates inside its factorisation on every solve, which no caller can prevent.
#include <catch2/catch.hpp>

#include <execinfo.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>

#include "sim/simulation.h"
#include "util/parallel.h"
#include "../sim_fixtures.h"

namespace {

std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
std::atomic<bool> g_tracing{false};  // inside a traced allocation (backtrace may allocate)

// With DDA_ALLOC_TRACE set, each counted allocation prints its call stack on stderr (to find it).
void trace() {
  if (!std::getenv("DDA_ALLOC_TRACE") || g_tracing.exchange(true)) return;
  void* frames[16];
  const int n = backtrace(frames, 16);
  backtrace_symbols_fd(frames, n, 2);
  const char sep[] = "----\n";
  if (write(2, sep, sizeof sep - 1) < 0) {
  }
  g_tracing = false;
}

inline void count() {
  if (!g_counting.load(std::memory_order_relaxed)) return;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  trace();
}

}  // namespace

#if defined(__SANITIZE_ADDRESS__)
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void asan_malloc_hook(const volatile void*, std::size_t) { count(); }
const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(asan_malloc_hook, nullptr);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  count();
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) {
  count();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  count();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  count();
  void* p = __libc_memalign(a, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}
#endif

using namespace dda;
using namespace dda::testing;

namespace {

/// Heap allocations (any thread) made by `steps` steps of `sim`.
long allocations_in_steps(Simulation& sim, int steps) {
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < steps; ++k) sim.step();
  g_counting = false;
  return g_allocations.load();
}

RunControl resting_control(int threads) {
  RunControl rc;
  rc.time_step = 5e-4;
  rc.steps = 1000;
  rc.gravity = Vec3(0, 0, -9.8);
  rc.solver = SolverChoice::BlockJacobiCG;
  rc.threads = threads;
  return rc;
}

}  // namespace

TEST_CASE("no allocation: the counter sees an allocation (the test can fail)", "[alloc][sim]") {
  g_allocations = 0;
  g_counting = true;
  void* volatile p = std::malloc(24);
  std::free(p);
  int* volatile q = new int(3);
  delete q;
  g_counting = false;
  CHECK(g_allocations.load() >= 2);
}

TEST_CASE("no allocation: a cube at rest on flat terrain, steps after warm-up allocate nothing", "[alloc][sim]") {
  for (int threads : {1, 2}) {
    Scene s = table1_scene(30);
    s.terrain = make_terrain(6, 6, 1.0, -3, -3, [](double, double) { return 0.0; });
    Block b;
    b.name = "cube";
    b.material = 0;
    b.shape = box(Vec3(-0.5, -0.5, 0), Vec3(0.5, 0.5, 1));
    s.blocks.push_back(b);
    Simulation sim(s, resting_control(threads));
    for (int k = 0; k < 100; ++k) sim.step();  // warm-up: storage grows to its steady size
    INFO(threads << " threads");
    REQUIRE(sim.contacts().size() > 0);
    CHECK(allocations_in_steps(sim, 200) == 0);
  }
}

TEST_CASE("no allocation: three touching cubes at rest on an inclined OBT, steady steps allocate nothing",
          "[alloc][sim]") {
  for (int threads : {1, 2}) {
    Scene s = table1_scene(30);  // tan 30 deg = 0.58 > slope 0.1: they hold
    const double slope = 0.1;
    s.terrain = make_terrain(8, 8, 1.0, -4, -4, [&](double x, double) { return slope * x; });
    for (int k = 0; k < 3; ++k) {
      Block b;
      b.name = "cube" + std::to_string(k);
      b.material = 0;
      // side by side across the slope, faces touching; each sheared onto the incline
      b.shape = box(Vec3(-0.5, -1.5 + k, 0), Vec3(0.5, -0.5 + k, 1));
      for (Vec3& v : b.shape.vertices) v.z() += slope * v.x();
      s.blocks.push_back(b);
    }
    Simulation sim(s, resting_control(threads));
    for (int k = 0; k < 200; ++k) sim.step();
    INFO(threads << " threads");
    bool block_pair = false;
    for (const ContactRecord& c : sim.contacts()) block_pair = block_pair || c.geom.block_j >= 0;
    REQUIRE(block_pair);  // the system has off-diagonal blocks: CG, not the block-diagonal solve
    CHECK(allocations_in_steps(sim, 200) == 0);
  }
}

TEST_CASE("no allocation: 144 cubes at rest on flat terrain, on 2 threads (parallel loops), allocate nothing",
          "[alloc][sim]") {
  // Enough blocks and contacts that every parallel loop of the step runs on 2 threads (a team of
  // libgomp threads is kept from region to region; one of one thread would be allocated): at
  // least kParallelMinBlocks blocks and kParallelMinContacts contacts (util/parallel.h).
  Scene s = table1_scene(30);
  s.terrain = make_terrain(28, 28, 1.0, -14, -14, [](double, double) { return 0.0; });
  for (int k = 0; k < 144; ++k) {
    Block b;
    b.name = "cube" + std::to_string(k);
    b.material = 0;
    const double x = -12 + 2 * (k % 12), y = -12 + 2 * (k / 12);
    b.shape = box(Vec3(x, y, 0), Vec3(x + 1, y + 1, 1));
    s.blocks.push_back(b);
  }
  Simulation sim(s, resting_control(2));
  REQUIRE(sim.threads() == 2);
  for (int k = 0; k < 100; ++k) sim.step();
  REQUIRE(sim.contacts().size() >= static_cast<size_t>(kParallelMinContacts));
  CHECK(allocations_in_steps(sim, 100) == 0);
}
