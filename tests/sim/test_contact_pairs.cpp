// [sim][pairs] Contact properties per pair of materials (BLK version 3 `contact A B`, run control
// `contact A B ...`): each contact takes the joint properties of its two bodies' materials.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>

#include "io/blk.h"
#include "io/run_control.h"
#include "sim/simulation.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

namespace {

// A planar slope of `slope_deg` falling towards +x (terrain material "ground"), with two unit cubes
// far apart across it: "a" of material "rock", "b" of material "clay". Default contact set: phi 10.
Scene two_materials_on_incline(double slope_deg) {
  const double th = slope_deg * kPi / 180;
  Scene s = table1_scene(10);
  s.materials[0].name = "ground";
  s.materials.push_back({"rock", 2000, 1e9, 0.3});
  s.materials.push_back({"clay", 2000, 1e9, 0.3});
  s.terrain = make_terrain(12, 12, 0.5, 0, 0, [&](double x, double) { return -std::tan(th) * x; });
  s.terrain->material = 0;
  const Vec3 down(std::cos(th), 0, -std::sin(th)), normal(std::sin(th), 0, std::cos(th)), across(0, 1, 0);
  auto cube = [&](const std::string& name, int material, double y) {
    const Vec3 p0(1.0, y, -std::tan(th) * 1.0);
    Polyhedron p;
    for (int k = 0; k < 8; ++k)
      p.vertices.push_back(p0 + (k & 1 ? 1.0 : 0.0) * down + (k & 2 ? 1.0 : 0.0) * across + (k & 4 ? 1.0 : 0.0) * normal);
    p.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    s.blocks.push_back({name, material, p});
  };
  cube("a", 1, 0.8);
  cube("b", 2, 3.8);
  return s;
}

// Down-slope travel of each block after `t_end` s.
std::vector<double> travel(const Scene& s, const RunControl& base, double t_end, double slope_deg) {
  const double th = slope_deg * kPi / 180;
  const Vec3 down(std::cos(th), 0, -std::sin(th));
  RunControl rc = base;
  rc.end_time = t_end;
  Simulation sim(s, rc);
  std::vector<Vec3> c0;
  for (const BlockState& b : sim.blocks()) c0.push_back(b.mass.centroid);
  while (!sim.finished()) sim.step();
  std::vector<double> out;
  for (size_t i = 0; i < c0.size(); ++i) out.push_back((sim.blocks()[i].mass.centroid - c0[i]).dot(down));
  return out;
}

std::uint64_t hash_after(const Scene& s, long steps) {
  RunControl rc;
  rc.steps = steps;
  Simulation sim(s, rc);
  while (!sim.finished()) sim.step();
  std::uint64_t h = 1469598103934665603ull;
  for (const BlockState& b : sim.blocks()) {
    auto eat = [&h](const double* p, size_t n) {
      const unsigned char* c = reinterpret_cast<const unsigned char*>(p);
      for (size_t k = 0; k < n * sizeof(double); ++k) h = (h ^ c[k]) * 1099511628211ull;
    };
    for (const Vec3& v : b.shape.vertices) eat(v.data(), 3);
    eat(b.velocity.data(), 12);
  }
  return h;
}

}  // namespace

TEST_CASE("two materials on one 30 deg incline: the rock-ground pair (35 deg) holds, the clay-ground pair (10 deg) "
          "slides by 1/2 g (sin - tan phi cos) t^2",
          "[sim][pairs]") {
  Scene s = two_materials_on_incline(30);
  ContactProperties holds = s.contact, slides = s.contact;
  holds.friction_angle_deg = 35;
  slides.friction_angle_deg = 10;
  s.contact.friction_angle_deg = 60;  // the default set: neither block uses it
  s.contact_pairs.push_back({1, 0, holds});   // rock - ground
  s.contact_pairs.push_back({0, 2, slides});  // ground - clay (either order)
  const double expected = 0.5 * 9.81 * (std::sin(kPi / 6) - std::tan(kPi / 18) * std::cos(kPi / 6));
  RunControl rc;
  const std::vector<double> d = travel(s, rc, 1.0, 30);
  std::printf("pairs on an incline: rock moved %.3e m, clay %.6f m (expected %.6f, %.3f %%)\n", d[0], d[1], expected,
              100 * (d[1] / expected - 1));
  CHECK(std::fabs(d[0]) < 1e-3);
  CHECK(std::fabs(d[1] / expected - 1) < 0.01);
}

TEST_CASE("run control 'contact clay ground friction_angle 10' over a scene with one set of 35 deg: only clay slides",
          "[sim][pairs]") {
  Scene s = two_materials_on_incline(30);
  s.contact.friction_angle_deg = 35;
  const RunControl rc = parse_run_control("end_time 1\ncontact clay ground friction_angle 10\n", "run.ctl");
  REQUIRE(rc.contact_overrides.size() == 1);
  const double expected = 0.5 * 9.81 * (std::sin(kPi / 6) - std::tan(kPi / 18) * std::cos(kPi / 6));
  const std::vector<double> d = travel(s, rc, 1.0, 30);
  CHECK(std::fabs(d[0]) < 1e-3);
  CHECK(std::fabs(d[1] / expected - 1) < 0.01);
}

TEST_CASE("a pair table whose every pair equals the default set gives bit-identical states to the one set",
          "[sim][pairs]") {
  // The per-contact path (StepParams::laws) must do the same arithmetic as the one set.
  const Scene one = two_materials_on_incline(30);
  Scene table = one;
  table.contact_pairs.push_back({1, 0, one.contact});
  table.contact_pairs.push_back({2, 2, one.contact});
  CHECK(hash_after(one, 400) == hash_after(table, 400));
  // ... and a pair that differs changes them (the table is used).
  Scene other = one;
  ContactProperties c = one.contact;
  c.friction_angle_deg = 11;
  other.contact_pairs.push_back({0, 2, c});
  CHECK(hash_after(one, 400) != hash_after(other, 400));
}

TEST_CASE("run control contact: syntax, ranges and unknown materials are refused with the line", "[sim][pairs][io]") {
  CHECK_THROWS_WITH(parse_run_control("steps 1\ncontact rock\n", "r.ctl"), Catch::Contains("r.ctl:2"));
  CHECK_THROWS_WITH(parse_run_control("steps 1\ncontact rock clay friction_angle 95\n", "r.ctl"),
                    Catch::Contains("[0, 90)"));
  CHECK_THROWS_WITH(parse_run_control("steps 1\ncontact rock clay frction 5\n", "r.ctl"),
                    Catch::Contains("unknown property"));
  CHECK_THROWS_WITH(parse_run_control("steps 1\ncontact rock clay cohesion 1\ncontact clay rock cohesion 2\n", "r.ctl"),
                    Catch::Contains("given twice"));
  const RunControl rc = parse_run_control("steps 1\ncontact rock granite friction_angle 5\n", "r.ctl");
  // The format of the run control (results header, checkpoints) keeps the override.
  CHECK(format_run_control(rc).find("contact rock granite friction_angle 5\n") != std::string::npos);
}
