#pragma once
// A hazard sweep (docs/sweep.md): the parameters of a site drawn from distributions, N scenarios,
// a seed and the sampling method; and the thresholds of the probability maps. Parsed from a sweep
// file (pipelines/<site>.sweep).
#include <string>
#include <vector>

namespace dda {

enum class SweepMethod { LatinHypercube, MonteCarlo };

/// Which tool input a parameter sets: an option of obj2blk or cutblocks (its value replaces the
/// option in the site's options), or a run-control key (its line in the site's run.ctl).
enum class SweepTarget { Obj2blk, Cutblocks, RunControl };

enum class Distribution { Uniform, Normal, LogNormal, Choice };

struct SweepParameter {
  std::string name;        ///< column of the scenario table
  SweepTarget target = SweepTarget::Obj2blk;
  std::string key;         ///< option ("--friction-angle") or run-control key ("penalty")
  bool scale = false;      ///< the drawn value multiplies the site's own value of the option/key
  Distribution dist = Distribution::Uniform;
  double a = 0, b = 0;     ///< uniform: min max; normal: mean sd; lognormal: median sigma of ln
  double lo = -1e308, hi = 1e308;  ///< truncation of normal / lognormal (min, max)
  std::vector<std::string> choices;  ///< choice: the values (text, one token each)
  std::vector<double> weights;       ///< choice: relative weights (all 1 unless given)
  long line = 0;                     ///< line in the sweep file
};

/// Where the probability maps cut the peak rasters: P(peak > threshold) per cell.
struct SweepThresholds {
  std::vector<double> thickness;  ///< m
  std::vector<double> speed;      ///< m/s
  std::vector<double> pressure;   ///< Pa
};

struct SweepSpec {
  std::string file;  ///< the sweep file's name, for messages
  SweepMethod method = SweepMethod::LatinHypercube;
  long scenarios = 0;
  unsigned long long seed = 1;
  std::vector<SweepParameter> params;
  SweepThresholds thresholds;
  /// Options removed from the site's options in every scenario ("cutblocks drop --source" when a
  /// parameter chooses --source-vector), per tool.
  std::vector<std::string> drop_obj2blk, drop_cutblocks;
};

/// Parses a sweep file's text; `name` is used in messages ("site.sweep:4: ..."). Throws
/// InputError naming the line for an unknown directive, a bad distribution or number, a repeated
/// parameter name or target, a missing `scenarios`.
SweepSpec parse_sweep(const std::string& text, const std::string& name);
SweepSpec read_sweep(const std::string& path);

/// Scenario ids s0001 ... (at least 4 digits, more when N needs them).
std::string scenario_id(long index_from_1, long scenarios);

}  // namespace dda
