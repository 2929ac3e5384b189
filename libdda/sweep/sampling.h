#pragma once
// Draws the scenarios of a sweep: Latin hypercube or Monte Carlo, one random stream per parameter
// (seeded from the sweep's seed and the parameter's name, so adding a parameter leaves the others'
// values alone), and the scenario table as CSV.
#include <string>
#include <vector>

#include "sweep/sweep_file.h"

namespace dda {

/// The scenario table: one row per scenario, one text value per parameter (numbers in shortest
/// round-trip form, choices as written in the sweep file).
struct ScenarioTable {
  std::vector<std::string> columns;            ///< parameter names (without "scenario")
  std::vector<std::string> ids;                ///< s0001, ...
  std::vector<std::vector<std::string>> rows;  ///< rows[i][j]: scenario i, parameter j
};

/// The same spec (seed included) gives the same table, bit for bit.
ScenarioTable expand_sweep(const SweepSpec& spec);

/// Standard normal quantile Phi^-1(p), p in (0, 1) (Acklam's rational approximation refined by
/// one Halley step on erfc: about 1e-15 relative).
double normal_quantile(double p);
/// Standard normal CDF.
double normal_cdf(double x);

/// CSV: "scenario,<columns>" then one line per scenario; a value with a comma, quote or space is
/// quoted.
std::string table_csv(const ScenarioTable& t);
/// Reads table_csv's output (any CSV with a first column "scenario"); `name` for messages.
ScenarioTable parse_table_csv(const std::string& text, const std::string& name);
ScenarioTable read_table_csv(const std::string& path);

/// One CSV field, quoted when needed.
std::string csv_field(const std::string& s);

}  // namespace dda
