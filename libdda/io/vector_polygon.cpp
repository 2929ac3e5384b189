#include "io/vector_polygon.h"

#include <memory>

#include <gdal_priv.h>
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

}  // namespace dda
