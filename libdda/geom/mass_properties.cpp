#include "geom/polyhedron.h"

namespace dda {

// Formulation section 2: every face is fanned from its first vertex into triangles (a, b, c);
// each triangle with the reference point o is a signed tetrahedron. Summing over the boundary is
// the divergence theorem, so the result is exact for concave blocks and non-convex planar faces.
MassProperties mass_properties(const Polyhedron& p) {
  MassProperties mp;
  if (p.vertices.empty()) return mp;
  Vec3 o = Vec3::Zero();
  for (const Vec3& v : p.vertices) o += v;
  o /= static_cast<double>(p.vertices.size());  // local reference keeps map-sized coordinates exact

  double V = 0;
  Vec3 m1 = Vec3::Zero();
  Mat3 m2 = Mat3::Zero();
  for (const auto& f : p.faces) {
    if (f.size() < 3) continue;
    const Vec3 a = p.vertices[f[0]] - o;
    for (size_t k = 1; k + 1 < f.size(); ++k) {
      const Vec3 b = p.vertices[f[k]] - o, c = p.vertices[f[k + 1]] - o;
      const double vt = a.dot(b.cross(c)) / 6.0;
      const Vec3 s = a + b + c;
      V += vt;
      m1 += vt * s / 4.0;
      m2 += vt / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
  }
  mp.volume = V;
  if (V == 0) return mp;
  const Vec3 c = m1 / V;
  mp.centroid = o + c;
  mp.second_moments = m2 - V * c * c.transpose();
  return mp;
}

Vec3 face_normal(const Polyhedron& p, int f) {
  const auto& loop = p.faces[static_cast<size_t>(f)];
  return loop_normal(loop.size(), [&](size_t k) -> const Vec3& { return p.vertices[loop[k]]; });
}

}  // namespace dda
