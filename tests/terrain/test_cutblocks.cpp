// cutblocks: landslide blocks cut out of the OBT conserve volume and sit exactly on the scar.
#include <catch2/catch.hpp>

#include "terrain/cut_blocks.h"
#include "model/obt_block.h"
#include "util/error.h"

using namespace dda;

namespace {
Scene sloped_scene() {
  Scene s;
  s.materials.push_back({"rock", 2500, 5e9, 0.3});
  Terrain t;
  t.grid.ncols = 10;
  t.grid.nrows = 8;
  t.grid.cell_size = 5;
  t.z.resize(static_cast<size_t>(t.grid.vertex_count()));
  for (int c = 0; c <= t.grid.ncols; ++c)
    for (int r = 0; r <= t.grid.nrows; ++r)  // a slope with some relief
      t.z[static_cast<size_t>(t.grid.vertex_id(c, r))] = 100 - 2.0 * c + 0.3 * r * r - 0.1 * c * r;
  t.base_z = 0;
  t.shape = build_obt_polyhedron(t.grid, t.z, t.base_z);
  s.terrain = t;
  return s;
}
// Volume of the terrain column over one cell, above z = 0 (two triangles, linear over each).
double column_volume(const Terrain& t, int c, int r) {
  const ObtGrid& g = t.grid;
  auto z = [&](int cc, int rr) { return t.z[static_cast<size_t>(g.vertex_id(cc, rr))]; };
  const double a = 0.5 * g.cell_size * g.cell_size;
  return a * (z(c, r) + z(c + 1, r) + z(c + 1, r + 1)) / 3 + a * (z(c, r) + z(c + 1, r + 1) + z(c, r + 1)) / 3;
}
}  // namespace

TEST_CASE("cut blocks hold exactly the volume removed from the terrain under them", "[cutblocks]") {
  Scene s = sloped_scene();
  const double v_before = mass_properties(s.terrain->shape).volume;
  const Terrain s_before = *s.terrain;
  CutBlocksOptions o;
  o.xmin = 10; o.xmax = 25; o.ymin = 10; o.ymax = 25;  // cell centres 12.5, 17.5, 22.5: 3 x 3 cells
  o.depth = 8;
  o.layers = 2;
  const CutBlocksReport rep = cut_landslide_blocks(s, o);
  CHECK(rep.cells == 9);
  CHECK(rep.blocks == 18);
  REQUIRE(s.blocks.size() == 18);
  double v_blocks = 0;
  for (const Block& b : s.blocks) {
    INFO(b.name);
    CHECK_FALSE(find_defect(b.shape).has_value());
    v_blocks += mass_properties(b.shape).volume;
  }
  CHECK(v_blocks == Approx(rep.volume).epsilon(1e-12));
  // Over the cut cells, the terrain loses exactly what the blocks hold (mass is conserved there);
  // the neighbouring cells dip towards the lowered rim, so the whole terrain loses a bit more.
  const double v_after = mass_properties(s.terrain->shape).volume;
  double removed_under_cut = 0;
  for (int c = 2; c <= 4; ++c)
    for (int r = 2; r <= 4; ++r)
      removed_under_cut += column_volume(s_before, c, r) - column_volume(*s.terrain, c, r);
  CHECK(removed_under_cut == Approx(v_blocks).epsilon(1e-12));
  CHECK(v_after + v_blocks < v_before);
  // The lowest layer's bottom corners lie on the lowered terrain: start in face-face contact.
  const ObtGrid& g = s.terrain->grid;
  for (const Block& b : s.blocks) {
    if (b.name.find("_l0") == std::string::npos) continue;
    for (int k = 0; k < 4; ++k) {
      const Vec3& v = b.shape.vertices[static_cast<size_t>(k)];
      const int c = static_cast<int>(std::lround((v.x() - g.x0) / g.cell_size));
      const int r = static_cast<int>(std::lround((v.y() - g.y0) / g.cell_size));
      CHECK(v.z() == Approx(s.terrain->z[static_cast<size_t>(g.vertex_id(c, r))]).margin(1e-12));
    }
  }
}

TEST_CASE("cutblocks refuses a source outside the terrain and a slip surface below the base", "[cutblocks]") {
  Scene s = sloped_scene();
  CutBlocksOptions o;
  o.xmin = 500; o.xmax = 600; o.ymin = 0; o.ymax = 10;
  CHECK_THROWS_AS(cut_landslide_blocks(s, o), InputError);
  o.xmin = 10; o.xmax = 25; o.ymin = 10; o.ymax = 25;
  o.depth = 500;
  CHECK_THROWS_WITH(cut_landslide_blocks(s, o), Catch::Contains("base"));
}

TEST_CASE("blocks placed on top of the terrain leave it unchanged and sit exactly on it", "[cutblocks]") {
  Scene s = sloped_scene();
  const std::vector<double> z0 = s.terrain->z;
  CutBlocksOptions o;
  o.xmin = 10; o.xmax = 25; o.ymin = 10; o.ymax = 25;
  o.depth = 6;
  o.on_top = true;
  const CutBlocksReport rep = cut_landslide_blocks(s, o);
  CHECK(rep.blocks == 9);
  CHECK(s.terrain->z == z0);
  double v = 0;
  for (const Block& b : s.blocks) {
    CHECK_FALSE(find_defect(b.shape).has_value());
    v += mass_properties(b.shape).volume;
  }
  CHECK(v == Approx(rep.volume).epsilon(1e-12));
  CHECK(v > 9 * 25 * 6 * 0.5);  // at least the rim thickness (half the centre) over 9 cells of 25 m2
  CHECK(v < 9 * 25 * 6);
}

TEST_CASE("stacked layers meet on planar interfaces, so a layer can slide on the one below without interlocking",
          "[cutblocks]") {
  // The relief term -0.1 c r twists every cell: its two triangles are not coplanar.
  Scene s = sloped_scene();
  CutBlocksOptions o;
  o.xmin = 10;
  o.ymin = 10;
  o.xmax = 30;
  o.ymax = 25;
  o.depth = 6;
  o.layers = 3;
  o.on_top = true;
  cut_landslide_blocks(s, o);
  REQUIRE(s.blocks.size() == 4 * 3 * 3);
  // cell_block merges a coplanar pair of triangles into one quad: a planar base is face 0 with 4
  // vertices, a planar top the next face with 4 vertices.
  int folded_bases = 0;
  for (size_t b = 0; b < s.blocks.size(); ++b) {
    const Polyhedron& p = s.blocks[b].shape;
    const int layer = static_cast<int>(b % 3);
    const bool flat_base = p.faces[0].size() == 4;
    const size_t top = flat_base ? 1 : 2;
    if (layer > 0) CHECK(flat_base);
    else folded_bases += flat_base ? 0 : 1;
    if (layer < 2) CHECK(p.faces[top].size() == 4);
    // Each interface is shared exactly: the top of layer L is the base of layer L + 1.
    if (layer < 2)
      for (int k = 0; k < 4; ++k) CHECK((p.vertices[4 + k] - s.blocks[b + 1].shape.vertices[k]).norm() < 1e-12);
  }
  CHECK(folded_bases == 12);  // the bases still follow the (twisted) terrain triangles
}
