#include "io/results_reader.h"

#include <fstream>
#include <nlohmann/json.hpp>

#include "util/error.h"

namespace dda {
namespace {

using json = nlohmann::json;

template <int N>
Eigen::Matrix<double, N, 1> fixed(const json& a) {
  Eigen::Matrix<double, N, 1> v;
  if (!a.is_array() || a.size() != static_cast<size_t>(N)) throw std::runtime_error("expected " + std::to_string(N) + " numbers");
  for (int k = 0; k < N; ++k) v(k) = a[static_cast<size_t>(k)].is_null() ? std::nan("") : a[static_cast<size_t>(k)].get<double>();
  return v;
}

std::vector<Vec3> points(const json& a) {
  std::vector<Vec3> out;
  for (const json& p : a) out.push_back(fixed<3>(p));
  return out;
}

}  // namespace

Results read_results(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the results file");
  Results r;
  std::string text;
  long line = 0;
  bool have_header = false;
  std::vector<std::string> lines;
  for (std::string s; std::getline(in, s);) lines.push_back(s);
  const bool last_complete = [&] {  // was the final line terminated by '\n'?
    in.clear();
    in.seekg(0, std::ios::end);
    const auto size = static_cast<long long>(in.tellg());
    if (size <= 0) return true;
    in.seekg(size - 1);
    return in.get() == '\n';
  }();
  for (size_t k = 0; k < lines.size(); ++k) {
    line = static_cast<long>(k) + 1;
    const std::string& s = lines[k];
    if (s.empty()) continue;
    json j;
    try {
      j = json::parse(s);
    } catch (const std::exception&) {
      if (k + 1 == lines.size() && !last_complete) break;  // cut off mid-line by an interruption
      throw input_error(path, line, "not a JSON line");
    }
    try {
      const std::string type = j.at("type").get<std::string>();
      if (!have_header) {
        if (type != "header" || j.value("format", "") != "dda-results")
          throw std::runtime_error("not a dda-results file (no header line)");
        have_header = true;
        r.version = j.at("version").get<int>();
        if (r.version != 1) throw std::runtime_error("unsupported results version " + std::to_string(r.version));
        r.scene_file = j.value("scene_file", "");
        r.control_file = j.value("control_file", "");
        r.run_control = j.value("run_control", "");
        r.crs_wkt = j.value("crs_wkt", "");
        r.origin = fixed<3>(j.at("origin"));
        for (const json& b : j.at("blocks")) {
          ResultsBlockInfo bi;
          bi.name = b.at("name").get<std::string>();
          bi.material = b.at("material").get<int>();
          bi.volume = b.at("volume").get<double>();
          bi.mass = b.at("mass").get<double>();
          bi.centroid = fixed<3>(b.at("centroid"));
          bi.vertices = points(b.at("vertices"));
          bi.faces = b.at("faces").get<std::vector<std::vector<int>>>();
          r.blocks.push_back(std::move(bi));
        }
        const json& t = j.at("terrain");
        if (!t.is_null()) {
          r.has_terrain = true;
          r.terrain_x0 = t.at("x0").get<double>();
          r.terrain_y0 = t.at("y0").get<double>();
          r.terrain_cell_size = t.at("cell_size").get<double>();
          r.terrain_ncols = t.at("ncols").get<int>();
          r.terrain_nrows = t.at("nrows").get<int>();
        }
        r.contact_tolerance = j.at("settings").at("contact_tolerance").get<double>();
      } else if (type == "step") {
        ResultsStep st;
        st.step = j.at("step").get<long>();
        st.time = j.at("time").get<double>();
        st.dt = j.at("dt").get<double>();
        st.open_close = j.at("open_close").get<int>();
        st.cuts = j.at("cuts").get<int>();
        st.forced = j.value("forced", false);
        st.max_penetration = j.at("max_penetration").get<double>();
        st.max_displacement = j.at("max_displacement").get<double>();
        const json& c = j.at("contacts");
        st.open = c.at(0).get<int>();
        st.locked = c.at(1).get<int>();
        st.sliding = c.at(2).get<int>();
        r.steps.push_back(st);
      } else if (type == "frame") {
        ResultsFrame f;
        f.frame = j.at("frame").get<long>();
        f.step = j.at("step").get<long>();
        f.time = j.at("time").get<double>();
        for (const json& b : j.at("blocks")) {
          ResultsBlockFrame bf;
          bf.D = fixed<12>(b.at("D"));
          bf.centroid = fixed<3>(b.at("centroid"));
          bf.velocity = fixed<12>(b.at("velocity"));
          bf.rotation = fixed<3>(b.at("rotation"));
          bf.stress = fixed<6>(b.at("stress"));
          if (b.contains("vertices")) bf.vertices = points(b.at("vertices"));
          f.blocks.push_back(std::move(bf));
        }
        if (f.blocks.size() != r.blocks.size()) throw std::runtime_error("frame has the wrong number of blocks");
        const json& c = j.at("contacts");
        f.open = c.at("open").get<int>();
        f.locked = c.at("locked").get<int>();
        f.sliding = c.at("sliding").get<int>();
        const json& e = j.at("energy");
        f.energy = {e.at("kinetic").get<double>(), e.at("potential").get<double>(), e.at("elastic").get<double>(),
                    e.at("contact").get<double>(),  e.at("friction").get<double>(),  e.at("damping").get<double>(),
                    e.at("total").get<double>()};
        f.energy.integration = e.value("integration", 0.0);
        if (j.contains("measured_points")) f.measured_points = points(j.at("measured_points"));
        r.frames.push_back(std::move(f));
      } else if (type == "warning") {
        ResultsWarning w;
        w.code = j.at("code").get<std::string>();
        w.message = j.at("message").get<std::string>();
        w.step = j.value("step", 0L);
        w.time = j.value("time", 0.0);
        w.block = j.value("block", -1);
        r.warnings.push_back(std::move(w));
      } else if (type == "end") {
        r.complete = true;
        r.status = j.value("status", "");
        r.wall_seconds = j.value("wall_seconds", 0.0);
      } else {
        throw std::runtime_error("unknown line type '" + type + "'");
      }
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw input_error(path, line, e.what());
    }
  }
  if (!have_header) throw InputError(path + ": empty or not a dda-results file");
  return r;
}

}  // namespace dda
