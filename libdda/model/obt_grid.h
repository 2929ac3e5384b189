#pragma once
// The ordered blocky topography (OBT) grid descriptor and its numbering (paper Fig. 4-5, eq. 8-9).
//
// The top surface is a regular grid of ncols x nrows square cells of size dl, lower-left corner
// (x0, y0) in model coordinates. Top vertices are numbered continuously column by column along y:
//   vertex(col, row) = first_top_vertex + col * (nrows + 1) + row,  col in [0, ncols], row in [0, nrows]
// Each cell has two triangles, numbered continuously along y:
//   face(col, row, k) = start_fid + 2 * (nrows * col + row) + k,   k in {0, 1}
// Triangle 0 of a cell is (v00, v10, v11), triangle 1 is (v00, v11, v01): the diagonal runs from
// the lower-left to the upper-right corner, both counter-clockwise seen from above.
// (0-based indices here; the paper's eq. 8 uses 1-based cell indices, see cell_range_1based.)
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace dda {

struct ObtGrid {
  double x0 = 0, y0 = 0;    // tmin: lower-left corner, model coordinates (m)
  double cell_size = 1;     // dl (m)
  int ncols = 0;            // cells along x
  int nrows = 0;            // cells along y (the paper's Ycnt)
  int first_top_vertex = 0; // block vertex index of vertex(0, 0)
  int start_fid = 0;        // block face index of face(0, 0, 0) (the paper's StartFid)

  // 64-bit: a hostile header may claim 2^31 - 1 columns. Readers refuse grids whose indices do
  // not fit an int (grid_size_problem) before anything is allocated or indexed.
  long long vertex_count() const { return (static_cast<long long>(ncols) + 1) * (static_cast<long long>(nrows) + 1); }
  long long triangle_count() const { return 2LL * ncols * nrows; }
  double x1() const { return x0 + ncols * cell_size; }  // tmax.x
  double y1() const { return y0 + nrows * cell_size; }  // tmax.y
  int vertex_id(int col, int row) const { return first_top_vertex + col * (nrows + 1) + row; }
  int face_id(int col, int row, int k) const { return start_fid + 2 * (nrows * col + row) + k; }
  double vertex_x(int col) const { return x0 + col * cell_size; }
  double vertex_y(int row) const { return y0 + row * cell_size; }
};

/// Why the grid cannot be used (cell size not > 0 and finite, counts < 1, vertex or face indices
/// past INT_MAX with the 4 base corners and 5 base faces), or "" if it can.
inline std::string grid_size_problem(const ObtGrid& g) {
  constexpr long long kMaxIndex = 2147483647LL;
  if (!(g.cell_size > 0) || !std::isfinite(g.cell_size)) return "cell_size must be a finite number > 0";
  if (!std::isfinite(g.x0) || !std::isfinite(g.y0)) return "x0 and y0 must be finite";
  if (g.ncols < 1 || g.nrows < 1) return "ncols and nrows must be >= 1";
  if (g.first_top_vertex < 0 || g.start_fid < 0) return "first_top_vertex and start_fid must be >= 0";
  if (g.first_top_vertex + g.vertex_count() + 4 > kMaxIndex || g.start_fid + g.triangle_count() + 5 > kMaxIndex)
    return "grid of " + std::to_string(g.ncols) + " x " + std::to_string(g.nrows) +
           " cells is too large (vertex or face numbers past 2^31 - 1)";
  return "";
}

/// Paper eq. (6)-(8): 1-based cell indices of the cover box [bx0,bx1] x [by0,by1] enlarged by ctl
/// and clipped to the OBT extent (eq. 7). Also clamps to [1, ncols] x [1, nrows] so that a box edge
/// lying exactly on the far OBT edge stays inside.
struct CellRange {
  int xcell_min, ycell_min, xcell_max, ycell_max;  // 1-based, inclusive
  bool empty() const { return xcell_min > xcell_max || ycell_min > ycell_max; }
};

inline CellRange cell_range_1based(const ObtGrid& g, double bx0, double by0, double bx1, double by1,
                                   double ctl) {
  bx0 = std::max(bx0 - ctl, g.x0);       // eq. (6), (7)
  by0 = std::max(by0 - ctl, g.y0);
  bx1 = std::min(bx1 + ctl, g.x1());
  by1 = std::min(by1 + ctl, g.y1());
  const double dl = g.cell_size;
  CellRange r;                            // eq. (8)
  r.xcell_min = static_cast<int>(std::floor((bx0 - g.x0 + dl) / dl));
  r.ycell_min = static_cast<int>(std::floor((by0 - g.y0 + dl) / dl));
  r.xcell_max = static_cast<int>(std::floor((bx1 - g.x0 + dl) / dl));
  r.ycell_max = static_cast<int>(std::floor((by1 - g.y0 + dl) / dl));
  r.xcell_min = std::clamp(r.xcell_min, 1, g.ncols);
  r.ycell_min = std::clamp(r.ycell_min, 1, g.nrows);
  r.xcell_max = std::clamp(r.xcell_max, 1, g.ncols);
  r.ycell_max = std::clamp(r.ycell_max, 1, g.nrows);
  if (bx0 > bx1 || by0 > by1) r.xcell_max = r.xcell_min - 1;  // box entirely off the OBT
  return r;
}

/// Paper eq. (9): first and last face index of the candidate range.
inline int fid_min(const ObtGrid& g, const CellRange& r) {
  return g.start_fid + 2 * (g.nrows * (r.xcell_min - 1) + r.ycell_min) - 2;
}
inline int fid_max(const ObtGrid& g, const CellRange& r) {
  return g.start_fid + 2 * (g.nrows * (r.xcell_max - 1) + r.ycell_max) - 1;
}

/// The candidate faces of the cover box: for each column, 2 * (ycell_max - ycell_min + 1)
/// consecutive faces starting at fid_min + column * 2 * nrows (the paper's loop after eq. 9).
inline std::vector<int> candidate_faces(const ObtGrid& g, const CellRange& r) {
  std::vector<int> out;
  if (r.empty()) return out;
  const int first = fid_min(g, r);
  const int icnt = r.xcell_max - r.xcell_min + 1, jcnt = r.ycell_max - r.ycell_min + 1;
  out.reserve(static_cast<size_t>(icnt) * jcnt * 2);
  for (int i = 0; i < icnt; ++i)
    for (int j = 0; j < 2 * jcnt; ++j) out.push_back(first + i * 2 * g.nrows + j);
  return out;
}

}  // namespace dda
