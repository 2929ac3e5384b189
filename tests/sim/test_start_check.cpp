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
