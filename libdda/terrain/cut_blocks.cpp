#include "terrain/cut_blocks.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "cut/mass_cutter.h"
#include "cut/slip_raster.h"
#include "model/obt_block.h"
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

// Elevation of the OBT surface (its triangles) at model (x, y), clamped into the grid.
double terrain_height(const ObtGrid& g, const std::vector<double>& z, double x, double y) {
  const double fx = std::clamp((x - g.x0) / g.cell_size, 0.0, static_cast<double>(g.ncols));
  const double fy = std::clamp((y - g.y0) / g.cell_size, 0.0, static_cast<double>(g.nrows));
  const int c = std::min(static_cast<int>(fx), g.ncols - 1), r = std::min(static_cast<int>(fy), g.nrows - 1);
  const double u = fx - c, v = fy - r;
  auto Z = [&](int dc, int dr) { return z[static_cast<size_t>(g.vertex_id(c + dc, r + dr))]; };
  if (u >= v) return Z(0, 0) + u * (Z(1, 0) - Z(0, 0)) + v * (Z(1, 1) - Z(1, 0));  // triangle 0
  return Z(0, 0) + u * (Z(1, 1) - Z(0, 1)) + v * (Z(0, 1) - Z(0, 0));             // triangle 1
}

}  // namespace

CutBlocksReport cut_blocks(Scene& scene, const CutRequest& req, const std::string& scene_name) {
  if (req.source_rectangle.has_value() == !req.source_polygon.empty())
    throw InputError("give exactly one of --source or --source-vector");
  if (req.joint_origin && req.options.joint_sets.empty()) throw InputError("--joint-origin: no joint set given");
  CutBlocksOptions opt = req.options;
  const Vec3 o = scene.geo.origin;
  if (req.source_rectangle) {
    const std::array<double, 4>& r = *req.source_rectangle;
    opt.xmin = r[0] - o.x();
    opt.ymin = r[1] - o.y();
    opt.xmax = r[2] - o.x();
    opt.ymax = r[3] - o.y();
  } else {
    opt.polygon.clear();
    for (const Vec3& p : req.source_polygon) opt.polygon.push_back(p - Vec3(o.x(), o.y(), 0));
  }
  if (req.joint_origin) opt.joint_origin = *req.joint_origin - o;
  opt.material = 0;
  if (!req.material.empty()) {
    int found = -1;
    for (size_t k = 0; k < scene.materials.size(); ++k)
      if (scene.materials[k].name == req.material) found = static_cast<int>(k);
    if (req.material_values) {
      Material m = *req.material_values;
      m.name = req.material;
      if (found >= 0) {
        scene.materials[static_cast<size_t>(found)] = m;
      } else {
        scene.materials.push_back(m);
        found = static_cast<int>(scene.materials.size()) - 1;
      }
    }
    if (found < 0)
      throw InputError("--material " + req.material + ": no such material in " + scene_name +
                       " (define it with --material-values)");
    opt.material = found;
  } else if (scene.materials.empty()) {
    throw InputError(scene_name + ": the BLK has no material; give --material NAME --material-values D,E,NU");
  }
  const size_t before = scene.blocks.size();
  CutBlocksReport rep = cut_landslide_blocks(scene, opt);
  for (size_t k = before; k < scene.blocks.size(); ++k) {
    scene.blocks[k].velocity = req.velocity;
    scene.blocks[k].angular_velocity = req.angular_velocity;
  }
  return rep;
}

CutBlocksReport cut_landslide_blocks(Scene& scene, const CutBlocksOptions& o) {
  if (!scene.terrain) throw InputError("cutblocks: the scene has no terrain (OBT) to cut blocks from");
  const bool raster = !o.slip_raster.empty();
  if (raster && o.on_top) throw InputError("cutblocks: --slip-raster cannot be combined with --on-top (a slip surface lies under the ground)");
  if (!raster && !(o.depth > 0)) throw InputError("cutblocks: --depth must be positive");
  if (!raster && !(o.rim_fraction > 0 && o.rim_fraction <= 1)) throw InputError("cutblocks: --rim-fraction must be in (0, 1]");
  if (o.layers < 1) throw InputError("cutblocks: --layers must be at least 1");
  if (o.layers > 1 && !o.joint_sets.empty())
    throw InputError("cutblocks: --layers cannot be combined with joint sets (give a bedding joint set, dip ~ the slope's, instead)");
  if (o.column_cells < -1) throw InputError("cutblocks: --columns must be 0 (none) or a number of cells");
  if (!(o.min_volume >= 0)) throw InputError("cutblocks: --min-volume must not be negative");
  if (o.material < 0 || o.material >= static_cast<int>(scene.materials.size()))
    throw InputError("cutblocks: the block material does not exist in the scene");
  Terrain& t = *scene.terrain;
  const ObtGrid& g = t.grid;
  const int column_cells = o.column_cells >= 0 ? o.column_cells : (o.joint_sets.empty() ? 1 : 0);
  if (o.layers > 1 && column_cells != 1) throw InputError("cutblocks: --layers needs the column grid of one cell (--columns 1)");
  const bool planes = !o.joint_sets.empty() || column_cells != 1 || (raster && o.layers == 1);

  // 1. Source cells.
  std::vector<char> cut(static_cast<size_t>(g.ncols) * g.nrows, 0);
  double cx0 = 1e300, cy0 = 1e300, cx1 = -1e300, cy1 = -1e300;  // extent of the cut cells
  int vc0 = g.ncols, vr0 = g.nrows, vc1 = 0, vr1 = 0;           // their vertex window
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
      vc0 = std::min(vc0, c); vc1 = std::max(vc1, c + 1);
      vr0 = std::min(vr0, r); vr1 = std::max(vr1, r + 1);
    }
  if (rep.cells == 0) throw InputError("cutblocks: the source area selects no OBT cell (check it is in model coordinates and inside the terrain)");
  auto for_cut_vertices = [&](const auto& fn) {  // every vertex of a cut cell, once
    std::vector<char> seen(t.z.size(), 0);
    for (int c = 0; c < g.ncols; ++c)
      for (int r = 0; r < g.nrows; ++r) {
        if (!cut[static_cast<size_t>(c) * g.nrows + r]) continue;
        for (int dc = 0; dc <= 1; ++dc)
          for (int dr = 0; dr <= 1; ++dr) {
            const size_t v = static_cast<size_t>(g.vertex_id(c + dc, r + dr));
            if (seen[v]) continue;
            seen[v] = 1;
            fn(c + dc, r + dr, v);
          }
      }
  };

  // 2. Slip surface at every vertex of a cut cell: a bowl over the cut extent, or the raster.
  std::vector<double> slip = t.z;  // vertices not under the source keep their elevation
  std::vector<double> top = t.z;
  if (raster) {
    const VertexWindow w{vc0, vr0, vc1, vr1};
    const RasterSample rs =
        sample_raster_at_vertices(o.slip_raster, scene.geo.crs_wkt, g, scene.geo.origin, w, o.slip_resampling, &rep.notes);
    const std::vector<double>& zs = rs.z;
    const int ny = vr1 - vr0 + 1;
    for_cut_vertices([&](int c, int r, size_t v) {
      const double z = zs[static_cast<size_t>(c - vc0) * ny + (r - vr0)];
      if (!std::isfinite(z)) {
        char b[400];
        std::snprintf(b, sizeof b,
                      "no value at map x %.3f, y %.3f, a vertex of the OBT under the source; the raster%s covers x %.3f..%.3f, y %.3f..%.3f",
                      scene.geo.origin.x() + g.vertex_x(c), scene.geo.origin.y() + g.vertex_y(r),
                      rs.reprojected ? ", warped to the DEM's CRS," : "", rs.xmin, rs.xmax, rs.ymin, rs.ymax);
        throw InputError(o.slip_raster + ": the slip surface does not cover the source area (" + b + ")");
      }
      const double zm = z - scene.geo.origin.z();
      if (zm > t.z[v] - kThinMass) {
        slip[v] = t.z[v];
        ++rep.zero_thickness_vertices;
      } else {
        slip[v] = zm;
      }
      if (slip[v] <= t.base_z)
        throw InputError(o.slip_raster + ": the slip surface reaches the terrain base at OBT vertex " + std::to_string(v) +
                         "; give asc2obj a larger --base-depth");
    });
    if (o.layers > 1 && rep.zero_thickness_vertices > 0)
      throw InputError(o.slip_raster + ": the slip surface reaches the ground at " + std::to_string(rep.zero_thickness_vertices) +
                       " vertices of the source; --layers needs a thickness everywhere (use joint sets)");
  } else {
    const double mx = 0.5 * (cx0 + cx1), my = 0.5 * (cy0 + cy1);
    const double ax = std::max(0.5 * (cx1 - cx0), g.cell_size), ay = std::max(0.5 * (cy1 - cy0), g.cell_size);
    for_cut_vertices([&](int c, int r, size_t v) {
      const double ux = (g.vertex_x(c) - mx) / ax, uy = (g.vertex_y(r) - my) / ay;
      const double q = std::min(1.0, ux * ux + uy * uy);
      const double d = o.depth * (o.rim_fraction + (1 - o.rim_fraction) * (1 - q));
      if (o.on_top) top[v] = t.z[v] + d;
      else slip[v] = t.z[v] - d;
      if (!o.on_top && slip[v] <= t.base_z)
        throw InputError("cutblocks: the slip surface reaches the terrain base at vertex " + std::to_string(v) +
                         "; give asc2obj a larger --base-depth or cut less deep");
    });
  }

  const auto t_start = std::chrono::steady_clock::now();
  const size_t first_block = scene.blocks.size();
  if (!planes) {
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
    MassSurfaces ms{top, slip, cut};
    rep.mass_volume = mass_volume(g, ms);
  } else {
    // 3'. The mass between the surfaces, cut by the joint planes and the column grid.
    rep.planes = true;
    MassSurfaces ms;
    ms.top = top;
    ms.bottom = o.on_top ? t.z : slip;
    ms.cell_in = cut;
    if (!(mass_volume(g, ms) > 0))
      throw InputError(o.slip_raster + ": the slip surface lies at or above the ground over the whole source area");
    double zlo = 1e300, zhi = -1e300;
    for_cut_vertices([&](int, int, size_t v) {
      zlo = std::min(zlo, ms.bottom[v]);
      zhi = std::max(zhi, ms.top[v]);
    });
    // Joint planes: n . (x - origin) = offset + k spacing.
    Vec3 origin;
    if (o.joint_origin) {
      origin = *o.joint_origin;
    } else {
      const double mx = 0.5 * (cx0 + cx1), my = 0.5 * (cy0 + cy1);
      origin = Vec3(mx, my, terrain_height(g, t.z, mx, my));
    }
    std::mt19937_64 rng(o.joint_seed);
    MassCutOptions mo;
    for (const JointSet& j : o.joint_sets) {
      PlaneFamily f;
      f.n = j.normal();
      f.spacing = j.spacing;
      double off = j.offset;
      if (j.random_offset) off = static_cast<double>(rng() >> 11) * 0x1.0p-53 * j.spacing;
      f.d0 = f.n.dot(origin) + off;
      mo.families.push_back(f);
      rep.families.push_back(f);
      double lo = 1e300, hi = -1e300;  // planes across the mass's bounding box
      for (int cx = 0; cx < 2; ++cx)
        for (int cy = 0; cy < 2; ++cy)
          for (int cz = 0; cz < 2; ++cz) {
            const Vec3 p(cx ? cx1 : cx0, cy ? cy1 : cy0, cz ? zhi : zlo);
            lo = std::min(lo, f.n.dot(p));
            hi = std::max(hi, f.n.dot(p));
          }
      rep.joint_planes += static_cast<int>(std::floor((hi - f.d0) / f.spacing) - std::ceil((lo - f.d0) / f.spacing) + 1);
    }
    mo.column_cells = column_cells;
    mo.min_volume = o.min_volume;
    mo.check = o.check;
    MassCutResult mr = cut_mass(g, ms, mo);
    rep.mass_volume = mr.mass_volume;
    rep.slivers_merged = mr.slivers_merged;
    rep.isolated_slivers = mr.isolated_slivers;
    rep.invalid_merged = mr.invalid_merged;
    rep.full_check = mr.full_check;
    rep.pinched_blocks = static_cast<int>(std::count(mr.pinched.begin(), mr.pinched.end(), 1));
    rep.seconds_split = mr.seconds_split;
    rep.seconds_assemble = mr.seconds_assemble;
    rep.seconds_validate = mr.seconds_validate;
    rep.planes_moved = mr.planes_moved;
    rep.largest_move = mr.largest_move;
    const int width = static_cast<int>(std::to_string(mr.blocks.size()).size());
    for (size_t k = 0; k < mr.blocks.size(); ++k) {
      Block b;
      std::string num = std::to_string(k + 1);
      b.name = o.name_prefix + "_" + std::string(static_cast<size_t>(width) - num.size(), '0') + num;
      b.material = o.material;
      b.shape = std::move(mr.blocks[k]);
      rep.volume += mr.volumes[k];
      scene.blocks.push_back(std::move(b));
      ++rep.blocks;
    }
  }
  rep.seconds_cut = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  {
    const auto t_stats = std::chrono::steady_clock::now();
    std::vector<const Polyhedron*> shapes;
    for (size_t k = first_block; k < scene.blocks.size(); ++k) shapes.push_back(&scene.blocks[k].shape);
    rep.stats = block_statistics(shapes);
    rep.seconds_stats = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_stats).count();
  }

  // 4. The scar: lower the terrain under the source and rebuild its polyhedron.
  if (!o.on_top) {
    t.z = std::move(slip);
    // The OBT's shape depends on z only through its top vertices (model/obt_block.h: top
    // vertices first, in grid order): move them instead of rebuilding 2 faces per cell.
    if (t.shape.vertices.size() == static_cast<size_t>(g.vertex_count()) + 4 &&
        t.shape.faces.size() == static_cast<size_t>(g.triangle_count()) + 5 && g.first_top_vertex == 0) {
      for (size_t v = 0; v < t.z.size(); ++v) t.shape.vertices[v].z() = t.z[v];
    } else {
      t.shape = build_obt_polyhedron(g, t.z, t.base_z);
    }
  }
  return rep;
}

}  // namespace dda
