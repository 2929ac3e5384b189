#pragma once
// The moving state of one landslide block between time steps: its current shape and mass
// properties, velocity, accumulated stress and accumulated rotation. Plain data; the step
// (sim/step.h) reads it and writes a new one after each converged step.
#include <vector>

#include "model/dofs.h"
#include "geom/polyhedron.h"
#include "model/run_control.h"
#include "model/scene.h"

namespace dda {

struct BlockState {
  Polyhedron shape;             // current vertices (model coordinates), faces unchanged
  MassProperties mass;          // of `shape`
  double density = 0;           // kg/m^3, of the current volume (the mass stays constant)
  Mat6 elasticity = Mat6::Zero();  // E of formulation 3.1
  Vec12 velocity = Vec12::Zero();  // v0 for the next step (already times the dynamic ratio)
  Vec6 stress = Vec6::Zero();      // accumulated stress, Voigt, tension positive (Pa)
  Mat3 rotation = Mat3::Identity();  // accumulated rigid rotation since the start of the run
  Vec3 initial_centroid = Vec3::Zero();
  Vec12 last_step = Vec12::Zero();   // D of the last accepted step
  /// Taken out of the run (it left the terrain, run control off_terrain remove): it stays where it
  /// is, at rest, with no loads and no contacts.
  bool removed = false;
  /// Its unknowns (model/dofs.h): resolved from the run control at the start of a run
  /// (Simulation), not part of a checkpoint.
  BlockModel model = BlockModel::Deformable;
};

/// The block states at the start of a run (zero stress; at rest unless the scene gives a block an initial velocity).
std::vector<BlockState> initial_block_states(const Scene& scene);

/// A block's size: the largest extent of its bounding box (m).
double block_box_size(const Polyhedron& shape);

/// The unknowns of every block under run control `block_model` (docs/run-control.md):
/// `deformable` 12 each, `rigid` 6 each, `auto` per block: rigid when the block is at least
/// kAutoRigidStiffness times stiffer than its contact springs, E L >= kAutoRigidStiffness p
/// (E its Young's modulus, L its size, p the contact stiffness): its strains then take at most
/// about 1 / kAutoRigidStiffness of the compliance at its contacts.
constexpr double kAutoRigidStiffness = 100;
std::vector<BlockModel> resolve_block_models(const Scene& scene, const RunControl& rc, double penalty);

/// Rodrigues: the exact rotation matrix of the rotation vector r (angle |r|, right-hand rule).
Mat3 rotation_matrix(const Vec3& r);
/// The rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix.
Vec3 rotation_vector(const Mat3& R);
/// Symmetric strain tensor of D[6:12] (engineering shear halved off the diagonal).
Mat3 strain_tensor(const Vec12& D);

/// The point map of one step (formulation 1.3): x_new = x_c + u_c + R(r) (I + eps) (x - x_c).
struct StepMap {
  Vec3 centroid, translation;
  Mat3 linear;  // R (I + eps)
  Vec3 apply(const Vec3& x) const { return centroid + translation + linear * (x - centroid); }
};
StepMap step_map(const Vec3& centroid, const Vec12& D);

/// Moves the block by the converged increment D: vertices by step_map (exact rotation, not the
/// printed eq. 4), mass properties recomputed, rotation accumulated, stress += E eps.
/// Velocity is not touched (see update_velocity in sim/step.h). A rigid block (strains 0) moves by
/// the exact rotation R(r) about its centroid and the translation only: its volume and density
/// are kept as they are, its second moments turned (R S R^T) instead of integrated again, and no
/// stress is accumulated. A fixed block does not move.
void apply_increment(BlockState& b, const Vec12& D);

}  // namespace dda
