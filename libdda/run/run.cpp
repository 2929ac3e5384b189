// The run loop around Simulation::step (run/run.h): results lines, frame schedule, warnings,
// strict mode, interruption, checkpoints and the end status.
#include "run/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "peaks/peak_accumulator.h"
#include "sim/energy.h"
#include "sim/results_records.h"
#include "util/error.h"

namespace dda {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Whether a time schedule (a frame or checkpoint every `interval` s) is due at time t; if so,
// advances `next` past t by whole intervals: one addition per interval (the frame times of every
// run so far), but a jump when many intervals fit in one step and a way out when the interval is
// below next's resolution, so that a tiny interval gives one per step, not a hang.
bool time_due(double t, double interval, double& next) {
  const double target = t + 1e-12;
  if (target < next) return false;
  if (target - next > 1e6 * interval) next += std::floor((target - next) / interval) * interval;
  while (next <= target) {
    const double n = next + interval;
    if (!(n > next)) {
      next = std::nextafter(target, HUGE_VAL);
      break;
    }
    next = n;
  }
  return true;
}

// Whether a frame is due after the step just taken.
bool frame_due(const RunControl& rc, const Simulation& sim, double& next_time) {
  if (sim.finished()) return true;
  if (rc.output_time_interval > 0) return time_due(sim.time(), rc.output_time_interval, next_time);
  return rc.output_interval > 0 && sim.steps_done() % rc.output_interval == 0;
}

// The same for checkpoints (checkpoint_interval in steps or simulated seconds).
bool checkpoint_due(const RunControl& rc, const Simulation& sim, double& next_time) {
  if (rc.checkpoint_steps > 0) return sim.steps_done() % rc.checkpoint_steps == 0;
  return rc.checkpoint_time > 0 && time_due(sim.time(), rc.checkpoint_time, next_time);
}

// A step that leaves a block's state non-finite has broken down numerically (the engine does not
// check every value each step); the run must not go on writing null frames as if complete.
void check_finite_state(const Simulation& sim) {
  for (size_t i = 0; i < sim.blocks().size(); ++i) {
    const BlockState& b = sim.blocks()[i];
    if (!b.last_step.allFinite() || !b.velocity.allFinite() || !b.stress.allFinite() || !b.mass.centroid.allFinite())
      throw std::runtime_error("block " + sim.scene().blocks[i].name +
                               ": displacement, velocity or stress is not a finite number");
  }
}

// Run control stop_at_rest: whether the kinetic energy has now stayed below its share of the peak
// so far for the time asked (the landslide has stopped). The state is in `prog` (checkpointed).
bool rest_reached(const RunControl& rc, const Simulation& sim, RunProgress& prog) {
  if (!(rc.rest_ratio > 0)) return false;
  double ke = 0;  // kinetic only: the other energies (strain needs E^-1 per block) are not wanted each step
  for (const BlockState& b : sim.blocks()) ke += kinetic_energy(b);
  prog.peak_kinetic = std::max(prog.peak_kinetic, ke);
  // while the ground still shakes (run control ground_motion), a landslide at rest may yet move
  const bool shaking = !rc.ground_motion.empty() && sim.time() < ground_motion_end(rc.ground_motion);
  if (!(prog.peak_kinetic > 0) || ke > rc.rest_ratio * prog.peak_kinetic || shaking) {
    prog.rest_since = -1;
    return false;
  }
  if (prog.rest_since < 0) prog.rest_since = sim.time();
  return sim.time() - prog.rest_since >= rc.rest_time * (1 - 1e-12);
}

// The per-step peaks of a checkpoint onto a fresh accumulator of this scene (its grid and scratch):
// the saved state must fit that grid and the blocks.
void restore_peaks(PeakAccumulator& fresh, const PeakAccumulator& saved, const Scene& scene, const std::string& name) {
  const size_t nblocks = scene.blocks.size();
  if (fresh.active && saved.active) {  // the grid of the start's split (the blocks have moved since)
    if (saved.maps.grid.split < 1 || saved.maps.grid.split > 64)
      throw InputError(name + ": peaks: raster split " + std::to_string(saved.maps.grid.split) + " out of range [1, 64]");
    fresh.maps = PeakMaps(peak_grid(scene.terrain->grid, saved.maps.grid.split));
    fresh.scratch = InstantSample(fresh.maps.grid.size());
  }
  const size_t n = fresh.maps.grid.size();
  PixelPages pages = saved.maps.pages;  // the held pages, as saved; their index rebuilt for this grid
  auto fits = [&](size_t got) { return got == pages.grid_page.size() * PixelPages::kPage; };
  const PeakMaps& m = saved.maps;
  if (saved.active != fresh.active || !pages.rebuild(n) || !fits(m.thickness.size()) || !fits(m.speed.size()) || !fits(m.pressure.size()) ||
      !fits(m.energy.size()) || !fits(m.arrival.size()) || !fits(m.reach.size()))
    throw InputError(name + ": peaks: the per-step peak maps do not fit this scene's raster grid (" + std::to_string(n) +
                     " pixels)");
  if (saved.density.size() != nblocks || saved.sampled_speed.size() != nblocks || saved.full_vertices.size() != nblocks ||
      saved.sampled_vertices.size() != nblocks)
    throw InputError(name + ": peaks: per-block state for another number of blocks than the scene's " +
                     std::to_string(nblocks));
  InstantSample scratch = std::move(fresh.scratch);
  const PeakGrid grid = fresh.maps.grid;
  fresh = saved;
  fresh.maps.grid = grid;
  fresh.maps.pages = std::move(pages);
  fresh.scratch = std::move(scratch);
}

}  // namespace

std::string default_checkpoint_path(const std::string& results_path) { return results_path + ".ckpt"; }

RunSummary run(const Scene& scene, const RunControl& rc, ResultsWriter& results, const RunOptions& options,
               const RunCallbacks& cb) {
  const Checkpoint* resume = options.resume;
  const std::unique_ptr<Simulation> owned =
      resume ? std::make_unique<Simulation>(scene, rc, resume->state, options.finder, options.matcher)
             : std::make_unique<Simulation>(scene, rc, options.finder, options.matcher);
  Simulation& sim = *owned;
  const bool checkpoints = !options.checkpoint_file.empty() && (rc.checkpoint_steps > 0 || rc.checkpoint_time > 0);
  RunProgress prog;
  std::string header;
  if (resume) {
    prog = resume->progress;
    header = resume->results_header;
  } else {
    prog.next_frame_time = rc.output_time_interval;
    prog.next_checkpoint_time = rc.checkpoint_time;
    header = results.header(results_header(sim, options.scene_file, options.control_file));
  }
  auto write_frame = [&](bool last) {
    const bool verts = last || prog.frame == 0 || (rc.vertices_every > 0 && prog.frame % rc.vertices_every == 0);
    results.frame(results_frame(sim, prog.frame, verts, rc.rigid_vertices || last || prog.frame == 0));
    if (cb.on_frame) cb.on_frame(prog.frame, verts, sim);
    ++prog.frame;
    prog.frames_with_vertices += verts;
  };
  // Warnings go to the caller and into the results as they arise; with strict the first ends the run.
  std::string strict_failure;
  auto report_warnings = [&] {
    for (; prog.warnings_reported < sim.warnings().size(); ++prog.warnings_reported) {
      const RunWarning& w = sim.warnings()[prog.warnings_reported];
      if (cb.on_warning) cb.on_warning(w);
      results.warning(w);
      if (options.strict && strict_failure.empty()) strict_failure = w.message;
    }
  };
  if (!resume) write_frame(false);
  report_warnings();
  // Peak-intensity maps over every step (the results' `peaks` line; dda-post prefers it to frames).
  PeakAccumulator peaks = make_peak_accumulator(sim);
  if (resume) restore_peaks(peaks, resume->peaks, scene, "checkpoint");
  else accumulate_peaks(peaks, sim, true);

  RunSummary sum;
  const auto t0 = Clock::now();
  const double wall_before = prog.wall_seconds;
  auto wall = [&] { return wall_before + seconds_since(t0); };
  auto finish = [&](const std::string& end_status) {
    if (peaks.active) results.extra_line(peaks_line(peaks));
    if (!scene.obstacles.empty()) {
      std::vector<std::string> names;
      for (const Block& o : scene.obstacles) names.push_back(o.name);
      results.obstacles(names, results_obstacle_loads(sim));
    }
    results.finish(results_end(sim, end_status, wall()));
  };
  auto write_checkpoint_now = [&] {
    const auto c0 = Clock::now();
    Checkpoint c;
    c.scene_file = options.scene_file;
    c.control_file = options.control_file;
    c.results_file = results.path();
    c.scene_digest = options.scene_digest;
    c.run_control = format_run_control(rc);
    c.results_header = header;
    c.progress = prog;
    c.progress.results_bytes = results.flush();
    c.progress.wall_seconds = wall();
    c.state = sim.state();
    c.peaks = peaks;
    c.peaks.scratch = InstantSample();
    sum.checkpoint_bytes = write_checkpoint(c, options.checkpoint_file);
    ++sum.checkpoints;
    sum.checkpoint_seconds += seconds_since(c0);
    if (cb.on_checkpoint) cb.on_checkpoint(options.checkpoint_file, sim.steps_done());
  };
  auto fill = [&](RunOutcome outcome, const std::string& status) {
    sum.outcome = outcome;
    sum.status = status;
    sum.steps = sim.steps_done();
    sum.time = sim.time();
    sum.frames = prog.frame;
    sum.frames_with_vertices = prog.frames_with_vertices;
    sum.wall_seconds = wall();
    return sum;
  };

  std::string status = "complete";
  bool at_rest = false;
  try {
    while (!sim.finished() && strict_failure.empty()) {
      if (options.interrupt && options.interrupt->load()) {
        // Before its first step the run has nothing to keep: an earlier file of that name stays.
        if (!results.published()) return fill(RunOutcome::NotStarted, "");
        status = "interrupted";
        break;
      }
      const StepReport r = sim.step();
      check_finite_state(sim);
      at_rest = rest_reached(rc, sim, prog);
      const bool last = sim.finished() || at_rest;
      ResultsStep record = results_step(r);
      record.max_speed = accumulate_peaks(peaks, sim, last);
      results.step(record);
      results.publish();  // the run has started well: from now on the results file is this run's
      report_warnings();
      if (frame_due(rc, sim, prog.next_frame_time) || at_rest) write_frame(last);
      if (checkpoints && !last && strict_failure.empty() && checkpoint_due(rc, sim, prog.next_checkpoint_time))
        write_checkpoint_now();
      if (cb.on_step) cb.on_step(r, sim);
      if (at_rest) break;
    }
  } catch (const InputError& e) {
    if (!results.published()) throw;
    finish(std::string("failed: ") + e.what());
    throw;
  } catch (const std::exception& e) {
    // Inputs were checked before the run: a failure now (the solver meeting a matrix that is
    // not positive definite, say) is a numerical breakdown.
    const std::string what = "numerical breakdown in step " + std::to_string(sim.steps_done() + 1) + " (t = " +
                             std::to_string(sim.time()) + " s): " + e.what();
    finish("failed: " + what);
    fill(RunOutcome::Breakdown, "failed: " + what);
    sum.message = what;
    return sum;
  }
  const bool interrupted = status == "interrupted";
  RunOutcome outcome = interrupted ? RunOutcome::Interrupted : RunOutcome::Complete;
  // A checkpoint at the interruption: the restart continues from exactly here (the last frame
  // below is cut off again).
  if (interrupted && checkpoints) write_checkpoint_now();
  if (!interrupted) {
    sim.finish_checks();
    report_warnings();
    // A block that left the terrain under off_terrain stop ends the run early (the last step's
    // frame is written by the loop); strict ends it at the first warning.
    if (!strict_failure.empty()) {
      status = "failed: --strict: " + strict_failure;
      outcome = RunOutcome::Strict;
    } else if (!sim.stop_reason().empty()) {
      status = "stopped: " + sim.stop_reason();
      outcome = RunOutcome::Stopped;
    } else if (at_rest) {
      char why[200];
      std::snprintf(why, sizeof why,
                    "stopped: at rest: kinetic energy below %g of its peak (%.6g J) since t = %.6g s, for %g s",
                    rc.rest_ratio, prog.peak_kinetic, prog.rest_since, rc.rest_time);
      status = why;
      outcome = RunOutcome::Stopped;
    }
  }
  if (interrupted || !strict_failure.empty()) write_frame(true);
  finish(status);
  // A finished run's checkpoint is of no more use (an interrupted or failed one's is kept).
  if (checkpoints && (outcome == RunOutcome::Complete || outcome == RunOutcome::Stopped))
    std::remove(options.checkpoint_file.c_str());
  fill(outcome, status);
  if (outcome == RunOutcome::Strict) sum.message = strict_failure;
  return sum;
}

}  // namespace dda
