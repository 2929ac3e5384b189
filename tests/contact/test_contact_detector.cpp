// ContactDetector: the OBT cell-window search (paper eq. 6-9) and sweep-and-prune agree feature for
// feature with the plain global search; whole-detector checks on flat and inclined OBTs.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>

#include "contact/detector.h"
#include "contact/narrow_phase.h"
#include "model/obt_block.h"
#include "../obt_height.h"

using namespace dda;

namespace {

Polyhedron box(double lx, double ly, double lz) {
  Polyhedron p;
  p.vertices = {{0, 0, 0}, {lx, 0, 0}, {lx, ly, 0}, {0, ly, 0}, {0, 0, lz}, {lx, 0, lz}, {lx, ly, lz}, {0, ly, lz}};
  p.faces = {{3, 2, 1, 0}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  return p;
}

Polyhedron l_prism(double s) {  // L = [0,2]x[0,1] u [0,1]x[1,2], z in [0,1], scaled by s
  Polyhedron p;
  const double xy[6][2] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  for (int z = 0; z < 2; ++z)
    for (auto& c : xy) p.vertices.emplace_back(s * c[0], s * c[1], s * z);
  p.faces = {{5, 4, 3, 2, 1, 0}, {6, 7, 8, 9, 10, 11}, {0, 1, 7, 6}, {1, 2, 8, 7},
             {2, 3, 9, 8},       {3, 4, 10, 9},       {4, 5, 11, 10}, {5, 0, 6, 11}};
  return p;
}

Polyhedron wedge(double s) {  // triangular prism, ridge along y
  Polyhedron p;
  p.vertices = {{0, 0, 0}, {s, 0, 0}, {0.5 * s, 0, 0.6 * s}, {0, s, 0}, {s, s, 0}, {0.5 * s, s, 0.6 * s}};
  p.faces = {{0, 1, 2}, {3, 5, 4}, {0, 3, 4, 1}, {1, 4, 5, 2}, {2, 5, 3, 0}};
  return p;
}

Polyhedron centred(Polyhedron p) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& v : p.vertices) c += v;
  c /= static_cast<double>(p.vertices.size());
  for (Vec3& v : p.vertices) v -= c;
  return p;
}

Polyhedron posed(const Polyhedron& p, const Mat3& R, const Vec3& t) {
  Polyhedron q = p;
  for (Vec3& v : q.vertices) v = R * v + t;
  return q;
}

Terrain make_terrain(int ncols, int nrows, double dl, const std::vector<double>& z, double base_z) {
  Terrain t;
  t.grid.ncols = ncols;
  t.grid.nrows = nrows;
  t.grid.cell_size = dl;
  t.grid.x0 = 0;
  t.grid.y0 = 0;
  t.z = z;
  t.base_z = base_z;
  t.shape = build_obt_polyhedron(t.grid, z, base_z);
  return t;
}

/// Exact terrain height at (x, y) from the two triangles of the cell.
double terrain_height(const Terrain& t, double x, double y) { return obt_top_z(t, x, y); }

Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> nd;
  Eigen::Quaterniond q(nd(rng), nd(rng), nd(rng), nd(rng));
  q.normalize();
  return q.toRotationMatrix();
}

std::string describe(const ContactGeometry& c) {
  auto f = [](const Feature& x) {
    return (x.is_face ? "f" : (x.b >= 0 ? "e" : "v")) + std::to_string(x.a) + (x.b >= 0 ? "-" + std::to_string(x.b) : "");
  };
  return std::to_string(c.block_i) + "/" + std::to_string(c.block_j) + " type " +
         std::to_string(static_cast<int>(c.type)) + " " + f(c.feature_i) + " " + f(c.feature_j) +
         (c.plane_owner_i ? " (i)" : " (j)") + " d0 " + std::to_string(c.d0);
}

bool same(const ContactGeometry& a, const ContactGeometry& b) {
  return a.block_i == b.block_i && a.block_j == b.block_j && a.type == b.type && a.plane_owner_i == b.plane_owner_i &&
         a.feature_i == b.feature_i && a.feature_j == b.feature_j && std::abs(a.d0 - b.d0) <= 1e-14 &&
         (a.normal - b.normal).norm() <= 1e-14 && std::abs(a.area - b.area) <= 1e-14;
}

constexpr int kRoughCols = 14, kRoughRows = 12;
constexpr double kRoughCell = 0.5;

/// A rough random OBT (with a flat terrace) and three blocks: a cube, an L-prism, a wedge.
Scene rough_scene(std::mt19937& rng, std::vector<Polyhedron>& shapes) {
  std::uniform_real_distribution<double> U(0, 1);
  const int nc = kRoughCols, nr = kRoughRows;
  const double dl = kRoughCell;
  ObtGrid g;
  g.ncols = nc;
  g.nrows = nr;
  std::vector<double> z(static_cast<size_t>(g.vertex_count()));
  for (int c = 0; c <= nc; ++c)
    for (int r = 0; r <= nr; ++r)
      z[g.vertex_id(c, r)] = 0.4 * std::sin(0.7 * c) * std::cos(0.5 * r) + 0.15 * (U(rng) - 0.5) +
                             ((c + r) % 5 == 0 ? 0.1 : 0.0);  // rough, with some flat-ish patches
  // A flat terrace, so that coplanar clusters and flat vertices occur.
  for (int c = 2; c <= 5; ++c)
    for (int r = 2; r <= 5; ++r) z[g.vertex_id(c, r)] = 0.3;
  Scene scene;
  scene.terrain = make_terrain(nc, nr, dl, z, -2);
  shapes = {centred(box(1, 1, 1)), centred(l_prism(0.5)), centred(wedge(0.8))};
  for (size_t k = 0; k < shapes.size(); ++k) {
    Block b;
    b.name = "b" + std::to_string(k);
    b.shape = shapes[k];
    scene.blocks.push_back(b);
  }
  return scene;
}

/// Shifts p vertically so that its lowest vertical gap over the terrain is `target`.
void set_gap(Polyhedron& p, const Terrain& t, double target) {
  double gap = 1e300;
  for (const Vec3& v : p.vertices) gap = std::min(gap, v.z() - terrain_height(t, v.x(), v.y()));
  for (Vec3& v : p.vertices) v.z() += target - gap;
}

void require_same(const std::vector<ContactGeometry>& fast, const std::vector<ContactGeometry>& plain) {
  REQUIRE(fast.size() == plain.size());
  for (size_t k = 0; k < fast.size(); ++k) {
    INFO(describe(fast[k]) << " vs " << describe(plain[k]));
    REQUIRE(same(fast[k], plain[k]));
  }
}

/// Random poses of three blocks over a rough OBT: fast and plain detection must agree.
/// `whole`: the detector's whole-OBT threshold (0: every window its own patch of the grid-held OBT).
void fast_equals_plain(int poses, unsigned seed, long long whole = kWholeTerrainMaxTriangles) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  const int nc = kRoughCols, nr = kRoughRows;
  const double dl = kRoughCell;
  std::vector<Polyhedron> shapes;
  const Scene scene = rough_scene(rng, shapes);
  ContactDetector det(scene, whole);
  const double ctl = det.default_ctl();
  REQUIRE(ctl == Approx(0.05 * std::cbrt(0.5 * 0.8 * 0.48 * 0.8)));  // 0.05 L of the wedge, the smallest block
  DetectionSettings set;
  long n_contacts = 0, n_terrain = 0, n_pairs = 0, n_types[4] = {0, 0, 0, 0};
  for (int pose = 0; pose < poses; ++pose) {
    std::vector<Polyhedron> cur;
    const double margin = 1.0;
    Vec3 anchor(margin + U(rng) * (nc * dl - 2 * margin), margin + U(rng) * (nr * dl - 2 * margin), 0);
    for (size_t k = 0; k < shapes.size(); ++k) {
      Mat3 R = random_rotation(rng);
      if (U(rng) < 0.3) R = Eigen::AngleAxisd(2 * M_PI * U(rng), Vec3::UnitZ()).toRotationMatrix();  // upright
      Vec3 t = anchor + Vec3((U(rng) - 0.5) * 1.6, (U(rng) - 0.5) * 1.6, 0);
      t.x() = std::clamp(t.x(), margin, nc * dl - margin);
      t.y() = std::clamp(t.y(), margin, nr * dl - margin);
      Polyhedron p = posed(shapes[k], R, t);
      const double mode = U(rng);
      double target;
      if (mode < 0.5) target = (U(rng) * 2.5 - 1.0) * ctl;  // touching / slightly penetrating
      else if (mode < 0.8) target = (1 + U(rng) * 3) * ctl;  // near
      else target = 0.2 + U(rng);                             // far
      set_gap(p, *scene.terrain, target);
      cur.push_back(p);
    }
    const auto fast = det.detect(cur, set);
    DetectionSettings unpruned = set;
    unpruned.prune = false;  // the reference runs without the narrow-phase early-outs
    const auto plain = det.detect_plain(cur, unpruned);
    INFO("pose " << pose);
    require_same(fast, plain);
    n_contacts += static_cast<long>(fast.size());
    for (const auto& c : fast) {
      (c.block_j == kTerrain ? n_terrain : n_pairs) += 1;
      ++n_types[static_cast<int>(c.type)];
      CHECK(std::abs(c.d0) <= ctl * (1 + 1e-12));
      CHECK(std::abs(c.normal.norm() - 1) < 1e-12);
      CHECK(c.normal.dot(c.point_i - c.point_j) == Approx(c.d0).margin(1e-12));
      if (c.block_j != kTerrain) CHECK(c.block_i < c.block_j);
    }
  }
  // Not vacuous: plenty of contacts of every kind, against the terrain and between blocks.
  CHECK(n_terrain > poses / 2);
  CHECK(n_pairs > 0);
  for (int t = 0; t < 3; ++t) CHECK(n_types[t] > 0);  // V-V needs mutual vertex cones: rare at random
  WARN("fast == plain over " << poses << " poses: " << n_contacts << " contacts (" << n_terrain << " terrain, "
                             << n_pairs << " block pairs; V-F " << n_types[0] << ", E-E " << n_types[1] << ", V-E "
                             << n_types[2] << ", V-V " << n_types[3] << ")");
}

/// Three blocks moving along random trajectories over the rough OBT (random small rotations and
/// translations per step, drifting down onto the terrain, into each other and away): detection
/// with a Verlet skin, which replays recorded feature pairs while no vertex moved more than
/// skin / 2, must find the same contacts as the plain search at every step.
void skin_equals_plain(int steps, unsigned seed, long long whole = kWholeTerrainMaxTriangles) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<Polyhedron> shapes;
  const Scene scene = rough_scene(rng, shapes);
  ContactDetector det(scene, whole);
  const double ctl = det.default_ctl();
  DetectionSettings set;
  set.skin = 0.5 * ctl;
  DetectionSettings unpruned;
  unpruned.prune = false;
  const double W = kRoughCols * kRoughCell, H = kRoughRows * kRoughCell;
  std::vector<Polyhedron> cur;
  std::vector<Vec3> vel(shapes.size(), Vec3::Zero()), spin(shapes.size(), Vec3::Zero());  // Eigen: not zeroed by default
  const Vec3 anchor(0.5 * W, 0.5 * H, 0);
  for (size_t k = 0; k < shapes.size(); ++k) {
    Polyhedron p = posed(shapes[k], random_rotation(rng), anchor + Vec3((U(rng) - 0.5) * 1.2, (U(rng) - 0.5) * 1.2, 0));
    set_gap(p, *scene.terrain, 2 * ctl);
    cur.push_back(p);
  }
  long contacts = 0, changes = 0;
  size_t last = 0;
  for (int s = 0; s < steps; ++s) {
    for (size_t k = 0; k < cur.size(); ++k) {
      // Per step: up to 0.02 CTL of travel and turns of up to 1e-3 rad; the velocity wanders and is
      // pulled back towards the middle of the OBT and the terrain, so contacts open and close.
      Vec3 c = Vec3::Zero();
      for (const Vec3& v : cur[k].vertices) c += v;
      c /= static_cast<double>(cur[k].vertices.size());
      double gap = 1e300;  // lowest vertical gap over the terrain; steered between -0.5 and 2.5 CTL
      for (const Vec3& v : cur[k].vertices)
        gap = std::min(gap, v.z() - terrain_height(*scene.terrain, v.x(), v.y()));
      const double target = ctl * (1 + 1.5 * std::sin(2 * M_PI * s / 400.0 + 2.0 * k));
      vel[k] += 0.002 * ctl * Vec3(U(rng) - 0.5, U(rng) - 0.5, 0);
      vel[k] += 0.001 * ctl * Vec3(anchor.x() - c.x(), anchor.y() - c.y(), 0).normalized();
      vel[k].z() = std::clamp(0.05 * (target - gap), -0.01 * ctl, 0.01 * ctl);
      if (vel[k].norm() > 0.02 * ctl) vel[k] *= 0.02 * ctl / vel[k].norm();
      spin[k] += 2e-4 * Vec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5);
      if (spin[k].norm() > 1e-3) spin[k] *= 1e-3 / spin[k].norm();
      const Mat3 R = Eigen::AngleAxisd(spin[k].norm(), spin[k].normalized()).toRotationMatrix();
      for (Vec3& v : cur[k].vertices) v = c + vel[k] + R * (v - c);
    }
    const auto fast = det.detect(cur, set);
    const auto plain = det.detect_plain(cur, unpruned);
    INFO("step " << s);
    require_same(fast, plain);
    contacts += static_cast<long>(fast.size());
    if (fast.size() != last) ++changes;
    last = fast.size();
  }
  const DetectionCounters& n = det.counters();
  // Not vacuous: contacts come and go, most steps replay, and the pairs were re-recorded often.
  CHECK(contacts > steps);
  CHECK(changes > steps / 100);
  CHECK(n.replays > steps / 2);
  CHECK(n.full_searches > 5);
  WARN("skin == plain over " << steps << " steps: " << contacts << " contacts, " << n.full_searches
                             << " full searches, " << n.replays << " replays");
}

}  // namespace

TEST_CASE("Verlet skin replay == plain search along random trajectories", "[contact][detector]") {
  skin_equals_plain(3000, 4242u);
}

TEST_CASE("Verlet skin replay == plain search, the OBT held as a grid (a patch per window)", "[contact][detector]") {
  skin_equals_plain(3000, 4242u, 0);  // the same trajectories as above
}

TEST_CASE("OBT window + sweep and prune == plain search, the OBT held as a grid (a patch per window)",
          "[contact][detector]") {
  fast_equals_plain(500, 2718u, 0);
}

TEST_CASE("OBT window + sweep and prune == plain search, 500 random poses", "[contact][detector]") {
  fast_equals_plain(500, 12345u);
}

TEST_CASE("OBT window + sweep and prune == plain search, 10000 random poses", "[contact][detector][slow]") {
  fast_equals_plain(10000, 777u);
}

TEST_CASE("a cube on flat or inclined triangulated OBT gives exactly its 4 corners", "[contact][detector]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  for (double slope : {0.0, 0.3}) {
    const int nc = 8, nr = 8;
    const double dl = 0.5;
    ObtGrid g;
    g.ncols = nc;
    g.nrows = nr;
    g.cell_size = dl;
    std::vector<double> z(static_cast<size_t>(g.vertex_count()));
    for (int c = 0; c <= nc; ++c)
      for (int r = 0; r <= nr; ++r) z[g.vertex_id(c, r)] = slope * (g.vertex_x(c) + 0.5 * g.vertex_y(r));
    Scene scene;
    scene.terrain = make_terrain(nc, nr, dl, z, -3);
    Block b;
    b.shape = centred(box(1, 1, 1));
    scene.blocks.push_back(b);
    ContactDetector det(scene);
    const double ctl = det.default_ctl();
    const Vec3 n = Vec3(-slope, -0.5 * slope, 1).normalized();
    const Mat3 tilt = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), n).toRotationMatrix();
    for (int trial = 0; trial < 200; ++trial) {
      const Mat3 R = tilt * Eigen::AngleAxisd(2 * M_PI * U(rng), Vec3::UnitZ()).toRotationMatrix();
      const Vec3 c(1.2 + 1.6 * U(rng), 1.2 + 1.6 * U(rng), 0);
      const double gap = (U(rng) - 0.5) * ctl;  // along the normal
      const double zc = slope * (c.x() + 0.5 * c.y());
      const Vec3 centre = Vec3(c.x(), c.y(), zc) + (0.5 + gap) * n;
      std::vector<Polyhedron> cur = {posed(b.shape, R, centre)};
      const auto got = det.detect(cur, DetectionSettings{});
      INFO("slope " << slope << " trial " << trial);
      REQUIRE(got.size() == 4);
      for (const auto& k : got) {
        CHECK(k.type == ContactType::VertexFace);
        CHECK_FALSE(k.plane_owner_i);
        CHECK(k.block_j == kTerrain);
        CHECK(k.d0 == Approx(gap).margin(1e-9));
        CHECK((k.normal - n).norm() < 1e-9);
        CHECK(k.area == Approx(0.25).epsilon(1e-9));
      }
      CHECK(det.detect_plain(cur, DetectionSettings{}).size() == 4);
    }
    (void)ctl;
  }
}

TEST_CASE("two stacked cubes, offset: the contact polygon's corners only", "[contact][detector]") {
  Scene scene;
  Block b;
  b.shape = box(1, 1, 1);
  scene.blocks.push_back(b);
  scene.blocks.push_back(b);
  ContactDetector det(scene);
  const double ctl = det.default_ctl();
  // Upper cube shifted by (0.3, 0.4) and rotated by 0.2 rad about z, 0.2 CTL above the lower one.
  const Mat3 R = Eigen::AngleAxisd(0.2, Vec3::UnitZ()).toRotationMatrix();
  std::vector<Polyhedron> cur = {box(1, 1, 1), posed(box(1, 1, 1), R, Vec3(0.3, 0.4, 1 + 0.2 * ctl))};
  const auto got = det.detect(cur, DetectionSettings{});
  REQUIRE_FALSE(got.empty());
  for (const auto& c : got) {
    CHECK(c.block_i == 0);
    CHECK(c.block_j == 1);
    CHECK(std::abs(c.normal.z()) > 1 - 1e-9);
    CHECK(c.d0 == Approx(0.2 * ctl).margin(1e-12));
  }
  // The overlap polygon of the two squares: corners only (a convex polygon with 4-8 vertices).
  CHECK(got.size() >= 3);
  CHECK(got.size() <= 8);
  CHECK(det.detect_plain(cur, DetectionSettings{}).size() == got.size());
}

TEST_CASE("aligned stacked cubes and a cube flush with a box edge keep their corners when penetrating",
          "[contact][detector]") {
  Scene scene;
  Block b;
  b.shape = box(1, 1, 1);
  scene.blocks.push_back(b);
  b.shape = box(2, 1, 1);
  scene.blocks.push_back(b);
  ContactDetector det(scene);
  const double ctl = det.default_ctl();
  for (double gap : {0.3, 1e-4, 0.0, -1e-4, -0.3}) {
    for (double dx : {0.0, 0.4}) {  // 0: all four corners on the lower block's corners/edge; 0.4: two on its edge
      INFO("gap " << gap << " dx " << dx);
      std::vector<Polyhedron> cur = {posed(box(1, 1, 1), Mat3::Identity(), Vec3(dx, 0, 1 + gap * ctl)), box(2, 1, 1)};
      const auto got = det.detect(cur, DetectionSettings{});
      const auto plain = det.detect_plain(cur, DetectionSettings{});
      for (const auto& c : got) UNSCOPED_INFO(describe(c) << " n " << c.normal.transpose());
      REQUIRE(got.size() == 4);
      REQUIRE(plain.size() == 4);
      for (const auto& c : got) {
        INFO(describe(c));
        CHECK((c.normal - Vec3::UnitZ()).norm() < 1e-9);
        CHECK(c.d0 == Approx(gap * ctl).margin(1e-12));
      }
    }
  }
}

TEST_CASE("pruned narrow phase == unpruned on packed columns and random poses", "[contact][detector]") {
  // Column blocks packed side by side in face-face contact (as cut by cutblocks), jittered, then
  // random poses of a cube against an L-prism and a wedge: the early-outs must not change anything.
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> U(-1, 1);
  const double ctl = 0.02;
  NarrowTolerances on = NarrowTolerances::from_ctl(ctl), off = on;
  off.prune = false;
  auto compare = [&](const Polyhedron& a, const Polyhedron& b, long& n) {
    const Topology ta = build_topology(a), tb = build_topology(b);
    BlockFrame fa, fb;
    fa.prepare(a, ta);
    fb.prepare(b, tb);
    NarrowScratch scratch;
    std::vector<ContactGeometry> x, y;
    narrow_phase(fa, fb, FeatureSubset{}, on, 0, 1, scratch, x);
    narrow_phase(fa, fb, FeatureSubset{}, off, 0, 1, scratch, y);
    REQUIRE(x.size() == y.size());
    for (size_t k = 0; k < x.size(); ++k) {
      INFO(describe(x[k]) << " vs " << describe(y[k]));
      REQUIRE(same(x[k], y[k]));
    }
    n += static_cast<long>(x.size());
  };
  long n = 0;
  const Polyhedron col = box(1, 1, 2);
  for (int trial = 0; trial < 300; ++trial) {
    const double jit = trial % 3 == 0 ? 0 : 0.5 * ctl;
    const Vec3 off_ij[3] = {{1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
    Polyhedron a = col, b = col;
    for (Vec3& v : a.vertices) v += jit * Vec3(U(rng), U(rng), U(rng));
    for (Vec3& v : b.vertices) v += off_ij[trial % 3] + jit * Vec3(U(rng), U(rng), U(rng));
    compare(a, b, n);
    const Mat3 R = (Eigen::AngleAxisd(3 * U(rng), Vec3(U(rng), U(rng), U(rng) + 2).normalized())).toRotationMatrix();
    const Polyhedron c = posed(centred(box(0.5, 0.5, 0.5)), R, Vec3(0.5 + 0.6 * U(rng), 0.5 + 0.6 * U(rng), 1.26 + 0.02 * U(rng)));
    compare(c, trial % 2 ? l_prism(1) : wedge(1), n);
  }
  CHECK(n > 300);
}

