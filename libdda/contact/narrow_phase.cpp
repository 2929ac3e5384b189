#include "contact/narrow_phase.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "contact/depth_judgement.h"
#include "contact/feature_tests.h"
#include "contact/primitives.h"

namespace dda {

namespace {

/// One block of the pair as the passes see it: its frame, the features to visit (null = all)
/// and the box of those features.
struct Side {
  const BlockFrame* F = nullptr;
  const std::vector<int>* faces = nullptr;
  const std::vector<int>* verts = nullptr;
  const std::vector<int>* edges = nullptr;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
};

template <class Fn>
inline void each(const std::vector<int>* sub, int n, Fn&& fn) {
  if (sub) {
    for (int k : *sub) fn(k);
  } else {
    for (int k = 0; k < n; ++k) fn(k);
  }
}

// ---------------------------------------------------------------------------------------------
// Bounds of the Verlet recording: lower bounds of feature distances that shrink by at most the
// distance the vertices move.

/// Squared distance between segments [p0, p1] and [q0, q1] (clamped closest points).
inline double seg_seg_dist2(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  if (a <= 0 && e <= 0) return r.squaredNorm();
  double s = 0, t = 0;
  if (a <= 0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), den = a * e - b * b;
      s = den > 0 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p0 + s * d1 - (q0 + t * d2)).squaredNorm();
}

/// A lower bound of the distance from y to face f: the plane distance, and for a convex face whose
/// foot point lies outside its sides, how far outside (the V-F test admits feet up to eps_pos
/// outside). side_c is n_f x (b - a) with |side_c| = the side length.
inline double face_dist_lower_bound(const BlockFrame& F, int f, const Vec3& y) {
  const double dp = std::abs(F.face_n[f].dot(y) - F.face_off[f]);
  const Topology& T = *F.topo;
  if (!T.face_convex[f]) return dp;
  const auto& loop = F.shape->faces[f];
  const int off = T.face_offset[f];
  double out = 0;  // how far the foot is outside the polygon, at least
  for (size_t k = 0; k < loop.size(); ++k) {
    const double l = F.side_l[off + k];
    if (l <= 0) continue;
    out = std::max(out, -F.side_c[off + k].dot(y - F.shape->vertices[loop[k]]) / l);
  }
  return std::sqrt(dp * dp + out * out);
}

/// How far p lies outside the box [lo, hi] along the axis where it lies farthest (0 inside): the
/// smallest m with in_box(p, lo, hi, m).
inline double box_excess(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return std::max({0.0, lo.x() - p.x(), p.x() - hi.x(), lo.y() - p.y(), p.y() - hi.y(), lo.z() - p.z(), p.z() - hi.z()});
}

/// The smallest m with boxes_overlap(alo, ahi, blo, bhi, m) (0 if they overlap).
inline double box_gap(const Vec3& alo, const Vec3& ahi, const Vec3& blo, const Vec3& bhi) {
  return std::max({0.0, alo.x() - bhi.x(), blo.x() - ahi.x(), alo.y() - bhi.y(), blo.y() - ahi.y(), alo.z() - bhi.z(),
                   blo.z() - ahi.z()});
}

// ---------------------------------------------------------------------------------------------

/// One vertex pass: vertices of A (the vertex owner) against features of B, with the roles and
/// the contact ids fixed. The full search (vertex_pass) and the replay of recorded pairs
/// (narrow_phase_recorded) both call these, so the two give the same contacts.
struct VertexPass {
  const BlockFrame& FA;
  const BlockFrame& FB;
  bool a_is_i;
  const NarrowTolerances& tol;
  int id_i, id_j;
  std::vector<Candidate>& cands;

  void fill(Candidate& k, const PairContact& c, int cluster) const {
    k.g = oriented(c, FA, FB, a_is_i, id_i, id_j);
    k.a_is_i = a_is_i;
    k.feature_a = c.feature_a;
    k.feature_b = c.feature_b;
    k.end_margin = c.end_margin;
    k.order_i = canonical_feature(*(a_is_i ? FA : FB).topo, k.g.feature_i);
    k.order_j = canonical_feature(*(a_is_i ? FB : FA).topo, k.g.feature_j);
    k.cluster = cluster;
    k.dropped = false;
  }
  void add(const PairContact& c, int cluster) const { fill(cands.emplace_back(), c, cluster); }

  /// V-F; `first` = first candidate of vertex p. One V-F per vertex and coplanar cluster: its
  /// geometry is that of the cluster's face with the lowest Topology::face_key whose polygon holds
  /// the foot, its name the lowest such face id (note 4.1 step 3); neither depends on the order in
  /// which the faces are visited or numbered.
  void try_vf(int p, int f, size_t first) const {
    const std::optional<PairContact> c = vertex_face(FA, p, FB, f, tol);
    if (!c) return;
    const Topology& TB = *FB.topo;
    const int cl = TB.cluster[f];
    for (size_t k = first; k < cands.size(); ++k) {
      Candidate& x = cands[k];
      if (x.g.type != ContactType::VertexFace || x.cluster != cl) continue;
      const int name = std::min(f, (a_is_i ? x.g.feature_j : x.g.feature_i).a);
      if (TB.face_key[f] < TB.face_key[x.feature_b]) fill(x, *c, cl);
      (a_is_i ? x.g.feature_j : x.g.feature_i) = face_feature(name);
      return;
    }
    add(*c, cl);
  }
  void try_ve(int p, int e) const {
    if (const std::optional<PairContact> c = vertex_edge(FA, p, FB, e, tol)) add(*c, -1);
  }
  /// Pass 1 only: a V-V is found once.
  void try_vv(int p, int q) const {
    if (const std::optional<PairContact> c = vertex_vertex(FA, p, FB, q, tol)) add(*c, -1);
  }
  void try_ee(int e1, int e2) const {
    if (const std::optional<PairContact> c = edge_edge(FA, e1, FB, e2, tol)) add(*c, -1);
  }
};

/// Vertices of A (the vertex owner) against faces, convex edges and convex vertices of B.
/// With `rec`, also records every pair within `loose` (>= CTL) of each other by a bound that
/// holds for every later pose in which no vertex moved more than (loose - CTL) / 2: the face box
/// and a lower bound of the distance to the face for V-F, the segment distance for V-E, |P - Q|
/// for V-V.
void vertex_pass(const Side& A, const Side& B, const VertexPass& V, std::vector<FeaturePair>* rec, double loose) {
  const BlockFrame& FA = *A.F;
  const BlockFrame& FB = *B.F;
  const Topology& TA = *FA.topo;
  const Topology& TB = *FB.topo;
  const Polyhedron& PB = *FB.shape;
  const double reach = rec ? loose : V.tol.ctl;
  each(A.verts, TA.num_vertices, [&](int p) {
    if (TA.vertex_kind[p] == VertexKind::Flat) return;
    const Vec3& P = FA.shape->vertices[p];
    if (!in_box(P, B.lo, B.hi, reach)) return;
    const size_t first = V.cands.size();
    each(B.faces, TB.num_faces, [&](int f) {
      if (rec && in_box(P, FB.face_lo[f], FB.face_hi[f], loose)) {
        const double lb = face_dist_lower_bound(FB, f, P);
        if (lb <= loose + V.tol.eps_pos)
          rec->push_back({ContactType::VertexFace, p, f,
                          float_below(std::max(box_excess(P, FB.face_lo[f], FB.face_hi[f]), lb - V.tol.eps_pos))});
      }
      V.try_vf(p, f, first);
    });
    each(B.edges, TB.num_edges(), [&](int e) {
      if (TB.edge_kind[e] != EdgeKind::Convex) return;
      if (rec && in_box(P, FB.edge_lo[e], FB.edge_hi[e], loose)) {
        const double d2 = seg_dist2(P, PB.vertices[TB.edge_v[e][0]], PB.vertices[TB.edge_v[e][1]]);
        if (d2 <= loose * loose)
          rec->push_back({ContactType::VertexEdge, p, e,
                          float_below(std::max(box_excess(P, FB.edge_lo[e], FB.edge_hi[e]), std::sqrt(d2)))});
      }
      V.try_ve(p, e);
    });
    if (!V.a_is_i || TA.vertex_kind[p] != VertexKind::Convex) return;
    each(B.verts, TB.num_vertices, [&](int q) {
      if (TB.vertex_kind[q] != VertexKind::Convex) return;
      if (rec) {
        const double d2 = (P - PB.vertices[q]).squaredNorm();
        if (d2 <= loose * loose) rec->push_back({ContactType::VertexVertex, p, q, float_below(std::sqrt(d2))});
      }
      V.try_vv(p, q);
    });
  });
}

/// Crossing E-E between convex edges (4.2). With `rec`, also records the pairs whose segments
/// are within `loose` (a crossing E-E within CTL has its segments within CTL).
void edge_pass(const Side& I, const Side& J, const VertexPass& V, std::vector<FeaturePair>* rec, double loose) {
  const BlockFrame& FI = *I.F;
  const BlockFrame& FJ = *J.F;
  const Topology& TI = *FI.topo;
  const Topology& TJ = *FJ.topo;
  const double reach = rec ? loose : V.tol.ctl;
  each(I.edges, TI.num_edges(), [&](int e1) {
    if (TI.edge_kind[e1] != EdgeKind::Convex) return;
    const Vec3& lo1 = FI.edge_lo[e1];
    const Vec3& hi1 = FI.edge_hi[e1];
    if (!boxes_overlap(lo1, hi1, J.lo, J.hi, reach)) return;
    each(J.edges, TJ.num_edges(), [&](int e2) {
      if (TJ.edge_kind[e2] != EdgeKind::Convex) return;
      if (!boxes_overlap(lo1, hi1, FJ.edge_lo[e2], FJ.edge_hi[e2], reach)) return;
      if (rec) {
        const double d2 = seg_seg_dist2(FI.shape->vertices[TI.edge_v[e1][0]], FI.shape->vertices[TI.edge_v[e1][1]],
                                        FJ.shape->vertices[TJ.edge_v[e2][0]], FJ.shape->vertices[TJ.edge_v[e2][1]]);
        if (d2 <= loose * loose)
          rec->push_back({ContactType::EdgeEdge, e1, e2,
                          float_below(std::max(box_gap(lo1, hi1, FJ.edge_lo[e2], FJ.edge_hi[e2]), std::sqrt(d2)))});
      }
      V.try_ee(e1, e2);
    });
  });
}

/// The features of F (within the subset fs, vs, es) whose boxes meet the region [rlo, rhi]:
/// faces, non-flat vertices and convex edges.
void features_in_region(const BlockFrame& F, const std::vector<int>* fs, const std::vector<int>* vs,
                        const std::vector<int>* es, const Vec3& rlo, const Vec3& rhi, std::vector<int>& fo,
                        std::vector<int>& vo, std::vector<int>& eo) {
  const Topology& T = *F.topo;
  fo.clear();
  vo.clear();
  eo.clear();
  each(fs, T.num_faces, [&](int f) {
    if (boxes_overlap(F.face_lo[f], F.face_hi[f], rlo, rhi, 0)) fo.push_back(f);
  });
  each(vs, T.num_vertices, [&](int v) {
    if (T.vertex_kind[v] != VertexKind::Flat && in_box(F.shape->vertices[v], rlo, rhi, 0)) vo.push_back(v);
  });
  each(es, T.num_edges(), [&](int e) {
    if (T.edge_kind[e] == EdgeKind::Convex && boxes_overlap(F.edge_lo[e], F.edge_hi[e], rlo, rhi, 0)) eo.push_back(e);
  });
}

/// Appends the kept candidates to `out` in the contact convention (block_i < block_j, the
/// terrain as block_j: a pair run with the higher block id as i is turned round), sorted by type,
/// plane owner and feature ids.
void emit(const std::vector<Candidate>& cands, std::vector<int>& order, std::vector<ContactGeometry>& out) {
  order.clear();
  for (size_t k = 0; k < cands.size(); ++k)
    if (!cands[k].dropped) order.push_back(static_cast<int>(k));
  if (order.empty()) return;
  const ContactGeometry& g0 = cands[order[0]].g;
  const bool turn = g0.block_j != kTerrain && g0.block_i > g0.block_j;  // the same for the whole pair
  auto key = [&](int k) {
    const ContactGeometry& g = cands[k].g;
    if (!turn)
      return std::make_tuple(static_cast<int>(g.type), g.plane_owner_i, g.feature_i.a, g.feature_i.b,
                             g.feature_i.is_face, g.feature_j.a, g.feature_j.b, g.feature_j.is_face);
    return std::make_tuple(static_cast<int>(g.type), g.type != ContactType::EdgeEdge && !g.plane_owner_i, g.feature_j.a,
                           g.feature_j.b, g.feature_j.is_face, g.feature_i.a, g.feature_i.b, g.feature_i.is_face);
  };
  auto less = [&](int a, int b) { return key(a) < key(b); };
  if (!std::is_sorted(order.begin(), order.end(), less)) std::sort(order.begin(), order.end(), less);
  for (int k : order) {
    out.push_back(cands[k].g);
    if (turn) swap_roles(out.back());
  }
}

}  // namespace

void narrow_phase(const BlockFrame& fi, const BlockFrame& fj, const FeatureSubset& sub_j, const NarrowTolerances& tol,
                  int id_i, int id_j, NarrowScratch& S, std::vector<ContactGeometry>& out, RecordedPairs* record,
                  double skin) {
  S.cands.clear();
  if (record) record->clear();
  // Recording looks at everything within CTL + skin: two features of blocks whose vertices each
  // moved at most skin / 2 since are at most skin closer than they were.
  const double reach = record ? tol.ctl + skin : tol.ctl;
  Side I, J;
  I.F = &fi;
  I.lo = fi.lo;
  I.hi = fi.hi;
  J.F = &fj;
  J.faces = sub_j.faces;
  J.verts = sub_j.vertices;
  J.edges = sub_j.edges;
  if (sub_j.faces) {
    if (sub_j.faces->empty()) return;
    J.lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    J.hi = -J.lo;
    for (int f : *sub_j.faces) {
      J.lo = J.lo.cwiseMin(fj.face_lo[f]);
      J.hi = J.hi.cwiseMax(fj.face_hi[f]);
    }
  } else {
    J.lo = fj.lo;
    J.hi = fj.hi;
  }
  if (!boxes_overlap(I.lo, I.hi, J.lo, J.hi, reach)) return;
  if (tol.prune) {
    // Every test needs its features within CTL of both blocks' boxes (a vertex in a face or edge
    // box enlarged by CTL, two edge boxes overlapping with CTL, |P - Q| <= CTL): only features
    // whose box meets R = (box_i + CTL) n (box_j + CTL) can take part. Flat vertices and non-convex
    // edges are never candidates either.
    const double m = reach * (1 + 1e-9);
    const Vec3 rlo = I.lo.cwiseMax(J.lo) - Vec3::Constant(m);
    const Vec3 rhi = I.hi.cwiseMin(J.hi) + Vec3::Constant(m);
    features_in_region(fi, nullptr, nullptr, nullptr, rlo, rhi, S.ifc, S.iv, S.ie);
    features_in_region(fj, sub_j.faces, sub_j.vertices, sub_j.edges, rlo, rhi, S.jfc, S.jv, S.je);
    I.faces = &S.ifc;
    I.verts = &S.iv;
    I.edges = &S.ie;
    J.faces = &S.jfc;
    J.verts = &S.jv;
    J.edges = &S.je;
  }
  const VertexPass pass_i{fi, fj, true, tol, id_i, id_j, S.cands};
  const VertexPass pass_j{fj, fi, false, tol, id_i, id_j, S.cands};
  vertex_pass(I, J, pass_i, record ? &record->vi : nullptr, reach);
  vertex_pass(J, I, pass_j, record ? &record->vj : nullptr, reach);
  const size_t n_point = S.cands.size();
  edge_pass(I, J, pass_i, record ? &record->ee : nullptr, reach);
  if (record)
    for (const std::vector<FeaturePair>* list : {&record->vi, &record->vj, &record->ee})
      for (const FeaturePair& fp : *list) record->min_slack = std::min(record->min_slack, static_cast<double>(fp.slack));
  judge_depth(S.cands, fi, fj, tol);
  reduce(S.cands, n_point, tol, S.reduction);
  emit(S.cands, S.emit_order, out);
}

void narrow_phase_recorded(const BlockFrame& fi, const BlockFrame& fj, const RecordedPairs& pairs,
                           const NarrowTolerances& tol, int id_i, int id_j, NarrowScratch& S,
                           std::vector<ContactGeometry>& out, double moved) {
  S.cands.clear();
  const double within = replay_reach(tol, moved);
  if (recorded_out_of_reach(pairs, tol, moved)) return;
  // The same tests in the same order as vertex_pass / edge_pass, on the recorded pairs within
  // reach only (a skipped pair's test fails: the candidates are the same).
  auto replay = [&](const VertexPass& V, const std::vector<FeaturePair>& list) {
    int p = -1;
    size_t first = 0;
    for (const FeaturePair& fp : list) {
      if (fp.a != p) {
        p = fp.a;
        first = S.cands.size();
      }
      if (fp.slack > within) continue;
      switch (fp.type) {
        case ContactType::VertexFace: V.try_vf(fp.a, fp.b, first); break;
        case ContactType::VertexEdge: V.try_ve(fp.a, fp.b); break;
        case ContactType::VertexVertex: V.try_vv(fp.a, fp.b); break;
        case ContactType::EdgeEdge: break;
      }
    }
  };
  const VertexPass pass_i{fi, fj, true, tol, id_i, id_j, S.cands};
  const VertexPass pass_j{fj, fi, false, tol, id_i, id_j, S.cands};
  replay(pass_i, pairs.vi);
  replay(pass_j, pairs.vj);
  const size_t n_point = S.cands.size();
  for (const FeaturePair& fp : pairs.ee)
    if (fp.slack <= within) pass_i.try_ee(fp.a, fp.b);
  judge_depth(S.cands, fi, fj, tol);
  reduce(S.cands, n_point, tol, S.reduction);
  emit(S.cands, S.emit_order, out);
}

std::vector<ContactGeometry> narrow_phase(const Polyhedron& bi, const Polyhedron& bj, double ctl) {
  const Topology ti = build_topology(bi), tj = build_topology(bj);
  BlockFrame fi, fj;
  fi.prepare(bi, ti);
  fj.prepare(bj, tj);
  NarrowScratch scratch;
  std::vector<ContactGeometry> out;
  narrow_phase(fi, fj, FeatureSubset{}, NarrowTolerances::from_ctl(ctl), 0, 1, scratch, out);
  return out;
}

}  // namespace dda
