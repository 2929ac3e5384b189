// dda-run: runs a 3D-DDA simulation of a scene (BLK) under a run control file and streams the
// results (docs/results-format.md).
//
// Sample run:
//   dda-run samples/paper-simple/site.blk samples/paper-simple/run.ctl -o results.ddr
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>

#include "io/blk.h"
#include "io/results_writer.h"
#include "io/run_control.h"
#include "post/peak_accumulator.h"
#include "sim/simulation.h"
#include "sim/validate_run.h"
#include "util/atomic_file.h"
#include "util/heap.h"
#include "util/tool_main.h"

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) { g_interrupted = true; }

bool frame_due(const dda::RunControl& rc, const dda::Simulation& sim, double& next_time) {
  if (sim.finished()) return true;
  if (rc.output_time_interval > 0) {
    if (sim.time() + 1e-12 >= next_time) {
      while (next_time <= sim.time() + 1e-12) next_time += rc.output_time_interval;
      return true;
    }
    return false;
  }
  return rc.output_interval > 0 && sim.steps_done() % rc.output_interval == 0;
}

// A step that leaves a block's state non-finite has broken down numerically (the engine does not
// check every value each step); the run must not go on writing null frames as if complete.
void check_finite_state(const dda::Simulation& sim) {
  for (size_t i = 0; i < sim.blocks().size(); ++i) {
    const dda::BlockState& b = sim.blocks()[i];
    if (!b.last_step.allFinite() || !b.velocity.allFinite() || !b.stress.allFinite() || !b.mass.centroid.allFinite())
      throw std::runtime_error("block " + sim.scene().blocks[i].name +
                               ": displacement, velocity or stress is not a finite number");
  }
}

std::string fmt_seconds(double s) {
  char buf[32];
  if (s < 120) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 7200) std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  dda::keep_freed_heap();
  CLI::App app{"Runs a 3D-DDA landslide simulation: scene (BLK) + run control -> results (JSON Lines)",
               "dda-run"};
  std::string blk_path, ctl_path, out_path = "results.ddr";
  bool quiet = false, strict = false;
  app.add_option("scene", blk_path, "scene file (.blk)")->required();
  app.add_option("control", ctl_path, "run control file (docs/run-control.md)")->required();
  app.add_option("-o,--output", out_path, "results file, JSON Lines (docs/results-format.md)")->capture_default_str();
  app.add_flag("-q,--quiet", quiet, "no progress line on stderr (warnings are still printed)");
  app.add_flag("--strict", strict, "a warning about the run (forced steps, energy balance, a block off the terrain...) "
                                   "ends it with exit code 1");
  return dda::run_tool(app, argc, argv, [&] {
    using Clock = std::chrono::steady_clock;
    // 1. read and check everything before the results file is created
    dda::refuse_overwrite(out_path, {blk_path, ctl_path});
    const dda::Scene scene = dda::read_blk(blk_path);
    const dda::RunControl rc = dda::read_run_control(ctl_path);
    dda::validate_scene_for_run(scene, rc, blk_path);
    dda::Simulation sim(scene, rc);

    // 2. stream the results
    dda::ResultsWriter out(out_path);
    out.header(sim, blk_path, ctl_path);
    long frame = 0, frames_with_vertices = 0;
    auto write_frame = [&](bool last) {
      const bool verts = last || frame == 0 || (rc.vertices_every > 0 && frame % rc.vertices_every == 0);
      out.frame(sim, frame++, verts);
      frames_with_vertices += verts;
    };
    const bool tty_progress = !quiet;
    bool tty_progress_line = false;  // the progress line is on the terminal without its newline
    // Warnings go to stderr and into the results as they arise; with --strict the first ends the run.
    size_t reported = 0;
    std::string strict_failure;
    auto report_warnings = [&] {
      for (; reported < sim.warnings().size(); ++reported) {
        const dda::RunWarning& w = sim.warnings()[reported];
        if (tty_progress_line) std::cerr << "\n";
        tty_progress_line = false;
        std::cerr << "dda-run: warning: " << w.message << "\n";
        out.warning(w);
        if (strict && strict_failure.empty()) strict_failure = w.message;
      }
    };
    write_frame(false);
    report_warnings();
    dda::PeakAccumulator peaks = dda::make_peak_accumulator(sim);  // PEAKS HOOK 1/3: peaks over every step
    dda::accumulate_peaks(peaks, sim, true);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const auto t0 = Clock::now();
    auto last_progress = t0;
    double next_time = rc.output_time_interval;
    std::string status = "complete";
    try {
      while (!sim.finished() && strict_failure.empty()) {
        if (g_interrupted) {
          // Before its first step the run has nothing to keep: an earlier file of that name stays.
          if (!out.published())
            throw dda::InputError("interrupted before the first step; " + out_path + " was left as it was");
          status = "interrupted";
          break;
        }
        const dda::StepReport r = sim.step();
        check_finite_state(sim);
        out.step(r, dda::accumulate_peaks(peaks, sim, sim.finished()));  // PEAKS HOOK 2/3
        out.publish();  // the run has started well: from now on the results file is this run's
        report_warnings();
        const bool last = sim.finished();
        if (frame_due(rc, sim, next_time)) write_frame(last);
        const auto now = Clock::now();
        if (tty_progress && (std::chrono::duration<double>(now - last_progress).count() > 0.25 || last)) {
          last_progress = now;
          const double wall = std::chrono::duration<double>(now - t0).count();
          const double rate = wall > 0 ? sim.steps_done() / wall : 0;
          double frac = rc.steps > 0 ? double(sim.steps_done()) / rc.steps : sim.time() / rc.end_time;
          frac = std::min(1.0, std::max(frac, 1e-12));
          char buf[200];
          std::snprintf(buf, sizeof buf, "\rdda-run: step %ld%s  t = %.4f s  dt = %.2e s  %.0f steps/s  ETA %s   ",
                        sim.steps_done(), rc.steps > 0 ? ("/" + std::to_string(rc.steps)).c_str() : "",
                        sim.time(), r.dt, rate, fmt_seconds(wall * (1 - frac) / frac).c_str());
          std::cerr << buf << std::flush;
          tty_progress_line = true;
        }
      }
    } catch (const dda::InputError& e) {
      if (tty_progress) std::cerr << "\n";
      if (!out.published()) throw;  // the interruption above
      if (peaks.active) out.extra_line(dda::peaks_line(peaks));  // PEAKS HOOK 3/3 (before every finish)
      out.finish(sim, std::string("failed: ") + e.what(),
                 std::chrono::duration<double>(Clock::now() - t0).count());
      throw;
    } catch (const std::exception& e) {
      // Inputs were checked before the run: a failure now (the solver meeting a matrix that is
      // not positive definite, say) is a numerical breakdown, reported as an internal error.
      if (tty_progress) std::cerr << "\n";
      const std::string what = "numerical breakdown in step " + std::to_string(sim.steps_done() + 1) + " (t = " +
                               std::to_string(sim.time()) + " s): " + e.what();
      if (peaks.active) out.extra_line(dda::peaks_line(peaks));  // PEAKS HOOK 3/3
      out.finish(sim, "failed: " + what, std::chrono::duration<double>(Clock::now() - t0).count());
      throw dda::InternalError(what + "; " + out_path + " holds the run up to there (status failed)");
    }
    const bool interrupted = status == "interrupted";
    if (!interrupted) {
      sim.finish_checks();
      report_warnings();
      // A block that left the terrain under off_terrain stop ends the run early (the last step's
      // frame is written by the loop); --strict ends it at the first warning.
      if (!strict_failure.empty()) status = "failed: --strict: " + strict_failure;
      else if (!sim.stop_reason().empty()) status = "stopped: " + sim.stop_reason();
    }
    if (interrupted || !strict_failure.empty()) write_frame(true);
    if (peaks.active) out.extra_line(dda::peaks_line(peaks));  // PEAKS HOOK 3/3
    out.finish(sim, status, std::chrono::duration<double>(Clock::now() - t0).count());
    if (tty_progress_line) std::cerr << "\n";
    if (!strict_failure.empty())
      throw dda::InputError("--strict: " + strict_failure + " (" + out_path + " holds the run up to there)");
    if (interrupted) throw dda::InputError("interrupted at step " + std::to_string(sim.steps_done()) +
                                                    "; " + out_path + " holds the frames so far");
  });
}
