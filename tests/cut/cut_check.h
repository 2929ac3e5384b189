#pragma once
// Checks of a set of blocks cut from one mass: every block valid, neighbours sharing their faces
// exactly (no T-junction: no vertex of a block inside an edge or face of a neighbour's shared
// face), and every sampled point of the mass inside exactly one block.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "geom/inside.h"
#include "geom/polyhedron.h"

namespace cut_check {

using dda::Polyhedron;
using dda::Vec3;

struct Box {
  Vec3 lo, hi;
};
inline Box box_of(const Polyhedron& p) {
  Box b{p.vertices[0], p.vertices[0]};
  for (const Vec3& v : p.vertices) {
    b.lo = b.lo.cwiseMin(v);
    b.hi = b.hi.cwiseMax(v);
  }
  return b;
}
inline bool overlap(const Box& a, const Box& b, double tol) {
  return (a.lo.array() <= b.hi.array() + tol).all() && (b.lo.array() <= a.hi.array() + tol).all();
}

/// Faces of every block that lie against another block: exactly one face of one other block has
/// the same vertices (same coordinates, reversed order). `on_boundary(face)` tells the faces on
/// the outside of the mass (ground, slip surface, source walls). Returns the faces that failed.
inline int unmatched_faces(const std::vector<Polyhedron>& blocks,
                           const std::function<bool(const std::vector<Vec3>&)>& on_boundary, std::string* first = nullptr) {
  using Key = std::vector<std::array<double, 3>>;
  std::map<Key, std::vector<std::pair<int, int>>> faces;
  auto key_of = [&](const Polyhedron& p, const std::vector<int>& f) {
    Key k;
    for (int v : f) k.push_back({p.vertices[v].x(), p.vertices[v].y(), p.vertices[v].z()});
    std::sort(k.begin(), k.end());
    return k;
  };
  for (int b = 0; b < static_cast<int>(blocks.size()); ++b)
    for (int f = 0; f < static_cast<int>(blocks[b].faces.size()); ++f)
      faces[key_of(blocks[b], blocks[b].faces[f])].emplace_back(b, f);
  int bad = 0;
  for (int b = 0; b < static_cast<int>(blocks.size()); ++b)
    for (int f = 0; f < static_cast<int>(blocks[b].faces.size()); ++f) {
      std::vector<Vec3> pts;
      for (int v : blocks[b].faces[f]) pts.push_back(blocks[b].vertices[v]);
      if (on_boundary(pts)) continue;
      const auto& same = faces[key_of(blocks[b], blocks[b].faces[f])];
      bool ok = same.size() == 2;
      if (ok) {
        const auto other = same[0].first == b ? same[1] : same[0];
        ok = other.first != b;
        // reversed orientation: the normals are opposite
        ok = ok && dda::face_normal(blocks[b], f).dot(dda::face_normal(blocks[other.first], other.second)) < -0.999999;
      }
      if (!ok) {
        if (bad == 0 && first) *first = "block " + std::to_string(b) + " face " + std::to_string(f);
        ++bad;
      }
    }
  return bad;
}

/// Vertices of one block lying strictly inside an edge of another block (T-junctions).
inline int t_junctions(const std::vector<Polyhedron>& blocks, double tol) {
  std::vector<Box> boxes;
  for (const Polyhedron& p : blocks) boxes.push_back(box_of(p));
  int n = 0;
  for (size_t a = 0; a < blocks.size(); ++a)
    for (size_t b = 0; b < blocks.size(); ++b) {
      if (a == b || !overlap(boxes[a], boxes[b], tol)) continue;
      for (const Vec3& v : blocks[a].vertices) {
        if (!overlap(Box{v, v}, boxes[b], tol)) continue;
        for (const auto& f : blocks[b].faces)
          for (size_t k = 0; k < f.size(); ++k) {
            const Vec3 &p = blocks[b].vertices[f[k]], &q = blocks[b].vertices[f[(k + 1) % f.size()]];
            const Vec3 d = q - p;
            const double t = (v - p).dot(d) / d.squaredNorm();
            if (t <= 1e-9 || t >= 1 - 1e-9) continue;
            if ((p + t * d - v).norm() < tol) ++n;
          }
      }
    }
  return n / 2;  // every edge is seen from its two faces
}

/// Random points of the mass (`inside_mass`, sampled in the box) inside no block or in two.
struct Coverage {
  int points = 0, in_none = 0, in_several = 0;
};
inline Coverage coverage(const std::vector<Polyhedron>& blocks, const Box& box,
                         const std::function<bool(const Vec3&)>& inside_mass, int samples, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Box> boxes;
  for (const Polyhedron& p : blocks) boxes.push_back(box_of(p));
  Coverage c;
  while (c.points < samples) {
    const Vec3 x(box.lo.x() + u(rng) * (box.hi.x() - box.lo.x()), box.lo.y() + u(rng) * (box.hi.y() - box.lo.y()),
                 box.lo.z() + u(rng) * (box.hi.z() - box.lo.z()));
    if (!inside_mass(x)) continue;
    ++c.points;
    int in = 0;
    for (size_t b = 0; b < blocks.size(); ++b)
      if (overlap(Box{x, x}, boxes[b], 0) && dda::winding_number(blocks[b], x) > 0.5) ++in;
    if (in == 0) ++c.in_none;
    if (in > 1) ++c.in_several;
  }
  return c;
}

}  // namespace cut_check
