// asc2obj, libdda/io/raster, terrain/obt_from_dem, io/obj_terrain_writer, io/grid_sidecar.
#include <catch2/catch.hpp>

#include <cmath>

#include "geom/polyhedron.h"
#include "io/grid_sidecar.h"
#include "io/obj_terrain_writer.h"
#include "io/raster.h"
#include "../raster_test_util.h"
#include "model/obt_block.h"
#include "terrain/obt_from_dem.h"
#include "util/error.h"

using namespace dda_test;

namespace {

const std::string kPaper = src("samples/paper-simple/dem.asc");
const std::string kMaunga = src("samples/maunga-whau/dem.asc");

double paper_z(double x, double y) { return 1.0 + 0.5 * std::fabs(x - 2) + 0.3 * y; }

/// Volume between the OBT's top triangles and the base: sum of projected area x mean height.
double prism_volume(const dda::ObtGrid& g, const std::vector<double>& z, double base_z) {
  double v = 0;
  const double a = 0.5 * g.cell_size * g.cell_size;
  for (int c = 0; c < g.ncols; ++c)
    for (int r = 0; r < g.nrows; ++r) {
      const double z00 = z[g.vertex_id(c, r)], z10 = z[g.vertex_id(c + 1, r)];
      const double z11 = z[g.vertex_id(c + 1, r + 1)], z01 = z[g.vertex_id(c, r + 1)];
      v += a * ((z00 + z10 + z11) / 3 - base_z) + a * ((z00 + z11 + z01) / 3 - base_z);
    }
  return v;
}

}  // namespace

TEST_CASE("asc2obj on paper-simple: 30 top vertices and 40 triangles in OBT order, closed block",
          "[raster]") {
  TempDir tmp;
  const std::string out = tmp / "ps.obj";
  const Run r = run(bin("asc2obj") + " -q '" + kPaper + "' '" + out + "'", tmp);
  REQUIRE(r.code == 0);
  REQUIRE(exists(out));
  REQUIRE(exists(out + ".grid.json"));
  const std::string text = slurp(out);
  const Obj o = read_obj(text);
  REQUIRE(o.v.size() == 30 + 4);
  REQUIRE(o.f.size() == 40 + 5);
  // Top vertices column by column along y, OBT row 0 = south, at integer model coordinates.
  for (int i : {0, 1, 2, 5, 6, 7, 29}) {
    const int col = i / 6, row = i % 6;
    CHECK(o.v[i][0] == col);
    CHECK(o.v[i][1] == row);
    CHECK(o.v[i][2] == Approx(paper_z(col, row)).margin(1e-12));
  }
  CHECK(o.v[1][2] == 2.3);  // written as "2.3": shortest round trip of the 0.1 mm lattice value
  // Triangles in OBT face order: cell (c, r) -> faces 2 (5 c + r) + {0, 1}.
  dda::ObtGrid g;
  g.ncols = 4;
  g.nrows = 5;
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 5; ++row) {
      const int f = g.face_id(c, row, 0);
      CHECK(o.f[f] == std::vector<int>{g.vertex_id(c, row), g.vertex_id(c + 1, row), g.vertex_id(c + 1, row + 1)});
      CHECK(o.f[f + 1] == std::vector<int>{g.vertex_id(c, row), g.vertex_id(c + 1, row + 1), g.vertex_id(c, row + 1)});
    }
  // Header descriptor and sidecar agree; identical to build_obt_polyhedron.
  const auto hdr = dda::parse_obj_grid_comments(text, out);
  REQUIRE(hdr);
  const dda::GridSidecar side = dda::read_grid_sidecar(out + ".grid.json");
  for (const dda::GridSidecar* s : {&*hdr, &side}) {
    CHECK(s->grid.x0 == 0);
    CHECK(s->grid.y0 == 0);
    CHECK(s->grid.cell_size == 1);
    CHECK(s->grid.ncols == 4);
    CHECK(s->grid.nrows == 5);
    CHECK(s->grid.first_top_vertex == 0);
    CHECK(s->grid.start_fid == 0);
    CHECK(s->base_z == 0);  // min 1.0, depth max(10% of 2.5 m, 1 cell) = 1 m
    CHECK(s->geo.origin == dda::Vec3::Zero());
    CHECK(s->geo.crs_wkt.empty());
  }
  std::vector<double> z;
  for (int i = 0; i < 30; ++i) z.push_back(o.v[i][2]);
  const dda::Polyhedron ref = dda::build_obt_polyhedron(side.grid, z, side.base_z);
  const dda::Polyhedron p = to_polyhedron(o);
  CHECK(p.faces == ref.faces);
  REQUIRE(p.vertices.size() == ref.vertices.size());
  for (size_t i = 0; i < p.vertices.size(); ++i) CHECK(p.vertices[i] == ref.vertices[i]);
  CHECK_FALSE(dda::find_defect(p).has_value());
  const double vol = dda::mass_properties(p).volume;
  CHECK(vol > 0);
  CHECK(vol == Approx(prism_volume(side.grid, z, side.base_z)).epsilon(1e-12));
  CHECK(r.err.empty());
}

TEST_CASE("obt_from_raster + write_obt_obj reproduce build_obt_polyhedron exactly on maunga-whau", "[raster]") {
  const dda::Raster ras = dda::read_raster(kMaunga, {});
  CHECK(ras.ncols == 87);
  CHECK(ras.nrows == 61);
  const dda::ObtFromDem obt = dda::obt_from_raster(ras, {});
  std::ostringstream s;
  dda::write_obt_obj(obt.terrain, obt.geo, s);
  const dda::Polyhedron p = to_polyhedron(read_obj(s.str()));
  const dda::Polyhedron& ref = obt.terrain.shape;
  CHECK(p.faces == ref.faces);
  REQUIRE(p.vertices.size() == ref.vertices.size());
  bool same = true;
  for (size_t i = 0; i < p.vertices.size(); ++i) same = same && p.vertices[i] == ref.vertices[i];
  CHECK(same);
  const std::string body = s.str().substr(s.str().find("\nv "));
  CHECK(body.find('e') == std::string::npos);  // fixed notation, never an exponent
  // NW corner of the raster (row 0, col 0) is OBT vertex (0, nrows).
  CHECK(obt.terrain.z[obt.terrain.grid.vertex_id(0, 60)] + obt.geo.origin.z() == ras.at(0, 0));
  CHECK(obt.terrain.z[obt.terrain.grid.vertex_id(0, 0)] + obt.geo.origin.z() == ras.at(60, 0));
  CHECK(dda::mass_properties(ref).volume ==
        Approx(prism_volume(obt.terrain.grid, obt.terrain.z, obt.terrain.base_z)).epsilon(1e-10));
}

TEST_CASE("maunga-whau OBJ: local origin, float32 round trip keeps elevations within 1 mm", "[raster]") {
  TempDir tmp;
  const std::string out = tmp / "mw.obj";
  REQUIRE(run(bin("asc2obj") + " -q '" + kMaunga + "' '" + out + "'", tmp).code == 0);
  const std::string text = slurp(out);
  const auto hdr = dda::parse_obj_grid_comments(text, out);
  REQUIRE(hdr);
  CHECK(hdr->geo.origin.x() == 1756435);  // top vertex nearest the centre: col 43, row 30
  CHECK(hdr->geo.origin.y() == 5916305);
  CHECK(hdr->geo.origin.z() == 90);        // multiple of 10 m at or below the minimum (94 m)
  CHECK(hdr->grid.x0 == -430);
  CHECK(hdr->grid.y0 == -300);
  CHECK(hdr->geo.crs_wkt.find("New Zealand Transverse Mercator") != std::string::npos);
  CHECK(hdr->geo.crs_wkt.find('\n') == std::string::npos);
  const dda::Raster ras = dda::read_raster(kMaunga, {});
  const Obj o = read_obj(text);
  const dda::ObtGrid& g = hdr->grid;
  double worst = 0;
  for (int c = 0; c <= g.ncols; ++c)
    for (int r = 0; r <= g.nrows; ++r) {
      const auto& v = o.vf[g.vertex_id(c, r)];
      worst = std::max(worst, std::fabs(double(v[2]) + hdr->geo.origin.z() - ras.at(g.nrows - r, c)));
      worst = std::max(worst, std::fabs(double(v[0]) + hdr->geo.origin.x() - ras.centre_x(c)));
      worst = std::max(worst, std::fabs(double(v[1]) + hdr->geo.origin.y() - ras.centre_y(g.nrows - r)));
    }
  CHECK(worst < 1e-3);
}

TEST_CASE("GeoTIFF input gives the same OBT as the ASCII grid", "[raster]") {
  TempDir tmp;
  dda::Raster ras = dda::read_raster(kMaunga, {});
  dda::write_raster(ras, tmp / "mw.tif");
  REQUIRE(run(bin("asc2obj") + " -q '" + tmp / "mw.tif" + "' '" + tmp / "a.obj" + "'", tmp).code == 0);
  REQUIRE(run(bin("asc2obj") + " -q '" + kMaunga + "' - > '" + tmp / "b.obj" + "'", tmp).code == 0);
  // From the vertices on: the object names differ (terrain@a.obj.grid.json names a's sidecar; b,
  // written to stdout, has none).
  auto body = [](const std::string& s) { return s.substr(s.find('\n', s.find("\no terrain") + 1)); };
  const std::string a = slurp(tmp / "a.obj"), b = slurp(tmp / "b.obj");
  CHECK(body(a) == body(b));  // the CRS WKT may be spelled differently after the GeoTIFF round trip
  const auto ga = dda::parse_obj_grid_comments(a, "a"), gb = dda::parse_obj_grid_comments(b, "b");
  REQUIRE(ga);
  REQUIRE(gb);
  CHECK(ga->geo.origin == gb->geo.origin);
  CHECK(ga->base_z == gb->base_z);
  CHECK(ga->geo.crs_wkt.find("New Zealand Transverse Mercator") != std::string::npos);
  CHECK_FALSE(exists(tmp / "b.obj.grid.json"));  // stdout: no sidecar unless --sidecar
}

TEST_CASE("asc2obj options: crop, cell size, geographic raster reprojected with a note", "[raster]") {
  TempDir tmp;
  const std::string out = tmp / "c.obj";
  REQUIRE(run(bin("asc2obj") + " -q --crop 1756200 5916100 1756500 5916400 '" + kMaunga + "' '" + out + "'", tmp).code == 0);
  auto g = dda::parse_obj_grid_comments(slurp(out), out);
  REQUIRE(g);
  CHECK(g->grid.ncols == 29);  // pixel centres 1756205 .. 1756495
  CHECK(g->grid.nrows == 29);
  REQUIRE(run(bin("asc2obj") + " -q --cell-size 5 '" + kMaunga + "' '" + out + "'", tmp).code == 0);
  g = dda::parse_obj_grid_comments(slurp(out), out);
  REQUIRE(g);
  CHECK(g->grid.cell_size == 5);

  // The same grid labelled in degrees: never taken as metres, reprojected to UTM with a note.
  dda::Raster ras = dda::read_raster(kMaunga, {});
  ras.x_left = 174.76;
  ras.y_top = -36.87;
  ras.cell_size = 0.0001;
  ras.crs_wkt = dda::crs_to_wkt("EPSG:4326");
  dda::write_raster(ras, tmp / "geo.tif");
  const Run r = run(bin("asc2obj") + " '" + tmp / "geo.tif" + "' '" + out + "'", tmp);
  CHECK(r.code == 0);
  CHECK(r.err.find("never taken as metres") != std::string::npos);
  CHECK(r.err.find("UTM zone 60S") != std::string::npos);
  g = dda::parse_obj_grid_comments(slurp(out), out);
  REQUIRE(g);
  CHECK(g->geo.crs_wkt.find("UTM zone 60S") != std::string::npos);
  CHECK(g->grid.cell_size > 5);
  CHECK(g->grid.cell_size < 12);
  // A geographic target cannot be used.
  const Run bad = run(bin("asc2obj") + " --t-srs EPSG:4326 '" + tmp / "geo.tif" + "' '" + tmp / "x.obj" + "'", tmp);
  CHECK(bad.code == 1);
  CHECK_FALSE(exists(tmp / "x.obj"));
}

TEST_CASE("asc2obj rejects bad input with a one-line message naming the file, and writes nothing",
          "[raster]") {
  TempDir tmp;
  const std::string good = slurp(kMaunga);
  auto lines = [&] {
    std::vector<std::string> l;
    std::istringstream in(good);
    std::string s;
    while (std::getline(in, s)) l.push_back(s);
    return l;
  }();
  auto join = [](const std::vector<std::string>& l, size_t n) {
    std::string s;
    for (size_t i = 0; i < n && i < l.size(); ++i) s += l[i] + "\n";
    return s;
  };
  auto with_line = [&](size_t i, const std::string& repl) {
    auto l = lines;
    l[i] = repl;
    return join(l, l.size());
  };
  auto first_value_replaced = [&](size_t i, const std::string& v) {
    return with_line(i, v + lines[i].substr(lines[i].find(' ')));
  };
  struct Case {
    const char* name;
    std::string text;
    const char* expect;  // part of the message
  };
  std::vector<Case> cases = {
      {"truncated", join(lines, 30), "truncated.asc:30: file ends after"},
      {"lying-ncols", with_line(0, "ncols 88"), "lying-ncols.asc:67: file ends after"},
      {"lying-nrows", with_line(1, "nrows 60"), "lying-nrows.asc:67: more values than"},
      {"swapped", with_line(0, "ncols 61") /* and nrows below */, ""},
      {"non-numeric", first_value_replaced(9, "1O5"), "non-numeric.asc:10: value 1 on the line: '1O5' is not a number"},
      {"nan", first_value_replaced(9, "NaN"), "nan.asc:10: value 1 on the line is NaN"},
      {"hole", first_value_replaced(11, "-9999"), "hole.asc:12: NODATA hole at row 5, col 0"},
      {"bad-header", with_line(4, "cellsize ten"), "bad-header.asc:5: header cellsize: 'ten' is not a finite number"},
  };
  {
    auto l = lines;
    l[0] = "ncols 61";
    l[1] = "nrows 87";
    cases[3].text = join(l, l.size());
    cases[3].expect = "swapped.asc:7: line holds 87 values but the header says ncols 61";
  }
  for (const Case& c : cases) {
    SECTION(c.name) {
      const std::string in = tmp / (std::string(c.name) + ".asc"), out = tmp / "out.obj";
      std::ofstream(in) << c.text;
      std::ofstream(tmp / (std::string(c.name) + ".prj")) << slurp(src("samples/maunga-whau/dem.prj"));
      const Run r = run(bin("asc2obj") + " '" + in + "' '" + out + "'", tmp);
      CHECK(r.code == 1);
      INFO(r.err);
      CHECK(r.err.find(c.expect) != std::string::npos);
      CHECK(r.err.rfind("asc2obj: error: " + in, 0) == 0);
      CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
      CHECK_FALSE(exists(out));
      CHECK_FALSE(exists(out + ".grid.json"));
      if (std::string(c.name) == "hole") {
        CHECK(r.err.find("--fill-nodata") != std::string::npos);
        CHECK(r.err.find("map x 1756005.000, y 5916555.000") != std::string::npos);
        const Run f = run(bin("asc2obj") + " --fill-nodata '" + in + "' '" + out + "'", tmp);
        CHECK(f.code == 0);
        CHECK(f.err.find("filled 1 NODATA pixels") != std::string::npos);
        CHECK(exists(out));
      }
    }
  }
  SECTION("missing file") {
    const Run r = run(bin("asc2obj") + " '" + tmp / "nope.asc" + "' '" + tmp / "out.obj" + "'", tmp);
    CHECK(r.code == 1);
    CHECK(r.err == "asc2obj: error: " + tmp / "nope.asc" + ": no such file\n");
    CHECK_FALSE(exists(tmp / "out.obj"));
  }
  SECTION("usage") {
    CHECK(run(bin("asc2obj") + " --bogus x y", tmp).code == 2);
    CHECK(run(bin("asc2obj") + " --help > /dev/null", tmp).code == 0);
    CHECK(run(bin("asc2obj") + " --version > /dev/null", tmp).code == 0);
  }
}

TEST_CASE("grid sidecar: write -> read round trip and element errors", "[raster]") {
  TempDir tmp;
  dda::GridSidecar s;
  s.grid.x0 = -430.5;
  s.grid.y0 = 0.1;
  s.grid.cell_size = 2.5;
  s.grid.ncols = 7;
  s.grid.nrows = 3;
  s.base_z = -6.1;
  s.geo.origin = dda::Vec3(1756435, 5916305.25, 90);
  s.geo.crs_wkt = "PROJCS[\"x \\\"y\\\"\"]";
  dda::write_grid_sidecar(s, tmp / "s.json");
  const dda::GridSidecar t = dda::read_grid_sidecar(tmp / "s.json");
  CHECK(t.grid.x0 == s.grid.x0);
  CHECK(t.grid.y0 == s.grid.y0);
  CHECK(t.grid.cell_size == 2.5);
  CHECK(t.grid.ncols == 7);
  CHECK(t.grid.nrows == 3);
  CHECK(t.base_z == -6.1);
  CHECK(t.geo.origin == s.geo.origin);
  CHECK(t.geo.crs_wkt == s.geo.crs_wkt);
  std::string text = dda::format_grid_sidecar(s);
  const std::string bad = text.replace(text.find("\"ncols\":7"), 9, "\"ncols\":0");
  CHECK_THROWS_WITH(dda::parse_grid_sidecar(bad, "b.json"), Catch::Contains("b.json: element ncols"));
  CHECK_THROWS_AS(dda::read_grid_sidecar(tmp / "missing.json"), dda::InputError);
  CHECK_THROWS_WITH(dda::parse_obj_grid_comments("# dda-grid 0 0 1 4\nv 0 0 0\n", "t.obj"),
                    Catch::Contains("t.obj:1: malformed '# dda-grid'"));
  CHECK_FALSE(dda::parse_obj_grid_comments("# nothing\nv 0 0 0\n", "t.obj").has_value());
}

TEST_CASE("asc2obj: a raster without CRS whose georeference looks like degrees is refused naming --s-srs",
          "[raster]") {
  TempDir tmp;
  dda::Raster ras = dda::read_raster(kMaunga, {});
  ras.x_left = 174.76;
  ras.y_top = -36.87;
  ras.cell_size = 0.00083;
  ras.crs_wkt.clear();
  dda::write_raster(ras, tmp / "deg.asc");
  const std::string out = tmp / "d.obj";
  Run r = run(bin("asc2obj") + " '" + tmp / "deg.asc" + "' '" + out + "'", tmp);
  INFO(r.err);
  CHECK(r.code == 1);  // before: exit 0, a terrain of 0.00083 m cells
  CHECK(r.err.find("looks like degrees") != std::string::npos);
  CHECK(r.err.find("--s-srs") != std::string::npos);
  CHECK_FALSE(exists(out));
  r = run(bin("asc2obj") + " --s-srs EPSG:4326 '" + tmp / "deg.asc" + "' '" + out + "'", tmp);
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(r.err.find("UTM zone 60S") != std::string::npos);
  const auto g = dda::parse_obj_grid_comments(slurp(out), out);
  REQUIRE(g);
  CHECK(g->grid.cell_size > 50);  // 0.00083 degrees is about 75 m x 92 m
}

TEST_CASE("asc2obj: --cell-size coarsening and square resampling leave no empty edge row or column", "[raster]") {
  TempDir tmp;
  const std::string out = tmp / "c.obj";
  // samples/maunga-whau/dem.asc --cell-size 20: before, refused as a NODATA hole on the edge.
  Run r = run(bin("asc2obj") + " -q --cell-size 20 '" + kMaunga + "' '" + out + "'", tmp);
  INFO(r.err);
  REQUIRE(r.code == 0);
  auto g = dda::parse_obj_grid_comments(slurp(out), out);
  REQUIRE(g);
  CHECK(g->grid.cell_size == 20);
  // Input area x 1756000..1756870, y 5916000..5916610: 20 m pixels inside it, edges on multiples of 20.
  CHECK(g->grid.ncols == 42);  // pixel centres 1756010 .. 1756850
  CHECK(g->grid.nrows == 29);  // 5916010 .. 5916590
  CHECK(g->grid.x0 + g->geo.origin.x() == 1756010);
  // Non-square cells (10 x 7 m) are resampled to 7 m squares, inside the input as well.
  dda::Raster ras = dda::read_raster(kMaunga, {});
  ras.crs_wkt.clear();
  dda::write_raster(ras, tmp / "sq.asc");
  std::string text = slurp(tmp / "sq.asc");
  const size_t at = text.find("cellsize");
  REQUIRE(at != std::string::npos);
  const size_t eol = text.find('\n', at);
  text.replace(at, eol - at, "dx 10\ndy 7");
  std::ofstream(tmp / "rect.asc") << text;
  r = run(bin("asc2obj") + " '" + tmp / "rect.asc" + "' '" + out + "'", tmp);
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(r.err.find("non-square cells") != std::string::npos);
}

TEST_CASE("asc2obj --crop: the pixels whose centres lie in the closed box, with and without resampling",
          "[raster]") {
  TempDir tmp;
  const std::string out = tmp / "c.obj";
  // Box edges through pixel centres take those pixels.
  REQUIRE(run(bin("asc2obj") + " -q --crop 1756205 5916105 1756495 5916395 '" + kMaunga + "' '" + out + "'", tmp).code == 0);
  auto g = dda::parse_obj_grid_comments(slurp(out), out);
  REQUIRE(g);
  CHECK(g->grid.ncols == 29);
  CHECK(g->grid.nrows == 29);
  CHECK(g->grid.x0 + g->geo.origin.x() == 1756205);
  // Resampled to 20 m: centres on 1756210, 1756230, ... all inside the box (before: up to 1.5 m and
  // more outside, the box taken as the grid's snapped outer extent).
  const Run r = run(bin("asc2obj") + " -q --cell-size 20 --crop 1756200 5916100 1756500 5916400 '" + kMaunga + "' '" + out + "'", tmp);
  INFO(r.err);
  REQUIRE(r.code == 0);
  g = dda::parse_obj_grid_comments(slurp(out), out);
  REQUIRE(g);
  const double ox = g->geo.origin.x(), oy = g->geo.origin.y();
  CHECK(g->grid.x0 + ox == 1756210);
  CHECK(g->grid.x1() + ox == 1756490);
  CHECK(g->grid.y0 + oy == 5916110);
  CHECK(g->grid.y1() + oy == 5916390);
}
