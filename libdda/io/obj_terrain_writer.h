#pragma once
// Writes the OBT as one closed, outward-oriented block in Wavefront OBJ (docs/obt-obj-format.md):
// header comments "# dda-grid", "# dda-origin", "# dda-crs", then "o terrain", the vertices of
// build_obt_polyhedron(grid, z, base_z) (top vertices in OBT order, then the 4 base corners) and its
// faces (top triangles in OBT face order, the 4 side walls as polygons, the base); 1-based indices.
// Only terrain.grid, z, base_z and name are used (terrain.shape may be empty): the polyhedron is
// generated on the fly, identical to build_obt_polyhedron's (tests/io/test_raster.cpp checks it).
// Numbers: shortest round-trip decimals in fixed notation (no exponent), so reading the OBJ back
// gives the same doubles; elevations on the 0.1 mm lattice have at most 4 fraction digits.
#include <ostream>
#include <string>

#include "model/scene.h"

namespace dda {

/// `source` is named in a comment (may be empty). Fast: std::to_chars into a chunk buffer.
void write_obt_obj(const Terrain& terrain, const GeoReference& geo, std::ostream& out,
                   const std::string& source = "");

}  // namespace dda
