#pragma once
// Where a point lies relative to a block (contact-detection.md 4.1 step 2 and the depth checks
// of docs/departures.md): a foot point in a face polygon, a point inside a block, and whether a
// face is the shallowest way in for a vertex behind it.
#include "contact/block_frame.h"
#include "contact/tolerances.h"

namespace dda {

/// Closed polygon test for the foot y on face f of F. Feet within eps_pos of a convex boundary
/// edge or a convex vertex are V-E / V-V territory and excluded, unless the vertex penetrates
/// (then no V-E / V-V exists and the face is the constraint). Feet on reflex or flat edges stay V-F.
bool foot_interior(const BlockFrame& F, int f, const Vec3& y, bool penetrating, const NarrowTolerances& tol);

/// Is a point behind face f's plane (a penetrating V-F on f; f = -1: a point at edge e) really
/// inside block F? A convex block: behind every face plane. Another small block: the winding
/// number. A large one (the OBT): locally, behind the faces across f's convex edges, or behind
/// both faces of e. A point beside an acute edge can be behind one face's plane with its foot on
/// that face and yet outside the block.
bool really_inside(const BlockFrame& F, int f, int e, const Vec3& p, double eps);

/// A penetrating V-F of vertex v of A on face f of F (d_f < 0) names f as the face the vertex
/// entered through. False if another face is the shallower way in: a face whose plane the vertex
/// is less deep behind, that it lies over, and that no edge of the vertex's block points through
/// (its own V-F, or the V-E / V-V at the edge between them, is then the contact). Faces compared:
/// every face of a small block; on the OBT, the faces across f's edges.
bool shallowest_face(const BlockFrame& F, int f, const BlockFrame& A, int v, double d_f, const NarrowTolerances& tol);

}  // namespace dda
