// The peak maps and the per-instant sample in pages held as blocks reach them
// (peaks/peak_accumulator.h PixelPages): a pixel never reached has the defaults, the reached ones
// come out by increasing index, and a big DEM costs the pages the blocks reach, not its pixels.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "peaks/peak_accumulator.h"

using namespace dda;

namespace {

Terrain flat_terrain(int ncols, int nrows, double cell) {
  Terrain t;
  t.grid.ncols = ncols;
  t.grid.nrows = nrows;
  t.grid.cell_size = cell;
  t.z.assign(static_cast<size_t>(t.grid.vertex_count()), 100.0);
  t.base_z = 0;
  return t;
}

Polyhedron cube(const Vec3& lo, double h) {
  Polyhedron p;
  for (int k = 0; k < 8; ++k)
    p.vertices.push_back(lo + h * Vec3((k & 1) ^ ((k >> 1) & 1), (k >> 1) & 1, (k >> 2) & 1));
  p.faces = {{3, 2, 1, 0}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  return p;
}

}  // namespace

TEST_CASE("peak pages: unheld pixels keep the defaults, reached pixels come by increasing index, bad pages refused",
          "[peaks]") {
  PeakGrid g;
  g.ncols = 1000;
  g.nrows = 3;
  g.cell = 1;
  PeakMaps m(g);
  CHECK(m.pages.held_of.size() == (g.size() + PixelPages::kPage - 1) / PixelPages::kPage);
  CHECK(m.thickness.empty());  // nothing held before a block comes
  const std::vector<size_t> pixels{2999, 5, 700, 6};  // touched out of order, over 3 pages
  for (size_t i : pixels) {
    const size_t s = m.slot(i);
    CHECK(std::isnan(m.speed[s]));  // a new page's defaults
    CHECK(m.thickness[s] == 0);
    m.speed[s] = static_cast<double>(i);
    m.reach[s] = 1;
  }
  CHECK(m.pages.grid_page.size() == 3);
  CHECK(m.pages.find(300) == PixelPages::npos);
  CHECK(m.pages.find(7) != PixelPages::npos);
  CHECK(m.reach[m.pages.find(7)] == 0);
  std::vector<size_t> seen;
  m.for_each_reached([&](size_t i, size_t s) {
    CHECK(m.speed[s] == static_cast<double>(i));
    seen.push_back(i);
  });
  CHECK(seen == std::vector<size_t>{5, 6, 700, 2999});

  PixelPages p = m.pages;
  CHECK(p.rebuild(g.size()));
  CHECK(p.held_of == m.pages.held_of);
  p.grid_page.push_back(p.grid_page[0]);  // listed twice
  CHECK_FALSE(p.rebuild(g.size()));
  p.grid_page.back() = static_cast<int>(m.pages.held_of.size());  // past the grid
  CHECK_FALSE(p.rebuild(g.size()));
}

TEST_CASE("peak pages: a 4 m cube on 2,000 x 1,200 cells of 10 m (split 10, 2.4e8 pixels) holds under 2 MiB of peaks",
          "[peaks]") {
  const Terrain t = flat_terrain(2000, 1200, 10);
  Polyhedron c = cube(Vec3(10000.5, 6000.5, 100), 4);
  const int split = default_raster_split(t.grid.cell_size, {&c.vertices});
  CHECK(split == 10);
  PeakMaps m(peak_grid(t.grid, split));
  CHECK(m.grid.size() > 240000000);  // 1.8e10 bytes as dense doubles and scratch
  InstantSample s(m.grid.size());
  BlockInstant b{&c.vertices, &c.faces, Vec3(10002.5, 6002.5, 102), Vec3(1, 0, 0), Vec3::Zero(), 2500};
  for (int step = 0; step < 20; ++step) {  // sliding 1 m per state
    for (Vec3& v : c.vertices) v.x() += 1;
    b.centroid.x() += 1;
    s.clear();
    sample_lines({b}, t, m.grid, kPeakSamples, s);
    REQUIRE(!s.touched.empty());
    add_lines(m, s, step);
    add_vertices(m, {b}, step);
  }
  size_t reached = 0;
  double thickness = 0;
  m.for_each_reached([&](size_t, size_t k) {
    ++reached;
    thickness = std::max(thickness, m.thickness[k]);
  });
  CHECK(reached >= 23 * 4);  // 23 m x 4 m of 1 m pixels
  CHECK(thickness == Approx(4));
  INFO("maps " << m.bytes() << " B, scratch " << s.bytes() << " B");
  CHECK(m.bytes() + s.bytes() < (size_t{2} << 20) + m.pages.bytes() + s.pages.bytes());
  CHECK(m.pages.bytes() + s.pages.bytes() < (size_t{8} << 20));  // 4 bytes per 256 pixels, twice
}
