#pragma once
// Reads a results file written by ResultsWriter (docs/results-format.md). A file without its
// "end" line (an interrupted run) is read up to its last complete line; `complete` tells.
#include <string>

#include "io/results.h"

namespace dda {

/// `path` "-" reads standard input (named "<stdin>" in messages).
/// Throws InputError "path:line: what" for a file that is not a results file or is corrupt
/// before its last line (a truncated last line is ignored).
Results read_results(const std::string& path);

}  // namespace dda
