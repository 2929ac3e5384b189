#include "io/obj_terrain_writer.h"

#include <charconv>
#include <cmath>
#include <stdexcept>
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
  /// Shortest round-trip decimal in fixed notation (never an exponent); "-0" printed as "0".
  void number(double v) {
    reserve(400);
    if (v == 0) v = 0;
    auto r = std::to_chars(buf_.data() + len_, buf_.data() + buf_.size(), v, std::chars_format::fixed);
    len_ = static_cast<size_t>(r.ptr - buf_.data());
  }
  void integer(long long v) {
    auto r = std::to_chars(buf_.data() + len_, buf_.data() + buf_.size(), v);
    len_ = static_cast<size_t>(r.ptr - buf_.data());
  }
  /// An elevation on the 0.1 mm lattice (terrain/obt_from_dem.h): k / 10^4 printed as a fixed
  /// decimal with at most 4 fraction digits, which is its shortest round-trip form. Off-lattice
  /// values fall back to number().
  void elevation(double v) {
    const double scaled = v * 10000.0;
    if (!(std::fabs(scaled) < 9e15)) return number(v);
    const long long k = std::llround(scaled);
    if (static_cast<double>(k) / 10000.0 != v) return number(v);
    reserve(32);
    unsigned long long a = k < 0 ? static_cast<unsigned long long>(-k) : static_cast<unsigned long long>(k);
    if (k < 0) put('-');
    integer(static_cast<long long>(a / 10000));
    unsigned frac = static_cast<unsigned>(a % 10000);
    if (frac) {
      char d[5] = {'.', static_cast<char>('0' + frac / 1000), static_cast<char>('0' + frac / 100 % 10),
                   static_cast<char>('0' + frac / 10 % 10), static_cast<char>('0' + frac % 10)};
      size_t n = 5;
      while (d[n - 1] == '0') --n;
      put(d, n);
    }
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

std::string fixed(double v) {
  if (v == 0) v = 0;
  char buf[400];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed);
  return std::string(buf, r.ptr);
}

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

void write_obt_obj(const Terrain& t, const GeoReference& geo, std::ostream& out, const std::string& source) {
  const ObtGrid& g = t.grid;
  if (g.first_top_vertex != 0 || g.start_fid != 0 || g.ncols < 1 || g.nrows < 1 ||
      t.z.size() != static_cast<size_t>(g.vertex_count()))
    throw std::invalid_argument("write_obt_obj: terrain grid and elevations do not match");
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
  w.integer(g.ncols);
  w.put(' ');
  w.integer(g.nrows);
  w.put(' ');
  w.integer(g.first_top_vertex);
  w.put(' ');
  w.integer(g.start_fid);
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

  // Vertices and faces exactly as build_obt_polyhedron lays them out (model/obt_block.cpp; the
  // tests compare the two), generated from the grid instead of a materialised Polyhedron: 8 M
  // small face vectors for a 2000 x 2000 DEM cost more time than the whole conversion.
  std::vector<std::string> xs(static_cast<size_t>(g.ncols) + 1), ys(static_cast<size_t>(g.nrows) + 1);
  for (int c = 0; c <= g.ncols; ++c) xs[c] = fixed(g.vertex_x(c));
  for (int r = 0; r <= g.nrows; ++r) ys[r] = fixed(g.vertex_y(r));
  for (int c = 0; c <= g.ncols; ++c)
    for (int r = 0; r <= g.nrows; ++r) {
      w.reserve(128);
      w.put("v ", 2);
      w.put(xs[c]);
      w.put(' ');
      w.put(ys[r]);
      w.put(' ');
      w.elevation(t.z[static_cast<size_t>(g.vertex_id(c, r))]);
      w.put('\n');
    }
  const double corners[4][2] = {{g.x0, g.y0}, {g.x1(), g.y0}, {g.x1(), g.y1()}, {g.x0, g.y1()}};
  for (const auto& xy : corners) {
    w.reserve(128);
    w.put("v ", 2);
    w.number(xy[0]);
    w.put(' ');
    w.number(xy[1]);
    w.put(' ');
    w.elevation(t.base_z);
    w.put('\n');
  }
  auto index = [&](long long i) {  // 0-based vertex id -> " " + 1-based OBJ index
    w.reserve(24);
    w.put(' ');
    w.integer(i + 1);
  };
  for (int c = 0; c < g.ncols; ++c)
    for (int r = 0; r < g.nrows; ++r) {
      const int v00 = g.vertex_id(c, r), v10 = g.vertex_id(c + 1, r);
      const int v11 = g.vertex_id(c + 1, r + 1), v01 = g.vertex_id(c, r + 1);
      w.reserve(2);
      w.put('f');
      index(v00), index(v10), index(v11);
      w.reserve(4);
      w.put("\nf", 2);
      index(v00), index(v11), index(v01);
      w.reserve(2);
      w.put('\n');
    }
  const int b00 = static_cast<int>(g.vertex_count()), b10 = b00 + 1, b11 = b00 + 2, b01 = b00 + 3;
  auto face_start = [&](int a, int b) {
    w.reserve(2);
    w.put('f');
    index(a);
    index(b);
  };
  auto face_end = [&] {
    w.reserve(2);
    w.put('\n');
  };
  face_start(b00, b10);  // south, outward -y
  for (int c = g.ncols; c >= 0; --c) index(g.vertex_id(c, 0));
  face_end();
  face_start(b10, b11);  // east, outward +x
  for (int r = g.nrows; r >= 0; --r) index(g.vertex_id(g.ncols, r));
  face_end();
  face_start(b11, b01);  // north, outward +y
  for (int c = 0; c <= g.ncols; ++c) index(g.vertex_id(c, g.nrows));
  face_end();
  face_start(b01, b00);  // west, outward -x
  for (int r = 0; r <= g.nrows; ++r) index(g.vertex_id(0, r));
  face_end();
  face_start(b00, b01);  // base, outward -z
  index(b11);
  index(b10);
  face_end();
  w.flush();
}

}  // namespace dda
