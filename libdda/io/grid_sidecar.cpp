#include "io/grid_sidecar.h"

#include <charconv>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/text_check.h"

namespace dda {

namespace {

using nlohmann::json;

InputError element_error(const std::string& name, const std::string& element, const std::string& what) {
  return InputError(name + ": element " + element + ": " + what);
}

double get_number(const json& j, const char* key, const std::string& name) {
  auto it = j.find(key);
  if (it == j.end()) throw element_error(name, key, "missing");
  if (!it->is_number()) throw element_error(name, key, "must be a number");
  const double v = it->get<double>();
  if (!std::isfinite(v)) throw element_error(name, key, "must be finite");
  return v;
}

int get_int(const json& j, const char* key, const std::string& name, int min_value) {
  auto it = j.find(key);
  if (it == j.end()) throw element_error(name, key, "missing");
  if (!it->is_number_integer()) throw element_error(name, key, "must be an integer");
  const long long v = it->get<long long>();
  if (v < min_value || v > 2147483647LL)
    throw element_error(name, key, "must be an integer >= " + std::to_string(min_value));
  return static_cast<int>(v);
}

void check_grid(const ObtGrid& g, const std::function<InputError(const std::string&, const std::string&)>& err) {
  if (!(g.cell_size > 0)) throw err("cell_size", "must be > 0");
  if (g.ncols < 1) throw err("ncols", "must be >= 1");
  if (g.nrows < 1) throw err("nrows", "must be >= 1");
  if (const std::string why = grid_size_problem(g); !why.empty()) throw err("ncols", why);
}

std::string number(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

std::string grid_sidecar_path(const std::string& obj_path) { return obj_path + ".grid.json"; }

GridSidecar parse_grid_sidecar(const std::string& text, const std::string& name) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 2e2222 (found by fuzz_sidecar)
    // nlohmann quotes the whole token it last read: keep the message short.
    throw InputError(name + ": not valid JSON (" + excerpt(e.what(), 160) + ")");
  }
  if (!j.is_object()) throw InputError(name + ": not a JSON object");
  auto fmt = j.find("format");
  if (fmt == j.end() || !fmt->is_string() || fmt->get<std::string>() != "landslide-dda-grid")
    throw element_error(name, "format", "must be \"landslide-dda-grid\"");
  const int version = get_int(j, "version", name, 0);
  if (version != 1) throw element_error(name, "version", "unsupported version " + std::to_string(version) + " (this build reads 1)");
  GridSidecar s;
  auto org = j.find("origin");
  if (org == j.end()) throw element_error(name, "origin", "missing");
  if (!org->is_array() || org->size() != 3)
    throw element_error(name, "origin", "must be an array of 3 numbers [X, Y, Z]");
  for (int i = 0; i < 3; ++i) {
    if (!(*org)[i].is_number()) throw element_error(name, "origin", "must be an array of 3 numbers [X, Y, Z]");
    s.geo.origin[i] = (*org)[i].get<double>();
    if (!std::isfinite(s.geo.origin[i])) throw element_error(name, "origin", "must be finite");
  }
  s.grid.x0 = get_number(j, "x0", name);
  s.grid.y0 = get_number(j, "y0", name);
  s.grid.cell_size = get_number(j, "cell_size", name);
  s.grid.ncols = get_int(j, "ncols", name, 1);
  s.grid.nrows = get_int(j, "nrows", name, 1);
  s.grid.first_top_vertex = get_int(j, "first_top_vertex", name, 0);
  s.grid.start_fid = get_int(j, "start_fid", name, 0);
  s.base_z = get_number(j, "base_z", name);
  auto crs = j.find("crs_wkt");
  if (crs != j.end()) {
    if (!crs->is_string()) throw element_error(name, "crs_wkt", "must be a string");
    s.geo.crs_wkt = crs->get<std::string>();
  }
  check_grid(s.grid, [&](const std::string& el, const std::string& what) {
    return element_error(name, el, what);
  });
  return s;
}

GridSidecar read_grid_sidecar(const std::string& path) { return parse_grid_sidecar(read_all(path), path); }

std::string format_grid_sidecar(const GridSidecar& s) {
  // Hand-written so that the key order is fixed and numbers are shortest round-trip.
  std::ostringstream o;
  o << "{\"format\":\"landslide-dda-grid\",\"version\":1,\n"
    << " \"origin\":[" << number(s.geo.origin.x()) << "," << number(s.geo.origin.y()) << ","
    << number(s.geo.origin.z()) << "],\n"
    << " \"x0\":" << number(s.grid.x0) << ",\"y0\":" << number(s.grid.y0)
    << ",\"cell_size\":" << number(s.grid.cell_size) << ",\n"
    << " \"ncols\":" << s.grid.ncols << ",\"nrows\":" << s.grid.nrows
    << ",\"first_top_vertex\":" << s.grid.first_top_vertex << ",\"start_fid\":" << s.grid.start_fid
    << ",\n \"base_z\":" << number(s.base_z) << ",\n"
    << " \"crs_wkt\":" << json(s.geo.crs_wkt).dump() << "}\n";
  return o.str();
}

void write_grid_sidecar(const GridSidecar& s, const std::string& path) {
  AtomicOutput out(path);
  out.stream() << format_grid_sidecar(s);
  out.commit();
}

std::optional<GridSidecar> parse_obj_grid_comments(const std::string& text, const std::string& name) {
  GridSidecar s;
  bool have_grid = false;
  size_t pos = 0;
  long line_no = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;  // blank line
    if (line[first] != '#') break;             // end of the header
    std::istringstream in(line.substr(first + 1));
    std::string key;
    in >> key;
    if (key == "dda-grid") {
      ObtGrid& g = s.grid;
      long long ncols = 0, nrows = 0, ftv = 0, sfid = 0;
      if (!(in >> g.x0 >> g.y0 >> g.cell_size >> ncols >> nrows >> ftv >> sfid >> s.base_z))
        throw input_error(name, line_no,
                          "malformed '# dda-grid' line (expected x0 y0 cell_size ncols nrows "
                          "first_top_vertex start_fid base_z)");
      std::string extra;
      if (in >> extra) throw input_error(name, line_no, "'# dda-grid' line has extra text " + excerpt(extra));
      if (ncols < 1 || nrows < 1 || ncols > 2147483647LL || nrows > 2147483647LL)
        throw input_error(name, line_no, "'# dda-grid': ncols and nrows must be >= 1");
      if (ftv < 0 || sfid < 0 || ftv > 2147483647LL || sfid > 2147483647LL)
        throw input_error(name, line_no, "'# dda-grid': first_top_vertex and start_fid must be >= 0");
      g.ncols = static_cast<int>(ncols);
      g.nrows = static_cast<int>(nrows);
      g.first_top_vertex = static_cast<int>(ftv);
      g.start_fid = static_cast<int>(sfid);
      if (!(g.cell_size > 0) || !std::isfinite(g.x0) || !std::isfinite(g.y0) || !std::isfinite(s.base_z))
        throw input_error(name, line_no, "'# dda-grid': cell_size must be > 0 and all numbers finite");
      if (const std::string why = grid_size_problem(g); !why.empty())
        throw input_error(name, line_no, "'# dda-grid': " + why);
      have_grid = true;
    } else if (key == "dda-origin") {
      double x, y, z;
      if (!(in >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        throw input_error(name, line_no, "malformed '# dda-origin' line (expected X Y Z)");
      s.geo.origin = Vec3(x, y, z);
    } else if (key == "dda-crs") {
      std::string rest;
      std::getline(in, rest);
      size_t b = rest.find_first_not_of(" \t");
      s.geo.crs_wkt = b == std::string::npos ? std::string() : rest.substr(b);
    }
  }
  if (!have_grid) return std::nullopt;
  return s;
}

}  // namespace dda
