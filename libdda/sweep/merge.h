#pragma once
// Merging a sweep's runs (docs/sweep.md, "Merged results"): per cell the probability of being
// reached and of peak thickness, speed and pressure above the thresholds (GeoTIFF on the runs'
// raster grid, the scene's CRS); the run-out and travel-angle distributions; the scenario table
// joined with each run's summary.json.
#include <string>
#include <vector>

#include "sweep/sampling.h"
#include "sweep/sweep_file.h"

namespace dda {

/// Where scenario `id`'s files are: RUNS/<id>/ holds done (written once its post-processing
/// finished), log, and post/ (dda-post's summary.json and raster/).
struct SweepStatus {
  std::vector<std::string> done, failed, not_run;  ///< failed: a log but no done marker
  std::vector<std::string> stale;  ///< a done marker older than the scenario's inputs (they changed since)
};
SweepStatus sweep_status(const ScenarioTable& table, const std::string& runs_dir);

struct MergeOptions {
  std::string runs_dir;
  std::string outdir;
  bool allow_missing = false;  ///< merge the complete scenarios only (else: all must be done)
  bool png = true;             ///< runout_cdf.png by plot_script
  std::string python = "/usr/bin/python3";
  std::string plot_script;
};

struct MergeReport {
  long merged = 0;
  std::vector<std::string> missing;
  std::vector<std::string> written;
  std::vector<std::string> warnings;
};

/// Throws InputError when a scenario is not done (unless allow_missing; none done is always an
/// error), a raster or summary is missing or unreadable, or the runs' rasters are not on one grid.
MergeReport merge_sweep(const SweepSpec& spec, const ScenarioTable& table, const MergeOptions& opt);

}  // namespace dda
