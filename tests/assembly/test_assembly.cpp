// Energy terms of formulation sections 1.1, 3 and 4 (libdda/assembly/terms.h).
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <functional>
#include <random>

#include "assembly/terms.h"
#include "geom/polyhedron.h"
#include "solve/block_system.h"

using namespace dda;

namespace {

const Vec3 kGravity(0, 0, -9.81);

Mat3 skew(const Vec3& r) {
  Mat3 K;
  K << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return K;
}

Mat3 rotation(const Vec3& axis, double angle) { return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix(); }

double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

Polyhedron box(const Vec3& lo, const Vec3& hi) {
  Polyhedron p;
  p.vertices = {{lo.x(), lo.y(), lo.z()}, {hi.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), lo.z()},
                {lo.x(), hi.y(), lo.z()}, {lo.x(), lo.y(), hi.z()}, {hi.x(), lo.y(), hi.z()},
                {hi.x(), hi.y(), hi.z()}, {lo.x(), hi.y(), hi.z()}};
  p.faces = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  return p;
}

// Concave L-prism of formulation section 2: L = [0,2]x[0,1] u [0,1]x[1,2], z in [0,1].
Polyhedron l_prism(const Mat3& Q, const Vec3& t) {
  const std::array<std::array<double, 2>, 6> loop = {{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}};
  Polyhedron p;
  for (double z : {0.0, 1.0})
    for (const auto& xy : loop) p.vertices.push_back(Q * Vec3(xy[0], xy[1], z) + t);
  p.faces.push_back({5, 4, 3, 2, 1, 0});
  p.faces.push_back({6, 7, 8, 9, 10, 11});
  for (int k = 0; k < 6; ++k) p.faces.push_back({k, (k + 1) % 6, 6 + (k + 1) % 6, 6 + k});
  return p;
}

// The same L-prism as 18 tetrahedra (3 unit cubes, Kuhn split into 6 each), moved by Q, t.
std::vector<std::array<Vec3, 4>> l_prism_tets(const Mat3& Q, const Vec3& t) {
  std::vector<std::array<Vec3, 4>> tets;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const Vec3& o : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)})
    for (const auto& pm : perms) {
      Vec3 a = o, b = a + Vec3::Unit(pm[0]), c = b + Vec3::Unit(pm[1]), d = c + Vec3::Unit(pm[2]);
      tets.push_back({Q * a + t, Q * b + t, Q * c + t, Q * d + t});
    }
  return tets;
}

// rho int T^T T dV by the 4-point degree-2 rule on each tetrahedron (exact for this integrand).
Mat12 quadrature_mass(double rho, const std::vector<std::array<Vec3, 4>>& tets, const Vec3& c) {
  const double a = 0.5854101966249685, b = 0.1381966011250105;  // (5 + 3 sqrt5)/20, (5 - sqrt5)/20
  Mat12 M = Mat12::Zero();
  for (const auto& q : tets) {
    const double V = std::abs((q[1] - q[0]).dot((q[2] - q[0]).cross(q[3] - q[0]))) / 6.0;
    for (int k = 0; k < 4; ++k) {
      Vec3 x = Vec3::Zero();
      for (int m = 0; m < 4; ++m) x += (m == k ? a : b) * q[m];
      const Mat3x12 T = displacement_matrix(x, c);
      M += rho * V / 4 * T.transpose() * T;
    }
  }
  return M;
}

// Gradient of the field u(x) = T(x) D by central differences (exact up to round-off: u is affine).
Mat3 field_gradient(const Vec12& D, const Vec3& c, const Vec3& x) {
  Mat3 G;
  const double h = 0.5;
  for (int k = 0; k < 3; ++k) {
    const Vec3 e = h * Vec3::Unit(k);
    G.col(k) = (displacement_matrix(x + e, c) * D - displacement_matrix(x - e, c) * D) / (2 * h);
  }
  return G;
}

template <int N>
Eigen::Matrix<double, N, 1> fd_gradient(const std::function<double(const Eigen::Matrix<double, N, 1>&)>& f,
                                        double h) {
  Eigen::Matrix<double, N, 1> g, x = Eigen::Matrix<double, N, 1>::Zero();
  for (int k = 0; k < N; ++k) {
    Eigen::Matrix<double, N, 1> e = x;
    e[k] = h;
    g[k] = (f(x + e) - f(x - e)) / (2 * h);
  }
  return g;
}

template <int N>
Eigen::Matrix<double, N, N> fd_hessian(const std::function<double(const Eigen::Matrix<double, N, 1>&)>& f,
                                       double h) {
  Eigen::Matrix<double, N, N> H;
  const Eigen::Matrix<double, N, 1> z = Eigen::Matrix<double, N, 1>::Zero();
  for (int i = 0; i < N; ++i)
    for (int j = i; j < N; ++j) {
      Eigen::Matrix<double, N, 1> ei = z, ej = z;
      ei[i] = h;
      ej[j] = h;
      H(i, j) = H(j, i) = (f(ei + ej) - f(ei - ej) - f(ej - ei) + f(-ei - ej)) / (4 * h * h);
    }
  return H;
}

using Vec24 = Eigen::Matrix<double, 24, 1>;
using Mat24 = Eigen::Matrix<double, 24, 24>;

Mat24 pair_matrix(const PairTerms& t) {
  Mat24 K;
  K << t.Kii, t.Kij, t.Kij.transpose(), t.Kjj;
  return K;
}
Vec24 pair_load(const PairTerms& t) {
  Vec24 F;
  F << t.Fi, t.Fj;
  return F;
}

}  // namespace

TEST_CASE("T_i: translation and rotation columns are rigid modes, strain columns give the strains (1.1)",
          "[assembly]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const Vec3 c(3.5, -2.0, 10.0);
  for (int trial = 0; trial < 5; ++trial) {
    Vec12 D;
    for (int k = 0; k < 12; ++k) D[k] = u(rng);
    const Vec3 x = c + Vec3(u(rng), u(rng), u(rng)) * 4;
    const Mat3 G = field_gradient(D, c, x);
    const Mat3 eps = 0.5 * (G + G.transpose()), w = 0.5 * (G - G.transpose());
    // symmetric gradient = strains, engineering shear = 2 eps_ij
    Vec6 strain;
    strain << eps(0, 0), eps(1, 1), eps(2, 2), 2 * eps(1, 2), 2 * eps(2, 0), 2 * eps(0, 1);
    CHECK(max_abs(strain - D.segment<6>(6)) < 1e-14);
    // half the curl = rotation vector
    CHECK(max_abs(Vec3(w(2, 1), w(0, 2), w(1, 0)) - D.segment<3>(3)) < 1e-14);
    // the field at the centroid is the centroid translation
    CHECK(max_abs(displacement_matrix(c, c) * D - D.head<3>()) == 0.0);
    // rotation columns are r x X, translation columns the identity
    const Mat3x12 T = displacement_matrix(x, c);
    CHECK(max_abs(T.block<3, 3>(0, 3) * D.segment<3>(3) - D.segment<3>(3).cross(x - c)) < 1e-14);
    CHECK(T.block<3, 3>(0, 0) == Mat3::Identity());
    CHECK(max_abs(T.block<3, 3>(0, 3) + skew(x - c)) == 0.0);  // r x X = -[X]x r
  }
}

TEST_CASE("elastic matrix is Hooke's law in Lame form with engineering shear (3.1)", "[assembly]") {
  const double E = 5e9, nu = 0.27;
  const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  const Mat6 C = elastic_matrix(E, nu);
  CHECK(max_abs(C - C.transpose()) == 0.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (int trial = 0; trial < 5; ++trial) {
    Vec6 g;  // engineering strains
    for (int k = 0; k < 6; ++k) g[k] = u(rng);
    Mat3 eps;
    eps << g[0], g[5] / 2, g[4] / 2, g[5] / 2, g[1], g[3] / 2, g[4] / 2, g[3] / 2, g[2];
    const Mat3 sig = lambda * eps.trace() * Mat3::Identity() + 2 * mu * eps;
    Vec6 s;
    s << sig(0, 0), sig(1, 1), sig(2, 2), sig(1, 2), sig(2, 0), sig(0, 1);
    CHECK(max_abs(C * g - s) < 1e-13 * max_abs(s));
  }
  // add_elastic fills only the strain block, scaled by V
  Mat12 K = Mat12::Zero();
  add_elastic(K, 2.5, C);
  CHECK(max_abs(K.block<6, 6>(6, 6) - 2.5 * C) == 0.0);
  CHECK(K.block<6, 12>(0, 0).isZero(0));
}

TEST_CASE("mass matrix of the unit cube, rho = 2000, is diagonal with 2000, 2000/6, 2000/12, 2000/24 (3.5, 7)",
          "[assembly]") {
  const MassProperties mp = mass_properties(box(Vec3(4, 5, 6), Vec3(5, 6, 7)));
  const Mat12 M = mass_matrix(2000, mp.volume, mp.second_moments);
  Vec12 expect;
  expect << 2000, 2000, 2000, 2000. / 6, 2000. / 6, 2000. / 6, 2000. / 12, 2000. / 12, 2000. / 12,
      2000. / 24, 2000. / 24, 2000. / 24;
  CHECK(max_abs(M.diagonal() - expect) < 1e-12 * 2000);
  Mat12 offd = M;
  offd.diagonal().setZero();
  CHECK(max_abs(offd) < 1e-12 * 2000);
  CHECK(M(3, 3) == Approx(333.3333333333).epsilon(1e-12));
  CHECK(M(9, 9) == Approx(83.33333333333).epsilon(1e-12));
}

TEST_CASE("mass matrix from V and S equals exact quadrature of rho T^T T over a rotated concave L-prism (3.5)",
          "[assembly]") {
  const Mat3 Q = rotation(Vec3(0.3, -1.0, 0.6), 0.83);
  const Vec3 t(120.0, -45.0, 300.0);
  const MassProperties mp = mass_properties(l_prism(Q, t));
  REQUIRE(mp.volume == Approx(3.0).epsilon(1e-13));
  const double rho = 2650;
  const Mat12 M = mass_matrix(rho, mp.volume, mp.second_moments);
  CHECK(M == M.transpose());  // symmetric exactly, not just to round-off
  const Mat12 Mq = quadrature_mass(rho, l_prism_tets(Q, t), mp.centroid);
  CHECK(max_abs(M - Mq) < 1e-12 * max_abs(M));
  // a general block couples rotation and strain (it is zero only for S = s I)
  CHECK(max_abs(M.block<3, 6>(3, 6)) > 0.01 * max_abs(M.block<3, 3>(3, 3)));
  // SPD
  CHECK(Eigen::SelfAdjointEigenSolver<Mat12>(M).eigenvalues().minCoeff() > 0);
}

TEST_CASE("point load, body force, initial stress and fixed point are the gradients of their energies (3.2-3.4)",
          "[assembly]") {
  const Vec3 c(1, 2, 3), P(1.4, 1.7, 3.9);
  const Mat3x12 T = displacement_matrix(P, c);
  // point load: F = T^T f, so F.D is the work f . u(P)
  Vec12 F = Vec12::Zero(), D;
  const Vec3 f(3, -4, 12);
  add_point_load(F, T, f);
  D.setLinSpaced(-0.3, 0.5);
  CHECK(F.dot(D) == Approx(f.dot(T * D)).epsilon(1e-14));
  // body force: only translation rows, V rho g
  Vec12 Fb = Vec12::Zero();
  add_body_force(Fb, 2.0, 2500 * kGravity);
  CHECK(Fb[2] == -2.0 * 2500 * 9.81);
  CHECK(Fb[0] == 0.0);
  CHECK(Fb[1] == 0.0);
  CHECK(Fb.tail<9>().isZero(0));
  // initial stress: work V sigma0 . eps enters as -V sigma0 on the strain rows
  Vec12 Fs = Vec12::Zero();
  Vec6 s0;
  s0 << -1e5, 2e4, -3e5, 1e4, -2e4, 5e3;
  add_initial_stress(Fs, 1.5, s0);
  CHECK(max_abs(Fs.segment<6>(6) + 1.5 * s0) == 0.0);
  CHECK(Fs.head<6>().isZero(0));
  // fixed point: Pi = p/2 |T D - delta|^2, so K = Hessian and F = -grad Pi(0) = p T^T delta
  Mat12 K = Mat12::Zero();
  Vec12 Ff = Vec12::Zero();
  const Vec3 delta(1e-3, -2e-3, 5e-4);
  const double pen = 1e9;
  add_fixed_point(K, Ff, T, pen, delta);
  const Vec12 x = D * 1e-3;
  const double Pi = 0.5 * pen * (T * x - delta).squaredNorm() - 0.5 * pen * delta.squaredNorm();
  CHECK(0.5 * x.dot(K * x) - Ff.dot(x) == Approx(Pi).epsilon(1e-12));
}

TEST_CASE("free fall from rest, dt = 5e-4: w = -g dt^2/2 = -1.22625e-6 m exactly; n steps give -g (n dt)^2/2 (3.6, 7)",
          "[assembly]") {
  // rotated concave block: M couples rotation and strain, elasticity is on
  const MassProperties mp = mass_properties(l_prism(rotation(Vec3(1, 2, 3), 0.9), Vec3(10, 20, 30)));
  const double rho = 2000, dt = 5e-4;
  const Mat12 M = mass_matrix(rho, mp.volume, mp.second_moments);
  Mat12 K = Mat12::Zero();
  Vec12 F = Vec12::Zero();
  add_elastic(K, mp.volume, elastic_matrix(5e9, 0.25));
  add_inertia(K, F, M, Vec12::Zero(), dt);
  add_body_force(F, mp.volume, rho * kGravity);
  const Vec12 D = K.ldlt().solve(F);
  CHECK(D[2] == Approx(-1.22625e-6).epsilon(1e-14));
  CHECK(std::abs(D[0]) + std::abs(D[1]) < 1e-20);
  CHECK(max_abs(D.tail<9>()) < 1e-20);  // no spurious rotation or strain

  // 50 steps: constant acceleration is exact for free fall; v1 = 2 D / dt - v0
  const int n = 50;
  Vec12 v = Vec12::Zero();
  double w = 0;
  for (int s = 0; s < n; ++s) {
    Mat12 Ks = Mat12::Zero();
    Vec12 Fs = Vec12::Zero();
    add_elastic(Ks, mp.volume, elastic_matrix(5e9, 0.25));
    add_inertia(Ks, Fs, M, v, dt);
    add_body_force(Fs, mp.volume, rho * kGravity);
    const Vec12 Ds = Ks.ldlt().solve(Fs);
    w += Ds[2];
    v = 2 / dt * Ds - v;
  }
  CHECK(w == Approx(-0.5 * 9.81 * (n * dt) * (n * dt)).epsilon(1e-12));
  CHECK(v[2] == Approx(-9.81 * n * dt).epsilon(1e-12));
}

TEST_CASE("free spin gives D = omega dt with no strain although M couples rotation and strain (3.6, 7)",
          "[assembly]") {
  const MassProperties mp = mass_properties(l_prism(rotation(Vec3(-1, 0.5, 2), 1.3), Vec3(-5, 7, 2)));
  const double rho = 2500, dt = 2e-4;
  const Mat12 M = mass_matrix(rho, mp.volume, mp.second_moments);
  REQUIRE(max_abs(M.block<3, 6>(3, 6)) > 0);
  Vec12 v0 = Vec12::Zero();
  v0.segment<3>(3) = Vec3(0.3, -1.1, 0.7);
  Mat12 K = Mat12::Zero();
  Vec12 F = Vec12::Zero();
  add_elastic(K, mp.volume, elastic_matrix(5e9, 0.25));
  add_inertia(K, F, M, v0, dt);
  const Vec12 D = K.ldlt().solve(F);
  CHECK(max_abs(D - v0 * dt) < 1e-10 * max_abs(v0 * dt));
}

TEST_CASE("normal spring: [e, -g] is the gradient of the exact V-F distance, K its Hessian at d0 = 0 (4.1, 4.2)",
          "[assembly]") {
  // block i: vertex P1 near the face triangle (A, B, C) of block j, with centroids ci, cj
  const Vec3 A(0, 0, 0), B(2, 0.3, 0.1), C(0.2, 1.8, -0.2);
  const Vec3 n = (B - A).cross(C - A).normalized();
  const Vec3 ci(0.9, 0.6, 1.2), cj(0.5, 0.4, -0.9);
  for (double d0 : {0.0, -0.02, 0.03}) {
    const Vec3 P1 = Vec3(0.7, 0.5, 0) - (n.dot(Vec3(0.7, 0.5, 0) - A) - d0) * n;  // n.(P1 - A) = d0
    const Vec3 P0 = P1 - d0 * n;
    const Row12 e = n.transpose() * displacement_matrix(P1, ci);
    const Row12 g = n.transpose() * displacement_matrix(P0, cj);
    // exact distance of the moved vertex to the plane through the moved face vertices
    auto dist = [&](const Vec24& x) {
      const Vec12 Di = x.head<12>(), Dj = x.tail<12>();
      auto mv = [](const Vec3& p, const Vec3& c, const Vec12& D) { return Vec3(p + displacement_matrix(p, c) * D); };
      const Vec3 a = mv(A, cj, Dj), b = mv(B, cj, Dj), cc = mv(C, cj, Dj);
      return (b - a).cross(cc - a).normalized().dot(mv(P1, ci, Di) - a);
    };
    Row12 minus_g = -g;
    Vec24 grad_lin;
    grad_lin << e.transpose(), minus_g.transpose();
    const Vec24 grad = fd_gradient<24>(dist, 1e-6);
    CHECK(max_abs(grad - grad_lin) < 1e-8);
    const double p = 1e9;
    PairTerms t;
    add_normal_spring(t, e, g, p, d0);
    // load: -grad of p/2 d^2 at D = 0 (first order exact at any d0)
    const Vec24 gradPi = fd_gradient<24>([&](const Vec24& x) { return 0.5 * p * std::pow(dist(x), 2); }, 1e-6);
    CHECK(max_abs(pair_load(t) + gradPi) < 1e-7 * p * (std::abs(d0) + 1e-3));
    if (d0 == 0.0) {
      const Mat24 H = fd_hessian<24>([&](const Vec24& x) { return 0.5 * p * std::pow(dist(x), 2); }, 1e-4);
      CHECK(max_abs(pair_matrix(t) - H) < 1e-6 * max_abs(H));
    }
  }
}

TEST_CASE("normal spring for crossing edges: K and F match the exact line-line distance (4.3)", "[assembly]") {
  const Vec3 P1(0, 0, 0.05), P2(1.5, 0.4, 0.1), P3(0.3, -0.8, -0.02), P4(0.5, 1.2, 0.03);
  const Vec3 ci(0.6, 0.1, 1.0), cj(0.4, 0.3, -1.0);
  const Vec3 a = P2 - P1, b = P4 - P3, w = P1 - P3;
  const double aa = a.dot(a), bb = b.dot(b), ab = a.dot(b), aw = a.dot(w), bw = b.dot(w);
  const double den = aa * bb - ab * ab;
  const Vec3 P = P1 + (ab * bw - bb * aw) / den * a, Q = P3 + (aa * bw - ab * aw) / den * b;
  Vec3 n = a.cross(b).normalized();
  if (n.dot(P - Q) < 0) n = -n;  // from j towards i
  const double d0 = n.dot(P - Q);
  const Row12 e = n.transpose() * displacement_matrix(P, ci), g = n.transpose() * displacement_matrix(Q, cj);
  auto dist = [&](const Vec24& x) {
    const Vec12 Di = x.head<12>(), Dj = x.tail<12>();
    auto mv = [](const Vec3& p, const Vec3& c, const Vec12& D) { return Vec3(p + displacement_matrix(p, c) * D); };
    const Vec3 q1 = mv(P1, ci, Di), q2 = mv(P2, ci, Di), q3 = mv(P3, cj, Dj), q4 = mv(P4, cj, Dj);
    Vec3 m = (q2 - q1).cross(q4 - q3).normalized();
    if (m.dot(n) < 0) m = -m;  // keep the sign for the step
    return m.dot(q1 - q3);
  };
  const double p = 1e9;
  PairTerms t;
  add_normal_spring(t, e, g, p, d0);
  const Vec24 gradPi = fd_gradient<24>([&](const Vec24& x) { return 0.5 * p * std::pow(dist(x), 2); }, 1e-6);
  CHECK(max_abs(pair_load(t) + gradPi) < 1e-7 * p * std::abs(d0));
  // at d0 = 0 (lines shifted to touch) the Hessian of p/2 d^2 is K
  const Vec3 sh = d0 * n;
  auto dist0 = [&](const Vec24& x) {
    const Vec12 Di = x.head<12>(), Dj = x.tail<12>();
    auto mv = [](const Vec3& p_, const Vec3& c, const Vec12& D) { return Vec3(p_ + displacement_matrix(p_, c) * D); };
    const Vec3 q1 = mv(P1 - sh, ci - sh, Di), q2 = mv(P2 - sh, ci - sh, Di), q3 = mv(P3, cj, Dj), q4 = mv(P4, cj, Dj);
    Vec3 m = (q2 - q1).cross(q4 - q3).normalized();
    if (m.dot(n) < 0) m = -m;
    return m.dot(q1 - q3);
  };
  PairTerms t0;
  add_normal_spring(t0, e, g, p, 0.0);  // e depends on X = P - ci, unchanged by the shift
  const Mat24 H = fd_hessian<24>([&](const Vec24& x) { return 0.5 * p * std::pow(dist0(x), 2); }, 1e-4);
  CHECK(max_abs(pair_matrix(t0) - H) < 1e-6 * max_abs(H));
}

TEST_CASE("shear spring: the projector equals two springs along any tangent pair; no normal stiffness (4.4)",
          "[assembly]") {
  const Vec3 n = Vec3(0.3, -0.5, 0.8).normalized();
  const Vec3 P1(1.1, 0.4, -0.2), ci(0.5, 0.5, 0.5), cj(1.0, 0.0, -1.0);
  const Mat3x12 Ti = displacement_matrix(P1, ci), Tj = displacement_matrix(P1, cj);
  const double ks = 2e9;
  const Vec3 s0 = Mat3(Mat3::Identity() - n * n.transpose()) * Vec3(1e-4, 3e-5, -2e-5);
  PairTerms t;
  add_shear_spring(t, Ti, Tj, n, ks, s0);
  const Mat24 K = pair_matrix(t);
  const Vec24 F = pair_load(t);
  const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
  for (double ang : {0.0, 0.4, 1.9, 4.0}) {  // rotate the tangent pair about n
    const Vec3 a = std::cos(ang) * t1 + std::sin(ang) * t2, b = n.cross(a);
    Eigen::Matrix<double, 3, 24> G;
    G << Ti, -Tj;
    const Mat24 Kab = ks * G.transpose() * (a * a.transpose() + b * b.transpose()) * G;
    const Vec24 Fab = -ks * G.transpose() * (a * a.transpose() + b * b.transpose()) * s0;
    CHECK(max_abs(K - Kab) < 1e-14 * max_abs(K));
    CHECK(max_abs(F - Fab) < 1e-14 * max_abs(F));
  }
  // a relative translation along n stores no shear energy
  Vec24 x = Vec24::Zero();
  x.head<3>() = 1e-3 * n;
  CHECK(std::abs(x.dot(K * x)) < 1e-14 * ks * 1e-6);
  // a relative tangential translation u stores ks |u|^2 / 2
  x.head<3>() = 1e-3 * t1;
  CHECK(0.5 * x.dot(K * x) == Approx(0.5 * ks * 1e-6).epsilon(1e-13));
  // K is symmetric
  CHECK(max_abs(K - K.transpose()) < 1e-14 * max_abs(K));
}

TEST_CASE("friction pair: zero net force, moments X x f, and the gradient of its potential (4.5)", "[assembly]") {
  const Vec3 P1(0.3, -0.2, 1.0), ci(0.0, 0.0, 1.6), cj(0.5, 0.1, 0.2);
  const Vec3 P0 = P1 + Vec3(0, 0, -1e-4);
  const Vec3 tdir = Vec3(1, 2, 0).normalized();
  const double Ff = 4321.0;
  const Mat3x12 Ti = displacement_matrix(P1, ci), Tj = displacement_matrix(P0, cj);
  PairTerms t;
  add_friction(t, Ti, Tj, tdir, Ff);
  CHECK(max_abs(t.Fi.head<3>() + t.Fj.head<3>()) < 1e-12 * Ff);
  CHECK(max_abs(t.Fi.head<3>() + Ff * tdir) < 1e-12 * Ff);
  CHECK(max_abs(t.Fi.segment<3>(3) - (P1 - ci).cross(-Ff * tdir)) < 1e-12 * Ff);
  CHECK(max_abs(t.Fj.segment<3>(3) - (P0 - cj).cross(Ff * tdir)) < 1e-12 * Ff);
  // total moment about the origin vanishes when the two points coincide
  const Mat3x12 Tj1 = displacement_matrix(P1, cj);
  PairTerms t1;
  add_friction(t1, Ti, Tj1, tdir, Ff);
  const Vec3 Mtot = t1.Fi.segment<3>(3) + ci.cross(Vec3(t1.Fi.head<3>())) + t1.Fj.segment<3>(3) +
                    cj.cross(Vec3(t1.Fj.head<3>()));
  CHECK(Mtot.norm() < 1e-12 * Ff);
  // F = -grad of Ff t.(u_i(P1) - u_j(P0)); no stiffness
  Vec24 F;
  F << t.Fi, t.Fj;
  Eigen::Matrix<double, 3, 24> G;
  G << Ti, -Tj;
  CHECK(max_abs(F + Ff * G.transpose() * tdir) < 1e-12 * Ff);
  CHECK(t.Kii.isZero(0));
}

TEST_CASE("incline step (formulation 7): 30 deg, phi 20 deg, sliding, nu = 0 gives u_t = 2.266018410e-7 m",
          "[assembly]") {
  const double th = 30 * M_PI / 180, phi = 20 * M_PI / 180;
  const double a = 1, rho = 2500, p = 1e9, dt = 5e-4, m = rho * a * a * a;
  const Vec3 tt(std::cos(th), 0, -std::sin(th)), bb(0, 1, 0), nn(std::sin(th), 0, std::cos(th));
  const double d0 = -m * 9.81 * std::cos(th) / (4 * p);  // preloaded at equilibrium
  std::vector<Vec3> base;
  for (auto xy : {std::array<double, 2>{-.5, -.5}, {.5, -.5}, {.5, .5}, {-.5, .5}})
    base.push_back(a * (xy[0] * tt + xy[1] * bb) + d0 * nn);
  const Vec3 cc = d0 * nn + 0.5 * a * nn;
  const double sn = -m * 9.81 * std::cos(th) / (2 * a * a);
  Vec6 sig;
  sig << sn * nn[0] * nn[0], sn * nn[1] * nn[1], sn * nn[2] * nn[2], sn * nn[1] * nn[2], sn * nn[2] * nn[0],
      sn * nn[0] * nn[1];
  const double V = a * a * a;
  const Mat12 M = mass_matrix(rho, V, Mat3::Identity() * std::pow(a, 5) / 12);

  std::array<double, 4> N;
  N.fill(-p * d0);
  Vec12 D = Vec12::Zero();
  Solver solver;
  for (int it = 0; it < 30; ++it) {  // friction uses N of the previous open-close iteration
    BlockSystem sys;
    sys.reset(1);
    add_inertia(sys.diag[0], sys.rhs[0], M, Vec12::Zero(), dt);
    add_elastic(sys.diag[0], V, elastic_matrix(5e9, 0.0));
    add_body_force(sys.rhs[0], V, rho * kGravity);
    add_initial_stress(sys.rhs[0], V, sig);
    for (int k = 0; k < 4; ++k) {  // V-F contacts with the fixed terrain plane: j = -1
      const Mat3x12 Ti = displacement_matrix(base[static_cast<size_t>(k)], cc);
      PairTerms t;
      add_normal_spring(t, nn.transpose() * Ti, Row12::Zero(), p, d0);
      add_friction(t, Ti, Mat3x12::Zero(), tt, std::tan(phi) * N[static_cast<size_t>(k)]);
      sys.add_pair(0, -1, t);
    }
    SolveStats st;
    D = solver.solve(sys, &st);
    REQUIRE(st.residual < 1e-14);
    for (int k = 0; k < 4; ++k)
      N[static_cast<size_t>(k)] =
          -p * (d0 + nn.dot(displacement_matrix(base[static_cast<size_t>(k)], cc) * D));
  }
  const double ut = tt.dot(D.head<3>()), un = nn.dot(D.head<3>());
  const double exact = 0.5 * 9.81 * dt * dt * (std::sin(th) - std::tan(phi) * std::cos(th));
  CHECK(exact == Approx(2.266018410e-7).epsilon(1e-9));
  CHECK(ut == Approx(exact).epsilon(1e-12));
  CHECK(std::abs(un) < 1e-9 * exact);
  CHECK(N[0] + N[1] + N[2] + N[3] == Approx(m * 9.81 * std::cos(th)).epsilon(1e-12));
}
