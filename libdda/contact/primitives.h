#pragma once
// Small geometric primitives of the narrow phase: boxes, point-segment distance, edge ends and
// feature ids. Inline: they sit in the innermost loops.
#include <algorithm>
#include <cstdint>

#include "contact/contact.h"
#include "contact/topology.h"
#include "geom/polyhedron.h"

namespace dda {

/// p in the box [lo, hi] enlarged by m.
inline bool in_box(const Vec3& p, const Vec3& lo, const Vec3& hi, double m) {
  return p.x() >= lo.x() - m && p.x() <= hi.x() + m && p.y() >= lo.y() - m && p.y() <= hi.y() + m &&
         p.z() >= lo.z() - m && p.z() <= hi.z() + m;
}

/// Boxes [alo, ahi] and [blo, bhi] overlap when enlarged by m.
inline bool boxes_overlap(const Vec3& alo, const Vec3& ahi, const Vec3& blo, const Vec3& bhi, double m) {
  return alo.x() <= bhi.x() + m && blo.x() <= ahi.x() + m && alo.y() <= bhi.y() + m && blo.y() <= ahi.y() + m &&
         alo.z() <= bhi.z() + m && blo.z() <= ahi.z() + m;
}

/// Squared distance from y to the segment [a, b].
inline double seg_dist2(const Vec3& y, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  double t = l2 > 0 ? (y - a).dot(ab) / l2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - y).squaredNorm();
}

/// The end of edge e that is not v.
inline int other_end(const Topology& t, int e, int v) { return t.edge_v[e][0] == v ? t.edge_v[e][1] : t.edge_v[e][0]; }

inline Feature vertex_feature(int v) { return Feature{v, -1, false}; }
inline Feature face_feature(int f) { return Feature{f, -1, true}; }
inline Feature edge_feature(const Topology& t, int e) { return Feature{t.edge_v[e][0], t.edge_v[e][1], false}; }

// Names that do not depend on the order of the faces (edge ids follow it): for canonical orders.
/// Edge e by its vertex pair.
inline std::int64_t edge_key(const Topology& t, int e) {
  return (static_cast<std::int64_t>(t.edge_v[e][0]) << 32) | static_cast<std::int64_t>(t.edge_v[e][1]);
}
/// Feature f with a face named by Topology::face_key (vertices and edges are named by vertex ids).
inline Feature canonical_feature(const Topology& t, const Feature& f) {
  if (!f.is_face) return f;
  const std::int64_t k = t.face_key[f.a];
  return Feature{static_cast<int>(k >> 32), static_cast<int>(k & 0xffffffff), true};
}

}  // namespace dda
