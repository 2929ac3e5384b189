#pragma once
// Vertical lines through closed polyhedra (vertices + faces, any planar faces, non-convex allowed).
#include <utility>
#include <vector>

#include "geom/polyhedron.h"

namespace dda {

/// Inside intervals (z_low, z_high), ascending, of the closed polyhedron on the vertical line
/// through (x, y).
std::vector<std::pair<double, double>> vertical_intervals(const std::vector<Vec3>& vertices,
                                                         const std::vector<std::vector<int>>& faces, double x,
                                                         double y);

/// The same into caller-owned buffers (`cross`: scratch), without allocating once they are large
/// enough.
void vertical_intervals(const std::vector<Vec3>& vertices, const std::vector<std::vector<int>>& faces, double x,
                        double y, std::vector<std::pair<double, int>>& cross,
                        std::vector<std::pair<double, double>>& out);

/// Thickness of material of the closed polyhedron (vertices, faces) on the vertical line through
/// (x, y), counted only above z = zmin: the total length of the inside intervals above zmin.
double vertical_thickness(const std::vector<Vec3>& vertices, const std::vector<std::vector<int>>& faces,
                          double x, double y, double zmin);

}  // namespace dda
