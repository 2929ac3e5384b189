// [hostile] The results reader validates a results file completely (issue 11 items 2, 11): face
// indices, counts, finite numbers, null, frame sizes; errors say "file:line: what is wrong". And
// ResultsWriter does not truncate an existing file before the run has started (item 3).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "io/results_reader.h"
#include "io/results_writer.h"
#include "io/run_control.h"
#include "sim/simulation.h"
#include "util/error.h"
#include "../sim_fixtures.h"
#include "../tool_test_util.h"

using namespace dda;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& tag) { return dda_test::scratch_dir("hostile_" + tag); }

Scene cube_scene() {
  Scene s = testing::table1_scene(30);
  s.terrain = testing::make_terrain(6, 6, 1, 0, 0, [](double, double) { return 0.0; });
  s.blocks.push_back({"cube", 0, testing::box(Vec3(2, 2, 0), Vec3(3, 3, 1))});
  return s;
}

// A real results file of two steps: header, frame 0, step, frame 1, end.
std::vector<std::string> valid_lines(const fs::path& path) {
  const Scene s = cube_scene();
  RunControl rc;
  rc.steps = 2;
  rc.time_step = 1e-3;
  Simulation sim(s, rc);
  {
    ResultsWriter w(path.string());
    w.header(sim, "s.blk", "r.ctl");
    w.frame(sim, 0, true);
    w.step(sim.step(), 0.0);
    w.frame(sim, 1, true);
    w.finish(sim, "complete", 0.1);
  }
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::string error_after(const fs::path& path, std::vector<std::string> lines, size_t k,
                        const std::function<void(json&)>& edit) {
  json j = json::parse(lines[k]);
  edit(j);
  lines[k] = j.dump();
  {
    std::ofstream out(path, std::ios::binary);
    for (const auto& l : lines) out << l << "\n";
  }
  try {
    read_results(path.string());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the results reader refuses corrupt values with file:line", "[hostile][results]") {
  const fs::path d = temp_dir("results");
  const fs::path p = d / "r.ddr";
  const std::vector<std::string> lines = valid_lines(p);
  REQUIRE(lines.size() == 5);
  REQUIRE_NOTHROW(read_results(p.string()));
  const std::string f = p.string() + ":";
  auto header = [&](const std::function<void(json&)>& e) { return error_after(p, lines, 0, e); };
  auto frame = [&](const std::function<void(json&)>& e) { return error_after(p, lines, 3, e); };

  CHECK(header([](json& j) { j["blocks"][0]["faces"][0][1] = 99; }).find(f + "1: blocks[0].faces[0][1]") == 0);
  CHECK(header([](json& j) { j["blocks"][0]["faces"][2][0] = -5; }).find("out of range") != std::string::npos);
  CHECK(header([](json& j) { j["blocks"][0]["faces"][1] = json::array(); }).find("at least 3 vertex indices") != std::string::npos);
  CHECK(header([](json& j) { j["blocks"][0]["faces"][1][0] = nullptr; }).find("null") != std::string::npos);
  CHECK(header([](json& j) { j["blocks"][0]["material"] = 1e308; }).find("whole number") != std::string::npos);
  CHECK(header([](json& j) { j["blocks"][0]["volume"] = -1; }).find("> 0") != std::string::npos);
  CHECK(header([](json& j) { j["blocks"][0]["volume"] = 1e308; }).find(f + "1: blocks[0].volume") == 0);
  CHECK(header([](json& j) { j["blocks"][0]["vertices"][0][2] = nullptr; }).find("null") != std::string::npos);
  CHECK(header([](json& j) { j["terrain"]["ncols"] = 2147483647; }).find("too large") != std::string::npos);
  CHECK(header([](json& j) { j["terrain"]["ncols"] = -3; }).find("out of range") != std::string::npos);
  CHECK(header([](json& j) { j["origin"] = json::array({1, 2}); }).find(f + "1: origin") == 0);

  CHECK(frame([](json& j) { j["blocks"][0]["vertices"].erase(3); }).find(f + "4: blocks[0].vertices: 7 vertices but the block has 8") == 0);
  CHECK(frame([](json& j) { j["blocks"][0]["D"][0] = nullptr; }).find(f + "4: blocks[0].D[0]: null") == 0);
  CHECK(frame([](json& j) { j["contacts"]["open"] = -1; }).find(f + "4: contacts.open") == 0);
  CHECK(frame([](json& j) { j["blocks"] = json::array(); }).find("blocks but the header has 1") != std::string::npos);
  CHECK(frame([](json& j) { j["energy"]["total"] = "x"; }).find(f + "4: energy.total: expected a number") == 0);
  CHECK(error_after(p, lines, 2, [](json& j) { j["contacts"] = json::array({1, -2, 3}); }).find(f + "3: contacts[1]") == 0);
  CHECK(error_after(p, lines, 2, [](json& j) { j["step"] = 1e300; }).find(f + "3: step") == 0);

  // Lines after the end, a second header, NUL bytes.
  {
    std::ofstream out(p, std::ios::binary);
    for (const auto& l : lines) out << l << "\n";
    out << lines[3] << "\n";
  }
  CHECK_THROWS_WITH(read_results(p.string()), Catch::StartsWith(f + "6: text after the 'end' line"));
  {
    std::ofstream out(p, std::ios::binary);
    out << lines[0] << "\n" << std::string(5000, '\0') << "\n";
  }
  CHECK_THROWS_WITH(read_results(p.string()), Catch::StartsWith(f + "2: NUL byte"));
  CHECK_THROWS_WITH(read_results(d.string()), Catch::Contains("is a directory"));
  fs::remove_all(d);
}

TEST_CASE("ResultsWriter leaves an existing file alone until publish()", "[hostile][results]") {
  const fs::path d = temp_dir("publish");
  const fs::path p = d / "r.ddr";
  std::ofstream(p) << "the results of an earlier run\n";
  const Scene s = cube_scene();
  RunControl rc;
  rc.steps = 2;
  Simulation sim(s, rc);
  auto content = [&] {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  {
    ResultsWriter w(p.string());
    w.header(sim, "s.blk", "r.ctl");
    w.frame(sim, 0, true);
    CHECK(content() == "the results of an earlier run\n");
  }  // destroyed unpublished: the temporary goes, the old file stays
  CHECK(content() == "the results of an earlier run\n");
  CHECK(std::distance(fs::directory_iterator(d), fs::directory_iterator()) == 1);
  {
    ResultsWriter w(p.string());
    w.header(sim, "s.blk", "r.ctl");
    w.publish();
    w.frame(sim, 0, true);  // written into the published file
    w.finish(sim, "complete", 0);
  }
  const Results r = read_results(p.string());
  CHECK(r.complete);
  CHECK(r.frames.size() == 1);
  CHECK(std::distance(fs::directory_iterator(d), fs::directory_iterator()) == 1);
  fs::remove_all(d);
}
