// dda-sweep: hazard scenarios (docs/sweep.md). A sweep file's parameters drawn into a scenario
// table, each scenario's inputs for obj2blk / cutblocks / dda-run, the scenarios' state, and the
// merge of their results into probability maps. Makefile.pipeline's `sweep` target drives it.
//   dda-sweep expand pipelines/paper-simple.sweep -o scenarios.csv
//   dda-sweep inputs SWEEP scenarios.csv --scenario s0001 --run-ctl run.ctl -o runs/s0001
//   dda-sweep status scenarios.csv --runs runs [--todo todo.txt]
//   dda-sweep merge SWEEP scenarios.csv --runs runs -o merged
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "sweep/merge.h"
#include "sweep/sampling.h"
#include "sweep/scenario_inputs.h"
#include "sweep/sweep_file.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/tool_main.h"

namespace {

namespace fs = std::filesystem;

// Writes `text` to `path` only if the file does not hold it already (make then sees no change).
bool write_if_changed(const std::string& path, const std::string& text) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec) && dda::read_all(path) == text) return false;
  dda::AtomicOutput out(path);
  out.stream() << text;
  out.commit();
  return true;
}

std::string lines(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) s += a + "\n";
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dda-sweep: hazard scenarios. A sweep file (docs/sweep.md) -> a scenario table -> each scenario's "
               "inputs for obj2blk, cutblocks and dda-run -> probability maps of the merged results. "
               "make -f Makefile.pipeline SITE=... sweep runs it all.",
               "dda-sweep"};
  app.require_subcommand(1);
  std::string sweep, table, out, runs, scenario, obj2blk_opts, cutblocks_opts, run_ctl, todo;
  bool allow_missing = false, no_png = false, quiet = false;

  CLI::App* expand = app.add_subcommand("expand", "draw the scenarios of a sweep file into a scenario table (CSV)");
  expand->add_option("sweep", sweep, "sweep file")->required();
  expand->add_option("-o,--output", out, "scenario table (CSV; - = standard output)")->required();

  CLI::App* ids = app.add_subcommand("ids", "print the scenario ids of a sweep file, one per line");
  ids->add_option("sweep", sweep, "sweep file")->required();

  CLI::App* inputs = app.add_subcommand(
      "inputs", "write one scenario's inputs into DIR: obj2blk.args, cutblocks.args (one argument a line), run.ctl; "
                "each only when it changes, and DIR/inputs (touched when any changed)");
  inputs->add_option("sweep", sweep, "sweep file")->required();
  inputs->add_option("table", table, "scenario table of dda-sweep expand")->required();
  inputs->add_option("--scenario", scenario, "scenario id (s0001, ...)")->required();
  inputs->add_option("--obj2blk-opts", obj2blk_opts, "the site's obj2blk options (OBJ2BLK_OPTS), one string");
  inputs->add_option("--cutblocks-opts", cutblocks_opts, "the site's cutblocks options (CUTBLOCKS_OPTS), one string");
  inputs->add_option("--run-ctl", run_ctl, "the site's run control (RUN_CTL)")->required();
  inputs->add_option("-o,--output", out, "the scenario's folder (created)")->required();

  CLI::App* status = app.add_subcommand(
      "status", "count the scenarios done, failed (a log, no done marker), not run, and done before their inputs changed");
  status->add_option("table", table, "scenario table")->required();
  status->add_option("--runs", runs, "folder of the scenario folders")->required();
  status->add_option("--todo", todo, "write the ids not done (failed, not run, older than their inputs), one a line, into this file");
  status->add_flag("-q,--quiet", quiet, "print nothing (with --todo)");

  CLI::App* merge = app.add_subcommand(
      "merge", "merge the scenarios' results: probability maps (GeoTIFF), run-out and travel-angle CDFs, the joined table");
  merge->add_option("sweep", sweep, "sweep file (thresholds)")->required();
  merge->add_option("table", table, "scenario table")->required();
  merge->add_option("--runs", runs, "folder of the scenario folders")->required();
  merge->add_option("-o,--output", out, "output folder (created)")->required();
  merge->add_flag("--allow-missing", allow_missing, "merge the scenarios that are done, leaving out the others (listed)");
  merge->add_flag("--no-png", no_png, "no runout_cdf.png");
  merge->add_flag("-q,--quiet", quiet, "no summary line on stderr");

  return dda::run_tool(app, argc, argv, [&] {
    if (*expand) {
      const dda::SweepSpec spec = dda::read_sweep(sweep);
      dda::refuse_overwrite(out, {sweep});
      dda::AtomicOutput o(out);
      o.stream() << dda::table_csv(dda::expand_sweep(spec));
      o.commit();
    } else if (*ids) {
      const dda::SweepSpec spec = dda::read_sweep(sweep);
      for (long i = 1; i <= spec.scenarios; ++i) std::cout << dda::scenario_id(i, spec.scenarios) << "\n";
    } else if (*inputs) {
      const dda::SweepSpec spec = dda::read_sweep(sweep);
      const dda::ScenarioTable t = dda::read_table_csv(table);
      dda::check_table_matches(spec, t, table);
      size_t row = t.ids.size();
      for (size_t i = 0; i < t.ids.size(); ++i)
        if (t.ids[i] == scenario) row = i;
      if (row == t.ids.size()) throw dda::InputError(table + ": no scenario " + scenario);
      dda::SiteInputs site;
      site.obj2blk = dda::split_words(obj2blk_opts);
      site.cutblocks = dda::split_words(cutblocks_opts);
      site.run_ctl = dda::read_all(run_ctl);
      site.run_ctl_name = run_ctl;
      const dda::ScenarioInputs in = dda::scenario_inputs(spec, t, row, site);
      fs::create_directories(out);
      bool changed = write_if_changed((fs::path(out) / "obj2blk.args").string(), lines(in.obj2blk));
      changed = write_if_changed((fs::path(out) / "cutblocks.args").string(), lines(in.cutblocks)) || changed;
      changed = write_if_changed((fs::path(out) / "run.ctl").string(), in.run_ctl) || changed;
      const std::string stamp = (fs::path(out) / "inputs").string();
      std::error_code ec;
      if (changed || !fs::exists(stamp, ec)) {
        dda::AtomicOutput o(stamp);
        o.stream() << "scenario " << scenario << " of " << sweep << "\n";
        o.commit();
      }
    } else if (*status) {
      const dda::ScenarioTable t = dda::read_table_csv(table);
      const dda::SweepStatus s = dda::sweep_status(t, runs);
      if (!todo.empty()) {
        std::vector<std::string> left;
        for (const std::string& id : t.ids)
          if (std::find(s.done.begin(), s.done.end(), id) == s.done.end()) left.push_back(id);
        dda::AtomicOutput o(todo);
        o.stream() << lines(left);
        o.commit();
      }
      if (!quiet) {
        std::cout << "sweep: " << s.done.size() << " of " << t.ids.size() << " scenarios done, " << s.failed.size()
                  << " failed or unfinished, " << s.not_run.size() << " not run"
                  << (s.stale.empty() ? "" : ", " + std::to_string(s.stale.size()) + " older than their inputs") << "\n";
        for (const std::string& id : s.failed)
          std::cout << "  failed or unfinished: " << id << " (log: " << (fs::path(runs) / id / "log").string() << ")\n";
      }
    } else if (*merge) {
      const dda::SweepSpec spec = dda::read_sweep(sweep);
      const dda::ScenarioTable t = dda::read_table_csv(table);
      dda::check_table_matches(spec, t, table);
      dda::MergeOptions opt;
      opt.runs_dir = runs;
      opt.outdir = out;
      opt.allow_missing = allow_missing;
      opt.png = !no_png;
      std::error_code ec;
      const fs::path self = fs::read_symlink("/proc/self/exe", ec);
      const fs::path bin = (ec ? fs::path(argv[0]) : self).parent_path();
      opt.plot_script = (bin / "sweep_plots.py").string();
      if (!fs::exists(opt.plot_script, ec) && fs::exists(bin / "../share/landslide-dda/sweep_plots.py", ec))
        opt.plot_script = (bin / "../share/landslide-dda/sweep_plots.py").lexically_normal().string();
      const dda::MergeReport rep = dda::merge_sweep(spec, t, opt);
      for (const std::string& w : rep.warnings) std::cerr << "dda-sweep: warning: " << w << "\n";
      if (!quiet)
        std::cerr << "dda-sweep: merged " << rep.merged << " of " << t.ids.size() << " scenarios"
                  << (rep.missing.empty() ? "" : " (" + std::to_string(rep.missing.size()) + " left out)") << " into "
                  << out << " (" << rep.written.size() << " files)\n";
    }
  });
}
