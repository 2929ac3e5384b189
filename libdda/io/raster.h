#pragma once
// Reading elevation rasters through GDAL (any raster driver: ESRI ASCII grid, GeoTIFF, ...) into a
// north-up grid of square cells in a metric CRS, with strict validation (docs/obt-obj-format.md).
//
// Interpretation: one raster value = the elevation at its pixel CENTRE. The OBT built from a raster
// of C x R pixels therefore has C x R top vertices, (C-1) x cells, and spans from the first to
// the last pixel centre (terrain/obt_from_dem.h).
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace dda {

struct RasterReadOptions {
  /// Map coordinates xmin ymin xmax ymax in the OUTPUT CRS (--t-srs, the auto UTM zone, or the
  /// input CRS). One rule: the pixels whose CENTRES lie in the closed box (an edge through a centre
  /// takes that pixel) are kept. Without resampling they are whole pixels of the input grid; with
  /// resampling, of the new grid (pixel edges on multiples of the cell size, as gdalwarp -tap).
  std::optional<std::array<double, 4>> crop;
  double cell_size = 0;                  ///< > 0: resample to this square cell size (m)
  std::string resampling = "bilinear";   ///< near | bilinear | cubic (GDAL warp)
  std::string t_srs;                     ///< reproject to this CRS (anything GDAL understands), metric
  std::string s_srs;                     ///< the input's CRS (overrides the file's; needed when a
                                         ///< raster without CRS looks like degrees)
  bool fill_nodata = false;              ///< fill NODATA holes with GDALFillNodata instead of refusing
};

/// A north-up raster of square cells. z is row-major, row 0 = NORTH edge.
struct Raster {
  int ncols = 0, nrows = 0;     ///< pixels
  double x_left = 0;            ///< map x of the west edge of column 0
  double y_top = 0;             ///< map y of the north edge of row 0
  double cell_size = 0;         ///< square cell size (map units, metres)
  std::vector<double> z;        ///< ncols * nrows, all finite after read_raster
  std::string crs_wkt;          ///< one-line WKT, empty if the input had no CRS
  std::string description;      ///< band description written by write_raster (optional)
  std::string unit;             ///< band unit written by write_raster (optional), e.g. "m"

  double at(int row, int col) const { return z[static_cast<size_t>(row) * ncols + col]; }
  double centre_x(int col) const { return x_left + (col + 0.5) * cell_size; }
  double centre_y(int row) const { return y_top - (row + 0.5) * cell_size; }
};

/// Reads band 1 of `path` ("-": standard input, read whole; named "<stdin>" in messages; it has no
/// sidecar files such as a .prj, so give its CRS with `s_srs`), reprojecting / resampling / cropping / filling as asked. Throws
/// dda::InputError "path: what" or "path:line: what" (ESRI ASCII grids are pre-validated with line
/// numbers). Human-readable notes about what was done implicitly (reprojection of a geographic
/// raster, square resampling, filled holes, missing CRS) are appended to `notes`.
Raster read_raster(const std::string& path, const RasterReadOptions& options,
                   std::vector<std::string>* notes = nullptr);

/// Writes a raster with a GDAL driver ("AAIGrid", "GTiff", ...) chosen from the extension when
/// `driver` is empty (.asc -> AAIGrid, .tif/.tiff -> GTiff). Atomic (temporary + rename).
void write_raster(const Raster& r, const std::string& path, const std::string& driver = "",
                  double nodata = -9999);

/// One-line WKT (WKT1 as GDAL exports it, newlines removed) of a CRS given as anything GDAL's
/// SetFromUserInput understands; throws InputError if it does not.
std::string crs_to_wkt(const std::string& user_input);

}  // namespace dda
