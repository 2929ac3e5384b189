#include "io/vector_polygon.h"

#include <cmath>
#include <memory>

#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include "util/error.h"
#include "util/gdal.h"

namespace dda {

std::vector<Vec3> read_first_polygon(const std::string& path) {
  GdalErrors errs;
  GdalDataset ds = gdal_open(path, GDAL_OF_VECTOR);
  if (!ds) throw InputError(path + ": cannot open as an OGR vector file (" + errs.last() + ")");
  for (int li = 0; li < ds->GetLayerCount(); ++li) {
    OGRLayer* layer = ds->GetLayer(li);
    layer->ResetReading();
    while (std::unique_ptr<OGRFeature> f{layer->GetNextFeature()}) {
      const OGRGeometry* geom = f->GetGeometryRef();
      if (!geom) continue;
      const OGRPolygon* poly = nullptr;
      const auto type = wkbFlatten(geom->getGeometryType());
      if (type == wkbPolygon) poly = geom->toPolygon();
      else if (type == wkbMultiPolygon && geom->toMultiPolygon()->getNumGeometries() > 0)
        poly = geom->toMultiPolygon()->getGeometryRef(0);
      if (!poly || !poly->getExteriorRing()) continue;
      const OGRLinearRing* ring = poly->getExteriorRing();
      std::vector<Vec3> out;
      for (int k = 0; k < ring->getNumPoints(); ++k) out.emplace_back(ring->getX(k), ring->getY(k), 0.0);
      if (out.size() > 1 && out.front() == out.back()) out.pop_back();
      if (out.size() < 3) throw InputError(path + ": feature " + std::to_string(f->GetFID()) + ": polygon has fewer than 3 vertices");
      return out;
    }
  }
  throw InputError(path + ": no polygon feature found (the source area must be a polygon)");
}

VectorFeatures read_lines_and_points(const std::string& path, const std::string& layer_name,
                                     const std::string& target_wkt) {
  GdalErrors errs;
  GdalDataset ds = gdal_open(path, GDAL_OF_VECTOR);
  if (!ds) throw InputError(path + ": cannot open as an OGR vector file (" + errs.last() + ")");
  VectorFeatures out;
  OGRSpatialReference target;
  const bool have_target = !target_wkt.empty() && target.importFromWkt(target_wkt.c_str()) == OGRERR_NONE;
  if (have_target) target.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  bool found_layer = layer_name.empty();
  for (int li = 0; li < ds->GetLayerCount(); ++li) {
    OGRLayer* layer = ds->GetLayer(li);
    if (!layer_name.empty() && layer_name != layer->GetName()) continue;
    found_layer = true;
    std::unique_ptr<OGRCoordinateTransformation> ct;
    const OGRSpatialReference* src = layer->GetSpatialRef();
    if (src && have_target) {
      OGRSpatialReference s(*src);
      s.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
      if (!s.IsSame(&target)) {
        ct.reset(OGRCreateCoordinateTransformation(&s, &target));
        if (!ct) throw InputError(path + ": layer " + layer->GetName() + ": its CRS cannot be transformed to the DEM's");
        out.notes.push_back(path + ": layer " + layer->GetName() + " in another CRS than the DEM's: reprojected "
                            "(kept as it is where that moves it by less than 1 mm)");
      }
    } else if (!src != !have_target) {
      out.notes.push_back(path + ": layer " + layer->GetName() + (src ? ": the DEM has no CRS" : ": no CRS") +
                          ": its coordinates are taken as the DEM's map coordinates");
    }
    layer->ResetReading();
    while (std::unique_ptr<OGRFeature> f{layer->GetNextFeature()}) {
      OGRGeometry* geom = f->GetGeometryRef();
      if (!geom) continue;
      std::unique_ptr<OGRGeometry> g(geom->clone());
      if (ct && g->transform(ct.get()) != OGRERR_NONE)
        throw InputError(path + ": feature " + std::to_string(f->GetFID()) + " cannot be placed in the DEM's CRS");
      // Two spellings of one CRS (ESRI and EPSG WKT) are not IsSame but transform by round-off:
      // then the file's own coordinates are kept.
      if (ct) {
        OGREnvelope e0, e1;
        geom->getEnvelope(&e0);
        g->getEnvelope(&e1);
        if (std::abs(e0.MinX - e1.MinX) < 1e-3 && std::abs(e0.MaxX - e1.MaxX) < 1e-3 &&
            std::abs(e0.MinY - e1.MinY) < 1e-3 && std::abs(e0.MaxY - e1.MaxY) < 1e-3)
          g.reset(geom->clone());
      }
      auto add = [&](const OGRGeometry* x) {
        const auto t = wkbFlatten(x->getGeometryType());
        if (t == wkbPoint) {
          out.points.emplace_back(x->toPoint()->getX(), x->toPoint()->getY(), 0.0);
        } else if (t == wkbLineString) {
          const OGRLineString* l = x->toLineString();
          std::vector<Vec3> pts;
          for (int k = 0; k < l->getNumPoints(); ++k) pts.emplace_back(l->getX(k), l->getY(k), 0.0);
          if (pts.size() >= 2) out.lines.push_back(std::move(pts));
        }
      };
      const auto type = wkbFlatten(g->getGeometryType());
      if (type == wkbMultiPoint || type == wkbMultiLineString || type == wkbGeometryCollection) {
        const OGRGeometryCollection* c = g->toGeometryCollection();
        for (int k = 0; k < c->getNumGeometries(); ++k) add(c->getGeometryRef(k));
      } else {
        add(g.get());
      }
    }
  }
  if (!found_layer) throw InputError(path + ": no layer named '" + layer_name + "'");
  if (out.lines.empty() && out.points.empty()) throw InputError(path + ": no line or point feature found");
  return out;
}

}  // namespace dda
