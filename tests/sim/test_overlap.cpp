// deepest_overlap: the geometric penetration measure behind "no block deeper than 1 % of its size
// in the terrain or another block" (start-of-run check, dda-post's per-frame maximum).
#include <catch2/catch.hpp>

#include <cmath>

#include "sim/overlap.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

TEST_CASE("overlap: a cube sunk into flat and inclined terrain is as deep as its lowest corner's distance to the surface",
          "[sim][overlap]") {
  // Flat terrain z = 0, 1 m cells; a 1 m cube with its base 0.3 m below the surface.
  const Terrain flat = make_terrain(10, 10, 1.0, 0, 0, [](double, double) { return 0.0; });
  const std::vector<std::string> names = {"a", "b"};
  Overlap o = deepest_overlap(&flat, {box({4.2, 4.3, -0.3}, {5.2, 5.3, 0.7})}, names);
  CHECK(o.depth == Approx(0.3).epsilon(1e-12));
  CHECK(o.block_i == 0);
  CHECK(o.block_j == Overlap::kTerrainIndex);
  // Resting exactly on it: no overlap.
  o = deepest_overlap(&flat, {box({4.2, 4.3, 0}, {5.2, 5.3, 1})}, names);
  CHECK(o.depth == 0);
  // A 30 degree plane rising along x: the box's uphill lower corner is 0.2 m vertically below it,
  // 0.2 cos 30 deg from it (the normal depth); its downhill corners are above the surface.
  const double k = std::tan(M_PI / 6);
  const Terrain slope = make_terrain(10, 10, 1.0, 0, 0, [k](double x, double) { return k * x; }, 20);
  const Vec3 corner(5.1, 5.2, k * 5.1 - 0.2);
  o = deepest_overlap(&slope, {box(corner - Vec3(0.5, 0, 0), corner + Vec3(0, 0.5, 3))}, names);
  CHECK(o.depth == Approx(0.2 * std::cos(M_PI / 6)).epsilon(1e-9));
}

TEST_CASE("overlap: a terrain peak poking into a block's base counts, although no block vertex is below the surface",
          "[sim][overlap]") {
  // Flat at 0 except one vertex at (5, 5) raised to 0.25; a 2 m box resting on z = 0 around it.
  const Terrain tent = make_terrain(10, 10, 1.0, 0, 0, [](double x, double y) {
    return (std::abs(x - 5) < 1e-9 && std::abs(y - 5) < 1e-9) ? 0.25 : 0.0;
  });
  const Overlap o = deepest_overlap(&tent, {box({4.1, 4.1, 0}, {6.1, 6.1, 2})}, {"a"});
  CHECK(o.depth == Approx(0.25).epsilon(1e-12));
  CHECK(o.what == "block a and the terrain");
}

TEST_CASE("overlap: two cubes that overlap by 0.1 m along x", "[sim][overlap]") {
  const Polyhedron a = box({0, 0, 0}, {1, 1, 1}), b = box({0.9, 0.2, 0.3}, {1.9, 1.2, 1.3});
  const Overlap o = deepest_overlap(nullptr, {a, b}, {"a", "b"});
  CHECK(o.depth == Approx(0.1).epsilon(1e-12));
  CHECK(o.what == "blocks a and b");
  // Apart by 1 mm: none.
  const Polyhedron c = box({1.001, 0.2, 0.3}, {2.001, 1.2, 1.3});
  CHECK(deepest_overlap(nullptr, {a, c}, {"a", "c"}).depth == 0);
}

TEST_CASE("overlap: a cube 0.15 m into the second of two obstacles, which stand in the terrain and in each other",
          "[sim][overlap][obstacles]") {
  // Facts: a block in an obstacle is measured like a block in a block and names the obstacle; an
  // obstacle's footing in the terrain and two obstacles crossing are not overlaps.
  const Terrain flat = make_terrain(10, 10, 1.0, 0, 0, [](double, double) { return 0.0; });
  const std::vector<Polyhedron> obstacles = {box({5, 1, -1}, {5.5, 9, 3}), box({4, 6.85, -1}, {9, 7.35, 3})};
  Overlap o = deepest_overlap(&flat, {box({2, 6, 0}, {3, 7, 1}), box({3.5, 6, 0}, {4.5, 7, 1})}, {"a", "b"}, obstacles,
                              {"wall", "dam"});
  CHECK(o.depth == Approx(0.15).epsilon(1e-12));
  CHECK(o.block_i == 1);
  CHECK(o.block_j == Overlap::kObstacleIndex);
  CHECK(o.obstacle == 1);
  CHECK(o.what == "block b and obstacle dam");
  // b moved clear of the dam: nothing left (wall and dam cross, both stand 1 m deep in the ground)
  o = deepest_overlap(&flat, {box({2, 6, 0}, {3, 7, 1}), box({3.5, 5.5, 0}, {4.5, 6.5, 1})}, {"a", "b"}, obstacles,
                      {"wall", "dam"});
  CHECK(o.depth == 0);
}
