#pragma once
// A cheaper validity check for blocks built by the plane cutter: everything find_defect checks
// (geom/polyhedron.h, same tolerances) except the test of every face against every other for a
// crossing. The cutter's blocks are unions of interior-disjoint convex pieces, so their faces
// cannot cross; the tests run the full find_defect on every block they cut.
#include <optional>
#include <string>

#include "geom/polyhedron.h"

namespace dda {

/// Indices, finite coordinates, face size and area, planarity, used vertices, closed manifold
/// edges with consistent orientation, positive volume, and each face a simple polygon.
std::optional<std::string> find_defect_basic(const Polyhedron& p);

}  // namespace dda
