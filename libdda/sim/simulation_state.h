#pragma once
// Everything of a run that changes from step to step, as plain data: what Simulation::state()
// gives and a resumed Simulation starts from, and what a checkpoint holds (run/checkpoint.h), so
// that a run restarted from it continues bit-identically to the uninterrupted run.
#include <string>
#include <vector>

#include "contact/contact.h"
#include "sim/block_state.h"
#include "sim/run_checks.h"
#include "model/run_warning.h"
#include "sim/step.h"
#include "solve/block_system.h"

namespace dda {

/// Wall time spent in each stage of step(), summed over the run (s). Cheap enough to keep on:
/// a few clock reads per step. "update" is stage 4 (history, geometry, velocities).
struct StageTimes {
  double detect = 0, match = 0, assemble = 0, solve = 0, states = 0, update = 0;
  long attempts = 0, iterations = 0;  // dt attempts and open-close iterations in them
  /// Of `detect`, the block-block broad and narrow phases (the default detector's; 0 with one
  /// block, where they never run), and the block pairs they looked at. Not in a checkpoint (so
  /// block_pairs counts from the restart in a restarted run, and is not in the results).
  double detect_block_block = 0;
  long block_pairs = 0;
};

/// What the start-of-run equilibrium did (Simulation::settle).
struct SettleReport {
  int steps = 0;          // static steps taken (0: nothing touched at the start, or settle off)
  int blocks = 0;         // blocks with a closed contact at the start
  int sliding = 0;        // of those, blocks with no locked contact at the end (they slide from t = 0)
  double max_move = 0;    // largest vertex displacement over the settle (m)
  bool converged = true;  // every supported block reached its equilibrium or was found sliding
};

/// What one obstacle (Scene::obstacles, a fixed block) has taken from the landslide blocks so far
/// (Simulation::step): the force on it from its closed contacts at the end of each accepted step.
struct ObstacleLoad {
  Vec3 force = Vec3::Zero();    // total contact force on the obstacle at the end of the last step (N)
  Vec3 impulse = Vec3::Zero();  // sum over the steps of force x dt (N s): the momentum it took
  double peak_force = 0;        // largest |force| over every step (N)
  double peak_time = 0;         // when (s)
  std::vector<int> struck_by;   // landslide blocks that had a closed contact with it, ascending
};

struct SimulationState {
  std::vector<BlockState> blocks;       // shapes (faces as in the scene), velocities, stresses, rotations
  std::vector<ContactRecord> contacts;  // the persistent records: geometry and history
  std::vector<TrackedPoint> fixed_points, load_points, measured_points;
  double time = 0;  // s
  long steps = 0;   // accepted steps
  // energy accounts (J): friction, damping and integration summed over the run; the springs'
  // energy of the last step
  double friction_work = 0, damping_work = 0, spring_energy = 0, integration_loss = 0;
  double ground_work = 0;  // work of the ground motion's inertial load (J; Energies::ground_input)
  double dt = 0;  // the time-step controller's next try (s)
  StageTimes stage_times;
  SettleReport settle;
  RunCheckState checks;
  std::vector<RunWarning> warnings;
  std::string stop_reason;
  std::vector<ObstacleLoad> obstacle_loads;  // per obstacle (Scene::obstacles)
  /// Block vertices at the last full contact search (the default detector's Verlet list was
  /// recorded there; a resumed run records it again from them). Empty: none, or a custom finder.
  std::vector<std::vector<Vec3>> detection_pose;
  SolverMemory solver;
};

}  // namespace dda
