#include "contact/reduction.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace dda {

namespace {

inline auto feature_key(const Feature& f) { return std::make_tuple(f.a, f.b, f.is_face); }
/// The order of the candidates of one pair, independent of the order of blocks and faces in the
/// input (the narrow phase runs with the blocks in a canonical role, detector.cpp).
inline auto order_key(const Candidate& c) {
  return std::make_tuple(static_cast<int>(c.g.type), c.g.plane_owner_i, feature_key(c.order_i), feature_key(c.order_j));
}

/// Lower-hull reduction of one normal group: marks the dropped members and sets the tributary
/// area of the kept ones.
void reduce_group(std::vector<Candidate>& cands, const std::vector<int>& m, const Vec3& n, const NarrowTolerances& tol,
                  ReductionScratch& S) {
  const int k = static_cast<int>(m.size());
  const Vec3 e1 = n.cross(std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).normalized();
  const Vec3 e2 = n.cross(e1);
  S.pts.resize(k);
  for (int a = 0; a < k; ++a) {
    const ContactGeometry& g = cands[m[a]].g;
    S.pts[a] = {e1.dot(g.point_i), e2.dot(g.point_i), g.d0};
  }
  const double area = reduce_to_lower_hull(S.pts, tol.eps_pos, tol.eps_d, S.alive, S.hull);
  int kept = 0;
  for (int a = 0; a < k; ++a) kept += S.alive[a];
  for (int a = 0; a < k; ++a) {
    Candidate& c = cands[m[a]];
    if (!S.alive[a]) {
      c.dropped = true;
    } else {
      c.g.area = kept > 0 ? area / kept : 0;
    }
  }
}

}  // namespace

void reduce(std::vector<Candidate>& cands, size_t n_point, const NarrowTolerances& tol, ReductionScratch& S) {
  if (cands.empty()) return;
  // 5.1: an E-E at the point of a lower-dimensional record is the same contact.
  for (size_t k = n_point; k < cands.size(); ++k) {
    const ContactGeometry& g = cands[k].g;
    for (size_t l = 0; l < n_point; ++l) {
      const ContactGeometry& h = cands[l].g;
      if ((g.point_i - h.point_i).norm() <= tol.eps_pos && (g.point_j - h.point_j).norm() <= tol.eps_pos) {
        cands[k].dropped = true;
        break;
      }
    }
  }
  // One order before the reduction, whatever order the features were visited in (a restricted and
  // a full search, any numbering of the faces): its ties (the first of equal points, the first
  // normal of a group) are then decided alike.
  // The keys are unique within a pair (one candidate per type, plane owner and feature pair), so
  // sorting indices and moving each candidate once gives what sorting the candidates would.
  auto less = [](const Candidate& a, const Candidate& b) { return order_key(a) < order_key(b); };
  if (!std::is_sorted(cands.begin(), cands.end(), less)) {
    S.perm.resize(cands.size());
    for (size_t k = 0; k < cands.size(); ++k) S.perm[k] = static_cast<int>(k);
    std::sort(S.perm.begin(), S.perm.end(), [&](int a, int b) { return less(cands[a], cands[b]); });
    S.sorted.clear();
    for (int k : S.perm) S.sorted.push_back(cands[k]);
    cands.swap(S.sorted);
  }
  // 5.2: group by entrance normal, lower-hull reduction per group.
  S.group.assign(cands.size(), -1);
  S.group_n.clear();
  const double cos_eq = std::cos(tol.eps_ang);
  for (size_t k = 0; k < cands.size(); ++k) {
    if (cands[k].dropped) continue;
    const Vec3& n = cands[k].g.normal;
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
    for (size_t k = 0; k < cands.size(); ++k)
      if (S.group[k] == static_cast<int>(q)) S.members.push_back(static_cast<int>(k));
    if (S.members.size() >= 2) reduce_group(cands, S.members, S.group_n[q], tol, S);
  }
}

}  // namespace dda
