// Peak-intensity GeoTIFFs (docs/post-outputs.md, raster/): deposit and peak flow thickness, peak
// speed, pressure and kinetic energy per unit area, first arrival time and reach, rasterised from
// the block polyhedra on a grid that subdivides the DEM's pixels.
#include <algorithm>
#include <cmath>

#include "io/raster.h"
#include "post/post_internal.h"
#include "util/error.h"
#include "util/number_format.h"

namespace dda::post {
namespace {

// Sub-samples per pixel side: the deposit is sampled finer than the per-frame peaks (one frame
// against all of them), fine enough for its volume to match the blocks' within 0.5 %.
constexpr int kDepositSamples = 8;
constexpr int kPeakSamples = 3;
// Automatic subdivision: the smallest block spans at least this many pixels, up to kMaxSplit.
constexpr double kPixelsPerBlock = 4;
constexpr int kMaxSplit = 16;

/// Terrain surface height (model z) at (x, y), on the OBT's two triangles per cell (diagonal from
/// the lower-left to the upper-right corner); clamped to the grid outside it.
double terrain_height(const Terrain& t, double x, double y) {
  const ObtGrid& g = t.grid;
  const double fx = std::clamp((x - g.x0) / g.cell_size, 0.0, static_cast<double>(g.ncols));
  const double fy = std::clamp((y - g.y0) / g.cell_size, 0.0, static_cast<double>(g.nrows));
  const int c = std::min(static_cast<int>(fx), g.ncols - 1), q = std::min(static_cast<int>(fy), g.nrows - 1);
  const double u = fx - c, v = fy - q;
  auto z = [&](int i, int j) { return t.z[static_cast<size_t>(c + i) * (g.nrows + 1) + (q + j)]; };
  if (u >= v) return z(0, 0) + u * (z(1, 0) - z(0, 0)) + v * (z(1, 1) - z(1, 0));
  return z(0, 0) + v * (z(0, 1) - z(0, 0)) + u * (z(1, 1) - z(0, 1));
}

/// The raster grid in model coordinates: the DEM's pixels (centres on the OBT top vertices), each
/// split into split x split pixels.
struct PeakGrid {
  int split = 1, ncols = 0, nrows = 0;
  double cell = 0, x_left = 0, y_top = 0;
};

PeakGrid peak_grid(const ObtGrid& g, int split) {
  PeakGrid p;
  p.split = split;
  p.cell = g.cell_size / split;
  p.ncols = (g.ncols + 1) * split;
  p.nrows = (g.nrows + 1) * split;
  p.x_left = g.x0 - g.cell_size / 2;
  p.y_top = g.y1() + g.cell_size / 2;
  return p;
}

/// Per pixel of one frame: mean thickness above the terrain over the pixel (m), kinetic energy per
/// unit area (J/m2), largest point speed (m/s) and pressure 1/2 rho v^2 (Pa) of any block over it.
struct FrameSample {
  std::vector<double> thickness, energy, speed, pressure;
  std::vector<char> seen;
  std::vector<size_t> touched;  // pixels with material, each once
  explicit FrameSample(size_t n) : thickness(n, 0), energy(n, 0), speed(n, 0), pressure(n, 0), seen(n, 0) {}
  void clear() {
    for (size_t i : touched) {
      thickness[i] = energy[i] = speed[i] = pressure[i] = 0;
      seen[i] = 0;
    }
    touched.clear();
  }
};

/// Rasterises every block of frame f: `samples` x `samples` vertical lines per pixel through the
/// block polyhedron, the part above the terrain; point speeds from the block's rigid motion
/// v + w x (p - c), at the ends and the middle of each inside interval (|v|^2 is quadratic along a
/// line, so Simpson's rule integrates it exactly and its largest value is at an end).
void sample_frame(const Results& r, const ResultsFrame& f, const Terrain& terrain, const PeakGrid& g, int samples,
                  FrameSample& out) {
  const double w = 1.0 / (static_cast<double>(samples) * samples);
  for (size_t b = 0; b < r.blocks.size(); ++b) {
    const ResultsBlockInfo& info = r.blocks[b];
    const double rho = info.volume > 0 ? info.mass / info.volume : 0;
    const std::vector<Vec3> v = frame_vertices(r, f, b);
    const Vec3 c = f.blocks[b].centroid, vc = f.blocks[b].velocity.head<3>(), om = f.blocks[b].velocity.segment<3>(3);
    Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
    for (const Vec3& p : v) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
    const int c0 = std::max(0, static_cast<int>(std::floor((lo.x() - g.x_left) / g.cell)));
    const int c1 = std::min(g.ncols - 1, static_cast<int>(std::floor((hi.x() - g.x_left) / g.cell)));
    const int r0 = std::max(0, static_cast<int>(std::floor((g.y_top - hi.y()) / g.cell)));
    const int r1 = std::min(g.nrows - 1, static_cast<int>(std::floor((g.y_top - lo.y()) / g.cell)));
    for (int row = r0; row <= r1; ++row)
      for (int col = c0; col <= c1; ++col) {
        const size_t i = static_cast<size_t>(row) * g.ncols + col;
        double th = 0, ke = 0, vmax = -1;
        for (int a = 0; a < samples; ++a)
          for (int e = 0; e < samples; ++e) {
            const double x = g.x_left + (col + (a + 0.5) / samples) * g.cell;
            const double y = g.y_top - (row + (e + 0.5) / samples) * g.cell;
            const double zt = terrain_height(terrain, x, y);
            for (auto [z0, z1] : vertical_intervals(v, info.faces, x, y)) {
              z0 = std::max(z0, zt);
              if (z1 <= z0) continue;
              auto speed2 = [&](double z) { return (vc + om.cross(Vec3(x, y, z) - c)).squaredNorm(); };
              const double s0 = speed2(z0), sm = speed2(0.5 * (z0 + z1)), s1 = speed2(z1);
              th += w * (z1 - z0);
              ke += w * 0.5 * rho * (z1 - z0) / 6 * (s0 + 4 * sm + s1);
              vmax = std::max({vmax, std::sqrt(s0), std::sqrt(s1)});
            }
          }
        if (vmax < 0) continue;  // no material over this pixel
        if (!out.seen[i]) {
          out.seen[i] = 1;
          out.touched.push_back(i);
        }
        out.thickness[i] += th;
        out.energy[i] += ke;
        out.speed[i] = std::max(out.speed[i], vmax);
        out.pressure[i] = std::max(out.pressure[i], 0.5 * rho * vmax * vmax);
      }
  }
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
  double smallest = HUGE_VAL;  // plan size of the smallest block at the start
  for (const ResultsBlockInfo& b : r.blocks) {
    Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
    for (const Vec3& p : b.vertices) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
    if (lo.x() <= hi.x()) smallest = std::min({smallest, hi.x() - lo.x(), hi.y() - lo.y()});
  }
  if (!(smallest > 0) || !std::isfinite(smallest)) return 1;
  return std::clamp(static_cast<int>(std::ceil(kPixelsPerBlock * dl / smallest - 1e-9)), 1, kMaxSplit);
}

Deposit write_rasters(const Results& r, const Terrain& terrain, const Vec3& origin, const std::string& wkt,
                      int split, const std::string& dir, PostReport& rep) {
  const PeakGrid g = peak_grid(terrain.grid, split);
  const double nan = std::nan("");
  Raster deposit = make_raster(g, origin, wkt, 0, "final deposit thickness above the terrain", "m");
  Raster thick = make_raster(g, origin, wkt, 0, "peak flow thickness above the terrain", "m");
  Raster speed = make_raster(g, origin, wkt, nan, "peak speed of the material over the cell", "m/s");
  Raster pressure = make_raster(g, origin, wkt, nan, "peak impact pressure 1/2 rho v^2", "Pa");
  Raster energy = make_raster(g, origin, wkt, nan, "peak kinetic energy per unit area", "J/m2");
  Raster arrival = make_raster(g, origin, wkt, nan, "first arrival time of material", "s");
  Raster reach = make_raster(g, origin, wkt, 0, "reach: 1 where material ever was", "1");
  FrameSample fs(deposit.z.size());
  auto peak = [](double& p, double v) { if (!(p >= v)) p = v; };  // NaN = not yet
  for (const ResultsFrame& f : r.frames) {
    fs.clear();
    sample_frame(r, f, terrain, g, kPeakSamples, fs);
    for (size_t i : fs.touched) {
      if (!(fs.thickness[i] > 0)) continue;
      peak(thick.z[i], fs.thickness[i]);
      peak(speed.z[i], fs.speed[i]);
      peak(pressure.z[i], fs.pressure[i]);
      peak(energy.z[i], fs.energy[i]);
      if (std::isnan(arrival.z[i])) arrival.z[i] = f.time;
      reach.z[i] = 1;
    }
  }
  Deposit dep;
  dep.cell_size = g.cell;
  dep.split = split;
  for (const ResultsBlockInfo& b : r.blocks) dep.blocks_volume += b.volume;
  if (!r.frames.empty()) {
    fs.clear();
    sample_frame(r, r.frames.back(), terrain, g, kDepositSamples, fs);
    for (size_t i : fs.touched) {
      deposit.z[i] = fs.thickness[i];
      peak(thick.z[i], fs.thickness[i]);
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
  const std::pair<const Raster*, const char*> files[] = {
      {&dem, "terrain"}, {&deposit, "deposit_thickness"}, {&thick, "peak_thickness"}, {&speed, "peak_speed"},
      {&pressure, "peak_pressure"},    {&energy, "peak_kinetic_energy"}, {&arrival, "arrival_time"},
      {&reach, "reach"}};
  for (const auto& [raster, name] : files) {
    const std::string p = dir + "/" + name + ".tif";
    write_raster(*raster, p, "GTiff", -9999);
    rep.written.push_back(p);
  }
  return dep;
}

}  // namespace dda::post
