// Checkpoint writer and reader (docs/checkpoint-format.md). The byte layout is written out field by
// field in one order by put_* and read back in the same order by the Reader; both walk the
// structures in the same functions (checkpoint_bytes / parse_checkpoint), so the two stay in step.
// One concept: the one walk over every field and its checks on reading; split, the writer and the
// reader would drift apart.
#include "run/checkpoint.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sys/stat.h>

#include "util/atomic_file.h"
#include "util/error.h"

namespace dda {
namespace {

constexpr char kMagic[8] = {'d', 'd', 'a', '-', 'c', 'k', 'p', 't'};
constexpr std::uint32_t kVersion = 5;  // 2: the per-step peaks and stop_at_rest; 3: the ground motion's work or the obstacle loads (two branches); 4: both; 5: the peak maps in held pages
constexpr std::uint32_t kByteOrder = 0x01020304;  // written in the machine's order
constexpr std::uint64_t kMaxFileBytes = 16ull << 30;

std::uint64_t fnv1a(const char* p, size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (size_t k = 0; k < n; ++k) {
    h ^= static_cast<unsigned char>(p[k]);
    h *= 1099511628211ull;
  }
  return h;
}

// ---- the layout, walked once for writing and once for reading ---------------------------------
// walk(io, checkpoint) visits every field in file order; `io` is a Writer (appends the field) or
// a Reader (reads it, checking it). Vectors are a u64 count then their elements; a Reader checks
// the count against the bytes left (at least `min_bytes` per element) before it allocates.

struct Writer {
  std::string out;
  template <class T>
  void raw(const T& v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out.append(b, sizeof(T));
  }
  void element(const std::string&) {}
  void flag(const bool& v) { raw(static_cast<std::uint8_t>(v ? 1 : 0)); }
  void flag(const char& v) { raw(static_cast<std::uint8_t>(v != 0 ? 1 : 0)); }
  template <class E>
  void enumeration(const E& v, std::uint8_t, const char*) { raw(static_cast<std::uint8_t>(v)); }
  void i32(const int& v) { raw(static_cast<std::int32_t>(v)); }
  void i64(const long& v, const char* = "") { raw(static_cast<std::int64_t>(v)); }
  void u64(const std::uint64_t& v) { raw(v); }
  void f64(const double& v) { raw(v); }
  void f64_or_nan(const double& v) { raw(v); }
  template <class M>
  void mat(const M& m) { out.append(reinterpret_cast<const char*>(m.data()), sizeof(double) * static_cast<size_t>(m.size())); }
  void str(const std::string& v, const char*) {
    raw(static_cast<std::uint64_t>(v.size()));
    out += v;
  }
  template <class V>
  size_t count(const V& v, size_t, const char*) {
    raw(static_cast<std::uint64_t>(v.size()));
    return v.size();
  }
};

class Reader {
 public:
  Reader(const std::string& bytes, size_t begin, size_t end, const std::string& name)
      : s_(bytes), pos_(begin), end_(end), name_(name) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(name_ + ": " + (element_.empty() ? std::string() : element_ + ": ") + what + " (at byte " +
                     std::to_string(pos_) + "; a damaged or foreign checkpoint)");
  }
  void element(const std::string& e) { element_ = e; }
  size_t left() const { return end_ - pos_; }

  template <class T>
  T raw() {
    if (left() < sizeof(T)) fail("the file ends early");
    T v;
    std::memcpy(&v, s_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void flag(bool& v) {
    const std::uint8_t b = raw<std::uint8_t>();
    if (b > 1) fail("a flag is " + std::to_string(b) + ", not 0 or 1");
    v = b == 1;
  }
  void flag(char& v) {
    bool b = false;
    flag(b);
    v = b ? 1 : 0;
  }
  template <class E>
  void enumeration(E& v, std::uint8_t max, const char* what) {
    const std::uint8_t b = raw<std::uint8_t>();
    if (b > max) fail(std::string(what) + " " + std::to_string(b) + " is not one of 0.." + std::to_string(max));
    v = static_cast<E>(b);
  }
  void i32(int& v) { v = raw<std::int32_t>(); }
  void i64(long& v, const char* count_of = "") {  // a count of something (named) is never negative
    v = static_cast<long>(raw<std::int64_t>());
    if (*count_of && v < 0) fail(std::string(count_of) + " is negative (" + std::to_string(v) + ")");
  }
  void u64(std::uint64_t& v) { v = raw<std::uint64_t>(); }
  void f64(double& v) {
    v = raw<double>();
    if (!std::isfinite(v)) fail("a number is not finite");
  }
  void f64_or_nan(double& v) {  // NaN = "not yet" in the peak maps; infinities are still refused
    v = raw<double>();
    if (std::isinf(v)) fail("a number is infinite");
  }
  template <class M>
  void mat(M& m) {
    for (Eigen::Index k = 0; k < m.size(); ++k) f64(m.data()[k]);
  }
  void str(std::string& v, const char* what) {
    std::vector<char> dummy;
    const size_t n = count(dummy, 1, what);
    v = s_.substr(pos_, n);
    pos_ += n;
  }
  /// Reads a count of elements of at least `min_bytes` each, checks it against the bytes left,
  /// and resizes `v` to it.
  template <class V>
  size_t count(V& v, size_t min_bytes, const char* what) {
    const std::uint64_t n = raw<std::uint64_t>();
    if (min_bytes > 0 && n > left() / min_bytes)
      fail(std::string(what) + ": " + std::to_string(n) + " claimed, more than the " + std::to_string(left()) +
           " bytes left can hold");
    v.resize(static_cast<size_t>(n));
    return v.size();
  }

 private:
  const std::string& s_;
  size_t pos_, end_;
  const std::string& name_;
  std::string element_;
};

// Smallest encoded sizes, for the count checks.
constexpr size_t kBlockMinBytes = 8 + 8 + 24 + 72 + 8 + 288 + 96 + 48 + 72 + 24 + 96 + 1;
constexpr size_t kContactBytes = 1 + 4 + 4 + 1 + 9 + 9 + 72 + 24 + 1 + 1 + 1 + 24 + 24;
constexpr size_t kTrackedBytes = 4 + 72;
constexpr size_t kWarningMinBytes = 8 + 8 + 8 + 8 + 4;

template <class IO, class P>
void walk_points(IO& io, P& points, const char* what) {  // std::vector<Vec3>, const or not
  io.count(points, 24, what);
  for (auto& p : points) io.mat(p);
}

template <class IO, class B>
void walk_block(IO& io, B& b) {
  walk_points(io, b.shape.vertices, "vertices");
  io.f64(b.mass.volume);
  io.mat(b.mass.centroid);
  io.mat(b.mass.second_moments);
  io.f64(b.density);
  io.mat(b.elasticity);
  io.mat(b.velocity);
  io.mat(b.stress);
  io.mat(b.rotation);
  io.mat(b.initial_centroid);
  io.mat(b.last_step);
  io.flag(b.removed);
}

template <class IO, class F>
void walk_feature(IO& io, F& f) {
  io.i32(f.a);
  io.i32(f.b);
  io.flag(f.is_face);
}

template <class IO, class R>
void walk_contact(IO& io, R& c) {
  auto& g = c.geom;
  io.enumeration(g.type, 3, "contact type");
  io.i32(g.block_i);
  io.i32(g.block_j);
  io.flag(g.plane_owner_i);
  walk_feature(io, g.feature_i);
  walk_feature(io, g.feature_j);
  io.mat(g.point_i);
  io.mat(g.point_j);
  io.mat(g.normal);
  io.f64(g.d0);
  io.f64(g.area);
  io.f64(g.ctl);
  io.flag(g.doubtful);
  auto& h = c.history;
  io.enumeration(h.state, 2, "contact state");
  io.flag(h.has_slid);
  io.mat(h.shear);
  io.f64(h.normal_force);
  io.f64(h.stiffness);
  io.f64(h.found_depth);
}

template <class IO, class T>
void walk_tracked(IO& io, T& points, const char* what) {
  io.element(what);
  io.count(points, kTrackedBytes, what);
  for (auto& p : points) {
    io.i32(p.block);
    io.mat(p.original);
    io.mat(p.current);
    io.mat(p.force);
  }
}

template <class IO, class A>
void walk_peaks(IO& io, A& a) {  // PeakAccumulator, const or not; its grid comes from the scene
  io.element("peaks");
  io.flag(a.active);
  io.i32(a.maps.grid.split);  // chosen from the blocks at the start: not rebuilt from later shapes
  io.i64(a.steps, "peak steps");
  io.i64(a.full_samples, "peak samplings");
  io.i64(a.line_samples, "peak block samplings");
  io.count(a.density, 8, "peak densities");
  for (auto& d : a.density) io.f64(d);
  io.count(a.sampled_speed, 8, "peak block speeds");
  for (auto& v : a.sampled_speed) io.f64(v);
  io.count(a.full_vertices, 8, "peak sampling poses");
  for (auto& pose : a.full_vertices) walk_points(io, pose, "vertices");
  io.count(a.sampled_vertices, 8, "peak block poses");
  for (auto& pose : a.sampled_vertices) walk_points(io, pose, "vertices");
  auto& m = a.maps;
  io.count(m.pages.grid_page, 4, "peak pages");  // the held pages of the grid (PixelPages), in slot order
  for (auto& p : m.pages.grid_page) io.i32(p);
  for (auto* v : {&m.thickness, &m.speed, &m.pressure, &m.energy, &m.arrival}) {
    io.count(*v, 8, "peak pixels");
    for (auto& x : *v) io.f64_or_nan(x);
  }
  io.count(m.reach, 1, "peak reach");
  for (auto& x : m.reach) io.flag(x);
}

template <class IO, class C>
void walk(IO& io, C& c) {
  io.element("run");  // what the run was
  io.str(c.scene_file, "scene file name");
  io.str(c.control_file, "control file name");
  io.str(c.results_file, "results file name");
  io.u64(c.scene_digest);
  io.str(c.run_control, "run control");
  io.str(c.results_header, "results header");
  io.element("progress");  // where the run loop stands
  auto& p = c.progress;
  io.u64(p.results_bytes);
  io.i64(p.frame, "frame");
  io.i64(p.frames_with_vertices, "frames with vertices");
  io.f64(p.next_frame_time);
  io.f64(p.next_checkpoint_time);
  io.u64(p.warnings_reported);
  io.f64(p.wall_seconds);
  io.f64(p.peak_kinetic);
  io.f64(p.rest_since);
  io.element("simulation");
  auto& s = c.state;
  io.f64(s.time);
  io.i64(s.steps, "steps");
  io.f64(s.friction_work);
  io.f64(s.damping_work);
  io.f64(s.spring_energy);
  io.f64(s.integration_loss);
  io.f64(s.ground_work);
  io.f64(s.dt);
  auto& t = s.stage_times;
  for (auto* v : {&t.detect, &t.match, &t.assemble, &t.solve, &t.states, &t.update}) io.f64(*v);
  io.i64(t.attempts, "attempts");
  io.i64(t.iterations, "iterations");
  io.element("settle");
  io.i32(s.settle.steps);
  io.i32(s.settle.blocks);
  io.i32(s.settle.sliding);
  io.f64(s.settle.max_move);
  io.flag(s.settle.converged);
  io.element("run checks");
  auto& k = s.checks;
  io.i64(k.forced, "forced steps");
  io.i64(k.displacement_cuts, "displacement cuts");
  io.i64(k.open_close_cuts, "open-close cuts");
  io.i64(k.steps, "steps");
  for (auto* f : {&k.forced_raised, &k.energy_raised, &k.cuts_raised, &k.open_close_raised}) io.flag(*f);
  io.f64(k.energy0);
  io.f64(k.potential0);
  io.f64(k.kinetic0);
  io.f64(k.released);
  io.count(k.off, 1, "off-terrain flags");
  for (auto& o : k.off) io.flag(o);
  io.element("warnings");
  io.count(s.warnings, kWarningMinBytes, "warnings");
  for (size_t i = 0; i < s.warnings.size(); ++i) {
    io.element("warning " + std::to_string(i));
    auto& x = s.warnings[i];
    io.str(x.code, "code");
    io.str(x.message, "message");
    io.i64(x.step, "step");
    io.f64(x.time);
    io.i32(x.block);
  }
  io.element("stop reason");
  io.str(s.stop_reason, "stop reason");
  io.element("blocks");
  io.count(s.blocks, kBlockMinBytes, "blocks");
  for (size_t b = 0; b < s.blocks.size(); ++b) {
    io.element("block " + std::to_string(b));
    walk_block(io, s.blocks[b]);
  }
  walk_tracked(io, s.fixed_points, "fixed points");
  walk_tracked(io, s.load_points, "load points");
  walk_tracked(io, s.measured_points, "measured points");
  io.element("contacts");
  io.count(s.contacts, kContactBytes, "contacts");
  for (size_t i = 0; i < s.contacts.size(); ++i) {
    io.element("contact " + std::to_string(i));
    walk_contact(io, s.contacts[i]);
  }
  io.element("detection pose");
  io.count(s.detection_pose, 8, "detection pose");
  for (auto& pose : s.detection_pose) walk_points(io, pose, "vertices");
  io.element("solver");
  io.flag(s.solver.valid);
  io.count(s.solver.blocks, 144 * 8, "preconditioner blocks");
  for (auto& m : s.solver.blocks) io.mat(m);
  io.element("obstacle loads");
  io.count(s.obstacle_loads, 8 * 8 + 8, "obstacle loads");
  for (auto& o : s.obstacle_loads) {
    io.mat(o.force);
    io.mat(o.impulse);
    io.f64(o.peak_force);
    io.f64(o.peak_time);
    io.count(o.struck_by, 4, "blocks that struck an obstacle");
    for (auto& b : o.struck_by) io.i32(b);
  }
  walk_peaks(io, c.peaks);
  io.element("");
}

}  // namespace

std::uint64_t content_digest(const std::string& bytes) { return fnv1a(bytes.data(), bytes.size()); }

std::string checkpoint_bytes(const Checkpoint& c) {
  Writer w;
  w.out.append(kMagic, sizeof kMagic);
  w.raw(kVersion);
  w.raw(kByteOrder);
  walk(w, c);
  w.u64(fnv1a(w.out.data(), w.out.size()));
  return std::move(w.out);
}

std::uint64_t write_checkpoint(const Checkpoint& c, const std::string& path) {
  const std::string bytes = checkpoint_bytes(c);
  AtomicOutput out(path);
  out.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.commit();
  return bytes.size();
}

Checkpoint parse_checkpoint(const std::string& bytes, const std::string& name) {
  if (bytes.size() < sizeof kMagic + 16 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(name + ": not a landslide-dda checkpoint (it does not start with 'dda-ckpt')");
  std::uint32_t version = 0, order = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&order, bytes.data() + 12, 4);
  if (order != kByteOrder)
    throw InputError(name + ": written on a machine of the other byte order; restart the run there");
  if (version != kVersion)
    throw InputError(name + ": checkpoint version " + std::to_string(version) + "; this dda-run reads version " +
                     std::to_string(kVersion) + " (restart with the dda-run that wrote it)");
  const size_t end = bytes.size() - 8;
  std::uint64_t sum = 0;
  std::memcpy(&sum, bytes.data() + end, 8);
  if (sum != fnv1a(bytes.data(), end))
    throw InputError(name + ": checksum mismatch: the file is damaged or cut short (use an earlier checkpoint)");

  Reader r(bytes, 16, end, name);
  Checkpoint c;
  walk(r, c);
  if (r.left() != 0) r.fail(std::to_string(r.left()) + " bytes after the last field");
  const RunProgress& p = c.progress;
  r.element("progress");
  if (p.frame < 1 || p.frames_with_vertices > p.frame) r.fail("the frame counts are inconsistent");
  if (p.results_bytes <= c.results_header.size()) r.fail("the results length is shorter than its header");
  r.element("simulation");
  if (!(c.state.dt > 0) || c.state.time < 0) r.fail("the time or the time step is not positive");
  return c;
}

Checkpoint read_checkpoint(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && static_cast<std::uint64_t>(st.st_size) > kMaxFileBytes)
    throw InputError(path + ": " + std::to_string(st.st_size) + " bytes, more than a checkpoint can be (16 GiB)");
  return parse_checkpoint(read_all(path), path);
}

void bind_checkpoint(Checkpoint& c, const Scene& scene, std::uint64_t scene_digest, const RunControl& rc,
                     const std::string& name) {
  auto fail = [&](const std::string& what) { throw InputError(name + ": " + what); };
  if (c.scene_digest != scene_digest)
    fail("the scene differs from the one the run started with (" + c.scene_file +
         "); restart with the run's scene file as it was");
  if (c.run_control != format_run_control(rc))
    fail("the run control differs from the one the run started with (" + c.control_file +
         "); restart with the run's run control as it was");
  SimulationState& s = c.state;
  const size_t nb = scene.blocks.size();
  if (s.blocks.size() != nb)
    fail("blocks: " + std::to_string(s.blocks.size()) + " in the checkpoint, " + std::to_string(nb) + " in the scene");
  for (size_t b = 0; b < nb; ++b) {
    const Polyhedron& shape = scene.blocks[b].shape;
    if (s.blocks[b].shape.vertices.size() != shape.vertices.size())
      fail("block " + std::to_string(b) + ": " + std::to_string(s.blocks[b].shape.vertices.size()) +
           " vertices, the scene's block " + scene.blocks[b].name + " has " + std::to_string(shape.vertices.size()));
    s.blocks[b].shape.faces = shape.faces;
  }
  if (!(s.dt <= rc.time_step)) fail("simulation: its time step is longer than the run control's time_step");
  if (s.checks.off.size() != nb) fail("run checks: off-terrain flags for " + std::to_string(s.checks.off.size()) + " blocks");
  for (size_t i = 0; i < s.warnings.size(); ++i)
    if (s.warnings[i].block < -1 || s.warnings[i].block >= static_cast<int>(nb))
      fail("warning " + std::to_string(i) + ": block index " + std::to_string(s.warnings[i].block) + " out of range");
  if (c.progress.warnings_reported > s.warnings.size()) fail("progress: more warnings reported than raised");
  auto check_points = [&](const std::vector<TrackedPoint>& got, size_t want, const std::vector<int>& blocks,
                          const char* what) {
    if (got.size() != want)
      fail(std::string(what) + ": " + std::to_string(got.size()) + " in the checkpoint, " + std::to_string(want) +
           " in the scene");
    for (size_t i = 0; i < got.size(); ++i)
      if (got[i].block != blocks[i]) fail(std::string(what) + " " + std::to_string(i) + ": on another block than in the scene");
  };
  std::vector<int> fixed, loads, measured;
  for (const auto& p : scene.fixed_points) fixed.push_back(p.block);
  for (const auto& p : scene.load_points) loads.push_back(p.block);
  for (const auto& p : scene.measured_points) measured.push_back(p.block);
  check_points(s.fixed_points, fixed.size(), fixed, "fixed points");
  check_points(s.load_points, loads.size(), loads, "load points");
  check_points(s.measured_points, measured.size(), measured, "measured points");
  // Contacts: block indices and features within their blocks (the terrain: the OBT polyhedron's
  // counts, model/obt_block.h: the top vertices and 4 base corners, the triangles and 5 walls).
  const long long terrain_vertices = scene.terrain ? scene.terrain->grid.vertex_count() + 4 : 0;
  const long long terrain_faces = scene.terrain ? scene.terrain->grid.triangle_count() + 5 : 0;
  // A contact's other body: a landslide block, or an obstacle (indices after the blocks).
  auto body = [&](int block) -> const Polyhedron& {
    return static_cast<size_t>(block) >= nb ? scene.obstacles[static_cast<size_t>(block) - nb].shape
                                            : scene.blocks[static_cast<size_t>(block)].shape;
  };
  for (size_t i = 0; i < s.contacts.size(); ++i) {
    const ContactGeometry& g = s.contacts[i].geom;
    const std::string el = "contact " + std::to_string(i) + ": ";
    if (g.block_i < 0 || g.block_i >= static_cast<int>(nb) || g.block_j < kTerrain ||
        g.block_j >= static_cast<int>(nb + scene.obstacles.size()) || g.block_j == g.block_i ||
        (g.block_j == kTerrain && !scene.terrain))
      fail(el + "blocks " + std::to_string(g.block_i) + " and " + std::to_string(g.block_j) + " are not a pair of the scene");
    auto check_feature = [&](const Feature& f, int block) {
      const long long limit =
          block == kTerrain ? (f.is_face ? terrain_faces : terrain_vertices)
                            : static_cast<long long>(f.is_face ? body(block).faces.size() : body(block).vertices.size());
      const bool a_ok = f.a >= 0 && f.a < limit;
      const bool b_ok = f.is_face ? f.b == -1 : (f.b == -1 || (f.b >= 0 && f.b < limit));
      if (!a_ok || !b_ok)
        fail(el + "feature (" + std::to_string(f.a) + ", " + std::to_string(f.b) + ") is not one of block " +
             std::to_string(block));
    };
    check_feature(g.feature_i, g.block_i);
    check_feature(g.feature_j, g.block_j);
  }
  if (!s.detection_pose.empty()) {
    if (s.detection_pose.size() != nb) fail("detection pose: " + std::to_string(s.detection_pose.size()) + " blocks");
    for (size_t b = 0; b < nb; ++b)
      if (s.detection_pose[b].size() != scene.blocks[b].shape.vertices.size())
        fail("detection pose: block " + std::to_string(b) + " has another vertex count than in the scene");
  }
  if (s.obstacle_loads.size() != scene.obstacles.size())
    fail("obstacle loads: " + std::to_string(s.obstacle_loads.size()) + " obstacles, the scene has " +
         std::to_string(scene.obstacles.size()));
  for (const ObstacleLoad& o : s.obstacle_loads)
    for (int b : o.struck_by)
      if (b < 0 || b >= static_cast<int>(nb)) fail("obstacle loads: block " + std::to_string(b) + " is not one of the scene");
  if (!s.solver.blocks.empty() && s.solver.blocks.size() != nb)
    fail("solver: preconditioner blocks for " + std::to_string(s.solver.blocks.size()) + " blocks");
}

void check_results_for_resume(const Checkpoint& c, const std::string& results_path, const std::string& name) {
  struct stat st;
  if (::stat(results_path.c_str(), &st) != 0)
    throw InputError(results_path + ": no such results file to continue (checkpoint " + name + ")");
  if (!S_ISREG(st.st_mode))
    throw InputError(results_path + ": not a regular file; a run can only continue into a results file");
  if (static_cast<std::uint64_t>(st.st_size) < c.progress.results_bytes)
    throw InputError(results_path + ": " + std::to_string(st.st_size) + " bytes, shorter than the " +
                     std::to_string(c.progress.results_bytes) + " the run had written at checkpoint " + name +
                     " (not this run's results, or they were cut)");
  std::ifstream in(results_path, std::ios::binary);
  std::string head(c.results_header.size() + 1, '\0');
  if (!in.read(&head[0], static_cast<std::streamsize>(head.size())) || head != c.results_header + "\n")
    throw InputError(results_path + ": its header is not that of the run of checkpoint " + name +
                     " (another run's results?)");
}

}  // namespace dda
