// dda-run: runs a 3D-DDA simulation of a scene (BLK) under a run control file and streams the
// results (docs/results-format.md). The run itself is the library call dda::run (run/run.h);
// this main parses the options, fills the request, prints progress and owns the signal flag.
//
// Sample run:
//   dda-run samples/paper-simple/site.blk samples/paper-simple/run.ctl -o results.ddr
// Continue a killed run from its checkpoint (run control checkpoint_interval):
//   dda-run --restart results.ddr.ckpt
#include <algorithm>
#include <atomic>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <unistd.h>

#include "io/blk.h"
#include "run/checkpoint.h"
#include "io/results_writer.h"
#include "io/run_control.h"
#include "run/run.h"
#include "sim/block_state.h"
#include "sim/validate_run.h"
#include "util/atomic_file.h"
#include "util/heap.h"
#include "util/parallel.h"
#include "util/tool_main.h"

namespace {

// Set by SIGINT/SIGTERM: the run stops after the current step (RunOptions::interrupt).
std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) { g_interrupted = true; }

// On a machine busier than its cores, a step's threads wait at every barrier for the one the kernel
// descheduled, and libgomp's waiters spin by default: paper-complex's first 20,000 steps took
// 26.8 s wall on 1 thread and 285.5 s on 2 with two other jobs running on the 2 cores
// (docs/performance.md). So `threads 0` (the default) takes the cores that are free: the cores
// less the 1-minute load average, rounded, at least 1 (OMP_NUM_THREADS, when set, decides
// instead). Results do not depend on the count. Returns the count and says why when it is fewer
// than the cores, or when an explicit count meets a busy machine.
template <class... Args>
void say(const char* format, Args... args) {
  char buf[400];
  std::snprintf(buf, sizeof buf, format, args...);
  std::cerr << buf;
}

int choose_threads(int requested, bool quiet) {
  const int cores = dda::resolve_threads(0);  // every core, or OMP_NUM_THREADS
  double load = -1;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = -1;
    std::fclose(f);
  }
  const long online = ::sysconf(_SC_NPROCESSORS_ONLN);
  if (load < 0 || online <= 0) return requested > 0 ? requested : cores;
  if (requested > 0) {
    if (!quiet && requested > 1 && load >= static_cast<double>(online))
      say("dda-run: note: load average %.1f on %ld cores: %d threads wait for each other on a busy "
          "machine; --threads 1 (or OMP_WAIT_POLICY=passive) is faster there, with the same results\n",
          load, online, requested);
    return requested;
  }
  if (std::getenv("OMP_NUM_THREADS") != nullptr || cores <= 1) return cores;
  const int free_cores = static_cast<int>(std::lround(static_cast<double>(online) - load));
  const int n = std::max(1, std::min(cores, free_cores));
  if (!quiet && n < cores)
    say("dda-run: %d of %d threads: load average %.1f, the other cores are busy (threads waiting for "
        "a busy core are slower than one; --threads N to choose; the results are the same)\n",
        n, cores, load);
  return n;
}

// block_model rigid on blocks that auto leaves deformable (E L < 100 p): their own compliance is
// then a real part of the contacts' and the rigid answer is a different model's (paper-complex,
// E L ~ 4 p: the centre of mass travels 4.4 % further, docs/verification.md). Say so, once.
void note_rigid_soft_blocks(const dda::Scene& scene, const dda::RunControl& rc) {
  const double p = scene.contact.normal_stiffness;
  if (rc.block_model != dda::BlockModelChoice::Rigid || !(p > 0)) return;
  int soft = 0;
  double least = 1e300;
  for (const dda::Block& b : scene.blocks) {
    const double ratio = scene.materials.at(static_cast<size_t>(b.material)).youngs_modulus * dda::block_box_size(b.shape) / p;
    if (ratio < dda::kAutoRigidStiffness) ++soft;
    least = std::min(least, ratio);
  }
  if (soft == 0) return;
  say("dda-run: note: block_model rigid: %d blocks are only %.3g x (least) stiffer than their contact "
      "springs (E L / p < %g): their strains carry up to %.0f %% of the contact compliance, so rigid "
      "results differ from deformable ones by percents (docs/verification.md)\n",
      soft, least, dda::kAutoRigidStiffness, 100 / (1 + least));
}

std::string fmt_seconds(double s) {
  char buf[32];
  if (s < 120) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 7200) std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

// Progress on stderr. On a terminal one line rewritten with '\r' at most four times a second;
// into a file or a pipe (a make log) a plain line every 5 s, so that the log stays readable.
// The ETA comes from the recent pace (an exponential average over about 10 s of wall time), not
// from the start's: dt cuts and impacts change the pace during a run. Warnings end the line.
class Progress {
 public:
  Progress(bool on, bool terminal, const dda::RunControl& rc) : on_(on), terminal_(terminal), rc_(rc) {}
  void step(const dda::StepReport& r, const dda::Simulation& sim) {
    if (!on_) return;
    const auto now = Clock::now();
    const double frac = fraction(sim);
    if (!started_) {  // rates count from this process's first step (a restart's too)
      started_ = true;
      t0_ = last_ = now;
      steps0_ = sim.steps_done();
      last_frac_ = frac;
    }
    const bool last = sim.finished();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (since <= (terminal_ ? 0.25 : 5.0) && !last) return;
    if (since > 0) {
      const double pace = (frac - last_frac_) / since;  // fraction of the run per second, recently
      pace_ = have_pace_ ? pace_ + (pace - pace_) * (1 - std::exp(-since / kPaceSeconds)) : pace;
      have_pace_ = true;
    }
    last_ = now;
    last_frac_ = frac;
    const double wall = std::chrono::duration<double>(now - t0_).count();
    const double rate = wall > 0 ? (sim.steps_done() - steps0_) / wall : 0;
    const std::string eta = have_pace_ && pace_ > 0 ? fmt_seconds((1 - frac) / pace_) : std::string("?");
    char buf[200];
    std::snprintf(buf, sizeof buf, "%sdda-run: step %ld%s  t = %.4f s  dt = %.2e s  %.0f steps/s  ETA %s%s",
                  terminal_ ? "\r" : "", sim.steps_done(),
                  rc_.steps > 0 ? ("/" + std::to_string(rc_.steps)).c_str() : "", sim.time(), r.dt, rate, eta.c_str(),
                  terminal_ ? "   " : "\n");
    std::cerr << buf << std::flush;
    line_ = terminal_;
  }
  void warning(const dda::RunWarning& w) {
    end_line();
    std::cerr << "dda-run: warning: " << w.message << "\n";
  }
  void end_line() {
    if (line_) std::cerr << "\n";
    line_ = false;
  }

 private:
  using Clock = std::chrono::steady_clock;
  static constexpr double kPaceSeconds = 10;
  double fraction(const dda::Simulation& sim) const {
    const double f = rc_.steps > 0 ? double(sim.steps_done()) / rc_.steps : sim.time() / rc_.end_time;
    return std::min(1.0, std::max(f, 0.0));
  }
  bool on_, terminal_;
  const dda::RunControl& rc_;
  bool started_ = false, line_ = false, have_pace_ = false;
  Clock::time_point t0_, last_;
  long steps0_ = 0;
  double last_frac_ = 0, pace_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  dda::keep_freed_heap();
  CLI::App app{"Runs a 3D-DDA landslide simulation: scene (BLK) + run control -> results (JSON Lines)",
               "dda-run"};
  std::string blk_path, ctl_path, out_path, checkpoint_path, restart_path;
  bool quiet = false, strict = false;
  int threads = -1;
  app.add_option("scene", blk_path, "scene file (.blk, '-' = standard input); with --restart, default: the checkpoint's");
  app.add_option("control", ctl_path,
                 "run control file (docs/run-control.md, '-' = standard input); with --restart, default: the checkpoint's");
  app.add_option("-o,--output", out_path,
                 "results file, JSON Lines (docs/results-format.md), '-' = standard output (e.g. into dda-post -); "
                 "default results.ddr, with --restart the checkpoint's");
  app.add_option("--checkpoint", checkpoint_path,
                 "where checkpoints go when the run control sets checkpoint_interval (default: <results>.ckpt; "
                 "docs/checkpoint-format.md)");
  app.add_option("--restart", restart_path,
                 "continue the run of this checkpoint into its results file (cut back to the checkpoint first)");
  app.add_option("--threads", threads,
                 "threads of a step, 0 = every core (overrides the run control's 'threads'; results are the same "
                 "for any count: docs/performance.md)")
      ->check(CLI::Range(0, 1024));
  app.add_flag("-q,--quiet", quiet, "no progress line on stderr (warnings are still printed)");
  app.add_flag("--strict", strict, "a warning about the run (forced steps, energy balance, a block off the terrain...) "
                                   "ends it with exit code 1");
  app.callback([&] {
    if (restart_path.empty() && (blk_path.empty() || ctl_path.empty()))
      throw CLI::RequiredError("scene and control (or --restart CHECKPOINT)");
    if (blk_path == "-" && ctl_path == "-")
      throw CLI::ValidationError("control", "the scene already comes from standard input: give the run control as a file");
    if (!restart_path.empty() && out_path == "-")
      throw CLI::ValidationError("-o", "a restart continues a results file; standard output cannot be cut back and continued");
  });
  return dda::run_tool(app, argc, argv, [&] {
    // 1. read and check everything before the results file is created (or, restarting, cut back)
    std::optional<dda::Checkpoint> checkpoint;
    if (!restart_path.empty()) {
      checkpoint = dda::read_checkpoint(restart_path);
      if (blk_path.empty()) blk_path = checkpoint->scene_file;
      if (ctl_path.empty()) ctl_path = checkpoint->control_file;
      if (out_path.empty()) out_path = checkpoint->results_file;
      if (checkpoint_path.empty()) checkpoint_path = restart_path;
    }
    if (out_path.empty()) out_path = "results.ddr";
    if (checkpoint_path.empty()) checkpoint_path = dda::default_checkpoint_path(out_path);
    dda::refuse_overwrite(out_path, {blk_path, ctl_path, restart_path});
    dda::refuse_overwrite(checkpoint_path, {blk_path, ctl_path, out_path});
    std::string blk_text = dda::read_all(blk_path);
    const dda::Scene scene = dda::parse_blk(blk_text, blk_path);
    const std::uint64_t scene_digest = dda::content_digest(blk_text);
    std::string().swap(blk_text);  // a big OBT's text (0.5 GB for 10,000 x 6,000 cells) is not held through the run
    dda::RunControl rc = dda::read_run_control(ctl_path);
    if (threads >= 0) rc.threads = threads;
    dda::validate_scene_for_run(scene, rc, blk_path);
    if (out_path == "-" && (rc.checkpoint_steps > 0 || rc.checkpoint_time > 0))
      throw dda::InputError(ctl_path + ": checkpoint_interval needs a results file (-o FILE): a restart cuts the file "
                            "back to the checkpoint, which standard output cannot be");
    auto shown = [](const std::string& p, const char* stream) { return p == "-" ? std::string(stream) : p; };
    dda::RunOptions opt;
    opt.scene_file = shown(blk_path, "<stdin>");
    opt.control_file = shown(ctl_path, "<stdin>");
    opt.scene_digest = scene_digest;
    opt.strict = strict;
    opt.interrupt = &g_interrupted;
    opt.checkpoint_file = checkpoint_path;
    if (checkpoint) {
      dda::bind_checkpoint(*checkpoint, scene, opt.scene_digest, rc, restart_path);
      dda::check_results_for_resume(*checkpoint, out_path, restart_path);
      opt.resume = &*checkpoint;
    }

    // 2. stream the results
    const std::unique_ptr<dda::ResultsWriter> out =
        checkpoint ? std::make_unique<dda::ResultsWriter>(out_path, checkpoint->progress.results_bytes)
                   : std::make_unique<dda::ResultsWriter>(out_path);
    Progress progress(!quiet, ::isatty(STDERR_FILENO) == 1, rc);
    rc.threads = choose_threads(rc.threads, quiet);
    if (!quiet) note_rigid_soft_blocks(scene, rc);
    dda::RunCallbacks cb;
    cb.on_step = [&](const dda::StepReport& r, const dda::Simulation& sim) { progress.step(r, sim); };
    cb.on_warning = [&](const dda::RunWarning& w) { progress.warning(w); };
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    dda::RunSummary s;
    try {
      s = dda::run(scene, rc, *out, opt, cb);
    } catch (...) {
      progress.end_line();
      throw;
    }
    progress.end_line();
    if (!quiet && s.checkpoints > 0) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "dda-run: %ld checkpoints to %s, %.2f MB each, %.1f ms each\n", s.checkpoints,
                    checkpoint_path.c_str(), s.checkpoint_bytes / 1e6, 1e3 * s.checkpoint_seconds / s.checkpoints);
      std::cerr << buf;
    }
    switch (s.outcome) {
      case dda::RunOutcome::Complete:
      case dda::RunOutcome::Stopped:
        return;
      case dda::RunOutcome::NotStarted:
        throw dda::InputError("interrupted before the first step; " + out_path + " was left as it was");
      case dda::RunOutcome::Interrupted:
        throw dda::InputError("interrupted at step " + std::to_string(s.steps) + "; " + out_path +
                              " holds the frames so far" +
                              (s.checkpoints > 0 ? "; continue with dda-run --restart " + checkpoint_path : ""));
      case dda::RunOutcome::Strict:
        throw dda::InputError("--strict: " + s.message + " (" + out_path + " holds the run up to there)");
      case dda::RunOutcome::Breakdown:
        throw dda::InternalError(s.message + "; " + out_path + " holds the run up to there (status failed)");
    }
  });
}
