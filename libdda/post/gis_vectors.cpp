// vector/landslide.gpkg (docs/post-outputs.md): trajectories, footprints, the deposit outline and
// the run-out lines, and the obstacles, as GeoPackage layers in the scene's CRS, through GDAL/OGR.
#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "post/post_internal.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/gdal.h"

namespace dda::post {
namespace {

struct Field {
  const char* name;
  OGRFieldType type;
};

OGRLayer* make_layer(GDALDataset& ds, const char* name, OGRwkbGeometryType type, OGRSpatialReference* srs,
                     std::initializer_list<Field> fields, const std::string& path) {
  OGRLayer* l = ds.CreateLayer(name, srs, type, nullptr);
  if (!l) throw InputError(path + ": cannot create layer " + name + " (" + CPLGetLastErrorMsg() + ")");
  for (const Field& f : fields) {
    OGRFieldDefn d(f.name, f.type);
    if (l->CreateField(&d) != OGRERR_NONE) throw InputError(path + ": cannot create field " + f.name);
  }
  return l;
}

/// Adds a feature: geometry (taken over) and field values in the layer's field order.
void add_feature(OGRLayer& l, OGRGeometry* g, std::initializer_list<std::pair<const char*, std::string>> text,
                 std::initializer_list<std::pair<const char*, double>> numbers, const std::string& path) {
  OGRFeature f(l.GetLayerDefn());
  f.SetGeometryDirectly(g);
  for (const auto& [k, v] : text) f.SetField(k, v.c_str());
  for (const auto& [k, v] : numbers)
    if (std::isfinite(v)) f.SetField(k, v);
  if (l.CreateFeature(&f) != OGRERR_NONE) throw InputError(path + ": cannot write a feature to " + l.GetName());
}

/// Plan footprint of a block shape (map coordinates): the union of its up-facing faces projected.
OGRGeometry* footprint(const std::vector<Vec3>& v, const std::vector<std::vector<int>>& faces, const Vec3& o) {
  OGRMultiPolygon parts;
  const Polyhedron p{v, faces};
  for (size_t f = 0; f < faces.size(); ++f) {
    if (face_normal(p, static_cast<int>(f)).z() <= 1e-9) continue;
    const auto& face = faces[f];
    auto* ring = new OGRLinearRing;
    for (int i : face) ring->addPoint(v[static_cast<size_t>(i)].x() + o.x(), v[static_cast<size_t>(i)].y() + o.y());
    ring->closeRings();
    auto* poly = new OGRPolygon;
    poly->addRingDirectly(ring);
    parts.addGeometryDirectly(poly);
  }
  OGRGeometry* u = parts.UnionCascaded();
  return u ? u : parts.clone();
}

void write_layers(GDALDriver& drv, const Results& r, const Tracks& t, const std::vector<size_t>& sel,
                  const std::string& crs_wkt, const std::string& tmp, const std::string& path) {
  {
    GdalDataset ds(drv.Create(tmp.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
    if (!ds) throw InputError(path + ": cannot create (" + CPLGetLastErrorMsg() + ")");
    OGRSpatialReference srs;
    OGRSpatialReference* srs_ptr = nullptr;
    if (!crs_wkt.empty() && srs.importFromWkt(crs_wkt.c_str()) == OGRERR_NONE) {
      srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
      srs_ptr = &srs;
    }
    const Vec3 o = r.origin;
    const size_t nb = r.blocks.size(), nf = r.frames.size();

    OGRLayer* traj = make_layer(*ds, "trajectories", wkbLineStringZM, srs_ptr,
                                {{"block", OFTString}, {"max_speed_m_s", OFTReal}, {"run_out_m", OFTReal}}, path);
    OGRLayer* pts = make_layer(*ds, "trajectory_points", wkbPoint25D, srs_ptr,
                               {{"block", OFTString}, {"frame", OFTInteger}, {"time_s", OFTReal}, {"speed_m_s", OFTReal}},
                               path);
    for (size_t b = 0; b < nb; ++b) {
      auto* line = new OGRLineString;
      double vmax = 0, reach = 0;
      for (size_t f = 0; f < nf; ++f) {
        const Vec3 c = t.centroid[b][f] + o, d = t.centroid[b][f] - r.blocks[b].centroid;
        line->addPoint(c.x(), c.y(), c.z(), r.frames[f].time);
        vmax = std::max(vmax, t.speed[b][f]);
        reach = std::max(reach, std::hypot(d.x(), d.y()));
        add_feature(*pts, new OGRPoint(c.x(), c.y(), c.z()), {{"block", r.blocks[b].name}},
                    {{"frame", static_cast<double>(r.frames[f].frame)}, {"time_s", r.frames[f].time},
                     {"speed_m_s", t.speed[b][f]}},
                    path);
      }
      add_feature(*traj, line, {{"block", r.blocks[b].name}}, {{"max_speed_m_s", vmax}, {"run_out_m", reach}}, path);
    }

    OGRLayer* start = make_layer(*ds, "start_footprints", wkbMultiPolygon, srs_ptr, {{"block", OFTString}}, path);
    OGRLayer* fin = make_layer(*ds, "final_footprints", wkbMultiPolygon, srs_ptr, {{"block", OFTString}}, path);
    OGRMultiPolygon all_final;
    for (size_t b = 0; b < nb; ++b) {
      const std::vector<Vec3> v1 = nf ? frame_vertices(r, r.frames.back(), b) : r.blocks[b].vertices;
      OGRGeometry* f0 = footprint(r.blocks[b].vertices, r.blocks[b].faces, o);
      OGRGeometry* f1 = footprint(v1, r.blocks[b].faces, o);
      if (f1->getGeometryType() == wkbPolygon) all_final.addGeometry(f1);
      else if (f1->getGeometryType() == wkbMultiPolygon)
        for (const OGRPolygon* p : *f1->toMultiPolygon()) all_final.addGeometry(p);
      add_feature(*start, OGRGeometryFactory::forceToMultiPolygon(f0), {{"block", r.blocks[b].name}}, {}, path);
      add_feature(*fin, OGRGeometryFactory::forceToMultiPolygon(f1), {{"block", r.blocks[b].name}}, {}, path);
    }
    // every block's footprint at each selected frame (--every), for animations and QGIS's
    // temporal controller
    OGRLayer* ff = make_layer(*ds, "frame_footprints", wkbMultiPolygon, srs_ptr,
                              {{"block", OFTString}, {"frame", OFTInteger}, {"time_s", OFTReal}, {"speed_m_s", OFTReal}},
                              path);
    if (ds->StartTransaction() != OGRERR_NONE) throw InputError(path + ": cannot start a transaction");
    for (size_t f : sel)
      for (size_t b = 0; b < nb; ++b)
        add_feature(*ff,
                    OGRGeometryFactory::forceToMultiPolygon(
                        footprint(frame_vertices(r, r.frames[f], b), r.blocks[b].faces, o)),
                    {{"block", r.blocks[b].name}},
                    {{"frame", static_cast<double>(r.frames[f].frame)}, {"time_s", r.frames[f].time},
                     {"speed_m_s", t.speed[b][f]}},
                    path);
    if (ds->CommitTransaction() != OGRERR_NONE) throw InputError(path + ": cannot write frame_footprints");
    OGRLayer* dep = make_layer(*ds, "deposit_outline", wkbMultiPolygon, srs_ptr, {{"area_m2", OFTReal}}, path);
    if (nb) {
      OGRGeometry* u = all_final.UnionCascaded();
      if (!u) u = all_final.clone();
      const double area = OGR_G_Area(OGRGeometry::ToHandle(u));
      add_feature(*dep, OGRGeometryFactory::forceToMultiPolygon(u), {}, {{"area_m2", area}}, path);
    }

    if (!r.obstacles.empty()) {  // fixed blocks: footprint and what they took from the landslide
      OGRLayer* obs = make_layer(*ds, "obstacles", wkbMultiPolygon, srs_ptr,
                                 {{"id", OFTInteger}, {"name", OFTString}, {"peak_force_N", OFTReal},
                                  {"peak_time_s", OFTReal}, {"impulse_N_s", OFTReal}, {"impulse_x_N_s", OFTReal},
                                  {"impulse_y_N_s", OFTReal}, {"impulse_z_N_s", OFTReal},
                                  {"blocks_struck", OFTString}, {"number_of_blocks_struck", OFTInteger},
                                  {"over", OFTString}},
                                 path);
      for (size_t k = 0; k < r.obstacles.size(); ++k) {
        const ResultsObstacleInfo& info = r.obstacles[k];
        std::string over;
        const ResultsObstacleLoad l = obstacle_totals(r, k, over);
        OGRFeature f(obs->GetLayerDefn());
        f.SetGeometryDirectly(OGRGeometryFactory::forceToMultiPolygon(footprint(info.vertices, info.faces, o)));
        f.SetField("id", static_cast<int>(k));
        f.SetField("name", info.name.c_str());
        f.SetField("peak_force_N", l.peak_force);
        f.SetField("peak_time_s", l.peak_time);
        f.SetField("impulse_N_s", l.impulse.norm());
        f.SetField("impulse_x_N_s", l.impulse.x());
        f.SetField("impulse_y_N_s", l.impulse.y());
        f.SetField("impulse_z_N_s", l.impulse.z());
        if (r.has_obstacle_loads) {  // else unknown: null
          std::string names;
          for (int b : l.struck_by) names += (names.empty() ? "" : ",") + r.blocks[static_cast<size_t>(b)].name;
          f.SetField("blocks_struck", names.c_str());
          f.SetField("number_of_blocks_struck", static_cast<int>(l.struck_by.size()));
        }
        f.SetField("over", over.c_str());
        if (obs->CreateFeature(&f) != OGRERR_NONE) throw InputError(path + ": cannot write a feature to obstacles");
      }
    }

    // Run-out lines: the centre of mass from start to end, and the extreme reach from the top of
    // the source to the final block point farthest from it; H/L = drop / horizontal length.
    OGRLayer* run = make_layer(*ds, "runout_line", wkbLineString25D, srs_ptr,
                               {{"kind", OFTString}, {"H_m", OFTReal}, {"L_m", OFTReal}, {"H_over_L", OFTReal},
                                {"travel_angle_deg", OFTReal}},
                               path);
    auto runout_feature = [&](const std::string& kind, const Vec3& a, const Vec3& e) {
      const double h = a.z() - e.z(), l = std::hypot(e.x() - a.x(), e.y() - a.y());
      auto* line = new OGRLineString;
      line->addPoint(a.x() + o.x(), a.y() + o.y(), a.z() + o.z());
      line->addPoint(e.x() + o.x(), e.y() + o.y(), e.z() + o.z());
      add_feature(*run, line, {{"kind", kind}},
                  {{"H_m", h}, {"L_m", l}, {"H_over_L", l > 0 ? h / l : NAN},
                   {"travel_angle_deg", l > 0 ? std::atan2(h, l) * 180 / M_PI : NAN}},
                  path);
    };
    double mass = 0;
    Vec3 c0 = Vec3::Zero(), c1 = Vec3::Zero(), top = Vec3::Constant(-HUGE_VAL);
    for (size_t b = 0; b < nb; ++b) {
      mass += r.blocks[b].mass;
      c0 += r.blocks[b].mass * r.blocks[b].centroid;
      c1 += r.blocks[b].mass * (nf ? t.centroid[b][nf - 1] : r.blocks[b].centroid);
      for (const Vec3& p : r.blocks[b].vertices)
        if (p.z() > top.z()) top = p;
    }
    if (nb && mass > 0) {
      runout_feature("centre_of_mass", c0 / mass, c1 / mass);
      Vec3 toe = top;
      for (size_t b = 0; b < nb; ++b)
        for (const Vec3& p : nf ? frame_vertices(r, r.frames.back(), b) : r.blocks[b].vertices)
          if (std::hypot(p.x() - top.x(), p.y() - top.y()) > std::hypot(toe.x() - top.x(), toe.y() - top.y())) toe = p;
      runout_feature("source_top_to_deposit_toe", top, toe);
    }
  }
}

}  // namespace

void write_vectors(const Results& r, const Tracks& t, const std::vector<size_t>& sel, const std::string& crs_wkt,
                   const std::string& path, PostReport& rep) {
  gdal_register();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GPKG");
  if (!drv) throw InputError(path + ": GDAL has no GeoPackage driver");
  if (!OGRGeometryFactory::haveGEOS()) throw InputError(path + ": GDAL is built without GEOS: cannot union footprints");
  AtomicFiles files(path);
  write_layers(*drv, r, t, sel, crs_wkt, files.temporary(), path);
  files.commit();
  rep.written.push_back(path);
}

}  // namespace dda::post
