// BLK writer (docs/blk-format.md; the reader is blk_reader.cpp): one canonical layout with
// shortest round-trip numbers, so that write -> read -> write is byte-identical. Names that cannot
// be read back (empty, with whitespace or '#') and non-finite numbers are refused.
#include "io/blk.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "io/blk_syntax.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/number_format.h"

namespace dda {
namespace {

using namespace blk_syntax;

class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) { buf_.reserve(kChunk + 4096); }
  ~Writer() = default;

  Writer& s(std::string_view t) {
    buf_.append(t.data(), t.size());
    return *this;
  }
  Writer& d(double v, const char* what) {
    if (!std::isfinite(v)) throw std::invalid_argument(std::string("write_blk: non-finite ") + what);
    append_double(buf_, v);
    return *this;
  }
  Writer& i(long long v) {
    append_int(buf_, v);
    return *this;
  }
  Writer& v3(const Vec3& v, const char* what) { return d(v.x(), what).s(" ").d(v.y(), what).s(" ").d(v.z(), what); }
  void nl() {
    buf_ += '\n';
    if (buf_.size() >= kChunk) flush();
  }
  void flush() {
    out_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
    buf_.clear();
  }

 private:
  static constexpr size_t kChunk = 1 << 20;
  std::ostream& out_;
  std::string buf_;
};

const std::string& checked_name(const std::string& name, const char* what) {
  const bool ok = !name.empty() && std::none_of(name.begin(), name.end(), [](char c) {
    return c == '#' || std::isspace(static_cast<unsigned char>(c)) || std::iscntrl(static_cast<unsigned char>(c));
  });
  if (!ok) throw std::invalid_argument(std::string("write_blk: ") + what + " name '" + name +
                                       "' cannot be written (names are one word without '#')");
  return name;
}

std::string one_line(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == '\n' || c == '\r') ? ' ' : c;
  return std::string(trim(out));
}

}  // namespace

void write_blk(const Scene& sc, std::ostream& out) {
  Writer w(out);
  auto mat = [&](int m) -> const std::string& {
    if (m < 0 || m >= static_cast<int>(sc.materials.size()))
      throw std::invalid_argument("write_blk: material index " + std::to_string(m) + " out of range");
    return sc.materials[static_cast<size_t>(m)].name;
  };
  auto blk = [&](int b) -> const std::string& {
    if (b < 0 || b >= static_cast<int>(sc.blocks.size()))
      throw std::invalid_argument("write_blk: block index " + std::to_string(b) + " out of range");
    return sc.blocks[static_cast<size_t>(b)].name;
  };
  const bool moving = std::any_of(sc.blocks.begin(), sc.blocks.end(), [](const Block& b) {
    return b.velocity != Vec3::Zero() || b.angular_velocity != Vec3::Zero();
  });
  const bool v3 = !sc.contact_pairs.empty() || !sc.obstacles.empty();
  w.s(kMagic).s(" ").i(v3 ? 3 : moving ? 2 : kOldestVersion).nl();
  w.s("# landslide-dda block file (docs/blk-format.md). SI units: m, kg, s, Pa, N; angles in degrees.").nl();
  w.s("# Model coordinates; map coordinates = model + georeference origin.").nl();
  w.nl();
  w.s("georeference").nl();
  w.s("  origin ").v3(sc.geo.origin, "georeference origin").nl();
  const std::string wkt = one_line(sc.geo.crs_wkt);
  w.s("  crs_wkt").s(wkt.empty() ? "" : " ").s(wkt).nl();
  w.s("end").nl();
  for (const Material& m : sc.materials) {
    w.nl();
    w.s("material ").s(checked_name(m.name, "material")).nl();
    w.s("  density ").d(m.density, "density").nl();
    w.s("  youngs_modulus ").d(m.youngs_modulus, "youngs_modulus").nl();
    w.s("  poisson_ratio ").d(m.poisson_ratio, "poisson_ratio").nl();
    w.s("end").nl();
  }
  w.nl();
  w.s("contact").nl();
  w.s("  friction_angle_deg ").d(sc.contact.friction_angle_deg, "friction_angle_deg").nl();
  w.s("  cohesion ").d(sc.contact.cohesion, "cohesion").nl();
  w.s("  normal_stiffness ").d(sc.contact.normal_stiffness, "normal_stiffness").nl();
  w.s("  shear_stiffness ").d(sc.contact.shear_stiffness, "shear_stiffness").nl();
  if (sc.contact.restitution != 1) w.s("  restitution ").d(sc.contact.restitution, "restitution").nl();
  w.s("end").nl();
  for (const ContactPair& cp : sc.contact_pairs) {
    const ContactProperties& c = cp.properties;
    w.nl();
    w.s("contact ").s(mat(cp.material_a)).s(" ").s(mat(cp.material_b)).nl();
    w.s("  friction_angle_deg ").d(c.friction_angle_deg, "friction_angle_deg").nl();
    w.s("  cohesion ").d(c.cohesion, "cohesion").nl();
    w.s("  normal_stiffness ").d(c.normal_stiffness, "normal_stiffness").nl();
    w.s("  shear_stiffness ").d(c.shear_stiffness, "shear_stiffness").nl();
    if (c.restitution != 1) w.s("  restitution ").d(c.restitution, "restitution").nl();
    w.s("end").nl();
  }
  auto write_block = [&](const Block& b, bool obstacle) {
    w.nl();
    w.s(obstacle ? "obstacle " : "block ").s(checked_name(b.name, "block")).nl();
    w.s("  material ").s(mat(b.material)).nl();
    if (!obstacle && b.velocity != Vec3::Zero()) w.s("  velocity ").v3(b.velocity, "block velocity").nl();
    if (!obstacle && b.angular_velocity != Vec3::Zero())
      w.s("  angular_velocity ").v3(b.angular_velocity, "block angular velocity").nl();
    w.s("  vertices ").i(static_cast<long long>(b.shape.vertices.size())).nl();
    for (const Vec3& v : b.shape.vertices) w.s("    ").v3(v, "vertex coordinate").nl();
    w.s("  faces ").i(static_cast<long long>(b.shape.faces.size())).nl();
    for (const auto& f : b.shape.faces) {
      w.s("   ");
      for (int v : f) w.s(" ").i(v);
      w.nl();
    }
    w.s("end").nl();
  };
  for (const Block& b : sc.blocks) write_block(b, false);
  for (const Block& b : sc.obstacles) write_block(b, true);
  if (sc.terrain) {
    const Terrain& t = *sc.terrain;
    const ObtGrid& g = t.grid;
    if (static_cast<long long>(t.z.size()) != static_cast<long long>(g.ncols + 1) * (g.nrows + 1))
      throw std::invalid_argument("write_blk: terrain elevation count does not match its grid");
    w.nl();
    w.s("terrain ").s(checked_name(t.name, "terrain")).nl();
    w.s("  material ").s(mat(t.material)).nl();
    w.s("  # x0 y0 cell_size ncols nrows first_top_vertex start_fid").nl();
    w.s("  grid ").d(g.x0, "grid x0").s(" ").d(g.y0, "grid y0").s(" ").d(g.cell_size, "cell_size");
    w.s(" ").i(g.ncols).s(" ").i(g.nrows).s(" ").i(g.first_top_vertex).s(" ").i(g.start_fid).nl();
    w.s("  base_z ").d(t.base_z, "base_z").nl();
    w.s("  # one line per column x = x0 + col * cell_size, col = 0..ncols; values along y, row = 0..nrows").nl();
    w.s("  elevations").nl();
    const size_t per = static_cast<size_t>(g.nrows) + 1;
    for (int c = 0; c <= g.ncols; ++c) {
      w.s("   ");
      const double* z = t.z.data() + static_cast<size_t>(c) * per;
      for (size_t r = 0; r < per; ++r) w.s(" ").d(z[r], "elevation");
      w.nl();
    }
    w.s("end").nl();
  }
  if (!sc.fixed_points.empty() || !sc.load_points.empty() || !sc.measured_points.empty()) w.nl();
  for (const FixedPoint& p : sc.fixed_points)
    w.s("fixed_point ").s(blk(p.block)).s(" ").v3(p.position, "fixed point").nl();
  for (const LoadPoint& p : sc.load_points)
    w.s("load_point ").s(blk(p.block)).s(" ").v3(p.position, "load point").s(" ").v3(p.force, "load").nl();
  for (const MeasuredPoint& p : sc.measured_points)
    w.s("measured_point ").s(blk(p.block)).s(" ").v3(p.position, "measured point").nl();
  w.flush();
  if (!out) throw InputError("write_blk: write failed");
}

void write_blk_file(const Scene& scene, const std::string& path) {
  AtomicOutput out(path);
  try {
    write_blk(scene, out.stream());
  } catch (const InputError&) {  // the stream failed: name the file
    throw InputError(path + ": write failed (disk full?)");
  }
  out.commit();
}

}  // namespace dda
