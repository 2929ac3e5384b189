#pragma once
// Scenes built in code for the [sim] tests: boxes, planar and valley OBT terrains, Table 1 values.
#include <cmath>
#include <functional>

#include "model/scene.h"
#include "model/obt_block.h"

namespace dda::testing {

constexpr double kPi = 3.14159265358979323846;

/// Axis-aligned box [lo, hi], outward-oriented quads.
inline Polyhedron box(const Vec3& lo, const Vec3& hi) {
  Polyhedron p;
  for (int k = 0; k < 8; ++k)
    p.vertices.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
  p.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  return p;
}

/// A polyhedron moved by x -> c + R (x - c0) + t... here simply R x + t.
inline Polyhedron transformed(Polyhedron p, const Mat3& R, const Vec3& t) {
  for (Vec3& v : p.vertices) v = R * v + t;
  return p;
}

/// Table 1 of the seed paper: rho 2000, E 1 GPa, nu 0.3, c 0, k = 1e9 N/m.
inline Scene table1_scene(double friction_deg) {
  Scene s;
  s.materials.push_back({"rock", 2000, 1e9, 0.3});
  s.contact.friction_angle_deg = friction_deg;
  s.contact.cohesion = 0;
  s.contact.normal_stiffness = 1e9;
  s.contact.shear_stiffness = 0;
  return s;
}

/// OBT over ncols x nrows cells of size dl at (x0, y0) with elevations z(x, y).
inline Terrain make_terrain(int ncols, int nrows, double dl, double x0, double y0,
                            const std::function<double(double, double)>& zf, double depth = 2) {
  Terrain t;
  t.grid.x0 = x0;
  t.grid.y0 = y0;
  t.grid.cell_size = dl;
  t.grid.ncols = ncols;
  t.grid.nrows = nrows;
  double zmin = 1e300;
  for (int c = 0; c <= ncols; ++c)
    for (int r = 0; r <= nrows; ++r) {
      const double z = zf(t.grid.vertex_x(c), t.grid.vertex_y(r));
      t.z.push_back(z);
      zmin = std::min(zmin, z);
    }
  t.base_z = zmin - depth;
  t.shape = build_obt_polyhedron(t.grid, t.z, t.base_z);
  return t;
}

}  // namespace dda::testing
