#pragma once
// The results file's records (io/results.h) made from a simulation's state: what the run hands
// to ResultsWriter, so that the writer knows the format and nothing of the simulation.
#include <string>

#include "io/results.h"
#include "sim/simulation.h"

namespace dda {

/// The header: start geometry, terrain grid, resolved settings and run control.
ResultsHeader results_header(const Simulation& sim, const std::string& scene_file, const std::string& control_file);
ResultsStep results_step(const StepReport& r);
/// The state now; block vertices only if `with_vertices`.
/// `rigid_vertices` false leaves out the rigid and fixed blocks' vertices (header `omitted`
/// rigid_vertices: they follow from the centroid and rotation).
ResultsFrame results_frame(const Simulation& sim, long frame_number, bool with_vertices, bool rigid_vertices = true);
/// Per obstacle (Scene::obstacles), its load now and over every step so far (`obstacles` line).
std::vector<ResultsObstacleLoad> results_obstacle_loads(const Simulation& sim);
ResultsEnd results_end(const Simulation& sim, const std::string& status, double wall_seconds);

}  // namespace dda
