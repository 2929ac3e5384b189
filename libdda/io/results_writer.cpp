#include "io/results_writer.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <sys/stat.h>

#include "util/atomic_file.h"
#include "util/error.h"

namespace dda {
namespace {

using json = nlohmann::json;

template <class V>
json vec(const V& v) {
  json a = json::array();
  for (int k = 0; k < v.size(); ++k) a.push_back(v(k));
  return a;
}

}  // namespace

ResultsWriter::ResultsWriter(const std::string& path) : path_(path) {
  if (path == "-") {  // standard output (a pipe into dda-post -, say): published from the start
    out_.open("/dev/stdout", std::ios::binary | std::ios::app);
    if (!out_) throw InputError("<stdout>: cannot write the results to standard output");
    return;
  }
  struct stat st;
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory (give a file name for the results)");
  if (exists && !S_ISREG(st.st_mode)) {  // /dev/null, a FIFO: written directly
    out_.open(path, std::ios::binary);
  } else {
    remove_stale_temporaries(path);
    tmp_ = temporary_path(path);
    slot_ = remember_temporary(tmp_);
    out_.open(tmp_, std::ios::binary | std::ios::trunc);
  }
  if (!out_) {
    forget_temporary(slot_);
    throw InputError(path + ": cannot create the results file (check the directory exists and is writable)");
  }
}

ResultsWriter::ResultsWriter(const std::string& path, std::uint64_t length) : path_(path), bytes_(length) {
  std::error_code ec;
  std::filesystem::resize_file(path, length, ec);
  if (ec) throw InputError(path + ": cannot cut the results file back to " + std::to_string(length) + " bytes (" + ec.message() + ")");
  out_.open(path, std::ios::binary | std::ios::in | std::ios::out);
  if (out_) out_.seekp(0, std::ios::end);
  if (!out_ || static_cast<std::uint64_t>(out_.tellp()) != length)
    throw InputError(path + ": cannot open the results file to continue it");
}

ResultsWriter::~ResultsWriter() {
  if (!tmp_.empty()) {
    out_.close();
    std::remove(tmp_.c_str());
  }
  forget_temporary(slot_);
}

void ResultsWriter::publish() {
  if (tmp_.empty()) return;
  out_.flush();
  if (!out_) throw InputError(path_ + ": write error (disk full?)");
  // The open stream follows the renamed file, so the run goes on writing into `path`.
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw InputError(path_ + ": cannot rename the temporary results file " + tmp_ + " onto it");
  tmp_.clear();
  forget_temporary(slot_);
  slot_ = -1;
}

void ResultsWriter::line(const std::string& s, bool flush) {
  out_ << s << '\n';
  bytes_ += s.size() + 1;
  if (flush) out_.flush();
  if (!out_) throw InputError(path_ + ": write error (disk full?)");
}

std::uint64_t ResultsWriter::flush() {
  out_.flush();
  if (!out_) throw InputError(path_ + ": write error (disk full?)");
  return bytes_;
}

void ResultsWriter::warning(const RunWarning& w) {
  json j;
  j["type"] = "warning";
  j["code"] = w.code;
  j["step"] = w.step;
  j["time"] = w.time;
  if (w.block >= 0) j["block"] = w.block;
  j["message"] = w.message;
  line(j.dump(), true);
}

std::string ResultsWriter::header(const ResultsHeader& hd) {
  json h;
  h["type"] = "header";
  h["format"] = "dda-results";
  h["version"] = hd.version == 2 ? 2 : 1;  // 2: frames may leave out rigid blocks' vertices
  h["program"] = std::string("landslide-dda ") + DDA_VERSION;
  h["scene_file"] = hd.scene_file;
  h["control_file"] = hd.control_file;
  h["origin"] = vec(hd.origin);
  h["crs_wkt"] = hd.crs_wkt;
  json blocks = json::array();
  for (const ResultsBlockInfo& b : hd.blocks) {
    json jb;
    jb["name"] = b.name;
    jb["material"] = b.material;
    jb["volume"] = b.volume;
    jb["mass"] = b.mass;
    jb["centroid"] = vec(b.centroid);
    json verts = json::array();
    for (const Vec3& v : b.vertices) verts.push_back(vec(v));
    jb["vertices"] = verts;
    jb["faces"] = b.faces;
    blocks.push_back(jb);
  }
  h["blocks"] = blocks;
  if (hd.has_terrain) {
    h["terrain"] = {{"name", hd.terrain_name}, {"x0", hd.terrain_x0}, {"y0", hd.terrain_y0},
                    {"cell_size", hd.terrain_cell_size}, {"ncols", hd.terrain_ncols}, {"nrows", hd.terrain_nrows},
                    {"triangles", 2LL * hd.terrain_ncols * hd.terrain_nrows}};
  } else {
    h["terrain"] = nullptr;
  }
  const ResultsSettings& p = hd.settings;
  h["settings"] = {{"penalty", p.penalty},
                   {"shear_stiffness", p.shear_stiffness},
                   {"friction_angle_deg", p.friction_angle_deg},
                   {"cohesion", p.cohesion},
                   {"gravity", vec(p.gravity)},
                   {"dynamic_ratio", p.dynamic_ratio},
                   {"contact_tolerance", p.contact_tolerance},
                   {"max_penetration", p.max_penetration},
                   {"max_displacement", p.max_displacement},
                   {"block_size", p.block_size},
                   {"block_contact_tolerance", p.block_contact_tolerance},
                   {"block_displacement_limit", p.block_displacement_limit}};
  if (!p.block_models.empty()) h["settings"]["block_models"] = p.block_models;
  if (p.threads > 0) h["settings"]["threads"] = p.threads;
  if (!p.solver.empty()) h["settings"]["solver"] = p.solver;
  h["omitted"] = hd.omitted;
  h["run_control"] = hd.run_control;
  json mp = json::array();
  for (const ResultsMeasuredPoint& m : hd.measured_points) mp.push_back({{"block", m.block}, {"position", vec(m.position)}});
  h["measured_points"] = mp;
  if (!hd.obstacles.empty()) {
    json obs = json::array();
    for (const ResultsObstacleInfo& o : hd.obstacles) {
      json verts = json::array();
      for (const Vec3& v : o.vertices) verts.push_back(vec(v));
      obs.push_back({{"name", o.name}, {"material", o.material}, {"vertices", verts}, {"faces", o.faces}});
    }
    h["obstacles"] = obs;
  }
  std::string text = h.dump();
  line(text, true);
  return text;
}

void ResultsWriter::step(const ResultsStep& r) {
  json s;
  s["type"] = "step";
  s["step"] = r.step;
  s["time"] = r.time;
  s["dt"] = r.dt;
  s["open_close"] = r.open_close;
  s["cuts"] = r.cuts;
  if (!r.cut_reasons.empty()) s["cut_reasons"] = r.cut_reasons;
  if (r.forced) s["forced"] = true;
  s["max_penetration"] = r.max_penetration;
  s["max_displacement"] = r.max_displacement;
  s["contacts"] = {r.open, r.locked, r.sliding};
  if (r.max_speed >= 0) s["max_speed"] = r.max_speed;  // -1: not computed (no per-step peaks)
  line(s.dump(), false);
}

void ResultsWriter::frame(const ResultsFrame& fr) {
  json f;
  f["type"] = "frame";
  f["frame"] = fr.frame;
  f["step"] = fr.step;
  f["time"] = fr.time;
  json blocks = json::array();
  for (const ResultsBlockFrame& b : fr.blocks) {
    json jb;
    jb["D"] = vec(b.D);
    jb["centroid"] = vec(b.centroid);
    jb["velocity"] = vec(b.velocity);
    jb["rotation"] = vec(b.rotation);
    jb["stress"] = vec(b.stress);
    if (!b.vertices.empty()) {
      json verts = json::array();
      for (const Vec3& v : b.vertices) verts.push_back(vec(v));
      jb["vertices"] = verts;
    }
    blocks.push_back(jb);
  }
  f["blocks"] = blocks;
  f["contacts"] = {{"open", fr.open}, {"locked", fr.locked}, {"sliding", fr.sliding}};
  const ResultsEnergy& e = fr.energy;
  f["energy"] = {{"kinetic", e.kinetic}, {"potential", e.potential}, {"elastic", e.elastic},
                 {"contact", e.contact}, {"friction", e.friction}, {"damping", e.damping},
                 {"integration", e.integration}, {"total", e.total}};
  json mp = json::array();
  for (const Vec3& m : fr.measured_points) mp.push_back(vec(m));
  f["measured_points"] = mp;
  if (fr.has_ground) {  // run control ground_motion (docs/ground-motion.md)
    f["energy"]["ground_input"] = e.ground_input;
    f["ground"] = {{"displacement", vec(fr.ground.displacement)}, {"velocity", vec(fr.ground.velocity)},
                   {"acceleration", vec(fr.ground.acceleration)}};
  }
  if (!fr.obstacles.empty()) {
    json obs = json::array();
    for (const ResultsObstacleLoad& o : fr.obstacles)
      obs.push_back({{"force", vec(o.force)}, {"impulse", vec(o.impulse)}, {"peak_force", o.peak_force}});
    f["obstacles"] = obs;
  }
  line(f.dump(), true);
}

void ResultsWriter::obstacles(const std::vector<std::string>& names, const std::vector<ResultsObstacleLoad>& loads) {
  json obs = json::array();
  for (size_t k = 0; k < loads.size(); ++k) {
    const ResultsObstacleLoad& o = loads[k];
    obs.push_back({{"name", k < names.size() ? names[k] : std::string()},
                   {"peak_force", o.peak_force},
                   {"peak_time", o.peak_time},
                   {"impulse", vec(o.impulse)},
                   {"force", vec(o.force)},
                   {"struck_by", o.struck_by}});
  }
  json j;
  j["type"] = "obstacles";
  j["obstacles"] = obs;
  line(j.dump(), true);
}

void ResultsWriter::finish(const ResultsEnd& end) {
  json e;
  e["type"] = "end";
  e["status"] = end.status;
  e["steps"] = end.steps;
  e["time"] = end.time;
  e["wall_seconds"] = end.wall_seconds;
  e["stage_seconds"] = {{"detect", end.detect}, {"match", end.match},   {"assemble", end.assemble},
                        {"solve", end.solve},   {"states", end.states}, {"update", end.update},
                        {"detect_block_block", end.detect_block_block}};
  e["attempts"] = end.attempts;
  e["open_close_iterations"] = end.open_close_iterations;
  line(e.dump(), true);
  publish();
}

}  // namespace dda
