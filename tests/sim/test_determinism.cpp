// [determinism] A hash of every block state after a fixed number of steps, in the style of Box2D's
// test_determinism.c. It guards every change that should not alter results: a refactoring keeps
// the recorded hashes; a change that alters results on purpose updates them in the same commit
// and says why. Two runs in one process must also agree (no state leaks from run to run).
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "io/blk.h"
#include "io/run_control.h"
#include "sim/simulation.h"
#include "state_hash.h"
#include "util/parallel.h"
#include "../sample_pipeline.h"
#include "../sim_fixtures.h"

using namespace dda;
using dda::testing::state_hash;
namespace fs = std::filesystem;

namespace {

std::string hex(std::uint64_t h) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::uint64_t run_hash(const Scene& scene, RunControl rc, long steps, int threads) {
  rc.steps = steps;
  rc.threads = threads;
  Simulation sim(scene, rc);
  REQUIRE(sim.threads() == threads);
  while (!sim.finished()) sim.step();
  return state_hash(sim);
}

RunControl site_control(const std::string& site) {
  return read_run_control(std::string(DDA_SOURCE_DIR) + "/samples/" + site + "/run.ctl");
}

// The solver is the run control's: paper-complex's says cg; paper-simple's says none (CHOLMOD
// when the hash was recorded, `solver auto` now), but its one block has no off-diagonal system
// block, solved block by block whatever the solver. The thread count must not change a bit:
// every thread count gives the recorded hash.
void check_site(const std::string& site, long steps, std::uint64_t recorded,
                BlockModelChoice model = BlockModelChoice::Deformable) {
  const std::string dir = "determinism/" + site + (model == BlockModelChoice::Rigid ? "-rigid" : "");
  const Scene scene = read_blk(test::sample_blk(site, dir).string());
  RunControl rc = site_control(site);
  // The default (auto) picks deformable blocks for both sample scenes: the deformable hashes
  // guard the default too.
  if (model == BlockModelChoice::Deformable)
    for (BlockModel m : resolve_block_models(scene, rc, scene.contact.normal_stiffness)) CHECK(m == BlockModel::Deformable);
  rc.block_model = model;
  const std::uint64_t a = run_hash(scene, rc, steps, 1);
  const std::uint64_t b = run_hash(scene, rc, steps, 1);
  INFO(site << " after " << steps << " steps: hash " << hex(a) << " (recorded " << hex(recorded) << ")");
  CHECK(a == b);
  CHECK(a == recorded);
  for (int threads : {2, 4}) {
    const std::uint64_t t = run_hash(scene, rc, steps, threads);
    INFO(threads << " threads: hash " << hex(t));
    CHECK(t == recorded);
  }
}

}  // namespace

// The recorded hashes. Update them only in a commit that changes results on purpose, and say why.
TEST_CASE("determinism: paper-simple, 2,000 steps, hash of every block state", "[determinism][sim]") {
  check_site("paper-simple", 2000, 0xee988f87af1a95ffull);
}

TEST_CASE("determinism: paper-simple with rigid blocks, 2,000 steps, hash of every block state", "[determinism][sim]") {
  check_site("paper-simple", 2000, 0x70cad36fc7869932ull, BlockModelChoice::Rigid);
}

TEST_CASE("determinism: paper-complex, first 2,000 steps, hash of every block state", "[determinism][sim]") {
  check_site("paper-complex", 2000, 0xae5e9c0edf686e20ull);
}

TEST_CASE("determinism: paper-complex under solver auto takes CG and gives the recorded hash at 2 threads",
          "[determinism][sim]") {
  const Scene scene = read_blk(test::sample_blk("paper-complex", "determinism/paper-complex-auto").string());
  RunControl rc = site_control("paper-complex");
  REQUIRE(rc.solver == SolverChoice::BlockJacobiCG);  // what the recorded hash was run with
  rc.solver = SolverChoice::Auto;
  {
    RunControl one_step = rc;
    one_step.steps = 1;
    const Simulation sim(scene, one_step);
    CHECK(sim.solver_kind() == SolverKind::BlockJacobiCG);  // inertia 2 m / dt^2 >> p
  }
  CHECK(run_hash(scene, rc, 2000, 2) == 0xae5e9c0edf686e20ull);
}

// paper-complex's 36 blocks run the step's block loops on one thread (fewer than
// kParallelMinBlocks, util/parallel.h): a scene with more blocks and contacts than the loops'
// thresholds runs every loop of the step on the threads, and must give the same bits.
TEST_CASE("determinism: 144 colliding cubes give the same state on 1, 2 and 4 threads (every step loop parallel)",
          "[determinism][sim][threads]") {
  Scene s = dda::testing::table1_scene(30);
  s.terrain = dda::testing::make_terrain(28, 28, 1.0, -14, -14, [](double, double) { return 0.0; });
  for (int k = 0; k < 144; ++k) {
    Block b;
    b.name = "cube" + std::to_string(k);
    b.material = 0;
    const double x = -12 + 1.05 * (k % 12), y = -12 + 1.05 * (k / 12);
    b.shape = dda::testing::box(Vec3(x, y, 0.001), Vec3(x + 1, y + 1, 1.001));
    b.velocity = Vec3(k % 2 ? -1.0 : 1.0, (k / 12) % 2 ? -0.5 : 0.5, 0);  // neighbours run into each other
    s.blocks.push_back(b);
  }
  RunControl rc;
  rc.time_step = 5e-4;
  rc.steps = 150;
  rc.gravity = Vec3(0, 0, -9.8);
  rc.solver = SolverChoice::BlockJacobiCG;
  auto run = [&](int threads) {
    rc.threads = threads;
    Simulation sim(s, rc);
    REQUIRE(sim.threads() == threads);
    while (!sim.finished()) sim.step();
    long block_pairs = 0;
    for (const ContactRecord& c : sim.contacts()) block_pairs += c.geom.block_j >= 0;
    CHECK(sim.contacts().size() >= static_cast<size_t>(kParallelMinContacts));
    CHECK(block_pairs > 0);  // the system has off-diagonal blocks (CG products, off-diagonal runs)
    return state_hash(sim);
  };
  const std::uint64_t one = run(1);
  INFO("1 thread: hash " << hex(one));
  CHECK(run(2) == one);
  CHECK(run(4) == one);
}
