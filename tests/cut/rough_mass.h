#pragma once
// A rough random mass for the plane cutter's tests (test_cut_planes.cpp, test_cut_determinism.cpp):
// a 16 x 14-cell OBT of 2.5 m, a rough slope (2 m noise), a rough slip surface 1-9 m under it that
// reaches the ground in places (a draw below 0 gives zero thickness), and about 90 % of the inner
// 12 x 10 cells in the mass. Draws from rng in a fixed order, so that a seed gives one mass.
#include <random>

#include "cut/mass_cutter.h"
#include "model/obt_grid.h"

namespace cut_check {

struct RoughMass {
  dda::ObtGrid grid;
  dda::MassSurfaces mass;
};

inline RoughMass rough_mass(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  RoughMass rm;
  dda::ObtGrid& g = rm.grid;
  g.ncols = 16;
  g.nrows = 14;
  g.cell_size = 2.5;
  dda::MassSurfaces& m = rm.mass;
  m.top.resize(static_cast<size_t>(g.vertex_count()));
  m.bottom.resize(m.top.size());
  for (int c = 0; c <= g.ncols; ++c)
    for (int r = 0; r <= g.nrows; ++r) {
      const size_t v = static_cast<size_t>(g.vertex_id(c, r));
      m.top[v] = 50 - 0.4 * g.vertex_x(c) + 2 * u(rng);
      const double d = -1 + 10 * u(rng);
      m.bottom[v] = d <= 0 ? m.top[v] : m.top[v] - d;
    }
  m.cell_in.assign(static_cast<size_t>(g.ncols) * g.nrows, 0);
  for (int c = 2; c < 14; ++c)
    for (int r = 2; r < 12; ++r) m.cell_in[static_cast<size_t>(c) * g.nrows + r] = u(rng) < 0.9;
  return rm;
}

}  // namespace cut_check
