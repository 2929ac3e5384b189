#pragma once
// Errors that reach the user. Tools turn InputError into a one-line message and exit code 1.
#include <stdexcept>
#include <string>

namespace dda {

/// Bad input: the message names the file, the line or element, and what is wrong.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A failure of the program rather than of its input (a numerical breakdown during a run, a
/// broken invariant): tools print "internal error: ..." and exit with code 3.
struct InternalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// "file:line: message", the form every parser uses.
inline InputError input_error(const std::string& file, long line, const std::string& what) {
  return InputError(file + ":" + std::to_string(line) + ": " + what);
}

}  // namespace dda
