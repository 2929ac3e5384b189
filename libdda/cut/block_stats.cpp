#include "cut/block_stats.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <utility>

namespace dda {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.12g", v);
  return b;
}

}  // namespace

double block_elongation(const Polyhedron& p) {
  const MassProperties mp = mass_properties(p);
  if (!(mp.volume > 0)) return 0;
  Eigen::SelfAdjointEigenSolver<Mat3> es(mp.second_moments);
  const Vec3 l = es.eigenvalues();  // ascending
  if (!(l(0) > 0)) return 0;
  return std::sqrt(l(2) / l(0));
}

bool is_convex(const Polyhedron& p) {
  Vec3 lo = p.vertices[0], hi = p.vertices[0];
  for (const Vec3& v : p.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double tol = 1e-9 * (hi - lo).norm();
  // For every edge u -> v of face f, the face h that has v -> u: reflex if a vertex of h lies in
  // front of f's plane. Directed edges bucketed by their start vertex.
  const size_t nv = p.vertices.size();
  std::vector<int> start(nv + 1, 0);
  for (const auto& l : p.faces)
    for (int v : l) ++start[static_cast<size_t>(v) + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<std::pair<int, int>> out(static_cast<size_t>(start[nv]));  // (to, face)
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int f = 0; f < static_cast<int>(p.faces.size()); ++f) {
    const auto& l = p.faces[static_cast<size_t>(f)];
    for (size_t k = 0; k < l.size(); ++k) out[static_cast<size_t>(fill[static_cast<size_t>(l[k])]++)] = {l[(k + 1) % l.size()], f};
  }
  std::vector<Vec3> n(p.faces.size());
  for (int f = 0; f < static_cast<int>(p.faces.size()); ++f) n[static_cast<size_t>(f)] = face_normal(p, f);
  for (size_t u = 0; u < nv; ++u)
    for (int i = start[u]; i < start[u + 1]; ++i) {
      const int w = out[static_cast<size_t>(i)].first, f = out[static_cast<size_t>(i)].second;
      int h = -1;
      for (int j = start[static_cast<size_t>(w)]; j < start[static_cast<size_t>(w) + 1]; ++j)
        if (out[static_cast<size_t>(j)].first == static_cast<int>(u)) h = out[static_cast<size_t>(j)].second;
      if (h < 0) continue;
      const Vec3& o = p.vertices[u];
      for (int v : p.faces[static_cast<size_t>(h)])
        if (n[static_cast<size_t>(f)].dot(p.vertices[static_cast<size_t>(v)] - o) > tol) return false;
    }
  return true;
}

BlockStats block_statistics(const std::vector<Polyhedron>& blocks) {
  std::vector<const Polyhedron*> p;
  for (const Polyhedron& b : blocks) p.push_back(&b);
  return block_statistics(p);
}

BlockStats block_statistics(const std::vector<const Polyhedron*>& blocks) {
  BlockStats s;
  s.count = static_cast<int>(blocks.size());
  if (blocks.empty()) return s;
  std::vector<double> vol, el;
  vol.reserve(blocks.size());
  el.reserve(blocks.size());
  for (const Polyhedron* pp : blocks) {
    const Polyhedron& p = *pp;
    const MassProperties mp = mass_properties(p);
    vol.push_back(mp.volume);
    double e = 0;
    if (mp.volume > 0) {
      Eigen::SelfAdjointEigenSolver<Mat3> es(mp.second_moments);
      const Vec3 l = es.eigenvalues();
      if (l(0) > 0) e = std::sqrt(l(2) / l(0));
    }
    el.push_back(e);
    s.convex += is_convex(p) ? 1 : 0;
    s.max_faces = std::max(s.max_faces, static_cast<int>(p.faces.size()));
  }
  for (double v : vol) s.volume_total += v;
  s.volume_min = *std::min_element(vol.begin(), vol.end());
  s.volume_max = *std::max_element(vol.begin(), vol.end());
  s.volume_mean = s.volume_total / static_cast<double>(vol.size());
  s.volume_median = median(vol);
  s.elongation_min = *std::min_element(el.begin(), el.end());
  s.elongation_max = *std::max_element(el.begin(), el.end());
  s.elongation_median = median(el);
  return s;
}

static std::string g3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string format_block_stats(const BlockStats& s) {
  return "  block volume (m3): min " + g3(s.volume_min) + ", median " + g3(s.volume_median) + ", mean " + g3(s.volume_mean) +
         ", max " + g3(s.volume_max) + "\n  elongation (longest / shortest axis): min " + g3(s.elongation_min) + ", median " +
         g3(s.elongation_median) + ", max " + g3(s.elongation_max) + "; " + std::to_string(s.convex) + " of " +
         std::to_string(s.count) + " blocks convex, up to " + std::to_string(s.max_faces) + " faces";
}

std::string block_stats_json(const BlockStats& s) {
  return "{\"count\": " + std::to_string(s.count) + ", \"volume_total\": " + g(s.volume_total) +
         ", \"volume_min\": " + g(s.volume_min) + ", \"volume_median\": " + g(s.volume_median) +
         ", \"volume_mean\": " + g(s.volume_mean) + ", \"volume_max\": " + g(s.volume_max) +
         ", \"elongation_min\": " + g(s.elongation_min) + ", \"elongation_median\": " + g(s.elongation_median) +
         ", \"elongation_max\": " + g(s.elongation_max) + ", \"convex\": " + std::to_string(s.convex) +
         ", \"max_faces\": " + std::to_string(s.max_faces) + "}";
}

}  // namespace dda
