// [run][ground_motion] A run with run control ground_motion (docs/ground-motion.md): frames carry
// the ground's motion and the work account, dda-post's summary makes motion absolute, and a run
// interrupted at a checkpoint and continued from it is byte-identical to the uninterrupted one.
#include <catch2/catch.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/results_reader.h"
#include "post/post_process.h"
#include "run/checkpoint.h"
#include "run/run.h"
#include "../sim_fixtures.h"
#include "../tool_test_util.h"

namespace fs = std::filesystem;
using dda::testing::kPi;
using namespace dda;

namespace {

// Table 1's 1 m cube on a flat OBT of 8 x 8 cells of 0.5 m, phi 20 deg (tan(phi) g = 3.6 m/s^2),
// shaken at 1.2 g horizontally.
Scene cube_scene() {
  Scene s = dda::testing::table1_scene(20);
  s.terrain = dda::testing::make_terrain(8, 8, 0.5, 0, 0, [](double, double) { return 0.0; });
  Block cube{"cube", 0, dda::testing::box(Vec3(1.5, 1.5, 0.0), Vec3(2.5, 2.5, 1.0))};
  s.blocks.push_back(cube);
  return s;
}

void write_record(const fs::path& p) {
  std::ofstream f(p);
  f << "t,ax,ay,az\n";
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.002 * k;
    f << t << "," << 1.2 * std::sin(2 * kPi * t / 0.1) << "," << 0.3 * std::sin(2 * kPi * t / 0.07) << ",0\n";
  }
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

}  // namespace

TEST_CASE("run(): with ground motion, frames give the ground's motion; a restart from a checkpoint is byte-identical",
          "[run][ground_motion]") {
  // Facts: absolute = relative + ground (the frame's ground line); the ground's motion is a
  // function of time and its work account is in the checkpoint, so the continued run repeats
  // the uninterrupted one bit for bit.
  const fs::path d = dda_test::scratch_dir("ground_motion_run");
  write_record(d / "shake.csv");
  const RunControl rc = parse_run_control(
      "time_step 5e-4\nsteps 300\noutput_interval 20\ncheckpoint_interval 50\nground_motion shake.csv units g\n",
      (d / "run.ctl").string());
  const Scene scene = cube_scene();
  {
    ResultsWriter out((d / "a.ddr").string());
    REQUIRE(run(scene, rc, out, RunOptions{}).outcome == RunOutcome::Complete);
  }
  // interrupted after step 123 (a checkpoint there), then continued
  std::atomic<bool> stop{false};
  RunCallbacks cb;
  cb.on_step = [&](const StepReport& r, const Simulation&) {
    if (r.step == 123) stop = true;
  };
  RunOptions opt;
  opt.interrupt = &stop;
  opt.checkpoint_file = (d / "b.ckpt").string();
  {
    ResultsWriter out((d / "b.ddr").string());
    REQUIRE(run(scene, rc, out, opt, cb).outcome == RunOutcome::Interrupted);
  }
  Checkpoint c = read_checkpoint((d / "b.ckpt").string());
  CHECK(c.state.steps == 123);
  CHECK(c.state.ground_work != 0);
  bind_checkpoint(c, scene, 0, rc, "b.ckpt");
  check_results_for_resume(c, (d / "b.ddr").string(), "b.ckpt");
  {
    ResultsWriter out((d / "b.ddr").string(), c.progress.results_bytes);
    RunOptions again;
    again.resume = &c;
    again.checkpoint_file = (d / "b.ckpt").string();
    REQUIRE(run(scene, rc, out, again).outcome == RunOutcome::Complete);
  }
  const std::vector<std::string> la = lines_of(dda_test::file_content(d / "a.ddr")),
                                 lb = lines_of(dda_test::file_content(d / "b.ddr"));
  REQUIRE(la.size() == lb.size());
  for (size_t k = 0; k + 1 < la.size(); ++k) {
    INFO("line " << k + 1);
    REQUIRE(la[k] == lb[k]);
  }
  // the frames: the ground's motion at the frame's time, and the work account in the energy
  const Results res = read_results((d / "a.ddr").string());
  REQUIRE(res.frames.size() == 16);
  const std::vector<GroundMotionRecord>& g = rc.ground_motion;
  for (const ResultsFrame& f : res.frames) {
    REQUIRE(f.has_ground);
    const GroundState s = ground_state(g, f.time);
    CHECK(f.ground.displacement == s.displacement);
    CHECK(f.ground.velocity == s.velocity);
    CHECK(f.ground.acceleration == s.acceleration);
  }
  CHECK(res.frames.back().energy.ground_input != 0);
  // the block slid (1.2 g against tan 20 = 0.36): its relative motion is far from the ground's
  const Vec3 rel = res.frames.back().blocks[0].centroid - res.blocks[0].centroid;
  CHECK(rel.norm() > 1e-3);
  CHECK(res.run_control.find("ground_motion shake.csv units g scale 1 start 0  # csv, 101 samples") !=
        std::string::npos);
  // dda-post's summary: absolute = relative + the ground's, at the last frame
  PostOptions po;
  po.results = (d / "a.ddr").string();
  po.outdir = (d / "post").string();
  po.vtk = po.png = false;
  post_process(po);
  const nlohmann::json s = nlohmann::json::parse(dda_test::file_content(d / "post" / "summary.json"));
  const Vec3 ug = res.frames.back().ground.displacement;
  const nlohmann::json& b = s["blocks"][0];
  for (int k = 0; k < 3; ++k) CHECK(b["absolute_final_displacement"][k].get<double>() == Approx(rel[k] + ug[k]));
  CHECK(b["absolute_max_speed"].get<double>() > 0);
  CHECK(s["overall"]["ground_motion"]["final_displacement"][0].get<double>() == Approx(ug.x()));
  CHECK(s["overall"]["energy_balance"]["ground_input"].get<double>() == Approx(res.frames.back().energy.ground_input));
  fs::remove_all(d);
}

TEST_CASE("run(): stop_at_rest waits for the ground motion to end before it stops a run", "[run][ground_motion]") {
  // Fact: a landslide at rest before the earthquake is not done: the shaking may move it again.
  // The cube slides to a stop at 1 m/s / (g tan 20) = 0.28 s; the record shakes it at 1.2 g from
  // t = 0.6 to 0.8 s, and the run ends at rest after that, not at 0.33 s.
  const fs::path d = dda_test::scratch_dir("ground_motion_rest");
  write_record(d / "shake.csv");
  Scene scene = cube_scene();
  scene.blocks[0].velocity = Vec3(1, 0, 0);
  const RunControl rc = parse_run_control(
      "time_step 5e-4\nend_time 3\nstop_at_rest 1e-3 0.05\nground_motion shake.csv units g start 0.6\n",
      (d / "run.ctl").string());
  RunSummary s;
  {
    ResultsWriter out((d / "a.ddr").string());
    s = run(scene, rc, out, RunOptions{});
  }
  CHECK(s.status.rfind("stopped: at rest", 0) == 0);
  CHECK(s.time > 0.85);
  CHECK(s.time < 2.0);
  fs::remove_all(d);
}

TEST_CASE("run(): without ground motion the results have no ground line and no ground_input", "[run][ground_motion]") {
  // Fact: a run without the key writes what it wrote before the key existed.
  const fs::path d = dda_test::scratch_dir("ground_motion_none");
  const RunControl rc = parse_run_control("time_step 5e-4\nsteps 20\n", (d / "run.ctl").string());
  {
    ResultsWriter out((d / "a.ddr").string());
    REQUIRE(run(cube_scene(), rc, out, RunOptions{}).outcome == RunOutcome::Complete);
  }
  const std::string text = dda_test::file_content(d / "a.ddr");
  CHECK(text.find("\"ground\"") == std::string::npos);
  CHECK(text.find("ground_input") == std::string::npos);
  CHECK(text.find("ground_motion") == std::string::npos);
  fs::remove_all(d);
}
