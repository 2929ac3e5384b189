#include "contact/entrance_planes.h"

#include <tuple>
#include <utility>

#include "contact/admissibility.h"

namespace dda {

namespace {

// Normal of an L-L candidate from the cross product c of its two edges: flipped into the
// admissible side when one sign is admissible, else pointing along r and marked inadmissible.
template <class Admissible>
std::pair<Vec3, bool> oriented_ll_normal(const Vec3& c, const Vec3& r, const Admissible& ok) {
  const Vec3 n = c.normalized();
  if (ok(n)) return {n, true};
  if (ok(-n)) return {-n, true};
  return {n.dot(r) < 0 ? Vec3(-n) : n, false};
}

/// The choice of section 6 over the candidates as they are generated (no list kept).
struct Choice {
  const BlockFrame& A;
  const BlockFrame& B;
  PlaneCandidate best;
  bool parallel = false, any = false;

  /// The order among equal candidates, independent of the numbering of faces and edges: P-P
  /// before L-L, B's face before A's, then the face or the edges by their names.
  std::tuple<int, bool, std::int64_t, std::int64_t> key(const PlaneCandidate& c) const {
    if (c.kind == PlaneKind::PointPlane)
      return {0, c.plane_owner_a, (c.plane_owner_a ? A : B).topo->face_key[c.face], 0};
    return {c.kind == PlaneKind::LineLine ? 1 : 2, false, edge_key(*A.topo, c.edge_a), edge_key(*B.topo, c.edge_b)};
  }

  void operator()(const PlaneCandidate& c) {
    if (!c.admissible) return;
    const bool par = c.kind == PlaneKind::ParallelEdges;
    if (parallel && !par) return;  // an admissible parallel-edge normal overrides
    if (par && !parallel) {
      best = c;
      parallel = any = true;
      return;
    }
    // Parallel: the first by name. Else the largest d, the first by name on ties.
    if (!any || (!par && c.d > best.d) || ((par || c.d == best.d) && key(c) < key(best))) {
      best = c;
      any = true;
    }
  }
  std::optional<PlaneCandidate> result() const { return any ? std::optional<PlaneCandidate>(best) : std::nullopt; }
};

struct Collect {
  std::vector<PlaneCandidate> list;
  void operator()(const PlaneCandidate& c) { list.push_back(c); }
};

template <class Sink>
void ve_planes(const BlockFrame& A, int p, const BlockFrame& B, int e, const Vec3& q, const NarrowTolerances& tol,
               Sink& out) {
  const Topology& TA = *A.topo;
  const Topology& TB = *B.topo;
  const Vec3& P = A.shape->vertices[p];
  const Vec3 r = P - q;
  const Vec3 ev = edge_vector(B, e);
  const Vec3 eh = ev.normalized();
  const double ea_ = tol.eps_adm;
  auto okB = [&](const Vec3& n) { return in_cone(B, e, n, ea_); };
  // The vertex's edges may point into a P-P plane by up to eps_star, as for V-F: a corner of a
  // block tilted against the edge's face would otherwise have only the other face.
  const Star sa(A, p, ea_), sa_pp(A, p, tol.eps_star);
  // Parallel edges at P (5.3).
  for (int k = TA.vedge_offset[p]; k < TA.vedge_offset[p + 1]; ++k) {
    const int ea = TA.vedges[k];
    const Vec3 u = A.shape->vertices[other_end(TA, ea, p)] - P;
    if (u.cross(ev).norm() >= tol.eps_ang * u.norm() * ev.norm()) continue;
    if (TA.edge_kind[ea] != EdgeKind::Convex) continue;
    const Vec3 perp = r - r.dot(eh) * eh;
    const Vec3 mid = edge_mid_normal(B, e) - edge_mid_normal(A, ea);
    if (perp.norm() <= tol.eps_pos && mid.norm() < 1e-9) continue;
    const Vec3 n = perp.norm() > tol.eps_pos ? Vec3(perp.normalized()) : Vec3(mid.normalized());
    const bool adm = okB(n) && in_cone(A, ea, -n, ea_);
    out(PlaneCandidate{n, n.dot(r), adm, PlaneKind::ParallelEdges, false, -1, ea, e});
  }
  // P-P with the two faces of the edge.
  for (int s = 0; s < 2; ++s) {
    const int f = TB.edge_f[e][s];
    const Vec3& n = B.face_n[f];
    const bool adm = okB(n) && sa_pp.side(n, +1);
    out(PlaneCandidate{n, n.dot(r), adm, PlaneKind::PointPlane, false, f, -1, e});
  }
  // L-L of the edge with each (non-parallel) edge at P.
  for (int k = TA.vedge_offset[p]; k < TA.vedge_offset[p + 1]; ++k) {
    const int ea = TA.vedges[k];
    const Vec3 u = A.shape->vertices[other_end(TA, ea, p)] - P;
    const Vec3 c = u.cross(ev);
    if (c.norm() < tol.eps_ang * u.norm() * ev.norm()) continue;
    auto [n, adm] = oriented_ll_normal(c, r, okB);
    adm = adm && sa.side(n, +1);
    out(PlaneCandidate{n, n.dot(r), adm, PlaneKind::LineLine, false, -1, ea, e});
  }
}

template <class Sink>
void vv_planes(const BlockFrame& A, int p, const BlockFrame& B, int q, const NarrowTolerances& tol, Sink& out) {
  const Topology& TA = *A.topo;
  const Topology& TB = *B.topo;
  const Vec3& P = A.shape->vertices[p];
  const Vec3& Q = B.shape->vertices[q];
  const Vec3 r = P - Q;
  const double ea_ = tol.eps_adm;
  const Star sa(A, p, ea_), sb(B, q, ea_);
  auto ok = [&](const Vec3& n) { return sa.side(n, +1) && sb.side(n, -1); };
  // P-P planes: the vertex's edges may point into the face's plane by up to eps_star (as V-F).
  const Star sa_pp(A, p, tol.eps_star), sb_pp(B, q, tol.eps_star);
  for (int k = TA.vedge_offset[p]; k < TA.vedge_offset[p + 1]; ++k) {
    const int ea = TA.vedges[k];
    const Vec3 u = A.shape->vertices[other_end(TA, ea, p)] - P;
    for (int l = TB.vedge_offset[q]; l < TB.vedge_offset[q + 1]; ++l) {
      const int eb = TB.vedges[l];
      const Vec3 v = B.shape->vertices[other_end(TB, eb, q)] - Q;
      if (u.cross(v).norm() >= tol.eps_ang * u.norm() * v.norm()) continue;
      if (TA.edge_kind[ea] != EdgeKind::Convex || TB.edge_kind[eb] != EdgeKind::Convex) continue;
      if (u.dot(v) <= 0) continue;  // the edges leave the common point in opposite directions: no overlap
      const Vec3 vh = v.normalized();
      const Vec3 perp = r - r.dot(vh) * vh;
      const Vec3 mid = edge_mid_normal(B, eb) - edge_mid_normal(A, ea);
      if (perp.norm() <= tol.eps_pos && mid.norm() < 1e-9) continue;
      const Vec3 n = perp.norm() > tol.eps_pos ? Vec3(perp.normalized()) : Vec3(mid.normalized());
      const bool adm = in_cone(B, eb, n, ea_) && in_cone(A, ea, -n, ea_);
      out(PlaneCandidate{n, n.dot(r), adm, PlaneKind::ParallelEdges, false, -1, ea, eb});
    }
  }
  for (int k = TB.vface_offset[q]; k < TB.vface_offset[q + 1]; ++k) {
    const int f = TB.vfaces[k];
    const Vec3& n = B.face_n[f];
    out(PlaneCandidate{n, n.dot(r), sa_pp.side(n, +1) && sb.side(n, -1), PlaneKind::PointPlane, false, f, -1, -1});
  }
  for (int k = TA.vface_offset[p]; k < TA.vface_offset[p + 1]; ++k) {
    const int f = TA.vfaces[k];
    const Vec3 n = -A.face_n[f];
    out(PlaneCandidate{n, n.dot(r), sa.side(n, +1) && sb_pp.side(n, -1), PlaneKind::PointPlane, true, f, -1, -1});
  }
  for (int k = TA.vedge_offset[p]; k < TA.vedge_offset[p + 1]; ++k) {
    const int ea = TA.vedges[k];
    const Vec3 u = A.shape->vertices[other_end(TA, ea, p)] - P;
    for (int l = TB.vedge_offset[q]; l < TB.vedge_offset[q + 1]; ++l) {
      const int eb = TB.vedges[l];
      const Vec3 v = B.shape->vertices[other_end(TB, eb, q)] - Q;
      const Vec3 c = u.cross(v);
      if (c.norm() < tol.eps_ang * u.norm() * v.norm()) continue;
      const auto [n, adm] = oriented_ll_normal(c, r, ok);
      out(PlaneCandidate{n, n.dot(r), adm, PlaneKind::LineLine, false, -1, ea, eb});
    }
  }
}

}  // namespace

std::optional<PlaneCandidate> choose_ve_plane(const BlockFrame& A, int p, const BlockFrame& B, int e, const Vec3& q,
                                              const NarrowTolerances& tol) {
  Choice c{A, B, {}};
  ve_planes(A, p, B, e, q, tol, c);
  return c.result();
}

std::optional<PlaneCandidate> choose_vv_plane(const BlockFrame& A, int p, const BlockFrame& B, int q,
                                              const NarrowTolerances& tol) {
  Choice c{A, B, {}};
  vv_planes(A, p, B, q, tol, c);
  return c.result();
}

std::vector<PlaneCandidate> ve_plane_candidates(const BlockFrame& A, int p, const BlockFrame& B, int e, const Vec3& q,
                                                const NarrowTolerances& tol) {
  Collect c;
  ve_planes(A, p, B, e, q, tol, c);
  return std::move(c.list);
}

std::vector<PlaneCandidate> vv_plane_candidates(const BlockFrame& A, int p, const BlockFrame& B, int q,
                                                const NarrowTolerances& tol) {
  Collect c;
  vv_planes(A, p, B, q, tol, c);
  return std::move(c.list);
}

std::vector<PlaneCandidate> plane_candidates(const Polyhedron& bi, const Polyhedron& bj, const ContactGeometry& c,
                                             double ctl) {
  const Topology ti = build_topology(bi), tj = build_topology(bj);
  BlockFrame fi, fj;
  fi.prepare(bi, ti);
  fj.prepare(bj, tj);
  const NarrowTolerances tol = NarrowTolerances::from_ctl(ctl);
  std::vector<PlaneCandidate> out;
  bool a_is_i = true;
  if (c.type == ContactType::VertexEdge) {
    a_is_i = !c.plane_owner_i;
    const BlockFrame& A = a_is_i ? fi : fj;
    const BlockFrame& B = a_is_i ? fj : fi;
    const int p = (a_is_i ? c.feature_i : c.feature_j).a;
    const Feature& ef = a_is_i ? c.feature_j : c.feature_i;
    const int e = B.topo->find_edge(ef.a, ef.b);
    if (e < 0) return out;
    out = ve_plane_candidates(A, p, B, e, a_is_i ? c.point_j : c.point_i, tol);
  } else if (c.type == ContactType::VertexVertex) {
    out = vv_plane_candidates(fi, c.feature_i.a, fj, c.feature_j.a, tol);
  }
  if (!a_is_i) {
    // Into the contact's frame: block i is A.
    for (PlaneCandidate& k : out) {
      k.normal = -k.normal;
      k.plane_owner_a = !k.plane_owner_a;
      std::swap(k.edge_a, k.edge_b);
    }
  }
  return out;
}

}  // namespace dda
