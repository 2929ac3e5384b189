#pragma once
// What the BLK reader (io/blk_reader.cpp) and writer (io/blk_writer.cpp) share: the magic word,
// the versions and the whitespace rule (docs/blk-format.md).
#include <string_view>

namespace dda::blk_syntax {

constexpr std::string_view kMagic = "landslide-dda-blk";
// Version 2 adds the optional initial velocities of a block; version 3 contact properties per pair
// of materials (`contact A B`) and fixed blocks (`obstacle`). The writer writes the lowest version
// that holds the scene, so older readers still read what they can. All versions are read.
constexpr int kVersion = 3;
constexpr int kOldestVersion = 1;

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

}  // namespace dda::blk_syntax
