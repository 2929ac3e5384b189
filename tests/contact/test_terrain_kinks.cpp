// [contact][kinks] Terrain kinks that lift the surface by far less than the contact tolerance (a
// DEM's 0.1 mm rounding, millimetre noise) are not contact features; real ridges still are
// (docs/departures.md, "Terrain kinks"; shared design/accuracy-root-causes.md 2).
#include <catch2/catch.hpp>

#include <cmath>

#include "contact/detector.h"
#include "../sim_fixtures.h"

using namespace dda;
using namespace dda::testing;

namespace {

// A 30 deg plane dipping 17 deg off the grid on 0.37 m cells, elevations rounded to `round` m, and a
// 1 m cube yawed 20 deg in the plane whose bottom corners lie on the exact plane.
Scene rounded_incline(double round, double ridge_deg = 0) {
  const double th = 30 * kPi / 180, az = 17 * kPi / 180, yaw = 20 * kPi / 180;
  const Vec3 dxy(std::cos(az), std::sin(az), 0);
  const Vec3 down(dxy.x() * std::cos(th), dxy.y() * std::cos(th), -std::sin(th));
  const Vec3 normal(dxy.x() * std::sin(th), dxy.y() * std::sin(th), std::cos(th));
  const Vec3 across = normal.cross(down);
  Scene s = table1_scene(10);
  auto plane = [&](double x, double y) { return -std::tan(th) * (x * dxy.x() + y * dxy.y()); };
  s.terrain = make_terrain(16, 16, 0.37, 0, 0, [&](double x, double y) {
    double z = plane(x, y);
    if (ridge_deg > 0) z -= std::tan(ridge_deg * kPi / 180) * std::fabs(x - 3.0);  // a ridge along x = 3
    return round > 0 ? std::round(z / round) * round : z;
  });
  const Vec3 d2 = std::cos(yaw) * down + std::sin(yaw) * across, a2 = normal.cross(d2);
  const Vec3 P0(2.2, 2.6, plane(2.2, 2.6));
  Polyhedron p;
  for (int k = 0; k < 8; ++k)
    p.vertices.push_back(P0 + (k & 1 ? 1.0 : 0.0) * d2 + (k & 2 ? 1.0 : 0.0) * a2 + (k & 4 ? 1.0 : 0.0) * normal);
  p.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  s.blocks.push_back({"cube", 0, p});
  return s;
}

}  // namespace

TEST_CASE("a cube resting on a plane rounded to 0.1 mm touches it at exactly its four bottom corners", "[contact][kinks]") {
  // Physical fact: the rounding bumps (+-0.05 mm on 0.37 m cells) are far below the contact
  // tolerance (5 cm); the terrain acts as its plane, so the only contacts are the corners' V-F.
  for (double round : {0.0, 1e-4}) {
    const Scene s = rounded_incline(round);
    ContactDetector det(s);
    DetectionSettings ds;
    ds.ctl = 0.05;
    const auto contacts = det.detect({s.blocks[0].shape}, ds);
    CAPTURE(round, contacts.size());
    int corners = 0;
    for (const ContactGeometry& c : contacts) {
      CHECK(c.type == ContactType::VertexFace);
      CHECK_FALSE(c.plane_owner_i);  // block vertex on a terrain face, not a terrain vertex on the block
      CHECK(c.feature_i.a < 4);      // bottom corners are vertices 0-3
      CHECK(std::fabs(c.d0) < 1e-4);
      ++corners;
    }
    CHECK(corners == 4);
  }
}

TEST_CASE("a 4 deg ridge under the cube stays a contact feature", "[contact][kinks]") {
  // A kink of degrees lifts the surface by centimetres across a cell: real relief, which the
  // block's bottom face meets at the ridge line (terrain edges or vertices as features).
  const Scene s = rounded_incline(1e-4, 4);
  ContactDetector det(s);
  const Topology& T = det.block_topology(kTerrain);
  int convex = 0;
  for (int e = 0; e < T.num_edges(); ++e) convex += T.edge_kind[static_cast<size_t>(e)] == EdgeKind::Convex;
  CHECK(convex > 16);  // the ridge line (16 cells along y, two triangle edges each) and the OBT's rim
  int rounded_convex = 0;
  const Scene flat = rounded_incline(1e-4);
  ContactDetector det_flat(flat);
  const Topology& F = det_flat.block_topology(kTerrain);
  for (int e = 0; e < F.num_edges(); ++e) {
    if (F.edge_kind[static_cast<size_t>(e)] != EdgeKind::Convex) continue;
    // Only the rim of the OBT (top to walls, walls to base) is convex on the rounded plane.
    const Vec3 n0 = face_normal(flat.terrain->shape, F.edge_f[static_cast<size_t>(e)][0]);
    const Vec3 n1 = face_normal(flat.terrain->shape, F.edge_f[static_cast<size_t>(e)][1]);
    if (n0.z() > 0.5 && n1.z() > 0.5) ++rounded_convex;
  }
  CHECK(rounded_convex == 0);
}
