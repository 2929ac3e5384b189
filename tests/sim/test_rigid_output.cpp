// [rigid] What rigid blocks change in a run: a struck block's closed contacts stop the blow within
// the penetration limit (sim/step.h stiffen_struck_contacts), and the results leave out the rigid
// blocks' vertices between the first and the last frame (results version 2), which dda-post
// rebuilds from centroid and rotation.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "io/results_reader.h"
#include "io/run_control.h"
#include "post/post_process.h"
#include "run/run.h"
#include "sim/simulation.h"
#include "../sim_fixtures.h"
#include "../tool_test_util.h"

using namespace dda;
using namespace dda::testing;
namespace fs = std::filesystem;

namespace {

// Two 1 m cubes of Table 1 (2000 kg, p = 1e9 N/m): one resting on level terrain, one falling
// onto it from 8 m under g = 100 m/s^2, so that it strikes at 40 m/s.
Scene struck_scene() {
  Scene s = table1_scene(30);
  s.materials[0].youngs_modulus = 1e12;  // nearly rigid, for the deformable comparison
  s.terrain = make_terrain(8, 8, 0.5, -2, -2, [](double, double) { return 0.0; });
  s.blocks.push_back({"resting", 0, box(Vec3(-0.5, -0.5, 0), Vec3(0.5, 0.5, 1))});
  s.blocks.push_back({"falling", 0, box(Vec3(-0.5, -0.5, 9), Vec3(0.5, 0.5, 10))});
  return s;
}

}  // namespace

TEST_CASE("a rigid block resting on its springs and struck from above at 40 m/s stays within the penetration "
          "limit, no step forced, energy balanced",
          "[sim][rigid]") {
  // Before struck contacts were stiffened, the resting block's closed p springs took the blow and it
  // sank 2.6 cm (limit 1.5 cm) with forced steps (docs/departures.md, "Impact stiffness").
  const Scene s = struck_scene();
  RunControl rc;
  rc.time_step = 2e-4;
  rc.gravity = Vec3(0, 0, -100);
  rc.end_time = 0.5;  // the fall takes 0.4 s; the blow and the rebound follow
  rc.block_model = BlockModelChoice::Rigid;
  Simulation sim(s, rc);
  const double limit = sim.params().max_penetration_ratio * sim.contact_tolerance();
  const double e0 = sim.energies().total(), impact = 2000 * 100 * 8.0;
  double deepest = 0, drift = 0;
  int forced = 0, cuts = 0;
  while (!sim.finished()) {
    const StepReport r = sim.step();
    forced += r.forced;
    cuts += r.cuts;
    deepest = std::max(deepest, r.max_penetration);
    drift = std::max(drift, std::fabs(sim.energies().total() - e0));
  }
  std::printf("struck rigid block: deepest %.4f m (limit %.4f m), forced %d, cuts %d, energy drift %.2g of the impact\n",
              deepest, limit, forced, cuts, drift / impact);
  CHECK(sim.blocks()[1].velocity.z() > -1);  // the blow happened: the falling block was stopped
  CHECK(forced == 0);
  CHECK(deepest <= limit);
  CHECK(drift < 0.02 * impact);
}

TEST_CASE("rigid blocks' vertices are left out between the first and last frame (results version 2) and "
          "dda-post rebuilds them within 1e-9 m",
          "[sim][rigid][results]") {
  const fs::path d = dda_test::scratch_dir("rigid_vertices");
  Scene s = table1_scene(10);
  s.materials.push_back({"hard", 2000, 1e13, 0.3});  // E L >= 100 p: rigid under block_model auto
  const double th = 30 * kPi / 180;
  s.terrain = make_terrain(16, 8, 0.5, 0, 0, [&](double x, double) { return -std::tan(th) * x; });
  const Mat3 R = Eigen::AngleAxisd(th, Vec3::UnitY()).toRotationMatrix();
  s.blocks.push_back({"soft", 0, transformed(box(Vec3(0, 0, 0), Vec3(1, 1, 1)), R, Vec3(1, 0.5, -std::tan(th)))});
  s.blocks.push_back({"hard", 1, transformed(box(Vec3(0, 0, 0), Vec3(1, 1, 1)), R, Vec3(1, 2.5, -std::tan(th)))});
  s.blocks.back().angular_velocity = Vec3(0.3, -0.2, 0.5);
  const std::string ctl = "time_step 5e-4\nsteps 600\noutput_interval 50\n";
  auto run_to = [&](const std::string& name, const std::string& extra) {
    ResultsWriter out((d / name).string());
    run(s, parse_run_control(ctl + extra, "r.ctl"), out, RunOptions{});
    return read_results((d / name).string());
  };
  const Results off = run_to("off.ddr", ""), on = run_to("on.ddr", "rigid_vertices on\n");
  REQUIRE(off.settings.block_models == std::vector<std::string>{"deformable", "rigid"});
  CHECK(off.version == 2);
  CHECK(on.version == 1);
  CHECK(std::find(off.omitted.begin(), off.omitted.end(), "rigid_vertices") != off.omitted.end());
  REQUIRE(off.frames.size() == on.frames.size());
  REQUIRE(off.frames.size() >= 4);
  double worst = 0;
  for (size_t f = 0; f < off.frames.size(); ++f) {
    const bool ends = f == 0 || f + 1 == off.frames.size();
    CHECK(off.frames[f].blocks[0].vertices.size() == 8);             // the deformable block: always
    CHECK(off.frames[f].blocks[1].vertices.empty() == !ends);        // the rigid one: first and last only
    CHECK(on.frames[f].blocks[1].vertices.size() == 8);
    CHECK(frame_shapes_exact(off, off.frames[f]));
    const std::vector<Vec3> rebuilt = frame_vertices(off, off.frames[f], 1);
    for (size_t v = 0; v < rebuilt.size(); ++v) worst = std::max(worst, (rebuilt[v] - on.frames[f].blocks[1].vertices[v]).norm());
  }
  CAPTURE(worst);
  CHECK(worst < 1e-9);
  CHECK((off.frames.back().blocks[1].centroid - off.frames[0].blocks[1].centroid).norm() > 0.05);  // it moved

  // Only rigid blocks may lack them: a version-2 frame without a deformable block's vertices, or
  // a version-1 file leaving out a rigid block's, is refused.
  auto refused = [&](const std::string& name, int version, int frame, int drop) {
    std::ifstream in((d / "on.ddr").string());  // every frame has both blocks' vertices
    std::ofstream out((d / name).string());
    int frames = 0;
    for (std::string l; std::getline(in, l);) {
      nlohmann::json j = nlohmann::json::parse(l);
      if (j["type"] == "header") j["version"] = version;
      if (j["type"] == "frame" && frames++ == frame) j["blocks"][drop].erase("vertices");
      out << j.dump() << "\n";
    }
    out.close();
    try {
      read_results((d / name).string());
    } catch (const std::exception& e) {
      return std::string(e.what()).find("vertices given for some blocks") != std::string::npos;
    }
    return false;
  };
  CHECK(refused("v1-rigid.ddr", 1, 2, 1));
  CHECK_FALSE(refused("v2-rigid.ddr", 2, 2, 1));
  CHECK(refused("v2-deformable.ddr", 2, 2, 0));
}
