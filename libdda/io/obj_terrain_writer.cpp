#include "io/obj_terrain_writer.h"

#include <charconv>
#include <cstring>
#include <vector>

namespace dda {

namespace {

/// Appends to a fixed buffer and hands full chunks to the stream: as fast as one big buffer,
/// without holding the whole file (hundreds of MB for a 2000 x 2000 DEM) in memory.
class ChunkWriter {
 public:
  explicit ChunkWriter(std::ostream& out) : out_(out), buf_(kSize) {}
  ~ChunkWriter() { flush(); }
  void reserve(size_t n) {
    if (len_ + n > buf_.size()) flush();
  }
  void put(char c) { buf_[len_++] = c; }
  void put(const char* s, size_t n) {
    reserve(n);
    std::memcpy(buf_.data() + len_, s, n);
    len_ += n;
  }
  void put(const std::string& s) { put(s.data(), s.size()); }
  void put(const char* s) { put(s, std::strlen(s)); }
  void number(double v) {  // shortest round-trip; "-0" printed as "0"
    if (v == 0) v = 0;
    auto r = std::to_chars(buf_.data() + len_, buf_.data() + buf_.size(), v);
    len_ = static_cast<size_t>(r.ptr - buf_.data());
  }
  void number(long long v) {
    auto r = std::to_chars(buf_.data() + len_, buf_.data() + buf_.size(), v);
    len_ = static_cast<size_t>(r.ptr - buf_.data());
  }
  void flush() {
    if (len_) out_.write(buf_.data(), static_cast<std::streamsize>(len_));
    len_ = 0;
  }

 private:
  static constexpr size_t kSize = 1 << 22;
  std::ostream& out_;
  std::vector<char> buf_;
  size_t len_ = 0;
};

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

void write_obt_obj(const Terrain& t, const GeoReference& geo, std::ostream& out, const std::string& source) {
  const ObtGrid& g = t.grid;
  const Polyhedron& p = t.shape;
  ChunkWriter w(out);
  w.put("# landslide-dda ordered blocky topography (OBT), docs/obt-obj-format.md\n");
  if (!source.empty()) w.put("# source: " + one_line(source) + "\n");
  w.put("# vertices: " + std::to_string(g.vertex_count()) + " top (column by column along y, OBT row 0 = south) + 4 base corners\n");
  w.put("# faces: " + std::to_string(g.triangle_count()) + " top triangles (2 per cell, along y) + 4 side walls + base\n");
  w.put("# model coordinates = map - dda-origin; grid: x0 y0 cell_size ncols nrows first_top_vertex start_fid base_z (0-based ids)\n");
  w.reserve(256);
  w.put("# dda-grid ");
  w.number(g.x0);
  w.put(' ');
  w.number(g.y0);
  w.put(' ');
  w.number(g.cell_size);
  w.put(' ');
  w.number(static_cast<long long>(g.ncols));
  w.put(' ');
  w.number(static_cast<long long>(g.nrows));
  w.put(' ');
  w.number(static_cast<long long>(g.first_top_vertex));
  w.put(' ');
  w.number(static_cast<long long>(g.start_fid));
  w.put(' ');
  w.number(t.base_z);
  w.put("\n# dda-origin ");
  w.reserve(256);
  w.number(geo.origin.x());
  w.put(' ');
  w.number(geo.origin.y());
  w.put(' ');
  w.number(geo.origin.z());
  w.put('\n');
  w.put(geo.crs_wkt.empty() ? std::string("# dda-crs\n") : "# dda-crs " + one_line(geo.crs_wkt) + "\n");
  w.put("o " + (t.name.empty() ? std::string("terrain") : t.name) + "\n");
  for (const Vec3& v : p.vertices) {
    w.reserve(100);
    w.put("v ", 2);
    w.number(v.x());
    w.put(' ');
    w.number(v.y());
    w.put(' ');
    w.number(v.z());
    w.put('\n');
  }
  for (const auto& f : p.faces) {
    w.reserve(2);
    w.put('f');
    for (int i : f) {
      w.reserve(24);
      w.put(' ');
      w.number(static_cast<long long>(i) + 1);
    }
    w.put('\n');
  }
  w.flush();
}

}  // namespace dda
