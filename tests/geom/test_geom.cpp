// Simplex integration (formulation section 2, reference values [S2]) and find_defect.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "geom/polyhedron.h"
#include "model/obt_block.h"

using namespace dda;

namespace {

// A right prism over a counter-clockwise (seen from above) polygon, z in [z0, z1].
Polyhedron prism(const std::vector<Eigen::Vector2d>& poly, double z0, double z1) {
  Polyhedron p;
  const int n = static_cast<int>(poly.size());
  for (const auto& q : poly) p.vertices.emplace_back(q.x(), q.y(), z0);
  for (const auto& q : poly) p.vertices.emplace_back(q.x(), q.y(), z1);
  std::vector<int> bottom, top;
  for (int i = n - 1; i >= 0; --i) bottom.push_back(i);
  for (int i = 0; i < n; ++i) top.push_back(n + i);
  p.faces.push_back(bottom);
  p.faces.push_back(top);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    p.faces.push_back({i, j, n + j, n + i});
  }
  return p;
}

Polyhedron box(const Vec3& lo, const Vec3& hi) {
  return prism({{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}}, lo.z(), hi.z());
}

Polyhedron unit_cube() { return box(Vec3(0, 0, 0), Vec3(1, 1, 1)); }

// L = [0,2]x[0,1] u [0,1]x[1,2], z in [0,1]: top and bottom faces are non-convex hexagons.
Polyhedron l_prism() { return prism({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 0, 1); }

Polyhedron unit_tetra() {
  Polyhedron p;
  p.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  p.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return p;
}

// Two polyhedra in one (vertex indices of b shifted).
Polyhedron merge(const Polyhedron& a, const Polyhedron& b) {
  Polyhedron p = a;
  const int off = static_cast<int>(a.vertices.size());
  p.vertices.insert(p.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto f : b.faces) {
    for (int& v : f) v += off;
    p.faces.push_back(f);
  }
  return p;
}

void check_close(double got, double want, double rel = 1e-12) {
  CHECK(got == Approx(want).epsilon(rel).margin(rel));
}

void check_mat(const Mat3& got, const Mat3& want, double rel = 1e-12) {
  const double scale = std::max(1.0, want.cwiseAbs().maxCoeff());
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      INFO("element " << i << "," << j);
      CHECK(got(i, j) == Approx(want(i, j)).epsilon(rel).margin(rel * scale));
    }
}

std::string defect(const Polyhedron& p) { return find_defect(p).value_or("(valid)"); }

}  // namespace

TEST_CASE("simplex integration: unit cube has V 1, centroid (1/2,1/2,1/2), S = I/12", "[geom]") {
  const MassProperties mp = mass_properties(unit_cube());
  check_close(mp.volume, 1);
  for (int i = 0; i < 3; ++i) check_close(mp.centroid[i], 0.5);
  check_mat(mp.second_moments, Mat3::Identity() / 12.0);
}

TEST_CASE("simplex integration: box 2x3x4 at [1,3]x[-1,2]x[0.5,4.5] has V 24, centroid (2,0.5,2.5), "
          "S diag(8,18,32)", "[geom]") {
  const MassProperties mp = mass_properties(box(Vec3(1, -1, 0.5), Vec3(3, 2, 4.5)));
  check_close(mp.volume, 24);
  check_close(mp.centroid.x(), 2);
  check_close(mp.centroid.y(), 0.5);
  check_close(mp.centroid.z(), 2.5);
  check_mat(mp.second_moments, Vec3(8, 18, 32).asDiagonal().toDenseMatrix());
}

TEST_CASE("simplex integration: unit tetrahedron has V 1/6, centroid 1/4, S_ii 1/160, S_ij -1/480",
          "[geom]") {
  const MassProperties mp = mass_properties(unit_tetra());
  check_close(mp.volume, 1.0 / 6);
  for (int i = 0; i < 3; ++i) check_close(mp.centroid[i], 0.25);
  Mat3 S = Mat3::Constant(-1.0 / 480);
  S.diagonal().setConstant(1.0 / 160);
  check_mat(mp.second_moments, S);
}

TEST_CASE("simplex integration: concave L-prism has V 3, centroid (5/6,5/6,1/2), S_xx=S_yy=11/12, "
          "S_zz=1/4, S_xy=-1/3", "[geom]") {
  const MassProperties mp = mass_properties(l_prism());
  check_close(mp.volume, 3);
  check_close(mp.centroid.x(), 5.0 / 6);
  check_close(mp.centroid.y(), 5.0 / 6);
  check_close(mp.centroid.z(), 0.5);
  Mat3 S;
  S << 11.0 / 12, -1.0 / 3, 0, -1.0 / 3, 11.0 / 12, 0, 0, 0, 0.25;
  check_mat(mp.second_moments, S);
}

TEST_CASE("simplex integration: L-prism fanned from another first vertex gives the same result "
          "(non-convex faces)", "[geom]") {
  Polyhedron p = l_prism();
  for (auto& f : p.faces) std::rotate(f.begin(), f.begin() + 1, f.end());
  const MassProperties mp = mass_properties(p);
  check_close(mp.volume, 3);
  check_close(mp.centroid.x(), 5.0 / 6);
  check_close(mp.second_moments(0, 1), -1.0 / 3);
}

TEST_CASE("simplex integration after a rigid motion with a >= 100 m translation: V unchanged, "
          "centroid -> Q c + t, S -> Q S Q^T", "[geom]") {
  const Mat3 Q = Eigen::AngleAxisd(1.0, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 t(1234.5, -678.25, 345.0);
  for (const Polyhedron& p0 : {l_prism(), unit_tetra(), box(Vec3(1, -1, 0.5), Vec3(3, 2, 4.5))}) {
    Polyhedron p = p0;
    for (Vec3& v : p.vertices) v = Q * v + t;
    const MassProperties a = mass_properties(p0), b = mass_properties(p);
    // Map-sized coordinates lose a few digits: compare against 1e-12 of the translation scale.
    check_close(b.volume, a.volume, 1e-12);
    const Vec3 c = Q * a.centroid + t;
    for (int i = 0; i < 3; ++i) CHECK(b.centroid[i] == Approx(c[i]).epsilon(1e-12));
    check_mat(b.second_moments, Q * a.second_moments * Q.transpose(), 1e-11);
  }
}

TEST_CASE("find_defect accepts valid blocks: cube, concave L-prism, tetrahedron, a small OBT",
          "[geom]") {
  CHECK(defect(unit_cube()) == "(valid)");
  CHECK(defect(l_prism()) == "(valid)");
  CHECK(defect(unit_tetra()) == "(valid)");
  CHECK(defect(box(Vec3(1e6, 5e6, 100), Vec3(1e6 + 2, 5e6 + 3, 104))) == "(valid)");
  ObtGrid g;
  g.ncols = 3;
  g.nrows = 4;
  g.cell_size = 5;
  std::vector<double> z(static_cast<size_t>(g.vertex_count()));
  for (size_t i = 0; i < z.size(); ++i) z[i] = 20 + static_cast<double>((i * 7) % 5);
  CHECK(defect(build_obt_polyhedron(g, z, 0)) == "(valid)");
}

TEST_CASE("find_defect: empty polyhedra", "[geom]") {
  CHECK(defect(Polyhedron{}) == "no vertices");
  Polyhedron p = unit_cube();
  p.faces.clear();
  CHECK(defect(p) == "no faces");
}

TEST_CASE("find_defect: bad face loops (too short, index out of range, repeated vertex)", "[geom]") {
  Polyhedron p = unit_cube();
  p.faces[2] = {0, 1};
  CHECK(defect(p) == "face 2 has 2 vertices (needs at least 3)");
  p = unit_cube();
  p.faces[3][1] = 8;
  CHECK(defect(p) == "face 3: vertex index 8 out of range (8 vertices)");
  p.faces[3][1] = -1;
  CHECK(defect(p) == "face 3: vertex index -1 out of range (8 vertices)");
  p = unit_cube();
  p.faces[4] = {1, 2, 2, 6};
  CHECK(defect(p) == "face 4 repeats vertex 2");
}

TEST_CASE("find_defect: degenerate (zero-area) face names its index", "[geom]") {
  Polyhedron p = unit_cube();
  p.vertices.emplace_back(0.5, 0, 0);
  p.faces.push_back({0, 8, 1});  // collinear
  CHECK(defect(p) == "degenerate face 6 (zero area)");
}

TEST_CASE("find_defect: non-planar face (relative to block size)", "[geom]") {
  Polyhedron p = unit_cube();
  p.vertices[6].z() += 1e-3;  // top corner (1,1,1) lifted by 1 mm: off its faces' planes
  CHECK(defect(p).rfind("non-planar face 1 ", 0) == 0);
  p.vertices[6].z() = 1 + 1e-9;  // well within 1e-6 L
  CHECK(defect(p) == "(valid)");
}

TEST_CASE("find_defect: a vertex that belongs to no face", "[geom]") {
  Polyhedron p = unit_cube();
  p.vertices.emplace_back(0.5, 0.5, 0.5);
  CHECK(defect(p) == "vertex 8 belongs to no face");
}

TEST_CASE("find_defect: open mesh names the edge with 1 face", "[geom]") {
  Polyhedron p = unit_cube();
  p.faces.erase(p.faces.begin());  // remove the bottom 3-2-1-0
  CHECK(defect(p) == "open: edge 0-1 belongs to 1 face");
}

TEST_CASE("find_defect: non-manifold edge (two cubes sharing an edge)", "[geom]") {
  Polyhedron p = unit_cube();
  // Second cube [1,2]x[1,2]x[0,1] reusing vertices 2 = (1,1,0) and 6 = (1,1,1).
  const Polyhedron b = box(Vec3(1, 1, 0), Vec3(2, 2, 1));
  p = merge(p, b);
  const int shared0 = 8, shared1 = 12;  // b's (1,1,0) and (1,1,1)
  for (auto& f : p.faces)
    for (int& v : f) {
      if (v == shared0) v = 2;
      if (v == shared1) v = 6;
    }
  // Vertices 8 and 12 are now unused: drop them and renumber.
  std::vector<int> remap(p.vertices.size());
  std::vector<Vec3> kept;
  for (size_t i = 0; i < p.vertices.size(); ++i) {
    if (i == 8 || i == 12) continue;
    remap[i] = static_cast<int>(kept.size());
    kept.push_back(p.vertices[i]);
  }
  p.vertices = kept;
  for (auto& f : p.faces)
    for (int& v : f) v = remap[static_cast<size_t>(v)];
  CHECK(defect(p) == "non-manifold: edge 2-6 belongs to 4 faces");
}

TEST_CASE("find_defect: inconsistent orientation (one face flipped uses edges in the same direction)",
          "[geom]") {
  Polyhedron p = unit_cube();
  std::reverse(p.faces[1].begin(), p.faces[1].end());  // top face now points down
  CHECK(defect(p).rfind("inconsistent orientation: edge 6-7 is used in the same direction by faces 1 and 4", 0) == 0);
}

TEST_CASE("find_defect: inverted block (all faces reversed, V < 0)", "[geom]") {
  Polyhedron p = l_prism();
  for (auto& f : p.faces) std::reverse(f.begin(), f.end());
  CHECK(defect(p) == "inverted: faces point inward");
}

TEST_CASE("find_defect: zero volume (closed two-sided triangle)", "[geom]") {
  Polyhedron p;
  p.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  p.faces = {{0, 1, 2}, {0, 2, 1}};
  CHECK(defect(p) == "zero volume");
}

TEST_CASE("find_defect: self-intersection (two overlapping cubes in one block)", "[geom]") {
  const Polyhedron p = merge(unit_cube(), box(Vec3(0.5, 0.5, 0.5), Vec3(1.5, 1.5, 1.5)));
  // Cube A's top (face 1, z = 1) is crossed by B's side walls 8..11; B's bottom (face 6,
  // z = 0.5) crosses A's walls 3 and 4. The lowest pair is reported.
  CHECK(defect(p) == "self-intersecting: faces 1 and 8 cross");
  // Separated by 1 m the same two cubes are valid.
  CHECK(defect(merge(unit_cube(), box(Vec3(2, 0, 0), Vec3(3, 1, 1)))) == "(valid)");
}

TEST_CASE("find_defect: a 24 x 16 UV sphere at map coordinates (~400 faces) is valid and checked fast; "
          "pushing one vertex through the far side is caught", "[geom]") {
  const int nu = 24, nv = 16;
  const double pi = 3.14159265358979323846;
  const Vec3 c(1756000, 5917000, 150);
  Polyhedron p;
  p.vertices.push_back(c + Vec3(0, 0, -10));  // south pole 0
  for (int j = 1; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double th = -pi / 2 + pi * j / nv, ph = 2 * pi * i / nu;
      p.vertices.push_back(c + 10 * Vec3(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), std::sin(th)));
    }
  p.vertices.push_back(c + Vec3(0, 0, 10));  // north pole
  const int north = static_cast<int>(p.vertices.size()) - 1;
  auto ring = [&](int j, int i) { return 1 + (j - 1) * nu + (i % nu); };
  for (int i = 0; i < nu; ++i) p.faces.push_back({0, ring(1, i + 1), ring(1, i)});
  for (int j = 1; j + 1 < nv; ++j)
    for (int i = 0; i < nu; ++i) p.faces.push_back({ring(j, i), ring(j, i + 1), ring(j + 1, i + 1), ring(j + 1, i)});
  for (int i = 0; i < nu; ++i) p.faces.push_back({north, ring(nv - 1, i), ring(nv - 1, i + 1)});
  REQUIRE(p.faces.size() == 2 * 24 + 14 * 24);
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(defect(p) == "(valid)");
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 0.5);
  p.vertices[static_cast<size_t>(north)] = c + Vec3(0, 0, -15);  // the north cap now pierces the south cap
  CHECK(defect(p).rfind("self-intersecting: faces ", 0) == 0);
}
