// [contact] Geometry found on real runs that the narrow phase once got wrong, kept as scenes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "contact/narrow_phase.h"

using namespace dda;

namespace {

Polyhedron make(const std::vector<Vec3>& v, const std::vector<std::vector<int>>& f) {
  Polyhedron p;
  p.vertices = v;
  p.faces = f;
  return p;
}

// Overlap of the two convex hulls along the best separating axis of face normals and edge
// cross products (the separating axis theorem); <= 0 when the hulls are apart.
double hull_overlap(const Polyhedron& a, const Polyhedron& b) {
  std::vector<Vec3> axes;
  std::vector<Vec3> ea, eb;
  for (const Polyhedron* p : {&a, &b})
    for (const auto& f : p->faces) {
      const Vec3& v0 = p->vertices[f[0]];
      axes.push_back((p->vertices[f[1]] - v0).cross(p->vertices[f[2]] - v0));
      for (size_t k = 0; k < f.size(); ++k)
        (p == &a ? ea : eb).push_back(p->vertices[f[(k + 1) % f.size()]] - p->vertices[f[k]]);
    }
  for (const Vec3& u : ea)
    for (const Vec3& w : eb) axes.push_back(u.cross(w));
  double best = -1e300;
  for (const Vec3& ax : axes) {
    if (ax.norm() < 1e-12) continue;
    const Vec3 n = ax.normalized();
    double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
    for (const Vec3& v : a.vertices) amin = std::min(amin, n.dot(v)), amax = std::max(amax, n.dot(v));
    for (const Vec3& v : b.vertices) bmin = std::min(bmin, n.dot(v)), bmax = std::max(bmax, n.dot(v));
    best = std::max(best, std::max(bmin - amax, amin - bmax));
  }
  return -best;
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

TEST_CASE("two tumbling blocks whose crossing edges change every step keep a confirmed deep E-E",
          "[contact][regression]") {
  // Stacked paper-complex mass run at dt = 4e-4, step 25,750 (blocks lb_c5_r15_l2, tumbled, and
  // lb_c6_r15_l1). Their edges cross 2 cm deep, near an edge end, so the E-E is doubtful by its
  // features; and the crossing edge pair changed from step to step, so no record continued it. The
  // matcher dropped every contact of the pair and the blocks passed 3 m into each other. The
  // hulls overlap by 3.2 cm along every separating axis, which confirms the contact.
  const std::vector<std::vector<int>> faces_a = {{0, 3, 2, 1}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5, 4},
                                                 {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  const std::vector<std::vector<int>> faces_b = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                                 {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  const Polyhedron a = make({{-125.971740983, 3.165964060, 45.301067816}, {-116.080521715, 12.110209477, 38.658643790},
                             {-122.388486388, 22.157685218, 42.610221927}, {-132.279705655, 13.213439800, 49.252645953},
                             {-125.011398992, 0.175906114, 54.076312347}, {-115.190232980, 9.338264760, 46.793767977},
                             {-121.502833530, 19.400174464, 50.702985209}, {-131.314727787, 10.208947890, 58.070251389}},
                            faces_a);
  const Polyhedron b = make({{-129.855533003, 6.269937198, 39.873947910}, {-116.585711325, 7.858547111, 32.787527862},
                             {-117.624000632, 20.318972303, 33.253254155}, {-130.893822310, 18.730362390, 40.339674203},
                             {-130.750258453, 5.652144990, 48.418292164}, {-117.288112613, 7.373551359, 39.495237370},
                             {-118.326401920, 19.833976551, 39.960963663}, {-131.788547760, 18.112570182, 48.884018457}},
                            faces_b);
  const double ctl = 0.25;  // the run's contact tolerance
  int deep = 0;
  for (const ContactGeometry& g : narrow_phase(a, b, ctl)) {
    if (g.d0 > -0.05 * ctl) continue;
    ++deep;
    INFO("type " << static_cast<int>(g.type) << " d0 " << g.d0);
    // The blocks do interpenetrate about that much: their hulls overlap along every axis.
    CHECK(hull_overlap(a, b) >= 0.5 * -g.d0);
    CHECK_FALSE(g.doubtful);
  }
  CHECK(deep >= 1);
}

TEST_CASE("a vertex 9.5 cm behind a face of a block whose hull it overlaps by 1.4 cm is doubtful",
          "[contact][regression]") {
  // Stacked paper-complex mass, Table 2's dt, step 87,179 (blocks 13 and 30, model coordinates to
  // 1 um). Vertex 1 of block a sits beside the top edge (4, 7) of block b, where a's edge (1, 5)
  // crosses it about 2 cm deep. By its features the vertex is 9.5 cm behind b's top face, inside b,
  // and that face is the shallowest way in. But the two convex blocks overlap by only 1.4 cm along
  // the best separating axis, and a point inside b at depth delta would make them overlap by at least
  // delta. The V-F was taken as a new 9.5 cm deep contact, and 6,971 steps were forced.
  const Polyhedron a = make({{-18.983200, 13.566111, 18.946388}, {-5.078384, 14.542141, 17.604117},
                             {-5.788417, 27.014999, 18.099203}, {-19.693233, 26.038969, 19.441474},
                             {-22.075612, 12.892224, 26.963713}, {-8.430905, 13.811572, 26.295797},
                             {-9.140939, 26.284429, 26.790883}, {-22.785645, 25.365081, 27.458799}},
                            {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}});
  const Polyhedron b = make({{-1.006926, 12.496970, 10.119668}, {13.097130, 12.927967, 10.227623},
                             {12.935701, 25.430746, 9.719901}, {-1.286091, 24.998131, 9.832313},
                             {-5.095635, 12.440782, 17.772500}, {9.939843, 12.884578, 16.137112},
                             {9.719547, 25.386549, 15.739574}, {-5.315931, 24.942752, 17.374961}},
                            {{0, 2, 1}, {0, 3, 2}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}});
  const double ctl = 0.25;  // the run's contact tolerance
  const double overlap = hull_overlap(a, b);
  REQUIRE(overlap == Approx(0.014).margin(0.002));
  int deep = 0;
  for (const ContactGeometry& g : narrow_phase(a, b, ctl)) {
    INFO("type " << static_cast<int>(g.type) << " d0 " << g.d0 << " doubtful " << g.doubtful);
    // A contact deeper than twice the hulls' overlap cannot be a real penetration.
    if (g.d0 < -2 * overlap - 1e-6) {
      ++deep;
      CHECK(g.doubtful);
    }
  }
  CHECK(deep >= 1);  // the 9.5 cm V-F (and its 9.6 cm E-E twin) are found, as doubtful
}
