#pragma once
// Checkpoints of a run (docs/checkpoint-format.md): the full state of a Simulation (blocks,
// velocities, stresses and rotations, contact records and their history, the time-step
// controller, energy accounts, counters, warnings, the detector's and solver's memory, the
// per-step peaks), where
// the run loop is (frame schedule, results file length), and what the run was (scene digest,
// run control, results header). Binary, versioned, checksummed; written atomically
// (AtomicOutput), read with every size checked against the bytes present before it is
// allocated. `dda-run --restart CHECKPOINT` continues the run from one into the same results file.
#include <cstdint>
#include <string>

#include "io/run_control.h"
#include "model/scene.h"
#include "peaks/peak_accumulator.h"
#include "sim/simulation_state.h"

namespace dda {

/// Where the run loop (run/run.h) stands at a checkpoint, besides the simulation.
struct RunProgress {
  std::uint64_t results_bytes = 0;  // length of the results file then (its lines are flushed)
  long frame = 0;                   // frames written so far: the next frame's number
  long frames_with_vertices = 0;
  double next_frame_time = 0;       // s, the output_time_interval schedule
  double next_checkpoint_time = 0;  // s, the checkpoint_interval ... s schedule
  std::uint64_t warnings_reported = 0;  // warnings already in the results file
  double wall_seconds = 0;          // wall time of the run up to the checkpoint (s)
  double peak_kinetic = 0;          // J, largest kinetic energy so far (run control stop_at_rest)
  double rest_since = -1;           // s, since when it has been below stop_at_rest's share; -1: not
};

struct Checkpoint {
  // What the run was: a restart checks them against the files it is given.
  std::string scene_file, control_file, results_file;  // as the run named them
  std::uint64_t scene_digest = 0;  // content_digest of the scene file's bytes
  std::string run_control;         // format_run_control of the run's run control
  std::string results_header;      // the results file's first line (without its newline)
  RunProgress progress;
  SimulationState state;
  /// The per-step peaks so far (all but its scratch; the grid is checked against the scene's).
  PeakAccumulator peaks;
};

/// FNV-1a (64 bit) of some bytes: the scene file's identity in a checkpoint.
std::uint64_t content_digest(const std::string& bytes);

/// The checkpoint file's bytes (docs/checkpoint-format.md).
std::string checkpoint_bytes(const Checkpoint& c);
/// Writes it atomically (temporary + rename): a kill mid-write leaves the previous one. Returns
/// its size (bytes).
std::uint64_t write_checkpoint(const Checkpoint& c, const std::string& path);

/// Parses and validates a checkpoint on its own (magic, version, checksum, every count against
/// the bytes left, enumerations, finite numbers, no trailing bytes). The block states come
/// without faces: bind_checkpoint adds them from the scene. Throws InputError
/// "name: element: what is wrong" (the element and its byte offset).
Checkpoint parse_checkpoint(const std::string& bytes, const std::string& name);
/// Reads a checkpoint file (at most 16 GiB) and parses it.
Checkpoint read_checkpoint(const std::string& path);

/// Checks that a checkpoint belongs to this scene and run control (digest and run control equal,
/// every count and index within the scene: blocks and their vertices, contacts and their
/// features, tracked points) and gives its block states their faces. Throws InputError naming
/// the checkpoint `name` and what differs.
void bind_checkpoint(Checkpoint& c, const Scene& scene, std::uint64_t scene_digest, const RunControl& rc,
                     const std::string& name);

/// Checks that `results_path` is the run's results file as far as the checkpoint knows it: a
/// regular file at least `results_bytes` long that starts with the checkpoint's header line.
void check_results_for_resume(const Checkpoint& c, const std::string& results_path, const std::string& name);

}  // namespace dda
