#pragma once
// A slip (failure) surface delivered as a raster: any GDAL raster, in any CRS that GDAL can
// transform to the DEM's, sampled at the OBT's vertices (GDAL warp onto the grid whose pixel
// centres are the OBT vertices, so a raster on the DEM's own grid is taken as it is).
#include <string>
#include <vector>

#include "geom/polyhedron.h"
#include "model/obt_grid.h"

namespace dda {

struct VertexWindow {
  int c0 = 0, r0 = 0, c1 = 0, r1 = 0;  ///< OBT vertex columns c0..c1, rows r0..r1 (inclusive)
};

struct RasterSample {
  std::vector<double> z;  ///< index (c - c0) * (r1 - r0 + 1) + (r - r0); NaN where the raster has no value
  bool reprojected = false;
  /// The raster's extent in the DEM's CRS (its corners transformed), map coordinates.
  double xmin = 0, ymin = 0, xmax = 0, ymax = 0;
};

/// Elevations (map z, metres) of band 1 of `path` at the OBT vertices of `window`; map = model +
/// `origin` in the DEM's CRS `dem_crs_wkt` (empty: the raster's coordinates are taken as the
/// DEM's). Throws InputError "path: what" when GDAL cannot read or warp it.
/// `resampling`: near | bilinear | cubic.
RasterSample sample_raster_at_vertices(const std::string& path, const std::string& dem_crs_wkt,
                                              const ObtGrid& grid, const Vec3& origin, const VertexWindow& window,
                                              const std::string& resampling, std::vector<std::string>* notes);

}  // namespace dda
