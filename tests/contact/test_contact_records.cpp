// match_records (contact-detection.md section 7): state and shear history carried across steps.
#include <catch2/catch.hpp>

#include <algorithm>

#include "contact/detector.h"
#include "contact/records.h"
#include "model/obt_block.h"

using namespace dda;

namespace {

Polyhedron cube(double s, const Vec3& lo) {
  Polyhedron p;
  p.vertices = {{0, 0, 0}, {s, 0, 0}, {s, s, 0}, {0, s, 0}, {0, 0, s}, {s, 0, s}, {s, s, s}, {0, s, s}};
  for (Vec3& v : p.vertices) v += lo;
  p.faces = {{3, 2, 1, 0}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  return p;
}

Scene flat_scene() {
  Scene s;
  Terrain t;
  t.grid.ncols = 4;
  t.grid.nrows = 4;
  t.grid.cell_size = 0.5;
  t.z.assign(static_cast<size_t>(t.grid.vertex_count()), 0.0);
  t.base_z = -1;
  t.shape = build_obt_polyhedron(t.grid, t.z, t.base_z);
  s.terrain = t;
  Block b;
  b.name = "cube";
  b.shape = cube(0.8, Vec3(0.3, 0.3, 0));
  s.blocks.push_back(b);
  return s;
}

const ContactGeometry* vertex_contact(const std::vector<ContactGeometry>& cs, int v) {
  for (const auto& c : cs)
    if (c.type == ContactType::VertexFace && !c.plane_owner_i && c.feature_i.a == v) return &c;
  return nullptr;
}

}  // namespace

TEST_CASE("match_records: exact key match carries state and shear history", "[contact][records]") {
  const Scene scene = flat_scene();
  ContactDetector det(scene);
  const double ctl = det.default_ctl();
  std::vector<Polyhedron> cur = {scene.blocks[0].shape};
  const auto c0 = det.detect(cur, DetectionSettings{});
  REQUIRE(c0.size() == 4);
  auto r0 = match_records({}, c0, 0.1 * ctl, &det);
  REQUIRE(r0.size() == 4);
  for (auto& r : r0) {
    CHECK(r.history.state == ContactState::Locked);  // new, d0 = 0 < tol_open
    r.history.shear = Vec3(1e-4, 2e-4, 0);
    r.history.normal_force = 123;
    r.history.state = ContactState::Sliding;
    r.history.has_slid = true;
  }
  // Small move inside the same faces.
  for (Vec3& v : cur[0].vertices) v += Vec3(1e-3, 0, 0.1 * ctl);
  const auto c1 = det.detect(cur, DetectionSettings{});
  REQUIRE(c1.size() == 4);
  const auto r1 = match_records(r0, c1, 0.05 * ctl, &det);
  for (const auto& r : r1) {
    CHECK(r.history.state == ContactState::Sliding);
    CHECK(r.history.has_slid);
    CHECK(r.history.normal_force == 123);
    CHECK((r.history.shear - Vec3(1e-4, 2e-4, 0)).norm() < 1e-15);
    CHECK(r.geom.d0 == Approx(0.1 * ctl));
  }
  // Without history, a new contact at d0 = 0.1 CTL > tol_open starts open.
  const auto r2 = match_records({}, c1, 0.05 * ctl, &det);
  for (const auto& r : r2) CHECK(r.history.state == ContactState::Open);
}

TEST_CASE("match_records: a V-F moving to the neighbouring face of the same cluster keeps its record",
          "[contact][records]") {
  const Scene scene = flat_scene();
  ContactDetector det(scene);
  std::vector<Polyhedron> cur = {scene.blocks[0].shape};
  const auto c0 = det.detect(cur, DetectionSettings{});
  const ContactGeometry* a = vertex_contact(c0, 0);
  REQUIRE(a);
  // Vertex 0 at (0.3, 0.3): cell (0, 0), triangle 0 (below the diagonal: x >= y) -> face 0 or 1.
  const int f_before = a->feature_j.a;
  auto r0 = match_records({}, c0, 0.0, &det);
  for (auto& r : r0) r.history.shear = Vec3(3e-4, -1e-4, 0);
  // Move so that vertex 0 crosses the cell diagonal (and a grid line) onto another triangle.
  for (Vec3& v : cur[0].vertices) v += Vec3(-0.1, 0.15, 0);
  const auto c1 = det.detect(cur, DetectionSettings{});
  const ContactGeometry* b = vertex_contact(c1, 0);
  REQUIRE(b);
  CHECK(b->feature_j.a != f_before);
  CHECK(det.face_cluster(kTerrain, b->feature_j.a) == det.face_cluster(kTerrain, f_before));
  const auto r1 = match_records(r0, c1, 0.0, &det);
  for (const auto& r : r1)
    if (r.geom.feature_i.a == 0) CHECK((r.history.shear - Vec3(3e-4, -1e-4, 0)).norm() < 1e-15);
}

TEST_CASE("match_records: same vertex on an adjacent feature, E-E to V-E, hull loss", "[contact][records]") {
  ContactRecord prev;
  prev.geom.type = ContactType::VertexEdge;
  prev.geom.block_i = 0;
  prev.geom.block_j = 1;
  prev.geom.feature_i = Feature{4, -1, false};
  prev.geom.feature_j = Feature{2, 7, false};
  prev.geom.normal = Vec3::UnitZ();
  prev.history.shear = Vec3(1e-3, 0, 0);
  prev.history.state = ContactState::Locked;
  // V-E becomes V-V at the edge's end 7, with a normal tilted by more than eps_adm: s0 is dropped,
  // the state kept.
  ContactGeometry vv = prev.geom;
  vv.type = ContactType::VertexVertex;
  vv.feature_j = Feature{7, -1, false};
  vv.normal = Vec3(0.1, 0, 1).normalized();
  auto r = match_records({prev}, {vv}, 0.0);
  REQUIRE(r.size() == 1);
  CHECK(r[0].history.state == ContactState::Locked);
  CHECK(r[0].history.shear.norm() == 0);
  // Same normal: s0 kept (projected, length preserved).
  vv.normal = Vec3::UnitZ();
  r = match_records({prev}, {vv}, 0.0);
  CHECK((r[0].history.shear - prev.history.shear).norm() < 1e-15);
  // E-E whose crossing runs off the end vertex 4 of edge 4-5 of i becomes the V-E of vertex 4.
  ContactRecord ee = prev;
  ee.geom.type = ContactType::EdgeEdge;
  ee.geom.feature_i = Feature{4, 5, false};
  r = match_records({ee}, {prev.geom}, 0.0);
  CHECK((r[0].history.shear - prev.history.shear).norm() < 1e-15);
  // An unrelated new contact of the same pair and normal inherits a lost record's s0 (rule 4).
  ContactGeometry other = prev.geom;
  other.type = ContactType::VertexFace;
  other.feature_i = Feature{1, -1, false};
  other.feature_j = Feature{3, -1, true};
  r = match_records({prev}, {other}, 0.0);
  CHECK((r[0].history.shear - prev.history.shear).norm() < 1e-15);
  CHECK(r[0].history.state == ContactState::Open);  // new contact: d0 = 0 is not < tol_open = 0
}

TEST_CASE("match_records: a doubtful deep contact only continues a record of the same features",
          "[contact][records]") {
  // A contact tracked since it touched may go deep; one that turns up deep and unconfirmed by the
  // geometry (contact.h: doubtful) is a misclassified corner and carries no force.
  ContactGeometry g;
  g.type = ContactType::VertexFace;
  g.block_i = 0;
  g.block_j = 1;
  g.feature_i = Feature{3, -1, false};
  g.feature_j = Feature{5, -1, true};
  g.d0 = -0.2;
  g.doubtful = true;
  ContactGeometry other = g;
  other.feature_i = Feature{4, -1, false};
  other.doubtful = false;
  // New: the doubtful one is dropped, the confirmed one starts locked.
  auto out = match_records({}, {g, other}, 0.0, nullptr);
  REQUIRE(out.size() == 1);
  CHECK(out[0].geom.feature_i.a == 4);
  CHECK(out[0].history.state == ContactState::Locked);
  // Continuing a record of the same features: kept, with its state and history.
  ContactRecord prev;
  prev.geom = g;
  prev.geom.d0 = -0.19;
  prev.geom.doubtful = false;
  prev.history.state = ContactState::Sliding;
  out = match_records({prev}, {g}, 0.0, nullptr);
  REQUIRE(out.size() == 1);
  CHECK(out[0].history.state == ContactState::Sliding);
  CHECK(out[0].geom.d0 == -0.2);
}

TEST_CASE("a contact found already deep has its spring at rest there, and the offset only shrinks",
          "[contact]") {
  // Physical fact: detection sees every contact that can close within a step while it is still
  // open, so one that appears deep from nothing had its approach missed; a spring starting at that
  // depth would create 1/2 p d^2 of energy out of nothing. Its normal spring is at rest at the
  // depth it was found with; as the geometry gets shallower the offset follows it down, never up.
  ContactGeometry g;
  g.type = ContactType::VertexFace;
  g.block_i = 0;
  g.block_j = kTerrain;
  g.feature_i = {3, -1, false};
  g.feature_j = {7, -1, true};
  g.d0 = -1.6e-3;
  const double band = 1e-7;
  std::vector<ContactRecord> r = match_records({}, {g}, band, nullptr);
  REQUIRE(r.size() == 1);
  CHECK(r[0].history.found_depth == Approx(1.6e-3));
  CHECK(std::abs(r[0].geom.d0) < 1e-15);  // effective distance: at rest
  CHECK(r[0].history.state == ContactState::Locked);
  // The vertex rises: 0.5 mm of real overlap is left, the offset follows it.
  g.d0 = -0.5e-3;
  r = match_records(r, {g}, band, nullptr);
  CHECK(r[0].history.found_depth == Approx(0.5e-3));
  CHECK(std::abs(r[0].geom.d0) < 1e-15);
  // Pushed deeper again: the spring resists the extra 0.3 mm only.
  g.d0 = -0.8e-3;
  r = match_records(r, {g}, band, nullptr);
  CHECK(r[0].history.found_depth == Approx(0.5e-3));
  CHECK(r[0].geom.d0 == Approx(-0.3e-3));
  // A contact that closes from open, tracked from its first touch, has no offset.
  g.d0 = 2e-3;
  std::vector<ContactRecord> q = match_records({}, {g}, band, nullptr);
  g.d0 = -1e-4;
  q = match_records(q, {g}, band, nullptr);
  CHECK(q[0].history.found_depth == 0);
  CHECK(q[0].geom.d0 == Approx(-1e-4));
}
