// Stage 1, contours -> DEM (scripts/contours2dem.sh): the Maunga Whau DEM turned into contours at
// interval h (gdal_contour) and back must have RMSE <= h/4 and max error <= h against the original,
// inside the convex hull of the contour vertices.
#include <catch2/catch.hpp>

#include <gdal.h>
#include <ogrsf_frmts.h>

#include <cmath>
#include <memory>

#include "io/raster.h"
#include "../raster_test_util.h"

using namespace dda_test;

namespace {

struct Accuracy {
  double rmse = 0, max = 0;
  long n = 0, nodata = 0;
};

void add_points(OGRGeometryH g, OGRMultiPoint& pts) {
  for (int i = 0; i < OGR_G_GetGeometryCount(g); ++i) add_points(OGR_G_GetGeometryRef(g, i), pts);
  for (int i = 0; i < OGR_G_GetPointCount(g); ++i) {
    OGRPoint p(OGR_G_GetX(g, i), OGR_G_GetY(g, i));
    pts.addGeometry(&p);
  }
}

/// Compares `dem` (may have NODATA outside the hull) with `orig` at the pixel centres of `orig`
/// lying inside the convex hull of every vertex of `contours`.
Accuracy compare(const std::string& orig, const std::string& dem, const std::string& contours) {
  GDALAllRegister();
  const dda::Raster a = dda::read_raster(orig, {});
  GDALDatasetH ds = GDALOpen(dem.c_str(), GA_ReadOnly);
  REQUIRE(ds);
  double gt[6];
  GDALGetGeoTransform(ds, gt);
  const int nx = GDALGetRasterXSize(ds), ny = GDALGetRasterYSize(ds);
  std::vector<double> b(static_cast<size_t>(nx) * ny);
  GDALRasterBandH band = GDALGetRasterBand(ds, 1);
  REQUIRE(GDALRasterIO(band, GF_Read, 0, 0, nx, ny, b.data(), nx, ny, GDT_Float64, 0, 0) == CE_None);
  int has_nd = 0;
  const double nd = GDALGetRasterNoDataValue(band, &has_nd);
  GDALClose(ds);

  std::unique_ptr<GDALDataset> vs(GDALDataset::Open(contours.c_str(), GDAL_OF_VECTOR));
  REQUIRE(vs);
  OGRMultiPoint pts;
  for (auto&& layer : vs->GetLayers())
    for (auto&& f : *layer) {
      const OGRGeometry* g = f->GetGeometryRef();
      if (!g) continue;
      add_points(OGRGeometry::ToHandle(const_cast<OGRGeometry*>(g)), pts);
    }
  std::unique_ptr<OGRGeometry> hull(pts.ConvexHull());
  REQUIRE(hull);
  Accuracy acc;
  double se = 0;
  for (int r = 0; r < a.nrows; ++r)
    for (int c = 0; c < a.ncols; ++c) {
      const double x = a.centre_x(c), y = a.centre_y(r);
      OGRPoint p(x, y);
      if (!hull->Contains(&p) && !hull->Touches(&p)) continue;
      const int bc = static_cast<int>(std::floor((x - gt[0]) / gt[1]));
      const int br = static_cast<int>(std::floor((y - gt[3]) / gt[5]));
      if (bc < 0 || br < 0 || bc >= nx || br >= ny) {  // the DEM must cover the hull
        ++acc.nodata;
        continue;
      }
      const double v = b[static_cast<size_t>(br) * nx + bc];
      if ((has_nd && v == nd) || !std::isfinite(v)) {
        ++acc.nodata;
        continue;
      }
      const double e = v - a.at(r, c);
      se += e * e;
      acc.max = std::max(acc.max, std::fabs(e));
      ++acc.n;
    }
  acc.rmse = std::sqrt(se / std::max(1L, acc.n));
  return acc;
}

}  // namespace

TEST_CASE("contours2dem: Maunga Whau contours at 10 m and 5 m back to a DEM within RMSE h/4, max h",
          "[contours]") {
  TempDir tmp;
  const std::string orig = src("samples/maunga-whau/dem.asc");
  for (double h : {10.0, 5.0}) {
    const std::string hs = std::to_string(static_cast<int>(h));
    const std::string cont = tmp / ("c" + hs + ".gpkg");
    REQUIRE(run("gdal_contour -q -a ELEV -i " + hs + " '" + orig + "' '" + cont + "'", tmp).code == 0);
    for (const char* ext : {".tif", ".asc"}) {
      const std::string dem = tmp / ("dem" + hs + ext);
      const Run r = run(src("scripts/contours2dem.sh") + " -q '" + cont + "' '" + dem + "' --attr ELEV --cell-size 10", tmp);
      INFO(r.err);
      REQUIRE(r.code == 0);
      const Accuracy acc = compare(orig, dem, cont);
      WARN("h = " << h << " m (" << ext << "): RMSE " << acc.rmse << " m = " << acc.rmse / h << " h, max "
                  << acc.max << " m = " << acc.max / h << " h over " << acc.n << " pixels");
      CHECK(acc.n > 4000);
      CHECK(acc.nodata == 0);
      CHECK(acc.rmse <= h / 4);
      CHECK(acc.max <= h);
      // The CRS is kept.
      GDALDatasetH ds = GDALOpen(dem.c_str(), GA_ReadOnly);
      REQUIRE(ds);
      CHECK(std::string(GDALGetProjectionRef(ds)).find("New Zealand Transverse Mercator") != std::string::npos);
      GDALClose(ds);
    }
  }
}

TEST_CASE("contours2dem: one-line errors, exit codes, no output", "[contours]") {
  TempDir tmp;
  const std::string orig = src("samples/maunga-whau/dem.asc");
  const std::string cont = tmp / "c.gpkg";
  REQUIRE(run("gdal_contour -q -a ELEV -i 20 '" + orig + "' '" + cont + "'", tmp).code == 0);
  const std::string tool = src("scripts/contours2dem.sh");
  Run r = run(tool + " '" + tmp / "none.gpkg" + "' '" + tmp / "o.tif" + "'", tmp);
  CHECK(r.code == 1);
  CHECK(r.err == "contours2dem: error: " + tmp / "none.gpkg" + ": no such file\n");
  r = run(tool + " '" + cont + "' '" + tmp / "o.tif" + "' --attr HEIGHT", tmp);
  CHECK(r.code == 1);
  CHECK(r.err.find("no numeric attribute 'HEIGHT'") != std::string::npos);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(run(tool + " '" + cont + "' '" + tmp / "o.png" + "'", tmp).code == 2);
  CHECK(run(tool + " '" + cont + "' '" + tmp / "o.tif" + "' --cell-size -3", tmp).code == 2);
  CHECK_FALSE(exists(tmp / "o.tif"));
  // Geometry Z instead of an attribute (as DXF contours carry it): gdal_contour -3d.
  const std::string c3 = tmp / "c3.gpkg";
  REQUIRE(run("gdal_contour -q -3d -i 20 '" + orig + "' '" + c3 + "'", tmp).code == 0);
  CHECK(run(tool + " -q '" + c3 + "' '" + tmp / "z.asc" + "'", tmp).code == 0);
  CHECK(exists(tmp / "z.asc"));
  CHECK(exists(tmp / "z.prj"));
}

TEST_CASE("contours2dem: 2-D contours without --attr are refused listing the attributes and an empty --attr value is "
          "a usage error, not an 'extra argument'", "[contours]") {
  TempDir tmp;
  const std::string tool = src("scripts/contours2dem.sh");
  const std::string cont = src("samples/maunga-whau-contours/contours.gpkg");  // 2-D lines, ELEV attribute
  Run r = run(tool + " -q '" + cont + "' '" + tmp / "flat.tif" + "'", tmp);
  INFO(r.err);
  CHECK(r.code == 1);  // before: exit 0 and a flat 0 m DEM
  CHECK(r.err.find("2-D") != std::string::npos);
  CHECK(r.err.find("--attr NAME (attributes: ID ELEV)") != std::string::npos);
  CHECK_FALSE(exists(tmp / "flat.tif"));
  // What the pipeline did with an empty CONTOUR_ATTR: "--attr --cell-size 10" swallowed the option.
  r = run(tool + " -q '" + cont + "' '" + tmp / "o.tif" + "' --attr --cell-size 10", tmp);
  CHECK(r.code == 2);
  CHECK(r.err.find("--attr needs an attribute name") != std::string::npos);
  CHECK(r.err.find("extra argument") == std::string::npos);
}

TEST_CASE("contours2dem through the pipeline: a site with Z contours and an empty CONTOUR_ATTR (the DXF case) "
          "builds its DEM", "[contours][pipeline]") {
  TempDir tmp;
  const std::string orig = src("samples/maunga-whau/dem.asc");
  // The site directory's last component names pipelines/<site>.mk: use the real contours sample's
  // settings but a Z-coordinate copy of its lines and CONTOUR_ATTR empty on the command line.
  const std::string c3 = tmp / "c3.gpkg";
  REQUIRE(run("gdal_contour -q -3d -i 5 '" + orig + "' '" + c3 + "'", tmp).code == 0);
  const std::string out = tmp / "out";
  const Run r = run("make -s -C '" + src("") + "' -f Makefile.pipeline SITE=samples/maunga-whau-contours OUT='" + out +
                        "' CONTOURS='" + c3 + "' CONTOUR_ATTR= BIN='" + DDA_BIN_DIR + "' '" + out + "/dem.tif'",
                    tmp);
  INFO(r.err);
  CHECK(r.code == 0);  // before: "contours2dem: usage error: extra argument 10"
  CHECK(exists(out + "/dem.tif"));
}

/// Maunga Whau's 10 m contours (c.gpkg) and the same with the north-west quarter (with the summit)
/// removed (cl.gpkg): an L-shaped data area, a gap inside the contours' hull.
static void l_shaped_contours(const TempDir& tmp, const std::string& orig, const std::string& c, const std::string& cl) {
  REQUIRE(run("gdal_contour -q -a ELEV -i 10 '" + orig + "' '" + c + "'", tmp).code == 0);
  REQUIRE(run("ogr2ogr -q -nlt MULTILINESTRING -clipsrc 'POLYGON((1756000 5916000,1756870 5916000,1756870 5916610,"
              "1756500 5916610,1756500 5916250,1756000 5916250,1756000 5916000))' '" + cl + "' '" + c + "'", tmp).code == 0);
}

TEST_CASE("contours2dem --max-gap: a gap in the contours inside their hull becomes NODATA instead of an "
          "extrapolation many intervals off", "[contours]") {
  TempDir tmp;
  const std::string orig = src("samples/maunga-whau/dem.asc");
  const std::string c = tmp / "c.gpkg", cl = tmp / "cl.gpkg";
  l_shaped_contours(tmp, orig, c, cl);
  const std::string tool = src("scripts/contours2dem.sh");
  REQUIRE(run(tool + " -q '" + cl + "' '" + tmp / "all.tif" + "' --attr ELEV", tmp).code == 0);
  REQUIRE(run(tool + " -q '" + cl + "' '" + tmp / "gap.tif" + "' --attr ELEV --max-gap 20", tmp).code == 0);
  auto value = [&](const std::string& f) {
    const Run r = run("gdallocationinfo -valonly -geoloc '" + f + "' 1756195 5916355 > '" + tmp / "v.txt" + "'", tmp);
    REQUIRE(r.code == 0);
    return std::stod(slurp(tmp / "v.txt"));
  };
  const dda::Raster a = dda::read_raster(orig, {});
  const double truth = a.at(static_cast<int>((a.y_top - 5916355) / 10), static_cast<int>((1756195 - a.x_left) / 10));
  CHECK(std::fabs(value(tmp / "all.tif") - truth) > 30);  // 105 m from the nearest contour: 80 m off
  CHECK(value(tmp / "gap.tif") == -9999);
}

TEST_CASE("contours2dem: a gap at the data's edge is marked 0 in the support mask (or cut with --gaps clip), while "
          "flat interiors the lines enclose stay supported", "[contours]") {
  // The issue: errors near a data edge of several intervals where the interior stays within h.
  TempDir tmp;
  const std::string orig = src("samples/maunga-whau/dem.asc");
  const std::string c = tmp / "c.gpkg", cl = tmp / "cl.gpkg";
  l_shaped_contours(tmp, orig, c, cl);
  const std::string tool = src("scripts/contours2dem.sh");
  const Run marked = run(tool + " '" + cl + "' '" + tmp / "l.tif" + "' --attr ELEV", tmp);
  REQUIRE(marked.code == 0);
  CHECK(marked.err.find("lie in a gap of the contours at the data's edge") != std::string::npos);
  REQUIRE(run(tool + " -q '" + cl + "' '" + tmp / "clip.tif" + "' --attr ELEV --gaps clip", tmp).code == 0);
  REQUIRE(run(tool + " -q '" + c + "' '" + tmp / "full.tif" + "' --attr ELEV", tmp).code == 0);
  auto value = [&](const std::string& f, double x, double y) {
    const Run r = run("gdallocationinfo -valonly -geoloc '" + f + "' " + std::to_string(x) + " " + std::to_string(y) +
                      " > '" + tmp / "v.txt" + "'", tmp);
    REQUIRE(r.code == 0);
    return std::stod(slurp(tmp / "v.txt"));
  };
  // 105 m from the nearest contour in the removed quarter: a gap, 80 m off in the DEM.
  CHECK(value(tmp / "l.support.tif", 1756195, 5916355) == 0);
  CHECK(value(tmp / "l.tif", 1756195, 5916355) != -9999);  // marked, not cut
  CHECK(value(tmp / "clip.tif", 1756195, 5916355) == -9999);
  // The summit (the DEM's highest pixel) and the crater are inside closed contours: supported.
  const dda::Raster a = dda::read_raster(orig, {});
  int best = 0;
  for (int i = 1; i < a.ncols * a.nrows; ++i)
    if (a.z[static_cast<size_t>(i)] > a.z[static_cast<size_t>(best)]) best = i;
  const double sx = a.x_left + (best % a.ncols + 0.5) * a.cell_size, sy = a.y_top - (best / a.ncols + 0.5) * a.cell_size;
  CHECK(value(tmp / "full.support.tif", sx, sy) == 1);
  CHECK(value(tmp / "l.support.tif", 1756700, 5916150) == 1);  // between lines in the kept part
}
