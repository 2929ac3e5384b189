// [rigid] Rigid blocks (run control block_model): 6 unknowns, the exact rotation, the same contact
// machinery; the stages a scene cannot use are left out.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "io/blk.h"
#include "io/run_control.h"
#include "sim/block_state.h"
#include "sim/results_records.h"
#include "sim/simulation.h"
#include "util/error.h"
#include "../sample_pipeline.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;
namespace fs = std::filesystem;

namespace {

double worst_edge_change(const Polyhedron& a, const Polyhedron& b) {
  double worst = 0;
  for (const auto& f : a.faces)
    for (size_t k = 0; k < f.size(); ++k) {
      const int p = f[k], q = f[(k + 1) % f.size()];
      const double l0 = (a.vertices[p] - a.vertices[q]).norm(), l1 = (b.vertices[p] - b.vertices[q]).norm();
      worst = std::max(worst, std::fabs(l1 / l0 - 1));
    }
  return worst;
}

// A box b x 1 x 1 m standing on the plane z = -tan(slope) x, its base along the slope.
Scene slope_scene(double slope_deg, double friction_deg) {
  Scene s = table1_scene(friction_deg);
  const double th = slope_deg * kPi / 180;
  s.terrain = make_terrain(12, 12, 0.5, 0, 0, [&](double x, double) { return -std::tan(th) * x; });
  const Mat3 R = Eigen::AngleAxisd(th, Vec3::UnitY()).toRotationMatrix();  // x -> down-slope, z -> normal
  s.blocks.push_back({"cube", 0, transformed(box(Vec3(0, 0, 0), Vec3(1, 1, 1)), R, Vec3(1, 2, -std::tan(th)))});
  return s;
}

// Distance the block's centroid travels along the slope in `t` s.
double slide(const Scene& s, BlockModelChoice model, double slope_deg, double t, std::vector<BlockModel>* used = nullptr) {
  RunControl rc;
  rc.end_time = t;
  rc.block_model = model;
  Simulation sim(s, rc);
  if (used) {
    used->clear();
    for (const BlockState& b : sim.blocks()) used->push_back(b.model);
  }
  const Vec3 c0 = sim.blocks()[0].mass.centroid;
  while (!sim.finished()) sim.step();
  const double th = slope_deg * kPi / 180;
  return (sim.blocks()[0].mass.centroid - c0).dot(Vec3(std::cos(th), 0, -std::sin(th)));
}


}  // namespace

TEST_CASE("a rigid block spun 10 turns about a skewed axis keeps its volume and shape to round-off", "[sim][rigid]") {
  // Fact: a rigid block moves by x_new = x_c + u_c + R(r) (x - x_c) with R Rodrigues' exact
  // rotation (not the linearised I + [r]x, which grows the volume by 1 + |r|^2 a step), so its
  // volume and edge lengths stay as they were, to round-off, and with no torque its angular
  // momentum I w is kept; it carries no strain and no stress.
  Scene s = table1_scene(10);
  s.blocks.push_back({"b", 0, box(Vec3(0, 0, 0), Vec3(1, 2, 3))});
  s.blocks[0].angular_velocity = 2 * kPi * Vec3(1, 2, 3).normalized();
  RunControl rc;
  rc.gravity = Vec3::Zero();
  rc.time_step = 1e-2;
  rc.steps = 1000;  // 0.063 rad per step
  rc.max_displacement_ratio = 1;
  rc.block_model = BlockModelChoice::Rigid;
  Simulation sim(s, rc);
  REQUIRE(sim.blocks()[0].model == BlockModel::Rigid);
  const Polyhedron start = sim.blocks()[0].shape;
  const double V0 = mass_properties(start).volume;
  auto inertia = [](const BlockState& b) { return rotational_inertia(b.density, b.mass.second_moments); };
  const Vec3 L0 = inertia(sim.blocks()[0]) * sim.blocks()[0].velocity.segment<3>(3);
  double worst_L = 0;
  while (!sim.finished()) {
    sim.step();
    const BlockState& b = sim.blocks()[0];
    worst_L = std::max(worst_L, (inertia(b) * b.velocity.segment<3>(3) - L0).norm() / L0.norm());
    REQUIRE(b.last_step.tail<6>().isZero(0));
  }
  const BlockState& b = sim.blocks()[0];
  const MassProperties integrated = mass_properties(b.shape);  // from the moved vertices
  CAPTURE(integrated.volume / V0 - 1, worst_edge_change(start, b.shape), worst_L);
  CHECK(std::fabs(integrated.volume / V0 - 1) < 1e-12);
  CHECK(worst_edge_change(start, b.shape) < 1e-12);
  CHECK(worst_L < 1e-9);
  // the carried mass properties (turned, not integrated) agree with the vertices'
  CHECK((integrated.centroid - b.mass.centroid).norm() < 1e-12);
  CHECK((integrated.second_moments - b.mass.second_moments).norm() < 1e-11 * b.mass.second_moments.norm());
  CHECK(b.mass.volume == V0);
  CHECK(b.stress.isZero(0));
  CHECK(b.velocity.tail<6>().isZero(0));
  // the accumulated rotation is still a rotation
  CHECK((b.rotation * b.rotation.transpose() - Mat3::Identity()).norm() < 1e-13);
}

TEST_CASE("rigid and deformable blocks slide down a 30 deg slope by 1/2 g (sin a - cos a tan phi) t^2", "[sim][rigid]") {
  // Fact: Coulomb sliding at constant acceleration; a rigid block gets it as the deformable one
  // does (the strains only add the springs' Poisson coupling, ~1e-3 relative at E = 1 GPa).
  const Scene s = slope_scene(30, 10);
  const double expected = 0.5 * 9.81 * (std::sin(kPi / 6) - std::cos(kPi / 6) * std::tan(kPi / 18));
  const double rigid = slide(s, BlockModelChoice::Rigid, 30, 1.0);
  const double deformable = slide(s, BlockModelChoice::Deformable, 30, 1.0);
  CAPTURE(rigid, deformable, expected);
  CHECK(std::fabs(rigid / expected - 1) < 2e-3);
  CHECK(std::fabs(deformable / expected - 1) < 2e-3);
  CHECK(std::fabs(rigid / deformable - 1) < 2e-3);
}

TEST_CASE("block_model auto: rigid for blocks 100 x stiffer than their contact springs, deformable otherwise; "
          "a mixed scene slides right", "[sim][rigid]") {
  // Fact: the rule of docs/run-control.md, E L >= 100 p per block; a hard block (E = 1e12 Pa,
  // E L = 1000 p) and a soft one (E = 1e9 Pa, E L = p) side by side in one system (6 + 12
  // unknowns) each slide as the closed form says.
  Scene s = slope_scene(30, 10);
  s.materials.push_back({"hard", 2000, 1e12, 0.3});
  const Mat3 R = Eigen::AngleAxisd(kPi / 6, Vec3::UnitY()).toRotationMatrix();
  s.blocks.push_back({"hard", 1, transformed(box(Vec3(0, 0, 0), Vec3(1, 1, 1)), R, Vec3(1, 3.5, -std::tan(kPi / 6)))});
  std::vector<BlockModel> used;
  const double expected = 0.5 * 9.81 * (std::sin(kPi / 6) - std::cos(kPi / 6) * std::tan(kPi / 18));
  const double d = slide(s, BlockModelChoice::Auto, 30, 0.5, &used);
  REQUIRE(used.size() == 2);
  CHECK(used[0] == BlockModel::Deformable);
  CHECK(used[1] == BlockModel::Rigid);
  CHECK(std::fabs(d / (expected / 4) - 1) < 2e-3);
  RunControl rc;
  CHECK(rc.block_model == BlockModelChoice::Auto);  // the default
}

TEST_CASE("run control block_model: auto, rigid, deformable; anything else names its line", "[sim][rigid]") {
  CHECK(parse_run_control("steps 1\nblock_model rigid\n", "r.ctl").block_model == BlockModelChoice::Rigid);
  CHECK(parse_run_control("steps 1\nblock_model deformable\n", "r.ctl").block_model == BlockModelChoice::Deformable);
  CHECK(parse_run_control("steps 1\n", "r.ctl").block_model == BlockModelChoice::Auto);
  CHECK_THROWS_WITH(parse_run_control("steps 1\nblock_model soft\n", "r.ctl"),
                    Catch::Contains("r.ctl:2") && Catch::Contains("block_model"));
  RunControl rc;
  rc.steps = 1;
  rc.block_model = BlockModelChoice::Rigid;
  CHECK(parse_run_control(format_run_control(rc), "f").block_model == BlockModelChoice::Rigid);  // written back
}

TEST_CASE("a rockfall of one block down the real Maunga Whau DEM runs no block-block stage", "[sim][rigid]") {
  // Fact: with one block there is no block pair: the detector's block-block broad and narrow
  // phases never run (0 pairs, 0 s of wall time), while the block does touch the terrain; the
  // results header says what was left out.
  Scene scene = read_blk(test::sample_blk("maunga-whau", "rigid-rockfall").string());
  REQUIRE(scene.blocks.size() > 1);
  scene.blocks.resize(1);  // one block of the crater-flank landslide, on its slip surface
  scene.blocks[0].velocity = Vec3(0, 0, 2);  // thrown up: it lands and runs down
  scene.measured_points.clear();
  scene.fixed_points.clear();
  scene.load_points.clear();
  RunControl rc = read_run_control(std::string(DDA_SOURCE_DIR) + "/samples/maunga-whau/run.ctl");
  rc.steps = 3000;  // 1.5 s
  rc.block_model = BlockModelChoice::Rigid;
  Simulation sim(scene, rc);
  const Vec3 c0 = sim.blocks()[0].mass.centroid;
  int closed_steps = 0;
  while (!sim.finished()) {
    const StepReport r = sim.step();
    closed_steps += r.locked + r.sliding > 0;
  }
  const StageTimes& t = sim.stage_times();
  CAPTURE(t.detect, t.detect_block_block, t.block_pairs, closed_steps, (sim.blocks()[0].mass.centroid - c0).norm());
  CHECK(t.block_pairs == 0);
  CHECK(t.detect_block_block == 0.0);
  CHECK(t.detect > 0);  // the block-terrain stage did run
  CHECK(closed_steps > 100);  // it landed and ran on the terrain
  CHECK((sim.blocks()[0].mass.centroid - c0).norm() > 0.5);
  const ResultsHeader h = results_header(sim, "site.blk", "run.ctl");
  CHECK(h.settings.block_models == std::vector<std::string>{"rigid"});
  for (const char* left : {"strains", "block_block_contacts", "fixed_points", "load_points"})
    CHECK(std::find(h.omitted.begin(), h.omitted.end(), left) != h.omitted.end());
}

TEST_CASE("paper-complex starts with the energy of the springs it is settled onto: the first step conserves "
          "the total, and the rigid run raises no energy_balance warning in its first 100 steps", "[sim][rigid][energy]") {
  // Fact: the run starts from rest, so its first step only turns spring and potential energy into
  // kinetic energy, friction, damping and the step's own loss: the total is kept to round-off.
  // The start-of-run equilibrium re-finds the contacts after its last static step (some new, at
  // rest at their depth, some lost); the contact energy the run starts with is that of those
  // springs. Booking the last static step's springs instead (evaluated at its linearized
  // increment) made the total drop by 1.7e5 J (11 % of the springs' energy) in the rigid run's
  // first step, 3.1e4 J in the deformable one's, and the rigid run warn energy_balance at step 28.
  const Scene scene = read_blk(test::sample_blk("paper-complex", "rigid-paper-complex").string());
  for (BlockModelChoice model : {BlockModelChoice::Rigid, BlockModelChoice::Deformable}) {
    RunControl rc = read_run_control(std::string(DDA_SOURCE_DIR) + "/samples/paper-complex/run.ctl");
    rc.steps = 100;
    rc.block_model = model;
    Simulation sim(scene, rc);
    const Energies e0 = sim.energies();
    REQUIRE(e0.contact > 1e5);  // the scene starts on loaded springs
    sim.step();
    const Energies e1 = sim.energies();
    CAPTURE(model == BlockModelChoice::Rigid, e0.contact, e1.contact, e1.kinetic, e1.total() - e0.total());
    CHECK(std::fabs(e1.total() - e0.total()) < 1e-6 * e0.contact);
    while (!sim.finished()) sim.step();
    for (const RunWarning& w : sim.warnings()) CHECK(w.code != "energy_balance");
  }
}
