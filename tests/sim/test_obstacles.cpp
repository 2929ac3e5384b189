// [sim][obstacles] Fixed blocks besides the terrain (Scene::obstacles): landslide blocks strike
// them, they do not move, and the run sums the force on each (Simulation::obstacle_loads).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "io/blk.h"
#include "io/run_control.h"
#include "sim/contact_damping.h"
#include "sim/penetration_cause.h"
#include "sim/simulation.h"
#include "../sim_fixtures.h"
#include "state_hash.h"

using namespace dda;
using namespace dda::testing;

namespace {

// Flat ground (material "ground", z = 0), a unit cube of "rock" at x in [0, 1] moving at v0 along
// +x, and a wall (material "concrete") across its path from x = 1 + gap. Ground-rock contacts are
// frictionless, so the wall alone changes the block's horizontal momentum. `restitution`: the
// rock-concrete pair's e_n (1: the formulation's elastic spring).
Scene wall_scene(double v0, double gap, double restitution = 1) {
  Scene s = table1_scene(0);
  s.materials[0].name = "ground";
  s.materials.push_back({"rock", 2000, 1e9, 0.3});
  s.materials.push_back({"concrete", 2400, 3e10, 0.2});
  s.terrain = make_terrain(12, 8, 0.5, -1.5, -1.5, [](double, double) { return 0.0; });
  s.blocks.push_back({"cube", 1, box(Vec3(0, 0, 0), Vec3(1, 1, 1))});
  s.blocks[0].velocity = Vec3(v0, 0, 0);
  s.obstacles.push_back({"wall", 2, box(Vec3(1 + gap, -1, -0.5), Vec3(1.5 + gap, 2, 2))});
  ContactProperties rock_wall = s.contact;
  rock_wall.friction_angle_deg = 20;
  rock_wall.restitution = restitution;
  s.contact_pairs.push_back({1, 2, rock_wall});
  return s;
}

}  // namespace

TEST_CASE("a block sliding into a wall: the wall does not move and takes the impulse m (v_in - v_out) within 1 %",
          "[sim][obstacles]") {
  const double v0 = 2, gap = 0.3;
  const Scene s = wall_scene(v0, gap);
  RunControl rc;
  rc.end_time = 0.6;
  Simulation sim(s, rc);
  const double m = sim.blocks()[0].density * sim.blocks()[0].mass.volume;
  double v_in = 0;
  while (!sim.finished()) {
    if (sim.obstacle_loads()[0].struck_by.empty()) v_in = sim.blocks()[0].velocity.x();
    sim.step();
  }
  const ObstacleLoad& w = sim.obstacle_loads()[0];
  const double v_out = sim.blocks()[0].velocity.x();
  const double x_front = sim.blocks()[0].mass.centroid.x() + 0.5;
  std::printf("wall: v_in %.4f m/s, v_out %.4f m/s, impulse %.4f N s (m dv %.4f, %.2e %%), peak %.4g N at %.4f s\n",
              v_in, v_out, w.impulse.x(), m * (v_in - v_out), 100 * (w.impulse.x() / (m * (v_in - v_out)) - 1),
              w.peak_force, w.peak_time);
  REQUIRE(w.struck_by == std::vector<int>{0});
  CHECK(v_in == Approx(v0).epsilon(1e-3));  // frictionless ground: it arrives at v0
  CHECK(v_out < 0.5 * v0);                  // stopped (or thrown back) by the wall
  CHECK(x_front < 1 + gap + 0.01);          // it did not pass into the wall (at most the penalty depth)
  // The wall pushes the block towards -x: it takes +m (v_in - v_out) along +x.
  CHECK(std::fabs(w.impulse.x() / (m * (v_in - v_out)) - 1) < 0.01);
  CHECK(w.peak_force > m * v0 / 0.1);  // an impact, far above m v / (time of the run)
}

// The fact (issue 15 section 3): a block sliding into a wall stops against it, and the
// wall takes the impulse m v. With the elastic spring (restitution 1, above) it rebounds at about
// 0.6 v; with the pair's restitution 0 (a perfectly plastic impact) it must stop, at any dt.
TEST_CASE("a block sliding into a wall of restitution 0 stops against it and the wall takes m v within 1 %, at three time steps",
          "[sim][obstacles][wall]") {
  const double v0 = 2, gap = 0.3;
  const Scene s = wall_scene(v0, gap, 0.0);
  for (double dt : {5e-4, 2e-4, 1e-4}) {
    RunControl rc;
    rc.time_step = dt;
    rc.end_time = 0.6;
    Simulation sim(s, rc);
    const double m = sim.blocks()[0].density * sim.blocks()[0].mass.volume;
    double v_in = 0, struck_at = -1;
    long forced = 0, cuts = 0;
    while (!sim.finished()) {
      if (sim.obstacle_loads()[0].struck_by.empty()) v_in = sim.blocks()[0].velocity.x();
      else if (struck_at < 0) struck_at = sim.time();
      const StepReport r = sim.step();
      forced += r.forced ? 1 : 0;
      cuts += r.cuts;
    }
    const ObstacleLoad& w = sim.obstacle_loads()[0];
    const double v_out = sim.blocks()[0].velocity.x();
    const double x_front = sim.blocks()[0].mass.centroid.x() + 0.5;
    std::printf("wall e=0, dt %.0e s: struck at %.4f s, v_in %.4f m/s, v_out %.2e m/s, impulse %.4f N s (m v_in %.4f, "
                "%.2e %%), front %.5f m (wall at %.1f), peak %.4g N, %ld steps, %ld cuts\n",
                dt, struck_at, v_in, v_out, w.impulse.x(), m * v_in, 100 * (w.impulse.x() / (m * v_in) - 1), x_front,
                1 + gap, w.peak_force, sim.steps_done(), cuts);
    INFO("dt " << dt);
    REQUIRE(w.struck_by == std::vector<int>{0});
    CHECK(v_in == Approx(v0).epsilon(1e-3));
    CHECK(std::fabs(v_out) < 0.01 * v0);  // stopped: less than 1 % of the approach speed is left
    CHECK(std::fabs(w.impulse.x() / (m * v_in) - 1) < 0.01);  // the wall took m v
    CHECK(x_front < 1 + gap + 0.01);     // against the wall, not into it
    CHECK(x_front > 1 + gap - 0.01);     // and not thrown back
    CHECK(forced == 0);
  }
}

TEST_CASE("restitution: the damping ratio of the no-tension spring-dashpot gives back e of the approach speed",
          "[sim][obstacles][wall]") {
  CHECK(restitution_damping_ratio(1) == 0);
  CHECK(restitution_damping_ratio(0) == 100);
  // Closed forms: zeta = 1 (critical) gives back e^-2, zeta = 1/sqrt(2) lets go at the peak force's
  // zero at 0.2079; a light damping approaches the tension-carrying exp(-pi zeta / sqrt(1 - zeta^2)).
  CHECK(restitution_damping_ratio(std::exp(-2.0)) == Approx(1).epsilon(1e-9));
  CHECK(restitution_damping_ratio(0.207879) == Approx(std::sqrt(0.5)).epsilon(1e-4));
  CHECK(restitution_damping_ratio(0.99) == Approx(-std::log(0.99) / kPi).epsilon(0.02));
  double last = 0;
  for (double e = 0.95; e > 0.001; e *= 0.7) {  // e falls as zeta grows
    const double z = restitution_damping_ratio(e);
    CHECK(z > last);
    last = z;
  }
}

TEST_CASE("a row of piers splits a stream of blocks: the outer blocks pass on both sides, the middle one is held",
          "[sim][obstacles]") {
  // Three cubes abreast slide down a 25 deg slope (phi 10); one pier stands in the middle lane.
  const double th = 25 * kPi / 180;
  Scene s = table1_scene(10);
  s.terrain = make_terrain(16, 10, 0.5, 0, 0, [&](double x, double) { return -std::tan(th) * x; });
  const Vec3 down(std::cos(th), 0, -std::sin(th)), normal(std::sin(th), 0, std::cos(th)), across(0, 1, 0);
  for (int k = 0; k < 3; ++k) {
    const Vec3 p0(0.5, 0.6 + 1.5 * k, -std::tan(th) * 0.5);
    Polyhedron p;
    for (int v = 0; v < 8; ++v)
      p.vertices.push_back(p0 + (v & 1 ? 0.8 : 0.0) * down + (v & 2 ? 0.8 : 0.0) * across + (v & 4 ? 0.8 : 0.0) * normal);
    p.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    s.blocks.push_back({"b" + std::to_string(k), 0, p});
  }
  // The pier: a 0.4 m square column at x = 3.5, across the middle lane (y 2.1 .. 2.9).
  const double px = 3.5, zg = -std::tan(th) * px;
  s.obstacles.push_back({"pier", 0, box(Vec3(px, 2.3, zg - 1.0), Vec3(px + 0.4, 2.7, zg + 2.5))});
  RunControl rc;
  rc.end_time = 1.6;
  Simulation sim(s, rc);
  while (!sim.finished()) sim.step();
  std::vector<double> x;
  for (const BlockState& b : sim.blocks()) x.push_back(b.mass.centroid.x());
  const ObstacleLoad& pier = sim.obstacle_loads()[0];
  std::printf("piers: centroids x %.3f %.3f %.3f (pier at %.1f), struck by %zu blocks, impulse %.1f N s\n", x[0], x[1],
              x[2], px, pier.struck_by.size(), pier.impulse.norm());
  CHECK(x[0] > px + 0.4);  // passed on one side
  CHECK(x[2] > px + 0.4);  // passed on the other
  CHECK(x[1] < px);        // held by the pier
  CHECK(pier.struck_by == std::vector<int>{1});
}

TEST_CASE("BLK version 3: contact pairs and obstacles read back byte-identical, older versions refuse them",
          "[io][blk][obstacles][pairs]") {
  const Scene s = wall_scene(2, 0.3);
  std::ostringstream a;
  write_blk(s, a);
  CHECK(a.str().rfind("landslide-dda-blk 3\n", 0) == 0);
  CHECK(a.str().find("\ncontact rock concrete\n") != std::string::npos);
  CHECK(a.str().find("\nobstacle wall\n") != std::string::npos);
  const Scene r = parse_blk(a.str(), "s.blk");
  REQUIRE(r.obstacles.size() == 1);
  REQUIRE(r.contact_pairs.size() == 1);
  CHECK(r.contact_pairs[0].properties.friction_angle_deg == 20);
  std::ostringstream b;
  write_blk(r, b);
  CHECK(a.str() == b.str());
  // A scene with neither keeps its old version line.
  Scene old = s;
  old.obstacles.clear();
  old.contact_pairs.clear();
  std::ostringstream c;
  write_blk(old, c);
  CHECK(c.str().rfind("landslide-dda-blk 2\n", 0) == 0);  // the cube has a velocity
  std::string v2 = a.str();
  v2.replace(0, 19, "landslide-dda-blk 2");
  CHECK_THROWS_WITH(parse_blk(v2, "s.blk"), Catch::Contains("needs BLK version 3"));
  // A pair's keys not given are the default set's.
  std::string partial = a.str();
  const size_t at = partial.find("\ncontact rock concrete\n");
  partial.insert(at, "\ncontact ground ground\n  cohesion 5\nend\n");
  const Scene p = parse_blk(partial, "s.blk");
  REQUIRE(p.contact_pairs.size() == 2);
  CHECK(p.contact_pairs[0].properties.cohesion == 5);
  CHECK(p.contact_pairs[0].properties.normal_stiffness == s.contact.normal_stiffness);
  CHECK_THROWS_WITH(parse_blk(partial + "\ncontact ground ground\nend\n", "s.blk"), Catch::Contains("a second contact"));
}

TEST_CASE("a run with an obstacle resumed from its state continues bit-identically, obstacle loads included",
          "[sim][obstacles]") {
  const Scene s = wall_scene(2, 0.3);
  RunControl rc;
  rc.end_time = 0.3;
  Simulation a(s, rc);
  while (!a.finished() && a.obstacle_loads()[0].struck_by.empty()) a.step();
  for (int k = 0; k < 5 && !a.finished(); ++k) a.step();  // mid-impact
  INFO("t = " << a.time() << " s, block x " << a.blocks()[0].mass.centroid.x());
  REQUIRE(!a.obstacle_loads()[0].struck_by.empty());
  REQUIRE(!a.finished());
  Simulation b(s, rc, a.state());
  while (!a.finished()) a.step();
  while (!b.finished()) b.step();
  CHECK(a.obstacle_loads()[0].impulse == b.obstacle_loads()[0].impulse);
  CHECK(a.obstacle_loads()[0].peak_force == b.obstacle_loads()[0].peak_force);
  CHECK(a.blocks()[0].shape.vertices == b.blocks()[0].shape.vertices);
  CHECK(a.blocks()[0].velocity == b.blocks()[0].velocity);
}

TEST_CASE("restitution between 0 and 1: the rebound falls with e_n and the wall's impulse stays m (v_in - v_out) within 1 %",
          "[sim][obstacles][wall]") {
  // The deformable fixture block (E L = p) rebounds at 0.6 v with the elastic spring: its own
  // strain (damped, strain_damping 0.5) and the time integration take a share of the impact's
  // energy whatever the contact does, so the rebound is about e_n times that 0.6 (measured 0.28
  // for e_n 0.5, 0.10 for 0.2).
  const double v0 = 2, gap = 0.3;
  double last = -1;
  for (double e : {1.0, 0.5, 0.2, 0.0}) {
    const Scene s = wall_scene(v0, gap, e);
    RunControl rc;
    rc.end_time = 0.4;
    Simulation sim(s, rc);
    const double m = sim.blocks()[0].density * sim.blocks()[0].mass.volume;
    long forced = 0;
    while (!sim.finished()) forced += sim.step().forced ? 1 : 0;
    const double v_out = sim.blocks()[0].velocity.x(), impulse = sim.obstacle_loads()[0].impulse.x();
    std::printf("wall e_n %.1f: rebound %.4f v_in, impulse / m (v_in - v_out) - 1 = %.2e\n", e, -v_out / v0,
                impulse / (m * (v0 - v_out)) - 1);
    INFO("e_n " << e);
    CHECK(forced == 0);
    sim.finish_checks();
    for (const RunWarning& w : sim.warnings()) {
      INFO(w.message);
      CHECK(w.code != "energy_balance");  // the dashpots' work is booked
    }
    CHECK(std::fabs(impulse / (m * (v0 - v_out)) - 1) < 0.01);
    if (last >= 0) CHECK(-v_out < 0.8 * last);  // each lower e_n rebounds clearly less
    if (e > 0) CHECK(-v_out / v0 == Approx(0.6 * e).margin(0.05));
    last = -v_out;
  }
}

TEST_CASE("restitution is a key of a BLK contact section and of the run control's contact pair, in [0, 1]",
          "[io][blk][run_control][wall]") {
  Scene s = wall_scene(2, 0.3, 0.25);
  std::ostringstream a;
  write_blk(s, a);
  CHECK(a.str().find("\n  restitution 0.25\n") != std::string::npos);
  const Scene r = parse_blk(a.str(), "s.blk");
  CHECK(r.contact_pairs[0].properties.restitution == 0.25);
  CHECK(r.contact.restitution == 1);
  // Written only below 1: a file without it is unchanged.
  s.contact_pairs[0].properties.restitution = 1;
  std::ostringstream b;
  write_blk(s, b);
  CHECK(b.str().find("restitution") == std::string::npos);
  std::string bad = a.str();
  bad.replace(bad.find("restitution 0.25"), 16, "restitution 1.5");
  CHECK_THROWS_WITH(parse_blk(bad, "s.blk"), Catch::Contains("restitution must be in [0, 1]"));
  const RunControl rc = parse_run_control("steps 10\ncontact rock concrete restitution 0\n", "r.ctl");
  REQUIRE(rc.contact_overrides.size() == 1);
  CHECK(*rc.contact_overrides[0].restitution == 0);
  CHECK(format_run_control(rc).find("contact rock concrete restitution 0") != std::string::npos);
  CHECK_THROWS_WITH(parse_run_control("steps 10\ncontact rock concrete restitution -1\n", "r.ctl"),
                    Catch::Contains("restitution must be in [0, 1]"));
}

// The cause of paper-complex-barrier's dt collapse at its default stiffness (issue 15 section 3):
// two blocks' edges crossed at 15 m/s and the contact was first found 1.65 cm deep, a new record
// that starts closed. The impact stiffness was chosen only for contacts open at the end of the last
// step, so this one kept p (2e10 N/m for 1.5e6 kg: v sqrt(m / p) = 13 cm) and went past the
// penetration limit (7.5 cm), and every step after was forced at the smallest dt. Here a cube that
// starts 3 mm inside the wall (a new record, closed and found deeper than a tenth of its limit:
// its approach was not seen) at 50 m/s: with p alone (four corners of 1e9 N/m) it would sink
// v sqrt(m / 4 p) = 3.5 cm against its limit of 1.5 cm. (Only records found that deep count as
// unseen impacts: shallow new records are resting or sliding contacts re-found on the next face,
// and giving those an impact spring made paper-complex's own run force 5,784 steps.)
TEST_CASE("a block found 3 mm inside a wall at 50 m/s gets the impact stiffness: it stops within the penetration limit, no forced step",
          "[sim][obstacles][barrier_cause]") {
  const Scene s = wall_scene(50, -0.003);
  RunControl rc;
  rc.end_time = 0.02;
  rc.settle = false;  // the settle would open the wall's contacts (no force) before the first step
  Simulation sim(s, rc);
  const double limit = rc.max_penetration_ratio * sim.block_contact_tolerance()[0];
  long forced = 0, penetration_cuts = 0;
  double deepest = 0;
  while (!sim.finished()) {
    const StepReport r = sim.step();
    forced += r.forced ? 1 : 0;
    penetration_cuts += r.cut_reasons.find("penetration") != std::string::npos;
    deepest = std::max(deepest, r.max_penetration);
  }
  std::printf("fresh closed contact at 50 m/s: deepest %.4f m (limit %.4f m), v_out %.3f m/s, %ld forced, %ld cut for penetration\n",
              deepest, limit, sim.blocks()[0].velocity.x(), forced, penetration_cuts);
  CHECK(forced == 0);
  CHECK(penetration_cuts == 0);
  CHECK(deepest < limit);
  CHECK(sim.blocks()[0].velocity.x() < 0);  // it was stopped and thrown back (restitution 1)
}

namespace {

/// The blocks' state hash, then every obstacle's load.
std::uint64_t run_state_hash(const Simulation& sim) {
  std::uint64_t h = state_hash(sim);
  for (const ObstacleLoad& o : sim.obstacle_loads()) {
    fnv_doubles(h, o.impulse.data(), 3);
    fnv_doubles(h, &o.peak_force, 1);
  }
  return h;
}

}  // namespace

TEST_CASE("threads: 40 rigid and deformable cubes piling against a wall give bit-identical states and wall loads "
          "on 1, 2 and 3 threads",
          "[sim][obstacles][threads]") {
  // Enough contacts that every parallel loop of the step runs on several threads (more than 64
  // items), with every kind of term the per-block tables must sort: block-terrain, block-block
  // between rigid and deformable blocks (auto: stiff "granite" rigid, soft "clay" deformable), and
  // block-obstacle contacts, whose partner has no unknowns.
  const double th = 20 * kPi / 180;
  Scene s = table1_scene(5);
  s.contact.normal_stiffness = 2e8;
  s.materials.push_back({"granite", 2600, 5e10, 0.25});  // E L >= 100 p: rigid under block_model auto
  s.materials.push_back({"concrete", 2400, 3e10, 0.2});
  s.terrain = make_terrain(24, 14, 0.5, 0, 0, [&](double x, double) { return -std::tan(th) * x; });
  const Vec3 down(std::cos(th), 0, -std::sin(th)), normal(std::sin(th), 0, std::cos(th)), across(0, 1, 0);
  for (int k = 0; k < 40; ++k) {
    const int row = k / 8, col = k % 8;
    const Vec3 p0 = Vec3(0.5 + 0.9 * row, 0.4 + 0.8 * col, 0) + Vec3(0, 0, -std::tan(th) * (0.5 + 0.9 * row));
    Polyhedron p;
    for (int v = 0; v < 8; ++v)
      p.vertices.push_back(p0 + (v & 1 ? 0.7 : 0.0) * down + (v & 2 ? 0.7 : 0.0) * across + (v & 4 ? 0.7 : 0.0) * normal);
    p.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    s.blocks.push_back({"b" + std::to_string(k), (row + col) % 2 == 0 ? 1 : 0, p});
    s.blocks.back().velocity = (3.0 - 0.5 * row) * down;  // the rear rows catch up with the front ones
  }
  const double wx = 5.0, zg = -std::tan(th) * wx;
  s.obstacles.push_back({"wall", 2, box(Vec3(wx, 0.1, zg - 1.0), Vec3(wx + 0.4, 6.8, zg + 2.0))});
  RunControl rc;
  rc.end_time = 0.8;
  rc.block_model = BlockModelChoice::Auto;
  std::uint64_t reference = 0;
  for (int threads : {1, 2, 3}) {
    rc.threads = threads;
    Simulation sim(s, rc);
    REQUIRE(sim.threads() == threads);
    size_t most_contacts = 0;
    bool block_pairs = false;
    while (!sim.finished()) {
      sim.step();
      most_contacts = std::max(most_contacts, sim.contacts().size());
      for (const ContactRecord& c : sim.contacts()) block_pairs = block_pairs || movable_partner(c.geom, s.blocks.size());
    }
    CHECK(block_pairs);
    CHECK(sim.blocks()[0].model == BlockModel::Rigid);
    CHECK(sim.blocks()[1].model == BlockModel::Deformable);
    const std::uint64_t h = run_state_hash(sim);
    INFO(threads << " threads: " << most_contacts << " contacts at most, " << sim.steps_done() << " steps");
    CHECK(most_contacts > 128);
    CHECK(sim.obstacle_loads()[0].struck_by.size() >= 4);  // the front rows reached the wall
    if (threads == 1) reference = h;
    else CHECK(h == reference);
  }
}

// The other way a contact goes past its limit (docs/departures.md, impact stiffness, limitation):
// a contact that closed slowly and is then pressed by a pile with a force N that its spring k holds
// only beyond the limit. No time step changes N / k; the forced_steps warning must say so and name
// the contact, its materials and the stiffness to give the pair.
TEST_CASE("a contact pressed beyond its penetration limit is named with the stiffness its pair needs",
          "[sim][obstacles][barrier_cause]") {
  const Scene s = wall_scene(2, 0.3);
  StepParams p;
  p.penalty = 1e9;
  p.max_penetration_ratio = 0.3;
  ContactRecord c;
  c.geom.block_i = 0;
  c.geom.block_j = 1;  // the first obstacle (after the one block)
  c.geom.ctl = 0.05;   // limit 1.5 cm
  ContactTrial t;
  t.state = ContactState::Sliding;
  t.normal_force = 2e7;  // N / p = 2 cm
  const std::string msg = deep_contact_cause(s, {c}, {t}, p);
  INFO(msg);
  CHECK(msg.find("the contact of block cube with obstacle wall (rock-concrete) carries N = 2e+07 N") != std::string::npos);
  CHECK(msg.find("0.02 m deep against the penetration limit of 0.015 m") != std::string::npos);
  CHECK(msg.find("a smaller time step does not change N / k") != std::string::npos);
  CHECK(msg.find("'contact rock concrete normal_stiffness 2.67e+09'") != std::string::npos);
  t.normal_force = 1e7;  // 1 cm: within the limit, nothing to say
  CHECK(deep_contact_cause(s, {c}, {t}, p).empty());
}
