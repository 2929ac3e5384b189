// Vertical lines through closed polyhedra: the inside intervals and the thickness of material
// (the rasters of dda-post and the per-step peaks of dda-run).
#include "geom/vertical_lines.h"

#include <algorithm>
#include <cmath>

namespace dda {

std::vector<std::pair<double, double>> vertical_intervals(const std::vector<Vec3>& vertices,
                                                         const std::vector<std::vector<int>>& faces, double x,
                                                         double y) {
  std::vector<std::pair<double, int>> cross;
  std::vector<std::pair<double, double>> out;
  vertical_intervals(vertices, faces, x, y, cross, out);
  return out;
}

void vertical_intervals(const std::vector<Vec3>& vertices, const std::vector<std::vector<int>>& faces, double x,
                        double y, std::vector<std::pair<double, int>>& cross,
                        std::vector<std::pair<double, double>>& out) {
  cross.clear();
  out.clear();
  // A vertical line exactly through a vertex or an edge would be counted twice or not at all;
  // shift it by a tiny amount that no model geometry is aligned with.
  x += 1.1e-7 * (1 + std::abs(x));
  y += 0.7e-7 * (1 + std::abs(y));
  // Each triangle of a fan (signed, so non-convex planar faces work) crossed by the line is a
  // crossing at height z: into the solid where it faces down, out of it where it faces up.
  // cross: (z, +1 in / -1 out)
  for (const auto& face : faces) {
    if (face.size() < 3) continue;
    const Vec3& a = vertices[static_cast<size_t>(face[0])];
    for (size_t k = 1; k + 1 < face.size(); ++k) {
      const Vec3& b = vertices[static_cast<size_t>(face[k])];
      const Vec3& c = vertices[static_cast<size_t>(face[k + 1])];
      const double area = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
      if (area == 0) continue;
      const double wa = (b.x() - x) * (c.y() - y) - (c.x() - x) * (b.y() - y);
      const double wb = (c.x() - x) * (a.y() - y) - (a.x() - x) * (c.y() - y);
      const double wc = (a.x() - x) * (b.y() - y) - (b.x() - x) * (a.y() - y);
      const bool inside = area > 0 ? (wa >= 0 && wb >= 0 && wc >= 0) : (wa <= 0 && wb <= 0 && wc <= 0);
      if (!inside) continue;
      cross.emplace_back((wa * a.z() + wb * b.z() + wc * c.z()) / area, area > 0 ? -1 : +1);
    }
  }
  std::sort(cross.begin(), cross.end());
  int depth = 0;
  double lo = 0;
  for (const auto& [z, s] : cross) {
    if (depth == 0 && depth + s > 0) lo = z;
    if (depth > 0 && depth + s == 0) out.emplace_back(lo, z);
    depth += s;
  }
}

double vertical_thickness(const std::vector<Vec3>& vertices, const std::vector<std::vector<int>>& faces,
                          double x, double y, double zmin) {
  double sum = 0;
  for (const auto& [lo, hi] : vertical_intervals(vertices, faces, x, y)) sum += std::max(0.0, hi - std::max(lo, zmin));
  return sum;
}

}  // namespace dda
