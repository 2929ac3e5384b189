#include "contact/lower_hull.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dda {

namespace {

inline double cross2(const HullPoint& o, const HullPoint& a, const HullPoint& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}
inline double dist2d(const HullPoint& a, const HullPoint& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

constexpr double kNone = std::numeric_limits<double>::infinity();

/// Interpolated d at p over segment (a, b) if p lies on it within eps; else +inf.
double seg_interp(const HullPoint& p, const HullPoint& a, const HullPoint& b, double eps) {
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double l2 = dx * dx + dy * dy;
  if (l2 <= 0) return kNone;
  const double l = std::sqrt(l2);
  const double t = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2;
  if (t * l < -eps || t * l > l + eps) return kNone;
  if (std::abs(cross2(a, b, p)) / l > eps) return kNone;
  const double tc = std::clamp(t, 0.0, 1.0);
  return a[2] + tc * (b[2] - a[2]);
}

/// Interpolated d at p over triangle (a, b, c) if p lies in it within eps (non-degenerate); else +inf.
double tri_interp(const HullPoint& p, const HullPoint& a, const HullPoint& b, const HullPoint& c, double eps) {
  double area = cross2(a, b, c);
  const double lab = dist2d(a, b), lbc = dist2d(b, c), lca = dist2d(c, a);
  const double lmax = std::max({lab, lbc, lca});
  if (std::abs(area) <= eps * lmax) return kNone;  // degenerate
  const double sg = area > 0 ? 1 : -1;
  const double ca = sg * cross2(b, c, p), cb = sg * cross2(c, a, p), cc = sg * cross2(a, b, p);
  if (ca < -eps * lbc || cb < -eps * lca || cc < -eps * lab) return kNone;
  area = std::abs(area);
  const double la = ca / area, lb = cb / area;
  return la * a[2] + lb * b[2] + (1 - la - lb) * c[2];
}

}  // namespace

double reduce_to_lower_hull(const std::vector<HullPoint>& pts, double eps_pos, double eps_d, std::vector<char>& alive,
                            LowerHullScratch& S) {
  const int k = static_cast<int>(pts.size());
  const double ep = eps_pos, ed = eps_d;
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
  auto& on_hull = S.on_hull;
  on_hull.assign(k, 0);
  for (int idx : H) on_hull[idx] = 1;
  // Interior (or collinear boundary) points: drop if on or above the lower hull of the others.
  const int nh = static_cast<int>(H.size());
  for (int idx : ord) {
    if (on_hull[idx]) continue;
    const auto& p = pts[idx];
    double best = kNone;
    if (nh == 2) {
      best = seg_interp(p, pts[H[0]], pts[H[1]], ep);
    } else {
      for (int t = 1; t + 1 < nh && best == kNone; ++t) best = tri_interp(p, pts[H[0]], pts[H[t]], pts[H[t + 1]], ep);
      for (int t = 0; t < nh && best == kNone; ++t) best = seg_interp(p, pts[H[t]], pts[H[(t + 1) % nh]], ep);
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
  // Area of the hull polygon.
  double area = 0;
  if (nh >= 3) {
    for (int t = 0; t < nh; ++t) {
      const auto& a = pts[H[t]];
      const auto& b = pts[H[(t + 1) % nh]];
      area += a[0] * b[1] - a[1] * b[0];
    }
    area = 0.5 * std::abs(area);
  }
  return area;
}

}  // namespace dda
