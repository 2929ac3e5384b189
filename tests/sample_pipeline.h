// The BLK of a sample site made by the real pipeline stages (Makefile.pipeline), for tests.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace dda::test {

/// samples/<site>'s site.blk, made in <build>/<dir>. Give every test case its own `dir`: CTest
/// runs test cases in parallel, and two makes writing one folder race (one reads terrain.obj
/// while the other writes it: "obj2blk: cannot open file").
inline std::filesystem::path sample_blk(const std::string& site, const std::string& dir) {
  const std::filesystem::path out = std::filesystem::path(DDA_BIN_DIR).parent_path() / dir;
  const std::string cmd = "make -s -C " + std::string(DDA_SOURCE_DIR) + " -f Makefile.pipeline SITE=samples/" + site +
                          " BIN=" + DDA_BIN_DIR + " OUT=" + out.string() + " " + (out / "site.blk").string() +
                          " > /dev/null";
  REQUIRE(std::system(cmd.c_str()) == 0);
  return out / "site.blk";
}

}  // namespace dda::test
