// GeoTIFF rasters on the DEM grid and the plan-view PNG.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "io/raster.h"
#include "post/canvas.h"
#include "post/post_internal.h"

namespace dda::post {
namespace {

double terrain_z(const Terrain& t, int col, int row) {  // row along +y, grid vertex
  return t.z[static_cast<size_t>(col) * (t.grid.nrows + 1) + row];
}

/// A raster on the DEM grid: one pixel per OBT top vertex, row 0 = north.
Raster dem_raster(const Terrain& t, const Vec3& origin, const std::string& wkt, double fill) {
  const ObtGrid& g = t.grid;
  Raster r;
  r.ncols = g.ncols + 1;
  r.nrows = g.nrows + 1;
  r.cell_size = g.cell_size;
  r.x_left = origin.x() + g.x0 - g.cell_size / 2;
  r.y_top = origin.y() + g.y1() + g.cell_size / 2;
  r.crs_wkt = wkt;
  r.z.assign(static_cast<size_t>(r.ncols) * r.nrows, fill);
  return r;
}

double& pixel(Raster& r, int col, int grid_row) {
  return r.z[static_cast<size_t>(r.nrows - 1 - grid_row) * r.ncols + col];
}

}  // namespace

Deposit write_rasters(const Results& r, const Tracks& t, const Terrain& terrain, const Vec3& origin,
                      const std::string& crs_wkt, const std::string& dir, PostReport& rep) {
  const ObtGrid& g = terrain.grid;
  const double dl = g.cell_size;
  Deposit dep;
  dep.cell_size = dl;
  Raster thick = dem_raster(terrain, origin, crs_wkt, 0.0);
  if (!r.frames.empty()) {
    const ResultsFrame& last = r.frames.back();
    for (size_t b = 0; b < r.blocks.size(); ++b) {
      const std::vector<Vec3> v = frame_vertices(r, last, b);
      Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
      for (const Vec3& p : v) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
      const int c0 = std::max(0, static_cast<int>(std::floor((lo.x() - g.x0) / dl)));
      const int c1 = std::min(g.ncols, static_cast<int>(std::ceil((hi.x() - g.x0) / dl)));
      const int q0 = std::max(0, static_cast<int>(std::floor((lo.y() - g.y0) / dl)));
      const int q1 = std::min(g.nrows, static_cast<int>(std::ceil((hi.y() - g.y0) / dl)));
      for (int c = c0; c <= c1; ++c)
        for (int q = q0; q <= q1; ++q)
          pixel(thick, c, q) += vertical_thickness(v, r.blocks[b].faces, g.vertex_x(c), g.vertex_y(q), terrain_z(terrain, c, q));
    }
  }
  for (double z : thick.z) {
    dep.max_thickness = std::max(dep.max_thickness, z);
    dep.volume += z * dl * dl;
    if (z > 0) ++dep.cells_covered;
  }
  write_raster(thick, dir + "/deposit_thickness.tif", "GTiff", -9999);
  rep.written.push_back(dir + "/deposit_thickness.tif");

  // max speed: centroid paths, sampled at a quarter cell, speed interpolated along each segment
  Raster speed = dem_raster(terrain, origin, crs_wkt, std::nan(""));
  auto mark = [&](const Vec3& p, double v) {
    const int c = static_cast<int>(std::lround((p.x() - g.x0) / dl)), q = static_cast<int>(std::lround((p.y() - g.y0) / dl));
    if (c < 0 || q < 0 || c > g.ncols || q > g.nrows) return;
    double& z = pixel(speed, c, q);
    if (!std::isfinite(z) || v > z) z = v;
  };
  for (size_t b = 0; b < r.blocks.size(); ++b)
    for (size_t f = 0; f < r.frames.size(); ++f) {
      if (f == 0) { mark(t.centroid[b][0], t.speed[b][0]); continue; }
      const Vec3 a = t.centroid[b][f - 1], e = t.centroid[b][f];
      const int n = std::max(1, static_cast<int>(std::ceil(std::hypot(e.x() - a.x(), e.y() - a.y()) / (dl / 4))));
      for (int k = 1; k <= n; ++k) {
        const double s = static_cast<double>(k) / n;
        mark(a + s * (e - a), t.speed[b][f - 1] + s * (t.speed[b][f] - t.speed[b][f - 1]));
      }
    }
  write_raster(speed, dir + "/max_speed.tif", "GTiff", -9999);
  rep.written.push_back(dir + "/max_speed.tif");
  return dep;
}

namespace {

double nice_step(double x) {  // 1, 2, 5 x 10^k not above x
  if (!(x > 0)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= x) return m * p;
  return p;
}

std::string fmt(double v) {
  char b[32];
  if (std::abs(v) >= 1 || v == 0) std::snprintf(b, sizeof b, "%g", v);
  else std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

Rgb ramp(double t) {  // elevation tint, low green -> tan -> brown -> near white
  static const double stops[][4] = {{0, 150, 190, 130}, {0.35, 225, 215, 160}, {0.7, 195, 165, 130}, {1, 250, 250, 245}};
  t = std::clamp(t, 0.0, 1.0);
  for (int k = 0; k < 3; ++k)
    if (t <= stops[k + 1][0]) {
      const double s = (t - stops[k][0]) / (stops[k + 1][0] - stops[k][0]);
      Rgb c;
      for (int i = 0; i < 3; ++i) c[i] = static_cast<uint8_t>(std::lround(stops[k][i + 1] + s * (stops[k + 1][i + 1] - stops[k][i + 1])));
      return c;
    }
  return {245, 245, 240};
}

}  // namespace

void write_plan_png(const Results& r, const Tracks& t, const Terrain* terrain, int max_size, const std::string& path,
                    PostReport& rep) {
  max_size = std::max(64, max_size);
  const size_t nb = r.blocks.size(), nf = r.frames.size();
  std::vector<std::vector<Vec3>> start(nb), final_(nb);
  for (size_t b = 0; b < nb; ++b) {
    start[b] = r.blocks[b].vertices;
    final_[b] = nf ? frame_vertices(r, r.frames.back(), b) : start[b];
  }
  // map extent (model coordinates): the DEM pixels, or the blocks with a margin
  double xl, xr, yb, yt;
  if (terrain) {
    const ObtGrid& g = terrain->grid;
    xl = g.x0 - g.cell_size / 2; xr = g.x1() + g.cell_size / 2;
    yb = g.y0 - g.cell_size / 2; yt = g.y1() + g.cell_size / 2;
  } else {
    Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
    for (size_t b = 0; b < nb; ++b) {
      for (const Vec3& p : start[b]) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
      for (const Vec3& p : final_[b]) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
      for (const Vec3& p : t.centroid[b]) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
    }
    if (!(lo.x() <= hi.x())) { lo = Vec3::Zero(); hi = Vec3::Ones(); }
    const double m = std::max({0.1 * (hi.x() - lo.x()), 0.1 * (hi.y() - lo.y()), 1.0});
    xl = lo.x() - m; xr = hi.x() + m; yb = lo.y() - m; yt = hi.y() + m;
  }
  const double s = std::max(xr - xl, yt - yb) / max_size;  // metres per pixel
  const int mw = std::max(1, static_cast<int>(std::lround((xr - xl) / s)));
  const int mh = std::max(1, static_cast<int>(std::lround((yt - yb) / s)));
  const int legend_h = 64;
  const int W = std::max(mw, 640), H = mh + legend_h;
  Canvas cv(W, H, {255, 255, 255});
  auto px = [&](double x) { return (x - xl) / s; };
  auto py = [&](double y) { return (yt - y) / s; };

  double contour = 0;
  if (terrain) {
    const ObtGrid& g = terrain->grid;
    const double dl = g.cell_size;
    double zlo = HUGE_VAL, zhi = -HUGE_VAL;
    for (double z : terrain->z) { zlo = std::min(zlo, z); zhi = std::max(zhi, z); }
    contour = zhi > zlo ? nice_step((zhi - zlo) / 8) : 0;
    // hillshade at the grid vertices (sun from the north-west, 45 degrees up)
    std::vector<double> shade(terrain->z.size());
    const double az = 315 * M_PI / 180, alt = 45 * M_PI / 180;
    const Vec3 L(std::sin(az) * std::cos(alt), std::cos(az) * std::cos(alt), std::sin(alt));
    for (int c = 0; c <= g.ncols; ++c)
      for (int q = 0; q <= g.nrows; ++q) {
        const int ca = std::max(c - 1, 0), cb = std::min(c + 1, g.ncols), qa = std::max(q - 1, 0), qb = std::min(q + 1, g.nrows);
        const double dzdx = (terrain_z(*terrain, cb, q) - terrain_z(*terrain, ca, q)) / ((cb - ca) * dl);
        const double dzdy = (terrain_z(*terrain, c, qb) - terrain_z(*terrain, c, qa)) / ((qb - qa) * dl);
        const Vec3 n = Vec3(-dzdx, -dzdy, 1).normalized();
        shade[static_cast<size_t>(c) * (g.nrows + 1) + q] = std::max(0.0, n.dot(L));
      }
    auto sample = [&](const std::vector<double>& a, double x, double y) {  // bilinear on the vertex grid
      const double fx = std::clamp((x - g.x0) / dl, 0.0, static_cast<double>(g.ncols));
      const double fy = std::clamp((y - g.y0) / dl, 0.0, static_cast<double>(g.nrows));
      const int c = std::min(static_cast<int>(fx), std::max(g.ncols - 1, 0)), q = std::min(static_cast<int>(fy), std::max(g.nrows - 1, 0));
      const double u = fx - c, v = fy - q;
      auto at = [&](int i, int j) { return a[static_cast<size_t>(std::min(i, g.ncols)) * (g.nrows + 1) + std::min(j, g.nrows)]; };
      return (1 - u) * (1 - v) * at(c, q) + u * (1 - v) * at(c + 1, q) + u * v * at(c + 1, q + 1) + (1 - u) * v * at(c, q + 1);
    };
    std::vector<double> zimg(static_cast<size_t>(mw) * mh);
    for (int y = 0; y < mh; ++y)
      for (int x = 0; x < mw; ++x) {
        const double X = xl + (x + 0.5) * s, Y = yt - (y + 0.5) * s;
        const double z = sample(terrain->z, X, Y), sh = sample(shade, X, Y);
        zimg[static_cast<size_t>(y) * mw + x] = z;
        const Rgb base = ramp(zhi > zlo ? (z - zlo) / (zhi - zlo) : 0.3);
        const double k = std::min(1.15, 0.45 + 0.6 * sh / std::max(L.z(), 1e-9));  // 1.05 on flat ground
        Rgb c;
        for (int i = 0; i < 3; ++i) c[i] = static_cast<uint8_t>(std::clamp(base[i] * k, 0.0, 255.0));
        cv.set(x, y, c);
      }
    if (contour > 0)
      for (int y = 0; y + 1 < mh; ++y)
        for (int x = 0; x + 1 < mw; ++x) {
          const double z = zimg[static_cast<size_t>(y) * mw + x];
          const double zr = zimg[static_cast<size_t>(y) * mw + x + 1], zd = zimg[static_cast<size_t>(y + 1) * mw + x];
          if (std::floor(z / contour) != std::floor(zr / contour) || std::floor(z / contour) != std::floor(zd / contour))
            cv.set(x, y, {60, 45, 30}, 0.45);
        }
  } else {
    cv.rect(0, 0, mw - 1, mh - 1, {238, 238, 232});
  }

  // footprints: union of the up-facing faces projected, one blend per layer; outlines on top
  auto footprint_mask = [&](const std::vector<std::vector<Vec3>>& shapes) {
    std::vector<uint8_t> mask(static_cast<size_t>(W) * H, 0);
    for (size_t b = 0; b < nb; ++b) {
      const Polyhedron p{shapes[b], r.blocks[b].faces};
      for (size_t f = 0; f < p.faces.size(); ++f) {
        if (face_normal(p, static_cast<int>(f)).z() <= 1e-9) continue;
        const auto& face = p.faces[f];
        for (size_t k = 1; k + 1 < face.size(); ++k) {
          const Vec3& a = p.vertices[static_cast<size_t>(face[0])];
          const Vec3& bb = p.vertices[static_cast<size_t>(face[k])];
          const Vec3& c = p.vertices[static_cast<size_t>(face[k + 1])];
          const double xa[3] = {px(a.x()), px(bb.x()), px(c.x())}, ya[3] = {py(a.y()), py(bb.y()), py(c.y())};
          Canvas::fill_triangle(mask, W, mh, xa, ya);
        }
      }
    }
    return mask;
  };
  auto outlines = [&](const std::vector<std::vector<Vec3>>& shapes, Rgb col) {
    for (size_t b = 0; b < nb; ++b)
      for (auto [i, j] : footprint_edges(shapes[b], r.blocks[b].faces)) {
        const Vec3& a = shapes[b][static_cast<size_t>(i)];
        const Vec3& e = shapes[b][static_cast<size_t>(j)];
        cv.line(px(a.x()), py(a.y()), px(e.x()), py(e.y()), col, 1.5);
      }
  };
  const Rgb start_col{30, 90, 200}, final_col{215, 40, 30}, path_col{20, 20, 20};
  cv.blend_mask(footprint_mask(start), start_col, 0.30);
  outlines(start, start_col);
  for (size_t b = 0; b < nb; ++b) {
    for (size_t f = 1; f < nf; ++f) {
      const Vec3& a = t.centroid[b][f - 1];
      const Vec3& e = t.centroid[b][f];
      cv.line(px(a.x()), py(a.y()), px(e.x()), py(e.y()), path_col, 2.0);
    }
  }
  cv.blend_mask(footprint_mask(final_), final_col, 0.55);
  outlines(final_, {140, 10, 10});
  for (size_t b = 0; b < nb; ++b) {
    const Vec3& c0 = r.blocks[b].centroid;
    cv.disc(px(c0.x()), py(c0.y()), 3, path_col);
    if (nf) {
      const Vec3& c1 = t.centroid[b][nf - 1];
      cv.disc(px(c1.x()), py(c1.y()), 3.5, {255, 255, 255});
      cv.disc(px(c1.x()), py(c1.y()), 2.2, path_col);
    }
  }

  // north arrow, top right of the map
  {
    const int ax = mw - 30, ay = 14;
    std::vector<uint8_t> m(static_cast<size_t>(W) * H, 0);
    const double xa[3] = {static_cast<double>(ax), ax - 9.0, static_cast<double>(ax)}, ya[3] = {static_cast<double>(ay), ay + 24.0, ay + 18.0};
    const double xb[3] = {static_cast<double>(ax), static_cast<double>(ax), ax + 9.0}, yb2[3] = {static_cast<double>(ay), ay + 18.0, ay + 24.0};
    Canvas::fill_triangle(m, W, H, xa, ya);
    cv.blend_mask(m, {0, 0, 0}, 1);
    cv.line(ax, ay, ax + 9, ay + 24, {0, 0, 0}, 1.5);
    cv.line(ax + 9, ay + 24, ax, ay + 18, {0, 0, 0}, 1.5);
    std::vector<uint8_t> m2(static_cast<size_t>(W) * H, 0);
    Canvas::fill_triangle(m2, W, H, xb, yb2);
    cv.blend_mask(m2, {255, 255, 255}, 1);
    cv.line(ax, ay, ax + 9, ay + 24, {0, 0, 0}, 1.5);
    cv.line(ax + 9, ay + 24, ax, ay + 18, {0, 0, 0}, 1.5);
    cv.rect(ax - 7, ay + 29, ax + 7, ay + 46, {255, 255, 255});
    cv.text(ax - 4, ay + 31, "N", {0, 0, 0}, 2);
  }

  // legend band
  cv.rect(0, mh, W - 1, H - 1, {255, 255, 255});
  cv.rect(0, mh, W - 1, mh, {0, 0, 0});
  int x = 10;
  const int y1 = mh + 10, y2 = mh + 38;
  auto swatch = [&](Rgb c, const std::string& label) {
    cv.rect(x, y1, x + 18, y1 + 13, c);
    cv.text(x + 24, y1, label, {0, 0, 0}, 2);
    x += 24 + Canvas::text_width(label) + 18;
  };
  swatch(start_col, "START");
  swatch(final_col, "FINAL");
  cv.line(x, y1 + 7, x + 18, y1 + 7, path_col, 2.0);
  cv.text(x + 24, y1, "CENTROID PATH", {0, 0, 0}, 2);
  x += 24 + Canvas::text_width("CENTROID PATH") + 18;
  std::string tl = "T = " + fmt(nf ? r.frames.back().time : 0.0) + " S";
  if (!r.complete) tl += " (INTERRUPTED)";
  cv.text(x, y1, tl, r.complete ? Rgb{0, 0, 0} : Rgb{200, 0, 0}, 2);
  // scale bar
  const double bar_m = nice_step(0.2 * mw * s);
  const int bar_px = static_cast<int>(std::lround(bar_m / s));
  cv.rect(10, y2 + 4, 10 + bar_px, y2 + 9, {0, 0, 0});
  cv.rect(10 + bar_px / 2, y2 + 5, 10 + bar_px, y2 + 8, {255, 255, 255});
  cv.text(18 + bar_px, y2, fmt(bar_m) + " M", {0, 0, 0}, 2);
  int x2 = 18 + bar_px + Canvas::text_width(fmt(bar_m) + " M") + 24;
  if (contour > 0) {
    cv.text(x2, y2, "CONTOURS " + fmt(contour) + " M", {0, 0, 0}, 2);
    x2 += Canvas::text_width("CONTOURS " + fmt(contour) + " M") + 24;
  }
  cv.text(x2, y2, std::to_string(nb) + " BLOCKS", {0, 0, 0}, 2);
  cv.write_png(path);
  rep.written.push_back(path);
}

}  // namespace dda::post
