// Obstacles extruded onto the OBT from lines and points (terrain/obstacles.h).
#include "terrain/obstacles.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "util/error.h"

namespace dda {
namespace {

// A vertical prism over the convex footprint `ring` (model xy, counter-clockwise), from z0 to z1.
Polyhedron prism(const std::vector<Vec3>& ring, double z0, double z1) {
  Polyhedron p;
  const int n = static_cast<int>(ring.size());
  for (const Vec3& v : ring) p.vertices.emplace_back(v.x(), v.y(), z0);
  for (const Vec3& v : ring) p.vertices.emplace_back(v.x(), v.y(), z1);
  std::vector<int> bottom, top;
  for (int k = n - 1; k >= 0; --k) bottom.push_back(k);
  for (int k = 0; k < n; ++k) top.push_back(n + k);
  p.faces.push_back(bottom);
  p.faces.push_back(top);
  for (int k = 0; k < n; ++k) {
    const int a = k, b = (k + 1) % n;
    p.faces.push_back({a, b, n + b, n + a});
  }
  return p;
}

// Lowest and highest OBT node elevation under the footprint's bounding box (one cell around it).
std::pair<double, double> ground_range(const Terrain& t, const std::vector<Vec3>& ring, const std::string& what) {
  const ObtGrid& g = t.grid;
  double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
  for (const Vec3& v : ring) {
    x0 = std::min(x0, v.x());
    x1 = std::max(x1, v.x());
    y0 = std::min(y0, v.y());
    y1 = std::max(y1, v.y());
  }
  if (x0 < g.x0 || x1 > g.x1() || y0 < g.y0 || y1 > g.y0 + g.nrows * g.cell_size)
    throw InputError(what + ": its footprint is not inside the terrain");
  const int c0 = std::max(0, static_cast<int>(std::floor((x0 - g.x0) / g.cell_size))),
            c1 = std::min(g.ncols, static_cast<int>(std::ceil((x1 - g.x0) / g.cell_size)));
  const int r0 = std::max(0, static_cast<int>(std::floor((y0 - g.y0) / g.cell_size))),
            r1 = std::min(g.nrows, static_cast<int>(std::ceil((y1 - g.y0) / g.cell_size)));
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (int c = c0; c <= c1; ++c)
    for (int r = r0; r <= r1; ++r) {
      const double z = t.z[static_cast<size_t>(c) * static_cast<size_t>(g.nrows + 1) + static_cast<size_t>(r)];
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  return {lo, hi};
}

}  // namespace

ObstacleReport add_obstacles(Scene& scene, const ObstacleRequest& req) {
  if (!scene.terrain) throw InputError("the scene has no terrain to stand the obstacles on");
  if (!(req.height > 0) || !(req.width > 0) || !(req.depth > 0))
    throw InputError("--height, --width and --depth must be > 0 m");
  if (req.sides < 3 || req.sides > 64) throw InputError("--sides must be in [3, 64]");
  if (req.lines.empty() && req.points.empty()) throw InputError("no lines or points to make obstacles of");
  // Material: of the scene, or defined (replacing one of the same name).
  int material = 0;
  if (!req.material.empty()) {
    material = -1;
    for (size_t m = 0; m < scene.materials.size(); ++m)
      if (scene.materials[m].name == req.material) material = static_cast<int>(m);
    if (req.material_values) {
      Material m = *req.material_values;
      m.name = req.material;
      if (material < 0) {
        scene.materials.push_back(m);
        material = static_cast<int>(scene.materials.size()) - 1;
      } else {
        scene.materials[static_cast<size_t>(material)] = m;
      }
    }
    if (material < 0)
      throw InputError("--material " + req.material + ": not a material of the BLK (define it with --material-values)");
  }
  std::set<std::string> used;
  for (const Block& b : scene.blocks) used.insert(b.name);
  for (const Block& b : scene.obstacles) used.insert(b.name);
  used.insert(scene.terrain->name);
  int next = 1;
  auto name = [&]() {
    std::string n;
    do n = req.name_prefix + "_" + std::to_string(next++);
    while (used.count(n));
    used.insert(n);
    return n;
  };
  const Vec3 o(scene.geo.origin.x(), scene.geo.origin.y(), 0);
  ObstacleReport rep;
  auto add = [&](const std::vector<Vec3>& ring, const std::string& what) {
    const auto [lo, hi] = ground_range(*scene.terrain, ring, what);
    Block b;
    b.name = name();
    b.material = material;
    b.shape = prism(ring, lo - req.depth, hi + req.height);
    if (auto d = find_defect(b.shape)) throw InputError(what + ": not a valid block: " + *d);
    scene.obstacles.push_back(std::move(b));
  };
  const double h = 0.5 * req.width;
  for (size_t l = 0; l < req.lines.size(); ++l)
    for (size_t k = 0; k + 1 < req.lines[l].size(); ++k) {
      const Vec3 a = req.lines[l][k] - o, b = req.lines[l][k + 1] - o;
      const std::string what = "line " + std::to_string(l + 1) + " segment " + std::to_string(k + 1);
      Vec3 d(b.x() - a.x(), b.y() - a.y(), 0);
      const double len = d.norm();
      if (!(len > 1e-9)) continue;  // repeated vertex
      d /= len;
      const Vec3 s(-d.y() * h, d.x() * h, 0);  // to the left of the segment
      add({Vec3(a.x(), a.y(), 0) - s, Vec3(b.x(), b.y(), 0) - s, Vec3(b.x(), b.y(), 0) + s, Vec3(a.x(), a.y(), 0) + s},
          what);
      ++rep.walls;
    }
  const double kPi = 3.14159265358979323846;
  for (size_t k = 0; k < req.points.size(); ++k) {
    const Vec3 c = req.points[k] - o;
    std::vector<Vec3> ring;
    if (req.sides == 4) {
      ring = {Vec3(c.x() - h, c.y() - h, 0), Vec3(c.x() + h, c.y() - h, 0), Vec3(c.x() + h, c.y() + h, 0),
              Vec3(c.x() - h, c.y() + h, 0)};
    } else {
      for (int s = 0; s < req.sides; ++s) {
        const double a = 2 * kPi * s / req.sides;
        ring.emplace_back(c.x() + h * std::cos(a), c.y() + h * std::sin(a), 0);
      }
    }
    add(ring, "point " + std::to_string(k + 1));
    ++rep.piers;
  }
  return rep;
}

}  // namespace dda
