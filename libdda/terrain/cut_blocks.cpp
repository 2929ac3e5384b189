#include "terrain/cut_blocks.h"

#include <algorithm>
#include <cmath>

#include "terrain/obt_block.h"
#include "util/error.h"

namespace dda {
namespace {

bool inside_polygon(const std::vector<Vec3>& poly, double x, double y) {  // even-odd rule
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec3 &a = poly[i], &b = poly[j];
    if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) in = !in;
  }
  return in;
}

// A column block of one cell between two surfaces given at the cell's corners
// (order v00, v10, v11, v01). Top and bottom use the OBT's diagonal (v00-v11); a coplanar pair
// of triangles is merged into one quad so that the block has no flat edges.
Polyhedron cell_block(const ObtGrid& g, int c, int r, const double lo[4], const double hi[4]) {
  const double xs[4] = {g.vertex_x(c), g.vertex_x(c + 1), g.vertex_x(c + 1), g.vertex_x(c)};
  const double ys[4] = {g.vertex_y(r), g.vertex_y(r), g.vertex_y(r + 1), g.vertex_y(r + 1)};
  Polyhedron p;
  for (int k = 0; k < 4; ++k) p.vertices.emplace_back(xs[k], ys[k], lo[k]);
  for (int k = 0; k < 4; ++k) p.vertices.emplace_back(xs[k], ys[k], hi[k]);
  auto coplanar = [&](int a, int b, int cc, int d) {
    const Vec3 n = (p.vertices[b] - p.vertices[a]).cross(p.vertices[cc] - p.vertices[a]);
    return std::abs(n.normalized().dot(p.vertices[d] - p.vertices[a])) < 1e-9 * g.cell_size;
  };
  if (coplanar(0, 1, 2, 3)) p.faces.push_back({0, 3, 2, 1});
  else { p.faces.push_back({0, 2, 1}); p.faces.push_back({0, 3, 2}); }  // bottom, outward -z
  if (coplanar(4, 5, 6, 7)) p.faces.push_back({4, 5, 6, 7});
  else { p.faces.push_back({4, 5, 6}); p.faces.push_back({4, 6, 7}); }  // top, outward +z
  p.faces.push_back({0, 1, 5, 4});  // south
  p.faces.push_back({1, 2, 6, 5});  // east
  p.faces.push_back({2, 3, 7, 6});  // north
  p.faces.push_back({3, 0, 4, 7});  // west
  return p;
}

}  // namespace

CutBlocksReport cut_landslide_blocks(Scene& scene, const CutBlocksOptions& o) {
  if (!scene.terrain) throw InputError("cutblocks: the scene has no terrain (OBT) to cut blocks from");
  if (!(o.depth > 0)) throw InputError("cutblocks: --depth must be positive");
  if (!(o.rim_fraction > 0 && o.rim_fraction <= 1)) throw InputError("cutblocks: --rim-fraction must be in (0, 1]");
  if (o.layers < 1) throw InputError("cutblocks: --layers must be at least 1");
  if (o.material < 0 || o.material >= static_cast<int>(scene.materials.size()))
    throw InputError("cutblocks: the block material does not exist in the scene");
  Terrain& t = *scene.terrain;
  const ObtGrid& g = t.grid;

  // 1. Source cells.
  std::vector<char> cut(static_cast<size_t>(g.ncols) * g.nrows, 0);
  double cx0 = 1e300, cy0 = 1e300, cx1 = -1e300, cy1 = -1e300;  // extent of the cut cells
  CutBlocksReport rep;
  for (int c = 0; c < g.ncols; ++c)
    for (int r = 0; r < g.nrows; ++r) {
      const double x = g.vertex_x(c) + 0.5 * g.cell_size, y = g.vertex_y(r) + 0.5 * g.cell_size;
      const bool in = o.polygon.empty() ? (x >= o.xmin && x <= o.xmax && y >= o.ymin && y <= o.ymax)
                                        : inside_polygon(o.polygon, x, y);
      if (!in) continue;
      cut[static_cast<size_t>(c) * g.nrows + r] = 1;
      ++rep.cells;
      cx0 = std::min(cx0, g.vertex_x(c)); cx1 = std::max(cx1, g.vertex_x(c + 1));
      cy0 = std::min(cy0, g.vertex_y(r)); cy1 = std::max(cy1, g.vertex_y(r + 1));
    }
  if (rep.cells == 0) throw InputError("cutblocks: the source area selects no OBT cell (check it is in model coordinates and inside the terrain)");

  // 2. Slip surface at every vertex of a cut cell: a bowl over the cut extent.
  const double mx = 0.5 * (cx0 + cx1), my = 0.5 * (cy0 + cy1);
  const double ax = std::max(0.5 * (cx1 - cx0), g.cell_size), ay = std::max(0.5 * (cy1 - cy0), g.cell_size);
  std::vector<double> slip = t.z;  // vertices not under the source keep their elevation
  std::vector<double> top = t.z;
  std::vector<char> done(t.z.size(), 0);  // vertex already lowered (or raised, on top)
  for (int c = 0; c < g.ncols; ++c)
    for (int r = 0; r < g.nrows; ++r) {
      if (!cut[static_cast<size_t>(c) * g.nrows + r]) continue;
      for (int dc = 0; dc <= 1; ++dc)
        for (int dr = 0; dr <= 1; ++dr) {
          const size_t v = static_cast<size_t>(g.vertex_id(c + dc, r + dr));
          if (done[v]) continue;
          const double ux = (g.vertex_x(c + dc) - mx) / ax, uy = (g.vertex_y(r + dr) - my) / ay;
          const double q = std::min(1.0, ux * ux + uy * uy);
          const double d = o.depth * (o.rim_fraction + (1 - o.rim_fraction) * (1 - q));
          if (o.on_top) top[v] = t.z[v] + d;
          else slip[v] = t.z[v] - d;
          done[v] = 1;
          if (!o.on_top && slip[v] <= t.base_z)
            throw InputError("cutblocks: the slip surface reaches the terrain base at vertex " + std::to_string(v) +
                             "; give asc2obj a larger --base-depth or cut less deep");
        }
    }

  // 3. Columns of blocks between the slip surface and the original terrain.
  for (int c = 0; c < g.ncols; ++c)
    for (int r = 0; r < g.nrows; ++r) {
      if (!cut[static_cast<size_t>(c) * g.nrows + r]) continue;
      const int ids[4] = {g.vertex_id(c, r), g.vertex_id(c + 1, r), g.vertex_id(c + 1, r + 1), g.vertex_id(c, r + 1)};
      // Layer boundary L (0 = slip surface / terrain, layers = top) at the four corners. The
      // boundaries between layers are made planar (the twist removed: the least-squares plane of
      // the corners): two triangles folded along the diagonal would interlock when a layer slides
      // on the one below (a ridge sliding under a flat face with no vertex inside it has only
      // flickering edge-edge contacts; it sank 0.26 m into the upper block on paper-complex). The
      // base keeps the fold (it fits the terrain triangles under it), and so does the top (a free
      // surface; dug-out columns keep the ground surface, so their volume is what was removed).
      auto boundary = [&](int L, double h[4]) {
        for (int k = 0; k < 4; ++k) {
          const double zs = slip[static_cast<size_t>(ids[k])], zt = top[static_cast<size_t>(ids[k])];
          h[k] = zs + (zt - zs) * L / o.layers;
        }
        if (L == 0 || L == o.layers) return;
        const double twist = 0.25 * (h[0] - h[1] + h[2] - h[3]);
        h[0] -= twist;
        h[1] += twist;
        h[2] -= twist;
        h[3] += twist;
      };
      for (int L = 0; L < o.layers; ++L) {
        double lo[4], hi[4];
        boundary(L, lo);
        boundary(L + 1, hi);
        Block b;
        b.name = o.name_prefix + "_c" + std::to_string(c) + "_r" + std::to_string(r) +
                 (o.layers > 1 ? "_l" + std::to_string(L) : "");
        b.material = o.material;
        b.shape = cell_block(g, c, r, lo, hi);
        rep.volume += mass_properties(b.shape).volume;
        scene.blocks.push_back(std::move(b));
        ++rep.blocks;
      }
    }

  // 4. The scar: lower the terrain under the source and rebuild its polyhedron.
  if (!o.on_top) {
    t.z = std::move(slip);
    t.shape = build_obt_polyhedron(g, t.z, t.base_z);
  }
  return rep;
}

}  // namespace dda
