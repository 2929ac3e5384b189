// [hostile] Readers refuse lying sizes before they allocate, binary junk, garbage lines and
// overlong tokens (issue 11 items 1, 4, 5, 8, 11): one short line naming the file and line.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "io/blk.h"
#include "io/grid_sidecar.h"
#include "io/mesh_reader.h"
#include "terrain/obj_blocks.h"
#include "io/obj_terrain_writer.h"
#include "io/ascii_grid.h"
#include "io/raster.h"
#include "io/run_control.h"
#include "model/obt_grid.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/text_check.h"
#include "../sim_fixtures.h"
#include "../tool_test_util.h"

using namespace dda;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& tag) { return dda_test::scratch_dir("hostile_" + tag); }

void write_file(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

// The message of the InputError `f` throws ("" if it throws none).
template <class F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A terrain OBJ as asc2obj writes it, from the paper-simple sample's 5 x 6 DEM.
std::string sample_terrain_obj() {
  Terrain t = testing::make_terrain(4, 5, 1, 0, 0, [](double x, double y) { return 0.3 * x + 0.1 * y; });
  std::ostringstream o;
  write_obt_obj(t, GeoReference{}, o, "test");
  return o.str();
}

}  // namespace

TEST_CASE("excerpt quotes a short printable part of a token", "[hostile]") {
  CHECK(excerpt("abc") == "'abc'");
  CHECK(excerpt(std::string("a\0b", 3)) == "'a\\x00b'");
  const std::string big(1 << 20, 'x');
  const std::string e = excerpt(big);
  CHECK(e.size() < 80);
  CHECK(e.find("1048576 bytes") != std::string::npos);
}

TEST_CASE("ObtGrid counts do not overflow int for huge grids", "[hostile]") {
  ObtGrid g;
  g.ncols = 2147483647;
  g.nrows = 1;
  CHECK(g.vertex_count() == 2LL * 2147483648LL);
  CHECK(g.triangle_count() == 2LL * 2147483647LL);
  CHECK(grid_size_problem(g).find("too large") != std::string::npos);
  g.ncols = 40000;
  g.nrows = 50000;
  CHECK_FALSE(grid_size_problem(g).empty());  // 4e9 triangles
  g.ncols = 100;
  g.nrows = 100;
  CHECK(grid_size_problem(g).empty());
}

TEST_CASE("obj2blk refuses a dda-grid header that claims more cells than the file has", "[hostile]") {
  const fs::path d = temp_dir("grid");
  std::string obj = sample_terrain_obj();
  const size_t at = obj.find("# dda-grid");
  REQUIRE(at != std::string::npos);
  const size_t eol = obj.find('\n', at);
  for (const std::string& claim : {std::string("# dda-grid 0 0 1 40000 50000 0 0 -5"),
                                   std::string("# dda-grid 0 0 1 2147483647 5 0 0 -5")}) {
    std::string lie = obj;
    lie.replace(at, eol - at, claim);
    write_file(d / "t.obj", lie);
    ObjToBlkOptions o;
    o.terrain_path = (d / "t.obj").string();
    o.auto_sidecar = false;
    const std::string msg = input_error_of([&] { obj_to_scene(o); });
    INFO(msg);
    CHECK(msg.find((d / "t.obj").string()) != std::string::npos);
    CHECK((msg.find("too large") != std::string::npos || msg.find("top vertices") != std::string::npos));
  }
  // Through a sidecar (--grid) too.
  GridSidecar s;
  s.grid.ncols = 2147483647;
  s.grid.nrows = 1;
  write_file(d / "g.json", format_grid_sidecar(s));
  CHECK(input_error_of([&] { read_grid_sidecar((d / "g.json").string()); }).find("too large") != std::string::npos);
  s.grid.ncols = 40000;
  s.grid.nrows = 50000;
  write_file(d / "g.json", format_grid_sidecar(s));
  write_file(d / "t.obj", obj);
  ObjToBlkOptions o;
  o.terrain_path = (d / "t.obj").string();
  o.grid_path = (d / "g.json").string();
  CHECK_FALSE(input_error_of([&] { obj_to_scene(o); }).empty());
  // A JSON error quotes a short excerpt of the token, not the whole of it.
  const std::string long_token = input_error_of(
      [&] { parse_grid_sidecar("{\"format\":\"" + std::string(1000000, 'a'), "g.json"); });
  CHECK(long_token.find("g.json: not valid JSON") == 0);
  CHECK(long_token.size() < 300);
  fs::remove_all(d);
}

TEST_CASE("the OBJ reader refuses garbage lines and NUL bytes", "[hostile]") {
  const std::string obj = sample_terrain_obj();
  const std::string garbage = input_error_of([&] { parse_obj(obj + "\x93\x11garbage here\n", "t.obj"); });
  CHECK(garbage.find("t.obj:") == 0);
  CHECK(garbage.find("unknown OBJ statement") != std::string::npos);
  std::string nul = obj + std::string(1 << 20, '\0');
  const std::string m = input_error_of([&] { parse_obj(nul, "t.obj"); });
  CHECK(m.find("NUL byte") != std::string::npos);
  CHECK(m.size() < 200);
  CHECK_NOTHROW(parse_obj(obj + "vt 0 0\nvn 0 0 1\ns off\n", "t.obj"));
}

TEST_CASE("the BLK reader checks a terrain grid against the bytes left and refuses NUL bytes", "[hostile]") {
  const std::string head =
      "landslide-dda-blk 1\nmaterial rock\n density 2500\n youngs_modulus 5e9\n poisson_ratio 0.3\nend\n"
      "terrain t\n material rock\n grid 0 0 1 1000000 1000 0 0\n base_z -1\n elevations\n  0 0\n";
  const std::string m = input_error_of([&] { parse_blk(head, "s.blk"); });
  INFO(m);
  CHECK(m.find("s.blk:9:") == 0);
  CHECK(m.find("bytes") != std::string::npos);
  const std::string n = input_error_of([&] { parse_blk("landslide-dda-blk 1\n" + std::string(1000, '\0'), "s.blk"); });
  CHECK(n.find("s.blk:2: NUL byte") == 0);
  const std::string t = input_error_of([&] { parse_blk("landslide-dda-blk 1\n" + std::string(100000, 'z') + "\n", "s.blk"); });
  CHECK(t.size() < 300);
}

TEST_CASE("BLK material values past what can run are refused with their line", "[hostile]") {
  const std::string m = "landslide-dda-blk 1\nmaterial rock\n density 2500\n youngs_modulus 1e308\n poisson_ratio 0.3\nend\n";
  CHECK(input_error_of([&] { parse_blk(m, "s.blk"); }).find("s.blk:4: youngs_modulus must be <= 1e15 Pa") == 0);
  const std::string d = "landslide-dda-blk 1\nmaterial rock\n density 1e300\n youngs_modulus 1e9\n poisson_ratio 0.3\nend\n";
  CHECK(input_error_of([&] { parse_blk(d, "s.blk"); }).find("s.blk:3: density") == 0);
}

TEST_CASE("run control: NUL bytes, overlong tokens and values that cannot run", "[hostile]") {
  CHECK(input_error_of([&] { parse_run_control("steps 10\n" + std::string(1 << 20, '\0'), "r.ctl"); })
            .find("r.ctl:2: NUL byte") == 0);
  const std::string big = input_error_of([&] { parse_run_control("time_step " + std::string(100000, '9') + "x\n", "r.ctl"); });
  CHECK(big.find("r.ctl:1:") == 0);
  CHECK(big.size() < 200);
  for (const char* bad : {"time_step 1e308\nsteps 10\n", "steps 10\nend_time_x 1\n", "steps 1e15\n",
                          "steps 10\ngravity 0 0 -1e300\n", "steps 10\npenalty 1e300\n",
                          "steps 10\ntime_step 1e-3\nmin_time_step 1\n"}) {
    INFO(bad);
    const std::string m = input_error_of([&] { parse_run_control(bad, "r.ctl"); });
    CHECK(m.find("r.ctl") == 0);
  }
  CHECK(input_error_of([&] { parse_run_control("time_step 1e308\nsteps 10\n", "r.ctl"); }).find("r.ctl:1: time_step must be <=") == 0);
  CHECK_NOTHROW(parse_run_control("time_step 2e-4\nsteps 10\n", "r.ctl"));
}

TEST_CASE("ASCII DEM: 1e308 is an error, not FLT_MAX; trailing NULs and junk are refused", "[hostile]") {
  const std::string dem = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n1 2 3\n4 5 6\n";
  CHECK_NOTHROW(validate_ascii_grid(dem, "d.asc"));
  std::string big = dem;
  big.replace(big.find("5 6"), 1, "1e308");
  CHECK(input_error_of([&] { validate_ascii_grid(big, "d.asc"); }).find("d.asc:8: value 2 on the line, '1e308', is not an elevation") == 0);
  const std::string nul = input_error_of([&] { validate_ascii_grid(dem + std::string(1 << 20, '\0'), "d.asc"); });
  CHECK(nul.find("d.asc:9: NUL byte") == 0);
  const std::string junk = input_error_of([&] { validate_ascii_grid(dem + std::string(100000, 'q'), "d.asc"); });
  CHECK(junk.find("d.asc:9:") == 0);
  CHECK(junk.size() < 200);
  // Through GDAL's reader as well (read_raster runs the check first).
  const fs::path d = temp_dir("dem");
  write_file(d / "d.asc", big);
  CHECK(input_error_of([&] { read_raster((d / "d.asc").string(), {}, nullptr); }).find("not an elevation") != std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("a directory as input is refused naming it", "[hostile]") {
  const fs::path d = temp_dir("dir");
  const std::string m = input_error_of([&] { read_all(d.string()); });
  CHECK(m == d.string() + ": is a directory, not a file");
  CHECK(input_error_of([&] { read_blk(d.string()); }).find(d.string()) == 0);
  CHECK(input_error_of([&] { read_run_control(d.string()); }).find(d.string()) == 0);
  CHECK(input_error_of([&] { read_mesh(d.string()); }).find(d.string()) == 0);
  CHECK(input_error_of([&] { read_grid_sidecar(d.string()); }).find(d.string()) == 0);
  CHECK(input_error_of([&] { read_mesh((d / ".").string()); }).find("is a directory") != std::string::npos);
  CHECK(input_error_of([&] { read_raster(d.string(), {}, nullptr); }) == d.string() + ": is a directory, not a raster file");
  fs::remove_all(d);
}
