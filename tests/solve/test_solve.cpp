// Global block system and its solvers (libdda/solve/block_system.h).
#include <catch2/catch.hpp>

#include <random>
#include <string>

#include "assembly/terms.h"
#include "solve/block_system.h"

using namespace dda;

namespace {

struct RandomScene {
  int nblocks = 36;
  int contacts_per_block = 3;
  double penalty = 2e10;  // seed Table 2
  unsigned seed = 1;
};

// A DDA-like system: blocks of about 1222 m^3 (rho 2500, dt 2e-4: inertia 2 rho V/dt^2 = 1.5e14) on a
// grid 11 m apart, E = 5 GPa, normal and shear springs p = 2e10 between grid neighbours and with the
// terrain, loads from gravity and random start velocities.
BlockSystem random_system(const RandomScene& sc) {
  std::mt19937 rng(sc.seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = sc.nblocks;
  const int side = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(n))));
  auto centre = [&](int b) -> Vec3 { return Vec3(b % side, (b / side) % side, b / (side * side)) * 11.0; };
  const double rho = 2500, dt = 2e-4;
  BlockSystem sys;
  sys.reset(n);
  for (int b = 0; b < n; ++b) {
    const Vec3 dims(10 + u(rng), 11 + u(rng), 11 + u(rng));
    const double V = dims.prod();
    const Mat3 Q = Eigen::AngleAxisd(3 * u(rng), Vec3(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    const Mat3 S = Q * (V / 12 * dims.cwiseProduct(dims)).asDiagonal() * Q.transpose();
    Vec12 v0;
    for (int k = 0; k < 12; ++k) v0[k] = u(rng) * (k < 3 ? 1.0 : 0.01);
    add_inertia(sys.diag[static_cast<size_t>(b)], sys.rhs[static_cast<size_t>(b)], mass_matrix(rho, V, S), v0, dt);
    add_elastic(sys.diag[static_cast<size_t>(b)], V, elastic_matrix(5e9, 0.25));
    add_body_force(sys.rhs[static_cast<size_t>(b)], V, rho * Vec3(0, 0, -9.81));
  }
  const int offsets[3] = {1, side, side * side};
  for (int c = 0; c < n * sc.contacts_per_block; ++c) {
    const int i = static_cast<int>(rng() % static_cast<unsigned>(n));
    int j = i + offsets[rng() % 3] * ((rng() % 2) ? 1 : -1);
    if (rng() % 8 == 0 || j < 0 || j >= n) j = -1;  // terrain
    const Vec3 ci = centre(i), cj = j >= 0 ? centre(j) : Vec3(ci - Vec3(0, 0, 6));
    const Vec3 P = 0.5 * (ci + cj) + 4 * Vec3(u(rng), u(rng), u(rng));
    const Vec3 nrm = Vec3(u(rng), u(rng), u(rng)).normalized();
    const Mat3x12 Ti = displacement_matrix(P, ci), Tj = displacement_matrix(P, cj);
    PairTerms t;
    add_normal_spring(t, nrm.transpose() * Ti, nrm.transpose() * Tj, sc.penalty, -1e-3 * std::abs(u(rng)));
    if (rng() % 2) add_shear_spring(t, Ti, Tj, nrm, sc.penalty, 1e-4 * Vec3(u(rng), u(rng), u(rng)));
    sys.add_pair(i, j, t);
  }
  return sys;
}

// Dense K and F, assembled independently of the solvers: K_ij at (i, j), K_ij^T at (j, i).
Eigen::MatrixXd dense_matrix(const BlockSystem& sys) {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(12 * sys.nblocks, 12 * sys.nblocks);
  for (int b = 0; b < sys.nblocks; ++b) K.block<12, 12>(12 * b, 12 * b) += sys.diag[static_cast<size_t>(b)];
  for (const auto& o : sys.off) {
    K.block<12, 12>(12 * o.i, 12 * o.j) += o.K;
    K.block<12, 12>(12 * o.j, 12 * o.i) += o.K.transpose();
  }
  return K;
}
Eigen::VectorXd dense_rhs(const BlockSystem& sys) {
  Eigen::VectorXd F(12 * sys.nblocks);
  for (int b = 0; b < sys.nblocks; ++b) F.segment<12>(12 * b) = sys.rhs[static_cast<size_t>(b)];
  return F;
}
double rel_diff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm() / b.norm(); }

}  // namespace

TEST_CASE("add_pair: a terrain contact (j < 0) adds only K_ii and F_i; (j, i) is stored as (i, j) transposed (4.6)",
          "[solve]") {
  PairTerms t;
  const Vec3 nrm = Vec3(0.2, 0.3, 1).normalized();
  add_normal_spring(t, nrm.transpose() * displacement_matrix(Vec3(1, 2, 0), Vec3(1, 1, 1)),
                    nrm.transpose() * displacement_matrix(Vec3(1, 2, 0), Vec3(2, 2, -1)), 1e9, -1e-3);
  BlockSystem a;
  a.reset(3);
  a.add_pair(1, -1, t);
  CHECK(a.off.empty());
  CHECK(a.diag[1] == t.Kii);
  CHECK(a.rhs[1] == t.Fi);
  CHECK(a.diag[0].isZero(0));
  CHECK(a.diag[2].isZero(0));
  BlockSystem b, c;
  b.reset(3);
  c.reset(3);
  b.add_pair(0, 2, t);
  PairTerms s;  // the same contact seen from block 2
  s.Kii = t.Kjj;
  s.Kjj = t.Kii;
  s.Kij = t.Kij.transpose();
  s.Fi = t.Fj;
  s.Fj = t.Fi;
  c.add_pair(2, 0, s);
  CHECK(dense_matrix(b) == dense_matrix(c));
  CHECK(dense_rhs(b) == dense_rhs(c));
}

TEST_CASE("CHOLMOD and block-Jacobi CG agree to 1e-10 on DDA-like systems of 36 and 300 blocks", "[solve]") {
  for (int n : {36, 300}) {
    RandomScene sc;
    sc.nblocks = n;
    sc.seed = static_cast<unsigned>(n);
    const BlockSystem sys = random_system(sc);
    REQUIRE(sys.off.size() > static_cast<size_t>(n));
    Solver chol(SolverKind::Cholmod), cg(SolverKind::BlockJacobiCG, 1e-13, 200);
    SolveStats s1, s2;
    const Eigen::VectorXd D1 = chol.solve(sys, &s1), D2 = cg.solve(sys, &s2);
    CHECK(s1.used == SolverKind::Cholmod);
    CHECK(s2.used == SolverKind::BlockJacobiCG);
    CHECK_FALSE(s2.fell_back);
    CHECK(s1.residual < 1e-13);
    CHECK(s2.residual < 1e-12);
    CHECK(s2.cg_iterations < 30);  // inertia dominates the diagonal (formulation 3.6)
    CHECK(rel_diff(D2, D1) < 1e-10);
    if (n == 36) {  // against a dense LDLT of an independently assembled matrix
      const Eigen::VectorXd Dd = dense_matrix(sys).ldlt().solve(dense_rhs(sys));
      CHECK(rel_diff(D1, Dd) < 1e-12);
    }
  }
}

TEST_CASE("CHOLMOD reuses its symbolic analysis while the block pattern is unchanged", "[solve]") {
  RandomScene sc;
  sc.nblocks = 64;
  BlockSystem sys = random_system(sc);
  Solver chol(SolverKind::Cholmod);
  SolveStats st;
  chol.solve(sys, &st);
  CHECK_FALSE(st.symbolic_reused);

  // same contacts, other values (as in an open-close iteration that changed a stiffness)
  sc.penalty = 7e9;
  BlockSystem sys2 = random_system(sc);
  Eigen::VectorXd D = chol.solve(sys2, &st);
  CHECK(st.symbolic_reused);
  CHECK(st.residual < 1e-13);
  CHECK(rel_diff(D, dense_matrix(sys2).ldlt().solve(dense_rhs(sys2))) < 1e-12);

  // duplicates and a different order of the same (i, j) pairs are the same pattern
  BlockSystem sys3 = sys2;
  std::reverse(sys3.off.begin(), sys3.off.end());
  sys3.off.push_back(sys3.off.front());
  sys3.off.back().K *= 0.5;
  sys3.off.front().K *= 0.5;
  D = chol.solve(sys3, &st);
  CHECK(st.symbolic_reused);
  CHECK(rel_diff(D, dense_matrix(sys3).ldlt().solve(dense_rhs(sys3))) < 1e-12);

  // a new block pair is a new pattern
  PairTerms t;
  const Vec3 nrm(0, 0, 1);
  add_normal_spring(t, nrm.transpose() * displacement_matrix(Vec3(0, 0, 0), Vec3(0, 0, 1)),
                    nrm.transpose() * displacement_matrix(Vec3(0, 0, 0), Vec3(30, 30, 30)), 2e10, 0);
  sys2.add_pair(0, sys2.nblocks - 1, t);
  D = chol.solve(sys2, &st);
  CHECK_FALSE(st.symbolic_reused);
  CHECK(st.residual < 1e-13);
}

TEST_CASE("block-Jacobi inverses are reused while the diagonal blocks change by less than 0.1 %", "[solve]") {
  BlockSystem sys = random_system(RandomScene{});
  Solver cg(SolverKind::BlockJacobiCG, 1e-13, 200);
  SolveStats st;
  cg.solve(sys, &st);
  CHECK_FALSE(st.preconditioner_reused);
  // only the loads change (e.g. friction forces of the next open-close iteration)
  for (auto& f : sys.rhs) f *= 1.7;
  const Eigen::VectorXd D = cg.solve(sys, &st);
  CHECK(st.preconditioner_reused);
  CHECK(st.residual < 1e-12);
  CHECK(rel_diff(D, dense_matrix(sys).ldlt().solve(dense_rhs(sys))) < 1e-11);
  // a change far below the inertia of the block (one more contact spring): the old inverse
  // still preconditions, and CG still reaches the exact solution
  sys.diag[5](0, 0) *= 1 + 1e-5;
  const Eigen::VectorXd D2 = cg.solve(sys, &st);
  CHECK(st.preconditioner_reused);
  CHECK(st.residual < 1e-12);
  CHECK(rel_diff(D2, dense_matrix(sys).ldlt().solve(dense_rhs(sys))) < 1e-11);
  sys.diag[5](0, 0) *= 1.01;
  cg.solve(sys, &st);
  CHECK_FALSE(st.preconditioner_reused);
  CHECK(st.residual < 1e-12);
}

TEST_CASE("CG falls back to CHOLMOD when it stalls", "[solve]") {
  const BlockSystem sys = random_system(RandomScene{});
  Solver cg(SolverKind::BlockJacobiCG, 1e-14, 1);  // one iteration cannot reach 1e-14
  SolveStats st;
  const Eigen::VectorXd D = cg.solve(sys, &st);
  CHECK(st.fell_back);
  CHECK(st.used == SolverKind::Cholmod);
  CHECK(st.residual < 1e-13);
}

TEST_CASE("a non-SPD system: CG falls back and CHOLMOD reports it", "[solve]") {
  BlockSystem sys = random_system(RandomScene{});
  SECTION("a diagonal block with a negative eigenvalue") {
    sys.diag[3](7, 7) = -sys.diag[3](7, 7);
  }
  SECTION("SPD diagonal blocks, indefinite coupling") {
    for (int b = 0; b < sys.nblocks; ++b) sys.diag[static_cast<size_t>(b)] = Mat12::Identity() * 1e10;
    for (auto& o : sys.off) o.K = Mat12::Identity() * 3e10;
  }
  Solver cg(SolverKind::BlockJacobiCG, 1e-13, 200);
  try {
    cg.solve(sys);
    FAIL("no exception");
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    CHECK(msg.find("not positive definite") != std::string::npos);
    CHECK(msg.find("fell back") != std::string::npos);
  }
}

TEST_CASE("a system without off-diagonal blocks is solved block by block", "[solve]") {
  RandomScene sc;
  sc.nblocks = 5;
  sc.contacts_per_block = 0;
  BlockSystem sys = random_system(sc);
  PairTerms t;
  const Vec3 nrm(0, 0, 1);
  add_normal_spring(t, nrm.transpose() * displacement_matrix(Vec3(0.3, 0.2, -5), Vec3(0, 0, 0)), Row12::Zero(),
                    2e10, -1e-3);
  sys.add_pair(2, -1, t);  // a terrain contact keeps the system block-diagonal
  for (SolverKind kind : {SolverKind::Cholmod, SolverKind::BlockJacobiCG}) {
    Solver s(kind);
    SolveStats st;
    const Eigen::VectorXd D = s.solve(sys, &st);
    CHECK(st.block_diagonal);
    CHECK(st.cg_iterations == 0);
    CHECK(st.residual < 1e-15);
    CHECK(rel_diff(D, dense_matrix(sys).ldlt().solve(dense_rhs(sys))) < 1e-14);
  }
}

TEST_CASE("blocks with 6 or 0 unknowns: both solvers give the 12-unknown system's solution with the others held at 0",
          "[solve][rigid]") {
  // Fact: a rigid block (6 unknowns) or a fixed one (0) is the full system with D_k = 0 for the
  // unknowns it does not carry: its rows and columns eliminated. Checked against a dense solve of
  // the full matrix restricted to the kept unknowns, for mixed and all-rigid scenes.
  RandomScene sc;
  sc.nblocks = 36;
  sc.seed = 7;
  for (int mix = 0; mix < 2; ++mix) {
    BlockSystem sys = random_system(sc);
    sys.unknowns.assign(36, 6);
    if (mix == 1)
      for (int b = 0; b < 36; ++b) sys.unknowns[static_cast<size_t>(b)] = b % 3 == 0 ? 12 : b % 3 == 1 ? 6 : 0;
    std::vector<int> kept;
    for (int b = 0; b < 36; ++b)
      for (int k = 0; k < sys.unknowns[static_cast<size_t>(b)]; ++k) kept.push_back(12 * b + k);
    const Eigen::MatrixXd K = dense_matrix(sys);
    const Eigen::VectorXd F = dense_rhs(sys);
    Eigen::MatrixXd Kr(kept.size(), kept.size());
    Eigen::VectorXd Fr(kept.size());
    for (size_t a = 0; a < kept.size(); ++a) {
      Fr[static_cast<long>(a)] = F[kept[a]];
      for (size_t c = 0; c < kept.size(); ++c) Kr(static_cast<long>(a), static_cast<long>(c)) = K(kept[a], kept[c]);
    }
    const Eigen::VectorXd xr = Kr.ldlt().solve(Fr);
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(12 * 36);
    for (size_t a = 0; a < kept.size(); ++a) expected[kept[a]] = xr[static_cast<long>(a)];
    Solver chol(SolverKind::Cholmod), cg(SolverKind::BlockJacobiCG, 1e-13, 200);
    SolveStats s1, s2;
    const Eigen::VectorXd D1 = chol.solve(sys, &s1), D2 = cg.solve(sys, &s2);
    CAPTURE(mix, s1.residual, s2.residual, s2.cg_iterations);
    CHECK(s1.used == SolverKind::Cholmod);
    CHECK(s2.used == SolverKind::BlockJacobiCG);
    CHECK(rel_diff(D1, expected) < 1e-12);
    CHECK(rel_diff(D2, expected) < 1e-10);
    for (int b = 0; b < 36; ++b)  // the unknowns a block does not carry are exactly 0
      for (int k = sys.unknowns[static_cast<size_t>(b)]; k < 12; ++k) {
        CHECK(D1[12 * b + k] == 0);
        CHECK(D2[12 * b + k] == 0);
      }
    // Solved again with the same pattern: CHOLMOD's analysis is reused, the answer the same.
    SolveStats s3;
    CHECK(chol.solve(sys, &s3) == D1);
    CHECK(s3.symbolic_reused);
  }
}
