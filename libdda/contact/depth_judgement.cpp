#include "contact/depth_judgement.h"

#include <algorithm>
#include <limits>

#include "contact/point_location.h"
#include "contact/primitives.h"

namespace dda {

double hull_separation(const BlockFrame& a, const BlockFrame& b, double stop) {
  const auto& va = a.shape->vertices;
  const auto& vb = b.shape->vertices;
  auto sep = [&](const Vec3& axis) {
    const double l = axis.norm();
    if (!(l > 1e-12)) return -std::numeric_limits<double>::infinity();
    const Vec3 u = axis / l;
    double amin = std::numeric_limits<double>::infinity(), amax = -amin, bmin = amin, bmax = -amin;
    for (const Vec3& v : va) {
      const double x = u.dot(v);
      amin = std::min(amin, x);
      amax = std::max(amax, x);
    }
    for (const Vec3& v : vb) {
      const double x = u.dot(v);
      bmin = std::min(bmin, x);
      bmax = std::max(bmax, x);
    }
    return std::max(bmin - amax, amin - bmax);
  };
  double best = -std::numeric_limits<double>::infinity();
  for (const Vec3& n : a.face_n)
    if ((best = std::max(best, sep(n))) > stop) return best;
  for (const Vec3& n : b.face_n)
    if ((best = std::max(best, sep(n))) > stop) return best;
  const Topology& ta = *a.topo;
  const Topology& tb = *b.topo;
  for (int e1 = 0; e1 < ta.num_edges(); ++e1) {
    const Vec3 d1 = va[ta.edge_v[e1][1]] - va[ta.edge_v[e1][0]];
    for (int e2 = 0; e2 < tb.num_edges(); ++e2)
      if ((best = std::max(best, sep(d1.cross(vb[tb.edge_v[e2][1]] - vb[tb.edge_v[e2][0]])))) > stop) return best;
  }
  return best;
}

namespace {

/// The features' verdict on a deep candidate (see judge_depth).
bool confirmed_by_features(const Candidate& c, const BlockFrame& fi, const BlockFrame& fj,
                           const NarrowTolerances& tol) {
  const BlockFrame& A = c.a_is_i ? fi : fj;
  const BlockFrame& B = c.a_is_i ? fj : fi;
  const double ep = tol.eps_pos;
  const ContactGeometry& g = c.g;
  switch (g.type) {
    case ContactType::VertexFace: {
      const Vec3& P = A.shape->vertices[c.feature_a];
      return really_inside(B, c.feature_b, -1, P, ep) && shallowest_face(B, c.feature_b, A, c.feature_a, g.d0, tol);
    }
    case ContactType::VertexEdge:
      return really_inside(B, -1, c.feature_b, A.shape->vertices[c.feature_a], ep);
    case ContactType::VertexVertex: {
      // Inside by an edge at the vertex: the one to its lowest neighbour (not the first in the
      // star, whose order follows the face order).
      const Topology& TB = *B.topo;
      const int q = c.feature_b;
      int e = TB.vedges[TB.vedge_offset[q]];
      for (int k = TB.vedge_offset[q] + 1; k < TB.vedge_offset[q + 1]; ++k)
        if (other_end(TB, TB.vedges[k], q) < other_end(TB, e, q)) e = TB.vedges[k];
      return really_inside(B, -1, e, A.shape->vertices[c.feature_a], ep);
    }
    case ContactType::EdgeEdge: {
      // Near an edge end the end vertex's V-F / V-E / V-V describe the corner.
      if (c.end_margin <= -g.d0) return false;
      const Vec3& on_a = c.a_is_i ? g.point_i : g.point_j;
      const Vec3& on_b = c.a_is_i ? g.point_j : g.point_i;
      return really_inside(B, -1, c.feature_b, on_a, ep) && really_inside(A, -1, c.feature_a, on_b, ep);
    }
  }
  return true;
}

}  // namespace

void judge_depth(std::vector<Candidate>& cands, const BlockFrame& fi, const BlockFrame& fj,
                 const NarrowTolerances& tol) {
  const double deep = tol.deep();
  if (is_small(fi) && is_small(fj)) {
    // A deep candidate is doubtful when overlap < t = 0.5 |d0| - eps_pos: once the separation
    // found exceeds -(the smallest t), every deep candidate is doubtful, whatever the other axes
    // give (the full separation is only larger), so the search may stop there.
    bool any = false;
    double t_min = std::numeric_limits<double>::infinity();
    for (const Candidate& c : cands)
      if (c.g.d0 < -deep) {
        any = true;
        t_min = std::min(t_min, 0.5 * -c.g.d0 - tol.eps_pos);
      }
    if (!any) return;
    const double overlap = -hull_separation(fi, fj, -t_min);
    for (Candidate& c : cands)
      if (c.g.d0 < -deep) c.g.doubtful = overlap < 0.5 * -c.g.d0 - tol.eps_pos;
    return;
  }
  for (Candidate& c : cands)
    if (c.g.d0 < -deep) c.g.doubtful = !confirmed_by_features(c, fi, fj, tol);
}

}  // namespace dda
