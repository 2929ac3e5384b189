#include "contact/point_location.h"

#include <cmath>

#include "contact/admissibility.h"
#include "geom/inside.h"

namespace dda {

bool really_inside(const BlockFrame& F, int f, int e, const Vec3& p, double eps) {
  const Topology& T = *F.topo;
  auto in_front = [&](int g) { return F.face_n[g].dot(p) - F.face_off[g] > eps; };
  if (T.convex) {
    for (int g = 0; g < T.num_faces; ++g)
      if (g != f && in_front(g)) return false;
    return true;
  }
  if (is_small(F)) return winding_number(*F.shape, p) >= 0.5;
  if (f < 0) return !in_front(T.edge_f[e][0]) && !in_front(T.edge_f[e][1]);
  for (int k = T.face_offset[f]; k < T.face_offset[f + 1]; ++k) {
    const int ek = T.face_edges[k];
    if (T.edge_kind[ek] != EdgeKind::Convex) continue;
    if (in_front(T.edge_f[ek][0] == f ? T.edge_f[ek][1] : T.edge_f[ek][0])) return false;
  }
  return true;
}

bool foot_interior(const BlockFrame& F, int f, const Vec3& y, bool penetrating, const NarrowTolerances& tol) {
  const Polyhedron& P = *F.shape;
  const Topology& T = *F.topo;
  const auto& loop = P.faces[f];
  const int m = static_cast<int>(loop.size());
  const Vec3& n = F.face_n[f];
  const double ep2 = tol.eps_pos * tol.eps_pos;
  bool inside = true;
  bool clear = T.face_convex[f];  // more than 2 eps_pos inside every side: no boundary feature near
  const int off = T.face_offset[f];
  if (T.face_convex[f]) {
    for (int k = 0; k < m; ++k) {
      const Vec3& a = P.vertices[loop[k]];
      const double l = F.side_l[off + k];
      if (l == 0) {
        clear = false;
        continue;
      }
      const double s = F.side_c[off + k].dot(y - a);
      if (s < -tol.eps_pos * l) {
        inside = false;
        break;
      }
      if (!(s > 2 * tol.eps_pos * l)) clear = false;
    }
  } else {
    // Crossing number in the plane of the dominant normal component; boundary within eps_pos counts.
    int ax = 0;
    if (std::abs(n.y()) > std::abs(n[ax])) ax = 1;
    if (std::abs(n.z()) > std::abs(n[ax])) ax = 2;
    const int i0 = (ax + 1) % 3, i1 = (ax + 2) % 3;
    bool in = false, onb = false;
    for (int k = 0; k < m; ++k) {
      const Vec3& a = P.vertices[loop[k]];
      const Vec3& b = P.vertices[loop[(k + 1) % m]];
      if (seg_dist2(y, a, b) <= ep2) onb = true;
      if ((a[i1] > y[i1]) != (b[i1] > y[i1])) {
        const double x = a[i0] + (y[i1] - a[i1]) * (b[i0] - a[i0]) / (b[i1] - a[i1]);
        if (x > y[i0]) in = !in;
      }
    }
    inside = in || onb;
  }
  if (!inside) return false;
  if (penetrating || clear) return true;
  for (int k = 0; k < m; ++k) {
    const int v = loop[k];
    if (T.vertex_kind[v] == VertexKind::Convex && (P.vertices[v] - y).squaredNorm() <= ep2) return false;
    if (T.edge_kind[T.face_edges[off + k]] == EdgeKind::Convex &&
        seg_dist2(y, P.vertices[v], P.vertices[loop[(k + 1) % m]]) <= ep2)
      return false;
  }
  return true;
}

bool shallowest_face(const BlockFrame& F, int f, const BlockFrame& A, int v, double d_f, const NarrowTolerances& tol) {
  const Topology& T = *F.topo;
  const Vec3& p = A.shape->vertices[v];
  auto shallower = [&](int g) {
    if (g == f) return false;
    const double d = F.face_n[g].dot(p) - F.face_off[g];
    if (!(d > d_f + tol.eps_pos)) return false;
    // Only a way in for this vertex if it would be a V-F there (the same admissibility): then
    // that V-F holds the vertex.
    if (!star_side(A, v, F.face_n[g], +1, tol.eps_star)) return false;
    return T.convex || foot_interior(F, g, p - d * F.face_n[g], true, tol);
  };
  if (is_small(F)) {
    for (int g = 0; g < T.num_faces; ++g)
      if (shallower(g)) return false;
    return true;
  }
  for (int k = T.face_offset[f]; k < T.face_offset[f + 1]; ++k) {
    const int e = T.face_edges[k];
    if (shallower(T.edge_f[e][0] == f ? T.edge_f[e][1] : T.edge_f[e][0])) return false;
  }
  return true;
}

}  // namespace dda
