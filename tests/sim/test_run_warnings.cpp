// [sim][warnings] A run that cannot be right says so (sim/run_checks.h): forced steps, a time step
// too long for the contacts, an energy balance that does not close, blocks that leave the terrain.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "sim/simulation.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

namespace {

bool has(const std::vector<RunWarning>& ws, const std::string& code) {
  return std::any_of(ws.begin(), ws.end(), [&](const RunWarning& w) { return w.code == code; });
}

// The Table 1 cube on a 30 deg planar slope (friction 10 deg) with a run-out of 4 m of terrain.
Scene slope_scene(double length = 4) {
  Scene s = table1_scene(10);
  const double t = std::tan(kPi / 6);
  s.terrain = make_terrain(static_cast<int>(length / 0.5), 6, 0.5, 0, 0, [&](double x, double) { return -t * x; });
  const Mat3 R = Eigen::AngleAxisd(-kPi / 6, Vec3::UnitY()).toRotationMatrix();  // rest on the slope
  s.blocks.push_back({"cube", 0, transformed(box(Vec3(0, 0, 0), Vec3(1, 1, 1)), R, Vec3(0.3, 1.0, -t * 0.3))});
  return s;
}

}  // namespace

TEST_CASE("a run at the documented defaults on a clean slope raises no warning", "[sim][warnings]") {
  RunControl rc;
  rc.end_time = 0.5;
  Simulation sim(slope_scene(), rc);
  while (!sim.finished()) sim.step();
  sim.finish_checks();
  for (const RunWarning& w : sim.warnings()) INFO(w.message);
  CHECK(sim.warnings().empty());
}

TEST_CASE("a time step 100 times too long is reported, and the slide is right or the run says why not",
          "[sim][warnings]") {
  // Physical fact: the cube's contact springs ring with period 2 pi sqrt(m / p) = 8.9 ms; a step of
  // 50 ms cannot follow them. The run says so before it starts; then either its dt cuts bring the
  // slide to 1/2 g (sin a - cos a tan phi) t^2 within 5 % (it is 2.5 % long: the warning said why),
  // or it reports forced steps or an energy balance that does not close (it once slid 0.88 m
  // short of 1.70 m, silently).
  RunControl rc;
  rc.time_step = 0.05;
  rc.end_time = 1.0;
  Simulation sim(slope_scene(8), rc);
  REQUIRE(has(sim.warnings(), "time_step"));  // before the first step
  const Vec3 c0 = sim.blocks()[0].mass.centroid;
  while (!sim.finished()) sim.step();
  sim.finish_checks();
  const double s = (sim.blocks()[0].mass.centroid - c0).norm();
  const double exact = 0.5 * 9.81 * (0.5 - std::cos(kPi / 6) * std::tan(10 * kPi / 180));
  CAPTURE(s, exact);
  CHECK((std::abs(s / exact - 1) < 0.05 || has(sim.warnings(), "forced_steps") || has(sim.warnings(), "energy_balance")));
}

TEST_CASE("a block that slides off the terrain stops the run, is removed, or goes on, as off_terrain says",
          "[sim][warnings]") {
  // The cube slides down 30 deg (a = 3.2 m/s^2) and leaves the 2 m terrain over its east edge.
  for (OffTerrain policy : {OffTerrain::Stop, OffTerrain::Remove, OffTerrain::Continue}) {
    RunControl rc;
    rc.end_time = 3.0;
    rc.off_terrain = policy;
    Simulation sim(slope_scene(2), rc);
    while (!sim.finished()) sim.step();
    REQUIRE(has(sim.warnings(), "off_terrain"));
    const RunWarning& w = *std::find_if(sim.warnings().begin(), sim.warnings().end(),
                                        [](const RunWarning& x) { return x.code == "off_terrain"; });
    CHECK(w.block == 0);
    CHECK(w.message.find("cube") != std::string::npos);
    CHECK(w.message.find("east") != std::string::npos);
    if (policy == OffTerrain::Stop) {
      CHECK(sim.time() < 2.0);  // ended when it left
      CHECK(sim.stop_reason() == w.message);
    } else {
      CHECK(sim.time() == Approx(3.0));
      CHECK(sim.stop_reason().empty());
      const double z = sim.blocks()[0].mass.centroid.z();
      if (policy == OffTerrain::Remove) {
        CHECK(sim.blocks()[0].removed);
        CHECK(sim.blocks()[0].velocity.norm() == 0);
        CHECK(z > -2.0);  // held where it left
      } else {
        CHECK(z < -5.0);  // in free fall beside the OBT
      }
    }
  }
}
