// [tools][warnings] dda-run tells its user: warnings on stderr and in the results file, and
// --strict makes the first one fatal (exit 1, the results say why).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "io/blk.h"
#include "io/results_reader.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;
namespace fs = std::filesystem;

namespace {

struct Run {
  int exit_code = -1;
  std::string err;
};

Run dda_run(const fs::path& blk, const fs::path& ctl, const fs::path& out, const std::string& extra) {
  const fs::path err = out.string() + ".err";
  const std::string cmd = std::string(DDA_BIN_DIR) + "/dda-run " + blk.string() + " " + ctl.string() + " -o " +
                          out.string() + " -q " + extra + " 2> " + err.string();
  const int st = std::system(cmd.c_str());
  Run r;
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

}  // namespace

TEST_CASE("dda-run prints each warning, records it in the results, and --strict stops at the first", "[tools][warnings]") {
  const fs::path dir = fs::temp_directory_path() / ("dda_run_warn_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Scene s = table1_scene(10);
  s.terrain = make_terrain(8, 4, 0.5, 0, 0, [](double x, double) { return -0.5 * x; });
  s.blocks.push_back({"cube", 0, box(Vec3(1, 0.5, 0), Vec3(2, 1.5, 1))});  // 0.5 m above the slope
  write_blk_file(s, (dir / "s.blk").string());
  std::ofstream(dir / "r.ctl") << "time_step 0.05\nend_time 0.5\n";  // far too long for its contacts

  const Run a = dda_run(dir / "s.blk", dir / "r.ctl", dir / "a.ddr", "");
  CHECK(a.exit_code == 0);
  CHECK(a.err.find("dda-run: warning: time_step 0.05 s is longer than a quarter of the contact period") !=
        std::string::npos);
  const Results ra = read_results((dir / "a.ddr").string());
  REQUIRE_FALSE(ra.warnings.empty());
  CHECK(ra.warnings[0].code == "time_step");
  CHECK(ra.status == "complete");

  const Run b = dda_run(dir / "s.blk", dir / "r.ctl", dir / "b.ddr", "--strict");
  CHECK(b.exit_code == 1);
  CHECK(b.err.find("--strict") != std::string::npos);
  const Results rb = read_results((dir / "b.ddr").string());
  CHECK(rb.status.rfind("failed: --strict: time_step", 0) == 0);
  CHECK(rb.steps.empty());  // it stopped before the first step
  fs::remove_all(dir);
}
