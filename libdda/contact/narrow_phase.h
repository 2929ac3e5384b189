#pragma once
// Narrow phase for one pair of polyhedral blocks (contact-detection.md sections 4-6):
// V-F, crossing E-E, V-E and V-V candidates, admissibility, de-duplication, the lower-hull
// reduction (5.2), parallel edges (5.3) and the entrance-plane choice for V-E / V-V (6).
#include <vector>

#include "contact/contact.h"
#include "contact/topology.h"
#include "geom/polyhedron.h"

namespace dda {

/// Tolerances derived from the contact tolerance (contact-detection.md section 2).
struct NarrowTolerances {
  double ctl = 0;
  double eps_pos = 0, eps_d = 0;
  double eps_ang = 1e-6, eps_adm = 1e-3;
  /// V-F admissibility (4.1 step 6): an edge of the vertex's block may point into the face by up
  /// to this sine (5 degrees). Stricter, a block whose bottom no longer fits the terrain after
  /// sliding (edges 0.1 degree into it) lost the V-F of its corner and sank (docs/departures.md).
  double eps_star = 0.08715574274765817;
  /// Penetrations deeper than this (5 % of CTL; contacts under load sit ~1e-3 CTL deep) are
  /// checked to be real: the point inside the other block and the face or edge the way in.
  double deep() const { return 0.05 * ctl; }
  /// Early-outs that never change the result (features outside the overlap of the two blocks'
  /// CTL-enlarged boxes are not looked at). Off only to test that they are exact.
  bool prune = true;
  static NarrowTolerances from_ctl(double ctl);
};

/// Block j restricted to a subset of its faces (the OBT's candidate faces of paper eq. 6-9) and
/// the vertices and edges of those faces. Null pointers mean "all".
struct FeatureSubset {
  const std::vector<int>* faces = nullptr;
  const std::vector<int>* vertices = nullptr;
  const std::vector<int>* edges = nullptr;
};

/// Block shape, topology and per-face planes (unit outward normal n, offset n.x on the plane).
/// `prepare` refreshes the planes from the current vertex positions.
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

/// A pair of features that may come into contact: a vertex of one block with a face, edge or
/// vertex of the other (kVF, kVE, kVV), or two edges (kEE: a = edge of i, b = edge of j).
struct FeaturePair {
  enum Kind : int { kVF, kVE, kVV, kEE };
  int kind = kVF;
  int a = -1, b = -1;
};

/// The feature pairs of one block pair that the narrow phase has to look at while the blocks stay
/// near the pose in which they were recorded (a Verlet list of features, contact-detection.md 8):
/// vertices of i against features of j, vertices of j against features of i, edge pairs, each in
/// the order the full search visits them.
struct RecordedPairs {
  std::vector<FeaturePair> vi, vj, ee;
  void clear() {
    vi.clear();
    vj.clear();
    ee.clear();
  }
};

/// Full narrow phase. Contacts get block_i = id_i and block_j = id_j; j may be restricted to a
/// subset of faces. Appends to `out` (sorted within the pair by type and features).
/// With `record`, also stores in it every feature pair that can reach CTL while no vertex of
/// either block moves more than `skin` / 2 from the current pose (the output is unchanged).
void narrow_phase(const BlockFrame& fi, const BlockFrame& fj, const FeatureSubset& sub_j,
                  const NarrowTolerances& tol, int id_i, int id_j, std::vector<ContactGeometry>& out,
                  RecordedPairs* record = nullptr, double skin = 0);

/// The narrow phase over recorded pairs only: the same contacts as the full narrow phase as long
/// as no vertex of either block moved more than skin / 2 since `pairs` was recorded.
void narrow_phase_recorded(const BlockFrame& fi, const BlockFrame& fj, const RecordedPairs& pairs,
                           const NarrowTolerances& tol, int id_i, int id_j, std::vector<ContactGeometry>& out);

/// Convenience for tests: builds topology and frames, block_i = 0, block_j = 1.
std::vector<ContactGeometry> narrow_phase(const Polyhedron& bi, const Polyhedron& bj, double ctl);

/// One entrance-plane candidate of a V-E or V-V contact (formulation section 6), for tests.
struct PlaneCandidate {
  Vec3 normal = Vec3::UnitZ();  // n_ji
  double d = 0;
  bool admissible = false;
  bool plane_owner_i = false;
  int kind = 0;        // 0 = P-P on a face of the plane owner, 1 = L-L, 2 = parallel edges
  int face = -1;       // P-P: the face
  int edge_i = -1, edge_j = -1;  // L-L / parallel: edge ids of i and j
};

/// Entrance-plane candidates of the V-E or V-V contact c (found by narrow_phase for bi, bj).
std::vector<PlaneCandidate> plane_candidates(const Polyhedron& bi, const Polyhedron& bj,
                                             const ContactGeometry& c, double ctl);

}  // namespace dda
