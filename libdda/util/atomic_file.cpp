#include "util/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

#include "util/error.h"

namespace dda {

namespace {

// The temporaries a signal handler must remove. A fixed table of plain char arrays because a
// handler may only call async-signal-safe functions (unlink); process-wide by nature.
constexpr int kMaxTemporaries = 16;
constexpr size_t kMaxTempPath = 4096;
char g_temp_paths[kMaxTemporaries][kMaxTempPath];
std::atomic<bool> g_temp_used[kMaxTemporaries];     // armed: the handler removes it
std::atomic<bool> g_temp_claimed[kMaxTemporaries];  // slot taken

extern "C" void remove_temporaries_and_die(int sig) {
  for (int i = 0; i < kMaxTemporaries; ++i)
    if (g_temp_used[i].load()) ::unlink(g_temp_paths[i]);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

}  // namespace

int remember_temporary(const std::string& tmp) {
  if (tmp.size() >= kMaxTempPath) return -1;
  for (int i = 0; i < kMaxTemporaries; ++i) {
    bool expected = false;
    if (!g_temp_claimed[i].compare_exchange_strong(expected, true)) continue;
    // The path is complete before the handler may see it (a prefix could name the target).
    std::memcpy(g_temp_paths[i], tmp.c_str(), tmp.size() + 1);
    g_temp_used[i].store(true);
    return i;
  }
  return -1;
}

void forget_temporary(int slot) {
  if (slot < 0 || slot >= kMaxTemporaries) return;
  g_temp_used[slot].store(false);
  g_temp_claimed[slot].store(false);
}

void install_temporary_cleanup() {
  std::signal(SIGINT, remove_temporaries_and_die);
  std::signal(SIGTERM, remove_temporaries_and_die);
}

std::string temporary_path(const std::string& path) { return path + ".tmp." + std::to_string(::getpid()); }

namespace {

// Removes the files of `dir` named "<name>.tmp.<pid>" (name starting with `prefix`, if given) whose
// process no longer exists.
void sweep_stale(const std::filesystem::path& dir, const std::string& prefix) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const size_t tmp = name.rfind(".tmp.");
    if (tmp == std::string::npos || tmp + 5 >= name.size()) continue;
    // "<name>.tmp.<pid>" or AtomicFiles' "<stem>.tmp.<pid><ext>"
    const size_t pid_end = name.find('.', tmp + 5);
    const std::string pid_text = name.substr(tmp + 5, pid_end == std::string::npos ? std::string::npos : pid_end - tmp - 5);
    if (!all_digits(pid_text) || pid_text.size() > 9) continue;
    if (!prefix.empty() && tmp + 5 != prefix.size()) continue;  // "<path>.tmp.<pid>" exactly
    const long pid = std::stol(pid_text);
    if (pid == static_cast<long>(::getpid())) continue;
    // kill(pid, 0) fails with ESRCH only if no such process exists (EPERM: it exists, not ours).
    if (::kill(static_cast<pid_t>(pid), 0) == -1 && errno == ESRCH) {
      std::error_code rm;
      fs::remove(it->path(), rm);
    }
  }
}

}  // namespace

void remove_stale_temporaries(const std::string& path) {
  const std::filesystem::path target(path);
  sweep_stale(target.has_parent_path() ? target.parent_path() : std::filesystem::path("."),
              target.filename().string() + ".tmp.");
}

void remove_stale_temporaries_in(const std::string& dir) { sweep_stale(dir, ""); }

AtomicOutput::AtomicOutput(const std::string& path, StaleTemporaries stale) : path_(path) {
  if (path == "-") {
    to_stdout_ = true;
    return;
  }
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw InputError(path + ": is a directory (give a file name for the output)");
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    // A device or pipe (/dev/null, a FIFO): it cannot be replaced by a rename; write to it.
    direct_ = true;
    file_.open(path, std::ios::binary);
    if (!file_) throw InputError(path + ": cannot open output for writing");
    return;
  }
  if (stale == StaleTemporaries::Remove) remove_stale_temporaries(path);
  tmp_ = temporary_path(path);
  slot_ = remember_temporary(tmp_);
  file_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!file_) {
    forget_temporary(slot_);
    throw InputError(path + ": cannot create output file (check the directory exists and is writable)");
  }
  buffer_.resize(1 << 20);
  file_.rdbuf()->pubsetbuf(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
}

AtomicOutput::~AtomicOutput() {
  if (!to_stdout_ && !direct_ && !committed_) {
    file_.close();
    std::remove(tmp_.c_str());
  }
  forget_temporary(slot_);
}

std::ostream& AtomicOutput::stream() { return to_stdout_ ? std::cout : file_; }

void AtomicOutput::commit() {
  if (to_stdout_) {
    std::cout.flush();
    if (!std::cout) throw InputError("<stdout>: write failed");
    committed_ = true;
    return;
  }
  file_.flush();
  if (!file_) throw InputError(path_ + ": write failed (disk full?)");
  file_.close();
  if (!file_) throw InputError(path_ + ": write failed (disk full?)");
  if (direct_) {
    committed_ = true;
    return;
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw InputError(path_ + ": cannot rename temporary output onto the target");
  committed_ = true;
  forget_temporary(slot_);
  slot_ = -1;
}

std::string read_all(const std::string& path) {
  if (path == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    return ss.str();
  }
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw InputError(path + ": is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file for reading");
  if (S_ISREG(st.st_mode)) {
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (size >= 0) {
      std::string s(static_cast<size_t>(size), '\0');
      in.seekg(0);
      in.read(s.data(), static_cast<std::streamsize>(s.size()));
      if (in.gcount() != static_cast<std::streamsize>(s.size())) throw InputError(path + ": read error");
      return s;
    }
  }
  // A pipe or device: no size to ask for.
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void refuse_overwrite(const std::string& output, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  if (output.empty() || output == "-") return;
  for (const std::string& in : inputs) {
    if (in.empty() || in == "-") continue;
    std::error_code ec;
    if (fs::equivalent(fs::path(output), fs::path(in), ec) && !ec)
      throw InputError(output + ": output is the input file " + in + " (refusing to overwrite an input; choose another output)");
  }
}

AtomicFiles::AtomicFiles(const std::string& path, std::vector<std::string> sidecar_suffixes)
    : path_(path), sidecars_(std::move(sidecar_suffixes)) {
  const std::filesystem::path p(path);
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw InputError(path + ": is a directory (give a file name for the output)");
  const std::string ext = p.extension().string();
  stem_ = path.substr(0, path.size() - ext.size());
  tmp_stem_ = stem_ + ".tmp." + std::to_string(::getpid());
  tmp_ = tmp_stem_ + ext;
  sweep_stale(p.has_parent_path() ? p.parent_path() : std::filesystem::path("."),
              std::filesystem::path(stem_).filename().string() + ".tmp.");
  std::remove(tmp_.c_str());
  slots_.push_back(remember_temporary(tmp_));
  for (const std::string& s : sidecars_) slots_.push_back(remember_temporary(tmp_stem_ + s));
}

AtomicFiles::~AtomicFiles() {
  if (!committed_) {
    std::remove(tmp_.c_str());
    for (const std::string& s : sidecars_) std::remove((tmp_stem_ + s).c_str());
  }
  std::remove((tmp_ + ".aux.xml").c_str());  // GDAL's statistics sidecar of the temporary
  for (int slot : slots_) forget_temporary(slot);
}

void AtomicFiles::commit() {
  struct stat st;
  if (::stat(tmp_.c_str(), &st) != 0) throw InputError(path_ + ": the writer left no file (" + tmp_ + ")");
  for (const std::string& s : sidecars_) {
    const std::string from = tmp_stem_ + s;
    if (::stat(from.c_str(), &st) == 0 && std::rename(from.c_str(), (stem_ + s).c_str()) != 0)
      throw InputError(stem_ + s + ": cannot rename the temporary " + from + " onto it");
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw InputError(path_ + ": cannot rename the temporary " + tmp_ + " onto it");
  committed_ = true;
}

}  // namespace dda
