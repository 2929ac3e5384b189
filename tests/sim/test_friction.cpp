// [sim][friction] Friction at the documented defaults (dt 5e-4 s, Table 1 block, penalty 1e9 N/m)
// against closed forms, close to the critical angle where the old explicit friction failed
// (shared design/accuracy-root-causes.md 1 and 3).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "sim/simulation.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

namespace {

// A 1 m cube resting on a planar OBT slope of `slope` deg whose dip is 17 deg off the grid.
struct Incline {
  Scene scene;
  Vec3 down, normal;
};

Incline incline(double slope_deg, double friction_deg) {
  Incline in;
  const double th = slope_deg * kPi / 180, az = 17 * kPi / 180;
  const Vec3 dxy(std::cos(az), std::sin(az), 0);
  in.down = Vec3(dxy.x() * std::cos(th), dxy.y() * std::cos(th), -std::sin(th));
  in.normal = Vec3(dxy.x() * std::sin(th), dxy.y() * std::sin(th), std::cos(th));
  const Vec3 across = in.normal.cross(in.down);
  in.scene = table1_scene(friction_deg);
  in.scene.terrain = make_terrain(16, 16, 0.5, 0, 0, [&](double x, double y) { return -std::tan(th) * (x * dxy.x() + y * dxy.y()); });
  const Vec3 P0(1, 1, -std::tan(th) * (dxy.x() + dxy.y()));
  Polyhedron p;
  for (int k = 0; k < 8; ++k)
    p.vertices.push_back(P0 + (k & 1 ? 1.0 : 0.0) * in.down + (k & 2 ? 1.0 : 0.0) * across + (k & 4 ? 1.0 : 0.0) * in.normal);
  p.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  in.scene.blocks.push_back({"cube", 0, p});
  return in;
}

struct Track {
  double along = 0, v_early = 0;  // down-slope travel at the end; down-slope speed at 0.05 s
};

Track run(const Incline& in, double dt, double t_end) {
  RunControl rc;
  rc.time_step = dt;
  rc.end_time = t_end;
  Simulation sim(in.scene, rc);
  const Vec3 c0 = sim.blocks()[0].mass.centroid;
  Track t;
  while (!sim.finished()) {
    sim.step();
    if (std::fabs(sim.time() - 0.05) < 0.5 * dt) t.v_early = sim.blocks()[0].velocity.head<3>().dot(in.down);
  }
  t.along = (sim.blocks()[0].mass.centroid - c0).dot(in.down);
  return t;
}

}  // namespace

TEST_CASE("friction 0.1 deg above a 30 deg slope holds the cube: it drifts less than 0.1 mm in 2 s", "[sim][friction]") {
  // Physical fact: tan(phi) > tan(slope), so static friction holds; the margin is only 0.35 %.
  for (double dt : {5e-4, 1e-3}) {
    const Track t = run(incline(30, 30.1), dt, 2.0);
    CAPTURE(dt, t.along);
    CHECK(std::fabs(t.along) < 1e-4);
  }
}

TEST_CASE("friction 0.2 deg below a 30 deg slope: s(1 s) = g (sin a - cos a tan phi) t^2 / 2 within 2 %, v(0.05 s) within 0.5 mm/s",
          "[sim][friction]") {
  // Physical fact: Coulomb sliding from rest at constant acceleration a = g (sin a - cos a tan phi),
  // here only 0.0395 m/s^2: a start transient or a lagging friction direction shows at once.
  const double a = 9.81 * (std::sin(kPi / 6) - std::cos(kPi / 6) * std::tan(29.8 * kPi / 180));
  for (double dt : {5e-4, 1e-3}) {
    const Track t = run(incline(30, 29.8), dt, 1.0);
    CAPTURE(dt, t.along, 0.5 * a, t.v_early, 0.05 * a);
    CHECK(std::fabs(t.along / (0.5 * a) - 1) < 0.02);
    CHECK(std::fabs(t.v_early - 0.05 * a) < 5e-4);
  }
}

TEST_CASE("a cube launched at 5 m/s on flat ground with friction 30 deg stops after v^2 / (2 g tan phi) within 2 %, without hopping",
          "[sim][friction]") {
  // Physical fact: constant deceleration g tan(phi) while it slides; tan 30 < 1 keeps it from
  // tipping onto its front edge, so its centroid never rises.
  for (double dt : {5e-4, 1e-3}) {
    Scene s = table1_scene(30);
    s.terrain = make_terrain(40, 8, 0.5, -2, -2, [](double, double) { return 0.0; });
    s.blocks.push_back({"cube", 0, box(Vec3(0, -0.5, 0), Vec3(1, 0.5, 1))});
    s.blocks[0].velocity = Vec3(5, 0, 0);
    RunControl rc;
    rc.time_step = dt;
    rc.end_time = 1.5;
    Simulation sim(s, rc);
    const Vec3 c0 = sim.blocks()[0].mass.centroid;
    double rise = 0;
    while (!sim.finished()) {
      sim.step();
      rise = std::max(rise, sim.blocks()[0].mass.centroid.z() - c0.z());
    }
    const double travel = sim.blocks()[0].mass.centroid.x() - c0.x(), expected = 25 / (2 * 9.81 * std::tan(kPi / 6));
    CAPTURE(dt, travel, expected, rise);
    CHECK(std::fabs(travel / expected - 1) < 0.02);
    CHECK(rise < 1e-3);
    CHECK(sim.blocks()[0].velocity.head<3>().norm() < 1e-6);  // at rest
  }
}
