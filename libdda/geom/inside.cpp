#include "geom/inside.h"

#include <algorithm>
#include <cmath>

namespace dda {

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double winding_number(const Polyhedron& poly, const Vec3& p) {
  double w = 0;
  for (const auto& f : poly.faces) {
    const Vec3 a = poly.vertices[f[0]] - p;
    for (size_t k = 1; k + 1 < f.size(); ++k) {
      const Vec3 b = poly.vertices[f[k]] - p, c = poly.vertices[f[k + 1]] - p;
      const double la = a.norm(), lb = b.norm(), lc = c.norm();
      const double num = a.dot(b.cross(c));
      const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
      w += 2 * std::atan2(num, den);  // solid angle (Van Oosterom and Strackee)
    }
  }
  return w / (4 * 3.14159265358979323846);
}

double distance_to_boundary(const Polyhedron& poly, const Vec3& p) {
  double best = 1e300;
  for (const auto& f : poly.faces) {
    const Vec3& a = poly.vertices[f[0]];
    for (size_t k = 1; k + 1 < f.size(); ++k)
      best = std::min(best, (closest_on_triangle(p, a, poly.vertices[f[k]], poly.vertices[f[k + 1]]) - p).norm());
  }
  return best;
}

}  // namespace dda
