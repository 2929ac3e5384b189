#pragma once
// Per-block topology for contact detection (contact-detection.md section 1): edges with their two
// faces, vertex stars, edge/vertex classification (convex, reflex/concave, flat) and coplanar
// clusters. Built once per block shape; the connectivity never changes during a run.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "geom/polyhedron.h"

namespace dda {

enum class EdgeKind : std::uint8_t { Convex, Reflex, Flat };
enum class VertexKind : std::uint8_t { Convex, Concave, Flat };  // Concave = concave or saddle

struct Topology {
  int num_vertices = 0, num_faces = 0;
  // Edge k joins vertices edge_v[k][0] < edge_v[k][1]. edge_f[k][0] is the face whose loop runs
  // edge_v[0] -> edge_v[1], edge_f[k][1] the other one.
  std::vector<std::array<int, 2>> edge_v, edge_f;
  std::vector<EdgeKind> edge_kind;
  // face_edges[face_offset[f] + k] = edge of side k of face f (loop[k] -> loop[k+1]).
  std::vector<int> face_offset, face_edges;
  std::vector<std::uint8_t> face_convex;  // 1 if the face polygon is convex
  // A name of face f that does not depend on the order of the faces: its lowest vertex id and
  // the vertex after it in the loop, as (v << 32) | next (a directed edge is in one face only).
  std::vector<std::int64_t> face_key;
  // Vertex stars (CSR): incident edges and faces of vertex v.
  std::vector<int> vedge_offset, vedges, vface_offset, vfaces;
  std::vector<VertexKind> vertex_kind;
  // Coplanar clusters: faces joined by flat edges. cluster_min_face[c] = lowest face id in c.
  std::vector<int> cluster, cluster_min_face;
  double shortest_edge = 0;  // h_b
  double size = 0;           // L_b = V^(1/3)
  bool convex = false;       // no reflex edge: the block is the intersection of its face half-spaces
  /// A part of a large block (the OBT's faces near a landslide block, contact/terrain_grid.h):
  /// never "small" (block_frame.h is_small), whatever its face count; num_faces and the ids are
  /// the part's, convex / shortest_edge / size the whole block's.
  bool part = false;

  int num_edges() const { return static_cast<int>(edge_v.size()); }
  /// Edge id of the vertex pair (a, b) in any order, or -1.
  int find_edge(int a, int b) const;
  /// True if edge e lies on the boundary of face f.
  bool face_has_edge(int f, int e) const;
  bool face_has_vertex(const Polyhedron& p, int f, int v) const;
};

/// The root of x in a union-find forest (path halving): the coplanar clusters' numbering.
inline int cluster_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

/// How far a face reaches across the line of edge (a, b): the farthest distance of its loop's
/// points at(k), k in [0, m), from the line (the lever of a kink at the edge).
template <class At>
double reach_across(size_t m, const At& at, const Vec3& a, const Vec3& b) {
  const Vec3 u = (b - a).normalized();
  double r = 0;
  for (size_t k = 0; k < m; ++k) {
    const Vec3 w = at(k) - a;
    r = std::max(r, (w - u * u.dot(w)).norm());
  }
  return r;
}

/// The kind of the edge from xa to xb (lower to higher vertex id) between the face n1 whose loop
/// runs xa -> xb and the face n2; reach(0) / reach(1) = how far the two faces reach across the edge
/// (in either order; asked only when the kink is small enough to matter, reach(1) only when
/// reach(0) leaves the edge flat). build_topology's rule (section 1.2).
template <class Reach>
EdgeKind classify_edge(const Vec3& xa, const Vec3& xb, const Vec3& n1, const Vec3& n2, double eps_ang,
                       double flat_length, const Reach& reach) {
  const Vec3 ev = xb - xa;
  const double kink = n1.cross(n2).norm();
  // Flat by angle, or (flat_length) by the height the kink makes across its faces (kink x the
  // farther reach below flat_length: both products are, as rounding keeps the order).
  const bool flat = n1.dot(n2) > 0 && (kink < eps_ang || (flat_length > 0 && kink * reach(0) < flat_length &&
                                                          kink * reach(1) < flat_length));
  if (flat) return EdgeKind::Flat;
  const Vec3 w2 = ev.cross(n2).normalized();  // into face 2 (its loop runs b -> a)
  return n1.dot(w2) < 0 ? EdgeKind::Convex : EdgeKind::Reflex;
}

/// Corners of the loop at(k) (k in [0, m)) all turn left seen along its normal fn.
template <class At>
bool loop_convex(size_t m, const At& at, const Vec3& fn) {
  double scale = 0;
  for (size_t k = 0; k < m; ++k) scale = std::max(scale, (at((k + 1) % m) - at(k)).norm());
  for (size_t k = 0; k < m; ++k) {
    const Vec3& x0 = at((k + m - 1) % m);
    const Vec3& x1 = at(k);
    const Vec3& x2 = at((k + 1) % m);
    if ((x1 - x0).cross(x2 - x1).dot(fn) < -1e-12 * scale * scale) return false;
  }
  return true;
}

/// Builds the topology and classifies edges and vertices from p's geometry (eps_ang in radians).
/// With `flat_length` > 0 an edge is also flat when its kink (the sine of the angle between its
/// faces' normals) times how far its faces reach across it is below that length, and a vertex is
/// flat when all its edges are: kinks that lift the surface by far less than the contact tolerance
/// (a DEM's rounding and noise) are not contact features (docs/departures.md, "Terrain kinks").
/// Throws std::invalid_argument if an edge does not have exactly two faces.
Topology build_topology(const Polyhedron& p, double eps_ang = 1e-6, double flat_length = 0);

}  // namespace dda
