#include "io/results_reader.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "model/obt_grid.h"
#include "util/error.h"
#include "util/text_check.h"

namespace dda {
namespace {

using json = nlohmann::json;

// Every value is checked before it is used (docs/results-format.md): post-processing indexes
// vertex arrays with the face lists and sizes buffers with the counts, so a corrupt file must be
// refused here with its line, not read out of bounds later. Errors are thrown as Bad("element:
// what") and turned into "file:line: element: what" by the line loop.
struct Bad : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const json& member(const json& j, const char* key, const std::string& where) {
  if (!j.is_object()) throw Bad(where + ": expected a JSON object");
  auto it = j.find(key);
  if (it == j.end()) throw Bad(where + (where.empty() ? "" : ".") + key + ": missing");
  return *it;
}

std::string sub(const std::string& where, const char* key) { return where.empty() ? key : where + "." + key; }

double finite(const json& v, const std::string& what) {
  if (v.is_null()) throw Bad(what + ": null where a number is expected (a non-finite value?)");
  if (!v.is_number()) throw Bad(what + ": expected a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw Bad(what + ": not a finite number");
  return d;
}

double number_at(const json& j, const char* key, const std::string& where) {
  return finite(member(j, key, where), sub(where, key));
}

long long integer(const json& v, const std::string& what, long long lo, long long hi) {
  if (v.is_null()) throw Bad(what + ": null where a whole number is expected");
  if (!v.is_number_integer()) throw Bad(what + ": expected a whole number");
  const long long n = v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(hi)
                          ? hi + 1
                          : v.get<long long>();
  if (n < lo || n > hi)
    throw Bad(what + ": " + std::to_string(n) + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return n;
}

constexpr long long kMaxInt = std::numeric_limits<int>::max();
constexpr long long kMaxLong = std::numeric_limits<long>::max();

int int_at(const json& j, const char* key, const std::string& where, long long lo = 0, long long hi = kMaxInt) {
  return static_cast<int>(integer(member(j, key, where), sub(where, key), lo, hi));
}

std::string string_at(const json& j, const char* key, const std::string& where) {
  const json& v = member(j, key, where);
  if (!v.is_string()) throw Bad(sub(where, key) + ": expected a string");
  return v.get<std::string>();
}

std::string optional_string(const json& j, const char* key, const std::string& where) {
  return j.contains(key) ? string_at(j, key, where) : std::string();
}

template <int N>
Eigen::Matrix<double, N, 1> fixed(const json& a, const std::string& what) {
  if (!a.is_array() || a.size() != static_cast<size_t>(N))
    throw Bad(what + ": expected an array of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> v;
  for (int k = 0; k < N; ++k) v(k) = finite(a[static_cast<size_t>(k)], what + "[" + std::to_string(k) + "]");
  return v;
}

template <int N>
Eigen::Matrix<double, N, 1> fixed_at(const json& j, const char* key, const std::string& where) {
  return fixed<N>(member(j, key, where), sub(where, key));
}

std::vector<Vec3> points(const json& a, const std::string& what) {
  if (!a.is_array()) throw Bad(what + ": expected an array of [x, y, z] points");
  std::vector<Vec3> out;
  out.reserve(a.size());
  for (size_t i = 0; i < a.size(); ++i) out.push_back(fixed<3>(a[i], what + "[" + std::to_string(i) + "]"));
  return out;
}

const json& array_at(const json& j, const char* key, const std::string& where) {
  const json& a = member(j, key, where);
  if (!a.is_array()) throw Bad(sub(where, key) + ": expected an array");
  return a;
}

void read_header(const json& j, Results& r) {
  if (string_at(j, "type", "") != "header" || !j.contains("format") || !j["format"].is_string() ||
      j["format"].get<std::string>() != "dda-results")
    throw Bad("not a dda-results file (no header line)");
  r.version = int_at(j, "version", "");
  if (r.version != 1 && r.version != 2) throw Bad("unsupported results version " + std::to_string(r.version));
  r.scene_file = optional_string(j, "scene_file", "");
  r.control_file = optional_string(j, "control_file", "");
  r.run_control = optional_string(j, "run_control", "");
  r.crs_wkt = optional_string(j, "crs_wkt", "");
  r.origin = fixed_at<3>(j, "origin", "");
  const json& blocks = array_at(j, "blocks", "");
  r.blocks.reserve(blocks.size());
  for (size_t i = 0; i < blocks.size(); ++i) {
    const std::string w = "blocks[" + std::to_string(i) + "]";
    const json& b = blocks[i];
    ResultsBlockInfo bi;
    bi.name = string_at(b, "name", w);
    bi.material = int_at(b, "material", w);
    bi.volume = number_at(b, "volume", w);
    bi.mass = number_at(b, "mass", w);
    if (!(bi.volume > 0) || !(bi.mass > 0)) throw Bad(w + ": volume and mass must be > 0");
    bi.centroid = fixed_at<3>(b, "centroid", w);
    bi.vertices = points(member(b, "vertices", w), w + ".vertices");
    if (bi.vertices.size() < 4) throw Bad(w + ".vertices: a block needs at least 4 vertices");
    Vec3 lo = bi.vertices[0], hi = lo;
    for (const Vec3& v : bi.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const double box = (hi - lo).prod();
    if (bi.volume > box * (1 + 1e-9) + 1e-300)
      throw Bad(w + ".volume: " + std::to_string(bi.volume) + " m3 is more than the box around the block's vertices (" +
                std::to_string(box) + " m3)");
    const json& faces = array_at(b, "faces", w);
    if (faces.size() < 4) throw Bad(w + ".faces: a block needs at least 4 faces");
    const long long nv = static_cast<long long>(bi.vertices.size());
    bi.faces.resize(faces.size());
    for (size_t f = 0; f < faces.size(); ++f) {
      const std::string wf = w + ".faces[" + std::to_string(f) + "]";
      if (!faces[f].is_array() || faces[f].size() < 3) throw Bad(wf + ": a face needs at least 3 vertex indices");
      bi.faces[f].reserve(faces[f].size());
      for (size_t k = 0; k < faces[f].size(); ++k)
        bi.faces[f].push_back(static_cast<int>(
            integer(faces[f][k], wf + "[" + std::to_string(k) + "] (vertex index; the block has " +
                                     std::to_string(nv) + " vertices)", 0, nv - 1)));
    }
    r.blocks.push_back(std::move(bi));
  }
  const json& t = member(j, "terrain", "");
  if (!t.is_null()) {
    r.has_terrain = true;
    r.terrain_name = optional_string(t, "name", "terrain");
    ObtGrid g;
    g.x0 = r.terrain_x0 = number_at(t, "x0", "terrain");
    g.y0 = r.terrain_y0 = number_at(t, "y0", "terrain");
    g.cell_size = r.terrain_cell_size = number_at(t, "cell_size", "terrain");
    g.ncols = r.terrain_ncols = int_at(t, "ncols", "terrain", 1);
    g.nrows = r.terrain_nrows = int_at(t, "nrows", "terrain", 1);
    if (const std::string why = grid_size_problem(g); !why.empty()) throw Bad("terrain: " + why);
  }
  const json& set = member(j, "settings", "");
  ResultsSettings& rs = r.settings;
  rs.contact_tolerance = number_at(set, "contact_tolerance", "settings");
  if (rs.contact_tolerance < 0) throw Bad("settings.contact_tolerance: must be >= 0");
  // The other settings are informative (dda-post does not compute with them); files written
  // before a key existed lack it.
  const auto optional_number = [&](const char* key, double& out) {
    if (set.contains(key)) out = number_at(set, key, "settings");
  };
  optional_number("penalty", rs.penalty);
  optional_number("shear_stiffness", rs.shear_stiffness);
  optional_number("friction_angle_deg", rs.friction_angle_deg);
  optional_number("cohesion", rs.cohesion);
  optional_number("dynamic_ratio", rs.dynamic_ratio);
  optional_number("max_penetration", rs.max_penetration);
  optional_number("max_displacement", rs.max_displacement);
  optional_number("block_size", rs.block_size);
  if (set.contains("gravity")) rs.gravity = fixed_at<3>(set, "gravity", "settings");
  if (j.contains("obstacles")) {
    const json& obs = array_at(j, "obstacles", "");
    for (size_t i = 0; i < obs.size(); ++i) {
      const std::string w = "obstacles[" + std::to_string(i) + "]";
      ResultsObstacleInfo o;
      o.name = string_at(obs[i], "name", w);
      o.material = int_at(obs[i], "material", w);
      o.vertices = points(member(obs[i], "vertices", w), w + ".vertices");
      const json& faces = array_at(obs[i], "faces", w);
      for (size_t f = 0; f < faces.size(); ++f) {
        const std::string wf = w + ".faces[" + std::to_string(f) + "]";
        if (!faces[f].is_array() || faces[f].size() < 3) throw Bad(wf + ": a face needs at least 3 vertex indices");
        std::vector<int> loop;
        for (size_t k = 0; k < faces[f].size(); ++k)
          loop.push_back(static_cast<int>(integer(faces[f][k], wf + "[" + std::to_string(k) + "]", 0,
                                                  static_cast<long long>(o.vertices.size()) - 1)));
        o.faces.push_back(std::move(loop));
      }
      r.obstacles.push_back(std::move(o));
    }
  }
  // Optional (files written before they existed lack them): each block's unknowns, and what the
  // run left out.
  auto strings = [](const json& a, const std::string& where) {
    if (!a.is_array()) throw Bad(where + ": expected an array of strings");
    std::vector<std::string> out;
    for (size_t k = 0; k < a.size(); ++k) {
      if (!a[k].is_string()) throw Bad(where + "[" + std::to_string(k) + "]: expected a string");
      out.push_back(a[k].get<std::string>());
    }
    return out;
  };
  if (set.contains("block_models")) {
    rs.block_models = strings(set["block_models"], "settings.block_models");
    if (rs.block_models.size() != r.blocks.size())
      throw Bad("settings.block_models: " + std::to_string(rs.block_models.size()) + " entries for " +
                std::to_string(r.blocks.size()) + " blocks");
    for (size_t k = 0; k < rs.block_models.size(); ++k)
      if (rs.block_models[k] != "deformable" && rs.block_models[k] != "rigid" && rs.block_models[k] != "fixed")
        throw Bad("settings.block_models[" + std::to_string(k) + "]: expected deformable, rigid or fixed (got " +
                  excerpt(rs.block_models[k]) + ")");
  }
  if (set.contains("threads")) rs.threads = int_at(set, "threads", "settings", 1);
  rs.solver = optional_string(set, "solver", "settings");
  if (j.contains("omitted")) r.omitted = strings(j["omitted"], "omitted");
}

// One obstacle's load in a frame or the `obstacles` line.
ResultsObstacleLoad read_obstacle_load(const json& j, const std::string& w, bool line, const Results& r) {
  ResultsObstacleLoad o;
  o.force = fixed_at<3>(j, "force", w);
  o.impulse = fixed_at<3>(j, "impulse", w);
  o.peak_force = number_at(j, "peak_force", w);
  if (o.peak_force < 0) throw Bad(w + ".peak_force: must be >= 0");
  if (!line) return o;
  o.peak_time = number_at(j, "peak_time", w);
  const json& s = array_at(j, "struck_by", w);
  for (size_t k = 0; k < s.size(); ++k)
    o.struck_by.push_back(static_cast<int>(integer(s[k], w + ".struck_by[" + std::to_string(k) + "]", 0,
                                                   static_cast<long long>(r.blocks.size()) - 1)));
  return o;
}

std::vector<ResultsObstacleLoad> read_obstacle_loads(const json& j, const char* key, bool line, const Results& r) {
  const json& a = array_at(j, key, "");
  if (a.size() != r.obstacles.size())
    throw Bad(std::string(key) + ": " + std::to_string(a.size()) + " obstacles but the header has " +
              std::to_string(r.obstacles.size()));
  std::vector<ResultsObstacleLoad> out;
  for (size_t i = 0; i < a.size(); ++i)
    out.push_back(read_obstacle_load(a[i], std::string(key) + "[" + std::to_string(i) + "]", line, r));
  return out;
}

ResultsStep read_step(const json& j) {
  ResultsStep st;
  st.step = static_cast<long>(integer(member(j, "step", ""), "step", 0, kMaxLong));
  st.time = number_at(j, "time", "");
  st.dt = number_at(j, "dt", "");
  if (st.dt < 0) throw Bad("dt: must be >= 0");
  st.open_close = int_at(j, "open_close", "");
  st.cuts = int_at(j, "cuts", "");
  if (j.contains("forced")) {
    if (!j["forced"].is_boolean()) throw Bad("forced: expected true or false");
    st.forced = j["forced"].get<bool>();
  }
  st.cut_reasons = optional_string(j, "cut_reasons", "");
  st.max_penetration = number_at(j, "max_penetration", "");
  st.max_displacement = number_at(j, "max_displacement", "");
  const json& c = member(j, "contacts", "");
  if (!c.is_array() || c.size() != 3) throw Bad("contacts: expected [open, locked, sliding]");
  st.open = static_cast<int>(integer(c[0], "contacts[0]", 0, kMaxInt));
  st.locked = static_cast<int>(integer(c[1], "contacts[1]", 0, kMaxInt));
  st.sliding = static_cast<int>(integer(c[2], "contacts[2]", 0, kMaxInt));
  if (j.contains("max_speed")) {
    st.max_speed = number_at(j, "max_speed", "");
    if (st.max_speed < 0) throw Bad("max_speed: must be >= 0");
  }
  return st;
}

ResultsPeaks read_peaks(const json& j, const Results& r) {
  if (!r.has_terrain) throw Bad("peaks: the header has no terrain");
  ResultsPeaks p;
  p.split = int_at(j, "split", "", 1, 1024);
  p.cell_size = number_at(j, "cell_size", "");
  p.ncols = int_at(j, "ncols", "", 1);
  p.nrows = int_at(j, "nrows", "", 1);
  if (p.ncols != (r.terrain_ncols + 1) * p.split || p.nrows != (r.terrain_nrows + 1) * p.split ||
      std::abs(p.cell_size * p.split - r.terrain_cell_size) > 1e-9 * r.terrain_cell_size)
    throw Bad("peaks: grid " + std::to_string(p.ncols) + " x " + std::to_string(p.nrows) +
              " is not the terrain's pixels split " + std::to_string(p.split) + " x " + std::to_string(p.split));
  p.steps = static_cast<long>(integer(member(j, "steps", ""), "steps", 0, kMaxLong));
  p.line_samples = static_cast<long>(integer(member(j, "line_samples", ""), "line_samples", 0, kMaxLong));
  if (j.contains("full_samples"))
    p.full_samples = static_cast<long>(integer(j["full_samples"], "full_samples", 0, kMaxLong));
  const json& px = array_at(j, "pixels", "");
  const long long n = static_cast<long long>(p.ncols) * p.nrows;
  if (static_cast<long long>(px.size()) > n) throw Bad("pixels: more than the grid has");
  p.pixels.reserve(px.size());
  for (size_t k = 0; k < px.size(); ++k) {
    const std::string w = "pixels[" + std::to_string(k) + "]";
    if (!px[k].is_array() || px[k].size() != 6)
      throw Bad(w + ": expected [index, thickness, speed, pressure, energy, arrival]");
    ResultsPeaks::Pixel q;
    q.index = static_cast<long>(integer(px[k][0], w + "[0]", 0, n - 1));
    double* v[5] = {&q.thickness, &q.speed, &q.pressure, &q.energy, &q.arrival};
    for (int i = 0; i < 5; ++i) {
      *v[i] = finite(px[k][i + 1], w + "[" + std::to_string(i + 1) + "]");
      if (*v[i] < 0 && i < 4) throw Bad(w + "[" + std::to_string(i + 1) + "]: must be >= 0");
    }
    p.pixels.push_back(q);
  }
  return p;
}

ResultsFrame read_frame(const json& j, const Results& r) {
  ResultsFrame f;
  f.frame = static_cast<long>(integer(member(j, "frame", ""), "frame", 0, kMaxLong));
  f.step = static_cast<long>(integer(member(j, "step", ""), "step", 0, kMaxLong));
  f.time = number_at(j, "time", "");
  const json& blocks = array_at(j, "blocks", "");
  if (blocks.size() != r.blocks.size())
    throw Bad("blocks: " + std::to_string(blocks.size()) + " blocks but the header has " +
              std::to_string(r.blocks.size()));
  f.blocks.reserve(blocks.size());
  for (size_t i = 0; i < blocks.size(); ++i) {
    const std::string w = "blocks[" + std::to_string(i) + "]";
    const json& b = blocks[i];
    ResultsBlockFrame bf;
    bf.D = fixed_at<12>(b, "D", w);
    bf.centroid = fixed_at<3>(b, "centroid", w);
    bf.velocity = fixed_at<12>(b, "velocity", w);
    bf.rotation = fixed_at<3>(b, "rotation", w);
    bf.stress = fixed_at<6>(b, "stress", w);
    if (b.contains("vertices")) {
      bf.vertices = points(b["vertices"], w + ".vertices");
      if (bf.vertices.size() != r.blocks[i].vertices.size())
        throw Bad(w + ".vertices: " + std::to_string(bf.vertices.size()) + " vertices but the block has " +
                  std::to_string(r.blocks[i].vertices.size()));
    }
    f.blocks.push_back(std::move(bf));
  }
  // Either every block of a frame has its vertices or none has; version 2 (header omitted
  // rigid_vertices) leaves out the rigid and fixed blocks' when the deformable ones have them.
  const auto& models = r.settings.block_models;
  bool any = false;
  for (const ResultsBlockFrame& b : f.blocks) any = any || !b.vertices.empty();
  for (size_t i = 0; any && i < f.blocks.size(); ++i) {
    const bool may_lack = r.version >= 2 && i < models.size() && models[i] != "deformable";
    if (f.blocks[i].vertices.empty() && !may_lack)
      throw Bad("blocks[" + std::to_string(i) + "]: vertices given for some blocks of the frame but not for all");
  }
  const json& c = member(j, "contacts", "");
  f.open = int_at(c, "open", "contacts");
  f.locked = int_at(c, "locked", "contacts");
  f.sliding = int_at(c, "sliding", "contacts");
  const json& e = member(j, "energy", "");
  f.energy = {number_at(e, "kinetic", "energy"), number_at(e, "potential", "energy"),
              number_at(e, "elastic", "energy"), number_at(e, "contact", "energy"),
              number_at(e, "friction", "energy"), number_at(e, "damping", "energy"),
              number_at(e, "total", "energy")};
  f.energy.integration = e.contains("integration") ? number_at(e, "integration", "energy") : 0.0;
  if (j.contains("measured_points")) f.measured_points = points(j["measured_points"], "measured_points");
  if (j.contains("ground")) {
    const json& g = member(j, "ground", "");
    f.has_ground = true;
    f.ground.displacement = fixed_at<3>(g, "displacement", "ground");
    f.ground.velocity = fixed_at<3>(g, "velocity", "ground");
    f.ground.acceleration = fixed_at<3>(g, "acceleration", "ground");
    f.energy.ground_input = number_at(e, "ground_input", "energy");
  }
  if (j.contains("obstacles")) f.obstacles = read_obstacle_loads(j, "obstacles", false, r);
  return f;
}

ResultsWarning read_warning(const json& j, const Results& r) {
  ResultsWarning w;
  w.code = string_at(j, "code", "");
  w.message = string_at(j, "message", "");
  if (j.contains("step")) w.step = static_cast<long>(integer(j["step"], "step", 0, kMaxLong));
  if (j.contains("time")) w.time = number_at(j, "time", "");
  if (j.contains("block")) w.block = static_cast<int>(integer(j["block"], "block", -1, static_cast<long long>(r.blocks.size()) - 1));
  return w;
}

}  // namespace

Results read_results(const std::string& file) {
  // "-": standard input, read line by line as a pipe delivers it (dda-run ... -o - | dda-post -).
  const bool from_stdin = file == "-";
  const std::string path = from_stdin ? "<stdin>" : file;  // the name in messages
  std::error_code ec;
  if (!from_stdin && std::filesystem::is_directory(path, ec))
    throw InputError(path + ": is a directory, not a results file");
  std::ifstream in_file;
  if (!from_stdin) {
    in_file.open(path, std::ios::binary);
    if (!in_file) throw InputError(path + ": cannot open the results file");
  }
  std::istream& in = from_stdin ? std::cin : in_file;
  Results r;
  long line = 0;
  bool have_header = false;
  for (std::string s; std::getline(in, s);) {
    ++line;
    const bool terminated = !in.eof();  // false: the last line, cut off mid-line by an interruption
    if (s.empty()) continue;
    if (r.complete) throw input_error(path, line, "text after the 'end' line");
    if (s.find('\0') != std::string::npos) throw input_error(path, line, "NUL byte (binary data, not a results line)");
    json j;
    try {
      j = json::parse(s);
    } catch (const std::exception&) {
      if (!terminated) break;
      throw input_error(path, line, "not a JSON line");
    }
    try {
      if (!j.is_object()) throw Bad("not a JSON object");
      if (!have_header) {
        read_header(j, r);
        have_header = true;
        continue;
      }
      const std::string type = string_at(j, "type", "");
      if (type == "step") {
        r.steps.push_back(read_step(j));
      } else if (type == "frame") {
        r.frames.push_back(read_frame(j, r));
      } else if (type == "warning") {
        r.warnings.push_back(read_warning(j, r));
      } else if (type == "peaks") {
        if (r.has_peaks) throw Bad("a second peaks line");
        r.peaks = read_peaks(j, r);
        r.has_peaks = true;
      } else if (type == "obstacles") {
        if (r.has_obstacle_loads) throw Bad("a second obstacles line");
        r.obstacle_loads = read_obstacle_loads(j, "obstacles", true, r);
        r.has_obstacle_loads = true;
      } else if (type == "end") {
        r.complete = true;
        r.status = optional_string(j, "status", "");
        r.wall_seconds = j.contains("wall_seconds") ? number_at(j, "wall_seconds", "") : 0.0;
      } else if (type == "header") {
        throw Bad("a second header line");
      } else {
        throw Bad("unknown line type " + excerpt(type));
      }
    } catch (const Bad& e) {
      throw input_error(path, line, e.what());
    } catch (const json::exception& e) {
      throw input_error(path, line, std::string("malformed line (") + e.what() + ")");
    }
  }
  if (in.bad()) throw InputError(path + ": read error");
  if (!have_header) throw InputError(path + ": empty or not a dda-results file");
  return r;
}

}  // namespace dda
