#pragma once
// Checks before a run, so that bad input gives one clear line and no results file:
// material and contact property ranges, the time step against the scene, block shapes (closed,
// outward oriented), and blocks that overlap each other, the terrain or an obstacle at the start.
#include <string>

#include "model/run_control.h"
#include "model/scene.h"
#include "sim/overlap.h"  // deepest_overlap

namespace dda {

/// Throws InputError "<scene_name>: material NAME: ..." / "block NAME: ..." for the first problem;
/// a time step the scene cannot run (above 1e7 sqrt(m / p) of its lightest block) is refused as
/// "<run control>:LINE: time_step ... cannot run on this scene: ..." (docs/run-control.md, Ranges).
void validate_scene_for_run(const Scene& scene, const RunControl& rc, const std::string& scene_name);

}  // namespace dda
