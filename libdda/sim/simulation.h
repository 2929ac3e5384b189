#pragma once
// A DDA run: the scene, the run control, and the state that changes from step to step.
// step() is the time step as a readable list of named stages (ARCHITECTURE.md).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "contact/contact.h"
#include "model/run_control.h"
#include "model/scene.h"
#include "sim/block_state.h"
#include "sim/energy.h"
#include "sim/run_checks.h"
#include "model/run_warning.h"
#include "sim/simulation_state.h"
#include "sim/stage_clock.h"
#include "sim/step.h"
#include "sim/time_step.h"
#include "solve/block_system.h"

namespace dda {

/// Contact detection as the simulation uses it: current block shapes and each block's contact
/// tolerance in, basic contacts out (each with the tolerance of its pair, ContactGeometry::ctl),
/// into `out` (the simulation's, reused from step to step: a finder that fills it in place
/// allocates nothing in a steady step).
using ContactFinder = std::function<void(const std::vector<Polyhedron>& shapes, const std::vector<double>& block_ctl,
                                         std::vector<ContactGeometry>& out)>;
/// Matching of last step's persistent records to this step's geometry (state, shear history),
/// into `out` (never `previous`; reused from step to step).
using RecordMatcher = std::function<void(const std::vector<ContactRecord>& previous,
                                         const std::vector<ContactGeometry>& current, double tol_open,
                                         std::vector<ContactRecord>& out)>;

/// What happened in one accepted step.
struct StepReport {
  long step = 0;             // 1-based number of the accepted step
  double time = 0;           // simulated time at its end (s)
  double dt = 0;             // step actually used (s)
  int open_close = 0;        // open-close iterations of the accepted attempt
  int cuts = 0;              // how often dt was cut before it was accepted
  bool forced = false;       // accepted at the smallest dt although a check still failed
  std::string cut_reasons;   // e.g. "open-close,penetration" for each cut, comma separated
  double max_penetration = 0;   // m, after the accepted solve
  double max_displacement = 0;  // m, largest vertex displacement of the step
  int open = 0, locked = 0, sliding = 0;  // contact counts by state after the step
};

class Simulation {
 public:
  /// Takes copies; the scene must have passed validate_run (sim/validate_run.h).
  /// `finder`/`matcher` default to libdda's contact detector.
  Simulation(const Scene& scene, const RunControl& rc, ContactFinder finder = nullptr,
             RecordMatcher matcher = nullptr);
  /// Continues a run from its state (state(), a checkpoint's): no settle, no start checks; the
  /// default detector's Verlet list is recorded again at the state's detection pose and the
  /// solver's memory restored, so that the steps are bit-identical to the uninterrupted run's.
  /// `resume` must fit the scene (run/checkpoint.h bind_checkpoint checks a checkpoint's).
  Simulation(const Scene& scene, const RunControl& rc, const SimulationState& resume, ContactFinder finder = nullptr,
             RecordMatcher matcher = nullptr);
  ~Simulation();
  /// Everything that changes from step to step (a copy).
  SimulationState state() const;

  /// One accepted time step (with any dt cuts it needed).
  StepReport step();
  /// The run is over: its length is reached, or it was stopped (stop_reason()).
  bool finished() const;
  /// Why the run stopped before its length ("" if it did not): a block left the terrain under
  /// off_terrain stop.
  const std::string& stop_reason() const { return stop_reason_; }
  /// Every warning raised so far, in order (sim/run_checks.h); the caller reports new ones.
  const std::vector<RunWarning>& warnings() const { return warnings_; }
  /// Totals of repeated warnings; call once when the run ends (they are added to warnings()).
  void finish_checks();

  double time() const { return time_; }
  long steps_done() const { return steps_; }
  const Scene& scene() const { return scene_; }
  const RunControl& run_control() const { return rc_; }
  const StepParams& params() const { return params_; }
  /// The largest block contact tolerance (m); each block has its own (block_contact_tolerance).
  double contact_tolerance() const { return ctl_; }
  const std::vector<double>& block_contact_tolerance() const { return block_ctl_; }
  /// Largest vertex displacement allowed per step, per block (max_displacement_ratio x its size).
  const std::vector<double>& displacement_limit() const { return block_limit_; }
  double block_size() const { return block_size_; }
  const std::vector<BlockState>& blocks() const { return blocks_; }
  const std::vector<ContactRecord>& contacts() const { return records_; }
  const std::vector<TrackedPoint>& measured_points() const { return measured_; }
  /// Per obstacle (Scene::obstacles): force, impulse, peak and the blocks that struck it so far.
  const std::vector<ObstacleLoad>& obstacle_loads() const { return obstacle_loads_; }
  Energies energies() const;
  const StageTimes& stage_times() const { return times_; }
  const SettleReport& settle_report() const { return settle_; }
  /// Threads the step's loops run on (run control `threads`, 0 resolved to every core).
  int threads() const { return threads_; }
  /// The solver the run uses (`solver auto` resolved at the start, solver_choice_rule).
  SolverKind solver_kind() const { return solver_kind_; }


 private:
  struct Attempt;
  Simulation(const Scene& scene, const RunControl& rc, ContactFinder finder, RecordMatcher matcher,
             const SimulationState* resume);
  void restore(const SimulationState& state);
  void set_block_models();  // blocks_[i].model from the run control (resolve_block_models)
  void open_close(double dt, const std::vector<ContactTrial>& start, const std::vector<double>* regularization,
                  StageClock& clock, Attempt& a);
  void settle();
  /// Contacts of the current geometry (stage 1), found on shapes_ (the finder takes plain
  /// polyhedra; the copy is kept to reuse its storage), into geometry_.
  void detect_now();
  /// records_ = the matcher's records of geometry_ (through next_records_: no allocation).
  void match_now();
  void drop_removed(std::vector<ContactGeometry>& geometry) const;
  /// Obstacles (fixed blocks) go to the finder after the landslide blocks, with no unknowns: their
  /// contacts with the terrain and each other are dropped (each step's forces on them are summed
  /// by sim/obstacle_loads.h).
  void drop_obstacle_pairs(std::vector<ContactGeometry>& geometry) const;
  Scene scene_;
  RunControl rc_;
  StepParams params_;
  double ctl_ = 0, block_size_ = 0;
  std::vector<double> block_ctl_, block_limit_;
  std::vector<double> finder_ctl_;  // block_ctl_, then each obstacle's tolerance
  std::vector<ObstacleLoad> obstacle_loads_;
  ContactFinder finder_;
  RecordMatcher matcher_;
  std::unique_ptr<Solver> solver_;
  BlockSystem system_;  // kept between steps so its storage is reused
  TimeStepControl dt_control_;
  std::vector<BlockState> blocks_;
  std::vector<ContactRecord> records_;
  std::vector<TrackedPoint> fixed_, loads_, measured_;
  double time_ = 0;
  long steps_ = 0;
  double friction_work_ = 0, damping_work_ = 0, spring_energy_ = 0, integration_loss_ = 0;
  double ground_work_ = 0;  // Energies::ground_input
  StageTimes times_;
  SettleReport settle_;
  RunCheckState checks_;
  std::vector<RunWarning> warnings_;
  std::string stop_reason_;
  std::function<long()> full_searches_;  // the default detector's count of full searches (else empty)
  std::function<double()> block_block_seconds_;  // the default detector's block-block stage (else empty)
  std::function<long()> block_pairs_;
  std::vector<std::vector<Vec3>> detection_pose_;  // block vertices at the last full search
  std::vector<Polyhedron> shapes_;  // detect_now's copy of the block shapes
  std::vector<double> reach_;  // per block, scratch of the state update (vertex_reach)
  // What a steady step reuses instead of allocating (docs/performance.md, "No allocation"): this
  // step's contacts, the next records, the start trials, the accepted try, the scratch of the
  // assembly and of the block update, the tracked point lists.
  int threads_ = 1;
  SolverKind solver_kind_ = SolverKind::Cholmod;
  std::vector<ContactGeometry> geometry_;
  std::vector<ContactRecord> next_records_;
  std::vector<ContactTrial> start_;
  std::unique_ptr<Attempt> attempt_;
  AssemblyWorkspace assembly_;
  BlockUpdateScratch update_scratch_;
  std::vector<std::vector<TrackedPoint>*> point_lists_;
};

/// `solver auto`: block-Jacobi CG when inertia dominates the diagonal of every block, i.e. the
/// lightest block's 2 m / dt^2 is at least 100 times the contact stiffness p (its contact springs
/// are then small corrections, and CG converges in a few iterations); else CHOLMOD. Decided once
/// per run from the largest time step; cholmod / cg are taken as given.
SolverKind solver_choice_rule(const Scene& scene, const RunControl& rc, double penalty);

/// Characteristic block size: the largest bounding-box extent over the landslide blocks (m).
double characteristic_block_size(const Scene& scene);

}  // namespace dda
