// [sim] a block on planar terrains built as OBTs: sliding, sticking and resting.
#include <catch2/catch.hpp>

#include <cstdio>

#include "sim/simulation.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

namespace {
double kGap = 0;  // the block starts touching the slope

// A planar slope of angle `slope` (deg) falling towards the azimuth `dip_az` (deg from +x),
// as an OBT of cells `dl`; and a box of b x w x h (down-slope x across x normal) standing on it.
struct Incline {
  Scene scene;
  Vec3 down, normal;  // unit down-slope direction and outward normal of the plane
};

Incline make_incline(double slope_deg, double dip_az_deg, double friction_deg, double b, double w, double h,
                     double dl, double extent) {
  Incline in;
  const double th = slope_deg * kPi / 180, az = dip_az_deg * kPi / 180;
  const Vec3 dxy(std::cos(az), std::sin(az), 0);
  in.down = Vec3(dxy.x() * std::cos(th), dxy.y() * std::cos(th), -std::sin(th));
  in.normal = Vec3(dxy.x() * std::sin(th), dxy.y() * std::sin(th), std::cos(th));
  const Vec3 across = in.normal.cross(in.down);
  in.scene = table1_scene(friction_deg);
  const int n = static_cast<int>(std::lround(extent / dl));
  in.scene.terrain = make_terrain(n, n, dl, 0, 0, [&](double x, double y) {
    return -std::tan(th) * (x * dxy.x() + y * dxy.y());
  });
  // start point on the plane, upslope in the grid, 1e-4 m above the surface (a free gap)
  const Vec3 xy0 = Vec3(1.0, 1.0, 0);
  const Vec3 P0(xy0.x(), xy0.y(), -std::tan(th) * (xy0.x() * dxy.x() + xy0.y() * dxy.y()));
  Polyhedron p;
  for (int k = 0; k < 8; ++k)
    p.vertices.push_back(P0 + kGap * in.normal + (k & 1 ? b : 0) * in.down + (k & 2 ? w : 0) * across +
                         (k & 4 ? h : 0) * in.normal);
  p.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  in.scene.blocks.push_back({"cube", 0, p});
  return in;
}

struct RunOut {
  double along = 0, normal_move = 0, rotation = 0;
  int cuts = 0, forced = 0;
  double max_pen = 0;
};

RunOut run(const Scene& s, double dt, double t_end, const Vec3& down, const Vec3& normal) {
  RunControl rc;
  rc.time_step = dt;
  rc.end_time = t_end;
  Simulation sim(s, rc);
  const Vec3 c0 = sim.blocks()[0].mass.centroid;
  RunOut o;
  while (!sim.finished()) {
    const StepReport r = sim.step();
    o.cuts += r.cuts;
    o.forced += r.forced;
    o.max_pen = std::max(o.max_pen, r.max_penetration);
  }
  const Vec3 c = sim.blocks()[0].mass.centroid;
  o.along = (c - c0).dot(down);
  o.normal_move = (c - c0).dot(normal);
  o.rotation = rotation_vector(sim.blocks()[0].rotation).norm();
  return o;
}

}  // namespace

TEST_CASE("a cube slides down a 30 deg OBT slope (dip 17 deg off the grid) by 1/2 g (sin - cos tan phi) t^2",
          "[sim]") {
  // Physical fact: Coulomb sliding at constant acceleration g (sin 30 - cos 30 tan 10) from rest.
  // The dip direction is rotated 17 deg from the grid axes so the block crosses many triangle edges.
  const Incline in = make_incline(30, 17, 10, 1, 1, 1, 0.5, 6);
  const double expected = 0.5 * 9.81 * (std::sin(kPi / 6) - std::cos(kPi / 6) * std::tan(kPi / 18));
  for (double dt : {5e-4, 1e-3}) {
    const RunOut o = run(in.scene, dt, 1.0, in.down, in.normal);
    CAPTURE(dt, o.along, expected, o.normal_move, o.rotation, o.cuts, o.forced, o.max_pen);
    std::printf("incline phi=10 dt=%g: distance %.6f m (expected %.6f, %.3f %%), rotation %.2e, cuts %d, max pen %.2e\n",
                dt, o.along, expected, 100 * (o.along / expected - 1), o.rotation, o.cuts, o.max_pen);
    CHECK(std::fabs(o.along / expected - 1) < 0.01);
    CHECK(std::fabs(o.normal_move) < 1e-3);
  }
}

TEST_CASE("a cube on a 30 deg OBT slope with friction 35 deg stays put for 2 s", "[sim]") {
  // Physical fact: tan 35 > tan 30, so static friction holds the block (moves < 1 mm).
  const Incline in = make_incline(30, 17, 35, 1, 1, 1, 0.5, 6);
  const RunOut o = run(in.scene, 5e-4, 2.0, in.down, in.normal);
  CAPTURE(o.along, o.normal_move, o.rotation, o.cuts, o.max_pen);
  std::printf("incline phi=35: moved %.3e m along the slope, rotation %.2e\n", o.along, o.rotation);
  CHECK(std::fabs(o.along) < 1e-3);
}
