#pragma once
// Stage "check the run" (issue: a run is right at the defaults, or it tells its user why not).
// After every accepted step, and once at the start, the run looks at itself and raises warnings
// (model/run_warning.h) for what makes its results doubtful: forced steps, an energy balance that
// does not close, blocks that leave the terrain, a time step too large for the contact stiffness
// or the displacement limit, blocks far smaller than the contact tolerance. Each kind is raised
// once (with a count where it repeats); the state that remembers that is owned by the caller.
#include <string>
#include <vector>

#include "model/scene.h"
#include "sim/block_state.h"
#include "sim/energy.h"
#include "model/run_warning.h"

namespace dda {

/// Where a block is with respect to the terrain: inside its footprint and above its base, or
/// which way it left ("west" (x < x0), "east", "south" (y < y0), "north", "below the base").
std::string off_terrain_side(const Terrain& terrain, const BlockState& block);

/// The check's memory: what has been raised, and the run's energy scale.
struct RunCheckState {
  long forced = 0, displacement_cuts = 0, open_close_cuts = 0, steps = 0;
  bool forced_raised = false, energy_raised = false, cuts_raised = false, open_close_raised = false;
  double energy0 = 0;          // total energy at the start (after the settle)
  double potential0 = 0, kinetic0 = 0;
  double released = 0;         // largest potential released + initial kinetic so far (J)
  std::vector<char> off;       // per block: left the terrain (reported)
};

/// Warnings at the start of a run: the time step against the stiffest contact spring's period
/// on the lightest block, blocks much smaller than the contact tolerance, a settle that did not
/// converge. Also records the energy scale in `state`.
std::vector<RunWarning> start_checks(const Scene& scene, const std::vector<BlockState>& blocks,
                                     const Energies& energies, double dt, double penalty,
                                     const std::vector<double>& block_ctl, bool settle_converged,
                                     RunCheckState& state);

/// What one accepted step needs to be checked.
struct StepFacts {
  long step = 0;
  double time = 0, dt = 0;
  double time_step = 0;       // the run's time step (run control), which cuts reduce
  bool forced = false;
  std::string forced_cause;   // forced for a contact deeper than its limit: why and what to do (sim/penetration_cause.h)
  int displacement_cuts = 0;  // cuts of this step for the displacement limit
  int open_close_cuts = 0;    // cuts of this step because its contact states did not settle
  Energies energies;
};

/// Warnings after an accepted step. Blocks that left the terrain are returned in `left` (indices),
/// each once; the caller applies the run's OffTerrain policy.
std::vector<RunWarning> step_checks(const Scene& scene, const std::vector<BlockState>& blocks, const StepFacts& f,
                                    RunCheckState& state, std::vector<int>& left);

/// Warnings at the end of a run: totals of what repeated (forced steps, displacement cuts).
std::vector<RunWarning> end_checks(const StepFacts& last, RunCheckState& state);

}  // namespace dda
