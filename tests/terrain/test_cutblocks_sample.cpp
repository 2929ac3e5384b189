// [slow][validation] samples/paper-complex-jointed through the whole pipeline (Makefile.pipeline:
// asc2obj, obj2blk, cutblocks with a slip-surface raster in another CRS and two joint sets,
// dda-run 150,000 steps, dda-post): the cut blocks are valid, hold the mass's volume, and run down
// the slope to its foot. About 3 minutes in Release.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "io/blk.h"
#include "io/results_reader.h"
#include "model/obt_block.h"

using namespace dda;
namespace fs = std::filesystem;

TEST_CASE("paper-complex-jointed: the jointed mass dug out to the slip raster slides to the foot of the slope",
          "[slow][validation][cutblocks-sample]") {
  const fs::path out = fs::path(DDA_BIN_DIR).parent_path() / "validation" / "paper-complex-jointed";
  fs::remove_all(out);
  fs::create_directories(out.parent_path());
  const fs::path log = out.parent_path() / "paper-complex-jointed.log";
  const std::string cmd = "make -s -C " + std::string(DDA_SOURCE_DIR) +
                          " -f Makefile.pipeline SITE=samples/paper-complex-jointed BIN=" + DDA_BIN_DIR +
                          " OUT=" + out.string() + " > " + log.string() + " 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);

  // The cut: valid blocks whose volumes sum to the volume between the ground and the slip surface
  // (cutblocks prints both; here the BLK's blocks against the lowered terrain's loss).
  const Scene site = read_blk((out / "site.blk").string());
  const Scene before = read_blk((out / "terrain.blk").string());
  REQUIRE(site.blocks.size() >= 15);
  REQUIRE(site.blocks.size() <= 60);
  double v_blocks = 0;
  for (const Block& b : site.blocks) {
    INFO(b.name);
    CHECK_FALSE(find_defect(b.shape).has_value());
    v_blocks += mass_properties(b.shape).volume;
  }
  // read_blk holds the OBT as its grid (no polyhedron): build each terrain's solid to weigh it.
  auto volume = [](const Terrain& t) { return mass_properties(build_obt_polyhedron(t.grid, t.z, t.base_z)).volume; };
  const double lost = volume(*before.terrain) - volume(*site.terrain);
  // The terrain's loss is the mass plus the dip of the cells around the source towards its
  // lowered rim, so it is larger; the mass itself is checked exactly by the [cutblocks] tests.
  CHECK(v_blocks > 5000);
  CHECK(lost > v_blocks);

  const Results r = read_results((out / "results.ddr").string());
  REQUIRE(r.complete);
  REQUIRE(r.status == "complete");
  REQUIRE(r.blocks.size() == site.blocks.size());
  REQUIRE(r.steps.size() == 150000);
  long forced = 0;
  for (const ResultsStep& s : r.steps) forced += s.forced ? 1 : 0;
  CHECK(forced == 0);

  std::ifstream f(out / "post" / "summary.json");
  REQUIRE(f.good());
  const nlohmann::json s = nlohmann::json::parse(f);
  const nlohmann::json& o = s["overall"];
  CHECK(o["max_overlap"]["terrain_checked"].get<bool>());
  CHECK(o["max_overlap"]["fraction_of_block_size"].get<double>() < 0.01);
  CHECK(std::abs(o["energy_balance"]["drift_fraction_of_potential_drop"].get<double>()) < 0.05);
  // From its scar on the 28 degree upper slope (s = 37.5-87.5 m) to the flat foot and the rise
  // (s = 320-540 m; s = x - 1756200), inside the OBT, at rest.
  const double s0 = 1756200;
  const double com_s = o["centre_of_mass"]["final"][0].get<double>() - s0;
  CHECK(com_s > 320);
  CHECK(com_s < 540);
  CHECK(o["centre_of_mass"]["horizontal_travel"].get<double>() > 200);
  for (const auto& b : s["blocks"]) {
    INFO(b["name"].get<std::string>());
    const double bs = b["final_centroid"][0].get<double>() - s0, by = b["final_centroid"][1].get<double>();
    CHECK(bs > 250);
    CHECK(bs < 640);
    CHECK(by > 5916110);
    CHECK(by < 5916497.5);
  }
  double peak = 0;
  for (const ResultsFrame& fr : r.frames) peak = std::max(peak, fr.energy.kinetic);
  CHECK(r.frames.back().energy.kinetic < 1e-3 * peak);
}
