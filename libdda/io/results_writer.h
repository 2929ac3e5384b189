#pragma once
// Streams a run's results as JSON Lines (docs/results-format.md): a header, one "step" line per
// accepted step, a "frame" line per output time, and an "end" line, each from its plain record
// (io/results.h; sim/results_records.h makes them from a simulation). Each frame is flushed, so an
// interrupted run keeps every frame written so far (the file is not written through AtomicOutput
// on purpose; a missing "end" line marks an incomplete run).
// An existing file of that name (the partial results of an earlier run, say) is not truncated at
// once: the lines go to "<path>.tmp.<pid>" until publish() renames it onto the path (dda-run does
// so after the first step, or when the run ends); destroyed unpublished, the temporary is removed.
#include <cstdint>
#include <fstream>
#include <string>

#include "io/results.h"

namespace dda {

class ResultsWriter {
 public:
  /// Creates the temporary (or opens a device such as /dev/null directly; "-" = standard
  /// output, written as it goes); throws InputError if it cannot be opened.
  explicit ResultsWriter(const std::string& path);
  /// Continues the results file at `path` (a run restarted from a checkpoint): truncates it to
  /// `length` bytes (what the run had written at the checkpoint) and writes on from there,
  /// directly (published). The caller has checked the file (run/checkpoint.h check_results_for_resume).
  ResultsWriter(const std::string& path, std::uint64_t length);
  ~ResultsWriter();
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;
  /// Moves the lines written so far onto the path; later lines go there directly. Idempotent.
  void publish();
  bool published() const { return tmp_.empty(); }
  /// Scene summary (blocks with faces and start vertices, terrain grid), run control, settings.
  /// `h.version` and `program` are this writer's own. Returns the line written (without its newline).
  std::string header(const ResultsHeader& h);
  void step(const ResultsStep& s);
  /// One output time; block vertices only where `blocks[].vertices` are given.
  void frame(const ResultsFrame& f);
  /// A line written by another part (the `peaks` line of peaks/peak_accumulator.h); flushed.
  void extra_line(const std::string& json_line) { line(json_line, true); }
  /// The `obstacles` line (before `end`, when the scene has obstacles): each one's load over every step.
  void obstacles(const std::vector<std::string>& names, const std::vector<ResultsObstacleLoad>& loads);
  /// A warning about the run (docs/results-format.md `warning`); flushed at once.
  void warning(const RunWarning& w);
  /// Last line (status "complete", "interrupted" or "failed: ..."); publishes the file.
  void finish(const ResultsEnd& e);
  const std::string& path() const { return path_; }
  /// Flushes every line written so far and returns the file's length (bytes), for a checkpoint.
  std::uint64_t flush();

 private:
  void line(const std::string& s, bool flush);
  std::string path_, tmp_;  // tmp_ empty once published (or when writing a device directly)
  std::ofstream out_;
  int slot_ = -1;           // signal-cleanup slot of tmp_
  std::uint64_t bytes_ = 0;  // length of the file: lines written (and the part kept on resuming)
};

}  // namespace dda
