#include "sim/overlap.h"

#include "geom/inside.h"

#include <algorithm>
#include <cmath>

namespace dda {
namespace {

void bbox(const Polyhedron& p, Vec3& lo, Vec3& hi) {
  lo = hi = p.vertices.at(0);
  for (const Vec3& v : p.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
}

Vec3 grid_point(const Terrain& t, int c, int r) {
  const ObtGrid& g = t.grid;
  return Vec3(g.vertex_x(c), g.vertex_y(r), t.z[static_cast<size_t>(c) * (g.nrows + 1) + r]);
}

/// Distance from p (below the surface) to the OBT boundary: top triangles of the cells within
/// `reach` of p, the four side walls and the base.
double depth_in_terrain(const Terrain& t, const Vec3& p, double reach) {
  const ObtGrid& g = t.grid;
  double best = std::min({p.x() - g.x0, g.x1() - p.x(), p.y() - g.y0, g.y1() - p.y(), p.z() - t.base_z});
  best = std::min(best, reach);
  const int c0 = std::max(0, static_cast<int>(std::floor((p.x() - best - g.x0) / g.cell_size)));
  const int c1 = std::min(g.ncols - 1, static_cast<int>(std::floor((p.x() + best - g.x0) / g.cell_size)));
  const int r0 = std::max(0, static_cast<int>(std::floor((p.y() - best - g.y0) / g.cell_size)));
  const int r1 = std::min(g.nrows - 1, static_cast<int>(std::floor((p.y() + best - g.y0) / g.cell_size)));
  for (int c = c0; c <= c1; ++c)
    for (int r = r0; r <= r1; ++r) {
      const Vec3 v00 = grid_point(t, c, r), v10 = grid_point(t, c + 1, r);
      const Vec3 v11 = grid_point(t, c + 1, r + 1), v01 = grid_point(t, c, r + 1);
      best = std::min(best, (closest_on_triangle(p, v00, v10, v11) - p).norm());
      best = std::min(best, (closest_on_triangle(p, v00, v11, v01) - p).norm());
    }
  return best;
}

/// The points of a block that are tested against other bodies: its vertices, and the midpoints of
/// its edges, the centres of its faces and its vertex mean. Vertices alone miss two face-aligned
/// boxes overlapping by a slab (every vertex of each lies on the other's boundary) and exact copies.
std::vector<Vec3> probe_points(const Polyhedron& p) {
  std::vector<Vec3> out = p.vertices;
  Vec3 mean = Vec3::Zero();
  for (const Vec3& v : p.vertices) mean += v;
  out.push_back(mean / static_cast<double>(p.vertices.size()));
  for (const auto& loop : p.faces) {
    Vec3 c = Vec3::Zero();
    for (size_t k = 0; k < loop.size(); ++k) {
      const Vec3& a = p.vertices[static_cast<size_t>(loop[k])];
      c += a;
      const int b = loop[(k + 1) % loop.size()];
      if (loop[k] < b) out.push_back(0.5 * (a + p.vertices[static_cast<size_t>(b)]));  // each edge once
    }
    out.push_back(c / static_cast<double>(loop.size()));
  }
  return out;
}

}  // namespace

bool terrain_height(const Terrain& t, double x, double y, double& z) {
  const ObtGrid& g = t.grid;
  if (x < g.x0 || x > g.x1() || y < g.y0 || y > g.y1()) return false;
  const double fx = (x - g.x0) / g.cell_size, fy = (y - g.y0) / g.cell_size;
  const int c = std::clamp(static_cast<int>(std::floor(fx)), 0, g.ncols - 1);
  const int r = std::clamp(static_cast<int>(std::floor(fy)), 0, g.nrows - 1);
  const double u = fx - c, v = fy - r;
  const double z00 = grid_point(t, c, r).z(), z10 = grid_point(t, c + 1, r).z();
  const double z11 = grid_point(t, c + 1, r + 1).z(), z01 = grid_point(t, c, r + 1).z();
  z = u >= v ? z00 + u * (z10 - z00) + v * (z11 - z10)   // triangle (v00, v10, v11)
             : z00 + v * (z01 - z00) + u * (z11 - z01);  // triangle (v00, v11, v01)
  return true;
}

Overlap deepest_overlap(const Terrain* terrain, const std::vector<Polyhedron>& blocks,
                        const std::vector<std::string>& names, const std::vector<Polyhedron>& obstacles,
                        const std::vector<std::string>& obstacle_names) {
  Overlap o;
  const size_t n = blocks.size(), m = obstacles.size();
  auto note = [&](double d, int i, int j, int k = -1) {
    if (d <= o.depth) return;
    o.depth = d;
    o.block_i = i;
    o.block_j = j;
    o.obstacle = k;
    o.what = j == Overlap::kTerrainIndex    ? "block " + names[i] + " and the terrain"
             : j == Overlap::kObstacleIndex ? "block " + names[i] + " and obstacle " + obstacle_names[k]
                                            : "blocks " + names[i] + " and " + names[j];
  };
  // bodies 0 .. n-1 are the blocks, n .. n+m-1 the obstacles
  std::vector<Vec3> lo(n + m), hi(n + m);
  std::vector<std::vector<Vec3>> probes(n + m);
  auto body = [&](size_t b) -> const Polyhedron& { return b < n ? blocks[b] : obstacles[b - n]; };
  for (size_t b = 0; b < n + m; ++b) {
    bbox(body(b), lo[b], hi[b]);
    probes[b] = probe_points(body(b));
  }
  auto inside = [&](size_t moving, size_t other, int i, int j, int k = -1) {
    for (const Vec3& v : probes[moving]) {
      if ((v.array() < lo[other].array()).any() || (v.array() > hi[other].array()).any()) continue;
      if (winding_number(body(other), v) < 0.5) continue;
      note(distance_to_boundary(body(other), v), i, j, k);
    }
  };
  auto boxes_meet = [&](size_t a, size_t b) {
    return !((lo[a].array() > hi[b].array()).any() || (lo[b].array() > hi[a].array()).any());
  };
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      if (!boxes_meet(i, j)) continue;
      inside(i, j, static_cast<int>(i), static_cast<int>(j));
      inside(j, i, static_cast<int>(i), static_cast<int>(j));
    }
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k < m; ++k) {
      if (!boxes_meet(i, n + k)) continue;
      inside(i, n + k, static_cast<int>(i), Overlap::kObstacleIndex, static_cast<int>(k));
      inside(n + k, i, static_cast<int>(i), Overlap::kObstacleIndex, static_cast<int>(k));
    }
  if (!terrain) return o;
  const Terrain& t = *terrain;
  const ObtGrid& g = t.grid;
  for (size_t i = 0; i < n; ++i) {
    for (const Vec3& v : probes[i]) {
      double zs = 0;
      if (!terrain_height(t, v.x(), v.y(), zs) || v.z() >= zs || v.z() <= t.base_z) continue;
      note(depth_in_terrain(t, v, zs - v.z()), static_cast<int>(i), Overlap::kTerrainIndex);
    }
    // Terrain top vertices inside the block's box.
    const int c0 = std::max(0, static_cast<int>(std::ceil((lo[i].x() - g.x0) / g.cell_size)));
    const int c1 = std::min(g.ncols, static_cast<int>(std::floor((hi[i].x() - g.x0) / g.cell_size)));
    const int r0 = std::max(0, static_cast<int>(std::ceil((lo[i].y() - g.y0) / g.cell_size)));
    const int r1 = std::min(g.nrows, static_cast<int>(std::floor((hi[i].y() - g.y0) / g.cell_size)));
    for (int c = c0; c <= c1; ++c)
      for (int r = r0; r <= r1; ++r) {
        const Vec3 p = grid_point(t, c, r);
        if (p.z() < lo[i].z() || p.z() > hi[i].z() || winding_number(blocks[i], p) < 0.5) continue;
        note(distance_to_boundary(blocks[i], p), static_cast<int>(i), Overlap::kTerrainIndex);
      }
  }
  return o;
}

Overlap deepest_overlap(const Scene& scene) {
  std::vector<Polyhedron> shapes, obstacles;
  std::vector<std::string> names, obstacle_names;
  for (const Block& b : scene.blocks) {
    shapes.push_back(b.shape);
    names.push_back(b.name);
  }
  for (const Block& b : scene.obstacles) {
    obstacles.push_back(b.shape);
    obstacle_names.push_back(b.name);
  }
  return deepest_overlap(scene.terrain ? &*scene.terrain : nullptr, shapes, names, obstacles, obstacle_names);
}

}  // namespace dda
