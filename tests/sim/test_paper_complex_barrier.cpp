// [slow][barrier] paper-complex with a barrier across its path (samples/paper-complex-barrier):
// the pipeline's site.blk, the obstacles tool, dda-run and dda-post; the barrier's loads. About
// five minutes in Release.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "io/results_reader.h"

using namespace dda;
namespace fs = std::filesystem;

TEST_CASE("paper-complex with a barrier across its path: the barrier stops the mass and takes its loads",
          "[slow][barrier]") {
  const fs::path out = fs::path(DDA_BIN_DIR).parent_path() / "validation" / "paper-complex-barrier-test";
  fs::remove_all(out);
  fs::create_directories(out);
  const std::string src = DDA_SOURCE_DIR, bin = DDA_BIN_DIR, log = " >> " + (out / "log.txt").string() + " 2>&1";
  REQUIRE(std::system(("make -s -C " + src + " -f Makefile.pipeline SITE=samples/paper-complex BIN=" + bin + " OUT=" +
                       out.string() + " " + (out / "site.blk").string() + log).c_str()) == 0);
  REQUIRE(std::system((bin + "/obstacles " + (out / "site.blk").string() + " --vector " + src +
                       "/samples/paper-complex-barrier/barrier.geojson --height 10 --width 3 --material concrete "
                       "--material-values 2400,3e10,0.2 --name-prefix barrier -o " + (out / "barrier.blk").string() + log)
                          .c_str()) == 0);
  REQUIRE(std::system((bin + "/dda-run " + (out / "barrier.blk").string() + " " + src +
                       "/samples/paper-complex-barrier/run.ctl -q -o " + (out / "results.ddr").string() + log)
                          .c_str()) == 0);
  REQUIRE(std::system((bin + "/dda-post " + (out / "results.ddr").string() + " --scene " + (out / "barrier.blk").string() +
                       " --no-vtk -q -o " + (out / "post").string() + log)
                          .c_str()) == 0);
  const Results r = read_results((out / "results.ddr").string());
  REQUIRE(r.complete);
  REQUIRE(r.obstacles.size() == 3);
  REQUIRE(r.has_obstacle_loads);
  long forced = 0;
  for (const ResultsStep& s : r.steps) forced += s.forced ? 1 : 0;
  CHECK(forced == 0);
  // The mass strikes the barrier and stays behind it (measured: 34 of the 36 block centroids end
  // behind the wall, two go over it).
  size_t struck = 0;
  Vec3 impulse = Vec3::Zero();
  for (const ResultsObstacleLoad& o : r.obstacle_loads) {
    struck += o.struck_by.size();
    impulse += o.impulse;
  }
  CHECK(struck >= 5);
  CHECK(impulse.x() > 0);  // pushed down the slope (+x)
  const double wall_far_x = 1756500 + 1.5 - r.origin.x();
  int beyond = 0;
  for (const ResultsBlockFrame& b : r.frames.back().blocks) beyond += b.centroid.x() > wall_far_x;
  CHECK(beyond <= 3);  // at least 33 of 36 held
  std::ifstream f(out / "post" / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(f);
  CHECK(s["obstacles"].size() == 3);
  CHECK(fs::exists(out / "post" / "csv" / "obstacles.csv"));
}
