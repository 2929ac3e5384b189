#include "cut/slip_raster.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "util/error.h"
#include "util/gdal.h"

namespace dda {
namespace {

std::string num(double v, int decimals = 12) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

// A GDAL message for our one-line errors: without the WKT it may quote, at most ~120 characters.
std::string brief(std::string m) {
  const size_t q = m.find(" from `");
  if (q != std::string::npos) m.resize(q);
  if (m.size() > 120) m = m.substr(0, 117) + "...";
  return m.empty() ? std::string() : ": " + m;
}

std::string crs_name(const OGRSpatialReference& s) {
  const char* n = s.GetName();
  return n ? n : "unnamed CRS";
}

}  // namespace

RasterSample sample_raster_at_vertices(const std::string& path, const std::string& dem_wkt, const ObtGrid& g,
                                              const Vec3& origin, const VertexWindow& w, const std::string& resampling,
                                              std::vector<std::string>* notes) {
  GdalErrors errs;
  if (resampling != "near" && resampling != "bilinear" && resampling != "cubic")
    throw InputError("--slip-resampling '" + resampling + "': expected near, bilinear or cubic");
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw InputError(path + ": no such file");
  GdalDataset src = gdal_open(path, GDAL_OF_RASTER);
  if (!src) throw InputError(path + ": not a raster GDAL can read (" + errs.last() + ")");
  GDALDatasetH ds = gdal_handle(src);
  if (GDALGetRasterCount(ds) < 1) throw InputError(path + ": raster has no band");
  double gt[6];
  if (GDALGetGeoTransform(ds, gt) != CE_None) throw InputError(path + ": no georeferencing (position of the slip surface unknown)");
  const int sx = GDALGetRasterXSize(ds), sy = GDALGetRasterYSize(ds);

  OGRSpatialReference src_srs, dem_srs;
  const bool have_src = GDALGetSpatialRef(ds) != nullptr;
  if (have_src) src_srs = *OGRSpatialReference::FromHandle(GDALGetSpatialRef(ds));
  const bool have_dem = !dem_wkt.empty() && dem_srs.importFromWkt(dem_wkt.c_str()) == OGRERR_NONE;
  bool reproject = false;
  RasterSample out;
  {
    const double xs[4] = {gt[0], gt[0] + gt[1] * sx, gt[0] + gt[2] * sy, gt[0] + gt[1] * sx + gt[2] * sy};
    const double ys[4] = {gt[3], gt[3] + gt[4] * sx, gt[3] + gt[5] * sy, gt[3] + gt[4] * sx + gt[5] * sy};
    out.xmin = *std::min_element(xs, xs + 4);
    out.xmax = *std::max_element(xs, xs + 4);
    out.ymin = *std::min_element(ys, ys + 4);
    out.ymax = *std::max_element(ys, ys + 4);
  }
  if (have_src && have_dem) {
    src_srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    dem_srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    reproject = !src_srs.IsSame(&dem_srs);
    if (reproject) {
      std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&src_srs, &dem_srs));
      if (!ct)
        throw InputError(path + ": its CRS (" + crs_name(src_srs) + ") cannot be transformed to the DEM's (" +
                         crs_name(dem_srs) + ")" + brief(errs.last("")));
      // Where the raster lands in the DEM's CRS (for the coverage message), from its corners.
      double xs[4] = {gt[0], gt[0] + gt[1] * sx, gt[0] + gt[2] * sy, gt[0] + gt[1] * sx + gt[2] * sy};
      double ys[4] = {gt[3], gt[3] + gt[4] * sx, gt[3] + gt[5] * sy, gt[3] + gt[4] * sx + gt[5] * sy};
      int ok[4] = {0, 0, 0, 0};
      if (!ct->Transform(4, xs, ys, nullptr, ok) || !(ok[0] && ok[1] && ok[2] && ok[3]))
        throw InputError(path + ": its extent cannot be placed in the DEM's CRS (" + crs_name(dem_srs) +
                         "; the raster's CRS is " + crs_name(src_srs) + "): the two do not overlap");
      out.reprojected = true;
      out.xmin = *std::min_element(xs, xs + 4);
      out.xmax = *std::max_element(xs, xs + 4);
      out.ymin = *std::min_element(ys, ys + 4);
      out.ymax = *std::max_element(ys, ys + 4);
      if (notes) notes->push_back(path + ": slip surface warped (" + resampling + ") from " + crs_name(src_srs) + " to the DEM's CRS " + crs_name(dem_srs));
    }
  } else if (notes && have_src != have_dem) {
    notes->push_back(path + (have_src ? ": the DEM has no CRS" : ": the slip raster has no CRS") +
                     ": its coordinates are taken as the DEM's map coordinates");
  }

  // Target grid: pixel centres on the OBT vertices of the window (row 0 = north = r1).
  const int nx = w.c1 - w.c0 + 1, ny = w.r1 - w.r0 + 1;
  const double h = 0.5 * g.cell_size;
  const double xmin = origin.x() + g.vertex_x(w.c0) - h, xmax = origin.x() + g.vertex_x(w.c1) + h;
  const double ymin = origin.y() + g.vertex_y(w.r0) - h, ymax = origin.y() + g.vertex_y(w.r1) + h;
  std::vector<std::string> args = {"-of", "MEM", "-ot", "Float64", "-r", resampling, "-dstnodata", "nan",
                                   "-te", num(xmin), num(ymin), num(xmax), num(ymax),
                                   "-ts", std::to_string(nx), std::to_string(ny),
                                   // the surface's value AT each vertex, not an average over the
                                   // target pixel (GDAL widens the kernel when the target is coarser)
                                   "-wo", "XSCALE=1", "-wo", "YSCALE=1"};
  if (reproject) {
    char* wkt = nullptr;
    dem_srs.exportToWkt(&wkt);
    args.push_back("-t_srs");
    args.push_back(wkt ? wkt : "");
    CPLFree(wkt);
    args.push_back("-et");  // transform every pixel exactly (the default approximates to 1/8 pixel)
    args.push_back("0");
  }
  GdalDataset warped = gdal_warp(ds, args);
  if (!warped) throw InputError(path + ": cannot warp the slip surface onto the DEM's grid (" + errs.last() + ")");
  std::vector<double> z(static_cast<size_t>(nx) * ny);
  if (GDALRasterIO(GDALRasterBand::ToHandle(warped->GetRasterBand(1)), GF_Read, 0, 0, nx, ny, z.data(), nx, ny, GDT_Float64, 0, 0) != CE_None)
    throw InputError(path + ": cannot read the warped slip surface (" + errs.last() + ")");
  out.z.resize(z.size());
  for (int c = 0; c < nx; ++c)
    for (int r = 0; r < ny; ++r) {
      const double v = z[static_cast<size_t>(ny - 1 - r) * nx + c];
      out.z[static_cast<size_t>(c) * ny + r] = std::isfinite(v) ? v : std::nan("");
    }
  return out;
}

}  // namespace dda
