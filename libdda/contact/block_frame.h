#pragma once
// The per-block frame of the narrow phase: a block's shape and topology with the quantities every
// feature test reads (face planes, face / edge boxes, edge wedges, face sides), computed once per
// detection from the current vertex positions.
#include <vector>

#include "contact/topology.h"
#include "geom/polyhedron.h"

namespace dda {

/// Block shape, topology and per-face planes (unit outward normal n, offset n.x on the plane).
/// `prepare` refreshes them from the current vertex positions.
struct BlockFrame {
  const Polyhedron* shape = nullptr;
  const Topology* topo = nullptr;
  std::vector<Vec3> face_n;
  std::vector<double> face_off;
  std::vector<Vec3> face_lo, face_hi;  // per-face bounding boxes
  std::vector<Vec3> edge_lo, edge_hi;  // per-edge bounding boxes
  // Per edge: unit in-face directions perpendicular to the edge, pointing into its two faces
  // (n_f1 x (b - a) and (b - a) x n_f2): the exterior normal wedge of the edge.
  std::vector<Vec3> edge_w1, edge_w2;
  // Side k of face f (index face_offset[f] + k, loop[k] -> loop[k+1]): n_f x (b - a) and |b - a|.
  std::vector<Vec3> side_c;
  std::vector<double> side_l;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  void prepare(const Polyhedron& p, const Topology& t);
};

/// Up to this many faces a block is "small": whole-block tests (winding number, every face, the
/// convex-hull judgement of deep contacts) are cheap. Landslide blocks are small; the OBT is not.
constexpr int kSmallBlockFaces = 64;
inline bool is_small(const BlockFrame& f) { return f.topo->num_faces <= kSmallBlockFaces && !f.topo->part; }

}  // namespace dda
