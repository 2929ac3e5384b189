// Energy terms of one block and one contact (formulation sections 1.1, 3 and 4).
// Every term is a quadratic Pi(D) = 1/2 D^T K D - F^T D that adds K to the matrix and F to the load.
#include "assembly/terms.h"

namespace dda {

// 1.1: u(x) = u_c + r x X + eps X, X = x - x_c; columns in the order of D, engineering shear.
Mat3x12 displacement_matrix(const Vec3& point, const Vec3& centroid) {
  const Vec3 d = point - centroid;
  const double X = d.x(), Y = d.y(), Z = d.z();
  Mat3x12 T;
  // clang-format off
  T << 1, 0, 0,  0,  Z, -Y,  X, 0, 0,  0,     Z / 2, Y / 2,
       0, 1, 0, -Z,  0,  X,  0, Y, 0,  Z / 2, 0,     X / 2,
       0, 0, 1,  Y, -X,  0,  0, 0, Z,  Y / 2, X / 2, 0;
  // clang-format on
  return T;
}

// 3.1: isotropic Hooke law in Voigt order; the shear diagonal is G because the strains are engineering.
Mat6 elastic_matrix(double youngs_modulus, double poisson_ratio) {
  const double nu = poisson_ratio;
  const double c = youngs_modulus / ((1 + nu) * (1 - 2 * nu));
  Mat6 E = Mat6::Zero();
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) E(a, b) = c * (a == b ? 1 - nu : nu);
  for (int a = 3; a < 6; ++a) E(a, a) = c * (1 - 2 * nu) / 2;
  return E;
}

// 3.5: rho int T^T T dV; the first moments vanish about the centroid, so only V and S enter.
Mat3 rotational_inertia(double density, const Mat3& S) {
  const double Sxx = S(0, 0), Syy = S(1, 1), Szz = S(2, 2);
  const double Sxy = 0.5 * (S(0, 1) + S(1, 0)), Syz = 0.5 * (S(1, 2) + S(2, 1)),
               Szx = 0.5 * (S(2, 0) + S(0, 2));
  Mat3 Ss;
  Ss << Sxx, Sxy, Szx, Sxy, Syy, Syz, Szx, Syz, Szz;
  return density * Mat3((Sxx + Syy + Szz) * Mat3::Identity() - Ss);
}

Mat12 mass_matrix(double density, double volume, const Mat3& S) {
  const double Sxx = S(0, 0), Syy = S(1, 1), Szz = S(2, 2);
  // symmetric parts of the off-diagonals, so a slightly unsymmetric S still gives a symmetric M
  const double Sxy = 0.5 * (S(0, 1) + S(1, 0)), Syz = 0.5 * (S(1, 2) + S(2, 1)),
               Szx = 0.5 * (S(2, 0) + S(0, 2));
  Mat12 M = Mat12::Zero();
  M.block<3, 3>(0, 0) = volume * Mat3::Identity();  // translation
  M.block<3, 3>(3, 3) = rotational_inertia(1.0, S);
  auto set = [&M](int i, int j, double v) { M(i, j) = v; M(j, i) = v; };
  // rotation-strain
  set(3, 7, -Syz); set(3, 8, Syz);  set(3, 9, (Syy - Szz) / 2);  set(3, 10, Sxy / 2);            set(3, 11, -Szx / 2);
  set(4, 6, Szx);  set(4, 8, -Szx); set(4, 9, -Sxy / 2);         set(4, 10, (Szz - Sxx) / 2);   set(4, 11, Syz / 2);
  set(5, 6, -Sxy); set(5, 7, Sxy);  set(5, 9, Szx / 2);          set(5, 10, -Syz / 2);          set(5, 11, (Sxx - Syy) / 2);
  // strain-strain
  set(6, 6, Sxx);  set(6, 10, Szx / 2); set(6, 11, Sxy / 2);
  set(7, 7, Syy);  set(7, 9, Syz / 2);  set(7, 11, Sxy / 2);
  set(8, 8, Szz);  set(8, 9, Syz / 2);  set(8, 10, Szx / 2);
  set(9, 9, (Syy + Szz) / 4);   set(9, 10, Sxy / 4);  set(9, 11, Szx / 4);
  set(10, 10, (Sxx + Szz) / 4); set(10, 11, Syz / 4);
  set(11, 11, (Sxx + Syy) / 4);
  return density * M;
}

// 3.1: Pi_e = V/2 eps^T E eps, eps = D[6:12].
void add_elastic(Mat12& K, double volume, const Mat6& E) { K.block<6, 6>(6, 6) += volume * E; }

// 3.2: the carried stress does work V sigma0 . eps.
void add_initial_stress(Vec12& F, double volume, const Vec6& stress) {
  F.segment<6>(6) -= volume * stress;
}

// 3.3: int X dV = 0 about the centroid, so only the translation rows receive V f.
void add_body_force(Vec12& F, double volume, const Vec3& force_density) {
  F.head<3>() += volume * force_density;
}

// 3.4: point load.
void add_point_load(Vec12& F, const Mat3x12& T, const Vec3& force) { F += T.transpose() * force; }

// 3.4: p_f/2 |T D - delta|^2.
void add_fixed_point(Mat12& K, Vec12& F, const Mat3x12& T, double penalty, const Vec3& delta) {
  K += penalty * T.transpose() * T;
  F += penalty * T.transpose() * delta;
}

// 3.6: constant acceleration over the step, a = 2/dt^2 D - 2/dt v0.
void add_inertia(Mat12& K, Vec12& F, const Mat12& M, const Vec12& v0, double dt) {
  K += (2.0 / (dt * dt)) * M;
  F += (2.0 / dt) * (M * v0);
}

// 4.2 (and 4.3 for E-E): p/2 (d0 + e D_i - g D_j)^2.
void add_normal_spring(PairTerms& t, const Row12& e, const Row12& g, double penalty, double d0) {
  t.Kii += penalty * e.transpose() * e;
  t.Kij -= penalty * e.transpose() * g;
  t.Kjj += penalty * g.transpose() * g;
  t.Fi -= penalty * d0 * e.transpose();
  t.Fj += penalty * d0 * g.transpose();
}

// k/2 |P (s0 + T_i D_i - T_j D_j)|^2; P symmetric and idempotent, so P^T P = P.
void add_projected_spring(PairTerms& t, const Mat3x12& Ti, const Mat3x12& Tj, const Mat3& P, double k,
                          const Vec3& s0) {
  const Eigen::Matrix<double, 12, 3> TiP = Ti.transpose() * P, TjP = Tj.transpose() * P;
  t.Kii += k * TiP * Ti;
  t.Kij -= k * TiP * Tj;
  t.Kjj += k * TjP * Tj;
  t.Fi -= k * TiP * s0;
  t.Fj += k * TjP * s0;
}

// 4.4: the tangent projector P_t = I - n n^T.
void add_shear_spring(PairTerms& t, const Mat3x12& Ti, const Mat3x12& Tj, const Vec3& normal,
                      double shear_stiffness, const Vec3& s0) {
  const Vec3 n = normal.normalized();
  add_projected_spring(t, Ti, Tj, Mat3::Identity() - n * n.transpose(), shear_stiffness, s0);
}

// 4.5: friction of magnitude F_f against the slip direction t of i relative to j, as a pair of point loads.
void add_friction(PairTerms& t, const Mat3x12& Ti, const Mat3x12& Tj, const Vec3& slide_dir,
                  double friction_force) {
  t.Fi -= friction_force * Ti.transpose() * slide_dir;
  t.Fj += friction_force * Tj.transpose() * slide_dir;
}

}  // namespace dda
