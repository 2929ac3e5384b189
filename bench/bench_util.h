#pragma once
// Small helpers shared by the bench programs: repeated timing with median/min, the load average,
// peak memory, and a synthetic rough terrain whose local shape does not depend on its extent.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "model/scene.h"

namespace bench {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Timing {
  double median = 0, min = 0;  // s per call
  int reps = 0;
};

/// Calls fn() until it ran at least min_reps times and min_seconds in total (or max_reps times);
/// before() runs ahead of each call, untimed.
template <class F, class B>
Timing time_calls(F&& fn, B&& before, int min_reps, double min_seconds, int max_reps) {
  std::vector<double> t;
  const auto start = Clock::now();
  while (static_cast<int>(t.size()) < max_reps &&
         (static_cast<int>(t.size()) < min_reps || seconds_since(start) < min_seconds)) {
    before();
    const auto t0 = Clock::now();
    fn();
    t.push_back(seconds_since(t0));
  }
  std::sort(t.begin(), t.end());
  Timing r;
  r.reps = static_cast<int>(t.size());
  r.min = t.front();
  r.median = t.size() % 2 ? t[t.size() / 2] : 0.5 * (t[t.size() / 2 - 1] + t[t.size() / 2]);
  return r;
}
template <class F>
Timing time_calls(F&& fn, int min_reps, double min_seconds, int max_reps) {
  return time_calls(fn, [] {}, min_reps, min_seconds, max_reps);
}

/// Evicts the CPU caches by writing and reading a 64 MiB buffer (what a simulation step's assembly
/// and solve do between two detections, roughly).
inline void evict_caches() {
  static std::vector<std::uint64_t> buf(8u << 20);
  static std::uint64_t salt = 0;
  ++salt;
  std::uint64_t acc = 0;
  for (size_t k = 0; k < buf.size(); k += 8) {
    buf[k] += salt;
    acc += buf[k];
  }
  static volatile std::uint64_t sink;
  sink = acc;
  (void)sink;  // read back: the compiler keeps the loop, and does not warn about an unread store
}

inline std::string load_average() {
  double l[3] = {0, 0, 0};
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf %lf %lf", &l[0], &l[1], &l[2]) != 3) l[0] = l[1] = l[2] = -1;
    std::fclose(f);
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f %.2f %.2f", l[0], l[1], l[2]);
  return buf;
}

/// Peak resident set size of this process (getrusage ru_maxrss), MiB.
inline double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux: kB
}

/// Deterministic noise in [0, 1) from integer grid coordinates.
inline double hash01(long i, long j) {
  std::uint64_t h = static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull ^
                    (static_cast<std::uint64_t>(j) + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

/// A rough inclined terrain of ncols x nrows cells of size dl whose grid lines sit at integer
/// multiples of dl in model coordinates (x0 = -(ncols/2) dl, y0 = -(nrows/2) dl) and whose elevation
/// is a function of the world grid index only: the terrain around the origin is the same for any
/// extent. z = slope x + waves + noise; base 20 m below the lowest point.
inline dda::Terrain rough_terrain(int ncols, int nrows, double dl, double slope, double wave_amp,
                                  double noise_amp) {
  dda::Terrain t;
  t.grid.ncols = ncols;
  t.grid.nrows = nrows;
  t.grid.cell_size = dl;
  t.grid.x0 = -(ncols / 2) * dl;
  t.grid.y0 = -(nrows / 2) * dl;
  t.z.resize(static_cast<size_t>(t.grid.vertex_count()));
  double zmin = 1e300;
  for (int c = 0; c <= ncols; ++c)
    for (int r = 0; r <= nrows; ++r) {
      const long i = c - ncols / 2, j = r - nrows / 2;
      const double x = i * dl, y = j * dl;
      const double z = slope * x + wave_amp * std::sin(x / 23.0) * std::cos(y / 17.0) +
                       noise_amp * (hash01(i, j) - 0.5);
      t.z[t.grid.vertex_id(c, r)] = z;
      zmin = std::min(zmin, z);
    }
  t.base_z = std::floor(zmin - 20);
  return t;  // shape left empty, as read_blk leaves it: the run holds the OBT as its grid
}

/// Elevation of the triangulated top surface at (x, y) (triangles (v00,v10,v11) and (v00,v11,v01)).
inline double surface_z(const dda::Terrain& t, double x, double y) {
  const dda::ObtGrid& g = t.grid;
  const double fx = (x - g.x0) / g.cell_size, fy = (y - g.y0) / g.cell_size;
  const int c = std::clamp(static_cast<int>(std::floor(fx)), 0, g.ncols - 1);
  const int r = std::clamp(static_cast<int>(std::floor(fy)), 0, g.nrows - 1);
  const double u = fx - c, v = fy - r;
  const double z00 = t.z[g.vertex_id(c, r)], z10 = t.z[g.vertex_id(c + 1, r)];
  const double z01 = t.z[g.vertex_id(c, r + 1)], z11 = t.z[g.vertex_id(c + 1, r + 1)];
  return u >= v ? z00 + u * (z10 - z00) + v * (z11 - z10) : z00 + v * (z01 - z00) + u * (z11 - z01);
}

/// Axis-aligned box [0,lx] x [0,ly] x [0,lz] centred at the origin.
inline dda::Polyhedron centred_box(double lx, double ly, double lz) {
  dda::Polyhedron p;
  const double a = lx / 2, b = ly / 2, c = lz / 2;
  p.vertices = {{-a, -b, -c}, {a, -b, -c}, {a, b, -c}, {-a, b, -c}, {-a, -b, c}, {a, -b, c}, {a, b, c}, {-a, b, c}};
  p.faces = {{3, 2, 1, 0}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  return p;
}

/// Lowest vertical gap between p's vertices and the terrain surface.
inline double lowest_gap(const dda::Terrain& t, const dda::Polyhedron& p) {
  double g = 1e300;
  for (const auto& v : p.vertices) g = std::min(g, v.z() - surface_z(t, v.x(), v.y()));
  return g;
}

}  // namespace bench
