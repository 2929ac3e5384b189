#include "sim/energy.h"

#include "assembly/terms.h"  // mass_matrix

namespace dda {

double kinetic_energy(const BlockState& b) {
  const Mat12 M = mass_matrix(b.density, b.mass.volume, b.mass.second_moments);
  return 0.5 * b.velocity.dot(M * b.velocity);
}

double potential_energy(const BlockState& b, const Vec3& gravity) {
  return -b.density * b.mass.volume * gravity.dot(b.mass.centroid);
}

double strain_energy(const BlockState& b) {
  if (b.stress.isZero(0)) return 0;
  const Vec6 eps = b.elasticity.ldlt().solve(b.stress);
  return 0.5 * b.mass.volume * b.stress.dot(eps);
}

double elastic_integration_loss(const BlockState& b, const Vec12& D) {
  const Vec6 eps = D.segment<6>(6);
  return 0.5 * b.mass.volume * eps.dot(b.elasticity * eps);
}

Energies block_energies(const std::vector<BlockState>& blocks, const Vec3& gravity) {
  Energies e;
  for (const BlockState& b : blocks) {
    e.kinetic += kinetic_energy(b);
    e.potential += potential_energy(b, gravity);
    e.elastic += strain_energy(b);
  }
  return e;
}

}  // namespace dda
