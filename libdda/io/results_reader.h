#pragma once
// Reads a results file written by ResultsWriter (docs/results-format.md). A file without its
// "end" line (an interrupted run) is read up to its last complete line; `complete` tells.
#include <string>
#include <vector>

#include "assembly/terms.h"
#include "geom/polyhedron.h"

namespace dda {

struct ResultsBlockInfo {
  std::string name;
  int material = 0;
  double volume = 0, mass = 0;
  Vec3 centroid = Vec3::Zero();          // at the start
  std::vector<Vec3> vertices;            // at the start
  std::vector<std::vector<int>> faces;
};

struct ResultsStep {
  long step = 0;
  double time = 0, dt = 0;
  int open_close = 0, cuts = 0;
  bool forced = false;
  double max_penetration = 0, max_displacement = 0;
  int open = 0, locked = 0, sliding = 0;
  double max_speed = -1;  // largest block vertex speed after the step (m/s); -1 in older files
};

struct ResultsBlockFrame {
  Vec12 D = Vec12::Zero(), velocity = Vec12::Zero();
  Vec3 centroid = Vec3::Zero(), rotation = Vec3::Zero();  // rotation vector (axis * angle, rad)
  Vec6 stress = Vec6::Zero();
  std::vector<Vec3> vertices;  // empty if this frame has none
};

struct ResultsEnergy {
  double kinetic = 0, potential = 0, elastic = 0, contact = 0, friction = 0, damping = 0, total = 0;
  double integration = 0;  // absent in files written before it was added: 0
};

struct ResultsFrame {
  long frame = 0, step = 0;
  double time = 0;
  std::vector<ResultsBlockFrame> blocks;
  int open = 0, locked = 0, sliding = 0;
  ResultsEnergy energy;
  std::vector<Vec3> measured_points;
  bool has_vertices() const { return !blocks.empty() && !blocks[0].vertices.empty(); }
};

/// A `warning` line (docs/results-format.md): what makes the run's results doubtful.
struct ResultsWarning {
  std::string code, message;
  long step = 0;
  double time = 0;
  int block = -1;  // -1 = the whole run
};

/// The `peaks` line: per-step peaks accumulated by dda-run on the DEM grid split split x split
/// (docs/results-format.md); only the pixels material reached.
struct ResultsPeaks {
  int split = 0, ncols = 0, nrows = 0;
  double cell_size = 0;
  long steps = 0, line_samples = 0, full_samples = 0;
  struct Pixel {
    long index = 0;
    double thickness = 0, speed = 0, pressure = 0, energy = 0, arrival = 0;
  };
  std::vector<Pixel> pixels;
};

struct Results {
  int version = 0;
  std::string scene_file, control_file, run_control, crs_wkt;
  Vec3 origin = Vec3::Zero();
  std::vector<ResultsBlockInfo> blocks;
  bool has_terrain = false;
  double terrain_x0 = 0, terrain_y0 = 0, terrain_cell_size = 0;
  int terrain_ncols = 0, terrain_nrows = 0;
  double contact_tolerance = 0;
  std::vector<ResultsStep> steps;
  std::vector<ResultsFrame> frames;
  std::vector<ResultsWarning> warnings;  // in the order they were raised
  bool has_peaks = false;
  ResultsPeaks peaks;
  bool complete = false;     // the "end" line was read
  std::string status;        // its status ("complete", "interrupted", ...), empty if missing
  double wall_seconds = 0;
};

/// Throws InputError "path:line: what" for a file that is not a results file or is corrupt
/// before its last line (a truncated last line is ignored).
Results read_results(const std::string& path);

}  // namespace dda
