// Fast detection (sweep and prune + the OBT cell window of paper eq. 6-9 with the per-cell max-z
// early exit) against the plain global search on the REAL Maunga Whau DEM (samples/maunga-whau,
// 87 x 61 pixels of 10 m -> 86 x 60 cells, 10,320 top triangles): random poses of four blocks
// (a slab, a hexagonal prism, a concave C-shaped prism, an irregular tetrahedron) touching, near and
// far from the terrain, clustered so that they also touch each other, plus poses at the OBT's
// outline (clipping of eq. 7, side-wall faces) and with vertices exactly on grid lines.
// Both searches must return the same contacts feature for feature.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "contact/detector.h"
#include "io/raster.h"
#include "terrain/obt_from_dem.h"

using namespace dda;

namespace {

Polyhedron extrude(const std::vector<std::pair<double, double>>& ccw, double h) {
  Polyhedron p;
  const int n = static_cast<int>(ccw.size());
  for (int z = 0; z < 2; ++z)
    for (const auto& c : ccw) p.vertices.emplace_back(c.first, c.second, z * h);
  std::vector<int> bottom, top;
  for (int k = n - 1; k >= 0; --k) bottom.push_back(k);
  for (int k = 0; k < n; ++k) top.push_back(n + k);
  p.faces = {bottom, top};
  for (int k = 0; k < n; ++k) p.faces.push_back({k, (k + 1) % n, n + (k + 1) % n, n + k});
  return p;
}

Polyhedron tetrahedron(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  Polyhedron p;
  p.vertices = {a, b, c, d};
  const Vec3 g = 0.25 * (a + b + c + d);
  for (std::vector<int> f : {std::vector<int>{0, 1, 2}, {0, 3, 1}, {1, 3, 2}, {0, 2, 3}}) {
    const Vec3 n = (p.vertices[f[1]] - p.vertices[f[0]]).cross(p.vertices[f[2]] - p.vertices[f[0]]);
    if (n.dot(p.vertices[f[0]] - g) < 0) std::swap(f[1], f[2]);
    p.faces.push_back(f);
  }
  return p;
}

Polyhedron about_centroid(Polyhedron p) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& v : p.vertices) c += v;
  c /= static_cast<double>(p.vertices.size());
  for (Vec3& v : p.vertices) v -= c;
  return p;
}

std::vector<Polyhedron> test_shapes() {
  std::vector<Polyhedron> s;
  s.push_back(about_centroid(extrude({{0, 0}, {12, 0}, {12, 5}, {0, 5}}, 3)));  // slab
  std::vector<std::pair<double, double>> hex;
  for (int k = 0; k < 6; ++k) hex.emplace_back(4 * std::cos(k * M_PI / 3), 4 * std::sin(k * M_PI / 3));
  s.push_back(about_centroid(extrude(hex, 3)));  // hexagonal prism
  s.push_back(about_centroid(
      extrude({{0, 0}, {7, 0}, {7, 2}, {2.5, 2}, {2.5, 4}, {7, 4}, {7, 6}, {0, 6}}, 4)));  // concave C
  s.push_back(about_centroid(tetrahedron({0, 0, 0}, {7, 1, 0}, {2, 6, 0.5}, {2.5, 2, 5})));  // irregular
  return s;
}

/// The real DEM's terrain, read once.
const Terrain& real_terrain() {
  static const Terrain t = [] {
    const Raster ras = read_raster(std::string(DDA_SOURCE_DIR) + "/samples/maunga-whau/dem.asc", {});
    return obt_from_raster(ras, {}).terrain;
  }();
  return t;
}

/// Height of the OBT's top triangles at (x, y), clamped to the grid.
double top_z(const Terrain& t, double x, double y) {
  const ObtGrid& g = t.grid;
  const double s = std::clamp((x - g.x0) / g.cell_size, 0.0, static_cast<double>(g.ncols));
  const double r = std::clamp((y - g.y0) / g.cell_size, 0.0, static_cast<double>(g.nrows));
  const int c = std::min(static_cast<int>(s), g.ncols - 1), w = std::min(static_cast<int>(r), g.nrows - 1);
  const double u = s - c, v = r - w;
  const double a = t.z[g.vertex_id(c, w)], b = t.z[g.vertex_id(c + 1, w)];
  const double cc = t.z[g.vertex_id(c + 1, w + 1)], d = t.z[g.vertex_id(c, w + 1)];
  return u >= v ? a + u * (b - a) + v * (cc - b) : a + v * (d - a) + u * (cc - d);
}

std::string feat(const Feature& f) {
  return (f.is_face ? "f" : (f.b >= 0 ? "e" : "v")) + std::to_string(f.a) + (f.b >= 0 ? "-" + std::to_string(f.b) : "");
}
std::string text(const ContactGeometry& c) {
  return std::to_string(c.block_i) + "/" + std::to_string(c.block_j) + " t" + std::to_string(static_cast<int>(c.type)) +
         " " + feat(c.feature_i) + " " + feat(c.feature_j) + (c.plane_owner_i ? " owner i" : " owner j") +
         " d0=" + std::to_string(c.d0);
}

bool identical(const ContactGeometry& a, const ContactGeometry& b) {
  auto close = [](const Vec3& x, const Vec3& y, double tol) { return (x - y).norm() <= tol; };
  return a.type == b.type && a.block_i == b.block_i && a.block_j == b.block_j && a.plane_owner_i == b.plane_owner_i &&
         a.feature_i == b.feature_i && a.feature_j == b.feature_j && std::abs(a.d0 - b.d0) <= 1e-12 &&
         close(a.normal, b.normal, 1e-12) && close(a.point_i, b.point_i, 1e-9) && close(a.point_j, b.point_j, 1e-9) &&
         std::abs(a.area - b.area) <= 1e-9 * (1 + std::abs(b.area));
}

struct Tally {
  long contacts = 0, terrain = 0, pairs = 0, walls = 0, types[4] = {0, 0, 0, 0};
  long empty_poses = 0;
};

Mat3 any_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n01;
  Eigen::Quaterniond q(n01(rng), n01(rng), n01(rng), n01(rng));
  return q.normalized().toRotationMatrix();
}

/// `whole`: the detector's whole-OBT threshold (0: the OBT held as a grid, a patch per window).
void compare_on_real_dem(int poses, unsigned seed, long long whole = kWholeTerrainMaxTriangles) {
  const Terrain& T = real_terrain();
  const ObtGrid& g = T.grid;
  REQUIRE(g.ncols == 86);
  REQUIRE(g.nrows == 60);
  REQUIRE(g.cell_size == 10.0);
  const std::vector<Polyhedron> shapes = test_shapes();
  Scene scene;
  scene.terrain = T;
  for (size_t k = 0; k < shapes.size(); ++k) {
    REQUIRE_FALSE(find_defect(shapes[k]).has_value());
    Block b;
    b.name = "s" + std::to_string(k);
    b.shape = shapes[k];
    scene.blocks.push_back(b);
  }
  ContactDetector det(scene, whole);
  const double ctl = det.default_ctl();
  REQUIRE(ctl > 0.05);
  REQUIRE(ctl < 0.5);
  const int first_wall = g.start_fid + g.triangle_count();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  const DetectionSettings settings;
  Tally tally;
  for (int pose = 0; pose < poses; ++pose) {
    const double kind = U(rng);
    std::vector<Polyhedron> cur;
    if (kind < 0.7) {
      // Clustered over the interior: each block touching, near or far from the terrain.
      const Vec3 anchor(g.x0 + 15 + U(rng) * (g.ncols * g.cell_size - 30), g.y0 + 15 + U(rng) * (g.nrows * g.cell_size - 30), 0);
      for (const Polyhedron& s : shapes) {
        const Mat3 R = U(rng) < 0.4 ? Mat3(Eigen::AngleAxisd(2 * M_PI * U(rng), Vec3::UnitZ()).toRotationMatrix()) : any_rotation(rng);
        Polyhedron p = s;
        const Vec3 t = anchor + Vec3((U(rng) - 0.5) * 14, (U(rng) - 0.5) * 14, 0);
        for (Vec3& v : p.vertices) v = R * v + t;
        if (U(rng) < 0.15) {  // put the lowest vertex exactly on a grid line (cell-window boundary)
          int lo = 0;
          for (int k = 1; k < static_cast<int>(p.vertices.size()); ++k)
            if (p.vertices[k].z() < p.vertices[lo].z()) lo = k;
          const double gx = g.x0 + std::round((p.vertices[lo].x() - g.x0) / g.cell_size) * g.cell_size;
          const double dx = gx - p.vertices[lo].x();
          for (Vec3& v : p.vertices) v.x() += dx;
        }
        double gap = 1e300;
        for (const Vec3& v : p.vertices) gap = std::min(gap, v.z() - top_z(T, v.x(), v.y()));
        const double m = U(rng);
        const double target = m < 0.55 ? (U(rng) * 2.5 - 1.0) * ctl : (m < 0.85 ? (1 + 2 * U(rng)) * ctl : 0.5 + 20 * U(rng));
        for (Vec3& v : p.vertices) v.z() += target - gap;
        cur.push_back(p);
      }
    } else {
      // At the outline: blocks against a side wall (slightly in, touching or just off it), below the
      // top edge, or straddling the edge above the terrain.
      for (const Polyhedron& s : shapes) {
        Polyhedron p = s;
        const Mat3 R = Eigen::AngleAxisd(2 * M_PI * U(rng), Vec3::UnitZ()).toRotationMatrix();
        for (Vec3& v : p.vertices) v = R * v;
        const int side = static_cast<int>(U(rng) * 4) % 4;  // 0 west, 1 east, 2 south, 3 north
        const int axis = side < 2 ? 0 : 1;
        const double wall = side == 0 ? g.x0 : side == 1 ? g.x1() : side == 2 ? g.y0 : g.y1();
        const double other_lo = axis == 0 ? g.y0 : g.x0, other_hi = axis == 0 ? g.y1() : g.x1();
        const double along = other_lo + 10 + U(rng) * (other_hi - other_lo - 20);
        double ext_lo = 1e300, ext_hi = -1e300;
        for (const Vec3& v : p.vertices) ext_lo = std::min(ext_lo, v[axis]), ext_hi = std::max(ext_hi, v[axis]);
        const double off = U(rng) < 0.7 ? (U(rng) * 2.5 - 1.0) * ctl : -0.5 * (ext_hi - ext_lo);  // off the wall / straddling
        // Outside the wall by `off` (negative: inside).
        const double shift = (side == 0 || side == 2) ? wall - off - ext_hi : wall + off - ext_lo;
        for (Vec3& v : p.vertices) {
          v[axis] += shift;
          v[1 - axis] += along;
        }
        double zlo = 1e300, zhi = -1e300, edge_min = 1e300;
        for (const Vec3& v : p.vertices) {
          zlo = std::min(zlo, v.z());
          zhi = std::max(zhi, v.z());
          const double ex = axis == 0 ? wall : v.x(), ey = axis == 0 ? v.y() : wall;
          edge_min = std::min(edge_min, top_z(T, ex, ey));
        }
        double dz;
        if (off > 0 && U(rng) < 0.8) dz = T.base_z + 0.5 + U(rng) * std::max(0.0, edge_min - T.base_z - 1 - (zhi - zlo)) - zlo;
        else {
          double gap = 1e300;
          for (const Vec3& v : p.vertices) gap = std::min(gap, v.z() - top_z(T, v.x(), v.y()));
          dz = (U(rng) * 3 - 1) * ctl - gap;
        }
        for (Vec3& v : p.vertices) v.z() += dz;
        cur.push_back(p);
      }
    }
    const std::vector<ContactGeometry> fast = det.detect(cur, settings);
    const std::vector<ContactGeometry> plain = det.detect_plain(cur, settings);
    INFO("pose " << pose << (kind < 0.7 ? " (interior)" : " (outline)"));
    REQUIRE(fast.size() == plain.size());
    for (size_t k = 0; k < fast.size(); ++k) {
      INFO("fast " << text(fast[k]) << " | plain " << text(plain[k]));
      REQUIRE(identical(fast[k], plain[k]));
    }
    if (fast.empty()) ++tally.empty_poses;
    for (const ContactGeometry& c : fast) {
      ++tally.contacts;
      ++tally.types[static_cast<int>(c.type)];
      if (c.block_j != kTerrain) {
        ++tally.pairs;
        continue;
      }
      ++tally.terrain;
      if (c.feature_j.is_face && c.feature_j.a >= first_wall) ++tally.walls;  // a block vertex on a side wall
    }
  }
  // Not vacuous: many terrain contacts, some block pairs, side walls, all but the rare V-V type.
  CHECK(tally.terrain > poses);
  CHECK(tally.pairs > 0);
  CHECK(tally.walls > 0);
  for (int t = 0; t < 3; ++t) CHECK(tally.types[t] > 0);
  CHECK(tally.empty_poses < poses / 4);
  WARN("real DEM: fast == plain over " << poses << " poses, " << tally.contacts << " contacts (" << tally.terrain
                                       << " terrain, " << tally.walls << " on side walls, " << tally.pairs
                                       << " block pairs; V-F " << tally.types[0] << ", E-E " << tally.types[1]
                                       << ", V-E " << tally.types[2] << ", V-V " << tally.types[3] << ")");
}

}  // namespace

TEST_CASE("real DEM: OBT window == plain search, 300 random poses", "[contact][detect]") {
  compare_on_real_dem(300, 4242u);
}

TEST_CASE("real DEM: OBT window == plain search, the OBT held as a grid, 300 random poses", "[contact][detect]") {
  compare_on_real_dem(300, 4343u, 0);
}

TEST_CASE("real DEM: OBT window == plain search, 10000 random poses", "[contact][detect][slow]") {
  compare_on_real_dem(10000, 9001u);
}
