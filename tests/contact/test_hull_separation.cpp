// [contact] The early stop of hull_separation (judge_depth asks only whether the separation
// exceeds a threshold): the same answer to that question as the full search, on random pairs of
// boxes that overlap, touch or lie apart.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "contact/block_frame.h"
#include "contact/depth_judgement.h"
#include "contact/topology.h"

using namespace dda;

namespace {

/// A box of size s, turned by R about its centre, centred at c (faces counter-clockwise from outside).
Polyhedron box(const Vec3& s, const Mat3& R, const Vec3& c) {
  Polyhedron p;
  for (int k = 0; k < 8; ++k) {
    const Vec3 corner((k & 1 ? 0.5 : -0.5) * s.x(), (k & 2 ? 0.5 : -0.5) * s.y(), (k & 4 ? 0.5 : -0.5) * s.z());
    p.vertices.push_back(c + R * corner);
  }
  p.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  return p;
}

}  // namespace

TEST_CASE("hull_separation with a stop answers 'above the stop?' as the full search does", "[contact][depth]") {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> U(0, 1);
  auto rotation = [&] {
    const Vec3 axis = Vec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5).normalized();
    return Mat3(Eigen::AngleAxisd(6.283185307179586 * U(rng), axis).toRotationMatrix());
  };
  long early = 0, above = 0, below = 0;
  for (int n = 0; n < 2000; ++n) {
    const Polyhedron a = box(Vec3(1 + U(rng), 1 + U(rng), 1 + U(rng)), rotation(), Vec3::Zero());
    const Polyhedron b = box(Vec3(1 + U(rng), 1 + U(rng), 1 + U(rng)), rotation(),
                             2.5 * U(rng) * Vec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5).normalized());
    const Topology ta = build_topology(a), tb = build_topology(b);
    BlockFrame fa, fb;
    fa.prepare(a, ta);
    fb.prepare(b, tb);
    const double full = hull_separation(fa, fb);
    for (int k = 0; k < 4; ++k) {
      const double stop = full + (U(rng) - 0.5) * 0.5;  // around the full value: both answers occur
      const double part = hull_separation(fa, fb, stop);
      INFO("pair " << n << ": full " << full << ", stop " << stop << ", with stop " << part);
      REQUIRE((part > stop) == (full > stop));
      REQUIRE(part <= full);
      if (!(full > stop)) REQUIRE(part == full);  // no stop taken: every axis, the same value
      if (part < full) ++early;
      (full > stop ? above : below) += 1;
    }
  }
  // Not vacuous: the stop is taken often, and both answers occur.
  CHECK(early > 1000);
  CHECK(above > 1000);
  CHECK(below > 1000);
}
