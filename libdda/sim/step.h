#pragma once
// The stages of one DDA time step over plain data (ARCHITECTURE.md "The step"; formulation 3-5).
// Simulation::step (sim/simulation.h) calls them top to bottom:
//   detect contacts -> match records -> open-close { assemble -> solve -> update_contact_states }
//   -> (cut dt and redo if needed) -> apply increments, velocities, contact history, energies.
#include <vector>

#include "contact/contact.h"
#include "sim/block_state.h"
#include "solve/block_system.h"

namespace dda {

/// The physical settings one step uses, resolved from the scene and the run control.
struct StepParams {
  Vec3 gravity = Vec3(0, 0, -9.81);
  double penalty = 1e9;          // p, N/m
  double shear_stiffness = 1e9;  // k_s, N/m
  double tan_phi = 0;            // tan(friction angle)
  double cohesion = 0;           // Pa
  double fixed_point_penalty = 1e10;  // N/m
  double dynamic_ratio = 1;      // k_d
  int open_close_limit = 6;
  double close_tolerance = 0;    // an open contact closes when d < -close_tolerance (m)
  double open_tolerance = 0;     // a closed contact opens when d > open_tolerance (m)
  double max_penetration = 0;    // m; a larger penetration after the loop redoes the step (0 = off)
  double max_displacement = 0;   // m; a larger vertex displacement redoes the step (0 = off)
  /// m; impact stiffness target (choose_contact_stiffness): a contact that closes at normal speed
  /// v is stopped within about this depth. 0 = every contact uses p (the paper's single k).
  double impact_penetration = 0;
  double max_stiffness_ratio = 1000;  // impact stiffness at most this times p
};

/// The normal spring stiffness of a contact: its own (impact stiffness) or the run's penalty p.
inline double normal_stiffness(const ContactRecord& c, const StepParams& p) {
  return c.stiffness > 0 ? c.stiffness : p.penalty;
}

/// A fixed or loaded point that moves with its block.
struct TrackedPoint {
  int block = 0;
  Vec3 original = Vec3::Zero();  // position at the start of the run
  Vec3 current = Vec3::Zero();   // position at the start of the step
  Vec3 force = Vec3::Zero();     // point loads only (N)
};

/// Stage "assemble": every block term (elastic, initial stress, body force, point loads, inertia,
/// fixed points) and every closed contact (normal spring; shear spring if locked, friction pair
/// if sliding). Terrain contacts add only to the block's own sub-matrix (formulation 4.6).
/// Each contact's normal and shear springs are folded into one 3x3 stiffness C = p n n^T + k_s P_t,
/// so K_ii += T_i^T C T_i costs one product, and terrain contacts build no K_ij / K_jj at all.
void assemble(BlockSystem& sys, const std::vector<BlockState>& blocks,
              const std::vector<ContactRecord>& contacts, const std::vector<TrackedPoint>& fixed,
              const std::vector<TrackedPoint>& loads, const StepParams& p, double dt);
/// Reference for `assemble`: every contact term through the separate functions of
/// assembly/terms.h (add_normal_spring, add_shear_spring, add_friction). Same K and F.
void assemble_reference(BlockSystem& sys, const std::vector<BlockState>& blocks,
                        const std::vector<ContactRecord>& contacts, const std::vector<TrackedPoint>& fixed,
                        const std::vector<TrackedPoint>& loads, const StepParams& p, double dt);

/// The kinematics of one contact for a trial solution D (formulation 4.1-4.4).
struct ContactEval {
  double d = 0;              // signed normal distance after the step (negative = penetrating)
  Vec3 relative = Vec3::Zero();  // T_i D_i - T_j D_j at the contact points
  Vec3 slip = Vec3::Zero();      // tangential part of `relative`
  Vec3 shear = Vec3::Zero();     // P_t (s0 + relative): shear spring elongation if locked
  double normal_force = 0;   // -k d with k = normal_stiffness (compression positive)
};
ContactEval evaluate_contact(const ContactRecord& c, const std::vector<BlockState>& blocks,
                             const Eigen::VectorXd& D, const StepParams& p);

/// Stage "contact stiffness" (docs/departures.md): a penalty spring p stops a mass m arriving at
/// normal speed v within v sqrt(m / p), whatever dt. For every contact that was open at the end of
/// the last step (or is new), k = clamp(m v^2 / impact_penetration^2, p, max_stiffness_ratio p),
/// with v the approach speed of the contact points at the start of the step and m the
/// translational mass (reduced mass for two blocks; the terrain is fixed). A contact closed at
/// the end of the last step keeps its k, so each closed period is one linear spring and conserves
/// energy. This stage sets k for the contacts that start the step closed; update_contact_states
/// sets it (from the same start-of-step velocities) for those that close during the step. A no-op
/// when impact_penetration is 0.
void choose_contact_stiffness(std::vector<ContactRecord>& contacts, const std::vector<BlockState>& blocks,
                              const StepParams& p);

/// Stage "update states": Mohr-Coulomb (formulation 5) with the sliding direction rule of 4.5.
/// Returns the number of contacts whose state changed; also updates N and t of each record.
struct StateUpdate {
  int changes = 0;
  double max_penetration = 0;  // largest -d over contacts that are closed after the update (m)
  double max_displacement = 0;  // largest vertex displacement of this D (max_vertex_displacement)
};
/// `slip_flips` (optional, one entry per contact, zeroed at the start of each try at a step)
/// counts locked <-> sliding switches: after kMaxSlipFlips in one try a contact keeps its closed
/// state for the rest of the try (stick-slip chatter at zero relative velocity; docs/departures.md).
constexpr int kMaxSlipFlips = 2;
StateUpdate update_contact_states(std::vector<ContactRecord>& contacts,
                                  const std::vector<BlockState>& blocks, const Eigen::VectorXd& D,
                                  const StepParams& p, std::vector<std::uint8_t>* slip_flips = nullptr);

/// Per block, the largest displacement of its vertices under the step map of D (m): no point of
/// the block moves further (the map is affine).
void vertex_reach(const std::vector<BlockState>& blocks, const Eigen::VectorXd& D, std::vector<double>& reach);
/// Largest vertex displacement of the step map of D over all blocks (m).
double max_vertex_displacement(const std::vector<BlockState>& blocks, const Eigen::VectorXd& D);

/// Stage "update contact history" after a converged step: shear history s0 of locked contacts
/// accumulates, sliding and open ones release it; returns the friction work of this step (J),
/// adds the spring energy stored in closed contacts to *spring_energy and the springs' loss to
/// the time integration, 1/2 k_n (d - d0)^2 + 1/2 k_s |slip|^2 (locked), to *integration_loss.
double update_contact_history(std::vector<ContactRecord>& contacts,
                              const std::vector<BlockState>& blocks, const Eigen::VectorXd& D,
                              const StepParams& p, double* spring_energy, double* integration_loss = nullptr);

/// Stage "update geometry and velocity": moves every block (exact rotation), accumulates stress,
/// v1 = 2 D / dt - v0, then v0(next) = k_d v1. Also moves the tracked points with their blocks.
void update_blocks(std::vector<BlockState>& blocks, const std::vector<std::vector<TrackedPoint>*>& points,
                   const Eigen::VectorXd& D, double dt, double dynamic_ratio);

/// Projects a carried shear history onto the tangent plane of the (re-detected) normal.
void project_shear_history(std::vector<ContactRecord>& contacts);

}  // namespace dda
