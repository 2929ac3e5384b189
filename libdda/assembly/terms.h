#pragma once
// One function per energy term of one block (formulation section 3-4): 12x12 sub-matrices and
// 12-vectors, each a quadratic Pi(D) = 1/2 D^T K D - F^T D that adds K and F to K D = F.
// D = [u_c v_c w_c | r_x r_y r_z | e_x e_y e_z | g_yz g_zx g_xy] (engineering shear strains).
#include <Eigen/Dense>

#include "geom/polyhedron.h"
#include "model/dofs.h"

namespace dda {

/// T_i(x) of formulation 1.1: the displacement at `point` of a block with centroid `centroid`.
Mat3x12 displacement_matrix(const Vec3& point, const Vec3& centroid);

/// Isotropic elasticity matrix in Voigt order with engineering shear (formulation 3.1).
Mat6 elastic_matrix(double youngs_modulus, double poisson_ratio);

/// M = rho int T^T T dV from the volume and second moments about the centroid (3.5).
Mat12 mass_matrix(double density, double volume, const Mat3& second_moments);
/// M's rotation block: the inertia tensor about the centroid, rho (tr(S) I - S), S symmetrised.
Mat3 rotational_inertia(double density, const Mat3& second_moments);

void add_elastic(Mat12& K, double volume, const Mat6& E);                   // 3.1
void add_initial_stress(Vec12& F, double volume, const Vec6& stress);       // 3.2
void add_body_force(Vec12& F, double volume, const Vec3& force_density);    // 3.3, rho g
void add_point_load(Vec12& F, const Mat3x12& T, const Vec3& force);         // 3.4
/// Fixed point penalty spring pulling T D towards delta (3.4).
void add_fixed_point(Mat12& K, Vec12& F, const Mat3x12& T, double penalty, const Vec3& delta);
/// Constant-acceleration inertia (3.6): K += 2/dt^2 M, F += 2/dt M v0.
void add_inertia(Mat12& K, Vec12& F, const Mat12& M, const Vec12& v0, double dt);

/// The four sub-matrices and two load vectors one contact adds between blocks i and j.
/// For a contact with the fixed terrain only Kii and Fi are used (formulation 4.6).
struct PairTerms {
  Mat12 Kii = Mat12::Zero(), Kij = Mat12::Zero(), Kjj = Mat12::Zero();
  Vec12 Fi = Vec12::Zero(), Fj = Vec12::Zero();
};

/// Normal spring p/2 d(D)^2 with d = d0 + e D_i - g D_j (4.1-4.3). e = n^T T_i(x_i), g = n^T T_j(x_j).
void add_normal_spring(PairTerms& t, const Row12& e, const Row12& g, double penalty, double d0);
/// Spring k/2 |P (s0 + T_i D_i - T_j D_j)|^2 along the directions a symmetric projector P keeps.
void add_projected_spring(PairTerms& t, const Mat3x12& Ti, const Mat3x12& Tj, const Mat3& P, double stiffness,
                          const Vec3& s0);
/// Shear spring k_s/2 |P_t (s0 + T_i D_i - T_j D_j)|^2 (4.4): the projected spring with P_t = I - n n^T.
void add_shear_spring(PairTerms& t, const Mat3x12& Ti, const Mat3x12& Tj, const Vec3& normal,
                      double shear_stiffness, const Vec3& s0);
/// Friction pair: F_i -= F_f T_i^T t, F_j += F_f T_j^T t (4.5).
void add_friction(PairTerms& t, const Mat3x12& Ti, const Mat3x12& Tj, const Vec3& slide_dir,
                  double friction_force);

}  // namespace dda
