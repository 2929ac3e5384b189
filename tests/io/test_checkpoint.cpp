// [checkpoint] A checkpoint written and read back gives a bit-identical state, and a Simulation
// resumed from it takes bit-identical steps to the uninterrupted one (the detector's Verlet list
// and the solver's preconditioner memory included). Damaged or foreign checkpoints are refused
// naming the element; one of another scene or run control is refused at binding.
#include <catch2/catch.hpp>

#include <cstring>

#include "run/checkpoint.h"
#include "io/run_control.h"
#include "sim/simulation.h"
#include "util/error.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

namespace {

// Two stacks of two 1 m cubes sliding towards each other on a flat OBT (friction 5 degrees): they
// meet after about 0.3 s, so the contacts change (terrain faces passed, block-block contacts).
Scene stacks_scene() {
  Scene s = table1_scene(5);
  s.terrain = make_terrain(10, 5, 1.0, 0, 0, [](double, double) { return 0.0; });
  s.blocks.push_back({"a0", 0, box(Vec3(2.0, 2.0, 0.0), Vec3(3.0, 3.0, 1.0))});
  s.blocks.push_back({"a1", 0, box(Vec3(2.0, 2.0, 1.0), Vec3(3.0, 3.0, 2.0))});
  s.blocks.push_back({"b0", 0, box(Vec3(3.5, 2.2, 0.0), Vec3(4.5, 3.2, 1.0))});
  s.blocks.push_back({"b1", 0, box(Vec3(3.5, 2.2, 1.0), Vec3(4.5, 3.2, 2.0))});
  for (int b : {0, 1}) s.blocks[static_cast<size_t>(b)].velocity = Vec3(1.5, 0, 0);
  for (int b : {2, 3}) s.blocks[static_cast<size_t>(b)].velocity = Vec3(-1.5, 0, 0);
  s.measured_points.push_back({1, Vec3(2.5, 2.5, 2.0)});
  return s;
}

Checkpoint checkpoint_of(const Simulation& sim, const Scene& scene, const RunControl& rc) {
  Checkpoint c;
  c.scene_file = "stacks.blk";
  c.control_file = "r.ctl";
  c.results_file = "r.ddr";
  c.scene_digest = 42;
  c.run_control = format_run_control(rc);
  c.results_header = "{\"type\":\"header\"}";
  c.progress.results_bytes = 1000;
  c.progress.frame = 3;
  c.progress.frames_with_vertices = 2;
  c.progress.warnings_reported = sim.warnings().size();
  c.state = sim.state();
  (void)scene;
  return c;
}

// The state's bytes with the stage wall times zeroed (they differ between two runs).
std::string state_bytes(Checkpoint c) {
  c.state.stage_times.detect = c.state.stage_times.match = c.state.stage_times.assemble = 0;
  c.state.stage_times.solve = c.state.stage_times.states = c.state.stage_times.update = 0;
  return checkpoint_bytes(c);
}

}  // namespace

TEST_CASE("checkpoint: written and read back, the state is bit-identical, and a resumed run steps identically",
          "[checkpoint]") {
  const Scene scene = stacks_scene();
  // deformable and rigid blocks (block_model; a rigid block's reduced preconditioner is made
  // again from the restored blocks, as the uninterrupted run made it)
  for (const char* solver : {"cg", "cholmod", "cg block_model rigid", "cholmod block_model rigid"}) {
    CAPTURE(solver);
    std::string text = std::string("time_step 2e-3\nsteps 400\nsolver ") + solver + "\n";
    text.replace(text.find(" block_model") == std::string::npos ? text.size() : text.find(" block_model"), 1, "\n");
    const RunControl rc = parse_run_control(text, "r.ctl");
    Simulation sim(scene, rc);
    for (int k = 0; k < 220; ++k) sim.step();  // past the collision
    REQUIRE(sim.contacts().size() > 8);
    bool block_pair = false;
    for (const ContactRecord& c : sim.contacts()) block_pair |= c.geom.block_j >= 0;
    REQUIRE(block_pair);
    const Checkpoint c = checkpoint_of(sim, scene, rc);
    REQUIRE_FALSE(c.state.detection_pose.empty());
    if (std::string(solver).rfind("cg", 0) == 0) REQUIRE(c.state.solver.valid);  // CG's preconditioner memory is in use
    const std::string bytes = checkpoint_bytes(c);
    Checkpoint back = parse_checkpoint(bytes, "t.ckpt");
    bind_checkpoint(back, scene, 42, rc, "t.ckpt");
    CHECK(checkpoint_bytes(back) == bytes);  // every field, bit for bit
    // and some fields directly
    REQUIRE(back.state.blocks.size() == sim.blocks().size());
    for (size_t b = 0; b < sim.blocks().size(); ++b) {
      const BlockState &x = sim.blocks()[b], &y = back.state.blocks[b];
      CHECK(std::memcmp(x.velocity.data(), y.velocity.data(), sizeof(double) * 12) == 0);
      CHECK(std::memcmp(x.rotation.data(), y.rotation.data(), sizeof(double) * 9) == 0);
      CHECK(x.shape.faces == y.shape.faces);
    }
    REQUIRE(back.state.contacts.size() == sim.contacts().size());
    CHECK(std::memcmp(&back.state.contacts.back().history.shear, &sim.contacts().back().history.shear,
                      sizeof(Vec3)) == 0);
    // A run resumed from the read-back state continues bit-identically.
    Simulation resumed(scene, rc, back.state);
    for (int k = 0; k < 120; ++k) {
      const StepReport a = sim.step(), b = resumed.step();
      REQUIRE(a.dt == b.dt);
      REQUIRE(a.open_close == b.open_close);
    }
    CHECK(state_bytes(checkpoint_of(sim, scene, rc)) == state_bytes(checkpoint_of(resumed, scene, rc)));
  }
}

TEST_CASE("checkpoint: damaged, foreign or mismatched checkpoints are refused naming what is wrong", "[checkpoint]") {
  const Scene scene = stacks_scene();
  const RunControl rc = parse_run_control("time_step 2e-3\nsteps 400\n", "r.ctl");
  Simulation sim(scene, rc);
  for (int k = 0; k < 5; ++k) sim.step();
  const std::string bytes = checkpoint_bytes(checkpoint_of(sim, scene, rc));
  auto error_of = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(error_of([&] { parse_checkpoint("not a checkpoint at all", "x.ckpt"); }).find("x.ckpt: not a landslide-dda checkpoint") == 0);
  std::string v = bytes;
  v[8] = 9;  // version 9
  CHECK(error_of([&] { parse_checkpoint(v, "x.ckpt"); }).find("x.ckpt: checkpoint version 9") == 0);
  CHECK(error_of([&] { parse_checkpoint(bytes.substr(0, bytes.size() / 2), "x.ckpt"); }).find("checksum mismatch") !=
        std::string::npos);
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  CHECK(error_of([&] { parse_checkpoint(flipped, "x.ckpt"); }).find("checksum mismatch") != std::string::npos);
  {
    // A count past the bytes present, with a checksum that matches: refused before allocating.
    Checkpoint c = checkpoint_of(sim, scene, rc);
    std::string b = checkpoint_bytes(c);
    const std::string header = c.results_header;
    const size_t at = b.find(header) - 8;  // the header string's length field
    const std::uint64_t huge = 1ull << 60;
    std::memcpy(&b[at], &huge, 8);
    b.resize(b.size() - 8);
    std::uint64_t h = 1469598103934665603ull;
    for (char ch : b) {
      h ^= static_cast<unsigned char>(ch);
      h *= 1099511628211ull;
    }
    b.append(reinterpret_cast<const char*>(&h), 8);
    const std::string e = error_of([&] { parse_checkpoint(b, "x.ckpt"); });
    CHECK(e.find("x.ckpt: run: results header: 1152921504606846976 claimed, more than the") == 0);
  }
  Checkpoint good = parse_checkpoint(bytes, "x.ckpt");
  Checkpoint c = good;
  CHECK(error_of([&] { bind_checkpoint(c, scene, 43, rc, "x.ckpt"); }).find("x.ckpt: the scene differs") == 0);
  c = good;
  const RunControl other = parse_run_control("time_step 1e-3\nsteps 400\n", "r.ctl");
  CHECK(error_of([&] { bind_checkpoint(c, scene, 42, other, "x.ckpt"); }).find("x.ckpt: the run control differs") == 0);
  c = good;
  Scene fewer = scene;
  fewer.blocks.pop_back();
  CHECK(error_of([&] { bind_checkpoint(c, fewer, 42, rc, "x.ckpt"); }).find("x.ckpt: blocks: 4 in the checkpoint, 3 in the scene") == 0);
  c = good;
  REQUIRE_FALSE(c.state.contacts.empty());
  c.state.contacts[0].geom.feature_j.a = 1 << 30;
  CHECK(error_of([&] { bind_checkpoint(c, scene, 42, rc, "x.ckpt"); }).find("x.ckpt: contact 0: feature (1073741824") == 0);
}
