// [tools][obstacles] The obstacles tool (GIS lines and points -> fixed blocks on the terrain), and
// the obstacle loads through dda-run (results lines) and dda-post (csv, summary.json).
#include <catch2/catch.hpp>
#include <gdal.h>
#include <ogr_api.h>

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
#include "../tool_test_util.h"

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

// The cube of flat_scene strikes a wall (model x 3.3 .. 3.8, y 1 .. 4): dda-run, then dda-post with
// the scene and VTK into d / "post".
Results run_wall_and_post(const fs::path& d) {
  Scene s = flat_scene();
  s.obstacles.push_back({"wall", 0, box(Vec3(3.3, 1, -0.5), Vec3(3.8, 4, 2))});
  write_blk_file(s, (d / "site.blk").string());
  std::ofstream(d / "run.ctl") << "time_step 5e-4\nend_time 1\noutput_interval 20\n";
  const std::string bin = DDA_BIN_DIR;
  REQUIRE(run(bin + "/dda-run " + (d / "site.blk").string() + " " + (d / "run.ctl").string() + " -q -o " +
              (d / "run.ddr").string()) == 0);
  REQUIRE(run(bin + "/dda-post " + (d / "run.ddr").string() + " --scene " + (d / "site.blk").string() +
              " --no-png -o " + (d / "post").string() + " > /dev/null 2>&1") == 0);
  return read_results((d / "run.ddr").string());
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
  const Results r = run_wall_and_post(d);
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

TEST_CASE("dda-post: the obstacles layer of landslide.gpkg, read back with OGR, holds the footprint and the loads",
          "[tools][obstacles][post]") {
  // Facts: the layer is in the site's map coordinates (model + origin 1000, 2000), one feature per
  // obstacle with its id, name, peak force, impulse and striking blocks as summary.json gives them.
  const fs::path d = temp_dir("gpkg");
  const Results r = run_wall_and_post(d);
  const ResultsObstacleLoad& w = r.obstacle_loads[0];
  GDALAllRegister();
  GDALDatasetH ds = GDALOpenEx((d / "post" / "vector" / "landslide.gpkg").c_str(), GDAL_OF_VECTOR, nullptr, nullptr,
                               nullptr);
  REQUIRE(ds);
  OGRLayerH l = GDALDatasetGetLayerByName(ds, "obstacles");
  REQUIRE(l);
  CHECK(OGR_L_GetFeatureCount(l, 1) == 1);
  OGR_L_ResetReading(l);
  OGRFeatureH f = OGR_L_GetNextFeature(l);
  REQUIRE(f);
  auto field = [&](const char* name) { return OGR_F_GetFieldIndex(f, name); };
  CHECK(OGR_F_GetFieldAsInteger(f, field("id")) == 0);
  CHECK(std::string(OGR_F_GetFieldAsString(f, field("name"))) == "wall");
  CHECK(OGR_F_GetFieldAsDouble(f, field("peak_force_N")) == Approx(w.peak_force));
  CHECK(OGR_F_GetFieldAsDouble(f, field("peak_time_s")) == Approx(w.peak_time));
  CHECK(OGR_F_GetFieldAsDouble(f, field("impulse_N_s")) == Approx(w.impulse.norm()));
  CHECK(OGR_F_GetFieldAsDouble(f, field("impulse_x_N_s")) == Approx(w.impulse.x()));
  CHECK(std::string(OGR_F_GetFieldAsString(f, field("blocks_struck"))) == "cube");
  CHECK(OGR_F_GetFieldAsInteger(f, field("number_of_blocks_struck")) == 1);
  CHECK(std::string(OGR_F_GetFieldAsString(f, field("over"))) == "every step");
  OGRGeometryH g = OGR_F_GetGeometryRef(f);
  REQUIRE(g);
  CHECK(OGR_G_Area(g) == Approx(0.5 * 3));
  OGREnvelope e;
  OGR_G_GetEnvelope(g, &e);
  CHECK(e.MinX == Approx(1003.3));
  CHECK(e.MaxX == Approx(1003.8));
  CHECK(e.MinY == Approx(2001));
  CHECK(e.MaxY == Approx(2004));
  OGR_F_Destroy(f);
  GDALClose(ds);
  // vtk/obstacles.vtp: the wall's 6 faces with their loads as cell data (read by VTK in the slow test)
  const std::string vtp = slurp(d / "post" / "vtk" / "obstacles.vtp");
  CHECK(vtp.find("NumberOfPoints=\"8\"") != std::string::npos);
  CHECK(vtp.find("NumberOfPolys=\"6\"") != std::string::npos);
  for (const char* a : {"obstacle_id", "peak_force", "peak_time", "impulse", "impulse_magnitude", "blocks_struck"})
    CHECK(vtp.find("Name=\"" + std::string(a) + "\"") != std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("dda-post: VTK's own reader opens vtk/obstacles.vtp with the obstacle id and loads, ParaView's state shows "
          "it (needs /usr/bin/python3 with python3-vtk9, pvpython, xvfb-run)",
          "[tools][obstacles][post][slow]") {
  // Fact: what ParaView opens is what dda-run measured: VTK reads the file (zlib-compressed
  // appended binary) into 8 points and 6 faces whose cell data are the wall's id and loads.
  const fs::path d = temp_dir("vtk");
  const Results r = run_wall_and_post(d);
  std::ofstream(d / "read.py") << "import sys\n"
                                  "from vtkmodules.vtkIOXML import vtkXMLPolyDataReader\n"
                                  "rd = vtkXMLPolyDataReader()\n"
                                  "rd.SetFileName(sys.argv[1])\n"
                                  "rd.Update()\n"
                                  "o = rd.GetOutput()\n"
                                  "cd = o.GetCellData()\n"
                                  "print(o.GetNumberOfPoints(), o.GetNumberOfCells())\n"
                                  "for n in ('obstacle_id', 'peak_force', 'impulse_magnitude', 'blocks_struck'):\n"
                                  "    a = cd.GetArray(n)\n"
                                  "    print(n, repr(a.GetTuple1(0)), repr(a.GetTuple1(5)))\n"
                                  "print('impulse', *map(repr, cd.GetArray('impulse').GetTuple3(3)))\n";
  REQUIRE(run("/usr/bin/python3 " + (d / "read.py").string() + " " + (d / "post" / "vtk" / "obstacles.vtp").string() +
              " > " + (d / "out.txt").string()) == 0);
  std::istringstream out(slurp(d / "out.txt"));
  long points = 0, cells = 0;
  out >> points >> cells;
  CHECK(points == 8);
  CHECK(cells == 6);
  const ResultsObstacleLoad& w = r.obstacle_loads[0];
  const std::vector<std::pair<std::string, double>> expect = {
      {"obstacle_id", 0}, {"peak_force", w.peak_force}, {"impulse_magnitude", w.impulse.norm()}, {"blocks_struck", 1}};
  for (const auto& [name, value] : expect) {
    std::string n;
    double first = -1, last = -1;
    out >> n >> first >> last;
    CHECK(n == name);
    CHECK(first == value);  // written as Float64 / Int32: exact
    CHECK(last == value);
  }
  std::string n;
  double ix = 0, iy = 0, iz = 0;
  out >> n >> ix >> iy >> iz;
  CHECK(n == "impulse");
  CHECK(ix == w.impulse.x());
  CHECK(iy == w.impulse.y());
  CHECK(iz == w.impulse.z());
  // ParaView's state loads it beside the blocks and the terrain, coloured by peak_force (as the
  // documentation opens it: from the vtk folder; rendering needs an X server)
  std::ofstream(d / "state.py") << "import os, sys\n"
                                   "from paraview.simple import *\n"
                                   "LoadState('landslide.pvsm')\n"
                                   "view = GetActiveView()\n"
                                   "for (name, _), s in sorted(GetSources().items()):\n"
                                   "    s.UpdatePipeline()\n"
                                   "    d = GetDisplayProperties(s, view)\n"
                                   "    f = s.FileName if isinstance(s.FileName, str) else s.FileName[0]\n"
                                   "    print(os.path.basename(f), s.GetDataInformation().GetNumberOfCells(),\n"
                                   "          d.ColorArrayName[0], d.ColorArrayName[1])\n";
  REQUIRE(run("cd " + (d / "post" / "vtk").string() +
              " && xvfb-run -a -s '-screen 0 1280x1024x24 +extension GLX' pvpython " + (d / "state.py").string() +
              " > " + (d / "state.txt").string()) == 0);
  CHECK(slurp(d / "state.txt") ==
        "blocks.pvd 6 CELLS speed\n"
        "obstacles.vtp 6 CELLS peak_force\n"
        "terrain.vtp 384 POINTS elevation\n");
  fs::remove_all(d);
}

TEST_CASE("dda-run: a block starting inside an obstacle is refused with one line and no results file",
          "[tools][obstacles][start-check]") {
  // Fact: the start check covers the obstacles as it covers the terrain and the other blocks.
  const fs::path d = temp_dir("inside");
  Scene s = flat_scene();
  s.obstacles.push_back({"pier", 0, box(Vec3(1.75, 2.25, -1), Vec3(2.25, 2.75, 2))});  // 0.25 m into the cube
  write_blk_file(s, (d / "site.blk").string());
  std::ofstream(d / "run.ctl") << "time_step 5e-4\nend_time 0.1\n";
  CHECK(run(std::string(DDA_BIN_DIR) + "/dda-run " + (d / "site.blk").string() + " " + (d / "run.ctl").string() +
            " -q -o " + (d / "run.ddr").string() + " 2> " + (d / "err.txt").string()) == 1);
  CHECK_FALSE(fs::exists(d / "run.ddr"));
  const std::string err = slurp(d / "err.txt");
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
  CHECK(err.find("site.blk: block cube and obstacle pier overlap by 0.25 m at the start") != std::string::npos);
  CHECK(err.find("move the block out of the obstacle") != std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("dda-post: QGIS opens landslide.qgz with the obstacles layer valid (needs python3-qgis)",
          "[tools][obstacles][post][slow]") {
  // Fact: the layer the project names is the one the GeoPackage holds, and QGIS can draw it.
  const fs::path d = temp_dir("qgis");
  run_wall_and_post(d);
  bool ok = false;
  const std::string out = dda_test::qgis_project_report(d / "post" / "landslide.qgz", d, ok);
  INFO(out);
  REQUIRE(ok);
  CHECK(out.find("obstacles|True|1\n") != std::string::npos);
  CHECK(out.find("|False|") == std::string::npos);
  fs::remove_all(d);
}
