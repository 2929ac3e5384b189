// Per-scenario tool inputs from the site's inputs and the scenario table (docs/sweep.md).
#include "sweep/scenario_inputs.h"

#include <sstream>

#include "io/run_control.h"
#include "util/error.h"
#include "util/number_format.h"
#include "util/text_check.h"

namespace dda {

std::vector<std::string> split_words(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::vector<std::string> remove_option(std::vector<std::string>& args, const std::string& option) {
  std::vector<std::string> values, kept;
  for (size_t i = 0; i < args.size();) {
    if (args[i] == option) {
      values.clear();
      for (++i; i < args.size() && args[i].rfind("--", 0) != 0; ++i) values.push_back(args[i]);
    } else if (args[i].rfind(option + "=", 0) == 0) {
      values = {args[i].substr(option.size() + 1)};
      ++i;
    } else {
      kept.push_back(args[i++]);
    }
  }
  args = std::move(kept);
  return values;
}

void check_table_matches(const SweepSpec& spec, const ScenarioTable& t, const std::string& name) {
  std::vector<std::string> want;
  for (const SweepParameter& p : spec.params) want.push_back(p.name);
  if (t.columns != want)
    throw InputError(name + ": its columns are not the parameters of " + spec.file +
                     " (expand the sweep file again: dda-sweep expand)");
  if (t.ids.size() != static_cast<size_t>(spec.scenarios))
    throw InputError(name + ": " + std::to_string(t.ids.size()) + " scenarios, " + spec.file + " asks for " +
                     std::to_string(spec.scenarios) + " (expand the sweep file again)");
}

namespace {

std::string scaled(const std::string& base, const std::string& factor, const std::string& what) {
  const auto b = parse_double(base), f = parse_double(factor);
  if (!b) throw InputError(what + ": the site's value " + excerpt(base) + " is not a number, so it cannot be scaled");
  if (!f) throw InputError(what + ": the factor " + excerpt(factor) + " is not a number");
  return format_double(*b * *f);
}

}  // namespace

ScenarioInputs scenario_inputs(const SweepSpec& spec, const ScenarioTable& t, size_t row, const SiteInputs& site) {
  ScenarioInputs in;
  in.obj2blk = site.obj2blk;
  in.cutblocks = site.cutblocks;
  for (const std::string& o : spec.drop_obj2blk) remove_option(in.obj2blk, o);
  for (const std::string& o : spec.drop_cutblocks) remove_option(in.cutblocks, o);
  std::vector<std::string> ctl_lines;
  {
    std::istringstream s(site.run_ctl);
    for (std::string l; std::getline(s, l);) ctl_lines.push_back(l);
  }
  const std::string& id = t.ids[row];
  for (size_t j = 0; j < spec.params.size(); ++j) {
    const SweepParameter& p = spec.params[j];
    const std::string what = spec.file + ":" + std::to_string(p.line) + ": scenario " + id + ", parameter " + p.name;
    std::string value = t.rows[row][j];
    if (p.target == SweepTarget::RunControl) {
      std::string base;
      bool found = false;
      for (std::string& l : ctl_lines) {
        std::istringstream ws(l.substr(0, l.find('#')));
        std::string k, v;
        ws >> k;
        if (k != p.key) continue;
        ws >> v;
        base = v;
        found = true;
        l.clear();
      }
      if (p.scale) {
        if (!found)
          throw InputError(what + ": scale needs the site's value, but " + site.run_ctl_name + " has no " + p.key + " line");
        value = scaled(base, value, what);
      }
      ctl_lines.push_back(p.key + " " + value + "  # sweep parameter " + p.name);
    } else {
      std::vector<std::string>& args = p.target == SweepTarget::Obj2blk ? in.obj2blk : in.cutblocks;
      const std::vector<std::string> base = remove_option(args, p.key);
      if (p.scale) {
        if (base.size() != 1)
          throw InputError(what + ": scale needs the site's value of " + p.key + " (one number in its " +
                           (p.target == SweepTarget::Obj2blk ? "OBJ2BLK_OPTS" : "CUTBLOCKS_OPTS") + "), found " +
                           std::to_string(base.size()) + " values");
        value = scaled(base[0], value, what);
      }
      args.push_back(p.key);
      args.push_back(value);
    }
  }
  for (const std::string& l : ctl_lines) in.run_ctl += l + "\n";
  try {
    parse_run_control(in.run_ctl, id + "/run.ctl");
  } catch (const InputError& e) {
    throw InputError(spec.file + ": scenario " + id + " gives a run control that does not parse: " + e.what());
  }
  return in;
}

}  // namespace dda
