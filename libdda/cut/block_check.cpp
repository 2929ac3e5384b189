#include "cut/block_check.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <utility>
#include <vector>

namespace dda {
namespace {

std::string str(long long v) { return std::to_string(v); }

// Does the closed loop (projected to 2D) have two non-adjacent edges that touch or cross?
bool loop_is_simple(const std::vector<Eigen::Vector2d>& q, double tol) {
  const size_t m = q.size();
  auto orient = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    const Eigen::Vector2d u = b - a, w = c - a;
    return u.x() * w.y() - u.y() * w.x();
  };
  for (size_t i = 0; i < m; ++i) {
    const Eigen::Vector2d &a = q[i], &b = q[(i + 1) % m];
    const Eigen::Vector2d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    for (size_t j = i + 2; j < m; ++j) {
      if (i == 0 && j == m - 1) continue;  // adjacent through the closing edge
      const Eigen::Vector2d &c = q[j], &d = q[(j + 1) % m];
      if (std::max(c.x(), d.x()) < lo.x() - tol || std::min(c.x(), d.x()) > hi.x() + tol ||
          std::max(c.y(), d.y()) < lo.y() - tol || std::min(c.y(), d.y()) > hi.y() + tol)
        continue;
      const double lab = (b - a).norm(), lcd = (d - c).norm();
      const double o1 = orient(a, b, c) / lab, o2 = orient(a, b, d) / lab;
      const double o3 = orient(c, d, a) / lcd, o4 = orient(c, d, b) / lcd;
      if (((o1 > tol && o2 < -tol) || (o1 < -tol && o2 > tol)) && ((o3 > tol && o4 < -tol) || (o3 < -tol && o4 > tol)))
        return false;  // proper crossing
      // an endpoint on the other segment (touching)
      auto on_seg = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& s0, const Eigen::Vector2d& s1, double o) {
        if (std::abs(o) > tol) return false;
        const Eigen::Vector2d dsv = s1 - s0;
        const double t = (p - s0).dot(dsv) / dsv.squaredNorm();
        return t > 0 && t < 1;
      };
      if (on_seg(c, a, b, o1) || on_seg(d, a, b, o2) || on_seg(a, c, d, o3) || on_seg(b, c, d, o4)) return false;
    }
  }
  return true;
}

}  // namespace

std::optional<std::string> find_defect_basic(const Polyhedron& p) {
  const auto nv = static_cast<long long>(p.vertices.size());
  const auto nf = static_cast<int>(p.faces.size());
  if (nv == 0) return "no vertices";
  if (nf == 0) return "no faces";
  for (long long i = 0; i < nv; ++i)
    if (!p.vertices[static_cast<size_t>(i)].allFinite()) return "vertex " + str(i) + " has a non-finite coordinate";
  std::vector<int> sorted;
  for (int f = 0; f < nf; ++f) {
    const auto& loop = p.faces[static_cast<size_t>(f)];
    if (loop.size() < 3) return "face " + str(f) + " has " + str(static_cast<long long>(loop.size())) + " vertices";
    for (int v : loop)
      if (v < 0 || v >= nv) return "face " + str(f) + ": vertex index " + str(v) + " out of range";
    sorted = loop;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return "face " + str(f) + " repeats a vertex";
  }
  Vec3 lo = p.vertices[0], hi = p.vertices[0];
  for (const Vec3& v : p.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double L = (hi - lo).norm();
  std::vector<Eigen::Vector2d> q;
  for (int f = 0; f < nf; ++f) {
    const auto& loop = p.faces[static_cast<size_t>(f)];
    Vec3 n = Vec3::Zero(), c = Vec3::Zero();
    const Vec3 o = p.vertices[static_cast<size_t>(loop[0])];
    for (size_t k = 0; k < loop.size(); ++k) {
      const Vec3 a = p.vertices[static_cast<size_t>(loop[k])] - o;
      const Vec3 b = p.vertices[static_cast<size_t>(loop[(k + 1) % loop.size()])] - o;
      n += a.cross(b);
      c += a;
    }
    const double area = 0.5 * n.norm();
    if (!(area > 1e-12 * L * L)) return "degenerate face " + str(f) + " (zero area)";
    n.normalize();
    c /= static_cast<double>(loop.size());
    for (int v : loop)
      if (std::abs(n.dot(p.vertices[static_cast<size_t>(v)] - o - c)) > 1e-6 * L) return "non-planar face " + str(f);
    if (loop.size() > 3) {
      int k = 0;
      n.cwiseAbs().maxCoeff(&k);
      const int i0 = (k + 1) % 3, i1 = (k + 2) % 3;
      q.clear();
      for (int v : loop) q.emplace_back(p.vertices[static_cast<size_t>(v)][i0], p.vertices[static_cast<size_t>(v)][i1]);
      if (!loop_is_simple(q, 1e-12 * L)) return "face " + str(f) + " is not a simple polygon";
    }
  }
  std::vector<char> used(static_cast<size_t>(nv), 0);
  for (const auto& loop : p.faces)
    for (int v : loop) used[static_cast<size_t>(v)] = 1;
  for (long long i = 0; i < nv; ++i)
    if (!used[static_cast<size_t>(i)]) return "vertex " + str(i) + " belongs to no face";
  // Every directed edge once, and its reverse once: directed edges bucketed by their start.
  std::vector<int> start(static_cast<size_t>(nv) + 1, 0);
  for (const auto& loop : p.faces)
    for (int v : loop) ++start[static_cast<size_t>(v) + 1];
  for (long long v = 0; v < nv; ++v) start[static_cast<size_t>(v) + 1] += start[static_cast<size_t>(v)];
  std::vector<int> to(static_cast<size_t>(start[static_cast<size_t>(nv)])), fill(start.begin(), start.end() - 1);
  for (const auto& loop : p.faces)
    for (size_t k = 0; k < loop.size(); ++k) to[static_cast<size_t>(fill[static_cast<size_t>(loop[k])]++)] = loop[(k + 1) % loop.size()];
  auto has = [&](int u, int w) {
    int n = 0;
    for (int i = start[static_cast<size_t>(u)]; i < start[static_cast<size_t>(u) + 1]; ++i) n += to[static_cast<size_t>(i)] == w;
    return n;
  };
  for (long long u = 0; u < nv; ++u)
    for (int i = start[static_cast<size_t>(u)]; i < start[static_cast<size_t>(u) + 1]; ++i) {
      const int w = to[static_cast<size_t>(i)];
      if (has(static_cast<int>(u), w) > 1)
        return "inconsistent orientation or non-manifold edge " + str(u) + "-" + str(w);
      if (has(w, static_cast<int>(u)) != 1) return "open: edge " + str(u) + "-" + str(w) + " belongs to 1 face";
    }
  const double V = mass_properties(p).volume;
  if (!(std::abs(V) >= 1e-12 * L * L * L)) return "zero volume";
  if (V < 0) return "inverted: faces point inward";
  return std::nullopt;
}

}  // namespace dda
