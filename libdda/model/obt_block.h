#pragma once
// Builds the closed OBT polyhedron from its grid and elevations.
// Layout: top vertices first (ObtGrid numbering, first_top_vertex = 0), then the 4 base corners;
// faces: the top triangles first (start_fid = 0), then the 4 side walls (one planar polygon each,
// through every top vertex on that side), then the base. Outward oriented.
#include <vector>

#include "geom/polyhedron.h"
#include "model/obt_grid.h"

namespace dda {

/// Requires grid.first_top_vertex == 0 and grid.start_fid == 0 and z.size() == vertex_count().
Polyhedron build_obt_polyhedron(const ObtGrid& grid, const std::vector<double>& z, double base_z);

}  // namespace dda
