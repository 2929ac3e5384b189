#pragma once
// Point-in-polyhedron and point-to-boundary queries on closed polyhedra (any shape, faces fanned
// into triangles). Used to measure overlaps and to tell a true penetration from a point that is
// only behind one face's plane.
#include "geom/polyhedron.h"

namespace dda {

/// Signed generalized winding number of a closed polyhedron around p (1 inside, 0 outside).
double winding_number(const Polyhedron& poly, const Vec3& p);
/// Distance from p to the boundary of the polyhedron (faces fanned into triangles).
double distance_to_boundary(const Polyhedron& poly, const Vec3& p);
/// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace dda
