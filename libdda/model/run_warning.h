#pragma once
// A warning about a run: something that makes its results doubtful or wrong, which the user must
// be told (stderr, the results file, summary.json). Codes are stable words a script can match.
#include <string>

namespace dda {

struct RunWarning {
  std::string code;     // e.g. "forced_steps", "energy_balance", "off_terrain" (docs/results-format.md)
  std::string message;  // one line for a person: what happened, where, and what to do
  long step = 0;        // accepted step at which it was raised (0 = before the first step)
  double time = 0;      // simulated time (s)
  int block = -1;       // the block it concerns, or -1
};

}  // namespace dda
