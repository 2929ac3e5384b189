#pragma once
// Run control: how a simulation is run (time step, duration, gravity, contact and solver
// settings, output). docs/run-control.md lists every key with its default. Defaults live in one
// place: the member initialisers below. Parsed and written by io/run_control.h.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geom/polyhedron.h"
#include "model/ground_motion.h"

namespace dda {

enum class TimeStepRule { Fixed, Automatic };
/// `Auto` chooses per run (Simulation: block-Jacobi CG when inertia dominates the diagonal, else
/// CHOLMOD; docs/run-control.md "solver").
enum class SolverChoice { Cholmod, BlockJacobiCG, Auto };
/// What the run does with a block that leaves the OBT's footprint or falls below its base.
enum class OffTerrain { Stop, Remove, Continue };
/// run control block_model: every block deformable (12 unknowns), rigid (6), or chosen per block
/// from its stiffness against its contact springs (sim/simulation.h resolve_block_models).
enum class BlockModelChoice { Auto, Deformable, Rigid };

/// `contact A B key value ...` (docs/run-control.md): joint properties of the contacts between
/// materials A and B (names of the scene's materials; the order of A and B does not matter) over
/// the scene's. A key not given keeps the scene's value for the pair.
struct ContactOverride {
  std::string material_a, material_b;
  std::optional<double> friction_angle_deg, cohesion, normal_stiffness, shear_stiffness, restitution;
  long line = 0;  // where it was read (messages)
};

struct RunControl {
  // time stepping
  TimeStepRule time_step_rule = TimeStepRule::Fixed;
  double time_step = 5e-4;              // s: the step (fixed) or the largest step (automatic)
  double min_time_step = 0;             // s: no cut below this (the step is accepted, marked forced); 0 = time_step * 1e-3
  double max_displacement_ratio = 0.01; // largest vertex displacement per step / block size
  double time_step_growth = 1.1;        // dt *= this per accepted step after a cut, up to time_step
  double time_step_cut = 3;             // dt /= this when a step is redone
  long steps = 0;                       // accepted steps to run (0 = use end_time)
  double end_time = 0;                  // s, used when steps == 0
  // physics
  Vec3 gravity = Vec3(0, 0, -9.81);     // m/s^2
  double dynamic_ratio = 1;             // k_d in [0, 1]: v0 of the next step = k_d v1
  double strain_damping = 0.5;          // damping ratio of the blocks' deformation modes (sim/step.h)
  double penalty = 0;                   // N/m: normal contact stiffness; 0 = the scene's
  double shear_stiffness_ratio = 0;     // k_s / p; 0 = the scene's k_s (or k_s = p if it has none)
  double fixed_point_penalty = 0;       // N/m; 0 = 10 * penalty
  std::vector<ContactOverride> contact_overrides;  // per pair of materials (above penalty and shear_stiffness_ratio)
  // contacts
  int open_close_limit = 6;             // open-close iterations before the step is redone
  double contact_tolerance = 0;         // m: detection distance CTL; 0 = derived from block size
  double max_penetration_ratio = 0.3;   // largest penetration / contact_tolerance before a redo
  bool impact_stiffness = true;         // stiffer springs for fast impacts (sim/step.h), or p for all
  OffTerrain off_terrain = OffTerrain::Stop;  // a block leaving the terrain ends the run (sim/run_checks.h)
  bool settle = true;                   // contacts touching at the start begin in equilibrium (Simulation::settle)
  BlockModelChoice block_model = BlockModelChoice::Auto;  // rigid (6 unknowns) or deformable (12) blocks
  // solver
  SolverChoice solver = SolverChoice::Auto;
  double cg_tolerance = 1e-12;
  // threads of a step (util/parallel.h); 0 = every core. Results do not depend on it, so it is
  // a setting of the machine, not of the run: format_run_control leaves it out (a checkpoint may
  // be resumed with any count) and the results header records the count used.
  int threads = 0;
  // output
  long output_interval = 100;           // steps between result frames (0 = only first and last)
  double output_time_interval = 0;      // s between frames; if > 0 it replaces output_interval
  int vertices_every = 1;               // write block vertices every n-th frame (0 = first and last only)
  // rigid and fixed blocks' vertices in those frames too (off: first and last frame only; they
  // follow from the centroid and rotation, post/post_process.h frame_vertices)
  bool rigid_vertices = false;
  // stop_at_rest R T: the run ends (status "stopped: at rest ...") once the kinetic energy has
  // stayed below R times its peak so far for T seconds of simulated time; R = 0: off
  double rest_ratio = 0;
  double rest_time = 0;                 // s
  // checkpoints (run/checkpoint.h): every so many steps or simulated seconds; both 0 = none
  long checkpoint_steps = 0;
  double checkpoint_time = 0;           // s
  // ground motion of the terrain (docs/ground-motion.md): the records of the `ground_motion`
  // lines, summed; empty = none (the run is as without the key, bit for bit)
  std::vector<GroundMotionRecord> ground_motion;
  // where it was read from: the file name and the line of each key given (for the checks
  // against the scene, sim/validate_run.h); not part of the settings
  std::string source;
  std::map<std::string, long> key_lines;
};

}  // namespace dda
