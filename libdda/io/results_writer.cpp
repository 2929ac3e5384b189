#include "io/results_writer.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include <cstdio>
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

const char* state_name(ContactState s) {
  switch (s) {
    case ContactState::Open: return "open";
    case ContactState::Locked: return "locked";
    default: return "sliding";
  }
}

}  // namespace

ResultsWriter::ResultsWriter(const std::string& path) : path_(path) {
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
  if (flush) out_.flush();
  if (!out_) throw InputError(path_ + ": write error (disk full?)");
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

void ResultsWriter::header(const Simulation& sim, const std::string& scene_file, const std::string& control_file) {
  const Scene& sc = sim.scene();
  json h;
  h["type"] = "header";
  h["format"] = "dda-results";
  h["version"] = 1;
  h["program"] = std::string("landslide-dda ") + DDA_VERSION;
  h["scene_file"] = scene_file;
  h["control_file"] = control_file;
  h["origin"] = vec(sc.geo.origin);
  h["crs_wkt"] = sc.geo.crs_wkt;
  json blocks = json::array();
  for (size_t i = 0; i < sc.blocks.size(); ++i) {
    const BlockState& b = sim.blocks()[i];
    json jb;
    jb["name"] = sc.blocks[i].name;
    jb["material"] = sc.blocks[i].material;
    jb["volume"] = b.mass.volume;
    jb["mass"] = b.density * b.mass.volume;
    jb["centroid"] = vec(b.mass.centroid);
    json verts = json::array();
    for (const Vec3& v : b.shape.vertices) verts.push_back(vec(v));
    jb["vertices"] = verts;
    jb["faces"] = sc.blocks[i].shape.faces;
    blocks.push_back(jb);
  }
  h["blocks"] = blocks;
  if (sc.terrain) {
    const ObtGrid& g = sc.terrain->grid;
    h["terrain"] = {{"name", sc.terrain->name}, {"x0", g.x0}, {"y0", g.y0}, {"cell_size", g.cell_size},
                    {"ncols", g.ncols}, {"nrows", g.nrows}, {"triangles", g.triangle_count()}};
  } else {
    h["terrain"] = nullptr;
  }
  const StepParams& p = sim.params();
  h["settings"] = {{"penalty", p.penalty},
                   {"shear_stiffness", p.shear_stiffness},
                   {"friction_angle_deg", sc.contact.friction_angle_deg},
                   {"cohesion", p.cohesion},
                   {"gravity", vec(p.gravity)},
                   {"dynamic_ratio", p.dynamic_ratio},
                   {"contact_tolerance", sim.contact_tolerance()},
                   {"max_penetration", p.max_penetration_ratio * sim.contact_tolerance()},
                   {"max_displacement", *std::max_element(sim.displacement_limit().begin(), sim.displacement_limit().end())},
                   {"block_size", sim.block_size()},
                   {"block_contact_tolerance", sim.block_contact_tolerance()},
                   {"block_displacement_limit", sim.displacement_limit()}};
  h["run_control"] = format_run_control(sim.run_control());
  json mp = json::array();
  for (const auto& m : sc.measured_points) mp.push_back({{"block", m.block}, {"position", vec(m.position)}});
  h["measured_points"] = mp;
  line(h.dump(), true);
}

void ResultsWriter::step(const StepReport& r, double max_speed) {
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
  s["max_speed"] = max_speed;
  line(s.dump(), false);
}

void ResultsWriter::frame(const Simulation& sim, long frame_number, bool with_vertices) {
  json f;
  f["type"] = "frame";
  f["frame"] = frame_number;
  f["step"] = sim.steps_done();
  f["time"] = sim.time();
  json blocks = json::array();
  for (const BlockState& b : sim.blocks()) {
    json jb;
    jb["D"] = vec(b.last_step);
    jb["centroid"] = vec(b.mass.centroid);
    jb["velocity"] = vec(b.velocity);
    jb["rotation"] = vec(rotation_vector(b.rotation));
    jb["stress"] = vec(b.stress);
    if (with_vertices) {
      json verts = json::array();
      for (const Vec3& v : b.shape.vertices) verts.push_back(vec(v));
      jb["vertices"] = verts;
    }
    blocks.push_back(jb);
  }
  f["blocks"] = blocks;
  int counts[3] = {0, 0, 0};
  double max_pen = 0;
  for (const ContactRecord& c : sim.contacts()) {
    ++counts[static_cast<int>(c.history.state)];
    (void)state_name;
    if (c.history.state != ContactState::Open) max_pen = std::max(max_pen, -c.geom.d0);
  }
  f["contacts"] = {{"open", counts[0]}, {"locked", counts[1]}, {"sliding", counts[2]}};
  const Energies e = sim.energies();
  f["energy"] = {{"kinetic", e.kinetic}, {"potential", e.potential}, {"elastic", e.elastic},
                 {"contact", e.contact}, {"friction", e.friction}, {"damping", e.damping},
                 {"integration", e.integration}, {"total", e.total()}};
  json mp = json::array();
  for (const TrackedPoint& m : sim.measured_points()) mp.push_back(vec(m.current));
  f["measured_points"] = mp;
  line(f.dump(), true);
}

void ResultsWriter::finish(const Simulation& sim, const std::string& status, double wall_seconds) {
  json e;
  e["type"] = "end";
  e["status"] = status;
  e["steps"] = sim.steps_done();
  e["time"] = sim.time();
  e["wall_seconds"] = wall_seconds;
  const StageTimes& t = sim.stage_times();
  e["stage_seconds"] = {{"detect", t.detect}, {"match", t.match},   {"assemble", t.assemble},
                        {"solve", t.solve},   {"states", t.states}, {"update", t.update}};
  e["attempts"] = t.attempts;
  e["open_close_iterations"] = t.iterations;
  line(e.dump(), true);
  publish();
}

}  // namespace dda
