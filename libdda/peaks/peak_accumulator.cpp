// Peak sampling shared by dda-post's rasters and dda-run's per-step accumulator
// (docs/post-outputs.md, raster/ and "Peaks over every step").
#include "peaks/peak_accumulator.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "geom/vertical_lines.h"
#include "sim/simulation.h"

namespace dda {
namespace {

// Line samples are taken again when a vertex has moved this fraction of a pixel in plan (half the
// spacing of the 3 x 3 lines), or a block's largest vertex speed has changed by this fraction.
constexpr double kMoveFraction = 1.0 / 6;
constexpr double kSpeedChange = 0.02;
constexpr double kSpeedFloor = 1.0;  // m/s: below it, changes count against 1 m/s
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

void peak(double& p, double v) {
  if (!(p >= v)) p = v;  // NaN = not yet
}

// The blocks of sim's state, into `out` (its capacity is kept from step to step).
void instants(const PeakAccumulator& acc, const Simulation& sim, std::vector<BlockInstant>& out) {
  out.clear();
  for (size_t b = 0; b < sim.blocks().size(); ++b) {
    const BlockState& s = sim.blocks()[b];
    out.push_back({&s.shape.vertices, &s.shape.faces, s.mass.centroid, s.velocity.head<3>(), s.velocity.segment<3>(3),
                   acc.density[b]});
  }
}

double vertex_speed(const BlockInstant& b, const Vec3& p) { return (b.v + b.w.cross(p - b.centroid)).norm(); }

}  // namespace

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

int default_raster_split(double dem_cell, const std::vector<const std::vector<Vec3>*>& start_vertices) {
  double smallest = HUGE_VAL;  // plan size of the smallest block at the start
  for (const std::vector<Vec3>* vs : start_vertices) {
    Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
    for (const Vec3& p : *vs) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
    if (lo.x() <= hi.x()) smallest = std::min({smallest, hi.x() - lo.x(), hi.y() - lo.y()});
  }
  if (!(smallest > 0) || !std::isfinite(smallest)) return 1;
  return std::clamp(static_cast<int>(std::ceil(kPixelsPerBlock * dem_cell / smallest - 1e-9)), 1, kMaxSplit);
}

size_t PixelPages::hold(size_t i, bool& added) {
  int& h = held_of[i / kPage];
  added = h < 0;
  if (added) {
    h = static_cast<int>(grid_page.size());
    grid_page.push_back(static_cast<int>(i / kPage));
  }
  return static_cast<size_t>(h) * kPage + i % kPage;
}

bool PixelPages::rebuild(size_t pixels) {
  held_of.assign((pixels + kPage - 1) / kPage, -1);
  for (size_t h = 0; h < grid_page.size(); ++h) {
    const int p = grid_page[h];
    if (p < 0 || static_cast<size_t>(p) >= held_of.size() || held_of[static_cast<size_t>(p)] >= 0) return false;
    held_of[static_cast<size_t>(p)] = static_cast<int>(h);
  }
  return true;
}

PeakMaps::PeakMaps(const PeakGrid& g) : grid(g), pages(g.size()) {}

size_t PeakMaps::slot(size_t i) {
  bool added = false;
  const size_t s = pages.hold(i, added);
  if (added) {
    const size_t n = pages.grid_page.size() * PixelPages::kPage;
    thickness.resize(n, 0);
    for (auto* v : {&speed, &pressure, &energy, &arrival}) v->resize(n, std::nan(""));
    reach.resize(n, 0);
  }
  return s;
}

size_t PeakMaps::bytes() const {
  size_t b = pages.bytes() + reach.capacity();
  for (const auto* v : {&thickness, &speed, &pressure, &energy, &arrival}) b += v->capacity() * sizeof(double);
  return b;
}

InstantSample::InstantSample(size_t n) : pages(n) {}

size_t InstantSample::entry(size_t i) {
  bool added = false;
  const size_t s = pages.hold(i, added);
  if (added) entry_of.resize(pages.grid_page.size() * PixelPages::kPage, -1);
  int& e = entry_of[s];
  if (e < 0) {
    e = static_cast<int>(touched.size());
    touched.push_back(i);
    for (auto* v : {&thickness, &energy, &speed, &pressure}) v->push_back(0);
  }
  return static_cast<size_t>(e);
}

void InstantSample::clear() {
  for (size_t i : touched) entry_of[pages.find(i)] = -1;
  touched.clear();
  for (auto* v : {&thickness, &energy, &speed, &pressure}) v->clear();
}

size_t InstantSample::bytes() const {
  size_t b = pages.bytes() + entry_of.capacity() * sizeof(int) + touched.capacity() * sizeof(size_t);
  for (const auto* v : {&thickness, &energy, &speed, &pressure}) b += v->capacity() * sizeof(double);
  return b;
}

void sample_lines(const BlockInstant* blocks, size_t count, const Terrain& terrain, const PeakGrid& g, int samples,
                  InstantSample& out) {
  // samples x samples vertical lines per pixel through the block polyhedron, the part above the
  // terrain; point speeds from the rigid motion at the ends and the middle of each inside interval
  // (|v|^2 is quadratic along a line, so Simpson's rule integrates it exactly and its largest
  // value is at an end).
  const double wt = 1.0 / (static_cast<double>(samples) * samples);
  for (size_t n = 0; n < count; ++n) {
    const BlockInstant& b = blocks[n];
    const std::vector<Vec3>& v = *b.vertices;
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
            vertical_intervals(v, *b.faces, x, y, out.cross, out.intervals);
            for (auto [z0, z1] : out.intervals) {
              z0 = std::max(z0, zt);
              if (z1 <= z0) continue;
              auto speed2 = [&](double z) { return (b.v + b.w.cross(Vec3(x, y, z) - b.centroid)).squaredNorm(); };
              const double s0 = speed2(z0), sm = speed2(0.5 * (z0 + z1)), s1 = speed2(z1);
              th += wt * (z1 - z0);
              ke += wt * 0.5 * b.density * (z1 - z0) / 6 * (s0 + 4 * sm + s1);
              vmax = std::max({vmax, std::sqrt(s0), std::sqrt(s1)});
            }
          }
        if (vmax < 0) continue;  // no material over this pixel
        const size_t k = out.entry(i);
        out.thickness[k] += th;
        out.energy[k] += ke;
        out.speed[k] = std::max(out.speed[k], vmax);
        out.pressure[k] = std::max(out.pressure[k], 0.5 * b.density * vmax * vmax);
      }
  }
}

void add_lines(PeakMaps& m, const InstantSample& s, double time) {
  for (size_t k = 0; k < s.touched.size(); ++k) {
    if (!(s.thickness[k] > 0)) continue;
    const size_t i = m.slot(s.touched[k]);
    peak(m.thickness[i], s.thickness[k]);
    peak(m.speed[i], s.speed[k]);
    peak(m.pressure[i], s.pressure[k]);
    peak(m.energy[i], s.energy[k]);
    if (!(m.arrival[i] <= time)) m.arrival[i] = time;
    m.reach[i] = 1;
  }
}

double add_vertices(PeakMaps& m, const std::vector<BlockInstant>& blocks, double time) {
  const PeakGrid& g = m.grid;
  double vmax = 0;
  for (const BlockInstant& b : blocks)
    for (const Vec3& p0 : *b.vertices) {
      const double s = vertex_speed(b, p0);
      vmax = std::max(vmax, s);
      if (g.ncols == 0) continue;
      // a vertex on a pixel edge counts for the pixel on the block's side of it
      const Vec3 p = p0 + 1e-9 * (b.centroid - p0);
      const long col = static_cast<long>(std::floor((p.x() - g.x_left) / g.cell));
      const long row = static_cast<long>(std::floor((g.y_top - p.y()) / g.cell));
      if (col < 0 || row < 0 || col >= g.ncols || row >= g.nrows) continue;
      const size_t i = m.slot(static_cast<size_t>(row) * g.ncols + static_cast<size_t>(col));
      peak(m.speed[i], s);
      peak(m.pressure[i], 0.5 * b.density * s * s);
      if (!(m.energy[i] >= 0)) m.energy[i] = 0;
      if (!(m.arrival[i] <= time)) m.arrival[i] = time;
      m.reach[i] = 1;
    }
  return vmax;
}

PeakAccumulator make_peak_accumulator(const Simulation& sim) {
  PeakAccumulator acc;
  for (const BlockState& b : sim.blocks()) acc.density.push_back(b.density);
  acc.sampled_vertices.resize(sim.blocks().size());
  acc.sampled_speed.assign(sim.blocks().size(), 0);
  acc.full_vertices.resize(sim.blocks().size());
  acc.instants.reserve(sim.blocks().size());
  const std::optional<Terrain>& t = sim.scene().terrain;
  if (!t) return acc;
  std::vector<const std::vector<Vec3>*> start;
  for (const BlockState& b : sim.blocks()) start.push_back(&b.shape.vertices);
  acc.active = true;
  acc.maps = PeakMaps(peak_grid(t->grid, default_raster_split(t->grid.cell_size, start)));
  acc.scratch = InstantSample(acc.maps.grid.size());

  return acc;
}

namespace {

double largest_vertex_speed(const BlockInstant& b) {
  double s = 0;
  for (const Vec3& p : *b.vertices) s = std::max(s, vertex_speed(b, p));
  return s;
}

/// Line-samples block b again: the peaks of speed, pressure, arrival and reach over the pixels
/// it covers (maxima and a minimum, so blocks may be sampled at different steps).
void resample_block(PeakAccumulator& acc, const Terrain& terrain, const std::vector<BlockInstant>& blocks, size_t b,
                    double time) {
  PeakMaps& m = acc.maps;
  InstantSample& s = acc.scratch;
  s.clear();
  sample_lines(&blocks[b], 1, terrain, m.grid, kPeakSamples, s);
  for (size_t k = 0; k < s.touched.size(); ++k) {
    if (!(s.thickness[k] > 0)) continue;
    const size_t i = m.slot(s.touched[k]);
    peak(m.speed[i], s.speed[k]);
    peak(m.pressure[i], s.pressure[k]);
    if (!(m.arrival[i] <= time)) m.arrival[i] = time;
    m.reach[i] = 1;
    if (!(m.energy[i] >= 0)) m.energy[i] = 0;
  }
  acc.sampled_vertices[b] = *blocks[b].vertices;
  acc.sampled_speed[b] = largest_vertex_speed(blocks[b]);
  ++acc.line_samples;
}

bool moved(const std::vector<Vec3>& now, const std::vector<Vec3>& then, double move2) {
  if (then.size() != now.size()) return true;
  for (size_t k = 0; k < now.size(); ++k)
    if ((now[k] - then[k]).head<2>().squaredNorm() > move2) return true;
  return false;
}

}  // namespace

double accumulate_peaks(PeakAccumulator& acc, const Simulation& sim, bool force) {
  instants(acc, sim, acc.instants);
  const std::vector<BlockInstant>& blocks = acc.instants;
  const double vmax = add_vertices(acc.maps, blocks, sim.time());
  ++acc.steps;
  if (!acc.active) return vmax;
  const Terrain& terrain = *sim.scene().terrain;
  const double move2 = std::pow(kMoveFraction * acc.maps.grid.cell, 2);
  // Thickness and kinetic energy per area add up over the blocks over a pixel: they are taken
  // from all blocks at once, when any vertex has moved 1/6 pixel since the last such sampling.
  bool all = force || acc.full_samples == 0;
  for (size_t b = 0; b < blocks.size() && !all; ++b) all = moved(*blocks[b].vertices, acc.full_vertices[b], move2);
  if (all) {
    acc.scratch.clear();
    sample_lines(blocks, terrain, acc.maps.grid, kPeakSamples, acc.scratch);
    add_lines(acc.maps, acc.scratch, sim.time());
    ++acc.full_samples;
    acc.line_samples += static_cast<long>(blocks.size());
    for (size_t b = 0; b < blocks.size(); ++b) {
      acc.full_vertices[b] = acc.sampled_vertices[b] = *blocks[b].vertices;
      acc.sampled_speed[b] = largest_vertex_speed(blocks[b]);
    }
    return vmax;
  }
  // Speeds inside the blocks: one block at a time, when its speed has changed by 2 %.
  for (size_t b = 0; b < blocks.size(); ++b) {
    const double s = largest_vertex_speed(blocks[b]);
    if (std::abs(s - acc.sampled_speed[b]) > kSpeedChange * std::max(acc.sampled_speed[b], kSpeedFloor))
      resample_block(acc, terrain, blocks, b, sim.time());
  }
  return vmax;
}

std::string peaks_line(const PeakAccumulator& acc) {
  nlohmann::json j;
  const PeakGrid& g = acc.maps.grid;
  j["type"] = "peaks";
  j["split"] = g.split;
  j["cell_size"] = g.cell;
  j["ncols"] = g.ncols;
  j["nrows"] = g.nrows;
  j["steps"] = acc.steps;
  j["line_samples"] = acc.line_samples;
  j["full_samples"] = acc.full_samples;
  nlohmann::json px = nlohmann::json::array();
  const PeakMaps& m = acc.maps;
  m.for_each_reached([&](size_t i, size_t s) {
    px.push_back({i, m.thickness[s], m.speed[s], m.pressure[s], m.energy[s], m.arrival[s]});
  });
  j["pixels"] = px;
  return j.dump();
}

}  // namespace dda
