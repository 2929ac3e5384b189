// [tools][hostile] No tool writes over one of its inputs; temporaries go on SIGINT/SIGTERM and
// stale ones of dead processes are removed; dda-post leaves no partial folder (issue 11 items
// 3, 6, 10, 2).
#include <catch2/catch.hpp>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "io/results_reader.h"
#include "util/atomic_file.h"
#include "../tool_test_util.h"

namespace fs = std::filesystem;

namespace {

using Run = dda_test::ToolRun;

Run tool(const std::string& name, const std::string& args, const fs::path& dir) {
  return dda_test::run_tool_binary(name, args, dir);
}

std::string content(const fs::path& p) { return dda_test::file_content(p); }

fs::path temp_dir(const std::string& tag) { return dda_test::scratch_dir("hostile_tools_" + tag); }

// A pid with no process (for a stale temporary).
long dead_pid() {
  for (long p = 4000000; p > 1000; --p)
    if (::kill(static_cast<pid_t>(p), 0) == -1 && errno == ESRCH) return p;
  return 0;
}

}  // namespace

TEST_CASE("no tool writes over its input", "[tools][hostile]") {
  const fs::path d = temp_dir("overwrite");
  const std::string src = std::string(DDA_SOURCE_DIR) + "/samples/paper-simple/";
  fs::copy_file(src + "dem.asc", d / "dem.asc");
  fs::copy_file(src + "run.ctl", d / "run.ctl");
  const std::string dem = content(d / "dem.asc");

  Run r = tool("asc2obj", (d / "dem.asc").string() + " " + (d / "dem.asc").string() + " -q", d);
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("output is the input file") != std::string::npos);
  CHECK(content(d / "dem.asc") == dem);
  r = tool("asc2obj", (d / "dem.asc").string() + " " + (d / "." / "dem.asc").string() + " -q", d);
  CHECK(r.exit_code == 1);  // the same file by another name
  CHECK(content(d / "dem.asc") == dem);

  REQUIRE(tool("asc2obj", (d / "dem.asc").string() + " " + (d / "t.obj").string() + " -q", d).exit_code == 0);
  const std::string obj = content(d / "t.obj");
  r = tool("obj2blk", (d / "t.obj").string() + " -o " + (d / "t.obj").string(), d);
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("obj2blk: error: " + (d / "t.obj").string() + ": output is the input file") == 0);
  CHECK(content(d / "t.obj") == obj);
  r = tool("obj2blk", (d / "t.obj").string() + " -o " + (d / "t.obj.grid.json").string(), d);
  CHECK(r.exit_code == 1);  // the sidecar it reads is an input too

  REQUIRE(tool("obj2blk", (d / "t.obj").string() + " --blocks " + src + "blocks.obj -o " + (d / "s.blk").string(), d)
              .exit_code == 0);
  const std::string blk = content(d / "s.blk");
  r = tool("dda-run", (d / "s.blk").string() + " " + (d / "run.ctl").string() + " -q -o " + (d / "s.blk").string(), d);
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("output is the input file") != std::string::npos);
  CHECK(content(d / "s.blk") == blk);
  r = tool("cutblocks", (d / "s.blk").string() + " -o " + (d / "s.blk").string() + " --source 0 0 1 1 --depth 1", d);
  CHECK(r.exit_code == 1);
  CHECK(content(d / "s.blk") == blk);
  fs::remove_all(d);
}

TEST_CASE("stale temporaries of dead processes are removed by the next run on that path", "[tools][hostile]") {
  const fs::path d = temp_dir("stale");
  const long pid = dead_pid();
  REQUIRE(pid > 0);
  const fs::path stale = d / ("t.obj.tmp." + std::to_string(pid));
  const fs::path mine_alive = d / ("t.obj.tmp." + std::to_string(::getpid()));  // a live process: kept
  std::ofstream(stale) << "left by a SIGKILL";
  std::ofstream(mine_alive) << "in use";
  const std::string src = std::string(DDA_SOURCE_DIR) + "/samples/paper-simple/";
  REQUIRE(tool("asc2obj", src + "dem.asc " + (d / "t.obj").string() + " -q", d).exit_code == 0);
  CHECK_FALSE(fs::exists(stale));
  CHECK(fs::exists(mine_alive));
  CHECK(fs::exists(d / "t.obj"));
  fs::remove_all(d);
}

TEST_CASE("SIGTERM and SIGINT remove the temporaries of AtomicOutput", "[tools][hostile]") {
  const fs::path d = temp_dir("signal");
  for (int sig : {SIGTERM, SIGINT}) {
    const fs::path out = d / "out.txt";
    int pipefd[2];
    REQUIRE(::pipe(pipefd) == 0);
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      dda::install_temporary_cleanup();
      dda::AtomicOutput o(out.string());
      o.stream() << "half written" << std::flush;
      char c = 1;
      if (::write(pipefd[1], &c, 1) != 1) _exit(9);
      ::pause();
      _exit(0);
    }
    char c = 0;
    REQUIRE(::read(pipefd[0], &c, 1) == 1);
    CHECK(fs::exists(d / ("out.txt.tmp." + std::to_string(child))));
    ::kill(child, sig);
    int st = 0;
    ::waitpid(child, &st, 0);
    ::close(pipefd[0]);
    ::close(pipefd[1]);
    CHECK(WIFSIGNALED(st));
    CHECK(WTERMSIG(st) == sig);
    CHECK_FALSE(fs::exists(d / ("out.txt.tmp." + std::to_string(child))));
    CHECK_FALSE(fs::exists(out));
  }
  fs::remove_all(d);
}

TEST_CASE("dda-post on a corrupt results file: file:line, exit 1, no output folder", "[tools][hostile]") {
  const fs::path d = temp_dir("post");
  std::ofstream(d / "bad.ddr")
      << R"({"type":"header","format":"dda-results","version":1,"origin":[0,0,0],"blocks":[{"name":"a","material":0,)"
      << R"("volume":1,"mass":1,"centroid":[0,0,0],"vertices":[[0,0,0],[1,0,0],[0,1,0],[0,0,1]],)"
      << R"("faces":[[0,2,1],[0,1,3],[0,3,2],[1,2,-5]]}],"terrain":null,"settings":{"contact_tolerance":0.1}})" << "\n";
  const Run r = tool("dda-post", (d / "bad.ddr").string() + " -o " + (d / "out").string() + " -q", d);
  CHECK(r.exit_code == 1);
  CHECK(r.err.find((d / "bad.ddr").string() + ":1: blocks[0].faces[3][2]") != std::string::npos);
  CHECK_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

TEST_CASE("dda-run: a numerical breakdown is an internal error (exit 3) and the results say failed", "[tools][hostile]") {
  const fs::path d = temp_dir("breakdown");
  const std::string src = std::string(DDA_SOURCE_DIR) + "/samples/paper-simple/";
  REQUIRE(tool("asc2obj", src + "dem.asc " + (d / "t.obj").string() + " -q", d).exit_code == 0);
  REQUIRE(tool("obj2blk", (d / "t.obj").string() + " --blocks " + src + "blocks.obj -o " + (d / "s.blk").string(), d)
              .exit_code == 0);
  // A cube pushed by a point load of 1e300 N (the BLK reader refuses absurd initial velocities,
  // and the run control's ranges refuse a time step the scene cannot run, so the breakdown comes
  // from the load): its first step moves it ~1e290 m, the second meets numbers that are not finite.
  std::string blk = content(d / "s.blk");
  const size_t cube = blk.find("block cube\n  material default\n  vertices 8\n    ");
  REQUIRE(cube != std::string::npos);
  const size_t first_vertex = cube + std::string("block cube\n  material default\n  vertices 8\n    ").size();
  blk += "load_point cube " + blk.substr(first_vertex, blk.find('\n', first_vertex) - first_vertex) + " 1e300 0 0\n";
  std::ofstream(d / "s.blk") << blk;
  std::ofstream(d / "r.ctl") << "time_step 1e-3\nsteps 4\noff_terrain continue\nsettle off\n";
  std::ofstream(d / "old.ddr") << "an earlier run\n";
  const Run r = tool("dda-run", (d / "s.blk").string() + " " + (d / "r.ctl").string() + " -q -o " + (d / "old.ddr").string(), d);
  CHECK(r.exit_code == 3);
  CHECK(r.err.find("dda-run: internal error: numerical breakdown in step 2") != std::string::npos);
  CHECK(r.err.find("is not a finite number") != std::string::npos);
  const dda::Results res = dda::read_results((d / "old.ddr").string());
  CHECK(res.complete);
  CHECK(res.status.find("failed: numerical breakdown in step 2") == 0);
  fs::remove_all(d);
}
