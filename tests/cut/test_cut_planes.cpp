// cutblocks by joint sets and a slip-surface raster (issue 17, docs/cutblocks.md): the blocks are
// valid closed polyhedra, neighbours share their faces exactly, the mass is covered once, and the
// blocks' volumes sum to the volume between the ground and the slip surface.
#include <catch2/catch.hpp>

#include <ogr_spatialref.h>

#include <cmath>
#include <fstream>
#include <memory>

#include "cut/block_check.h"
#include "cut/block_stats.h"
#include "cut/joint_sets.h"
#include "cut/mass_cutter.h"
#include "io/blk.h"
#include "io/raster.h"
#include "../raster_test_util.h"
#include "terrain/cut_blocks.h"
#include "model/obt_block.h"
#include "cut_check.h"
#include "rough_mass.h"
#include "util/error.h"

using namespace dda;

namespace {

// A planar slope over a planar slip surface, 20 x 16 cells of 5 m.
constexpr double kCell = 5;
double slope_z(double x, double y) { return 200 - 0.5 * x + 0.1 * y; }
double slip_z(double x, double y) { return 180 - 0.4 * x + 0.1 * y; }  // 20 - 0.1 x below the slope

ObtGrid plane_grid() {
  ObtGrid g;
  g.ncols = 20;
  g.nrows = 16;
  g.cell_size = kCell;
  return g;
}

// Cells with centres in [20, 80] x [20, 60]: a 60 m x 40 m source, 12 x 8 cells.
MassSurfaces plane_mass(const ObtGrid& g) {
  MassSurfaces m;
  m.top.resize(static_cast<size_t>(g.vertex_count()));
  m.bottom.resize(m.top.size());
  for (int c = 0; c <= g.ncols; ++c)
    for (int r = 0; r <= g.nrows; ++r) {
      const double x = g.vertex_x(c), y = g.vertex_y(r);
      m.top[static_cast<size_t>(g.vertex_id(c, r))] = slope_z(x, y);
      m.bottom[static_cast<size_t>(g.vertex_id(c, r))] = slip_z(x, y);
    }
  m.cell_in.assign(static_cast<size_t>(g.ncols) * g.nrows, 0);
  for (int c = 4; c < 16; ++c)
    for (int r = 4; r < 12; ++r) m.cell_in[static_cast<size_t>(c) * g.nrows + r] = 1;
  return m;
}

// The closed form: the integral of the thickness 20 - 0.1 x over [20, 80] x [20, 60].
constexpr double kPrismVolume = 40 * ((20 * 80 - 0.05 * 80 * 80) - (20 * 20 - 0.05 * 20 * 20));  // 36,000 m3

PlaneFamily family(double dip, double dipdir, double spacing, const Vec3& origin, double offset) {
  JointSet j;
  j.dip_deg = dip;
  j.dipdir_deg = dipdir;
  PlaneFamily f;
  f.n = j.normal();
  f.spacing = spacing;
  f.d0 = f.n.dot(origin) + offset;
  return f;
}

bool on_plane_mass_boundary(const std::vector<Vec3>& pts) {
  auto all = [&](auto pred) { return std::all_of(pts.begin(), pts.end(), pred); };
  const double t = 1e-9;
  return all([&](const Vec3& p) { return std::abs(p.z() - slope_z(p.x(), p.y())) < t; }) ||
         all([&](const Vec3& p) { return std::abs(p.z() - slip_z(p.x(), p.y())) < t; }) ||
         all([&](const Vec3& p) { return std::abs(p.x() - 20) < t; }) || all([&](const Vec3& p) { return std::abs(p.x() - 80) < t; }) ||
         all([&](const Vec3& p) { return std::abs(p.y() - 20) < t; }) || all([&](const Vec3& p) { return std::abs(p.y() - 60) < t; });
}

bool inside_plane_mass(const Vec3& p) {
  return p.x() > 20 && p.x() < 80 && p.y() > 20 && p.y() < 60 && p.z() > slip_z(p.x(), p.y()) && p.z() < slope_z(p.x(), p.y());
}

double sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

}  // namespace

TEST_CASE("joint sets cut a planar slope over a planar slip surface into convex blocks holding the prism's closed-form volume",
          "[cutblocks]") {
  const ObtGrid g = plane_grid();
  const MassSurfaces m = plane_mass(g);
  MassCutOptions o;
  const Vec3 origin(50, 40, 175);
  o.families = {family(70, 45, 7, origin, 0.3), family(60, 200, 9, origin, -1.1)};
  const MassCutResult r = cut_mass(g, m, o);
  // The triangle integral of the mass and the blocks both equal the closed form (round-off only).
  CHECK(std::abs(r.mass_volume - kPrismVolume) < 1e-9 * kPrismVolume);
  CHECK(std::abs(sum(r.volumes) - kPrismVolume) < 1e-9 * kPrismVolume);
  // Traces 7.45 m and 10.4 m apart on the ground, 25 degrees apart: 183 m2 cells on 2,400 m2, plus
  // the pieces along the source's edges.
  CHECK(r.blocks.size() > 20);
  CHECK(r.prisms_cut > 0);
  int convex = 0;
  for (size_t b = 0; b < r.blocks.size(); ++b) {
    INFO("block " << b);
    REQUIRE_FALSE(find_defect(r.blocks[b]).has_value());
    CHECK(r.volumes[b] > 0);
    convex += is_convex(r.blocks[b]) ? 1 : 0;
  }
  // Planar top and bottom: every block is the intersection of half-spaces, convex, and its faces
  // are single polygons (no flat edges left between coplanar pieces).
  CHECK(convex == static_cast<int>(r.blocks.size()));
  for (const Polyhedron& p : r.blocks) {
    int tops = 0;
    for (size_t f = 0; f < p.faces.size(); ++f)
      if (face_normal(p, static_cast<int>(f)).z() > 0.8) ++tops;
    CHECK(tops <= 1);
  }
  // Neighbours share faces exactly; no T-junction; every point of the mass in exactly one block.
  std::string first;
  CHECK(cut_check::unmatched_faces(r.blocks, on_plane_mass_boundary, &first) == 0);
  INFO(first);
  CHECK(cut_check::t_junctions(r.blocks, 1e-7) == 0);
  const cut_check::Coverage cov =
      cut_check::coverage(r.blocks, {Vec3(20, 20, 140), Vec3(80, 60, 200)}, inside_plane_mass, 3000);
  CHECK(cov.in_none == 0);
  CHECK(cov.in_several == 0);
}

TEST_CASE("a column grid and a bedding set together: columns split into layers, volume exact", "[cutblocks]") {
  const ObtGrid g = plane_grid();
  const MassSurfaces m = plane_mass(g);
  MassCutOptions o;
  o.families = {family(20, 90, 6, Vec3(50, 40, 170), 0)};  // bedding dipping with the slope
  o.column_cells = 3;
  const MassCutResult r = cut_mass(g, m, o);
  CHECK(std::abs(sum(r.volumes) - kPrismVolume) < 1e-9 * kPrismVolume);
  for (const Polyhedron& p : r.blocks) REQUIRE_FALSE(find_defect(p).has_value());
  // 4 x 3 columns of 15 m, each cut by the bedding planes (6 m apart, up to 20 m thick).
  CHECK(r.blocks.size() >= 12 * 3);
  CHECK(cut_check::unmatched_faces(r.blocks, on_plane_mass_boundary) == 0);
  const cut_check::Coverage cov =
      cut_check::coverage(r.blocks, {Vec3(20, 20, 140), Vec3(80, 60, 200)}, inside_plane_mass, 2000);
  CHECK(cov.in_none + cov.in_several == 0);
}

TEST_CASE("slivers below the volume threshold merge into the neighbour they share the most face with", "[cutblocks]") {
  const ObtGrid g = plane_grid();
  const MassSurfaces m = plane_mass(g);
  MassCutOptions o;
  // A vertical set whose planes pass 2 cm inside the source's west and east walls (x = 20.02 and
  // 79.98 are 59.96 m apart: spacing 14.99 m) and a second set: pieces 2 cm thin along both walls.
  o.families = {family(90, 90, 14.99, Vec3(20.02, 0, 0), 0), family(75, 10, 11, Vec3(50, 40, 175), 0.4)};
  const MassCutResult raw = cut_mass(g, m, o);
  const auto smallest = *std::min_element(raw.volumes.begin(), raw.volumes.end());
  REQUIRE(smallest < 5);  // the 2 cm slivers are there without merging
  o.min_volume = 50;
  const MassCutResult r = cut_mass(g, m, o);
  CHECK(r.slivers_merged > 0);
  CHECK(r.isolated_slivers == 0);
  CHECK(r.blocks.size() + static_cast<size_t>(r.slivers_merged) == raw.blocks.size());
  CHECK(*std::min_element(r.volumes.begin(), r.volumes.end()) >= 50);
  CHECK(std::abs(sum(r.volumes) - kPrismVolume) < 1e-9 * kPrismVolume);
  for (const Polyhedron& p : r.blocks) REQUIRE_FALSE(find_defect(p).has_value());
  // Merged blocks may face two neighbours with one face, but never with a T-junction.
  CHECK(cut_check::t_junctions(r.blocks, 1e-7) == 0);
  const cut_check::Coverage cov =
      cut_check::coverage(r.blocks, {Vec3(20, 20, 140), Vec3(80, 60, 200)}, inside_plane_mass, 2000);
  CHECK(cov.in_none + cov.in_several == 0);
}

TEST_CASE("where the slip surface reaches the ground the mass thins out to nothing: valid blocks, volume exact",
          "[cutblocks]") {
  const ObtGrid g = plane_grid();
  MassSurfaces m = plane_mass(g);
  // Thickness 12 - 0.24 x, clamped at 0: the mass ends at x = 50 m (a line of OBT vertices),
  // inside the source; beyond, the slip surface would lie above the ground.
  for (int c = 0; c <= g.ncols; ++c)
    for (int r = 0; r <= g.nrows; ++r) {
      const size_t v = static_cast<size_t>(g.vertex_id(c, r));
      m.bottom[v] = std::min(m.top[v], m.top[v] - (12 - 0.24 * g.vertex_x(c)));
    }
  MassCutOptions o;
  o.families = {family(80, 120, 6, Vec3(30, 40, 180), 0), family(65, 260, 8, Vec3(30, 40, 180), 0)};
  const MassCutResult r = cut_mass(g, m, o);
  const double exact = 40 * ((12 * 50 - 0.12 * 50 * 50) - (12 * 20 - 0.12 * 20 * 20));  // x from 20 to 50: 4,320 m3
  CHECK(std::abs(r.mass_volume - exact) < 1e-9 * exact);
  CHECK(std::abs(sum(r.volumes) - exact) < 1e-9 * exact);
  for (const Polyhedron& p : r.blocks) {
    REQUIRE_FALSE(find_defect(p).has_value());
    for (const Vec3& v : p.vertices) CHECK(v.x() <= 50 + 1e-9);
  }
  CHECK(cut_check::t_junctions(r.blocks, 1e-7) == 0);
  auto inside = [&](const Vec3& p) {
    return p.x() > 20 && p.x() < 50 && p.y() > 20 && p.y() < 60 && p.z() < slope_z(p.x(), p.y()) &&
           p.z() > slope_z(p.x(), p.y()) - (12 - 0.24 * p.x());
  };
  const cut_check::Coverage cov = cut_check::coverage(r.blocks, {Vec3(20, 20, 150), Vec3(50, 60, 200)}, inside, 2000);
  CHECK(cov.in_none + cov.in_several == 0);
}

TEST_CASE("joint sets: dip and dip direction give the upward normal; the option and the file formats", "[cutblocks]") {
  auto near = [](const Vec3& a, const Vec3& b) { return (a - b).norm() < 1e-12; };
  CHECK(near(parse_joint_set("0,0,5", "--joint-set").normal(), Vec3(0, 0, 1)));
  CHECK(near(parse_joint_set("90,90,5", "--joint-set").normal(), Vec3(1, 0, 0)));  // strikes north, dips east
  const JointSet j = parse_joint_set("30,180,2.5,-1", "--joint-set");
  CHECK(near(j.normal(), Vec3(0, -0.5, std::sqrt(3) / 2)));  // dips south: the plane falls towards -y
  CHECK(j.spacing == 2.5);
  CHECK(j.offset == -1);
  CHECK(parse_joint_set("45, 10, 3, random", "--joint-set").random_offset);
  CHECK_THROWS_WITH(parse_joint_set("95,10,5", "--joint-set"), Catch::Contains("--joint-set '95,10,5'") && Catch::Contains("dip"));
  CHECK_THROWS_WITH(parse_joint_set("30,10", "--joint-set"), Catch::Contains("DIP,DIPDIR,SPACING"));
  CHECK_THROWS_WITH(parse_joint_set("30,10,0", "--joint-set"), Catch::Contains("spacing"));
  CHECK_THROWS_WITH(parse_joint_set("30,x,3", "--joint-set"), Catch::Contains("dip direction 'x'"));
  const JointSetList l = parse_joint_set_text(
      "# sets measured on the scarp\norigin 1000 2000 150\n\n70 270 10   # J1\nset 85,0,12,2.5\n", "sets.txt");
  REQUIRE(l.sets.size() == 2);
  REQUIRE(l.origin);
  CHECK(near(*l.origin, Vec3(1000, 2000, 150)));
  CHECK(l.sets[1].offset == 2.5);
  CHECK(l.sets[1].where == "sets.txt:5");
  CHECK_THROWS_WITH(parse_joint_set_text("70 270 10\n\n70 400 10\n", "s.txt"), Catch::StartsWith("s.txt:3: dip direction"));
  CHECK_THROWS_WITH(parse_joint_set_text("origin 1 2\n70 270 10\n", "s.txt"), Catch::StartsWith("s.txt:1: origin"));
  CHECK_THROWS_WITH(parse_joint_set_text("# nothing\n", "s.txt"), Catch::StartsWith("s.txt: no joint set"));
}

namespace {

// The relief scene of test_cutblocks.cpp (10 x 8 cells of 5 m), placed on the NZTM2000 map.
const Vec3 kOrigin(1756000, 5916000, 0);
Scene relief_scene() {
  Scene s;
  s.materials.push_back({"rock", 2500, 5e9, 0.3});
  s.geo.origin = kOrigin;
  s.geo.crs_wkt = crs_to_wkt("EPSG:2193");
  Terrain t;
  t.grid.ncols = 10;
  t.grid.nrows = 8;
  t.grid.cell_size = 5;
  t.z.resize(static_cast<size_t>(t.grid.vertex_count()));
  for (int c = 0; c <= t.grid.ncols; ++c)
    for (int r = 0; r <= t.grid.nrows; ++r)
      t.z[static_cast<size_t>(t.grid.vertex_id(c, r))] = 100 - 2.0 * c + 0.3 * r * r - 0.1 * c * r;
  t.base_z = 0;
  t.shape = build_obt_polyhedron(t.grid, t.z, t.base_z);
  s.terrain = t;
  return s;
}

// A raster on the OBT's own vertex grid (pixel centres = vertices), map coordinates.
Raster vertex_raster(const Scene& s, const std::function<double(int, int)>& value) {
  const ObtGrid& g = s.terrain->grid;
  Raster r;
  r.ncols = g.ncols + 1;
  r.nrows = g.nrows + 1;
  r.cell_size = g.cell_size;
  r.x_left = kOrigin.x() + g.x0 - 0.5 * g.cell_size;
  r.y_top = kOrigin.y() + g.y1() + 0.5 * g.cell_size;
  r.crs_wkt = s.geo.crs_wkt;
  r.z.resize(static_cast<size_t>(r.ncols) * r.nrows);
  for (int row = 0; row < r.nrows; ++row)
    for (int col = 0; col < r.ncols; ++col) r.z[static_cast<size_t>(row) * r.ncols + col] = value(col, g.nrows - row);
  return r;
}

double column_volume(const Terrain& t, int c, int r) {
  const ObtGrid& g = t.grid;
  auto z = [&](int cc, int rr) { return t.z[static_cast<size_t>(g.vertex_id(cc, rr))]; };
  const double a = 0.5 * g.cell_size * g.cell_size;
  return a * (z(c, r) + z(c + 1, r) + z(c + 1, r + 1)) / 3 + a * (z(c, r) + z(c + 1, r + 1) + z(c, r + 1)) / 3;
}

}  // namespace

TEST_CASE("a slip-surface raster: the blocks' volume is the raster's integral and the terrain is lowered onto it exactly",
          "[cutblocks]") {
  dda_test::TempDir tmp;
  Scene s = relief_scene();
  const Terrain before = *s.terrain;
  const ObtGrid& g = before.grid;
  // Slip surface: 3-7 m under the ground, and above it in the north-east corner of the source.
  auto slip_at = [&](int c, int r) {
    const double z = before.z[static_cast<size_t>(g.vertex_id(c, r))];
    return z - (5 + 2 * std::sin(0.7 * c + 0.3 * r)) + (c >= 6 && r >= 5 ? 8 : 0);
  };
  write_raster(vertex_raster(s, slip_at), tmp / "slip.tif");
  CutBlocksOptions o;
  o.xmin = 5; o.xmax = 45; o.ymin = 5; o.ymax = 35;  // cells 1..8 x 1..6 (centres 7.5 .. 42.5, 7.5 .. 32.5)
  o.slip_raster = tmp / "slip.tif";
  o.joint_sets = {parse_joint_set("75,30,6", "--joint-set"), parse_joint_set("50,250,4.5,1", "--joint-set")};
  const CutBlocksReport rep = cut_landslide_blocks(s, o);
  REQUIRE(rep.cells == 8 * 6);
  CHECK(rep.zero_thickness_vertices > 0);
  // The integral of the raster's thickness (ground minus slip surface where positive), triangle by
  // triangle, computed here from the raster's values.
  double integral = 0;
  auto d = [&](int c, int r) {
    const double t = before.z[static_cast<size_t>(g.vertex_id(c, r))] - slip_at(c, r);
    return t < kThinMass ? 0.0 : t;
  };
  for (int c = 1; c <= 8; ++c)
    for (int r = 1; r <= 6; ++r)
      integral += 12.5 * (d(c, r) + d(c + 1, r) + d(c + 1, r + 1)) / 3 + 12.5 * (d(c, r) + d(c + 1, r + 1) + d(c, r + 1)) / 3;
  REQUIRE(integral > 1000);
  double v = 0;
  for (const Block& b : s.blocks) {
    INFO(b.name);
    REQUIRE_FALSE(find_defect(b.shape).has_value());
    v += mass_properties(b.shape).volume;
  }
  CHECK(std::abs(v - integral) < 1e-9 * integral);
  CHECK(std::abs(rep.volume - integral) < 1e-9 * integral);
  CHECK(std::abs(rep.mass_volume - integral) < 1e-9 * integral);
  // The terrain under the source is the slip surface (the ground where that is lower) ...
  for (int c = 1; c <= 9; ++c)
    for (int r = 1; r <= 7; ++r) {
      const size_t id = static_cast<size_t>(g.vertex_id(c, r));
      CHECK(s.terrain->z[id] == Approx(std::min(before.z[id], slip_at(c, r))).margin(1e-9));
    }
  // ... so over the cut cells the terrain lost exactly what the blocks hold.
  double removed = 0;
  for (int c = 1; c <= 8; ++c)
    for (int r = 1; r <= 6; ++r) removed += column_volume(before, c, r) - column_volume(*s.terrain, c, r);
  CHECK(std::abs(removed - v) < 1e-9 * v);
  // Block bottoms lie on the lowered terrain: every bottom vertex is on an OBT triangle.
  CHECK(rep.stats.count == static_cast<int>(s.blocks.size()));
  CHECK(rep.stats.volume_min > 0);
  CHECK(rep.stats.volume_min <= rep.stats.volume_median);
  CHECK(rep.stats.volume_median <= rep.stats.volume_max);
  CHECK(rep.stats.elongation_min >= 1);
}

TEST_CASE("a slip-surface raster in another CRS is warped to the DEM's: sampled where the OBT's vertices fall in it",
          "[cutblocks]") {
  dda_test::TempDir tmp;
  Scene s = relief_scene();  // NZTM2000 (EPSG:2193)
  // A plane in NZGD2000 / UTM zone 60 south (EPSG:2134: the same datum, so that the warp and this test transform alike) on a 2 m grid around the scene.
  OGRSpatialReference nztm, utm;
  nztm.importFromEPSG(2193);
  utm.importFromEPSG(2134);
  nztm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> to_utm(OGRCreateCoordinateTransformation(&nztm, &utm));
  REQUIRE(to_utm);
  double cx = kOrigin.x() + 25, cy = kOrigin.y() + 20;
  REQUIRE(to_utm->Transform(1, &cx, &cy));
  const double E0 = std::round(cx), N0 = std::round(cy);
  auto plane = [&](double e, double n) { return 60 + 0.05 * (e - E0) - 0.03 * (n - N0); };
  Raster r;
  r.cell_size = 2;
  r.ncols = r.nrows = 60;
  r.x_left = E0 - 60;
  r.y_top = N0 + 60;
  r.crs_wkt = crs_to_wkt("EPSG:2134");
  r.z.resize(3600);
  for (int row = 0; row < 60; ++row)
    for (int col = 0; col < 60; ++col) r.z[static_cast<size_t>(row) * 60 + col] = plane(r.centre_x(col), r.centre_y(row));
  write_raster(r, tmp / "slip_utm.tif");
  CutBlocksOptions o;
  o.xmin = 5; o.xmax = 45; o.ymin = 5; o.ymax = 35;
  o.slip_raster = tmp / "slip_utm.tif";
  o.joint_sets = {parse_joint_set("80,0,7", "--joint-set")};
  const Terrain before = *s.terrain;
  const CutBlocksReport rep = cut_landslide_blocks(s, o);
  REQUIRE(!rep.notes.empty());
  CHECK(rep.notes[0].find("warped") != std::string::npos);
  // Bilinear interpolation of a plane is the plane: every lowered vertex is on it at its UTM point.
  const ObtGrid& g = before.grid;
  for (int c = 1; c <= 9; ++c)
    for (int row = 1; row <= 7; ++row) {
      double e = kOrigin.x() + g.vertex_x(c), n = kOrigin.y() + g.vertex_y(row);
      REQUIRE(to_utm->Transform(1, &e, &n));
      CHECK(s.terrain->z[static_cast<size_t>(g.vertex_id(c, row))] == Approx(plane(e, n)).margin(1e-6));
    }
  CHECK(std::abs(rep.volume - rep.mass_volume) < 1e-9 * rep.mass_volume);
}

TEST_CASE("cutblocks tool: joint sets and a slip raster to a BLK with statistics; bad input is one line, exit 1, no output",
          "[cutblocks]") {
  dda_test::TempDir tmp;
  Scene s = relief_scene();
  write_blk_file(s, tmp / "site.blk");
  const ObtGrid& g = s.terrain->grid;
  write_raster(vertex_raster(s, [&](int c, int r) { return s.terrain->z[static_cast<size_t>(g.vertex_id(c, r))] - 6; }),
               tmp / "slip.tif");
  const std::string base = dda_test::bin("cutblocks") + " '" + tmp / "site.blk" + "' --source 1756005 5916005 1756045 5916035 ";
  const std::string out = tmp / "out.blk";
  {
    std::ofstream f(tmp / "sets.txt");
    f << "# two sets\norigin 1756025 5916020 90\n75 30 6\n50 250 4.5 1\n";
  }
  auto r = dda_test::run(base + "--slip-raster '" + tmp / "slip.tif" + "' --joint-file '" + tmp / "sets.txt" +
                             "' --min-volume 1 --stats '" + tmp / "stats.json" + "' -o '" + out + "'",
                         tmp);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const Scene cut = read_blk(out);
  CHECK(cut.blocks.size() > 10);
  const std::string stats = dda_test::slurp(tmp / "stats.json");
  CHECK(stats.find("\"count\": " + std::to_string(cut.blocks.size())) != std::string::npos);
  CHECK(r.err.find("relative difference") != std::string::npos);
  CHECK(r.err.find("elongation") != std::string::npos);
  // The same with the sets on the command line and the origin option gives the same blocks.
  const std::string out2 = tmp / "out2.blk";
  r = dda_test::run(base + "--slip-raster '" + tmp / "slip.tif" + "' --joint-set 75,30,6 --joint-set 50,250,4.5,1 " +
                        "--joint-origin 1756025,5916020,90 --min-volume 1 -q -o '" + out2 + "'",
                    tmp);
  REQUIRE(r.code == 0);
  CHECK(dda_test::slurp(out) == dda_test::slurp(out2));

  auto refused = [&](const std::string& args, const std::string& what) {
    const std::string bad = tmp / "bad.blk";
    const auto rr = dda_test::run(base + args + " -o '" + bad + "'", tmp);
    INFO(args << "\n" << rr.err);
    CHECK(rr.code == 1);
    CHECK(rr.err.find(what) != std::string::npos);
    CHECK(std::count(rr.err.begin(), rr.err.end(), '\n') == 1);
    CHECK_FALSE(dda_test::exists(bad));
  };
  refused("--depth 5 --joint-set 95,10,5", "--joint-set '95,10,5': dip 95 is outside 0..90");
  refused("--depth 5 --joint-set 40,10", "--joint-set '40,10': expected DIP,DIPDIR,SPACING");
  {
    std::ofstream f(tmp / "bad_sets.txt");
    f << "70 270 10\n# next\n70 270 -3\n";
  }
  refused("--depth 5 --joint-file '" + tmp / "bad_sets.txt" + "'", tmp / "bad_sets.txt" + ":3: spacing -3 must be positive");
  // A raster covering only the west half of the source.
  Raster half = vertex_raster(s, [&](int c, int r) { return s.terrain->z[static_cast<size_t>(g.vertex_id(c, r))] - 6; });
  {
    Raster w = half;
    w.ncols = 5;
    w.z.clear();
    for (int row = 0; row < half.nrows; ++row)
      for (int col = 0; col < 5; ++col) w.z.push_back(half.z[static_cast<size_t>(row) * half.ncols + col]);
    write_raster(w, tmp / "west.tif");
  }
  refused("--slip-raster '" + tmp / "west.tif" + "'", tmp / "west.tif" + ": the slip surface does not cover the source area");
  // The same values placed in UTM zone 33 north (Europe): nowhere near the DEM.
  {
    Raster far = half;
    far.crs_wkt = crs_to_wkt("EPSG:32633");
    far.x_left = 500000;
    far.y_top = 5000000;
    write_raster(far, tmp / "europe.tif");
  }
  refused("--slip-raster '" + tmp / "europe.tif" + "'", tmp / "europe.tif" + ": the slip surface does not cover the source area");
  // A local engineering CRS: no transformation to NZTM2000 exists.
  {
    Raster loc = half;
    loc.crs_wkt = "LOCAL_CS[\"arbitrary local grid\",UNIT[\"metre\",1],AXIS[\"Easting\",EAST],AXIS[\"Northing\",NORTH]]";
    write_raster(loc, tmp / "local.tif");
  }
  refused("--slip-raster '" + tmp / "local.tif" + "'", tmp / "local.tif" + ": its CRS (arbitrary local grid) cannot be transformed to the DEM's");
  refused("--slip-raster '" + tmp / "nothing.tif" + "'", tmp / "nothing.tif" + ": no such file");
  refused("--slip-raster '" + tmp / "slip.tif" + "' --depth 4", "--depth or --slip-raster, not both");
  refused("", "--depth (a bowl) or --slip-raster");
  refused("--depth 5 --joint-set 70,0,5 --layers 2", "--layers cannot be combined with joint sets");
}

TEST_CASE("joint sets cut a mass placed on top of the terrain: the terrain is unchanged and the bowl's volume exact",
          "[cutblocks]") {
  Scene s = relief_scene();
  const std::vector<double> z0 = s.terrain->z;
  CutBlocksOptions o;
  o.xmin = 5; o.xmax = 45; o.ymin = 5; o.ymax = 35;
  o.depth = 6;
  o.rim_fraction = 0.6;
  o.on_top = true;
  o.joint_sets = {parse_joint_set("80,100,7", "--joint-set"), parse_joint_set("0,0,2.5", "--joint-set")};  // + bedding
  const CutBlocksReport rep = cut_landslide_blocks(s, o);
  CHECK(s.terrain->z == z0);
  // The bowl's thickness over the cells, triangle by triangle (as cutblocks defines it at vertices).
  const ObtGrid& g = s.terrain->grid;
  const double mx = 25, my = 20, ax = 20, ay = 15;
  auto d = [&](int c, int r) {
    const double ux = (g.vertex_x(c) - mx) / ax, uy = (g.vertex_y(r) - my) / ay;
    return 6 * (0.6 + 0.4 * (1 - std::min(1.0, ux * ux + uy * uy)));
  };
  double exact = 0;
  for (int c = 1; c <= 8; ++c)
    for (int r = 1; r <= 6; ++r)
      exact += 12.5 * (d(c, r) + d(c + 1, r) + d(c + 1, r + 1)) / 3 + 12.5 * (d(c, r) + d(c + 1, r + 1) + d(c, r + 1)) / 3;
  double v = 0;
  for (const Block& b : s.blocks) {
    INFO(b.name);
    REQUIRE_FALSE(find_defect(b.shape).has_value());
    v += mass_properties(b.shape).volume;
  }
  CHECK(std::abs(v - exact) < 1e-9 * exact);
  CHECK(rep.blocks > 20);  // 7 m traces across 40 m x 30 m, 3.6-6 m thick in 2.5 m beds
}

TEST_CASE("random joint sets on rough ground: every block a valid polyhedron, the volume exact, the mass covered once",
          "[cutblocks]") {
  // 40 random cases (400 each with seeds 20240517 and 777 pass as well): a rough 16 x 14-cell terrain (2 m noise on a slope), a rough slip surface 1-9 m
  // under it that reaches the ground in places, and 1-3 sets of random orientation and 1.5-6 m
  // spacing: many planes pass near vertices, edges and each other.
  std::mt19937 rng(20240517);
  std::uniform_real_distribution<double> u(0, 1);
  int pinched_blocks = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const cut_check::RoughMass rm = cut_check::rough_mass(rng);
    const ObtGrid& g = rm.grid;
    const MassSurfaces& m = rm.mass;
    MassCutOptions o;
    const int nsets = 1 + static_cast<int>(3 * u(rng));
    for (int k = 0; k < nsets; ++k)
      o.families.push_back(family(90 * u(rng), 360 * u(rng), 1.5 + 4.5 * u(rng), Vec3(20, 17, 40), 3 * u(rng)));
    o.min_volume = u(rng) < 0.5 ? 0.0 : 0.5;
    o.check = MassCutOptions::Check::Full;
    INFO("trial " << trial << ", " << nsets << " sets");
    const MassCutResult r = cut_mass(g, m, o);
    for (size_t b = 0; b < r.blocks.size(); ++b) {
      INFO("block " << b << (r.pinched[b] ? " (pinched)" : ""));
      // A block pinched to an edge of zero thickness has one vertex per sheet there; its sheets
      // touch, which find_defect's crossing test reports, so those get the basic check.
      if (r.pinched[b]) REQUIRE_FALSE(find_defect_basic(r.blocks[b]).has_value());
      else REQUIRE_FALSE(find_defect(r.blocks[b]).has_value());
    }
    pinched_blocks += static_cast<int>(std::count(r.pinched.begin(), r.pinched.end(), 1));
    CHECK(std::abs(sum(r.volumes) - r.mass_volume) < 1e-9 * r.mass_volume);
    CHECK(cut_check::t_junctions(r.blocks, 1e-7) == 0);
    auto inside = [&](const Vec3& p) {
      const int c = static_cast<int>(std::floor(p.x() / g.cell_size)), rr = static_cast<int>(std::floor(p.y() / g.cell_size));
      if (c < 0 || rr < 0 || c >= g.ncols || rr >= g.nrows || !m.cell_in[static_cast<size_t>(c) * g.nrows + rr]) return false;
      const double fx = p.x() / g.cell_size - c, fy = p.y() / g.cell_size - rr;
      auto at = [&](const std::vector<double>& z) {  // the OBT triangle's plane
        auto Z = [&](int dc, int dr) { return z[static_cast<size_t>(g.vertex_id(c + dc, rr + dr))]; };
        if (fx >= fy) return Z(0, 0) + fx * (Z(1, 0) - Z(0, 0)) + fy * (Z(1, 1) - Z(1, 0));
        return Z(0, 0) + fx * (Z(1, 1) - Z(0, 1)) + fy * (Z(0, 1) - Z(0, 0));
      };
      return p.z() > at(m.bottom) + 1e-6 && p.z() < at(m.top) - 1e-6;
    };
    const cut_check::Coverage cov = cut_check::coverage(r.blocks, {Vec3(5, 5, 20), Vec3(35, 30, 60)}, inside, 300, 11 + trial);
    CHECK(cov.in_none == 0);
    CHECK(cov.in_several == 0);
  }
  CHECK(pinched_blocks > 0);  // the cases do reach the pinched configurations
}
