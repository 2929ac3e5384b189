// find_defect: is a polyhedron usable as a DDA block? Checks run from the cheapest and most basic
// (indices) to the most expensive (self-intersection), and the first failure is reported.
// Tolerances are relative to the block size L = bounding-box diagonal.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "geom/polyhedron.h"

namespace dda {
namespace {

std::string str(long long v) { return std::to_string(v); }

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

struct Tri {
  std::array<int, 3> v;
  int face;
  Vec3 lo, hi;
};

// Triangulates a planar face loop (indices into pts) into triangles of loop positions.
// Convex loops are fanned; others are ear-clipped in the plane of the face. Returns false if the
// loop is not a simple polygon.
bool triangulate(const std::vector<Vec3>& pts, const std::vector<int>& loop, const Vec3& n,
                 double area_tol, std::vector<std::array<int, 3>>& out) {
  const size_t m = loop.size();
  // Project onto the plane of the dominant normal axis, keeping counter-clockwise order.
  int k = 0;
  n.cwiseAbs().maxCoeff(&k);
  const int i0 = (k + 1) % 3, i1 = (k + 2) % 3;
  std::vector<Eigen::Vector2d> q(m);
  for (size_t i = 0; i < m; ++i) {
    const Vec3& p = pts[static_cast<size_t>(loop[i])];
    q[i] = Eigen::Vector2d(p[i0], p[i1]);
    if (n[k] < 0) q[i].y() = -q[i].y();
  }
  auto cross = [&](size_t a, size_t b, size_t c) {
    const Eigen::Vector2d u = q[b] - q[a], w = q[c] - q[a];
    return u.x() * w.y() - u.y() * w.x();
  };
  bool convex = true;
  for (size_t i = 0; i < m && convex; ++i) {
    if (cross(i, (i + 1) % m, (i + 2) % m) < -area_tol) convex = false;  // a reflex turn
    if (i >= 1 && i + 1 < m && cross(0, i, i + 1) < -area_tol) convex = false;  // fan folds back
  }
  if (convex) {
    for (size_t i = 1; i + 1 < m; ++i) out.push_back({loop[0], loop[i], loop[i + 1]});
    return true;
  }
  std::vector<size_t> idx(m);
  for (size_t i = 0; i < m; ++i) idx[i] = i;
  auto inside = [&](size_t p, size_t a, size_t b, size_t c) {  // closed triangle test
    const Eigen::Vector2d& x = q[p];
    auto s = [&](size_t u, size_t v) {
      const Eigen::Vector2d d = q[v] - q[u], e = x - q[u];
      return d.x() * e.y() - d.y() * e.x();
    };
    return s(a, b) >= -area_tol && s(b, c) >= -area_tol && s(c, a) >= -area_tol;
  };
  while (idx.size() > 3) {
    const size_t r = idx.size();
    bool clipped = false;
    for (size_t i = 0; i < r && !clipped; ++i) {
      const size_t a = idx[(i + r - 1) % r], b = idx[i], c = idx[(i + 1) % r];
      if (cross(a, b, c) <= area_tol) continue;  // reflex or collinear: not an ear
      bool empty = true;
      for (size_t j = 0; j < r && empty; ++j) {
        const size_t p = idx[j];
        if (p == a || p == b || p == c) continue;
        if ((q[p] - q[a]).squaredNorm() == 0 || (q[p] - q[b]).squaredNorm() == 0 ||
            (q[p] - q[c]).squaredNorm() == 0)
          continue;
        if (inside(p, a, b, c)) empty = false;
      }
      if (!empty) continue;
      out.push_back({loop[a], loop[b], loop[c]});
      idx.erase(idx.begin() + static_cast<long>(i));
      clipped = true;
    }
    if (clipped) continue;
    // No ear: drop a collinear vertex if there is one, else the loop is not simple.
    for (size_t i = 0; i < r && !clipped; ++i) {
      const size_t a = idx[(i + r - 1) % r], b = idx[i], c = idx[(i + 1) % r];
      if (std::abs(cross(a, b, c)) <= area_tol) {
        idx.erase(idx.begin() + static_cast<long>(i));
        clipped = true;
      }
    }
    if (!clipped) return false;
  }
  if (idx.size() == 3) {
    if (cross(idx[0], idx[1], idx[2]) < -area_tol) return false;
    out.push_back({loop[idx[0]], loop[idx[1]], loop[idx[2]]});
  }
  return true;
}

// Does segment [p0, p1] cross triangle t (closed), with p0 and p1 strictly on opposite sides?
bool segment_crosses(const Vec3& p0, const Vec3& p1, const Vec3& a, const Vec3& b, const Vec3& c,
                     double tol) {
  const Vec3 n = (b - a).cross(c - a);
  const double nl = n.norm();
  if (nl == 0) return false;
  const Vec3 u = n / nl;
  const double d0 = u.dot(p0 - a), d1 = u.dot(p1 - a);
  if (!((d0 > tol && d1 < -tol) || (d0 < -tol && d1 > tol))) return false;
  const Vec3 x = p0 + (d0 / (d0 - d1)) * (p1 - p0);
  // x inside the triangle: each edge's sub-triangle has the orientation of n (within tolerance).
  auto side = [&](const Vec3& s, const Vec3& t) { return (t - s).cross(x - s).dot(u); };
  const double lab = (b - a).norm(), lbc = (c - b).norm(), lca = (a - c).norm();
  return side(a, b) >= -tol * lab && side(b, c) >= -tol * lbc && side(c, a) >= -tol * lca;
}

bool triangles_cross(const Polyhedron& p, const Tri& s, const Tri& t, double tol) {
  const auto& V = p.vertices;
  for (int k = 0; k < 3; ++k) {
    if (segment_crosses(V[s.v[k]], V[s.v[(k + 1) % 3]], V[t.v[0]], V[t.v[1]], V[t.v[2]], tol))
      return true;
    if (segment_crosses(V[t.v[k]], V[t.v[(k + 1) % 3]], V[s.v[0]], V[s.v[1]], V[s.v[2]], tol))
      return true;
  }
  return false;
}

}  // namespace

std::optional<std::string> find_defect(const Polyhedron& p) {
  const auto nv = static_cast<long long>(p.vertices.size());
  const auto nf = static_cast<int>(p.faces.size());
  if (nv == 0) return "no vertices";
  if (nf == 0) return "no faces";
  for (long long i = 0; i < nv; ++i)
    if (!p.vertices[static_cast<size_t>(i)].allFinite())
      return "vertex " + str(i) + " has a non-finite coordinate";

  // Face loops: size, index range, repeated vertices.
  for (int f = 0; f < nf; ++f) {
    const auto& loop = p.faces[static_cast<size_t>(f)];
    if (loop.size() < 3)
      return "face " + str(f) + " has " + str(static_cast<long long>(loop.size())) +
             " vertices (needs at least 3)";
    for (int v : loop)
      if (v < 0 || v >= nv)
        return "face " + str(f) + ": vertex index " + str(v) + " out of range (" + str(nv) +
               " vertices)";
    std::vector<int> sorted(loop);
    std::sort(sorted.begin(), sorted.end());
    const auto dup = std::adjacent_find(sorted.begin(), sorted.end());
    if (dup != sorted.end()) return "face " + str(f) + " repeats vertex " + str(*dup);
  }

  Vec3 lo = p.vertices[0], hi = p.vertices[0];
  for (const Vec3& v : p.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double L = (hi - lo).norm();

  // Geometry of each face: zero area, planarity.
  std::vector<Vec3> normals(static_cast<size_t>(nf));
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
    normals[static_cast<size_t>(f)] = n;
    c /= static_cast<double>(loop.size());
    for (int v : loop) {
      const double off = std::abs(n.dot(p.vertices[static_cast<size_t>(v)] - o - c));
      if (off > 1e-6 * L)
        return "non-planar face " + str(f) + " (vertex " + str(v) + " is " + fmt(off) +
               " m off the face plane)";
    }
  }

  // Every vertex belongs to some face (a stray vertex would take part in contact detection).
  {
    std::vector<char> used(static_cast<size_t>(nv), 0);
    for (const auto& loop : p.faces)
      for (int v : loop) used[static_cast<size_t>(v)] = 1;
    for (long long i = 0; i < nv; ++i)
      if (!used[static_cast<size_t>(i)]) return "vertex " + str(i) + " belongs to no face";
  }

  // Edges, in order of first appearance: uses and directions.
  struct Edge {
    int a, b;             // a < b
    int uses = 0, forward = 0;  // forward: uses in the direction a -> b
    int face0 = -1, face1 = -1;
  };
  std::vector<Edge> edges;
  std::unordered_map<std::uint64_t, size_t> edge_index;
  edge_index.reserve(p.faces.size() * 4);
  for (int f = 0; f < nf; ++f) {
    const auto& loop = p.faces[static_cast<size_t>(f)];
    for (size_t k = 0; k < loop.size(); ++k) {
      const int u = loop[k], w = loop[(k + 1) % loop.size()];
      const int a = std::min(u, w), b = std::max(u, w);
      const std::uint64_t key = (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
      auto it = edge_index.find(key);
      if (it == edge_index.end()) {
        it = edge_index.emplace(key, edges.size()).first;
        edges.push_back(Edge{a, b});
      }
      Edge& e = edges[it->second];
      ++e.uses;
      if (u == a) ++e.forward;
      (e.face0 < 0 ? e.face0 : e.face1) = f;
    }
  }
  for (const Edge& e : edges)
    if (e.uses == 1) return "open: edge " + str(e.a) + "-" + str(e.b) + " belongs to 1 face";
  for (const Edge& e : edges)
    if (e.uses > 2)
      return "non-manifold: edge " + str(e.a) + "-" + str(e.b) + " belongs to " + str(e.uses) +
             " faces";
  for (const Edge& e : edges)
    if (e.forward != 1)
      return "inconsistent orientation: edge " + str(e.a) + "-" + str(e.b) +
             " is used in the same direction by faces " + str(e.face0) + " and " + str(e.face1);

  const double V = mass_properties(p).volume;
  if (!(std::abs(V) >= 1e-12 * L * L * L)) return "zero volume";
  if (V < 0) return "inverted: faces point inward";

  // Self-intersection: triangulate every face, then test triangle pairs of faces that share no
  // vertex, after sort-and-sweep culling of their bounding boxes along x.
  std::vector<Tri> tris;
  {
    std::vector<std::array<int, 3>> tmp;
    for (int f = 0; f < nf; ++f) {
      tmp.clear();
      if (!triangulate(p.vertices, p.faces[static_cast<size_t>(f)], normals[static_cast<size_t>(f)],
                       1e-12 * L * L, tmp))
        return "face " + str(f) + " is not a simple polygon (its boundary crosses itself)";
      for (const auto& t : tmp) {
        Tri tr{t, f, p.vertices[static_cast<size_t>(t[0])], p.vertices[static_cast<size_t>(t[0])]};
        for (int v : t) {
          tr.lo = tr.lo.cwiseMin(p.vertices[static_cast<size_t>(v)]);
          tr.hi = tr.hi.cwiseMax(p.vertices[static_cast<size_t>(v)]);
        }
        tris.push_back(tr);
      }
    }
  }
  std::vector<std::vector<int>> sorted_faces(static_cast<size_t>(nf));
  for (int f = 0; f < nf; ++f) {
    sorted_faces[static_cast<size_t>(f)] = p.faces[static_cast<size_t>(f)];
    std::sort(sorted_faces[static_cast<size_t>(f)].begin(), sorted_faces[static_cast<size_t>(f)].end());
  }
  auto share_vertex = [&](int f, int g) {
    const auto& a = sorted_faces[static_cast<size_t>(f)];
    const auto& b = sorted_faces[static_cast<size_t>(g)];
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
      if (a[i] == b[j]) return true;
      if (a[i] < b[j]) ++i; else ++j;
    }
    return false;
  };
  std::vector<size_t> order(tris.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return tris[a].lo.x() < tris[b].lo.x(); });
  const double tol = 1e-9 * L;
  std::optional<std::pair<int, int>> found;
  for (size_t i = 0; i < order.size(); ++i) {
    const Tri& s = tris[order[i]];
    for (size_t j = i + 1; j < order.size(); ++j) {
      const Tri& t = tris[order[j]];
      if (t.lo.x() > s.hi.x() + tol) break;
      if (s.face == t.face) continue;
      if (t.lo.y() > s.hi.y() + tol || s.lo.y() > t.hi.y() + tol || t.lo.z() > s.hi.z() + tol ||
          s.lo.z() > t.hi.z() + tol)
        continue;
      if (share_vertex(s.face, t.face)) continue;
      if (!triangles_cross(p, s, t, tol)) continue;
      const std::pair<int, int> fp(std::min(s.face, t.face), std::max(s.face, t.face));
      if (!found || fp < *found) found = fp;  // report the lowest pair, whatever the sweep order
    }
  }
  if (found)
    return "self-intersecting: faces " + str(found->first) + " and " + str(found->second) + " cross";
  return std::nullopt;
}

}  // namespace dda
