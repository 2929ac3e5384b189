#pragma once
// Per-block topology for contact detection (contact-detection.md section 1): edges with their two
// faces, vertex stars, edge/vertex classification (convex, reflex/concave, flat) and coplanar
// clusters. Built once per block shape; the connectivity never changes during a run.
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

  int num_edges() const { return static_cast<int>(edge_v.size()); }
  /// Edge id of the vertex pair (a, b) in any order, or -1.
  int find_edge(int a, int b) const;
  /// True if edge e lies on the boundary of face f.
  bool face_has_edge(int f, int e) const;
  bool face_has_vertex(const Polyhedron& p, int f, int v) const;
};

/// Builds the topology and classifies edges and vertices from p's geometry (eps_ang in radians).
/// With `flat_length` > 0 an edge is also flat when its kink (the sine of the angle between its
/// faces' normals) times how far its faces reach across it is below that length, and a vertex is
/// flat when all its edges are: kinks that lift the surface by far less than the contact tolerance
/// (a DEM's rounding and noise) are not contact features (docs/departures.md, "Terrain kinks").
/// Throws std::invalid_argument if an edge does not have exactly two faces.
Topology build_topology(const Polyhedron& p, double eps_ang = 1e-6, double flat_length = 0);

}  // namespace dda
