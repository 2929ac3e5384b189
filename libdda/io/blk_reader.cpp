// BLK reader (docs/blk-format.md; the writer is blk_writer.cpp).
//
// The reader is a line-oriented state machine: top-level keywords open sections, sections hold
// "key values" lines and counted data lines, and every error is reported as "name:line: what".
// It is one concept, the BLK grammar with its checks: each section's keys and their ranges sit
// beside the code that reads them, so that a message can name the line that is wrong.
#include "io/blk.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "io/blk_syntax.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/number_format.h"
#include "util/text_check.h"

namespace dda {
namespace {

using namespace blk_syntax;
using Tokens = std::vector<std::string_view>;

/// The fastest initial speed of a block's point that a BLK may ask for (m/s): ten times the
/// fastest rock avalanches, far below the speed of sound in rock (about 5 km/s).
constexpr double kMaxInitialSpeed = 1000;

void split(std::string_view s, Tokens& out) {
  out.clear();
  const char* p = s.data();
  const char* e = p + s.size();
  while (p < e) {
    while (p < e && is_space(*p)) ++p;
    const char* b = p;
    while (p < e && !is_space(*p)) ++p;
    if (p > b) out.emplace_back(b, static_cast<size_t>(p - b));
  }
}

std::string q(std::string_view s) { return excerpt(s); }
std::string num(double v) { return format_double(v); }

// Every keyword the format knows; a data line that starts with one of these means a count ran short.
bool is_keyword(std::string_view t) {
  static const char* const kw[] = {"georeference", "origin", "crs_wkt", "end", "material", "density",
                                   "youngs_modulus", "poisson_ratio", "contact", "friction_angle_deg",
                                   "cohesion", "normal_stiffness", "shear_stiffness", "block",
                                   "vertices", "faces", "terrain", "grid", "base_z", "elevations",
                                   "fixed_point", "load_point", "measured_point", "obstacle", "restitution"};
  for (const char* k : kw)
    if (t == k) return true;
  return false;
}

class Parser {
 public:
  Parser(const std::string& text, const std::string& name) : text_(text), name_(name) {}

  Scene run() {
    check_no_nul(text_, name_);
    read_magic();
    while (next()) {
      const std::string_view kw = tok_[0];
      if (kw == "georeference") georeference();
      else if (kw == "material") material();
      else if (kw == "contact") contact();
      else if (kw == "block") block();
      else if (kw == "obstacle") block(true);
      else if (kw == "terrain") terrain();
      else if (kw == "fixed_point") point(0);
      else if (kw == "load_point") point(1);
      else if (kw == "measured_point") point(2);
      else if (kw == "end") fail("'end' without an open section");
      else
        fail("unknown keyword " + q(kw) +
             " (expected georeference, material, contact, block, obstacle, terrain, fixed_point, load_point "
             "or measured_point)");
    }
    // A pair's keys not given are the default set's (wherever the default section stands).
    for (size_t k = 0; k < scene_.contact_pairs.size(); ++k) {
      ContactProperties& c = scene_.contact_pairs[k].properties;
      const unsigned given = pair_given_[k];
      if (!(given & 1u)) c.friction_angle_deg = scene_.contact.friction_angle_deg;
      if (!(given & 2u)) c.cohesion = scene_.contact.cohesion;
      if (!(given & 4u)) c.normal_stiffness = scene_.contact.normal_stiffness;
      if (!(given & 8u)) c.shear_stiffness = scene_.contact.shear_stiffness;
      if (!(given & 16u)) c.restitution = scene_.contact.restitution;
    }
    return std::move(scene_);
  }

 private:
  const std::string& text_;
  const std::string& name_;
  size_t pos_ = 0;
  long line_ = 0;
  std::string_view raw_;  // current line without its comment
  Tokens tok_;
  Scene scene_;
  std::map<std::string, long, std::less<>> material_line_, block_line_;
  long georef_line_ = 0, contact_line_ = 0, terrain_line_ = 0;
  std::vector<unsigned> pair_given_;  // per contact pair: bit k = key k of the section given
  std::vector<long> pair_line_;
  int version_ = kVersion;

  [[noreturn]] void fail(const std::string& what) const { fail_at(line_, what); }
  [[noreturn]] void fail_at(long line, const std::string& what) const {
    throw input_error(name_, line, what);
  }

  // Reads the next physical line into raw_ (comment removed, trimmed); false at end of input.
  bool next_raw() {
    if (pos_ >= text_.size()) return false;
    const char* b = text_.data() + pos_;
    const void* nl = std::memchr(b, '\n', text_.size() - pos_);
    const size_t len = nl ? static_cast<size_t>(static_cast<const char*>(nl) - b) : text_.size() - pos_;
    pos_ += len + 1;
    ++line_;
    std::string_view s(b, len);
    // crs_wkt keeps everything after the keyword ('#' may occur in WKT); elsewhere '#' starts a comment.
    const std::string_view t = trim(s);
    if (!(t.substr(0, 7) == "crs_wkt" && (t.size() == 7 || is_space(t[7])))) {
      const size_t h = s.find('#');
      if (h != std::string_view::npos) s = s.substr(0, h);
    }
    raw_ = trim(s);
    return true;
  }

  // Next non-blank line, split into tok_; false at end of input.
  bool next() {
    while (next_raw()) {
      if (raw_.empty()) continue;
      split(raw_, tok_);
      return true;
    }
    return false;
  }

  void next_in(const std::string& section, long opened) {
    if (!next())
      fail("unexpected end of file: " + section + " opened on line " + std::to_string(opened) +
           " has no 'end'");
  }

  void read_magic() {
    std::string_view first;
    if (next_raw()) {
      first = raw_;
      if (first.substr(0, 3) == "\xEF\xBB\xBF") first.remove_prefix(3);  // UTF-8 byte-order mark
    }
    Tokens t;
    split(first, t);
    if (t.size() != 2 || t[0] != kMagic)
      fail_at(1, "not a landslide-dda BLK file (the first line must be '" + std::string(kMagic) + " " +
                     std::to_string(kVersion) + "')");
    long long v = 0;
    if (!parse_int(t[1].data(), t[1].data() + t[1].size(), v) || v < kOldestVersion || v > kVersion)
      fail_at(1, "unsupported BLK version " + q(t[1]) + " (this build reads versions " +
                     std::to_string(kOldestVersion) + " to " + std::to_string(kVersion) + ")");
    version_ = static_cast<int>(v);
  }

  double number(std::string_view t) const {
    double v = 0;
    if (!parse_double(t.data(), t.data() + t.size(), v))
      fail("bad number " + q(t) + " (expected a finite decimal number such as 2500, -1.5 or 3e9)");
    return v;
  }

  long long integer(std::string_view t, const char* what, long long lo, long long hi) const {
    long long v = 0;
    if (!parse_int(t.data(), t.data() + t.size(), v))
      fail("bad " + std::string(what) + " " + q(t) + " (expected a whole number)");
    if (v < lo || v > hi)
      fail(std::string(what) + " " + q(t) + " out of range [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]");
    return v;
  }

  void expect_values(size_t n, const char* what) const {
    if (tok_.size() != n + 1)
      fail(q(tok_[0]) + " needs " + std::to_string(n) + " " + what + ", found " +
           std::to_string(tok_.size() - 1));
  }

  double one_number() const {
    expect_values(1, "number");
    return number(tok_[1]);
  }

  Vec3 vec3(size_t first) const { return Vec3(number(tok_[first]), number(tok_[first + 1]), number(tok_[first + 2])); }

  std::string section_name() const {
    if (tok_.size() != 2) fail(q(tok_[0]) + " needs one name (one word), found " + std::to_string(tok_.size() - 1) + " words");
    return std::string(tok_[1]);
  }

  // Tracks which keys of a section were given; reports duplicates and missing keys.
  struct Keys {
    std::vector<std::string> names;
    std::vector<long> lines;
    size_t required;  // the first `required` names must appear; the others are optional
    explicit Keys(std::initializer_list<const char*> k, std::initializer_list<const char*> optional = {})
        : names(k.begin(), k.end()), required(names.size()) {
      names.insert(names.end(), optional.begin(), optional.end());
      lines.assign(names.size(), 0);
    }
    int find(std::string_view k) const {
      for (size_t i = 0; i < names.size(); ++i)
        if (names[i] == k) return static_cast<int>(i);
      return -1;
    }
    std::string list() const {
      std::string s;
      for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
      return s + " or end";
    }
  };

  // Returns the key index of the current line within `keys`, or -1 for "end".
  int section_key(Keys& keys, const std::string& section, long opened) {
    if (tok_[0] == "end") {
      if (tok_.size() != 1) fail("'end' takes no values");
      for (size_t i = 0; i < keys.required; ++i)
        if (!keys.lines[i]) fail(section + " is missing " + q(keys.names[i]));
      return -1;
    }
    const int k = keys.find(tok_[0]);
    if (k < 0) {
      static const char* const top[] = {"georeference", "material", "contact", "block", "terrain",
                                        "fixed_point", "load_point", "measured_point", "obstacle"};
      for (const char* t : top)
        if (tok_[0] == t && keys.find(t) < 0)
          fail(section + " opened on line " + std::to_string(opened) + " has no 'end' before " + q(tok_[0]));
      fail("unknown keyword " + q(tok_[0]) + " in " + section + " (expected " + keys.list() + ")");
    }
    if (keys.lines[static_cast<size_t>(k)])
      fail("duplicate " + q(tok_[0]) + " in " + section + " (first on line " +
           std::to_string(keys.lines[static_cast<size_t>(k)]) + ")");
    keys.lines[static_cast<size_t>(k)] = line_;
    return k;
  }

  void once(long& seen, const char* what) {
    if (seen) fail(std::string("a second ") + what + " section (the first is on line " + std::to_string(seen) + ")");
    seen = line_;
  }

  void georeference() {
    once(georef_line_, "georeference");
    if (tok_.size() != 1) fail("'georeference' takes no values");
    const long opened = line_;
    Keys keys{"origin", "crs_wkt"};
    for (;;) {
      next_in("georeference", opened);
      const int k = section_key(keys, "georeference", opened);
      if (k < 0) return;
      if (k == 0) {
        expect_values(3, "numbers (x y z)");
        scene_.geo.origin = vec3(1);
      } else {
        scene_.geo.crs_wkt = std::string(trim(raw_.substr(7)));
      }
    }
  }

  int material_index(std::string_view name) const {
    for (size_t i = 0; i < scene_.materials.size(); ++i)
      if (scene_.materials[i].name == name) return static_cast<int>(i);
    fail("unknown material " + q(name) + " (materials must be defined before the blocks that use them)");
  }

  void material() {
    const long opened = line_;
    Material m;
    m.name = section_name();
    const std::string sec = "material " + q(m.name);
    if (auto it = material_line_.find(m.name); it != material_line_.end())
      fail("duplicate material name " + q(m.name) + " (first on line " + std::to_string(it->second) + ")");
    material_line_[m.name] = opened;
    Keys keys{"density", "youngs_modulus", "poisson_ratio"};
    for (;;) {
      next_in(sec, opened);
      const int k = section_key(keys, sec, opened);
      if (k < 0) break;
      const double v = one_number();
      if (k == 0) {
        // Upper bounds of what can run: beyond them the block matrices overflow (issue 11).
        if (!(v > 0)) fail("density must be > 0 kg/m^3 (got " + num(v) + ")");
        if (v > 1e6) fail("density must be <= 1e6 kg/m^3 (got " + num(v) + ")");
        m.density = v;
      } else if (k == 1) {
        if (!(v > 0)) fail("youngs_modulus must be > 0 Pa (got " + num(v) + ")");
        if (v > 1e15) fail("youngs_modulus must be <= 1e15 Pa (got " + num(v) + ")");
        m.youngs_modulus = v;
      } else {
        if (!(v > -1 && v < 0.5)) fail("poisson_ratio must be in (-1, 0.5) (got " + num(v) + ")");
        m.poisson_ratio = v;
      }
    }
    scene_.materials.push_back(std::move(m));
  }

  void contact() {
    if (tok_.size() != 1 && tok_.size() != 3)
      fail("'contact' takes no values (the default set) or two material names (a pair, BLK version 3)");
    const long opened = line_;
    const bool pair = tok_.size() == 3;
    ContactProperties* target = &scene_.contact;
    std::string sec = "contact";
    if (pair) {
      if (version_ < 3)
        fail("'contact' of a pair of materials needs BLK version 3 (the first line says version " +
             std::to_string(version_) + ")");
      ContactPair cp;
      cp.material_a = material_index(tok_[1]);
      cp.material_b = material_index(tok_[2]);
      for (size_t k = 0; k < scene_.contact_pairs.size(); ++k) {
        const ContactPair& e = scene_.contact_pairs[k];
        if ((e.material_a == cp.material_a && e.material_b == cp.material_b) ||
            (e.material_a == cp.material_b && e.material_b == cp.material_a))
          fail("a second contact section for " + q(tok_[1]) + " and " + q(tok_[2]) + " (the first is on line " +
               std::to_string(pair_line_[k]) + ")");
      }
      sec = "contact " + q(tok_[1]) + " " + q(tok_[2]);
      scene_.contact_pairs.push_back(cp);
      pair_given_.push_back(0);
      pair_line_.push_back(opened);
      target = &scene_.contact_pairs.back().properties;
    } else {
      once(contact_line_, "contact");
    }
    Keys keys = pair ? Keys{{}, {"friction_angle_deg", "cohesion", "normal_stiffness", "shear_stiffness", "restitution"}}
                     : Keys{{"friction_angle_deg", "cohesion", "normal_stiffness", "shear_stiffness"}, {"restitution"}};
    ContactProperties& c = *target;
    for (;;) {
      next_in(sec, opened);
      const int k = section_key(keys, sec, opened);
      if (k < 0) return;
      if (pair) pair_given_.back() |= 1u << k;
      const double v = one_number();
      if (k == 0) {
        if (!(v >= 0 && v < 90)) fail("friction_angle_deg must be in [0, 90) (got " + num(v) + ")");
        c.friction_angle_deg = v;
      } else if (k == 4) {
        if (!(v >= 0 && v <= 1)) fail("restitution must be in [0, 1] (got " + num(v) + ")");
        c.restitution = v;
      } else {
        if (v < 0) fail(keys.names[static_cast<size_t>(k)] + " must be >= 0 (got " + num(v) + ")");
        if (v > 1e20) fail(keys.names[static_cast<size_t>(k)] + " must be <= 1e20 (got " + num(v) + ")");
        (k == 1 ? c.cohesion : k == 2 ? c.normal_stiffness : c.shear_stiffness) = v;
      }
    }
  }

  void new_block_name(const std::string& name, long opened) {
    if (auto it = block_line_.find(name); it != block_line_.end())
      fail("duplicate block name " + q(name) + " (first on line " + std::to_string(it->second) + ")");
    block_line_[name] = opened;
  }

  // After "<what> N": reads exactly N data lines; `row` handles one (tokens in tok_).
  template <class Row>
  void data_lines(long long n, const std::string& what, long header, const Row& row) {
    for (long long i = 0; i < n; ++i) {
      if (!next() || is_keyword(tok_[0]))
        fail("expected " + std::to_string(n) + " " + what + " after line " + std::to_string(header) +
             ", found " + std::to_string(i));
      row(i);
    }
  }

  /// An initial motion no landslide or rockfall has (a typo in the units, or 1e30): the run would
  /// only report a breakdown later. Bound: points of the block at most kMaxInitialSpeed from rest.
  void check_initial_motion(const Block& b, const std::string& sec, const long motion_line[2]) const {
    const double v = b.velocity.norm();
    if (motion_line[0] && v > kMaxInitialSpeed)
      fail_at(motion_line[0], sec + ": initial speed " + format_double(v) + " m/s is above " +
                                  format_double(kMaxInitialSpeed) + " m/s (the fastest rock avalanches move at about 100 m/s); check the units (m/s)");
    if (!motion_line[1]) return;
    Vec3 mean = Vec3::Zero();
    for (const Vec3& x : b.shape.vertices) mean += x;
    mean /= static_cast<double>(b.shape.vertices.size());
    double radius = 0;
    for (const Vec3& x : b.shape.vertices) radius = std::max(radius, (x - mean).norm());
    const double w = b.angular_velocity.norm();
    if (w * radius > kMaxInitialSpeed)
      fail_at(motion_line[1], sec + ": initial angular velocity " + format_double(w) + " rad/s moves the block's corners at " +
                                  format_double(w * radius) + " m/s, above " + format_double(kMaxInitialSpeed) +
                                  " m/s; check the units (rad/s, not degrees or rpm)");
  }

  // A landslide block, or (`obstacle`, BLK version 3) a fixed block: the same keys but no velocities.
  void block(bool obstacle = false) {
    const long opened = line_;
    if (obstacle && version_ < 3)
      fail("'obstacle' needs BLK version 3 (the first line says version " + std::to_string(version_) + ")");
    Block b;
    b.name = section_name();
    const std::string sec = (obstacle ? "obstacle " : "block ") + q(b.name);
    new_block_name(b.name, opened);
    Keys keys = obstacle ? Keys{"material", "vertices", "faces"}
                         : Keys{{"material", "vertices", "faces"}, {"velocity", "angular_velocity"}};
    long motion_line[2] = {0, 0};  // lines of `velocity` and `angular_velocity`, checked once the shape is known
    for (;;) {
      next_in(sec, opened);
      const int k = section_key(keys, sec, opened);
      if (k < 0) break;
      if (k >= 3) {
        if (version_ < 2)
          fail(q(tok_[0]) + " needs BLK version 2 (the first line says version " + std::to_string(version_) + ")");
        expect_values(3, k == 3 ? "numbers (vx vy vz, m/s)" : "numbers (wx wy wz, rad/s)");
        (k == 3 ? b.velocity : b.angular_velocity) = vec3(1);
        motion_line[k - 3] = line_;
      } else if (k == 0) {
        expect_values(1, "name");
        b.material = material_index(tok_[1]);
      } else if (k == 1) {
        expect_values(1, "count");
        const long long n = integer(tok_[1], "vertex count", 0, std::numeric_limits<int>::max());
        b.shape.vertices.reserve(static_cast<size_t>(std::min(n, 1LL << 20)));
        data_lines(n, "vertex lines", line_, [&](long long) {
          if (tok_.size() != 3) fail("a vertex line needs 3 numbers (x y z), found " + std::to_string(tok_.size()));
          b.shape.vertices.emplace_back(number(tok_[0]), number(tok_[1]), number(tok_[2]));
        });
      } else {
        if (!keys.lines[1]) fail("'faces' before 'vertices' in " + sec);
        expect_values(1, "count");
        const long long n = integer(tok_[1], "face count", 0, std::numeric_limits<int>::max());
        const long long nv = static_cast<long long>(b.shape.vertices.size());
        data_lines(n, "face lines", line_, [&](long long) {
          if (tok_.size() < 3) fail("a face needs at least 3 vertex indices, found " + std::to_string(tok_.size()));
          std::vector<int> loop;
          loop.reserve(tok_.size());
          for (std::string_view t : tok_) {
            long long v = 0;
            if (!parse_int(t.data(), t.data() + t.size(), v)) fail("bad vertex index " + q(t) + " (expected a whole number)");
            if (v < 0 || v >= nv)
              fail("vertex index " + q(t) + " out of range (the block has " + std::to_string(nv) +
                   " vertices, numbered from 0)");
            loop.push_back(static_cast<int>(v));
          }
          b.shape.faces.push_back(std::move(loop));
        });
      }
    }
    if (auto d = find_defect(b.shape)) fail_at(opened, sec + ": " + *d);
    if (!obstacle) check_initial_motion(b, sec, motion_line);
    (obstacle ? scene_.obstacles : scene_.blocks).push_back(std::move(b));
  }

  void terrain() {
    once(terrain_line_, "terrain");
    const long opened = line_;
    Terrain t;
    t.name = section_name();
    const std::string sec = "terrain " + q(t.name);
    new_block_name(t.name, opened);
    Keys keys{"material", "grid", "base_z", "elevations"};
    ObtGrid& g = t.grid;
    for (;;) {
      next_in(sec, opened);
      if (!is_keyword(tok_[0]) && !tok_[0].empty() &&
          (std::isdigit(static_cast<unsigned char>(tok_[0][0])) || tok_[0][0] == '-' || tok_[0][0] == '.') &&
          keys.lines[3])
        fail("too many elevation columns: the grid has ncols + 1 = " + std::to_string(g.ncols + 1));
      const int k = section_key(keys, sec, opened);
      if (k < 0) break;
      if (k == 0) {
        expect_values(1, "name");
        t.material = material_index(tok_[1]);
      } else if (k == 1) {
        expect_values(7, "values (x0 y0 cell_size ncols nrows first_top_vertex start_fid)");
        g.x0 = number(tok_[1]);
        g.y0 = number(tok_[2]);
        g.cell_size = number(tok_[3]);
        if (!(g.cell_size > 0)) fail("grid cell_size must be > 0 m (got " + num(g.cell_size) + ")");
        const long long nc = integer(tok_[4], "ncols", 1, 1000000), nr = integer(tok_[5], "nrows", 1, 1000000);
        if ((nc + 1) * (nr + 1) > std::numeric_limits<int>::max() / 2)
          fail("grid of " + std::to_string(nc) + " x " + std::to_string(nr) + " cells is too large");
        g.ncols = static_cast<int>(nc);
        g.nrows = static_cast<int>(nr);
        if (integer(tok_[6], "first_top_vertex", 0, 0) != 0 || integer(tok_[7], "start_fid", 0, 0) != 0)
          fail("first_top_vertex and start_fid must be 0");
      } else if (k == 2) {
        t.base_z = one_number();
      } else {
        if (!keys.lines[1]) fail("'elevations' before 'grid' in " + sec);
        if (tok_.size() != 1) fail("'elevations' takes no values (the columns follow, one per line)");
        const size_t per = static_cast<size_t>(g.nrows) + 1;
        // Each elevation takes at least two bytes ("0 "): a grid larger than the rest of the
        // file is a lie of the grid line, refused before the allocation.
        if (g.vertex_count() > static_cast<long long>(text_.size() - std::min(pos_, text_.size())) / 2 + 1)
          fail_at(keys.lines[1], "grid of " + std::to_string(g.ncols) + " x " + std::to_string(g.nrows) +
                                     " cells needs " + std::to_string(g.vertex_count()) +
                                     " elevations but the rest of the file is only " +
                                     std::to_string(text_.size() - std::min(pos_, text_.size())) + " bytes");
        t.z.resize(static_cast<size_t>(g.vertex_count()));
        data_lines(g.ncols + 1, "elevation columns (ncols + 1)", line_, [&](long long c) {
          if (tok_.size() != per)
            fail("elevation column " + std::to_string(c) + " has " + std::to_string(tok_.size()) +
                 " values, expected nrows + 1 = " + std::to_string(per));
          double* out = t.z.data() + static_cast<size_t>(c) * per;
          for (size_t r = 0; r < per; ++r) out[r] = number(tok_[r]);
        });
      }
    }
    const double zmin = *std::min_element(t.z.begin(), t.z.end());
    if (!(t.base_z < zmin))
      fail_at(keys.lines[2], "base_z (" + num(t.base_z) + ") must be below the lowest elevation (" + num(zmin) + ")");
    // t.shape stays empty: the run holds the OBT as its grid (contact/terrain_grid.h); whoever
    // needs the polyhedron builds it (build_obt_polyhedron).
    scene_.terrain = std::move(t);
  }

  int block_index(std::string_view name) const {
    for (size_t i = 0; i < scene_.blocks.size(); ++i)
      if (scene_.blocks[i].name == name) return static_cast<int>(i);
    if (scene_.terrain && scene_.terrain->name == name)
      fail(q(name) + " is the terrain, which is fixed: points belong to landslide blocks");
    for (const Block& o : scene_.obstacles)
      if (o.name == name) fail(q(name) + " is an obstacle, which is fixed: points belong to landslide blocks");
    fail("unknown block " + q(name) + " (blocks must be defined before their points)");
  }

  void point(int kind) {
    const size_t n = kind == 1 ? 7 : 4;
    if (tok_.size() != n + 1)
      fail(q(tok_[0]) + " needs a block name and " + std::to_string(n - 1) + " numbers (" +
           (kind == 1 ? "x y z fx fy fz" : "x y z") + "), found " + std::to_string(tok_.size() - 1) + " values");
    const int b = block_index(tok_[1]);
    const Vec3 x = vec3(2);
    if (kind == 0) scene_.fixed_points.push_back({b, x});
    else if (kind == 1) scene_.load_points.push_back({b, x, vec3(5)});
    else scene_.measured_points.push_back({b, x});
  }
};

}  // namespace

Scene parse_blk(const std::string& text, const std::string& name) { return Parser(text, name).run(); }

Scene read_blk(const std::string& path) { return parse_blk(read_all(path), path == "-" ? "<stdin>" : path); }

}  // namespace dda
