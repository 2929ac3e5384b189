#include "contact/feature_tests.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "contact/admissibility.h"
#include "contact/entrance_planes.h"
#include "contact/point_location.h"

namespace dda {

std::optional<PairContact> vertex_face(const BlockFrame& A, int p, const BlockFrame& B, int f,
                                       const NarrowTolerances& tol) {
  const double ctl = tol.ctl;
  const Vec3& P = A.shape->vertices[p];
  if (!in_box(P, B.face_lo[f], B.face_hi[f], ctl)) return std::nullopt;
  const Vec3& n = B.face_n[f];
  const double d = n.dot(P) - B.face_off[f];
  if (d < -ctl || d > ctl) return std::nullopt;
  const Vec3 y = P - d * n;
  if (!foot_interior(B, f, y, d < -tol.eps_pos, tol)) return std::nullopt;
  if (!star_side(A, p, n, +1, tol.eps_star)) return std::nullopt;
  PairContact c;
  c.type = ContactType::VertexFace;
  c.feature_a = p;
  c.feature_b = f;
  c.point_a = P;
  c.point_b = y;
  c.normal = n;
  c.d0 = d;
  return c;
}

std::optional<PairContact> vertex_edge(const BlockFrame& A, int p, const BlockFrame& B, int e,
                                       const NarrowTolerances& tol) {
  const Topology& TB = *B.topo;
  const Polyhedron& PB = *B.shape;
  const double ctl = tol.ctl;
  const Vec3& P = A.shape->vertices[p];
  if (!in_box(P, B.edge_lo[e], B.edge_hi[e], ctl)) return std::nullopt;
  const Vec3& xa = PB.vertices[TB.edge_v[e][0]];
  const Vec3& xb = PB.vertices[TB.edge_v[e][1]];
  const Vec3 ev = xb - xa;
  const double l2 = ev.squaredNorm();
  const double t = (P - xa).dot(ev) / l2;
  // The foot inside the edge before the square root: t l > eps_pos > 0 and t l < l - eps_pos
  // need 0 < t < 1 (a NaN fails too).
  if (!(t > 0 && t < 1)) return std::nullopt;
  const double l = std::sqrt(l2);
  if (t * l <= tol.eps_pos || t * l >= l - tol.eps_pos) return std::nullopt;
  const Vec3 q = xa + t * ev;
  const Vec3 r = P - q;
  if (r.squaredNorm() > ctl * ctl) return std::nullopt;
  if (r.dot(B.edge_w1[e]) > tol.eps_pos || r.dot(B.edge_w2[e]) > tol.eps_pos) return std::nullopt;
  const std::optional<PlaneCandidate> plane = choose_ve_plane(A, p, B, e, q, tol);
  if (!plane) return std::nullopt;
  PairContact c;
  c.type = ContactType::VertexEdge;
  c.feature_a = p;
  c.feature_b = e;
  c.point_a = P;
  c.point_b = q;
  c.normal = plane->normal;
  c.d0 = plane->d;
  return c;
}

std::optional<PairContact> vertex_vertex(const BlockFrame& A, int p, const BlockFrame& B, int q,
                                         const NarrowTolerances& tol) {
  const Topology& TA = *A.topo;
  const Topology& TB = *B.topo;
  const Polyhedron& PB = *B.shape;
  const double ctl = tol.ctl;
  const Vec3& P = A.shape->vertices[p];
  const Vec3& Q = PB.vertices[q];
  const Vec3 r = P - Q;
  if (r.squaredNorm() > ctl * ctl) return std::nullopt;
  for (int k = TB.vedge_offset[q]; k < TB.vedge_offset[q + 1]; ++k) {
    const Vec3 u = PB.vertices[other_end(TB, TB.vedges[k], q)] - Q;
    if (r.dot(u) > tol.eps_pos * u.norm()) return std::nullopt;
  }
  for (int k = TA.vedge_offset[p]; k < TA.vedge_offset[p + 1]; ++k) {
    const Vec3 u = A.shape->vertices[other_end(TA, TA.vedges[k], p)] - P;
    if ((-r).dot(u) > tol.eps_pos * u.norm()) return std::nullopt;
  }
  const std::optional<PlaneCandidate> plane = choose_vv_plane(A, p, B, q, tol);
  if (!plane) return std::nullopt;
  PairContact c;
  c.type = ContactType::VertexVertex;
  c.plane_owner_a = plane->plane_owner_a;
  c.feature_a = p;
  c.feature_b = q;
  c.point_a = P;
  c.point_b = Q;
  c.normal = plane->normal;
  c.d0 = plane->d;
  return c;
}

std::optional<PairContact> edge_edge(const BlockFrame& A, int e1, const BlockFrame& B, int e2,
                                     const NarrowTolerances& tol) {
  const Topology& TA = *A.topo;
  const Topology& TB = *B.topo;
  const double ctl = tol.ctl, ep = tol.eps_pos, ea_ = tol.eps_adm;
  if (!boxes_overlap(A.edge_lo[e1], A.edge_hi[e1], B.edge_lo[e2], B.edge_hi[e2], ctl)) return std::nullopt;
  const Vec3& x1 = A.shape->vertices[TA.edge_v[e1][0]];
  const Vec3& x2 = A.shape->vertices[TA.edge_v[e1][1]];
  const Vec3 a = x2 - x1;
  const double aa = a.squaredNorm();
  const Vec3& x3 = B.shape->vertices[TB.edge_v[e2][0]];
  const Vec3& x4 = B.shape->vertices[TB.edge_v[e2][1]];
  const Vec3 b = x4 - x3;
  const double bb = b.squaredNorm();
  const Vec3 w = x1 - x3;
  const double ab = a.dot(b), aw = a.dot(w), bw = b.dot(w);
  const double den = aa * bb - ab * ab;
  const double s = (ab * bw - bb * aw) / den;
  const double t = (aa * bw - ab * aw) / den;
  // The crossing point inside both edges, before the square roots: the tests below need
  // s la > ep > 0 and s la < la - ep (so s < 1), and the same of t; a NaN fails them too. Most
  // recorded pairs of edges near each other fail here (their closest points are edge ends).
  if (!(s > 0 && s < 1 && t > 0 && t < 1)) return std::nullopt;
  const double la = std::sqrt(aa), lb = std::sqrt(bb);
  const Vec3 cr = a.cross(b);
  const double crn = cr.norm();
  if (crn < tol.eps_ang * la * lb) return std::nullopt;
  if (s * la <= ep || s * la >= la - ep || t * lb <= ep || t * lb >= lb - ep) return std::nullopt;
  Vec3 n = cr / crn;
  if (!in_cone(B, e2, n, ea_)) {
    n = -n;
    if (!in_cone(B, e2, n, ea_)) return std::nullopt;
  }
  if (!in_cone(A, e1, -n, ea_)) return std::nullopt;
  const Vec3 P = x1 + s * a, Q = x3 + t * b;
  const double d0 = n.dot(P - Q);
  if (d0 < -ctl || d0 > ctl) return std::nullopt;
  PairContact c;
  c.type = ContactType::EdgeEdge;
  c.feature_a = e1;
  c.feature_b = e2;
  c.point_a = P;
  c.point_b = Q;
  c.normal = n;
  c.d0 = d0;
  c.end_margin = std::min({s * la, la - s * la, t * lb, lb - t * lb});
  return c;
}

void swap_roles(ContactGeometry& g) {
  std::swap(g.block_i, g.block_j);
  std::swap(g.feature_i, g.feature_j);
  std::swap(g.point_i, g.point_j);
  g.normal = -g.normal;
  // An E-E's plane contains both edges; by convention it is named j's (contact-detection.md 0).
  if (g.type != ContactType::EdgeEdge) g.plane_owner_i = !g.plane_owner_i;
}

ContactGeometry oriented(const PairContact& c, const BlockFrame& A, const BlockFrame& B, bool a_is_i, int id_i,
                         int id_j) {
  ContactGeometry g;  // first in the test's frame: i = A
  g.type = c.type;
  g.block_i = a_is_i ? id_i : id_j;
  g.block_j = a_is_i ? id_j : id_i;
  g.plane_owner_i = c.plane_owner_a;
  switch (c.type) {
    case ContactType::VertexFace:
      g.feature_i = vertex_feature(c.feature_a);
      g.feature_j = face_feature(c.feature_b);
      break;
    case ContactType::VertexEdge:
      g.feature_i = vertex_feature(c.feature_a);
      g.feature_j = edge_feature(*B.topo, c.feature_b);
      break;
    case ContactType::VertexVertex:
      g.feature_i = vertex_feature(c.feature_a);
      g.feature_j = vertex_feature(c.feature_b);
      break;
    case ContactType::EdgeEdge:
      g.feature_i = edge_feature(*A.topo, c.feature_a);
      g.feature_j = edge_feature(*B.topo, c.feature_b);
      break;
  }
  g.point_i = c.point_a;
  g.point_j = c.point_b;
  g.normal = c.normal;
  g.d0 = c.d0;
  if (!a_is_i) swap_roles(g);
  return g;
}

}  // namespace dda
