// Raster I/O through GDAL (io/raster.h): read_raster in named phases (options, CRS, warp plan,
// warped or windowed read, holes) and write_raster. One concept over ~500 lines: every phase is
// part of turning one GDAL raster into the DEM grid the OBT is built on; the text check of ESRI
// ASCII grids is io/ascii_grid.cpp.
#include "io/raster.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <cpl_vsi.h>
#include <gdal.h>
#include <gdal_alg.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <optional>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <sstream>

#include "io/ascii_grid.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/gdal.h"
#include "util/text_check.h"

namespace dda {

namespace {

std::string one_line(std::string s) {
  std::string out;
  out.reserve(s.size());
  bool space = false;
  for (char c : s) {
    if (c == '\n' || c == '\r' || c == '\t' || c == ' ') {
      space = !out.empty();
      continue;
    }
    if (space) out.push_back(' ');
    space = false;
    out.push_back(c);
  }
  return out;
}

std::string srs_wkt(const OGRSpatialReference& srs) {
  char* w = nullptr;
  srs.exportToWkt(&w);
  std::string s = w ? w : "";
  CPLFree(w);
  return one_line(s);
}

std::string fmt(double v, int decimals = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string sci(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

bool file_exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_metre(const OGRSpatialReference& srs) {
  return std::fabs(srs.GetLinearUnits() - 1.0) < 1e-9;
}

/// The UTM zone (WGS 84) containing the centre of a geographic raster.
OGRSpatialReference utm_for(const OGRSpatialReference& src, double cx, double cy, const std::string& path,
                            int* zone_out, bool* north_out) {
  OGRSpatialReference wgs;
  wgs.SetWellKnownGeogCS("WGS84");
  wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  OGRSpatialReference s(src);
  s.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&s, &wgs));
  double lon = cx, lat = cy;
  if (!ct || !ct->Transform(1, &lon, &lat))
    throw InputError(path + ": geographic CRS that cannot be related to WGS 84 to pick a UTM zone; give --t-srs");
  if (!(lat >= -80 && lat <= 84) || !(lon >= -180.0001 && lon <= 360))
    throw InputError(path + ": geographic CRS at latitude " + fmt(lat, 2) +
                     " outside the UTM zones (80S..84N); give a metric --t-srs");
  if (lon >= 180) lon -= 360;
  int zone = static_cast<int>(std::floor((lon + 180) / 6)) + 1;
  zone = std::clamp(zone, 1, 60);
  OGRSpatialReference utm;
  utm.importFromEPSG((lat >= 0 ? 32600 : 32700) + zone);
  *zone_out = zone;
  *north_out = lat >= 0;
  return utm;
}

/// A 3-significant-digit "nice" value close to v.
double nice(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)) - 2);
  return std::round(v / p) * p;
}

struct Holes {
  long long count = 0;
  long long first = -1;
};

Holes find_holes(const std::vector<double>& z, const std::vector<unsigned char>& valid) {
  Holes h;
  for (size_t i = 0; i < z.size(); ++i)
    if (!valid[i]) {
      if (h.first < 0) h.first = static_cast<long long>(i);
      ++h.count;
    }
  return h;
}

/// A reprojected or rotated grid has NODATA wedges along its edges (outside the input's footprint).
/// Peel off the edge row or column with the largest share of holes until the outer ring is clean;
/// the footprint is convex, so what is left lies inside it (holes of the input itself remain).
/// A raster without CRS whose extent lies within +-180 x +-90 with cells under 0.01 looks like
/// degrees: taking it as metres would give a terrain of millimetre cells.
void refuse_degrees_without_crs(const std::string& path, const double gt[6], int sx, int sy) {
  const double xa = gt[0], xb = gt[0] + gt[1] * sx + gt[2] * sy;
  const double ya = gt[3], yb = gt[3] + gt[4] * sx + gt[5] * sy;
  const double cell = std::max(std::fabs(gt[1]), std::fabs(gt[5]));
  const bool lon = std::min(xa, xb) >= -180 && std::max(xa, xb) <= 180;
  const bool lat = std::min(ya, yb) >= -90 && std::max(ya, yb) <= 90;
  if (lon && lat && cell < 0.01)
    throw InputError(path + ": raster has no CRS and its georeference looks like degrees (x " + fmt(std::min(xa, xb), 6) +
                     ".." + fmt(std::max(xa, xb), 6) + ", y " + fmt(std::min(ya, yb), 6) + ".." + fmt(std::max(ya, yb), 6) +
                     ", cells of " + fmt(cell, 6) + "): give its CRS with --s-srs (e.g. --s-srs EPSG:4326; it is then "
                     "reprojected to UTM), or --s-srs with the metric CRS if these really are metres");
}

/// The part of a north-up grid (edges xa..xb, ya..yb) on the lattice of `cell`-sized pixels whose
/// edges are multiples of `cell` (gdalwarp -tap) that lies inside it: a resampled grid covers only
/// what the input covers (no empty edge row or column). With a crop box, only pixels whose centres
/// lie in the closed box are kept. Returns xmin ymin xmax ymax of the new grid.
std::array<double, 4> resampled_extent(double xa, double ya, double xb, double yb, double cell,
                                       const std::optional<std::array<double, 4>>& crop) {
  const double e = 1e-9;
  double x0 = cell * std::ceil(xa / cell - e), x1 = cell * std::floor(xb / cell + e);
  double y0 = cell * std::ceil(ya / cell - e), y1 = cell * std::floor(yb / cell + e);
  if (crop) {
    const auto& c = *crop;
    x0 = std::max(x0, cell * std::ceil((c[0] - 0.5 * cell) / cell - e));
    y0 = std::max(y0, cell * std::ceil((c[1] - 0.5 * cell) / cell - e));
    x1 = std::min(x1, cell * std::floor((c[2] + 0.5 * cell) / cell + e));
    y1 = std::min(y1, cell * std::floor((c[3] + 0.5 * cell) / cell + e));
  }
  return {x0, y0, x1, y1};
}

void trim_to_footprint(Raster& r, std::vector<unsigned char>& valid, const std::string& path,
                       const std::function<void(const std::string&)>& note) {
  int c0 = 0, c1 = r.ncols - 1, r0 = 0, r1 = r.nrows - 1;
  auto bad_row = [&](int row) {
    long n = 0;
    for (int c = c0; c <= c1; ++c) n += !valid[static_cast<size_t>(row) * r.ncols + c];
    return n;
  };
  auto bad_col = [&](int col) {
    long n = 0;
    for (int row = r0; row <= r1; ++row) n += !valid[static_cast<size_t>(row) * r.ncols + col];
    return n;
  };
  while (c1 - c0 >= 1 && r1 - r0 >= 1) {
    const double w = c1 - c0 + 1, h = r1 - r0 + 1;
    const double f[4] = {bad_row(r0) / w, bad_row(r1) / w, bad_col(c0) / h, bad_col(c1) / h};
    const int k = static_cast<int>(std::max_element(f, f + 4) - f);
    if (f[k] == 0) break;
    if (k == 0) ++r0;
    else if (k == 1) --r1;
    else if (k == 2) ++c0;
    else --c1;
  }
  if (c0 == 0 && r0 == 0 && c1 == r.ncols - 1 && r1 == r.nrows - 1) return;
  const int nc = c1 - c0 + 1, nr = r1 - r0 + 1;
  std::vector<double> z(static_cast<size_t>(nc) * nr);
  std::vector<unsigned char> v(z.size());
  for (int row = 0; row < nr; ++row)
    for (int c = 0; c < nc; ++c) {
      const size_t from = static_cast<size_t>(row + r0) * r.ncols + (c + c0);
      z[static_cast<size_t>(row) * nc + c] = r.z[from];
      v[static_cast<size_t>(row) * nc + c] = valid[from];
    }
  note(path + ": trimmed the resampled grid from " + std::to_string(r.ncols) + " x " + std::to_string(r.nrows) +
       " to " + std::to_string(nc) + " x " + std::to_string(nr) + " pixels to stay inside the input's footprint");
  r.x_left += c0 * r.cell_size;
  r.y_top -= r0 * r.cell_size;
  r.ncols = nc;
  r.nrows = nr;
  r.z = std::move(z);
  valid = std::move(v);
}

}  // namespace

std::string crs_to_wkt(const std::string& user_input) {
  gdal_register();
  GdalErrors errs;
  OGRSpatialReference srs;
  if (srs.SetFromUserInput(user_input.c_str()) != OGRERR_NONE)
    throw InputError("--t-srs '" + user_input + "': not a CRS GDAL understands (" + errs.last("unrecognised") + ")");
  return srs_wkt(srs);
}

// read_raster in named phases (issue 9): check the options, pre-validate ESRI ASCII text, open,
// choose the CRS, decide on a warp, read (warped or a window), trim, fill or refuse holes.
namespace {

using Note = std::function<void(const std::string&)>;

void check_read_options(const RasterReadOptions& opt) {
  if (opt.resampling != "near" && opt.resampling != "bilinear" && opt.resampling != "cubic")
    throw InputError("--resampling '" + opt.resampling + "': expected near, bilinear or cubic");
  if (opt.cell_size < 0 || !std::isfinite(opt.cell_size)) throw InputError("--cell-size must be > 0");
  if (opt.crop) {
    const auto& c = *opt.crop;
    for (double v : c)
      if (!std::isfinite(v)) throw InputError("--crop: coordinates must be finite");
    if (!(c[2] > c[0] && c[3] > c[1])) throw InputError("--crop xmin ymin xmax ymax: needs xmax > xmin and ymax > ymin");
  }
}

/// ESRI ASCII grids: GDAL's AAIGrid driver silently accepts truncated files and junk, so check the
/// text ourselves first, with line numbers.
AsciiLayout prevalidate_ascii(const std::string& path, const std::string* bytes) {
  if (bytes) {  // standard input, already read
    if (looks_like_ascii_grid(bytes->substr(0, 255))) return check_ascii_grid(*bytes, path);
    return AsciiLayout{};
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path + ": cannot open file for reading");
  char head[256] = {0};
  const size_t n = std::fread(head, 1, sizeof head - 1, f);
  std::fclose(f);
  if (looks_like_ascii_grid(std::string(head, n))) return check_ascii_grid(read_all(path), path);
  return AsciiLayout{};
}

struct CrsChoice {
  OGRSpatialReference src_srs, dst_srs;
  bool have_srs = false;   // the input has a CRS (its own or --s-srs)
  bool reproject = false;  // to dst_srs
};

/// The input's CRS (--s-srs, the file's, or none: refused if it looks like degrees) and the
/// output's (--t-srs, the UTM zone of a geographic raster, or the input's).
CrsChoice choose_crs(const std::string& path, GDALDatasetH ds, const double gt[6], int sx, int sy,
                     const RasterReadOptions& opt, const Note& note) {
  CrsChoice k;
  OGRSpatialReference& src_srs = k.src_srs;
  OGRSpatialReference& dst_srs = k.dst_srs;
  bool& have_srs = k.have_srs;
  bool& reproject = k.reproject;
  if (!opt.s_srs.empty()) {
    if (src_srs.SetFromUserInput(opt.s_srs.c_str()) != OGRERR_NONE)
      throw InputError("--s-srs '" + opt.s_srs + "': not a CRS GDAL understands");
    src_srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    have_srs = true;
    if (GDALGetSpatialRef(ds)) note(path + ": CRS of the file overridden by --s-srs");
  } else if (const OGRSpatialReferenceH h = GDALGetSpatialRef(ds)) {
    src_srs = *OGRSpatialReference::FromHandle(h);
    have_srs = true;
  } else {
    refuse_degrees_without_crs(path, gt, sx, sy);
  }
  if (!opt.t_srs.empty()) {
    if (dst_srs.SetFromUserInput(opt.t_srs.c_str()) != OGRERR_NONE)
      throw InputError("--t-srs '" + opt.t_srs + "': not a CRS GDAL understands");
    if (!dst_srs.IsProjected() || !is_metre(dst_srs))
      throw InputError("--t-srs '" + opt.t_srs + "': not a projected CRS in metres (a DEM is never taken as degrees)");
    if (!have_srs) throw InputError(path + ": raster has no CRS, cannot reproject it to --t-srs");
    reproject = !src_srs.IsSame(&dst_srs);
  } else if (have_srs && src_srs.IsGeographic()) {
    const double cx = gt[0] + gt[1] * sx / 2 + gt[2] * sy / 2, cy = gt[3] + gt[4] * sx / 2 + gt[5] * sy / 2;
    int zone = 0;
    bool north = true;
    dst_srs = utm_for(src_srs, cx, cy, path, &zone, &north);
    reproject = true;
    note(path + ": geographic CRS (degrees) is never taken as metres: reprojected to WGS 84 / UTM zone " +
         std::to_string(zone) + (north ? "N" : "S") + " (EPSG:" + std::to_string((north ? 32600 : 32700) + zone) +
         "); use --t-srs to choose another metric CRS");
  } else if (have_srs && !src_srs.IsProjected() && !src_srs.IsLocal()) {
    throw InputError(path + ": CRS is neither projected nor geographic; give --t-srs");
  } else if (have_srs && !is_metre(src_srs)) {
    throw InputError(path + ": CRS unit is not the metre (" + fmt(src_srs.GetLinearUnits(), 6) +
                     " m); reproject with --t-srs to a metric CRS");
  } else if (!have_srs) {
    note(path + ": raster has no CRS: coordinates taken as metres in a local frame");
  }
  if (!reproject && have_srs) dst_srs = src_srs;

  return k;
}

struct WarpPlan {
  bool rotated = false, non_square = false, warp = false;
  double cell = 0;  // the output cell size when warping
};

/// Whether GDAL warp is needed (reprojection, rotation, non-square cells, a new cell size) and
/// the output cell size.
WarpPlan plan_warp(const std::string& path, GDALDatasetH ds, const double gt[6], const CrsChoice& k,
                   const RasterReadOptions& opt, GdalErrors& errs, const Note& note) {
  const OGRSpatialReference& src_srs = k.src_srs;
  const OGRSpatialReference& dst_srs = k.dst_srs;
  const bool reproject = k.reproject;
  WarpPlan w;
  const bool rotated = w.rotated = gt[2] != 0 || gt[4] != 0 || gt[5] > 0;
  const double dx = std::fabs(gt[1]), dy = std::fabs(gt[5]);
  const bool non_square = w.non_square = !reproject && std::fabs(dx - dy) > 1e-9 * std::max(dx, dy);
  double cell = opt.cell_size;
  bool warp = reproject || rotated || non_square || (cell > 0 && std::fabs(cell - dx) > 1e-12 * dx);
  if (warp && cell <= 0) {
    if (reproject) {
      // GDAL's suggestion keeps about the input's number of pixels; round it to 3 digits.
      char** to = nullptr;
      const std::string dst_wkt = srs_wkt(dst_srs);
      to = CSLSetNameValue(to, "DST_SRS", dst_wkt.c_str());
      const std::string src_wkt = opt.s_srs.empty() ? std::string() : srs_wkt(src_srs);
      if (!src_wkt.empty()) to = CSLSetNameValue(to, "SRC_SRS", src_wkt.c_str());
      void* t = GDALCreateGenImgProjTransformer2(ds, nullptr, to);
      CSLDestroy(to);
      if (!t) throw InputError(path + ": cannot reproject (" + errs.last() + ")");
      double ogt[6];
      int px = 0, py = 0;
      const CPLErr e = GDALSuggestedWarpOutput(ds, GDALGenImgProjTransform, t, ogt, &px, &py);
      GDALDestroyGenImgProjTransformer(t);
      if (e != CE_None) throw InputError(path + ": cannot reproject (" + errs.last() + ")");
      cell = nice(std::fabs(ogt[1]));
      note(path + ": reprojected cell size " + fmt(cell, 3) + " m (choose with --cell-size)");
    } else {
      cell = std::min(dx, dy);
      if (non_square)
        note(path + ": non-square cells " + fmt(dx, 6) + " x " + fmt(dy, 6) + " resampled (" + opt.resampling +
             ") to square cells of " + fmt(cell, 6));
      else
        note(path + ": rotated grid resampled to a north-up grid");
    }
  }

  w.warp = warp;
  w.cell = cell;
  return w;
}

/// Band 1 of `d` in the window (x_off, y_off, nx, ny) into out.z, with the validity of each pixel.
void read_band(const std::string& path, GDALDatasetH d, int x_off, int y_off, int nx, int ny, Raster& out,
               std::vector<unsigned char>& valid, GdalErrors& errs) {
  GDALRasterBandH b = GDALGetRasterBand(d, 1);
  out.z.assign(static_cast<size_t>(nx) * ny, 0.0);
  if (GDALRasterIO(b, GF_Read, x_off, y_off, nx, ny, out.z.data(), nx, ny, GDT_Float64, 0, 0) != CE_None)
    throw InputError(path + ": cannot read the elevations (" + errs.last() + ")");
  int has_nd = 0;
  const double nd = GDALGetRasterNoDataValue(b, &has_nd);
  valid.assign(out.z.size(), 1);
  for (size_t i = 0; i < out.z.size(); ++i) {
    const double v = out.z[i];
    if (std::isnan(v) || (has_nd && (v == nd || (std::isnan(nd) && std::isnan(v))))) valid[i] = 0;
    else if (!std::isfinite(v)) valid[i] = 0;
    else if (std::fabs(v) > kMaxElevation)
      throw InputError(path + ": pixel (column " + std::to_string(x_off + static_cast<long>(i % static_cast<size_t>(nx))) +
                       ", row " + std::to_string(y_off + static_cast<long>(i / static_cast<size_t>(nx))) +
                       ") holds " + sci(v) + ", not an elevation (more than 1e7 m from zero; a NODATA value not declared?)");
  }
}

/// The warped (reprojected / resampled / cropped) grid.
void read_warped(const std::string& path, GDALDatasetH ds, const double gt[6], int sx, int sy, const CrsChoice& k,
                 const WarpPlan& w, const RasterReadOptions& opt, Raster& out, std::vector<unsigned char>& valid,
                 GdalErrors& errs) {
  const OGRSpatialReference& src_srs = k.src_srs;
  const OGRSpatialReference& dst_srs = k.dst_srs;
  const bool reproject = k.reproject, have_srs = k.have_srs, rotated = w.rotated;
  const double cell = w.cell;
  GdalDataset warped;
  std::vector<std::string> args = {"-of", "MEM", "-ot", "Float64", "-r", opt.resampling, "-dstnodata", "nan",
                                   "-tr", fmt(cell, 12), fmt(cell, 12)};
  if (reproject || have_srs) {
    args.push_back("-t_srs");
    args.push_back(srs_wkt(dst_srs));
  }
  if (!opt.s_srs.empty()) {
    args.push_back("-s_srs");
    args.push_back(srs_wkt(src_srs));
  }
  if (!reproject && !rotated) {
    // Same CRS, north-up: the new grid lies inside the input's area (no empty edge) and, with
    // --crop, holds the pixels whose centres lie in the box.
    const double xa = gt[0], xb = gt[0] + gt[1] * sx, ya = gt[3] + gt[5] * sy, yb = gt[3];
    const auto te = resampled_extent(xa, ya, xb, yb, cell, opt.crop);
    if (!(te[2] - te[0] >= 2 * cell - 1e-9 * cell && te[3] - te[1] >= 2 * cell - 1e-9 * cell))
      throw InputError(path + ": resampled to " + fmt(cell, 6) + " m cells" + (opt.crop ? " and cropped" : "") +
                       ", fewer than 2 x 2 pixels are left inside the raster (extent x " + fmt(xa) + ".." + fmt(xb) +
                       ", y " + fmt(ya) + ".." + fmt(yb) + ")");
    args.insert(args.end(), {"-te", fmt(te[0], 9), fmt(te[1], 9), fmt(te[2], 9), fmt(te[3], 9)});
  } else if (opt.crop) {
    // Reprojected or rotated: pixels whose centres lie in the box; the footprint is trimmed below.
    const auto te = resampled_extent(-1e300, -1e300, 1e300, 1e300, cell, opt.crop);
    args.insert(args.end(), {"-te", fmt(te[0], 9), fmt(te[1], 9), fmt(te[2], 9), fmt(te[3], 9)});
  } else {
    args.push_back("-tap");
  }
  warped = gdal_warp(ds, args);
  if (!warped) throw InputError(path + ": reprojection/resampling failed (" + errs.last() + ")");
  double wgt[6];
  GDALGetGeoTransform(gdal_handle(warped), wgt);
  out.ncols = GDALGetRasterXSize(gdal_handle(warped));
  out.nrows = GDALGetRasterYSize(gdal_handle(warped));
  out.x_left = wgt[0];
  out.y_top = wgt[3];
  out.cell_size = wgt[1];
  read_band(path, gdal_handle(warped), 0, 0, out.ncols, out.nrows, out, valid, errs);
}

/// A window of whole input pixels (the crop: pixels whose centres lie in the closed box).
void read_window(const std::string& path, GDALDatasetH ds, const double gt[6], int sx, int sy,
                 const RasterReadOptions& opt, Raster& out, std::vector<unsigned char>& valid, long& col_offset,
                 long& row_offset, GdalErrors& errs) {
  const double dx = std::fabs(gt[1]), dy = std::fabs(gt[5]);
  int c0 = 0, r0 = 0, c1 = sx - 1, r1 = sy - 1;
  if (opt.crop) {
    const auto& c = *opt.crop;
    const double eps = 1e-6 * dx;
    // pixel centres x = gt0 + (i + 0.5) dx inside [xmin, xmax]; y = gt3 - (j + 0.5) dy inside [ymin, ymax]
    c0 = std::max(0, static_cast<int>(std::ceil((c[0] - gt[0]) / dx - 0.5 - eps)));
    c1 = std::min(sx - 1, static_cast<int>(std::floor((c[2] - gt[0]) / dx - 0.5 + eps)));
    r0 = std::max(0, static_cast<int>(std::ceil((gt[3] - c[3]) / dy - 0.5 - eps)));
    r1 = std::min(sy - 1, static_cast<int>(std::floor((gt[3] - c[1]) / dy - 0.5 + eps)));
    if (c1 - c0 < 1 || r1 - r0 < 1)
      throw InputError(path + ": --crop " + fmt(c[0]) + " " + fmt(c[1]) + " " + fmt(c[2]) + " " + fmt(c[3]) +
                       " keeps fewer than 2 x 2 pixel centres of the raster (extent x " + fmt(gt[0]) + ".." +
                       fmt(gt[0] + sx * dx) + ", y " + fmt(gt[3] - sy * dy) + ".." + fmt(gt[3]) + ")");
  }
  out.ncols = c1 - c0 + 1;
  out.nrows = r1 - r0 + 1;
  out.x_left = gt[0] + c0 * dx;
  out.y_top = gt[3] - r0 * dy;
  out.cell_size = dx;
  col_offset = c0;
  row_offset = r0;
  read_band(path, ds, c0, r0, out.ncols, out.nrows, out, valid, errs);
}

/// NODATA holes: filled (--fill-nodata) or refused with the first one, named by line for ASCII grids.
void fill_or_refuse_holes(const std::string& path, const RasterReadOptions& opt, bool warp, const AsciiLayout& layout,
                          long col_offset, long row_offset, Raster& out, std::vector<unsigned char>& valid,
                          GdalErrors& errs, const Note& note) {
  Holes holes = find_holes(out.z, valid);
  if (holes.count > 0 && opt.fill_nodata) {
    if (holes.count == static_cast<long long>(out.z.size())) throw InputError(path + ": every pixel is NODATA");
    GDALDriverH mem = GDALGetDriverByName("MEM");
    GdalDataset tmp = gdal_adopt(GDALCreate(mem, "", out.ncols, out.nrows, 1, GDT_Float64, nullptr));
    GdalDataset mask = gdal_adopt(GDALCreate(mem, "", out.ncols, out.nrows, 1, GDT_Byte, nullptr));
    if (!tmp || !mask) throw InputError(path + ": out of memory for --fill-nodata");
    GDALRasterBandH tb = GDALGetRasterBand(gdal_handle(tmp), 1), mb = GDALGetRasterBand(gdal_handle(mask), 1);
    if (GDALRasterIO(tb, GF_Write, 0, 0, out.ncols, out.nrows, out.z.data(), out.ncols, out.nrows, GDT_Float64, 0, 0) != CE_None ||
        GDALRasterIO(mb, GF_Write, 0, 0, out.ncols, out.nrows, valid.data(), out.ncols, out.nrows, GDT_Byte, 0, 0) != CE_None)
      throw InputError(path + ": --fill-nodata failed (" + errs.last() + ")");
    const double max_dist = std::max(out.ncols, out.nrows) + 1.0;
    if (GDALFillNodata(tb, mb, max_dist, 0, 0, nullptr, nullptr, nullptr) != CE_None)
      throw InputError(path + ": --fill-nodata failed (" + errs.last() + ")");
    std::vector<double> filled(out.z.size());
    if (GDALRasterIO(tb, GF_Read, 0, 0, out.ncols, out.nrows, filled.data(), out.ncols, out.nrows, GDT_Float64, 0, 0) != CE_None)
      throw InputError(path + ": --fill-nodata failed (" + errs.last() + ")");
    long long left = 0;
    for (size_t i = 0; i < filled.size(); ++i) {
      if (!valid[i]) {
        out.z[i] = filled[i];
        if (!std::isfinite(filled[i])) ++left;
      }
    }
    if (left > 0) throw InputError(path + ": --fill-nodata left " + std::to_string(left) + " holes unfilled");
    note(path + ": filled " + std::to_string(holes.count) + " NODATA pixels (GDALFillNodata, inverse distance)");
    holes = Holes{};
  }
  if (holes.count > 0) {
    const int row = static_cast<int>(holes.first / out.ncols), col = static_cast<int>(holes.first % out.ncols);
    const std::string where = "row " + std::to_string(row + row_offset) + ", col " + std::to_string(col + col_offset) +
                              (warp ? " of the resampled grid" : "") + " (0-based, row 0 = north; map x " +
                              fmt(out.centre_x(col)) + ", y " + fmt(out.centre_y(row)) + ")";
    const std::string what = "NODATA hole at " + where + ", " + std::to_string(holes.count) +
                             " in all; use --fill-nodata to interpolate holes or --crop to avoid them";
    if (!warp && layout.valid && layout.row_per_line)
      throw input_error(path, layout.first_data_line + row + row_offset, what);
    throw InputError(path + ": " + what);
  }
}

}  // namespace

namespace {

/// A raster given as "-": standard input read whole and handed to GDAL as a /vsimem/ file.
/// (/vsistdin/ can seek back only within its first MiB, and the ESRI ASCII pre-validation needs
/// the text too, so stdin is read once, here.) Removed from /vsimem/ when this goes.
class StdinRaster {
 public:
  StdinRaster() : bytes_(read_all("-")) {
    if (bytes_.empty()) throw InputError("<stdin>: empty: no raster on standard input");
    char name[96];
    std::snprintf(name, sizeof name, "/vsimem/dda-stdin-%ld-%p", static_cast<long>(::getpid()),
                  static_cast<const void*>(this));
    path_ = name;
    VSIFCloseL(VSIFileFromMemBuffer(path_.c_str(), reinterpret_cast<GByte*>(bytes_.data()),
                                    static_cast<vsi_l_offset>(bytes_.size()), FALSE));
  }
  ~StdinRaster() { VSIUnlink(path_.c_str()); }
  StdinRaster(const StdinRaster&) = delete;
  StdinRaster& operator=(const StdinRaster&) = delete;
  const std::string& path() const { return path_; }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_, path_;
};

}  // namespace

Raster read_raster(const std::string& input, const RasterReadOptions& opt, std::vector<std::string>* notes) {
  const bool from_stdin = input == "-";
  const std::string path = from_stdin ? "<stdin>" : input;  // the name in messages
  if (struct stat st {}; !from_stdin && ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw InputError(path + ": is a directory, not a raster file");
  gdal_register();
  GdalErrors errs;
  const Note note = [&](const std::string& s) {
    if (notes) notes->push_back(s);
  };
  if (!from_stdin && !file_exists(path)) throw InputError(path + ": no such file");
  check_read_options(opt);
  std::optional<StdinRaster> in;
  if (from_stdin) in.emplace();
  const AsciiLayout layout = prevalidate_ascii(path, in ? &in->bytes() : nullptr);

  GdalDataset src = gdal_open(in ? in->path() : path, GDAL_OF_RASTER);
  if (!src) throw InputError(path + ": not a raster GDAL can read (" + errs.last() + ")");
  GDALDatasetH ds = gdal_handle(src);
  if (GDALGetRasterCount(ds) < 1) throw InputError(path + ": raster has no band");
  if (GDALGetRasterCount(ds) > 1)
    note(path + ": " + std::to_string(GDALGetRasterCount(ds)) + " bands, using band 1 as elevation");
  double gt[6];
  if (GDALGetGeoTransform(ds, gt) != CE_None)
    throw InputError(path + ": no georeferencing (cell size and position unknown)");
  const int sx = GDALGetRasterXSize(ds), sy = GDALGetRasterYSize(ds);

  const CrsChoice k = choose_crs(path, ds, gt, sx, sy, opt, note);
  const WarpPlan w = plan_warp(path, ds, gt, k, opt, errs, note);

  Raster out;
  out.crs_wkt = k.have_srs || k.reproject ? srs_wkt(k.dst_srs) : std::string();
  std::vector<unsigned char> valid;
  long row_offset = 0, col_offset = 0;  // of the output in the input grid (no warp only)
  if (w.warp)
    read_warped(path, ds, gt, sx, sy, k, w, opt, out, valid, errs);
  else
    read_window(path, ds, gt, sx, sy, opt, out, valid, col_offset, row_offset, errs);
  if (k.reproject || w.rotated) trim_to_footprint(out, valid, path, note);
  if (out.ncols < 2 || out.nrows < 2)
    throw InputError(path + ": raster has " + std::to_string(out.ncols) + " x " + std::to_string(out.nrows) +
                     " pixels; an OBT needs at least 2 x 2 (one cell)");
  fill_or_refuse_holes(path, opt, w.warp, layout, col_offset, row_offset, out, valid, errs, note);
  return out;
}

void write_raster(const Raster& r, const std::string& path, const std::string& driver_name, double nodata) {
  gdal_register();
  GdalErrors errs;
  std::string drv = driver_name;
  if (drv.empty()) {
    const std::string l = lower(path);
    auto ends = [&](const std::string& s) { return l.size() >= s.size() && l.compare(l.size() - s.size(), s.size(), s) == 0; };
    if (ends(".asc")) drv = "AAIGrid";
    else if (ends(".tif") || ends(".tiff")) drv = "GTiff";
    else throw InputError(path + ": cannot tell the raster format from the extension (use .asc or .tif)");
  }
  GDALDriverH d = GDALGetDriverByName(drv.c_str());
  if (!d) throw InputError(path + ": GDAL driver " + drv + " not available");
  GDALDriverH mem = GDALGetDriverByName("MEM");
  GdalDataset m = gdal_adopt(GDALCreate(mem, "", r.ncols, r.nrows, 1, GDT_Float64, nullptr));
  if (!m) throw InputError(path + ": out of memory");
  double gt[6] = {r.x_left, r.cell_size, 0, r.y_top, 0, -r.cell_size};
  GDALSetGeoTransform(gdal_handle(m), gt);
  if (!r.crs_wkt.empty()) GDALSetProjection(gdal_handle(m), r.crs_wkt.c_str());
  GDALRasterBandH b = GDALGetRasterBand(gdal_handle(m), 1);
  GDALSetRasterNoDataValue(b, nodata);
  if (!r.description.empty()) GDALSetDescription(b, r.description.c_str());
  if (!r.unit.empty()) GDALSetRasterUnitType(b, r.unit.c_str());
  std::vector<double> z = r.z;
  for (double& v : z)
    if (!std::isfinite(v)) v = nodata;
  if (GDALRasterIO(b, GF_Write, 0, 0, r.ncols, r.nrows, z.data(), r.ncols, r.nrows, GDT_Float64, 0, 0) != CE_None)
    throw InputError(path + ": " + errs.last());
  // GDAL writes sidecars (.prj, .aux.xml) next to the file and picks the driver by extension.
  AtomicFiles files(path, {".prj"});
  char** co = nullptr;
  if (drv == "GTiff") co = CSLSetNameValue(co, "COMPRESS", "DEFLATE");
  if (drv == "AAIGrid") co = CSLSetNameValue(co, "SIGNIFICANT_DIGITS", "10");
  GdalDataset o = gdal_adopt(GDALCreateCopy(d, files.temporary().c_str(), gdal_handle(m), FALSE, co, nullptr, nullptr));
  CSLDestroy(co);
  if (!o) {
    GDALDeleteDataset(d, files.temporary().c_str());
    throw InputError(path + ": cannot write (" + errs.last() + ")");
  }
  o.reset();
  files.commit();
}

}  // namespace dda
