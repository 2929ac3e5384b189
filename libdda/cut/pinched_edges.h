#pragma once
// Pinched edges of a block built by the plane cutter (internal to libdda/cut): where a block's
// pieces meet along an edge only, the edge has 4 (or 6, ...) faces; vertices are added so that
// every edge belongs to two faces (see the .cpp).
#include "geom/polyhedron.h"

namespace dda::mass_cut {

/// Returns the vertices added (0 when no edge has more than two faces, or they do not form a fan
/// of sheets: left to the validity check).
int split_pinched_edges(Polyhedron& P);

}  // namespace dda::mass_cut
