// Times the global solve (libdda/solve/block_system.h) on DDA-like systems: blocks of ~1222 m^3 on a
// grid (rho 2500, dt 2e-4, inertia 1.5e14), E = 5 GPa, normal + shear springs p = 2e10 between grid
// neighbours in a sheet 3 blocks thick. Usage: solve_bench [nblocks ...] (default 36 1000).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <random>
#include <vector>

#include "assembly/terms.h"
#include "solve/block_system.h"

using namespace dda;

static BlockSystem make_system(int n, int contacts_per_block, double penalty, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  // a landslide mass is a sheet a few blocks thick: side x side x 3 layers (z is the slowest index)
  const int side = std::max(1, static_cast<int>(std::ceil(std::sqrt(n / 3.0))));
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
    add_inertia(sys.diag[b], sys.rhs[b], mass_matrix(rho, V, S), v0, dt);
    add_elastic(sys.diag[b], V, elastic_matrix(5e9, 0.25));
    add_body_force(sys.rhs[b], V, rho * Vec3(0, 0, -9.81));
  }
  const int offsets[3] = {1, side, side * side};
  for (int c = 0; c < n * contacts_per_block; ++c) {
    const int i = static_cast<int>(rng() % static_cast<unsigned>(n));
    int j = i + offsets[rng() % 3] * ((rng() % 2) ? 1 : -1);
    if (j < 0 || j >= n) j = -1;
    const Vec3 ci = centre(i), cj = j >= 0 ? centre(j) : Vec3(ci - Vec3(0, 0, 6));
    const Vec3 P = 0.5 * (ci + cj) + 4 * Vec3(u(rng), u(rng), u(rng));
    const Vec3 nrm = Vec3(u(rng), u(rng), u(rng)).normalized();
    const Mat3x12 Ti = displacement_matrix(P, ci), Tj = displacement_matrix(P, cj);
    PairTerms t;
    add_normal_spring(t, nrm.transpose() * Ti, nrm.transpose() * Tj, penalty, -1e-3 * std::abs(u(rng)));
    add_shear_spring(t, Ti, Tj, nrm, penalty, Vec3::Zero());
    sys.add_pair(i, j, t);
  }
  return sys;
}

template <class F>
static double best_ms(int reps, F&& f) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

int main(int argc, char** argv) {
  std::vector<int> sizes;
  for (int k = 1; k < argc; ++k) sizes.push_back(std::atoi(argv[k]));
  if (sizes.empty()) sizes = {36, 1000};
  std::printf("%8s %9s %12s %12s %12s %12s %6s\n", "blocks", "offdiag", "chol_first", "chol_reuse",
              "cg_ms", "cg_pre_reuse", "iters");
  for (int n : sizes) {
    const BlockSystem sys = make_system(n, 6, 2e10, 42);
    SolveStats st;
    const double first = best_ms(1, [&] { Solver s(SolverKind::Cholmod); s.solve(sys, &st); });
    Solver chol(SolverKind::Cholmod);
    chol.solve(sys, &st);
    const double reuse = best_ms(5, [&] { chol.solve(sys, &st); });
    if (!st.symbolic_reused) std::printf("warning: symbolic analysis not reused\n");
    const double cg = best_ms(5, [&] { Solver s(SolverKind::BlockJacobiCG, 1e-12, 200); s.solve(sys, &st); });
    Solver cgs(SolverKind::BlockJacobiCG, 1e-12, 200);
    cgs.solve(sys, &st);
    const double cg_reuse = best_ms(5, [&] { cgs.solve(sys, &st); });
    std::printf("%8d %9zu %12.3f %12.3f %12.3f %12.3f %6d   (ms; residual %.1e)\n", n, sys.off.size(), first,
                reuse, cg, cg_reuse, st.cg_iterations, st.residual);
  }
  return 0;
}
