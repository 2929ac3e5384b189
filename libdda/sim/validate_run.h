#pragma once
// Checks before a run, so that bad input gives one clear line and no results file:
// material and contact property ranges, block shapes (closed, outward oriented), and blocks that
// overlap each other or the terrain at the start.
#include <string>

#include "io/run_control.h"
#include "model/scene.h"

namespace dda {

/// Throws InputError "<scene_name>: material NAME: ..." / "block NAME: ..." for the first problem.
void validate_scene_for_run(const Scene& scene, const RunControl& rc, const std::string& scene_name);

/// Largest depth (m) by which a vertex of one block lies inside another block or below the
/// terrain surface; names the pair ("blocks A and B", "block A and the terrain"). depth <= 0: none.
struct Overlap {
  double depth = 0;
  std::string what;
};
Overlap deepest_overlap(const Scene& scene);

/// Signed generalized winding number of a closed polyhedron around p (1 inside, 0 outside).
double winding_number(const Polyhedron& poly, const Vec3& p);
/// Distance from p to the boundary of the polyhedron (faces fanned into triangles).
double distance_to_boundary(const Polyhedron& poly, const Vec3& p);

}  // namespace dda
