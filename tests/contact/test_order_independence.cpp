// [contact][order] The contacts found do not depend on the order of the blocks in the input or
// of the faces within a block (issue 11 point 9: paper-complex's blocks reversed once gave 769
// open contacts at step 1 instead of 773). paper-complex's scene at its first step, with blocks
// reversed, shuffled, and with the faces of every block shuffled; the ten scenes of
// contact-scenes.json likewise; and a corner over two coplanar faces under every order of the
// faces: the contacts, mapped back through the permutation, are the same, bit for bit.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "contact/detector.h"
#include "io/blk.h"
#include "io/run_control.h"
#include "sim/contacts.h"
#include "../sample_pipeline.h"
#include "../sim_fixtures.h"

using namespace dda;
namespace fs = std::filesystem;

namespace {


/// A renumbering of the input: block k of the permuted scene is block block_of[k] of the
/// original; face f of original block b's shape moves to place f' with face_of[b][f'] = f.
struct Permutation {
  std::vector<int> block_of;
  std::vector<std::vector<int>> face_of;
};

Scene permuted(const Scene& s, const Permutation& p) {
  Scene t = s;
  for (size_t k = 0; k < p.block_of.size(); ++k) {
    const Block& from = s.blocks[p.block_of[k]];
    Block b = from;
    for (size_t f = 0; f < b.shape.faces.size(); ++f) b.shape.faces[f] = from.shape.faces[p.face_of[p.block_of[k]][f]];
    t.blocks[k] = b;
  }
  return t;
}

Permutation identity(const Scene& s) {
  Permutation p;
  p.block_of.resize(s.blocks.size());
  std::iota(p.block_of.begin(), p.block_of.end(), 0);
  for (const Block& b : s.blocks) {
    p.face_of.emplace_back(b.shape.faces.size());
    std::iota(p.face_of.back().begin(), p.face_of.back().end(), 0);
  }
  return p;
}

/// The contacts of the permuted scene in the original numbering (block_i < block_j, the terrain
/// last), V-F faces by their coplanar cluster in the original (the contact names the cluster's
/// lowest face id, note 4.1 step 3, which follows the numbering), sorted.
std::vector<ContactGeometry> in_original_numbering(std::vector<ContactGeometry> cs, const Permutation& p,
                                                   const ContactDetector& original) {
  for (ContactGeometry& c : cs) {
    const int bi = p.block_of[c.block_i];
    const int bj = c.block_j == kTerrain ? kTerrain : p.block_of[c.block_j];
    auto face = [&](Feature& f, int old_block) {
      if (!f.is_face) return;
      if (old_block != kTerrain) f.a = p.face_of[old_block][f.a];
      f.a = original.face_cluster(old_block, f.a);
    };
    face(c.feature_i, bi);
    face(c.feature_j, bj);
    c.block_i = bi;
    c.block_j = bj;
    if (bj != kTerrain && bi > bj) {
      std::swap(c.block_i, c.block_j);
      std::swap(c.feature_i, c.feature_j);
      std::swap(c.point_i, c.point_j);
      c.normal = -c.normal;
      if (c.type != ContactType::EdgeEdge) c.plane_owner_i = !c.plane_owner_i;
    }
  }
  auto key = [](const ContactGeometry& g) {
    return std::make_tuple(g.block_i, g.block_j == kTerrain ? 1 << 30 : g.block_j, static_cast<int>(g.type),
                           g.plane_owner_i, g.feature_i.a, g.feature_i.b, g.feature_i.is_face, g.feature_j.a,
                           g.feature_j.b, g.feature_j.is_face);
  };
  std::sort(cs.begin(), cs.end(), [&](const ContactGeometry& a, const ContactGeometry& b) { return key(a) < key(b); });
  return cs;
}

std::string text(const ContactGeometry& c) {
  std::ostringstream o;
  auto f = [](const Feature& x) {
    return x.is_face ? "f" + std::to_string(x.a) : x.b >= 0 ? "e" + std::to_string(x.a) + "-" + std::to_string(x.b)
                                                            : "v" + std::to_string(x.a);
  };
  o << "type " << static_cast<int>(c.type) << " " << c.block_i << ":" << f(c.feature_i) << " " << c.block_j << ":"
    << f(c.feature_j) << " owner " << (c.plane_owner_i ? "i" : "j") << " d0 " << c.d0;
  return o.str();
}

bool identical(const ContactGeometry& a, const ContactGeometry& b) {
  return a.type == b.type && a.block_i == b.block_i && a.block_j == b.block_j && a.plane_owner_i == b.plane_owner_i &&
         a.feature_i == b.feature_i && a.feature_j == b.feature_j && a.point_i == b.point_i && a.point_j == b.point_j &&
         a.normal == b.normal && a.d0 == b.d0 && a.area == b.area && a.doubtful == b.doubtful;
}

}  // namespace

TEST_CASE("paper-complex: the contacts at step 1 do not depend on the order of blocks or faces",
          "[contact][order]") {
  const std::string site = "paper-complex";
  const Scene scene = read_blk(test::sample_blk(site, "order-independence/" + site).string());
  const RunControl rc = read_run_control(std::string(DDA_SOURCE_DIR) + "/samples/" + site + "/run.ctl");
  DetectionSettings set;
  set.block_ctl = block_tolerances(scene, rc);
  set.ctl = *std::max_element(set.block_ctl.begin(), set.block_ctl.end());
  set.skin_ratio = 0.5;  // as the simulation's finder (sim/contacts.cpp); the first call searches in full
  const ContactDetector original(scene);
  std::vector<Polyhedron> shapes;
  for (const Block& b : scene.blocks) shapes.push_back(b.shape);
  DetectionCache cache;
  const std::vector<ContactGeometry> reference =
      in_original_numbering(original.detect(shapes, set, cache), identity(scene), original);
  REQUIRE(reference.size() > 500);
  long between_blocks = 0;
  for (const ContactGeometry& c : reference) between_blocks += c.block_j != kTerrain;
  CHECK(between_blocks > 100);  // not vacuous: the stacked mass has many block-block contacts

  std::mt19937 rng(2024);
  struct Case {
    const char* name;
    Permutation p;
  };
  std::vector<Case> cases;
  Permutation reversed = identity(scene);
  std::reverse(reversed.block_of.begin(), reversed.block_of.end());
  cases.push_back({"blocks reversed", reversed});
  Permutation shuffled = identity(scene);
  std::shuffle(shuffled.block_of.begin(), shuffled.block_of.end(), rng);
  cases.push_back({"blocks shuffled", shuffled});
  Permutation faces = identity(scene);
  for (auto& f : faces.face_of) std::shuffle(f.begin(), f.end(), rng);
  cases.push_back({"faces of every block shuffled", faces});
  Permutation both = faces;
  both.block_of = shuffled.block_of;
  cases.push_back({"blocks and faces shuffled", both});

  for (const Case& c : cases) {
    INFO(c.name);
    const Scene s = permuted(scene, c.p);
    const ContactDetector det(s);
    std::vector<Polyhedron> cur;
    for (const Block& b : s.blocks) cur.push_back(b.shape);
    DetectionCache pc;
    const std::vector<ContactGeometry> raw = det.detect(cur, set, pc);
    // Emitted in the canonical order: by block pair, type, plane owner and feature ids.
    CHECK(std::is_sorted(raw.begin(), raw.end(), [](const ContactGeometry& a, const ContactGeometry& b) {
      auto k = [](const ContactGeometry& g) {
        return std::make_tuple(g.block_i, g.block_j == kTerrain ? 1 << 30 : g.block_j, static_cast<int>(g.type),
                               g.plane_owner_i, g.feature_i.a, g.feature_i.b, g.feature_i.is_face, g.feature_j.a,
                               g.feature_j.b, g.feature_j.is_face);
      };
      return k(a) < k(b);
    }));
    const std::vector<ContactGeometry> got = in_original_numbering(raw, c.p, original);
    REQUIRE(got.size() == reference.size());
    for (size_t k = 0; k < got.size(); ++k) {
      INFO("got " << text(got[k]) << " | reference " << text(reference[k]));
      REQUIRE(identical(got[k], reference[k]));
    }
  }
}

namespace {

std::string scenes_path() { return std::string(DDA_SOURCE_DIR) + "/tests/data/contact-scenes.json"; }

Polyhedron scene_poly(const nlohmann::json& j) {
  Polyhedron p;
  for (const auto& v : j.at("vertices")) p.vertices.emplace_back(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  for (const auto& f : j.at("faces")) p.faces.push_back(f.get<std::vector<int>>());
  return p;
}

}  // namespace

TEST_CASE("contact scenes: the same contacts with the two blocks in either order and their faces shuffled",
          "[contact][order]") {
  // The scenes are full of ties (a cube flat on faces cut into triangles, stacked aligned blocks,
  // parallel edges): the canonical roles, orders and tie-breaks decide them alike.
  std::ifstream in(scenes_path());
  REQUIRE(in.good());
  const nlohmann::json doc = nlohmann::json::parse(in);
  std::mt19937 rng(7);
  for (const auto& sc : doc.at("scenes")) {
    const std::string name = sc.at("name");
    INFO(name);
    Scene scene;
    for (const char* k : {"block_i", "block_j"}) {
      Block b;
      b.name = k;
      b.shape = scene_poly(sc.at(k));
      scene.blocks.push_back(b);
    }
    DetectionSettings set;
    set.ctl = sc.at("CTL").get<double>();
    const ContactDetector original(scene);
    DetectionCache cache;
    const std::vector<ContactGeometry> reference = in_original_numbering(
        original.detect({scene.blocks[0].shape, scene.blocks[1].shape}, set, cache), identity(scene), original);
    CHECK_FALSE(reference.empty());
    for (int trial = 0; trial < 20; ++trial) {
      Permutation p = identity(scene);
      if (trial % 2) std::reverse(p.block_of.begin(), p.block_of.end());
      if (trial > 1)
        for (auto& f : p.face_of) std::shuffle(f.begin(), f.end(), rng);
      const Scene s = permuted(scene, p);
      const ContactDetector det(s);
      DetectionCache c;
      const std::vector<ContactGeometry> got =
          in_original_numbering(det.detect({s.blocks[0].shape, s.blocks[1].shape}, set, c), p, original);
      INFO("trial " << trial);
      REQUIRE(got.size() == reference.size());
      for (size_t k = 0; k < got.size(); ++k) {
        INFO("got " << text(got[k]) << " | reference " << text(reference[k]));
        REQUIRE(identical(got[k], reference[k]));
      }
    }
  }
}

TEST_CASE("a corner over the edge between two coplanar faces: the same V-F whatever the face order",
          "[contact][order]") {
  // The top of block 1 is one tilted plane cut into two triangles along a diagonal (a coplanar
  // cluster: their rounded planes differ in the last bits). A cube corner just above the middle
  // of the diagonal has its foot in both triangles: one V-F, named by the lower face id, with the
  // geometry of one triangle chosen by its vertices, not by which was visited first.
  auto z = [](double x, double y) { return 0.1 + 0.3 * x + 0.2 * y; };
  Polyhedron slab;
  slab.vertices = {{0, 0, -1}, {1.3, 0, -1}, {1.3, 1.1, -1}, {0, 1.1, -1},
                   {0, 0, z(0, 0)}, {1.3, 0, z(1.3, 0)}, {1.3, 1.1, z(1.3, 1.1)}, {0, 1.1, z(0, 1.1)}};
  slab.faces = {{0, 3, 2, 1}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  const double ctl = 0.02;
  const Vec3 n = Vec3(-0.3, -0.2, 1).normalized();
  const Vec3 mid = 0.5 * (slab.vertices[4] + slab.vertices[6]);
  const Mat3 R = Eigen::Quaterniond::FromTwoVectors(Vec3(1, 1, 1).normalized(), n).toRotationMatrix();
  const Polyhedron cube = testing::transformed(testing::box(Vec3::Zero(), Vec3::Constant(0.5)), R, mid + 0.3 * ctl * n);
  Scene scene;
  for (const Polyhedron* p : std::vector<const Polyhedron*>{&cube, &slab}) {
    Block b;
    b.shape = *p;
    scene.blocks.push_back(b);
  }
  DetectionSettings set;
  set.ctl = ctl;
  const ContactDetector original(scene);
  REQUIRE(original.face_cluster(1, 1) == original.face_cluster(1, 2));  // the two triangles: one cluster
  DetectionCache cache;
  const std::vector<ContactGeometry> reference =
      in_original_numbering(original.detect({cube, slab}, set, cache), identity(scene), original);
  REQUIRE(reference.size() == 1);
  CHECK(reference[0].type == ContactType::VertexFace);
  CHECK(reference[0].d0 == Approx(0.3 * ctl).margin(1e-12));
  std::vector<int> order(slab.faces.size());
  std::iota(order.begin(), order.end(), 0);
  int perms = 0;
  do {
    Permutation p = identity(scene);
    p.face_of[1] = order;
    for (bool reversed : {false, true}) {
      Permutation q = p;
      if (reversed) std::reverse(q.block_of.begin(), q.block_of.end());
      const Scene s = permuted(scene, q);
      const ContactDetector det(s);
      DetectionCache c;
      const std::vector<ContactGeometry> got =
          in_original_numbering(det.detect({s.blocks[0].shape, s.blocks[1].shape}, set, c), q, original);
      REQUIRE(got.size() == 1);
      INFO("got " << text(got[0]) << " | reference " << text(reference[0]));
      REQUIRE(identical(got[0], reference[0]));
    }
    ++perms;
  } while (std::next_permutation(order.begin(), order.end()) && perms < 720);
  CHECK(perms == 720);
}
