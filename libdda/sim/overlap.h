#pragma once
// How deep bodies are inside each other, measured from the geometry alone (not from the contact
// springs): the check behind "no block deeper than 1 % of its size in the terrain or in another
// block". Used at the start of a run (validate_run) and on every result frame (dda-post).
#include <string>
#include <vector>

#include "geom/inside.h"  // winding_number, distance_to_boundary
#include "model/scene.h"

namespace dda {

/// The deepest point found: `depth` (m, <= 0: none), what touches what, and which blocks
/// (block_j = kTerrainIndex for the terrain, kObstacleIndex for obstacle `obstacle`).
struct Overlap {
  static constexpr int kTerrainIndex = -1, kObstacleIndex = -2;
  double depth = 0;
  std::string what;
  int block_i = -1, block_j = -1;
  int obstacle = -1;  // index in the obstacles when block_j == kObstacleIndex
};

/// Height of the terrain's top surface at (x, y) (the two triangles of the cell, paper Fig. 5);
/// false if (x, y) is outside the grid.
bool terrain_height(const Terrain& t, double x, double y, double& z);

/// Deepest overlap among the blocks and with the terrain:
///  - a block point inside another block: its distance to that block's boundary (block pairs
///    whose boxes meet); the points are its vertices, edge midpoints, face centres and vertex
///    mean, so that face-aligned slabs and exact copies are caught;
///  - a block point below the terrain surface: its distance to the surface, over the top
///    triangles within its vertical depth (the distance cannot be larger), and to the OBT's sides
///    and base;
///  - a terrain top vertex inside a block (a peak poking into a face): its distance to the block's
///    boundary.
///  - with obstacles (fixed blocks, Scene::obstacles): a block point inside an obstacle and an
///    obstacle point inside a block, as between two blocks. Obstacles are not measured against
///    the terrain (their footing stands in the ground) nor against each other (walls of a
///    polyline overlap at the joints).
/// Points only: two blocks crossing edge through edge with none of these points inside are not measured.
/// Cost per block is independent of the size of the OBT.
Overlap deepest_overlap(const Terrain* terrain, const std::vector<Polyhedron>& blocks,
                        const std::vector<std::string>& names, const std::vector<Polyhedron>& obstacles = {},
                        const std::vector<std::string>& obstacle_names = {});
/// The scene's blocks, terrain and obstacles at the start.
Overlap deepest_overlap(const Scene& scene);

}  // namespace dda
