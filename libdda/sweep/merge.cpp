// Probability maps, run-out distributions and the joined table of a sweep (docs/sweep.md).
#include "sweep/merge.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/raster.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/gdal.h"
#include "util/number_format.h"

namespace dda {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

SweepStatus sweep_status(const ScenarioTable& t, const std::string& runs) {
  SweepStatus s;
  std::error_code ec;
  for (const std::string& id : t.ids) {
    const fs::path d = fs::path(runs) / id;
    if (fs::exists(d / "done", ec) && fs::exists(d / "inputs", ec) &&
        fs::last_write_time(d / "done", ec) < fs::last_write_time(d / "inputs", ec))
      s.stale.push_back(id);
    else if (fs::exists(d / "done", ec)) s.done.push_back(id);
    else if (fs::exists(d / "log", ec)) s.failed.push_back(id);
    else s.not_run.push_back(id);
  }
  return s;
}

namespace {

// Band 1 of a per-run raster with its NODATA value (read_raster refuses NODATA: it reads DEMs).
struct Band {
  int ncols = 0, nrows = 0;
  double gt[6] = {0, 0, 0, 0, 0, 0};
  std::string wkt;
  bool has_nodata = false;
  double nodata = 0;
  std::vector<double> v;
  bool valid(size_t i) const { return std::isfinite(v[i]) && !(has_nodata && v[i] == nodata); }
};

Band read_band(const std::string& path) {
  GdalErrors errs;
  GdalDataset ds = gdal_open(path, GDAL_OF_RASTER);
  if (!ds) throw InputError(path + ": cannot read (" + errs.last("not a raster") + ")");
  Band b;
  b.ncols = ds->GetRasterXSize();
  b.nrows = ds->GetRasterYSize();
  if (ds->GetGeoTransform(b.gt) != CE_None || b.gt[2] != 0 || b.gt[4] != 0)
    throw InputError(path + ": no north-up georeference (not a dda-post raster)");
  if (const char* w = ds->GetProjectionRef()) b.wkt = w;
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (!band) throw InputError(path + ": no band");
  int ok = 0;
  b.nodata = band->GetNoDataValue(&ok);
  b.has_nodata = ok != 0;
  b.v.resize(static_cast<size_t>(b.ncols) * b.nrows);
  if (band->RasterIO(GF_Read, 0, 0, b.ncols, b.nrows, b.v.data(), b.ncols, b.nrows, GDT_Float64, 0, 0) != CE_None)
    throw InputError(path + ": " + errs.last("cannot read the band"));
  return b;
}

bool same_grid(const Band& a, const Band& b) {
  if (a.ncols != b.ncols || a.nrows != b.nrows || a.wkt != b.wkt) return false;
  for (int i = 0; i < 6; ++i)
    if (std::abs(a.gt[i] - b.gt[i]) > 1e-9 * std::max(1.0, std::abs(a.gt[i]))) return false;
  return true;
}

struct Map {
  std::string file, description, raster;  // output name, band description, per-run raster
  double threshold = 0;                   // P(value > threshold); reach: P(value > 0.5)
  std::vector<long> count;
};

std::string field(const json& j) {
  if (j.is_null()) return "";
  if (j.is_number()) return format_double(j.get<double>());
  if (j.is_string()) return csv_field(j.get<std::string>());
  return csv_field(j.dump());
}

const json& at_path(const json& j, std::initializer_list<const char*> keys) {
  static const json null_value;
  const json* p = &j;
  for (const char* k : keys) {
    if (!p->is_object() || !p->contains(k)) return null_value;
    p = &(*p)[k];
  }
  return *p;
}

struct Column {
  const char* name;
  std::initializer_list<const char*> path;
};
const Column kColumns[] = {
    {"status", {"status"}},
    {"end_status", {"end_status"}},
    {"steps", {"steps"}},
    {"simulated_time_s", {"simulated_time"}},
    {"wall_seconds", {"wall_seconds"}},
    {"run_out_m", {"overall", "run_out", "value"}},
    {"run_out_block", {"overall", "run_out", "block"}},
    {"max_speed_m_s", {"overall", "max_speed", "value"}},
    {"time_to_rest_s", {"overall", "time_to_rest", "value"}},
    {"com_horizontal_travel_m", {"overall", "centre_of_mass", "horizontal_travel"}},
    {"com_vertical_drop_m", {"overall", "centre_of_mass", "vertical_drop"}},
    {"travel_angle_deg", {"overall", "centre_of_mass", "travel_angle_deg"}},
    {"max_thickness_m", {"overall", "deposit_raster", "max_thickness"}},
    {"volume_above_terrain_m3", {"overall", "deposit_raster", "volume_above_terrain"}},
    {"cells_covered", {"overall", "deposit_raster", "cells_covered"}},
};

void write_text(const std::string& path, const std::string& text, MergeReport& rep) {
  AtomicOutput out(path);
  out.stream() << text;
  out.commit();
  rep.written.push_back(path);
}

double quantile(std::vector<double> v, double q) {  // linear between order statistics
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double x = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(x);
  return i + 1 < v.size() ? v[i] + (x - i) * (v[i + 1] - v[i]) : v[i];
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

MergeReport merge_sweep(const SweepSpec& spec, const ScenarioTable& table, const MergeOptions& opt) {
  MergeReport rep;
  const SweepStatus st = sweep_status(table, opt.runs_dir);
  rep.missing = st.failed;
  rep.missing.insert(rep.missing.end(), st.not_run.begin(), st.not_run.end());
  rep.missing.insert(rep.missing.end(), st.stale.begin(), st.stale.end());
  if (st.done.empty()) throw InputError(opt.runs_dir + ": no scenario is done (no <id>/done): nothing to merge");
  if (!rep.missing.empty() && !opt.allow_missing) {
    std::string list;
    for (size_t i = 0; i < rep.missing.size() && i < 10; ++i) list += (i ? " " : "") + rep.missing[i];
    throw InputError(opt.runs_dir + ": " + std::to_string(rep.missing.size()) + " of " + std::to_string(table.ids.size()) +
                     " scenarios are not done (" + list + (rep.missing.size() > 10 ? " ..." : "") + "; " +
                     std::to_string(st.failed.size()) +
                     " have a log: failed or unfinished; " + std::to_string(st.stale.size()) +
                     " are older than their inputs): run them again, or merge the rest with --allow-missing");
  }
  std::vector<Map> maps;
  maps.push_back({"probability_reach.tif", "probability that the cell is reached", "reach.tif", 0.5, {}});
  auto add = [&](const std::vector<double>& th, const char* what, const char* unit, const char* raster) {
    for (double t : th)
      maps.push_back({std::string("probability_") + what + "_gt_" + format_double(t) + unit + ".tif",
                      std::string("probability that the peak ") + what + " exceeds " + format_double(t) + " " +
                          (std::string(unit) == "m_s" ? "m/s" : unit),
                      raster, t, {}});
  };
  add(spec.thresholds.thickness, "thickness", "m", "peak_thickness.tif");
  add(spec.thresholds.speed, "speed", "m_s", "peak_speed.tif");
  add(spec.thresholds.pressure, "pressure", "Pa", "peak_pressure.tif");

  std::error_code ec;
  fs::create_directories(opt.outdir, ec);
  if (ec) throw InputError(opt.outdir + ": cannot create (" + ec.message() + ")");

  Band grid;
  bool have_grid = false;
  std::string grid_from;
  std::string joined = "scenario";
  for (const std::string& c : table.columns) joined += "," + csv_field(c);
  for (const Column& c : kColumns) joined += std::string(",") + c.name;
  joined += ",warnings\n";
  std::vector<double> runouts, angles;
  for (size_t row = 0; row < table.ids.size(); ++row) {
    const std::string& id = table.ids[row];
    if (std::find(st.done.begin(), st.done.end(), id) == st.done.end()) continue;
    const fs::path post = fs::path(opt.runs_dir) / id / "post";
    for (Map& m : maps) {
      const std::string path = (post / "raster" / m.raster).string();
      if (!fs::exists(path, ec))
        throw InputError(path + ": missing (scenario " + id + " is marked done; dda-post needs --scene for rasters)");
      const Band b = read_band(path);
      if (!have_grid) {
        grid = b;
        grid.v.clear();
        have_grid = true;
        grid_from = path;
      } else if (!same_grid(grid, b)) {
        throw InputError(path + ": not on the grid of " + grid_from +
                         " (size, georeference or CRS differ): give every scenario the same dda-post --cell-size");
      }
      if (m.count.empty()) m.count.assign(b.v.size(), 0);
      for (size_t i = 0; i < b.v.size(); ++i)
        if (b.valid(i) && b.v[i] > m.threshold) ++m.count[i];
    }
    const std::string sp = (post / "summary.json").string();
    json s;
    try {
      s = json::parse(read_all(sp));
    } catch (const json::exception& e) {
      throw InputError(sp + ": not JSON (" + std::string(e.what()) + ")");
    }
    joined += id;
    for (const std::string& v : table.rows[row]) joined += "," + csv_field(v);
    for (const Column& c : kColumns) joined += "," + field(at_path(s, c.path));
    joined += "," + std::to_string(s.contains("warnings") && s["warnings"].is_array() ? s["warnings"].size() : 0) + "\n";
    const json& ro = at_path(s, {"overall", "run_out", "value"});
    const json& ta = at_path(s, {"overall", "centre_of_mass", "travel_angle_deg"});
    if (ro.is_number()) runouts.push_back(ro.get<double>());
    if (ta.is_number()) angles.push_back(ta.get<double>());
    ++rep.merged;
  }

  Raster out;
  out.ncols = grid.ncols;
  out.nrows = grid.nrows;
  out.x_left = grid.gt[0];
  out.y_top = grid.gt[3];
  out.cell_size = grid.gt[1];
  out.crs_wkt = grid.wkt;
  out.unit = "1";
  for (const Map& m : maps) {
    out.description = m.description + " (" + std::to_string(rep.merged) + " scenarios)";
    out.z.resize(m.count.size());
    for (size_t i = 0; i < m.count.size(); ++i) out.z[i] = static_cast<double>(m.count[i]) / rep.merged;
    const std::string path = (fs::path(opt.outdir) / m.file).string();
    write_raster(out, path, "GTiff", -9999);
    rep.written.push_back(path);
  }
  write_text((fs::path(opt.outdir) / "scenarios_results.csv").string(), joined, rep);

  std::string dist = "quantity,value,cdf\n";
  auto add_cdf = [&](std::vector<double> v, const char* q) {
    std::sort(v.begin(), v.end());
    for (size_t i = 0; i < v.size(); ++i)
      dist += std::string(q) + "," + format_double(v[i]) + "," + format_double(double(i + 1) / v.size()) + "\n";
  };
  add_cdf(runouts, "run_out_m");
  add_cdf(angles, "travel_angle_deg");
  write_text((fs::path(opt.outdir) / "distribution.csv").string(), dist, rep);

  json m;
  m["sweep"] = spec.file;
  m["scenarios"] = table.ids.size();
  m["merged"] = rep.merged;
  m["missing"] = rep.missing;
  m["grid"] = {{"ncols", grid.ncols}, {"nrows", grid.nrows}, {"x_left", grid.gt[0]}, {"y_top", grid.gt[3]},
               {"cell_size", grid.gt[1]}};
  m["thresholds"] = {{"thickness_m", spec.thresholds.thickness},
                     {"speed_m_s", spec.thresholds.speed},
                     {"pressure_Pa", spec.thresholds.pressure}};
  auto qs = [&](const std::vector<double>& v) {
    json q;
    for (double p : {0.1, 0.5, 0.9}) {
      const double x = quantile(v, p);
      q["p" + std::to_string(int(std::lround(p * 100)))] = std::isfinite(x) ? json(x) : json(nullptr);
    }
    q["count"] = v.size();
    return q;
  };
  m["run_out_m"] = qs(runouts);
  m["travel_angle_deg"] = qs(angles);
  json files = json::array();
  for (const Map& mp : maps) files.push_back(mp.file);
  m["maps"] = files;

  if (opt.png && !opt.plot_script.empty()) {
    const std::string cmd = shell_quote(opt.python) + " " + shell_quote(opt.plot_script) + " " + shell_quote(opt.outdir) + " 2>&1";
    std::string text;
    if (FILE* p = ::popen(cmd.c_str(), "r")) {
      char buf[4096];
      for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
      if (::pclose(p) == 0) {
        std::istringstream printed(text);  // the script prints the files it wrote
        for (std::string l; std::getline(printed, l);)
          if (l.rfind(opt.outdir, 0) == 0) rep.written.push_back(l);
      } else {
        while (!text.empty() && text.back() == '\n') text.pop_back();
        rep.warnings.push_back(opt.plot_script + ": the CDF plot failed (" + text.substr(text.rfind('\n') + 1) +
                               "); it needs " + opt.python + " with python3-matplotlib");
      }
    } else {
      rep.warnings.push_back("cannot run " + opt.python + ": no CDF plot");
    }
  }
  m["warnings"] = rep.warnings;
  write_text((fs::path(opt.outdir) / "merge.json").string(), m.dump(2) + "\n", rep);
  return rep;
}

}  // namespace dda
