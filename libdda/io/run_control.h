#pragma once
// Run control text: plain `key value` lines, '#' starts a comment (docs/run-control.md). The
// struct and its defaults are model/run_control.h.
#include <string>

#include "model/run_control.h"

namespace dda {

/// Parses run control text; errors are InputError "name:line: what is wrong".
RunControl parse_run_control(const std::string& text, const std::string& name);
/// Reads a run control file ("-" = stdin).
RunControl read_run_control(const std::string& path);
/// The run control as `key value` text that parse_run_control reads back (all keys).
std::string format_run_control(const RunControl& rc);

}  // namespace dda
