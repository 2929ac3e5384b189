// Hidden timing check of ContactDetector::detect on a BLK scene (for profiling the narrow phase):
//   DDA_PERF_BLK=site.blk DDA_PERF_CTL=0.78 dda_tests "[.contact-perf]"
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <vector>

#include "contact/detector.h"
#include "io/blk.h"

using namespace dda;

TEST_CASE("detect() timing on a BLK scene", "[.contact-perf]") {
  const char* blk = std::getenv("DDA_PERF_BLK");
  if (!blk) return;
  const Scene scene = read_blk(blk);
  ContactDetector det(scene);
  DetectionSettings set;
  if (const char* c = std::getenv("DDA_PERF_CTL")) set.ctl = std::atof(c);
  std::vector<Polyhedron> cur;
  for (const Block& b : scene.blocks) cur.push_back(b.shape);
  std::vector<double> t;
  size_t n = 0;
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < 3) {
    const auto t0 = std::chrono::steady_clock::now();
    n = det.detect(cur, set).size();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  WARN(n << " contacts; detect median " << 1e3 * t[t.size() / 2] << " ms, min " << 1e3 * t.front() << " ms, "
         << t.size() << " calls");
}
