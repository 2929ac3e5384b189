#pragma once
// The normal dashpot of contacts between materials with a coefficient of restitution below 1
// (ContactProperties::restitution; docs/obstacles.md, "Impacts").
//
// DDA's penalty contact is an elastic spring: what an impact stores in it, the next steps give
// back, and only the time integration's loss (1/2 k (increment)^2 per step, omega dt ~ 0.1 for an
// impact spring) and the blocks' strain damping take some away, so a block that strikes a wall
// flat-on leaves it at about 0.6 of its approach speed, a figure set by dt and k, not by the
// materials. A pair with e_n < 1 gets a dashpot parallel to its normal spring, the linear
// spring-dashpot of the DEM (Cundall and Strack 1979; the no-tension restitution of Schwager and
// Poeschel 2007), so that the energy an impact loses is a property of the pair.
#include <vector>

#include "sim/step.h"

namespace dda {

/// The damping ratio zeta of a linear spring-dashpot contact that carries no tension (it lets go
/// when spring plus dashpot would pull) whose impact gives back the fraction e of the approach
/// speed: 0 for e = 1; 100 for e = 0 (which gives back 2.5e-5: the block stops in one step).
double restitution_damping_ratio(double e);

/// Stage "contact damping", after choose_contact_stiffness: for every contact of a pair with
/// PairLaw::damping_ratio zeta > 0, the dashpot c = damper sqrt(k), damper = 2 zeta sqrt(m / n),
/// k the contact's normal spring, m the translational mass of the block (the reduced mass of two
/// blocks; an obstacle and the terrain are fixed) and n the number of contacts of that pair of
/// bodies this step (n springs of k under a face act as one of n k on the block), and the normal
/// velocity n . (v_i - v_j) of the contact points' rigid-body motion at the start of the step.
/// A no-op when no pair has a dashpot.
///
/// The dashpot acts on the blocks' rigid-body motion (translation and rotation rows) only: its
/// force on i is -c v1_n n with v1_n = 2 g D / dt - v0_n (formulation 3.6), g the normal row of
/// the contact point's rigid displacement. On the strain rows it would fight the block's own
/// elastic vibration at the face (a deformable block held against a wall by a stiff dashpot
/// flipped its face velocity every step and the open-close loop chattered down to 1e-7 s).
void choose_contact_damping(const std::vector<ContactRecord>& contacts, std::vector<ContactTrial>& trials,
                            const std::vector<BlockState>& blocks, const StepParams& p);

/// Assembles the dashpots of the closed contacts of a try: each a spring of 2 c / dt on g D
/// with its rest at v0_n dt / 2. Nothing when dt = 0 (static steps).
void add_contact_dashpots(BlockSystem& sys, const std::vector<BlockState>& blocks,
                          const std::vector<ContactRecord>& contacts, const std::vector<ContactTrial>& trials,
                          const StepParams& p, double dt);

/// The dashpot's normal force on i (N, compression positive) at the solution D of a try of
/// p.step_dt, for the contact's spring k; 0 without a dashpot or in a static step.
double dashpot_force(const ContactRecord& c, const ContactTrial& t, double k, const std::vector<BlockState>& blocks,
                     const Eigen::VectorXd& D, const StepParams& p);

/// The work the dashpot takes out of the blocks in the accepted step (J), and its force in *force.
double dashpot_work(const ContactRecord& c, const ContactTrial& t, double k, const std::vector<BlockState>& blocks,
                    const Eigen::VectorXd& D, const StepParams& p, double* force);

}  // namespace dda
