#include "util/atomic_file.h"

#include <cstdio>
#include <iostream>
#include <iterator>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

#include "util/error.h"

namespace dda {

AtomicOutput::AtomicOutput(const std::string& path) : path_(path) {
  if (path == "-") {
    to_stdout_ = true;
    return;
  }
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    // A device or pipe (/dev/null, a FIFO): it cannot be replaced by a rename; write to it.
    direct_ = true;
    file_.open(path, std::ios::binary);
    if (!file_) throw InputError(path + ": cannot open output for writing");
    return;
  }
  tmp_ = path + ".tmp." + std::to_string(::getpid());
  file_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!file_) throw InputError(path + ": cannot create output file (check the directory exists and is writable)");
  static thread_local char buffer[1 << 20];
  file_.rdbuf()->pubsetbuf(buffer, sizeof buffer);
}

AtomicOutput::~AtomicOutput() {
  if (!to_stdout_ && !direct_ && !committed_) {
    file_.close();
    std::remove(tmp_.c_str());
  }
}

std::ostream& AtomicOutput::stream() { return to_stdout_ ? std::cout : file_; }

void AtomicOutput::commit() {
  if (to_stdout_) {
    std::cout.flush();
    committed_ = true;
    return;
  }
  file_.flush();
  if (!file_) throw InputError(path_ + ": write failed (disk full?)");
  file_.close();
  if (direct_) {
    committed_ = true;
    return;
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw InputError(path_ + ": cannot rename temporary output onto the target");
  committed_ = true;
}

std::string read_all(const std::string& path) {
  if (path == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    return ss.str();
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file for reading");
  in.seekg(0, std::ios::end);
  std::string s(static_cast<size_t>(in.tellg()), '\0');
  in.seekg(0);
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

}  // namespace dda
