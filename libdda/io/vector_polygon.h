#pragma once
// Reads the exterior ring of the first polygon of an OGR vector file (GeoPackage, Shapefile,
// GeoJSON, ...), in the file's map coordinates.
#include <string>
#include <vector>

#include "geom/polyhedron.h"

namespace dda {

/// Throws InputError naming the file when it cannot be opened or holds no polygon.
std::vector<Vec3> read_first_polygon(const std::string& path);

/// The line strings and points of an OGR vector file (every layer, or the one named `layer`),
/// in the CRS `target_wkt` (reprojected when the file's CRS and it are both known and differ;
/// a note says so, or that one of them is missing). Multi-geometries are split; z is 0.
struct VectorFeatures {
  std::vector<std::vector<Vec3>> lines;
  std::vector<Vec3> points;
  std::vector<std::string> notes;
};
VectorFeatures read_lines_and_points(const std::string& path, const std::string& layer, const std::string& target_wkt);

}  // namespace dda
