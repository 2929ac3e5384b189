// Peak-intensity GeoTIFFs (docs/post-outputs.md, raster/): deposit and peak flow thickness, peak
// speed, pressure and kinetic energy per unit area, first arrival time and reach, rasterised from
// the block polyhedra on a grid that subdivides the DEM's pixels; with ground motion the peak
// absolute speed too.
#include <algorithm>
#include <cmath>

#include "io/raster.h"
#include "peaks/peak_accumulator.h"
#include "post/post_internal.h"
#include "util/error.h"
#include "util/number_format.h"

namespace dda::post {
namespace {

// Sub-samples per pixel side of the final deposit: finer than the per-instant peaks (one frame
// against all of them), fine enough for its volume to match the blocks' within 0.5 %.
constexpr int kDepositSamples = 8;

/// The blocks of frame f as the rasteriser sees them; `shapes` keeps the vertices.
std::vector<BlockInstant> frame_instants(const Results& r, const ResultsFrame& f, std::vector<std::vector<Vec3>>& shapes) {
  shapes.resize(r.blocks.size());
  std::vector<BlockInstant> out;
  for (size_t b = 0; b < r.blocks.size(); ++b) {
    const ResultsBlockInfo& info = r.blocks[b];
    shapes[b] = frame_vertices(r, f, b);
    out.push_back({&shapes[b], &info.faces, f.blocks[b].centroid, f.blocks[b].velocity.head<3>(),
                   f.blocks[b].velocity.segment<3>(3), info.volume > 0 ? info.mass / info.volume : 0});
  }
  return out;
}

Raster make_raster(const PeakGrid& g, const Vec3& origin, const std::string& wkt, double fill, const std::string& what,
                   const std::string& unit) {
  Raster r;
  r.ncols = g.ncols;
  r.nrows = g.nrows;
  r.cell_size = g.cell;
  r.x_left = origin.x() + g.x_left;
  r.y_top = origin.y() + g.y_top;
  r.crs_wkt = wkt;
  r.description = what;
  r.unit = unit;
  r.z.assign(static_cast<size_t>(g.ncols) * g.nrows, fill);
  return r;
}

}  // namespace

int raster_split(const Results& r, const ObtGrid& g, double cell_size, const std::string& what) {
  const double dl = g.cell_size;
  if (cell_size > 0) {
    const double n = dl / cell_size;
    const long k = std::lround(n);
    if (k < 1 || std::abs(n - k) > 1e-9 * n)
      throw InputError(what + ": --cell-size " + format_double(cell_size) + " does not divide the DEM cell " +
                       format_double(dl) + " m into a whole number of pixels");
    return static_cast<int>(k);
  }
  std::vector<const std::vector<Vec3>*> start;
  for (const ResultsBlockInfo& b : r.blocks) start.push_back(&b.vertices);
  return default_raster_split(dl, start);
}

Deposit write_rasters(const Results& r, const Terrain& terrain, const Vec3& origin, const std::string& wkt,
                      int split, bool from_frames, const std::string& dir, PostReport& rep) {
  const PeakGrid g = peak_grid(terrain.grid, split);
  const double nan = std::nan("");
  Raster deposit = make_raster(g, origin, wkt, 0, "final deposit thickness above the terrain", "m");
  Raster thick = make_raster(g, origin, wkt, 0, "peak flow thickness above the terrain", "m");
  Raster speed = make_raster(g, origin, wkt, nan, "peak speed of the material over the cell", "m/s");
  Raster pressure = make_raster(g, origin, wkt, nan, "peak impact pressure 1/2 rho v^2", "Pa");
  Raster energy = make_raster(g, origin, wkt, nan, "peak kinetic energy per unit area", "J/m2");
  Raster arrival = make_raster(g, origin, wkt, nan, "first arrival time of material", "s");
  Raster reach = make_raster(g, origin, wkt, 0, "reach: 1 where material ever was", "1");
  Deposit dep;
  std::vector<std::vector<Vec3>> shapes;
  InstantSample fs(deposit.z.size());
  const bool run_peaks = r.has_peaks && r.peaks.split == split && !from_frames;
  if (run_peaks) {  // accumulated by dda-run over every step
    for (const ResultsPeaks::Pixel& p : r.peaks.pixels) {
      const size_t i = static_cast<size_t>(p.index);
      thick.z[i] = p.thickness;
      speed.z[i] = p.speed;
      pressure.z[i] = p.pressure;
      energy.z[i] = p.energy;
      arrival.z[i] = p.arrival;
      reach.z[i] = 1;
    }
    dep.peaks_over = "every step (" + std::to_string(r.peaks.steps) + " states, " +
                     std::to_string(r.peaks.full_samples) + " samplings of all blocks, " +
                     std::to_string(r.peaks.line_samples) + " block samplings)";
  } else {
    PeakMaps m(g);
    for (const ResultsFrame& f : r.frames) {
      const std::vector<BlockInstant> blocks = frame_instants(r, f, shapes);
      fs.clear();
      sample_lines(blocks, terrain, g, kPeakSamples, fs);
      add_lines(m, fs, f.time);
      add_vertices(m, blocks, f.time);
    }
    m.for_each_reached([&](size_t i, size_t s) {
      thick.z[i] = m.thickness[s];
      speed.z[i] = m.speed[s];
      pressure.z[i] = m.pressure[s];
      energy.z[i] = m.energy[s];
      arrival.z[i] = m.arrival[s];
      reach.z[i] = 1;
    });
    dep.peaks_over = "the written frames (" + std::to_string(r.frames.size()) + ")";
    if (r.has_peaks && !from_frames)
      rep.warnings.push_back("raster/: the run's per-step peaks are on " + std::to_string(r.peaks.split) + " x " +
                             std::to_string(r.peaks.split) + " pixels per DEM cell, not " + std::to_string(split) +
                             " (--cell-size): peak rasters from the written frames only");
  }
  dep.cell_size = g.cell;
  dep.split = split;
  for (const ResultsBlockInfo& b : r.blocks) dep.blocks_volume += b.volume;
  if (!r.frames.empty()) {
    fs.clear();
    sample_lines(frame_instants(r, r.frames.back(), shapes), terrain, g, kDepositSamples, fs);
    for (size_t k = 0; k < fs.touched.size(); ++k) {
      const size_t i = fs.touched[k];
      deposit.z[i] = fs.thickness[k];
      if (fs.thickness[k] > thick.z[i]) thick.z[i] = fs.thickness[k];
    }
  }
  for (double z : deposit.z) {
    dep.max_thickness = std::max(dep.max_thickness, z);
    dep.volume += z * g.cell * g.cell;
    if (z > 0) ++dep.cells_covered;
  }
  Raster dem = make_raster(peak_grid(terrain.grid, 1), origin, wkt, 0, "terrain elevation (the OBT top)", "m");
  for (int row = 0; row < dem.nrows; ++row)
    for (int col = 0; col < dem.ncols; ++col)
      dem.z[static_cast<size_t>(row) * dem.ncols + col] =
          origin.z() + terrain.z[static_cast<size_t>(col) * (terrain.grid.nrows + 1) + (terrain.grid.nrows - row)];
  // Ground motion: the peaks above are relative to the terrain (what the slope sees); the absolute
  // speed v + v_ground of the material, from the written frames (the per-step peaks are relative).
  Raster abs_speed =
      make_raster(g, origin, wkt, nan, "peak absolute speed (the terrain's motion added), written frames", "m/s");
  const bool ground = has_ground_motion(r);
  if (ground) {
    PeakMaps m(g);
    for (const ResultsFrame& f : r.frames) {
      std::vector<BlockInstant> blocks = frame_instants(r, f, shapes);
      for (size_t b = 0; b < blocks.size(); ++b) blocks[b].v = absolute_velocity(f, b);
      fs.clear();
      sample_lines(blocks, terrain, g, kPeakSamples, fs);
      add_lines(m, fs, f.time);
      add_vertices(m, blocks, f.time);
    }
    m.for_each_reached([&](size_t i, size_t s) { abs_speed.z[i] = m.speed[s]; });
    dep.absolute_speed_over = "the written frames (" + std::to_string(r.frames.size()) + ")";
  }
  const std::pair<const Raster*, const char*> files[] = {
      {&dem, "terrain"}, {&deposit, "deposit_thickness"}, {&thick, "peak_thickness"}, {&speed, "peak_speed"},
      {&pressure, "peak_pressure"},    {&energy, "peak_kinetic_energy"}, {&arrival, "arrival_time"},
      {&reach, "reach"}};
  for (const auto& [raster, name] : files) {
    const std::string p = dir + "/" + name + ".tif";
    write_raster(*raster, p, "GTiff", -9999);
    rep.written.push_back(p);
  }
  if (ground) {
    const std::string p = dir + "/peak_speed_absolute.tif";
    write_raster(abs_speed, p, "GTiff", -9999);
    rep.written.push_back(p);
  }
  return dep;
}

}  // namespace dda::post
