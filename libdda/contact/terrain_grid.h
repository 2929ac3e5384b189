#pragma once
// The OBT as the contact detector holds it: the grid descriptor, the elevations and, per feature,
// what the narrow phase cannot compute from them cheaply (edge and vertex kinds, coplanar
// clusters): about 20 bytes per top vertex instead of the ~1.3 kB of a polyhedron with its
// topology and frame (docs/performance.md, "terrain memory (grid)").
//
// Ids are those of the OBT polyhedron of model/obt_block.h and of build_topology on it: top
// vertices column by column, then the 4 base corners; the top triangles, then the walls south,
// east, north, west and the base; edges in the order build_topology finds them (per cell in cell
// order: the bottom edge on row 0, the right edge, the diagonal, the top edge, the left edge on
// column 0; then the 8 edges of the walls and base that are not top edges).
//
// The narrow phase reads a block through a Polyhedron, a Topology and a BlockFrame. For the OBT
// it gets a TerrainPatch: the faces near one landslide block (the window of paper eq. 6-9), every
// face sharing a vertex with them, their vertices and edges, numbered in the order of the global
// ids, with the global kinds, clusters and face keys: the narrow phase gives the same contacts as
// on the whole OBT (then renamed to global ids by TerrainPatch::to_global).
#include <array>
#include <cstdint>
#include <vector>

#include "contact/block_frame.h"
#include "contact/contact.h"
#include "contact/topology.h"
#include "geom/polyhedron.h"
#include "model/obt_grid.h"

namespace dda {

struct Terrain;

/// The narrow phase's view of part of the OBT (or of all of it).
struct TerrainPatch {
  Polyhedron shape;  // local vertex and face ids
  Topology topo;     // part = true; kinds, clusters, face keys of the whole OBT
  BlockFrame frame;  // prepared from shape and topo (holds pointers: a patch is not copied or moved)
  std::vector<int> vertex_global, face_global;  // local -> global id, increasing
  std::vector<int> faces, verts, edges;          // the window: its faces, their vertices and edges (local)
  std::vector<int> window;                       // the window's faces, global ids (what it was built for)
  // Scratch of build_patch (kept: no allocation once warm).
  struct EdgeRef {
    long long id;
    int a, b;  // global vertices, a < b
  };
  std::vector<EdgeRef> edge_refs;
  std::vector<int> loop, fill;

  TerrainPatch() = default;
  TerrainPatch(const TerrainPatch&) = delete;
  TerrainPatch& operator=(const TerrainPatch&) = delete;

  /// Bytes held (vectors' capacities and the object).
  size_t bytes() const;
  /// Renames the terrain features (feature_j, block_j = kTerrain) of out[from..] to global ids.
  void to_global(std::vector<ContactGeometry>& out, size_t from) const;
};

class TerrainGrid {
 public:
  TerrainGrid() = default;
  /// Classifies the OBT's edges and vertices (build_topology's rules with eps_ang and
  /// flat_length > 0) and its coplanar clusters. Requires first_top_vertex = start_fid = 0 and
  /// one elevation per top vertex (std::invalid_argument otherwise).
  TerrainGrid(const Terrain& t, double flat_length, double eps_ang = 1e-6);

  const ObtGrid& grid() const { return grid_; }
  int num_vertices() const { return static_cast<int>(nv_top_) + 4; }
  int num_faces() const { return static_cast<int>(nf_top_) + 5; }
  long long num_edges() const { return ne_top_ + 8; }
  Vec3 vertex(int v) const;
  /// Face f's vertex loop (counter-clockwise seen from outside), as in build_obt_polyhedron.
  void face_loop(int f, std::vector<int>& out) const;
  /// Global edge id of vertices a and b (any order), -1 if they are not joined by an edge.
  long long edge_id(int a, int b) const;
  /// The two faces of edge (a, b): [0] the one whose loop runs from the lower to the higher vertex
  /// id. False if (a, b) is no edge.
  bool edge_faces(int a, int b, std::array<int, 2>& f) const;
  EdgeKind edge_kind(long long e) const { return edge_kind_[static_cast<size_t>(e)]; }
  VertexKind vertex_kind(int v) const { return vertex_kind_[static_cast<size_t>(v)]; }
  /// Coplanar cluster of face f, numbered by lowest face as in build_topology.
  int cluster(int f) const { return cluster_[static_cast<size_t>(f)]; }
  /// Topology::face_key of face f.
  std::int64_t face_key(int f) const;
  bool convex() const { return convex_; }
  double shortest_edge() const { return shortest_edge_; }
  /// Highest elevation of the top vertices of cells [c0, c1) x [r0, r1) (the per-cell maximum of
  /// the paper's early exit, taken over the cells' corners).
  double zmax(int c0, int c1, int r0, int r1) const;

  /// Features adjacent in the records' sense (contact/records.cpp): faces sharing an edge or a
  /// cluster, a face touching an edge (one of its faces or their clusters), a face with a vertex.
  bool faces_adjacent(int f, int g) const;
  bool face_touches_edge(int f, int a, int b) const;
  bool face_has_vertex(int f, int v) const;

  /// The patch of the window `faces` (global ids, increasing): those faces, every face sharing a
  /// vertex with them, their vertices and edges. `p` is reused (no allocation once warm).
  void build_patch(const std::vector<int>& faces, TerrainPatch& p) const;
  /// The patch of the whole OBT (local ids = global ids), for the plain reference and small OBTs.
  void build_full_patch(TerrainPatch& p) const;

  /// Bytes held (vectors' capacities and the object): the detector's memory for the OBT.
  size_t bytes() const;

 private:
  ObtGrid grid_;
  std::vector<double> z_;  // per top vertex
  double base_z_ = 0;
  long long nv_top_ = 0, nf_top_ = 0, ne_top_ = 0;
  std::vector<EdgeKind> edge_kind_;      // per global edge
  std::vector<VertexKind> vertex_kind_;  // per global vertex
  std::vector<int> cluster_;             // per global face
  std::array<Vec3, 5> wall_normal_{};    // walls S, E, N, W and base: face_normal
  std::array<std::uint8_t, 5> wall_convex_{};
  bool convex_ = false;
  double shortest_edge_ = 0;

  int top(int c, int r) const { return c * (grid_.nrows + 1) + r; }
  /// Edge id of the top edge from vertex (c, r) along x (dir 0), along y (1) or the diagonal (2).
  long long top_edge_id(int c, int r, int dir) const;
  Vec3 face_normal_of(int f, std::vector<int>& loop) const;
  int star_faces(int v, std::array<int, 10>& out) const;
};

}  // namespace dda
