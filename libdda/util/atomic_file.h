#pragma once
// Output files appear whole or not at all: write to a temporary beside the target, then rename.
// The path "-" means standard output (written directly, for Unix pipes); a target that exists and
// is not a regular file (/dev/null, a FIFO) is also written directly.
#include <fstream>
#include <ostream>
#include <string>

namespace dda {

class AtomicOutput {
 public:
  explicit AtomicOutput(const std::string& path);
  ~AtomicOutput();  // removes the temporary unless commit() was called
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  std::ostream& stream();
  /// Flushes, checks for write errors and renames the temporary onto the target.
  void commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_;
  std::ofstream file_;
  bool to_stdout_ = false, direct_ = false, committed_ = false;
};

/// Reads a whole file ("-" = standard input) into a string; throws InputError if unreadable.
std::string read_all(const std::string& path);

}  // namespace dda
