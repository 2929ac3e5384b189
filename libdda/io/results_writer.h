#pragma once
// Streams a run's results as JSON Lines (docs/results-format.md): a header, one "step" line per
// accepted step, a "frame" line per output time, and an "end" line. Each frame is flushed, so an
// interrupted run keeps every frame written so far (the file is not written through AtomicOutput
// on purpose; a missing "end" line marks an incomplete run).
// An existing file of that name (the partial results of an earlier run, say) is not truncated at
// once: the lines go to "<path>.tmp.<pid>" until publish() renames it onto the path (dda-run does
// so after the first step, or when the run ends); destroyed unpublished, the temporary is removed.
#include <fstream>
#include <string>

#include "sim/run_warning.h"
#include "sim/simulation.h"

namespace dda {

class ResultsWriter {
 public:
  /// Creates the temporary (or opens a device such as /dev/null directly); throws InputError if
  /// it cannot be opened.
  explicit ResultsWriter(const std::string& path);
  ~ResultsWriter();
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;
  /// Moves the lines written so far onto the path; later lines go there directly. Idempotent.
  void publish();
  bool published() const { return tmp_.empty(); }
  /// Scene summary (blocks with faces and start vertices, terrain grid), run control, settings.
  void header(const Simulation& sim, const std::string& scene_file, const std::string& control_file);
  /// One accepted step; `max_speed`: the largest block vertex speed after it (m/s).
  void step(const StepReport& r, double max_speed);
  /// A line written by another part (the `peaks` line of post/peak_accumulator.h); flushed.
  void extra_line(const std::string& json_line) { line(json_line, true); }
  /// One output time; vertices of every block if `with_vertices`.
  void frame(const Simulation& sim, long frame_number, bool with_vertices);
  /// A warning about the run (docs/results-format.md `warning`); flushed at once.
  void warning(const RunWarning& w);
  /// Last line: status "complete", "interrupted" or "failed: ...", wall-clock seconds.
  void finish(const Simulation& sim, const std::string& status, double wall_seconds);
  const std::string& path() const { return path_; }

 private:
  void line(const std::string& s, bool flush);
  std::string path_, tmp_;  // tmp_ empty once published (or when writing a device directly)
  std::ofstream out_;
  int slot_ = -1;           // signal-cleanup slot of tmp_
};

}  // namespace dda
