#pragma once
// Reads the exterior ring of the first polygon of an OGR vector file (GeoPackage, Shapefile,
// GeoJSON, ...), in the file's map coordinates.
#include <string>
#include <vector>

#include "geom/polyhedron.h"

namespace dda {

/// Throws InputError naming the file when it cannot be opened or holds no polygon.
std::vector<Vec3> read_first_polygon(const std::string& path);

}  // namespace dda
