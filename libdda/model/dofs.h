#pragma once
// The vector and matrix types of a block's 12 DDA unknowns (formulation 1.1):
// D = [u_c v_c w_c | r_x r_y r_z | e_x e_y e_z | g_yz g_zx g_xy] (engineering shear strains),
// and of stresses and strains in Voigt order. Plain types shared by the terms, the solver, the
// step and the results formats.
#include <Eigen/Dense>

#include "geom/polyhedron.h"

namespace dda {

using Mat12 = Eigen::Matrix<double, 12, 12>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat3x12 = Eigen::Matrix<double, 3, 12>;
using Row12 = Eigen::Matrix<double, 1, 12>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;  // Voigt [s_x s_y s_z t_yz t_zx t_xy], tension positive

/// How many of the 12 unknowns a block carries (run control block_model, docs/run-control.md):
/// deformable all 12; rigid the leading 6 (translation of the centroid, rotation about it; its
/// strains are held at 0); fixed none (it does not move: an obstacle, like the terrain).
enum class BlockModel { Deformable, Rigid, Fixed };
inline int block_unknowns(BlockModel m) { return m == BlockModel::Deformable ? 12 : m == BlockModel::Rigid ? 6 : 0; }

}  // namespace dda
