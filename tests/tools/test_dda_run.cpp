// [sim] the dda-run binary: a good run writes a complete, readable results file; bad input
// exits 1 with a one-line error and writes no results file.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "io/blk.h"
#include "io/results_reader.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("dda_sim_run_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

struct RunResult {
  int exit_code = -1;
  std::string err;
};

RunResult dda_run(const fs::path& blk, const std::string& ctl_text, const fs::path& out, const std::string& extra = "-q") {
  const fs::path ctl = out.string() + ".ctl", err = out.string() + ".err";
  std::ofstream(ctl) << ctl_text;
  const std::string cmd = std::string(DDA_BIN_DIR) + "/dda-run " + blk.string() + " " + ctl.string() + " -o " +
                          out.string() + " " + extra + " 2> " + err.string();
  const int st = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

Scene good_scene() {
  Scene s = table1_scene(20);
  s.terrain = make_terrain(4, 4, 0.5, 0, 0, [](double, double) { return 0.0; });
  s.blocks.push_back({"cube", 0, box(Vec3(0.5, 0.5, 0.0), Vec3(1.5, 1.5, 1.0))});
  return s;
}

const char* kGoodControl = "time_step 5e-4\nsteps 40\noutput_interval 10\n";

}  // namespace

TEST_CASE("dda-run: a good run writes a complete results file, quiet stderr", "[sim]") {
  const fs::path d = temp_dir();
  write_blk_file(good_scene(), (d / "good.blk").string());
  const fs::path out = d / "good.ddr";
  const RunResult r = dda_run(d / "good.blk", kGoodControl, out);
  CHECK(r.exit_code == 0);
  CHECK(r.err.empty());
  REQUIRE(fs::exists(out));
  const Results res = read_results(out.string());
  CHECK(res.complete);
  CHECK(res.status == "complete");
  CHECK(res.blocks.size() == 1);
  CHECK(res.steps.size() == 40);
  CHECK(res.frames.size() == 5);  // steps 0, 10, 20, 30, 40
  CHECK(res.frames.back().has_vertices());
  CHECK(res.frames.back().blocks[0].centroid.z() == Approx(0.5).margin(1e-4));  // resting cube
  CHECK(res.frames.back().time == Approx(0.02));
  fs::remove_all(d);
}

namespace {
struct Bad {
  const char* name;
  std::function<void(Scene&)> edit;
  std::string control;
  const char* expect;  // part of the message
};

void check_bad_inputs(const std::vector<Bad>& bad) {
  const fs::path d = temp_dir();
  for (const Bad& b : bad) {
    Scene s = good_scene();
    b.edit(s);
    const fs::path blk = d / "bad.blk", out = d / "bad.ddr";
    fs::remove(out);
    {
      std::ofstream f(blk);
      write_blk(s, f);
    }
    const RunResult r = dda_run(blk, b.control, out);
    CAPTURE(b.name, r.err);
    CHECK(r.exit_code == 1);
    CHECK(!fs::exists(out));
    CHECK(r.err.find(b.expect) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);  // one line
  }
  fs::remove_all(d);
}
}  // namespace

TEST_CASE("dda-run: bad material and contact values exit 1, no results file", "[sim]") {
  check_bad_inputs({
      {"zero density", [](Scene& s) { s.materials[0].density = 0; }, kGoodControl, "density"},
      {"negative E", [](Scene& s) { s.materials[0].youngs_modulus = -1e9; }, kGoodControl, "modulus"},
      {"Poisson 0.5", [](Scene& s) { s.materials[0].poisson_ratio = 0.5; }, kGoodControl, "oisson"},
      {"Poisson -1", [](Scene& s) { s.materials[0].poisson_ratio = -1; }, kGoodControl, "oisson"},
      {"friction 90", [](Scene& s) { s.contact.friction_angle_deg = 90; }, kGoodControl, "friction"},
      {"friction -1", [](Scene& s) { s.contact.friction_angle_deg = -1; }, kGoodControl, "friction"},
  });
}

TEST_CASE("dda-run: bad run control values exit 1, no results file", "[sim]") {
  check_bad_inputs({
      {"zero time step", [](Scene&) {}, "time_step 0\nsteps 10\n", "time_step"},
      {"negative time step", [](Scene&) {}, "time_step -1e-3\nsteps 10\n", "time_step"},
      {"zero steps", [](Scene&) {}, "time_step 1e-3\nsteps 0\n", "steps"},
      {"negative steps", [](Scene&) {}, "time_step 1e-3\nsteps -5\n", "steps"},
      {"unknown key", [](Scene&) {}, "time_step 1e-3\nstep 10\n", "unknown key"},
      // Ranges of what can run (issue 11 item 7): the time step against the scene's sqrt(m/p)
      // (the 2,000 kg cube on springs of 1e20 N/m: at most 0.045 s), the fewest steps of end_time.
      {"time step the scene cannot run", [](Scene&) {}, "steps 10\npenalty 1e20\ntime_step 1\n",
       "ctl:3: time_step 1 s cannot run on this scene: block cube (2000 kg) on contact springs of 1e+20 N/m"},
      {"time step the scene cannot run, as its limit says", [](Scene&) {}, "steps 10\npenalty 1e20\ntime_step 1\n",
       "time_step must be <= 0.0447214 s"},
      {"end time of more steps than can run", [](Scene&) {}, "time_step 1e-9\nend_time 100\n",
       "ctl:2: end_time 100 s takes at least 1e+11 steps"},
      {"checkpoint interval of no steps", [](Scene&) {}, "steps 10\ncheckpoint_interval 0\n",
       "ctl:2: checkpoint_interval must be in [1, 10000000000] steps"},
      {"checkpoint interval in an unknown unit", [](Scene&) {}, "steps 10\ncheckpoint_interval 2 min\n",
       "ctl:2: checkpoint_interval: the unit must be 'steps' or 's'"},
      {"checkpoint interval of 1e308 s", [](Scene&) {}, "steps 10\ncheckpoint_interval 1e308 s\n",
       "ctl:2: checkpoint_interval must be in (0, 100000000] s"},
  });
}

TEST_CASE("dda-run: overlapping, open or inverted blocks exit 1, no results file", "[sim]") {
  check_bad_inputs({
      {"overlapping blocks",
       [](Scene& s) { s.blocks.push_back({"second", 0, box(Vec3(1.2, 0.8, 0.3), Vec3(2.0, 1.8, 1.3))}); },
       kGoodControl, "cube and second overlap by 0.3"},
      {"block in the terrain", [](Scene& s) { for (Vec3& v : s.blocks[0].shape.vertices) v.z() -= 0.2; },
       kGoodControl, "terrain overlap by 0.2"},
      {"open block", [](Scene& s) { s.blocks[0].shape.faces.pop_back(); }, kGoodControl, "cube"},
      {"inverted block",
       [](Scene& s) { for (auto& f : s.blocks[0].shape.faces) std::reverse(f.begin(), f.end()); }, kGoodControl,
       "cube"},
  });
}

TEST_CASE("dda-run: --help and --version", "[sim]") {
  CHECK(std::system((std::string(DDA_BIN_DIR) + "/dda-run --help > /dev/null").c_str()) == 0);
  CHECK(std::system((std::string(DDA_BIN_DIR) + "/dda-run --version > /dev/null").c_str()) == 0);
  const int st = std::system((std::string(DDA_BIN_DIR) + "/dda-run 2> /dev/null").c_str());
  CHECK(WEXITSTATUS(st) == 2);
}
