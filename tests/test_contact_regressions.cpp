// [contact] Geometry found on real runs that the narrow phase once got wrong, kept as scenes.
#include <catch2/catch.hpp>

#include <cmath>

#include "contact/narrow_phase.h"

using namespace dda;

namespace {

Polyhedron make(const std::vector<Vec3>& v, const std::vector<std::vector<int>>& f) {
  Polyhedron p;
  p.vertices = v;
  p.faces = f;
  return p;
}

}  // namespace

TEST_CASE("a corner above a sloping column top, beside its acute edge, is not deep in the column's side",
          "[contact][regression]") {
  // Stacked paper-complex mass at step 33,710 (blocks lb_c3_r15_l1 and lb_c4_r15_l0, model
  // coordinates to 1 mm; block a turned 0.4 degrees about its vertex 2, as the exact coordinates
  // were lost with the rounding). Vertex 2 of block a lies 0.41 m above b's sloping top face (b's face 2),
  // next to the 63-degree edge (4, 7) where the top meets b's side (face 6), 0.17 m behind the
  // side's plane. The vertex is outside b. The P-P plane of the top was inadmissible because one
  // of a's edges at the vertex points 4 degrees into it; the narrow phase then took the side's
  // plane and reported a 0.17 m deep V-E, and every later step of the run was forced.
  Polyhedron a = make({{-246.425, 0.992, 104.330}, {-233.730, 1.523, 99.607}, {-234.006, 14.033, 99.645},
                             {-246.700, 13.502, 104.368}, {-246.693, 0.660, 111.082}, {-234.071, 1.100, 108.208},
                             {-234.347, 13.610, 108.247}, {-246.968, 13.170, 111.120}},
                            {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}});
  const Polyhedron b = make({{-233.516, 1.880, 90.940}, {-220.700, 2.174, 84.337}, {-220.960, 14.672, 84.269},
                             {-233.762, 14.379, 90.573}, {-233.911, 1.843, 99.475}, {-221.135, 2.133, 93.745},
                             {-221.388, 14.631, 93.528}, {-234.163, 14.341, 99.258}},
                            {{0, 2, 1}, {0, 3, 2}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}});
  const Vec3 p2 = a.vertices[2];
  const Mat3 turn = Eigen::AngleAxisd(-0.4 * 3.14159265358979323846 / 180, Vec3::UnitY()).toRotationMatrix();
  for (Vec3& v : a.vertices) v = p2 + turn * (v - p2);
  const double ctl = 0.5416;  // the run's contact tolerance
  const std::vector<ContactGeometry> found = narrow_phase(a, b, ctl);
  // b's top plane and a's vertex 2: the signed distance the contact must report.
  const Vec3 n_top = (b.vertices[5] - b.vertices[4]).cross(b.vertices[7] - b.vertices[4]).normalized();
  const double above = n_top.dot(a.vertices[2] - b.vertices[4]);
  REQUIRE(above == Approx(0.41).margin(0.01));
  for (const ContactGeometry& g : found) {
    INFO("type " << static_cast<int>(g.type) << " d0 " << g.d0 << " doubtful " << g.doubtful);
    // Nothing between these blocks is deep unless it is marked doubtful (the matcher drops a
    // doubtful contact that does not continue a record of the same features).
    if (!g.doubtful) CHECK(g.d0 > -0.05 * ctl);
    const bool vertex2 = (!g.plane_owner_i && g.feature_i.a == 2 && !g.feature_i.is_face && g.feature_i.b < 0);
    if (vertex2 && g.type == ContactType::VertexEdge) {
      CHECK(g.d0 == Approx(above).margin(1e-6));  // measured on the top's plane
      CHECK(g.normal.dot(n_top) == Approx(1).margin(1e-9));
    }
  }
}
