// [run] dda::run (run/run.h) as a third-party program drives it: the summary, callbacks that see
// every step and every frame, the interrupt flag, --strict, a breakdown, and checkpoints on their
// schedule. The results it writes are read back with the results reader.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "run/checkpoint.h"
#include "io/results_reader.h"
#include "run/run.h"
#include "sim/contacts.h"
#include "../sim_fixtures.h"
#include "../tool_test_util.h"

using namespace dda;
using namespace dda::testing;
namespace fs = std::filesystem;

namespace {

// The 1 m cube of Table 1 resting on a flat OBT.
Scene cube_scene() {
  Scene s = table1_scene(20);
  s.terrain = make_terrain(4, 4, 0.5, 0, 0, [](double, double) { return 0.0; });
  s.blocks.push_back({"cube", 0, box(Vec3(0.5, 0.5, 0.0), Vec3(1.5, 1.5, 1.0))});
  return s;
}

RunControl control(const std::string& text) { return parse_run_control(text, "r.ctl"); }

}  // namespace

TEST_CASE("run(): a program drives a run, and the callbacks see every step and every frame", "[run]") {
  const fs::path d = dda_test::scratch_dir("run_call");
  const Scene scene = cube_scene();
  const RunControl rc = control("time_step 5e-4\nsteps 40\noutput_interval 10\nvertices_every 2\n");
  std::vector<long> steps;
  std::vector<double> times;
  std::vector<long> frames;
  std::vector<bool> with_vertices;
  std::vector<double> cube_z;  // the cube's lowest vertex at each step, as an observer reads it
  RunCallbacks cb;
  cb.on_step = [&](const StepReport& r, const Simulation& sim) {
    steps.push_back(r.step);
    times.push_back(r.time);
    CHECK(r.dt > 0);
    CHECK(sim.steps_done() == r.step);
    double z = 1e300;
    for (const Vec3& v : sim.blocks()[0].shape.vertices) z = std::min(z, v.z());
    cube_z.push_back(z);
  };
  cb.on_frame = [&](long frame, bool verts, const Simulation&) {
    frames.push_back(frame);
    with_vertices.push_back(verts);
  };
  RunOptions opt;
  opt.scene_file = "cube.blk";
  opt.control_file = "r.ctl";
  RunSummary s;
  {
    ResultsWriter out((d / "r.ddr").string());
    s = run(scene, rc, out, opt, cb);
  }
  CHECK(s.outcome == RunOutcome::Complete);
  CHECK(s.status == "complete");
  CHECK(s.steps == 40);
  CHECK(s.time == Approx(0.02));
  CHECK(s.frames == 5);  // steps 0, 10, 20, 30, 40
  CHECK(s.frames_with_vertices == 3);  // frames 0, 2 and the last
  CHECK(s.checkpoints == 0);
  REQUIRE(steps.size() == 40);
  for (size_t k = 0; k < steps.size(); ++k) CHECK(steps[k] == static_cast<long>(k) + 1);
  for (size_t k = 1; k < times.size(); ++k) CHECK(times[k] > times[k - 1]);
  for (double z : cube_z) CHECK(z == Approx(0.0).margin(1e-3));  // the cube rests
  CHECK(frames == std::vector<long>{0, 1, 2, 3, 4});
  CHECK(with_vertices == std::vector<bool>{true, false, true, false, true});
  const Results res = read_results((d / "r.ddr").string());
  CHECK(res.status == "complete");
  CHECK(res.steps.size() == 40);
  CHECK(res.frames.size() == 5);
  CHECK(res.frames[2].has_vertices());
  CHECK_FALSE(res.frames[3].has_vertices());
  fs::remove_all(d);
}

TEST_CASE("run(): the interrupt flag stops after the current step with a last frame, status interrupted", "[run]") {
  const fs::path d = dda_test::scratch_dir("run_interrupt");
  const RunControl rc = control("time_step 5e-4\nsteps 40\noutput_interval 10\ncheckpoint_interval 4\n");
  std::atomic<bool> stop{false};
  RunCallbacks cb;
  cb.on_step = [&](const StepReport& r, const Simulation&) {
    if (r.step == 15) stop = true;
  };
  std::vector<long> checkpoint_steps;
  cb.on_checkpoint = [&](const std::string&, long step) { checkpoint_steps.push_back(step); };
  RunOptions opt;
  opt.interrupt = &stop;
  opt.checkpoint_file = (d / "r.ckpt").string();
  RunSummary s;
  {
    ResultsWriter out((d / "r.ddr").string());
    s = run(cube_scene(), rc, out, opt, cb);
  }
  CHECK(s.outcome == RunOutcome::Interrupted);
  CHECK(s.steps == 15);
  // every 4 steps, and one at the interruption, which a restart continues from
  CHECK(checkpoint_steps == std::vector<long>{4, 8, 12, 15});
  CHECK(s.checkpoints == 4);
  CHECK(s.checkpoint_bytes == fs::file_size(d / "r.ckpt"));
  const Results res = read_results((d / "r.ddr").string());
  CHECK(res.status == "interrupted");
  REQUIRE(res.frames.size() == 3);  // steps 0, 10 and the last, 15
  CHECK(res.frames.back().step == 15);
  CHECK(res.frames.back().has_vertices());
  const Checkpoint c = read_checkpoint((d / "r.ckpt").string());
  CHECK(c.state.steps == 15);
  CHECK(c.progress.frame == 2);  // the last frame is not the checkpoint's
  fs::remove_all(d);
}

TEST_CASE("run(): interrupted before the first step, nothing is published", "[run]") {
  const fs::path d = dda_test::scratch_dir("run_not_started");
  std::atomic<bool> stop{true};
  RunOptions opt;
  opt.interrupt = &stop;
  RunSummary s;
  {
    ResultsWriter out((d / "r.ddr").string());
    s = run(cube_scene(), control("steps 10\n"), out, opt);
  }
  CHECK(s.outcome == RunOutcome::NotStarted);
  CHECK(s.steps == 0);
  CHECK_FALSE(fs::exists(d / "r.ddr"));
  fs::remove_all(d);
}

TEST_CASE("run(): strict ends the run at the first warning", "[run]") {
  const fs::path d = dda_test::scratch_dir("run_strict");
  // dt 5e-3 s is longer than a quarter of the cube's contact period 2 pi sqrt(2000 / 1e9) = 8.9 ms
  RunOptions opt;
  opt.strict = true;
  std::vector<std::string> warned;
  RunCallbacks cb;
  cb.on_warning = [&](const RunWarning& w) { warned.push_back(w.code); };
  RunSummary s;
  {
    ResultsWriter out((d / "r.ddr").string());
    s = run(cube_scene(), control("time_step 5e-3\nsteps 10\n"), out, opt, cb);
  }
  CHECK(s.outcome == RunOutcome::Strict);
  CHECK(s.steps == 0);
  CHECK(s.status.rfind("failed: --strict: time_step", 0) == 0);
  CHECK(s.message.rfind("time_step 0.005 s", 0) == 0);
  CHECK(warned == std::vector<std::string>{"time_step"});
  const Results res = read_results((d / "r.ddr").string());
  CHECK(res.status == s.status);
  fs::remove_all(d);
}

TEST_CASE("run(): a failure in a step is a breakdown, and the results end failed, naming the step", "[run]") {
  const fs::path d = dda_test::scratch_dir("run_breakdown");
  const Scene scene = cube_scene();
  const RunControl rc = control("steps 10\nsettle off\n");
  const ContactHooks hooks = default_contact_hooks(scene, rc.max_displacement_ratio);
  int calls = 0;
  RunOptions opt;
  opt.finder = [&](const std::vector<Polyhedron>& shapes, const std::vector<double>& ctl,
                   std::vector<ContactGeometry>& out) {
    if (++calls == 4) throw std::runtime_error("the detector gave up");  // in step 4
    hooks.finder(shapes, ctl, out);
  };
  opt.matcher = hooks.matcher;
  RunSummary s;
  {
    ResultsWriter out((d / "r.ddr").string());
    s = run(scene, rc, out, opt);
  }
  CHECK(s.outcome == RunOutcome::Breakdown);
  CHECK(s.steps == 3);
  CHECK(s.message.rfind("numerical breakdown in step 4 (t = ", 0) == 0);
  CHECK(s.message.find("the detector gave up") != std::string::npos);
  const Results res = read_results((d / "r.ddr").string());
  CHECK(res.complete);
  CHECK(res.status == "failed: " + s.message);
  fs::remove_all(d);
}

TEST_CASE("run(): checkpoints every so many simulated seconds, and a complete run removes its checkpoint", "[run]") {
  const fs::path d = dda_test::scratch_dir("run_ckpt_time");
  const RunControl rc = control("time_step 5e-4\nend_time 0.02\ncheckpoint_interval 0.0051 s\n");
  CHECK(parse_run_control(format_run_control(rc), "f").checkpoint_time == rc.checkpoint_time);  // written back as read
  std::vector<double> at;
  RunCallbacks cb;
  Simulation const* seen = nullptr;
  cb.on_step = [&](const StepReport&, const Simulation& sim) { seen = &sim; };
  cb.on_checkpoint = [&](const std::string&, long) { at.push_back(seen ? seen->time() : 0); };
  RunOptions opt;
  opt.checkpoint_file = (d / "r.ckpt").string();
  RunSummary s;
  {
    ResultsWriter out((d / "r.ddr").string());
    s = run(cube_scene(), rc, out, opt, cb);
  }
  CHECK(s.outcome == RunOutcome::Complete);
  // at the first steps past 0.0051, 0.0102 and 0.0153 s (the on_step before each is the step's own)
  REQUIRE(at.size() == 3);
  for (size_t k = 0; k < at.size(); ++k) {
    CHECK(at[k] >= 0.0051 * double(k + 1) - 1e-12);
    CHECK(at[k] < 0.0051 * double(k + 1) + 5e-4);
  }
  CHECK(s.checkpoints == 3);
  CHECK_FALSE(fs::exists(d / "r.ckpt"));
  fs::remove_all(d);
}

TEST_CASE("run(): an output_time_interval far below the step gives a frame per step, not a hang", "[run]") {
  const fs::path d = dda_test::scratch_dir("run_tiny_interval");
  for (const char* interval : {"1e-300", "1e-12"}) {
    CAPTURE(interval);
    RunSummary s;
    {
      ResultsWriter out((d / "r.ddr").string());
      s = run(cube_scene(), control(std::string("time_step 5e-4\nsteps 5\noutput_time_interval ") + interval + "\n"), out,
              RunOptions{});
    }
    CHECK(s.outcome == RunOutcome::Complete);
    CHECK(s.frames == 6);  // frame 0 and one after each step
  }
  fs::remove_all(d);
}

TEST_CASE("run(): stop_at_rest ends the run once a sliding block has stopped (Coulomb friction: v0^2 / (2 g tan phi))",
          "[run]") {
  // A cube launched at 1 m/s on flat ground with phi = 20 deg decelerates at g tan(phi) = 3.57 m/s^2
  // and stops at t = v0 / (g tan phi) = 0.28 s; at rest for 0.2 s the run ends at about 0.48 s,
  // long before end_time 5 s, with a last frame and status "stopped: at rest".
  const fs::path d = dda_test::scratch_dir("run_rest");
  Scene scene = cube_scene();
  scene.blocks[0].velocity = Vec3(1, 0, 0);
  const RunControl rc = control("time_step 5e-4\nend_time 5\noutput_interval 200\nstop_at_rest 1e-3 0.2\n");
  RunOptions opt;
  opt.scene_file = "cube.blk";
  opt.control_file = "r.ctl";
  RunSummary s;
  {
    ResultsWriter out((d / "r.ddr").string());
    s = run(scene, rc, out, opt);
  }
  CHECK(s.outcome == RunOutcome::Stopped);
  CHECK(s.status.rfind("stopped: at rest", 0) == 0);
  const double t_stop = 1.0 / (9.81 * std::tan(20 * M_PI / 180));
  CHECK(s.time > t_stop + 0.2 - 0.05);
  CHECK(s.time < t_stop + 0.2 + 0.1);
  const Results r = read_results((d / "r.ddr").string());
  REQUIRE(!r.frames.empty());
  CHECK(r.frames.back().step == s.steps);  // the last step has its frame
  CHECK(r.frames.back().has_vertices());
  const double travel = r.frames.back().blocks[0].centroid.x() - 1.0;
  CHECK(travel == Approx(1.0 / (2 * 9.81 * std::tan(20 * M_PI / 180))).epsilon(0.05));  // 0.137 m
}
