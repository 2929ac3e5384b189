#pragma once
// The records of a results file (docs/results-format.md), one struct per line type: what
// ResultsWriter writes (io/results_writer.h) and read_results reads (io/results_reader.h).
// Plain data; the run fills them from its state (sim/results_records.h).
#include <string>
#include <vector>

#include "geom/polyhedron.h"
#include "model/dofs.h"
#include "model/run_warning.h"

namespace dda {

struct ResultsBlockInfo {
  std::string name;
  int material = 0;
  double volume = 0, mass = 0;
  Vec3 centroid = Vec3::Zero();          // at the start
  std::vector<Vec3> vertices;            // at the start
  std::vector<std::vector<int>> faces;
};

/// A fixed block besides the terrain (Scene::obstacles): where it stands.
struct ResultsObstacleInfo {
  std::string name;
  int material = 0;
  std::vector<Vec3> vertices;
  std::vector<std::vector<int>> faces;
};

/// What an obstacle takes from the landslide blocks (sim/simulation_state.h ObstacleLoad).
struct ResultsObstacleLoad {
  Vec3 force = Vec3::Zero();    // contact force on it now (N)
  Vec3 impulse = Vec3::Zero();  // since the start, every step (N s)
  double peak_force = 0;        // largest |force| so far, every step (N)
  double peak_time = 0;         // s
  std::vector<int> struck_by;   // landslide blocks that touched it so far (the `obstacles` line only)
};

struct ResultsStep {
  long step = 0;
  double time = 0, dt = 0;
  int open_close = 0, cuts = 0;
  bool forced = false;
  std::string cut_reasons;  // "open-close,penetration": one reason per cut, empty if cuts == 0
  double max_penetration = 0, max_displacement = 0;
  int open = 0, locked = 0, sliding = 0;
  double max_speed = -1;  // largest block vertex speed after the step (m/s); -1: not written (older files)
};

struct ResultsBlockFrame {
  Vec12 D = Vec12::Zero(), velocity = Vec12::Zero();
  Vec3 centroid = Vec3::Zero(), rotation = Vec3::Zero();  // rotation vector (axis * angle, rad)
  Vec6 stress = Vec6::Zero();
  std::vector<Vec3> vertices;  // empty if this frame has none
};

struct ResultsEnergy {
  double kinetic = 0, potential = 0, elastic = 0, contact = 0, friction = 0, damping = 0, total = 0;
  double integration = 0;  // absent in files written before it was added: 0
  double ground_input = 0;  // work of the ground motion's inertial load; written only with ground motion
};

/// The ground's motion at a frame's time (docs/ground-motion.md): only with run control
/// ground_motion. Block motion is relative to the terrain; absolute = relative + the ground's.
struct ResultsGround {
  Vec3 displacement = Vec3::Zero(), velocity = Vec3::Zero(), acceleration = Vec3::Zero();
};

struct ResultsFrame {
  long frame = 0, step = 0;
  double time = 0;
  std::vector<ResultsBlockFrame> blocks;
  int open = 0, locked = 0, sliding = 0;
  ResultsEnergy energy;
  std::vector<Vec3> measured_points;
  bool has_ground = false;  // the line has "ground" (and energy "ground_input")
  ResultsGround ground;
  std::vector<ResultsObstacleLoad> obstacles;  // per obstacle of the header (none: no key)
  /// Some block's vertices are given (version 2 may leave out the rigid blocks' of such a frame).
  bool has_vertices() const {
    for (const ResultsBlockFrame& b : blocks)
      if (!b.vertices.empty()) return true;
    return false;
  }
};

/// A `warning` line (docs/results-format.md): what makes the run's results doubtful.
using ResultsWarning = RunWarning;

/// The header line's settings: the contact and step settings the run resolved.
struct ResultsSettings {
  double penalty = 0, shear_stiffness = 0, friction_angle_deg = 0, cohesion = 0;
  Vec3 gravity = Vec3::Zero();
  double dynamic_ratio = 1;
  double contact_tolerance = 0, max_penetration = 0, max_displacement = 0, block_size = 0;
  std::vector<double> block_contact_tolerance, block_displacement_limit;  // per block
  /// Per block: "deformable" (12 unknowns), "rigid" (6) or "fixed" (0); files written before
  /// block_model existed lack it (read as all deformable).
  std::vector<std::string> block_models;
  // How the run was computed (not physics: results do not depend on the thread count): the
  // threads of a step and the solver in use ("cholmod" or "cg"; `solver auto` resolved).
  int threads = 0;  // 0 = not recorded (files before these fields)
  std::string solver;
};

struct ResultsMeasuredPoint {
  int block = 0;
  Vec3 position = Vec3::Zero();  // at the start
};

/// The header line: the scene at the start and how it is run.
struct ResultsHeader {
  int version = 0;
  std::string scene_file, control_file, run_control, crs_wkt;
  Vec3 origin = Vec3::Zero();
  std::vector<ResultsBlockInfo> blocks;
  bool has_terrain = false;
  std::string terrain_name;
  double terrain_x0 = 0, terrain_y0 = 0, terrain_cell_size = 0;
  int terrain_ncols = 0, terrain_nrows = 0;
  ResultsSettings settings;
  std::vector<ResultsMeasuredPoint> measured_points;
  std::vector<ResultsObstacleInfo> obstacles;  // fixed blocks (none: no key)
  /// What the run left out because the scene cannot use it (docs/results-format.md, `omitted`);
  /// empty in files written before it existed.
  std::vector<std::string> omitted;
};

/// The `end` line.
struct ResultsEnd {
  std::string status;  // "complete", "interrupted" or "failed: ..."
  long steps = 0;
  double time = 0, wall_seconds = 0;
  double detect = 0, match = 0, assemble = 0, solve = 0, states = 0, update = 0;  // stage seconds
  long attempts = 0, open_close_iterations = 0;
  double detect_block_block = 0;  // of detect: the block-block broad and narrow phases (s)
};

/// The `peaks` line: per-step peaks accumulated by dda-run on the DEM grid split split x split
/// (docs/results-format.md); only the pixels material reached.
struct ResultsPeaks {
  int split = 0, ncols = 0, nrows = 0;
  double cell_size = 0;
  long steps = 0, line_samples = 0, full_samples = 0;
  struct Pixel {
    long index = 0;
    double thickness = 0, speed = 0, pressure = 0, energy = 0, arrival = 0;
  };
  std::vector<Pixel> pixels;
};

/// A whole results file as read: the header, then every line of the run.
struct Results : ResultsHeader {
  std::vector<ResultsStep> steps;
  std::vector<ResultsFrame> frames;
  std::vector<ResultsWarning> warnings;  // in the order they were raised
  bool has_peaks = false;
  ResultsPeaks peaks;
  bool has_obstacle_loads = false;  // the `obstacles` line was read
  std::vector<ResultsObstacleLoad> obstacle_loads;  // per obstacle, over every step
  bool complete = false;     // the "end" line was read
  std::string status;        // its status ("complete", "interrupted", ...), empty if missing
  double wall_seconds = 0;
};

}  // namespace dda
