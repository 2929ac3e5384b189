// BLK files (docs/blk-format.md): byte-identical round trip, error messages with the right line
// numbers, and the round trip of a 2000 x 2000 terrain (its write and parse times are printed).
#include <catch2/catch.hpp>

#include <chrono>
#include <ctime>
#include <fstream>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "io/blk.h"
#include "model/obt_block.h"
#include "util/error.h"
#include "util/number_format.h"

using namespace dda;

namespace {

Polyhedron cube(const Vec3& o, double a) {
  Polyhedron p;
  for (int k = 0; k < 2; ++k) {
    p.vertices.push_back(o + Vec3(0, 0, k * a));
    p.vertices.push_back(o + Vec3(a, 0, k * a));
    p.vertices.push_back(o + Vec3(a, a, k * a));
    p.vertices.push_back(o + Vec3(0, a, k * a));
  }
  p.faces = {{3, 2, 1, 0}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  return p;
}

Polyhedron l_prism(const Vec3& o) {
  const double xy[6][2] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  Polyhedron p;
  for (int k = 0; k < 2; ++k)
    for (const auto& q : xy) p.vertices.push_back(o + Vec3(q[0], q[1], 0.7 * k));
  p.faces = {{5, 4, 3, 2, 1, 0}, {6, 7, 8, 9, 10, 11}};
  for (int i = 0; i < 6; ++i) p.faces.push_back({i, (i + 1) % 6, 6 + (i + 1) % 6, 6 + i});
  return p;
}

Terrain make_terrain(int ncols, int nrows, double dl) {
  Terrain t;
  t.name = "ground";
  t.material = 1;
  t.grid.x0 = -12.5;
  t.grid.y0 = 1.0 / 3;
  t.grid.cell_size = dl;
  t.grid.ncols = ncols;
  t.grid.nrows = nrows;
  t.z.resize(static_cast<size_t>(t.grid.vertex_count()));
  for (size_t i = 0; i < t.z.size(); ++i) t.z[i] = 100 + 7 * std::sin(0.001 * static_cast<double>(i)) + 0.1 * static_cast<double>(i % 3);
  t.base_z = 50;
  t.shape = build_obt_polyhedron(t.grid, t.z, t.base_z);
  return t;
}

Scene make_scene() {
  Scene s;
  s.geo.origin = Vec3(1756000.25, 5917000.5, -0.0);
  s.geo.crs_wkt = R"(PROJCS["NZGD2000 / New Zealand Transverse Mercator 2000",AUTHORITY["EPSG","2193"]] # not a comment)";
  s.materials = {{"rock", 2500, 5e9, 0.25}, {"soil-1", 1900.5, 1.0 / 3 * 1e8, 0.1 + 0.2}};
  s.contact = {20, 1e-7, 1e9, 0};
  s.blocks.push_back({"b1", 0, cube(Vec3(0.1, 0.2, 0.3), 1)});
  s.blocks.push_back({"b2", 1, l_prism(Vec3(-3, 1e-3, 2.0 / 3))});
  s.terrain = make_terrain(4, 3, 2.5);
  s.fixed_points = {{0, Vec3(0.1, 0.2, 0.3)}};
  s.load_points = {{1, Vec3(-2.5, 0.5, 1), Vec3(0, 0, -9810)}, {0, Vec3(0.5, 0.5, 1.3), Vec3(1e3, 0, 0)}};
  s.measured_points = {{1, Vec3(-2, 0.5, 1)}};
  return s;
}

std::string read_file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string to_text(const Scene& s) {
  std::ostringstream out;
  write_blk(s, out);
  return out.str();
}

// The message of the InputError that parsing `text` throws ("" if it parses).
std::string error_of(const std::string& text) {
  try {
    parse_blk(text, "t.blk");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A small valid BLK; line numbers matter for the error tests below.
const std::vector<std::string> kBase = {
    "landslide-dda-blk 1",                         // 1
    "# test scene",                                // 2
    "georeference",                                // 3
    "  origin 1756000 5917000 0",                  // 4
    "  crs_wkt PROJCS[\"NZGD2000 / NZTM 2000\"]",  // 5
    "end",                                         // 6
    "material rock",                               // 7
    "  density 2500",                              // 8
    "  youngs_modulus 5e9",                        // 9
    "  poisson_ratio 0.25",                        // 10
    "end",                                         // 11
    "contact",                                     // 12
    "  friction_angle_deg 20",                     // 13
    "  cohesion 0",                                // 14
    "  normal_stiffness 1e9",                      // 15
    "  shear_stiffness 0",                         // 16
    "end",                                         // 17
    "block b1",                                    // 18
    "  material rock",                             // 19
    "  vertices 8",                                // 20
    "    0 0 0", "    1 0 0", "    1 1 0", "    0 1 0",  // 21-24
    "    0 0 1", "    1 0 1", "    1 1 1", "    0 1 1",  // 25-28
    "  faces 6",                                   // 29
    "    3 2 1 0",                                 // 30
    "    4 5 6 7",                                 // 31
    "    0 1 5 4",                                 // 32
    "    1 2 6 5",                                 // 33
    "    2 3 7 6",                                 // 34
    "    3 0 4 7",                                 // 35
    "end",                                         // 36
    "terrain ground",                              // 37
    "  material rock",                             // 38
    "  grid -2 -2 2 2 2 0 0",                      // 39
    "  base_z -5",                                 // 40
    "  elevations",                                // 41
    "    0 0 0",                                   // 42
    "    0 0.5 0",                                 // 43
    "    0 0 0",                                   // 44
    "end",                                         // 45
    "fixed_point b1 0 0 0",                        // 46
    "load_point b1 0.5 0.5 1 0 0 -1000",           // 47
    "measured_point b1 0.5 0.5 0.5",               // 48
};

// kBase with line `n` (1-based) replaced by `with` (which may hold several lines).
std::string edited(std::initializer_list<std::pair<int, std::string>> edits) {
  std::vector<std::string> lines = kBase;
  for (const auto& e : edits) lines[static_cast<size_t>(e.first - 1)] = e.second;
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

void check_error(const std::string& text, int line, const std::string& what) {
  const std::string msg = error_of(text);
  INFO("message: " << msg);
  const std::string prefix = "t.blk:" + std::to_string(line) + ": ";
  CHECK(msg.rfind(prefix, 0) == 0);
  CHECK(msg.find(what) != std::string::npos);
}

}  // namespace

TEST_CASE("BLK: the hand-written sample parses into the expected scene", "[blk]") {
  const Scene s = parse_blk(edited({}), "t.blk");
  CHECK(s.geo.origin == Vec3(1756000, 5917000, 0));
  CHECK(s.geo.crs_wkt == "PROJCS[\"NZGD2000 / NZTM 2000\"]");
  REQUIRE(s.materials.size() == 1);
  CHECK(s.materials[0].youngs_modulus == 5e9);
  CHECK(s.contact.normal_stiffness == 1e9);
  REQUIRE(s.blocks.size() == 1);
  CHECK(s.blocks[0].shape.faces.size() == 6);
  REQUIRE(s.terrain);
  CHECK(s.terrain->z[4] == 0.5);  // column 1, row 1
  // The reader leaves the polyhedron to whoever needs it (the run holds the OBT as its grid).
  CHECK(s.terrain->shape.vertices.empty());
  const Polyhedron obt = build_obt_polyhedron(s.terrain->grid, s.terrain->z, s.terrain->base_z);
  CHECK(obt.vertices.size() == 9 + 4);
  CHECK(obt.faces.size() == 8 + 5);
  // 4 x 4 x 5 m prism plus the hat of the raised centre vertex: 6 triangles of 2 m^2, 0.5 m / 3 each.
  CHECK(mass_properties(obt).volume == Approx(82).epsilon(1e-12));
  REQUIRE(s.load_points.size() == 1);
  CHECK(s.load_points[0].force == Vec3(0, 0, -1000));
}

TEST_CASE("BLK: write -> read -> write is byte-identical for 2 blocks + terrain + points, and the "
          "numbers come back bit for bit", "[blk]") {
  const Scene a = make_scene();
  const std::string t1 = to_text(a);
  const Scene b = parse_blk(t1, "round.blk");
  const std::string t2 = to_text(b);
  CHECK(t1 == t2);
  CHECK(t1.rfind("landslide-dda-blk 1\n", 0) == 0);
  CHECK(b.geo.crs_wkt == a.geo.crs_wkt);
  CHECK(std::signbit(b.geo.origin.z()));
  REQUIRE(b.materials.size() == 2);
  CHECK(b.materials[1].youngs_modulus == a.materials[1].youngs_modulus);
  CHECK(b.materials[1].poisson_ratio == a.materials[1].poisson_ratio);
  CHECK(b.contact.cohesion == 1e-7);
  REQUIRE(b.blocks.size() == 2);
  CHECK(b.blocks[1].material == 1);
  CHECK(b.blocks[1].shape.vertices == a.blocks[1].shape.vertices);
  CHECK(b.blocks[1].shape.faces == a.blocks[1].shape.faces);
  REQUIRE(b.terrain);
  CHECK(b.terrain->grid.y0 == a.terrain->grid.y0);
  CHECK(b.terrain->z == a.terrain->z);
  CHECK(b.terrain->base_z == a.terrain->base_z);
  const Polyhedron pa = build_obt_polyhedron(a.terrain->grid, a.terrain->z, a.terrain->base_z);
  const Polyhedron pb = build_obt_polyhedron(b.terrain->grid, b.terrain->z, b.terrain->base_z);
  CHECK(pb.vertices == pa.vertices);
  CHECK(pb.faces == pa.faces);
  CHECK(b.load_points[0].block == 1);
  CHECK(b.load_points[1].force == a.load_points[1].force);
  CHECK(b.measured_points[0].position == a.measured_points[0].position);
}

TEST_CASE("BLK: write_blk_file writes atomically and read_blk reads it back", "[blk]") {
  const auto dir = std::filesystem::temp_directory_path() / ("dda-blk-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "scene.blk").string();
  const Scene a = make_scene();
  write_blk_file(a, path);
  CHECK(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()) == 1);
  CHECK(to_text(read_blk(path)) == to_text(a));
  CHECK_THROWS_AS(read_blk((dir / "missing.blk").string()), InputError);
  CHECK_THROWS_AS(write_blk_file(a, (dir / "no-such-dir" / "x.blk").string()), InputError);
  std::filesystem::remove_all(dir);
}

TEST_CASE("BLK: comments, blank lines, tabs and CRLF line ends are accepted", "[blk]") {
  std::string text = edited({{8, "\tdensity 2500   # kg/m^3"}, {2, ""}});
  std::string crlf;
  for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  CHECK(error_of(crlf).empty());
  CHECK(parse_blk(crlf, "t.blk").materials[0].density == 2500);
}

TEST_CASE("BLK errors: version line and syntax give file:line", "[blk]") {
  check_error(edited({{1, "landslide-dda-blk 4"}}), 1, "unsupported BLK version '4'");  // 3 is read since pairs and obstacles
  check_error(edited({{1, "landslide-dda-blk 0"}}), 1, "unsupported BLK version '0'");
  check_error(edited({{1, "hello"}}), 1, "not a landslide-dda BLK file");
  check_error("", 1, "not a landslide-dda BLK file");
  check_error(edited({{4, "  origin 1 2"}}), 4, "'origin' needs 3 numbers");
  check_error(edited({{8, "  density 2500 kg"}}), 8, "'density' needs 1 number, found 2");
  check_error(edited({{36, "# end removed"}}), 37, "block 'b1' opened on line 18 has no 'end' before 'terrain'");
  check_error(edited({{48, "end"}}), 48, "'end' without an open section");
  check_error(edited({{45, "# end removed"}, {46, ""}, {47, ""}, {48, ""}}), 48,
              "unexpected end of file: terrain 'ground' opened on line 37 has no 'end'");
  check_error(edited({{9, "  density 2400"}}), 9, "duplicate 'density' in material 'rock' (first on line 8)");
  check_error(edited({{10, "# poisson_ratio missing"}}), 11, "material 'rock' is missing 'poisson_ratio'");
  check_error(edited({{12, "material rock"}}), 12, "duplicate material name 'rock' (first on line 7)");
}

TEST_CASE("BLK errors: unknown keywords", "[blk]") {
  check_error(edited({{8, "  densty 2500"}}), 8, "unknown keyword 'densty' in material 'rock'");
  check_error(edited({{46, "fixpoint b1 0 0 0"}}), 46, "unknown keyword 'fixpoint'");
  check_error(edited({{41, "  elevation"}}), 41, "unknown keyword 'elevation' in terrain 'ground'");
}

TEST_CASE("BLK errors: bad numbers (trailing garbage, NaN, inf, overflow)", "[blk]") {
  check_error(edited({{9, "  youngs_modulus 5e9x"}}), 9, "bad number '5e9x'");
  check_error(edited({{9, "  youngs_modulus nan"}}), 9, "bad number 'nan'");
  check_error(edited({{9, "  youngs_modulus inf"}}), 9, "bad number 'inf'");
  check_error(edited({{9, "  youngs_modulus 1e999"}}), 9, "bad number '1e999'");
  check_error(edited({{22, "    1 0,5 0"}}), 22, "bad number '0,5'");
  check_error(edited({{43, "    0 +0.5 0"}}), 43, "bad number '+0.5'");
  check_error(edited({{31, "    4 5 6.0 7"}}), 31, "bad vertex index '6.0'");
  check_error(edited({{20, "  vertices eight"}}), 20, "bad vertex count 'eight'");
}

TEST_CASE("BLK errors: material and contact values out of range", "[blk]") {
  check_error(edited({{8, "  density 0"}}), 8, "density must be > 0");
  check_error(edited({{9, "  youngs_modulus -1"}}), 9, "youngs_modulus must be > 0");
  check_error(edited({{10, "  poisson_ratio 0.5"}}), 10, "poisson_ratio must be in (-1, 0.5) (got 0.5)");
  check_error(edited({{10, "  poisson_ratio -1"}}), 10, "poisson_ratio must be in (-1, 0.5)");
  check_error(edited({{13, "  friction_angle_deg 90"}}), 13, "friction_angle_deg must be in [0, 90)");
  check_error(edited({{13, "  friction_angle_deg -0.5"}}), 13, "friction_angle_deg must be in [0, 90)");
  check_error(edited({{14, "  cohesion -1"}}), 14, "cohesion must be >= 0");
  check_error(edited({{15, "  normal_stiffness -1e9"}}), 15, "normal_stiffness must be >= 0");
  check_error(edited({{16, "  shear_stiffness -1"}}), 16, "shear_stiffness must be >= 0");
}

TEST_CASE("BLK errors: unknown material and block names", "[blk]") {
  check_error(edited({{19, "  material granite"}}), 19, "unknown material 'granite'");
  check_error(edited({{38, "  material granite"}}), 38, "unknown material 'granite'");
  check_error(edited({{47, "load_point b9 0.5 0.5 1 0 0 -1000"}}), 47, "unknown block 'b9'");
  check_error(edited({{48, "measured_point ground 0 0 0"}}), 48, "'ground' is the terrain");
  check_error(edited({{37, "terrain b1"}}), 37, "duplicate block name 'b1' (first on line 18)");
}

TEST_CASE("BLK errors: wrong counts of vertices, faces, face indices and points", "[blk]") {
  check_error(edited({{20, "  vertices 9"}}), 29, "expected 9 vertex lines after line 20, found 8");
  check_error(edited({{29, "  faces 7"}}), 36, "expected 7 face lines after line 29, found 6");
  check_error(edited({{22, "    1 0"}}), 22, "a vertex line needs 3 numbers (x y z), found 2");
  check_error(edited({{30, "    3 2"}}), 30, "a face needs at least 3 vertex indices, found 2");
  check_error(edited({{30, "    3 2 1 8"}}), 30, "vertex index '8' out of range (the block has 8 vertices");
  check_error(edited({{47, "load_point b1 0.5 0.5 1"}}), 47, "'load_point' needs a block name and 6 numbers");
}

TEST_CASE("BLK errors: elevation count not matching the grid, bad grid, base_z", "[blk]") {
  check_error(edited({{43, "    0 0.5"}}), 43, "elevation column 1 has 2 values, expected nrows + 1 = 3");
  check_error(edited({{44, "# column removed"}}), 45, "expected 3 elevation columns (ncols + 1) after line 41, found 2");
  check_error(edited({{44, "    0 0 0\n    0 0 0"}}), 45, "too many elevation columns");
  check_error(edited({{39, "  grid -2 -2 0 2 2 0 0"}}), 39, "grid cell_size must be > 0");
  check_error(edited({{39, "  grid -2 -2 2 2 2 8 6"}}), 39, "first_top_vertex");
  check_error(edited({{39, "  grid -2 -2 2 2"}}), 39, "'grid' needs 7 values");
  check_error(edited({{40, "  base_z 0"}}), 40, "base_z (0) must be below the lowest elevation (0)");
}

TEST_CASE("BLK errors: an invalid block is reported on its header line with find_defect's phrase",
          "[blk]") {
  check_error(edited({{29, "  faces 5"}, {35, "# face removed"}}), 18,
              "block 'b1': open: edge 0-3 belongs to 1 face");
  check_error(edited({{31, "    7 6 5 4"}}), 18, "block 'b1': inconsistent orientation");
  check_error(edited({{30, "    0 1 2 3"}, {31, "    7 6 5 4"}, {32, "    4 5 1 0"}, {33, "    5 6 2 1"},
                      {34, "    6 7 3 2"}, {35, "    7 4 0 3"}}),
              18, "block 'b1': inverted: faces point inward");
}

TEST_CASE("number_format: shortest round trip and strict parsing", "[blk]") {
  for (double v : {0.1, 1.0 / 3, -2.5e-300, 1e22, 5e-324, 123456789.125, -0.0, 6.02214076e23}) {
    const std::string s = format_double(v);
    const auto back = parse_double(s);
    REQUIRE(back);
    CHECK(std::memcmp(&*back, &v, sizeof v) == 0);
  }
  CHECK(format_double(0.1) == "0.1");
  CHECK(format_double(2500) == "2500");
  CHECK(format_double(5e9) == "5e+09");
  CHECK(format_double(123.45) == "123.45");
  CHECK(format_double(1e22) == "1e+22");
  for (const char* bad : {"", " 1", "1 ", "1x", "nan", "inf", "-inf", "1e999", "+1", "0x10", "1,5", "--1"})
    CHECK_FALSE(parse_double(bad));
  CHECK(parse_int("-42") == -42);
  CHECK_FALSE(parse_int("4.2"));
  CHECK_FALSE(parse_int("99999999999999999999"));
}

// The 2 s write / parse targets are figures, not checks (speed is measured by benchmarks, never
// by timed tests): the test prints them and checks the round trip.
TEST_CASE("BLK: a 2000 x 2000 terrain (4 million elevations) reads back byte-identical (prints the "
          "write and parse CPU time)", "[blk][slow]") {
  Scene s;
  s.materials = {{"rock", 2500, 5e9, 0.25}};
  s.terrain = make_terrain(2000, 2000, 10);  // full 17-digit elevations: the worst case for length
  s.terrain->material = 0;
  const auto dir = std::filesystem::temp_directory_path() / ("dda-blk-big-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string p1 = (dir / "a.blk").string(), p2 = (dir / "b.blk").string();
  // CPU time (std::clock), so that a loaded machine does not fail the test.
  auto cpu = [] { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
  double c0 = cpu();
  write_blk_file(s, p1);
  const double w = cpu() - c0;
  c0 = cpu();
  const Scene b = read_blk(p1);
  const double r = cpu() - c0;
  c0 = cpu();
  const Polyhedron obt = build_obt_polyhedron(s.terrain->grid, s.terrain->z, s.terrain->base_z);
  const double ob = cpu() - c0;
  write_blk_file(b, p2);
  const std::string t1 = read_file_text(p1), t2 = read_file_text(p2);
  WARN("2000 x 2000 BLK: " << t1.size() / 1e6 << " MB; CPU: write " << w << " s, read " << r
                           << " s; the OBT polyhedron (not built on reading) ~" << ob << " s (targets: 2 s each)");
  CHECK(t1 == t2);
  CHECK(b.terrain->z == s.terrain->z);
  CHECK(b.terrain->shape.faces.empty());  // read_blk leaves the polyhedron to whoever needs it
  CHECK(static_cast<long long>(obt.faces.size()) == s.terrain->grid.triangle_count() + 5);
  std::filesystem::remove_all(dir);
}

TEST_CASE("BLK version 2: initial block velocities round trip; version 1 files refuse them; a scene at rest stays version 1",
          "[blk]") {
  Scene s = make_scene();
  CHECK(to_text(s).rfind("landslide-dda-blk 1\n", 0) == 0);
  s.blocks[0].velocity = Vec3(5, 0, -0.25);
  s.blocks[1].angular_velocity = Vec3(0, 0.1, 1.0 / 3);
  const std::string text = to_text(s);
  CHECK(text.rfind("landslide-dda-blk 2\n", 0) == 0);
  const Scene back = parse_blk(text, "v2.blk");
  CHECK(back.blocks[0].velocity == s.blocks[0].velocity);
  CHECK(back.blocks[0].angular_velocity == Vec3::Zero());
  CHECK(back.blocks[1].angular_velocity == s.blocks[1].angular_velocity);
  CHECK(to_text(back) == text);
  // The same keys in a file that says version 1: refused, naming the line.
  std::string v1 = text;
  v1.replace(0, std::string("landslide-dda-blk 2").size(), "landslide-dda-blk 1");
  const std::string e = error_of(v1);
  CHECK(e.find("'velocity' needs BLK version 2") != std::string::npos);
  CHECK(e.rfind("t.blk:", 0) == 0);
}

TEST_CASE("BLK: an initial motion no landslide has (1e30 m/s, or corners above 1000 m/s) is refused at its line; 100 m/s is read",
          "[blk]") {
  Scene s = make_scene();
  s.blocks[0].velocity = Vec3(100, 0, 0);  // a fast rock avalanche: fine
  CHECK(parse_blk(to_text(s), "fast.blk").blocks[0].velocity.x() == 100);
  s.blocks[0].velocity = Vec3(1e30, 0, 0);
  std::string text = to_text(s);
  std::string e = error_of(text);
  const size_t line = 1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<long>(text.find("velocity 1e+30")), '\n'));
  CHECK(e.rfind("t.blk:" + std::to_string(line) + ":", 0) == 0);
  CHECK(e.find("initial speed 1e+30 m/s is above 1000 m/s") != std::string::npos);
  // Spin: 1e4 rad/s on a block about a metre across moves its corners at several km/s.
  s.blocks[0].velocity = Vec3::Zero();
  s.blocks[0].angular_velocity = Vec3(0, 0, 1e4);
  e = error_of(to_text(s));
  CHECK(e.find("initial angular velocity 10000 rad/s moves the block's corners at") != std::string::npos);
  CHECK(e.find("check the units (rad/s") != std::string::npos);
}
