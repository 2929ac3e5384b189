#pragma once
// Peak-intensity maps accumulated over every step of a run (docs/post-outputs.md, "Peaks over
// every step"; docs/results-format.md, the `peaks` line). dda-run owns a PeakAccumulator, feeds it
// the block states after every step and writes it into the results before the `end` line;
// dda-post rasterises it instead of the written frames.
//
// The sampling core (vertical lines through the block polyhedra over a grid that splits the DEM's
// pixels k x k, and the block vertices) is shared with dda-post's rasteriser of frames, so the
// peaks of a frame-every-step run and the accumulated ones come from the same code.
#include <string>
#include <vector>

#include "geom/polyhedron.h"
#include "model/scene.h"

namespace dda {

class Simulation;

/// The raster grid in model coordinates: the DEM's pixels (centres on the OBT top vertices), each
/// split into split x split pixels; row-major from the top-left, as the GeoTIFFs.
struct PeakGrid {
  int split = 1, ncols = 0, nrows = 0;
  double cell = 0, x_left = 0, y_top = 0;
  size_t size() const { return static_cast<size_t>(ncols) * static_cast<size_t>(nrows); }
};
PeakGrid peak_grid(const ObtGrid& g, int split);

/// The default split of dda-post: enough pixels per DEM cell for the smallest block (the smaller
/// side of its plan bounding box at the start) to span 4 pixels, at most 16; 1 if it is large.
int default_raster_split(double dem_cell, const std::vector<const std::vector<Vec3>*>& start_vertices);

/// Per-pixel peaks. NaN in speed / pressure / energy / arrival: never reached.
struct PeakMaps {
  PeakGrid grid;
  std::vector<double> thickness, speed, pressure, energy, arrival;
  std::vector<char> reach;
  explicit PeakMaps(const PeakGrid& g = PeakGrid());
};

/// One block at one instant, as the rasteriser sees it: rigid velocity field v + w x (p - c).
struct BlockInstant {
  const std::vector<Vec3>* vertices = nullptr;
  const std::vector<std::vector<int>>* faces = nullptr;
  Vec3 centroid = Vec3::Zero(), v = Vec3::Zero(), w = Vec3::Zero();
  double density = 0;
};

/// Per-pixel values of one instant (scratch, reused): thickness, kinetic energy per area and
/// largest point speed / pressure over every block.
struct InstantSample {
  std::vector<double> thickness, energy, speed, pressure;
  std::vector<char> seen;
  std::vector<size_t> touched;  // pixels with material, each once
  std::vector<std::pair<double, int>> cross;       // vertical_intervals' buffers
  std::vector<std::pair<double, double>> intervals;
  explicit InstantSample(size_t n = 0);
  void clear();
};

/// Line sampling of one instant: samples x samples vertical lines per pixel through every block,
/// the parts above the terrain surface.
void sample_lines(const std::vector<BlockInstant>& blocks, const Terrain& terrain, const PeakGrid& g, int samples,
                  InstantSample& out);
/// Adds a line sample at `time` to the peaks (thickness, speed, pressure, energy, arrival, reach).
void add_lines(PeakMaps& maps, const InstantSample& s, double time);
/// Adds every block vertex as a material point of the pixel it lies over (speed, pressure,
/// arrival, reach); returns the largest vertex speed. The largest speed of a rigid motion over a
/// block is at a vertex (|v|^2 is convex in the position), so the peak speed map then holds the
/// largest speed of any material point.
double add_vertices(PeakMaps& maps, const std::vector<BlockInstant>& blocks, double time);

/// Line samples per pixel side of the per-instant peaks.
constexpr int kPeakSamples = 3;

/// Peaks over every step of a run, owned by the caller (dda-run). Plain data.
///
/// Every state adds the block vertices (add_vertices). All blocks are line-sampled together
/// (thickness and kinetic energy per area, which add up over the blocks over a pixel, and the
/// rest) when a block vertex has moved more than 1/6 pixel in plan since the last such sampling
/// (half the spacing of the lines). In between, a block alone is line-sampled again for the
/// speeds inside it (speed, pressure, arrival, reach) when its largest vertex speed has changed
/// by more than 2 % (of at least 1 m/s) since its last sampling.
struct PeakAccumulator {
  bool active = false;  ///< false without terrain: only the step's largest vertex speed is computed
  PeakMaps maps;
  std::vector<double> density;                       ///< per block, at the start
  std::vector<std::vector<Vec3>> full_vertices;      ///< per block: its vertices at the last sampling of all
  std::vector<std::vector<Vec3>> sampled_vertices;   ///< per block: its vertices at its last sampling
  std::vector<double> sampled_speed;                 ///< per block: its largest vertex speed then
  long steps = 0, full_samples = 0, line_samples = 0;  ///< states fed; samplings of all; block samplings
  InstantSample scratch;  ///< not state: sized by make_peak_accumulator (a checkpoint leaves it out)
};

/// For the simulation at its start (before the first step): the grid dda-post uses by default.
PeakAccumulator make_peak_accumulator(const Simulation& sim);
/// Feeds the current state (after a step, or the start); `force`: line-sample every block.
/// Returns the largest vertex speed of the state (m/s).
double accumulate_peaks(PeakAccumulator& acc, const Simulation& sim, bool force = false);
/// The results file's `peaks` line (JSON, no newline): the grid and every reached pixel.
std::string peaks_line(const PeakAccumulator& acc);

}  // namespace dda
