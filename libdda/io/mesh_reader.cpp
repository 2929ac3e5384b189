// Reading polygon meshes (io/mesh_reader.h). One concept over ~600 lines: turning a mesh file's
// bytes into vertices and faces, by the native OBJ parser (its phases, and the one-pass reader of
// asc2obj's own OBT layout that shares its file view and number rules) or by assimp.
#include "io/mesh_reader.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <numeric>
#include <string_view>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/text_check.h"

namespace dda {

namespace {

std::string fmt_num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

Vec3 from_file(const Vec3& f, bool y_up) { return y_up ? Vec3(f.x(), -f.z(), f.y()) : f; }

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string extension_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lower(path.substr(dot + 1));
}

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

/// Header comments of an OBJ: the leading block of comment/blank lines only.
std::optional<GridSidecar> header_grid_of(std::string_view text, const std::string& name) {
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    size_t i = pos;
    while (i < end && is_space(text[i])) ++i;
    if (i < end && text[i] != '#') break;
    pos = end + 1;
  }
  return parse_obj_grid_comments(std::string(text.substr(0, std::min(pos, text.size()))), name);
}

/// A read-only view of a whole file: mmap for regular files, else read into memory.
class FileView {
 public:
  explicit FileView(const std::string& path) {
    if (path != "-") {
      const int fd = ::open(path.c_str(), O_RDONLY);
      if (fd < 0) throw InputError(path + ": cannot open file for reading");
      struct stat st {};
      if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
        void* m = ::mmap(nullptr, static_cast<size_t>(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
        if (m != MAP_FAILED) {
          map_ = m;
          size_ = static_cast<size_t>(st.st_size);
          ::madvise(m, size_, MADV_SEQUENTIAL);
        }
      }
      ::close(fd);
      if (map_) return;
    }
    data_ = read_all(path);
  }
  ~FileView() {
    if (map_) ::munmap(map_, size_);
  }
  FileView(const FileView&) = delete;
  FileView& operator=(const FileView&) = delete;
  std::string_view text() const {
    return map_ ? std::string_view(static_cast<const char*>(map_), size_) : std::string_view(data_);
  }
  /// A mapped file's pages before `p` (in text()) leave memory once 64 MiB have been read past
  /// them (they are read from the file again if touched): one pass over a 4 GB OBJ holds no more.
  void drop_before(const char* p) {
    if (!map_) return;
    const size_t page = static_cast<size_t>(::sysconf(_SC_PAGESIZE));
    const size_t upto = static_cast<size_t>(p - static_cast<const char*>(map_)) / page * page;
    if (upto < dropped_ + (size_t{64} << 20)) return;
    ::madvise(static_cast<char*>(map_) + dropped_, upto - dropped_, MADV_DONTNEED);
    dropped_ = upto;
  }

 private:
  void* map_ = nullptr;
  size_t size_ = 0;
  size_t dropped_ = 0;
  std::string data_;
};

/// True if every coordinate is what printing a float with 9 significant digits gives (as assimp's
/// exporter and other single-precision tools write) and some are not doubles of floats already:
/// then the file's values are floats, and rounding them back to float recovers them exactly.
bool float_written(const std::vector<Vec3>& verts) {
  bool rounded = false;
  for (const Vec3& v : verts)
    for (int k = 0; k < 3; ++k) {
      const double d = v[k];
      const float f = static_cast<float>(d);
      if (static_cast<double>(f) == d) continue;
      if (!std::isfinite(f)) return false;
      const double unit = std::pow(10.0, std::floor(std::log10(std::abs(static_cast<double>(f)))) - 8);
      if (std::abs(d - static_cast<double>(f)) > 0.5 * unit * (1 + 1e-9)) return false;
      rounded = true;
    }
  return rounded;
}

// A face of the native parser before objects are split: global 0-based vertex indices.
struct RawObject {
  std::string name;
  std::vector<std::string> materials;
  std::vector<int> offsets{0};
  std::vector<int> verts;  // global 0-based
  std::vector<int> lines;
};

}  // namespace

Vec3 Mesh::to_file(const Vec3& m) const { return y_up ? Vec3(m.x(), m.z(), -m.y()) : m; }

std::string Mesh::describe_vertex(const MeshObject& o, int v) const {
  const Vec3 p = to_file(o.vertices[static_cast<size_t>(v)]);
  const std::string at = "(" + fmt_num(p.x()) + " " + fmt_num(p.y()) + " " + fmt_num(p.z()) + ")";
  const int n = o.vertex_number.empty() ? 0 : o.vertex_number[static_cast<size_t>(v)];
  if (n <= 0) return "object " + o.name + ": vertex at " + at;
  std::string s = "vertex " + std::to_string(n);
  if (static_cast<size_t>(n) <= vertex_line.size())
    s += " (line " + std::to_string(vertex_line[static_cast<size_t>(n) - 1]) + ")";
  return s + " at " + at;
}

std::string Mesh::describe_face(const MeshObject& o, int f) const {
  const int line = o.face_line.empty() ? 0 : o.face_line[static_cast<size_t>(f)];
  std::string s = "object " + o.name + ": face " + std::to_string(f + 1);
  if (line > 0) s += " (line " + std::to_string(line) + ")";
  return s;
}

// OBJ statements that carry nothing we use; any other keyword is an error (garbage is not skipped).
bool ignored_obj_statement(std::string_view k) {
  static const char* const kw[] = {"vt", "vn", "vp", "s", "mtllib", "l", "p", "cstype", "deg", "bmat", "step",
                                   "curv", "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con",
                                   "mg", "lod", "usemap", "maplib", "shadow_obj", "trace_obj", "ctech", "stech",
                                   "bevel", "c_interp", "d_interp", "vc", "call", "csh"};
  for (const char* w : kw)
    if (k == w) return true;
  return false;
}

// parse_obj in named phases (issue 9): size the arrays, read the statements, recover floats,
// split into objects (each with the vertices it uses, in file order).
namespace {

/// What the statements hold before objects are split: global vertices (file numbering) and faces.
struct ObjStatements {
  std::vector<Vec3> verts;
  std::vector<int> vertex_line;  // line of file vertex n at [n - 1]
  std::vector<RawObject> raw = std::vector<RawObject>(1);
};

/// Counts "v " and "f " lines first (a fast scan) so that the big arrays are allocated once.
void reserve_for(std::string_view text, ObjStatements& st) {
  size_t nv = 0, nfc = 0;
  for (size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (i + 1 < text.size() && (text[i + 1] == ' ' || text[i + 1] == '\t')) {
      nv += c == 'v';
      nfc += c == 'f';
    }
    const size_t e = text.find('\n', i);
    if (e == std::string_view::npos) break;
    i = e + 1;
  }
  st.verts.reserve(nv);
  st.vertex_line.reserve(nv);
  st.raw.back().verts.reserve(3 * nfc);
  st.raw.back().offsets.reserve(nfc + 1);
  st.raw.back().lines.reserve(nfc);
}

/// Reads every statement: v, f, o, g, usemtl; ignored ones skipped, anything else refused.
void read_statements(std::string_view text, const std::string& name, ObjStatements& st) {
  std::vector<Vec3>& verts = st.verts;
  std::vector<RawObject>& raw = st.raw;
  std::string current_material;
  bool named_by_o = false;
  const char* p = text.data();
  const char* const end = p + text.size();
  int line = 0;
  std::vector<int> face;

  auto start_object = [&](std::string obj_name, bool by_o) {
    if (raw.back().offsets.size() > 1) {
      raw.emplace_back();
      named_by_o = false;
    }
    if (by_o || !named_by_o || raw.back().name.empty()) raw.back().name = std::move(obj_name);
    named_by_o = named_by_o || by_o;
  };

  while (p < end) {
    ++line;
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    if (!eol) eol = end;
    const char* q = p;
    while (q < eol && is_space(*q)) ++q;
    const char* const line_end = eol;
    p = eol + 1;
    if (q >= line_end || *q == '#') continue;
    const char* kw = q;
    while (q < line_end && !is_space(*q)) ++q;
    const std::string_view key(kw, static_cast<size_t>(q - kw));
    auto rest = [&]() {
      const char* a = q;
      while (a < line_end && is_space(*a)) ++a;
      const char* b = line_end;
      while (b > a && is_space(b[-1])) --b;
      return std::string(a, static_cast<size_t>(b - a));
    };
    if (key == "v") {
      double c[3];
      for (double& x : c) {
        while (q < line_end && is_space(*q)) ++q;
        if (q < line_end && *q == '+') ++q;
        const auto r = std::from_chars(q, line_end, x);
        if (r.ec != std::errc() || (r.ptr < line_end && !is_space(*r.ptr)))
          throw input_error(name, line, "bad vertex: expected \"v x y z\" with three numbers");
        q = r.ptr;
      }
      if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2]))
        throw input_error(name, line, "vertex coordinate is not a finite number");
      verts.emplace_back(c[0], c[1], c[2]);
      st.vertex_line.push_back(line);
    } else if (key == "f") {
      face.clear();
      while (true) {
        while (q < line_end && is_space(*q)) ++q;
        if (q >= line_end) break;
        long idx = 0;
        const auto r = std::from_chars(q, line_end, idx);
        if (r.ec != std::errc() || idx == 0)
          throw input_error(name, line, "bad face: expected vertex numbers like \"f 1 2 3\" or \"f 1/1/1 ...\"");
        q = r.ptr;
        while (q < line_end && !is_space(*q)) ++q;  // skip /vt/vn
        const long n = static_cast<long>(verts.size());
        const long g = idx > 0 ? idx - 1 : n + idx;
        if (g < 0 || g >= n)
          throw input_error(name, line, "face refers to vertex " + std::to_string(idx) + " but only " +
                                            std::to_string(n) + " vertices are defined before it");
        face.push_back(static_cast<int>(g));
      }
      if (face.size() < 3) throw input_error(name, line, "face has fewer than 3 vertices");
      RawObject& o = raw.back();
      o.verts.insert(o.verts.end(), face.begin(), face.end());
      o.offsets.push_back(static_cast<int>(o.verts.size()));
      o.lines.push_back(line);
      if (std::find(o.materials.begin(), o.materials.end(), current_material) == o.materials.end())
        o.materials.push_back(current_material);
    } else if (key == "o") {
      start_object(rest(), true);
    } else if (key == "g") {
      start_object(rest(), false);
    } else if (key == "usemtl") {
      current_material = rest();
    } else if (!ignored_obj_statement(key)) {
      throw input_error(name, line, "unknown OBJ statement " + excerpt(key) + " (not a Wavefront OBJ line)");
    }
    // vt, vn, vp, s, mtllib, l, p, curves: not geometry we use.
  }
}

/// One MeshObject per object with faces: the vertices it uses, in file order, numbered as in the file.
void split_objects(std::vector<Vec3>& verts, std::vector<RawObject>& raw, Mesh& mesh) {
  // Per object: the vertices it uses, in file order.
  const size_t nonempty = static_cast<size_t>(std::count_if(raw.begin(), raw.end(), [](const RawObject& r) { return r.offsets.size() > 1; }));
  std::vector<int> local(verts.size(), -1);
  int unnamed = 0;
  for (RawObject& r : raw) {
    if (r.offsets.size() <= 1) continue;
    MeshObject o;
    o.name = r.name.empty() ? (unnamed++ == 0 ? std::string("unnamed") : "unnamed" + std::to_string(unnamed))
                            : r.name;
    for (const std::string& m : r.materials)  // assimp's exporter names "no material" so
      if (!m.empty() && m != AI_DEFAULT_MATERIAL_NAME) o.materials.push_back(m);
    o.face_offsets = std::move(r.offsets);
    o.face_line = std::move(r.lines);
    std::vector<int> used;
    for (int g : r.verts)
      if (local[static_cast<size_t>(g)] < 0) {
        local[static_cast<size_t>(g)] = 0;
        used.push_back(g);
      }
    if (nonempty == 1 && used.size() == verts.size()) {  // the usual terrain file: keep as is
      o.vertices = std::move(verts);
      o.vertex_number.resize(used.size());
      std::iota(o.vertex_number.begin(), o.vertex_number.end(), 1);
      o.face_vertices = std::move(r.verts);
    } else {
      std::sort(used.begin(), used.end());
      o.vertices.reserve(used.size());
      o.vertex_number.reserve(used.size());
      for (size_t i = 0; i < used.size(); ++i) {
        local[static_cast<size_t>(used[i])] = static_cast<int>(i);
        o.vertices.push_back(verts[static_cast<size_t>(used[i])]);
        o.vertex_number.push_back(used[i] + 1);
      }
      o.face_vertices.resize(r.verts.size());
      for (size_t k = 0; k < r.verts.size(); ++k) o.face_vertices[k] = local[static_cast<size_t>(r.verts[k])];
    }
    for (int g : used) local[static_cast<size_t>(g)] = -1;
    mesh.objects.push_back(std::move(o));
  }
}

}  // namespace

Mesh parse_obj(std::string_view text, const std::string& name, bool y_up) {
  check_no_nul(text, name);
  Mesh mesh;
  mesh.source = name;
  mesh.y_up = y_up;
  mesh.relative_precision = std::numeric_limits<double>::epsilon();
  mesh.header_grid = header_grid_of(text, name);

  ObjStatements st;
  reserve_for(text, st);
  read_statements(text, name, st);
  mesh.vertex_line = std::move(st.vertex_line);
  std::vector<Vec3>& verts = st.verts;
  if (float_written(verts)) {
    for (Vec3& v : verts) v = v.cast<float>().cast<double>();
    mesh.relative_precision = std::numeric_limits<float>::epsilon();
  }
  for (size_t i = 0; i < verts.size(); ++i) verts[i] = from_file(verts[i], y_up);
  split_objects(verts, st.raw, mesh);
  return mesh;
}

namespace {

/// Parses exactly three numbers and nothing else (the fast path's "v x y z"); false otherwise.
bool three_numbers(const char* q, const char* end, double c[3]) {
  for (int k = 0; k < 3; ++k) {
    while (q < end && is_space(*q)) ++q;
    if (q < end && *q == '+') ++q;
    const auto r = std::from_chars(q, end, c[k]);
    if (r.ec != std::errc() || !std::isfinite(c[k]) || (r.ptr < end && !is_space(*r.ptr))) return false;
    q = r.ptr;
  }
  while (q < end && is_space(*q)) ++q;
  return q == end;
}

/// float_written's judgement, one coordinate at a time: `possible` until a coordinate is neither
/// a float nor a float printed with 9 digits, `rounded` once one is the latter.
struct FloatWritten {
  bool possible = true, rounded = false;
  void see(double d) {
    if (!possible) return;
    const float f = static_cast<float>(d);
    if (static_cast<double>(f) == d) return;
    if (!std::isfinite(f)) {
      possible = false;
      return;
    }
    const double unit = std::pow(10.0, std::floor(std::log10(std::abs(static_cast<double>(f)))) - 8);
    if (std::abs(d - static_cast<double>(f)) > 0.5 * unit * (1 + 1e-9)) possible = false;
    else rounded = true;
  }
  bool value() const { return possible && rounded; }
};

}  // namespace

std::optional<CanonicalObt> read_canonical_obt(const std::string& path, const MeshReadOptions& opt, std::string* why_not) {
  long long line = 0;  // of the line being read, for the reason
  auto decline = [&](const std::string& why) -> std::optional<CanonicalObt> {
    if (why_not) *why_not = line > 0 ? "line " + std::to_string(line) + ": " + why : why;
    return std::nullopt;
  };
  // Standard input can be read once only: a declined stream would leave the general path an empty
  // one. Pipes take the general path.
  if (path == "-") return decline("standard input (read once only)");
  if (opt.y_up) return decline("--y-up");
  if (struct stat st {}; ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return decline("a directory");
  const std::string ext = !opt.format_hint.empty() ? lower(opt.format_hint) : extension_of(path);
  if (!(opt.reader == MeshReaderKind::Native || (opt.reader == MeshReaderKind::Auto && ext == "obj")))
    return decline("not read by the native OBJ reader");
  FileView view(path);
  const std::string_view text = view.text();
  const std::string& name = path;
  CanonicalObt out;
  {
    std::optional<GridSidecar> h = header_grid_of(text, name);
    if (!h) return decline("no dda-grid header");
    out.header = *h;
  }
  const ObtGrid& g = out.header.grid;
  if (g.first_top_vertex != 0 || g.start_fid != 0 || !grid_size_problem(g).empty())
    return decline("the dda-grid header has first_top_vertex or start_fid not 0, or an unusable size");
  const long long nv = g.vertex_count(), ntri = g.triangle_count();
  const int R = g.nrows, C = g.ncols;
  out.z.resize(static_cast<size_t>(nv));
  // The lines in asc2obj's order (docs/obt-obj-format.md "OBJ layout"): comments, the object,
  // the top vertices and base corners, the triangles, walls and base; comments after.
  enum Phase { kHead, kVertices, kFaces, kTail } phase = kHead;
  long long k = 0;  // vertices or faces read in this phase
  const double corners[4][2] = {{g.x0, g.y0}, {g.x1(), g.y0}, {g.x1(), g.y1()}, {g.x0, g.y1()}};
  FloatWritten fw;
  std::vector<long long> want;  // the expected 1-based indices of the current face
  auto expected_face = [&](long long f) {
    want.clear();
    const long long b00 = nv + 1, b10 = nv + 2, b11 = nv + 3, b01 = nv + 4;  // 1-based
    auto top = [&](long long c, long long r) { return c * (R + 1) + r + 1; };
    if (f < ntri) {
      const long long cell = f / 2, c = cell / R, r = cell % R;
      if (f % 2 == 0) want = {top(c, r), top(c + 1, r), top(c + 1, r + 1)};
      else want = {top(c, r), top(c + 1, r + 1), top(c, r + 1)};
      return;
    }
    switch (f - ntri) {
      case 0: want = {b00, b10}; for (long long c = C; c >= 0; --c) want.push_back(top(c, 0)); break;
      case 1: want = {b10, b11}; for (long long r = R; r >= 0; --r) want.push_back(top(C, r)); break;
      case 2: want = {b11, b01}; for (long long c = 0; c <= C; ++c) want.push_back(top(c, R)); break;
      case 3: want = {b01, b00}; for (long long r = 0; r <= R; ++r) want.push_back(top(0, r)); break;
      default: want = {b00, b01, b11, b10}; break;
    }
  };
  const char* p = text.data();
  const char* const end = p + text.size();
  while (p < end) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    if (!eol) eol = end;
    const char* q = p;
    const char* const line_end = eol;
    p = eol + 1;
    ++line;
    view.drop_before(p);
    if (std::memchr(q, '\0', static_cast<size_t>(line_end - q))) return decline("a NUL byte");
    while (q < line_end && is_space(*q)) ++q;
    if (q >= line_end || *q == '#') continue;
    if (line_end - q < 2 || !is_space(q[1])) return decline("not a one-letter statement (v, f, o)");
    const char key = *q;
    q += 2;
    if (phase == kHead) {
      if (key != 'o') return decline("expected the object line 'o NAME' after the header");
      while (q < line_end && is_space(*q)) ++q;
      const char* b = line_end;
      while (b > q && is_space(b[-1])) --b;
      out.object_name.assign(q, static_cast<size_t>(b - q));
      if (out.object_name.empty()) return decline("an object without a name");
      phase = kVertices;
    } else if (phase == kVertices) {
      double c[3];
      if (key != 'v' || !three_numbers(q, line_end, c))
        return decline("expected vertex " + std::to_string(k + 1) + " as 'v x y z' (three numbers)");
      for (double x : c) fw.see(x);
      if (k < nv) {
        const long long col = k / (R + 1), row = k % (R + 1);
        if (c[0] != g.vertex_x(static_cast<int>(col)) || c[1] != g.vertex_y(static_cast<int>(row)))
          return decline("top vertex " + std::to_string(k + 1) + " is not on its grid node");
        out.z[static_cast<size_t>(k)] = c[2];
      } else if (c[0] != corners[k - nv][0] || c[1] != corners[k - nv][1] || c[2] != out.header.base_z) {
        return decline("base corner " + std::to_string(k - nv + 1) + " is not at the grid's corner and base_z");
      }
      if (++k == nv + 4) phase = kFaces, k = 0;
    } else if (phase == kFaces) {
      if (key != 'f') return decline("expected face " + std::to_string(k + 1) + " ('f'), after " + std::to_string(nv + 4) + " vertices");
      expected_face(k);
      for (long long w : want) {
        while (q < line_end && is_space(*q)) ++q;
        long long idx = 0;
        const auto r = std::from_chars(q, line_end, idx);
        if (r.ec != std::errc() || idx != w || (r.ptr < line_end && !is_space(*r.ptr)))
          return decline("face " + std::to_string(k + 1) + " has other vertex numbers than asc2obj's layout");
        q = r.ptr;
      }
      while (q < line_end && is_space(*q)) ++q;
      if (q != line_end) return decline("face " + std::to_string(k + 1) + " has more vertices than asc2obj's layout");
      if (++k == ntri + 5) phase = kTail;
    } else {
      return decline("a statement after the terrain's last face");  // another object: the general reader
    }
  }
  line = 0;
  if (phase != kTail) return decline("the file ends before the terrain's last face");
  if (fw.value()) return decline("float-written coordinates (rounded to float by the general reader)");
  if (!(out.header.base_z < *std::min_element(out.z.begin(), out.z.end())))
    return decline("base_z is not below every top vertex");
  return out;
}

namespace {

void collect_node(const aiScene* s, const aiNode* node, const aiMatrix4x4& parent, Mesh& mesh, bool y_up) {
  const aiMatrix4x4 t = parent * node->mTransformation;
  if (node->mNumMeshes > 0) {
    MeshObject o;
    o.name = node->mName.length > 0 ? node->mName.C_Str() : "unnamed";
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      const aiMesh* m = s->mMeshes[node->mMeshes[k]];
      if (k == 0 && node->mNumMeshes == 1 && node == s->mRootNode && m->mName.length > 0) o.name = m->mName.C_Str();
      if (m->mMaterialIndex < s->mNumMaterials) {
        aiString mn;
        s->mMaterials[m->mMaterialIndex]->Get(AI_MATKEY_NAME, mn);
        const std::string n = mn.C_Str();
        if (!n.empty() && n != AI_DEFAULT_MATERIAL_NAME &&
            std::find(o.materials.begin(), o.materials.end(), n) == o.materials.end())
          o.materials.push_back(n);
      }
      const int base = static_cast<int>(o.vertices.size());
      for (unsigned i = 0; i < m->mNumVertices; ++i) {
        const aiVector3D v = t * m->mVertices[i];
        o.vertices.push_back(from_file(Vec3(v.x, v.y, v.z), y_up));
        o.vertex_number.push_back(0);
      }
      for (unsigned f = 0; f < m->mNumFaces; ++f) {
        const aiFace& face = m->mFaces[f];
        if (face.mNumIndices < 3) continue;  // points and lines
        for (unsigned i = 0; i < face.mNumIndices; ++i)
          o.face_vertices.push_back(base + static_cast<int>(face.mIndices[i]));
        o.face_offsets.push_back(static_cast<int>(o.face_vertices.size()));
        o.face_line.push_back(0);
      }
    }
    if (o.face_count() > 0) mesh.objects.push_back(std::move(o));
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect_node(s, node->mChildren[c], t, mesh, y_up);
}

Mesh from_assimp_scene(const aiScene* s, const std::string& name, bool y_up) {
  Mesh mesh;
  mesh.source = name;
  mesh.y_up = y_up;
  mesh.relative_precision = std::numeric_limits<float>::epsilon();
  if (s->mRootNode) collect_node(s, s->mRootNode, aiMatrix4x4(), mesh, y_up);
  return mesh;
}

constexpr unsigned kImportFlags = 0;  // no post-processing: we weld and check ourselves

}  // namespace

Mesh import_with_assimp(const std::string& data, const std::string& name, const std::string& hint, bool y_up) {
  Assimp::Importer imp;
  const aiScene* s = imp.ReadFileFromMemory(data.data(), data.size(), kImportFlags, hint.c_str());
  if (!s) throw InputError(name + ": cannot read mesh (assimp: " + imp.GetErrorString() + ")");
  Mesh mesh = from_assimp_scene(s, name, y_up);
  if (lower(hint) == "obj") mesh.header_grid = header_grid_of(data, name);
  return mesh;
}

Mesh read_mesh(const std::string& path, const MeshReadOptions& opt) {
  const bool is_stdin = path == "-";
  const std::string name = is_stdin ? "<stdin>" : path;
  if (struct stat st {}; !is_stdin && ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw InputError(path + ": is a directory, not a mesh file");
  std::string ext = !opt.format_hint.empty() ? lower(opt.format_hint) : (is_stdin ? "obj" : extension_of(path));
  const bool native = opt.reader == MeshReaderKind::Native ||
                      (opt.reader == MeshReaderKind::Auto && ext == "obj");
  if (native) {
    const FileView view(path);
    return parse_obj(view.text(), name, opt.y_up);
  }
  if (is_stdin) return import_with_assimp(read_all(path), name, ext, opt.y_up);
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw InputError(path + ": cannot open file for reading");
  }
  Assimp::Importer imp;
  const aiScene* s = imp.ReadFile(path, kImportFlags);
  if (!s) throw InputError(path + ": cannot read mesh (assimp: " + imp.GetErrorString() + ")");
  Mesh mesh = from_assimp_scene(s, name, opt.y_up);
  if (ext == "obj") {
    // Only the leading comment block matters for the dda- header.
    std::ifstream in(path, std::ios::binary);
    std::string head, l;
    while (std::getline(in, l)) {
      head += l;
      head += '\n';
      size_t i = 0;
      while (i < l.size() && is_space(l[i])) ++i;
      if (i < l.size() && l[i] != '#') break;
    }
    mesh.header_grid = header_grid_of(head, name);
  }
  return mesh;
}

}  // namespace dda
