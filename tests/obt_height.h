#pragma once
// The exact height of an OBT's top at (x, y): the plane of the cell's triangle under the point
// (v00, v10, v11 or v00, v11, v01), for tests that set blocks at a gap over the terrain.
#include <algorithm>
#include <cmath>

#include "model/scene.h"

namespace dda {

inline double obt_top_z(const Terrain& t, double x, double y) {
  const ObtGrid& g = t.grid;
  const double fx = (x - g.x0) / g.cell_size, fy = (y - g.y0) / g.cell_size;
  const int c = std::clamp(static_cast<int>(std::floor(fx)), 0, g.ncols - 1);
  const int r = std::clamp(static_cast<int>(std::floor(fy)), 0, g.nrows - 1);
  const double u = fx - c, v = fy - r;
  const double z00 = t.z[g.vertex_id(c, r)], z10 = t.z[g.vertex_id(c + 1, r)];
  const double z11 = t.z[g.vertex_id(c + 1, r + 1)], z01 = t.z[g.vertex_id(c, r + 1)];
  if (u >= v) return z00 + u * (z10 - z00) + v * (z11 - z10);  // triangle (v00, v10, v11)
  return z00 + v * (z01 - z00) + u * (z11 - z01);                // triangle (v00, v11, v01)
}

}  // namespace dda
