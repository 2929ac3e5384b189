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

}  // namespace dda
