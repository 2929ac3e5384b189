// [cutblocks] cut_blocks (terrain/cut_blocks.h), the call the cutblocks tool makes: a request in
// map coordinates is shifted by the scene's origin, the material is looked up or defined by its
// values, and the new blocks get the requested initial motion.
#include <catch2/catch.hpp>

#include "terrain/cut_blocks.h"
#include "model/obt_block.h"
#include "util/error.h"

using namespace dda;

namespace {

// A flat OBT of 6 x 6 cells of 5 m at model (0, 0), its origin at map (1000, 2000, 0).
Scene flat_scene() {
  Scene s;
  s.geo.origin = Vec3(1000, 2000, 0);
  s.materials.push_back({"soil", 1800, 1e8, 0.3});
  Terrain t;
  t.grid.ncols = 6;
  t.grid.nrows = 6;
  t.grid.cell_size = 5;
  t.z.assign(static_cast<size_t>(t.grid.vertex_count()), 50.0);
  t.base_z = 0;
  t.shape = build_obt_polyhedron(t.grid, t.z, t.base_z);
  s.terrain = t;
  return s;
}

std::string error_of(Scene s, const CutRequest& r) {
  try {
    cut_blocks(s, r, "in.blk");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("cut_blocks: map coordinates, the material by name or values, the initial motion", "[cutblocks]") {
  Scene s = flat_scene();
  CutRequest r;
  r.options.depth = 4;
  r.source_rectangle = std::array<double, 4>{1010, 2010, 1020, 2015};  // model x 10-20, y 10-15: 2 x 1 cells
  r.material = "rock";
  r.material_values = Material{"", 2600, 4e10, 0.25};
  r.velocity = Vec3(1, 2, 3);
  r.angular_velocity = Vec3(0, 0, 0.5);
  const CutBlocksReport rep = cut_blocks(s, r, "in.blk");
  CHECK(rep.cells == 2);
  REQUIRE(s.blocks.size() == 2);
  REQUIRE(s.materials.size() == 2);
  CHECK(s.materials[1].name == "rock");
  CHECK(s.materials[1].density == 2600);
  for (const Block& b : s.blocks) {
    CHECK(b.material == 1);
    CHECK(b.velocity == Vec3(1, 2, 3));
    CHECK(b.angular_velocity == Vec3(0, 0, 0.5));
    for (const Vec3& v : b.shape.vertices) {  // model coordinates, inside the source cells
      CHECK(v.x() >= 10 - 1e-9);
      CHECK(v.x() <= 20 + 1e-9);
      CHECK(v.y() >= 10 - 1e-9);
      CHECK(v.y() <= 15 + 1e-9);
    }
  }
  // The same by an existing material's name and a polygon around the same two cells.
  Scene t = flat_scene();
  CutRequest p;
  p.options.depth = 4;
  p.source_polygon = {Vec3(1009, 2009, 0), Vec3(1021, 2009, 0), Vec3(1021, 2016, 0), Vec3(1009, 2016, 0)};
  p.material = "soil";
  CHECK(cut_blocks(t, p, "in.blk").cells == 2);
  CHECK(t.materials.size() == 1);
  CHECK(t.blocks[0].material == 0);
  CHECK(t.blocks[0].shape.vertices == s.blocks[0].shape.vertices);
}

TEST_CASE("cut_blocks: a request that cannot be cut is refused naming the option", "[cutblocks]") {
  CutRequest r;
  r.options.depth = 4;
  CHECK(error_of(flat_scene(), r) == "give exactly one of --source or --source-vector");
  r.source_rectangle = std::array<double, 4>{1010, 2010, 1020, 2015};
  r.material = "granite";
  CHECK(error_of(flat_scene(), r) == "--material granite: no such material in in.blk (define it with --material-values)");
  r.material.clear();
  r.joint_origin = Vec3(1000, 2000, 50);
  CHECK(error_of(flat_scene(), r) == "--joint-origin: no joint set given");
  r.joint_origin.reset();
  Scene bare = flat_scene();
  bare.materials.clear();
  CHECK(error_of(bare, r) == "in.blk: the BLK has no material; give --material NAME --material-values D,E,NU");
}
