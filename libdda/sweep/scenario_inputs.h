#pragma once
// A scenario's inputs for the existing tools (docs/sweep.md): the site's obj2blk and cutblocks
// options with the scenario's values put in place of the site's, and the site's run.ctl with the
// scenario's run-control lines.
#include <string>
#include <vector>

#include "sweep/sampling.h"
#include "sweep/sweep_file.h"

namespace dda {

/// The site's own inputs (pipelines/<site>.mk: OBJ2BLK_OPTS, CUTBLOCKS_OPTS, RUN_CTL).
struct SiteInputs {
  std::vector<std::string> obj2blk, cutblocks;  ///< the options, one argument each
  std::string run_ctl;                          ///< the run control's text
  std::string run_ctl_name = "run.ctl";         ///< for messages
};

struct ScenarioInputs {
  std::vector<std::string> obj2blk, cutblocks;  ///< the arguments to give the tools
  std::string run_ctl;                          ///< the scenario's run control
};

/// Splits an option string (a make variable) at white space into arguments.
std::vector<std::string> split_words(const std::string& s);

/// Removes `option` and its values (the arguments after it up to the next one starting with
/// "--"; also the form --option=value) from `args`; returns the values it had (empty if absent).
std::vector<std::string> remove_option(std::vector<std::string>& args, const std::string& option);

/// The inputs of scenario `row` of `table` (a table of `spec`). Throws InputError when a scaled
/// option or key is missing from the site's inputs or is not a number, or when the scenario's run
/// control does not parse (naming the scenario and the parameter).
ScenarioInputs scenario_inputs(const SweepSpec& spec, const ScenarioTable& table, size_t row, const SiteInputs& site);

/// Checks that `table` has the columns of `spec` (its parameters, in order); InputError otherwise.
void check_table_matches(const SweepSpec& spec, const ScenarioTable& table, const std::string& table_name);

}  // namespace dda
