#pragma once
// The lower-hull reduction of one group of contacts with a common normal (contact-detection.md
// 5.2), as 2-D geometry: points (u, v) in the contact plane with their height d0 above it.
#include <array>
#include <vector>

namespace dda {

using HullPoint = std::array<double, 3>;  // u, v, d0

struct LowerHullScratch {
  std::vector<int> order, hull;
  std::vector<char> on_hull;
};

/// Keeps the points whose d0 is needed: coincident points (within eps_pos in the plane) keep the
/// one with the lowest d0 (the first on ties); the strict vertices of the 2-D convex hull of the
/// rest stay; every other point is dropped if it is on or above (eps_d) the lower hull of the points
/// still kept (first a fan of the hull, then all segments and triangles), in (u, v) order.
/// Sets alive[k] (0 = dropped) and returns the area of the 2-D hull.
double reduce_to_lower_hull(const std::vector<HullPoint>& pts, double eps_pos, double eps_d, std::vector<char>& alive,
                            LowerHullScratch& scratch);

}  // namespace dda
