// [sim][start-check] The start check refuses every overlap beyond the allowance (1 % of the contact
// tolerance), also those no vertex reveals: face-aligned boxes overlapping by a slab, exact copies.
#include <catch2/catch.hpp>

#include "sim/validate_run.h"
#include "util/error.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

namespace {
Scene two_boxes(const Vec3& shift) {
  Scene s = table1_scene(20);
  s.blocks.push_back({"a", 0, box(Vec3(0, 0, 0), Vec3(1, 1, 1))});
  s.blocks.push_back({"b", 0, box(Vec3(0, 0, 0) + shift, Vec3(1, 1, 1) + shift)});
  return s;
}
}  // namespace

TEST_CASE("start check: face-aligned boxes overlapping by a 0.1 m slab are refused", "[sim][start-check]") {
  // Every vertex of each box lies on the other's boundary; a face centre is 0.1 m deep.
  RunControl rc;
  const Scene s = two_boxes(Vec3(0.9, 0, 0));
  CHECK_THROWS_WITH(validate_scene_for_run(s, rc, "s.blk"), Catch::Contains("blocks a and b overlap by 0.1 m"));
}

TEST_CASE("start check: a block that is an exact copy of another is refused", "[sim][start-check]") {
  RunControl rc;
  const Scene s = two_boxes(Vec3(0, 0, 0));
  CHECK_THROWS_WITH(validate_scene_for_run(s, rc, "s.blk"), Catch::Contains("blocks a and b overlap by 0.5 m"));
}

TEST_CASE("start check: boxes that touch face to face, or overlap within the allowance, are accepted",
          "[sim][start-check]") {
  RunControl rc;
  CHECK_NOTHROW(validate_scene_for_run(two_boxes(Vec3(1, 0, 0)), rc, "s.blk"));
  CHECK_NOTHROW(validate_scene_for_run(two_boxes(Vec3(1 - 1e-5, 0, 0)), rc, "s.blk"));  // CTL 0.05: allowance 5e-4
}

namespace {
// A 1 m cube a on a flat OBT (z = 0) and a wall standing 1 m deep in the ground.
Scene cube_and_wall(double wall_x0) {
  Scene s = table1_scene(20);
  s.terrain = make_terrain(12, 8, 0.5, 0, 0, [](double, double) { return 0.0; });
  s.blocks.push_back({"a", 0, box(Vec3(1, 1, 0), Vec3(2, 2, 1))});
  s.obstacles.push_back({"wall", 0, box(Vec3(wall_x0, 0.5, -1), Vec3(wall_x0 + 0.5, 3.5, 2))});
  return s;
}
}  // namespace

TEST_CASE("start check: a block starting 0.2 m inside an obstacle is refused, naming both and what to do",
          "[sim][start-check][obstacles]") {
  // The obstacles are bodies of the scene like the terrain: a block in one would be thrown out by
  // its springs at the first step.
  RunControl rc;
  const Scene s = cube_and_wall(1.8);
  CHECK_THROWS_WITH(validate_scene_for_run(s, rc, "s.blk"),
                    Catch::StartsWith("s.blk: block a and obstacle wall overlap by 0.2 m at the start (allowed ") &&
                        Catch::EndsWith(" m); move the block out of the obstacle (or the obstacle away from it)"));
  // corner into corner: 0.3 m deep along each axis
  Scene c = table1_scene(20);
  c.blocks.push_back({"a", 0, box(Vec3(0, 0, 0), Vec3(2, 2, 2))});
  c.obstacles.push_back({"pier", 0, box(Vec3(1.7, 1.7, 1.7), Vec3(3, 3, 3))});
  CHECK_THROWS_WITH(validate_scene_for_run(c, rc, "c.blk"),
                    Catch::Contains("block a and obstacle pier overlap by 0.3 m"));
}

TEST_CASE("start check: a block touching an obstacle, obstacles in the ground and overlapping each other are accepted",
          "[sim][start-check][obstacles]") {
  // The footing of an obstacle stands in the terrain, and the walls of a polyline overlap at their
  // joints (docs/obstacles.md): neither is a block's overlap.
  RunControl rc;
  Scene s = cube_and_wall(2.0);  // face to face with the block
  s.obstacles.push_back({"wall2", 0, box(Vec3(2.2, 3, -1), Vec3(4, 3.5, 2))});  // overlaps wall
  CHECK_NOTHROW(validate_scene_for_run(s, rc, "s.blk"));
  CHECK_NOTHROW(validate_scene_for_run(cube_and_wall(2.0 - 1e-5), rc, "s.blk"));  // within the allowance
}
