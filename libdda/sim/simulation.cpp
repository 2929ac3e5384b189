// The DDA run loop: one accepted step = detect -> match -> open-close -> (cut and redo) -> update.
// It is one concept, the run loop over the step's stages and what a run owns between steps
// (blocks, contacts, the time-step controller, energies, obstacle loads, and the storage its steps
// reuse, which only its own stages touch); the stages live in step.h.
#include "sim/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sim/contact_damping.h"
#include "sim/contacts.h"
#include "sim/obstacle_loads.h"
#include "sim/pair_laws.h"
#include "sim/penetration_cause.h"
#include "util/parallel.h"

namespace dda {

namespace {

// How often `reason` occurs in a step's comma-separated cut reasons.
int count_cuts(const std::string& reasons, const std::string& reason) {
  int n = 0;
  for (size_t k = reasons.find(reason); k != std::string::npos; k = reasons.find(reason, k + 1)) ++n;
  return n;
}

}  // namespace

SolverKind solver_choice_rule(const Scene& scene, const RunControl& rc, double penalty) {
  if (rc.solver == SolverChoice::Cholmod) return SolverKind::Cholmod;
  if (rc.solver == SolverChoice::BlockJacobiCG) return SolverKind::BlockJacobiCG;
  double lightest = std::numeric_limits<double>::infinity();
  for (const Block& b : scene.blocks) {
    const double rho = b.material >= 0 && static_cast<size_t>(b.material) < scene.materials.size()
                           ? scene.materials[static_cast<size_t>(b.material)].density
                           : 0.0;
    lightest = std::min(lightest, rho * mass_properties(b.shape).volume);
  }
  if (!std::isfinite(lightest) || !(penalty > 0) || !(rc.time_step > 0)) return SolverKind::Cholmod;
  const double inertia = 2 * lightest / (rc.time_step * rc.time_step);
  return inertia >= 100 * penalty ? SolverKind::BlockJacobiCG : SolverKind::Cholmod;
}

double characteristic_block_size(const Scene& scene) {
  double L = 0;
  for (const Block& b : scene.blocks) L = std::max(L, block_box_size(b.shape));
  return L > 0 ? L : 1.0;
}

void Simulation::set_block_models() {
  const std::vector<BlockModel> m = resolve_block_models(scene_, rc_, params_.penalty);
  for (size_t b = 0; b < blocks_.size() && b < m.size(); ++b) blocks_[b].model = m[b];
}

namespace {

StepParams resolve_params(const Scene& scene, const RunControl& rc, double ctl) {
  StepParams p;
  p.gravity = rc.gravity;
  const PairLaw one = resolve_law(scene.contact, rc);
  p.penalty = one.penalty;
  p.shear_stiffness = one.shear_stiffness;
  p.tan_phi = one.tan_phi;
  p.cohesion = one.cohesion;
  resolve_pair_laws(scene, rc, p);
  p.fixed_point_penalty = rc.fixed_point_penalty > 0 ? rc.fixed_point_penalty : 10 * p.penalty;
  p.dynamic_ratio = rc.dynamic_ratio;
  p.open_close_limit = rc.open_close_limit;
  p.strain_damping = rc.strain_damping;
  // A narrow band around d = 0 (1e-6 of the contact's CTL) in which a contact keeps its state:
  // blocks that start in exact face-face contact (d0 = 0) otherwise flip open/closed on round-off
  // (d ~ 1e-18 m) and the open-close loop never settles. It allows a tension of p * 1e-6 CTL.
  p.contact_tolerance = ctl;
  p.band_ratio = 1e-6;
  p.max_penetration_ratio = rc.max_penetration_ratio;
  p.impact_stiffness = rc.impact_stiffness;  // impacts stopped within half the penetration limit
  return p;
}

std::vector<TrackedPoint> track(const std::vector<FixedPoint>& pts) {
  std::vector<TrackedPoint> out;
  for (const auto& f : pts) out.push_back({f.block, f.position, f.position, Vec3::Zero()});
  return out;
}
std::vector<TrackedPoint> track(const std::vector<LoadPoint>& pts) {
  std::vector<TrackedPoint> out;
  for (const auto& f : pts) out.push_back({f.block, f.position, f.position, f.force});
  return out;
}
std::vector<TrackedPoint> track(const std::vector<MeasuredPoint>& pts) {
  std::vector<TrackedPoint> out;
  for (const auto& f : pts) out.push_back({f.block, f.position, f.position, Vec3::Zero()});
  return out;
}

}  // namespace

// The outcome of one try at a step with a given dt.
struct Simulation::Attempt {
  Eigen::VectorXd D;
  std::vector<ContactTrial> trials;  // per record: the open-close state of this try
  int iterations = 0;
  bool converged = false;
  double max_penetration = 0, max_displacement = 0;  // m
  double penetration_excess = 0, displacement_excess = 0;  // of the deepest / farthest against its limit
};

Simulation::Simulation(const Scene& scene, const RunControl& rc, ContactFinder finder, RecordMatcher matcher)
    : Simulation(scene, rc, std::move(finder), std::move(matcher), nullptr) {}

Simulation::Simulation(const Scene& scene, const RunControl& rc, const SimulationState& resume, ContactFinder finder,
                       RecordMatcher matcher)
    : Simulation(scene, rc, std::move(finder), std::move(matcher), &resume) {}

Simulation::Simulation(const Scene& scene, const RunControl& rc, ContactFinder finder, RecordMatcher matcher,
                       const SimulationState* resume)
    : scene_(scene),
      rc_(rc),
      dt_control_(rc.time_step_rule == TimeStepRule::Automatic, rc.time_step,
                  rc.min_time_step > 0 ? rc.min_time_step : rc.time_step * 1e-3, rc.time_step_growth,
                  rc.time_step_cut) {
  block_size_ = characteristic_block_size(scene_);
  threads_ = resolve_threads(rc.threads);
  ContactHooks h;  // one detector serves the hooks and the default tolerances
  if (!finder || !matcher) h = default_contact_hooks(scene_, rc.max_displacement_ratio, threads_);
  // Each block has its own contact tolerance and displacement limit from its own size: a 1 mm
  // block beside a 10 m one is neither looked at from 25 cm nor allowed to jump 10 cm a step.
  if (rc.contact_tolerance > 0)
    block_ctl_.assign(scene_.blocks.size(), rc.contact_tolerance);
  else if (h.finder)
    block_ctl_.assign(h.default_block_ctl.begin(), h.default_block_ctl.begin() + static_cast<long>(scene_.blocks.size()));
  else
    block_ctl_ = default_block_tolerances(scene_, rc.max_displacement_ratio);
  for (const Block& b : scene_.blocks) block_limit_.push_back(rc.max_displacement_ratio * block_box_size(b.shape));
  ctl_ = block_ctl_.empty() ? 0 : *std::max_element(block_ctl_.begin(), block_ctl_.end());
  const double ctl_min = block_ctl_.empty() ? 0 : *std::min_element(block_ctl_.begin(), block_ctl_.end());
  params_ = resolve_params(scene_, rc_, ctl_min);
  params_.threads = threads_;
  finder_ctl_ = block_ctl_;
  for (size_t k = 0; k < scene_.obstacles.size(); ++k)  // the detector's own for it, at most the largest block's
    finder_ctl_.push_back(h.finder && rc.contact_tolerance <= 0
                              ? std::min(h.default_block_ctl[scene_.blocks.size() + k], ctl_)
                              : ctl_);
  obstacle_loads_.resize(scene_.obstacles.size());
  if (!finder) {
    full_searches_ = std::move(h.full_searches);
    block_block_seconds_ = std::move(h.block_block_seconds);
    block_pairs_ = std::move(h.block_pairs);
  }
  finder_ = finder ? std::move(finder) : std::move(h.finder);
  matcher_ = matcher ? std::move(matcher) : std::move(h.matcher);
  solver_kind_ = solver_choice_rule(scene_, rc_, params_.penalty);
  solver_ = std::make_unique<Solver>(solver_kind_, rc.cg_tolerance);
  solver_->set_threads(threads_);
  attempt_ = std::make_unique<Attempt>();
  point_lists_ = {&fixed_, &loads_, &measured_};
  if (resume) {
    restore(*resume);
    return;
  }
  blocks_ = initial_block_states(scene_);
  set_block_models();
  fixed_ = track(scene_.fixed_points);
  loads_ = track(scene_.load_points);
  measured_ = track(scene_.measured_points);
  settle();
  for (RunWarning& w : start_checks(scene_, blocks_, energies(), dt_control_.current(), params_.penalty, block_ctl_,
                                    settle_.converged, checks_))
    warnings_.push_back(std::move(w));
}

// The start-of-run equilibrium (docs/departures.md, "Start of a run"). Contacts that touch at the
// start (resting blocks, cut columns: d0 = 0) have springs at zero force; left so, the blocks fall
// onto them in the first steps, the springs overshoot to about twice the static load and ring,
// and a resting block slips while they do (accuracy-root-causes.md 1). Instead, before time
// starts, static steps (no inertia; a stiffness p / m_i M_i stands in for it so that every block
// has a unique solution) bring each block with a closed contact to the equilibrium of its springs
// and the Mohr-Coulomb law under the loads. Velocities are not touched. A block whose contacts
// cannot hold it (it keeps moving by the same amount each static step) is left to slide from t = 0.
void Simulation::settle() {
  if (!rc_.settle || blocks_.empty()) return;
  StageClock clock;
  detect_now();
  match_now();
  std::vector<char> supported(blocks_.size(), 0);
  for (const ContactRecord& c : records_) {
    if (c.history.state == ContactState::Open) continue;
    supported[static_cast<size_t>(c.geom.block_i)] = 1;
    if (movable_partner(c.geom, blocks_.size())) supported[static_cast<size_t>(c.geom.block_j)] = 1;
  }
  settle_.blocks = static_cast<int>(std::count(supported.begin(), supported.end(), 1));
  if (settle_.blocks == 0) return;
  constexpr int kMaxSteps = 40;  // per phase
  // The stand-in for inertia, K_ii += reg_i M_i on the rigid rows: on the block's translation a
  // quarter of the stiffness that resists it, one contact spring or, for a block softer than its
  // springs, its own E L, so that the static steps converge fast; an unsupported block is held.
  std::vector<double> reg(blocks_.size());
  for (size_t b = 0; b < blocks_.size(); ++b) {
    const BlockState& blk = blocks_[b];
    const double stiffness = std::min(params_.penalty, blk.elasticity(0, 0) * std::cbrt(blk.mass.volume));
    reg[b] = 0.25 * stiffness / (blk.density * blk.mass.volume) * (supported[b] ? 1.0 : 1e12);
  }
  const bool impact = params_.impact_stiffness;
  params_.impact_stiffness = false;  // nothing arrives at speed in a static step
  std::vector<double> moved;
  // Static steps until no supported block's step changes any more: in equilibrium the steps
  // shrink to zero; a block its contacts cannot hold ends up moving by the same step each time,
  // which the stand-in carries as inertia would carry m a, and its springs are as when it slides.
  auto relax = [&]() {
    Eigen::VectorXd last = Eigen::VectorXd::Zero(12 * static_cast<long>(blocks_.size()));
    for (int it = 1; it <= kMaxSteps; ++it) {
      Attempt a;
      open_close(0.0, start_trials(records_, params_), &reg, clock, a);
      for (size_t b = 0; b < blocks_.size(); ++b)
        if (!supported[b]) a.D.segment<12>(12 * static_cast<long>(b)).setZero();
      spring_energy_ = 0;
      update_contact_history(records_, a.trials, blocks_, a.D, params_, &spring_energy_);
      vertex_reach(blocks_, a.D - last, moved);  // how much this step differs from the last
      vertex_reach(blocks_, a.D, reach_);
      move_blocks(blocks_, {&fixed_, &loads_, &measured_}, a.D);
      last = a.D;
      ++settle_.steps;
      // Converged when no step changes by more than 1e-3 of the deepest spring.
      const double tol = std::max(1e-3 * a.max_penetration, 1e-12 * block_size_);
      bool done = a.converged;
      for (size_t b = 0; b < blocks_.size(); ++b) {
        if (!supported[b]) continue;
        settle_.max_move = std::max(settle_.max_move, reach_[b]);
        if (moved[b] > tol) done = false;
      }
      detect_now();
      match_now();
      project_shear_history(records_);
      if (done) return;
    }
    settle_.converged = false;
  };
  // 1. Every closed contact sticks: the springs' linear equilibrium (normal forces, rocking,
  //    elastic shear). Without it, a block that slides never finds its normal springs' rest.
  params_.stick = true;
  relax();
  params_.stick = false;
  // 2. The Mohr-Coulomb law: shear beyond the cone moves to the contacts that can take it (or
  //    the block slides). Left to the first steps of the run, this redistribution is a jolt that
  //    makes a block that should just hold creep, and one that should just slide run ahead.
  relax();
  std::vector<char> holds(blocks_.size(), 0);  // a block with a locked contact is held by it
  for (const ContactRecord& c : records_) {
    if (c.history.state != ContactState::Locked) continue;
    holds[static_cast<size_t>(c.geom.block_i)] = 1;
    if (movable_partner(c.geom, blocks_.size())) holds[static_cast<size_t>(c.geom.block_j)] = 1;
  }
  for (size_t b = 0; b < blocks_.size(); ++b) settle_.sliding += supported[b] && !holds[b];
  // The last static step's springs were evaluated at its linearized increment; the run starts
  // from the contacts found again after it (new ones at rest at their depth, lost ones gone):
  // the energy the run starts with is theirs (paper-complex: 11 % less for rigid blocks, and
  // otherwise a -1 % energy_balance warning at step 28 from this alone).
  spring_energy_ = closed_spring_energy(records_, params_);
  params_.impact_stiffness = impact;
  times_ = StageTimes{};  // the run's stage times start at t = 0
}

Simulation::~Simulation() = default;

SimulationState Simulation::state() const {
  SimulationState s;
  s.blocks = blocks_;
  s.contacts = records_;
  s.fixed_points = fixed_;
  s.load_points = loads_;
  s.measured_points = measured_;
  s.time = time_;
  s.steps = steps_;
  s.friction_work = friction_work_;
  s.damping_work = damping_work_;
  s.spring_energy = spring_energy_;
  s.integration_loss = integration_loss_;
  s.ground_work = ground_work_;
  s.dt = dt_control_.current();
  s.stage_times = times_;
  s.settle = settle_;
  s.checks = checks_;
  s.warnings = warnings_;
  s.stop_reason = stop_reason_;
  s.obstacle_loads = obstacle_loads_;
  s.detection_pose = detection_pose_;
  s.solver = solver_->memory();
  return s;
}

void Simulation::restore(const SimulationState& s) {
  if (s.blocks.size() != scene_.blocks.size())
    throw std::invalid_argument("Simulation: the state has " + std::to_string(s.blocks.size()) + " blocks, the scene " +
                                std::to_string(scene_.blocks.size()));
  blocks_ = s.blocks;
  set_block_models();
  records_ = s.contacts;
  fixed_ = s.fixed_points;
  loads_ = s.load_points;
  measured_ = s.measured_points;
  time_ = s.time;
  steps_ = s.steps;
  friction_work_ = s.friction_work;
  damping_work_ = s.damping_work;
  spring_energy_ = s.spring_energy;
  integration_loss_ = s.integration_loss;
  ground_work_ = s.ground_work;
  dt_control_.resume(s.dt);
  times_ = s.stage_times;
  settle_ = s.settle;
  checks_ = s.checks;
  warnings_ = s.warnings;
  stop_reason_ = s.stop_reason;
  if (s.obstacle_loads.size() == scene_.obstacles.size()) obstacle_loads_ = s.obstacle_loads;
  solver_->restore(s.solver);
  // The default detector replays the feature pairs of its last full search while no vertex has
  // moved far from where it was then: search once at that pose, so that the next detection
  // replays or searches exactly as the uninterrupted run's did.
  if (full_searches_ && s.detection_pose.size() == blocks_.size()) {
    shapes_.clear();
    for (size_t b = 0; b < blocks_.size(); ++b) {
      shapes_.push_back(blocks_[b].shape);
      shapes_.back().vertices = s.detection_pose[b];
    }
    for (const Block& o : scene_.obstacles) shapes_.push_back(o.shape);
    finder_(shapes_, finder_ctl_, geometry_);
    detection_pose_ = s.detection_pose;
  }
}

void Simulation::finish_checks() {
  StepFacts last;
  last.step = steps_;
  last.time = time_;
  for (RunWarning& w : end_checks(last, checks_)) warnings_.push_back(std::move(w));
}

bool Simulation::finished() const {
  if (!stop_reason_.empty()) return true;
  if (rc_.steps > 0) return steps_ >= rc_.steps;
  return time_ >= rc_.end_time * (1 - 1e-12);
}

void Simulation::detect_now() {
  // The finder takes shapes; keep one copy whose face lists never change and refresh the vertices.
  // Obstacles follow the landslide blocks (fixed shapes).
  if (shapes_.size() != blocks_.size() + scene_.obstacles.size()) {
    shapes_.clear();
    for (const BlockState& b : blocks_) shapes_.push_back(b.shape);
    for (const Block& o : scene_.obstacles) shapes_.push_back(o.shape);
  } else {
    for (size_t b = 0; b < blocks_.size(); ++b) shapes_[b].vertices = blocks_[b].shape.vertices;
  }
  const long searches = full_searches_ ? full_searches_() : 0;
  finder_(shapes_, finder_ctl_, geometry_);
  if (full_searches_ && full_searches_() != searches) {  // a full search: note its pose
    detection_pose_.resize(blocks_.size());
    for (size_t b = 0; b < blocks_.size(); ++b) detection_pose_[b] = shapes_[b].vertices;
  }
  drop_obstacle_pairs(geometry_);
}

void Simulation::match_now() {
  matcher_(records_, geometry_, smallest_band(params_), next_records_);
  records_.swap(next_records_);
}

Energies Simulation::energies() const {
  Energies e = block_energies(blocks_, params_.gravity);
  e.contact = spring_energy_;
  e.friction = friction_work_;
  e.damping = damping_work_;
  e.integration = integration_loss_;
  e.ground_input = ground_work_;
  return e;
}

// Stage 3 of a step (and of the start-of-run equilibrium): assemble -> solve -> states until
// every contact's force agrees with the law, at most open_close_limit times.
void Simulation::open_close(double dt, const std::vector<ContactTrial>& start,
                            const std::vector<double>* regularization, StageClock& clock, Attempt& a) {
  a.trials = start;
  params_.step_dt = dt;  // the normal dashpots' (sim/contact_damping.h); 0 in the settle: none
  a.iterations = 0;
  a.converged = false;
  a.max_penetration = a.max_displacement = a.penetration_excess = a.displacement_excess = 0;
  BlockSystem& sys = system_;
  ++times_.attempts;
  for (a.iterations = 1; a.iterations <= params_.open_close_limit; ++a.iterations) {
    ++times_.iterations;
    assemble(sys, blocks_, records_, a.trials, fixed_, loads_, params_, dt, assembly_);  // stage 3a
    if (regularization) add_settle_regularization(sys, blocks_, *regularization);
    clock.lap(times_.assemble);
    solver_->solve(sys, a.D);  // stage 3b
    clock.lap(times_.solve);
    vertex_reach(blocks_, a.D, reach_, threads_);  // stage 3c
    const StateUpdate u = update_contact_states(records_, a.trials, blocks_, a.D, reach_, params_);
    clock.lap(times_.states);
    a.max_penetration = u.max_penetration;  // of this D: the last iteration's is the try's
    a.max_displacement = u.max_displacement;
    a.penetration_excess = u.penetration_excess;
    a.displacement_excess = 0;
    for (size_t b = 0; b < reach_.size(); ++b)
      if (block_limit_[b] > 0) a.displacement_excess = std::max(a.displacement_excess, reach_[b] / block_limit_[b]);
    if (u.changes == 0) {
      a.converged = true;
      break;
    }
  }
  a.iterations = std::min(a.iterations, params_.open_close_limit);
}

void Simulation::drop_removed(std::vector<ContactGeometry>& g) const {
  if (std::none_of(blocks_.begin(), blocks_.end(), [](const BlockState& b) { return b.removed; })) return;
  auto removed = [&](const ContactGeometry& c) {
    return blocks_[static_cast<size_t>(c.block_i)].removed ||
           (movable_partner(c, blocks_.size()) && blocks_[static_cast<size_t>(c.block_j)].removed);
  };
  g.erase(std::remove_if(g.begin(), g.end(), removed), g.end());
}

void Simulation::drop_obstacle_pairs(std::vector<ContactGeometry>& g) const {
  if (scene_.obstacles.empty()) return;
  const int n = static_cast<int>(blocks_.size());  // an obstacle is never block_i of a block's contact
  g.erase(std::remove_if(g.begin(), g.end(), [n](const ContactGeometry& c) { return c.block_i >= n; }), g.end());
}


StepReport Simulation::step() {
  StepReport rep;
  StageClock clock;
  // Stage 1: detect contacts in the start-of-step geometry.
  const double bb0 = block_block_seconds_ ? block_block_seconds_() : 0.0;
  const long pairs0 = block_pairs_ ? block_pairs_() : 0;
  detect_now();
  clock.lap(times_.detect);
  if (block_block_seconds_) times_.detect_block_block += block_block_seconds_() - bb0;
  if (block_pairs_) times_.block_pairs += block_pairs_() - pairs0;
  // Stage 2: match them to last step's records (state, shear history), new ones start locked if
  // touching. Blocks taken out of the run (off_terrain remove) touch nothing.
  drop_removed(geometry_);
  match_now();
  project_shear_history(records_);
  // Stage 2b: every contact starts the step in the state it ended the last one; contacts that
  // were open choose their spring from their approach speed.
  std::vector<ContactTrial>& start = start_;
  start_trials(records_, params_, start);
  choose_contact_stiffness(records_, start, blocks_, params_);
  integration_loss_ += stiffen_struck_contacts(records_, start, blocks_, params_);
  choose_contact_damping(records_, start, blocks_, params_);  // restitution below 1 (docs/obstacles.md)
  clock.lap(times_.match);

  // Stage 3: open-close iteration, redone with a smaller dt while a check fails.
  double dt = dt_control_.current();
  if (rc_.steps == 0) dt = std::min(dt, rc_.end_time - time_);  // land on end_time
  Attempt& a = *attempt_;
  std::string forced_cause;  // the first forced step's, for its warning
  for (;;) {
    // The ground motion's load is the record's mean over this try's span (docs/ground-motion.md).
    if (!rc_.ground_motion.empty())
      params_.ground_acceleration = mean_ground_acceleration(rc_.ground_motion, time_, time_ + dt);
    open_close(dt, start, nullptr, clock, a);
    std::string why;
    if (!a.converged) why = "open-close";
    else if (a.penetration_excess > 1) why = "penetration";
    else if (a.displacement_excess > 1) why = "displacement";
    if (why.empty()) break;
    if (!dt_control_.can_cut()) {
      rep.forced = true;
      if (why == "penetration" && !checks_.forced_raised)  // what to change (sim/penetration_cause.h)
        forced_cause = deep_contact_cause(scene_, records_, a.trials, params_);
      break;
    }
    rep.cut_reasons += (rep.cut_reasons.empty() ? "" : ",") + why;
    ++rep.cuts;
    dt_control_.cut();
    dt = std::min(dt, dt_control_.current());
  }

  // Stage 4: accept: contact history and friction work (start-of-step geometry), then geometry,
  // stresses and velocities.
  spring_energy_ = 0;
  friction_work_ += update_contact_history(records_, a.trials, blocks_, a.D, params_, &spring_energy_, &integration_loss_,
                                           &damping_work_);
  add_obstacle_loads(obstacle_loads_, records_, blocks_.size(), params_, time_, dt);
  for (size_t i = 0; i < blocks_.size(); ++i)
    if (blocks_[i].model == BlockModel::Deformable)
      integration_loss_ += elastic_integration_loss(blocks_[i], a.D.segment<12>(12 * static_cast<long>(i)));
  if (params_.strain_damping > 0) {  // work of the strain-rate damping: D_s . C v1_s
    for (size_t i = 0; i < blocks_.size(); ++i) {
      const BlockState& b = blocks_[i];
      if (b.model != BlockModel::Deformable) continue;  // no strain rates
      const Vec12 Di = a.D.segment<12>(12 * static_cast<long>(i));
      const Vec6 v1 = (2.0 / dt) * Di.tail<6>() - b.velocity.tail<6>();
      damping_work_ += Di.tail<6>().dot(strain_damping_matrix(b, params_.strain_damping) * v1);
    }
  }
  if (params_.dynamic_ratio < 1) {
    for (size_t i = 0; i < blocks_.size(); ++i) {
      const BlockState& b = blocks_[i];
      const Vec12 v1 = (2.0 / dt) * a.D.segment<12>(12 * static_cast<long>(i)) - b.velocity;
      const Mat12 M = mass_matrix(b.density, b.mass.volume, b.mass.second_moments);
      damping_work_ += 0.5 * (1 - params_.dynamic_ratio * params_.dynamic_ratio) * v1.dot(M * v1);
    }
  }
  if (!rc_.ground_motion.empty()) {  // the inertial load's work on the centroids' displacement
    for (size_t i = 0; i < blocks_.size(); ++i) {
      const BlockState& b = blocks_[i];
      ground_work_ -= b.density * b.mass.volume * params_.ground_acceleration.dot(a.D.segment<3>(12 * static_cast<long>(i)));
    }
  }
  update_blocks(blocks_, point_lists_, a.D, dt, params_.dynamic_ratio, update_scratch_, threads_);
  time_ += dt;
  ++steps_;
  dt_control_.accepted(a.displacement_excess, 1.0);
  clock.lap(times_.update);

  rep.step = steps_;
  rep.time = time_;
  // Stage 5: the run checks itself (sim/run_checks.h).
  StepFacts facts;
  facts.step = steps_;
  facts.time = time_;
  facts.dt = dt;
  facts.time_step = dt_control_.max();
  facts.forced = rep.forced;
  facts.forced_cause = forced_cause;
  facts.displacement_cuts = count_cuts(rep.cut_reasons, "displacement");
  facts.open_close_cuts = count_cuts(rep.cut_reasons, "open-close");
  facts.energies = energies();
  std::vector<int> left;
  for (RunWarning& w : step_checks(scene_, blocks_, facts, checks_, left)) warnings_.push_back(std::move(w));
  for (int b : left) {
    if (rc_.off_terrain == OffTerrain::Stop) {
      if (stop_reason_.empty()) stop_reason_ = warnings_.back().message;
    } else if (rc_.off_terrain == OffTerrain::Remove) {
      BlockState& blk = blocks_[static_cast<size_t>(b)];
      damping_work_ += kinetic_energy(blk);  // its motion leaves the run with it
      blk.velocity.setZero();
      blk.removed = true;
    }
  }
  rep.dt = dt;
  rep.open_close = a.iterations;
  rep.max_penetration = a.max_penetration;
  rep.max_displacement = a.max_displacement;
  for (const ContactRecord& c : records_) {
    if (c.history.state == ContactState::Open) ++rep.open;
    else if (c.history.state == ContactState::Locked) ++rep.locked;
    else ++rep.sliding;
  }
  return rep;
}

}  // namespace dda
