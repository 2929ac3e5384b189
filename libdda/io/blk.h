#pragma once
// BLK: the project's block file (docs/blk-format.md). Versioned, human-readable text, SI units.
// write -> read -> write is byte-identical (shortest round-trip number formatting).
#include <iosfwd>
#include <string>

#include "model/scene.h"

namespace dda {

/// Parses a BLK; `name` is used in messages ("name:line: what"). Throws InputError.
Scene parse_blk(const std::string& text, const std::string& name);
/// Reads a BLK file ("-" = stdin).
Scene read_blk(const std::string& path);
void write_blk(const Scene& scene, std::ostream& out);
/// Writes atomically (temporary + rename); "-" = stdout.
void write_blk_file(const Scene& scene, const std::string& path);

}  // namespace dda
