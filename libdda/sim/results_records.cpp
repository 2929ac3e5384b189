#include "sim/results_records.h"

#include <algorithm>

#include "io/run_control.h"

namespace dda {

ResultsHeader results_header(const Simulation& sim, const std::string& scene_file, const std::string& control_file) {
  const Scene& sc = sim.scene();
  ResultsHeader h;
  h.version = 1;
  h.scene_file = scene_file;
  h.control_file = control_file;
  h.origin = sc.geo.origin;
  h.crs_wkt = sc.geo.crs_wkt;
  for (size_t i = 0; i < sc.blocks.size(); ++i) {
    const BlockState& b = sim.blocks()[i];
    ResultsBlockInfo bi;
    bi.name = sc.blocks[i].name;
    bi.material = sc.blocks[i].material;
    bi.volume = b.mass.volume;
    bi.mass = b.density * b.mass.volume;
    bi.centroid = b.mass.centroid;
    bi.vertices = b.shape.vertices;
    bi.faces = sc.blocks[i].shape.faces;
    h.blocks.push_back(std::move(bi));
  }
  if (sc.terrain) {
    const ObtGrid& g = sc.terrain->grid;
    h.has_terrain = true;
    h.terrain_name = sc.terrain->name;
    h.terrain_x0 = g.x0;
    h.terrain_y0 = g.y0;
    h.terrain_cell_size = g.cell_size;
    h.terrain_ncols = g.ncols;
    h.terrain_nrows = g.nrows;
  }
  const StepParams& p = sim.params();
  ResultsSettings& s = h.settings;
  s.penalty = p.penalty;
  s.shear_stiffness = p.shear_stiffness;
  s.friction_angle_deg = sc.contact.friction_angle_deg;
  s.cohesion = p.cohesion;
  s.gravity = p.gravity;
  s.dynamic_ratio = p.dynamic_ratio;
  s.contact_tolerance = sim.contact_tolerance();
  s.max_penetration = p.max_penetration_ratio * sim.contact_tolerance();
  s.max_displacement = *std::max_element(sim.displacement_limit().begin(), sim.displacement_limit().end());
  s.block_size = sim.block_size();
  s.block_contact_tolerance = sim.block_contact_tolerance();
  s.block_displacement_limit = sim.displacement_limit();
  s.threads = sim.threads();
  s.solver = sim.solver_kind() == SolverKind::Cholmod ? "cholmod" : "cg";
  h.run_control = format_run_control(sim.run_control());
  bool rigid = false, movable_pairs = false;
  int movable = 0;
  for (const BlockState& b : sim.blocks()) {
    s.block_models.push_back(b.model == BlockModel::Deformable ? "deformable"
                             : b.model == BlockModel::Rigid    ? "rigid"
                                                               : "fixed");
    rigid = rigid || b.model == BlockModel::Rigid;
    movable += b.model != BlockModel::Fixed;
  }
  movable_pairs = movable >= 1 && sc.blocks.size() >= 2;  // a fixed block touches movable ones
  // What the run leaves out because the scene cannot use it (docs/results-format.md).
  if (rigid) h.omitted.push_back("strains");  // the rigid blocks' D[6:12], strain rates and stress are 0
  if (!movable_pairs) h.omitted.push_back("block_block_contacts");
  if (sc.fixed_points.empty()) h.omitted.push_back("fixed_points");
  if (sc.load_points.empty()) h.omitted.push_back("load_points");
  if (!(p.cohesion > 0)) h.omitted.push_back("cohesion");
  if (sim.run_control().vertices_every == 0) h.omitted.push_back("frame_vertices");
  // Rigid and fixed blocks' vertices only in the first and last frame: version 2, whose frames
  // may give vertices for the deformable blocks only (docs/results-format.md).
  if (!sim.run_control().rigid_vertices &&
      std::any_of(sim.blocks().begin(), sim.blocks().end(), [](const BlockState& b) { return b.model != BlockModel::Deformable; })) {
    h.omitted.push_back("rigid_vertices");
    h.version = 2;
  }
  for (const MeasuredPoint& m : sc.measured_points) h.measured_points.push_back({m.block, m.position});
  for (const Block& o : sc.obstacles) h.obstacles.push_back({o.name, o.material, o.shape.vertices, o.shape.faces});
  return h;
}

ResultsStep results_step(const StepReport& r) {
  ResultsStep s;
  s.step = r.step;
  s.time = r.time;
  s.dt = r.dt;
  s.open_close = r.open_close;
  s.cuts = r.cuts;
  s.forced = r.forced;
  s.cut_reasons = r.cut_reasons;
  s.max_penetration = r.max_penetration;
  s.max_displacement = r.max_displacement;
  s.open = r.open;
  s.locked = r.locked;
  s.sliding = r.sliding;
  return s;
}

ResultsFrame results_frame(const Simulation& sim, long frame_number, bool with_vertices, bool rigid_vertices) {
  ResultsFrame f;
  f.frame = frame_number;
  f.step = sim.steps_done();
  f.time = sim.time();
  for (const BlockState& b : sim.blocks()) {
    ResultsBlockFrame bf;
    bf.D = b.last_step;
    bf.centroid = b.mass.centroid;
    bf.velocity = b.velocity;
    bf.rotation = rotation_vector(b.rotation);
    bf.stress = b.stress;
    if (with_vertices && (rigid_vertices || b.model == BlockModel::Deformable)) bf.vertices = b.shape.vertices;
    f.blocks.push_back(std::move(bf));
  }
  for (const ContactRecord& c : sim.contacts()) {
    switch (c.history.state) {
      case ContactState::Open: ++f.open; break;
      case ContactState::Locked: ++f.locked; break;
      default: ++f.sliding; break;
    }
  }
  const Energies e = sim.energies();
  f.energy.kinetic = e.kinetic;
  f.energy.potential = e.potential;
  f.energy.elastic = e.elastic;
  f.energy.contact = e.contact;
  f.energy.friction = e.friction;
  f.energy.damping = e.damping;
  f.energy.integration = e.integration;
  f.energy.total = e.total();
  f.energy.ground_input = e.ground_input;
  if (!sim.run_control().ground_motion.empty()) {
    const GroundState g = ground_state(sim.run_control().ground_motion, sim.time());
    f.has_ground = true;
    f.ground.displacement = g.displacement;
    f.ground.velocity = g.velocity;
    f.ground.acceleration = g.acceleration;
  }
  for (const TrackedPoint& m : sim.measured_points()) f.measured_points.push_back(m.current);
  f.obstacles = results_obstacle_loads(sim);
  for (ResultsObstacleLoad& o : f.obstacles) o.struck_by.clear();  // in the `obstacles` line
  return f;
}

std::vector<ResultsObstacleLoad> results_obstacle_loads(const Simulation& sim) {
  std::vector<ResultsObstacleLoad> out;
  for (const ObstacleLoad& o : sim.obstacle_loads())
    out.push_back({o.force, o.impulse, o.peak_force, o.peak_time, o.struck_by});
  return out;
}

ResultsEnd results_end(const Simulation& sim, const std::string& status, double wall_seconds) {
  ResultsEnd e;
  e.status = status;
  e.steps = sim.steps_done();
  e.time = sim.time();
  e.wall_seconds = wall_seconds;
  const StageTimes& t = sim.stage_times();
  e.detect = t.detect;
  e.match = t.match;
  e.assemble = t.assemble;
  e.solve = t.solve;
  e.states = t.states;
  e.update = t.update;
  e.detect_block_block = t.detect_block_block;
  e.attempts = t.attempts;
  e.open_close_iterations = t.iterations;
  return e;
}

}  // namespace dda
