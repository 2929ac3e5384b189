#include "contact/narrow_phase.h"

#include <algorithm>
#include <utility>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>

#include "geom/inside.h"

namespace dda {

NarrowTolerances NarrowTolerances::from_ctl(double ctl) {
  NarrowTolerances t;
  t.ctl = ctl;
  t.eps_pos = 1e-3 * ctl;
  t.eps_d = 1e-6 * ctl;
  return t;
}

void BlockFrame::prepare(const Polyhedron& p, const Topology& t) {
  shape = &p;
  topo = &t;
  const size_t nf = p.faces.size();
  face_n.resize(nf);
  face_off.resize(nf);
  face_lo.resize(nf);
  face_hi.resize(nf);
  for (size_t f = 0; f < nf; ++f) {
    const auto& loop = p.faces[f];
    Vec3 n = Vec3::Zero(), c = Vec3::Zero();
    Vec3 lo = p.vertices[loop[0]], hi = lo;
    const size_t m = loop.size();
    for (size_t k = 0; k < m; ++k) {
      const Vec3& a = p.vertices[loop[k]];
      const Vec3& b = p.vertices[loop[(k + 1) % m]];
      n += Vec3((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                (a.x() - b.x()) * (a.y() + b.y()));
      c += a;
      lo = lo.cwiseMin(a);
      hi = hi.cwiseMax(a);
    }
    const double len = n.norm();
    face_n[f] = len > 0 ? Vec3(n / len) : Vec3::Zero();
    face_off[f] = face_n[f].dot(c / static_cast<double>(m));
    face_lo[f] = lo;
    face_hi[f] = hi;
  }
  side_c.resize(t.face_edges.size());
  side_l.resize(t.face_edges.size());
  for (size_t f = 0; f < nf; ++f) {
    const auto& loop = p.faces[f];
    const size_t m = loop.size();
    const int off = t.face_offset[f];
    for (size_t k = 0; k < m; ++k) {
      const Vec3 ab = p.vertices[loop[(k + 1) % m]] - p.vertices[loop[k]];
      side_c[off + k] = face_n[f].cross(ab);
      side_l[off + k] = ab.norm();
    }
  }
  const int ne = t.num_edges();
  edge_lo.resize(ne);
  edge_hi.resize(ne);
  edge_w1.resize(ne);
  edge_w2.resize(ne);
  for (int e = 0; e < ne; ++e) {
    const Vec3& a = p.vertices[t.edge_v[e][0]];
    const Vec3& b = p.vertices[t.edge_v[e][1]];
    edge_lo[e] = a.cwiseMin(b);
    edge_hi[e] = a.cwiseMax(b);
    const Vec3 ev = b - a;
    edge_w1[e] = face_n[t.edge_f[e][0]].cross(ev).normalized();
    edge_w2[e] = ev.cross(face_n[t.edge_f[e][1]]).normalized();
  }
  if (!p.vertices.empty()) {
    lo = hi = p.vertices[0];
    for (const Vec3& x : p.vertices) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
  }
}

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

constexpr int kRankVV = 0, kRankVE = 1, kRankVF = 2, kRankEE = 3;

struct Cand {
  ContactGeometry g;
  int rank = kRankVF;
  int cluster = -1;  // V-F: cluster of the plane face
  int face = -1;     // V-F: the plane face (in the plane owner)
  bool dropped = false;
};

struct Side {
  const BlockFrame* F = nullptr;
  const std::vector<int>* faces = nullptr;
  const std::vector<int>* verts = nullptr;
  const std::vector<int>* edges = nullptr;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // region box of the (restricted) block
};

template <class Fn>
inline void each(const std::vector<int>* sub, int n, Fn&& fn) {
  if (sub) {
    for (int k : *sub) fn(k);
  } else {
    for (int k = 0; k < n; ++k) fn(k);
  }
}

inline bool in_box(const Vec3& p, const Vec3& lo, const Vec3& hi, double m) {
  return p.x() >= lo.x() - m && p.x() <= hi.x() + m && p.y() >= lo.y() - m && p.y() <= hi.y() + m &&
         p.z() >= lo.z() - m && p.z() <= hi.z() + m;
}

inline bool boxes_overlap(const Vec3& alo, const Vec3& ahi, const Vec3& blo, const Vec3& bhi, double m) {
  return alo.x() <= bhi.x() + m && blo.x() <= ahi.x() + m && alo.y() <= bhi.y() + m && blo.y() <= ahi.y() + m &&
         alo.z() <= bhi.z() + m && blo.z() <= ahi.z() + m;
}

inline double seg_dist2(const Vec3& y, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  double t = l2 > 0 ? (y - a).dot(ab) / l2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - y).squaredNorm();
}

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

inline int other_end(const Topology& t, int e, int v) { return t.edge_v[e][0] == v ? t.edge_v[e][1] : t.edge_v[e][0]; }

/// In-face directions perpendicular to edge e pointing into its faces, and the edge vector.
inline void edge_wedge(const BlockFrame& F, int e, Vec3& w1, Vec3& w2, Vec3& ev) {
  const Topology& T = *F.topo;
  ev = F.shape->vertices[T.edge_v[e][1]] - F.shape->vertices[T.edge_v[e][0]];
  w1 = F.edge_w1[e];  // BlockFrame::prepare
  w2 = F.edge_w2[e];
}

/// n in the exterior normal cone of convex edge e (within eps_adm).
inline bool in_cone(const BlockFrame& F, int e, const Vec3& n, double eps_adm) {
  Vec3 w1, w2, ev;
  edge_wedge(F, e, w1, w2, ev);
  return n.dot(w1) <= eps_adm && n.dot(w2) <= eps_adm;
}

inline Vec3 edge_mid_normal(const BlockFrame& F, int e) {
  const Topology& T = *F.topo;
  return (F.face_n[T.edge_f[e][0]] + F.face_n[T.edge_f[e][1]]).normalized();
}

/// Every edge of A at vertex p lies on the +n side (sign +1) or the -n side (sign -1).
inline bool star_side(const BlockFrame& A, int p, const Vec3& n, double sign, double eps_adm) {
  const Topology& T = *A.topo;
  const Vec3& P = A.shape->vertices[p];
  for (int k = T.vedge_offset[p]; k < T.vedge_offset[p + 1]; ++k) {
    const int e = T.vedges[k];
    const Vec3 u = A.shape->vertices[other_end(T, e, p)] - P;
    if (sign * n.dot(u) < -eps_adm * u.norm()) return false;
  }
  return true;
}

/// The edges of A at vertex p, as vectors from p with their admissibility thresholds, computed
/// once per vertex (the same arithmetic as star_side, so the answers are identical).
struct Star {
  static constexpr int kMax = 32;
  const BlockFrame* A = nullptr;
  int p = -1, n = 0;
  bool big = false;  // more than kMax edges: fall back to star_side
  double eps_adm = 0;
  std::array<Vec3, kMax> u;
  std::array<double, kMax> thr;  // -eps_adm |u|
  Star(const BlockFrame& F, int v, double ea) : A(&F), p(v), eps_adm(ea) {
    const Topology& T = *F.topo;
    const Vec3& P = F.shape->vertices[v];
    const int k0 = T.vedge_offset[v], k1 = T.vedge_offset[v + 1];
    if (k1 - k0 > kMax) {
      big = true;
      return;
    }
    for (int k = k0; k < k1; ++k) {
      u[n] = F.shape->vertices[other_end(T, T.vedges[k], v)] - P;
      thr[n] = -eps_adm * u[n].norm();
      ++n;
    }
  }
  bool side(const Vec3& nv, double sign) const {
    if (big) return star_side(*A, p, nv, sign, eps_adm);
    for (int k = 0; k < n; ++k)
      if (sign * nv.dot(u[k]) < thr[k]) return false;
    return true;
  }
};

/// Is a point that is behind face f's plane (a penetrating V-F on f; f = -1: an E-E on edge e)
/// really inside block F? For a convex block: behind every face plane. For another block with few
/// faces (a landslide block): the winding number. For a large one (the OBT): locally, behind the
/// faces across f's convex edges, or behind both faces of e. Without this, a point beside an acute
/// edge (a vertical column side meeting a sloping top at 62 degrees) that is above the top face,
/// i.e. outside, but behind the side's plane with its foot on the side, was taken as a deep V-F
/// on the side; and two edges 0.26 m apart near a corner as a 0.26 m deep E-E (docs/departures.md).
// Up to this many faces a block is "small": whole-block tests (winding number, every face) are
// cheap. Landslide blocks are small; the OBT is not.
constexpr int kSmallBlockFaces = 64;

bool really_inside(const BlockFrame& F, int f, int e, const Vec3& p, double eps) {
  const Topology& T = *F.topo;
  auto in_front = [&](int g) { return F.face_n[g].dot(p) - F.face_off[g] > eps; };
  if (T.convex) {
    for (int g = 0; g < T.num_faces; ++g)
      if (g != f && in_front(g)) return false;
    return true;
  }
  if (T.num_faces <= kSmallBlockFaces) return winding_number(*F.shape, p) >= 0.5;
  if (f < 0) return !in_front(T.edge_f[e][0]) && !in_front(T.edge_f[e][1]);
  for (int k = T.face_offset[f]; k < T.face_offset[f + 1]; ++k) {
    const int ek = T.face_edges[k];
    if (T.edge_kind[ek] != EdgeKind::Convex) continue;
    if (in_front(T.edge_f[ek][0] == f ? T.edge_f[ek][1] : T.edge_f[ek][0])) return false;
  }
  return true;
}

/// Closed polygon test for the foot y on face f. Feet within eps_pos of a convex boundary edge or
/// a convex vertex are V-E / V-V territory and excluded, unless the vertex penetrates (then no V-E /
/// V-V exists and the face is the constraint). Feet on reflex or flat edges stay V-F.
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

/// A penetrating V-F on face f (d_f < 0) names f as the face the vertex entered through. Any other
/// face whose plane the vertex is less deep behind (that it lies over, and that no edge of the
/// vertex's own block points through) is the shallower way in, and its own V-F (or the V-E / V-V at the edge between them) is the contact:
/// a vertex resting on a column's side at d = 0 while 0.23 m above the bottom face of that column
/// is not 0.23 m deep in its bottom. Faces compared: every face of a convex block; for another
/// block with few faces, those with the foot on them; on the OBT, the faces across f's edges.
bool shallowest_face(const BlockFrame& F, int f, const BlockFrame& A, int v, double d_f, const NarrowTolerances& tol) {
  const Topology& T = *F.topo;
  const Vec3& p = A.shape->vertices[v];
  auto shallower = [&](int g) {
    if (g == f) return false;
    const double d = F.face_n[g].dot(p) - F.face_off[g];
    if (!(d > d_f + tol.eps_pos)) return false;
    // Only a way in for this vertex if it would be a V-F there (the same admissibility): then
    // that V-F holds the vertex. A side the vertex lies 2 mm behind with its edges 0.15 degrees
    // into it is the way in, not the bottom 0.18 m away.
    if (!star_side(A, v, F.face_n[g], +1, tol.eps_star)) return false;
    return T.convex || foot_interior(F, g, p - d * F.face_n[g], true, tol);
  };
  if (T.num_faces <= kSmallBlockFaces) {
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

// ---------------------------------------------------------------------------------------------
// Entrance-plane candidates (formulation section 6, contact-detection.md sections 5.3 and 6).
// Frame: vertex P of block A, feature of block B; n points from B towards A.

struct Cnd {
  Vec3 n;
  double d;
  bool adm;
  int kind;       // 0 P-P, 1 L-L, 2 parallel
  bool owner_a;   // the plane belongs to A
  int face;       // P-P face
  int ea, eb;     // L-L / parallel edges of A and B
};

/// Chooses: an admissible parallel-edge normal overrides; else the admissible candidate with the
/// largest d (first on ties). -1 if no candidate separates locally: then the pair is not a V-E / V-V
/// contact (the vertex is inside the other block's corner, and a V-F or E-E describes it).
int choose(const std::vector<Cnd>& c) {
  for (size_t k = 0; k < c.size(); ++k)
    if (c[k].kind == 2 && c[k].adm) return static_cast<int>(k);
  int best = -1;
  for (size_t k = 0; k < c.size(); ++k)
    if (c[k].adm && c[k].kind != 2 && (best < 0 || c[k].d > c[best].d)) best = static_cast<int>(k);
  return best;
}

void ve_candidates(const BlockFrame& A, int p, const BlockFrame& B, int e, const Vec3& q,
                   const NarrowTolerances& tol, std::vector<Cnd>& out) {
  out.clear();
  const Topology& TA = *A.topo;
  const Topology& TB = *B.topo;
  const Vec3& P = A.shape->vertices[p];
  const Vec3 r = P - q;
  Vec3 w1, w2, ev;
  edge_wedge(B, e, w1, w2, ev);
  const Vec3 eh = ev.normalized();
  const double ea_ = tol.eps_adm;
  auto okB = [&](const Vec3& n) { return n.dot(w1) <= ea_ && n.dot(w2) <= ea_; };
  // The vertex's edges may point into a P-P plane by up to eps_star, as for V-F (try_vf): a
  // corner of a block tilted against the edge's face would otherwise have only the other face,
  // behind whose plane it may lie while it is above the first face (a bogus deep contact).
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
    out.push_back({n, n.dot(r), adm, 2, false, -1, ea, e});
  }
  // P-P with the two faces of the edge.
  for (int s = 0; s < 2; ++s) {
    const int f = TB.edge_f[e][s];
    const Vec3& n = B.face_n[f];
    const bool adm = okB(n) && sa_pp.side(n, +1);
    out.push_back({n, n.dot(r), adm, 0, false, f, -1, e});
  }
  // L-L of the edge with each (non-parallel) edge at P.
  for (int k = TA.vedge_offset[p]; k < TA.vedge_offset[p + 1]; ++k) {
    const int ea = TA.vedges[k];
    const Vec3 u = A.shape->vertices[other_end(TA, ea, p)] - P;
    const Vec3 c = u.cross(ev);
    if (c.norm() < tol.eps_ang * u.norm() * ev.norm()) continue;
    auto [n, adm] = oriented_ll_normal(c, r, okB);
    adm = adm && sa.side(n, +1);
    out.push_back({n, n.dot(r), adm, 1, false, -1, ea, e});
  }
}

/// V-V: P of A (block i), Q of B (block j); n from B towards A.
void vv_candidates(const BlockFrame& A, int p, const BlockFrame& B, int q, const NarrowTolerances& tol,
                   std::vector<Cnd>& out) {
  out.clear();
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
      out.push_back({n, n.dot(r), adm, 2, false, -1, ea, eb});
    }
  }
  for (int k = TB.vface_offset[q]; k < TB.vface_offset[q + 1]; ++k) {
    const int f = TB.vfaces[k];
    const Vec3& n = B.face_n[f];
    out.push_back({n, n.dot(r), sa_pp.side(n, +1) && sb.side(n, -1), 0, false, f, -1, -1});
  }
  for (int k = TA.vface_offset[p]; k < TA.vface_offset[p + 1]; ++k) {
    const int f = TA.vfaces[k];
    const Vec3 n = -A.face_n[f];
    out.push_back({n, n.dot(r), sa.side(n, +1) && sb_pp.side(n, -1), 0, true, f, -1, -1});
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
      out.push_back({n, n.dot(r), adm, 1, false, -1, ea, eb});
    }
  }
}

inline Feature vfeat(int v) { return Feature{v, -1, false}; }
inline Feature ffeat(int f) { return Feature{f, -1, true}; }
inline Feature efeat(const Topology& t, int e) { return Feature{t.edge_v[e][0], t.edge_v[e][1], false}; }

struct Scratch {
  std::vector<Cand> cands;
  std::vector<Cnd> cnd;
  std::vector<int> group;
  std::vector<Vec3> group_n;
  std::vector<int> members;
  std::vector<std::array<double, 3>> pts;
  std::vector<int> order, hull, alive;
  std::vector<int> iv, ifc, ie, jv, jfc, je;  // features near the overlap region (prune)
};

Scratch& scratch() {
  // libdda is linked, not dlopen'ed: the initial-exec TLS model reaches the scratch without a
  // __tls_get_addr call (about 1 % of a paper-complex run, one call per block pair).
#if defined(__GNUC__)
  thread_local Scratch s __attribute__((tls_model("initial-exec")));
#else
  thread_local Scratch s;
#endif
  return s;
}

/// One vertex pass: vertices of A (the vertex owner) against features of B, with the roles and
/// the contact ids fixed. The try_* functions are the exact tests of one feature pair; the loops
/// of vertex_pass and the replay of recorded pairs (narrow_phase_cached) both call them, so the
/// two give the same contacts.
struct VertexPass {
  const BlockFrame& FA;
  const BlockFrame& FB;
  bool a_is_i;
  const NarrowTolerances& tol;
  int id_i, id_j;
  Scratch& S;

  Cand point_candidate(int rank, ContactType type, double d0) const {
    Cand c;
    c.rank = rank;
    c.g.type = type;
    c.g.block_i = id_i;
    c.g.block_j = id_j;
    c.g.d0 = d0;
    return c;
  }

  /// V-F (4.1 steps 1-3, 6); `first` = first candidate of vertex p (cluster de-duplication).
  void try_vf(int p, int f, size_t first) const {
    const Topology& TB = *FB.topo;
    const double ctl = tol.ctl;
    const Vec3& P = FA.shape->vertices[p];
    if (!in_box(P, FB.face_lo[f], FB.face_hi[f], ctl)) return;
    const Vec3& n = FB.face_n[f];
    const double d = n.dot(P) - FB.face_off[f];
    if (d < -ctl || d > ctl) return;
    const Vec3 y = P - d * n;
    if (!foot_interior(FB, f, y, d < -tol.eps_pos, tol)) return;
    const bool doubtful =
        d < -tol.deep() && !(really_inside(FB, f, -1, P, tol.eps_pos) && shallowest_face(FB, f, FA, p, d, tol));
    if (!star_side(FA, p, n, +1, tol.eps_star)) return;
    const int cl = TB.cluster[f];
    for (size_t k = first; k < S.cands.size(); ++k) {
      Cand& c = S.cands[k];
      if (c.rank == kRankVF && c.cluster == cl) {
        if (f < c.face) {
          c.face = f;
          (a_is_i ? c.g.feature_j : c.g.feature_i) = ffeat(f);
        }
        return;
      }
    }
    Cand c = point_candidate(kRankVF, ContactType::VertexFace, d);
    c.cluster = cl;
    c.face = f;
    c.g.doubtful = doubtful;
    if (a_is_i) {
      c.g.plane_owner_i = false;
      c.g.feature_i = vfeat(p);
      c.g.feature_j = ffeat(f);
      c.g.point_i = P;
      c.g.point_j = y;
      c.g.normal = n;
    } else {
      c.g.plane_owner_i = true;
      c.g.feature_i = ffeat(f);
      c.g.feature_j = vfeat(p);
      c.g.point_i = y;
      c.g.point_j = P;
      c.g.normal = -n;
    }
    S.cands.push_back(c);
  }

  /// V-E on a convex edge (4.1 step 4).
  void try_ve(int p, int e) const {
    const Topology& TB = *FB.topo;
    const Polyhedron& PB = *FB.shape;
    const double ctl = tol.ctl;
    const Vec3& P = FA.shape->vertices[p];
    if (!in_box(P, FB.edge_lo[e], FB.edge_hi[e], ctl)) return;
    const Vec3& xa = PB.vertices[TB.edge_v[e][0]];
    const Vec3& xb = PB.vertices[TB.edge_v[e][1]];
    const Vec3 ev = xb - xa;
    const double l2 = ev.squaredNorm(), l = std::sqrt(l2);
    const double t = (P - xa).dot(ev) / l2;
    if (t * l <= tol.eps_pos || t * l >= l - tol.eps_pos) return;
    const Vec3 q = xa + t * ev;
    const Vec3 r = P - q;
    if (r.squaredNorm() > ctl * ctl) return;
    Vec3 w1, w2, evv;
    edge_wedge(FB, e, w1, w2, evv);
    if (r.dot(w1) > tol.eps_pos || r.dot(w2) > tol.eps_pos) return;
    ve_candidates(FA, p, FB, e, q, tol, S.cnd);
    const int pick = choose(S.cnd);
    if (pick < 0) return;
    const Cnd& ch = S.cnd[pick];
    Cand c = point_candidate(kRankVE, ContactType::VertexEdge, ch.d);
    // Deep but the vertex is not inside the edge's block: a misclassified corner (as for V-F).
    c.g.doubtful = ch.d < -tol.deep() && !really_inside(FB, -1, e, P, tol.eps_pos);
    if (a_is_i) {
      c.g.plane_owner_i = false;
      c.g.feature_i = vfeat(p);
      c.g.feature_j = efeat(TB, e);
      c.g.point_i = P;
      c.g.point_j = q;
      c.g.normal = ch.n;
    } else {
      c.g.plane_owner_i = true;
      c.g.feature_i = efeat(TB, e);
      c.g.feature_j = vfeat(p);
      c.g.point_i = q;
      c.g.point_j = P;
      c.g.normal = -ch.n;
    }
    S.cands.push_back(c);
  }

  /// V-V between convex vertices, each in the other's exterior cone (4.1 step 5); pass 1 only.
  void try_vv(int p, int qv) const {
    const Topology& TA = *FA.topo;
    const Topology& TB = *FB.topo;
    const Polyhedron& PB = *FB.shape;
    const double ctl = tol.ctl;
    const Vec3& P = FA.shape->vertices[p];
    const Vec3& Q = PB.vertices[qv];
    const Vec3 r = P - Q;
    if (r.squaredNorm() > ctl * ctl) return;
    for (int k = TB.vedge_offset[qv]; k < TB.vedge_offset[qv + 1]; ++k) {
      const Vec3 u = PB.vertices[other_end(TB, TB.vedges[k], qv)] - Q;
      if (r.dot(u) > tol.eps_pos * u.norm()) return;
    }
    for (int k = TA.vedge_offset[p]; k < TA.vedge_offset[p + 1]; ++k) {
      const Vec3 u = FA.shape->vertices[other_end(TA, TA.vedges[k], p)] - P;
      if ((-r).dot(u) > tol.eps_pos * u.norm()) return;
    }
    vv_candidates(FA, p, FB, qv, tol, S.cnd);
    const int pick = choose(S.cnd);
    if (pick < 0) return;
    const Cnd& ch = S.cnd[pick];
    Cand c = point_candidate(kRankVV, ContactType::VertexVertex, ch.d);
    c.g.doubtful = ch.d < -tol.deep() && !really_inside(FB, -1, TB.vedges[TB.vedge_offset[qv]], P, tol.eps_pos);
    c.g.plane_owner_i = ch.owner_a;
    c.g.feature_i = vfeat(p);
    c.g.feature_j = vfeat(qv);
    c.g.point_i = P;
    c.g.point_j = Q;
    c.g.normal = ch.n;
    S.cands.push_back(c);
  }
};

/// Vertices of A (the vertex owner) against faces, convex edges and convex vertices of B.
/// With `rec`, also records every pair within `loose` (>= CTL) of each other by a bound that
/// holds for every later pose in which no vertex moved more than (loose - CTL) / 2: the face box
/// and a lower bound of the distance to the face for V-F, the segment distance for V-E, |P - Q|
/// for V-V.
void vertex_pass(const Side& A, const Side& B, bool a_is_i, const NarrowTolerances& tol, int id_i, int id_j,
                 Scratch& S, std::vector<FeaturePair>* rec, double loose) {
  const VertexPass V{*A.F, *B.F, a_is_i, tol, id_i, id_j, S};
  const BlockFrame& FA = *A.F;
  const BlockFrame& FB = *B.F;
  const Topology& TA = *FA.topo;
  const Topology& TB = *FB.topo;
  const Polyhedron& PB = *FB.shape;
  const double reach = rec ? loose : tol.ctl;
  each(A.verts, TA.num_vertices, [&](int p) {
    if (TA.vertex_kind[p] == VertexKind::Flat) return;
    const Vec3& P = FA.shape->vertices[p];
    if (!in_box(P, B.lo, B.hi, reach)) return;
    const size_t first = S.cands.size();
    each(B.faces, TB.num_faces, [&](int f) {
      if (rec && in_box(P, FB.face_lo[f], FB.face_hi[f], loose) && face_dist_lower_bound(FB, f, P) <= loose + tol.eps_pos)
        rec->push_back({FeaturePair::kVF, p, f});
      V.try_vf(p, f, first);
    });
    each(B.edges, TB.num_edges(), [&](int e) {
      if (TB.edge_kind[e] != EdgeKind::Convex) return;
      if (rec && in_box(P, FB.edge_lo[e], FB.edge_hi[e], loose) &&
          seg_dist2(P, PB.vertices[TB.edge_v[e][0]], PB.vertices[TB.edge_v[e][1]]) <= loose * loose)
        rec->push_back({FeaturePair::kVE, p, e});
      V.try_ve(p, e);
    });
    if (!a_is_i || TA.vertex_kind[p] != VertexKind::Convex) return;
    each(B.verts, TB.num_vertices, [&](int qv) {
      if (TB.vertex_kind[qv] != VertexKind::Convex) return;
      if (rec && (P - PB.vertices[qv]).squaredNorm() <= loose * loose) rec->push_back({FeaturePair::kVV, p, qv});
      V.try_vv(p, qv);
    });
  });
}

/// Crossing E-E of convex edges e1 of I and e2 of J (4.2).
void try_ee(const BlockFrame& FI, const BlockFrame& FJ, int e1, int e2, const NarrowTolerances& tol, int id_i,
            int id_j, Scratch& S) {
  const Topology& TI = *FI.topo;
  const Topology& TJ = *FJ.topo;
  const double ctl = tol.ctl, ep = tol.eps_pos, ea_ = tol.eps_adm;
  if (!boxes_overlap(FI.edge_lo[e1], FI.edge_hi[e1], FJ.edge_lo[e2], FJ.edge_hi[e2], ctl)) return;
  const Vec3& x1 = FI.shape->vertices[TI.edge_v[e1][0]];
  const Vec3& x2 = FI.shape->vertices[TI.edge_v[e1][1]];
  const Vec3 a = x2 - x1;
  const double aa = a.squaredNorm(), la = std::sqrt(aa);
  const Vec3& x3 = FJ.shape->vertices[TJ.edge_v[e2][0]];
  const Vec3& x4 = FJ.shape->vertices[TJ.edge_v[e2][1]];
  const Vec3 b = x4 - x3;
  const double bb = b.squaredNorm(), lb = std::sqrt(bb);
  const Vec3 cr = a.cross(b);
  const double crn = cr.norm();
  if (crn < tol.eps_ang * la * lb) return;
  const Vec3 w = x1 - x3;
  const double ab = a.dot(b), aw = a.dot(w), bw = b.dot(w);
  const double den = aa * bb - ab * ab;
  const double s = (ab * bw - bb * aw) / den;
  const double t = (aa * bw - ab * aw) / den;
  if (s * la <= ep || s * la >= la - ep || t * lb <= ep || t * lb >= lb - ep) return;
  Vec3 n = cr / crn;
  if (!in_cone(FJ, e2, n, ea_)) {
    n = -n;
    if (!in_cone(FJ, e2, n, ea_)) return;
  }
  if (!in_cone(FI, e1, -n, ea_)) return;
  const Vec3 P = x1 + s * a, Q = x3 + t * b;
  const double d0 = n.dot(P - Q);
  if (d0 < -ctl || d0 > ctl) return;
  bool doubtful = false;
  if (d0 < -tol.deep()) {
    // A deep crossing is doubtful if it lies nearer an edge end than its depth (there the end
    // vertex's V-F / V-E / V-V describe the corner) or a crossing point is not inside the other
    // block. Two edges whose lines pass 0.38 m apart next to a 5 mm corner overlap are not a
    // 0.38 m deep E-E; an edge hitting another block's side just below its corner, tracked since
    // it touched, is (docs/departures.md).
    const double margin = std::min({s * la, la - s * la, t * lb, lb - t * lb});
    doubtful = margin <= -d0 || !(really_inside(FJ, -1, e2, P, ep) && really_inside(FI, -1, e1, Q, ep));
  }
  Cand c;
  c.rank = kRankEE;
  c.g.type = ContactType::EdgeEdge;
  c.g.block_i = id_i;
  c.g.block_j = id_j;
  c.g.plane_owner_i = false;
  c.g.feature_i = efeat(TI, e1);
  c.g.feature_j = efeat(TJ, e2);
  c.g.point_i = P;
  c.g.point_j = Q;
  c.g.normal = n;
  c.g.d0 = d0;
  c.g.doubtful = doubtful;
  S.cands.push_back(c);
}

/// Crossing E-E between convex edges (4.2). With `rec`, also records the pairs whose segments
/// are within `loose` (a crossing E-E within CTL has its segments within CTL).
void edge_pass(const Side& I, const Side& J, const NarrowTolerances& tol, int id_i, int id_j, Scratch& S,
               std::vector<FeaturePair>* rec, double loose) {
  const BlockFrame& FI = *I.F;
  const BlockFrame& FJ = *J.F;
  const Topology& TI = *FI.topo;
  const Topology& TJ = *FJ.topo;
  const double reach = rec ? loose : tol.ctl;
  each(I.edges, TI.num_edges(), [&](int e1) {
    if (TI.edge_kind[e1] != EdgeKind::Convex) return;
    const Vec3& lo1 = FI.edge_lo[e1];
    const Vec3& hi1 = FI.edge_hi[e1];
    if (!boxes_overlap(lo1, hi1, J.lo, J.hi, reach)) return;
    each(J.edges, TJ.num_edges(), [&](int e2) {
      if (TJ.edge_kind[e2] != EdgeKind::Convex) return;
      if (!boxes_overlap(lo1, hi1, FJ.edge_lo[e2], FJ.edge_hi[e2], reach)) return;
      if (rec && seg_seg_dist2(FI.shape->vertices[TI.edge_v[e1][0]], FI.shape->vertices[TI.edge_v[e1][1]],
                               FJ.shape->vertices[TJ.edge_v[e2][0]], FJ.shape->vertices[TJ.edge_v[e2][1]]) <=
                     loose * loose)
        rec->push_back({FeaturePair::kEE, e1, e2});
      try_ee(FI, FJ, e1, e2, tol, id_i, id_j, S);
    });
  });
}

inline double cross2(const std::array<double, 3>& o, const std::array<double, 3>& a,
                     const std::array<double, 3>& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}
inline double dist2d(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

/// Interpolated d at p over segment (a, b) if p lies on it within eps; else +inf.
double seg_interp(const std::array<double, 3>& p, const std::array<double, 3>& a, const std::array<double, 3>& b,
                  double eps) {
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double l2 = dx * dx + dy * dy;
  if (l2 <= 0) return std::numeric_limits<double>::infinity();
  const double l = std::sqrt(l2);
  const double t = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2;
  if (t * l < -eps || t * l > l + eps) return std::numeric_limits<double>::infinity();
  if (std::abs(cross2(a, b, p)) / l > eps) return std::numeric_limits<double>::infinity();
  const double tc = std::clamp(t, 0.0, 1.0);
  return a[2] + tc * (b[2] - a[2]);
}

/// Interpolated d at p over triangle (a, b, c) if p lies in it within eps (non-degenerate); else +inf.
double tri_interp(const std::array<double, 3>& p, const std::array<double, 3>& a, const std::array<double, 3>& b,
                  const std::array<double, 3>& c, double eps) {
  double area = cross2(a, b, c);
  const double lab = dist2d(a, b), lbc = dist2d(b, c), lca = dist2d(c, a);
  const double lmax = std::max({lab, lbc, lca});
  if (std::abs(area) <= eps * lmax) return std::numeric_limits<double>::infinity();  // degenerate
  const double sg = area > 0 ? 1 : -1;
  const double ca = sg * cross2(b, c, p), cb = sg * cross2(c, a, p), cc = sg * cross2(a, b, p);
  if (ca < -eps * lbc || cb < -eps * lca || cc < -eps * lab) return std::numeric_limits<double>::infinity();
  area = std::abs(area);
  const double la = ca / area, lb = cb / area;
  return la * a[2] + lb * b[2] + (1 - la - lb) * c[2];
}

/// Lower-hull reduction of one normal group (5.2). `m` indexes S.cands; marks dropped ones and
/// sets the tributary area of the kept ones.
void reduce_group(const std::vector<int>& m, const Vec3& n, const NarrowTolerances& tol, Scratch& S) {
  const int k = static_cast<int>(m.size());
  const Vec3 e1 = n.cross(std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).normalized();
  const Vec3 e2 = n.cross(e1);
  auto& pts = S.pts;
  pts.resize(k);
  for (int a = 0; a < k; ++a) {
    const ContactGeometry& g = S.cands[m[a]].g;
    pts[a] = {e1.dot(g.point_i), e2.dot(g.point_i), g.d0};
  }
  const double ep = tol.eps_pos, ed = tol.eps_d;
  auto& alive = S.alive;
  alive.assign(k, 1);
  // Coincident points: keep the lowest d (first on ties).
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b)
      if (a != b && alive[a] && alive[b] && dist2d(pts[a], pts[b]) <= ep &&
          (pts[b][2] < pts[a][2] || (pts[b][2] == pts[a][2] && b < a))) {
        alive[a] = 0;
        break;
      }
  // 2D convex hull (monotone chain, collinear points removed) of the surviving points.
  auto& ord = S.order;
  ord.clear();
  for (int a = 0; a < k; ++a)
    if (alive[a]) ord.push_back(a);
  std::sort(ord.begin(), ord.end(), [&](int a, int b) {
    return pts[a][0] < pts[b][0] || (pts[a][0] == pts[b][0] && pts[a][1] < pts[b][1]);
  });
  auto& H = S.hull;
  H.clear();
  if (ord.size() <= 2) {
    H = ord;
  } else {
    std::vector<int>& h = H;
    h.resize(2 * ord.size());
    int cnt = 0;
    auto push = [&](int idx, int floor_) {
      while (cnt >= floor_ + 2) {
        const auto& o = pts[h[cnt - 2]];
        const auto& q = pts[h[cnt - 1]];
        const auto& p = pts[idx];
        if (cross2(o, q, p) <= ep * dist2d(o, p)) --cnt; else break;
      }
      h[cnt++] = idx;
    };
    for (int idx : ord) push(idx, 0);
    const int lower = cnt - 1;
    for (int i = static_cast<int>(ord.size()) - 2; i >= 0; --i) push(ord[i], lower);
    h.resize(cnt - 1);
    if (h.size() == 2 && h[0] == h[1]) h.resize(1);
  }
  std::vector<char> on_hull(k, 0);
  for (int idx : H) on_hull[idx] = 1;
  // Interior (or collinear boundary) points: drop if on or above the lower hull of the others.
  const int nh = static_cast<int>(H.size());
  for (int idx : ord) {
    if (on_hull[idx]) continue;
    const auto& p = pts[idx];
    double best = std::numeric_limits<double>::infinity();
    if (nh == 2) {
      best = seg_interp(p, pts[H[0]], pts[H[1]], ep);
    } else {
      for (int t = 1; t + 1 < nh && best == std::numeric_limits<double>::infinity(); ++t)
        best = tri_interp(p, pts[H[0]], pts[H[t]], pts[H[t + 1]], ep);
      for (int t = 0; t < nh && best == std::numeric_limits<double>::infinity(); ++t)
        best = seg_interp(p, pts[H[t]], pts[H[(t + 1) % nh]], ep);
    }
    if (p[2] >= best - ed) {
      alive[idx] = 0;
      continue;
    }
    // Full search over segments and triangles of the other surviving points.
    bool drop = false;
    for (int a = 0; a < k && !drop; ++a) {
      if (a == idx || !alive[a]) continue;
      for (int b = a + 1; b < k && !drop; ++b) {
        if (b == idx || !alive[b]) continue;
        if (p[2] >= seg_interp(p, pts[a], pts[b], ep) - ed) {
          drop = true;
          break;
        }
        for (int c = b + 1; c < k; ++c) {
          if (c == idx || !alive[c]) continue;
          if (p[2] >= tri_interp(p, pts[a], pts[b], pts[c], ep) - ed) {
            drop = true;
            break;
          }
        }
      }
    }
    if (drop) alive[idx] = 0;
  }
  // Tributary area: the hull polygon shared equally among the kept points.
  double area = 0;
  if (nh >= 3) {
    for (int t = 0; t < nh; ++t) {
      const auto& a = pts[H[t]];
      const auto& b = pts[H[(t + 1) % nh]];
      area += a[0] * b[1] - a[1] * b[0];
    }
    area = 0.5 * std::abs(area);
  }
  int kept = 0;
  for (int a = 0; a < k; ++a) kept += alive[a];
  for (int a = 0; a < k; ++a) {
    Cand& c = S.cands[m[a]];
    if (!alive[a]) {
      c.dropped = true;
    } else {
      c.g.area = kept > 0 ? area / kept : 0;
    }
  }
}

inline auto feature_key(const Feature& f) { return std::make_tuple(f.a, f.b, f.is_face); }
inline auto contact_key(const ContactGeometry& g) {
  return std::make_tuple(g.block_i, g.block_j, static_cast<int>(g.type), g.plane_owner_i, feature_key(g.feature_i),
                         feature_key(g.feature_j));
}

void reduce_and_emit(Scratch& S, size_t n_point, const NarrowTolerances& tol, std::vector<ContactGeometry>& out);

/// Largest separation of the two blocks' convex hulls over the separating-axis candidates (face
/// normals of both, cross products of their edges): negative = the hulls overlap by at least that
/// much along every axis. For small blocks only (landslide blocks, not the OBT).
double hull_separation(const BlockFrame& a, const BlockFrame& b) {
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
  for (const Vec3& n : a.face_n) best = std::max(best, sep(n));
  for (const Vec3& n : b.face_n) best = std::max(best, sep(n));
  const Topology& ta = *a.topo;
  const Topology& tb = *b.topo;
  for (int e1 = 0; e1 < ta.num_edges(); ++e1) {
    const Vec3 d1 = va[ta.edge_v[e1][1]] - va[ta.edge_v[e1][0]];
    for (int e2 = 0; e2 < tb.num_edges(); ++e2)
      best = std::max(best, sep(d1.cross(vb[tb.edge_v[e2][1]] - vb[tb.edge_v[e2][0]])));
  }
  return best;
}

/// Between two landslide blocks the hulls decide for every deep contact (deeper than 5 % of CTL).
/// A vertex or edge point really inside the other block at depth delta makes the hulls overlap by
/// at least delta along every axis (each block is wider than delta). So a contact is confirmed when
/// the hull overlap is at least half its depth, and doubtful (contact.h) when it is less, whatever
/// its features say. Both ways were seen on paper-complex: two tumbling blocks whose crossing
/// edges changed from step to step (each new E-E deep by its features, and matching no record) lost
/// every contact and passed 3 m into each other at dt = 4e-4; and a vertex beside an edge, 1.4 cm
/// into the other block by its hull, came out 9.5 cm deep behind a face and forced thousands of
/// steps at dt = 2e-4.
void judge_deep_by_hulls(Scratch& S, const BlockFrame& fi, const BlockFrame& fj, const NarrowTolerances& tol) {
  if (fi.topo->num_faces > kSmallBlockFaces || fj.topo->num_faces > kSmallBlockFaces) return;
  bool any = false;
  for (const Cand& c : S.cands) any = any || c.g.d0 < -tol.deep();
  if (!any) return;
  const double overlap = -hull_separation(fi, fj);
  for (Cand& c : S.cands)
    if (c.g.d0 < -tol.deep()) c.g.doubtful = overlap < 0.5 * -c.g.d0 - tol.eps_pos;
}

}  // namespace

void narrow_phase(const BlockFrame& fi, const BlockFrame& fj, const FeatureSubset& sub_j, const NarrowTolerances& tol,
                  int id_i, int id_j, std::vector<ContactGeometry>& out, RecordedPairs* record, double skin) {
  Scratch& S = scratch();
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
    // Every test below needs its features within CTL of both blocks' boxes (a vertex in a face or
    // edge box enlarged by CTL, two edge boxes overlapping with CTL, |P - Q| <= CTL): only features
    // whose box meets R = (box_i + CTL) n (box_j + CTL) can take part. Flat vertices and non-convex
    // edges are never candidates either.
    const double m = reach * (1 + 1e-9);
    const Vec3 rlo = I.lo.cwiseMax(J.lo) - Vec3::Constant(m);
    const Vec3 rhi = I.hi.cwiseMin(J.hi) + Vec3::Constant(m);
    auto filter = [&](const BlockFrame& F, const std::vector<int>* fs, const std::vector<int>* vs,
                      const std::vector<int>* es, std::vector<int>& fo, std::vector<int>& vo, std::vector<int>& eo) {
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
        if (T.edge_kind[e] == EdgeKind::Convex && boxes_overlap(F.edge_lo[e], F.edge_hi[e], rlo, rhi, 0))
          eo.push_back(e);
      });
    };
    filter(fi, nullptr, nullptr, nullptr, S.ifc, S.iv, S.ie);
    filter(fj, sub_j.faces, sub_j.vertices, sub_j.edges, S.jfc, S.jv, S.je);
    I.faces = &S.ifc;
    I.verts = &S.iv;
    I.edges = &S.ie;
    J.faces = &S.jfc;
    J.verts = &S.jv;
    J.edges = &S.je;
  }
  vertex_pass(I, J, true, tol, id_i, id_j, S, record ? &record->vi : nullptr, reach);
  vertex_pass(J, I, false, tol, id_i, id_j, S, record ? &record->vj : nullptr, reach);
  const size_t n_point = S.cands.size();
  edge_pass(I, J, tol, id_i, id_j, S, record ? &record->ee : nullptr, reach);
  judge_deep_by_hulls(S, fi, fj, tol);
  reduce_and_emit(S, n_point, tol, out);
}

void narrow_phase_recorded(const BlockFrame& fi, const BlockFrame& fj, const RecordedPairs& pairs,
                           const NarrowTolerances& tol, int id_i, int id_j, std::vector<ContactGeometry>& out) {
  Scratch& S = scratch();
  S.cands.clear();
  // The same tests in the same order as vertex_pass / edge_pass, on the recorded pairs only.
  auto replay = [&](const VertexPass& V, const std::vector<FeaturePair>& list) {
    int p = -1;
    size_t first = 0;
    for (const FeaturePair& fp : list) {
      if (fp.a != p) {
        p = fp.a;
        first = S.cands.size();
      }
      if (fp.kind == FeaturePair::kVF) V.try_vf(fp.a, fp.b, first);
      else if (fp.kind == FeaturePair::kVE) V.try_ve(fp.a, fp.b);
      else V.try_vv(fp.a, fp.b);
    }
  };
  replay(VertexPass{fi, fj, true, tol, id_i, id_j, S}, pairs.vi);
  replay(VertexPass{fj, fi, false, tol, id_i, id_j, S}, pairs.vj);
  const size_t n_point = S.cands.size();
  for (const FeaturePair& fp : pairs.ee) try_ee(fi, fj, fp.a, fp.b, tol, id_i, id_j, S);
  judge_deep_by_hulls(S, fi, fj, tol);
  reduce_and_emit(S, n_point, tol, out);
}

namespace {

/// 5.1 de-duplication and the 5.2 lower-hull reduction of the candidates in S (the first
/// `n_point` are V-F / V-E / V-V, the rest E-E); appends the kept ones to `out`.
void reduce_and_emit(Scratch& S, size_t n_point, const NarrowTolerances& tol, std::vector<ContactGeometry>& out) {
  if (S.cands.empty()) return;
  // 5.1: an E-E at the point of a lower-dimensional record is the same contact.
  for (size_t k = n_point; k < S.cands.size(); ++k) {
    const ContactGeometry& g = S.cands[k].g;
    for (size_t l = 0; l < n_point; ++l) {
      const ContactGeometry& h = S.cands[l].g;
      if ((g.point_i - h.point_i).norm() <= tol.eps_pos && (g.point_j - h.point_j).norm() <= tol.eps_pos) {
        S.cands[k].dropped = true;
        break;
      }
    }
  }
  // Deterministic order before the reduction (so that a restricted and a full search agree).
  std::sort(S.cands.begin(), S.cands.end(),
            [](const Cand& a, const Cand& b) { return contact_key(a.g) < contact_key(b.g); });
  // 5.2: group by entrance normal, lower-hull reduction per group.
  S.group.assign(S.cands.size(), -1);
  S.group_n.clear();
  const double cos_eq = std::cos(tol.eps_ang);
  for (size_t k = 0; k < S.cands.size(); ++k) {
    if (S.cands[k].dropped) continue;
    const Vec3& n = S.cands[k].g.normal;
    int g = -1;
    for (size_t q = 0; q < S.group_n.size(); ++q)
      if (S.group_n[q].dot(n) >= cos_eq) {
        g = static_cast<int>(q);
        break;
      }
    if (g < 0) {
      g = static_cast<int>(S.group_n.size());
      S.group_n.push_back(n);
    }
    S.group[k] = g;
  }
  for (size_t q = 0; q < S.group_n.size(); ++q) {
    S.members.clear();
    for (size_t k = 0; k < S.cands.size(); ++k)
      if (S.group[k] == static_cast<int>(q)) S.members.push_back(static_cast<int>(k));
    if (S.members.size() >= 2) reduce_group(S.members, S.group_n[q], tol, S);
  }
  for (const Cand& c : S.cands)
    if (!c.dropped) out.push_back(c.g);
}

}  // namespace

std::vector<ContactGeometry> narrow_phase(const Polyhedron& bi, const Polyhedron& bj, double ctl) {
  const Topology ti = build_topology(bi), tj = build_topology(bj);
  BlockFrame fi, fj;
  fi.prepare(bi, ti);
  fj.prepare(bj, tj);
  std::vector<ContactGeometry> out;
  narrow_phase(fi, fj, FeatureSubset{}, NarrowTolerances::from_ctl(ctl), 0, 1, out);
  return out;
}

std::vector<PlaneCandidate> plane_candidates(const Polyhedron& bi, const Polyhedron& bj, const ContactGeometry& c,
                                             double ctl) {
  const Topology ti = build_topology(bi), tj = build_topology(bj);
  BlockFrame fi, fj;
  fi.prepare(bi, ti);
  fj.prepare(bj, tj);
  const NarrowTolerances tol = NarrowTolerances::from_ctl(ctl);
  std::vector<Cnd> cnd;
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
    ve_candidates(A, p, B, e, a_is_i ? c.point_j : c.point_i, tol, cnd);
  } else if (c.type == ContactType::VertexVertex) {
    vv_candidates(fi, c.feature_i.a, fj, c.feature_j.a, tol, cnd);
  } else {
    return out;
  }
  for (const Cnd& k : cnd) {
    PlaneCandidate pc;
    pc.normal = a_is_i ? k.n : Vec3(-k.n);
    pc.d = k.d;
    pc.admissible = k.adm;
    pc.plane_owner_i = a_is_i ? k.owner_a : !k.owner_a;
    pc.kind = k.kind;
    pc.face = k.face;
    const Topology& TA = a_is_i ? ti : tj;
    const Topology& TB = a_is_i ? tj : ti;
    const int ea = k.ea, eb = k.eb;
    pc.edge_i = a_is_i ? ea : eb;
    pc.edge_j = a_is_i ? eb : ea;
    (void)TA;
    (void)TB;
    out.push_back(pc);
  }
  return out;
}

}  // namespace dda
