// The ten narrow-phase scenes of contact-scenes.json (contact-detection.md section 9).
#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "contact/entrance_planes.h"
#include "contact/narrow_phase.h"

using namespace dda;
using nlohmann::json;

namespace {

std::string scenes_path() {
  const std::string copy = std::string(DDA_SOURCE_DIR) + "/tests/data/contact-scenes.json";
  if (std::ifstream(copy)) return copy;
  const std::string shared = std::string(DDA_SOURCE_DIR) + "/../shared/design/contact-scenes.json";
  if (std::ifstream(shared)) return shared;
  return "";
}

Polyhedron poly(const json& j) {
  Polyhedron p;
  for (const auto& v : j.at("vertices")) p.vertices.emplace_back(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  for (const auto& f : j.at("faces")) p.faces.push_back(f.get<std::vector<int>>());
  return p;
}

std::string feat(const Feature& f) {
  if (f.is_face) return "f" + std::to_string(f.a);
  if (f.b >= 0) return "e" + std::to_string(f.a) + "-" + std::to_string(f.b);
  return "v" + std::to_string(f.a);
}

std::string type_name(ContactType t) {
  switch (t) {
    case ContactType::VertexFace: return "V-F";
    case ContactType::EdgeEdge: return "E-E";
    case ContactType::VertexEdge: return "V-E";
    case ContactType::VertexVertex: return "V-V";
  }
  return "?";
}

std::string key(const ContactGeometry& c) {
  return type_name(c.type) + " " + feat(c.feature_i) + " " + feat(c.feature_j) + " " + (c.plane_owner_i ? "i" : "j");
}
std::string key(const json& e) {
  return e.at("type").get<std::string>() + " " + e.at("feat_i").get<std::string>() + " " +
         e.at("feat_j").get<std::string>() + " " + e.at("plane_owner").get<std::string>();
}

Vec3 vec(const json& v) { return Vec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>()); }

}  // namespace

TEST_CASE("narrow phase reproduces every scene of contact-scenes.json", "[contact][scenes]") {
  const std::string path = scenes_path();
  if (path.empty()) {
    WARN("contact-scenes.json not found; scene test skipped");
    return;
  }
  std::ifstream in(path);
  const json doc = json::parse(in);
  REQUIRE(doc.at("scenes").size() == 10);
  for (const auto& sc : doc.at("scenes")) {
    const std::string name = sc.at("name");
    SECTION(name) {
      const double ctl = sc.at("CTL");
      const Polyhedron bi = poly(sc.at("block_i")), bj = poly(sc.at("block_j"));
      const std::vector<ContactGeometry> got = narrow_phase(bi, bj, ctl);
      std::vector<std::string> gk, ek;
      for (const auto& c : got) gk.push_back(key(c));
      for (const auto& e : sc.at("expected")) ek.push_back(key(e));
      std::sort(gk.begin(), gk.end());
      std::sort(ek.begin(), ek.end());
      INFO(name);
      REQUIRE(gk == ek);
      std::map<std::string, const ContactGeometry*> by_key;
      for (const auto& c : got) by_key[key(c)] = &c;
      for (const auto& e : sc.at("expected")) {
        const ContactGeometry& c = *by_key.at(key(e));
        INFO(key(e));
        CHECK(c.d0 == Approx(e.at("d0").get<double>()).margin(1e-9 * ctl));
        CHECK((c.normal - vec(e.at("n_ji"))).norm() < 1e-9);
        CHECK(c.normal.dot(c.point_i - c.point_j) == Approx(c.d0).margin(1e-12));
        CHECK(c.block_i == 0);
        CHECK(c.block_j == 1);
        if (e.contains("candidates")) {
          // Every listed entrance-plane candidate exists with the same d and admissibility.
          const std::vector<PlaneCandidate> pc = plane_candidates(bi, bj, c, ctl);
          for (const auto& x : e.at("candidates")) {
            INFO(x.at("plane").get<std::string>());
            const Vec3 n = vec(x.at("n_ji"));
            const double d = x.at("d");
            const bool adm = x.at("admissible");
            bool found = false;
            for (const auto& p : pc)
              if ((p.normal - n).norm() < 1e-9 && std::abs(p.d - d) < 1e-9 * ctl) found = found || p.admissible == adm;
            CHECK(found);
          }
        }
      }
    }
  }
}

TEST_CASE("scenes with blocks i and j exchanged give the mirrored contacts", "[contact][scenes]") {
  const std::string path = scenes_path();
  if (path.empty()) {
    WARN("contact-scenes.json not found; scene test skipped");
    return;
  }
  std::ifstream in(path);
  const json doc = json::parse(in);
  for (const auto& sc : doc.at("scenes")) {
    const std::string name = sc.at("name");
    INFO(name);
    const double ctl = sc.at("CTL");
    const Polyhedron bi = poly(sc.at("block_i")), bj = poly(sc.at("block_j"));
    const std::vector<ContactGeometry> got = narrow_phase(bj, bi, ctl);  // swapped
    std::vector<std::string> gk, ek;
    for (const auto& c : got) {
      // Mirror back: features swap, plane owner flips, normal flips, d0 unchanged.
      ContactGeometry m = c;
      std::swap(m.feature_i, m.feature_j);
      m.plane_owner_i = !c.plane_owner_i;
      m.normal = -c.normal;
      if (m.type == ContactType::EdgeEdge) m.plane_owner_i = false;  // E-E: the plane is always edge 2's
      gk.push_back(key(m));
      bool matched = false;
      for (const auto& e : sc.at("expected")) {
        const std::string ke = key(e);
        const std::string km = key(m);
        // E-E: the swapped run owns the plane through i's edge, so compare features only.
        const bool same_key = m.type == ContactType::EdgeEdge ? ke.substr(0, ke.size() - 1) == km.substr(0, km.size() - 1)
                                                               : ke == km;
        if (!same_key) continue;
        matched = true;
        CHECK(c.d0 == Approx(e.at("d0").get<double>()).margin(1e-9 * ctl));
        CHECK((m.normal - vec(e.at("n_ji"))).norm() < 1e-9);
      }
      CHECK(matched);
    }
    for (const auto& e : sc.at("expected")) ek.push_back(key(e));
    CHECK(gk.size() == ek.size());
  }
}
