#pragma once
// Energy accounting (J). Kinetic, gravitational potential and elastic strain energy are state
// functions of the blocks; the contact spring energy is that of the last accepted step; friction
// and damping dissipation are accumulated over the run.
#include <vector>

#include "sim/block_state.h"

namespace dda {

struct Energies {
  double kinetic = 0;          // 1/2 v^T M v (translation, rotation and strain rates)
  double potential = 0;        // -sum m g . x_c (zero at z = 0 for g along -z)
  double elastic = 0;          // sum 1/2 V sigma^T E^-1 sigma
  double contact = 0;          // normal and shear springs of closed contacts
  double friction = 0;         // dissipated by sliding friction since the start
  double damping = 0;          // removed by a dynamic ratio below 1 since the start
  /// Dissipated by the time integration since the start. DDA's step (x1 = x0 + v0 dt + a1 dt^2/2,
  /// v1 = v0 + a1 dt) evaluates every spring force at the end of the step, so each step a spring
  /// of stiffness k loses exactly 1/2 k (increment)^2: contact springs and block elasticity.
  double integration = 0;
  /// Work put into the blocks by the ground motion's inertial load -m a_g since the start
  /// (docs/ground-motion.md); an input, so the total subtracts it (0 without ground motion).
  double ground_input = 0;
  double total() const { return kinetic + potential + elastic + contact + friction + damping + integration - ground_input; }
};

double kinetic_energy(const BlockState& b);
double potential_energy(const BlockState& b, const Vec3& gravity);
double strain_energy(const BlockState& b);
/// Energy the step D takes out of block b's elasticity: 1/2 V eps_D^T E eps_D (see `integration`).
double elastic_integration_loss(const BlockState& b, const Vec12& D);
/// Kinetic, potential and elastic parts summed over blocks (the other parts left 0).
Energies block_energies(const std::vector<BlockState>& blocks, const Vec3& gravity);

}  // namespace dda
