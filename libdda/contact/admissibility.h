#pragma once
// Admissibility cones (contact-detection.md 4.1 step 6, 4.2, 6): the exterior normal wedge of a
// convex edge, and the star of a vertex (its edges) lying on one side of a plane. Inline: every
// V-F, V-E, V-V and E-E test asks them.
#include <array>

#include "contact/block_frame.h"
#include "contact/primitives.h"

namespace dda {

/// n in the exterior normal wedge of convex edge e (within eps_adm): not in front of the in-face
/// directions w1, w2 that point from the edge into its two faces.
inline bool in_cone(const BlockFrame& F, int e, const Vec3& n, double eps_adm) {
  return n.dot(F.edge_w1[e]) <= eps_adm && n.dot(F.edge_w2[e]) <= eps_adm;
}

/// The edge vector of e (from its lower to its higher vertex id).
inline Vec3 edge_vector(const BlockFrame& F, int e) {
  const Topology& T = *F.topo;
  return F.shape->vertices[T.edge_v[e][1]] - F.shape->vertices[T.edge_v[e][0]];
}

/// The unit mean of the normals of edge e's two faces.
inline Vec3 edge_mid_normal(const BlockFrame& F, int e) {
  const Topology& T = *F.topo;
  return (F.face_n[T.edge_f[e][0]] + F.face_n[T.edge_f[e][1]]).normalized();
}

/// Every edge of A at vertex p lies on the +n side (sign +1) or the -n side (sign -1), an edge u
/// pointing through the plane by up to eps |u| allowed.
inline bool star_side(const BlockFrame& A, int p, const Vec3& n, double sign, double eps) {
  const Topology& T = *A.topo;
  const Vec3& P = A.shape->vertices[p];
  for (int k = T.vedge_offset[p]; k < T.vedge_offset[p + 1]; ++k) {
    const int e = T.vedges[k];
    const Vec3 u = A.shape->vertices[other_end(T, e, p)] - P;
    if (sign * n.dot(u) < -eps * u.norm()) return false;
  }
  return true;
}

/// The edges of A at vertex p, as vectors from p with their admissibility thresholds, computed
/// once per vertex for the many planes of a V-E / V-V (the same arithmetic as star_side, so the
/// answers are identical).
struct Star {
  static constexpr int kMax = 32;
  const BlockFrame* A = nullptr;
  int p = -1, n = 0;
  bool big = false;  // more than kMax edges: fall back to star_side
  double eps = 0;
  std::array<Vec3, kMax> u;
  std::array<double, kMax> thr;  // -eps |u|
  Star(const BlockFrame& F, int v, double e) : A(&F), p(v), eps(e) {
    const Topology& T = *F.topo;
    const Vec3& P = F.shape->vertices[v];
    const int k0 = T.vedge_offset[v], k1 = T.vedge_offset[v + 1];
    if (k1 - k0 > kMax) {
      big = true;
      return;
    }
    for (int k = k0; k < k1; ++k) {
      u[n] = F.shape->vertices[other_end(T, T.vedges[k], v)] - P;
      thr[n] = -eps * u[n].norm();
      ++n;
    }
  }
  bool side(const Vec3& nv, double sign) const {
    if (big) return star_side(*A, p, nv, sign, eps);
    for (int k = 0; k < n; ++k)
      if (sign * nv.dot(u[k]) < thr[k]) return false;
    return true;
  }
};

}  // namespace dda
