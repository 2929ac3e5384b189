#pragma once
// The plane cutter's frame (internal to libdda/cut): the vertex pool of the mass (top and bottom
// of every OBT vertex of it, then the vertices the cuts make), the planes of every family with
// those moved off the mass's vertices, and the labels (which slab of every family, and which
// column, a point lies in). The stages of cut/mass_cutter.cpp share these.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "cut/mass_cutter.h"
#include "model/obt_grid.h"

namespace dda::mass_cut {

inline bool in_mass(const ObtGrid& g, const MassSurfaces& s, int c, int r) {
  return c >= 0 && r >= 0 && c < g.ncols && r < g.nrows && s.cell_in[static_cast<size_t>(c) * g.nrows + r];
}

/// Calls f(v) for the OBT vertex id of each corner of each cell of the mass (corners repeat),
/// cells by column then row, corners (0,0), (0,1), (1,0), (1,1).
template <class F>
void for_mass_corners(const ObtGrid& g, const MassSurfaces& s, F&& f) {
  for (int c = 0; c < g.ncols; ++c)
    for (int r = 0; r < g.nrows; ++r) {
      if (!in_mass(g, s, c, r)) continue;
      for (int dc = 0; dc <= 1; ++dc)
        for (int dr = 0; dr <= 1; ++dr) f(c + dc, r + dr, g.vertex_id(c + dc, r + dr));
    }
}

/// Top (2 v) and bottom (2 v + 1) of every OBT vertex v of the mass; the cuts append their vertices.
struct VertexPool {
  std::vector<Vec3> V;
  double zlo = 1e300, zhi = -1e300;
  double eps = 0;  ///< distance within which a vertex lies on a plane
};
/// Throws InputError when the mass has no cell.
VertexPool mass_vertices(const ObtGrid& g, const MassSurfaces& s);

/// Plane k of family f: n . x = d0 + k spacing, or the moved value where it passed too near a
/// vertex of the mass (kmin: the smallest plane index of each family over the mass).
struct Planes {
  std::vector<PlaneFamily> families;
  std::vector<long> kmin;
  std::vector<std::vector<double>> moved;  ///< per family, the plane values from kmin on
  double value(int family, long k) const {
    const PlaneFamily& f = families[static_cast<size_t>(family)];
    const auto& dv = moved[static_cast<size_t>(family)];
    const long i = k - kmin[static_cast<size_t>(family)];
    if (i >= 0 && i < static_cast<long>(dv.size())) return dv[static_cast<size_t>(i)];
    return f.d0 + static_cast<double>(k) * f.spacing;
  }
};
/// The planes, with each one that passes within 1e-4 cell of a vertex of the mass, or of a point
/// where an earlier family's plane crosses a prism edge, moved off it; counts the moves in res.
Planes place_planes(const ObtGrid& g, const MassSurfaces& s, const std::vector<PlaneFamily>& families,
                    const VertexPool& pool, MassCutResult& res);

/// Labels: one number per cell of all plane families (and of the column grid), in order of first use.
class Labels {
 public:
  Labels(const ObtGrid& g, const Planes& planes, int column_cells) : g_(g), planes_(planes), column_cells_(column_cells) {}
  /// The label of the cell a point lies in (throws InputError past 2^24 planes or columns).
  int at(const Vec3& c);

 private:
  struct Key {
    std::uint64_t a, b;
    bool operator==(const Key& o) const { return a == o.a && b == o.b; }
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      std::uint64_t h = k.a * 0x9E3779B97F4A7C15ULL ^ (k.b + 0x632BE59BD9B4E019ULL + (k.a << 6) + (k.a >> 2));
      return static_cast<size_t>(h ^ (h >> 29));
    }
  };
  const ObtGrid& g_;
  const Planes& planes_;
  int column_cells_;
  std::unordered_map<Key, int, KeyHash> labels_;
};

}  // namespace dda::mass_cut
