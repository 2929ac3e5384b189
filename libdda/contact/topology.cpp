#include "contact/topology.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>

namespace dda {

int Topology::find_edge(int a, int b) const {
  if (a > b) std::swap(a, b);
  if (a < 0 || a >= num_vertices) return -1;
  for (int k = vedge_offset[a]; k < vedge_offset[a + 1]; ++k) {
    const int e = vedges[k];
    if (edge_v[e][0] == a && edge_v[e][1] == b) return e;
  }
  return -1;
}

bool Topology::face_has_edge(int f, int e) const {
  if (f < 0 || f >= num_faces) return false;
  for (int k = face_offset[f]; k < face_offset[f + 1]; ++k)
    if (face_edges[k] == e) return true;
  return false;
}

bool Topology::face_has_vertex(const Polyhedron& /*p*/, int f, int v) const {
  if (f < 0 || f >= num_faces) return false;
  for (int k = face_offset[f]; k < face_offset[f + 1]; ++k) {
    const auto& ev = edge_v[face_edges[k]];
    if (ev[0] == v || ev[1] == v) return true;
  }
  return false;
}

Topology build_topology(const Polyhedron& p, double eps_ang, double flat_length) {
  Topology t;
  t.num_vertices = static_cast<int>(p.vertices.size());
  t.num_faces = static_cast<int>(p.faces.size());
  std::vector<Vec3> fn(p.faces.size());
  for (int f = 0; f < t.num_faces; ++f) fn[f] = face_normal(p, f);

  // Edges from the face loops.
  std::map<std::pair<int, int>, int> index;
  t.face_offset.assign(t.num_faces + 1, 0);
  for (int f = 0; f < t.num_faces; ++f) {
    const auto& loop = p.faces[f];
    const int m = static_cast<int>(loop.size());
    for (int k = 0; k < m; ++k) {
      const int a = loop[k], b = loop[(k + 1) % m];
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      auto it = index.find(key);
      int e;
      if (it == index.end()) {
        e = static_cast<int>(t.edge_v.size());
        index.emplace(key, e);
        t.edge_v.push_back({key.first, key.second});
        t.edge_f.push_back({-1, -1});
      } else {
        e = it->second;
      }
      const int slot = (a < b) ? 0 : 1;  // slot 0: the loop runs low -> high
      if (t.edge_f[e][slot] != -1)
        throw std::invalid_argument("build_topology: edge " + std::to_string(key.first) + "-" +
                                    std::to_string(key.second) + " used twice in one direction");
      t.edge_f[e][slot] = f;
      t.face_edges.push_back(e);
    }
    t.face_offset[f + 1] = static_cast<int>(t.face_edges.size());
  }
  const int ne = t.num_edges();
  for (int e = 0; e < ne; ++e)
    if (t.edge_f[e][0] < 0 || t.edge_f[e][1] < 0)
      throw std::invalid_argument("build_topology: edge " + std::to_string(t.edge_v[e][0]) + "-" +
                                  std::to_string(t.edge_v[e][1]) + " belongs to 1 face");

  // Edge classification (section 1.2).
  t.edge_kind.resize(ne);
  t.shortest_edge = ne ? 1e300 : 0;
  for (int e = 0; e < ne; ++e) {
    const Vec3& xa = p.vertices[t.edge_v[e][0]];
    const Vec3& xb = p.vertices[t.edge_v[e][1]];
    t.shortest_edge = std::min(t.shortest_edge, (xb - xa).norm());
    t.edge_kind[e] = classify_edge(xa, xb, fn[t.edge_f[e][0]], fn[t.edge_f[e][1]], eps_ang, flat_length, [&](int s) {
      const auto& loop = p.faces[static_cast<size_t>(t.edge_f[e][s])];
      return reach_across(loop.size(), [&](size_t k) -> const Vec3& { return p.vertices[loop[k]]; }, xa, xb);
    });
  }

  // Face convexity (corners turn left seen from outside).
  t.face_convex.assign(t.num_faces, 1);
  for (int f = 0; f < t.num_faces; ++f) {
    const auto& loop = p.faces[f];
    t.face_convex[f] = loop_convex(loop.size(), [&](size_t k) -> const Vec3& { return p.vertices[loop[k]]; }, fn[f]);
  }

  t.face_key.resize(t.num_faces);
  for (int f = 0; f < t.num_faces; ++f) {
    const auto& loop = p.faces[f];
    const size_t k = static_cast<size_t>(std::min_element(loop.begin(), loop.end()) - loop.begin());
    t.face_key[f] = (static_cast<std::int64_t>(loop[k]) << 32) | static_cast<std::int64_t>(loop[(k + 1) % loop.size()]);
  }

  // Vertex stars.
  std::vector<std::vector<int>> ve(t.num_vertices), vf(t.num_vertices);
  for (int e = 0; e < ne; ++e) {
    ve[t.edge_v[e][0]].push_back(e);
    ve[t.edge_v[e][1]].push_back(e);
  }
  for (int f = 0; f < t.num_faces; ++f)
    for (int v : p.faces[f])
      if (vf[v].empty() || vf[v].back() != f) vf[v].push_back(f);
  t.vedge_offset.assign(t.num_vertices + 1, 0);
  t.vface_offset.assign(t.num_vertices + 1, 0);
  for (int v = 0; v < t.num_vertices; ++v) {
    std::sort(vf[v].begin(), vf[v].end());
    vf[v].erase(std::unique(vf[v].begin(), vf[v].end()), vf[v].end());
    t.vedges.insert(t.vedges.end(), ve[v].begin(), ve[v].end());
    t.vfaces.insert(t.vfaces.end(), vf[v].begin(), vf[v].end());
    t.vedge_offset[v + 1] = static_cast<int>(t.vedges.size());
    t.vface_offset[v + 1] = static_cast<int>(t.vfaces.size());
  }

  // Vertex classification (section 1.3). Unused vertices are flat.
  t.vertex_kind.assign(t.num_vertices, VertexKind::Flat);
  for (int v = 0; v < t.num_vertices; ++v) {
    if (vf[v].empty()) continue;
    bool flat = true;
    if (flat_length > 0) {  // every edge around it flat
      for (int e : ve[v])
        if (t.edge_kind[e] != EdgeKind::Flat) flat = false;
    } else {
      const Vec3& n0 = fn[vf[v][0]];
      for (int f : vf[v])
        if (n0.cross(fn[f]).norm() >= eps_ang || n0.dot(fn[f]) <= 0) flat = false;
    }
    if (flat) continue;
    bool convex = true;
    for (int e : ve[v])
      if (t.edge_kind[e] == EdgeKind::Reflex) convex = false;
    t.vertex_kind[v] = convex ? VertexKind::Convex : VertexKind::Concave;
  }

  // Coplanar clusters over flat edges, numbered by their lowest face.
  std::vector<int> parent(t.num_faces);
  std::iota(parent.begin(), parent.end(), 0);
  for (int e = 0; e < ne; ++e) {
    if (t.edge_kind[e] != EdgeKind::Flat) continue;
    int a = cluster_root(parent, t.edge_f[e][0]), b = cluster_root(parent, t.edge_f[e][1]);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  t.cluster.assign(t.num_faces, -1);
  std::vector<int> root_cluster(t.num_faces, -1);
  for (int f = 0; f < t.num_faces; ++f) {
    const int r = cluster_root(parent, f);
    if (root_cluster[r] < 0) {
      root_cluster[r] = static_cast<int>(t.cluster_min_face.size());
      t.cluster_min_face.push_back(f);  // faces are visited in increasing order
    }
    t.cluster[f] = root_cluster[r];
  }

  const double vol = mass_properties(p).volume;
  t.size = vol > 0 ? std::cbrt(vol) : 0;
  t.convex = std::none_of(t.edge_kind.begin(), t.edge_kind.end(), [](EdgeKind k) { return k == EdgeKind::Reflex; });
  return t;
}

}  // namespace dda
