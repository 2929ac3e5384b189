// [sim] blocks in contact: resting on a flat OBT, sliding/toppling regimes, stacked blocks.
#include <catch2/catch.hpp>

#include <cstdio>

#include "sim/simulation.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

namespace {

struct Motion {
  Vec3 move = Vec3::Zero();
  double rotation = 0;
  int forced = 0;
};

Motion run_block(const Scene& s, int block, double dt, double t_end) {
  RunControl rc;
  rc.time_step = dt;
  rc.end_time = t_end;
  Simulation sim(s, rc);
  const Vec3 c0 = sim.blocks()[static_cast<size_t>(block)].mass.centroid;
  Motion m;
  while (!sim.finished()) m.forced += sim.step().forced;
  m.move = sim.blocks()[static_cast<size_t>(block)].mass.centroid - c0;
  m.rotation = rotation_vector(sim.blocks()[static_cast<size_t>(block)].rotation).norm();
  return m;
}

// Box of base b (down-slope) x w (across) and height h standing on a planar OBT slope falling
// towards +x, the block's base centred at (x0, y0) on the surface.
Scene slope_scene(double slope_deg, double friction_deg, double b, double w, double h) {
  Scene s = table1_scene(friction_deg);
  const double th = slope_deg * kPi / 180;
  s.terrain = make_terrain(12, 8, 0.5, 0, 0, [&](double x, double) { return -std::tan(th) * x; });
  const Vec3 down(std::cos(th), 0, -std::sin(th)), nrm(std::sin(th), 0, std::cos(th)), across(0, 1, 0);
  const Vec3 P0(1.2, 2.0 - w / 2, -std::tan(th) * 1.2);
  Polyhedron p;
  for (int k = 0; k < 8; ++k)
    p.vertices.push_back(P0 + (k & 1 ? b : 0) * down + (k & 2 ? w : 0) * across + (k & 4 ? h : 0) * nrm);
  p.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  s.blocks.push_back({"box", 0, p});
  return s;
}

}  // namespace

TEST_CASE("a block at rest on a flat OBT spanning many triangles stays at rest", "[sim]") {
  // Physical fact: on level ground gravity is balanced by the normal contact forces, there is no
  // tangential load, so the block neither drifts nor rotates (drift < 0.1 mm, rotation < 1e-5 rad).
  for (double dt : {5e-4, 1e-3}) {
    Scene s = table1_scene(20);
    s.terrain = make_terrain(10, 10, 0.25, 0, 0, [](double, double) { return 0.0; });
    // a 1.3 m x 0.9 m x 0.8 m block, rotated 23 deg about z so its edges cross the triangle edges
    s.blocks.push_back({"b", 0, transformed(box(Vec3(-0.65, -0.45, 0), Vec3(0.65, 0.45, 0.8)),
                                            Eigen::AngleAxisd(23 * kPi / 180, Vec3::UnitZ()).matrix(),
                                            Vec3(1.3, 1.2, 0))});
    const Motion m = run_block(s, 0, dt, 1.0);
    CAPTURE(dt, m.move.transpose(), m.rotation);
    std::printf("flat rest dt=%g: horizontal drift %.2e m, vertical %.2e m, rotation %.2e rad\n", dt,
                m.move.head<2>().norm(), m.move.z(), m.rotation);
    CHECK(m.move.head<2>().norm() < 1e-4);
    CHECK(std::fabs(m.move.z()) < 1e-4);
    CHECK(m.rotation < 1e-5);
  }
}

TEST_CASE("block on an incline: stable, sliding, toppling, sliding and toppling", "[sim]") {
  // Physical fact (Goodman and Bray's block-on-incline chart): a block of base b and height h on
  // a slope of angle a slides if a > phi and topples if tan(a) > b / h.
  struct Case {
    const char* name;
    double slope, phi, b, h;
    bool slides, topples;
  };
  const Case cases[] = {
      {"stable", 20, 30, 1.0, 1.0, false, false},            // tan20 = 0.36 < b/h = 1
      {"sliding", 30, 15, 1.0, 1.0, true, false},            // tan30 = 0.58 < 1
      {"toppling", 30, 40, 0.4, 1.2, false, true},           // tan30 = 0.58 > 0.33
      {"sliding+toppling", 40, 20, 0.4, 1.2, true, true},   // tan40 = 0.84 > 0.33
  };
  for (const Case& c : cases) {
    const double th = c.slope * kPi / 180;
    const Vec3 down(std::cos(th), 0, -std::sin(th));
    Scene s = slope_scene(c.slope, c.phi, c.b, 0.6, c.h);
    const Motion m = run_block(s, 0, 5e-4, 0.4);
    // sliding: the base moves down-slope; measure the base centre via the centroid and rotation
    const double along = m.move.dot(down);
    std::printf("%-17s slope %2.0f phi %2.0f b/h %.2f: centroid %.4f m down-slope, rotation %.4f rad\n", c.name,
                c.slope, c.phi, c.b / c.h, along, m.rotation);
    CAPTURE(c.name, along, m.rotation);
    // a toppling block rotates > 0.1 rad in 0.4 s; a block that does not topple stays < 0.01 rad
    CHECK((m.rotation > 0.1) == c.topples);
    if (!c.topples) CHECK((along > 0.05) == c.slides);  // sliding: 0.5 a t^2 >> 5 cm
    if (c.topples && !c.slides) {
      // pure toppling about the down-slope edge: the centroid moves along a circle, the edge stays
      CHECK(m.rotation < 2.0);
    }
    if (c.topples && c.slides) CHECK(along > 0.05);
  }
}

TEST_CASE("two stacked blocks on flat ground stay at rest (face-face between landslide blocks)", "[sim]") {
  // Physical fact: a stack under gravity on level ground is in equilibrium; the upper block bears
  // on the lower block's top face through block-block contacts, neither moves nor rotates.
  Scene s = table1_scene(30);
  s.terrain = make_terrain(8, 8, 0.5, 0, 0, [](double, double) { return 0.0; });
  s.blocks.push_back({"lower", 0, box(Vec3(1.0, 1.0, 0), Vec3(3.0, 3.0, 1.0))});
  s.blocks.push_back({"upper", 0, box(Vec3(1.5, 1.4, 1.0), Vec3(2.4, 2.5, 1.8))});
  RunControl rc;
  rc.time_step = 5e-4;
  rc.end_time = 0.5;
  Simulation sim(s, rc);
  const Vec3 c0 = sim.blocks()[0].mass.centroid, c1 = sim.blocks()[1].mass.centroid;
  int block_contacts = 0;
  while (!sim.finished()) {
    sim.step();
    int n = 0;
    for (const ContactRecord& c : sim.contacts())
      if (c.geom.block_j >= 0 && c.history.state != ContactState::Open) ++n;
    block_contacts = std::max(block_contacts, n);
  }
  const Vec3 d0 = sim.blocks()[0].mass.centroid - c0, d1 = sim.blocks()[1].mass.centroid - c1;
  std::printf("stack: lower moved %.2e m, upper %.2e m, rotations %.1e %.1e, %d block-block contacts\n",
              d0.norm(), d1.norm(), rotation_vector(sim.blocks()[0].rotation).norm(),
              rotation_vector(sim.blocks()[1].rotation).norm(), block_contacts);
  CHECK(block_contacts >= 4);
  CHECK(d0.norm() < 1e-4);
  CHECK(d1.norm() < 1e-4);
  CHECK(rotation_vector(sim.blocks()[0].rotation).norm() < 1e-5);
  CHECK(rotation_vector(sim.blocks()[1].rotation).norm() < 1e-5);
}
