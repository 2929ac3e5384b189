// The run's checks of itself (sim/run_checks.h).
#include "sim/run_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/simulation.h"  // block_box_size

namespace dda {
namespace {

std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

double mass(const BlockState& b) { return b.density * b.mass.volume; }

double size(const BlockState& b) { return block_box_size(b.shape); }

RunWarning warning(const std::string& code, const std::string& message, long step, double time, int block = -1) {
  RunWarning w;
  w.code = code;
  w.message = message;
  w.step = step;
  w.time = time;
  w.block = block;
  return w;
}

}  // namespace

std::string off_terrain_side(const Terrain& t, const BlockState& b) {
  const Vec3& c = b.mass.centroid;
  const ObtGrid& gr = t.grid;
  if (c.z() < t.base_z) return "below the base";
  if (c.x() < gr.x0) return "west";
  if (c.x() > gr.x1()) return "east";
  if (c.y() < gr.y0) return "south";
  if (c.y() > gr.y1()) return "north";
  return "";
}

std::vector<RunWarning> start_checks(const Scene& scene, const std::vector<BlockState>& blocks,
                                     const Energies& e, double dt, double penalty,
                                     const std::vector<double>& block_ctl, bool settle_converged,
                                     RunCheckState& s) {
  std::vector<RunWarning> out;
  s = RunCheckState{};
  s.energy0 = e.total();
  s.potential0 = e.potential;
  s.kinetic0 = e.kinetic;
  s.off.assign(blocks.size(), 0);
  if (blocks.empty()) return out;
  // A contact spring p on the lightest block rings with period 2 pi sqrt(m / p); a step longer
  // than a quarter of it cannot follow a bounce or an impact.
  size_t light = 0;
  for (size_t b = 1; b < blocks.size(); ++b)
    if (mass(blocks[b]) < mass(blocks[light])) light = b;
  const double period = 2 * 3.14159265358979323846 * std::sqrt(mass(blocks[light]) / penalty);
  if (dt > 0.25 * period)
    out.push_back(warning("time_step", "time_step " + g(dt) + " s is longer than a quarter of the contact period " +
                                           g(period) + " s of block " + scene.blocks[light].name + " (" +
                                           g(mass(blocks[light])) + " kg on springs of " + g(penalty) +
                                           " N/m): impacts and rebounds are not resolved; use time_step <= " +
                                           g(0.1 * period) + " s",
                          0, 0, static_cast<int>(light)));
  for (size_t b = 0; b < blocks.size(); ++b) {
    const double L = size(blocks[b]), ctl = block_ctl[b];
    if (L < 2 * ctl)
      out.push_back(warning("small_block", "block " + scene.blocks[b].name + " (" + g(L) +
                                               " m) is smaller than twice the contact tolerance " + g(ctl) +
                                               " m: its contacts are found too far away to be right; lower "
                                               "contact_tolerance or leave it out",
                            0, 0, static_cast<int>(b)));
  }
  if (!settle_converged)
    out.push_back(warning("settle", "the start-of-run equilibrium did not converge in its static steps: blocks "
                                    "that touch at the start may jolt in the first steps (run control settle)",
                          0, 0));
  return out;
}

static bool open_close_check(RunCheckState& s, const StepFacts& f, RunWarning& w) {
  // 5 %: on +-1 cm noisy terrain, where the answer is within 0.3 %, the rate is 4.7 %; at p = 40 E L
  // it is 6-9 % at every dt.
  if (s.open_close_raised || s.steps < 100 || s.open_close_cuts <= s.steps / 20) return false;
  s.open_close_raised = true;
  w = warning("open_close", std::to_string(s.open_close_cuts) + " of the first " + std::to_string(s.steps) +
                                " steps were redone because their contact states did not settle (open-close): "
                                "the contacts chatter and the results may be off by percents; lower the penalty "
                                "towards E x block size, or raise open_close_limit",
              f.step, f.time);
  return true;
}

std::vector<RunWarning> step_checks(const Scene& scene, const std::vector<BlockState>& blocks, const StepFacts& f,
                                    RunCheckState& s, std::vector<int>& left) {
  std::vector<RunWarning> out;
  left.clear();
  ++s.steps;
  if (f.forced) {
    ++s.forced;
    if (!s.forced_raised) {
      s.forced_raised = true;
      out.push_back(warning("forced_steps", "step " + std::to_string(f.step) + " (t = " + g(f.time) +
                                                " s) was accepted at the smallest time step although its checks "
                                                "failed: " + (f.forced_cause.empty() ? "contacts there are not resolved; use a smaller time_step "
                                                "or time_step_rule automatic" : f.forced_cause),
                            f.step, f.time));
    }
  }
  s.displacement_cuts += f.displacement_cuts;
  if (!s.cuts_raised && s.steps >= 100 && s.displacement_cuts > s.steps / 10) {
    s.cuts_raised = true;
    out.push_back(warning("time_step", std::to_string(s.displacement_cuts) + " of the first " + std::to_string(s.steps) +
                                           " steps were cut because blocks moved more than the displacement limit: "
                                           "time_step " + g(f.time_step) + " s is too large for it; use a smaller time_step "
                                           "or time_step_rule automatic",
                          f.step, f.time));
  }
  // Contact states that flip back and forth within a step (open-close) make the step redo itself
  // at a smaller dt; when that is the rule rather than the exception the contacts chatter (a
  // penalty far stiffer than the blocks themselves, for one), and the answer is off by percents
  // although every accepted step converged: 3.5 % too much deceleration at p = 40 E L. Judged
  // over 2,000 steps or more (and at the end), so that a landing's burst of cuts does not count.
  s.open_close_cuts += f.open_close_cuts;
  if (s.steps >= 2000) {
    RunWarning w;
    if (open_close_check(s, f, w)) out.push_back(std::move(w));
  }
  // Energy: the total (with friction, damping and the time integration's loss counted) stays
  // within 1 % of what the run has put into motion (potential released, the initial kinetic
  // energy and the ground motion's work), or of a small floor (lifting every block by 0.1 % of its size).
  s.released = std::max(s.released, s.potential0 - f.energies.potential + s.kinetic0 + f.energies.ground_input);
  if (!s.energy_raised) {
    double floor = 0;
    for (const BlockState& b : blocks) floor += 1e-3 * mass(b) * 9.81 * size(b);
    const double drift = f.energies.total() - s.energy0, scale = std::max(s.released, floor);
    if (std::fabs(drift) > 0.01 * scale) {
      s.energy_raised = true;
      out.push_back(warning("energy_balance", "at t = " + g(f.time) + " s the total energy has drifted by " + g(drift) +
                                                  " J, " + g(100 * drift / scale) +
                                                  " % of the energy released so far: the run's contacts are not "
                                                  "resolved; use a smaller time_step",
                            f.step, f.time));
    }
  }
  if (scene.terrain) {
    for (size_t b = 0; b < blocks.size(); ++b) {
      if (s.off[b]) continue;
      const std::string side = off_terrain_side(*scene.terrain, blocks[b]);
      if (side.empty()) continue;
      s.off[b] = 1;
      left.push_back(static_cast<int>(b));
      const std::string where = side == "below the base" ? "fell below the terrain's base"
                                                         : "left the terrain on its " + side + " edge";
      out.push_back(warning("off_terrain", "block " + scene.blocks[b].name + " " + where + " at t = " + g(f.time) +
                                               " s (run control off_terrain: stop, remove or continue)",
                            f.step, f.time, static_cast<int>(b)));
    }
  }
  return out;
}

std::vector<RunWarning> end_checks(const StepFacts& last, RunCheckState& s) {
  std::vector<RunWarning> out;
  RunWarning w;
  if (open_close_check(s, last, w)) out.push_back(std::move(w));
  if (s.forced > 1)
    out.push_back(warning("forced_steps", std::to_string(s.forced) + " of " + std::to_string(s.steps) +
                                              " steps were forced in all",
                          last.step, last.time));
  return out;
}

}  // namespace dda
