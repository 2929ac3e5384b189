// [tools][obstacles] The obstacles tool (GIS lines and points -> fixed blocks on the terrain), and
// the obstacle loads through dda-run (results lines) and dda-post (csv, summary.json).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "io/blk.h"
#include "io/results_reader.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& what) {
  fs::path d = fs::temp_directory_path() / ("dda_obstacles_" + what + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

int run(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Flat ground 8 m x 6 m at z = 0 (map origin 1000, 2000), a unit cube moving at 2 m/s along +x.
Scene flat_scene() {
  Scene s = table1_scene(0);
  s.geo.origin = Vec3(1000, 2000, 0);
  s.terrain = make_terrain(16, 12, 0.5, 0, 0, [](double, double) { return 0.0; });
  s.blocks.push_back({"cube", 0, box(Vec3(1, 2, 0), Vec3(2, 3, 1))});
  s.blocks[0].velocity = Vec3(2, 0, 0);
  return s;
}

}  // namespace

TEST_CASE("obstacles: a GeoJSON line becomes one wall per segment and a point a pier, standing in the ground",
          "[tools][obstacles]") {
  const fs::path d = temp_dir("tool");
  write_blk_file(flat_scene(), (d / "site.blk").string());
  // Map coordinates: a two-segment wall at model x = 3 (y 1 .. 3 .. 5) and a pier at model (6, 3).
  std::ofstream(d / "barriers.geojson")
      << R"({"type":"FeatureCollection","features":[
{"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[1003,2001],[1003,2003],[1003,2005]]}},
{"type":"Feature","properties":{},"geometry":{"type":"Point","coordinates":[1006,2003]}}]})";
  const std::string bin = DDA_BIN_DIR;
  REQUIRE(run(bin + "/obstacles " + (d / "site.blk").string() + " --vector " + (d / "barriers.geojson").string() +
              " --height 2 --width 0.4 --material concrete --material-values 2400,3e10,0.2 "
              "--contact-pair rock,concrete,friction_angle=25 -q -o " + (d / "out.blk").string()) == 0);
  const Scene s = read_blk((d / "out.blk").string());
  REQUIRE(s.obstacles.size() == 3);
  CHECK(s.obstacles[0].name == "obstacle_1");
  CHECK(s.materials[static_cast<size_t>(s.obstacles[0].material)].name == "concrete");
  REQUIRE(s.contact_pairs.size() == 1);
  CHECK(s.contact_pairs[0].properties.friction_angle_deg == 25);
  // The first wall: 0.4 m thick around x = 3, y from 1 to 3, from 1 m below the ground to 2 m above.
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  for (const Vec3& v : s.obstacles[0].shape.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  CHECK(lo.isApprox(Vec3(2.8, 1, -1)));
  CHECK(hi.isApprox(Vec3(3.2, 3, 2)));
  // Off the terrain: refused, no output.
  std::ofstream(d / "off.geojson")
      << R"({"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":{"type":"Point","coordinates":[900,2003]}}]})";
  CHECK(run(bin + "/obstacles " + (d / "site.blk").string() + " --vector " + (d / "off.geojson").string() +
            " --height 2 --width 0.4 -q -o " + (d / "off.blk").string() + " 2> " + (d / "off.err").string()) == 1);
  CHECK(!fs::exists(d / "off.blk"));
  CHECK(slurp(d / "off.err").find("point 1: its footprint is not inside the terrain") != std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("dda-run and dda-post: an obstacle's force history, peak, impulse and striking blocks", "[tools][obstacles]") {
  const fs::path d = temp_dir("post");
  Scene s = flat_scene();
  s.obstacles.push_back({"wall", 0, box(Vec3(3.3, 1, -0.5), Vec3(3.8, 4, 2))});
  write_blk_file(s, (d / "site.blk").string());
  std::ofstream(d / "run.ctl") << "time_step 5e-4\nend_time 1\noutput_interval 20\n";
  const std::string bin = DDA_BIN_DIR;
  REQUIRE(run(bin + "/dda-run " + (d / "site.blk").string() + " " + (d / "run.ctl").string() + " -q -o " +
              (d / "run.ddr").string()) == 0);
  const Results r = read_results((d / "run.ddr").string());
  REQUIRE(r.obstacles.size() == 1);
  REQUIRE(r.has_obstacle_loads);
  const ResultsObstacleLoad& w = r.obstacle_loads[0];
  CHECK(w.struck_by == std::vector<int>{0});
  CHECK(w.peak_force > 0);
  CHECK(w.peak_time > 0.5);  // 1.3 m gap at 2 m/s
  // The momentum balance: the wall took m (v_in - v_out) along +x (frictionless ground).
  const double m = r.blocks[0].mass, v_out = r.frames.back().blocks[0].velocity.x();
  CHECK(w.impulse.x() == Approx(m * (2 - v_out)).epsilon(0.01));
  CHECK(r.frames.back().obstacles[0].impulse.isApprox(w.impulse));
  REQUIRE(run(bin + "/dda-post " + (d / "run.ddr").string() + " --no-png --no-vtk -o " + (d / "post").string() +
              " > /dev/null 2>&1") == 0);
  const std::string csv = slurp(d / "post" / "csv" / "obstacles.csv");
  CHECK(csv.rfind("time_s,frame,obstacle,fx_N,fy_N,fz_N,force_N,impulse_x_N_s", 0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == static_cast<long>(r.frames.size()) + 1);
  const nlohmann::json sum = nlohmann::json::parse(slurp(d / "post" / "summary.json"));
  REQUIRE(sum.contains("obstacles"));
  CHECK(sum["obstacles"][0]["name"] == "wall");
  CHECK(sum["obstacles"][0]["struck_by"][0] == "cube");
  CHECK(sum["obstacles"][0]["peak_force_N"].get<double>() == Approx(w.peak_force));
  fs::remove_all(d);
}
