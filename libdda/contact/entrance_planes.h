#pragma once
// Entrance planes of V-E and V-V contacts (formulation section 6, contact-detection.md 5.3 and 6):
// the candidate planes and the choice among them.
#include <cstdint>
#include <optional>
#include <vector>

#include "contact/block_frame.h"
#include "contact/contact.h"
#include "contact/tolerances.h"

namespace dda {

enum class PlaneKind : std::uint8_t {
  PointPlane,     // P-P: a face of the plane owner at the contact
  LineLine,       // L-L: through an edge of each block
  ParallelEdges,  // the common perpendicular of two parallel edges (5.3)
};

/// One entrance-plane candidate. In the frame of a feature test: vertex p of block A meets a
/// feature of block B, the normal points from B towards A and d = n . (P - Q).
struct PlaneCandidate {
  Vec3 normal = Vec3::UnitZ();
  double d = 0;
  bool admissible = false;  // separates locally: A's features at the contact on the +n side, B's on the -n side
  PlaneKind kind = PlaneKind::PointPlane;
  bool plane_owner_a = false;  // P-P on a face of A (V-V only)
  int face = -1;               // P-P: the face
  int edge_a = -1, edge_b = -1;  // L-L / parallel edges: edge ids of A and B
};

/// The choice (section 6 rule 3): an admissible parallel-edge normal overrides; else the
/// admissible candidate with the largest d. Ties (and several parallel normals) go to the first
/// by kind (P-P, then L-L), owner (B's plane, then A's) and the names of the face or edges
/// (Topology::face_key, vertex pairs), so that the choice does not depend on the order of the
/// faces in the input. Empty if no candidate separates
/// locally: the pair is then not a V-E / V-V contact (the vertex is inside the other block's
/// corner, and a V-F or E-E describes it; docs/contact-detection.md departure 3).
/// V-E: vertex p of A, convex edge e of B with q the closest point of e to P.
std::optional<PlaneCandidate> choose_ve_plane(const BlockFrame& A, int p, const BlockFrame& B, int e, const Vec3& q,
                                              const NarrowTolerances& tol);
/// V-V: vertex p of A, vertex q of B.
std::optional<PlaneCandidate> choose_vv_plane(const BlockFrame& A, int p, const BlockFrame& B, int q,
                                              const NarrowTolerances& tol);

/// All candidates, as generated: parallel, P-P with B's faces at the edge, L-L of the edge with
/// each edge at P.
std::vector<PlaneCandidate> ve_plane_candidates(const BlockFrame& A, int p, const BlockFrame& B, int e, const Vec3& q,
                                                const NarrowTolerances& tol);
/// Parallel, P-P with B's faces at Q, P-P with A's faces at P, L-L of the edge pairs.
std::vector<PlaneCandidate> vv_plane_candidates(const BlockFrame& A, int p, const BlockFrame& B, int q,
                                                const NarrowTolerances& tol);

/// For tests: the entrance-plane candidates of the V-E or V-V contact c that the narrow phase
/// found for blocks bi, bj, in the contact's frame (A = block i: normals n_ji).
std::vector<PlaneCandidate> plane_candidates(const Polyhedron& bi, const Polyhedron& bj, const ContactGeometry& c,
                                             double ctl);

}  // namespace dda
