// The OBT numbering of the paper's Fig. 4-5 and its eq. (8)-(9).
#include <catch2/catch.hpp>

#include "geom/polyhedron.h"
#include "model/obt_block.h"
#include "model/obt_grid.h"

using namespace dda;

TEST_CASE("paper eq. (8)-(9): the worked example of Fig. 8 gives Fid 12..25, candidates 12-15, 22-25",
          "[terrain][numbering]") {
  ObtGrid g;  // 4 columns x 5 rows of 1 m cells; StartFid = 6 and first top vertex 8 as in Fig. 4-5
  g.ncols = 4;
  g.nrows = 5;
  g.cell_size = 1;
  g.start_fid = 6;
  g.first_top_vertex = 8;
  REQUIRE(g.vertex_count() == 30);
  REQUIRE(g.triangle_count() == 40);
  REQUIRE(g.vertex_id(0, 0) == 8);
  REQUIRE(g.vertex_id(4, 5) == 37);
  REQUIRE(g.face_id(3, 4, 1) == 45);
  // The 1 m cube of Fig. 7 sits over the upper-left corner: x in [0.2, 1.2], y in [3.3, 4.3], CTL 0.1.
  const CellRange r = cell_range_1based(g, 0.2, 3.3, 1.2, 4.3, 0.1);
  CHECK(r.xcell_min == 1);
  CHECK(r.ycell_min == 4);
  CHECK(r.xcell_max == 2);
  CHECK(r.ycell_max == 5);
  CHECK(fid_min(g, r) == 12);
  CHECK(fid_max(g, r) == 25);
  CHECK(candidate_faces(g, r) == std::vector<int>{12, 13, 14, 15, 22, 23, 24, 25});
}

TEST_CASE("a box entirely off the OBT has no candidate faces", "[terrain][numbering]") {
  ObtGrid g;
  g.ncols = 4;
  g.nrows = 5;
  CHECK(candidate_faces(g, cell_range_1based(g, 10, 10, 11, 11, 0.1)).empty());
  CHECK(candidate_faces(g, cell_range_1based(g, -5, 1, -2, 2, 0.1)).empty());
}

TEST_CASE("the OBT block is closed, outward and has the volume of the prism under the terrain",
          "[terrain][geom]") {
  ObtGrid g;
  g.ncols = 4;
  g.nrows = 5;
  g.cell_size = 2;
  g.x0 = -3;
  g.y0 = 7;
  std::vector<double> z(static_cast<size_t>(g.vertex_count()));
  for (int c = 0; c <= g.ncols; ++c)
    for (int r = 0; r <= g.nrows; ++r) z[static_cast<size_t>(g.vertex_id(c, r))] = 10 + 0.5 * c - 0.25 * r;
  const Polyhedron p = build_obt_polyhedron(g, z, 0.0);
  const MassProperties mp = mass_properties(p);
  // A plane over [0,8]x[0,10]: mean height at the centre = 10 + 0.5*2 - 0.25*2.5 = 10.375.
  CHECK(mp.volume == Approx(8.0 * 10.0 * 10.375).epsilon(1e-12));
  CHECK(face_normal(p, 0).z() > 0);
  CHECK(face_normal(p, static_cast<int>(p.faces.size()) - 1).z() == Approx(-1));
}
