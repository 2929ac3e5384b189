#pragma once
// A whole run as one library call, as GDAL's apps call GDALTranslate(): dda-run's main parses its
// options and fills RunOptions; any program can drive a run the same way (tests/run/test_run.cpp).
// The call owns what a run does between its steps: the results lines (header, steps, frames on
// the output_interval / output_time_interval schedule with vertices every vertices_every-th,
// warnings, the end line), the finite-state check, --strict, interruption, checkpoints and the
// status. Progress output and signal handling stay with the caller, through the callbacks and
// the interrupt flag it passes in. Folder `run` sits above `sim` and `io`: it uses both.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "run/checkpoint.h"
#include "io/results_writer.h"
#include "io/run_control.h"
#include "model/scene.h"
#include "sim/simulation.h"

namespace dda {

struct RunOptions {
  /// The scene and run control files as the results header names them.
  std::string scene_file, control_file;
  /// content_digest of the scene file's bytes: checkpoints record it, a restart compares it.
  std::uint64_t scene_digest = 0;
  /// The first warning ends the run (status "failed: --strict: ...", RunOutcome::Strict).
  bool strict = false;
  /// Set (by the caller's signal handler, say) = stop after the current step: a last frame is
  /// written and the status is "interrupted". Read once per step; may be null.
  const std::atomic<bool>* interrupt = nullptr;
  /// Where checkpoints go when the run control sets checkpoint_interval (run/checkpoint.h).
  std::string checkpoint_file;
  /// Continue this checkpoint's run (bound to the scene: bind_checkpoint) instead of starting:
  /// `results` must then be a ResultsWriter continuing the file at progress.results_bytes.
  const Checkpoint* resume = nullptr;
  /// Contact detection and record matching; null = libdda's detector (Simulation).
  ContactFinder finder;
  RecordMatcher matcher;
};

/// What an observer of the run is told. Every callback may be empty; the simulation is read-only.
struct RunCallbacks {
  /// After every accepted step, once its results line, any frame and checkpoint are written:
  /// the step's report (step, time, dt, ...) and the simulation (blocks(): current vertices,
  /// velocities, stresses; contacts(); energies()).
  std::function<void(const StepReport& step, const Simulation& sim)> on_step;
  /// After each frame is written (frame 0 before the first step).
  std::function<void(long frame, bool with_vertices, const Simulation& sim)> on_frame;
  /// Each warning when it is raised (it is in the results already).
  std::function<void(const RunWarning& warning)> on_warning;
  /// After each checkpoint is written.
  std::function<void(const std::string& path, long step)> on_checkpoint;
};

enum class RunOutcome {
  Complete,     // the run's length was reached
  Stopped,      // a block left the terrain under off_terrain stop
  Interrupted,  // the interrupt flag was set; the results end with status "interrupted"
  NotStarted,   // interrupted before the first step: nothing was published (the results
                // writer, destroyed, leaves an earlier file of that name as it was)
  Strict,       // --strict: a warning ended the run (message: the warning)
  Breakdown,    // a numerical breakdown (the solver failed, a state went non-finite): message
};

struct RunSummary {
  RunOutcome outcome = RunOutcome::Complete;
  std::string status;   // the end line's status
  std::string message;  // Strict: the warning; Breakdown: what broke, in which step
  long steps = 0;       // accepted steps, of the whole run (a resumed one's too)
  double time = 0;      // simulated time (s)
  long frames = 0, frames_with_vertices = 0;
  double wall_seconds = 0;  // of the whole run (a resumed one: with the time before the checkpoint)
  long checkpoints = 0;     // written by this call
  double checkpoint_seconds = 0;       // wall time spent writing them
  std::uint64_t checkpoint_bytes = 0;  // size of the last
};

/// Runs `scene` (checked by validate_scene_for_run) under `rc` into `results` (a fresh
/// ResultsWriter, or one continuing the file when options.resume is set). Input errors met on the
/// way (a write error: disk full) end the results with "failed: ..." and are rethrown; a
/// numerical breakdown is returned as RunOutcome::Breakdown after the end line says so.
RunSummary run(const Scene& scene, const RunControl& rc, ResultsWriter& results, const RunOptions& options,
               const RunCallbacks& callbacks = {});

/// `<results>.ckpt`: where dda-run puts checkpoints unless told otherwise.
std::string default_checkpoint_path(const std::string& results_path);

}  // namespace dda
