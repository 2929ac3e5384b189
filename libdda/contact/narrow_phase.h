#pragma once
// Narrow phase for one pair of polyhedral blocks (contact-detection.md sections 4-6): the passes
// over the features of the two blocks, the Verlet recording of the feature pairs near contact and
// their replay. The parts live in their own files:
//   block_frame.h      per-block planes, boxes and wedges      feature_tests.h   V-F, V-E, V-V, E-E
//   primitives.h       boxes, distances, feature ids          entrance_planes.h V-E / V-V planes
//   admissibility.h    edge wedges, vertex stars              depth_judgement.h doubtful deep contacts
//   point_location.h   foot in face, point inside a block      reduction.h       5.1 / 5.2, emit
//   tolerances.h       CTL and the tolerances derived from it  lower_hull.h      the 2-D lower hull
#include <cmath>
#include <limits>
#include <vector>

#include "contact/block_frame.h"
#include "contact/candidate.h"
#include "contact/contact.h"
#include "contact/reduction.h"
#include "contact/tolerances.h"
#include "contact/topology.h"
#include "geom/polyhedron.h"

namespace dda {

/// Block j restricted to a subset of its faces (the OBT's candidate faces of paper eq. 6-9) and
/// the vertices and edges of those faces. Null pointers mean "all".
struct FeatureSubset {
  const std::vector<int>* faces = nullptr;
  const std::vector<int>* vertices = nullptr;
  const std::vector<int>* edges = nullptr;
};

/// A pair of features that may come into contact: a vertex of one block with a face, edge or
/// vertex of the other (a = vertex, b = face / edge id / vertex), or two edges (a = edge of i,
/// b = edge of j), named by the contact type the pair can give.
struct FeaturePair {
  ContactType type = ContactType::VertexFace;
  int a = -1, b = -1;
  /// The smallest reach (CTL + skin) at which the full search would have recorded the pair (its
  /// bounds at the recording: box gaps, the face-distance lower bound less eps_pos, segment
  /// distances, |P - Q|). Those bounds shrink by at most the distance the vertices move, so once
  /// the blocks' vertices have moved at most m_i and m_j, a pair with slack > CTL + m_i + m_j
  /// cannot give a contact: the replay skips it (the same contacts, fewer tests). A float rounded
  /// down (never above the double it stands for): 16 bytes a pair.
  float slack = 0;
};

/// x as a float no larger than x (the slack of a FeaturePair: skipping stays conservative).
inline float float_below(double x) {
  if (!(x < static_cast<double>(std::numeric_limits<float>::max()))) return std::numeric_limits<float>::max();
  const float f = static_cast<float>(x);
  return static_cast<double>(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}

/// The feature pairs of one block pair that the narrow phase has to look at while the blocks stay
/// near the pose in which they were recorded (a Verlet list of features, contact-detection.md 8):
/// vertices of i against features of j, vertices of j against features of i, edge pairs, each in
/// the order the full search visits them.
struct RecordedPairs {
  std::vector<FeaturePair> vi, vj, ee;
  double min_slack = std::numeric_limits<double>::infinity();  // over all three lists
  void clear() {
    vi.clear();
    vj.clear();
    ee.clear();
    min_slack = std::numeric_limits<double>::infinity();
  }
  bool empty() const { return vi.empty() && vj.empty() && ee.empty(); }
};

/// Scratch of the narrow phase, reused from pair to pair (one per thread).
struct NarrowScratch {
  std::vector<Candidate> cands;
  ReductionScratch reduction;
  std::vector<int> iv, ifc, ie, jv, jfc, je;  // features near the overlap region (prune)
  std::vector<int> emit_order;
};

/// Full narrow phase of blocks i (frame fi, id id_i) and j; j may be restricted to a subset of
/// faces. The passes run in these roles (i's vertices first, V-V and E-E from i's side); the
/// contacts are emitted in the contact convention (block_i < block_j, or block_j = kTerrain):
/// with id_i > id_j they are turned round. Appends to `out`, sorted within the pair by type,
/// plane owner and features.
/// With `record`, also stores in it every feature pair that can reach CTL while no vertex of
/// either block moves more than `skin` / 2 from the current pose (the output is unchanged).
void narrow_phase(const BlockFrame& fi, const BlockFrame& fj, const FeatureSubset& sub_j,
                  const NarrowTolerances& tol, int id_i, int id_j, NarrowScratch& scratch,
                  std::vector<ContactGeometry>& out, RecordedPairs* record = nullptr, double skin = 0);

/// The narrow phase over recorded pairs only: the same contacts as the full narrow phase as long
/// as no vertex of either block moved more than skin / 2 since `pairs` was recorded. `moved` =
/// m_i + m_j, the largest vertex displacements of the two blocks since then (a block and the
/// terrain: m_i): pairs whose FeaturePair::slack exceeds CTL + moved (+ eps_pos) are skipped.
/// moved = infinity replays every recorded pair.
void narrow_phase_recorded(const BlockFrame& fi, const BlockFrame& fj, const RecordedPairs& pairs,
                           const NarrowTolerances& tol, int id_i, int id_j, NarrowScratch& scratch,
                           std::vector<ContactGeometry>& out,
                           double moved = std::numeric_limits<double>::infinity());
/// The reach of a replay after the vertices of the pair moved `moved` (m_i + m_j) in all: a
/// recorded pair beyond it cannot be within CTL (eps_pos: a margin far above rounding).
inline double replay_reach(const NarrowTolerances& tol, double moved) { return tol.ctl + moved + tol.eps_pos; }

/// True if narrow_phase_recorded with this `moved` can find nothing (every slack exceeds the reach).
inline bool recorded_out_of_reach(const RecordedPairs& pairs, const NarrowTolerances& tol, double moved) {
  return !(pairs.min_slack <= replay_reach(tol, moved));
}

/// Convenience for tests: builds topology and frames, block_i = 0, block_j = 1.
std::vector<ContactGeometry> narrow_phase(const Polyhedron& bi, const Polyhedron& bj, double ctl);

}  // namespace dda
