#pragma once
// The reader entry points the fuzz harnesses drive (fuzz/fuzz_<target>.cpp, scripts/fuzz.sh) and
// the CTest regression test replays (tests/fuzz/test_fuzz_regressions.cpp, inputs under
// tests/data/fuzz-regressions/<target>/). Each takes one input; bad input must end in
// dda::InputError and nothing else: any other exception, a crash or a sanitizer report is a
// finding.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <unistd.h>

#include "io/blk.h"
#include "run/checkpoint.h"
#include "io/grid_sidecar.h"
#include "io/mesh_reader.h"
#include "terrain/obj_blocks.h"
#include "io/ascii_grid.h"
#include "io/raster.h"
#include "io/results_reader.h"
#include "io/run_control.h"
#include "post/post_process.h"
#include "util/error.h"

namespace dda::fuzz {

/// A scratch directory of this process for the readers that take a path.
inline std::filesystem::path scratch() {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("dda-fuzz-" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

inline std::string to_file(const std::string& data, const std::string& name) {
  const std::string p = (scratch() / name).string();
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(data.data(), static_cast<std::streamsize>(data.size()));
  return p;
}

inline void blk(const std::string& d) { parse_blk(d, "fuzz.blk"); }
inline void run_control(const std::string& d) { parse_run_control(d, "fuzz.ctl"); }
inline void sidecar(const std::string& d) { parse_grid_sidecar(d, "fuzz.grid.json"); }
inline void obj(const std::string& d) { parse_obj(d, "fuzz.obj"); }
inline void obj_scene(const std::string& d) {
  ObjToBlkOptions o;
  o.terrain_path = to_file(d, "fuzz.obj");
  o.auto_sidecar = false;
  o.build_terrain_shape = false;
  obj_to_scene(o);
}
inline void results(const std::string& d) { read_results(to_file(d, "fuzz.ddr")); }
inline void results_post(const std::string& d) {
  PostOptions o;
  o.results = to_file(d, "fuzz.ddr");
  o.outdir = (scratch() / "post").string();
  o.vtk = true;
  o.png = false;
  post_process(o);
}
inline void asc(const std::string& d) {
  validate_ascii_grid(d, "fuzz.asc");
  read_raster(to_file(d, "fuzz.asc"), RasterReadOptions{}, nullptr);
}

/// The checkpoint reader behind its checksum: the harness writes the right checksum into the
/// last 8 bytes, so that mutations reach the field parser (a wrong one is refused first).
inline void checkpoint(const std::string& d) {
  std::string b = d;
  if (b.size() >= 24) {
    const std::uint64_t sum = content_digest(b.substr(0, b.size() - 8));  // FNV-1a 64, as the file's
    std::memcpy(&b[b.size() - 8], &sum, 8);
  }
  parse_checkpoint(b, "fuzz.ckpt");
}

inline const std::map<std::string, std::function<void(const std::string&)>>& targets() {
  static const std::map<std::string, std::function<void(const std::string&)>> t = {
      {"blk", blk},         {"run_control", run_control}, {"sidecar", sidecar},
      {"obj", obj},         {"obj_scene", obj_scene},     {"results", results},
      {"results_post", results_post}, {"asc", asc}, {"checkpoint", checkpoint}};
  return t;
}

/// Runs `target` on `data`; true if it ended normally or with InputError.
inline bool accepts_or_refuses(const std::string& target, const std::string& data) {
  try {
    targets().at(target)(data);
  } catch (const InputError&) {
  }
  return true;  // anything else propagates: the caller reports it
}

}  // namespace dda::fuzz
