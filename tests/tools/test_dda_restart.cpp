// [tools][restart] Checkpoint and restart through the dda-run binary (issue 11 item 12): the
// first 1,000 steps of samples/paper-complex run uninterrupted; the same run is killed with
// SIGKILL mid-run and restarted from its checkpoint, and interrupted with SIGINT and restarted:
// both results files are byte-identical to the uninterrupted one apart from the end line's
// wall_seconds and stage_seconds. A restart that does not fit its files is refused.
#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include "run/checkpoint.h"
#include "util/error.h"
#include "../tool_test_util.h"

namespace fs = std::filesystem;

namespace {

std::string content(const fs::path& p) { return dda_test::file_content(p); }

/// The site's BLK through the real pipeline stages (Makefile.pipeline), into the build tree.
fs::path paper_complex_blk() {
  const fs::path out = fs::path(DDA_BIN_DIR).parent_path() / "restart" / "paper-complex";
  const std::string cmd = "make -s -C " + std::string(DDA_SOURCE_DIR) +
                          " -f Makefile.pipeline SITE=samples/paper-complex BIN=" + DDA_BIN_DIR + " OUT=" + out.string() +
                          " " + (out / "site.blk").string() + " > /dev/null";
  REQUIRE(std::system(cmd.c_str()) == 0);
  return out / "site.blk";
}

/// dda-run with `args`, started in the background (stderr to `err`).
pid_t start_dda_run(const std::vector<std::string>& args, const fs::path& err) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string bin = std::string(DDA_BIN_DIR) + "/dda-run";
    std::vector<char*> argv{const_cast<char*>(bin.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (!std::freopen(err.c_str(), "w", stderr)) _exit(126);
    ::execv(bin.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

/// Waits until the checkpoint exists and the results file has grown past what it recorded (so
/// that a restart must cut lines off), or the run ended; true if the run is still going.
bool wait_past_checkpoint(pid_t pid, const fs::path& results, const fs::path& ckpt) {
  for (int k = 0; k < 60000; ++k) {  // at most 10 minutes
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) return false;
    std::error_code ec;
    if (fs::exists(ckpt, ec)) {
      try {
        const dda::Checkpoint c = dda::read_checkpoint(ckpt.string());
        if (fs::file_size(results, ec) > c.progress.results_bytes && !ec) return true;
      } catch (const dda::InputError&) {
        // between its rename and our read, a checkpoint is whole; retry on anything odd
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

int wait_exit(pid_t pid, int* signal_number) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  *signal_number = WIFSIGNALED(st) ? WTERMSIG(st) : 0;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

/// Results files equal line for line, the end line apart from wall_seconds and stage_seconds.
void check_same_results(const fs::path& a, const fs::path& b) {
  const std::vector<std::string> la = lines_of(content(a)), lb = lines_of(content(b));
  REQUIRE(la.size() == lb.size());
  REQUIRE(la.size() > 3);
  for (size_t k = 0; k + 1 < la.size(); ++k) {
    INFO("line " << k + 1);
    REQUIRE(la[k] == lb[k]);
  }
  nlohmann::json ea = nlohmann::json::parse(la.back()), eb = nlohmann::json::parse(lb.back());
  REQUIRE(ea["type"] == "end");
  CHECK(ea["status"] == "complete");
  for (const char* k : {"wall_seconds", "stage_seconds"}) {
    ea.erase(k);
    eb.erase(k);
  }
  CHECK(ea == eb);
}

}  // namespace

TEST_CASE("dda-run: a run killed with SIGKILL (or SIGINT) and restarted from its checkpoint gives the same results",
          "[tools][restart]") {
  const fs::path blk = paper_complex_blk();
  const fs::path d = dda_test::scratch_dir("restart");
  std::string ctl = content(std::string(DDA_SOURCE_DIR) + "/samples/paper-complex/run.ctl");
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"steps 132000", "steps 1000"},
                                 {"output_interval 500", "output_interval 100"}}) {
    const size_t at = ctl.find(from);
    REQUIRE(at != std::string::npos);
    ctl.replace(at, from.size(), to);
  }
  ctl += "checkpoint_interval 200\n";
  std::ofstream(d / "run.ctl") << ctl;
  const std::string scene = blk.string(), control = (d / "run.ctl").string();

  // the uninterrupted run (its checkpoints are written, and removed at the end)
  int sig = 0;
  REQUIRE(wait_exit(start_dda_run({scene, control, "-q", "-o", (d / "a.ddr").string()}, d / "a.err"), &sig) == 0);
  CHECK_FALSE(fs::exists(d / "a.ddr.ckpt"));

  // killed with SIGKILL mid-run, then restarted: the lines written after the checkpoint are cut
  const pid_t b = start_dda_run({scene, control, "-q", "-o", (d / "b.ddr").string()}, d / "b.err");
  REQUIRE(wait_past_checkpoint(b, d / "b.ddr", d / "b.ddr.ckpt"));
  ::kill(b, SIGKILL);
  CHECK(wait_exit(b, &sig) == -1);
  CHECK(sig == SIGKILL);
  const dda::Checkpoint kept = dda::read_checkpoint((d / "b.ddr.ckpt").string());
  CHECK(kept.state.steps > 0);
  CHECK(kept.state.steps < 1000);
  CHECK(content(d / "b.ddr").find("\"type\":\"end\"") == std::string::npos);
  CHECK(fs::file_size(d / "b.ddr") > kept.progress.results_bytes);
  REQUIRE(wait_exit(start_dda_run({"--restart", (d / "b.ddr.ckpt").string(), "-q"}, d / "b2.err"), &sig) == 0);
  INFO(content(d / "b2.err"));
  check_same_results(d / "a.ddr", d / "b.ddr");
  CHECK_FALSE(fs::exists(d / "b.ddr.ckpt"));

  // interrupted with SIGINT: status interrupted, a checkpoint at the interruption, restarted
  const pid_t c = start_dda_run({scene, control, "-q", "-o", (d / "c.ddr").string()}, d / "c.err");
  REQUIRE(wait_past_checkpoint(c, d / "c.ddr", d / "c.ddr.ckpt"));
  ::kill(c, SIGINT);
  CHECK(wait_exit(c, &sig) == 1);
  CHECK(content(d / "c.err").find("interrupted at step") != std::string::npos);
  CHECK(content(d / "c.err").find("continue with dda-run --restart " + (d / "c.ddr.ckpt").string()) != std::string::npos);
  CHECK(content(d / "c.ddr").find("\"status\":\"interrupted\"") != std::string::npos);
  REQUIRE(wait_exit(start_dda_run({"--restart", (d / "c.ddr.ckpt").string(), "-q"}, d / "c2.err"), &sig) == 0);
  check_same_results(d / "a.ddr", d / "c.ddr");
  fs::remove_all(d);
}

TEST_CASE("dda-run --restart refuses a checkpoint that does not fit its files, naming them", "[tools][restart]") {
  const fs::path d = dda_test::scratch_dir("restart_refused");
  const std::string src = std::string(DDA_SOURCE_DIR) + "/samples/paper-simple/";
  REQUIRE(dda_test::run_tool_binary("asc2obj", src + "dem.asc " + (d / "t.obj").string() + " -q", d).exit_code == 0);
  REQUIRE(dda_test::run_tool_binary("obj2blk", (d / "t.obj").string() + " --blocks " + src + "blocks.obj -o " +
                                                   (d / "s.blk").string(), d).exit_code == 0);
  std::ofstream(d / "r.ctl") << "time_step 5e-4\nsteps 40000\ncheckpoint_interval 100\n";
  const std::string s = (d / "s.blk").string(), r = (d / "r.ctl").string(), out = (d / "r.ddr").string();
  // A run that --strict ends at its first warning (the energy check at t = 0.86 s) keeps its
  // checkpoints (a complete one would delete them): a checkpoint to restart from, with no race
  // between a kill and the end of a short run.
  REQUIRE(dda_test::run_tool_binary("dda-run", s + " " + r + " -q --strict -o " + out, d).exit_code == 1);
  REQUIRE(fs::exists(out + ".ckpt"));
  const std::string ckpt = out + ".ckpt";
  auto restart = [&](const std::string& args) { return dda_test::run_tool_binary("dda-run", "--restart " + ckpt + " -q " + args, d); };

  std::ofstream(d / "other.ctl") << "time_step 4e-4\nsteps 40000\ncheckpoint_interval 100\n";
  dda_test::ToolRun t = restart(s + " " + (d / "other.ctl").string());
  CHECK(t.exit_code == 1);
  CHECK(t.err.find(ckpt + ": the run control differs from the one the run started with") != std::string::npos);

  fs::copy_file(d / "s.blk", d / "s2.blk");
  std::ofstream(d / "s2.blk", std::ios::app) << "# edited\n";
  t = restart((d / "s2.blk").string() + " " + r);
  CHECK(t.exit_code == 1);
  CHECK(t.err.find(ckpt + ": the scene differs from the one the run started with") != std::string::npos);

  fs::copy_file(out, d / "copy.ddr");
  std::string other = content(d / "copy.ddr");
  other[10] = other[10] == 'x' ? 'y' : 'x';  // in the header
  std::ofstream(d / "copy.ddr", std::ios::binary | std::ios::trunc) << other;
  t = restart("-o " + (d / "copy.ddr").string());
  CHECK(t.exit_code == 1);
  CHECK(t.err.find("copy.ddr: its header is not that of the run of checkpoint") != std::string::npos);
  std::ofstream(d / "copy.ddr", std::ios::binary | std::ios::trunc) << content(out).substr(0, 100);
  t = restart("-o " + (d / "copy.ddr").string());
  CHECK(t.exit_code == 1);
  CHECK(t.err.find("copy.ddr: 100 bytes, shorter than the") != std::string::npos);

  const std::string good = content(ckpt);
  std::ofstream(ckpt, std::ios::binary | std::ios::trunc) << good.substr(0, good.size() - 100);
  t = restart("");
  CHECK(t.exit_code == 1);
  CHECK(t.err.find(ckpt + ": checksum mismatch") != std::string::npos);
  std::ofstream(ckpt, std::ios::binary | std::ios::trunc) << good;

  t = dda_test::run_tool_binary("dda-run", "-q", d);
  CHECK(t.exit_code == 2);  // neither scene and control nor --restart
  // the checkpoint as it is continues the run
  t = restart("");
  CHECK(t.exit_code == 0);
  // to its end: complete, or stopped where the cube slides off the terrain (off_terrain stop)
  const std::string done = content(out);
  CHECK((done.find("\"status\":\"complete\"") != std::string::npos ||
         done.find("\"status\":\"stopped: ") != std::string::npos));
  fs::remove_all(d);
}
