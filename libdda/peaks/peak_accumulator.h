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

/// The pixels of a raster grid held in pages of kPage consecutive pixel indices, each allocated
/// when a block first comes over it: the peak maps of a big DEM (10,000 x 6,000 cells split 5 x 5
/// are 1.5e9 pixels) cost the pages the blocks reach, plus 4 bytes per kPage pixels of the grid.
/// Storage slot of pixel i: held page * kPage + i % kPage; held pages in the order first touched.
struct PixelPages {
  static constexpr size_t kPage = 256;
  static constexpr size_t npos = static_cast<size_t>(-1);
  std::vector<int> held_of;    ///< per page of the grid: its held page, -1 if not held
  std::vector<int> grid_page;  ///< per held page: its page of the grid
  explicit PixelPages(size_t pixels = 0) : held_of((pixels + kPage - 1) / kPage, -1) {}
  /// Slot of pixel i, npos if its page is not held.
  size_t find(size_t i) const {
    const int h = held_of[i / kPage];
    return h < 0 ? npos : static_cast<size_t>(h) * kPage + i % kPage;
  }
  /// Slot of pixel i, holding its page (`added` = it was not held: the caller sizes its arrays).
  size_t hold(size_t i, bool& added);
  /// Rebuilds held_of for a grid of `pixels` from grid_page (a checkpoint's); false if a page is
  /// out of range or listed twice.
  bool rebuild(size_t pixels);
  size_t bytes() const { return (held_of.capacity() + grid_page.capacity()) * sizeof(int); }
};

/// Per-pixel peaks, in the pages blocks have reached. NaN in speed / pressure / energy / arrival:
/// never reached. Values per slot (PixelPages); a pixel whose page is not held has the defaults
/// (thickness 0, the rest NaN, reach 0).
struct PeakMaps {
  PeakGrid grid;
  PixelPages pages;
  std::vector<double> thickness, speed, pressure, energy, arrival;  ///< per slot
  std::vector<char> reach;                                          ///< per slot
  explicit PeakMaps(const PeakGrid& g = PeakGrid());
  /// Slot of pixel i, holding its page (defaults) if it is not held.
  size_t slot(size_t i);
  /// f(pixel, slot) for every reached pixel, by increasing pixel index.
  template <class F>
  void for_each_reached(F&& f) const {
    for (size_t p = 0; p < pages.held_of.size(); ++p) {
      if (pages.held_of[p] < 0) continue;
      const size_t s0 = static_cast<size_t>(pages.held_of[p]) * PixelPages::kPage;
      for (size_t k = 0; k < PixelPages::kPage; ++k)
        if (reach[s0 + k]) f(p * PixelPages::kPage + k, s0 + k);
    }
  }
  /// Bytes held (the vectors' capacities).
  size_t bytes() const;
};

/// One block at one instant, as the rasteriser sees it: rigid velocity field v + w x (p - c).
struct BlockInstant {
  const std::vector<Vec3>* vertices = nullptr;
  const std::vector<std::vector<int>>* faces = nullptr;
  Vec3 centroid = Vec3::Zero(), v = Vec3::Zero(), w = Vec3::Zero();
  double density = 0;
};

/// Per-pixel values of one instant (scratch, reused): thickness, kinetic energy per area and
/// largest point speed / pressure over every block, for the pixels with material only: entry k
/// is pixel touched[k] (index pages of the grid held as blocks reach them).
struct InstantSample {
  std::vector<size_t> touched;  // pixels with material, each once, in the order first sampled
  std::vector<double> thickness, energy, speed, pressure;  // per entry of touched
  PixelPages pages;             // pixel -> its slot in entry_of
  std::vector<int> entry_of;    // per slot: the pixel's entry in touched, -1 if none
  std::vector<std::pair<double, int>> cross;       // vertical_intervals' buffers
  std::vector<std::pair<double, double>> intervals;
  explicit InstantSample(size_t n = 0);
  /// Entry of pixel i, added (zeros) if it has none.
  size_t entry(size_t i);
  void clear();
  size_t bytes() const;
};

/// Line sampling of one instant: samples x samples vertical lines per pixel through every block,
/// the parts above the terrain surface.
void sample_lines(const BlockInstant* blocks, size_t count, const Terrain& terrain, const PeakGrid& g, int samples,
                  InstantSample& out);
inline void sample_lines(const std::vector<BlockInstant>& blocks, const Terrain& terrain, const PeakGrid& g,
                         int samples, InstantSample& out) {
  sample_lines(blocks.data(), blocks.size(), terrain, g, samples, out);
}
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
  std::vector<BlockInstant> instants;  ///< not state: the blocks of the state being fed (reused, no allocation per step)
};

/// For the simulation at its start (before the first step): the grid dda-post uses by default.
PeakAccumulator make_peak_accumulator(const Simulation& sim);
/// Feeds the current state (after a step, or the start); `force`: line-sample every block.
/// Returns the largest vertex speed of the state (m/s).
double accumulate_peaks(PeakAccumulator& acc, const Simulation& sim, bool force = false);
/// The results file's `peaks` line (JSON, no newline): the grid and every reached pixel.
std::string peaks_line(const PeakAccumulator& acc);

}  // namespace dda
