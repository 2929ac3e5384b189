#pragma once
// Writes the OBT as one closed, outward-oriented block in Wavefront OBJ (docs/obt-obj-format.md):
// header comments "# dda-grid", "# dda-origin", "# dda-crs", then "o terrain", the vertices of
// terrain.shape (top vertices in OBT order, then the 4 base corners) and its faces (top triangles in
// OBT face order, the 4 side walls as polygons, the base). 1-based OBJ indices.
#include <ostream>
#include <string>

#include "model/scene.h"

namespace dda {

/// `source` is named in a comment (may be empty). Fast: std::to_chars into a chunk buffer.
void write_obt_obj(const Terrain& terrain, const GeoReference& geo, std::ostream& out,
                   const std::string& source = "");

}  // namespace dda
