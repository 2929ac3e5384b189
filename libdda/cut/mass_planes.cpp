// The plane cutter's frame: the vertex pool of the mass, the planes moved off its vertices, and
// the labels of the cells of the planes (cut/mass_planes.h).
#include "cut/mass_planes.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "util/error.h"

namespace dda::mass_cut {

VertexPool mass_vertices(const ObtGrid& g, const MassSurfaces& s) {
  VertexPool pool;
  pool.V.assign(static_cast<size_t>(2) * static_cast<size_t>(g.vertex_count()), Vec3::Zero());
  bool any = false;
  for_mass_corners(g, s, [&](int c, int r, int v) {
    const double zt = s.top[static_cast<size_t>(v)], zb = s.bottom[static_cast<size_t>(v)];
    if (!(zb <= zt)) throw std::logic_error("cut_mass: bottom above top");
    pool.V[static_cast<size_t>(2 * v)] = Vec3(g.vertex_x(c), g.vertex_y(r), zt);
    pool.V[static_cast<size_t>(2 * v + 1)] = Vec3(g.vertex_x(c), g.vertex_y(r), zb);
    pool.zlo = std::min(pool.zlo, zb);
    pool.zhi = std::max(pool.zhi, zt);
    any = true;
  });
  if (!any) throw InputError("cutblocks: the source area selects no OBT cell");
  pool.eps = 1e-9 * std::max(g.cell_size, pool.zhi - pool.zlo);
  return pool;
}

// A plane that passes within a small distance of a vertex of the mass (but not through it) would
// cut off pieces with sub-millimetre faces, which are not valid polyhedra. Such a plane is moved
// along its normal, by the smallest multiple of that distance that clears every vertex.
Planes place_planes(const ObtGrid& g, const MassSurfaces& s, const std::vector<PlaneFamily>& families,
                    const VertexPool& pool, MassCutResult& res) {
  const std::vector<Vec3>& V = pool.V;
  const double eps = pool.eps;
  Planes planes;
  planes.families = families;
  // Smallest plane index of each family over the mass (label offsets).
  for (const PlaneFamily& f : families) {
    double lo = 1e300;
    for_mass_corners(g, s, [&](int, int, int v) {
      for (int z = 0; z < 2; ++z) lo = std::min(lo, f.n.dot(V[static_cast<size_t>(2 * v + z)]));
    });
    planes.kmin.push_back(static_cast<long>(std::floor((lo - f.d0) / f.spacing)) - 1);
  }
  const double clear = 1e-4 * g.cell_size;
  constexpr int kSteps = 100;                // moves of up to kSteps * clear
  const double window = (kSteps + 1) * clear;  // points farther from a plane never matter to it
  planes.moved.assign(families.size(), {});
  for (size_t fi = 0; fi < families.size(); ++fi) {
    const PlaneFamily& f = families[fi];
    const long kmin = planes.kmin[fi];
    double hi = -1e300;
    for_mass_corners(g, s, [&](int, int, int v) {
      for (int z = 0; z < 2; ++z) hi = std::max(hi, f.n.dot(V[static_cast<size_t>(2 * v + z)]));
    });
    const long k1 = static_cast<long>(std::ceil((hi - f.d0) / f.spacing)) + 1;
    const long nk = k1 - kmin + 1;
    // Projections near each nominal plane: the mass's vertices ...
    std::vector<std::vector<double>> near(static_cast<size_t>(nk));
    auto note = [&](double p) {
      const long ka = std::max(kmin, static_cast<long>(std::ceil((p - window - f.d0) / f.spacing)));
      const long kb = std::min(k1, static_cast<long>(std::floor((p + window - f.d0) / f.spacing)));
      for (long k = ka; k <= kb; ++k) near[static_cast<size_t>(k - kmin)].push_back(p);
    };
    for_mass_corners(g, s, [&](int, int, int v) {
      for (int z = 0; z < 2; ++z) note(f.n.dot(V[static_cast<size_t>(2 * v + z)]));
    });
    // ... and the points where the planes of the sets placed before cross the prisms' edges (two
    // planes crossing an edge a hair apart would leave a sub-millimetre face there).
    for (size_t e = 0; e < fi; ++e) {
      const PlaneFamily& fe = families[e];
      auto edge = [&](int a, int b) {
        const Vec3 &A = V[static_cast<size_t>(a)], &B = V[static_cast<size_t>(b)];
        const double pa = fe.n.dot(A), pb = fe.n.dot(B);
        const long k0 = static_cast<long>(std::floor((std::min(pa, pb) - fe.d0) / fe.spacing)) - 1;
        const long k1e = static_cast<long>(std::ceil((std::max(pa, pb) - fe.d0) / fe.spacing)) + 1;
        for (long k = k0; k <= k1e; ++k) {
          const double d = planes.value(static_cast<int>(e), k);
          const double sa = pa - d, sb = pb - d;
          if (!((sa > eps && sb < -eps) || (sa < -eps && sb > eps))) continue;
          note(f.n.dot(A + (sa / (sa - sb)) * (B - A)));
        }
      };
      for (int c = 0; c < g.ncols; ++c)
        for (int r = 0; r < g.nrows; ++r) {
          if (!in_mass(g, s, c, r)) continue;
          const int q[4] = {g.vertex_id(c, r), g.vertex_id(c + 1, r), g.vertex_id(c + 1, r + 1), g.vertex_id(c, r + 1)};
          for (int z = 0; z < 2; ++z) {
            for (int i = 0; i < 4; ++i) edge(2 * q[i] + z, 2 * q[(i + 1) % 4] + z);  // cell edges
            edge(2 * q[0] + z, 2 * q[2] + z);                                          // diagonal
          }
          for (int i = 0; i < 4; ++i) edge(2 * q[i], 2 * q[i] + 1);  // vertical edges
        }
    }
    auto& dv = planes.moved[fi];
    for (long k = kmin; k <= k1; ++k) {
      std::vector<double>& pts = near[static_cast<size_t>(k - kmin)];
      std::sort(pts.begin(), pts.end());
      auto nearest = [&](double d) {  // distance from d to the nearest point
        auto it = std::lower_bound(pts.begin(), pts.end(), d);
        double best = 1e300;
        if (it != pts.end()) best = *it - d;
        if (it != pts.begin()) best = std::min(best, d - *(it - 1));
        return best;
      };
      const double d = f.d0 + static_cast<double>(k) * f.spacing;
      double chosen = d;
      const double gap = nearest(d);
      if (gap > eps && gap < clear) {
        for (int t = 1; t <= kSteps; ++t) {
          if (nearest(d + t * clear) >= clear) { chosen = d + t * clear; break; }
          if (nearest(d - t * clear) >= clear) { chosen = d - t * clear; break; }
        }
      }
      if (chosen != d) {
        ++res.planes_moved;
        res.largest_move = std::max(res.largest_move, std::abs(chosen - d));
      }
      dv.push_back(chosen);
    }
  }
  return planes;
}

int Labels::at(const Vec3& c) {
  // Up to 5 dimensions of 24 bits: plane families, then the column grid.
  std::uint64_t a = 0, b = 0;
  int dim = 0;
  auto put = [&](long idx) {
    if (idx < 0 || idx >= (1L << 24)) throw InputError("cutblocks: too many planes or columns across the source (more than 16 million)");
    if (dim < 2) a |= static_cast<std::uint64_t>(idx) << (24 * dim);
    else b |= static_cast<std::uint64_t>(idx) << (24 * (dim - 2));
    ++dim;
  };
  for (size_t f = 0; f < planes_.families.size(); ++f) {
    const PlaneFamily& pf = planes_.families[f];
    const double p = pf.n.dot(c);
    long k = static_cast<long>(std::floor((p - pf.d0) / pf.spacing));
    // the planes may have moved a little: step to the slab between the actual planes k and k + 1
    while (planes_.value(static_cast<int>(f), k) > p) --k;
    while (planes_.value(static_cast<int>(f), k + 1) <= p) ++k;
    put(k - planes_.kmin[f]);
  }
  if (column_cells_ > 0) {
    const double w = column_cells_ * g_.cell_size;
    put(static_cast<long>(std::floor((c.x() - g_.x0) / w)));
    put(static_cast<long>(std::floor((c.y() - g_.y0) / w)));
  }
  const auto it = labels_.emplace(Key{a, b}, static_cast<int>(labels_.size())).first;
  return it->second;
}

}  // namespace dda::mass_cut
