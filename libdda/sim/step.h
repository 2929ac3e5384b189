#pragma once
// The stages of one DDA time step over plain data (ARCHITECTURE.md "The step"; formulation 3-5).
// Simulation::step (sim/simulation.h) calls them top to bottom:
//   detect contacts -> match records -> open-close { assemble -> solve -> update_contact_states }
//   -> (cut dt and redo if needed) -> apply increments, velocities, contact history, energies.
#include <vector>

#include "contact/contact.h"
#include "sim/block_state.h"
#include "sim/contact_law.h"
#include "solve/block_system.h"

namespace dda {

/// The joint properties of contacts between one pair of materials, resolved for the run
/// (BLK `contact A B`, run control `contact A B ...`; sim/simulation.cpp resolve_params).
struct PairLaw {
  double penalty = 1e9;          // p, N/m
  double shear_stiffness = 1e9;  // k_s, N/m
  double tan_phi = 0;
  double cohesion = 0;           // Pa
  /// Damping ratio zeta of the normal dashpot (restitution_damping_ratio of the pair's e_n);
  /// 0 = none, the elastic spring (choose_contact_damping).
  double damping_ratio = 0;
};

/// The physical settings one step uses, resolved from the scene and the run control.
struct StepParams {
  Vec3 gravity = Vec3(0, 0, -9.81);
  /// The ground's mean acceleration over the step (model/ground_motion.h): every block carries
  /// the inertial load -m a_g of the terrain's frame besides its weight m g.
  Vec3 ground_acceleration = Vec3::Zero();
  double penalty = 1e9;          // p, N/m
  double shear_stiffness = 1e9;  // k_s, N/m
  double tan_phi = 0;            // tan(friction angle)
  double cohesion = 0;           // Pa
  double fixed_point_penalty = 1e10;  // N/m
  double dynamic_ratio = 1;      // k_d
  int open_close_limit = 6;
  /// Tolerances are fractions of each contact's own CTL (ContactGeometry::ctl, the pair's: blocks
  /// of different sizes each have theirs); `contact_tolerance` stands in where a contact has none.
  double contact_tolerance = 0;  // m
  double band_ratio = 1e-6;      // open/close band: open when d > band, close when d < -band
  double max_penetration_ratio = 0;  // a penetration beyond this fraction of CTL redoes the step (0 = off)
  /// Impact stiffness (choose_contact_stiffness): a contact that closes at normal speed v is
  /// stopped within half the penetration limit. Off: every contact uses p (the paper's single k).
  bool impact_stiffness = false;
  double max_stiffness_ratio = 1000;  // impact stiffness at most this times p
  /// The try's time step (s), set by Simulation::open_close for the normal dashpots
  /// (choose_contact_damping); 0 (static steps, the settle) = no dashpot.
  double step_dt = 0;
  /// Damping ratio of the blocks' deformation modes (stiffness-proportional on the strain rows).
  double strain_damping = 0;
  bool stick = false;  // every closed contact sticks, whatever its shear (FrictionLaw::stick)
  /// Force consistency of the open-close loop (FrictionLaw::tolerance): relative to the cone.
  double friction_tolerance = 1e-3;
  /// Contact properties per pair of materials. Empty `pair_law`: every contact uses penalty,
  /// shear_stiffness, tan_phi and cohesion above (one set). Else the contact of bodies of
  /// materials a and b uses laws[pair_law[a * materials + b]] (symmetric); body_material holds the
  /// landslide blocks' materials, then the obstacles' (Scene::obstacles).
  std::vector<PairLaw> laws;
  std::vector<int> pair_law;
  int materials = 0;
  std::vector<int> body_material;
  int terrain_material = 0;
  /// Threads of the step's loops (util/parallel.h); results do not depend on it.
  int threads = 1;
};

/// Scratch of `assemble`, reused from call to call (owned by the caller, e.g. the Simulation):
/// the closed contacts, their folded springs, each block's closed contacts in contact order and
/// the runs of contacts that fold into one off-diagonal block.
struct AssemblyWorkspace {
  std::vector<int> closed;       // indices of the closed contacts, in contact order
  std::vector<Mat3> C;           // per closed contact: folded spring stiffness
  std::vector<Vec3> f;           // and load
  std::vector<int> block_start;  // per block, into block_terms
  std::vector<int> block_terms;  // 2 q + side: closed contact q acts on the block as i (0) or j (1)
  std::vector<int> cursor;
  struct Run { int i, j, first, last; };  // off-diagonal (i, j): pair_contacts[first, last)
  std::vector<Run> runs;
  std::vector<int> pair_contacts;  // closed contacts between two blocks, in contact order
};

/// The joint properties of a contact: its pair of materials' (StepParams::laws) or the run's one set.
inline PairLaw law_of(const ContactRecord& c, const StepParams& p) {
  if (p.pair_law.empty()) return PairLaw{p.penalty, p.shear_stiffness, p.tan_phi, p.cohesion};
  const int a = p.body_material[static_cast<size_t>(c.geom.block_i)];
  const int b = c.geom.block_j >= 0 ? p.body_material[static_cast<size_t>(c.geom.block_j)] : p.terrain_material;
  return p.laws[static_cast<size_t>(p.pair_law[static_cast<size_t>(a * p.materials + b)])];
}

/// Whether contact partner j is a landslide block (has unknowns): not the terrain (kTerrain) and
/// not an obstacle (indices from blocks.size() on: fixed blocks, Scene::obstacles).
inline bool movable_partner(const ContactGeometry& g, size_t blocks) {
  return g.block_j >= 0 && static_cast<size_t>(g.block_j) < blocks;
}

/// C of the strain-rate damping of block b (6x6, on the strain unknowns): damping ratio `ratio` at
/// the block's lowest normal-strain frequency. The force is -C times the end-of-step strain rate.
Mat6 strain_damping_matrix(const BlockState& b, double ratio);

/// A contact's tolerance, band, penetration limit and impact depth (m).
inline double contact_ctl(const ContactRecord& c, const StepParams& p) {
  return c.geom.ctl > 0 ? c.geom.ctl : p.contact_tolerance;
}
inline double contact_band(const ContactRecord& c, const StepParams& p) { return p.band_ratio * contact_ctl(c, p); }
/// The band of the smallest tolerance: what new records are matched with (contact/records.h).
inline double smallest_band(const StepParams& p) { return p.band_ratio * p.contact_tolerance; }
inline double penetration_limit(const ContactRecord& c, const StepParams& p) {
  return p.max_penetration_ratio * contact_ctl(c, p);
}
inline double impact_depth(const ContactRecord& c, const StepParams& p) {
  return p.impact_stiffness ? 0.5 * penetration_limit(c, p) : 0.0;
}

/// The friction law of the run's one set of contact properties (sim/contact_law.h).
FrictionLaw friction_law(const StepParams& p);
/// The friction law of one pair of materials.
FrictionLaw friction_law(const StepParams& p, const PairLaw& law);

/// The normal spring stiffness of a contact in a try: its own (impact stiffness) or the run's p.
inline double normal_stiffness(const ContactTrial& t, const StepParams& p) {
  return t.stiffness > 0 ? t.stiffness : p.penalty;
}
inline double normal_stiffness(const ContactTrial& t, const PairLaw& law) {
  return t.stiffness > 0 ? t.stiffness : law.penalty;
}

/// Every contact's state at the start of a try, from the history it ended the last step with.
std::vector<ContactTrial> start_trials(const std::vector<ContactRecord>& contacts, const StepParams& p);
/// The same into `trials` (its storage reused).
void start_trials(const std::vector<ContactRecord>& contacts, const StepParams& p, std::vector<ContactTrial>& trials);

/// A fixed or loaded point that moves with its block.
struct TrackedPoint {
  int block = 0;
  Vec3 original = Vec3::Zero();  // position at the start of the run
  Vec3 current = Vec3::Zero();   // position at the start of the step
  Vec3 force = Vec3::Zero();     // point loads only (N)
};

/// Stage "assemble": every block term (elastic, initial stress, body force, point loads, inertia,
/// fixed points) and every closed contact of the try (normal spring; shear spring if locked; if
/// sliding, the friction load mu N t and the sideways tangent of sim/contact_law.h). Terrain
/// contacts add only to the block's own sub-matrix (formulation 4.6). Each contact's springs are
/// folded into one 3x3 stiffness C (p n n^T + k_s P_t, or p n n^T + k_side (P_t - t t^T)), so
/// K_ii += T_i^T C T_i costs one product, and terrain contacts build no K_ij / K_jj at all.
/// `dt` = 0 assembles no inertia (the start-of-run equilibrium, sim/settle.h, adds its own).
void assemble(BlockSystem& sys, const std::vector<BlockState>& blocks, const std::vector<ContactRecord>& contacts,
              const std::vector<ContactTrial>& trials, const std::vector<TrackedPoint>& fixed,
              const std::vector<TrackedPoint>& loads, const StepParams& p, double dt);
/// The same with the caller's scratch, on p.threads threads: the terms of every block, every
/// contact and every off-diagonal block computed in parallel, each sum of K_ii, F_i and K_ij
/// taken in contact order (bit-identical to the serial loop for any thread count).
void assemble(BlockSystem& sys, const std::vector<BlockState>& blocks, const std::vector<ContactRecord>& contacts,
              const std::vector<ContactTrial>& trials, const std::vector<TrackedPoint>& fixed,
              const std::vector<TrackedPoint>& loads, const StepParams& p, double dt, AssemblyWorkspace& ws);
/// Reference for `assemble`: every contact term through the separate functions of
/// assembly/terms.h (add_normal_spring, add_shear_spring, add_projected_spring, add_friction).
void assemble_reference(BlockSystem& sys, const std::vector<BlockState>& blocks,
                        const std::vector<ContactRecord>& contacts, const std::vector<ContactTrial>& trials,
                        const std::vector<TrackedPoint>& fixed, const std::vector<TrackedPoint>& loads,
                        const StepParams& p, double dt);

/// The kinematics of one contact for a trial solution D (formulation 4.1-4.4).
struct ContactEval {
  double d = 0;              // signed normal distance after the step (negative = penetrating)
  Vec3 relative = Vec3::Zero();  // T_i D_i - T_j D_j at the contact points
  Vec3 slip = Vec3::Zero();      // tangential part of `relative`
  Vec3 shear = Vec3::Zero();     // P_t (s0 + relative): the trial shear elongation (sticking)
};
ContactEval evaluate_contact(const ContactRecord& c, const std::vector<BlockState>& blocks, const Eigen::VectorXd& D);

/// Stage "contact stiffness" (docs/departures.md): a penalty spring p stops a mass m arriving at
/// normal speed v within v sqrt(m / p), whatever dt. For every contact that was open at the end of
/// the last step (or is new), k = clamp(m v^2 / impact_depth^2, p, max_stiffness_ratio p),
/// with v the approach speed of the contact points at the start of the step and m the
/// translational mass (reduced mass for two blocks; the terrain is fixed). A contact closed at
/// the end of the last step keeps its k, so each closed period is one linear spring and conserves
/// energy. This stage sets k for the contacts that start the step closed; update_contact_states
/// sets it (from the same start-of-step velocities) for those that close during the step. A no-op
/// when impact_stiffness is off.
void choose_contact_stiffness(const std::vector<ContactRecord>& contacts, std::vector<ContactTrial>& trials,
                              const std::vector<BlockState>& blocks, const StepParams& p);

/// Stage "struck contacts" (docs/departures.md, "Impact stiffness"): a contact that starts the
/// step closed keeps its k, but a blow from elsewhere (another block striking the block, a fast
/// rotation) can drive it at a speed its spring cannot stop within the impact depth: a rigid block
/// resting on its p springs and struck at 15 m/s sinks v sqrt(m / p) = 0.18 m. When the closed
/// spring's depth now plus its stopping distance, delta + v sqrt(m / k), exceeds impact_depth, k
/// rises to m v^2 / b^2 (b the depth budget left, at least a quarter of impact_depth; at most
/// max_stiffness_ratio p) with its force kept: the spring's rest point moves by delta (1 - k/k')
/// into `found_depth` (records.h: that overlap is released without force), and the spring energy
/// this takes, 1/2 k delta^2 (1 - k / k'), is returned (booked as integration loss). Same
/// approach speed and mass as the impact rule. Only contacts with a rigid (or fixed) block: a
/// deformable block takes part of a blow in its strains, and a pair of deformable blocks keeps
/// the spring it closed with. A no-op when impact_stiffness is off.
double stiffen_struck_contacts(std::vector<ContactRecord>& contacts, std::vector<ContactTrial>& trials,
                               const std::vector<BlockState>& blocks, const StepParams& p);

/// Stage "update states": after a solve, closed contacts that pull open, open ones that
/// penetrate close (locked, fresh shear spring), and every closed contact goes through the
/// Mohr-Coulomb return mapping (sim/contact_law.h). `changes` counts the contacts whose force in
/// this solve disagrees with the law at its solution (opened, closed, or a shear force off the
/// law by more than the friction tolerance): the loop has converged when it is 0.
struct StateUpdate {
  int changes = 0;
  double max_penetration = 0;  // largest -d over contacts that are closed after the update (m)
  double penetration_excess = 0;  // largest -d / penetration_limit over them (> 1: too deep)
  double max_displacement = 0;  // largest vertex displacement of this D (max_vertex_displacement)
};
/// `reach` is vertex_reach of D (an open contact farther than the two blocks' reach cannot close).
StateUpdate update_contact_states(const std::vector<ContactRecord>& contacts, std::vector<ContactTrial>& trials,
                                  const std::vector<BlockState>& blocks, const Eigen::VectorXd& D,
                                  const std::vector<double>& reach, const StepParams& p);

/// Per block, the largest displacement of its vertices under the step map of D (m): no point of
/// the block moves further (the map is affine).
/// On `threads` threads (one block each; the same values for any count).
void vertex_reach(const std::vector<BlockState>& blocks, const Eigen::VectorXd& D, std::vector<double>& reach,
                  int threads = 1);
/// Largest vertex displacement of the step map of D over all blocks (m).
double max_vertex_displacement(const std::vector<BlockState>& blocks, const Eigen::VectorXd& D);

/// The energy stored in the springs of the records that start a step closed (J): 1/2 k d0^2 (k the
/// record's spring, the run's penalty if it has none yet) + 1/2 k_s |shear|^2, the same terms
/// update_contact_history takes a step's work from. After the start-of-run equilibrium the run's
/// contacts are re-found in the settled geometry, so this, not the last static step's springs, is
/// the contact energy the run starts with.
double closed_spring_energy(const std::vector<ContactRecord>& contacts, const StepParams& p);

/// Stage "update contact history" after a converged step: each record's history becomes what the
/// law gives at the accepted solution (state, N, elastic shear elongation, impact stiffness).
/// Returns the friction work of this step, mu N |plastic slip| (J); adds the spring energy stored
/// in closed contacts to *spring_energy and the springs' loss to the time integration,
/// 1/2 k_n (d - d0)^2 + 1/2 k_s |s_new - s0|^2, to *integration_loss, and the normal dashpots'
/// work (choose_contact_damping) to *damping_work.
double update_contact_history(std::vector<ContactRecord>& contacts, const std::vector<ContactTrial>& trials,
                              const std::vector<BlockState>& blocks, const Eigen::VectorXd& D,
                              const StepParams& p, double* spring_energy, double* integration_loss = nullptr,
                              double* damping_work = nullptr);

/// Stage "update geometry and velocity": moves every block (exact rotation), accumulates stress,
/// v1 = 2 D / dt - v0, then v0(next) = k_d v1. Also moves the tracked points with their blocks.
void update_blocks(std::vector<BlockState>& blocks, const std::vector<std::vector<TrackedPoint>*>& points,
                   const Eigen::VectorXd& D, double dt, double dynamic_ratio);
/// Scratch of update_blocks, reused from step to step (owned by the caller).
struct BlockUpdateScratch {
  Eigen::VectorXd D;
  std::vector<Vec3> momentum;
  std::vector<Vec12> v1;
};
/// The same with the caller's scratch, one block per item on `threads` threads (same results).
void update_blocks(std::vector<BlockState>& blocks, const std::vector<std::vector<TrackedPoint>*>& points,
                   const Eigen::VectorXd& D, double dt, double dynamic_ratio, BlockUpdateScratch& scratch,
                   int threads);

/// Moves every block and its tracked points by D (exact rotation, stress += E eps); velocities
/// are not touched.
void move_blocks(std::vector<BlockState>& blocks, const std::vector<std::vector<TrackedPoint>*>& points,
                 const Eigen::VectorXd& D, int threads = 1);

/// The start-of-run equilibrium's stand-in for inertia (sim/simulation.h settle): factor_i M_i on
/// the translation and rotation rows of block i.
void add_settle_regularization(BlockSystem& sys, const std::vector<BlockState>& blocks,
                               const std::vector<double>& factor);

/// Projects a carried shear history onto the tangent plane of the (re-detected) normal.
void project_shear_history(std::vector<ContactRecord>& contacts);

}  // namespace dda
