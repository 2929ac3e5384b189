#include "terrain/obt_from_dem.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "model/obt_block.h"
#include "util/error.h"

namespace dda {

namespace {
// k / 10000 (k integer) is the double nearest to the decimal, exactly what parsing its shortest
// representation gives back.
double round_step(double v) { return std::round(v * 10000.0) / 10000.0; }
}  // namespace

ObtFromDem obt_from_raster(const Raster& r, const ObtFromDemOptions& opt) {
  if (r.ncols < 2 || r.nrows < 2) throw InputError("raster: an OBT needs at least 2 x 2 pixels");
  if (static_cast<size_t>(r.ncols) * r.nrows != r.z.size())
    throw std::invalid_argument("obt_from_raster: raster size does not match its elevations");
  double zmin = r.z[0], zmax = r.z[0];
  for (double v : r.z) {
    zmin = std::min(zmin, v);
    zmax = std::max(zmax, v);
  }
  ObtFromDem out;
  Terrain& t = out.terrain;
  ObtGrid& g = t.grid;
  g.ncols = r.ncols - 1;
  g.nrows = r.nrows - 1;
  g.cell_size = r.cell_size;
  g.first_top_vertex = 0;
  g.start_fid = 0;
  // Map coordinates of top vertex (0, 0): the centre of the south-west pixel.
  const double mx0 = r.centre_x(0), my0 = r.centre_y(r.nrows - 1);
  const double mx1 = r.centre_x(r.ncols - 1), my1 = r.centre_y(0);
  OriginMode mode = opt.origin;
  if (mode == OriginMode::Auto) {
    const double lim = 8000;  // float32 spacing below 8192 m is <= 0.49 mm
    const bool local = std::max({std::fabs(mx0), std::fabs(mx1), std::fabs(my0), std::fabs(my1)}) < lim &&
                       std::max(std::fabs(zmin), std::fabs(zmax)) < lim;
    mode = local ? OriginMode::Zero : OriginMode::Centre;
  }
  Vec3 origin = Vec3::Zero();
  if (mode == OriginMode::Centre) {
    const int oc = g.ncols / 2, orow = g.nrows / 2;
    origin = Vec3(mx0 + oc * g.cell_size, my0 + orow * g.cell_size, std::floor(zmin / 10) * 10);
    g.x0 = -oc * g.cell_size;
    g.y0 = -orow * g.cell_size;
  } else {
    g.x0 = mx0;
    g.y0 = my0;
  }
  out.geo.origin = origin;
  out.geo.crs_wkt = r.crs_wkt;

  t.z.resize(static_cast<size_t>(g.vertex_count()));
  for (int c = 0; c <= g.ncols; ++c)
    for (int row = 0; row <= g.nrows; ++row)
      t.z[static_cast<size_t>(g.vertex_id(c, row))] = round_step(r.at(g.nrows - row, c) - origin.z());
  const double relief = zmax - zmin;
  double depth = opt.base_depth;
  if (depth < 0) depth = std::max(0.1 * relief, g.cell_size);
  if (!(depth > 0) || !std::isfinite(depth)) throw InputError("--base-depth must be > 0");
  t.base_z = round_step(zmin - origin.z() - depth);
  if (opt.build_shape) t.shape = build_obt_polyhedron(g, t.z, t.base_z);
  return out;
}

}  // namespace dda
