#pragma once
// Output files appear whole or not at all: write to a temporary beside the target, then rename.
// The path "-" means standard output (written directly, for Unix pipes); a target that exists and
// is not a regular file (/dev/null, a FIFO) is also written directly.
// Temporaries are named "<target>.tmp.<pid>". They are removed when the writer is destroyed
// without commit(), on SIGINT/SIGTERM (install_temporary_cleanup), and, if a process was killed
// (SIGKILL) and left one, by the next AtomicOutput on the same target once that pid is gone.
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

namespace dda {

/// Whether opening an output first removes stale temporaries of it (remove_stale_temporaries).
/// A writer of thousands of files in one folder sweeps the folder once instead
/// (remove_stale_temporaries_in) and opens each with Keep: one listing per file is quadratic.
enum class StaleTemporaries { Remove, Keep };

class AtomicOutput {
 public:
  explicit AtomicOutput(const std::string& path, StaleTemporaries stale = StaleTemporaries::Remove);
  ~AtomicOutput();  // removes the temporary unless commit() was called
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  std::ostream& stream();
  /// Flushes, checks for write errors and renames the temporary onto the target.
  void commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_;
  std::vector<char> buffer_;  // the stream's 1 MiB buffer; declared first so it outlives file_
  std::ofstream file_;
  bool to_stdout_ = false, direct_ = false, committed_ = false;
  int slot_ = -1;  // in the signal-cleanup table
};

/// AtomicOutput for writers that create their files by name (GDAL's drivers pick the format by
/// the extension and may write sidecars such as a .prj): they write to `temporary()`,
/// "<stem>.tmp.<pid><ext>" beside the target, and commit() renames it and its sidecars
/// ("<stem>.tmp.<pid><suffix>" for each suffix given, where they exist) onto the target's names.
/// Until then the temporaries are removed on destruction, on SIGINT/SIGTERM, and, if a killed
/// process left them, by the next writer of that path.
class AtomicFiles {
 public:
  explicit AtomicFiles(const std::string& path, std::vector<std::string> sidecar_suffixes = {});
  ~AtomicFiles();
  AtomicFiles(const AtomicFiles&) = delete;
  AtomicFiles& operator=(const AtomicFiles&) = delete;
  const std::string& temporary() const { return tmp_; }
  const std::string& path() const { return path_; }
  void commit();

 private:
  std::string path_, tmp_, stem_, tmp_stem_;
  std::vector<std::string> sidecars_;
  std::vector<int> slots_;
  bool committed_ = false;
};

/// Reads a whole file ("-" = standard input) into a string; throws InputError naming the file if
/// it is unreadable or a directory.
std::string read_all(const std::string& path);

/// Throws InputError naming both files if writing `output` would replace one of `inputs` (same
/// file by std::filesystem::equivalent, so links and "./x" are caught). "-" and empty are skipped.
void refuse_overwrite(const std::string& output, const std::vector<std::string>& inputs);

/// "<path>.tmp.<pid>" of this process.
std::string temporary_path(const std::string& path);

/// Removes "<path>.tmp.<pid>" files beside `path` whose process no longer exists.
void remove_stale_temporaries(const std::string& path);
/// Removes every "<name>.tmp.<pid>" file in `dir` whose process no longer exists.
void remove_stale_temporaries_in(const std::string& dir);

/// Registers a temporary for removal on SIGINT/SIGTERM; returns a slot for forget_temporary
/// (-1 if the table is full: then it is only removed by the destructor or the next run).
int remember_temporary(const std::string& tmp);
void forget_temporary(int slot);

/// Installs SIGINT/SIGTERM handlers that remove the remembered temporaries and then end the
/// process as the signal would (exit status 128 + signal). Every tool calls it through run_tool.
void install_temporary_cleanup();

}  // namespace dda
