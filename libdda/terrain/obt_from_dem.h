#pragma once
// The OBT of a DEM raster (paper section 4.2): raster pixel centres become the OBT top vertices.
// A raster of C x R pixels gives an ObtGrid of ncols = C-1, nrows = R-1 cells; OBT row 0 is the
// SOUTH edge (raster row R-1), so rows are flipped. Model coordinates = map - origin.
#include <string>

#include "io/raster.h"
#include "model/scene.h"

namespace dda {

enum class OriginMode {
  Auto,    ///< Zero if the map coordinates are already local (all |x|, |y|, |z| < 8000 m), else Centre
  Centre,  ///< x, y of the top vertex nearest the grid centre; z = multiple of 10 m at or below the minimum
  Zero,    ///< model = map
};

struct ObtFromDemOptions {
  double base_depth = -1;  ///< base this far below the lowest point; < 0: max(10% of relief, 1 cell)
  OriginMode origin = OriginMode::Auto;
  bool build_shape = true;  ///< false: leave terrain.shape empty (write_obt_obj does not need it)
};

struct ObtFromDem {
  Terrain terrain;  ///< grid (first_top_vertex = start_fid = 0), z, base_z, shape (build_obt_polyhedron, if asked)
  GeoReference geo;
};

/// Elevations are rounded to 0.1 mm in model coordinates so that the OBJ text written with
/// shortest round-trip numbers reproduces terrain.shape exactly.
ObtFromDem obt_from_raster(const Raster& raster, const ObtFromDemOptions& options);

/// Model elevations (and base_z) are rounded to this step (m): round(z * 1e4) / 1e4.
constexpr double kObtZStep = 1e-4;

}  // namespace dda
