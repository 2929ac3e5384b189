// [slow][validation] samples/paper-complex-seismic: paper-complex under the synthetic 0.3 g record
// (docs/ground-motion.md), all 132,000 steps through the pipeline: the run resolves its contacts,
// its energy closes with the ground motion's input counted, the ground ends at rest, and dda-post's
// absolute motion is the relative one plus the ground's. About a minute in Release.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "io/results_reader.h"
#include "../tool_test_util.h"

using namespace dda;

TEST_CASE("paper-complex-seismic: 36 blocks shaken at 0.3 g run to the foot, the energy closes with the ground's input",
          "[slow][validation]") {
  std::filesystem::path out;
  REQUIRE(dda_test::make_site("paper-complex-seismic", "DDA_POST_OPTS=--no-png", out) == 0);

  const Results r = read_results((out / "results.ddr").string());
  REQUIRE(r.status == "complete");
  REQUIRE(r.steps.size() == 132000);
  long forced = 0;
  for (const ResultsStep& s : r.steps) forced += s.forced ? 1 : 0;
  CHECK(forced == 0);
  // Fact: every frame carries the ground's motion; the record (make_record.py) ends at rest where
  // it started, so the ground does too (within the CSV's 6 decimals).
  for (const ResultsFrame& f : r.frames) REQUIRE(f.has_ground);
  CHECK(r.frames.back().ground.displacement.norm() < 1e-3);
  CHECK(r.frames.back().ground.velocity.norm() < 1e-4);

  std::ifstream f(out / "post" / "summary.json");
  REQUIRE(f.good());
  const nlohmann::json s = nlohmann::json::parse(f);
  const nlohmann::json& o = s["overall"];
  // Fact: energy is conserved with the ground motion's work counted as an input (5 %, as paper-complex).
  const nlohmann::json& e = o["energy_balance"];
  CHECK(e["ground_input"].get<double>() > 0);
  CHECK(std::abs(e["drift_fraction_of_input"].get<double>()) < 0.05);
  // Fact: a gravity-driven run-out; the mass reaches the foot as without shaking (s = 320-540 m,
  // tests/sim/test_paper_complex.cpp).
  const double com_s = o["centre_of_mass"]["final"][0].get<double>() - 1756200;
  CHECK(com_s > 320);
  CHECK(com_s < 540);
  // Fact: absolute = relative (to the terrain) + the ground's displacement, block by block.
  const nlohmann::json& u = o["ground_motion"]["final_displacement"];
  for (const nlohmann::json& b : s["blocks"])
    for (int k = 0; k < 3; ++k)
      CHECK(b["absolute_final_displacement"][k].get<double>() ==
            Approx(b["final_centroid"][k].get<double>() - b["start_centroid"][k].get<double>() + u[k].get<double>())
                .margin(1e-6));
}
