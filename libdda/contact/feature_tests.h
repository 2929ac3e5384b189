#pragma once
// The exact test of one feature pair (contact-detection.md 4.1, 4.2): vertex-face, vertex-edge,
// vertex-vertex and crossing edge-edge, each a pure function of the two blocks' frames, the two
// features and the tolerances. They work in their own frame (block A owns the vertex or the first
// edge); `oriented` puts a result into the frame of the contact (block i, block j) in one place.
#include <optional>

#include "contact/block_frame.h"
#include "contact/contact.h"
#include "contact/tolerances.h"

namespace dda {

/// A contact found by a feature test, in the test's frame: block A owns the vertex (or the first
/// edge), block B the face, edge or vertex it meets. The normal points from B towards A and
/// d0 = normal . (point_a - point_b).
struct PairContact {
  ContactType type = ContactType::VertexFace;
  bool plane_owner_a = false;  // the entrance plane is A's (V-V only)
  // V-F: vertex of A, face of B; V-E: vertex, edge id; V-V: vertex, vertex; E-E: edge id, edge id.
  int feature_a = -1, feature_b = -1;
  Vec3 point_a = Vec3::Zero(), point_b = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  double d0 = 0;
  double end_margin = 0;  // E-E: distance of the crossing from the nearest edge end, along the edges
};

/// V-F (4.1 steps 1-3, 6): vertex p of A over or behind face f of B, its foot inside the face.
std::optional<PairContact> vertex_face(const BlockFrame& A, int p, const BlockFrame& B, int f,
                                       const NarrowTolerances& tol);
/// V-E (4.1 step 4): vertex p of A near the interior of convex edge e of B, in its exterior wedge,
/// with an admissible entrance plane (entrance_planes.h).
std::optional<PairContact> vertex_edge(const BlockFrame& A, int p, const BlockFrame& B, int e,
                                       const NarrowTolerances& tol);
/// V-V (4.1 step 5): convex vertices p of A and q of B, each in the other's exterior cone, with an
/// admissible entrance plane.
std::optional<PairContact> vertex_vertex(const BlockFrame& A, int p, const BlockFrame& B, int q,
                                         const NarrowTolerances& tol);
/// Crossing E-E (4.2) of convex edges e1 of A and e2 of B; the plane is the L-L plane through e2.
std::optional<PairContact> edge_edge(const BlockFrame& A, int e1, const BlockFrame& B, int e2,
                                     const NarrowTolerances& tol);

/// The same contact seen from the other block: block ids, features and points change places, the
/// normal turns round and the plane owner flips (an E-E's stays j's). The one role swap.
void swap_roles(ContactGeometry& g);

/// The contact in the frame of the pair (id_i, id_j): block i is A (a_is_i) or B (swap_roles).
ContactGeometry oriented(const PairContact& c, const BlockFrame& A, const BlockFrame& B, bool a_is_i, int id_i,
                         int id_j);

}  // namespace dda
