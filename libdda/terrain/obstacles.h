#pragma once
// Obstacles (fixed blocks: walls, dams, piers, tree trunks) extruded onto the OBT from GIS lines
// and points: the library call behind the `obstacles` tool (docs/obstacles.md).
#include <optional>
#include <string>
#include <vector>

#include "model/scene.h"

namespace dda {

struct ObstacleRequest {
  std::vector<std::vector<Vec3>> lines;  // map coordinates (x, y); each segment becomes a wall
  std::vector<Vec3> points;              // map coordinates; each becomes a pier
  double height = 0;   // m above the highest ground under the footprint (> 0)
  double width = 0;    // m: a wall's thickness, a pier's side or diameter (> 0)
  double depth = 1;    // m below the lowest ground under the footprint (the footing, > 0)
  int sides = 4;       // of a pier: 4 = a square (sides along x and y), more = a regular prism
  std::string material;                  // a material of the scene, or a new one with values
  std::optional<Material> material_values;
  std::string name_prefix = "obstacle";  // names <prefix>_<n>, n from 1
};

struct ObstacleReport {
  int walls = 0, piers = 0;
  std::vector<std::string> notes;
};

/// Appends the obstacles to scene.obstacles. Throws InputError for a footprint off the terrain, a
/// zero-length segment, bad sizes or an unknown material.
ObstacleReport add_obstacles(Scene& scene, const ObstacleRequest& request);

}  // namespace dda
