// [fuzz] Every input a fuzzing campaign (scripts/fuzz.sh) or the hostile-input review of issue 11
// found a crash with is kept under tests/data/fuzz-regressions/<target>/ and replayed here through
// the normal reader entry points the harnesses drive (fuzz/fuzz_targets.h): each must be read or
// refused with dda::InputError, nothing else. (The ASan/UBSan CI pass catches memory errors.)
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "../../fuzz/fuzz_targets.h"

namespace fs = std::filesystem;

TEST_CASE("fuzz regression inputs are read or refused with InputError", "[fuzz]") {
  const fs::path root = fs::path(DDA_SOURCE_DIR) / "tests" / "data" / "fuzz-regressions";
  REQUIRE(fs::is_directory(root));
  int replayed = 0;
  for (const auto& [target, run] : dda::fuzz::targets()) {
    const fs::path dir = root / target;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (!e.is_regular_file() || e.path().filename() == "README.md") continue;
      std::ifstream in(e.path(), std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      INFO(target << ": " << e.path().filename().string());
      CHECK_NOTHROW(dda::fuzz::accepts_or_refuses(target, ss.str()));
      ++replayed;
    }
  }
  CHECK(replayed > 0);
  std::error_code ec;
  fs::remove_all(dda::fuzz::scratch(), ec);
}
